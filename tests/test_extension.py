"""Endpoint extension (swfg.extension, Eq. 12–14) on a flat grid with synthetic curvature."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swfg.extension import _owners_and_arcs, _resolve, curvature_term, end_tangents, extend_endpoints, neighbour_table
from shapes import grid, row


def test_neighbour_table_matches_adjacency():
    topo, _ = grid(6)
    T = neighbour_table(topo)
    for v in (0, 10, 24):
        assert sorted(T[v][T[v] >= 0]) == sorted(topo.one_ring(v))


def test_curvature_term_is_one_at_ring_maximum_and_in_range():
    topo, idx = grid(10)
    k = np.zeros(len(topo.V))
    k[idx[5, 5]] = 2.0
    L = curvature_term(topo, k)
    assert L[idx[5, 5]] == 1.0
    assert ((0 <= L) & (L <= 1)).all()
    assert L[idx[5, 4]] == 0.0  # its ring holds the peak: it is the ring's minimum
    assert (L[k == 0] == 0).all()


def test_end_tangent_points_out_of_the_end():
    topo, idx = grid(10)
    c = row(idx, 5, 2, 6)
    assert np.allclose(end_tangents(topo.V, [c, c], [1, 0], 0.2), [[1, 0, 0], [-1, 0, 0]])


def _end_tangent(P, chain, tangent_length):
    # one chain at a time, as the extension computed it before all chains went at once
    seg = P[chain[1:]] - P[chain[:-1]]
    ln = np.linalg.norm(seg, axis=1)
    m = int(np.searchsorted(np.cumsum(ln[::-1]), tangent_length)) + 1
    s = seg[::-1][:m] / np.maximum(ln[::-1][:m], 1e-300)[:, None]
    t = s.sum(axis=0)
    nt = np.linalg.norm(t)
    return t / nt if nt > 0 else s[0]


@settings(max_examples=150, deadline=None)
@given(st.lists(st.integers(2, 40), min_size=1, max_size=8), st.integers(0, 2**32 - 1),
       st.sampled_from([0.0, 0.05, 0.3, 10.0]))
def test_end_tangents_are_each_chains_own_to_the_bit(sizes, seed, tangent_length):
    """All chains at once against one at a time: the same bits, for windows of one segment to
    the whole chain, repeated vertices (zero-length steps) and both ends."""
    rng = np.random.default_rng(seed)
    P = rng.random((30, 3)) * 10.0 ** rng.integers(-3, 2)
    chains = [rng.integers(0, 30, k) for k in sizes]
    ends = rng.integers(0, 2, len(chains))
    got = end_tangents(P, chains, ends, tangent_length)
    ref = np.array([_end_tangent(P, c if e else c[::-1], tangent_length) for c, e in zip(chains, ends)])
    assert got.tobytes() == ref.tobytes()


@settings(max_examples=150, deadline=None)
@given(st.lists(st.integers(0, 30), min_size=1, max_size=8), st.integers(0, 2**32 - 1))
def test_owners_and_arcs_are_the_chain_by_chain_values(sizes, seed):
    """Shared vertices (owner -2, the later chain's arcs), closed and repeated chains, single
    vertices and empty chains, against the chain-by-chain loop the extension ran before."""
    rng = np.random.default_rng(seed)
    P = rng.random((25, 3))
    chains = [rng.integers(0, 25, k) for k in sizes]
    owner, arc = np.full(25, -1), np.zeros((2, 25))
    for i, c in enumerate(chains):
        cv = np.unique(c)
        owner[cv] = np.where(owner[cv] == -1, i, -2)
        s = np.r_[0.0, np.cumsum(np.linalg.norm(P[c[1:]] - P[c[:-1]], axis=1))]
        for k, v in enumerate(c):  # one position after another: the later one stays
            arc[0, v], arc[1, v] = s[k], s[-1] - s[k]
    got_owner, got_arc = _owners_and_arcs(P, chains)
    assert np.array_equal(got_owner, owner) and got_arc.tobytes() == arc.tobytes()


def _resolve_walk_by_walk(P, path, steps, joined, cid, end):
    # each walk on its own, as the extension resolved them before the shared arrays
    taken, out = np.zeros(len(P), dtype=bool), []
    for w in range(len(path)):
        p = path[w, : steps[w] + 1]
        if taken[p[0]]:
            out.append((int(cid[w]), int(end[w]), p[:1].tolist(), True, 0.0))
            continue
        ok = bool(joined[w])
        if len(p) > 1:
            hit = np.flatnonzero(taken[p[1:]])
            if len(hit):
                p, ok = p[: hit[0] + 2], True
        if len(np.unique(p)) < len(p):
            ok = False
        seg = np.linalg.norm(P[p[1:]] - P[p[:-1]], axis=1).sum() if len(p) > 1 else 0.0
        ok = ok and len(p) > 1
        if ok:
            taken[p] = True
        out.append((int(cid[w]), int(end[w]), p.tolist(), ok, float(seg)))
    return out


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 25), min_size=1, max_size=12), st.integers(0, 2**32 - 1), st.integers(3, 40))
def test_resolution_is_the_walk_by_walk_one_to_the_bit(steps, seed, n):
    """The walks resolved with their lengths and revisits computed for all at once, against one
    walk at a time: the same paths, joins and lengths to the bit (walks that revisit vertices,
    meet earlier ones, start where an earlier one ended, or have no step)."""
    rng = np.random.default_rng(seed)
    P = rng.random((n, 3)) * 10.0 ** rng.integers(-3, 2)
    steps = np.array(steps, dtype=np.int64)
    path = np.full((len(steps), 26), -1, dtype=np.int64)
    for w, k in enumerate(steps):
        path[w, : k + 1] = rng.integers(0, n, k + 1)
    joined = rng.random(len(steps)) < 0.7
    cid, end = rng.integers(0, 5, len(steps)), rng.integers(0, 2, len(steps))
    got = [(x.curve, x.end, x.vertices.tolist(), x.joined, x.length) for x in _resolve(P, path, steps, joined, cid, end)]
    assert got == _resolve_walk_by_walk(P, path, steps, joined, cid, end)


def test_direction_only_extension_goes_straight_and_joins_a_boundary():
    topo, idx = grid(40)
    curve = row(idx, 20, 8, 16)  # x = 0.2 .. 0.4 at y = 0.5
    targets = np.zeros(len(topo.V), bool)
    targets[idx[32, :]] = True  # a "patch boundary" at x = 0.8
    targets[idx[0, :]] = True  # and at x = 0
    k = np.zeros(len(topo.V))
    ext = extend_endpoints(topo, [curve], k, targets, lam=0.0, max_length=0.5, tangent_length=0.05)
    by_end = {e.end: e for e in ext}
    assert by_end[1].joined and by_end[0].joined
    assert np.array_equal(by_end[1].vertices, row(idx, 20, 16, 32))
    assert by_end[1].length == pytest.approx(0.4)
    assert np.array_equal(by_end[0].vertices, row(idx, 20, 0, 8)[::-1])


def test_extension_longer_than_the_cap_is_dropped():
    topo, idx = grid(40)
    curve = row(idx, 20, 8, 16)
    targets = np.zeros(len(topo.V), bool)
    targets[idx[32, :]] = True
    ext = extend_endpoints(topo, [curve], np.zeros(len(topo.V)), targets, lam=0.0, max_length=0.3)
    e1 = next(e for e in ext if e.end == 1)
    assert not e1.joined
    assert e1.length >= 0.3 - 1e-9
    # nothing to reach at x = 0 within the cap either
    assert not next(e for e in ext if e.end == 0).joined


def test_curvature_term_pulls_the_extension_along_a_weak_feature():
    """A weak ridge turning 45° off the curve's direction: with λ large the walk follows it, with
    λ = 0 it goes straight on."""
    topo, idx = grid(40)
    curve = row(idx, 10, 4, 12)  # ends at (0.3, 0.25)
    P = topo.V
    # ridge along the diagonal from the endpoint: x - y = 0.05, for x >= 0.3
    d = np.abs((P[:, 0] - P[:, 1]) - 0.05) / np.sqrt(2)
    k = np.where(P[:, 0] >= 0.3, np.exp(-(d / 0.02) ** 2), 0.0)
    targets = np.zeros(len(topo.V), bool)
    targets[idx[:, 40]] = True  # top edge y = 1
    targets[idx[40, :]] = True  # right edge x = 1
    follow = next(e for e in extend_endpoints(topo, [curve], k, targets, lam=0.8, max_length=1.2) if e.end == 1)
    straight = next(e for e in extend_endpoints(topo, [curve], k, targets, lam=0.0, max_length=1.2) if e.end == 1)
    assert follow.joined and straight.joined
    on_ridge = d[follow.vertices] < 0.03
    assert on_ridge.mean() > 0.9
    assert np.allclose(P[straight.vertices, 1], 0.25)  # straight on along y = 0.25


def test_two_curves_facing_each_other_join_and_paths_are_simple():
    topo, idx = grid(40)
    a = row(idx, 20, 4, 14)
    b = row(idx, 20, 26, 36)
    targets = np.zeros(len(topo.V), bool)
    ext = extend_endpoints(topo, [a, b], np.zeros(len(topo.V)), targets, lam=0.0, max_length=0.5)
    a1 = next(e for e in ext if e.curve == 0 and e.end == 1)
    b0 = next(e for e in ext if e.curve == 1 and e.end == 0)
    assert a1.joined and b0.joined
    # a's extension reaches b's endpoint; b's endpoint then needs nothing more
    assert a1.vertices[-1] == b[0]
    assert len(b0.vertices) == 1
    for e in ext:
        assert len(np.unique(e.vertices)) == len(e.vertices)
        if len(e.vertices) > 1:
            assert (topo.edge_ids(np.stack([e.vertices[:-1], e.vertices[1:]], 1)) >= 0).all()


def test_endpoint_already_on_a_target_and_closed_curves_are_not_extended():
    topo, idx = grid(20)
    curve = row(idx, 10, 5, 10)
    loop = np.r_[idx[2, 2], idx[3, 2], idx[3, 3], idx[2, 3], idx[2, 2]]
    targets = np.zeros(len(topo.V), bool)
    targets[curve] = True
    assert extend_endpoints(topo, [curve, loop], np.zeros(len(topo.V)), targets) == []


def test_empty_and_single_vertex_curves_are_skipped():
    topo, idx = grid(40)
    curve = row(idx, 20, 8, 16)
    targets = np.zeros(len(topo.V), bool)
    targets[idx[32, :]] = targets[idx[0, :]] = True
    k = np.zeros(len(topo.V))
    alone = extend_endpoints(topo, [curve], k, targets, lam=0.0, max_length=0.5)
    mixed = extend_endpoints(topo, [np.zeros(0, dtype=np.int64), curve, idx[5, 5:6]], k, targets, lam=0.0, max_length=0.5)
    assert len(alone) == 2 and [(x.curve, x.end, x.vertices.tolist(), x.joined) for x in mixed] == \
        [(x.curve + 1, x.end, x.vertices.tolist(), x.joined) for x in alone]


def test_lambda_out_of_range_is_refused():
    topo, idx = grid(4)
    with pytest.raises(ValueError, match="lambda"):
        extend_endpoints(topo, [row(idx, 2, 0, 2)], np.zeros(len(topo.V)), np.zeros(len(topo.V), bool), lam=1.5)
