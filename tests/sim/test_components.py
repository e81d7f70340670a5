"""Components with state in the step loop: the electrical system (seed §4.3.4).

Expected values are derived independently: seed Eq. 12 by hand, the alternator's crank power by today's
auxiliary model (:class:`pipeline.models.auxiliaries.AlternatorAuxiliary`), the SOC path by integrating the
modal battery current, the energy chain by conservation.
"""
from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pandas as pd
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
        op = (0.5, 10.0, 0.0, w, 200.0, 1.0, 1.0, math.nan, -300.0, 0.0, 0.0)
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
        op = (0.5, 10.0, 0.0, w, 200.0, 1.0, 1.0, math.nan, -300.0, 0.0, 0.0)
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
    n_alt = m["engine_speed_rpm"].to_numpy() * inp.alternator["pulley_ratio"]
    cap = inp.alternator_map.output_capacity_w(n_alt)
    belt = inp.alternator["belt_efficiency"]
    crank_at_cap = inp.alternator_map.mechanical_power_w(n_alt, cap) / belt
    engaged = st[:, K.C_GEAR] > 0.5
    w = 0.5 * (st[:, K.C_WE1] + st[:, K.C_WE2])
    # the motoring margin from the step row: drag torque less drivetrain torque, auxiliaries and engine inertia
    margin = st[:, K.C_TDRAG] - st[:, K.C_TOUT] - (st[:, K.C_PAUX] + st[:, K.C_PINE]) / w
    overrun = engaged & ((st[:, K.C_PBRAKE] > 0.0) | (margin * w >= crank_at_cap))
    traction = engaged & (st[:, K.C_TOUT] > 0.0)
    p_alt = m["p_electrical_alternator_kw"].to_numpy() * 1e3
    p_b = m["p_electrical_battery_kw"].to_numpy() * 1e3
    soc0 = np.r_[0.75, m["soc_percent"].to_numpy()[:-1] / 100.0]   # SOC at the start of each step
    demand = r.extra["components"].infos[0].demand_w
    # braking, or a margin that covers the alternator at capacity, below the SOC ceiling: the alternator
    # charges beyond the demand, the battery takes it
    charging = overrun & (soc0 < 0.9 - 1e-3) & (cap > demand + 10.0)
    assert charging.sum() > 50
    assert (p_alt[charging] > demand + 1.0).all() and (p_b[charging] > 1.0).all()
    # at its capacity, unless the battery's acceptance (charge power limit, SOC ceiling) is smaller
    assert np.all((np.abs(p_alt[charging] - cap[charging]) < 1e-6) | (p_b[charging] >= 2500.0 - 1e-6)
                  | (soc0[charging] > 0.85))
    # charging with braking energy only: wherever the alternator delivers more than the demand above the
    # traction recharge threshold (soc_initial), the engine is on its motoring curve (fuel cut-off) -- within
    # the partial-charging offset of 1e-6 N m
    beyond = engaged & (p_alt > demand + 1.0) & (soc0 >= 0.75)
    assert beyond.sum() > 50
    assert np.all(st[beyond, K.C_TFC] <= st[beyond, K.C_TDRAG] + 2e-6 * (1.0 + np.abs(st[beyond, K.C_TDRAG])))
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


# --- the smart strategy's overrun criterion and the alternator clutch, one step by hand ------------------------

ALT_STD_POINTS = Path(__file__).resolve().parents[2] / "inputs" / "alternators" / "alt-std" / "iso8854_points.csv"


def _iso_loss_at(alt_rpm):
    """Loss points (P_el, P_mech - P_el) [W] of the raw ISO 8854 file at a measured alternator speed, with the
    zero-current node: the loss is held constant below the lowest measured current (the map's documented clamp)."""
    pts = pd.read_csv(ALT_STD_POINTS, comment="#")
    p = pts[pts.alternator_speed_rpm == alt_rpm].sort_values("current_a")
    p_el = (p.current_a * p.voltage_v).to_numpy()
    p_mech = (p.input_torque_nm * alt_rpm * math.pi / 30.0).to_numpy()
    loss = p_mech - p_el
    return np.r_[0.0, p_el], np.r_[loss[0], loss]


