$schema: "https://json-schema.org/draft/2020-12/schema"
title: vehicle.yaml - declared vehicle for the mission simulation
description: >
  inputs/vehicles/<id>.yaml. Component ids refer to folders below inputs/ (engines/, gearboxes/,
  alternators/, whr/); missions refer to cycles/<cycle>.vdri. Defaults follow VECTO's engineering mode.
type: object
additionalProperties: false
required: [category, curb_mass_kg, loadings, cda_m2, dynamic_wheel_radius_m, axles, engine, gearbox, missions]
$defs:
  id: {type: string, pattern: "^[A-Za-z0-9-]+$"}
  table3:
    type: array
    minItems: 2
    items: {type: array, minItems: 3, maxItems: 3, items: {type: number}}
  soc_table:
    type: array
    minItems: 2
    description: "[[soc (0..1, strictly increasing), value], ...]; linear, constant beyond the table"
    items: {type: array, minItems: 2, maxItems: 2, items: {type: number}}
  electrical_system:
    type: object
    additionalProperties: false
    required: [type]
    description: >
      Vehicle electrical system (seed §4.3.4): consumers, the vehicle's alternator (ISO 8854 map and capacity
      of alternators/<alternator>/), optional battery (seed Eq. 12) and charging strategy.
    properties:
      type: {const: electrical-system}
      name: {$ref: "#/$defs/id", default: electrical, description: "column stem of its modal and summary values"}
      constant_power_w: {type: number, minimum: 0, maximum: 20000, default: 0, description: "electrical power besides the consumer list [W]"}
      consumers:
        type: array
        default: []
        description: "consumer list (seed Table 1): P_effect = quantity x power_w x usage"
        items:
          type: object
          additionalProperties: false
          required: [name, power_w]
          properties:
            name: {type: string, minLength: 1}
            quantity: {type: integer, minimum: 1, maximum: 1000, default: 1}
            power_w: {type: number, minimum: 0, maximum: 20000, description: "single power [W]"}
            usage:
              description: "usage factor 0..1, one number or per mission profile ({long-haul: 0.5, default: 0.3})"
              default: 1.0
              type: [number, object]
              minimum: 0
              maximum: 1
              minProperties: 1
              propertyNames: {pattern: "^[A-Za-z0-9-]+$"}
              additionalProperties: {type: number, minimum: 0, maximum: 1}
      alternator:
        type: object
        additionalProperties: false
        properties:
          strategy:
            type: string
            enum: [conventional, smart]
            default: conventional
            description: >
              conventional = voltage-regulated (supplies the demand, recharges below recharge_below_soc); smart =
              charges with braking energy only, as far as the engine stays in fuel cut-off (at capacity while
              braking), relieves the engine in traction (seed §4.3.4.3)
          efficiency: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.7, description: "used when the vehicle has no alternator map"}
          count:
            type: integer
            minimum: 1
            maximum: 6
            default: 1
            description: >
              identical alternators of the vehicle's alternator type (alternators/<alternator>/), driven from
              the crankshaft with its pulley ratio and belt, in parallel on the bus and sharing the output
              equally (city buses carry two or three): output capacity count x the single capacity, loss
              count x the single loss at 1/count of the output
          clutch:
            type: boolean
            default: false
            description: >
              alternator clutch (seed §4.3.4.3): the alternators are decoupled from the belt drive while they
              deliver no current, so that they do not draw their zero-current (idling) loss of the ISO 8854 map
      battery:
        type: object
        additionalProperties: false
        required: [capacity_ah]
        properties:
          capacity_ah: {type: number, exclusiveMinimum: 0, maximum: 5000}
          soc_min: {type: number, minimum: 0, maximum: 1, default: 0.6}
          soc_max: {type: number, minimum: 0, maximum: 1, default: 0.9}
          soc_initial: {type: number, minimum: 0, maximum: 1, default: 0.75}
          open_circuit_voltage_v: {type: number, exclusiveMinimum: 0, maximum: 1000, default: 25.6}
          open_circuit_voltage_table: {$ref: "#/$defs/soc_table", description: "[[soc, V]] (overrides open_circuit_voltage_v)"}
          internal_resistance_ohm: {type: number, minimum: 0, maximum: 10, default: 0.02}
          internal_resistance_table: {$ref: "#/$defs/soc_table", description: "[[soc, ohm]] (overrides internal_resistance_ohm)"}
          max_charge_power_w: {type: number, minimum: 0, maximum: 200000, default: 3000}
          max_discharge_power_w: {type: number, minimum: 0, maximum: 200000, default: 3000}
      strategy:
        type: object
        additionalProperties: false
        properties:
          traction_battery_share_soc:
            type: array
            minItems: 2
            maxItems: 2
            items: {type: number, minimum: 0, maximum: 1}
            description: "smart: battery share of the demand in traction 0 at the first SOC, 1 at the second (default [soc_initial, soc_max])"
          recharge_below_soc: {type: number, minimum: 0, maximum: 1, description: "recharge below this SOC (default soc_initial)"}
          recharge_power_w: {type: number, minimum: 0, maximum: 100000, default: 500}
      charge_balance:
        type: string
        enum: [fuel-correction, iterate]
        default: fuel-correction
        description: >
          fuel-correction = correct the fuel for the battery energy change (Willans, seed §4.3.4.1 fn 19);
          iterate = repeat the mission from its end SOC until |dSOC| <= 0.1 %, correct any remainder
