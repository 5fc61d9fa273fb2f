# Rate-distortion (issue #13): per model, Hausdorff / RMS / sharp F1 against total wireframe
# length along each method's sweep (results/figures/ratedistortion/{model}.png), and the
# budget-matched Table 2 (results/tables/table2_budget.*): every method's H and RMS at one
# common wireframe length per model, interpolated on its own sweep. Present when the config's
# sweeps are enabled and some method declares one.

SWEEP_FILES = []
if "sweeps" in VARIANTS:
    SWEEP_FILES = expand("results/tables/table2_budget.{fmt}", fmt=TABLE_FORMATS)
    if config["figures"]["enabled"]:
        SWEEP_FILES += expand("results/figures/ratedistortion/{model}.png", model=MODELS)


rule figure_ratedistortion:
    input:
        record_mesh=rules.mesh.output.record,
        # one model's points only, so `snakemake results/figures/ratedistortion/gear.png`
        # runs gear's sweep and nothing else
        metrics=lambda w: [p["metrics"] for p in study_points("sweeps", [w.model])],
        extract_records=lambda w: [p["record"] for p in study_points("sweeps", [w.model])],
    output:
        png=report(
            "results/figures/ratedistortion/{model}.png",
            caption="../report/fig_ratedistortion.rst",
            category="Figures",
            subcategory="Rate-distortion: error vs wireframe length",
            labels={"model": "{model}"},
        ),
    params:
        job="figure_ratedistortion",
        point_keys=lambda w: point_keys(study_points("sweeps", [w.model])),
        methods=METHODS,
        labels=LABELS,
        taus=SETTINGS["metrics"]["gt_taus"],
    log:
        "results/logs/figures/ratedistortion/{model}.log",
    script:
        JOB_SCRIPT


localrules:
    table_budget,


rule table_budget:
    input:
        summary=expand(rules.variant_collect.output.summary, study="sweeps")[0],
    output:
        **{
            f"table2_budget_{fmt}": (
                report(
                    f"results/tables/table2_budget.{fmt}",
                    caption="../report/table2_budget.rst",
                    category="Tables",
                    labels={"table": "table2_budget"},
                )
                if fmt == "html"
                else f"results/tables/table2_budget.{fmt}"
            )
            for fmt in TABLE_FORMATS
        },
    params:
        job="study_table",
        table="table2_budget",
        methods=METHODS,
        labels=LABELS,
        meshsets=config["meshsets"],
        models=list(MODELS),
    log:
        "results/logs/tables_budget.log",
    script:
        JOB_SCRIPT
