"""Gear-shift model: declaration shift polygons from the engine full-load curve, MT/AMT shift parameters.

Sources
-------
VECTO user manual ``3-simulation-models/GearShift.md``, ``GearShift_AMT.md`` and ``GearShift_MT.md``
("Computation of Shift Polygons in Declaration Mode (According to ACEA Whitebook 2016)") and seed §4.6.2.
The polygon construction implemented here (characteristic points, shift lines and the two exceptions):

Characteristic values of the (gear-limited) full-load curve ``T_fl(n)``
    ``n_idle``; ``T_max``; rated speed ``n_rated`` (speed of maximum power); ``n_95h`` (highest speed with 95 %
    of the maximum power); ``T_drag,max`` (most negative motoring torque); ``n_85kmh`` (engine speed at
    85 km/h in the highest gear); ``n_Vhigh = min(n_85kmh, n_rated)``; ratio step of the two highest gears
    ``k = i_(n-1) / i_n - 1``.
Points ``(n, T)``
    ``P1 = (n_idle/2, 0)``, ``P2 = (1.1 n_idle, 0)``, ``P3 = (0.9 n_Vhigh, T_fl(0.9 n_Vhigh))``,
    ``P4 = (n_Vhigh (1 + k/3), 0)``, ``P5 = (n_95h, T_max)``, ``P6`` = point of line ``P1-P3`` at
    ``n = P2.n``, ``P7`` = point of line ``P2-P5`` at ``n = P4.n``.
Shift lines
    downshift: ``(P2.n, 1.1 T_drag,max) - P6 - P3``; upshift: ``(P4.n, 1.1 T_drag,max) - P7 - P5``.
Exception 1 (margin to the max-torque line, downshift)
    For speeds up to ``0.95 P3.n`` the downshift line must stay below ``0.98 T_fl(n)``; where it does not,
    the line ``L1 = P6-P3`` is shifted parallel (towards higher speed) until it satisfies the margin.
Exception 2 (minimal distance between downshift and upshift lines)
    An upshift from gear ``g`` must land at least 7 % in engine speed right of the downshift line of
    ``g+1``; a downshift must land at least 7 % left of the upshift line of ``g-1``.  Speeds and torques are
    transferred between gears at constant power through the ratio step.

Lines are stored as engine speed over engine torque (``n_down(T)``, ``n_up(T)``); below the first point the
speed of the first point holds, above the last point the last segment is extrapolated.  An operating point
``(n, T)`` is *below/left of* the downshift line when ``n < n_down(T)`` and *above/right of* the upshift line
when ``n > n_up(T)`` (GearShift.md).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from .engine import full_load_power_curve_max, n95h_speed

#: Margin of the downshift line to the full-load curve (exception 1). [-]
DOWNSHIFT_FLD_MARGIN = 0.98
#: Speed range of the margin check relative to P3 (exception 1). [-]
DOWNSHIFT_FLD_MARGIN_SPEED_FACTOR = 0.95
#: Minimal engine-speed distance between a gear's shift line and the neighbour's opposite line (exception 2).
SHIFT_LINE_RPM_MARGIN = 0.07
#: Reference vehicle speed for ``n_85kmh``. [km/h]
REFERENCE_SPEED_KMH = 85.0

#: Default traction interruption by gearbox type (METHOD.md; seed §4.6.4 for DCT). [s]
DEFAULT_TRACTION_INTERRUPTION_S = {"MT": 2.0, "AMT": 1.0, "AT": 0.0, "DCT": 0.0}
#: Default minimum time between two gear shifts (GearShift_AMT.md: "Declaration Mode: 2 s"); vehicle.yaml
#: ``shift.min_shift_time_s`` overrides it.
MIN_TIME_BETWEEN_SHIFTS_S = 2.0


@dataclass(frozen=True)
class ShiftPolygon:
    """Up- and downshift lines of one gear, engine speed over engine torque."""

    gear: int
    downshift_torque_nm: np.ndarray
    downshift_speed_rpm: np.ndarray
    upshift_torque_nm: np.ndarray
    upshift_speed_rpm: np.ndarray

    @staticmethod
    def _line_speed(torques, speeds, torque):
        t = np.asarray(torque, float)
        out = np.interp(t, torques, speeds)
        if len(torques) >= 2 and torques[-1] > torques[-2]:
            slope = (speeds[-1] - speeds[-2]) / (torques[-1] - torques[-2])
            out = np.where(t > torques[-1], speeds[-1] + slope * (t - torques[-1]), out)
        return out

    def downshift_speed(self, torque_nm):
        """Downshift-line engine speed at a torque. [rpm]"""
        return self._line_speed(self.downshift_torque_nm, self.downshift_speed_rpm, torque_nm)

    def upshift_speed(self, torque_nm):
        """Upshift-line engine speed at a torque. [rpm]"""
        return self._line_speed(self.upshift_torque_nm, self.upshift_speed_rpm, torque_nm)

    def below_downshift(self, speed_rpm, torque_nm):
        """True where the operating point lies left of (below) the downshift line."""
        return np.asarray(speed_rpm, float) < self.downshift_speed(torque_nm)

    def above_upshift(self, speed_rpm, torque_nm):
        """True where the operating point lies right of (above) the upshift line."""
        return np.asarray(speed_rpm, float) > self.upshift_speed(torque_nm)


@dataclass(frozen=True)
class CharacteristicPoints:
    """Characteristic values and points P1..P7 of the declaration shift polygon of one gear."""

    n_idle: float
    n_rated: float
    n_95h: float
    n_85kmh: float
    n_vhigh: float
    ratio_step: float
    t_max: float
    t_drag_max: float
    points: dict


def _line_at(p_a, p_b, n):
    """Torque of the straight line through points ``p_a``, ``p_b`` (each (n, T)) at speed ``n``."""
    (na, ta), (nb, tb) = p_a, p_b
    return ta + (tb - ta) * (n - na) / (nb - na)


def characteristic_points(full_load_speed_rpm, full_load_torque_nm, motoring_torque_nm, idle_speed_rpm: float,
                          gear_ratios: Sequence[float], axle_ratio: float, dynamic_wheel_radius_m: float
                          ) -> CharacteristicPoints:
    """Characteristic speeds and points P1..P7 of the declaration shift polygons (see module docstring)."""
    n = np.asarray(full_load_speed_rpm, float)
    t = np.asarray(full_load_torque_nm, float)
    _, n_rated = full_load_power_curve_max(n, t)
    n95 = n95h_speed(n, t)
    omega_wheel = REFERENCE_SPEED_KMH / 3.6 / dynamic_wheel_radius_m
    n85 = omega_wheel * gear_ratios[-1] * axle_ratio * 60.0 / (2.0 * np.pi)
    n_vhigh = min(n85, n_rated)
    step = gear_ratios[-2] / gear_ratios[-1] - 1.0 if len(gear_ratios) >= 2 else 0.0
    t_max = float(t.max())
    t_drag = float(np.min(motoring_torque_nm))
    p1 = (idle_speed_rpm / 2.0, 0.0)
    p2 = (1.1 * idle_speed_rpm, 0.0)
    p3 = (0.9 * n_vhigh, float(np.interp(0.9 * n_vhigh, n, t)))
    p4 = (n_vhigh * (1.0 + step / 3.0), 0.0)
    p5 = (n95, t_max)
    p6 = (p2[0], _line_at(p1, p3, p2[0]))
    p7 = (p4[0], _line_at(p2, p5, p4[0]))
    return CharacteristicPoints(idle_speed_rpm, n_rated, n95, n85, n_vhigh, step, t_max, t_drag,
                                {"P1": p1, "P2": p2, "P3": p3, "P4": p4, "P5": p5, "P6": p6, "P7": p7})


def _base_lines(cp: CharacteristicPoints, fl_speed, fl_torque):
    p2, p3, p4, p5, p6, p7 = (cp.points[k] for k in ("P2", "P3", "P4", "P5", "P6", "P7"))
    t_low = 1.1 * cp.t_drag_max
    # exception 1: parallel shift of L1 = P6-P3 so that T_L1(n) <= 0.98 T_fl(n) for n <= 0.95 P3.n
    slope = (p3[1] - p6[1]) / (p3[0] - p6[0])  # Nm per rpm
    check_n = np.unique(np.concatenate([fl_speed, [p2[0], DOWNSHIFT_FLD_MARGIN_SPEED_FACTOR * p3[0]]]))
    check_n = check_n[(check_n >= p2[0]) & (check_n <= DOWNSHIFT_FLD_MARGIN_SPEED_FACTOR * p3[0])]
    shift = 0.0
    if check_n.size and slope > 0:
        margin_t = DOWNSHIFT_FLD_MARGIN * np.interp(check_n, fl_speed, fl_torque)
        line_n_at_margin = p6[0] + (margin_t - p6[1]) / slope
        shift = max(0.0, float(np.max(check_n - line_n_at_margin)))
    # shifted line: n_L1(T) = p6.n + shift + (T - p6.T)/slope ; corner with the vertical n = P2.n
    t6 = p6[1] - slope * shift
    down = [(t_low, p2[0])]
    if t6 > t_low:
        down.append((t6, p2[0]))
        down.append((p3[1], p3[0] + shift))
    else:  # line already right of P2.n at the bottom torque
        down = [(t_low, p6[0] + shift + (t_low - p6[1]) / slope), (p3[1], p3[0] + shift)]
    up = [(t_low, p4[0]), (p7[1], p4[0]), (p5[1], p5[0])]
    return np.array(down), np.array(up), shift


def _line_eval(line, torque):
    poly = ShiftPolygon(0, line[:, 0], line[:, 1], line[:, 0], line[:, 1])
    return poly.downshift_speed(torque)


def _simplify(torque, speed, tol=1e-9):
    """Drop collinear interior points of a polyline (speed over torque)."""
    torque = np.asarray(torque, float)
    speed = np.asarray(speed, float)
    if torque.size <= 2:
        return torque, speed
    t0, t1, t2 = torque[:-2], torque[1:-1], torque[2:]
    n0, n1, n2 = speed[:-2], speed[1:-1], speed[2:]
    n_lin = n0 + (n2 - n0) * (t1 - t0) / (t2 - t0)
    keep = np.concatenate([[True], np.abs(n_lin - n1) > tol * np.maximum(1.0, np.abs(n1)), [True]])
    return torque[keep], speed[keep]


def _combine(line_a, line_b_torque, line_b_speed, take_max: bool, t_lo: float):
    """Exact pointwise max (or min) of two piecewise-linear lines ``n(T)``: breakpoints of both plus the
    crossing points between them; the result is returned as a simplified polyline from ``t_lo`` on."""
    ta = line_a[:, 0]
    grid = np.unique(np.concatenate([ta, line_b_torque]))
    grid = grid[grid >= t_lo]
    na = _line_eval(line_a, grid)
    nb = _line_eval(np.column_stack([line_b_torque, line_b_speed]), grid)
    d = na - nb
    cross = np.flatnonzero(d[:-1] * d[1:] < 0)
    if cross.size:
        tc = grid[cross] - d[cross] * (grid[cross + 1] - grid[cross]) / (d[cross + 1] - d[cross])
        grid = np.unique(np.concatenate([grid, tc]))
        na = _line_eval(line_a, grid)
        nb = _line_eval(np.column_stack([line_b_torque, line_b_speed]), grid)
    n = np.maximum(na, nb) if take_max else np.minimum(na, nb)
    return _simplify(grid, n)


def declaration_shift_polygons(full_load_speed_rpm, full_load_torque_nm, motoring_torque_nm,
                               idle_speed_rpm: float, gear_ratios: Sequence[float], axle_ratio: float,
                               dynamic_wheel_radius_m: float,
                               gear_max_torque_nm: Sequence[float | None] | None = None,
                               rpm_margin: float = SHIFT_LINE_RPM_MARGIN) -> list[ShiftPolygon]:
    """Shift polygons of every gear from the engine full-load curve (VECTO declaration method).

    Parameters
    ----------
    full_load_speed_rpm, full_load_torque_nm, motoring_torque_nm : array_like
        Engine full-load and motoring curves. [rpm], [N m], [N m]
    idle_speed_rpm : float
        Engine idle speed. [rpm]
    gear_ratios : sequence of float
        Ratios of gears 1..n. [-]
    axle_ratio : float
        Axle ratio. [-]
    dynamic_wheel_radius_m : float
        Dynamic tyre radius. [m]
    gear_max_torque_nm : sequence, optional
        Gearbox input-torque limit per gear (None = none); the full-load curve is cropped per gear
        (GearShift.md).
    rpm_margin : float
        Exception 2 margin, 7 %.

    Returns
    -------
    list of ShiftPolygon
        One polygon per gear (gear numbers 1..n).
    """
    fl_n = np.asarray(full_load_speed_rpm, float)
    fl_t = np.asarray(full_load_torque_nm, float)
    ng = len(gear_ratios)
    limits = list(gear_max_torque_nm or [None] * ng)
    base = []
    cache: dict = {}
    for g in range(ng):
        key = limits[g]
        if key not in cache:
            t_g = np.minimum(fl_t, key) if key is not None else fl_t
            cp = characteristic_points(fl_n, t_g, motoring_torque_nm, idle_speed_rpm, gear_ratios, axle_ratio,
                                       dynamic_wheel_radius_m)
            down, up, _ = _base_lines(cp, fl_n, t_g)
            cache[key] = (down, up, cp)
        base.append(cache[key])
    polygons = []
    for g in range(ng):
        down, up, cp = base[g]
        t_lo = 1.1 * cp.t_drag_max
        td, nd = down[:, 0], down[:, 1]
        tu, nu = up[:, 0], up[:, 1]
        if g + 1 < ng:  # exception 2, upshift vs. downshift line of the next gear (in this gear's coordinates)
            r = gear_ratios[g] / gear_ratios[g + 1]
            nxt = base[g + 1][0]
            tu, nu = _combine(np.column_stack([tu, nu]), nxt[:, 0] / r, r * (1.0 + rpm_margin) * nxt[:, 1], True, t_lo)
        if g > 0:  # exception 2, downshift vs. upshift line of the previous gear
            r = gear_ratios[g] / gear_ratios[g - 1]
            prv = base[g - 1][1]
            td, nd = _combine(np.column_stack([td, nd]), prv[:, 0] / r, r * prv[:, 1] / (1.0 + rpm_margin), False, t_lo)
        polygons.append(ShiftPolygon(g + 1, np.asarray(td), np.asarray(nd), np.asarray(tu), np.asarray(nu)))
    return polygons


def polygons_frame(polygons: Sequence[ShiftPolygon]):
    """Long table of the polygons (gear, line, torque_nm, engine_speed_rpm) for reports and checks."""
    import pandas as pd

    rows = []
    for p in polygons:
        for t, n in zip(p.downshift_torque_nm, p.downshift_speed_rpm):
            rows.append((p.gear, "downshift", float(t), float(n)))
        for t, n in zip(p.upshift_torque_nm, p.upshift_speed_rpm):
            rows.append((p.gear, "upshift", float(t), float(n)))
    return pd.DataFrame(rows, columns=["gear", "line", "torque_nm", "engine_speed_rpm"])


@dataclass(frozen=True)
class ShiftParams:
    """Shift-strategy parameters (vehicle.yaml ``shift`` block, gearbox type defaults)."""

    gearbox_type: str
    traction_interruption_s: float
    torque_reserve: float = 0.2
    skip_gears: bool = True
    early_upshift: bool = True
    upshift_after_downshift_delay_s: float = 10.0
    downshift_after_upshift_delay_s: float = 10.0
    upshift_min_acceleration_m_per_s2: float = 0.1
    start_torque_reserve: float = 0.2
    start_speed_m_per_s: float = 2.0
    start_acceleration_m_per_s2: float = 0.6
    #: launch-gear semantics: ``vecto`` (the start-gear rule at every launch, current VECTO) or ``vecto-3.0.1``
    start_gear_model: str = "vecto"
    min_time_between_shifts_s: float = MIN_TIME_BETWEEN_SHIFTS_S

    @property
    def early_upshift_active(self) -> bool:
        """Early upshift is an AMT function (GearShift.md: "enabled for AMT only")."""
        return self.early_upshift and self.gearbox_type == "AMT"

    @classmethod
    def from_inputs(cls, vehicle: Mapping, gearbox: Mapping) -> "ShiftParams":
        gtype = str(gearbox.get("type", "AMT"))
        s = vehicle.get("shift", {}) or {}
        ti = s.get("traction_interruption_s")
        return cls(
            gearbox_type=gtype,
            traction_interruption_s=float(ti if ti is not None else DEFAULT_TRACTION_INTERRUPTION_S.get(gtype, 1.0)),
            torque_reserve=float(s.get("torque_reserve", 0.2)),
            skip_gears=bool(s.get("skip_gears", True)),
            early_upshift=bool(s.get("early_upshift", True)),
            upshift_after_downshift_delay_s=float(s.get("upshift_after_downshift_delay_s", 10.0)),
            downshift_after_upshift_delay_s=float(s.get("downshift_after_upshift_delay_s", 10.0)),
            upshift_min_acceleration_m_per_s2=float(s.get("upshift_min_acceleration_m_per_s2", 0.1)),
            start_torque_reserve=float(s.get("start_torque_reserve", 0.2)),
            start_speed_m_per_s=float(s.get("start_speed_m_per_s", 2.0)),
            start_acceleration_m_per_s2=float(s.get("start_acceleration_m_per_s2", 0.6)),
            start_gear_model=str(s.get("start_gear_model", "vecto")),
            min_time_between_shifts_s=float(s.get("min_shift_time_s", MIN_TIME_BETWEEN_SHIFTS_S)),
        )
