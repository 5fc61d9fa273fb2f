"""Rate-distortion: the lower envelope and the budget read-off on hand-made sweeps with known
answers (N.A. outside the swept range), the budget rule, the budget-matched table, and the
monotonicity that makes Table 2 reward density (measured on nested wireframes)."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from swfg import ratedistortion as rd

# lengths 1, 2, 4, 8 with errors 0.08, 0.04, 0.05, 0.01: the point at 4 is beaten by the shorter
# one at 2, so the envelope is (1, .08), (2, .04), (8, .01); between 2 and 8 the log-log line has
# slope log(.01/.04) / log(8/2) = -1, so H(4) = .04 * (4/2)^-1 = .02 (not the measured .05)
L = [4.0, 1.0, 8.0, 2.0]
H = [0.05, 0.08, 0.01, 0.04]


def test_lower_envelope_drops_beaten_points():
    El, Eh = rd.lower_envelope(L, H)
    assert El.tolist() == [1.0, 2.0, 8.0] and Eh.tolist() == [0.08, 0.04, 0.01]


def test_lower_envelope_ignores_missing_and_non_positive_points():
    El, Eh = rd.lower_envelope([1, 2, np.nan, 3, 0, 4], [0.1, None, 0.05, 0.02, 0.001, -1])
    assert El.tolist() == [1.0, 3.0] and Eh.tolist() == [0.1, 0.02]


def test_exact_reconstruction_is_kept_at_the_floor():
    El, Eh = rd.lower_envelope([1, 2], [0.1, 0.0])
    assert El.tolist() == [1.0, 2.0] and Eh.tolist() == [0.1, rd.FLOOR]
    assert rd.at_budget([1, 2], [0.1, 0.0], 2.0) == rd.FLOOR


@pytest.mark.parametrize("budget, expect", [
    (4.0, 0.02),                           # log-log interpolation, the known answer
    (1.0, 0.08), (2.0, 0.04), (8.0, 0.01),  # at sweep points: the points themselves
    (math.sqrt(2), math.sqrt(0.08 * 0.04)),  # geometric midpoint in log-log
])
def test_at_budget_known_answers(budget, expect):
    assert rd.at_budget(L, H, budget) == pytest.approx(expect, rel=1e-12)


@pytest.mark.parametrize("budget", [0.5, 0.999, 8.001, 100.0, 0.0, -1.0, None, float("nan")])
def test_at_budget_outside_the_swept_range_is_na(budget):
    assert rd.at_budget(L, H, budget) is None


def test_at_budget_flat_after_the_last_envelope_point():
    # the longest point (4, .05) is worse than (2, .04): up to length 4 the best is .04
    assert rd.at_budget([1, 2, 4], [0.08, 0.04, 0.05], 3.0) == pytest.approx(0.04)
    assert rd.at_budget([1, 2, 4], [0.08, 0.04, 0.05], 4.0) == pytest.approx(0.04)
    assert rd.at_budget([1, 2, 4], [0.08, 0.04, 0.05], 4.5) is None


def test_at_budget_without_points_is_na():
    assert rd.at_budget([], [], 1.0) is None
    assert rd.at_budget([1.0], [None], 1.0) is None


def test_budget_rule():
    assert rd.target(12.0, [3, 4, 5]) == (12.0, "sharp B-rep length")
    assert rd.target(0.0, [3, 5, 4]) == (4.0, "median default length")  # no sharp curves
    assert rd.target(None, [3, None, 5]) == (4.0, "median default length")
    assert rd.target(None, []) == (None, "none")
    # inside every sweep's range: unchanged
    assert rd.budget(12.0, [], [(5, 20), (10, 30)]) == (12.0, 12.0, "sharp B-rep length")
    # above a sweep's longest point: moved down to the common range's end
    b, goal, rule = rd.budget(26.3, [], [(22, 31), (21, 25.7), (12.7, 25.1)])
    assert (b, goal) == (25.1, 26.3) and rule.endswith("moved to the nearest length 3 of 3 sweeps cover")
    # sweeps sharing no range (the tap stand-in's case): the nearest length to the target 0.875
    # that the most sweeps cover, 2 of 3 on [4.26, 10.71] and [10.95, 23.9]: 4.26
    b, _, rule = rd.budget(0.875, [], [(10.95, 23.9), (2.59, 34.0), (4.26, 10.71)])
    assert b == 4.26 and rule.endswith("2 of 3 sweeps cover")
    assert rd.budget(5.0, [], [(1, 2), (3, 4)])[0] == 4  # one sweep at most: the nearest end
    assert rd.budget(3.5, [], [(1, 2), (3, 4)])[0] == 3.5  # covered by one: stays


def test_geometric_mean():
    assert rd.geometric_mean([0.01, 0.04, None, float("nan")]) == pytest.approx(0.02)
    assert rd.geometric_mean([]) is None


def _points(model, method, lengths, hs, default_at=None, status="ok", gt=None):
    return [{"model": model, "method": method, "status": status, "wireframe.total_length": l,
             "hausdorff": h, "rms": h / 10, "groundtruth.sharp.length": gt,
             "default": i == default_at} for i, (l, h) in enumerate(zip(lengths, hs))]


def test_table2_budget_reads_each_method_at_the_common_budget():
    from swfg.tables import table2_budget

    rows = (_points("cad", "a", L, H, default_at=2, gt=4.0)            # budget 4: a -> .02
            + _points("cad", "b", [2, 3, 6], [0.03, 0.01, 0.005], 1, gt=4.0)  # (3,.01)-(6,.005)
            + _points("mesh", "a", [1, 2], [0.2, 0.1], default_at=1)    # no gt: median default
            + _points("mesh", "b", [5, 9], [0.05, 0.04], default_at=0)  # defaults 2, 5 -> 3.5
            + _points("mesh", "b", [1.0], [0.001], status="failed"))    # a failed point: ignored
    p = {"methods": ["a", "b"], "labels": {"a": "A", "b": "B"}, "models": ["cad", "mesh"]}
    t, fmt, caption = table2_budget(pd.DataFrame(rows), p)
    t = t.set_index("Model")
    assert t.loc["cad", "Budget"] == 4.0 and t.loc["cad", "Budget rule"] == "sharp B-rep length"
    assert t.loc["cad", "A H"] == pytest.approx(0.02)
    assert t.loc["cad", "B H"] == pytest.approx(0.01 * (4 / 3) ** -1)  # slope -1 from (3,.01) to (6,.005)
    assert t.loc["cad", "A RMS"] == pytest.approx(0.002)
    assert (t.loc["cad", "A best"], t.loc["cad", "B best"]) == (0, 1)
    # mesh: the median default length 3.5 lies outside both sweeps' ranges, which share none:
    # moved to the nearer end of one (5, b's; 2, a's, is farther in log), a N.A., no "best"
    assert t.loc["mesh", "Target"] == 3.5 and t.loc["mesh", "Budget"] == 5
    assert t.loc["mesh", "Budget rule"] == "median default length, moved to the nearest length 1 of 2 sweeps cover"
    assert pd.isna(t.loc["mesh", "A H"]) and t.loc["mesh", "B H"] == pytest.approx(0.05)
    assert pd.isna(t.loc["mesh", "A best"]) and t.loc["mesh", "B points"] == 2
    summary = t.iloc[-1]
    assert summary.name.startswith("summary (1 models")
    assert (summary["A best"], summary["B best"]) == (0, 1)
    assert summary["A H"] == pytest.approx(0.02) and summary["B H"] == pytest.approx(0.0075)
    assert "extrapolation" in caption and "sharp B-rep" in caption


# --------------------------------------------------------------------------------------------
# the monotonicity behind issue #13: every wireframe vertex is pinned at its true position, so
# more curves pin more of the mesh. Stated as a property: on one mesh, a superset wireframe never
# has a larger Hausdorff distance than its subset. Measured on nested random wireframes on a
# sphere (where no wireframe reconstructs exactly) it holds for the smooth reconstruction up to
# 1 %, and fails for cycles, where a new curve cuts a region in two and each half is faired on
# its own: the budget table therefore takes each sweep's lower envelope instead of assuming it.


def _sphere_pool():
    import trimesh

    from swfg.mesh import Topology, normalize, validate

    tm = trimesh.creation.uv_sphere(radius=0.5, count=[32, 32])
    V, F, _ = validate(tm.vertices, tm.faces, "uv sphere")
    V, _ = normalize(V)
    topo = Topology(V, F)
    a, b = topo.edges.T
    lon, z = np.arctan2(V[:, 1], V[:, 0]), V[:, 2]
    pole = np.abs(z) > np.abs(z).max() - 1e-9
    pool = []
    for phi in 2 * np.pi * np.arange(16) / 16:  # 16 meridians
        on = pole | (np.abs(np.angle(np.exp(1j * (lon - phi)))) < 1e-6)
        pool.append(on[a] & on[b])
    for h in np.unique(z)[2:-2:3]:  # 10 latitude rings
        on = z == h
        pool.append(on[a] & on[b])
    return V, F, topo, pool


def _nested_hausdorff(method, seed, V, F, topo, pool):
    """H of the wireframes made of the first 2, 5, 8, ... lines of a random order of ``pool``:
    each wireframe a superset of the one before."""
    from swfg.evaluate import evaluate
    from swfg.wireframe import Wireframe, classify_sharp, curves_from_edges

    order = np.random.default_rng(seed).permutation(len(pool))
    hs = []
    for k in range(2, len(pool) + 1, 3):
        on = np.logical_or.reduce([pool[i] for i in order[:k]])
        wf = Wireframe(classify_sharp(curves_from_edges(topo.edges[on]), topo))
        hs.append(evaluate(V, F, wf, reconstruction=method, topo=topo)["hausdorff"])
    return hs


@pytest.fixture(scope="module")
def sphere():
    return _sphere_pool()


@pytest.mark.parametrize("seed", range(4))
def test_superset_wireframe_is_not_farther_smooth(sphere, seed):
    """The property, for the smooth reconstruction: H(superset) <= H(subset), up to 1 % (measured
    worst step +0.6 %, seed 1), and the whole chain falls at least 50-fold (measured 57-105)."""
    hs = _nested_hausdorff("smooth", seed, *sphere)
    assert all(h2 <= 1.01 * h1 for h1, h2 in zip(hs, hs[1:])), hs
    assert hs[-1] * 50 < hs[0], hs


def test_superset_wireframe_can_be_farther_with_cycles(sphere):
    """The strict property does not hold for cycles: measured +10.7 % on one step (seed 0, 2 -> 5
    lines); along every chain H still falls at least 18-fold overall."""
    chains = [_nested_hausdorff("cycles", seed, *sphere) for seed in range(4)]
    worst = max(h2 / h1 for hs in chains for h1, h2 in zip(hs, hs[1:]))
    assert worst > 1.05, chains
    assert all(hs[-1] * 18 < hs[0] for hs in chains), chains
