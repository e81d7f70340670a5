"""Python side of the loop's components: parameter rows, tables and state from ``vehicles/<id>.yaml``, and
their modal columns, summary energies and checks after the loop.

``vehicle.yaml`` ``components:`` lists the components of a vehicle (schema ``schemas/vehicle.schema.yaml``,
``$defs/electrical_system``); :func:`build_components` turns them into a :class:`ComponentSet` for one
mission: the arrays the compiled loop reads (``cpar``, ``ctab``, ``cst``; layout in
:mod:`pipeline.sim.components`) and, per component, a :class:`ComponentInfo` with its modal column names.
After the loop :func:`component_results` gives the summary values and :func:`electrical_closure` the energy
closure of the electrical chain.

Consumers (seed §4.3.4.1, Table 1): ``P_effect = quantity x P_single x usage``, the usage factor per mission
profile (``usage: {long-haul: 0.5, default: 0.3}``) or one number for all missions; the electrical demand is
the sum plus ``constant_power_w`` plus the consumption of the engine-mounted electrical systems measured
over the WHTC and weighted for the mission (seed §4.1.2; ``engine_electric_power_kw`` of
``whtc_by_mission.parquet``, + produced, - consumed).
"""
from __future__ import annotations

import functools

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from . import components as CM
from ..models.auxiliaries import DEFAULT_ALTERNATOR_EFFICIENCY, DEFAULT_ALTERNATOR_PULLEY_RATIO, DEFAULT_BELT_EFFICIENCY

#: Default battery and strategy values (schema defaults; a 24 V lead-acid starter battery pair, generic
#: thresholds as seed §4.3.4.3 foresees: "the threshold levels for charging would be rather generic data").
CHARGE_BALANCE_METHODS = ("fuel-correction", "iterate")
#: Largest |SOC_end - SOC_start| a mission may end with without a fuel correction (charge balance). [-]
SOC_BALANCE_TOLERANCE = 1e-3
#: Iterations of the initial SOC (charge balance ``iterate``) before the remainder is corrected in fuel.
MAX_BALANCE_ITERATIONS = 6


def column_name(name: str) -> str:
    """snake_case column stem of a component name (``electrical-system`` -> ``electrical_system``)."""
    return "".join(ch if ch.isalnum() else "_" for ch in str(name).lower()).strip("_")


@dataclass
class ComponentInfo:
    """One component of a vehicle: its kind, name, modal columns and declaration."""

    kind: str
    name: str
    columns: list[str]
    units: dict[str, str]
    spec: dict
    first_col: int = 0
    demand_w: float = 0.0
    soc_initial: float = float("nan")
    capacity_ah: float = 0.0
    charge_balance: str = "fuel-correction"
    has_battery: bool = False
    smart: bool = False


@dataclass
class ComponentSet:
    """The component arrays of the loop and what they mean; ``whr`` is the WHR unit's table tuple
    (:class:`pipeline.models.whr_mission.WhrTables`, the null tables when the vehicle has no unit)."""

    cpar: np.ndarray
    ctab: np.ndarray
    cst: np.ndarray
    infos: list[ComponentInfo] = field(default_factory=list)
    whr: tuple = field(default_factory=lambda: _null_whr())

    def __post_init__(self):
        # the loop writes each component's CP_NOUT outputs from CP_COL (components.components_advance); they
        # are its modal columns, one component after the other, so every step row is written whole and the
        # loop's buffer needs no zeroing (mission.run_loop)
        col = self.infos[0].first_col if self.infos else 0
        if len(self.infos) != self.cpar.shape[0]:
            raise ValueError(f"{self.cpar.shape[0]} component rows, {len(self.infos)} descriptions")
        for row, info in zip(self.cpar, self.infos):
            if (int(row[CM.CP_COL]), int(row[CM.CP_NOUT])) != (info.first_col, len(info.columns)) \
                    or info.first_col != col:
                raise ValueError(f"component '{info.name}': outputs {int(row[CM.CP_NOUT])} from column "
                                 f"{int(row[CM.CP_COL])}, expected its {len(info.columns)} columns from {col}")
            col += len(info.columns)

    @property
    def n_columns(self) -> int:
        return sum(len(i.columns) for i in self.infos)

    def with_initial_soc(self, soc: float) -> "ComponentSet":
        """A copy whose electrical system starts at ``soc`` (charge-balance iteration)."""
        cst = self.cst.copy()
        infos = []
        for k, info in enumerate(self.infos):
            if info.kind == "electrical-system" and info.has_battery:
                cst[k, 0] = soc
                info = ComponentInfo(**{**info.__dict__, "soc_initial": soc})
            infos.append(info)
        return ComponentSet(self.cpar, self.ctab, cst, infos, self.whr)


