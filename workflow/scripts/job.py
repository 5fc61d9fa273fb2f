"""Thin entry point of every rule: the job named by the rule's ``params.job``
(swfg.harness.jobs.JOBS) under swfg.harness.isolation."""
from swfg.harness.isolation import run_job

run_job(snakemake.params.job, snakemake)  # noqa: F821 — injected by Snakemake's script: directive
