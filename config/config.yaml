# swfg-bench experiment settings; validated (and defaults filled) by config/schema.yaml.
# Override any key on the command line, e.g.
#   snakemake --cores 2 --config models=[gear,vase]
#   snakemake --cores 2 --config 'meshsets=[{type: folder, path: /data/hexme}]'

# Mesh sets: standins (the paper's 12 names as parametric CAD stand-ins, built with gmsh),
# gmsh-examples (STEP files shipped with gmsh), folder (any folder of mesh/CAD files).
meshsets:
  - type: standins

# Run only these models (empty = all models of the mesh sets).
models: []

# Extractors: "module:function" whose `params` annotation is its parameter dataclass (see
# swfg/methods.py). A new method is one file in baselines/ plus one entry here. `params` holds only
# what differs from the library defaults, which are documented where they are declared:
#   swfg      swfg.pipeline.SWFGParams (one dataclass per step: vsa, patches, search, features,
#             extension, merge), e.g. params: {search: {tol: 0.05}, patches: {alpha: 0.02}}
#   dihedral  baselines.dihedral.DihedralParams
#   crest     baselines.crest.CrestParams
# Every resolved value (defaults included) is a job parameter, so changing one reruns its jobs.
methods:
  swfg:
    entry: "swfg.pipeline:extract"
    label: SWFG
    patches: true                 # also writes *.patches.npz (labels, search curve)
    from_config: &swfg_from_config  # parameters taken from the settings below
      seed: seed
      ratio_threshold: reconstruction.sharp_ratio_threshold
      sharp_angle_deg: reconstruction.sharp_angle_deg
    sweep: {param: n_patches, values: [6, 12, 24, 48]}      # fixed VSA proxy counts, log-spaced
  dihedral:
    entry: "baselines.dihedral:extract"
    label: Dihedral
    sweep: {param: angle_deg, values: [5, 10, 30, 45, 75]}  # 30 = the default: not run twice
  crest:
    entry: "baselines.crest:extract"
    label: Crest lines
    sweep: {param: T, values: [0.03, 0.1, 0.3, 1, 3]}       # Ohtake strength; 1 = the default
  # SWFG + ours beyond the paper: straightened boundaries (swfg.straighten). `table2: false`:
  # compared with SWFG in the ablation (`make ablation`), not run by `make reproduce` (the
  # ablation measured it no better than SWFG, and it cost 15 % of make reproduce's time)
  swfg_plus:
    entry: "swfg.pipeline:extract"
    label: SWFG+
    patches: true
    table2: false
    params: {boundaries: {straighten: true}}
    from_config: *swfg_from_config

# Per-model fixed SWFG patch count (bypasses the patch-count search), e.g. the paper's Table 1:
#   fixed_patches: {buckle: 20, fighter: 29, gear: 43, holder: 20, latch: 86, mixer: 34,
#                   raised: 51, roller: 74, sofa: 54, tap: 22, telescope: 90, vase: 35}
fixed_patches: {}

# Evaluation (defaults: swfg.evaluate.evaluate and swfg.wireframe.SHARP_ANGLE_DEG):
#   reconstruction: {method: auto | cycles | smooth, sharp_ratio_threshold: 0.3 (ratio < it ->
#                    smooth, else cycles; paper §3.3.1), sharp_angle_deg: 30 (a curve is sharp
#                    when its median dihedral is at least this; applied to every method)}
#   metrics: {samples_per_face: 10, max_samples: 3000000 (per direction, from 300k faces up;
#             null: 10 per face at any size), gt_spacing: 0.005, gt_taus: [0.01, 0.02]}
reconstruction: {}
metrics: {}

seed: 0

# Per-job wall-clock limits in seconds (defaults in config/schema.yaml: mesh 600, extract 900,
# evaluate 300, figures 300); a job over its limit is recorded as failed.
timeouts: {}

# Rate-distortion sweeps (each method's `sweep:` above): every value is extracted and evaluated
# exactly as for Table 2, under results/sweeps/{method}/{param}={value}/; they feed
# results/figures/ratedistortion/{model}.png and results/tables/table2_budget.*.
# `enabled: false` drops them (and those outputs) from the DAG; `models: [gear]` sweeps only some.
sweeps:
  enabled: true

# Ablation of SWFG's steps (swfg.harness.config.ABLATION_STEPS: no coplanar merge, no alpha
# separation, no Eq. 3 relabelling, no Alg. 1 smoothing, no crest lines, no extension, the paper's
# Table 1 n instead of the search), beside full SWFG and swfg_plus: results/ablation/,
# results/tables/ablation.*, results/figures/ablation.png. `snakemake ablation` (or `make
# ablation`) builds them whatever `enabled` says; `enabled: true` also puts them in the default
# target (make reproduce: about 7 more SWFG runs per model). `models: [gear, vase]` restricts it.
ablation:
  enabled: false

figures:
  enabled: true
