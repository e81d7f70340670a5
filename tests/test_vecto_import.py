"""Tests of ``python -m pipeline import-vecto`` on the generic VECTO engineering jobs.

Expected values come from outside the importer: the VECTO JSON/CSV files read here with ``json``/``csv``,
the reference MANIFEST's list of missing files, the VECTO user manual's units (rdyn [mm], Displacement
[ccm], torque reserve [%], wheel inertia per wheel) and hand calculations.
"""
from __future__ import annotations

import csv
import json
import math
import shutil
from pathlib import Path

import jsonschema
import pytest
import yaml

from pipeline import cli
from pipeline.errors import InputError
from pipeline.vecto_import import (constant_efficiency_torque_loss, guess_mission_profile,
                                   import_vecto_job, rated_point, sanitize_id)
from vecto_jobs import ENG, STAND_INS, assemble_reference_job

REL = 1e-12          # values copied or converted by a power of ten: exact up to float rounding
ENG_DIR = ENG        # "Generic Vehicles/Engineering Mode"


# --------------------------------------------------------------------------------------------------
# helpers (independent of the importer)


def body(path: Path) -> dict:
    return json.loads(Path(path).read_text(encoding="utf-8-sig"))["Body"]


def csv_rows(path: Path) -> list[list[float]]:
    """Numeric rows of a VECTO-CSV file, read with the csv module (header skipped)."""
    with open(path, newline="", encoding="utf-8") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    return [[float(c) for c in r] for r in rows[1:]]


def schema(repo_root: Path, name: str) -> dict:
    return yaml.safe_load((repo_root / "schemas" / name).read_text())


def validate(repo_root: Path, name: str, doc: dict) -> None:
    jsonschema.Draft202012Validator(schema(repo_root, name)).validate(doc)


def load_yaml(path: Path) -> dict:
    return yaml.safe_load(Path(path).read_text())


def missing_names(err: InputError) -> set[str]:
    """File names reported as missing (the quoted reference in each 'must exist' violation)."""
    out = set()
    for v in err.violations:
        if v.rule.startswith("referenced file must exist"):
            out.add(v.rule.split("'")[1])
    return out


# --------------------------------------------------------------------------------------------------
# small pure functions


def test_sanitize_id_replaces_spaces_underscores_dots():
    # rule of the brief: spaces/underscores/dots -> '-', ids match ^[A-Za-z0-9-]+$
    assert sanitize_id("Engine_325kW_12.7l") == "Engine-325kW-12-7l"
    assert sanitize_id("12t Delivery Truck") == "12t-Delivery-Truck"
    assert sanitize_id("__a..b__") == "a-b"


@pytest.mark.parametrize("name, profile", [
    ("Long_Haul.vdri", "long-haul"), ("LongHaul1", "long-haul"), ("Regional_Delivery.vdri", "regional-delivery"),
    ("UrbanDelivery.vdri", "urban-delivery"), ("Coach", "coach"), ("test_track.vdri", None),
])
def test_guess_mission_profile(name, profile):
    assert guess_mission_profile(name) == profile


def test_rated_point_hand_calculation():
    # T(n) = 1500 - 0.5 n on [1000, 3000] rpm: P = T·n·2π/60 is maximal at dP/dn = 0 -> n = 1500 rpm,
    # T = 750 N·m, P = 750 · 1500 · 2π/60 W = 117.809724... kW (hand calculation)
    p_kw, n = rated_point([1000.0, 3000.0], [1000.0, 0.0])
    assert n == pytest.approx(1500.0, rel=1e-9)
    assert p_kw == pytest.approx(750 * 1500 * 2 * math.pi / 60 / 1000, rel=1e-9)
    # flat torque: the maximum is at the last point, 1000 N·m · 2000 rpm · 2π/60 = 209.44 kW
    p_kw, n = rated_point([1000.0, 2000.0], [1000.0, 1000.0])
    assert (p_kw, n) == (pytest.approx(1000 * 2000 * 2 * math.pi / 60 / 1000, rel=1e-12), 2000.0)


def test_constant_efficiency_loss_definition():
    # VECTO manual (Transmission Losses): T_out = (T_in - T_loss)·r with T_loss >= 0 on the input side;
    # constant efficiency eta: T_loss = (1 - eta)·|T_in|, so 98 % at ±1000 N·m loses 20 N·m
    assert constant_efficiency_torque_loss(0.98, 1000.0) == pytest.approx(20.0, rel=1e-12)
    assert constant_efficiency_torque_loss(0.98, -1000.0) == pytest.approx(20.0, rel=1e-12)
    with pytest.raises(ValueError):
        constant_efficiency_torque_loss(1.2, 10.0)


# --------------------------------------------------------------------------------------------------
# missing files of the reference jobs (MANIFEST.md "Referenced files that could not be found")