@functools.lru_cache(maxsize=None)
def _null_whr():
    """The null WHR tables (built once per process; the loop never changes them)."""
    from ..models.whr_mission import null_whr_tables

    return null_whr_tables()


def empty_components() -> ComponentSet:
    return ComponentSet(np.zeros((0, CM.N_CPAR)), np.zeros(1), np.zeros((0, CM.N_STATE)), [])


def _whr_row(declaration, tables, col0: int) -> tuple[np.ndarray, np.ndarray, ComponentInfo]:
    """Parameter row, initial state and info of the WHR unit (:func:`pipeline.sim.whr_step.whr_component_step`).

    Initial inlet temperature: the declared ``exhaust_line.initial_temperature_c``, else the steady state of the
    mission's first step (state ``<= 0``); no power in the first step."""
    from . import whr_step as S

    cp = np.zeros(CM.N_CPAR)
    cp[CM.CP_KIND] = CM.KIND_WHR
    cp[CM.CP_COL] = col0
    cp[CM.CP_NOUT] = len(S.WHR_OUTPUTS)
    st = np.zeros(CM.N_STATE)
    st[0] = float(tables.par[S.WP_T_INIT])
    cols = ["p_whr_crank_kw", "whr_power_kw", "whr_electrical_power_kw", "exhaust_line_temperature_c",
            "exhaust_temperature_ss_c"]
    info = ComponentInfo("whr", "whr", cols, {c: ("°C" if c.endswith("_c") else "kW") for c in cols},
                         declaration.as_record(), col0)
    return cp, st, info


def consumer_demand_w(spec: Mapping, mission_profile: str) -> float:
    """Electrical demand of the consumer list and the constant power for one mission profile (seed Table 1:
    ``P_effect = quantity x P_single x %use``). [W]"""
    total = float(spec.get("constant_power_w", 0.0))
    for c in spec.get("consumers", []) or []:
        use = c.get("usage", 1.0)
        if isinstance(use, Mapping):
            use = use.get(mission_profile, use.get("default", 0.0))
        total += float(c.get("quantity", 1)) * float(c["power_w"]) * float(use)
    return total


class _Tables:
    """Flat table storage (``ctab``) with offsets."""

    def __init__(self):
        self.parts: list[np.ndarray] = []
        self.size = 0

    def add(self, *arrays) -> int:
        off = self.size
        for a in arrays:
            a = np.asarray(a, float).ravel()
            self.parts.append(a)
            self.size += a.size
        return off

    def array(self) -> np.ndarray:
        return np.concatenate(self.parts) if self.parts else np.zeros(1)


def alternator_count(alternator_spec: Mapping | None) -> int:
    """Number of identical alternators of the electrical system (``alternator.count``, default 1).

    ``k`` machines of one type on one belt drive (same pulley ratio and belt efficiency), in parallel on the
    bus with equal current sharing (the same regulated voltage): each delivers ``P / k``, so the set's loss is
    ``P_loss,k(n, P) = k * P_loss,1(n, P / k)`` -- its friction, windage, iron and excitation losses ``k`` times
    those of one machine, its copper and rectifier losses those of one machine at ``1/k`` of the current, summed
    -- and its output capacity ``k * U * I_max(n)`` (ISO 8854:2012 §5.6 map and maximum current of one
    machine, seed §4.3.4.1)."""
    return int((alternator_spec or {}).get("count", 1))


def _curve_from(spec: Mapping, table_key: str, value_key: str, default: float) -> tuple[np.ndarray, np.ndarray]:
    tab = spec.get(table_key)
    if tab:
        arr = np.asarray(tab, float).reshape(-1, 2)
        arr = arr[np.argsort(arr[:, 0], kind="mergesort")]
        return arr[:, 0], arr[:, 1]
    v = float(spec.get(value_key, default))
    return np.array([0.0]), np.array([v])


