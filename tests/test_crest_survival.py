"""Crest lines against the merge's near-duplicate step (issue #16 item 2), on a shape whose answer
is known: a Gaussian ring ridge on an annulus, one patch inside a circle concentric with it.

Both tests failed before the tolerance was bounded by the scoring τ (``MergeParams.dup_tol_max``):
on a coarse mesh the tolerance raised to 2.5 mean edges (0.085) removed the ridge although the
nearest boundary is 0.06 away; on a fine mesh the 0.01 floor kept the ridge as a second curve 0.015
beside the boundary, where the scoring (τ = 0.02) sees one.
"""
from __future__ import annotations

import numpy as np
import pytest

from swfg.curvature import curvature
from swfg.merge import invariant_violations
from swfg.mesh import Topology, normalize, validate
from swfg.params import from_dict
from swfg.pipeline import SWFGParams, complete
from swfg.search import Candidate


def annulus_ridge(dr, r_in=0.05, r_out=0.35, r0=0.2, h=0.04, sigma=0.04):
    """An annulus r_in ≤ r ≤ r_out, rings every ``dr`` (staggered: near-equilateral triangles),
    lifted by a Gaussian ridge z = h exp(-(r - r0)² / 2σ²): one ridge crest line, the circle
    r = r0, on a vertex ring. Returns normalised (V, F) and the ring radii (normalised)."""
    nr = int(round((r_out - r_in) / dr))
    m = int(round(2 * np.pi * r0 / dr))
    r = r_in + dr * np.arange(nr + 1)
    t = 2 * np.pi * np.arange(m) / m
    R, T = np.meshgrid(r, t, indexing="ij")
    T = T + (np.arange(nr + 1)[:, None] % 2) * (np.pi / m)
    Z = h * np.exp(-(R - r0) ** 2 / (2 * sigma ** 2))
    V = np.c_[(R * np.cos(T)).ravel(), (R * np.sin(T)).ravel(), Z.ravel()]
    idx = np.arange((nr + 1) * m).reshape(nr + 1, m)
    a, b = idx[:-1], np.roll(idx[:-1], -1, axis=1)
    c, d = idx[1:], np.roll(idx[1:], -1, axis=1)
    even = (np.arange(nr)[:, None] % 2 == 0)[..., None]
    f1 = np.where(even, np.stack([a, b, c], -1), np.stack([a, b, d], -1))
    f2 = np.where(even, np.stack([b, d, c], -1), np.stack([a, d, c], -1))
    F = np.r_[f1.reshape(-1, 3), f2.reshape(-1, 3)]
    V, F, _ = validate(V, F, "annulus")
    V, T_ = normalize(V)
    return V, F, r * T_[0, 0]


def ring_case(dr, rings_out):
    """Mesh, curvature and labels: patch 0 inside the ring ``rings_out`` rings outside the
    ridge, patch 1 outside it. Returns (V, topo, curv, labels, radius per vertex, ridge radius,
    boundary radius)."""
    V, F, radii = annulus_ridge(dr)
    topo = Topology(V, F)
    curv = curvature(topo)
    r = np.hypot(V[:, 0], V[:, 1])
    r0 = r[np.argmax(V[:, 2])]
    k0 = int(np.argmin(np.abs(radii - r0)))
    rb = radii[k0 + rings_out]
    rc = np.hypot(*topo.face_centroids[:, :2].T)
    labels = (rc > rb).astype(np.int64)
    return V, topo, curv, labels, r, r0, rb


def wireframe_curves(topo, curv, labels):
    """SWFG's features and merge on the patch ``labels``: (curves, stats)."""
    cand = complete(topo, curv, SWFGParams(), Candidate(n=0, raw=labels, labels=labels, curves=[], stats={}))
    return cand.curves, cand.stats


def _length(V, curves):
    return sum(float(np.linalg.norm(np.diff(V[c.vertices], axis=0), axis=1).sum()) for c in curves)


def test_crest_line_inside_one_smooth_patch_survives_to_the_wireframe():
    # coarse (840 triangles, mean edge ~0.034): the nearest boundary, the patch's own, is 0.06 away
    V, topo, curv, labels, r, r0, rb = ring_case(0.03, 2)
    assert rb - r0 > 0.05
    curves, stats = wireframe_curves(topo, curv, labels)
    assert invariant_violations(curves, topo) == []
    assert stats["dup_tol_used"] <= 0.02 + 1e-12  # bounded by the scoring τ
    ridge = [c for c in curves if c.stage == "crest" and np.abs(r[c.vertices] - r0).max() < 0.015]
    # the whole ring ridge (2π r0), as crest curves
    assert _length(V, ridge) > 0.95 * 2 * np.pi * r0
    assert stats["dup_dropped_near_boundary"] == 0
    # the counts add up: kept by β = dropped by the merge + kept by the merge
    assert stats["n_crest_kept"] == stats["n_chains_dropped"] + stats["dup_chains_kept"]


def test_crest_line_on_a_patch_boundary_is_merged_into_it_not_kept_twice():
    # fine (30k triangles, mean edge ~0.006): the boundary circle is 3 rings (0.015) outside the
    # ridge, closer than the scoring τ: one curve there, the boundary
    V, topo, curv, labels, r, r0, rb = ring_case(0.005, 3)
    assert 0.01 < rb - r0 < 0.02
    curves, stats = wireframe_curves(topo, curv, labels)
    assert invariant_violations(curves, topo) == []
    boundary = [c for c in curves if c.stage == "boundary" and np.abs(r[c.vertices] - rb).max() < 0.01]
    assert _length(V, boundary) > 0.95 * 2 * np.pi * rb
    doubling = [c for c in curves if c.stage != "boundary" and np.abs(r[c.vertices] - r0).min() < 0.005]
    assert _length(V, doubling) < 0.05, "the ridge is kept beside the boundary it doubles"
    assert stats["n_crest_kept"] >= 1 and stats["dup_dropped_near_boundary"] >= 1


@pytest.mark.parametrize("dup_tol_max, expected", [(None, 0.085), (0.02, 0.02), (0.1, 0.085)])
def test_tolerance_is_the_edge_raise_bounded_by_dup_tol_max(dup_tol_max, expected):
    V, F, _ = annulus_ridge(0.03)
    topo = Topology(V, F)
    p = from_dict(SWFGParams, {"merge": {"dup_tol": 0.01, "dup_tol_max": dup_tol_max}}).merge
    raised = 2.5 * topo.edge_lengths.mean()
    assert p.tolerance(topo) == pytest.approx(min(raised, dup_tol_max or np.inf))
    assert p.tolerance(topo) == pytest.approx(expected, abs=0.005)
