"""Components with state in the step loop: the electrical system (seed §4.3.4).

Expected values are derived independently: seed Eq. 12 by hand, the alternator's crank power by today's
auxiliary model (:class:`pipeline.models.auxiliaries.AlternatorAuxiliary`), the SOC path by integrating the
modal battery current, the energy chain by conservation.
"""
from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from pipeline.models.auxiliaries import AlternatorAuxiliary
from pipeline.sim import components as CM
from pipeline.sim import kernel as K
from pipeline.sim.component_setup import (SOC_BALANCE_TOLERANCE, build_components, consumer_demand_w)
from pipeline.sim.core import run_specs, simulate_run
from pipeline.sim.mission import energy_closure_check, energy_terms_kwh

U0, RI = 25.6, 0.02


def test_battery_current_is_seed_equation_12_by_hand():
    # charging 1000 W at the terminals: 1000 = 25.6 I + 0.02 I^2 -> I = (-25.6 + sqrt(25.6^2 + 80)) / 0.04
    i = CM.battery_current(1000.0, U0, RI)
    assert i == pytest.approx((-25.6 + math.sqrt(655.36 + 80.0)) / 0.04, rel=1e-12)
    assert i == pytest.approx(37.938, abs=1e-3)
    # cell power = terminal power - I^2 R (charging), terminal = cell - I^2 R (discharging)
    assert U0 * i == pytest.approx(1000.0 - RI * i * i, rel=1e-12)
    j = CM.battery_current(-1000.0, U0, RI)
    assert j < 0 and U0 * -j == pytest.approx(1000.0 + RI * j * j, rel=1e-12)
    assert CM.battery_current(500.0, U0, 0.0) == pytest.approx(500.0 / U0)


def test_battery_limits_keep_the_soc_window():
    q = 100.0 * 3600.0
    p_ch, p_dis = CM.battery_limits(0.895, 1.0, q, 0.6, 0.9, U0, RI, 1e9, 1e9)
    i_max = 0.005 * q / 1.0        # 1800 A to reach 0.9 within 1 s
    assert p_ch == pytest.approx(U0 * i_max + RI * i_max ** 2)
    # discharge limited by the maximum-power point U0^2 / (4 R) = 8192 W
    assert p_dis == pytest.approx(U0 ** 2 / (4 * RI))
    p_ch, p_dis = CM.battery_limits(0.75, 0.5, q, 0.6, 0.9, U0, RI, 2000.0, 1500.0)
    assert (p_ch, p_dis) == (2000.0, 1500.0)


def test_consumer_list_is_quantity_times_power_times_usage():
    # seed Table 1, bulbs: low beam 2 x 70 W x 50 % = 70 W, high beam 2 x 70 x 25 % = 35 W, fog 2 x 70 x 5 % = 7 W
    spec = {"constant_power_w": 300.0, "consumers": [
        {"name": "low", "quantity": 2, "power_w": 70.0, "usage": 0.5},
        {"name": "high", "quantity": 2, "power_w": 70.0, "usage": {"long-haul": 0.25, "default": 0.1}},
        {"name": "fog", "quantity": 2, "power_w": 70.0, "usage": 0.05}]}
    assert consumer_demand_w(spec, "long-haul") == pytest.approx(300 + 70 + 35 + 7)
    assert consumer_demand_w(spec, "urban-delivery") == pytest.approx(300 + 70 + 14 + 7)


def _electrical_vehicle(inputs, **spec):
    v = copy.deepcopy(inputs.vehicle)
    v["auxiliaries"] = [a for a in v["auxiliaries"] if a["type"] != "alternator"]
    v["components"] = [{"type": "electrical-system", "name": "electrical", **spec}]
    out = copy.copy(inputs)
    out.vehicle = v
    return out


def test_alternator_crank_power_equals_the_auxiliary_model(example_inputs):
    """Without battery, a constant demand costs the crank power of today's alternator auxiliary (ISO 8854 map,
    capacity cap, belt) at every engine speed."""
    inp = _electrical_vehicle(example_inputs, constant_power_w=1300.0)
    comps = build_components(inp.vehicle, "long-haul", 0.0, inp.alternator_map, inp.alternator, K.N_COL)
    aux = AlternatorAuxiliary("alt", 1300.0, inp.alternator_map, inp.alternator["pulley_ratio"],
                              inp.alternator["belt_efficiency"])
    for rpm in (500.0, 600.0, 733.3, 1000.0, 1234.5, 1800.0, 2500.0):
        w = rpm * 2 * math.pi / 60
        op = (0.5, 10.0, 0.0, w, 200.0, 1.0, 1.0, math.nan)
        pc, pb, outs, st = CM.electrical_step(comps.cpar[0], comps.ctab, comps.cst[0], op, 0.0)
        assert pc == pytest.approx(float(aux._crank_power(rpm)), rel=1e-12)
        # a demand above the capacity is reported, not dropped
        assert outs[6] == pytest.approx(1300.0 - float(aux.supplied_power_w(rpm)), abs=1e-9)


