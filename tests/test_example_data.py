"""Plausibility and reproducibility of the bundled example data set (``inputs/``).

The components are synthetic; the three mission cycles are VECTO's declaration cycles, checked byte for byte
against the reference copies in ``tests/data/vecto/cycles`` and against the figures of its MANIFEST.md.

Every check reads the committed files (not the generator's internals) and compares them with figures from
outside the generator: the design targets of the example (325 kW at 1800 rpm, 2300 N·m, 12.7 l), the seed's
ranges (WHTC factors, WHR efficiencies and power, λ and exhaust volume flows), the VECTO loss-formula
efficiencies stated for the example, physics (energy and mass conservation, U·I/(T·ω) < 1, ideal gas) and
hand calculations.  The last tests regenerate the set and require byte-identical files.
"""
from __future__ import annotations

import hashlib
import math
import shutil
from pathlib import Path

import jsonschema
import numpy as np
import pandas as pd
import pytest
import yaml
from scipy.interpolate import LinearNDInterpolator
from scipy.spatial import Delaunay

from pipeline import example_data

REPO = Path(__file__).resolve().parents[1]
INPUTS = REPO / "inputs"
ENGINE = INPUTS / "engines" / "e325"

G = 9.81  # m/s², as in METHOD.md
R = 8.314462618  # J/(mol K), CODATA 2018
P_ATM = 101325.0  # Pa


def csv(path: Path) -> pd.DataFrame:
    return pd.read_csv(path, comment="#")


