"""Evaluation metrics (paper §3.3.1 Eq. 4–6, §4.2; DESIGN.md §7).

* :func:`surface_distance` — Hausdorff ``H = max(h(A,B), h(B,A))`` (Eq. 4–6) and RMS between two
  meshes, by seeded point sampling + each sample's exact distance to the other surface (libigl's
  AABB tree, :func:`point_sq_distances`; or MeshLab's ``get_hausdorff_distance``, ``engine="meshlab"``).
* :func:`curve_metrics` — precision / recall / F1 at distance thresholds and Chamfer distance of a
  wireframe against ground-truth B-rep curves.
* :func:`measure` — wall, CPU, CPU % and peak RSS of one call.
"""
from __future__ import annotations

import os
import resource
import sys
import time

import numpy as np

from .graph import unique_keys
from .process import die_with
from .spatial import morton_order


# --------------------------------------------------------------------------------------------
# surface distance


def sample_surface(V, F, n_samples: int, seed: int = 0, spatial: bool = False, faces: bool = False, edges=None):
    """Vertex + edge + face samples of a triangle mesh, MeshLab-style but seeded.

    All vertices are taken; the rest of the budget is split evenly between points spread
    uniformly along the (unique) edges by length and points spread uniformly over the faces by
    area. Both are stratified (one jittered sample per equal slice of the total length / area),
    which covers the surface more evenly than independent draws.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    n_samples : total number of samples (at least ``n``; fewer is raised to ``n``)
    seed : seed of the jitter
    spatial : list the same points in space-filling-curve order within each of the three
        blocks (vertices, edge samples, face samples; :func:`_spatial_groups`), instead of in
        vertex / edge / face id order
    faces : also return a face each sample lies on (the same points either way)
    edges : :func:`surface_edges` of ``F`` when known (the search samples many surfaces on the
        same faces)

    Returns
    -------
    P : (max(n_samples, n), 3) float64
    face : (len(P),) int64, with ``faces``: a face of ``F`` that holds the sample (-1 for a
        vertex no face uses)
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    rng = np.random.default_rng(seed)
    rest = max(int(n_samples) - len(V), 0)
    k_edge, k_face = rest // 2, rest - rest // 2
    vrank = None
    if spatial:
        vorder = morton_order(V)
        vrank = np.empty_like(vorder)
        vrank[vorder] = np.arange(len(V))

    def stratified(weights, k):
        # index of the item hit by each of k jittered, equally spaced positions along the weights
        c = np.cumsum(weights)
        pos = (np.arange(k) + rng.random(k)) * (c[-1] / k)
        return np.minimum(np.searchsorted(c, pos, side="right"), len(c) - 1)

    P = np.empty((len(V) + k_edge + k_face, 3))
    P[:len(V)] = V if vrank is None else V[vorder]
    held = None
    if faces:  # a face of each vertex (the last one listing it), of each edge, of each face sample
        held = np.empty(len(P), dtype=np.int64)
        vface = np.full(len(V), -1, dtype=np.int64)
        vface[F.ravel()] = np.repeat(np.arange(len(F)), 3)
        held[:len(V)] = vface if vrank is None else vface[vorder]
    # points are written block by block into P (10M samples at 1M faces: no 240 MB temporaries);
    # every element goes through the same floating-point operations as one whole-array
    # expression would, so the samples do not depend on the block size
    if k_edge:
        E, eface = surface_edges(F, len(V), faces) if edges is None else edges
        i = stratified(np.linalg.norm(V[E[:, 1]] - V[E[:, 0]], axis=1), k_edge)
        t = rng.random(k_edge)[:, None]
        if vrank is not None:
            i, t = _spatial_groups(i, vrank[E[:, 0]], (i, t))
        if faces:
            held[len(V):len(V) + k_edge] = eface[i]
        a, b = E[i, 0], E[i, 1]
        for s0, s1, out in _blocks(P, len(V), k_edge):
            np.multiply(V[a[s0:s1]], 1 - t[s0:s1], out=out)
            out += V[b[s0:s1]] * t[s0:s1]
    if k_face:
        A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
        i = stratified(0.5 * np.linalg.norm(np.cross(B - A, C - A), axis=1), k_face)
        del A, B, C
        r1, r2 = np.sqrt(rng.random(k_face))[:, None], rng.random(k_face)[:, None]
        if vrank is not None:
            i, r1, r2 = _spatial_groups(i, vrank[F[:, 0]], (i, r1, r2))
        if faces:
            held[len(V) + k_edge:] = i
        f = F[i]
        for s0, s1, out in _blocks(P, len(V) + k_edge, k_face):
            q1, q2 = r1[s0:s1], r2[s0:s1]
            np.multiply(V[f[s0:s1, 0]], 1 - q1, out=out)
            out += V[f[s0:s1, 1]] * (q1 * (1 - q2))
            out += V[f[s0:s1, 2]] * (q1 * q2)
    return (P, held) if faces else P


def surface_edges(F, n_vertices: int, faces: bool = True):
    """The unique edges of the faces ``F`` over ``n_vertices`` vertices, sorted ((e, 2) int64,
    each row ``a < b``), and with ``faces`` a face holding each ((e,) int64; else None)."""
    F = np.asarray(F, dtype=np.int64)
    e = np.sort(F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    key = unique_keys(e[:, 0] * n_vertices + e[:, 1])
    eface = None
    if faces:
        eface = np.empty(len(key), dtype=np.int64)
        eface[np.searchsorted(key, e[:, 0] * n_vertices + e[:, 1])] = np.repeat(np.arange(len(F)), 3)
    return np.stack([key // n_vertices, key % n_vertices], axis=1), eface


def _spatial_groups(g, rank, arrays):
    """Reorder the samples of the items ``g`` (k,) (ascending item ids, as :func:`sample_surface`
    draws them) item by item in the order of ``rank`` (one value per item, e.g. the spatial
    rank of its first vertex), keeping each item's samples in their order; ``arrays`` are the
    per-sample arrays to reorder alike. O(k) beside one sort of the items."""
    order = np.argsort(rank, kind="stable")
    counts = np.bincount(g, minlength=len(rank))
    start = np.cumsum(counts) - counts
    c = counts[order]
    perm = np.repeat(start[order] - (np.cumsum(c) - c), c) + np.arange(len(g))
    return tuple(x[perm] for x in arrays)


def _blocks(P, offset, k, size=1 << 20):
    """``(start, stop, view of P's rows offset+start:offset+stop)`` for blocks of ``size`` rows."""
    for s0 in range(0, k, size):
        s1 = min(s0 + size, k)
        yield s0, s1, P[offset + s0:offset + s1]


#: samples per direction beyond which :func:`surface_distance` stops adding samples with the face
#: count (``samples_per_face`` × faces up to 300k faces at 10 per face; this many beyond). A
#: protocol choice for large meshes (README, "Hausdorff / RMS"): either engine measures ~2.5-3 µs
#: per sample there, so 10 per face at 1M faces is 10M samples and 30 CPU-s per direction; at 3M the
#: face samples of a 1M-face mesh are still 1.25 per face (vertices all, edges 0.8 each).
MAX_SAMPLES = 3_000_000

#: samples per direction per face of the larger mesh: the evaluation protocol's default (DESIGN §7)
SAMPLES_PER_FACE = 10

#: samples per MeshLab call: :data:`MAX_SAMPLES`, so a capped direction is one call (MeshLab's
#: own numbers). A MeshLab vertex costs ~110 B resident and ~220 B while the cloud is handed
#: over (3M: ~0.65 GB per direction), so without the cap 10M samples (1M faces, 10 per face)
#: in one call peaked at 2.2 GB per direction; each further call rebuilds the target's search
#: grid (~0.3 s at 1M faces).
MESHLAB_CHUNK = MAX_SAMPLES

#: the point-to-surface distance engines of :func:`surface_distance`, the default first. Both
#: measure the exact distance of each of our samples to the other surface's nearest triangle, and
#: agree to a few 1e-8 relative (tests/test_metrics.py; MeshLab's floor). MeshLab's uniform
#: grid searches shells of cells out to the nearest face, so a sample at distance d costs
#: ~(d / cell)^3: on a far-off reconstruction (sofa, dihedral 10°, H = 0.23) one direction took
#: 81 CPU-s, 163 µs per sample, and libigl 7.2 s (14.5 µs); near a surface both take ~1.5-4 µs.
ENGINES = ("libigl", "meshlab")

#: points per libigl query: its outputs (index, closest point: 32 B a point) stay ~32 MB
IGL_CHUNK = 1 << 20


def aabb_tree(V, F):
    """libigl's AABB tree of the surface ``(V, F)`` (pass the same arrays to its queries)."""
    import igl

    tree = igl.AABB()
    tree.init(np.ascontiguousarray(V, dtype=np.float64), np.ascontiguousarray(F, dtype=np.int64))
    return tree


def point_sq_distances(P, V, F, tree=None, chunk: int = IGL_CHUNK) -> np.ndarray:
    """Squared distance of every point to the surface ``(V, F)``: libigl's AABB tree, exact
    point-to-triangle distance in double precision.

    Parameters
    ----------
    P : (k, 3) float — the points
    V : (n, 3) float, F : (m, 3) int — the surface (contiguous float64 / int64 avoid a copy)
    tree : :func:`aabb_tree` of ``(V, F)`` (built here when None)
    chunk : points per query (bounds libigl's temporaries)

    Returns
    -------
    (k,) float64
    """
    V, F = np.ascontiguousarray(V, dtype=np.float64), np.ascontiguousarray(F, dtype=np.int64)
    P = np.ascontiguousarray(P, dtype=np.float64)
    tree = aabb_tree(V, F) if tree is None else tree
    out = np.empty(len(P))
    for s0 in range(0, len(P), chunk):
        out[s0:s0 + chunk] = tree.squared_distance(V, F, P[s0:s0 + chunk])[0]
    return out


def _spatial_mesh(V, F):
    """``(V, F)`` renumbered along a space-filling curve (vertices, then faces by their first
    vertex): the same surface, whose nearby faces MeshLab's grid then finds near in memory."""
    order = morton_order(V)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(V))
    Fr = rank[F]
    return V[order], Fr[np.argsort(Fr[:, 0], kind="stable")]


