"""Before/after table of the patch-count search: per mesh, SWFG with the search (wall and CPU
time, chosen n, patches), SWFG at that fixed n (wall, CPU) and the final full-resolution
Hausdorff (``swfg.evaluate.evaluate``, 10 samples per face) of the searched wireframe.

``python -m bench.search_compare OUT.jsonl [standins|hexme ...]`` appends one JSON line per mesh;
run it once with the old code first on ``PYTHONPATH`` and once with the new to compare, then
``python -m bench.search_compare --table BEFORE.jsonl AFTER.jsonl`` prints the markdown table.
``SWFG_ONLY=gear,vase`` restricts the models, ``SWFG_PARAMS='{"search": {...}}'`` sets parameters,
``SWFG_WORKERS=1`` runs SWFG in one process (default 2, the CLI's ``swfg extract --workers``),
``SWFG_REPEATS`` sets the runs timed per mesh (default 5, the fastest counts; the medians are kept
beside it). Meshes:
the 12 stand-ins (built once under ``$SWFG_MESH_CACHE``, default /tmp/swfg-bench-meshes) and the
HexMe parts in ../shared/datasets/hexme at 20k triangles (skipped when absent).
"""
from __future__ import annotations

import json
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HEXME = Path(os.environ.get("SWFG_HEXME", ROOT.parent / "shared" / "datasets" / "hexme"))
CACHE = Path(os.environ.get("SWFG_MESH_CACHE", "/tmp/swfg-bench-meshes"))


def standin_meshes(names=None):
    """(name, V, F) of each stand-in (normalised), built once into the cache."""
    from swfg import datasets
    from swfg.mesh import load_mesh, normalize

    specs = datasets.list_models({"type": "standins", **({"names": list(names)} if names else {})})
    CACHE.mkdir(parents=True, exist_ok=True)
    for name, spec in specs.items():
        ply = CACHE / f"{name}.ply"
        if not ply.is_file():
            datasets.build(spec, ply)
        V, F, _ = load_mesh(ply, repair=False)
        yield name, normalize(V)[0], F


def hexme_meshes(n_triangles: int = 20_000):
    """(name, V, F) of every HexMe part, meshed at ``n_triangles`` (cached as PLY)."""
    from swfg.io import write_mesh
    from swfg.mesh import load_mesh, normalize

    if not HEXME.is_dir():
        return
    for step in sorted(p for p in HEXME.iterdir() if p.suffix in (".step", ".stp")):
        ply = CACHE / f"hexme_{step.stem}_{n_triangles}.ply"
        if ply.is_file():
            V, F, _ = load_mesh(ply, repair=False)
        else:
            V, F, _ = load_mesh(step, n_triangles=n_triangles)
            CACHE.mkdir(parents=True, exist_ok=True)
            write_mesh(ply, V, F)
        yield step.stem, normalize(V)[0], F


def timed(fn, *a, **k):
    """(extraction, wall s, CPU s of this process and the workers it waited for)."""
    w = time.perf_counter()
    out = fn(*a, **k)
    return out, time.perf_counter() - w, out.wireframe.timing["measured"]["cpu_s"]