def load_yaml(path: Path) -> dict:
    return yaml.safe_load(path.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def full_load() -> pd.DataFrame:
    return csv(ENGINE / "full_load.csv")


@pytest.fixture(scope="module")
def fuel_map() -> pd.DataFrame:
    return csv(ENGINE / "fuel_map.csv")


def _normalised_delaunay(fm: pd.DataFrame):
    """Delaunay triangulation in normalised (speed, torque) coordinates (seed §3.3.5), own implementation."""
    s_scale, t_scale = fm.engine_speed_rpm.abs().max(), fm.torque_nm.abs().max()
    tri = Delaunay(np.c_[fm.engine_speed_rpm / s_scale, fm.torque_nm / t_scale])
    return tri, s_scale, t_scale


# ----------------------------------------------------------------------------------------------
# labelling, size, schemas


def test_every_file_is_labelled_synthetic():
    files = [p for p in INPUTS.rglob("*") if p.is_file()]
    assert files, "inputs/ is empty: run python -m pipeline make-example --out inputs"
    for p in files:
        text = p.read_text(encoding="utf-8")
        if p.parent == INPUTS / "cycles" and p.stem in MISSION_CYCLES:
            continue  # VECTO's real mission cycles: test_mission_cycles_are_vectos_unmodified
        if p.suffix in (".csv", ".vdri"):
            assert text.splitlines()[0].startswith("# SYNTHETIC"), p
        elif p.suffix == ".yaml":
            assert load_yaml(p).get("synthetic") is True, p
        elif p.name == "README.md":
            assert "SYNTHETIC — not measured data" in text
        else:
            pytest.fail(f"unexpected file in inputs/: {p}")


def test_synthetic_part_is_small():
    # keep the generated (synthetic) files below 2 MB; VECTO's three mission cycles add ~2 MB on top
    total = sum(p.stat().st_size for p in INPUTS.rglob("*")
                if p.is_file() and not (p.parent == INPUTS / "cycles" and p.stem in MISSION_CYCLES))
    assert total < 2 * 1024 * 1024


def test_readme_documents_every_file():
    readme = (INPUTS / "README.md").read_text(encoding="utf-8")
    for p in INPUTS.rglob("*"):
        if p.is_file() and p.name != "README.md":
            assert p.name in readme, f"{p.name} not documented in inputs/README.md"


@pytest.mark.parametrize("pattern, schema", [
    ("engines/*/engine.yaml", "engine.schema.yaml"),
    ("gearboxes/*/gearbox.yaml", "gearbox.schema.yaml"),
    ("vehicles/*.yaml", "vehicle.schema.yaml"),
    ("alternators/*/alternator.yaml", "alternator.schema.yaml"),
    ("whr/*/whr.yaml", "whr.schema.yaml"),
])
def test_yaml_files_match_their_schema(pattern, schema):
    schema_path = REPO / "schemas" / schema
    files = sorted(INPUTS.glob(pattern))
    assert files, pattern
    if not schema_path.exists():
        pytest.skip(f"no schemas/{schema} (yet)")
    validator = jsonschema.Draft202012Validator(load_yaml(schema_path))
    declaration = jsonschema.Draft202012Validator(load_yaml(REPO / "schemas" / "vehicle-declaration.schema.yaml"))
    for f in files:
        data = load_yaml(f)
        # a declaration-mode vehicle file is validated against its own schema
        v = declaration if schema == "vehicle.schema.yaml" and data.get("mode") == "declaration" else validator
        errors = sorted(v.iter_errors(data), key=str)
        assert not errors, f"{f}: {[e.message for e in errors]}"


# ----------------------------------------------------------------------------------------------
# engine


def test_engine_yaml_matches_the_design(full_load):
    eng = load_yaml(ENGINE / "engine.yaml")
    # design targets of the example (a 12.7 l / 325 kW diesel)
    assert eng["displacement_l"] == 12.7 and eng["rated_power_kw"] == 325 and eng["fuel_type"] == "diesel"
    assert eng["idle_speed_rpm"] == full_load.engine_speed_rpm.iloc[0]
    assert 2.0 <= eng["inertia_kgm2"] <= 8.0  # typical 12-13 l engine + flywheel + clutch


def test_full_load_curve_rated_power_and_torque(full_load):
    n, t = full_load.engine_speed_rpm.to_numpy(), full_load.max_torque_nm.to_numpy()
    assert np.all(np.diff(n) > 0) and np.all(t > 0) and np.all(full_load.motoring_torque_nm <= 0)
    nn = np.linspace(n[0], n[-1], 32001)
    power_kw = np.interp(nn, n, t) * nn * math.pi / 30.0 / 1e3  # P = T·ω
    # rated power within 1 % of 325 kW (brief), reached near the 1800 rpm rated speed
    assert power_kw.max() == pytest.approx(325.0, rel=0.01)
    assert 1700.0 <= nn[np.argmax(power_kw)] <= 1850.0
    # hand value: P(1800 rpm) = T·2π·1800/60
    assert t[n == 1800][0] * 1800 * math.pi / 30 / 1e3 == pytest.approx(325.0, rel=0.005)
    # max torque ~2300 N·m over ~1000-1300 rpm
    assert t.max() == pytest.approx(2300.0, rel=0.01)
    plateau = n[t >= 0.99 * t.max()]
    assert plateau.min() <= 1050 and plateau.max() >= 1250


def test_motoring_curve_rises_with_speed(full_load):
    drag = -full_load.motoring_torque_nm.to_numpy()
    assert np.all(np.diff(drag) > 0)
    # FMEP = T_drag·4π/V_d between 1 and 4 bar for a HD diesel (Heywood 1988, Fig. 13-9 range)
    fmep_bar = drag * 4 * math.pi / 12.7e-3 / 1e5
    assert fmep_bar.min() > 1.0 and fmep_bar.max() < 4.0


def test_fuel_map_basic_rules(fuel_map, full_load):
    assert len(fuel_map) >= 80  # seed §4.1.1: ~80 points
    assert not fuel_map.duplicated(["engine_speed_rpm", "torque_nm"]).any()
    assert (fuel_map.fuel_g_per_h >= 0).all()
    # zero fuel at the motoring points
    mot = np.interp(fuel_map.engine_speed_rpm, full_load.engine_speed_rpm, full_load.motoring_torque_nm)
    at_motoring = np.isclose(fuel_map.torque_nm, mot, atol=0.05)
    assert at_motoring.sum() == full_load.shape[0]
    assert (fuel_map.fuel_g_per_h[at_motoring] == 0).all()
    # fuel rises with torque at every speed (more work needs more fuel)
    for _, g in fuel_map.groupby("engine_speed_rpm"):
        assert np.all(np.diff(g.sort_values("torque_nm").fuel_g_per_h.to_numpy()) > 0)


def test_bsfc_minimum_is_plausible(fuel_map):
    pos = fuel_map[fuel_map.torque_nm > 0]
    p_kw = pos.torque_nm * pos.engine_speed_rpm * math.pi / 30 / 1e3
    bsfc = pos.fuel_g_per_h / p_kw
    best = bsfc.idxmin()
    # brief: BSFC minimum 185-215 g/kWh (Euro VI HD diesels ~ 45 % peak efficiency)
    assert 185.0 <= bsfc.min() <= 215.0
    assert 1000 <= pos.engine_speed_rpm[best] <= 1400  # best point near 1100-1300 rpm at high load
    # energy conservation: brake efficiency = 3600/(BSFC·LHV) < 50 % everywhere (LHV 42.7 MJ/kg)
    assert (3600.0 / (bsfc * 42.7)).max() < 0.50


def test_fuel_map_hull_covers_full_load_and_motoring_curves(fuel_map, full_load):
    tri, ss, ts = _normalised_delaunay(fuel_map)
    n = np.linspace(full_load.engine_speed_rpm.iloc[0], full_load.engine_speed_rpm.iloc[-1], 3201)
    for col in ("max_torque_nm", "motoring_torque_nm"):
        t = np.interp(n, full_load.engine_speed_rpm, full_load[col])
        inside = tri.find_simplex(np.c_[n / ss, t / ts]) >= 0
        assert inside.all(), f"{col} outside the map hull at {n[~inside][:5]} rpm"


# ----------------------------------------------------------------------------------------------
# WHTC


@pytest.fixture(scope="module")
def whtc() -> pd.DataFrame:
    return csv(ENGINE / "whtc.csv")


def test_whtc_trace_is_1hz_1800s_inside_the_envelope(whtc, full_load):
    t = whtc.time_s.to_numpy()
    assert t[0] == 0 and t[-1] == 1800 and np.all(np.diff(t) == 1)
    n, tq = whtc.engine_speed_rpm.to_numpy(), whtc.torque_nm.to_numpy()
    fl_n = full_load.engine_speed_rpm
    assert n.min() >= fl_n.iloc[0] and n.max() <= fl_n.iloc[-1]
    tmax = np.interp(n, fl_n, full_load.max_torque_nm)
    tmot = np.interp(n, fl_n, full_load.motoring_torque_nm)
    tol = 1e-6  # N·m; values are written to 0.1 N·m, the motoring ones rounded up
    assert np.all(tq <= tmax + tol) and np.all(tq >= tmot - tol)
    motored = tq <= tmot + 0.1 + tol
    for lo, hi in ((0, 900), (900, 1380), (1380, 1800)):  # WHTC sub-cycles (VECTO Engine_WHTC.md)
        m = (t >= lo) & (t < hi)
        assert motored[m].sum() >= 10, f"no motoring phases in {lo}-{hi} s"
    urban, motorway = (t < 900), (t >= 1380)
    assert (n[urban] <= 600.05).mean() > 0.1  # urban part idles
    assert n[motorway].mean() > n[(t >= 900) & (t < 1380)].mean() > n[urban].mean()
    p_kw = tq * n * math.pi / 30 / 1e3
    assert p_kw[motorway].mean() > 2 * p_kw[urban].mean()


def test_whtc_factors_from_independent_interpolation_are_in_the_seed_range(whtc, fuel_map, full_load):
    """CF = measured / map-interpolated fuel per sub-cycle (seed §4.1.1), own Delaunay interpolation."""
    meas = csv(ENGINE / "whtc_measured.csv").set_index("subcycle")
    assert list(meas.index) == ["urban", "rural", "motorway"]
    tri, ss, ts = _normalised_delaunay(fuel_map)
    interp = LinearNDInterpolator(tri, fuel_map.fuel_g_per_h.to_numpy())
    n, tq, t = whtc.engine_speed_rpm.to_numpy(), whtc.torque_nm.to_numpy(), whtc.time_s.to_numpy()
    tmot = np.interp(n, full_load.engine_speed_rpm, full_load.motoring_torque_nm)
    fc = np.where(tq <= tmot, 0.0, interp(np.c_[n / ss, tq / ts]))
    assert not np.isnan(fc).any()
    # the example's stated transient penalties (brief: urban +4 %, rural +2 %, motorway +1 %)
    penalty = {"urban": 0.04, "rural": 0.02, "motorway": 0.01}
    for sub, lo, hi in (("urban", 0, 900), ("rural", 900, 1380), ("motorway", 1380, 1800)):
        m = (t >= lo) & (t <= hi)
        y = fc[m] / 3600.0
        interpolated_g = float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t[m])))
        cf = meas.loc[sub, "fuel_g"] / interpolated_g
        assert 0.99 <= cf <= 1.05, sub  # seed §4.1.1 footnote 7: WHTC factors 0.99 ... 1.05
        # the map interpolates the steady-state engine to better than 1 % over a sub-cycle
        assert cf == pytest.approx(1.0 + penalty[sub], abs=0.01), sub


