"""Simulation of a vehicle over all its missions and loadings (the batch of one ``simulate`` job).

Usage: ``inputs = load_vehicle_inputs(...)`` then ``results = simulate_vehicle(inputs)``.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import pandas as pd

from ..models.auxiliaries import build_auxiliaries
from .cycle import PreparedCycle, prepare_distance_cycle

#: Maximum speed of a vehicle file without ``max_speed_kmh`` (the schema's default; EU speed limiter of N3
#: lorries, Council Directive 92/6/EEC as amended by 2002/85/EC). [km/h]
DEFAULT_MAX_SPEED_KMH = 90.0
from .inputs import VehicleInputs
from .mission import MissionResult, simulate_mission
from .powertrain import SimulationSetup, build_setup

#: Modules whose source determines the simulation results (provenance code hash; Snakemake inputs).
CODE_MODULES = (
    "pipeline.stages.simulate", "pipeline.sim.core", "pipeline.sim.kernel", "pipeline.sim.mission",
    "pipeline.sim.powertrain", "pipeline.sim.cycle", "pipeline.sim.inputs", "pipeline.sim.jit",
    "pipeline.models.vehicle", "pipeline.models.driver", "pipeline.models.shift", "pipeline.models.engine",
    "pipeline.models.fuel", "pipeline.models.auxiliaries", "pipeline.models.fuel_map",
    "pipeline.models.full_load", "pipeline.models.gearbox_loss", "pipeline.models.alternator",
    "pipeline.declaration.expand", "pipeline.declaration.groups", "pipeline.declaration.loadings",
    "pipeline.declaration.auxiliaries", "pipeline.declaration.tables",
    "pipeline.sim.components", "pipeline.sim.component_setup", "pipeline.sim.whr_step", "pipeline.sim.lookup",
    "pipeline.models.whr_mission", "pipeline.models.whr", "pipeline.models.thermo",
)


@dataclass
class RunSpec:
    """One (mission, loading) run."""

    mission: str
    mission_profile: str
    cycle: str
    loading: str


def run_specs(vehicle: dict) -> list[RunSpec]:
    """All (mission, loading) runs of a vehicle, in file order."""
    return [RunSpec(m["name"], m["mission_profile"], m["cycle"], ld) for m in vehicle["missions"]
            for ld in m["loadings"]]


def vehicle_run_inputs(inputs: VehicleInputs) -> list[tuple[RunSpec, VehicleInputs]]:
    """Every run of a vehicle with the inputs that simulate it: the vehicle's own for an engineering vehicle;
    for a declaration-mode vehicle each run's expanded vehicle settings
    (:func:`pipeline.declaration.expand.expand_declaration`: its loading, body/trailer, CdxA, axle shares,
    auxiliary powers and driver)."""
    plan = inputs.declaration
    if plan is None:
        return [(spec, inputs) for spec in run_specs(inputs.vehicle)]
    return [(RunSpec(r.mission, r.mission_profile, r.cycle, r.loading_name), replace(inputs, vehicle=r.vehicle))
            for r in plan.runs]


def mission_setup(inputs: VehicleInputs, spec: RunSpec, time_step_s: float | None = None) -> SimulationSetup:
    """Loop setup of one run (auxiliaries and components with the mission's engine electrical power: the
    electrical system component takes it when the vehicle declares one, else the first alternator auxiliary)."""
    from .component_setup import build_components, has_electrical_system
    from .kernel import N_COL

    _, _, p_el = inputs.mission_factors(spec.mission_profile)
    p_el_aux = 0.0 if has_electrical_system(inputs.vehicle) else p_el
    auxs = build_auxiliaries(inputs.vehicle, p_el_aux, inputs.alternator_map,
                             inputs.alternator.get("pulley_ratio"), inputs.alternator.get("belt_efficiency"),
                             inputs.alternator_speeds_rpm)
    setup = build_setup(inputs.vehicle, inputs.engine, inputs.gearbox, inputs.full_load, inputs.loss_maps, auxs,
                        spec.loading, time_step_s, source=inputs.paths.get("vehicle", "vehicle"),
                        cache=inputs.setup_cache)
    setup.components = build_components(inputs.vehicle, spec.mission_profile, p_el, inputs.alternator_map,
                                        inputs.alternator, N_COL, inputs.whr_tables)
    return setup


def vehicle_max_speed_kmh(vehicle: dict) -> float:
    """The vehicle's maximum speed (``max_speed_kmh`` of ``vehicles/<id>.yaml``, schema default 90 km/h). [km/h]"""
    return float(vehicle.get("max_speed_kmh", DEFAULT_MAX_SPEED_KMH))


def simulate_run(inputs: VehicleInputs, spec: RunSpec, cycle: PreparedCycle | None = None,
                 setup: SimulationSetup | None = None, time_step_s: float | None = None) -> MissionResult:
    """Simulate one (mission, loading)."""
    cf, chb, _ = inputs.mission_factors(spec.mission_profile)
    if cycle is None:
        cycle = prepare_distance_cycle(inputs.cycles[spec.cycle], spec.cycle,
                                       inputs.paths.get(f"cycle_{spec.cycle}", spec.cycle),
                                       vehicle_max_speed_kmh(inputs.vehicle))
    if setup is None:
        setup = mission_setup(inputs, spec, time_step_s)
    return simulate_mission(setup, cycle, inputs.fuel_map, inputs.full_load, mission=spec.mission,
                            loading=spec.loading, correction_factor=cf, cold_hot_factor=chb,
                            fuel_type=inputs.engine.get("fuel_type", "diesel"),
                            carbon_mass_fraction=inputs.engine.get("carbon_mass_fraction"))


def simulate_vehicle(inputs: VehicleInputs, time_step_s: float | None = None,
                     progress: Callable[[int, int, "RunSpec"], None] | None = None,
                     cycle_cache: dict | None = None) -> list[MissionResult]:
    """Simulate every mission x loading of the vehicle (cycles prepared once).

    ``progress(i, n, spec)`` is called before run ``i`` of ``n`` (1-based; ``spec`` has ``mission`` and
    ``loading``), e.g. to print a progress line.  ``cycle_cache`` (a dict the caller keeps) holds the prepared
    cycles by file and maximum speed for the next vehicle of a batch (a run does not change them).
    """
    vmax = vehicle_max_speed_kmh(inputs.vehicle)
    cycles = {}
    for name, df in inputs.cycles.items():
        source = inputs.paths.get(f"cycle_{name}", name)
        key = (name, str(source), vmax)
        if cycle_cache is not None and key in cycle_cache:
            cycles[name] = cycle_cache[key]
            continue
        cycles[name] = prepare_distance_cycle(df, name, source, vmax)
        if cycle_cache is not None:
            cycle_cache[key] = cycles[name]
    runs = vehicle_run_inputs(inputs)
    results = []
    for i, (spec, run_inputs) in enumerate(runs, start=1):
        if progress is not None:
            progress(i, len(runs), spec)
        results.append(simulate_run(run_inputs, spec, cycles[spec.cycle], time_step_s=time_step_s))
    return results


def summary_frame(results: list[MissionResult]) -> pd.DataFrame:
    """Summary rows, one per (mission, loading), sorted by mission and loading."""
    df = pd.DataFrame([r.summary for r in results])
    df["mission"] = df["mission"].astype("string")
    df["loading"] = df["loading"].astype("string")
    return df.sort_values(["mission", "loading"], kind="mergesort").reset_index(drop=True)
