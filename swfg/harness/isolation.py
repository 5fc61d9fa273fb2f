"""Running one workflow job: failure isolation for per-model jobs, logged failures for aggregates.

A per-model job (:data:`swfg.harness.jobs.JOBS` entry with ``isolated=True``) runs in a *child
interpreter* (:mod:`swfg.process`) under its wall-clock timeout, so that an exception, a crash
inside compiled code (gmsh, pymeshlab, numba), an out-of-memory kill or a hang all end the same
way: every declared output is written as a placeholder carrying ``status: failed`` and the reason
(:mod:`.records`; ``.png`` an N.A. picture, ``.html`` an N.A. paragraph, anything else empty), the
job exits 0, and Snakemake goes on with the other models. A job whose upstream record failed
passes the failure on without running. An aggregate job (collect, tables, the bar chart) runs in
the same way but a failure there is a harness bug: its traceback goes to the job's log and the
job fails, naming the log.

Interrupting Snakemake (SIGINT/SIGTERM to the job, or Snakemake itself killed) kills the child's
process group at once; no outputs are written, so the job reruns next time.
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
import time
import traceback
from pathlib import Path

from .. import process
from ..io import atomic_write
from . import records
from .placeholders import output_paths, remove_temps, write_failure


def _plain(value):
    """Snakemake Namedlist / io objects → JSON-able builtins."""
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return str(value)


def job_from_snakemake(name: str, smk) -> dict:
    """The JSON-able description of the Snakemake ``script:`` job ``smk`` running job ``name``."""
    from .jobs import JOBS

    timeout_key = JOBS[name].timeout
    timeout = (smk.config.get("timeouts") or {}).get(timeout_key) if timeout_key else None
    params = {k: _plain(v) for k, v in smk.params.items() if k != "job"}
    timeout = params.pop("timeout_s", None) or timeout  # a rule may set its own (a batch of points)
    return {
        "job": name,
        "rule": smk.rule,
        "wildcards": {k: str(v) for k, v in smk.wildcards.items()},
        "input": {k: _plain(v) for k, v in smk.input.items()},
        "output": {k: _plain(v) for k, v in smk.output.items()},
        "params": params,
        "log": str(smk.log[0]) if len(smk.log) else None,
        "timeout_s": float(timeout) if timeout else None,
        "threads": int(smk.threads),
    }


def run_job(name: str, smk) -> int:
    """Run job ``name`` of :data:`swfg.harness.jobs.JOBS` for a Snakemake job (see module doc)."""
    from .jobs import JOBS

    return run(job_from_snakemake(name, smk), JOBS[name])


def run(job: dict, spec) -> int:
    """Run one job description with the :class:`swfg.harness.jobs.Job` ``spec`` in a child
    interpreter (which imports ``spec.run`` by its module and name, as pickling would);
    isolated jobs turn failures into records."""
    job = dict(job, function=f"{spec.run.__module__}:{spec.run.__qualname__}")
    log_path = job.get("log")
    if log_path:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    log = open(log_path, "a", encoding="utf-8") if log_path else sys.stderr
    try:
        _log(log, f"job {job['job']} {job['wildcards']} start")
        up = records.first_failure({k: job["input"][k] for k in spec.upstream if k in job["input"]})
        if up is not None:
            _log(log, f"upstream failed, not running: {up['reason']}")
            write_failure(job, up["reason"], stage=records.UPSTREAM, origin=up["origin"])
            return 0
        t0 = time.perf_counter()
        reason = _run_child(job, log)
        elapsed = time.perf_counter() - t0
        if reason is None:
            missing = [p for p in output_paths(job) if not Path(p).exists()]
            if missing:
                reason = f"job finished without writing {', '.join(missing)}"
        if reason is None:
            _log(log, f"done in {elapsed:.2f} s")
            return 0
        _log(log, f"FAILED after {elapsed:.2f} s: {reason}")
        if not spec.isolated:
            raise SystemExit(f"job {job['job']} failed: {reason} (traceback in {log_path or 'stderr'})")
        write_failure(job, reason, elapsed_s=elapsed)
        return 0
    except process.Interrupted as exc:
        _log(log, f"interrupted ({exc}): outputs not written")
        remove_temps(job)
        raise SystemExit(process.INTERRUPTED) from None
    finally:
        if log is not sys.stderr:
            log.close()


def _log(log, msg: str) -> None:
    print(f"[swfg.harness {time.strftime('%H:%M:%S')}] {msg}", file=log, flush=True)


def _is_snakemake(argv: list[bytes]) -> bool:
    """``python -m snakemake ...`` or a ``snakemake`` executable (not a file under .snakemake/)."""
    head = argv[:3]
    return any(a == b"snakemake" for a in head[1:]) and b"-m" in head or \
        any(os.path.basename(a) == b"snakemake" for a in head)


def _snakemake_pid() -> int | None:
    """The nearest ancestor process running Snakemake (watched, so that a killed Snakemake takes
    its jobs with it: a job's parent may be Snakemake itself or a shell it started)."""
    pid = os.getppid()
    for _ in range(8):
        try:
            argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
            stat = Path(f"/proc/{pid}/stat").read_text()
        except OSError:
            return None
        if _is_snakemake(argv):
            return pid
        pid = int(stat.rsplit(")", 1)[1].split()[1])
        if pid <= 1:
            return None
    return None


def _run_child(job: dict, log) -> str | None:
    """Run the job in ``python -m swfg.harness JOB``; the failure reason, or None on success."""
    with tempfile.TemporaryDirectory(prefix="swfg-job-") as tmp:
        job_file = Path(tmp) / "job.json"
        reason_file = Path(tmp) / "reason.txt"
        job_file.write_text(json.dumps(dict(job, reason_file=str(reason_file))))
        watch = _snakemake_pid()
        _log(log, f"child of Snakemake process {watch}" if watch else "no Snakemake process to watch")
        try:
            code = process.run([sys.executable, "-m", "swfg.harness", str(job_file)],
                               timeout=job.get("timeout_s"), watch_pid=watch,
                               stdout=log, stderr=log, env=_child_env(job.get("threads", 1)))
        except process.TimedOut as exc:
            remove_temps(job)
            return f"timeout: {exc} (job timeout)"
        if code == 0:
            return None
        if reason_file.exists():
            return reason_file.read_text(encoding="utf-8").strip() or "job raised an exception"
        if code < 0:
            return f"crashed: killed by signal {-code} (segfault, out of memory or kill)"
        return f"crashed: child exited with status {code}"


def _child_env(threads: int) -> dict:
    """Pin the child's thread pools to the job's ``threads`` so parallel jobs do not
    oversubscribe the cores (BLAS, OpenMP, numba, libigl's parallel_for)."""
    env = dict(os.environ, MPLBACKEND="Agg")
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS",
                "IGL_NUM_THREADS"):
        env[var] = str(max(1, int(threads or 1)))
    return env


def child_main(job_file: str) -> int:
    """Child side: run the job's function; on exception save the reason and exit 1."""
    import importlib

    job = json.loads(Path(job_file).read_text())
    try:
        module, _, name = job["function"].partition(":")
        getattr(importlib.import_module(module), name)(job)
        return 0
    except BaseException as exc:  # noqa: BLE001 — every failure becomes a record
        traceback.print_exc()
        msg = f"{type(exc).__name__}: {exc}".strip()
        atomic_write(job["reason_file"], msg[:2000])
        return 1


def failed_outputs(results="results") -> list[str]:
    """Records of jobs that failed themselves (not by propagation), e.g. to rerun them after a
    fix: ``snakemake --cores 2 --forcerun $(python -m swfg.harness failed)``."""
    out = []
    for p in sorted(Path(results).glob("**/*.json")):
        # extraction records, metrics records, and a study's points' metrics
        if p.name.endswith((".record.json", ".metrics.json")) or p.parent.parent.name == "metrics":
            rec = records.read(p)
            if rec["status"] == records.FAILED and rec.get("stage") != records.UPSTREAM:
                out.append(str(p))
    return out
