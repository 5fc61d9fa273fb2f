"""swfg.coarse: the decimated copy of a mesh and labels carried back from it."""
from __future__ import annotations

import os

import numpy as np
import pytest

from swfg.coarse import coarse_mesh, decimated, nearest_coarse_faces, transfer_labels


def test_coarse_mesh_is_a_valid_decimation_or_the_mesh_itself():
    import trimesh

    from swfg.mesh import Topology, normalize, validate

    tm = trimesh.creation.icosphere(subdivisions=5)  # 20480 faces
    V, F, _ = validate(np.asarray(tm.vertices), np.asarray(tm.faces), "sphere")
    V = normalize(V)[0]
    Vs, Fs, frame, topo = coarse_mesh(V, F, 2000)
    assert frame is not None and 1500 <= len(Fs) <= 2000
    fresh = Topology(Vs, Fs)  # the validation's topology is the coarse mesh's own
    assert np.array_equal(topo.V, Vs) and np.array_equal(topo.F, Fs)
    assert np.array_equal(topo.edges, fresh.edges) and np.array_equal(topo.face_neighbors, fresh.face_neighbors)
    Vs = Vs + frame[0]  # back from the grid frame
    Topology(Vs, Fs)  # builds: manifold
    assert np.abs(np.linalg.norm(Vs - Vs.mean(0), axis=1) - np.linalg.norm(V - V.mean(0), axis=1).mean()).max() < 0.02
    calls = []  # meanwhile: once, in this process, while the child decimates
    assert np.array_equal(coarse_mesh(V, F, 2000, meanwhile=lambda: calls.append(os.getpid()))[1], Fs)
    assert calls == [os.getpid()]
    # decimated elsewhere (a two-worker extraction's second process), or in a child when the hook
    # declines: the same coarse mesh
    asked = []

    def here(frame_, target):
        asked.append(target)
        return lambda: decimated(V, F, frame_, target)

    assert np.array_equal(coarse_mesh(V, F, 2000, decimate=here)[1], Fs) and asked == [2000]
    assert np.array_equal(coarse_mesh(V, F, 2000, decimate=lambda *a: asked.append(a) or None)[1], Fs)
    assert len(asked) == 2 and np.array_equal(asked[1][0][0], frame[0])
    same = coarse_mesh(V, F, 50_000, meanwhile=lambda: calls.append(0))
    assert calls == [os.getpid()]  # nothing to decimate
    assert same[0] is V and same[1] is F and same[2] is None and same[3] is None
    assert coarse_mesh(V, F, None)[2] is None
    # last-bit noise of the input gives the same coarse mesh (the decimator sees grid coordinates)
    W = V * (1 + 2e-16 * np.random.default_rng(0).standard_normal(V.shape))
    Ws, Gs, _, _ = coarse_mesh(W, F, 2000)
    assert np.array_equal(Gs, Fs) and np.abs(Ws + frame[0] - Vs).max() < 1e-12


def test_transfer_labels_follows_the_nearest_coarse_face():
    import trimesh

    from swfg.mesh import Topology, normalize, validate

    tm = trimesh.creation.icosphere(subdivisions=4)
    V, F, _ = validate(np.asarray(tm.vertices), np.asarray(tm.faces), "sphere")
    V = normalize(V)[0]
    topo = Topology(V, F)
    Vs, Fs, frame, _ = coarse_mesh(V, F, 600)
    ts = Topology(Vs, Fs)
    octant = lambda c: (c[:, 0] > 0) + 2 * (c[:, 1] > 0) + 4 * (c[:, 2] > 0)  # noqa: E731
    near = nearest_coarse_faces(ts, topo, frame)
    assert nearest_coarse_faces(ts, topo, frame) is near  # kept for this mesh and frame
    got = transfer_labels(ts, octant(ts.face_centroids + frame[0]), topo, frame)
    assert np.array_equal(got, octant(ts.face_centroids + frame[0])[near])
    assert (got == octant(topo.face_centroids)).mean() > 0.9  # only faces along the cuts differ
    assert transfer_labels(topo, np.arange(len(F)), topo).tolist() == list(range(len(F)))


@pytest.mark.parametrize("name", ["box", "gear_like"])
def test_coarse_mesh_ignores_last_bit_noise_on_tied_shapes(name):
    # flat sides and 24-fold symmetry tie the decimator's quadric costs exactly; without the
    # grid the collapse order followed last bits (a different coarse mesh at every noise seed)
    import trimesh

    from swfg.mesh import normalize, validate

    tm = (trimesh.creation.box().subdivide().subdivide().subdivide().subdivide() if name == "box" else
          trimesh.creation.annulus(r_min=0.5, r_max=1.0, height=0.3, sections=24).subdivide().subdivide())
    V, F, _ = validate(np.asarray(tm.vertices), np.asarray(tm.faces), name)
    V = normalize(V)[0]
    Vs, Fs, _, _ = coarse_mesh(V, F, len(F) // 5)
    for seed in range(3):
        W = V * (1 + 2e-16 * np.random.default_rng(seed).standard_normal(V.shape))
        Ws, Gs, _, _ = coarse_mesh(W, F, len(F) // 5)
        assert np.array_equal(Gs, Fs) and np.array_equal(Ws, Vs)
