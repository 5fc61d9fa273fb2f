# `snakemake --profile workflow/profiles/default` (what `make reproduce` uses).
# A failing model is recorded as failed by swfg.runner and does not stop the run; keep-going
# covers anything else so the other models still finish.
cores: all
keep-going: true
rerun-incomplete: true
printshellcmds: false
show-failed-logs: true
latency-wait: 5