def test_class5_missing_files_named_all_at_once(vecto_ref, tmp_path):
    job = vecto_ref / ENG_DIR / "Class5_Tractor_4x2" / "Class5_Tractor_ENG.vecto"
    out = tmp_path / "inputs"
    with pytest.raises(InputError) as exc:
        import_vecto_job(job, out)
    # MANIFEST: Gear_1..Gear_12 (Gear_7 only elsewhere), the engineering 325kW.vmap, the axle map and
    # Default.vrlm (found elsewhere only), Truck.vacc, and the Long_Haul/Regional_Delivery cycles
    expected = ({f"Gear_{n}.vtlm" for n in range(1, 13)}
                | {"325kW.vmap", "Axle_4x2_Tractor.vtlm", "Default.vrlm", "Truck.vacc", "Long_Haul.vdri",
                   "Regional_Delivery.vdri"})
    assert missing_names(exc.value) == expected
    text = exc.value.format()
    # names the job file, the referencing file and key, and the missing path
    assert "Class5_Tractor_ENG.vecto" in text
    gear2 = next(v for v in exc.value.violations if "'Gear_2.vtlm'" in v.rule)
    assert Path(gear2.file).name == "AMT_12.vgbx" and gear2.column == "Gears[2].LossMap"
    assert str(job.parent / "Gear_2.vtlm") in gear2.rule
    vrlm = next(v for v in exc.value.violations if "'Default.vrlm'" in v.rule)
    assert Path(vrlm.file).name == "Class5_Tractor.vveh" and vrlm.column == "Retarder.File"
    assert not out.exists()  # nothing written


def test_class2_missing_files_named_and_windows_aux_path_ignored(vecto_ref, tmp_path):
    job = vecto_ref / ENG_DIR / "Class2_RigidTruck_4x2" / "Class2_RigidTruck_ENG.vecto"
    with pytest.raises(InputError) as exc:
        import_vecto_job(job, tmp_path / "inputs")
    # MANIFEST: Gear_1..Gear_4 not found (Gear_5/6 only in other vehicles), 175kW.vfld/.vmap only in the
    # Declaration Mode folder, Axle_4x2.vtlm likewise, Truck.vacc, Regional/Urban_Delivery.vdri
    expected = ({f"Gear_{n}.vtlm" for n in range(1, 7)}
                | {"175kW.vfld", "175kW.vmap", "Axle_4x2.vtlm", "Truck.vacc", "Regional_Delivery.vdri",
                   "Urban_Delivery.vdri"})
    assert missing_names(exc.value) == expected
    # the absolute Windows AdvancedAuxiliaryFilePath of a Classic-auxiliary job is not a missing file
    assert "QUAM" not in exc.value.format()


def test_cli_reports_missing_files_with_exit_code_2(vecto_ref, tmp_path, capsys):
    job = vecto_ref / ENG_DIR / "Class5_Tractor_4x2" / "Class5_Tractor_ENG.vecto"
    rc = cli.main(["import-vecto", str(job), "--to", str(tmp_path / "x")])
    assert rc == 2
    err = capsys.readouterr().err
    assert "Gear_12.vtlm" in err and "--substitute" in err and "Traceback" not in err


# --------------------------------------------------------------------------------------------------
# complete jobs with stand-ins


