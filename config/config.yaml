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
# (pipeline.stages.declare) renormalised over the simulated set.
declaration_weights: {}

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

# Prepared technology variants of the seed's electrical system and waste heat recovery (seed §4.2, §4.3.4).
# They stay commented out until the mission loop simulates the keys they set: the `whr` block below is
# declared and validated today (schemas/vehicle.schema.yaml) but the step loop does not call the WHR unit yet,
# so an active variant would show the baseline's result; LED lighting and the smart alternator need the
# consumer list, battery and smart-alternator keys of the electrical system, which do not exist yet (their
# key names below are placeholders to be aligned with that schema).
#  tractor-4x2-orc:
#    base: tractor-4x2
#    description: stand-alone ORC with generator downstream of the after-treatment (seed §4.2.2, §4.2.4)
#    overrides:
#      whr: {unit: orc1, kind: orc, delivery: electrical}
#  tractor-4x2-teg:
#    base: tractor-4x2
#    description: thermoelectric generator in the exhaust line (seed §4.2.3)
#    overrides:
#      whr: {unit: teg1, kind: teg}          # needs a TEG bench map inputs/whr/teg1/
#  tractor-4x2-led:
#    base: tractor-4x2
#    description: LED instead of bulb lighting in the consumer list (seed §4.3.4, Table 1)
#    overrides:
#      electrical.consumers: led             # placeholder key
#  tractor-4x2-smart-alternator:
#    base: tractor-4x2
#    description: smart alternator charging a battery when the wheels deliver power (seed §4.3.4)
#    overrides:
#      electrical.strategy: smart            # placeholder keys
#      electrical.battery: {capacity_ah: 225}
