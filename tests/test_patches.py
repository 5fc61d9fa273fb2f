"""SWFG post-processing (swfg.patches): coplanar merge, alpha separation (Eq. 1-2), boundary
relabelling (Eq. 3), Alg. 1 smoothing."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from swfg import patches, vsa
from swfg.mesh import Topology, validate
from shapes import MESHES, assert_cube_sides, assert_valid, cube_side, from_trimesh, grid_cube
from shapes import box_topology as box


def plane(n=12, fold_deg=0.0, seed=0):
    """Unit square grid (random diagonals); with ``fold_deg`` the half x > 0.5 is tilted about the
    line x = 0.5 by that angle (a roof)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, n + 1)
    u, v = np.meshgrid(t, t, indexing="ij")
    x, y = u.ravel(), v.ravel()
    a = np.radians(fold_deg)
    z = np.where(x > 0.5, (x - 0.5) * np.sin(a), 0.0)
    x = np.where(x > 0.5, 0.5 + (x - 0.5) * np.cos(a), x)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    p, q, r, s = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    flip = rng.random(len(p)) < 0.5
    F = np.vstack([np.where(flip[:, None], np.c_[p, q, s], np.c_[p, q, r]),
                   np.where(flip[:, None], np.c_[q, r, s], np.c_[p, r, s])])
    V, F, _ = validate(np.c_[x, y, z], F, "plane")
    return Topology(V, F)


def sawtooth_faces(topo, labels) -> np.ndarray:
    """Faces with two or more edges against one single other patch (what Alg. 1 removes)."""
    nb = topo.face_neighbors
    nl = np.where(nb >= 0, labels[np.maximum(nb, 0)], -1)
    other = (nl >= 0) & (nl != labels[:, None])
    pair = lambda i, j: other[:, i] & (nl[:, i] == nl[:, j])  # noqa: E731
    return np.flatnonzero(pair(0, 1) | pair(0, 2) | pair(1, 2))


# --------------------------------------------------------------------------------------------
# (a) merge


def test_merge_joins_coplanar_patches_split_on_purpose():
    topo = box(3)
    side = cube_side(topo)
    labels = side.copy()
    labels[(side == 5) & (topo.face_centroids[:, 0] > 0)] = 6  # split the top in two
    assert_valid(topo, vsa.compact(labels))
    out = patches.merge_coplanar(topo, labels, 10.0)
    assert_valid(topo, out)
    assert_cube_sides(topo, out)
    # the whole post-processing does the same, and keeps the sides
    assert_cube_sides(topo, patches.postprocess(topo, labels))


@pytest.mark.parametrize("fold,threshold,merged", [(5.0, 10.0, True), (5.0, 3.0, False), (0.0, 10.0, True)])
def test_merge_angle_threshold(fold, threshold, merged):
    topo = plane(12, fold)
    labels = (topo.face_centroids[:, 0] > 0.5).astype(np.int64)
    out = patches.merge_coplanar(topo, labels, threshold)
    assert (out.max() + 1 == 1) == merged


def test_merge_is_repeated_until_no_pair_is_below_threshold():
    # eight strips of a 2°-per-strip fan would not merge pairwise only once
    topo = plane(16)
    labels = np.minimum((topo.face_centroids[:, 0] * 8).astype(np.int64), 7)
    assert patches.merge_coplanar(topo, labels).max() == 0


# --------------------------------------------------------------------------------------------
# (b) separation


def test_alpha_is_eq_1_2():
    topo = MESHES["icosphere"]()
    labels, _ = vsa.seed_partition(topo, 5, vsa.VSAParams())
    alpha = patches.normal_variance(topo, labels)
    for r in range(5):
        q = topo.face_normals[labels == r]
        qbar = q.mean(axis=0)  # Eq. 2
        assert alpha[r] == pytest.approx(np.mean(np.sum((q - qbar) ** 2, axis=1)))  # Eq. 1
    # a part of the mesh (a split's two halves): the same definition on those faces
    part = np.flatnonzero(labels == 0)
    half = (topo.face_centroids[part, 0] > np.median(topo.face_centroids[part, 0])).astype(np.int64)
    a2 = patches.normal_variance(topo, half, part)
    for h in range(2):
        q = topo.face_normals[part[half == h]]
        assert a2[h] == pytest.approx(np.mean(np.sum((q - q.mean(axis=0)) ** 2, axis=1)))


