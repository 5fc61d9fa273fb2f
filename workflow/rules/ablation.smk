# The ablation of SWFG's steps (issue #16): SWFG with one step switched off at a time
# (swfg.harness.config.ABLATION_STEPS), run and evaluated by workflow/rules/variants.smk as the
# study "ablation" over the config's `ablation.models`, beside the full method and the compared
# methods; results/tables/ablation.* and results/figures/ablation.png. `snakemake ablation`
# builds them (`make ablation`); `ablation: {enabled: true}` adds them to the default target.

ABLATION_FILES = []
if "ablation" in VARIANTS:
    ABLATION_FILES = expand("results/tables/ablation.{fmt}", fmt=TABLE_FORMATS)
    if config["figures"]["enabled"]:
        ABLATION_FILES.append("results/figures/ablation.png")

    # what the table and the figure show: rows (full method, each variant, compared methods),
    # the models, the ground-truth thresholds
    ABLATION_PARAMS = {
        "rows": cfg.ablation_rows(config, list(MODELS)),
        "models": STUDY_MODELS["ablation"],
        "taus": SETTINGS["metrics"]["gt_taus"],
        "meshsets": config["meshsets"],
    }

    localrules:
        table_ablation,
        figure_ablation,

    rule table_ablation:
        input:
            summary=expand(rules.variant_collect.output.summary, study="ablation")[0],
        output:
            **table_outputs(names=["ablation"]),
        params:
            job="study_table",
            table="ablation",
            **ABLATION_PARAMS,
        log:
            "results/logs/tables_ablation.log",
        script:
            JOB_SCRIPT

    use rule table_ablation as figure_ablation with:
        output:
            png=report(
                "results/figures/ablation.png",
                caption="../report/fig_ablation.rst",
                category="Figures",
                subcategory="Ablation of SWFG's steps",
            ),
        params:
            job="figure_ablation",
            **ABLATION_PARAMS,
        log:
            "results/logs/figures/ablation.log",


rule ablation:
    input:
        ABLATION_FILES,
