# MALFORMED test input: the example vehicle with an electrical-system component; defect: alternator clutch not a boolean
# declared vehicle for the mission simulation (schemas/vehicle.schema.yaml)
name: Synthetic Class-5-like 4x2 tractor with 3-axle semitrailer
synthetic: true
category: tractor
curb_mass_kg: 8229.0
body_trailer_mass_kg: 7500.0
loadings:
  empty: 0.0
  reference: 19300.0
  full: 24271.0
max_total_mass_kg: 40000.0
cda_m2: 5.3
cross_wind_correction: vecto-speed-dependent
dynamic_wheel_radius_m: 0.492
axles:
- rrc_iso: 0.0055
  fz_iso_n: 33354.0
  load_share: 0.2
  twin_tyres: false
  wheel_inertia_kgm2: 23.2
  tyre: 315/70 R22.5 (LI 156)
- rrc_iso: 0.0065
  fz_iso_n: 31269.0
  load_share: 0.25
  twin_tyres: true
  wheel_inertia_kgm2: 46.4
  tyre: 315/70 R22.5 (LI 154 dual)
- rrc_iso: 0.0055
  fz_iso_n: 41692.0
  load_share: 0.1833
  twin_tyres: false
  wheel_inertia_kgm2: 29.4
  tyre: 385/65 R22.5 (LI 164)
- rrc_iso: 0.0055
  fz_iso_n: 41692.0
  load_share: 0.1833
  twin_tyres: false
  wheel_inertia_kgm2: 29.4
  tyre: 385/65 R22.5 (LI 164)
- rrc_iso: 0.0055
  fz_iso_n: 41692.0
  load_share: 0.1834
  twin_tyres: false
  wheel_inertia_kgm2: 29.4
  tyre: 385/65 R22.5 (LI 164)
engine: e325
gearbox: amt12
alternator: alt-std
shift:
  traction_interruption_s: 1.0
  torque_reserve: 0.2
  skip_gears: true
  early_upshift: true
  upshift_after_downshift_delay_s: 10.0
  downshift_after_upshift_delay_s: 10.0
  upshift_min_acceleration_m_per_s2: 0.1
  start_torque_reserve: 0.2
  start_speed_m_per_s: 2.0
  start_acceleration_m_per_s2: 0.6
retarder:
  type: secondary
  ratio: 1.0
  loss_table:
  - [0.0, 5.0]
  - [500.0, 5.75]
  - [1000.0, 8.0]
  - [1500.0, 11.75]
  - [2000.0, 17.0]
  - [2500.0, 23.75]
  - [3000.0, 32.0]
auxiliaries:
- type: constant
  name: fan-steering-compressor-hvac
  power_w: 4500.0
- type: alternator
  name: electrical-system
  electrical_power_w: 1200.0
driver:
  acceleration_limits:
  - [0.0, 1.0, -1.0]
  - [25.0, 1.0, -1.0]
  - [50.0, 0.64, -1.0]
  - [60.0, 0.5, -0.5]
  - [120.0, 0.5, -0.5]
  look_ahead_coasting:
    enabled: true
    preview_distance_factor: 10.0
    df_offset: 2.5
    df_scaling: 1.5
    min_speed_kmh: 50.0
  overspeed:
    mode: overspeed
    min_speed_kmh: 50.0
    allowed_overspeed_kmh: 5.0
    underspeed_kmh: 5.0
  stop_start:
    enabled: false
components:
- type: electrical-system
  name: electrical
  constant_power_w: 1200.0
  alternator: {strategy: smart, count: 2, clutch: "yes"}
  battery:
    capacity_ah: 225
missions:
- name: long-haul
  cycle: long-haul
  mission_profile: long-haul
  loadings: [reference, full]
- name: regional-delivery
  cycle: regional-delivery
  mission_profile: regional-delivery
  loadings: [empty, reference]
- name: urban-delivery
  cycle: urban-delivery
  mission_profile: urban-delivery
  loadings: [reference]
simulation:
  time_step_s: 0.5
