"""Merging patch boundaries and feature chains into one wireframe graph (swfg.merge)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swfg.merge import (EXTENSION, FEATURE, Chain, corner_indices, invariant_violations, merge_wireframe,
                        patch_boundary_edges, remove_near_duplicates, split_at)
from swfg.wireframe import Curve
from shapes import grid, row


def halves(topo, x=0.5):
    """Two patches: faces left / right of x."""
    return (topo.face_centroids[:, 0] > x).astype(np.int64)


def chain(v, kind=FEATURE, strength=1.0):
    return Chain(vertices=np.asarray(v), edge_kind=np.full(len(v) - 1, kind), strength=strength)


def test_patch_boundary_edges_are_the_label_cut_and_the_mesh_boundary():
    topo, idx = grid(10)
    E = patch_boundary_edges(topo, halves(topo))
    inner = E[(topo.V[E, 0] == 0.5).all(axis=1)]
    assert len(inner) == 10  # the cut at x = 0.5
    assert len(E) == 10 + 40  # plus the square's outline


def test_feature_parallel_to_a_boundary_is_dropped_and_a_meeting_one_kept():
    topo, idx = grid(40)
    labels = halves(topo)
    parallel = idx[21, 5:35]  # x = 0.525, one edge from the cut at x = 0.5
    meeting = row(idx, 20, 4, 20)  # y = 0.5, from x = 0.1 to the cut
    res = merge_wireframe(topo, labels, [chain(parallel), chain(meeting)], tol=0.03)
    assert res.stats["n_chains_dropped"] == 1
    feats = [c for c in res.curves if c.kind == "feature"]
    assert len(feats) == 1 and set(feats[0].vertices) == set(meeting)
    assert invariant_violations(res.curves, topo) == []
    # the meeting point is a junction: the cut is split there
    cut = [c for c in res.curves if c.kind == "boundary" and (topo.V[c.vertices, 0] == 0.5).all()]
    assert len(cut) == 2


def test_doubling_run_inside_a_chain_is_cut_out_and_the_pieces_reconnected():
    topo, idx = grid(40)
    labels = halves(topo)
    # comes in along y = 0.25, runs along the cut one edge off it, leaves along y = 0.75
    v = np.r_[row(idx, 10, 4, 21), idx[21, 11:30], idx[21:3:-1, 30]]
    assert (topo.edge_ids(np.stack([v[:-1], v[1:]], 1)) >= 0).all()
    pieces, stats = remove_near_duplicates(topo, np.unique(patch_boundary_edges(topo, labels)), [chain(v)], tol=0.03)
    assert stats["n_duplicate_runs"] == 1 and stats["n_reconnections"] == 2
    assert len(pieces) == 2
    for verts, kinds in pieces:
        assert len(kinds) == len(verts) - 1
        # each piece now ends on the cut (x = 0.5)
        assert np.isclose(topo.V[verts[[0, -1]], 0], 0.5).any()
    res = merge_wireframe(topo, labels, [chain(v)], tol=0.03)
    assert invariant_violations(res.curves, topo) == []
    deg = np.bincount(np.concatenate([c.edges for c in res.curves]).ravel(), minlength=len(topo.V))
    assert deg[v[0]] == 1 and deg[v[-1]] == 1  # the only open ends are the chain's own
    assert ((deg == 1).sum()) == 2


def test_chain_against_chain_keeps_the_stronger():
    topo, idx = grid(40)
    labels = np.zeros(len(topo.F), dtype=np.int64)  # one patch: only the outline is boundary
    strong = row(idx, 20, 8, 32)
    weak = row(idx, 21, 8, 32)
    res = merge_wireframe(topo, labels, [chain(weak, strength=1.0), chain(strong, strength=5.0)], tol=0.03)
    feats = [c for c in res.curves if c.kind == "feature"]
    assert len(feats) == 1 and set(feats[0].vertices) == set(strong)


def test_kind_follows_the_edges_and_extensions_merge_into_their_feature():
    topo, idx = grid(20)
    labels = np.zeros(len(topo.F), dtype=np.int64)
    v = row(idx, 10, 0, 12)
    kinds = np.r_[np.full(3, EXTENSION), np.full(9, FEATURE)]
    res = merge_wireframe(topo, labels, [Chain(v, kinds, 1.0)], tol=0.01)
    inner = [c for c in res.curves if c.kind != "boundary"]
    assert len(inner) == 1 and inner[0].kind == "feature"


def test_corners_of_an_l_and_a_square_and_none_on_a_line():
    topo, idx = grid(20)
    P = topo.V
    line = row(idx, 10, 2, 18)
    ell = np.r_[row(idx, 5, 2, 10), idx[10, 6:15]]
    square = np.r_[idx[4:16, 4], idx[16, 4:16], idx[16:4:-1, 16], idx[4, 16:3:-1]]
    assert square[0] == square[-1]
    c = corner_indices(P, [(line, False), (ell, False), (square, True)], 60.0, 0.1)
    assert len(c[0]) == 0
    assert c[1].tolist() == [8]
    assert sorted(P[square[c[2]], :2].round(3).tolist()) == [[0.2, 0.2], [0.2, 0.8], [0.8, 0.2], [0.8, 0.8]]
    parts = split_at(square, True, c[2])
    assert len(parts) == 4 and all(len(p) == 13 for p in parts)


def test_square_patch_boundary_is_split_at_its_corners():
    topo, idx = grid(20)
    P = topo.face_centroids
    labels = ((P[:, 0] > 0.3) & (P[:, 0] < 0.7) & (P[:, 1] > 0.3) & (P[:, 1] < 0.7)).astype(np.int64)
    res = merge_wireframe(topo, labels, [], tol=0.01, corner_window=0.05)
    inner = [c for c in res.curves if (topo.V[c.vertices, 0] > 0.2).all() and (topo.V[c.vertices, 0] < 0.8).all()]
    assert len(inner) == 4
    assert invariant_violations(res.curves, topo) == []


def test_invariant_violations_detects_crossing_non_edge_and_repeats():
    topo, idx = grid(10)
    a = Curve(row(idx, 5, 0, 10))
    b = Curve(idx[5, 0:11])  # crosses a at (0.5, 0.5), an interior vertex of both
    assert any("meet away" in m for m in invariant_violations([a, b], topo))
    jump = Curve(np.r_[idx[0, 0], idx[2, 0]])
    assert any("mesh-edge" in m for m in invariant_violations([jump], topo))
    rep = Curve(np.r_[idx[0, 0], idx[1, 0], idx[1, 1], idx[1, 0], idx[2, 0]])
    assert any("repeated" in m for m in invariant_violations([rep], topo))
    assert invariant_violations([a], topo) == []


@pytest.mark.parametrize("tol", [0.0, 0.05])
def test_no_chains_gives_the_boundary_network(tol):
    topo, idx = grid(10)
    res = merge_wireframe(topo, halves(topo), [], tol=tol)
    assert {c.kind for c in res.curves} == {"boundary"}
    assert invariant_violations(res.curves, topo) == []


def test_loop_through_a_junction_keeps_the_junction_at_its_ends():
    """A closed feature loop with a tail in the middle of one side: the loop comes out of the
    chaining starting at the junction; splitting it at its corners must not move the junction
    into a curve's interior."""
    topo, idx = grid(20)
    labels = np.zeros(len(topo.F), dtype=np.int64)
    square = np.r_[idx[6:14, 6], idx[14, 6:14], idx[14:6:-1, 14], idx[6, 14:5:-1]]
    tail = idx[10, 6:1:-1]  # from the middle of the bottom side (10, 6) down to y = 0.1
    res = merge_wireframe(topo, labels, [chain(square, strength=2.0), chain(tail)], tol=0.01, corner_window=0.05)
    assert invariant_violations(res.curves, topo) == []
    inner = [c for c in res.curves if c.kind == "feature"]
    assert len(inner) == 6  # four sides, the bottom one in two, + the tail
    ends = np.concatenate([c.vertices[[0, -1]] for c in inner])
    assert (ends == idx[10, 6]).sum() == 3


