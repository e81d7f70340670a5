"""Alternator map from ISO 8854:2012 §5.6 points (seed §4.3.4.1)."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pipeline.models.alternator import AlternatorMap, fit_alternator_map, iso8854_efficiency

EXACT = 1e-12


def iso_points():
    """9 ISO 8854-like points: 3 speeds x 3 currents at 28 V; torques chosen so that 0 < eta < 1."""
    rows = []
    torque = {2000: (9.0, 16.0, 24.0), 4000: (3.5, 7.5, 11.0), 6000: (4.5, 8.0, 12.0)}
    for n, tq in torque.items():
        for i, t in zip((40.0, 80.0, 120.0), tq):
            rows.append({"alternator_speed_rpm": float(n), "current_a": i, "voltage_v": 28.0,
                         "input_torque_nm": t})
    return pd.DataFrame(rows)


def test_efficiency_hand_value():
    # 80 A * 28 V = 2240 W; 7.5 N·m * 2*pi*4000/60 rad/s = 1000*pi W -> eta = 2240/(1000 pi) = 0.713014
    assert float(iso8854_efficiency(4000.0, 80.0, 28.0, 7.5)) == pytest.approx(2240.0 / (1000.0 * np.pi), rel=EXACT)
    assert float(iso8854_efficiency(4000.0, 80.0, 28.0, 7.5)) == pytest.approx(0.713014, abs=1e-6)


def test_measured_points_reproduced_and_flagged():
    pts = iso_points()
    amap, frame = fit_alternator_map(pts)
    p_el = pts["current_a"] * pts["voltage_v"]
    p_mech = pts["input_torque_nm"] * pts["alternator_speed_rpm"] * 2 * np.pi / 60
    assert amap.mechanical_power_w(pts["alternator_speed_rpm"], p_el) == pytest.approx(p_mech.to_numpy(), rel=EXACT)
    meas = frame[frame["measured"]]
    assert len(meas) == 9
    # efficiency column at the ISO points = U*I/(T*omega)
    expected = dict(zip(zip(pts["alternator_speed_rpm"], p_el), p_el / p_mech))
    for r in meas.itertuples():
        assert r.efficiency == pytest.approx(expected[(r.alternator_speed_rpm, r.electrical_power_w)], rel=EXACT)
    # grid: 3 speeds x (0 W + 3 electrical powers)
    assert len(frame) == 12
    assert ((frame["efficiency"] > 0) & (frame["efficiency"] < 1))[frame["electrical_power_w"] > 0].all()
    assert (frame.loc[frame["electrical_power_w"] == 0, "efficiency"] == 0).all()


def loss(n, t, i):
    return t * n * 2 * np.pi / 60 - i * 28.0


def test_interpolation_and_clamping_rules():
    amap, _ = fit_alternator_map(iso_points())
    # at 4000 rpm between 1120 W (40 A) and 2240 W (80 A): loss linear in P_el -> mean of the two losses
    mid = (loss(4000, 3.5, 40) + loss(4000, 7.5, 80)) / 2
    assert float(amap.mechanical_power_w(4000.0, 1680.0)) == pytest.approx(1680.0 + mid, rel=EXACT)
    # below the lowest measured power the loss is held: P_el = 0 -> P_mech = loss at 40 A
    assert float(amap.mechanical_power_w(4000.0, 0.0)) == pytest.approx(loss(4000, 3.5, 40), rel=EXACT)
    # above the highest: loss of 120 A held
    assert float(amap.mechanical_power_w(4000.0, 4000.0)) == pytest.approx(4000.0 + loss(4000, 11.0, 120), rel=EXACT)
    # between speeds: linear in speed at fixed P_el (3000 rpm = mean of 2000 and 4000 rpm)
    m = (loss(2000, 16.0, 80) + loss(4000, 7.5, 80)) / 2
    assert float(amap.mechanical_power_w(3000.0, 2240.0)) == pytest.approx(2240.0 + m, rel=EXACT)
    # beyond the measured speeds: clamped at 6000 rpm
    assert float(amap.mechanical_power_w(9000.0, 2240.0)) == pytest.approx(2240.0 + loss(6000, 8.0, 80), rel=EXACT)
    assert "clamp" in repr(amap)


def test_round_trip_through_frame():
    amap, frame = fit_alternator_map(iso_points())
    again = AlternatorMap.from_frame(frame)
    q_n = np.array([1500.0, 2500.0, 5000.0, 7000.0])
    q_p = np.array([0.0, 1500.0, 3000.0, 3500.0])
    assert again.mechanical_power_w(q_n, q_p) == pytest.approx(amap.mechanical_power_w(q_n, q_p), rel=1e-12)
    with pytest.raises(ValueError):
        AlternatorMap.from_frame(frame.iloc[:-1])


# ------------------------------------------------------------------------------------------ output capacity
def test_capacity_is_the_highest_measured_output_per_speed():
    # ISO points at 28 V: the highest current of every speed is 120 A -> 3360 W at 2000, 4000 and 6000 rpm
    pts = iso_points()
    pts.loc[pts["alternator_speed_rpm"] == 2000.0, "current_a"] = [30.0, 60.0, 90.0]   # 2520 W at 2000 rpm
    amap, frame = fit_alternator_map(pts)
    assert amap.output_capacity_w([2000.0, 4000.0, 6000.0]).tolist() == pytest.approx([2520.0, 3360.0, 3360.0],
                                                                                       rel=EXACT)
    # linear between measured speeds (3000 rpm: mean of 2520 and 3360 W), held beyond them
    assert float(amap.output_capacity_w(3000.0)) == pytest.approx(2940.0, rel=EXACT)
    assert float(amap.output_capacity_w(1000.0)) == pytest.approx(2520.0, rel=EXACT)
    assert float(amap.output_capacity_w(9000.0)) == pytest.approx(3360.0, rel=EXACT)
    # the artifact rows carry it (measured points), so the simulation's map has the same capacity
    again = AlternatorMap.from_frame(frame)
    assert again.output_capacity_w([2000.0, 3000.0]).tolist() == pytest.approx([2520.0, 2940.0], rel=EXACT)
    assert "capacity 2520..3360 W" in repr(again)


def test_demand_above_capacity_is_capped_at_the_measured_full_output():
    from pipeline.models.auxiliaries import AlternatorAuxiliary, AuxState

    # a 28 V / 120 A machine (3.36 kW) asked for 20 kW: it delivers its maximum, and the crank power is the
    # measured input at 120 A: T * omega / belt (4000 rpm: 11.0 N·m * 2*pi*4000/60 = 4607.7 W)
    amap, _ = fit_alternator_map(iso_points())
    alt = AlternatorAuxiliary("es", 20000.0, amap, pulley_ratio=2.0, belt_efficiency=0.95)
    n_eng = np.array([1000.0, 2000.0, 3000.0])           # alternator at 2000, 4000, 6000 rpm
    p_mech_120a = np.array([24.0 * 2000, 11.0 * 4000, 12.0 * 6000]) * 2 * np.pi / 60
    assert alt.supplied_power_w(n_eng).tolist() == pytest.approx([3360.0] * 3, rel=EXACT)
    assert alt.capped(n_eng).all()
    crank = alt.mechanical_power_w(AuxState(n_eng))
    assert crank == pytest.approx(p_mech_120a / 0.95, rel=EXACT)
    # efficiency at the alternator shaft = measured efficiency at full output, not ~0.87 at 20 kW
    assert (3360.0 / (crank * 0.95)) == pytest.approx(3360.0 / p_mech_120a, rel=EXACT)
    # a demand within the capacity is not touched
    small = AlternatorAuxiliary("es", 1000.0, amap, pulley_ratio=2.0, belt_efficiency=0.95)
    assert not small.capped(n_eng).any()
    assert small.supplied_power_w(n_eng).tolist() == [1000.0] * 3


def test_loop_table_follows_the_capped_model():
    from pipeline.models.auxiliaries import AlternatorAuxiliary, AuxState

    # capacity 2520 W at 2000 rpm rising to 3360 W at 4000 rpm; a 3000 W demand is capped below 3143 rpm
    # (alternator), i.e. below 1571 engine rpm at ratio 2: the table must follow the bent curve there
    pts = iso_points()
    pts.loc[pts["alternator_speed_rpm"] == 2000.0, "current_a"] = [30.0, 60.0, 90.0]
    amap, _ = fit_alternator_map(pts)
    alt = AlternatorAuxiliary("es", 3000.0, amap, 2.0, 0.95, speed_breakpoints_rpm=amap.speeds_rpm)
    n_tab, p_tab = alt.speed_table(300.0, 3000.0)
    n = np.linspace(400.0, 2900.0, 2001)
    direct = alt.mechanical_power_w(AuxState(n))
    np.testing.assert_allclose(np.interp(n, n_tab, p_tab), direct, rtol=1e-7)
    crossing = (2000.0 + (3000.0 - 2520.0) / (3360.0 - 2520.0) * 2000.0) / 2.0
    assert alt.capped(np.array([crossing - 1.0])).all() and not alt.capped(np.array([crossing + 1.0])).any()


def _bisect_one_by_one(power, speeds, capped, tolerance):
    """The refinement's definition, one interval after the other: split an interval touching the capped range
    at its midpoint while the chord misses the power there by more than ``tolerance`` (relative)."""
    pts, i = [float(s) for s in speeds], 0
    while i < len(pts) - 1:
        a, b = pts[i], pts[i + 1]
        m = 0.5 * (a + b)
        if any(bool(capped(np.array(x))) for x in (m, a, b)):
            pa, pb, pm = (float(power(np.array(x))) for x in (a, b, m))
            if abs(pm - 0.5 * (pa + pb)) > tolerance * max(1.0, abs(pm)):
                pts.insert(i + 1, m)
                continue
        i += 1
    return np.asarray(pts)


@pytest.mark.parametrize("demand_w", [3000.0, 20000.0])
def test_loop_table_refinement_equals_bisecting_interval_by_interval(demand_w):
    from pipeline.models.auxiliaries import TABLE_TOLERANCE, AlternatorAuxiliary, _refine_table

    pts = iso_points()
    pts.loc[pts["alternator_speed_rpm"] == 2000.0, "current_a"] = [30.0, 60.0, 90.0]
    amap, _ = fit_alternator_map(pts)
    alt = AlternatorAuxiliary("es", demand_w, amap, 2.0, 0.95)
    start = np.unique(np.r_[np.linspace(300.0, 3000.0, 67), alt._capacity_breakpoints_rpm()].clip(300.0, 3000.0))
    want = _bisect_one_by_one(alt._crank_power, start, alt.capped, TABLE_TOLERANCE)
    got = _refine_table(alt._crank_power, start, alt.capped)
    assert want.size > start.size + 50  # the capped range is really refined
    np.testing.assert_array_equal(got, want)
    # a cap on the table size keeps that many points, all of them from the full refinement
    capped_table = _refine_table(alt._crank_power, start, alt.capped, max_points=start.size + 20)
    assert capped_table.size == start.size + 20 and set(capped_table) <= set(want)
    assert np.all(np.diff(capped_table) > 0)


def test_alternator_drive_defaults_are_the_schemas():
    """One default for the alternator drive: the simulation's constants equal ``schemas/alternator.schema.yaml``."""
    import yaml
    from pathlib import Path

    from pipeline.models import auxiliaries as A

    schema = yaml.safe_load((Path(__file__).resolve().parents[2] / "schemas" / "alternator.schema.yaml").read_text())
    props = schema["properties"]
    assert props["pulley_ratio"]["default"] == A.DEFAULT_ALTERNATOR_PULLEY_RATIO == 3.0
    assert props["belt_efficiency"]["default"] == A.DEFAULT_BELT_EFFICIENCY == 0.95
