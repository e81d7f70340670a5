"""The WHR unit in the mission loop (seed §4.2): steady power, delivery to the crankshaft or the electrical
system, energy closure.

Expected values are derived independently of the loop: the synthetic exhaust and bench maps are linear in
their coordinates, so the unit's steady power at an operating point is a hand formula of that point's engine
speed and torque (bench power without the enthalpy correction, seed Fig. 14); the fuel saving of mechanical
delivery is the fuel map read at the baseline torque less the WHR torque P/omega; the electrical chain
closes by conservation.
"""
from __future__ import annotations

import copy
import math

import numpy as np
import pandas as pd
import pytest

from pipeline.models import whr_mission as M
from pipeline.models.fuel_map import engine_fuel_rate
from pipeline.sim import kernel as K
from pipeline.sim.core import RunSpec, simulate_run
from pipeline.sim.synthetic import synthetic_inputs, synthetic_vehicle

SPEEDS = (600.0, 1000.0, 1400.0, 1800.0)
TORQUES = (-500.0, 0.0, 1000.0, 2500.0)
TAU_S = 20.0


def exhaust_of(n, t):
    """Synthetic exhaust map, linear in (speed [rpm], torque [N m]): volume flow [m3/s], temperature [°C], λ."""
    return (0.3 + 2e-4 * (n - 1000.0) + 1e-4 * (t - 500.0), 400.0 + 0.05 * (n - 1000.0) + 0.1 * (t - 500.0),
            2.0 - 2e-4 * (n - 1000.0) - 2e-4 * (t - 500.0) + 0.5)


def bench_kw_of(v, tc):
    """Synthetic bench power, linear in volume flow [m3/s] and temperature [°C]. [kW]"""
    return 1.0 + 10.0 * v + 0.02 * (tc - 150.0)


def whr_tables(delivery, efficiency):
    ex = pd.DataFrame([(n, t, *exhaust_of(n, t)) for n in SPEEDS for t in TORQUES],
                      columns=["engine_speed_rpm", "torque_nm", "exhaust_volume_flow_m3_per_s",
                               "exhaust_temperature_c", "lambda"])
    bench = pd.DataFrame([(v, tc, 0.05, bench_kw_of(v, tc)) for v in (0.0, 0.4, 1.0) for tc in (0.0, 400.0, 900.0)],
                         columns=["exhaust_volume_flow_m3_per_s", "exhaust_temperature_c", "whr_efficiency",
                                  "electrical_power_kw"])
    decl = M.WhrDeclaration(unit="u", kind="orc", delivery=delivery, delivery_efficiency=efficiency,
                            enthalpy_correction=False, heating_time_constant_s=TAU_S,
                            cooling_time_constant_s=TAU_S)
    return M.build_whr_tables(ex, bench, decl, sink_temperature_c=25.0)


def flat(length_m=15000.0, v_kmh=70.0):
    rows = [(0.0, 0.0, 2.0, 0.0), (1.0, v_kmh, 0.0, 0.0), (length_m, 0.0, 2.0, 0.0)]
    return pd.DataFrame(rows, columns=["distance_m", "speed_kmh", "stop_time_s", "gradient_percent"])


def run(delivery=None, efficiency=1.0, components=None):
    veh = synthetic_vehicle()
    if components is not None:
        veh["components"] = components
    if delivery is not None:
        veh["whr"] = {"unit": "u", "kind": "orc", "delivery": delivery, "delivery_efficiency": efficiency,
                      "enthalpy_correction": False,
                      "exhaust_line": {"heating_time_constant_s": TAU_S, "cooling_time_constant_s": TAU_S}}
    inp = synthetic_inputs({"c": flat()}, vehicle=veh)
    if delivery is not None:
        inp.whr_tables = whr_tables(delivery, efficiency)
    return inp, simulate_run(inp, RunSpec("m", "long-haul", "c", "reference"))


