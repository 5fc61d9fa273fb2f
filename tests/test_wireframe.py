"""The common Wireframe type: curves, stats, JSON round-trip, OBJ export/import."""
from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from swfg import wireframe as wfm
from swfg.mesh import Topology


@pytest.fixture()
def box():
    b = trimesh.creation.box()
    return np.asarray(b.vertices, float), np.asarray(b.faces, np.int64)


def _wire(V, F):
    topo = Topology(V, F)
    sharp = topo.edges[np.abs(topo.dihedral) > np.radians(30)]
    curves = wfm.curves_from_edges(sharp)
    wfm.classify_sharp(curves, topo)
    curves[0].points = V[curves[0].vertices] + 1e-3
    loop = wfm.Curve([0, 1, 3, 2, 0], kind="extension")  # any vertex list, for the format
    wf = wfm.Wireframe(curves=curves + [loop], method="test", params={"a": 1, "b": [1, 2]},
                       mesh=wfm.mesh_info(V, F), timing={"total_s": 0.5, "stages": {"x_s": 0.1}})
    wfm.compute_stats(wf, V)
    return wf


def test_cube_curves_and_stats(box):
    V, F = box
    wf = _wire(V, F)
    feats = [c for c in wf.curves if c.kind == "feature"]
    assert len(feats) == 12 and all(c.sharp for c in feats) and not wf.curves[-1].sharp
    assert wf.curves[-1].closed and not feats[0].closed
    assert wf.stats["n_curves"] == 13 and wf.stats["n_sharp"] == 12
    assert wf.stats["n_junctions"] == 8 and wf.stats["by_kind"]["extension"] == 1
    assert wf.stats["total_length"] == pytest.approx(12.0)  # unique edges: the loop reuses cube edges
    assert wf.edges().shape[1] == 2 and len(wf.vertex_ids()) == 8
    # the 12 edges pin the cube's 8 corners (the loop adds none): what the reconstruction holds
    assert wf.stats["n_pinned"] == 8 and wf.stats["pinned_fraction"] == pytest.approx(8 / len(V))


def test_json_round_trip(tmp_path, box):
    V, F = box
    wf = _wire(V, F)
    path = wfm.write_json_file(wf, tmp_path / "m.wire.json")
    raw = json.loads(path.read_text())
    assert raw["format"] == wfm.FORMAT and raw["curves"][-1]["closed"] is True
    back = wfm.read(path)
    assert back.method == wf.method and back.params == wf.params and back.mesh == wf.mesh
    assert back.stats == json.loads(json.dumps(wf.stats)) and back.timing == wf.timing
    assert len(back.curves) == len(wf.curves)
    for a, b in zip(wf.curves, back.curves):
        assert np.array_equal(a.vertices, b.vertices) and a.kind == b.kind and a.sharp == b.sharp
        assert (a.points is None) == (b.points is None)
        if a.points is not None:
            assert np.allclose(a.points, b.points, atol=1e-9)
    assert back.mesh == wfm.mesh_info(V, F)


def test_packed_curves_come_back_the_same():
    """The search's candidates travel between processes with their curves packed as arrays."""
    import pickle

    from swfg.search import Candidate

    curves = [wfm.Curve([3, 4, 5, 3], kind="boundary", sharp=True, stage="boundary"),
              wfm.Curve([1, 2], kind="extension", stage=None), wfm.Curve([7, 8, 9], kind="feature", stage="crest")]
    cand = Candidate(n=5, raw=np.arange(4), labels=np.zeros(4, dtype=np.int64), curves=curves, stats={"a": 1})
    for got in (wfm.unpack_curves(wfm.pack_curves(curves)), pickle.loads(pickle.dumps(cand)).curves):
        assert [(c.vertices.tolist(), c.kind, c.sharp, c.stage, c.points, c.closed) for c in got] == \
            [(c.vertices.tolist(), c.kind, c.sharp, c.stage, c.points, c.closed) for c in curves]
        assert all(c.vertices.dtype == np.int64 for c in got)
    assert wfm.unpack_curves(wfm.pack_curves([])) == []
    with_points = [wfm.Curve([1, 2], points=np.zeros((2, 3)))]  # exact polylines: kept as they are
    assert wfm.pack_curves(with_points) == with_points


def test_read_rejects_other_files(tmp_path):
    p = tmp_path / "x.json"
    p.write_text('{"format": "other"}')
    with pytest.raises(ValueError, match="not a swfg-wireframe/1"):
        wfm.read(p)
    p.write_text("{not json")
    with pytest.raises(ValueError, match="unreadable"):
        wfm.read(p)
    with pytest.raises(ValueError, match="kind"):
        wfm.Curve([0, 1], kind="ridge")


def test_obj_opens_as_a_trimesh_path(tmp_path, box):
    V, F = box
    wf = _wire(V, F)
    path = wfm.write_obj(wf, V, tmp_path / "m.wire.obj")
    points, polys, groups = wfm.read_obj(path)
    assert len(polys) == len(wf.curves)
    # sharp curves first (group "sharp"), then the smooth one; geometry identical
    order = [c for c in wf.curves if c.sharp] + [c for c in wf.curves if not c.sharp]
    assert groups == ["sharp"] * 12 + ["smooth"]
    for c, p in zip(order, polys):
        assert np.allclose(points[p], V[c.vertices], atol=1e-8)
    p3 = wfm.obj_path(path)
    assert isinstance(p3, trimesh.path.Path3D)
    assert len(p3.entities) == len(wf.curves)
    assert p3.length == pytest.approx(sum(np.linalg.norm(np.diff(V[c.vertices], axis=0), axis=1).sum()
                                          for c in wf.curves))
    # trimesh's own OBJ loader ignores `l` lines: it sees only the points (why read_obj exists)
    loaded = trimesh.load(path, process=False)
    assert not isinstance(loaded, trimesh.Trimesh)


def test_read_obj_errors(tmp_path):
    p = tmp_path / "bad.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nl 1 3\n")
    with pytest.raises(ValueError, match=r"bad\.obj:3"):
        wfm.read_obj(p)
    p.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nl -3 -2 -1\n")
    pts, polys, groups = wfm.read_obj(p)
    assert polys[0].tolist() == [0, 1, 2] and groups == [""]
