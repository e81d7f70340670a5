"""The declaration record of the example's declaration-mode tractor: valid against its JSON Schema, every run
the segment table gives, the regulation's weights as they stand, the weighted CO2 recomputed by hand from the
simulation summary, and every run's inputs with their SHA-256."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import jsonschema
import pytest
from decl_refs import DATA, REPO, table_rows

from pipeline.cli import main as cli
from pipeline.provenance import read_artifact
from pipeline.sim.lab_artifacts import build_lab_artifacts

VEHICLE = REPO / "inputs" / "vehicles" / "tractor-4x2-decl.yaml"


@pytest.fixture(scope="module")
def record(tmp_path_factory):
    if not VEHICLE.is_file():
        pytest.skip("bundled example data not present")
    tmp = tmp_path_factory.mktemp("decl-record")
    p = build_lab_artifacts(REPO / "inputs", tmp / "art", vehicle_id="tractor-4x2-decl")
    summary = tmp / "sim" / "summary.parquet"
    args = ["simulate", "--vehicle", p["vehicle"], "--fuel-map", p["fuel_map"], "--full-load", p["full_load"],
            "--loss-map", p["loss_map"], "--whtc-by-mission", p["whtc_by_mission"], "--summary-out", summary,
            "--modal-dir", tmp / "sim"]
    args += [f"--cycle={k}={v}" for k, v in p["cycles"].items()]
    assert cli([str(a) for a in args]) == 0
    out = tmp / "tractor-4x2-decl.json"
    assert cli([str(a) for a in ["declare", "--vehicle", p["vehicle"], "--summary", summary, "--whtc-by-mission",
                                 p["whtc_by_mission"], "--artifact", p["fuel_map"], "--artifact", p["full_load"],
                                 "--artifact", p["loss_map"], "--out", out]]) == 0
    return json.loads(out.read_text()), read_artifact(summary)[0], p


def test_record_is_valid_against_its_schema(record):
    rec, _, _ = record
    schema = json.loads((REPO / "schemas" / "declaration.schema.json").read_text())
    jsonschema.Draft202012Validator(schema).validate(rec)
    assert rec["mode"] == "declaration" and rec["declaration_mode"]["table_version"] == "current"


def test_runs_are_the_groups_missions_and_loadings(record):
    rec, _, _ = record
    dm = rec["declaration_mode"]
    row = next(r for r in table_rows("current", "SegmentTable.csv") if r["Vehicle Category"] == "Tractor"
               and r["Axle Conf."] == "4x2" and float(r["GVW_Min"]) < 18.0 <= float(r["GVW_Max"]))
    assert dm["vehicle_group"] == row["HDV class"] == "5"
    missions = {"Long haul": "long-haul", "Long haul EMS": "long-haul-ems", "Regional delivery": "regional-delivery",
                "Regional delivery EMS": "regional-delivery-ems", "Urban delivery": "urban-delivery"}
    expected = {(missions[h], ld) for h in missions if row[h] not in ("", "-") for ld in ("low", "reference")}
    assert {(r["mission"], r["loading"]) for r in dm["runs"]} == expected


def test_weights_are_the_table_row_and_the_weighted_value_follows_from_the_summary(record):
    rec, summary, _ = record
    dm = rec["declaration_mode"]
    assert dm["weighting_group"] == "5-LH"   # group 5, sleeper cab, 325 kW >= 265 kW
    table = next(r for r in table_rows("current", "CO2Standards/MissionProfileWeights.csv")
                 if r["Weighting Group"] == "5-LH")
    cols = {"long-haul": "LongHaul", "regional-delivery": "Regional Delivery", "long-haul-ems": "LongHaul EMS",
            "regional-delivery-ems": "Regional Delivery EMS"}
    co2 = {(r["mission"], r["loading"]): r["co2_g_per_km"] for r in summary.to_dict("records")}
    payload = {(r["mission"], r["loading"]): r["loading_kg"] for r in summary.to_dict("records")}
    total = total_pl = wsum = 0.0
    for run in dm["runs"]:
        low, ref = (float(x) for x in table[cols[run["mission"]]].split("/"))
        w = low if run["loading"] == "low" else ref
        assert run["weight"] == w
        total += w * co2[(run["mission"], run["loading"])]
        total_pl += w * payload[(run["mission"], run["loading"])] / 1000.0
        wsum += w
    assert wsum == pytest.approx(1.0)
    assert dm["weighted"]["co2_g_per_km"] == pytest.approx(total, rel=1e-9)
    assert dm["weighted"]["co2_g_per_tkm"] == pytest.approx(total / total_pl, rel=1e-9)
    assert rec["weighted"]["co2_g_per_km"] == pytest.approx(total, rel=1e-9)
    assert rec["weighting"]["source"] == "regulation" and rec["weighting"]["renormalised"] is False


def test_every_run_names_its_inputs_with_sha256(record):
    rec, _, _ = record
    dm = rec["declaration_mode"]
    for run in dm["runs"]:
        src = REPO / "pipeline" / "data" / "cycles" / run["cycle"]["file"]
        assert run["cycle"]["sha256"] == hashlib.sha256(src.read_bytes()).hexdigest()
        assert len(run["vehicle_settings_sha256"]) == 64
    for t in dm["tables"]:
        assert t["sha256"] == hashlib.sha256((DATA / "current" / t["file"]).read_bytes()).hexdigest()
    # EMS runs differ from their base mission's in their settings (payload, trailers, CdxA)
    sha = {(r["mission"], r["loading"]): r["vehicle_settings_sha256"] for r in dm["runs"]}
    assert sha[("long-haul", "reference")] != sha[("long-haul-ems", "reference")]
