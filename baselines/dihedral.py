"""Dihedral-angle baseline: sharp mesh edges chained into curves.

Edges whose |signed dihedral| reaches ``angle_deg`` (optionally plus the mesh's open boundary)
are chained between junctions (graph degree ≠ 2), endpoints and *corners* (chain vertices where
the polyline turns by more than ``corner_angle_deg``); chains shorter than ``min_length`` × the
bounding-box diagonal are dropped. The simplest peer of SWFG and the DFN-style methods.
"""
from __future__ import annotations

import numbers
import time
from dataclasses import asdict, dataclass, fields

import numpy as np

from swfg import graph
from swfg import wireframe as wfm
from swfg.mesh import Topology


def is_number(v) -> bool:
    """A real, finite number (bools refused: ``True`` is not an angle)."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and bool(np.isfinite(v))


@dataclass
class DihedralParams:
    """angle_deg: sharp-edge threshold on |dihedral| (degrees, in (0, 180));
    corner_angle_deg: a chain is split where it turns by more than this (degrees, in (0, 180]; 180
    disables corners); min_length: chains shorter than this fraction of the diagonal are dropped;
    include_boundary: add the mesh's open-boundary edges; sharp_angle_deg: threshold of the
    curves' ``sharp`` flag (DESIGN.md §6)."""

    angle_deg: float = 30.0
    corner_angle_deg: float = 60.0
    min_length: float = 0.01
    include_boundary: bool = True
    sharp_angle_deg: float = 30.0

    def __post_init__(self):
        for name in ("angle_deg", "sharp_angle_deg"):
            v = getattr(self, name)
            if not (is_number(v) and 0 < v < 180):
                raise ValueError(f"dihedral: {name} must be in (0, 180) degrees, got {v!r}")
        if not (is_number(self.corner_angle_deg) and 0 < self.corner_angle_deg <= 180):
            raise ValueError(f"dihedral: corner_angle_deg must be in (0, 180], got {self.corner_angle_deg!r}")
        if not (is_number(self.min_length) and 0 <= self.min_length < 1):
            raise ValueError(f"dihedral: min_length must be in [0, 1), got {self.min_length!r}")


def parse_params(params, cls):
    """``cls`` from a dict (or an instance, or None), refusing unknown keys by name."""
    if params is None:
        return cls()
    if isinstance(params, cls):
        return params
    if not isinstance(params, dict):
        raise ValueError(f"{cls.__name__}: params must be a dict, got {type(params).__name__}")
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(params) - known)
    if unknown:
        raise ValueError(f"{cls.__name__}: unknown parameter(s) {unknown}; known: {sorted(known)}")
    return cls(**params)


def corners(chain_list, V, corner_angle_deg: float) -> np.ndarray:
    """Interior chain vertices where the turning angle between the incoming and outgoing edge
    exceeds ``corner_angle_deg``; for closed chains the start vertex is tested too.

    Parameters
    ----------
    chain_list : list of (vertices, closed) from :func:`swfg.graph.chains`
    V : (n, 3)

    Returns
    -------
    (c,) int64 vertex ids
    """
    if corner_angle_deg >= 180 or not chain_list:
        return np.empty(0, dtype=np.int64)
    prev, mid, nxt = [], [], []
    for c, closed in chain_list:
        if closed:  # c[0] == c[-1]: wrap around so the start vertex is tested as well
            ring = c[:-1]
            prev.append(np.roll(ring, 1)), mid.append(ring), nxt.append(np.roll(ring, -1))
        elif len(c) >= 3:
            prev.append(c[:-2]), mid.append(c[1:-1]), nxt.append(c[2:])
    if not mid:
        return np.empty(0, dtype=np.int64)
    p, m, n = (np.concatenate(x) for x in (prev, mid, nxt))
    a, b = V[m] - V[p], V[n] - V[m]
    cos = np.einsum("ij,ij->i", a, b) / np.maximum(np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1), 1e-300)
    return np.unique(m[cos < np.cos(np.radians(corner_angle_deg))])


def split_and_prune(edges, topo, corner_angle_deg, min_length, kind="feature"):
    """Chain ``edges``, split at junctions and corners, drop chains shorter than
    ``min_length * topo.diagonal``. Returns a list of :class:`swfg.wireframe.Curve`."""
    first = graph.chains(edges)
    brk = corners(first, topo.V, corner_angle_deg)
    curves = wfm.curves_from_edges(edges, kind=kind, breaks=brk) if len(brk) else \
        [wfm.Curve(v, kind=kind) for v, _ in first]
    V = topo.V
    bar = min_length * topo.diagonal
    return [c for c in curves if np.linalg.norm(np.diff(V[c.vertices], axis=0), axis=1).sum() >= bar]


def extract(V, F, params=None, topo: Topology | None = None) -> wfm.Wireframe:
    """Sharp-edge wireframe of a validated, normalised mesh.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    params : dict of :class:`DihedralParams` fields (or an instance, or None for the defaults)
    topo : optional prebuilt Topology of (V, F)

    Returns
    -------
    Wireframe with method "dihedral", feature curves flagged sharp, stats and timing.
    """
    t0 = time.perf_counter()
    p = parse_params(params, DihedralParams)
    topo = Topology(V, F) if topo is None else topo
    sel = np.abs(topo.dihedral) >= np.radians(p.angle_deg)
    if p.include_boundary:
        sel |= topo.edge_face_count == 1
    t1 = time.perf_counter()
    curves = split_and_prune(topo.edges[sel], topo, p.corner_angle_deg, p.min_length)
    wfm.classify_sharp(curves, topo, p.sharp_angle_deg)
    t2 = time.perf_counter()
    wf = wfm.Wireframe(curves=curves, method="dihedral", params=asdict(p), mesh=wfm.mesh_info(topo.V, topo.F))
    wf.stats["n_sharp_edges"] = int(sel.sum())
    wfm.compute_stats(wf, topo.V)
    wf.timing = {"total_s": time.perf_counter() - t0,
                 "stages": {"dihedral_s": t1 - t0, "chain_s": t2 - t1}}
    return wf
