"""Thin entry point: the extract stage (swfg.stages.extract) under the failure-isolating runner."""
from swfg.runner import run_job

run_job("extract", snakemake)  # noqa: F821 — injected by Snakemake's script: directive
