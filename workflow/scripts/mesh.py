"""Thin entry point: the mesh stage (swfg.stages.mesh) under the failure-isolating runner."""
from swfg.runner import run_job

run_job("mesh", snakemake)  # noqa: F821 — injected by Snakemake's script: directive
