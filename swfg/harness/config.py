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
from dataclasses import dataclass, field, replace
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


def method_params(config: dict, method: str, model: str | None = None,
                  overrides: dict | None = None) -> dict:
    """The full, checked parameters a method gets (for one model): the library defaults, the
    config's ``params``, the values named by ``from_config``, for methods with patches the
    model's ``fixed_patches`` count and, last, ``overrides`` (nested or dotted keys: a
    :class:`Variant`'s). Every value is spelled out, so a change of a default reruns the jobs it
    affects.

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
    if overrides:
        p = _merge(params.nest(p), params.nest(overrides))
    return params.to_dict(methods.parse(m["entry"], p, owner=f"method {method!r}"))


def _merge(base: dict, extra: dict) -> dict:
    """Nested dict ``base`` with ``extra``'s leaves written over it."""
    out = dict(base)
    for k, v in extra.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def check_methods(config: dict) -> None:
    """Resolve every method's entry and parameters now (see :func:`method_params`), and every
    variant's (:func:`variants`), so a bad sweep value fails at parse time too."""
    for method in config["methods"]:
        method_params(config, method)
    for study in variants(config, None).values():
        for v in study.values():
            method_params(config, v.method, None, v.overrides)


# --------------------------------------------------------------------------------------------
# variants: a method with overridden parameters, run and evaluated over some models, results
# under their own folder results/{study}/{method}/{variant}/ (workflow/rules/variants.smk)


@dataclass(frozen=True)
class Variant:
    """One method run with some parameters overridden, as a study of the workflow.

    study : the results folder (``results/{study}/``) and the group collected into
        ``results/{study}/summary.csv``
    method : the method (a key of the config's ``methods``)
    name : folder name of the variant, unique within (study, method); ``default`` is reserved
        for the method's own Table 2 run
    overrides : method parameters set over the resolved ones (:func:`method_params`)
    models : the models it runs on (None: every model of the run)
    keys : extra columns of its rows in the study's summary (e.g. the swept parameter, value)
    """

    study: str
    method: str
    name: str
    overrides: dict = field(default_factory=dict, hash=False, compare=False)
    models: tuple | None = None
    keys: dict = field(default_factory=dict, hash=False, compare=False)


def sweep_variants(config: dict) -> list[Variant]:
    """The rate-distortion sweeps (issue #13): for every method with a ``sweep: {param,
    values}`` entry, one variant per value, named ``{param}={value}``; none when
    ``sweeps.enabled`` is false. ``sweeps.models`` restricts them to some models."""
    sw = config.get("sweeps") or {}
    if str(sw.get("enabled", True)).lower() == "false":  # --config passes nested values as strings
        return []
    models = tuple(sw["models"]) if sw.get("models") else None
    out = []
    for method, m in config["methods"].items():
        spec = m.get("sweep")
        if not spec:
            continue
        for value in spec["values"]:
            out.append(Variant("sweeps", method, f"{spec['param']}={value:g}",
                               {spec["param"]: value}, models,
                               {"param": spec["param"], "value": value}))
    return out


STUDIES = {"sweeps": sweep_variants}
"""Study name → function ``config -> [Variant]``. A new study of method variants (e.g. an
ablation of SWFG's steps) is one function here; its extraction, evaluation and summary rules
come from workflow/rules/variants.smk."""


def variants(config: dict, models=None) -> dict:
    """``{study: {(method, name): Variant}}`` of every study with variants, each variant's
    ``models`` resolved against ``models`` (the run's models; None keeps them as declared).

    Raises
    ------
    ValueError
        a variant of an unknown method, a duplicate or reserved name, or models outside the run.
    """
    out: dict = {}
    for study, make in STUDIES.items():
        found = {}
        for v in make(config):
            if v.method not in config["methods"]:
                raise ValueError(f"{study}: variant {v.name!r} of unknown method {v.method!r}")
            if v.name == DEFAULT or (v.method, v.name) in found:
                raise ValueError(f"{study}: variant name {v.name!r} of {v.method!r} is "
                                 f"{'reserved' if v.name == DEFAULT else 'used twice'}")
            if models is not None:
                unknown = sorted(set(v.models or ()) - set(models))
                if unknown:
                    raise ValueError(f"{study}: models {unknown} are not in this run")
                v = replace(v, models=tuple(m for m in models if v.models is None or m in v.models))
            found[(v.method, v.name)] = v
        if found:
            out[study] = found
    return out


DEFAULT = "default"
"""The variant name of a method's own run (its Table 2 outputs), listed in every study."""


def is_default(config: dict, v: Variant, model: str) -> bool:
    """True when the variant's resolved parameters equal the method's own for ``model``: its
    results are then the Table 2 job's, which is not run twice."""
    return method_params(config, v.method, model, v.overrides) == method_params(config, v.method, model)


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
