"""Metrics (swfg.metrics; DESIGN.md §7)."""
from __future__ import annotations

import time

import numpy as np
import pytest
import trimesh

from swfg.metrics import ENGINES, curve_metrics, measure, sample_chains, sample_surface, surface_distance
from swfg.wireframe import Curve, Wireframe


@pytest.fixture(scope="module")
def sphere():
    tm = trimesh.creation.icosphere(subdivisions=4)  # unit sphere, 5120 faces
    return np.asarray(tm.vertices), np.asarray(tm.faces)


@pytest.mark.parametrize("engine", ENGINES)
def test_sphere_against_scaled_sphere(sphere, engine):
    V, F = sphere
    d = surface_distance(V, F, V * 1.01, F, engine=engine)
    assert d["distance_engine"] == engine
    assert d["hausdorff"] == pytest.approx(0.01, rel=0.05)
    assert d["rms"] == pytest.approx(0.01, rel=0.05)
    for k in ("h_ab", "h_ba", "rms_ab", "rms_ba", "mean_ab", "mean_ba"):
        assert d[k] == pytest.approx(0.01, rel=0.05), k
    assert d["hausdorff"] == max(d["h_ab"], d["h_ba"])


@pytest.mark.parametrize("engine", ENGINES)
def test_one_sided_values_of_a_part_against_the_whole(sphere, engine):
    V, F = sphere
    part = F[V[F].mean(axis=1)[:, 2] > 0]  # upper hemisphere (same vertex array)
    d = surface_distance(V, part, V, F, engine=engine)
    assert d["h_ab"] < 1e-9 and d["rms_ab"] < 1e-9  # every point of the part lies on the whole
    assert d["h_ba"] > 0.9  # the south pole is ~1 from the hemisphere's rim
    assert d["hausdorff"] == d["h_ba"]


@pytest.mark.parametrize("engine, floor", [("libigl", 1e-12), ("meshlab", 1e-7)])
def test_identical_meshes_are_at_zero(sphere, engine, floor):
    V, F = sphere
    for seed in (0, 1):
        d = surface_distance(V, F, V, F, seed=seed, engine=engine)
        # MeshLab's point-to-face distance has a floor of a few 1e-8 at rare samples (seed 1
        # hits one: 2.7e-8 on the unit sphere; swfg.metrics docstring); libigl's is double
        assert d["hausdorff"] < floor and d["rms"] < 1e-9


def test_sample_counts_pooling_and_seed(sphere):
    V, F = sphere
    small = trimesh.creation.icosphere(subdivisions=2)
    Vs, Fs = np.asarray(small.vertices) * 1.02, np.asarray(small.faces)
    d = surface_distance(Vs, Fs, V, F, samples_per_face=10, seed=5)
    assert d["n_samples_ab"] >= 10 * len(F) and d["n_samples_ba"] >= 10 * len(F)
    pooled = np.sqrt((d["n_samples_ab"] * d["rms_ab"] ** 2 + d["n_samples_ba"] * d["rms_ba"] ** 2)
                     / (d["n_samples_ab"] + d["n_samples_ba"]))
    assert d["rms"] == pytest.approx(pooled, rel=1e-12)
    assert surface_distance(Vs, Fs, V, F, samples_per_face=10, seed=5) == d  # deterministic
    other = surface_distance(Vs, Fs, V, F, samples_per_face=10, seed=6)
    assert other["rms_ab"] != d["rms_ab"]  # the seed does drive the sampling