def _smart_cp(inputs, clutch):
    inp = _electrical_vehicle(inputs, constant_power_w=1000.0, alternator={"strategy": "smart", "clutch": clutch},
                              battery={"capacity_ah": 100.0, "soc_initial": 0.75, "soc_min": 0.5, "soc_max": 0.9,
                                       "open_circuit_voltage_v": 25.6, "internal_resistance_ohm": 0.01,
                                       "max_charge_power_w": 5000.0, "max_discharge_power_w": 5000.0},
                              strategy={"traction_battery_share_soc": [0.6, 0.7], "recharge_below_soc": 0.55})
    comps = build_components(inp.vehicle, "long-haul", 0.0, inp.alternator_map, inp.alternator, K.N_COL)
    return comps


def _step(comps, margin, p_brake=0.0, engaged=1.0, rpm=1000.0, motoring_solve=0.0):
    w = rpm * 2 * math.pi / 60
    op = (0.5, 8.0, -0.5, w, -300.0, 1.0, engaged, math.nan, margin, p_brake, motoring_solve)
    pc, pb, outs, st = CM.electrical_step(comps.cpar[0], comps.ctab, comps.cst[0], op, 0.0)
    return w, pc, outs


@pytest.mark.parametrize("clutch", [False, True])
def test_smart_alternator_charges_only_what_the_engine_in_fuel_cut_off_gives(example_inputs, clutch):
    """Engine at 1000 rpm, alternator (alt-std, pulley 3, V-belt 0.95) at 3000 rpm, a measured speed of the
    ISO 8854 file: capacity 28 V x 85.5 A = 2394 W, crankshaft power there 13.807 N m x 3000 rpm / 0.95.  SOC
    0.75 above the traction share ramp [0.6, 0.7]: in traction the battery carries the whole 1000 W demand."""
    comps = _smart_cp(example_inputs, clutch)
    p_el, loss = _iso_loss_at(3000.0)
    cap = 28.0 * 85.5
    crank_cap = 13.807 * 3000.0 * math.pi / 30.0 / 0.95
    assert p_el[-1] == pytest.approx(cap) and p_el[-1] + loss[-1] == pytest.approx(crank_cap * 0.95)
    # the margin covers the alternator at capacity: fuel cut-off with it at capacity
    w, pc, outs = _step(comps, 6000.0 / (1000.0 * 2 * math.pi / 60))
    assert outs[1] == pytest.approx(cap, rel=1e-9) and pc == pytest.approx(crank_cap, rel=1e-9)
    assert outs[2] == pytest.approx(cap - 1000.0, rel=1e-9)          # the battery takes the surplus
    # braking (friction brakes at work): at capacity whatever the margin
    w, pc, outs = _step(comps, -50.0, p_brake=20000.0)
    assert outs[1] == pytest.approx(cap, rel=1e-9)
    # a margin of 2000 W at the crankshaft: the alternator takes that (plus 1e-6 N m), the engine stays in
    # cut-off; electrical output from the inverse of P_in = P_el + P_loss on the measured points by hand
    m = 2000.0 / (1000.0 * 2 * math.pi / 60)
    w, pc, outs = _step(comps, m)
    target_in = (m + CM.PARTIAL_CHARGE_MARGIN_NM) * w * 0.95
    assert pc == pytest.approx((m + 1e-6) * w, rel=1e-12)
    assert outs[1] == pytest.approx(float(np.interp(target_in, p_el + loss, p_el)), rel=1e-9)
    assert 1000.0 < outs[1] < cap
    # the engine fires (negative margin): no charging beyond the traction rule; the battery carries the demand,
    # the alternator delivers nothing and draws its zero-current loss -- the loss at the lowest measured current
    # (23.8 A) held constant down to zero -- unless the clutch decouples it
    idle_crank = (3.487 * 3000.0 * math.pi / 30.0 - 28.0 * 23.8) / 0.95
    assert loss[0] / 0.95 == pytest.approx(idle_crank)
    w, pc, outs = _step(comps, -20.0)
    assert outs[1] == 0.0 and outs[2] == pytest.approx(-1000.0)
    assert pc == (0.0 if clutch else pytest.approx(idle_crank, rel=1e-9))
    # a margin too small for any current (100 W < the zero-current loss): coupled, drawing that loss
    w, pc, outs = _step(comps, 100.0 / (1000.0 * 2 * math.pi / 60))
    assert outs[1] == 0.0 and pc == pytest.approx(idle_crank, rel=1e-9)
    # engine running disengaged (a stop), SOC above the recharge threshold: the battery supplies the demand
    w, pc, outs = _step(comps, 0.0, engaged=0.0)
    assert outs[1] == 0.0 and pc == (0.0 if clutch else pytest.approx(idle_crank, rel=1e-9))


