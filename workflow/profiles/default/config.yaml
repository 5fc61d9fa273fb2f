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
# Snakemake's job-rate limiter (default 100 jobs / 1 s) re-runs its scheduling loop from a timer
# that every loop arms anew, so one more timer circulates per job event: near the end of `make
# reproduce` ~150 scheduling rounds a second, 120 CPU-s of Snakemake's own process in the run
# (py-spy: JobScheduler._schedule_reevalutation). 1000 jobs a second in windows of 2 s halve
# that (finished jobs still trigger scheduling at once). Not longer: the timers are threads that
# Snakemake waits for at exit (100 s windows: 37 CPU-s in the run, then up to 100 s of waiting
# after the last job; 10 s: 9 s more for a 30-job toy workflow).
max-jobs-per-timespan: "2000/2s"
