"""Lab artifacts of one vehicle without the workflow (for tests and benchmarks of the simulation).

The same ``ingest``/``fit-*``/``whtc-*`` subcommands the Snakemake rules call, run in-process in order.
"""
from __future__ import annotations

import contextlib
import io
from pathlib import Path


def _cli(*args) -> None:
    from ..cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        rc = main([str(a) for a in args])
    if rc != 0:
        raise RuntimeError(f"python -m pipeline {' '.join(map(str, args))} failed (exit {rc}):\n{err.getvalue()}")


def build_lab_artifacts(inputs: Path, out: Path, vehicle_id: str = "tractor-4x2") -> dict:
    """Lab artifacts of one vehicle built in ``out`` with the package's own subcommands (no Snakemake).

    Returns the paths the ``simulate`` subcommand (and :func:`pipeline.sim.inputs.load_vehicle_inputs`) needs:
    ``vehicle, fuel_map, full_load, loss_map, whtc_by_mission, cycles`` and, with an alternator,
    ``alternator_map`` (and ``alternator_yaml``).  Used by the simulation tests and the benchmark; the
    workflow builds the same artifacts through its rules.
    """
    from ..io.yamlschema import read_vehicle_yaml

    veh = read_vehicle_yaml(inputs / "vehicles" / f"{vehicle_id}.yaml")
    eng, gbx, alt = veh["engine"], veh["gearbox"], veh.get("alternator")
    ei, eo = inputs / "engines" / eng, out / "engines" / eng
    fm = next(p for p in (ei / "fuel_map.csv", ei / "fuel_map.vmap") if p.exists())
    fl = next(p for p in (ei / "full_load.csv", ei / "full_load.vfld") if p.exists())
    _cli("ingest", "--rule", "ingest_fuel_map", "--kind", "fuel_map", "--input", fm, "--output",
         eo / "fuel_map_points.parquet")
    _cli("ingest", "--rule", "ingest_full_load", "--kind", "full_load", "--input", fl,
         "--engine-yaml", ei / "engine.yaml", "--output", eo / "full_load.parquet")
    _cli("fit-fuel-map", "--points", eo / "fuel_map_points.parquet", "--full-load", eo / "full_load.parquet",
         "--extrapolation", "clamp", "--out", eo / "fuel_map.parquet", "--grid-out", eo / "grid.parquet")
    _cli("whtc-weights", "--overrides", "{}", "--out", out / "weights.json")
    if (ei / "whtc.csv").exists():
        _cli("ingest", "--rule", "ingest_whtc_trace", "--kind", "whtc_trace", "--input", ei / "whtc.csv", "--output",
             eo / "whtc_trace.parquet")
        _cli("ingest", "--rule", "ingest_whtc_measured", "--kind", "whtc_measured", "--input",
             ei / "whtc_measured.csv", "--output", eo / "whtc_measured.parquet")
        _cli("whtc-correction", "--trace", eo / "whtc_trace.parquet", "--measured", eo / "whtc_measured.parquet",
             "--fuel-map", eo / "fuel_map.parquet", "--full-load", eo / "full_load.parquet", "--weights",
             out / "weights.json", "--out", eo / "whtc_correction.parquet", "--by-mission-out",
             eo / "whtc_by_mission.parquet")
    else:
        _cli("whtc-declared", "--full-load", eo / "full_load.parquet", "--weights", out / "weights.json",
             "--by-mission-out", eo / "whtc_by_mission.parquet")
    gi, go = inputs / "gearboxes" / gbx, out / "gearboxes" / gbx
    _cli("ingest", "--rule", "ingest_loss_tests", "--kind", "loss_tests", "--input", gi, "--gearbox-yaml",
         gi / "gearbox.yaml", "--output", go / "loss_tests.parquet")
    _cli("fit-loss-map", "--tests", go / "loss_tests.parquet", "--out", go / "loss_map.parquet")
    paths = {"vehicle": inputs / "vehicles" / f"{vehicle_id}.yaml", "fuel_map": eo / "fuel_map.parquet",
             "full_load": eo / "full_load.parquet", "loss_map": go / "loss_map.parquet",
             "whtc_by_mission": eo / "whtc_by_mission.parquet", "cycles": {}}
    if alt:
        ai, ao = inputs / "alternators" / alt, out / "alternators" / alt
        _cli("ingest", "--rule", "ingest_iso8854_points", "--kind", "iso8854_points", "--input",
             ai / "iso8854_points.csv", "--output", ao / "points.parquet")
        _cli("fit-alternator-map", "--points", ao / "points.parquet", "--out", ao / "alternator_map.parquet")
        paths["alternator_map"] = ao / "alternator_map.parquet"
        if (ai / "alternator.yaml").exists():
            paths["alternator_yaml"] = ai / "alternator.yaml"
    if veh.get("mode") == "declaration":
        # the method fixes the mission cycles: ingest the package's ones
        from ..declaration.expand import expand_declaration

        plan = expand_declaration(veh, str(inputs / "vehicles" / f"{vehicle_id}.yaml"))
        for c, src in plan.cycle_files.items():
            _cli("ingest", "--rule", "ingest_declaration_cycle", "--kind", "cycle", "--input", src,
                 "--output", out / "declaration" / "cycles" / f"{c}.parquet")
            paths["cycles"][c] = out / "declaration" / "cycles" / f"{c}.parquet"
        return paths
    for m in veh["missions"]:
        c = m["cycle"]
        if c not in paths["cycles"]:
            _cli("ingest", "--rule", "ingest_cycle", "--kind", "cycle", "--input", inputs / "cycles" / f"{c}.vdri",
                 "--output", out / "cycles" / f"{c}.parquet")
            paths["cycles"][c] = out / "cycles" / f"{c}.parquet"
    return paths


