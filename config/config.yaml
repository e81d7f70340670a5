# Study configuration of hdv-co2-pipeline (validated against schemas/config.schema.yaml).
# The workflow reads raw files only below `inputs` and writes only below `results`:
#   snakemake --cores all --config inputs=/data/lab-2026 results=/data/out
inputs: inputs
results: results

# Vehicles to simulate (ids of inputs/vehicles/<id>.yaml); empty = every vehicle found.
vehicles: []

# Fleets to simulate (ids of inputs/fleets/<id>.yaml); empty = none. A fleet is a study of its own (often
# thousands of vehicles), run when named: snakemake --cores all --config 'fleets=[tractor-4x2-options]'.
fleets: []

# Vehicles simulated by one job: a fleet's vehicles in batches of `batch_size`, each fleet in its own; the
# vehicle files and variants in batches of `vehicle_batch_size` (small: a study's few vehicles side by side).
batch_size: 25
vehicle_batch_size: 6

# Run the jobs through a fork server that imports the scientific stack once (pipeline/worker.py; the same
# artifacts, about 1 s of CPU less per job); not used under SLURM. false: every job starts its own Python.
worker: true

# Fuel-map policy outside the convex hull of the measured points: error | clamp | linear.
fuel_map_extrapolation: clamp

# WHTC correction factor applied in the simulation: declared (VECTO-Engine's factors rounded to 0.01 and
# floored at 1, as VECTO's declaration uses them; default) | raw (measured / map-interpolated, for
# engineering studies; the declaration record of such a run says it has no declared value).
whtc_correction_factor: declared

# WHTC sub-cycle weights per mission profile (urban/rural/motorway, fractions summing to 1).
# Empty = the documented defaults of pipeline.models.whtc.DEFAULT_WHTC_WEIGHTS (VECTO user manual).
whtc_weights: {}

# Plausible WHTC sub-cycle correction factors [LO, HI] (measured / map fuel); outside = error.
# Default [0.9, 1.2] (seed §4.1.1 reports 0.99-1.05); widen only with a documented reason.
whtc_correction_factor_band: [0.9, 1.2]

# Mission x loading weights of the declared (weighted) CO2 per vehicle; empty = documented defaults
# (pipeline.stages.declare) renormalised over the simulated set.  Regulation (EU) 2019/1242 has no weighting
# group for buses: the example city bus and its variants weight their two loadings equally.
declaration_weights:
  # (a variant without an entry of its own uses its base vehicle's weights)
  citybus-12m:
    - {mission: urban-bus, loading: low, weight: 0.5}
    - {mission: urban-bus, loading: reference, weight: 0.5}

