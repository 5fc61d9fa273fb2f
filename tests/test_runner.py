"""The failure-isolating job wrapper: every way a stage can fail becomes a failed record."""
from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from swfg import runner
from swfg.io import read_json, write_json

HERE = Path(__file__).resolve().parent


# stage functions the child interpreter imports as "test_runner:<name>"
def ok_stage(job):
    write_json(job["output"]["record"], {"status": "ok", "x": 1})
    Path(job["output"]["blob"]).write_bytes(b"data")


def raising_stage(job):
    raise ValueError("mesh.obj: 3 vertices have non-finite coordinates")


def sleeping_stage(job):
    time.sleep(60)


def crashing_stage(job):
    os.kill(os.getpid(), 9)  # as an out-of-memory kill or a segfault in compiled code would


def lazy_stage(job):
    pass  # "succeeds" without writing its outputs


@pytest.fixture
def job(tmp_path, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]))

    def make(stage, timeout_s=None, inputs=None):
        return {"stage": f"test_runner:{stage}", "rule": "r", "wildcards": {"model": "m1"},
                "input": inputs or {}, "threads": 1, "timeout_s": timeout_s,
                "output": {"record": str(tmp_path / "out" / "m1.json"),
                           "blob": str(tmp_path / "out" / "m1.ply"),
                           "png": str(tmp_path / "out" / "m1.png")},
                "params": {}, "log": str(tmp_path / "logs" / "m1.log")}
    return make


def test_success_writes_outputs_and_log(job, tmp_path):
    j = job("ok_stage")
    j["output"].pop("png")
    assert runner.run(j) == 0
    assert read_json(j["output"]["record"]) == {"status": "ok", "x": 1}
    assert "done in" in Path(j["log"]).read_text()


@pytest.mark.parametrize("stage, timeout, expect", [
    ("raising_stage", None, "ValueError: mesh.obj: 3 vertices have non-finite coordinates"),
    ("sleeping_stage", 1.0, "timeout"),
    ("crashing_stage", None, "signal 9"),
    ("lazy_stage", None, "without writing"),
])
def test_every_failure_becomes_a_record(job, stage, timeout, expect):
    j = job(stage, timeout_s=timeout)
    t0 = time.perf_counter()
    assert runner.run(j) == 0  # the workflow goes on
    assert time.perf_counter() - t0 < 30
    rec = read_json(j["output"]["record"])
    assert rec["status"] == "failed" and expect in rec["reason"]
    assert rec["model"] == "m1" and rec["stage"] == f"test_runner:{stage}"
    assert Path(j["output"]["blob"]).read_bytes() == b""       # placeholder, never half-written
    assert Path(j["output"]["png"]).read_bytes()[:4] == b"\x89PNG"  # an N.A. picture
    assert "FAILED" in Path(j["log"]).read_text()


def test_upstream_failure_propagates_without_running(job, tmp_path):
    up = tmp_path / "up.json"
    write_json(up, {"status": "failed", "stage": "mesh", "reason": "empty file"})
    j = job("ok_stage", inputs={"record_mesh": str(up)})
    runner.run(j)
    rec = read_json(j["output"]["record"])
    assert rec["status"] == "failed" and rec["stage"] == "upstream"
    assert rec["origin"] == "mesh" and rec["reason"] == "mesh failed: empty file"
    # and one more hop keeps the origin and the reason unchanged
    j2 = job("ok_stage", inputs={"record_x": j["output"]["record"]})
    j2["output"] = {"record": str(tmp_path / "out2.json")}
    runner.run(j2)
    rec2 = read_json(j2["output"]["record"])
    assert rec2["origin"] == "mesh" and rec2["reason"] == "mesh failed: empty file"


def test_ok_upstream_runs(job, tmp_path):
    up = tmp_path / "up.json"
    write_json(up, {"status": "ok"})
    j = job("ok_stage", inputs={"record_mesh": str(up)})
    j["output"].pop("png")
    runner.run(j)
    assert read_json(j["output"]["record"])["status"] == "ok"


def test_inline_run_propagates_errors(job):
    j = job("raising_stage")
    with pytest.raises(ValueError, match="non-finite"):
        runner.run_inline(j)


def test_stage_function_resolution():
    from swfg import stages

    assert runner.stage_function("mesh") is stages.mesh
    assert runner.stage_function("swfg.stages:extract") is stages.extract
    with pytest.raises(AttributeError):
        runner.stage_function("no_such_stage")



def test_failed_outputs_lists_origins_only(tmp_path):
    r = tmp_path / "results"
    write_json(r / "meshes" / "a.record.json", {"status": "failed", "stage": "mesh", "reason": "x"})
    write_json(r / "meshes" / "b.record.json", {"status": "ok"})
    write_json(r / "wireframes" / "swfg" / "a.record.json", {"status": "failed", "stage": "upstream"})
    write_json(r / "wireframes" / "swfg" / "b.wire.json", {"status": "failed", "stage": "extract"})
    write_json(r / "wireframes" / "swfg" / "b.record.json", {"status": "failed", "stage": "extract"})
    write_json(r / "metrics" / "crest" / "b.json", {"status": "failed", "stage": "evaluate"})
    got = [Path(p).relative_to(r).as_posix() for p in runner.failed_outputs(r)]
    assert got == ["meshes/a.record.json", "metrics/crest/b.json", "wireframes/swfg/b.record.json"]
