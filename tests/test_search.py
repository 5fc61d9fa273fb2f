"""The patch-count search (swfg.search, Fig. 6): the stop rule on hand-made objective curves,
the coarse-to-fine schedule with a stand-in candidate builder, and the proxy mesh (the real
builder is tested in test_pipeline)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swfg import search
from swfg.search import Candidate, SearchParams


def run(values, ahead=False, **kw):
    """The search over n = 6, 9, ... whose objective at the i-th grid n is ``values[i]``;
    (chosen n, curve, built) with ``built`` the (n, warm-start n) of every build in order
    (``ahead``: the search's schedule for scores computed elsewhere)."""
    built = []

    def build(n, warm):
        built.append((n, None if warm is None else int(warm[0])))
        return Candidate(n=n, raw=np.array([n]), labels=np.zeros(1, int), curves=[], stats={},
                         stages={"vsa_s": 0.0})

    p = SearchParams(**{"n0": 6, "step": 3, "n_max": 6 + 3 * (len(values) - 1), **kw})
    ns = search.grid(p, 1, 10_000)
    by_n = dict(zip(ns, values))
    chosen, curve, spent = search.search(build, search.inline(lambda c: by_n[c.n]), p, ns, ahead=ahead)
    return chosen.n, curve, built


# --------------------------------------------------------------------------------------------
# the rule: smallest n within tol of the best seen


def test_plateau_picks_its_start():
    assert search.choose([5.0, 3.0, 1.0, 1.01, 0.99, 1.02, 1.0], tol=0.03) == 2


def test_noise_below_tol_does_not_move_the_choice():
    rng = np.random.default_rng(0)
    v = np.r_[4.0, 2.0, 1.0 + 0.01 * rng.standard_normal(30)]  # 1 % noise on the plateau, tol 3 %
    assert search.choose(v, tol=0.03) == 2


def test_early_dip_is_kept_over_a_later_worse_plateau():
    # the screw part (HexMe i30o): n = 82 had H 0.0042, then a stable run of 0.0067 from n = 106;
    # the old rule kept the start of the stable run
    v = [0.02, 0.0042, 0.0061, 0.0067, 0.0067, 0.0068, 0.0067]
    assert search.choose(v, tol=0.03) == 1
    n, _, _ = run(v, coarse=1, patience=3)
    assert n == 9


def test_a_later_clear_improvement_moves_the_choice():
    v = [0.067, 0.067, 0.066, 0.05, 0.039, 0.0395, 0.0392]  # rounded cube: plateau, then lower
    assert search.choose(v, tol=0.03) == 4


def test_na_values_are_never_chosen():
    assert search.choose([math.inf, math.inf], tol=0.5) is None
    assert search.choose([math.inf, 2.0, 1.0], tol=0.0) == 2
    n, curve, _ = run([math.inf] * 4, coarse=1, patience=2)
    assert n == 6 and len(curve) == 4  # nothing to choose: every n tried, the first kept


def test_settled_after_patience_values_that_leave_the_choice():
    assert not search.settled([3.0, 1.0, 1.01], tol=0.03, patience=2)  # not enough values after 1.0
    assert search.settled([3.0, 1.0, 1.01, 1.02], tol=0.03, patience=2)
    assert not search.settled([3.0, 1.0, 1.01, 0.5], tol=0.03, patience=2)  # a new best moved it
    assert not search.settled([math.inf, math.inf, math.inf], tol=0.03, patience=1)


# --------------------------------------------------------------------------------------------
# the schedule


def test_sequential_schedule_stops_after_patience_and_warm_starts():
    n, curve, built = run([10.0, 5.0, 3.0, 2.99, 2.985, 3.01, 1.0], tol=0.02, coarse=1, patience=3)
    assert [v for _, v in curve] == [10.0, 5.0, 3.0, 2.99, 2.985, 3.01]  # 3 values after the choice
    assert n == 12  # 3.0 is within 2 % of the best seen, 2.985
    assert built == [(6, None), (9, 6), (12, 9), (15, 12), (18, 15), (21, 18)]


def test_without_settling_the_whole_grid_is_tried():
    n, curve, _ = run([5.0, 4.0, 3.0, 2.0], tol=0.01, coarse=1, patience=2)
    assert n == 15 and len(curve) == 4


def test_coarse_pass_then_the_grid_points_below_its_choice():
    # grid 6, 9, ..., 42; coarse pass every third n: 6, 15, 24, 33, 42
    v = {6: 5.0, 9: 4.0, 12: 1.01, 15: 1.0, 18: 1.0, 21: 1.0, 24: 1.02, 27: 1.0, 30: 1.0, 33: 1.01,
         36: 1.0, 39: 1.0, 42: 0.995}
    n, curve, built = run(list(v.values()), tol=0.03, coarse=3, patience=2)
    assert [m for m, _ in built] == [6, 15, 24, 33, 9, 12]  # settled after 33; then 9 and 12
    assert dict(built)[9] == 6 and dict(built)[12] == 9  # warm start: the largest smaller n built
    assert n == 12  # 1.01 is within 3 % of the best, 1.0
    assert [m for m, _ in curve] == [6, 9, 12, 15, 24, 33]  # the curve in increasing n


@pytest.mark.parametrize("values, kw", [
    ([10.0, 5.0, 3.0, 2.99, 2.985, 3.01, 1.0], {"tol": 0.02, "coarse": 1, "patience": 3}),  # settles
    ([5.0, 4.0, 3.0, 2.0], {"tol": 0.01, "coarse": 1, "patience": 2}),  # the grid ends first
    ([math.inf] * 4, {"coarse": 1, "patience": 2}),
    ([5.0, 4.0, 1.01, 1.0, 1.0, 1.0, 1.02, 1.0, 1.0, 1.01, 1.0, 1.0, 0.995], {"coarse": 3, "patience": 2}),
    ([5.0, 4.0, 1.01, 1.0, 1.0, 1.0, 1.02, 1.0, 1.0, 1.01], {"coarse": 3, "patience": 5}),  # odd tail
])
def test_building_ahead_scores_the_same_candidates(values, kw):
    """With the scores computed elsewhere, each coarse candidate is built before the previous one
    is scored: the same n and curve, the same warm starts, and at most one more build (the one
    after the candidate that settled the search), never scored."""
    n, curve, built = run(values, **kw)
    n2, curve2, built2 = run(values, ahead=True, **kw)
    assert (n2, curve2) == (n, curve)
    extra = [b for b in built2 if b not in built]
    assert len(extra) <= 1 and [b for b in built2 if b not in extra] == built
    assert not extra or extra[0][0] not in dict(curve)


def test_grid_clamps_to_components_and_faces():
    p = SearchParams(n0=10, step=3, n_max=120)
    assert list(search.grid(p, 1, 10_000))[:3] == [10, 13, 16]
    assert list(search.grid(p, 25, 10_000))[:2] == [34, 37]  # n0 beyond one proxy per component
    assert list(search.grid(p, 1, 12)) == [10]  # never more proxies than faces
    assert list(search.grid(SearchParams(n0=20), 1, 12)) == [12]  # a tiny mesh still gets one n


@pytest.mark.parametrize("bad", [{"n0": 0}, {"tol": -1.0}, {"objective": "rms"}, {"samples_per_face": 0},
                                 {"coarse": 0}, {"proxy_faces": 10}, {"confirm_max": 0}, {"quantile": 0},
                                 {"quantile": 1.5}, {"final_teleports": -1}])
def test_bad_parameters(bad):
    with pytest.raises(ValueError):
        SearchParams(**bad)


# --------------------------------------------------------------------------------------------
# the objective's distances


def _meshlab_distances(P, V, F):
    """Each point's distance to the mesh by MeshLab (its closest points, ``savesample``): an
    engine independent of the objective's libigl."""
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertex_matrix=V, face_matrix=np.asarray(F, dtype=np.int32)))
    ms.add_mesh(pymeshlab.Mesh(vertex_matrix=P))
    ms.get_hausdorff_distance(sampledmesh=1, targetmesh=0, savesample=True, samplevert=True, sampleedge=False,
                              samplefauxedge=False, sampleface=False, samplenum=len(P),
                              maxdist=pymeshlab.PureValue(10.0))
    return np.linalg.norm(ms.mesh(2).vertex_matrix() - ms.mesh(3).vertex_matrix(), axis=1)


