"""Failure placeholders: every declared output of a job that failed, written so that downstream
jobs and the tables see the failure (``.json``: the failure record; ``.png``: an N.A. picture;
``.html``: an N.A. paragraph; anything else: an empty file)."""
from __future__ import annotations

from pathlib import Path

from ..io import atomic_write, temp_prefix
from . import records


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
    rec = records.make(records.FAILED, stage or job["job"], job["wildcards"], reason, **extra)
    remove_temps(job)
    for path in output_paths(job):
        suffix = Path(path).suffix.lower()
        try:
            if suffix == ".json":
                records.write(path, rec)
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
