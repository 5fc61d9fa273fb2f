$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  swfg-bench experiment settings (config/config.yaml). Snakemake's `validate` checks the
  merged config against this schema and fills the defaults given here.
type: object
properties:
  meshsets:
    type: array
    minItems: 1
    description: mesh sets whose models are run; model names must be unique across sets
    default: [{type: standins}]
    items:
      type: object
      required: [type]
      properties:
        type: {type: string, enum: [standins, gmsh-examples, folder]}
        path: {type: string, description: "folder sets: the folder of OBJ/PLY/STL/OFF/STEP/BREP/IGES files"}
        n_triangles:
          description: "CAD files: target triangle count (a digit string from --config is accepted)"
          oneOf:
            - {type: integer, minimum: 100}
            - {type: string, pattern: "^[1-9][0-9]{2,}$"}
      additionalProperties: true
  models:
    type: array
    items: {type: string}
    default: []
    description: run only these models (empty = every model of the mesh sets)
  methods:
    type: object
    minProperties: 1
    description: >
      extractors to compare. Each is an importable "module:function" with the signature
      extract(V, F, params, topo) -> Wireframe or swfg.methods.Extraction whose `params` is
      annotated with its parameter dataclass; `params` are checked against that dataclass when
      the Snakefile is parsed (unknown keys fail with the list of valid ones).
    additionalProperties:
      type: object
      required: [entry]
      properties:
        entry: {type: string, pattern: "^[A-Za-z_][\\w.]*:[A-Za-z_]\\w*$"}
        params: {type: object, default: {}}
        patches: {type: boolean, default: false, description: "writes per-face patch labels (*.patches.npz)"}
        patch_count_param: {type: string, default: n_patches}
        from_config:
          type: object
          default: {}
          additionalProperties: {type: string}
          description: "params filled from other config keys, {param: dotted.config.key}"
        label: {type: string, description: "name shown in tables and figures"}
        table2:
          type: boolean
          default: true
          description: >
            false: the method is not run for Table 2 (nor its figures, 3D pages and sweeps) but
            can be run by a study that compares it (ablation.compare) or by asking for its files
        sweep:
          type: object
          description: >
            the one parameter that trades wireframe size for fidelity and the values swept
            (rate-distortion curves, table2_budget); each value is a variant run of the method
          required: [param, values]
          properties:
            param: {type: string, description: "a parameter of the method (dotted keys allowed)"}
            values:
              type: array
              minItems: 1
              uniqueItems: true
              items: {type: number}
          additionalProperties: false
      additionalProperties: false
  fixed_patches:
    type: object
    default: {}
    additionalProperties: {type: integer, minimum: 1}
    description: per-model fixed patch count for patch methods (absent = patch-count search)
  reconstruction:
    type: object
    default: {}
    properties:
      method: {type: string, enum: [auto, cycles, smooth]}
      sharp_ratio_threshold: {type: number, minimum: 0, maximum: 1}
      sharp_angle_deg: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 180}
    additionalProperties: false
  metrics:
    type: object
    default: {}
    properties:
      samples_per_face: {type: integer, minimum: 1}
      max_samples: {type: [integer, "null"], minimum: 1}  # per direction; null: no cap
      engine: {enum: [libigl, meshlab]}  # point-to-surface distances (swfg.metrics.ENGINES)
      gt_spacing: {type: number, exclusiveMinimum: 0}
      gt_taus:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 1
    additionalProperties: false
  seed:
    type: integer
    minimum: 0
    default: 0
    description: seed for every random choice (surface sampling; methods that take `seed`)
  memory_limit_mb:
    type: number
    exclusiveMinimum: 0
    description: >
      refuse (as a failed record naming the estimate) a model whose extraction or evaluation is
      estimated to need more memory than this (default: the memory available when the job starts)
  timeouts:
    type: object
    default: {}
    description: per-job wall-clock limit in seconds; a job over it is recorded as failed
    properties:
      mesh: {type: number, exclusiveMinimum: 0, default: 600}
      extract: {type: number, exclusiveMinimum: 0, default: 900}
      evaluate: {type: number, exclusiveMinimum: 0, default: 300}
      figures: {type: number, exclusiveMinimum: 0, default: 300}
    additionalProperties: false
  sweeps:
    type: object
    default: {}
    description: the rate-distortion sweeps declared by the methods' `sweep` entries
    properties:
      enabled:
        description: "false: no sweep jobs, figures or table2_budget (--config gives strings: 'false' accepted)"
        default: true
        oneOf:
          - {type: boolean}
          - {type: string, enum: ["true", "false", "True", "False"]}
      models:
        type: array
        items: {type: string}
        default: []
        description: sweep only these models (empty = every model of the run)
    additionalProperties: false
  ablation:
    type: object
    default: {}
    description: the ablation study of SWFG's steps (swfg.harness.config.ABLATION_STEPS); `snakemake ablation` builds it whatever `enabled` says
    properties:
      enabled:
        description: "true: the ablation table and figure are part of the default target (make reproduce); --config strings 'true'/'false' accepted"
        default: false
        oneOf:
          - {type: boolean}
          - {type: string, enum: ["true", "false", "True", "False"]}
      models:
        type: array
        items: {type: string}
        default: []
        description: run the ablation on these models only (empty = every model of the run)
      method:
        type: string
        default: swfg
        description: the method whose steps are switched off one at a time (its parameters must be SWFG's)
      compare:
        type: array
        items: {type: string}
        default: [swfg_plus]
        description: methods shown beside the ablation's variants (their own Table 2 runs)
    additionalProperties: false
  figures:
    type: object
    default: {}
    properties:
      enabled: {type: boolean, default: true}
    additionalProperties: false
required: [meshsets, methods]
additionalProperties: false
