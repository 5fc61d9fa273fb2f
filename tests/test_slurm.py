"""A real SLURM run of the workflow (marker ``slurm``; skipped unless ``sinfo`` answers).

``make test-slurm`` installs Debian's slurm and munge and the executor plugin, starts a one-node
cluster with tests/slurm/start.sh and runs this file: the workflow on two small models (a gmsh
example meshed at 3000 triangles, and a broken mesh file that must end as N.A. rows, not a
failed run) under ``--executor slurm --profile workflow/profiles/slurm`` must give the same
tables as a local ``--cores 2`` run, timing columns aside. Set SWFG_REQUIRE_SLURM=1 to turn the
skip into a failure (make test-slurm does).
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile")]
#: Table 3 columns that differ between any two runs
TIMING = re.compile(r"time \(s\)|CPU %|memory \(MB\)")


def _missing() -> str | None:
    """Why this test cannot run here, or None."""
    if shutil.which("sinfo") is None:
        return "no SLURM here (sinfo not found; make test-slurm installs and starts one)"
    try:
        proc = subprocess.run(["sinfo", "-h", "-o", "%a"], capture_output=True, text=True, timeout=8)
    except subprocess.TimeoutExpired:
        return "sinfo did not answer within 8 s"
    if proc.returncode != 0 or "up" not in proc.stdout:
        return f"sinfo found no partition that is up: {(proc.stderr or proc.stdout).strip()[:200]}"
    try:
        import snakemake_executor_plugin_slurm  # noqa: F401
    except ImportError:
        return "snakemake-executor-plugin-slurm not installed (pip install -e '.[slurm]')"
    return None


REASON = _missing()
if REASON and os.environ.get("SWFG_REQUIRE_SLURM"):
    raise RuntimeError(f"SWFG_REQUIRE_SLURM is set but {REASON}")
pytestmark = [pytest.mark.slurm, pytest.mark.timeout(1800),
              pytest.mark.skipif(REASON is not None, reason=str(REASON))]


def _tables(results: Path) -> dict:
    """{csv name: (caption lines, table without timing columns)}."""
    out = {}
    for path in sorted((results / "tables").glob("*.csv")):
        captions = [line for line in path.read_text().splitlines() if line.startswith("#")]
        df = pd.read_csv(path, comment="#")
        out[path.name] = (captions, df[[c for c in df.columns if not TIMING.search(c)]])
    return out


def test_slurm_run_matches_local(tmp_path):
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    (meshes / "broken.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 9\n")  # index out of range
    config = tmp_path / "config.yaml"
    config.write_text(f"meshsets: [{{type: gmsh-examples, n_triangles: 3000}}, {{type: folder, path: {meshes}}}]\n"
                      "models: [component8, broken]\nfigures: {enabled: false}\n")
    common = ["--configfile", str(config)]
    local = subprocess.Popen(
        SNAKEMAKE + ["--directory", str(tmp_path / "local"), "--cores", "2",
                     "--profile", str(ROOT / "workflow/profiles/default")] + common,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    # the test cluster has no accounting database: no account, status from squeue, quick polls
    slurm = subprocess.run(
        SNAKEMAKE + ["--directory", str(tmp_path / "slurm"), "--executor", "slurm",
                     "--profile", str(ROOT / "workflow/profiles/slurm"), "--slurm-no-account",
                     "--slurm-status-command", "squeue", "--slurm-init-seconds-before-status-checks", "5"]
        + common, capture_output=True, text=True, timeout=1500)
    local_out, _ = local.communicate(timeout=1500)
    assert local.returncode == 0, local_out[-3000:]
    assert slurm.returncode == 0, (slurm.stdout + slurm.stderr)[-4000:]
    log = slurm.stdout + slurm.stderr
    # every per-model job went through sbatch: 2 meshes, every method x 2 models x (extract, evaluate)
    import yaml

    n_methods = len(yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["methods"])
    submitted = re.findall(r"has been submitted with SLURM jobid (\d+)", log)
    assert len(set(submitted)) == 2 + n_methods * 2 * 2, log[-3000:]
    # the failure-isolating runner's child process worked inside the slurm jobs
    runner_log = (tmp_path / "slurm/results/logs/evaluate/swfg/component8.log").read_text()
    assert re.search(r"done in [\d.]+ s", runner_log), runner_log

    ours, theirs = _tables(tmp_path / "slurm/results"), _tables(tmp_path / "local/results")
    assert sorted(ours) == sorted(theirs) and "table2_distance.csv" in ours
    status = ours["status.csv"][1]
    assert sorted(zip(status.Model, status.Status)) == [("broken", "failed")] * n_methods + [("component8", "ok")] * n_methods
    table2 = ours["table2_distance.csv"][1].set_index("Model")
    assert pd.to_numeric(table2.loc["component8"], errors="coerce").notna().sum() >= 2 * n_methods  # real numbers
    for name in ours:
        assert ours[name][0] == theirs[name][0], name
        pd.testing.assert_frame_equal(ours[name][1], theirs[name][1], check_exact=False, rtol=1e-9,
                                      obj=name)
