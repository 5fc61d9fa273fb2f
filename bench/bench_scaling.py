"""Issue 14 bars: ``swfg evaluate`` at 1M triangles ≤ 30 s wall and ≤ 3 GB peak RSS; SWFG with
the patch-count search ≤ 60 s and at a fixed n = 50 ≤ 20 s at 1M; log-log slope of each from 25k
to 1M triangles ≤ 1.15. The dihedral baseline is measured beside them.

Meshes, two families (``SCALING_FAMILIES=torus,cad`` to run some), each at 25k, 100k, 250k and
1M triangles (``SCALING_SIZES=25000,...,2000000`` to change), written as PLY once per size:

- ``torus``: tori from ``trimesh.creation.torus`` (major:minor sections 2:1); the wireframe that
  ``evaluate`` measures is the boundary of random face patches (one patch per 4,000 faces, grown
  breadth-first from random seeds; ~5 % of the vertices pinned), so the reconstruction is one
  smooth system over the whole torus, the largest single system a wireframe of this density gives;
- ``cad``: the HexMe part ``i01o_m1.step`` meshed by gmsh to each size (:func:`bench.common.cad_mesh`;
  the gmsh filleted box without the shared data); ``evaluate`` measures the dihedral baseline's
  wireframe (1.6 % of the vertices pinned at 1M, ``cycles``): a graded CAD mesh, on which
  MeshLab's closest-point queries (the engine until 2026-12-17) cost about twice as much per sample as on the torus.

Each (series, size) point runs in a fresh interpreter (``python -m bench.bench_scaling --point
...``) and is measured from outside: wall time, CPU time of the process and all its children
(``os.wait4``), peak RSS of the largest process in the tree (``ru_maxrss``, what
``/usr/bin/time -v`` reports) and the peak of the tree's summed PSS (sampled from /proc every
200 ms: the two distance workers run at the same time and share their parent's pages). The
load average is recorded beside each point, since the machine is shared.

Series are ``SERIES`` (``SCALING_SERIES=swfg_fixed,swfg_search`` to run some): name → callable
``fn(mesh_path, wire_path, workdir) -> dict`` run inside the fresh process (the dict is stored
with the point). Add a method's extraction or evaluation by adding an entry; the plot draws
every series. A run of some series, families or sizes replaces only those points in
``scaling.json`` and keeps the others, each point stamped with when it was ``measured``.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"
SIZES = (25_000, 100_000, 250_000, 1_000_000)
FAMILIES = ("torus", "cad")
BARS = {"evaluate_1M_wall_s": 30.0, "peak_rss_mb": 3072.0, "slope": 1.15,
        "swfg_fixed_1M_wall_s": 20.0, "swfg_search_1M_wall_s": 60.0}


# --------------------------------------------------------------------------------------------
# inputs


def torus(n_triangles: int):
    """Normalised torus with about ``n_triangles`` triangles (2 · a · b, a = 2b)."""
    import trimesh

    from swfg.mesh import normalize, validate

    b = int(round(np.sqrt(n_triangles / 4)))
    tm = trimesh.creation.torus(1.0, 0.4, major_sections=2 * b, minor_sections=b)
    V, F, _ = validate(np.asarray(tm.vertices), np.asarray(tm.faces), "torus")
    return normalize(V)[0], F


def patch_wireframe(V, F, faces_per_patch: int = 4000, seed: int = 0):
    """Boundaries of random face patches grown breadth-first (all at once) from random seeds."""
    import scipy.sparse as sp

    from swfg.mesh import Topology
    from swfg.wireframe import Wireframe, classify_sharp, curves_from_edges

    topo = Topology(V, F)
    adj, m = topo.face_adjacency, len(F)
    G = sp.coo_matrix((np.ones(len(adj)), (adj[:, 0], adj[:, 1])), shape=(m, m)).tocsr()
    G = (G + G.T).tocsr()
    n_patches = max(8, m // faces_per_patch)
    label = np.full(m, -1)
    front = np.random.default_rng(seed).choice(m, n_patches, replace=False)
    label[front] = np.arange(n_patches)
    while len(front):
        nb = G[front].tocoo()
        src, dst = label[front][nb.row], nb.col
        new = label[dst] < 0
        dst, first = np.unique(dst[new], return_index=True)
        label[dst] = src[new][first]
        front = dst
    ef = topo.edge_faces
    cut = (ef[:, 1] >= 0) & (label[ef[:, 0]] != label[np.maximum(ef[:, 1], 0)])
    return Wireframe(classify_sharp(curves_from_edges(topo.edges[cut]), topo))


def make_inputs(family: str, n_triangles: int, workdir: Path):
    """Write ``<family>_<n>.ply`` and its ``.wire.json`` (reused when present); returns both paths
    and the mesh's counts."""
    from swfg import wireframe as wfm
    from swfg.io import write_json, write_mesh
    from swfg.mesh import load_mesh

    mesh, wire = workdir / f"{family}_{n_triangles}.ply", workdir / f"{family}_{n_triangles}.wire.json"
    if not (mesh.is_file() and wire.is_file()):
        if family == "torus":
            V, F = torus(n_triangles)
            wf = patch_wireframe(V, F)
        else:
            from bench.common import cad_mesh
            from swfg.methods import run

            V, F = cad_mesh(n_triangles)
            wf = run("baselines.dihedral:extract", V, F, {}).wireframe
        write_mesh(mesh, V, F)
        write_json(wire, wfm.to_dict(wf, V))
    V, F, _ = load_mesh(mesh, repair=False)
    n_pinned = len(wfm.read(wire).vertex_ids())
    return mesh, wire, {"n_faces": int(len(F)), "n_vertices": int(len(V)),
                        "pinned_fraction": round(n_pinned / len(V), 4)}


