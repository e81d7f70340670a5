"""The urban-delivery FC-Map difference to VECTO 3.0.1 (12 t truck, reference load) split into measured causes.

The decomposition (``urban_fc.decompose``) re-evaluates VECTO 3.0.1's own modal steps (``.vmod``, csv module)
with the package's fuel map along a chain of changes; its rows and their causes are the table of
docs/validation.md ("FC-Map, urban delivery: measured causes"). Each row is checked against a value computed
independently from the VECTO files (the ``.vmap`` interpolated by hand, the ``.v3.vsum``, the idle fuel of the
``.vmod``'s standstill steps) or kept inside a named band around its measured size, so that a change of the
simulation that moves a cause fails here and the table is updated with it. Only the reference-load run has a
VECTO trace; the empty and full runs are compared on their totals (``test_decl_vecto_301_12t.py``).
"""
from __future__ import annotations

import numpy as np
import pytest
import urban_fc as U
from decl_refs import JOB_12T, vsum_runs

#: measured share of VECTO's FC-Map per row [%] (docs/validation.md) and the band each must stay in [%-points]
MEASURED_ROWS_PERCENT = {"map": 0.109, "end_speed": -0.904, "clutch_slip": 0.073, "gears": 3.374,
                         "traction_interruptions": -1.227, "approach": 0.296}
TOL_ROW_PP = 0.15
#: standstill + first 5 m + rest of the engaged driving: the trajectory residual (measured -0.245 %)
MAX_RESIDUAL_PERCENT = 0.4
#: the approach row against the extra time there at VECTO's idle fuel flow (measured 18.3 g vs 19.2 g)
TOL_APPROACH_IDLE = 0.10
VSUM_FC_G_PER_KM = 0.005        # FC-Map printed with 2 decimals
VMOD_PRINT_REL = 1e-4           # .vmod values printed with 4 decimals
#: spread of the vehicle mass implied per gear by VECTO's accelerating steps (measured 0.9 %)
TOL_MASS_SPREAD = 0.015


@pytest.fixture(scope="module")
def urban(decl_12t):
    inputs, results = decl_12t
    r = results[("urban-delivery", "reference")]
    return r, U.urban_reference_decomposition(inputs, r)


def _share(res, key):
    return 100.0 * res["rows_g"][key] / res["fuel_vecto_g"]


def test_totals_are_vecto_and_the_simulation(urban):
    r, res = urban
    vsum = {v["Job [-]"]: v for v in vsum_runs(JOB_12T / "12t Delivery Truck.v3.vsum")}["0-4"]
    assert vsum["Cycle [-]"] == "UrbanDelivery.vdri"
    km = res["distance_m"] / 1000.0
    assert res["distance_m"] == pytest.approx(U.cycle_stops()[-1])
    assert res["fuel_vecto_g"] / km == pytest.approx(float(vsum["FC-Map [g/km]"]), abs=VSUM_FC_G_PER_KM)
    assert res["fuel_ours_g"] / km == pytest.approx(r.summary["fc_map_g_per_km"], rel=1e-12)
    # the rows telescope: together they are the whole difference
    assert sum(res["rows_g"].values()) == pytest.approx(res["fuel_ours_g"] - res["fuel_vecto_g"], abs=1e-6)


def test_map_row_is_the_cell_diagonal(decl_12t, urban):
    """VECTO 3.0.1 interpolates every rectangular cell of the ``.vmap`` grid on the diagonal from (n_lo, T_hi)
    to (n_hi, T_lo); the package's triangulation takes the other diagonal in part of the cells. The map row is
    the difference of the two hand interpolations over those steps, minus the fuel VECTO burns where the torque
    is at or below the ``.vfld`` motoring torque (VECTO's map has its zero-fuel row below it; the package cuts
    the fuel at the motoring curve)."""
    from pipeline.models.fuel_map import engine_fuel_rate

    inputs, _ = decl_12t
    _, res = urban
    vm = U.VectoSteps.from_vmod(U.read_vmod())
    cells = np.array([U.cell_diagonal_values(U.read_vmap(), n, t) for n, t in zip(vm.n_rpm, vm.tq_eng)])
    rect = ~np.isnan(cells[:, 1])
    assert rect.sum() > 0.6 * len(vm.dt)
    rel_vecto = np.abs(vm.fc_map_gh - cells[:, 1]) / np.maximum(cells[:, 1], 1.0)
    assert np.all(rel_vecto[rect] < VMOD_PRINT_REL)
    ours = np.asarray(engine_fuel_rate(inputs.fuel_map, inputs.full_load, vm.n_rpm, vm.tq_eng)[0], float)
    on_main = rect & (np.abs(ours - cells[:, 0]) <= 1e-6 * np.maximum(cells[:, 0], 1.0))
    on_anti = rect & (np.abs(ours - cells[:, 1]) <= 1e-6 * np.maximum(cells[:, 1], 1.0))
    assert np.all(on_main | on_anti | ~rect)
    differ = on_main & ~on_anti
    assert differ.sum() > 1000                             # 1370 of the 3747 steps in rectangular cells
    fld = U.Driveline.from_job().fld
    with open(JOB_12T / "12t Delivery Truck.vfld", encoding="utf-8-sig") as f:
        drag = np.array([[float(c) for c in ln.split(",")[:3]] for ln in f.read().splitlines()[1:] if ln])
    assert np.array_equal(drag[:, :2], fld)
    motored = vm.tq_eng <= np.interp(vm.n_rpm, drag[:, 0], drag[:, 2])
    hand = (np.sum(((cells[:, 0] - cells[:, 1]) * vm.dt)[differ]) - np.sum((vm.fc_map_gh * vm.dt)[motored])) / 3600
    assert res["rows_g"]["map"] == pytest.approx(hand, abs=0.05)


