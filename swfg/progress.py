"""Progress bars on stderr for long loops, only where a person watches: the command line turns
them on when stderr is a terminal (and not ``--quiet``); library calls and workflow jobs, whose
output goes to logs, never show them."""
from __future__ import annotations

_enabled = False


def enable(on: bool) -> None:
    global _enabled
    _enabled = bool(on)


def bar(iterable, desc: str, total: int | None = None):
    """``iterable``, wrapped in a tqdm bar when bars are enabled."""
    if not _enabled:
        return iterable
    from tqdm import tqdm

    return tqdm(iterable, desc=desc, total=total, leave=False, dynamic_ncols=True)


def write(msg: str) -> None:
    """A message line on stderr that does not break a running bar."""
    import sys

    if _enabled:
        from tqdm import tqdm

        tqdm.write(msg, file=sys.stderr)
    else:
        print(msg, file=sys.stderr, flush=True)