# --------------------------------------------------------------------------------------------
# series: run inside the fresh process


def series_evaluate(mesh, wire, workdir) -> dict:
    """``swfg evaluate`` itself (reads the files, reconstructs, measures both directions in two
    processes, writes the metrics JSON and the reconstruction PLY)."""
    from swfg.cli import main

    out = Path(workdir) / (Path(mesh).stem + ".metrics.json")
    main(["evaluate", str(mesh), str(wire), "-o", str(out), "--recon", str(out.with_suffix(".ply"))])
    rec = json.loads(out.read_text())
    t = rec["evaluation_timing"]
    return {"status": rec["status"], "hausdorff": rec["hausdorff"], "rms": rec["rms"],
            "reconstruct_wall_s": t["reconstruct"]["wall_s"], "reconstruct_cpu_s": t["reconstruct"]["cpu_s"],
            "distance_wall_s": t.get("distance", {}).get("wall_s"),
            "n_samples_ab": rec["n_samples_ab"], "max_samples": rec.get("max_samples"),
            # each distance worker's own wall / CPU: preparing the mesh's side during the
            # reconstruction, waiting for it, measuring
            "distance_workers": t.get("distance", {}).get("workers")}


def series_evaluate_uncapped(mesh, wire, workdir) -> dict:
    """``evaluate`` as ``swfg evaluate`` runs it (two workers) but with 10 samples per face at
    every size (``max_samples=None``): what the sample cap changes in time and numbers. Not in
    the default series (``SCALING_SERIES=evaluate,evaluate_uncapped``)."""
    from swfg import wireframe as wfm
    from swfg.evaluate import evaluate
    from swfg.mesh import load_mesh

    V, F, _ = load_mesh(mesh, repair=False)
    res = evaluate(V, F, wfm.read(wire), workers=2, max_samples=None)
    keys = ("status", "hausdorff", "rms", "mean", "h_ab", "h_ba", "rms_ab", "rms_ba", "n_samples_ab")
    return {k: res[k] for k in keys}