def sample_count(m_a: int, m_b: int, samples_per_face: float = SAMPLES_PER_FACE, max_samples: int | None = MAX_SAMPLES) -> int:
    """Samples per direction for meshes of ``m_a`` and ``m_b`` faces: ``ceil(samples_per_face ×
    max(m_a, m_b))``, at most ``max_samples`` (None: no cap). :func:`sample_surface` raises it to
    the sampled mesh's vertex count."""
    n = int(np.ceil(samples_per_face * max(m_a, m_b)))
    return n if max_samples is None else min(n, int(max_samples))


class _MeshLab:
    """One direction's MeshLab session: the target surface and the sample cloud are handed over
    separately, each as soon as it is known (the cloud's first chunk may go first)."""

    def __init__(self):
        import pymeshlab

        self.pml, self.ms, self.target, self.P, self.first = pymeshlab, pymeshlab.MeshSet(), None, None, None

    def set_target(self, V, F):
        """The surface measured against, renumbered along a space-filling curve (:func:`_spatial_mesh`)."""
        V, F = _spatial_mesh(np.asarray(V, dtype=np.float64), np.asarray(F, dtype=np.int64))
        self.ms.add_mesh(self.pml.Mesh(vertex_matrix=np.ascontiguousarray(V, dtype=np.float64),
                                       face_matrix=np.ascontiguousarray(F, dtype=np.int32)))
        self.target = self.ms.current_mesh_id()

    def set_cloud(self, P, chunk: int = MESHLAB_CHUNK):
        """The samples (k, 3); their first ``chunk`` go to MeshLab now."""
        self.P, self.chunk = P, chunk
        self.first = self._add(0)

    def _add(self, s0):
        self.ms.add_mesh(self.pml.Mesh(vertex_matrix=np.ascontiguousarray(self.P[s0:s0 + self.chunk])))
        return self.ms.current_mesh_id()

    def measure(self, maxdist):
        """(max, mean, RMS, k) of every sample's distance to the target, chunk by chunk."""
        P, chunk = self.P, self.chunk
        h, s1, s2, n = 0.0, 0.0, 0.0, 0
        for s0 in range(0, len(P), chunk):
            mid = self.first if s0 == 0 else self._add(s0)
            k = min(chunk, len(P) - s0)
            # samplenum >= the cloud's vertex count makes MeshLab take every vertex (no random
            # subset), so the result depends only on our seeded samples.
            r = self.ms.get_hausdorff_distance(sampledmesh=mid, targetmesh=self.target, savesample=False,
                                               samplevert=True, sampleedge=False, samplefauxedge=False,
                                               sampleface=False, samplenum=k,
                                               maxdist=self.pml.PureValue(maxdist))
            if int(r["n_samples"]) != k:
                raise RuntimeError(f"pymeshlab measured {r['n_samples']} of {k} samples "
                                   f"(maxdist {maxdist} clipped some)")
            self.ms.set_current_mesh(mid)
            self.ms.delete_current_mesh()
            # pool the chunks: max of maxima, sample-weighted mean and mean square
            h, s1, s2, n = max(h, float(r["max"])), s1 + k * float(r["mean"]), s2 + k * float(r["RMS"]) ** 2, n + k
        if n == len(P) <= chunk:  # one call: MeshLab's own numbers, unchanged by the pooling
            return h, float(r["mean"]), float(r["RMS"]), n
        return h, s1 / n, float(np.sqrt(s2 / n)), n


