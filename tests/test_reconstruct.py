"""Reconstruction from wireframes (swfg.reconstruct; DESIGN.md §6)."""
from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
import scipy.sparse as sp
import trimesh
from hypothesis import example, given, settings
from hypothesis import strategies as st

from swfg.mesh import Topology, validate
from swfg.metrics import surface_distance
from swfg.reconstruct import (choose_method, cut_regions, fair, reconstruct, spd_solve, split_vertices,
                              wire_edge_ids)
from swfg.wireframe import Curve, Wireframe, classify_sharp, curves_from_edges
from shapes import box_mesh, sharp_wireframe, subdivided

# --------------------------------------------------------------------------------------------
# shapes


def prism(k=3):
    """Pentagonal prism."""
    return subdivided(trimesh.creation.cylinder(radius=0.5, height=1.0, sections=5), k)


def l_block(n=2500):
    """L-shaped block meshed irregularly by gmsh (non-convex faces)."""
    from swfg.cad import gmsh_session, mesh_current_model

    with gmsh_session() as g:
        a = g.model.occ.addBox(0, 0, 0, 2, 1, 1)
        b = g.model.occ.addBox(1, 0.5, 0, 1, 0.5, 1)
        g.model.occ.cut([(3, a)], [(3, b)])
        g.model.occ.synchronize()
        V, F = mesh_current_model(g, n).mesh
    return validate(V, F, "l-block")[:2]


def hausdorff(V, F, r):
    return surface_distance(V, F, r.V, r.F, samples_per_face=4)["hausdorff"]


POLYHEDRA = {"cube": box_mesh, "prism": prism, "l-block": l_block}


@pytest.fixture(scope="module", params=list(POLYHEDRA))
def polyhedron(request):
    V, F = POLYHEDRA[request.param]()
    wf, topo = sharp_wireframe(V, F)
    return request.param, V, F, wf, topo


def sphere_with_meridians():
    """UV sphere with three half-meridians (non-sharp) and the latitude ring nearest the equator,
    6 regions meeting along non-sharp curves, where smooth and cycles differ."""
    tm = trimesh.creation.uv_sphere(radius=0.5, count=[24, 24])
    V, F, _ = validate(tm.vertices, tm.faces, "uv sphere")
    topo = Topology(V, F)
    lon = np.arctan2(V[:, 1], V[:, 0])
    pole = np.abs(V[:, 2]) > 0.5 - 1e-9
    a, b = topo.edges.T
    on_curve = np.zeros(len(topo.edges), bool)
    for phi in (0.0, 2 * np.pi / 3, -2 * np.pi / 3):
        on = pole | (np.abs(np.angle(np.exp(1j * (lon - phi)))) < 1e-6)
        on_curve |= on[a] & on[b]
    ring = np.isclose(V[:, 2], V[V[:, 2] > 1e-9, 2].min())  # the latitude ring just above z = 0
    on_curve |= ring[a] & ring[b]
    curves = curves_from_edges(topo.edges[on_curve])
    assert len(curves) == 9  # 3 half-meridians cut by the ring into 6 pieces, 3 ring arcs
    return V, F, Wireframe(classify_sharp(curves, topo)), topo


# --------------------------------------------------------------------------------------------
# exactness


@pytest.mark.parametrize("method", ["cycles", "smooth"])
def test_polyhedron_with_all_sharp_edges_is_exact(polyhedron, method):
    name, V, F, wf, topo = polyhedron
    r = reconstruct(V, F, wf, method, topo=topo)
    assert r.status == "ok" and r.method == method
    assert np.array_equal(r.F, F)
    assert hausdorff(V, F, r) < 1e-9, name
    # the faces of a polyhedron are its regions
    assert r.n_regions == {"cube": 6, "prism": 7, "l-block": 8}[name]


