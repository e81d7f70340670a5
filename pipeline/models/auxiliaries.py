"""Pluggable auxiliary models: one object per auxiliary, summed by the simulation loop.

Every auxiliary takes the state of a simulation step (:class:`AuxState`: engine speed, time, vehicle speed,
engine on/off) and returns the mechanical power it draws from the crankshaft (seed §3.3.4; VECTO manual
``Auxiliaries.md``: in engineering mode the auxiliary demand is applied directly to the engine).  Two types
are defined (``vehicle.yaml`` ``auxiliaries[].type``):

``constant``
    a constant mechanical power ``power_w``.
``alternator``
    an electrical supply power ``electrical_power_w`` plus the engine's own electrical power measured over
    the WHTC and weighted for the mission profile (seed §4.1.2: "the resulting average values for
    electrical power ... considered by VECTO in the simulation of the power demand from the alternator"),
    converted to mechanical power with the alternator map of the lab stage (ISO 8854 points, seed §4.3.4)
    at the alternator speed ``n_alt = pulley_ratio * n_eng`` and divided by the belt-drive efficiency.
    The supply never exceeds the alternator's output capacity at that speed (its highest measured
    U · I_max, :meth:`pipeline.models.alternator.AlternatorMap.output_capacity_w`): a larger demand is capped
    there, and :meth:`AlternatorAuxiliary.capped` says where, so the simulation can report for how long.

For the time-stepping loop an auxiliary also offers :meth:`speed_table`: its power as a piecewise-linear
function of engine speed.  Both defined types depend on engine speed only, so the table is exact at its
breakpoints (the alternator map is linear in speed between its grid speeds); an auxiliary that depends on
other state returns ``None`` and cannot (yet) be coupled to the loop.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Protocol, Sequence

import numpy as np

#: Default alternator drive, the defaults of ``schemas/alternator.schema.yaml`` (pulley ratio 3.0; V-belt
#: efficiency 0.95, seed §4.3.4.2); used when the alternator file does not give its own values.
DEFAULT_ALTERNATOR_PULLEY_RATIO = 3.0
DEFAULT_BELT_EFFICIENCY = 0.95
#: Generic alternator efficiency when no alternator map is given (VECTO manual ``ADAS_EcoRoll.md``,
#: engine start/stop: eta_alternator = 0.7).
DEFAULT_ALTERNATOR_EFFICIENCY = 0.7


@dataclass(frozen=True)
class AuxState:
    """State of the simulation steps handed to the auxiliaries (arrays of equal length).

    Parameters
    ----------
    engine_speed_rpm : ndarray
        Average engine speed of each step. [rpm]
    time_s : ndarray, optional
        Step time. [s]
    vehicle_speed_m_per_s : ndarray, optional
        Average vehicle speed. [m/s]
    engine_on : ndarray of bool, optional
        False where the engine is switched off (stop/start); auxiliaries draw no crank power then.
    """

    engine_speed_rpm: np.ndarray
    time_s: np.ndarray | None = None
    vehicle_speed_m_per_s: np.ndarray | None = None
    engine_on: np.ndarray | None = None

    def _mask(self, p):
        if self.engine_on is None:
            return p
        return np.where(np.asarray(self.engine_on, bool), p, 0.0)


class Auxiliary(Protocol):
    """Interface of an auxiliary model."""

    name: str

    def mechanical_power_w(self, state: AuxState) -> np.ndarray:
        """Mechanical power drawn at the crankshaft in each step. [W]"""

    def speed_table(self, speed_min_rpm: float, speed_max_rpm: float) -> tuple[np.ndarray, np.ndarray] | None:
        """Power over engine speed ``(speed_rpm, power_w)`` for the loop, or ``None``."""


@dataclass(frozen=True)
class ConstantAuxiliary:
    """Constant mechanical power at the crankshaft (``type: constant``)."""

    name: str
    power_w: float

    def mechanical_power_w(self, state: AuxState) -> np.ndarray:
        n = np.asarray(state.engine_speed_rpm, float)
        return state._mask(np.full(n.shape, float(self.power_w)))

    def speed_table(self, speed_min_rpm, speed_max_rpm):
        return np.array([speed_min_rpm, speed_max_rpm], float), np.array([self.power_w, self.power_w], float)


@dataclass(frozen=True)
class AlternatorAuxiliary:
    """Electrical consumers supplied by the alternator (``type: alternator``).

    Parameters
    ----------
    name : str
    electrical_power_w : float
        Electrical supply power: the declared consumers minus the engine's WHTC electrical power
        (+ produced, − consumed by engine systems). [W]
    alternator_map : object, optional
        Object with ``mechanical_power_w(alternator_speed_rpm, electrical_power_w)`` (LAB AlternatorMap).
        Without a map the generic efficiency :data:`DEFAULT_ALTERNATOR_EFFICIENCY` is used.
    pulley_ratio : float
        Alternator speed / engine speed. [-]
    belt_efficiency : float
        Efficiency of the belt drive. [-]
    speed_breakpoints_rpm : sequence of float, optional
        Alternator speeds of the map grid (table breakpoints for the loop).
    """

    name: str
    electrical_power_w: float
    alternator_map: object | None = None
    pulley_ratio: float = DEFAULT_ALTERNATOR_PULLEY_RATIO
    belt_efficiency: float = DEFAULT_BELT_EFFICIENCY
    speed_breakpoints_rpm: Sequence[float] | None = None

    @property
    def demand_w(self) -> float:
        """Electrical power demanded, floored at 0. [W]"""
        return max(float(self.electrical_power_w), 0.0)

    def capacity_w(self, engine_speed_rpm) -> np.ndarray:
        """Output capacity of the alternator at the engine speed (``inf`` without a map or capacity). [W]"""
        n = np.asarray(engine_speed_rpm, float)
        if self.alternator_map is None or not hasattr(self.alternator_map, "output_capacity_w"):
            return np.full(n.shape, np.inf)
        return np.asarray(self.alternator_map.output_capacity_w(n * self.pulley_ratio), float)

    def supplied_power_w(self, engine_speed_rpm) -> np.ndarray:
        """Electrical power delivered: the demand, capped at the output capacity. [W]"""
        return np.minimum(self.demand_w, self.capacity_w(engine_speed_rpm))

    def capped(self, engine_speed_rpm) -> np.ndarray:
        """True where the demand exceeds the output capacity (the supply is capped)."""
        return self.demand_w > self.capacity_w(engine_speed_rpm)

    def _crank_power(self, engine_speed_rpm) -> np.ndarray:
        n = np.asarray(engine_speed_rpm, float)
        if self.alternator_map is None:
            p_alt = np.full(n.shape, self.demand_w / DEFAULT_ALTERNATOR_EFFICIENCY)
        else:
            p_alt = np.asarray(self.alternator_map.mechanical_power_w(n * self.pulley_ratio,
                                                                      self.supplied_power_w(n)), float)
        return p_alt / self.belt_efficiency

    def mechanical_power_w(self, state: AuxState) -> np.ndarray:
        return state._mask(self._crank_power(state.engine_speed_rpm))

    def speed_table(self, speed_min_rpm, speed_max_rpm):
        pts = [speed_min_rpm, speed_max_rpm]
        if self.speed_breakpoints_rpm is not None:
            pts += [s / self.pulley_ratio for s in self.speed_breakpoints_rpm]
        else:
            pts += list(np.linspace(speed_min_rpm, speed_max_rpm, 65))
        pts += self._capacity_breakpoints_rpm()
        n = np.unique(np.clip(np.asarray(pts, float), speed_min_rpm, speed_max_rpm))
        if np.any(self.capped(n)):
            n = _refine_table(self._crank_power, n, self.capped)
        return n, self._crank_power(n)

    def _capacity_breakpoints_rpm(self) -> list[float]:
        """Engine speeds where the capped supply changes slope: the demand meets the capacity, or the capacity
        crosses a power line of the map grid (the crank power is quadratic in speed between them)."""
        cap = getattr(self.alternator_map, "capacity_w", None)
        if cap is None:
            return []
        speeds = self.alternator_map.speeds_rpm
        levels = np.r_[self.demand_w, self.alternator_map.electrical_powers_w]
        out = []
        for (s0, c0), (s1, c1) in zip(zip(speeds[:-1], cap[:-1]), zip(speeds[1:], cap[1:])):
            if c1 == c0:
                continue
            for p in levels:
                f = (p - c0) / (c1 - c0)
                if 0.0 < f < 1.0:
                    out.append((s0 + f * (s1 - s0)) / self.pulley_ratio)
        return out


#: Largest deviation of the loop's piecewise-linear alternator table from the capped model, relative to the
#: power (far below the 1e-6 of the simulation's auxiliaries check).
TABLE_TOLERANCE = 1e-8


def _refine_table(power, speeds, capped, tolerance: float = TABLE_TOLERANCE, max_points: int = 20000):
    """Breakpoints ``speeds`` refined by bisection where ``capped`` until the chord of ``power`` deviates by
    at most ``tolerance`` (relative) at every midpoint; ``power`` is quadratic between the given breakpoints,
    so the midpoint deviation is the largest one.

    All intervals of one bisection level are checked at once (``power`` and ``capped`` take arrays), which
    gives the same points as bisecting one interval after the other; should the table reach ``max_points``,
    the last level's splits are kept from the lowest speed up.
    """
    pts = np.asarray(speeds, float)
    todo = np.ones(max(pts.size - 1, 0), dtype=bool)  # intervals (pts[k], pts[k + 1]) still to check
    while todo.any() and pts.size < max_points:
        k = np.flatnonzero(todo)
        a, b = pts[k], pts[k + 1]
        m = 0.5 * (a + b)
        pa, pb, pm = power(a), power(b), power(m)
        split = (capped(m) | capped(a) | capped(b)) & (
            np.abs(pm - 0.5 * (pa + pb)) > tolerance * np.maximum(1.0, np.abs(pm)))
        k, m = k[split][: max_points - pts.size], m[split][: max_points - pts.size]
        pts = np.insert(pts, k + 1, m)
        todo = np.zeros(pts.size - 1, dtype=bool)
        left = k + np.arange(k.size)  # a split interval's halves, indexed after the insertions
        todo[left] = True
        todo[left + 1] = True
    return pts


def build_auxiliaries(vehicle: Mapping, engine_electric_power_w: float = 0.0, alternator_map=None,
                      pulley_ratio: float | None = None, belt_efficiency: float | None = None,
                      speed_breakpoints_rpm=None) -> list:
    """Auxiliary objects of a vehicle (``vehicle.yaml`` ``auxiliaries``) for one mission.

    The engine's WHTC electrical power P (mission-weighted ``engine_electric_power_kw`` of
    ``whtc_by_mission.parquet``; sign of ``whtc_measured.csv``: + produced by engine systems such as an
    electric turbo-compound, − consumed, e.g. by an electric water pump; seed §4.1.2 and footnote 9) changes
    the electrical supply of the first alternator auxiliary by −P: consumption loads the alternator,
    production relieves it.  If the vehicle declares no alternator and the engine consumes power, an
    alternator auxiliary ``engine-electric`` supplies it alone.  The supply is floored at zero (an engine
    that produces more than the consumers need does not drive the alternator backwards).
    """
    out = []
    pr = DEFAULT_ALTERNATOR_PULLEY_RATIO if pulley_ratio is None else float(pulley_ratio)
    be = DEFAULT_BELT_EFFICIENCY if belt_efficiency is None else float(belt_efficiency)
    engine_el_added = False
    for i, aux in enumerate(vehicle.get("auxiliaries", []) or []):
        name = aux.get("name") or f"{aux['type']}-{i + 1}"
        if aux["type"] == "constant":
            out.append(ConstantAuxiliary(name, float(aux.get("power_w", 0.0))))
        elif aux["type"] == "alternator":
            p_el = float(aux.get("electrical_power_w", 0.0))
            if not engine_el_added:
                p_el -= float(engine_electric_power_w)
                engine_el_added = True
            out.append(AlternatorAuxiliary(name, p_el, alternator_map, pr, be, speed_breakpoints_rpm))
        else:
            raise ValueError(f"unknown auxiliary type '{aux['type']}'")
    if not engine_el_added and engine_electric_power_w < 0:
        out.append(AlternatorAuxiliary("engine-electric", -float(engine_electric_power_w), alternator_map, pr, be,
                                       speed_breakpoints_rpm))
    return out


def total_speed_table(auxiliaries: Sequence, speed_min_rpm: float, speed_max_rpm: float):
    """Sum of the auxiliaries' speed tables on the union of their breakpoints ``(speed_rpm, power_w)``.

    Raises
    ------
    ValueError
        If an auxiliary cannot be expressed as a function of engine speed.
    """
    tables = []
    for a in auxiliaries:
        tab = a.speed_table(speed_min_rpm, speed_max_rpm)
        if tab is None:
            raise ValueError(f"auxiliary '{a.name}' depends on more than engine speed; not supported in the loop")
        tables.append(tab)
    grid = np.unique(np.concatenate([[speed_min_rpm, speed_max_rpm]] + [t[0] for t in tables]))
    total = np.zeros_like(grid)
    for n, p in tables:
        total += np.interp(grid, n, p)
    return grid, total


def auxiliary_powers(auxiliaries: Sequence, state: AuxState) -> dict[str, np.ndarray]:
    """Power of every auxiliary over the steps ``{name: power_w}``."""
    return {a.name: np.asarray(a.mechanical_power_w(state), float) for a in auxiliaries}
