"""The workflow's jobs: one function per kind of job, and :data:`JOBS`, the explicit table the
rules name (``params: job=...``).

Each function takes a job description (:func:`swfg.harness.isolation.job_from_snakemake`: named
``input``/``output`` paths, ``params``, ``wildcards``) and writes every declared output
atomically. No algorithm lives here.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Callable, NamedTuple

from .. import resources
from ..io import atomic_write, read_json, write_json
from . import placeholders, records

GT_NONE = "swfg-groundtruth/none"


def _say(msg: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", flush=True)


def _load_normalised(path):
    """The workflow's mesh PLY (already validated and normalised by the mesh job): V, F and
    the Topology its validation built."""
    from ..mesh import load_mesh

    V, F, _, topo = load_mesh(path, repair=False, topology=True)
    return V, F, topo


def _workers(job: dict) -> int:
    """Processes a job may use: two when its rule grants two threads (``--set-threads``)."""
    return min(2, int(job.get("threads") or 1))


def mesh(job: dict) -> None:
    """Build/load, validate and normalise one model; mesh PLY, ground truth, preview, record."""
    from .. import datasets
    from ..wireframe import mesh_info

    out, spec = job["output"], job["params"]["spec"]
    _say(f"building {spec.get('name')} from {spec.get('set')}:{spec.get('source')}")
    gt_path = Path(out["gt"])
    gt_path.unlink(missing_ok=True)  # so a stale file cannot pass for this build's ground truth
    t0 = time.perf_counter()
    report = datasets.build(spec, out["mesh"], gt_out=out["gt"], preview_out=out["preview"])
    elapsed = time.perf_counter() - t0
    has_gt = gt_path.exists()
    if not has_gt:
        write_json(gt_path, {"format": GT_NONE,
                             "reason": "source is a triangle mesh: no B-rep curves to compare"})
    V, F, _ = _load_normalised(out["mesh"])
    records.write(out["record"], records.make(
        records.OK, "mesh", job["wildcards"], spec=spec, mesh=mesh_info(V, F), has_gt=has_gt,
        build_s=elapsed, report=report))


def extract(job: dict) -> None:
    """Run one method on one mesh (:func:`swfg.methods.run`); wireframe JSON + OBJ (+ patches)
    as one set, and a record with the extraction's own timing (wall, CPU, CPU %, peak RSS)."""
    from .. import methods

    out, p = job["output"], job["params"]["method"]
    method, model = job["wildcards"]["method"], job["wildcards"]["model"]
    V, F, topo = _load_normalised(job["input"]["mesh"])
    resources.check(len(F), "extract", job["params"].get("memory_limit_mb"), job["input"]["mesh"])
    _say(f"{method} on {model}: {len(F)} triangles, params {p['params']}")
    ext = methods.run(p["entry"], V, F, p["params"], topo=topo, method=method,
                      sharp_angle_deg=p["sharp_angle_deg"], say=_say, workers=_workers(job))
    wf = ext.wireframe
    methods.write_outputs(ext, V, out["wire"], out["obj"], out.get("patches"))
    timing = wf.timing["measured"]
    _say(f"{len(wf.curves)} curves, {timing['wall_s']:.3f} s wall, {timing['peak_rss_mb']:.0f} MB")
    records.write(out["record"], records.make(
        records.OK, "extract", job["wildcards"], n_faces=int(len(F)), n_patches=ext.n_patches,
        n_proxies=ext.n_proxies,
        search_curve=[[n, v] for n, v in (ext.search_curve or [])],
        timing=timing, stages=wf.timing.get("stages", {}),
        stats={k: v for k, v in wf.stats.items() if k not in ("open_endpoints", "search_curve")}))


