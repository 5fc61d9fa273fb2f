"""Shapes and assertions shared by test modules (not a test module itself: test modules import
from here, never from each other, so the suite also runs under ``--import-mode=importlib``; the
``pythonpath = ["tests"]`` pytest setting puts this folder on ``sys.path``)."""
from __future__ import annotations

import numpy as np
import trimesh

from swfg import vsa
from swfg.mesh import Topology, validate
from swfg.wireframe import Wireframe, classify_sharp, curves_from_edges


def topology(V, F, name="<test mesh>") -> Topology:
    """Topology of a validated (repaired, oriented) mesh."""
    V, F, _ = validate(V, F, name)
    return Topology(V, F)


def bowtie(n: int = 3):
    """Two planar fans of ``n`` triangles meeting only at vertex 0 (a non-manifold vertex), mirror
    images wound oppositely, so their normals cancel exactly at the shared vertex.

    Returns
    -------
    V : (2 n + 3, 3) float64, F : (2 n, 3) int64
    """
    import numpy as np

    t = np.linspace(-np.pi / 4, np.pi / 4, n + 1)
    rim = np.c_[np.cos(t), np.sin(t), np.zeros(n + 1)]
    V = np.vstack([[0.0, 0.0, 0.0], rim, rim * [-1, 1, 1]])
    i = np.arange(n)
    right = np.c_[np.zeros(n, int), 1 + i, 2 + i]
    left = np.c_[np.zeros(n, int), n + 2 + i, n + 3 + i]  # mirrored: the same order is the opposite winding
    return V, np.vstack([right, left])


def from_trimesh(m, name) -> Topology:
    return topology(m.vertices, m.faces, name)


# --------------------------------------------------------------------------------------------
# cubes and the other VSA test meshes (test_vsa, test_patches)


def grid_cube(n=6, jitter=0.3, seed=0) -> Topology:
    """Cube [-1, 1]^3, each side an n x n grid with in-plane jittered interior vertices and every
    quad split along a random diagonal."""
    rng = np.random.default_rng(seed)
    t = np.linspace(-1.0, 1.0, n + 1)
    h = t[1] - t[0]
    Vs, Fs, off = [], [], 0
    for axis in range(3):
        for sign in (-1.0, 1.0):
            u, v = np.meshgrid(t, t, indexing="ij")
            inner = (np.abs(u) < 1) & (np.abs(v) < 1)
            u = u + inner * rng.uniform(-jitter, jitter, u.shape) * h
            v = v + inner * rng.uniform(-jitter, jitter, v.shape) * h
            P = np.zeros(((n + 1) ** 2, 3))
            others = [a for a in range(3) if a != axis]
            P[:, axis] = sign
            P[:, others[0]], P[:, others[1]] = u.ravel(), v.ravel()
            idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
            a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
            flip = rng.random(len(a)) < 0.5
            T = np.vstack([np.where(flip[:, None], np.c_[a, b, d], np.c_[a, b, c]),
                           np.where(flip[:, None], np.c_[b, c, d], np.c_[a, c, d])])
            nrm = np.cross(P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]])[:, axis]
            T[nrm * sign < 0] = T[nrm * sign < 0][:, ::-1]
            Vs.append(P)
            Fs.append(T + off)
            off += len(P)
    return topology(np.vstack(Vs), np.vstack(Fs), "grid_cube")


def box_topology(subdivisions=2) -> Topology:
    """trimesh's unit box, each triangle subdivided ``subdivisions`` times (into 4)."""
    m = trimesh.creation.box()
    for _ in range(subdivisions):
        m = m.subdivide()
    return from_trimesh(m, "box")


def cube_side(topo) -> np.ndarray:
    """(m,) the cube side (0..5) of each face, from its normal."""
    n = topo.face_normals
    axis = np.argmax(np.abs(n), axis=1)
    return 2 * axis + (n[np.arange(len(n)), axis] > 0)