@pytest.mark.parametrize("quantile", [1.0, 0.999, 0.9])
def test_objective_distance_is_meshlabs_on_the_same_samples(quantile):
    import trimesh

    from swfg.metrics import sample_surface, surface_distance

    tm = trimesh.creation.icosphere(subdivisions=3)
    V, F = np.asarray(tm.vertices), np.asarray(tm.faces)
    W = V * (1 + 0.05 * np.sin(7 * V[:, :1]) * np.cos(5 * V[:, 1:2]))  # a bumpy copy, same faces
    got = search.hausdorff(V, F, W, F, samples_per_face=2, seed=3, quantile=quantile)
    n = 2 * len(F)
    d = np.r_[_meshlab_distances(sample_surface(V, F, n, 3), W, F), _meshlab_distances(sample_surface(W, F, n, 4), V, F)]
    # MeshLab's point-to-face distance is exact to a few 1e-8 (swfg.metrics.surface_distance)
    assert got == pytest.approx(np.quantile(d, quantile), abs=1e-7)
    if quantile == 1.0:
        assert got == pytest.approx(surface_distance(V, F, W, F, samples_per_face=2, seed=3)["hausdorff"], abs=1e-7)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from([0.0, 1.0, 2.0, 2.5, np.inf]) | st.floats(0, 3), min_size=1, max_size=60),
       st.integers(1, 70))
