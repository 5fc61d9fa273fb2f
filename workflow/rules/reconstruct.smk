# Reconstruction + metrics, one job per (method, model): a surface is rebuilt from the
# wireframe (cycles or smooth, chosen by the sharp-segment ratio unless configured) and compared
# with the original mesh (Hausdorff, RMS, ground-truth curve precision/recall).


rule evaluate:
    input:
        mesh=rules.mesh.output.mesh,
        gt=rules.mesh.output.gt,
        record_mesh=rules.mesh.output.record,
        wire=rules.extract.output.wire,
        obj=rules.extract.output.obj,
        record_extract=rules.extract.output.record,
    output:
        metrics="results/metrics/{method}/{model}.json",
        recon="results/recon/{method}/{model}.ply",
    params:
        job="evaluate",
        evaluate=cfg.evaluate_params(config),
        memory_limit_mb=config.get("memory_limit_mb"),
    # one Hausdorff direction after the other: a run has many jobs to fill the cores, and two
    # threads held both cores through the single-threaded load and reconstruction and the
    # shorter direction's wait. Rerunning one model, `--set-threads evaluate=2` measures the
    # directions in parallel (same numbers, tested).
    threads: 1
    # the Table 2 runs first: they unlock the sweeps (which reuse their evaluations)
    priority: 3
    resources:
        runtime=runtime("evaluate"),
    log:
        "results/logs/evaluate/{method}/{model}.log",
    benchmark:
        "results/benchmarks/evaluate/{method}/{model}.tsv"
    script:
        JOB_SCRIPT