def test_sample_surface_lies_on_the_mesh_and_covers_it():
    box = trimesh.creation.box()  # [-0.5, 0.5]^3
    V, F = np.asarray(box.vertices), np.asarray(box.faces)
    P = sample_surface(V, F, 6000, seed=0)
    assert len(P) == 6000
    assert np.allclose(np.abs(P).max(axis=1), 0.5)  # on some face of the cube
    assert np.array_equal(P[: len(V)], V)  # all vertices first
    Pf = P[len(V) + (6000 - len(V)) // 2:]  # the face samples come last
    axis = np.argmax(np.abs(Pf), axis=1)
    counts = np.bincount(axis * 2 + (Pf[np.arange(len(Pf)), axis] > 0), minlength=6)
    assert counts.min() > 0.9 * counts.mean()  # uniform by area across the six faces
    assert len(sample_surface(V, F, 3)) == len(V)  # never fewer than the vertices


# --------------------------------------------------------------------------------------------
# curve metrics


def grid(nx=201, ny=11, h=0.005):
    """Flat grid mesh of spacing h; row j at y = j*h."""
    x, y = np.meshgrid(np.arange(nx) * h, np.arange(ny) * h)
    V = np.c_[x.ravel(), y.ravel(), np.zeros(nx * ny)]
    idx = np.arange(nx * ny).reshape(ny, nx)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    return V, np.r_[np.c_[a, b, d], np.c_[a, d, c]], idx


def test_sample_chains_spacing_and_ends():
    V, _, idx = grid()
    P = sample_chains(V, [idx[0]], spacing=0.005 * 3)  # length 1.0, step 0.015: not a divisor
    assert len(P) == 68  # 0, 0.015, ..., 0.99 and the end 1.0
    assert np.allclose(np.diff(P[:-1, 0]), 0.015)
    assert P[0, 0] == 0 and P[-1, 0] == pytest.approx(1.0)
    two = sample_chains(V, [idx[0][:3], idx[2][:3]], spacing=0.004)  # each 0.01 long: 0, .004, .008, .01
    assert len(two) == 8 and np.allclose(two[:4, 1], 0) and np.allclose(two[4:, 1], 0.01)


def gt_of(curves, sharp=True, seam=False):
    return {"curves": [{"vertices": np.asarray(c), "sharp": sharp, "seam": seam} for c in curves]}


def test_wireframe_equal_to_ground_truth_is_perfect():
    V, _, idx = grid()
    chains = [idx[0], idx[5, :100], idx[:, 50]]
    m = curve_metrics(V, Wireframe([Curve(c) for c in chains]), gt_of(chains))
    for sub in ("sharp", "all"):
        for tau in (0.01, 0.02):
            for k in ("precision", "recall", "f1"):
                assert m[sub][f"{k}@{tau:g}"] == 1.0
        assert m[sub]["chamfer"] == pytest.approx(0.0, abs=1e-12)
    # rows are 200 steps of 0.005, the column 10 steps: 1 + 0.495 + 0.05
    assert m["sharp"]["length"] == pytest.approx(1.0 + 0.495 + 0.05)


def test_offset_curve_scores_by_threshold():
    V, _, idx = grid()
    m = curve_metrics(V, Wireframe([Curve(idx[0])]), gt_of([idx[3]]))  # 0.015 apart
    a = m["all"]
    assert a["precision@0.01"] == 0 and a["recall@0.01"] == 0 and a["f1@0.01"] == 0
    assert a["precision@0.02"] == 1 and a["recall@0.02"] == 1 and a["f1@0.02"] == 1
    assert a["chamfer"] == pytest.approx(0.015)
    # half the ground truth missing: recall halves, precision stays
    half = curve_metrics(V, Wireframe([Curve(idx[0, :101])]), gt_of([idx[0]]))["all"]
    assert half["precision@0.01"] == 1
    assert half["recall@0.01"] == pytest.approx(0.5, abs=0.02)


def test_empty_wireframe_and_empty_subsets():
    V, _, idx = grid()
    m = curve_metrics(V, Wireframe([]), gt_of([idx[0]]))
    assert m["all"]["recall@0.01"] == 0 and m["all"]["precision@0.01"] is None
    assert m["all"]["f1@0.02"] == 0 and m["all"]["chamfer"] is None
    # gt with no sharp curve: the sharp subset is undefined, the all subset is not
    m = curve_metrics(V, Wireframe([Curve(idx[0])]), gt_of([idx[0]], sharp=False))
    assert m["sharp"]["recall@0.01"] is None and m["sharp"]["n_gt_curves"] == 0
    assert m["sharp"]["length"] == 0.0 and m["all"]["length"] == pytest.approx(1.0)
    assert m["all"]["recall@0.01"] == 1
    # seams are excluded from "all"
    m = curve_metrics(V, Wireframe([Curve(idx[0])]), gt_of([idx[5]], sharp=False, seam=True))
    assert m["all"]["n_gt_curves"] == 0 and m["all"]["precision@0.01"] is None


# --------------------------------------------------------------------------------------------
# timing


def test_measure_reports_wall_cpu_and_memory():
    res, t = measure(time.sleep, 0.05)
    assert res is None
    assert set(t) == {"wall_s", "cpu_s", "cpu_percent", "peak_rss_mb"}
    assert t["wall_s"] >= 0.05 and t["cpu_s"] < t["wall_s"] and t["peak_rss_mb"] > 1
    res, t = measure(sum, [1, 2, 3])
    assert res == 6


def test_two_workers_give_the_same_numbers():
    a = trimesh.creation.icosphere(3)
    b = trimesh.creation.box(extents=(1.5, 1.5, 1.5))
    args = (a.vertices, a.faces, b.vertices, np.asarray(b.faces))
    assert surface_distance(*args, workers=2) == surface_distance(*args, workers=1)


@pytest.mark.parametrize("engine", ENGINES)
def test_chunked_calls_pool_to_the_one_call_numbers(sphere, engine):
    """The cloud goes to the engine in chunks (memory at 1M faces): max, mean and RMS pooled over
    the chunks equal one call's over the same samples (MeshLab sums in its own precision, so
    mean / RMS to ~1e-8 relative; at 1M faces chunking changed them by 5e-9 / 2e-8)."""
    from swfg.metrics import _one_side

    V, F = sphere
    P = sample_surface(V * 1.01, F, 20_000, seed=2)
    one = _one_side(P, V, F, 10.0, engine=engine)
    chunked = _one_side(P, V, F, 10.0, chunk=3_000, engine=engine)  # 7 calls, the last one short
    assert chunked[0] == one[0] and chunked[3] == one[3] == len(P)
    assert chunked[1:3] == pytest.approx(one[1:3], rel=1e-7 if engine == "meshlab" else 1e-15)


def test_both_engines_give_the_exact_distances_far_and_near():
    """Points at known distances from a flat square (two triangles): above its interior the
    distance is the height, beside it the distance to its edge or corner. Both engines give
    them (an answer computed here, not by either engine), near the square and up to 3 diagonals
    away, where MeshLab's grid search costs most (swfg.metrics.ENGINES)."""
    from swfg.metrics import _one_side

    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    F = np.array([[0, 1, 2], [0, 2, 3]])
    rng = np.random.default_rng(7)
    P = np.column_stack([rng.uniform(-2, 3, 5000), rng.uniform(-2, 3, 5000), rng.uniform(-3, 3, 5000)])
    outside = np.column_stack([np.maximum(0, np.maximum(-P[:, 0], P[:, 0] - 1)),
                               np.maximum(0, np.maximum(-P[:, 1], P[:, 1] - 1))])
    d = np.sqrt((outside ** 2).sum(axis=1) + P[:, 2] ** 2)
    want = (d.max(), d.mean(), np.sqrt((d ** 2).mean()), len(P))
    for engine in ENGINES:
        got = _one_side(P, V, F, 20.0, engine=engine)
        assert got[3] == want[3]
        assert got[:3] == pytest.approx(want[:3], rel=1e-7), engine


def test_engines_agree_on_a_real_part(hexme_dir):
    """Regression on a real CAD part (labelled so): the mesh against a coarse surface of it
    (quadric-decimated to 2 %, far off in places). libigl and MeshLab measure the same samples
    to a few 1e-8 relative: the default engine is libigl for speed, and MeshLab's numbers are
    one option away."""
    import fast_simplification

    from swfg.mesh import load_mesh

    V, F, _ = load_mesh(hexme_dir / "i01o_m1.step", 6000)
    Vb, Fb = fast_simplification.simplify(V, F, target_reduction=0.98)
    lib, ml = (surface_distance(V, F, Vb, Fb, samples_per_face=5, engine=e) for e in ENGINES)
    assert lib["hausdorff"] > 1e-3  # a real difference to measure
    for k in ("hausdorff", "rms", "mean", "h_ab", "h_ba", "rms_ab", "rms_ba"):
        assert lib[k] == pytest.approx(ml[k], rel=1e-7), k
    assert lib["n_samples_ab"] == ml["n_samples_ab"] and lib["n_samples_ba"] == ml["n_samples_ba"]


def test_sample_surface_does_not_depend_on_the_block_size(monkeypatch):
    import swfg.metrics as M

    tm = trimesh.creation.icosphere(3)
    V, F = np.asarray(tm.vertices), np.asarray(tm.faces)
    whole = sample_surface(V, F, 30_000, seed=4)
    blocks = M._blocks
    monkeypatch.setattr(M, "_blocks", lambda P, off, k, size=1 << 20: blocks(P, off, k, size=1_000))
    assert np.array_equal(sample_surface(V, F, 30_000, seed=4), whole)


def test_sample_surface_with_given_edges_is_the_same():
    """The search passes the edges of the faces all its surfaces share: the same samples and
    faces as when sample_surface finds them, on another surface over the same faces."""
    from swfg.graph import unique_edges
    from swfg.metrics import surface_edges

    tm = trimesh.creation.icosphere(3)
    V, F = np.asarray(tm.vertices), np.asarray(tm.faces)
    E, eface = surface_edges(F, len(V))
    assert np.array_equal(E, unique_edges(F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)))
    assert all(set(E[k]) <= set(F[eface[k]]) for k in range(len(E)))
    W = V * (1 + 0.1 * np.sin(5 * V[:, :1]))
    P, f = sample_surface(W, F, 3000, seed=2, faces=True)
    Q, g = sample_surface(W, F, 3000, seed=2, faces=True, edges=(E, eface))
    assert P.tobytes() == Q.tobytes() and np.array_equal(f, g)