def test_whtc_electrical_energy_is_a_consumer_of_a_few_hundred_wh():
    meas = csv(ENGINE / "whtc_measured.csv").set_index("subcycle")
    e = meas.electrical_energy_kwh
    assert (e < 0).all()  # consumed (negative sign convention)
    assert -1.0 < e.sum() < -0.1
    durations_h = pd.Series({"urban": 900, "rural": 480, "motorway": 420}) / 3600.0
    mean_kw = -e / durations_h
    assert ((mean_kw > 0.1) & (mean_kw < 1.5)).all()  # electric water pump: 0.1-1.5 kW


def test_exhaust_map_ranges_and_mass_balance(fuel_map):
    ex = csv(ENGINE / "exhaust_map.csv")
    # seed §4.2.4 / Fig. 13: 0.05-0.8 m³/s, λ ~1.5 at load, ~7 at idle; Fig. 5: 150-500 °C
    assert ex.exhaust_volume_flow_m3_per_s.between(0.05, 0.8).all()
    assert ex.exhaust_temperature_c.between(150.0, 500.0).all()
    assert (ex["lambda"] >= 1.0).all()
    idle = ex[(ex.engine_speed_rpm == 600) & (ex.torque_nm == 0)]
    assert 5.0 <= idle["lambda"].iloc[0] <= 9.0
    fl = csv(ENGINE / "full_load.csv")
    top = ex.merge(fl, on="engine_speed_rpm")
    at_full = top[np.isclose(top.torque_nm, top.max_torque_nm, atol=0.05) & (top.engine_speed_rpm <= 1800)]
    assert len(at_full) == 13 and at_full["lambda"].between(1.2, 1.8).all()  # up to rated speed (governed above)
    # mass balance: ideal-gas molar flow at exhaust state -> exhaust mass -> fuel = m_exh/(1 + λ·AFR_st),
    # with M_exh ~ 28.8 g/mol (air-like) and AFR_st = 14.6 (diesel); must equal the fuel map within 3 %
    j = ex.merge(fuel_map, on=["engine_speed_rpm", "torque_nm"])
    assert len(j) == len(ex)
    ndot = P_ATM * j.exhaust_volume_flow_m3_per_s / (R * (j.exhaust_temperature_c + 273.15))
    m_fuel_g_per_h = ndot * 28.8e-3 / (1.0 + j["lambda"] * 14.6) * 3.6e6
    assert np.allclose(m_fuel_g_per_h, j.fuel_g_per_h, rtol=0.03)


# ----------------------------------------------------------------------------------------------
# gearboxes


