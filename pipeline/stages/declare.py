"""Declaration record of a vehicle (subcommand ``declare``).

``python -m pipeline declare --vehicle V.yaml --summary summary.parquet --whtc-by-mission P
[--whtc-correction P] --artifact P [--artifact P ...] [--weights weights.json] [--weighting-group G]
[--renormalise] --out results/declarations/<vehicle>.json``

The record (schema ``schemas/declaration.schema.json``) holds the vehicle and component identifiers, the
SHA-256 of every raw input file behind it (walked back through the provenance of each artifact,
:func:`pipeline.report.chain.walk_provenance`), package version and code hash, the results per mission ×
loading, the mission-profile-weighted CO2, the WHTC factors used and the checks with pass/fail.  It is
deterministic: floats rounded to :data:`SIGNIFICANT_DIGITS` significant digits, keys sorted, no time stamps,
paths as given on the command line.

Mission-profile weighting
-------------------------
Each simulated (mission, loading) gets a weight w; the weights sum to 1 over the simulated set and

- weighted CO2 [g/km]   = Σ w·CO2_km
- weighted CO2 [g/tkm]  = Σ w·CO2_km / Σ w·payload_t

i.e. CO2 and payload are weighted *separately* with the same factors and then divided (the declared
g/tkm of the HDV CO2 standards, Regulation (EU) 2019/1242 Annex I with the mission-profile weighting
factors of its Table; not the weighted mean of the per-profile g/tkm values).

Default weights are the mission-profile weighting factors of Regulation (EU) 2019/1242 (Annex I) as VECTO
ships them (``Declaration/CO2Standards/MissionProfileWeights.csv``), :data:`MISSION_PROFILE_WEIGHTS`, for
the vehicle's weighting group (``--weighting-group``, default by category in
:data:`DEFAULT_WEIGHTING_GROUP`).  The table's two loadings per mission, *low* and *reference*, apply to
vehicle loadings named ``low`` and ``reference``; any other loading (``empty``, ``full``, explicit ids)
has weight 0 under the defaults.  Because an example vehicle rarely simulates exactly the table's
mission × loading set, the default weights are renormalised over the simulated set; the record says so
(``weighting.renormalised``) and keeps the table sum before renormalisation.  User weights (``--weights``,
JSON list of ``{mission, loading, weight}``) must sum to 1 over the simulated set (tolerance
:data:`WEIGHT_SUM_TOLERANCE`), unless ``--renormalise`` is given, which is then recorded the same way.
An empty list (the workflow's "no weights configured for this vehicle") means the defaults.

Engineering runs
----------------
A record is a declaration (``run_type: declaration``, ``declared_value: true``) only when the simulation can
give a declared value.  It is an engineering run (``run_type: engineering``, ``declared_value: false``, the
weighted figures ``null``, the reasons in ``run_type_reasons``) when the default weights give every simulated
mission × loading zero weight (e.g. an imported VECTO engineering job with one cycle that the vehicle's
weighting group does not weigh) or when the simulation used the raw WHTC correction factors (a declaration
uses the declared ones, :data:`DECLARATION_WHTC_FACTOR`).  The per-run results are recorded either way.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np
import pandas as pd

from .. import __version__
from ..errors import InputError, Violation, file_violation
from ..provenance import module_source_hash, read_artifact, sha256_file, write_text_atomic
from ..report.chain import norm_path, walk_provenance
from ..models.fuel import consumption_per_100km, fuel_record
from .variants import load_vehicle

CODE_MODULES = ("pipeline.stages.declare", "pipeline.stages.variants", "pipeline.report.chain",
                "pipeline.provenance", "pipeline.models.fuel", "pipeline.declaration.expand")
DECLARATION_VERSION = 1
SIGNIFICANT_DIGITS = 10
WEIGHT_SUM_TOLERANCE = 1e-6
#: Energy balance closure limit (0.5 % of the positive engine work).
ENERGY_BALANCE_LIMIT = 0.005
#: The summary's energy terms the engine's work supplies (``docs/simulation.md``, summary columns): the road
#: loads, brakes, drivetrain losses, auxiliaries and, with components, their crank energy ``e_components_kwh``.
#: The other ``e_*_kwh`` columns stay out: the components' own ``e_<name>_*`` and ``e_whr_*`` columns break
#: ``e_components_kwh`` down (counting them too would count that energy twice), and ``e_aux_ice_off_kwh`` is
#: auxiliary energy drawn while the engine is off (stop/start phases), supplied by the battery.
ENERGY_BALANCE_TERMS = ("e_air_kwh", "e_roll_kwh", "e_grad_kwh", "e_inertia_kwh", "e_brake_kwh",
                        "e_gbx_axl_loss_kwh", "e_ret_loss_kwh", "e_clutch_loss_kwh", "e_aux_kwh", "e_components_kwh")

#: Columns of ``summary.parquet`` the declaration needs.
SUMMARY_REQUIRED = (
    "mission", "loading", "total_mass_kg", "loading_kg", "time_s", "distance_km", "speed_kmh",
    "fc_g_per_h", "fc_g_per_km", "fc_l_per_100km", "fc_l_per_100tkm", "co2_g_per_km", "co2_g_per_tkm",
    "e_air_kwh", "e_roll_kwh", "e_grad_kwh", "e_inertia_kwh", "e_brake_kwh", "e_gbx_axl_loss_kwh",
    "e_ret_loss_kwh", "e_clutch_loss_kwh", "e_aux_kwh", "e_fcmap_pos_kwh", "e_fcmap_neg_kwh",
)
WHTC_BY_MISSION_REQUIRED = ("mission", "correction_factor", "engine_electric_power_kw")
WHTC_CORRECTION_REQUIRED = ("subcycle", "measured_fuel_g", "interpolated_fuel_g", "correction_factor")

#: Mission-profile weighting factors [-] per weighting group: {group: {(mission profile, loading): w}}.
#: Source: Regulation (EU) 2019/1242, Annex I (weighting of mission profiles and loadings), as shipped with
#: VECTO in ``VectoCore/Resources/Declaration/CO2Standards/MissionProfileWeights.csv`` (columns "a/b" =
#: low loading / reference loading).  The table's EMS columns (European Modular System combinations) are
#: omitted: every one of them is 0 there.  Verified against the reference file by
#: ``tests/report/test_declare.py``.
_LOW, _REF = "low", "reference"


def _w(**missions: tuple[float, float]) -> dict[tuple[str, str], float]:
    names = {"lh": "long-haul", "rd": "regional-delivery", "ud": "urban-delivery", "mu": "municipal-utility",
             "co": "construction"}
    out = {}
    for key, (low, ref) in missions.items():
        out[(names[key], _LOW)] = low
        out[(names[key], _REF)] = ref
    return out


MISSION_PROFILE_WEIGHTS: dict[str, dict[tuple[str, str], float]] = {
    **{g: _w(rd=(0.25, 0.25), ud=(0.25, 0.25))
       for g in ("ML2r", "ML2van", "ML3r", "ML3van", "ML4r", "ML4van")},
    "1s": _w(rd=(0.1, 0.4), ud=(0.15, 0.35)),
    "1": _w(rd=(0.1, 0.4), ud=(0.15, 0.35)),
    "2": _w(lh=(0.06, 0.14), rd=(0.06, 0.24), ud=(0.15, 0.35)),
    "3": _w(rd=(0.1, 0.4), ud=(0.15, 0.35)),
    "4-UD": _w(ud=(0.5, 0.5)),
    "4-RD": _w(lh=(0.05, 0.05), rd=(0.45, 0.45)),
    "4-LH": _w(lh=(0.45, 0.45), rd=(0.05, 0.05)),
    **{g: _w(lh=(0.03, 0.07), rd=(0.27, 0.63)) for g in ("5-RD", "9-RD", "10-RD")},
    **{g: _w(lh=(0.27, 0.63), rd=(0.03, 0.07)) for g in ("5-LH", "9-LH", "10-LH")},
    "11": _w(lh=(0.01, 0.02), rd=(0.11, 0.25), mu=(0.08, 0.19), co=(0.09, 0.25)),
    "12": _w(lh=(0.16, 0.36), rd=(0.03, 0.07), co=(0.11, 0.27)),
    "16": _w(co=(0.30, 0.70)),
}
MISSION_PROFILE_WEIGHTS_SOURCE = (
    "Regulation (EU) 2019/1242 Annex I mission-profile weighting factors, as in VECTO "
    "Declaration/CO2Standards/MissionProfileWeights.csv (low/reference loading)"
)

#: Default weighting group per vehicle category (override with ``--weighting-group``): a 4x2 tractor is
#: VECTO group 5 (long-haul sub-group 5-LH, sleeper cab), a 4x2 rigid lorry above 16 t group 4 (4-RD).
#: Categories without an entry (buses, coaches, vans) need ``--weighting-group`` or ``--weights``.
DEFAULT_WEIGHTING_GROUP = {"tractor": "5-LH", "rigid-truck": "4-RD"}

WEIGHTED_DEFINITION = (
    "co2_g_per_km = sum(w * co2_g_per_km); co2_g_per_tkm = sum(w * co2_g_per_km) / sum(w * payload_t): "
    "CO2 and payload weighted separately with the same mission-profile weights "
    "(Regulation (EU) 2019/1242 Annex I)"
)


# ------------------------------------------------------------------------------------------------
# Small pure helpers


def round_sig(x: float, digits: int = SIGNIFICANT_DIGITS) -> float | None:
    """``x`` rounded to ``digits`` significant digits; non-finite values become ``None`` (JSON null)."""
    if x is None:
        return None
    x = float(x)
    if not math.isfinite(x):
        return None
    if x == 0.0:
        return 0.0
    return float(f"{x:.{digits}g}")


def rounded(obj: Any, digits: int = SIGNIFICANT_DIGITS) -> Any:
    """Recursively round every float of a JSON-like structure (numpy scalars converted)."""
    if isinstance(obj, Mapping):
        return {str(k): rounded(v, digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [rounded(v, digits) for v in obj]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return round_sig(float(obj), digits)
    return obj


def dumps_record(record: Mapping) -> str:
    """The canonical JSON text of a record (sorted keys, 2-space indent, trailing newline)."""
    return json.dumps(rounded(record), sort_keys=True, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def weighted_co2(rows: Iterable[Mapping[str, float]]) -> dict[str, float | None]:
    """Mission-profile-weighted CO2 and FC.

    Parameters
    ----------
    rows : iterable of mapping
        Each with ``weight`` [-], ``co2_g_per_km`` [g/km], ``fc_g_per_km`` [g/km], ``payload_kg`` [kg].

    Returns
    -------
    dict
        ``co2_g_per_km`` = Σ w·CO2_km; ``co2_g_per_tkm`` = Σ w·CO2_km / Σ w·payload_t (``None`` when the
        weighted payload is 0); ``fc_g_per_km`` = Σ w·FC_km; ``payload_t`` = Σ w·payload_t; ``weight_sum``.
        Source: Regulation (EU) 2019/1242 Annex I (CO2 and payload weighted separately).

    >>> weighted_co2([{"weight": 0.5, "co2_g_per_km": 800.0, "fc_g_per_km": 250.0, "payload_kg": 2000.0},
    ...               {"weight": 0.5, "co2_g_per_km": 1000.0, "fc_g_per_km": 300.0, "payload_kg": 18000.0}])
    {'co2_g_per_km': 900.0, 'co2_g_per_tkm': 90.0, 'fc_g_per_km': 275.0, 'payload_t': 10.0, 'weight_sum': 1.0}
    """
    rows = list(rows)
    w = np.array([float(r["weight"]) for r in rows])
    co2 = np.array([float(r["co2_g_per_km"]) for r in rows])
    fc = np.array([float(r["fc_g_per_km"]) for r in rows])
    payload_t = np.array([float(r["payload_kg"]) / 1000.0 for r in rows])
    co2_km = float(np.sum(w * co2))
    pl = float(np.sum(w * payload_t))
    return {
        "co2_g_per_km": co2_km,
        "co2_g_per_tkm": co2_km / pl if pl > 0 else None,
        "fc_g_per_km": float(np.sum(w * fc)),
        "payload_t": pl,
        "weight_sum": float(np.sum(w)),
    }


def _read_json(p: Path):
    """Parsed JSON file ``p``; a missing file or bad JSON raises :class:`InputError` (with the line)."""
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise file_violation(p, "file exists")
    except json.JSONDecodeError as err:
        raise InputError(Violation(file=str(p), rule="valid JSON", rows=(err.lineno,), value=err.msg))


def read_weights_file(path: str | Path) -> tuple[list[dict], str | None]:
    """User weights: JSON list of ``{mission, loading, weight}`` or ``{"weights": [...], "source": "..."}``."""
    p = Path(path)
    data = _read_json(p)
    source = None
    if isinstance(data, dict):
        source = data.get("source")
        data = data.get("weights")
    if not isinstance(data, list):
        raise InputError(Violation(file=str(p), rule="a list of {mission, loading, weight} (or {'weights': [...]})"))
    problems, out, seen = [], [], set()
    for i, item in enumerate(data):
        col = f"[{i}]"
        if not isinstance(item, dict) or set(item) - {"mission", "loading", "weight"} or \
                not {"mission", "loading", "weight"} <= set(item):
            problems.append(Violation(file=str(p), column=col, rule="object with exactly mission, loading, weight",
                                      value=str(item)[:80]))
            continue
        w = item["weight"]
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) or not 0 <= w <= 1:
            problems.append(Violation(file=str(p), column=f"{col}.weight", rule="0 <= weight <= 1", value=str(w)))
            continue
        key = (str(item["mission"]), str(item["loading"]))
        if key in seen:
            problems.append(Violation(file=str(p), column=col, rule="one weight per (mission, loading)",
                                      value=f"{key[0]}/{key[1]}"))
            continue
        seen.add(key)
        out.append({"mission": key[0], "loading": key[1], "weight": float(w)})
    if problems:
        raise InputError(problems)
    return out, source


def resolve_weights(
    runs: list[tuple[str, str, str]],
    vehicle: Mapping,
    vehicle_path: str,
    user_weights: list[dict] | None = None,
    user_source: str | None = None,
    weights_path: str | None = None,
    weighting_group: str | None = None,
    renormalise: bool = False,
) -> tuple[dict[tuple[str, str], float], dict]:
    """Weight of each simulated (mission, loading) and the record of how it was obtained.

    Parameters
    ----------
    runs : list of (mission, mission_profile, loading)
        The simulated set.
    vehicle : mapping
        Vehicle data (for the category and the mission names).
    user_weights : list of dict, optional
        ``{mission, loading, weight}`` (mission = vehicle mission name).  When given (non-empty), they must
        sum to 1 over the simulated set unless ``renormalise``; ``None`` or ``[]`` selects the defaults.
    weighting_group : str, optional
        Group of :data:`MISSION_PROFILE_WEIGHTS` for the defaults.

    Returns
    -------
    weights : dict
        (mission, loading) -> w [-], summing to 1.
    record : dict
        ``source``, ``reference``, ``weighting_group``, ``renormalised``, ``weight_sum_before_renormalisation``,
        ``weights`` (list with the given/table weight and the weight used).
    """
    keys = [(m, l) for m, _, l in runs]
    problems: list[Violation] = []
    given: dict[tuple[str, str], float] = {}
    if user_weights:
        src = weights_path or "--weights"
        missions = {m["name"] for m in vehicle.get("missions", [])}
        for item in user_weights:
            key = (item["mission"], item["loading"])
            if item["mission"] not in missions:
                problems.append(Violation(file=src, column="mission", rule="a mission of the vehicle",
                                          value=item["mission"]))
            elif key not in keys and item["weight"] > 0:
                problems.append(Violation(file=src, column="loading",
                                          rule="weighted (mission, loading) is simulated for the vehicle",
                                          value=f"{key[0]}/{key[1]}"))
            given[key] = item["weight"]
        record = {"source": "user", "reference": user_source or f"weights file {norm_path(src)}",
                  "weighting_group": None}
        allow_renorm = renormalise
    else:
        category = vehicle.get("category")
        group = weighting_group or DEFAULT_WEIGHTING_GROUP.get(category)
        if group is None:
            raise InputError(Violation(
                file=vehicle_path, column="category",
                rule="a default weighting group exists for the category (else give --weighting-group or --weights)",
                value=str(category)))
        if group not in MISSION_PROFILE_WEIGHTS:
            raise InputError(Violation(file="--weighting-group", rule="one of " + ", ".join(MISSION_PROFILE_WEIGHTS),
                                       value=group))
        table = MISSION_PROFILE_WEIGHTS[group]
        profiles = {}
        for m, prof, l in runs:
            profiles.setdefault((prof, l), []).append(m)
        for (prof, l), names in sorted(profiles.items()):
            if len(names) > 1 and table.get((prof, l), 0.0) > 0:
                problems.append(Violation(
                    file=vehicle_path, column="missions",
                    rule="default weights need one simulated mission per (mission profile, loading); give --weights",
                    value=f"{prof}/{l}: {', '.join(names)}"))
        for m, prof, l in runs:
            given[(m, l)] = float(table.get((prof, l), 0.0))
        record = {"source": "default", "reference": MISSION_PROFILE_WEIGHTS_SOURCE, "weighting_group": group}
        allow_renorm = True
    if problems:
        raise InputError(problems)
    total = sum(given.get(k, 0.0) for k in keys)
    renormalised = False
    if abs(total - 1.0) > WEIGHT_SUM_TOLERANCE:
        if not allow_renorm:
            raise InputError(Violation(
                file=weights_path or "--weights", column="weight",
                rule="weights sum to 1 over the simulated mission x loading set (or pass --renormalise)",
                value=f"sum = {total:.6g} over {', '.join(f'{m}/{l}' for m, l in keys)}"))
        if total <= 0:
            if record["source"] == "default":
                # no declaration weight for any simulated run: an engineering run, no declared value
                record.update({"renormalised": False, "weight_sum_before_renormalisation": total,
                               "weights": [{"mission": m, "mission_profile": p, "loading": l, "given_weight": 0.0,
                                            "weight": 0.0} for m, p, l in sorted(runs, key=lambda r: (r[0], r[2]))]})
                return {k: 0.0 for k in keys}, record
            raise InputError(Violation(
                file=weights_path or vehicle_path, column="weight",
                rule="weights of the simulated mission x loading set are not all zero",
                value="simulated " + ", ".join(f"{m}/{l}" for m, l in keys)))
        renormalised = True
    used = {k: given.get(k, 0.0) / total if renormalised else given.get(k, 0.0) for k in keys}
    profile_of = {(m, l): p for m, p, l in runs}
    record.update({
        "renormalised": renormalised,
        "weight_sum_before_renormalisation": total,
        "weights": [{"mission": m, "mission_profile": profile_of[(m, l)], "loading": l,
                     "given_weight": given.get((m, l), 0.0), "weight": used[(m, l)]} for m, l in sorted(keys)],
    })
    return used, record


REGULATION_WEIGHTS_SOURCE = (
    "Regulation (EU) 2019/1242 Annex I mission-profile and payload weights of the vehicle's weighting "
    "group, the shipped table CO2Standards/MissionProfileWeights.csv as it stands (declaration mode, never "
    "renormalised)"
)


def regulation_weights(plan, engine_rated_power_kw: float | None) -> tuple[dict[tuple[str, str], float], dict]:
    """Weights of a declaration-mode vehicle: the regulation's table row for its weighting group, applied as
    they stand to every simulated mission × loading (zero weights included; never renormalised).

    Returns ``(weights, record)`` like :func:`resolve_weights`; for table versions without weights
    (vecto-3.0.1) every weight is 0 and the record's ``weighting_group`` is None.
    """
    from ..declaration.expand import declaration_weights

    w = declaration_weights(plan, engine_rated_power_kw)
    given = {} if w is None else dict(w.weights)
    keys = plan.run_keys()
    missing = sorted(k for k, v in given.items() if v > 0 and k not in keys)
    if missing:
        raise InputError(Violation(
            file=plan.source, column="missions", rule="every mission x loading the regulation weighs is simulated",
            value=", ".join(f"{m}/{l}" for m, l in missing)))
    used = {k: float(given.get(k, 0.0)) for k in keys}
    profile = {(r.mission, r.loading_name): r.mission_profile for r in plan.runs}
    record = {
        "source": "regulation",
        "reference": REGULATION_WEIGHTS_SOURCE if w is not None else
        f"declaration tables {plan.version}: no mission-profile weights",
        "weighting_group": None if w is None else w.weighting_group,
        "renormalised": False,
        "weight_sum_before_renormalisation": float(sum(used.values())),
        "weights": [{"mission": m, "mission_profile": profile[(m, l)], "loading": l, "given_weight": used[(m, l)],
                     "weight": used[(m, l)]} for m, l in sorted(keys)],
    }
    return used, record


def declaration_mode_record(plan, rows: Mapping[tuple[str, str], Mapping], weights: Mapping[tuple[str, str], float],
                            weighting: Mapping) -> dict:
    """The declaration-mode section of the record, shaped after the fields an authority reads in VECTO's
    manufacturer's records file and customer information file: the declared input data, the vehicle group
    and weighting group, the table version and every table's SHA-256, per mission × loading its inputs
    (mission cycle and expanded vehicle settings, each with SHA-256), the method's decisions (payload,
    standard body and trailers, CdxA, auxiliary powers) and results, and the weighted CO2 with the
    regulation's weights (Regulation (EU) 2017/2400 Annex IV, 2019/1242 Annex I)."""
    d = plan.declared
    tables = [{"file": name, "path": norm_path(str(path)), "sha256": sha256_file(path)}
              for name, path in sorted(plan.table_paths().items())]
    runs = []
    for r in plan.runs:
        row = rows[(r.mission, r.loading_name)]
        ld = r.loading
        co2 = float(row["co2_g_per_km"])
        payload_t = ld.payload_kg / 1000.0
        volume = ld.cargo_volume_m3 if plan.version == "current" else 0.0
        cycle = plan.cycle_files[r.cycle]
        runs.append({
            "mission": r.mission, "mission_id": r.mission_id, "mission_profile": r.mission_profile,
            "loading": r.loading_name,
            "cycle": {"id": r.cycle, "file": r.cycle_file, "path": norm_path(str(cycle)), "sha256": sha256_file(cycle)},
            "vehicle_settings_sha256": r.settings_sha256(),
            "payload_kg": ld.payload_kg, "payload_rule": ld.payload_rule,
            "vehicle_mass_kg": ld.vehicle_mass_kg, "total_mass_kg": ld.total_mass_kg,
            "body": ld.body.name if ld.body else None, "trailers": [t.name for t in ld.trailers],
            "body_trailer_mass_kg": ld.body_trailer_mass_kg,
            "delta_cdxa_m2": float(ld.delta_cdxa_m2 or 0.0), "cdxa_m2": float(r.vehicle["cda_m2"]),
            "cross_wind_configuration": r.vehicle["cross_wind_configuration"],
            "cargo_volume_m3": volume,
            "auxiliary_powers_w": dict(r.auxiliaries.as_dict(), total_w=r.auxiliaries.total_w),
            "results": {
                "distance_km": float(row["distance_km"]), "time_s": float(row["time_s"]),
                "speed_kmh": float(row["speed_kmh"]), "fc_g_per_km": float(row["fc_g_per_km"]),
                "fc_map_g_per_km": float(row["fc_map_g_per_km"]) if "fc_map_g_per_km" in row else None,
                "co2_g_per_km": co2, "co2_g_per_tkm": co2 / payload_t if payload_t > 0 else None,
                "co2_g_per_m3km": co2 / volume if volume > 0 else None,
                "e_aux_kwh": float(row["e_aux_kwh"]),
            },
            "weight": weights[(r.mission, r.loading_name)],
        })
    has_weights = weighting.get("weighting_group") is not None
    weighted = weighted_co2([{"weight": x["weight"], "co2_g_per_km": x["results"]["co2_g_per_km"],
                              "fc_g_per_km": x["results"]["fc_g_per_km"], "payload_kg": x["payload_kg"]}
                             for x in runs])
    return {
        "table_version": plan.version,
        "tables": tables,
        "vehicle_group": plan.group.group,
        "segment_table_row": plan.group.table_row,
        "weighting_group": weighting.get("weighting_group"),
        "declared": {
            "category": d["category"], "axle_configuration": d["axle_configuration"],
            "tpmlm_kg": float(d["tpmlm_kg"]), "curb_mass_kg": float(d["curb_mass_kg"]), "cdxa_m2": float(d["cda_m2"]),
            "sleeper_cab": d.get("sleeper_cab"), "dynamic_wheel_radius_m": float(d["dynamic_wheel_radius_m"]),
            "axles": [{"rrc_iso": float(a["rrc_iso"]), "fz_iso_n": float(a["fz_iso_n"]),
                       "twin_tyres": bool(a.get("twin_tyres", False)), "tyre": a.get("tyre")} for a in d["axles"]],
            "engine": d["engine"], "gearbox": d["gearbox"],
            "auxiliary_technologies": {k: v for k, v in sorted(d["auxiliaries"].items())},
            "adas": {k: bool(v) for k, v in sorted((d.get("adas") or {}).items())},
            "fuel_type": d.get("fuel_type"),
        },
        "runs": runs,
        "weighted": {
            "co2_g_per_km": weighted["co2_g_per_km"] if has_weights else None,
            "co2_g_per_tkm": weighted["co2_g_per_tkm"] if has_weights else None,
            "payload_t": weighted["payload_t"] if has_weights else None,
            "weight_sum": weighted["weight_sum"],
            "renormalised": False,
        },
    }


