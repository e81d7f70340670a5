"""Generic auxiliary power of declaration mode from the declared technologies (``VAUX/*.csv``).

"In Declaration mode the auxiliaries are pre-defined and the power demand is defined based on the vehicle
category and mission. For every type of auxiliary (fan, steering pump, HVAC, electric system, pneumatic
system) the user can select a technology from a given list" (VECTO manual ``3-simulation-models/
Auxiliaries.md``; ``1-user-interface/E_VECTO-Editor_Aux.md``; Regulation (EU) 2017/2400 Annex IX).  Each
function returns the mean mechanical power at the crankshaft for one mission; the powers are constant
over the mission, which is how VECTO applies them (energy = power × mission time).

* fan: ``Fan-Tech.csv``, technology × mission. [W]
* steering pump: ``SP-Table.csv`` gives the power of each share per group and mission - current:
  ``U+F`` (identical + functional), ``B`` (banking), ``S`` (steering); vecto-3.0.1: ``U``, ``F``, ``B``,
  ``S`` -; ``SP-Tech.csv`` scales each share by the technology of the steered axle (current ``Electric``:
  ``1.5/eff_alt`` and ``1/eff_alt``, the alternator efficiency of ``ALT-Tech.csv``); with more steered axles
  (current) ``SP-Axles.csv`` gives each further axle's percentage of every share.  Power =
  Σ_axles Σ_shares P_share · factor_share(technology of the axle) · percent_share(axle) / 100.
* electric system: ``ES-Tech.csv`` gives the electric power of a technology (vecto-3.0.1: baseline plus
  the listed technologies' increments), converted to crankshaft power by the alternator efficiency of
  ``ALT-Tech.csv`` (0.7 for lorries).
* pneumatic system: current ``PS-Table.csv`` technology × mission (conventional vehicles); vecto-3.0.1
  ``PS-Table.csv`` group × mission (technology ``Default``).
* HVAC: ``HVAC-Table.csv`` group × mission (technology ``Default``).
* PTO transmission (current): ``PTO-tech.csv`` constant loss per technology.

The VAUX tables have no EMS columns: an EMS mission takes the values of its base mission (it drives the
same cycle).

A technology not in its table raises :class:`~pipeline.errors.InputError` listing the valid ones; names
compare without regard to case and repeated spaces.
"""
from __future__ import annotations

import functools

import re
from dataclasses import dataclass
from typing import Mapping, Sequence

import pandas as pd

from pipeline.errors import Collector, InputError, Violation

from .groups import VehicleGroup
from .tables import (DEFAULT_VERSION, AuxPowerTable, FactorTable, PercentTable, check_version, finish_table,
                     parse_float, read_mission_matrix, read_raw_table, table_path, version_lacks)

_NO_VALUE = ("", "-", "---", "n.a.")
_ELECTRIC = re.compile(r"^(\d+(?:\.\d+)?)/eff_alt$")
#: Default technology of the tables that only give ``Default`` (HVAC, vecto-3.0.1 pneumatic system).
DEFAULT_TECHNOLOGY = "Default"
#: Alternator technology of lorries (``ALT-Tech.csv``).
STANDARD_ALTERNATOR = "Standard alternator"


def aux_mission(mission: str) -> str:
    """Mission whose VAUX column applies: an EMS mission uses its base mission's (the tables have no EMS
    columns, and an EMS mission drives its base mission's cycle)."""
    return mission[: -len("_ems")] if mission.endswith("_ems") else mission


def _norm(text: str) -> str:
    return " ".join(str(text).split()).lower()


@functools.lru_cache(maxsize=None)
def _matrix(version: str, name: str, model=AuxPowerTable, value: str = "power_w", parse=parse_float):
    """Table ``name`` of ``version`` in long form, validated once per process (the frame is shared: read only)."""
    raw = read_raw_table(check_version(version), name)
    return raw, read_mission_matrix(raw, model, value, parse=parse, skip=lambda s: s in _NO_VALUE)


