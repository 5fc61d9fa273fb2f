# `snakemake --profile workflow/profiles/default` (what `make reproduce` uses).
# A failing model is recorded as failed by swfg.harness and does not stop the run; keep-going
# covers anything else so the other models still finish.
cores: all
keep-going: true
rerun-incomplete: true
printshellcmds: false
show-failed-logs: true
latency-wait: 5
# the greedy scheduler: Snakemake's default (ilp) solves an integer program with CBC at every
# scheduling round, which on `make reproduce` (~200 jobs) kept Snakemake's own process at a third
# of a core (py-spy: PuLP/CBC and its job selection) for two cores' worth of work
scheduler: greedy
