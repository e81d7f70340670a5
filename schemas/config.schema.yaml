$schema: "https://json-schema.org/draft/2020-12/schema"
title: config/config.yaml of hdv-co2-pipeline
type: object
additionalProperties: false
properties:
  inputs:
    type: string
    default: inputs
    minLength: 1
    description: folder holding the raw inputs (relative to the working directory, or absolute)
  results:
    type: string
    default: results
    minLength: 1
    description: folder receiving every artifact (relative or absolute)
  vehicles:
    type: array
    default: []
    items: {type: string, pattern: "^[A-Za-z0-9-]+$"}
    description: vehicle ids to simulate; empty = all vehicles found below inputs/vehicles
  fleets:
    type: array
    default: []
    items: {type: string, pattern: "^[A-Za-z0-9-]+$"}
    description: >-
      fleet ids to simulate (inputs/fleets/<id>.yaml); empty = none (a fleet is a study of its own,
      run when named)
  batch_size:
    type: integer
    minimum: 1
    default: 25
    description: >-
      fleet vehicles simulated by one job (Python, the compiled simulation loop and the lab artifacts are
      loaded once per job); each fleet forms batches of its own
  vehicle_batch_size:
    type: integer
    minimum: 1
    default: 6
    description: >-
      vehicle files and variants simulated by one job; smaller than a fleet's batches, so a study's few
      vehicles simulate side by side on a few cores
  worker:
    enum: [true, false, "true", "false", "on", "off"]
    default: true
    description: >-
      run the jobs' `python -m pipeline` through a fork server that has imported pandas, pyarrow, pandera
      and matplotlib once (pipeline.worker; about 1 s of CPU less per job, same artifacts); off under SLURM.
      On the command line: --config worker=false (or off)
  fuel_map_extrapolation:
    type: string
    enum: [error, clamp, linear]
    default: clamp
  whr_sink_temperature_c:
    type: number
    minimum: 0
    maximum: 200
    default: 90
    description: heat-sink temperature of the WHR enthalpy balance (seed §4.2.4)
  whtc_correction_factor:
    type: string
    enum: [declared, raw]
    default: declared
    description: >-
      mission WHTC correction factor the simulation applies: declared = VECTO-Engine's declared factors
      (sub-cycle factors rounded to 0.01, floored at 1; what VECTO's declaration uses) or raw = measured /
      map-interpolated fuel (engineering studies; a declaration record of such a run is an engineering run
      with no declared value)
  whtc_weights:
    type: object
    default: {}
    description: "mission profile -> {urban, rural, motorway} fractions; overrides the defaults"
    additionalProperties:
      type: object
      additionalProperties: false
      required: [urban, rural, motorway]
      properties:
        urban: {type: number, minimum: 0, maximum: 1}
        rural: {type: number, minimum: 0, maximum: 1}
        motorway: {type: number, minimum: 0, maximum: 1}
  whtc_correction_factor_band:
    type: array
    minItems: 2
    maxItems: 2
    items: {type: number, exclusiveMinimum: 0}
    default: [0.9, 1.2]
    description: >
      plausible WHTC sub-cycle correction factors [LO, HI]; a factor outside stops whtc-correction
      (seed §4.1.1 footnote 7 reports 0.99-1.05; pipeline.stages.lab.WHTC_CF_BAND)
  declaration_weights:
    type: object
    default: {}
    description: >-
      vehicle id -> list of {mission, loading, weight}; weights of the declared CO2 (a variant without an
      entry of its own uses its base vehicle's)
    additionalProperties:
      type: array
      items:
        type: object
        additionalProperties: false
        required: [mission, loading, weight]
        properties:
          mission: {type: string, pattern: "^[A-Za-z0-9-]+$"}
          loading: {type: string, pattern: "^[A-Za-z0-9-]+$"}
          weight: {type: number, minimum: 0, maximum: 1}
  variants:
    type: object
    default: {}
    propertyNames: {pattern: "^[A-Za-z0-9-]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [base, overrides]
      properties:
        base: {type: string, pattern: "^[A-Za-z0-9-]+$"}
        description: {type: string}
        overrides: {type: object}
