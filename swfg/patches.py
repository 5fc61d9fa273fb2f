"""SWFG's post-processing of VSA patches (paper §3.3.1 a-c and §3.3.4 Alg. 1).

- :func:`merge_coplanar` — (a) merge adjacent patches whose proxy normals differ by < 10°;
- :func:`separate` — (b) split patches whose normal variance alpha (Eq. 1-2) exceeds 0.03;
- :func:`relabel_boundaries` — (c) move boundary triangles to the neighbouring patch with the smaller
  vertex-normal L2,1 distance (Eq. 3);
- :func:`smooth_boundaries` — Alg. 1: a triangle with two or more edges against one other patch moves
  to it, until nothing moves.

All keep every patch edge-connected. The two face-moving steps move, per round, only faces whose
removal cannot disconnect their patch (see :func:`_safe_to_leave`) and no two faces sharing a
vertex, so each round's moves are independent of each other.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .graph import unique_keys
from .jit import njit
from .mesh import Topology
from .params import check, is_number
from .npsum import npsum
from .vsa import (TIE_RESOLUTION, VSAParams, _split2, compact, enforce_connectivity, fit_proxies, patch_adjacency,
                  split_labels, vsa)


@dataclass
class PatchParams:
    """SWFG's post-processing of a VSA partition (§3.3.1 a-c).

    merge_angle_deg : (a) merge adjacent patches whose proxies differ by less (the paper says
        "merge" and gives no angle; 10° is ours); None disables.
    alpha : (b, Eq. 1-2) split patches whose normal variance exceeds it (paper: 0.03, its range
        0.01-0.05); None disables.
    separation_factor : cap the separation at this many times the patch count after the merge,
        worst patches first (ours; None splits until every patch is below alpha, the paper's
        literal rule). The unbounded rule turns the tap's 22 proxies into 528 patches and the
        vase's 35 into 291, which the paper's Table 1 (22, 35) and Fig. 5 (32 segments on the
        tap) rule out.
    relabel : (c, Eq. 3) reassign boundary triangles by vertex-normal L2,1 distance.
    smooth : Alg. 1 (§3.3.4) smoothing of the patch boundaries (:func:`smooth_boundaries`);
        false skips it (the ablation study's "no smoothing" variant; the paper always smooths)
    smooth_keeps_sharp : Alg. 1 never moves a triangle across a sharp edge (ours; see
        :func:`smooth_boundaries`: without it the boundaries of small components vanish)
    """

    merge_angle_deg: float | None = 10.0
    alpha: float | None = 0.03
    separation_factor: float | None = 2.0
    relabel: bool = True
    smooth: bool = True
    smooth_keeps_sharp: bool = True

    def __post_init__(self):
        a, f, m = self.alpha, self.separation_factor, self.merge_angle_deg
        check(a is None or (is_number(a) and a > 0), "patches", "alpha", a, "> 0 or null")
        check(f is None or (is_number(f) and f >= 1), "patches", "separation_factor", f, ">= 1 or null")
        check(m is None or (is_number(m) and 0 <= m < 90), "patches", "merge_angle_deg", m, "in [0, 90) or null")


def merge_coplanar(topo: Topology, labels, angle_deg: float = 10.0) -> np.ndarray:
    """(§3.3.1 a) Merge adjacent patches whose proxies differ by less than ``angle_deg``,
    repeatedly (proxies refitted after each round), most parallel pairs first.

    Parameters
    ----------
    labels : (m,) int

    Returns
    -------
    (m,) int64 compact labels
    """
    labels = compact(labels)
    cos_t = np.cos(np.radians(angle_deg))
    while True:
        P = fit_proxies(topo, labels)
        adj = patch_adjacency(topo, labels)
        if len(adj) == 0:
            return labels
        a, b = adj[:, 0], adj[:, 1]
        c = np.einsum("ij,ij->i", P[a], P[b])
        ok = c > cos_t
        if not ok.any():
            return labels
        # a matching of the most parallel pairs: each patch merges at most once per round
        order = np.flatnonzero(ok)[np.lexsort((b[ok], a[ok], -c[ok]))]
        target = np.arange(len(P))
        used = np.zeros(len(P), dtype=bool)
        for r in order:
            if not (used[a[r]] or used[b[r]]):
                used[a[r]] = used[b[r]] = True
                target[b[r]] = a[r]
        labels = compact(target[labels])


def normal_variance(topo: Topology, labels, faces=None) -> np.ndarray:
    """(k,) alpha of each patch (Eq. 1-2): ``mean_i |q_i - q_bar|^2`` over its face normals ``q_i``,
    ``q_bar`` their plain (unweighted, as in Eq. 2) mean. With ``faces``, ``labels`` label only
    those faces (a part of the mesh)."""
    labels = np.asarray(labels, dtype=np.int64)
    q = topo.face_normals if faces is None else topo.face_normals[faces]
    return _normal_variance(labels, np.ascontiguousarray(q, dtype=np.float64), int(labels.max()) + 1)


@njit(inline="always")
def _dot3(x, y):
    """``x · y`` for 3-vectors in the order of ``np.einsum("ij,ij->i")`` and
    ``np.einsum("ij,ikj->ik")`` (numpy 2.4: the first and third products, then the second), so
    the kernels here give the bits of the numpy expressions they replace."""
    return (x[0] * y[0] + x[2] * y[2]) + x[1] * y[1]


@njit(aot=("int64[::1], float64[:, ::1], int64",))
def _normal_variance(labels, q, k):
    """:func:`normal_variance`'s sums in one pass, in face order (the additions of ``np.bincount``
    with weights, so the same bits; the separation calls it twice per split, ~50 splits per search
    candidate, where numpy's seven calls cost ~0.1 ms each time)."""
    cnt, qbar, sq = np.zeros(k), np.zeros((k, 3)), np.zeros(k)
    for i in range(len(labels)):
        r = labels[i]
        cnt[r] += 1.0
        qbar[r, 0] += q[i, 0]
        qbar[r, 1] += q[i, 1]
        qbar[r, 2] += q[i, 2]
        sq[r] += _dot3(q[i], q[i])
    out = np.empty(k)
    for r in range(k):
        a, b, c = qbar[r, 0] / cnt[r], qbar[r, 1] / cnt[r], qbar[r, 2] / cnt[r]
        d = sq[r] / cnt[r] - ((a * a + c * c) + b * b)  # _dot3's order
        out[r] = d if (d > 0.0 or d != d) else 0.0  # np.maximum(d, 0): NaN stays NaN
    return out


def separate(topo: Topology, labels, alpha: float = 0.03, max_iter: int = 10,
             max_patches: int | None = None) -> np.ndarray:
    """(§3.3.1 b) Split every patch whose alpha (Eq. 1-2) exceeds ``alpha`` with a 2-proxy VSA
    restricted to it, until every patch is at or below ``alpha``.

    With ``max_patches``, patches are split one at a time, the one with the largest area-weighted
    excess ``area · alpha_i`` first, and splitting stops once there are ``max_patches`` patches:
    on smooth models (a revolved body) the unbounded rule slices every curved surface into ~34°
    strips (alpha 0.03 ⇔ a normal spread of about 34°), multiplying the patch count tenfold,
    which the paper's Table 1 counts rule out.

    Terminates: a split always leaves two non-empty parts, and a single face has alpha 0.

    Returns
    -------
    (m,) int64 compact labels
    """
    labels = compact(labels)
    scratch = np.full(len(labels) + 1, -1, dtype=np.int64)
    if max_patches is not None:
        return _separate_worst_first(topo, labels, alpha, max_iter, max_patches, scratch)
    while True:
        bad = np.flatnonzero(normal_variance(topo, labels) > alpha)
        if len(bad) == 0:
            return labels
        for r in bad:  # new halves get fresh labels, so the old ids of `bad` stay valid
            labels = split_labels(topo, labels, int(r), max_iter, scratch)
        labels = compact(labels)


def _separate_worst_first(topo, labels, alpha, max_iter, max_patches, scratch):
    """Bounded :func:`separate`: a heap of patches above ``alpha`` keyed by ``area · alpha``;
    each split re-scores only its two halves. Each patch's faces are kept as a run of one array,
    so a split costs O(its patch), not O(m). All in one numba call (:func:`_worst_first`): the
    search splits ~70 patches a candidate, and the Python around each split cost 7 ms a
    candidate on the vase's proxy."""
    a = normal_variance(topo, labels)
    area = np.bincount(labels, weights=topo.face_areas, minlength=len(a))
    bad = np.flatnonzero(a > alpha)
    failed = _worst_first(labels, np.ascontiguousarray(topo.face_normals, dtype=np.float64),
                          np.ascontiguousarray(topo.face_areas, dtype=np.float64),
                          np.ascontiguousarray(topo.face_neighbors, dtype=np.int64), -area[bad] * a[bad], bad,
                          float(alpha), int(max_iter), int(max_patches), scratch)
    if failed >= 0:
        raise ValueError(f"split: patch {failed} is not edge-connected")
    return compact(labels)


@njit(inline="always")
def _before(keys, vals, i, j):
    """Heap order of entries ``i`` and ``j``: by key, then by value (``heapq`` on tuples)."""
    return keys[i] < keys[j] or (keys[i] == keys[j] and vals[i] < vals[j])


@njit()
def _heap_push(keys, vals, size, key, val):
    keys[size], vals[size] = key, val
    pos = size
    while pos > 0:
        par = (pos - 1) >> 1
        if not _before(keys, vals, pos, par):
            break
        keys[pos], keys[par] = keys[par], keys[pos]
        vals[pos], vals[par] = vals[par], vals[pos]
        pos = par
    return size + 1


@njit()
def _heap_pop(keys, vals, size):
    top = vals[0]
    size -= 1
    keys[0], vals[0] = keys[size], vals[size]
    pos = 0
    while True:
        ch = 2 * pos + 1
        if ch >= size:
            break
        if ch + 1 < size and _before(keys, vals, ch + 1, ch):
            ch += 1
        if not _before(keys, vals, ch, pos):
            break
        keys[pos], keys[ch] = keys[ch], keys[pos]
        vals[pos], vals[ch] = vals[ch], vals[pos]
        pos = ch
    return top, size


@njit(aot=("int64[::1], float64[:, ::1], float64[::1], int64[:, ::1], float64[::1], "
           "int64[::1], float64, int64, int64, int64[::1]",))
def _worst_first(labels, normals, areas, nbr, keys0, bad, alpha, max_iter, max_patches, scratch):
    """:func:`_separate_worst_first`'s loop, splitting ``labels`` in place: the same splits in
    the same order as ``heapq`` with Python's :func:`swfg.vsa.split_faces` (each patch a
    sub-mesh of its own, :func:`swfg.vsa.quantum` of its faces, :func:`swfg.vsa._split2`).
    Returns -1, or the patch that was not edge-connected."""
    m = labels.shape[0]
    k = 0
    for f in range(m):
        k = max(k, labels[f] + 1)
    cap = max(k, max_patches) + 1
    # the faces of patch r: perm[start[r]:start[r] + count[r]], ascending
    count = np.zeros(cap, np.int64)
    for f in range(m):
        count[labels[f]] += 1
    start = np.zeros(cap, np.int64)
    for r in range(1, k):
        start[r] = start[r - 1] + count[r - 1]
    perm = np.empty(m, np.int64)
    fill = start.copy()
    for f in range(m):
        perm[fill[labels[f]]] = f
        fill[labels[f]] += 1
    keys, vals = np.empty(2 * cap + len(bad)), np.empty(2 * cap + len(bad), np.int64)
    size = 0
    for i in range(len(bad)):
        size = _heap_push(keys, vals, size, keys0[i], bad[i])
    while size > 0 and k < max_patches:
        r, size = _heap_pop(keys, vals, size)
        c, s = count[r], start[r]
        if c < 2:  # a single face: nothing to split
            continue
        faces = perm[s:s + c].copy()
        for i in range(c):
            scratch[faces[i]] = i
        local = np.empty((c, 3), np.int32)  # restrict(): neighbours renumbered, -1 outside
        for i in range(c):
            for j in range(3):
                local[i, j] = scratch[nbr[faces[i], j]]  # nbr -1 reads the last entry, never set
        for i in range(c):
            scratch[faces[i]] = -1
        sub_n, sub_a = normals[faces], areas[faces]
        total = npsum(sub_a)
        lab = _split2(sub_n, sub_a, local, max_iter, 1e-4, TIE_RESOLUTION * (total / c), TIE_RESOLUTION * total)
        for i in range(c):
            if lab[i] < 0:
                return r
        half = lab.astype(np.int64)
        c1 = 0
        for i in range(c):  # r keeps the first half's faces, k gets the second's, both ascending
            if half[i] == 0:
                perm[s + c1] = faces[i]
                c1 += 1
        j = s + c1
        for i in range(c):
            if half[i] == 1:
                perm[j] = faces[i]
                labels[faces[i]] = k
                j += 1
        count[r], start[k], count[k] = c1, s + c1, c - c1
        ah = _normal_variance(half, sub_n, 2)
        w = np.zeros(2)
        for i in range(c):  # np.bincount's weighted sums, in face order
            w[half[i]] += sub_a[i]
        if ah[0] > alpha:
            size = _heap_push(keys, vals, size, -w[0] * ah[0], r)
        if ah[1] > alpha:
            size = _heap_push(keys, vals, size, -w[1] * ah[1], k)
        k += 1
    return -1


# --------------------------------------------------------------------------------------------
# moving boundary faces


def _neighbor_labels(topo: Topology, labels) -> np.ndarray:
    """(m, 3) label across each face edge, -1 across the mesh boundary."""
    nb = topo.face_neighbors
    return np.where(nb >= 0, labels[np.maximum(nb, 0)], -1)


def _moved(topo: Topology, labels, nl, move) -> np.ndarray:
    """After the faces ``move`` changed label: refresh ``nl`` (:func:`_neighbor_labels`) in place
    (only the rows of their neighbours change; a full refresh was O(m) per round) and return
    the faces whose ``(label, nl row)`` changed: ``move`` and those neighbours (sorted, unique)."""
    nb = topo.face_neighbors
    rows = nb[move].ravel()
    rows = unique_keys(rows[rows >= 0])
    nl[rows] = np.where(nb[rows] >= 0, labels[np.maximum(nb[rows], 0)], -1)
    return unique_keys(np.concatenate([rows, move]))


def _csr_rows(A, rows):
    """``(indices, starts)`` of the rows ``rows`` of the CSR matrix ``A``, concatenated: what
    ``A[rows]`` holds, without scipy's fancy indexing (~0.15 ms a call, twice a round)."""
    lo = A.indptr[rows]
    cnt = A.indptr[rows + 1] - lo
    starts = np.cumsum(cnt) - cnt
    return A.indices[np.repeat(lo - starts, cnt) + np.arange(int(cnt.sum()))], starts


def _safe_to_leave(topo: Topology, labels, nl, idx) -> np.ndarray:
    """(len(idx),) bool: removing face ``idx[t]`` cannot disconnect its patch (nor empty it).

    Safe when the face has exactly one neighbour in its patch (a leaf of the patch's face graph),
    or two whose shared vertex is interior to the mesh with every face around it in the patch (the
    fan around that vertex still joins the two neighbours).
    """
    own = nl[idx] == labels[idx, None]
    n_own = own.sum(axis=1)
    safe = n_own == 1
    two = np.flatnonzero(n_own == 2)
    if len(two):
        # edge j of a face is (F[j], F[j+1]); the edge that is not own is opposite vertex j+2
        odd = np.argmin(own[two], axis=1)
        v = topo.F[idx[two], (odd + 2) % 3]
        faces, start = _csr_rows(topo.vertex_faces, v)  # every vertex has a face (validated meshes)
        lab = labels[faces]
        uniform = np.minimum.reduceat(lab, start) == np.maximum.reduceat(lab, start)
        on_boundary = np.zeros(len(topo.V), dtype=bool)
        on_boundary[topo.edges[topo.boundary_edges].ravel()] = True
        safe[two] = uniform & ~on_boundary[v]
    return safe


def _independent(topo: Topology, idx, priority) -> np.ndarray:
    """The faces of ``idx`` whose ``priority`` (distinct values, one per entry) is the highest
    among ``idx``'s faces at each of their three vertices: no two returned faces share a vertex."""
    if len(idx) == 0:
        return idx
    best = np.full(len(topo.V), -np.inf)
    np.maximum.at(best, topo.F[idx].ravel(), np.repeat(priority, 3))
    return idx[(best[topo.F[idx]] == priority[:, None]).all(axis=1)]


def _boundary_faces(nl, labels) -> np.ndarray:
    """Faces with a neighbour in another patch."""
    return np.flatnonzero(((nl >= 0) & (nl != labels[:, None])).any(axis=1))


def relabel_boundaries(topo: Topology, labels, max_rounds: int = 100) -> np.ndarray:
    """(§3.3.1 c, Eq. 3) Reassign boundary triangles to the adjacent patch with the smallest
    L2,1 distance ``∫_T |n(x) - N_i|^2 dx``, with ``n(x)`` interpolated from the vertex normals
    (``= A_T (2 - 2 n̄_T·N_i)`` for unit normals, ``n̄_T`` the mean of the three vertex normals).

    Proxies are fixed during the rounds, so every move strictly lowers the total distance and the
    loop ends; only connectivity-safe moves are made (:func:`_safe_to_leave`), no two faces sharing
    a vertex move in one round (:func:`_independent`: larger gain first, then lower face id), and
    no patch is emptied. The rounds run in numba (:func:`_relabel_rounds`): on the search's
    5,000-face proxy meshes their numpy form spent ~30 ms a call in per-round overhead.

    Returns
    -------
    (m,) int64 compact labels
    """
    labels = compact(labels)
    P = fit_proxies(topo, labels)
    nbar = topo.vertex_normals[topo.F].mean(axis=1)
    nl = _neighbor_labels(topo, labels)
    vf = topo.vertex_faces.tocsr()
    on_boundary = np.zeros(len(topo.V), dtype=np.bool_)
    on_boundary[topo.edges[topo.boundary_edges].ravel()] = True
    _relabel_rounds(topo.F, topo.face_neighbors, vf.indptr, vf.indices, on_boundary, topo.face_areas, nbar, P,
                    labels, nl, _boundary_faces(nl, labels), max_rounds)
    return compact(labels)


@njit(aot=("int64[:, ::1], int64[:, ::1], int32[::1], int32[::1], boolean[::1], float64[::1], "
           "float64[:, ::1], float64[:, ::1], int64[::1], int64[:, ::1], int64[::1], int64",))
def _relabel_rounds(F, nb, vf_ptr, vf_idx, on_boundary, A, nbar, P, labels, nl, active, max_rounds):
    """The rounds of :func:`relabel_boundaries` on ``labels`` and their neighbour labels ``nl``
    (:func:`_neighbor_labels`), both changed in place; ``active``: the faces to look at first."""
    m, n = len(F), len(on_boundary)
    best = np.full(n, -1)  # per vertex: the highest rank of a candidate face around it
    mark = np.zeros(m, dtype=np.bool_)
    buf = np.empty(m, dtype=np.int64)  # the next round's faces, each once
    for _ in range(max_rounds):
        # candidates: faces of ``active`` on a patch boundary whose best neighbour patch gains
        cand = np.empty(len(active), dtype=np.int64)
        target = np.empty(len(active), dtype=np.int64)
        gain = np.empty(len(active))
        c = 0
        for f in active:
            own = labels[f]
            a = A[f]
            oc = a * (2.0 - 2.0 * _dot3(nbar[f], P[own]))
            bc, bj, n_own, odd = np.inf, -1, 0, -1
            for k in range(3):
                q = nl[f, k]
                if q == own:
                    n_own += 1
                    continue
                if odd < 0:
                    odd = k
                if q < 0:
                    continue
                cost = a * (2.0 - 2.0 * _dot3(nbar[f], P[q]))
                if cost < bc:
                    bc, bj = cost, k
            if bj < 0 or not oc - bc > 1e-12 * a:
                continue
            # safe to leave: a leaf of its patch, or two own neighbours joined around an interior
            # vertex whose faces are all in the patch
            if n_own == 2:
                v = F[f, (odd + 2) % 3]
                if on_boundary[v]:
                    continue
                uniform = True
                for t in range(vf_ptr[v], vf_ptr[v + 1]):
                    if labels[vf_idx[t]] != own:
                        uniform = False
                        break
                if not uniform:
                    continue
            elif n_own != 1:
                continue
            cand[c], target[c], gain[c] = f, nl[f, bj], oc - bc
            c += 1
        if c == 0:
            break
        cand, target, gain = cand[:c], target[:c], gain[:c]
        # rank: larger gain higher, equal gains the lower face id higher (candidates are in
        # increasing id, so a stable sort of the reversed list by gain)
        order = np.argsort(gain[::-1], kind="mergesort")
        rank = np.empty(c, dtype=np.int64)
        for r in range(c):
            rank[c - 1 - order[r]] = r
        for t in range(c):
            for i in range(3):
                v = F[cand[t], i]
                best[v] = max(best[v], rank[t])
        moved = np.zeros(c, dtype=np.bool_)
        for t in range(c):
            f = cand[t]
            moved[t] = best[F[f, 0]] == rank[t] and best[F[f, 1]] == rank[t] and best[F[f, 2]] == rank[t]
        for t in range(c):
            for i in range(3):
                best[F[cand[t], i]] = -1
        # move, refresh the neighbours' nl rows, then look at the faces around the moved ones and
        # the candidates that did not move
        for t in range(c):
            if moved[t]:
                labels[cand[t]] = target[t]
        for t in range(c):
            if moved[t]:
                f = cand[t]
                for k in range(3):
                    g = nb[f, k]
                    if g >= 0:
                        for i in range(3):
                            h = nb[g, i]
                            nl[g, i] = labels[h] if h >= 0 else -1
        nxt = 0
        for t in range(c):
            if moved[t]:  # every face around its vertices
                for i in range(3):
                    v = F[cand[t], i]
                    for u in range(vf_ptr[v], vf_ptr[v + 1]):
                        nxt = _push(vf_idx[u], mark, buf, nxt)
            else:
                nxt = _push(cand[t], mark, buf, nxt)
        active = np.sort(buf[:nxt])
        mark[active] = False


@njit(inline="always")
def _push(g, mark, buf, n):
    """Append face ``g`` to ``buf[:n]`` unless ``mark`` says it is there; the new length."""
    if mark[g]:
        return n
    mark[g] = True
    buf[n] = g
    return n + 1


def smooth_boundaries(topo: Topology, labels, max_rounds: int = 10_000, keep_angle_deg: float | None = None) -> np.ndarray:
    """Alg. 1 (§3.3.4): a triangle with two or more edges on the boundary with one other patch
    moves to that patch; repeat until nothing moves. Faces of smaller patches move first (Alg. 1
    sorts the patches by face count).

    Each move removes at least one patch-boundary edge, so the loop ends. A moving face has at most
    one edge inside its patch, so its patch stays connected; a patch reduced to such faces can
    disappear (labels are renumbered), which is what Alg. 1 does to one- or two-triangle slivers.

    With ``keep_angle_deg`` (ours, not the paper's), a triangle never moves across a mesh edge whose
    |dihedral| reaches that angle: a boundary along a sharp edge is a feature, not a saw-tooth.
    Without it, Alg. 1 erases every boundary of a small component (the faces of a tetrahedron
    split into patches each have two or three edges against the other patch), so 100 separate
    tetrahedra ended with 0 curves.

    Parameters
    ----------
    labels : (m,) int
    keep_angle_deg : optional dihedral angle (degrees) of the edges no move may cross

    Returns
    -------
    (m,) int64 compact labels
    """
    labels = compact(labels)
    blocked = None
    if keep_angle_deg is not None:  # (m, 3): the face's edge i is sharp
        blocked = (np.abs(topo.dihedral) >= np.radians(keep_angle_deg))[topo.face_edges]
    nl = _neighbor_labels(topo, labels)
    size = np.bincount(labels)
    # the faces whose target may have changed: a face's target depends only on its own label and
    # its nl row, so after the first round only moved faces, their neighbours and the faces that
    # had a target but did not move need a look; every other face still has none
    idx = _boundary_faces(nl, labels)
    for _ in range(max_rounds):
        nli = nl[idx]
        other = (nli >= 0) & (nli != labels[idx, None])
        # of three edges at most one other label can hold two; it is then the label of edge 0 or 1
        j0 = np.where(other[:, 0] & ((nli[:, 0] == nli[:, 1]) | (nli[:, 0] == nli[:, 2])), nli[:, 0], -1)
        j1 = np.where(other[:, 1] & (nli[:, 1] == nli[:, 2]), nli[:, 1], -1)
        target = np.maximum(j0, j1)
        if blocked is not None:  # no move across a sharp edge shared with the target patch
            crosses = (blocked[idx] & (nli == target[:, None])).any(axis=1)
            target = np.where(crosses, -1, target)
        sel = np.flatnonzero(target >= 0)
        if len(sel) == 0:
            break
        rank = np.empty(len(sel))
        rank[np.lexsort((-idx[sel], -size[labels[idx[sel]]]))] = np.arange(len(sel))  # small patch first
        move = _independent(topo, idx[sel], rank)
        np.subtract.at(size, labels[move], 1)
        labels[move] = target[np.searchsorted(idx, move)]
        np.add.at(size, labels[move], 1)
        idx = unique_keys(np.concatenate([_moved(topo, labels, nl, move), idx[sel]]))
    return compact(labels)


def moved_faces(before, after) -> int:
    """Number of faces whose patch changed from ``before`` to ``after``, each patch of ``after``
    matched to the patch of ``before`` it shares most faces with (so a renumbering moves
    nothing, and of a split patch only the faces that left the matched part count).

    Parameters
    ----------
    before, after : (m,) int labels of the same faces

    Returns
    -------
    int
    """
    before, after = compact(before), compact(after)
    pair, count = np.unique(after * (before.max() + 1) + before, return_counts=True)
    best = np.zeros(after.max() + 1, dtype=np.int64)
    np.maximum.at(best, pair // (before.max() + 1), count)
    return int(len(after) - best.sum())


def postprocess(topo: Topology, labels, params: PatchParams | None = None,
                stats: dict | None = None) -> np.ndarray:
    """SWFG's additions to a VSA partition, in the paper's order: coplanar merge (a), alpha
    separation (b), boundary relabelling (c); connectivity checked at the end (a no-op unless a
    step misbehaved).

    ``stats`` (optional) receives what each step did: ``n_patches_vsa``,
    ``n_patches_after_merge``, ``n_patches_after_alpha`` (patch counts after each step, equal to
    the one before when the step is off) and ``n_faces_relabelled`` (:func:`moved_faces`).

    Returns
    -------
    (m,) int64 compact labels
    """
    params = params or PatchParams()
    stats = {} if stats is None else stats
    labels = compact(labels)
    stats["n_patches_vsa"] = int(labels.max()) + 1
    if params.merge_angle_deg:
        labels = merge_coplanar(topo, labels, params.merge_angle_deg)
    stats["n_patches_after_merge"] = int(labels.max()) + 1
    if params.alpha is not None:
        cap = None
        if params.separation_factor is not None:
            cap = int(np.ceil(params.separation_factor * (labels.max() + 1)))
        labels = separate(topo, labels, params.alpha, max_patches=cap)
    stats["n_patches_after_alpha"] = int(labels.max()) + 1
    stats["n_faces_relabelled"] = 0
    if params.relabel:
        before, labels = labels, relabel_boundaries(topo, labels)
        stats["n_faces_relabelled"] = moved_faces(before, labels)
    return enforce_connectivity(topo, labels)


def patches(topo: Topology, n: int, vsa_params: VSAParams | None = None,
            params: PatchParams | None = None, init_labels=None, seed: int = 0,
            stats: dict | None = None):
    """SWFG's patches for ``n`` VSA proxies (§3.3.1): :func:`swfg.vsa.vsa`, then :func:`postprocess`
    (``stats``: its step counts).

    Returns
    -------
    raw : (m,) int64 the VSA partition (the warm start of the next n in the search)
    labels : (m,) int64 compact post-processed labels (before Alg. 1)
    """
    raw, _, _ = vsa(topo, n, vsa_params, init_labels, seed)
    return raw, postprocess(topo, raw, params, stats)
