"""Surface reconstruction from a wireframe (paper §3.3.1, Fig. 5; DESIGN.md §6).

The paper judges a wireframe by surfacing it and measuring the result against the input (Eq. 4–6).
It uses two external surfacing methods, picked by the wireframe's sharp ratio; both are stood in
for here by one sparse fairing solve on the input's *connectivity*:

* ``cycles`` (stands in for Zhuang et al. 2013): the mesh is cut along every wireframe edge into
  regions and each region is surfaced on its own. Vertices along cuts are duplicated per region,
  so each copy's Laplacian sees only its own region's neighbours and regions cannot influence each
  other.
* ``smooth`` (stands in for Pan et al. 2015): one fair surface, cut only along the *sharp* curves.
  A vertex on a non-sharp curve keeps one Laplacian over both sides, which couples the two sides
  and makes the surface smooth across the curve; it is still pinned.

In both, every wireframe vertex (every copy) is pinned at its input position and every other vertex
solves the bi-Laplacian system ``(L D⁻¹ L) x = 0`` with the uniform graph Laplacian ``L = D - A``:
the minimiser over the free vertices of ``Σ_i |(L x)_i|² / d_i`` (a discrete thin-plate energy).
The weights depend on connectivity only, so nothing of the input's interior geometry leaks into
the result: moving a non-wireframe vertex leaves the reconstruction unchanged. Because ``L 1 = 0``
each free vertex comes out as an affine combination of pinned ones, so a region whose pinned
vertices are coplanar is reconstructed inside that plane.

A surface component (face component) with no wireframe vertex cannot be surfaced; the result is
then N.A. (status ``"na"``, as the paper's Table 2), as it is for an empty wireframe.
Only the curves' vertex chains are used (not their optional exact ``points``).
"""
from __future__ import annotations

import ctypes
import sys
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from .graph import chain_steps, connected_components, unique_keys
from .mesh import Topology

if TYPE_CHECKING:  # imported where used, as in swfg.mesh
    import scipy.sparse as sp

METHODS = ("auto", "cycles", "smooth")
#: auto: a sharp-segment ratio below this → smooth, else cycles (paper §3.3.1).
SHARP_RATIO_THRESHOLD = 0.3


@dataclass
class Reconstruction:
    """Result of :func:`reconstruct`.

    Attributes
    ----------
    V : (n', 3) float64 or None (N.A.)
    F : (m, 3) int64 or None (N.A.); equals the input ``F`` unless a non-wireframe vertex had to
        be duplicated (a vertex touching two regions only through a corner).
    method : "cycles" or "smooth" (the one actually used)
    n_regions : regions the wireframe cuts the mesh into (faces joined across non-wireframe edges)
    status : "ok" or "na"
    reason : why the result is N.A. ("" when ok)
    n_solve_regions : independent pieces of the solve (= n_regions for cycles; regions joined
        across non-sharp curves for smooth)
    sharp_ratio : sharp curves / all curves of the wireframe
    """

    V: np.ndarray | None
    F: np.ndarray | None
    method: str
    n_regions: int
    status: str
    reason: str = ""
    n_solve_regions: int = 0
    sharp_ratio: float = 0.0


def sharp_ratio(wf) -> float:
    """``n_sharp / n_curves`` from the curves' ``sharp`` flags (0 for an empty wireframe)."""
    n = len(wf.curves)
    return sum(bool(c.sharp) for c in wf.curves) / n if n else 0.0


def choose_method(wf, threshold: float = SHARP_RATIO_THRESHOLD) -> str:
    """The paper's rule (§3.3.1): sharp ratio < ``threshold`` → smooth, else cycles."""
    return "smooth" if sharp_ratio(wf) < threshold else "cycles"


