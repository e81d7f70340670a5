"""WHR unit in the mission (seed §4.2.4, Eq. 1, Fig. 14 fn 16): steady power, exhaust-line lag, energy.

Reference values come from outside the code under test: the NIST-JANAF tables (H° − H°298.15 at 800 K), the
CRC composition of dry air, the ideal-gas law, a hand-written combustion balance, the closed-form response
of a first-order element, and quadrature.  The synthetic maps are linear in their coordinates, so any
linear interpolation (the lab stage's Delaunay one, the loop's bilinear one) reproduces them exactly and the
expected value at an operating point is a hand calculation.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from pipeline.models import whr_mission as M
from pipeline.sim import whr_step as S

R = 8.314462618  # J/(mol K), CODATA 2018
P_ATM = 101325.0  # Pa
# H°(800 K) − H°(298.15 K) [kJ/mol], NIST-JANAF Thermochemical Tables (Chase 1998); Ar: cp = 5/2 R exactly
JANAF_800 = {"CO2": 22.806, "H2O": 18.002, "O2": 15.835, "N2": 15.046, "Ar": 2.5 * R * (800.0 - 298.15) / 1000}
AIR = {"N2": 0.78084, "O2": 0.20946, "Ar": 0.00934, "CO2": 0.00036}  # CRC, dry air
Y = 23.0 / 12.0  # H/C of the C12H23 diesel surrogate
JANAF_REL = 1e-3  # Shomate fits vs JANAF, well within (tests/models/test_thermo.py)

# Synthetic exhaust map, linear in (speed, torque): at 1000 rpm, 500 N·m it gives 0.3 m³/s, 800 K, λ = 2.
SPEEDS = (800.0, 1200.0, 1600.0)
TORQUES = (0.0, 1000.0, 2000.0)


def exhaust_of(n, t):
    return (0.3 + 2e-4 * (n - 1000.0) + 1e-4 * (t - 500.0),           # m³/s
            526.85 + 0.05 * (n - 1000.0) + 0.1 * (t - 500.0),          # °C (800 K at the test point)
            2.0 - 2e-4 * (n - 1000.0) - 2e-4 * (t - 500.0))            # λ


def eta_of(v, tc):
    return 0.02 + 0.05 * v + 1e-4 * (tc - 150.0)


def pmap_kw_of(v, tc):
    return 1.0 + 10.0 * v + 0.02 * (tc - 150.0)


@pytest.fixture(scope="module")
def maps():
    ex = pd.DataFrame([(n, t, *exhaust_of(n, t)) for n in SPEEDS for t in TORQUES],
                      columns=["engine_speed_rpm", "torque_nm", "exhaust_volume_flow_m3_per_s",
                               "exhaust_temperature_c", "lambda"])
    bench = pd.DataFrame([(v, tc, eta_of(v, tc), pmap_kw_of(v, tc)) for v in (0.1, 0.3, 0.5, 0.8)
                          for tc in (150.0, 300.0, 500.0, 700.0)],
                         columns=["exhaust_volume_flow_m3_per_s", "exhaust_temperature_c", "whr_efficiency",
                                  "electrical_power_kw"])
    return ex, bench


def tables(maps, sink_c=25.0, **decl):
    ex, bench = maps
    return M.build_whr_tables(ex, bench, M.WhrDeclaration(unit="u", **decl), sink_temperature_c=sink_c)


def hand_enthalpy_flow_w(vdot, temp_k, lam):
    """Eq. 1 by hand: complete combustion of CH_y in dry air at λ, JANAF enthalpies, sink 298.15 K (h = 0)."""
    a_st = 1.0 + Y / 4.0
    n_air = lam * a_st / AIR["O2"]
    moles = {"CO2": 1.0 + n_air * AIR["CO2"], "H2O": Y / 2.0, "O2": (lam - 1.0) * a_st,
             "N2": n_air * AIR["N2"], "Ar": n_air * AIR["Ar"]}
    total = sum(moles.values())
    ndot = P_ATM * vdot / (R * temp_k)
    return ndot * sum(moles[s] / total * JANAF_800[s] for s in moles) * 1000.0


def test_steady_power_equals_bench_efficiency_times_engine_enthalpy(maps):
    tab = tables(maps)
    w, t = 1000.0 * math.pi / 30.0, 500.0
    vdot, temp_k, lam = S.whr_exhaust_state(w, t, tab.packed())
    assert (vdot, temp_k, lam) == pytest.approx((0.3, 800.0, 2.0), rel=1e-12)
    expected = eta_of(0.3, 526.85) * hand_enthalpy_flow_w(0.3, 800.0, 2.0)
    assert S.whr_power_at(w, t, 800.0, tab.packed()) == pytest.approx(expected, rel=JANAF_REL)
    # steady state: with the inlet at the map temperature the step function gives the same power
    p, temp_end, temp_mean, temp_ss = S.whr_step(w, t, 1.0, 0.5, 800.0, tab.packed())
    assert temp_ss == pytest.approx(800.0, rel=1e-12)
    assert (temp_end, temp_mean) == pytest.approx((800.0, 800.0), abs=1e-9)
    assert p == pytest.approx(expected, rel=JANAF_REL)
    # the steady table over speed x torque holds the same value at that point
    assert M.steady_power_table(tab, [1000.0], [500.0])[0, 0] * 1000 == pytest.approx(expected, rel=JANAF_REL)


def test_correction_is_the_bench_power_over_the_burner_to_engine_enthalpy_ratio(maps):
    """Seed fn 16: ratio = ΔH_burner / ΔH_engine at the same (V, T); corrected power = P_bench / ratio."""
    tab_on, tab_off = tables(maps), tables(maps, enthalpy_correction=False)
    w, t = 1000.0 * math.pi / 30.0, 500.0
    p_bench = pmap_kw_of(0.3, 526.85) * 1000.0
    assert S.whr_power_at(w, t, 800.0, tab_off.packed()) == pytest.approx(p_bench, rel=1e-12)
    h_burner = p_bench / eta_of(0.3, 526.85)  # what the bench efficiency refers to
    ratio = h_burner / hand_enthalpy_flow_w(0.3, 800.0, 2.0)
    assert S.whr_power_at(w, t, 800.0, tab_on.packed()) == pytest.approx(p_bench / ratio, rel=JANAF_REL)


def test_delivery_efficiency_scales_and_sink_floor(maps):
    w, t = 1000.0 * math.pi / 30.0, 500.0
    base = S.whr_power_at(w, t, 800.0, tables(maps).packed())
    scaled = S.whr_power_at(w, t, 800.0, tables(maps, delivery_efficiency=0.9).packed())
    assert scaled == pytest.approx(0.9 * base, rel=1e-12)
    assert S.whr_power_at(w, t, 298.0, tables(maps).packed()) == 0.0  # inlet at/below the sink: no heat to recover


def test_inlet_volume_flow_follows_the_lagged_temperature(maps):
    """The molar flow is the operating point's; the inlet volume flow scales with T_in (ideal gas)."""
    tab = tables(maps)
    w, t = 1000.0 * math.pi / 30.0, 500.0
    ndot = P_ATM * 0.3 / (R * 800.0)
    temp_in = 650.0
    v_in = ndot * R * temp_in / P_ATM  # 0.3 * 650/800
    lam = 2.0
    a_st = 1.0 + Y / 4.0
    n_air = lam * a_st / AIR["O2"]
    moles = {"CO2": 1.0 + n_air * AIR["CO2"], "H2O": Y / 2.0, "O2": (lam - 1.0) * a_st, "N2": n_air * AIR["N2"],
             "Ar": n_air * AIR["Ar"]}
    from pipeline.models.thermo import shomate_enthalpy

    # Eq. 1 is a difference h(T_in) - h(T_sink); the Shomate fits are not exactly 0 at 298.15 K
    h = sum(moles[s] * float(shomate_enthalpy(s, temp_in) - shomate_enthalpy(s, 298.15)) for s in moles)
    h /= sum(moles.values())
    expected = eta_of(v_in, temp_in - 273.15) * ndot * h * 1000.0
    assert S.whr_power_at(w, t, temp_in, tab.packed()) == pytest.approx(expected, rel=1e-6)


