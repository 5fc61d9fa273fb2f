"""Atomic file writes (a temp file in the target's folder, then ``os.replace``), sets of files
written together, JSON, PLY and the ``*.patches.npz`` format.

An interrupted run therefore never leaves a half-written result that a rerun (or Snakemake)
mistakes for a finished one.
"""
from __future__ import annotations

import contextlib
import fcntl
import hashlib
import io
import json
import os
import tempfile
from pathlib import Path

import numpy as np


_UMASK = os.umask(0)
os.umask(_UMASK)


def temp_prefix(path: str | os.PathLike) -> str:
    """Prefix of the temp files written for ``path`` (the name is cut so that prefix + random part
    stays within the 255-byte file-name limit even for a legal 255-byte name)."""
    name = Path(path).name.encode()[:200].decode(errors="ignore")
    return f".{name}."


def _write_temp(path: Path, data: bytes | str) -> str:
    """``data`` in a synced temp file beside ``path``; returns the temp path."""
    if path.is_dir():
        raise IsADirectoryError(f"{path}: is a directory, not a file name")
    path.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode() if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=temp_prefix(path), suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)  # mkstemp makes 0600; results should read like any file
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return tmp


def atomic_write(path: str | os.PathLike, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` atomically and return the path."""
    return write_together({path: data})[0]


def write_together(files: dict) -> list[Path]:
    """Write ``{path: bytes or str}`` as one set: every file to a temp file first, then all renamed
    under an exclusive lock on the first path's lock file, so that two writers of the same set
    never leave files of one beside files of the other (each rename is atomic; the lock makes the
    set atomic for writers that use this function).

    Returns
    -------
    the paths, in order
    """
    paths = [Path(p) for p in files]
    temps = []
    try:
        for p, data in zip(paths, files.values()):
            temps.append(_write_temp(p, data))
        with _lock(paths[0]):
            for tmp, p in zip(temps, paths):
                os.replace(tmp, p)
        temps = []
    finally:
        for tmp in temps:
            Path(tmp).unlink(missing_ok=True)
    return paths


@contextlib.contextmanager
def _lock(path: Path):
    """An exclusive lock on the folder of ``path`` (no lock file left behind)."""
    fd = os.open(path.parent, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


def sha256(data: bytes | str) -> str:
    return hashlib.sha256(data.encode() if isinstance(data, str) else data).hexdigest()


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


def _ply_header(n_vertices: int, n_faces: int) -> str:
    return (f"ply\nformat binary_little_endian 1.0\nelement vertex {n_vertices}\n"
            "property double x\nproperty double y\nproperty double z\n"
            f"element face {n_faces}\nproperty list uchar int vertex_indices\nend_header\n")


def ply_bytes(V: np.ndarray, F: np.ndarray) -> bytes:
    """Binary little-endian PLY with float64 coordinates (trimesh's exporter writes float32, which
    would change the mesh, and so its hash, on every write/read round trip)."""
    V = np.ascontiguousarray(V, dtype="<f8")
    F = np.asarray(F, dtype="<i4")
    header = _ply_header(len(V), len(F))
    faces = np.empty(len(F), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    faces["n"], faces["v"] = 3, F
    return header.encode("ascii") + V.tobytes() + faces.tobytes()


def read_own_ply(path: str | os.PathLike):
    """``(V, F)`` of a PLY file exactly as :func:`ply_bytes` writes it (V float64, F int64), or
    None for any other file (then read it with trimesh). The workflow's meshes are all written
    so; numpy reads them in milliseconds, and an extraction job need not import trimesh."""
    with open(path, "rb") as fh:
        head = fh.read(512)
        end = head.find(b"end_header\n")
        if not head.startswith(b"ply\n") or end < 0:
            return None
        try:
            lines = head[:end].decode("ascii").split("\n")
            nv, nf = int(lines[2].split()[-1]), int(lines[6].split()[-1])
        except (UnicodeDecodeError, ValueError, IndexError):
            return None
        if head[:end + 11] != _ply_header(nv, nf).encode("ascii"):
            return None
        fh.seek(end + 11)
        body = fh.read()
    faces = np.dtype([("n", "u1"), ("v", "<i4", (3,))])
    if len(body) != nv * 24 + nf * faces.itemsize:
        return None  # truncated or trailing bytes: trimesh's reader names the defect
    V = np.frombuffer(body, dtype="<f8", count=3 * nv).reshape(nv, 3).astype(np.float64)
    rec = np.frombuffer(body, dtype=faces, count=nf, offset=nv * 24)
    if (rec["n"] != 3).any():
        return None
    return V, rec["v"].astype(np.int64)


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


# --------------------------------------------------------------------------------------------
# *.patches.npz: per-face patch labels of one extraction


def patches_bytes(labels, search_curve=(), wire_sha256: str = "") -> bytes:
    """``*.patches.npz``: ``labels`` (m,) int64, ``n_patches`` (the number of distinct labels:
    what is saved and drawn), ``search_curve`` rows (n, objective or NaN) and ``wire_sha256``,
    the hash of the ``*.wire.json`` written with it."""
    labels = np.asarray(labels, dtype=np.int64)
    curve = np.array([[n, np.nan if h is None else h] for n, h in (search_curve or ())],
                     dtype=np.float64).reshape(-1, 2)
    buf = io.BytesIO()
    np.savez_compressed(buf, labels=labels, n_patches=np.int64(len(np.unique(labels))),
                        search_curve=curve, wire_sha256=np.str_(wire_sha256))
    return buf.getvalue()


def read_patches(path: str | os.PathLike, wire_sha256: str | None = None) -> dict:
    """Read ``*.patches.npz`` → ``{"labels", "n_patches", "search_curve", "wire_sha256"}``.

    Raises
    ------
    ValueError
        unreadable, or written with another wireframe than the one whose hash is given.
    """
    try:
        with np.load(path, allow_pickle=False) as z:
            out = {"labels": z["labels"].astype(np.int64), "n_patches": int(z["n_patches"]),
                   "search_curve": z["search_curve"],
                   "wire_sha256": str(z["wire_sha256"]) if "wire_sha256" in z else ""}
    except (OSError, ValueError, KeyError) as exc:
        raise ValueError(f"{path}: unreadable patch file ({exc})") from None
    if wire_sha256 is not None and out["wire_sha256"] != wire_sha256:
        raise ValueError(f"{path}: written with another wireframe than the one read beside it "
                         f"(hash {out['wire_sha256'][:12] or 'none'} vs {wire_sha256[:12]}); "
                         f"rerun the extraction")
    return out