properties:
  mode:
    type: string
    enum: [engineering, declaration]
    default: engineering
    description: >
      engineering (default): the file gives missions, loadings, auxiliary powers and driver settings;
      declaration: the file holds declared data only and is validated with vehicle-declaration.schema.yaml,
      the method fixes the rest (docs/declaration-mode.md)
  name: {type: string}
  synthetic: {type: boolean, default: false}
  category: {type: string, enum: [rigid-truck, tractor, citybus, coach, van]}
  curb_mass_kg: {type: number, exclusiveMinimum: 0, maximum: 60000}
  body_trailer_mass_kg: {type: number, minimum: 0, default: 0}
  loadings:
    type: object
    description: payload [kg] per loading name (empty, reference, full, or any id)
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9-]+$"}
    additionalProperties: {type: number, minimum: 0}
  max_total_mass_kg: {type: number, exclusiveMinimum: 0}
  cda_m2: {type: number, exclusiveMinimum: 0, maximum: 20}
  cross_wind_correction:
    type: string
    enum: [none, vecto-speed-dependent, vecto-3.0.1-speed-dependent, user-speed-dependent, user-beta-dependent]
    default: vecto-speed-dependent
    description: >
      vecto-speed-dependent (default) = VECTO's declaration correction (CdofVdecl) with the current generic
      coefficients of the vehicle category; none = constant CdA (VECTO CdCorrMode Off); vecto-3.0.1-speed-dependent =
      the same with the coefficients of VECTO 3.0.1 (archived jobs); user-speed-dependent = CdA times the
      factor of cross_wind_table [[v_kmh, factor]] (CdofVeng, .vcdv); user-beta-dependent = CdA plus the
      delta of cross_wind_table [[beta_deg, delta_cda_m2]] at the cycle's wind yaw angle (CdofBeta, .vcdb)
  cross_wind_configuration:
    type: string
    enum: [RigidSolo, RigidTrailer, TractorSemitrailer, CoachBus, MediumLorriesVan]
    description: >
      coefficient set of the vecto-speed-dependent corrections (VECTO VCDV/parameters.csv row); default by
      category (tractor TractorSemitrailer, rigid truck RigidSolo, buses CoachBus, van MediumLorriesVan).
      Declaration mode sets it per mission from the segment table (a rigid truck with trailer: RigidTrailer)
  cross_wind_table:
    type: array
    minItems: 2
    description: >
      user-speed-dependent: [[vehicle_speed_kmh, cd_factor]] (VECTO .vcdv); user-beta-dependent:
      [[yaw_angle_deg, delta_cda_m2]] (VECTO .vcdb); first column strictly increasing
    items: {type: array, minItems: 2, maxItems: 2, items: {type: number}}
  dynamic_wheel_radius_m: {type: number, minimum: 0.2, maximum: 1.0}
  max_speed_kmh:
    type: number
    exclusiveMinimum: 0
    maximum: 200
    default: 90.0
    description: >-
      highest speed the vehicle may drive [km/h]; a cycle target above it is capped to it (VECTO's vehicle
      maximum speed) and the run's checks report the capped distance. Default 90 km/h, the speed-limiter
      setting required for N3 lorries (Council Directive 92/6/EEC as amended by 2002/85/EC); buses set 100.
  vehicle_height_m:
    type: number
    minimum: 1
    maximum: 5
    default: 4.0
    description: height of the vehicle for the cross-wind correction (default 4 m, VECTO heavy lorries)
  axles:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [rrc_iso, fz_iso_n, load_share]
      properties:
        rrc_iso: {type: number, exclusiveMinimum: 0, maximum: 0.05, description: "RRC per ISO 28580, dimensionless (e.g. 0.0055)"}
        fz_iso_n: {type: number, exclusiveMinimum: 0, description: "ISO test load per tyre, N"}
        load_share: {type: number, minimum: 0, maximum: 1}
        twin_tyres: {type: boolean, default: false}
        wheel_inertia_kgm2: {type: number, minimum: 0, default: 0, description: inertia of all wheels of the axle}
        tyre: {type: string}
  engine: {$ref: "#/$defs/id"}
  gearbox: {$ref: "#/$defs/id"}
  alternator: {$ref: "#/$defs/id"}
  whr:
    type: [string, object]
    description: >-
      waste-heat-recovery unit downstream of the after-treatment (seed §4.2): the id of a folder below
      inputs/whr/ (burner-bench map, whr.yaml), or a mapping declaring how it is installed; the id alone means
      {unit: <id>, kind: orc} with every default. The exhaust comes from the vehicle engine's exhaust_map.csv.
    pattern: "^[A-Za-z0-9-]+$"
    additionalProperties: false
    required: [unit, kind]
    properties:
      unit: {$ref: "#/$defs/id", description: "folder below inputs/whr/"}
      kind:
        type: string
        enum: [orc, teg, turbo-compound]
        description: "organic Rankine cycle (seed §4.2.2), thermoelectric generator (§4.2.3), exhaust turbine (§4.2.1)"
      delivery:
        type: string
        enum: [electrical, mechanical]
        description: >-
          electrical system (ORC with generator, TEG, electric turbo-compound) or crankshaft (mechanical
          turbo-compound, ORC expander on the engine); default electrical for orc and teg, mechanical for
          turbo-compound; a teg delivers electrical only
      delivery_efficiency:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 1.0
        description: delivered power / power of the bench map (coupling gear, generator) [-]
      enthalpy_correction:
        type: boolean
        default: true
        description: >-
          scale the bench power by engine / burner exhaust enthalpy flow at the same volume flow and
          temperature (seed Fig. 14, footnote 16); false = bench power as measured
      exhaust_line:
        type: object
        additionalProperties: false
        description: first-order thermal lag of the exhaust line between turbocharger outlet and the unit
        properties:
          heating_time_constant_s:
            type: number
            minimum: 0
            maximum: 7200
            default: 700
            description: "time constant while heating up [s]; default 350 K / 0.5 K/s (seed §4.2.4); 0 = no lag"
          cooling_time_constant_s:
            type: number
            minimum: 0
            maximum: 7200
            default: 1170
            description: "time constant while cooling down [s]; default 350 K / 0.3 K/s (seed §4.2.4); 0 = no lag"
          initial_temperature_c:
            type: number
            minimum: 25
            maximum: 1000
            description: inlet temperature at the start of a mission [°C]; default the steady state of the first step
  axle_ratio: {type: number, exclusiveMinimum: 0, description: override of the gearbox.yaml axle ratio}
  shift:
    type: object
    additionalProperties: false
    properties:
      traction_interruption_s: {type: number, minimum: 0, description: "default by type: MT 2 s, AMT 1 s, AT/DCT 0 s"}
      min_shift_time_s: {type: number, minimum: 0, default: 2, description: "minimum time between two gear shifts (VECTO ShiftTime)"}
      torque_reserve: {type: number, minimum: 0, maximum: 1, default: 0.2}
      skip_gears: {type: boolean, default: true}
      early_upshift: {type: boolean, default: true}
      upshift_after_downshift_delay_s: {type: number, minimum: 0, default: 10}
      downshift_after_upshift_delay_s: {type: number, minimum: 0, default: 10}
      upshift_min_acceleration_m_per_s2: {type: number, minimum: 0, default: 0.1}
      start_torque_reserve: {type: number, minimum: 0, maximum: 1, default: 0.2}
      start_speed_m_per_s: {type: number, exclusiveMinimum: 0, default: 2.0}
      start_acceleration_m_per_s2: {type: number, exclusiveMinimum: 0, default: 0.6}
      start_gear_model:
        type: string
        enum: [vecto, vecto-3.0.1]
        default: vecto
        description: "launch gear: vecto = the start-gear rule at every launch (current VECTO); vecto-3.0.1 = VECTO 3.0.1's (after a stop the last drive gear if not above the rule's gear, else gear 1)"
  retarder:
    type: object
    additionalProperties: false
    required: [type]
    properties:
      type: {type: string, enum: [none, primary, secondary]}
      ratio: {type: number, exclusiveMinimum: 0, default: 1.0}
      loss_table:
        type: array
        description: "[[retarder_speed_rpm, torque_loss_nm], ...]"
        items: {type: array, minItems: 2, maxItems: 2, items: {type: number}}
  auxiliaries:
    type: array
    description: pluggable auxiliary models, summed each step
    default: []
    items:
      type: object
      required: [type]
      properties:
        type: {type: string, enum: [constant, alternator]}
        name: {type: string}
        power_w: {type: number, minimum: 0, description: "constant: mechanical power at the crankshaft [W]"}
        electrical_power_w: {type: number, minimum: 0, description: "alternator: electrical supply power [W]"}
  driver:
    type: object
    additionalProperties: false
    properties:
      acceleration_limits:
        $ref: "#/$defs/table3"
        description: "[[speed_kmh, max_acceleration_m_per_s2, max_deceleration_m_per_s2 (<0)], ...] (VECTO .vacc); default Truck.vacc values"
      look_ahead_coasting:
        type: object
        additionalProperties: false
        properties:
          enabled: {type: boolean, default: true}
          model:
            type: string
            enum: [decision-factor, fixed-deceleration]
            default: decision-factor
            description: >
              decision-factor = current VECTO (ACEA White Book 2016, Driver_LAC.md); fixed-deceleration = the
              model of older VECTO job files (LAC.Dec): coasting starts where a deceleration of
              deceleration_m_per_s2 from the current speed would just reach the lower target speed
          deceleration_m_per_s2: {type: number, exclusiveMaximum: 0, default: -0.5, description: "fixed-deceleration model: target retardation (VECTO LAC.Dec)"}
          preview_distance_factor: {type: number, minimum: 0, default: 10}
          df_offset: {type: number, default: 2.5}
          df_scaling: {type: number, default: 1.5}
          min_speed_kmh: {type: number, minimum: 0, default: 50}
      overspeed:
        type: object
        additionalProperties: false
        properties:
          mode: {type: string, enum: ["off", overspeed, eco-roll], default: overspeed}
          min_speed_kmh: {type: number, minimum: 0, default: 50}
          allowed_overspeed_kmh: {type: number, minimum: 0, default: 5}
          underspeed_kmh: {type: number, minimum: 0, default: 5}
      stop_start:
        type: object
        additionalProperties: false
        properties:
          enabled: {type: boolean, default: false}
          max_speed_kmh: {type: number, default: 5}
          min_time_s: {type: number, default: 5}
          delay_s: {type: number, default: 5}
  components:
    type: array
    default: []
    description: >
      components with state simulated in the step loop (docs/simulation.md, Components); each item has a type
      and the keys of that type's definition
    items:
      type: object
      required: [type]
      properties:
        type: {type: string, enum: [electrical-system]}
      allOf:
        - if: {properties: {type: {const: electrical-system}}, required: [type]}
          then: {$ref: "#/$defs/electrical_system"}
  missions:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [name, cycle, mission_profile, loadings]
      properties:
        name: {$ref: "#/$defs/id"}
        cycle: {$ref: "#/$defs/id"}
        mission_profile:
          type: string
          enum: [long-haul, regional-delivery, urban-delivery, municipal-utility, construction, citybus, interurban, coach]
        loadings:
          type: array
          minItems: 1
          items: {type: string, pattern: "^[A-Za-z0-9-]+$"}
          description: names from the vehicle's loadings
  simulation:
    type: object
    additionalProperties: false
    properties:
      time_step_s: {type: number, exclusiveMinimum: 0, maximum: 2, default: 0.5}
