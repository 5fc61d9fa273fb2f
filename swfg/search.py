"""The patch-count search of SWFG (paper §3.3.1, Fig. 6): schedule, objective and stop rule.

Fig. 6 plots the objective — the Hausdorff distance between the mesh and the surface
reconstructed from each candidate's wireframe — against the proxy count n and takes the n where
the curve flattens. Our reading (:func:`choose`): among the n tried, the **smallest n whose
objective is within** ``tol`` **(relative) of the best value seen**. Unlike "the first n of a
stable run" it never keeps an n worse than one it has seen by more than ``tol`` (the old rule took
n = 106, H 0.0067, on a screw part after seeing n = 82, H 0.0042), and a flat curve picks its
start, not wherever sampling noise happens to make three steps look stable.

The search is cheap because it runs on a **proxy mesh**: the mesh decimated (quadric edge
collapse, :func:`swfg.coarse.coarse_mesh`) to at most ``proxy_faces`` faces, with its own
topology and curvature. For each n tried the caller's ``build(n, warm_start)`` makes the whole SWFG result on
the proxy (a :class:`Candidate`: patches, Alg. 1, features, merged wireframe), warm-started from
the nearest smaller n's VSA partition, and the objective compares the proxy with the surface
reconstructed on it (:func:`hausdorff`: the samples :func:`swfg.evaluate.evaluate` takes, exact
libigl distances, their ``quantile``: 0.99 by default, 1 for the Hausdorff distance of Fig. 6).
The caller then extracts SWFG once at full resolution at the chosen n, warm-started from the
proxy's partition carried over to the mesh (:func:`swfg.coarse.transfer_labels`); with ``confirm`` > 0 also
at a few larger n while the full-resolution objective still improves beyond ``tol``
(:func:`confirm`), each such step costing a full extraction.

Schedule (:func:`search`): a coarse pass over every ``coarse``-th n of the grid, in increasing
order, until the choice has not changed for ``patience`` coarse steps (or the grid ends); then the
grid points between the chosen n and the coarse point before it, since a smaller n may be within
``tol`` too.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import progress
from .params import check, is_number
from .wireframe import pack_curves, unpack_curves

OBJECTIVES = ("hausdorff", "energy")


@dataclass
class SearchParams:
    """The search over the VSA proxy count n (Fig. 6 steps by 3 on Raised; the other values are ours).

    n0, step, n_max : the grid n = n0, n0+step, ... ≤ n_max
    tol : the stop rule's tolerance: the smallest n tried whose objective is within ``tol``
        (relative) of the best value seen is chosen (:func:`choose`). 3 % is above the sampling
        noise of the objective between neighbouring n (a few percent at 4 samples per face)
    coarse, patience : the schedule (:func:`search`): a coarse pass over every ``coarse``-th
        grid n until the choice has not changed for ``patience`` coarse steps, then the grid
        points just below the choice. 3 coarse steps (27 proxies at the defaults) ride out an
        early plateau while the first proxies land on flat faces (a rounded cube: 0.067 for 10–16
        proxies, then down to 0.039 at 31)
    objective : "hausdorff" (Fig. 6: Hausdorff distance of the reconstruction from each
        candidate's wireframe) or "energy" (the L2,1 energy of its patches)
    samples_per_face : surface samples per face for the objective's Hausdorff (modest: the
        search compares candidates; the reported metrics use ≥ 10). 1 (vertices + 5,000 samples
        on a 5,000-face proxy) chose the same n as 4 on the gear, fighter, tap, roller and vase
        stand-ins (with the maximum as the objective) at a quarter of the objective's cost
    quantile : the "hausdorff" objective is this quantile of the distances of both directions'
        samples (1: their maximum, the Hausdorff distance of Fig. 6). On the proxy mesh the
        maximum sits at decimation artefacts that no n changes — the fighter stand-in: the same
        sample, 0.00687, at n = 31, 40, 46 and 55, while the 99th percentile fell from 0.0017 to
        0.0012 — so its curve flattened early (the confirmation took n one or two coarse steps
        higher on 8 of the 12 stand-ins). 0.99 (the 100th largest of 10,000 samples on a
        5,000-face proxy) ignores such samples; against the search with confirmation it gave a
        lower final H on 8 of 15 HexMe parts (geometric mean 0.87x) and on the stand-ins
        (0.91x), at larger n (README); 0.999 kept n closer but H 1.24x worse on the HexMe parts
    proxy_faces : the search runs on the mesh decimated to at most this many faces (None: on
        the mesh itself); the chosen n is then extracted at full resolution. 5000 faces keep the
        CAD features of the stand-ins and HexMe parts (chosen n and final H compared in the
        README) at ~55-85 ms of CPU per candidate. Smaller proxies were tried and not taken:
        3000 faces gave a final H 1.32x worse on the HexMe parts (geometric mean); 4000 faces
        0.89x on the stand-ins and 1.01x on the parts, but per model from 0.16x to 9.8x (tap
        0.0052 -> 0.051; a bridge part stopped at n = 10, H 4.1x) and no fewer candidates
    confirm : full-resolution confirmation (:func:`confirm`): the proxy's choice and then every
        ``coarse``-th larger grid n are extracted and scored on the mesh itself until ``confirm``
        of them in a row leave the choice unchanged (0: the proxy's choice is extracted once and
        taken as it is). The proxy's reconstruction error floor is higher than the mesh's, so
        its curve can flatten a few proxies early; but every confirmation costs a full
        extraction and two full-resolution objectives, so 1 made the search 5.1x SWFG at the
        chosen n (median CPU over the stand-ins, README), against issue 14's 2.5x
    confirm_max : at most this many full-resolution candidates (each costs an extraction and an
        objective; on a smooth torus the objective improves by more than ``tol`` at every n, and
        the walk went on to ``n_max``)
    final_teleports : VSA teleports of the full-resolution extraction of the chosen n (and of
        the confirmations); None: ``vsa.max_teleports``. Its warm start is the proxy's
        partition, teleported on the proxy already; the 4 teleports again at full resolution were
        40-65 % of that extraction's VSA (fighter 118 -> 60 ms without). Without them, on the
        27 meshes of the README's comparison: the same n, and final H 0.95x (stand-ins,
        geometric mean) and 1.01x (HexMe parts); 14 the same, 7 within 1 %, 4 lower by 3-27 %
        and 2 higher (raised 3 %, HexMe i05o_m5 19 %)
    """

    n0: int = 10
    step: int = 3
    n_max: int = 120
    tol: float = 0.03
    coarse: int = 3
    patience: int = 3
    objective: str = "hausdorff"
    samples_per_face: float = 1.0
    quantile: float = 0.99
    proxy_faces: int | None = 5000
    confirm: int = 0
    confirm_max: int = 3
    final_teleports: int | None = 0

    @property
    def label(self) -> str:
        """The objective's name in progress messages ("hausdorff q0.99" for a quantile)."""
        return self.objective + (f" q{self.quantile:g}" if self.objective == "hausdorff" and self.quantile < 1 else "")

    def __post_init__(self):
        for name in ("n0", "step", "n_max", "patience", "coarse"):
            check(getattr(self, name) >= 1, "search", name, getattr(self, name), ">= 1")
        check(self.objective in OBJECTIVES, "search", "objective", self.objective, f"one of {OBJECTIVES}")
        check(is_number(self.tol) and self.tol >= 0, "search", "tol", self.tol, "a number >= 0")
        check(is_number(self.samples_per_face) and self.samples_per_face > 0, "search",
              "samples_per_face", self.samples_per_face, "a number > 0")
        check(is_number(self.quantile) and 0 < self.quantile <= 1, "search", "quantile", self.quantile,
              "in (0, 1]")
        check(self.confirm >= 0, "search", "confirm", self.confirm, ">= 0")
        check(self.confirm_max >= 1, "search", "confirm_max", self.confirm_max, ">= 1")
        check(self.final_teleports is None or self.final_teleports >= 0, "search", "final_teleports",
              self.final_teleports, ">= 0 or null (vsa.max_teleports)")
        check(self.proxy_faces is None or self.proxy_faces >= 100, "search", "proxy_faces",
              self.proxy_faces, ">= 100 or null (no proxy mesh)")


