"""Issue 14 bars for SWFG as users run it, with the patch-count search: on each stand-in, the
search's extraction time ≤ the paper's own Table 3 SWFG time for the model of that name
(:data:`swfg.paper.TABLE3_TIME`) and ≤ 2.5 × SWFG at the chosen n run as a fixed n on the same
mesh. Also recorded: the chosen n, the patches and the full-resolution Hausdorff of the searched
wireframe (``swfg.evaluate.evaluate``, 10 samples per face), so a faster search can be checked for
being as good (``bench/search_compare.py`` writes the same per-mesh record for before/after
tables).

SWFG runs as ``swfg extract`` runs it, with two workers (``SWFG_WORKERS=1``: in one process, as a
workflow job with one thread), both the search and the fixed n. Times are wall (the bars) and CPU
of this process and the workers it waited for (with two workers the CPU exceeds the wall; the
load average is recorded beside each model), the fastest of ``SWFG_REPEATS`` runs (default 5,
search and fixed n alternately); the ratio of the medians is recorded beside the bars' ratio of
the fastest runs. One process for all models, numba kernels warmed first.

Memory (issue 14 item 3): peak RSS of one SWFG extraction job with the search at ≥ 60k triangles
(the stand-ins of that size), measured as the workflow's extract job runs it — a fresh interpreter
reading the mesh PLY, :func:`swfg.methods.run`, :func:`swfg.methods.write_outputs` — by the
child's own ``VmHWM`` (``ru_maxrss`` of a child carries over its parent's peak across fork +
exec), with the RSS right after the imports and which heavy libraries the job loaded. Beside it,
sampled every 5 ms, the peak of the job's private memory (``RssAnon``) and the file-backed part
at the RSS peak (``RssFile``: the shared libraries' pages; how many of them count depends on
the page cache. While the job loaded numba, its 179 MB ``libllvmlite.so`` made the same job on
the same mesh 251 or 304 MB in a venv installed hours or minutes before, with the same 146 MB
private; with the kernels compiled ahead of time, :mod:`swfg.jit`, the job maps ~40 MB of them).
"""
from __future__ import annotations

import os

from .common import in_subprocess, warm_numba_cache
from .search_compare import CACHE, measure, standin_meshes

FIXED_FACTOR = 2.5
RSS_BAR_MB = 250.0
RSS_MIN_FACES = 60_000
HEAVY = ("numba", "scipy", "pymeshlab", "trimesh", "networkx", "pypardiso", "igl", "fast_simplification",
         "matplotlib", "gmsh")

#: one extract job in a fresh interpreter: mesh PLY in, outputs written, peak RSS (VmHWM) out
JOB = """
import json, sys, tempfile, threading, time

def status(*keys):
    with open("/proc/self/status") as f:
        d = {{l.split(":")[0]: int(l.split()[1]) / 1024 for l in f if l.startswith(keys)}}
    return [d[k] for k in keys]

def hwm():
    return status("VmHWM")[0]

peak = [0.0, 0.0, 0.0]  # RSS, its file-backed part then, private (anon) peak
def watch():
    while True:
        rss, anon, file = status("VmRSS", "RssAnon", "RssFile")
        if rss > peak[0]:
            peak[0], peak[1] = rss, file
        peak[2] = max(peak[2], anon)
        time.sleep(0.005)
threading.Thread(target=watch, daemon=True).start()

from swfg import methods
from swfg.mesh import load_mesh
imports = hwm()
V, F, _, topo = load_mesh({ply!r}, repair=False, topology=True)
ext = methods.run("swfg.pipeline:extract", V, F, {{}}, topo=topo, method="swfg")
d = tempfile.mkdtemp()
methods.write_outputs(ext, V, d + "/w.json", d + "/w.obj", d + "/p.npz")
t = ext.wireframe.timing["measured"]
print(json.dumps({{"n_faces": len(F), "peak_rss_mb": round(hwm(), 1), "rss_after_imports_mb": round(imports, 1),
                  "peak_private_mb": round(peak[2], 1), "file_backed_at_peak_mb": round(peak[1], 1),
                  "wall_s": round(t["wall_s"], 3), "cpu_s": round(t["cpu_s"], 3), "n_chosen": int(ext.n_proxies),
                  "loaded": [m for m in {heavy!r} if m in sys.modules]}}))
"""


def job_memory(ply) -> dict:
    """Peak RSS of one SWFG extraction job (search included) on the mesh PLY ``ply``."""
    return in_subprocess(JOB.format(ply=str(ply), heavy=HEAVY))


def run() -> dict:
    from swfg.paper import TABLE3_TIME

    warm_numba_cache()
    only = [n for n in os.environ.get("SWFG_ONLY", "").split(",") if n] or None
    models, checks = [], {}
    for name, V, F in standin_meshes(only):
        r = measure(name, V, F)
        paper = TABLE3_TIME.get(name, {}).get("SWFG")
        r.update(paper_s=paper, ratio_to_fixed_wall=round(r["search_wall_s"] / r["fixed_wall_s"], 2),
                 ratio_to_fixed_cpu=round(r["search_cpu_s"] / r["fixed_cpu_s"], 2),
                 ratio_to_fixed_wall_median=round(r["search_wall_median_s"] / r["fixed_wall_median_s"], 2))
        models.append(r)
        # wall (the bars) and CPU (both workers): on a loaded machine the wall time is the load's,
        # while the CPU time bounds what an idle machine's wall time would be
        for clock in ("wall", "cpu"):
            t = r[f"search_{clock}_s"]
            if paper is not None:
                checks[f"{name}_search_{clock}_s<=paper_{paper:.2f}"] = t <= paper
            checks[f"{name}_search_{clock}<={FIXED_FACTOR}x_fixed"] = t <= FIXED_FACTOR * r[f"fixed_{clock}_s"]
        print(f"  {name:10s} {r['n_faces']:6d} faces: search {r['search_wall_s']:6.2f} s wall "
              f"({r['search_cpu_s']:.2f} CPU), paper {paper}, fixed n={r['n_chosen']} {r['fixed_wall_s']:.2f} s "
              f"({r['fixed_cpu_s']:.2f} CPU), ratio {r['ratio_to_fixed_wall']:.2f} (medians "
              f"{r['ratio_to_fixed_wall_median']:.2f}), H {r['H']:.5f}, load {r['load_avg_1min']}", flush=True)
    memory = []
    for r in models:
        if r["n_faces"] >= RSS_MIN_FACES:
            memory.append({"name": r["name"], **job_memory(CACHE / f"{r['name']}.ply")})
            checks[f"{r['name']}_job_peak_rss_mb<={RSS_BAR_MB:.0f}"] = memory[-1]["peak_rss_mb"] <= RSS_BAR_MB
            print(f"  {r['name']:10s} extract job: peak RSS {memory[-1]['peak_rss_mb']:.0f} MB "
                  f"({memory[-1]['rss_after_imports_mb']:.0f} MB after imports; private peak "
                  f"{memory[-1]['peak_private_mb']:.0f} MB, file-backed at the peak "
                  f"{memory[-1]['file_backed_at_peak_mb']:.0f} MB), loaded {memory[-1]['loaded']}",
                  flush=True)
    return {"models": models, "memory": memory, "checks": checks,
            "bars": {"paper_table3": "SWFG column", "fixed_factor": FIXED_FACTOR, "job_peak_rss_mb": RSS_BAR_MB}}
