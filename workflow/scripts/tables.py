"""Thin entry point: the tables (swfg.stages.tables -> swfg.tables.write_all)."""
from swfg.runner import run_job

run_job("tables", snakemake, isolate=False)  # noqa: F821 — injected by Snakemake
