"""The VECTO 3.0.1 12 t declaration job run by the package (the simulation the declaration tests compare)."""
from __future__ import annotations

from pathlib import Path

from decl_refs import JOB_12T


def simulate_12t(tmp: Path):
    """The VECTO 3.0.1 12 t declaration job imported with ``import-vecto`` into ``tmp``, its lab artifacts built
    with the package's subcommands and every run the method fixes simulated: ``(inputs, results)`` with
    ``results[(mission, loading)]`` the run's ``MissionResult``."""
    from pipeline.sim.core import simulate_vehicle
    from pipeline.sim.lab_artifacts import build_lab_artifacts, load_lab_inputs
    from pipeline.vecto_import import import_vecto_job

    import_vecto_job(JOB_12T / "12t Delivery Truck.vecto", tmp / "inputs")
    p = build_lab_artifacts(tmp / "inputs", tmp / "art", vehicle_id="12t-Delivery-Truck")
    inputs = load_lab_inputs(p)
    return inputs, {(r.summary["mission"], r.summary["loading"]): r for r in simulate_vehicle(inputs)}
