# Snakemake profile: every job of the workflow submitted to SLURM by snakemake-executor-plugin-slurm.
#
#   pip install -e '.[slurm]'
#   snakemake --profile profiles/slurm
#
# Each simulation batch (config batch_size fleet vehicles or vehicle_batch_size vehicle files and variants,
# every mission x loading of each) is one `sbatch`
# job, the lab stage's and the reports' short jobs are bundled into few (groups below); the main snakemake process stays on the login node, submits and polls SLURM for the
# jobs' states. Adapt the resources here (or in a copy of this profile per cluster): on the command
# line, --default-resources and --set-resources replace the profile's whole lists, e.g.
#   --default-resources slurm_partition=compute slurm_account=lab42 runtime=30 mem_mb=1000 cpus_per_task=1
executor: slurm
jobs: 100
# inputs and results must be on a file system shared by login and compute nodes; allow for its lag
latency-wait: 60
printshellcmds: true

# Defaults: rules not listed below get these.
# slurm_partition is not set: jobs go to the cluster's default partition; set it (and slurm_account,
# where the cluster requires one) here.
default-resources:
  runtime: 30 # minutes
  mem_mb: 1000
  cpus_per_task: 1

# Lab stage: small CSV -> Parquet conversions and fits (< 0.2 GB, seconds); reports and the
# technology comparison render HTML and SVG plots from the modal traces (matplotlib).
set-resources:
  # a batch of up to batch_size (default 25) fleet vehicles: ~0.4 GB peak RSS, about 1 s of CPU per vehicle with
  # 5-6 missions x loadings (the compiled loop is loaded from numba's cache that compile_kernel fills)
  simulate_batch:
    runtime: 30
    mem_mb: 1000
  compile_kernel:
    runtime: 10
    mem_mb: 1000
  # a fleet's dataset: reads every vehicle's summary once (< 1 GB for thousands of vehicles)
  fleet_dataset:
    runtime: 20
    mem_mb: 1500
  ingest_fuel_map: &lab
    runtime: 3
    mem_mb: 500
  ingest_full_load: *lab
  ingest_whtc_trace: *lab
  ingest_whtc_measured: *lab
  ingest_exhaust_map: *lab
  ingest_iso8854_points: *lab
  ingest_burner_bench: *lab
  ingest_loss_tests: *lab
  ingest_cycle: *lab
  fit_fuel_map: *lab
  fit_alternator_map: *lab
  fit_whr_map: *lab
  fit_loss_map: *lab
  write_whtc_weights: *lab
  compute_whtc_correction: *lab
  declared_whtc_correction: *lab
  derive_variant: *lab
  write_declaration_weights: *lab
  declare_and_report: &report
    runtime: 15
    mem_mb: 1500
  compare_variants: *report
  fleet_report: *report

# The lab stage's jobs take seconds: up to 50 independent parts of it (an engine's chain of rules, a
# cycle, a gearbox, a variant ...) run together in one SLURM job ("lab") instead of paying the queue's
# latency each; declarations and reports likewise, up to 20 vehicles a job ("report"). Simulation batches
# stay one job each (a batch already holds many vehicles).
groups:
  ingest_fuel_map: lab
  ingest_full_load: lab
  ingest_whtc_trace: lab
  ingest_whtc_measured: lab
  ingest_exhaust_map: lab
  ingest_iso8854_points: lab
  ingest_burner_bench: lab
  ingest_loss_tests: lab
  ingest_cycle: lab
  fit_fuel_map: lab
  fit_alternator_map: lab
  fit_whr_map: lab
  fit_loss_map: lab
  write_whtc_weights: lab
  compute_whtc_correction: lab
  declared_whtc_correction: lab
  derive_variant: lab
  write_declaration_weights: lab
  declare_and_report: report
  compare_variants: report
group-components:
  lab: 50
  report: 20
# Inside a group job the plugin runs the members one after another (its job step runs with --jobs 1),
# so a group job asks for one CPU, and for the runtime of all its members in series: the limit applies
# per submitted job (scope local), not to the cluster as a whole.
resources:
  cpus_per_task: 1
set-resource-scopes:
  cpus_per_task: local