def test_enthalpy_flow_agrees_with_the_lab_stage_eq1(maps):
    """The loop's table form of Eq. 1 (HA + λ·HB) against pipeline.models.whr.exhaust_enthalpy_flow_w."""
    from pipeline.models.whr import exhaust_enthalpy_flow_w

    tab = tables(maps, sink_c=90.0)
    rng = np.random.default_rng(7)
    for _ in range(50):
        v, tc, lam = rng.uniform(0.05, 0.8), rng.uniform(100.0, 900.0), rng.uniform(1.1, 8.0)
        ndot = P_ATM * v / (R * (tc + 273.15))
        ref = float(exhaust_enthalpy_flow_w(v, tc, lam, 90.0))
        assert S.whr_enthalpy_flow_w(ndot, lam, tc + 273.15, tab.packed()) == pytest.approx(ref, rel=1e-6)


def test_lag_step_response_is_the_first_order_solution(maps):
    """Constant operating point (T_ss = 800 K) from a declared cold start: T(t) = T_ss + (T0 − T_ss) e^(−t/τ)."""
    tau = 700.0
    tab = tables(maps, heating_time_constant_s=tau, initial_temperature_c=150.0)
    rng = np.random.default_rng(3)
    dt = rng.uniform(0.1, 2.0, 3000)  # uneven steps: the update is exact for any step length
    n = np.full(dt.size, 1000.0)
    t = np.full(dt.size, 500.0)
    out = np.zeros((dt.size, 3))
    S.whr_trace(dt, n * math.pi / 30.0, t, np.ones(dt.size), tab.packed(), out)
    t_end = np.cumsum(dt)
    t0, tss = 150.0 + 273.15, 800.0
    assert out[:, 2] == pytest.approx(tss + (t0 - tss) * np.exp(-t_end / tau), rel=1e-12, abs=1e-9)
    # step mean = exact integral of the response over the step / dt
    t_start = t_end - dt
    mean = tss + (t0 - tss) * tau * (np.exp(-t_start / tau) - np.exp(-t_end / tau)) / dt
    assert out[:, 1] == pytest.approx(mean, rel=1e-12, abs=1e-9)


