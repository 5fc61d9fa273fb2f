# swfg-bench: SWFG and baselines over mesh sets -> wireframes -> reconstructions -> metrics
# -> tables, figures and `snakemake --report`. Settings: config/config.yaml (schema:
# config/schema.yaml; method parameters: their library defaults). Jobs run through
# swfg.harness: a model that fails gets a `status: failed` record and shows as N.A.; every other
# model completes.
from snakemake.utils import min_version, validate

min_version("8.0")


configfile: f"{workflow.basedir}/config/config.yaml"


validate(config, f"{workflow.basedir}/config/schema.yaml")


include: "workflow/rules/common.smk"


wildcard_constraints:
    model=alternation(MODELS),
    method=alternation(DECLARED),


include: "workflow/rules/meshes.smk"
include: "workflow/rules/extract.smk"
include: "workflow/rules/reconstruct.smk"
include: "workflow/rules/metrics.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/view.smk"
include: "workflow/rules/variants.smk"
include: "workflow/rules/sweeps.smk"
include: "workflow/rules/ablation.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        TABLE_FILES,
        FIGURE_FILES,
        VIEW_FILES if config["figures"]["enabled"] else [],
        SWEEP_FILES,
        ABLATION_FILES if cfg.enabled(config["ablation"], False) else [],
    default_target: True