@pytest.fixture(scope="module")
def class5(vecto_ref, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("class5")
    job = assemble_reference_job(vecto_ref, "Class5_Tractor_4x2", tmp / "src")
    report = import_vecto_job(job, tmp / "inputs")
    return job, tmp / "inputs", report


def test_class5_tree_and_byte_identical_copies(class5, vecto_ref):
    job, out, report = class5
    _, stand_ins = STAND_INS["Class5_Tractor_4x2"]
    eng = out / "engines" / "Engine-325kW-12-7l"
    gbx = out / "gearboxes" / "AMT-12"
    assert (out / "vehicles" / "Class5_Tractor_ENG.yaml").exists() is False  # ids are sanitised
    assert (out / "vehicles" / "Class5-Tractor-ENG.yaml").is_file()
    # maps are copied byte-identical (IO readers map the VECTO headers)
    assert (eng / "full_load.vfld").read_bytes() == (job.parent / "325kW.vfld").read_bytes()
    assert (eng / "fuel_map.vmap").read_bytes() == (vecto_ref / stand_ins["325kW.vmap"]).read_bytes()
    assert (gbx / "axle.vtlm").read_bytes() == (vecto_ref / stand_ins["Axle_4x2_Tractor.vtlm"]).read_bytes()
    for n in range(1, 13):
        assert (gbx / f"gear_{n}.vtlm").read_bytes() == (vecto_ref / stand_ins[f"Gear_{n}.vtlm"]).read_bytes()
    assert (out / "cycles" / "Long-Haul.vdri").read_bytes() == \
        (vecto_ref / stand_ins["Long_Haul.vdri"]).read_bytes()
    assert sorted(p.name for p in (out / "cycles").iterdir()) == ["Long-Haul.vdri", "Regional-Delivery.vdri"]
    # the import log lists source -> target of every file
    log = json.loads((out / "import_log.json").read_text())["imports"]["Class5-Tractor-ENG"]
    targets = {f["target"] for f in log["files"]}
    for p in out.rglob("*"):
        if p.is_file() and p.name not in ("IMPORT.md", "import_log.json"):
            assert str(p.relative_to(out)) in targets
    assert (out / "IMPORT.md").read_text().count("gear_12.vtlm") >= 1


def test_class5_yaml_validate_and_equal_source(class5, repo_root):
    job, out, _ = class5
    veh = load_yaml(out / "vehicles" / "Class5-Tractor-ENG.yaml")
    eng = load_yaml(out / "engines" / "Engine-325kW-12-7l" / "engine.yaml")
    gbx = load_yaml(out / "gearboxes" / "AMT-12" / "gearbox.yaml")
    validate(repo_root, "vehicle.schema.yaml", veh)
    validate(repo_root, "engine.schema.yaml", eng)
    validate(repo_root, "gearbox.schema.yaml", gbx)

    j = body(job)
    v = body(job.parent / j["VehicleFile"])
    e = body(job.parent / j["EngineFile"])
    g = body(job.parent / j["GearboxFile"])
    # vehicle (VECTO manual, Vehicle Editor: masses [kg], CdA [m²], rdyn [mm])
    assert veh["category"] == "tractor"
    assert veh["curb_mass_kg"] == v["CurbWeight"] == 8229.0
    assert veh["body_trailer_mass_kg"] == v["CurbWeightExtra"]
    assert veh["loadings"] == {"reference": v["Loading"]}
    assert veh["cda_m2"] == v["CdA"]
    assert veh["cross_wind_correction"] == "vecto-speed-dependent"  # CdCorrMode CdofVdecl
    assert veh["dynamic_wheel_radius_m"] == pytest.approx(0.492, rel=REL)  # rdyn 492 mm
    assert len(veh["axles"]) == len(v["AxleConfig"]["Axles"])
    for ours, theirs in zip(veh["axles"], v["AxleConfig"]["Axles"]):
        assert ours["rrc_iso"] == theirs["RRCISO"]
        assert ours["fz_iso_n"] == theirs["FzISO"]
        assert ours["load_share"] == theirs["AxleWeightShare"]
        assert ours["twin_tyres"] == theirs["TwinTyres"]
        # VECTO: wheel inertia per wheel; ours: all wheels of the axle (2, or 4 with twin tyres)
        wheels = 4 if theirs["TwinTyres"] else 2
        assert ours["wheel_inertia_kgm2"] == pytest.approx(theirs["Inertia"] * wheels, rel=REL)
    assert sum(a["load_share"] for a in veh["axles"]) == pytest.approx(1.0, abs=1e-9)
    # retarder: secondary with the .vrlm table
    assert veh["retarder"]["type"] == "secondary"
    assert veh["retarder"]["ratio"] == v["Retarder"]["Ratio"]
    assert veh["retarder"]["loss_table"] == csv_rows(job.parent / "Default.vrlm")
    # shift parameters from the .vgbx; torque reserves are percent in VECTO (Gearbox Editor "[%]")
    sh = veh["shift"]
    assert sh["traction_interruption_s"] == g["TracInt"] == 1.0
    assert sh["torque_reserve"] == pytest.approx(g["TqReserve"] / 100, rel=REL)
    assert sh["start_torque_reserve"] == pytest.approx(g["StartTqReserve"] / 100, rel=REL)
    assert sh["skip_gears"] is g["SkipGears"] and sh["early_upshift"] is g["EaryShiftUp"]
    assert sh["start_speed_m_per_s"] == g["StartSpeed"] and sh["start_acceleration_m_per_s2"] == g["StartAcc"]
    assert sh["downshift_after_upshift_delay_s"] == g["DownshiftAferUpshiftDelay"]
    assert sh["upshift_after_downshift_delay_s"] == g["UpshiftAfterDownshiftDelay"]
    assert sh["upshift_min_acceleration_m_per_s2"] == g["UpshiftMinAcceleration"]
    assert "start_gear_model" not in sh          # a current job: the start-gear rule at every launch
    if "min_shift_time_s" in schema(repo_root, "vehicle.schema.yaml")["properties"]["shift"]["properties"]:
        assert sh["min_shift_time_s"] == g["ShiftTime"]
    else:  # schema key requested from the lead: until then the value is reported as not carried over
        assert "min_shift_time_s" not in sh
        assert "ShiftTime = 2.0 s" in (out / "IMPORT.md").read_text()
    # auxiliaries: Padd [W] -> one constant auxiliary
    assert veh["auxiliaries"] == [{"type": "constant", "name": veh["auxiliaries"][0]["name"], "power_w": 5000.0}]
    # driver: .vacc table, LAC, overspeed, stop/start
    d = veh["driver"]
    assert d["acceleration_limits"] == csv_rows(job.parent / "Truck.vacc")
    assert d["look_ahead_coasting"] == {"enabled": True, "preview_distance_factor": j["LAC"]["PreviewDistanceFactor"],
                                        "df_offset": j["LAC"]["DF_offset"], "df_scaling": j["LAC"]["DF_scaling"]}
    assert d["overspeed"] == {"mode": "off", "min_speed_kmh": 50.0, "allowed_overspeed_kmh": 5.0,
                              "underspeed_kmh": 5.0}
    assert d["stop_start"] == {"enabled": False, "max_speed_kmh": 5.0, "min_time_s": 5.0, "delay_s": 5.0}
    # missions: one per cycle, name = cycle id, profile from the cycle name, loading reference
    assert veh["missions"] == [
        {"name": "Long-Haul", "cycle": "Long-Haul", "mission_profile": "long-haul", "loadings": ["reference"]},
        {"name": "Regional-Delivery", "cycle": "Regional-Delivery", "mission_profile": "regional-delivery",
         "loadings": ["reference"]},
    ]
    assert veh["engine"] == "Engine-325kW-12-7l" and veh["gearbox"] == "AMT-12"
    # engine (VECTO: Displacement [ccm], IdlingSpeed [rpm], Inertia [kg m²])
    assert eng["idle_speed_rpm"] == e["IdlingSpeed"]
    assert eng["displacement_l"] == pytest.approx(float(e["Displacement"]) / 1000, rel=REL)
    assert eng["inertia_kgm2"] == e["Inertia"]
    assert eng["whtc_engineering_factor"] == e["WHTC-Engineering"]
    assert eng["fuel_type"] == "diesel"
    # the rated power derived from the full-load curve matches the engine's name "325kW" (to 0.5 %)
    assert eng["rated_power_kw"] == pytest.approx(325.0, rel=5e-3)
    # gearbox: Gears[0] is the axle
    assert gbx["type"] == "AMT"  # GearboxType 1
    assert gbx["axle_ratio"] == g["Gears"][0]["Ratio"] == 2.64
    assert gbx["gear_ratios"] == [gr["Ratio"] for gr in g["Gears"][1:]]
    assert gbx["inertia_kgm2"] == g["Inertia"]


def test_class2_via_search_dirs_and_substitutes(vecto_ref, tmp_path, repo_root, capsys):
    """The pristine reference job completed with --search-dir and --substitute (nothing copied)."""
    job = vecto_ref / ENG_DIR / "Class2_RigidTruck_4x2" / "Class2_RigidTruck_ENG.vecto"
    out = tmp_path / "inputs"
    _, stand_ins = STAND_INS["Class2_RigidTruck_4x2"]
    decl = vecto_ref / "Generic Vehicles/Declaration Mode/Class2_RigidTruck_4x2"
    subst = []   # stand-ins for the files that no search folder holds
    for ref, src in stand_ins.items():
        if not ref.startswith(("175kW", "Axle_4x2", "Truck.vacc")):
            subst += ["--substitute", f"{ref}={vecto_ref / src}"]
    argv = ["import-vecto", str(job), "--to", str(out), "--search-dir", str(decl),
            "--search-dir", str(vecto_ref / "Declaration" / "VACC"), *subst]
    assert cli.main(argv) == 0, capsys.readouterr().err
    veh = load_yaml(out / "vehicles" / "Class2-RigidTruck-ENG.yaml")
    eng = load_yaml(out / "engines" / "Engine-175kW-6-8l" / "engine.yaml")
    gbx = load_yaml(out / "gearboxes" / "MT-6" / "gearbox.yaml")
    for name, doc in (("vehicle.schema.yaml", veh), ("engine.schema.yaml", eng), ("gearbox.schema.yaml", gbx)):
        validate(repo_root, name, doc)
    v = body(job.parent / "Class2_RigidTruck.vveh")
    g = body(job.parent / "MT_6.vgbx")
    assert veh["category"] == "rigid-truck"
    assert veh["dynamic_wheel_radius_m"] == pytest.approx(0.421, rel=REL)  # rdyn 421 mm
    assert veh["auxiliaries"][0]["power_w"] == 3540.0                        # Padd 3540 W
    assert [a["load_share"] for a in veh["axles"]] == [a["AxleWeightShare"] for a in v["AxleConfig"]["Axles"]]
    assert veh["retarder"] == {"type": "none"}
    assert veh["shift"]["torque_reserve"] == pytest.approx(0.20, rel=REL)    # TqReserve 20 %
    assert "skip_gears" not in veh["shift"]   # absent in MT_6.vgbx: the schema default applies
    assert gbx["type"] == "MT" and gbx["gear_ratios"] == [6.7, 3.8, 2.29, 1.48, 1.0, 0.73]
    assert gbx["axle_ratio"] == g["Gears"][0]["Ratio"] == 4.18
    assert eng["rated_power_kw"] == pytest.approx(175.0, rel=5e-3)            # "175kW" engine
    assert eng["whtc_engineering_factor"] == 1.0  # no WHTC-Engineering key: no correction (noted)
    assert [m["mission_profile"] for m in veh["missions"]] == ["regional-delivery", "urban-delivery"]
    # files found through the search folders are byte-identical to them
    assert (out / "engines/Engine-175kW-6-8l/full_load.vfld").read_bytes() == (decl / "175kW.vfld").read_bytes()
    assert (out / "gearboxes/MT-6/axle.vtlm").read_bytes() == (decl / "Axle_4x2.vtlm").read_bytes()
    log = json.loads((out / "import_log.json").read_text())["imports"]["Class2-RigidTruck-ENG"]
    vias = {s["referenced_as"]: s["via"] for s in log["substitutions"]}
    assert vias["175kW.vfld"].startswith("--search-dir") and vias["Gear_1.vtlm"] == "--substitute"
    md = (out / "IMPORT.md").read_text()
    assert "AdvancedAuxiliaryFilePath" in md and "Classic" in md    # ignored with a note


def test_cityBus_at_not_supported(vecto_ref, tmp_path):
    job = vecto_ref / ENG_DIR / "CityBus_AT" / "CityBus_AT_Ser.vecto"
    with pytest.raises(InputError) as exc:
        import_vecto_job(job, tmp_path / "inputs", search_dirs=[
            vecto_ref / "Generic Vehicles/Declaration Mode/Class2_RigidTruck_4x2",
            vecto_ref / "VectoCore/VectoCore/Resources/Declaration/MissionCycles"])
    unsupported = {v.column for v in exc.value.violations if v.rule.startswith("not supported yet")}
    assert {"GearboxType", "TorqueConverter.Enabled"} <= unsupported
    assert "torque converter" in exc.value.format()
    assert not (tmp_path / "inputs").exists()


# --------------------------------------------------------------------------------------------------
# mapping rules on modified copies of the Class 2 job


@pytest.fixture()
def class2_job(vecto_ref, tmp_path):
    return assemble_reference_job(vecto_ref, "Class2_RigidTruck_4x2", tmp_path / "src")


def edit(path: Path, fn) -> None:
    data = json.loads(path.read_text(encoding="utf-8-sig"))
    fn(data["Body"])
    path.write_text(json.dumps(data, indent=2))


def test_eco_roll_and_stop_start_carried_over(class2_job, tmp_path, repo_root):
    def change(b):
        b["OverSpeedEcoRoll"].update({"Mode": "EcoRoll", "MinSpeed": 60.0, "OverSpeed": 4.0, "UnderSpeed": 3.0})
        b["StartStop"].update({"Enabled": True, "MaxSpeed": 4.0, "MinTime": 6.0, "Delay": 2.0})
    edit(class2_job, change)
    import_vecto_job(class2_job, tmp_path / "inputs")
    veh = load_yaml(tmp_path / "inputs/vehicles/Class2-RigidTruck-ENG.yaml")
    validate(repo_root, "vehicle.schema.yaml", veh)
    assert veh["driver"]["overspeed"] == {"mode": "eco-roll", "min_speed_kmh": 60.0,
                                          "allowed_overspeed_kmh": 4.0, "underspeed_kmh": 3.0}
    assert veh["driver"]["stop_start"] == {"enabled": True, "max_speed_kmh": 4.0, "min_time_s": 6.0,
                                           "delay_s": 2.0}


def test_constant_efficiency_becomes_loss_tests_csv(class2_job, tmp_path):
    def change(b):
        b["Gears"][3].pop("LossMap")
        b["Gears"][3]["Efficiency"] = "0.97"
    edit(class2_job.parent / "MT_6.vgbx", change)
    import_vecto_job(class2_job, tmp_path / "inputs")
    folder = tmp_path / "inputs/gearboxes/MT-6"
    assert not list(folder.glob("*.vtlm"))
    rows = csv_rows(folder / "loss_tests.csv")  # gear, input_speed_rpm, input_torque_nm, torque_loss_nm
    g3 = [r for r in rows if r[0] == 3]
    assert g3 and any(r[2] == 0 for r in g3) and min(r[2] for r in g3) < 0 < max(r[2] for r in g3)
    for _, _, t, loss in g3:
        # T_loss = (1 - 0.97)·|T_in| (VECTO manual, Transmission Losses with a constant efficiency)
        assert loss == pytest.approx(0.03 * abs(t), rel=1e-9, abs=1e-9)
    # the torque grid covers the engine's full-load torque (956 N·m in 175kW.vfld) at the gear input
    assert max(r[2] for r in g3) >= 956
    # loss-map gears are carried over row by row
    src = csv_rows(class2_job.parent / "Gear_1.vtlm")
    assert sorted(r[1:] for r in rows if r[0] == 1) == sorted(src)
    assert sorted(r[1:] for r in rows if r[0] == 0) == sorted(csv_rows(class2_job.parent / "Axle_4x2.vtlm"))


@pytest.mark.parametrize("where, change, column", [
    ("vveh", lambda b: b["PTO"].update(Type="only the drive shaft of the PTO - multi-disc clutch"), "PTO.Type"),
    ("vveh", lambda b: b["Angledrive"].update(Type="SeparateAngledrive", Ratio=1.2), "Angledrive.Type"),
    ("vecto", lambda b: b.update(Aux=[{"ID": "ALT", "Type": "Alternator", "Path": "alt.vaux"}]), "Aux[0]"),
    ("vecto", lambda b: b.update(AuxiliaryAssembly="BusAuxiliaries"), "AuxiliaryAssembly"),
    ("vecto", lambda b: b["LAC"].update(DF_targetSpeedLookup="df.csv"), "LAC.DF_targetSpeedLookup"),
    ("vgbx", lambda b: b["TorqueConverter"].update(Enabled=True), "TorqueConverter.Enabled"),
    ("vgbx", lambda b: b.update(GearboxType="ATSerial"), "GearboxType"),
])
def test_unsupported_settings_fail_naming_the_key(class2_job, tmp_path, where, change, column):
    target = {"vveh": class2_job.parent / "Class2_RigidTruck.vveh", "vecto": class2_job,
              "vgbx": class2_job.parent / "MT_6.vgbx"}[where]
    edit(target, change)
    with pytest.raises(InputError) as exc:
        import_vecto_job(class2_job, tmp_path / "inputs")
    cols = {v.column for v in exc.value.violations if v.rule.startswith("not supported yet")}
    assert column in cols
    assert not (tmp_path / "inputs").exists()


def test_windows_paths_case_and_absolute(class2_job, tmp_path, vecto_ref):
    src = class2_job.parent
    (src / "veh").mkdir()
    shutil.move(src / "Class2_RigidTruck.vveh", src / "veh" / "Class2_RigidTruck.vveh")
    vacc = src / "Truck.vacc"
    shutil.move(vacc, tmp_path / "Truck.vacc")

    def change(b):
        b["VehicleFile"] = "VEH\\class2_rigidtruck.VVEH"   # backslash and another spelling of the case
        b["VACC"] = "C:\\VECTO\\Declaration\\Truck.vacc"     # absolute Windows path
    edit(class2_job, change)
    with pytest.raises(InputError) as exc:
        import_vecto_job(class2_job, tmp_path / "inputs")
    assert missing_names(exc.value) == {"C:\\VECTO\\Declaration\\Truck.vacc"}
    assert "absolute Windows path" in exc.value.format()
    report = import_vecto_job(class2_job, tmp_path / "inputs", search_dirs=[tmp_path])
    assert report.vehicle_id == "Class2-RigidTruck-ENG"
    veh = load_yaml(tmp_path / "inputs/vehicles/Class2-RigidTruck-ENG.yaml")
    assert veh["dynamic_wheel_radius_m"] == pytest.approx(0.421, rel=REL)


def test_unknown_cycle_name_needs_mission_profile(class2_job, tmp_path):
    shutil.copyfile(class2_job.parent / "Urban_Delivery.vdri", class2_job.parent / "test_track.vdri")
    edit(class2_job, lambda b: b.update(Cycles=["test_track.vdri"]))
    with pytest.raises(InputError) as exc:
        import_vecto_job(class2_job, tmp_path / "inputs")
    assert "--mission-profile test-track=" in exc.value.format()
    import_vecto_job(class2_job, tmp_path / "inputs", mission_profiles={"test-track": "urban-delivery"})
    veh = load_yaml(tmp_path / "inputs/vehicles/Class2-RigidTruck-ENG.yaml")
    assert veh["missions"] == [{"name": "test-track", "cycle": "test-track", "mission_profile": "urban-delivery",
                                "loadings": ["reference"]}]


def test_reimport_is_idempotent_and_conflicts_are_refused(class2_job, tmp_path):
    out = tmp_path / "inputs"
    first = import_vecto_job(class2_job, out)
    again = import_vecto_job(class2_job, out)
    assert again.written == [] and sorted(again.unchanged) == sorted(first.written)
    edited = out / "engines/Engine-175kW-6-8l/engine.yaml"
    edited.write_text(edited.read_text() + "# edited\n")
    with pytest.raises(InputError) as exc:
        import_vecto_job(class2_job, out)
    assert "existing file differs" in exc.value.format()
    import_vecto_job(class2_job, out, overwrite=True)
    assert "# edited" not in edited.read_text()
    (out / "gearboxes/MT-6/loss_tests.csv").write_text("gear,input_speed_rpm,input_torque_nm,torque_loss_nm\n")
    with pytest.raises(InputError) as exc:
        import_vecto_job(class2_job, out, overwrite=True)
    assert "loss_tests.csv" in exc.value.format()


def test_whtc_sub_cycle_factors_without_engineering_factor(class2_job, tmp_path):
    edit(class2_job.parent / "Engine_175kW_6.8l.veng",
         lambda b: b.update({"WHTC-Urban": 1.03, "WHTC-Rural": 1.01, "WHTC-Motorway": 1.0}))
    import_vecto_job(class2_job, tmp_path / "inputs")
    eng = load_yaml(tmp_path / "inputs/engines/Engine-175kW-6-8l/engine.yaml")
    assert eng["whtc_correction_factors"] == {"urban": 1.03, "rural": 1.01, "motorway": 1.0}
    assert "whtc_engineering_factor" not in eng


def test_declaration_job_becomes_a_declaration_vehicle(vecto_ref, tmp_path):
    # the generic Class 5 declaration job misses its gear loss maps and retarder map (MANIFEST.md): the
    # engineering job's stand-ins complete it; everything declared comes from the job's own files
    from vecto_jobs import STAND_INS

    from pipeline.declaration.expand import expand_declaration
    from pipeline.io.readers import read_vehicle_yaml

    folder = vecto_ref / "Generic Vehicles/Declaration Mode/Class5_Tractor_4x2"
    subs = {k: vecto_ref / v for k, v in STAND_INS["Class5_Tractor_4x2"][1].items()
            if k.startswith(("Gear_", "Axle_")) or k == "Default.vrlm"}
    import_vecto_job(folder / "Class5_Tractor_DECL.vecto", tmp_path / "inputs", substitutes=subs)
    path = tmp_path / "inputs/vehicles/Class5-Tractor-DECL.yaml"
    # the job gives rdyn 0 (current VECTO derives it from the tyre dimension): the file is refused for it alone
    with pytest.raises(InputError) as exc:
        read_vehicle_yaml(path)
    assert [v.column for v in exc.value.violations] == ["dynamic_wheel_radius_m"]
    veh = load_yaml(path)
    src = json.loads((folder / "Class5_Tractor.vveh").read_text(encoding="utf-8-sig"))["Body"]
    job = json.loads((folder / "Class5_Tractor_DECL.vecto").read_text(encoding="utf-8-sig"))["Body"]
    assert veh["mode"] == "declaration" and veh["table_version"] == "current"   # FileVersion 3 job
    assert veh["tpmlm_kg"] == src["MassMax"] * 1000 and veh["curb_mass_kg"] == src["CurbWeight"]
    assert veh["axle_configuration"] == src["AxleConfig"]["Type"] and veh["cda_m2"] == src["CdA"]
    assert [a["rrc_iso"] for a in veh["axles"]] == [a["RRCISO"] for a in src["AxleConfig"]["Axles"]]
    techs = {a["Type"]: a["Technology"][0] for a in job["Aux"]}
    assert veh["auxiliaries"]["fan"] == techs["Fan"]
    assert veh["auxiliaries"]["steering_pump"] == techs["Steering pump"]
    assert "missions" not in veh and "loadings" not in veh
    # the job's steering pump is spelt as older VECTO tables did: the expansion names it and the valid ones
    with pytest.raises(InputError) as exc:
        expand_declaration(dict(veh, dynamic_wheel_radius_m=0.492), str(path))
    hit = [v for v in exc.value.violations if v.column == "auxiliaries.steering_pump"]
    assert hit and hit[0].file == str(path) and "Fixed displacement elec. controlled" in hit[0].rule


def test_301_declaration_job_gets_the_301_tables(tmp_path):
    job = (Path(__file__).parent / "data/vecto/vecto-3.0.1-12t/Documentation/ReleaseNotes/Vecto_3.0.1.312/src"
           / "12t Delivery Truck/12t Delivery Truck.vecto")
    import_vecto_job(job, tmp_path / "inputs")
    veh = load_yaml(tmp_path / "inputs/vehicles/12t-Delivery-Truck.yaml")
    assert veh["mode"] == "declaration" and veh["table_version"] == "vecto-3.0.1"
    assert veh["auxiliaries"]["electric_system"] == []      # Custom Technology List without entries


def test_imported_files_pass_the_io_readers(class5):
    """Integration with the IO team's readers (docs/architecture.md): every imported file reads cleanly."""
    readers = pytest.importorskip("pipeline.io.readers")
    _, out, _ = class5
    veh = readers.read_vehicle_yaml(out / "vehicles/Class5-Tractor-ENG.yaml")
    eng = readers.read_engine_yaml(out / "engines/Engine-325kW-12-7l/engine.yaml")
    gbx = readers.read_gearbox_yaml(out / "gearboxes/AMT-12/gearbox.yaml")
    assert veh["engine"] == "Engine-325kW-12-7l" and eng["whtc_engineering_factor"] == 1.0
    assert len(gbx["gear_ratios"]) == 12
    fl, _ = readers.read_full_load(out / "engines/Engine-325kW-12-7l/full_load.vfld")
    fm, _ = readers.read_fuel_map(out / "engines/Engine-325kW-12-7l/fuel_map.vmap")
    lt, _ = readers.read_loss_tests(out / "gearboxes/AMT-12")
    assert len(fl) == 10 and len(fm) > 80            # 325kW.vfld has 10 rows; fuel maps need >= 80 points
    assert sorted(set(lt["gear"])) == list(range(13))  # axle (0) + 12 gears
    for c in ("Long-Haul", "Regional-Delivery"):
        _, meta = readers.read_cycle(out / f"cycles/{c}.vdri")
        assert meta["kind"] == "distance"


# --------------------------------------------------------------------------------------------------
# VECTO 3.0.1 job (tests/data/vecto/vecto-3.0.1-12t): older semantics carried over

REPO_ROOT = Path(__file__).resolve().parents[1]
V301 = REPO_ROOT / "tests/data/vecto/vecto-3.0.1-12t"
V301_JOB_DIR = V301 / "Documentation/ReleaseNotes/Vecto_3.0.1.312/src/12t Delivery Truck"
V301_CYCLE = V301 / "VectoCore/Resources/Declaration/MissionCycles/UrbanDelivery.vdri"


def v301_engineering_job(tmp_path: Path, stem: str = "12t Delivery Truck") -> Path:
    """The VECTO 3.0.1 12 t declaration job as an engineering job: declaration flag off, the generic axle
    shares of the 12 t engineering job (0.4/0.6), its declaration auxiliaries as one constant load (3.9304 kW,
    the constant Paux of its .vmod) and the 3.0.1 UrbanDelivery cycle. Everything else as shipped - including
    LAC.Dec, CdCorrMode CdOfVdecl and the "-" shift polygons."""
    src = tmp_path / "src"
    if not src.exists():
        shutil.copytree(V301_JOB_DIR, src, ignore=shutil.ignore_patterns("Results*", "*.vsum"))
        shutil.copyfile(V301_CYCLE, src / "UrbanDelivery.vdri")
        edit(src / "12t Delivery Truck.vveh",
             lambda b: [a.update(AxleWeightShare=w) for a, w in zip(b["AxleConfig"]["Axles"], (0.4, 0.6))])
    job = src / f"{stem}.vecto"
    data = json.loads((src / "12t Delivery Truck.vecto").read_text(encoding="utf-8-sig"))
    data["Body"].update(SavedInDeclMode=False, Aux=[], Padd=3930.4, Cycles=["UrbanDelivery.vdri"])
    job.write_text(json.dumps(data, indent=2))
    return job


def test_vecto_301_job_dash_shift_polygons_lac_dec_and_cross_wind(tmp_path, repo_root):
    job = v301_engineering_job(tmp_path)
    vgbx = body(job.parent / "12t Delivery Truck.vgbx")
    assert {g.get("ShiftPolygon") for g in vgbx["Gears"][1:]} == {"-"}   # VECTO's "no shift polygon"
    import_vecto_job(job, tmp_path / "inputs")
    veh = load_yaml(tmp_path / "inputs/vehicles/12t-Delivery-Truck.yaml")
    validate(repo_root, "vehicle.schema.yaml", veh)
    # LAC block {"Enabled": true, "Dec": -0.5, "MinSpeed": 50.0}: the older fixed-deceleration model
    assert veh["driver"]["look_ahead_coasting"] == {"enabled": True, "min_speed_kmh": 50.0,
                                                    "model": "fixed-deceleration", "deceleration_m_per_s2": -0.5}
    assert veh["cross_wind_correction"] == "vecto-speed-dependent"        # CdCorrMode CdOfVdecl
    # a VECTO 3.0.x job (header FileVersion 2): VECTO 3.0.1's launch gears
    assert json.loads(job.read_text(encoding="utf-8-sig"))["Header"]["FileVersion"] == 2
    assert veh["shift"]["start_gear_model"] == "vecto-3.0.1"
    gbx = load_yaml(tmp_path / "inputs/gearboxes/12t-Delivery-Truck/gearbox.yaml")
    assert gbx["gear_ratios"] == [g["Ratio"] for g in vgbx["Gears"][1:]]
    # the same job declared with VECTO 3.0.1: its cross-wind coefficients on request
    import_vecto_job(job, tmp_path / "inputs301", cross_wind_coefficients="vecto-3.0.1")
    veh = load_yaml(tmp_path / "inputs301/vehicles/12t-Delivery-Truck.yaml")
    assert veh["cross_wind_correction"] == "vecto-3.0.1-speed-dependent"


def test_decision_factor_parameters_win_over_dec(class2_job, tmp_path):
    edit(class2_job, lambda b: b["LAC"].update(Dec=-0.5))
    report = import_vecto_job(class2_job, tmp_path / "inputs")
    lac = load_yaml(tmp_path / "inputs/vehicles/Class2-RigidTruck-ENG.yaml")["driver"]["look_ahead_coasting"]
    assert "model" not in lac and lac["df_offset"] == 2.5
    assert any("LAC.Dec" in n for n in report.notes)


def test_second_job_sharing_engine_and_gearbox_is_accepted(tmp_path):
    out = tmp_path / "inputs"
    first = import_vecto_job(v301_engineering_job(tmp_path, "12t Delivery Truck"), out)
    second = import_vecto_job(v301_engineering_job(tmp_path, "12t Delivery Truck other"), out)
    assert second.vehicle_id == "12t-Delivery-Truck-other"
    for rel in ("engines/12t-Delivery-Truck/engine.yaml", "gearboxes/12t-Delivery-Truck/gearbox.yaml"):
        assert rel in first.written and rel in second.unchanged
        first_line = (out / rel).read_text().splitlines()[0]
        assert "job" not in first_line and ("12t Delivery Truck.veng" in first_line
                                            or "12t Delivery Truck.vgbx" in first_line)


@pytest.mark.parametrize("mode, suffix, header, rows, expected", [
    # VCDV.md: v_veh [km/h], Cd [-] (factor on CdA); VCDB.md: beta [°], delta CdA [m^2]
    ("CdofVeng", ".vcdv", "v_veh [km/h],Cd [-]", [(0, 1.173), (60, 1.173), (100, 1.07)], "user-speed-dependent"),
    ("CdofBeta", ".vcdb", "beta [°],delta CdA [m^2]", [(0, 0.0), (10, 2.25), (180, -16.15)], "user-beta-dependent"),
])
def test_user_cross_wind_files_carried_over(class2_job, tmp_path, repo_root, mode, suffix, header, rows, expected):
    corr = class2_job.parent / f"corr{suffix}"
    corr.write_text(header + "\n" + "\n".join(f"{a},{b}" for a, b in rows) + "\n", encoding="utf-8")
    edit(class2_job.parent / "Class2_RigidTruck.vveh", lambda b: b.update(CdCorrMode=mode, CdCorrFile=corr.name))
    import_vecto_job(class2_job, tmp_path / "inputs")
    veh = load_yaml(tmp_path / "inputs/vehicles/Class2-RigidTruck-ENG.yaml")
    validate(repo_root, "vehicle.schema.yaml", veh)
    assert veh["cross_wind_correction"] == expected
    assert veh["cross_wind_table"] == [[float(a), float(b)] for a, b in rows]


def test_user_cross_wind_mode_needs_its_file(class2_job, tmp_path):
    edit(class2_job.parent / "Class2_RigidTruck.vveh", lambda b: b.update(CdCorrMode="CdofVeng", CdCorrFile="x.vcdv"))
    with pytest.raises(InputError) as exc:
        import_vecto_job(class2_job, tmp_path / "inputs")
    assert "x.vcdv" in missing_names(exc.value)
    assert not (tmp_path / "inputs").exists()