def measure(name, V, F) -> dict:
    """One mesh's record: SWFG with the search and at the chosen fixed n, each run
    ``SWFG_REPEATS`` times (default 5) alternately and timed by the fastest run, the median
    beside it (the machine's speed drifts by tens of percent within minutes, and a run after an
    idle second is slower: telescope's fixed n, 10 runs back to back 0.35-0.49 s, after a 1 s
    sleep each 0.46-0.67 s; three runs in this benchmark gave 0.55, 0.58 and 0.36 s). Every run
    gives the same result."""
    from swfg.evaluate import evaluate
    from swfg.methods import run

    entry = "swfg.pipeline:extract"
    workers = int(os.environ.get("SWFG_WORKERS", "2"))
    repeats = int(os.environ.get("SWFG_REPEATS", "5"))
    run(entry, V, F, {"n_patches": 10})  # imports, numba kernels and caches warm before timing
    load = os.getloadavg()[0]
    extra = json.loads(os.environ.get("SWFG_PARAMS", "{}"))
    searched, fixed = [], []
    for _ in range(repeats):
        searched.append(timed(run, entry, V, F, extra, workers=workers))
        n = int(searched[-1][0].n_proxies)
        fixed.append(timed(run, entry, V, F, {**extra, "n_patches": n}, workers=workers))
    if len({int(r[0].n_proxies) for r in searched}) != 1:
        raise RuntimeError(f"{name}: the search chose different n in repeated runs")
    (ext, wall, cpu), (_, fwall, fcpu) = (min(runs, key=lambda r: r[1]) for runs in (searched, fixed))
    res = evaluate(V, F, ext.wireframe, samples_per_face=10, seed=0)
    curve = ext.search_curve or []
    return {"name": name, "n_faces": int(len(F)), "workers": workers, "repeats": repeats,
            "search_wall_s": round(wall, 3), "search_cpu_s": round(cpu, 3),
            "search_wall_runs_s": [round(r[1], 3) for r in searched],
            "search_wall_median_s": round(statistics.median(r[1] for r in searched), 3),
            "n_chosen": n, "n_patches": int(ext.labels.max()) + 1, "n_tried": len(curve),
            "fixed_wall_s": round(fwall, 3), "fixed_cpu_s": round(fcpu, 3),
            "fixed_wall_runs_s": [round(r[1], 3) for r in fixed],
            "fixed_wall_median_s": round(statistics.median(r[1] for r in fixed), 3),
            "H": res["hausdorff"], "rms": res["rms"], "status": res["status"], "load_avg_1min": round(load, 2),
            "curve": curve}


def table(before: Path, after: Path) -> str:
    """Markdown before/after table from two JSON-lines files of :func:`measure` records."""
    def read(path):
        return {(r["set"], r["name"]): r for r in map(json.loads, Path(path).read_text().splitlines())}

    a, b = read(before), read(after)
    rows = ["| set | model | faces | search CPU s before → after | wall s after (fixed n wall, load) "
            "| n before → after | H before → after | H after/before |",
            "|---|---|---|---|---|---|---|---|"]
    for key in [k for k in b if k in a]:
        x, y = a[key], b[key]
        rows.append(f"| {key[0]} | {key[1]} | {y['n_faces']} | {x['search_cpu_s']:.2f} → {y['search_cpu_s']:.2f} "
                    f"| {y['search_wall_s']:.2f} ({y['fixed_wall_s']:.2f}, {y['load_avg_1min']}) "
                    f"| {x['n_chosen']} → {y['n_chosen']} | {x['H']:.5f} → {y['H']:.5f} | {y['H'] / x['H']:.2f} |")
    return "\n".join(rows)


def main(argv) -> int:
    if argv[:1] == ["--table"]:
        print(table(Path(argv[1]), Path(argv[2])))
        return 0
    out, sets = Path(argv[0]), argv[1:] or ["standins", "hexme"]
    only = set(os.environ.get("SWFG_ONLY", "").split(",")) - {""}
    for s in sets:
        for name, V, F in (standin_meshes() if s == "standins" else hexme_meshes()):
            if only and name not in only:
                continue
            rec = {"set": s, **measure(name, V, F)}
            with open(out, "a") as f:
                f.write(json.dumps(rec) + "\n")
            print(f"{s:8s} {name:22s} {rec['n_faces']:6d}  search {rec['search_wall_s']:6.2f} s "
                  f"(CPU {rec['search_cpu_s']:6.2f})  n {rec['n_chosen']:3d}  fixed {rec['fixed_wall_s']:5.2f} s  "
                  f"H {rec['H']}  load {rec['load_avg_1min']}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