@dataclass
class Candidate:
    """SWFG's result for one proxy count.

    n : VSA proxies asked for
    raw : (m,) int64 VSA labels (the next n's warm start)
    labels : (m,) int64 final patch labels (post-processed and smoothed by Alg. 1)
    curves : list of swfg.wireframe.Curve, sharp flags set
    stats : counts of the feature and merge steps
    stages : wall time of each stage that built it, ``{name_s: seconds}``
    chains : the feature chains (``swfg.merge.Chain``) while the candidate is between its
        features and their merge into ``curves`` (:func:`swfg.pipeline.complete`), else None
    """

    n: int
    raw: np.ndarray
    labels: np.ndarray
    curves: list
    stats: dict
    stages: dict = field(default_factory=dict)
    chains: list | None = None

    # pickled to the search's worker and back: the curves as a few arrays
    def __getstate__(self):
        return {**self.__dict__, "curves": pack_curves(self.curves)}

    def __setstate__(self, state):
        self.__dict__.update(state, curves=unpack_curves(state["curves"]))


# --------------------------------------------------------------------------------------------
# stop rule


def choose(values, tol: float) -> int | None:
    """The stop rule (Fig. 6 reading): the first index whose value is within ``tol`` (relative)
    of the smallest finite value, i.e. ``v <= best + tol · |best|``; None when none is finite.

    ``values`` are in increasing order of n; inf marks N.A. reconstructions (never chosen).
    """
    v = np.asarray(values, dtype=np.float64)
    ok = np.isfinite(v)
    if not ok.any():
        return None
    best = v[ok].min()
    return int(np.flatnonzero(ok & (v <= best + tol * abs(best)))[0])


