# Interactive 3D pages (`swfg view`): one self-contained HTML page per (method, model) with the
# mesh (patch colours for patch methods) and the wireframe, sharp curves red, others blue;
# rotatable in any browser, offline (plotly.js embedded, ~6 MB for a 50k-triangle mesh).
# VIEW_FILES lists every page (in `rule all` and linked from the report's views page).

VIEW_FILES = expand("results/views/{method}/{model}.html", method=METHODS, model=MODELS) + [
    "results/views/index.html"
]


rule view:
    input:
        mesh=rules.mesh.output.mesh,
        record_mesh=rules.mesh.output.record,
        wire=rules.extract.output.wire,
        record_extract=rules.extract.output.record,
        patches=lambda w: (
            expand(rules.extract_with_patches.output.patches, **w) if w.method in PATCH_METHODS else []
        ),
    output:
        html="results/views/{method}/{model}.html",
    params:
        job="view",
    log:
        "results/logs/views/{method}/{model}.log",
    script:
        JOB_SCRIPT


localrules:
    views_index,


rule views_index:
    input:
        pages=expand(rules.view.output.html, method=METHODS, model=MODELS),
    output:
        html="results/views/index.html",
    params:
        job="views_index",
        methods=METHODS,
        models=list(MODELS),
        labels=LABELS,
    log:
        "results/logs/views/index.log",
    script:
        JOB_SCRIPT