def test_lag_cools_with_the_cooling_time_constant(maps):
    tab = tables(maps, heating_time_constant_s=700.0, cooling_time_constant_s=1170.0, initial_temperature_c=700.0)
    dt = np.full(2400, 0.5)
    out = np.zeros((dt.size, 3))
    S.whr_trace(dt, np.full(dt.size, 1000.0 * math.pi / 30.0), np.full(dt.size, 500.0), np.ones(dt.size),
                tab.packed(), out)
    t0 = 700.0 + 273.15
    assert out[-1, 2] == pytest.approx(800.0 + (t0 - 800.0) * math.exp(-1200.0 / 1170.0), rel=1e-12)
    # initial cooling rate of the seed's limit case: 350 K over 1170 s = 0.3 K/s
    assert 350.0 / M.DEFAULT_COOLING_TIME_CONSTANT_S == pytest.approx(0.3, rel=0.01)
    assert 350.0 / M.DEFAULT_HEATING_TIME_CONSTANT_S == pytest.approx(0.5, rel=1e-12)


def test_no_lag_and_engine_off(maps):
    tab = tables(maps, heating_time_constant_s=0.0, cooling_time_constant_s=0.0, initial_temperature_c=150.0)
    w = 1000.0 * math.pi / 30.0
    p, temp_end, temp_mean, temp_ss = S.whr_step(w, 500.0, 1.0, 0.5, 423.15, tab.packed())
    assert temp_end == temp_mean == temp_ss == pytest.approx(800.0, rel=1e-12)
    p_off, t_off_end, t_off_mean, t_off_ss = S.whr_step(w, 500.0, 0.0, 0.5, 600.0, tab.packed())
    assert (p_off, t_off_end, t_off_mean, t_off_ss) == (0.0, 600.0, 600.0, 600.0)


def test_mission_energy_is_the_integral_of_power(maps):
    """Energy = Σ P·Δt of the modal power, and it approaches ∫ P(T(t)) dt of the analytic response."""
    tau = 300.0
    tab = tables(maps, heating_time_constant_s=tau, initial_temperature_c=200.0)
    dt = np.full(1200, 1.0)
    n = np.full(dt.size, 1000.0)
    t = np.full(dt.size, 500.0)
    df = M.run_whr_trace(tab, dt, n, t)
    e = M.whr_energy_kwh(df["p_whr_kw"], dt)
    assert df["whr_energy_kwh"].iloc[-1] == pytest.approx(e, rel=1e-12)
    # quadrature of the power along the closed-form temperature, 20 sub-steps per step (trapezoid)
    w = 1000.0 * math.pi / 30.0
    ts = np.linspace(0.0, dt.sum(), 20 * dt.size + 1)
    temps = 800.0 + (473.15 - 800.0) * np.exp(-ts / tau)
    flat = tab.packed()
    p = np.array([S.whr_power_at(w, 500.0, float(x), flat) for x in temps])
    e_quad = float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(ts))) / 3.6e6
    assert e == pytest.approx(e_quad, rel=1e-4)  # power at the step-mean temperature: second order in dt/τ