def series_reconstruct(mesh, wire, workdir) -> dict:
    """The reconstruction alone (mesh and wireframe read first, not timed inside)."""
    from swfg import wireframe as wfm
    from swfg.mesh import load_mesh
    from swfg.metrics import measure
    from swfg.reconstruct import reconstruct

    V, F, _ = load_mesh(mesh, repair=False)
    rec, t = measure(reconstruct, V, F, wfm.read(wire))
    return {"status": rec.status, "inner_wall_s": t["wall_s"], "inner_cpu_s": t["cpu_s"]}


def _extraction(mesh, entry: str, params: dict, workers: int = 1) -> dict:
    """One method's extraction as the workflow runs it (``swfg.methods.run``: the mesh read
    first, the call measured inside), the process's imports and mesh reading included outside;
    ``workers`` as ``swfg extract --workers`` (default 2 there)."""
    from swfg.mesh import load_mesh
    from swfg.methods import run

    V, F, _, topo = load_mesh(mesh, repair=False, topology=True)
    ext = run(entry, V, F, params, topo=topo, workers=workers)
    t = ext.wireframe.timing["measured"]
    out = {"inner_wall_s": t["wall_s"], "inner_cpu_s": t["cpu_s"], "n_curves": len(ext.wireframe.curves),
           "workers": workers}
    if ext.n_proxies is not None:
        out.update(n_proxies=int(ext.n_proxies),
                   stages={k: round(v, 3) for k, v in ext.wireframe.timing["stages"].items()})
    return out


def series_swfg_fixed(mesh, wire, workdir) -> dict:
    """SWFG at a fixed n = 50 as ``swfg extract --patches 50`` runs it (two workers; issue 14
    bar at 1M: ≤ 20 s)."""
    return _extraction(mesh, "swfg.pipeline:extract", {"n_patches": 50}, workers=2)


def series_swfg_fixed_one_worker(mesh, wire, workdir) -> dict:
    """SWFG at a fixed n = 50 in one process, as a workflow job of one thread runs it."""
    return _extraction(mesh, "swfg.pipeline:extract", {"n_patches": 50})


def series_swfg_search(mesh, wire, workdir) -> dict:
    """SWFG with the patch-count search, the default, as ``swfg extract`` runs it (two workers;
    issue 14 bar at 1M: ≤ 60 s)."""
    return _extraction(mesh, "swfg.pipeline:extract", {}, workers=2)


def series_dihedral(mesh, wire, workdir) -> dict:
    """The dihedral-angle baseline."""
    return _extraction(mesh, "baselines.dihedral:extract", {})


#: name → callable(mesh_path, wire_path, workdir) -> dict, each measured in a fresh process
SERIES = {"evaluate": series_evaluate, "reconstruct": series_reconstruct, "swfg_fixed": series_swfg_fixed,
          "swfg_search": series_swfg_search, "dihedral": series_dihedral}
#: run only when named in SCALING_SERIES
OPTIONAL_SERIES = {"evaluate_uncapped": series_evaluate_uncapped, "swfg_fixed_one_worker": series_swfg_fixed_one_worker}


# --------------------------------------------------------------------------------------------
# measuring one point from outside


def _tree_pss_kb(pid: int) -> int:
    """Summed PSS of ``pid`` and all its descendants (0 for a process that is gone): forked
    workers share their parent's pages, which PSS counts once, RSS once per process."""
    total, todo = 0, [pid]
    while todo:
        p = todo.pop()
        try:
            with open(f"/proc/{p}/smaps_rollup") as f:
                total += next((int(line.split()[1]) for line in f if line.startswith("Pss:")), 0)
            for task in os.listdir(f"/proc/{p}/task"):
                with open(f"/proc/{p}/task/{task}/children") as f:
                    todo += [int(c) for c in f.read().split()]
        except (FileNotFoundError, ProcessLookupError, PermissionError):
            pass
    return total


