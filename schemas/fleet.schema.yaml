$schema: "https://json-schema.org/draft/2020-12/schema"
title: fleet.yaml - a declared fleet of vehicles
description: >
  inputs/fleets/<id>.yaml. The fleet's vehicles are its base vehicles (`base`, ids of inputs/vehicles/<id>.yaml,
  and/or every vehicle file of `vehicles_folder`), each with the fleet-wide `overrides`, crossed with every
  combination of the technology `options` (cartesian product: one choice per option); `sample` keeps a
  deterministic subset. Overrides are vehicle-YAML keys, dotted paths allowed (axles.0.rrc_iso), with the
  semantics of the config's variants (pipeline.stages.variants).
type: object
additionalProperties: false
anyOf:
  - required: [base]
  - required: [vehicles_folder]
$defs:
  id: {type: string, pattern: "^[A-Za-z0-9-]+$"}
  overrides:
    type: object
    description: vehicle-YAML key (or dotted path) -> value; null removes an optional key
    propertyNames: {pattern: "^[A-Za-z0-9_]+(\\.[A-Za-z0-9_]+)*$"}
properties:
  description: {type: string}
  synthetic: {type: boolean, default: false, description: made-up data (the bundled example)}
  base:
    description: base vehicle id(s), files inputs/vehicles/<id>.yaml
    oneOf:
      - {$ref: "#/$defs/id"}
      - {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/$defs/id"}}
  vehicles_folder:
    type: string
    pattern: "^[A-Za-z0-9-]+(/[A-Za-z0-9-]+)*$"
    description: >-
      folder below the inputs folder (e.g. fleets/range-2026) whose *.yaml vehicle files are base vehicles of
      the fleet (file stem = vehicle id)
  overrides:
    $ref: "#/$defs/overrides"
    description: applied to every base vehicle before the options' choices
  options:
    type: object
    description: technology options; the fleet holds every combination of one choice per option
    propertyNames: {pattern: "^[A-Za-z0-9-]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [choices]
      properties:
        description: {type: string}
        base:
          $ref: "#/$defs/id"
          description: the reference choice the option's effect is measured against (default the first choice)
        choices:
          type: object
          minProperties: 1
          propertyNames: {pattern: "^[A-Za-z0-9-]+$"}
          description: choice id -> overrides ({} = the base vehicle as it is)
          additionalProperties: {$ref: "#/$defs/overrides"}
  sample:
    type: object
    additionalProperties: false
    required: [size]
    description: >-
      keep `size` vehicles of the expanded fleet: those with the smallest SHA-256 of "<seed>:<vehicle id>"
      (deterministic, independent of the Python and numpy versions)
    properties:
      size: {type: integer, minimum: 1}
      seed: {type: integer, minimum: 0, default: 0}
  modal:
    type: boolean
    default: false
    description: also write each run's modal (per time step) Parquet file (about 1-4 MB per run)