def settled(values, tol: float, patience: int) -> bool:
    """True when the last ``patience`` values did not change the choice (:func:`choose`) made
    before them: none was a new best far enough below to move it, and the choice is finite."""
    if len(values) <= patience:
        return False
    c = choose(values[:len(values) - patience], tol)
    return c is not None and choose(values, tol) == c


# --------------------------------------------------------------------------------------------
# grid and schedule


def grid(params: SearchParams, n_components: int, m: int) -> range:
    """The proxy counts tried: n0, n0+step, ... ≤ n_max proxies *beyond* the one every mesh
    component needs (so a single-component mesh tries exactly n0, n0+step, ...; a mesh of 100
    separate parts starts at 100 + n0 - 1), never above the face count ``m`` (a tiny mesh still
    gets one n)."""
    extra = n_components - 1
    n_max = min(params.n_max + extra, m)
    return range(min(params.n0 + extra, n_max), n_max + 1, params.step)


def inline(objective):
    """:func:`search`'s ``score`` for an objective computed in this process, when waited for:
    ``objective(candidate) -> float``."""
    return lambda cand: (lambda: (float(objective(cand)), cand))


def search(build, score, params: SearchParams, ns, say=None, ahead: bool = False):
    """Fig. 6 on a coarse-to-fine schedule: build and score candidates, choose by :func:`choose`.

    Parameters
    ----------
    build : callable ``build(n, warm_start) -> Candidate`` (``warm_start``: the raw labels of
        the largest smaller n built so far, or None)
    score : callable ``score(candidate) -> wait``, ``wait() -> (value, candidate)``: the
        objective (lower is better; inf for N.A.) and the candidate as scoring completed it
        (which may add its curves); :func:`inline` for an objective computed when waited for
    params : SearchParams (``tol``, ``coarse``, ``patience``, ``objective`` for messages)
    ns : the proxy counts, increasing (:func:`grid`)
    say : optional ``say(message)`` after every n
    ahead : the scores are computed elsewhere (another process): build each coarse candidate
        while the previous one is scored, so both run at once. When that score settles the
        search, the candidate built ahead is dropped unscored: the same candidates are scored,
        the same n chosen

    Returns
    -------
    chosen : Candidate of the chosen n (the first n when every value is N.A.)
    curve : list of (n, value) for every n tried, in increasing n
    spent : ``{stage: seconds}`` summed over the stages of every candidate scored
    """
    ns = list(ns)
    if not ns:
        raise ValueError("nothing to search: no proxy count in range")
    built, value, spent, waiting, scored = {}, {}, {}, {}, []

    def make(i):  # always here: its warm start is the candidate built before
        lower = [j for j in built if j < i]
        built[i] = build(ns[i], built[max(lower)].raw if lower else None)

    def submit(i):
        waiting[i] = score(built[i])

    def resolve(i):
        value[i], built[i] = waiting.pop(i)()
        for k, t in built[i].stages.items():
            spent[k] = spent.get(k, 0.0) + t
        if say:
            say(f"search: n = {ns[i]}: {len(built[i].curves)} curves, {params.label} {value[i]:.5g}"
                if np.isfinite(value[i]) else f"search: n = {ns[i]}: N.A.")

    def settles(i):  # the coarse value of i stops the coarse pass
        resolve(i)
        scored.append(value[i])
        return settled(scored, params.tol, params.patience)

    pending = None  # ahead: the coarse candidate being scored while the next one is built
    for i in progress.bar(range(0, len(ns), params.coarse), "patch-count search (coarse pass; stops when settled)"):
        make(i)
        if pending is not None:
            stop, pending = settles(pending), None
            if stop:  # built ahead, not needed: dropped unscored
                del built[i]
                break
        submit(i)
        if ahead:
            pending = i
        elif settles(i):
            break
    if pending is not None:  # the grid's last coarse point
        settles(pending)
    # fine pass: the grid points between the coarse choice and the coarse point before it
    tried = sorted(value)
    c = tried[choose([value[j] for j in tried], params.tol) or 0]
    fine = range(max(c - params.coarse + 1, 0), c)
    for i in fine:
        make(i)
        submit(i)
        if not ahead:
            resolve(i)
    for i in fine if ahead else ():
        resolve(i)
    tried = sorted(value)
    pick = tried[choose([value[j] for j in tried], params.tol) or 0]
    return built[pick], [(ns[j], value[j]) for j in tried], spent