def measure_point(series: str, mesh: Path, wire: Path, workdir: Path) -> dict:
    """Run ``SERIES[series]`` in a fresh interpreter; wall, CPU (process + children), peak RSS."""
    load = os.getloadavg()[0]
    cmd = [sys.executable, "-m", "bench.bench_scaling", "--point", series, str(mesh), str(wire), str(workdir)]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    peak_tree = 0
    while True:
        pid, status, ru = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        peak_tree = max(peak_tree, _tree_pss_kb(proc.pid))
        time.sleep(0.2)  # smaps_rollup walks page tables: sampling often would slow the point
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    out, err = proc.stdout.read(), proc.stderr.read()
    if proc.returncode:
        raise RuntimeError(f"{series} on {mesh.name} failed ({proc.returncode}): {err[-2000:]}")
    inner = json.loads(out.strip().splitlines()[-1])
    return {"wall_s": round(wall, 3), "cpu_s": round(ru.ru_utime + ru.ru_stime, 3),
            "peak_rss_mb": round(ru.ru_maxrss / 1024, 1), "peak_tree_pss_mb": round(peak_tree / 1024, 1),
            "load_avg_1min": round(load, 2), **inner}


def slope(sizes, times) -> float:
    """Least-squares slope of log(time) against log(size)."""
    return float(np.polyfit(np.log(sizes), np.log(times), 1)[0])


