"""Thin entry point: the evaluate stage (swfg.stages.evaluate) under the failure-isolating runner."""
from swfg.runner import run_job

run_job("evaluate", snakemake)  # noqa: F821 — injected by Snakemake's script: directive
