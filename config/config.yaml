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

# Vehicles simulated by one job (the vehicle files and variants in batches of their own, each fleet in its own).
batch_size: 25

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
    overrides:
      components.0.consumers.0.power_w: 25.0     # low beam, 70 W halogen -> 25 W LED
      components.0.consumers.1.power_w: 1.5      # position and marker lamps, 10 W -> 1.5 W
      components.0.consumers.2.power_w: 4.0      # stop lamps, 21 W -> 4 W
      components.0.consumers.3.power_w: 4.0      # direction indicators, 21 W -> 4 W
      components.0.consumers.4.power_w: 16.0     # saloon lighting, 36 W fluorescent -> 16 W LED
      components.0.consumers.5.power_w: 20.0     # destination displays, 60 W -> 20 W
  citybus-12m-alt-hi-eff:
    base: citybus-12m
    description: high-efficiency alternator with toothed belt (seed §4.3.4.2)
    overrides:
      alternator: alt-hi-eff
  citybus-12m-smart-alternator:
    base: citybus-12m
    description: smart alternator charging the battery in overrun and relieving the engine in traction (seed §4.3.4.3)
    overrides:
      components.0.alternator.strategy: smart
      # the battery supplies the traction demand down to 62 % SOC, recharged in overrun at alternator capacity
      components.0.strategy: {traction_battery_share_soc: [0.62, 0.7], recharge_below_soc: 0.62}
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
