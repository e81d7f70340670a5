"""Command-line entry point: ``python -m pipeline <subcommand> ...``.

Each subcommand lives in the module named in :data:`SUBCOMMANDS` as ``main(argv) -> int``; the module is
imported only when its subcommand runs, so ``--help`` is fast.  Any :class:`~pipeline.errors.InputError`
is printed as a list of violations (file, row, column, rule) and ends the command with exit code 2 and
no traceback; a violation found in an ingest artifact names the raw file and row it came from
(:func:`pipeline.report.chain.point_to_raw`).  A results folder that cannot be written ends the same way
(:class:`~pipeline.errors.OutputError`).  No artifact is left behind because artifacts are written
atomically at the very end.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from .errors import InputError, OutputError

#: subcommand -> (module, one-line help).  Modules define ``main(argv: list[str]) -> int``.
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    # lab stage
    "ingest": ("pipeline.stages.ingest", "validate one raw input file and store it as a Parquet artifact"),
    "fit-fuel-map": ("pipeline.stages.lab", "fuel-map model: Delaunay interpolant, coverage check, dense grid"),
    "whtc-correction": ("pipeline.stages.lab", "WHTC correction factors per sub-cycle and per mission"),
    "whtc-weights": ("pipeline.stages.weights", "write the WHTC sub-cycle weights table (defaults + config overrides)"),
    "whtc-declared": ("pipeline.stages.weights", "mission WHTC factors of an engine without WHTC test (declared factors)"),
    "fit-alternator-map": ("pipeline.stages.lab", "alternator map from ISO 8854 points"),
    "fit-whr-map": ("pipeline.stages.lab", "WHR electrical power map and exhaust enthalpy (seed Eq. 1)"),
    "fit-loss-map": ("pipeline.stages.lab", "complete gearbox/axle loss maps per gear"),
    # simulation stage
    "simulate": ("pipeline.stages.simulate", "simulate a vehicle over its missions and loadings"),
    "simulate-batch": ("pipeline.stages.batch", "simulate a batch of vehicles (files or fleet members) in one process"),
    "engine-only": ("pipeline.stages.simulate", "fuel for an engine speed/torque trace (engine-only mode)"),
    "compile-kernel": ("pipeline.stages.simulate", "compile the simulation loop once into numba's on-disk cache"),
    "import-vecto": ("pipeline.vecto_import", "convert a VECTO engineering or declaration job into an inputs/ folder"),
    "derive-variant": ("pipeline.stages.variants", "write a technology variant of a vehicle (config overrides)"),
    # declaration and reports
    "declaration-weights": ("pipeline.stages.weights", "write a vehicle's configured declaration weights"),
    "declare": ("pipeline.stages.declare", "declaration record (JSON) of a vehicle"),
    "report": ("pipeline.stages.report", "self-contained HTML audit report of a vehicle"),
    "compare": ("pipeline.stages.report", "comparison of technology variants against their baseline"),
    # fleets
    "fleet-dataset": ("pipeline.stages.fleet_results", "a fleet's summaries as one Parquet dataset partitioned by vehicle"),
    "fleet-report": ("pipeline.stages.fleet_results", "HTML report of a fleet: CO2 distribution, technology effects"),
    "make-fleet": ("pipeline.fleet_generator", "write a synthetic fleet of N vehicles (inputs folder) for benchmarks"),
    "verify": ("pipeline.verify", "re-hash the inputs recorded by a results folder's artifacts (audit); exit 2 on mismatch"),
    # example data
    "make-example": ("pipeline.example_data", "(re)generate the synthetic example data set"),
}


#: subcommand -> the one-paragraph description its ``--help`` shows (what it reads, what it writes, the
#: method and its source, what happens on bad input).  ``tests/test_cli_help.py`` checks every subcommand
#: has one and every option a help text.
DESCRIPTIONS: dict[str, str] = {
    "compile-kernel": (
        "Compile the simulation's step loop (numba) once into numba's on-disk cache by simulating a short "
        "synthetic cycle through the production code path, so the simulation jobs that follow load it instead "
        "of each compiling it. Writes a small JSON record of what was compiled (entry point, signatures, numba "
        "and Python versions, cache folder); with NUMBA_DISABLE_JIT=1 it records that the loop runs as Python."),
    "ingest": (
        "Validate one raw input file (canonical CSV or the VECTO format: .vmap, .vfld, .vtlm, .vdri ...) against "
        "its table schema and store it as a Parquet artifact with units and provenance (SHA-256 of the input). "
        "Every violation (file, row, column, rule broken) is listed at once and nothing is written (exit code 2)."),
    "fit-fuel-map": (
        "Build the engine fuel map from the measured steady-state points: Delaunay interpolation in normalised "
        "speed/torque coordinates (seed §3.3.5), a check that the points cover the full-load and motoring "
        "curves from idle to the highest full-load speed, and the map on a dense grid for plots and checks. "
        "The extrapolation policy outside the convex hull of the points is recorded in the artifact."),
    "whtc-correction": (
        "Compute the WHTC correction factors (seed §4.1.1): per sub-cycle (urban, rural, motorway) the measured "
        "fuel over the fuel interpolated from the map along the measured WHTC trace, and per mission profile "
        "the factor weighted with the sub-cycle weights, with the engine's electrical power (seed §4.1.2)."),
    "whtc-weights": (
        "Write the WHTC sub-cycle weights (urban, rural, motorway) per mission profile: the documented defaults "
        "of pipeline.models.whtc (VECTO user manual) with the overrides of the study configuration."),
    "whtc-declared": (
        "Write the mission WHTC correction factors of an engine that has no WHTC measurement, from the declared "
        "sub-cycle factors in its engine.yaml (in the metadata of full_load.parquet) and the sub-cycle weights."),
    "fit-alternator-map": (
        "Fit the alternator efficiency map from ISO 8854:2012 §5.6 points (seed §4.3.4.1): efficiency over "
        "alternator speed and electrical power on a regular grid, with the measured points marked."),
    "fit-whr-map": (
        "Fit the waste-heat-recovery map from burner-bench points: electrical power over exhaust volume flow, "
        "temperature and lambda, with the exhaust enthalpy flow of seed §4.2.4 Eq. 1. Points outside the "
        "measured range follow the extrapolation policy, recorded in the artifact."),
    "fit-loss-map": (
        "Build complete gearbox and axle torque-loss maps per gear from the loss tests (seed §4.6.1): the "
        "measured grid extended to the speed and torque range the simulation needs, the extrapolated grid points "
        "marked, so that the vehicle simulation never reads outside a map."),
    "simulate": (
        "Simulate one vehicle over every mission and loading of its YAML: backward longitudinal simulation with "
        "VECTO's driver, gear-shift and auxiliary models, fuel from the fuel map with the mission's WHTC factor. "
        "Writes one modal (per time step) Parquet file per run and the summary with the checks (energy balance, "
        "distance, full load, fuel map); prints one progress line per run and exits with code 1 if a run fails "
        "a check or cannot finish its cycle."),
    "simulate-batch": (
        "Simulate a batch of vehicles in one process, each over every mission and loading, as simulate does one: "
        "vehicle files (--vehicle) or vehicles of a fleet (--fleet with --member, expanded from the fleet file's "
        "base vehicles and technology options). Start-up (Python, numba's compiled loop) is paid once per batch "
        "and lab artifacts shared by the vehicles are read once. Writes <out>/<vehicle>/summary.parquet (and the "
        "modal files) per vehicle, the whole folder only when every vehicle is done; bad input of any vehicle "
        "stops the batch before it simulates (exit code 2, every problem listed), a failed check ends it with "
        "exit code 1 naming the vehicle."),
    "engine-only": (
        "Fuel for a measured engine speed/torque trace (engine-only mode, VECTO's engine-only cycle): the fuel "
        "map with the engine's inertia and full-load limit, and the WHTC factor of one mission profile."),
    "import-vecto": (
        "Convert a VECTO engineering job (.vecto) and every file it references into an inputs/ folder (engines/, "
        "gearboxes/, cycles/, vehicles/), with IMPORT.md listing every file and how it was converted; a "
        "declaration job (SavedInDeclMode) becomes a declaration-mode vehicle with its declared data only."),
    "derive-variant": (
        "Write a technology variant of a vehicle: the baseline's YAML with the given overrides (dotted keys "
        "such as axles.0.rrc_iso reach into lists), validated against the vehicle schema, with its provenance "
        "(baseline file, overrides) in the first line, so the report can name the variant and its overrides."),
    "declaration-weights": (
        "Write a vehicle's configured declaration weights (mission x loading weights of the weighted CO2, config "
        "declaration_weights.<vehicle>) as a JSON file for the declare rule; an empty list means the defaults."),
    "declare": (
        "Write the declaration record (JSON) of one vehicle: its results per mission and loading from the "
        "simulation summary, the mission-profile-weighted CO2 [g/km, g/tkm] with the weights used (Regulation "
        "(EU) 2019/1242 Annex I by default, renormalised over the simulated set and recorded as such), the "
        "component data, every check and the raw input files behind it with their SHA-256."),
    "report": (
        "Render the self-contained HTML audit report of one vehicle: the summary per mission and loading and "
        "the weighted result with the weights used, per mission the speed, gear and engine traces, operating "
        "points on the fuel map and the energy breakdown, the component data, the provenance of every number "
        "(raw input files with size and SHA-256, the rule that made each artifact) and the checks. The "
        "declaration must follow from the summary given (a stale declaration is refused, exit code 2). The "
        "page has no scripts and no external resources and prints on A4."),
    "compare": (
        "Compare technology variants with their baseline vehicle: fuel consumption [g/km, l/100 km] and CO2 "
        "[g/km, g/tkm] per mission and loading from each simulation summary, and the change against the "
        "baseline in per cent, (variant - baseline) / baseline * 100, negative values being savings (the form "
        "of Tables 6 and 7 of the TU Graz study). With --declaration, the page also shows each vehicle's "
        "declared (mission-profile-weighted) CO2 and which weights gave it. Writes the comparison table "
        "(Parquet) and a self-contained HTML page; bad inputs end with exit code 2 and every violation listed."),
    "fleet-dataset": (
        "Collect the summaries the simulation batches wrote for a fleet's vehicles into one Parquet dataset "
        "partitioned by vehicle (hive style: <out>/vehicle=<id>/part-0.parquet, one row per mission and loading, "
        "with the vehicle's base and technology choices as columns) that pyarrow, pandas and DuckDB read as one "
        "table, and a table of one row per vehicle with its mission-profile-weighted CO2 (Regulation (EU) "
        "2019/1242 Annex I weights, renormalised over the simulated runs). A vehicle of the fleet without its "
        "summary, or a folder of a vehicle not in the fleet, stops it with every problem listed (exit code 2)."),
    "fleet-report": (
        "Render the HTML report of a fleet from its dataset: the distribution of the weighted CO2 over the "
        "vehicles and per mission and loading, each technology choice's effect across the fleet (the change "
        "against its option's base choice of every pair of vehicles differing only in that option, mean, minimum "
        "and maximum; the form of Tables 6 and 7 of the TU Graz study) and the best combinations. Also writes "
        "the effects as a Parquet table. Self-contained page: no scripts, no external resources."),
    "make-fleet": (
        "Write a synthetic fleet of N vehicles for benchmarks: a copy of the bundled example's components and "
        "cycles in --out (an inputs folder), with no vehicle files of its own, and a fleet file fleets/<id>.yaml "
        "whose technology options (tyres, axle ratio, alternator, auxiliaries, driver assistance, aerodynamics) "
        "are crossed with base vehicles of different masses; a deterministic sample keeps exactly N vehicles, each "
        "with 3 missions x 2 loadings. Deterministic: the same N and seed give the same bytes."),
    "make-example": (
        "Regenerate the synthetic example data set of inputs/ (components, vehicles, VECTO's mission cycles); "
        "deterministic, so --check can tell whether a checked-in copy is up to date."),
}


def description(name: str) -> str:
    """The ``--help`` description of a subcommand (:data:`DESCRIPTIONS`)."""
    return DESCRIPTIONS[name]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m pipeline",
        description="hdv-co2-pipeline: heavy-duty vehicle CO2 certification, lab measurements to declaration.",
    )
    sub = parser.add_subparsers(dest="command", metavar="<subcommand>")
    for name, (_, help_) in SUBCOMMANDS.items():
        sub.add_parser(name, help=help_, add_help=False)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    if not argv or argv[0] in ("-h", "--help"):
        parser.print_help()
        return 0
    name, rest = argv[0], argv[1:]
    if name not in SUBCOMMANDS:
        parser.print_usage(sys.stderr)
        print(f"unknown subcommand '{name}'", file=sys.stderr)
        return 2
    module = importlib.import_module(SUBCOMMANDS[name][0])
    try:
        return int(module.main([name, *rest]) or 0)
    except InputError as err:
        from .report.chain import point_to_raw  # violations of ingest artifacts name the raw file and row

        err = InputError(point_to_raw(err.violations), context=err.context)
        print(f"ERROR ({name}): {err.format()}", file=sys.stderr)
        return 2
    except OutputError as err:
        print(f"ERROR ({name}): {err.format()}", file=sys.stderr)
        return 2
    except PermissionError as err:  # e.g. a read-only log or results sub-folder met outside write_artifact
        print(f"ERROR ({name}): {OutputError(err.filename or '?', err.strerror or 'Permission denied').format()}",
              file=sys.stderr)
        return 2
