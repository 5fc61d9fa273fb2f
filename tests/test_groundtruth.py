"""Ground truth from B-rep meshes: known answers on a box and a cylinder, round trip, bad files."""
from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swfg import groundtruth
from swfg.cad import gmsh_session, mesh_current_model
from swfg.mesh import normalize, validate


def _mesh(shape, n=3000):
    with gmsh_session() as gmsh:
        occ = gmsh.model.occ
        if shape == "box":
            occ.addBox(0, 0, 0, 1, 2, 3)
        elif shape == "cylinder":
            occ.addCylinder(0, 0, 0, 0, 0, 2, 0.7)
        elif shape == "sheet":
            occ.addRectangle(0, 0, 0, 1, 2)
        occ.synchronize()
        return mesh_current_model(gmsh, n)


@pytest.fixture(scope="module")
def box():
    cm = _mesh("box")
    V, F, _ = validate(cm.V, cm.F)
    return cm, normalize(V)[0], F


@pytest.fixture(scope="module")
def cylinder():
    cm = _mesh("cylinder")
    V, F, _ = validate(cm.V, cm.F)
    return cm, normalize(V)[0], F


def test_box_has_12_sharp_edges_no_seam(box):
    cm, V, F = box
    gt = groundtruth.from_cad(cm, V, F)
    assert gt["format"] == groundtruth.FORMAT
    assert len(gt["curves"]) == 12
    assert all(c["sharp"] and not c["seam"] and not c["closed"] for c in gt["curves"])
    assert all(abs(c["dihedral_deg"] - 90.0) < 1.0 for c in gt["curves"])
    assert groundtruth.summary(gt) == {"n_gt_curves": 12, "n_sharp": 12, "n_seam": 0, "n_boundary": 0}


def test_cylinder_circles_sharp_seam_flagged(cylinder):
    cm, V, F = cylinder
    gt = groundtruth.from_cad(cm, V, F)
    circles = [c for c in gt["curves"] if c["closed"]]
    others = [c for c in gt["curves"] if not c["closed"]]
    assert len(circles) == 2 and all(c["sharp"] and not c["seam"] for c in circles)
    assert len(others) == 1
    seam = others[0]
    assert seam["seam"] and not seam["sharp"] and seam["dihedral_deg"] < 10
    assert len(seam["surfaces"]) == 1


def test_sharp_angle_threshold(box):
    cm, V, F = box
    gt = groundtruth.from_cad(cm, V, F, sharp_angle=95.0)
    assert not any(c["sharp"] for c in gt["curves"])


def test_round_trip(tmp_path, cylinder):
    cm, V, F = cylinder
    gt = groundtruth.from_cad(cm, V, F)
    p = groundtruth.write(tmp_path / "c.gt.json", gt)
    back = groundtruth.read(p, V, F)
    assert back["mesh"] == gt["mesh"]
    for a, b in zip(gt["curves"], back["curves"]):
        assert b["vertices"].dtype == np.int64
        np.testing.assert_array_equal(a["vertices"], b["vertices"])
        assert {k: a[k] for k in ("tag", "closed", "sharp", "seam")} == {k: b[k] for k in ("tag", "closed", "sharp", "seam")}


def test_read_rejects_other_mesh(tmp_path, box, cylinder):
    cm, V, F = cylinder
    p = groundtruth.write(tmp_path / "c.gt.json", groundtruth.from_cad(cm, V, F))
    with pytest.raises(ValueError, match="another mesh"):
        groundtruth.read(p, box[1], box[2])


