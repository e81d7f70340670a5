"""The ``simulate-batch`` subcommand on small synthetic artifacts: a vehicle simulated in a batch gives the same
summary as alone and as ``simulate`` does (the artifacts and cycles shared through the batch's caches are not
changed by a run), fleet members carry their fleet, base and choices in the provenance, bad input of any
vehicle stops the batch before anything is written."""
from __future__ import annotations

import shutil

import pandas as pd
import yaml

from pipeline.provenance import read_artifact, read_provenance, sha256_file

from test_stage import _run_cli, _sim_args, write_synthetic_artifacts


def _study(tmp):
    """Synthetic artifacts in the workflow's results layout and a fleet of the synthetic vehicle."""
    art = write_synthetic_artifacts(tmp, missions=[
        {"name": "lh", "cycle": "c1", "mission_profile": "long-haul", "loadings": ["reference", "empty"]},
        {"name": "ud", "cycle": "c1", "mission_profile": "urban-delivery", "loadings": ["reference"]}])
    results, inputs = tmp / "results", tmp / "inputs"
    for src, dst in (("fuel_map", "engines/synthetic/fuel_map"), ("full_load", "engines/synthetic/full_load"),
                     ("whtc_by_mission", "engines/synthetic/whtc_by_mission"),
                     ("loss_map", "gearboxes/synthetic/loss_map"), ("c1", "cycles/c1")):
        (results / dst).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(art / f"{src}.parquet", results / f"{dst}.parquet")
    (inputs / "vehicles").mkdir(parents=True)
    shutil.copy(tmp / "veh.yaml", inputs / "vehicles" / "synth.yaml")
    (inputs / "fleets").mkdir()
    fleet = inputs / "fleets" / "f.yaml"
    fleet.write_text(yaml.safe_dump({"base": "synth", "options": {
        "aero": {"choices": {"std": {}, "kit": {"cda_m2": 4.8}}},
        "mass": {"choices": {"std": {}, "light": {"curb_mass_kg": 7000.0}}}}}))
    return art, results, inputs, fleet


def _batch(out, results, inputs, *args):
    return _run_cli(["simulate-batch", "--out", out, "--results-root", results, "--inputs-root", inputs, *args])


def _frame(path):
    return read_artifact(path)[0]


def test_batch_equals_single_runs_and_records_members(tmp_path):
    art, results, inputs, fleet = _study(tmp_path)
    vehicle = inputs / "vehicles" / "synth.yaml"
    members = ["synth-std-std", "synth-kit-std", "synth-kit-light"]
    rc, err = _batch(tmp_path / "b1", results, inputs, "--vehicle", vehicle, "--fleet", fleet,
                     *sum((["--member", m] for m in members), []))
    assert rc == 0, err
    assert "4 vehicles, 12 runs" in err
    # each member alone, in a batch of its own
    for m in members:
        rc, err = _batch(tmp_path / f"alone-{m}", results, inputs, "--fleet", fleet, "--member", m)
        assert rc == 0, err
        pd.testing.assert_frame_equal(_frame(tmp_path / "b1" / m / "summary.parquet"),
                                      _frame(tmp_path / f"alone-{m}" / m / "summary.parquet"))
    # the vehicle file as `simulate` does it (same lab artifacts)
    args = _sim_args(tmp_path, art)
    args[args.index("--vehicle") + 1] = vehicle
    args[args.index("--cycle") + 1] = f"c1={results / 'cycles' / 'c1.parquet'}"
    rc, err = _run_cli(args)
    assert rc == 0, err
    single = _frame(tmp_path / "out" / "summary.parquet")
    pd.testing.assert_frame_equal(_frame(tmp_path / "b1" / "synth" / "summary.parquet"), single)
    # the base choices change nothing; each choice changes what it should
    base = _frame(tmp_path / "b1" / "synth-std-std" / "summary.parquet")
    pd.testing.assert_frame_equal(base, single)
    kit = _frame(tmp_path / "b1" / "synth-kit-std" / "summary.parquet")
    assert (kit["e_air_kwh"] < base["e_air_kwh"]).all()
    light = _frame(tmp_path / "b1" / "synth-kit-light" / "summary.parquet")
    assert (light["total_mass_kg"] - kit["total_mass_kg"]).tolist() == [7000.0 - yaml.safe_load(
        vehicle.read_text())["curb_mass_kg"]] * 3
    # vehicle files get modal files, fleet members only their summary
    assert len(list((tmp_path / "b1" / "synth").glob("*.modal.parquet"))) == 3
    assert list((tmp_path / "b1" / "synth-kit-std").iterdir()) == [tmp_path / "b1" / "synth-kit-std" / "summary.parquet"]
    prov = read_provenance(tmp_path / "b1" / "synth-kit-light" / "summary.parquet")
    assert prov["rule"] == "simulate-batch"
    roles = {i["role"]: i for i in prov["inputs"]}
    assert roles["fleet"]["sha256"] == sha256_file(fleet)
    assert roles["vehicle"]["sha256"] == sha256_file(vehicle)
    assert roles["fuel_map"]["sha256"] == sha256_file(results / "engines" / "synthetic" / "fuel_map.parquet")
    assert prov["params"]["choices"] == {"aero": "kit", "mass": "light"}
    assert prov["params"]["vehicle"] == "synth-kit-light"


def test_bad_member_stops_the_batch_before_anything_is_written(tmp_path):
    _, results, inputs, fleet = _study(tmp_path)
    data = yaml.safe_load(fleet.read_text())
    data["options"]["mass"]["choices"]["bad"] = {"curb_mass_kg": -1}
    fleet.write_text(yaml.safe_dump(data))
    out = tmp_path / "b"
    rc, err = _batch(out, results, inputs, "--fleet", fleet, "--member", "synth-std-std", "--member", "synth-std-bad",
                     "--member", "nobody")
    assert rc == 2
    assert "synth-std-bad" in err and "curb_mass_kg" in err and "nobody" in err and "Traceback" not in err
    assert not out.exists() and not list(tmp_path.glob(".b.*"))
