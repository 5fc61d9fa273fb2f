"""Chaining undirected edge sets into curves, and the connected components of a graph.

One piece of code for one idea: patch boundaries, sharp-edge sets, snapped crest lines, boundary
loops and ground-truth curves all become vertex chains through :func:`chains`; mesh components,
corner fans, patch pieces and reconstruction regions come from :func:`connected_components`.
"""
from __future__ import annotations

import numpy as np

from . import jit


def connected_components(n: int, a, b) -> tuple[int, np.ndarray]:
    """Connected components of the undirected graph on ``n`` nodes with edges ``(a[i], b[i])``.

    Returns
    -------
    k : number of components
    labels : (n,) int64, numbered in order of each component's smallest node, as
        ``scipy.sparse.csgraph.connected_components`` numbers them
    """
    a, b = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)
    # compiled kernels at hand: union-find (1M faces: corner fans 0.15-0.24 s against scipy's
    # CSR + search 0.84-0.98 s, face components 0.05 against 0.39 s)
    if jit.ready():
        from .graph_walk import components

        return components(int(n), a, b)
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components as scipy_components

    # bool entries: a repeated edge stays an edge (int8 ones summed 256 times would wrap to 0)
    k, labels = scipy_components(sp.coo_matrix((np.ones(len(a), dtype=bool), (a, b)), shape=(n, n)),
                                 directed=False)
    return int(k), labels.astype(np.int64)


def unique_edges(edges: np.ndarray) -> np.ndarray:
    """Sorted, de-duplicated undirected edges without self-loops.

    Parameters
    ----------
    edges : (k, 2) int

    Returns
    -------
    (e, 2) int64, each row ``a < b``, rows sorted lexicographically.
    """
    e = np.sort(np.asarray(edges, dtype=np.int64).reshape(-1, 2), axis=1)
    e = e[e[:, 0] != e[:, 1]]
    if len(e) == 0:
        return e
    n = int(e[:, 1].max()) + 1  # one key per row: np.unique(e, axis=0)'s order, ~10x faster
    keys = unique_keys(e[:, 0] * n + e[:, 1])
    return np.stack([keys // n, keys % n], axis=1)


def chains(edges: np.ndarray, breaks=None) -> list[tuple[np.ndarray, bool]]:
    """Split an undirected edge set into maximal vertex chains.

    A chain runs between *nodes*: vertices whose degree in the edge graph is not 2 (endpoints,
    junctions) and any vertex listed in ``breaks`` (e.g. corners). Cycles through degree-2
    vertices only come out closed, starting at their smallest vertex id so the result is
    deterministic.

    Parameters
    ----------
    edges : (k, 2) int
        Undirected edges (duplicates and self-loops are ignored).
    breaks : iterable of int, optional
        Extra vertices at which chains are split.

    Returns
    -------
    list of ``(vertices, closed)``; ``vertices`` is an int64 array of the chain in order. For a
    closed chain ``vertices[0] == vertices[-1]``.
    """
    e = unique_edges(edges)
    if len(e) == 0:
        return []
    n = int(e.max()) + 1
    # symmetric adjacency in CSR form, each row's neighbours sorted (e is unique: no duplicates)
    src, dst = np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]]
    order = np.lexsort((dst, src))
    nbr = dst[order]
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    deg = np.diff(indptr)
    is_node = (deg != 2) & (deg > 0)
    if breaks is not None:
        b = np.asarray(list(breaks), dtype=np.int64)
        b = b[(b >= 0) & (b < n)]
        is_node[b[deg[b] > 0]] = True
    if jit.ready():  # compiled kernels at hand (always in an extraction): the walk in numba
        from .graph_walk import walk_all

        flat, starts, closed = walk_all(indptr, nbr, is_node, deg)
        return [(flat[starts[i]:starts[i + 1]], bool(closed[i])) for i in range(len(closed))]
    return _walk_all(indptr, nbr, is_node, deg)


def _walk_all(indptr, nbr, is_node, deg) -> list[tuple[np.ndarray, bool]]:
    """:func:`swfg.graph_walk.walk_all` in Python, as a list of ``(vertices, closed)``: for the
    processes that never load numba (mesh validation, evaluation, tables) when the kernels were
    not compiled ahead of time (:mod:`swfg.jit`), where importing it would cost ~76 MB and ~1 s;
    about 3 µs per chain vertex. Same chains (tested)."""
    used = np.zeros(len(nbr), dtype=bool)

    def walk(start, first_slot):
        path = [start]
        prev, cur, s = start, int(nbr[first_slot]), first_slot
        while True:
            used[s] = True
            lo, hi = indptr[cur], indptr[cur + 1]
            used[lo + int(np.searchsorted(nbr[lo:hi], prev))] = True  # the same edge seen from cur
            path.append(cur)
            if is_node[cur]:
                break
            nxt = lo if not used[lo] else lo + 1  # degree-2 vertex: take the other slot
            if nxt >= hi or used[nxt]:
                break  # closed a cycle back to its start
            prev, cur, s = cur, int(nbr[nxt]), nxt
        return np.asarray(path, dtype=np.int64)

    out = []
    for v in np.flatnonzero(is_node):
        for s in range(indptr[v], indptr[v + 1]):
            if not used[s]:
                p = walk(int(v), s)
                out.append((p, bool(p[0] == p[-1] and len(p) > 2)))
    for v in np.flatnonzero(deg == 2):  # what is left are cycles of degree-2 vertices
        if not used[indptr[v]]:
            out.append((walk(int(v), indptr[v]), True))
    return out


