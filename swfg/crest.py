"""Crest lines (ridges and valleys) traced across triangles, and their strength filters
(paper §3.3.2–3.3.3; Ohtake et al. 2004, Yoshizawa et al. 2005; DESIGN.md §5 items 6–7).

Ridges are zero crossings of ``e_max`` where ``k_max > |k_min|`` and ``k_max`` is at a *maximum*
along ``t_max``; valleys are zero crossings of ``e_min`` where ``k_min < -|k_max|`` and ``k_min``
is at a *minimum* along ``t_min`` (a valley is a ridge of the surface seen from the other side).

Per mesh edge (i, j) the principal directions are oriented consistently first: where
``t_i · t_j < 0``, ``t_j`` and ``e_j`` are flipped (``e`` is odd in ``t``). The edge then carries a
crossing when ``e_i e_j < 0``, both ends satisfy the ridge (valley) condition, and the sign of
``de/ds`` along the mean direction ``t_i + t_j`` is negative (positive) — the test that excludes
the curvature minima (maxima) that are also zero crossings of ``e``. The crossing point is the
linear zero of ``e`` on the edge. Inside a triangle two crossings are joined by a segment and
three are joined to the triangle's centroid; the segment graph is chained into polylines with
:func:`swfg.graph.chains`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import graph
from .curvature import rms_curvature
from .params import check, is_number

KINDS = ("ridge", "valley")


@dataclass
class FeatureParams:
    """SWFG's crest lines inside each patch and their β filter (§3.3.2-3.3.3).

    kinds : crest-line kinds traced, "ridge" and/or "valley"; empty: no crest lines (nor their
        extensions; the ablation study's "no crest lines" variant)
    beta_l_ref : reading of the β filter (DESIGN.md §5.7; the value is ours): keep a line iff
        ∫C_r ds ≥ β_patch · beta_l_ref (a fraction of the diagonal)
    """

    kinds: tuple[str, ...] = KINDS
    beta_l_ref: float = 0.05

    def __post_init__(self):
        self.kinds = (self.kinds,) if isinstance(self.kinds, str) else tuple(self.kinds)
        check(set(self.kinds) <= set(KINDS), "features", "kinds", self.kinds, f"a subset of {KINDS}")
        check(is_number(self.beta_l_ref) and self.beta_l_ref >= 0, "features", "beta_l_ref",
              self.beta_l_ref, "a number >= 0")
_GENERIC = np.array([0.5122, 0.6931, 0.5071])  # any direction unlikely to be ⟂ to a crest's t


@dataclass
class CrestLine:
    """One traced crest line.

    Attributes
    ----------
    points : (p, 3) exact polyline (crossing points on edges, centroids of 3-crossing triangles)
    vertices : (k,) snapped mesh-edge chain: a simple path along mesh edges through the edge
        endpoint nearest to each crossing (a closed line repeats its first vertex)
    kind : "ridge" | "valley"
    length : polyline length
    strength : ∫|k| ds along the polyline, k = k_max (ridge) or k_min (valley) (Ohtake 2004)
    rms_integral : ∫ C_r ds, C_r = sqrt(k_max² + k_min²) (Eq. 11)
    point_vertices : (p,) the mesh vertex each point was snapped to (before the path was made
        simple), so a piece of ``vertices`` can recover its piece of ``points``
    """

    points: np.ndarray
    vertices: np.ndarray
    kind: str
    length: float
    strength: float
    rms_integral: float
    point_vertices: np.ndarray | None = None

    @property
    def closed(self) -> bool:
        return len(self.vertices) > 3 and self.vertices[0] == self.vertices[-1]


def _edge_crossings(topo, curv, kind, edge_mask):
    """Crossing parameter ``lam`` (NaN where none) per edge for one kind, and the curvature ``k``
    of that kind. The crossings of the whole mesh are kept on ``curv`` (they depend on the
    curvature alone; the search traces every candidate's patch interiors with the same one)."""
    lam, k = prepare_crossings(topo, curv, (kind,))[kind]
    return np.where(edge_mask, lam, np.nan), k


def prepare_crossings(topo, curv, kinds=KINDS) -> dict:
    """Every edge's crossings of ``kinds`` (:func:`_edge_crossings`), computed now unless kept on
    ``curv`` already; they travel with ``curv`` (a background worker computes them with it).

    Returns
    -------
    ``{kind: (lam, k)}`` for every kind computed so far
    """
    memo = curv.__dict__.setdefault("_edge_crossings", {})
    for kind in kinds:
        if kind not in memo:
            memo[kind] = _all_edge_crossings(topo, curv, kind)
    return memo


def _all_edge_crossings(topo, curv, kind):
    """:func:`_edge_crossings` on every edge."""
    a, b = topo.edges[:, 0], topo.edges[:, 1]
    if kind == "ridge":
        k, t, e = curv.k_max, curv.t_max, curv.e_max
        ok = curv.k_max > np.abs(curv.k_min)
        want = -1.0  # de/ds < 0: a maximum of k_max
    else:
        k, t, e = curv.k_min, curv.t_min, curv.e_min
        ok = curv.k_min < -np.abs(curv.k_max)
        want = 1.0  # de/ds > 0: a minimum of k_min
    # Symbolic perturbation: on symmetric meshes vertices can lie exactly on a crest, with e
    # exactly 0 or at the fit's rounding level (~1e-7 relative: normal equations) and a random
    # sign, which breaks the line into fragments (or drops it). Such an e is replaced by a tiny
    # value of one sign *in a fixed orientation of t* (t·G > 0, G a generic fixed direction), so
    # neighbouring on-crest vertices, whose t are parallel, agree and the crest passes
    # consistently beside them.
    tiny = 1e-5 * max(float(np.median(np.abs(e))), 1e-300)
    e = np.where(np.abs(e) <= tiny, tiny * np.where(t @ _GENERIC >= 0, 1.0, -1.0), e)
    flip = np.where(np.einsum("ij,ij->i", t[a], t[b]) < 0, -1.0, 1.0)
    ea, eb = e[a], e[b] * flip
    tbar = t[a] + t[b] * flip[:, None]
    d = topo.V[b] - topo.V[a]
    slope = (eb - ea) * np.einsum("ij,ij->i", d, tbar)
    hit = ok[a] & ok[b] & (ea * eb < 0) & (slope * want > 0)
    lam = np.full(len(a), np.nan)
    lam[hit] = ea[hit] / (ea[hit] - eb[hit])
    return lam, k


def _simple_path(seq, closed):
    """Drop consecutive repeats and cut out loops so no vertex repeats (closed: ends equal)."""
    body = np.asarray(seq[:-1] if closed else seq)
    if closed:  # the last nodes may snap to the first vertex too: that is the closing edge
        keep = len(body)
        while keep > 1 and body[keep - 1] == body[0]:
            keep -= 1
        body = body[:keep]
    out, pos = [], {}
    for v in body:
        v = int(v)
        if out and out[-1] == v:
            continue
        j = pos.get(v)
        if j is not None:  # revisit: remove the loop between the two visits
            for w in out[j + 1:]:
                del pos[w]
            del out[j + 1:]
            continue
        pos[v] = len(out)
        out.append(v)
    if closed and len(out) >= 3:
        out.append(out[0])
    return np.asarray(out, dtype=np.int64)


def _simple_paths(seq, start, lens, closed) -> list[np.ndarray]:
    """:func:`_simple_path` of each chain ``seq[start[i]:start[i] + lens[i]]`` (``closed[i]``).
    An open chain that repeats no vertex once its consecutive repeats are dropped is that
    sequence: those are done together, in numpy; closed chains and chains with a loop to cut
    out go through :func:`_simple_path` one by one."""
    seq = np.asarray(seq, dtype=np.int64)
    owner = np.repeat(np.arange(len(lens)), lens)
    keep = np.ones(len(seq), dtype=bool)
    keep[1:] = (seq[1:] != seq[:-1]) | (owner[1:] != owner[:-1])  # drops consecutive repeats
    kept, kowner = seq[keep], owner[keep]
    count = np.bincount(kowner, minlength=len(lens))
    kstart = np.concatenate(([0], np.cumsum(count)[:-1]))
    m = int(seq.max(initial=0)) + 1
    key = np.sort(kowner * m + kept)
    slow = np.asarray(closed, dtype=bool).copy()
    slow[key[1:][key[1:] == key[:-1]] // m] = True  # a vertex repeats: a loop to cut out
    return [_simple_path(seq[s0:s0 + n], c) if sl else kept[k0:k0 + k]
            for s0, n, k0, k, sl, c in zip(start.tolist(), np.asarray(lens).tolist(), kstart.tolist(),
                                           count.tolist(), slow.tolist(), closed)]


def crest_lines(topo, curv, faces=None, kinds=KINDS, labels=None) -> list[CrestLine]:
    """Trace ridge and/or valley lines.

    Parameters
    ----------
    topo : swfg.mesh.Topology
    curv : swfg.curvature.Curvature of the same mesh
    faces : optional (f,) face ids or (m,) bool mask; tracing is restricted to these faces
        (SWFG runs it inside each patch)
    kinds : subset of ("ridge", "valley")
    labels : optional (m,) int per-face patch labels; lines are cut where they cross from one
        label to another, so one call traces every patch interior separately (the same lines as
        one call per patch with ``faces``, at the cost of one)

    Returns
    -------
    list of CrestLine, ridges first, each list in the deterministic order of
    :func:`swfg.graph.chains`.
    """
    kinds = tuple(kinds) if not isinstance(kinds, str) else (kinds,)
    bad = [k for k in kinds if k not in KINDS]
    if bad:
        raise ValueError(f"crest kinds must be among {KINDS}, got {bad}")
    m, ne = len(topo.F), len(topo.edges)
    if faces is None:
        fmask = np.ones(m, dtype=bool)
    else:
        faces = np.asarray(faces)
        if faces.dtype == bool:
            if faces.shape != (m,):
                raise ValueError(f"face mask must have shape ({m},), got {faces.shape}")
            fmask = faces
        else:
            if faces.size and (faces.min() < 0 or faces.max() >= m):
                raise ValueError(f"face ids out of range [0, {m})")
            fmask = np.zeros(m, dtype=bool)
            fmask[faces.astype(np.int64)] = True
    cut = None
    if labels is not None:
        labels = np.asarray(labels)
        if labels.shape != (m,):
            raise ValueError(f"labels must have shape ({m},), got {labels.shape}")
        ef = topo.edge_faces
        cut = (ef[:, 1] >= 0) & (labels[ef[:, 0]] != labels[np.maximum(ef[:, 1], 0)])
    fe = topo.face_edges
    emask = np.zeros(ne, dtype=bool)
    emask[fe[fmask].ravel()] = True
    V, E = topo.V, topo.edges
    cr = rms_curvature(curv)
    out = []
    for kind in kinds:
        lam, k = _edge_crossings(topo, curv, kind, emask)
        has = ~np.isnan(lam)
        if not has.any():
            continue
        # node ids: edge crossings 0..ne-1, face centroids ne + face, and with ``cut`` one node
        # per side of a cut edge, ne + m + 2 * edge + side. Attributes are made only for the
        # nodes the segments use (at 1M faces a few percent of the 2.5M ids: dense node arrays
        # cost ~100 MB and ~2 s there), with the same per-element arithmetic as dense arrays.
        he = np.flatnonzero(has)
        pos = np.full(ne, -1, dtype=np.int64)
        pos[he] = np.arange(len(he))
        l, a, b = lam[he], E[he, 0], E[he, 1]
        P_e = V[a] + l[:, None] * (V[b] - V[a])
        K_e = (1 - l) * k[a] + l * k[b]
        C_e = (1 - l) * cr[a] + l * cr[b]
        S_e = np.where(l < 0.5, a, b)  # snapped vertex
        hf = has[fe] & fmask[:, None]
        nf = hf.sum(axis=1)
        two = np.flatnonzero(nf == 2)
        three = np.flatnonzero(nf == 3)
        # node of each face-edge slot: the edge's crossing, or one per side of an edge between
        # two labels (so lines stop at patch boundaries)
        slot = fe
        if cut is not None:
            side = (topo.edge_faces[fe] == np.arange(m)[:, None, None])[..., 1]
            slot = np.where(cut[fe], ne + m + 2 * fe + side, fe)
        # 2 crossings: the segment between them; 3 crossings: each to the centroid node
        sel = slot[two][hf[two]].reshape(-1, 2)
        c_id = ne + three
        segs = np.concatenate([sel] + [np.stack([slot[three, i], c_id], axis=1) for i in range(3)])
        if len(segs) == 0:
            continue
        # the used nodes renumbered in increasing id order: graph.chains orders its output by id,
        # so the chains come out as they would on the global ids
        used = graph.unique_keys(segs.ravel())
        segs = np.searchsorted(used, segs)
        on_edge = np.where(used < ne, used, (used - ne - m) // 2)  # the edge of an edge or side node
        row = pos[np.where(used < ne + m, np.minimum(used, ne - 1), on_edge)]
        P, K, C, S = P_e[row], K_e[row], C_e[row], S_e[row]
        if len(three):
            at = np.searchsorted(used, c_id)
            P[at] = P_e[pos[fe[three]]].mean(axis=1)
            K[at] = K_e[pos[fe[three]]].mean(axis=1)
            C[at] = C_e[pos[fe[three]]].mean(axis=1)
            tri = topo.F[three]
            dist = np.linalg.norm(V[tri] - P[at][:, None, :], axis=2)
            S[at] = tri[np.arange(len(three)), np.argmin(dist, axis=1)]
        found = graph.chains(segs)
        # every line's measures at once (the same arithmetic per line: the search traces a few
        # hundred short lines per candidate, and a few numpy calls per line cost more than the work)
        lens = np.fromiter((len(nodes) for nodes, _ in found), dtype=np.int64, count=len(found))
        start = np.concatenate(([0], np.cumsum(lens)[:-1]))
        nodes = np.concatenate([nodes for nodes, _ in found])
        pts, kn, cn, sn = P[nodes], np.abs(K[nodes]), C[nodes], S[nodes]
        ds = np.linalg.norm(np.diff(pts, axis=0), axis=1)  # across two lines too: never summed
        length = graph.segment_sums(ds, start, lens - 1)
        strength = graph.segment_sums(0.5 * (kn[1:] + kn[:-1]) * ds, start, lens - 1)
        rms_integral = graph.segment_sums(0.5 * (cn[1:] + cn[:-1]) * ds, start, lens - 1)
        paths = _simple_paths(sn, start, lens, [closed for _, closed in found])
        for i, (s0, n) in enumerate(zip(start.tolist(), lens.tolist())):
            out.append(CrestLine(points=pts[s0:s0 + n], vertices=paths[i], kind=kind, length=float(length[i]),
                                 strength=float(strength[i]), rms_integral=float(rms_integral[i]),
                                 point_vertices=sn[s0:s0 + n]))
    return out


# --------------------------------------------------------------------------------------------
# filters (§3.3.3)


def filter_ohtake(lines, T: float) -> list[CrestLine]:
    """Keep the lines whose integrated curvature ∫|k| ds ≥ ``T`` (Ohtake 2004; scale-free)."""
    if not np.isfinite(T) or T < 0:
        raise ValueError(f"Ohtake threshold T must be a finite number >= 0, got {T!r}")
    return [c for c in lines if c.strength >= T]


def beta(curv, vertices=None) -> float:
    """Mean RMS curvature over ``vertices`` (all when None): the paper's β (Eq. 10–11)."""
    cr = rms_curvature(curv)
    if vertices is not None:
        vertices = np.asarray(vertices)
        cr = cr[vertices]
    return float(cr.mean()) if len(cr) else 0.0


def filter_beta(lines, beta: float, l_ref: float = 0.05, diagonal: float = 1.0) -> list[CrestLine]:
    """The paper's β filter, read as DESIGN.md §5.7: keep a line iff ∫C_r ds ≥ β · l_ref · diagonal,
    i.e. it carries at least the curvature of an average line of length ``l_ref`` (a fraction of
    the bounding-box diagonal; the paper's "longer than β" compares a length with a curvature)."""
    if not np.isfinite(beta) or beta < 0:
        raise ValueError(f"beta must be a finite number >= 0, got {beta!r}")
    if not np.isfinite(l_ref) or l_ref < 0:
        raise ValueError(f"l_ref must be a finite number >= 0, got {l_ref!r}")
    bar = beta * l_ref * diagonal
    return [c for c in lines if c.rms_integral >= bar]


def line_patches(topo, labels, lines) -> np.ndarray:
    """(len(lines),) the patch holding most of each line's vertices (a vertex counts for the
    label of one of its faces)."""
    vf = topo.vertex_faces
    vlab = labels[vf.indices[vf.indptr[:-1]]]
    ids = np.repeat(np.arange(len(lines)), [len(c.vertices) for c in lines])
    lab = vlab[np.concatenate([c.vertices for c in lines])]
    k = int(labels.max()) + 1
    keys, counts = np.unique(ids * k + lab, return_counts=True)
    order = np.lexsort((-counts, keys // k))
    first = np.unique(keys[order] // k, return_index=True)[1]
    return (keys[order][first] % k).astype(np.int64)


def patch_betas(topo, curv, labels) -> np.ndarray:
    """(k,) β of Eq. 10 per patch: :func:`beta` over the vertices of each patch's faces, for all
    patches in one pass. The paper uses one β per model (0.004 for the tap, Fig. 8); a patch's own
    β keeps a weak line on a flat part from being judged against the curvature of a fillet."""
    n, k = len(topo.V), int(labels.max()) + 1
    keys = graph.unique_keys(np.repeat(labels, 3) * n + topo.F.ravel())  # (patch, vertex) pairs
    lab, verts = keys // n, keys % n
    cr = rms_curvature(curv)
    return np.bincount(lab, weights=cr[verts], minlength=k) / np.maximum(np.bincount(lab, minlength=k), 1)


def filter_beta_per_patch(topo, curv, labels, lines, l_ref: float) -> list[CrestLine]:
    """:func:`filter_beta` with each line judged against the β of the patch holding it."""
    if not lines:
        return []
    patch = line_patches(topo, labels, lines)
    betas = patch_betas(topo, curv, labels)
    kept = []
    for q in np.unique(patch):
        kept += filter_beta([lines[i] for i in np.flatnonzero(patch == q)], betas[q], l_ref,
                            diagonal=topo.diagonal)
    return kept
