"""Fuel map: Delaunay-linear interpolation, extrapolation policies, coverage check (seed §3.3.5)."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pipeline.models.fuel_map import (
    FuelMap,
    MapRangeError,
    coverage_report,
    engine_fuel_rate,
    fuel_map_grid,
)
from pipeline.models.full_load import FullLoadCurve

EXACT = 1e-9  # relative: linear interpolation of a plane is exact up to rounding


def plane(n, t):
    """A fuel 'map' that is an exact plane, fuel = 500 + 2 n + 10 T [g/h]."""
    return 500.0 + 2.0 * np.asarray(n, float) + 10.0 * np.asarray(t, float)


def scattered_points():
    """Deterministic scattered points: a lattice with a row-dependent offset (no randomness)."""
    speeds, torques = [], []
    for i, n in enumerate(np.linspace(600, 2200, 9)):
        off = 37.0 * (i % 3)
        for t in np.linspace(-200, 2000, 8):
            speeds.append(n)
            torques.append(min(t + off, 2000.0) if -200 < t < 2000 else t)
    return np.array(speeds), np.array(torques)


def test_single_triangle_hand_value():
    # barycentric interpolation on (0,0)=0, (1,0)=10, (0,1)=20: at (0.25, 0.25) -> 0.25*10 + 0.25*20 = 7.5
    fm = FuelMap.from_points([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 10.0, 20.0])
    assert fm(0.25, 0.25) == pytest.approx(7.5, rel=EXACT)


def test_plane_is_reproduced_exactly_inside():
    n, t = scattered_points()
    fm = FuelMap.from_points(n, t, plane(n, t))
    qn = np.linspace(650, 2150, 31)
    qt = np.linspace(-150, 1950, 31)
    nn, tt = np.meshgrid(qn, qt)
    assert fm.inside_hull(nn, tt).all()
    assert fm(nn, tt) == pytest.approx(plane(nn, tt), rel=EXACT)
    assert fm.extrapolation_count == 0


def test_measured_points_are_reproduced(vecto_ref):
    # VECTO generic 325 kW map: interpolation at the map points returns the measured values
    m = pd.read_csv(vecto_ref / "Generic Vehicles/Declaration Mode/Class5_Tractor_4x2/325kW.vmap",
                    skipinitialspace=True).to_numpy(float)
    fm = FuelMap.from_points(m[:, 0], m[:, 1], m[:, 2])
    assert fm(m[:, 0], m[:, 1]) == pytest.approx(m[:, 2], rel=EXACT, abs=1e-9)


def test_normalisation_makes_units_irrelevant():
    # same points with torque in kN·m: normalised coordinates -> same triangles -> same values
    n, t = scattered_points()
    z = np.sqrt(n) * 100 + (t + 300) ** 1.3  # curved, so a different triangulation would show
    a = FuelMap.from_points(n, t, z)
    b = FuelMap.from_points(n, t / 1000.0, z)
    qn, qt = np.array([777.0, 1333.0, 2001.0]), np.array([123.0, 1500.0, -50.0])
    assert a(qn, qt) == pytest.approx(b(qn, qt / 1000.0), rel=1e-12)


def square_map(policy):
    # corners of 600..2000 rpm x 0..2000 N·m on the plane
    n = np.array([600.0, 2000.0, 600.0, 2000.0])
    t = np.array([0.0, 0.0, 2000.0, 2000.0])
    return FuelMap.from_points(n, t, plane(n, t), extrapolation=policy)


def test_clamp_uses_nearest_boundary_point():
    fm = square_map("clamp")
    # (2500 rpm, 1000 N·m) -> nearest hull point (2000, 1000): 500 + 4000 + 10000 = 14500 g/h
    # (300 rpm, 2500 N·m) -> nearest hull point is the corner (600, 2000): 500 + 1200 + 20000 = 21700 g/h
    assert fm([2500.0, 300.0], [1000.0, 2500.0]) == pytest.approx([14500.0, 21700.0], rel=EXACT)
    assert fm.extrapolation_count == 2
    assert "extrapolation='clamp'" in repr(fm)


def test_linear_extends_the_plane():
    fm = square_map("linear")
    # a plane extended linearly is still the plane: (2500, 1000) -> 500 + 5000 + 10000 = 15500 g/h
    assert fm(2500.0, 1000.0) == pytest.approx(15500.0, rel=EXACT)
    assert fm(300.0, -100.0) == pytest.approx(plane(300.0, -100.0), rel=EXACT)
    assert fm.extrapolation_count == 2
    assert "linear" in repr(fm)


def test_error_policy_raises_with_points():
    fm = square_map("error")
    with pytest.raises(MapRangeError) as exc:
        fm([1000.0, 2500.0], [100.0, 1000.0])
    assert "2500" in str(exc.value)
    assert fm(1000.0, 100.0) == pytest.approx(plane(1000.0, 100.0), rel=EXACT)


def test_unknown_policy_and_degenerate_points_raise():
    with pytest.raises(ValueError):
        FuelMap.from_points([0, 1, 0], [0, 0, 1], [1, 2, 3], extrapolation="nearest")
    with pytest.raises(ValueError):  # collinear
        FuelMap.from_points([600, 800, 1000], [0, 100, 200], [1, 2, 3])
    with pytest.raises(ValueError):  # duplicate point
        FuelMap.from_points([600, 600, 800, 800], [0, 0, 0, 100], [1, 2, 3, 4])


def test_engine_fuel_rate_zero_when_motoring():
    fm = square_map("clamp")
    flc = FullLoadCurve([600.0, 2000.0], [2000.0, 2000.0], [-100.0, -200.0])
    # 1300 rpm: motoring torque -150 N·m; -150 (== motoring) and -300 (below) give zero fuel
    fuel, outside = engine_fuel_rate(fm, flc, [1300.0, 1300.0, 1300.0], [-150.0, -300.0, 500.0])
    assert fuel == pytest.approx([0.0, 0.0, plane(1300, 500)], rel=EXACT)
    assert outside.tolist() == [False, False, False]
    # -100 N·m at 1300 rpm is fired but below the map's lowest torque (0 N·m): clamped to (1300, 0)
    fuel, outside = engine_fuel_rate(fm, flc, 1300.0, -100.0)
    assert fuel == pytest.approx(plane(1300, 0), rel=EXACT)
    assert outside.tolist() is True


def test_linear_extrapolation_floored_at_zero():
    n = np.array([600.0, 2000.0, 600.0, 2000.0])
    t = np.array([0.0, 0.0, 2000.0, 2000.0])
    fm = FuelMap.from_points(n, t, 1000.0 + 10.0 * t, extrapolation="linear")
    flc = FullLoadCurve([600.0, 2000.0], [2000.0, 2000.0], [-300.0, -300.0])
    # plane gives 1000 + 10*(-200) = -1000 g/h; a fuel flow cannot be negative
    fuel, _ = engine_fuel_rate(fm, flc, 1000.0, -200.0)
    assert fuel == pytest.approx(0.0, abs=0)


def test_coverage_of_vecto_generic_engines(vecto_ref):
    base = vecto_ref / "Generic Vehicles/Declaration Mode"
    for folder, name in (("Class5_Tractor_4x2", "325kW"), ("Class2_RigidTruck_4x2", "175kW")):
        m = pd.read_csv(base / folder / f"{name}.vmap", skipinitialspace=True).to_numpy(float)
        f = pd.read_csv(base / folder / f"{name}.vfld", skipinitialspace=True).to_numpy(float)
        fm = FuelMap.from_points(m[:, 0], m[:, 1], m[:, 2])
        rep = coverage_report(fm, FullLoadCurve(f[:, 0], f[:, 1], f[:, 2]), idle_speed_rpm=600.0)
        assert rep["covered"], rep


def test_uncovered_speed_range_is_reported():
    # map points up to 1600 rpm only, full-load curve to 2000 rpm: the range above 1600 rpm is uncovered
    n = np.repeat([600.0, 1000.0, 1600.0], 3)
    t = np.tile([-100.0, 500.0, 1000.0], 3)
    fm = FuelMap.from_points(n, t, plane(n, t))
    flc = FullLoadCurve([600.0, 2000.0], [1000.0, 1000.0], [-100.0, -100.0])
    rep = coverage_report(fm, flc, 600.0)
    assert not rep["covered"]
    # tolerance 0.005 of the 1000 rpm span = 5 rpm: first uncovered sample just above 1605 rpm
    (lo, hi), = rep["uncovered_speed_ranges_rpm"]["full_load"]
    assert 1605.0 < lo < 1607.0 and hi == pytest.approx(2000.0)
    (lo_m, hi_m), = rep["uncovered_speed_ranges_rpm"]["motoring"]
    assert lo_m == pytest.approx(lo) and hi_m == pytest.approx(2000.0)


def test_dense_grid_flags():
    fm = square_map("clamp")
    flc = FullLoadCurve([600.0, 2000.0], [2000.0, 1000.0], [-100.0, -100.0])
    g = fuel_map_grid(fm, flc, 600.0, 15, 12)
    assert len(g) == 15 * 12
    # torque axis -100..2000: nodes below 0 N·m lie outside the hull (map starts at 0 N·m)
    assert (~g["inside_hull"] == (g["torque_nm"] < 0)).all()
    # full load falls linearly 2000 -> 1000 N·m: node (2000 rpm, 2000 N·m) is above it, (600, 2000) is not
    top = g[g["torque_nm"] == g["torque_nm"].max()]
    assert bool(top.iloc[-1]["above_full_load"]) and not bool(top.iloc[0]["above_full_load"])
    assert not g["below_motoring"].any()
    assert fm.extrapolation_count == 0  # the grid does not count as simulation use


def test_scalar_fast_path_equals_vector_path():
    # the per-time-step (scalar) evaluation must give the vector results, inside and outside the hull
    n, t = scattered_points()
    fm = FuelMap.from_points(n, t, np.sqrt(n) * 100 + (t + 300) ** 1.3)
    flc = FullLoadCurve([600.0, 2200.0], [2000.0, 2000.0], [-150.0, -250.0])
    qn = np.linspace(500.0, 2400.0, 23)
    qt = np.linspace(-300.0, 2200.0, 23)[::-1]
    vec = fm(qn, qt)
    assert [float(fm(a, b)) for a, b in zip(qn, qt)] == pytest.approx(list(vec), rel=1e-12)
    fuel, outside = engine_fuel_rate(fm, flc, qn, qt)
    scalar = [engine_fuel_rate(fm, flc, a, b) for a, b in zip(qn, qt)]
    assert [float(f) for f, _ in scalar] == pytest.approx(list(fuel), rel=1e-12)
    assert [bool(o) for _, o in scalar] == outside.tolist()


def test_brake_efficiency_band_by_hand():
    """eta = T 2 pi n / 60 / (m_fuel LHV): 2000 N·m at 1200 rpm = 251.33 kW; 50 kg/h x 11.78 kWh/kg = 589 kW."""
    from pipeline.models.fuel_map import BRAKE_EFFICIENCY_MAX, implausible_efficiency

    p_kw = 2000.0 * 1200.0 * 2.0 * np.pi / 60.0 / 1000.0
    assert p_kw == pytest.approx(251.327, abs=1e-3)
    fuel_ok = 50000.0                                   # 199 g/kWh, eta 0.427
    fuel_ideal = p_kw / (0.65 * 11.78) * 1000.0          # eta 0.65 > 0.60: beyond the ideal-cycle band
    fuel_waste = p_kw / (0.08 * 11.78) * 1000.0          # eta 0.08 < 0.10 at full torque
    n = np.array([1200.0, 1200.0, 1200.0, 1200.0])
    t = np.array([2000.0, 2000.0, 2000.0, 100.0])         # last: 5 % of the peak torque, no lower bound there
    f = np.array([fuel_ok, fuel_ideal, fuel_waste, 40000.0])
    high, low, eta = implausible_efficiency(n, t, f, 11.78, peak_torque_nm=2000.0)
    assert eta[0] == pytest.approx(p_kw / 589.0, rel=1e-9)
    assert eta[1] == pytest.approx(0.65, rel=1e-12) and eta[2] == pytest.approx(0.08, rel=1e-12)
    assert high.tolist() == [False, True, False, False] and low.tolist() == [False, False, True, False]
    assert BRAKE_EFFICIENCY_MAX < 1.0 - 20.0 ** (1.0 - 1.4)  # below the air-standard limit at r = 20


def test_bundled_example_map_is_plausible():
    from pathlib import Path

    from pipeline.io.readers import read_fuel_map, read_full_load
    from pipeline.models.fuel_map import implausible_efficiency

    root = Path(__file__).resolve().parents[2] / "inputs" / "engines" / "e325"
    if not (root / "fuel_map.csv").is_file():
        pytest.skip("bundled example data not present")
    df, _ = read_fuel_map(root / "fuel_map.csv")    # includes the fuel-not-falling rule
    fl, _ = read_full_load(root / "full_load.csv")
    high, low, _ = implausible_efficiency(df.engine_speed_rpm, df.torque_nm, df.fuel_g_per_h, 11.78,
                                          fl.max_torque_nm.max())
    assert not high.any() and not low.any()


def test_evaluate_gives_the_values_and_the_hull_flags_of_one_search():
    """``evaluate`` (one triangle search) = the map's values and :meth:`inside_hull`, for the points inside,
    on the boundary, outside and not finite."""
    fm = square_map("clamp")
    n = np.array([1300.0, 600.0, 2000.0, 2500.0, 1300.0, np.nan])
    t = np.array([500.0, 2000.0, 0.0, 1000.0, -100.0, 100.0])
    value, inside = fm.evaluate(n, t)
    assert inside.tolist() == [True, True, True, False, False, False]
    assert inside.tolist() == fm.inside_hull(n, t).tolist()
    # inside: the plane; outside: clamped to the nearest boundary point, (2000, 1000) and (1300, 0)
    assert value[:5] == pytest.approx([plane(1300, 500), plane(600, 2000), plane(2000, 0), plane(2000, 1000),
                                       plane(1300, 0)], rel=EXACT)
    assert np.isnan(value[5])
