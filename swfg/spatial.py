"""Spatial orders: arrays of points or faces renumbered so that neighbours in space are
neighbours in memory (the flood of :mod:`swfg.vsa` and MeshLab's closest-point queries in
:mod:`swfg.metrics` wait for memory far less that way)."""
from __future__ import annotations

import numpy as np


def morton_order(points) -> np.ndarray:
    """(m,) permutation that sorts ``points`` (m, 3) along a Z-order curve (21 bits per axis over
    their bounding box; ties by index)."""
    P = np.asarray(points, dtype=np.float64)
    if len(P) == 0:
        return np.zeros(0, dtype=np.int64)
    lo = P.min(axis=0)
    scale = (2**21 - 1) / max(float((P.max(axis=0) - lo).max()), 1e-300)
    code = np.zeros(len(P), dtype=np.uint64)
    for axis in range(3):
        v = ((P[:, axis] - lo[axis]) * scale).astype(np.uint64)
        # spread the 21 bits of v to every third bit (bit i -> bit 3i)
        for shift, mask in ((32, 0x1F00000000FFFF), (16, 0x1F0000FF0000FF), (8, 0x100F00F00F00F00F),
                            (4, 0x10C30C30C30C30C3), (2, 0x1249249249249249)):
            v = (v | (v << np.uint64(shift))) & np.uint64(mask)
        code |= v << np.uint64(axis)
    return np.argsort(code, kind="stable")
