"""Decomposition of the urban-delivery FC-Map difference to VECTO 3.0.1 into measured causes.

Inputs: VECTO 3.0.1's modal results of the 12 t truck's UrbanDelivery reference-load run (``.vmod``, read with
the csv module), the job's gearbox, vehicle and engine files (json module), the mission cycle (``.vdri``) and,
from the package, the simulated run (its step array) and the fitted fuel map as a function ``fuel_rate(n, T)``.
The fuel of both runs is summed and the difference split along a chain of re-evaluations with the package's
fuel map, each link changing one thing (docs/validation.md, "FC-Map, urban delivery: measured causes"):

1. ``map``: VECTO's operating points ``(n, Tq_eng)`` in the package's map instead of VECTO's own values.
2. ``end_speed``: engaged steps with the clutch closed at the step-mean engine speed instead of the speed at
   the step's end (VECTO 3.0.1's reporting and evaluation), the same gearbox-input torque ``Tq_clutch``, the
   auxiliary torque at the mean speed and the engine's inertia torque ``I dω/dt``.
3. ``clutch_slip``: the steps in which VECTO 3.0.1 reports an engine speed other than the gear's (644.4 rpm and
   646.3 rpm while the clutch slips) evaluated as the package does: the engine at the higher of gear speed and
   idle speed, the full gearbox-input torque ``P_clutch / ω_gear`` (the slip loss is burnt).
4. ``gears``: every engaged VECTO step (whose power the engine can deliver there) in the gear the simulation is
   in at the same distance, at the same gearbox-input power.
5. What is then left is the difference of the two runs' trajectories, split into phases by position: standstill,
   the first ``LAUNCH_M`` after a stop, the last ``APPROACH_M`` before a stop, and the rest, whose neutral
   steps (traction interruptions, coasting) and engaged steps are separate rows.

The links telescope: the rows sum exactly to the total difference. Every step's fuel is spread uniformly over
the distance it covers when split by position.
"""
from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from decl_refs import JOB_12T

VMOD_URBAN = JOB_12T / "Results v3" / "12t Delivery Truck_UrbanDeliveryReferenceLoad.vmod"
VDRI_URBAN = (JOB_12T.parents[4] / "VectoCore" / "Resources" / "Declaration" / "MissionCycles"
              / "UrbanDelivery.vdri")
LAUNCH_M = 5.0      # launch phase: the first metres after a stop (the clutch slips over the first 2 m)
APPROACH_M = 30.0   # approach phase: the last metres before a stop
RPM = 2.0 * np.pi / 60.0


