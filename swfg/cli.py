"""The ``swfg`` command: ``swfg extract``, ``swfg evaluate``, ``swfg view``, ``swfg datasets``.

``extract`` and ``evaluate`` do their work in a child process (:mod:`swfg.process`), so that
Ctrl-C or SIGTERM stops them within a fraction of a second even inside compiled code, with a
one-line message, exit status 130 and no partial output.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

WORKER = "SWFG_CLI_WORKER"  # set in the child that does the work
DEFAULT_CONFIG = Path(__file__).resolve().parents[1] / "config" / "config.yaml"


def _say_to_stderr(prefix: str, quiet: bool):
    from .progress import write

    def say(msg):
        if not quiet:
            write(f"[{prefix}] {msg}")
    return say


def parse_params(items) -> dict:
    """``["k=v", ...]`` → dict; each value is parsed as JSON when it is JSON, else kept as text
    (dotted keys address a step of SWFG's parameters, e.g. ``search.tol=0.05``)."""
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


def _registry(config_path) -> dict:
    """The methods of the config (``{name: entry config}``); empty when there is no config."""
    import yaml

    path = Path(config_path)
    if not path.is_file():
        return {}
    return (yaml.safe_load(path.read_text()) or {}).get("methods") or {}


def _check_outputs(paths) -> None:
    """Refuse output names that cannot be written, before any work is done."""
    for p in paths:
        p = Path(p)
        if p.is_dir():
            raise ValueError(f"{p}: is a directory; give a file name, e.g. {p / 'part.wire.json'}")
        if len(p.name.encode()) > 255:
            raise ValueError(f"{p.name[:40]}...: file name longer than 255 bytes")


# --------------------------------------------------------------------------------------------
# swfg extract


def add_extract_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    parser.add_argument("mesh", help="mesh (OBJ/PLY/STL/OFF) or CAD file (STEP/BREP/IGES)")
    parser.add_argument("-o", "--output", required=True, metavar="OUT.wire.json", help="wireframe JSON")
    parser.add_argument("--method", default="swfg",
                        help="a method of the config's registry (swfg, dihedral, crest, ...) or "
                             "'module:function' (default: swfg)")
    parser.add_argument("--patches", type=int, default=None, metavar="N",
                        help="SWFG: fixed number of VSA proxies (default: the patch-count search)")
    parser.add_argument("--param", action="append", default=[], metavar="K=V",
                        help="a parameter of the method, e.g. --param extension.lam=0.7 "
                             "(repeatable; V is JSON or text)")
    parser.add_argument("--config", default=str(DEFAULT_CONFIG),
                        help="config whose methods: section is the registry (default: the project's)")
    parser.add_argument("--png", default=None, help="picture path (default: OUT with .png)")
    parser.add_argument("--obj", default=None, help="OBJ path (default: OUT with .wire.obj)")
    parser.add_argument("--labels", default=None, metavar="OUT.patches.npz", help="also write the patch labels")
    parser.add_argument("--mesh-out", default=None, metavar="OUT.mesh.ply",
                        help="the validated, normalised mesh the wireframe indexes (default: OUT with "
                             ".mesh.ply); `swfg evaluate` takes it")
    parser.add_argument("--triangles", type=int, default=50_000, help="target triangle count for CAD input")
    parser.add_argument("--quiet", action="store_true", help="no progress messages")
    parser.add_argument("--workers", type=int, default=2, choices=(1, 2),
                        help="processes for methods that use two (SWFG: its curvature beside its "
                             "patches; same result; default: 2)")
    _add_memory_limit(parser)
    return parser


def _add_memory_limit(parser):
    parser.add_argument("--memory-limit", type=float, default=None, metavar="MB",
                        help="refuse a mesh whose estimated peak memory exceeds this (default: the "
                             "memory available)")


def cli_extract(args) -> int:
    """Load, validate, normalise, run the method; write JSON, OBJ, PNG, mesh (and labels)."""
    from . import methods, progress, resources
    from .harness.config import method_params
    from .io import write_mesh
    from .mesh import load_mesh, normalize
    from .render import mesh_png, patch_colors, wireframe_curves

    say = _say_to_stderr(f"swfg extract {args.method}", args.quiet)
    progress.enable(sys.stderr.isatty() and not args.quiet)
    out = Path(args.output)
    obj = Path(args.obj) if args.obj else methods.sibling(out, ".wire.obj")
    png = Path(args.png) if args.png else methods.sibling(out, ".png")
    mesh_out = Path(args.mesh_out) if args.mesh_out else methods.sibling(out, ".mesh.ply")
    _check_outputs([out, obj, png, mesh_out] + ([args.labels] if args.labels else []))

    registry = _registry(args.config)
    params = parse_params(args.param)
    if args.method in registry:
        config = {"methods": registry, "seed": 0}
        entry = registry[args.method]["entry"]
        base = method_params(config, args.method)
        params = {**base, **params}
        patch_param = registry[args.method].get("patch_count_param", "n_patches")
    elif ":" in args.method:
        entry, patch_param = args.method, "n_patches"
    else:
        raise ValueError(f"unknown method {args.method!r}; the registry in {args.config} has "
                         f"{sorted(registry)} (or give 'module:function')")
    if args.patches is not None:
        params[patch_param] = args.patches
    p = methods.parse(entry, params, owner=f"method {args.method!r}")  # fail before loading

    t0 = time.perf_counter()
    V, F, report, topo = load_mesh(args.mesh, n_triangles=args.triangles, topology=True)
    V, _ = normalize(V)
    topo = topo.moved(V)  # the validation's connectivity, on the normalised positions
    resources.check(len(F), "extract", args.memory_limit, args.mesh)
    say(f"loaded {args.mesh}: {len(V)} vertices, {len(F)} triangles "
        f"({'watertight' if report.get('watertight') else 'open'}), {time.perf_counter() - t0:.2f} s")
    sharp = getattr(p, "sharp_angle_deg", None)
    ext = methods.run(entry, V, F, p, topo=topo, method=args.method.partition(":")[2] or args.method, say=say,
                      workers=args.workers, **({"sharp_angle_deg": sharp} if sharp is not None else {}))
    wf = ext.wireframe
    written = methods.write_outputs(ext, V, out, obj, args.labels)
    title = f"{Path(args.mesh).stem} ({args.method}): " + (
        f"{ext.n_patches} patches, " if ext.labels is not None else "") + \
        f"{wf.stats['n_curves']} curves, {wf.stats['n_sharp']} sharp (red)"
    colors = patch_colors(ext.labels) if ext.labels is not None else None
    written += [mesh_png(png, V, F, face_colors=colors, curves=wireframe_curves(wf, V), title=title,
                         closed=report["outward"]),
                write_mesh(mesh_out, V, F)]
    say(f"{wf.stats['n_curves']} curves ({wf.stats['n_sharp']} sharp), "
        f"{wf.timing['total_s']:.2f} s; wrote " + ", ".join(str(w) for w in written))
    return 0


# --------------------------------------------------------------------------------------------
# swfg evaluate


def add_evaluate_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    from .metrics import ENGINES, MAX_SAMPLES, SAMPLES_PER_FACE
    from .reconstruct import METHODS, SHARP_RATIO_THRESHOLD

    parser.add_argument("mesh", help="the mesh the wireframe was extracted from (PLY/OBJ/STL/OFF)")
    parser.add_argument("wire", help="the wireframe (*.wire.json)")
    parser.add_argument("-o", "--output", required=True, help="metrics JSON to write")
    parser.add_argument("--recon", help="write the reconstructed surface here (PLY)")
    parser.add_argument("--gt", help="ground-truth curves (*.gt.json) for precision/recall/Chamfer")
    parser.add_argument("--method", choices=METHODS, default="auto",
                        help="reconstruction: auto picks by the sharp ratio (default: auto)")
    parser.add_argument("--sharp-ratio-threshold", type=float, default=SHARP_RATIO_THRESHOLD,
                        help=f"auto: sharp ratio below this → smooth, else cycles (default: {SHARP_RATIO_THRESHOLD})")
    parser.add_argument("--samples-per-face", type=float, default=SAMPLES_PER_FACE,
                        help=f"surface samples per direction per face of the larger mesh (default: {SAMPLES_PER_FACE})")
    parser.add_argument("--max-samples", type=int, default=MAX_SAMPLES,
                        help=f"at most this many samples per direction, 0: no cap (default: {MAX_SAMPLES}, "
                             "reached from 300k faces at 10 per face)")
    parser.add_argument("--engine", choices=ENGINES, default=ENGINES[0],
                        help=f"each sample's distance to the other surface: libigl's AABB tree or "
                             f"MeshLab's Hausdorff filter, same values (default: {ENGINES[0]})")
    parser.add_argument("--seed", type=int, default=0, help="sampling seed (default: 0)")
    parser.add_argument("--workers", type=int, default=2, choices=(1, 2),
                        help="processes for the two distance directions (default: 2)")
    _add_memory_limit(parser)
    return parser


def cli_evaluate(args) -> int:
    """Read, check (same mesh; OBJ and patch files of the same extraction), reconstruct,
    measure, write (both files atomically)."""
    from . import groundtruth, methods, resources
    from . import wireframe as wfm
    from .evaluate import FORMAT, check_same_mesh, evaluate
    from .io import write_json, write_mesh
    from .mesh import load_mesh

    _check_outputs([args.output] + ([args.recon] if args.recon else []))
    methods.check_outputs(args.wire, methods.sibling(args.wire, ".wire.obj"),
                          methods.sibling(args.wire, ".patches.npz"))
    V, F, _, topo = load_mesh(args.mesh, repair=False, topology=True)  # exactly the mesh the wireframe indexes
    resources.check(len(F), "evaluate", args.memory_limit, args.mesh)
    wf = wfm.read(args.wire)
    try:
        check_same_mesh(V, F, wf.mesh, f"{args.wire}: wireframe")
    except ValueError as exc:
        raise ValueError(f"{exc} ({args.mesh})") from None
    gt = groundtruth.read(args.gt) if args.gt else None
    res = evaluate(V, F, wf, gt=gt, reconstruction=args.method,
                   sharp_ratio_threshold=args.sharp_ratio_threshold,
                   samples_per_face=args.samples_per_face, seed=args.seed, workers=args.workers,
                   max_samples=args.max_samples or None, engine=args.engine, topo=topo)
    rec = res.pop("reconstruction")
    record = {"format": FORMAT, "mesh": wfm.mesh_info(V, F), "mesh_path": str(args.mesh),
              "wire_path": str(args.wire), "extractor": wf.method, **res,
              # the size from the wireframe itself (a file's stats may lack it); a method's own
              # entries are kept
              "wireframe": {k: v for k, v in wfm.compute_stats(wf, V).items() if k != "open_endpoints"},
              "extraction": wf.timing}
    if args.recon:
        if rec.status == "ok":
            write_mesh(args.recon, rec.V, rec.F)
        else:
            Path(args.recon).unlink(missing_ok=True)  # N.A.: no surface; never leave a stale one
    write_json(args.output, record)
    status = res["status"]
    msg = (f"H={res['hausdorff']:.6g} RMS={res['rms']:.6g}" if status == "ok" else f"N.A.: {res['reason']}")
    size = wfm.size_line(record["wireframe"])  # beside the score: every pinned vertex is exact
    print(f"{args.wire} ({size}): {res['recon_method']}, {res['n_regions']} regions, {msg}")
    return 0


# --------------------------------------------------------------------------------------------


#: the subcommands and their one-line help
COMMANDS = {
    "extract": "extract a wireframe from a mesh or CAD file",
    "evaluate": "reconstruct a surface from a wireframe and measure it",
    "view": "write a self-contained interactive 3D HTML page of a wireframe",
    "datasets": "list or build mesh sets (same as python -m swfg.datasets)",
}


def _add_command_args(name: str, parser: argparse.ArgumentParser) -> None:
    if name == "extract":
        add_extract_args(parser).set_defaults(func=cli_extract)
    elif name == "evaluate":
        add_evaluate_args(parser).set_defaults(func=cli_evaluate)
    elif name == "view":
        from . import view

        view.add_view_args(parser).set_defaults(func=view.cli_view)
    # datasets: its own parser (main)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``swfg`` parser. With ``command`` only that subcommand's arguments are added, the
    others are listed for the top-level help; None: every subcommand's. The first process of
    ``swfg extract`` only parses and starts its child, and evaluate's defaults (from
    swfg.metrics and swfg.reconstruct) import numpy and scipy: 0.5-1 s before the child started."""
    parser = argparse.ArgumentParser(prog="swfg", description="Shape Aware Wireframe Generation for Meshes")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, text in COMMANDS.items():
        p = sub.add_parser(name, help=text)
        if command is None or command == name:
            _add_command_args(name, p)
    return parser


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["datasets"]:  # before argparse, which would take its --help for swfg's
        from .datasets.__main__ import main as datasets_main

        return datasets_main(argv[1:])
    args = build_parser(argv[0] if argv and argv[0] in COMMANDS else None).parse_args(argv)
    if not os.environ.get(WORKER):
        return _in_child(args, argv)
    from .mesh import MeshError

    try:
        return int(args.func(args) or 0)
    except (MeshError, ValueError, OSError, MemoryError) as exc:
        print(f"swfg {args.command}: error: {exc}", file=sys.stderr)
        return 2


def _in_child(args, argv) -> int:
    """Run this command in a child (see module doc); on a signal, kill it and clean up."""
    from . import process

    folders = {Path(p).parent for p in (getattr(args, "output", None), getattr(args, "recon", None)) if p}
    before = {t for d in folders for t in d.glob(".*.tmp")}
    try:
        return process.run([sys.executable, "-m", "swfg.cli", *argv], env=dict(os.environ, **{WORKER: "1"}))
    except process.Interrupted:
        for tmp in {t for d in folders for t in d.glob(".*.tmp")} - before:  # the child's, half-written
            tmp.unlink(missing_ok=True)
        print(f"swfg {args.command}: interrupted", file=sys.stderr)
        return process.INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
