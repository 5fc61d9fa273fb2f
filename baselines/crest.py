"""Crest-line baseline (Yoshizawa et al. 2005 style): ridges and valleys of the whole mesh.

Curvature from the cubic fit (:mod:`swfg.curvature`), crest lines traced across triangles
(:mod:`swfg.crest`), weak lines removed by a strength filter (Ohtake's ∫|k| ds ≥ T by default, or
the paper's β reading), then the snapped mesh-edge paths are merged into one edge set and
re-chained so curves meet only at endpoints (two lines through one vertex are split there).
Each curve keeps the exact sub-edge polyline of its source line in ``points``.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np

from swfg import crest as crest_mod
from swfg import wireframe as wfm
from swfg.curvature import curvature
from swfg.mesh import Topology

from .dihedral import is_number, parse_params, split_and_prune

FILTERS = ("ohtake", "beta", "none")


@dataclass
class CrestParams:
    """filter: "ohtake" (keep ∫|k| ds ≥ T), "beta" (keep ∫C_r ds ≥ β·l_ref·diagonal, β the mean
    RMS curvature of the mesh, Eq. 10) or "none"; T: Ohtake threshold (dimensionless, since
    ∫|k| ds is scale-free); l_ref: β-filter reference length as a fraction of the diagonal;
    kinds: "ridge" and/or "valley"; min_length: curves shorter than this fraction of the diagonal
    are dropped after splitting; refine_normal: see :func:`swfg.curvature.curvature`;
    sharp_angle_deg: threshold of the curves' ``sharp`` flag (DESIGN.md §6)."""

    filter: str = "ohtake"
    T: float = 1.0
    l_ref: float = 0.05
    kinds: tuple = ("ridge", "valley")
    min_length: float = 0.01
    refine_normal: bool = True
    sharp_angle_deg: float = 30.0

    def __post_init__(self):
        if self.filter not in FILTERS:
            raise ValueError(f"crest: filter must be one of {FILTERS}, got {self.filter!r}")
        if not (is_number(self.T) and self.T >= 0):
            raise ValueError(f"crest: T must be a finite number >= 0, got {self.T!r}")
        if not (is_number(self.l_ref) and self.l_ref >= 0):
            raise ValueError(f"crest: l_ref must be a finite number >= 0, got {self.l_ref!r}")
        kinds = (self.kinds,) if isinstance(self.kinds, str) else tuple(self.kinds)
        if not kinds or any(k not in crest_mod.KINDS for k in kinds):
            raise ValueError(f"crest: kinds must be a non-empty subset of {crest_mod.KINDS}, got {self.kinds!r}")
        self.kinds = kinds
        if not (is_number(self.min_length) and 0 <= self.min_length < 1):
            raise ValueError(f"crest: min_length must be in [0, 1), got {self.min_length!r}")
        if not (is_number(self.sharp_angle_deg) and 0 < self.sharp_angle_deg < 180):
            raise ValueError(f"crest: sharp_angle_deg must be in (0, 180), got {self.sharp_angle_deg!r}")


def _piece_points(line, chain):
    """The part of ``line.points`` between the snapped ends of ``chain`` (None if ambiguous)."""
    pv = line.point_vertices
    if pv is None:
        return None
    if len(chain) == len(line.vertices) and np.array_equal(chain, line.vertices):
        return line.points
    i = np.flatnonzero(pv == chain[0])
    j = np.flatnonzero(pv == chain[-1])
    if len(i) == 0 or len(j) == 0 or chain[0] == chain[-1]:
        return None
    a, b = int(i[0]), int(j[-1])
    if a <= b:
        return line.points[a:b + 1]
    a, b = int(i[-1]), int(j[0])
    return line.points[b:a + 1][::-1]


def lines_to_curves(lines, topo, min_length=0.0) -> list:
    """Snapped crest lines → feature curves that meet only at endpoints, with exact points.

    Parameters
    ----------
    lines : list of swfg.crest.CrestLine
    topo : Topology
    min_length : drop curves shorter than this fraction of the diagonal

    Returns
    -------
    list of swfg.wireframe.Curve (kind "feature")
    """
    segs, owner = [], []
    for i, ln in enumerate(lines):
        if len(ln.vertices) >= 2:
            e = np.stack([ln.vertices[:-1], ln.vertices[1:]], axis=1)
            segs.append(e)
            owner.append(np.full(len(e), i))
    if not segs:
        return []
    E = np.sort(np.concatenate(segs), axis=1)
    own = np.concatenate(owner)
    curves = split_and_prune(E, topo, 180.0, min_length)
    # first line owning each undirected edge
    key = E[:, 0] * len(topo.V) + E[:, 1]
    order = np.lexsort((own, key))
    ukey, first = np.unique(key[order], return_index=True)
    uown = own[order][first]
    for c in curves:
        k0 = min(c.vertices[0], c.vertices[1]) * len(topo.V) + max(c.vertices[0], c.vertices[1])
        src = lines[int(uown[np.searchsorted(ukey, k0)])]
        c.points = _piece_points(src, c.vertices)
    return curves


def extract(V, F, params=None, topo: Topology | None = None) -> wfm.Wireframe:
    """Crest-line wireframe of a validated, normalised mesh.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    params : dict of :class:`CrestParams` fields (or an instance, or None)
    topo : optional prebuilt Topology of (V, F)

    Returns
    -------
    Wireframe with method "crest"; ``stats`` adds the traced/kept line counts and β.
    """
    t0 = time.perf_counter()
    p = parse_params(params, CrestParams)
    topo = Topology(V, F) if topo is None else topo
    curv = curvature(topo, refine_normal=p.refine_normal)
    t1 = time.perf_counter()
    lines = crest_mod.crest_lines(topo, curv, kinds=p.kinds)
    t2 = time.perf_counter()
    b = crest_mod.beta(curv)
    if p.filter == "ohtake":
        kept = crest_mod.filter_ohtake(lines, p.T)
    elif p.filter == "beta":
        kept = crest_mod.filter_beta(lines, b, p.l_ref, topo.diagonal)
    else:
        kept = lines
    curves = lines_to_curves(kept, topo, p.min_length)
    wfm.classify_sharp(curves, topo, p.sharp_angle_deg)
    t3 = time.perf_counter()
    params_out = asdict(p)
    params_out["kinds"] = list(p.kinds)
    wf = wfm.Wireframe(curves=curves, method="crest", params=params_out, mesh=wfm.mesh_info(topo.V, topo.F))
    wf.stats.update({"n_lines_traced": len(lines), "n_lines_kept": len(kept), "beta": b})
    wfm.compute_stats(wf, topo.V)
    wf.timing = {"total_s": time.perf_counter() - t0,
                 "stages": {"curvature_s": t1 - t0, "crest_s": t2 - t1, "filter_chain_s": t3 - t2}}
    return wf
