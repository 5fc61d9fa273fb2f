"""``make bench``: run every ``bench/bench_*.py`` module's ``run()`` and write its measurements to
``results/bench/<topic>.json`` (atomically), plus a summary table on stdout.

``python -m bench.run [topic ...]`` runs only the named topics.
"""
from __future__ import annotations

import importlib
import platform
import sys
import time
from pathlib import Path

from swfg.io import write_json

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"


def main(argv=None) -> int:
    topics = sorted(p.stem[len("bench_"):] for p in (ROOT / "bench").glob("bench_*.py"))
    wanted = list(argv if argv is not None else sys.argv[1:]) or topics
    failed = []
    for topic in wanted:
        if topic not in topics:
            print(f"unknown benchmark {topic!r}; have {topics}", file=sys.stderr)
            return 2
        t0 = time.perf_counter()
        try:
            result = importlib.import_module(f"bench.bench_{topic}").run()
        except Exception as exc:  # one broken benchmark must not hide the others
            failed.append(topic)
            result = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}"}
        result.setdefault("status", "ok")
        result["machine"] = {"python": platform.python_version(), "platform": platform.platform(),
                             "processor": platform.processor()}
        result["bench_wall_s"] = round(time.perf_counter() - t0, 3)
        write_json(OUT / f"{topic}.json", result)
        checks = result.get("checks", {})
        verdict = "ok" if result["status"] == "ok" and all(checks.values()) else "FAIL"
        print(f"{topic:14s} {verdict:4s} {result['bench_wall_s']:7.1f}s  "
              + "  ".join(f"{k}={'pass' if v else 'FAIL'}" for k, v in checks.items()))
    if failed:
        print(f"benchmarks that raised: {failed}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
