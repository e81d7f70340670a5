"""Declaration record: weighting, provenance leaves, WHTC factors, checks, schema, determinism."""
from __future__ import annotations

import csv
import hashlib
import json
import math
from pathlib import Path

import jsonschema
import pyarrow.parquet as pq
import pytest

from report_fixtures import build_case
from pipeline.cli import main as cli
from pipeline.errors import InputError
from pipeline.stages import declare

REL = 1e-9  # relative tolerance on recomputed sums: the record keeps 10 significant digits
OUT = "results/declarations/fx-tractor.json"


def declare_args(case, out=OUT, weights=None, extra=()):
    args = ["declare", "--vehicle", case.vehicle, "--summary", case.summary, "--whtc-by-mission",
            case.whtc_by_mission, "--whtc-correction", case.whtc_correction]
    for a in case.artifacts:
        args += ["--artifact", a]
    if weights:
        args += ["--weights", weights]
    return args + list(extra) + ["--out", out]


def summary_by_run(case):
    """Summary rows straight from the Parquet file (pyarrow), keyed by (mission, loading)."""
    rows = pq.read_table(case.summary).to_pylist()
    return {(r["mission"], r["loading"]): r for r in rows}


def run_declare(case, **kw):
    assert cli(declare_args(case, **kw)) == 0
    return json.loads(Path(kw.get("out", OUT)).read_text())


def test_default_weighted_result_equals_hand_computed_weighting(case):
    rec = run_declare(case)
    s = summary_by_run(case)
    # Regulation (EU) 2019/1242 Annex I weighting factors, group 5-LH (VECTO MissionProfileWeights.csv row
    # "5-LH": LongHaul 0.27/0.63, Regional Delivery 0.03/0.07, low/reference loading); the fixture tractor
    # simulates long-haul low + reference and regional-delivery reference only, so the table weights
    # 0.27 + 0.63 + 0.07 = 0.97 are renormalised over that set.
    table = {("long-haul", "low"): 0.27, ("long-haul", "reference"): 0.63, ("regional", "reference"): 0.07}
    total = sum(table.values())
    w = {k: v / total for k, v in table.items()}
    co2_km = sum(w[k] * s[k]["co2_g_per_km"] for k in w)
    payload_t = sum(w[k] * s[k]["loading_kg"] / 1000.0 for k in w)
    fc_km = sum(w[k] * s[k]["fc_g_per_km"] for k in w)
    assert rec["weighted"]["co2_g_per_km"] == pytest.approx(co2_km, rel=REL)
    assert rec["weighted"]["co2_g_per_tkm"] == pytest.approx(co2_km / payload_t, rel=REL)
    assert rec["weighted"]["fc_g_per_km"] == pytest.approx(fc_km, rel=REL)
    assert rec["weighted"]["payload_t"] == pytest.approx(payload_t, rel=REL)
    # the regulation divides weighted CO2 by weighted payload: not the weighted mean of per-run g/tkm
    mean_of_tkm = sum(w[k] * s[k]["co2_g_per_tkm"] for k in w)
    assert abs(rec["weighted"]["co2_g_per_tkm"] - mean_of_tkm) > 1.0
    wt = rec["weighting"]
    assert wt["source"] == "default" and wt["weighting_group"] == "5-LH" and wt["renormalised"] is True
    assert wt["weight_sum_before_renormalisation"] == pytest.approx(0.97, rel=REL)
    used = {(x["mission"], x["loading"]): x["weight"] for x in wt["weights"]}
    assert used == pytest.approx(w, rel=REL)
    # per-run results are the summary's numbers
    for r in rec["results"]:
        k = (r["mission"], r["loading"])
        for col in ("fc_g_per_km", "co2_g_per_km", "co2_g_per_tkm", "distance_km"):
            assert r[col] == pytest.approx(s[k][col], rel=REL)
        assert r["payload_kg"] == s[k]["loading_kg"]


