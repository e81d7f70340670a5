"""Subcommand ``simulate-batch``: many vehicles in one process, each over all its missions x loadings.

``python -m pipeline simulate-batch --out results/simulation/<batch> --results-root results --inputs-root inputs
(--vehicle PATH ... | --fleet inputs/fleets/<fleet>.yaml --member ID ...) [--modal] [--time-step-s DT]
[--whtc-correction-factor declared|raw]``

A job of the workflow simulates a batch of vehicles (config ``batch_size``), so Python, numpy, pandas, numba
and the package are imported, and the compiled simulation loop loaded, once per batch instead of once per
vehicle; lab artifacts (fuel map, loss maps, cycles ...) shared by vehicles of the batch are read once.
The vehicles are files (``--vehicle``: ``inputs/vehicles/<id>.yaml`` or a derived variant) or members of a
fleet (``--fleet`` and ``--member``: expanded from the fleet file, :mod:`pipeline.fleet`).  The lab artifacts
of each vehicle are those the workflow's rules write below ``--results-root``
(:func:`pipeline.fleet.simulation_inputs`).

Writes, per vehicle, ``<out>/<vehicle>/summary.parquet`` and (always for ``--vehicle``, for fleet members with
``--modal``) ``<out>/<vehicle>/<mission>.<loading>.modal.parquet``, exactly as ``simulate`` does; the
provenance records the vehicle's own inputs (the fleet file and base vehicle file of a member, with its
choices and overrides in the parameters).  The batch is written to a temporary folder renamed to ``--out``
when every vehicle is done, so a failed batch leaves nothing.  Bad input of any vehicle (a member that breaks
the vehicle schema, a missing artifact) stops the batch before anything is simulated, every problem listed
(exit 2); a vehicle that fails a check or cannot finish a cycle ends the batch with exit 1 naming it, after
the other vehicles are done.
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

from ..errors import InputError, OutputError, Violation

RULE = "simulate-batch"


def _log(msg: str) -> None:
    print(msg, file=sys.stderr)
    sys.stderr.flush()


def plan(a) -> list[dict]:
    """The batch's vehicles: ``{id, vehicle (validated data), roles (input files), params}`` each.

    Every problem of every vehicle raises one :class:`InputError`.
    """
    from ..fleet import load_fleet, member_vehicle, simulation_inputs
    from ..sim.inputs import read_vehicle

    problems: list[Violation] = []
    out: list[dict] = []
    if a.fleet:
        fleet = load_fleet(a.fleet, a.inputs_root)
        members = {m.id: m for m in fleet.members}
        for mid in a.member:
            m = members.get(mid)
            if m is None:
                problems.append(Violation(file=a.fleet, rule="--member names a vehicle of the expanded fleet",
                                          value=mid))
                continue
            try:
                veh = member_vehicle(fleet, m)
            except InputError as err:
                problems += err.violations
                continue
            roles = {"fleet": a.fleet, "vehicle": m.base_path, **simulation_inputs(veh, a.results_root, a.inputs_root)}
            params = {"vehicle": mid, "fleet": fleet.id, "base": m.base, "choices": m.choices,
                      "overrides": [o for o in m.overrides]}
            out.append({"id": mid, "vehicle": veh, "path": f"{a.fleet} (vehicle {mid})", "roles": roles,
                        "params": params, "member": True})
    for path in a.vehicle:
        vid = Path(path).name.split(".")[0]
        try:
            veh = read_vehicle(path)
        except InputError as err:
            problems += err.violations
            continue
        out.append({"id": vid, "vehicle": veh, "path": path, "params": {}, "member": False,
                    "roles": {"vehicle": path, **simulation_inputs(veh, a.results_root, a.inputs_root)}})
    ids = [v["id"] for v in out]
    dupes = sorted({i for i in ids if ids.count(i) > 1})
    if dupes:
        problems.append(Violation(file="--vehicle/--member", rule="vehicle ids of a batch are unique",
                                  value=", ".join(dupes)))
    missing = sorted({(role, p) for v in out for role, p in v["roles"].items() if not Path(p).is_file()})
    problems += [Violation(file=p, rule="file exists", column=role) for role, p in missing]
    if problems:
        raise InputError(problems, context=RULE)
    return out


def run_batch(a) -> int:
    from ..models.whtc import select_correction_factor
    from ..sim.inputs import load_vehicle_inputs
    from ..sim.mission import SimulationError
    from .simulate import kernel_log_line, log_results, simulate_vehicle_runs, write_simulation

    t0 = time.perf_counter()
    vehicles = plan(a)
    out = Path(a.out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
    except OSError as exc:
        raise OutputError(out, exc.strerror or type(exc).__name__) from None
    cache: dict = {}
    cycle_cache: dict = {}
    failed: list[str] = []
    runs = 0
    try:
        for i, v in enumerate(vehicles, start=1):
            roles = v["roles"]
            cycles = {k[len("cycle_"):]: p for k, p in roles.items() if k.startswith("cycle_")}
            inputs = load_vehicle_inputs(v["path"], roles["fuel_map"], roles["full_load"], roles["loss_map"],
                                         roles["whtc_by_mission"], cycles, roles.get("alternator_map"),
                                         roles.get("alternator_yaml"), vehicle=v["vehicle"], cache=cache,
                                         whr_map_path=roles.get("whr_map"), exhaust_map_path=roles.get("exhaust_map"))
            inputs.whtc_by_mission, whtc_column = select_correction_factor(inputs.whtc_by_mission,
                                                                           a.whtc_correction_factor)
            _log(f"{RULE}: vehicle {i}/{len(vehicles)}: {v['id']}")
            try:
                results = simulate_vehicle_runs(inputs, a.time_step_s, v["id"], cycle_cache)
            except SimulationError as exc:
                failed.append(f"{v['id']}: {exc}")
                continue
            runs += len(results)
            folder = tmp / v["id"]
            modal = folder if (a.modal or not v["member"]) else None
            bad = write_simulation(results, inputs, roles, a.whtc_correction_factor, whtc_column,
                                   folder / "summary.parquet", modal, RULE, v["params"])
            log_results(results, f"{RULE} {v['id']}")
            failed += [f"{v['id']} {k}: {name}" for k, name in bad]
        if failed:
            print(f"ERROR ({RULE}): " + "; ".join(failed), file=sys.stderr)
            return 1
        from ..provenance import replace_folder

        replace_folder(tmp, out)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    _log(kernel_log_line(RULE))
    _log(f"{RULE}: {len(vehicles)} vehicles, {runs} runs in {time.perf_counter() - t0:.1f} s -> {out}")
    return 0


def _parser(name: str) -> argparse.ArgumentParser:
    from ..cli import description
    from .simulate import _whtc_option

    p = argparse.ArgumentParser(prog=f"python -m pipeline {name}", description=description(name))
    p.add_argument("--out", required=True, metavar="DIR",
                   help="folder to write, one sub-folder <vehicle> per vehicle (required; replaced when complete)")
    p.add_argument("--results-root", required=True, metavar="DIR",
                   help="results folder holding the lab artifacts (engines/, gearboxes/, alternators/, cycles/) "
                        "(required)")
    p.add_argument("--inputs-root", required=True, metavar="DIR",
                   help="inputs folder (alternators/<id>/alternator.yaml, vehicles/ of a fleet) (required)")
    p.add_argument("--vehicle", action="append", default=[], metavar="PATH",
                   help="vehicle YAML to simulate, its file stem the vehicle id (repeatable)")
    p.add_argument("--fleet", metavar="PATH", help="fleet file inputs/fleets/<fleet>.yaml of the --member vehicles")
    p.add_argument("--member", action="append", default=[], metavar="ID",
                   help="id of a vehicle of --fleet to simulate (repeatable)")
    p.add_argument("--modal", action="store_true",
                   help="also write the modal files of fleet members (vehicle files always get them)")
    p.add_argument("--time-step-s", type=float, default=None, metavar="DT",
                   help="simulation time step [s] (default: each vehicle's simulation.time_step_s, 0.5 s)")
    _whtc_option(p)
    return p


def main(argv: list[str]) -> int:
    name, rest = argv[0], argv[1:]
    a = _parser(name).parse_args(rest)
    problems = []
    if a.member and not a.fleet:
        problems.append(Violation(file="--member", rule="--member needs --fleet", value=", ".join(a.member)))
    if not a.member and not a.vehicle:
        problems.append(Violation(file="--vehicle/--member", rule="at least one vehicle to simulate"))
    if a.time_step_s is not None and not (0 < a.time_step_s <= 2):
        problems.append(Violation(file="--time-step-s", rule="0 < time step <= 2 s", value=str(a.time_step_s)))
    if problems:
        raise InputError(problems, context=RULE)
    return run_batch(a)
