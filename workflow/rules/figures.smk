# Figures (PNG) and 3D pages (HTML). Per model, one job draws everything that reads only that
# model's Table 2 runs: the wireframes of all methods side by side, and for each method its
# interactive 3D page (`swfg view`) and, for patch methods (SWFG), the Fig. 6-style
# patch-count search curve and the Fig. 14-style panel (original, patches, wireframe,
# reconstruction). One job, not one per picture: a picture is 0.2-1.2 s of drawing, less than a
# job's start-up (script wrapper, child interpreter, imports, mesh reading). Each picture is failure-isolated inside the
# job (swfg.harness.jobs.batch): a failed one is an N.A. placeholder and the others are drawn.
# Also: a bar chart of Table 2.


MODEL_FIGURE_INPUTS, MODEL_FIGURE_OUTPUTS, MODEL_FIGURE_PARTS = model_figure_files()


rule model_figures:
    input:
        **MODEL_FIGURE_INPUTS,
    output:
        **MODEL_FIGURE_OUTPUTS,
    params:
        job="batch",
        # the search figure marks the paper's Table 1 count for the model, where it has one
        parts=lambda w: [p | {"params": {"paper_n": cfg.paper_patches(w.model, MODELS[w.model])}}
                         if p["job"] == "figure_search" else p for p in MODEL_FIGURE_PARTS],
        timeout_s=len(MODEL_FIGURE_PARTS) * config["timeouts"]["figures"],
    log:
        "results/logs/figures/{model}.log",
    benchmark:
        "results/benchmarks/figures/{model}.tsv"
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
