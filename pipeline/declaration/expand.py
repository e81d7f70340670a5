"""Expansion of a declaration-mode vehicle into the runs the simulation drives.

A declaration-mode ``vehicles/<id>.yaml`` (``schemas/vehicle-declaration.schema.yaml``) holds declared data
only.  :func:`expand_declaration` takes every decision the method fixes from it, with the regulation tables
of its ``table_version`` (Regulation (EU) 2017/2400 Annex I and IX; VECTO manual
``2-calculation-modes/declaration.md``: "all input parameters that are not user-defined in official
certification are ... automatically defined by VECTO during calculation"):

* vehicle group and its missions (:func:`pipeline.declaration.vehicle_group`), each on its mission cycle
  (package data, :func:`pipeline.declaration.tables.mission_cycle_path`);
* per mission the loadings (:func:`pipeline.declaration.mission_loadings`): payload, standard body and
  trailer masses, the trailers' CdxA increment (added to the declared CdxA; manual ``F_VEH-Editor.md``:
  "the given c_d x A value is increased by a fixed amount depending on the trailer used");
* the declaration cross-wind correction (manual ``Vehicle_CrossWindCorrection.md``, "Speed dependent
  correction (Declaration Mode)") with the configuration of the mission's segment-table cell
  (``RigidSolo``, ``RigidTrailer``, ``TractorSemitrailer``) and the group's standard height (current
  tables; vecto-3.0.1: 4 m, :data:`VECTO_301_VEHICLE_HEIGHT_M`);
* the axle load shares of the mission (segment table, truck axles and trailer units); the standard trailers'
  axles carry their share in equal parts;
* the generic auxiliary powers of the declared technologies per mission
  (:func:`pipeline.declaration.auxiliary_powers`), applied as constant crankshaft powers (manual
  ``Auxiliaries.md``);
* the declaration driver: acceleration limits of the group's ``.vacc`` file (``VACC/Truck.vacc``),
  look-ahead coasting (current: the decision-factor model with its defaults, ``Driver_LAC.md``;
  vecto-3.0.1: the fixed-deceleration trigger -0.5 m/s² from 50 km/h that VECTO 3.0.1 job files give),
  overspeed 5 km/h above the target from 50 km/h (``Driver_OverspeedEcoRoll.md``), eco-roll and engine
  stop/start only where declared as ADAS (current tables);
* the launch gear (``shift.start_gear_model``): the start-gear rule at every launch (current tables) or VECTO
  3.0.1's launch gear (vecto-3.0.1, :func:`pipeline.sim.kernel.launch_gear`);
* the 0.5 s time step and the 90 km/h speed limiter of N3 lorries (Council Directive 92/6/EEC as amended).

Each run's vehicle settings are an engineering-mode vehicle dict (``schemas/vehicle.schema.yaml``, defaults
filled) with exactly one mission and one loading, so the simulation consumes a declaration run as any other
run.  The function is pure: the same file and tables give the same runs.  Every problem of the declared
data is raised at once as :class:`~pipeline.errors.InputError` naming the vehicle file, the field and the
rule (no group for category/axles/mass, a technology not in its table, a payload above the permissible
masses, a mission cycle the package does not ship).
"""
from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from pipeline.errors import InputError, Violation

from .auxiliaries import AuxiliaryPowers, auxiliary_powers
from .groups import SUBGROUP_GROUPS, MissionProfileWeights, VehicleGroup, mission_profile_weights, vehicle_group
from .loadings import Loading, mission_loadings
from .tables import DEFAULT_VERSION, mission_cycle_path, read_raw_table, table_path

