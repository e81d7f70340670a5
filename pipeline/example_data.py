"""Example data set of the repository (``inputs``): synthetic components on VECTO mission cycles, bit-identical.

``python -m pipeline make-example --out inputs`` writes a complete, **synthetic** (made-up, not measured)
set of raw component files and vehicle data in the formats of ``docs/architecture.md``:

- ``engines/e325/``: a 12.7 l, 325 kW heavy-duty diesel: ``engine.yaml``, ``full_load.csv``,
  ``fuel_map.csv``, ``whtc.csv`` (a synthetic WHTC-like 1 Hz hot trace), ``whtc_measured.csv`` and
  ``exhaust_map.csv``;
- ``gearboxes/amt12/`` and ``gearboxes/amt12-dd/``: a 12-speed AMT with axle (and a down-speeding
  variant with a longer axle ratio): ``gearbox.yaml``, ``loss_tests.csv``; ``gearboxes/amt6-bus/``: the city
  bus's 6-speed gearbox with its axle;
- ``alternators/alt-std/`` and ``alternators/alt-hi-eff/`` (28 V / 110 A, the tractor's) and
  ``alternators/alt-bus-std/`` and ``alternators/alt-bus-hi-eff/`` (28 V / 150 A, the city bus's): ISO 8854:2012
  §5.6 points and ``alternator.yaml``;
- ``whr/orc1/``: an ORC unit measured on an oil-burner bench (seed §4.2.4): ``burner_bench.csv``,
  ``whr.yaml``;
- ``cycles/``: the mission cycles ``long-haul``, ``regional-delivery`` and ``urban-delivery``, which are
  VECTO's real declaration cycles LongHaul, RegionalDelivery and UrbanDelivery copied unmodified from the
  package data ``pipeline/data/cycles/`` (EUPL-1.2, source in its MANIFEST.md), and, in ``cycles/other/``,
  small synthetic time-based and engine-only examples;
- ``vehicles/tractor-4x2.yaml``: a Class-5-like 4x2 tractor with semitrailer;
- ``README.md``: documents every file, its units and how it was synthesised.

The "measurements" come from small analytic models written below (a Willans-type engine model, an
air-path / energy-balance exhaust model, a VECTO-type gearbox loss formula, a loss-sum alternator
model, a temperature-dependent ORC efficiency on an exhaust enthalpy computed with linear-c_p species
data).  These models exist only to make plausible example data; the pipeline itself never uses them
(it works from the files, as it would from real lab data).

Determinism: every random draw comes from ``numpy.random.default_rng(seed)`` with fixed seeds, every
number is written with a fixed format, files are written with ``\\n`` line endings and no time stamps,
so two runs give byte-identical files.
"""
from __future__ import annotations

import argparse
import math
import sys
from importlib import resources
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
import yaml

from .errors import InputError, Violation

SYNTHETIC_LABEL = "SYNTHETIC example data - not measured"
GENERATOR = "python -m pipeline make-example --out inputs  (pipeline/example_data.py)"

#: Universal gas constant [J/(mol K)] (CODATA 2018).
R_UNIVERSAL = 8.314462618
#: Standard atmosphere [Pa].
P_ATM_PA = 101325.0
#: 0 degC in K.
T0_K = 273.15
#: Molar masses [kg/mol] (IUPAC standard atomic weights).
M_C, M_H, M_O2, M_N2 = 12.011e-3, 1.008e-3, 31.998e-3, 28.014e-3
#: Molar ratio N2/O2 of dry air used for the combustion balance (79/21; argon counted as N2).
N2_PER_O2 = 79.0 / 21.0


# ==============================================================================================
# Engine: full-load curve, friction, Willans-type fuel model
# ==============================================================================================


@dataclass(frozen=True)
class EngineParams:
    """Parameters of the synthetic engine (all documented in ``inputs/README.md``).

    Friction mean effective pressure ``fmep_bar = fmep_a + fmep_b*(n/1000) + fmep_c*(n/1000)**2``;
    indicated efficiency ``eta_i(n, T_i)`` see :func:`indicated_efficiency`.
    """

    displacement_l: float = 12.7
    idle_speed_rpm: float = 600.0
    rated_speed_rpm: float = 1800.0
    rated_power_kw: float = 325.0
    max_torque_nm: float = 2300.0
    plateau_start_rpm: float = 1000.0
    plateau_end_rpm: float = 1300.0
    idle_full_load_torque_nm: float = 1200.0
    low_speed_exponent: float = 1.3
    governor_zero_torque_rpm: float = 2230.0
    max_speed_rpm: float = 2200.0
    map_speed_step_rpm: float = 100.0
    inertia_kgm2: float = 5.0
    lhv_mj_per_kg: float = 42.7
    # friction (incl. pumping) mean effective pressure [bar]
    fmep_a: float = 1.0
    fmep_b: float = 0.4
    fmep_c: float = 0.25
    # indicated efficiency eta_i = eta_max - k_speed*((n-n_opt)/1000)^2 - k_low*exp(-T_i/T_low)
    #                              - k_high*(max(0, T_i - T_high)/1000)^2
    eta_i_max: float = 0.499
    eta_i_n_opt_rpm: float = 1400.0
    eta_i_k_speed: float = 0.06
    eta_i_k_low: float = 0.10
    eta_i_t_low_nm: float = 250.0
    eta_i_k_high: float = 0.05
    eta_i_t_high_nm: float = 1900.0


def friction_torque_nm(speed_rpm, p: EngineParams = EngineParams()) -> np.ndarray:
    """Friction and pumping torque of the engine (positive number).

    ``T_f = FMEP * V_d / (4 pi)`` for a four-stroke engine (work per cycle = FMEP*V_d over two
    revolutions; Heywood, *Internal Combustion Engine Fundamentals*, 1988, Eq. 2.19), with
    ``FMEP = a + b*(n/1000) + c*(n/1000)^2`` [bar] rising with speed (Chen-Flynn-type form).

    Parameters
    ----------
    speed_rpm : array_like
        Engine speed. [rpm]
    p : EngineParams
        Engine parameters.

    Returns
    -------
    numpy.ndarray
        Friction torque, >= 0. [N·m]  The motoring curve is ``-T_f``.

    Examples
    --------
    At 1000 rpm FMEP = 1.0 + 0.4 + 0.25 = 1.65 bar, so T_f = 1.65e5 Pa * 12.7e-3 m³ / (4 pi):

    >>> round(float(friction_torque_nm(1000.0)), 2)
    166.75
    """
    n = np.asarray(speed_rpm, dtype=float) / 1000.0
    fmep_pa = (p.fmep_a + p.fmep_b * n + p.fmep_c * n * n) * 1e5
    return fmep_pa * p.displacement_l * 1e-3 / (4.0 * math.pi)


def full_load_torque_nm(speed_rpm, p: EngineParams = EngineParams()) -> np.ndarray:
    """Synthetic full-load torque curve.

    Below ``plateau_start``: ``T = T_max - (T_max - T_idle) * ((n_p - n)/(n_p - n_idle))^k``; plateau
    ``T_max`` up to ``plateau_end``; then power rises parabolically to the rated power at rated speed
    (``P = P_r - (P_r - P_pe) * ((n_r - n)/(n_r - n_pe))^2``, so dP/dn = 0 at rated speed); above rated
    speed a linear governor droop to zero torque at ``governor_zero_torque_rpm``.

    Parameters
    ----------
    speed_rpm : array_like
        Engine speed. [rpm]

    Returns
    -------
    numpy.ndarray
        Maximum torque. [N·m]
    """
    n = np.asarray(speed_rpm, dtype=float)
    w = n * math.pi / 30.0
    t_low = p.max_torque_nm - (p.max_torque_nm - p.idle_full_load_torque_nm) * (
        np.clip(p.plateau_start_rpm - n, 0.0, None) / (p.plateau_start_rpm - p.idle_speed_rpm)
    ) ** p.low_speed_exponent
    p_pe = p.max_torque_nm * p.plateau_end_rpm * math.pi / 30.0
    p_r = p.rated_power_kw * 1e3
    u = (p.rated_speed_rpm - n) / (p.rated_speed_rpm - p.plateau_end_rpm)
    t_power = (p_r - (p_r - p_pe) * u * u) / np.where(w > 0, w, 1.0)
    t_rated = p_r / (p.rated_speed_rpm * math.pi / 30.0)
    t_gov = t_rated * (p.governor_zero_torque_rpm - n) / (p.governor_zero_torque_rpm - p.rated_speed_rpm)
    return np.where(
        n <= p.plateau_start_rpm,
        t_low,
        np.where(n <= p.plateau_end_rpm, p.max_torque_nm, np.where(n <= p.rated_speed_rpm, t_power, t_gov)),
    )


def indicated_efficiency(speed_rpm, indicated_torque_nm, p: EngineParams = EngineParams()) -> np.ndarray:
    """Indicated (gross) efficiency of the synthetic engine.

    ``eta_i = eta_max - k_n*((n - n_opt)/1000)^2 - k_low*exp(-T_i/T_low) - k_high*(max(0, T_i - T_high)/1000)^2``:
    a maximum near the best-efficiency speed, lower at small loads (relatively larger wall heat
    losses) and at very high loads (longer combustion, smoke-limited injection).  Synthetic shape
    chosen to give a brake efficiency of about 45 % at its best point (typical Euro VI figure).

    Parameters
    ----------
    speed_rpm : array_like
        Engine speed. [rpm]
    indicated_torque_nm : array_like
        Indicated torque ``T + T_f``. [N·m]

    Returns
    -------
    numpy.ndarray
        Indicated efficiency. [-]
    """
    n = np.asarray(speed_rpm, dtype=float)
    ti = np.asarray(indicated_torque_nm, dtype=float)
    return (
        p.eta_i_max
        - p.eta_i_k_speed * ((n - p.eta_i_n_opt_rpm) / 1000.0) ** 2
        - p.eta_i_k_low * np.exp(-np.clip(ti, 0.0, None) / p.eta_i_t_low_nm)
        - p.eta_i_k_high * (np.clip(ti - p.eta_i_t_high_nm, 0.0, None) / 1000.0) ** 2
    )


def reference_fuel_rate_g_per_h(speed_rpm, torque_nm, p: EngineParams = EngineParams()) -> np.ndarray:
    """Steady-state fuel rate of the synthetic engine (the "true" engine behind the example data).

    Willans-type energy balance: fuel power = indicated power / indicated efficiency,
    ``m_f * LHV = (T + T_f) * omega / eta_i(n, T + T_f)``; zero fuel where the indicated torque is
    <= 0 (fuel cut-off when motored, i.e. at or below the motoring curve ``-T_f``).

    Parameters
    ----------
    speed_rpm : array_like
        Engine speed. [rpm]
    torque_nm : array_like
        Brake torque. [N·m]

    Returns
    -------
    numpy.ndarray
        Fuel mass flow. [g/h]
    """
    n = np.asarray(speed_rpm, dtype=float)
    t = np.asarray(torque_nm, dtype=float)
    ti = t + friction_torque_nm(n, p)
    w = n * math.pi / 30.0
    fuel_power_w = np.where(ti > 0.0, ti * w / indicated_efficiency(n, ti, p), 0.0)
    return fuel_power_w / (p.lhv_mj_per_kg * 1e6) * 3.6e6


# ----------------------------------------------------------------------------------------------
# Exhaust gas: composition from lambda, enthalpy with linear c_p, air-path model
# ----------------------------------------------------------------------------------------------

#: Hydrogen/carbon molar ratio of the diesel surrogate CH_y (C12H23 -> y = 23/12).
DIESEL_H_PER_C = 23.0 / 12.0

#: Molar heat capacities c_p [J/(mol K)] of the exhaust species at 300 K and 800 K (JANAF
#: Thermochemical Tables, 4th ed., Chase 1998, as tabulated in the NIST WebBook). Between them c_p is
#: taken as linear in T; this simple model is used only to synthesise the example data.
CP_TABLE_J_PER_MOL_K: dict[str, tuple[float, float]] = {
    "CO2": (37.22, 51.43),
    "H2O": (33.60, 38.74),
    "O2": (29.39, 33.73),
    "N2": (29.12, 31.43),
}


def exhaust_mole_fractions(lambda_, h_per_c: float = DIESEL_H_PER_C) -> dict[str, np.ndarray]:
    """Mole fractions of complete lean combustion of CH_y in dry air.

    ``CH_y + lambda*(1 + y/4)*(O2 + 3.76 N2) -> CO2 + y/2 H2O + (lambda-1)(1 + y/4) O2 + 3.76 lambda (1 + y/4) N2``
    (stoichiometry; Heywood 1988, §3.3).

    Parameters
    ----------
    lambda_ : array_like
        Air-fuel equivalence ratio (air / stoichiometric air), >= 1. [-]
    h_per_c : float
        Hydrogen/carbon molar ratio of the fuel. [-]

    Returns
    -------
    dict
        Mole fraction per species ``CO2, H2O, O2, N2``, and ``"moles_per_mol_fuel"``.
    """
    lam = np.asarray(lambda_, dtype=float)
    o2_st = 1.0 + h_per_c / 4.0
    n = {
        "CO2": np.ones_like(lam),
        "H2O": np.full_like(lam, h_per_c / 2.0),
        "O2": (lam - 1.0) * o2_st,
        "N2": N2_PER_O2 * lam * o2_st,
    }
    total = sum(n.values())
    out = {k: v / total for k, v in n.items()}
    out["moles_per_mol_fuel"] = total
    return out


def stoichiometric_afr(h_per_c: float = DIESEL_H_PER_C) -> float:
    """Stoichiometric air/fuel mass ratio of CH_y in dry air (79/21 N2/O2). [kg/kg]

    >>> round(stoichiometric_afr(), 1)  # diesel ~14.5-14.6 (Heywood 1988, App. D)
    14.6
    """
    air_mol_mass = (M_O2 + N2_PER_O2 * M_N2) / (1.0 + N2_PER_O2)
    air_moles = (1.0 + h_per_c / 4.0) * (1.0 + N2_PER_O2)
    return air_moles * air_mol_mass / (M_C + h_per_c * M_H)


def _cp_linear(species: str) -> tuple[float, float]:
    (c300, c800) = CP_TABLE_J_PER_MOL_K[species]
    b = (c800 - c300) / 500.0
    return c300 - b * 300.0, b


def molar_enthalpy_difference(fractions, t_hot_k, t_cold_k) -> np.ndarray:
    """Molar sensible enthalpy difference of the mixture between two temperatures.

    ``dh = sum_j X_j * [a_j (T2 - T1) + b_j/2 (T2^2 - T1^2)]`` with ``c_p,j = a_j + b_j T`` through the
    tabulated values of :data:`CP_TABLE_J_PER_MOL_K` (the form of seed §4.2.4 Eq. 1 with a
    simplified species enthalpy).

    Returns
    -------
    numpy.ndarray
        Enthalpy difference. [J/mol]
    """
    t2 = np.asarray(t_hot_k, dtype=float)
    t1 = np.asarray(t_cold_k, dtype=float)
    out = 0.0
    for sp in CP_TABLE_J_PER_MOL_K:
        a, b = _cp_linear(sp)
        out = out + fractions[sp] * (a * (t2 - t1) + 0.5 * b * (t2 * t2 - t1 * t1))
    return out


