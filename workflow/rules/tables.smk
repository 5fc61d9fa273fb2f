# Tables (paper Tables 1-3, sharp-segment ratio, ground-truth P/R/F1, the paper's own numbers,
# job status) as CSV + Markdown + LaTeX + HTML; the HTML goes into the report.


localrules:
    tables,


rule tables:
    input:
        summary=rules.collect_metrics.output.summary,
    output:
        **table_outputs(),
    params:
        job="tables",
        methods=METHODS,
        patch_methods=TABLE2_PATCH_METHODS,
        taus=SETTINGS["metrics"]["gt_taus"],
        sharp_ratio_threshold=SETTINGS["reconstruction"]["sharp_ratio_threshold"],
        labels=LABELS,
        meshsets=config["meshsets"],
        models=list(MODELS),
        standins=[m for m, spec in MODELS.items() if spec.get("set") == "standins"],
    log:
        "results/logs/tables.log",
    script:
        JOB_SCRIPT
