"""The chain walk of :func:`swfg.graph.chains` in numba (a module of its own, so that importing
:mod:`swfg.graph`, which :mod:`swfg.mesh` does, does not import numba).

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
