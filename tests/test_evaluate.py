"""``swfg evaluate`` and swfg.evaluate.evaluate."""
from __future__ import annotations

import json

import numpy as np
import pytest

from swfg import groundtruth
from swfg import wireframe as wfm
from swfg.evaluate import evaluate
from swfg.io import write_mesh
from swfg.mesh import load_mesh, normalize
from shapes import box_mesh, sharp_wireframe


def cli(*argv) -> int:
    from swfg.cli import main

    return main([str(a) for a in argv])


def cube():
    """A subdivided cube, normalised: its coordinates (multiples of 1/(4√3)) are not float32
    values, so a float32 round trip shows."""
    V, F = box_mesh(2)
    return normalize(V)[0], F


@pytest.fixture()
def files(tmp_path):
    """The cube written as PLY and read back (as the workflow does), and its sharp-edge wireframe."""
    V, F = cube()
    mesh = write_mesh(tmp_path / "cube.ply", V, F)
    V, F, _ = load_mesh(mesh, repair=False)
    wf, topo = sharp_wireframe(V, F)
    wf.curves = wf.curves[1:]  # one cube edge missing: a bent region, H > 0
    wf.method, wf.mesh, wf.timing = "test", wfm.mesh_info(V, F), {"total_s": 0.5, "stages": {}}
    wfm.compute_stats(wf, V)
    wire = wfm.write_json_file(wf, tmp_path / "cube.wire.json")
    return tmp_path, mesh, wire, V, F, wf


def test_cli_writes_metrics_and_reconstruction(files, capfd):
    d, mesh, wire, V, F, wf = files
    out, recon = d / "m.json", d / "r.ply"
    assert cli("evaluate", mesh, wire, "-o", out, "--recon", recon) == 0
    # the score is printed with the size: the cube minus one edge has 6 corners of degree 3
    pinned = 100 * len(np.unique(wf.vertex_ids())) / len(V)
    length = sum(np.linalg.norm(np.diff(V[c.vertices], axis=0), axis=1).sum() for c in wf.curves)
    size = f"(11 curves, L = {length:.2f}, {pinned:.1f} % pinned, 6 junctions): cycles, 5 regions, H="
    assert size in capfd.readouterr().out
    m = json.loads(out.read_text())
    assert m["status"] == "ok" and m["reason"] == ""
    assert m["recon_method"] == "cycles" and m["sharp_ratio"] == 1.0 and m["n_regions"] == 5
    assert 1e-3 < m["hausdorff"] < 0.5 and 0 < m["rms"] <= m["hausdorff"]
    assert m["hausdorff"] == max(m["h_ab"], m["h_ba"])
    assert m["n_samples_ab"] >= 10 * len(F)
    assert m["wireframe"]["n_curves"] == 11 and m["extraction"]["total_s"] == 0.5
    assert m["groundtruth"] is None
    assert set(m["evaluation_timing"]) == {"reconstruct", "distance"}
    Vr, Fr, _ = load_mesh(recon, repair=False)
    assert np.array_equal(Fr, F)
    ids = wf.vertex_ids()
    # wireframe vertices are pinned and PLY keeps float64: bit for bit the mesh before any file
    V0 = cube()[0]
    assert np.array_equal(V, V0) and np.array_equal(Vr[ids], V0[ids])


def test_cli_measures_the_size_of_a_wireframe_whose_file_lacks_it(files, capfd):
    """A wireframe file whose stats hold only a method's own entries: the record and the printed
    line still give its size, from its curves; the method's entries are kept."""
    d, mesh, wire, V, F, wf = files
    bare = wfm.Wireframe(wf.curves, method="test", mesh=wf.mesh, stats={"n_patches": 6})
    assert cli("evaluate", mesh, wfm.write_json_file(bare, d / "bare.wire.json"), "-o", d / "m.json") == 0
    m = json.loads((d / "m.json").read_text())["wireframe"]
    assert m["n_patches"] == 6 and m["n_curves"] == 11 and m["n_junctions"] == 6
    assert m["pinned_fraction"] == len(np.unique(wf.vertex_ids())) / len(V)
    assert "% pinned, 6 junctions): cycles, 5 regions, H=" in capfd.readouterr().out


