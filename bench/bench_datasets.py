"""Issue 3 bar: building all 12 stand-ins (CAD → mesh at the paper's counts → validate, orient,
normalise, PLY + ground truth written) takes ≤ 60 s; each within ±10% of its triangle count."""
from __future__ import annotations

import tempfile
import time
from pathlib import Path


def run() -> dict:
    from swfg.datasets import PAPER_TRIANGLES, build, list_models

    models = {}
    with tempfile.TemporaryDirectory() as tmp:
        t0, c0 = time.perf_counter(), time.process_time()
        for name, spec in list_models({"type": "standins"}).items():
            r = build(spec, Path(tmp) / f"{name}.ply", Path(tmp) / f"{name}.gt.json")
            models[name] = {"triangles": r["triangles"], "target": PAPER_TRIANGLES[name],
                            "deviation": round(r["triangles"] / PAPER_TRIANGLES[name] - 1, 4),
                            "watertight": r["watertight"], "components": r["components"],
                            "n_gt_curves": r["n_gt_curves"], "n_sharp": r["n_sharp"],
                            "n_seam": r["n_seam"], "build_s": r["build_s"]}
        total, cpu = time.perf_counter() - t0, time.process_time() - c0
        # previews are optional output; timed apart from the build bar
        from swfg.mesh import load_mesh
        from swfg.render import mesh_png

        t1 = time.perf_counter()
        V, F, _ = load_mesh(Path(tmp) / "vase.ply")
        mesh_png(Path(tmp) / "vase.png", V, F, title="vase")
        preview_s = time.perf_counter() - t1
    worst = max(abs(m["deviation"]) for m in models.values())
    # cpu_s beside wall time: the machine is shared, so wall time includes others' load
    return {"models": models, "total_build_s": round(total, 3), "total_cpu_s": round(cpu, 3),
            "max_abs_deviation": worst,
            "preview_one_s": round(preview_s, 3),
            "bars": {"total_build_s": 60.0, "max_abs_deviation": 0.10},
            "checks": {"total_build_s<=60": total <= 60.0, "all_within_10pct": worst <= 0.10,
                       "all_watertight": all(m["watertight"] for m in models.values())}}


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=1))
