# Extraction: one job per (method, model). Methods with `patches: true` (SWFG) also write their
# per-face patch labels and the patch-count search curve. Timing is measured inside the job
# (swfg.metrics.measure: the extraction call only, imports and I/O excluded).


rule extract_with_patches:
    wildcard_constraints:
        method=alternation(PATCH_METHODS),
    input:
        mesh="results/meshes/{model}.ply",
        record_mesh="results/meshes/{model}.record.json",
    output:
        wire="results/wireframes/{method}/{model}.wire.json",
        obj="results/wireframes/{method}/{model}.wire.obj",
        patches="results/wireframes/{method}/{model}.patches.npz",
        record="results/wireframes/{method}/{model}.record.json",
    params:
        method=extract_params,
    resources:
        runtime=int(config["timeouts"]["extract"] // 60 + 1),
    log:
        "results/logs/extract/{method}/{model}.log",
    benchmark:
        "results/benchmarks/extract/{method}/{model}.tsv"
    script:
        "../scripts/extract.py"


rule extract:
    wildcard_constraints:
        method=alternation([m for m in METHODS if m not in PATCH_METHODS]),
    input:
        mesh="results/meshes/{model}.ply",
        record_mesh="results/meshes/{model}.record.json",
    output:
        wire="results/wireframes/{method}/{model}.wire.json",
        obj="results/wireframes/{method}/{model}.wire.obj",
        record="results/wireframes/{method}/{model}.record.json",
    params:
        method=extract_params,
    resources:
        runtime=int(config["timeouts"]["extract"] // 60 + 1),
    log:
        "results/logs/extract/{method}/{model}.log",
    benchmark:
        "results/benchmarks/extract/{method}/{model}.tsv"
    script:
        "../scripts/extract.py"