def temperature_from_enthalpy(fractions, dh_j_per_mol, t_cold_k) -> np.ndarray:
    """Inverse of :func:`molar_enthalpy_difference` in the hot temperature (quadratic, exact). [K]"""
    a = sum(fractions[sp] * _cp_linear(sp)[0] for sp in CP_TABLE_J_PER_MOL_K)
    b = sum(fractions[sp] * _cp_linear(sp)[1] for sp in CP_TABLE_J_PER_MOL_K)
    t1 = np.asarray(t_cold_k, dtype=float)
    c = -(np.asarray(dh_j_per_mol, dtype=float) + a * t1 + 0.5 * b * t1 * t1)
    return (-a + np.sqrt(a * a - 2.0 * b * c)) / b


def exhaust_enthalpy_flow_kw(volume_flow_m3_per_s, temperature_c, lambda_, sink_temperature_c=90.0,
                             pressure_pa: float = P_ATM_PA) -> np.ndarray:
    """Exhaust enthalpy flow between exhaust and sink temperature (seed §4.2.4, Eq. 1).

    ``dH = n_exh * (h(T_exh) - h(T_sink))`` with the molar flow of the ideal gas at the actual state
    ``n_exh = p V / (R T_exh)`` (volume flow at the exhaust temperature and ``pressure_pa``), the
    composition of :func:`exhaust_mole_fractions` and linear-c_p species enthalpies.

    Parameters
    ----------
    volume_flow_m3_per_s : array_like
        Exhaust volume flow at exhaust temperature and ``pressure_pa``. [m³/s]
    temperature_c : array_like
        Exhaust temperature. [°C]
    lambda_ : array_like
        Air-fuel equivalence ratio. [-]
    sink_temperature_c : float
        Heat-sink temperature (engine coolant, seed §4.2.4). [°C]

    Returns
    -------
    numpy.ndarray
        Enthalpy flow. [kW]
    """
    t = np.asarray(temperature_c, dtype=float) + T0_K
    ndot = pressure_pa * np.asarray(volume_flow_m3_per_s, dtype=float) / (R_UNIVERSAL * t)
    x = exhaust_mole_fractions(lambda_)
    return ndot * molar_enthalpy_difference(x, t, sink_temperature_c + T0_K) / 1e3


@dataclass(frozen=True)
class AirPathParams:
    """Air-path and exhaust-energy parameters of the synthetic engine.

    Charge mass flow ``m_ch = eta_v * rho_im * V_d * n/120`` (four-stroke), boost
    ``p_im/p_amb = 1 + (pi_fl(n) - 1) * load^k_boost`` with the full-load pressure ratio
    ``pi_fl(n)`` interpolated in :attr:`pi_full_load`, cooled EGR ``x_egr = egr_min + (egr_max -
    egr_min)*(1 - load)``; fresh air = ``(1 - x_egr) * m_ch``.  Exhaust energy at turbine outlet
    (above intake temperature) = ``xi(load) * (fuel power - brake power)``,
    ``xi = xi_low + (xi_high - xi_low) * load``.
    """

    volumetric_efficiency: float = 0.90
    intake_manifold_temperature_c: float = 45.0
    ambient_temperature_c: float = 25.0
    pi_full_load: tuple[tuple[float, float], ...] = (
        (600.0, 1.35), (800.0, 1.90), (1000.0, 2.40), (1200.0, 2.50), (1400.0, 2.40),
        (1800.0, 2.15), (2200.0, 2.00),
    )
    boost_exponent: float = 1.4
    egr_min: float = 0.05
    egr_max: float = 0.28
    xi_low: float = 0.36
    xi_high: float = 0.40


def boost_reference_torque_nm(speed_rpm, p: EngineParams = EngineParams()) -> np.ndarray:
    """Full-load torque without the governor droop (rated power / omega above rated speed). [N·m]

    Reference of the relative load ``T / T_ref`` that sets boost and EGR in :func:`exhaust_state`.
    """
    n = np.asarray(speed_rpm, dtype=float)
    t_rated_power = p.rated_power_kw * 1e3 / (np.maximum(n, 1.0) * math.pi / 30.0)
    return np.where(n <= p.rated_speed_rpm, full_load_torque_nm(n, p), t_rated_power)


def exhaust_state(speed_rpm, torque_nm, p: EngineParams = EngineParams(), a: AirPathParams = AirPathParams()):
    """Exhaust volume flow, temperature and lambda of the synthetic engine at steady state.

    Parameters
    ----------
    speed_rpm, torque_nm : array_like
        Operating point (torque >= 0). [rpm], [N·m]

    Returns
    -------
    tuple of numpy.ndarray
        ``(volume_flow_m3_per_s, temperature_c, lambda_)``: volume flow at the exhaust temperature and
        101.325 kPa [m³/s], exhaust temperature at turbine outlet [°C], lambda [-].
    """
    n = np.asarray(speed_rpm, dtype=float)
    t = np.asarray(torque_nm, dtype=float)
    load = np.clip(t / boost_reference_torque_nm(n, p), 0.0, 1.0)
    pi_tab = np.asarray(a.pi_full_load)
    pi = 1.0 + (np.interp(n, pi_tab[:, 0], pi_tab[:, 1]) - 1.0) * load ** a.boost_exponent
    r_air = R_UNIVERSAL / ((M_O2 + N2_PER_O2 * M_N2) / (1.0 + N2_PER_O2))
    rho_im = P_ATM_PA * pi / (r_air * (a.intake_manifold_temperature_c + T0_K))
    m_charge = a.volumetric_efficiency * rho_im * p.displacement_l * 1e-3 * n / 120.0
    x_egr = a.egr_min + (a.egr_max - a.egr_min) * (1.0 - load)
    m_air = (1.0 - x_egr) * m_charge
    m_fuel = reference_fuel_rate_g_per_h(n, t, p) / 3.6e6
    lam = m_air / (stoichiometric_afr() * m_fuel)
    fr = exhaust_mole_fractions(lam)
    m_fuel_mol = M_C + DIESEL_H_PER_C * M_H
    ndot = m_fuel / m_fuel_mol * fr["moles_per_mol_fuel"]
    brake_w = t * n * math.pi / 30.0
    xi = a.xi_low + (a.xi_high - a.xi_low) * load
    q_exh_w = xi * (m_fuel * p.lhv_mj_per_kg * 1e6 - brake_w)
    t_amb = a.ambient_temperature_c + T0_K
    t_exh = temperature_from_enthalpy(fr, q_exh_w / ndot, t_amb)
    vol = ndot * R_UNIVERSAL * t_exh / P_ATM_PA
    return vol, t_exh - T0_K, lam


# ----------------------------------------------------------------------------------------------
# WHTC-like trace
# ----------------------------------------------------------------------------------------------

#: WHTC sub-cycle limits [s] (GTR No. 4; VECTO user manual Engine_WHTC.md).
WHTC_SUBCYCLES: tuple[tuple[str, float, float], ...] = (("urban", 0.0, 900.0), ("rural", 900.0, 1380.0),
                                                         ("motorway", 1380.0, 1800.0))


@dataclass(frozen=True)
class WhtcParams:
    """Parameters of the synthetic WHTC-like trace and of its "measured" results.

    The trace is built from random segments per sub-cycle (speed level, load level, duration) with a
    first-order lag on speed and torque; decelerations are motored (torque = motoring curve).
    ``transient_penalty`` is the extra fuel of the transient test over the steady-state engine per
    sub-cycle (seed §4.1.1 footnote 7: WHTC factors 0.99-1.05).  ``pump_*``: engine-mounted electric
    water pump, electrical power ``P = base + slope * (fuel power / rated fuel power)``, consumed (-).
    """

    seed: int = 20160415
    speed_lag_s: float = 2.0
    torque_lag_s: float = 1.0
    speed_wander_rpm: float = 40.0
    load_wander: float = 0.15
    transient_penalty: tuple[tuple[str, float], ...] = (("urban", 0.04), ("rural", 0.02), ("motorway", 0.01))
    pump_base_kw: float = 0.20
    pump_slope_kw: float = 0.80


# ----------------------------------------------------------------------------------------------
# Gearbox
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GearLossParams:
    """VECTO-type torque loss ``T_loss = T_0 + k * n + (1 - eta) * |T_in|`` of one gear or the axle."""

    t0_nm: float
    k_nm_per_rpm: float
    efficiency: float


def vecto_type_torque_loss_nm(input_speed_rpm, input_torque_nm, lp: GearLossParams) -> np.ndarray:
    """Torque loss of a gear (input side) from drag and load-dependent losses.

    ``T_loss = T_0 + k*n_in + (1 - eta)*|T_in|``: the generic form of the VECTO gearbox loss maps
    (VECTO user manual, ``3-simulation-models/Gearbox_TransmissionLosses.md``, default efficiency-based
    maps; seed §4.6.1), the same loss on the drive and drag side.

    Parameters
    ----------
    input_speed_rpm : array_like
        Input speed. [rpm]
    input_torque_nm : array_like
        Input torque, negative on the drag side. [N·m]
    lp : GearLossParams
        Drag torque, speed coefficient, load efficiency.

    Returns
    -------
    numpy.ndarray
        Torque loss, >= 0. [N·m]
    """
    n = np.asarray(input_speed_rpm, dtype=float)
    t = np.asarray(input_torque_nm, dtype=float)
    return lp.t0_nm + lp.k_nm_per_rpm * n + (1.0 - lp.efficiency) * np.abs(t)


#: Gear ratios of the synthetic 12-speed AMT (generic public figures of a 12-speed HD AMT).
AMT12_RATIOS = (14.93, 11.64, 9.02, 7.04, 5.64, 4.4, 3.39, 2.65, 2.05, 1.6, 1.28, 1.0)
#: Gear ratios of the city bus's synthetic 6-speed gearbox: the published ratios of a six-speed city-bus
#: automatic transmission (3.36 ... 0.62, direct 4th, two overdrives), simulated as an AMT (the pipeline has no
#: torque-converter automatic model), and the bus's portal-axle ratio.
BUS_GEAR_RATIOS = (3.36, 1.91, 1.42, 1.0, 0.72, 0.62)
BUS_AXLE_RATIO = 6.2
INDIRECT_GEAR_LOSS = GearLossParams(t0_nm=6.0, k_nm_per_rpm=0.004, efficiency=0.98)
DIRECT_GEAR_LOSS = GearLossParams(t0_nm=3.0, k_nm_per_rpm=0.002, efficiency=0.995)
AXLE_LOSS = GearLossParams(t0_nm=6.0, k_nm_per_rpm=0.005, efficiency=0.965)
#: Relative and absolute standard deviation of the synthetic measurement noise on the torque loss.
LOSS_NOISE_REL, LOSS_NOISE_ABS_NM = 0.01, 0.1
GEAR_TEST_SPEEDS_RPM = (600, 900, 1200, 1500, 1800, 2100, 2400)
GEAR_TEST_TORQUES_NM = (-600, -300, 0, 300, 700, 1200, 1800, 2500)
AXLE_TEST_SPEEDS_RPM = (100, 300, 600, 900, 1200, 1500, 1800, 2200)
AXLE_TEST_TORQUES_NM = (-12000, -6000, -2000, 0, 2000, 6000, 12000, 20000, 28000, 36000)


# ----------------------------------------------------------------------------------------------
# Alternator
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class AlternatorParams:
    """Loss model of a claw-pole alternator at regulated voltage.

    ``P_mech = U*I + P_fw(n) + P_fe(n, I) + R*I^2 + U_rect*I + P_exc`` with friction and windage
    ``P_fw = c_fw1*(n/1000) + c_fw2*(n/1000)^2``, iron loss ``P_fe = c_fe*(n/1000)^1.5*(0.5 + 0.5*I/I_max(n))``,
    stator copper loss ``R*I^2``, rectifier loss ``U_rect*I`` and excitation power ``P_exc``.
    ``I_max(n)`` = maximum output current at speed (interpolated in :attr:`max_current`).
    """

    name: str
    pulley_ratio: float
    belt_efficiency: float
    c_fw1_w: float
    c_fw2_w: float
    c_fe_w: float
    resistance_ohm: float
    rectifier_drop_v: float
    excitation_w: float
    voltage_v: float = 28.0
    max_current: tuple[tuple[float, float], ...] = ((1800.0, 60.0), (3000.0, 95.0), (6000.0, 110.0))


ALT_STD = AlternatorParams(name="Synthetic 28 V / 110 A alternator, standard efficiency, V-belt",
                           pulley_ratio=3.0, belt_efficiency=0.95, c_fw1_w=30.0, c_fw2_w=3.0, c_fe_w=25.0,
                           resistance_ohm=0.20, rectifier_drop_v=2.0, excitation_w=70.0)
ALT_HI_EFF = AlternatorParams(name="Synthetic 28 V / 110 A alternator, high efficiency, toothed belt",
                              pulley_ratio=3.0, belt_efficiency=0.98, c_fw1_w=14.0, c_fw2_w=1.4, c_fe_w=14.0,
                              resistance_ohm=0.11, rectifier_drop_v=0.8, excitation_w=40.0)
#: The city bus's alternator type, 28 V / 150 A (heavy-duty bus alternators are 28 V machines of 100-150 A;
#: a 12 m city bus carries two or three of them): the loss terms of the 110 A machines scaled to the larger
#: machine (friction, windage, iron and excitation x 4/3, winding resistance x 0.7, i.e. the same current
#: density), so that its efficiencies match the 110 A machine of the same technology.
BUS_ALTERNATOR_MAX_CURRENT = ((1800.0, 90.0), (3000.0, 135.0), (6000.0, 150.0))
ALT_BUS_STD = AlternatorParams(name="Synthetic 28 V / 150 A bus alternator, standard efficiency, V-belt",
                               pulley_ratio=3.0, belt_efficiency=0.95, c_fw1_w=40.0, c_fw2_w=4.0, c_fe_w=33.0,
                               resistance_ohm=0.14, rectifier_drop_v=2.0, excitation_w=90.0,
                               max_current=BUS_ALTERNATOR_MAX_CURRENT)
ALT_BUS_HI_EFF = AlternatorParams(name="Synthetic 28 V / 150 A bus alternator, high efficiency, toothed belt",
                                  pulley_ratio=3.0, belt_efficiency=0.98, c_fw1_w=19.0, c_fw2_w=1.9, c_fe_w=19.0,
                                  resistance_ohm=0.08, rectifier_drop_v=0.8, excitation_w=50.0,
                                  max_current=BUS_ALTERNATOR_MAX_CURRENT)
#: Every alternator type of the example: id -> parameters.
ALTERNATORS = {"alt-std": ALT_STD, "alt-hi-eff": ALT_HI_EFF, "alt-bus-std": ALT_BUS_STD,
               "alt-bus-hi-eff": ALT_BUS_HI_EFF}
#: ISO 8854 points: speeds [rpm] x fractions of the maximum current at that speed.
ISO_SPEEDS_RPM = (1800.0, 3000.0, 6000.0)
ISO_CURRENT_FRACTIONS = (0.25, 0.5, 0.9)