def test_several_alternators_share_the_output(example_inputs):
    """``alternator.count: 3``: three machines of the vehicle's type each deliver a third of the demand, so the
    crank power is three times one alternator's (today's auxiliary model) at a third of the demand, and the
    capacity three times one machine's."""
    inp = _electrical_vehicle(example_inputs, constant_power_w=4800.0, alternator={"count": 3})
    comps = build_components(inp.vehicle, "long-haul", 0.0, inp.alternator_map, inp.alternator, K.N_COL)
    one = AlternatorAuxiliary("alt", 1600.0, inp.alternator_map, inp.alternator["pulley_ratio"],
                              inp.alternator["belt_efficiency"])
    for rpm in (600.0, 733.3, 1000.0, 1234.5, 1800.0):
        w = rpm * 2 * math.pi / 60
        op = (0.5, 10.0, 0.0, w, 200.0, 1.0, 1.0, math.nan)
        pc, pb, outs, st = CM.electrical_step(comps.cpar[0], comps.ctab, comps.cst[0], op, 0.0)
        cap_one = float(inp.alternator_map.output_capacity_w(rpm * inp.alternator["pulley_ratio"]))
        if 1600.0 <= cap_one:
            assert pc == pytest.approx(3.0 * float(one._crank_power(rpm)), rel=1e-12)
            assert outs[6] == 0.0
        else:  # above three machines' capacity: the shortfall is 4800 W - 3 x one machine's capacity
            assert outs[1] == pytest.approx(3.0 * cap_one, rel=1e-12)
            assert outs[6] == pytest.approx(4800.0 - 3.0 * cap_one, rel=1e-12)


def _long_haul(inputs):
    return [s for s in run_specs(inputs.vehicle) if s.mission_profile == "long-haul"][0]


def test_constant_demand_without_battery_equals_the_alternator_auxiliary(example_inputs):
    """A mission with the electrical system (constant demand below the alternator capacity, no battery) gives
    the crank power of the same demand as today's alternator auxiliary at every step with the same operating
    point, and the same fuel within the simulation's round-off sensitivity: the two add the same powers in
    another order (the auxiliary's speed table sums them before the loop), a 1e-14 N m difference of the
    engine torque that moves a gear-shift instant here and there (about 0.05 % of the mission fuel)."""
    spec = _long_haul(example_inputs)
    base = copy.copy(example_inputs)
    base.vehicle = copy.deepcopy(example_inputs.vehicle)
    for a in base.vehicle["auxiliaries"]:
        if a["type"] == "alternator":
            a["electrical_power_w"] = 700.0
    r0 = simulate_run(base, spec)
    r1 = simulate_run(_electrical_vehicle(example_inputs, constant_power_w=700.0), spec)
    assert r0.summary["alternator_unsupplied_kwh"] == 0.0 and r1.summary["e_electrical_unsupplied_kwh"] == 0.0
    assert r1.summary["fc_g_per_km"] == pytest.approx(r0.summary["fc_g_per_km"], rel=2e-3)
    m0, m1 = r0.modal_frame(), r1.modal_frame()
    n = min(len(m0), len(m1))
    same = ((np.abs(m0["engine_speed_rpm"].to_numpy()[:n] - m1["engine_speed_rpm"].to_numpy()[:n]) < 1e-9)
            & (m0["engine_on"].to_numpy()[:n] == m1["engine_on"].to_numpy()[:n]))
    assert same.sum() > 100
    alt0 = m0["p_aux_electrical_system_kw"].to_numpy()[:n][same]
    assert np.allclose(m1["p_electrical_kw"].to_numpy()[:n][same], alt0, rtol=1e-9, atol=1e-12)
    assert r1.checks["energy_closure"]["passed"]


@pytest.fixture(scope="module")
def smart_run(example_inputs):
    inp = _electrical_vehicle(example_inputs, constant_power_w=1000.0, alternator={"strategy": "smart"},
                              battery={"capacity_ah": 60.0, "soc_initial": 0.75, "soc_min": 0.6, "soc_max": 0.9,
                                       "internal_resistance_table": [[0.5, 0.03], [0.9, 0.015]],
                                       "open_circuit_voltage_table": [[0.5, 24.8], [0.9, 25.9]],
                                       "max_charge_power_w": 2500.0, "max_discharge_power_w": 2500.0})
    return inp, simulate_run(inp, _long_haul(inp))


