"""The real workflow end to end, in temp directories: two small meshes, one of them broken
(tables hold the good model's numbers and N.A. for the broken one; a rerun does nothing; touching
one mesh reruns only that model's jobs and the aggregates; the report builds); a folder of real
CAD parts where every cell succeeds; a toy method added from a file of its own; a misspelled
parameter stopping the run before any job."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow


def _write_obj(path, V, F):
    lines = [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in V] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in F]
    path.write_text("\n".join(lines) + "\n")


def _box(n=6):
    """A closed box (1 x 0.6 x 0.4), each side an n x n grid: 12 n^2 triangles."""
    import trimesh

    m = trimesh.creation.box(extents=(1.0, 0.6, 0.4))
    for _ in range(int(np.log2(n))):
        m = m.subdivide()
    return np.asarray(m.vertices), np.asarray(m.faces)


def snakemake(workdir, *args, timeout=300, ok=True, env=None):
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory",
           str(workdir), "--configfile", str(workdir / "config.yaml"),
           "--profile", str(ROOT / "workflow" / "profiles" / "default"), *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=workdir,
                          env=None if env is None else {**os.environ, **env})
    if ok:
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-5000:]
    else:
        assert proc.returncode != 0, proc.stdout[-3000:]
    return proc.stdout + proc.stderr


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    work = tmp_path_factory.mktemp("wf")
    meshes = work / "meshes"
    meshes.mkdir()
    V, F = _box(4)
    _write_obj(meshes / "good.obj", V, F)
    Vb = V.copy()
    Vb[3, 1] = np.nan  # a defect the mesh stage must refuse, naming the file
    _write_obj(meshes / "broken.obj", Vb, F)
    cfg = {"meshsets": [{"type": "folder", "path": str(meshes)}],
           "fixed_patches": {"good": 6}, "timeouts": {"extract": 120, "evaluate": 120}}
    (work / "config.yaml").write_text(json.dumps(cfg))  # JSON is YAML
    log = snakemake(work, "--cores", "2")
    return work, log


def _table(work, name):
    t = pd.read_csv(work / "results" / "tables" / f"{name}.csv", comment="#", keep_default_na=False)
    return t.set_index("Model")


def test_tables_have_good_numbers_and_na_for_broken(run):
    work, _ = run
    t2 = _table(work, "table2_distance")
    for method, label in (("swfg", "SWFG"), ("dihedral", "Dihedral"), ("crest", "Crest lines")):
        rec = json.loads((work / "results" / "metrics" / method / "good.json").read_text())
        assert rec["status"] == "ok", rec  # every method, crest included, has numbers here
        assert float(t2.loc["good", f"{label} Hausdorff"]) == pytest.approx(rec["hausdorff"])
        assert float(t2.loc["good", f"{label} RMS"]) == pytest.approx(rec["rms"])
        assert t2.loc["broken", f"{label} Hausdorff"] == "N.A."
        broken = json.loads((work / "results" / "metrics" / method / "broken.json").read_text())
        assert broken["status"] == "failed" and broken["origin"] == "mesh"
        assert "broken.obj" in broken["reason"] and "non-finite" in broken["reason"]
    # a box's wireframe is its 12 sharp edges: SWFG and the dihedral baseline rebuild it exactly
    assert float(t2.loc["good", "SWFG Hausdorff"]) < 1e-6
    assert float(t2.loc["good", "Dihedral Hausdorff"]) < 1e-6
    t1 = _table(work, "table1_patches")
    assert int(t1.loc["good", "SWFG n"]) == 6 and t1.loc["broken", "SWFG n"] == "N.A."
    t3 = _table(work, "table3_time")
    assert int(t3.loc["good", "Triangles"]) == 192 and float(t3.loc["good", "SWFG time (s)"]) > 0
    assert t3.loc["broken", "SWFG time (s)"] == "N.A."
    status = pd.read_csv(work / "results" / "tables" / "status.csv", comment="#", keep_default_na=False)
    assert set(status[status.Model == "broken"].Status) == {"failed"}
    for f in ("table2_bars.png", "methods/good.png", "panel/swfg/good.png", "search/swfg/good.png",
              "panel/swfg/broken.png"):
        assert (work / "results" / "figures" / f).read_bytes()[:4] == b"\x89PNG", f
    assert any((work / "results" / "benchmarks" / "extract" / "swfg").glob("good.tsv"))
    assert "done in" in (work / "results" / "logs" / "extract" / "swfg" / "good.log").read_text()


def test_rerun_does_nothing(run):
    work, _ = run
    assert "Nothing to be done" in snakemake(work, "--cores", "2")


def test_touch_reruns_only_that_model(run):
    work, _ = run
    # Snakemake >= 9 reruns on a newer input only if its checksum changed (files <= 1 MB),
    # so the "touch" edits the file: a comment line, same mesh
    src = work / "meshes" / "good.obj"
    src.write_text(src.read_text() + "# edited\n")
    later = time.time() + 5
    os.utime(src, (later, later))
    plan = snakemake(work, "--cores", "2", "-n")
    wildcards = re.findall(r"wildcards: (.*)", plan)
    # only good's jobs (and aggregates, e.g. a study's summary, which have no model) rerun
    assert wildcards and not any("model=broken" in w for w in wildcards), wildcards
    assert any("model=good" in w for w in wildcards)
    rules = set(re.findall(r"rule (\w+):", plan))
    assert {"mesh", "extract", "extract_with_patches", "evaluate", "collect_metrics",
            "tables", "figure_bars"} <= rules
    # every method's extraction and evaluation of good reruns, nothing of broken
    import yaml

    from swfg.harness.config import table2_methods

    n_methods = len(table2_methods(yaml.safe_load((ROOT / "config" / "config.yaml").read_text())))
    assert len([w for w in wildcards if re.search(r"method=\w+, model=good$", w)]) >= 2 * n_methods


def test_report_builds(run):
    work, _ = run
    snakemake(work, "--cores", "1", "--report", "results/report.html")
    html = (work / "results" / "report.html").read_text(errors="replace")
    assert "table2_distance" in html and "panel" in html and "views/index.html" in html
    index = (work / "results" / "views" / "index.html").read_text()
    assert 'href="swfg/good.html"' in index and (work / "results" / "views" / "swfg" / "good.html").exists()


def _plan_dir(tmp_path, extra=None):
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    V, F = _box(2)
    _write_obj(meshes / "m1.obj", V, F)
    cfg = {"meshsets": [{"type": "folder", "path": str(meshes)}], **(extra or {})}
    (tmp_path / "config.yaml").write_text(json.dumps(cfg))
    return tmp_path


def test_new_method_is_one_config_entry(tmp_path):
    work = _plan_dir(tmp_path, {"methods": {"mine": {"entry": "baselines.dihedral:extract",
                                                     "params": {"angle_deg": 45}}}})
    plan = snakemake(work, "-n", "--cores", "2")
    assert "wildcards: method=mine, model=m1" in plan
    assert re.search(r"evaluate\s+4\b", plan)  # swfg, dihedral, crest + mine (swfg_plus: table2 false)


def test_table2_false_method_runs_only_when_asked_for(tmp_path):
    work = _plan_dir(tmp_path)
    plan = snakemake(work, "-n", "--cores", "2")
    assert "method=swfg_plus" not in plan and "method=swfg," in plan
    asked = snakemake(work, "-n", "--cores", "2", "results/metrics/swfg_plus/m1.json")
    assert "wildcards: method=swfg_plus, model=m1" in asked
    assert re.search(r"evaluate\s+1\b", asked)


def test_slurm_profile_dry_run_resolves(tmp_path):
    work = _plan_dir(tmp_path)
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory", str(work),
           "--configfile", str(work / "config.yaml"), "-n",
           "--profile", str(ROOT / "workflow" / "profiles" / "slurm")]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=work)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert re.search(r"total\s+\d+", proc.stdout + proc.stderr)


def test_lint_reports_only_conda_advice():
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--lint"], capture_output=True,
                          text=True, timeout=120, cwd=ROOT)
    out = proc.stdout + proc.stderr
    blocks = re.findall(r"^Lints for (.+?):$", out, flags=re.M)
    titles = re.findall(r"^    \* (.+?):?$", out, flags=re.M)
    # every rule has exactly the one lint this project accepts (its environment is the .venv of
    # pyproject.toml, not per-rule conda envs); nothing parsed is a failure, not a pass
    assert blocks and len(titles) == len(blocks), out[-2000:]
    assert all(t.startswith("Specify a conda environment") for t in titles), titles


def test_config_states_only_what_differs_from_the_library_defaults():
    import yaml

    from swfg.harness.config import check_methods
    from swfg.params import from_dict, nest, to_dict

    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    check_methods(cfg)  # every entry imports and every parameter is known
    for name, m in cfg["methods"].items():
        from swfg.methods import resolve

        cls = resolve(m["entry"])[1]
        defaults = to_dict(cls())

        def same(given, default):
            return all(same(v, default[k]) if isinstance(v, dict) else v == default[k] for k, v in given.items())

        for k, v in nest(m.get("params") or {}).items():
            assert not same({k: v}, defaults), (name, k, "equals the library default: drop it")
        to_dict(from_dict(cls, m.get("params")))


def test_misspelled_parameter_fails_before_any_job(tmp_path):
    work = _plan_dir(tmp_path, {"methods": {"swfg": {"params": {"search": {"tool": 0.05}}}}})
    out = snakemake(work, "-n", "--cores", "2", ok=False)
    assert "method 'swfg'.search: unknown parameter(s) ['tool']" in out and "'tol'" in out
    assert "rule mesh" not in out  # no job planned, let alone run


TOY = """
from dataclasses import dataclass

