"""Names of quantities as an engineer reads them: one table of column -> (label, unit) for every report.

The artifacts name their columns in code style with a unit suffix (``e_air_kwh``, ``fc_l_per_100km``,
``time_share_acceleration_percent``); the pages show ``air drag [kWh]``, ``FC [l/100 km]``,
``accelerating [%]``.  :data:`QUANTITIES` is that mapping, used by the audit report, the comparison page
and the check/extrapolation/warning texts; :func:`heading` gives ``"label [unit]"``.  A column missing from
the table still gets a readable name from :func:`humanise` (unit suffix recognised, underscores to words),
so a new summary column never shows up as code on a page; ``tests/report/test_labels.py`` checks that every
column the simulation writes is in the table.

The table also records how the workflow's Snakemake rules relate to the subcommands recorded in the
artifacts' provenance (:data:`SNAKEMAKE_RULES`).
"""
from __future__ import annotations

import math
import re
from typing import Any, Mapping

#: column / key -> (label, unit); unit "" for dimensionless counts and ratios given as fractions, "-" never.
QUANTITIES: dict[str, tuple[str, str]] = {
    # run identification and operating data (summary.parquet)
    "mission": ("mission", ""),
    "mission_profile": ("mission profile", ""),
    "loading": ("loading", ""),
    "total_mass_kg": ("total mass", "kg"),
    "loading_kg": ("payload", "kg"),
    "payload_kg": ("payload", "kg"),
    "payload_t": ("payload", "t"),
    "distance_km": ("distance", "km"),
    "time_s": ("time", "s"),
    "speed_kmh": ("mean speed", "km/h"),
    "altitude_delta_m": ("altitude end − start", "m"),
    "n_gear_shifts": ("gear shifts", ""),
    # fuel and CO2
    "fc_g_per_h": ("FC", "g/h"),
    "fc_g_per_km": ("FC", "g/km"),
    "fc_map_g_per_km": ("FC from the map (before corrections)", "g/km"),
    "fc_l_per_100km": ("FC", "l/100 km"),
    "fc_l_per_100tkm": ("FC", "l/100 tkm"),
    "fc_kg_per_100km": ("FC", "kg/100 km"),
    "fc_kg_per_100tkm": ("FC", "kg/100 tkm"),
    "fuel_consumption_per_100km": ("FC", "per 100 km"),
    "fuel_g": ("fuel", "g"),
    "fc_stop_start_correction_g": ("stop-start fuel correction", "g"),
    "co2_g_per_km": ("CO₂", "g/km"),
    "co2_g_per_tkm": ("CO₂", "g/tkm"),
    "correction_factor": ("WHTC correction factor", ""),
    "correction_factor_declared": ("declared WHTC correction factor", ""),
    "checks_passed": ("checks passed", ""),
    # energy over the cycle (summary e_*_kwh)
    "e_air_kwh": ("air drag", "kWh"),
    "e_roll_kwh": ("rolling resistance", "kWh"),
    "e_grad_kwh": ("gradient", "kWh"),
    "e_inertia_kwh": ("vehicle inertia", "kWh"),
    "e_brake_kwh": ("brakes", "kWh"),
    "e_gbx_axl_loss_kwh": ("gearbox and axle losses", "kWh"),
    "e_ret_loss_kwh": ("retarder losses", "kWh"),
    "e_clutch_loss_kwh": ("clutch losses", "kWh"),
    "e_aux_kwh": ("auxiliaries", "kWh"),
    "e_aux_ice_off_kwh": ("auxiliaries with engine off", "kWh"),
    "e_fcmap_pos_kwh": ("engine work, positive", "kWh"),
    "e_fcmap_neg_kwh": ("engine work, negative (motoring)", "kWh"),
    "alternator_capped_time_s": ("time at alternator capacity", "s"),
    "alternator_unsupplied_kwh": ("electrical energy not supplied", "kWh"),
    "e_components_kwh": ("components at the crankshaft", "kWh"),
    "e_whr_kwh": ("waste heat recovery, delivered", "kWh"),
    "e_whr_mechanical_kwh": ("waste heat recovery at the crankshaft", "kWh"),
    "e_whr_electrical_kwh": ("waste heat recovery into the electrical system", "kWh"),
    "whr_power_mean_kw": ("mean waste heat recovery power", "kW"),
    "whr_inlet_temperature_mean_c": ("mean exhaust-line temperature at the WHR unit", "°C"),
    "whr_power_kw": ("waste heat recovery power", "kW"),
    "whr_electrical_power_kw": ("waste heat recovery power into the electrical system", "kW"),
    "p_whr_crank_kw": ("waste heat recovery power at the crankshaft (negative: supplied)", "kW"),
    "exhaust_line_temperature_c": ("exhaust-line temperature at the WHR unit", "°C"),
    "exhaust_temperature_ss_c": ("steady-state exhaust temperature of the operating point", "°C"),
    "soc_start_percent": ("battery state of charge at start", "%"),
    "soc_end_percent": ("battery state of charge at end", "%"),
    "delta_soc_percent": ("battery state-of-charge change", "%"),
    "soc_percent": ("battery state of charge", "%"),
    "charge_balance_method": ("charge balance", ""),
    "charge_balance_iterations": ("charge-balance iterations", ""),
    "charge_balance_efficiency": ("mean alternator and belt efficiency", ""),
    "charge_balance_traction_share": ("engine traction time share", ""),
    "fc_charge_balance_correction_g": ("charge-balance fuel correction", "g"),
    # driving modes (summary time shares)
    "time_share_acceleration_percent": ("accelerating", "%"),
    "time_share_cruise_percent": ("cruising", "%"),
    "time_share_deceleration_percent": ("decelerating", "%"),
    "time_share_stop_percent": ("standing", "%"),
    # comparison.parquet
    "fc_change_percent": ("FC change", "%"),
    "fc_saving_percent": ("FC saving", "%"),
    "co2_change_percent": ("CO₂ change", "%"),
    "co2_saving_percent": ("CO₂ saving", "%"),
    # WHTC correction (whtc_correction.parquet, whtc_by_mission.parquet)
    "subcycle": ("sub-cycle", ""),
    "measured_fuel_g": ("measured fuel", "g"),
    "interpolated_fuel_g": ("fuel from the map", "g"),
    "electrical_energy_kwh": ("electrical energy", "kWh"),
    "duration_s": ("duration", "s"),
    "engine_electric_power_kw": ("engine electric power", "kW"),
    "weight_urban": ("weight urban", ""),
    "weight_rural": ("weight rural", ""),
    "weight_motorway": ("weight motorway", ""),
    # engine and gearbox data of the declaration
    "displacement_l": ("displacement", "l"),
    "fuel_type": ("fuel", ""),
    "id": ("id", ""),
    "name": ("name", ""),
    "manufacturer": ("manufacturer", ""),
    "idle_speed_rpm": ("idle speed", "rpm"),
    "rated_power_kw": ("rated power", "kW"),
    "rated_speed_rpm": ("rated speed", "rpm"),
    "synthetic": ("synthetic example data", ""),
    "axle_ratio": ("axle ratio", ""),
    "gear_ratios": ("gear ratios", ""),
    "type": ("type", ""),
    "inertia_kgm2": ("inertia", "kg·m²"),
    "carbon_mass_fraction": ("carbon mass fraction", ""),
    "rrc_iso": ("rolling-resistance coefficient (ISO)", ""),
    "fz_iso_n": ("tyre test load Fz (ISO)", "N"),
    "load_share": ("load share", ""),
    "twin_tyres": ("twin tyres", ""),
    "cda_m2": ("air drag area Cd·A", "m²"),
    "curb_mass_kg": ("curb mass", "kg"),
    "body_trailer_mass_kg": ("body/trailer mass", "kg"),
    "dynamic_wheel_radius_m": ("dynamic wheel radius", "m"),
    "alternator": ("alternator", ""),
    "gearbox": ("gearbox", ""),
    "engine": ("engine", ""),
    "axles": ("axle", ""),
    "tyre": ("tyre", ""),
    "wheel_inertia_kgm2": ("wheel inertia", "kg·m²"),
    # check details (declaration checks and hdv_co2.checks of the summary)
    "demand_kwh": ("demand", "kWh"),
    "engine_work_kwh": ("engine work", "kWh"),
    "error_kwh": ("error", "kWh"),
    "residual_kwh": ("residual", "kWh"),
    "sum_of_terms_kwh": ("sum of the energy terms", "kWh"),
    "relative_error": ("relative error", ""),
    "relative_to_positive_engine_work": ("relative to positive engine work", ""),
    "relative_difference": ("relative difference", ""),
    "limit": ("limit", ""),
    "tolerance": ("tolerance", ""),
    "tolerance_m": ("tolerance", "m"),
    "expected_g_per_tkm": ("expected", "g/tkm"),
    "renormalised": ("renormalised", ""),
    "weight_sum": ("sum of the weights", ""),
    "max_relative_deviation_loop_vs_models": ("largest relative deviation, step loop vs. component models", ""),
    "cycle_length_m": ("cycle length", "m"),
    "driven_m": ("distance driven", "m"),
    "note": ("note", ""),
    "steps_outside_map": ("steps outside the map", ""),
    "time_outside_map_s": ("time outside the map", "s"),
    "flagged": ("steps flagged", ""),
    "unflagged": ("steps over the limit but not flagged", ""),
    "steps_above_full_load": ("steps above full load", ""),
    "steps_below_motoring": ("steps below the motoring curve", ""),
    # modal flags
    "flag_full_load": ("engine at full load", ""),
    "flag_below_motoring": ("engine below the motoring curve", ""),
    "flag_outside_fuel_map": ("outside the fuel map", ""),
    "flag_alternator_capped": ("electrical demand above alternator capacity", ""),
    "alternator_capacity_warnings": ("alternator capacity", ""),
    # fuel-map metadata
    "idle_speed": ("idle speed", "rpm"),
    "n_max_rpm": ("highest full-load speed", "rpm"),
    "tolerance_normalised": ("tolerance (normalised speed/torque units)", ""),
    "samples": ("samples along the curves", ""),
    "covered": ("covered", ""),
}

