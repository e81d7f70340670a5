"""Declaration-mode vehicle files: declared data accepted, what the method fixes refused, bad declared data
stopped with file, field and rule; the expansion's runs against rows of the shipped tables (read with csv)."""
from __future__ import annotations

import pytest
import yaml
from decl_refs import JOB_12T, read_json, table_rows, vsum_runs

from pipeline.declaration.expand import expand_declaration, mission_name
from pipeline.errors import InputError
from pipeline.io.readers import read_vehicle_yaml

TRACTOR = {
    "mode": "declaration", "name": "declared 4x2 tractor", "category": "tractor", "axle_configuration": "4x2",
    "tpmlm_kg": 40000, "curb_mass_kg": 8229, "cda_m2": 5.3, "dynamic_wheel_radius_m": 0.492, "sleeper_cab": True,
    "axles": [{"rrc_iso": 0.0055, "fz_iso_n": 33354, "wheel_inertia_kgm2": 23.2},
              {"rrc_iso": 0.0065, "fz_iso_n": 31269, "twin_tyres": True, "wheel_inertia_kgm2": 46.4}],
    "engine": "e325", "gearbox": "amt12",
    "auxiliaries": {"fan": "Crankshaft mounted - Electronically controlled visco clutch",
                    "steering_pump": "Fixed displacement", "electric_system": "Standard technology",
                    "pneumatic_system": "Medium Supply 1-stage + ESS + AMS"},
    "adas": {"engine_stop_start": False, "eco_roll": False},
}