@pytest.mark.parametrize("gid, axle", [("amt12", 2.64), ("amt12-dd", 2.53)])
def test_gearbox_data(gid, axle):
    folder = INPUTS / "gearboxes" / gid
    spec = load_yaml(folder / "gearbox.yaml")
    ratios = spec["gear_ratios"]
    assert spec["type"] == "AMT" and len(ratios) == 12 and spec["axle_ratio"] == axle
    assert ratios[-1] == 1.0 and np.all(np.diff(ratios) < 0)
    steps = np.array(ratios[:-1]) / np.array(ratios[1:])
    assert steps.min() > 1.2 and steps.max() < 1.35  # even steps of a 12-speed range-splitter box
    lt = csv(folder / "loss_tests.csv")
    assert sorted(lt.gear.unique()) == list(range(13))
    assert (lt.torque_loss_nm >= 0).all()
    # efficiencies stated for the example (VECTO-type T_loss = T0 + k·n + (1-η)|T|): indirect 0.98,
    # direct 0.995, axle 0.965; recovered as the slope of loss over |T| at each speed (least squares)
    expected = {0: 0.965, 12: 0.995}
    for gear, g in lt.groupby("gear"):
        assert (g.input_torque_nm < 0).any() and (g.input_torque_nm > 0).any()  # drag and drive side
        for _, s in g.groupby("input_speed_rpm"):
            slope = np.polyfit(s.input_torque_nm.abs(), s.torque_loss_nm, 1)[0]
            assert 1.0 - slope == pytest.approx(expected.get(gear, 0.98), abs=0.002), (gear, s.input_speed_rpm.iloc[0])
        # power loss stays a small share of transmitted power at the largest drive torque (> 95 % efficient)
        top = g[g.input_torque_nm == g.input_torque_nm.max()]
        assert (top.torque_loss_nm / top.input_torque_nm < 0.05).all()


def test_city_bus_gearbox_is_a_six_speed_with_its_axle():
    """The bus's 6-speed (ratios of a six-speed city-bus automatic, simulated as AMT): direct 4th, two
    overdrives, loss tests for the axle and all six gears; the bus declares it with the same axle ratio, so
    that its top gear turns the engine at 50 km/h between idle and the fuel-map's optimum (1000-1300 rpm)."""
    folder = INPUTS / "gearboxes" / "amt6-bus"
    spec = load_yaml(folder / "gearbox.yaml")
    ratios = spec["gear_ratios"]
    assert spec["type"] == "AMT" and len(ratios) == 6 and np.all(np.diff(ratios) < 0)
    assert ratios[3] == 1.0 and ratios[-1] < 1.0
    lt = csv(folder / "loss_tests.csv")
    assert sorted(lt.gear.unique()) == list(range(7)) and (lt.torque_loss_nm >= 0).all()
    veh = load_yaml(INPUTS / "vehicles" / "citybus-12m.yaml")
    assert veh["gearbox"] == "amt6-bus" and veh["axle_ratio"] == spec["axle_ratio"]
    rpm_50 = 50.0 / 3.6 / veh["dynamic_wheel_radius_m"] * spec["axle_ratio"] * ratios[-1] * 30.0 / math.pi
    assert 1000.0 <= rpm_50 <= 1300.0, rpm_50
    # launch in 1st at idle (600 rpm): below the start speed of 1.5 m/s plus the clutch's slip
    v_idle_1st = 600.0 * math.pi / 30.0 / (spec["axle_ratio"] * ratios[0]) * veh["dynamic_wheel_radius_m"]
    assert 1.0 <= v_idle_1st <= 2.0, v_idle_1st


def test_downspeeding_variant_differs_only_in_the_axle():
    a = load_yaml(INPUTS / "gearboxes" / "amt12" / "gearbox.yaml")
    b = load_yaml(INPUTS / "gearboxes" / "amt12-dd" / "gearbox.yaml")
    assert a["gear_ratios"] == b["gear_ratios"] and b["axle_ratio"] < a["axle_ratio"]


# ----------------------------------------------------------------------------------------------
# alternators and WHR


def _alternator_efficiency(aid: str) -> pd.Series:
    pts = csv(INPUTS / "alternators" / aid / "iso8854_points.csv")
    assert len(pts) >= 9  # ISO 8854:2012 §5.6: 9 points
    assert set(pts.alternator_speed_rpm) >= {1800, 3000, 6000} and (pts.voltage_v == 28.0).all()
    omega = pts.alternator_speed_rpm * math.pi / 30.0
    return pts.voltage_v * pts.current_a / (pts.input_torque_nm * omega)  # η = U·I/(T·ω)


def test_bus_alternator_efficiencies():
    """The 150 A bus machines: the same efficiency classes as the 110 A machines (loss terms scaled to the
    larger machine), V-belt / toothed belt."""
    std, hi = _alternator_efficiency("alt-bus-std"), _alternator_efficiency("alt-bus-hi-eff")
    assert 0.55 <= std.mean() <= 0.65
    assert 0.70 <= hi.mean() <= 0.76
    assert (hi > std + 0.05).all()
    s = load_yaml(INPUTS / "alternators" / "alt-bus-std" / "alternator.yaml")
    h = load_yaml(INPUTS / "alternators" / "alt-bus-hi-eff" / "alternator.yaml")
    assert s["belt_efficiency"] == 0.95 and h["belt_efficiency"] == 0.98