def alternator_input_torque_nm(speed_rpm, current_a, ap: AlternatorParams) -> np.ndarray:
    """Input torque of the alternator at regulated voltage (sum of losses, see :class:`AlternatorParams`).

    Parameters
    ----------
    speed_rpm : array_like
        Alternator speed. [rpm]
    current_a : array_like
        Output current at the regulated voltage ``ap.voltage_v``. [A]

    Returns
    -------
    numpy.ndarray
        Input torque ``P_mech / omega``. [N·m]
    """
    n = np.asarray(speed_rpm, dtype=float)
    i = np.asarray(current_a, dtype=float)
    k = n / 1000.0
    tab = np.asarray(ap.max_current)
    i_max = np.interp(n, tab[:, 0], tab[:, 1])
    p_mech = (ap.voltage_v * i + ap.c_fw1_w * k + ap.c_fw2_w * k * k + ap.c_fe_w * k ** 1.5 * (0.5 + 0.5 * i / i_max)
              + ap.resistance_ohm * i * i + ap.rectifier_drop_v * i + ap.excitation_w)
    return p_mech / (n * math.pi / 30.0)


# ----------------------------------------------------------------------------------------------
# WHR (ORC on an oil-burner bench)
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class WhrParams:
    """ORC bench model: ``P_el = eta_el(T) * epsilon_hx * dH_exh`` (seed §4.2.4).

    ``eta_el`` rises from ``eta_min`` at ``t_min`` to ``eta_max`` at ``t_max`` in proportion to the
    Carnot efficiency against the sink (``1 - T_sink/T``), i.e. it follows the second-law trend;
    1-10 % (seed §4.2.4 footnote 12 and the ~10 % at engine full load, Hountalas 2010); heat-exchanger
    effectiveness 90 % (seed §4.2.4).
    """

    sink_temperature_c: float = 90.0
    heat_exchanger_effectiveness: float = 0.90
    eta_min: float = 0.01
    eta_max: float = 0.10
    t_min_c: float = 150.0
    t_max_c: float = 500.0
    #: burner set points (seed §4.2.4): (volume flow [m³/s], lambda)
    flows: tuple[tuple[float, float], ...] = (
        (0.05, 7.0), (0.1, 3.0), (0.2, 1.5), (0.3, 1.5), (0.4, 1.5), (0.5, 1.5), (0.6, 1.5), (0.7, 1.5),
        (0.8, 1.5),
    )
    temperatures_c: tuple[float, ...] = (150.0, 200.0, 250.0, 300.0, 350.0, 400.0, 450.0, 500.0)


def orc_electrical_efficiency(temperature_c, w: WhrParams = WhrParams()) -> np.ndarray:
    """Electrical efficiency of the ORC referred to the absorbed heat (see :class:`WhrParams`). [-]"""
    sink = w.sink_temperature_c + T0_K

    def carnot(tc):
        return 1.0 - sink / (np.asarray(tc, dtype=float) + T0_K)

    c0, c1 = carnot(w.t_min_c), carnot(w.t_max_c)
    return w.eta_min + (w.eta_max - w.eta_min) * (carnot(temperature_c) - c0) / (c1 - c0)


@dataclass(frozen=True)
class TegParams:
    """Thermoelectric generator bench model: ``P_el = eta_teg(T_hot) * epsilon_hx * dH_exh`` (seed §4.2.3).

    The hot side of the thermoelectric modules reaches ``T_hot = T_sink + epsilon_hx (T_exh - T_sink)`` (a
    compact exhaust heat exchanger of limited effectiveness), the cold side is the coolant at ``T_sink``; the
    module efficiency is the maximum conversion efficiency of a thermoelectric generator with a mean figure of
    merit ``ZT`` (Ioffe): ``eta = (1 - Tc/Th) (sqrt(1 + ZT) - 1) / (sqrt(1 + ZT) + Tc/Th)``, a few per cent of
    the absorbed heat for ``ZT`` = 0.8 (bismuth-telluride-class materials).
    """

    sink_temperature_c: float = 90.0
    heat_exchanger_effectiveness: float = 0.40
    zt: float = 0.8
    flows: tuple[tuple[float, float], ...] = WhrParams().flows
    temperatures_c: tuple[float, ...] = WhrParams().temperatures_c


def teg_electrical_efficiency(temperature_c, t: TegParams = TegParams()) -> np.ndarray:
    """Conversion efficiency of the TEG modules referred to the absorbed heat (see :class:`TegParams`). [-]"""
    tc = t.sink_temperature_c + T0_K
    th = tc + t.heat_exchanger_effectiveness * (np.asarray(temperature_c, dtype=float) + T0_K - tc)
    m = math.sqrt(1.0 + t.zt)
    return (1.0 - tc / th) * (m - 1.0) / (m + tc / th)


# ==============================================================================================
# Mission cycles: VECTO's declaration cycles (package data)
# ==============================================================================================

#: Example cycle id -> VECTO declaration mission cycle in ``pipeline/data/cycles/`` (copied unmodified; source
#: repository, commit and licence EUPL-1.2 in that folder's MANIFEST.md).
MISSION_CYCLES = {"long-haul": "LongHaul.vdri", "regional-delivery": "RegionalDelivery.vdri",
                  "urban-delivery": "UrbanDelivery.vdri", "urban-bus": "Urban.vdri"}
#: Where the copies of :data:`MISSION_CYCLES` come from (written into ``inputs/README.md``).
CYCLE_SOURCE = ("public repository `TUMFTM/TruckBatteryDesign`, folder `Step3_power_profile/inputs/drivingcycles/`, "
                "commit `5890a83e58e429f33a73eaaaac13382e21d14bdd` (a copy of VECTO's "
                "`VectoCore/VectoCore/Resources/Declaration/MissionCycles/`)")


def mission_cycle_bytes(cycle_id: str) -> bytes:
    """The unmodified VECTO declaration cycle behind the example cycle ``cycle_id`` (see :data:`MISSION_CYCLES`)."""
    return (resources.files("pipeline") / "data" / "cycles" / MISSION_CYCLES[cycle_id]).read_bytes()


def cycle_summary(data: bytes) -> dict:
    """Length, rows, stops, speed and gradient range, altitude of a distance-based ``.vdri`` (for the README).

    Stops inside the cycle are rows with a stop time other than the first and the last row; the altitude
    integrates the gradient as constant from a row to the next (the road of a VECTO cycle row runs to the
    next row, user manual ``VDRI.md``).
    """
    lines = [ln for ln in data.decode("utf-8-sig").splitlines() if ln.strip() and not ln.startswith("#")]
    header = [h.strip() for h in lines[0].split(",")]
    arr = np.array([[float(c) for c in ln.split(",")] for ln in lines[1:]])
    col = {h: arr[:, i] for i, h in enumerate(header)}
    s, v, stop, g = col["<s>"], col["<v>"], col["<stop>"], col["<grad>"]
    alt = np.concatenate([[0.0], np.cumsum(g[:-1] / 100.0 * np.diff(s))])
    return {"length_m": s[-1], "rows": len(s), "stops": int((stop[1:-1] > 0).sum()), "stop_time_s": stop.sum(),
            "v_max": v.max(), "grad_min": g.min(), "grad_max": g.max(), "alt_range": alt.max() - alt.min(),
            "alt_end": alt[-1]}


# ==============================================================================================
# Output helpers
# ==============================================================================================


def _fmt(x: float, decimals: int) -> str:
    s = f"{float(x):.{decimals}f}"
    if s.startswith("-") and float(s) == 0.0:
        s = s[1:]
    return s


class _YamlDumper(yaml.SafeDumper):
    """Block-style mappings; lists of scalars (and short rows of tables) in flow style."""


def _represent_list(dumper: yaml.SafeDumper, data: list):
    flow = all(not isinstance(x, (list, dict)) for x in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


def _represent_dict(dumper: yaml.SafeDumper, data: dict):
    return dumper.represent_mapping("tag:yaml.org,2002:map", data.items(), flow_style=False)


_YamlDumper.add_representer(list, _represent_list)
_YamlDumper.add_representer(dict, _represent_dict)


class _Writer:
    """Collect generated files (relative path -> bytes); write them at the end."""

    def __init__(self) -> None:
        self.files: dict[str, bytes] = {}

    def text(self, rel: str, text: str) -> None:
        if not text.endswith("\n"):
            text += "\n"
        self.files[rel] = text.encode("utf-8")

    def csv(self, rel: str, header: Sequence[str], rows: Iterable[Sequence], decimals: Sequence[int | None],
            comments: Sequence[str] = ()) -> None:
        lines = [f"# {SYNTHETIC_LABEL}; generated by {GENERATOR}"]
        lines += [f"# {c}" for c in comments]
        lines.append(",".join(header))
        for row in rows:
            cells = []
            for v, d in zip(row, decimals):
                cells.append(str(v) if d is None else _fmt(v, d))
            lines.append(",".join(cells))
        self.text(rel, "\n".join(lines))

    def yaml(self, rel: str, data: dict, comment: str) -> None:
        head = f"# {SYNTHETIC_LABEL}; generated by {GENERATOR}\n# {comment}\n"
        body = yaml.dump(data, Dumper=_YamlDumper, sort_keys=False, width=110, allow_unicode=True)
        self.text(rel, head + body)

    def write(self, out: Path) -> list[Path]:
        written = []
        for rel, data in sorted(self.files.items()):
            path = out / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            if not path.exists() or path.read_bytes() != data:
                tmp = path.with_name(path.name + ".tmp")
                tmp.write_bytes(data)
                tmp.replace(path)
            written.append(path)
        return written


def _r(x: float, decimals: int) -> float:
    """Round to the written precision (so derived quantities use the numbers as written)."""
    return float(_fmt(x, decimals))


# ==============================================================================================
# Builders: one function per component, all returning plain data (rows, dicts)
# ==============================================================================================


@dataclass(frozen=True)
class FullLoadTable:
    """The full-load table as written to ``full_load.csv`` (rounded values)."""

    speed_rpm: np.ndarray
    max_torque_nm: np.ndarray
    motoring_torque_nm: np.ndarray

    def max_torque(self, n) -> np.ndarray:
        return np.interp(n, self.speed_rpm, self.max_torque_nm)

    def motoring_torque(self, n) -> np.ndarray:
        return np.interp(n, self.speed_rpm, self.motoring_torque_nm)


def full_load_table(p: EngineParams = EngineParams()) -> FullLoadTable:
    """Full-load and motoring curve from idle to ``max_speed_rpm`` every ``map_speed_step_rpm``."""
    n = np.arange(p.idle_speed_rpm, p.max_speed_rpm + 0.5, p.map_speed_step_rpm)
    tmax = np.array([_r(x, 1) for x in full_load_torque_nm(n, p)])
    tmot = np.array([_r(-x, 1) for x in friction_torque_nm(n, p)])
    return FullLoadTable(n, tmax, tmot)


#: Torque levels of the fuel map as fractions of the full-load torque at each speed; 1.05 lies slightly
#: above full load so that the convex hull of the points covers the full-load curve (seed §3.3.5).
FUEL_MAP_LOAD_FRACTIONS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.05)


def fuel_map_rows(fl: FullLoadTable, p: EngineParams = EngineParams()) -> list[tuple[float, float, float]]:
    """Steady-state map points ``(speed, torque, fuel)``: at each full-load speed the motoring point
    (zero fuel), 0 N·m, and :data:`FUEL_MAP_LOAD_FRACTIONS` of the full-load torque."""
    rows = []
    for n, tmax, tmot in zip(fl.speed_rpm, fl.max_torque_nm, fl.motoring_torque_nm):
        rows.append((n, tmot, 0.0))
        for t in [0.0] + [_r(f * tmax, 1) for f in FUEL_MAP_LOAD_FRACTIONS]:
            rows.append((n, t, _r(float(reference_fuel_rate_g_per_h(n, t, p)), 1)))
    return rows


def exhaust_map_rows(fl: FullLoadTable, p: EngineParams = EngineParams(), a: AirPathParams = AirPathParams()):
    """Exhaust map ``(speed, torque, volume flow, temperature, lambda)`` at the fired map points up to
    full load (0 N·m and the load fractions <= 1)."""
    rows = []
    for n, tmax in zip(fl.speed_rpm, fl.max_torque_nm):
        for t in [0.0] + [_r(f * tmax, 1) for f in FUEL_MAP_LOAD_FRACTIONS if f <= 1.0]:
            v, temp, lam = exhaust_state(n, t, p, a)
            rows.append((n, t, float(v), float(temp), float(lam)))
    return rows


def _lag(target: np.ndarray, tau_s: float, x0: float) -> np.ndarray:
    """First-order lag of a 1 Hz signal: ``x_k = x_{k-1} + (u_k - x_{k-1}) * (1 - exp(-1/tau))``."""
    a = 1.0 - math.exp(-1.0 / tau_s)
    out = np.empty_like(target)
    x = x0
    for k, u in enumerate(target):
        x = x + (u - x) * a
        out[k] = x
    return out


#: Segment statistics per sub-cycle: speed range [rpm], load range [-], segment length [s],
#: probabilities and lengths [s] of idle and motored segments.
WHTC_SEGMENT_STATS = {
    "urban": dict(speed=(650.0, 1250.0), load=(0.05, 0.65), length=(3, 12), p_idle=0.22, idle=(5, 35),
                  p_motor=0.22, motor=(2, 8)),
    "rural": dict(speed=(950.0, 1500.0), load=(0.15, 0.80), length=(4, 20), p_idle=0.03, idle=(4, 10),
                  p_motor=0.15, motor=(2, 10)),
    "motorway": dict(speed=(1200.0, 1750.0), load=(0.30, 0.95), length=(5, 30), p_idle=0.0, idle=(4, 8),
                     p_motor=0.10, motor=(2, 8)),
}