_VERDICT_KEYS = ("passed", "pass", "ok")
_NAME_KEYS = ("name", "check", "id")


def _verdict(v: Mapping) -> bool | None:
    for key in _VERDICT_KEYS:
        if key in v:
            return bool(v[key])
    if "status" in v:
        return str(v["status"]).lower() in ("pass", "passed", "ok", "true")
    return None


def _has_checks(v: Any) -> bool:
    """True when ``v`` holds at least one pass/fail verdict (a bool, or a mapping with a verdict key)."""
    if isinstance(v, (bool, np.bool_)):
        return True
    if isinstance(v, Mapping):
        return _verdict(v) is not None or any(_has_checks(x) for x in v.values() if isinstance(x, (Mapping, list)))
    if isinstance(v, list):
        return any(_has_checks(x) for x in v)
    return False


def normalise_checks(raw: Any, source: str) -> list[dict]:
    """Checks of an artifact's ``hdv_co2.checks`` metadata as ``[{name, passed, source, detail}]``.

    Accepted shapes (nested freely, names joined with ``/``): a mapping name -> bool; a mapping
    name -> mapping with a verdict under ``passed``/``pass``/``ok`` (or ``status`` pass/fail) and details;
    a mapping of groups (e.g. per ``<mission>.<loading>``) of such checks, whose own aggregate verdict key is
    then dropped (each member is listed); a list of mappings named by ``name``/``check``/``id`` (or
    ``mission`` + ``loading``).  A check without a verdict is listed as failed with a note.
    """
    out: list[dict] = []

    def leaf(name: str, v: Any) -> None:
        detail: dict = {}
        if isinstance(v, (bool, np.bool_)):
            passed = bool(v)
        elif isinstance(v, Mapping):
            verdict = _verdict(v)
            passed = bool(verdict) if verdict is not None else False
            if verdict is None:
                detail["note"] = "no pass/fail verdict recorded"
            detail.update({str(k): _json_safe(x) for k, x in v.items() if k not in _NAME_KEYS + _VERDICT_KEYS})
        else:
            passed = False
            detail = {"value": _json_safe(v), "note": "no pass/fail verdict recorded"}
        out.append({"name": name or "check", "passed": passed, "source": source, "detail": detail})

    def walk(name: str, v: Any) -> None:
        join = (lambda k: f"{name}/{k}" if name else str(k))
        if isinstance(v, list):
            for i, item in enumerate(v):
                label = None
                if isinstance(item, Mapping):
                    label = next((str(item[k]) for k in _NAME_KEYS if k in item), None)
                    if label is None and "mission" in item and "loading" in item:
                        label = f"{item['mission']}.{item['loading']}"
                walk(join(label or f"check_{i + 1}"), item)
            return
        if isinstance(v, Mapping):
            groups = [k for k, x in v.items() if isinstance(x, (Mapping, list)) and _has_checks(x)]
            if groups:
                for k in groups:
                    walk(join(k), v[k])
                for k, x in v.items():
                    if isinstance(x, (bool, np.bool_)) and k not in _VERDICT_KEYS:
                        leaf(join(k), x)
                return
        leaf(name, v)

    walk("", raw)
    return sorted(out, key=lambda c: c["name"])


