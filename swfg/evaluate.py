"""``swfg evaluate MESH WIRE.json -o METRICS.json``: reconstruct a surface from a wireframe and
measure it against the mesh (paper §4.2; DESIGN.md §6–7).

:func:`evaluate` is the array-level entry point the workflow uses; :func:`cli_evaluate` reads the
files, checks that the wireframe (and ground truth) index this very mesh, and writes the metrics
JSON and the reconstruction PLY atomically.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from .mesh import Topology
from .metrics import curve_metrics, measure, surface_distance
from .reconstruct import METHODS, reconstruct
from .wireframe import mesh_info

FORMAT = "swfg-metrics/1"
DISTANCE_KEYS = ("hausdorff", "rms", "mean", "h_ab", "h_ba", "rms_ab", "rms_ba", "mean_ab", "mean_ba",
                 "n_samples_ab", "n_samples_ba")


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
             sharp_ratio_threshold: float = 0.3, samples_per_face: float = 10, seed: int = 0,
             gt_spacing: float = 0.005, taus=(0.01, 0.02), topo: Topology | None = None,
             workers: int = 1) -> dict:
    """Reconstruct ``wf`` on ``(V, F)`` and measure the result.

    Parameters
    ----------
    V : (n, 3) float, F : (m, 3) int — the (normalised) mesh the wireframe indexes
    wf : swfg.wireframe.Wireframe
    gt : ground-truth dict (swfg.groundtruth.read) or None
    reconstruction : "auto" | "cycles" | "smooth" (swfg.reconstruct.reconstruct)
    sharp_ratio_threshold, samples_per_face, seed, workers : see reconstruct / surface_distance
    gt_spacing, taus : see curve_metrics
    topo : Topology of ``(V, F)``, reused when given

    Returns
    -------
    dict: ``status`` ("ok" | "na"), ``reason``, the distances of
    :func:`swfg.metrics.surface_distance` (``ab`` = the mesh's samples against the
    reconstruction, ``ba`` the other way; all ``None`` for N.A.), ``recon_method``,
    ``recon_requested``, ``n_regions``, ``n_solve_regions``, ``sharp_ratio``,
    ``sharp_ratio_threshold``, ``samples_per_face``, ``seed``, ``groundtruth``
    (curve_metrics or None), ``evaluation_timing`` (measure() of each step) and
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
    topo = topo if topo is not None else Topology(V, F)
    rec, t_rec = measure(reconstruct, V, F, wf, reconstruction, sharp_ratio_threshold, topo)
    timing = {"reconstruct": t_rec}
    out = {"status": rec.status, "reason": rec.reason}
    if rec.status == "ok":
        dist, timing["distance"] = measure(surface_distance, V, F, rec.V, rec.F, samples_per_face, seed,
                                           workers)
        out.update({k: dist[k] for k in DISTANCE_KEYS})
    else:
        out.update(dict.fromkeys(DISTANCE_KEYS))
    out.update(recon_method=rec.method, recon_requested=reconstruction, n_regions=rec.n_regions,
               n_solve_regions=rec.n_solve_regions, sharp_ratio=rec.sharp_ratio,
               sharp_ratio_threshold=sharp_ratio_threshold, samples_per_face=samples_per_face,
               seed=seed, groundtruth=None)
    if gt is not None:
        out["groundtruth"], timing["curve_metrics"] = measure(curve_metrics, V, wf, gt, gt_spacing, tuple(taus))
    out["evaluation_timing"] = timing
    out["reconstruction"] = rec
    return out


def add_evaluate_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Arguments of ``swfg evaluate`` (swfg/cli.py calls this)."""
    parser.add_argument("mesh", help="the mesh the wireframe was extracted from (PLY/OBJ/STL/OFF)")
    parser.add_argument("wire", help="the wireframe (*.wire.json)")
    parser.add_argument("-o", "--output", required=True, help="metrics JSON to write")
    parser.add_argument("--recon", help="write the reconstructed surface here (PLY)")
    parser.add_argument("--gt", help="ground-truth curves (*.gt.json) for precision/recall/Chamfer")
    parser.add_argument("--method", choices=METHODS, default="auto",
                        help="reconstruction: auto picks by the sharp ratio (default: auto)")
    parser.add_argument("--sharp-ratio-threshold", type=float, default=0.3,
                        help="auto: sharp ratio below this → smooth, else cycles (default: 0.3)")
    parser.add_argument("--samples-per-face", type=float, default=10,
                        help="surface samples per direction per face of the larger mesh (default: 10)")
    parser.add_argument("--seed", type=int, default=0, help="sampling seed (default: 0)")
    parser.add_argument("--workers", type=int, default=2, choices=(1, 2),
                        help="processes for the two distance directions (default: 2)")
    return parser


def cli_evaluate(args) -> int:
    """``swfg evaluate``: read, check, reconstruct, measure, write (both files atomically)."""
    from . import groundtruth
    from . import wireframe as wfm
    from .io import write_json, write_mesh
    from .mesh import load_mesh

    V, F, _ = load_mesh(args.mesh, repair=False)  # exactly the mesh the wireframe indexes
    wf = wfm.read(args.wire)
    try:
        check_same_mesh(V, F, wf.mesh, f"{args.wire}: wireframe")
    except ValueError as exc:
        raise ValueError(f"{exc} ({args.mesh})") from None
    gt = groundtruth.read(args.gt) if args.gt else None
    res = evaluate(V, F, wf, gt=gt, reconstruction=args.method,
                   sharp_ratio_threshold=args.sharp_ratio_threshold,
                   samples_per_face=args.samples_per_face, seed=args.seed, workers=args.workers)
    rec = res.pop("reconstruction")
    record = {"format": FORMAT, "mesh": mesh_info(V, F), "mesh_path": str(args.mesh),
              "wire_path": str(args.wire), "extractor": wf.method, **res,
              "wireframe": {k: v for k, v in (wf.stats or wfm.compute_stats(wf, V)).items()
                            if k != "open_endpoints"},
              "extraction": wf.timing}
    if args.recon:
        if rec.status == "ok":
            write_mesh(args.recon, rec.V, rec.F)
        else:
            Path(args.recon).unlink(missing_ok=True)  # N.A.: no surface; never leave a stale one
    write_json(args.output, record)
    status = res["status"]
    msg = (f"H={res['hausdorff']:.6g} RMS={res['rms']:.6g}" if status == "ok" else f"N.A.: {res['reason']}")
    print(f"{args.wire}: {res['recon_method']}, {res['n_regions']} regions, {msg}")
    return 0