def assert_valid(topo, labels):
    """Labels cover every face, are contiguous 0..k-1 and every patch is edge-connected."""
    labels = np.asarray(labels)
    assert labels.shape == (len(topo.F),)
    assert labels.min() == 0
    assert np.array_equal(np.unique(labels), np.arange(labels.max() + 1))
    assert vsa.is_connected(topo, labels)


def assert_cube_sides(topo, labels):
    side = cube_side(topo)
    assert labels.max() + 1 == 6
    pairs = np.unique(np.c_[labels, side], axis=0)
    assert len(pairs) == 6  # a bijection between labels and sides


#: curved and mixed meshes for the partition invariants
MESHES = {
    "icosphere": lambda: from_trimesh(trimesh.creation.icosphere(subdivisions=3), "icosphere"),
    "annulus": lambda: from_trimesh(trimesh.creation.annulus(r_min=0.3, r_max=1.0, height=0.4, sections=40),
                                    "annulus"),
    "capsule": lambda: from_trimesh(trimesh.creation.capsule(height=1.0, radius=0.4, count=[24, 24]), "capsule"),
    "jittered": lambda: grid_cube(8, 0.35, seed=5),
}


# --------------------------------------------------------------------------------------------
# polyhedra as (V, F) and their sharp-edge wireframes (test_reconstruct, test_evaluate)


def subdivided(tm, k=3):
    """(V, F) of a trimesh shape with every triangle split into 4, ``k`` times."""
    V, F = np.asarray(tm.vertices), np.asarray(tm.faces)
    for _ in range(k):
        V, F = trimesh.remesh.subdivide(V, F)
    V, F, _ = validate(V, F, "shape")
    return V, F


def box_mesh(k=3):
    """(V, F) of trimesh's unit box, subdivided ``k`` times."""
    return subdivided(trimesh.creation.box(), k)


def sharp_wireframe(V, F, angle=30.0):
    """All mesh edges with |dihedral| ≥ angle, chained, flagged sharp/non-sharp."""
    topo = Topology(V, F)
    E = topo.edges[np.abs(np.degrees(topo.dihedral)) >= angle]
    return Wireframe(classify_sharp(curves_from_edges(E), topo)), topo


# --------------------------------------------------------------------------------------------
# a flat grid (test_extension, test_merge)


def grid(n=40):
    """Unit square, (n+1)² vertices, every quad split along the same diagonal; vertex (i, j) at
    (i/n, j/n) has id i*(n+1)+j. Returns (Topology, (n+1, n+1) vertex ids)."""
    t = np.linspace(0.0, 1.0, n + 1)
    u, v = np.meshgrid(t, t, indexing="ij")
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    p, q, r, s = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    F = np.vstack([np.c_[p, q, r], np.c_[p, r, s]])
    return topology(np.c_[u.ravel(), v.ravel(), np.zeros(u.size)], F, "grid"), idx


def row(idx, j, i0, i1):
    """Vertices (i, j) for i = i0..i1: a mesh-edge path along x."""
    return idx[i0:i1 + 1, j]


def gmsh_cylinder(n_triangles: int = 20000):
    """A gmsh (OpenCASCADE) cylinder of radius 1 and height 3, meshed to ``n_triangles``:
    (V, F) before validation."""
    from swfg.cad import gmsh_session, mesh_current_model

    with gmsh_session() as g:
        g.model.occ.addCylinder(0, 0, 0, 0, 0, 3, 1.0)
        g.model.occ.synchronize()
        cm = mesh_current_model(g, n_triangles)
    return cm.V, cm.F


def in_processes(fn, *iterables, workers: int = 2) -> list:
    """``list(map(fn, *iterables))``, computed in ``workers`` spawned processes (``fn`` and the
    items picklable: a library function, or a ``partial`` of one). For the suite's longest
    serial work, meshing with gmsh and building the stand-ins, which use one core each: CI's
    machine has two. Spawned, not forked: the test process may hold threads and gmsh state."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
        return list(pool.map(fn, *iterables))