def confirm(build, objective, params: SearchParams, n_start: int, ns, warm_start=None, say=None):
    """Full-resolution confirmation of a proxy choice: score ``n_start`` and then every
    ``coarse``-th larger n of ``ns`` on the mesh itself, until ``params.confirm`` values in a row
    leave the choice (:func:`choose`) unchanged, ``params.confirm_max`` candidates are scored or
    the grid ends.

    Parameters
    ----------
    build : callable ``build(n, warm_start) -> Candidate`` at full resolution
    objective : callable ``objective(candidate) -> float`` on the mesh itself
    n_start : the proxy search's choice
    ns : the full-resolution grid (:func:`grid`), increasing
    warm_start : raw labels for ``n_start`` (the proxy's partition carried over,
        :func:`swfg.coarse.transfer_labels`); each later n starts from the previous one's raw labels

    Returns
    -------
    chosen : Candidate, curve : list of (n, value) of every n scored (empty with
    ``params.confirm == 0``: then ``n_start`` is built and nothing is scored)
    """
    if params.confirm == 0:  # the proxy's choice as it is: one extraction, nothing scored
        return build(n_start, warm_start), []
    ns = [n for n in ns if n > n_start][params.coarse - 1::params.coarse]
    todo = ([n_start] + ns)[:params.confirm_max]
    cands, values = [], []
    for n in todo:
        cands.append(build(n, cands[-1].raw if cands else warm_start))
        values.append(float(objective(cands[-1])))
        if say:
            say(f"search: confirm n = {n} at full resolution: {params.label} {values[-1]:.5g}")
        if settled(values, params.tol, params.confirm):
            break
    return cands[choose(values, params.tol) or 0], [(c.n, v) for c, v in zip(cands, values)]


# --------------------------------------------------------------------------------------------
# objectives


def objective(V, F, topo, params: SearchParams, *, ratio_threshold: float, seed: int):
    """The search's objective on the mesh ``(V, F)`` (the proxy mesh, or the mesh itself for a
    confirmation): :func:`hausdorff_objective` or :func:`energy_objective` per ``params.objective``."""
    if params.objective == "energy":
        return energy_objective(topo)
    return hausdorff_objective(V, F, topo, ratio_threshold=ratio_threshold, samples_per_face=params.samples_per_face,
                               seed=seed, quantile=params.quantile)