def _electrical_row(spec: Mapping, tables: _Tables, demand_w: float, alternator_map, pulley: float, belt: float,
                    col0: int, max_current=None, voltage_v: float = 28.0) -> tuple[np.ndarray, np.ndarray,
                                                                                   ComponentInfo]:
    cp = np.zeros(CM.N_CPAR)
    cp[CM.CP_KIND] = CM.KIND_ELECTRICAL
    cp[CM.CP_COL] = col0
    cp[CM.CP_NOUT] = len(CM.ELECTRICAL_OUTPUTS)
    cp[CM.E_DEMAND] = demand_w
    cp[CM.E_PULLEY] = pulley
    cp[CM.E_BELT] = belt
    alt = spec.get("alternator") or {}
    cp[CM.E_ETA] = float(alt.get("efficiency", DEFAULT_ALTERNATOR_EFFICIENCY))
    cp[CM.E_SMART] = 1.0 if alt.get("strategy", "conventional") == "smart" else 0.0
    cp[CM.E_CLUTCH] = 1.0 if alt.get("clutch", False) else 0.0
    cp[CM.E_MAP] = -1.0
    cp[CM.E_CAP] = -1.0
    k = alternator_count(alt)
    if alternator_map is not None:
        # k identical machines sharing the output: loss_k(n, P) = k loss_1(n, P / k) is the single map with its
        # power axis and its losses scaled by k (exact under the bilinear interpolation); capacity k x single
        cp[CM.E_MAP] = tables.add(alternator_map.speeds_rpm, k * alternator_map.electrical_powers_w,
                                  k * alternator_map.loss_w)
        cp[CM.E_MAP_NS] = alternator_map.speeds_rpm.size
        cp[CM.E_MAP_NP] = alternator_map.electrical_powers_w.size
        if alternator_map.capacity_w is not None:
            cp[CM.E_CAP] = tables.add(alternator_map.speeds_rpm, k * alternator_map.capacity_w)
            cp[CM.E_CAP_N] = alternator_map.speeds_rpm.size
    if max_current:
        # declared output capacity U_reg x I_max(n) (alternator.yaml) in place of the ISO 8854 maximum currents
        tab = np.asarray(max_current, float).reshape(-1, 2)
        cp[CM.E_CAP] = tables.add(tab[:, 0], k * tab[:, 1] * float(voltage_v))
        cp[CM.E_CAP_N] = tab.shape[0]
    batt = spec.get("battery")
    st = np.zeros(CM.N_STATE)
    info = ComponentInfo("electrical-system", str(spec.get("name", "electrical-system")), [], {}, dict(spec),
                         col0, demand_w, smart=bool(cp[CM.E_SMART]),
                         charge_balance=str(spec.get("charge_balance", "fuel-correction")))
    strat = spec.get("strategy") or {}
    if batt:
        cp[CM.E_BATT] = 1.0
        cp[CM.E_Q_AH] = float(batt["capacity_ah"])
        cp[CM.E_SOC_MIN] = float(batt.get("soc_min", 0.6))
        cp[CM.E_SOC_MAX] = float(batt.get("soc_max", 0.9))
        soc0 = float(batt.get("soc_initial", 0.5 * (cp[CM.E_SOC_MIN] + cp[CM.E_SOC_MAX])))
        cp[CM.E_SOC_REF] = float(strat.get("recharge_below_soc", soc0))
        x, y = _curve_from(batt, "open_circuit_voltage_table", "open_circuit_voltage_v", 25.6)
        cp[CM.E_OCV] = tables.add(x, y)
        cp[CM.E_OCV_N] = x.size
        x, y = _curve_from(batt, "internal_resistance_table", "internal_resistance_ohm", 0.02)
        cp[CM.E_RI] = tables.add(x, y)
        cp[CM.E_RI_N] = x.size
        cp[CM.E_PCH] = float(batt.get("max_charge_power_w", 3000.0))
        cp[CM.E_PDIS] = float(batt.get("max_discharge_power_w", 3000.0))
        lo, hi = strat.get("traction_battery_share_soc", [soc0, cp[CM.E_SOC_MAX]])
        cp[CM.E_TR_LO], cp[CM.E_TR_HI] = float(lo), float(hi)
        cp[CM.E_RECH_P] = float(strat.get("recharge_power_w", 500.0))
        st[0] = soc0
        info.soc_initial = soc0
        info.capacity_ah = float(batt["capacity_ah"])
        info.has_battery = True
    stem = column_name(info.name)
    cols = [f"p_{stem}_kw", f"p_{stem}_alternator_kw", f"p_{stem}_battery_kw", f"i_{stem}_battery_a",
            f"p_{stem}_battery_loss_kw", "soc_percent" if batt else f"soc_{stem}_unused", f"p_{stem}_unsupplied_kw",
            f"p_{stem}_curtailed_kw"]
    info.columns = cols
    info.units = {c: ("A" if c.startswith("i_") else "%" if c.startswith("soc") else "kW") for c in cols}
    return cp, st, info