#: Unit suffixes of column names (longest first) -> unit text, for :func:`humanise`.
UNIT_SUFFIXES: tuple[tuple[str, str], ...] = (
    ("_l_per_100tkm", "l/100 tkm"), ("_kg_per_100tkm", "kg/100 tkm"), ("_l_per_100km", "l/100 km"),
    ("_kg_per_100km", "kg/100 km"), ("_g_per_tkm", "g/tkm"), ("_g_per_km", "g/km"), ("_g_per_h", "g/h"),
    ("_m3_per_s", "m³/s"), ("_m_per_s2", "m/s²"), ("_percent", "%"), ("_kgm2", "kg·m²"), ("_kwh", "kWh"),
    ("_kmh", "km/h"), ("_rpm", "rpm"), ("_nm", "N·m"), ("_kw", "kW"), ("_kg", "kg"), ("_km", "km"),
    ("_m2", "m²"), ("_w", "W"), ("_s", "s"), ("_m", "m"), ("_c", "°C"), ("_g", "g"), ("_n", "N"), ("_l", "l"),
)

#: Subcommand recorded as ``rule`` in an artifact's provenance -> the Snakemake rule that runs it
#: (``rules/*.smk``).  ``ingest`` records the rule name itself (``--rule``), so it is not listed; ``simulate``
#: (one vehicle) is run by hand, the workflow simulates in batches (``simulate-batch``).
SNAKEMAKE_RULES: dict[str, str] = {
    "fit-fuel-map": "fit_fuel_map",
    "whtc-weights": "write_whtc_weights",
    "whtc-correction": "compute_whtc_correction",
    "whtc-declared": "declared_whtc_correction",
    "fit-alternator-map": "fit_alternator_map",
    "fit-whr-map": "fit_whr_map",
    "fit-loss-map": "fit_loss_map",
    "derive-variant": "derive_variant",
    "simulate-batch": "simulate_batch",
    "fleet-dataset": "fleet_dataset",
    "fleet-report": "fleet_report",
    "declaration-weights": "write_declaration_weights",
    "declare": "declare_and_report",
    "report": "declare_and_report",
    "compare": "compare_variants",
}