def evaluate(job: dict) -> None:
    """Reconstruct a surface from the wireframe and measure it against the mesh
    (:func:`swfg.evaluate.evaluate`); metrics JSON + reconstruction PLY."""
    from .. import groundtruth, methods
    from .. import wireframe as wfm
    from ..evaluate import EVALUATION_KEYS
    from ..evaluate import evaluate as run_evaluate
    from ..io import write_mesh

    inp, out, p = job["input"], job["output"], job["params"]
    method, model = job["wildcards"]["method"], job["wildcards"]["model"]
    mesh_rec = records.require_ok(inp["record_mesh"], "mesh")
    ext_rec = records.require_ok(inp["record_extract"], "extract")
    methods.check_outputs(inp["wire"], inp.get("obj"))
    V, F, topo = _load_normalised(inp["mesh"])
    resources.check(len(F), "evaluate", p.get("memory_limit_mb"), inp["mesh"])
    wf = wfm.read(inp["wire"])
    gt = None
    if read_json(inp["gt"]).get("format") != GT_NONE:
        gt = groundtruth.read(inp["gt"])
    same = p.get("same_as")
    if same is not None:
        # this very wireframe (same curves, same sharp flags) was evaluated on this mesh with
        # these settings: the evaluation is deterministic, so its numbers are this point's
        _say(f"{method} on {model}: {len(wf.curves)} curves, the same wireframe as {same}")
        res = {k: v for k, v in read_json(same).items() if k in EVALUATION_KEYS}
        res["same_wireframe_as"] = same
    else:
        _say(f"evaluating {method} on {model}: {len(wf.curves)} curves, ground truth: {gt is not None}")
        # the two distance directions run in parallel when the rule grants two threads
        res = dict(run_evaluate(V, F, wf, gt=gt, workers=_workers(job), topo=topo,
                                **p["evaluate"]))
    recon = res.pop("reconstruction", None)
    status = res.pop("status", records.OK)
    if recon is not None and getattr(recon, "status", "ok") == "ok" and recon.V is not None:
        write_mesh(out["recon"], recon.V, recon.F)
    else:
        atomic_write(out["recon"], b"")  # N.A. (the record says why), or an evaluation reused
        if status == records.OK and same is None:
            status = records.NA
    res["reason"] = res.get("reason") or ""
    records.write(out["metrics"], records.make(
        status, "evaluate", job["wildcards"], set=mesh_rec.get("spec", {}).get("set"),
        n_faces=int(len(F)), n_patches=ext_rec.get("n_patches"), n_proxies=ext_rec.get("n_proxies"),
        extraction=ext_rec.get("timing"), wireframe=ext_rec.get("stats"), **res))


