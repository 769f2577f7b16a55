# JSON Schema (draft 2020-12) of config/config.yaml, checked by snakemake.utils.validate
# in workflow/rules/common.smk before any job is scheduled. It checks structure and types;
# cradle.config.validate then checks every section (ranges, names, blocks, sizes) with messages
# that name the key path. Units: p_gt in Pa, velocity in m/s, x_f23 in um.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: cradle workflow config
type: object
# Top level: exactly cradle.config.TOP_LEVEL_KEYS (a misspelled section is an error here, as in
# cradle.config.validate; a test keeps the two lists equal). The sections without a schema below
# are checked by their validators only; inside a study every key is checked (a typo is an error).
additionalProperties: false
properties:
  figures: {description: "Figures 5-12 (cradle.config.figures)"}
  uncertainty: {description: "uncertainty studies (cradle.config.uncertainty)"}
  simultaneous: {description: "the simultaneous model's study (cradle.config.simultaneous)"}
  work_precision: {description: "work-precision studies (cradle.config.work_precision)"}
  regime_maps: {description: "regime maps (cradle.config.regime)"}
  calibration: {description: "the calibration study (cradle.config.calibration)"}
  piezoviscous: {description: "the piezoviscous study (cradle.config.piezoviscous)"}
  chains: {description: "the chain studies (cradle.config.chains)"}
  data_dir:
    type: string
    description: directory holding materials.yaml, oils.yaml, cases.yaml (relative to the working directory)
  materials_file: {type: string}
  oils_file: {type: string}
  cases_file: {type: string}
  materials:
    type: object
    description: inline particle materials, merged over materials.yaml (same keys)
    additionalProperties: {type: object}
  oils:
    type: object
    description: inline oils, merged over oils.yaml (same keys)
    additionalProperties: {type: object}
  cases:
    type: object
    description: inline cases, merged over cases.yaml (same layout)
    properties:
      three_body: {type: object, additionalProperties: {type: object}}
      two_body: {type: object, additionalProperties: {type: object}}
      chains: {type: object, additionalProperties: {type: object}}
    additionalProperties: false
  limits:
    type: object
    description: the budget every study's estimated cost is checked against at parse time
    additionalProperties: false
    properties:
      max_lanes: {type: integer, minimum: 1}
      max_cpu_hours: {$ref: "#/$defs/number"}
  validity:
    type: object
    description: thresholds of the per-lane validity checks (cradle.physics.validity; defaults there)
    additionalProperties: false
    properties:
      re_max: {$ref: "#/$defs/number"}
      ca_min: {$ref: "#/$defs/number"}
      gap_ratio_max: {$ref: "#/$defs/number"}
      stokes_resolution: {$ref: "#/$defs/number"}
  studies:
    type: object
    propertyNames:
      pattern: "^[A-Za-z0-9][A-Za-z0-9_.\\-]*$"
    additionalProperties: {$ref: "#/$defs/study"}
required: [studies]

$defs:
  number:
    description: a number; a numeric string (PyYAML reads 5.5e8 without exponent sign as text) is accepted
    anyOf:
      - {type: number}
      - {type: string, pattern: "^\\s*[-+]?(\\d+\\.?\\d*|\\.\\d+)([eE][-+]?\\d+)?\\s*$"}
  names:
    anyOf:
      - {type: string}
      - {type: array, items: {type: string}, minItems: 1}
  grid:
    description: "{min, max, count, spacing} or {values: [...]} or a plain list"
    anyOf:
      - {type: array, items: {$ref: "#/$defs/number"}, minItems: 1}
      - {$ref: "#/$defs/number"}
      - type: object
        additionalProperties: false
        required: [values]
        properties:
          values: {type: array, items: {$ref: "#/$defs/number"}, minItems: 1}
      - type: object
        additionalProperties: false
        required: [min, max, count]
        properties:
          min: {$ref: "#/$defs/number"}
          max: {$ref: "#/$defs/number"}
          count: {type: integer, minimum: 1}
          spacing: {enum: [log, linear]}
  study:
    type: object
    additionalProperties: false
    required: [cases, models, velocity]
    properties:
      description: {type: string}
      cases: {$ref: "#/$defs/names"}
      models: {$ref: "#/$defs/names"}
      solver:
        description: >-
          two-body solver for every model (closed_form, ode; cradle checks it against each
          model's allowed solvers); leave out for each model's own (ehd for kd2006)
        anyOf: [{type: "null"}, {type: string}]
      p_gt: {$ref: "#/$defs/grid"}
      p_gt_blocks: {type: integer, minimum: 1}
      velocity: {$ref: "#/$defs/grid"}
      velocity_blocks: {type: integer, minimum: 1}
      jobs: {type: string, enum: [auto, single, split]}
      x_f23: {$ref: "#/$defs/grid"}
      max_collisions: {type: integer, minimum: 2}
      cascade_shortcut: {type: boolean}
      ode:
        type: object
        additionalProperties: false
        properties:
          method: {enum: [RK45, RK23, DOP853, Radau, BDF, LSODA, compiled_dopri5]}
          rtol: {$ref: "#/$defs/number"}
          atol: {anyOf: [{type: "null"}, {$ref: "#/$defs/number"}]}
          v_threshold: {$ref: "#/$defs/number"}
          t_max: {$ref: "#/$defs/number"}
          jacobian: {type: boolean}
      default: {type: boolean}
      table: {type: boolean}
