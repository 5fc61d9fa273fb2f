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
    threads: 2  # the two Hausdorff directions are measured in parallel
    resources:
        runtime=runtime("evaluate"),
    log:
        "results/logs/evaluate/{method}/{model}.log",
    benchmark:
        "results/benchmarks/evaluate/{method}/{model}.tsv"
    script:
        JOB_SCRIPT
