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

from ..io import read_json, write_json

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
