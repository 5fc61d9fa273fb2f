"""Curvature from the cubic height-field fit (Eq. 7–9, 11) on shapes with known curvature."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from swfg.cad import gmsh_session, mesh_current_model
from swfg.curvature import _LIN_QUAD_CUBIC, _QUAD_CUBIC, _fit, curvature, neighbourhoods, rms_curvature
from swfg.mesh import Topology
from shapes import gmsh_cylinder, topology


def torus_mesh(R=1.0, r=0.35, nu=200, nv=50):
    """Parametric torus, (nu*nv*2) triangles; returns V, F, u-angle, v-angle per vertex."""
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, nu, endpoint=False),
                       np.linspace(0, 2 * np.pi, nv, endpoint=False), indexing="ij")
    u, v = u.ravel(), v.ravel()
    V = np.stack([(R + r * np.cos(v)) * np.cos(u), (R + r * np.cos(v)) * np.sin(u), r * np.sin(v)], axis=1)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a = i * nv + j
    b = ((i + 1) % nu) * nv + j
    c = ((i + 1) % nu) * nv + (j + 1) % nv
    d = i * nv + (j + 1) % nv
    F = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return V, F, u, v


@pytest.fixture(scope="module")
def cylinder():
    return topology(*gmsh_cylinder())


def test_sphere_principal_curvatures():
    r = 2.0
    s = trimesh.creation.icosphere(5, radius=r)  # 20480 faces
    topo = topology(s.vertices, s.faces)
    c = curvature(topo)
    for k in (c.k_max, c.k_min):
        assert np.mean(np.abs(k - 1 / r)) / (1 / r) < 0.02
    assert np.all(c.k_max >= c.k_min)
    assert np.allclose(rms_curvature(c), np.sqrt(c.k_max**2 + c.k_min**2))
    # frames: unit, tangent, orthogonal
    for t in (c.t_max, c.t_min):
        assert np.allclose(np.linalg.norm(t, axis=1), 1)
        assert np.abs(np.einsum("ij,ij->i", t, c.normals)).max() < 1e-9
    assert np.abs(np.einsum("ij,ij->i", c.t_max, c.t_min)).max() < 1e-9


def test_sign_follows_orientation():
    s = trimesh.creation.icosphere(4, radius=1.0)
    # inward normals: concave (Topology directly: validate() would re-orient the faces outward)
    c = curvature(Topology(s.vertices, s.faces[:, ::-1]))
    assert np.mean(np.abs(c.k_min + 1)) < 0.02 and np.mean(np.abs(c.k_max + 1)) < 0.02


def test_cylinder_principal_curvatures(cylinder):
    r = 1.0
    c = curvature(cylinder)
    V = cylinder.V
    side = (np.hypot(V[:, 0], V[:, 1]) > 0.999) & (V[:, 2] > 0.3) & (V[:, 2] < 2.7)
    assert side.sum() > 3000
    assert np.abs(c.k_max[side] - 1 / r).max() < 0.02 / r
    assert np.abs(c.k_min[side]).max() < 0.02 / r
    # max curvature goes round the axis, min curvature along it
    assert np.abs(c.t_min[side, 2]).min() > 0.99
    assert np.abs(c.t_max[side, 2]).max() < 0.1


def test_torus_principal_curvatures():
    R, r = 1.0, 0.35
    V, F, _u, v = torus_mesh(R, r)  # 20000 faces
    assert len(F) == 20000
    c = curvature(topology(V, F))
    k1 = np.full(len(V), 1 / r)  # around the tube
    k2 = np.cos(v) / (R + r * np.cos(v))  # around the axis: negative on the inner side
    ka, kb = np.maximum(k1, k2), np.minimum(k1, k2)
    assert np.mean(np.abs(c.k_max - ka)) / np.mean(np.abs(ka)) < 0.05
    assert np.mean(np.abs(c.k_min - kb)) / np.mean(np.abs(kb)) < 0.05


def test_normal_refinement_helps_on_irregular_mesh(cylinder):
    V = cylinder.V
    side = (np.hypot(V[:, 0], V[:, 1]) > 0.999) & (V[:, 2] > 0.3) & (V[:, 2] < 2.7)
    err = [np.abs(curvature(cylinder, refine_normal=rf).k_max[side] - 1).max() for rf in (False, True)]
    # the README's numbers (measured: 1.47 % without, 0.28 % with the refinement)
    assert err[0] == pytest.approx(0.015, abs=0.001)
    assert err[1] < 0.003


def test_extremality_of_a_cubic_height_field():
    # z = -(a/2) x^2 + (c/6) x^3 over a fine grid; at the origin (normal +z) k_max = a along x and
    # dk_max/dx = -c (curvature is positive bending away from the normal), Eq. 8.
    a, cc = 2.0, 3.0
    n = 81
    g = np.linspace(-0.2, 0.2, n)
    X, Y = np.meshgrid(g, g, indexing="ij")
    Z = -0.5 * a * X**2 + cc / 6 * X**3
    V = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    idx = np.arange(n * n).reshape(n, n)
    q = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], -1).reshape(-1, 4)
    F = np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])
    topo = topology(V, F)
    c = curvature(topo)
    o = int(np.argmin(np.linalg.norm(topo.V, axis=1)))
    assert c.normals[o, 2] > 0.999
    assert c.k_max[o] == pytest.approx(a, rel=0.01)
    assert abs(c.k_min[o]) < 0.01
    assert abs(c.t_max[o, 0]) > 0.999
    assert c.e_max[o] * np.sign(c.t_max[o, 0]) == pytest.approx(-cc, rel=0.02)
    # boundary vertices (3-ring growth at the corners) stay finite
    assert np.isfinite(c.k_max).all() and np.isfinite(c.e_max).all()
    assert c.n_points.min() >= 10


@pytest.mark.parametrize("basis", [_QUAD_CUBIC, _LIN_QUAD_CUBIC])
def test_fit_is_the_least_squares_fit_of_each_ring(cylinder, basis):
    """The kernel's coefficients and frames against numpy's least squares (SVD) of each vertex's
    ring written out directly, on an irregular gmsh mesh with a boundary (rings of 2 to 5 rings);
    the ridge (1e-9 of the trace) moves the solution by far less than the tolerance."""
    topo = cylinder
    R = neighbourhoods(topo)
    N = topo.vertex_normals
    coef, u, v = _fit(topo.V, R, N, basis)
    assert np.allclose(np.einsum("ij,ij->i", u, v), 0) and np.allclose(np.cross(u, v), N)
    for i in np.random.default_rng(0).choice(len(topo.V), 200, replace=False):
        d = topo.V[R.indices[R.indptr[i]:R.indptr[i + 1]]] - topo.V[i]
        x, y, z = d @ u[i], d @ v[i], d @ N[i]
        A = np.stack([f * x**a * y**b for (a, b), f in basis], axis=1)
        ref = np.linalg.lstsq(A, z, rcond=None)[0]
        assert np.allclose(coef[i], ref, rtol=1e-6, atol=1e-6 * np.abs(ref).max()), i


def test_boundary_and_flat_patch():
    g = trimesh.creation.box().subdivide().subdivide()
    # an open mesh: drop the top faces of a subdivided box
    keep = g.triangles_center[:, 2] < 0.49
    V, F = g.vertices, g.faces[keep]
    topo = topology(V, F)
    c = curvature(topo)
    assert np.isfinite(np.c_[c.k_max, c.k_min, c.e_max, c.e_min]).all()
    bottom = np.abs(topo.V[:, 2] + 0.5) < 1e-9
    inner = bottom & (np.abs(topo.V[:, :2]).max(axis=1) < 0.2)
    assert np.abs(c.k_max[inner]).max() < 1e-6 and np.abs(c.k_min[inner]).max() < 1e-6


def test_neighbourhoods_grow_small_rings():
    # a single fan of 4 triangles: 2-rings have < 10 points, no 3-ring gives more; must not crash
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0.1]], float)
    F = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]])
    topo = topology(V, F)
    R = neighbourhoods(topo)
    assert (np.diff(R.indptr) == 4).all()
    assert not R.diagonal().any()
    c = curvature(topo)
    assert np.isfinite(c.k_max).all()


def test_bad_min_points():
    s = trimesh.creation.icosphere(1)
    with pytest.raises(ValueError, match="min_points"):
        curvature(topology(s.vertices, s.faces), min_points=3)


_SPHERE3 = trimesh.creation.icosphere(3)


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.01, 100.0))
def test_rotation_and_scale_covariance(seed, scale):
    """Curvatures are rotation invariant and scale as 1/scale."""
    V, F = _SPHERE3.vertices * [1.0, 0.8, 0.6], _SPHERE3.faces
    R = Rotation.random(random_state=seed).as_matrix()
    c0 = curvature(topology(V, F))
    c1 = curvature(topology(scale * V @ R.T, F))
    assert np.allclose(c1.k_max * scale, c0.k_max, rtol=1e-6, atol=1e-6)
    assert np.allclose(c1.k_min * scale, c0.k_min, rtol=1e-6, atol=1e-6)
    assert np.allclose(np.abs(c1.e_max) * scale**2, np.abs(c0.e_max), rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("validated", [True, False])
def test_bowtie_vertex_gives_no_nan_or_warning(validated):
    """The shared vertex of two opposite fans has a zero vertex normal: no NaN, no RuntimeWarning,
    through validate (which keeps and counts the vertex) or straight from the raw arrays."""
    import warnings

    from shapes import bowtie

    V, F = bowtie()
    topo = topology(V, F) if validated else Topology(V, F)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        c = curvature(topo)
    for a in (c.k_max, c.k_min, c.e_max, c.e_min, c.t_max, c.t_min, c.normals):
        assert np.isfinite(a).all()
    assert np.allclose(np.abs(c.normals[:, 2]), 1)  # a planar mesh: every frame's normal is ±z
