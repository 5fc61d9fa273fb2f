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

# Extractors: "module:function" (see baselines/__init__.py) + parameters. A new method is one
# file in baselines/ plus one entry here.
methods:
  swfg:
    entry: "swfg.pipeline:extract_full"   # returns (wireframe, patch labels, partition)
    label: SWFG
    patches: true                         # also writes *.patches.npz (labels, search curve)
    from_config:                          # parameters taken from the settings below
      seed: seed
      ratio_threshold: reconstruction.sharp_ratio_threshold
    params:                               # swfg.pipeline.SWFGParams; lengths: fraction of diagonal
      # patches (paper §3.3.1); n_patches comes from fixed_patches below (absent -> search)
      seeding: hierarchical               # VSA seeding: hierarchical | incremental | random
      vsa_max_iter: 30
      merge_angle_deg: 10.0               # merge neighbours whose proxies differ by less
      alpha: 0.03                         # normal-variance split threshold (Eq. 1-2)
      separation_factor: 2.0              # the split may raise the patch count to this x n
      relabel: true                       # boundary relabelling (Eq. 3)
      search_n0: 10                       # patch-count search n = n0, n0+step, ... <= n_max
      search_step: 3
      search_n_max: 120
      search_tol: 0.03                    # stop when the relative change stays below tol ...
      search_patience: 3                  # ... for this many steps
      search_objective: hausdorff         # hausdorff (Fig. 6) | energy (L2,1; faster)
      search_samples_per_face: 4.0        # the search's own Hausdorff sampling
      # features (paper §3.3.2-3.3.3)
      crest_kinds: [ridge, valley]
      beta_l_ref: 0.05                    # keep a crest line iff its integral of C_r >= beta * l_ref
      # extension (Eq. 12-14)
      lam: 0.5                            # lambda: curvature vs direction weight
      ext_max_length: 0.1
      ext_tangent_length: 0.02
      # merge (paper §3.3.4)
      dup_tol: 0.01
      dup_tol_edges: 2.5
      dup_min_run: 3.0
      corner_angle_deg: 60.0
      corner_window: 0.02
      sharp_angle_deg: 30.0               # a segment is sharp when its median dihedral >= this
  dihedral:
    entry: "baselines.dihedral:extract"
    label: Dihedral
    params:
      angle_deg: 30.0          # sharp-edge threshold on |dihedral angle|
      corner_angle_deg: 60.0   # split chains where they turn by more than this
      min_length: 0.01         # drop chains shorter than this (fraction of the diagonal)
      include_boundary: true   # add open-boundary edges
      sharp_angle_deg: 30.0    # a curve is "sharp" when its median dihedral >= this
  crest:
    entry: "baselines.crest:extract"
    label: Crest lines
    params:
      filter: ohtake           # ohtake (integrated |k| >= T) | beta (Eq. 10 reading) | none
      T: 1.0                   # Ohtake strength threshold (dimensionless)
      l_ref: 0.05              # beta filter reference length (fraction of the diagonal)
      kinds: [ridge, valley]
      min_length: 0.01         # drop curves shorter than this (fraction of the diagonal)
      refine_normal: true      # vertex normals refined by the cubic fit
      sharp_angle_deg: 30.0

# Per-model fixed SWFG patch count (bypasses the patch-count search), e.g. the paper's Table 1:
#   fixed_patches: {buckle: 20, fighter: 29, gear: 43, holder: 20, latch: 86, mixer: 34,
#                   raised: 51, roller: 74, sofa: 54, tap: 22, telescope: 90, vase: 35}
fixed_patches: {}

reconstruction:
  method: auto                 # auto | cycles | smooth (auto: by the sharp-segment ratio)
  sharp_ratio_threshold: 0.3   # ratio < threshold -> smooth, else cycles (paper §3.3.1)

metrics:
  samples_per_face: 10         # surface samples per face of the larger mesh (Hausdorff, RMS)
  gt_spacing: 0.005            # ground-truth curve sampling step (fraction of the diagonal)
  gt_taus: [0.01, 0.02]        # precision/recall distance thresholds

seed: 0

timeouts:                      # seconds per job; a job over its limit is recorded as failed
  mesh: 600
  extract: 900
  evaluate: 300
  figures: 300

figures:
  enabled: true
