# All per-(method, model) metrics records -> one long table that tables and figures read.


localrules:
    collect_metrics,


rule collect_metrics:
    input:
        metrics=expand(rules.evaluate.output.metrics, method=METHODS, model=MODELS),
        # same order: the extraction records (Table 3 holds their numbers even when the
        # evaluation failed)
        extract_records=expand(rules.extract.output.record, method=METHODS, model=MODELS),
    output:
        summary="results/metrics/summary.csv",
    params:
        job="collect",
    log:
        "results/logs/collect_metrics.log",
    script:
        JOB_SCRIPT
