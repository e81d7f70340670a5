"""Vehicle road loads: rolling resistance, air drag (with VECTO's cross-wind correction), gradient, inertia.

All functions work in SI units (N, m, s, kg) and accept scalars or numpy arrays.

Sources
-------
- Rolling resistance with load-dependent RRC per axle: VECTO user manual, *Vehicle: Rolling Resistance
  Coefficient* (``3-simulation-models/Vehicle_RRC.md``), seed §4.8 and footnote 22.
- Air density 1.188 kg/m3 (seed §7.1, standard ambient conditions).
- Speed-dependent cross-wind correction ("Speed dependent correction (Declaration Mode)", manual page
  ``Vehicle_CrossWindCorrection.md``): yaw-angle dependent drag increase
  ``dCdA(beta) = a1*beta + a2*beta^2 + a3*beta^3`` (beta in degrees) with the generic coefficients of VECTO's
  ``Resources/Declaration/VCDV/parameters.csv`` per vehicle type, averaged over a uniformly distributed wind
  direction and over the vehicle height with a 3 m/s reference wind at 4 m height and a Hellmann
  boundary-layer exponent of 0.2 (ACEA White Book 2016, VECTO declaration method).  VECTO 3.0.1's
  coefficients (package data ``pipeline/data/vecto-3.0.1``) are a selectable variant for archived jobs.
- User-defined speed-dependent correction (same page; input file VCDV.md): ``CdA(v) = CdA * F_Cd(v)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np

#: Air density at standard ambient conditions. [kg/m3] (seed §7.1)
AIR_DENSITY_KG_PER_M3 = 1.188
#: Gravitational acceleration. [m/s2] (METHOD.md key figures; VECTO manual Vehicle_RRC.md)
GRAVITY_M_PER_S2 = 9.81
#: Exponent of the load dependency of the RRC. [-] (Vehicle_RRC.md)
RRC_BETA = 0.9

#: Generic cross-wind coefficients (a1 [m2/deg], a2 [m2/deg2], a3 [m2/deg3]) of VECTO's declaration
#: table ``Resources/Declaration/VCDV/parameters.csv`` (and ``VCDV_parameters.csv`` for the medium lorries).
CROSSWIND_PARAMETERS: dict[str, tuple[float, float, float]] = {
    "RigidSolo": (0.013526, 0.017746, -0.000666),
    "RigidTrailer": (0.017125, 0.072275, -0.004148),
    "TractorSemitrailer": (0.030042, 0.040817, -0.00213),
    "CoachBus": (-0.000794, 0.02109, -0.00109),
    "MediumLorriesVan": (0.0032, 0.00532, -0.00028),
}
#: Package data with VECTO 3.0.1's cross-wind coefficients (``Resources/Declaration/VCDV/parameters.csv`` of
#: that release, EUPL-1.2; source and commit in ``pipeline/data/vecto-3.0.1/MANIFEST.md``).
VECTO_301_CROSSWIND_FILE = Path(__file__).resolve().parents[1] / "data" / "vecto-3.0.1" / "VCDV" / "parameters.csv"
#: Cross-wind coefficient sets: current declaration table, or an archived release's.
CROSSWIND_COEFFICIENT_SETS = ("current", "vecto-3.0.1")
#: Cross-wind correction modes of ``schemas/vehicle.schema.yaml`` (VECTO CdCorrMode Off, CdofVdecl with the
#: current or VECTO 3.0.1 coefficients, CdofVeng with a .vcdv table, CdofBeta with a .vcdb table).
CROSSWIND_MODES = ("none", "vecto-speed-dependent", "vecto-3.0.1-speed-dependent", "user-speed-dependent",
                   "user-beta-dependent")


def crosswind_parameters(coefficients: str = "current") -> dict[str, tuple[float, float, float]]:
    """Generic cross-wind coefficients ``{vehicle type: (a1, a2, a3)}`` of a coefficient set.

    ``"current"``: :data:`CROSSWIND_PARAMETERS` (current VECTO declaration data); ``"vecto-3.0.1"``: the table
    VECTO 3.0.1 read (:data:`VECTO_301_CROSSWIND_FILE`, columns ``Parameters,a1,a2,a3``).

    >>> crosswind_parameters("vecto-3.0.1")["TractorSemitrailer"]
    (0.034767, 0.039367, -0.001897)
    """
    if coefficients == "current":
        return dict(CROSSWIND_PARAMETERS)
    if coefficients == "vecto-3.0.1":
        out = {}
        for line in VECTO_301_CROSSWIND_FILE.read_text(encoding="utf-8-sig").splitlines()[1:]:
            cells = [c.strip() for c in line.split(",")]
            if len(cells) == 4 and cells[0]:
                out[cells[0]] = (float(cells[1]), float(cells[2]), float(cells[3]))
        return out
    raise ValueError(f"unknown cross-wind coefficient set '{coefficients}' (one of {CROSSWIND_COEFFICIENT_SETS})")


#: Parameter set per vehicle category of ``schemas/vehicle.schema.yaml`` (VECTO: tractor -> TractorSemitrailer,
#: rigid truck -> RigidSolo, buses -> CoachBus).
CROSSWIND_SET_BY_CATEGORY = {
    "tractor": "TractorSemitrailer",
    "rigid-truck": "RigidSolo",
    "citybus": "CoachBus",
    "coach": "CoachBus",
    "van": "MediumLorriesVan",
}
#: Default vehicle height for the cross-wind correction (the vehicle file has no height key); 4.0 m is the
#: standard height of VECTO's heavy-lorry groups 4, 5 and 9-12 (``Resources/Declaration/SegmentTable.csv``).
DEFAULT_VEHICLE_HEIGHT_M = 4.0
#: Reference wind speed and height, boundary-layer exponent of the declaration cross-wind method.
CROSSWIND_WIND_SPEED_M_PER_S = 3.0
CROSSWIND_REFERENCE_HEIGHT_M = 4.0
CROSSWIND_HELLMANN_EXPONENT = 0.2


def rolling_resistance_coefficient(rrc_iso, fz_iso_n, wheel_load_n, beta: float = RRC_BETA):
    """Load-dependent RRC of one tyre, ``RRC = RRC_ISO * (F_z / Fz_ISO)^(beta - 1)``.

    Parameters
    ----------
    rrc_iso : float or array_like
        Tyre RRC measured per ISO 28580. [-]
    fz_iso_n : float or array_like
        ISO 28580 test load of the tyre. [N]
    wheel_load_n : float or array_like
        Actual load on one tyre. [N]
    beta : float, optional
        Load exponent, 0.9 (VECTO manual Vehicle_RRC.md).

    Returns
    -------
    float or ndarray
        RRC at the actual load. [-]
    """
    return np.asarray(rrc_iso, float) * (np.asarray(wheel_load_n, float) / np.asarray(fz_iso_n, float)) ** (beta - 1.0)


def vehicle_rrc(axles: Sequence[Mapping], total_mass_kg: float, g: float = GRAVITY_M_PER_S2,
                beta: float = RRC_BETA) -> float:
    """Vehicle RRC: load-share weighted sum of the per-axle RRCs (Vehicle_RRC.md, seed §4.8 fn. 22).

    ``RRC = sum_i s_i * RRC_ISO_i * (s_i * m * g / (w_i * Fz_ISO_i))^(beta - 1)`` with ``w_i`` = 4 tyres on
    an axle with twin tyres, else 2.

    Parameters
    ----------
    axles : sequence of mapping
        Axles with ``rrc_iso``, ``fz_iso_n``, ``load_share`` and optional ``twin_tyres``.
    total_mass_kg : float
        Vehicle mass including body/trailer and payload. [kg]

    Returns
    -------
    float
        Vehicle rolling resistance coefficient. [-]
    """
    total = 0.0
    for ax in axles:
        share = float(ax["load_share"])
        if share <= 0:
            continue
        tyres = 4 if ax.get("twin_tyres", False) else 2
        wheel_load = share * total_mass_kg * g / tyres
        total += share * float(rolling_resistance_coefficient(ax["rrc_iso"], ax["fz_iso_n"], wheel_load, beta))
    return total


def gradient_angle(gradient_percent):
    """Road angle ``alpha = atan(gradient / 100)``. [rad]"""
    return np.arctan(np.asarray(gradient_percent, float) / 100.0)


def rolling_resistance_force(rrc, mass_kg, gradient_percent=0.0, g: float = GRAVITY_M_PER_S2):
    """Rolling resistance ``F_roll = RRC * m * g * cos(alpha)``, ``alpha = atan(gradient/100)``. [N]"""
    alpha = gradient_angle(gradient_percent)
    return np.asarray(rrc, float) * np.asarray(mass_kg, float) * g * np.cos(alpha)


def gradient_force(mass_kg, gradient_percent, g: float = GRAVITY_M_PER_S2):
    """Gradient resistance ``F_grad = m * g * sin(alpha)``, ``alpha = atan(gradient/100)``. [N]"""
    alpha = gradient_angle(gradient_percent)
    return np.asarray(mass_kg, float) * g * np.sin(alpha)


def air_drag_force(cda_m2, speed_m_per_s, rho: float = AIR_DENSITY_KG_PER_M3):
    """Air drag ``F_air = 1/2 * rho * CdA * v^2`` (still air). [N]

    Parameters
    ----------
    cda_m2 : float or array_like
        (Effective) drag area. [m2]
    speed_m_per_s : float or array_like
        Vehicle speed. [m/s]
    rho : float, optional
        Air density, 1.188 kg/m3 (seed §7.1).
    """
    v = np.asarray(speed_m_per_s, float)
    return 0.5 * rho * np.asarray(cda_m2, float) * v * v


def crosswind_cda_curve(cda_m2: float, parameter_set: str = "TractorSemitrailer",
                        vehicle_height_m: float = DEFAULT_VEHICLE_HEIGHT_M,
                        speeds_kmh: Iterable[float] = tuple(range(60, 135, 5)),
                        yaw_step_deg: float = 10.0, height_slices: int = 10,
                        coefficients: str = "current") -> tuple[np.ndarray, np.ndarray]:
    """Speed-dependent effective drag area of VECTO's declaration cross-wind correction.

    For vehicle speed ``v`` the ambient wind of speed ``v_w(z) = 3 m/s * (z / 4 m)^0.2`` at height ``z``
    blows from a direction ``alpha`` uniformly distributed over 0...180 deg (symmetric).  The air flow seen
    by the vehicle is ``v_air,x = v + v_w cos(alpha)``, ``v_air,y = v_w sin(alpha)``, yaw angle
    ``beta = atan(v_air,y / v_air,x)``.  The drag area at yaw ``beta`` is ``CdA + dCdA(beta)``, and the
    effective drag area referred to the vehicle speed is the average over direction and height of
    ``(CdA + dCdA(beta)) * v_air^2 / v^2`` (VECTO manual ``Vehicle_CrossWindCorrection.md``; ACEA White
    Book 2016).  The average over direction uses the trapezoidal rule with ``yaw_step_deg``, the average
    over height uses ``height_slices`` equal slices evaluated at their centres.

    Parameters
    ----------
    cda_m2 : float
        Drag area at zero yaw (declared CdxA). [m2]
    parameter_set : str
        Key of :data:`CROSSWIND_PARAMETERS`.
    vehicle_height_m : float
        Vehicle height. [m]
    speeds_kmh : iterable of float
        Vehicle speeds of the table (VECTO: 60 km/h upwards; below the first speed the value is constant).
    coefficients : str
        Coefficient set of :func:`crosswind_parameters` (``"current"`` or ``"vecto-3.0.1"``).

    Returns
    -------
    speeds_m_per_s, cda_eff_m2 : ndarray
        Table including a first entry at 0 m/s equal to the lowest computed speed.
    """
    table = crosswind_parameters(coefficients)
    if parameter_set not in table:
        raise ValueError(f"cross-wind coefficients '{coefficients}' have no row for '{parameter_set}' "
                         f"(rows: {', '.join(table)})")
    a1, a2, a3 = table[parameter_set]
    v = np.asarray(list(speeds_kmh), float) / 3.6
    alpha = np.deg2rad(np.arange(0.0, 180.0 + 1e-9, yaw_step_deg))
    w_alpha = np.full(alpha.size, 1.0)
    w_alpha[[0, -1]] = 0.5
    w_alpha /= w_alpha.sum()
    z = (np.arange(height_slices) + 0.5) / height_slices * vehicle_height_m
    vw = CROSSWIND_WIND_SPEED_M_PER_S * (z / CROSSWIND_REFERENCE_HEIGHT_M) ** CROSSWIND_HELLMANN_EXPONENT
    V, W, A = np.meshgrid(v, vw, alpha, indexing="ij")
    vx = V + W * np.cos(A)
    vy = W * np.sin(A)
    beta = np.degrees(np.arctan(vy / vx))
    dcda = a1 * beta + a2 * beta**2 + a3 * beta**3
    ratio = (vx * vx + vy * vy) / (V * V)
    cda_eff = ((cda_m2 + dcda) * ratio * w_alpha[None, None, :]).sum(axis=2).mean(axis=1)
    return np.concatenate([[0.0], v]), np.concatenate([[cda_eff[0]], cda_eff])


def user_speed_dependent_cda(cda_m2: float, table) -> tuple[np.ndarray, np.ndarray]:
    """Drag-area table of VECTO's user-defined speed-dependent correction (CdCorrMode CdofVeng, ``.vcdv``).

    ``CdA(v) = CdA * F_Cd(v)`` with the factor ``F_Cd`` of the table (Vehicle_CrossWindCorrection.md,
    "Speed dependent correction (User-defined)"; VCDV.md: ``v_veh [km/h], Cd [-]``), linear between its rows
    and constant beyond them.

    Parameters
    ----------
    cda_m2 : float
        Drag area at zero yaw. [m2]
    table : array_like, shape (n, 2)
        ``[[vehicle_speed_kmh, cd_factor], ...]``, speeds strictly increasing.

    Returns
    -------
    speeds_m_per_s, cda_eff_m2 : ndarray
    """
    t = np.asarray(table, float).reshape(-1, 2)
    return t[:, 0] / 3.6, cda_m2 * t[:, 1]


def cda_table(cda_m2: float, mode: str = "none", category: str = "tractor",
              vehicle_height_m: float = DEFAULT_VEHICLE_HEIGHT_M, table=None,
              parameter_set: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Drag-area table ``(speed [m/s], CdA [m2])`` for the vehicle's cross-wind correction mode.

    ``mode = "none"`` gives a constant CdA; ``"vecto-speed-dependent"`` the declaration correction of
    :func:`crosswind_cda_curve` with ``parameter_set`` (default: the set of the vehicle category,
    :data:`CROSSWIND_SET_BY_CATEGORY`) and the current coefficients,
    ``"vecto-3.0.1-speed-dependent"`` the same with VECTO 3.0.1's coefficients; ``"user-speed-dependent"`` the
    factor table ``table`` (:func:`user_speed_dependent_cda`).  ``"user-beta-dependent"`` needs the wind of the
    driving cycle and is refused here (``ValueError``).
    """
    if mode == "none":
        return np.array([0.0, 100.0]), np.array([cda_m2, cda_m2], float)
    if mode in ("vecto-speed-dependent", "vecto-3.0.1-speed-dependent"):
        coeff = "vecto-3.0.1" if mode == "vecto-3.0.1-speed-dependent" else "current"
        return crosswind_cda_curve(cda_m2, parameter_set or CROSSWIND_SET_BY_CATEGORY[category], vehicle_height_m,
                                   coefficients=coeff)
    if mode == "user-speed-dependent":
        if table is None:
            raise ValueError("cross-wind correction 'user-speed-dependent' needs cross_wind_table")
        return user_speed_dependent_cda(cda_m2, table)
    if mode == "user-beta-dependent":
        raise ValueError("cross-wind correction 'user-beta-dependent' (VECTO CdofBeta, .vcdb) needs the air "
                         "speed and yaw angle of the driving cycle (<vair_res>, <vair_beta>), which the "
                         "distance cycles of this pipeline do not carry; it cannot be simulated yet")
    raise ValueError(f"unknown cross-wind correction mode '{mode}'")


