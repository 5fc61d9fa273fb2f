"""The SWFG pipeline (paper §3.2 a–d, §3.3; DESIGN.md §5–6): mesh → wireframe.

Stages, with the names used in ``Wireframe.timing["stages"]``:

1. ``curvature_s`` — per-vertex curvature (Eq. 7–9), computed once: the features and the search's
   objective both need it.
2. ``vsa_s`` / ``search_s`` — patches (§3.3.1): VSA + merge + alpha separation + boundary
   relabelling (:func:`swfg.vsa.partition`), with a fixed patch count or the Fig. 6 search, whose
   objective is the Hausdorff distance of the reconstruction from the wireframe each partition
   gives (``search_s`` is the time spent in that objective, ``vsa_s`` the rest).
3. ``smooth_s`` — Alg. 1 (§3.3.4) on the patch labels. It runs *before* the features, not after
   the extension as the paper's section order has it: Alg. 1 only moves boundary triangles, so
   nothing before it depends on it, and extensions must join the patch boundaries that end up in
   the wireframe (smoothing afterwards would leave their joins dangling).
4. ``crest_s`` — crest lines (§3.3.2) on each patch's interior: the faces with no edge on a patch
   boundary. The interiors of different patches are separated by those boundary strips, so one
   call over their union gives the per-patch lines (a line never crosses from one patch into
   another) at the cost of one pass over the mesh instead of one per patch.
5. ``filter_s`` — the β filter (§3.3.3, Eq. 10–11) with one β per patch, read as DESIGN.md §5.7.
6. ``extension_s`` — endpoint extension (Eq. 12–14, :mod:`swfg.extension`).
7. ``merge_s`` — one wireframe graph (:mod:`swfg.merge`): near-duplicates removed, split at
   junctions and corners, sharp flags (median dihedral, DESIGN.md §6), statistics.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time
import typing
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import wireframe as wfm
from .mesh import Topology

STAGES = ("curvature_s", "vsa_s", "search_s", "smooth_s", "crest_s", "filter_s", "extension_s", "merge_s")
OBJECTIVES = ("hausdorff", "energy")


@dataclass
class SWFGParams:
    """Every parameter of SWFG, with the paper's values where it gives them.

    Lengths are fractions of the bounding-box diagonal (the mesh is normalised, DESIGN.md §3).

    Patches (§3.3.1; :class:`swfg.vsa.VSAParams`)
    ----------------------------------------------
    n_patches : fixed number of VSA proxies (e.g. the paper's Table 1), or None for the search
    seed : seed of everything random (random VSA seeding, the search's surface sampling)
    seeding : VSA seeding, "hierarchical" | "incremental" | "random"
    vsa_max_iter : Lloyd iteration cap
    merge_angle_deg : merge adjacent patches whose proxies differ by less (paper: "merge"; 10°)
    alpha : normal-variance threshold of Eq. 1–2 for additional separation (paper: 0.03)
    separation_factor : the separation may raise the patch count to at most this many times the
        count before it, worst patches first (None: split until every patch is below alpha). The
        unbounded rule turns the tap's 22 proxies into 528 patches and the vase's 35 into 291,
        which the paper's Table 1 (22, 35) and Fig. 5 (32 segments on the tap) rule out.
    relabel : boundary relabelling by Eq. 3
    search_n0, search_step, search_n_max : the search tries n = n0, n0+step, ... ≤ n_max
        (Fig. 6 steps by 3 on Raised)
    search_tol, search_patience : stop once the objective's relative change stays below tol for
        ``patience`` steps; the first n of that stable run is kept. The defaults (3 %, 3 steps)
        ride out the few-percent sampling noise of the Hausdorff and an early plateau while the
        first proxies land on flat faces (a rounded cube: 0.067 for 10–16 proxies, then down to
        0.039 at 31 proxies, where it settles)
    search_objective : "hausdorff" (Fig. 6: Hausdorff distance of the reconstruction from the
        wireframe of each partition) or "energy" (the L2,1 energy; much faster)
    search_samples_per_face : surface samples per face for the search's Hausdorff (modest: the
        search compares partitions; the reported metrics use ≥ 10)

    Features (§3.3.2–3.3.3)
    -----------------------
    crest_kinds : crest-line kinds traced, ("ridge", "valley")
    beta_l_ref : β-filter reading (DESIGN.md §5.7): keep a line iff ∫C_r ds ≥ β_patch · l_ref

    Extension (Eq. 12–14)
    ---------------------
    lam : λ of Eq. 12, weight of the curvature term against the direction term. The paper gives
        no value ("used to control the weight of the two terms for different meshes"); 0.5
        weighs them equally: on a weak feature the curvature term steers, elsewhere the curve's
        own direction does, as §3.3.3 describes. Also accepted as ``lambda``.
    ext_max_length : length cap of one extension; an extension that has not joined another curve
        or a patch boundary by then is dropped
    ext_tangent_length : length over which the curve's end tangent t_avg is averaged

    Merge (§3.3.4)
    --------------
    dup_tol : two curves closer than this are the same curve (a crest line along a fillet
        doubling the patch boundary through it) ...
    dup_tol_edges : ... raised to this many mean edge lengths on coarse meshes, where the
        2-ring curvature stencil makes crest lines appear a couple of edges off a sharp boundary
    dup_min_run : a near stretch counts as doubling when at least ``dup_min_run · tol`` long
        (shorter ones are curves meeting)
    corner_angle_deg, corner_window : a curve is split where it turns by at least this angle over
        this length on either side

    Classification (§3.3.1, DESIGN.md §6)
    -------------------------------------
    sharp_angle_deg : a segment is sharp when its median dihedral angle is at least this (30°)
    ratio_threshold : sharp-ratio threshold that picks the reconstruction (paper: 0.3); used by the
        search's objective
    """

    n_patches: int | None = None
    seed: int = 0
    seeding: str = "hierarchical"
    vsa_max_iter: int = 30
    merge_angle_deg: float = 10.0
    alpha: float = 0.03
    separation_factor: float | None = 2.0
    relabel: bool = True
    search_n0: int = 10
    search_step: int = 3
    search_n_max: int = 120
    search_tol: float = 0.03
    search_patience: int = 3
    search_objective: str = "hausdorff"
    search_samples_per_face: float = 4.0
    crest_kinds: tuple = ("ridge", "valley")
    beta_l_ref: float = 0.05
    lam: float = 0.5
    ext_max_length: float = 0.1
    ext_tangent_length: float = 0.02
    dup_tol: float = 0.01
    dup_tol_edges: float = 2.5
    dup_min_run: float = 3.0
    corner_angle_deg: float = 60.0
    corner_window: float = 0.02
    sharp_angle_deg: float = 30.0
    ratio_threshold: float = 0.3

    def __post_init__(self):
        if self.n_patches is not None and self.n_patches < 1:
            raise ValueError(f"n_patches must be >= 1 or None, got {self.n_patches}")
        if self.search_objective not in OBJECTIVES:
            raise ValueError(f"search_objective must be one of {OBJECTIVES}, got {self.search_objective!r}")
        if not 0.0 <= self.lam <= 1.0:
            raise ValueError(f"lam (λ of Eq. 12) must be in [0, 1], got {self.lam}")
        self.crest_kinds = tuple(self.crest_kinds)
        for name in ("alpha", "beta_l_ref", "ext_max_length", "ext_tangent_length", "dup_tol",
                     "dup_tol_edges", "dup_min_run", "corner_window", "search_tol", "search_samples_per_face"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        self.vsa_params()  # VSAParams validates seeding, counts

    @classmethod
    def from_dict(cls, d: dict | None = None) -> "SWFGParams":
        """Parameters from a partial dict (missing keys take the defaults).

        Raises ValueError naming unknown keys (with the valid ones) and values of the wrong type.
        ``lambda`` is accepted for ``lam``.
        """
        if isinstance(d, cls):
            return d
        d = dict(d or {})
        if "lambda" in d:
            if "lam" in d:
                raise ValueError("give λ as either 'lam' or 'lambda', not both")
            d["lam"] = d.pop("lambda")
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(d) - set(names))
        if unknown:
            raise ValueError(f"unknown SWFG parameter(s) {unknown}; valid: {names}")
        hints = typing.get_type_hints(cls)
        return cls(**{k: _coerce(k, v, hints[k]) for k, v in d.items()})

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["crest_kinds"] = list(self.crest_kinds)
        return d

    def vsa_params(self):
        from .vsa import VSAParams

        return VSAParams(seeding=self.seeding, seed=self.seed, max_iter=self.vsa_max_iter,
                         merge_angle_deg=self.merge_angle_deg, alpha=self.alpha,
                         separation_factor=self.separation_factor, relabel=self.relabel,
                         smooth=False, n0=self.search_n0, step=self.search_step, n_max=self.search_n_max,
                         search_tol=self.search_tol, patience=self.search_patience)


def _coerce(name, value, hint):
    """Check/convert one parameter value against its annotation (int, float, bool, str,
    ``int | None``, tuple of str)."""
    args = typing.get_args(hint)
    if type(None) in args:
        if value is None:
            return None
        hint = next(a for a in args if a is not type(None))
    bad = ValueError(f"parameter {name!r} must be {getattr(hint, '__name__', hint)}, got {value!r}")
    if hint is bool:
        if isinstance(value, (bool, np.bool_)):
            return bool(value)
        raise bad
    if hint is int:
        if isinstance(value, (bool, np.bool_)):
            raise bad
        if isinstance(value, (int, np.integer)) or (isinstance(value, float) and value.is_integer()):
            return int(value)
        raise bad
    if hint is float:
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise bad
        return float(value)
    if hint is str:
        if isinstance(value, str):
            return value
        raise bad
    if hint is tuple:
        if isinstance(value, str):
            value = [value]
        if isinstance(value, (list, tuple)) and all(isinstance(x, str) for x in value):
            return tuple(value)
        raise bad
    return value


# --------------------------------------------------------------------------------------------
# stages after the partition


class _Timer:
    def __init__(self):
        self.stages = {k: 0.0 for k in STAGES}

    def add(self, name, t0):
        self.stages[name] += time.perf_counter() - t0
        return time.perf_counter()


def _line_patches(topo, labels, lines) -> np.ndarray:
    """(len(lines),) the patch holding most of each line's vertices."""
    vf = topo.vertex_faces
    vlab = labels[vf.indices[vf.indptr[:-1]]]  # the label of one face around each vertex
    ids = np.repeat(np.arange(len(lines)), [len(c.vertices) for c in lines])
    lab = vlab[np.concatenate([c.vertices for c in lines])]
    k = int(labels.max()) + 1
    keys, counts = np.unique(ids * k + lab, return_counts=True)
    order = np.lexsort((-counts, keys // k))
    first = np.unique(keys[order] // k, return_index=True)[1]
    return (keys[order][first] % k).astype(np.int64)


def _patch_betas(topo, curv, labels) -> np.ndarray:
    """(k,) β of Eq. 10 per patch: the mean RMS curvature (Eq. 11) over the vertices of the patch's
    faces — :func:`swfg.crest.beta` of each patch's vertex set, for all patches in one pass."""
    from .curvature import rms_curvature

    n, k = len(topo.V), int(labels.max()) + 1
    keys = np.unique(np.repeat(labels, 3) * n + topo.F.ravel())  # (patch, vertex) pairs
    lab, verts = keys // n, keys % n
    cr = rms_curvature(curv)
    return np.bincount(lab, weights=cr[verts], minlength=k) / np.maximum(np.bincount(lab, minlength=k), 1)


def _mesh_edge_paths(topo, chains) -> np.ndarray:
    """(len(chains),) bool: every step of the chain is a mesh edge."""
    from .merge import chain_steps

    steps, owner = chain_steps(chains)
    bad = (topo.edge_ids(steps) < 0).astype(np.float64)
    return np.bincount(owner, weights=bad, minlength=len(chains)) == 0


def features(topo, curv, labels, p: SWFGParams, timer: _Timer | None = None):
    """Crest lines of the patch interiors, β-filtered, with joined extensions, as merge chains.

    Returns
    -------
    chains : list of :class:`swfg.merge.Chain`
    stats : counts of each step
    """
    from .crest import crest_lines, filter_beta
    from .extension import extend_endpoints
    from .merge import EXTENSION, FEATURE, Chain, patch_boundary_mask

    timer = timer or _Timer()
    diag = topo.diagonal
    t0 = time.perf_counter()
    on_boundary = patch_boundary_mask(topo, labels)
    strip = on_boundary[topo.face_edges].any(axis=1)
    lines = [c for c in crest_lines(topo, curv, faces=~strip, kinds=p.crest_kinds) if len(c.vertices) >= 2]
    valid = _mesh_edge_paths(topo, [c.vertices for c in lines])
    n_invalid = int((~valid).sum())
    lines = [c for c, ok in zip(lines, valid) if ok]
    t0 = timer.add("crest_s", t0)
    kept = []
    if lines:
        patch = _line_patches(topo, labels, lines)
        betas = _patch_betas(topo, curv, labels)
        for q in np.unique(patch):
            group = [lines[i] for i in np.flatnonzero(patch == q)]
            kept += filter_beta(group, betas[q], p.beta_l_ref, diagonal=diag)
    t0 = timer.add("filter_s", t0)
    targets = np.zeros(len(topo.V), dtype=bool)
    targets[topo.edges[on_boundary].ravel()] = True
    kabs = np.maximum(np.abs(curv.k_max), np.abs(curv.k_min))
    exts = extend_endpoints(topo, [c.vertices for c in kept], kabs, targets, lam=p.lam,
                            max_length=p.ext_max_length * diag, tangent_length=p.ext_tangent_length * diag,
                            normals=curv.normals)
    by_end = {(e.curve, e.end): e for e in exts if e.joined}
    chains = []
    for i, c in enumerate(kept):
        v, kind = c.vertices, np.full(len(c.vertices) - 1, FEATURE)
        e0, e1 = by_end.get((i, 0)), by_end.get((i, 1))
        if e0 is not None:  # its path runs outwards from v[0]
            v, kind = np.r_[e0.vertices[::-1][:-1], v], np.r_[np.full(len(e0.vertices) - 1, EXTENSION), kind]
        if e1 is not None:
            v, kind = np.r_[v, e1.vertices[1:]], np.r_[kind, np.full(len(e1.vertices) - 1, EXTENSION)]
        chains.append(Chain(vertices=v, edge_kind=kind, strength=c.rms_integral))
    timer.add("extension_s", t0)
    stats = {"n_crest_lines": len(lines) + n_invalid, "n_crest_invalid": n_invalid,
             "n_crest_kept": len(kept), "n_extensions_joined": len(by_end),
             "n_extensions_dropped": len(exts) - len(by_end)}
    return chains, stats


def wireframe_from_labels(topo, curv, labels, p: SWFGParams, timer: _Timer | None = None):
    """Features + merge on smoothed patch labels → (curves with sharp flags, stats)."""
    from .merge import merge_wireframe

    timer = timer or _Timer()
    chains, stats = features(topo, curv, labels, p, timer)
    t0 = time.perf_counter()
    diag = topo.diagonal
    tol = max(p.dup_tol * diag, p.dup_tol_edges * float(topo.edge_lengths.mean()))
    res = merge_wireframe(topo, labels, chains, tol=tol, min_run=p.dup_min_run * tol,
                          corner_angle=p.corner_angle_deg, corner_window=p.corner_window * diag,
                          normals=curv.normals)
    wfm.classify_sharp(res.curves, topo, p.sharp_angle_deg)
    timer.add("merge_s", t0)
    stats.update(res.stats, dup_tol_used=tol)
    return res.curves, stats


# --------------------------------------------------------------------------------------------
# entry points


def extract_full(V, F, params=None, topo: Topology | None = None, progress=None):
    """Run SWFG; return the wireframe, the patch labels and the partition.

    Parameters
    ----------
    V : (n, 3) float, validated and normalised (bounding-box diagonal 1)
    F : (m, 3) int
    params : dict (partial; see :class:`SWFGParams`), SWFGParams or None
    topo : Topology of (V, F), reused when given
    progress : optional callable ``progress(message: str)`` called after every stage

    Returns
    -------
    wf : Wireframe (``method="swfg"``; ``stats`` has ``n_patches``, the search curve and the
        per-stage counts; ``timing["stages"]`` the per-stage wall times)
    labels : (m,) int64 smoothed patch label of each face
    partition : swfg.vsa.Partition (before smoothing; ``search_curve`` has None where the
        reconstruction was N.A.)
    """
    from .curvature import curvature
    from .patches import smooth_boundaries
    from .vsa import partition as vsa_partition

    p = SWFGParams.from_dict(params)
    say = progress or (lambda msg: None)
    t_start = time.perf_counter()
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    if topo is None:
        topo = Topology(V, F)
    elif len(topo.V) != len(V) or len(topo.F) != len(F):
        raise ValueError("topo does not belong to (V, F)")
    timer = _Timer()
    t0 = time.perf_counter()
    curv = curvature(topo)
    timer.add("curvature_s", t0)
    say(f"curvature: {len(V)} vertices, {timer.stages['curvature_s']:.2f} s")

    cache = {}
    objective = None
    if p.n_patches is None and p.search_objective == "hausdorff":
        objective = _hausdorff_objective(V, F, topo, curv, p, cache, timer, say)
    t0 = time.perf_counter()
    part = vsa_partition(topo, n_patches=p.n_patches, params=p.vsa_params(), objective=objective)
    timer.stages["vsa_s"] += time.perf_counter() - t0 - timer.stages["search_s"]
    part.search_curve = [(int(n), float(h) if np.isfinite(h) else None) for n, h in part.search_curve]
    say(f"patches: {part.n_patches} (from {part.n_proxies} proxies), {timer.stages['vsa_s']:.2f} s"
        + (f", search {timer.stages['search_s']:.2f} s over {len(part.search_curve)} counts"
           if part.search_curve else ""))

    t0 = time.perf_counter()
    labels = smooth_boundaries(topo, part.labels)
    timer.add("smooth_s", t0)
    say(f"smoothing (Alg. 1): {int(labels.max()) + 1} patches, {timer.stages['smooth_s']:.2f} s")
    key = labels.tobytes()
    if key in cache:  # the search built this partition's wireframe: reuse it and its stage times
        curves, stats, built = cache[key]
        for k in ("crest_s", "filter_s", "extension_s", "merge_s"):
            timer.stages[k] += built[k]
    else:
        curves, stats = wireframe_from_labels(topo, curv, labels, p, timer)
    say(f"features: {stats['n_crest_lines']} crest lines, {stats['n_crest_kept']} kept by beta, "
        f"{stats['n_extensions_joined']} extensions joined, {stats['n_extensions_dropped']} dropped")
    wf = wfm.Wireframe(curves=curves, method="swfg", params=p.to_dict(), mesh=wfm.mesh_info(V, F))
    wf.stats.update(stats, n_patches=int(labels.max()) + 1, n_proxies=int(part.n_proxies),
                    search_curve=[list(x) for x in part.search_curve])
    wfm.compute_stats(wf, V)
    total = time.perf_counter() - t_start
    wf.timing = {"total_s": total, "stages": dict(timer.stages, total_s=total)}
    say(f"merge: {wf.stats['n_curves']} curves ({wf.stats['n_sharp']} sharp, ratio "
        f"{wf.stats['sharp_ratio']:.2f}), {wf.stats['n_junctions']} junctions, "
        f"{wf.stats['n_open_endpoints']} open endpoints; total {total:.2f} s")
    return wf, labels, part


def extract(V, F, params=None, topo: Topology | None = None) -> wfm.Wireframe:
    """SWFG wireframe of a validated, normalised mesh (the common extractor interface).

    See :func:`extract_full`, which also returns the patch labels and the partition.
    """
    return extract_full(V, F, params, topo)[0]


def _hausdorff_objective(V, F, topo, curv, p, cache, timer, say):
    """Fig. 6: objective(labels) = Hausdorff distance between the mesh and the reconstruction
    from the wireframe of that partition (inf when the reconstruction is N.A.)."""
    from .metrics import surface_distance
    from .patches import smooth_boundaries
    from .reconstruct import reconstruct

    def objective(labels):
        t0 = time.perf_counter()
        lab = smooth_boundaries(topo, labels)
        t = _Timer()
        curves, stats = wireframe_from_labels(topo, curv, lab, p, t)
        cache[lab.tobytes()] = (curves, stats, t.stages)
        wf = wfm.Wireframe(curves=curves, method="swfg")
        rec = reconstruct(V, F, wf, method="auto", sharp_ratio_threshold=p.ratio_threshold, topo=topo)
        if rec.status != "ok":
            h = float("inf")
        else:
            h = surface_distance(rec.V, rec.F, V, F, samples_per_face=p.search_samples_per_face,
                                 seed=p.seed)["hausdorff"]
        timer.stages["search_s"] += time.perf_counter() - t0
        say(f"  search: {int(lab.max()) + 1} patches -> Hausdorff "
            + (f"{h:.4f}" if np.isfinite(h) else "N.A.") + f" ({len(curves)} curves)")
        return h

    return objective


# --------------------------------------------------------------------------------------------
# command line: swfg extract MESH -o OUT.wire.json


def add_extract_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    parser.add_argument("mesh", help="mesh (OBJ/PLY/STL/OFF) or CAD file (STEP/BREP/IGES)")
    parser.add_argument("-o", "--output", required=True, metavar="OUT.wire.json", help="wireframe JSON")
    parser.add_argument("--patches", type=int, default=None, metavar="N",
                        help="fixed number of VSA proxies (default: the patch-count search)")
    parser.add_argument("--param", action="append", default=[], metavar="K=V",
                        help="any SWFGParams field, e.g. --param lam=0.7 (repeatable; V is JSON or text)")
    parser.add_argument("--png", default=None, help="picture path (default: OUT with .png)")
    parser.add_argument("--obj", default=None, help="OBJ path (default: OUT with .obj)")
    parser.add_argument("--labels", default=None, metavar="OUT.patches.npz", help="also write the patch labels")
    parser.add_argument("--mesh-out", default=None, metavar="OUT.mesh.ply",
                        help="the validated, normalised mesh the wireframe indexes (default: OUT with "
                             ".mesh.ply); `swfg evaluate` takes it")
    parser.add_argument("--triangles", type=int, default=50_000, help="target triangle count for CAD input")
    return parser


def parse_params(items) -> dict:
    """``["k=v", ...]`` → dict; each value is parsed as JSON when it is JSON, else kept as text."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise ValueError(f"--param expects K=V, got {item!r}")
        k, v = item.split("=", 1)
        try:
            out[k.strip()] = json.loads(v)
        except json.JSONDecodeError:
            out[k.strip()] = v
    return out


def _sibling(out: Path, suffix: str) -> Path:
    """OUT.wire.json → OUT.wire.obj (``.obj``), OUT.png (``.png``) or OUT.mesh.ply."""
    base = out.name[:-5] if out.name.endswith(".json") else out.name
    if suffix != ".obj" and base.endswith(".wire"):
        base = base[:-5]
    return out.with_name(base + suffix)


def write_patches(path, labels, n_patches: int, search_curve=()) -> Path:
    """Atomically write ``*.patches.npz`` (labels, n_patches, search curve rows (n, H or NaN))."""
    import io

    from .io import atomic_write

    curve = np.array([[n, np.nan if h is None else h] for n, h in search_curve], dtype=np.float64).reshape(-1, 2)
    buf = io.BytesIO()
    np.savez_compressed(buf, labels=np.asarray(labels, dtype=np.int64), n_patches=np.int64(n_patches),
                        search_curve=curve)
    return atomic_write(path, buf.getvalue())


def cli_extract(args) -> int:
    """``swfg extract``: load, validate, normalise, extract; write JSON, OBJ, PNG (and labels)."""
    from .io import write_mesh
    from .mesh import load_mesh, normalize
    from .render import mesh_png, patch_colors, wireframe_curves

    def say(msg):
        print(f"[swfg extract] {msg}", flush=True)

    params = parse_params(args.param)
    if args.patches is not None:
        params["n_patches"] = args.patches
    p = SWFGParams.from_dict(params)
    t0 = time.perf_counter()
    V, F, report = load_mesh(args.mesh, n_triangles=args.triangles)
    V, _ = normalize(V)
    say(f"loaded {args.mesh}: {len(V)} vertices, {len(F)} triangles "
        f"({'watertight' if report.get('watertight') else 'open'}), {time.perf_counter() - t0:.2f} s")
    wf, labels, part = extract_full(V, F, p, progress=say)
    out = Path(args.output)
    wfm.write_json_file(wf, out)
    obj = Path(args.obj) if args.obj else _sibling(out, ".obj")
    wfm.write_obj(wf, V, obj)
    png = Path(args.png) if args.png else _sibling(out, ".png")
    title = (f"{Path(args.mesh).stem}: {wf.stats['n_patches']} patches, {wf.stats['n_curves']} curves, "
             f"{wf.stats['n_sharp']} sharp (red)")
    mesh_png(png, V, F, face_colors=patch_colors(labels), curves=wireframe_curves(wf, V), title=title)
    mesh_out = Path(args.mesh_out) if args.mesh_out else _sibling(out, ".mesh.ply")
    written = [out, obj, png, write_mesh(mesh_out, V, F)]
    if args.labels:
        written.append(write_patches(args.labels, labels, wf.stats["n_patches"], part.search_curve))
    say("wrote " + ", ".join(str(w) for w in written))
    return 0
