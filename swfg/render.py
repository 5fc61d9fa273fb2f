"""Mesh pictures for previews, the CLI and the paper-style figures.

Orthographic projection and a painter's algorithm: triangles and curve segments are sorted
together by depth and drawn back to front, so curves are hidden where the surface is in front of
them (mplot3d depth-sorts each collection on its own, so curves drawn over a mesh there show
through it). Everything is one artist (:class:`_DepthSorted`) of triangles — a curve segment is
a quad of two, as wide on the page as a line of that width — which Agg fills in a single call
(``draw_gouraud_triangles``, a constant colour per triangle): a 50k-triangle picture takes
~0.2 s CPU, where one ``Path`` per triangle in a ``PolyCollection`` took ~1 s and most of a
figure job's time.
"""
from __future__ import annotations

import io
import os

import matplotlib

matplotlib.use("Agg")  # before anything imports pyplot (imported where a figure is made: 0.6 s)
import matplotlib.colors  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.artist import Artist  # noqa: E402

from .io import atomic_write  # noqa: E402

DEFAULT_VIEW = (25.0, -55.0)  # elevation, azimuth in degrees
BASE_GREY = (0.78, 0.80, 0.83)
SHARP_RED = (0.85, 0.08, 0.08)
SMOOTH_BLUE = (0.10, 0.25, 0.85)
CURVE_WIDTH_PT = 1.2  # curves' width in points (like a matplotlib linewidth)


def view_matrix(view=DEFAULT_VIEW) -> np.ndarray:
    """(3, 3) rotation taking model coordinates to (screen x, screen y, depth towards viewer)."""
    elev, azim = np.radians(view)
    ca, sa, ce, se = np.cos(azim), np.sin(azim), np.cos(elev), np.sin(elev)
    eye = np.array([ce * ca, ce * sa, se])  # direction from the object to the viewer
    right = np.array([-sa, ca, 0.0])
    up = np.cross(eye, right)
    return np.stack([right, up, eye])


def patch_colors(labels) -> np.ndarray:
    """(m, 3) RGB per face: well-separated hues per patch label (golden-ratio hue walk)."""
    labels = np.asarray(labels, dtype=np.int64)
    k = int(labels.max()) + 1 if len(labels) else 0
    # hues walk by the golden ratio, kept out of the red band that marks sharp curves
    hue = 0.10 + 0.80 * ((0.55 + np.arange(k) * 0.618033988749895) % 1.0)
    sat = 0.45 + 0.25 * (np.arange(k) % 3) / 2
    val = 0.80 + 0.15 * (np.arange(k) % 2)
    rgb = matplotlib.colors.hsv_to_rgb(np.stack([hue, sat, val], axis=1)) if k else np.empty((0, 3))
    return rgb[labels]


