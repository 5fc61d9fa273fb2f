"""The workflow's job wrapper (swfg.harness.isolation) and the child process it uses
(swfg.process): every way a job can fail becomes a failed record; aggregates fail loudly with
their traceback in their log; signals and dead parents stop the child at once."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from swfg import process
from swfg.harness import isolation, records
from swfg.harness.jobs import JOBS, Job
from swfg.io import read_json, write_json

HERE = Path(__file__).resolve().parent


# job functions the child interpreter imports as "test_harness:<name>"
def ok_job(job):
    write_json(job["output"]["record"], {"status": "ok", "x": 1})
    Path(job["output"]["blob"]).write_bytes(b"data")


def raising_job(job):
    raise ValueError("mesh.obj: 3 vertices have non-finite coordinates")


def sleeping_job(job):
    time.sleep(60)


def crashing_job(job):
    os.kill(os.getpid(), 9)  # as an out-of-memory kill or a segfault in compiled code would


def lazy_job(job):
    pass  # "succeeds" without writing its outputs


@pytest.fixture
def job(tmp_path, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]))

    def make(name, timeout_s=None, inputs=None):
        return {"job": name, "rule": "r", "wildcards": {"model": "m1"},
                "input": inputs or {}, "threads": 1, "timeout_s": timeout_s,
                "output": {"record": str(tmp_path / "out" / "m1.json"),
                           "blob": str(tmp_path / "out" / "m1.ply"),
                           "png": str(tmp_path / "out" / "m1.png")},
                "params": {}, "log": str(tmp_path / "logs" / "m1.log")}
    return make


def spec(fn, **kw):
    fn.__module__ = "test_harness"  # what the child imports (tests/ is on its PYTHONPATH)
    return Job(fn, **kw)


def test_success_writes_outputs_and_log(job):
    j = job("ok")
    j["output"].pop("png")
    assert isolation.run(j, spec(ok_job)) == 0
    assert read_json(j["output"]["record"]) == {"status": "ok", "x": 1}
    assert "done in" in Path(j["log"]).read_text()


@pytest.mark.parametrize("fn, timeout, expect", [
    (raising_job, None, "ValueError: mesh.obj: 3 vertices have non-finite coordinates"),
    (sleeping_job, 1.0, "timeout"),
    (crashing_job, None, "signal 9"),
    (lazy_job, None, "without writing"),
])
def test_every_failure_becomes_a_record(job, fn, timeout, expect):
    j = job("x", timeout_s=timeout)
    t0 = time.perf_counter()
    assert isolation.run(j, spec(fn)) == 0  # the workflow goes on
    assert time.perf_counter() - t0 < 30
    rec = read_json(j["output"]["record"])
    assert rec["status"] == "failed" and expect in rec["reason"]
    assert rec["model"] == "m1" and rec["stage"] == "x"
    assert Path(j["output"]["blob"]).read_bytes() == b""       # placeholder, never half-written
    assert Path(j["output"]["png"]).read_bytes()[:4] == b"\x89PNG"  # an N.A. picture
    assert "FAILED" in Path(j["log"]).read_text()


def test_upstream_failure_propagates_without_running(job, tmp_path):
    up = tmp_path / "up.json"
    write_json(up, {"status": "failed", "stage": "mesh", "reason": "empty file"})
    j = job("x", inputs={"record_mesh": str(up)})
    isolation.run(j, spec(ok_job, upstream=("record_mesh",)))
    rec = read_json(j["output"]["record"])
    assert rec["status"] == "failed" and rec["stage"] == "upstream"
    assert rec["origin"] == "mesh" and rec["reason"] == "mesh failed: empty file"
    # and one more hop keeps the origin and the reason unchanged
    j2 = job("y", inputs={"record_x": j["output"]["record"]})
    j2["output"] = {"record": str(tmp_path / "out2.json")}
    isolation.run(j2, spec(ok_job, upstream=("record_x",)))
    rec2 = read_json(j2["output"]["record"])
    assert rec2["origin"] == "mesh" and rec2["reason"] == "mesh failed: empty file"


def test_ok_upstream_runs(job, tmp_path):
    up = tmp_path / "up.json"
    write_json(up, {"status": "ok", "stage": "mesh"})
    j = job("x", inputs={"record_mesh": str(up)})
    j["output"].pop("png")
    isolation.run(j, spec(ok_job, upstream=("record_mesh",)))
    assert read_json(j["output"]["record"])["status"] == "ok"


def test_aggregate_failure_stops_the_run_with_the_traceback_in_its_log(job):
    j = job("tables")
    with pytest.raises(SystemExit, match=f"job tables failed: ValueError.*traceback in {j['log']}"):
        isolation.run(j, spec(raising_job, isolated=False))
    log = Path(j["log"]).read_text()
    assert "Traceback (most recent call last)" in log and "non-finite coordinates" in log
    assert not Path(j["output"]["record"]).exists()  # no failure record: it is not a model's N.A.


def test_batch_isolates_each_part(tmp_path, monkeypatch):
    """jobs.batch (a model's pictures in one process): a part that raises and a part whose
    upstream failed each get their own failure placeholders, and the other parts still run."""
    from swfg.harness import jobs

    monkeypatch.setitem(jobs.JOBS, "ok", Job(ok_job))
    monkeypatch.setitem(jobs.JOBS, "boom", Job(raising_job))
    monkeypatch.setitem(jobs.JOBS, "needs_x", Job(ok_job, upstream=("record_x",)))
    up = tmp_path / "x.json"
    write_json(up, {"status": "failed", "stage": "extract", "reason": "no curves"})
    out = {k: str(tmp_path / "out" / k) for k in ("a.json", "a.ply", "b.json", "b.png", "c.json", "c.ply")}
    parts = [{"job": "boom", "input": {}, "output": {"record": "b.json", "png": "b.png"}},
             {"job": "needs_x", "input": {"record_x": "x"}, "output": {"record": "c.json", "blob": "c.ply"}},
             {"job": "ok", "input": {}, "output": {"record": "a.json", "blob": "a.ply"},
              "wildcards": {"method": "m"}}]
    jobs.batch({"job": "batch", "wildcards": {"model": "m1"}, "input": {"x": str(up)}, "output": out,
                "params": {"parts": parts}})
    b = read_json(out["b.json"])
    assert b["status"] == "failed" and "ValueError: mesh.obj" in b["reason"] and b["model"] == "m1"
    assert Path(out["b.png"]).read_bytes()[:4] == b"\x89PNG"
    c = read_json(out["c.json"])
    assert c["stage"] == "upstream" and c["origin"] == "extract" and "no curves" in c["reason"]
    assert Path(out["c.ply"]).read_bytes() == b""
    assert read_json(out["a.json"]) == {"status": "ok", "x": 1}
    assert Path(out["a.ply"]).read_bytes() == b"data"


def test_jobs_table_names_library_functions():
    from swfg.harness import jobs

    assert JOBS["extract"].run is jobs.extract and JOBS["extract"].isolated
    assert not JOBS["tables"].isolated and JOBS["evaluate"].upstream == ("record_mesh", "record_extract")


def test_failed_outputs_lists_origins_only(tmp_path):
    r = tmp_path / "results"
    write_json(r / "meshes" / "a.record.json", {"status": "failed", "stage": "mesh", "reason": "x"})
    write_json(r / "meshes" / "b.record.json", {"status": "ok"})
    write_json(r / "wireframes" / "swfg" / "a.record.json", {"status": "failed", "stage": "upstream"})
    write_json(r / "wireframes" / "swfg" / "b.wire.json", {"status": "failed", "stage": "extract"})
    write_json(r / "wireframes" / "swfg" / "b.record.json", {"status": "failed", "stage": "extract"})
    write_json(r / "metrics" / "crest" / "b.json", {"status": "failed", "stage": "evaluate"})
    got = [Path(p).relative_to(r).as_posix() for p in isolation.failed_outputs(r)]
    assert got == ["meshes/a.record.json", "metrics/crest/b.json", "wireframes/swfg/b.record.json"]


def test_unreadable_record_reads_as_failure(tmp_path):
    (tmp_path / "r.json").write_text("{not json")
    rec = records.read(tmp_path / "r.json")
    assert rec["status"] == "failed" and "unreadable" in rec["reason"]


# --------------------------------------------------------------------------------------------
# signals and orphans (swfg.process)

BUSY = "import time\nwhile True: pass\n"  # a busy loop: like compiled code, no signal checks needed


def _children_of(pid):
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    return [int(x) for x in out.split()]


def test_sigint_kills_the_child_group_promptly(tmp_path):
    """A parent running a busy child gets SIGINT: it exits 130 within a few seconds and leaves
    no process of the child's group alive."""
    script = tmp_path / "parent.py"
    script.write_text(
        "import sys\nfrom swfg import process\n"
        f"try:\n    process.run([sys.executable, '-c', {BUSY!r}])\n"
        "except process.Interrupted:\n    print('interrupted', flush=True); sys.exit(130)\n")
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    time.sleep(2.0)
    kids = _children_of(parent.pid)
    assert kids, "the child did not start"
    t0 = time.perf_counter()
    parent.send_signal(signal.SIGINT)
    out, _ = parent.communicate(timeout=10)
    assert time.perf_counter() - t0 < 5
    assert parent.returncode == 130 and out.strip() == "interrupted"
    time.sleep(0.2)
    assert not any(process.alive(k) for k in kids)


def test_child_dies_with_a_killed_parent(tmp_path):
    """SIGKILL of the parent (no handler can run) still takes the child along (PDEATHSIG)."""
    pid_file = tmp_path / "child.pid"
    child = f"import os\nopen({str(pid_file)!r}, 'w').write(str(os.getpid()))\n" + BUSY
    script = tmp_path / "parent.py"
    script.write_text(f"import sys\nfrom swfg import process\nprocess.run([sys.executable, '-c', {child!r}])\n")
    parent = subprocess.Popen([sys.executable, str(script)])
    for _ in range(100):
        if pid_file.exists() and pid_file.read_text():
            break
        time.sleep(0.1)
    kid = int(pid_file.read_text())
    parent.kill()
    parent.wait()
    for _ in range(50):
        if not process.alive(kid):
            break
        time.sleep(0.1)
    assert not process.alive(kid)


def test_watched_process_gone_stops_the_child():
    watched = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(1)"])
    t0 = time.perf_counter()
    with pytest.raises(process.Interrupted, match="is gone"):
        process.run([sys.executable, "-c", BUSY], watch_pid=watched.pid)
    watched.wait()
    assert time.perf_counter() - t0 < 5


def _square(x):
    return x * x


def _fail(x):
    raise ValueError(f"no {x}")


def _vanish(x):
    os._exit(3)


def _spin(x):
    while True:
        pass


def test_forked_returns_the_result_and_raises_the_childs_error():
    import numpy as np

    a = np.arange(10.0)
    with process.Forked(_square, a) as bg:  # the argument reaches the child by fork, not by pickle
        assert np.array_equal(bg.result(), a * a) and bg.result() is bg.result()
        assert bg.timing["wall_s"] >= 0 and bg.timing["cpu_s"] >= 0
    with process.Forked(_fail, 7) as bg, pytest.raises(ValueError, match="no 7"):
        bg.result()
    with process.Forked(_vanish, 0) as bg, pytest.raises(RuntimeError, match="died .exit code 3"):
        bg.result()


class _OneWay(Exception):
    """Pickles, but does not unpickle (its __init__ wants two arguments, its args hold one)."""

    def __init__(self, a, b):
        super().__init__(f"{a} and {b}")


def _one_way(x):
    raise _OneWay(x, "more")


def test_an_error_that_does_not_unpickle_comes_back_as_its_traceback():
    """The child's exception is sent as it is only when it survives pickle both ways: one that
    pickles but does not unpickle broke the parent's receive with a TypeError of its own."""
    with process.Forked(_one_way, 7) as bg, pytest.raises(RuntimeError, match=r"_OneWay: 7 and more"):
        bg.result()


def _scaled(a, k):
    if k < 0:
        raise ValueError(f"negative {k}")
    return a * k


def test_worker_answers_jobs_in_order_without_blocking_on_big_messages():
    """Several 8 MB jobs sent before any result is asked for: the child reads them as they come
    (a pipe holds ~64 KB), so neither side waits on the other; each result is its own job's."""
    import numpy as np

    a = np.arange(1_000_000, dtype=np.float64)  # inherited by fork
    with process.Worker(_scaled, a) as w:
        assert w.forked
        waits = [w.submit(k) for k in range(4)] + [w.submit(-1), w.submit(5)]
        assert np.array_equal(waits[2](), 2 * a) and np.array_equal(waits[0](), 0 * a)  # any order
        with pytest.raises(ValueError, match="negative -1"):
            waits[4]()
        assert np.array_equal(waits[5](), 5 * a) and np.array_equal(waits[3](), 3 * a)
        assert w.timing["wall_s"] >= 0
    with process.Worker(_scaled, a, fork=False) as w:  # in place, when waited for
        assert not w.forked and np.array_equal(w.submit(2)(), 2 * a)


_LOADED = []


def _loaded(k):
    return len(_LOADED) + k


def test_worker_forks_at_its_first_job():
    """The child inherits what this process did between making the Worker and its first job
    (the search builds its first candidate, loading numba's kernels, before its scorer forks)."""
    with process.Worker(_loaded) as w:
        assert w.forked and w._proc is None
        _LOADED.append("kernels")
        try:
            assert w.submit(1)() == 2
        finally:
            _LOADED.clear()


def _slow_square(x):
    time.sleep(0.3)
    return x * x


def test_worker_runs_its_idle_tasks_while_waiting():
    """Tasks run in this process while a result is awaited, each once and in order, one that
    raises dropped; in place there is no wait, and they are not run."""
    ran = []
    with process.Worker(_slow_square) as w:
        w.meanwhile([lambda: ran.append((1, os.getpid())), lambda: 1 / 0, lambda: ran.append((2, os.getpid()))])
        assert w.submit(3)() == 9 and ran == [(1, os.getpid()), (2, os.getpid())]  # the failing one dropped
        assert w.submit(4)() == 16 and len(ran) == 2  # each once
    with process.Worker(_slow_square, fork=False) as w:
        w.meanwhile([lambda: ran.append(3)])
        assert w.submit(2)() == 4 and len(ran) == 2


def _sleepy_square(x):
    time.sleep(1.0)
    return x * x


def _busy_square(x):
    t = time.process_time()
    while time.process_time() - t < 0.6:
        pass
    return x * x


def test_worker_wait_gives_up_on_a_starved_child_only():
    """``wait(starved=s)`` raises Starved for a child that, waited for, uses (almost) no CPU,
    leaving its job pending; a child using a whole core is waited for to the end."""
    with process.Worker(_sleepy_square) as w:  # sleeps 1 s: no CPU
        wait = w.submit(3)
        t0 = time.perf_counter()
        with pytest.raises(process.Starved, match="of CPU in"):
            wait(starved=0.1)
        assert time.perf_counter() - t0 < 2 * process.STARVED_WINDOW < 1  # a window, not the whole job
        assert wait() == 9  # still pending, and delivered
    with process.Worker(_busy_square) as w:
        assert w.submit(4)(starved=0.1) == 16 and w.timing["cpu_s"] >= 0.6
    with process.Worker(_square, fork=False) as w:  # in place (a daemonic process): computed
        assert w.submit(5)(starved=0.1) == 25


@pytest.mark.skipif(not Path("/proc/loadavg").exists(), reason="reads Linux's /proc/loadavg")
def test_cores_taken_sees_busy_processes():
    from contextlib import ExitStack

    with ExitStack() as stack:
        for _ in range(os.cpu_count() or 1):  # spinning: always runnable
            stack.enter_context(process.Forked(_spin, 0))
        time.sleep(0.1)
        assert process.cores_taken(0)
        assert not process.cores_taken(10 ** 6)


def _policy():
    process.lowest_priority()
    return os.sched_getscheduler(0), os.getpriority(os.PRIO_PROCESS, 0)


@pytest.mark.skipif(not hasattr(os, "SCHED_IDLE"), reason="SCHED_IDLE is Linux's")
def test_lowest_priority_is_sched_idle():
    with process.Forked(_policy) as bg:  # irreversible: in a child
        assert bg.result()[0] == os.SCHED_IDLE
    assert os.sched_getscheduler(0) != os.SCHED_IDLE


def test_worker_that_died_is_reported_and_never_written_to():
    """A job for a dead child raises "died" at its wait, and submitting it does not write to the
    dead pipe, which with SIGPIPE at its default (as after gmsh.initialize) would end this
    process."""
    import signal

    old = signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    try:
        with process.Worker(_square) as w:
            assert w.submit(2)() == 4  # the first job forks the child
            w._proc.kill()
            w._proc.join()
            wait = w.submit(3)
            with pytest.raises(RuntimeError, match="died"):
                wait()
    finally:
        signal.signal(signal.SIGPIPE, old)


def test_forked_child_is_killed_when_the_block_is_left():
    t0 = time.perf_counter()
    with process.Forked(_spin, 0) as bg:
        pid = bg._proc.pid
        assert process.alive(pid)
    assert not process.alive(pid) and time.perf_counter() - t0 < 5


def test_forked_work_runs_in_place_inside_a_daemonic_process():
    """A multiprocessing.Pool worker may not fork: Forked computes there, when asked."""
    import multiprocessing

    with multiprocessing.get_context("fork").Pool(1) as pool:
        assert pool.apply(_forked_square_pid, (3,)) == (9, True)


def _forked_square_pid(x):
    with process.Forked(os.getpid) as bg:
        return _square(x), bg.result() == os.getpid()