def test_alternator_efficiencies():
    std, hi = _alternator_efficiency("alt-std"), _alternator_efficiency("alt-hi-eff")
    for eta in (std, hi):
        assert ((eta > 0) & (eta < 1)).all()
    # brief: ~55-65 % (standard) and ~70-75 % (high efficiency) on average
    assert 0.55 <= std.mean() <= 0.65
    assert 0.70 <= hi.mean() <= 0.76
    assert (hi > std + 0.05).all()
    s = load_yaml(INPUTS / "alternators" / "alt-std" / "alternator.yaml")
    h = load_yaml(INPUTS / "alternators" / "alt-hi-eff" / "alternator.yaml")
    assert s["belt_efficiency"] == 0.95 and h["belt_efficiency"] == 0.98  # V-belt / toothed belt, seed §4.3.4.2
    assert 2.0 <= s["pulley_ratio"] <= 4.0 and h["pulley_ratio"] == s["pulley_ratio"]
    # at idle (600 rpm x pulley) the alternator can deliver the vehicle's 1.2 kW electrical demand
    veh = load_yaml(INPUTS / "vehicles" / "tractor-4x2.yaml")
    demand_w = sum(a.get("electrical_power_w", 0) for a in veh["auxiliaries"])
    pts = csv(INPUTS / "alternators" / "alt-std" / "iso8854_points.csv")
    at_idle = pts[pts.alternator_speed_rpm <= 600 * s["pulley_ratio"]]
    assert (at_idle.current_a * at_idle.voltage_v).max() >= demand_w


def _mixture_cp_j_per_mol_k(lam, t_k):
    """Independent c_p of the exhaust [J/(mol K)] from NIST WebBook Shomate coefficients (N2 500-2000 K,
    O2 100-700 K, CO2 298-1200 K, H2O 500-1700 K sets; used slightly outside their ranges at 363-773 K,
    where they deviate from JANAF by < 0.5 %)."""
    t = t_k / 1000.0
    sh = {  # NIST WebBook Shomate A, B, C, D, E
        "N2": (19.50583, 19.88705, -8.598535, 1.369784, 0.527601),
        "O2": (31.32234, -20.23531, 57.86644, -36.50624, -0.007374),
        "CO2": (24.99735, 55.18696, -33.69137, 7.948387, -0.136638),
        "H2O": (30.09200, 6.832514, 6.793435, -2.534480, 0.082139),
    }
    y = 23 / 12
    o2 = 1 + y / 4
    moles = {"CO2": 1.0, "H2O": y / 2, "O2": (lam - 1) * o2, "N2": 79 / 21 * lam * o2}
    tot = sum(moles.values())
    cp = 0.0
    for k, (a, b, c, d, e) in sh.items():
        cp += moles[k] / tot * (a + b * t + c * t * t + d * t ** 3 + e / (t * t))
    return cp


def test_burner_bench_follows_the_seed_set_points_and_efficiencies():
    bb = csv(INPUTS / "whr" / "orc1" / "burner_bench.csv")
    # seed §4.2.4: 0.05 m³/s at λ = 7, 0.1 m³/s at λ = 3, above 0.1 m³/s λ = 1.5; 150-500 °C
    lam_at = bb.groupby("exhaust_volume_flow_m3_per_s")["lambda"].unique()
    assert list(lam_at.loc[0.05]) == [7.0] and list(lam_at.loc[0.1]) == [3.0]
    assert all(list(v) == [1.5] for q, v in lam_at.items() if q > 0.1)
    assert bb.exhaust_volume_flow_m3_per_s.max() == pytest.approx(0.8)
    assert bb.exhaust_temperature_c.min() == 150 and bb.exhaust_temperature_c.max() == 500
    assert (bb.electrical_power_kw >= 0).all()
    # electrical efficiency referred to the absorbed heat (90 % heat exchanger, seed §4.2.4), with an
    # independent enthalpy (mean Shomate c_p between 90 °C and the exhaust temperature, 3-point Simpson)
    tk, ts = bb.exhaust_temperature_c.to_numpy() + 273.15, 363.15
    cp = (_mixture_cp_j_per_mol_k(bb["lambda"], ts) + 4 * _mixture_cp_j_per_mol_k(bb["lambda"], (tk + ts) / 2)
          + _mixture_cp_j_per_mol_k(bb["lambda"], tk)) / 6
    ndot = P_ATM * bb.exhaust_volume_flow_m3_per_s / (R * tk)  # volume flow at exhaust state (README)
    dh_kw = ndot * cp * (tk - ts) / 1e3
    eta = bb.electrical_power_kw / (0.9 * dh_kw)
    assert eta.min() >= 0.008 and eta.max() <= 0.105  # seed §4.2.4: 1 ... 8-10 %
    for _, g in bb.groupby("exhaust_volume_flow_m3_per_s"):
        g = g.sort_values("exhaust_temperature_c")
        assert np.all(np.diff(g.electrical_power_kw) > 0)
        assert np.all(np.diff((eta[g.index]).to_numpy()) > 0)  # efficiency rises with temperature
    # the full-load corner gives the order of the seed's ~20 kW_el (Hountalas 2010 via seed §4.2.4)
    corner = bb[(bb.exhaust_volume_flow_m3_per_s == 0.8) & (bb.exhaust_temperature_c == 500)]
    assert 10.0 <= corner.electrical_power_kw.iloc[0] <= 25.0
    whr = load_yaml(INPUTS / "whr" / "orc1" / "whr.yaml")
    assert whr["sink_temperature_c"] == 90 and (INPUTS / "engines" / whr["engine"] / "exhaust_map.csv").exists()