def build_whr_artifacts(inputs: Path, out: Path, unit: str, engine: str) -> dict:
    """WHR artifacts of unit ``unit`` on engine ``engine`` built in ``out`` (as the workflow's
    ``ingest_exhaust_map``, ``ingest_burner_bench`` and ``fit_whr_map`` rules build them): the paths
    ``whr_map`` and ``exhaust_map`` that :func:`pipeline.sim.inputs.load_vehicle_inputs` takes."""
    from ..io.yamlschema import read_whr_yaml

    wi, wo, eo = inputs / "whr" / unit, out / "whr" / unit, out / "engines" / engine
    _cli("ingest", "--rule", "ingest_exhaust_map", "--kind", "exhaust_map", "--input",
         inputs / "engines" / engine / "exhaust_map.csv", "--output", eo / "exhaust_map.parquet")
    _cli("ingest", "--rule", "ingest_burner_bench", "--kind", "burner_bench", "--input", wi / "burner_bench.csv",
         "--output", wo / "burner_bench.parquet")
    sink = read_whr_yaml(wi / "whr.yaml").get("sink_temperature_c", 90.0)
    _cli("fit-whr-map", "--bench", wo / "burner_bench.parquet", "--exhaust-map", eo / "exhaust_map.parquet",
         "--sink-temperature-c", sink, "--out", wo / "whr_map.parquet")
    return {"whr_map": wo / "whr_map.parquet", "exhaust_map": eo / "exhaust_map.parquet"}


def load_lab_inputs(paths: dict, vehicle_path=None, whr: dict | None = None):
    """:func:`pipeline.sim.inputs.load_vehicle_inputs` on the artifacts ``paths`` of :func:`build_lab_artifacts`:
    its vehicle file, or ``vehicle_path`` (another vehicle on the same engine, gearbox and alternator), with the
    WHR artifacts ``whr`` of :func:`build_whr_artifacts` when given."""
    from .inputs import load_vehicle_inputs

    whr = whr or {}
    return load_vehicle_inputs(vehicle_path or paths["vehicle"], paths["fuel_map"], paths["full_load"],
                               paths["loss_map"], paths["whtc_by_mission"],
                               {k: str(v) for k, v in paths["cycles"].items()}, paths.get("alternator_map"),
                               paths.get("alternator_yaml"), whr_map_path=whr.get("whr_map"),
                               exhaust_map_path=whr.get("exhaust_map"))
