# Cluster profile. Use with the slurm executor plugin (pip install
# snakemake-executor-plugin-slurm) and name the executor on the command line:
#   snakemake --executor slurm --profile workflow/profiles/slurm
# The executor is not set here so that a dry run (`-n`) resolves on a machine without the
# plugin. Aggregate rules (tables, bar chart, metrics collection) are localrules.
jobs: 50
keep-going: true
rerun-incomplete: true
printshellcmds: false
latency-wait: 60
retries: 0
default-resources:
  mem_mb: 4000
  runtime: 30
  # slurm_partition: "your-partition"
  # slurm_account: "your-account"
set-resources:
  extract_with_patches:
    mem_mb: 4000
