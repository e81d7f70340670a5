"""Waste-heat recovery in the mission: declaration, tables for the step loop, traces (seed §4.2, §4.2.4).

The per-step physics lives in :mod:`pipeline.sim.whr_step` (compiled with the loop).  This module prepares
what it reads, once per vehicle and outside the loop:

* :class:`WhrDeclaration` – the ``whr`` block of ``vehicles/<id>.yaml`` with its documented defaults
  (:func:`whr_declaration`), and the checks the schema cannot express (:func:`declaration_violations`);
* :func:`build_whr_tables` – the exhaust grid over engine speed × torque from the engine's stationary
  exhaust map, the bench grid of efficiency and power from ``whr_map.parquet``, and the species-enthalpy
  tables of Eq. 1, as the tuple :class:`WhrTables` (the step functions take it packed in one flat array,
  :meth:`WhrTables.packed`);
* :func:`steady_power_table` – the unit's power at steady state over engine speed × torque (inlet
  temperature = the map's exhaust temperature), e.g. for reports;
* :func:`run_whr_trace` – the unit over a given operating-point trace (``time``/``dt``, engine speed,
  torque, engine on), through the same compiled step function the mission loop calls, with the modal
  columns and the energy (:func:`whr_energy_kwh`).

Exhaust-line lag, default time constants.  Seed §4.2.4 describes two limit cases of the exhaust tract's heat
storage (its Fig. 12): after long idling the tract is at about 150 °C and, under full load, heats up at
about +0.5 K/s; after a long full-load uphill it is at about 500 °C and, with the engine idling, cools at
about −0.3 K/s.  Both cases span the same 350 K between the idle and the full-load exhaust temperature (150 °C
and 500 °C, the bench range of the seed's Fig. 14, "cf. the temperature range in Figure 5").  A first-order
element starting a step of ΔT = 350 K changes at ΔT/τ, so τ_heat = 350 K / 0.5 K/s = 700 s and
τ_cool = 350 K / 0.3 K/s ≈ 1170 s (:data:`DEFAULT_HEATING_TIME_CONSTANT_S`,
:data:`DEFAULT_COOLING_TIME_CONSTANT_S`).  They are the defaults of the declaration; a measured or simulated
exhaust line (e.g. PHEM's, seed footnote 14) should declare its own.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, NamedTuple

import numpy as np
import pandas as pd

from ..errors import Violation
from . import whr as W
from .thermo import MOLAR_MASS_KG_PER_MOL, P_ATM_PA, celsius_to_kelvin, shomate_enthalpy

#: WHR kinds of the declaration and their code in the tables (seed §4.2.1–4.2.3).
KINDS = {"orc": 0, "teg": 1, "turbo-compound": 2}
#: Where each kind delivers its power unless declared otherwise: ORC with generator and TEG feed the
#: electrical system (seed §4.2.2, §4.2.3), a turbo-compound turbine the crankshaft (seed §4.2.1).
DEFAULT_DELIVERY = {"orc": "electrical", "teg": "electrical", "turbo-compound": "mechanical"}
DELIVERIES = {"electrical": 0, "mechanical": 1}
#: Kinds that can only deliver electrical power (a thermoelectric generator has no shaft).
ELECTRICAL_ONLY = ("teg",)

#: Exhaust-line time constant while heating up: 350 K / 0.5 K/s (seed §4.2.4 limit case 1, module docs). [s]
DEFAULT_HEATING_TIME_CONSTANT_S = 700.0
#: Exhaust-line time constant while cooling down: 350 K / 0.3 K/s (seed §4.2.4 limit case 2). [s]
DEFAULT_COOLING_TIME_CONSTANT_S = 1170.0

#: Temperature grid of the HA/HB enthalpy tables of the step loop: 298.15 K .. 2000 K in 1 K steps (the
#: linear interpolation error is below 1e-7 of the enthalpy difference; ``tests/models/test_whr_mission.py``).
H_GRID_T_MIN_K = 298.15
H_GRID_T_MAX_K = 2000.15
H_GRID_STEP_K = 1.0

#: Largest number of nodes per axis of the precomputed grids (beyond: a uniform axis of this many nodes).
MAX_AXIS_NODES = 400


# --------------------------------------------------------------------------------------------- declaration
@dataclass(frozen=True)
class WhrDeclaration:
    """The WHR unit of a vehicle as declared in ``vehicles/<id>.yaml`` (``whr:``), defaults filled.

    Attributes
    ----------
    unit : str
        Id of the unit folder ``inputs/whr/<unit>/`` (burner-bench map, ``whr.yaml``).
    kind : {"orc", "teg", "turbo-compound"}
    delivery : {"electrical", "mechanical"}
        Electrical system (ORC with generator, TEG, electric turbo-compound) or crankshaft (mechanical
        turbo-compound or an ORC expander coupled to the engine).
    delivery_efficiency : float
        Delivered power / map power (e.g. a coupling gear, or generator efficiency removed and gear added
        when a bench measured electrical power of a unit installed mechanically); default 1. [-]
    enthalpy_correction : bool
        Apply the burner-to-engine enthalpy correction of seed Fig. 14 / footnote 16 (default True).
    heating_time_constant_s, cooling_time_constant_s : float
        First-order time constants of the exhaust line (module docs for the defaults); 0 = no lag. [s]
    initial_temperature_c : float or None
        Inlet temperature at the start of a mission; None = steady state of the first operating point. [°C]
    """

    unit: str
    kind: str = "orc"
    delivery: str = "electrical"
    delivery_efficiency: float = 1.0
    enthalpy_correction: bool = True
    heating_time_constant_s: float = DEFAULT_HEATING_TIME_CONSTANT_S
    cooling_time_constant_s: float = DEFAULT_COOLING_TIME_CONSTANT_S
    initial_temperature_c: float | None = None

    @classmethod
    def from_value(cls, value: Any) -> "WhrDeclaration | None":
        """From the (schema-valid) ``whr`` value of a vehicle: an id string (= all defaults) or a mapping."""
        if value is None:
            return None
        if isinstance(value, str):
            return cls(unit=value)
        kind = str(value.get("kind", "orc"))
        line = value.get("exhaust_line") or {}
        t0 = line.get("initial_temperature_c")
        return cls(
            unit=str(value["unit"]), kind=kind, delivery=str(value.get("delivery", DEFAULT_DELIVERY[kind])),
            delivery_efficiency=float(value.get("delivery_efficiency", 1.0)),
            enthalpy_correction=bool(value.get("enthalpy_correction", True)),
            heating_time_constant_s=float(line.get("heating_time_constant_s", DEFAULT_HEATING_TIME_CONSTANT_S)),
            cooling_time_constant_s=float(line.get("cooling_time_constant_s", DEFAULT_COOLING_TIME_CONSTANT_S)),
            initial_temperature_c=None if t0 is None else float(t0),
        )

    def as_record(self) -> dict:
        """Plain dict for summaries and provenance."""
        return {"unit": self.unit, "kind": self.kind, "delivery": self.delivery,
                "delivery_efficiency": self.delivery_efficiency, "enthalpy_correction": self.enthalpy_correction,
                "heating_time_constant_s": self.heating_time_constant_s,
                "cooling_time_constant_s": self.cooling_time_constant_s,
                "initial_temperature_c": self.initial_temperature_c}


def whr_declaration(vehicle: Mapping) -> WhrDeclaration | None:
    """The vehicle's declared WHR unit with defaults, or None when it declares none."""
    return WhrDeclaration.from_value(vehicle.get("whr"))


