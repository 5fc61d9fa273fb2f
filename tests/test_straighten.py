"""Boundary straightening and the jaggedness measure (swfg.straighten; issue #16 item 4)."""
from __future__ import annotations

import numpy as np
import pytest

from swfg import graph, methods
from swfg import wireframe as wfm
from swfg.merge import invariant_violations, patch_boundary_mask
from swfg.pipeline import SWFGParams
from swfg.straighten import jaggedness, straighten_boundaries
from shapes import assert_valid, grid, grid_cube


def test_jaggedness_of_a_line_a_circle_and_a_zigzag():
    t = np.linspace(0, 2 * np.pi, 201)
    V = np.r_[np.c_[np.linspace(0, 1, 50), np.zeros(50), np.zeros(50)],           # 0..49 a line
              np.c_[np.cos(t[:-1]), np.sin(t[:-1]), np.zeros(200)],               # 50..249 a circle
              np.c_[np.arange(40) * 0.02, (np.arange(40) % 2) * 0.02, np.zeros(40)]]  # a zig-zag
    line, circle, zig = np.arange(50), np.r_[np.arange(50, 250), 50], np.arange(250, 290)
    r = jaggedness(V, [line, circle, zig, np.arange(2)])
    assert r[0] == pytest.approx(1.0)
    assert r[1] == pytest.approx(1.0, abs=5e-3)  # smoothing barely shrinks a finely sampled curve
    assert r[2] > 1.3  # 45° zig-zag: sqrt(2) once smoothed flat
    assert np.isnan(r[3])


def _zigzag_labels(topo):
    """Three patches on the unit square: a bottom strip (y < 0.2) and, above it, left / right of
    a staircase boundary wandering ±0.05 around x = 0.5."""
    c = topo.face_centroids
    x_cut = 0.5 + 0.05 * np.sign(np.sin(c[:, 1] * 2 * np.pi * 4))
    return np.where(c[:, 1] < 0.2, 2, (c[:, 0] > x_cut).astype(np.int64))


def test_straightening_a_staircase_boundary():
    topo, _ = grid(40)
    labels = _zigzag_labels(topo)
    new, st = straighten_boundaries(topo, labels, band=0.1)
    assert st["straighten_changed"] == 1 and st["straighten_length_after"] < 0.6 * st["straighten_length_before"]
    assert_valid(topo, new)
    assert set(np.unique(new)) == {0, 1, 2}
    assert np.array_equal(new == 2, labels == 2)  # the third patch is untouched
    # the cut between 0 and 1 is now a shortest path from the junction at y = 0.2 to the top
    ef = topo.edge_faces
    inner = ef[:, 1] >= 0
    pair = np.sort(np.stack([new[ef[:, 0]], new[np.maximum(ef[:, 1], 0)]], axis=1), axis=1)
    cut = inner & (pair[:, 0] == 0) & (pair[:, 1] == 1)
    length = topo.edge_lengths[cut].sum()
    assert length == pytest.approx(st["straighten_length_after"])
    assert length < 0.8 + 0.1 + 1e-9  # 0.8 high, moving by at most 0.1 sideways


def test_sharp_chains_and_straight_chains_are_left_alone():
    topo, _ = grid(20)
    c = topo.face_centroids
    labels = np.where(c[:, 1] < 0.2, 2, (c[:, 0] > 0.5).astype(np.int64))  # straight cut
    new, st = straighten_boundaries(topo, labels, band=0.1)
    assert np.array_equal(new, labels) and st["straighten_changed"] == 0
    # a cube's edges are sharp
    cube = grid_cube(6)
    side = np.argmax(np.abs(cube.face_normals) * 10 + np.sign(cube.face_normals), axis=1)
    new, st = straighten_boundaries(cube, side, band=0.1)
    assert np.array_equal(new, side) and st["straighten_chains"] == 0 and st["straighten_skipped_sharp"] > 0


def test_pipeline_option_keeps_labels_and_curves_one_partition():
    assert SWFGParams().boundaries.straighten is False  # the paper's method by default
    topo = grid_cube(10, jitter=0.45, seed=3)
    ext = methods.run("swfg.pipeline:extract", topo.V, topo.F,
                      {"n_patches": 14, "boundaries": {"straighten": True}}, topo=topo, method="swfg")
    wf = ext.wireframe
    assert invariant_violations(wf.curves, topo) == []
    assert_valid(topo, ext.labels)
    # the saved labels are the ones the curves were cut from
    cut = wfm.Wireframe(curves=[c for c in wf.curves if c.stage == "boundary"]).edges()
    assert np.array_equal(cut, graph.unique_edges(topo.edges[patch_boundary_mask(topo, ext.labels)]))
    assert "boundary_jaggedness" in wf.stats and "straighten_changed" in wf.stats
