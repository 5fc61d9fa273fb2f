"""Endpoint extension of feature curves (paper §3.3.3–3.3.4, Eq. 12–14; DESIGN.md §5.8).

From every open endpoint of a kept feature curve a walk over mesh vertices adds, step by step,
the one-ring neighbour that scores best under the weight function of Eq. 12

    F = λ L_cur + (1 − λ) L_ang

* ``L_cur`` (Eq. 13) — the candidate's curvature normalised within its own closed one-ring,
  ``(k(c) − min_ring) / (max_ring − min_ring)`` with ``k = max(|k_max|, |k_min|)``: 1 for the
  ring's most curved vertex. The paper writes Eq. 13 as the distance *from* the ring's highest
  value; it is flipped here so that, like ``L_ang``, larger is better (otherwise the search would
  run away from the weak features it is meant to follow).
* ``L_ang`` (Eq. 14) — the cosine between the step and the curve's mean end tangent ``t_avg``
  (mean unit direction over the last ``tangent_length`` of the curve), updated as the walk goes
  (an exponential mean of the steps, kept in the tangent plane) so an extension can follow a
  curved surface.

A walk stops when it reaches a *target*: a patch-boundary vertex, a vertex of another feature
curve, a vertex of its own curve farther than ``max_length`` along it (closing a loop), or a
vertex of an extension accepted before it. A target in the ring that is not behind the walk
(cos > -0.2) is taken at once: joining is the point of the extension ("only by extending the
end point to close the curve can a complete wireframe be formed", §3.3.3). A walk that has not
joined after ``max_length`` (or is boxed in by its own path) is dropped.

All walkers advance together, one vectorised step per iteration; the only sequential part (an
extension accepted earlier becomes a target for later ones) is resolved afterwards on the
finished paths, which is exact because mesh-edge paths on a manifold cannot cross without
sharing a vertex.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .graph import chain_steps, segment_cumsums, unique_keys
from .params import check, is_number

#: how many of the walker's last path vertices are excluded as candidates (short loops);
#: longer loops are caught when the paths are resolved.
_RECENT = 8


@dataclass
class ExtensionParams:
    """Endpoint extension (Eq. 12-14); lengths are fractions of the diagonal.

    lam : λ of Eq. 12, weight of the curvature term against the direction term. The paper gives
        no value ("used to control the weight of the two terms for different meshes"); 0.5 (ours)
        weighs them equally: on a weak feature the curvature term steers, elsewhere the curve's
        own direction does, as §3.3.3 describes.
    max_length : length cap of one extension (ours); an extension that has not joined another
        curve or a patch boundary by then is dropped; 0: no extension at all (the ablation
        study's "no extension" variant)
    tangent_length : length over which the curve's end tangent t_avg is averaged (ours)
    """

    lam: float = 0.5
    max_length: float = 0.1
    tangent_length: float = 0.02

    def __post_init__(self):
        check(is_number(self.lam) and 0 <= self.lam <= 1, "extension", "lam", self.lam, "in [0, 1]")
        for name in ("max_length", "tangent_length"):
            v = getattr(self, name)
            check(is_number(v) and v >= 0, "extension", name, v, "a number >= 0")


@dataclass
class Extension:
    """One endpoint's extension.

    Attributes
    ----------
    curve : index of the extended curve in the input list
    end : 0 when ``curves[curve][0]`` was extended, 1 for ``curves[curve][-1]``
    vertices : (k,) int64 path from the endpoint (first) to where the walk stopped (last)
    joined : the walk reached a target (only joined extensions belong in a wireframe)
    length : path length
    """

    curve: int
    end: int
    vertices: np.ndarray
    joined: bool
    length: float


def neighbour_table(topo) -> np.ndarray:
    """(n, D) int64 one-ring of every vertex padded with -1, ``D`` the maximum valence."""
    A = topo.vertex_adjacency
    deg = np.diff(A.indptr)
    n = len(deg)
    T = np.full((n, max(int(deg.max()), 1)), -1, dtype=np.int64)
    rows = np.repeat(np.arange(n), deg)
    T[rows, np.arange(len(A.indices)) - A.indptr[rows]] = A.indices
    return T


def curvature_term(topo, k: np.ndarray) -> np.ndarray:
    """(n,) ``L_cur`` of Eq. 13 (flipped, see module doc) for every vertex.

    Parameters
    ----------
    topo : swfg.mesh.Topology
    k : (n,) per-vertex curvature magnitude, e.g. ``max(|k_max|, |k_min|)``

    Returns
    -------
    (n,) in [0, 1]; 0 where the closed one-ring is uniform (no curvature cue there).
    """
    k = np.asarray(k, dtype=np.float64)
    A = topo.vertex_adjacency
    has = np.diff(A.indptr) > 0
    vals = k[A.indices]
    lo, hi = k.copy(), k.copy()
    starts = A.indptr[:-1][has]
    if len(starts):
        lo[has] = np.minimum(lo[has], np.minimum.reduceat(vals, starts))
        hi[has] = np.maximum(hi[has], np.maximum.reduceat(vals, starts))
    span = hi - lo
    ok = span > 1e-12 * max(float(np.abs(k).max(initial=0.0)), 1e-300)
    return np.where(ok, (k - lo) / np.where(ok, span, 1.0), 0.0)


def end_tangents(P: np.ndarray, chains, ends, tangent_length: float) -> np.ndarray:
    """(W, 3) unit mean direction of the last ``tangent_length`` of each chain at one of its
    ends (``ends``: 0 its first vertex, 1 its last), pointing out of that end; at least one
    segment is always used, and the segment that reaches ``tangent_length`` is counted.

    Every chain advances one segment per step from its end, so each sum adds the same unit
    segments in the same order as one chain at a time would (the same bits).

    Parameters
    ----------
    P : (n, 3) float
    chains : list of W (k_w,) int vertex chains, ``k_w >= 2``
    ends : (W,) int in {0, 1}
    """
    W = len(chains)
    size = np.array([len(c) for c in chains], dtype=np.int64)
    cat = np.concatenate(chains).astype(np.int64)
    start = np.cumsum(size) - size
    ends = np.asarray(ends, dtype=np.int64)
    # the chain's j-th vertex counted from the end: start + j, or start + size - 1 - j
    base = np.where(ends == 0, start, start + size - 1)
    sign = np.where(ends == 0, 1, -1)
    t = np.zeros((W, 3))
    first = np.zeros((W, 3))
    along = np.zeros(W)
    todo = np.arange(W)
    for j in range(int(size.max()) - 1):
        a = cat[base[todo] + sign[todo] * j]
        b = cat[base[todo] + sign[todo] * (j + 1)]
        seg = P[a] - P[b]
        ln = np.linalg.norm(seg, axis=1)
        unit = seg / np.maximum(ln, 1e-300)[:, None]
        if j == 0:
            t[todo], first[todo], along[todo] = unit, unit, ln
        else:
            t[todo], along[todo] = t[todo] + unit, along[todo] + ln
        todo = todo[(along[todo] < tangent_length) & (j + 2 < size[todo])]
        if len(todo) == 0:
            break
    nt = np.array([np.linalg.norm(x) for x in t])  # a vector's norm (its dot product), as before
    return np.where((nt > 0)[:, None], t / np.where(nt > 0, nt, 1.0)[:, None], first)


def _owners_and_arcs(P, chains):
    """``owner`` (n,): the chain a vertex lies on (-1 none, -2 several: a feature junction, a
    target for all); ``arc`` (2, n): its distance along that chain from the chain's first (0)
    and last (1) vertex, for the self-join rule (where chains share a vertex, the later chain's
    value and, along one chain, the later position's)."""
    n = len(P)
    size = np.array([len(c) for c in chains], dtype=np.int64)
    cat = np.concatenate(chains).astype(np.int64)
    which = np.repeat(np.arange(len(chains)), size)
    pair = unique_keys(cat * len(chains) + which)  # distinct (vertex, chain)
    pv, pc = pair // len(chains), pair % len(chains)
    owner = np.full(n, -1, dtype=np.int64)
    owner[pv] = np.where(np.bincount(pv, minlength=n)[pv] == 1, pc, -2)
    pairs, _ = chain_steps(chains)
    step = np.linalg.norm(P[pairs[:, 1]] - P[pairs[:, 0]], axis=1)
    start = np.cumsum(size) - size
    ns = np.maximum(size - 1, 0)
    along = segment_cumsums(step, np.cumsum(ns) - ns, ns)  # each chain's np.cumsum of its steps
    s0 = np.zeros(len(cat))
    s0[np.arange(len(cat)) != start[which]] = along
    total = s0[(start + size - 1)[which]]
    last = len(cat) - 1 - np.unique(cat[::-1], return_index=True)[1]  # the last position of each vertex
    arc = np.zeros((2, n))
    arc[0, cat[last]], arc[1, cat[last]] = s0[last], (total - s0)[last]
    return owner, arc


def extend_endpoints(topo, curves, k, targets, *, lam: float = 0.5, max_length: float = 0.1,
                     tangent_length: float = 0.02, normals=None) -> list[Extension]:
    """Extend the open endpoints of ``curves`` by the best-first walk of Eq. 12–14.

    Parameters
    ----------
    topo : swfg.mesh.Topology
    curves : list of (k_i,) int vertex chains (mesh-edge paths); closed chains and single
        vertices are not extended
    k : (n,) per-vertex curvature magnitude used by ``L_cur``
    targets : (n,) bool, vertices the walks may join (patch boundaries, mesh boundary)
    lam : λ of Eq. 12, weight of the curvature term (0 = follow the tangent only)
    max_length : length cap of one extension (same units as the mesh)
    tangent_length : length of curve over which the end tangent ``t_avg`` is averaged
    normals : (n, 3) unit normals for keeping the tangent in the tangent plane
        (default ``topo.vertex_normals``)

    Returns
    -------
    list of Extension, one per walked endpoint (joined or dropped), in curve/end order. Joined
    extensions never share a vertex except where one joins another; an endpoint reached by an
    earlier extension comes back joined with the one-vertex path ``[endpoint]``.
    """
    if not 0.0 <= lam <= 1.0:
        raise ValueError(f"lambda must be in [0, 1], got {lam}")
    P = topo.V
    N = topo.vertex_normals if normals is None else np.asarray(normals, dtype=np.float64)
    targets = np.asarray(targets, dtype=bool)
    Lcur = curvature_term(topo, k)
    chains = [np.asarray(c, dtype=np.int64) for c in curves]

    if not chains:
        return []
    owner, arc = _owners_and_arcs(P, chains)

    # walkers: one per open endpoint not already on a target, in curve/end order
    size = np.array([len(c) for c in chains], dtype=np.int64)
    head = np.array([c[0] if len(c) else -1 for c in chains], dtype=np.int64)
    tail = np.array([c[-1] if len(c) else -1 for c in chains], dtype=np.int64)
    open_ = np.flatnonzero((size >= 2) & (head != tail))
    cid = np.repeat(open_, 2)
    end = np.tile([0, 1], len(open_))
    v0 = np.where(end == 0, head[cid], tail[cid])
    keep = ~targets[v0] & (owner[v0] != -2)
    cid, end, starts = cid[keep], end[keep], v0[keep]
    W = len(starts)
    if W == 0:
        return []
    t = end_tangents(P, [chains[i] for i in cid], end, tangent_length)
    Nbr = neighbour_table(topo)
    mean_edge = float(topo.edge_lengths.mean())
    n_steps = int(min(np.ceil(3.0 * max_length / max(mean_edge, 1e-300)) + 2, 5000))
    path = np.full((W, n_steps + 1), -1, dtype=np.int64)
    path[:, 0] = starts
    length = np.zeros(W)
    joined = np.zeros(W, dtype=bool)
    active = np.ones(W, dtype=bool)
    steps = np.zeros(W, dtype=np.int64)
    for step in range(1, n_steps + 1):
        a = np.flatnonzero(active)
        if len(a) == 0:
            break
        cur = path[a, step - 1]
        cand = Nbr[cur]  # (A, D)
        valid = cand >= 0
        cs = np.where(valid, cand, 0)
        mine = owner[cs] == cid[a, None]
        own_far = mine & (arc[end[a, None], cs] > max_length)
        lo = max(0, step - _RECENT)
        recent = (cand[:, :, None] == path[a, None, lo:step]).any(axis=2)
        blocked = ~valid | (mine & ~own_far) | recent
        is_t = (targets[cs] | (owner[cs] == -2) | ((owner[cs] >= 0) & ~mine) | own_far) & ~blocked
        d = P[cs] - P[cur][:, None, :]
        el = np.linalg.norm(d, axis=2)
        d /= np.maximum(el, 1e-300)[..., None]
        lang = np.einsum("adk,ak->ad", d, t[a])
        score = lam * Lcur[cs] + (1.0 - lam) * lang  # Eq. 12
        score[blocked] = -np.inf
        fwd_t = is_t & (lang > -0.2)  # not backwards: side-on counts as reaching it
        has_t = fwd_t.any(axis=1)
        choice = np.where(has_t, np.argmax(np.where(fwd_t, score, -np.inf), axis=1), np.argmax(score, axis=1))
        r = np.arange(len(a))
        dead = ~np.isfinite(score[r, choice])
        nxt = cand[r, choice]
        go = ~dead
        path[a[go], step] = nxt[go]
        steps[a[go]] = step
        length[a[go]] += el[r, choice][go]
        hit = go & is_t[r, choice]
        joined[a[hit]] = True
        # t_avg^+: exponential mean of the steps over ~tangent_length, kept tangent to the surface
        w = (el[r, choice] / max(tangent_length, 1e-300))[:, None]
        tn = t[a] + w * d[r, choice]
        nn = N[np.where(go, nxt, cur)]
        tn -= np.einsum("ak,ak->a", tn, nn)[:, None] * nn
        norm = np.linalg.norm(tn, axis=1, keepdims=True)
        t[a] = np.where(norm > 1e-12, tn / np.maximum(norm, 1e-300), t[a])
        stop = dead | hit | (length[a] >= max_length)
        active[a[stop]] = False

    return _resolve(P, path, steps, joined, cid, end)


def _resolve(P, path, steps, joined, cid, end) -> list[Extension]:
    """The walks made into extensions in order, each accepted one a target for the ones after
    it: a walk that meets an accepted extension ends there, joined; one that starts where an
    accepted one ends comes back as its endpoint alone, joined; one that revisits a vertex
    beyond the walk's recent window is dropped.

    Parameters
    ----------
    P : (n, 3) vertex positions
    path : (W, S) int64 the walks' vertices (-1 after the last); steps : (W,) int64 their steps
    joined : (W,) bool the walk reached a target; cid, end : (W,) int64 its curve and end
    """
    # what does not depend on the walks before is computed for all at once (the loop ran ~20 µs
    # a walk on its own numpy calls): the walks' vertices flat, walk after walk, their steps'
    # lengths (``el[off[w] + j]``: step j of walk w; the pairs across two walks are never read)
    # and the first step of each walk that revisits one of its vertices (its whole length: none)
    size = steps + 1
    flat = path[np.arange(path.shape[1]) < size[:, None]]
    off = np.concatenate(([0], np.cumsum(size)[:-1]))
    el = np.linalg.norm(P[flat[1:]] - P[flat[:-1]], axis=1)
    walk = np.repeat(np.arange(len(size)), size)
    at = np.arange(len(flat)) - off[walk]
    o = np.lexsort((at, flat, walk))
    wo, fo, ao = walk[o], flat[o], at[o]
    again = (wo[1:] == wo[:-1]) & (fo[1:] == fo[:-1])
    revisit = size.copy()
    np.minimum.at(revisit, wo[1:][again], ao[1:][again])
    taken = np.zeros(len(P), dtype=bool)
    out = []
    for w, (c, e, k, o0, r, ok) in enumerate(zip(cid.tolist(), end.tolist(), size.tolist(), off.tolist(),
                                                 revisit.tolist(), joined.tolist())):
        p = path[w, :k]
        if taken[p[0]]:  # an extension accepted earlier already ends at this endpoint
            out.append(Extension(curve=c, end=e, vertices=p[:1], joined=True, length=0.0))
            continue
        if k > 1:
            hit = taken[p[1:]]
            if hit.any():
                p, ok = p[: int(hit.argmax()) + 2], True
        # a loop back onto its own path (beyond the recent window) makes the path non-simple
        if r < len(p):
            ok = False
        # the same sum as of the truncated path's own step lengths: the same values in order
        seg = el[o0:o0 + len(p) - 1].sum() if len(p) > 1 else 0.0
        ok = ok and len(p) > 1
        if ok:
            taken[p] = True
        out.append(Extension(curve=c, end=e, vertices=p, joined=ok, length=float(seg)))
    return out