def test_smart_alternator_in_the_motoring_point_solve(example_inputs):
    """Inside the motoring-point solve the smart alternators run at capacity whenever the margin is positive
    (28 V x 85.5 A = 2394 W at 3000 rpm, crankshaft 13.807 N m x 3000 rpm / 0.95, as above); within
    PARTIAL_CHARGE_MARGIN_NM below the margin that covers this crank power -- where the solve's root lies, its
    excess torque below the 1e-7 N m acceptance -- the partial rule also gives the capacity, so the operating
    point evaluated outside the solve at the root's acceleration is the same."""
    comps = _smart_cp(example_inputs, False)
    cap = 28.0 * 85.5
    crank_cap = 13.807 * 3000.0 * math.pi / 30.0 / 0.95
    w = 1000.0 * 2 * math.pi / 60
    for m in (2000.0 / w, 0.5 * crank_cap / w, 1e-3):
        _w, pc, outs = _step(comps, m, motoring_solve=1.0)
        assert outs[1] == pytest.approx(cap, rel=1e-9) and pc == pytest.approx(crank_cap, rel=1e-9)
        _w, pc0, outs0 = _step(comps, m)
        if m > 1.0:  # partial charging (a margin of 1e-3 N m is below the zero-current loss)
            assert outs0[1] < cap and pc0 == pytest.approx((m + 1e-6) * w, rel=1e-12)
    for below in (0.0, 5e-8, 0.9e-6):
        m = crank_cap / w - below
        _w, pc, outs = _step(comps, m, motoring_solve=1.0)
        _w, pc0, outs0 = _step(comps, m)
        assert outs0[1] == pytest.approx(cap, rel=1e-12) and pc0 == pytest.approx(crank_cap, rel=1e-12)
        assert (pc0, outs0[1], outs0[2]) == (pc, outs[1], outs[2])
    # no effect where the engine fires or the drivetrain is open
    for m, engaged in ((-20.0, 1.0), (0.0, 0.0)):
        assert _step(comps, m, engaged=engaged, motoring_solve=1.0)[1:] == _step(comps, m, engaged=engaged)[1:]


def test_alternator_output_for_input_inverts_the_crank_power(example_inputs):
    """The inverse used for partial charging, against the forward map, at measured and unmeasured speeds."""
    comps = _smart_cp(example_inputs, False)
    cp, tab = comps.cpar[0], comps.ctab
    for n_alt in (1500.0, 1800.0, 2400.0, 3000.0, 4500.0, 7000.0):
        for p in (10.0, 300.0, 900.0, 1600.0, 2300.0, 2800.0):
            c = CM.alternator_crank_power(cp, tab, n_alt, p)
            assert c == pytest.approx(float(example_inputs.alternator_map.mechanical_power_w(n_alt, p)) / 0.95,
                                      rel=1e-12)
            assert CM.alternator_output_for_crank_power(cp, tab, n_alt, c) == pytest.approx(p, rel=1e-9)
        assert CM.alternator_output_for_crank_power(cp, tab, n_alt, 0.5 * CM.alternator_crank_power(
            cp, tab, n_alt, 0.0)) == 0.0


def test_component_outputs_must_tile_their_columns():
    """Every step row is written whole only if each component writes its CP_NOUT outputs into its own modal
    columns, one component after the other (the loop's buffer is not zeroed): a set that breaks this is
    refused when it is built."""
    from pipeline.sim.component_setup import ComponentSet

    spec = {"components": [{"type": "electrical-system", "name": "el", "constant_power_w": 500.0}]}
    good = build_components(spec, "long-haul", first_column=K.N_COL)
    assert good.n_columns == len(CM.ELECTRICAL_OUTPUTS) == int(good.cpar[0, CM.CP_NOUT])
    for col, nout in ((K.N_COL + 1, len(CM.ELECTRICAL_OUTPUTS)), (K.N_COL, len(CM.ELECTRICAL_OUTPUTS) - 1)):
        cpar = good.cpar.copy()
        cpar[0, CM.CP_COL], cpar[0, CM.CP_NOUT] = col, nout
        with pytest.raises(ValueError, match="'el'"):
            ComponentSet(cpar, good.ctab, good.cst, good.infos, good.whr)