def build_components(vehicle: Mapping, mission_profile: str, engine_electric_power_w: float = 0.0,
                     alternator_map=None, alternator: Mapping | None = None, first_column: int = 0,
                     whr_tables=None) -> ComponentSet:
    """The component arrays of a vehicle for one mission profile.

    The electrical system's demand is its consumer list and constant power for the mission profile minus the
    engine's WHTC electrical power (consumption loads it, production relieves it; floored at 0).  Its
    alternator is the vehicle's (``alternator:`` id: ISO 8854 map and capacity from the lab artifact, pulley
    ratio, belt efficiency and an optional declared capacity ``max_current`` x ``regulated_voltage_v`` from
    ``alternator.yaml``); without a map the generic efficiency is used and the capacity is unlimited unless
    declared; ``alternator.count`` identical machines of that type share the output (:func:`alternator_count`).
    Components feeding the electrical bus are evaluated before the electrical system,
    which balances the bus: the WHR unit (``whr:`` of the vehicle, with its tables ``whr_tables`` from
    :func:`pipeline.models.whr_mission.load_whr_tables`) comes first.
    """
    from ..models.whr_mission import whr_declaration

    specs = list(vehicle.get("components", []) or [])
    decl = whr_declaration(vehicle)
    if decl is not None and whr_tables is None:
        raise ValueError("the vehicle declares a WHR unit (whr:) but no WHR tables were given")
    if not specs and decl is None:
        return empty_components()
    alternator = dict(alternator or {})
    pulley = float(alternator.get("pulley_ratio") or DEFAULT_ALTERNATOR_PULLEY_RATIO)
    belt = float(alternator.get("belt_efficiency") or DEFAULT_BELT_EFFICIENCY)
    order = sorted(range(len(specs)), key=lambda i: specs[i].get("type") == "electrical-system")
    tables = _Tables()
    rows, states, infos = [], [], []
    col = first_column
    if decl is not None:
        if decl.delivery == "electrical" and not any(s.get("type") == "electrical-system" for s in specs):
            raise ValueError("a WHR unit delivering into the electrical system needs an electrical-system "
                             "component")
        cp, st, info = _whr_row(decl, whr_tables, col)
        rows.append(cp)
        states.append(st)
        infos.append(info)
        col += len(info.columns)
    for i in order:
        spec = specs[i]
        if spec.get("type") == "electrical-system":
            demand = max(consumer_demand_w(spec, mission_profile) - float(engine_electric_power_w), 0.0)
            cp, st, info = _electrical_row(spec, tables, demand, alternator_map, pulley, belt, col,
                                           alternator.get("max_current"), alternator.get("regulated_voltage_v", 28.0))
        else:
            raise ValueError(f"component type '{spec.get('type')}' is not simulated")
        rows.append(cp)
        states.append(st)
        infos.append(info)
        col += len(info.columns)
    return ComponentSet(np.vstack(rows), tables.array(), np.vstack(states), infos,
                        whr_tables if decl is not None else _null_whr())


def has_electrical_system(vehicle: Mapping) -> bool:
    return any(c.get("type") == "electrical-system" for c in vehicle.get("components", []) or [])


def component_frame_columns(infos: Sequence[ComponentInfo], steps: np.ndarray) -> dict[str, np.ndarray]:
    """Modal columns of the components from the step rows (powers in kW, SOC in %)."""
    out = {}
    for info in infos:
        for k, c in enumerate(info.columns):
            if c.endswith("_unused"):
                continue
            v = steps[:, info.first_col + k]
            if c == "soc_percent":
                out[c] = v * 100.0
            elif c.startswith("i_"):
                out[c] = v
            elif c.endswith("_c"):
                out[c] = v - 273.15
            else:
                out[c] = v / 1e3
    return out


def battery_energy_change_j(info: ComponentInfo, cpar_row: np.ndarray, ctab: np.ndarray, soc_path) -> float:
    """Energy stored in the battery cells over a SOC path: ``sum U0(SOC_k) (SOC_k+1 - SOC_k) Q`` (cell level,
    the OCV at the start of each step as in the loop). [J]"""
    soc = np.asarray(soc_path, float)
    o, n = int(cpar_row[CM.E_OCV]), int(cpar_row[CM.E_OCV_N])
    xs, ys = ctab[o:o + n], ctab[o + n:o + 2 * n]
    u0 = np.interp(soc[:-1], xs, ys) if n > 1 else np.full(soc.size - 1, ys[0])
    return float(np.sum(u0 * np.diff(soc)) * info.capacity_ah * 3600.0)


