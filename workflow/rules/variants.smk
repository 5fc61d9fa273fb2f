# Variants: a method with some parameters overridden (swfg.harness.config.Variant), extracted
# and evaluated exactly as for Table 2 by the same job functions, over its models, under
# results/{study}/{method}/{variant}/. Studies (config.STUDIES): the rate-distortion sweeps.
# Each study is collected into results/{study}/summary.csv, which also lists every method's own
# run as variant "default" (a variant whose parameters resolve to the method's own is not run
# again: its rows are the Table 2 job's).


import functools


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
            pts.append({"study": study, "method": method, "variant": cfg.DEFAULT, "model": model,
                        "default": True, **own})
            for (m, name), v in VARIANTS[study].items():
                if m != method or model not in v.models:
                    continue
                key = {"study": study, "method": method, "variant": name, "model": model, **v.keys}
                if cfg.is_default(config, v, model):
                    pts[-1].update({k: x for k, x in key.items() if k != "variant"})
                    continue
                w = dict(study=study, method=method, variant=name, model=model)
                pts.append({**key, "default": False,
                            "metrics": expand(rules.variant_point.output.metrics, **w)[0],
                            "record": expand(rules.variant_point.output.record, **w)[0]})
    return pts


def point_keys(points):
    """The summary's key columns of ``points`` (paths dropped)."""
    return [{k: v for k, v in p.items() if k not in ("metrics", "record")} for p in points]


# One job per point: the extract and evaluate jobs run one after the other in one isolated child
# (same functions, same parameters as the methods' own extract and evaluate rules). Two jobs per
# point cost two more interpreter start-ups (~2 s each, imports of numpy/scipy/trimesh/pymeshlab
# and the mesh load): as much as the work itself for most points.
rule variant_point:
    wildcard_constraints:
        study=alternation(STUDIES),
        variant=alternation(sorted({n for s in VARIANTS.values() for _, n in s})),
    input:
        mesh=rules.mesh.output.mesh,
        gt=rules.mesh.output.gt,
        record_mesh=rules.mesh.output.record,
    output:
        wire="results/{study}/{method}/{variant}/{model}.wire.json",
        obj="results/{study}/{method}/{variant}/{model}.wire.obj",
        record="results/{study}/{method}/{variant}/{model}.record.json",
        metrics="results/{study}/{method}/{variant}/{model}.metrics.json",
        # nothing reads a variant's surface: kept only until the job is done
        recon=temp("results/{study}/{method}/{variant}/{model}.recon.ply"),
    params:
        job="extract_evaluate",
        method=extract_params,
        evaluate=cfg.evaluate_params(config),
    # the two Hausdorff directions one after the other (identical numbers, tested): two points
    # run side by side instead, which uses two cores better than one point's two processes
    threads: 1
    resources:
        runtime=runtime("extract") + runtime("evaluate"),
    log:
        "results/logs/{study}/{method}/{variant}/{model}.log",
    benchmark:
        "results/benchmarks/{study}/{method}/{variant}/{model}.tsv"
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
