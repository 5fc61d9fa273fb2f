"""VSA (swfg.vsa): analytic shapes with known partitions, invariants of every operation, search."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from swfg import patches, vsa
from swfg.mesh import Topology
from shapes import (MESHES, assert_cube_sides, assert_valid, box_topology, cube_side, from_trimesh, grid_cube,
                    topology)

CUBES = {
    "box12": lambda: from_trimesh(trimesh.creation.box(), "box12"),
    "box_subdiv": lambda: box_topology(3),
    "jittered": lambda: grid_cube(6, 0.3, seed=1),
    "jittered_fine": lambda: grid_cube(14, 0.35, seed=2),
}


# --------------------------------------------------------------------------------------------
# acceptance: the cube, the cylinder


@pytest.mark.parametrize("mesh", sorted(CUBES))
@pytest.mark.parametrize("seeding,seed", [("hierarchical", 0), ("incremental", 0)]
                         + [("random", s) for s in range(5)])
def test_cube_six_faces_zero_error(mesh, seeding, seed):
    topo = CUBES[mesh]()
    params = vsa.VSAParams(seeding=seeding)
    labels, P, hist = vsa.vsa(topo, 6, params, seed=seed)
    assert_valid(topo, labels)
    assert_cube_sides(topo, labels)
    assert vsa.energy(topo, labels, P) < 1e-12
    assert hist[-1] < 1e-12
    # the whole SWFG partition keeps the six sides (nothing to merge, split or relabel)
    _, final = patches.patches(topo, 6, params, seed=seed)
    assert_cube_sides(topo, final)
    assert final.max() + 1 == 6
    assert np.allclose(np.abs(vsa.fit_proxies(topo, final)).max(axis=1), 1.0)


@pytest.mark.parametrize("seeding", vsa.SEEDINGS)
def test_cylinder_caps_split_from_side(seeding):
    topo = from_trimesh(trimesh.creation.cylinder(radius=0.5, height=1.0, sections=48), "cylinder")
    nz = topo.face_normals[:, 2]
    cap = np.where(nz > 0.99, 1, np.where(nz < -0.99, 2, 0))
    assert (cap == 0).any() and (cap == 1).any() and (cap == 2).any()
    for labels in (vsa.vsa(topo, 10, vsa.VSAParams(seeding=seeding))[0],
                   patches.patches(topo, 10, vsa.VSAParams(seeding=seeding))[1]):
        assert_valid(topo, labels)
        for c in (1, 2):
            lab = np.unique(labels[cap == c])
            assert len(lab) == 1  # each cap is one patch ...
            assert not np.isin(labels[cap != c], lab).any()  # ... holding nothing else


# --------------------------------------------------------------------------------------------
# labels


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(-5, 40), min_size=1, max_size=60), st.sampled_from([1, 10**9]))
def test_compact_numbers_labels_by_first_face(values, spread):
    """Against a dictionary walk: 0, 1, ... in order of first appearance, for dense values and
    for sparse ones (``spread``: values far apart take the sorting path)."""
    labels = np.array(values, dtype=np.int64) * spread
    first = {}
    for v in labels.tolist():
        first.setdefault(v, len(first))
    assert vsa.compact(labels).tolist() == [first[v] for v in labels.tolist()]


# --------------------------------------------------------------------------------------------
# invariants




def folded_strip(lengths, turns_deg, width=0.8):
    """A strip of planar quads (two triangles each) in the xz plane, extruded along y: quad i is
    ``lengths[i]`` long and turned by ``sum(turns_deg[:i+1])`` degrees from the x axis."""
    phi = np.radians(np.cumsum(turns_deg))
    P = np.r_[[[0.0, 0.0]], np.cumsum(np.c_[np.cos(phi), np.sin(phi)] * np.asarray(lengths)[:, None], axis=0)]
    n = len(P)
    V = np.r_[np.c_[P[:, 0], np.zeros(n), P[:, 1]], np.c_[P[:, 0], np.full(n, width), P[:, 1]]]
    F = [[i, i + 1, n + i + 1] for i in range(n - 1)] + [[i, n + i + 1, n + i] for i in range(n - 1)]
    return topology(V, np.array(F), "strip")


def brute_force_optimum(topo, k):
    """The least L2,1 energy over all k^m labelings (any, connected or not) and its labeling,
    with normals and areas from the vertices and each proxy the area-weighted mean normal."""
    V, F = topo.V, topo.F
    cr = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    A = 0.5 * np.linalg.norm(cr, axis=1)
    n = cr / (2 * A[:, None])
    L = np.array(list(itertools.product(range(k), repeat=len(F))))
    E = np.zeros(len(L))
    for r in range(k):
        B = (L == r).astype(float)
        S = B @ (A[:, None] * n)
        N = S / np.maximum(np.linalg.norm(S, axis=1, keepdims=True), 1e-300)
        E += (B * A * (2 - 2 * N @ n.T)).sum(axis=1)  # |n - N|^2 = 2 - 2 n.N for unit vectors
    order = np.argsort(E)
    return E[order[0]], L[order[0]], E[order[np.flatnonzero(~np.isclose(E[order], E[order[0]]))[0]]]


@pytest.mark.parametrize("theta_deg", [20.0, 90.0, 150.0])
def test_energy_of_a_fold_by_hand(theta_deg):
    # two rectangles of areas A1, A2 whose normals differ by theta, one proxy:
    # N = (A1 n1 + A2 n2)/s, s = |A1 n1 + A2 n2| = sqrt(A1^2 + A2^2 + 2 A1 A2 cos theta),
    # E = A1 |n1 - N|^2 + A2 |n2 - N|^2 = 2 (A1 + A2) - 2 s; two proxies: E = 0
    l1, l2, w = 0.7, 0.3, 0.8  # unequal areas: an unweighted mean normal would be off
    topo = folded_strip([l1, l2], [0.0, theta_deg], w)
    A1, A2, th = l1 * w, l2 * w, np.radians(theta_deg)
    s = np.sqrt(A1**2 + A2**2 + 2 * A1 * A2 * np.cos(th))
    one = np.zeros(len(topo.F), dtype=np.int64)
    assert vsa.energy(topo, one) == pytest.approx(2 * (A1 + A2) - 2 * s, rel=1e-12)
    # the proxy is tilted from n1 = +z towards n2 by atan2(A2 sin, A1 + A2 cos)
    tilt = np.arctan2(A2 * np.sin(th), A1 + A2 * np.cos(th))
    P = vsa.fit_proxies(topo, one)[0]
    assert np.arccos(np.clip(P @ [0, 0, 1], -1, 1)) == pytest.approx(tilt, rel=1e-12)
    labels, P2, hist = vsa.vsa(topo, 2)
    assert labels.tolist() == [0, 1, 0, 1]  # F lists the two quads' lower, then upper triangles
    assert vsa.energy(topo, labels, P2) < 1e-28 and hist[-1] < 1e-28


# A convex strip of 6 quads (12 triangles) with unequal lengths and turns: every labeling can be
# enumerated, and the best one (contiguous here, as the normals turn monotonically) is 25 % (k=2)
# and 4 % (k=3) below the next best, so another partition or a mis-fitted proxy shows.
STRIP = dict(lengths=[0.3, 0.5, 0.2, 0.6, 0.35, 0.45], turns_deg=[0, 35, 5, 25, 40, 15])


@pytest.mark.parametrize("k", [2, 3])
@pytest.mark.parametrize("seeding", ["hierarchical", "incremental"])
def test_vsa_reaches_the_exhaustive_optimum_on_a_strip(k, seeding):
    topo = folded_strip(**STRIP)
    e_best, l_best, e_next = brute_force_optimum(topo, k)
    assert e_next > 1.04 * e_best
    labels, P, hist = vsa.vsa(topo, k, vsa.VSAParams(seeding=seeding))
    assert np.array_equal(labels, vsa.compact(l_best))
    assert vsa.energy(topo, labels, P) == pytest.approx(e_best, rel=1e-9)
    assert hist[-1] == pytest.approx(e_best, rel=1e-9)


@pytest.mark.parametrize("cube", ["box_subdiv", "jittered"])
def test_lloyd_from_a_bad_start_finds_the_six_sides(cube):
    topo = {"box_subdiv": lambda: box_topology(3), "jittered": lambda: grid_cube(8, 0.3, seed=3)}[cube]()
    # start: six cones around the axes turned by 40 degrees, each straddling three or four sides
    R = Rotation.from_rotvec(np.radians(40) * np.array([1.0, 2.0, 3.0]) / np.sqrt(14)).as_matrix()
    c = topo.face_centroids - topo.face_centroids.mean(axis=0)
    labels = vsa.compact(np.argmax(c @ (np.r_[np.eye(3), -np.eye(3)] @ R.T).T, axis=1))
    assert_valid(topo, labels)
    assert len(np.unique(np.c_[labels, cube_side(topo)], axis=0)) > 15  # far from the sides
    P = vsa.fit_proxies(topo, labels)
    assert vsa.energy(topo, labels, P) > 0.5 * topo.face_areas.sum()
    out, P, _ = vsa.lloyd(topo, labels, P, max_iter=50, tol=0.0)
    assert_cube_sides(topo, out)
    assert vsa.energy(topo, out, P) < 1e-12


@pytest.mark.parametrize("mesh", sorted(MESHES))
def test_every_operation_keeps_patches_connected(mesh):
    topo = MESHES[mesh]()
    params = vsa.VSAParams(seeding="random")
    labels, P = vsa.seed_partition(topo, 8, params, seed=3)
    assert_valid(topo, labels)
    for _ in range(5):
        labels, P, _ = vsa.lloyd_step(topo, labels, P)
        assert_valid(topo, labels)
    labels, P = vsa.insert_proxies(topo, labels, P, 4)
    assert_valid(topo, labels)
    assert len(P) == 12
    labels, P, _ = vsa.teleport(topo, labels, P)
    assert_valid(topo, labels)
    labels, P = vsa.split(topo, labels, int(np.argmax(np.bincount(labels))))
    assert_valid(topo, labels)
    assert len(P) == 13
    a, b, _ = vsa.merge_costs(topo, labels)[0]
    labels, P = vsa.merge(topo, labels, int(a), int(b))
    assert_valid(topo, labels)
    assert len(P) == 12
    _, final = patches.patches(topo, 12, params, seed=3)
    assert_valid(topo, final)


def test_same_seed_same_labels():
    topo = MESHES["capsule"]()
    for seeding in vsa.SEEDINGS:
        p = vsa.VSAParams(seeding=seeding)
        a, b = vsa.vsa(topo, 9, p, seed=11), vsa.vsa(topo, 9, p, seed=11)
        assert np.array_equal(a[0], b[0])
        assert a[2] == b[2]
    r = [vsa.vsa(topo, 9, vsa.VSAParams(seeding="random", max_teleports=0, max_iter=1), seed=s)[0]
         for s in (1, 2)]
    assert not np.array_equal(r[0], r[1])  # the seed matters


def test_labels_ordered_by_first_face():
    topo = MESHES["icosphere"]()
    labels = patches.patches(topo, 10)[1]
    first = np.unique(labels, return_index=True)[1]
    assert np.all(np.diff(first) > 0)
    assert labels[0] == 0


def test_fit_proxies_is_area_weighted_mean_and_energy_formula():
    topo = MESHES["annulus"]()
    labels, P = vsa.seed_partition(topo, 7, vsa.VSAParams())
    w = topo.face_normals * topo.face_areas[:, None]
    for r in range(7):
        s = w[labels == r].sum(axis=0)
        assert np.allclose(P[r], s / np.linalg.norm(s))
        # E_R = 2 (A_R - |S_R|) for the fitted proxy
        e = vsa.region_energies(topo, labels, P)[r]
        assert e == pytest.approx(2 * (topo.face_areas[labels == r].sum() - np.linalg.norm(s)), abs=1e-12)


def test_one_proxy_on_closed_surface_is_a_unit_vector():
    topo = box_topology(1)
    P = vsa.fit_proxies(topo, np.zeros(len(topo.F), dtype=np.int64))
    assert np.linalg.norm(P[0]) == pytest.approx(1.0)


def test_several_components_each_get_a_proxy():
    a = trimesh.creation.box()
    b = trimesh.creation.box()
    b.apply_translation([3, 0, 0])
    topo = from_trimesh(trimesh.util.concatenate([a, b]), "two_boxes")
    labels, P, _ = vsa.vsa(topo, 12)
    assert_valid(topo, labels)
    assert vsa.energy(topo, labels, P) < 1e-12
    labels, _, _ = vsa.vsa(topo, 1)  # fewer proxies than components: one per component
    assert labels.max() + 1 == 2
    assert np.array_equal(labels, topo.face_components)


@pytest.mark.parametrize("mesh", ["cube", "two_boxes", "cylinder"])
def test_coarse_seeding_finds_the_known_partition(mesh):
    # a large-mesh cold start seeds on a decimated copy (thresholds lowered to these sizes);
    # Lloyd at full resolution must still reach the exact partition of each shape
    coarse = vsa.VSAParams(coarse_above=500, coarse_faces=150)
    if mesh == "cube":
        topo, k = grid_cube(14, 0.35, seed=2), 6  # 2,352 faces
    elif mesh == "two_boxes":
        a, b = box_topology(3), box_topology(3)
        topo = Topology(np.r_[a.V, b.V + [3, 0, 0]], np.r_[a.F, b.F + len(a.V)])
        k = 12
    else:
        topo = from_trimesh(trimesh.creation.cylinder(radius=0.5, height=1.0, sections=96).subdivide(), "cyl")
        k = 10
    start = vsa.coarse_start(topo, k, coarse)
    assert start is not None and start.shape == (len(topo.F),)  # seeded on the coarse copy
    if mesh == "cube":  # the carried-over partition is the six sides but near the cube's edges
        side = cube_side(topo)
        major = np.zeros(6, dtype=np.int64)
        for lab in np.unique(start):
            major[lab] = np.bincount(side[start == lab], minlength=6).argmax()
        c = np.abs(topo.face_centroids)
        off = major[start] != side
        assert off.mean() < 0.2
        # the nearest coarse face is on another side only within ~a coarse triangle of an edge
        second = np.sort(c, axis=1)[:, 1]  # the larger in-plane coordinate of a face on a side
        assert (1 - second[off]).max() < 0.5
    assert vsa.coarse_start(topo, k, vsa.VSAParams(coarse_above=None)) is None
    labels, P, _ = vsa.vsa(topo, k, coarse)
    assert_valid(topo, labels)
    assert labels.max() + 1 == k
    if mesh == "cube":
        assert_cube_sides(topo, labels)
    if mesh != "cylinder":
        assert vsa.energy(topo, labels, P) < 1e-12
    else:  # each cap is one patch holding nothing else
        nz = topo.face_normals[:, 2]
        for cap in (nz > 0.99, nz < -0.99):
            lab = np.unique(labels[cap])
            assert len(lab) == 1 and not np.isin(labels[~cap], lab).any()


def test_enforce_connectivity_splits_or_hands_over_fragments():
    topo = box_topology(3)
    side = cube_side(topo)
    # opposite sides share a label: a disconnected patch of two equal pieces -> two patches
    labels = np.where(side == 1, 0, side)
    out = vsa.enforce_connectivity(topo, labels)
    assert_valid(topo, out)
    assert_cube_sides(topo, out)
    # a stray face inside side 5 labelled as side 0: a small fragment, handed back to side 5
    inner = (side[topo.face_neighbors] == side[:, None]).all(axis=1)
    stray = np.flatnonzero(inner & (side == 5))[0]
    labels = side.copy()
    labels[stray] = 0
    out = vsa.enforce_connectivity(topo, labels)
    assert_valid(topo, out)
    assert_cube_sides(topo, out)


def test_warm_start_and_bad_input():
    topo = MESHES["icosphere"]()
    p8 = patches.patches(topo, 8)[1]
    warm = vsa.vsa(topo, 14, init_labels=p8)[0]
    assert_valid(topo, warm)
    assert warm.max() + 1 == 14
    fewer = vsa.vsa(topo, 4, init_labels=p8)[0]
    assert fewer.max() + 1 == 4
    with pytest.raises(ValueError, match="shape"):
        vsa.vsa(topo, 8, init_labels=np.zeros(3, dtype=int))
    with pytest.raises(ValueError, match="proxies"):
        vsa.vsa(topo, len(topo.F) + 1)
    with pytest.raises(ValueError, match="seeding"):
        vsa.VSAParams(seeding="nope")


@pytest.mark.shared
def test_real_cad_part(hexme_dir):
    from swfg.mesh import load_mesh, normalize

    V, F, _ = load_mesh(hexme_dir / "i01o_m1.step", 6000)
    topo = Topology(normalize(V)[0], F)
    _, final = patches.patches(topo, 20, params=patches.PatchParams(relabel=False, separation_factor=None))
    assert_valid(topo, final)
    assert patches.normal_variance(topo, final).max() <= 0.03
    assert_valid(topo, patches.smooth_boundaries(topo, final))


# --------------------------------------------------------------------------------------------
# ties: last-bit noise of the coordinates must not decide the partition (issue 11.5)


def _boundary_edges(topo, labels):
    ef = topo.edge_faces
    inner = ef[:, 1] >= 0
    return set(np.flatnonzero(inner & (labels[ef[:, 0]] != labels[np.maximum(ef[:, 1], 0)])).tolist())


@pytest.mark.parametrize("name,tm", [
    ("box", lambda: trimesh.creation.box().subdivide().subdivide().subdivide()),  # 6 sides of equal faces
    ("gear_like", lambda: trimesh.creation.annulus(r_min=0.5, r_max=1.0, height=0.3, sections=24)
     .subdivide().subdivide()),  # 24-fold symmetric: equal region energies
    ("cylinder", lambda: trimesh.creation.cylinder(radius=1.0, height=0.5, sections=96)),
])
@pytest.mark.parametrize("k", [12, 24])
def test_partition_is_stable_under_last_bit_noise(name, tm, k):
    # before the tie quanta (vsa.quantum) 1-ulp noise kept 59-97 % of these boundaries
    from swfg.mesh import normalize, validate

    m = tm()
    V, F, _ = validate(np.asarray(m.vertices), np.asarray(m.faces), name)
    V = normalize(V)[0]
    t0 = Topology(V, F)
    ref = _boundary_edges(t0, vsa.vsa(t0, k)[0])
    for seed in range(3):
        W = V * (1 + 2e-16 * np.random.default_rng(seed).standard_normal(V.shape))  # about 1 ulp
        t1 = Topology(W, F)
        got = _boundary_edges(t1, vsa.vsa(t1, k)[0])
        assert len(ref & got) >= 0.99 * max(len(ref), len(got)), seed


def test_quantum_scales_with_the_mesh():
    t = box_topology(2)
    qf, qe = vsa.quantum(t)
    t2 = Topology(t.V * 1e3, t.F)
    assert vsa.quantum(t2) == pytest.approx((qf * 1e6, qe * 1e6), rel=1e-12)
    assert qf == pytest.approx(vsa.TIE_RESOLUTION * t.face_areas.mean())


@pytest.mark.parametrize("mesh", ["jittered_fine", "box_subdiv"])
def test_flood_does_not_depend_on_the_face_layout(mesh):
    """The flood runs on a Z-ordered copy of the faces (memory locality at 1M faces); a face's
    label must not depend on that order: the kernel on the faces in their own order, and the
    region sums and errors against numpy's bincount / einsum."""
    topo = CUBES[mesh]()
    labels, P, _ = vsa.vsa(topo, 6, vsa.VSAParams(seeding="random"), seed=3)
    seeds = vsa._best_faces(labels, topo.face_normals, topo.face_areas, P, vsa.quantum(topo)[0])
    zorder = vsa.flood(topo, seeds, P)
    own = Topology(topo.V, topo.F)
    m = len(topo.F)
    nb = topo.face_neighbors
    own.__dict__["_flood_layout"] = vsa._Layout(np.arange(m), np.arange(m),
                                                np.column_stack([topo.face_normals, topo.face_areas]),
                                                nb.astype(np.int32))
    assert np.array_equal(vsa.flood(own, seeds, P), zorder)
    assert not np.array_equal(vsa.flood_layout(topo).order, np.arange(m))  # the layout did reorder
    w = topo.face_normals * topo.face_areas[:, None]
    S, A = vsa.region_sums(topo, zorder, 6)
    assert np.array_equal(S, np.stack([np.bincount(zorder, weights=w[:, c], minlength=6) for c in range(3)], 1))
    assert np.array_equal(A, np.bincount(zorder, weights=topo.face_areas, minlength=6))
    d = topo.face_normals - P[zorder]
    assert np.allclose(vsa.face_errors(topo, zorder, P), topo.face_areas * (d * d).sum(axis=1), rtol=1e-15, atol=0)