def read_vmod(path: Path = VMOD_URBAN) -> dict[str, np.ndarray]:
    """Columns of a VECTO ``.vmod`` by header name (empty cells NaN)."""
    with open(path, encoding="utf-8-sig", newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    return {h: np.array([float(r[i]) if r[i] != "" else np.nan for r in rows[1:]]) for i, h in enumerate(head)}


def _json_body(name: str) -> dict:
    return json.loads((JOB_12T / name).read_text(encoding="utf-8-sig"))["Body"]


@dataclass
class Driveline:
    """The job's gear ratios (index 0 = neutral), axle ratio, dynamic radius, idle speed and engine inertia."""

    ratios: np.ndarray
    axle: float
    r_dyn_m: float
    idle_rad_s: float
    inertia_kg_m2: float
    fld: np.ndarray   # full load: speed [rpm], torque [N m]

    @classmethod
    def from_job(cls) -> "Driveline":
        gbx = _json_body("12t Delivery Truck.vgbx")
        veh = _json_body("12t Delivery Truck.vveh")
        eng = _json_body("12t Delivery Truck.veng")
        gears = [float(g["Ratio"]) for g in gbx["Gears"]]
        with open(JOB_12T / eng["FullLoadCurve"], encoding="utf-8-sig", newline="") as f:
            fld = np.array([[float(r[0]), float(r[1])] for r in list(csv.reader(f))[1:] if r])
        return cls(np.array([0.0] + gears[1:]), gears[0], float(veh["rdyn"]) / 1000.0,
                   float(eng["IdlingSpeed"]) * RPM, float(eng["Inertia"]), fld)


def cycle_stops(path: Path = VDRI_URBAN) -> np.ndarray:
    """Distances of the cycle's stops (rows with a stop time), including the start and the end. [m]"""
    with open(path, encoding="utf-8-sig", newline="") as f:
        rows = list(csv.reader(f))[1:]
    return np.array([float(r[0]) for r in rows if r and float(r[3]) > 0])


def phase_weights(s1, s2, stand, stops):
    """Share of every step's distance in the launch and approach windows and in the rest (standstill: 0)."""
    length = np.maximum(s2 - s1, 1e-12)

    def inside(lo, hi):
        return np.clip(np.minimum(s2, hi) - np.maximum(s1, lo), 0.0, None) / length

    launch = sum(inside(s, s + LAUNCH_M) for s in stops)
    approach = sum(inside(s - APPROACH_M, s) for s in stops if s > 0)
    launch, approach = np.where(stand, 0.0, launch), np.where(stand, 0.0, approach)
    return launch, approach, np.where(stand, 0.0, 1.0 - launch - approach)


@dataclass
class VectoSteps:
    """VECTO 3.0.1's steps with the speeds derived from them (step-mean speed and constant acceleration)."""

    dt: np.ndarray
    s1: np.ndarray
    s2: np.ndarray
    v1: np.ndarray
    v2: np.ndarray
    gear: np.ndarray
    n_rpm: np.ndarray
    tq_eng: np.ndarray
    tq_clutch: np.ndarray
    p_clutch_w: np.ndarray
    p_aux_w: np.ndarray
    fc_map_gh: np.ndarray

    @classmethod
    def from_vmod(cls, d: dict) -> "VectoSteps":
        dt, v, a = d["dt [s]"], d["v_act [km/h]"] / 3.6, d["acc [m/s^2]"]
        s2 = d["dist [m]"]
        return cls(dt, np.concatenate([[0.0], s2[:-1]]), s2, np.maximum(v - 0.5 * a * dt, 0.0),
                   np.maximum(v + 0.5 * a * dt, 0.0), d["Gear [-]"].astype(int), d["n [1/min]"], d["Tq_eng [Nm]"],
                   d["Tq_clutch [Nm]"], d["Pe_clutch [kW]"] * 1e3, d["Paux [kW]"] * 1e3, d["FC-Map [g/h]"])

    def gear_speeds(self, dl: Driveline, gear=None):
        """Gearbox-input speed at the start and end of every step in ``gear`` (default the step's). [rad/s]"""
        k = dl.axle * dl.ratios[self.gear if gear is None else gear] / dl.r_dyn_m
        return self.v1 * k, self.v2 * k


def _engine_point(dl: Driveline, w_g1, w_g2, tq_gear_in, p_aux, dt):
    """Package convention: engine at the higher of gear and idle speed at both ends, evaluated at the mean;
    torque = gearbox-input torque + auxiliary torque at the mean speed + inertia torque I dω/dt."""
    w1, w2 = np.maximum(w_g1, dl.idle_rad_s), np.maximum(w_g2, dl.idle_rad_s)
    wm = 0.5 * (w1 + w2)
    return wm / RPM, tq_gear_in + p_aux / wm + dl.inertia_kg_m2 * (w2 - w1) / dt


def decompose(vm: VectoSteps, ours: dict, fuel_rate, dl: Driveline, stops) -> dict:
    """Rows [g] of the decomposition (module docstring) and the measured quantities behind them.

    ``ours``: the simulated run's step arrays ``dt, s1, s2, v1, v2, gear, n_rpm`` (step mean) and its
    ``fc_map_gh`` (package fuel map at its own points); ``fuel_rate(n_rpm, T_nm)``: the package's fuel map."""
    g, dt = vm.gear, vm.dt
    eng = g > 0
    stand_v = (vm.s2 - vm.s1 < 1e-9) & (vm.v1 < 1e-9) & (vm.v2 < 1e-9)
    w_g1, w_g2 = vm.gear_speeds(dl)
    slip = eng & (np.abs(vm.n_rpm - w_g2 / RPM) > 0.01 * vm.n_rpm)
    closed = eng & ~slip
    gram = lambda gh, w=1.0: float(np.sum(gh * dt * w)) / 3600.0  # noqa: E731

    f_vecto = vm.fc_map_gh
    f_map = fuel_rate(vm.n_rpm, vm.tq_eng)
    # link 2: step-mean speed, same gearbox-input torque; the first step after a traction interruption keeps
    # VECTO's inertia torque (its engine speed before the step is VECTO's own, not the gear's)
    n_mean, t_mean = _engine_point(dl, w_g1, w_g2, vm.tq_clutch, vm.p_aux_w, dt)
    prev_gear = np.concatenate([[0], g[:-1]])
    first = closed & (prev_gear != g)
    t_first = vm.tq_eng - vm.p_aux_w / (vm.n_rpm * RPM) + vm.p_aux_w / (n_mean * RPM)
    t_mean = np.where(first, t_first, t_mean)
    f_conv = f_map.copy()
    f_conv[closed] = fuel_rate(n_mean[closed], t_mean[closed])
    # link 3: clutch slip: gearbox-input torque from the clutch power at the gear's end speed (VECTO 3.0.1's
    # power convention), engine at idle where the gear turns slower
    with np.errstate(divide="ignore", invalid="ignore"):
        t_slip_in = np.where(w_g2 > 0, vm.p_clutch_w / w_g2, 0.0)
    n_s, t_s = _engine_point(dl, w_g1, w_g2, t_slip_in, vm.p_aux_w, dt)
    f_slip = f_conv.copy()
    f_slip[slip] = fuel_rate(n_s[slip], t_s[slip])
    # link 4: the simulation's gear at the same distance, same gearbox-input power
    mid = 0.5 * (vm.s1 + vm.s2)
    j = np.clip(np.searchsorted(ours["s2"], mid, side="right"), 0, len(ours["s2"]) - 1)
    g_ours = ours["gear"][j].astype(int)
    t_in = np.where(slip, t_slip_in, vm.tq_clutch)
    w_gm = 0.5 * (w_g1 + w_g2)
    p_in = t_in * w_gm
    g_alt = np.where(eng & (g_ours > 0), g_ours, g)
    wa1, wa2 = vm.gear_speeds(dl, g_alt)
    wam = 0.5 * (wa1 + wa2)
    with np.errstate(divide="ignore", invalid="ignore"):
        n_a, t_a = _engine_point(dl, wa1, wa2, np.where(wam > 0, p_in / wam, 0.0), vm.p_aux_w, dt)
    t_full = np.interp(n_a, dl.fld[:, 0], dl.fld[:, 1])
    regear = eng & (g_alt != g) & (t_a <= t_full)
    f_gear = f_slip.copy()
    f_gear[regear] = fuel_rate(n_a[regear], t_a[regear])

    # link 5: the trajectories, by phase
    stand_o = (ours["s2"] - ours["s1"] < 1e-9) & (ours["v1"] < 1e-9) & (ours["v2"] < 1e-9)
    lv, av, rv = phase_weights(vm.s1, vm.s2, stand_v, stops)
    lo, ao, ro = phase_weights(ours["s1"], ours["s2"], stand_o, stops)
    fo, dto = ours["fc_map_gh"], ours["dt"]
    og = lambda w: float(np.sum(fo * dto * w)) / 3600.0  # noqa: E731
    neutral_o, neutral_v = ours["gear"] == 0, g == 0
    rows = {
        "map": gram(f_map - f_vecto),
        "end_speed": gram(f_conv - f_map),
        "clutch_slip": gram(f_slip - f_conv),
        "gears": gram(f_gear - f_slip),
        "standstill": og(stand_o) - gram(f_gear, stand_v),
        "launch": og(lo) - gram(f_gear, lv),
        "approach": og(ao) - gram(f_gear, av),
        "traction_interruptions": og(ro * neutral_o) - gram(f_gear, rv * neutral_v),
        "engaged_rest": og(ro * ~neutral_o) - gram(f_gear, rv * ~neutral_v),
    }
    fuel_ours, fuel_vecto = og(1.0), gram(f_vecto)
    moving_v, moving_o = ~stand_v, ~stand_o
    idle_fc = float(np.median(f_vecto[stand_v]))
    held = moving_v & neutral_v & (vm.n_rpm > dl.idle_rad_s / RPM + 5.0) & (vm.tq_eng > 0)

    def upshift_speeds(gear, n_end):
        idx = np.flatnonzero(gear > 0)
        up = idx[:-1][gear[idx[1:]] > gear[idx[:-1]]]
        return n_end[up]

    return {
        "rows_g": rows,
        "fuel_ours_g": fuel_ours,
        "fuel_vecto_g": fuel_vecto,
        "distance_m": float(vm.s2[-1]),
        "approach_time_s": (float(np.sum(dto * ao)), float(np.sum(dt * av))),
        "launch_time_s": (float(np.sum(dto * lo)), float(np.sum(dt * lv))),
        "idle_fc_g_per_h": idle_fc,
        "neutral_moving_time_s": (float(np.sum(dto[moving_o & neutral_o])), float(np.sum(dt[moving_v & neutral_v]))),
        "vecto_held_speed": (float(np.sum(dt[held])), gram(f_vecto, held)),
        "regear_steps": (int(np.sum(regear)), int(np.sum(eng & (g_alt != g) & ~regear))),
        "upshifts": (len(upshift_speeds(ours["gear"], ours["n2_rpm"])), len(upshift_speeds(g, vm.n_rpm))),
        "upshift_speed_median_rpm": (float(np.median(upshift_speeds(ours["gear"], ours["n2_rpm"]))),
                                     float(np.median(upshift_speeds(g, vm.n_rpm)))),
        "gear_time_s": ({k: float(np.sum(dto[moving_o & (ours["gear"] == k)])) for k in range(1, len(dl.ratios))},
                        {k: float(np.sum(dt[moving_v & (g == k)])) for k in range(1, len(dl.ratios))}),
        "closed_steps": int(np.sum(closed)), "slip_steps": int(np.sum(slip)),
    }


def ours_from_steps(steps, fc_map_gh) -> dict:
    """The step arrays :func:`decompose` reads, from a simulated run (``MissionResult.steps``)."""
    from pipeline.sim import kernel as K

    return {"dt": steps[:, K.C_DT], "s1": steps[:, K.C_S1], "s2": steps[:, K.C_S2], "v1": steps[:, K.C_V1],
            "v2": steps[:, K.C_V2], "gear": steps[:, K.C_GEAR].astype(int),
            "n_rpm": 0.5 * (steps[:, K.C_WE1] + steps[:, K.C_WE2]) / RPM, "n2_rpm": steps[:, K.C_WE2] / RPM,
            "fc_map_gh": np.asarray(fc_map_gh, float)}


def read_vmap(path: Path = JOB_12T / "12t Delivery Truck.vmap") -> dict[float, dict[float, float]]:
    """The engine's ``.vmap``: fuel [g/h] by speed [rpm] and torque [N m]."""
    out: dict[float, dict[float, float]] = {}
    with open(path, encoding="utf-8-sig", newline="") as f:
        for r in list(csv.reader(f))[1:]:
            if r:
                out.setdefault(float(r[0]), {})[float(r[1])] = float(r[2])
    return out


def cell_diagonal_values(vmap: dict, n_rpm: float, t_nm: float) -> tuple[float, float]:
    """Linear interpolation of the ``.vmap`` in the rectangle of grid points around ``(n, T)`` on either of
    its two triangulations: diagonal from (n_lo, T_lo) to (n_hi, T_hi), and from (n_lo, T_hi) to (n_hi, T_lo).
    NaN, NaN where the four corners are not all map points (the cells along the full-load and motoring rows)."""
    speeds = sorted(vmap)
    k = int(np.searchsorted(speeds, n_rpm, side="right")) - 1
    if k < 0 or k + 1 >= len(speeds):
        return np.nan, np.nan
    na, nb = speeds[k], speeds[k + 1]
    common = sorted(set(vmap[na]) & set(vmap[nb]))
    m = int(np.searchsorted(common, t_nm, side="right")) - 1
    if m < 0 or m + 1 >= len(common):
        return np.nan, np.nan
    tc, td = common[m], common[m + 1]
    inner = [t for t in set(vmap[na]) | set(vmap[nb]) if tc < t < td]
    if inner:
        return np.nan, np.nan
    u, w = (n_rpm - na) / (nb - na), (t_nm - tc) / (td - tc)
    ac, bc, ad, bd = vmap[na][tc], vmap[nb][tc], vmap[na][td], vmap[nb][td]
    f_main = ac + u * (bc - ac) + w * (bd - bc) if w <= u else ac + w * (ad - ac) + u * (bd - ad)
    f_anti = (ac + u * (bc - ac) + w * (ad - ac) if u + w <= 1.0
              else bd + (1.0 - u) * (ad - bd) + (1.0 - w) * (bc - bd))
    return f_main, f_anti


#: Row labels of the table in docs/validation.md, in table order.
ROW_LABELS = {
    "map": "fuel map: VECTO's points `(n, Tq_eng)` in the package's map",
    "end_speed": "engine speed of the step's end (VECTO 3.0.1) instead of the step mean, clutch closed",
    "clutch_slip": "clutch-slip steps: 644.4 / 646.3 rpm and the clutch power (VECTO 3.0.1) instead of idle and "
                   "the gearbox-input torque",
    "gears": "gear choice: VECTO's steps in the simulation's gear at the same distance and gearbox-input power",
    "traction_interruptions": "traction interruptions and coasting (neutral while moving, outside the windows "
                              "below)",
    "approach": "last 30 m before the stops",
    "standstill": "standstill",
    "launch": "first 5 m after the stops",
    "engaged_rest": "rest of the engaged driving",
}


def markdown_rows(res: dict) -> str:
    """The decomposition table of docs/validation.md: row, fuel [g], [g/km], share of VECTO's FC-Map."""
    ref, km = res["fuel_vecto_g"], res["distance_m"] / 1000.0
    lines = ["| cause | fuel [g] | FC-Map [g/km] | of VECTO's FC-Map |", "|---|---|---|---|"]
    for key, label in ROW_LABELS.items():
        g = res["rows_g"][key]
        lines.append(f"| {label} | {g:+.1f} | {g / km:+.3f} | {100 * g / ref:+.3f} % |")
    tot = res["fuel_ours_g"] - ref
    lines.append(f"| **sum: simulation − VECTO 3.0.1** | **{tot:+.1f}** | **{tot / km:+.3f}** "
                 f"| **{100 * tot / ref:+.3f} %** |")
    return "\n".join(lines)


def urban_reference_decomposition(inputs, result) -> dict:
    """:func:`decompose` of the simulated urban-delivery reference-load run ``result`` (``MissionResult``)."""
    from pipeline.models.fuel_map import engine_fuel_rate

    def fuel_rate(n, t):
        return np.asarray(engine_fuel_rate(inputs.fuel_map, inputs.full_load, n, t)[0], float)

    return decompose(VectoSteps.from_vmod(read_vmod()), ours_from_steps(result.steps, result.fuel_map_g_per_h),
                     fuel_rate, Driveline.from_job(), cycle_stops())


if __name__ == "__main__":
    import sys
    import tempfile

    from run_12t import simulate_12t

    inputs, results = simulate_12t(Path(tempfile.mkdtemp()))
    res = urban_reference_decomposition(inputs, results[("urban-delivery", "reference")])
    sys.stdout.write(markdown_rows(res) + "\n")
    for k, v in res.items():
        if k != "rows_g":
            sys.stdout.write(f"{k}: {v}\n")


def effective_mass_by_gear(d: dict, dl: Driveline) -> dict[int, tuple[float, float]]:
    """Median vehicle mass [kg] that VECTO 3.0.1's accelerating steps (clutch closed, a > 0.5 m/s², same gear as
    the step before) imply per gear, ``(m_a, m_b)``: with ``Tq_clutch`` read as the physical gearbox-input torque
    (``m_a``), and read as the step-mean power over the end speed (``m_b``: torque × end / mean speed). Wheel
    force = torque × axle and gear ratio / r_dyn less the gearbox and axle loss torque, less the rolling, air and
    gradient forces (``P / v_mean`` of the ``.vmod``), over the acceleration."""
    vm = VectoSteps.from_vmod(d)
    v, a, g = d["v_act [km/h]"] / 3.6, d["acc [m/s^2]"], vm.gear
    w1, w2 = vm.gear_speeds(dl)
    prev = np.concatenate([[0], g[:-1]])
    sel = (g > 0) & (np.abs(vm.n_rpm - w2 / RPM) <= 0.01 * vm.n_rpm) & (prev == g) & (a > 0.5) & (v > 1.0)
    k = dl.axle * dl.ratios[g] / dl.r_dyn_m
    wm = 0.5 * (w1 + w2)
    with np.errstate(divide="ignore", invalid="ignore"):
        loss_t = (d["Ploss GB [kW]"] + d["Ploss Diff [kW]"]) * 1e3 / wm
        f_res = (d["Proll [kW]"] + d["Pair [kW]"] + d["Pgrad [kW]"]) * 1e3 / v
        m_a = ((vm.tq_clutch - loss_t) * k - f_res) / a
        m_b = ((vm.tq_clutch * w2 / wm - loss_t) * k - f_res) / a
    return {int(x): (float(np.median(m_a[sel & (g == x)])), float(np.median(m_b[sel & (g == x)])))
            for x in np.unique(g[sel])}
