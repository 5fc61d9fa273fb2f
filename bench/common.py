"""Helpers for the benchmark modules: a reproducible 50k-triangle CAD mesh, timing, peak memory."""
from __future__ import annotations

import json
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHARED_PART = ROOT.parent / "shared" / "datasets" / "hexme" / "i01o_m1.step"


def cad_mesh(n_triangles: int = 50_000):
    """Normalised (V, F) of a real CAD part (HexMe i01o_m1) meshed to ``n_triangles`` by gmsh;
    falls back to a gmsh-meshed filleted box when the shared data is absent."""
    from swfg.mesh import load_mesh, normalize, validate

    if SHARED_PART.is_file():
        V, F, _ = load_mesh(SHARED_PART, n_triangles)
    else:
        from swfg.cad import gmsh_session, mesh_current_model

        with gmsh_session() as gmsh:
            box = gmsh.model.occ.addBox(0, 0, 0, 2, 1.5, 1)
            gmsh.model.occ.synchronize()
            gmsh.model.occ.fillet([box], [e for _, e in gmsh.model.getEntities(1)][:4], [0.2])
            gmsh.model.occ.synchronize()
            V, F = mesh_current_model(gmsh, n_triangles).mesh
        V, F, _ = validate(V, F, "filleted box")
    return normalize(V)[0], F


def best_of(fn, repeat: int = 5, warmup: int = 1, clock=time.perf_counter) -> float:
    """Best time (s) of ``repeat`` calls after ``warmup`` untimed calls; ``clock`` is wall time by
    default, ``time.process_time`` for CPU time (steadier when the machine is loaded)."""
    for _ in range(warmup):
        fn()
    best = float("inf")
    for _ in range(repeat):
        t = clock()
        fn()
        best = min(best, clock() - t)
    return best


def peak_rss_mb() -> float:
    """Peak resident set size of this process so far, in MB (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def in_subprocess(code: str) -> dict:
    """Run ``code`` (which must print one JSON object last) in a fresh interpreter, so its peak
    RSS is its own; returns the parsed JSON."""
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def rng(seed: int = 0):
    return np.random.default_rng(seed)


def warm_numba_cache() -> None:
    """Compile every numba kernel once in a throw-away process, so the measured processes load
    them from numba's on-disk cache (a cold compile adds ~170 MB to a process's peak RSS; it
    happens once after each change of the kernels' source files). With the kernels compiled
    ahead of time (:mod:`swfg.jit`) this compiles only calls of types they do not declare."""
    in_subprocess(
        "import json, numpy as np, trimesh\n"
        "from swfg.mesh import normalize\n"
        "from swfg.methods import run\n"
        "ico = trimesh.creation.icosphere(3)\n"
        "run('swfg.pipeline:extract', normalize(np.asarray(ico.vertices))[0], np.asarray(ico.faces), {'n_patches': 4})\n"
        "print(json.dumps({}))\n")