def whr_unit_id(value: Any) -> Any:
    """The unit id of a vehicle's ``whr`` value (the string itself, or the mapping's ``unit``); None if absent."""
    if isinstance(value, Mapping):
        return value.get("unit")
    return value


def declaration_violations(value: Any, path: str, line_of=None, vehicle: Mapping | None = None) -> list[Violation]:
    """Rules of the ``whr`` block the JSON Schema does not express (all at once).

    * a thermoelectric generator delivers electrical power only (it has no shaft, seed §4.2.3);
    * a unit delivering electrical power feeds the vehicle's electrical system, so the vehicle (``vehicle``,
      when given) declares an ``electrical-system`` component (``components:``) whose alternator it relieves
      and whose battery it charges (seed §4.2.2, §4.3.4).

    Ranges and types are the schema's (``schemas/vehicle.schema.yaml``, ``whr``); whether the unit folder and
    the engine's exhaust map exist is checked with the study (:func:`pipeline.workflow.check_vehicle_refs`).
    ``line_of(parts)`` may give the YAML line of a key path for the message.
    """
    out: list[Violation] = []
    if isinstance(value, str):
        value = {"unit": value, "kind": "orc"}   # the id alone (schema)
    if not isinstance(value, Mapping):
        return out
    kind, delivery = value.get("kind"), value.get("delivery")
    if kind in ELECTRICAL_ONLY and delivery == "mechanical":
        line = line_of(["whr", "delivery"]) if line_of else None
        out.append(Violation(
            file=str(path), rule="a thermoelectric generator (kind teg) delivers into the electrical system "
                                 "(delivery electrical; it has no shaft, seed §4.2.3)",
            column="whr.delivery", value=f"kind {kind}, delivery {delivery}" + (f" (line {line})" if line else "")))
    effective = delivery or DEFAULT_DELIVERY.get(kind)
    if vehicle is not None and effective == "electrical":
        comps = vehicle.get("components") or []
        if not any(isinstance(c, Mapping) and c.get("type") == "electrical-system" for c in comps):
            line = line_of(["whr"]) if line_of else None
            out.append(Violation(
                file=str(path), rule="a WHR unit delivering electrical power feeds an electrical-system component "
                                     "(components: - type: electrical-system), whose alternator it relieves",
                column="whr.delivery", value=f"kind {kind}, delivery {effective}, no electrical-system component"
                                             + (f" (line {line})" if line else "")))
    return out


