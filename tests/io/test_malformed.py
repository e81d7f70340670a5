"""The malformed-input corpus ``tests/malformed/`` through the CLI (``python -m pipeline ingest`` and stages).

Each case must end with exit code 2, no traceback, a message naming the file, the row(s), the column and
the rule broken (see ``tests/malformed/README.md``), no output file, and an already existing output left
byte-identical.  The cases call the CLI's entry point in this process (:func:`_cli`: the same
``pipeline.cli.main`` that ``python -m pipeline`` runs, its standard streams captured), so the suite pays
Python's and pandas' start-up once; :func:`test_a_case_through_a_real_process` runs cases of both kinds as
real processes and requires the same exit code and messages.
"""
from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import pytest

CORPUS = Path(__file__).resolve().parents[1] / "malformed"
COMP = CORPUS / "companions"


@dataclass(frozen=True)
class Expect:
    """One violation line: ``rows`` as printed (``"row 5"``, ``"rows 45, 46"``), column, rule and value parts."""

    file: str
    rule: str
    rows: str | None = None
    column: str | None = None
    value: str | None = None


@dataclass(frozen=True)
class Case:
    name: str
    kind: str
    inputs: tuple[str, ...]
    expects: tuple[Expect, ...]
    extra: tuple[str, ...] = field(default_factory=tuple)
    n_violations: int | None = None


def E(file, rule, rows=None, column=None, value=None):
    return Expect(file, rule, rows, column, value)


