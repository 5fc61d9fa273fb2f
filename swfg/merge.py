"""Merging patch boundaries and feature curves into one wireframe graph (DESIGN.md §5.10).

Steps:

1. *Near-duplicate removal.* Chains are ranked — patch boundaries first, then feature chains by
   strength. A vertex of a chain is *near* when a vertex of a higher-ranked, kept chain lies
   within ``tol`` (Euclidean, with compatible normals so the two sides of a thin wall do not
   match). A run of near vertices at least ``min_run`` long runs *along* the other chain (a
   crest line on a fillet doubling the boundary through it): it is dropped, and each piece left
   is reconnected to the chain it doubled by the shortest mesh path to the nearest vertex there.
   Shorter near runs are where a curve meets another and are kept. Gaps of at most ``tol``
   between near stretches are closed first, so a curve hovering at about ``tol`` counts as near.
2. *One graph.* The union of the kept mesh edges (each edge once; an edge on a boundary and a
   feature is a boundary edge), chained with :func:`swfg.graph.chains`, so curves meet only at
   endpoints.
3. *Split* at junctions (degree ≠ 2, by the chaining) and at corners: vertices where the curve
   turns by at least ``corner_angle`` over a window (non-maximum suppressed along the curve).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from . import graph
from .jit import njit
from .npsum import npsum
from .params import check, is_number
from .wireframe import KINDS, made_curve

#: kind codes, in order of precedence when one mesh edge is claimed by several chains
BOUNDARY, FEATURE, EXTENSION = 0, 1, 2
#: the stage (:data:`swfg.wireframe.STAGES`) named by each kind code
CHAIN_STAGES = ("boundary", "crest", "extension")


@dataclass
class MergeParams:
    """Merging boundaries and feature curves into one wireframe (§3.3.4; all values ours, the paper
    gives none). Lengths are fractions of the diagonal.

    dup_tol : two curves closer than this are the same curve (a crest line along a fillet
        doubling the patch boundary through it) ...
    dup_tol_edges : ... raised to this many mean edge lengths on coarse meshes, where the 2-ring
        curvature stencil makes crest lines appear a couple of edges off a sharp boundary ...
    dup_tol_max : ... but, except beside sharp boundary edges (where the stencil spreads
        the edge's curvature and the raised value is kept), never above this (None: unbounded). Default 0.02, the coarser distance
        at which wireframes are scored against ground truth (F1@0.02): a curve farther than that
        from every boundary is scored as a curve of its own, so it is not a duplicate. Unbounded,
        the edge raise reached 0.028-0.039 on 20k-triangle HexMe parts and removed crest lines on
        B-rep curves that no boundary covers. With ``dup_tol == dup_tol_max`` (the defaults) the
        tolerance is 0.02 at every resolution; the former defaults were ``dup_tol: 0.01,
        dup_tol_max: null`` (which kept crest lines 0.01-0.02 off a boundary on fine meshes:
        two curves where the scoring sees one)
    dup_min_run : a near stretch counts as doubling when at least ``dup_min_run · tol`` long
        (shorter ones are curves meeting)
    corner_angle_deg, corner_window : a curve is split where it turns by at least this angle over
        this length on either side
    """

    dup_tol: float = 0.02
    dup_tol_edges: float = 2.5
    dup_tol_max: float | None = 0.02
    dup_min_run: float = 3.0
    corner_angle_deg: float = 60.0
    corner_window: float = 0.02

    def __post_init__(self):
        for name in ("dup_tol", "dup_tol_edges", "dup_min_run", "corner_window"):
            v = getattr(self, name)
            check(is_number(v) and v >= 0, "merge", name, v, "a number >= 0")
        m = self.dup_tol_max
        check(m is None or (is_number(m) and m >= 0), "merge", "dup_tol_max", m, "a number >= 0 or null")
        c = self.corner_angle_deg
        check(is_number(c) and 0 < c <= 180, "merge", "corner_angle_deg", c, "in (0, 180]")

    def tolerance_sharp(self, topo) -> float:
        """The tolerance beside sharp boundary edges: ``max(dup_tol · diag, dup_tol_edges · mean
        edge)``, not bounded by ``dup_tol_max`` (the stencil's spread is a mesh-resolution
        effect: a crest line two edges off a sharp edge is that edge, seen through the stencil)."""
        return max(self.dup_tol * topo.diagonal, self.dup_tol_edges * float(topo.edge_lengths.mean()))

    def tolerance(self, topo) -> float:
        """The near-duplicate tolerance used on ``topo`` (mesh units):
        ``min(max(dup_tol · diag, dup_tol_edges · mean edge), dup_tol_max · diag)``."""
        tol = max(self.dup_tol * topo.diagonal, self.dup_tol_edges * float(topo.edge_lengths.mean()))
        return tol if self.dup_tol_max is None else min(tol, self.dup_tol_max * topo.diagonal)


@dataclass
class Chain:
    """A candidate curve for the merge.

    Attributes
    ----------
    vertices : (k,) int64 mesh-edge path
    edge_kind : (k-1,) int codes (:data:`FEATURE` or :data:`EXTENSION`) of its edges
    strength : ranking key (higher wins when two chains double each other)
    """

    vertices: np.ndarray
    edge_kind: np.ndarray
    strength: float = 0.0


@dataclass
class MergeResult:
    curves: list
    stats: dict = field(default_factory=dict)


def patch_boundary_mask(topo, labels) -> np.ndarray:
    """(e,) bool: edges between faces of different patches, and open mesh-boundary edges."""
    ef = topo.edge_faces
    lab = np.asarray(labels)
    inner = ef[:, 1] >= 0
    return np.where(inner, lab[ef[:, 0]] != lab[np.maximum(ef[:, 1], 0)], True)


def patch_boundary_edges(topo, labels) -> np.ndarray:
    """(b, 2) mesh edges between faces of different patches, plus open mesh-boundary edges."""
    return topo.edges[patch_boundary_mask(topo, labels)]


def edge_graph(topo) -> sp.csr_matrix:
    """(n, n) symmetric CSR of edge lengths (for shortest mesh paths), built once and kept on
    ``topo`` (every search candidate's merge on the proxy mesh asks for it)."""
    G = topo.__dict__.get("_edge_graph")
    if G is None:
        e, w, n = topo.edges, topo.edge_lengths, len(topo.V)
        G = sp.csr_matrix((np.r_[w, w], (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])), shape=(n, n))
        topo.__dict__["_edge_graph"] = G
    return G


def remove_near_duplicates(topo, boundary_vertices, chains, tol, *, min_run=None, normals=None,
                           sharp_vertices=None, tol_sharp=None):
    """Drop the stretches of ``chains`` that run within ``tol`` of a higher-ranked curve.

    Parameters
    ----------
    topo : swfg.mesh.Topology
    boundary_vertices : (b,) int vertices of the patch-boundary network (rank above all chains)
    chains : list of Chain
    tol : distance below which two curves count as the same curve
    min_run : shortest near stretch that counts as doubling (default ``3 * tol``)
    normals : (n, 3) unit normals (default ``topo.vertex_normals``)
    sharp_vertices, tol_sharp : boundary vertices on sharp edges, near which the tolerance is
        ``tol_sharp`` (≥ ``tol``) instead: the curvature stencil spreads a sharp edge's curvature
        over a couple of edge rings, so crest lines appear that far beside it on coarse meshes

    Returns
    -------
    pieces : list of ``(vertices, edge_kind)`` kept stretches, with the reconnection paths
        appended to the pieces' cut ends (edges of kind of the neighbouring chain edge)
    stats : counts, by reason. ``n_chains_dropped`` (all chains removed) =
        ``dup_dropped_near_boundary`` (within ``tol`` of patch boundaries everywhere) +
        ``dup_dropped_near_crest`` (within ``tol`` everywhere, partly of a stronger chain only) +
        ``dup_dropped_all_runs`` (nothing left once its doubling runs were cut out);
        ``dup_chains_kept`` chains keep at least one piece; ``n_duplicate_runs`` doubling runs
        were cut out of chains and ``n_reconnections`` cut ends reconnected.
    """
    P = topo.V
    N = topo.vertex_normals if normals is None else normals
    min_run = 3.0 * tol if min_run is None else min_run
    stats = dict.fromkeys(("n_chains_dropped", "dup_dropped_near_boundary", "dup_dropped_near_crest",
                           "dup_dropped_all_runs", "dup_chains_kept", "n_duplicate_runs", "n_reconnections"), 0)
    if not chains:
        return [], stats
    B = np.unique(np.asarray(boundary_vertices, dtype=np.int64))
    Q = np.concatenate([c.vertices for c in chains])
    qchain = np.repeat(np.arange(len(chains)), [len(c.vertices) for c in chains])
    qstart = np.r_[0, np.cumsum([len(c.vertices) for c in chains])]
    # nearest boundary vertex on the same side (normals agree) within tol
    bpartner = np.full(len(Q), -1, dtype=np.int64)
    if len(B):
        kq = min(4, len(B))
        tb = np.full(len(B), float(tol))
        if sharp_vertices is not None and tol_sharp is not None and tol_sharp > tol:
            tb[np.isin(B, sharp_vertices)] = tol_sharp
        dist, idx = cKDTree(P[B]).query(P[Q], k=kq, distance_upper_bound=float(tb.max()))
        dist, idx = dist.reshape(len(Q), kq), idx.reshape(len(Q), kq)
        ok = np.isfinite(dist)
        ok[ok] = dist[ok] <= tb[idx[ok]]
        cand = B[np.where(ok, idx, 0)]
        ok &= np.einsum("qj,qkj->qk", N[Q], N[cand]) > 0
        first = np.argmax(ok, axis=1)
        has = ok[np.arange(len(Q)), first]
        bpartner[has] = cand[np.arange(len(Q)), first][has]
    # chain-vs-chain pairs of occurrences within tol, different chains, same side
    pairs = cKDTree(P[Q]).query_pairs(tol, output_type="ndarray")
    if len(pairs):
        pairs = pairs[qchain[pairs[:, 0]] != qchain[pairs[:, 1]]]
        pairs = pairs[np.einsum("ij,ij->i", N[Q[pairs[:, 0]]], N[Q[pairs[:, 1]]]) > 0]
        pairs = np.r_[pairs, pairs[:, ::-1]]
        pairs = pairs[np.argsort(pairs[:, 0], kind="stable")]  # rows of one chain are contiguous
    seg_all = np.linalg.norm(P[Q[1:]] - P[Q[:-1]], axis=1)  # a chain's edges: o0 .. o1 - 2
    order = np.argsort([-c.strength for c in chains], kind="stable")
    rank = np.empty(len(chains), dtype=np.int64)
    rank[order] = np.arange(len(chains))
    # each occurrence's partners (CSR, in pairs' order)
    ptr = np.concatenate(([0], np.cumsum(np.bincount(pairs[:, 0], minlength=len(Q)))))
    status, runs, cut_at, n_runs = _near_runs(order, qstart, bpartner, ptr, np.ascontiguousarray(pairs[:, 1]),
                                              Q.astype(np.int64), rank, qchain, seg_all, float(tol), float(min_run))
    stats["n_duplicate_runs"] = int(n_runs)
    for code, name in ((1, "dup_dropped_near_boundary"), (2, "dup_dropped_near_crest"), (3, "dup_dropped_all_runs")):
        stats[name] = int((status == code).sum())
        stats["n_chains_dropped"] += stats[name]
    stats["dup_chains_kept"] = int((status == 0).sum())
    pieces, connect = [], []  # connect: (piece index, at_start, from vertex, to vertex)
    for ci, e0, e1, cut0, cut1 in runs.tolist():  # the kept pieces, strongest chain first
        c = chains[ci]
        pieces.append((c.vertices[e0:e1 + 2], np.asarray(c.edge_kind[e0:e1 + 1])))
        if cut0:
            connect.append((len(pieces) - 1, True, c.vertices[e0], cut_at[qstart[ci] + e0]))
        if cut1:
            connect.append((len(pieces) - 1, False, c.vertices[e1 + 1], cut_at[qstart[ci] + e1 + 1]))
    # reconnect cut ends to the curve they doubled by the shortest mesh path
    if connect:
        src = np.unique([s for _, _, s, _ in connect])
        G = edge_graph(topo)
        limit = 4.0 * tol + float(topo.edge_lengths.max())
        pred = {}
        for b in range(0, len(src), 32):  # batches: each row is a dense (n,) array
            _, pr = dijkstra(G, indices=src[b:b + 32], limit=limit, return_predecessors=True)
            pred.update({int(s): pr[i] for i, s in enumerate(src[b:b + 32])})
        for pi, at_start, s, t_ in connect:
            pr = pred[int(s)]
            route = [int(t_)]
            while route[-1] != s and pr[route[-1]] >= 0:
                route.append(int(pr[route[-1]]))
            if route[-1] != s:
                continue  # unreachable within the limit: leave the end open (reported in stats)
            route = np.asarray(route[::-1], dtype=np.int64)  # s ... t
            verts, kinds = pieces[pi]
            k = np.full(len(route) - 1, kinds[0] if at_start else kinds[-1])
            if at_start:
                pieces[pi] = (np.r_[route[::-1], verts[1:]], np.r_[k, kinds])
            else:
                pieces[pi] = (np.r_[verts, route[1:]], np.r_[kinds, k])
            stats["n_reconnections"] += 1
    return pieces, stats


@njit(aot=("int64[::1], int64[::1], int64[::1], int64[::1], int64[::1], int64[::1], "
           "int64[::1], int64[::1], float64[::1], float64, float64",))
def _near_runs(order, qstart, bpartner, ptr, to, Q, rank, qchain, seg, tol, min_run):
    """The near-duplicate decisions of :func:`remove_near_duplicates`, chain by chain in
    ``order`` (strongest first: a chain is near only what stronger chains kept). The run sums
    are numpy's (:func:`swfg.npsum.npsum`), so every comparison with ``tol`` and ``min_run``
    decides as the numpy loop it replaces (~100 µs a chain there, the search's merges ~85
    chains a candidate).

    Parameters
    ----------
    order : (c,) chains, strongest first; qstart : (c + 1,) offsets of their vertices in ``Q``
    bpartner : (q,) the boundary vertex near each occurrence, -1 none
    ptr, to : the occurrences near each occurrence (CSR over ``Q``), other chains, same side
    Q : (q,) the chains' vertices; rank : (c,) position of each chain in ``order``
    qchain : (q,) chain of each occurrence; seg : (q - 1,) length of the step from each
        occurrence to the next (within a chain)

    Returns
    -------
    status : (c,) 0 kept, dropped: 1 near boundaries everywhere, 2 near kept curves everywhere,
        3 nothing left once its doubling runs are cut out
    runs : (r, 5) kept pieces in order: chain, first and last edge, cut at the start, at the end
    cut_at : (q,) the partner vertex a piece's cut end reconnects to (-1 elsewhere)
    n_runs : doubling runs cut out
    """
    nq = Q.shape[0]
    alive = np.zeros(nq, np.bool_)
    status = np.zeros(order.shape[0], np.int64)
    runs = np.empty((nq, 5), np.int64)
    cut_at = np.full(nq, -1, np.int64)
    partner = bpartner.copy()
    nr, n_runs = 0, 0
    for ci in order:
        o0, o1 = qstart[ci], qstart[ci + 1]
        n = o1 - o0
        # a vertex without a boundary partner takes the last eligible crest partner (pairs' order),
        # as the numpy fancy assignment this replaces did
        for i in range(o0, o1):
            if bpartner[i] < 0:
                for t in range(ptr[i], ptr[i + 1]):
                    j = to[t]
                    if alive[j] and rank[qchain[j]] < rank[ci]:
                        partner[i] = Q[j]
        near = partner[o0:o1] >= 0
        if near.all():
            status[ci] = 1 if (bpartner[o0:o1] >= 0).all() else 2
            continue
        s = seg[o0:o1 - 1]  # n >= 1 here: an empty chain is near everywhere
        # close gaps no longer than tol between near stretches
        g = 0
        while g < n:
            if near[g]:
                g += 1
                continue
            g1 = g
            while g1 + 1 < n and not near[g1 + 1]:
                g1 += 1
            if g > 0 and g1 < n - 1 and npsum(s[g - 1:g1 + 1]) <= tol:
                near[g:g1 + 1] = True
            g = g1 + 1
        keep = np.ones(max(n - 1, 0), np.bool_)
        cut = np.zeros(n, np.bool_)
        i0 = 0
        while i0 < n:
            if not near[i0]:
                i0 += 1
                continue
            i1 = i0
            while i1 + 1 < n and near[i1 + 1]:
                i1 += 1
            if not npsum(s[i0:i1]) < min_run:  # a doubling, not a meeting
                n_runs += 1
                keep[i0:i1] = False
                if i0 > 0:
                    cut[i0] = True
                    cut_at[o0 + i0] = partner[o0 + i0]
                if i1 < n - 1:
                    cut[i1] = True
                    cut_at[o0 + i1] = partner[o0 + i1]
            i0 = i1 + 1
        if not keep.any():
            status[ci] = 3
            continue
        e0 = 0
        while e0 < n - 1:
            if not keep[e0]:
                e0 += 1
                continue
            e1 = e0
            while e1 + 1 < n - 1 and keep[e1 + 1]:
                e1 += 1
            runs[nr, 0], runs[nr, 1], runs[nr, 2] = ci, e0, e1
            runs[nr, 3], runs[nr, 4] = cut[e0], cut[e1 + 1]
            nr += 1
            alive[o0 + e0:o0 + e1 + 2] = True
            e0 = e1 + 1
    return status, runs[:nr], cut_at, n_runs


def corner_indices(P, chains, angle_deg=60.0, window=0.02) -> list[np.ndarray]:
    """Corners of each chain: interior vertices where the direction over ``window`` before and
    after turns by ≥ ``angle_deg``, keeping the local maximum within ``window``. Closed chains
    (``verts[0] == verts[-1]``) include the wrap-around; their corners may include index 0.

    Parameters
    ----------
    P : (n, 3) vertex positions
    chains : list of ``(verts, closed)``

    Returns
    -------
    list of sorted int64 index arrays into each chain's ``verts``
    """
    out = [np.empty(0, dtype=np.int64) for _ in chains]
    # all chains in one array; closed ones tripled for the wrap-around, and arc length jumping by
    # more than the window between chains so no look-up reaches into a neighbouring chain.
    # Built by index arithmetic, not chain by chain (the search merges ~500 chains a candidate)
    shut = np.fromiter((c for _, c in chains), dtype=bool, count=len(chains))
    body = np.fromiter((len(v) for v, _ in chains), dtype=np.int64, count=len(chains)) - shut
    use = np.flatnonzero(body >= 3)  # body: the chain's vertices, a closed one's end once
    if not len(use):
        return out
    flat = np.concatenate([chains[i][0] for i in use])
    start = np.concatenate(([0], np.cumsum(body[use] + shut[use])[:-1]))  # each chain's verts in flat
    n = np.where(shut[use], 3 * body[use], body[use])  # its positions in seq
    own = np.repeat(use, n)
    pos = np.arange(int(n.sum())) - np.repeat(np.concatenate(([0], np.cumsum(n)[:-1])), n)
    kk = body[own]
    seq = flat[np.repeat(start, n) + pos % kk]
    centre = np.where(shut[own], (pos >= kk) & (pos < 2 * kk), (pos >= 1) & (pos < kk - 1))
    X = P[seq]
    step = np.linalg.norm(np.diff(X, axis=0), axis=1)
    new_chain = own[1:] != own[:-1]
    step[new_chain] = 4.0 * window + 1.0
    s = np.r_[0.0, np.cumsum(step)]
    first = np.r_[0, np.flatnonzero(new_chain) + 1]
    lo_b = np.repeat(first, np.diff(np.r_[first, len(seq)]))
    hi_b = np.repeat(np.r_[first[1:], len(seq)] - 1, np.diff(np.r_[first, len(seq)]))
    idx = np.flatnonzero(centre)
    back = np.maximum(np.searchsorted(s, s[idx] - window, side="right") - 1, lo_b[idx])
    fwd = np.minimum(np.searchsorted(s, s[idx] + window, side="left"), hi_b[idx])
    a, b = X[idx] - X[back], X[fwd] - X[idx]
    cosang = np.einsum("ij,ij->i", a, b) / np.maximum(np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1), 1e-300)
    ang = np.full(len(seq), -1.0)
    ang[idx] = np.degrees(np.arccos(np.clip(cosang, -1.0, 1.0)))
    cand = idx[ang[idx] >= angle_deg]
    picked = {}
    for j in cand[np.argsort(-ang[cand], kind="stable")]:  # strongest first: non-maximum suppression
        i = int(own[j])
        mine = picked.setdefault(i, [])
        if all(abs(s[j] - s[o]) > window for o in mine):
            mine.append(j)
    for i, js in picked.items():
        v, closed = chains[i]
        k = len(v) - 1 if closed else len(v)
        off = first[np.searchsorted(first, js[0], side="right") - 1]
        loc = np.asarray(js, dtype=np.int64) - off
        out[i] = np.unique(loc % k if closed else loc)
    return out


