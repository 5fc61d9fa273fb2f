"""Mesh sets (DESIGN.md §8): the 12 CAD stand-ins, the CAD files shipped with gmsh, and any folder.

``list_models(meshset)`` names the models of a set as JSON-able specs ``{"name", "set", "source",
"n_triangles"}``; ``build(spec, ...)`` turns one spec into the validated, normalised PLY the
pipeline reads, its ground truth (``*.gt.json``, CAD sources only) and a PNG preview.
"""
from __future__ import annotations

import functools
import hashlib
import itertools
import os
import sys
import time
import unicodedata
import warnings
from pathlib import Path

import numpy as np

from .. import groundtruth
from ..io import write_mesh
from ..mesh import CAD_SUFFIXES, MESH_SUFFIXES, load_mesh, mesh_sha256, normalize, validate
from .standins import PAPER_TRIANGLES, STANDINS, build_standin

__all__ = ["STANDINS", "PAPER_TRIANGLES", "list_models", "build", "safe_name", "gmsh_example_files"]

DEFAULT_TRIANGLES = 50_000
SETS = ("standins", "gmsh-examples", "folder")
SUBFOLDERS = ("cad", "original")  # Gao et al. 2019 input/cad/, HexMe original/
# the repair (and non-manifold vertex) counts of swfg.mesh.validate / load_mesh in a build's "repairs"
REPAIR_KEYS = ("polygons_triangulated", "short_faces_dropped", "merged_vertices", "degenerate_faces",
               "duplicate_faces", "unreferenced_vertices", "coincident_vertices_kept", "flipped_faces",
               "non_manifold_vertices")


def _name_char(c: str) -> bool:
    # letters, combining marks (needed by many scripts) and digits of any script, and _ -
    return c in "_-" or unicodedata.category(c)[0] in "LMN"


def safe_name(s: str) -> str:
    """A model name usable as a Snakemake wildcard value and in file names.

    Letters, marks and digits of any script, ``_`` and ``-`` are kept (NFC-normalised, so
    ``дом`` stays ``дом`` and a decomposed ``é`` equals the composed one); every run of other
    characters (spaces, dots, punctuation, symbols, path separators) becomes one ``_``; leading and
    trailing ``_`` are dropped. ``"model"`` when nothing is left.
    """
    s = unicodedata.normalize("NFC", str(s))
    name = "".join("".join(run) if keep else "_" for keep, run in itertools.groupby(s, key=_name_char))
    return name.strip("_") or "model"


# --------------------------------------------------------------------------------------------
# listing


def list_models(meshset: dict) -> dict[str, dict]:
    """Models of a mesh set, by name.

    Parameters
    ----------
    meshset : ``{"type": "standins", "names": [...]?}`` | ``{"type": "gmsh-examples"}`` |
        ``{"type": "folder", "path": p}``; each may carry ``"n_triangles"`` (CAD meshing target;
        stand-ins default to the paper's counts, others to 50 000).

    Returns
    -------
    dict name -> spec ``{"name", "set", "source", "n_triangles"}`` (sorted by name)

    Raises
    ------
    ValueError : unknown set or stand-in name, missing or empty folder, duplicate stems.
    """
    if not isinstance(meshset, dict) or meshset.get("type") not in SETS:
        raise ValueError(f"mesh set must be a dict with type in {SETS}, got {meshset!r}")
    kind = meshset["type"]
    n_tri = meshset.get("n_triangles")
    if kind == "standins":
        names = meshset.get("names") or list(STANDINS)
        unknown = [n for n in names if n not in STANDINS]
        if unknown:
            raise ValueError(f"unknown stand-in(s) {unknown} (known: {', '.join(STANDINS)})")
        return {n: {"name": n, "set": "standins", "source": f"standin:{n}",
                    "n_triangles": int(n_tri or PAPER_TRIANGLES[n])} for n in sorted(names)}
    if kind == "gmsh-examples":
        files, skipped = gmsh_example_files()
        for f, why in skipped:
            warnings.warn(f"gmsh-examples: skipping {f}: {why}", stacklevel=2)
        specs = _specs_by_stem(files, "gmsh-examples", n_tri, "gmsh examples")
        if not files:
            warnings.warn("gmsh-examples: no STEP files found with the installed gmsh package", stacklevel=2)
        return specs
    if "path" not in meshset:
        raise ValueError("folder mesh set needs a 'path'")
    return _specs_by_stem(folder_files(meshset["path"]), "folder", n_tri, str(meshset["path"]))


def folder_files(path) -> list[Path]:
    """Every mesh/CAD file in ``path`` and, when present, its ``cad/`` or ``original/`` subfolder."""
    root = Path(path).expanduser()
    if not root.is_dir():
        raise ValueError(f"{root}: mesh folder does not exist")
    dirs = [root] + [root / s for s in SUBFOLDERS if (root / s).is_dir()]
    suffixes = MESH_SUFFIXES + CAD_SUFFIXES
    files = sorted(f for d in dirs for f in d.iterdir() if f.is_file() and f.suffix.lower() in suffixes)
    if not files:
        raise ValueError(f"{root}: no mesh or CAD files ({', '.join(suffixes)}) in the folder"
                         + (f" or its {'/'.join(SUBFOLDERS)} subfolder" if len(dirs) > 1 else ""))
    for f in files:
        if not os.access(f, os.R_OK):
            raise ValueError(f"{f}: file is not readable")
    return files