def _lookup(version: str, name: str, key: str, mission: str, what: str, field: str, source: str,
            keys_are: str = "technology") -> float:
    """Power of ``key`` × ``mission`` in table ``name``; raises naming the valid keys or the empty cell."""
    mission = aux_mission(mission)
    raw, table = _matrix(version, name)
    keys = list(dict.fromkeys(raw.cell(r, 0) for r in raw.rows))
    match = [k for k in keys if _norm(k) == _norm(key)]
    if not match:
        raise InputError(Violation(
            file=source, column=field, value=repr(key),
            rule=f"{what} {keys_are} is one of {'; '.join(keys)} ({version} {name})"))
    hit = table[(table["key"] == match[0]) & (table["mission"] == mission)]
    if hit.empty:
        raise InputError(Violation(
            file=str(table_path(version, name)), column=mission, value=repr(match[0]),
            rule=f"{name} gives a {what} power for this {keys_are} and mission"))
    return float(hit["power_w"].iloc[0])


def fan_power_w(technology: str, mission: str, version: str = DEFAULT_VERSION, source: str = "vehicle") -> float:
    """Mechanical power of the engine cooling fan of a technology in a mission (``VAUX/Fan-Tech.csv``). [W]

    Regulation (EU) 2017/2400 Annex IX (fan technologies); VECTO manual ``Auxiliaries.md``.
    """
    return _lookup(version, "VAUX/Fan-Tech.csv", technology, mission, "fan", "auxiliaries.fan", source)


def alternator_efficiency(mission: str, version: str = DEFAULT_VERSION,
                          technology: str = STANDARD_ALTERNATOR) -> float:
    """Generic alternator efficiency of a mission (``VAUX/ALT-Tech.csv``: 0.7 for lorry missions). [-]"""
    mission = aux_mission(mission)
    _raw, table = _matrix(version, "VAUX/ALT-Tech.csv", FactorTable, "factor")
    keys = list(dict.fromkeys(table["key"]))
    hit = table[(table["key"].map(_norm) == _norm(technology)) & (table["column"] == mission)]
    if hit.empty:
        raise InputError(Violation(
            file=str(table_path(version, "VAUX/ALT-Tech.csv")), column=mission, value=repr(technology),
            rule=f"alternator technology and mission listed ({'; '.join(keys)})"))
    return float(hit["factor"].iloc[0])


@dataclass(frozen=True)
class ElectricSystemPower:
    """Electric system: electric power, alternator efficiency and the resulting crankshaft power."""

    electrical_w: float
    alternator_efficiency: float

    @property
    def mechanical_w(self) -> float:
        """Electric power / alternator efficiency. [W]"""
        return self.electrical_w / self.alternator_efficiency


def electric_system_power(technology: str | Sequence[str], mission: str, version: str = DEFAULT_VERSION,
                          source: str = "vehicle") -> ElectricSystemPower:
    """Electric-system power of a mission (``VAUX/ES-Tech.csv``) and its crankshaft power.

    Parameters
    ----------
    technology : str or sequence of str
        Current tables: one technology (``Standard technology``, ``Standard technology - LED headlights,
        all``).  vecto-3.0.1: the technologies added to ``Baseline electric power consumption`` (e.g.
        ``["LED lights"]``; empty for the baseline).
    mission : str
        Mission id.

    Notes
    -----
    Regulation (EU) 2017/2400 Annex IX (electric system); the crankshaft power is electric power divided by
    the generic alternator efficiency (``ALT-Tech.csv``; VECTO manual ``Auxiliaries.md``).
    """
    name = "VAUX/ES-Tech.csv"
    eff = alternator_efficiency(mission, version)
    if version == "current":
        if not isinstance(technology, str):
            raise InputError(Violation(file=source, column="auxiliaries.electric_system", value=repr(technology),
                                       rule="one electric-system technology (current tables)"))
        return ElectricSystemPower(_lookup(version, name, technology, mission, "electric system",
                                           "auxiliaries.electric_system", source), eff)
    techs = [technology] if isinstance(technology, str) else list(technology)
    base = _lookup(version, name, "Baseline electric power consumption", mission, "electric system",
                   "auxiliaries.electric_system", source)
    extra = sum(_lookup(version, name, t, mission, "electric system", "auxiliaries.electric_system", source)
                for t in techs)
    return ElectricSystemPower(base + extra, eff)


