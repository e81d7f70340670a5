"""Reader functions of docs/architecture.md: frames, metadata, violations; YAML readers with JSON Schema."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import yaml

from pipeline.errors import InputError
from pipeline.io import readers
from pipeline.schemas import schema_path

from io_synth import ENGINE_YAML, FULL_LOAD_ROWS, GEARBOX_YAML, VEHICLE_YAML, fuel_map_rows, iso_rows, write_csv


def _violations(fn, *args):
    with pytest.raises(InputError) as exc:
        fn(*args)
    return exc.value.violations


def _by_rule(violations):
    return {v.rule: v for v in violations}


# ------------------------------------------------------------------------------ tables


def test_fuel_map_reads_in_file_order(files):
    df, meta = readers.read_fuel_map(files.fuel_map(shuffle=True))
    assert list(df.columns) == ["engine_speed_rpm", "torque_nm", "fuel_g_per_h"]
    assert df.values.tolist() == [[float(v) for v in r] for r in fuel_map_rows(shuffle=True)]
    assert isinstance(df.index, pd.RangeIndex) and meta["source_format"] == "csv" and meta["n_rows"] == 90


def test_fuel_map_violations_all_reported(files, tmp_path):
    rows = fuel_map_rows()
    rows[3][2] = -1.5         # row 4: negative fuel
    rows[7][0] = 6000         # row 8: above the engine speed bound
    rows[9] = list(rows[8])   # rows 9, 10: duplicate point
    p = write_csv(tmp_path / "fm.csv", "engine_speed_rpm,torque_nm,fuel_g_per_h", rows[:79])  # 79 < 80 points
    got = _by_rule(_violations(readers.read_fuel_map, p))
    assert got["fuel_g_per_h >= 0"].rows == (4,) and got["fuel_g_per_h >= 0"].value == "-1.5"
    assert got["engine_speed_rpm <= 5000"].rows == (8,)
    assert got["unique (engine_speed_rpm, torque_nm)"].rows == (9, 10)
    assert got["fuel map has >= 80 measured points"].value == "79 row(s)"


def test_canonical_header_case_and_units_tolerated_extra_column_refused(tmp_path):
    rows = fuel_map_rows()
    p = write_csv(tmp_path / "fm.csv", "Engine_Speed_RPM, torque_nm [Nm],fuel_g_per_h", rows)
    df, _ = readers.read_fuel_map(p)
    assert list(df.columns) == ["engine_speed_rpm", "torque_nm", "fuel_g_per_h"]
    p = write_csv(tmp_path / "fm2.csv", "engine_speed_rpm,torque_nm,fuel_g_per_h,lambda", [r + [1.4] for r in rows])
    (v,) = _violations(readers.read_fuel_map, p)
    assert v.column == "lambda" and "unexpected column" in v.rule


def test_full_load(files, tmp_path):
    df, meta = readers.read_full_load(files.full_load())
    assert df.values.tolist() == [[float(x) for x in r] for r in FULL_LOAD_ROWS] and meta["pt1_given"]
    df, meta = readers.read_full_load(files.full_load(pt1=False))
    assert list(df.columns) == ["engine_speed_rpm", "max_torque_nm", "motoring_torque_nm"] and not meta["pt1_given"]
    rows = [list(r) for r in FULL_LOAD_ROWS]
    rows[4][0] = 1100     # row 5 below row 4's 1200 rpm
    rows[6][2] = 12       # row 7 motoring > 0
    rows[8][1] = -5       # row 9 full load < 0 (still above its motoring torque -296)
    p = write_csv(tmp_path / "fl.csv", "engine_speed_rpm,max_torque_nm,motoring_torque_nm,pt1_s", rows)
    got = _by_rule(_violations(readers.read_full_load, p))
    assert got["engine_speed_rpm strictly increasing (full-load curve)"].rows == (5,)
    assert got["engine_speed_rpm strictly increasing (full-load curve)"].value == "1100 after 1200"
    assert got["motoring_torque_nm <= 0"].rows == (7,)
    assert got["max_torque_nm >= 0"].rows == (9,)
    assert "max_torque_nm > motoring_torque_nm" not in got  # 1722 > 12 and -5 > -296 hold


def test_full_load_max_below_motoring(tmp_path):
    rows = [list(r) for r in FULL_LOAD_ROWS]
    rows[9] = [2200, 0, 10, 0.11]  # 0 > 10 is false
    p = write_csv(tmp_path / "fl.csv", "engine_speed_rpm,max_torque_nm,motoring_torque_nm,pt1_s", rows)
    got = _by_rule(_violations(readers.read_full_load, p))
    assert got["max_torque_nm > motoring_torque_nm"].rows == (10,)
    assert got["motoring_torque_nm <= 0"].rows == (10,)


@pytest.mark.parametrize("start", [0, 1])
def test_whtc_trace_both_time_bases(files, start):
    df, _ = readers.read_whtc_trace(files.whtc(start=start))
    assert len(df) == 1801 - start and df["time_s"].iloc[-1] == 1800.0


@pytest.mark.parametrize(
    "times, rule, rows, value",
    [
        (list(range(2, 1801)), "WHTC trace starts at time_s = 0 or 1", (1,), "starts at 2 s"),
        (list(range(1, 1790)), "WHTC trace ends at time_s = 1800 (1800 s cycle)", (1789,), "ends at 1789 s"),
        (list(range(1, 500)) + list(range(501, 1801)), "time_s step = 1 s (1 Hz WHTC trace)", (500,), "step 2 s"),
        ([t / 2 for t in range(0, 3601)], "time_s step = 1 s (1 Hz WHTC trace)", tuple(range(2, 3602)), "step 0.5 s"),
    ],
)
def test_whtc_trace_time_rules(tmp_path, times, rule, rows, value):
    p = write_csv(tmp_path / "w.csv", "time_s,engine_speed_rpm,torque_nm", [[t, 800, 100] for t in times])
    got = _by_rule(_violations(readers.read_whtc_trace, p))
    assert got[rule].rows == rows and got[rule].value == value and got[rule].column == "time_s"


def test_whtc_measured(files, tmp_path):
    df, _ = readers.read_whtc_measured(files.whtc_measured(energy=False))
    assert df["subcycle"].tolist() == ["motorway", "urban", "rural"]  # 'Motorway' read case-insensitively
    p = write_csv(tmp_path / "m.csv", "subcycle,fuel_g", [["urban", 10], ["urban", 12], ["highway", 5], ["rural", 0]])
    got = _by_rule(_violations(readers.read_whtc_measured, p))
    assert got["unique subcycle"].rows == (1, 2)
    assert got["subcycle is one of urban, rural, motorway"].rows == (3,)
    assert got["fuel_g > 0"].rows == (4,)
    assert "sub-cycles are exactly urban, rural, motorway (one row each)" in got


def test_iso8854_efficiency_rule(files, tmp_path):
    df, _ = readers.read_iso8854_points(files.iso())
    assert len(df) == 9
    rows = [list(r) for r in iso_rows()]
    # row 2: 1800 rpm, 80 A, 28 V: P_el = 2240 W; T = 11.0 N·m -> P_mech = 11·2π·1800/60 = 2073.5 W -> η = 1.080
    rows[1][3] = 11.0
    # row 9: exactly η = 1: T = U·I/ω = 28·120/(2π·6000/60) = 5.3476 N·m (rounded -> η slightly above 1)
    rows[8][3] = 5.3476
    p = write_csv(tmp_path / "iso.csv", "alternator_speed_rpm,current_a,voltage_v,input_torque_nm", rows)
    (v,) = _violations(readers.read_iso8854_points, p)
    assert v.rows == (2, 9) and v.column == "input_torque_nm"
    assert v.value.startswith("efficiency 1.080")


def test_lambda_rules(files, tmp_path):
    df, _ = readers.read_burner_bench(files.burner())
    assert list(df.columns) == ["exhaust_volume_flow_m3_per_s", "exhaust_temperature_c", "lambda", "electrical_power_kw"]
    df, _ = readers.read_exhaust_map(files.exhaust())
    assert len(df) == 9
    p = write_csv(tmp_path / "b.csv", "exhaust_volume_flow_m3_per_s,exhaust_temperature_c,lambda,electrical_power_kw",
                  [[0.1, 300, 3, 0.5], [0.2, 300, 0.98, 1.0]])
    (v,) = _violations(readers.read_burner_bench, p)
    assert (v.rows, v.column, v.rule, v.value) == ((2,), "lambda", "lambda >= 1", "0.98")


def test_loss_tests_csv(files, tmp_path):
    df, meta = readers.read_loss_tests(files.loss_tests())
    assert df["gear"].dtype == np.int64 and meta["gears"] == [0, 1, 2, 3]
    p = write_csv(tmp_path / "lt.csv", "gear,input_speed_rpm,input_torque_nm,torque_loss_nm",
                  [[1, 0, 0, 1], [1, 0, 100, 2], [1.5, 0, 200, 3], [2, 0, 0, -1]])
    got = _by_rule(_violations(readers.read_loss_tests, p))
    assert got["gear is a whole number"].rows == (3,)
    assert got["torque_loss_nm >= 0"].rows == (4,)
    # gear 1 has 2 points, gear 2 one; row 3 (gear 1.5) counts as a gear of its own
    assert got["loss map has >= 3 points per gear (VECTO .vtlm minimum)"].rows == (1, 2, 3, 4)
    assert not any("has type" in r for r in got)  # the non-integer cell is reported once, as such


def test_loss_tests_same_gear_in_two_files(files, tmp_path):
    csv_path = files.loss_tests(gears=(0, 1))
    (files.root / "gear_1.vtlm").write_text("Input Speed [rpm],Input Torque [Nm],Torque Loss [Nm]\n"
                                            "0,-500,15\n0,0,5\n1000,0,7\n")
    vs = _violations(readers.read_loss_tests, files.root)
    assert {v.file for v in vs} == {str(csv_path), str(files.root / "gear_1.vtlm")}
    vtlm = [v for v in vs if v.file.endswith("gear_1.vtlm")][0]
    assert vtlm.rows == (1, 2, 3) and "across all loss-test files" in vtlm.rule


def test_empty_loss_folder(tmp_path):
    (v,) = _violations(readers.read_loss_tests, tmp_path)
    assert "gear_<n>.vtlm" in v.rule and v.value == "none found"


# ------------------------------------------------------------------------------ YAML


def test_engine_yaml_defaults_from_schema(files):
    data = readers.read_engine_yaml(files.yaml("engine.yaml", ENGINE_YAML))
    schema = yaml.safe_load(schema_path("engine.schema.yaml").read_text())
    # defaults are those of the schema file itself
    assert data["cold_hot_balancing_factor"] == schema["properties"]["cold_hot_balancing_factor"]["default"] == 1.0
    assert data["synthetic"] is False and data["idle_speed_rpm"] == 600


def test_engine_yaml_schema_violations_with_key_and_line(files):
    text = ENGINE_YAML.replace("idle_speed_rpm: 600", "idle_speed_rpm: -600").replace(
        "fuel_type: diesel", "fuel_type: petrol\nturbo: true").replace("displacement_l: 12.7\n", "")
    got = {v.column: v for v in _violations(readers.read_engine_yaml, files.yaml("e.yaml", text))}
    assert got["idle_speed_rpm"].rule == "idle_speed_rpm > 0" and got["idle_speed_rpm"].value == "-600 (line 2)"
    assert got["fuel_type"].rule.startswith("fuel_type is one of diesel, gasoline") and "(line 6)" in got["fuel_type"].value
    assert got["turbo"].rule.startswith("known key") and "line 7" in got["turbo"].value
    assert got["displacement_l"].rule == "required key present"


def test_engine_yaml_cross_check(files):
    (v,) = _violations(readers.read_engine_yaml,
                       files.yaml("e.yaml", ENGINE_YAML.replace("rated_speed_rpm: 1800", "rated_speed_rpm: 550")))
    assert v.rule == "rated_speed_rpm > idle_speed_rpm" and "line 4" in v.value


@pytest.mark.parametrize(
    "text, rule, value_part",
    [
        ("a: 1\n  b: 2\n", "valid YAML syntax", "line 2"),
        ("gear_ratios: [3.5, 1.0\naxle_ratio: 2\n", "valid YAML syntax", "line"),
        ("", "file is not empty", "0 bytes"),
        ("# nothing yet\n", "YAML document is a mapping of keys to values", "empty document"),
        ("- 1\n- 2\n", "YAML document is a mapping of keys to values", "a list"),
        ("type: AMT\ntype: MT\n", "keys unique within a mapping", "line 2 repeats the key of line 1"),
    ],
)
def test_yaml_file_problems(files, text, rule, value_part):
    (v,) = _violations(readers.read_gearbox_yaml, files.yaml("g.yaml", text))
    assert v.rule == rule and value_part in v.value


def test_gearbox_yaml(files):
    data = readers.read_gearbox_yaml(files.yaml("g.yaml", GEARBOX_YAML))
    assert data["inertia_kgm2"] == 0.0 and data["gear_ratios"] == [6.0, 3.5, 1.0]
    text = GEARBOX_YAML.replace("[6.0, 3.5, 1.0]", "[6.0, 1.0, 3.5]") + "max_input_torque_nm: [null, 2500]\n"
    got = _by_rule(_violations(readers.read_gearbox_yaml, files.yaml("g2.yaml", text)))
    dec = got["gear_ratios strictly decreasing (gear 1 has the highest ratio)"]
    assert dec.column == "gear_ratios[2]" and dec.value == "gear 3: 3.5 after gear 2: 1 (line 3)"
    assert "2 entries for 3 gears" in got["max_input_torque_nm has one entry per gear (null = no limit)"].value


def test_vehicle_yaml_defaults(files):
    v = readers.read_vehicle_yaml(files.yaml("v.yaml", VEHICLE_YAML))
    schema = yaml.safe_load(schema_path("vehicle.schema.yaml").read_text())
    shift = schema["properties"]["shift"]["properties"]
    assert v["shift"]["torque_reserve"] == shift["torque_reserve"]["default"] == 0.2
    assert v["driver"]["look_ahead_coasting"]["enabled"] is True
    assert v["driver"]["overspeed"]["mode"] == "overspeed"
    assert v["simulation"]["time_step_s"] == 0.5 and v["auxiliaries"] == []
    assert v["cross_wind_correction"] == "vecto-speed-dependent"  # the current declaration coefficients
    assert [a["twin_tyres"] for a in v["axles"]] == [False, True, False]
    assert "retarder" not in v  # has required keys: never invented
    assert "traction_interruption_s" not in v["shift"]  # no default in the schema (depends on gearbox type)


def test_vehicle_yaml_cross_checks(files):
    text = (VEHICLE_YAML.replace("load_share: 0.5", "load_share: 0.45")
            .replace("loadings: [reference, empty]", "loadings: [reference, full]")
            + "  - name: long-haul\n    cycle: Long-Haul\n    mission_profile: long-haul\n    loadings: [empty]\n")
    got = _by_rule(_violations(readers.read_vehicle_yaml, files.yaml("v.yaml", text)))
    share = got["axle load_share values sum to 1 (±0.001)"]
    assert share.column == "axles[*].load_share" and share.value.startswith("sum 0.95 = 0.2 + 0.3 + 0.45")
    ld = got["mission loadings are defined in the vehicle's loadings"]
    assert ld.column == "missions[0].loadings[1]" and "'full'" in ld.value
    assert got["mission names unique"].column == "missions[1].name"


def test_vehicle_yaml_share_within_tolerance(files):
    text = VEHICLE_YAML.replace("load_share: 0.5", "load_share: 0.5009")  # sum 1.0009, inside ±1e-3
    assert readers.read_vehicle_yaml(files.yaml("v.yaml", text))["axles"][2]["load_share"] == 0.5009


def test_vehicle_yaml_nested_key_path(files):
    text = VEHICLE_YAML.replace("rrc_iso: 0.0062", "rrc_iso: 0.062")
    (v,) = _violations(readers.read_vehicle_yaml, files.yaml("v.yaml", text))
    # second axle's rrc_iso is on line 14 of VEHICLE_YAML
    assert v.column == "axles[1].rrc_iso" and v.rule == "axles[1].rrc_iso <= 0.05" and v.value == "0.062 (line 14)"


def test_vecto_header_in_a_csv_file_gets_one_clear_message(tmp_path):
    p = write_csv(tmp_path / "fuel_map.csv", "engine speed [rpm],torque [Nm],fuel consumption [g/h]", fuel_map_rows())
    (v,) = _violations(readers.read_fuel_map, p)
    assert "rename the file to .vmap" in v.value and v.rule.startswith("canonical column names engine_speed_rpm")
    p = write_csv(tmp_path / "loss_tests.csv", "Input Speed [rpm],Input Torque [Nm],Torque Loss [Nm]", [[0, 0, 1]] * 3)
    (v,) = _violations(readers.read_loss_tests, p)
    assert ".vtlm" in v.rule