class _Libigl:
    """One direction's libigl session, with :class:`_MeshLab`'s steps: the target's AABB tree is
    built as soon as the target is known."""

    def set_target(self, V, F):
        self.V, self.F = np.ascontiguousarray(V, dtype=np.float64), np.ascontiguousarray(F, dtype=np.int64)
        self.tree = aabb_tree(self.V, self.F)

    def set_cloud(self, P, chunk: int = IGL_CHUNK):
        self.P, self.chunk = P, min(chunk, IGL_CHUNK)

    def measure(self, maxdist=None):
        """(max, mean, RMS, k) of every sample's distance to the target (no clipping)."""
        d2 = point_sq_distances(self.P, self.V, self.F, self.tree, self.chunk)
        return float(np.sqrt(d2.max())), float(np.sqrt(d2).mean()), float(np.sqrt(d2.mean())), len(d2)


def _session(engine: str):
    if engine not in ENGINES:
        raise ValueError(f"unknown distance engine {engine!r}; known: {list(ENGINES)}")
    return _Libigl() if engine == "libigl" else _MeshLab()


def _one_side(P, V, F, maxdist, chunk: int = MESHLAB_CHUNK, engine: str = ENGINES[0]):
    """Distances of the points ``P`` (k, 3) to the surface ``(V, F)`` by ``engine``, in chunks
    of ``chunk`` points: (max, mean, RMS, k).

    MeshLab wants the points in spatial order (:func:`sample_surface` with ``spatial``; its
    target is renumbered so too): consecutive grid queries then hit the same cells. 10M samples
    at 1M faces took it 2.5 µs each in spatial order, 4.6 µs in vertex / edge / face id order and
    12 µs shuffled. libigl showed no clear difference either way (roller, sofa, latch)."""
    ml = _session(engine)
    ml.set_target(V, F)
    ml.set_cloud(P, chunk)
    return ml.measure(maxdist)