# ----------------------------------------------------------------------------------------------
# cycles


#: tests/data/vecto/cycles/MANIFEST.md: example cycle -> (VECTO file, rows, end of cycle <s> [m],
#: altitude change [m], sum of stop times [s]).
MISSION_CYCLES = {
    "long-haul": ("LongHaul.vdri", 92937, 100185.0, -2.549, 67.0),
    "regional-delivery": ("RegionalDelivery.vdri", 10614, 100000.0, 7.289, 746.0),
    "urban-delivery": ("UrbanDelivery.vdri", 4804, 100000.0, 9.866, 3349.0),
    "urban-bus": ("Urban.vdri", 10061, 39551.0, -0.114, 2782.2),
}
VECTO_CYCLES = REPO / "tests" / "data" / "vecto" / "cycles"


def _cycle(name: str) -> pd.DataFrame:
    df = pd.read_csv(INPUTS / "cycles" / f"{name}.vdri", encoding="utf-8-sig")  # VECTO writes a BOM
    assert list(df.columns) == ["<s>", "<v>", "<grad>", "<stop>"]
    return df.rename(columns={"<s>": "s", "<v>": "v", "<stop>": "stop", "<grad>": "grad"})


@pytest.mark.parametrize("name", sorted(MISSION_CYCLES))
def test_mission_cycles_are_vectos_unmodified(name):
    data = (INPUTS / "cycles" / f"{name}.vdri").read_bytes()
    vecto_file = MISSION_CYCLES[name][0]
    assert data == (VECTO_CYCLES / vecto_file).read_bytes()
    # the package data they are written from lists the same SHA-256
    manifest = (REPO / "pipeline" / "data" / "cycles" / "MANIFEST.md").read_text(encoding="utf-8")
    row = next(ln for ln in manifest.splitlines() if ln.startswith(f"| `{vecto_file}`"))
    assert f"`{hashlib.sha256(data).hexdigest()}`" in row and f"`cycles/{name}.vdri`" in row


@pytest.mark.parametrize("name", sorted(MISSION_CYCLES))
def test_mission_cycles_match_the_vecto_manifest(name):
    _, rows, end_m, altitude_m, stop_s = MISSION_CYCLES[name]
    df = _cycle(name)
    s = df.s.to_numpy(float)
    assert len(df) == rows and s[-1] == end_m and np.all(np.diff(s) > 0)
    assert df.stop.sum() == pytest.approx(stop_s, abs=1e-9)
    # altitude: the gradient of a row holds up to the next row (VECTO user manual VDRI.md)
    assert float(np.sum(df.grad.to_numpy()[:-1] / 100.0 * np.diff(s))) == pytest.approx(altitude_m, abs=5e-4)
    # VECTO convention: a stop time only where the target speed is 0; a stop at the start
    assert (df.v[df.stop > 0] == 0).all() and df.v.iloc[0] == 0 and df.stop.iloc[0] > 0
    assert df.v.iloc[-1] == 0 and ((df.v == 0) & (df.stop == 0)).sum() <= 1  # only the last row may lack a stop


def test_readme_names_source_and_licence_of_the_cycles():
    readme = (INPUTS / "README.md").read_text(encoding="utf-8")
    assert "EUPL-1.2" in readme and "5890a83e58e429f33a73eaaaac13382e21d14bdd" in readme
    for name, (vecto_file, *_rest) in MISSION_CYCLES.items():
        assert f"| `cycles/{name}.vdri` | VECTO `{vecto_file}` |" in readme


def test_other_cycle_kinds(full_load):
    tb = csv(INPUTS / "cycles" / "other" / "time-based-example.vdri")
    assert list(tb.columns) == ["<t>", "<v>", "<grad>"] and np.all(np.diff(tb["<t>"]) > 0)
    a = np.diff(tb["<v>"] / 3.6) / np.diff(tb["<t>"])
    assert np.abs(a).max() <= 1.0  # within Truck.vacc-like limits, m/s²
    eo = csv(INPUTS / "cycles" / "other" / "engine-only-example.vdri")
    assert list(eo.columns) == ["<t>", "<n>", "<Me>"]
    tmax = np.interp(eo["<n>"], full_load.engine_speed_rpm, full_load.max_torque_nm)
    tmot = np.interp(eo["<n>"], full_load.engine_speed_rpm, full_load.motoring_torque_nm)
    assert (eo["<Me>"] <= tmax + 1e-6).all() and (eo["<Me>"] >= tmot - 1e-6).all()
    assert (eo["<Me>"] <= tmot + 0.1 + 1e-6).any()  # has a motored phase
    # no distance-based missions may hide in cycles/other
    assert not list((INPUTS / "cycles" / "other").glob("*.yaml"))


# ----------------------------------------------------------------------------------------------
# vehicle