def reduced_wheel_mass(axles: Sequence[Mapping], dynamic_wheel_radius_m: float) -> float:
    """Translational mass equivalent of the wheel inertias, ``sum(I_axle) / r_dyn^2``. [kg]"""
    inertia = sum(float(ax.get("wheel_inertia_kgm2", 0.0)) for ax in axles)
    return inertia / dynamic_wheel_radius_m**2


def reduced_rotating_mass(inertia_kgm2: float, total_ratio: float, dynamic_wheel_radius_m: float) -> float:
    """Translational mass equivalent of a shaft inertia turning at ``total_ratio`` times wheel speed. [kg]

    ``m_red = I * (i / r_dyn)^2`` (e.g. engine with ``i = i_gear * i_axle``).
    """
    return inertia_kgm2 * (total_ratio / dynamic_wheel_radius_m) ** 2


@dataclass(frozen=True)
class RoadLoad:
    """Road-load model of one vehicle at one loading.

    Parameters
    ----------
    mass_kg : float
        Total vehicle mass (curb + body/trailer + payload). [kg]
    rrc : float
        Vehicle RRC at this mass. [-]
    cda_speeds_m_per_s, cda_m2 : ndarray
        Effective drag-area table over vehicle speed.
    wheel_mass_kg : float
        Reduced mass of the wheels. [kg]
    """

    mass_kg: float
    rrc: float
    cda_speeds_m_per_s: np.ndarray
    cda_m2: np.ndarray
    wheel_mass_kg: float = 0.0
    rho: float = AIR_DENSITY_KG_PER_M3
    g: float = GRAVITY_M_PER_S2

    def cda(self, speed_m_per_s):
        """Effective drag area at the vehicle speed (linear interpolation, clamped). [m2]"""
        return np.interp(speed_m_per_s, self.cda_speeds_m_per_s, self.cda_m2)

    def forces(self, speed_m_per_s, gradient_percent=0.0, acceleration_m_per_s2=0.0):
        """Air, roll, grade and inertia forces at a speed/gradient/acceleration. [N]"""
        v = np.asarray(speed_m_per_s, float)
        f_air = air_drag_force(self.cda(v), v, self.rho)
        f_roll = rolling_resistance_force(self.rrc, self.mass_kg, gradient_percent, self.g)
        f_grad = gradient_force(self.mass_kg, gradient_percent, self.g)
        f_inertia = (self.mass_kg + self.wheel_mass_kg) * np.asarray(acceleration_m_per_s2, float)
        return {"air": f_air, "roll": f_roll, "grad": f_grad, "inertia": f_inertia}

    def wheel_power_w(self, speed_m_per_s, gradient_percent=0.0, acceleration_m_per_s2=0.0):
        """Power at the wheels ``(F_air + F_roll + F_grad + F_inertia) * v``. [W]"""
        f = self.forces(speed_m_per_s, gradient_percent, acceleration_m_per_s2)
        return sum(f.values()) * np.asarray(speed_m_per_s, float)


def total_mass_kg(vehicle: Mapping, loading: str | float) -> tuple[float, float]:
    """Total mass and payload of a vehicle at a loading (name from ``loadings`` or explicit kg).

    Returns
    -------
    total_mass_kg, payload_kg : float
    """
    if isinstance(loading, str):
        payload = float(vehicle["loadings"][loading])
    else:
        payload = float(loading)
    total = float(vehicle["curb_mass_kg"]) + float(vehicle.get("body_trailer_mass_kg", 0.0)) + payload
    return total, payload


def coast_down_time(v0: float, v1: float, mass_eff_kg: float, f0_n: float, k_n_per_m2s2: float) -> float:
    """Analytic time to coast from ``v0`` to ``v1`` under ``m dv/dt = -(F0 + k v^2)``. [s]

    ``t = m / sqrt(F0 k) * (atan(v0 sqrt(k/F0)) - atan(v1 sqrt(k/F0)))`` (separation of variables).
    Used to verify the simulation against the analytic coast-down.
    """
    c = math.sqrt(k_n_per_m2s2 / f0_n)
    return mass_eff_kg / math.sqrt(f0_n * k_n_per_m2s2) * (math.atan(v0 * c) - math.atan(v1 * c))