def test_every_mesh_edge_as_wireframe_reproduces_any_mesh():
    rng = np.random.default_rng(1)
    tm = trimesh.creation.icosphere(subdivisions=2)
    V, F, _ = validate(np.asarray(tm.vertices) * (1 + 0.2 * rng.random((len(tm.vertices), 1))), tm.faces)
    topo = Topology(V, F)
    wf = Wireframe(curves_from_edges(topo.edges))
    for method in ("cycles", "smooth"):
        r = reconstruct(V, F, wf, method, topo=topo)
        assert np.array_equal(r.V, V) and np.array_equal(r.F, F)
        assert hausdorff(V, F, r) < 1e-9


def test_deleting_a_polyhedron_curve_bends_a_region(polyhedron):
    # with all sharp edges the reconstruction is exact (above), so any curve missing must show
    name, V, F, wf, topo = polyhedron
    for i in range(len(wf.curves)):
        fewer = Wireframe([c for j, c in enumerate(wf.curves) if j != i])
        h = hausdorff(V, F, reconstruct(V, F, fewer, "cycles", topo=topo))
        assert h > 1e-3, f"{name}: dropping curve {i} should bend a region"


def sphere_grid(n_meridians, ring_z=()):
    """UV sphere (radius 0.5, 32 x 32) with ``n_meridians`` evenly spaced pole-to-pole meridians
    and the latitude rings nearest the heights ``ring_z``: nested wireframes on a curved surface,
    where no wireframe reconstructs exactly, so supersets and subsets really differ."""
    tm = trimesh.creation.uv_sphere(radius=0.5, count=[32, 32])
    V, F, _ = validate(tm.vertices, tm.faces, "uv sphere")
    topo = Topology(V, F)
    lon = np.arctan2(V[:, 1], V[:, 0])
    on = np.abs(V[:, 2]) > 0.5 - 1e-9  # the poles
    for phi in 2 * np.pi * np.arange(n_meridians) / n_meridians:
        on = on | (np.abs(np.angle(np.exp(1j * (lon - phi)))) < 1e-6)
    a, b = topo.edges.T
    on_edge = on[a] & on[b]
    heights = np.unique(V[:, 2])
    for z in ring_z:
        ring = V[:, 2] == heights[np.argmin(np.abs(heights - z))]
        on_edge |= ring[a] & ring[b]
    return V, F, Wireframe(classify_sharp(curves_from_edges(topo.edges[on_edge]), topo)), topo


@pytest.mark.parametrize("method", ["cycles", "smooth"])
def test_more_curves_on_a_sphere_reconstruct_closer(method):
    # each wireframe contains the one before; every step pins a new set of vertices and must cut the
    # Hausdorff by a fifth at least (measured: cycles 0.187, 0.135, 0.041, 0.012; smooth 0.090,
    # 0.026, 0.0047, 0.0015), which a reconstruction ignoring some pinned vertices would not
    hs = []
    for n_mer, rings in [(4, ()), (4, (0.0,)), (8, (0.0,)), (16, (0.0, 0.35, -0.35))]:
        V, F, wf, topo = sphere_grid(n_mer, rings)
        hs.append(hausdorff(V, F, reconstruct(V, F, wf, method, topo=topo)))
    assert all(h_sub > 1.2 * h_sup for h_sub, h_sup in zip(hs, hs[1:])), hs


def test_deleting_any_curve_on_a_sphere_raises_hausdorff():
    # 8 meridians and the equator: 24 curves, every one bounds two regions; without it they merge
    # into one that the fair surface spans less well (measured: +12 % to +226 %)
    V, F, wf, topo = sphere_grid(8, (0.0,))
    assert len(wf.curves) == 24
    h_full = hausdorff(V, F, reconstruct(V, F, wf, "cycles", topo=topo))
    assert h_full > 0.01  # a curved surface: not exact
    for i in range(len(wf.curves)):
        fewer = Wireframe([c for j, c in enumerate(wf.curves) if j != i])
        h = hausdorff(V, F, reconstruct(V, F, fewer, "cycles", topo=topo))
        assert h > 1.1 * h_full, f"curve {i}: {h} vs {h_full}"


def test_single_loop_on_closed_solid_is_na():
    """One face's boundary loop cannot describe a cube: the other five faces fold onto it."""
    V, F = box_mesh(2)
    wf, topo = sharp_wireframe(V, F)
    top = [c for c in wf.curves if np.allclose(V[c.vertices, 2], V[:, 2].max())]
    assert len(top) == 4
    r = reconstruct(V, F, Wireframe(top), "cycles", topo=topo)
    assert r.status == "na" and "collapses to zero volume" in r.reason and r.V is None


