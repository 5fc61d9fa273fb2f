# Extraction: one job per (method, model), through swfg.methods.run (the extraction call is
# timed inside the job: imports and I/O excluded). Methods with `patches: true` (SWFG) also write
# their per-face patch labels and the patch-count search curve; the files of one extraction are
# written as one set, tied by the wireframe JSON's hash.


rule extract:
    wildcard_constraints:
        method=alternation([m for m in DECLARED if m not in PATCH_METHODS]),
    input:
        mesh=rules.mesh.output.mesh,
        record_mesh=rules.mesh.output.record,
    output:
        wire="results/wireframes/{method}/{model}.wire.json",
        obj="results/wireframes/{method}/{model}.wire.obj",
        record="results/wireframes/{method}/{model}.record.json",
    params:
        job="extract",
        method=extract_params,
        memory_limit_mb=config.get("memory_limit_mb"),
    resources:
        runtime=runtime("extract"),
    priority: 3  # before the sweeps and figures that wait for it
    log:
        "results/logs/extract/{method}/{model}.log",
    benchmark:
        "results/benchmarks/extract/{method}/{model}.tsv"
    script:
        JOB_SCRIPT


use rule extract as extract_with_patches with:
    wildcard_constraints:
        method=alternation(PATCH_METHODS),
    output:
        **rules.extract.output,
        patches="results/wireframes/{method}/{model}.patches.npz",