def hvac_power_w(group: VehicleGroup, mission: str, technology: str = DEFAULT_TECHNOLOGY,
                 source: str = "vehicle") -> float:
    """HVAC power of a group's mission (``VAUX/HVAC-Table.csv``, technology ``Default``). [W]

    Regulation (EU) 2017/2400 Annex IX (HVAC system, group-dependent standard values).
    """
    if _norm(technology) != _norm(DEFAULT_TECHNOLOGY):
        raise InputError(Violation(file=source, column="auxiliaries.hvac", value=repr(technology),
                                   rule=f"HVAC technology is one of {DEFAULT_TECHNOLOGY}"))
    return _lookup(group.version, "VAUX/HVAC-Table.csv", group.group, mission, "HVAC", "group", source,
                   keys_are="group")


def pneumatic_system_power_w(mission: str, technology: str | None = None, group: VehicleGroup | None = None,
                             version: str = DEFAULT_VERSION, source: str = "vehicle") -> float:
    """Pneumatic-system power of a mission (``VAUX/PS-Table.csv``). [W]

    Current tables: by ``technology`` (``Medium Supply 1-stage + ESS + AMS`` ...; the conventional-vehicle
    columns).  vecto-3.0.1: by ``group`` (technology ``Default``).  Regulation (EU) 2017/2400 Annex IX.
    """
    field = "auxiliaries.pneumatic_system"
    if version == "current":
        if technology is None:
            raise InputError(Violation(file=source, column=field, rule="pneumatic-system technology is given"))
        return _lookup(version, "VAUX/PS-Table.csv", technology, mission, "pneumatic system", field, source)
    if technology is not None and _norm(technology) != _norm(DEFAULT_TECHNOLOGY):
        raise InputError(Violation(file=source, column=field, value=repr(technology),
                                   rule=f"pneumatic-system technology is {DEFAULT_TECHNOLOGY} ({version} tables)"))
    if group is None:
        raise version_lacks(version, "pneumatic-system power by technology", hint="give the vehicle group")
    return _lookup(version, "VAUX/PS-Table.csv", group.group, mission, "pneumatic system", "group", source,
                   keys_are="group")


def pto_transmission_power_w(technology: str, version: str = DEFAULT_VERSION, source: str = "vehicle") -> float:
    """Constant power loss of a PTO transmission technology (current ``VAUX/PTO-tech.csv``). [W]"""
    raw = read_raw_table(check_version(version), "VAUX/PTO-tech.csv")
    keys = {_norm(raw.cell(r, 0)): (raw.cell(r, 0), parse_float(raw.cell(r, 1))) for r in raw.rows}
    if _norm(technology) not in keys or keys[_norm(technology)][1] is None:
        raise InputError(Violation(
            file=source, column="pto_transmission", value=repr(technology),
            rule=f"PTO transmission technology is one of {'; '.join(k for k, _ in keys.values())}"))
    return float(keys[_norm(technology)][1])


# ---------------------------------------------------------------------------------------------- steering


def _shares(cell: str) -> list[float] | None:
    parts = [parse_float(p) for p in cell.split("/")]
    return None if any(p is None for p in parts) else [float(p) for p in parts]


@functools.lru_cache(maxsize=None)
def _share_table(version: str, name: str, n_shares: int, model, value: str):
    """Long form of a table of ``a/b/c`` cells per mission: key ``<row key>|<share index>``."""
    raw = read_raw_table(check_version(version), name)
    frames = []
    for k in range(n_shares):
        def parse(cell, k=k):
            parts = _shares(cell)
            return parts[k] if parts is not None and len(parts) == n_shares else None
        part = read_mission_matrix(raw, model, value, parse=parse, skip=lambda s: s in _NO_VALUE or s == "0",
                                   rule=f"cell is {n_shares} numbers separated by '/'")
        part["key"] = part["key"] + f"|{k}"
        frames.append(part)
    return raw, frames


