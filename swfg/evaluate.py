"""Reconstruct a surface from a wireframe and measure it against the mesh (paper §4.2;
DESIGN.md §6–7): :func:`evaluate`, used by the workflow and by ``swfg evaluate``
(:mod:`swfg.cli`)."""
from __future__ import annotations

from .mesh import Topology
from .metrics import ENGINES, MAX_SAMPLES, SAMPLES_PER_FACE, PendingDistance, curve_metrics, measure
from .reconstruct import SHARP_RATIO_THRESHOLD, reconstruct
from .wireframe import mesh_info

FORMAT = "swfg-metrics/1"
DISTANCE_KEYS = ("hausdorff", "rms", "mean", "h_ab", "h_ba", "rms_ab", "rms_ba", "mean_ab", "mean_ba",
                 "n_samples_ab", "n_samples_ba")
#: every field :func:`evaluate` returns but the reconstruction object
EVALUATION_KEYS = ("status", "reason", *DISTANCE_KEYS, "recon_method", "recon_requested", "n_regions",
                   "n_solve_regions", "sharp_ratio", "sharp_ratio_threshold", "samples_per_face", "max_samples", "distance_engine",
                   "seed", "groundtruth", "evaluation_timing")


def check_same_mesh(V, F, info: dict, what: str) -> None:
    """Raise ValueError when ``info`` (a ``mesh`` block of a wireframe / gt file) names another
    mesh than ``(V, F)``; a block without a hash is accepted."""
    if not info or info.get("sha256") is None:
        return
    mine = mesh_info(V, F)
    if info["sha256"] != mine["sha256"]:
        raise ValueError(f"{what} was made on another mesh: its sha256 {info['sha256'][:12]}… "
                         f"({info.get('n_vertices')} vertices, {info.get('n_faces')} faces) vs this "
                         f"mesh's {mine['sha256'][:12]}… ({mine['n_vertices']} vertices, "
                         f"{mine['n_faces']} faces)")


def evaluate(V, F, wf, gt: dict | None = None, reconstruction: str = "auto",
             sharp_ratio_threshold: float = SHARP_RATIO_THRESHOLD, samples_per_face: float = SAMPLES_PER_FACE, seed: int = 0,
             gt_spacing: float = 0.005, taus=(0.01, 0.02), topo: Topology | None = None,
             workers: int = 1, max_samples: int | None = MAX_SAMPLES, engine: str = ENGINES[0]) -> dict:
    """Reconstruct ``wf`` on ``(V, F)`` and measure the result.

    Parameters
    ----------
    V : (n, 3) float, F : (m, 3) int — the (normalised) mesh the wireframe indexes
    wf : swfg.wireframe.Wireframe
    gt : ground-truth dict (swfg.groundtruth.read) or None
    reconstruction : "auto" | "cycles" | "smooth" (swfg.reconstruct.reconstruct)
    sharp_ratio_threshold, samples_per_face, seed, workers, max_samples, engine : see reconstruct /
        swfg.metrics.surface_distance (with ``workers=2`` the two distance processes start before
        the reconstruction and prepare what needs the mesh alone meanwhile)
    gt_spacing, taus : see curve_metrics
    topo : Topology of ``(V, F)``, reused when given

    Returns
    -------
    dict: ``status`` ("ok" | "na"), ``reason``, the distances of
    :func:`swfg.metrics.surface_distance` (``ab`` = the mesh's samples against the
    reconstruction, ``ba`` the other way; all ``None`` for N.A.), ``recon_method``,
    ``recon_requested``, ``n_regions``, ``n_solve_regions``, ``sharp_ratio``,
    ``sharp_ratio_threshold``, ``samples_per_face``, ``max_samples``, ``distance_engine``,
    ``seed``, ``groundtruth``
    (curve_metrics or None), ``evaluation_timing`` (measure() of each step; ``distance`` with
    the workers' own times under ``workers``) and
    ``reconstruction`` (the :class:`swfg.reconstruct.Reconstruction` object, not JSON: callers pop
    it to write the PLY).

    Raises
    ------
    ValueError
        the wireframe or gt names another mesh, or its curves do not follow mesh edges.
    """
    check_same_mesh(V, F, wf.mesh, "wireframe")
    if gt is not None:
        check_same_mesh(V, F, gt.get("mesh"), "ground truth")
    # the distance workers fork before the reconstruction: the mesh's own side of the
    # measurement (its samples, and the mesh as the engine's target) runs on the other core
    # while this process solves, and the workers do not inherit the solver's memory
    with PendingDistance(V, F, samples_per_face, seed, workers, max_samples, engine) as pending:
        topo = topo if topo is not None else Topology(V, F)
        rec, t_rec = measure(reconstruct, V, F, wf, reconstruction, sharp_ratio_threshold, topo)
        timing = {"reconstruct": t_rec}
        out = {"status": rec.status, "reason": rec.reason}
        if rec.status == "ok":
            dist, timing["distance"] = measure(pending.to, rec.V, rec.F)
            if pending.timing:  # the workers' own wall / CPU (this process only waits for them)
                timing["distance"]["workers"] = pending.timing
            out.update({k: dist[k] for k in DISTANCE_KEYS})
        else:
            out.update(dict.fromkeys(DISTANCE_KEYS))
    out.update(recon_method=rec.method, recon_requested=reconstruction, n_regions=rec.n_regions,
               n_solve_regions=rec.n_solve_regions, sharp_ratio=rec.sharp_ratio,
               sharp_ratio_threshold=sharp_ratio_threshold, samples_per_face=samples_per_face,
               max_samples=max_samples, distance_engine=engine, seed=seed, groundtruth=None)
    if gt is not None:
        out["groundtruth"], timing["curve_metrics"] = measure(curve_metrics, V, wf, gt, gt_spacing, tuple(taus))
    out["evaluation_timing"] = timing
    out["reconstruction"] = rec
    return out