def _direction(Vs, Fs, Vt, Ft, n_samples, seed, maxdist, engine):
    """One direction: seeded samples on ``(Vs, Fs)`` measured against ``(Vt, Ft)``."""
    return _one_side(sample_surface(Vs, Fs, n_samples, seed, spatial=True), Vt, Ft, maxdist, engine=engine)


def _maxdist(Va, Vb) -> float:
    """2 × the diagonal of both meshes' joint bounding box: MeshLab clips nothing."""
    both = np.concatenate([Va, Vb])
    return 2.0 * float(np.linalg.norm(np.ptp(both, axis=0))) + 1e-12


def _pooled(ab, ba, samples_per_face, seed, max_samples, engine) -> dict:
    (h_ab, mean_ab, rms_ab, n_ab), (h_ba, mean_ba, rms_ba, n_ba) = ab, ba
    N = n_ab + n_ba
    return {"hausdorff": max(h_ab, h_ba),
            "rms": float(np.sqrt((n_ab * rms_ab**2 + n_ba * rms_ba**2) / N)),
            "mean": (n_ab * mean_ab + n_ba * mean_ba) / N,
            "h_ab": h_ab, "h_ba": h_ba, "rms_ab": rms_ab, "rms_ba": rms_ba,
            "mean_ab": mean_ab, "mean_ba": mean_ba, "n_samples_ab": n_ab, "n_samples_ba": n_ba,
            "samples_per_face": samples_per_face, "max_samples": max_samples, "seed": seed,
            "distance_engine": engine}


