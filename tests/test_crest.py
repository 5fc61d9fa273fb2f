"""Crest lines (ridges/valleys) and their strength filters on shapes with known crests."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from swfg.cad import gmsh_session, mesh_current_model
from swfg.crest import beta, crest_lines, filter_beta, filter_ohtake
from swfg.curvature import curvature, rms_curvature
from swfg.mesh import Topology
from shapes import topology

FILLET = 0.1  # unit box, fillet radius




def rounded_cube(n_triangles=20000):
    with gmsh_session() as g:
        g.model.occ.addBox(0, 0, 0, 1, 1, 1)
        g.model.occ.synchronize()
        g.model.occ.fillet([1], [c for _, c in g.model.getEntities(1)], [FILLET])
        g.model.occ.synchronize()
        cm = mesh_current_model(g, n_triangles)
    return cm.V, cm.F


@pytest.fixture(scope="module")
def rcube():
    topo = topology(*rounded_cube())
    return topo, curvature(topo)


@pytest.fixture(scope="module")
def ellipsoid():
    s = trimesh.creation.icosphere(5)
    topo = topology(s.vertices * [1.0, 0.7, 0.45], s.faces)
    return topo, curvature(topo)


def _assert_valid_paths(topo, lines):
    for ln in lines:
        v = ln.vertices
        assert len(v) >= 1
        if len(v) >= 2:
            assert (topo.edge_ids(np.stack([v[:-1], v[1:]], 1)) >= 0).all()
        body = v[:-1] if ln.closed else v
        assert len(np.unique(body)) == len(body)
        assert len(ln.point_vertices) == len(ln.points)
        assert ln.length == pytest.approx(np.linalg.norm(np.diff(ln.points, axis=0), axis=1).sum())


def test_ellipsoid_crests_on_symmetry_planes(ellipsoid):
    topo, c = ellipsoid
    lines = crest_lines(topo, c)
    _assert_valid_paths(topo, lines)
    kept = filter_ohtake(lines, 1.0)
    assert kept
    # every kept crest point lies on one of the three symmetry planes
    for ln in kept:
        assert np.abs(ln.points).min(axis=1).max() < 0.01
    # the ellipse through the two largest axes (most curved across) is one whole ridge loop
    a, b = 1.0, 0.7
    perimeter = np.pi * (3 * (a + b) - np.sqrt((3 * a + b) * (a + 3 * b)))  # Ramanujan
    on_z0 = [ln for ln in kept if np.abs(ln.points[:, 2]).max() < 0.01]
    assert sum(ln.length for ln in on_z0) > 0.95 * perimeter
    # convex everywhere: no valleys
    assert not [ln for ln in lines if ln.kind == "valley"]


def _fillet_of(P, tol):
    """Index 0..11 of the fillet (axis, corner) each point lies on, -1 elsewhere (flat faces)."""
    near0, near1 = P < FILLET + tol, P > 1 - FILLET - tol
    out = np.full(len(P), -1)
    k = 0
    for axis in range(3):
        o = [i for i in range(3) if i != axis]
        for s0 in (near0, near1):
            for s1 in (near0, near1):
                on = s0[:, o[0]] & s1[:, o[1]]
                out[on & (out < 0)] = k
                k += 1
    return out


def test_rounded_cube_crests_follow_the_12_fillets(rcube):
    topo, c = rcube
    lines = crest_lines(topo, c)
    _assert_valid_paths(topo, lines)
    kept = filter_ohtake(lines, 1.0)
    assert all(ln.kind == "ridge" for ln in kept)
    P = np.concatenate([ln.points for ln in kept])
    h = topo.edge_lengths.mean()
    fid = _fillet_of(P, 2 * h)
    assert (fid >= 0).mean() > 0.99  # (almost) nothing on the flat faces
    for k in range(12):
        axis = k // 4
        t = P[fid == k, axis]
        # the straight part of the fillet, in bins of 2 edge lengths, is mostly covered
        bins = np.arange(FILLET, 1 - FILLET + 1e-9, 2 * h)
        covered = np.histogram(t, bins)[0] > 0
        assert covered.mean() > 0.8, f"fillet {k}: {covered.mean():.2f} covered"


def test_valleys_are_ridges_of_the_flipped_surface(rcube):
    topo, c = rcube
    flipped = Topology(topo.V, topo.F[:, ::-1])
    lines_f = crest_lines(flipped, curvature(flipped))
    ridges = [ln for ln in crest_lines(topo, c) if ln.kind == "ridge"]
    valleys = [ln for ln in lines_f if ln.kind == "valley"]
    assert not [ln for ln in lines_f if ln.kind == "ridge" and ln.strength > 1.0]
    assert abs(len(valleys) - len(ridges)) <= 0.05 * len(ridges)
    assert sum(v.length for v in valleys) == pytest.approx(sum(r.length for r in ridges), rel=0.05)


def test_sphere_has_no_crest_after_filtering():
    s = trimesh.creation.icosphere(5, radius=0.3)
    topo = topology(s.vertices, s.faces)
    c = curvature(topo)
    lines = crest_lines(topo, c)
    assert lines  # umbilic everywhere: e_max is noise and crosses zero ...
    assert filter_ohtake(lines, 1.0) == []  # ... but only in weak fragments


def test_face_restriction(rcube):
    topo, c = rcube
    half = topo.face_centroids[:, 0] < 0.5
    lines = crest_lines(topo, c, faces=np.flatnonzero(half))
    assert lines
    h = topo.edge_lengths.max()
    for ln in lines:
        assert ln.points[:, 0].max() < 0.5 + h
    same = crest_lines(topo, c, faces=half)
    assert len(same) == len(lines)
    assert crest_lines(topo, c, faces=np.zeros(len(topo.F), bool)) == []


def test_filters(ellipsoid):
    topo, c = ellipsoid
    lines = crest_lines(topo, c)
    b = beta(c)
    assert b == pytest.approx(rms_curvature(c).mean())
    assert beta(c, [0, 1, 2]) == pytest.approx(rms_curvature(c)[:3].mean())
    assert len(filter_beta(lines, 0.0)) == len(lines)
    assert filter_beta(lines, 1e9) == []
    kept = filter_beta(lines, b, 0.05)
    assert all(ln.rms_integral >= b * 0.05 for ln in kept)
    assert len(filter_ohtake(lines, 0.0)) == len(lines)
    for bad in (-1.0, np.nan, np.inf):
        with pytest.raises(ValueError):
            filter_ohtake(lines, bad)
        with pytest.raises(ValueError):
            filter_beta(lines, bad)
    with pytest.raises(ValueError):
        filter_beta(lines, 1.0, l_ref=-0.1)


def test_bad_arguments(ellipsoid):
    topo, c = ellipsoid
    with pytest.raises(ValueError, match="kinds"):
        crest_lines(topo, c, kinds=("ridge", "crest"))
    with pytest.raises(ValueError, match="face mask"):
        crest_lines(topo, c, faces=np.ones(3, bool))
    with pytest.raises(ValueError, match="out of range"):
        crest_lines(topo, c, faces=[len(topo.F)])
    assert [ln.kind for ln in crest_lines(topo, c, kinds="valley")] == []


_ELL = trimesh.creation.icosphere(4)


@settings(max_examples=5, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.05, 20.0))
def test_crest_counts_stable_under_rotation_and_scale(seed, scale):
    V, F = _ELL.vertices * [1.0, 0.7, 0.45], _ELL.faces
    R = Rotation.random(random_state=seed).as_matrix()

    def kept(V):
        topo = topology(V, F)
        return filter_ohtake(crest_lines(topo, curvature(topo)), 1.0)

    a, b = kept(V), kept(scale * V @ R.T)
    # the same crests up to where a loop is cut (one closed line or two halves)
    assert abs(len(a) - len(b)) <= 1
    # ∫|k| ds is scale-free
    assert sum(x.strength for x in b) == pytest.approx(sum(x.strength for x in a), rel=0.05)


def test_labels_equal_one_call_per_patch(rcube):
    topo, c = rcube
    # four "patches" by octant-ish cuts through the fillets
    cen = topo.face_centroids
    labels = (cen[:, 0] < 0.45).astype(int) + 2 * (cen[:, 1] < 0.55)
    together = crest_lines(topo, c, labels=labels)
    apart = [ln for k in range(4) for ln in crest_lines(topo, c, faces=labels == k)]
    assert len(together) == len(apart) > len(crest_lines(topo, c))
    key = lambda lines: sorted((ln.kind, round(ln.length, 9), len(ln.points)) for ln in lines)  # noqa: E731
    assert key(together) == key(apart)
    with pytest.raises(ValueError, match="labels"):
        crest_lines(topo, c, labels=labels[:-1])


def test_simple_path():
    from swfg.crest import _simple_path

    assert _simple_path([1, 1, 2, 3, 2, 4], False).tolist() == [1, 2, 4]
    assert _simple_path([5, 6, 7, 5, 5], True).tolist() == [5, 6, 7, 5]
    assert _simple_path([5, 6, 7, 8, 5], True).tolist() == [5, 6, 7, 8, 5]
    assert _simple_path([5, 6, 5], True).tolist() == [5, 6]


def test_union_of_patch_interiors_equals_one_pass_per_patch(rcube):
    # README / swfg.pipeline.features: crest lines of every patch interior (faces with no edge on a
    # patch boundary) come from one call over their union. Check against one call per interior.
    from swfg.merge import patch_boundary_mask

    topo, c = rcube
    cen = topo.face_centroids
    labels = (cen[:, 0] < 0.45).astype(int) + 2 * (cen[:, 1] < 0.55) + 4 * (cen[:, 2] < 0.3)
    strip = patch_boundary_mask(topo, labels)[topo.face_edges].any(axis=1)
    union = crest_lines(topo, c, faces=~strip)
    apart = [ln for k in range(8) for ln in crest_lines(topo, c, faces=(labels == k) & ~strip)]

    def key(lines):  # a line as its kind and its set of points, whatever its direction or start
        return sorted((ln.kind, tuple(sorted(map(tuple, np.round(ln.points, 12))))) for ln in lines)

    assert len(union) == len(apart) > len(crest_lines(topo, c, faces=~strip & (labels == 0)))
    assert key(union) == key(apart)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.lists(st.integers(0, 12), min_size=2, max_size=14), st.booleans()), min_size=1,
                max_size=8))
def test_simple_paths_of_many_chains_are_each_chains_simple_path(chains):
    from swfg.crest import _simple_path, _simple_paths

    chains = [(v + [v[0]] if closed else v, closed) for v, closed in chains]  # closed: ends equal
    lens = np.array([len(v) for v, _ in chains])
    got = _simple_paths(np.concatenate([v for v, _ in chains]), np.r_[0, np.cumsum(lens)[:-1]], lens,
                        [c for _, c in chains])
    for (v, closed), path in zip(chains, got):
        ref = _simple_path(np.array(v), closed)
        assert path.dtype == np.int64 and path.tolist() == ref.tolist()
