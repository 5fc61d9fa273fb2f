# Mesh job: build (stand-ins, CAD) or load (mesh files), validate, normalise (bbox diagonal 1),
# ground truth from the B-rep when the source is CAD, and a preview picture.


rule mesh:
    input:
        source=lambda w: cfg.source_inputs(MODELS[w.model]),
    output:
        mesh="results/meshes/{model}.ply",
        gt="results/meshes/{model}.gt.json",
        preview=report(
            "results/meshes/{model}.png",
            caption="../report/mesh.rst",
            category="Meshes",
            labels={"model": "{model}"},
        ),
        record="results/meshes/{model}.record.json",
    params:
        job="mesh",
        spec=lambda w: MODELS[w.model],
    resources:
        runtime=runtime("mesh"),
    log:
        "results/logs/mesh/{model}.log",
    benchmark:
        "results/benchmarks/mesh/{model}.tsv"
    script:
        JOB_SCRIPT