CASES = [
    Case("missing_column", "fuel_map", ("fuel_map_missing_column.csv",),
         (E("fuel_map_missing_column.csv", "required column present", None, "fuel_g_per_h",
            "header: engine_speed_rpm, torque_nm"),)),
    Case("non_numeric", "fuel_map", ("fuel_map_non_numeric.csv",),
         (E("fuel_map_non_numeric.csv", "fuel_g_per_h is a number", "row 12", "fuel_g_per_h", "'12O4.5'"),)),
    Case("nan", "fuel_map", ("fuel_map_nan.csv",),
         (E("fuel_map_nan.csv", "no NaN or empty cell", "row 21", "torque_nm"),)),
    Case("negative_fuel", "fuel_map", ("fuel_map_negative_fuel.csv",),
         (E("fuel_map_negative_fuel.csv", "fuel_g_per_h >= 0", "row 35", "fuel_g_per_h", "-412"),)),
    Case("duplicate_points", "fuel_map", ("fuel_map_duplicate_points.csv",),
         (E("fuel_map_duplicate_points.csv", "unique (engine_speed_rpm, torque_nm)", "rows 45, 46",
            "engine_speed_rpm, torque_nm", "(1400, 750)"),)),
    Case("too_few_points", "fuel_map", ("fuel_map_too_few_points.csv",),
         (E("fuel_map_too_few_points.csv", "fuel map has >= 80 measured points", value="30 row(s)"),)),
    Case("empty_file", "fuel_map", ("fuel_map_empty.csv",),
         (E("fuel_map_empty.csv", "file is not empty", value="0 bytes"),)),
    Case("header_only", "fuel_map", ("fuel_map_header_only.csv",),
         (E("fuel_map_header_only.csv", "data rows after the header line", value="header only"),)),
    Case("cut_mid_row", "fuel_map", ("fuel_map_cut_mid_row.csv",),
         (E("fuel_map_cut_mid_row.csv", "every data row has 3 fields like the header (file cut mid-row?)",
            "row 90", value="2 field(s)"),)),
    Case("semicolon_delimiter", "fuel_map", ("fuel_map_semicolon_delimiter.csv",),
         (E("fuel_map_semicolon_delimiter.csv", "fields separated by ',' (comma)",
            value="fields separated by ';' (semicolon)"),)),
    Case("tab_delimiter", "full_load", ("full_load_tab_delimiter.csv",),
         (E("full_load_tab_delimiter.csv", "fields separated by ',' (comma)", value="fields separated by tab"),)),
    Case("wrong_unit", "fuel_map", ("fuel_map_wrong_unit.vmap",),
         (E("fuel_map_wrong_unit.vmap", "unit of torque_nm is [Nm]", None, "torque [kNm]", "[kNm]"),)),
    Case("full_load_not_increasing", "full_load", ("full_load_speeds_not_increasing.vfld",),
         (E("full_load_speeds_not_increasing.vfld", "engine_speed_rpm strictly increasing", "row 6",
            "engine speed [1/min] (engine_speed_rpm)", "1300 after 1400"),)),
    Case("whtc_not_1hz", "whtc_trace", ("whtc_not_1hz.csv",),
         (E("whtc_not_1hz.csv", "time_s step = 1 s (1 Hz WHTC trace)", "rows 2, 3, 4", "time_s", "step 2 s"),)),
    Case("whtc_not_1800s", "whtc_trace", ("whtc_not_1800s.csv",),
         (E("whtc_not_1800s.csv", "WHTC trace ends at time_s = 1800", "row 1200", "time_s", "ends at 1200 s"),)),
    Case("whtc_measured_missing", "whtc_measured", ("whtc_measured_missing_subcycle.csv",),
         (E("whtc_measured_missing_subcycle.csv", "sub-cycles are exactly urban, rural, motorway", None,
            "subcycle", "present: urban, rural"),)),
    Case("iso_too_few", "iso8854_points", ("iso8854_too_few_points.csv",),
         (E("iso8854_too_few_points.csv", "ISO 8854 test has >= 9 points", value="7 row(s)"),)),
    Case("iso_efficiency", "iso8854_points", ("iso8854_efficiency_above_one.csv",),
         (E("iso8854_efficiency_above_one.csv", "alternator efficiency U·I / (T·2π·n/60) < 1", "row 5",
            "input_torque_nm", "efficiency 1.097"),)),
    Case("burner_lambda", "burner_bench", ("burner_bench_lambda_below_one.csv",),
         (E("burner_bench_lambda_below_one.csv", "lambda >= 1", "row 8", "lambda", "0.9"),)),
    Case("exhaust_lambda", "exhaust_map", ("exhaust_map_lambda_below_one.csv",),
         (E("exhaust_map_lambda_below_one.csv", "lambda >= 1", "row 9", "lambda", "0.95"),)),
    Case("negative_loss", "loss_tests", ("loss_tests_negative_loss.csv",),
         (E("loss_tests_negative_loss.csv", "torque_loss_nm >= 0", "row 15", "torque_loss_nm", "-3.5"),)),
    Case("cycle_not_increasing", "cycle", ("cycle_distance_not_increasing.vdri",),
         (E("cycle_distance_not_increasing.vdri", "distance_m strictly increasing", "row 4", "<s> (distance_m)",
            "240 after 250"),)),
    Case("yaml_syntax", "full_load", ("companions/full_load.csv",),
         (E("engine_yaml_syntax_error.yaml", "valid YAML syntax", value="line 5"),),
         extra=("--engine-yaml", "engine_yaml_syntax_error.yaml")),
    Case("yaml_schema", "loss_tests", ("companions/loss_tests.csv",),
         (E("gearbox_yaml_schema_violation.yaml", "gear_ratios[1] > 0", None, "gear_ratios[1]", "-1.0 (line 3)"),
          E("gearbox_yaml_schema_violation.yaml", "axle_ratio is of type number", None, "axle_ratio", "line 4"),
          E("gearbox_yaml_schema_violation.yaml", "known key (allowed:", None, "clutch", "unknown key (line 6)")),
         extra=("--gearbox-yaml", "gearbox_yaml_schema_violation.yaml"), n_violations=3),
    Case("yaml_ratios", "loss_tests", ("companions/loss_tests.csv",),
         (E("gearbox_yaml_ratios_not_decreasing.yaml", "gear_ratios strictly decreasing", None, "gear_ratios[1]",
            "gear 2: 3.5 after gear 1: 1"),),
         extra=("--gearbox-yaml", "gearbox_yaml_ratios_not_decreasing.yaml")),
    Case("several_violations", "fuel_map", ("fuel_map_several_violations.csv",),
         (E("fuel_map_several_violations.csv", "only the columns engine_speed_rpm, torque_nm, fuel_g_per_h "
            "(unexpected column)", None, "operator", "operator"),
          E("fuel_map_several_violations.csv", "fuel_g_per_h >= 0", "row 6", "fuel_g_per_h", "-50"),
          E("fuel_map_several_violations.csv", "no NaN or empty cell", "row 13", "torque_nm"),
          E("fuel_map_several_violations.csv", "engine_speed_rpm is a number", "row 31", "engine_speed_rpm", "'1.4k'"),
          E("fuel_map_several_violations.csv", "unique (engine_speed_rpm, torque_nm)", "rows 61, 62")),
         n_violations=5),
]

