"""The graph kernels of :mod:`swfg.graph` in numba, the chain walk of :func:`swfg.graph.chains`
and the union-find of :func:`swfg.graph.connected_components` (a module of their own, so that
importing :mod:`swfg.graph`, which :mod:`swfg.mesh` does, does not import numba).

The walk visits every vertex of every chain once, in Python ~3 µs per vertex: the crest lines
and wireframe merge of each search candidate, and 30k-vertex wireframes at 1M faces.
"""
from __future__ import annotations

import numpy as np

from .jit import njit


@njit()
def _walk(start, first_slot, indptr, nbr, is_node, used, out, k):
    """One chain from node ``start`` through its CSR slot ``first_slot`` until the next node (or
    back at the start); writes it at ``out[k:]`` and returns the new end."""
    out[k] = start
    k += 1
    prev, cur, s = start, nbr[first_slot], first_slot
    while True:
        used[s] = True
        lo, hi = indptr[cur], indptr[cur + 1]
        back = lo + np.searchsorted(nbr[lo:hi], prev)  # the same edge seen from cur
        used[back] = True
        out[k] = cur
        k += 1
        if is_node[cur]:
            break
        nxt = lo if not used[lo] else lo + 1  # degree-2 vertex: take the other slot
        if nxt >= hi or used[nxt]:
            break  # closed a cycle back to its start
        prev, cur, s = cur, nbr[nxt], nxt
    return k


@njit(aot=("int64[::1], int64[::1], boolean[::1], int64[::1]",))
def walk_all(indptr, nbr, is_node, deg):
    """Every chain of :func:`chains` (the walks from each node in id order, then the cycles of
    degree-2 vertices from their smallest id): concatenated vertices, start offsets (one more
    than chains) and closed flags. A chain has at most one vertex more than its edges, and each
    edge is walked once, so ``len(nbr)`` bounds the output."""
    used = np.zeros(len(nbr), np.bool_)
    out = np.empty(len(nbr) + len(nbr) // 2 + 1, np.int64)
    starts = [0]
    closed = []
    k = 0
    for v in range(len(deg)):
        if is_node[v]:
            for s in range(indptr[v], indptr[v + 1]):
                if not used[s]:
                    k0 = k
                    k = _walk(v, s, indptr, nbr, is_node, used, out, k)
                    starts.append(k)
                    closed.append(out[k0] == out[k - 1] and k - k0 > 2)
    for v in range(len(deg)):  # what is left are cycles of degree-2 vertices
        if deg[v] == 2 and not used[indptr[v]]:
            k = _walk(v, indptr[v], indptr, nbr, is_node, used, out, k)
            starts.append(k)
            closed.append(True)
    return out[:k], np.array(starts, np.int64), np.array(closed, np.bool_)


@njit(aot=("int64, int64[::1], int64[::1]", "int64, int64[:], int64[:]"))
def components(n, a, b):
    """Connected components of the undirected graph on ``n`` nodes with edges ``(a[i], b[i])``,
    numbered as ``scipy.sparse.csgraph.connected_components`` numbers them (in order of each
    component's smallest node). Union-find: 0.03 s at 1M faces where scipy, which builds the
    graph's CSR and its transpose first, took 0.2 s; VSA and its post-processing ask for the
    pieces of the patches several times per extraction, and reading a mesh for its corner fans
    (3 nodes a face).

    Returns
    -------
    k : number of components, labels : (n,) int64
    """
    root = np.arange(n)
    for i in range(a.shape[0]):
        x, y = a[i], b[i]
        while root[x] != x:  # path halving
            root[x] = root[root[x]]
            x = root[x]
        while root[y] != y:
            root[y] = root[root[y]]
            y = root[y]
        if x < y:  # the smaller node is the root: each root is its component's smallest node
            root[y] = x
        elif y < x:
            root[x] = y
    labels = np.empty(n, np.int64)
    k = 0
    for v in range(n):  # a root precedes every node of its component
        r = root[v]
        while root[r] != r:
            r = root[r]
        if r == v:
            labels[v] = k
            k += 1
        else:
            labels[v] = labels[r]
    return k, labels
