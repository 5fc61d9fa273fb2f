"""A coarse copy of a mesh, and per-face labels carried from it back to the mesh.

Two steps of SWFG run on the mesh decimated by quadric edge collapse (``fast_simplification``)
when the mesh is large: the patch-count search (:mod:`swfg.search`, ``search.proxy_faces``),
whose candidates and objective are computed on the coarse mesh, and VSA's cold seeding of a
large mesh (:func:`swfg.vsa.seed_partition`, ``vsa.coarse_above``). Both then carry the coarse
partition over to the mesh (:func:`transfer_labels`) as the warm start of VSA at full resolution.
"""
from __future__ import annotations

from contextlib import ExitStack

import numpy as np

#: the coarse mesh is built from coordinates rounded to this fraction of the bounding-box diagonal
GRID = 2.0 ** -24


def grid_frame(V) -> tuple[np.ndarray, float]:
    """``(origin, q)`` of the coarse mesh's coordinate grid: the bounding-box minimum and
    :data:`GRID` × the diagonal (scale-free), rounded to a power of two so that last-bit
    noise of the diagonal does not change the grid (the grid points are then exact multiples)."""
    lo = V.min(axis=0)
    d = float(np.linalg.norm(V.max(axis=0) - lo))
    return lo, float(2.0 ** np.round(np.log2(GRID * d)))


def to_frame(X, frame) -> np.ndarray:
    """Points ``X`` in the coarse mesh's grid coordinates (``(X - origin) / q`` rounded, times ``q``)."""
    lo, q = frame
    return np.round((X - lo) / q) * q


def coarse_mesh(V, F, max_faces: int | None, name: str = "coarse mesh", meanwhile=None, decimate=None):
    """``(V, F)`` decimated to at most ``max_faces`` faces by quadric edge collapse
    (fast_simplification), validated; the mesh itself when it is already that small,
    ``max_faces`` is None, or no decimation up to 1.5 × ``max_faces`` is a valid manifold mesh.

    The decimator sees the coordinates rounded to a grid of 2^-24 of the diagonal
    (:func:`to_frame`; 6e-8, far below its own error): its collapse order follows exactly
    tied quadric costs on flat regions, so last-bit noise of the input (a similarity transform
    and renormalisation) gave another coarse mesh, another search curve and another n (the gear
    stand-in: n = 82, 70, 115). Only this private copy is rounded; the mesh itself is not.

    ``meanwhile``: optional ``meanwhile()``, called (once) in this process while the first
    decimation runs elsewhere. ``decimate``: optional ``decimate(frame, target) -> wait`` (or
    None: the default) that starts :func:`decimated` of ``(V, F)`` in another process, ``wait()
    -> (Vs, Fs)``; by default each decimation runs in a forked child of its own.

    Returns
    -------
    Vs, Fs, frame : the coarse mesh's vertices (in the grid frame) and faces, and the frame
        ``(origin, q)`` (None when the coarse mesh is the mesh itself)
    topo : the coarse mesh's Topology, its adjacency built by the validation (None when the
        coarse mesh is the mesh itself)
    """
    from .errors import MeshError
    from .mesh import validated_topology

    if max_faces is None or len(F) <= max_faces:
        return V, F, None, None
    from .process import Forked

    frame = grid_frame(V)
    # a decimation with non-manifold edges (4 of them on the fighter stand-in at agg 7) is
    # retried larger
    for target in (max_faces, int(1.25 * max_faces), int(1.5 * max_faces)):
        if target >= len(F):
            break
        with ExitStack() as stack:
            wait = decimate(frame, target) if decimate is not None else None
            if wait is None:  # in a forked process: fast_simplification keeps its working arrays
                # in static C++ vectors that are never freed (19 MB after a 62k-face mesh)
                wait = stack.enter_context(Forked(decimated, V, F, frame, target)).result
            if meanwhile is not None:
                meanwhile()
                meanwhile = None
            Vs, Fs = wait()
        try:
            Vs, Fs, _, topo = validated_topology(np.asarray(Vs, dtype=np.float64), np.asarray(Fs, dtype=np.int64), name)
        except MeshError:
            continue
        return Vs, Fs, frame, topo
    return V, F, None, None


def decimated(V, F, frame, target: int):
    """fast_simplification's quadric decimation of ``(V, F)`` in the grid ``frame``
    (:func:`to_frame`) to ``target`` faces: ``(Vs, Fs)``. agg=3: a less aggressive collapse
    schedule than the default 7, at the same speed."""
    import fast_simplification

    return fast_simplification.simplify(to_frame(V, frame), np.ascontiguousarray(F, dtype=np.int32),
                                        target_count=target, agg=3)


def transfer_labels(coarse_topo, labels, topo, frame=None) -> np.ndarray:
    """Carry per-face labels of the coarse mesh over to the mesh: each face takes the label of
    the coarse face whose centroid is nearest to its own (a warm start; VSA restores
    connectivity and relaxes it). The search's partition comes from its warm-start chain, which
    on the gear stand-in gives a full-resolution H of 0.0023 at n = 79 where a cold start
    (hierarchical seeding) gives 0.0050, and it skips the seeding, the costliest VSA step.

    ``frame``: the coarse mesh's grid (:func:`coarse_mesh`); the mesh's centroids are rounded to
    it too, so that equidistant coarse faces (symmetric parts) are exact ties, not decided by
    last bits.
    """
    if coarse_topo is topo:
        return np.asarray(labels, dtype=np.int64)
    return np.asarray(labels, dtype=np.int64)[nearest_coarse_faces(coarse_topo, topo, frame)]


def nearest_coarse_faces(coarse_topo, topo, frame=None) -> np.ndarray:
    """(m,) int64: the coarse face whose centroid is nearest to each face's of the mesh (in the
    coarse mesh's grid ``frame``), :func:`transfer_labels`' map. It does not depend on the
    labels, so it is kept on ``coarse_topo`` for the last mesh and frame asked for: the search
    makes it while it waits for its worker, and its extraction at full resolution only reads
    it (~20 ms at 30k faces)."""
    from scipy.spatial import cKDTree

    kept = coarse_topo.__dict__.get("_nearest_of")
    if kept is not None and kept[0] is topo and kept[1] is frame:
        return kept[2]
    c = topo.face_centroids if frame is None else to_frame(topo.face_centroids, frame)
    _, idx = cKDTree(coarse_topo.face_centroids).query(c)
    idx = np.asarray(idx, dtype=np.int64)
    coarse_topo.__dict__["_nearest_of"] = (topo, frame, idx)
    return idx
