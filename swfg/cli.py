"""The ``swfg`` command: ``swfg extract``, ``swfg evaluate``, ``swfg view``, ``swfg datasets``."""
from __future__ import annotations

import argparse
import sys


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="swfg", description="Shape Aware Wireframe Generation for Meshes")
    sub = parser.add_subparsers(dest="command", required=True)

    from . import evaluate, pipeline, view

    p = sub.add_parser("extract", help="extract a wireframe from a mesh or CAD file")
    pipeline.add_extract_args(p)
    p.set_defaults(func=pipeline.cli_extract)

    p = sub.add_parser("evaluate", help="reconstruct a surface from a wireframe and measure it")
    evaluate.add_evaluate_args(p)
    p.set_defaults(func=evaluate.cli_evaluate)

    p = sub.add_parser("view", help="write a self-contained interactive 3D HTML page of a wireframe")
    view.add_view_args(p)
    p.set_defaults(func=view.cli_view)

    p = sub.add_parser("datasets", help="list or build mesh sets (same as python -m swfg.datasets)",
                       add_help=False)
    p.add_argument("rest", nargs=argparse.REMAINDER)
    p.set_defaults(func=None)

    args = parser.parse_args(argv)
    if args.command == "datasets":
        from .datasets.__main__ import main as datasets_main

        return datasets_main(args.rest)
    from .mesh import MeshError

    try:
        return int(args.func(args) or 0)
    except (MeshError, ValueError, FileNotFoundError) as exc:
        print(f"swfg {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
