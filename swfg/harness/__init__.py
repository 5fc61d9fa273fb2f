"""The workflow's side of the library: parse-time configuration (:mod:`.config`), the status
records every job writes and the tables read (:mod:`.records`), the table of jobs
(:mod:`.jobs`) and the failure-isolating child process each job runs in (:mod:`.isolation`).

The chain of one job: a rule (``workflow/rules/*.smk``) → ``workflow/scripts/job.py`` →
:func:`swfg.harness.isolation.run_job` with the job's name from the rule's ``params.job`` → the
entry of :data:`swfg.harness.jobs.JOBS` → a library call.
"""
