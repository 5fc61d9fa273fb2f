"""Thin entry point: all metrics records -> results/metrics/summary.csv (swfg.stages.collect)."""
from swfg.runner import run_job

run_job("collect", snakemake, isolate=False)  # noqa: F821 — injected by Snakemake
