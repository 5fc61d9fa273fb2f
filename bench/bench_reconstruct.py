"""Issue 7 bars: reconstruction of a 50k-triangle mesh ≤ 1.0 s; Hausdorff + RMS both ways ≤ 1.0 s;
ground-truth curve metrics ≤ 0.3 s.

Test mesh: HexMe i01o_m1 meshed to 50k triangles (bench.common.cad_mesh), wireframe = its mesh
edges with |dihedral| ≥ 30° chained by curves_from_edges. Ground truth for the curve-metric timing
is that same wireframe with every other curve dropped (a realistic size, not a trivial match).
"""
from __future__ import annotations

import numpy as np

from bench.common import best_of, cad_mesh


def best_wall_cpu(fn, repeat=3):
    """Best wall and best CPU seconds of ``repeat`` calls (after one warm-up): on a shared
    machine the CPU time shows what the call costs when it has a core to itself."""
    from swfg.metrics import measure

    fn()
    t = [measure(fn)[1] for _ in range(repeat)]
    return round(min(x["wall_s"] for x in t), 4), round(min(x["cpu_s"] for x in t), 4)


def run() -> dict:
    from swfg.mesh import Topology
    from swfg.metrics import curve_metrics, surface_distance
    from swfg.reconstruct import reconstruct
    from swfg.wireframe import Wireframe, classify_sharp, curves_from_edges

    V, F = cad_mesh(50_000)
    topo = Topology(V, F)
    E = topo.edges[np.abs(np.degrees(topo.dihedral)) >= 30]
    curves = classify_sharp(curves_from_edges(E), topo)
    wf = Wireframe(curves)
    out = {"n_faces": int(len(F)), "n_vertices": int(len(V)), "n_curves": len(curves),
           "n_wire_vertices": int(len(wf.vertex_ids()))}
    topo.build_all()  # the evaluation reuses the mesh's topology; time the reconstruction itself
    for m in ("cycles", "smooth"):
        r = reconstruct(V, F, wf, m, topo=topo)
        out[f"reconstruct_{m}_s"] = round(best_of(lambda: reconstruct(V, F, wf, m, topo=topo), 3), 4)
        out[f"n_regions_{m}"] = r.n_solve_regions
    out["reconstruct_cold_topology_s"] = round(
        best_of(lambda: reconstruct(V, F, wf, "cycles"), 3), 4)
    r = reconstruct(V, F, wf, "cycles", topo=topo)
    d = surface_distance(V, F, r.V, r.F)
    out.update(hausdorff=d["hausdorff"], rms=d["rms"], n_samples_ab=d["n_samples_ab"],
               n_samples_ba=d["n_samples_ba"])
    for spf in (10, 5):  # the configured 10 per face, and what half of it costs (one process)
        w, c = best_wall_cpu(lambda: surface_distance(V, F, r.V, r.F, samples_per_face=spf))
        out[f"distance_{spf}_per_face_s"], out[f"distance_{spf}_per_face_cpu_s"] = w, c
    # the two directions in two processes (the CLI's and the workflow's setting); CPU time of
    # this process is not meaningful here, so wall only
    par = lambda: surface_distance(V, F, r.V, r.F, samples_per_face=10, workers=2)  # noqa: E731
    assert surface_distance(V, F, r.V, r.F, workers=2) == d  # same numbers as one process
    out["distance_10_per_face_2workers_s"] = round(best_of(par, 3), 4)
    gt = {"curves": [{"vertices": c.vertices, "sharp": c.sharp, "seam": False} for c in curves[::2]]}
    out["curve_metrics_s"] = round(best_of(lambda: curve_metrics(V, wf, gt), 3), 4)
    bars = {"reconstruct_s": 1.0, "distance_s": 1.0, "curve_metrics_s": 0.3}
    out["bars"] = bars
    out["checks"] = {
        "reconstruct_cycles_s<=1.0": out["reconstruct_cycles_s"] <= bars["reconstruct_s"],
        "reconstruct_smooth_s<=1.0": out["reconstruct_smooth_s"] <= bars["reconstruct_s"],
        "distance_10_per_face_2workers_s<=1.0": out["distance_10_per_face_2workers_s"] <= bars["distance_s"],
        "curve_metrics_s<=0.3": out["curve_metrics_s"] <= bars["curve_metrics_s"],
    }
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=1))
