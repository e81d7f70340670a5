$schema: "https://json-schema.org/draft/2020-12/schema"
title: vehicle.yaml in declaration mode - declared vehicle data only
description: >
  inputs/vehicles/<id>.yaml with `mode: declaration`. The file holds only what the manufacturer declares
  (masses, axle configuration, technically permissible maximum laden mass, tyres, CdxA, component ids,
  auxiliary technologies, ADAS, fuel, table version); the method fixes everything else - vehicle group,
  missions and cycles, payloads, standard bodies and trailers, cross-wind correction, auxiliary powers,
  driver (Regulation (EU) 2017/2400 Annex I and IX; VECTO manual 2-calculation-modes/declaration.md).
  Keys the method fixes (missions, loadings, body_trailer_mass_kg, driver, ...) are refused with the rule
  that fixes them (pipeline.io.readers.DECLARATION_FIXED_KEYS). See docs/declaration-mode.md.
type: object
additionalProperties: false
required: [mode, category, axle_configuration, tpmlm_kg, curb_mass_kg, cda_m2, dynamic_wheel_radius_m, axles,
           engine, gearbox, auxiliaries]
$defs:
  id: {type: string, pattern: "^[A-Za-z0-9-]+$"}
  technology: {type: string, minLength: 1}
  technologies:
    oneOf:
      - {$ref: "#/$defs/technology"}
      - {type: array, items: {$ref: "#/$defs/technology"}}
properties:
  mode: {const: declaration}
  name: {type: string}
  synthetic: {type: boolean, default: false}
  table_version:
    type: string
    enum: [current, vecto-3.0.1]
    default: current
    description: >
      declaration tables and mission cycles applied: current (default, as current VECTO) or vecto-3.0.1
      (VECTO 3.0.1's tables and cycles, for archived jobs; three loadings per mission, no weighting)
  category: {type: string, enum: [rigid-truck, tractor], description: "vehicle category (VECTO RigidTruck, Tractor)"}
  axle_configuration:
    type: string
    pattern: "^[0-9]+x[0-9]+$"
    description: "axle configuration, e.g. 4x2, 6x2, 6x4, 8x4 (wheel positions x driven wheel positions)"
  tpmlm_kg:
    type: number
    exclusiveMinimum: 3500
    maximum: 60000
    description: >
      technically permissible maximum laden mass [kg] (for a tractor in vecto-3.0.1 jobs: of the
      combination, as VECTO 3.0.1 job files give it); selects the vehicle group with category and axles
  curb_mass_kg:
    type: number
    exclusiveMinimum: 0
    maximum: 60000
    description: corrected actual curb mass of the vehicle, without standard body or trailer [kg]
  cda_m2: {type: number, exclusiveMinimum: 0, maximum: 20, description: "declared CdxA of the vehicle (air-drag test) [m2]"}
  dynamic_wheel_radius_m: {type: number, minimum: 0.2, maximum: 1.0, description: "dynamic radius of the driven wheels [m]"}
  sleeper_cab:
    type: boolean
    description: cab type; groups 4, 5, 9 and 10 weight by it (Regulation (EU) 2019/1242 Annex I)
  axles:
    type: array
    minItems: 2
    maxItems: 5
    description: >
      the vehicle's own axles, front first (trailer axles are the standard trailer's); the axle load shares
      per mission come from the segment table
    items:
      type: object
      additionalProperties: false
      required: [rrc_iso, fz_iso_n]
      properties:
        rrc_iso: {type: number, exclusiveMinimum: 0, maximum: 0.05, description: "RRC per ISO 28580, dimensionless"}
        fz_iso_n: {type: number, exclusiveMinimum: 0, description: "ISO test load per tyre, N"}
        twin_tyres: {type: boolean, default: false}
        wheel_inertia_kgm2: {type: number, minimum: 0, default: 0, description: inertia of all wheels of the axle}
        tyre: {type: string, description: tyre dimension, e.g. 315/70 R22.5}
  engine: {$ref: "#/$defs/id"}
  gearbox: {$ref: "#/$defs/id"}
  axle_ratio: {type: number, exclusiveMinimum: 0, description: override of the gearbox.yaml axle ratio}
  shift:
    type: object
    additionalProperties: false
    description: declared gearbox data (VECTO 3.0.1 job files carry them in the gearbox file)
    properties:
      traction_interruption_s: {type: number, minimum: 0, description: "default by type: MT 2 s, AMT 1 s"}
      min_shift_time_s: {type: number, minimum: 0, default: 2}
  retarder:
    type: object
    additionalProperties: false
    required: [type]
    properties:
      type: {type: string, enum: [none, primary, secondary]}
      ratio: {type: number, exclusiveMinimum: 0, default: 1.0}
      loss_table:
        type: array
        items: {type: array, minItems: 2, maxItems: 2, items: {type: number}}
  auxiliaries:
    type: object
    additionalProperties: false
    required: [fan, steering_pump, electric_system]
    description: >
      declared auxiliary technologies, names as in the VAUX tables of the table version (compared without
      regard to case and repeated spaces); the power per mission follows from the tables
    properties:
      fan: {$ref: "#/$defs/technology", description: "VAUX/Fan-Tech.csv"}
      steering_pump: {$ref: "#/$defs/technologies", description: "VAUX/SP-Tech.csv, one per steered axle (first first)"}
      electric_system:
        $ref: "#/$defs/technologies"
        description: "VAUX/ES-Tech.csv: one technology (current); the technologies added to the baseline (vecto-3.0.1, [] = baseline)"
      pneumatic_system: {$ref: "#/$defs/technology", description: "VAUX/PS-Table.csv (current; vecto-3.0.1: Default)"}
      hvac: {$ref: "#/$defs/technology", default: Default, description: "VAUX/HVAC-Table.csv: Default"}
  adas:
    type: object
    additionalProperties: false
    description: declared advanced driver assistance systems (current tables only)
    properties:
      engine_stop_start: {type: boolean, default: false}
      eco_roll: {type: boolean, default: false}
  fuel_type:
    type: string
    enum: [diesel, gasoline, lpg, cng, lng, ethanol]
    description: declared fuel; must be the engine's (engine.yaml fuel_type)