_SNAKE_RE = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)+$")


def humanise(key: str) -> tuple[str, str]:
    """(label, unit) of a column that is not in :data:`QUANTITIES`: unit suffix split off, ``_`` to spaces.

    >>> humanise("p_aux_fan_kw")
    ('p aux fan', 'kW')
    >>> humanise("flag_brake_overheated")
    ('brake overheated', '')
    """
    k = key
    if k.startswith("flag_"):
        k = k[len("flag_"):]
    unit = ""
    for suffix, text in UNIT_SUFFIXES:
        if k.endswith(suffix) and len(k) > len(suffix):
            k, unit = k[: -len(suffix)], text
            break
    if k.startswith("e_") and unit == "kWh":
        k = k[2:]
    return k.replace("_", " ").strip(), unit


def label(key: str) -> str:
    """The quantity's name without unit (``e_air_kwh`` -> ``air drag``)."""
    return QUANTITIES.get(key, humanise(key))[0]


def unit(key: str) -> str:
    """The quantity's unit text (``""`` when dimensionless)."""
    return QUANTITIES.get(key, humanise(key))[1]


def heading(key: str) -> str:
    """``"label [unit]"`` (``"label"`` when dimensionless): ``e_air_kwh`` -> ``air drag [kWh]``.

    >>> heading("time_share_acceleration_percent")
    'accelerating [%]'
    >>> heading("fc_l_per_100km")
    'FC [l/100 km]'
    """
    lab, u = QUANTITIES.get(key, humanise(key))
    return f"{lab} [{u}]" if u else lab


