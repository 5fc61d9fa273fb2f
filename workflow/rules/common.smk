# Shared by all the .smk files: the models and methods of this run, resolved and checked now
# (swfg.harness.config), so a bad config fails before any job runs.
import functools
import re

from swfg.harness import config as cfg
from swfg.tables import TABLES, TABLE_FORMATS

MODELS = cfg.select_models(config)  # {model: spec}
if not MODELS:
    raise ValueError("no models: the mesh sets are empty or config 'models' selects none")
cfg.check_methods(config)
# every method a job can run (Table 2's, and those only a study compares, `table2: false`) ...
DECLARED = list(config["methods"])
# ... and Table 2's: its tables, figures, 3D pages and sweeps
METHODS = cfg.table2_methods(config)
PATCH_METHODS = [m for m in DECLARED if config["methods"][m]["patches"]]
TABLE2_PATCH_METHODS = [m for m in PATCH_METHODS if m in METHODS]
LABELS = {m: config["methods"][m].get("label", m) for m in DECLARED}
SETTINGS = cfg.settings(config)
JOB_SCRIPT = "../scripts/job.py"
# {study: {(method, name): Variant}}: methods run with overridden parameters (variants.smk)
VARIANTS = cfg.variants(config, list(MODELS))
STUDIES = list(VARIANTS)
# the models a study's summary covers, where not every model of the run
STUDY_MODELS = {"ablation": list(cfg.ablation_models(config))} if "ablation" in VARIANTS else {}


def alternation(names):
    """Regex matching exactly these names (never matches when empty)."""
    return "|".join(re.escape(n) for n in names) or "(?!)"


def extract_params(w):
    """A job's method: its entry, its full resolved parameters, the evaluation's sharp rule."""
    return method_spec(w.method, w.model)


def point_params(v, model):
    """:func:`extract_params` of the :class:`swfg.harness.config.Variant` ``v`` on ``model``."""
    return method_spec(v.method, model, v.overrides_on(model))


def method_spec(method, model, overrides=None):
    return {
        "entry": config["methods"][method]["entry"],
        "params": cfg.method_params(config, method, model, overrides),
        "sharp_angle_deg": SETTINGS["reconstruction"]["sharp_angle_deg"],
    }