def split_at(verts, closed, cut) -> list[np.ndarray]:
    """Split a chain at the given interior indices (a closed chain is first rotated to start at
    its first cut)."""
    cut = np.asarray(cut, dtype=np.int64)
    if len(cut) == 0:
        return [verts]
    if closed:
        ring = verts[:-1]
        ring = np.r_[ring[cut[0]:], ring[:cut[0]]]
        cut = cut - cut[0]
        verts = np.r_[ring, ring[:1]]
        cut = cut[1:]
    bounds = np.r_[0, cut, len(verts) - 1]
    return [verts[a:b + 1] for a, b in zip(bounds[:-1], bounds[1:]) if b > a]


def merge_wireframe(topo, labels, chains, *, tol, min_run=None, corner_angle=60.0, corner_window=0.02,
                    normals=None, tol_sharp=None, sharp_angle_deg=30.0) -> MergeResult:
    """Patch boundaries of ``labels`` + ``chains`` → list of :class:`~swfg.wireframe.Curve`.

    Parameters
    ----------
    topo : swfg.mesh.Topology
    labels : (m,) patch label per face
    chains : list of Chain (feature curves with their joined extensions)
    tol, min_run : near-duplicate tolerance and shortest doubled run (see
        :func:`remove_near_duplicates`)
    tol_sharp, sharp_angle_deg : the tolerance near boundary edges of |dihedral| ≥ this angle
    corner_angle, corner_window : corner detection (see :func:`corner_indices`)

    Returns
    -------
    MergeResult with the curves (kind by the majority of their edges' length; stage "crest" when
    any edge is a feature edge, else "extension" when any is an extension edge, else "boundary";
    ``sharp`` unset) and merge statistics.
    """
    Eb = patch_boundary_edges(topo, labels)
    sharp_e = patch_boundary_mask(topo, labels) & (np.degrees(np.abs(topo.dihedral)) >= sharp_angle_deg)
    pieces, stats = remove_near_duplicates(topo, np.unique(Eb), chains, tol, min_run=min_run, normals=normals,
                                           sharp_vertices=np.unique(topo.edges[sharp_e]), tol_sharp=tol_sharp)
    steps, _ = graph.chain_steps([v for v, _ in pieces])
    E = np.concatenate([Eb, steps]).astype(np.int64)
    code = np.concatenate([np.full(len(Eb), BOUNDARY)] + [np.asarray(k, dtype=np.int64) for _, k in pieces])
    eid = topo.edge_ids(E)
    if (eid < 0).any():
        bad = E[np.flatnonzero(eid < 0)[0]]
        raise ValueError(f"merge: curve step {bad.tolist()} is not a mesh edge")
    # one kind per mesh edge: the one of highest precedence
    edge_code = np.full(len(topo.edges), 99, dtype=np.int64)
    np.minimum.at(edge_code, eid, code)
    used = np.flatnonzero(edge_code < 99)
    P = topo.V
    chained = graph.chains(topo.edges[used])
    cuts = corner_indices(P, chained, corner_angle, corner_window)
    n_corners = int(sum(len(c) for c in cuts))
    # a loop through a junction must keep the junction as its ends (curves meet only at endpoints)
    deg = np.bincount(topo.edges[used].ravel(), minlength=len(P))
    cuts = [np.union1d(c, [0]).astype(np.int64) if closed and deg[v[0]] != 2 and len(c) else c
            for (v, closed), c in zip(chained, cuts)]
    parts = [part for (verts, closed), cut in zip(chained, cuts) for part in split_at(verts, closed, cut)]
    # kind of each part: the kind holding most of its length
    curves = []
    if parts:
        steps, owner = graph.chain_steps(parts)
        ids = topo.edge_ids(steps)
        w = np.zeros((len(parts), 3))
        np.add.at(w, (owner, edge_code[ids]), topo.edge_lengths[ids])
        kinds = np.argmax(w, axis=1)
        # stage: a part with any crest edge was made by the crest stage (its extensions only
        # join it to the network), one of extension edges only by the extension stage; the
        # majority kind alone would call a short crest line with long extensions an extension
        stage = np.where(w[:, FEATURE] > 0, FEATURE, np.where(w[:, EXTENSION] > 0, EXTENSION, BOUNDARY))
        curves = [made_curve(q, KINDS[k], CHAIN_STAGES[g]) for q, k, g in zip(parts, kinds.tolist(), stage.tolist())]
    stats["n_corners"] = n_corners
    return MergeResult(curves=curves, stats=stats)