def render_mesh(ax, V, F, face_colors=None, curves=None, view=DEFAULT_VIEW, title=None,
                curve_width=CURVE_WIDTH_PT, closed=False):
    """Draw a shaded mesh, and optionally curves on it, into a 2D matplotlib axes.

    Parameters
    ----------
    ax : matplotlib Axes (2D); its size fixes the curves' width in data units, so lay the
        figure out (subplots, figsize) before calling
    V : (n, 3) float
    F : (m, 3) int
    face_colors : (m, 3) RGB or None (uniform grey)
    curves : list of ``(points (p, 3), color)`` or ``(points, color, width)`` polylines; width
        in points, like a matplotlib linewidth
    view : (elevation, azimuth) in degrees
    closed : the mesh is closed and wound outward (``outward`` in the report of
        :func:`swfg.mesh.validate`, which winds a watertight mesh so when it repairs): the faces
        turned away from the viewer, hidden behind the others, are not drawn. Half the
        triangles: a 1M-triangle picture took 0.80-0.88 s instead of 1.38-1.63 s (alternately),
        its pixels the same but along the occluding contours, by antialiasing
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    R = view_matrix(view)
    P = V @ R.T
    diag = float(np.linalg.norm(np.ptp(V, axis=0))) or 1.0
    tri = P[F]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    base = np.tile(BASE_GREY, (len(F), 1)) if face_colors is None else np.asarray(face_colors, float)[:, :3]
    if closed:  # the view's depth axis points at the viewer (view_matrix is a rotation)
        front = n[:, 2] > 0
        tri, n, base = tri[front], n[front], base[front]
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    light = np.array([0.35, 0.55, 0.76])
    shade = 0.30 + 0.70 * np.abs(n @ light)  # two-sided: open or mis-oriented meshes still read
    rgba = np.c_[np.clip(base * shade[:, None], 0, 1), np.ones(len(tri))]

    lo, hi = P[:, :2].min(axis=0), P[:, :2].max(axis=0)
    pad = 0.03 * float(np.max(hi - lo) or 1.0)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_axis_off()
    a, b, seg_rgba, widths = _segments(curves or [], R, curve_width)
    # curve segments lifted slightly towards the viewer so they win against the faces they lie on
    depth = np.concatenate([tri[:, :, 2].mean(axis=1), 0.5 * (a[:, 2] + b[:, 2]) + 2e-3 * diag])
    ax.add_artist(_DepthSorted(tri[:, :, :2], rgba, a[:, :2], b[:, :2], seg_rgba, widths,
                               np.argsort(depth, kind="stable")))
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def _segments(curves, R, default_width):
    """Every segment of ``curves`` in view coordinates: ends ``a``, ``b`` (k, 3), RGBA (k, 4),
    width in points (k,)."""
    a, b, rgba, width = [np.empty((0, 3))], [np.empty((0, 3))], [np.empty((0, 4))], [np.empty(0)]
    for c in curves:
        pts = np.asarray(c[0], dtype=np.float64).reshape(-1, 3)
        if len(pts) < 2:
            continue
        q = pts @ R.T
        a.append(q[:-1])
        b.append(q[1:])
        rgba.append(np.tile(matplotlib.colors.to_rgba(c[1]), (len(q) - 1, 1)))
        width.append(np.full(len(q) - 1, c[2] if len(c) > 2 else default_width))
    return tuple(np.concatenate(x) for x in (a, b, rgba, width))


class _DepthSorted(Artist):
    """Mesh triangles and curve segments drawn back to front in one Agg call. A segment becomes
    a quad when drawn, not before: its width is in points, and how many data units a point spans
    is known only once the figure is laid out (``tight_layout``, ``bbox_inches='tight'``)."""

    def __init__(self, tri, tri_rgba, a, b, seg_rgba, widths, order):
        super().__init__()
        self._tri, self._a, self._b, self._widths = tri, a, b, widths
        # drawing order over [triangles, first halves of the quads, second halves]: each
        # segment's two triangles take its place in the depth order, one after the other
        n, k = len(tri), len(a)
        seg = order >= n
        self._idx = np.repeat(order, np.where(seg, 2, 1))
        self._idx[np.flatnonzero(np.repeat(seg, np.where(seg, 2, 1)))[1::2]] += k
        rgba = np.concatenate([tri_rgba, seg_rgba, seg_rgba])[self._idx]
        self._colors = np.repeat(rgba[:, None, :], 3, axis=1)  # per corner
        self.set_zorder(1)

    def draw(self, renderer):
        if not self.get_visible():
            return
        transform = self.axes.transData
        # data units per point (equal aspect: x and y alike)
        px_per_unit = float(np.linalg.norm(transform.transform([1.0, 0.0]) - transform.transform([0.0, 0.0])))
        # Agg dilates every Gouraud triangle by half a pixel (no seams between faces): a quad
        # comes out one pixel wider than its corners, so they are placed one pixel narrower
        half_px = np.maximum(0.5 * self._widths * renderer.points_to_pixels(1.0) - 0.5, 0.0)
        half = half_px / max(px_per_unit, 1e-300)
        d = self._b - self._a
        length = np.linalg.norm(d, axis=1, keepdims=True)
        u = np.where(length > 0, d / np.maximum(length, 1e-300), [1.0, 0.0]) * half[:, None]
        w = np.c_[-u[:, 1], u[:, 0]]
        # square caps (half a width past each end) close the joints of a polyline
        a, b = self._a - u, self._b + u
        quads = [np.stack([a + w, a - w, b - w], axis=1), np.stack([a + w, b - w, b + w], axis=1)]
        verts = np.concatenate([self._tri, *quads])[self._idx]
        gc = renderer.new_gc()
        self._set_gc_clip(gc)
        gc.set_linewidth(0)
        renderer.draw_gouraud_triangles(gc, verts, self._colors, transform.frozen())
        gc.restore()
        self.stale = False


def wireframe_curves(wf, V, sharp_color=SHARP_RED, smooth_color=SMOOTH_BLUE, width=CURVE_WIDTH_PT):
    """``curves`` argument for :func:`render_mesh` from a Wireframe: sharp segments red, others blue."""
    V = np.asarray(V)
    return [(V[c.vertices], sharp_color if c.sharp else smooth_color, width) for c in wf.curves]


def save_figure(fig, path: str | os.PathLike, dpi: int = 110):
    """Atomically write a figure as PNG and close it."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return atomic_write(path, buf.getvalue())


def mesh_png(path, V, F, face_colors=None, curves=None, view=DEFAULT_VIEW, title=None, size=(5, 5),
             closed=False):
    """One-panel picture of a mesh (previews, ``swfg extract --png``); ``closed``: see
    :func:`render_mesh`."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=size)
    render_mesh(ax, V, F, face_colors=face_colors, curves=curves, view=view, title=title, closed=closed)
    return save_figure(fig, path)