def _worker(role, conn, parent, Va, Fa, samples_per_face, seed, max_samples, engine):
    """One direction in a forked process. It prepares what depends on mesh A alone — ``ab``: A's
    samples (as if B had A's face count) handed to the engine; ``ba``: A as the engine's target
    (libigl: its AABB tree) — then
    waits for ``(Vb, Fb, maxdist)`` (None: nothing to measure) and replies ``("ok", (max, mean,
    RMS, k))`` or ``("error", traceback)``."""
    import traceback

    die_with(parent)  # a worker inside MeshLab / libigl must not outlive a killed parent
    clock = lambda: (time.perf_counter(), time.process_time())  # noqa: E731
    t0 = clock()
    try:
        ml = _session(engine)
        if role == "ab":
            n = sample_count(len(Fa), len(Fa), samples_per_face, max_samples)
            ml.set_cloud(sample_surface(Va, Fa, n, seed, spatial=True))
        else:
            ml.set_target(Va, Fa)
        t1 = clock()
        msg = conn.recv()
        if msg is None:
            return
        Vb, Fb, maxdist = msg
        t2 = clock()
        n_b = sample_count(len(Fa), len(Fb), samples_per_face, max_samples)
        if role == "ab":
            if n_b != n:  # B has more faces than A: more samples than prepared
                ml = _session(engine)
                ml.set_cloud(sample_surface(Va, Fa, n_b, seed, spatial=True))
            ml.set_target(Vb, Fb)
        else:
            ml.set_cloud(sample_surface(Vb, Fb, n_b, seed + 1, spatial=True))
        value = ml.measure(maxdist)
        t3 = clock()
        conn.send(("ok", (value, {"prepare_wall_s": t1[0] - t0[0], "prepare_cpu_s": t1[1] - t0[1],
                                  "wait_s": t2[0] - t1[0], "measure_wall_s": t3[0] - t2[0],
                                  "measure_cpu_s": t3[1] - t2[1]})))
    except EOFError:  # the parent went away
        return
    except BaseException:
        try:
            conn.send(("error", traceback.format_exc()))
        except OSError:  # the parent went away meanwhile
            pass
    finally:
        conn.close()