# Technology variants, each a vehicle derived from a baseline by overrides (dotted keys allowed).
variants:
  tractor-4x2-alt-hi-eff:
    base: tractor-4x2
    description: high-efficiency alternator with toothed belt (seed §4.3.4.2)
    overrides:
      alternator: alt-hi-eff
  tractor-4x2-downspeed:
    base: tractor-4x2
    description: lower axle ratio 2.53 for engine down-speeding (seed §4.6.4, Table 6)
    overrides:
      gearbox: amt12-dd
  tractor-4x2-low-rrc:
    base: tractor-4x2
    description: low rolling-resistance tyres, RRC -15 % on all axles (seed §4.8)
    overrides:
      axles.0.rrc_iso: 0.0047
      axles.1.rrc_iso: 0.0055
      axles.2.rrc_iso: 0.0047
      axles.3.rrc_iso: 0.0047
      axles.4.rrc_iso: 0.0047

  # waste heat recovery (seed §4.2): the unit's burner-bench map (inputs/whr/<unit>/) on the engine's exhaust map,
  # through the exhaust line's thermal lag, every simulation step
  tractor-4x2-orc:
    base: tractor-4x2
    description: ORC with its expander on the crankshaft, downstream of the after-treatment (seed §4.2.2, §4.2.4)
    overrides:
      whr: {unit: orc1, kind: orc, delivery: mechanical, delivery_efficiency: 0.9}
  # city bus: electrical system with consumer list, alternator and battery (seed §4.3.4), WHR into it (§4.2)
  citybus-12m-led:
    base: citybus-12m
    description: LED instead of bulb and halogen lamps in the consumer list (seed §4.3.4.1, Table 1)
    overrides:  # the lighting rows of the consumer list (the first 15), bulb/halogen -> LED single power
      components.0.consumers.0.power_w: 25.0        # headlamps-low-beam, 70 W -> 25 W
      components.0.consumers.1.power_w: 25.0        # headlamps-high-beam, 70 W -> 25 W
      components.0.consumers.2.power_w: 25.0        # front-fog-lamps, 70 W -> 25 W
      components.0.consumers.3.power_w: 2.0         # front-turn-signal-lamps, 21 W -> 2 W
      components.0.consumers.4.power_w: 0.9         # front-corner-marker-lamps, 5 W -> 0.9 W
      components.0.consumers.5.power_w: 0.5         # front-clearance-lamps, 5 W -> 0.5 W
      components.0.consumers.6.power_w: 5.5         # daytime-running-lamps, 21 W -> 5.5 W
      components.0.consumers.7.power_w: 2.0         # side-turn-signal-lamps, 21 W -> 2 W
      components.0.consumers.8.power_w: 1.0         # side-marker-lamps, 5 W -> 1 W
      components.0.consumers.9.power_w: 0.5         # rear-position-and-clearance-lamps, 5 W -> 0.5 W
      components.0.consumers.10.power_w: 4.0        # stop-lamps, 21 W -> 4 W
      components.0.consumers.11.power_w: 2.0        # rear-turn-signal-lamps, 21 W -> 2 W
      components.0.consumers.12.power_w: 1.0        # licence-plate-lamps, 5 W -> 1 W
      components.0.consumers.13.power_w: 16.0       # saloon-lighting, 36 W -> 16 W
      components.0.consumers.14.power_w: 20.0       # destination-displays, 60 W -> 20 W
  citybus-12m-alt-hi-eff:
    base: citybus-12m
    description: high-efficiency alternators (all three) with toothed belt (seed §4.3.4.2)
    overrides:
      alternator: alt-bus-hi-eff
  citybus-12m-smart-alternator:
    base: citybus-12m
    description: smart alternator charging the battery with braking energy only (engine in fuel cut-off) and relieving the engine in traction (seed §4.3.4.3)
    overrides:
      components.0.alternator.strategy: smart
      # buffer battery sized for the strategy: in overrun the three alternators' surplus over the demand
      # (3.5-7 kW) exceeds what the lead-acid pair accepts (3 kW); a 24 V / 200 A h lithium-iron-phosphate pack
      # accepts 1 C (5.2 kW), cycles over 0.3-0.9 SOC, 26.2 V open-circuit, 10 mOhm
      components.0.battery: {capacity_ah: 200.0, soc_min: 0.3, soc_max: 0.9, soc_initial: 0.6,
                             open_circuit_voltage_v: 26.2, internal_resistance_ohm: 0.01,
                             max_charge_power_w: 5200.0, max_discharge_power_w: 5200.0}
      # the battery supplies the stops' demand above 40 % SOC and a share of the traction demand rising from 0
      # at 50 % to 1 at 70 % SOC; below 40 % the alternators recharge it in traction
      components.0.strategy: {traction_battery_share_soc: [0.5, 0.7], recharge_below_soc: 0.4}
      # the strategy moves the SOC: the mission is repeated from its end SOC until |dSOC| <= 0.1 %
      components.0.charge_balance: iterate
  citybus-12m-orc:
    base: citybus-12m
    description: ORC with generator feeding the electrical system, downstream of the after-treatment (seed §4.2.2)
    overrides:
      whr: {unit: orc1, kind: orc, delivery: electrical}
  citybus-12m-teg:
    base: citybus-12m
    description: thermoelectric generator in the exhaust line feeding the electrical system (seed §4.2.3)
    overrides:
      whr: {unit: teg1, kind: teg}