def _tech_factors(version: str, technology: str, eff_alt: float, n_shares: int, source: str,
                  field: str) -> list[float]:
    """Scaling factor of each share for a steering-pump technology (``SP-Tech.csv``); ``N/eff_alt`` cells
    (electric pump, current tables) are divided by the alternator efficiency."""
    raw, frame = _tech_table(version)
    names = list(dict.fromkeys(frame["key"]))
    match = [n for n in names if _norm(n) == _norm(technology)]
    if not match:
        raise InputError(Violation(
            file=source, column=field, value=repr(technology),
            rule=f"steering pump technology is one of {'; '.join(names)} ({version} VAUX/SP-Tech.csv)"))
    row = next(r for r in raw.rows if raw.cell(r, 0) == match[0])
    out = []
    for i in range(1, n_shares + 1):
        cell = raw.cell(row, i)
        factor = float(frame[(frame["key"] == match[0]) & (frame["column"] == raw.header[i])]["factor"].iloc[0])
        out.append(factor / eff_alt if _ELECTRIC.match(cell) else factor)
    return out


@functools.lru_cache(maxsize=None)
def _tech_table(version: str):
    """``SP-Tech.csv`` of ``version``, raw and in long form (:func:`_factor_frame`), once per process."""
    raw = read_raw_table(check_version(version), "VAUX/SP-Tech.csv")
    return raw, _factor_frame(raw, lambda s: float(_ELECTRIC.match(s).group(1)) if _ELECTRIC.match(s)
                              else parse_float(s))


def _factor_frame(raw, parse):
    """``SP-Tech.csv`` in long form (``key, column, factor``), validated with :class:`FactorTable`."""
    c = Collector()
    rows, index = [], []
    for n, r in zip(raw.numbers, raw.rows):
        for i in range(1, len(raw.header)):
            value = parse(raw.cell(r, i))
            if value is None:
                c.add(raw.file, "factor is a number or N/eff_alt", column=raw.header[i], rows=[n],
                      value=repr(raw.cell(r, i)))
                continue
            rows.append({"key": raw.cell(r, 0), "column": raw.header[i], "factor": float(value)})
            index.append(n)
    frame = pd.DataFrame(rows, index=index, columns=["key", "column", "factor"])
    frame["factor"] = frame["factor"].astype(float)
    return finish_table(frame, FactorTable, raw, c)