def curves_key(wire_path) -> str | None:
    """A hash of a wireframe JSON's curves (vertex paths, sharp flags, kinds): equal keys, equal
    evaluations. None for a file that is not a wireframe (a failed extraction's placeholder)."""
    import hashlib
    import json

    try:
        curves = read_json(wire_path)["curves"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return hashlib.sha256(json.dumps(curves, sort_keys=True).encode()).hexdigest()


def extract_evaluate(job: dict, seen: dict | None = None) -> None:
    """One point of a study (a method variant on one model): :func:`extract` then
    :func:`evaluate` on its wireframe; outputs ``wire``, ``obj``, ``record`` (the extraction's)
    and ``metrics``, ``recon`` (the evaluation's). ``seen`` maps :func:`curves_key` to the
    metrics record of a wireframe already evaluated on this mesh with the same settings: an
    identical wireframe takes that evaluation instead of computing it again (dihedral thresholds
    of 15° and 45° give the same edges of a box), and a new one is added."""
    out, p = job["output"], job["params"]
    extract({**job, "output": {k: out[k] for k in ("wire", "obj", "record")},
             "params": {"method": p["method"]}})
    key = curves_key(out["wire"])
    same = seen.get(key) if seen is not None and key else None
    evaluate({**job, "input": {**job["input"], "wire": out["wire"], "obj": out["obj"],
                               "record_extract": out["record"]},
              "output": {k: out[k] for k in ("metrics", "recon")},
              "params": {"evaluate": p["evaluate"], "same_as": same}})
    if seen is not None and key and same is None:  # evaluate raised otherwise: nothing to reuse
        seen[key] = out["metrics"]


def variant_points(job: dict) -> None:
    """Every variant of one method in a study on one model (``params.variants``, their
    ``params.methods``), one after the other in this process: :func:`extract_evaluate` each. A
    point that raises gets failure records with its reason (its ``record.json`` and
    ``metrics.json``; the wireframe files too) and the next point runs; nothing reads a
    variant's reconstructed surface, so it is not kept. A point whose wireframe equals the
    method's own run's (inputs ``default_wire``, ``default_metrics``) or an earlier point's takes
    that evaluation (:func:`extract_evaluate`)."""
    import tempfile

    out, p, inp = job["output"], job["params"], job["input"]
    seen = {}  # curves_key -> metrics record: each distinct wireframe is evaluated once
    own = curves_key(inp["default_wire"]) if inp.get("default_wire") else None
    if own and records.read(inp["default_metrics"])["status"] != records.FAILED:
        seen[own] = inp["default_metrics"]  # the method's own run
    for i, name in enumerate(p["variants"]):
        wildcards = {"study": p["study"], "method": p["method_name"], "variant": name,
                     "model": job["wildcards"]["model"]}
        files = {k: out[k][i] for k in ("wire", "obj", "record", "metrics")}
        with tempfile.TemporaryDirectory(prefix="swfg-point-") as tmp:
            point = {**job, "wildcards": wildcards, "output": {**files, "recon": f"{tmp}/recon.ply"},
                     "params": {"method": p["methods"][i], "evaluate": p["evaluate"]}}
            try:
                extract_evaluate(point, seen)
            except Exception as exc:  # noqa: BLE001 — one point's failure is that point's record
                import traceback

                traceback.print_exc()
                _say(f"point {name} failed: {type(exc).__name__}: {exc}")
                placeholders.write_failure({**point, "output": files, "job": "extract_evaluate"},
                              f"{type(exc).__name__}: {exc}"[:2000])


def collect(job: dict) -> None:
    """All metrics records → one long table (``results/metrics/summary.csv``; a study's
    ``results/{study}/summary.csv`` with its key columns from ``params.point_keys``)."""
    from ..tables import collect_metrics

    df = collect_metrics(job["input"]["metrics"], job["input"]["extract_records"],
                         (job.get("params") or {}).get("point_keys"))
    atomic_write(job["output"]["summary"], df.to_csv(index=False))


def tables(job: dict) -> None:
    from ..tables import write_all

    write_all(job["input"]["summary"], job["output"], job["params"])


def figure_search(job: dict) -> None:
    from ..figures import search_curve_figure

    search_curve_figure(job["input"]["record_extract"], job["output"]["png"],
                        job["wildcards"]["model"], job["params"].get("paper_n"))


def _outward(record_path) -> bool:
    """The mesh stage's record says its mesh is closed and wound outward (older records: no)."""
    return bool((records.read(record_path).get("report") or {}).get("outward"))


def figure_panel(job: dict) -> None:
    from ..figures import panel_figure

    i = job["input"]
    panel_figure(i["mesh"], i["patches"], i["wire"], i["recon"], i["metrics"],
                 job["output"]["png"], job["wildcards"]["model"], job["wildcards"]["method"],
                 label=job["params"].get("label"), closed=_outward(i["record_mesh"]))


def figure_methods(job: dict) -> None:
    from ..figures import methods_figure

    i = job["input"]
    methods_figure(i["mesh"], dict(zip(job["params"]["methods"], i["wire"])),
                   dict(zip(job["params"]["methods"], i["metrics"])),
                   job["output"]["png"], job["wildcards"]["model"], job["params"].get("labels"),
                   closed=_outward(i["record_mesh"]))


def figure_bars(job: dict) -> None:
    from ..figures import distance_bars

    distance_bars(job["input"]["summary"], job["output"]["png"], job["params"]["methods"],
                  job["params"].get("labels"))


def figure_ratedistortion(job: dict) -> None:
    """One model's rate-distortion figure from its sweep points' records (the same collection
    as a study's summary, restricted to the model)."""
    from ..figures import ratedistortion_figure
    from ..tables import collect_metrics

    i, p = job["input"], job["params"]
    df = collect_metrics(i["metrics"], i["extract_records"], p["point_keys"])
    ratedistortion_figure(df, job["output"]["png"], job["wildcards"]["model"], p["methods"],
                          p.get("labels"), max(p.get("taus") or [0.02]))


def study_table(job: dict) -> None:
    """A table of a study's summary (``params.table``: a name of
    :data:`swfg.tables.STUDY_TABLES`), in every format the rule declares."""
    from ..tables import write_study_table

    write_study_table(job["params"]["table"], job["input"]["summary"], job["output"], job["params"])


def figure_ablation(job: dict) -> None:
    from ..figures import ablation_figure
    from ..tables import read_summary

    ablation_figure(read_summary(job["input"]["summary"]), job["output"]["png"], job["params"])


def view(job: dict) -> None:
    """The interactive 3D page of one wireframe (:func:`swfg.view.stage`)."""
    from ..view import stage

    stage(job)


def views_index(job: dict) -> None:
    """``results/views/index.html``: a table of links to every 3D page (model × method)."""
    import html
    import os

    out = Path(job["output"]["html"])
    p = job["params"]
    pages = iter(job["input"]["pages"])  # method-major, as the rule expands them
    links = {(m, model): next(pages) for m in p["methods"] for model in p["models"]}
    head = "".join(f"<th>{html.escape(p['labels'].get(m, m))}</th>" for m in p["methods"])
    rows = "".join(
        f"<tr><td>{html.escape(model)}</td>" + "".join(
            f'<td><a href="{html.escape(os.path.relpath(links[m, model], out.parent))}">view</a></td>'
            for m in p["methods"]) + "</tr>\n" for model in p["models"])
    atomic_write(out, f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>3D views</title></head>"
                      f"<body><h3>Interactive 3D views of every wireframe</h3><table><tr><th>model</th>{head}</tr>\n"
                      f"{rows}</table></body></html>\n")


def batch(job: dict) -> None:
    """Several small jobs of one model in this one process (``params.parts``: each a job name of
    :data:`JOBS`, its ``input`` and ``output`` as names of this job's, its ``params`` and extra
    ``wildcards``), so that they share one interpreter start, one set of imports and the file
    cache. Each part is isolated like a job of its own, minus the child process: a part whose
    upstream record failed, or that raises, gets failure placeholders for its outputs with the
    reason, and the next part runs."""
    import traceback

    def pick(names, paths):
        return {k: [paths[n] for n in v] if isinstance(v, list) else paths[v] for k, v in names.items()}

    for part in job["params"]["parts"]:
        spec = JOBS[part["job"]]
        sub = {"job": part["job"], "wildcards": {**job["wildcards"], **part.get("wildcards", {})},
               "input": pick(part["input"], job["input"]), "output": pick(part["output"], job["output"]),
               "params": part.get("params") or {}, "threads": 1}
        up = records.first_failure({k: sub["input"][k] for k in spec.upstream if k in sub["input"]})
        if up is not None:
            _say(f"{part['job']} {sub['wildcards']}: upstream failed, not run: {up['reason']}")
            placeholders.write_failure(sub, up["reason"], stage=records.UPSTREAM, origin=up["origin"])
            continue
        t0 = time.perf_counter()
        try:
            spec.run(sub)
        except Exception as exc:  # noqa: BLE001 — one part's failure is that part's placeholder
            traceback.print_exc()
            _say(f"{part['job']} {sub['wildcards']} failed: {type(exc).__name__}: {exc}")
            placeholders.write_failure(sub, f"{type(exc).__name__}: {exc}"[:2000])
            continue
        _say(f"{part['job']} {sub['wildcards']}: {time.perf_counter() - t0:.2f} s")


class Job(NamedTuple):
    """One row of :data:`JOBS`: the function; ``isolated`` (per-model: a failure becomes N.A.
    records) or not (an aggregate: a failure stops the run); the ``timeouts:`` config key of its
    wall-clock limit; the inputs holding upstream status records (a failed one is passed on)."""

    run: Callable[[dict], None]
    isolated: bool = True
    timeout: str | None = None
    upstream: tuple = ()


JOBS = {
    "mesh": Job(mesh, timeout="mesh"),
    "extract": Job(extract, timeout="extract", upstream=("record_mesh",)),
    "evaluate": Job(evaluate, timeout="evaluate", upstream=("record_mesh", "record_extract")),
    # timeout: the rule's params.timeout_s (the points' extract + evaluate limits summed)
    "variant_points": Job(variant_points, upstream=("record_mesh",)),
    "collect": Job(collect, isolated=False),
    "tables": Job(tables, isolated=False),
    # timeout: the rule's params.timeout_s (its parts' limits summed); upstream: per part
    "batch": Job(batch, upstream=("record_mesh",)),
    "figure_search": Job(figure_search, timeout="figures", upstream=("record_extract",)),
    "figure_panel": Job(figure_panel, timeout="figures", upstream=("record_mesh", "record_extract")),
    "figure_methods": Job(figure_methods, timeout="figures", upstream=("record_mesh",)),
    "figure_bars": Job(figure_bars, isolated=False),
    "view": Job(view, timeout="figures", upstream=("record_mesh", "record_extract")),
    "views_index": Job(views_index, isolated=False),
    "figure_ratedistortion": Job(figure_ratedistortion, timeout="figures", upstream=("record_mesh",)),
    "study_table": Job(study_table, isolated=False),
    "figure_ablation": Job(figure_ablation, isolated=False),
}
