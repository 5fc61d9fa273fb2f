"""``python -m swfg.datasets list [SET] [--path P]`` and
``python -m swfg.datasets build SET OUTDIR [--names a,b] [--path P] [--no-preview]``."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import SETS, build, list_models


def _meshset(args) -> dict:
    ms = {"type": args.set}
    if args.set == "folder":
        if not args.path:
            raise SystemExit("error: the folder set needs --path")
        ms["path"] = args.path
    if getattr(args, "names", None):
        if args.set == "standins":
            ms["names"] = args.names.split(",")
    if getattr(args, "n_triangles", None):
        ms["n_triangles"] = args.n_triangles
    return ms


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m swfg.datasets", description=__doc__)
    sub = p.add_subparsers(dest="cmd", required=True)
    pl = sub.add_parser("list", help="list the models of a mesh set")
    pl.add_argument("set", nargs="?", default="standins", choices=SETS)
    pl.add_argument("--path", help="folder for the folder set")
    pb = sub.add_parser("build", help="write OUTDIR/{name}.ply, .gt.json (CAD sources) and .png")
    pb.add_argument("set", choices=SETS)
    pb.add_argument("outdir")
    pb.add_argument("--path", help="folder for the folder set")
    pb.add_argument("--names", help="comma-separated subset of model names")
    pb.add_argument("--n-triangles", type=int, help="CAD meshing target (default: paper count / 50000)")
    pb.add_argument("--no-preview", action="store_true")
    args = p.parse_args(argv)
    try:
        specs = list_models(_meshset(args))
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.cmd == "list":
        for name, spec in specs.items():
            print(f"{name}\t{spec['source']}\t{spec['n_triangles'] or '-'}")
        return 0
    if args.names:
        wanted = args.names.split(",")
        missing = [n for n in wanted if n not in specs]
        if missing:
            print(f"error: unknown model(s) {missing} in set {args.set}", file=sys.stderr)
            return 2
        specs = {n: specs[n] for n in wanted}
    out = Path(args.outdir)
    failed = 0
    for name, spec in specs.items():
        try:
            r = build(spec, out / f"{name}.ply", out / f"{name}.gt.json",
                      None if args.no_preview else out / f"{name}.png")
        except ValueError as exc:  # MeshError included: report and go on with the others
            print(f"{name}\tFAILED\t{exc}", file=sys.stderr)
            failed += 1
            continue
        print(f"{name}\t{r['triangles']} triangles\twatertight={r['watertight']}\t"
              f"gt={r['n_gt_curves']} sharp={r['n_sharp']}\t{r['build_s']:.1f} s", flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
