"""A memory guard: refuse, with a clear message, a mesh whose heavy stages would not fit.

The estimates are linear in the triangle count, fitted on measurements of this project
(peak RSS summed over the processes of one job, 2-core machine): extraction with the search
~1.1 GB and evaluation ~2.4 GB at 1M triangles, ~0.3-0.45 GB at 50k, plus the ~0.25 GB that the
imports hold. They are deliberately on the high side: the guard is for the 12-GB surprise on a
2M-triangle scan, not for tuning.
"""
from __future__ import annotations

#: (MB fixed, MB per triangle) of each stage
COST = {"extract": (300.0, 2.0e-3), "evaluate": (300.0, 2.6e-3)}


def available_mb() -> float:
    """MemAvailable of /proc/meminfo (MB); infinity where it cannot be read."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("inf")


def estimate_mb(n_faces: int, stage: str) -> float:
    """Estimated peak memory (MB) of ``stage`` ("extract" | "evaluate") on ``n_faces`` triangles."""
    fixed, per_face = COST[stage]
    return fixed + per_face * n_faces


def check(n_faces: int, stage: str, limit_mb: float | None = None, name: str = "mesh") -> float:
    """Raise MemoryError naming the estimate when ``stage`` would exceed ``limit_mb`` (default:
    the memory available now); returns the estimate."""
    est = estimate_mb(n_faces, stage)
    limit = available_mb() if limit_mb is None else float(limit_mb)
    if est > limit:
        raise MemoryError(f"{name}: {stage} of {n_faces} triangles needs about {est:.0f} MB, more than "
                          f"the {limit:.0f} MB {'available' if limit_mb is None else 'allowed'} "
                          f"(set --memory-limit / memory_limit_mb, or decimate the mesh)")
    return est
