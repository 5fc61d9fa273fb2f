# Cluster profile. Use with the slurm executor plugin (pip install -e ".[slurm]", i.e.
# snakemake-executor-plugin-slurm) and name the executor on the command line:
#   snakemake --executor slurm --profile workflow/profiles/slurm
# The executor is not set here so that a dry run (`-n`) resolves on a machine without the
# plugin. Every per-model job (mesh, extract, evaluate, figures) is one sbatch job; the
# aggregates (metrics collection, tables, bar chart) are localrules and run on the submit host.
# Tested on a one-node SLURM 22.05 (tests/test_slurm.py, `make test-slurm`).
jobs: 50                 # jobs queued in SLURM at once
keep-going: true
rerun-incomplete: true
printshellcmds: false
latency-wait: 60         # shared file systems can show a job's outputs late
retries: 0               # a failing model is already a `status: failed` record, not a job error
default-resources:
  # --- set these for your cluster (or pass --slurm-no-account where there are no accounts):
  # slurm_partition: "your-partition"
  # slurm_account: "your-account"
  # Peak RSS measured at 50k triangles, the job's Snakemake process (~200 MB) included:
  # mesh ~0.45 GB, SWFG extraction with the patch-count search ~0.6 GB, evaluation ~0.5 GB,
  # figures/views ~0.4 GB. 2 GB leaves room for meshes up to a few 100k triangles.
  mem_mb: 2000
  # minutes; mesh/extract/evaluate set their own from config `timeouts:` (timeout + 1 min, so the
  # job's own timeout fires first and the model is recorded as failed instead of killed)
  runtime: 30
set-resources:
  extract_with_patches:  # SWFG: VSA + patch-count search, the largest job
    mem_mb: 3000
# CPUs: a job gets its rule's `threads` as --cpus-per-task (evaluate: 2, the two Hausdorff
# directions in parallel; all others 1).
