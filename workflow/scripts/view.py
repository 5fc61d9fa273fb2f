"""Thin entry point: the 3D page stage (swfg.view.stage) under the failure-isolating runner."""
from swfg.runner import run_job

run_job("swfg.view:stage", snakemake)  # noqa: F821 — injected by Snakemake's script: directive