# ------------------------------------------------------------------------------------------------- tables
class WhrTables(NamedTuple):
    """What :mod:`pipeline.sim.whr_step` reads (the members in the order of its ``W_*`` indices)."""

    par: np.ndarray
    ex_w: np.ndarray
    ex_t: np.ndarray
    ex_q: np.ndarray
    bn_v: np.ndarray
    bn_t: np.ndarray
    bn_q: np.ndarray
    h: np.ndarray

    def packed(self) -> np.ndarray:
        """The tables in one flat array, as the step functions take them (:func:`pipeline.sim.whr_step.pack_whr`)."""
        from ..sim.whr_step import pack_whr

        return pack_whr(self)


def combustion_coefficients(h_to_c: float = W.DIESEL_H_TO_C, o_to_c: float = W.DIESEL_O_TO_C,
                            air: Mapping | None = None) -> tuple[dict, dict]:
    """``(a, b)``: moles of each exhaust species per mole of fuel carbon, n_j(λ) = a_j + b_j·λ (seed §4.2).

    From the complete lean combustion of :func:`pipeline.models.whr.combustion_products`: CO₂ = 1 + λ·a_st·x_CO₂/x_O₂,
    H₂O = y/2, O₂ = (λ − 1)·a_st, N₂ = λ·a_st·x_N₂/x_O₂, Ar = λ·a_st·x_Ar/x_O₂ with a_st = 1 + y/4 − z/2.
    """
    air = W.DRY_AIR if air is None else air
    a_st = W.stoichiometric_oxygen(h_to_c, o_to_c)
    per_lambda = a_st / air["O2"]
    a = {"CO2": 1.0, "H2O": h_to_c / 2.0, "O2": -a_st, "N2": 0.0, "Ar": 0.0}
    b = {"CO2": per_lambda * air.get("CO2", 0.0), "H2O": 0.0, "O2": a_st, "N2": per_lambda * air.get("N2", 0.0),
         "Ar": per_lambda * air.get("Ar", 0.0)}
    return a, b


def enthalpy_tables(h_to_c: float = W.DIESEL_H_TO_C, o_to_c: float = W.DIESEL_O_TO_C,
                    t_min_k: float = H_GRID_T_MIN_K, t_max_k: float = H_GRID_T_MAX_K,
                    step_k: float = H_GRID_STEP_K) -> tuple[np.ndarray, np.ndarray]:
    """``(temperatures_k, table)``: HA(T) and HB(T) = Σ_j a_j·h_j(T), Σ_j b_j·h_j(T) [kJ per mol of fuel carbon].

    h_j = H°_j(T) − H°_j(298.15 K), NIST Shomate equations (:func:`pipeline.models.thermo.shomate_enthalpy`);
    a_j, b_j of :func:`combustion_coefficients`.  The exhaust enthalpy per mole of carbon at λ is HA + λ·HB.
    """
    temps = np.arange(t_min_k, t_max_k + 0.5 * step_k, step_k)
    a, b = combustion_coefficients(h_to_c, o_to_c)
    h = {s: shomate_enthalpy(s, temps) for s in W.EXHAUST_SPECIES}
    ha = sum(a[s] * h[s] for s in W.EXHAUST_SPECIES)
    hb = sum(b[s] * h[s] for s in W.EXHAUST_SPECIES)
    return temps, np.vstack([ha, hb])