def plot(result: dict, path: Path) -> None:
    """One log-log panel per mesh family: every series' wall and CPU time against the triangle
    count, the fitted slope in the legend, the bars at 1M as markers."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fams = list(result["families"])
    fig, axes = plt.subplots(1, len(fams), figsize=(6.4 * len(fams), 5.0), squeeze=False)
    for ax, fam in zip(axes[0], fams):
        for i, (name, s) in enumerate(result["families"][fam]["series"].items()):
            n = [p["n_faces"] for p in s["points"]]
            color = f"C{i}"
            for key, style in (("wall_s", "-o"), ("cpu_s", "--s")):
                t = [p[key] for p in s["points"]]
                k = s["slope_" + key[:-2]]
                ax.loglog(n, t, style, color=color, ms=4,
                          label=f"{name} {key[:-2]}" + ("" if k is None else f" (slope {k:.2f})"))
            bar = BARS.get(f"{name}_1M_wall_s")
            if bar:
                ax.plot([1e6], [bar], "_", color=color, ms=18, mew=2)
        ax.set_xlabel("triangles")
        ax.set_ylabel("seconds (fresh process, I/O included)")
        ax.set_title(f"{fam}: slopes fitted 25k–1M; bars at 1M as dashes", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _series(name: str, inputs: dict, workdir: Path) -> dict:
    """Measure one series at every size; its points and fitted log-log slopes."""
    pts = []
    for n, (mesh, wire, info) in inputs.items():
        pts.append({"n_triangles_target": n, **info, **measure_point(name, mesh, wire, workdir)})
        print(f"  {mesh.stem:16s} {name:12s} {info['n_faces']:>8d} faces: {pts[-1]['wall_s']:7.2f} s wall, "
              f"{pts[-1]['cpu_s']:7.2f} s CPU, {pts[-1]['peak_rss_mb']:7.0f} MB "
              f"(tree PSS {pts[-1]['peak_tree_pss_mb']:.0f} MB), load {pts[-1]['load_avg_1min']}", flush=True)
    return {"points": pts, **_slopes(pts)}


def _slopes(pts) -> dict:
    """``slope_wall``, ``slope_cpu``: log-log slopes over the points from 25k to 1M (None with
    fewer than two such sizes)."""
    fit = [p for p in pts if 25_000 <= p["n_triangles_target"] <= 1_000_000]
    return {f"slope_{key}": round(slope([p["n_faces"] for p in fit], [p[f"{key}_s"] for p in fit]), 3)
            if len(fit) >= 2 else None for key in ("wall", "cpu")}


def _checks(fam: str, series: dict) -> dict:
    """The issue-14 bars of one family: slope of each barred series, wall and peak RSS at 1M."""
    out = {}
    for name in ("evaluate", "swfg_fixed", "swfg_search"):
        s = series.get(name)
        if not s:
            continue
        if s["slope_wall"] is not None:
            out[f"{fam}_{name}_slope_wall<={BARS['slope']:g}"] = s["slope_wall"] <= BARS["slope"]
        at_1m = [p for p in s["points"] if p["n_triangles_target"] == 1_000_000]
        if at_1m:
            bar = BARS[f"{name}_1M_wall_s"]
            out[f"{fam}_{name}_1M_wall_s<={bar:g}"] = at_1m[0]["wall_s"] <= bar
            out[f"{fam}_{name}_1M_peak_rss_mb<=3072"] = at_1m[0]["peak_rss_mb"] <= BARS["peak_rss_mb"]
    return out


def run(sizes=None, series=None, families=None) -> dict:
    sizes = sizes or tuple(int(s) for s in os.environ.get("SCALING_SIZES", "").split(",") if s) or SIZES
    names = series or [n for n in os.environ.get("SCALING_SERIES", "").split(",") if n] or list(SERIES)
    fams = families or [f for f in os.environ.get("SCALING_FAMILIES", "").split(",") if f] or list(FAMILIES)
    workdir = Path(os.environ.get("SCALING_WORKDIR") or tempfile.mkdtemp(prefix="swfg-scaling-"))
    workdir.mkdir(parents=True, exist_ok=True)
    result = {"sizes": list(sizes), "families": _previous_families(), "workdir": str(workdir), "bars": BARS,
              "checks": {}}
    for fam in fams:
        inputs = {n: _inputs_in_subprocess(fam, n, workdir) for n in sizes}
        series = result["families"].setdefault(fam, {"series": {}})["series"]
        for name in names:
            series[name] = _merged(series.get(name), _series(name, inputs, workdir))
    for fam, f in result["families"].items():
        result["checks"].update(_checks(fam, f["series"]))
    plot(result, OUT / "scaling.png")
    result["plot"] = str(OUT / "scaling.png")
    return result


def _merged(old: dict | None, new: dict) -> dict:
    """A series' points of this run (stamped ``measured``) over its earlier points at other sizes,
    by size, with the slopes fitted again."""
    stamp = time.strftime("%Y-%m-%d %H:%M")
    pts = {p["n_triangles_target"]: p for p in (old or {}).get("points", [])}
    pts.update({p["n_triangles_target"]: {**p, "measured": stamp} for p in new["points"]})
    return {"points": [pts[n] for n in sorted(pts)], **_slopes(pts.values())}


def _previous_families() -> dict:
    """The series of the last ``scaling.json`` (:func:`_merged` keeps the points this run does
    not measure)."""
    try:
        return json.loads((OUT / "scaling.json").read_text())["families"]
    except (OSError, ValueError, KeyError):
        return {}


def _inputs_in_subprocess(family: str, n: int, workdir: Path):
    # built in a throw-away process: Linux carries a parent's peak RSS over fork + exec into
    # the child's ru_maxrss, so a bench process that had built the 1M mesh would report its
    # own 650 MB as every point's peak
    out = subprocess.run([sys.executable, "-m", "bench.bench_scaling", "--inputs", family, str(n), str(workdir)],
                         cwd=ROOT, capture_output=True, text=True, check=True)
    mesh, wire, info = json.loads(out.stdout.strip().splitlines()[-1])
    return Path(mesh), Path(wire), info


def _point_main(argv) -> int:
    name, mesh, wire, workdir = argv
    print(json.dumps({**SERIES, **OPTIONAL_SERIES}[name](mesh, wire, workdir)))
    return 0


if __name__ == "__main__":
    if sys.argv[1:2] == ["--point"]:
        sys.exit(_point_main(sys.argv[2:]))
    if sys.argv[1:2] == ["--inputs"]:
        m, w, i = make_inputs(sys.argv[2], int(sys.argv[3]), Path(sys.argv[4]))
        print(json.dumps([str(m), str(w), i]))
        sys.exit(0)
    print(json.dumps(run(), indent=1))
