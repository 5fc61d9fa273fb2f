"""Mesh pictures for previews, the CLI and the paper-style figures.

Orthographic projection plus a painter's algorithm over one matplotlib ``PolyCollection`` in which
triangles and curve segments are sorted together by depth: curves are hidden where the surface is
in front of them. mplot3d depth-sorts each collection on its own, so curves drawn over a mesh there
show through it. A 50k-triangle PNG takes about 0.5 s here, as long as with mplot3d.
"""
from __future__ import annotations

import io
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

from .io import atomic_write  # noqa: E402

DEFAULT_VIEW = (25.0, -55.0)  # elevation, azimuth in degrees
BASE_GREY = (0.78, 0.80, 0.83)
SHARP_RED = (0.85, 0.08, 0.08)
SMOOTH_BLUE = (0.10, 0.25, 0.85)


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
                curve_width=1.6, mesh_alpha=1.0):
    """Draw a shaded mesh, and optionally curves on it, into a 2D matplotlib axes.

    Parameters
    ----------
    ax : matplotlib Axes (2D)
    V : (n, 3) float
    F : (m, 3) int
    face_colors : (m, 3) RGB or None (uniform grey)
    curves : list of ``(points (p, 3), color)`` or ``(points, color, width)`` polylines
    view : (elevation, azimuth) in degrees
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    R = view_matrix(view)
    P = V @ R.T
    diag = float(np.linalg.norm(np.ptp(V, axis=0))) or 1.0
    tri = P[F]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    light = np.array([0.35, 0.55, 0.76])
    shade = 0.30 + 0.70 * np.abs(n @ light)  # two-sided: open or mis-oriented meshes still read
    base = np.tile(BASE_GREY, (len(F), 1)) if face_colors is None else np.asarray(face_colors, float)[:, :3]
    fc = np.clip(base * shade[:, None], 0, 1)
    polys = [tri[:, :, :2]]
    depth = [tri[:, :, 2].mean(axis=1)]
    faces_rgba = np.c_[fc, np.full(len(F), mesh_alpha)]
    colors, edges, widths = [faces_rgba], [faces_rgba], [np.full(len(F), 0.15)]
    for c in curves or []:
        pts, col = np.asarray(c[0], dtype=np.float64).reshape(-1, 3), c[1]
        w = c[2] if len(c) > 2 else curve_width
        if len(pts) < 2:
            continue
        q = pts @ R.T
        seg = np.stack([q[:-1], q[1:]], axis=1)
        k = len(seg)
        polys.append(seg[:, :, :2])
        # lift segments slightly towards the viewer so they win against the faces they lie on
        depth.append(seg[:, :, 2].mean(axis=1) + 2e-3 * diag)
        rgba = np.tile(matplotlib.colors.to_rgba(col), (k, 1))
        colors.append(np.zeros((k, 4)))
        edges.append(rgba)
        widths.append(np.full(k, w))
    depth = np.concatenate(depth)
    order = np.argsort(depth, kind="stable")
    # triangles (3 points) and segments (2 points) in one collection: pad segments to 3 points
    allp = [p if p.shape[1] == 3 else np.concatenate([p, p[:, -1:]], axis=1) for p in polys]
    allp = np.concatenate(allp)[order]
    coll = PolyCollection(allp, facecolors=np.concatenate(colors)[order],
                          edgecolors=np.concatenate(edges)[order],
                          linewidths=np.concatenate(widths)[order], closed=False, antialiased=True)
    ax.add_collection(coll)
    lo, hi = P[:, :2].min(axis=0), P[:, :2].max(axis=0)
    pad = 0.03 * float(np.max(hi - lo) or 1.0)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def wireframe_curves(wf, V, sharp_color=SHARP_RED, smooth_color=SMOOTH_BLUE, width=1.6):
    """``curves`` argument for :func:`render_mesh` from a Wireframe: sharp segments red, others blue."""
    V = np.asarray(V)
    return [(V[c.vertices], sharp_color if c.sharp else smooth_color, width) for c in wf.curves]


def save_figure(fig, path: str | os.PathLike, dpi: int = 110):
    """Atomically write a figure as PNG and close it."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return atomic_write(path, buf.getvalue())


def mesh_png(path, V, F, face_colors=None, curves=None, view=DEFAULT_VIEW, title=None, size=(5, 5)):
    """One-panel picture of a mesh (previews, ``swfg extract --png``)."""
    fig, ax = plt.subplots(figsize=size)
    render_mesh(ax, V, F, face_colors=face_colors, curves=curves, view=view, title=title)
    return save_figure(fig, path)
