"""Input errors, in a module of their own so that :mod:`swfg.mesh` and :mod:`swfg.cad` (which both
raise them, and one of which calls the other) need not import each other."""
from __future__ import annotations

import os
from pathlib import Path


class MeshError(ValueError):
    """Bad input mesh; the message names the file and the defect."""

    def __init__(self, name, defect: str):
        self.name, self.defect = str(name), defect
        super().__init__(f"{name}: {defect}")

    def __reduce__(self):
        # pickled as (name, defect): by default an exception is rebuilt from its message alone,
        # which this __init__ refuses, so a process pool over many parts raised BrokenProcessPool
        # or a TypeError instead of the file and its defect
        return type(self), (self.name, self.defect)


def check_input_file(path: str | os.PathLike) -> Path:
    """``path`` as a :class:`~pathlib.Path` if it is a readable, non-empty regular file.

    Raises
    ------
    MeshError
        missing, a directory (``x.obj/`` is not a mesh), not a regular file, not readable or empty.
    """
    path = Path(path)
    if path.is_dir():
        raise MeshError(path, "is a directory, not a mesh or CAD file")
    if not path.exists():
        raise MeshError(path, "no such file")
    if not path.is_file():
        raise MeshError(path, "not a regular file")
    if not os.access(path, os.R_OK):
        raise MeshError(path, "file is not readable (permission denied)")
    if path.stat().st_size == 0:
        raise MeshError(path, "empty file (0 bytes)")
    return path