def test_end_of_step_speed_row(urban):
    _, res = urban
    vm = U.VectoSteps.from_vmod(U.read_vmod())
    engaged = int(np.sum(vm.gear > 0))
    # VECTO 3.0.1 reports the engine at the gear's speed at the end of the step in nearly all engaged steps
    assert res["closed_steps"] >= 0.98 * engaged
    assert res["closed_steps"] + res["slip_steps"] == engaged
    assert _share(res, "end_speed") < 0.0                 # the end of an accelerating step turns faster
    # Tq_clutch is the physical gearbox-input torque (VECTO 3.0.1's power is it times the end speed): read so,
    # every gear's accelerating steps give the same vehicle mass (10.84-10.94 t); read as mean power over the
    # end speed, the mass would rise in the low gears, where end and mean speed differ most (11.07-12.04 t)
    masses = U.effective_mass_by_gear(U.read_vmod(), U.Driveline.from_job())
    assert len(masses) >= 4
    m_a = [m for m, _ in masses.values()]
    m_b = [m for _, m in masses.values()]
    assert max(m_a) / min(m_a) - 1.0 < TOL_MASS_SPREAD
    assert max(m_b) / min(m_b) - 1.0 > 4.0 * TOL_MASS_SPREAD
    run = {v["Job [-]"]: v for v in vsum_runs(JOB_12T / "12t Delivery Truck.v3.vsum")}["0-4"]
    mass = float(run["Mass [kg]"]) + float(run["Loading [kg]"])
    assert mass < min(m_a) < 1.03 * mass                  # plus the rotating mass of the wheels


@pytest.mark.parametrize("key", sorted(MEASURED_ROWS_PERCENT))
def test_row_sizes(urban, key):
    _, res = urban
    assert _share(res, key) == pytest.approx(MEASURED_ROWS_PERCENT[key], abs=TOL_ROW_PP), key


def test_trajectory_residual_is_small(urban):
    _, res = urban
    assert abs(sum(_share(res, k) for k in ("standstill", "launch", "engaged_rest"))) < MAX_RESIDUAL_PERCENT


def test_gear_row_is_vecto_301_shifting_up_earlier(urban):
    _, res = urban
    ours, vecto = res["gear_time_s"]
    top = max(ours)
    assert ours[top] < 0.6 * vecto[top]                   # 170 s against 381 s in the top gear
    (up_o, up_v), (n_o, n_v) = res["upshifts"], res["upshift_speed_median_rpm"]
    assert up_v > up_o and n_v < n_o - 300.0              # more upshifts, 1880 against 2423 rpm
    assert res["rows_g"]["gears"] > 0.0


def test_approach_row_is_the_extra_time_at_idle(urban):
    _, res = urban
    t_o, t_v = res["approach_time_s"]
    vm = U.VectoSteps.from_vmod(U.read_vmod())
    stand = (vm.v1 == 0) & (vm.v2 == 0) & (vm.s2 == vm.s1)
    idle_fc = float(np.median(vm.fc_map_gh[stand]))      # 1387.54 g/h: 600 rpm with the auxiliaries
    assert 40.0 < t_o - t_v < 60.0
    assert res["rows_g"]["approach"] == pytest.approx((t_o - t_v) * idle_fc / 3600.0, rel=TOL_APPROACH_IDLE)


def test_traction_interruption_row_is_vecto_holding_the_engine_speed(urban):
    _, res = urban
    t_o, t_v = res["neutral_moving_time_s"]
    held_s, held_g = res["vecto_held_speed"]
    assert t_v > t_o                                      # more interruptions in VECTO 3.0.1
    # VECTO 3.0.1 keeps the engine fired above idle in neutral; that fuel is larger than the row
    assert held_g > -res["rows_g"]["traction_interruptions"] > held_g - held_s * res["idle_fc_g_per_h"] / 3600.0