def _json_safe(v: Any) -> Any:
    if isinstance(v, Mapping):
        return {str(k): _json_safe(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_safe(x) for x in v]
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return round_sig(float(v))
    if v is None or isinstance(v, (str, int)):
        return v
    return str(v)


def energy_balance(row: Mapping[str, float]) -> dict[str, float]:
    """Energy balance of one summary row.

    ``e_fcmap_pos_kwh + e_fcmap_neg_kwh`` (engine work, the latter <= 0) must equal the sum of the terms of
    :data:`ENERGY_BALANCE_TERMS` the row has; the closure error is reported relative to the positive engine
    work.

    Returns ``{"engine_work_kwh", "demand_kwh", "error_kwh", "relative_error"}``.
    """
    engine = float(row["e_fcmap_pos_kwh"]) + float(row["e_fcmap_neg_kwh"])
    demand = sum(float(row[k]) for k in ENERGY_BALANCE_TERMS if k in row)
    err = engine - demand
    pos = float(row["e_fcmap_pos_kwh"])
    return {"engine_work_kwh": engine, "demand_kwh": demand, "error_kwh": err,
            "relative_error": abs(err) / pos if pos > 0 else math.inf}


# ------------------------------------------------------------------------------------------------
# Inputs


def require_columns(df: pd.DataFrame, required: Iterable[str], path: str) -> list[Violation]:
    missing = [c for c in required if c not in df.columns]
    return [Violation(file=path, column=c, rule="required column of the artifact") for c in missing]


def read_artifact_checked(path: str | Path, required: Iterable[str] = ()) -> tuple[pd.DataFrame, dict]:
    """:func:`pipeline.provenance.read_artifact` with file/column problems as :class:`InputError`."""
    p = Path(path)
    if not p.is_file():
        raise file_violation(p, "file exists")
    try:
        df, meta = read_artifact(p)
    except Exception as err:  # noqa: BLE001 - any decoding problem is a bad input
        raise file_violation(p, "readable Parquet artifact", value=str(err)[:120])
    problems = require_columns(df, required, str(path))
    if problems:
        raise InputError(problems)
    return df, meta


def vehicle_runs(vehicle: Mapping) -> list[tuple[str, str, str]]:
    """(mission name, mission profile, loading) simulated for the vehicle, in the order declared."""
    return [(m["name"], m["mission_profile"], l) for m in vehicle.get("missions", []) for l in m.get("loadings", [])]


def summary_rows(summary: pd.DataFrame, runs: list[tuple[str, str, str]], path: str) -> dict[tuple[str, str], dict]:
    """Summary rows keyed by (mission, loading); every simulated run present exactly once, values finite."""
    problems: list[Violation] = []
    out: dict[tuple[str, str], dict] = {}
    wanted = {(m, l) for m, _, l in runs}
    for i, rec in enumerate(summary.to_dict("records"), start=1):
        key = (str(rec["mission"]), str(rec["loading"]))
        if key in out:
            problems.append(Violation(file=path, rows=(i,), column="mission, loading",
                                      rule="one row per (mission, loading)", value=f"{key[0]}/{key[1]}"))
            continue
        if key not in wanted:
            problems.append(Violation(file=path, rows=(i,), column="mission, loading",
                                      rule="row is a (mission, loading) of the vehicle", value=f"{key[0]}/{key[1]}"))
            continue
        for col in ("distance_km", "fc_g_per_km", "co2_g_per_km", "loading_kg", "total_mass_kg"):
            v = rec[col]
            if v is None or not math.isfinite(float(v)) or float(v) < 0:
                problems.append(Violation(file=path, rows=(i,), column=col, rule="finite and >= 0", value=str(v)))
        if float(rec["distance_km"]) <= 0:
            problems.append(Violation(file=path, rows=(i,), column="distance_km", rule="> 0",
                                      value=str(rec["distance_km"])))
        out[key] = rec
    for m, _, l in runs:
        if (m, l) not in out:
            problems.append(Violation(file=path, column="mission, loading",
                                      rule="every simulated (mission, loading) of the vehicle has a row",
                                      value=f"{m}/{l} missing"))
    if problems:
        raise InputError(problems)
    return out


def artifact_kind(path: str | Path) -> str:
    """Kind of a lab artifact from its file name (``fuel_map``, ``loss_map`` ...; docs/architecture.md)."""
    name = Path(path).name
    return name[: -len(".parquet")] if name.endswith(".parquet") else name



def _whr_record(value):
    """The vehicle's WHR unit for the record: its id and, for a declared installation, the declared keys."""
    if not value:
        return None
    if isinstance(value, str):
        return {"id": value}
    return {"id": value.get("unit"), **{k: v for k, v in value.items() if k != "unit"}}


def component_record(vehicle: Mapping, artifacts: Mapping[str, tuple[str, dict]]) -> dict:
    """Component identifiers of the vehicle, with declared data from the artifacts' metadata."""
    engine = {"id": vehicle.get("engine")}
    meta_engine = artifacts.get("full_load", (None, {}))[1].get("engine")
    if isinstance(meta_engine, Mapping):
        for k in ("name", "manufacturer", "fuel_type", "rated_power_kw", "rated_speed_rpm", "idle_speed_rpm",
                  "displacement_l", "synthetic"):
            if k in meta_engine:
                engine[k] = meta_engine[k]
    gearbox = {"id": vehicle.get("gearbox")}
    meta_gbx = artifacts.get("loss_map", (None, {}))[1].get("gearbox")
    if isinstance(meta_gbx, Mapping):
        for k in ("name", "type", "gear_ratios", "axle_ratio", "synthetic"):
            if k in meta_gbx:
                gearbox[k] = meta_gbx[k]
    if "axle_ratio" in vehicle:
        gearbox["axle_ratio_vehicle_override"] = vehicle["axle_ratio"]
    for kind in ("fuel_map", "full_load", "loss_map"):
        if kind in artifacts:
            (engine if kind != "loss_map" else gearbox)[f"{kind}_sha256"] = sha256_file(artifacts[kind][0])
    axles = [{"index": i, "tyre": a.get("tyre"), "rrc_iso": a["rrc_iso"], "fz_iso_n": a["fz_iso_n"],
              "load_share": a["load_share"], "twin_tyres": bool(a.get("twin_tyres", False))}
             for i, a in enumerate(vehicle.get("axles", []))]
    return {
        "engine": engine,
        "gearbox": gearbox,
        "alternator": {"id": vehicle["alternator"]} if vehicle.get("alternator") else None,
        "whr": _whr_record(vehicle.get("whr")),
        "axles": axles,
        "auxiliaries": [dict(a) for a in vehicle.get("auxiliaries", [])],
        "retarder": dict(vehicle["retarder"]) if vehicle.get("retarder") else None,
    }


# ------------------------------------------------------------------------------------------------
# The record


#: What a record is, in one sentence per vehicle mode (the report prints it).
MODE_STATEMENTS = {
    "engineering": "Engineering run, not a declaration: missions, loadings, auxiliary powers and driver settings "
                   "were chosen in the vehicle file, not fixed by the certification method.",
    "declaration": "Declaration mode: vehicle group, missions, payloads, standard bodies and trailers, auxiliary "
                   "powers and driver follow from the declared data and the regulation tables.",
}
#: WHTC correction factor a declaration uses (VECTO: the declared factor of VECTO-Engine, rounded, floored
#: at 1); simulations record theirs in ``hdv_co2.simulation.whtc_correction_factor`` of the summary.
DECLARATION_WHTC_FACTOR = "declared"


def run_type(weighting: Mapping, summary_meta: Mapping) -> tuple[str, list[str]]:
    """``("declaration", [])`` or ``("engineering", reasons)``: why the record carries no declared value.

    An engineering run is one whose simulated missions × loadings have no weight in the declaration's
    mission-profile weighting (e.g. an imported VECTO engineering job with one cycle the vehicle's group does
    not weigh), or one simulated with the raw WHTC correction factors (a declaration uses the declared ones).
    """
    reasons = []
    if weighting.get("source") == "default" and weighting.get("weight_sum_before_renormalisation", 1.0) <= 0:
        runs = ", ".join(f"{w['mission']}/{w['loading']} ({w['mission_profile']})" for w in weighting["weights"])
        reasons.append(f"the simulated runs {runs} have zero weight in the mission-profile weighting of group "
                       f"{weighting.get('weighting_group')} ({MISSION_PROFILE_WEIGHTS_SOURCE})")
    factor = (summary_meta.get("simulation") or {}).get("whtc_correction_factor", DECLARATION_WHTC_FACTOR)
    if factor != DECLARATION_WHTC_FACTOR:
        reasons.append(f"simulated with the {factor} WHTC correction factors (config whtc_correction_factor); "
                       f"a declaration uses the {DECLARATION_WHTC_FACTOR} ones")
    return ("engineering" if reasons else "declaration"), reasons


def fuel_of_run(summary_meta: Mapping, artifacts: Mapping[str, tuple[str, dict]]) -> dict:
    """Fuel type and consumption unit: the summary's ``hdv_co2.fuel``, else the engine of ``full_load``."""
    rec = summary_meta.get("fuel")
    if isinstance(rec, Mapping) and rec.get("fuel_type"):
        return fuel_record(str(rec["fuel_type"]))
    engine = artifacts.get("full_load", (None, {}))[1].get("engine") or {}
    return fuel_record(str(engine.get("fuel_type", "diesel")))


def build_declaration(
    vehicle_path: str,
    summary_path: str,
    whtc_by_mission_path: str,
    artifact_paths: list[str],
    whtc_correction_path: str | None = None,
    weights_path: str | None = None,
    weighting_group: str | None = None,
    renormalise: bool = False,
) -> dict:
    """The declaration record of a vehicle (see the module docstring); raises :class:`InputError`."""
    problems: list[InputError] = []
    vehicle = load_vehicle(vehicle_path)
    vehicle_id = Path(vehicle_path).name.split(".")[0]
    plan = None
    if vehicle.get("mode") == "declaration":
        from ..declaration.expand import expand_declaration
        from ..io.yamlschema import read_vehicle_yaml

        plan = expand_declaration(read_vehicle_yaml(vehicle_path), str(vehicle_path))
        runs = [(r.mission, r.mission_profile, r.loading_name) for r in plan.runs]
    else:
        runs = vehicle_runs(vehicle)

    summary, summary_meta = read_artifact_checked(summary_path, SUMMARY_REQUIRED)
    rows = summary_rows(summary, runs, summary_path)
    whtc, _ = read_artifact_checked(whtc_by_mission_path, WHTC_BY_MISSION_REQUIRED)
    whtc_sub = None
    if whtc_correction_path:
        whtc_sub, _ = read_artifact_checked(whtc_correction_path, WHTC_CORRECTION_REQUIRED)

    artifacts: dict[str, tuple[str, dict]] = {}
    for p in artifact_paths:
        try:
            _, meta = read_artifact_checked(p)
        except InputError as err:
            problems.append(err)
            continue
        kind = artifact_kind(p)
        if kind in artifacts:
            problems.append(InputError(Violation(file=p, rule="one artifact of each kind per vehicle",
                                                 value=f"{kind} also given as {artifacts[kind][0]}")))
            continue
        artifacts[kind] = (p, meta)
    if problems:
        raise InputError.merge(problems, context="declare")

    # WHTC factor per mission profile
    whtc_by = {str(r["mission"]): r for r in whtc.to_dict("records")}
    missing_profiles = sorted({prof for _, prof, _ in runs} - set(whtc_by))
    if missing_profiles:
        raise InputError([Violation(file=whtc_by_mission_path, column="mission",
                                    rule="a WHTC correction factor for every mission profile of the vehicle",
                                    value=p) for p in missing_profiles])

    if plan is not None:
        if weights_path or weighting_group or renormalise:
            raise InputError(Violation(
                file=vehicle_path, column="mode", value="declaration",
                rule="the weights of a declaration-mode vehicle are the regulation's (no --weights, "
                     "--weighting-group or --renormalise; config declaration_weights is for engineering vehicles)"))
        rated = (artifacts.get("full_load", (None, {}))[1].get("engine") or {}).get("rated_power_kw")
        weights, weighting = regulation_weights(plan, rated)
    else:
        user_weights, user_source = (read_weights_file(weights_path) if weights_path else (None, None))
        weights, weighting = resolve_weights(runs, vehicle, vehicle_path, user_weights, user_source, weights_path,
                                             weighting_group, renormalise)

    fuel = fuel_of_run(summary_meta, artifacts)
    whtc_column = (summary_meta.get("simulation") or {}).get("whtc_correction_factor_column", "correction_factor")
    if whtc_column not in whtc.columns:
        whtc_column = "correction_factor"
    cycles = {m["name"]: m["cycle"] for m in (plan.engineering_vehicle() if plan else vehicle).get("missions", [])}
    results = []
    checks: list[dict] = []
    for mission, profile, loading in runs:
        r = rows[(mission, loading)]
        payload_kg = float(r["loading_kg"])
        results.append({
            "mission": mission, "mission_profile": profile, "cycle": cycles[mission], "loading": loading,
            "payload_kg": payload_kg, "total_mass_kg": float(r["total_mass_kg"]),
            "distance_km": float(r["distance_km"]), "time_s": float(r["time_s"]), "speed_kmh": float(r["speed_kmh"]),
            "fc_g_per_km": float(r["fc_g_per_km"]), "fc_l_per_100km": float(r["fc_l_per_100km"]),
            "fc_kg_per_100km": float(r["fc_g_per_km"]) / 10.0,
            "fuel_consumption_per_100km": consumption_per_100km(float(r["fc_g_per_km"]), fuel["fuel_type"]),
            "co2_g_per_km": float(r["co2_g_per_km"]),
            "co2_g_per_tkm": float(r["co2_g_per_tkm"]) if payload_kg > 0 else None,
            "whtc_correction_factor": float(whtc_by[profile][whtc_column]),
            "weight": weights[(mission, loading)],
        })
        # independent consistency checks of the summary row
        eb = energy_balance({k: r[k] for k in r if isinstance(k, str) and k.startswith("e_") and k.endswith("_kwh")})
        checks.append({"name": f"energy_balance[{mission}/{loading}]",
                       "passed": bool(eb["relative_error"] <= ENERGY_BALANCE_LIMIT), "source": "declaration",
                       "detail": {**eb, "limit": ENERGY_BALANCE_LIMIT}})
        if payload_kg > 0:
            expect = float(r["co2_g_per_km"]) / (payload_kg / 1000.0)
            rel = abs(float(r["co2_g_per_tkm"]) - expect) / expect if expect > 0 else math.inf
            checks.append({"name": f"co2_g_per_tkm_consistent[{mission}/{loading}]", "passed": bool(rel <= 1e-6),
                           "source": "declaration",
                           "detail": {"expected_g_per_tkm": expect, "relative_difference": rel, "limit": 1e-6}})

    kind, reasons = run_type(weighting, summary_meta)
    if plan is not None and weighting["weighting_group"] is None:
        kind = "engineering"
        reasons.append(f"the declaration tables {plan.version} define no mission-profile weights (VECTO 3.0.1 "
                       "reports every mission and loading without a weighted value)")
    weighted = weighted_co2(results)
    weighted["fuel_consumption_per_100km"] = sum(r["weight"] * r["fuel_consumption_per_100km"] for r in results)
    weighted["definition"] = WEIGHTED_DEFINITION
    if kind == "engineering":
        # no declared value: the weighted figures are left empty, not computed from weights that do not apply
        weighted.update({k: None for k in ("co2_g_per_km", "co2_g_per_tkm", "fc_g_per_km", "payload_t",
                                           "fuel_consumption_per_100km")})
    else:
        checks.append({"name": "weights_sum_to_one",
                       "passed": abs(weighted["weight_sum"] - 1.0) <= WEIGHT_SUM_TOLERANCE,
                       "source": "declaration", "detail": {"weight_sum": weighted["weight_sum"],
                                                           "renormalised": weighting["renormalised"]}})
    sim_checks = summary_meta.get("checks")
    if sim_checks is None:
        checks.append({"name": "summary_checks_recorded", "passed": False, "source": "declaration",
                       "detail": {"note": f"{norm_path(summary_path)} has no hdv_co2.checks metadata"}})
    else:
        checks.extend(normalise_checks(sim_checks, "simulation"))

    whtc_record = {
        "by_mission": [
            {"mission_profile": prof, "correction_factor": float(whtc_by[prof]["correction_factor"]),
             "engine_electric_power_kw": float(whtc_by[prof]["engine_electric_power_kw"]),
             **{k: float(whtc_by[prof][k]) for k in ("weight_urban", "weight_rural", "weight_motorway",
                                                     "correction_factor_declared")
                if k in whtc_by[prof]}}
            for prof in sorted({p for _, p, _ in runs})
        ],
        "subcycles": None,
        "factor_applied": (summary_meta.get("simulation") or {}).get("whtc_correction_factor",
                                                                     DECLARATION_WHTC_FACTOR),
        "column_applied": whtc_column,
    }
    if whtc_sub is not None:
        cols = [c for c in ("subcycle", "measured_fuel_g", "interpolated_fuel_g", "correction_factor",
                            "correction_factor_declared", "electrical_energy_kwh", "duration_s")
                if c in whtc_sub.columns]
        whtc_record["subcycles"] = [{c: (str(rec[c]) if c == "subcycle" else float(rec[c])) for c in cols}
                                    for rec in whtc_sub.to_dict("records")]

    direct = [vehicle_path, summary_path, whtc_by_mission_path, *artifact_paths]
    if whtc_correction_path:
        direct.append(whtc_correction_path)
    if weights_path:
        direct.append(weights_path)
    raw_inputs, derived = walk_provenance(direct)

    mode_record = None
    if plan is not None:
        mode_record = declaration_mode_record(plan, rows, weights, weighting)
        vehicle_record = {
            "id": vehicle_id, "name": vehicle.get("name"), "category": vehicle["category"],
            "synthetic": bool(vehicle.get("synthetic", False)), "curb_mass_kg": float(vehicle["curb_mass_kg"]),
            "body_trailer_mass_kg": 0.0, "cda_m2": float(vehicle["cda_m2"]),
            "dynamic_wheel_radius_m": float(vehicle["dynamic_wheel_radius_m"]),
            "loadings_kg": {f"{r.mission}/{r.loading_name}": r.loading.payload_kg for r in plan.runs},
        }
        # the vehicle's own axles (load shares of the first mission; every run's in declaration_mode.runs)
        first = plan.engineering_vehicle()
        component_vehicle = dict(first, auxiliaries=[], axles=first["axles"][:len(plan.declared["axles"])])
    else:
        vehicle_record = {
            "id": vehicle_id,
            "name": vehicle.get("name"),
            "category": vehicle["category"],
            "synthetic": bool(vehicle.get("synthetic", False)),
            "curb_mass_kg": float(vehicle["curb_mass_kg"]),
            "body_trailer_mass_kg": float(vehicle.get("body_trailer_mass_kg", 0.0)),
            "cda_m2": float(vehicle["cda_m2"]),
            "dynamic_wheel_radius_m": float(vehicle["dynamic_wheel_radius_m"]),
            "loadings_kg": {k: float(v) for k, v in vehicle["loadings"].items()},
        }
        component_vehicle = vehicle
    vehicle_record.update({"source": norm_path(vehicle_path), "sha256": sha256_file(vehicle_path)})
    record = {
        "declaration_version": DECLARATION_VERSION,
        "mode": "declaration" if plan is not None else "engineering",
        "mode_statement": MODE_STATEMENTS["declaration" if plan is not None else "engineering"],
        "declaration_mode": mode_record,
        "run_type": kind,
        "declared_value": kind == "declaration",
        "run_type_reasons": reasons,
        "vehicle": vehicle_record,
        "components": component_record(component_vehicle, artifacts),
        "fuel": fuel,
        "results": results,
        "weighted": weighted,
        "weighting": weighting,
        "whtc": whtc_record,
        "checks": checks,
        "all_checks_passed": all(c["passed"] for c in checks),
        "raw_inputs": raw_inputs,
        "artifacts": derived,
        "software": {
            "package": "hdv-co2-pipeline",
            "package_version": __version__,
            "code_modules": sorted(CODE_MODULES),
            "code_hash": module_source_hash(CODE_MODULES),
        },
    }
    return json.loads(dumps_record(record))


def declaration_schema() -> dict:
    from ..schemas import schema_path

    return json.loads(schema_path("declaration.schema.json").read_text(encoding="utf-8"))


def validate_declaration(record: Mapping, source: str = "declaration") -> None:
    """Validate a record against ``schemas/declaration.schema.json``; :class:`InputError` lists every error."""
    import jsonschema

    validator = jsonschema.Draft202012Validator(declaration_schema())
    errs = sorted(validator.iter_errors(record), key=lambda e: (list(map(str, e.absolute_path)), e.message))
    if errs:
        raise InputError([Violation(file=source, column="/".join(map(str, e.absolute_path)) or "(record)",
                                    rule=f"declaration.schema.json: {e.validator}", value=e.message[:160])
                          for e in errs])


def read_declaration(path: str | Path) -> dict:
    """Read and validate a declaration JSON file."""
    p = Path(path)
    record = _read_json(p)
    validate_declaration(record, str(p))
    return record


def add_declaration_options(p, required: bool = True) -> None:
    """The options of the declaration beside the vehicle, summary and artifacts (``declare``, and ``report``
    with ``--declaration-out``, where ``--whtc-by-mission`` is checked by the caller: ``required=False``)."""
    p.add_argument("--whtc-by-mission", required=required, metavar="PATH",
                   help="mission WHTC factors, results/engines/<id>/whtc_by_mission.parquet (required)")
    p.add_argument("--whtc-correction", metavar="PATH",
                   help="WHTC sub-cycle factors, results/engines/<id>/whtc_correction.parquet (default: none, "
                        "engines with declared factors)")
    p.add_argument("--weights", metavar="PATH",
                   help="JSON list of {mission, loading, weight} (weights [-] summing to 1; default: the weights of "
                        "Regulation (EU) 2019/1242 Annex I, renormalised over the simulated set)")
    p.add_argument("--weighting-group",
                   help="weighting group of the default weights, e.g. 5-LH (default: from the vehicle category)")
    p.add_argument("--renormalise", action="store_true",
                   help="renormalise --weights over the simulated set instead of refusing weights that do not sum "
                        "to 1; recorded in the declaration (default: off)")


def write_declaration(args: argparse.Namespace, out: str) -> dict:
    """Build the declaration of parsed ``declare`` options, validate it and write it atomically to ``out``."""
    record = build_declaration(args.vehicle, args.summary, args.whtc_by_mission, list(args.artifact),
                               args.whtc_correction, args.weights, args.weighting_group, args.renormalise)
    validate_declaration(record, out)
    write_text_atomic(dumps_record(record), out)
    return record


def main(argv: list[str]) -> int:
    name, rest = argv[0], argv[1:]
    from ..cli import description

    p = argparse.ArgumentParser(prog=f"python -m pipeline {name}", description=description(name))
    p.add_argument("--vehicle", required=True, metavar="PATH",
                   help="vehicle YAML, inputs/vehicles/<id>.yaml or results/variants/<id>.yaml (required)")
    p.add_argument("--summary", required=True, metavar="PATH",
                   help="simulation summary, results/simulation/<batch>/<vehicle>/summary.parquet (required)")
    p.add_argument("--artifact", action="append", default=[], metavar="PATH",
                   help="component artifact (fuel_map, full_load, loss_map, alternator_map, whr_map ... .parquet; "
                        "repeatable; default: none)")
    add_declaration_options(p)
    p.add_argument("--out", required=True, metavar="PATH",
                   help="declaration JSON to write, results/declarations/<vehicle>.json (required)")
    args = p.parse_args(rest)
    write_declaration(args, args.out)
    return 0
