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

All vertices are fitted at once: the normal equations of every vertex are accumulated from
moments ``Σ x^a y^b`` with one ``np.add.reduceat`` over the ring lists (CSR order) and solved as a
stack of small systems.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp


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


def _tangent_frames(N):
    """(n, 3), (n, 3): unit tangents u, v with (u, v, N) right-handed."""
    # cross with the coordinate axis least aligned with N: never degenerate
    axis = np.zeros_like(N)
    axis[np.arange(len(N)), np.argmin(np.abs(N), axis=1)] = 1.0
    u = np.cross(N, axis)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return u, np.cross(N, u)


# exponents (a, b) and constant factors of the Eq. 7 basis, in coefficient order b0 b1 b2 c0 c1 c2 c3
_QUAD_CUBIC = [((2, 0), 0.5), ((1, 1), 1.0), ((0, 2), 0.5),
               ((3, 0), 1 / 6), ((2, 1), 0.5), ((1, 2), 0.5), ((0, 3), 1 / 6)]
# with a linear part a0 x + a1 y in front, for the normal-refinement fit (the cubic terms must
# stay: without them the gradient absorbs the odd x³ terms and the refit's e is biased)
_LIN_QUAD_CUBIC = [((1, 0), 1.0), ((0, 1), 1.0)] + _QUAD_CUBIC


def _fit(d, starts, counts, N, basis, ridge=1e-9):
    """Least-squares height-field fit for every vertex at once.

    Parameters
    ----------
    d : (p, 3) neighbour minus vertex position, pairs grouped by vertex (CSR order)
    starts, counts : (n,) CSR row starts and lengths
    N : (n, 3) unit normals (z axes of the frames)
    basis : list of ((a, b), factor): the monomials factor * x^a y^b of the height field

    Returns
    -------
    coef : (n, len(basis)) coefficients in model units
    u, v : (n, 3) the frames' x and y axes
    """
    u, v = _tangent_frames(N)
    # np.repeat / np.take instead of fancy indexing: several times faster on (p, 3) gathers
    x, y, z = (np.einsum("ij,ij->i", d, np.repeat(a, counts, axis=0)) for a in (u, v, N))
    # per-vertex length scale: conditions the systems (monomials up to degree 6)
    r2 = np.add.reduceat(x * x + y * y, starts) / counts
    s = np.sqrt(np.maximum(r2, 1e-300))
    inv = np.repeat(1.0 / s, counts)
    x, y, z = x * inv, y * inv, z * inv
    exps = [e for e, _ in basis]
    fac = np.array([f for _, f in basis])
    k = len(basis)
    # the normal matrix only needs the moments Σ x^a y^b of the pairwise products
    pair_exp = [[(exps[i][0] + exps[j][0], exps[i][1] + exps[j][1]) for j in range(k)] for i in range(k)]
    prod_exp = sorted({e for row in pair_exp for e in row})
    pidx = {e: i for i, e in enumerate(prod_exp)}
    max_deg = max(a for a, _ in prod_exp)
    xp, yp = [np.ones_like(x)], [np.ones_like(y)]
    for _ in range(max_deg):
        xp.append(xp[-1] * x)
        yp.append(yp[-1] * y)
    # one contiguous 1-D reduceat per moment: far cheaper than reducing a stacked (p, 34) array
    mom = np.empty((len(starts), len(prod_exp)))
    for i, (a, b) in enumerate(prod_exp):
        mom[:, i] = np.add.reduceat(xp[a] * yp[b], starts)
    rhs = np.empty((len(starts), k))
    for i, (a, b) in enumerate(exps):
        rhs[:, i] = fac[i] * np.add.reduceat(xp[a] * yp[b] * z, starts)
    M = mom[:, np.array([[pidx[e] for e in row] for row in pair_exp])] * np.outer(fac, fac)
    # a tiny ridge keeps under-determined fits (tiny rings on boundaries) solvable
    tr = np.trace(M, axis1=1, axis2=2)
    M[:, np.arange(k), np.arange(k)] += (ridge * np.maximum(tr, 1e-300) / k)[:, None]
    coef = np.linalg.solve(M, rhs[..., None])[..., 0]
    # undo the scaling: a term of degree g scales by s^(1 - g)
    deg = np.array([a + b for a, b in exps])
    coef *= s[:, None] ** (1 - deg)[None, :]
    return coef, u, v


def _fit_blocked(V, R, N, basis, block: int = 2048):
    """:func:`_fit` over blocks of ``block`` vertices: the (pairs × monomials) temporaries then
    stay a few MB instead of ~100 MB at 50k triangles, at no cost in speed (2,048 rather than
    8,192: 17 MB instead of 42 MB of temporaries at 62k triangles and 0.23 s instead of 0.36 s
    CPU, the blocks staying in cache; per-vertex fits, so the same bits)."""
    counts = np.diff(R.indptr)
    out = [np.empty((len(V), len(basis))), np.empty((len(V), 3)), np.empty((len(V), 3))]
    for lo in range(0, len(V), block):
        hi = min(lo + block, len(V))
        a, b = R.indptr[lo], R.indptr[hi]
        cnt = counts[lo:hi]
        d = np.take(V, R.indices[a:b], axis=0) - np.repeat(V[lo:hi], cnt, axis=0)
        for dst, src in zip(out, _fit(d, R.indptr[lo:hi] - a, cnt, N[lo:hi], basis)):
            dst[lo:hi] = src
    return out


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
        coef, u, v = _fit_blocked(V, R, N, _LIN_QUAD_CUBIC)
        g = coef[:, :2]  # gradient of h at the origin
        Nr = N - g[:, :1] * u - g[:, 1:] * v
        Nr /= np.linalg.norm(Nr, axis=1, keepdims=True)
        # keep the original normal where the fit is wild (near-degenerate rings)
        N = np.where((np.einsum("ij,ij->i", Nr, N) > np.cos(np.radians(30)))[:, None], Nr, N)
    coef, u, v = _fit_blocked(V, R, N, _QUAD_CUBIC)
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
