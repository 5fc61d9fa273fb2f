"""swfg.closest: point-to-triangle distances against trimesh's closest points."""
from __future__ import annotations

import numpy as np
import pytest

from swfg.closest import near_faces_sq


def test_point_triangle_distances_are_trimeshs():
    from trimesh.triangles import closest_point

    rng = np.random.default_rng(1)
    V = rng.normal(size=(300, 3))
    F = rng.integers(0, 300, (500, 3))
    F[F[:, 0] == F[:, 1], 1] = (F[F[:, 0] == F[:, 1], 1] + 1) % 300  # no degenerate ones here
    P = 2 * rng.normal(size=(20_000, 3))  # every Voronoi region of the triangles is hit
    face = rng.integers(0, 500, len(P))
    got = near_faces_sq(P, V, F, face, -np.ones((500, 3), dtype=np.int64))
    ref = ((P - closest_point(V[F[face]], P)) ** 2).sum(axis=1)
    assert got == pytest.approx(ref, rel=1e-12, abs=1e-15)


def test_the_nearest_of_a_face_and_its_neighbours():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 0, 0], [6, 0, 0], [5, 1, 0]], dtype=float)
    F = np.array([[0, 1, 2], [3, 4, 5], [0, 0, 1]])  # the third one collapsed to a segment
    P = np.array([[5.2, 0.2, 1.0], [5.2, 0.2, 1.0], [3.0, 0.0, 0.0], [0.5, -2.0, 0.0]])
    face = np.array([0, 0, -1, 2])
    nb = np.array([[1, -1, -1], [-1, -1, -1], [-1, -1, -1]])
    got = near_faces_sq(P, V, F, face, nb)
    assert got[0] == pytest.approx(1.0)  # face 0's neighbour 1 lies right below the point
    assert got[1] == got[0]
    assert got[2] == np.inf  # no face: no bound
    # a degenerate triangle still gives an upper bound of the distance to its segment (4.0)
    assert got[3] >= 4.0 - 1e-12 and np.isfinite(got[3])


def test_the_walk_finds_the_face_a_point_slid_onto_and_stays_an_upper_bound():
    import trimesh

    from swfg.metrics import point_sq_distances

    # a cube's top whose copy slid by 2.4 cells within its plane: each point of the top lies on
    # the copy, faces away from its own face's copy
    g = trimesh.creation.box(extents=(1, 1, 1)).subdivide().subdivide().subdivide()
    V = np.asarray(g.vertices, dtype=np.float64)
    F = np.asarray(g.faces, dtype=np.int64)
    flat = V[:, 2] > 0.49
    W = V.copy()
    W[flat, 0] += 0.3  # the walls' top rows stretch
    topo_faces = g.face_adjacency
    nb = -np.ones((len(F), 3), dtype=np.int64)
    fill = np.zeros(len(F), dtype=np.int64)
    for a, b in np.r_[topo_faces, topo_faces[:, ::-1]]:
        nb[a, fill[a]] = b
        fill[a] += 1
    rng = np.random.default_rng(0)
    top = np.flatnonzero(V[F].min(axis=1)[:, 2] > 0.49)
    face = rng.choice(top, 400)
    w = rng.dirichlet([1, 1, 1], 400)
    P = (V[F[face]] * w[:, :, None]).sum(axis=1)
    inside = P[:, 0] > -0.15  # points the slid top still covers
    P, face = P[inside], face[inside]
    exact = point_sq_distances(P, W, F)  # libigl's AABB tree
    ring = near_faces_sq(P, W, F, face, nb)
    walk = near_faces_sq(P, W, F, face, nb, 16)
    assert np.all(walk >= exact - 1e-12) and np.all(ring >= walk)
    assert np.median(ring) > 0.1 ** 2  # the face and its neighbours: still > 0.1 away
    # away from the stretched wall the walk reaches the face below each point; within ~0.1 of it
    # a greedy walk may stop on the wall's slanted top row, nearer than the faces around
    far = P[:, 0] < 0.3
    assert far.sum() > 150 and np.allclose(walk[far], exact[far], atol=1e-12)