def electrical_results(info: ComponentInfo, cpar_row, ctab, steps: np.ndarray, dt: np.ndarray) -> dict:
    """Energies [kWh] and SOC of an electrical system over a mission (summary values)."""
    c0 = info.first_col
    stem = column_name(info.name)
    j2kwh = 1.0 / 3.6e6

    def e(k):
        return float(np.sum(steps[:, c0 + k] * dt)) * j2kwh

    res = {
        f"e_{stem}_kwh": e(0),
        f"e_{stem}_demand_kwh": info.demand_w * float(dt.sum()) * j2kwh,
        f"e_{stem}_alternator_kwh": e(1),
        f"e_{stem}_battery_kwh": e(2),
        f"e_{stem}_battery_loss_kwh": e(4),
        f"e_{stem}_unsupplied_kwh": e(6),
        f"e_{stem}_curtailed_kwh": e(7),
    }
    if info.has_battery:
        soc_path = np.r_[info.soc_initial, steps[:, c0 + 5]]
        res["soc_start_percent"] = 100.0 * info.soc_initial
        res["soc_end_percent"] = 100.0 * float(soc_path[-1])
        res["delta_soc_percent"] = 100.0 * float(soc_path[-1] - info.soc_initial)
        res[f"e_{stem}_battery_stored_kwh"] = battery_energy_change_j(info, cpar_row, ctab, soc_path) * j2kwh
    return res


def whr_bus_input_kwh(comps: ComponentSet, steps: np.ndarray) -> float:
    """Electrical energy the WHR unit fed into the bus over a mission (0 without a unit). [kWh]"""
    from .kernel import C_DT

    dt = steps[:, C_DT]
    return sum(float(np.sum(steps[:, i.first_col + 2] * dt)) / 3.6e6 for i in comps.infos if i.kind == "whr")


def whr_results(info: ComponentInfo, steps: np.ndarray, dt: np.ndarray) -> dict:
    """Summary values of the WHR unit over a mission: energy delivered in total, at the crankshaft and into the
    electrical bus [kWh], mean power [kW] and time-mean exhaust-line (inlet) temperature [°C]."""
    c0 = info.first_col
    j2kwh = 1.0 / 3.6e6
    e_tot = float(np.sum(steps[:, c0 + 1] * dt)) * j2kwh
    t = float(dt.sum())
    return {
        "e_whr_kwh": e_tot,
        "e_whr_mechanical_kwh": -float(np.sum(steps[:, c0] * dt)) * j2kwh,
        "e_whr_electrical_kwh": float(np.sum(steps[:, c0 + 2] * dt)) * j2kwh,
        "whr_power_mean_kw": e_tot * 3600.0 / t if t > 0 else 0.0,
        "whr_inlet_temperature_mean_c": float(np.sum(steps[:, c0 + 3] * dt) / t) - 273.15 if t > 0 else np.nan,
    }


def electrical_closure(info: ComponentInfo, cpar_row, ctab, steps: np.ndarray, dt: np.ndarray,
                       bus_in_kwh: float = 0.0) -> dict:
    """Energy chain of an electrical system, each term from its own source [kWh].

    ``E_crank`` (the crank power of the electrical system, its first modal column) plus the energy other
    components fed into the bus (``bus_in_kwh``: a WHR unit's generator) must equal
    ``E_consumers + E_curtailed + E_alternator_loss + E_battery_loss + dE_battery``: the consumers' energy
    supplied (demand x time - unsupplied), the alternator and belt losses (crank - electrical output), the
    battery's Eq. 12 losses and the energy stored in its cells, the latter from the SOC path
    (:func:`battery_energy_change_j`).
    """
    r = electrical_results(info, cpar_row, ctab, steps, dt)
    stem = column_name(info.name)
    j2kwh = 1.0 / 3.6e6
    e_loop = float(np.sum(steps[:, info.first_col] * dt)) * j2kwh
    e_cons = r[f"e_{stem}_demand_kwh"] - r[f"e_{stem}_unsupplied_kwh"]
    e_alt_loss = r[f"e_{stem}_kwh"] - r[f"e_{stem}_alternator_kwh"]
    e_stored = r.get(f"e_{stem}_battery_stored_kwh", 0.0)
    rhs = e_cons + r[f"e_{stem}_curtailed_kwh"] + e_alt_loss + r[f"e_{stem}_battery_loss_kwh"] + e_stored
    return {"crank_kwh": e_loop, "whr_input_kwh": bus_in_kwh, "consumers_kwh": e_cons,
            "alternator_and_belt_loss_kwh": e_alt_loss, "battery_loss_kwh": r[f"e_{stem}_battery_loss_kwh"],
            "battery_stored_kwh": e_stored, "curtailed_kwh": r[f"e_{stem}_curtailed_kwh"],
            "residual_kwh": e_loop + bus_in_kwh - rhs}