import numpy as np

from swfg.wireframe import Wireframe, curves_from_edges


@dataclass
class ToyParams:
    angle_deg: float = 60.0


def extract(V, F, params: ToyParams, topo) -> Wireframe:
    sel = np.abs(topo.dihedral) >= np.radians(params.angle_deg)
    return Wireframe(curves=curves_from_edges(topo.edges[sel]))
"""


def test_a_method_from_a_file_of_its_own_runs_through_the_dag(tmp_path):
    (tmp_path / "toymethod.py").write_text(TOY)
    work = _plan_dir(tmp_path, {"methods": {"toy": {"entry": "toymethod:extract", "label": "Toy",
                                                    "params": {"angle_deg": 80.0}}},
                                "figures": {"enabled": False}})
    snakemake(work, "--cores", "2", "results/metrics/toy/m1.json", env={"PYTHONPATH": str(tmp_path)})
    rec = json.loads((work / "results" / "metrics" / "toy" / "m1.json").read_text())
    assert rec["status"] == "ok" and rec["hausdorff"] < 1e-6  # a box's 12 edges rebuild it
    wire = json.loads((work / "results" / "wireframes" / "toy" / "m1.wire.json").read_text())
    assert wire["params"] == {"angle_deg": 80.0} and wire["stats"]["n_curves"] == 12
    assert all(c["sharp"] for c in wire["curves"])  # finished like every method: sharp flags


@pytest.mark.shared
def test_real_cad_folder_where_every_cell_succeeds(tmp_path, hexme_dir):
    """Every job ok, so no column of summary.csv holds a reason: the tables and the report must
    still come out (they did not, once)."""
    parts = tmp_path / "parts"
    parts.mkdir()
    for name in ("i01o_m1.step", "s11o_cube_cyl.stp"):
        (parts / name).symlink_to(hexme_dir / name)
    cfg = {"meshsets": [{"type": "folder", "path": str(parts), "n_triangles": 3000}]}
    (tmp_path / "config.yaml").write_text(json.dumps(cfg))
    snakemake(tmp_path, "--cores", "2", timeout=900)
    status = pd.read_csv(tmp_path / "results" / "tables" / "status.csv", comment="#", keep_default_na=False)
    import yaml

    from swfg.harness.config import table2_methods

    n_methods = len(table2_methods(yaml.safe_load((ROOT / "config" / "config.yaml").read_text())))
    assert len(status) == 2 * n_methods and set(status.Status) == {"ok"}, status
    assert set(status.Reason) == {""}
    t2 = _table(tmp_path, "table2_distance")
    assert (t2[[c for c in t2.columns if "(paper)" not in c]] != "N.A.").all().all()
    assert (t2[[c for c in t2.columns if "(paper)" in c]] == "N.A.").all().all()  # not the paper's meshes
    gt = pd.read_csv(tmp_path / "results" / "tables" / "groundtruth.csv", comment="#", keep_default_na=False)
    assert (gt["sharp F1@0.02"] != "N.A.").all()
    snakemake(tmp_path, "--cores", "1", "--report", "results/report.html")
    html = (tmp_path / "results" / "report.html").read_text(errors="replace")
    assert "table2_distance" in html and "i01o_m1" in html


def test_killing_snakemake_leaves_no_job_running(tmp_path):
    """SIGKILL of Snakemake (no handler can run) while an extraction computes: the job's runner
    sees its Snakemake gone and kills its child's process group; nothing keeps writing."""
    import signal

    import trimesh

    meshes = tmp_path / "meshes"
    meshes.mkdir()
    trimesh.creation.icosphere(subdivisions=6).export(meshes / "s.ply")  # a search of a minute
    (tmp_path / "config.yaml").write_text(json.dumps({"meshsets": [{"type": "folder", "path": str(meshes)}]}))
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory", str(tmp_path),
           "--configfile", str(tmp_path / "config.yaml"), "--cores", "1", "results/wireframes/swfg/s.record.json"]
    sm = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    log = tmp_path / "results" / "logs" / "extract" / "swfg" / "s.log"
    for _ in range(600):
        if log.exists() and "curvature" in log.read_text():
            break
        time.sleep(0.2)
    assert "child of Snakemake process" in log.read_text()
    sm.send_signal(signal.SIGKILL)
    sm.wait()
    for _ in range(50):
        if "interrupted" in log.read_text():
            break
        time.sleep(0.1)
    assert "interrupted" in log.read_text() and "outputs not written" in log.read_text()
    time.sleep(0.5)
    ps = subprocess.run(["ps", "-eo", "args"], capture_output=True, text=True).stdout
    assert str(tmp_path) not in ps  # neither the job's runner nor its child
    assert not (tmp_path / "results" / "wireframes" / "swfg" / "s.wire.json").exists()
