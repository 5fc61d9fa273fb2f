"""Atomic file writes: a temp file in the target's folder, then ``os.replace``.

An interrupted run therefore never leaves a half-written result that a rerun (or Snakemake)
mistakes for a finished one.
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np


_UMASK = os.umask(0)
os.umask(_UMASK)


def atomic_write(path: str | os.PathLike, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` atomically and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode() if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)  # mkstemp makes 0600; results should read like any file
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _to_builtin(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def dumps_json(obj, indent: int | None = 1) -> str:
    """JSON text of ``obj``; numpy arrays and scalars become lists and numbers.

    NaN is written as ``null`` would be ambiguous, so non-finite floats are refused: callers
    store missing values as ``None`` explicitly.
    """
    return json.dumps(obj, default=_to_builtin, indent=indent, allow_nan=False) + "\n"


def write_json(path: str | os.PathLike, obj, indent: int | None = 1) -> Path:
    """Atomically write ``obj`` as JSON (see :func:`dumps_json`)."""
    return atomic_write(path, dumps_json(obj, indent))


def read_json(path: str | os.PathLike):
    with open(path, encoding="utf-8") as fh:
        return json.load(fh)


def ply_bytes(V: np.ndarray, F: np.ndarray) -> bytes:
    """Binary little-endian PLY with float64 coordinates (trimesh's exporter writes float32, which
    would change the mesh, and so its hash, on every write/read round trip)."""
    V = np.ascontiguousarray(V, dtype="<f8")
    F = np.asarray(F, dtype="<i4")
    header = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(V)}\n"
              "property double x\nproperty double y\nproperty double z\n"
              f"element face {len(F)}\nproperty list uchar int vertex_indices\nend_header\n")
    faces = np.empty(len(F), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    faces["n"], faces["v"] = 3, F
    return header.encode("ascii") + V.tobytes() + faces.tobytes()


def write_mesh(path: str | os.PathLike, V: np.ndarray, F: np.ndarray) -> Path:
    """Atomically write a triangle mesh; the format follows the suffix (PLY, OBJ, STL, OFF).
    PLY keeps float64 coordinates exactly.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    """
    path = Path(path)
    if path.suffix.lower() == ".ply":
        return atomic_write(path, ply_bytes(V, F))
    import trimesh

    tm = trimesh.Trimesh(np.asarray(V, dtype=np.float64), np.asarray(F, dtype=np.int64), process=False)
    return atomic_write(path, tm.export(file_type=path.suffix.lstrip(".").lower()))
