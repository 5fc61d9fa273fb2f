"""Issue 14 bars for SWFG as users run it, with the patch-count search: on each stand-in, the
search's extraction time ≤ the paper's own Table 3 SWFG time for the model of that name
(:data:`swfg.paper.TABLE3_TIME`) and ≤ 2.5 × SWFG at the chosen n run as a fixed n on the same
mesh. Also recorded: the chosen n, the patches and the full-resolution Hausdorff of the searched
wireframe (``swfg.evaluate.evaluate``, 10 samples per face), so a faster search can be checked for
being as good (``bench/search_compare.py`` writes the same per-mesh record for before/after
tables).

Times are wall (the bars) and CPU of this process (steadier on a shared machine; the load
average is recorded beside each model). One process for all models, numba kernels warmed first.
"""
from __future__ import annotations

import os

from .common import warm_numba_cache
from .search_compare import measure, standin_meshes

FIXED_FACTOR = 2.5


def run() -> dict:
    from swfg.paper import TABLE3_TIME

    warm_numba_cache()
    only = [n for n in os.environ.get("SWFG_ONLY", "").split(",") if n] or None
    models, checks = [], {}
    for name, V, F in standin_meshes(only):
        r = measure(name, V, F)
        paper = TABLE3_TIME.get(name, {}).get("SWFG")
        r.update(paper_s=paper, ratio_to_fixed_wall=round(r["search_wall_s"] / r["fixed_wall_s"], 2),
                 ratio_to_fixed_cpu=round(r["search_cpu_s"] / r["fixed_cpu_s"], 2))
        models.append(r)
        if paper is not None:
            checks[f"{name}_search_s<=paper_{paper:.2f}"] = r["search_wall_s"] <= paper
        checks[f"{name}_search<={FIXED_FACTOR}x_fixed"] = r["search_wall_s"] <= FIXED_FACTOR * r["fixed_wall_s"]
        print(f"  {name:10s} {r['n_faces']:6d} faces: search {r['search_wall_s']:6.2f} s wall "
              f"({r['search_cpu_s']:.2f} CPU), paper {paper}, fixed n={r['n_chosen']} {r['fixed_wall_s']:.2f} s "
              f"({r['fixed_cpu_s']:.2f} CPU), H {r['H']:.5f}, load {r['load_avg_1min']}", flush=True)
    return {"models": models, "checks": checks, "bars": {"paper_table3": "SWFG column", "fixed_factor": FIXED_FACTOR}}