# --------------------------------------------------------------------------------------------
# rate-distortion sweeps (issue #13)

TOY_SWEEP = TOY + """

def extract_or_fail(V, F, params: ToyParams, topo) -> Wireframe:
    if params.angle_deg == 13:
        raise ValueError("toy refuses 13 degrees")
    if params.angle_deg == 60 and len(F) > 1000:  # its own (default) run fails on the cylinder
        raise ValueError("toy refuses its default on big meshes")
    return extract(V, F, params, topo)
"""


def _cylinder():
    import trimesh

    m = trimesh.creation.cylinder(radius=0.3, height=0.8, sections=32)
    V, F = np.asarray(m.vertices), np.asarray(m.faces)
    for _ in range(2):  # interior vertices, so that the rims alone do not rebuild it exactly
        V, F = trimesh.remesh.subdivide(V, F)
    return V, F


def _box_and_cylinder(work, module, source):
    """``work/meshes/{box,cyl}.obj`` and the toy method ``work/{module}.py``; (work, meshes)."""
    meshes = work / "meshes"
    meshes.mkdir()
    _write_obj(meshes / "box.obj", *_box(4))
    _write_obj(meshes / "cyl.obj", *_cylinder())
    (work / f"{module}.py").write_text(source)
    return work, meshes


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    work, meshes = _box_and_cylinder(tmp_path_factory.mktemp("sweeps"), "toysweep", TOY_SWEEP)
    cfg = {"meshsets": [{"type": "folder", "path": str(meshes)}],
           "fixed_patches": {"box": 6, "cyl": 6},
           "methods": {"swfg": {"sweep": {"param": "n_patches", "values": [4, 8]}},
                       "dihedral": {"sweep": {"param": "angle_deg", "values": [10, 30, 60]}},
                       "crest": {"sweep": {"param": "T", "values": [0.3, 3]}},
                       "toy": {"entry": "toysweep:extract_or_fail", "label": "Toy",
                               "sweep": {"param": "angle_deg", "values": [13, 45, 20]}}},
           "timeouts": {"extract": 120, "evaluate": 120}, "figures": {"enabled": False}}
    (work / "config.yaml").write_text(json.dumps(cfg))
    return work, {"PYTHONPATH": str(work)}


