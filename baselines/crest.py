"""Crest-line baseline (Yoshizawa et al. 2005 style): ridges and valleys of the whole mesh.

Curvature from the cubic fit (:mod:`swfg.curvature`), crest lines traced across triangles
(:mod:`swfg.crest`), weak lines removed by a strength filter (Ohtake's ∫|k| ds ≥ T by default, or
the paper's β reading), then the snapped mesh-edge paths are merged into one edge set and
re-chained so curves meet only at endpoints (two lines through one vertex are split there).
Each curve keeps the exact sub-edge polyline of its source line in ``points``.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from swfg import crest as crest_mod
from swfg import wireframe as wfm
from swfg.curvature import curvature
from swfg.mesh import Topology
from swfg.params import check, is_number

FILTERS = ("ohtake", "beta", "none")


@dataclass
class CrestParams:
    """filter: "ohtake" (keep ∫|k| ds ≥ T), "beta" (keep ∫C_r ds ≥ β·l_ref·diagonal, β the mean
    RMS curvature of the mesh, Eq. 10) or "none"; T: Ohtake threshold (dimensionless, since
    ∫|k| ds is scale-free); l_ref: β-filter reference length as a fraction of the diagonal;
    kinds: "ridge" and/or "valley"; min_length: curves shorter than this fraction of the diagonal
    are dropped after splitting; refine_normal: see :func:`swfg.curvature.curvature`."""

    filter: str = "ohtake"
    T: float = 1.0
    l_ref: float = 0.05
    kinds: tuple[str, ...] = crest_mod.KINDS
    min_length: float = 0.01
    refine_normal: bool = True

    def __post_init__(self):
        check(self.filter in FILTERS, "crest", "filter", self.filter, f"one of {FILTERS}")
        check(is_number(self.T) and self.T >= 0, "crest", "T", self.T, "a finite number >= 0")
        check(is_number(self.l_ref) and self.l_ref >= 0, "crest", "l_ref", self.l_ref, "a finite number >= 0")
        self.kinds = (self.kinds,) if isinstance(self.kinds, str) else tuple(self.kinds)
        check(bool(self.kinds) and set(self.kinds) <= set(crest_mod.KINDS), "crest", "kinds", self.kinds,
              f"a non-empty subset of {crest_mod.KINDS}")
        check(is_number(self.min_length) and 0 <= self.min_length < 1, "crest", "min_length",
              self.min_length, "in [0, 1)")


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
    curves = wfm.split_and_prune(E, topo, 180.0, min_length)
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


def extract(V, F, params: CrestParams, topo: Topology) -> wfm.Wireframe:
    """Crest-line wireframe of a validated, normalised mesh (run through :func:`swfg.methods.run`).

    Parameters
    ----------
    V : (n, 3) float, F : (m, 3) int
    params : CrestParams
    topo : Topology of (V, F)

    Returns
    -------
    Wireframe; ``stats`` has the traced/kept line counts and β.
    """
    t0 = time.perf_counter()
    p = params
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
    stages = {"curvature_s": t1 - t0, "crest_s": t2 - t1, "filter_chain_s": time.perf_counter() - t2}
    return wfm.Wireframe(curves=curves, stats={"n_lines_traced": len(lines), "n_lines_kept": len(kept), "beta": b},
                         timing={"stages": stages})