def _axis(values) -> np.ndarray:
    u = np.unique(np.asarray(values, float))
    if u.size > MAX_AXIS_NODES:
        u = np.linspace(u[0], u[-1], MAX_AXIS_NODES)
    return u


def _grid(x, y, z, ax_x, ax_y, names) -> np.ndarray:
    """Delaunay-linear values of scattered (x, y, z) at the nodes of ax_x × ax_y, clamped outside the hull."""
    from .fuel_map import TriangulatedMap

    m = TriangulatedMap(x, y, z, extrapolation="clamp", names=names)
    gx, gy = np.meshgrid(ax_x, ax_y, indexing="ij")
    return np.asarray(m(gx.ravel(), gy.ravel()), float).reshape(gx.shape)


def build_whr_tables(exhaust_map: pd.DataFrame, whr_map: pd.DataFrame, declaration: WhrDeclaration,
                     sink_temperature_c: float = W.DEFAULT_SINK_TEMPERATURE_C, h_to_c: float = W.DIESEL_H_TO_C,
                     o_to_c: float = W.DIESEL_O_TO_C, pressure_pa: float = P_ATM_PA) -> WhrTables:
    """The tables of :mod:`pipeline.sim.whr_step` for one vehicle.

    Parameters
    ----------
    exhaust_map : pandas.DataFrame
        The engine's stationary exhaust map (``exhaust_map.csv`` / its ingested artifact): ``engine_speed_rpm,
        torque_nm, exhaust_volume_flow_m3_per_s`` (at exhaust temperature and ``pressure_pa``),
        ``exhaust_temperature_c, lambda``.
    whr_map : pandas.DataFrame
        ``whr_map.parquet`` of the unit (``fit-whr-map``): ``exhaust_volume_flow_m3_per_s,
        exhaust_temperature_c, electrical_power_kw, whr_efficiency``.
    declaration : WhrDeclaration
    sink_temperature_c : float
        Heat-sink temperature the bench efficiency refers to (``whr_map.parquet``'s, seed §4.2.4). [°C]
    h_to_c, o_to_c : float
        Fuel CH_y O_z of the engine (the bench's, ``fit-whr-map --fuel-h-to-c``). [mol/mol]
    pressure_pa : float
        Pressure of the volume flows (1 atm, as the lab stage). [Pa]

    Notes
    -----
    Exhaust grid: nodes at every distinct engine speed × every distinct torque of the map (at most
    :data:`MAX_AXIS_NODES` per axis), values Delaunay-linear on the map points in normalised coordinates
    (the lab stage's interpolation, :class:`pipeline.models.fuel_map.TriangulatedMap`), clamped outside
    their hull (motoring torques take the zero-torque exhaust, points above the full load the full-load
    one); in the loop bilinear between nodes, so the value at every measured point is the measured one.
    Bench grid: nodes at every distinct volume flow × temperature of the bench points, the same
    interpolation of ``whr_efficiency`` and ``electrical_power_kw``; in the loop bilinear, clamped at the
    edges (the bench's range, seed Fig. 14: 0.05–0.8 m³/s, 150–500 °C).
    """
    ex = exhaust_map
    n = ex["engine_speed_rpm"].to_numpy(float)
    tq = ex["torque_nm"].to_numpy(float)
    ax_n, ax_t = _axis(n), _axis(tq)
    names = ("engine_speed_rpm", "torque_nm", "exhaust")
    ex_q = np.stack([
        _grid(n, tq, ex["exhaust_volume_flow_m3_per_s"].to_numpy(float), ax_n, ax_t, names),
        celsius_to_kelvin(_grid(n, tq, ex["exhaust_temperature_c"].to_numpy(float), ax_n, ax_t, names)),
        _grid(n, tq, ex["lambda"].to_numpy(float), ax_n, ax_t, names),
    ])
    if np.any(ex_q[2] < 1.0):
        raise ValueError("exhaust map: lambda >= 1 (complete lean combustion) at every grid node")
    v = whr_map["exhaust_volume_flow_m3_per_s"].to_numpy(float)
    tc = whr_map["exhaust_temperature_c"].to_numpy(float)
    ax_v, ax_tc = _axis(v), _axis(tc)
    bnames = ("exhaust_volume_flow_m3_per_s", "exhaust_temperature_c", "whr")
    bn_q = np.stack([
        _grid(v, tc, whr_map["whr_efficiency"].to_numpy(float), ax_v, ax_tc, bnames),
        _grid(v, tc, whr_map["electrical_power_kw"].to_numpy(float) * 1000.0, ax_v, ax_tc, bnames),
    ])
    temps, h = enthalpy_tables(h_to_c, o_to_c)
    a, b = combustion_coefficients(h_to_c, o_to_c)
    t_sink = float(celsius_to_kelvin(sink_temperature_c))
    from ..sim import whr_step as S

    par = np.zeros(S.N_WP)
    par[S.WP_TAU_HEAT] = declaration.heating_time_constant_s
    par[S.WP_TAU_COOL] = declaration.cooling_time_constant_s
    par[S.WP_T_SINK] = t_sink
    par[S.WP_DELIVERY] = DELIVERIES[declaration.delivery]
    par[S.WP_EFF] = declaration.delivery_efficiency
    par[S.WP_CORR] = 1.0 if declaration.enthalpy_correction else 0.0
    par[S.WP_N0] = sum(a.values())
    par[S.WP_N1] = sum(b.values())
    par[S.WP_H_T0] = temps[0]
    par[S.WP_H_DT] = temps[1] - temps[0]
    ha_s, hb_s = (float(np.interp(t_sink, temps, h[k])) for k in (0, 1))
    par[S.WP_HA_SINK] = ha_s
    par[S.WP_HB_SINK] = hb_s
    par[S.WP_P] = pressure_pa
    par[S.WP_T_INIT] = (-1.0 if declaration.initial_temperature_c is None
                        else float(celsius_to_kelvin(declaration.initial_temperature_c)))
    par[S.WP_KIND] = KINDS[declaration.kind]
    c = np.ascontiguousarray
    return WhrTables(c(par), c(ax_n * np.pi / 30.0), c(ax_t), c(ex_q), c(ax_v), c(celsius_to_kelvin(ax_tc)),
                     c(bn_q), c(h))


