"""The patch-count search (swfg.search, Fig. 6): the stop rule on hand-made objective curves and
the loop with a stand-in candidate builder (the real one is tested in test_pipeline)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from swfg import search
from swfg.search import Candidate, SearchParams


def run(values, **kw):
    """The search over n = 6, 9, ... with objective values given in order; (chosen n, curve, built)."""
    built = []

    def build(n, warm):
        built.append((n, None if warm is None else int(warm[0])))
        return Candidate(n=n, raw=np.array([n]), labels=np.zeros(1, int), curves=[], stats={},
                         stages={"vsa_s": 0.0})

    vals = iter(values)
    p = SearchParams(**{"n0": 6, "step": 3, "n_max": 6 + 3 * (len(values) - 1), **kw})
    chosen, curve, spent = search.search(build, lambda c: next(vals), p, search.grid(p, 1, 10_000))
    return chosen.n, curve, built


def test_stops_at_the_first_n_of_a_stable_run_and_warm_starts():
    n, curve, built = run([10.0, 5.0, 3.0, 2.99, 2.985, 1.0, 1.0], tol=0.02, patience=2)
    assert [v for _, v in curve] == [10.0, 5.0, 3.0, 2.99, 2.985]  # stopped once stable
    assert n == 12  # 3.0: the first of the stable run 3.0, 2.99, 2.985
    assert built == [(6, None), (9, 6), (12, 9), (15, 12), (18, 15)]  # each n from the previous


def test_without_a_stable_run_the_last_n_is_kept():
    n, curve, _ = run([5.0, 4.0, 3.0, 2.0], tol=0.01, patience=2)
    assert n == 15 and len(curve) == 4


def test_na_values_are_never_stable():
    assert search.stop_index([math.inf, math.inf, math.inf], tol=0.5, patience=2) is None
    assert search.stop_index([1.0, math.inf, 1.0, 1.0], tol=0.5, patience=2) is None
    assert search.stop_index([1.0, math.inf, 1.0, 1.0, 1.0], tol=0.5, patience=2) == 2


def test_grid_clamps_to_components_and_faces():
    p = SearchParams(n0=10, step=3, n_max=120)
    assert list(search.grid(p, 1, 10_000))[:3] == [10, 13, 16]
    assert list(search.grid(p, 25, 10_000))[:2] == [34, 37]  # n0 beyond one proxy per component
    assert list(search.grid(p, 1, 12)) == [10]  # never more proxies than faces
    assert list(search.grid(SearchParams(n0=20), 1, 12)) == [12]  # a tiny mesh still gets one n


@pytest.mark.parametrize("bad", [{"n0": 0}, {"tol": -1.0}, {"objective": "rms"}, {"samples_per_face": 0}])
def test_bad_parameters(bad):
    with pytest.raises(ValueError):
        SearchParams(**bad)