class PendingDistance:
    """:func:`surface_distance` between a mesh A known now and a mesh B known later.

    With ``workers=2`` both directions' processes are forked at once and do what needs A alone
    while the caller makes B (``swfg.evaluate``: the reconstruction, ~7 CPU-s at 1M faces, on the
    other core): A's samples are drawn and handed to the engine (direction A→B), and A is made
    the engine's target of direction B→A. :meth:`to` then sends B to both and waits. The
    numbers are those of ``surface_distance(Va, Fa, Vb, Fb, ...)`` (tested). With ``workers=1``
    everything happens in :meth:`to`. Use as a context manager: leaving it without :meth:`to`
    (an N.A. reconstruction, an error) stops the workers.

    After :meth:`to` with workers, ``timing`` holds each worker's wall and CPU seconds
    (``{"ab": {...}, "ba": {...}}``: preparing, waiting for B, measuring), else None.
    """

    def __init__(self, Va, Fa, samples_per_face: float = SAMPLES_PER_FACE, seed: int = 0, workers: int = 1,
                 max_samples: int | None = MAX_SAMPLES, engine: str = ENGINES[0]):
        _session(engine)  # an unknown engine fails here, not in a worker
        self.Va, self.Fa = np.asarray(Va, dtype=np.float64), np.asarray(Fa, dtype=np.int64)
        self.samples_per_face, self.seed, self.max_samples = samples_per_face, seed, max_samples
        self.engine = engine
        self.procs, self.timing, self.sent = [], None, False
        if workers > 1:
            import multiprocessing

            ctx = multiprocessing.get_context("fork")  # inherited memory: A is not pickled
            for role in ("ab", "ba"):
                parent, child = ctx.Pipe()
                p = ctx.Process(target=_worker, daemon=True, name=f"swfg-distance-{role}",
                                args=(role, child, os.getpid(), self.Va, self.Fa, samples_per_face, seed,
                                      max_samples, engine))
                p.start()
                child.close()
                self.procs.append((p, parent))

    def to(self, Vb, Fb) -> dict:
        """The distances between A and ``(Vb, Fb)``: the dict of :func:`surface_distance`."""
        Vb, Fb = np.asarray(Vb, dtype=np.float64), np.asarray(Fb, dtype=np.int64)
        maxdist = _maxdist(self.Va, Vb)
        n = sample_count(len(self.Fa), len(Fb), self.samples_per_face, self.max_samples)
        if not self.procs:
            ab = _direction(self.Va, self.Fa, Vb, Fb, n, self.seed, maxdist, self.engine)
            ba = _direction(Vb, Fb, self.Va, self.Fa, n, self.seed + 1, maxdist, self.engine)
        else:
            for p, conn in self.procs:
                if p.is_alive():  # a dead worker's reply says why (EOF below)
                    conn.send((Vb, Fb, maxdist))
            self.sent = True
            (ab, t_ab), (ba, t_ba) = (self._reply(p, conn) for p, conn in self.procs)
            self.close()
            self.timing = {"ab": t_ab, "ba": t_ba}
        return _pooled(ab, ba, self.samples_per_face, self.seed, self.max_samples, self.engine)

    @staticmethod
    def _reply(p, conn):
        try:
            status, value = conn.recv()
        except EOFError:
            raise RuntimeError(f"{p.name} died (exit code {p.join(1) or p.exitcode})") from None
        if status != "ok":
            raise RuntimeError(f"{p.name} failed:\n{value}")
        return value

    def close(self):
        """Stop the workers (idempotent): unless B was sent, they are told there is nothing to
        measure; any still running a second later (one still preparing A's side) is killed."""
        for p, conn in self.procs:
            # never write to a worker that has exited: a process that ran gmsh has SIGPIPE at
            # its default (gmsh.initialize resets it), which would end this process silently
            if not self.sent and p.is_alive():
                try:
                    conn.send(None)
                except OSError:  # it exited just now
                    pass
        for p, conn in self.procs:
            p.join(1.0)
            if p.is_alive():
                p.kill()
                p.join()
            conn.close()
        self.procs = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def surface_distance(Va, Fa, Vb, Fb, samples_per_face: float = SAMPLES_PER_FACE, seed: int = 0,
                     workers: int = 1, max_samples: int | None = MAX_SAMPLES,
                     engine: str = ENGINES[0]) -> dict:
    """Symmetric Hausdorff distance and RMS between meshes A and B (Eq. 4–6).

    Each direction samples one mesh (:func:`sample_surface`: vertices + edges + faces,
    :func:`sample_count` samples: ``samples_per_face × max(m_a, m_b)``, at most ``max_samples``)
    and measures every sample's exact distance to the other mesh's surface: with libigl's AABB
    tree (:func:`point_sq_distances`, the default) or with MeshLab (``engine="meshlab"``:
    ``get_hausdorff_distance`` on the sample cloud, ``maxdist`` = 2 × the diagonal of both
    meshes' joint bounding box, so nothing is clipped). See :data:`ENGINES`.

    Sampling is ours and seeded, not MeshLab's: MeshLab's own sampler draws from one
    process-global generator with no seed parameter, so its result depends on how many
    samplings ran before in the process (verified with pymeshlab 2025.7).

    Precision: MeshLab's point-to-face distance has a floor of a few 1e-8 (relative to the
    coordinates' scale) at rare samples — a mesh against itself gave 2.7e-8 at one of 51,200
    samples on the unit sphere — so ``H < 1e-7`` is "equal" in practice; libigl's is double
    precision.

    Parameters
    ----------
    Va, Vb : (n, 3) float
    Fa, Fb : (m, 3) int
    samples_per_face : samples per direction per face of the larger mesh
    seed : sampling seed (direction A→B uses ``seed``, B→A ``seed + 1``)
    workers : 2 measures the two directions in two forked processes (same result, about half the
        wall time; pymeshlab and libigl's bindings hold the GIL, so Python threads would not help;
        libigl's own threads follow ``IGL_NUM_THREADS``, default: all cores)
    max_samples : cap of the samples per direction (:data:`MAX_SAMPLES`; None: no cap)
    engine : "libigl" or "meshlab" (:data:`ENGINES`)

    Returns
    -------
    dict with ``hausdorff`` (max of both directions), ``rms`` (pooled over both directions'
    samples: sqrt of the sample-weighted mean of squared distances), ``mean`` (pooled),
    one-sided ``h_ab, h_ba, rms_ab, rms_ba, mean_ab, mean_ba``, ``n_samples_ab, n_samples_ba``;
    ``ab`` means samples on A measured to B; ``distance_engine``. Distances are in the meshes'
    units.
    """
    with PendingDistance(Va, Fa, samples_per_face, seed, workers, max_samples, engine) as pending:
        return pending.to(Vb, Fb)


