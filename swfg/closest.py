"""Distances from points to given triangles, in numba (a module of its own: :mod:`swfg.metrics`,
which evaluation processes import without numba, does not import it).

The search's objective (:func:`swfg.search.hausdorff`) compares a mesh with a surface on the same
faces: the nearest point of the other surface is almost always on the same face or a neighbour,
so the distance to those few triangles is an upper bound that is the exact distance for most
samples, and only the samples whose bound could reach the quantile need the exact AABB query.
"""
from __future__ import annotations

import numpy as np

from .jit import njit


@njit(inline="always")
def _dot(x, y):
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]


@njit(inline="always")
def _sub(x, y):
    return (x[0] - y[0], x[1] - y[1], x[2] - y[2])


@njit(inline="always")
def _along(x, d, t):  # x + t d
    return (x[0] + t * d[0], x[1] + t * d[1], x[2] + t * d[2])


@njit(error_model="numpy")  # 0 / 0 on a degenerate triangle: NaN, not an exception
def _point_triangle_sq(p, a, b, c):
    """Squared distance from ``p`` to the triangle ``abc`` (3-tuples): the closest point by its
    Voronoi region (Ericson, Real-Time Collision Detection, §5.1.5); the nearest corner when the
    triangle is degenerate (still an upper bound)."""
    ab, ac, ap = _sub(b, a), _sub(c, a), _sub(p, a)
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    bp, cp = _sub(p, b), _sub(p, c)
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    vc, vb, va = d1 * d4 - d3 * d2, d5 * d2 - d1 * d6, d3 * d6 - d5 * d4
    if d1 <= 0.0 and d2 <= 0.0:
        q = a
    elif d3 >= 0.0 and d4 <= d3:
        q = b
    elif vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        q = _along(a, ab, d1 / (d1 - d3))
    elif d6 >= 0.0 and d5 <= d6:
        q = c
    elif vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        q = _along(a, ac, d2 / (d2 - d6))
    elif va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        q = _along(b, _sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6)))
    else:
        s = 1.0 / (va + vb + vc)
        q = _along(_along(a, ab, vb * s), ac, vc * s)
    r = _sub(p, q)
    d = _dot(r, r)
    if not np.isfinite(d):  # a degenerate triangle (0 / 0): its nearest corner
        d = min(_dot(ap, ap), _dot(bp, bp), _dot(cp, cp))
    return d


@njit(inline="always")
def _face_sq(p, V, F, g):
    a, b, c = F[g, 0], F[g, 1], F[g, 2]
    return _point_triangle_sq(p, (V[a, 0], V[a, 1], V[a, 2]), (V[b, 0], V[b, 1], V[b, 2]), (V[c, 0], V[c, 1], V[c, 2]))


@njit(aot=("float64[:, ::1], float64[:, ::1], int64[:, ::1], "
           "int64[::1], int64[:, ::1], int64",), error_model="numpy")
def near_faces_sq(P, V, F, face, neighbors, steps=0):
    """(k,) squared distance from each point ``P[i]`` to the nearest of the triangle
    ``F[face[i]]`` of ``V`` and its neighbours ``neighbors[face[i]]`` (-1: none), then of the
    faces met on a walk of at most ``steps`` moves, each to the neighbour nearest the point
    (not the face just left) while that one is no farther than the faces seen: ties move on
    too, round the fan of a vertex nearest the point; 0 without neighbours or walk when the
    point lies on its own triangle; inf when ``face[i]`` is -1. Every value
    is some face's distance, so the result is an upper bound of the squared distance to the
    surface ``(V, F)``.

    The walk finds the face a point lies on when the surface slid along itself (a flat region
    whose reconstruction moved its inner vertices within the plane: 40 % of the raised
    stand-in's samples were off their own face's neighbourhood by up to the region's size,
    though on the surface)."""
    out = np.full(len(P), np.inf)
    for i in range(len(P)):
        g = face[i]
        if g < 0:
            continue
        p = (P[i, 0], P[i, 1], P[i, 2])
        best, prev = _face_sq(p, V, F, g), -1
        if best == 0.0:  # on its face: exact. The walk went on round the face's ties at 0 (16-36 % of
            out[i] = best  # the vase's and raised's samples; the bounds took 4.8 -> 2.1 ms a candidate)
            continue
        for _ in range(steps + 1):
            nxt, dn = -1, np.inf
            for j in range(neighbors.shape[1]):
                h = neighbors[g, j]
                if h >= 0 and h != prev:
                    d = _face_sq(p, V, F, h)
                    if d < dn:
                        nxt, dn = h, d
            if nxt < 0 or dn > best:
                break
            best = dn
            prev, g = g, nxt  # a tie moves on too: round a vertex nearest the point (capped by steps)
        out[i] = best
    return out
