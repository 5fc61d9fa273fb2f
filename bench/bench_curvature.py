"""Issue 5 bars: curvature + crest lines on 50k triangles ≤ 0.6 s; dihedral baseline ≤ 0.1 s.

Times are best-of-5 wall times *including* building the mesh Topology (the stages an extractor
pays on a fresh mesh); the same stages on a prebuilt Topology are reported beside them. The
machine is shared, so the best-of-5 process CPU times of the two barred stages are reported too
(``*_cpu_s``): on a loaded machine they are the better estimate of the code's own cost.
"""
from __future__ import annotations

import time

from bench.common import best_of, cad_mesh


def best_cpu(fn, repeat: int = 5) -> float:
    return best_of(fn, repeat, clock=time.process_time)


def _stages(V, F):
    from baselines import crest as crest_baseline
    from baselines import dihedral
    from swfg.crest import crest_lines
    from swfg.curvature import curvature
    from swfg.mesh import Topology

    def curv_crest(topo=None):
        topo = Topology(V, F) if topo is None else topo
        return crest_lines(topo, curvature(topo))

    pre = Topology(V, F).build_all()
    curvature(pre)  # warm caches (k-rings) of the prebuilt topology
    out = {
        "n_faces": int(len(F)), "n_vertices": int(len(V)),
        "curvature_crest_s": best_of(curv_crest),
        "curvature_crest_cpu_s": best_cpu(curv_crest),
        "curvature_only_prebuilt_s": best_of(lambda: curvature(pre)),
        "curvature_crest_prebuilt_s": best_of(lambda: curv_crest(pre)),
        "dihedral_s": best_of(lambda: run_method(dihedral, V, F)),
        "dihedral_cpu_s": best_cpu(lambda: run_method(dihedral, V, F)),
        "dihedral_prebuilt_s": best_of(lambda: run_method(dihedral, V, F, pre)),
        "crest_baseline_s": best_of(lambda: run_method(crest_baseline, V, F), repeat=3),
        "n_crest_lines": len(curv_crest(pre)),
        "n_dihedral_curves": len(run_method(dihedral, V, F, pre).curves),
    }
    return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in out.items()}


def run_method(module, V, F, topo=None):
    from swfg.methods import run

    return run(f"{module.__name__}:extract", V, F, topo=topo).wireframe


def run() -> dict:
    import trimesh

    from swfg.mesh import normalize

    V, F = cad_mesh(50_000)
    cad = _stages(V, F)
    s = trimesh.creation.icosphere(6)  # 81920 faces: a larger, perfectly regular mesh
    sphere = _stages(normalize(s.vertices)[0], s.faces)
    return {"cad_50k": cad, "icosphere6": sphere,
            "bars": {"curvature_crest_s": 0.6, "dihedral_s": 0.1},
            "checks": {"curvature_crest_s<=0.6": cad["curvature_crest_s"] <= 0.6,
                       "dihedral_s<=0.1": cad["dihedral_s"] <= 0.1}}


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=1))