def is_code_name(text: str) -> bool:
    """True for a snake_case identifier (``e_air_kwh``): what a page must not show as a quantity name."""
    return bool(_SNAKE_RE.match(text))


def value_text(value: Any, digits: int | None = None) -> str:
    """A value for a sentence or table cell: floats with 6 significant digits (or ``digits`` decimals),
    booleans as yes/no, lists comma-separated, ``None`` as "–"."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int,)):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "–"
        if digits is not None:
            return f"{value:.{digits}f}"
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(value_text(v, digits) for v in value) if value else "none"
    if isinstance(value, Mapping):
        return "; ".join(f"{label(k)}: {value_text(v, digits)}" for k, v in sorted(value.items()))
    return str(value)


def quantity_text(key: str, value: Any) -> str:
    """``"label value unit"`` of one key of a detail record (``demand 144.637 kWh``)."""
    lab, u = QUANTITIES.get(key, humanise(key))
    text = value_text(value)
    return f"{lab} {text} {u}".rstrip() if u and text not in ("–", "none") else f"{lab} {text}"


def details_text(detail: Mapping) -> str:
    """A check's detail record as one readable line: ``demand 144.637 kWh; engine work 144.637 kWh; ...``
    (keys whose value is ``None`` are left out)."""
    return "; ".join(quantity_text(k, detail[k]) for k in sorted(detail) if detail[k] is not None)


#: Check ids (the part after ``<mission>.<loading>/`` or before ``[<mission>/<loading>]``) -> what is checked.
CHECKS: dict[str, str] = {
    "energy_balance": "energy balance closes (engine work = sum of the energy terms)",
    "co2_g_per_tkm_consistent": "CO₂ per t·km consistent with CO₂ per km and payload",
    "weights_sum_to_one": "weights sum to 1",
    "auxiliaries": "auxiliary power of the step loop equals the component models",
    "distance": "distance driven equals the cycle length",
    "fuel_map": "engine operating points inside the fuel map",
    "full_load": "engine torque not above the full-load curve (or flagged)",
    "motoring": "engine torque not below the motoring curve (or flagged)",
}


def check_text(name: str) -> tuple[str, str]:
    """(run, what is checked) of a check name: ``long-haul.full/energy_balance`` ->
    (``long-haul · full``, ``energy balance closes ...``); ``weights_sum_to_one`` -> (``all runs``, ...)."""
    run, what = "", name
    m = re.fullmatch(r"([A-Za-z0-9-]+)\.([A-Za-z0-9-]+)/(.+)", name)
    if m:
        run, what = f"{m.group(1)} · {m.group(2)}", m.group(3)
    m = re.fullmatch(r"(.+)\[([A-Za-z0-9-]+)/([A-Za-z0-9-]+)\]", name)
    if m:
        what, run = m.group(1), f"{m.group(2)} · {m.group(3)}"
    return run or "all runs", CHECKS.get(what, humanise(what)[0])


def snakemake_rule(recorded: str, path: str = "") -> str:
    """Snakemake rule that made an artifact from the subcommand recorded in its provenance (``rule``).

    A recorded name that is already a rule name (``ingest_fuel_map``), or a subcommand no rule runs
    (``simulate``, run by hand), is returned unchanged.  ``path`` (the artifact) is not needed any more: every
    subcommand is run by one generic rule.
    """
    return SNAKEMAKE_RULES.get(recorded, recorded)


def override_label(key: str) -> str:
    """Readable name of a dotted vehicle-YAML key of a variant's overrides: ``axles.0.rrc_iso`` ->
    ``axle 1: rolling-resistance coefficient (ISO)``; ``gearbox`` -> ``gearbox``."""
    parts = key.split(".")
    out = []
    i = 0
    while i < len(parts):
        p = parts[i]
        if i + 1 < len(parts) and parts[i + 1].isdigit():
            out.append(f"{label(p)} {int(parts[i + 1]) + 1}")
            i += 2
            continue
        out.append(heading(p) if i == len(parts) - 1 else label(p))
        i += 1
    return ": ".join(out)
