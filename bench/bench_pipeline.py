"""SWFG extraction speed and memory (issue 6): the 12 stand-ins meshed to 50k triangles, the
paper's Table 1 patch count fixed (no search), one fresh interpreter per model so each peak RSS
is that model's own.

Bars: whole extraction (``swfg.methods.run`` of SWFG from (V, F), topology included) ≤ 1.5 s,
peak RSS ≤ 300 MB (the paper's SWFG: 3.8–4.4 s and 180–260 MB on 48k–60k triangles). The child
runs one small warm-up extraction first so numba's on-disk cache is loaded, as it is in any run
after the first; the warm-up is included in the peak RSS. CPU time is reported beside wall time
because wall time on a shared machine includes waiting for the CPU.
"""
from __future__ import annotations

import tempfile
from pathlib import Path

from bench.common import in_subprocess, warm_numba_cache

N_TRIANGLES = 50_000
BAR_S = 1.5
BAR_MB = 300.0

_CHILD = r"""
import json, resource, time
import numpy as np
from swfg.mesh import load_mesh
from swfg.methods import run
V, F, _ = load_mesh({path!r}, repair=False)
import trimesh
from swfg.mesh import normalize
ico = trimesh.creation.icosphere(3)
run("swfg.pipeline:extract", normalize(np.asarray(ico.vertices))[0], np.asarray(ico.faces), {{"n_patches": 4}})  # warm-up
t, c = time.perf_counter(), time.process_time()
wf = run("swfg.pipeline:extract", V, F, {{"n_patches": {n}}}).wireframe
wall, cpu = time.perf_counter() - t, time.process_time() - c
print(json.dumps({{"wall_s": wall, "cpu_s": cpu, "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
                  "triangles": int(len(F)), "n_patches": int(wf.stats["n_patches"]),
                  "n_curves": int(wf.stats["n_curves"]), "sharp_ratio": float(wf.stats["sharp_ratio"]),
                  "stages": {{k: round(v, 4) for k, v in wf.timing["stages"].items()}}}}))
"""


def run(models=None) -> dict:
    warm_numba_cache()
    from swfg import datasets
    from swfg.paper import TABLE1_PATCHES

    names = list(models or TABLE1_PATCHES)
    per_model = {}
    with tempfile.TemporaryDirectory(prefix="bench_pipeline_") as tmp:
        for name in names:
            spec = datasets.list_models({"type": "standins", "names": [name], "n_triangles": N_TRIANGLES})[name]
            path = Path(tmp) / f"{name}.ply"
            datasets.build(spec, path)
            per_model[name] = in_subprocess(_CHILD.format(path=str(path), n=TABLE1_PATCHES[name]))
    walls = [r["wall_s"] for r in per_model.values()]
    cpus = [r["cpu_s"] for r in per_model.values()]
    rss = [r["peak_rss_mb"] for r in per_model.values()]
    return {
        "topic": "pipeline",
        "what": "SWFG (swfg.methods.run), fixed n = paper Table 1, stand-ins at ~50k triangles, warm numba cache",
        "n_triangles_target": N_TRIANGLES,
        "models": per_model,
        "max_wall_s": max(walls),
        "median_wall_s": sorted(walls)[len(walls) // 2],
        "max_cpu_s": max(cpus),  # less sensitive than wall time to other jobs on a shared machine
        "max_peak_rss_mb": max(rss),
        "bars": {"wall_s": BAR_S, "peak_rss_mb": BAR_MB},
        "checks": {"wall_le_1.5s": max(walls) <= BAR_S, "rss_le_300mb": max(rss) <= BAR_MB},
    }


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(run(sys.argv[1:] or None), indent=1))