def steering_pump_power_w(technologies: str | Sequence[str], group: VehicleGroup, mission: str,
                          source: str = "vehicle") -> float:
    """Mechanical power of the steering pump(s) of a group's mission. [W]

    Parameters
    ----------
    technologies : str or sequence of str
        Technology of each steered axle, first steered axle first (one string = one steered axle).  The
        vecto-3.0.1 tables know one steered axle only.
    group : VehicleGroup
        The vehicle group (selects the ``SP-Table.csv`` row and the table version).
    mission : str
        Mission id.

    Notes
    -----
    P = Σ_axles Σ_shares P_share(group, mission) · factor_share(technology) · percent_share(axle) / 100
    (Regulation (EU) 2017/2400 Annex IX, steering pump: power per share ``U+F``/``B``/``S``, technology
    scaling factors, further steered axles; tables ``SP-Table.csv``, ``SP-Tech.csv``, ``SP-Axles.csv``).
    """
    version = group.version
    mission = aux_mission(mission)
    techs = [technologies] if isinstance(technologies, str) else list(technologies)
    field = "auxiliaries.steering_pump"
    n_shares = 3 if version == "current" else 4
    raw, power = _share_table(version, "VAUX/SP-Table.csv", n_shares, AuxPowerTable, "power_w")
    axles = None
    if version == "current":
        axles = _share_table(version, "VAUX/SP-Axles.csv", 3, PercentTable, "percent")[1]
    if not techs:
        raise InputError(Violation(file=source, column=field, rule="one steering pump technology per steered axle"))
    max_axles = int(axles[0]["key"].str.split("|").str[0].nunique()) if axles is not None else 1
    if len(techs) > max_axles:
        raise InputError(Violation(file=source, column=field, value=f"{len(techs)} steered axles",
                                   rule=f"at most {max_axles} steered axle(s) in the {version} tables"))
    shares = []
    for part in power:
        hit = part[(part["key"].str.split("|").str[0] == group.group) & (part["mission"] == mission)]
        shares.append(float(hit["power_w"].iloc[0]) if not hit.empty else None)
    if any(p is None for p in shares):
        raise InputError(Violation(
            file=raw.file, column=mission, value=f"group {group.group}",
            rule="SP-Table.csv gives the steering pump power of this group in this mission"))
    eff = alternator_efficiency(mission, version)
    total = 0.0
    for k, technology in enumerate(techs):
        factors = _tech_factors(version, technology, eff, n_shares, source, field)
        percent = [100.0] * n_shares
        if axles is not None:
            percent = []
            for part in axles:
                hit = part[(part["key"].str.split("|").str[0] == str(k + 1)) & (part["column"] == mission)]
                percent.append(float(hit["percent"].iloc[0]) if not hit.empty else 0.0)
        total += sum(p * f * q / 100.0 for p, f, q in zip(shares, factors, percent))
    return total


# ---------------------------------------------------------------------------------------------- all


@dataclass(frozen=True)
class AuxiliaryPowers:
    """Declaration-mode auxiliary powers of one mission (crankshaft, W) and the electric system's detail."""

    mission: str
    fan_w: float
    steering_pump_w: float
    electric_system: ElectricSystemPower
    pneumatic_system_w: float
    hvac_w: float

    @property
    def electric_system_w(self) -> float:
        return self.electric_system.mechanical_w

    @property
    def total_w(self) -> float:
        return self.fan_w + self.steering_pump_w + self.electric_system_w + self.pneumatic_system_w + self.hvac_w

    def as_dict(self) -> dict[str, float]:
        return {"fan_w": self.fan_w, "steering_pump_w": self.steering_pump_w,
                "electric_system_w": self.electric_system_w, "pneumatic_system_w": self.pneumatic_system_w,
                "hvac_w": self.hvac_w}


def auxiliary_powers(group: VehicleGroup, mission: str, technologies: Mapping[str, object],
                     source: str = "vehicle") -> AuxiliaryPowers:
    """All declaration-mode auxiliary powers of a mission from the declared technologies.

    ``technologies`` keys: ``fan``, ``steering_pump`` (str or one per steered axle), ``electric_system``
    (current: str; vecto-3.0.1: list of added technologies, may be empty), ``pneumatic_system`` (current;
    vecto-3.0.1 ``Default``), ``hvac`` (``Default``).  Missing keys raise, naming them.
    """
    group.mission(mission)
    version = group.version
    need = ["fan", "steering_pump", "electric_system"] + (["pneumatic_system"] if version == "current" else [])
    missing = [k for k in need if k not in technologies]
    if missing:
        raise InputError([Violation(file=source, column=f"auxiliaries.{k}", rule="technology is declared")
                          for k in missing])
    return AuxiliaryPowers(
        mission=mission,
        fan_w=fan_power_w(str(technologies["fan"]), mission, version, source),
        steering_pump_w=steering_pump_power_w(technologies["steering_pump"], group, mission, source),
        electric_system=electric_system_power(technologies["electric_system"], mission, version, source),
        pneumatic_system_w=pneumatic_system_power_w(
            mission, technologies.get("pneumatic_system"), group, version, source),
        hvac_w=hvac_power_w(group, mission, str(technologies.get("hvac", DEFAULT_TECHNOLOGY)), source),
    )
