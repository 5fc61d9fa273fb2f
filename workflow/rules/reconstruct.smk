# Reconstruction + metrics, one job per (method, model): a surface is rebuilt from the
# wireframe (cycles or smooth, chosen by the sharp-segment ratio unless configured) and compared
# with the original mesh (Hausdorff, RMS, ground-truth curve precision/recall).


rule evaluate:
    input:
        mesh="results/meshes/{model}.ply",
        gt="results/meshes/{model}.gt.json",
        record_mesh="results/meshes/{model}.record.json",
        wire="results/wireframes/{method}/{model}.wire.json",
        record_extract="results/wireframes/{method}/{model}.record.json",
    output:
        metrics="results/metrics/{method}/{model}.json",
        recon="results/recon/{method}/{model}.ply",
    params:
        evaluate=stages.evaluate_params(config),
    threads: 2  # the two Hausdorff directions are measured in parallel
    resources:
        runtime=int(config["timeouts"]["evaluate"] // 60 + 1),
    log:
        "results/logs/evaluate/{method}/{model}.log",
    benchmark:
        "results/benchmarks/evaluate/{method}/{model}.tsv"
    script:
        "../scripts/evaluate.py"
