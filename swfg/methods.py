"""The extractor contract: how a method is named, parametrised, run and finished.

A method is a function ``extract(V, F, params, topo) -> Extraction`` on a validated, normalised
mesh, named in the config as ``"module:function"``; the annotation of its ``params`` argument is
its parameter dataclass (:mod:`swfg.params`), so the harness can resolve and check parameters
before any job runs. :func:`run` is the one way a method is called (command line and workflow):
it parses the parameters, builds the topology, times the call and :func:`finish`-es the result
the same way for every method — sharp flags by the evaluation's rule (DESIGN.md §6), statistics,
mesh identity, parameters and timing.
"""
from __future__ import annotations

import importlib
import inspect
import typing
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import params as params_mod
from . import wireframe as wfm
from .wireframe import SHARP_ANGLE_DEG


@dataclass
class Extraction:
    """What a method returns.

    wireframe : swfg.wireframe.Wireframe (curves; optional method-specific ``stats`` and
        ``timing["stages"]``)
    labels : optional (m,) int patch label per face (methods with patches)
    search_curve : optional [(n, objective or None)] of a patch-count search
    n_proxies : optional proxy count behind ``labels``
    """

    wireframe: wfm.Wireframe
    labels: np.ndarray | None = None
    search_curve: list | None = None
    n_proxies: int | None = None

    @property
    def n_patches(self) -> int | None:
        """The number of patches in ``labels`` (what is saved and drawn)."""
        return None if self.labels is None else int(len(np.unique(self.labels)))


def resolve(entry: str):
    """``"module:function"`` → (function, its parameter dataclass).

    Raises
    ------
    ValueError
        the entry is malformed, cannot be imported, or its ``params`` argument has no dataclass
        annotation.
    """
    module, sep, func = str(entry).partition(":")
    if not sep or not module or not func:
        raise ValueError(f"method entry {entry!r}: expected 'module:function'")
    try:
        fn = getattr(importlib.import_module(module), func)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"method entry {entry!r}: cannot import it ({exc})") from None
    hints = typing.get_type_hints(fn)
    cls = hints.get("params")
    if "params" not in inspect.signature(fn).parameters or not (
            isinstance(cls, type) and hasattr(cls, "__dataclass_fields__")):
        raise ValueError(f"method entry {entry!r}: its 'params' argument must be annotated with a "
                         f"parameter dataclass (see swfg.methods)")
    return fn, cls


def parse(entry: str, params=None, owner: str | None = None):
    """The method's parameter dataclass from a (partial) dict, checked; see :func:`swfg.params.from_dict`."""
    return params_mod.from_dict(resolve(entry)[1], params, owner or entry)


def run(entry: str, V, F, params=None, *, topo=None, method: str | None = None,
        sharp_angle_deg: float = SHARP_ANGLE_DEG, say=None, workers: int = 1) -> Extraction:
    """Run one method on a validated, normalised mesh and :func:`finish` its result.

    Parameters
    ----------
    entry : "module:function"
    V : (n, 3) float, F : (m, 3) int
    params : dict (partial) or the method's parameter dataclass
    topo : Topology of (V, F), built when None (outside the timed call)
    method : name recorded in the wireframe (default: the function's module name)
    sharp_angle_deg : the sharp rule of the evaluation (median dihedral ≥ this)
    say : optional progress callable, passed to methods whose function takes ``say``
    workers : processes the method may use (1 or 2), passed to methods whose function takes
        ``workers``

    Returns
    -------
    Extraction, with ``wireframe.timing["measured"]`` the call's wall, CPU, CPU % and peak RSS
    (:func:`swfg.metrics.measure`: the extraction call only).
    """
    from .mesh import Topology
    from .metrics import measure

    fn, cls = resolve(entry)
    p = params_mod.from_dict(cls, params, method or entry)
    topo = Topology(V, F) if topo is None else topo
    accepts = inspect.signature(fn).parameters
    kwargs = {"say": say} if say is not None and "say" in accepts else {}
    if workers != 1 and "workers" in accepts:
        kwargs["workers"] = workers
    result, timing = measure(fn, V, F, p, topo, **kwargs)
    if isinstance(result, wfm.Wireframe):
        result = Extraction(wireframe=result)
    if not isinstance(result, Extraction):
        raise TypeError(f"method {entry!r} returned {type(result).__name__}, not an Extraction")
    return finish(result, topo, method or entry.partition(":")[0].rpartition(".")[2], p,
                  sharp_angle_deg, timing)


def finish(ext: Extraction, topo, method: str, params, sharp_angle_deg: float, timing: dict) -> Extraction:
    """Complete a method's result in place, identically for every method: sharp flags, statistics
    (curve counts, length, junctions; patch and proxy counts and the search curve where there are
    patches), mesh identity, parameters and timing."""
    wf = ext.wireframe
    wfm.classify_sharp(wf.curves, topo, sharp_angle_deg)
    wf.method = method
    wf.params = params_mod.to_dict(params)
    wf.mesh = wfm.mesh_info(topo.V, topo.F)
    wfm.compute_stats(wf, topo.V)
    if ext.labels is not None:
        wf.stats.update(n_patches=ext.n_patches, n_proxies=ext.n_proxies)
    if ext.search_curve is not None:
        wf.stats["search_curve"] = [[int(n), v] for n, v in ext.search_curve]
    stages = dict((wf.timing or {}).get("stages") or {})
    wf.timing = {"total_s": timing["wall_s"], "stages": dict(stages, total_s=timing["wall_s"]),
                 "measured": timing}
    return ext


# --------------------------------------------------------------------------------------------
# the files of one extraction


def sibling(wire_json, suffix: str) -> Path:
    """OUT.wire.json → OUT.wire.obj (``".wire.obj"``), OUT.patches.npz, OUT.png, OUT.mesh.ply."""
    wire_json = Path(wire_json)
    name = wire_json.name
    for end in (".wire.json", ".json"):
        if name.endswith(end):
            name = name[: -len(end)]
            break
    return wire_json.with_name(name + suffix)


def write_outputs(ext: Extraction, V, wire, obj, patches=None) -> list[Path]:
    """Write one extraction's wireframe JSON, OBJ and (with ``patches``) labels as one consistent
    set (:func:`swfg.io.write_together`), the OBJ and npz carrying the JSON's hash."""
    from .io import patches_bytes, sha256, write_together

    text = wfm.json_text(ext.wireframe)
    sha = sha256(text)
    files = {wire: text, obj: wfm.obj_text(ext.wireframe, V, sha)}
    if patches is not None:
        if ext.labels is None:
            raise ValueError("this method returned no patch labels, so there is no patch file to write")
        files[patches] = patches_bytes(ext.labels, ext.search_curve, sha)
    return write_together(files)


def check_outputs(wire, obj=None, patches=None) -> str:
    """Check that an OBJ and a patch file were written with the wireframe JSON ``wire``
    (:func:`write_outputs`); returns the JSON's hash.

    Raises
    ------
    ValueError
        naming the file that belongs to another extraction.
    """
    from .io import read_patches, sha256

    sha = sha256(Path(wire).read_bytes())
    if obj is not None and Path(obj).exists() and wfm.obj_wire_sha256(obj) != sha:
        raise ValueError(f"{obj}: written with another wireframe than {wire}; rerun the extraction")
    if patches is not None and Path(patches).exists():
        read_patches(patches, wire_sha256=sha)
    return sha