def invariant_violations(curves, topo) -> list[str]:
    """What is wrong with a curve set, as messages (empty when every invariant holds):
    every curve a mesh-edge path with ≥ 2 vertices; no repeated vertex except a closed loop's
    ends; curves meet only at endpoints (an interior vertex belongs to one curve only, once)."""
    problems = []
    interior_count = np.zeros(len(topo.V), dtype=np.int64)
    end_count = np.zeros(len(topo.V), dtype=np.int64)
    for i, c in enumerate(curves):
        v = c.vertices
        if len(v) < 2:
            problems.append(f"curve {i}: fewer than 2 vertices")
            continue
        if (topo.edge_ids(c.edges) < 0).any():
            problems.append(f"curve {i}: not a mesh-edge path")
        body = v[:-1] if v[0] == v[-1] else v
        if len(np.unique(body)) < len(body):
            problems.append(f"curve {i}: repeated vertex")
        np.add.at(interior_count, v[1:-1], 1)
        np.add.at(end_count, [v[0], v[-1]], 1)
    bad = np.flatnonzero((interior_count > 1) | ((interior_count > 0) & (end_count > 0)))
    if len(bad):
        problems.append(f"{len(bad)} vertices where curves meet away from their endpoints, e.g. {bad[:5].tolist()}")
    return problems