def test_sweep_of_one_model_runs_only_that_model(sweep_dir):
    work, env = sweep_dir
    snakemake(work, "--cores", "2", "results/figures/ratedistortion/cyl.png", timeout=600, env=env)
    res = work / "results"
    assert (res / "figures" / "ratedistortion" / "cyl.png").stat().st_size > 20_000  # a figure, not N.A.
    assert not (res / "meshes" / "box.ply").exists()  # nothing of the other model
    # the two methods' sweep points are real jobs: their wireframes, records and metrics exist
    for method, value in [("dihedral", "angle_deg=10"), ("dihedral", "angle_deg=60"), ("crest", "T=0.3")]:
        rec = json.loads((res / "sweeps" / method / value / "cyl.metrics.json").read_text())
        assert rec["study"] == "sweeps" and rec["variant"] == value
        # crest lines find nothing on the planar facets: an N.A. point with its reason
        assert (rec["status"], rec["reason"]) in {("ok", ""), ("na", "empty wireframe")}, rec
        wire = json.loads((res / "sweeps" / method / value / "cyl.wire.json").read_text())
        assert wire["params"][value.split("=")[0]] == float(value.split("=")[1])
    # the default's value (30) is the Table 2 job's, not run again
    assert not (res / "sweeps" / "dihedral" / "angle_deg=30").exists()
    # one job ran all of a method's points on the model
    assert len(list((res / "logs" / "sweeps" / "dihedral").glob("*.log"))) == 1
    # a failing point is a failure record with its reason, the others unaffected
    bad = json.loads((res / "sweeps" / "toy" / "angle_deg=13" / "cyl.metrics.json").read_text())
    assert bad["status"] == "failed" and "toy refuses 13 degrees" in bad["reason"]
    ok = json.loads((res / "sweeps" / "toy" / "angle_deg=45" / "cyl.metrics.json").read_text())
    assert ok["status"] == "ok"
    # lower angle thresholds take more edges: the dihedral sweep is a sweep
    lengths = {v: json.loads((res / "sweeps" / "dihedral" / v / "cyl.metrics.json").read_text())
               ["wireframe"]["total_length"] for v in ("angle_deg=10", "angle_deg=60")}
    assert lengths["angle_deg=10"] > 2 * lengths["angle_deg=60"], lengths