def whtc_trace(fl: FullLoadTable, p: EngineParams = EngineParams(), w: WhtcParams = WhtcParams()):
    """Synthetic 1 Hz WHTC-like hot trace (not the normative WHTC table of GTR No. 4).

    Random segments per sub-cycle (:data:`WHTC_SEGMENT_STATS`): idling at idle speed and a small
    torque, driving at a speed and load level, motored decelerations on the motoring curve.  Speed
    and torque follow the segment targets through first-order lags; every sample lies inside the
    full-load / motoring envelope of ``fl``.

    Returns
    -------
    tuple of numpy.ndarray
        ``(time_s, speed_rpm, torque_nm, motoring)`` with 1801 samples (0...1800 s), rounded to the
        written precision (0.1 rpm, 0.1 N·m); ``motoring`` flags motored samples (fuel cut-off).
    """
    rng = np.random.default_rng(w.seed)
    n_samples = 1801
    kind = np.empty(n_samples, dtype=object)
    n_target = np.zeros(n_samples)
    load_target = np.zeros(n_samples)
    bounds = {"urban": (0, 900), "rural": (900, 1380), "motorway": (1380, 1801)}
    for sub, (k0, k1) in bounds.items():
        st = WHTC_SEGMENT_STATS[sub]
        k = k0
        if sub == "urban":  # start with idling
            kind[0:10], n_target[0:10], k = "idle", p.idle_speed_rpm, 10
        while k < k1:
            u = rng.random()
            if u < st["p_idle"]:
                length, what = int(rng.integers(st["idle"][0], st["idle"][1] + 1)), "idle"
            elif u < st["p_idle"] + st["p_motor"]:
                length, what = int(rng.integers(st["motor"][0], st["motor"][1] + 1)), "motor"
            else:
                length, what = int(rng.integers(st["length"][0], st["length"][1] + 1)), "drive"
            seg = slice(k, min(k + length, k1))
            kind[seg] = what
            if what == "idle":
                n_target[seg] = p.idle_speed_rpm
            else:
                lo, hi = st["speed"]
                n_target[seg] = lo + (hi - lo) * rng.random()
                lo, hi = st["load"]
                load_target[seg] = lo + (hi - lo) * rng.random()
            k += length
    # end of the test: motored run-down, then idling
    kind[1780:1793], kind[1793:] = "motor", "idle"
    n_target[1780:1793], n_target[1793:] = 900.0, p.idle_speed_rpm
    # slow random wander of the driving segments (AR(1), correlation 0.9 per second)
    drive = kind == "drive"
    eps = rng.standard_normal((2, n_samples))
    wander = np.zeros((2, n_samples))
    for k in range(1, n_samples):
        wander[:, k] = 0.9 * wander[:, k - 1] + math.sqrt(1.0 - 0.81) * eps[:, k]
    n_target = np.where(drive, n_target + w.speed_wander_rpm * wander[0], n_target)
    load_target = np.where(drive, np.clip(load_target * (1.0 + w.load_wander * wander[1]), 0.02, 0.98), load_target)
    speed = _lag(n_target, w.speed_lag_s, p.idle_speed_rpm)
    speed[kind == "idle"] = np.maximum(speed[kind == "idle"], p.idle_speed_rpm)
    speed = np.clip(speed, p.idle_speed_rpm, 0.95 * p.max_speed_rpm)
    speed = np.array([_r(x, 1) for x in speed])
    idle_torque = 20.0 + 20.0 * rng.random(n_samples)  # accessories at idle [N·m]
    drive_torque = load_target * fl.max_torque(speed)
    t_target = np.where(kind == "idle", idle_torque, np.where(kind == "motor", fl.motoring_torque(speed), drive_torque))
    torque = _lag(t_target, w.torque_lag_s, 20.0)
    motoring = kind == "motor"
    torque[motoring] = fl.motoring_torque(speed[motoring])
    t_min = np.ceil(np.round(fl.motoring_torque(speed) * 10.0, 6)) / 10.0
    t_max = np.floor(np.round(0.98 * fl.max_torque(speed) * 10.0, 6)) / 10.0
    torque = np.clip(np.array([_r(x, 1) for x in torque]), t_min, t_max)
    torque = np.array([_r(x, 1) for x in torque])
    time = np.arange(n_samples, dtype=float)
    return time, speed, torque, motoring