def _specs_by_stem(files, set_name, n_tri, where) -> dict[str, dict]:
    specs = {}
    for f in files:
        name = safe_name(f.stem)
        if name in specs:
            raise ValueError(f"{where}: two files give the model name {name!r}: "
                             f"{specs[name]['source']} and {f.resolve()}; rename one of them")
        cad = f.suffix.lower() in CAD_SUFFIXES
        specs[name] = {"name": name, "set": set_name, "source": str(f.resolve()),
                       "n_triangles": int(n_tri or DEFAULT_TRIANGLES) if cad else None}
    return dict(sorted(specs.items()))


def gmsh_doc_dir() -> Path | None:
    """``share/doc/gmsh`` of the installed gmsh package (the prefix that holds ``gmsh.py``)."""
    try:
        import gmsh
    except ImportError:
        return None
    here = Path(gmsh.__file__).resolve()
    for base in list(here.parents) + [Path(sys.prefix)]:
        d = base / "share" / "doc" / "gmsh"
        if d.is_dir():
            return d
    return None


@functools.lru_cache(maxsize=4)
def gmsh_example_files() -> tuple[tuple[Path, ...], tuple[tuple[Path, str], ...]]:
    """STEP files shipped with gmsh, de-duplicated by content (cached per process).

    Files are not test-meshed here (listing runs on every Snakefile parse): one that fails to
    mesh is recorded as failed by the workflow, like any other bad model.

    Returns
    -------
    files : distinct files (sorted); skipped : ``(file, reason)`` for copies
    """
    d = gmsh_doc_dir()
    if d is None:
        return (), ()
    files, skipped, seen = [], [], {}
    for f in sorted(p for p in d.rglob("*") if p.suffix.lower() in (".step", ".stp")):
        h = hashlib.sha256(f.read_bytes()).hexdigest()
        if h in seen:
            skipped.append((f, f"same content as {seen[h]}"))
            continue
        seen[h] = f
        files.append(f)
    return tuple(files), tuple(skipped)


# --------------------------------------------------------------------------------------------
# building


def build(spec: dict, mesh_out, gt_out=None, preview_out=None) -> dict:
    """Build or load one model, validate (which also orients) and normalise it, and write its files.

    Parameters
    ----------
    spec : from :func:`list_models`
    mesh_out : PLY path of the normalised mesh (bounding-box diagonal 1, centred)
    gt_out : ``*.gt.json`` path, written when the source is CAD (else ignored)
    preview_out : PNG path (ground-truth curves drawn: sharp red, others blue), optional

    Returns
    -------
    dict with name, set, source, triangles, target_triangles, vertices, watertight, outward
    (:func:`swfg.mesh.validate`'s: what its pictures may cull), components, repairs, n_gt_curves,
    n_sharp, n_seam, build_s, sha256
    """
    t0 = time.perf_counter()
    name, source = spec["name"], str(spec["source"])
    n_tri = spec.get("n_triangles")
    cm = None
    if source.startswith("standin:"):
        cm = build_standin(source.split(":", 1)[1], n_tri)
    elif Path(source).suffix.lower() in CAD_SUFFIXES:
        from ..cad import mesh_cad

        cm = mesh_cad(source, int(n_tri or DEFAULT_TRIANGLES))
    if cm is not None:
        V, F, rep = validate(cm.V, cm.F, source)
        # validate may merge/drop vertices: carry the B-rep curves over (fails loudly if it cannot)
        same = V.shape == cm.V.shape and np.array_equal(V, cm.V)
        curves = cm.curves if same else groundtruth.remap_curves(cm.curves, cm.V, V, source)
    else:
        V, F, rep = load_mesh(source)
        curves = None
    Vn, T = normalize(V)
    repairs = {k: rep[k] for k in REPAIR_KEYS}
    write_mesh(mesh_out, Vn, F)  # float64 PLY: reads back bit-identical, so the hash holds
    report = {"name": name, "set": spec.get("set"), "source": source, "triangles": int(len(F)),
              "target_triangles": n_tri, "vertices": int(len(Vn)), "watertight": rep["watertight"],
              "outward": rep["outward"], "components": rep["n_components"],
              "boundary_loops": rep["n_boundary_loops"],
              "repairs": repairs, "n_gt_curves": None, "n_sharp": None, "n_seam": None,
              "sha256": mesh_sha256(Vn, F), "normalize_transform": T.tolist()}
    gt = None
    if curves is not None:
        gt = groundtruth.from_cad(curves, Vn, F, name=source)
        gt["source"] = source
        report.update({k: v for k, v in groundtruth.summary(gt).items() if k in ("n_gt_curves", "n_sharp", "n_seam")})
        if gt_out is not None:
            groundtruth.write(gt_out, gt)
    if preview_out is not None:
        _preview(preview_out, Vn, F, gt, name, closed=rep["outward"])
    report["build_s"] = round(time.perf_counter() - t0, 3)
    return report


def _preview(path, V, F, gt, title, closed=False):
    from ..render import SHARP_RED, SMOOTH_BLUE, mesh_png

    curves = None
    if gt is not None:
        curves = [(V[c["vertices"]], SHARP_RED if c["sharp"] else SMOOTH_BLUE, 1.2) for c in gt["curves"]]
    mesh_png(path, V, F, curves=curves, title=title, closed=closed)