def _write(tmp_path, data, name="v.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return p


def _violations(err):
    return [(v.column, v.rule, v.file) for v in err.violations]


def test_declared_data_is_accepted_and_keeps_its_mode(tmp_path):
    v = read_vehicle_yaml(_write(tmp_path, TRACTOR))
    assert v["mode"] == "declaration" and v["table_version"] == "current"
    assert "missions" not in v and "loadings" not in v and "driver" not in v


def test_engineering_is_the_default_mode(tmp_path):
    v = read_vehicle_yaml("inputs/vehicles/tractor-4x2.yaml")
    assert v["mode"] == "engineering" and v["missions"]


def test_what_the_method_fixes_is_refused_with_file_field_and_rule(tmp_path):
    bad = dict(TRACTOR, missions=[{"name": "lh", "cycle": "long-haul", "mission_profile": "long-haul",
                                   "loadings": ["reference"]}],
               loadings={"reference": 19300}, driver={"stop_start": {"enabled": True}},
               body_trailer_mass_kg=7500, auxiliaries=[{"type": "constant", "power_w": 4500}])
    path = _write(tmp_path, bad)
    with pytest.raises(InputError) as e:
        read_vehicle_yaml(path)
    got = {c: (r, f) for c, r, f in _violations(e.value)}
    assert set(got) == {"missions", "loadings", "driver", "body_trailer_mass_kg", "auxiliaries"}
    assert all(f == str(path) for _, f in got.values())
    assert "segment table" in got["missions"][0] and "Payloads.csv" in got["loadings"][0]
    assert "Truck.vacc" in got["driver"][0] and "VAUX" in got["auxiliaries"][0]
    assert all(r.startswith("not given in declaration mode") for c, (r, _) in got.items() if c != "auxiliaries")


def test_axles_must_match_the_axle_configuration(tmp_path):
    with pytest.raises(InputError) as e:
        read_vehicle_yaml(_write(tmp_path, dict(TRACTOR, axle_configuration="6x2")))
    assert [c for c, _, _ in _violations(e.value)] == ["axles"]


@pytest.mark.parametrize("change, column, words", [
    ({"tpmlm_kg": 7000}, "tpmlm_kg", "segment-table range"),
    ({"axle_configuration": "8x2", "axles": TRACTOR["axles"] * 2}, "axle_configuration", "axle configuration"),
    ({"auxiliaries": dict(TRACTOR["auxiliaries"], fan="Jet engine")}, "auxiliaries.fan", "Fan-Tech.csv"),
    ({"curb_mass_kg": 45000}, "curb_mass_kg", "permissible payload"),
])
def test_bad_declared_data_stops_naming_file_field_rule(tmp_path, change, column, words):
    path = _write(tmp_path, dict(TRACTOR, **change))
    data = read_vehicle_yaml(path)
    with pytest.raises(InputError) as e:
        expand_declaration(data, str(path))
    hits = [v for v in e.value.violations if v.column == column]
    assert hits and hits[0].file == str(path) and words in hits[0].rule, e.value.format()


def _num(text):
    return float(text)


def test_tractor_runs_follow_segment_payload_body_and_vaux_rows(tmp_path):
    plan = expand_declaration(read_vehicle_yaml(_write(tmp_path, TRACTOR)), "v.yaml")
    row = next(r for r in table_rows("current", "SegmentTable.csv") if r["HDV class"] == "5"
               and r["Vehicle Category"] == "Tractor" and r["Axle Conf."] == "4x2")
    units = {r["name"]: r for r in table_rows("current", "Body_Trailers_Weights.csv")}
    fan = {r["Technology"]: r for r in table_rows("current", "VAUX/Fan-Tech.csv")}
    es = {r["Technology"]: r for r in table_rows("current", "VAUX/ES-Tech.csv")}
    alt = next(r for r in table_rows("current", "VAUX/ALT-Tech.csv") if r["Technology"] == "Standard alternator")
    headers = {"long-haul": "Long haul", "regional-delivery": "Regional delivery",
               "long-haul-ems": "Long haul EMS", "regional-delivery-ems": "Regional delivery EMS"}
    assert sorted({r.mission for r in plan.runs}) == sorted(headers)
    for run in plan.runs:
        low, ref = row[headers[run.mission]].split("/")
        assert run.vehicle["loadings"][run.loading_name] == _num(low if run.loading_name == "low" else ref)
        trailers = ["ST1"] if not run.mission.endswith("ems") else ["ST1", "T2"]
        assert run.vehicle["body_trailer_mass_kg"] == sum(_num(units[t]["curb mass"]) for t in trailers)
        base = run.mission.replace("-ems", "").replace("-", " ").capitalize()
        assert run.auxiliaries.fan_w == _num(fan[TRACTOR["auxiliaries"]["fan"]][base])
        assert run.auxiliaries.electric_system_w == pytest.approx(
            _num(es["Standard technology"][base]) / _num(alt[base]))
        assert sum(a["load_share"] for a in run.vehicle["axles"]) == pytest.approx(1.0)
        cell = ("Cross Wind Correction - EMS" if run.mission.endswith("ems") else
                "Cross Wind Correction - Long haul" if run.mission == "long-haul" else "Cross Wind Correction - Other")
        expected = row.get(cell) or row["Cross Wind Correction - Other"]
        assert run.vehicle["cross_wind_configuration"] == expected
    ems = plan.run("long-haul-ems", "reference").vehicle
    delta = [p for p in units["T2"]["delta CdxA for trailer operation in long haul"].split("/")]
    assert ems["cda_m2"] == pytest.approx(TRACTOR["cda_m2"] + _num(delta[1]))


def test_12t_301_expansion_masses_and_aux_equal_vecto_runs():
    veh = read_json(JOB_12T / "12t Delivery Truck.vveh")["Body"]
    declared = {
        "mode": "declaration", "table_version": "vecto-3.0.1", "category": "rigid-truck",
        "axle_configuration": veh["AxleConfig"]["Type"], "tpmlm_kg": veh["MassMax"] * 1000,
        "curb_mass_kg": veh["CurbWeight"], "cda_m2": veh["CdA"], "dynamic_wheel_radius_m": veh["rdyn"] / 1000,
        "axles": [{"rrc_iso": a["RRCISO"], "fz_iso_n": a["FzISO"], "twin_tyres": a["TwinTyres"]}
                  for a in veh["AxleConfig"]["Axles"]],
        "engine": "e", "gearbox": "g",
        "auxiliaries": {"fan": "Belt driven or driven via transm. - Discrete step clutch",
                        "steering_pump": "Variable displacement", "electric_system": [], "hvac": "Default"},
    }
    plan = expand_declaration(declared, "12t.yaml")
    cycles = {"LongHaul.vdri": "long-haul", "RegionalDelivery.vdri": "regional-delivery",
              "UrbanDelivery.vdri": "urban-delivery"}
    for run in vsum_runs(JOB_12T / "12t Delivery Truck.v3.vsum"):
        mission = cycles[run["Cycle [-]"]]
        hits = [r for r in plan.runs if r.mission == mission
                and abs(r.loading.payload_kg - float(run["Loading [kg]"])) <= 0.005]
        assert len(hits) == 1
        v = hits[0].vehicle
        assert v["curb_mass_kg"] + v["body_trailer_mass_kg"] == pytest.approx(float(run["Mass [kg]"]), abs=0.005)
        if run["Status"] != "Success":
            continue
        t_h = float(run["time [s]"]) / 3600.0
        powers = {a["name"]: a["power_w"] for a in v["auxiliaries"]}
        for col, name in (("Eaux_FAN [kWh]", "fan"), ("Eaux_STP [kWh]", "steering-pump"), ("Eaux_AC [kWh]", "hvac"),
                          ("Eaux_ES [kWh]", "electric-system"), ("Eaux_PS [kWh]", "pneumatic-system")):
            assert powers[name] / 1000.0 * t_h == pytest.approx(float(run[col]), rel=1e-3), (mission, col)
    assert mission_name("long_haul_ems") == "long-haul-ems"