# --------------------------------------------------------------------------------------------
# provenance (issue #16 item 1)


def test_stage_names_the_step_that_made_a_curve_not_the_majority_kind():
    topo, idx = grid(20)
    labels = np.zeros(len(topo.F), dtype=np.int64)
    v = row(idx, 10, 2, 14)
    kinds = np.r_[np.full(9, EXTENSION), np.full(3, FEATURE)]  # a short crest line, long extension
    res = merge_wireframe(topo, labels, [Chain(v, kinds, 1.0)], tol=0.01)
    inner = [c for c in res.curves if c.stage != "boundary"]
    assert len(inner) == 1 and inner[0].kind == "extension" and inner[0].stage == "crest"
    assert {c.stage for c in res.curves if c.kind == "boundary"} == {"boundary"}


def test_drop_reasons_add_up():
    topo, idx = grid(40)
    labels = halves(topo)
    beside_boundary = idx[21, 5:35]  # one edge from the cut at x = 0.5
    strong, weak = row(idx, 10, 4, 16), row(idx, 11, 4, 16)  # the weak one doubles the strong one
    free = row(idx, 30, 4, 16)
    _, st = remove_near_duplicates(topo, np.unique(patch_boundary_edges(topo, labels)),
                                   [chain(beside_boundary), chain(strong, strength=5.0), chain(weak), chain(free)],
                                   tol=0.03)
    assert st["dup_dropped_near_boundary"] == 1 and st["dup_dropped_near_crest"] == 1
    assert st["n_chains_dropped"] == st["dup_dropped_near_boundary"] + st["dup_dropped_near_crest"] + \
        st["dup_dropped_all_runs"] == 2
    assert st["dup_chains_kept"] == 2


