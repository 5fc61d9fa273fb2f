# Shared by all the .smk files: the models and methods of this run, resolved and checked now
# (swfg.harness.config), so a bad config fails before any job runs.
import re

from swfg.harness import config as cfg
from swfg.tables import TABLES, TABLE_FORMATS

MODELS = cfg.select_models(config)  # {model: spec}
if not MODELS:
    raise ValueError("no models: the mesh sets are empty or config 'models' selects none")
cfg.check_methods(config)
METHODS = list(config["methods"])
PATCH_METHODS = [m for m in METHODS if config["methods"][m]["patches"]]
LABELS = {m: config["methods"][m].get("label", m) for m in METHODS}
SETTINGS = cfg.settings(config)
JOB_SCRIPT = "../scripts/job.py"
# {study: {(method, name): Variant}}: methods run with overridden parameters (variants.smk)
VARIANTS = cfg.variants(config, list(MODELS))
STUDIES = list(VARIANTS)


def alternation(names):
    """Regex matching exactly these names (never matches when empty)."""
    return "|".join(re.escape(n) for n in names) or "(?!)"


def extract_params(w):
    """A job's method: its entry, its full resolved parameters, the evaluation's sharp rule."""
    return method_spec(w.method, w.model)


def point_params(v, model):
    """:func:`extract_params` of the :class:`swfg.harness.config.Variant` ``v`` on ``model``."""
    return method_spec(v.method, model, v.overrides)


def method_spec(method, model, overrides=None):
    return {
        "entry": config["methods"][method]["entry"],
        "params": cfg.method_params(config, method, model, overrides),
        "sharp_angle_deg": SETTINGS["reconstruction"]["sharp_angle_deg"],
    }


def runtime(job):
    """Minutes for a cluster's time limit: the job's own timeout plus a minute."""
    return int(config["timeouts"][job] // 60 + 1)


def table_outputs(flag=True):
    """``{table_fmt: path}`` of every table; the HTML versions flagged for the report."""
    out = {}
    for name in TABLES:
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
FIGURE_FILES = ["results/figures/table2_bars.png"]
if config["figures"]["enabled"]:
    FIGURE_FILES += expand("results/figures/methods/{model}.png", model=MODELS)
    FIGURE_FILES += expand(
        "results/figures/{kind}/{method}/{model}.png",
        kind=["search", "panel"],
        method=PATCH_METHODS,
        model=MODELS,
    )
