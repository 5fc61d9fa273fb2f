# Shared by all the .smk files: the models and methods of this run, wildcard regexes, and the
# small parameter helpers the rules call (the logic lives in swfg.stages).
import re

from swfg import stages
from swfg.tables import TABLES, TABLE_FORMATS

MODELS = stages.select_models(config)  # {model: spec}
if not MODELS:
    raise ValueError("no models: the mesh sets are empty or config 'models' selects none")
METHODS = list(config["methods"])
PATCH_METHODS = [m for m in METHODS if config["methods"][m]["patches"]]
LABELS = {m: config["methods"][m].get("label", m) for m in METHODS}


def alternation(names):
    """Regex matching exactly these names (never matches when empty)."""
    return "|".join(re.escape(n) for n in names) or "(?!)"


def extract_params(w):
    return {
        "entry": config["methods"][w.method]["entry"],
        "params": stages.method_params(config, w.method, w.model),
    }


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