def hausdorff_objective(V, F, topo, *, ratio_threshold: float, samples_per_face: float, seed: int,
                        quantile: float = 1.0):
    """Fig. 6's objective: the Hausdorff distance between the mesh ``(V, F)`` (for the search:
    the proxy mesh) and the surface reconstructed from a candidate's wireframe on it (same
    reconstruction rule as the evaluation), inf when N.A.; with ``quantile`` < 1 that quantile
    of the sample distances instead of their maximum. Measured by :func:`hausdorff`: the
    evaluation's samples, exact distances without MeshLab."""
    from .reconstruct import reconstruct
    from .wireframe import Wireframe

    cache = {}  # the mesh's own samples and AABB tree: the same for every candidate

    def objective(cand: Candidate) -> float:
        rec = reconstruct(V, F, Wireframe(curves=cand.curves), method="auto",
                          sharp_ratio_threshold=ratio_threshold, topo=topo)
        if rec.status != "ok":
            return float("inf")
        # the argument order of swfg.evaluate.evaluate: each direction's samples are seeded by
        # their position, so the swapped order measured other samples (0.0035311 vs 0.0035349)
        return hausdorff(V, F, rec.V, rec.F, samples_per_face=samples_per_face, seed=seed, quantile=quantile,
                         cache=cache, neighbors=topo.face_neighbors)

    return objective


#: moves of the bound's walk towards each sample (:func:`swfg.closest.near_faces_sq`). On the
#: raised stand-in's candidates the face and its neighbours left ~3,500 of the 10,000 samples
#: with a bound above the 99th percentile, whose exact distance had to be queried; a walk of
#: 16 moves leaves ~110 (of which 103 are the samples the quantile reads), as do 64
WALK_STEPS = 16