#: Vehicle categories of the vehicle file and their segment-table names.
CATEGORY_TABLE_NAMES = {"rigid-truck": "RigidTruck", "tractor": "Tractor"}
#: Cross-wind correction mode of the engineering vehicle settings per table version.
CROSS_WIND_MODE = {"current": "vecto-speed-dependent", "vecto-3.0.1": "vecto-3.0.1-speed-dependent"}
#: Vehicle height of the cross-wind correction with the vecto-3.0.1 tables, whose segment table gives no
#: height: the standard height of the heavy lorry groups of the current table. [m]
VECTO_301_VEHICLE_HEIGHT_M = 4.0
#: Maximum vehicle speed of declaration runs: speed limiter of N3 lorries, Council Directive 92/6/EEC as
#: amended by 2002/85/EC. [km/h]
DECLARATION_MAX_SPEED_KMH = 90.0
#: Time step of declaration runs (the simulation's default, VECTO's 0.5 s). [s]
DECLARATION_TIME_STEP_S = 0.5
#: Overspeed settings of the declaration driver (manual ``Driver_OverspeedEcoRoll.md``). [km/h]
OVERSPEED_MIN_SPEED_KMH = 50.0
ALLOWED_OVERSPEED_KMH = 5.0
UNDERSPEED_KMH = 5.0
#: Look-ahead coasting of vecto-3.0.1 declaration jobs (the job files' ``LAC`` block: ``Dec`` -0.5 m/s²,
#: ``MinSpeed`` 50 km/h).
LAC_301_DECELERATION_M_PER_S2 = -0.5
#: Launch-gear semantics of the declaration runs (``shift.start_gear_model``): VECTO 3.0.1's launch gear with
#: the vecto-3.0.1 tables, the start-gear rule at every launch with the current ones.
START_GEAR_MODEL = {"current": "vecto", "vecto-3.0.1": "vecto-3.0.1"}
LAC_MIN_SPEED_KMH = 50.0
#: Tyres of the standard trailers' axles.  The tables give their dimension (``Body_Trailers_Weights.csv``
#: ``Wheels``) but no rolling resistance: this package takes RRC_ISO 0.0055 and an ISO test load of 37 500 N
#: per tyre, single tyres (an assumption, listed in docs/declaration-mode.md); the wheel inertia is the
#: dimension's in VECTO 3.0.1's ``Wheels.csv`` (per wheel, two wheels per axle).
TRAILER_RRC_ISO = 0.0055
TRAILER_FZ_ISO_N = 37500.0
#: Tyre dimension of VECTO 3.0.1 trailers (its tables name none): the semitrailer's of the current table.
TRAILER_301_TYRE = "385/65 R22.5"

#: Mission-profile id (WHTC weighting, docs/architecture.md) of each table mission id.
MISSION_PROFILES = {
    "long_haul": "long-haul", "long_haul_ems": "long-haul", "regional_delivery": "regional-delivery",
    "regional_delivery_ems": "regional-delivery", "urban_delivery": "urban-delivery",
    "municipal_utility": "municipal-utility", "construction": "construction",
}


def mission_name(mission_id: str) -> str:
    """Workflow name of a table mission id (``long_haul_ems`` -> ``long-haul-ems``)."""
    return mission_id.replace("_", "-")


def cycle_name(cycle_file: str, version: str) -> str:
    """Id of a mission cycle in the workflow: ``decl-<version>-<file stem>``, e.g. ``decl-current-LongHaul``."""
    return f"decl-{version.replace('.', '-')}-{Path(cycle_file).stem}"


