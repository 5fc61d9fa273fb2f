# Figures (PNG): the Fig. 6-style Hausdorff-vs-patches search curve and the Fig. 14-style panel
# (original, patches, wireframe, reconstruction) per model for patch methods (SWFG); one panel
# per model comparing all methods' wireframes; a bar chart of Table 2.


rule figure_search:
    wildcard_constraints:
        method=alternation(PATCH_METHODS),
    input:
        record_extract="results/wireframes/{method}/{model}.record.json",
    output:
        png=report(
            "results/figures/search/{method}/{model}.png",
            caption="../report/fig_search.rst",
            category="Figures",
            subcategory="Patch-count search (Fig. 6)",
            labels={"model": "{model}", "method": "{method}"},
        ),
    params:
        paper_n=lambda w: stages.paper_patches(w.model),
    log:
        "results/logs/figures/search/{method}/{model}.log",
    benchmark:
        "results/benchmarks/figures/search/{method}/{model}.tsv"
    script:
        "../scripts/figure.py"


rule figure_panel:
    wildcard_constraints:
        method=alternation(PATCH_METHODS),
    input:
        mesh="results/meshes/{model}.ply",
        record_mesh="results/meshes/{model}.record.json",
        patches="results/wireframes/{method}/{model}.patches.npz",
        wire="results/wireframes/{method}/{model}.wire.json",
        record_extract="results/wireframes/{method}/{model}.record.json",
        recon="results/recon/{method}/{model}.ply",
        metrics="results/metrics/{method}/{model}.json",
    output:
        png=report(
            "results/figures/panel/{method}/{model}.png",
            caption="../report/fig_panel.rst",
            category="Figures",
            subcategory="Original, patches, wireframe, reconstruction (Fig. 14)",
            labels={"model": "{model}", "method": "{method}"},
        ),
    params:
        label=lambda w: config["methods"][w.method].get("label", w.method),
    log:
        "results/logs/figures/panel/{method}/{model}.log",
    benchmark:
        "results/benchmarks/figures/panel/{method}/{model}.tsv"
    script:
        "../scripts/figure.py"


rule figure_methods:
    input:
        mesh="results/meshes/{model}.ply",
        record_mesh="results/meshes/{model}.record.json",
        wire=expand("results/wireframes/{method}/{{model}}.wire.json", method=METHODS),
        metrics=expand("results/metrics/{method}/{{model}}.json", method=METHODS),
    output:
        png=report(
            "results/figures/methods/{model}.png",
            caption="../report/fig_methods.rst",
            category="Figures",
            subcategory="Wireframes of all methods",
            labels={"model": "{model}"},
        ),
    params:
        methods=METHODS,
        labels=LABELS,
    log:
        "results/logs/figures/methods/{model}.log",
    benchmark:
        "results/benchmarks/figures/methods/{model}.tsv"
    script:
        "../scripts/figure.py"


localrules:
    figure_bars,


rule figure_bars:
    input:
        summary="results/metrics/summary.csv",
    output:
        png=report(
            "results/figures/table2_bars.png",
            caption="../report/fig_bars.rst",
            category="Figures",
            subcategory="Table 2 as bars",
        ),
    params:
        methods=METHODS,
        labels=LABELS,
    log:
        "results/logs/figures/table2_bars.log",
    benchmark:
        "results/benchmarks/figures/table2_bars.tsv"
    script:
        "../scripts/figure.py"
