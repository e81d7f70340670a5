"""One mission simulation: loop, fuel post-processing, modal frame, summary row, energy balance and checks.

Fuel does not feed back into the dynamics, so it is computed vectorised after the loop (seed §3.3.5):
``FC = FC_map(n_eng, T_eng_fcmap) * CF_mission * CF_cold/hot`` with ``FC_map`` from
:func:`pipeline.models.fuel_map.engine_fuel_rate` (zero in motoring) and the mission factors of
``whtc_by_mission.parquet``; CO2 from the fuel's carbon mass fraction (seed §4.5).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..models import fuel as fuelmod
from ..models.auxiliaries import AuxState, auxiliary_powers
from ..models.engine import RPM_TO_RAD_PER_S
from . import kernel as K
from .aot import kernel_entry
from .cycle import PreparedCycle
from .component_setup import empty_components
from .powertrain import SimulationSetup

#: Tolerances of the checks stored with the summary.
ENERGY_BALANCE_TOLERANCE = 0.005   # relative to the positive engine work
DISTANCE_TOLERANCE_M = 1e-3
#: VSUM.md phase classification: 3-s averaged acceleration threshold and standstill speed.
PHASE_ACCELERATION_THRESHOLD = 0.125
STOP_SPEED_M_PER_S = 0.1
#: Engine start/stop (ADAS_EcoRoll.md): start duration 1 s, alternator efficiency 0.7.
ICE_START_TIME_S = 1.0
ICE_START_ALTERNATOR_EFFICIENCY = 0.7


class SimulationError(RuntimeError):
    """The vehicle cannot complete the cycle (e.g. a gradient beyond the lowest gear)."""


@dataclass
class MissionResult:
    """Result of :func:`simulate_mission`: raw step arrays, fuel arrays, summary row and checks."""

    steps: np.ndarray
    fuel_map_g_per_h: np.ndarray
    fuel_g_per_h: np.ndarray
    outside_map: np.ndarray
    aux_powers_w: dict
    summary: dict
    checks: dict
    cycle: PreparedCycle
    setup: SimulationSetup
    extra: dict = field(default_factory=dict)

    def modal_frame(self) -> pd.DataFrame:
        return modal_frame(self)


def run_loop(setup: SimulationSetup, cycle: PreparedCycle, components=None) -> np.ndarray:
    """Run the kernel; returns the filled step rows (``K.N_COL`` columns, then the components' outputs; stored
    column-major).
    ``components`` (default ``setup.components``) with their initial state.  Raises :class:`SimulationError`
    when the vehicle stalls."""
    par = setup.par.copy()
    par[K.P_S_END] = cycle.length_m
    dt = float(par[K.P_DT])
    t_est = float(cycle.stops[:, 1].sum()) + cycle.length_m / 3.0
    cap = int(t_est / dt) + 2000
    run_kernel = kernel_entry()[0]
    comps = components if components is not None else setup.components
    if comps is None:
        comps = empty_components()
    pt, sh, road = kernel_groups(setup, cycle, par, comps)
    n_col = K.N_COL + comps.n_columns
    # every row the loop keeps is written whole (its K.N_COL columns, then the components' outputs, which
    # ComponentSet checks tile its columns from their first), so the buffer needs no zeroing (zeroing the
    # generous capacity cost 2-3 ms per run)
    if comps.infos and comps.infos[0].first_col != K.N_COL:
        raise ValueError(f"component columns start at {comps.infos[0].first_col}, the loop's at {K.N_COL}")
    for _ in range(6):
        out = np.empty((cap, n_col))
        pt = pt[:K.PT_CST] + (comps.cst.copy(), pt[K.PT_WHR])   # state updated in place: a fresh copy per run
        n, status, s_at = run_kernel(pt, sh, road, out)
        if status == K.S_CAPACITY:
            cap *= 2
            continue
        if status in (K.S_STALL, K.S_NO_PROGRESS):
            seg = cycle.segments
            i = int(np.clip(np.searchsorted(seg[:, 0], s_at, side="right") - 1, 0, len(seg) - 1))
            f = climb_forces_kn(setup, float(seg[i, 2]), float(seg[i, 3]))
            raise SimulationError(
                f"cycle '{cycle.name}': the vehicle ({setup.total_mass_kg:.0f} kg) cannot continue at "
                f"{s_at:.1f} m (gradient {seg[i, 5]:.2f} %): the engine full load in the lowest gear does not "
                f"overcome the driving resistance: needed {f['needed']:.1f} kN at standstill (grade "
                f"{f['grade']:.1f} kN + rolling {f['rolling']:.1f} kN), available at the wheels in gear 1 "
                f"{f['launch']:.1f} kN at launch (clutch slipping, engine at idle {f['idle_rpm']:.0f} rpm, "
                f"{f['idle_torque_nm']:.0f} N·m) and at most {f['peak']:.1f} kN (at {f['peak_rpm']:.0f} rpm, "
                f"{f['peak_torque_nm']:.0f} N·m)")
        if status == K.S_SPIN:
            t_at = float(out[n - 1, 0]) if n else 0.0
            raise SimulationError(
                f"cycle '{cycle.name}': the simulation makes no progress at {s_at:.1f} m (t = {t_at:.1f} s): no "
                f"driver decision advances time there (known case: a launch from a stop on a downhill gradient "
                f"with a standstill acceleration limit below the gradient's pull; raise the driver's "
                f"acceleration_limits at 0 km/h)")
        # the rows written, column-major: the post-processing reads the step arrays column by column (a
        # column of the row-major buffer is strided, one cache line per value), and the copy releases the
        # buffer's unused rows
        steps = np.asfortranarray(out[:n])
        if not np.isfinite(steps).all():
            # the loop is compiled with numpy's error model: a division by zero gives inf/NaN, not an error
            r, c = np.argwhere(~np.isfinite(steps))[0]
            names = {v: k for k, v in vars(K).items() if k.startswith("C_") and isinstance(v, int)}
            names.update({i.first_col + k: c for i in comps.infos for k, c in enumerate(i.columns)})
            raise SimulationError(
                f"cycle '{cycle.name}': the step loop produced a non-finite value ({steps[r, c]}) in step {r} "
                f"(t = {steps[r, K.C_T]:.2f} s, s = {steps[r, K.C_S1]:.1f} m), column "
                f"{names.get(int(c), int(c))}: an input outside the model's range (a zero ratio, efficiency "
                f"or time constant)")
        return steps
    raise SimulationError(f"cycle '{cycle.name}': step capacity exceeded")


def kernel_groups(setup: SimulationSetup, cycle: PreparedCycle, par: np.ndarray, comps) -> tuple:
    """The loop's argument groups ``(pt, sh, road)`` (tuples of C-contiguous float64 arrays in the order of the
    ``PT_*``, ``SH_*`` and ``RD_*`` indices of :mod:`pipeline.sim.kernel`, the types of
    :data:`pipeline.sim.aot.ENTRY_ARGS`)."""
    c = np.ascontiguousarray
    from .whr_step import pack_whr

    pt = (pack_powertrain(setup, par),) + tuple(c(a, dtype=float) for a in (comps.cpar, comps.ctab, comps.cst)) \
        + (pack_whr(comps.whr),)
    sh = tuple(c(a, dtype=float) for a in (setup.pd, setup.pdn, setup.pu, setup.pun))
    road = tuple(c(a, dtype=float) for a in (cycle.segments, cycle.stops, cycle.drops, setup.acc, setup.brk,
                                             setup.dfv, setup.dfd))
    return pt, sh, road


def pack_powertrain(setup: SimulationSetup, par: np.ndarray) -> np.ndarray:
    """The powertrain's flat table of the loop (``pt[PT_TAB]``, layout at ``T_*`` of :mod:`pipeline.sim.kernel`):
    the parameters ``par``, the header of offsets and sizes, then CdA, full load, auxiliaries, gears, retarder
    and the loss maps, each row-major."""
    par = np.asarray(par, dtype=float)
    if par.shape != (K.N_PAR,):
        raise ValueError(f"parameter vector of {par.shape} values, the loop expects ({K.N_PAR},)")
    header = np.zeros(K.N_TAB_HEADER)
    parts = [par, header]
    pos = K.N_PAR + K.N_TAB_HEADER

    def put(a) -> int:
        nonlocal pos
        a = np.ascontiguousarray(a, dtype=float)
        o = pos
        parts.append(a.ravel())
        pos += a.size
        return o

    for h, tab in ((K.T_CDA, setup.cda), (K.T_FL, setup.fl), (K.T_AUX, setup.aux), (K.T_GEARS, setup.gears),
                   (K.T_RET, setup.ret)):
        tab = np.asarray(tab, dtype=float)
        if tab.ndim != 2:
            raise ValueError(f"powertrain table at header {h}: {tab.ndim}-D, the loop expects 2-D")
        header[h - K.N_PAR:h - K.N_PAR + 3] = (put(tab), tab.shape[0], tab.shape[1])
    lm_w, lm_t, lm_l = (np.asarray(a, dtype=float) for a in (setup.lm_w, setup.lm_t, setup.lm_l))
    if lm_l.shape != (lm_w.shape[0], lm_w.shape[1], lm_t.shape[1]) or lm_t.shape[0] != lm_w.shape[0]:
        raise ValueError(f"loss maps: axes {lm_w.shape}, {lm_t.shape} do not match the losses {lm_l.shape}")
    for h, a in ((K.T_LM_W, lm_w), (K.T_LM_T, lm_t), (K.T_LM_L, lm_l), (K.T_LM_N, setup.lm_n)):
        header[h - K.N_PAR] = put(a)
    header[K.T_LM_S - K.N_PAR] = lm_w.shape[1]
    header[K.T_LM_TN - K.N_PAR] = lm_t.shape[1]
    return np.concatenate(parts)


def climb_forces_kn(setup: SimulationSetup, sinb: float, cosb: float) -> dict:
    """Driving resistance at standstill and the tractive force of gear 1 [kN], for the stall message.

    Needed: ``m g (sin(alpha) + RRC cos(alpha))`` (grade and rolling resistance, no air drag at standstill).
    Available: engine full-load torque less the auxiliary torque, through gear 1 and the axle with their
    loss maps (``T_out = (T_in - T_loss(w, T_in)) i``), divided by the dynamic wheel radius; at idle speed
    (the launch, with the clutch slipping) and the largest value over the full-load curve.
    """
    par = setup.par
    tab = pack_powertrain(setup, par)
    m_g = par[K.P_MASS] * par[K.P_G]
    i1, ia, r = float(setup.gears[0, 0]), float(par[K.P_AXLE]), float(par[K.P_RDYN])

    def wheel_force(w_e: float, t_full: float) -> float:
        t_in = t_full - K.interp_tab(w_e, setup.aux, 0, 1) / w_e
        t_g = (t_in - K.loss_torque(1, w_e, t_in, tab)) * i1
        w_ax = w_e / i1
        t_w = (t_g - K.loss_torque(0, w_ax, t_g, tab)) * ia
        return t_w / r / 1000.0

    idle = float(par[K.P_IDLE])
    t_idle = float(K.full_load_at(idle, tab)[0])
    speeds = setup.fl[:, 0][setup.fl[:, 0] >= idle]
    forces = [wheel_force(float(w), float(K.full_load_at(w, tab)[0])) for w in speeds]
    k = int(np.argmax(forces))
    grade, rolling = m_g * sinb / 1000.0, par[K.P_RRC] * m_g * cosb / 1000.0
    return {"needed": grade + rolling, "grade": grade, "rolling": rolling,
            "launch": wheel_force(idle, t_idle), "idle_rpm": idle / RPM_TO_RAD_PER_S, "idle_torque_nm": t_idle,
            "peak": forces[k], "peak_rpm": float(speeds[k]) / RPM_TO_RAD_PER_S,
            "peak_torque_nm": float(K.full_load_at(float(speeds[k]), tab)[0])}


def phase_shares(steps: np.ndarray) -> dict:
    """Time shares [%] of acceleration, deceleration, cruise and stop (VSUM.md definitions)."""
    dt = steps[:, K.C_DT]
    t_nodes = np.concatenate([[steps[0, K.C_T]], steps[:, K.C_T] + dt])
    v_nodes = np.concatenate([[steps[0, K.C_V1]], steps[:, K.C_V2]])
    t_mid = steps[:, K.C_T] + 0.5 * dt
    v_avg = 0.5 * (steps[:, K.C_V1] + steps[:, K.C_V2])
    a3 = (np.interp(t_mid + 1.5, t_nodes, v_nodes) - np.interp(t_mid - 1.5, t_nodes, v_nodes)) / 3.0
    stop = v_avg < STOP_SPEED_M_PER_S
    acc = ~stop & (a3 > PHASE_ACCELERATION_THRESHOLD)
    dec = ~stop & (a3 < -PHASE_ACCELERATION_THRESHOLD)
    cruise = ~stop & ~acc & ~dec
    total = dt.sum()
    return {
        "time_share_acceleration_percent": 100.0 * dt[acc].sum() / total,
        "time_share_deceleration_percent": 100.0 * dt[dec].sum() / total,
        "time_share_cruise_percent": 100.0 * dt[cruise].sum() / total,
        "time_share_stop_percent": 100.0 * dt[stop].sum() / total,
    }


def energy_terms_kwh(steps: np.ndarray) -> dict:
    """Cycle energies [kWh] of every power term (step-average power x dt)."""
    dt = steps[:, K.C_DT]
    j2kwh = 1.0 / 3.6e6

    def e(col):
        return float(np.sum(steps[:, col] * dt) * j2kwh)

    pfc = steps[:, K.C_PFC] * dt
    return {
        "e_air_kwh": e(K.C_PAIR),
        "e_roll_kwh": e(K.C_PROLL),
        "e_grad_kwh": e(K.C_PGRAD),
        "e_inertia_kwh": e(K.C_PINV) + e(K.C_PINE) + e(K.C_PING),
        "e_brake_kwh": e(K.C_PBRAKE),
        "e_gbx_axl_loss_kwh": e(K.C_PGBX) + e(K.C_PAXLE),
        "e_ret_loss_kwh": e(K.C_PRET),
        "e_clutch_loss_kwh": e(K.C_PCLUTCH),
        "e_aux_kwh": e(K.C_PAUX),
        "e_fcmap_pos_kwh": float(pfc[pfc > 0].sum() * j2kwh),
        "e_fcmap_neg_kwh": float(pfc[pfc < 0].sum() * j2kwh),
    }


BALANCE_TERMS = ("e_air_kwh", "e_roll_kwh", "e_grad_kwh", "e_inertia_kwh", "e_brake_kwh", "e_gbx_axl_loss_kwh",
                 "e_ret_loss_kwh", "e_clutch_loss_kwh", "e_aux_kwh", "e_components_kwh")


def engine_line_slope(fuel_g_per_h, p_fcmap_w, dt, engine_on) -> float:
    """Slope ``k`` [g/J] of fuel over engine power for fired engine-on steps (Engine_FC_Correction.md,
    "Engine-Line Approach")."""
    m = engine_on & (fuel_g_per_h > 0)
    if m.sum() < 2:
        return 0.0
    x = p_fcmap_w[m]
    y = fuel_g_per_h[m] / 3600.0
    w = dt[m]
    xm = np.average(x, weights=w)
    ym = np.average(y, weights=w)
    var = np.average((x - xm) ** 2, weights=w)
    return float(np.average((x - xm) * (y - ym), weights=w) / var) if var > 0 else 0.0


def gear_shift_count(gear) -> int:
    """Number of gear changes: changes of the engaged gear between consecutive engaged steps.

    Neutral steps (gear 0: standstill, coasting, the traction interruption of a shift) are skipped, so a
    shift 4 → (neutral) → 5 counts once, with or without a traction interruption, and stopping and
    pulling away in the same gear counts none.

    >>> gear_shift_count([0, 1, 1, 2, 0, 3, 3, 0, 0, 3, 2])
    3
    """
    g = np.asarray(gear, dtype=float)
    engaged = g[g > 0.5]
    return int(np.sum(engaged[1:] != engaged[:-1]))


def simulate_mission(setup: SimulationSetup, cycle: PreparedCycle, fuel_map, full_load, *, mission: str = "",
                     loading: str = "", correction_factor: float = 1.0, cold_hot_factor: float = 1.0,
                     fuel_type: str = "diesel", carbon_mass_fraction: float | None = None) -> MissionResult:
    """Simulate one mission at one loading.

    Parameters
    ----------
    setup : SimulationSetup
        Vehicle at the loading (:func:`pipeline.sim.powertrain.build_setup`).
    cycle : PreparedCycle
        Distance-based cycle (:func:`pipeline.sim.cycle.prepare_distance_cycle`).
    fuel_map : FuelMap
        Steady-state fuel map (LAB ``fuel_map.parquet``).
    full_load : FullLoadCurve
        Engine full-load/motoring curve (LAB ``full_load.parquet``).
    correction_factor, cold_hot_factor : float
        Mission WHTC correction factor and cold/hot balancing factor (``whtc_by_mission.parquet``).
    fuel_type : str
        Key of :data:`pipeline.models.fuel.FUEL_PROPERTIES`.
    carbon_mass_fraction : float, optional
        Declared carbon mass fraction of the test fuel (overrides the table, seed §4.5).
    """
    from ..models.fuel_map import engine_fuel_rate

    comps = setup.components if setup.components is not None else empty_components()
    steps = run_loop(setup, cycle, comps)
    steps, comps, iterations = _iterate_charge_balance(setup, cycle, comps, steps)
    dt = steps[:, K.C_DT]
    n_avg_rpm = 0.5 * (steps[:, K.C_WE1] + steps[:, K.C_WE2]) / RPM_TO_RAD_PER_S
    engine_on = steps[:, K.C_ENG_ON] > 0.5
    fuel_map_gh = np.zeros(len(steps))
    outside = np.zeros(len(steps), dtype=bool)
    if engine_on.any():
        f, o = engine_fuel_rate(fuel_map, full_load, n_avg_rpm[engine_on], steps[engine_on, K.C_TFC])
        fuel_map_gh[engine_on] = np.asarray(f, float)
        outside[engine_on] = np.asarray(o, bool)
    cf_total = float(correction_factor) * float(cold_hot_factor)
    fuel_gh = fuel_map_gh * cf_total

    # auxiliaries per object (same state the loop used) and consistency with the loop's table
    v_avg = 0.5 * (steps[:, K.C_V1] + steps[:, K.C_V2])
    state = AuxState(engine_speed_rpm=n_avg_rpm, time_s=steps[:, K.C_T], vehicle_speed_m_per_s=v_avg,
                     engine_on=engine_on)
    aux_w = auxiliary_powers(setup.auxiliaries, state)
    aux_sum = np.sum(list(aux_w.values()), axis=0) if aux_w else np.zeros(len(steps))
    capped, unsupplied_w = alternator_shortfall(setup.auxiliaries, n_avg_rpm, engine_on)

    # engine stop/start correction (engine-line approach) for auxiliary energy while the engine is off
    e_aux_off_j = float(np.sum(steps[:, K.C_AUX_OFF] * dt))
    n_starts = int(np.sum((~engine_on[:-1]) & engine_on[1:])) if len(steps) > 1 else 0
    k_line = engine_line_slope(fuel_gh, steps[:, K.C_PFC], dt, engine_on)
    e_start_j = 0.0
    if n_starts:
        idle_w = float(setup.par[K.P_IDLE])
        t_drag_idle = float(np.interp(idle_w, setup.fl[:, 0], setup.fl[:, 2]))
        e_ramp = 0.5 * float(setup.par[K.P_I_ENG]) * idle_w**2 + abs(t_drag_idle) * idle_w / 2.0 * ICE_START_TIME_S
        e_start_j = n_starts * e_ramp / ICE_START_ALTERNATOR_EFFICIENCY**2
    comp_summary, balance_g, e_off_el_j = component_summary(comps, steps, fuel_gh, k_line, engine_on, iterations)
    e_aux_off_j += e_off_el_j
    fuel_correction_g = k_line * (e_aux_off_j + e_start_j)

    fuel_total_g = float(np.sum(fuel_gh * dt) / 3600.0) + fuel_correction_g + balance_g
    fuel_map_total_g = float(np.sum(fuel_map_gh * dt) / 3600.0)
    time_s = float(dt.sum())
    dist_km = float(steps[-1, K.C_S2]) / 1000.0
    props = fuelmod.fuel_properties(fuel_type)
    cmf = fuelmod.carbon_mass_fraction(fuel_type, carbon_mass_fraction)
    fc_g_per_km = fuel_total_g / dist_km
    # each fuel in its own unit (pipeline.models.fuel): l/100 km for liquid fuels, else NaN; kg/100 km always
    fc_l_per_100km = (fuelmod.consumption_per_100km(fc_g_per_km, fuel_type)
                      if props.consumption_unit == "l/100km" else np.nan)
    fc_kg_per_100km = fc_g_per_km / 10.0
    load_t = setup.payload_kg / 1000.0
    co2_g_per_km = fuelmod.co2_from_fuel(fc_g_per_km, cmf)
    energies = energy_terms_kwh(steps)
    if comps.infos:
        energies["e_components_kwh"] = float(np.sum(steps[:, K.C_PCOMP] * dt)) / 3.6e6
    summary = {
        "mission": mission,
        "loading": loading,
        "total_mass_kg": setup.total_mass_kg,
        "loading_kg": setup.payload_kg,
        "time_s": time_s,
        "distance_km": dist_km,
        "speed_kmh": dist_km / (time_s / 3600.0),
        "fc_g_per_h": fuel_total_g / (time_s / 3600.0),
        "fc_g_per_km": fc_g_per_km,
        "fc_l_per_100km": fc_l_per_100km,
        "fc_l_per_100tkm": fc_l_per_100km / load_t if load_t > 0 else np.nan,
        "co2_g_per_km": co2_g_per_km,
        "co2_g_per_tkm": co2_g_per_km / load_t if load_t > 0 else np.nan,
    }
    summary.update(energies)
    summary.update(phase_shares(steps))
    summary.update({
        "e_aux_ice_off_kwh": e_aux_off_j / 3.6e6,
        "fuel_g": fuel_total_g,
        "fc_map_g_per_km": fuel_map_total_g / dist_km,
        "correction_factor": cf_total,
        "fc_stop_start_correction_g": fuel_correction_g,
        "altitude_delta_m": cycle.altitude_delta_m,
        "n_gear_shifts": gear_shift_count(steps[:, K.C_GEAR]),
        "alternator_capped_time_s": float(np.sum(dt[capped])),
        "alternator_unsupplied_kwh": float(np.sum(unsupplied_w * dt)) / 3.6e6,
        "fc_kg_per_100km": fc_kg_per_100km,
        "fc_kg_per_100tkm": fc_kg_per_100km / load_t if load_t > 0 else np.nan,
    })
    summary.update(comp_summary)

    checks = run_checks(steps, energies, cycle, full_load, outside, aux_sum)
    if comps.infos:
        checks["energy_closure"] = energy_closure_check(comps, steps, energies)
        checks["passed"] = all(v["passed"] for v in checks.values() if isinstance(v, dict))
    summary["checks_passed"] = bool(checks["passed"])
    return MissionResult(steps, fuel_map_gh, fuel_gh, outside, aux_w, summary, checks, cycle, setup,
                         extra={"carbon_mass_fraction": cmf, "engine_line_g_per_j": k_line, "n_engine_starts": n_starts,
                                "alternator_capped": capped, "components": comps})


def alternator_shortfall(auxiliaries, engine_speed_rpm, engine_on) -> tuple[np.ndarray, np.ndarray]:
    """Steps where an alternator's demand exceeds its output capacity, and the power not supplied. [-, W]

    Only engine-on steps count (with the engine off the consumers run from the battery).  The alternator
    auxiliaries cap their supply at the capacity (:class:`pipeline.models.auxiliaries.AlternatorAuxiliary`);
    this is the flag and the size of that cap.
    """
    n = np.asarray(engine_speed_rpm, float)
    on = np.asarray(engine_on, bool)
    capped = np.zeros(n.shape, dtype=bool)
    short = np.zeros(n.shape)
    for a in auxiliaries:
        if hasattr(a, "capped"):
            c = on & np.asarray(a.capped(n), bool)
            capped |= c
            short += np.where(c, a.demand_w - np.asarray(a.supplied_power_w(n), float), 0.0)
    return capped, short


def fuel_map_check(dt_s, outside_map) -> dict:
    """Check that every fired engine-on step lies inside the fuel map's convex hull (seed §3.3.5).

    The map only measures the fuel inside the hull; a step outside it takes an extrapolated value (the
    map's policy), so the run fails the check and says how many steps, and how long, were outside
    (``flag_outside_fuel_map`` in the modal file marks them).
    """
    outside = np.asarray(outside_map, dtype=bool)
    n = int(np.sum(outside))
    return {"steps_outside_map": n, "time_outside_map_s": float(np.sum(np.asarray(dt_s, float)[outside])),
            "passed": n == 0}


def max_speed_check(cycle: PreparedCycle) -> dict:
    """Report where the cycle's target speed was capped to the vehicle's maximum speed.

    VECTO drives a target above the vehicle's maximum speed at that maximum; this is a note, not a failure,
    so the check passes and says how much of the cycle was capped (a ``warning`` when any was).
    """
    out = {"max_speed_kmh": cycle.max_speed_kmh, "capped_distance_m": cycle.capped_distance_m, "passed": True}
    if cycle.capped_distance_m > 0:
        out["warning"] = (f"the target speed of {cycle.capped_distance_m:.0f} m of cycle '{cycle.name}' lies above "
                          f"the vehicle's maximum speed {cycle.max_speed_kmh:g} km/h and was capped to it")
    return out


def run_checks(steps, energies, cycle: PreparedCycle, full_load, outside_map, aux_sum_w) -> dict:
    """Checks stored with the summary: energy balance, distance, full load / motoring / fuel-map flags, aux
    consistency, target speeds capped to the vehicle maximum speed."""
    e_engine = energies["e_fcmap_pos_kwh"] + energies["e_fcmap_neg_kwh"]
    e_sum = sum(energies[k] for k in BALANCE_TERMS if k in energies)
    residual = e_engine - e_sum
    rel = abs(residual) / energies["e_fcmap_pos_kwh"] if energies["e_fcmap_pos_kwh"] > 0 else np.inf
    dist = float(steps[-1, K.C_S2])
    on = steps[:, K.C_ENG_ON] > 0.5
    n_rpm = 0.5 * (steps[:, K.C_WE1] + steps[:, K.C_WE2]) / RPM_TO_RAD_PER_S
    t_fc = steps[:, K.C_TFC]
    tol = 1e-6 * (1.0 + np.abs(t_fc))
    t_static = np.asarray(full_load.max_torque(n_rpm), float)
    t_motor = np.asarray(full_load.motoring_torque(n_rpm), float)
    over_dyn = on & (t_fc > steps[:, K.C_TFULL] + tol)
    over_static = on & (t_fc > t_static + tol)
    below = on & (t_fc < t_motor - tol)
    flag_fl = steps[:, K.C_FLAG_FL] > 0.5
    flag_drag = steps[:, K.C_FLAG_DRAG] > 0.5
    unflagged_fl = int(np.sum((over_dyn | over_static) & ~flag_fl))
    unflagged_drag = int(np.sum(below & ~flag_drag))
    aux_loop = steps[:, K.C_PAUX]
    aux_dev = float(np.max(np.abs(aux_loop[on] - aux_sum_w[on]) / np.maximum(1.0, np.abs(aux_sum_w[on])))) if on.any() else 0.0
    checks = {
        "energy_balance": {
            "engine_work_kwh": e_engine, "sum_of_terms_kwh": e_sum, "residual_kwh": residual,
            "relative_to_positive_engine_work": rel, "tolerance": ENERGY_BALANCE_TOLERANCE,
            "passed": bool(rel <= ENERGY_BALANCE_TOLERANCE),
        },
        "distance": {
            "driven_m": dist, "cycle_length_m": cycle.length_m, "tolerance_m": DISTANCE_TOLERANCE_M,
            "passed": bool(abs(dist - cycle.length_m) <= DISTANCE_TOLERANCE_M),
            "note": cycle.note,
        },
        "full_load": {
            "steps_above_full_load": int(np.sum(over_dyn | over_static)), "flagged": int(np.sum(flag_fl)),
            "unflagged": unflagged_fl, "passed": unflagged_fl == 0,
        },
        "motoring": {
            "steps_below_motoring": int(np.sum(below)), "flagged": int(np.sum(flag_drag)),
            "unflagged": unflagged_drag, "passed": unflagged_drag == 0,
        },
        "fuel_map": fuel_map_check(steps[:, K.C_DT], outside_map),
        "max_speed": max_speed_check(cycle),
        "auxiliaries": {
            "max_relative_deviation_loop_vs_models": aux_dev, "passed": bool(aux_dev <= 1e-6),
        },
    }
    checks["passed"] = all(v["passed"] for v in checks.values() if isinstance(v, dict))
    return checks


MODAL_UNITS = {
    "time_s": "s", "dt_s": "s", "distance_m": "m", "speed_target_kmh": "km/h", "speed_kmh": "km/h",
    "acceleration_m_per_s2": "m/s2", "gradient_percent": "%", "gear": "-", "engine_speed_rpm": "rpm",
    "engine_torque_nm": "N m", "engine_torque_out_nm": "N m", "engine_torque_full_nm": "N m",
    "engine_torque_drag_nm": "N m", "p_wheel_kw": "kW", "p_air_kw": "kW", "p_roll_kw": "kW", "p_grad_kw": "kW",
    "p_inertia_kw": "kW", "p_brake_kw": "kW", "p_gbx_loss_kw": "kW", "p_axle_loss_kw": "kW", "p_ret_loss_kw": "kW",
    "p_clutch_loss_kw": "kW", "p_aux_kw": "kW", "p_eng_inertia_kw": "kW", "p_gbx_inertia_kw": "kW",
    "p_fcmap_kw": "kW", "fuel_map_g_per_h": "g/h", "fuel_g_per_h": "g/h", "driver_action": "-",
    "engine_on": "-", "clutch_slip": "-", "traction_interruption": "-", "flag_full_load": "-",
    "flag_below_motoring": "-", "flag_outside_fuel_map": "-", "flag_alternator_capped": "-",
}


def modal_frame(result: MissionResult) -> pd.DataFrame:
    """One row per simulation step (see :mod:`pipeline.sim` for the column meanings)."""
    st = result.steps
    dt = st[:, K.C_DT]
    actions = np.asarray(K.ACTION_NAMES, dtype=object)[st[:, K.C_ACTION].astype(int)]
    df = pd.DataFrame({
        "time_s": st[:, K.C_T] + 0.5 * dt,
        "dt_s": dt,
        "distance_m": st[:, K.C_S2],
        "speed_target_kmh": st[:, K.C_VT] * 3.6,
        "speed_kmh": 0.5 * (st[:, K.C_V1] + st[:, K.C_V2]) * 3.6,
        "acceleration_m_per_s2": st[:, K.C_A],
        "gradient_percent": st[:, K.C_GRAD],
        "gear": st[:, K.C_GEAR].astype(np.int64),
        "engine_speed_rpm": 0.5 * (st[:, K.C_WE1] + st[:, K.C_WE2]) / RPM_TO_RAD_PER_S,
        "engine_torque_nm": st[:, K.C_TFC],
        "engine_torque_out_nm": st[:, K.C_TOUT],
        "engine_torque_full_nm": st[:, K.C_TFULL],
        "engine_torque_drag_nm": st[:, K.C_TDRAG],
        "p_wheel_kw": st[:, K.C_PWHEEL] / 1e3,
        "p_air_kw": st[:, K.C_PAIR] / 1e3,
        "p_roll_kw": st[:, K.C_PROLL] / 1e3,
        "p_grad_kw": st[:, K.C_PGRAD] / 1e3,
        "p_inertia_kw": st[:, K.C_PINV] / 1e3,
        "p_brake_kw": st[:, K.C_PBRAKE] / 1e3,
        "p_gbx_loss_kw": st[:, K.C_PGBX] / 1e3,
        "p_axle_loss_kw": st[:, K.C_PAXLE] / 1e3,
        "p_ret_loss_kw": st[:, K.C_PRET] / 1e3,
        "p_clutch_loss_kw": st[:, K.C_PCLUTCH] / 1e3,
        "p_aux_kw": st[:, K.C_PAUX] / 1e3,
        "p_eng_inertia_kw": st[:, K.C_PINE] / 1e3,
        "p_gbx_inertia_kw": st[:, K.C_PING] / 1e3,
        "p_fcmap_kw": st[:, K.C_PFC] / 1e3,
        "fuel_map_g_per_h": result.fuel_map_g_per_h,
        "fuel_g_per_h": result.fuel_g_per_h,
        "driver_action": pd.array(actions.astype(str), dtype="string"),
        "engine_on": st[:, K.C_ENG_ON] > 0.5,
        "clutch_slip": st[:, K.C_SLIP] > 0.5,
        "traction_interruption": st[:, K.C_TI] > 0.5,
        "flag_full_load": st[:, K.C_FLAG_FL] > 0.5,
        "flag_below_motoring": st[:, K.C_FLAG_DRAG] > 0.5,
        "flag_outside_fuel_map": result.outside_map,
        "flag_alternator_capped": np.asarray(result.extra.get("alternator_capped", np.zeros(len(st), bool)), bool),
    })
    comps = result.extra.get("components")
    if comps is not None and comps.infos:
        from .component_setup import component_frame_columns

        for col, v in component_frame_columns(comps.infos, st).items():
            df[col] = v
    for name, p in result.aux_powers_w.items():
        col = "p_aux_" + "".join(ch if ch.isalnum() else "_" for ch in name.lower()) + "_kw"
        df[col] = p / 1e3
    return df


def _iterate_charge_balance(setup: SimulationSetup, cycle: PreparedCycle, comps, steps):
    """Charge balance ``iterate``: the mission is simulated again from the SOC it ended with until
    ``|SOC_end - SOC_start| <= SOC_BALANCE_TOLERANCE`` (at most ``MAX_BALANCE_ITERATIONS`` repeats); returns the
    last run's steps, its components and the number of repeats."""
    from .component_setup import MAX_BALANCE_ITERATIONS, SOC_BALANCE_TOLERANCE

    batt = [i for i in comps.infos if i.kind == "electrical-system" and i.has_battery]
    if not batt or batt[0].charge_balance != "iterate":
        return steps, comps, 0
    k = comps.infos.index(batt[0])
    n = 0
    while n < MAX_BALANCE_ITERATIONS:
        info = comps.infos[k]
        soc_end = float(steps[-1, info.first_col + 5])
        if abs(soc_end - info.soc_initial) <= SOC_BALANCE_TOLERANCE:
            break
        comps = comps.with_initial_soc(soc_end)
        steps = run_loop(setup, cycle, comps)
        n += 1
    return steps, comps, n


def component_summary(comps, steps, fuel_gh, k_line, engine_on, iterations) -> tuple[dict, float, float]:
    """Summary values of the components, the charge-balance fuel correction [g] and the crank-equivalent
    energy [J] of electrical demand not supplied while the engine was off (charged like the auxiliaries'
    engine-off energy by the stop/start correction).

    Charge balance (seed §4.3.4.1, footnote 19, "adapted Willans approach"): a mission ending with another
    battery energy than it started with is corrected by the fuel the engine would have needed to produce the
    difference, ``dFC = k * dE_mech * s_trac``: ``k`` the slope of the fuel rate over engine power of the fired
    steps (:func:`engine_line_slope`), ``dE_mech = -dE_stored / eta`` the mechanical energy of the stored
    energy difference with the mission's mean alternator-and-belt efficiency ``eta = E_alternator / E_crank``,
    ``s_trac`` the time share of the engine in traction (positive engine power) among the engine-on steps (in
    motoring no fuel is burnt).  ``fuel-correction`` always applies it; ``iterate`` repeats the mission from its
    end SOC first (:func:`_iterate_charge_balance`) and corrects only a remainder above the tolerance.
    """
    from .component_setup import SOC_BALANCE_TOLERANCE, column_name, electrical_results, whr_results

    out: dict = {}
    balance_g = 0.0
    e_off_j = 0.0
    dt = steps[:, K.C_DT]
    for k, info in enumerate(comps.infos):
        if info.kind == "whr":
            out.update(whr_results(info, steps, dt))
        if info.kind != "electrical-system":
            continue
        r = electrical_results(info, comps.cpar[k], comps.ctab, steps, dt)
        out.update(r)
        stem = column_name(info.name)
        e_crank = r[f"e_{stem}_kwh"]
        eta = r[f"e_{stem}_alternator_kwh"] / e_crank if e_crank > 0 else float(comps.cpar[k, 11]) * float(
            comps.cpar[k, 5])
        unsup_off = steps[:, info.first_col + 6] * dt
        e_off_j += float(np.sum(unsup_off[~engine_on])) / eta if eta > 0 else 0.0
        if not info.has_battery:
            continue
        on = engine_on
        p_fc = steps[:, K.C_PFC]
        s_trac = float(np.sum(dt[on & (p_fc > 0)]) / np.sum(dt[on])) if on.any() else 0.0
        d_stored_j = r[f"e_{stem}_battery_stored_kwh"] * 3.6e6
        d_soc = r["delta_soc_percent"] / 100.0
        apply = info.charge_balance == "fuel-correction" or abs(d_soc) > SOC_BALANCE_TOLERANCE
        corr = -k_line * s_trac * d_stored_j / eta if (apply and eta > 0) else 0.0
        balance_g += corr
        out.update({
            "charge_balance_method": info.charge_balance,
            "charge_balance_iterations": int(iterations),
            "charge_balance_efficiency": eta,
            "charge_balance_traction_share": s_trac,
            "fc_charge_balance_correction_g": corr,
        })
    return out, balance_g, e_off_j


#: Tolerance of the energy closure with components, relative to the positive engine work.
ENERGY_CLOSURE_TOLERANCE = 0.005


def energy_closure_check(comps, steps, energies) -> dict:
    """Energy closure with the components: engine work = wheel-side terms and losses + auxiliaries +, per
    component, the energy its chain delivers and loses (electrical system: consumers, alternator and belt
    losses, battery losses, energy stored in the battery from its SOC path; :func:`pipeline.sim.component_setup.
    electrical_closure`).  Fails beyond :data:`ENERGY_CLOSURE_TOLERANCE` of the positive engine work, and when
    the crank power the powertrain evaluation used differs from the components' own outputs.

    A WHR unit enters as the energy it delivers: at the crankshaft its (negative) crank energy, so that
    wheel-side terms + losses + auxiliaries = engine work + WHR mechanical energy; into the electrical bus as
    an input of the electrical system's chain (it relieves the alternator or charges the battery)."""
    from .component_setup import electrical_closure, whr_bus_input_kwh

    dt = steps[:, K.C_DT]
    e_engine = energies["e_fcmap_pos_kwh"] + energies["e_fcmap_neg_kwh"]
    e_mech = sum(energies[k] for k in BALANCE_TERMS if k != "e_components_kwh")
    terms: dict = {}
    e_comp = 0.0
    e_own = 0.0
    bus_in = whr_bus_input_kwh(comps, steps)
    for k, info in enumerate(comps.infos):
        e_crank = float(np.sum(steps[:, info.first_col] * dt)) / 3.6e6
        if info.kind == "electrical-system":
            cl = electrical_closure(info, comps.cpar[k], comps.ctab, steps, dt, bus_in)
            terms[info.name] = cl
            e_comp += cl["consumers_kwh"] + cl["curtailed_kwh"] + cl["alternator_and_belt_loss_kwh"] + \
                cl["battery_loss_kwh"] + cl["battery_stored_kwh"] - cl["whr_input_kwh"]
        elif info.kind == "whr":
            terms[info.name] = {"crank_kwh": e_crank, "electrical_kwh": bus_in}
            e_comp += e_crank
        e_own += e_crank
    residual = e_engine - (e_mech + e_comp)
    pos = energies["e_fcmap_pos_kwh"]
    rel = abs(residual) / pos if pos > 0 else np.inf
    loop_dev = abs(energies.get("e_components_kwh", 0.0) - e_own)
    return {"engine_work_kwh": e_engine, "wheel_losses_aux_kwh": e_mech, "components_kwh": e_comp,
            "residual_kwh": residual, "relative_to_positive_engine_work": rel,
            "tolerance": ENERGY_CLOSURE_TOLERANCE, "loop_vs_component_crank_kwh": loop_dev,
            "components": terms,
            "passed": bool(rel <= ENERGY_CLOSURE_TOLERANCE and loop_dev <= 1e-9 * max(1.0, abs(e_own)))}
