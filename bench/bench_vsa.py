"""Benchmark of swfg.vsa / swfg.patches (issue 4).

Bars: 50k triangles, 50 proxies, 30 Lloyd iterations <= 0.5 s wall on one core; the patch-count
search on a 25k-60k mesh with the default step <= 10 s excluding the objective; peak RSS <= 300 MB.

The mesh is :func:`bench.common.cad_mesh` (HexMe ``i01o_m1.step`` at 50k triangles, or its gmsh
fallback); the measurement runs in a fresh interpreter so the peak RSS is VSA's own, not gmsh's.
Nothing here uses threads, so the wall times are single-core.
"""
from __future__ import annotations

import json
import os
import tempfile
import time

from bench.common import best_of, cad_mesh, in_subprocess, peak_rss_mb, warm_numba_cache

BARS = {"lloyd_30_wall_s": 0.5, "search_wall_s": 10.0, "peak_rss_mb": 300.0}


def _measure(path: str) -> dict:
    import numpy as np

    from swfg import patches, search, vsa
    from swfg.mesh import Topology
    from swfg.search import Candidate, SearchParams

    data = np.load(path)
    V, F = data["V"], data["F"]
    topo = Topology(V, F).build_all()
    params = vsa.VSAParams()
    # compile (or load the numba cache) outside the timings
    vsa.flood(topo, np.array([0]), topo.face_normals[[0]])
    vsa.lloyd_step(topo, np.zeros(len(F), dtype=np.int64), topo.face_normals[:1].copy())

    t = time.perf_counter()
    labels0, P0 = vsa.seed_partition(topo, 50, params)
    seed_s = time.perf_counter() - t

    def lloyd30():  # 30 Lloyd iterations, every one done (no early stop), as the bar asks
        labels, P = labels0, P0
        c = time.process_time()
        for _ in range(30):
            labels, P, _ = vsa.lloyd_step(topo, labels, P)
        cpu.append(time.process_time() - c)

    cpu = []
    lloyd_s = best_of(lloyd30, repeat=3, warmup=0)

    t = time.perf_counter()
    raw, P, hist = vsa.vsa(topo, 50, params)
    vsa_s = time.perf_counter() - t
    t = time.perf_counter()
    post = patches.postprocess(topo, raw)
    post_s = time.perf_counter() - t
    t = time.perf_counter()
    smooth = patches.smooth_boundaries(topo, post)
    smooth_s = time.perf_counter() - t

    # the search's patches with its defaults; the objective here is the L2,1 energy of each
    # candidate's patches (~1 ms; SWFG's Hausdorff objective and features are measured elsewhere)
    def build(n, warm):
        r, lab = patches.patches(topo, n, params, init_labels=warm)
        return Candidate(n=n, raw=r, labels=lab, curves=[], stats={}, stages={})

    def patch_search(sp):
        chosen, curve, _ = search.search(build, search.inline(search.energy_objective(topo)), sp,
                                         search.grid(sp, 1, len(F)))
        return chosen, curve

    sp = SearchParams()
    t, c = time.perf_counter(), time.process_time()
    chosen, curve = patch_search(sp)
    search_s = time.perf_counter() - t
    search_cpu = time.process_time() - c

    # worst case: an objective that never settles runs n0, n0+step, ..., n_max
    t, c = time.perf_counter(), time.process_time()
    _, full_curve = patch_search(SearchParams(coarse=1, patience=10_000))  # every grid n
    full_s, full_cpu = time.perf_counter() - t, time.process_time() - c

    return {
        "n_faces": int(len(F)), "n_proxies": 50,
        "seeding": params.seeding, "seeding_wall_s": seed_s,
        "lloyd_30_wall_s": lloyd_s, "lloyd_30_cpu_s": min(cpu), "lloyd_ms_per_iteration": lloyd_s / 30 * 1e3,
        "vsa_wall_s": vsa_s, "vsa_iterations": len(hist) - 1, "vsa_energy": hist[-1],
        "postprocess_wall_s": post_s, "patches_after_postprocess": int(post.max() + 1),
        "smooth_wall_s": smooth_s, "patches_after_smoothing": int(smooth.max() + 1),
        "search_wall_s": search_s, "search_cpu_s": search_cpu,
        "search_cpu_per_step_s": search_cpu / len(curve),
        "search_steps": len(curve), "search_n0": sp.n0, "search_step": sp.step,
        "search_chosen_n": chosen.n, "search_patches": int(chosen.labels.max() + 1),
        "search_curve": [[int(n), float(v)] for n, v in curve],
        "search_to_n_max_wall_s": full_s, "search_to_n_max_cpu_s": full_cpu,
        "search_to_n_max_steps": len(full_curve),
        "peak_rss_mb": peak_rss_mb(),
    }


def run() -> dict:
    """Mesh the part here, measure in a fresh interpreter (its peak RSS is VSA's, not gmsh's)."""
    warm_numba_cache()
    import numpy as np

    V, F = cad_mesh(50_000)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "mesh.npz")
        np.savez(path, V=V, F=F)
        result = in_subprocess(f"import json, bench.bench_vsa as b; print(json.dumps(b._measure({path!r})))")
    result["mesh"] = "hexme/i01o_m1.step at 50k (or the gmsh filleted-box fallback)"
    # the machine is shared: wall times above CPU times mean other processes took the core
    result["load_average_1min"] = os.getloadavg()[0]
    result["bars"] = BARS
    result["checks"] = {f"{k}<={v}": result[k] <= v for k, v in BARS.items()}
    return result


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