@pytest.mark.parametrize("content, match", [
    ("", "unreadable"),
    ("{not json", "unreadable"),
    ('{"format": "swfg-wireframe/1"}', "not a swfg-groundtruth"),
    ('[1, 2]', "not a swfg-groundtruth"),
    ('{"format": "swfg-groundtruth/1", "curves": []}', "lacks"),
    ('{"format": "swfg-groundtruth/1", "mesh": {"n_vertices": 3}, "curves": [{"tag": 1}]}', "curve 0 lacks"),
    ('{"format": "swfg-groundtruth/1", "mesh": {"n_vertices": 3}, "curves": [{"tag": 1, "vertices": [0, 7],'
     ' "closed": false, "sharp": true, "seam": false, "dihedral_deg": 90}]}', "outside"),
    ('{"format": "swfg-groundtruth/1", "mesh": {"n_vertices": 3}, "curves": [{"tag": 1, "vertices": ["a"],'
     ' "closed": false, "sharp": true, "seam": false, "dihedral_deg": 90}]}', "non-integer"),
])
def test_read_bad_files_name_the_file(tmp_path, content, match):
    p = tmp_path / "bad.gt.json"
    p.write_text(content)
    with pytest.raises(ValueError, match=match) as ei:
        groundtruth.read(p)
    assert str(p) in str(ei.value)


@settings(max_examples=30, deadline=None)
@given(st.binary(max_size=200))
def test_read_garbage_bytes(tmp_path_factory, data):
    p = tmp_path_factory.mktemp("g") / "x.gt.json"
    p.write_bytes(data)
    with pytest.raises(ValueError, match="x.gt.json"):
        groundtruth.read(p)


def test_missing_file_is_value_error(tmp_path):
    with pytest.raises(ValueError, match="nope.gt.json"):
        groundtruth.read(tmp_path / "nope.gt.json")


def test_curves_must_be_mesh_paths(box):
    cm, V, F = box
    bad = [{"tag": 1, "vertices": np.array([F[0, 0], F[200, 0]]), "surfaces": [1, 2]}]
    with pytest.raises(ValueError, match="not a mesh-edge path"):
        groundtruth.from_cad(bad, V, F)
    with pytest.raises(ValueError, match="outside the mesh"):
        groundtruth.from_cad([{"tag": 1, "vertices": np.array([0, len(V)]), "surfaces": []}], V, F)


def test_remap_after_validate_merges_vertices(box):
    """A vertex soup (every face its own vertices) is merged by validate; the curves follow."""
    cm, _, _ = box
    soup_V = cm.V[cm.F].reshape(-1, 3)
    soup_F = np.arange(len(soup_V)).reshape(-1, 3)
    lookup = np.empty(len(cm.V), dtype=np.int64)
    lookup[cm.F.ravel()] = soup_F.ravel()  # one soup copy of each original vertex
    soup_curves = [{**c, "vertices": lookup[c["vertices"]]} for c in cm.curves]
    V, F, rep = validate(soup_V, soup_F)
    assert rep["merged_vertices"] > 0
    curves = groundtruth.remap_curves(soup_curves, soup_V, V)
    gt = groundtruth.from_cad(curves, V, F)
    assert groundtruth.summary(gt)["n_sharp"] == 12
    for c, orig in zip(gt["curves"], cm.curves):
        np.testing.assert_array_equal(V[c["vertices"]], cm.V[orig["vertices"]])


def test_remap_fails_loudly_on_dropped_vertex(box):
    cm, _, _ = box
    keep = np.ones(len(cm.V), bool)
    keep[cm.curves[0]["vertices"][1]] = False
    with pytest.raises(ValueError, match="removed by mesh repair"):
        groundtruth.remap_curves(cm.curves, cm.V, cm.V[keep])


def test_json_is_plain(tmp_path, box):
    cm, V, F = box
    p = groundtruth.write(tmp_path / "b.gt.json", groundtruth.from_cad(cm, V, F))
    d = json.loads(p.read_text())
    assert set(d["curves"][0]) >= {"tag", "vertices", "closed", "sharp", "seam", "dihedral_deg"}


def test_open_sheet_edges_are_boundary_not_seam():
    cm = _mesh("sheet", 1000)
    V, F, rep = validate(cm.V, cm.F)
    assert not rep["watertight"]
    gt = groundtruth.from_cad(cm, V, F)
    assert len(gt["curves"]) == 4
    assert all(c["boundary"] and not c["seam"] and not c["sharp"] for c in gt["curves"])


def test_remap_refuses_normalised_coordinates(box):
    cm, V, F = box  # V is normalised: no coordinate matches the CAD mesh's
    with pytest.raises(ValueError, match="normalised already"):
        groundtruth.remap_curves(cm.curves, cm.V, V)
