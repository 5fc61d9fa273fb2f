# All per-(method, model) metrics records -> one long table that tables and figures read.


localrules:
    collect_metrics,


rule collect_metrics:
    input:
        metrics=expand("results/metrics/{method}/{model}.json", method=METHODS, model=MODELS),
        # same order: the extraction records (Table 3 holds their numbers even when the
        # evaluation failed)
        extract_records=expand(
            "results/wireframes/{method}/{model}.record.json", method=METHODS, model=MODELS
        ),
    output:
        summary="results/metrics/summary.csv",
    log:
        "results/logs/collect_metrics.log",
    benchmark:
        "results/benchmarks/collect_metrics.tsv"
    script:
        "../scripts/collect.py"