def runtime(job):
    """Minutes for a cluster's time limit: the job's own timeout plus a minute."""
    return int(config["timeouts"][job] // 60 + 1)


def table_outputs(flag=True, names=TABLES):
    """``{table_fmt: path}`` of every table in ``names``; the HTML versions flagged for the report."""
    out = {}
    for name in names:
        for fmt in TABLE_FORMATS:
            path = f"results/tables/{name}.{fmt}"
            if flag and fmt == "html":
                path = report(
                    path,
                    caption=f"../report/{name}.rst",
                    category="Tables",
                    labels={"table": name},
                )
            out[f"{name}_{fmt}"] = path
    return out


# plain paths for `rule all` (report flags resolve captions relative to the rule's own file)
TABLE_FILES = list(table_outputs(flag=False).values())
# a model's pictures (figures.smk) and one method's 3D page of it (view.smk)
METHODS_PNG = "results/figures/methods/{model}.png"
SEARCH_PNG = "results/figures/search/{method}/{model}.png"
PANEL_PNG = "results/figures/panel/{method}/{model}.png"
VIEW_PAGE = "results/views/{method}/{model}.html"
FIGURE_FILES = ["results/figures/table2_bars.png"]
if config["figures"]["enabled"]:
    FIGURE_FILES += expand(METHODS_PNG, model=MODELS)
    FIGURE_FILES += expand([SEARCH_PNG, PANEL_PNG], method=TABLE2_PATCH_METHODS, model=MODELS)


# the pictures and 3D pages of one model (figures.smk; called there, once the rules it names exist)


def model_figure_files():
    """``(inputs, outputs, parts)`` of :rule:`model_figures`: named inputs and outputs (paths
    with the ``{model}`` wildcard) and the parts of the job, each naming its own inputs and
    outputs by those names (:func:`swfg.harness.jobs.batch`)."""
    one = lambda path, m: expand(path, method=m, allow_missing=True)[0]
    inputs = {"mesh": rules.mesh.output.mesh, "record_mesh": rules.mesh.output.record}
    outputs, parts = {}, []
    for m in METHODS:
        inputs |= {f"wire_{m}": one(rules.extract.output.wire, m),
                   f"record_extract_{m}": one(rules.extract.output.record, m),
                   f"metrics_{m}": one(rules.evaluate.output.metrics, m)}
        if m in PATCH_METHODS:
            inputs |= {f"patches_{m}": one(rules.extract_with_patches.output.patches, m),
                       f"recon_{m}": one(rules.evaluate.output.recon, m)}
    outputs["methods"] = report(
        METHODS_PNG,
        caption="../report/fig_methods.rst",
        category="Figures",
        subcategory="Wireframes of all methods",
        labels={"model": "{model}"},
    )
    parts.append({"job": "figure_methods", "output": {"png": "methods"},
                  "input": {"mesh": "mesh", "record_mesh": "record_mesh",
                            "wire": [f"wire_{m}" for m in METHODS],
                            "metrics": [f"metrics_{m}" for m in METHODS]},
                  "params": {"methods": METHODS, "labels": LABELS}})
    for m in METHODS:
        outputs[f"view_{m}"] = one(VIEW_PAGE, m)
        parts.append({"job": "view", "wildcards": {"method": m}, "output": {"html": f"view_{m}"},
                      "input": {"mesh": "mesh", "record_mesh": "record_mesh", "wire": f"wire_{m}",
                                "record_extract": f"record_extract_{m}",
                                **({"patches": f"patches_{m}"} if m in PATCH_METHODS else {})}})
        if m not in PATCH_METHODS:
            continue
        outputs[f"search_{m}"] = report(
            one(SEARCH_PNG, m),
            caption="../report/fig_search.rst",
            category="Figures",
            subcategory="Patch-count search (Fig. 6)",
            labels={"model": "{model}", "method": LABELS[m]},
        )
        outputs[f"panel_{m}"] = report(
            one(PANEL_PNG, m),
            caption="../report/fig_panel.rst",
            category="Figures",
            subcategory="Original, patches, wireframe, reconstruction (Fig. 14)",
            labels={"model": "{model}", "method": LABELS[m]},
        )
        parts.append({"job": "figure_search", "wildcards": {"method": m},
                      "output": {"png": f"search_{m}"},
                      "input": {"record_extract": f"record_extract_{m}"},
                      "params": {"paper_n": None}})
        parts.append({"job": "figure_panel", "wildcards": {"method": m},
                      "output": {"png": f"panel_{m}"},
                      "input": {k: f"{k}_{m}" for k in ("patches", "wire", "record_extract",
                                                         "recon", "metrics")}
                               | {"mesh": "mesh", "record_mesh": "record_mesh"},
                      "params": {"label": LABELS[m]}})
    return inputs, outputs, parts


# variant points (workflow/rules/variants.smk): where their files are, which jobs run them


def variant_file(study, method, name, model, kind):
    """Where a variant point's ``kind`` file (wire.json, wire.obj, record.json, metrics.json) is."""
    return f"results/{study}/{method}/{name}/{model}.{kind}"


VARIANT_KINDS = {"wire": "wire.json", "obj": "wire.obj", "record": "record.json", "metrics": "metrics.json"}


def variant_groups():
    """``[(study, method, models, [Variant])]``: the variants one job runs, grouped so that they
    share their models; variants that resolve to the method's own run on every model are left
    out (the Table 2 job is that point)."""
    groups = {}
    for study, vs in VARIANTS.items():
        for (method, name), v in vs.items():
            if all(cfg.is_default(config, v, model) for model in v.models):
                continue
            groups.setdefault((study, method, v.models), []).append(v)
    return [(s, m, models, vs) for (s, m, models), vs in groups.items()]


def study_points(study, models=None):
    """Every (method, variant, model) point of a study, the methods' own runs included: dicts of
    the summary's key columns plus the ``metrics`` and ``record`` paths holding its results."""
    return _study_points(study, tuple(models or STUDY_MODELS.get(study, MODELS)))


@functools.lru_cache(maxsize=None)  # input functions ask once per job; parameters resolve once
def _study_points(study, models):
    pts = []
    for model in models:
        for method in cfg.study_methods(config, study):
            own = {"metrics": expand(rules.evaluate.output.metrics, method=method, model=model)[0],
                   "record": expand(rules.extract.output.record, method=method, model=model)[0]}
            mine = {"study": study, "method": method, "variant": cfg.DEFAULT, "model": model,
                    "default": True, **own}
            pts.append(mine)
            for (m, name), v in VARIANTS[study].items():
                if m != method or model not in v.models:
                    continue
                key = {"study": study, "method": method, "variant": name, "model": model, **v.keys}
                if cfg.is_default(config, v, model):
                    mine.update({k: x for k, x in key.items() if k != "variant"})
                    continue
                pts.append({**key, "default": False,
                            "metrics": variant_file(study, method, name, model, "metrics.json"),
                            "record": variant_file(study, method, name, model, "record.json")})
    return pts


def point_keys(points):
    """The summary's key columns of ``points`` (paths dropped)."""
    return [{k: v for k, v in p.items() if k not in ("metrics", "record")} for p in points]