def test_user_weights_summing_to_one_are_used_as_given(case):
    weights = [{"mission": "long-haul", "loading": "low", "weight": 0.2},
               {"mission": "long-haul", "loading": "reference", "weight": 0.5},
               {"mission": "regional", "loading": "reference", "weight": 0.3}]
    Path("w.json").write_text(json.dumps(weights))
    rec = run_declare(case, weights="w.json")
    s = summary_by_run(case)
    # hand calculation: sum(w*CO2_km) and sum(w*CO2_km) / sum(w*payload_t)
    num = 0.2 * s[("long-haul", "low")]["co2_g_per_km"] + 0.5 * s[("long-haul", "reference")]["co2_g_per_km"] \
        + 0.3 * s[("regional", "reference")]["co2_g_per_km"]
    den = 0.2 * 2.6 + 0.5 * 19.3 + 0.3 * 19.3  # payloads of the fixture vehicle [t]
    assert rec["weighted"]["co2_g_per_km"] == pytest.approx(num, rel=REL)
    assert rec["weighted"]["co2_g_per_tkm"] == pytest.approx(num / den, rel=REL)
    assert rec["weighting"]["source"] == "user" and rec["weighting"]["renormalised"] is False
    assert "raw_inputs" in rec and any(f["path"] == "w.json" for f in rec["raw_inputs"])


def test_user_weights_not_summing_to_one_are_an_error_unless_renormalised(case, capsys):
    weights = [{"mission": "long-haul", "loading": "low", "weight": 0.2},
               {"mission": "long-haul", "loading": "reference", "weight": 0.5}]
    Path("w.json").write_text(json.dumps(weights))
    assert cli(declare_args(case, weights="w.json")) == 2
    err = capsys.readouterr().err
    assert "sum to 1" in err and "0.7" in err and "Traceback" not in err
    assert not Path(OUT).exists()
    rec = run_declare(case, weights="w.json", extra=["--renormalise"])
    assert rec["weighting"]["renormalised"] is True
    assert rec["weighting"]["weight_sum_before_renormalisation"] == pytest.approx(0.7, rel=REL)
    used = {(x["mission"], x["loading"]): x["weight"] for x in rec["weighting"]["weights"]}
    assert used[("long-haul", "low")] == pytest.approx(0.2 / 0.7, rel=REL)
    assert used[("regional", "reference")] == 0.0


def test_empty_weights_list_means_defaults(case):
    Path("w.json").write_text("[]")
    rec = run_declare(case, weights="w.json")
    assert rec["weighting"]["source"] == "default"


def test_bad_weights_file_lists_every_problem(case, capsys):
    Path("w.json").write_text(json.dumps([
        {"mission": "long-haul", "loading": "low", "weight": 1.5},
        {"mission": "nowhere", "loading": "low", "weight": 0.1},
        {"mission": "long-haul", "loading": "low"},
    ]))
    assert cli(declare_args(case, weights="w.json")) == 2
    err = capsys.readouterr().err
    assert "0 <= weight <= 1" in err and "exactly mission, loading, weight" in err


def test_weight_table_matches_vecto_reference_file(vecto_ref):
    """MISSION_PROFILE_WEIGHTS equals VECTO's MissionProfileWeights.csv (EMS columns all zero there)."""
    path = vecto_ref / "VectoCore/VectoCore/Resources/Declaration/CO2Standards/MissionProfileWeights.csv"
    with open(path, newline="") as fh:
        rows = [[c.strip() for c in r] for r in csv.reader(fh)]
    head, body = rows[0], rows[1:]
    profile = {"LongHaul": "long-haul", "Regional Delivery": "regional-delivery", "Urban Delivery": "urban-delivery",
               "Municipal Utility": "municipal-utility", "Construction": "construction"}
    assert {r[0] for r in body} == set(declare.MISSION_PROFILE_WEIGHTS)
    for r in body:
        group, table = r[0], declare.MISSION_PROFILE_WEIGHTS[r[0]]
        total = 0.0
        for col, cell in zip(head[1:], r[1:]):
            low, ref = (float(x) for x in cell.split("/"))
            total += low + ref
            if col.endswith("EMS"):
                assert low == ref == 0.0
                continue
            assert table.get((profile[col], "low"), 0.0) == low, (group, col)
            assert table.get((profile[col], "reference"), 0.0) == ref, (group, col)
        assert total == pytest.approx(1.0, abs=1e-12), group  # each group's factors sum to 1


