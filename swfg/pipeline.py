"""The SWFG method (paper §3.2 a–d, §3.3; DESIGN.md §5–6): mesh → wireframe.

Stages, with the names used in ``Wireframe.timing["stages"]``:

1. ``curvature_s`` — per-vertex curvature (Eq. 7–9), computed once: the features of every
   candidate partition need it.
2. ``vsa_s`` — patches (§3.3.1): VSA + coplanar merge + alpha separation + boundary relabelling
   (:func:`swfg.patches.patches`) for the fixed or chosen proxy count; ``search_s`` is the whole
   Fig. 6 search (:mod:`swfg.search`: decimation to its proxy mesh, curvature there, every
   candidate and its objective), after which the chosen n is extracted once at full resolution
   (the stages here are that extraction's).
3. ``smooth_s`` — Alg. 1 (§3.3.4) on the patch labels. It runs *before* the features, not after
   the extension as the paper's section order has it: Alg. 1 only moves boundary triangles, so
   nothing before it depends on it, and extensions must join the patch boundaries that end up in
   the wireframe (smoothing afterwards would leave their joins dangling).
   ``straighten_s`` — optional, ours (``boundaries.straighten``, :mod:`swfg.straighten`): each
   non-sharp boundary chain between two junctions becomes the shortest mesh-edge path in the
   band of its two patches, the faces between the paths changing patch.
4. ``crest_s`` — crest lines (§3.3.2) on each patch's interior: the faces with no edge on a patch
   boundary. The interiors of different patches are separated by those boundary strips, so one
   call over their union gives the per-patch lines (a line never crosses from one patch into
   another) at the cost of one pass over the mesh instead of one per patch.
5. ``filter_s`` — the β filter (§3.3.3, Eq. 10–11) with one β per patch, read as DESIGN.md §5.7.
6. ``extension_s`` — endpoint extension (Eq. 12–14, :mod:`swfg.extension`).
7. ``merge_s`` — one wireframe graph (:mod:`swfg.merge`): near-duplicates removed, split at
   junctions and corners, sharp flags (median dihedral, DESIGN.md §6).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from functools import partial

import numpy as np

from . import search as search_mod
from .coarse import coarse_mesh, decimated, nearest_coarse_faces, transfer_labels
from .crest import FeatureParams, crest_lines, filter_beta_per_patch, prepare_crossings
from .curvature import curvature
from .extension import ExtensionParams, extend_endpoints
from .graph import chain_steps
from .merge import EXTENSION, FEATURE, Chain, MergeParams, merge_wireframe, patch_boundary_mask
from .methods import Extraction
from .params import check, is_number
from .patches import PatchParams, moved_faces, patches, smooth_boundaries
from .reconstruct import SHARP_RATIO_THRESHOLD
from .search import Candidate, SearchParams
from .straighten import BoundaryParams, boundary_jaggedness, straighten_boundaries
from .vsa import VSAParams
from .wireframe import SHARP_ANGLE_DEG, Wireframe, classify_sharp

STAGES = ("curvature_s", "vsa_s", "search_s", "smooth_s", "straighten_s", "crest_s", "filter_s", "extension_s",
          "merge_s")


@dataclass
class SWFGParams:
    """Every parameter of SWFG, one dataclass per step (each documented where it is used).

    n_patches : fixed number of VSA proxies (e.g. the paper's Table 1), or None for the search
    seed : seed of everything random (random VSA seeding, the search's surface sampling)
    sharp_angle_deg : a segment is sharp when its median dihedral angle is at least this (30°,
        DESIGN.md §6); the harness sets it from the evaluation's own value
    ratio_threshold : sharp-ratio threshold that picks the reconstruction (paper: 0.3), used by
        the search's objective; the harness sets it from the evaluation's own value
    vsa : :class:`swfg.vsa.VSAParams`; patches : :class:`swfg.patches.PatchParams`;
    search : :class:`swfg.search.SearchParams`; features : :class:`swfg.crest.FeatureParams`;
    extension : :class:`swfg.extension.ExtensionParams`; merge : :class:`swfg.merge.MergeParams`;
    boundaries : :class:`swfg.straighten.BoundaryParams` (ours, default off)
    """

    n_patches: int | None = None
    seed: int = 0
    sharp_angle_deg: float = SHARP_ANGLE_DEG
    ratio_threshold: float = SHARP_RATIO_THRESHOLD
    vsa: VSAParams = field(default_factory=VSAParams)
    patches: PatchParams = field(default_factory=PatchParams)
    search: SearchParams = field(default_factory=SearchParams)
    features: FeatureParams = field(default_factory=FeatureParams)
    extension: ExtensionParams = field(default_factory=ExtensionParams)
    merge: MergeParams = field(default_factory=MergeParams)
    boundaries: BoundaryParams = field(default_factory=BoundaryParams)

    def __post_init__(self):
        n = self.n_patches
        check(n is None or n >= 1, "swfg", "n_patches", n, ">= 1 or null (search)")
        check(self.seed >= 0, "swfg", "seed", self.seed, ">= 0")
        check(is_number(self.sharp_angle_deg) and 0 < self.sharp_angle_deg < 180, "swfg",
              "sharp_angle_deg", self.sharp_angle_deg, "in (0, 180)")
        check(is_number(self.ratio_threshold) and 0 <= self.ratio_threshold <= 1, "swfg",
              "ratio_threshold", self.ratio_threshold, "in [0, 1]")


# --------------------------------------------------------------------------------------------
# the stages after the partition


def _mesh_edge_paths(topo, chains) -> np.ndarray:
    """(len(chains),) bool: every step of the chain is a mesh edge."""
    steps, owner = chain_steps(chains)
    bad = (topo.edge_ids(steps) < 0).astype(np.float64)
    return np.bincount(owner, weights=bad, minlength=len(chains)) == 0


def features(topo, curv, labels, p: SWFGParams, stages: dict):
    """Crest lines of the patch interiors, β-filtered, with joined extensions, as merge chains.

    Returns
    -------
    chains : list of :class:`swfg.merge.Chain`
    stats : counts of each step
    """
    diag = topo.diagonal
    t0 = time.perf_counter()
    on_boundary = patch_boundary_mask(topo, labels)
    strip = on_boundary[topo.face_edges].any(axis=1)
    lines = []
    if p.features.kinds:  # empty: the crest-line stage is off
        lines = [c for c in crest_lines(topo, curv, faces=~strip, kinds=p.features.kinds) if len(c.vertices) >= 2]
    valid = _mesh_edge_paths(topo, [c.vertices for c in lines])
    n_invalid = int((~valid).sum())
    lines = [c for c, ok in zip(lines, valid) if ok]
    t1 = time.perf_counter()
    kept = filter_beta_per_patch(topo, curv, labels, lines, p.features.beta_l_ref)
    t2 = time.perf_counter()
    targets = np.zeros(len(topo.V), dtype=bool)
    targets[topo.edges[on_boundary].ravel()] = True
    kabs = np.maximum(np.abs(curv.k_max), np.abs(curv.k_min))
    e = p.extension
    exts = []
    if e.max_length > 0:  # 0: the extension stage is off
        exts = extend_endpoints(topo, [c.vertices for c in kept], kabs, targets, lam=e.lam,
                                max_length=e.max_length * diag, tangent_length=e.tangent_length * diag,
                                normals=curv.normals)
    by_end = {(x.curve, x.end): x for x in exts if x.joined}
    chains = []
    for i, c in enumerate(kept):
        v, kind = c.vertices, np.full(len(c.vertices) - 1, FEATURE)
        e0, e1 = by_end.get((i, 0)), by_end.get((i, 1))
        if e0 is not None:  # its path runs outwards from v[0]
            v = np.concatenate([e0.vertices[::-1][:-1], v])
            kind = np.concatenate([np.full(len(e0.vertices) - 1, EXTENSION), kind])
        if e1 is not None:
            v = np.concatenate([v, e1.vertices[1:]])
            kind = np.concatenate([kind, np.full(len(e1.vertices) - 1, EXTENSION)])
        chains.append(Chain(vertices=v, edge_kind=kind, strength=c.rms_integral))
    stages.update(crest_s=t1 - t0, filter_s=t2 - t1, extension_s=time.perf_counter() - t2)
    stats = {"n_crest_lines": len(lines) + n_invalid, "n_crest_invalid": n_invalid,
             "n_crest_kept": len(kept), "n_crest_removed_beta": len(lines) - len(kept),
             "n_extensions_tried": len(exts), "n_extensions_joined": len(by_end),
             "n_extensions_dropped": len(exts) - len(by_end)}
    return chains, stats


def partition(topo, p: SWFGParams, n: int, warm_start=None) -> Candidate:
    """SWFG's patches for ``n`` VSA proxies (warm-started from ``warm_start`` raw labels), Alg. 1
    smoothing included: a Candidate without curves yet (:func:`complete`). Its stats say what each
    patch step did (``n_patches_vsa``, ``n_patches_after_merge``, ``n_patches_after_alpha``,
    ``n_faces_relabelled``: :func:`swfg.patches.postprocess`; ``n_faces_smoothed`` by Alg. 1)."""
    t0 = time.perf_counter()
    steps = {}  # what each patch step did (swfg.patches.postprocess), for the ablation
    raw, labels = patches(topo, n, p.vsa, p.patches, warm_start, p.seed, steps)
    t1 = time.perf_counter()
    steps["n_faces_smoothed"] = 0
    if p.patches.smooth:
        before = labels
        labels = smooth_boundaries(topo, labels, keep_angle_deg=p.sharp_angle_deg if p.patches.smooth_keeps_sharp else None)
        steps["n_faces_smoothed"] = moved_faces(before, labels)
    stages = {"vsa_s": t1 - t0, "smooth_s": time.perf_counter() - t1}
    return Candidate(n=n, raw=raw, labels=labels, curves=[], stats=steps, stages=stages)


def with_features(topo, curv, p: SWFGParams, cand: Candidate) -> Candidate:
    """``cand`` (:func:`partition`) with its feature chains (``cand.chains``, :func:`features`),
    after the optional boundary straightening: the part of :func:`complete` before the merge.

    With ``p.boundaries.straighten`` the patch labels are straightened (:mod:`swfg.straighten`)
    **in place**, so the labels saved and drawn as the patches stay the partition the curves
    are the cut of.
    """
    if p.boundaries.straighten:
        t0 = time.perf_counter()
        new, st = straighten_boundaries(topo, cand.labels, band=p.boundaries.band * topo.diagonal,
                                        sharp_angle_deg=p.sharp_angle_deg)
        cand.labels[:] = new
        cand.stats.update(st)
        cand.stages["straighten_s"] = time.perf_counter() - t0
    cand.chains, st = features(topo, curv() if callable(curv) else curv, cand.labels, p, cand.stages)
    cand.stats.update(st)
    return cand


def complete(topo, curv, p: SWFGParams, cand: Candidate, jaggedness: bool = True) -> Candidate:
    """``cand`` (:func:`partition`) with its curves: its features (:func:`with_features`, unless
    done) merged into one wireframe graph with sharp flags; completed in place and returned.
    ``curv``: the mesh's Curvature, or a callable returning it, called only now (a curvature
    computed alongside the patches, :func:`extract`).

    ``cand.stats`` gains the provenance of the curves, one count per step and reason (the
    ablation reads these names): crest lines ``n_crest_lines`` traced → ``n_crest_invalid`` (not
    mesh-edge paths) and ``n_crest_removed_beta`` removed → ``n_crest_kept``; extensions
    ``n_extensions_tried`` → ``n_extensions_joined`` / ``n_extensions_dropped`` (length cap);
    near-duplicate removal of the kept chains (:func:`swfg.merge.remove_near_duplicates`):
    ``dup_dropped_near_boundary``, ``dup_dropped_near_crest``, ``dup_dropped_all_runs`` (summing
    to ``n_chains_dropped``), ``dup_chains_kept``, ``n_duplicate_runs``, ``n_reconnections``, at
    ``dup_tol_used``; ``n_corners``; the straightening's counts (``straighten_*``, when on);
    ``boundary_jaggedness`` (median over non-sharp boundary curves,
    :func:`swfg.straighten.boundary_jaggedness`; not with ``jaggedness`` False, as for the
    search's proxy candidates, whose statistics nothing reads: 1-1.5 ms each on the vase and
    mixer proxies). The final curves per stage are ``by_stage`` /
    ``length_by_stage`` (:func:`swfg.wireframe.compute_stats`). No later step removes curves:
    there is no minimum-length filter in SWFG's merge.
    """
    if cand.chains is None:
        with_features(topo, curv, p, cand)
    curv = curv() if callable(curv) else curv
    t0 = time.perf_counter()
    tol = p.merge.tolerance(topo)
    res = merge_wireframe(topo, cand.labels, cand.chains, tol=tol, min_run=p.merge.dup_min_run * tol,
                          corner_angle=p.merge.corner_angle_deg,
                          corner_window=p.merge.corner_window * topo.diagonal, normals=curv.normals,
                          tol_sharp=p.merge.tolerance_sharp(topo), sharp_angle_deg=p.sharp_angle_deg)
    classify_sharp(res.curves, topo, p.sharp_angle_deg)
    cand.stages["merge_s"] = time.perf_counter() - t0
    cand.stats.update(res.stats, dup_tol_used=tol, dup_tol_sharp_used=p.merge.tolerance_sharp(topo))
    if jaggedness:
        cand.stats.update(boundary_jaggedness(res.curves, topo.V))
    cand.curves, cand.chains = res.curves, None
    return cand


def candidate(topo, curv, p: SWFGParams, n: int, warm_start=None) -> Candidate:
    """The whole SWFG result for ``n`` VSA proxies: :func:`partition`, then :func:`complete`."""
    return complete(topo, curv, p, partition(topo, p, n, warm_start))


def _scored(topo, curv, p: SWFGParams, objective, jaggedness: bool, cand: Candidate):
    """A search candidate completed and its objective: ``(value, candidate)``. ``jaggedness``:
    its statistic too (a candidate on the mesh itself may be the result; on a proxy mesh it is
    not, and the statistic is skipped)."""
    cand = complete(topo, curv, p, cand, jaggedness=jaggedness)
    return float(objective(cand)), cand


def _load_kernels():
    """The compiled kernels (:mod:`swfg.jit`: the module compiled ahead of time, a few ms; without
    it numba's CPU target, ~0.2 s in a fresh process, then a few ms a kernel): loaded while the
    search's decimation runs in its child, not in the first candidate's partition after it."""
    from .npsum import npsum

    npsum(np.zeros(1))


#: the mesh topology's properties the full-resolution extraction after the search computes first
#: when nothing was computed before (as in ``swfg.methods.run`` on bare arrays; the curvature,
#: in its own process, keeps its own): ~80 ms at the vase's 27k faces
FINAL_TOPOLOGY = ("face_centroids", "face_normals", "face_areas", "face_neighbors", "face_adjacency",
                  "face_components", "vertex_faces", "vertex_adjacency", "vertex_normals", "edge_lengths",
                  "dihedral", "diagonal")


def _for_the_final(topo) -> list:
    """Tasks that compute :data:`FINAL_TOPOLOGY` and VSA's flood layout of the mesh: what the
    extraction after the search computes first, for a two-worker extraction to run while it
    waits for its other processes (each a few ms to ~30 ms at 30k faces; a wait overruns by at
    most the task under way, :meth:`swfg.process.Worker.meanwhile`)."""
    from .vsa import flood_layout

    return [partial(getattr, topo, name) for name in FINAL_TOPOLOGY] + [partial(flood_layout, topo)]


def search_patches(V, F, topo, p: SWFGParams, say=None, curv=None, workers: int = 1, decimate=None):
    """The patch-count search (:mod:`swfg.search`, Fig. 6) on the search's proxy mesh
    (``curv``: the mesh's curvature or a callable returning it, reused when the mesh is its own
    proxy). With ``workers`` 2 each candidate's merge and objective are computed in a forked
    worker while the next candidate's patches, crest lines, β filter and extensions are computed
    here (:func:`with_features`; the split nearest to equal halves on the stand-ins' proxy meshes:
    the worker's half was 1.2-1.9x the other's with the β filter and extensions on its side; the
    same candidates and values, :func:`swfg.search.search`'s ``ahead``). ``decimate``: where the
    proxy mesh is decimated (:func:`swfg.coarse.coarse_mesh`).

    Returns
    -------
    chosen : Candidate on the proxy mesh (its ``n`` is the chosen proxy count)
    curve : list of (n, objective) of every n tried
    mesh : (Vs, Fs, topo_s, frame) the proxy mesh the candidates and the objective were computed
        on, and its grid frame (:func:`swfg.coarse.coarse_mesh`)
    """
    from .process import Worker

    s = p.search
    Vs, Fs, frame, ts = coarse_mesh(V, F, s.proxy_faces, "search proxy", meanwhile=_load_kernels, decimate=decimate)
    ts = topo if ts is None else ts
    # the features of every proxy candidate need it; computed once (in a child beside the first
    # candidate's partition it saved nothing: three processes then share the two cores)
    cs = (curv() if callable(curv) else curv) if curv is not None and ts is topo else curvature(ts)
    objective = search_mod.objective(Vs, Fs, ts, s, ratio_threshold=p.ratio_threshold, seed=p.seed)
    ns = search_mod.grid(s, int(ts.face_components.max()) + 1, len(Fs))
    with Worker(_scored, ts, cs, p, objective, ts is topo, fork=workers > 1) as scorer:
        if ts is not topo:  # what the decimation's wait left, and the map the proxy's labels take
            scorer.meanwhile(_for_the_final(topo) + [partial(nearest_coarse_faces, ts, topo, frame)])
        chosen, curve, _ = search_mod.search(lambda n, warm: with_features(ts, cs, p, partition(ts, p, n, warm)),
                                             scorer.submit, s, ns, say, ahead=scorer.forked)
    return chosen, curve, (Vs, Fs, ts, frame)


# --------------------------------------------------------------------------------------------
# entry point


#: a two-worker search gives up on its second process's curvature at the lowest priority, and
#: computes it itself, when that process gets less than this share of a core while waited for
#: (:class:`swfg.process.Starved`; a SCHED_IDLE process on cores others keep busy gets ~0)
STARVED_SHARE = 0.1


def _curvature_with_crossings(topo, kinds, lowest: bool = False):
    """The mesh's curvature with every edge's crest crossings (all the features stage reads of
    it before the patches are known), as a background worker computes it.

    ``lowest``: at the lowest CPU priority (:func:`swfg.process.lowest_priority`, irreversible,
    so only as a second process's last job)."""
    if lowest:
        from .process import lowest_priority

        lowest_priority()
    curv = curvature(topo)
    prepare_crossings(topo, curv, kinds)
    return curv


def _with_topology(topo, fn, *args):
    """``fn(topo, *args)``: a job of a two-worker extraction's second process, which has the
    mesh's topology from its fork."""
    return fn(topo, *args)


def _decimated(topo, frame, target):
    """The search proxy's decimation (:func:`swfg.coarse.decimated`) of the mesh ``topo``."""
    return decimated(topo.V, topo.F, frame, target)


def extract(V, F, params: SWFGParams, topo, say=None, workers: int = 1) -> Extraction:
    """SWFG on a validated, normalised mesh (the common extractor interface, :mod:`swfg.methods`).

    Parameters
    ----------
    V : (n, 3) float, F : (m, 3) int — normalised (bounding-box diagonal 1)
    params : SWFGParams
    topo : Topology of (V, F)
    say : optional ``say(message)`` called after every stage (and every n of the search)
    workers : 2: the mesh's curvature (and its crest crossings) is computed in a forked process
        on a second core while the patches (or the search on its proxy mesh) are computed, which
        needs no curvature of the mesh; the same result. ``curvature_s`` is then that process's
        time, spent beside ``vsa_s`` / ``search_s``, and the measured CPU includes it. With the
        search, that process first decimates the search's proxy mesh, which the search waits
        for (a child of its own, forked beside the curvature, made the search 2-4 % slower on
        four stand-ins: one more fork and exit, and the two sharing the cores). That process
        then keeps fast_simplification's never-freed arrays while it computes the curvature:
        its peak (VmHWM) on the latch stand-in, 61k faces, 109-111 -> 127-128 MB. Beside a
        search on a proxy it computes the curvature at the lowest CPU priority, unless other
        work takes every core (:func:`swfg.process.cores_taken`): the search's two processes
        come first. When it then gets no CPU while it is waited for, this process computes the
        curvature itself. While the decimation runs, this process computes the mesh topology
        the extraction after the search reads (:func:`_for_the_final`).

    Returns
    -------
    Extraction: the wireframe (``stats``: per-stage counts; ``timing["stages"]``: per-stage wall
    times), the final patch labels, the search curve (None for a fixed n; its values are the
    objective on the search's proxy mesh, :func:`search_patches`) and the proxy count.
    """
    p = params
    say = say or (lambda msg: None)
    stages = dict.fromkeys(STAGES, 0.0)
    if workers > 1:
        from .process import Starved, Worker, cores_taken

        with Worker(_with_topology, topo) as bg:
            jobs = {}

            def start_curvature(beside_search=False):
                if "curvature" not in jobs:
                    # beside a search on its proxy, at the lowest priority: the search's two
                    # processes need both cores, and the extraction after it reads the curvature
                    # only once its patches are made (at the same priority the three processes
                    # shared the cores for the search's first ~0.25 s: its scorer's first two jobs
                    # waited ~25 ms each). Not when other work takes every core: the curvature
                    # would get no CPU, and this process would compute it again after its wait
                    # (vase beside two CPU-bound processes on this 2-core machine: 1.6-2.3 s at
                    # the same priority, 2.1-2.6 s at the lowest). Not in place (a daemonic
                    # process): that is this process
                    jobs["lowest"] = beside_search and bg.forked and not cores_taken(2)
                    jobs["curvature"] = bg.submit(_curvature_with_crossings, p.features.kinds, jobs["lowest"])

            def decimate(frame, target):  # the proxy's first decimation, then the curvature
                if "curvature" in jobs:  # a retry at another size: in a child of its own
                    return None
                wait = bg.submit(_decimated, frame, target)
                start_curvature(beside_search=True)
                return wait

            def curv():  # waited for once the patches need it
                start_curvature()
                if "value" not in jobs:
                    try:
                        jobs["value"] = jobs["curvature"](starved=STARVED_SHARE if jobs["lowest"] else None)
                        stages["curvature_s"] = bg.timing["wall_s"]
                        say(f"curvature (alongside): {len(V)} vertices, {stages['curvature_s']:.2f} s")
                    except Starved as exc:  # other processes have the cores: computed here after all
                        bg.close()
                        t0 = time.perf_counter()
                        jobs["value"] = _curvature_with_crossings(topo, p.features.kinds)
                        stages["curvature_s"] = time.perf_counter() - t0
                        say(f"curvature: {len(V)} vertices, {stages['curvature_s']:.2f} s ({exc})")
                return jobs["value"]

            if p.n_patches is not None:
                start_curvature()
            else:  # while the search's decimation runs: in the search's waits for its scorer they
                bg.meanwhile(_for_the_final(topo))  # overran them (latch, roller 11-15 % slower)
            return _extract(V, F, p, topo, say, stages, curv, workers, decimate)
    t0 = time.perf_counter()
    curv = curvature(topo)
    stages["curvature_s"] = time.perf_counter() - t0
    say(f"curvature: {len(V)} vertices, {stages['curvature_s']:.2f} s")
    return _extract(V, F, p, topo, say, stages, curv)


def _extract(V, F, p: SWFGParams, topo, say, stages, curv, workers: int = 1, decimate=None) -> Extraction:
    """:func:`extract` after the curvature is started (``curv``: a Curvature, or a callable
    returning it; ``decimate``: :func:`search_patches`')."""
    t0 = time.perf_counter()
    if p.n_patches is not None:
        best, curve = candidate(topo, curv, p, p.n_patches), None
        stages.update(best.stages)
    else:
        chosen, curve, (_, _, proxy_topo, frame) = search_patches(V, F, topo, p, say, curv, workers, decimate)
        # the chosen n (with confirm > 0 larger ones too, while they improve) at full resolution,
        # warm-started from the proxy's partition
        s = p.search
        objective = search_mod.objective(V, F, topo, s, ratio_threshold=p.ratio_threshold, seed=p.seed)
        ns = search_mod.grid(s, int(topo.face_components.max()) + 1, len(F))
        if proxy_topo is topo and s.confirm == 0:  # searched on the mesh itself: nothing to redo
            best, confirmed = chosen, []
        else:
            warm = transfer_labels(proxy_topo, chosen.raw, topo, frame)
            pf = p if s.final_teleports is None else replace(p, vsa=replace(p.vsa, max_teleports=s.final_teleports))
            best, confirmed = search_mod.confirm(lambda n, w: candidate(topo, curv, pf, n, w), objective, s,
                                                 chosen.n, ns, warm, say)
        # the chosen extraction's own stages; everything else (proxy search, the other
        # confirmations, every objective) is the search
        stages.update(best.stages)
        stages["search_s"] = time.perf_counter() - t0 - sum(best.stages.values())
    n_patches = int(best.labels.max()) + 1
    say(f"patches: {n_patches} (from {best.n} proxies), Alg. 1 smoothing {stages['smooth_s']:.2f} s"
        + (f", search over {len(curve)} counts {stages['search_s']:.2f} s" if curve else ""))
    st = best.stats
    say(f"features: {st['n_crest_lines']} crest lines, {st['n_crest_kept']} kept by beta, "
        f"{st['n_extensions_joined']} extensions joined, {st['n_extensions_dropped']} dropped")
    wf = Wireframe(curves=best.curves, stats=dict(st), timing={"stages": stages})
    if curve is not None:
        wf.stats["search_confirmed"] = [[int(n), h if np.isfinite(h) else None] for n, h in confirmed]
    search_curve = None if curve is None else [(n, h if np.isfinite(h) else None) for n, h in curve]
    return Extraction(wireframe=wf, labels=best.labels, search_curve=search_curve, n_proxies=best.n)
