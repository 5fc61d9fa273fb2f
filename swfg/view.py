"""``swfg view OUT.wire.json``: a self-contained, rotatable 3D page of a mesh and its wireframe.

One HTML file with plotly.js embedded (works offline, from ``file://``): the mesh as one
``Mesh3d`` (light grey, or patch colours from ``*.patches.npz``) and the curves as two line
traces, sharp in red and the others in blue, each a single NaN-separated polyline so that
thousands of curves cost two WebGL draws. Coordinates go into the page as float32 (plotly
encodes numpy arrays as base64 typed arrays), face indices as uint16/int32 and patch labels as
one per-face ``intensity`` with a discrete colour scale: a 52k-triangle page (the tap stand-in
with 44 patches) is 5.9 MB, 4.8 MB of it plotly.js, and is written in about 0.3 s.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from .io import atomic_write

BASE_GREY = "rgb(199,204,212)"  # swfg.render.BASE_GREY
SHARP_RED = "rgb(217,20,20)"
SMOOTH_BLUE = "rgb(26,64,217)"
#: curves are lifted off the surface along the vertex normal by this fraction of the bounding-box
#: diagonal, so the surface does not hide (z-fight with) lines drawn exactly on it
LIFT = 2e-3


def _index_dtype(n: int):
    return np.uint16 if n <= np.iinfo(np.uint16).max else np.int32


def _polyline(V, curves) -> np.ndarray:
    """(k, 3) float32: the curves' vertex chains one after another, a NaN row between two."""
    if not curves:
        return np.empty((0, 3), np.float32)
    gap = np.full((1, 3), np.nan)
    parts = []
    for c in curves:
        parts += [V[c.vertices], gap]
    return np.concatenate(parts[:-1]).astype(np.float32)


def _patch_colorscale(k: int):
    """Discrete plotly colour scale: with cmin -0.5 and cmax k - 0.5, label i lands in the middle
    of band i, which has swfg.render.patch_colors' colour i."""
    from .render import patch_colors

    rgb = np.round(patch_colors(np.arange(k)) * 255).astype(int)
    scale = []
    for i, (r, g, b) in enumerate(rgb):
        colour = f"rgb({r},{g},{b})"
        scale += [[i / k, colour], [(i + 1) / k, colour]]
    return scale


def default_title(wf, name: str | None = None) -> str:
    n, n_sharp = len(wf.curves), sum(bool(c.sharp) for c in wf.curves)
    head = f"{name} ({wf.method})" if name and wf.method else (name or wf.method or "wireframe")
    return f"{head}: {n} curves, {n_sharp} sharp (red), {n - n_sharp} non-sharp (blue)"


def figure(V, F, wf, labels=None, title: str | None = None, decimals: int = 5) -> dict:
    """The plotly figure of :func:`view_html` as a plain dict (a mesh trace, then the sharp and
    the non-sharp lines). A dict, not a ``plotly.graph_objects.Figure``: building and validating
    the Figure took ~2 s per page, ten times the rest; ``go.Figure(figure(...))`` validates it
    (the tests do)."""
    from .mesh import Topology

    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    diag = float(np.linalg.norm(V.max(0) - V.min(0))) if len(V) else 1.0
    Vr = np.round(V, decimals).astype(np.float32)
    idx = F.astype(_index_dtype(len(V)))
    mesh = dict(type="mesh3d", x=Vr[:, 0], y=Vr[:, 1], z=Vr[:, 2], i=idx[:, 0], j=idx[:, 1],
                k=idx[:, 2], flatshading=True, hoverinfo="skip", showlegend=True,
                lighting=dict(ambient=0.75, diffuse=0.45, specular=0.05, roughness=0.9),
                lightposition=dict(x=1e5, y=-1e5, z=1e5))
    if labels is None:
        mesh.update(color=BASE_GREY, name=f"mesh ({len(F)} triangles)")
    else:
        labels = np.asarray(labels, dtype=np.int64)
        if labels.shape != (len(F),):
            raise ValueError(f"patch labels have shape {labels.shape}, the mesh has {len(F)} faces")
        k = int(labels.max()) + 1 if len(labels) else 1
        mesh.update(intensity=labels.astype(_index_dtype(k)), intensitymode="cell",
                    colorscale=_patch_colorscale(k), cmin=-0.5, cmax=k - 0.5, showscale=False,
                    name=f"{k} patches ({len(F)} triangles)")
    traces = [mesh]
    # lift the curves off the surface (see LIFT); vertex normals of the mesh itself
    Vl = V + LIFT * diag * Topology(V, F).vertex_normals if len(F) else V
    Vl = np.round(Vl, decimals)
    for sharp, colour, name in ((True, SHARP_RED, "sharp"), (False, SMOOTH_BLUE, "non-sharp")):
        curves = [c for c in wf.curves if bool(c.sharp) == sharp and len(c.vertices) >= 2]
        P = _polyline(Vl, curves)
        traces.append(dict(type="scatter3d", x=P[:, 0], y=P[:, 1], z=P[:, 2], mode="lines",
                           connectgaps=False, line=dict(color=colour, width=4), hoverinfo="skip",
                           name=f"{name} curves ({len(curves)})"))
    hidden = dict(visible=False, showbackground=False)
    layout = dict(title=dict(text=default_title(wf) if title is None else title, x=0.02, font=dict(size=14)),
                  scene=dict(xaxis=hidden, yaxis=hidden, zaxis=hidden, aspectmode="data",
                             camera=dict(eye=dict(x=1.5, y=-1.5, z=0.9))),
                  legend=dict(x=0.01, y=0.95), margin=dict(l=0, r=0, t=40, b=0),
                  paper_bgcolor="white")
    return dict(data=traces, layout=layout)