def test_mass_flow_from_molar_flow(maps):
    tab = tables(maps)
    df = M.run_whr_trace(tab, [1.0], [1000.0], [500.0])
    ndot = P_ATM * 0.3 / (R * 800.0)
    lam, a_st = 2.0, 1.0 + Y / 4.0
    n_air = lam * a_st / AIR["O2"]
    mm = {"CO2": 0.044009, "H2O": 0.018015, "O2": 0.031998, "N2": 0.028014, "Ar": 0.039948}
    moles = {"CO2": 1.0 + n_air * AIR["CO2"], "H2O": Y / 2.0, "O2": (lam - 1.0) * a_st, "N2": n_air * AIR["N2"],
             "Ar": n_air * AIR["Ar"]}
    # mass conservation: exhaust mass = fuel (C + H) + air, per mole of carbon
    m_air = n_air * sum(AIR[s] * mm[s] for s in AIR)
    m_fuel = 0.012011 + Y * 0.001008
    expected = ndot / sum(moles.values()) * (m_air + m_fuel)
    assert df["exhaust_mass_flow_kg_per_s"].iloc[0] == pytest.approx(expected, rel=1e-4)


def test_bundled_exhaust_map_is_reproduced_at_its_points():
    """The exhaust grid holds every measured point of inputs/engines/e325/exhaust_map.csv exactly."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "inputs"
    ex = pd.read_csv(root / "engines" / "e325" / "exhaust_map.csv", comment="#")
    bench = pd.DataFrame({"exhaust_volume_flow_m3_per_s": [0.05, 0.8, 0.05, 0.8],
                          "exhaust_temperature_c": [150.0, 150.0, 500.0, 500.0],
                          "whr_efficiency": [0.01, 0.02, 0.05, 0.1], "electrical_power_kw": [0.1, 1.0, 1.0, 20.0]})
    flat = M.build_whr_tables(ex, bench, M.WhrDeclaration(unit="u")).packed()
    for row in ex.itertuples():
        v, temp_k, lam = S.whr_exhaust_state(row.engine_speed_rpm * math.pi / 30.0, row.torque_nm, flat)
        assert (v, temp_k - 273.15, lam) == pytest.approx(
            (row.exhaust_volume_flow_m3_per_s, row.exhaust_temperature_c, row._5), rel=1e-9)


def test_declaration_defaults_and_forms():
    d = M.whr_declaration({"whr": "orc1"})
    assert d == M.WhrDeclaration(unit="orc1", kind="orc", delivery="electrical")
    d = M.whr_declaration({"whr": {"unit": "tc1", "kind": "turbo-compound"}})
    assert d.delivery == "mechanical" and d.heating_time_constant_s == 700.0 and d.cooling_time_constant_s == 1170.0
    d = M.whr_declaration({"whr": {"unit": "t", "kind": "teg", "exhaust_line": {"heating_time_constant_s": 60,
                                                                              "initial_temperature_c": 300}}})
    assert (d.delivery, d.heating_time_constant_s, d.initial_temperature_c) == ("electrical", 60.0, 300.0)
    assert M.whr_declaration({}) is None
    assert M.whr_unit_id({"unit": "x"}) == "x" and M.whr_unit_id("y") == "y" and M.whr_unit_id(None) is None
    bad = M.declaration_violations({"unit": "t", "kind": "teg", "delivery": "mechanical"}, "v.yaml")
    assert len(bad) == 1 and bad[0].column == "whr.delivery" and "thermoelectric" in bad[0].rule


def test_study_check_names_the_unit_and_the_engine_exhaust_map(tmp_path):
    """workflow.check_vehicle_refs: the unit id of the mapping form, and the engine's exhaust_map.csv."""
    from pipeline.workflow import check_vehicle_refs

    for folder, marker in (("engines/e1", "engine.yaml"), ("gearboxes/g1", "gearbox.yaml"),
                           ("whr/w1", "burner_bench.csv")):
        (tmp_path / folder).mkdir(parents=True)
        (tmp_path / folder / marker).write_text("x")
    spec = {"engine": "e1", "gearbox": "g1", "missions": [], "whr": {"unit": "w2", "kind": "orc"}}
    v = check_vehicle_refs(spec, "veh.yaml", tmp_path)
    cols = sorted(x.column for x in v)
    assert cols == ["whr", "whr.unit"]
    assert any("exhaust map" in x.rule for x in v if x.column == "whr")
    (tmp_path / "engines/e1/exhaust_map.csv").write_text("x")
    spec["whr"] = {"unit": "w1", "kind": "orc"}
    assert check_vehicle_refs(spec, "veh.yaml", tmp_path) == []
    spec["whr"] = "w1"
    assert check_vehicle_refs(spec, "veh.yaml", tmp_path) == []


def test_null_tables_give_no_power():
    tab = M.null_whr_tables()
    out = np.zeros((3, 3))
    S.whr_trace(np.full(3, 0.5), np.full(3, 150.0), np.array([0.0, 1000.0, -200.0]), np.ones(3), tab.packed(), out)
    assert np.all(out[:, 0] == 0.0)
    assert [a.dtype for a in tab] == [np.float64] * S.N_W and len(tab) == S.N_W
