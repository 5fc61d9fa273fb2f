"""Helpers shared by test modules (not a test module itself)."""
from __future__ import annotations

from swfg.mesh import Topology, validate


def topology(V, F, name="<test mesh>") -> Topology:
    """Topology of a validated (repaired, oriented) mesh."""
    V, F, _ = validate(V, F, name)
    return Topology(V, F)


def bowtie(n: int = 3):
    """Two planar fans of ``n`` triangles meeting only at vertex 0 (a non-manifold vertex), mirror
    images wound oppositely, so their normals cancel exactly at the shared vertex.

    Returns
    -------
    V : (2 n + 3, 3) float64, F : (2 n, 3) int64
    """
    import numpy as np

    t = np.linspace(-np.pi / 4, np.pi / 4, n + 1)
    rim = np.c_[np.cos(t), np.sin(t), np.zeros(n + 1)]
    V = np.vstack([[0.0, 0.0, 0.0], rim, rim * [-1, 1, 1]])
    i = np.arange(n)
    right = np.c_[np.zeros(n, int), 1 + i, 2 + i]
    left = np.c_[np.zeros(n, int), n + 2 + i, n + 3 + i]  # mirrored: the same order is the opposite winding
    return V, np.vstack([right, left])
