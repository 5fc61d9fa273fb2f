"""swfg.graph: chains (splitting edge sets at junctions, endpoints, breaks; cycles closed), unique keys and
edges, connected components."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from swfg import graph
from swfg.graph import chains, unique_edges


def as_sets(cs):
    return sorted((tuple(v), c) for v, c in cs)


def test_path_and_cycle():
    assert as_sets(chains([[0, 1], [1, 2], [2, 3]])) == [((0, 1, 2, 3), False)]
    (v, closed), = chains([[3, 4], [4, 5], [5, 3]])
    assert closed and v[0] == v[-1] == 3 and len(v) == 4


def test_junction_splits_into_three():
    cs = chains([[0, 1], [1, 2], [1, 3], [3, 4]])
    assert len(cs) == 3 and all(1 in (v[0], v[-1]) for v, _ in cs)


def test_breaks_split_a_path_and_anchor_a_cycle():
    assert len(chains([[0, 1], [1, 2], [2, 3]], breaks=[2])) == 2
    (v, closed), = chains([[0, 1], [1, 2], [2, 0]], breaks=[2])
    assert closed and v[0] == v[-1] == 2


def test_duplicates_and_self_loops_ignored():
    assert len(unique_edges([[1, 0], [0, 1], [2, 2]])) == 1
    assert as_sets(chains([[1, 0], [0, 1], [2, 2]])) == [((0, 1), False)]
    assert chains(np.empty((0, 2), int)) == []


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 25), st.integers(0, 25)), max_size=60))
def test_chains_partition_the_edge_set(edges):
    """Every edge appears in exactly one chain; chain interiors have degree 2."""
    E = unique_edges(np.array(edges, dtype=np.int64).reshape(-1, 2))
    cs = chains(E)
    got = [tuple(sorted(p)) for v, _ in cs for p in zip(v[:-1], v[1:])]
    assert sorted(got) == sorted(map(tuple, E.tolist()))
    deg = np.bincount(E.ravel(), minlength=26) if len(E) else np.zeros(26, int)
    for v, closed in cs:
        assert all(deg[u] == 2 for u in v[1:-1])
        if closed:
            assert v[0] == v[-1]


def test_numba_walk_equals_python_walk(monkeypatch):
    """chains() walks in numba when compiled kernels are at hand (an extraction) and in Python
    otherwise (mesh validation, evaluation without swfg._kernels): the same chains in the same
    order, random graphs, cycles and breaks included."""
    import numba  # noqa: F401  (the kernel's path: loaded or compiled ahead)

    from swfg import jit

    rng = np.random.default_rng(0)
    for trial in range(200):
        n = int(rng.integers(2, 300))
        if trial % 3 == 0:  # a long path or cycle plus a few extra edges
            perm = rng.permutation(n)
            e = np.c_[perm[:-1], perm[1:]]
            if trial % 2:
                e = np.r_[e, [[perm[-1], perm[0]]]]
            e = np.r_[e, rng.integers(0, n, (int(rng.integers(0, 5)), 2))]
        else:
            e = rng.integers(0, n, (int(rng.integers(1, 3 * n)), 2))
        breaks = rng.integers(0, n, int(rng.integers(0, 4))) if trial % 4 == 0 else None
        fast = chains(e, breaks)
        with monkeypatch.context() as m:
            m.setattr(jit, "ready", lambda: False)
            slow = chains(e, breaks)
        assert len(fast) == len(slow)
        for (a, ca), (b, cb) in zip(fast, slow):
            assert np.array_equal(a, b) and ca == cb


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(*[st.sampled_from([0.0, -0.0, 1.0, -2.5, 1e-300, 3.0])] * 3), min_size=1, max_size=40),
       st.booleans())
def test_unique_rows_is_numpys_unique_along_axis_0(rows, as_int):
    # few distinct values, so rows repeat; -0.0 and 0.0 are one value to both
    rows = np.array(rows) if not as_int else np.round(np.array(rows)).astype(np.int64)
    u, first, inv = np.unique(rows, axis=0, return_index=True, return_inverse=True)
    got_u, got_first, got_inv = graph.unique_rows(rows)
    assert np.array_equal(got_u, u) and np.array_equal(got_first, first)
    assert np.array_equal(got_inv, inv.ravel())


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(-3, 10**12), max_size=50))
def test_unique_keys_is_numpys_unique(keys):
    keys = np.array(keys, dtype=np.int64)
    u, inv, cnt = np.unique(keys, return_inverse=True, return_counts=True)
    assert np.array_equal(graph.unique_keys(keys), u)
    got_u, got_inv = graph.unique_keys(keys, return_inverse=True)
    assert np.array_equal(got_u, u) and np.array_equal(got_inv, inv.ravel())
    got_u, got_cnt = graph.unique_keys(keys, return_counts=True)
    assert np.array_equal(got_u, u) and np.array_equal(got_cnt, cnt)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 30), st.integers(0, 30)), max_size=40))
def test_unique_edges_is_numpys_unique_of_sorted_rows(edges):
    e = np.sort(np.array(edges, dtype=np.int64).reshape(-1, 2), axis=1)
    e = e[e[:, 0] != e[:, 1]]
    ref = np.unique(e, axis=0) if len(e) else e
    assert np.array_equal(graph.unique_edges(np.array(edges, dtype=np.int64).reshape(-1, 2)), ref)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.lists(st.integers(0, 50), min_size=0, max_size=6), max_size=8))
def test_chain_steps_are_each_chains_consecutive_pairs(seqs):
    """All chains' pairs at once: each chain's own consecutive pairs, in chain order, with its
    index (empty and one-vertex chains included: they have none)."""
    edges, owner = graph.chain_steps([np.array(v, dtype=np.int64) for v in seqs])
    want = [(tuple(p), i) for i, v in enumerate(seqs) for p in zip(v[:-1], v[1:])]
    assert [(tuple(e), int(o)) for e, o in zip(edges.tolist(), owner)] == want
    assert edges.shape == (len(want), 2) and edges.dtype == np.int64


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 300), max_size=12), st.integers(0, 2**32 - 1))
def test_segment_sums_and_cumsums_are_numpys_to_the_bit(lengths, seed):
    # numpy's 1-D sum is pairwise from 8 values up: a running sum would differ in the last bits
    lengths = lengths + lengths[:3]  # several segments of one length: summed as rows together
    rng = np.random.default_rng(seed)
    x = rng.random(sum(lengths) + 3) * 10.0 ** rng.integers(-6, 6, sum(lengths) + 3)
    starts = np.cumsum([0] + lengths[:-1]) + 1 if lengths else np.zeros(0, dtype=np.int64)
    got = graph.segment_sums(x, starts, lengths)
    ref = np.array([x[s:s + n].sum() for s, n in zip(starts, lengths)])
    assert got.tobytes() == ref.tobytes()
    got = graph.segment_cumsums(x, starts, lengths)
    ref = np.concatenate([np.zeros(0)] + [np.cumsum(x[s:s + n]) for s, n in zip(starts, lengths)])
    assert got.tobytes() == ref.tobytes()


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 40), st.lists(st.tuples(st.integers(0, 39), st.integers(0, 39)), max_size=60))
def test_components_number_as_scipy_does(n, edges):
    """The union-find kernel, with contiguous and strided edge columns, and the function around
    it in either of its paths, against scipy's connected components."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    from swfg import jit
    from swfg.graph_walk import components

    e = np.array([(a, b) for a, b in edges if a < n and b < n], dtype=np.int64).reshape(-1, 2)
    ref = connected_components(sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)), directed=False)
    for a, b in ((e[:, 0], e[:, 1]), (e[:, 0].copy(), e[:, 1].copy())):
        k, lab = components(n, a, b)
        assert k == ref[0] and lab.tolist() == ref[1].tolist()
    for ready in (True, False):
        original = jit.ready
        jit.ready = lambda: ready
        try:
            k, lab = graph.connected_components(n, e[:, 0], e[:, 1])
        finally:
            jit.ready = original
        assert k == ref[0] and lab.dtype == np.int64 and lab.tolist() == ref[1].tolist()
