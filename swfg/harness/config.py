"""Parse-time configuration: what the Snakefile resolves before any job runs.

Everything here is checked when the Snakefile is parsed, so a bad config (an unknown method
parameter, a model name two mesh sets share, an entry that does not import) stops
``snakemake -n`` with one message instead of failing every job. Defaults live in the library
(the methods' parameter dataclasses, :func:`swfg.evaluate.evaluate`'s keyword defaults); the
config holds only what differs.
"""
from __future__ import annotations

import copy
import inspect
from pathlib import Path

from .. import methods, params


def select_models(config: dict) -> dict:
    """``{model: spec}`` over all configured mesh sets, filtered by ``config["models"]``.

    Raises ValueError on a name that two mesh sets both provide, or a filter naming an
    unknown model.
    """
    from .. import datasets

    models: dict = {}
    for meshset in config["meshsets"]:
        for name, spec in datasets.list_models(meshset).items():
            if name in models:
                raise ValueError(f"model {name!r} is provided by two mesh sets "
                                 f"({models[name].get('set')} and {spec.get('set')}); rename one")
            models[name] = spec
    wanted = config.get("models") or []
    unknown = sorted(set(wanted) - set(models))
    if unknown:
        raise ValueError(f"config 'models' names unknown models {unknown}; known: {sorted(models)}")
    return {k: models[k] for k in sorted(models) if not wanted or k in wanted}


def settings(config: dict) -> dict:
    """The evaluation settings, library defaults filled in: ``reconstruction`` (method,
    sharp_ratio_threshold, sharp_angle_deg) and ``metrics`` (samples_per_face, gt_spacing,
    gt_taus)."""
    from ..evaluate import evaluate
    from ..wireframe import SHARP_ANGLE_DEG

    d = {k: v.default for k, v in inspect.signature(evaluate).parameters.items()
         if v.default is not inspect.Parameter.empty}
    rec = {"method": d["reconstruction"], "sharp_ratio_threshold": d["sharp_ratio_threshold"],
           "sharp_angle_deg": SHARP_ANGLE_DEG, **(config.get("reconstruction") or {})}
    met = {"samples_per_face": d["samples_per_face"], "gt_spacing": d["gt_spacing"],
           "gt_taus": list(d["taus"]), **(config.get("metrics") or {})}
    return {"reconstruction": rec, "metrics": met, "seed": config.get("seed", 0)}


def _value(tree: dict, path: str):
    """``tree["a"]["b"]`` for the dotted path ``"a.b"`` (ValueError naming a missing key)."""
    value = tree
    for key in path.split("."):
        if not isinstance(value, dict) or key not in value:
            raise ValueError(f"from_config: no config key {path!r}")
        value = value[key]
    return value


def method_params(config: dict, method: str, model: str | None = None) -> dict:
    """The full, checked parameters a method gets (for one model): the library defaults, the
    config's ``params``, the values named by ``from_config`` and, for methods with patches, the
    model's ``fixed_patches`` count. Every value is spelled out, so a change of a default reruns
    the jobs it affects.

    Raises
    ------
    ValueError
        naming the method and the unknown key (with the valid ones) or the bad value.
    """
    m = config["methods"][method]
    p = copy.deepcopy(m.get("params") or {})
    tree = {**config, **settings(config)}
    for name, path in (m.get("from_config") or {}).items():
        p[name] = _value(tree, path)
    n = (config.get("fixed_patches") or {}).get(model)
    if m.get("patches") and n:
        p[m.get("patch_count_param", "n_patches")] = int(n)
    return params.to_dict(methods.parse(m["entry"], p, owner=f"method {method!r}"))


def check_methods(config: dict) -> None:
    """Resolve every method's entry and parameters now (see :func:`method_params`)."""
    for method in config["methods"]:
        method_params(config, method)


def evaluate_params(config: dict) -> dict:
    """Keyword arguments of :func:`swfg.evaluate.evaluate` from the settings."""
    s = settings(config)
    rec, met = s["reconstruction"], s["metrics"]
    return {"reconstruction": rec["method"], "sharp_ratio_threshold": rec["sharp_ratio_threshold"],
            "samples_per_face": met["samples_per_face"], "seed": s["seed"],
            "gt_spacing": met["gt_spacing"], "taus": list(met["gt_taus"])}


def paper_patches(model: str, spec: dict):
    """The paper's Table 1 patch count for a stand-in of that name, else None."""
    from ..paper import TABLE1_PATCHES

    return TABLE1_PATCHES.get(model) if spec.get("set") == "standins" else None


def source_inputs(spec: dict) -> list[str]:
    """The source file of a model when it is a file (so touching it reruns that model)."""
    src = spec.get("source")
    return [src] if isinstance(src, str) and Path(src).is_file() else []