def test_cli_with_ground_truth_and_forced_method(files):
    d, mesh, wire, V, F, wf = files
    gt = {"format": groundtruth.FORMAT, "mesh": wfm.mesh_info(V, F),
          "curves": [{"tag": i, "vertices": c.vertices, "closed": c.closed, "sharp": True,
                      "seam": False, "dihedral_deg": 90.0} for i, c in enumerate(wf.curves)]}
    groundtruth.write(d / "cube.gt.json", gt)
    out = d / "m.json"
    assert cli("evaluate", mesh, wire, "-o", out, "--gt", d / "cube.gt.json", "--method", "smooth") == 0
    m = json.loads(out.read_text())
    assert m["recon_method"] == "smooth" and m["recon_requested"] == "smooth"
    for sub in ("sharp", "all"):
        g = m["groundtruth"][sub]
        assert g["f1@0.01"] == 1.0 and g["precision@0.02"] == 1.0 and g["chamfer"] == 0.0


def test_cli_refuses_a_wireframe_of_another_mesh(files, capfd):
    d, mesh, wire, V, F, wf = files
    other = write_mesh(d / "other.ply", V * 1.5, F)
    assert cli("evaluate", other, wire, "-o", d / "m.json") == 2
    err = capfd.readouterr().err
    assert "another mesh" in err and "other.ply" in err
    assert not (d / "m.json").exists()


def test_na_when_a_component_has_no_wireframe(files, capfd):
    d, mesh, wire, V, F, wf = files
    V2, F2 = np.r_[V, V + [3.0, 0, 0]], np.r_[F, F + len(V)]
    res = evaluate(V2, F2, wfm.Wireframe(wf.curves))
    assert res["status"] == "na" and "no wireframe vertex" in res["reason"]
    assert res["hausdorff"] is None and res["rms"] is None and res["h_ab"] is None
    assert res["reconstruction"].V is None
    # the CLI writes the record with nulls and no reconstruction file
    mesh2 = write_mesh(d / "two.ply", V2, F2)
    V2, F2, _ = load_mesh(mesh2, repair=False)
    wf2 = wfm.Wireframe(wf.curves, method="test", mesh=wfm.mesh_info(V2, F2))
    wire2 = wfm.write_json_file(wf2, d / "two.wire.json")
    (d / "stale.ply").write_bytes(b"old")
    assert cli("evaluate", mesh2, wire2, "-o", d / "m2.json", "--recon", d / "stale.ply") == 0
    m = json.loads((d / "m2.json").read_text())
    assert m["status"] == "na" and m["hausdorff"] is None
    assert not (d / "stale.ply").exists()
    pinned = 100 * len(np.unique(wf.vertex_ids())) / len(V2)  # an N.A. is printed with the size too
    assert f"{pinned:.1f} % pinned, 6 junctions): " in capfd.readouterr().out


def test_evaluate_empty_wireframe_is_na_with_gt_recall_zero(files):
    d, mesh, wire, V, F, wf = files
    gt = {"curves": [{"vertices": c.vertices, "sharp": True, "seam": False} for c in wf.curves]}
    res = evaluate(V, F, wfm.Wireframe([]), gt=gt)
    assert res["status"] == "na" and res["reason"] == "empty wireframe"
    assert res["groundtruth"]["all"]["recall@0.01"] == 0.0
    assert res["groundtruth"]["all"]["precision@0.01"] is None


def test_two_distance_workers_started_before_the_reconstruction_give_the_same_record(files):
    """evaluate(workers=2) forks the distance workers before reconstructing (the mesh's side
    overlaps the solve): the same numbers as one process, N.A. included."""
    from swfg.metrics import MAX_SAMPLES

    d, mesh, wire, V, F, wf = files
    one = evaluate(V, F, wf, workers=1)
    two = evaluate(V, F, wf, workers=2)
    for r in (one, two):
        r.pop("reconstruction"), r.pop("evaluation_timing")
    assert one == two and one["max_samples"] == MAX_SAMPLES
    empty = wfm.Wireframe([], mesh=wf.mesh)
    na = evaluate(V, F, empty, workers=2)
    assert na["status"] == "na" and na["hausdorff"] is None


def test_the_distance_engine_is_a_setting_and_is_recorded(files):
    """``metrics: {engine: meshlab}`` reaches evaluate; both engines give the same record to
    MeshLab's precision, and the record names the one that measured it."""
    from swfg.harness.config import evaluate_params

    assert evaluate_params({})["engine"] == "libigl"
    assert evaluate_params({"metrics": {"engine": "meshlab"}})["engine"] == "meshlab"
    d, mesh, wire, V, F, wf = files
    lib, ml = (evaluate(V, F, wf, engine=e) for e in ("libigl", "meshlab"))
    assert (lib["distance_engine"], ml["distance_engine"]) == ("libigl", "meshlab")
    for k in ("hausdorff", "rms", "mean"):
        assert lib[k] == pytest.approx(ml[k], rel=1e-7), k
