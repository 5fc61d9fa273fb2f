"""Per-vertex curvature from a local cubic height-field fit (paper §3.3.2, Eq. 7–9, 11).

At each vertex the surface is written as a height field over its tangent plane (origin at the
vertex, z along the normal) and fitted by least squares to the vertex's 2-ring (grown to the
3-ring and beyond where the 2-ring has fewer than ``min_points`` vertices):

    h(x, y) = ½(b0 x² + 2 b1 xy + b2 y²) + ⅙(c0 x³ + 3 c1 x²y + 3 c2 xy² + c3 y³)      (Eq. 7)

Sign convention: curvature is positive where the surface bends *away* from its normal, so with
outward normals a convex region (sphere, cylinder, ridge) has positive curvature; the shape
operator is therefore ``-[[b0, b1], [b1, b2]]`` and the cubic form ``-C``. The extremality
coefficients are the derivatives of the principal curvatures along their own directions,
``e = dk/dt = C(t, t, t)`` (Eq. 8–9; exact at the origin because the height field has zero
gradient there).

Each vertex's normal equations are accumulated from the moments ``Σ x^a y^b`` of its ring and
solved by a numba kernel (:func:`_fit_rings`), one vertex at a time: the vectorised form (moments
by ``np.add.reduceat`` over the ring lists, a stack of small systems for ``np.linalg.solve``) made
a pass over all ring pairs for each of the 25-34 moments and right-hand sides of a fit, and cost
3.3x as much (6.8 s against 2.1 s for the curvature of a 1M-face torus; the same values to
~1e-13, relative).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .jit import njit


@dataclass
class Curvature:
    """Per-vertex differential quantities.

    Attributes
    ----------
    k_max, k_min : (n,) principal curvatures, ``k_max >= k_min`` (convex with outward normals > 0)
    t_max, t_min : (n, 3) unit principal directions (sign arbitrary)
    e_max, e_min : (n,) extremality coefficients ``dk_max/dt_max``, ``dk_min/dt_min`` (Eq. 8–9),
        their sign follows the sign of ``t_max`` / ``t_min``
    normals : (n, 3) unit normals of the local frames the fits used
    n_points : (n,) number of neighbours in each fit
    """

    k_max: np.ndarray
    k_min: np.ndarray
    t_max: np.ndarray
    t_min: np.ndarray
    e_max: np.ndarray
    e_min: np.ndarray
    normals: np.ndarray
    n_points: np.ndarray


def rms_curvature(curv: Curvature) -> np.ndarray:
    """(n,) root-mean-square curvature ``C_r = sqrt(k_max² + k_min²)`` (Eq. 11)."""
    return np.sqrt(curv.k_max**2 + curv.k_min**2)


# --------------------------------------------------------------------------------------------
# neighbourhoods


def neighbourhoods(topo, min_points: int = 10, max_rings: int = 5) -> sp.csr_matrix:
    """(n, n) boolean CSR: each vertex's 2-ring, grown ring by ring (up to ``max_rings``) where
    it has fewer than ``min_points`` vertices (boundary and low-valence vertices). Self excluded."""
    R = topo.k_ring(2)
    A = topo.vertex_adjacency.astype(bool)
    for _ in range(max_rings - 2):
        small = np.flatnonzero(np.diff(R.indptr) < min_points)
        if len(small) == 0:
            break
        # grow only the rows that need it (cheaper than topo.k_ring(k) on the whole mesh)
        S = sp.csr_matrix((np.ones(len(small), bool), (small, small)), shape=R.shape)
        R = (R + (S @ R) @ A).tocoo()
        keep = R.row != R.col
        R = sp.csr_matrix((np.ones(int(keep.sum()), bool), (R.row[keep], R.col[keep])), shape=R.shape)
        R.sort_indices()
    return R


# exponents (a, b) and constant factors of the Eq. 7 basis, in coefficient order b0 b1 b2 c0 c1 c2 c3
_QUAD_CUBIC = [((2, 0), 0.5), ((1, 1), 1.0), ((0, 2), 0.5),
               ((3, 0), 1 / 6), ((2, 1), 0.5), ((1, 2), 0.5), ((0, 3), 1 / 6)]
# with a linear part a0 x + a1 y in front, for the normal-refinement fit (the cubic terms must
# stay: without them the gradient absorbs the odd x³ terms and the refit's e is biased)
_LIN_QUAD_CUBIC = [((1, 0), 1.0), ((0, 1), 1.0)] + _QUAD_CUBIC


def _fit(V, R, N, basis, ridge=1e-9):
    """Least-squares height-field fit of every vertex to its ring.

    Parameters
    ----------
    V : (n, 3) vertex positions
    R : (n, n) CSR ring of each vertex (:func:`neighbourhoods`)
    N : (n, 3) unit normals (z axes of the frames)
    basis : list of ((a, b), factor): the monomials factor * x^a y^b of the height field

    Returns
    -------
    coef : (n, len(basis)) coefficients in model units
    u, v : (n, 3) the frames' x and y axes
    """
    exps = np.array([e for e, _ in basis], dtype=np.int64)
    k = len(basis)
    # the normal matrix only needs the moments Σ x^a y^b of the pairwise products
    prod = sorted({(a[0] + b[0], a[1] + b[1]) for a in exps.tolist() for b in exps.tolist()})
    pidx = {e: i for i, e in enumerate(prod)}
    pmap = np.array([[pidx[(a[0] + b[0], a[1] + b[1])] for b in exps.tolist()] for a in exps.tolist()], dtype=np.int64)
    n = len(V)
    coef, u, v = np.empty((n, k)), np.empty((n, 3)), np.empty((n, 3))
    _fit_rings(np.ascontiguousarray(V, dtype=np.float64), R.indptr.astype(np.int64),
               R.indices.astype(np.int32, copy=False), np.ascontiguousarray(N, dtype=np.float64), exps,
               np.array([f for _, f in basis]), np.array(prod, dtype=np.int64), pmap, float(ridge), coef, u, v)
    return coef, u, v


@njit(aot=("float64[:, ::1], int64[::1], int32[::1], float64[:, ::1], int64[:, ::1], float64[::1], "
           "int64[:, ::1], int64[:, ::1], float64, float64[:, ::1], float64[:, ::1], float64[:, ::1]",))
def _fit_rings(V, indptr, indices, N, exps, fac, prod, pmap, ridge, coef, U, W):
    """The kernel of :func:`_fit`, one vertex at a time: its tangent frame (u = N × the
    coordinate axis least aligned with N, v = N × u), its ring in frame coordinates scaled by
    the ring's RMS radius s (conditions the systems: monomials up to degree 6), the normal
    equations from the moments Σ x^a y^b (``prod``; ``pmap``: the moment of each matrix entry)
    with a tiny ridge that keeps under-determined fits (tiny rings on boundaries) solvable,
    Gaussian elimination with partial pivoting, and the scaling undone (a term of degree g
    scales by s^(1 - g)). Fills ``coef``, ``U``, ``W``."""
    n = indptr.shape[0] - 1
    k = exps.shape[0]
    n_mom = prod.shape[0]
    top = 0
    for t in range(n_mom):
        top = max(top, prod[t, 0], prod[t, 1])
    longest = 0
    for i in range(n):
        longest = max(longest, indptr[i + 1] - indptr[i])
    X = np.empty((longest, 3))
    xp, yp = np.empty(top + 1), np.empty(top + 1)
    mom, b = np.empty(n_mom), np.empty(k)
    M = np.empty((k, k))
    for i in range(n):
        n0, n1, n2 = N[i, 0], N[i, 1], N[i, 2]
        a0, a1, a2 = abs(n0), abs(n1), abs(n2)
        if a0 <= a1 and a0 <= a2:  # N × e0, e1 or e2 (np.argmin's first on ties)
            u0, u1, u2 = 0.0, n2, -n1
        elif a1 <= a2:
            u0, u1, u2 = -n2, 0.0, n0
        else:
            u0, u1, u2 = n1, -n0, 0.0
        r = np.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
        u0, u1, u2 = u0 / r, u1 / r, u2 / r
        v0, v1, v2 = n1 * u2 - n2 * u1, n2 * u0 - n0 * u2, n0 * u1 - n1 * u0
        lo, c = indptr[i], indptr[i + 1] - indptr[i]
        r2 = 0.0
        for q in range(c):
            j = indices[lo + q]
            d0, d1, d2 = V[j, 0] - V[i, 0], V[j, 1] - V[i, 1], V[j, 2] - V[i, 2]
            x = d0 * u0 + d1 * u1 + d2 * u2
            y = d0 * v0 + d1 * v1 + d2 * v2
            X[q, 0], X[q, 1], X[q, 2] = x, y, d0 * n0 + d1 * n1 + d2 * n2
            r2 += x * x + y * y
        s = np.sqrt(max(r2 / c, 1e-300))
        inv = 1.0 / s
        mom[:] = 0.0
        b[:] = 0.0
        xp[0], yp[0] = 1.0, 1.0
        for q in range(c):
            x, y, z = X[q, 0] * inv, X[q, 1] * inv, X[q, 2] * inv
            for e in range(top):
                xp[e + 1], yp[e + 1] = xp[e] * x, yp[e] * y
            for t in range(n_mom):
                mom[t] += xp[prod[t, 0]] * yp[prod[t, 1]]
            for a in range(k):
                b[a] += xp[exps[a, 0]] * yp[exps[a, 1]] * z
        tr = 0.0
        for a in range(k):
            b[a] *= fac[a]
            for c2 in range(k):
                M[a, c2] = mom[pmap[a, c2]] * (fac[a] * fac[c2])
            tr += M[a, a]
        add = ridge * max(tr, 1e-300) / k
        for a in range(k):
            M[a, a] += add
        for a in range(k):  # elimination with partial pivoting
            p = a
            for r_ in range(a + 1, k):
                if abs(M[r_, a]) > abs(M[p, a]):
                    p = r_
            if p != a:
                for c2 in range(k):
                    M[a, c2], M[p, c2] = M[p, c2], M[a, c2]
                b[a], b[p] = b[p], b[a]
            for r_ in range(a + 1, k):
                f = M[r_, a] / M[a, a]
                for c2 in range(a, k):
                    M[r_, c2] -= f * M[a, c2]
                b[r_] -= f * b[a]
        for a in range(k - 1, -1, -1):
            acc = b[a]
            for c2 in range(a + 1, k):
                acc -= M[a, c2] * b[c2]
            b[a] = acc / M[a, a]
            coef[i, a] = b[a] * s ** (1 - exps[a, 0] - exps[a, 1])
        U[i, 0], U[i, 1], U[i, 2] = u0, u1, u2
        W[i, 0], W[i, 1], W[i, 2] = v0, v1, v2


def curvature(topo, *, min_points: int = 10, refine_normal: bool = True, normals=None) -> Curvature:
    """Principal curvatures, directions and extremality coefficients of every vertex.

    Parameters
    ----------
    topo : swfg.mesh.Topology
    min_points : grow a vertex's 2-ring (to the 3-ring, then further, up to the 5-ring) while it
        has fewer neighbours than this
    refine_normal : first fit Eq. 7 plus a linear term, tilt each frame's z axis to the
        fitted surface normal, then fit Eq. 7 in the tilted frame (one refinement iteration;
        removes the bias of angle-weighted vertex normals on irregular triangulations: on a
        gmsh cylinder the worst k_max error drops from 1.5 % to 0.3 %)
    normals : (n, 3) optional starting normals (default ``topo.vertex_normals``)

    Returns
    -------
    Curvature
    """
    if min_points < 7:
        raise ValueError(f"min_points must be >= 7 (Eq. 7 has 7 unknowns), got {min_points}")
    V = topo.V
    R = neighbourhoods(topo, min_points)
    counts = np.diff(R.indptr)
    if (counts == 0).any():
        raise ValueError(f"vertex {int(np.flatnonzero(counts == 0)[0])} has no neighbours")
    N = np.array(topo.vertex_normals if normals is None else normals, dtype=np.float64)
    norm = np.linalg.norm(N, axis=1)
    flat = norm < 1e-12
    if flat.any():
        # face normals that cancel (the opposite fans of a bowtie vertex) leave no vertex normal
        # and no frame: take the normal of the vertex's largest face
        big = topo.vertex_faces[flat].multiply(topo.face_areas[None, :]).tocsr().argmax(axis=1)
        N[flat] = topo.face_normals[np.asarray(big).ravel()]
        norm[flat] = np.linalg.norm(N[flat], axis=1)
    N /= np.maximum(norm, 1e-300)[:, None]
    if refine_normal:
        coef, u, v = _fit(V, R, N, _LIN_QUAD_CUBIC)
        g = coef[:, :2]  # gradient of h at the origin
        Nr = N - g[:, :1] * u - g[:, 1:] * v
        Nr /= np.linalg.norm(Nr, axis=1, keepdims=True)
        # keep the original normal where the fit is wild (near-degenerate rings)
        N = np.where((np.einsum("ij,ij->i", Nr, N) > np.cos(np.radians(30)))[:, None], Nr, N)
    coef, u, v = _fit(V, R, N, _QUAD_CUBIC)
    b0, b1, b2, c0, c1, c2, c3 = coef.T
    # shape operator -B (positive = bending away from the normal)
    p, q, r = -b0, -b1, -b2
    m = 0.5 * (p + r)
    dlt = np.hypot(0.5 * (p - r), q)
    k_max, k_min = m + dlt, m - dlt
    th = 0.5 * np.arctan2(2 * q, p - r)  # angle of the k_max eigenvector in (u, v)
    ct, st = np.cos(th), np.sin(th)
    t_max = ct[:, None] * u + st[:, None] * v
    t_min = -st[:, None] * u + ct[:, None] * v

    def cubic(a, b):  # -C(t, t, t) with t = (a, b) in the (u, v) frame
        return -(c0 * a**3 + 3 * c1 * a * a * b + 3 * c2 * a * b * b + c3 * b**3)

    return Curvature(k_max=k_max, k_min=k_min, t_max=t_max, t_min=t_min,
                     e_max=cubic(ct, st), e_min=cubic(-st, ct), normals=N, n_points=counts)
