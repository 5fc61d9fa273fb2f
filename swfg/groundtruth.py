"""Ground-truth feature curves from a B-rep mesh (DESIGN.md §4, ``*.gt.json``).

Every B-rep edge of a CAD model, meshed by :mod:`swfg.cad`, is a chain of mesh vertices. It is
``sharp`` when the median |dihedral| along its mesh edges is ≥ ``sharp_angle`` (the same rule as
wireframe curves, DESIGN.md §6) and a ``seam`` when it bounds a single surface (the parametric
seam of a cylinder, sphere, torus or revolved surface: ``gmsh.model.getAdjacencies`` lists that one
surface once, checked on all four). A B-rep edge on an open mesh boundary is ``boundary``, not a
seam. Degenerate B-rep edges (poles, revolution axes) have no mesh edges and are not curves.

The curves index the *final* mesh (validated, normalised). :func:`remap_vertices` carries vertex ids
across :func:`swfg.mesh.validate`'s repairs and fails loudly when a curve vertex was dropped.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .io import read_json, write_json
from .mesh import Topology
from .wireframe import mesh_info

FORMAT = "swfg-groundtruth/1"


def remap_vertices(V_old, V_new, name="<mesh>") -> np.ndarray:
    """Index map old → new for a mesh whose vertices were merged / dropped by
    :func:`swfg.mesh.validate` (coordinates unchanged; merging is by exact equality).

    Parameters
    ----------
    V_old : (n, 3) float
    V_new : (n', 3) float, every row equal to some row of ``V_old``

    Returns
    -------
    (n,) int64, ``-1`` for old vertices with no counterpart (dropped as unreferenced).
    """
    V_old = np.ascontiguousarray(V_old, dtype=np.float64)
    V_new = np.ascontiguousarray(V_new, dtype=np.float64)
    both = np.concatenate([V_new, V_old])
    _, inv = np.unique(both, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    slot = np.full(inv.max() + 1, -1, dtype=np.int64)
    slot[inv[: len(V_new)][::-1]] = np.arange(len(V_new))[::-1]
    if (slot[inv[: len(V_new)]] != np.arange(len(V_new))).any():
        raise ValueError(f"{name}: final mesh has duplicate vertices; cannot remap ground truth")
    return slot[inv[len(V_new):]]


def remap_curves(curves, V_old, V_new, name="<mesh>") -> list[dict]:
    """Copy of cad ``curves`` (``{"tag", "vertices", "surfaces"}``) with vertex ids mapped from
    ``V_old`` to ``V_new``; raises ValueError when a curve vertex has no counterpart."""
    m = remap_vertices(V_old, V_new, name)
    if len(m) and (m < 0).all():
        raise ValueError(f"{name}: no vertex of the CAD mesh is in the final mesh (normalised "
                         f"already?): remap the curves between validate and normalize")
    out = []
    for c in curves:
        v = m[np.asarray(c["vertices"], dtype=np.int64)]
        if (v < 0).any():
            raise ValueError(f"{name}: B-rep edge {c['tag']} uses a vertex removed by mesh repair")
        out.append({**c, "vertices": v})
    return out


def from_cad(cadmesh_or_curves, V, F, sharp_angle: float = 30.0, topo: Topology | None = None,
             name="<mesh>") -> dict:
    """Ground-truth dict for the mesh ``(V, F)``.

    Parameters
    ----------
    cadmesh_or_curves : :class:`swfg.cad.CadMesh` or its ``curves`` list. Vertex ids must index
        ``V``; a CadMesh whose faces differ from ``F`` (repaired by validate) is remapped by
        coordinates, which needs ``V`` not yet normalised.
    V : (n, 3) float, F : (m, 3) int — the final mesh
    sharp_angle : degrees

    Returns
    -------
    dict ``{"format", "mesh", "params", "curves": [{"tag", "vertices", "closed", "sharp", "seam",
    "boundary", "dihedral_deg", "surfaces"}]}``

    Raises
    ------
    ValueError
        a curve vertex out of range or two consecutive chain vertices that are not a mesh edge.
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    curves = getattr(cadmesh_or_curves, "curves", cadmesh_or_curves)
    if hasattr(cadmesh_or_curves, "F"):
        cm = cadmesh_or_curves
        if cm.F.shape != F.shape or not np.array_equal(cm.F, F):
            curves = remap_curves(curves, cm.V, V, name)
    topo = topo if topo is not None else Topology(V, F)
    out = []
    for c in curves:
        v = np.asarray(c["vertices"], dtype=np.int64)
        if len(v) < 2 or v.min() < 0 or v.max() >= len(V):
            raise ValueError(f"{name}: B-rep edge {c['tag']} has vertex ids outside the mesh")
        ids = topo.edge_ids(np.stack([v[:-1], v[1:]], axis=1))
        if (ids < 0).any():
            raise ValueError(f"{name}: B-rep edge {c['tag']} is not a mesh-edge path "
                             f"(ground truth does not index this mesh)")
        dih = float(np.degrees(np.median(np.abs(topo.dihedral[ids]))))
        boundary = bool((topo.edge_face_count[ids] == 1).any())
        surfaces = sorted({int(s) for s in c.get("surfaces", [])})
        out.append({"tag": int(c["tag"]), "vertices": v, "closed": bool(len(v) > 2 and v[0] == v[-1]),
                    "sharp": bool(dih >= sharp_angle), "seam": bool(len(surfaces) == 1 and not boundary),
                    "boundary": boundary, "dihedral_deg": round(dih, 6), "surfaces": surfaces})
    return {"format": FORMAT, "mesh": mesh_info(V, F), "params": {"sharp_angle": float(sharp_angle)},
            "curves": out}


def summary(gt: dict) -> dict:
    """Counts: ``n_gt_curves``, ``n_sharp``, ``n_seam``, ``n_boundary``."""
    cs = gt["curves"]
    return {"n_gt_curves": len(cs), "n_sharp": sum(c["sharp"] for c in cs),
            "n_seam": sum(c["seam"] for c in cs), "n_boundary": sum(c.get("boundary", False) for c in cs)}


def write(path: str | os.PathLike, gt: dict) -> Path:
    """Atomically write ``*.gt.json``."""
    return write_json(path, gt, indent=None)


_KEYS = ("tag", "vertices", "closed", "sharp", "seam", "dihedral_deg")


def read(path: str | os.PathLike, V=None, F=None) -> dict:
    """Read and check ``*.gt.json``; curve ``vertices`` become int64 arrays.

    When ``V, F`` are given the file must describe that mesh (same sizes and hash).

    Raises
    ------
    ValueError naming the file: unreadable JSON, wrong format tag, missing keys, bad vertex ids.
    """
    try:
        d = read_json(path)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: unreadable ground-truth file ({exc})") from None
    if not isinstance(d, dict) or d.get("format") != FORMAT:
        fmt = d.get("format") if isinstance(d, dict) else type(d).__name__
        raise ValueError(f"{path}: not a {FORMAT} file (format={fmt!r})")
    mesh = d.get("mesh")
    if not isinstance(mesh, dict) or not isinstance(d.get("curves"), list) or "n_vertices" not in mesh:
        raise ValueError(f"{path}: ground truth lacks 'mesh' or 'curves'")
    if V is not None and F is not None and mesh != mesh_info(V, F):
        raise ValueError(f"{path}: ground truth is for another mesh ({mesh} vs {mesh_info(V, F)})")
    n = int(mesh["n_vertices"])
    for i, c in enumerate(d["curves"]):
        missing = [k for k in _KEYS if not isinstance(c, dict) or k not in c]
        if missing:
            raise ValueError(f"{path}: curve {i} lacks {missing}")
        try:
            v = np.asarray(c["vertices"], dtype=np.int64).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError(f"{path}: curve {i} has non-integer vertices") from None
        if len(v) < 2 or v.min() < 0 or v.max() >= n:
            raise ValueError(f"{path}: curve {i} has vertex ids outside [0, {n})")
        c["vertices"] = v
    return d