def null_whr_tables() -> WhrTables:
    """Tables of "no WHR unit": zero exhaust flow everywhere, so every step gives 0 W (same types as
    :func:`build_whr_tables`, for a loop compiled with one signature whether or not a vehicle has a unit)."""
    from ..sim import whr_step as S

    par = np.zeros(S.N_WP)
    par[S.WP_T_SINK] = celsius_to_kelvin(W.DEFAULT_SINK_TEMPERATURE_C)
    par[S.WP_P] = P_ATM_PA
    par[S.WP_N0], par[S.WP_N1] = 1.0, 1.0
    par[S.WP_H_T0], par[S.WP_H_DT] = H_GRID_T_MIN_K, 1.0
    par[S.WP_T_INIT] = float(celsius_to_kelvin(W.DEFAULT_SINK_TEMPERATURE_C))
    ax = np.array([0.0, 1.0])
    return WhrTables(par, ax.copy(), ax.copy(), np.zeros((3, 2, 2)), ax.copy(), ax.copy(), np.zeros((2, 2, 2)),
                     np.zeros((2, 2)))


def load_whr_tables(exhaust_map_path, whr_map_path, declaration: WhrDeclaration) -> WhrTables:
    """:func:`build_whr_tables` from the artifacts (sink temperature and fuel H/C from ``whr_map.parquet``)."""
    from ..provenance import read_artifact

    ex, _ = read_artifact(exhaust_map_path)
    wm, meta = read_artifact(whr_map_path)
    params = (meta.get("provenance") or {}).get("params") or {}
    sink = (meta.get("thermo") or {}).get("sink_temperature_c", params.get("sink_temperature_c",
                                                                           W.DEFAULT_SINK_TEMPERATURE_C))
    h_to_c = params.get("fuel_h_to_c", W.DIESEL_H_TO_C)
    return build_whr_tables(ex, wm, declaration, float(sink), float(h_to_c),
                            pressure_pa=float(params.get("pressure_pa", P_ATM_PA)))


