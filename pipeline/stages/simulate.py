"""Subcommands ``simulate`` (a vehicle over all its missions x loadings) and ``engine-only``.

``python -m pipeline simulate --vehicle V.yaml --fuel-map P --full-load P --loss-map P --whtc-by-mission P
[--alternator-map P] [--alternator-yaml P] --cycle NAME=PATH [--cycle ...] --summary-out results/simulation/<v>/
summary.parquet --modal-dir results/simulation/<v> [--time-step-s DT] [--whtc-correction-factor declared|raw]``

The mission WHTC factor applied is the declared one by default (VECTO's declaration), or the raw one
(:func:`pipeline.models.whtc.select_correction_factor`); the choice is in the provenance parameters and in
``hdv_co2.simulation`` of the summary, and a declaration of a raw-factor run is an engineering run.

writes ``<mission>.<loading>.modal.parquet`` per run and ``summary.parquet`` (one row per run) with the checks
in the metadata key ``hdv_co2.checks``.  Bad inputs raise :class:`~pipeline.errors.InputError` (exit 2); a
vehicle that cannot complete a cycle, or a failed check, ends with exit code 1 and a message naming it
(the summary is still written so the failed checks can be inspected).

``python -m pipeline engine-only --cycle P --fuel-map P --full-load P --whtc-by-mission P --mission-profile M
--out P`` writes the per-sample engine-only result with its totals in ``hdv_co2.engine_only``.

``python -m pipeline compile-kernel --out results/jit/kernel.json`` compiles the simulation loop into numba's
on-disk cache (or loads it from there) by simulating a short synthetic cycle through the production code
path, and writes what it compiled (numba and Python versions, the loop's signature, the cache folder).  The
workflow runs it once before the simulation jobs, which then load the compiled loop instead of each
compiling it (``pipeline.sim.jit``).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import InputError, Violation
from ..provenance import portable_path, provenance_record, read_artifact, write_artifact, write_text_atomic

CLI_VERSION = 1


def _log(msg: str) -> None:
    print(msg, file=sys.stderr)


def _progress(vehicle: str):
    """Progress line of a simulate batch on stderr (the rule's log): ``simulating 3/8: long-haul reference``."""
    def report(i: int, n: int, spec) -> None:
        _log(f"simulate {vehicle}: simulating {i}/{n}: {spec.mission} {spec.loading}")
        sys.stderr.flush()
    return report


def _parse_cycles(items: list[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    bad = []
    for item in items or []:
        if "=" not in item:
            bad.append(item)
            continue
        name, path = item.split("=", 1)
        out[name.strip()] = path.strip()
    if bad:
        raise InputError([Violation(file="--cycle", rule="NAME=PATH", value=b) for b in bad], context="simulate")
    return out


def _check_files(paths: dict) -> None:
    missing = [Violation(file=str(p), rule="file exists", column=role) for role, p in paths.items()
               if p is not None and not Path(p).is_file()]
    if missing:
        raise InputError(missing, context="simulate")


def alternator_warning(s: dict) -> str:
    """Warning text of a run whose electrical demand was capped at the alternator's output capacity."""
    return (f"{s['mission']}.{s['loading']}: the electrical demand exceeds the alternator's measured maximum "
            f"output for {s['alternator_capped_time_s']:.0f} s; the supply is capped there "
            f"({s['alternator_unsupplied_kwh']:.3f} kWh not supplied; flag_alternator_capped in the modal file)")


def run_simulate(a) -> int:
    from ..sim.inputs import load_vehicle_inputs
    from ..sim.mission import SimulationError
    from ..models.whtc import select_correction_factor

    cycles = _parse_cycles(a.cycle)
    files = {"vehicle": a.vehicle, "fuel_map": a.fuel_map, "full_load": a.full_load, "loss_map": a.loss_map,
             "whtc_by_mission": a.whtc_by_mission, "alternator_map": a.alternator_map,
             "alternator_yaml": a.alternator_yaml}
    files.update({f"cycle_{k}": v for k, v in cycles.items()})
    _check_files(files)
    inputs = load_vehicle_inputs(a.vehicle, a.fuel_map, a.full_load, a.loss_map, a.whtc_by_mission, cycles,
                                 a.alternator_map, a.alternator_yaml)
    inputs.whtc_by_mission, whtc_column = select_correction_factor(inputs.whtc_by_mission, a.whtc_correction_factor)
    try:
        results = simulate_vehicle_runs(inputs, a.time_step_s, Path(a.vehicle).name.split(".")[0])
    except SimulationError as exc:
        print(f"ERROR (simulate): {exc}", file=sys.stderr)
        return 1
    roles = {k: v for k, v in files.items() if v is not None}
    failed = write_simulation(results, inputs, roles, a.whtc_correction_factor, whtc_column, a.summary_out,
                              a.modal_dir, "simulate")
    _log(kernel_log_line("simulate"))
    log_results(results, "simulate")
    if failed:
        print("ERROR (simulate): checks failed (recorded in the summary metadata hdv_co2.checks): "
              + "; ".join(f"{k}: {n}" for k, n in failed), file=sys.stderr)
        return 1
    return 0


def simulate_vehicle_runs(inputs, time_step_s: float | None, name: str, cycle_cache: dict | None = None) -> list:
    """Every mission x loading run of one loaded vehicle, with a progress line per run on stderr."""
    from ..sim.core import simulate_vehicle

    return simulate_vehicle(inputs, time_step_s, progress=_progress(name), cycle_cache=cycle_cache)


#: Units of the summary columns that do not follow from their suffix alone.
SUMMARY_UNITS = {"total_mass_kg": "kg", "loading_kg": "kg", "time_s": "s", "distance_km": "km", "speed_kmh": "km/h",
                 "fc_g_per_h": "g/h", "fc_g_per_km": "g/km", "fc_map_g_per_km": "g/km", "fc_l_per_100km": "l/100km",
                 "fc_l_per_100tkm": "l/100tkm", "co2_g_per_km": "g/km", "co2_g_per_tkm": "g/tkm", "fuel_g": "g",
                 "altitude_delta_m": "m", "fc_stop_start_correction_g": "g", "correction_factor": "-",
                 "alternator_capped_time_s": "s", "alternator_unsupplied_kwh": "kWh",
                 "fc_kg_per_100km": "kg/100km", "fc_kg_per_100tkm": "kg/100tkm", "whr_power_mean_kw": "kW",
                 "whr_inlet_temperature_mean_c": "degC"}


def summary_units(columns) -> dict[str, str]:
    """Unit of each summary column (energies ``e_*_kwh`` in kWh, ``*_percent`` in %, else :data:`SUMMARY_UNITS`)."""
    units = {c: ("kWh" if c.startswith("e_") and c.endswith("_kwh") else "%" if c.endswith("_percent") else "")
             for c in columns}
    units.update(SUMMARY_UNITS)
    return {k: v for k, v in units.items() if v}


def write_simulation(results: list, inputs, roles: dict, whtc_factor: str, whtc_column: str,
                     summary_out, modal_dir, rule: str, extra_params: dict | None = None) -> list[tuple[str, str]]:
    """Write a vehicle's ``summary.parquet`` (and, with ``modal_dir``, one modal file per run) with provenance.

    ``roles`` maps input role -> file (recorded with SHA-256), ``extra_params`` are recorded with the
    parameters (a fleet member's id, choices and overrides).  Returns the failed checks as
    ``(mission.loading, check)`` pairs.
    """
    from ..sim.core import CODE_MODULES, summary_frame
    from ..sim.jit import jit_enabled
    from ..sim.mission import MODAL_UNITS
    from ..models.fuel import fuel_record
    from ..models.shift import polygons_frame

    dt = results[0].setup.time_step_s if results else None
    params = {"time_step_s": dt, "jit": jit_enabled(), "cli_version": CLI_VERSION,
              "whtc_correction_factor": whtc_factor, **(extra_params or {})}
    checks = {}
    for r in results:
        key = f"{r.summary['mission']}.{r.summary['loading']}"
        checks[key] = r.checks
        if modal_dir is None:
            continue
        prov = provenance_record(rule, roles, dict(params, mission=r.summary["mission"],
                                                   loading=r.summary["loading"]), CODE_MODULES)
        meta = {"run": {"mission": r.summary["mission"], "loading": r.summary["loading"],
                        "total_mass_kg": r.summary["total_mass_kg"], "fc_g_per_km": r.summary["fc_g_per_km"],
                        "co2_g_per_km": r.summary["co2_g_per_km"], "correction_factor": r.summary["correction_factor"]},
                "checks": r.checks}
        comps = r.extra.get("components")
        units = dict(MODAL_UNITS, **{c: u for i in (comps.infos if comps is not None else []) for c, u in i.units.items()})
        write_artifact(r.modal_frame(), Path(modal_dir) / f"{key}.modal.parquet", prov, units=units,
                       extra_metadata=meta)
    summary = summary_frame(results)
    polygons = polygons_frame(results[0].setup.polygons).to_dict(orient="list") if results else {}
    capped = [alternator_warning(r.summary) for r in results if r.summary["alternator_capped_time_s"] > 0]
    prov = provenance_record(rule, roles, params, CODE_MODULES)
    write_artifact(summary, summary_out, prov, units=summary_units(summary.columns),
                   extra_metadata={"checks": checks, "shift_polygons": polygons,
                                   **({"alternator_capacity_warnings": capped} if capped else {}),
                                   "fuel": fuel_record(inputs.engine.get("fuel_type", "diesel")),
                                   "simulation": {"time_step_s": dt, "jit": jit_enabled(),
                                                  "whtc_correction_factor": whtc_factor,
                                                  "whtc_correction_factor_column": whtc_column,
                                                  "cross_wind_vehicle_height_m":
                                                      results[0].setup.info["vehicle_height_m"] if results else None}})
    return [(k, name) for k, c in checks.items() for name, v in c.items() if isinstance(v, dict) and not v["passed"]]


def log_results(results: list, prefix: str) -> None:
    """One log line per run (distance, time, fuel, CO2, checks) and its warnings, on stderr."""
    for r in results:
        if r.checks.get("max_speed", {}).get("warning"):
            _log(f"WARNING ({prefix}): {r.summary['mission']} {r.summary['loading']}: {r.checks['max_speed']['warning']}")
    for r in results:
        s = r.summary
        _log(f"{prefix}: {s['mission']}.{s['loading']}: {s['distance_km']:.1f} km, {s['time_s']:.0f} s, "
             f"{s['fc_g_per_km']:.1f} g/km, {s['co2_g_per_km']:.1f} g CO2/km, checks "
             f"{'ok' if r.checks['passed'] else 'FAILED'}")
        if s["alternator_capped_time_s"] > 0:
            _log(f"WARNING ({prefix}): {alternator_warning(s)}")


def run_engine_only(a) -> int:
    from ..models.fuel_map import load_fuel_map
    from ..models.full_load import FullLoadCurve
    from ..sim.core import CODE_MODULES
    from ..sim.engine_only import simulate_engine_only

    files = {"cycle": a.cycle, "fuel_map": a.fuel_map, "full_load": a.full_load, "whtc_by_mission": a.whtc_by_mission}
    _check_files(files)
    cyc, cmeta = read_artifact(a.cycle)
    kind = (cmeta.get("cycle") or {}).get("kind", "engine")
    if kind != "engine":
        raise InputError(Violation(file=a.cycle, rule="engine-only cycle (<t>, <n>, <Me>|<Pe>)", value=f"kind={kind}"),
                         context="engine-only")
    fl_df, fl_meta = read_artifact(a.full_load)
    engine = fl_meta.get("engine") or {}
    if "inertia_kgm2" not in engine:
        raise InputError(Violation(file=a.full_load, rule="metadata hdv_co2.engine must give inertia_kgm2",
                                   column="hdv_co2.engine.inertia_kgm2"), context="engine-only")
    from ..models.whtc import select_correction_factor

    whtc, _ = read_artifact(a.whtc_by_mission)
    whtc, _ = select_correction_factor(whtc, a.whtc_correction_factor)
    row = whtc[whtc["mission"].astype(str) == a.mission_profile]
    if row.empty:
        raise InputError(Violation(file=a.whtc_by_mission, rule=f"a row for mission profile '{a.mission_profile}'",
                                   column="mission"), context="engine-only")
    cf = float(row["correction_factor"].iloc[0])
    chb = float(row["cold_hot_balancing_factor"].iloc[0]) if "cold_hot_balancing_factor" in row.columns else 1.0
    frame, summary = simulate_engine_only(cyc, load_fuel_map(a.fuel_map), FullLoadCurve.from_frame(fl_df),
                                          float(engine["inertia_kgm2"]), cf, chb, engine.get("fuel_type", "diesel"),
                                          engine.get("carbon_mass_fraction"), a.cycle)
    prov = provenance_record("engine-only", files, {"mission_profile": a.mission_profile,
                                                    "whtc_correction_factor": a.whtc_correction_factor}, CODE_MODULES)
    units = {"time_s": "s", "dt_s": "s", "engine_speed_rpm": "rpm", "torque_out_nm": "N m", "inertia_torque_nm": "N m",
             "engine_torque_nm": "N m", "engine_power_kw": "kW", "engine_torque_full_nm": "N m",
             "engine_torque_drag_nm": "N m", "fuel_map_g_per_h": "g/h", "fuel_g_per_h": "g/h"}
    write_artifact(frame, a.out, prov, units=units, extra_metadata={"engine_only": summary})
    _log(f"engine-only: {summary['duration_s']:.0f} s, {summary['work_positive_kwh']:.2f} kWh, "
         f"{summary['fuel_g']:.1f} g fuel ({summary['specific_fc_g_per_kwh']:.1f} g/kWh) -> {a.out}")
    return 0


def _whtc_option(p: argparse.ArgumentParser) -> None:
    from ..models.whtc import CORRECTION_FACTOR_CHOICES

    p.add_argument("--whtc-correction-factor", choices=CORRECTION_FACTOR_CHOICES, default="declared",
                   help="mission WHTC factor applied: declared (VECTO-Engine's rounded, floored factors; "
                        "VECTO's declaration, default) or raw (measured / interpolated)")


#: short synthetic cycle of the warm-up run: (distance [m], target speed [km/h], stop time [s], gradient [%])
WARM_UP_CYCLE = ((0, 0, 2, 0.0), (1, 50, 0, 0.0), (400, 50, 0, 3.0), (900, 30, 0, -2.0), (1300, 0, 5, 0.0),
                 (1301, 60, 0, 1.0), (2200, 40, 0, -4.0), (2600, 0, 3, 0.0))


def warm_up_kernel() -> dict:
    """Make the simulation loop ready: simulate :data:`WARM_UP_CYCLE` with the synthetic powertrain through
    :func:`pipeline.sim.core.simulate_run` (the production code path).  With the ahead-of-time extension
    (:mod:`pipeline.sim.aot`) this only checks that it runs; otherwise it compiles the loop just in time for
    exactly the argument types the simulation jobs pass (or loads it from numba's on-disk cache).  Returns how
    the loop runs (``aot``, ``how``) and, for the just-in-time loop, the cache status of
    :func:`pipeline.sim.kernel.run_kernel` (:func:`pipeline.sim.jit.cache_status`) with its signatures."""
    import pandas as pd

    from ..sim import kernel as K
    from ..sim.aot import kernel_entry
    from ..sim.core import RunSpec, simulate_run
    from ..sim.jit import cache_status, jit_enabled
    from ..sim.synthetic import synthetic_inputs

    cyc = pd.DataFrame(list(WARM_UP_CYCLE), columns=["distance_m", "speed_kmh", "stop_time_s", "gradient_percent"])
    simulate_run(synthetic_inputs({"warm-up": cyc}), RunSpec("warm-up", "urban-delivery", "warm-up", "reference"))
    fn, how = kernel_entry()
    if fn is not K.run_kernel:
        return {"jit": jit_enabled(), "aot": True, "how": how}
    if not jit_enabled():
        return {"jit": False, "aot": False, "how": how}
    return dict(cache_status(K.run_kernel), jit=True, aot=False, how=how,
                signatures=[str(s) for s in K.run_kernel.signatures])


def kernel_log_line(prefix: str) -> str:
    """One log line saying how this process runs the simulation loop: the ahead-of-time extension, compiled just
    in time in this process, loaded from numba's cache, or plain Python."""
    from ..sim import kernel as K
    from ..sim.aot import kernel_entry
    from ..sim.jit import cache_status, jit_enabled

    fn, how = kernel_entry()
    if fn is not K.run_kernel:
        return f"{prefix}: simulation loop compiled ahead of time (extension pipeline.sim._kernel_aot, built at install)"
    if not jit_enabled():
        return f"{prefix}: simulation loop runs as plain Python (JIT disabled)"
    st = cache_status(K.run_kernel)
    state = "compiled in this process" if st["compiled"] else "loaded from the cache" if st["loaded"] else "not used"
    return f"{prefix}: simulation loop {state}, {how} (numba cache {portable_path(st['cache_dir'])})"  # as in kernel.json


def run_compile_kernel(a) -> int:
    import json
    import platform
    import time

    cpu0, wall0 = time.process_time(), time.perf_counter()
    status = warm_up_kernel()
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    try:
        import numba
        numba_version = numba.__version__
    except ImportError:
        numba_version = None
    from ..sim.aot import source_digest

    record = {"entry": "pipeline.sim.kernel.run_kernel", "jit": status["jit"], "numba": numba_version,
              "ahead_of_time": status["aot"], "kernel_source_sha256": source_digest(),
              "python": platform.python_version(),
              "cache_dir": portable_path(status["cache_dir"]) if status.get("cache_dir") else None,
              "signatures": status.get("signatures", [])}
    write_text_atomic(json.dumps(record, indent=1, sort_keys=True) + "\n", a.out)
    _log(kernel_log_line("compile-kernel") + f"; {cpu:.1f} s CPU, {wall:.1f} s wall -> {a.out}")
    return 0


def _engine_options(p: argparse.ArgumentParser) -> None:
    """Engine inputs of ``simulate`` and ``engine-only``."""
    p.add_argument("--fuel-map", required=True, metavar="PATH",
                   help="fuel_map.parquet written by fit-fuel-map (required)")
    p.add_argument("--full-load", required=True, metavar="PATH",
                   help="full_load.parquet written by ingest, engine.yaml in its metadata (required)")
    p.add_argument("--whtc-by-mission", required=True, metavar="PATH",
                   help="mission WHTC factors, whtc_by_mission.parquet (required)")


def _parser(name: str) -> argparse.ArgumentParser:
    from ..cli import description

    p = argparse.ArgumentParser(prog=f"python -m pipeline {name}", description=description(name))
    if name == "compile-kernel":
        p.add_argument("--out", required=True, metavar="PATH",
                       help="record of what was compiled to write, results/jit/kernel.json (required)")
    elif name == "simulate":
        p.add_argument("--vehicle", required=True, metavar="PATH",
                       help="vehicle YAML, inputs/vehicles/<id>.yaml or results/variants/<id>.yaml (required)")
        _engine_options(p)
        p.add_argument("--loss-map", required=True, metavar="PATH",
                       help="loss_map.parquet written by fit-loss-map, gearbox.yaml in its metadata (required)")
        p.add_argument("--alternator-map", metavar="PATH",
                       help="alternator_map.parquet written by fit-alternator-map (default: none, the generic "
                            "alternator efficiency 0.7 of pipeline.models.auxiliaries)")
        p.add_argument("--alternator-yaml", metavar="PATH",
                       help="alternator.yaml with pulley_ratio [-] and belt_efficiency [-] (default: none, ratio "
                            "4.078 and belt efficiency 0.96)")
        p.add_argument("--cycle", action="append", default=[], metavar="NAME=PATH",
                       help="mission cycle NAME of the vehicle YAML and its cycles/<id>.parquet written by ingest "
                            "(repeatable; one per cycle the vehicle drives)")
        p.add_argument("--summary-out", required=True, metavar="PATH",
                       help="summary to write, results/simulation/<vehicle>/summary.parquet (required)")
        p.add_argument("--modal-dir", required=True, metavar="DIR",
                       help="folder of the modal files <mission>.<loading>.modal.parquet (required)")
        p.add_argument("--time-step-s", type=float, default=None, metavar="DT",
                       help="simulation time step [s] (default: the vehicle's simulation.time_step_s, 0.5 s)")
        _whtc_option(p)
    else:
        p.add_argument("--cycle", required=True, metavar="PATH",
                       help="engine-only cycle (time [s], engine speed [rpm], torque [N·m] or power [kW]), "
                            "cycles/<id>.parquet written by ingest (required)")
        _engine_options(p)
        p.add_argument("--mission-profile", required=True, metavar="PROFILE",
                       help="mission profile whose WHTC factor applies, e.g. long-haul (required)")
        p.add_argument("--out", required=True, metavar="PATH", help="per-sample result to write (required)")
        _whtc_option(p)
    return p


def main(argv: list[str]) -> int:
    name, rest = argv[0], argv[1:]
    a = _parser(name).parse_args(rest)
    if name == "simulate":
        if a.time_step_s is not None and not (0 < a.time_step_s <= 2):
            raise InputError(Violation(file="--time-step-s", rule="0 < time step <= 2 s", value=str(a.time_step_s)))
        return run_simulate(a)
    if name == "compile-kernel":
        return run_compile_kernel(a)
    return run_engine_only(a)