def hausdorff(Va, Fa, Vb, Fb, *, samples_per_face: float, seed: int, quantile: float = 1.0,
              cache: dict | None = None, neighbors=None) -> float:
    """Symmetric Hausdorff distance of two meshes on the samples of
    :func:`swfg.metrics.surface_distance` (same count, same seeds, the same libigl distances:
    :func:`swfg.metrics.point_sq_distances`), or a quantile of the pooled distances; no sample
    cap, and everything in this process (the search's proxy meshes are small).

    With ``neighbors`` and meshes of the same face count (a reconstruction keeps the faces of
    its mesh, in order), most samples skip the AABB query: the distance from a sample on face f
    to the other mesh's face f, that face's neighbours and the faces of a short walk towards the
    sample (:func:`swfg.closest.near_faces_sq`) is an upper bound, equal to the exact distance
    for 99.2-99.99 % of the samples of the stand-ins' candidates; the exact distance is queried
    only, largest bounds first, until every sample left has a bound below the order statistics
    the quantile reads. The rest count as 0, which cannot change those order statistics, so the
    value is the same to the last bit (and does not depend on how tight the bound is).

    Parameters
    ----------
    Va, Vb : (n, 3) float
    Fa, Fb : (m, 3) int
    samples_per_face : samples per direction per face of the larger mesh
    seed : A→B uses ``seed``, B→A ``seed + 1``
    quantile : 1 for the maximum (the Hausdorff distance), else this quantile
        (``numpy.quantile``, linear) of both directions' distances pooled
    cache : optional dict kept between calls with the same ``(Va, Fa)``: A's samples and AABB
        tree are made once (the search compares every candidate with the same proxy mesh;
        same distances, ~9 ms less per candidate at 5,000 faces)
    neighbors : optional (m, 3) int face neighbours of ``Fa`` (-1: none), the triangles of the
        bound besides the sample's own face

    Returns
    -------
    float, in the meshes' units
    """
    from .metrics import aabb_tree, point_sq_distances, sample_count, sample_surface, surface_edges

    n = sample_count(len(Fa), len(Fb), samples_per_face, max_samples=None)
    cache = {} if cache is None else cache
    if cache.get("n") != n:
        edges = surface_edges(Fa, len(Va))
        Pa, fa = sample_surface(Va, Fa, n, seed, faces=True, edges=edges)
        cache.update(n=n, Pa=Pa, fa=fa, tree=aabb_tree(Va, Fa), edges=edges)
    Pa, fa, tree = cache["Pa"], cache["fa"], cache["tree"]
    bounded = neighbors is not None and len(Fa) == len(Fb)
    # a reconstruction has the mesh's faces (unless it kept free copies of vertices): its edges too
    same = len(Va) == len(Vb) and np.array_equal(Fa, Fb)
    Pb, fb = (sample_surface(Vb, Fb, n, seed + 1, faces=True, edges=cache["edges"] if same else None) if bounded
              else (sample_surface(Vb, Fb, n, seed + 1), None))
    if not bounded:
        d = np.sqrt(np.concatenate([point_sq_distances(Pa, Vb, Fb), point_sq_distances(Pb, Va, Fa, tree)]))
        return float(d.max() if quantile >= 1 else np.quantile(d, quantile))
    from .closest import near_faces_sq

    Fa, Fb = np.ascontiguousarray(Fa, dtype=np.int64), np.ascontiguousarray(Fb, dtype=np.int64)
    nb = np.ascontiguousarray(neighbors, dtype=np.int64)
    bound = np.sqrt(np.concatenate([near_faces_sq(Pa, np.asarray(Vb, dtype=np.float64), Fb, fa, nb, WALK_STEPS),
                                    near_faces_sq(Pb, np.asarray(Va, dtype=np.float64), Fa, fb, nb, WALK_STEPS)]))
    bound = np.where(np.isnan(bound), np.inf, bound * (1 + 1e-9) + 1e-15)  # beyond either's rounding
    N = len(bound)
    # the largest values the quantile reads: those from its virtual index q (N - 1) up, two more
    # in case numpy's own arithmetic for that index rounds to the other side of an integer
    top = min(N, N - int(np.floor(min(quantile, 1.0) * (N - 1))) + 2)
    # the bounds in decreasing order as far as the rounds read them: those down to the 8 top-th
    # largest (a stable sort of all 15,000 took 1.3 ms a candidate), all of them when needed
    order = _largest_first(bound, max(8 * top, 256))
    desc = bound[order]
    d = np.zeros(N)
    # a first round of twice the values read: the bounds are exact for 99.2-99.99 % of the
    # samples, so it is mostly the last (4x took 1.0 ms of exact queries a candidate, 2x 0.55)
    tree_b, done, upto = None, 0, min(N, max(2 * top, 64))
    while True:  # upto never passes len(order): the first round's 2 top, then desc's searchsorted
        new = order[done:upto]
        ia, ib = new[new < len(Pa)], new[new >= len(Pa)]
        if len(ia):
            tree_b = aabb_tree(Vb, Fb) if tree_b is None else tree_b
            d[ia] = np.sqrt(point_sq_distances(Pa[ia], Vb, Fb, tree_b))
        if len(ib):
            d[ib] = np.sqrt(point_sq_distances(Pb[ib - len(Pa)], Va, Fa, tree))
        done = upto
        kth = np.partition(d[order[:done]], done - top)[done - top]  # top-th largest measured
        if done == N:
            break
        if done == len(order):  # the rounds read past the partial order: all of it
            order = _largest_first(bound, N)
            desc = bound[order]
        if desc[done] <= kth:
            break
        # every sample whose bound exceeds kth is needed (kth only grows); at most twice as many
        upto = min(N, 2 * done, int(np.searchsorted(-desc, -kth, side="left")))
    return float(d.max() if quantile >= 1 else np.quantile(d, quantile))


def _largest_first(x, k: int) -> np.ndarray:
    """The indices of the values of ``x`` at least its ``k``-th largest, in decreasing order of
    value (ties by index): a prefix of ``np.argsort(-x, kind="stable")``, all of it from
    ``k >= len(x)``."""
    if k >= len(x):
        return np.argsort(-x, kind="stable")
    idx = np.flatnonzero(x >= np.partition(x, len(x) - k)[len(x) - k])
    return idx[np.argsort(-x[idx], kind="stable")]


def energy_objective(topo):
    """The L2,1 energy of a candidate's patches (the raw VSA energy would not do: it keeps falling
    by ~2 step/n per step, so it never looks stable before n_max)."""
    from .vsa import energy

    return lambda cand: energy(topo, cand.labels)