@pytest.mark.parametrize("engine", ENGINES)
def test_spatial_sampling_is_the_same_points_and_distances(sphere, engine):
    """MeshLab gets the samples (and the target) in spatial order for speed: the same points,
    the same Hausdorff distance, mean / RMS to MeshLab's summation precision."""
    V, F = sphere
    P = sample_surface(V, F, 40_000, seed=3)
    S = sample_surface(V, F, 40_000, seed=3, spatial=True)
    assert not np.array_equal(P, S)
    assert np.array_equal(np.unique(P, axis=0), np.unique(S, axis=0))
    from swfg.metrics import _one_side

    a, b = _one_side(P * 1.01, V, F, 10.0, engine=engine), _one_side(S * 1.01, V, F, 10.0, engine=engine)
    assert a[0] == b[0] and a[3] == b[3]
    assert a[1:3] == pytest.approx(b[1:3], rel=1e-7)


def test_sample_cap_above_and_below(sphere):
    """``max_samples`` caps each direction's samples (a protocol choice for large meshes); a
    mesh below it gets samples_per_face × faces, the same samples and numbers as without a cap."""
    from swfg.metrics import MAX_SAMPLES, sample_count

    V, F = sphere
    Vb = V * 1.01
    free = surface_distance(V, F, Vb, F, max_samples=None)
    assert surface_distance(V, F, Vb, F) == free | {"max_samples": MAX_SAMPLES}
    assert free["n_samples_ab"] == free["n_samples_ba"] == 10 * len(F)
    capped = surface_distance(V, F, Vb, F, max_samples=20_000)
    assert capped["n_samples_ab"] == capped["n_samples_ba"] == 20_000
    assert capped["hausdorff"] == pytest.approx(free["hausdorff"], rel=0.02)
    assert sample_count(250_000, 250_000) == 2_500_000 and sample_count(10**6, 10**6) == MAX_SAMPLES
    assert sample_count(10**6, 10**6, max_samples=None) == 10**7


