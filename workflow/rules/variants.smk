# Variants: a method with some parameters overridden (swfg.harness.config.Variant), extracted
# and evaluated exactly as for Table 2 by the same job functions, over its models, under
# results/{study}/{method}/{variant}/{model}.*. Studies (config.STUDIES): the rate-distortion
# sweeps. Each study is collected into results/{study}/summary.csv, which also lists every
# method's own run as variant "default" (a variant whose parameters resolve to the method's own
# is not run again: its rows are the Table 2 job's).
#
# One job per (study, method, model) runs that method's variants one after the other in one
# isolated child, each point extracted then evaluated; a point that raises gets failure records
# with its reason and the others go on. One job per point cost ~2 s of interpreter start-up and
# imports (numpy, scipy, trimesh, pymeshlab) plus the mesh load per point: as much as the work of
# most points, and over the time budget of `make reproduce`.
import functools


def variant_file(study, method, name, model, kind):
    """Where a variant point's ``kind`` file (wire.json, wire.obj, record.json, metrics.json) is."""
    return f"results/{study}/{method}/{name}/{model}.{kind}"


VARIANT_KINDS = {"wire": "wire.json", "obj": "wire.obj", "record": "record.json", "metrics": "metrics.json"}


def variant_groups():
    """``[(study, method, models, [Variant])]``: the variants one job runs, grouped so that they
    share their models; variants that resolve to the method's own run on every model are left
    out (the Table 2 job is that point)."""
    groups = {}
    for study, vs in VARIANTS.items():
        for (method, name), v in vs.items():
            if all(cfg.is_default(config, v, model) for model in v.models):
                continue
            groups.setdefault((study, method, v.models), []).append(v)
    return [(s, m, models, vs) for (s, m, models), vs in groups.items()]


def study_points(study, models=None):
    """Every (method, variant, model) point of a study, the methods' own runs included: dicts of
    the summary's key columns plus the ``metrics`` and ``record`` paths holding its results."""
    return _study_points(study, tuple(models or MODELS))


@functools.lru_cache(maxsize=None)  # input functions ask once per job; parameters resolve once
def _study_points(study, models):
    pts = []
    for model in models:
        for method in METHODS:
            own = {"metrics": expand(rules.evaluate.output.metrics, method=method, model=model)[0],
                   "record": expand(rules.extract.output.record, method=method, model=model)[0]}
            mine = {"study": study, "method": method, "variant": cfg.DEFAULT, "model": model,
                    "default": True, **own}
            pts.append(mine)
            for (m, name), v in VARIANTS[study].items():
                if m != method or model not in v.models:
                    continue
                key = {"study": study, "method": method, "variant": name, "model": model, **v.keys}
                if cfg.is_default(config, v, model):
                    mine.update({k: x for k, x in key.items() if k != "variant"})
                    continue
                pts.append({**key, "default": False,
                            "metrics": variant_file(study, method, name, model, "metrics.json"),
                            "record": variant_file(study, method, name, model, "record.json")})
    return pts


def point_keys(points):
    """The summary's key columns of ``points`` (paths dropped)."""
    return [{k: v for k, v in p.items() if k not in ("metrics", "record")} for p in points]


for _study, _method, _models, _vs in variant_groups():

    rule:
        name:
            f"{_study}_{_method}" + ("" if _models == tuple(MODELS) else f"_{len(_models)}")
        wildcard_constraints:
            model=alternation(_models),
        input:
            mesh=rules.mesh.output.mesh,
            gt=rules.mesh.output.gt,
            record_mesh=rules.mesh.output.record,
        output:
            **{k: [variant_file(_study, _method, v.name, "{model}", kind) for v in _vs]
               for k, kind in VARIANT_KINDS.items()},
        params:
            job="variant_points",
            study=_study,
            method_name=_method,
            variants=[v.name for v in _vs],
            # each point's method: entry, resolved parameters (its overrides applied), sharp rule
            methods=lambda w, vs=_vs: [point_params(v, w.model) for v in vs],
            evaluate=cfg.evaluate_params(config),
            timeout_s=len(_vs) * (config["timeouts"]["extract"] + config["timeouts"]["evaluate"]),
        # one Hausdorff direction after the other (identical numbers, tested): two jobs run
        # side by side instead
        threads: 1
        resources:
            runtime=len(_vs) * (runtime("extract") + runtime("evaluate")),
        log:
            f"results/logs/{_study}/{_method}/{{model}}.log",
        benchmark:
            f"results/benchmarks/{_study}/{_method}/{{model}}.tsv"
        script:
            JOB_SCRIPT


localrules:
    variant_collect,


use rule collect_metrics as variant_collect with:
    wildcard_constraints:
        study=alternation(STUDIES),
    input:
        metrics=lambda w: [p["metrics"] for p in study_points(w.study)],
        extract_records=lambda w: [p["record"] for p in study_points(w.study)],
    output:
        summary="results/{study}/summary.csv",
    params:
        job="collect",
        point_keys=lambda w: point_keys(study_points(w.study)),
    log:
        "results/logs/{study}/collect.log",
    benchmark:
        "results/benchmarks/{study}/collect.tsv"