# -------------------------------------------------------------------------------------------- evaluation
def steady_power_table(tables: WhrTables, speeds_rpm, torques_nm) -> np.ndarray:
    """Delivered power at steady state (inlet temperature = map exhaust temperature) over speed × torque. [kW]

    Rows: ``speeds_rpm``, columns: ``torques_nm``.  What the unit gives after long operation at a point; in
    the mission the inlet temperature lags (:func:`run_whr_trace`).
    """
    from ..sim import whr_step as S

    n = np.asarray(speeds_rpm, float)
    t = np.asarray(torques_nm, float)
    flat = tables.packed()
    out = np.zeros((n.size, t.size))
    for i, ni in enumerate(n):
        w = ni * np.pi / 30.0
        for j, tj in enumerate(t):
            temp_ss = S.whr_exhaust_state(w, float(tj), flat)[1]
            out[i, j] = S.whr_power_at(w, float(tj), temp_ss, flat) / 1000.0
    return out


def exhaust_molar_mass_kg_per_mol(lambda_, h_to_c: float = W.DIESEL_H_TO_C, o_to_c: float = W.DIESEL_O_TO_C):
    """Molar mass of the exhaust at λ, Σ_j n_j M_j / Σ_j n_j (for ṁ = ṅ·M, seed Eq. 1). [kg/mol]"""
    a, b = combustion_coefficients(h_to_c, o_to_c)
    lam = np.asarray(lambda_, float)
    m = sum((a[s] + b[s] * lam) * MOLAR_MASS_KG_PER_MOL[s] for s in W.EXHAUST_SPECIES)
    nn = sum(a[s] + b[s] * lam for s in W.EXHAUST_SPECIES)
    return m / nn


def run_whr_trace(tables: WhrTables, dt_s, speed_rpm, torque_nm, engine_on=None,
                  h_to_c: float = W.DIESEL_H_TO_C) -> pd.DataFrame:
    """The WHR unit over an operating-point trace, through the loop's compiled step function.

    Parameters
    ----------
    tables : WhrTables
    dt_s, speed_rpm, torque_nm : array_like
        Step lengths [s], engine speed [rpm] and (fuel-map) torque [N·m] per step, in order.
    engine_on : array_like of bool, optional
        Engine running per step (default: always).

    Returns
    -------
    pandas.DataFrame
        Modal columns per step: ``p_whr_kw`` (delivered power, step average), ``whr_inlet_temperature_c``
        (step mean), ``whr_exhaust_temperature_ss_c`` (steady state of the operating point),
        ``exhaust_mass_flow_kg_per_s``, ``whr_inlet_volume_flow_m3_per_s``, ``whr_enthalpy_flow_kw``
        (Eq. 1 at the inlet temperature), ``whr_energy_kwh`` (cumulative).
    """
    from ..sim import whr_step as S

    dt = np.ascontiguousarray(dt_s, dtype=float)
    n = np.ascontiguousarray(speed_rpm, dtype=float)
    w = n * np.pi / 30.0
    t = np.ascontiguousarray(torque_nm, dtype=float)
    on = np.ones_like(dt) if engine_on is None else np.ascontiguousarray(engine_on, dtype=float)
    out = np.zeros((dt.size, 3))
    flat = tables.packed()
    S.whr_trace(dt, w, t, on, flat, out)
    vdot = np.zeros(dt.size)
    temp_ss = np.zeros(dt.size)
    lam = np.zeros(dt.size)
    enth = np.zeros(dt.size)
    for k in range(dt.size):
        vdot[k], temp_ss[k], lam[k] = S.whr_exhaust_state(w[k], t[k], flat)
    ndot = np.where(on > 0.5, tables.par[S.WP_P] * vdot / (S.R_GAS * temp_ss), 0.0)
    for k in range(dt.size):
        enth[k] = S.whr_enthalpy_flow_w(ndot[k], lam[k], out[k, 1], flat)
    p_kw = out[:, 0] / 1000.0
    return pd.DataFrame({
        "p_whr_kw": p_kw,
        "whr_inlet_temperature_c": out[:, 1] - 273.15,
        "whr_exhaust_temperature_ss_c": temp_ss - 273.15,
        "exhaust_mass_flow_kg_per_s": ndot * exhaust_molar_mass_kg_per_mol(lam, h_to_c),
        "whr_inlet_volume_flow_m3_per_s": ndot * S.R_GAS * out[:, 1] / tables.par[S.WP_P],
        "whr_enthalpy_flow_kw": enth / 1000.0,
        "whr_energy_kwh": np.cumsum(p_kw * dt) / 3600.0,
    })


def whr_energy_kwh(power_kw, dt_s) -> float:
    """Energy of the WHR unit over a mission, Σ P_k·Δt_k (step-average powers). [kWh]"""
    return float(np.sum(np.asarray(power_kw, float) * np.asarray(dt_s, float)) / 3600.0)
