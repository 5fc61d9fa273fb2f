# Variants: a method with some parameters overridden (swfg.harness.config.Variant), extracted
# and evaluated exactly as for Table 2 by the same job functions, over its models, under
# results/{study}/{method}/{variant}/{model}.*. Studies (config.STUDIES): the rate-distortion
# sweeps, the ablation. Each study is collected into results/{study}/summary.csv, which also lists every
# method's own run as variant "default" (a variant whose parameters resolve to the method's own
# is not run again: its rows are the Table 2 job's).
#
# One job per (study, method, model) runs that method's variants one after the other in one
# isolated child, each point extracted then evaluated; a point that raises gets failure records
# with its reason and the others go on. Each distinct wireframe is evaluated once: a point whose
# wireframe equals the method's own run's or an earlier point's takes that evaluation (the
# dihedral thresholds 10-45° give the same edges on most CAD stand-ins). One job per point cost
# ~2 s of interpreter start-up and imports (numpy, scipy, trimesh, pymeshlab then) plus the mesh load
# per point: as much as the work of most points, and over the time budget of `make reproduce`.
# (variant_file, variant_groups, study_points: workflow/rules/common.smk)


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
            # the method's own run: a point with the same wireframe takes its evaluation
            default_wire=expand(rules.extract.output.wire, method=_method, allow_missing=True)[0],
            default_metrics=expand(rules.evaluate.output.metrics, method=_method, allow_missing=True)[0],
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
        # the longest jobs (a model's 4-5 points): before the pictures, which fill the cores
        # at the end
        priority: 2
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
