# Interactive 3D pages (`swfg view`): one self-contained HTML page per (method, model) with the
# mesh (patch colours for patch methods) and the wireframe, sharp curves red, others blue;
# rotatable in any browser, offline (plotly.js embedded, ~6 MB for a 50k-triangle mesh).
# Include after common.smk; VIEW_FILES lists every page (e.g. for `rule all`).

VIEW_FILES = expand("results/views/{method}/{model}.html", method=METHODS, model=MODELS)


rule view:
    input:
        mesh="results/meshes/{model}.ply",
        record_mesh="results/meshes/{model}.record.json",
        wire="results/wireframes/{method}/{model}.wire.json",
        record_extract="results/wireframes/{method}/{model}.record.json",
        patches=lambda w: (
            [f"results/wireframes/{w.method}/{w.model}.patches.npz"]
            if w.method in PATCH_METHODS
            else []
        ),
    output:
        html="results/views/{method}/{model}.html",
    log:
        "results/logs/views/{method}/{model}.log",
    benchmark:
        "results/benchmarks/views/{method}/{model}.tsv"
    script:
        "../scripts/view.py"