# --------------------------------------------------------------------------------------------
# ground-truth curve metrics


def sample_chains(V, chains, spacing: float = 0.005) -> np.ndarray:
    """Points every ``spacing`` of arc length along vertex chains (both ends included).

    Parameters
    ----------
    V : (n, 3) float
    chains : list of (k,) int vertex chains (k ≥ 2 to contribute)
    spacing : arc-length step

    Returns
    -------
    (s, 3) float64 samples of all chains together
    """
    chains = [np.asarray(c, dtype=np.int64) for c in chains if len(c) >= 2]
    if not chains:
        return np.empty((0, 3))
    V = np.asarray(V, dtype=np.float64)
    a = np.concatenate([c[:-1] for c in chains])
    b = np.concatenate([c[1:] for c in chains])
    seg = np.linalg.norm(V[b] - V[a], axis=1)
    n_seg = np.array([len(c) - 1 for c in chains])
    cid = np.repeat(np.arange(len(chains)), n_seg)
    cum_end = np.cumsum(seg)                       # global arc length at each segment's end
    seg_first = np.r_[0, np.cumsum(n_seg)[:-1]]
    start = cum_end[seg_first] - seg[seg_first]    # global arc length where each chain starts
    length = np.bincount(cid, weights=seg, minlength=len(chains))
    k = np.floor(length / spacing).astype(np.int64) + 1   # samples at 0, h, 2h, ... < L
    k += (length - (k - 1) * spacing) > 1e-12 * max(spacing, 1.0)  # plus the far end
    sc = np.repeat(np.arange(len(chains)), k)
    j = np.arange(k.sum()) - np.repeat(np.cumsum(k) - k, k)
    s_local = np.minimum(j * spacing, length[sc])
    g = start[sc] + s_local
    i = np.searchsorted(cum_end, g, side="left")
    lo, hi = seg_first[sc], seg_first[sc] + n_seg[sc] - 1
    i = np.clip(i, lo, hi)                         # stay inside the sample's own chain
    t = np.clip(np.divide(g - (cum_end[i] - seg[i]), seg[i], out=np.zeros_like(g), where=seg[i] > 0), 0, 1)
    return V[a[i]] * (1 - t[:, None]) + V[b[i]] * t[:, None]


def _pr(pred: np.ndarray, gt: np.ndarray, taus) -> dict:
    out = {"n_pred_samples": int(len(pred)), "n_gt_samples": int(len(gt))}
    if len(gt) == 0:  # nothing to find: every score undefined
        for tau in taus:
            out.update({f"precision@{tau:g}": None, f"recall@{tau:g}": None, f"f1@{tau:g}": None})
        out["chamfer"] = None
        return out
    if len(pred) == 0:  # nothing predicted: recall 0, precision undefined, F1 0 (its limit as R→0)
        for tau in taus:
            out.update({f"precision@{tau:g}": None, f"recall@{tau:g}": 0.0, f"f1@{tau:g}": 0.0})
        out["chamfer"] = None
        return out
    from scipy.spatial import cKDTree

    d_pred = cKDTree(gt).query(pred)[0]   # each predicted sample to the nearest gt sample
    d_gt = cKDTree(pred).query(gt)[0]
    for tau in taus:
        p, r = float((d_pred <= tau).mean()), float((d_gt <= tau).mean())
        out.update({f"precision@{tau:g}": p, f"recall@{tau:g}": r,
                    f"f1@{tau:g}": 2 * p * r / (p + r) if p + r > 0 else 0.0})
    out["chamfer"] = 0.5 * float(d_pred.mean() + d_gt.mean())
    return out


