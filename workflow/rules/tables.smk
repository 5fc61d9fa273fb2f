# Tables (paper Tables 1-3, sharp-segment ratio, ground-truth P/R/F1, the paper's own numbers,
# job status) as CSV + Markdown + LaTeX + HTML; the HTML goes into the report.


localrules:
    tables,


rule tables:
    input:
        summary="results/metrics/summary.csv",
    output:
        **table_outputs(),
    params:
        methods=METHODS,
        patch_methods=PATCH_METHODS,
        taus=config["metrics"]["gt_taus"],
        sharp_ratio_threshold=config["reconstruction"]["sharp_ratio_threshold"],
        labels=LABELS,
        meshsets=config["meshsets"],
        models=list(MODELS),
    log:
        "results/logs/tables.log",
    benchmark:
        "results/benchmarks/tables.tsv"
    script:
        "../scripts/tables.py"
