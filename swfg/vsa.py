"""Variational Shape Approximation (Cohen-Steiner, Alliez & Desbrun 2004) with the L2,1 metric.

A partition is a per-face label array; every label is one proxy (a unit normal ``N_i``). With face
normals ``n_f`` and areas ``A_f`` the L2,1 error of a face is ``A_f |n_f - N_i|^2`` and the best
proxy of a region is its area-weighted mean normal, for which the region's energy is
``2 (A_R - |S_R|)`` with ``S_R = sum A_f n_f``.

Invariants kept by every function here: labels are contiguous ``0..k-1`` numbered by first face
(:func:`compact`), cover every face, and every patch is edge-connected (flooding grows each region
from one seed across shared edges; merges join adjacent regions; splits flood inside one region).
Lloyd energies never increase: an iteration whose energy would rise is rejected and ends the run.
The flood is the one numba kernel (a heap cannot be vectorised); everything else is numpy. Splits
work on :func:`restrict`-ed sub-meshes so that their cost follows the patch, not the mesh.

SWFG's post-processing (coplanar merge, alpha separation, boundary relabelling, Alg. 1 smoothing)
lives in :mod:`swfg.patches`, the patch-count search (Fig. 6) in :mod:`swfg.search`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .graph import connected_components, unique_keys
from .jit import njit
from .mesh import Topology
from .npsum import npsum
from .params import check, is_number
from .spatial import morton_order

SEEDINGS = ("hierarchical", "incremental", "random")

#: errors and energies closer than this fraction of the mesh's area scale are ties (see :func:`quantum`)
TIE_RESOLUTION = 1e-9


@dataclass
class VSAParams:
    """Parameters of plain VSA (:func:`vsa`); SWFG's post-processing has its own
    (:class:`swfg.patches.PatchParams`), and so has the patch-count search
    (:class:`swfg.search.SearchParams`).

    seeding : "hierarchical" (CGAL-style: double the proxies, each into a worst region, relax),
        "incremental" (one proxy at a time into the worst region, relax) or "random" (by the
        ``seed`` argument of :func:`vsa`).
    max_iter, tol : Lloyd cap and relative-energy-drop stop (DESIGN §5.1).
    n_relax : Lloyd iterations after each seeding insertion.
    max_teleports : teleport attempts after convergence (merge the cheapest adjacent pair, reseed in
        the worst region; kept only when the energy drops).
    teleport_iter : Lloyd iterations after each teleport (the partition around the moved proxy
        settles in a few: 5 gave energies within 0.2 % of 10 on the vase and telescope stand-ins,
        and a full ``max_iter`` run per teleport was a third of the VSA time).
    coarse_above, coarse_faces : a cold start (no warm-start labels) on a mesh of more than
        ``coarse_above`` faces first runs the whole VSA on the mesh decimated to
        ``max(coarse_faces, 50 k)`` faces (:mod:`swfg.coarse`) and carries that partition over
        (:func:`coarse_start`), so seeding and most relaxation cost the coarse mesh's faces;
        Lloyd and the teleports then finish on the mesh. At 1M faces and 50 proxies VSA took
        16.3 → 7.9 CPU-s at L2,1 energy 0.305 → 0.237 on a HexMe part and 19.1 → 9.2 s at
        0.0691 → 0.0682 on a torus (README, Design notes). None: never; below 200k faces (the
        stand-ins, HexMe parts at 50k) nothing changes.
    """

    seeding: str = "hierarchical"
    max_iter: int = 30
    tol: float = 1e-4
    n_relax: int = 3
    max_teleports: int = 4
    teleport_iter: int = 5
    coarse_above: int | None = 200_000
    coarse_faces: int = 5000

    def __post_init__(self):
        check(self.seeding in SEEDINGS, "vsa", "seeding", self.seeding, f"one of {SEEDINGS}")
        for name in ("max_iter", "n_relax", "teleport_iter"):
            check(getattr(self, name) >= 1, "vsa", name, getattr(self, name), ">= 1")
        check(self.max_teleports >= 0, "vsa", "max_teleports", self.max_teleports, ">= 0")
        check(is_number(self.tol) and self.tol >= 0, "vsa", "tol", self.tol, "a number >= 0")
        check(self.coarse_above is None or self.coarse_above >= 1, "vsa", "coarse_above", self.coarse_above,
              ">= 1 or null (always seed on the mesh itself)")
        check(self.coarse_faces >= 100, "vsa", "coarse_faces", self.coarse_faces, ">= 100")


# --------------------------------------------------------------------------------------------
# labels and proxies


def compact(labels) -> np.ndarray:
    """Renumber labels to 0..k-1 in order of each label's first face.

    Parameters
    ----------
    labels : (m,) int, any values

    Returns
    -------
    (m,) int64
    """
    labels = np.asarray(labels, dtype=np.int64).reshape(-1)
    m = len(labels)
    if m == 0:
        return labels.copy()
    lo, hi = int(labels.min()), int(labels.max())
    if hi - lo > 2 * m:  # sparse values: sort them (O(m log m))
        uniq, first, inv = np.unique(labels, return_index=True, return_inverse=True)
        rank = np.empty(len(uniq), dtype=np.int64)
        rank[np.argsort(first, kind="stable")] = np.arange(len(uniq))
        return rank[inv.reshape(-1)]
    # dense values (every caller's): first face per value in O(m), ~15x faster at 1M faces
    first = np.full(hi - lo + 1, m)
    np.minimum.at(first, labels - lo, np.arange(m))
    present = np.flatnonzero(first < m)
    rank = np.empty(len(first), dtype=np.int64)
    rank[present[np.argsort(first[present], kind="stable")]] = np.arange(len(present))
    return rank[labels - lo]


@njit(aot=("int64[::1], float64[:, ::1], float64[::1], int64",))
def _region_sums(labels, normals, areas, k):
    """(k, 3) ``S_R = sum A_f n_f`` and (k,) ``A_R = sum A_f`` per label, one pass in face order
    (the same additions in the same order as ``np.bincount``: equal bit for bit)."""
    S = np.zeros((k, 3))
    A = np.zeros(k)
    for f in range(labels.shape[0]):
        l, a = labels[f], areas[f]
        S[l, 0] += normals[f, 0] * a
        S[l, 1] += normals[f, 1] * a
        S[l, 2] += normals[f, 2] * a
        A[l] += a
    return S, A


def region_sums(topo: Topology, labels, k: int | None = None):
    """Area-weighted normal sums and areas of the regions.

    Parameters
    ----------
    labels : (m,) int, 0..k-1

    Returns
    -------
    S : (k, 3) float64 ``sum A_f n_f`` per region; area : (k,) float64
    """
    labels = np.asarray(labels, dtype=np.int64)
    k = int(labels.max()) + 1 if k is None else k
    return _region_sums(labels, topo.face_normals, topo.face_areas, k)


def fit_proxies(topo: Topology, labels, k: int | None = None) -> np.ndarray:
    """Best L2,1 proxy of each region: normalised area-weighted mean face normal.

    A region whose weighted normals cancel (e.g. one proxy on a closed surface) falls back to the
    normal of its largest face, so the proxy is always a unit vector.

    Parameters
    ----------
    labels : (m,) int, 0..k-1

    Returns
    -------
    (k, 3) float64 unit normals
    """
    labels = np.asarray(labels, dtype=np.int64)
    S, area = region_sums(topo, labels, k)
    norm = np.linalg.norm(S, axis=1)
    weak = norm <= 1e-9 * np.maximum(area, 1e-300)
    if weak.any():
        # per label, largest face first (areas within the tie quantum: lowest id)
        order = np.lexsort((-_q(topo.face_areas, quantum(topo)[0]), labels))
        first = order[np.searchsorted(labels[order], np.flatnonzero(weak))]
        S[weak] = topo.face_normals[first]
        norm[weak] = 1.0
    return S / norm[:, None]


@njit(aot=("int64[::1], float64[:, ::1], float64[::1], float64[:, ::1]",))
def _face_errors(labels, normals, areas, proxies):
    """(m,) ``A_f |n_f - N_label|^2``, one pass (no (m, 3) temporaries)."""
    out = np.empty(labels.shape[0])
    for f in range(labels.shape[0]):
        l = labels[f]
        d0, d1, d2 = normals[f, 0] - proxies[l, 0], normals[f, 1] - proxies[l, 1], normals[f, 2] - proxies[l, 2]
        out[f] = areas[f] * (d0 * d0 + d1 * d1 + d2 * d2)
    return out


def face_errors(topo: Topology, labels, proxies) -> np.ndarray:
    """(m,) L2,1 error ``A_f |n_f - N_label|^2`` of each face against its own proxy."""
    return _face_errors(np.asarray(labels, dtype=np.int64), topo.face_normals, topo.face_areas,
                        np.ascontiguousarray(proxies, dtype=np.float64))


def region_energies(topo: Topology, labels, proxies) -> np.ndarray:
    """(k,) L2,1 energy of each region against its proxy."""
    return np.bincount(labels, weights=face_errors(topo, labels, proxies), minlength=len(proxies))


def energy(topo: Topology, labels, proxies=None) -> float:
    """Total L2,1 energy of a partition (proxies refitted when not given)."""
    labels = np.asarray(labels, dtype=np.int64)
    if proxies is None:
        proxies = fit_proxies(topo, labels)
    return float(face_errors(topo, labels, proxies).sum())


def quantum(topo) -> tuple[float, float]:
    """The resolution at which VSA compares L2,1 quantities: (face-error quantum, energy quantum)
    = ``TIE_RESOLUTION`` × (mean face area, total area).

    Errors are areas times squared normal differences (≤ 4), so they scale with the mesh and the
    quanta do too. On CAD meshes many faces and regions tie exactly in exact arithmetic (coplanar
    faces, the teeth of a gear); last-bit noise of the coordinates (≈ 1e-16 relative, e.g. from
    a similarity transform and renormalisation) then decided every such tie, and one different
    seed cascades: 1-ulp noise on the gear stand-in at n = 43 shared only 48-64 % of the
    wireframe edges. Rounded to these quanta the ties are exact and go to the lowest face or
    region index; noise straddles a quantum boundary with probability ≈ 1e-7 per comparison.
    """
    a = topo.face_areas
    return TIE_RESOLUTION * float(a.mean()), TIE_RESOLUTION * float(a.sum())


def _q(x, step):
    """``x`` rounded to a multiple of ``step`` (exact ties, see :func:`quantum`)."""
    return np.round(np.asarray(x) / step) * step


@njit(aot=("int64[::1], float64[::1], int64",))
def _group_argmax(labels, values, k):
    """(k,) index of the largest value inside each label (ties: lowest index); one pass instead
    of a sort."""
    best = np.full(k, -np.inf)
    arg = np.full(k, -1, np.int64)
    for f in range(labels.shape[0]):
        if values[f] > best[labels[f]]:
            best[labels[f]] = values[f]
            arg[labels[f]] = f
    return arg


def patch_components(topo: Topology, labels) -> tuple[int, np.ndarray]:
    """Connected pieces of the patches: faces joined across edges whose two faces share a label.

    Returns
    -------
    n : number of pieces
    comp : (m,) int piece id of each face
    """
    fa = topo.face_adjacency
    same = fa[labels[fa[:, 0]] == labels[fa[:, 1]]]
    return connected_components(len(labels), same[:, 0], same[:, 1])


def is_connected(topo: Topology, labels) -> bool:
    """True when every patch is a single edge-connected piece."""
    n, _ = patch_components(topo, labels)
    return n == int(np.asarray(labels).max()) + 1


def patch_adjacency(topo: Topology, labels) -> np.ndarray:
    """(p, 3) int64 rows ``(a, b, n_edges)`` with ``a < b`` for every pair of adjacent patches."""
    fa = topo.face_adjacency
    la, lb = labels[fa[:, 0]], labels[fa[:, 1]]
    diff = la != lb
    a, b = np.minimum(la[diff], lb[diff]), np.maximum(la[diff], lb[diff])
    if len(a) == 0:
        return np.empty((0, 3), dtype=np.int64)
    k = int(b.max()) + 1  # one key per pair (np.unique(pairs, axis=0) sorted rows 5x slower)
    keys, counts = unique_keys(a * k + b, return_counts=True)
    return np.column_stack([keys // k, keys % k, counts]).astype(np.int64)


def enforce_connectivity(topo: Topology, labels, fragment_frac: float = 0.25) -> np.ndarray:
    """Make every patch edge-connected.

    The largest-area piece of a patch keeps it; another piece smaller than ``fragment_frac`` of
    the patch's area goes to the adjacent piece it shares most edges with (so the receiver stays
    connected), a larger one becomes a patch of its own.

    Parameters
    ----------
    labels : (m,) int

    Returns
    -------
    (m,) int64 compact labels
    """
    labels = compact(labels)
    n, comp = patch_components(topo, labels)
    if n == labels.max() + 1:
        return labels
    area = np.bincount(comp, weights=topo.face_areas, minlength=n)
    comp_label = np.empty(n, dtype=np.int64)
    comp_label[comp] = labels
    patch_area = np.bincount(labels, weights=topo.face_areas)
    main = _group_argmax(comp_label, area, int(labels.max()) + 1)
    small = area < fragment_frac * patch_area[comp_label]
    small[main] = False
    # piece adjacency with shared-edge counts; absorb smallest fragments first (deterministic)
    adj = patch_adjacency(topo, comp)
    root = np.arange(n)

    def find(c):
        while root[c] != c:
            root[c] = root[root[c]]
            c = root[c]
        return c

    for c in np.flatnonzero(small)[np.argsort(area[small], kind="stable")]:
        rows = adj[(adj[:, 0] == c) | (adj[:, 1] == c)]
        if len(rows) == 0:
            continue  # a whole mesh component: keep it as a patch
        other = np.where(rows[:, 0] == c, rows[:, 1], rows[:, 0])
        best = other[np.lexsort((other, -rows[:, 2]))[0]]
        root[c] = find(best)
    roots = np.array([find(c) for c in range(n)])
    return compact(roots[comp])


# --------------------------------------------------------------------------------------------
# flooding (numba: a binary heap cannot be vectorised)


@njit(inline="always")
def _push(keys, pay, size, key, item):
    """Sift ``(key, item)`` up a binary min-heap of ``size`` entries; returns the new size."""
    pos = size
    while pos > 0:
        par = (pos - 1) >> 1
        if keys[par] <= key:
            break
        keys[pos] = keys[par]
        pay[pos] = pay[par]
        pos = par
    keys[pos] = key
    pay[pos] = item
    return size + 1


@njit(inline="always")
def _pop(keys, pay, size):
    """Remove the root of the heap; returns its item and the new size."""
    top = pay[0]
    size -= 1
    key, item = keys[size], pay[size]
    pos = 0
    while True:
        ch = 2 * pos + 1
        if ch >= size:
            break
        if ch + 1 < size:  # the smaller child (ties: the left), chosen without a branch
            ch += np.int64(keys[ch + 1] < keys[ch])
        if keys[ch] >= key:
            break
        keys[pos] = keys[ch]
        pay[pos] = pay[ch]
        pos = ch
    keys[pos] = key
    pay[pos] = item
    return top, size


@njit(aot=("int64[::1], float64[:, ::1], float64[:, ::1], int32[:, ::1], "
           "int64[::1], int64[::1], float64, int64",))
def _flood(seeds, proxies, geo, nbr, order, out, q, bits):
    """Grow regions from ``seeds`` in order of the face's own error against the proxy (not an
    accumulated cost; DESIGN §5.1), counted in quanta ``q`` (:func:`quantum`): the keys are the
    integers ``round(error / q)``, so tied errors tie exactly and pop in an order fixed by the
    pushes alone. (Integer keys order and tie exactly as the rounded errors ``round(error / q) q``
    do; they stay below 2**63 as long as no face has 2e9 times the mean area.)

    Faces are numbered in the packed order of :func:`flood_layout` (``seeds`` too): ``geo`` (m, 4)
    ``[normal, area]``, ``nbr`` (m, 3) int32 neighbours (-1: none), ``order`` (m,) the face's own
    id. ``out`` (m,), by own id, must be -1; on return every face reachable from a seed holds its
    proxy index. A heap item is ``face << bits | proxy`` (``2**bits`` ≥ the proxy count)."""
    k = seeds.shape[0]
    mask = (1 << bits) - 1
    cap = 3 * geo.shape[0] + k + 1
    keys = np.empty(cap, np.int64)
    pay = np.empty(cap, np.int64)
    # per face: the smallest key queued so far (NONE: none; a larger one can never win, so it is
    # not pushed), SEED for a seed not yet expanded, TAKEN once assigned and expanded
    NONE, SEED, TAKEN = np.int64(1) << 62, -3, -2
    state = np.full(geo.shape[0], NONE)
    size = 0
    for i in range(k):
        state[seeds[i]] = SEED
        out[order[seeds[i]]] = i
        size = _push(keys, pay, size, -1, (np.int64(seeds[i]) << bits) | i)  # expands the seed first
    while size > 0:
        item, size = _pop(keys, pay, size)
        g, lab = item >> bits, item & mask
        if state[g] == TAKEN:
            continue
        if state[g] != SEED:  # a seed (its only item) is assigned already
            out[order[g]] = lab
        state[g] = TAKEN
        px, py, pz = proxies[lab, 0], proxies[lab, 1], proxies[lab, 2]
        for j in range(3):
            h = nbr[g, j]
            if h >= 0 and state[h] >= 0:
                dx, dy, dz = geo[h, 0] - px, geo[h, 1] - py, geo[h, 2] - pz
                key = np.int64(np.round(geo[h, 3] * (dx * dx + dy * dy + dz * dz) / q))
                if key < state[h]:
                    state[h] = key
                    size = _push(keys, pay, size, key, (np.int64(h) << bits) | lab)
    return out


@njit(aot=("int64[::1], float64[:, ::1], float64[::1], float64[:, ::1], float64",))
def _best_faces(labels, normals, areas, proxies, q):
    """Per proxy, the face labelled with it that has the smallest error against it, errors rounded
    to the quantum ``q`` (ties: lowest id); one pass instead of a sort."""
    k = proxies.shape[0]
    best = np.full(k, np.inf)
    arg = np.full(k, -1, np.int64)
    for f in range(labels.shape[0]):
        l = labels[f]
        e = 0.0
        for c in range(3):
            d = normals[f, c] - proxies[l, c]
            e += d * d
        e = np.round(e * areas[f] / q) * q
        if e < best[l]:
            best[l] = e
            arg[l] = f
    return arg


def flood(topo: Topology, seeds, proxies) -> np.ndarray:
    """Assign faces to proxies by priority-queue flooding from one seed face per proxy.

    Parameters
    ----------
    topo : Topology, or a face subset of one (:class:`Faces`, from :func:`restrict`)
    seeds : (k,) int distinct face ids
    proxies : (k, 3) unit normals

    Returns
    -------
    (m,) int64 proxy index per face; -1 for faces no seed reaches (a component without a seed).
    """
    lay = flood_layout(topo)
    seeds = np.asarray(seeds, dtype=np.int64)
    out = np.full(len(lay.order), -1, dtype=np.int64)
    bits = max(1, (len(seeds) - 1).bit_length())
    return _flood(lay.rank[seeds], np.ascontiguousarray(proxies, dtype=np.float64), lay.geo, lay.nbr,
                  lay.order, out, quantum(topo)[0], bits)


@dataclass
class _Layout:
    """The faces of a mesh as the flood kernel reads them, in Z-order (Morton order) of their
    first vertices, so that faces near each other on the surface sit near each other in memory.

    The flood's result does not depend on the face order (the heap compares keys only, and each
    face's neighbours are pushed in the same order); the order only decides how often the kernel
    waits for memory. At 1M faces a flood touched ~5 cache lines per face scattered over 70 MB:
    one Lloyd step at 1M cost 36x one at 50k for 20x the faces; packed and Z-ordered, ~20x.

    order : (m,) int64 face at each packed position; rank : (m,) int64 its inverse
    geo : (m, 4) float64 ``[normal, area]`` in packed order
    nbr : (m, 3) int32 packed neighbour ids, -1 across the boundary
    """

    order: np.ndarray
    rank: np.ndarray
    geo: np.ndarray
    nbr: np.ndarray


def flood_layout(topo) -> _Layout:
    """The flood layout of ``topo`` (a Topology or :class:`Faces`), built once and kept on it."""
    lay = topo.__dict__.get("_flood_layout")
    if lay is None:
        if isinstance(topo, Faces):  # the parent's Z-order; a small part fits in cache as it is
            m = len(topo.parent_rank)
            order = np.argsort(topo.parent_rank, kind="stable") if m > 1 << 15 else np.arange(m)
        else:  # a face's first vertex places it as well as its centroid, and costs nothing
            order = morton_order(topo.V[topo.F[:, 0]])
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        nb = topo.face_neighbors[order]
        geo = np.empty((len(order), 4))
        geo[:, :3], geo[:, 3] = topo.face_normals[order], topo.face_areas[order]
        lay = _Layout(order, rank, geo, np.where(nb >= 0, rank[np.maximum(nb, 0)], -1).astype(np.int32))
        topo.__dict__["_flood_layout"] = lay
    return lay


@dataclass
class Faces:
    """The per-face arrays VSA needs: a whole :class:`Topology` or a face subset of it."""

    face_normals: np.ndarray
    face_areas: np.ndarray
    face_neighbors: np.ndarray
    #: (len,) position of each face in the parent mesh's flood layout (keeps the Z-order)
    parent_rank: np.ndarray


def restrict(topo: Topology, idx, scratch=None) -> Faces:
    """The faces ``idx`` (sorted ids) as a mesh of their own: neighbours renumbered, -1 outside.

    ``scratch``: optional (m,) int64 array of -1 (returned as it came), which makes the cost
    O(len(idx)) instead of O(m) when many subsets are cut from one mesh.
    """
    idx = np.asarray(idx, dtype=np.int64)
    nb = topo.face_neighbors[idx]
    if scratch is None:
        scratch = np.full(len(topo.face_areas) + 1, -1, dtype=np.int64)
    scratch[idx] = np.arange(len(idx))
    local = scratch[nb]  # nb = -1 reads the last entry, which is never set
    scratch[idx] = -1
    return Faces(topo.face_normals[idx], topo.face_areas[idx], local, flood_layout(topo).rank[idx])


# --------------------------------------------------------------------------------------------
# Lloyd iterations


def lloyd_step(topo: Topology, labels, proxies):
    """One Lloyd iteration: seed every proxy at its best face inside its current region, flood,
    refit.

    Seeding at the best face (not at a random one) keeps each region's best face where it was, so
    a step rarely raises the energy; :func:`lloyd` rejects the steps that still do.

    Parameters
    ----------
    topo : Topology or :class:`Faces`
    labels : (m,) int64, 0..k-1 for the k ``proxies``
    proxies : (k, 3)

    Returns
    -------
    labels : (m,) int64, proxies : (k, 3) refitted, energy : float
    """
    k = len(proxies)
    seeds = _best_faces(labels, topo.face_normals, topo.face_areas, np.ascontiguousarray(proxies), quantum(topo)[0])
    new = flood(topo, seeds, proxies)
    P = fit_proxies(topo, new, k)
    return new, P, float(face_errors(topo, new, P).sum())


def lloyd(topo: Topology, labels, proxies, max_iter=30, tol=1e-4):
    """Iterate :func:`lloyd_step` to convergence, never accepting an energy increase.

    Stops when the relative energy drop is below ``tol``, after ``max_iter`` iterations, or at the
    first iteration that would raise the energy (which is then discarded).

    Parameters
    ----------
    topo : Topology or :class:`Faces`
    labels : (m,) int64 current partition 0..k-1
    proxies : (k, 3) proxies fitted to ``labels``

    Returns
    -------
    labels, proxies, history : list of the energies (first entry: the input partition's)
    """
    e = float(face_errors(topo, labels, proxies).sum())
    history = [e]
    qe = quantum(topo)[1]
    for _ in range(max_iter):
        new, P, e_new = lloyd_step(topo, labels, proxies)
        if _q(e_new, qe) > _q(e, qe):  # a rise within noise is no rise: a tie, not a coin toss
            break
        labels, proxies = new, P
        history.append(e_new)
        if _q(e, qe) <= 0 or _q(e - e_new, qe) <= _q(tol * e, qe):
            break
        e = e_new
    return labels, proxies, history


# --------------------------------------------------------------------------------------------
# seeding and partition operations


def _start(topo: Topology, seeds) -> tuple[np.ndarray, np.ndarray]:
    """Flood from seed faces with their own normals as proxies, then refit."""
    seeds = np.asarray(seeds, dtype=np.int64)
    labels = flood(topo, seeds, topo.face_normals[seeds])
    if (labels < 0).any():
        raise ValueError("a mesh component has no seed face")
    return labels, fit_proxies(topo, labels, len(seeds))


def _component_seeds(topo: Topology) -> np.ndarray:
    """The first face of every connected component of the mesh."""
    comp = topo.face_components
    return np.unique(comp, return_index=True)[1]


def insert_proxies(topo: Topology, labels, proxies, n_new: int):
    """Add ``n_new`` proxies, each at the worst face of one of the worst regions (CGAL's
    "furthest" insertion), flood and refit (a new proxy starts as its seed's normal).

    Regions are ranked by energy and get at most one new proxy per flood; more new proxies than
    eligible regions take several rounds.

    Returns
    -------
    labels, proxies (k + n_new, 3)
    """
    if n_new > len(labels) - len(proxies):
        raise ValueError(f"cannot insert {n_new} proxies into {len(labels)} faces")
    while n_new > 0:
        k = len(proxies)
        P = np.ascontiguousarray(proxies)
        qf, qe = quantum(topo)
        seeds = _best_faces(labels, topo.face_normals, topo.face_areas, P, qf)
        E = _q(region_energies(topo, labels, P), qe)
        # "worst" = farthest from the region's best face (its seed): the same face as CGAL's worst
        # against the proxy, except when the proxy sits between equally good clusters (e.g. two
        # cube sides), where all errors tie and the worst-against-proxy face could be the seed's
        # neighbour
        d = topo.face_normals - topo.face_normals[seeds][labels]
        far = _q(topo.face_areas * np.einsum("ij,ij->i", d, d), qf)
        far[seeds] = -1.0
        worst = _group_argmax(labels, far, k)
        eligible = np.flatnonzero(far[worst] >= 0)  # regions with a face besides their seed
        take = eligible[np.argsort(-E[eligible], kind="stable")][:n_new]
        all_seeds = np.r_[seeds, worst[take]]
        P = np.vstack([P, topo.face_normals[worst[take]]])
        labels = flood(topo, all_seeds, P)
        proxies = fit_proxies(topo, labels, len(all_seeds))
        n_new -= len(take)
    return labels, proxies


def merge(topo: Topology, labels, i: int, j: int):
    """Merge region ``j`` into region ``i`` (they should be adjacent to stay connected).

    Returns
    -------
    labels (compact), proxies
    """
    labels = np.where(labels == j, i, labels)
    labels = compact(labels)
    return labels, fit_proxies(topo, labels)


def merge_costs(topo: Topology, labels) -> np.ndarray:
    """Energy increase of merging each pair of adjacent regions (best proxies before and after).

    Returns
    -------
    (p, 3) float: rows ``(a, b, cost)``, ``cost = 2 (|S_a| + |S_b| - |S_a + S_b|)``
    """
    S, _ = region_sums(topo, labels)
    adj = patch_adjacency(topo, labels)
    if len(adj) == 0:
        return np.empty((0, 3))
    a, b = adj[:, 0], adj[:, 1]
    n = np.linalg.norm(S, axis=1)
    cost = 2.0 * (n[a] + n[b] - np.linalg.norm(S[a] + S[b], axis=1))
    return np.column_stack([a, b, cost])


def split(topo: Topology, labels, r: int, max_iter: int = 10):
    """Split region ``r`` in two with a 2-proxy VSA restricted to it.

    Returns
    -------
    labels (compact), proxies; unchanged when the region has a single face.
    """
    out = compact(split_labels(topo, labels, r, max_iter))
    return out, fit_proxies(topo, out)


def split_labels(topo: Topology, labels, r: int, max_iter: int = 10, scratch=None) -> np.ndarray:
    """:func:`split` without renumbering: the second half (:func:`split_faces`) gets label
    ``labels.max() + 1``. ``scratch`` as in :func:`restrict`."""
    idx = np.flatnonzero(labels == r)
    out = labels.copy()
    if len(idx) >= 2:
        out[idx[split_faces(topo, idx, r, max_iter, scratch)]] = labels.max() + 1
    return out


def split_faces(topo: Topology, idx, r: int = 0, max_iter: int = 10, scratch=None) -> np.ndarray:
    """(len(idx),) bool: the second half of a 2-proxy VSA on the edge-connected region of faces
    ``idx`` (sorted ids, at least two; ``r`` names it in errors). Costs O(len(idx)), not O(m):
    bounded separation splits ~50 patches of a 1M-face mesh, whose full-mesh bookkeeping cost
    ~1.5 s.

    Seeds: the region's best and worst faces against its proxy. Both halves are connected (they
    are flooded from one seed each inside the connected region). The 2-proxy VSA runs in one
    numba call (:func:`_split2`): the search splits ~60 small patches per candidate, and the
    Python around each flood and refit cost ~1 ms per split, 4x the work itself.
    """
    sub = restrict(topo, idx, scratch)  # flooding the region alone costs O(|region|), not O(m)
    qf, qe = quantum(sub)
    lab = _split2(sub.face_normals, sub.face_areas, sub.face_neighbors.astype(np.int32), max_iter, 1e-4, qf, qe)
    if (lab < 0).any():
        raise ValueError(f"split: patch {r} is not edge-connected")
    return lab == 1


@njit()
def _fit_k(labels, normals, areas, k, qf):
    """:func:`fit_proxies` in numba (same operations in the same order; ``qf`` the face
    quantum of the weak-region fallback)."""
    S, A = _region_sums(labels, normals, areas, k)
    P = np.empty((k, 3))
    for l in range(k):
        nrm = np.sqrt((S[l, 0] * S[l, 0] + S[l, 1] * S[l, 1]) + S[l, 2] * S[l, 2])
        if nrm <= 1e-9 * max(A[l], 1e-300):  # cancelling normals: the largest face's normal
            best, arg = -np.inf, 0
            for f in range(labels.shape[0]):
                if labels[f] == l:
                    qa = np.round(areas[f] / qf) * qf
                    if qa > best:
                        best, arg = qa, f
            P[l, 0], P[l, 1], P[l, 2] = normals[arg, 0], normals[arg, 1], normals[arg, 2]
        else:
            P[l, 0], P[l, 1], P[l, 2] = S[l, 0] / nrm, S[l, 1] / nrm, S[l, 2] / nrm
    return P


@njit(aot=("float64[:, ::1], float64[::1], int32[:, ::1], int64, float64, float64, float64",))
def _split2(normals, areas, nbr, max_iter, tol, qf, qe):
    """The 2-proxy VSA of :func:`split_labels` on a region given as its own mesh (``nbr``:
    int32 local neighbours, -1 outside; ``qf``, ``qe``: its :func:`quantum`): seeds at the best
    and worst face against the region's proxy, flood, then :func:`lloyd` with the same steps,
    tie rules and stop tests. Returns (m,) labels 0/1 (-1 where no seed reached)."""
    m = normals.shape[0]
    zero = np.zeros(m, np.int64)
    err = _face_errors(zero, normals, areas, _fit_k(zero, normals, areas, 1, qf))
    a, b, lo, hi = 0, 0, np.inf, -np.inf
    for f in range(m):
        e = np.round(err[f] / qf) * qf
        if e < lo:
            lo, a = e, f
        if e > hi:
            hi, b = e, f
    if a == b:
        b = 1 - a
    geo = np.empty((m, 4))
    geo[:, :3] = normals
    geo[:, 3] = areas
    order = np.arange(m)
    seeds = np.array([a, b], np.int64)
    P = np.empty((2, 3))
    P[0], P[1] = normals[a], normals[b]
    lab = _flood(seeds, P, geo, nbr, order, np.full(m, -1, np.int64), qf, 1)
    for f in range(m):
        if lab[f] < 0:
            return lab
    P = _fit_k(lab, normals, areas, 2, qf)
    e = npsum(_face_errors(lab, normals, areas, P))
    for _ in range(max_iter):  # lloyd()
        seeds = _best_faces(lab, normals, areas, P, qf)
        new = _flood(seeds, P, geo, nbr, order, np.full(m, -1, np.int64), qf, 1)
        P2 = _fit_k(new, normals, areas, 2, qf)
        e_new = npsum(_face_errors(new, normals, areas, P2))
        if np.round(e_new / qe) * qe > np.round(e / qe) * qe:
            break
        lab, P = new, P2
        if np.round(e / qe) * qe <= 0 or np.round((e - e_new) / qe) * qe <= np.round(tol * e / qe) * qe:
            break
        e = e_new
    return lab


def teleport(topo: Topology, labels, proxies, max_iter=30, tol=1e-4):
    """One teleport: merge the adjacent pair whose merge costs least and move that proxy to the
    worst face of the worst region, then relax. Kept only when the final energy is lower.

    Returns
    -------
    labels, proxies, accepted : bool
    """
    k = len(proxies)
    costs = merge_costs(topo, labels)
    if k < 2 or len(costs) == 0:
        return labels, proxies, False
    qe = quantum(topo)[1]
    costs[:, 2] = _q(costs[:, 2], qe)
    E = _q(region_energies(topo, labels, proxies), qe)
    best = np.lexsort((costs[:, 1], costs[:, 0], costs[:, 2]))[0]
    a, b, c = int(costs[best, 0]), int(costs[best, 1]), costs[best, 2]
    # CGAL's test: worthwhile only if merging costs less than half the worst region's error
    if c >= _q(0.5 * E.max(), qe):
        return labels, proxies, False
    e0 = float(E.sum())
    lab, P = merge(topo, labels, a, b)
    lab, P = insert_proxies(topo, lab, P, 1)
    lab, P, hist = lloyd(topo, lab, P, max_iter=max_iter, tol=tol)
    if _q(hist[-1], qe) < _q(e0, qe):
        lab, P = compact_with_proxies(lab, P)
        return lab, P, True
    return labels, proxies, False


def compact_with_proxies(labels, proxies):
    """Renumber labels by first face and reorder the proxies to match."""
    labels = np.asarray(labels, dtype=np.int64)
    new = compact(labels)
    P = np.empty_like(proxies[: new.max() + 1])
    P[new] = proxies[labels]
    return new, P


def seed_partition(topo: Topology, k: int, params: VSAParams, seed: int = 0):
    """An initial partition with ``k`` proxies (at least one per mesh component).

    Returns
    -------
    labels, proxies
    """
    m = len(topo.F)
    base = _component_seeds(topo)
    if k > m:
        raise ValueError(f"{k} proxies asked for a mesh of {m} faces")
    k = max(k, len(base))
    if params.seeding == "random":
        rng = np.random.default_rng(seed)
        comp = topo.face_components
        # one random face per component, then random distinct faces
        perm = rng.permutation(m)
        first = perm[np.unique(comp[perm], return_index=True)[1]]
        rest = perm[~np.isin(perm, first)][: k - len(first)]
        return _start(topo, np.r_[first, rest])
    labels, P = _start(topo, base)
    while len(P) < k:
        n_new = 1 if params.seeding == "incremental" else min(len(P), k - len(P))
        labels, P = insert_proxies(topo, labels, P, n_new)
        labels, P, _ = lloyd(topo, labels, P, max_iter=params.n_relax, tol=params.tol)
    return labels, P


def coarse_start(topo: Topology, k: int, params: VSAParams, seed: int = 0):
    """Warm-start labels for a cold VSA on a large mesh: :func:`vsa` (seeding, Lloyd, teleports)
    on the mesh decimated to ``max(params.coarse_faces, 50 k)`` faces
    (:func:`swfg.coarse.coarse_mesh`), carried over face by face
    (:func:`swfg.coarse.transfer_labels`). None when the mesh has at most
    ``params.coarse_above`` faces (or it is None), the seeding is random (one flood: nothing to
    save) or no valid decimation exists.

    Returns
    -------
    (m,) int64 labels, or None
    """
    m = len(topo.F)
    if params.coarse_above is None or m <= params.coarse_above or params.seeding == "random":
        return None
    from dataclasses import replace

    from .coarse import coarse_mesh, transfer_labels

    Vs, Fs, frame, ts = coarse_mesh(topo.V, topo.F, max(params.coarse_faces, 50 * k), "VSA's coarse mesh")
    if frame is None:
        return None
    labels, _, _ = vsa(ts, min(k, len(Fs)), replace(params, coarse_above=None), seed=seed)
    return transfer_labels(ts, labels, topo, frame)


def vsa(topo: Topology, k: int, params: VSAParams | None = None, init_labels=None, seed: int = 0):
    """Plain VSA with ``k`` proxies: seeding (or a warm start), Lloyd, teleports.

    Parameters
    ----------
    k : number of proxies (raised to the number of mesh components if smaller)
    init_labels : optional (m,) int warm start; proxies are inserted into the worst regions or
        the cheapest adjacent pairs merged until there are ``k``. Without it the partition is
        seeded (:func:`seed_partition`; a large mesh starts from VSA on its coarse copy,
        :func:`coarse_start`)

    Returns
    -------
    labels (compact), proxies (k, 3), history (non-increasing energies)
    """
    params = params or VSAParams()
    if init_labels is None:
        init_labels = coarse_start(topo, k, params, seed)  # None unless the mesh is large
    if init_labels is None:
        labels, P = seed_partition(topo, k, params, seed)
    else:
        labels = np.asarray(init_labels, dtype=np.int64)
        if labels.shape != (len(topo.F),):
            raise ValueError(f"init_labels must have shape ({len(topo.F)},), got {labels.shape}")
        labels = enforce_connectivity(topo, labels)
        P = fit_proxies(topo, labels)
        while len(P) > max(k, len(_component_seeds(topo))):
            c = merge_costs(topo, labels)
            if len(c) == 0:
                break
            a, b = c[np.argmin(_q(c[:, 2], quantum(topo)[1])), :2].astype(int)
            labels, P = merge(topo, labels, a, b)
        if len(P) < k:
            labels, P = insert_proxies(topo, labels, P, k - len(P))
    labels, P, history = lloyd(topo, labels, P, params.max_iter, params.tol)
    for _ in range(params.max_teleports):
        labels, P, ok = teleport(topo, labels, P, params.teleport_iter, params.tol)
        if not ok:
            break
        history.append(energy(topo, labels, P))
    labels, P = compact_with_proxies(labels, P)
    return labels, P, history