def _chain_length(V, curves) -> float:
    """Summed length of the vertex chains ``c["vertices"]`` of ``curves``."""
    total = 0.0
    for c in curves:
        P = np.asarray(V)[np.asarray(c["vertices"], dtype=np.int64)]
        total += float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum()) if len(P) > 1 else 0.0
    return total


def curve_metrics(V, wf, gt: dict, spacing: float = 0.005, taus=(0.01, 0.02)) -> dict:
    """Precision, recall, F1 and Chamfer distance of a wireframe against ground-truth curves.

    Predicted curves (all the wireframe's curves, as vertex chains) and ground-truth curves are
    sampled every ``spacing`` (:func:`sample_chains`); precision at τ is the fraction of
    predicted samples within τ of a gt sample, recall the fraction of gt samples within τ of a
    predicted sample; Chamfer is the mean of both directions' mean nearest-sample distances.

    Computed against two gt subsets: ``"sharp"`` (curves flagged sharp) and ``"all"`` (every
    non-seam curve). An empty wireframe gives recall 0, F1 0 and precision / Chamfer ``None``
    (undefined), without error; an empty gt subset gives ``None`` throughout.

    Parameters
    ----------
    V : (n, 3) float, the mesh both index
    wf : swfg.wireframe.Wireframe
    gt : ground-truth dict (swfg.groundtruth.read): ``{"curves": [{"vertices", "sharp", "seam"}]}``
    spacing : sampling step (fraction of the bbox diagonal on normalised meshes)
    taus : distance thresholds

    Returns
    -------
    ``{"sharp": {...}, "all": {...}, "spacing": spacing, "taus": [...]}``, each subset with
    ``precision@τ``, ``recall@τ``, ``f1@τ``, ``chamfer``, ``n_pred_samples``, ``n_gt_samples``,
    ``n_gt_curves`` and ``length`` (total length of that subset's curves along their mesh-edge
    chains: the rate-distortion figures and the budget table compare wireframe lengths with it).
    """
    pred = sample_chains(V, [c.vertices for c in wf.curves], spacing)
    curves = gt.get("curves", [])
    out = {"spacing": spacing, "taus": list(taus)}
    for name, sel in (("sharp", [c for c in curves if c.get("sharp")]),
                      ("all", [c for c in curves if not c.get("seam")])):
        g = sample_chains(V, [c["vertices"] for c in sel], spacing)
        out[name] = _pr(pred, g, taus) | {"n_gt_curves": len(sel), "length": _chain_length(V, sel)}
    return out


# --------------------------------------------------------------------------------------------
# timing


def measure(fn, *args, **kwargs):
    """Call ``fn(*args, **kwargs)`` and measure it.

    Returns
    -------
    result : what ``fn`` returned
    timing : ``{"wall_s", "cpu_s", "cpu_percent", "peak_rss_mb"}``; wall from ``perf_counter``,
        CPU from ``process_time`` (all threads of this process) plus the CPU of the child
        processes the call waited for (``RUSAGE_CHILDREN``: SWFG's curvature worker, the
        distance workers), CPU % = 100 · cpu / wall (can exceed 100 with threads or
        workers). ``peak_rss_mb`` is ``getrusage(RUSAGE_SELF).ru_maxrss`` after the call: the
        peak of the *whole process so far*, not of this call alone (the call's own peak is not
        available without sampling); it is an upper bound for the call, and excludes the
        children (their own peak: ``peak_rss_children_mb``, the largest child's, when any ran).
    """
    def children():
        ru = resource.getrusage(resource.RUSAGE_CHILDREN)
        return ru.ru_utime + ru.ru_stime, ru.ru_maxrss

    w0, c0, (k0, _) = time.perf_counter(), time.process_time(), children()
    result = fn(*args, **kwargs)
    k1, child_rss = children()
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0 + (k1 - k0)
    unit = 2**20 if sys.platform == "darwin" else 1024  # ru_maxrss: bytes on macOS, KiB on Linux
    out = {"wall_s": wall, "cpu_s": cpu, "cpu_percent": 100.0 * cpu / wall if wall > 0 else 0.0,
           "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / unit}
    if k1 > k0:
        out["peak_rss_children_mb"] = child_rss / unit
    return result, out
