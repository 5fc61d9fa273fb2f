"""The workflow's job bodies and config helpers: glue between Snakemake and the library.

Each stage function takes a job description (``swfg.runner.job_from_snakemake``: named
``input``/``output`` paths, ``params``, ``wildcards``) and writes every declared output
atomically. They run inside :func:`swfg.runner.run`, which turns any exception into
``status: failed`` records. No algorithm lives here.

Status records (small JSON files, read by downstream jobs and the tables):
``results/meshes/{model}.record.json``, ``results/wireframes/{method}/{model}.record.json``
and the metrics file ``results/metrics/{method}/{model}.json`` itself; ``status`` is
``ok``, ``na`` (the wireframe admits no reconstruction, the paper's N.A.) or ``failed``.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .io import atomic_write, read_json, write_json

GT_NONE = "swfg-groundtruth/none"


# --------------------------------------------------------------------------------------------
# config helpers (called from the Snakefile at parse time; keep them import-light)


def select_models(config: dict) -> dict:
    """``{model: spec}`` over all configured mesh sets, filtered by ``config["models"]``.

    Raises ValueError on a name that two mesh sets both provide, or a filter naming an
    unknown model.
    """
    from . import datasets

    models: dict = {}
    for meshset in config["meshsets"]:
        for name, spec in datasets.list_models(meshset).items():
            if name in models:
                raise ValueError(f"model {name!r} is provided by two mesh sets "
                                 f"({models[name].get('set')} and {spec.get('set')}); rename one")
            models[name] = spec
    wanted = config.get("models") or []
    unknown = sorted(set(wanted) - set(models))
    if unknown:
        raise ValueError(f"config 'models' names unknown models {unknown}; known: {sorted(models)}")
    return {k: models[k] for k in sorted(models) if not wanted or k in wanted}


def method_params(config: dict, method: str, model: str) -> dict:
    """The parameters a method gets for one model: its config ``params`` plus, for methods
    with patches, the per-model fixed patch count (``fixed_patches``; absent → search)."""
    m = config["methods"][method]
    params = dict(m.get("params") or {})
    for name, path in (m.get("from_config") or {}).items():
        params[name] = _config_value(config, path)
    n = (config.get("fixed_patches") or {}).get(model)
    if m.get("patches") and n:
        params[m.get("patch_count_param", "n_patches")] = int(n)
    return params


def _config_value(config: dict, path: str):
    """``config["a"]["b"]`` for the dotted path ``"a.b"`` (ValueError naming a missing key)."""
    value = config
    for key in path.split("."):
        if not isinstance(value, dict) or key not in value:
            raise ValueError(f"from_config: no config key {path!r}")
        value = value[key]
    return value


def evaluate_params(config: dict) -> dict:
    """Keyword arguments of ``swfg.evaluate.evaluate`` from the config sections
    ``reconstruction``, ``metrics`` and ``seed``."""
    rec, met = config["reconstruction"], config["metrics"]
    return {"reconstruction": rec["method"], "sharp_ratio_threshold": rec["sharp_ratio_threshold"],
            "samples_per_face": met["samples_per_face"], "seed": config["seed"],
            "gt_spacing": met["gt_spacing"], "taus": list(met["gt_taus"])}


def paper_patches(model: str):
    """The paper's Table 1 patch count for a model of that name, else None."""
    from .paper import TABLE1_PATCHES

    return TABLE1_PATCHES.get(model)


def source_inputs(spec: dict) -> list[str]:
    """The source file of a model when it is a file (so touching it reruns that model)."""
    src = spec.get("source")
    return [src] if isinstance(src, str) and Path(src).is_file() else []


# --------------------------------------------------------------------------------------------
# helpers


