"""Benchmark of the mission simulation.

Times, in-process, one simulation (loop + fuel + summary + checks; the vehicle setup included) of the
100 km long-haul and regional-delivery missions (VECTO's cycles): the cold first call (JIT compile, or
loading numba's on-disk cache) and the median of >= 5 warm runs after a warm-up; then the long-haul mission
with the alternator auxiliary replaced by a battery and a smart alternator (:data:`SMART_ELECTRICAL`), and
the same with the example's ORC feeding the electrical system (:data:`WHR`; example inputs only).  Prints
one line per case:

    <case> median_s=<x> cpu_median_s=<c> cold_s=<y> steps=<n> simulated_s_per_s=<z> [ratio=<r>]

``median_s`` is wall-clock time; ``cpu_median_s`` the process CPU time of the same runs (``time.process_time``),
the figure to compare on a shared machine, where other jobs stretch the wall-clock time of a run; ``ratio``
(the cases with battery, smart alternator and WHR) their CPU-time median over the plain long haul's.  The
warm runs go round the cases in turn, so that a slower period of the machine falls on all of them alike.

Measured on the shared 2-core box (load average 0.8-1.0 from other jobs; medians of 15 warm runs; four runs
of the script): long-haul cpu_median_s 0.0155-0.0159, regional-delivery 0.0219-0.0229, with battery + smart
alternator 0.0192-0.0195 (ratio 1.22-1.25), with the ORC as well 0.0209-0.0223 (ratio 1.33-1.40).  Before
the WHR unit read its tables in place and the electrical system's lookups were inlined (three runs each,
interleaved with the new code, the cases not yet interleaved): long haul 0.0156-0.0185, with battery + smart
alternator 0.0226-0.0236, with the ORC 0.0300-0.0305 (1.6-1.9x).  ``docs/simulation.md`` ("Speed") has the
breakdown.

Inputs: the bundled example under ``inputs/`` (the lab artifacts are built first, in a temporary folder, with
the package's own ``ingest``/``fit-*`` subcommands) or, when it is absent or ``--synthetic`` is given, the
synthetic powertrain and cycles of :mod:`pipeline.sim.synthetic`.

    python benchmarks/simulate.py [--inputs inputs] [--synthetic] [--runs 7] [--vehicle tractor-4x2]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

CASES = ("long-haul", "regional-delivery")


def build_example_inputs(inputs: Path, vehicle_id: str, work: Path):
    """Lab artifacts of the example vehicle in ``work`` and the loaded :class:`VehicleInputs`."""
    from pipeline.sim.lab_artifacts import build_lab_artifacts, load_lab_inputs

    return load_lab_inputs(build_lab_artifacts(inputs, work, vehicle_id))


def synthetic_inputs():
    from pipeline.sim.synthetic import synthetic_cycle, synthetic_inputs as _si

    return _si({c: synthetic_cycle(c) for c in CASES})


#: Electrical system of the "with battery + smart alternator" case: the example's alternator demand as a
#: constant electrical power, a 24 V 100 A h battery, smart strategy (docs/simulation.md, Components).
SMART_ELECTRICAL = {"type": "electrical-system", "name": "electrical", "constant_power_w": 1200.0,
                    "alternator": {"strategy": "smart"}, "battery": {"capacity_ah": 100.0}}


def with_smart_electrical(inputs):
    """The inputs with the alternator auxiliary replaced by the smart electrical system with battery."""
    import copy

    out = copy.copy(inputs)
    out.vehicle = copy.deepcopy(inputs.vehicle)
    out.vehicle["auxiliaries"] = [a for a in out.vehicle.get("auxiliaries", []) if a["type"] != "alternator"]
    out.vehicle["components"] = [dict(SMART_ELECTRICAL)]
    return out


#: WHR unit of the "with battery + smart alternator + WHR" case: the example's ORC feeding the electrical
#: system (its burner-bench map on the engine's exhaust map, every step through the exhaust line's lag).
WHR = {"unit": "orc1", "kind": "orc", "delivery": "electrical"}


def with_smart_electrical_and_whr(root: Path, inputs, lab: dict, work: Path):
    """The inputs of :func:`with_smart_electrical` plus the WHR unit :data:`WHR`: the vehicle written to
    ``work`` as a vehicle file, its WHR lab artifacts built there, both read with the vehicle's lab artifacts
    ``lab`` (:func:`pipeline.sim.lab_artifacts.build_lab_artifacts`) as a simulation job reads them (schema
    and defaults)."""
    import copy

    import yaml

    from pipeline.sim.lab_artifacts import build_whr_artifacts, load_lab_inputs

    vehicle = copy.deepcopy(with_smart_electrical(inputs).vehicle)
    vehicle["whr"] = dict(WHR)
    path = work / "vehicle-smart-whr.yaml"
    path.write_text(yaml.safe_dump(vehicle, sort_keys=False))
    return load_lab_inputs(lab, path, build_whr_artifacts(root, work, WHR["unit"], vehicle["engine"]))


def bench(variants, runs: int) -> list[str]:
    """Time the cases: ``variants`` lists ``(inputs, cases, label)``; one line per case.

    Every case is simulated once cold and once to warm up, then the warm runs go round the cases in turn
    (run 1 of every case, then run 2 ...), so that a slower period of a shared machine falls on all cases
    alike and the ratios between them stay comparable.  A case with a label (``long-haul+...``) gets
    ``ratio=``: its CPU-time median over that of the same mission without the label.
    """
    from pipeline.sim.core import run_specs, simulate_run
    from pipeline.sim.cycle import prepare_distance_cycle

    jobs, lines = [], {}
    for inputs, cases, label in variants:
        specs = {s.mission_profile: s for s in reversed(run_specs(inputs.vehicle))}
        for case in cases:
            spec = specs.get(case)
            if spec is None:
                lines[case + label] = f"{case}{label} skipped=no mission with this profile"
                continue
            cycle = prepare_distance_cycle(inputs.cycles[spec.cycle], spec.cycle)
            t0 = time.perf_counter()
            res = simulate_run(inputs, spec, cycle)
            cold = time.perf_counter() - t0
            simulate_run(inputs, spec, cycle)  # warm-up
            jobs.append({"name": case + label, "args": (inputs, spec, cycle), "cold": cold, "res": res,
                         "wall": [], "cpu": []})
    for _ in range(max(runs, 5)):
        for job in jobs:
            t0, c0 = time.perf_counter(), time.process_time()
            job["res"] = simulate_run(*job["args"])
            job["wall"].append(time.perf_counter() - t0)
            job["cpu"].append(time.process_time() - c0)
    base = {job["name"]: statistics.median(job["cpu"]) for job in jobs if "+" not in job["name"]}
    for job in jobs:
        med = statistics.median(job["wall"])
        cpu = statistics.median(job["cpu"])
        case = job["name"].split("+")[0]
        ratio = f" ratio={cpu / base[case]:.2f}" if "+" in job["name"] and base.get(case) else ""
        lines[job["name"]] = (f"{job['name']} median_s={med:.4f} cpu_median_s={cpu:.4f} cold_s={job['cold']:.3f} "
                              f"steps={len(job['res'].steps)} simulated_s_per_s={job['res'].summary['time_s'] / med:.0f}"
                              f"{ratio}")
    return list(lines.values())


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--inputs", default="inputs", help="example inputs folder (default: inputs)")
    p.add_argument("--vehicle", default="tractor-4x2",
                   help="vehicle id (default: %(default)s, the example's long-haul tractor; when absent, the "
                        "first engineering-mode vehicle in inputs/vehicles)")
    p.add_argument("--synthetic", action="store_true", help="use the synthetic powertrain and cycles")
    p.add_argument("--runs", type=int, default=7)
    a = p.parse_args(argv)
    root = Path(a.inputs)
    vehicles = sorted((root / "vehicles").glob("*.yaml")) if (root / "vehicles").is_dir() else []
    # the declaration-mode vehicle's runs come from the method; the benchmark times the engineering tractor
    vehicles = [v for v in vehicles if "\nmode: declaration" not in "\n" + v.read_text()] or vehicles
    if a.synthetic or not vehicles:
        source = "synthetic (pipeline.sim.synthetic)"
        inputs = synthetic_inputs()
        lines = bench([(inputs, CASES, ""),
                       (with_smart_electrical(inputs), ("long-haul",), "+battery+smart-alternator")], a.runs)
    else:
        vid = a.vehicle if (root / "vehicles" / f"{a.vehicle}.yaml").is_file() else vehicles[0].stem
        source = f"example data {root}/vehicles/{vid}.yaml"
        with tempfile.TemporaryDirectory() as tmp:
            from pipeline.sim.lab_artifacts import build_lab_artifacts, load_lab_inputs

            lab = build_lab_artifacts(root, Path(tmp), vid)
            inputs = load_lab_inputs(lab)
            whr = with_smart_electrical_and_whr(root, inputs, lab, Path(tmp))
            lines = bench([(inputs, CASES, ""),
                           (with_smart_electrical(inputs), ("long-haul",), "+battery+smart-alternator"),
                           (whr, ("long-haul",), "+battery+smart-alternator+whr")], a.runs)
    from pipeline.sim.jit import jit_enabled

    print(f"# inputs: {source}; jit={'on' if jit_enabled() else 'off'}", file=sys.stderr)
    for line in lines:
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