@dataclass(frozen=True)
class DeclarationRun:
    """One mission × loading of a declaration and the engineering vehicle settings that simulate it."""

    mission: str
    mission_id: str
    mission_profile: str
    cycle: str
    cycle_file: str
    loading: Loading
    auxiliaries: AuxiliaryPowers
    vehicle: dict

    @property
    def loading_name(self) -> str:
        return self.loading.loading

    def settings_sha256(self) -> str:
        """SHA-256 of the run's vehicle settings as canonical JSON (sorted keys): what the simulation got."""
        text = json.dumps(self.vehicle, sort_keys=True, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class DeclarationPlan:
    """Everything the method decides for one declaration-mode vehicle."""

    source: str
    version: str
    declared: dict
    group: VehicleGroup
    runs: tuple[DeclarationRun, ...]
    cycle_files: Mapping[str, Path]
    tables: tuple[str, ...]

    def run(self, mission: str, loading: str) -> DeclarationRun:
        for r in self.runs:
            if r.mission == mission and r.loading_name == loading:
                return r
        raise KeyError((mission, loading))

    def run_keys(self) -> list[tuple[str, str]]:
        return [(r.mission, r.loading_name) for r in self.runs]

    def table_paths(self) -> dict[str, Path]:
        """Tables the decisions read (relative name -> shipped file)."""
        return {name: table_path(self.version, name) for name in self.tables}

    def engineering_vehicle(self) -> dict:
        """One engineering vehicle dict with every mission of the plan (for checks that want the whole run
        set, e.g. the WHTC profiles and cycles): the first run's settings, all missions and loadings."""
        base = copy.deepcopy(self.runs[0].vehicle)
        missions: dict[str, dict] = {}
        loadings: dict[str, float] = {}
        for r in self.runs:
            m = missions.setdefault(r.mission, {"name": r.mission, "cycle": r.cycle,
                                                "mission_profile": r.mission_profile, "loadings": []})
            m["loadings"].append(r.loading_name)
            loadings.setdefault(r.loading_name, r.loading.payload_kg)
        base["missions"] = list(missions.values())
        base["loadings"] = loadings
        return base


def _source_columns(err: InputError, source: str) -> list[Violation]:
    """Violations of the library functions with the vehicle file's field names."""
    rename = {"vehicle_category": "category", "tpmlm_t": "tpmlm_kg"}
    return [dataclasses.replace(v, column=rename.get(v.column, v.column)) if v.file == source else v
            for v in err.violations]


def _vacc(version: str, name: str) -> list[list[float]]:
    """Acceleration limits ``[[v_kmh, acc, dec], ...]`` of a ``.vacc`` file of the tables (``VACC/<name>``)."""
    raw = read_raw_table(version, f"VACC/{name}")
    return [[float(raw.cell(r, 0)), float(raw.cell(r, 1)), float(raw.cell(r, 2))] for r in raw.rows]


def _wheel_inertia_301(tyre: str) -> float:
    """Inertia of one wheel of a tyre dimension (VECTO 3.0.1 ``Wheels.csv``), 0 when not listed. [kg m²]"""
    raw = read_raw_table("vecto-3.0.1", "Wheels.csv")
    for r in raw.rows:
        if " ".join(raw.cell(r, 0).split()) == " ".join(tyre.split()):
            return float(raw.cell(r, 1))
    return 0.0


def _axles(declared: Mapping, group: VehicleGroup, loading: Loading, source: str) -> list[dict]:
    spec = group.mission(loading.mission)
    truck = list(declared["axles"])
    shares = spec.truck_axle_load_shares
    if len(shares) != len(truck):
        raise InputError(Violation(
            file=source, column="axles", value=f"{len(truck)} axles",
            rule=f"one axle per truck axle load share of group {group.group} {loading.mission} "
                 f"({len(shares)} in {group.table_file} row {group.table_row})"))
    out = []
    for ax, share in zip(truck, shares):
        a = {k: v for k, v in ax.items()}
        a["load_share"] = float(share)
        out.append(a)
    units = loading.trailers
    if group.version == "current":
        counts = [u.axle_count for u in units]
        tyres = [u.wheels or TRAILER_301_TYRE for u in units]
        names = [u.name for u in units]
    else:
        counts = list(spec.trailer_axle_counts)
        tyres = [TRAILER_301_TYRE] * len(counts)
        names = ["trailer"] * len(counts)
    for share, n, tyre, name in zip(spec.trailer_load_shares, counts, tyres, names):
        for _ in range(max(int(n), 1)):
            out.append({"rrc_iso": TRAILER_RRC_ISO, "fz_iso_n": TRAILER_FZ_ISO_N, "load_share": float(share) / max(n, 1),
                        "twin_tyres": False, "wheel_inertia_kgm2": 2.0 * _wheel_inertia_301(tyre),
                        "tyre": f"{tyre} (standard {name})"})
    total = sum(a["load_share"] for a in out)
    # the table's shares sum to 100 %; renormalise the last digit of rounding only
    if abs(total - 1.0) > 1e-3:
        raise InputError(Violation(
            file=group.table_file, rows=(group.table_row,), column=f"axle load shares {loading.mission}",
            rule="truck and trailer axle load shares sum to 100 %", value=f"{100 * total:g} %"))
    return out


def _driver(version: str, group: VehicleGroup, adas: Mapping) -> dict:
    acc = _vacc(version, group.vacc_file or "Truck.vacc")
    if version == "current":
        lac = {"enabled": True, "model": "decision-factor", "min_speed_kmh": LAC_MIN_SPEED_KMH}
    else:
        lac = {"enabled": True, "model": "fixed-deceleration", "deceleration_m_per_s2": LAC_301_DECELERATION_M_PER_S2,
               "min_speed_kmh": LAC_MIN_SPEED_KMH}
    return {
        "acceleration_limits": acc,
        "look_ahead_coasting": lac,
        "overspeed": {"mode": "eco-roll" if adas.get("eco_roll") else "overspeed",
                      "min_speed_kmh": OVERSPEED_MIN_SPEED_KMH, "allowed_overspeed_kmh": ALLOWED_OVERSPEED_KMH,
                      "underspeed_kmh": UNDERSPEED_KMH},
        "stop_start": {"enabled": bool(adas.get("engine_stop_start", False))},
    }


def _aux_list(p: AuxiliaryPowers) -> list[dict]:
    """The generic auxiliary powers as constant crankshaft loads (electric system: electric power divided by
    the generic alternator efficiency)."""
    return [
        {"type": "constant", "name": "fan", "power_w": p.fan_w},
        {"type": "constant", "name": "steering-pump", "power_w": p.steering_pump_w},
        {"type": "constant", "name": "hvac", "power_w": p.hvac_w},
        {"type": "constant", "name": "electric-system", "power_w": p.electric_system_w},
        {"type": "constant", "name": "pneumatic-system", "power_w": p.pneumatic_system_w},
    ]


#: Tables every declaration reads, per version (the VAUX tables of the auxiliaries, the segment table,
#: payload/body tables where the version has them, the driver's acceleration limits).
_TABLES_USED = {
    "current": ("SegmentTable.csv", "Payloads.csv", "Body_Trailers_Weights.csv", "CO2Standards/MissionProfileWeights.csv",
                "VACC/Truck.vacc", "VAUX/Fan-Tech.csv", "VAUX/SP-Table.csv", "VAUX/SP-Tech.csv", "VAUX/SP-Axles.csv",
                "VAUX/ES-Tech.csv", "VAUX/ALT-Tech.csv", "VAUX/PS-Table.csv", "VAUX/HVAC-Table.csv"),
    "vecto-3.0.1": ("SegmentTable.csv", "ReferencePayload.csv", "VACC/Truck.vacc", "VCDV/parameters.csv",
                    "Wheels.csv", "VAUX/Fan-Tech.csv", "VAUX/SP-Table.csv", "VAUX/SP-Tech.csv", "VAUX/ES-Tech.csv",
                    "VAUX/ALT-Tech.csv", "VAUX/PS-Table.csv", "VAUX/HVAC-Table.csv"),
}


def expand_declaration(declared: Mapping[str, Any], source: str = "vehicle") -> DeclarationPlan:
    """Runs of a declaration-mode vehicle (see the module docstring).

    Parameters
    ----------
    declared : mapping
        Validated declaration-mode vehicle file (``pipeline.io.readers.read_vehicle_yaml``).
    source : str
        The vehicle file, named in every message.

    Returns
    -------
    DeclarationPlan
        Group, one :class:`DeclarationRun` per mission × loading (table order of missions; loadings low,
        reference - vecto-3.0.1: empty, reference, full), the mission-cycle files and the tables read.

    Raises
    ------
    InputError
        Every problem of the declared data at once (file, field, rule).
    """
    from pipeline.io.yamlschema import fill_defaults, json_schema, validate_yaml

    version = str(declared.get("table_version", DEFAULT_VERSION))
    category = CATEGORY_TABLE_NAMES.get(str(declared.get("category")), str(declared.get("category")))
    try:
        group = vehicle_group(category, str(declared["axle_configuration"]), float(declared["tpmlm_kg"]) / 1000.0,
                              version=version, source=source)
    except InputError as err:
        raise InputError(_source_columns(err, source), context="declaration")
    problems: list[Violation] = []
    adas = dict(declared.get("adas") or {})
    if version != "current" and any(adas.values()):
        problems.append(Violation(file=source, column="adas", value=", ".join(k for k, v in adas.items() if v),
                                  rule=f"ADAS are declared with the current tables only (table_version {version})"))
    if version == "current" and group.group in SUBGROUP_GROUPS and "sleeper_cab" not in declared:
        problems.append(Violation(file=source, column="sleeper_cab", rule=f"sleeper_cab is given (true/false): group "
                                  f"{group.group} splits into weighting sub-groups by cab type"))
    techs = dict(declared.get("auxiliaries") or {})
    runs: list[DeclarationRun] = []
    cycle_files: dict[str, Path] = {}
    height = group.vehicle_height_m if version == "current" else VECTO_301_VEHICLE_HEIGHT_M
    driver = _driver(version, group, adas)
    schema = json_schema("vehicle")
    for spec in group.missions:
        try:
            cycle_path = mission_cycle_path(version, spec.cycle, source)
            loadings = mission_loadings(group, spec.mission, float(declared["curb_mass_kg"]), source)
            aux = auxiliary_powers(group, spec.mission, techs, source)
        except InputError as err:
            problems.extend(v for v in _source_columns(err, source) if v not in problems)
            continue
        cyc = cycle_name(spec.cycle, version)
        cycle_files[cyc] = cycle_path
        for ld in loadings:
            try:
                axles = _axles(declared, group, ld, source)
            except InputError as err:
                problems.extend(v for v in err.violations if v not in problems)
                continue
            name = mission_name(spec.mission)
            veh = {
                "mode": "engineering",
                "name": declared.get("name", Path(source).stem),
                "synthetic": bool(declared.get("synthetic", False)),
                "category": declared["category"],
                "curb_mass_kg": float(declared["curb_mass_kg"]),
                "body_trailer_mass_kg": float(ld.body_trailer_mass_kg),
                "loadings": {ld.loading: float(ld.payload_kg)},
                "cda_m2": float(declared["cda_m2"]) + float(ld.delta_cdxa_m2 or 0.0),
                "cross_wind_correction": CROSS_WIND_MODE[version],
                "cross_wind_configuration": spec.cross_wind_correction,
                "vehicle_height_m": float(height),
                "dynamic_wheel_radius_m": float(declared["dynamic_wheel_radius_m"]),
                "max_speed_kmh": DECLARATION_MAX_SPEED_KMH,
                "axles": axles,
                "engine": declared["engine"],
                "gearbox": declared["gearbox"],
                "auxiliaries": _aux_list(aux),
                "driver": copy.deepcopy(driver),
                "missions": [{"name": name, "cycle": cyc, "mission_profile": MISSION_PROFILES[spec.mission],
                              "loadings": [ld.loading]}],
                "simulation": {"time_step_s": DECLARATION_TIME_STEP_S},
            }
            for key in ("axle_ratio", "retarder", "shift"):
                if key in declared:
                    veh[key] = copy.deepcopy(declared[key])
            veh.setdefault("shift", {})["start_gear_model"] = START_GEAR_MODEL[version]
            bad = validate_yaml(veh, schema, f"{source} ({name} {ld.loading}, expanded)")
            if bad:
                problems.extend(bad)
                continue
            runs.append(DeclarationRun(name, spec.mission, MISSION_PROFILES[spec.mission], cyc, spec.cycle, ld, aux,
                                       fill_defaults(veh, schema)))
    if problems:
        raise InputError(problems, context="declaration")
    tables = tuple(t for t in _TABLES_USED[version])
    return DeclarationPlan(source, version, dict(declared), group, tuple(runs), cycle_files, tables)


def declaration_weights(plan: DeclarationPlan, engine_rated_power_kw: float | None) -> MissionProfileWeights | None:
    """The regulation's mission-profile weights of the plan's vehicle (None for vecto-3.0.1, which has none).

    The weights are the table row as it stands (:func:`pipeline.declaration.mission_profile_weights`),
    keyed by the plan's mission names; never renormalised.
    """
    if plan.version != "current":
        return None
    w = mission_profile_weights(plan.group, plan.declared.get("sleeper_cab"), engine_rated_power_kw, plan.source)
    return MissionProfileWeights(w.weighting_group,
                                 {(mission_name(m), ld): v for (m, ld), v in w.weights.items()})