# --------------------------------------------------------------------------------------------
# the solver


def dense_fair(Fs, n, pinned, Xp):
    """Reference for fair(): Q = L D⁻¹ L formed densely, Q_ff X_f = -Q_fp X_p by LAPACK."""
    A = np.zeros((n, n))
    e = Fs[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    A[e[:, 0], e[:, 1]] = A[e[:, 1], e[:, 0]] = 1.0
    d = A.sum(axis=1)
    L = np.diag(d) - A
    Q = L @ np.diag(1.0 / d) @ L
    f = ~pinned
    X = np.empty((n, 3))
    X[pinned] = Xp
    X[f] = np.linalg.solve(Q[np.ix_(f, f)], -Q[np.ix_(f, pinned)] @ Xp)
    return X


def two_spheres():
    """Two disjoint icospheres (a block-diagonal system) with random positions to pin."""
    s = trimesh.creation.icosphere(3)
    V0, F0 = np.asarray(s.vertices), np.asarray(s.faces)
    return np.r_[V0, V0 + 3.0], np.r_[F0, F0 + len(V0)]


@pytest.mark.parametrize("frac", [0.03, 0.3])
def test_fair_matches_dense_reference_and_pins_exactly(frac):
    V, F = two_spheres()
    rng = np.random.default_rng(1)
    pinned = rng.random(len(V)) < frac
    pinned[[0, len(V) // 2]] = True  # a pin on each sphere: both blocks positive definite
    Xp = V[pinned] + rng.normal(scale=0.1, size=(int(pinned.sum()), 3))
    X = fair(F, len(V), pinned, Xp)
    ref = dense_fair(F, len(V), pinned, Xp)
    assert np.array_equal(X[pinned], Xp)  # pinned rows are copied, not solved
    assert np.abs(X - ref).max() <= 1e-10 * np.abs(ref).max()


def test_spd_solve_matches_lapack_and_handles_blocks():
    rng = np.random.default_rng(2)
    blocks = []
    for k in (40, 7, 1):  # block-diagonal, one 1×1 block
        M = sp.random(k, k, density=0.2, random_state=rng) + sp.eye(k)
        blocks.append(M @ M.T + sp.eye(k))
    Q = sp.block_diag(blocks, format="csr")
    B = rng.normal(size=(Q.shape[0], 3))
    X = spd_solve(Q, B)
    assert np.abs(X - np.linalg.solve(Q.toarray(), B)).max() <= 1e-12 * np.abs(X).max()
    assert np.array_equal(spd_solve(Q, B), X)  # deterministic from call to call


# --------------------------------------------------------------------------------------------
# no leak of interior geometry


@pytest.mark.parametrize("method", ["cycles", "smooth"])
@pytest.mark.parametrize("shape", ["cube", "sphere"])
def test_moving_non_wireframe_vertices_changes_nothing(method, shape):
    if shape == "cube":
        V, F = box_mesh(3)
        wf, _ = sharp_wireframe(V, F)
    else:
        V, F, wf, _ = sphere_with_meridians()
    r0 = reconstruct(V, F, wf, method)
    free = np.setdiff1d(np.arange(len(V)), wf.vertex_ids())
    assert len(free) > 0.5 * len(V)
    V2 = V.copy()
    V2[free] += np.random.default_rng(3).normal(scale=0.05, size=(len(free), 3))
    r1 = reconstruct(V2, F, wf, method)  # fresh Topology on the noisy mesh
    assert np.array_equal(r0.V, r1.V) and np.array_equal(r0.F, r1.F)


# --------------------------------------------------------------------------------------------
# the two methods


def test_cycles_regions_are_independent_smooth_couples_them():
    V, F, wf, topo = sphere_with_meridians()
    assert not any(c.sharp for c in wf.curves)
    labels = cut_regions(topo, wire_edge_ids(topo, wf.curves))
    assert labels.max() + 1 == 6  # 3 lunes, each cut by the ring
    # move the pinned vertices of region 0 that region 1 does not touch: region 1's free vertices
    # must not move under cycles (regions surfaced alone) and must move under smooth (one surface
    # across non-sharp curves, coupled through the Laplacian at the shared curve vertices)
    pinned = np.zeros(len(V), bool)
    pinned[wf.vertex_ids()] = True
    in_r = [np.unique(F[labels == k]) for k in range(labels.max() + 1)]
    only0 = np.setdiff1d(in_r[0], in_r[1])
    only0 = only0[pinned[only0]]
    free1 = in_r[1][~pinned[in_r[1]]]
    assert len(only0) and len(free1) and len(np.intersect1d(in_r[0], in_r[1]))
    W = V.copy()
    W[only0] *= 1.2
    Wf = Wireframe(wf.curves)
    rc0, rc1 = reconstruct(V, F, Wf, "cycles", topo=topo), reconstruct(W, F, Wf, "cycles")
    rs0, rs1 = reconstruct(V, F, Wf, "smooth", topo=topo), reconstruct(W, F, Wf, "smooth")
    assert np.array_equal(rc0.V[free1], rc1.V[free1])
    assert np.abs(rs0.V[free1] - rs1.V[free1]).max() > 1e-6
    # and the two methods give different surfaces here
    assert np.abs(rc0.V - rs0.V).max() > 1e-6
    # pinned vertices stay where they were in both
    for r in (rc0, rs0):
        assert np.array_equal(r.V[pinned], V[pinned])


def test_smooth_equals_cycles_when_every_curve_is_sharp():
    V, F = box_mesh(2)
    wf, topo = sharp_wireframe(V, F)
    assert all(c.sharp for c in wf.curves)
    a, b = reconstruct(V, F, wf, "cycles", topo=topo), reconstruct(V, F, wf, "smooth", topo=topo)
    assert np.array_equal(a.V, b.V)


def test_auto_follows_sharp_ratio():
    V, F, wf, topo = sphere_with_meridians()
    assert reconstruct(V, F, wf, "auto", topo=topo).method == "smooth"  # ratio 0
    Vb, Fb = box_mesh(1)
    wfb, tb = sharp_wireframe(Vb, Fb)
    assert reconstruct(Vb, Fb, wfb, topo=tb).method == "cycles"  # ratio 1
    c = [Curve([0, 1], sharp=s) for s in (True, False, False, False)]  # ratio 0.25
    assert choose_method(Wireframe(c)) == "smooth"
    assert choose_method(Wireframe(c), threshold=0.25) == "cycles"


@lru_cache(maxsize=1)
def _box_beside_a_square():
    """A closed box beside an open square (the top side of another box): boundary edges, two
    components."""
    V, F = box_mesh(3)
    g = trimesh.creation.box().subdivide()
    W = np.c_[np.asarray(g.vertices)[:, :2], np.zeros(len(g.vertices))] + 3.0
    Fg = np.asarray(g.faces)[np.asarray(g.face_normals)[:, 2] > 0.5]
    used, Fg = np.unique(Fg, return_inverse=True)
    return Topology(np.r_[V, W[used]], np.r_[F, Fg.reshape(-1, 3) + len(V)])


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 1.0))
def test_cut_regions_are_scipys_components_with_or_without_numba(seed, frac):
    """The regions of a cut: numba's union-find in an extraction, scipy's components elsewhere
    (a process without compiled kernels); the same labels, numbered alike, and every region a
    connected piece whose faces meet only across uncut edges."""
    import numba  # noqa: F401  (the kernel's path: loaded or compiled ahead)

    from swfg import jit

    topo = _box_beside_a_square()
    assert (topo.edge_faces[:, 1] < 0).any() and topo.face_components.max() == 1
    rng = np.random.default_rng(seed)
    cut = np.flatnonzero(rng.random(len(topo.edges)) < frac)
    fast = cut_regions(topo, cut)
    ready = jit.ready
    jit.ready = lambda: False  # hypothesis runs many examples per fixture: no monkeypatch here
    try:
        slow = cut_regions(topo, cut)
    finally:
        jit.ready = ready
    assert fast.dtype == slow.dtype == np.int64 and np.array_equal(fast, slow)
    ef = topo.edge_faces
    inner = ef[:, 1] >= 0
    uncut = inner.copy()
    uncut[cut] = False
    assert (fast[ef[uncut, 0]] == fast[ef[uncut, 1]]).all()  # uncut edges join their faces


def test_split_vertices_duplicates_only_along_cuts():
    F = np.array([[0, 1, 2], [1, 3, 2]])
    Fs, owner = split_vertices(F, np.array([0, 1]), 4)
    assert Fs[0].tolist() == [0, 1, 2]
    assert sorted(owner[Fs[1]].tolist()) == [1, 2, 3]
    assert set(Fs[1].tolist()) == {4, 5, 3}  # 1 and 2 copied, 3 keeps its id
    assert owner.tolist() == [0, 1, 2, 3, 1, 2]


# --------------------------------------------------------------------------------------------
# N.A. and bad input


def test_component_without_wireframe_is_na():
    V, F = box_mesh(2)
    V2, F2 = np.r_[V, V + [3.0, 0, 0]], np.r_[F, F + len(V)]
    wf, topo = sharp_wireframe(V, F)  # curves on the first box only
    r = reconstruct(V2, F2, wf)
    assert r.status == "na" and r.V is None and r.F is None
    assert "no wireframe vertex" in r.reason and "1 of 2" in r.reason


def test_empty_wireframe_is_na():
    V, F = box_mesh(1)
    r = reconstruct(V, F, Wireframe([]))
    assert r.status == "na" and r.reason == "empty wireframe" and r.V is None


def test_curve_off_mesh_edges_raises():
    V, F = box_mesh(1)
    topo = Topology(V, F)
    a, b = 0, int(np.setdiff1d(np.arange(len(V)), np.r_[topo.one_ring(0), 0])[0])
    with pytest.raises(ValueError, match="not joined by a mesh edge"):
        reconstruct(V, F, Wireframe([Curve([a, b])]))
    with pytest.raises(ValueError, match="out of range"):
        reconstruct(V, F, Wireframe([Curve([0, len(V)])]))
    # the error names the first bad curve and, off the edges, its first bad pair
    ok = Curve(topo.edges[0])
    with pytest.raises(ValueError, match=rf"curve 2: vertices {a}-{b} are not joined"):
        reconstruct(V, F, Wireframe([ok, Curve([5]), Curve([int(topo.one_ring(a)[0]), a, b])]))
    with pytest.raises(ValueError, match="curve 1: vertex ids out of range"):
        reconstruct(V, F, Wireframe([ok, Curve([0, len(V)]), Curve([-1, 0])]))
    with pytest.raises(ValueError, match="method"):
        reconstruct(V, F, Wireframe([Curve(topo.edges[0])]), method="coons")


@settings(max_examples=25, deadline=None)
@given(st.lists(st.booleans(), min_size=12, max_size=12), st.sampled_from(["cycles", "smooth"]))
@example([False] * 10 + [True, False], "cycles")  # one straight edge: the surface collapses onto it
def test_any_subset_of_cube_curves_gives_surface_through_its_curves_or_na(keep, method):
    V, F = box_mesh(2)
    wf, topo = sharp_wireframe(V, F)
    sub = Wireframe([c for c, k in zip(wf.curves, keep) if k])
    r = reconstruct(V, F, sub, method, topo=topo)
    if not sub.curves:
        assert r.status == "na"
        return
    ids = sub.vertex_ids()
    # every free vertex is an affine combination of pinned ones: coplanar pins flatten the closed
    # cube into their plane (zero volume), which is N.A.; pins spanning 3D give a solid
    P = V[ids] - V[ids].mean(axis=0)
    coplanar = np.linalg.matrix_rank(P, tol=1e-9) < 3
    if coplanar:
        assert r.status == "na" and "collapses to zero volume" in r.reason
        return
    assert r.status == "ok" and np.isfinite(r.V).all()
    assert np.array_equal(r.V[ids], V[ids])