def _near_runs_reference(order, qstart, bpartner, pairs, Q, rank, qchain, seg, tol, min_run):
    """The per-chain numpy loop that :func:`swfg.merge._near_runs` replaced (as it was, less
    the pieces' assembly): status, kept runs, cut partners, doubling runs."""
    def runs(mask):
        d = np.diff(np.r_[0, mask.astype(np.int8), 0])
        return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1))

    alive = np.zeros(len(Q), dtype=bool)
    status, kept, cut_at, n_runs = np.zeros(len(order), dtype=np.int64), [], {}, 0
    for ci in order:
        o0, o1 = qstart[ci], qstart[ci + 1]
        partner = bpartner[o0:o1].copy()
        if len(pairs):
            sel = pairs[np.searchsorted(pairs[:, 0], o0):np.searchsorted(pairs[:, 0], o1)]
            sel = sel[alive[sel[:, 1]] & (rank[qchain[sel[:, 1]]] < rank[ci])]
            free = partner[sel[:, 0] - o0] < 0
            partner[sel[free, 0] - o0] = Q[sel[free, 1]]
        near = partner >= 0
        if near.all():
            status[ci] = 1 if (bpartner[o0:o1] >= 0).all() else 2
            continue
        s = seg[o0:o1 - 1]
        for g0, g1 in runs(~near):
            if g0 > 0 and g1 < len(near) - 1 and s[g0 - 1:g1 + 1].sum() <= tol:
                near[g0:g1 + 1] = True
        keep, cuts = np.ones(len(s), dtype=bool), {}
        for i0, i1 in runs(near):
            if s[i0:i1].sum() < min_run:
                continue
            n_runs += 1
            keep[i0:i1] = False
            if i0 > 0:
                cuts[i0] = partner[i0]
            if i1 < len(s):
                cuts[i1] = partner[i1]
        if not keep.any():
            status[ci] = 3
            continue
        for e0, e1 in runs(keep):
            kept.append((ci, e0, e1, e0 in cuts, e1 + 1 in cuts))
            alive[o0 + e0:o0 + e1 + 2] = True
        cut_at.update({o0 + i: v for i, v in cuts.items()})
    return status, kept, cut_at, n_runs


@settings(max_examples=300, deadline=None)
@given(st.lists(st.integers(1, 14), min_size=1, max_size=7), st.integers(0, 2**32 - 1))
def test_near_runs_kernel_decides_as_the_numpy_loop(lengths, seed):
    from swfg.merge import _near_runs

    rng = np.random.default_rng(seed)
    qstart = np.r_[0, np.cumsum(lengths)].astype(np.int64)
    q = int(qstart[-1])
    Q = rng.integers(0, 40, q)
    qchain = np.repeat(np.arange(len(lengths)), lengths)
    bpartner = np.where(rng.random(q) < rng.random(), rng.integers(100, 140, q), -1)
    i, j = np.triu_indices(q, 1)
    pick = (qchain[i] != qchain[j]) & (rng.random(len(i)) < 3.0 / q)
    pairs = np.stack([i[pick], j[pick]], axis=1)
    pairs = np.r_[pairs, pairs[:, ::-1]].reshape(-1, 2)
    pairs = pairs[np.argsort(pairs[:, 0], kind="stable")]
    seg = rng.choice([1e-3, 0.01, 0.02, 0.05, 0.1], q) * (1 + 1e-3 * rng.random(q))  # around tol and min_run
    strength = rng.integers(0, 3, len(lengths)).astype(float)  # ties: the stable order decides
    order = np.argsort(-strength, kind="stable")
    rank = np.empty(len(lengths), dtype=np.int64)
    rank[order] = np.arange(len(lengths))
    tol, min_run = 0.03, float(rng.choice([0.0, 0.03, 0.09]))
    ptr = np.zeros(q + 1, dtype=np.int64)
    np.cumsum(np.bincount(pairs[:, 0], minlength=q), out=ptr[1:])
    status, kept, cut_at, n_runs = _near_runs(order, qstart, bpartner, ptr, np.ascontiguousarray(pairs[:, 1]), Q,
                                              rank, qchain, seg[:-1], tol, min_run)
    ref = _near_runs_reference(order, qstart, bpartner, pairs, Q, rank, qchain, seg[:-1], tol, min_run)
    assert status.tolist() == ref[0].tolist() and n_runs == ref[3]
    assert [tuple(map(int, r[:3])) + (bool(r[3]), bool(r[4])) for r in kept] == [
        (int(a), int(b), int(c), bool(d), bool(e)) for a, b, c, d, e in ref[1]]
    assert {int(k): int(cut_at[k]) for k in np.flatnonzero(cut_at >= 0)} == {int(k): int(v) for k, v in ref[2].items()}
