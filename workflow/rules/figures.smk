# Figures (PNG): the Fig. 6-style Hausdorff-vs-patches search curve and the Fig. 14-style panel
# (original, patches, wireframe, reconstruction) per model for patch methods (SWFG); one panel
# per model comparing all methods' wireframes; a bar chart of Table 2.


rule figure_search:
    wildcard_constraints:
        method=alternation(PATCH_METHODS),
    input:
        record_extract=rules.extract_with_patches.output.record,
    output:
        png=report(
            "results/figures/search/{method}/{model}.png",
            caption="../report/fig_search.rst",
            category="Figures",
            subcategory="Patch-count search (Fig. 6)",
            labels={"model": "{model}", "method": "{method}"},
        ),
    params:
        job="figure_search",
        paper_n=lambda w: cfg.paper_patches(w.model, MODELS[w.model]),
    log:
        "results/logs/figures/search/{method}/{model}.log",
    script:
        JOB_SCRIPT


rule figure_panel:
    wildcard_constraints:
        method=alternation(PATCH_METHODS),
    input:
        mesh=rules.mesh.output.mesh,
        record_mesh=rules.mesh.output.record,
        patches=rules.extract_with_patches.output.patches,
        wire=rules.extract_with_patches.output.wire,
        record_extract=rules.extract_with_patches.output.record,
        recon=rules.evaluate.output.recon,
        metrics=rules.evaluate.output.metrics,
    output:
        png=report(
            "results/figures/panel/{method}/{model}.png",
            caption="../report/fig_panel.rst",
            category="Figures",
            subcategory="Original, patches, wireframe, reconstruction (Fig. 14)",
            labels={"model": "{model}", "method": "{method}"},
        ),
    params:
        job="figure_panel",
        label=lambda w: LABELS[w.method],
    log:
        "results/logs/figures/panel/{method}/{model}.log",
    script:
        JOB_SCRIPT


rule figure_methods:
    input:
        mesh=rules.mesh.output.mesh,
        record_mesh=rules.mesh.output.record,
        wire=expand(rules.extract.output.wire, method=METHODS, allow_missing=True),
        metrics=expand(rules.evaluate.output.metrics, method=METHODS, allow_missing=True),
    output:
        png=report(
            "results/figures/methods/{model}.png",
            caption="../report/fig_methods.rst",
            category="Figures",
            subcategory="Wireframes of all methods",
            labels={"model": "{model}"},
        ),
    params:
        job="figure_methods",
        methods=METHODS,
        labels=LABELS,
    log:
        "results/logs/figures/methods/{model}.log",
    script:
        JOB_SCRIPT


localrules:
    figure_bars,


rule figure_bars:
    input:
        summary=rules.collect_metrics.output.summary,
    output:
        png=report(
            "results/figures/table2_bars.png",
            caption="../report/fig_bars.rst",
            category="Figures",
            subcategory="Table 2 as bars",
        ),
    params:
        job="figure_bars",
        methods=METHODS,
        labels=LABELS,
    log:
        "results/logs/figures/table2_bars.log",
    script:
        JOB_SCRIPT