def _say(msg: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", flush=True)


def _load_normalised(path):
    """The workflow's mesh PLY (already validated and normalised by the mesh stage)."""
    from .mesh import load_mesh

    V, F, _ = load_mesh(path, repair=False)
    return V, F


def _check_ok(path, what: str) -> dict:
    rec = read_json(path)
    if rec.get("status") == "failed":
        raise RuntimeError(f"{what} failed: {rec.get('reason')}")
    return rec


# --------------------------------------------------------------------------------------------
# stages


def mesh(job: dict) -> None:
    """Build/load, validate and normalise one model; mesh PLY, ground truth, preview, record."""
    from . import datasets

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
    V, F = _load_normalised(out["mesh"])
    from .wireframe import mesh_info

    write_json(out["record"], {"status": "ok", "stage": "mesh", "model": job["wildcards"]["model"],
                               "spec": spec, "mesh": mesh_info(V, F), "has_gt": has_gt,
                               "build_s": elapsed, "report": report})


def extract(job: dict) -> None:
    """Run one extractor on one mesh; wireframe JSON + OBJ (+ patches) and a record with the
    extraction's own timing (``swfg.metrics.measure``: wall, CPU, CPU %, peak RSS)."""
    from baselines import get_method

    from . import wireframe as wfm
    from .metrics import measure

    out, p = job["output"], job["params"]["method"]
    method, model = job["wildcards"]["method"], job["wildcards"]["model"]
    V, F = _load_normalised(job["input"]["mesh"])
    fn = get_method(p["entry"])
    _say(f"{method} on {model}: {len(F)} triangles, params {p['params']}")
    result, timing = measure(fn, V, F, dict(p["params"]))
    labels = partition = None
    if isinstance(result, tuple):  # (Wireframe, labels, partition) from a patch-producing entry
        wf, labels, partition = (tuple(result) + (None, None))[:3]
    else:
        wf = result
    if not wf.method:
        wf.method = method
    if not wf.mesh:
        wf.mesh = wfm.mesh_info(V, F)
    if "n_curves" not in wf.stats:
        wfm.compute_stats(wf, V)
    wf.timing = dict(wf.timing or {}, measured=timing)
    curve = _search_curve(wf, partition)
    n_patches = _n_patches(wf, labels, partition)
    if "patches" in out:
        if labels is None:
            raise ValueError(f"method {method!r} is configured with patches: true but its entry "
                             f"{p['entry']!r} returned no patch labels")
        from .pipeline import write_patches

        write_patches(out["patches"], labels, n_patches, curve)
    wfm.write_json_file(wf, out["wire"])
    wfm.write_obj(wf, V, out["obj"])
    _say(f"{len(wf.curves)} curves, {timing['wall_s']:.3f} s wall, {timing['peak_rss_mb']:.0f} MB")
    write_json(out["record"], {
        "status": "ok", "stage": "extract", "model": model, "method": method,
        "n_faces": int(len(F)), "n_patches": n_patches,
        "n_proxies": _stat(wf, partition, "n_proxies"), "search_curve": curve,
        "timing": timing, "stages": (wf.timing or {}).get("stages", {}),
        "stats": {k: v for k, v in wf.stats.items() if k != "open_endpoints"},
    })


def _search_curve(wf, partition) -> list:
    """The patch-count search curve [(n, objective)] if the method recorded one."""
    curve = getattr(partition, "search_curve", None)
    if curve is None:
        curve = wf.stats.get("search_curve")
    return [[float(n), float(h) if h is not None else None] for n, h in (curve or [])]


def _stat(wf, partition, name):
    v = wf.stats.get(name, getattr(partition, name, None))
    return int(v) if v is not None else None


def _n_patches(wf, labels, partition):
    n = getattr(partition, "n_patches", None)
    if n is None:
        n = wf.stats.get("n_patches")
    if n is None and labels is not None and len(labels):
        n = int(np.max(labels)) + 1
    return int(n) if n is not None else None


def evaluate(job: dict) -> None:
    """Reconstruct a surface from the wireframe and measure it against the mesh
    (``swfg.evaluate.evaluate``); metrics JSON + reconstruction PLY."""
    from . import groundtruth
    from . import wireframe as wfm
    from .evaluate import evaluate as run_evaluate
    from .io import write_mesh

    inp, out, p = job["input"], job["output"], job["params"]
    method, model = job["wildcards"]["method"], job["wildcards"]["model"]
    mesh_rec = _check_ok(inp["record_mesh"], "mesh")
    ext_rec = _check_ok(inp["record_extract"], "extract")
    V, F = _load_normalised(inp["mesh"])
    wf = wfm.read(inp["wire"])
    info = wfm.mesh_info(V, F)
    gt = None
    if read_json(inp["gt"]).get("format") != GT_NONE:
        gt = groundtruth.read(inp["gt"])
    _say(f"evaluating {method} on {model}: {len(wf.curves)} curves, ground truth: {gt is not None}")
    # the two distance directions run in parallel when the rule grants two threads
    res = dict(run_evaluate(V, F, wf, gt=gt, workers=min(2, int(job.get("threads") or 1)), **p["evaluate"]))
    recon = res.pop("reconstruction", None)
    status = res.pop("status", "ok")
    if recon is not None and getattr(recon, "status", "ok") == "ok" and recon.V is not None:
        write_mesh(out["recon"], recon.V, recon.F)
    else:
        atomic_write(out["recon"], b"")  # N.A.: nothing to write; the record says why
        if status == "ok":
            status = "na"
    record = {"status": status, "stage": "evaluate", "model": model, "method": method,
              "set": mesh_rec.get("spec", {}).get("set"), "n_faces": info["n_faces"],
              "n_patches": ext_rec.get("n_patches"),
              "n_proxies": ext_rec.get("n_proxies"), "extraction": ext_rec.get("timing"),
              "wireframe": ext_rec.get("stats"), **res}
    write_json(out["metrics"], record)


# --------------------------------------------------------------------------------------------
# aggregates


def collect(job: dict) -> None:
    """All metrics records → one long table (``results/metrics/summary.csv``)."""
    from .tables import collect_metrics

    df = collect_metrics(job["input"]["metrics"], job["input"]["extract_records"])
    atomic_write(job["output"]["summary"], df.to_csv(index=False))


def tables(job: dict) -> None:
    from .tables import write_all

    write_all(job["input"]["summary"], job["output"], job["params"])


def figure_search(job: dict) -> None:
    from .figures import search_curve_figure

    search_curve_figure(job["input"]["record_extract"], job["output"]["png"],
                        job["wildcards"]["model"], job["params"].get("paper_n"))


def figure_panel(job: dict) -> None:
    from .figures import panel_figure

    i = job["input"]
    panel_figure(i["mesh"], i["patches"], i["wire"], i["recon"], i["metrics"],
                 job["output"]["png"], job["wildcards"]["model"], job["wildcards"]["method"],
                 label=job["params"].get("label"))


def figure_methods(job: dict) -> None:
    from .figures import methods_figure

    i = job["input"]
    methods_figure(i["mesh"], dict(zip(job["params"]["methods"], i["wire"])),
                   dict(zip(job["params"]["methods"], i["metrics"])),
                   job["output"]["png"], job["wildcards"]["model"], job["params"].get("labels"))


def figure_bars(job: dict) -> None:
    from .figures import distance_bars

    distance_bars(job["input"]["summary"], job["output"]["png"], job["params"]["methods"],
                  job["params"].get("labels"))
