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
    sharp_ratio_threshold, sharp_angle_deg) and ``metrics`` (samples_per_face, max_samples,
    engine, gt_spacing, gt_taus)."""
    from ..evaluate import evaluate
    from ..wireframe import SHARP_ANGLE_DEG

    d = {k: v.default for k, v in inspect.signature(evaluate).parameters.items()
         if v.default is not inspect.Parameter.empty}
    rec = {"method": d["reconstruction"], "sharp_ratio_threshold": d["sharp_ratio_threshold"],
           "sharp_angle_deg": SHARP_ANGLE_DEG, **(config.get("reconstruction") or {})}
    met = {"samples_per_face": d["samples_per_face"], "max_samples": d["max_samples"],
           "engine": d["engine"], "gt_spacing": d["gt_spacing"],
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
            for model in v.per_model or [None]:
                method_params(config, v.method, model, v.overrides_on(model))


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
    per_model : ``{model: overrides}`` set over ``overrides`` on that model (e.g. the paper's
        Table 1 patch count of each stand-in)
    """

    study: str
    method: str
    name: str
    overrides: dict = field(default_factory=dict, hash=False, compare=False)
    models: tuple | None = None
    keys: dict = field(default_factory=dict, hash=False, compare=False)
    per_model: dict = field(default_factory=dict, hash=False, compare=False)

    def overrides_on(self, model) -> dict:
        """The overrides of this variant on ``model`` (``per_model``'s over ``overrides``)."""
        return _merge(params.nest(self.overrides), params.nest(self.per_model.get(model) or {}))


def enabled(section: dict, default: bool) -> bool:
    """``section["enabled"]`` (a config section such as ``sweeps``), ``default`` when absent; the
    strings "true"/"false" count as booleans (``--config`` passes nested values as strings)."""
    return str((section or {}).get("enabled", default)).lower() != "false"


def table2_methods(config: dict) -> list[str]:
    """The methods of Table 2 (and its figures, pages and sweeps): every configured method but
    those with ``table2: false``, which only run when a study compares them or their files are
    asked for."""
    return [m for m, spec in config["methods"].items() if spec.get("table2", True)]


def sweep_variants(config: dict) -> list[Variant]:
    """The rate-distortion sweeps (issue #13): for every method with a ``sweep: {param,
    values}`` entry, one variant per value, named ``{param}={value}``; none when
    ``sweeps.enabled`` is false. ``sweeps.models`` restricts them to some models."""
    sw = config.get("sweeps") or {}
    if not enabled(sw, True):
        return []
    models = tuple(sw["models"]) if sw.get("models") else None
    out = []
    for method in table2_methods(config):
        spec = config["methods"][method].get("sweep")
        if not spec:
            continue
        for value in spec["values"]:
            out.append(Variant("sweeps", method, f"{spec['param']}={value:g}",
                               {spec["param"]: value}, models,
                               {"param": spec["param"], "value": value}))
    return out


ABLATION_STEPS = {
    "no_merge": ("no coplanar merge (§3.3.1 a)", {"patches.merge_angle_deg": None}),
    "no_alpha": ("no alpha separation (§3.3.1 b)", {"patches.alpha": None}),
    "no_relabel": ("no boundary relabelling (Eq. 3)", {"patches.relabel": False}),
    "no_smoothing": ("no Alg. 1 smoothing (§3.3.4)", {"patches.smooth": False}),
    "no_crest": ("no crest lines (§3.3.2-3)", {"features.kinds": []}),
    "no_extension": ("no extension (Eq. 12-14)", {"extension.max_length": 0}),
    "fixed_n": ("fixed n = paper Table 1 (no search)", {}),
}
"""The ablation study's variants of SWFG: name → (label, the overrides that switch one step off,
each documented where the parameter is declared). ``fixed_n`` replaces the patch-count search by
the paper's Table 1 proxy count of the stand-in of that name (:func:`paper_patches`, set per model);
a model without one (every non-stand-in) has no such point: N.A., with the reason
:data:`NO_TABLE1`."""

NO_TABLE1 = "no paper Table 1 patch count (not a stand-in)"


def ablation_models(config: dict) -> dict:
    """``{model: spec}`` the ablation runs on: ``ablation.models`` (empty: every model of the
    run, by default the 12 stand-ins).

    Raises
    ------
    ValueError
        ``ablation.models`` naming a model outside the run, or ``ablation.method`` /
        ``ablation.compare`` naming an unknown method.
    """
    ab = config.get("ablation") or {}
    run = select_models(config)
    for key in ("method", "compare"):
        names = ab.get(key) or []
        names = [names] if isinstance(names, str) else names
        unknown = sorted(set(names) - set(config["methods"]))
        if unknown:
            raise ValueError(f"ablation.{key}: unknown method(s) {unknown}; known: {sorted(config['methods'])}")
    wanted = ab.get("models") or list(run)
    unknown = sorted(set(wanted) - set(run))
    if unknown:
        raise ValueError(f"ablation.models: {unknown} are not models of this run; known: {sorted(run)}")
    return {m: run[m] for m in wanted}