def steady(res):
    """Rows of the cruise after the exhaust line has settled (> 20 time constants after the launch)."""
    st = res.steps
    t = st[:, K.C_T]
    v = st[:, K.C_V1]
    return (t > 30 * TAU_S) & (np.abs(v - v.max()) < 1e-6) & (st[:, K.C_S2] < st[-1, K.C_S2] - 2000.0)


def operating_point(res, m):
    st = res.steps
    n = 0.5 * (st[m, K.C_WE1] + st[m, K.C_WE2]) * 30.0 / math.pi
    return n, st[m, K.C_TFC]


def col(res, name):
    """Raw step-row values of a component's modal column (SI: W, K)."""
    comps = res.extra["components"]
    for info in comps.infos:
        if name in info.columns:
            return res.steps[:, info.first_col + info.columns.index(name)]
    raise KeyError(name)


@pytest.fixture(scope="module")
def base():
    return run()


@pytest.fixture(scope="module")
def mech():
    return run("mechanical", 0.5)


def test_steady_power_in_the_loop_is_the_map_value_of_the_operating_point(mech):
    _, res = mech
    m = steady(res)
    assert m.sum() > 100
    n, t = operating_point(res, m)
    v, tc, _ = exhaust_of(n, t)
    expected_w = 0.5 * bench_kw_of(v, tc) * 1000.0          # delivery efficiency 0.5, inlet at T_ss
    p = col(res, "whr_power_kw")[m]
    assert p == pytest.approx(expected_w, rel=1e-6)
    assert col(res, "exhaust_line_temperature_c")[m] - 273.15 == pytest.approx(tc, abs=1e-6)
    # delivered at the crankshaft: the components' crank power is minus the WHR power
    assert res.steps[m, K.C_PCOMP] == pytest.approx(-p, rel=1e-12)


def test_exhaust_line_temperature_is_the_first_order_response_to_the_operating_points(mech):
    """tau dT/dt = T_ss - T step by step (closed form for a constant target over a step), T_ss from the hand
    map at each step's operating point, starting from the steady state of the first step; the power of a
    step is the map power at the previous step's operating point and mean inlet temperature."""
    _, res = mech
    st = res.steps
    n = 0.5 * (st[:, K.C_WE1] + st[:, K.C_WE2]) * 30.0 / math.pi
    t = st[:, K.C_TFC]
    v_ss, tc_ss, _ = exhaust_of(n, t)
    assert np.all(st[:, K.C_ENG_ON] > 0.5)
    assert col(res, "exhaust_temperature_ss_c") - 273.15 == pytest.approx(tc_ss, abs=1e-6)
    temp = tc_ss[0] + 273.15
    mean = np.empty(len(st))
    for k in range(len(st)):
        x = st[k, K.C_DT] / TAU_S
        target = tc_ss[k] + 273.15
        mean[k] = target + (temp - target) * (1.0 - math.exp(-x)) / x
        temp = target + (temp - target) * math.exp(-x)
    assert col(res, "exhaust_line_temperature_c") == pytest.approx(mean, abs=1e-6)
    # the lag matters: during the launch the inlet is well below the steady-state temperature
    assert np.max(tc_ss + 273.15 - mean) > 10.0
    # power: map at the previous step's exhaust (its molar flow at the lagged inlet temperature)
    v_in = v_ss[:-1] * mean[:-1] / (tc_ss[:-1] + 273.15)
    expected = 0.5 * bench_kw_of(v_in, mean[:-1] - 273.15) * 1000.0
    assert col(res, "whr_power_kw")[1:] == pytest.approx(expected, rel=1e-6)
    assert col(res, "whr_power_kw")[0] == 0.0


