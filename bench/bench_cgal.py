"""VSA side by side with CGAL's (issue #14): the same mesh, 50 proxies, hierarchical seeding with
3 relaxations per insertion, then 30 Lloyd iterations, no teleports; CPU times, best of 3.

CGAL 5.5 (Debian's header-only ``libcgal-dev``; ``make bench-cgal`` installs it) is driven by
``bench/cgal/vsa.cpp``, compiled here on first use. Without CGAL's headers the topic is skipped.
Bar: our time ≤ 0.7 × CGAL's; energies are reported beside (both are the L2,1 energy
sum A_f |n_f - N_i|^2).
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from bench.common import cad_mesh, in_subprocess, warm_numba_cache

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "bench" / "cgal" / "vsa.cpp"
BINARY = ROOT / "results" / "bench" / "cgal_vsa"
K, ITERATIONS, RELAXATIONS, REPEAT = 50, 30, 3, 3
BAR_RATIO = 0.7


def _binary() -> Path | None:
    """The compiled driver (rebuilt when its source is newer), None without CGAL headers."""
    if not Path("/usr/include/CGAL/Variational_shape_approximation.h").exists() or not shutil.which("g++"):
        return None
    if not BINARY.exists() or BINARY.stat().st_mtime < SOURCE.stat().st_mtime:
        BINARY.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run(["g++", "-O2", "-DNDEBUG", "-std=c++17", str(SOURCE), "-o", str(BINARY),
                        "-lgmp", "-lmpfr"], check=True)
    return BINARY


def _ours(path: str) -> dict:
    """Our seeding + 30 Lloyd steps (every one done) on the mesh at ``path``, CPU seconds."""
    import time

    import numpy as np

    from swfg import vsa
    from swfg.mesh import Topology

    d = np.load(path)
    topo = Topology(d["V"], d["F"]).build_all()
    params = vsa.VSAParams(seeding="hierarchical", n_relax=RELAXATIONS)
    vsa.lloyd_step(topo, np.zeros(len(topo.F), dtype=np.int64), topo.face_normals[:1].copy())  # compile
    runs = []
    for _ in range(REPEAT):
        c0 = time.process_time()
        labels, P = vsa.seed_partition(topo, K, params)
        c1 = time.process_time()
        for _ in range(ITERATIONS):
            labels, P, _ = vsa.lloyd_step(topo, labels, P)
        c2 = time.process_time()
        runs.append({"seeding_s": c1 - c0, "lloyd_s": c2 - c1, "total_s": c2 - c0,
                     "energy": float(vsa.energy(topo, labels, P))})
    return min(runs, key=lambda r: r["total_s"])


def run() -> dict:
    exe = _binary()
    if exe is None:
        return {"status": "skipped", "reason": "CGAL headers not installed (make bench-cgal installs them)"}
    warm_numba_cache()
    import numpy as np
    import trimesh

    V, F = cad_mesh(50_000)
    with tempfile.TemporaryDirectory() as tmp:
        off, npz = os.path.join(tmp, "m.off"), os.path.join(tmp, "m.npz")
        trimesh.Trimesh(V, F, process=False).export(off)
        np.savez(npz, V=V, F=F)
        cgal = []
        for _ in range(REPEAT):
            out = subprocess.run([str(exe), off, str(K), str(ITERATIONS), str(RELAXATIONS)],
                                 capture_output=True, text=True, check=True).stdout
            cgal.append(json.loads(out))
        cgal = min(cgal, key=lambda r: r["total_s"])
        ours = in_subprocess(f"import json, bench.bench_cgal as b; print(json.dumps(b._ours({npz!r})))")
    ratio = ours["total_s"] / cgal["total_s"]
    return {"mesh": "hexme/i01o_m1.step at 50k (or the gmsh fallback)", "faces": int(len(F)),
            "proxies": K, "iterations": ITERATIONS, "relaxations": RELAXATIONS,
            "cgal": cgal, "ours": ours, "ratio_total": ratio,
            "ratio_seeding": ours["seeding_s"] / cgal["seeding_s"],
            "ratio_lloyd": ours["lloyd_s"] / cgal["lloyd_s"],
            "load_average_1min": os.getloadavg()[0],
            "bars": {"ratio_total": BAR_RATIO}, "checks": {f"ratio_total<={BAR_RATIO}": ratio <= BAR_RATIO}}