def ablation_variants(config: dict) -> list[Variant]:
    """The ablation study (issue #16): ``ablation.method`` (SWFG) with each step of
    :data:`ABLATION_STEPS` switched off, over :func:`ablation_models`; ``fixed_n`` only on the
    models with a paper Table 1 count (none: no ``fixed_n`` variant)."""
    ab = config.get("ablation") or {}
    if not ab.get("method"):
        return []
    models = ablation_models(config)
    out = []
    for name, (label, overrides) in ABLATION_STEPS.items():
        keys = {"step": label}
        if name == "fixed_n":
            n = {m: paper_patches(m, spec) for m, spec in models.items()}
            n = {m: {"n_patches": int(k)} for m, k in n.items() if k is not None}
            if n:
                out.append(Variant("ablation", ab["method"], name, {}, tuple(n), keys, n))
            continue
        out.append(Variant("ablation", ab["method"], name, overrides, tuple(models), keys))
    return out


def ablation_rows(config: dict, models=None) -> list[dict]:
    """The rows of the ablation table and figure (:mod:`swfg.ablation`), in order: the full
    ``ablation.method``, each variant of :data:`ABLATION_STEPS`, each ``ablation.compare``
    method; each ``{"method", "variant", "label", "same": [models where the variant resolves
    to the method's own run, whose numbers it shows], "skipped": {model: reason}}``.
    ``models``: the run's (None: :func:`select_models`)."""
    labels = {m: config["methods"][m].get("label", m) for m in config["methods"]}
    method, *compare = study_methods(config, "ablation")
    found = variants(config, list(models if models is not None else select_models(config)))
    found = found.get("ablation", {})
    wanted = list(ablation_models(config))
    rows = [{"method": method, "variant": DEFAULT, "label": f"{labels[method]} (full)",
             "same": [], "skipped": {}}]
    for name, (label, _) in ABLATION_STEPS.items():
        v = found.get((method, name))
        ran = list(v.models) if v is not None else []
        rows.append({"method": method, "variant": name, "label": label,
                     "same": [m for m in ran if is_default(config, v, m)],
                     "skipped": {m: NO_TABLE1 for m in wanted if m not in ran}})
    rows += [{"method": m, "variant": DEFAULT, "label": labels[m], "same": [], "skipped": {}}
             for m in compare]
    return rows


STUDIES = {"sweeps": sweep_variants, "ablation": ablation_variants}
"""Study name → function ``config -> [Variant]``. A new study of method variants is one
function here; its extraction, evaluation and summary rules come from
workflow/rules/variants.smk."""


def study_methods(config: dict, study: str) -> list:
    """The methods whose own runs a study's summary lists (as variant ``default``): every
    Table 2 method for the sweeps; for the ablation ``ablation.method`` and ``ablation.compare``."""
    if study == "ablation":
        ab = config.get("ablation") or {}
        compare = ab.get("compare") or []
        return [ab["method"], *([compare] if isinstance(compare, str) else compare)]
    return table2_methods(config)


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
    return method_params(config, v.method, model, v.overrides_on(model)) == method_params(config, v.method, model)


def evaluate_params(config: dict) -> dict:
    """Keyword arguments of :func:`swfg.evaluate.evaluate` from the settings."""
    s = settings(config)
    rec, met = s["reconstruction"], s["metrics"]
    return {"reconstruction": rec["method"], "sharp_ratio_threshold": rec["sharp_ratio_threshold"],
            "samples_per_face": met["samples_per_face"], "max_samples": met["max_samples"],
            "engine": met["engine"], "seed": s["seed"], "gt_spacing": met["gt_spacing"], "taus": list(met["gt_taus"])}


def paper_patches(model: str, spec: dict):
    """The paper's Table 1 patch count for a stand-in of that name, else None."""
    from ..paper import TABLE1_PATCHES

    return TABLE1_PATCHES.get(model) if spec.get("set") == "standins" else None


def source_inputs(spec: dict) -> list[str]:
    """The source file of a model when it is a file (so touching it reruns that model)."""
    src = spec.get("source")
    return [src] if isinstance(src, str) and Path(src).is_file() else []
