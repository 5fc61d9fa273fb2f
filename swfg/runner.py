"""Failure-isolating job wrapper for the workflow (DESIGN.md §3: a failed model is N.A., not a
stopped run).

Each workflow job calls :func:`run_job` from its thin script. The stage itself
(:mod:`swfg.stages`) runs in a *child interpreter* under a wall-clock timeout, so that an
exception, a crash inside compiled code (gmsh, pymeshlab, numba), an out-of-memory kill or a
hang all end the same way: every declared output is written as a placeholder carrying
``status: failed`` and the reason, the job exits 0, and Snakemake goes on with the other
models. Downstream jobs see the failed record among their inputs and propagate it without
running (``stage: upstream``). All writes are atomic (:mod:`swfg.io`), so an interrupted job
never leaves an output that looks finished.

Placeholders by suffix: ``.json`` — the failure record; ``.png`` — a picture saying N.A. and why;
anything else — an empty file (readers check the record first, never the placeholder).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

from .io import atomic_write, read_json, write_json

FAILED = "failed"
#: Inputs whose name starts with this are status records checked before a stage runs.
RECORD_PREFIX = "record"


def _plain(value):
    """Snakemake Namedlist / io objects → JSON-able builtins."""
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return str(value)


def job_from_snakemake(stage: str, smk) -> dict:
    """The job description (JSON-able) of a Snakemake ``script:`` job."""
    params = {k: _plain(v) for k, v in smk.params.items()}
    return {
        "stage": stage,
        "rule": smk.rule,
        "wildcards": {k: str(v) for k, v in smk.wildcards.items()},
        "input": {k: _plain(v) for k, v in smk.input.items()},
        "output": {k: _plain(v) for k, v in smk.output.items()},
        "params": params,
        "log": str(smk.log[0]) if len(smk.log) else None,
        "timeout_s": _timeout(stage, smk.config),
        "threads": int(smk.threads),
    }


def _timeout(stage: str, config: dict) -> float | None:
    """The job's wall-clock limit from ``config["timeouts"]`` (not a rule parameter, so that
    changing a limit does not rerun finished jobs): ``figure_*`` stages share ``figures``."""
    key = "figures" if stage.startswith("figure") else stage
    value = (config.get("timeouts") or {}).get(key)
    return float(value) if value else None


def run_job(stage: str, smk, isolate: bool = True) -> int:
    """Run ``swfg.stages.<stage>`` for a Snakemake job.

    ``isolate=True`` (per-model jobs): in a child under the timeout, always returning 0 (see
    module doc). ``isolate=False`` (aggregates: a failure there is a harness bug that must stop
    the run): in this process, output to the job log, exceptions propagate.
    """
    job = job_from_snakemake(stage, smk)
    return run(job) if isolate else run_inline(job)


def run_inline(job: dict) -> int:
    """Run a stage in this process with stdout/stderr appended to the job log."""
    import contextlib

    log_path = job.get("log")
    with contextlib.ExitStack() as stack:
        if log_path:
            Path(log_path).parent.mkdir(parents=True, exist_ok=True)
            fh = stack.enter_context(open(log_path, "a", encoding="utf-8"))
            stack.enter_context(contextlib.redirect_stdout(fh))
            stack.enter_context(contextlib.redirect_stderr(fh))
        _log(sys.stdout, f"stage {job['stage']} start (not isolated)")
        stage_function(job["stage"])(job)
        _log(sys.stdout, "done")
    return 0


def run(job: dict) -> int:
    """Run one job description in a child interpreter; on failure write failure records."""
    log_path = job.get("log")
    if log_path:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    log = open(log_path, "a", encoding="utf-8") if log_path else sys.stderr
    try:
        _log(log, f"stage {job['stage']} {job['wildcards']} start")
        upstream = upstream_failure(job)
        if upstream is not None:
            _log(log, f"upstream failed, not running: {upstream['reason']}")
            write_failure(job, upstream["reason"], stage="upstream",
                          origin=upstream.get("origin") or upstream.get("stage"))
            return 0
        t0 = time.perf_counter()
        reason = _run_child(job, log)
        elapsed = time.perf_counter() - t0
        if reason is None:
            missing = [p for p in _output_paths(job) if not Path(p).exists()]
            if missing:
                reason = f"stage finished without writing {', '.join(missing)}"
        if reason is not None:
            _log(log, f"FAILED after {elapsed:.2f} s: {reason}")
            write_failure(job, reason, elapsed_s=elapsed)
        else:
            _log(log, f"done in {elapsed:.2f} s")
    except Exception as exc:  # the wrapper itself must not stop the workflow either
        reason = f"runner error: {type(exc).__name__}: {exc}"
        print(traceback.format_exc(), file=log, flush=True)
        write_failure(job, reason)
    finally:
        if log is not sys.stderr:
            log.close()
    return 0


def _log(log, msg: str) -> None:
    print(f"[swfg.runner {time.strftime('%H:%M:%S')}] {msg}", file=log, flush=True)


def _run_child(job: dict, log) -> str | None:
    """Run the stage in ``python -m swfg.runner JOB``; the failure reason, or None on success."""
    with tempfile.TemporaryDirectory(prefix="swfg-job-") as tmp:
        job_file = Path(tmp) / "job.json"
        reason_file = Path(tmp) / "reason.txt"
        job_file.write_text(json.dumps(dict(job, reason_file=str(reason_file))))
        timeout = job.get("timeout_s")
        try:
            proc = subprocess.run([sys.executable, "-m", "swfg.runner", str(job_file)],
                                  stdout=log, stderr=log, timeout=timeout, check=False,
                                  env=_child_env(job.get("threads", 1)))
        except subprocess.TimeoutExpired:
            return f"timeout: no result after {timeout:g} s (job timeout)"
        if proc.returncode == 0:
            return None
        if reason_file.exists():
            return reason_file.read_text(encoding="utf-8").strip() or "stage raised an exception"
        if proc.returncode < 0:
            return f"crashed: killed by signal {-proc.returncode} (segfault, out of memory or kill)"
        return f"crashed: child exited with status {proc.returncode}"


def _child_env(threads: int) -> dict:
    """Pin the child's thread pools to the job's ``threads`` so parallel jobs do not
    oversubscribe the cores (BLAS, OpenMP, numba)."""
    env = dict(os.environ, MPLBACKEND="Agg")
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        env[var] = str(max(1, int(threads or 1)))
    return env


def _output_paths(job: dict) -> list[str]:
    out = []
    for v in job["output"].values():
        out.extend(v if isinstance(v, list) else [v])
    return out


def _is_failed(path) -> dict | None:
    try:
        rec = read_json(path)
    except (OSError, ValueError):
        return {"status": FAILED, "reason": f"unreadable status record {path}", "stage": "upstream"}
    return rec if isinstance(rec, dict) and rec.get("status") == FAILED else None


def upstream_failure(job: dict) -> dict | None:
    """The first failed status record among the job's ``record*`` inputs (single paths only;
    stages that take lists of records handle failed members themselves)."""
    for name, path in job["input"].items():
        if name.startswith(RECORD_PREFIX) and isinstance(path, str):
            rec = _is_failed(path)
            if rec is not None:
                origin = rec.get("origin") or rec.get("stage")
                reason = rec.get("reason", "unknown")
                if rec.get("stage") != "upstream":
                    reason = f"{origin} failed: {reason}"
                return {"reason": reason, "origin": origin}
    return None


def failure_record(job: dict, reason: str, stage: str | None = None, **extra) -> dict:
    return {"status": FAILED, "stage": stage or job["stage"], "reason": str(reason),
            **{k: v for k, v in job["wildcards"].items()}, **extra}


def write_failure(job: dict, reason: str, stage: str | None = None, **extra) -> None:
    """Write every declared output of ``job`` as a failure placeholder (see module doc)."""
    rec = failure_record(job, reason, stage=stage, **extra)
    for path in _output_paths(job):
        # a killed child leaves swfg.io.atomic_write's temp files behind
        for tmp in Path(path).parent.glob(f".{Path(path).name}.*.tmp"):
            tmp.unlink(missing_ok=True)
        suffix = Path(path).suffix.lower()
        try:
            if suffix == ".json":
                write_json(path, rec)
            elif suffix == ".png":
                from .figures import na_figure

                na_figure(path, " ".join(job["wildcards"].values()), reason)
            elif suffix == ".html":
                import html

                atomic_write(path, f"<p><b>N.A.</b> — {html.escape(str(reason))}</p>\n")
            else:
                atomic_write(path, b"")
        except Exception:  # a placeholder that cannot be drawn must still exist
            atomic_write(path, b"")


def stage_function(stage: str):
    """``swfg.stages.<stage>``, or any importable ``"module:function"``."""
    import importlib

    module, sep, func = stage.rpartition(":")
    if not sep:
        module, func = "swfg.stages", stage
    return getattr(importlib.import_module(module), func)


def _child_main(job_file: str) -> int:
    """Child side: run the stage; on exception save the reason and exit 1."""
    job = json.loads(Path(job_file).read_text())
    try:
        stage_function(job["stage"])(job)
        return 0
    except BaseException as exc:  # noqa: BLE001 — every failure becomes a record
        traceback.print_exc()
        msg = f"{type(exc).__name__}: {exc}".strip()
        atomic_write(job["reason_file"], msg[:2000])
        return 1


def failed_outputs(results="results") -> list[str]:
    """Records of jobs that failed themselves (not by propagation), e.g. to rerun them after a
    fix: ``snakemake --cores 2 --forcerun $(python -m swfg.runner failed)``."""
    out = []
    for p in sorted(Path(results).glob("**/*.json")):
        if p.name.endswith(".record.json") or p.parent.parent.name == "metrics":
            rec = _is_failed(p)
            if rec is not None and rec.get("stage") != "upstream":
                out.append(str(p))
    return out


if __name__ == "__main__":
    if len(sys.argv) >= 2 and sys.argv[1] == "failed":
        print("\n".join(failed_outputs(*sys.argv[2:3])))
        sys.exit(0)
    sys.exit(_child_main(sys.argv[1]))
