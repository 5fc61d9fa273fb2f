"""Issue 2 bar: topology of a 50k-triangle mesh builds in ≤ 0.3 s."""
from __future__ import annotations

from bench.common import best_of, cad_mesh


def run() -> dict:
    from swfg.mesh import Topology, validate

    V, F = cad_mesh(50_000)
    t_topo = best_of(lambda: Topology(V, F).build_all(), repeat=5)
    t_validate = best_of(lambda: validate(V, F, "bench"), repeat=3)
    return {"n_faces": int(len(F)), "n_vertices": int(len(V)),
            "topology_build_s": round(t_topo, 4), "validate_s": round(t_validate, 4),
            "bars": {"topology_build_s": 0.3},
            "checks": {"topology_build_s<=0.3": t_topo <= 0.3}}
