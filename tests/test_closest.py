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