def test_soc_change_is_the_integrated_battery_current_with_equation_12(smart_run):
    _, r = smart_run
    m = r.modal_frame()
    dt = m["dt_s"].to_numpy()
    soc = np.r_[75.0, m["soc_percent"].to_numpy()] / 100.0
    p_b = m["p_electrical_battery_kw"].to_numpy() * 1e3
    # current from the terminal power by seed Eq. 12 with OCV and resistance at the step's start SOC
    u0 = np.interp(soc[:-1], [0.5, 0.9], [24.8, 25.9])
    ri = np.interp(soc[:-1], [0.5, 0.9], [0.03, 0.015])
    disc = u0 ** 2 + 4 * ri * p_b
    i = (-u0 + np.sqrt(disc)) / (2 * ri)
    assert np.allclose(m["i_electrical_battery_a"].to_numpy(), i, rtol=1e-9, atol=1e-9)
    # losses I^2 R, and the SOC path is the integral of the current over the capacity
    assert np.allclose(m["p_electrical_battery_loss_kw"].to_numpy() * 1e3, ri * i ** 2, rtol=1e-9, atol=1e-9)
    assert soc[-1] - soc[0] == pytest.approx(np.sum(i * dt) / (60.0 * 3600.0), rel=1e-9, abs=1e-12)
    assert soc.min() >= 0.6 - 1e-12 and soc.max() <= 0.9 + 1e-12
    # the battery worked: charged in overrun, discharged in traction
    assert (p_b > 1.0).any() and (p_b < -1.0).any()


def test_smart_alternator_charges_in_overrun_and_relieves_the_engine_in_traction(smart_run):
    inp, r = smart_run
    m = r.modal_frame()
    st = r.steps
    cap = inp.alternator_map.output_capacity_w(m["engine_speed_rpm"].to_numpy() * inp.alternator["pulley_ratio"])
    overrun = (st[:, K.C_GEAR] > 0.5) & (st[:, K.C_TOUT] < 0.0)
    traction = (st[:, K.C_GEAR] > 0.5) & (st[:, K.C_TOUT] > 0.0)
    p_alt = m["p_electrical_alternator_kw"].to_numpy() * 1e3
    p_b = m["p_electrical_battery_kw"].to_numpy() * 1e3
    soc0 = np.r_[0.75, m["soc_percent"].to_numpy()[:-1] / 100.0]   # SOC at the start of each step
    demand = r.extra["components"].infos[0].demand_w
    # overrun below the SOC ceiling: the alternator charges beyond the demand, the battery takes it
    charging = overrun & (soc0 < 0.9 - 1e-3) & (cap > demand + 10.0)
    assert charging.sum() > 50
    assert (p_alt[charging] > demand + 1.0).all() and (p_b[charging] > 1.0).all()
    # at its capacity, unless the battery's acceptance (charge power limit, SOC ceiling) is smaller
    assert np.all((np.abs(p_alt[charging] - cap[charging]) < 1e-6) | (p_b[charging] >= 2500.0 - 1e-6)
                  | (soc0[charging] > 0.85))
    # traction with the SOC at or above the top of the share ramp (default [soc_initial, soc_max]): the
    # battery carries the whole demand, the engine drives only the alternator's idle loss
    full = traction & (soc0 >= 0.9 - 1e-12)
    part = traction & (soc0 > 0.75 + 1e-3) & (soc0 < 0.9 - 1e-3)
    assert np.allclose(p_alt[full], 0.0) if full.any() else True
    assert part.sum() > 10
    assert (p_alt[part] < demand - 1.0).all() and (p_b[part] < -1.0).all()


def test_energy_closes_with_the_battery_and_the_check_can_fail(smart_run):
    _, r = smart_run
    ch = r.checks["energy_closure"]
    assert ch["passed"] and abs(ch["relative_to_positive_engine_work"]) < 1e-9
    assert r.checks["energy_balance"]["passed"] and r.checks["passed"]
    comps = r.extra["components"]
    # a battery that gained energy without the engine paying for it: the closure fails
    steps = r.steps.copy()
    c = comps.infos[0].first_col
    steps[:, c + 5] += np.linspace(0.0, 0.2, len(steps))
    bad = energy_closure_check(comps, steps, energy_terms_kwh(steps) | {"e_components_kwh": 0.0})
    assert not bad["passed"]


def test_charge_balance_iterate_or_correct(example_inputs, smart_run):
    inp, r = smart_run
    s = r.summary
    assert s["charge_balance_method"] == "fuel-correction"
    # the Willans correction is the fuel of the stored energy difference at the engine's marginal rate
    k = r.extra["engine_line_g_per_j"]
    expect = -k * s["charge_balance_traction_share"] * s["e_electrical_battery_stored_kwh"] * 3.6e6 / \
        s["charge_balance_efficiency"]
    assert s["fc_charge_balance_correction_g"] == pytest.approx(expect, rel=1e-12)
    assert np.sign(s["fc_charge_balance_correction_g"]) == -np.sign(s["delta_soc_percent"])
    it = copy.copy(inp)
    it.vehicle = copy.deepcopy(inp.vehicle)
    it.vehicle["components"][0]["charge_balance"] = "iterate"
    ri = simulate_run(it, _long_haul(it))
    si = ri.summary
    assert si["charge_balance_method"] == "iterate"
    assert abs(si["delta_soc_percent"]) <= 100 * SOC_BALANCE_TOLERANCE or si["fc_charge_balance_correction_g"] != 0
    if abs(si["delta_soc_percent"]) <= 100 * SOC_BALANCE_TOLERANCE:
        assert si["fc_charge_balance_correction_g"] == 0.0
    # both ways of balancing the charge give the same fuel within the correction's own size
    assert si["fc_g_per_km"] == pytest.approx(s["fc_g_per_km"], rel=2e-3)