def test_raw_inputs_are_the_leaves_of_the_provenance_chain(case):
    rec = run_declare(case)
    got = {f["path"]: f for f in rec["raw_inputs"]}
    # every raw file the fixture wrote fed some artifact (or is the vehicle file) and nothing else is raw
    assert sorted(got) == case.raw_files
    for p, f in got.items():
        data = Path(p).read_bytes()
        assert f["sha256"] == hashlib.sha256(data).hexdigest() and f["bytes"] == len(data)
    rules = {a["path"]: a["rule"] for a in rec["artifacts"]}
    # intermediate artifact reached only through fuel_map.parquet's provenance
    assert rules["results/engines/e1/fuel_map_points.parquet"] == "ingest"
    assert rules[case.summary] == "simulate"


def test_stale_chain_is_reported(case, capsys):
    # edit a raw file after the artifacts were made: the chain no longer proves the numbers
    Path("inputs/engines/e1/fuel_map.csv").write_text("engine_speed_rpm,torque_nm,fuel_g_per_h\n600,0,900\n")
    assert cli(declare_args(case)) == 2
    err = capsys.readouterr().err
    assert "inputs/engines/e1/fuel_map.csv" in err and "provenance chain" in err
    assert not Path(OUT).exists()


def test_whtc_factors_and_checks(case):
    rec = run_declare(case)
    cf = case.extra["cf"]
    w = case.extra["whtc_weights"]["long-haul"]
    # seed §4.1.1: mission factor = sum of sub-cycle factors x mission weights (urban, rural, motorway)
    lh = cf["urban"] * w[0] + cf["rural"] * w[1] + cf["motorway"] * w[2]
    by = {x["mission_profile"]: x for x in rec["whtc"]["by_mission"]}
    assert set(by) == {"long-haul", "regional-delivery"}
    assert by["long-haul"]["correction_factor"] == pytest.approx(lh, rel=REL)
    assert [x["subcycle"] for x in rec["whtc"]["subcycles"]] == ["urban", "rural", "motorway"]
    assert rec["whtc"]["subcycles"][0]["correction_factor"] == pytest.approx(1200.0 / 1150.0, rel=REL)
    for r in rec["results"]:
        assert r["whtc_correction_factor"] == by[r["mission_profile"]]["correction_factor"]
    names = {c["name"]: c for c in rec["checks"]}
    sim = names["long-haul.low/energy_balance"]
    assert sim["source"] == "simulation" and sim["passed"] and sim["detail"]["tolerance"] == 0.005
    assert "long-haul.low/passed" not in names and "long-haul.low" not in names  # aggregate verdict dropped
    assert {n for n in names if n.endswith("/distance")} == {f"{m}.{l}/distance" for m, l in case.runs}
    assert names["energy_balance[long-haul/low]"]["passed"]
    assert rec["all_checks_passed"] is True
    assert rec["components"]["engine"]["id"] == "e1" and rec["components"]["engine"]["rated_power_kw"] == 325
    assert rec["components"]["gearbox"]["type"] == "AMT"
    assert rec["software"]["package"] == "hdv-co2-pipeline" and len(rec["software"]["code_hash"]) == 64