def test_largest_first_is_a_prefix_of_the_stable_descending_order(values, k):
    x = np.array(values)
    got = search._largest_first(x, k)
    full = np.argsort(-x, kind="stable")
    assert len(got) >= min(k, len(x)) and np.array_equal(got, full[:len(got)])
    assert (x[full[len(got):]] < x[got[-1]]).all()  # nothing left out that ties the last kept


@pytest.mark.parametrize("quantile", [1.0, 0.99, 0.5])
@pytest.mark.parametrize("other", ["bumpy", "half", "rotated"])
def test_bounded_objective_is_the_exact_one_to_the_bit(quantile, other):
    """With the face-neighbour bounds most samples skip the AABB query; the value is still the
    float of measuring every sample: on a close copy (tight bounds), on one that keeps half the
    vertices (samples on their own faces, at 0) and on the same faces turned and moved away
    (bounds far above the distances)."""
    import trimesh

    from swfg.mesh import Topology

    tm = trimesh.creation.icosphere(subdivisions=3)
    V, F = np.asarray(tm.vertices), np.asarray(tm.faces)
    if other in ("bumpy", "half"):
        W = V * (1 + 0.05 * np.sin(7 * V[:, :1]) * np.cos(5 * V[:, 1:2]))
        if other == "half":
            W[V[:, 0] > 0] = V[V[:, 0] > 0]
    else:
        W = V @ trimesh.transformations.rotation_matrix(0.7, [1, 2, 3])[:3, :3].T + [0.3, 0.0, 0.1]
    nb = Topology(V, F).face_neighbors
    kw = dict(samples_per_face=2, seed=3, quantile=quantile)
    exact = search.hausdorff(V, F, W, F, **kw)
    assert search.hausdorff(V, F, W, F, **kw, neighbors=nb) == exact
    cache = {}  # the cached side too, called twice
    assert [search.hausdorff(V, F, W, F, **kw, neighbors=nb, cache=cache) for _ in range(2)] == [exact, exact]


def test_confirm_walks_up_while_full_resolution_improves():
    built = []

    def build(n, warm):
        built.append((n, None if warm is None else int(warm[0])))
        return Candidate(n=n, raw=np.array([n]), labels=np.zeros(1, int), curves=[], stats={})

    full = {10: 3.0, 19: 2.0, 28: 1.0, 37: 0.995, 46: 0.5}
    p = SearchParams(n0=10, step=3, n_max=46, coarse=3, confirm=1, confirm_max=5)
    ns = search.grid(p, 1, 10_000)
    chosen, curve = search.confirm(build, lambda c: full[c.n], p, 10, ns, warm_start=np.array([-1]))
    assert [n for n, _ in built] == [10, 19, 28, 37]  # 37 left the choice (28) unchanged: stop
    assert [w for _, w in built] == [-1, 10, 19, 28]  # the proxy's labels, then the chain
    assert chosen.n == 28 and curve == [(10, 3.0), (19, 2.0), (28, 1.0), (37, 0.995)]
    built.clear()
    capped = SearchParams(n0=10, step=3, n_max=46, coarse=3, confirm=1, confirm_max=2)
    chosen, curve = search.confirm(build, lambda c: full[c.n], capped, 10, ns)
    assert [n for n, _ in built] == [10, 19] and chosen.n == 19  # capped at 2 candidates
    built.clear()

    def unscored(c):
        raise AssertionError("confirm=0 scores nothing")

    chosen, curve = search.confirm(build, unscored, SearchParams(confirm=0), 19, ns, warm_start=np.array([-1]))
    assert built == [(19, -1)] and chosen.n == 19 and curve == []  # no confirmation: the proxy's choice
