"""Thin entry point for every figure rule: the rule name picks the swfg.stages function.
Per-model figures are isolated (N.A. picture on failure); the aggregate bar chart is not."""
from swfg.runner import run_job

rule = snakemake.rule  # noqa: F821 — injected by Snakemake
run_job(rule, snakemake, isolate=rule != "figure_bars")  # noqa: F821
