"""swfg.render: the painter's algorithm hides curves behind the surface, and a curve is drawn as
wide as a line of its width in points, whatever the figure's layout."""
import matplotlib.image as mpimg
import numpy as np
import pytest

from swfg.render import mesh_png, render_mesh, save_figure

import matplotlib.pyplot as plt  # noqa: E402 (swfg.render chose Agg)

TOP = (90.0, -90.0)  # looking down -z: screen x = x, screen y = y, depth = z
SQUARE_V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
SQUARE_F = np.array([[0, 1, 2], [0, 2, 3]])
RED, BLUE = (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)


def _count(img, color, tol=0.25):
    return int((np.abs(img[..., :3] - np.asarray(color)).max(axis=2) < tol).sum())


def test_curve_behind_the_surface_is_hidden_and_in_front_is_drawn(tmp_path):
    behind = (np.array([[0.2, 0.5, -0.5], [0.8, 0.5, -0.5]]), RED)
    front = (np.array([[0.5, 0.2, 0.5], [0.5, 0.8, 0.5]]), BLUE)
    img = mpimg.imread(mesh_png(tmp_path / "s.png", SQUARE_V, SQUARE_F, curves=[behind, front], view=TOP))
    assert _count(img, RED) == 0
    assert _count(img, BLUE) > 100
    # the same curve above the surface shows
    above = (behind[0] * [1, 1, -1], RED)
    img = mpimg.imread(mesh_png(tmp_path / "t.png", SQUARE_V, SQUARE_F, curves=[above], view=TOP))
    assert _count(img, RED) > 100


@pytest.mark.parametrize("width_pt", [1.0, 3.0, 6.0])
@pytest.mark.parametrize("panels", [1, 3])
def test_curve_width_in_points_after_layout(tmp_path, width_pt, panels):
    dpi = 100
    vertical = (np.array([[0.5, 0.1, 0.1], [0.5, 0.9, 0.1]]), BLUE, width_pt)
    fig, axes = plt.subplots(1, panels, figsize=(3 * panels, 3), squeeze=False)
    for ax in axes[0]:
        render_mesh(ax, SQUARE_V, SQUARE_F, curves=[vertical], view=TOP, title="a title")
    fig.tight_layout()  # moves and resizes the axes after the curves were added
    img = mpimg.imread(save_figure(fig, tmp_path / "w.png", dpi=dpi))
    row = img[img.shape[0] // 2, : img.shape[1] // panels, 0]  # red channel across panel 1
    centre = int(np.argmin(row))  # the blue line (red 0) on the grey square
    surface = row[centre + 15]
    # pixel coverage of the line (antialiased edges count by their fraction): its width
    wide = float(np.clip((surface - row[centre - 10:centre + 11]) / surface, 0, 1).sum())
    assert abs(wide - width_pt * dpi / 72) <= 0.5


def test_a_closed_mesh_without_its_back_faces_looks_the_same(tmp_path):
    # a closed, outward-wound box with its faces coloured by side: the faces turned away are
    # hidden, so leaving them out changes only antialiased pixels along the contours; wound
    # inward, the same culling leaves the far sides, which shows it culls
    import trimesh

    box = trimesh.creation.box().subdivide().subdivide()
    V, F = np.asarray(box.vertices), np.asarray(box.faces)
    colors = np.abs(np.asarray(box.face_normals)) * 0.8 + 0.1
    img = {closed: mpimg.imread(mesh_png(tmp_path / f"{closed}.png", V, F, face_colors=colors, closed=closed))
           for closed in (False, True)}
    inside = mpimg.imread(mesh_png(tmp_path / "in.png", V, F[:, ::-1], face_colors=colors, closed=True))
    obj = (img[False][..., :3] < 0.95).any(axis=2)  # the box's pixels (the background is white)
    differ = lambda a, b: (np.abs(a[..., :3] - b[..., :3]) > 0.05).any(axis=2)  # noqa: E731
    assert differ(img[False], img[True]).sum() < 0.03 * obj.sum()
    assert differ(img[False], inside).sum() > 0.3 * obj.sum()