@pytest.mark.parametrize("mesh", ["icosphere", "capsule", "annulus"])
@pytest.mark.parametrize("alpha", [0.01, 0.03, 0.05])
def test_separation_brings_every_patch_under_alpha(mesh, alpha):
    topo = MESHES[mesh]()
    labels, _, _ = vsa.vsa(topo, 3)
    assert patches.normal_variance(topo, labels).max() > alpha  # something to do
    out = patches.separate(topo, labels, alpha)
    assert_valid(topo, out)
    assert patches.normal_variance(topo, out).max() <= alpha
    # only split, never merged: every new patch lies inside one old patch
    assert len(np.unique(np.c_[out, labels], axis=0)) == out.max() + 1


def _worst_first_reference(topo, labels, alpha, max_patches):
    # the bounded separation as it was written before its numba kernel: heapq and split_faces
    import heapq

    labels = vsa.compact(labels)
    a = patches.normal_variance(topo, labels)
    area = np.bincount(labels, weights=topo.face_areas, minlength=len(a))
    heap = [(-area[r] * a[r], int(r)) for r in np.flatnonzero(a > alpha)]
    heapq.heapify(heap)
    k = int(labels.max()) + 1
    order = np.argsort(labels, kind="stable")
    members = dict(enumerate(np.split(order, np.cumsum(np.bincount(labels, minlength=k))[:-1])))
    while heap and k < max_patches:
        _, r = heapq.heappop(heap)
        faces = members[r]
        if len(faces) < 2:
            continue
        second = vsa.split_faces(topo, faces, r, 10)
        labels[faces[second]] = k
        members[r], members[k] = faces[~second], faces[second]
        half = second.astype(np.int64)
        ah = patches.normal_variance(topo, half, faces)
        areas = np.bincount(half, weights=topo.face_areas[faces], minlength=2)
        for h, label in enumerate((r, k)):
            if ah[h] > alpha:
                heapq.heappush(heap, (-areas[h] * ah[h], label))
        k += 1
    return vsa.compact(labels)


@pytest.mark.parametrize("mesh", ["icosphere", "capsule", "annulus", "cube"])
@pytest.mark.parametrize("k, cap", [(3, 12), (5, 40), (8, 1000)])
def test_bounded_separation_kernel_splits_as_the_python_loop(mesh, k, cap):
    """The numba kernel against the heapq loop it replaced: the same patches, label for label,
    from splits in the same order (the cube's equal sides tie in the heap: the lower label first)."""
    topo = grid_cube(6) if mesh == "cube" else MESHES[mesh]()
    labels, _, _ = vsa.vsa(topo, k)
    for alpha in (0.003, 0.01, 0.03):
        got = patches.separate(topo, labels, alpha, max_patches=cap)
        assert np.array_equal(got, _worst_first_reference(topo, labels.copy(), alpha, cap))


@pytest.mark.parametrize("cap", [4, 6, 9])
def test_bounded_separation_splits_worst_first_up_to_the_cap(cap):
    topo = MESHES["icosphere"]()
    labels, _, _ = vsa.vsa(topo, 3)
    out = patches.separate(topo, labels, 0.01, max_patches=cap)
    assert_valid(topo, out)
    assert out.max() + 1 == cap  # the sphere has more to split than any of these caps allow
    assert len(np.unique(np.c_[out, labels], axis=0)) == out.max() + 1
    # the first split goes to the patch with the largest area-weighted excess
    a = patches.normal_variance(topo, labels)
    area = np.bincount(labels, weights=topo.face_areas)
    worst = int(np.argmax(area * np.where(a > 0.01, a, 0)))
    assert len(np.unique(out[labels == worst])) >= 2


def test_separation_factor_bounds_partition():
    topo = MESHES["icosphere"]()
    free = patches.patches(topo, 4, params=patches.PatchParams(alpha=0.01, separation_factor=None))[1]
    capped = patches.patches(topo, 4, params=patches.PatchParams(alpha=0.01, separation_factor=1.5))[1]
    assert free.max() + 1 > 6 and capped.max() + 1 <= 6


# --------------------------------------------------------------------------------------------
# (c) boundary relabelling