def test_sweeps_fill_summary_and_table2_budget(sweep_dir):
    work, env = sweep_dir
    snakemake(work, "--cores", "2", timeout=900, env=env)
    res = work / "results"
    s = pd.read_csv(res / "sweeps" / "summary.csv", keep_default_na=False)
    # per model: swfg default + 2, dihedral default(=30) + 2, crest default + 2, toy default + 3
    # (swfg_plus, `table2: false`, is not a Table 2 method: not listed)
    assert len(s) == 2 * (3 + 3 + 3 + 4)
    assert set(s[s.variant == "angle_deg=13"].status) == {"failed"}
    assert (s[s.variant == "default"]["default"].astype(str) == "True").all()
    assert (s[(s.method == "dihedral") & (s.variant == "default")]["value"].astype(float) == 30).all()
    t = _table(work, "table2_budget")
    assert list(t.index[:2]) == ["box", "cyl"] and t.index[2].startswith("summary")
    assert all(r.startswith("median default length") for r in t["Budget rule"][:2])  # no CAD
    # the box's 12 edges come out of every dihedral threshold (and SWFG, toy): exact, all tied
    assert float(t.loc["box", "Dihedral H"]) < 1e-6
    assert [int(t.loc["box", f"{m} best"]) for m in ("SWFG", "Dihedral", "Toy")] == [1, 1, 1]
    # cyl: the budget is the median default length unless the rule says it moved into the range
    # most sweeps cover; the dihedral sweep reaches it (the extrapolation rule itself is tested on
    # hand-made sweeps in test_ratedistortion)
    if "moved" not in t.loc["cyl", "Budget rule"]:
        assert float(t.loc["cyl", "Budget"]) == pytest.approx(float(t.loc["cyl", "Target"]))
    assert t.loc["cyl", "Dihedral H"] != "N.A."
    assert t.loc["cyl", "Crest lines points"] == "0"  # empty wireframes: no usable point
    # each distinct wireframe is evaluated once: the box's dihedral points are its default's 12
    # edges and take that evaluation, whose numbers are what evaluating the point's own
    # wireframe gives
    from swfg import wireframe as wfm
    from swfg.evaluate import evaluate
    from swfg.harness.config import evaluate_params
    from swfg.mesh import load_mesh

    own = json.loads((res / "metrics" / "dihedral" / "box.json").read_text())
    V, F, _ = load_mesh(res / "meshes" / "box.ply", repair=False)
    for v in ("angle_deg=10", "angle_deg=60"):
        point = json.loads((res / "sweeps" / "dihedral" / v / "box.metrics.json").read_text())
        assert point["same_wireframe_as"] == "results/metrics/dihedral/box.json", point
        assert point["variant"] == v and point["wireframe"]["n_curves"] == 12
        direct = evaluate(V, F, wfm.read(res / "sweeps" / "dihedral" / v / "box.wire.json"),
                          **evaluate_params({"seed": 0}))
        assert point["hausdorff"] == direct["hausdorff"] == own["hausdorff"]
    # the cylinder's 10° point has the tessellation's edges too (more than twice the length, see
    # above): a wireframe of its own, evaluated
    cyl = json.loads((res / "sweeps" / "dihedral" / "angle_deg=10" / "cyl.metrics.json").read_text())
    assert "same_wireframe_as" not in cyl and cyl["hausdorff"] is not None
    # the toy's own run failed on the cylinder: its first point is extracted and evaluated all
    # the same (nothing to take an evaluation from; the failure stays the default's), and the
    # next point, the same rims at 20° as at 45°, takes that point's evaluation
    own = json.loads((res / "metrics" / "toy" / "cyl.json").read_text())
    assert own["status"] == "failed" and "toy refuses its default" in own["reason"]
    first, second = (json.loads((res / "sweeps" / "toy" / v / "cyl.metrics.json").read_text())
                     for v in ("angle_deg=45", "angle_deg=20"))
    assert first["status"] == "ok" and "same_wireframe_as" not in first, first
    assert second["same_wireframe_as"] == "results/sweeps/toy/angle_deg=45/cyl.metrics.json", second
    assert second["hausdorff"] == first["hausdorff"] is not None
    assert set(s[(s.method == "toy") & (s.model == "cyl") & (s.variant == "default")].status) == {"failed"}
    t2 = _table(work, "table2_distance")
    for col in ("Dihedral curves", "Dihedral length", "Dihedral pinned", "Dihedral junctions"):
        assert t2.loc["box", col] != "N.A."
    assert int(t2.loc["box", "Dihedral curves"]) == 12 and int(t2.loc["box", "Dihedral junctions"]) == 8