def test_pending_distance_prepares_a_in_workers_and_matches(sphere):
    """The workers prepare A's side before B exists; the numbers are surface_distance's, also
    when B has more faces than A (A's samples drawn again) and when nothing is measured."""
    from swfg.metrics import PendingDistance

    V, F = sphere
    small = trimesh.creation.icosphere(subdivisions=3)
    Vs, Fs = np.asarray(small.vertices) * 1.02, np.asarray(small.faces)
    for (Va, Fa), (Vb, Fb) in (((V, F), (V * 1.01, F)), ((Vs, Fs), (V, F))):
        with PendingDistance(Va, Fa, seed=3, workers=2) as pending:
            assert len(pending.procs) == 2
            got = pending.to(Vb, Fb)
        assert got == surface_distance(Va, Fa, Vb, Fb, seed=3, workers=1)
    t0 = time.perf_counter()
    with PendingDistance(V, F, workers=2) as pending:  # an N.A. reconstruction: nothing to measure
        procs = [p for p, _ in pending.procs]
    assert not any(p.is_alive() for p in procs) and time.perf_counter() - t0 < 10


@pytest.mark.parametrize("engine", ENGINES)
def test_a_failing_worker_raises_with_its_traceback(sphere, monkeypatch, engine):
    import swfg.metrics as M

    def broken(self, maxdist):
        raise ValueError(f"boom in {engine}")

    for cls in (M._MeshLab, M._Libigl):
        monkeypatch.setattr(cls, "measure", broken)  # the forked workers inherit it
    V, F = sphere
    with pytest.raises(RuntimeError, match=f"boom in {engine}"):
        M.surface_distance(V, F, V * 1.01, F, workers=2, engine=engine)


def test_an_unknown_engine_is_named():
    with pytest.raises(ValueError, match="unknown distance engine 'cgal'"):
        surface_distance(np.eye(3), np.array([[0, 1, 2]]), np.eye(3), np.array([[0, 1, 2]]), engine="cgal")


def test_workers_after_gmsh_reset_sigpipe(sphere):
    """gmsh.initialize() sets SIGPIPE back to its default in the whole process: writing to a
    worker that has exited would then kill this process without a word (it ended the test
    suite). The workers are never written to after they have replied."""
    import gmsh

    gmsh.initialize()
    gmsh.finalize()
    V, F = sphere
    assert surface_distance(V, F, V * 1.01, F, workers=2)["n_samples_ab"] == 10 * len(F)
    from swfg.metrics import PendingDistance

    with PendingDistance(V, F, workers=2):
        pass
