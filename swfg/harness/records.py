"""The status record: one small JSON per job output that downstream jobs and the tables read.

``results/meshes/{model}.record.json``, ``results/wireframes/{method}/{model}.record.json`` and
the metrics file ``results/metrics/{method}/{model}.json`` itself. Fields every record has:

- ``status``: ``ok``; ``na`` (the wireframe admits no reconstruction, the paper's N.A.);
  ``failed``;
- ``stage``: the job that wrote it (``upstream`` when it only passes on an earlier failure);
- ``reason``: why it is not ``ok`` ("" when it is);
- ``origin``: for a passed-on failure, the stage where it happened;
- the job's wildcards (``model``, ``method``).
"""
from __future__ import annotations

from pathlib import Path

from ..io import atomic_write, read_json, temp_prefix, write_json

OK, NA, FAILED = "ok", "na", "failed"
STATUSES = (OK, NA, FAILED)
UPSTREAM = "upstream"


def make(status: str, stage: str, wildcards: dict, reason: str = "", **fields) -> dict:
    """A record with the common fields first."""
    assert status in STATUSES, status
    return {"status": status, "stage": stage, "reason": str(reason or ""), **wildcards, **fields}


def read(path) -> dict:
    """The record at ``path``; an unreadable file reads as a failure naming it."""
    try:
        rec = read_json(path)
    except (OSError, ValueError) as exc:
        rec = None
        reason = f"unreadable status record {path}: {exc}"
    else:
        reason = f"status record {path} is not a JSON object with a status"
    if not isinstance(rec, dict) or rec.get("status") not in STATUSES:
        return {"status": FAILED, "stage": UPSTREAM, "reason": reason}
    return rec


def write(path, rec: dict) -> None:
    write_json(path, rec)


def origin(rec: dict) -> str:
    """The stage where a failure happened (itself, or the stage it was passed on from)."""
    return rec.get("origin") or rec.get("stage") or "?"


def require_ok(path, what: str) -> dict:
    """The record at ``path``; RuntimeError when it says ``failed``."""
    rec = read(path)
    if rec["status"] == FAILED:
        raise RuntimeError(f"{what} failed: {rec.get('reason')}")
    return rec


def first_failure(paths: dict) -> dict | None:
    """``{"reason", "origin"}`` of the first failed record among ``{name: path}``, else None."""
    for path in paths.values():
        rec = read(path)
        if rec["status"] == FAILED:
            reason = rec.get("reason", "unknown")
            if rec.get("stage") != UPSTREAM:
                reason = f"{origin(rec)} failed: {reason}"
            return {"reason": reason, "origin": origin(rec)}
    return None


# --------------------------------------------------------------------------------------------
# failure placeholders for every output of a job


def output_paths(job: dict) -> list[str]:
    out = []
    for v in job["output"].values():
        out.extend(v if isinstance(v, list) else [v])
    return out


def remove_temps(job: dict) -> None:
    """A killed child leaves :func:`swfg.io.atomic_write`'s temp files behind."""
    for path in output_paths(job):
        for tmp in Path(path).parent.glob(f"{temp_prefix(path)}*.tmp"):
            tmp.unlink(missing_ok=True)


def write_failure(job: dict, reason: str, stage: str | None = None, **extra) -> None:
    """Write every declared output of ``job`` as a failure placeholder (see module doc)."""
    rec = make(FAILED, stage or job["job"], job["wildcards"], reason, **extra)
    remove_temps(job)
    for path in output_paths(job):
        suffix = Path(path).suffix.lower()
        try:
            if suffix == ".json":
                write(path, rec)
            elif suffix == ".png":
                from ..figures import na_figure

                na_figure(path, " ".join(job["wildcards"].values()), reason)
            elif suffix == ".html":
                import html

                atomic_write(path, f"<p><b>N.A.</b> — {html.escape(str(reason))}</p>\n")
            else:
                atomic_write(path, b"")
        except Exception:  # a placeholder that cannot be drawn must still exist
            atomic_write(path, b"")