def test_sweeps_disabled_restore_the_plain_dag(tmp_path):
    work = _plan_dir(tmp_path, {"sweeps": {"enabled": False}})
    plan = snakemake(work, "-n", "--cores", "2")
    for rule in ("sweeps_swfg", "sweeps_dihedral", "sweeps_crest", "variant_collect", "table_budget",
                 "figure_ratedistortion"):
        assert f"rule {rule}:" not in plan
    assert re.search(r"evaluate\s+3\b", plan)  # swfg, dihedral, crest
    (tmp_path / "on").mkdir()
    on = snakemake(_plan_dir(tmp_path / "on"), "-n", "--cores", "2")
    for rule in ("sweeps_swfg", "sweeps_dihedral", "sweeps_crest"):  # one job per method and model
        assert re.search(rf"{rule}\s+1\b", on), on[-3000:]
    assert "rule ablation_swfg:" not in on and "rule table_ablation:" not in on  # `snakemake ablation` only


# --------------------------------------------------------------------------------------------
# the ablation of SWFG's steps (issue #16)

TOY_ABLATION = """
from swfg.pipeline import SWFGParams, extract as swfg_extract


def extract(V, F, params: SWFGParams, topo, say=None):
    # SWFG, except that it refuses the cylinder (> 1000 triangles) without Alg. 1 smoothing
    if not params.patches.smooth and len(F) > 1000:
        raise ValueError("toy refuses to run without Alg. 1")
    return swfg_extract(V, F, params, topo, say)
"""