def test_mechanical_delivery_lowers_fuel_by_the_marginal_amount(base, mech):
    inp, res = mech
    _, res0 = base
    m, m0 = steady(res), steady(res0)
    assert m.sum() > 100 and m0.sum() > 100
    # a settled cruise: one operating point per run (the trajectories differ during the launch)
    gear = res0.steps[m0, K.C_GEAR][0]
    assert np.all(res.steps[m, K.C_GEAR] == gear) and np.all(res0.steps[m0, K.C_GEAR] == gear)
    n0, t0 = (float(np.mean(x)) for x in operating_point(res0, m0))
    n1, t1 = operating_point(res, m)
    assert np.ptp(t1) < 1e-6 * abs(t0) and np.ptp(operating_point(res0, m0)[1]) < 1e-6 * abs(t0)
    assert n1 == pytest.approx(n0, rel=1e-9)
    p = col(res, "whr_power_kw")[m]
    w = n0 * math.pi / 30.0
    assert t1 == pytest.approx(t0 - p / w, rel=1e-7)
    fuel_at_reduced, _ = engine_fuel_rate(inp.fuel_map, inp.full_load, np.full(m.sum(), n0), t0 - p / w)
    assert res.fuel_map_g_per_h[m] == pytest.approx(np.asarray(fuel_at_reduced), rel=1e-7)
    assert float(np.mean(res0.fuel_map_g_per_h[m0])) - float(np.mean(res.fuel_map_g_per_h[m])) > 0.0
    # mission summary: less fuel in total, WHR energy all mechanical, the closure holds
    assert res.summary["fuel_g"] < res0.summary["fuel_g"]
    dt = res.steps[:, K.C_DT]
    e_whr = float(np.sum(col(res, "whr_power_kw") * dt)) / 3.6e6
    assert res.summary["e_whr_kwh"] == pytest.approx(e_whr, rel=1e-12)
    assert res.summary["e_whr_mechanical_kwh"] == pytest.approx(e_whr, rel=1e-12)
    assert res.summary["e_whr_electrical_kwh"] == 0.0
    assert res.checks["energy_closure"]["passed"]
    assert res.summary["checks_passed"]


def test_electrical_delivery_relieves_the_alternator():
    """The WHR generator feeds the bus: the alternator supplies demand - P_whr (no battery), and the energy
    chain crank + WHR = consumers + alternator and belt losses closes."""
    demand = 3000.0
    el = [{"type": "electrical-system", "name": "electrical", "constant_power_w": demand}]
    inp, res = run("electrical", 0.1, components=el)
    m = steady(res)
    n, t = operating_point(res, m)
    v, tc, _ = exhaust_of(n, t)
    p_whr = 0.1 * bench_kw_of(v, tc) * 1000.0
    assert np.all(p_whr < demand)
    assert col(res, "whr_power_kw")[m] == pytest.approx(p_whr, rel=1e-6)
    assert col(res, "p_electrical_alternator_kw")[m] == pytest.approx(demand - p_whr, rel=1e-6)
    assert col(res, "p_whr_crank_kw")[m] == pytest.approx(0.0, abs=0.0)
    assert res.summary["e_whr_electrical_kwh"] == pytest.approx(res.summary["e_whr_kwh"], rel=1e-12)
    cl = res.checks["energy_closure"]
    assert cl["passed"]
    assert abs(cl["components"]["electrical"]["residual_kwh"]) < 1e-9
    _, res0 = run(components=el)
    assert res.summary["fuel_g"] < res0.summary["fuel_g"]


def test_electrical_delivery_without_an_electrical_system_is_refused():
    veh = synthetic_vehicle(whr={"unit": "u", "kind": "orc", "delivery": "electrical"})
    inp = synthetic_inputs({"c": flat(3000.0)}, vehicle=veh)
    inp.whr_tables = whr_tables("electrical", 1.0)
    with pytest.raises(ValueError, match="electrical-system"):
        simulate_run(inp, RunSpec("m", "long-haul", "c", "reference"))


def test_vehicle_without_whr_passes_the_null_tables(base):
    _, res = base
    comps = res.extra["components"]
    assert not comps.infos
    assert float(np.abs(comps.whr.ex_q).max()) == 0.0
