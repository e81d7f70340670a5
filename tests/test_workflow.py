"""End-to-end workflow: lint, full run on the bundled example, no-op rerun, incremental reruns.

Runs the real `snakemake` CLI (as a user would) with ``--config inputs=... results=<tmp>``, so it also shows
that the workflow reads only below ``inputs`` and writes only below ``results``.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.workflow


def snakemake(*args, cwd=REPO, check=True):
    cmd = [sys.executable, "-m", "snakemake", *args]
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{proc.stdout}\n{proc.stderr}")
    return proc


def planned_rules(proc) -> dict[str, int]:
    """Job counts per rule from a dry run's 'Job stats' table."""
    text = proc.stdout + proc.stderr
    counts = {}
    m = re.search(r"Job stats:\n(.*?)\n\n", text, re.S)
    if not m:
        return counts
    for line in m.group(1).splitlines()[2:]:
        parts = line.split()
        if len(parts) == 2 and parts[0] != "total":
            counts[parts[0]] = int(parts[1])
    return counts


def test_lint_is_clean():
    proc = snakemake("--lint", check=False)
    out = (proc.stdout + proc.stderr).strip()
    assert proc.returncode == 0, out
    assert "Lints for" not in out, out


def test_snakefmt_is_clean():
    """Snakefile and rules/ follow snakefmt's formatting (STYLE.md: part of the test suite)."""
    proc = subprocess.run([sys.executable, "-m", "snakefmt", "--check", "Snakefile", "rules"],
                          cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_config_is_validated(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("inputs: inputs\nresults: results\nfuel_map_extrapolation: wild\n")
    proc = snakemake("-n", "--configfile", str(bad), check=False)
    assert proc.returncode != 0
    assert "fuel_map_extrapolation" in proc.stdout + proc.stderr


def test_full_run_produces_every_artifact(example_run):
    inputs, results, _, _ = example_run
    for engine in sorted(p.name for p in (inputs / "engines").iterdir()):
        for name in ["fuel_map.parquet", "fuel_map_grid.parquet", "whtc_correction.parquet",
                     "whtc_by_mission.parquet", "full_load.parquet"]:
            assert (results / "engines" / engine / name).is_file(), name
    for alt in (inputs / "alternators").iterdir():
        assert (results / "alternators" / alt.name / "alternator_map.parquet").is_file()
    for whr in (inputs / "whr").iterdir():
        assert (results / "whr" / whr.name / "whr_map.parquet").is_file()
    for gbx in (inputs / "gearboxes").iterdir():
        assert (results / "gearboxes" / gbx.name / "loss_map.parquet").is_file()
    # the 3 vehicle files and 9 variants in batches of config vehicle_batch_size (6): batch-001, batch-002
    batches = sorted(p.name for p in (results / "simulation").glob("batch-*"))
    assert batches == ["batch-001", "batch-002"], batches
    sizes = [len(list((results / "simulation" / b).glob("*/summary.parquet"))) for b in batches]
    assert sizes == [6, 6], sizes
    for veh in (inputs / "vehicles").glob("*.yaml"):
        assert len(list((results / "simulation").glob(f"batch-*/{veh.stem}/summary.parquet"))) == 1, veh.stem
        assert (results / "declarations" / f"{veh.stem}.json").is_file()
        assert (results / "reports" / f"{veh.stem}.html").is_file()
    assert (results / "comparison.parquet").is_file()
    assert (results / "reports" / "comparison.html").is_file()
    # the declarations' own checks (energy balance of every run, CO2 per tkm, the simulation's checks) all pass
    import json

    for f in sorted((results / "declarations").glob("*.json")):
        failed = [c["name"] for c in json.loads(f.read_text())["checks"] if not c["passed"]]
        assert failed == [], (f.name, failed)
    # nothing written next to the inputs
    assert not list(inputs.rglob("*.parquet"))


def test_no_job_compiles_the_loop(example_run):
    """The install compiled the numba loop ahead of time: compile_kernel only checks the extension and every
    simulation job runs it (the job logs say which; nothing is timed).  Without a usable extension (an edited
    editable install) compile_kernel compiles just in time and the jobs load that from numba's cache."""
    import json

    _, results, _, _ = example_run
    record = json.loads((results / "jit" / "kernel.json").read_text())
    if not record["jit"]:
        pytest.skip("numba JIT disabled (NUMBA_DISABLE_JIT=1)")
    logs = sorted((results / "logs" / "simulate_batch").glob("*.log"))
    assert logs
    if record["ahead_of_time"]:
        assert record["signatures"] == [], record
        expected = "simulation loop compiled ahead of time (extension pipeline.sim._kernel_aot, built at install)"
    else:
        assert len(record["signatures"]) == 1, record
        expected = "simulation loop loaded from the cache"
    for log in logs:
        text = log.read_text()
        assert expected in text, (log.name, text)
        assert "compiled in this process" not in text, (log.name, text)


def test_second_run_does_nothing(example_run):
    _, _, cfg, _ = example_run
    proc = snakemake("-n", "--cores", "2", "--config", *cfg)
    assert "Nothing to be done" in proc.stdout + proc.stderr, proc.stdout


def test_touching_whtc_reruns_only_whtc_and_dependents(example_run):
    inputs, _, cfg, _ = example_run
    engine = sorted(p.name for p in (inputs / "engines").iterdir())[0]
    whtc = inputs / "engines" / engine / "whtc.csv"
    original = whtc.read_bytes()
    # a bare touch (same bytes): Snakemake >= 9 compares checksums and reruns nothing
    os.utime(whtc)
    proc = snakemake("-n", "--cores", "2", "--config", *cfg)
    assert "Nothing to be done" in proc.stdout + proc.stderr, planned_rules(proc)
    # a real edit of the trace file (a comment line) reruns the WHTC rules and what depends on them
    with open(whtc, "a") as fh:
        fh.write("# re-run on the test bed\n")
    proc = snakemake("-n", "--cores", "2", "--config", *cfg)
    rules = set(planned_rules(proc))
    assert {"ingest_whtc_trace", "compute_whtc_correction"} <= rules, rules
    lab_untouched = {"ingest_fuel_map", "ingest_full_load", "fit_fuel_map", "ingest_whtc_measured",
                     "fit_alternator_map", "fit_whr_map", "fit_loss_map", "ingest_loss_tests", "ingest_cycle"}
    assert not rules & lab_untouched, rules
    # everything downstream of the mission factors follows
    assert "simulate_batch" in rules
    assert "declare_and_report" in rules
    # the original bytes back (newer, but with the checksum the artifacts recorded): nothing to do again
    whtc.write_bytes(original)
    proc = snakemake("-n", "--cores", "2", "--config", *cfg)
    assert "Nothing to be done" in proc.stdout + proc.stderr, planned_rules(proc)


def test_editing_a_physics_module_reruns_its_rules(example_run):
    _, _, cfg, _ = example_run
    module = REPO / "pipeline" / "models" / "alternator.py"
    original = module.read_bytes()
    st = module.stat()
    try:
        module.write_bytes(original + b"\n# edited by test_workflow\n")
        proc = snakemake("-n", "--cores", "2", "--config", *cfg)
        rules = set(planned_rules(proc))
    finally:
        module.write_bytes(original)
        os.utime(module, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert "fit_alternator_map" in rules, rules
    assert not rules & {"fit_fuel_map", "compute_whtc_correction", "fit_loss_map", "fit_whr_map",
                        "ingest_fuel_map", "ingest_cycle"}, rules


def test_snakemake_report_bundles_reports(example_run, tmp_path):
    _, results, cfg, _ = example_run
    out = tmp_path / "report.html"
    snakemake("--cores", "2", "--config", *cfg, "--report", str(out))
    assert out.is_file() and out.stat().st_size > 10_000


def test_artifacts_match_their_schemas(example_run):
    """Every lab artifact of the example run passes its pandera artifact schema (schemas/tables.py)."""
    from pipeline.provenance import read_artifact, read_provenance
    from pipeline.schemas.tables import ARTIFACTS, validate

    _, results, _, _ = example_run
    checked = 0
    for kind in ["engines", "alternators", "whr", "gearboxes"]:
        for path in sorted((results / kind).rglob("*.parquet")):
            key = path.stem
            assert key in ARTIFACTS, f"no artifact schema for {path.name}"
            df, _ = read_artifact(path)
            assert validate(df, ARTIFACTS[key], str(path)) == [], path
            rec = read_provenance(path)
            assert rec["rule"] and rec["inputs"] and rec["code_hash"], path
            checked += 1
    assert checked >= 10


def test_simulation_rule_lists_every_simulation_module():
    """rules/common.smk SIM_CODE_MODULES must name every module of pipeline.sim.core.CODE_MODULES."""
    import ast

    from pipeline.sim.core import CODE_MODULES

    src = (REPO / "rules" / "common.smk").read_text()
    start = src.index("SIM_CODE_MODULES = [")
    listed = ast.literal_eval(src[start + len("SIM_CODE_MODULES = "): src.index("]", start) + 1])
    assert set(CODE_MODULES) - {"pipeline.stages.simulate"} <= set(listed)


def test_bad_input_stops_the_rule_with_a_clear_message(tmp_path):
    """A malformed raw file stops its rule with file, row, column and rule; nothing partial, others untouched."""
    inputs = tmp_path / "inputs"
    shutil.copytree(REPO / "inputs", inputs)
    results = tmp_path / "results"
    cfg = [f"inputs={inputs}", f"results={results}"]
    good = results / "gearboxes" / "amt12" / "loss_map.parquet"
    snakemake("--cores", "2", "--config", *cfg, "--", str(good))
    before = good.read_bytes()
    fuel_map = inputs / "engines" / "e325" / "fuel_map.csv"
    lines = fuel_map.read_text().splitlines()
    header = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    first = lines[header + 1].split(",")
    lines[header + 1] = ",".join([first[0], first[1], "-12.5"])  # negative fuel flow in data row 1
    second = lines[header + 2].split(",")
    lines[header + 2] = ",".join([second[0], "abc", second[2]])  # non-numeric torque in data row 2
    fuel_map.write_text("\n".join(lines) + "\n")
    target = results / "engines" / "e325" / "fuel_map.parquet"
    proc = snakemake("--cores", "2", "--keep-going", "--config", *cfg, "--", str(target), str(good), check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "Traceback" not in out
    assert str(fuel_map) in out
    assert "row 1" in out and "fuel_g_per_h" in out
    assert "row 2" in out and "torque_nm" in out
    assert not (results / "engines" / "e325" / "fuel_map_points.parquet").exists()
    assert not target.exists()
    assert not [p for p in results.rglob(".*.tmp")]
    assert good.read_bytes() == before


def test_deleted_intermediate_artifact_is_rebuilt_by_a_plain_rerun(example_run):
    """An intermediate artifact of the provenance chain, deleted, is rebuilt by a plain `snakemake` run (it
    is a target of `rule all`), so later declarations never meet "derived artifact ... exists" errors."""
    inputs, results, cfg, _ = example_run
    engine = sorted(p.name for p in (inputs / "engines").iterdir())[0]
    points = results / "engines" / engine / "fuel_map_points.parquet"
    before = points.read_bytes()
    points.unlink()
    proc = snakemake("-n", "--cores", "2", "--config", *cfg)
    rules = planned_rules(proc)
    assert "ingest_fuel_map" in rules, proc.stdout
    # what depends on it is brought up to date in the same run
    assert {"fit_fuel_map", "declare_and_report"} <= set(rules), rules
    # rebuild just that file to keep this test short: same inputs give the same bytes, and nothing else reruns
    snakemake("--cores", "2", "--config", *cfg, "--", str(points))
    assert points.read_bytes() == before
    proc = snakemake("-n", "--cores", "2", "--config", *cfg)
    assert "Nothing to be done" in proc.stdout + proc.stderr, planned_rules(proc)


def test_path_like_component_id_in_a_fresh_results_folder_is_named(tmp_path):
    """A vehicle naming a component by a path, with no results folder yet: the vehicle file, the key and the
    rule are named before the job graph is built (no MissingInputException, nothing written)."""
    inputs = tmp_path / "inputs"
    shutil.copytree(REPO / "inputs", inputs)
    vehicle = inputs / "vehicles" / "tractor-4x2.yaml"
    vehicle.write_text(vehicle.read_text().replace("gearbox: amt12", "gearbox: ../../gearboxes/amt12", 1))
    results = tmp_path / "results"
    proc = snakemake("-n", "--config", f"inputs={inputs}", f"results={results}", check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert f"{vehicle}, column 'gearbox': rule broken: gearbox is a component id" in out, out
    assert "Exception" not in out and "Traceback" not in out, out
    assert not results.exists()


def test_fleet_results_are_one_dataset_partitioned_by_vehicle(example_run):
    """The example fleet (inputs/fleets/tractor-4x2-options.yaml, 16 vehicles): one hive-partitioned Parquet dataset
    that pyarrow reads as a table, its per-vehicle weighted CO2 and the options' effects recomputed here."""
    import hashlib
    import itertools

    import pandas as pd
    import pyarrow.dataset as ds

    from pipeline.provenance import read_artifact, read_provenance

    _, results, _, _ = example_run
    root = results / "fleet" / "tractor-4x2-options"
    table = ds.dataset(root / "summary", format="parquet", partitioning="hive").to_table()
    df = table.to_pandas()
    choices = {"tyres": ["standard", "low-rrc"], "axle": ["std-ratio", "downspeed"],
               "alternator": ["alt-std", "alt-hi-eff"], "adas": ["none", "predictive"]}
    ids = {"-".join(["tractor-4x2", *c]) for c in itertools.product(*choices.values())}
    assert set(df["vehicle"]) == ids
    assert len(df) == 16 * 5  # the example vehicle's 5 missions x loadings
    for vid in sorted(ids)[:3]:
        part = root / "summary" / f"vehicle={vid}" / "part-0.parquet"
        batch = results / "simulation" / "fleet-tractor-4x2-options-001" / vid / "summary.parquet"
        rows = df[df["vehicle"] == vid].sort_values(["mission", "loading"]).reset_index(drop=True)
        summary = read_artifact(batch)[0]
        pd.testing.assert_frame_equal(rows[summary.columns].astype(summary.dtypes.to_dict()), summary,
                                      check_dtype=False)
        prov = read_provenance(part)
        assert prov["rule"] == "fleet-dataset" and prov["params"]["vehicle"] == vid
        recorded = {i["role"]: i["sha256"] for i in prov["inputs"]}
        assert recorded["summary"] == hashlib.sha256(batch.read_bytes()).hexdigest()
    # weighted CO2: group 5-LH weights of Regulation (EU) 2019/1242 Annex I, long-haul 0.27/0.63 and regional
    # delivery 0.03/0.07 (low/reference); the example simulates only the reference loadings of these, so the
    # renormalised weights are 0.63/0.70 and 0.07/0.70
    vehicles = read_artifact(root / "vehicles.parquet")[0].set_index("vehicle")
    for vid in ids:
        r = df[df["vehicle"] == vid].set_index(["mission", "loading"])["co2_g_per_km"]
        want = 0.9 * r[("long-haul", "reference")] + 0.1 * r[("regional-delivery", "reference")]
        assert vehicles.loc[vid, "co2_g_per_km"] == pytest.approx(want, rel=1e-12)
    # effect of the low-rolling-resistance tyres: every pair differing only in the tyres, recomputed here
    effects = read_artifact(root / "effects.parquet")[0].set_index(["option", "choice"])
    changes = []
    for rest in itertools.product(*list(choices.values())[1:]):
        lo, std = ("-".join(["tractor-4x2", t, *rest]) for t in ("low-rrc", "standard"))
        changes.append(100 * (vehicles.loc[lo, "co2_g_per_km"] / vehicles.loc[std, "co2_g_per_km"] - 1))
    row = effects.loc[("tyres", "low-rrc")]
    assert row["pairs"] == 8
    assert row["mean_change_percent"] == pytest.approx(sum(changes) / 8, rel=1e-12)
    assert row["max_change_percent"] == pytest.approx(max(changes)) and max(changes) < 0  # lower RRC saves fuel
    html = (results / "reports" / "fleets" / "tractor-4x2-options.html").read_text()
    for option, names in choices.items():
        assert f'data-option="{option}"' in html and all(n in html for n in names)
    assert 'id="fig-fleet-distribution"' in html and 'id="best-table"' in html
    assert {p.name for p in (results / "reports" / "plots" / "fleets" / "tractor-4x2-options").glob("*.svg")} == \
        {"fig-fleet-distribution.svg", "fig-fleet-effects.svg"}