def wire_edge_ids(topo: Topology, curves, subset=None):
    """Mesh-edge ids of the curves' consecutive vertex pairs (unique, sorted); with ``subset``
    ((len(curves),) bool) also those of the curves it selects (the sharp ones), from the same
    look-up.

    Raises
    ------
    ValueError
        a curve vertex out of range or a consecutive pair that is not a mesh edge.
    """
    n = len(topo.V)
    curves = list(curves)
    lens = np.array([len(c.vertices) for c in curves], dtype=np.int64)
    if lens.sum():
        v = np.concatenate([c.vertices for c in curves])
        bad = (v < 0) | (v >= n)
        if bad.any():
            i = int(np.searchsorted(np.cumsum(lens), np.flatnonzero(bad)[0], side="right"))
            raise ValueError(f"wireframe curve {i}: vertex ids out of range [0, {n})")
    pairs, owner = chain_steps([c.vertices for c in curves])
    e = topo.edge_ids(pairs) if len(pairs) else np.empty(0, np.int64)  # one search for all curves
    if (e < 0).any():  # name the first curve with a non-edge pair
        t = int(np.flatnonzero(e < 0)[0])
        raise ValueError(f"wireframe curve {int(owner[t])}: vertices {int(pairs[t, 0])}-{int(pairs[t, 1])} are "
                         f"not joined by a mesh edge (curves must follow mesh edges)")
    if subset is None:
        return unique_keys(e)
    return unique_keys(e), unique_keys(e[np.asarray(subset, dtype=bool)[owner]])


def cut_regions(topo: Topology, cut_edges: np.ndarray) -> np.ndarray:
    """Face labels of the regions left when the mesh is cut along ``cut_edges``.

    Regions are connected components of the face graph without the cut edges.

    Parameters
    ----------
    topo : Topology
    cut_edges : (k,) edge ids

    Returns
    -------
    (m,) int64 labels 0..r-1
    """
    ef = topo.edge_faces
    keep = ef[:, 1] >= 0
    keep[np.asarray(cut_edges, dtype=np.int64)] = False
    joined = ef[keep]  # union-find: 0.65 -> 0.20 ms a call on the vase's proxy
    return connected_components(len(topo.F), joined[:, 0], joined[:, 1])[1]


def split_vertices(F: np.ndarray, labels: np.ndarray, n: int):
    """Duplicate every vertex once per region it touches.

    The first copy (lowest region label) keeps the original id; further copies get ids
    ``n, n+1, ...``.

    Parameters
    ----------
    F : (m, 3) int faces
    labels : (m,) region label of each face
    n : number of input vertices

    Returns
    -------
    Fs : (m, 3) int64 faces on the split vertices
    owner : (n + c,) int64 input vertex of each split vertex
    """
    r = int(labels.max()) + 1 if len(labels) else 1
    keys = F.astype(np.int64).ravel() * r + np.repeat(labels, 3)
    uk, inv = unique_keys(keys, return_inverse=True)
    v = uk // r
    first = np.r_[True, v[1:] != v[:-1]]
    new = np.where(first, v, n + np.cumsum(~first) - 1)
    owner = np.r_[np.arange(n), v[~first]]
    return new[inv.reshape(-1)].reshape(F.shape), owner


