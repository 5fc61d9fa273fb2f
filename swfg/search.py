"""The patch-count search of SWFG (paper §3.3.1, Fig. 6): loop, objective and stop rule.

For n = n0, n0+step, … ≤ n_max the caller's ``build(n, warm_start)`` makes the whole SWFG result
for n VSA proxies (patches, Alg. 1, features, merged wireframe: a :class:`Candidate`), warm-started
from the previous n's VSA partition; the objective scores it — Fig. 6's Hausdorff distance between
the mesh and the surface reconstructed from that wireframe, or the L2,1 energy — and the stop rule
decides when the curve is stable. The chosen candidate comes back with its wireframe already built.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .params import check, is_number

OBJECTIVES = ("hausdorff", "energy")


@dataclass
class SearchParams:
    """The search over the VSA proxy count n (Fig. 6 steps by 3 on Raised; the other values are ours).

    n0, step, n_max : the search tries n = n0, n0+step, ... ≤ n_max
    tol, patience : stop once the objective's relative change stays below ``tol`` for ``patience``
        steps; the first n of that stable run is kept. The defaults (3 %, 3 steps) ride out the
        few-percent sampling noise of the Hausdorff and an early plateau while the first proxies
        land on flat faces (a rounded cube: 0.067 for 10–16 proxies, then down to 0.039 at 31
        proxies, where it settles)
    objective : "hausdorff" (Fig. 6: Hausdorff distance of the reconstruction from each
        candidate's wireframe) or "energy" (the L2,1 energy of its patches; much faster)
    samples_per_face : surface samples per face for the objective's Hausdorff (modest: the
        search compares candidates; the reported metrics use ≥ 10)
    """

    n0: int = 10
    step: int = 3
    n_max: int = 120
    tol: float = 0.03
    patience: int = 3
    objective: str = "hausdorff"
    samples_per_face: float = 4.0

    def __post_init__(self):
        for name in ("n0", "step", "n_max", "patience"):
            check(getattr(self, name) >= 1, "search", name, getattr(self, name), ">= 1")
        check(self.objective in OBJECTIVES, "search", "objective", self.objective, f"one of {OBJECTIVES}")
        check(is_number(self.tol) and self.tol >= 0, "search", "tol", self.tol, "a number >= 0")
        check(is_number(self.samples_per_face) and self.samples_per_face > 0, "search",
              "samples_per_face", self.samples_per_face, "a number > 0")


@dataclass
class Candidate:
    """SWFG's result for one proxy count.

    n : VSA proxies asked for
    raw : (m,) int64 VSA labels (the next n's warm start)
    labels : (m,) int64 final patch labels (post-processed and smoothed by Alg. 1)
    curves : list of swfg.wireframe.Curve, sharp flags set
    stats : counts of the feature and merge steps
    stages : wall time of each stage that built it, ``{name_s: seconds}``
    """

    n: int
    raw: np.ndarray
    labels: np.ndarray
    curves: list
    stats: dict
    stages: dict = field(default_factory=dict)


def stop_index(values, tol: float, patience: int) -> int | None:
    """The stop rule: once the last ``patience`` relative changes of ``values`` are all below
    ``tol``, the index of the first value of that stable run; None while it is not stable.

    ``values`` may hold inf (N.A. reconstructions); a change from or to inf is never stable.
    """
    v = np.asarray(values, dtype=np.float64)
    if len(v) <= patience:
        return None
    a, b = v[-patience - 1:-1], v[-patience:]
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.abs(b - a) / np.maximum(np.abs(a), 1e-300)
    return len(v) - 1 - patience if np.all(rel < tol) else None


def grid(params: SearchParams, n_components: int, m: int) -> range:
    """The proxy counts tried: n0, n0+step, ... ≤ n_max proxies *beyond* the one every mesh
    component needs (so a single-component mesh tries exactly n0, n0+step, ...; a mesh of 100
    separate parts starts at 100 + n0 - 1), never above the face count ``m`` (a tiny mesh still
    gets one n)."""
    extra = n_components - 1
    n_max = min(params.n_max + extra, m)
    return range(min(params.n0 + extra, n_max), n_max + 1, params.step)


def search(build, objective, params: SearchParams, ns, say=None):
    """Fig. 6: build and score a candidate for each n of ``ns`` until the stop rule holds.

    Parameters
    ----------
    build : callable ``build(n, warm_start) -> Candidate`` (``warm_start``: the previous raw labels
        or None)
    objective : callable ``objective(candidate) -> float`` (lower is better; inf for N.A.)
    params : SearchParams
    ns : the proxy counts, in order (:func:`grid`)
    say : optional ``say(message)`` after every n

    Returns
    -------
    chosen : Candidate — the first n of the stable run, or the last n tried when none was stable
    curve : list of (n, value) for every n tried
    spent : ``{stage: seconds}`` summed over the stages of every candidate built
    """
    curve, kept, spent = [], [], {}
    raw, pick = None, None
    for n in ns:
        cand = build(n, raw)
        raw = cand.raw
        for k, t in cand.stages.items():
            spent[k] = spent.get(k, 0.0) + t
        value = float(objective(cand))
        curve.append((n, value))
        kept.append(cand)
        if say:
            say(f"search: n = {n}: {len(cand.curves)} curves, "
                f"{params.objective} {value:.5g}" if np.isfinite(value) else f"search: n = {n}: N.A.")
        pick = stop_index([v for _, v in curve], params.tol, params.patience)
        if pick is not None:
            break
        # only the last `patience` candidates can still start a stable run
        kept = kept[-params.patience:]
    if not curve:
        raise ValueError("nothing to search: no proxy count in range")
    chosen = kept[-1 - params.patience] if pick is not None else kept[-1]
    return chosen, curve, spent


def hausdorff_objective(V, F, topo, *, ratio_threshold: float, samples_per_face: float, seed: int):
    """Fig. 6's objective: the Hausdorff distance between the mesh and the surface reconstructed
    from a candidate's wireframe (same reconstruction rule as the evaluation), inf when N.A."""
    from .metrics import surface_distance
    from .reconstruct import reconstruct
    from .wireframe import Wireframe

    def objective(cand: Candidate) -> float:
        rec = reconstruct(V, F, Wireframe(curves=cand.curves), method="auto",
                          sharp_ratio_threshold=ratio_threshold, topo=topo)
        if rec.status != "ok":
            return float("inf")
        return surface_distance(rec.V, rec.F, V, F, samples_per_face=samples_per_face, seed=seed)["hausdorff"]

    return objective


def energy_objective(topo):
    """The L2,1 energy of a candidate's patches (the raw VSA energy would not do: it keeps falling
    by ~2 step/n per step, so it never looks stable before n_max)."""
    from .vsa import energy

    return lambda cand: energy(topo, cand.labels)
