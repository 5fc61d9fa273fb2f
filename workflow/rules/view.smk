# Interactive 3D pages (`swfg view`): one self-contained HTML page per (method, model) with the
# mesh (patch colours for patch methods) and the wireframe, sharp curves red, others blue;
# rotatable in any browser, offline (plotly.js embedded, ~6 MB for a 50k-triangle mesh). The
# pages are drawn by :rule:`model_figures` (figures.smk), with the model's pictures; VIEW_FILES
# lists every page and the index of them (in `rule all`, linked from the report).

VIEW_FILES = expand(VIEW_PAGE, method=METHODS, model=MODELS) + ["results/views/index.html"]


localrules:
    views_index,


rule views_index:
    input:
        pages=expand(VIEW_PAGE, method=METHODS, model=MODELS),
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