def test_vehicle_is_consistent_and_plausible():
    veh = load_yaml(INPUTS / "vehicles" / "tractor-4x2.yaml")
    for kind, key in (("engines", "engine"), ("gearboxes", "gearbox"), ("alternators", "alternator")):
        assert (INPUTS / kind / veh[key]).is_dir(), key
    for m in veh["missions"]:
        assert (INPUTS / "cycles" / f"{m['cycle']}.vdri").is_file()
        assert set(m["loadings"]) <= set(veh["loadings"])
    assert {m["name"] for m in veh["missions"]} == {"long-haul", "regional-delivery", "urban-delivery"}
    # gross combination mass at full load = 40 t (VECTO Body_Trailers_Weights: ST1 remark), reference 19.3 t
    full = veh["curb_mass_kg"] + veh["body_trailer_mass_kg"] + veh["loadings"]["full"]
    assert full == pytest.approx(40000.0) and full <= veh["max_total_mass_kg"]
    assert veh["loadings"]["reference"] == 19300
    axles = veh["axles"]
    assert len(axles) == 5 and sum(a["load_share"] for a in axles) == pytest.approx(1.0, abs=1e-9)
    assert [a["twin_tyres"] for a in axles] == [False, True, False, False, False]
    assert all(0.0055 <= a["rrc_iso"] <= 0.0065 for a in axles)
    # ISO 28580 test load = 85 % of the load-index capacity: LI 156 = 4000 kg -> 0.85·4000·9.81 = 33354 N
    assert axles[0]["fz_iso_n"] == pytest.approx(33354.0, abs=1.0)
    # tyre load per wheel at 40 t stays below ~1.25·FzISO (within the tyre's load-index capacity)
    for a in axles:
        wheels = 4 if a["twin_tyres"] else 2
        assert a["load_share"] * 40000 * G / wheels <= 1.25 * a["fz_iso_n"]
    # road load at 85 km/h, reference loading, flat: F = m·g·RRC + ½·ρ·CdA·v² (ρ = 1.188, seed §7.1)
    m = veh["curb_mass_kg"] + veh["body_trailer_mass_kg"] + veh["loadings"]["reference"]
    v = 85 / 3.6
    rrc = sum(a["rrc_iso"] * a["load_share"] for a in axles)
    p_kw = (m * G * rrc + 0.5 * 1.188 * veh["cda_m2"] * v * v) * v / 1e3
    assert 70.0 <= p_kw <= 110.0  # a 40 t-class tractor-trailer needs ~80-100 kW at 85 km/h
    aux_w = sum(a.get("power_w", 0) for a in veh["auxiliaries"])
    assert 3000 <= aux_w <= 6000


def test_city_bus_is_consistent_and_plausible():
    """The 12 m city bus: masses of a two-axle 18 t bus, VECTO's urban bus cycle and weighting, a road load
    and an electrical demand of the usual order (hand calculations)."""
    from pipeline.models.whtc import DEFAULT_WHTC_WEIGHTS

    veh = load_yaml(INPUTS / "vehicles" / "citybus-12m.yaml")
    assert veh["category"] == "citybus" and veh["synthetic"] is True
    for kind, key in (("engines", "engine"), ("gearboxes", "gearbox"), ("alternators", "alternator")):
        assert (INPUTS / kind / veh[key]).is_dir(), key
    # passengers of 68 kg; the fullest loading within the technically permissible 18 t
    assert veh["loadings"]["reference"] == pytest.approx(55 * 68.0)
    assert veh["curb_mass_kg"] + max(veh["loadings"].values()) <= veh["max_total_mass_kg"] == 18000.0
    assert [a["twin_tyres"] for a in veh["axles"]] == [False, True]
    assert sum(a["load_share"] for a in veh["axles"]) == pytest.approx(1.0, abs=1e-9)
    (m,) = veh["missions"]
    assert (m["name"], m["cycle"], m["mission_profile"]) == ("urban-bus", "urban-bus", "citybus")
    # VECTO's urban bus mission weights the WHTC urban part only (VECTO user manual, WHTC correction)
    assert DEFAULT_WHTC_WEIGHTS["citybus"] == {"urban": 1.0, "rural": 0.0, "motorway": 0.0}
    # road load at 50 km/h, reference loading, flat: F = m g RRC + 1/2 rho CdA v^2 -> some 15-35 kW
    mass = veh["curb_mass_kg"] + veh["loadings"]["reference"]
    v = 50 / 3.6
    rrc = sum(a["rrc_iso"] * a["load_share"] for a in veh["axles"])
    p_kw = (mass * G * rrc + 0.5 * 1.188 * veh["cda_m2"] * v * v) * v / 1e3
    assert 15.0 <= p_kw <= 35.0
    # electrical demand: consumer list (quantity x power x usage) + constant, a few kW for a city bus
    (el,) = veh["components"]
    demand = el["constant_power_w"] + sum(c["quantity"] * c["power_w"] * c["usage"] for c in el["consumers"])
    assert 3000.0 <= demand <= 5000.0  # a 12 m city bus with HVAC blowers: some 3-5 kW on average
    assert el["battery"]["capacity_ah"] > 0 and el["alternator"]["strategy"] == "conventional"