def test_relabel_returns_misassigned_boundary_triangles():
    topo = grid_cube(10, 0.3, seed=4)
    side = cube_side(topo)
    nl = side[topo.face_neighbors]
    n_other = (nl != side[:, None]).sum(axis=1)
    # triangles touching a cube edge by one edge, given to the patch across it; far apart
    cand = np.flatnonzero(n_other == 1)[::7]
    used = np.zeros(len(topo.V), dtype=bool)
    labels = side.copy()
    moved = []
    for f in cand:
        if not used[topo.F[f]].any():
            used[topo.F[topo.vertex_faces.tocsr()[topo.F[f]].indices]] = True  # keep them apart
            labels[f] = nl[f][nl[f] != side[f]][0]
            moved.append(f)
    assert len(moved) >= 5
    assert vsa.is_connected(topo, labels)
    out = patches.relabel_boundaries(topo, labels)
    assert_valid(topo, out)
    assert_cube_sides(topo, out)


@pytest.mark.parametrize("mesh", sorted(MESHES))
def test_relabel_keeps_patches_connected_and_lowers_eq3(mesh):
    topo = MESHES[mesh]()
    labels, _, _ = vsa.vsa(topo, 10, vsa.VSAParams(seeding="random", max_iter=2), seed=2)
    P = vsa.fit_proxies(topo, labels)
    out = patches.relabel_boundaries(topo, labels)
    assert_valid(topo, out)
    assert out.max() == labels.max()  # no patch emptied
    nbar = topo.vertex_normals[topo.F].mean(axis=1)

    # the relabelling reshapes patches, so map each new patch to the old one it overlaps most
    k = labels.max() + 1
    overlap = np.zeros((k, k), dtype=np.int64)
    np.add.at(overlap, (out, labels), 1)
    old_id = np.argmax(overlap, axis=1)
    assert len(np.unique(old_id)) == k

    def eq3(lab):  # Eq. 3 with vertex normals, against the proxies the relabelling used
        return np.sum(topo.face_areas * (2 - 2 * np.einsum("ij,ij->i", nbar, P[lab])))

    assert eq3(old_id[out]) <= eq3(labels) + 1e-12


# --------------------------------------------------------------------------------------------
# Alg. 1 smoothing


@pytest.mark.parametrize("mesh", sorted(MESHES))
def test_smoothing_leaves_no_sawtooth(mesh):
    topo = MESHES[mesh]()
    labels, _, _ = vsa.vsa(topo, 12, vsa.VSAParams(seeding="random", max_iter=3), seed=1)
    out = patches.smooth_boundaries(topo, labels)
    assert_valid(topo, out)
    assert len(sawtooth_faces(topo, out)) == 0


def test_smoothing_on_a_jagged_boundary():
    topo = plane(30, seed=3)
    c = topo.face_centroids
    rng = np.random.default_rng(0)
    labels = (c[:, 0] + 0.08 * rng.standard_normal(len(c)) > 0.5).astype(np.int64)
    labels = vsa.enforce_connectivity(topo, labels)
    before = len(sawtooth_faces(topo, labels))
    assert before > 10
    out = patches.smooth_boundaries(topo, labels)
    assert_valid(topo, out)
    assert len(sawtooth_faces(topo, out)) == 0
    assert out.max() + 1 == labels.max() + 1 == 2
    # smoothing moves only faces next to the boundary: far from x = 0.5 nothing changes
    far = np.abs(c[:, 0] - 0.5) > 0.4
    assert np.array_equal(out[far], labels[far])


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 12), st.sampled_from([0, 1]))
def test_random_labels_connectivity_and_smoothing(seed, k, mesh):
    topo = _SMALL[mesh]  # closed and open
    rng = np.random.default_rng(seed)
    labels = rng.integers(0, k, len(topo.F))
    fixed = vsa.enforce_connectivity(topo, labels)
    assert_valid(topo, fixed)
    out = patches.smooth_boundaries(topo, fixed)
    assert_valid(topo, out)
    assert len(sawtooth_faces(topo, out)) == 0
    rel = patches.relabel_boundaries(topo, fixed)
    assert_valid(topo, rel)


_SMALL = [from_trimesh(trimesh.creation.icosphere(subdivisions=2), "icosphere2"), plane(14, seed=7)]


def test_patches_then_smoothing():
    topo = MESHES["capsule"]()
    labels = patches.smooth_boundaries(topo, patches.patches(topo, 10)[1])
    assert_valid(topo, labels)
    assert len(sawtooth_faces(topo, labels)) == 0
