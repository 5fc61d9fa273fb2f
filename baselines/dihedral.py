"""Dihedral-angle baseline: sharp mesh edges chained into curves.

Edges whose |signed dihedral| reaches ``angle_deg`` (optionally plus the mesh's open boundary)
are chained between junctions (graph degree ≠ 2), endpoints and *corners* (chain vertices where
the polyline turns by more than ``corner_angle_deg``); chains shorter than ``min_length`` × the
bounding-box diagonal are dropped. The simplest peer of SWFG and the DFN-style methods.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from swfg import wireframe as wfm
from swfg.mesh import Topology
from swfg.params import check, is_number


@dataclass
class DihedralParams:
    """angle_deg: sharp-edge threshold on |dihedral| (degrees, in (0, 180));
    corner_angle_deg: a chain is split where it turns by more than this (degrees, in (0, 180]; 180
    disables corners); min_length: chains shorter than this fraction of the diagonal are dropped;
    include_boundary: add the mesh's open-boundary edges."""

    angle_deg: float = 30.0
    corner_angle_deg: float = 60.0
    min_length: float = 0.01
    include_boundary: bool = True

    def __post_init__(self):
        a, c, m = self.angle_deg, self.corner_angle_deg, self.min_length
        check(is_number(a) and 0 < a < 180, "dihedral", "angle_deg", a, "in (0, 180) degrees")
        check(is_number(c) and 0 < c <= 180, "dihedral", "corner_angle_deg", c, "in (0, 180] degrees")
        check(is_number(m) and 0 <= m < 1, "dihedral", "min_length", m, "in [0, 1)")


def extract(V, F, params: DihedralParams, topo: Topology) -> wfm.Wireframe:
    """Sharp-edge wireframe of a validated, normalised mesh (run through :func:`swfg.methods.run`).

    Parameters
    ----------
    V : (n, 3) float, F : (m, 3) int
    params : DihedralParams
    topo : Topology of (V, F)

    Returns
    -------
    Wireframe of feature curves, with the sharp-edge count and stage times.
    """
    t0 = time.perf_counter()
    p = params
    sel = np.abs(topo.dihedral) >= np.radians(p.angle_deg)
    if p.include_boundary:
        sel |= topo.edge_face_count == 1
    t1 = time.perf_counter()
    curves = wfm.split_and_prune(topo.edges[sel], topo, p.corner_angle_deg, p.min_length)
    return wfm.Wireframe(curves=curves, stats={"n_sharp_edges": int(sel.sum())},
                         timing={"stages": {"dihedral_s": t1 - t0, "chain_s": time.perf_counter() - t1}})