def test_city_bus_alternators_supply_the_bus_at_idle():
    """Two or three 28 V / 150 A alternators on a 12 m city bus: the set's capacity at idle (600 rpm x pulley,
    highest ISO 8854 point of one machine x count) covers the mean demand and an evening with the air
    conditioning at full power, low beam and saloon lighting on (hand sum of the consumer list below)."""
    veh = load_yaml(INPUTS / "vehicles" / "citybus-12m.yaml")
    (el,) = veh["components"]
    count = el["alternator"]["count"]
    assert 2 <= count <= 3
    alt = load_yaml(INPUTS / "alternators" / veh["alternator"] / "alternator.yaml")
    pts = csv(INPUTS / "alternators" / veh["alternator"] / "iso8854_points.csv")
    idle = pts[pts.alternator_speed_rpm <= 600 * alt["pulley_ratio"]]
    cap_idle_w = count * (idle.current_a * idle.voltage_v).max()
    p = {c["name"]: c["quantity"] * c["power_w"] for c in el["consumers"]}
    # summer evening: every HVAC blower and fan, lamps on (turn signals and stop lamps half of the time), the
    # rest of the equipment, no heating, wiper or fog lamps
    evening = (el["constant_power_w"] + p["headlamps-low-beam"] + p["front-corner-marker-lamps"]
               + p["front-clearance-lamps"] + p["side-marker-lamps"] + p["rear-position-and-clearance-lamps"]
               + p["licence-plate-lamps"] + p["saloon-lighting"] + p["destination-displays"]
               + 0.5 * (p["front-turn-signal-lamps"] + p["side-turn-signal-lamps"] + p["rear-turn-signal-lamps"]
                        + p["stop-lamps"])
               + p["hvac-saloon-blowers"] + p["hvac-condenser-fans"] + p["driver-climate-and-defroster-blower"]
               + 0.05 * p["door-drives"] + p["ticket-machine"] + p["ticket-validators"]
               + p["passenger-information-screens"] + p["on-board-computer-and-radio"] + p["video-surveillance"])
    assert 3500.0 <= evening <= 5000.0
    assert cap_idle_w >= 1.3 * evening
    mean = el["constant_power_w"] + sum(c["quantity"] * c["power_w"] * c["usage"] for c in el["consumers"])
    assert cap_idle_w >= 2.0 * mean
    # each machine is a 150 A alternator: its highest ISO point at high speed is 90 % of 150 A
    assert pts.current_a.max() == pytest.approx(0.9 * 150.0)


def test_city_bus_led_variant_replaces_the_lighting_powers():
    """The config's LED variant overrides exactly the lighting rows of the bus's consumer list, with the LED
    powers of seed Table 1 where it has the lamp (low and high beam 70 -> 25 W, fog 70 -> 25 W, turn signals
    21 -> 2 W, corner markers 5 -> 0.9 W, clearance 5 -> 0.5 W, daytime running 21 -> 5.5 W)."""
    cfg = load_yaml(REPO / "config" / "config.yaml")
    over = cfg["variants"]["citybus-12m-led"]["overrides"]
    veh = load_yaml(INPUTS / "vehicles" / "citybus-12m.yaml")
    cons = veh["components"][0]["consumers"]
    led = {cons[int(k.split(".")[3])]["name"]: v for k, v in over.items()}
    table1 = {"headlamps-low-beam": 25.0, "headlamps-high-beam": 25.0, "front-fog-lamps": 25.0,
              "front-turn-signal-lamps": 2.0, "side-turn-signal-lamps": 2.0, "front-corner-marker-lamps": 0.9,
              "front-clearance-lamps": 0.5, "daytime-running-lamps": 5.5}
    for name, w in table1.items():
        assert led[name] == w, name
    bulbs = {c["name"]: c["power_w"] for c in cons}
    assert all(led[n] < bulbs[n] for n in led)
    lamps = [c["name"] for c in cons if c["name"].endswith(("-lamps", "-lighting", "-displays"))
             or c["name"].startswith("headlamps-")]
    assert sorted(led) == sorted(lamps)


def test_teg_bench_power_is_a_fraction_of_the_orc():
    """A thermoelectric generator converts a few per cent of the exhaust heat, less than the ORC (seed §4.2.3)."""
    teg = csv(INPUTS / "whr" / "teg1" / "burner_bench.csv")
    orc = csv(INPUTS / "whr" / "orc1" / "burner_bench.csv")
    keys = ["exhaust_volume_flow_m3_per_s", "exhaust_temperature_c", "lambda"]
    both = teg.merge(orc, on=keys, suffixes=("_teg", "_orc"))
    assert len(both) == len(teg) == len(orc)
    hot = both.exhaust_temperature_c >= 300
    assert (both.electrical_power_kw_teg[hot] < both.electrical_power_kw_orc[hot]).all()
    assert (both.electrical_power_kw_teg >= 0).all()


# ----------------------------------------------------------------------------------------------
# reproducibility


def test_regeneration_is_byte_identical(tmp_path):
    out = tmp_path / "inputs"
    assert example_data.main(["make-example", "--out", str(out)]) == 0
    generated = sorted(p.relative_to(out) for p in out.rglob("*") if p.is_file())
    committed = sorted(p.relative_to(INPUTS) for p in INPUTS.rglob("*") if p.is_file())
    assert generated == committed
    for rel in generated:
        assert (out / rel).read_bytes() == (INPUTS / rel).read_bytes(), f"{rel} differs from the generator"


def test_check_mode_detects_a_changed_file(tmp_path, capsys):
    out = tmp_path / "inputs"
    shutil.copytree(INPUTS, out)
    assert example_data.main(["make-example", "--out", str(out), "--check"]) == 0
    f = out / "engines" / "e325" / "whtc_measured.csv"
    f.write_text(f.read_text().replace("urban,", "urban,1"))
    assert example_data.main(["make-example", "--out", str(out), "--check"]) == 1
    assert "whtc_measured.csv" in capsys.readouterr().err