OLD_BYTES = b"older artifact, must survive a failed run\n"


def _cli(argv: list[str]) -> subprocess.CompletedProcess:
    """``python -m pipeline ARGV`` in this process: its exit code and captured stdout and stderr.

    An exception escaping the entry point (a would-be traceback) propagates and fails the test."""
    from pipeline import cli

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rc = cli.main([str(a) for a in argv])
    return subprocess.CompletedProcess(argv, rc, out.getvalue(), err.getvalue())


def _process(argv: list[str]) -> subprocess.CompletedProcess:
    """``python -m pipeline ARGV`` as a real process."""
    return subprocess.run([sys.executable, "-m", "pipeline", *map(str, argv)], capture_output=True, text=True,
                          env={**os.environ, "PYTHONWARNINGS": "ignore"})


def _cmd(case: Case, out: Path) -> list[str]:
    cmd = [sys.executable, "-m", "pipeline", "ingest", "--kind", case.kind]
    for i in case.inputs:
        cmd += ["--input", str(CORPUS / i)]
    extra = list(case.extra)
    for k in range(1, len(extra), 2):
        extra[k] = str(CORPUS / extra[k])
    return cmd + extra + ["--output", str(out)]


#: Cases also run against a pre-existing output, one per stage where a failure can arise (whole file,
#: header mapping, cell parsing, column rule, cross-row rule, YAML syntax, YAML schema, many at once).
#: Every case is not run twice only to keep the suite fast: the refusal happens before any write, on the
#: same code path for all cases.
KEEP_CASES = ("empty_file", "missing_column", "non_numeric", "negative_fuel", "whtc_not_1hz", "yaml_syntax",
              "yaml_schema", "several_violations")


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Run every case (fresh output path) and the KEEP_CASES again over a pre-existing output, concurrently."""
    root = tmp_path_factory.mktemp("malformed")
    jobs = []
    for case in CASES:
        fresh = root / case.name / "fresh" / "out.parquet"
        fresh.parent.mkdir(parents=True)
        jobs.append((case.name, "fresh", fresh))
        if case.name in KEEP_CASES:
            old = root / case.name / "old" / "out.parquet"
            old.parent.mkdir(parents=True)
            old.write_bytes(OLD_BYTES)
            jobs.append((case.name, "old", old))
    by_name = {c.name: c for c in CASES}
    return {(name, variant): (_cli(_cmd(by_name[name], out)[3:]), out) for name, variant, out in jobs}


def test_corpus_is_complete():
    files = {p.name for p in CORPUS.iterdir() if p.is_file() and p.name != "README.md"}
    used = {Path(i).name for c in CASES for i in c.inputs if not i.startswith("companions/")}
    used |= {Path(c.extra[1]).name for c in CASES if c.extra}
    used |= {c.file for c in STAGE_CASES}
    assert files == used  # every corpus file is exercised, and only corpus files
    assert len(files) >= 15
    readme = (CORPUS / "README.md").read_text()
    assert all(f"`{f}`" in readme for f in files)  # each case documented in the README table


def _line_ok(line: str, e: Expect) -> bool:
    if str(CORPUS / e.file) not in line or f"rule broken: {e.rule}" not in line:
        return False
    if e.rows and f", {e.rows}" not in line:
        return False
    if e.column and f"column '{e.column}'" not in line:
        return False
    return not (e.value and e.value not in line.split("(found:", 1)[-1])


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.name)
def test_case_via_cli(results, case):
    proc, out = results[(case.name, "fresh")]
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("  - ")]
    for e in case.expects:
        assert any(_line_ok(ln, e) for ln in lines), f"{e} not in:\n{proc.stderr}"
    if case.n_violations is not None:
        assert len(lines) == case.n_violations and f"{case.n_violations} input violation(s)" in proc.stderr
    else:
        assert len(lines) == len(case.expects), proc.stderr
    assert not out.exists()
    assert list(out.parent.iterdir()) == []  # no temporary file left behind either


@pytest.mark.parametrize("case", [c for c in CASES if c.name in KEEP_CASES], ids=lambda c: c.name)
def test_case_keeps_existing_output(results, case):
    proc, out = results[(case.name, "old")]
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert out.read_bytes() == OLD_BYTES
    assert [p.name for p in out.parent.iterdir()] == ["out.parquet"]


def test_companions_are_valid(tmp_path):
    """The companion files only carry the YAML cases: they pass on their own."""
    for args in (["--kind", "full_load", "--input", str(COMP / "full_load.csv"), "--engine-yaml", str(COMP / "engine.yaml")],
                 ["--kind", "loss_tests", "--input", str(COMP / "loss_tests.csv"), "--gearbox-yaml", str(COMP / "gearbox.yaml")]):
        from pipeline import cli
        assert cli.main(["ingest", *args, "--output", str(tmp_path / "ok.parquet")]) == 0


# ------------------------------------------------------------------------------------------------------------
# Implausible values: files that pass their own ingest (or fail it, see CASES) but are physically wrong once
# combined with the rest of the example engine or vehicle.  Each runs the stage that can tell (fit-fuel-map,
# whtc-correction, simulate) on the bundled example's artifacts; the message must name the RAW corpus file,
# its data rows and column, and the stage must write nothing.
EXAMPLE = Path(__file__).resolve().parents[2] / "inputs"


#: Implausible values caught by the ingest itself (the rule needs only the file).
CASES += [
    Case("fuel_falls_with_torque", "fuel_map", ("fuel_map_fuel_falls_with_torque.csv",),
         (E("fuel_map_fuel_falls_with_torque.csv",
            "fuel_g_per_h does not fall with rising torque_nm at constant engine_speed_rpm",
            "rows 116, 117, 118, 119, 120, 121, 122, 123, 124, 125 (+1 more)", "fuel_g_per_h",
            "60100 g/h at 216.5 N·m after 63583.1 g/h at 108.2 N·m (1400 rpm)"),)),
    Case("fuel_falls_unsorted_file", "fuel_map", ("fuel_map_unsorted_one_fall.csv",),
         (E("fuel_map_unsorted_one_fall.csv",
            "fuel_g_per_h does not fall with rising torque_nm at constant engine_speed_rpm", "row 208",
            "fuel_g_per_h", "45511 g/h at 2415 N·m after 46011 g/h at 2300 N·m (1000 rpm)"),)),
    Case("loss_above_input_torque", "loss_tests", ("loss_tests_loss_above_input_torque.csv",),
         (E("loss_tests_loss_above_input_torque.csv", "torque_loss_nm < |input_torque_nm| where |input_torque_nm| "
            ">= 100 N·m", "rows 4, 5", "torque_loss_nm", "loss 1200 N·m at input torque 1000 N·m (gear 0, 0 rpm)"),)),
    Case("vtlm_loss_above_input_torque", "loss_tests", ("gear_1.vtlm",),
         (E("gear_1.vtlm", "torque_loss_nm < |input_torque_nm|", "row 4",
            "Torque Loss [Nm] (torque_loss_nm)", "loss 1500 N·m at input torque 1000 N·m (gear 1, 0 rpm)"),)),
    Case("cycle_grade_above_limit", "cycle", ("cycle_grade_above_limit.vdri",),
         (E("cycle_grade_above_limit.vdri", "gradient_percent <= 40", "row 3", "<grad> (gradient_percent)", "45"),)),
    Case("cycle_grade_below_limit", "cycle", ("cycle_time_grade_below_limit.csv",),
         (E("cycle_time_grade_below_limit.csv", "gradient_percent >= -40", "rows 2, 4", "gradient_percent",
            "-41.5, -50"),)),
]


@dataclass(frozen=True)
class StageCase:
    name: str
    stage: str               # fit-fuel-map | whtc-correction | simulate | simulate-alternator (file = alternator.yaml)
    file: str                # corpus file
    kind: str | None         # ingest kind of the corpus file (None: used as is, e.g. a vehicle yaml)
    expects: tuple[Expect, ...]
    extra: tuple[str, ...] = field(default_factory=tuple)


STAGE_CASES = [
    StageCase("efficiency_above_limit", "fit-fuel-map", "fuel_map_efficiency_above_limit.csv", "fuel_map",
              (E("fuel_map_efficiency_above_limit.csv", "brake efficiency P / (fuel x LHV) <= 0.6 (BSFC >= 141 "
                 "g/kWh for diesel", "rows 4, 5, 6", "fuel_g_per_h"),)),
    StageCase("fuel_in_kg_per_h", "fit-fuel-map", "fuel_map_in_kg_per_h.csv", "fuel_map",
              (E("fuel_map_in_kg_per_h.csv", "brake efficiency P / (fuel x LHV) <= 0.6", "rows 3, 4, 5",
                 "fuel_g_per_h", "0.6588 g/kWh (efficiency 129)"),)),
    StageCase("efficiency_below_band", "fit-fuel-map", "fuel_map_efficiency_below_band.csv", "fuel_map",
              (E("fuel_map_efficiency_below_band.csv", "brake efficiency >= 0.1 (BSFC <= 849 g/kWh for diesel) "
                 "where torque_nm >= 0.25 x the peak full-load torque", None, "fuel_g_per_h"),)),
    StageCase("whtc_torque_above_full_load", "whtc-correction", "whtc_torque_above_full_load.csv", "whtc_trace",
              (E("whtc_torque_above_full_load.csv", "torque_nm <= full-load torque of", "rows 1501, 1502, 1503",
                 "torque_nm", "3500 N·m at"),)),
    StageCase("whtc_factors_out_of_band", "whtc-correction", "whtc_measured_factors_out_of_band.csv",
              "whtc_measured",
              (E("whtc_measured_factors_out_of_band.csv", "WHTC correction factor measured fuel_g / fuel "
                 "interpolated from", "rows 1, 2", "fuel_g", "motorway 1.7"),)),
    StageCase("whtc_factors_narrow_band", "whtc-correction", "whtc_measured_factors_out_of_band.csv",
              "whtc_measured",
              (E("whtc_measured_factors_out_of_band.csv", "WHTC correction factor measured fuel_g / fuel "
                 "interpolated from", "row 1", "fuel_g", "motorway 1.7"),),
              extra=("--correction-factor-band", "0.3", "1.5")),
    StageCase("loading_above_max_mass", "simulate", "vehicle_loading_above_max_mass.yaml", None,
              (E("vehicle_loading_above_max_mass.yaml", "curb_mass_kg + body_trailer_mass_kg + loading <= "
                 "max_total_mass_kg (40000 kg)", None, "loadings.full", "8229 + 7500 + 44271 = 60000 kg"),
               E("vehicle_loading_above_max_mass.yaml", "curb_mass_kg + body_trailer_mass_kg + loading <= "
                 "max_total_mass_kg (40000 kg)", None, "loadings.overload", "= 40001 kg"))),
    StageCase("whr_teg_mechanical", "simulate", "vehicle_whr_teg_mechanical.yaml", None,
              (E("vehicle_whr_teg_mechanical.yaml", "a thermoelectric generator (kind teg) delivers into the "
                 "electrical system", None, "whr.delivery", "kind teg, delivery mechanical (line 53)"),)),
    StageCase("whr_electrical_without_electrical_system", "simulate",
              "vehicle_whr_electrical_without_electrical_system.yaml", None,
              (E("vehicle_whr_electrical_without_electrical_system.yaml", "a WHR unit delivering electrical power "
                 "feeds an electrical-system component", None, "whr.delivery",
                 "kind orc, delivery electrical, no electrical-system component (line 50)"),)),
    StageCase("whr_schema_violation", "simulate", "vehicle_whr_schema_violation.yaml", None,
              (E("vehicle_whr_schema_violation.yaml", "whr.kind is one of orc, teg, turbo-compound", None,
                 "whr.kind", '"stirling" (line 52)'),
               E("vehicle_whr_schema_violation.yaml", "whr.delivery_efficiency <= 1", None,
                 "whr.delivery_efficiency", "1.2 (line 53)"),
               E("vehicle_whr_schema_violation.yaml", "whr.exhaust_line.heating_time_constant_s >= 0", None,
                 "whr.exhaust_line.heating_time_constant_s", "-5 (line 55)"),
               E("vehicle_whr_schema_violation.yaml", "whr.exhaust_line.cooling_time_constant_s is of type number",
                 None, "whr.exhaust_line.cooling_time_constant_s", '"20 min" (line 56)'))),
    # electrical-system component: consumer list, battery (vehicle.yaml), alternator capacity (alternator.yaml)
    StageCase("consumer_usage_above_one", "simulate", "vehicle_consumer_usage_above_one.yaml", None,
              (E("vehicle_consumer_usage_above_one.yaml", "components[0].consumers[1].usage <= 1", None,
                 "components[0].consumers[1].usage", "1.5 (line 105)"),)),
    StageCase("consumer_missing_power", "simulate", "vehicle_consumer_missing_power.yaml", None,
              (E("vehicle_consumer_missing_power.yaml", "required key present", None,
                 "components[0].consumers[0].power_w", "missing in components[0].consumers[0] (line 103)"),)),
    StageCase("battery_soc_window_inverted", "simulate", "vehicle_battery_soc_window_inverted.yaml", None,
              (E("vehicle_battery_soc_window_inverted.yaml", "battery SOC window soc_min < soc_max with soc_min <= "
                 "soc_initial <= soc_max", None, "components[0].battery.soc_initial",
                 "soc_min 0.9, soc_initial 0.75, soc_max 0.6"),)),
    StageCase("battery_capacity_zero", "simulate", "vehicle_battery_capacity_zero.yaml", None,
              (E("vehicle_battery_capacity_zero.yaml", "components[0].battery.capacity_ah > 0", None,
                 "components[0].battery.capacity_ah", "0 (line 105)"),)),
    StageCase("alternator_count_zero", "simulate", "vehicle_alternator_count_zero.yaml", None,
              (E("vehicle_alternator_count_zero.yaml", "components[0].alternator.count >= 1", None,
                 "components[0].alternator.count", "0 (line 103)"),)),
    StageCase("alternator_count_not_integer", "simulate", "vehicle_alternator_count_not_integer.yaml", None,
              (E("vehicle_alternator_count_not_integer.yaml", "components[0].alternator.count is of type integer",
                 None, "components[0].alternator.count", "2.5 (line 105)"),)),
    StageCase("alternator_clutch_not_boolean", "simulate", "vehicle_alternator_clutch_not_boolean.yaml", None,
              (E("vehicle_alternator_clutch_not_boolean.yaml", "components[0].alternator.clutch is of type boolean",
                 None, "components[0].alternator.clutch", '"yes" (line 103)'),)),
    StageCase("alternator_clutch_misplaced", "simulate", "vehicle_alternator_clutch_misplaced.yaml", None,
              (E("vehicle_alternator_clutch_misplaced.yaml", "known key", None, "components[0].alternator_clutch",
                 "unknown key (line 103)"),)),
    StageCase("alternator_max_current_not_increasing", "simulate-alternator",
              "alternator_max_current_speeds_not_increasing.yaml", None,
              (E("alternator_max_current_speeds_not_increasing.yaml", "max_current: alternator speeds strictly "
                 "increasing, max_current_a > 0", None, "max_current[2]", "speed 2500 rpm after 3000 rpm"),)),
    StageCase("alternator_max_current_negative", "simulate-alternator", "alternator_max_current_negative.yaml",
              None,
              (E("alternator_max_current_negative.yaml", "max_current[1][1] >= 0", None, "max_current[1][1]",
                 "-90.0"),
               E("alternator_max_current_negative.yaml", "max_current: alternator speeds strictly increasing, "
                 "max_current_a > 0", None, "max_current[1]", "current -90 A"))),
]


@pytest.fixture(scope="module")
def example_lab(tmp_path_factory):
    from pipeline.sim.lab_artifacts import build_lab_artifacts

    if not (EXAMPLE / "vehicles" / "tractor-4x2.yaml").is_file():
        pytest.skip("bundled example data not present")
    out = tmp_path_factory.mktemp("example-lab")
    return out, build_lab_artifacts(EXAMPLE, out)


def _stage_cmd(case: StageCase, lab: dict, art: Path | None, out: Path) -> list[str]:
    eng = lab["fuel_map"].parent if hasattr(lab["fuel_map"], "parent") else Path(lab["fuel_map"]).parent
    eng = Path(eng)
    if case.stage == "fit-fuel-map":
        return ["fit-fuel-map", "--points", str(art), "--full-load", str(eng / "full_load.parquet"),
                "--out", str(out / "fuel_map.parquet"), "--grid-out", str(out / "grid.parquet")]
    if case.stage == "whtc-correction":
        trace = art if case.kind == "whtc_trace" else eng / "whtc_trace.parquet"
        measured = art if case.kind == "whtc_measured" else eng / "whtc_measured.parquet"
        return ["whtc-correction", "--trace", str(trace), "--measured", str(measured), "--fuel-map",
                str(eng / "fuel_map.parquet"), "--full-load", str(eng / "full_load.parquet"), "--out",
                str(out / "whtc_correction.parquet"), "--by-mission-out", str(out / "by_mission.parquet"),
                *case.extra]
    cycles = [f"--cycle={k}={v}" for k, v in sorted(lab["cycles"].items())]
    vehicle = lab["vehicle"] if case.stage == "simulate-alternator" else CORPUS / case.file
    cmd = ["simulate", "--vehicle", str(vehicle), "--fuel-map", str(lab["fuel_map"]), "--full-load",
           str(lab["full_load"]), "--loss-map", str(lab["loss_map"]), "--whtc-by-mission",
           str(lab["whtc_by_mission"]), *cycles, "--summary-out", str(out / "summary.parquet"), "--modal-dir",
           str(out / "modal")]
    if lab.get("alternator_map"):
        alt_yaml = CORPUS / case.file if case.stage == "simulate-alternator" else lab["alternator_yaml"]
        cmd += ["--alternator-map", str(lab["alternator_map"]), "--alternator-yaml", str(alt_yaml)]
    return cmd


@pytest.mark.parametrize("case", STAGE_CASES, ids=lambda c: c.name)
def test_implausible_case_via_cli(example_lab, tmp_path, case):
    root, lab = example_lab
    art = None
    if case.kind is not None:  # the corpus file passes its own ingest: the defect needs the other inputs
        art = tmp_path / "ingested.parquet"
        ing = _cli(["ingest", "--kind", case.kind, "--input", CORPUS / case.file, "--output", art])
        assert ing.returncode == 0, ing.stderr
    out = tmp_path / "out"
    out.mkdir()
    proc = _cli(_stage_cmd(case, lab, art, out))
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("  - ")]
    for e in case.expects:
        assert any(_line_ok(ln, e) for ln in lines), f"{e} not in:\n{proc.stderr}"
    assert len(lines) == len(case.expects), proc.stderr
    assert [p for p in out.rglob("*") if p.is_file()] == []  # nothing written, not even a partial file


@pytest.mark.parametrize("kind", ["ingest", "stage"])
def test_a_case_through_a_real_process(kind, results, example_lab, tmp_path):
    """A real ``python -m pipeline`` process gives the exit code and violation lines of the in-process call."""
    if kind == "ingest":
        case = next(c for c in CASES if c.name == "several_violations")
        proc = _process(_cmd(case, tmp_path / "out.parquet")[3:])
        want, _ = results[(case.name, "fresh")]
        assert not (tmp_path / "out.parquet").exists()
    else:
        case = next(c for c in STAGE_CASES if c.stage == "simulate" and c.kind is None)
        root, lab = example_lab
        (tmp_path / "a").mkdir()
        (tmp_path / "b").mkdir()
        proc = _process(_stage_cmd(case, lab, None, tmp_path / "a"))
        want = _cli(_stage_cmd(case, lab, None, tmp_path / "b"))
        assert [p for p in tmp_path.rglob("*") if p.is_file()] == []
    assert proc.returncode == want.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""
    violations = [ln for ln in proc.stderr.splitlines() if ln.startswith("  - ")]
    assert violations and violations == [ln for ln in want.stderr.splitlines() if ln.startswith("  - ")]
