"""The dihedral-angle and crest-line baselines."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from baselines import crest, dihedral
from swfg import methods
from swfg import wireframe as wfm
from swfg.cad import gmsh_session, mesh_current_model
from swfg.mesh import Topology, load_mesh, normalize, validate
from shapes import gmsh_cylinder

FILLET = 0.1  # rounded cube: unit box, fillet radius


def _run(module, V, F, params=None, topo=None):
    """A baseline as the harness and the CLI run it (swfg.methods.run: sharp flags, stats)."""
    return methods.run(f"{module.__name__}:extract", V, F, params, topo=topo).wireframe


def _norm(V, F):
    V, F, _ = validate(V, F)
    return normalize(V)[0], F


@pytest.fixture(scope="module")
def cube():
    with gmsh_session() as g:
        g.model.occ.addBox(0, 0, 0, 1, 1, 1)
        g.model.occ.synchronize()
        cm = mesh_current_model(g, 20000)
    return _norm(cm.V, cm.F)


@pytest.fixture(scope="module")
def rcube():
    with gmsh_session() as g:
        g.model.occ.addBox(0, 0, 0, 1, 1, 1)
        g.model.occ.synchronize()
        g.model.occ.fillet([1], [c for _, c in g.model.getEntities(1)], [FILLET])
        g.model.occ.synchronize()
        cm = mesh_current_model(g, 20000)
    return _norm(cm.V, cm.F)


@pytest.fixture(scope="module")
def cylinder():
    """gmsh cylinder, radius 1, height 3: normalised by the diagonal sqrt(17)."""
    return _norm(*gmsh_cylinder())


@pytest.fixture(scope="module")
def ellipsoid():
    """Ellipsoid with semi-axes 1, 0.7, 0.45 (icosphere(5) scaled), normalised."""
    s = trimesh.creation.icosphere(5)
    return _norm(s.vertices * [1.0, 0.7, 0.45], s.faces)


@pytest.fixture(scope="module")
def sphere():
    s = trimesh.creation.icosphere(5)
    return _norm(s.vertices, s.faces)


def assert_valid_wireframe(wf, V, F):
    """Curves are simple mesh-edge paths that meet only at their endpoints."""
    topo = Topology(V, F)
    interior_use = {}
    ends = set()
    for i, c in enumerate(wf.curves):
        v = c.vertices
        assert len(v) >= 2
        assert (topo.edge_ids(c.edges) >= 0).all(), "curve leaves the mesh edges"
        body = v[:-1] if c.closed else v
        assert len(np.unique(body)) == len(body), "curve repeats a vertex"
        inner = v[1:-1]
        for u in inner.tolist():
            assert u not in interior_use, f"curves {interior_use.get(u)} and {i} share interior vertex {u}"
            interior_use[u] = i
        ends.update([int(v[0]), int(v[-1])])
    assert not ends & set(interior_use), "a curve ends in another curve's interior"


def test_dihedral_cube(cube):
    V, F = cube
    wf = _run(dihedral, V, F)
    assert wf.method == "dihedral"
    assert len(wf.curves) == 12
    assert all(c.sharp for c in wf.curves)
    assert wf.stats["n_junctions"] == 8 and wf.stats["n_open_endpoints"] == 0
    side = 1 / np.sqrt(3)
    for c in wf.curves:
        P = V[c.vertices]
        assert np.linalg.norm(P[-1] - P[0]) == pytest.approx(side, rel=1e-6)
        assert np.linalg.norm(np.diff(P, axis=0), axis=1).sum() == pytest.approx(side, rel=1e-6)
    assert wf.stats["total_length"] == pytest.approx(12 * side, rel=1e-9)
    assert_valid_wireframe(wf, V, F)
    assert wf.params["angle_deg"] == 30.0 and wf.timing["total_s"] > 0
    assert wf.stats["sharp_ratio"] == 1.0


def test_dihedral_cylinder_is_its_two_rims(cylinder):
    # the side's facets meet at a few degrees, the rims at 90: exactly two closed sharp curves, one
    # in each cap's plane, each a polygon inscribed in the rim circle (length 2 pi r / diagonal;
    # measured 1.1e-4 shorter, a polygon of ~117 sides)
    V, F = cylinder
    diag = np.sqrt(17.0)
    wf = _run(dihedral, V, F)
    assert len(wf.curves) == 2 and all(c.closed and c.sharp for c in wf.curves)
    z = sorted(float(V[c.vertices, 2].mean()) for c in wf.curves)
    assert z == pytest.approx([V[:, 2].min(), V[:, 2].max()], abs=1e-15)  # the two caps' planes
    for c in wf.curves:
        P = V[c.vertices]
        assert np.ptp(P[:, 2]) < 1e-15
        # on the circle (normalised by the polygon's bounding box, which is 1e-5 off the circle's)
        assert np.hypot(P[:, 0], P[:, 1]) == pytest.approx(1 / diag, rel=5e-5)
        length = np.linalg.norm(np.diff(P, axis=0), axis=1).sum()
        assert length == pytest.approx(2 * np.pi / diag, rel=3e-4)
    assert_valid_wireframe(wf, V, F)


def test_dihedral_sphere_and_threshold(sphere, cube):
    assert _run(dihedral, *sphere).curves == []
    # a cube's edges are 90°: above any threshold below 90, none at 91
    V, F = cube
    assert len(_run(dihedral, V, F, {"angle_deg": 89.0}).curves) == 12
    assert _run(dihedral, V, F, {"angle_deg": 91.0}).curves == []


def test_dihedral_corners_split_an_open_boundary():
    # a flat square sheet: only its boundary qualifies; 90° corners split it into 4 sides
    n = 21
    X, Y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n), indexing="ij")
    idx = np.arange(n * n).reshape(n, n)
    q = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], -1).reshape(-1, 4)
    V, F = _norm(np.stack([X.ravel(), Y.ravel(), 0 * X.ravel()], 1),
                 np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]]))
    wf = _run(dihedral, V, F)
    assert len(wf.curves) == 4 and all(not c.sharp for c in wf.curves)
    assert_valid_wireframe(wf, V, F)
    assert len(_run(dihedral, V, F, {"corner_angle_deg": 180.0}).curves) == 1  # one closed loop
    assert _run(dihedral, V, F, {"include_boundary": False}).curves == []
    # all four sides are 1/sqrt(2) of the diagonal long: dropped by min_length 0.75
    assert _run(dihedral, V, F, {"min_length": 0.75}).curves == []


@pytest.mark.parametrize("bad", [{"angle_deg": 0}, {"angle_deg": 180}, {"angle_deg": "30"},
                                 {"corner_angle_deg": -1}, {"min_length": 1.5}, {"angle": 30},
                                 {"min_length": float("nan")}, {"angle_deg": True}])
def test_dihedral_bad_params(cube, bad):
    with pytest.raises(ValueError):
        _run(dihedral, *cube, bad)


@settings(max_examples=25, deadline=None)
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True).filter(lambda x: not 0 < x < 180),
                 st.text(max_size=3), st.none()))
def test_dihedral_rejects_bad_angles(value):
    with pytest.raises(ValueError, match="angle_deg"):
        dihedral.DihedralParams(angle_deg=value)


def test_crest_rounded_cube(rcube, tmp_path):
    V, F = rcube
    wf = _run(crest, V, F)
    back = wfm.read(wfm.write_json_file(wf, tmp_path / "c.wire.json"))
    assert [c.vertices.tolist() for c in back.curves] == [c.vertices.tolist() for c in wf.curves]
    assert len(wfm.obj_path(wfm.write_obj(wf, V, tmp_path / "c.wire.obj")).entities) == len(wf.curves)
    assert wf.method == "crest"
    assert_valid_wireframe(wf, V, F)
    assert not any(c.sharp for c in wf.curves)  # fillets are smooth
    assert wf.stats["n_lines_kept"] <= wf.stats["n_lines_traced"]
    with_points = [c for c in wf.curves if c.points is not None]
    assert len(with_points) >= 0.8 * len(wf.curves)
    # exact points stay within an edge of their snapped chain
    h = Topology(V, F).edge_lengths.max()
    for c in with_points:
        d = np.linalg.norm(c.points[:, None, :] - V[c.vertices][None], axis=2).min(axis=1)
        assert d.max() <= h
    # every curve runs on a fillet (none on the flat faces), and along each of the 12 fillets'
    # straight parts (0.8 of the unit edge) the curves leave no gap longer than 2 edge lengths.
    # On a fillet of constant curvature the crest sits where the fitted k_max peaks, about 23
    # degrees in from each flat face: two lines per fillet (measured total 2.22 straight lengths)
    X = V * np.sqrt(3) + 0.5  # back to the unit box
    P = np.concatenate([X[c.vertices] for c in wf.curves])
    inner = (P > FILLET + h) & (P < 1 - FILLET - h)
    assert not (inner.sum(axis=1) >= 2).any()  # a point beside no fillet is on a flat face
    hb = h * np.sqrt(3)
    for axis in range(3):
        o = [i for i in range(3) if i != axis]
        for c0 in (FILLET, 1 - FILLET):
            for c1 in (FILLET, 1 - FILLET):
                on = (np.abs(P[:, o[0]] - c0) <= FILLET + hb) & (np.abs(P[:, o[1]] - c1) <= FILLET + hb) \
                    & ((P[:, o[0]] - c0) * (0.5 - c0) <= hb) & ((P[:, o[1]] - c1) * (0.5 - c1) <= hb)
                bins = np.arange(FILLET, 1 - FILLET + 1e-9, 2 * hb)
                assert (np.histogram(P[on, axis], bins)[0] > 0).all(), (axis, c0, c1)
    straight = 12 * (1 - 2 * FILLET) / np.sqrt(3)
    assert 1.8 * straight < wf.stats["total_length"] < 2.6 * straight


def test_crest_ellipsoid_is_its_middle_ellipse(ellipsoid):
    # semi-axes 1 > 0.7 > 0.45: the surface is most curved across the ellipse through the two
    # largest axes, the one ridge line that survives the filter: exactly one closed curve in the
    # plane z = 0 whose length is that ellipse's perimeter (Ramanujan; measured 0.01 % off in
    # projection; the mesh-edge chain zigzags within half an edge of the plane)
    V, F = ellipsoid
    diag = 2 * np.sqrt(1 + 0.7**2 + 0.45**2)
    a, b = 1 / diag, 0.7 / diag
    perimeter = np.pi * (3 * (a + b) - np.sqrt((3 * a + b) * (a + 3 * b)))
    wf = _run(crest, V, F)
    assert len(wf.curves) == 1 and wf.curves[0].closed
    P = V[wf.curves[0].vertices]
    h = Topology(V, F).edge_lengths.mean()
    assert np.abs(P[:, 2]).max() < 0.5 * h
    P[:, 2] = 0
    assert np.linalg.norm(np.diff(P, axis=0), axis=1).sum() == pytest.approx(perimeter, rel=2e-3)
    assert_valid_wireframe(wf, V, F)


def test_crest_sphere_and_filters(sphere, rcube):
    wf = _run(crest, *sphere)
    assert wf.curves == [] and wf.stats["n_lines_traced"] > 0
    V, F = rcube
    none = _run(crest, V, F, {"filter": "none", "min_length": 0.0})
    beta = _run(crest, V, F, {"filter": "beta"})
    assert none.stats["n_lines_kept"] == none.stats["n_lines_traced"]
    assert beta.stats["n_lines_kept"] < none.stats["n_lines_kept"]
    assert _run(crest, V, F, {"kinds": ["valley"]}).curves == []  # convex: no valleys


@pytest.mark.parametrize("bad", [{"filter": "ohtake2"}, {"T": -1}, {"kinds": []}, {"kinds": ["ridges"]},
                                 {"l_ref": float("inf")}, {"foo": 1}])
def test_crest_bad_params(sphere, bad):
    with pytest.raises(ValueError):
        _run(crest, *sphere, bad)


def test_baselines_on_a_cad_part(hexme_dir):
    V, F, _ = load_mesh(hexme_dir / "i01o_m1.step", 10000)
    V, _ = normalize(V)
    topo = Topology(V, F)
    for mod in (dihedral, crest):
        wf = _run(mod, V, F, topo=topo)
        assert wf.curves
        assert_valid_wireframe(wf, V, F)
        assert wf.stats["n_curves"] == len(wf.curves)
