"""``python -m swfg.harness JOB.json`` (the isolated child of a workflow job) or
``python -m swfg.harness failed [RESULTS]`` (the records of jobs that failed themselves)."""
import sys

from .isolation import child_main, failed_outputs

if len(sys.argv) >= 2 and sys.argv[1] == "failed":
    print("\n".join(failed_outputs(*sys.argv[2:3])))
    sys.exit(0)
sys.exit(child_main(sys.argv[1]))
