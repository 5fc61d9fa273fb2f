"""Helpers shared by test modules (not a test module itself)."""
from __future__ import annotations

from swfg.mesh import Topology, validate


def topology(V, F, name="<test mesh>") -> Topology:
    """Topology of a validated (repaired, oriented) mesh."""
    V, F, _ = validate(V, F, name)
    return Topology(V, F)