@pytest.fixture(scope="module")
def ablation_dir(tmp_path_factory):
    work, meshes = _box_and_cylinder(tmp_path_factory.mktemp("ablation"), "toyablation", TOY_ABLATION)
    cfg = {"meshsets": [{"type": "folder", "path": str(meshes)}],
           "fixed_patches": {"box": 12, "cyl": 6},  # no search: seconds per point
           "methods": {"toy": {"entry": "toyablation:extract", "label": "Toy SWFG", "patches": True}},
           "ablation": {"method": "toy"}, "timeouts": {"extract": 120, "evaluate": 120}}
    (work / "config.yaml").write_text(json.dumps(cfg))
    env = {"PYTHONPATH": str(work)}
    log = snakemake(work, "--cores", "2", "ablation", timeout=600, env=env)
    return work, env, log


def test_ablation_target_builds_table_and_figure_with_failures_isolated(ablation_dir):
    work, env, log = ablation_dir
    res = work / "results"
    t = pd.read_csv(res / "tables" / "ablation.csv", comment="#", keep_default_na=False)
    t = t.set_index(["Variant", "Model"])
    # the failing point: N.A. with its reason; the same variant on the box and every other
    # variant on the cylinder have numbers
    bad = t.loc[("no Alg. 1 smoothing (§3.3.4)", "cyl")]
    assert bad["Status"] == "failed" and "toy refuses to run without Alg. 1" in bad["Reason"]
    assert bad["H"] == "N.A."
    assert t.loc[("no Alg. 1 smoothing (§3.3.4)", "box"), "Status"] == "ok"
    for variant in ("Toy SWFG (full)", "no coplanar merge (§3.3.1 a)", "no crest lines (§3.3.2-3)",
                    "no extension (Eq. 12-14)", "SWFG+"):
        assert t.loc[(variant, "cyl"), "H"] != "N.A.", variant
    # no stand-in: no Table 1 count, fixed n is N.A. with the reason
    from swfg.harness.config import NO_TABLE1

    assert t.loc[("fixed n = paper Table 1 (no search)", "box"), "Reason"] == NO_TABLE1
    assert not (res / "ablation" / "toy" / "fixed_n").exists()
    # 12 proxies on the box's 6 sides: the merge joins them, without it they stay apart
    assert float(t.loc[("Toy SWFG (full)", "box"), "patches"]) == 6
    nm = t.loc[("no coplanar merge (§3.3.1 a)", "box")]
    assert float(nm["patches"]) > 6 and nm["after merge"] == nm["VSA patches"]
    med = t.xs("median", level="Model")
    assert med.loc["no Alg. 1 smoothing (§3.3.4)", "models"] == "1/2"
    # the variant's own wireframe: its provenance says the step is off
    wire = json.loads((res / "ablation" / "toy" / "no_crest" / "cyl.wire.json").read_text())
    assert not any(c.get("stage") == "crest" for c in wire["curves"]) and wire["stats"]["n_crest_lines"] == 0
    assert (res / "figures" / "ablation.png").stat().st_size > 20_000
    # only the ablation's methods ran: no dihedral or crest-line job for it
    assert not (res / "metrics" / "dihedral").exists()
    # in its report, with the captions
    snakemake(work, "--cores", "1", "--report", "results/report_ablation.html", "ablation", env=env)
    html = (res / "report_ablation.html").read_text(errors="replace")
    assert "ablation.html" in html and "ablation.png" in html


def test_ablation_is_in_the_default_target_when_enabled(tmp_path):
    # (off by default: test_sweeps_disabled_restore_the_plain_dag)
    on = snakemake(_plan_dir(tmp_path, {"ablation": {"enabled": True}}), "-n", "--cores", "2")
    for rule in ("ablation_swfg", "table_ablation", "figure_ablation"):
        assert re.search(rf"{rule}\s+1\b", on), on[-3000:]