def fair(Fs: np.ndarray, n_split: int, pinned: np.ndarray, X_pinned: np.ndarray) -> np.ndarray:
    """Bi-Laplacian fairing with uniform graph weights on a (split) mesh.

    Minimises ``Σ_i |(L X)_i|² / d_i`` over the free vertices, ``L = D - A`` the graph Laplacian of
    the edges of ``Fs``; i.e. solves ``Q_ff X_f = -Q_fp X_p`` with ``Q = L D⁻¹ L``. ``Q_ff`` is
    positive definite when every connected piece has a pinned vertex.

    Parameters
    ----------
    Fs : (m, 3) int faces
    n_split : number of vertices
    pinned : (n_split,) bool
    X_pinned : (p, 3) positions of the pinned vertices (in index order)

    Returns
    -------
    X : (n_split, 3) float64; pinned rows are ``X_pinned`` exactly; rows of unreferenced vertices
    are NaN.
    """
    import scipy.sparse as sp

    Fs = np.asarray(Fs, dtype=np.int64)
    e = np.sort(Fs[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    key = unique_keys(e[:, 0] * n_split + e[:, 1])
    a, b = key // n_split, key % n_split
    d = np.bincount(np.r_[a, b], minlength=n_split).astype(np.float64)
    L = sp.csr_matrix((np.r_[-np.ones(2 * len(key)), d], (np.r_[a, b, np.arange(n_split)],
                                                          np.r_[b, a, np.arange(n_split)])),
                      shape=(n_split, n_split))
    free = (d > 0) & ~pinned
    X = np.full((n_split, 3), np.nan)
    X[pinned] = X_pinned
    fi = np.flatnonzero(free)
    if len(fi):
        # Q_ff = L[f,:] D⁻¹ L[:,f] and Q_fp X_p = L[f,:] D⁻¹ (L X0) with X0 = X_p on pinned rows, 0
        # elsewhere (L = Lᵀ): one product of the free rows, no slicing of Q's columns.
        dinv = np.divide(1.0, d, out=np.zeros_like(d), where=d > 0)
        Lf = L[fi]
        X0 = np.zeros((n_split, 3))
        X0[pinned] = X_pinned
        rhs = -(Lf @ (dinv[:, None] * (L @ X0)))
        Qff = Lf @ (Lf.multiply(dinv[None, :])).T.tocsr()
        X[fi] = spd_solve(Qff, rhs)
    return X


#: systems of at most this many unknowns are solved by SuperLU (scipy): as fast as PARDISO there
#: (3-4 ms at the search's 5,000-face proxy meshes, 1.6k unknowns; PARDISO is 2x faster from
#: ~10k), and a process that only solves small systems (an extraction: its search reconstructs
#: only the proxy) never loads MKL (~80 MB resident). In its symmetric mode (minimum degree on
#: Q + Qᵀ, diagonal pivots: the system is SPD): 4.7 -> 3.1 ms a search candidate on the vase's
#: proxy; the search's values moved by at most 4.5e-12 (relative), the same n and final H on the
#: 27 meshes of the README's comparison
SMALL_SYSTEM = 5000


def spd_solve(Q, B) -> np.ndarray:
    """``Q⁻¹ B`` for a sparse symmetric positive definite ``Q``, one factorisation for all columns.

    MKL PARDISO's supernodal Cholesky (``mtype=2``, one thread), SuperLU (symmetric mode) for
    systems of at most :data:`SMALL_SYSTEM` unknowns. Measured on the reduced fairing
    systems of 1M-triangle meshes (475k-495k unknowns, one core, CPU time): 3.6-5.5 s and
    +0.65 GB, where SuperLU took 13-29 s and 1.8 GB and cholespy's CHOLMOD (reference BLAS)
    11-14 s; pyamg-preconditioned CG needed 160 iterations at 50k (4th-order operator) and was
    50x slower. A block-diagonal system (``cycles``) is faster in one factorisation than block by
    block (5.9 s vs 7.4 s). PARDISO's factor is released before returning.

    Parameters
    ----------
    Q : (k, k) scipy.sparse, symmetric positive definite (both triangles stored)
    B : (k, r) float

    Returns
    -------
    (k, r) float64
    """
    if Q.shape[0] <= SMALL_SYSTEM:
        import scipy.sparse as sp
        from scipy.sparse.linalg import splu

        return splu(sp.csc_matrix(Q), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                    options={"SymmetricMode": True}).solve(np.asarray(B, dtype=np.float64))
    solver, mkl = _pardiso()
    U = _upper(Q)  # PARDISO reads the upper triangle of a symmetric matrix
    # one MKL thread: on this shared 2-core machine two OpenMP threads took 13.7 s wall for a
    # 6 s factorisation (barrier waits under load), and the result does not depend on the
    # thread count; the caller's own setting is restored afterwards (MKL_Set_Num_Threads_Local is
    # the C entry point: the lower-case symbol is the Fortran one and takes a pointer)
    previous = mkl.MKL_Set_Num_Threads_Local(1)
    try:
        return solver.solve(U, np.asarray(B, dtype=np.float64))
    finally:
        solver.free_memory(everything=True)
        mkl.MKL_Set_Num_Threads_Local(previous)


def _upper(Q: sp.csr_matrix) -> sp.csr_matrix:
    """Upper triangle (diagonal included) of a CSR matrix, sorted indices (scipy's ``triu`` goes
    through COO: 1.2 s at 9M entries, this 0.2 s)."""
    import scipy.sparse as sp

    Q = sp.csr_matrix(Q)
    Q.sort_indices()  # in place: same matrix, and the product in fair() is a temporary
    rows = np.repeat(np.arange(Q.shape[0]), np.diff(Q.indptr))
    keep = Q.indices >= rows
    indptr = np.r_[0, np.cumsum(np.bincount(rows[keep], minlength=Q.shape[0]))]
    return sp.csr_matrix((Q.data[keep], Q.indices[keep], indptr), shape=Q.shape)


@lru_cache(maxsize=1)
def _pardiso():
    # one solver object per process. pypardiso finds libmkl_rt by find_library and then a
    # recursive glob of the environment (1.2 s with MKL's 1.2 GB installed, at import too);
    # the mkl wheel puts it in <prefix>/lib, so point pypardiso there first.
    import os
    from pathlib import Path

    if "PYPARDISO_MKL_RT" not in os.environ:
        found = sorted(Path(sys.prefix, "lib").glob("libmkl_rt.so*")) + sorted(
            Path(sys.prefix, "Library", "bin").glob("mkl_rt*.dll"))
        if found:
            os.environ["PYPARDISO_MKL_RT"] = str(found[0])
    import pypardiso

    solver = pypardiso.PyPardisoSolver(mtype=2)  # real symmetric positive definite
    # iparm 1: own settings; 2 = 0: minimum-degree ordering (its analysis is cheaper than METIS:
    # 3.6-5.5 s vs 4.2-5.9 s CPU at 1M, 0.13 vs 0.2-0.3 s at 50k); 8 = 0: no iterative refinement
    # (the residual is already 2-4e-15 relative); 10 = 8: the documented default perturbation
    for k, v in {1: 1, 2: 0, 8: 0, 10: 8}.items():
        solver.set_iparm(k, v)
    solver.libmkl.MKL_Set_Num_Threads_Local.restype = ctypes.c_int
    solver.libmkl.MKL_Set_Num_Threads_Local.argtypes = [ctypes.c_int]
    return solver, solver.libmkl


def reconstruct(V, F, wf, method: str = "auto", sharp_ratio_threshold: float = SHARP_RATIO_THRESHOLD,
                topo: Topology | None = None) -> Reconstruction:
    """Surface a wireframe on the connectivity of ``(V, F)`` (module docstring).

    Parameters
    ----------
    V : (n, 3) float, the mesh the wireframe indexes (only wireframe vertices' positions are read)
    F : (m, 3) int
    wf : swfg.wireframe.Wireframe
    method : "auto" (sharp ratio < ``sharp_ratio_threshold`` → "smooth", else "cycles"), "cycles"
        or "smooth"
    sharp_ratio_threshold : the paper's 0.3
    topo : Topology of ``(V, F)``, reused when given

    Returns
    -------
    Reconstruction; ``status == "na"`` (and ``V = F = None``) for an empty wireframe, a surface
    component without any wireframe vertex, or a closed component that the wireframe does not
    span (its surface collapses to zero volume, :func:`collapsed_components`).

    Raises
    ------
    ValueError
        unknown method, or curves that do not follow mesh edges.
    """
    if method not in METHODS:
        raise ValueError(f"reconstruction method must be one of {METHODS}, got {method!r}")
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    topo = topo if topo is not None else Topology(V, F)
    ratio = sharp_ratio(wf)
    used = choose_method(wf, sharp_ratio_threshold) if method == "auto" else method
    curves = [c for c in wf.curves if len(c.vertices)]
    wire, sharp_wire = wire_edge_ids(topo, curves, [c.sharp for c in curves])
    regions = cut_regions(topo, wire)
    n_regions = int(regions.max()) + 1

    def na(reason):
        return Reconstruction(None, None, used, n_regions, "na", reason, 0, ratio)

    if not curves:
        return na("empty wireframe")
    n = len(V)
    pinned = np.zeros(n, dtype=bool)
    pinned[np.concatenate([c.vertices for c in curves])] = True
    comp = topo.face_components
    n_comp = int(comp.max()) + 1
    has_wire = np.bincount(comp, weights=pinned[F].any(axis=1), minlength=n_comp) > 0
    if not has_wire.all():
        bad = np.flatnonzero(~has_wire)
        size = int((comp == bad[0]).sum())
        return na(f"{len(bad)} of {n_comp} surface components have no wireframe vertex "
                  f"(first: component {int(bad[0])}, {size} faces)")

    labels = regions if used == "cycles" else cut_regions(topo, sharp_wire)
    Fs, owner = split_vertices(F, labels, n)
    pin_s = pinned[owner]
    X = fair(Fs, len(owner), pin_s, V[owner[pin_s]])
    # merge pinned copies back onto their original vertex (same position); keep free duplicates
    extra = np.arange(n, len(owner))
    keep = np.r_[np.ones(n, dtype=bool), ~pin_s[n:]]
    newid = np.empty(len(owner), dtype=np.int64)
    newid[keep] = np.arange(int(keep.sum()))
    newid[extra[pin_s[n:]]] = owner[extra[pin_s[n:]]]
    Vout = X[keep]
    unref = np.flatnonzero(np.isnan(Vout[:n, 0]))
    Vout[unref] = V[unref]  # vertices without faces carry no surface: returned as they were
    Fout = newid[Fs]
    collapsed = collapsed_components(Vout, Fout, topo)
    if len(collapsed):
        k, q = collapsed[0]
        return na(f"the wireframe does not span the solid: closed component {k} collapses to zero "
                  f"volume when surfaced (isoperimetric ratio {q:.1e} < {COLLAPSE_RATIO:.0e}; "
                  f"{len(collapsed)} such components)")
    return Reconstruction(Vout, Fout, used, n_regions, "ok", "", int(labels.max()) + 1, ratio)


#: isoperimetric ratio ``36π vol² / area³`` (1 for a sphere) below which a surfaced closed
#: component counts as collapsed. A 1 × 1 × 10⁻⁴ plate has 1.4e-7; a component pinned only along
#: one planar loop folds onto the loop's disc and has ~1e-12.
COLLAPSE_RATIO = 1e-9


def collapsed_components(V, F, topo: Topology) -> list[tuple[int, float]]:
    """Closed surface components (of ``topo``'s connectivity) whose surfaced geometry ``(V, F)``
    encloses no volume: ``(component, isoperimetric ratio)`` for each.

    A wireframe that pins a closed component only along one planar loop (the tap's rim, one face
    of a cube) or one straight edge makes the fair surface fold onto that loop's disc from both
    sides, or onto the edge: the paper's
    "the reconstruction process would diverge and no meaningful results can be obtained". Such a
    surface is N.A.; measuring it would also be meaningless (and took MeshLab's grid search over
    such a flat, overlapping target minutes). Uses connectivity and the reconstruction only.
    """
    comp = topo.face_components
    n_comp = int(comp.max()) + 1
    closed = np.ones(n_comp, dtype=bool)
    closed[comp[topo.edge_faces[topo.boundary_edges, 0]]] = False
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    vol = np.bincount(comp, weights=np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0, minlength=n_comp)
    area = np.bincount(comp, weights=0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1), minlength=n_comp)
    # the larger of the surfaced and the input area: pinned along one straight line, the surface
    # collapses onto that line and its own area vanishes with its volume (0/0: any ratio)
    area = np.maximum(area, np.bincount(comp, weights=topo.face_areas, minlength=n_comp))
    q = 36.0 * np.pi * vol**2 / np.maximum(area, 1e-300) ** 3
    return [(int(k), float(q[k])) for k in np.flatnonzero(closed & (q < COLLAPSE_RATIO))]