def _trapezoid(y: np.ndarray, x: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def whtc_measured_rows(time, speed, torque, motoring, p: EngineParams = EngineParams(), w: WhtcParams = WhtcParams()):
    """Synthetic "measured" WHTC results per sub-cycle.

    ``fuel_g = (1 + penalty_sub) * integral(m_f,ref(n, T) dt)`` over the sub-cycle (trapezoidal rule,
    reference model :func:`reference_fuel_rate_g_per_h`, zero when motored), and the electrical energy
    of the engine's electric water pump ``-integral(P_pump dt)`` (consumed, hence negative; seed §4.1.2).

    Returns
    -------
    list of tuple
        ``(subcycle, fuel_g, electrical_energy_kwh)``
    """
    fc = np.where(motoring, 0.0, reference_fuel_rate_g_per_h(speed, torque, p))  # g/h
    fuel_power_kw = fc / 3.6e6 * p.lhv_mj_per_kg * 1e6 / 1e3
    rated_fuel_kw = float(reference_fuel_rate_g_per_h(p.rated_speed_rpm, full_load_torque_nm(p.rated_speed_rpm, p), p)
                          / 3.6e6 * p.lhv_mj_per_kg * 1e3)
    pump_kw = w.pump_base_kw + w.pump_slope_kw * fuel_power_kw / rated_fuel_kw
    penalty = dict(w.transient_penalty)
    rows = []
    for sub, t0, t1 in WHTC_SUBCYCLES:
        m = (time >= t0) & (time <= t1)
        fuel_g = (1.0 + penalty[sub]) * _trapezoid(fc[m] / 3600.0, time[m])
        e_kwh = -_trapezoid(pump_kw[m], time[m]) / 3600.0
        rows.append((sub, fuel_g, e_kwh))
    return rows


def loss_test_rows(ratios: Sequence[float], seed: int, indirect: GearLossParams = INDIRECT_GEAR_LOSS,
                   direct: GearLossParams = DIRECT_GEAR_LOSS, axle: GearLossParams = AXLE_LOSS):
    """Loss tests ``(gear, input speed, input torque, torque loss)`` of the axle (gear 0) and every gear,
    from :func:`vecto_type_torque_loss_nm` plus Gaussian measurement noise
    (sd = ``LOSS_NOISE_REL * loss + LOSS_NOISE_ABS_NM``), rounded to 0.01 N·m."""
    rng = np.random.default_rng(seed)
    rows = []
    gears = [(0, axle, AXLE_TEST_SPEEDS_RPM, AXLE_TEST_TORQUES_NM)]
    for g, ratio in enumerate(ratios, start=1):
        gears.append((g, direct if abs(ratio - 1.0) < 1e-12 else indirect, GEAR_TEST_SPEEDS_RPM, GEAR_TEST_TORQUES_NM))
    for g, lp, speeds, torques in gears:
        for n in speeds:
            for t in torques:
                loss = float(vecto_type_torque_loss_nm(n, t, lp))
                noisy = loss + (LOSS_NOISE_REL * loss + LOSS_NOISE_ABS_NM) * float(rng.standard_normal())
                rows.append((g, n, t, max(noisy, 0.0)))
    return rows


def iso8854_rows(ap: AlternatorParams):
    """ISO 8854:2012 §5.6-type points: 3 speeds x 3 currents at the regulated voltage, with input torque."""
    tab = np.asarray(ap.max_current)
    rows = []
    for n in ISO_SPEEDS_RPM:
        i_max = float(np.interp(n, tab[:, 0], tab[:, 1]))
        for f in ISO_CURRENT_FRACTIONS:
            i = _r(f * i_max, 1)
            rows.append((n, i, ap.voltage_v, float(alternator_input_torque_nm(n, i, ap))))
    return rows


def burner_bench_rows(w: WhrParams = WhrParams()):
    """Burner-bench map ``(volume flow, temperature, lambda, electrical power)`` (seed §4.2.4):
    ``P_el = eta_el(T) * epsilon * dH(V, T, lambda)``."""
    return _bench_rows(w.flows, w.temperatures_c, w.sink_temperature_c, lambda t: orc_electrical_efficiency(t, w),
                       w.heat_exchanger_effectiveness)


def teg_bench_rows(t: TegParams = TegParams()):
    """Burner-bench map of the TEG ``(volume flow, temperature, lambda, electrical power)`` (seed §4.2.3/4.2.4):
    ``P_el = eta_teg(T) * epsilon * dH(V, T, lambda)``."""
    return _bench_rows(t.flows, t.temperatures_c, t.sink_temperature_c, lambda tc: teg_electrical_efficiency(tc, t),
                       t.heat_exchanger_effectiveness)


def _bench_rows(flows, temperatures_c, sink_temperature_c, efficiency, effectiveness: float):
    """Burner-bench rows ``(volume flow, temperature, lambda, P_el = eta(T) * epsilon * dH(V, T, lambda))``
    of a unit with electrical efficiency ``efficiency(T)`` (seed §4.2.4)."""
    return [(v, t, lam, float(efficiency(t)) * effectiveness
             * float(exhaust_enthalpy_flow_kw(v, t, lam, sink_temperature_c)))
            for v, lam in flows for t in temperatures_c]


def time_cycle_rows():
    """Small time-based cycle ``(t, v, grad)``: drive-off at 0.5 m/s² to 50 km/h, cruise on a gentle
    hill, braking at 0.8 m/s² to standstill; 1 Hz, 150 s."""
    rows = []
    v = 0.0
    for t in range(0, 151):
        if t < 5:
            v = 0.0
        elif v < 50.0 and t < 100:
            v = min(50.0, (t - 5) * 0.5 * 3.6)
        elif t >= 120:
            v = max(0.0, 50.0 - (t - 120) * 0.8 * 3.6)
        grad = 1.5 * math.sin(math.pi * t / 150.0) if 5 <= t < 145 else 0.0
        rows.append((t, v, grad))
    return rows


def engine_cycle_rows(fl: FullLoadTable):
    """Small engine-only cycle ``(t, n, Me)`` inside the e325 envelope: idle, ramps, a full-load step
    (98 % of full load), a motored phase on the motoring curve and back to idle; 1 Hz, 120 s."""
    knots = [(0, 600.0, 30.0), (10, 600.0, 30.0), (20, 1200.0, 800.0), (40, 1200.0, 800.0), (45, 1400.0, None),
             (65, 1400.0, None), (70, 1600.0, 400.0), (85, 1600.0, 400.0), (87, 1500.0, "mot"), (100, 900.0, "mot"),
             (105, 600.0, 30.0), (120, 600.0, 30.0)]
    ts = [k[0] for k in knots]
    ns = [k[1] for k in knots]
    rows = []
    for t in range(0, 121):
        n = _r(float(np.interp(t, ts, ns)), 1)
        j = max(i for i, k in enumerate(knots) if k[0] <= t)
        spec = knots[j][2]
        if spec == "mot":
            me = math.ceil(round(float(fl.motoring_torque(n)) * 10.0, 6)) / 10.0
        elif spec is None:
            me = math.floor(round(0.98 * float(fl.max_torque(n)) * 10.0, 6)) / 10.0
        else:
            nxt = knots[j + 1] if j + 1 < len(knots) else knots[j]
            a = spec
            b = nxt[2] if isinstance(nxt[2], float) else spec
            frac = 0.0 if nxt[0] == knots[j][0] else (t - knots[j][0]) / (nxt[0] - knots[j][0])
            me = a + (b - a) * frac
        rows.append((t, n, me))
    return rows


def retarder_loss_table() -> list[list[float]]:
    """Drag torque of the (off) secondary retarder: ``T = 5 + 3e-6 n^2`` [N·m] (synthetic)."""
    return [[float(n), _r(5.0 + 3e-6 * n * n, 2)] for n in range(0, 3001, 500)]


# ----------------------------------------------------------------------------------------------
# Vehicle
# ----------------------------------------------------------------------------------------------

G = 9.81


def iso28580_test_load_n(load_index_kg: float) -> float:
    """ISO 28580 test load of a truck tyre: 85 % of the maximum load of its load index [N]."""
    return _r(0.85 * load_index_kg * G, 0)


def axle(tyre: str, load_index_kg: float, wheel_inertia_kgm2: float, rrc_iso: float, load_share: float,
         twin_tyres: bool) -> dict:
    """One axle of an example vehicle file: its tyres' ISO 28580 test load from their load index [kg]."""
    return {"rrc_iso": rrc_iso, "fz_iso_n": iso28580_test_load_n(load_index_kg), "load_share": load_share,
            "twin_tyres": twin_tyres, "wheel_inertia_kgm2": _r(wheel_inertia_kgm2, 1), "tyre": tyre}


def vehicle_data() -> dict:
    """The example vehicle (see ``inputs/README.md`` for the sources of every figure)."""
    axles = [axle("315/70 R22.5 (LI 156)", 4000.0, 2 * 11.6, 0.0055, 0.2, False),
             axle("315/70 R22.5 (LI 154 dual)", 3750.0, 4 * 11.6, 0.0065, 0.25, True)]
    axles += [axle("385/65 R22.5 (LI 164)", 5000.0, 2 * 14.7, 0.0055, share, False)
              for share in (0.1833, 0.1833, 0.1834)]
    curb, trailer_mass, gcw = 8229.0, 7500.0, 40000.0
    return {
        "name": "Synthetic Class-5-like 4x2 tractor with 3-axle semitrailer",
        "synthetic": True,
        "category": "tractor",
        "curb_mass_kg": curb,
        "body_trailer_mass_kg": trailer_mass,
        "loadings": {"empty": 0.0, "reference": 19300.0, "full": gcw - curb - trailer_mass},
        "max_total_mass_kg": gcw,
        "cda_m2": 5.3,
        "cross_wind_correction": "vecto-speed-dependent",
        "dynamic_wheel_radius_m": 0.492,
        "axles": axles,
        "engine": "e325",
        "gearbox": "amt12",
        "alternator": "alt-std",
        "shift": {
            "traction_interruption_s": 1.0, "torque_reserve": 0.2, "skip_gears": True, "early_upshift": True,
            "upshift_after_downshift_delay_s": 10.0, "downshift_after_upshift_delay_s": 10.0,
            "upshift_min_acceleration_m_per_s2": 0.1, "start_torque_reserve": 0.2, "start_speed_m_per_s": 2.0,
            "start_acceleration_m_per_s2": 0.6,
        },
        "retarder": {"type": "secondary", "ratio": 1.0, "loss_table": retarder_loss_table()},
        "auxiliaries": [
            {"type": "constant", "name": "fan-steering-compressor-hvac", "power_w": 4500.0},
            {"type": "alternator", "name": "electrical-system", "electrical_power_w": 1200.0},
        ],
        "driver": {
            "acceleration_limits": [[0.0, 1.0, -1.0], [25.0, 1.0, -1.0], [50.0, 0.64, -1.0], [60.0, 0.5, -0.5],
                                    [120.0, 0.5, -0.5]],
            "look_ahead_coasting": {"enabled": True, "preview_distance_factor": 10.0, "df_offset": 2.5,
                                    "df_scaling": 1.5, "min_speed_kmh": 50.0},
            "overspeed": {"mode": "overspeed", "min_speed_kmh": 50.0, "allowed_overspeed_kmh": 5.0,
                          "underspeed_kmh": 5.0},
            "stop_start": {"enabled": False},
        },
        "missions": [
            {"name": "long-haul", "cycle": "long-haul", "mission_profile": "long-haul",
             "loadings": ["reference", "full"]},
            {"name": "regional-delivery", "cycle": "regional-delivery", "mission_profile": "regional-delivery",
             "loadings": ["empty", "reference"]},
            {"name": "urban-delivery", "cycle": "urban-delivery", "mission_profile": "urban-delivery",
             "loadings": ["reference"]},
        ],
        "simulation": {"time_step_s": 0.5},
    }


#: Lighting of the example city bus (seed §4.3.4.1, Table 1: P_effect = quantity x P_single x usage):
#: name -> (quantity, bulb/halogen power [W], LED power [W], usage).  The front and side lamps are the rows of
#: seed Table 1 with its quantities, usage factors and bulb and LED powers, except the side marker lamps: eight
#: on a 12 m bus (UN R48: at most 3 m apart) instead of Table 1's two.  The rear lamps, not in Table 1, use the
#: same lamp types (P21W stop and turn lamps, R5W position and licence-plate lamps) and LED powers of the
#: same order; the saloon has 18 fluorescent tubes of 36 W (LED strips of 16 W), lit whenever the bus is in
#: service; three destination displays (front, side, rear) of 60 W (LED 20 W).
BUS_LIGHTING = {
    "headlamps-low-beam": (2, 70.0, 25.0, 0.5),
    "headlamps-high-beam": (2, 70.0, 25.0, 0.25),
    "front-fog-lamps": (2, 70.0, 25.0, 0.05),
    "front-turn-signal-lamps": (2, 21.0, 2.0, 0.05),
    "front-corner-marker-lamps": (2, 5.0, 0.9, 0.5),
    "front-clearance-lamps": (2, 5.0, 0.5, 0.5),
    "daytime-running-lamps": (2, 21.0, 5.5, 0.5),
    "side-turn-signal-lamps": (2, 21.0, 2.0, 0.05),
    "side-marker-lamps": (8, 5.0, 1.0, 0.5),
    "rear-position-and-clearance-lamps": (4, 5.0, 0.5, 0.5),
    "stop-lamps": (3, 21.0, 4.0, 0.25),
    "rear-turn-signal-lamps": (2, 21.0, 2.0, 0.05),
    "licence-plate-lamps": (2, 5.0, 1.0, 0.5),
    "saloon-lighting": (18, 36.0, 16.0, 1.0),
    "destination-displays": (3, 60.0, 20.0, 1.0),
}
#: The bus's other electrical consumers (seed §4.3.4.1 names air conditioning, heating, wipers, audio system
#: and bus displays besides the lighting, without table values): name -> (quantity, power [W], usage as a mean
#: over the year and the day).  HVAC: four 250 W evaporator/saloon blowers of the roof unit (ventilation all
#: year, cooling in summer, the heating air in winter: 60 %), two 300 W condenser fans (air-conditioning
#: season, 30 %), the driver's climate and defroster blower, six 40 W floor-convector fans (heating season,
#: 40 %) and the heating circuit's circulation pump; one wiper motor; three electric door drives of 300 W
#: moving some 5 % of the time (about 6 s per door and stop); ticketing (driver's ticket machine and four
#: validators), passenger information (two saloon screens), on-board computer with radio and vehicle-location
#: unit, video surveillance: the equipment of a 12 m city bus in regular service.
BUS_OTHER_CONSUMERS = {
    "hvac-saloon-blowers": (4, 250.0, 0.6),
    "hvac-condenser-fans": (2, 300.0, 0.3),
    "driver-climate-and-defroster-blower": (1, 250.0, 0.6),
    "floor-convector-fans": (6, 40.0, 0.4),
    "heating-circulation-pump": (1, 120.0, 0.5),
    "wiper-motor": (1, 200.0, 0.15),
    "door-drives": (3, 300.0, 0.05),
    "ticket-machine": (1, 100.0, 1.0),
    "ticket-validators": (4, 25.0, 1.0),
    "passenger-information-screens": (2, 40.0, 1.0),
    "on-board-computer-and-radio": (1, 120.0, 1.0),
    "video-surveillance": (1, 60.0, 1.0),
}
#: Basic power demand of the bus besides the consumer list: engine, gearbox, brake and body control units,
#: sensors and actuators, cockpit instruments (seed §4.3.4.1, "basic power demand of the vehicle"), about
#: 21 A at 28 V. [W]
BUS_CONSTANT_ELECTRICAL_W = 600.0
#: Alternators of the bus: three of type alt-bus-std (3 x 150 A).  At idle (600 rpm, 1800 rpm at the
#: alternator) three machines deliver some 6.8 kW; the bus needs 4.1-4.3 kW on a summer evening (air
#: conditioning at full power, lamps on) or a winter evening (heating blowers, wiper, lamps), which two machines
#: (4.5 kW) would cover without a margin to recharge the battery at the stops.
BUS_ALTERNATOR_COUNT = 3


def bus_consumers(led: bool = False) -> list[dict]:
    """Consumer list of the example city bus with bulb/halogen (default) or LED lighting: the lighting rows
    (:data:`BUS_LIGHTING`, in this order, first), then the other consumers (:data:`BUS_OTHER_CONSUMERS`)."""
    rows = [{"name": name, "quantity": q, "power_w": led_w if led else bulb_w, "usage": use}
            for name, (q, bulb_w, led_w, use) in BUS_LIGHTING.items()]
    return rows + [{"name": name, "quantity": q, "power_w": w, "usage": use}
                   for name, (q, w, use) in BUS_OTHER_CONSUMERS.items()]


def bus_electrical_demand_w(led: bool = False) -> float:
    """Mean electrical demand of the example city bus: constant power plus the consumer list. [W]"""
    return BUS_CONSTANT_ELECTRICAL_W + sum(c["quantity"] * c["power_w"] * c["usage"] for c in bus_consumers(led))


def bus_vehicle_data() -> dict:
    """The example 12 m low-floor city bus (see ``inputs/README.md`` for the sources of every figure)."""
    axles = [axle("275/70 R22.5 (LI 152)", 3550.0, 2 * 9.7, 0.0060, 0.35, False),
             axle("275/70 R22.5 (LI 148 dual)", 3150.0, 4 * 9.7, 0.0070, 0.65, True)]
    curb, gvw, pax_kg = 11500.0, 18000.0, 68.0
    return {
        "name": "Synthetic 12 m low-floor 4x2 city bus",
        "synthetic": True,
        "category": "citybus",
        "curb_mass_kg": curb,
        "loadings": {"low": 18 * pax_kg, "reference": 55 * pax_kg, "full": 95 * pax_kg},
        "max_total_mass_kg": gvw,
        "cda_m2": 4.7,
        "cross_wind_correction": "vecto-speed-dependent",
        "dynamic_wheel_radius_m": 0.465,
        "axles": axles,
        "engine": "e325",
        "gearbox": "amt6-bus",
        "axle_ratio": BUS_AXLE_RATIO,
        "alternator": "alt-bus-std",
        "shift": {
            "traction_interruption_s": 1.0, "torque_reserve": 0.2, "skip_gears": True, "early_upshift": True,
            "upshift_after_downshift_delay_s": 6.0, "downshift_after_upshift_delay_s": 6.0,
            "upshift_min_acceleration_m_per_s2": 0.1, "start_torque_reserve": 0.2, "start_speed_m_per_s": 1.5,
            "start_acceleration_m_per_s2": 0.8,
        },
        "retarder": {"type": "none"},
        "auxiliaries": [
            {"type": "constant", "name": "fan-steering-compressor", "power_w": 5500.0},
        ],
        "components": [{
            "type": "electrical-system", "name": "electrical", "constant_power_w": BUS_CONSTANT_ELECTRICAL_W,
            "consumers": bus_consumers(led=False),
            "alternator": {"strategy": "conventional", "count": BUS_ALTERNATOR_COUNT},
            "battery": {"capacity_ah": 225.0, "soc_min": 0.6, "soc_max": 0.9, "soc_initial": 0.75,
                        "open_circuit_voltage_v": 25.6, "internal_resistance_ohm": 0.02,
                        "max_charge_power_w": 3000.0, "max_discharge_power_w": 3000.0},
            "charge_balance": "fuel-correction",
        }],
        "driver": {
            # VECTO's bus acceleration limits from 7 km/h on; below, 1.1 m/s2 instead of the bus table's
            # 0.2 m/s2 at standstill (see inputs/README.md)
            "acceleration_limits": [[0.0, 1.1, -1.0], [7.0, 1.1, -1.0], [25.0, 1.1, -1.0], [50.0, 0.6, -1.0],
                                    [60.0, 0.6, -0.5], [120.0, 0.6, -0.5]],
            "look_ahead_coasting": {"enabled": True},
            "stop_start": {"enabled": False},
        },
        "missions": [
            {"name": "urban-bus", "cycle": "urban-bus", "mission_profile": "citybus",
             "loadings": ["low", "reference"]},
        ],
        "simulation": {"time_step_s": 0.5},
    }


def declaration_vehicle_data() -> dict:
    """The example's declaration-mode vehicle: the tractor's own declared data (masses, axles, tyres, CdxA,
    engine, gearbox) and declared auxiliary technologies; the method fixes missions, payloads, semitrailer,
    auxiliary powers and driver (``schemas/vehicle-declaration.schema.yaml``)."""
    eng = vehicle_data()
    axles = [{k: a[k] for k in ("rrc_iso", "fz_iso_n", "twin_tyres", "wheel_inertia_kgm2", "tyre")}
             for a in eng["axles"][:2]]
    return {
        "mode": "declaration",
        "name": "Synthetic Class-5-like 4x2 tractor, declaration mode",
        "synthetic": True,
        "table_version": "current",
        "category": "tractor",
        "axle_configuration": "4x2",
        "tpmlm_kg": 18000.0,
        "curb_mass_kg": eng["curb_mass_kg"],
        "cda_m2": eng["cda_m2"],
        "dynamic_wheel_radius_m": eng["dynamic_wheel_radius_m"],
        "sleeper_cab": True,
        "axles": axles,
        "engine": eng["engine"],
        "gearbox": eng["gearbox"],
        "retarder": eng["retarder"],
        "auxiliaries": {
            "fan": "Crankshaft mounted - Electronically controlled visco clutch",
            "steering_pump": "Fixed displacement",
            "electric_system": "Standard technology",
            "pneumatic_system": "Medium Supply 1-stage + ESS + AMS",
            "hvac": "Default",
        },
        "adas": {"engine_stop_start": False, "eco_roll": False},
        "fuel_type": "diesel",
    }


# ==============================================================================================
# Assembly
# ==============================================================================================


#: Rolling-resistance coefficients of the fleet's low-RRC tyres per axle (-15 % on every axle, seed §4.8;
#: the config's low-RRC variant uses the same values). [-]
LOW_RRC_ISO = (0.0047, 0.0055, 0.0047, 0.0047, 0.0047)
#: Axle ratio of the fleet's down-speeding choice (seed §4.6.4, Table 6; gearbox amt12-dd has it too). [-]
DOWNSPEED_AXLE_RATIO = 2.53


def fleet_data(veh: dict) -> dict:
    """The example fleet ``fleets/tractor-4x2-options.yaml``: four technology options of the tractor, two
    choices each (16 vehicles): tyres, axle ratio, alternator, predictive driver assistance."""
    assert len(veh["axles"]) == len(LOW_RRC_ISO)
    return {
        "description": "fuel-saving technologies of the 4x2 tractor (TU Graz 2014 study, sections 4.3.4, 4.6.4, "
                       "4.8 and 4.10.3)",
        "synthetic": True,
        "base": "tractor-4x2",
        "options": {
            "tyres": {"description": "rolling resistance of the tyres, -15 % on every axle (section 4.8)",
                      "choices": {"standard": {},
                                  "low-rrc": {f"axles.{i}.rrc_iso": r for i, r in enumerate(LOW_RRC_ISO)}}},
            "axle": {"description": "axle ratio, lower for engine down-speeding (section 4.6.4)",
                     "choices": {"std-ratio": {}, "downspeed": {"axle_ratio": DOWNSPEED_AXLE_RATIO}}},
            "alternator": {"description": "high-efficiency alternator with toothed belt (section 4.3.4.2)",
                           "choices": {"alt-std": {}, "alt-hi-eff": {"alternator": "alt-hi-eff"}}},
            "adas": {"description": "predictive driver assistance: look-ahead coasting and eco-roll (section 4.10.3); "
                                    "none = both off",
                     "base": "none",
                     "choices": {"none": {"driver.look_ahead_coasting.enabled": False,
                                          "driver.overspeed.mode": "off"},
                                 "predictive": {"driver.look_ahead_coasting.enabled": True,
                                                "driver.overspeed.mode": "eco-roll"}}},
        },
    }


def build_example() -> dict[str, bytes]:
    """Generate every file of the example data set (relative path -> bytes); nothing is written."""
    wr = _Writer()
    p, a, w = EngineParams(), AirPathParams(), WhtcParams()
    fl = full_load_table(p)
    facts: dict = {}

    # ---- engine e325
    wr.yaml("engines/e325/engine.yaml", {
        "name": "Synthetic 12.7 l 325 kW diesel (Euro VI-like)", "manufacturer": "none (synthetic example)",
        "synthetic": True, "idle_speed_rpm": p.idle_speed_rpm, "rated_power_kw": p.rated_power_kw,
        "rated_speed_rpm": p.rated_speed_rpm, "displacement_l": p.displacement_l, "inertia_kgm2": p.inertia_kgm2,
        "fuel_type": "diesel",
    }, "declared engine data; maps in full_load.csv, fuel_map.csv; WHTC run in whtc.csv, whtc_measured.csv")
    wr.csv("engines/e325/full_load.csv", ["engine_speed_rpm", "max_torque_nm", "motoring_torque_nm"],
           zip(fl.speed_rpm, fl.max_torque_nm, fl.motoring_torque_nm), [0, 1, 1],
           ["full-load and motoring torque [rpm, N m, N m]; no pt1_s column: the generic PT1 table applies"])
    fm = fuel_map_rows(fl, p)
    wr.csv("engines/e325/fuel_map.csv", ["engine_speed_rpm", "torque_nm", "fuel_g_per_h"], fm, [0, 1, 1],
           ["steady-state fuel map [rpm, N m, g/h]; motoring points have zero fuel; top points at 105 % of full load"])
    ex = exhaust_map_rows(fl, p, a)
    wr.csv("engines/e325/exhaust_map.csv",
           ["engine_speed_rpm", "torque_nm", "exhaust_volume_flow_m3_per_s", "exhaust_temperature_c", "lambda"],
           ex, [0, 1, 4, 1, 3],
           ["steady-state exhaust at turbine outlet; volume flow at exhaust temperature and 101.325 kPa [m3/s]"])
    time, speed, torque, motoring = whtc_trace(fl, p, w)
    wr.csv("engines/e325/whtc.csv", ["time_s", "engine_speed_rpm", "torque_nm"], zip(time, speed, torque), [0, 1, 1],
           ["synthetic WHTC-like 1 Hz hot trace (NOT the normative WHTC): urban 0-900 s, rural 900-1380 s, "
            "motorway 1380-1800 s"])
    meas = whtc_measured_rows(time, speed, torque, motoring, p, w)
    wr.csv("engines/e325/whtc_measured.csv", ["subcycle", "fuel_g", "electrical_energy_kwh"], meas, [None, 2, 4],
           ["fuel per sub-cycle [g]; electrical energy of engine-mounted electric systems [kWh], consumed < 0"])

    # ---- gearboxes
    for gid, axle_ratio, seed, desc in (("amt12", 2.64, 4101, "12-speed AMT with axle"),
                                       ("amt12-dd", 2.53, 4102, "12-speed AMT, longer axle for down-speeding")):
        wr.yaml(f"gearboxes/{gid}/gearbox.yaml", {
            "name": f"Synthetic {desc}", "synthetic": True, "type": "AMT", "gear_ratios": list(AMT12_RATIOS),
            "axle_ratio": axle_ratio,
        }, "gear ratios (input/output speed) of gears 1..12 and the axle ratio; losses in loss_tests.csv")
        wr.csv(f"gearboxes/{gid}/loss_tests.csv", ["gear", "input_speed_rpm", "input_torque_nm", "torque_loss_nm"],
               loss_test_rows(AMT12_RATIOS, seed), [None, 0, 0, 2],
               ["torque loss on the input side [N m]; gear 0 = axle (input = cardan shaft); negative torque = drag side"])
    wr.yaml("gearboxes/amt6-bus/gearbox.yaml", {
        "name": "Synthetic 6-speed city-bus gearbox with portal axle (simulated as AMT)", "synthetic": True,
        "type": "AMT", "gear_ratios": list(BUS_GEAR_RATIOS), "axle_ratio": BUS_AXLE_RATIO,
    }, "gear ratios (input/output speed) of gears 1..6 and the axle ratio; losses in loss_tests.csv")
    wr.csv("gearboxes/amt6-bus/loss_tests.csv", ["gear", "input_speed_rpm", "input_torque_nm", "torque_loss_nm"],
           loss_test_rows(BUS_GEAR_RATIOS, 4103), [None, 0, 0, 2],
           ["torque loss on the input side [N m]; gear 0 = axle (input = cardan shaft); negative torque = drag side"])

    # ---- alternators
    alt_eta = {}
    for aid, ap in ALTERNATORS.items():
        iso = iso8854_rows(ap)
        eta = [u * i / (_r(t, 3) * n * math.pi / 30.0) for n, i, u, t in iso]
        alt_eta[aid] = (min(eta), max(eta))
        wr.csv(f"alternators/{aid}/iso8854_points.csv", ["alternator_speed_rpm", "current_a", "voltage_v",
                                                          "input_torque_nm"], iso, [0, 1, 1, 3],
               ["ISO 8854:2012 5.6-type points: output current at regulated voltage, input torque [rpm, A, V, N m]"])
        wr.yaml(f"alternators/{aid}/alternator.yaml", {
            "name": ap.name, "synthetic": True, "pulley_ratio": ap.pulley_ratio, "belt_efficiency": ap.belt_efficiency,
        }, "pulley_ratio = alternator speed / engine speed; belt_efficiency of the drive (V-belt 0.95, toothed 0.98)")

    # ---- WHR
    wh = WhrParams()
    wr.csv("whr/orc1/burner_bench.csv", ["exhaust_volume_flow_m3_per_s", "exhaust_temperature_c", "lambda",
                                         "electrical_power_kw"], burner_bench_rows(wh), [2, 0, 1, 3],
           ["ORC on an oil-burner bench (seed 4.2.4); volume flow at exhaust temperature and 101.325 kPa"])
    wr.yaml("whr/orc1/whr.yaml", {"name": "Synthetic stand-alone ORC unit downstream of the aftertreatment",
                                  "synthetic": True, "sink_temperature_c": wh.sink_temperature_c, "engine": "e325"},
            "sink = engine coolant circuit (seed 4.2.4); engine = id whose exhaust map the burner is compared to")
    tg = TegParams()
    wr.csv("whr/teg1/burner_bench.csv", ["exhaust_volume_flow_m3_per_s", "exhaust_temperature_c", "lambda",
                                         "electrical_power_kw"], teg_bench_rows(tg), [2, 0, 1, 3],
           ["thermoelectric generator on an oil-burner bench (seed 4.2.3, 4.2.4); volume flow at exhaust "
            "temperature and 101.325 kPa"])
    wr.yaml("whr/teg1/whr.yaml", {"name": "Synthetic thermoelectric generator in the exhaust line",
                                  "synthetic": True, "sink_temperature_c": tg.sink_temperature_c, "engine": "e325"},
            "sink = engine coolant circuit (cold side of the modules); engine = id whose exhaust map the burner is "
            "compared to")

    # ---- cycles
    cyc_facts = {}
    for cycle_id, source in MISSION_CYCLES.items():
        data = mission_cycle_bytes(cycle_id)
        cyc_facts[cycle_id] = cycle_summary(data) | {"source": source}
        wr.files[f"cycles/{cycle_id}.vdri"] = data
    wr.csv("cycles/other/time-based-example.vdri", ["<t>", "<v>", "<grad>"], time_cycle_rows(), [0, 2, 3],
           ["time-based speed cycle: t [s], v [km/h], grad [%]"])
    wr.csv("cycles/other/engine-only-example.vdri", ["<t>", "<n>", "<Me>"], engine_cycle_rows(fl), [0, 1, 1],
           ["engine-only cycle for engine e325: t [s], n [rpm], Me [N m]"])

    # ---- vehicle
    veh = vehicle_data()
    wr.yaml("vehicles/tractor-4x2.yaml", veh, "declared vehicle for the mission simulation (schemas/vehicle.schema.yaml)")
    bus = bus_vehicle_data()
    wr.yaml("vehicles/citybus-12m.yaml", bus, "declared vehicle for the mission simulation "
                                              "(schemas/vehicle.schema.yaml)")
    wr.yaml("vehicles/tractor-4x2-decl.yaml", declaration_vehicle_data(),
            "declaration-mode vehicle: declared data only, the method fixes the rest "
            "(schemas/vehicle-declaration.schema.yaml)")

    wr.yaml("fleets/tractor-4x2-options.yaml", fleet_data(veh),
            "declared fleet: every combination of one choice per technology option (schemas/fleet.schema.yaml)")

    facts.update(_engine_facts(fl, fm, ex, meas, p), cycles=cyc_facts, vehicle=veh, alt_eta=alt_eta, bus=bus,
                 teg=tg)
    wr.text("README.md", readme_text(facts, p, a, w, wh))
    return wr.files


def _engine_facts(fl: FullLoadTable, fm, ex, meas, p: EngineParams) -> dict:
    n = np.linspace(fl.speed_rpm[0], fl.speed_rpm[-1], 16001)
    power = fl.max_torque(n) * n * math.pi / 30.0 / 1e3
    arr = np.asarray(fm, dtype=float)
    pos = arr[:, 1] > 0
    bsfc = arr[pos, 2] / (arr[pos, 1] * arr[pos, 0] * math.pi / 30.0 / 1e3)
    k = int(np.argmin(bsfc))
    exa = np.asarray(ex, dtype=float)
    rated = exa[(exa[:, 0] == p.rated_speed_rpm)][-1]  # full-load point at rated speed
    return {
        "rated_exhaust_enthalpy_kw": float(exhaust_enthalpy_flow_kw(rated[2], rated[3], rated[4])),
        "max_power_kw": float(power.max()), "max_power_rpm": float(n[np.argmax(power)]),
        "max_torque_nm": float(fl.max_torque_nm.max()), "n_map_points": len(fm),
        "bsfc_min": float(bsfc[k]), "bsfc_min_at": (float(arr[pos][k, 0]), float(arr[pos][k, 1])),
        "bte_max": 3600.0 / (float(bsfc[k]) * p.lhv_mj_per_kg),
        "exhaust_ranges": {c: (float(exa[:, j].min()), float(exa[:, j].max())) for j, c in
                           ((2, "volume"), (3, "temperature"), (4, "lambda"))},
        "whtc_measured": meas,
    }


# ==============================================================================================
# README
# ==============================================================================================


def readme_text(facts: dict, p: EngineParams, a: AirPathParams, w: WhtcParams, wh: WhrParams) -> str:
    """The generated ``inputs/README.md`` (documents every file, its units and its synthesis)."""
    f = facts
    meas = "\n".join(f"| {s} | {fu:.2f} | {e:.4f} |" for s, fu, e in f["whtc_measured"])
    pen = ", ".join(f"{s} +{100 * v:.0f} %" for s, v in w.transient_penalty)
    cyc = "\n".join(
        f"| `cycles/{name}.vdri` | VECTO `{c['source']}` | {c['length_m']:,.0f} m | {c['rows']:,} | {c['stops']} | "
        f"{c['stop_time_s']:,.0f} | {c['v_max']:.0f} | {c['grad_min']:+.2f} / {c['grad_max']:+.2f} | "
        f"{c['alt_range']:.0f} | {c['alt_end']:+.2f} |"
        for name, c in f["cycles"].items())
    veh = f["vehicle"]
    axles = "\n".join(
        f"| {i} | {ax['tyre']} | {'yes' if ax['twin_tyres'] else 'no'} | {ax['rrc_iso']:.4f} | {ax['fz_iso_n']:.0f} | "
        f"{ax['load_share']:.4f} | {ax['wheel_inertia_kgm2']:.1f} |" for i, ax in enumerate(veh["axles"]))
    exr = f["exhaust_ranges"]
    pi_tab = ", ".join(f"{n:.0f}: {v:.2f}" for n, v in a.pi_full_load)
    alt_rows = "\n".join(
        f"| `{aid}` | {ap.name} | {ap.pulley_ratio} | {ap.belt_efficiency} | {ap.c_fw1_w:g} / {ap.c_fw2_w:g} | "
        f"{ap.c_fe_w:g} | {ap.resistance_ohm:g} | {ap.rectifier_drop_v:g} | {ap.excitation_w:g} |"
        for aid, ap in ALTERNATORS.items())
    flows = ", ".join(f"{v:g} m³/s (λ = {lam:g})" for v, lam in wh.flows)
    bus, tg = f["bus"], f["teg"]
    bus_axles = "\n".join(
        f"| {i} | {ax['tyre']} | {'yes' if ax['twin_tyres'] else 'no'} | {ax['rrc_iso']:.4f} | {ax['fz_iso_n']:.0f} | "
        f"{ax['load_share']:.4f} | {ax['wheel_inertia_kgm2']:.1f} |" for i, ax in enumerate(bus["axles"]))
    bus_cons = "\n".join(f"| {name} | {q} | {b:g} | {l:g} | {u:g} | {q * b * u:g} / {q * l * u:g} |"
                         for name, (q, b, l, u) in BUS_LIGHTING.items())
    bus_other = "\n".join(f"| {name} | {q} | {w:g} | {u:g} | {q * w * u:g} |"
                          for name, (q, w, u) in BUS_OTHER_CONSUMERS.items())
    bus_demand, bus_demand_led = bus_electrical_demand_w(), bus_electrical_demand_w(led=True)
    bus_light = sum(q * b * u for q, b, _l, u in BUS_LIGHTING.values())
    bus_light_led = sum(q * led * u for q, _b, led, u in BUS_LIGHTING.values())
    bus_rest = sum(q * w * u for q, w, u in BUS_OTHER_CONSUMERS.values())
    bus_cap = [(n, BUS_ALTERNATOR_COUNT * ISO_CURRENT_FRACTIONS[-1] * i * ALT_BUS_STD.voltage_v / 1e3)
               for n, i in BUS_ALTERNATOR_MAX_CURRENT]
    bus_batt = bus["components"][0]["battery"]
    teg_lo, teg_hi = (float(teg_electrical_efficiency(t, tg)) for t in (wh.temperatures_c[0], wh.temperatures_c[-1]))
    return f"""# Example input data set

> **SYNTHETIC — not measured data.** Every component file below `inputs/` is made up by
> `pipeline/example_data.py` from simple analytic models so that the whole pipeline can be run and
> tested. The numbers are physically plausible for a 40 t tractor-semitrailer and an 18 t city bus, but
> they describe no real engine, gearbox, alternator, WHR unit or vehicle. Do not use them for any declaration.
> Every CSV starts with a `#` comment line saying so and every YAML has `synthetic: true`.
> The exception are the four mission cycles `cycles/long-haul.vdri`, `cycles/regional-delivery.vdri`,
> `cycles/urban-delivery.vdri` and `cycles/urban-bus.vdri`: they are VECTO's real declaration mission cycles,
> copied unmodified (EUPL-1.2; see "cycles" below).

Regenerate (bit-identical; fixed seeds of `numpy.random.default_rng`, fixed number formats, `\\n` line ends):

```
python -m pipeline make-example --out inputs          # (re)write the files
python -m pipeline make-example --out inputs --check  # exit 1 if a file differs from the generator
```

Conventions: comma-separated, one header line, lines starting with `#` are comments (ignored by the
readers), data row 1 is the first line after the header. Units are in the column-name suffix
(`_rpm`, `_nm` = N·m, `_g_per_h`, `_kw`, `_m3_per_s`, `_c` = °C, `_kwh`, `_a`, `_v`, `_s`); VECTO
cycle headers use VECTO's units (see below). Formats: `docs/architecture.md`, `schemas/*.schema.yaml`.

```
inputs/
  engines/e325/        engine.yaml, full_load.csv, fuel_map.csv, exhaust_map.csv, whtc.csv, whtc_measured.csv
  gearboxes/amt12/     gearbox.yaml, loss_tests.csv         (baseline, axle 2.64)
  gearboxes/amt12-dd/  gearbox.yaml, loss_tests.csv         (variant: down-speeding axle 2.53)
  gearboxes/amt6-bus/  gearbox.yaml, loss_tests.csv         (city bus: 6 speeds, axle {BUS_AXLE_RATIO:g})
  alternators/alt-std/     iso8854_points.csv, alternator.yaml   (baseline, tractor: 28 V / 110 A)
  alternators/alt-hi-eff/  iso8854_points.csv, alternator.yaml   (variant)
  alternators/alt-bus-std/     iso8854_points.csv, alternator.yaml   (baseline, city bus: 28 V / 150 A, three)
  alternators/alt-bus-hi-eff/  iso8854_points.csv, alternator.yaml   (variant)
  whr/orc1/            burner_bench.csv, whr.yaml   (organic Rankine cycle)
  whr/teg1/            burner_bench.csv, whr.yaml   (thermoelectric generator)
  cycles/              long-haul.vdri, regional-delivery.vdri, urban-delivery.vdri, urban-bus.vdri
                       (missions; VECTO's cycles)
  cycles/other/        time-based-example.vdri, engine-only-example.vdri    (reader examples, not missions)
  vehicles/            tractor-4x2.yaml (engineering mode), tractor-4x2-decl.yaml (declaration mode),
                       citybus-12m.yaml (engineering mode, electrical system with consumer list and battery)
  fleets/              tractor-4x2-options.yaml   (16 technology combinations of the tractor)
```

## engines/e325 — 12.7 l, 325 kW diesel

| file | columns [unit] | content |
|---|---|---|
| `engine.yaml` | schema `schemas/engine.schema.yaml` | idle {p.idle_speed_rpm:.0f} rpm, rated {p.rated_power_kw:.0f} kW at {p.rated_speed_rpm:.0f} rpm, {p.displacement_l} l, inertia {p.inertia_kgm2} kg·m² (engine + flywheel + clutch), diesel |
| `full_load.csv` | `engine_speed_rpm` [rpm], `max_torque_nm` [N·m], `motoring_torque_nm` [N·m] | {p.idle_speed_rpm:.0f}…{p.max_speed_rpm:.0f} rpm every {p.map_speed_step_rpm:.0f} rpm; no `pt1_s` (the generic PT1 table applies) |
| `fuel_map.csv` | `engine_speed_rpm` [rpm], `torque_nm` [N·m], `fuel_g_per_h` [g/h] | {f['n_map_points']} steady-state points |
| `exhaust_map.csv` | `engine_speed_rpm` [rpm], `torque_nm` [N·m], `exhaust_volume_flow_m3_per_s` [m³/s], `exhaust_temperature_c` [°C], `lambda` [-] | exhaust at turbine outlet at the fired map points up to full load |
| `whtc.csv` | `time_s` [s], `engine_speed_rpm` [rpm], `torque_nm` [N·m] | 1 Hz hot WHTC-like trace, 0…1800 s |
| `whtc_measured.csv` | `subcycle` (urban, rural, motorway), `fuel_g` [g], `electrical_energy_kwh` [kWh] | "measured" totals per sub-cycle |

**Full-load curve.** Rising from {p.idle_full_load_torque_nm:.0f} N·m at idle as
`T = T_max − (T_max − T_idle)·((n_p − n)/(n_p − n_idle))^{p.low_speed_exponent}` to the plateau of
{p.max_torque_nm:.0f} N·m from {p.plateau_start_rpm:.0f} to {p.plateau_end_rpm:.0f} rpm; then the power rises parabolically to
{p.rated_power_kw:.0f} kW at {p.rated_speed_rpm:.0f} rpm (dP/dn = 0 there); above rated speed a linear governor droop towards
zero torque at {p.governor_zero_torque_rpm:.0f} rpm (the last point, {p.max_speed_rpm:.0f} rpm, keeps a small positive torque).
Maximum power of the written table (linear interpolation): **{f['max_power_kw']:.1f} kW at {f['max_power_rpm']:.0f} rpm**,
maximum torque {f['max_torque_nm']:.0f} N·m.

**Motoring curve / friction.** `T_mot = −FMEP·V_d/(4π)` (four-stroke; Heywood 1988 Eq. 2.19) with
`FMEP = {p.fmep_a} + {p.fmep_b}·(n/1000) + {p.fmep_c}·(n/1000)²` bar (friction incl. pumping, rising with speed).

**Fuel model (the "true" engine).** Willans-type energy balance
`m_f·LHV = (T + T_f)·ω / η_i(n, T + T_f)`, LHV = {p.lhv_mj_per_kg} MJ/kg, zero fuel where the indicated
torque `T + T_f ≤ 0` (fuel cut-off at the motoring curve), and an indicated efficiency
`η_i = {p.eta_i_max} − {p.eta_i_k_speed}·((n − {p.eta_i_n_opt_rpm:.0f})/1000)² − {p.eta_i_k_low}·exp(−T_i/{p.eta_i_t_low_nm:.0f} N·m)
− {p.eta_i_k_high}·(max(0, T_i − {p.eta_i_t_high_nm:.0f} N·m)/1000)²`.
Map points at each full-load speed: the motoring point (fuel 0), 0 N·m, and
{', '.join(f'{x:g}' for x in FUEL_MAP_LOAD_FRACTIONS)} × full-load torque; the points at 1.05 lie slightly above
full load so that the convex hull of the points (Delaunay, seed §3.3.5) covers the full-load and the motoring
curve from idle to {p.max_speed_rpm:.0f} rpm. Rounded to 0.1 N·m and 0.1 g/h.
Best point of the map: **BSFC {f['bsfc_min']:.1f} g/kWh at {f['bsfc_min_at'][0]:.0f} rpm / {f['bsfc_min_at'][1]:.0f} N·m**
(brake efficiency {100 * f['bte_max']:.1f} %).

**Exhaust map.** Air path: charge `m_ch = η_v·ρ_im·V_d·n/120` with η_v = {a.volumetric_efficiency}, intake manifold
{a.intake_manifold_temperature_c:g} °C, boost `p_im/p_amb = 1 + (π_fl(n) − 1)·x^{a.boost_exponent}` with `x = T/T_ref(n)` (full-load
torque, above rated speed rated power/ω) and π_fl at (rpm: ratio) {pi_tab}; cooled EGR
`x_egr = {a.egr_min} + {a.egr_max - a.egr_min:.2f}·(1 − x)`, fresh air `(1 − x_egr)·m_ch`; λ = fresh air/(AFR_st·m_f) with the
diesel surrogate CH_y, y = 23/12 (C12H23, AFR_st = {stoichiometric_afr():.2f}). Exhaust energy above the
{a.ambient_temperature_c:g} °C intake at turbine outlet = `ξ·(fuel power − brake power)`, `ξ = {a.xi_low} + {a.xi_high - a.xi_low:.2f}·x`;
the temperature follows from that energy with the linear-c_p species enthalpies below; the volume flow is
the ideal-gas volume **at the exhaust temperature and 101.325 kPa**. Ranges: volume flow
{exr['volume'][0]:.3f}…{exr['volume'][1]:.3f} m³/s, temperature {exr['temperature'][0]:.0f}…{exr['temperature'][1]:.0f} °C,
λ {exr['lambda'][0]:.2f}…{exr['lambda'][1]:.2f} (≈ 6–7 at idle, 1.25–1.6 at full load; cf. seed §4.2.4, Fig. 13).
Exhaust enthalpy flow above 90 °C at rated power: {f['rated_exhaust_enthalpy_kw']:.0f} kW (the seed's engine: up to 210 kW;
this example keeps the volume flow within the seed's 0.05–0.8 m³/s, hence a somewhat cooler, smaller exhaust flow).

**WHTC trace (`whtc.csv`).** Synthetic, *not* the normative WHTC of GTR No. 4: random (seed {w.seed}) segments
per sub-cycle — urban 0–900 s: idling, short low-speed accelerations (650–1250 rpm, 5–65 % load), motored
decelerations; rural 900–1380 s: 950–1500 rpm, 15–80 %; motorway 1380–1800 s: 1200–1750 rpm, 30–95 %; a
motored run-down and idling at the end. While driving, speed and load wander slowly around the segment
targets (AR(1) noise, ±{w.speed_wander_rpm:g} rpm and ±{100 * w.load_wander:g} % (1 sd)). Speed and torque follow the targets through first-order lags
({w.speed_lag_s:g} s, {w.torque_lag_s:g} s); motored samples lie on the motoring curve (rounded up to 0.1 N·m); every sample is
inside the full-load/motoring envelope of `full_load.csv` (≤ 98 % of full load).

**Measured WHTC results (`whtc_measured.csv`).** Computed from the fuel model above (not from an
interpolation of `fuel_map.csv`), integrated over each sub-cycle with the trapezoidal rule (zero when motored),
times a transient penalty per sub-cycle ({pen}; the seed §4.1.1 footnote 7 reports WHTC factors of 0.99–1.05).
The WHTC correction factor the pipeline derives therefore combines this penalty with the map-interpolation
error. Electrical energy: an engine-mounted electric water pump, `P = {w.pump_base_kw} kW + {w.pump_slope_kw} kW · (fuel power / fuel
power at rated power)`, consumed, hence negative (seed §4.1.2).

| subcycle | fuel_g [g] | electrical_energy_kwh [kWh] |
|---|---|---|
{meas}

## gearboxes/amt12 and gearboxes/amt12-dd — 12-speed AMT with axle

| file | columns [unit] | content |
|---|---|---|
| `gearbox.yaml` | schema `schemas/gearbox.schema.yaml` | type AMT, ratios {', '.join(f'{r:g}' for r in AMT12_RATIOS)} (generic public figures of a 12-speed HD AMT), axle 2.64 (`amt12`) or 2.53 (`amt12-dd`) |
| `loss_tests.csv` | `gear` (0 = axle, 1…12), `input_speed_rpm` [rpm], `input_torque_nm` [N·m], `torque_loss_nm` [N·m] | torque loss on the input side, drive (+) and drag (−) side |

Loss model (VECTO-type, user manual `Gearbox_TransmissionLosses.md`; seed §4.6.1): `T_loss = T_0 + k·n_in + (1 − η)·|T_in|`
— indirect gears T_0 = {INDIRECT_GEAR_LOSS.t0_nm:g} N·m, k = {INDIRECT_GEAR_LOSS.k_nm_per_rpm:g} N·m/rpm, η = {INDIRECT_GEAR_LOSS.efficiency:g};
direct gear (12, ratio 1) {DIRECT_GEAR_LOSS.t0_nm:g} N·m, {DIRECT_GEAR_LOSS.k_nm_per_rpm:g} N·m/rpm, η = {DIRECT_GEAR_LOSS.efficiency:g};
axle {AXLE_LOSS.t0_nm:g} N·m, {AXLE_LOSS.k_nm_per_rpm:g} N·m/rpm, η = {AXLE_LOSS.efficiency:g} (input = cardan shaft) — plus Gaussian
"measurement" noise with sd = {100 * LOSS_NOISE_REL:g} % of the loss + {LOSS_NOISE_ABS_NM:g} N·m (seeds 4101, 4102), rounded to 0.01 N·m.
Test grid: gears {', '.join(str(x) for x in GEAR_TEST_SPEEDS_RPM)} rpm × {', '.join(str(x) for x in GEAR_TEST_TORQUES_NM)} N·m;
axle {', '.join(str(x) for x in AXLE_TEST_SPEEDS_RPM)} rpm × {', '.join(str(x) for x in AXLE_TEST_TORQUES_NM)} N·m.
Outside this grid the lab stage extrapolates by its documented rule.

## gearboxes/amt6-bus — the city bus's 6-speed gearbox with axle

| file | columns [unit] | content |
|---|---|---|
| `gearbox.yaml` | schema `schemas/gearbox.schema.yaml` | type AMT, ratios {', '.join(f'{r:g}' for r in BUS_GEAR_RATIOS)}, axle {BUS_AXLE_RATIO:g} |
| `loss_tests.csv` | `gear` (0 = axle, 1…6), `input_speed_rpm` [rpm], `input_torque_nm` [N·m], `torque_loss_nm` [N·m] | torque loss on the input side, drive (+) and drag (−) side |

Ratios: the published ratios of a six-speed city-bus automatic transmission (direct 4th gear, two overdrives);
axle {BUS_AXLE_RATIO:g}, a portal-axle ratio of 12 m city buses with such a gearbox (first gear {BUS_GEAR_RATIOS[0] * BUS_AXLE_RATIO:.1f},
sixth {BUS_GEAR_RATIOS[-1] * BUS_AXLE_RATIO:.2f} overall). **Gap:** real city buses have a torque-converter automatic that shifts under
load; the pipeline simulates no automatic transmission yet (schema type `AT` is accepted as data only), so
this gearbox is declared and simulated as an AMT, with its clutch launch and the bus's traction interruption
per shift (`shift.traction_interruption_s` of the vehicle), and without converter slip losses. Losses: the
model and test grid of the 12-speed boxes above (indirect gears also for the overdrives, direct for the 4th),
seed 4103.

## alternators/alt-std, alt-hi-eff (tractor) and alt-bus-std, alt-bus-hi-eff (city bus)

| file | columns [unit] | content |
|---|---|---|
| `iso8854_points.csv` | `alternator_speed_rpm` [rpm], `current_a` [A], `voltage_v` [V], `input_torque_nm` [N·m] | 9 points per ISO 8854:2012 §5.6 (seed §4.3.4): {', '.join(f'{x:.0f}' for x in ISO_SPEEDS_RPM)} rpm × {', '.join(f'{100 * x:.0f}' for x in ISO_CURRENT_FRACTIONS)} % of the maximum current at that speed, regulated 28 V |
| `alternator.yaml` | `name`, `pulley_ratio` [-] (alternator/engine speed), `belt_efficiency` [-], `synthetic` | V-belt 0.95 (std), toothed belt 0.98 (hi-eff) (seed §4.3.4.2) |

Loss model: `P_mech = U·I + c_fw1·(n/1000) + c_fw2·(n/1000)² + c_fe·(n/1000)^1.5·(0.5 + 0.5·I/I_max(n)) + R·I² + U_rect·I + P_exc`,
`T = P_mech/ω`; maximum current 60/95/110 A (110 A machines) and {'/'.join(f'{i:.0f}' for _n, i in BUS_ALTERNATOR_MAX_CURRENT)} A (150 A bus machines) at
1800/3000/6000 rpm. The bus machines' loss terms are the 110 A machines' scaled to the larger machine (friction,
windage, iron and excitation × 4/3, winding resistance × 0.7: the same current density). Efficiency `η = U·I/(T·ω)`
over the nine points: {100 * f['alt_eta']['alt-std'][0]:.0f}–{100 * f['alt_eta']['alt-std'][1]:.0f} % (std) and
{100 * f['alt_eta']['alt-hi-eff'][0]:.0f}–{100 * f['alt_eta']['alt-hi-eff'][1]:.0f} % (hi-eff), bus machines {100 * f['alt_eta']['alt-bus-std'][0]:.0f}–{100 * f['alt_eta']['alt-bus-std'][1]:.0f} % (std) and
{100 * f['alt_eta']['alt-bus-hi-eff'][0]:.0f}–{100 * f['alt_eta']['alt-bus-hi-eff'][1]:.0f} % (hi-eff); lowest at high speed and small current (friction, windage, iron).

| id | name | pulley | belt η | c_fw1 / c_fw2 [W] | c_fe [W] | R [Ω] | U_rect [V] | P_exc [W] |
|---|---|---|---|---|---|---|---|---|
{alt_rows}

## whr/orc1 — ORC on an oil-burner bench (seed §4.2.4)

| file | columns [unit] | content |
|---|---|---|
| `burner_bench.csv` | `exhaust_volume_flow_m3_per_s` [m³/s], `exhaust_temperature_c` [°C], `lambda` [-], `electrical_power_kw` [kW] | {len(wh.flows) * len(wh.temperatures_c)} points: {flows} × {', '.join(f'{t:.0f}' for t in wh.temperatures_c)} °C |
| `whr.yaml` | `name`, `sink_temperature_c` [°C], `engine`, `synthetic` | sink {wh.sink_temperature_c:g} °C (engine coolant), engine `e325` (its `exhaust_map.csv` gives the burner/engine enthalpy ratio, seed Fig. 14) |

`P_el = η_el(T)·ε·ΔH`: ΔH = exhaust enthalpy flow between exhaust and sink temperature (seed Eq. 1), with the
molar flow `ṅ = p·V/(R·T_exh)` (volume flow at exhaust temperature and 101.325 kPa), the composition of lean
combustion of CH_y in dry air (CO₂, H₂O, O₂, N₂ from λ; N₂/O₂ = 79/21) and **linear-c_p species enthalpies**
through the JANAF/NIST c_p values at 300 K and 800 K ({', '.join(f'{k} {v[0]:g}/{v[1]:g}' for k, v in CP_TABLE_J_PER_MOL_K.items())} J/(mol·K))
— a deliberately simpler model than the NIST Shomate enthalpies of the lab stage, so the lab stage
recomputes the enthalpy independently. Heat-exchanger effectiveness ε = {wh.heat_exchanger_effectiveness:g} (seed §4.2.4);
electrical efficiency rising with temperature in proportion to the Carnot efficiency against the sink,
from {100 * wh.eta_min:g} % at {wh.t_min_c:.0f} °C to {100 * wh.eta_max:g} % at {wh.t_max_c:.0f} °C (seed §4.2.4 footnote 12, and ~10 % at engine full load
giving ~20 kW_el).

## whr/teg1 — thermoelectric generator on an oil-burner bench (seed §4.2.3, §4.2.4)

| file | columns [unit] | content |
|---|---|---|
| `burner_bench.csv` | as `whr/orc1` | the same {len(wh.flows) * len(wh.temperatures_c)} burner set points |
| `whr.yaml` | `name`, `sink_temperature_c` [°C], `engine`, `synthetic` | sink {tg.sink_temperature_c:g} °C (coolant at the cold side of the modules), engine `e325` |

`P_el = η_TEG(T)·ε·ΔH` with the same ΔH as `orc1`, heat-exchanger effectiveness ε = {tg.heat_exchanger_effectiveness:g} (a compact
exhaust heat exchanger), hot-side temperature `T_hot = T_sink + ε·(T_exh − T_sink)` and the maximum conversion
efficiency of a thermoelectric generator of mean figure of merit ZT = {tg.zt:g} (Ioffe):
`η_TEG = (1 − T_c/T_h)·(√(1+ZT) − 1)/(√(1+ZT) + T_c/T_h)`, {100 * teg_lo:.1f} % at {wh.temperatures_c[0]:.0f} °C to {100 * teg_hi:.1f} % at
{wh.temperatures_c[-1]:.0f} °C of the absorbed heat — a fraction of the ORC's power, as the seed expects of TEGs (§4.2.3).

## cycles — VECTO driving cycles (.vdri)

The four mission cycles are the declaration mission cycles of current VECTO (3.2 and later; Regulation (EU)
2017/2400 as amended), copied byte for byte from the package data `pipeline/data/cycles/` (its `MANIFEST.md`
lists their SHA-256). Source: {CYCLE_SOURCE}. Licence: EUPL-1.2 (European Union Public Licence v. 1.2),
© European Union — VECTO's licence and this project's.

Distance-based target-speed cycles, header `<s>,<v>,<grad>,<stop>`: `s` distance [m] (increasing), `v` target
speed [km/h], `grad` road gradient [%] (constant up to the next row), `stop` stop time [s] (a row with `v = 0`
and `stop > 0` is a stop; the next row gives the speed to drive off to — VECTO user manual `VDRI.md`). The
files are UTF-8 with a byte-order mark, as VECTO ships them; `urban-delivery.vdri` starts at `s` = 1 m.
`urban-bus.vdri` is VECTO's heavy-bus `Urban.vdri` (the urban mission of city buses; its stop times include
the passenger stops).

| file | VECTO cycle | length | rows | stops (inside) | stop time [s] | v_max [km/h] | grad min / max [%] | altitude range [m] | altitude end − start [m] |
|---|---|---|---|---|---|---|---|---|---|
{cyc}

`cycles/other/` holds examples of the two other kinds for the readers; they are not missions (the workflow
takes missions from `cycles/*.vdri` only): `time-based-example.vdri` — header `<t>,<v>,<grad>` (t [s], v [km/h],
grad [%]; 150 s drive-off, cruise at 50 km/h over a 1.5 % hill, braking) — and `engine-only-example.vdri` —
header `<t>,<n>,<Me>` (t [s], engine speed [rpm], engine torque [N·m]; 120 s inside the e325 envelope incl. a
98 %-of-full-load phase and a motored phase on the motoring curve).

## vehicles/tractor-4x2.yaml — Class-5-like 4x2 tractor with semitrailer

Schema `schemas/vehicle.schema.yaml`. Curb mass {veh['curb_mass_kg']:.0f} kg, semitrailer {veh['body_trailer_mass_kg']:.0f} kg
(VECTO's generic Class 5 tractor and its standard semitrailer ST1); loadings: empty 0 kg, reference 19300 kg,
full {veh['loadings']['full']:.0f} kg (= 40 000 kg gross combination mass − curb − trailer; max_total_mass_kg 40 000);
CdA {veh['cda_m2']} m² with VECTO's speed-dependent cross-wind correction; dynamic wheel radius {veh['dynamic_wheel_radius_m']} m;
engine `e325`, gearbox `amt12`, alternator `alt-std`; secondary retarder (ratio 1, synthetic off-state drag
`T = 5 + 3·10⁻⁶·n²` N·m); auxiliaries: fan, steering pump, air compressor and HVAC lumped as a constant
4.5 kW at the crankshaft, plus an electrical demand of 1.2 kW supplied by the alternator (seed §4.3.4.1:
~1.1 kW_mech for long haul).

| axle | tyre | twin | RRC_ISO [-] | FzISO [N] | load share | wheel inertia (all wheels) [kg·m²] |
|---|---|---|---|---|---|---|
{axles}

FzISO = 85 % of the tyre's maximum load by load index × g (ISO 28580 test load); wheel inertias estimated
as 11.6 kg·m² per 315/70 R22.5 wheel and 14.7 kg·m² per 385/65 R22.5 wheel (tyre as a thick ring plus steel rim).
Shift parameters: AMT, traction interruption 1 s, torque reserve 20 %, skip gears and early upshift on, 10 s
shift delays, start at 2 m/s with 0.6 m/s². Driver: acceleration limits like VECTO's `Truck.vacc` (1.0 m/s² up to
25 km/h, 0.64 at 50, 0.5 from 60; deceleration −1.0 / −0.5 m/s²), look-ahead coasting on (preview 10·v, DF 2.5 −
1.5·…, min 50 km/h), overspeed mode (min 50 km/h, +5 km/h), stop/start off. Missions:
long-haul (cycle `long-haul`, loadings reference and full), regional-delivery (`regional-delivery`, empty and
reference), urban-delivery (`urban-delivery`, reference); time step 0.5 s.

## vehicles/tractor-4x2-decl.yaml — the same tractor in declaration mode

Schema `schemas/vehicle-declaration.schema.yaml` (`mode: declaration`, tables `current`). Only declared data:
category tractor, axle configuration 4x2, technically permissible maximum laden mass 18 000 kg, sleeper cab,
the tractor's curb mass, CdxA, wheel radius, its two axles' tyres, engine `e325`, gearbox `amt12`, retarder,
auxiliary technologies (fan: crankshaft mounted, electronically controlled visco clutch; steering pump: fixed
displacement; electric system: standard technology; pneumatic system: medium supply 1-stage + ESS + AMS; HVAC
default), no ADAS, diesel. The method fixes the rest (`docs/declaration-mode.md`): group 5, the missions long
haul and regional delivery and their EMS variants on VECTO's cycles, low and reference payloads, the standard
semitrailer ST1 (and T2 and dolly for EMS), the cross-wind correction, the auxiliary powers per mission, the
declaration driver; weighting sub-group 5-LH (sleeper cab, 325 kW). Its record
`results/declarations/tractor-4x2-decl.json` carries the regulation-weighted CO₂.

## vehicles/citybus-12m.yaml — 12 m low-floor 4x2 city bus

Schema `schemas/vehicle.schema.yaml`, category `citybus`. Curb mass {bus['curb_mass_kg']:.0f} kg, technically permissible maximum
mass {bus['max_total_mass_kg']:.0f} kg (a two-axle 12 m city bus, VECTO's heavy-bus groups 31/32); loadings as passengers of 68 kg
(the passenger mass of VECTO's heavy-bus method): low 18 passengers ({bus['loadings']['low']:.0f} kg), reference 55
({bus['loadings']['reference']:.0f} kg), full 95 ({bus['loadings']['full']:.0f} kg, within the maximum mass); CdA {bus['cda_m2']} m² (drag coefficient ~0.6 ×
frontal area ~7.8 m²) with VECTO's speed-dependent cross-wind correction; dynamic wheel radius {bus['dynamic_wheel_radius_m']} m
(275/70 R22.5); RRC_ISO 0.0060 front, 0.0070 rear (city-bus tyres); axles:

| axle | tyre | twin | RRC_ISO [-] | FzISO [N] | load share | wheel inertia (all wheels) [kg·m²] |
|---|---|---|---|---|---|---|
{bus_axles}

Powertrain: the example's engine `e325` and the bus's 6-speed gearbox `amt6-bus` with its axle ratio
{bus['axle_ratio']:g} (vehicle `axle_ratio`), no retarder. **Gaps:** the example has no bus-specific engine (city buses
carry ~220–250 kW engines), so the bus reuses the tractor's synthetic 325 kW engine; and no torque-converter
automatic transmission model, so the bus's six ratios are simulated as an AMT with a clutch launch and a
1 s traction interruption per shift (see `gearboxes/amt6-bus` above); its fuel figures are for this
powertrain, not for a typical bus. Auxiliaries: fan, steering pump and air compressor (doors, kneeling, brakes) lumped as a constant
5.5 kW at the crankshaft.

Electrical system (`components`, seed §4.3.4), sized like a 12 m city bus's:

- **Alternators**: {BUS_ALTERNATOR_COUNT} × `alt-bus-std` (28 V / 150 A, V-belt; `alternator: alt-bus-std` with
  `components[0].alternator.count: {BUS_ALTERNATOR_COUNT}`: identical machines on one belt drive sharing the output, capacity and
  losses {BUS_ALTERNATOR_COUNT} × one machine's at 1/{BUS_ALTERNATOR_COUNT} of the output). Capacity of the set (highest ISO 8854 point, 90 % of
  the maximum current, × {BUS_ALTERNATOR_COUNT}): {', '.join(f'{c:.1f} kW at {n:.0f} rpm' for n, c in bus_cap)} alternator speed (engine speed × 3.0;
  idle 600 rpm = 1800 rpm). Conventional voltage-regulated strategy.
- **Demand** {bus_demand:.0f} W mean ({bus_demand / 28.0:.0f} A at 28 V; {bus_demand_led:.0f} W with LED lighting):
  {BUS_CONSTANT_ELECTRICAL_W:.0f} W constant (`constant_power_w`: engine, gearbox, brake and body control units, sensors and actuators, cockpit
  instruments: the seed's "basic power demand of the vehicle"), lighting {bus_light:.0f} W (LED {bus_light_led:.0f} W) and the other
  consumers {bus_rest:.0f} W (HVAC blowers and fans, heating pump, wiper, doors, ticketing, passenger information,
  on-board computer, video). On a summer evening (air conditioning at full power, low beam, saloon lighting) or
  a winter evening (heating blowers and pump, wiper) the bus needs some 4.1–4.3 kW; three machines deliver
  6.8 kW at idle, two would deliver 4.5 kW, leaving no margin to recharge the battery at the stops.
- **Battery**: 24 V lead-acid pair of {bus_batt['capacity_ah']:g} A·h (SOC window {bus_batt['soc_min']:g}–{bus_batt['soc_max']:g}, start {bus_batt['soc_initial']:g},
  {bus_batt['open_circuit_voltage_v']:g} V, {1e3 * bus_batt['internal_resistance_ohm']:g} mΩ, ±{bus_batt['max_charge_power_w'] / 1e3:g} kW), charge balance by fuel correction. The smart-alternator variant
  (`config/config.yaml`) replaces it by the buffer battery its strategy needs.

Lighting (`P = quantity × power × usage`; front and side lamps are the rows of seed Table 1 with its quantities,
usage factors and powers, except eight side marker lamps on a 12 m bus instead of two; rear lamps, saloon and
destination displays are the bus's own; the LED variant replaces the powers):

| consumer | quantity | bulb / halogen [W] | LED [W] | usage | P_effect bulb / LED [W] |
|---|---|---|---|---|---|
{bus_cons}

Other consumers (not in seed Table 1; typical equipment and powers of a 12 m city bus, usage as the mean over
the year and the service day):

| consumer | quantity | power [W] | usage | P_effect [W] |
|---|---|---|---|---|
{bus_other}

Driver: VECTO's bus acceleration limits (the category default of `pipeline.models.driver`) from 7 km/h on,
but 1.1 m/s² from standstill instead of the table's 0.2 m/s²: with 0.2 m/s² the loop does not get the bus
away from the first stop of `Urban.vdri`, which lies on a −7 % gradient, and the simulation stops with
"makes no progress" (a known limitation of the launch logic, not a property of the bus;
`tests/sim/test_no_progress.py`); look-ahead coasting on, stop/start off. Mission
`urban-bus` on cycle `urban-bus` (VECTO `Urban.vdri`) with mission profile `citybus` (WHTC weighting of VECTO's
urban bus mission: 100 % urban), loadings low and reference; time step 0.5 s.

**Technology variants** (declared in `config/config.yaml`, derived by the pipeline): high-efficiency
alternator `alt-hi-eff` with toothed belt; down-speeding gearbox `amt12-dd` (axle 2.53); low rolling
resistance tyres (RRC overrides only, no extra files); a mechanical ORC (`whr/orc1` on the crankshaft) on the
tractor; LED lighting, the efficient alternators (three `alt-bus-hi-eff` with toothed belt), a smart alternator
with a buffer battery, an ORC with generator and a TEG (`whr/teg1`) on the city bus.

## fleets/tractor-4x2-options.yaml — technology options of the tractor

Schema `schemas/fleet.schema.yaml`. Base vehicle `tractor-4x2` crossed with four options of two choices each
(2 × 2 × 2 × 2 = 16 vehicles, ids `tractor-4x2-<tyres>-<axle>-<alternator>-<adas>`): tyres `standard` or
`low-rrc` (RRC −15 % on every axle: {", ".join(f"{r}" for r in LOW_RRC_ISO)}), axle `std-ratio` (gearbox's
2.64) or `downspeed` ({DOWNSPEED_AXLE_RATIO}), alternator `alt-std` or `alt-hi-eff`, ADAS `none` (look-ahead
coasting and overspeed off) or `predictive` (look-ahead coasting on, eco-roll). The workflow simulates the
fleet in batches and writes the results as one Parquet dataset with a fleet report (`docs/fleets.md`).

## Plausibility checks

`tests/test_example_data.py` checks, from the files: BSFC minimum within 185–215 g/kWh; maximum power of
`full_load.csv` within 1 % of 325 kW; the fuel map's convex hull covers the full-load and motoring curves;
alternator efficiency `U·I/(T·ω)` in (0, 1) at every ISO point and hi-eff better than std; WHTC trace 1 Hz,
0…1800 s, inside the envelope and with motored phases; WHTC factors of measured vs. map-interpolated fuel within
the seed's range; gearbox losses consistent with the stated efficiencies; burner-bench efficiency within
1–10 %; the mission cycles identical to VECTO's and of the stated lengths; every YAML valid against its schema and marked synthetic;
regenerating into a temporary folder gives byte-identical files; the whole set stays below 2 MB.
"""


# ==============================================================================================
# CLI
# ==============================================================================================


def main(argv: list[str]) -> int:
    """``python -m pipeline make-example [--out DIR] [--check]``."""
    from .cli import description

    parser = argparse.ArgumentParser(prog="python -m pipeline make-example", description=description("make-example"))
    parser.add_argument("--out", default="inputs", metavar="DIR", help="target folder (default: %(default)s)")
    parser.add_argument("--check", action="store_true",
                        help="do not write; exit 1 if any generated file is missing or differs in --out")
    args = parser.parse_args(argv[1:])
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError([Violation(file=str(out), rule="--out must be a folder (or not exist yet)",
                                    value="an existing file")])
    files = build_example()
    if args.check:
        bad = [rel for rel, data in sorted(files.items())
               if not (out / rel).is_file() or (out / rel).read_bytes() != data]
        for rel in bad:
            print(f"differs or missing: {out / rel}", file=sys.stderr)
        print(f"{len(files) - len(bad)} of {len(files)} example files up to date in {out}")
        return 1 if bad else 0
    wr = _Writer()
    wr.files = files
    written = wr.write(out)
    total = sum(len(d) for d in files.values())
    print(f"wrote {len(written)} files ({total / 1024:.0f} KiB) of the example data set to {out}")
    return 0