def view_html(V, F, wf, out_path, labels=None, title: str | None = None, decimals: int = 5) -> Path:
    """Write a self-contained interactive HTML page of the mesh ``(V, F)`` with the wireframe
    ``wf`` (sharp curves red, others blue) and return its path (written atomically).

    ``labels`` (per-face patch ids) colour the mesh by patch; coordinates are rounded to
    ``decimals`` and stored as float32. plotly.js is embedded, so the page needs no network.
    """
    import plotly.io as pio
    from _plotly_utils.utils import to_typed_array_spec  # what plotly's validators use

    fig = figure(V, F, wf, labels=labels, title=title, decimals=decimals)
    # numpy arrays as base64 typed arrays (validation, skipped here, would do it)
    fig["data"] = [{k: to_typed_array_spec(v) if isinstance(v, np.ndarray) else v for k, v in t.items()}
                   for t in fig["data"]]
    html = pio.to_html(fig, validate=False, include_plotlyjs=True, full_html=True,
                       config={"displaylogo": False}, default_width="100%", default_height="100vh")
    # no body margin: the plot fills the window without scrollbars
    html = html.replace("<body>", '<body style="margin:0">', 1)
    return atomic_write(out_path, html)


# --------------------------------------------------------------------------------------------
# files: `swfg view` and the workflow's view rule


def _mesh_beside(wire: Path) -> Path:
    """The mesh a wireframe was made on: ``swfg extract``'s OUT.mesh.ply beside OUT.wire.json,
    else the workflow's results/meshes/{model}.ply for results/wireframes/{method}/{model}.wire.json."""
    base = wire.name.removesuffix(".json").removesuffix(".wire")
    sibling = wire.with_name(base + ".mesh.ply")
    workflow = wire.parent.parent.parent / "meshes" / f"{base}.ply"
    if not sibling.exists() and wire.parent.parent.name == "wireframes" and workflow.exists():
        return workflow
    return sibling


def view_files(wire, out, mesh=None, patches=None, title: str | None = None) -> Path:
    """Read ``wire`` (and its mesh, checked by sha256; optional patch labels) and write ``out``."""
    from . import wireframe as wfm
    from .evaluate import check_same_mesh
    from .mesh import load_mesh

    wire = Path(wire)
    wf = wfm.read(wire)
    mesh = Path(mesh) if mesh else _mesh_beside(wire)
    if not mesh.exists():
        raise FileNotFoundError(f"{wire}: its mesh {mesh} does not exist; pass it with --mesh "
                                "(`swfg extract` writes OUT.mesh.ply beside OUT.wire.json)")
    V, F, _ = load_mesh(mesh, repair=False)  # exactly the mesh the wireframe indexes
    try:
        check_same_mesh(V, F, wf.mesh, f"{wire}: wireframe")
    except ValueError as exc:
        raise ValueError(f"{exc} ({mesh})") from None
    labels = None
    if patches:
        try:
            labels = np.load(patches)["labels"]
        except (OSError, ValueError, KeyError) as exc:
            raise ValueError(f"{patches}: unreadable patch labels ({exc})") from None
    title = default_title(wf, wire.name.removesuffix(".json").removesuffix(".wire")) if title is None else title
    return view_html(V, F, wf, out, labels=labels, title=title)


def stage(job: dict) -> None:
    """Workflow job (:data:`swfg.harness.jobs.JOBS` ``view``): inputs wire, mesh (+ patches), output html."""
    i = job["input"]
    patches = i.get("patches") or None
    if isinstance(patches, list):  # the rule's input function gives [] or [path]
        patches = patches[0] if patches else None
    out = view_files(i["wire"], job["output"]["html"], mesh=i["mesh"], patches=patches)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.2f} MB)", flush=True)


def add_view_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    parser.add_argument("wire", metavar="OUT.wire.json", help="wireframe JSON (swfg extract / the workflow)")
    parser.add_argument("-o", "--output", default=None, metavar="PAGE.html",
                        help="page to write (default: OUT.html beside the wireframe)")
    parser.add_argument("--mesh", default=None, metavar="MESH.ply",
                        help="the mesh the wireframe indexes (default: OUT.mesh.ply beside it, or the "
                             "workflow's results/meshes/{model}.ply)")
    parser.add_argument("--patches", default=None, metavar="X.patches.npz",
                        help="colour the mesh by these patch labels")
    parser.add_argument("--title", default=None, help="page title (default: method and curve counts)")
    return parser


def cli_view(args) -> int:
    wire = Path(args.wire)
    out = Path(args.output) if args.output else wire.with_name(
        wire.name.removesuffix(".json").removesuffix(".wire") + ".html")
    out = view_files(wire, out, mesh=args.mesh, patches=args.patches, title=args.title)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.2f} MB); open it in a browser")
    return 0
