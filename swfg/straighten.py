"""Straightened patch boundaries and a jaggedness measure (beyond the paper; issue #16 item 4).

VSA cuts curved surfaces (cylinders, hole walls) into strips whose boundaries wander across
triangles: a face joins the patch whose proxy it fits best, so the cut between two nearly equal
fits zig-zags. :func:`straighten_boundaries` replaces each non-sharp boundary chain between two
junctions by the shortest mesh-edge path between the same junctions inside the band of its two
patches, and moves the faces between the old and the new path to the other patch, so labels and
curves stay one partition (the wireframe is still the label cut: curves are mesh-edge paths that
meet at their endpoints, and the crest lines are traced in the new patch interiors).

:func:`jaggedness` measures the wander: a chain's length over its length after a few steps of
Laplacian smoothing of its polyline (1 for a straight or smoothly curved chain).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import cKDTree

from . import graph
from .params import check, is_number

#: smoothing steps (umbrella, weight 1/2, ends fixed) of the jaggedness measure: about a
#: 3-edge diffusion length, enough to remove a zig-zag at the edge scale and little of a curve
JAGGED_ITERATIONS = 10


@dataclass
class BoundaryParams:
    """Patch-boundary straightening (ours, not the paper's: default off, so ``swfg`` stays the
    paper's method; the ``swfg_plus`` method entry turns it on).

    straighten : replace every non-sharp boundary chain between two junctions by the shortest
        mesh-edge path between them inside the band of its two patches (faces between the two
        paths change patch)
    band : the band: faces of the two patches within this distance of the old chain (a fraction
        of the diagonal), so a chain is straightened, not re-routed across its patches
    """

    straighten: bool = False
    band: float = 0.03

    def __post_init__(self):
        check(isinstance(self.straighten, bool), "boundaries", "straighten", self.straighten, "true or false")
        check(is_number(self.band) and self.band > 0, "boundaries", "band", self.band, "a number > 0")


def _boundary_mask(topo, labels):
    ef = topo.edge_faces
    inner = ef[:, 1] >= 0
    return np.where(inner, labels[ef[:, 0]] != labels[np.maximum(ef[:, 1], 0)], True)


def _n_components(topo, faces_mask) -> int:
    """Edge-connected components of the faces in ``faces_mask``."""
    ef = topo.edge_faces
    ok = (ef[:, 1] >= 0)
    ok[ok] = faces_mask[ef[ok, 0]] & faces_mask[ef[ok, 1]]
    idx = np.flatnonzero(faces_mask)
    loc = np.full(len(faces_mask), -1)
    loc[idx] = np.arange(len(idx))
    a, b = loc[ef[ok, 0]], loc[ef[ok, 1]]
    A = sp.coo_matrix((np.ones(len(a)), (a, b)), shape=(len(idx), len(idx)))
    return int(connected_components(A, directed=False)[0]) if len(idx) else 0


def straighten_boundaries(topo, labels, *, band: float, sharp_angle_deg: float = 30.0):
    """Straighten the non-sharp patch-boundary chains of ``labels`` (see the module docstring).

    A chain is left as it is when it is closed (no two junctions), lies on the open mesh
    boundary, separates more than one pair of patches, is sharp (median |dihedral| ≥
    ``sharp_angle_deg``), is already a shortest path in its band, or when the shortest path is not
    less jagged (:func:`jaggedness`) than the chain: on gmsh meshes of CAD parts a boundary
    often follows a curved B-rep edge exactly, and the shorter chord across its band is a worse
    boundary. The new path may not touch
    any other boundary (its interior vertices are interior to the two patches), and a change is
    undone when it would move a face touching a third patch, split a patch, or not make exactly
    the new path the cut between the two patches there. Chains are done one after another on the
    updated labels.

    Parameters
    ----------
    topo : swfg.mesh.Topology
    labels : (m,) int patch label per face (not modified)
    band : half-width of the band around each chain (mesh units)
    sharp_angle_deg : sharp rule of the wireframe (DESIGN.md §6)

    Returns
    -------
    labels : (m,) int64 new labels (same patch ids, same patch count)
    stats : ``straighten_chains`` (non-sharp chains between two patches and two junctions),
        ``straighten_changed``, ``straighten_rejected`` (a check failed: kept as it was),
        ``straighten_not_straighter`` (the shortest path is not less jagged: kept),
        ``straighten_skipped_sharp``, ``straighten_faces_moved``,
        ``straighten_length_before`` / ``_after`` (of the changed chains)
    """
    lab = np.asarray(labels, dtype=np.int64).copy()
    V, E, ef, w = topo.V, topo.edges, topo.edge_faces, topo.edge_lengths
    area = topo.face_areas
    stats = dict.fromkeys(("straighten_chains", "straighten_changed", "straighten_rejected",
                           "straighten_not_straighter", "straighten_skipped_sharp", "straighten_faces_moved"), 0)
    stats.update(straighten_length_before=0.0, straighten_length_after=0.0)
    bmask = _boundary_mask(topo, lab)
    inner = ef[:, 1] >= 0
    dihedral_deg = np.degrees(np.abs(topo.dihedral))
    for verts, closed in graph.chains(E[bmask]):
        if closed or len(verts) < 3:
            continue  # a loop has no two junctions; a one-edge chain is straight already
        ids = topo.edge_ids(np.stack([verts[:-1], verts[1:]], axis=1))
        if not inner[ids].all():
            continue  # open mesh boundary
        pair = np.sort(np.stack([lab[ef[ids, 0]], lab[ef[ids, 1]]], axis=1), axis=1)
        if (pair != pair[0]).any():
            continue
        if np.median(dihedral_deg[ids]) >= sharp_angle_deg:
            stats["straighten_skipped_sharp"] += 1
            continue
        stats["straighten_chains"] += 1
        a, b = pair[0]
        in_ab = (lab == a) | (lab == b)
        # edges inside the two patches (the chain's own included), in the band, away from every
        # other boundary: the new path's interior vertices are interior to a ∪ b
        cur_b = _boundary_mask(topo, lab)
        on_other = np.zeros(len(V), dtype=bool)
        on_other[E[cur_b].ravel()] = True
        on_other[verts] = False
        on_other[verts[[0, -1]]] = False
        near = np.zeros(len(V), dtype=bool)
        cand = np.unique(topo.F[in_ab])
        d, _ = cKDTree(V[verts]).query(V[cand], distance_upper_bound=band)
        near[cand[np.isfinite(d)]] = True
        ok_v = near & ~on_other
        ok_e = inner & in_ab[ef[:, 0]] & in_ab[np.maximum(ef[:, 1], 0)] & ok_v[E[:, 0]] & ok_v[E[:, 1]]
        e_ok = E[ok_e]
        G = sp.csr_matrix((np.r_[w[ok_e], w[ok_e]], (np.r_[e_ok[:, 0], e_ok[:, 1]], np.r_[e_ok[:, 1], e_ok[:, 0]])),
                          shape=(len(V), len(V)))
        j0, j1 = int(verts[0]), int(verts[-1])
        dist, pred = dijkstra(G, indices=j0, return_predecessors=True)
        old_len = float(w[ids].sum())
        if not np.isfinite(dist[j1]) or dist[j1] >= old_len * (1 - 1e-9):
            continue  # already a shortest path in its band
        path = [j1]
        while path[-1] != j0:
            path.append(int(pred[path[-1]]))
        path = np.asarray(path[::-1], dtype=np.int64)
        # shorter is not enough: a chain along a curved B-rep edge (gmsh meshes put mesh edges
        # on them) is smooth, and the chord across its band zig-zags; keep the straighter one
        jag_old, jag_new = jaggedness(V, [verts, path])
        if not jag_new < jag_old:
            stats["straighten_not_straighter"] += 1
            continue
        pids = topo.edge_ids(np.stack([path[:-1], path[1:]], axis=1))
        # cut a ∪ b along the new path; each side takes the patch holding most of its area
        adj = inner & in_ab[ef[:, 0]] & in_ab[np.maximum(ef[:, 1], 0)]
        adj[pids] = False
        fab = np.flatnonzero(in_ab)
        loc = np.full(len(lab), -1)
        loc[fab] = np.arange(len(fab))
        A = sp.coo_matrix((np.ones(int(adj.sum())), (loc[ef[adj, 0]], loc[ef[adj, 1]])), shape=(len(fab), len(fab)))
        ncomp, comp = connected_components(A, directed=False)
        wa = np.bincount(comp, weights=area[fab] * (lab[fab] == a), minlength=ncomp)
        wb = np.bincount(comp, weights=area[fab] * (lab[fab] == b), minlength=ncomp)
        new = lab.copy()
        new[fab] = np.where(wa[comp] >= wb[comp], a, b)
        moved = np.flatnonzero(new != lab)
        # checks: moved faces touch only a and b; the a/b cut is the old one with this chain
        # replaced by the path; neither patch splits
        nb = ef[topo.face_edges[moved]]  # (k, 3, 2) faces on each edge of each moved face
        nb_lab = lab[np.where(nb >= 0, nb, moved[:, None, None])]
        touches_third = ((nb_lab != a) & (nb_lab != b)).any()
        cut_old = inner & _boundary_mask(topo, lab) & in_ab[ef[:, 0]] & in_ab[np.maximum(ef[:, 1], 0)]
        cut_new = inner & _boundary_mask(topo, new) & in_ab[ef[:, 0]] & in_ab[np.maximum(ef[:, 1], 0)]
        want = cut_old.copy()
        want[ids] = False
        want[pids] = True
        split = any(_n_components(topo, new == q) > _n_components(topo, lab == q) for q in (a, b))
        if touches_third or not np.array_equal(cut_new, want) or split or len(moved) == 0:
            stats["straighten_rejected"] += 1
            continue
        lab = new
        stats["straighten_changed"] += 1
        stats["straighten_faces_moved"] += int(len(moved))
        stats["straighten_length_before"] += old_len
        stats["straighten_length_after"] += float(dist[j1])
    return lab, stats


def jaggedness(V, chains, iterations: int = JAGGED_ITERATIONS) -> np.ndarray:
    """Length of each chain's polyline over its length after Laplacian smoothing.

    Each step moves every vertex halfway to the midpoint of its two neighbours (ends of open
    chains fixed; a closed chain, ``v[0] == v[-1]``, wraps around), all chains at once.

    Parameters
    ----------
    V : (n, 3) vertex positions
    chains : list of (k,) int vertex chains
    iterations : smoothing steps

    Returns
    -------
    (len(chains),) float ≥ 1 up to rounding; NaN for chains of fewer than 3 vertices (nothing to
    smooth) and 1 for closed triangles and the like.
    """
    out = np.full(len(chains), np.nan)
    chains = [np.asarray(v, dtype=np.int64) for v in chains]
    lens = np.array([len(v) for v in chains], dtype=np.int64)
    which = np.flatnonzero(lens >= 3)
    if not len(which):
        return out
    closed = np.array([chains[i][0] == chains[i][-1] for i in which])
    k = lens[which] - closed  # body length: a closed chain without its repeated end
    body = np.concatenate([chains[i][:n] for i, n in zip(which, k)])
    start = np.repeat(np.cumsum(k) - k, k)
    loc = np.arange(len(body)) - start
    kk, cl = np.repeat(k, k), np.repeat(closed, k)
    prev = start + np.where(cl, (loc - 1) % kk, np.maximum(loc - 1, 0))
    nxt = start + np.where(cl, (loc + 1) % kk, np.minimum(loc + 1, kk - 1))
    fixed = ~cl & ((loc == 0) | (loc == kk - 1))  # an open chain's ends stay
    owner = np.repeat(which, k)
    X0 = V[body].astype(np.float64)
    X = X0.copy()
    for _ in range(iterations):
        X = np.where(fixed[:, None], X, 0.5 * X + 0.25 * (X[prev] + X[nxt]))
    # segment i -> nxt[i] for every point (an open chain's last point is its own nxt: length 0)
    L0 = np.bincount(owner, weights=np.linalg.norm(X0[nxt] - X0, axis=1), minlength=len(chains))
    L1 = np.bincount(owner, weights=np.linalg.norm(X[nxt] - X, axis=1), minlength=len(chains))
    out[which] = L0[which] / np.maximum(L1[which], 1e-300)
    return out


def boundary_jaggedness(curves, V) -> dict:
    """Jaggedness of a wireframe's non-sharp patch-boundary curves (stage "boundary", else kind
    "boundary"): ``boundary_jaggedness`` (median), ``boundary_jaggedness_mean``,
    ``n_jaggedness_curves`` (curves of ≥ 3 vertices measured)."""
    sel = [c.vertices for c in curves if not c.sharp and (c.stage or c.kind) == "boundary"]
    r = jaggedness(V, sel)
    r = r[np.isfinite(r)]
    return {"boundary_jaggedness": float(np.median(r)) if len(r) else None,
            "boundary_jaggedness_mean": float(r.mean()) if len(r) else None,
            "n_jaggedness_curves": int(len(r))}