def unique_keys(keys: np.ndarray, return_inverse: bool = False, return_counts: bool = False):
    """``np.unique`` of a 1-D integer array by one sort (same output, same inverse, same counts;
    one of the two at a time).

    numpy 2.x's ``np.unique`` goes through a hash table first: on 6M int64 keys it took 9.3 s
    where a sort and a neighbour test take 0.08 s (numpy 2.4.6). Mesh edges and split vertices
    are keyed this way at every size, so this matters at 1M triangles.

    Returns
    -------
    unique : sorted unique keys
    inverse : (only with ``return_inverse``) index into ``unique`` of each key
    counts : (only with ``return_counts``) how often each unique key occurs
    """
    keys = np.asarray(keys).ravel()
    order = np.argsort(keys) if return_inverse else None  # any order of equal keys: the same inverse
    s = keys[order] if return_inverse else np.sort(keys)
    # np.concatenate, not np.r_ (~20 µs of Python per call; VSA's post-processing calls this a
    # few hundred times per search candidate)
    first = np.concatenate(([True], s[1:] != s[:-1])) if len(s) else np.zeros(0, dtype=bool)
    if return_inverse:
        inverse = np.empty(len(keys), dtype=np.int64)
        inverse[order] = np.cumsum(first) - 1
        return s[first], inverse
    if return_counts:
        at = np.flatnonzero(first)
        return s[at], np.diff(np.append(at, len(s)))
    return s[first]


def unique_rows(rows: np.ndarray):
    """``np.unique(rows, axis=0, return_index=True, return_inverse=True)`` of a 2-D array without
    NaN by one lexsort: the same rows in the same order, the same first occurrences and inverse
    (floats compared as floats: -0.0 and 0.0 are one row). numpy sorts the rows as one
    structured key: 0.93 s for the 500k vertices of a 1M-triangle mesh and 8.8 s for the 3M
    corners of a 1M-triangle soup (an STL file), this 0.24 / 2.4 s (numpy 2.4.6).

    Returns
    -------
    unique : (u, k) the distinct rows, sorted lexicographically
    first : (u,) int64 index of each one's first occurrence in ``rows``
    inverse : (n,) int64 index into ``unique`` of each row
    """
    rows = np.asarray(rows)
    order = np.lexsort(rows.T[::-1])  # stable: equal rows stay in input order
    s = rows[order]
    new = np.ones(len(s), dtype=bool)
    new[1:] = (s[1:] != s[:-1]).any(axis=1)
    inverse = np.empty(len(s), dtype=np.int64)
    inverse[order] = np.cumsum(new) - 1
    return s[new], order[new], inverse


def chain_steps(chains) -> tuple[np.ndarray, np.ndarray]:
    """All consecutive vertex pairs of a list of vertex chains at once.

    Returns
    -------
    steps : (s, 2) int64, the chains' steps in order
    owner : (s,) int64 index of the chain each step belongs to
    """
    lens = np.fromiter((len(c) for c in chains), dtype=np.int64, count=len(chains))
    if lens.sum() == 0:
        return np.empty((0, 2), dtype=np.int64), np.empty(0, dtype=np.int64)
    cat = np.concatenate([np.asarray(c, dtype=np.int64) for c in chains])
    owner = np.repeat(np.arange(len(chains)), lens)
    inside = owner[1:] == owner[:-1]  # pairs that do not straddle two chains
    return np.stack([cat[:-1][inside], cat[1:][inside]], axis=1), owner[:-1][inside]


def segment_sums(x: np.ndarray, starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """``x[s:s + n].sum()`` for every segment ``(s, n)``, to the same bits, in one call per
    distinct length: the segments of one length gathered as rows of a C-contiguous array,
    whose row sums numpy computes with the same pairwise summation as a 1-D sum
    (``np.add.reduceat`` adds in another order: different last bits for 46 % of random
    segments of 3 to 400 values).

    Parameters
    ----------
    x : (k,) float
    starts, lengths : (c,) int, segments inside ``x`` (length 0: the sum is 0)

    Returns
    -------
    (c,) float64
    """
    out = np.zeros(len(starts))
    for sel, idx in _by_length(starts, lengths):
        out[sel] = x[idx].sum(axis=1)
    return out


def segment_cumsums(x: np.ndarray, starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """``np.cumsum(x[s:s + n])`` for every segment ``(s, n)``, concatenated in segment order, to
    the same bits: a cumulative sum adds in order, along each row of the segments of one length
    (:func:`segment_sums`) as along a 1-D array.

    Parameters
    ----------
    x : (k,) float
    starts, lengths : (c,) int, segments inside ``x``

    Returns
    -------
    (lengths.sum(),) float64
    """
    lengths = np.asarray(lengths, dtype=np.int64)
    out = np.empty(int(lengths.sum()))
    first = np.cumsum(lengths) - lengths
    for sel, idx in _by_length(starts, lengths):
        out[first[sel, None] + np.arange(idx.shape[1])] = np.cumsum(x[idx], axis=1)
    return out


def _by_length(starts, lengths):
    """``(sel, idx)`` for each distinct length ``n > 0``: the segments of that length and the
    ``(len(sel), n)`` positions of their values, which gathered make a C-contiguous array."""
    starts, lengths = np.asarray(starts, dtype=np.int64), np.asarray(lengths, dtype=np.int64)
    for n in unique_keys(lengths[lengths > 0]):
        sel = np.flatnonzero(lengths == n)
        yield sel, starts[sel, None] + np.arange(n)