def test_failed_simulation_check_is_recorded(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    case = build_case(tmp_path, checks={"energy_balance": {"passed": False, "max_relative_error": 0.02},
                                        "distance": True})
    rec = run_declare(case)
    names = {c["name"]: c for c in rec["checks"]}
    assert names["energy_balance"]["passed"] is False and names["distance"]["passed"] is True
    assert rec["all_checks_passed"] is False


def test_energy_balance_closure_hand_example():
    # 100 kWh positive engine work, 2 kWh motoring; demand terms sum to 97.5 kWh: error 0.5 kWh = 0.5 %
    row = {"e_fcmap_pos_kwh": 100.0, "e_fcmap_neg_kwh": -2.0, "e_air_kwh": 50.0, "e_roll_kwh": 40.0,
           "e_aux_kwh": 7.5}
    eb = declare.energy_balance(row)
    assert eb["error_kwh"] == pytest.approx(0.5, abs=1e-12)
    assert eb["relative_error"] == pytest.approx(0.005, abs=1e-12)


def test_energy_balance_counts_components_once():
    """A city-bus run with an electrical system and an ORC feeding it (figures of such a summary row, kWh): the
    engine's work 66.513 - 5.592 = 60.921 equals the road loads, brakes, losses, auxiliaries and the components'
    crank energy 10.362 summed by hand (60.921); the electrical system's and the WHR unit's own columns break
    that 10.362 down and must not be added again (they would make the error about 17 kWh)."""
    row = {"e_fcmap_pos_kwh": 66.513, "e_fcmap_neg_kwh": -5.592, "e_air_kwh": 3.311, "e_roll_kwh": 9.370,
           "e_grad_kwh": -0.005, "e_inertia_kwh": 0.0, "e_brake_kwh": 19.446, "e_gbx_axl_loss_kwh": 4.741,
           "e_ret_loss_kwh": 0.0, "e_clutch_loss_kwh": 1.183, "e_aux_kwh": 12.513, "e_components_kwh": 10.362,
           "e_aux_ice_off_kwh": 0.0, "e_whr_kwh": 2.021, "e_whr_mechanical_kwh": 0.0, "e_whr_electrical_kwh": 2.021,
           "e_electrical_kwh": 10.362, "e_electrical_demand_kwh": 8.073, "e_electrical_alternator_kwh": 6.052}
    eb = declare.energy_balance(row)
    assert eb["engine_work_kwh"] == pytest.approx(60.921, abs=1e-9)
    assert eb["demand_kwh"] == pytest.approx(60.921, abs=1e-9)
    assert abs(eb["error_kwh"]) < 1e-9 and eb["relative_error"] <= declare.ENERGY_BALANCE_LIMIT


def test_record_validates_and_schema_rejects_broken_record(case):
    rec = run_declare(case)
    from pipeline.schemas import schema_path

    schema = json.loads(schema_path("declaration.schema.json").read_text())
    jsonschema.Draft202012Validator(schema).validate(rec)
    broken = json.loads(json.dumps(rec))
    broken["results"][0]["co2_g_per_km"] = -1.0
    del broken["software"]
    with pytest.raises(InputError) as exc:
        declare.validate_declaration(broken)
    text = exc.value.format()
    assert "software" in text and "results/0/co2_g_per_km" in text


def test_missing_summary_row_and_columns_are_input_errors(case, capsys):
    import pandas as pd
    from pipeline.provenance import provenance_record, write_artifact

    df = pd.read_parquet(case.summary).iloc[:2].drop(columns=["e_aux_kwh"])
    write_artifact(df, "bad_summary.parquet", provenance_record("simulate", [case.vehicle]))
    args = declare_args(case)
    args[args.index("--summary") + 1] = "bad_summary.parquet"
    assert cli(args) == 2
    err = capsys.readouterr().err
    assert "e_aux_kwh" in err and "Traceback" not in err
    df = pd.read_parquet(case.summary).iloc[:2]
    write_artifact(df, "bad_summary.parquet", provenance_record("simulate", [case.vehicle]))
    assert cli(args) == 2
    assert "regional/reference missing" in capsys.readouterr().err


def test_missing_file_is_an_input_error(case, capsys):
    args = declare_args(case)
    args[args.index("--whtc-by-mission") + 1] = "results/nope.parquet"
    assert cli(args) == 2
    assert "results/nope.parquet" in capsys.readouterr().err


def test_two_clean_runs_give_identical_bytes(tmp_path, monkeypatch):
    outs = []
    for name in ("a", "b"):
        root = tmp_path / name
        root.mkdir()
        monkeypatch.chdir(root)
        case = build_case(root)
        assert cli(declare_args(case)) == 0
        outs.append(Path(OUT).read_bytes())
        assert cli(declare_args(case, out="again.json")) == 0
        assert Path("again.json").read_bytes() == outs[-1]
    assert outs[0] == outs[1]
    text = outs[0].decode()
    assert json.dumps(json.loads(text), sort_keys=True, indent=2, ensure_ascii=False) + "\n" == text


def test_normalise_checks_forms():
    lst = declare.normalise_checks([{"check": "b", "status": "fail", "x": 1.5}, {"name": "a", "ok": True}], "simulation")
    assert [(c["name"], c["passed"]) for c in lst] == [("a", True), ("b", False)]
    assert lst[1]["detail"]["x"] == 1.5
    dct = declare.normalise_checks({"z": True, "y": {"passed": False}}, "simulation")
    assert [(c["name"], c["passed"]) for c in dct] == [("y", False), ("z", True)]
    unknown = declare.normalise_checks({"q": {"value": 3}}, "simulation")
    assert unknown[0]["passed"] is False  # no verdict recorded is not a pass
    nested = declare.normalise_checks({"lh.ref": {"energy_balance": {"passed": True, "residual_kwh": 0.1},
                                                  "distance": {"passed": False}, "passed": False}}, "simulation")
    assert [(c["name"], c["passed"]) for c in nested] == [("lh.ref/distance", False), ("lh.ref/energy_balance", True)]
    runs = declare.normalise_checks([{"mission": "lh", "loading": "ref", "checks": {"x": {"ok": True}}}], "simulation")
    assert [(c["name"], c["passed"]) for c in runs] == [("lh.ref/checks/x", True)]


def test_round_sig():
    assert declare.round_sig(123.456789012345) == 123.456789
    assert declare.round_sig(float("nan")) is None and declare.round_sig(math.inf) is None


def test_engineering_run_without_declaration_weight(tmp_path, monkeypatch):
    # an imported VECTO engineering job: one mission, one loading; a tractor's weighting group 5-LH gives
    # urban delivery weight 0 (Regulation (EU) 2019/1242 Annex I), so there is no declared value to compute
    monkeypatch.chdir(tmp_path)
    case = build_case(tmp_path, missions=[{"name": "urban", "cycle": "lh", "mission_profile": "urban-delivery",
                                           "loadings": ["reference"]}])
    run_declare(case)
    rec = json.loads(Path(OUT).read_text())
    jsonschema.Draft202012Validator(declare.declaration_schema()).validate(rec)
    assert rec["run_type"] == "engineering" and rec["declared_value"] is False
    assert len(rec["run_type_reasons"]) == 1 and "zero weight" in rec["run_type_reasons"][0]
    assert "5-LH" in rec["run_type_reasons"][0]
    assert all(rec["weighted"][k] is None for k in ("co2_g_per_km", "co2_g_per_tkm", "fc_g_per_km", "payload_t"))
    assert rec["weighted"]["weight_sum"] == 0.0
    # the per-run result is recorded as simulated, with weight 0
    row = summary_by_run(case)[("urban", "reference")]
    (res,) = rec["results"]
    assert res["weight"] == 0.0 and res["co2_g_per_km"] == pytest.approx(row["co2_g_per_km"], rel=REL)
    # an engineering run is not a failed check
    assert not any(c["name"] == "weights_sum_to_one" for c in rec["checks"])


def test_declaration_is_a_declaration(case):
    run_declare(case)
    rec = json.loads(Path(OUT).read_text())
    assert rec["run_type"] == "declaration" and rec["declared_value"] is True and rec["run_type_reasons"] == []
    # fuel consumption in the fuel's own unit: diesel in l/100 km, = g/km / 10 / 0.832 kg/l (seed Table 5)
    assert rec["fuel"] == {"fuel_type": "diesel", "consumption_unit": "l/100km", "consumption_column": "fc_l_per_100km"}
    for r in rec["results"]:
        assert r["fuel_consumption_per_100km"] == pytest.approx(r["fc_g_per_km"] / 10.0 / 0.832, rel=REL)
        assert r["fc_kg_per_100km"] == pytest.approx(r["fc_g_per_km"] / 10.0, rel=REL)
    expected = sum(r["weight"] * r["fc_g_per_km"] / 10.0 / 0.832 for r in rec["results"])
    assert rec["weighted"]["fuel_consumption_per_100km"] == pytest.approx(expected, rel=REL)


def test_raw_whtc_factor_run_is_an_engineering_run(tmp_path, monkeypatch):
    # a declaration uses VECTO-Engine's declared WHTC factors; a run simulated with the raw ones is not one
    monkeypatch.chdir(tmp_path)
    case = build_case(tmp_path, simulation={"whtc_correction_factor": "raw",
                                            "whtc_correction_factor_column": "correction_factor"})
    run_declare(case)
    rec = json.loads(Path(OUT).read_text())
    assert rec["run_type"] == "engineering" and rec["declared_value"] is False
    assert any("raw WHTC correction factors" in r for r in rec["run_type_reasons"])
    assert rec["weighted"]["co2_g_per_km"] is None
    assert rec["whtc"]["factor_applied"] == "raw"
