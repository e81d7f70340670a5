"""Audit report and comparison report (subcommands ``report`` and ``compare``).

``python -m pipeline report --declaration D.json --vehicle V.yaml --summary P --modal P [--modal P ...]
--artifact P [--artifact P ...] [--description TEXT] --out results/reports/<vehicle>.html [--plots-dir DIR]``

renders one self-contained HTML page (Jinja2, autoescape on, no scripts, no external resources, plots as
inline SVG, print CSS): summary table and weighted result; per mission the speed/altitude traces, gear and
engine speed, operating points on the fuel map and the energy breakdown; component data; provenance (every
raw input file with size and SHA-256, the rule that made each artifact, versions); checks (declaration
checks, energy balance closure, map extrapolation counts, speed deviation, validation warnings).
``--plots-dir`` also writes the key plots as standalone SVG files for Snakemake's ``report()``.

``python -m pipeline compare --baseline NAME=summary.parquet --variant NAME=summary.parquet [...]
[--variant-base VARIANT=BASELINE] [--description NAME=TEXT] [--declaration NAME=D.json ...]
--out-parquet results/comparison.parquet --out-html results/reports/comparison.html [--plots-dir DIR]``

tabulates FC and CO2 per mission × loading for each variant and the change against its baseline in %
(negative = saving), the form of seed Tables 6 and 7.  With one baseline every variant is compared with
it; with several, ``--variant-base`` names each variant's baseline.  ``--declaration`` adds each vehicle's
declared (weighted) CO2 and the weights that gave it.

Quantities are named through :mod:`pipeline.report.labels` (column -> label and unit).

Stable hooks for tests and tools: tables have ids (``summary-table``, ``weighted-table``,
``energy-table-<mission>``, ``checks-table`` ...), rows carry ``data-mission``/``data-loading``, number
cells carry ``data-key`` and ``data-value`` (exact value); plots are ``<figure class="plot" id=...
data-plot=...>`` with a ``<figcaption>``.  See docs/reports.md.
"""
from __future__ import annotations

import argparse
import math
import platform
import re
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd
from markupsafe import Markup

from .. import __version__
from ..cli import description as cli_description
from ..errors import InputError, Violation
from ..provenance import module_source_hash, provenance_record, sha256_file, write_artifact, write_text_atomic
from ..report import labels
from ..report import modal as modal_mod
from ..report import plots
from ..report.chain import norm_path, walk_provenance
from ..report.render import Figure, render
from .declare import (ENERGY_BALANCE_LIMIT, SUMMARY_REQUIRED, artifact_kind, energy_balance, read_artifact_checked,
                      read_declaration, summary_rows, vehicle_runs)
from .variants import load_vehicle

REPORT_MODULES = ("pipeline.stages.report", "pipeline.stages.declare", "pipeline.report.plots",
                  "pipeline.report.modal", "pipeline.report.render", "pipeline.report.chain",
                  "pipeline.report.labels")

#: Summary columns of the run table (``#summary-table``): (column, decimals shown); names and units from
#: :data:`pipeline.report.labels.QUANTITIES`.
SUMMARY_COLUMNS = (
    ("total_mass_kg", 0),
    ("loading_kg", 0),
    ("distance_km", 3),
    ("time_s", 1),
    ("speed_kmh", 2),
)
#: Summary columns of the fuel and CO2 table (``#fc-table``).
FC_COLUMNS = (
    ("fc_g_per_h", 1),
    ("fc_g_per_km", 2),
    ("fc_l_per_100km", 3),
    ("fc_l_per_100tkm", 4),
    ("co2_g_per_km", 2),
    ("co2_g_per_tkm", 3),
)
#: Summary columns of fuels reported by mass (``pipeline.models.fuel``: LPG, CNG, LNG) in place of l/100 km.
MASS_FC_COLUMNS = {"fc_l_per_100km": ("fc_kg_per_100km", 3), "fc_l_per_100tkm": ("fc_kg_per_100tkm", 4)}


def fc_columns_for(consumption_unit: str) -> tuple:
    """:data:`FC_COLUMNS` with the fuel consumption in the fuel's own unit (l/100 km or kg/100 km)."""
    if consumption_unit == "kg/100km":
        return tuple(MASS_FC_COLUMNS.get(c[0], c) for c in FC_COLUMNS)
    return FC_COLUMNS


def _columns(cols) -> list[dict]:
    return [{"key": k, "heading": labels.heading(k), "label": labels.label(k), "unit": labels.unit(k), "digits": d}
            for k, d in cols]


ARTIFACT_COLUMNS = {
    "fuel_map": ("engine_speed_rpm", "torque_nm", "fuel_g_per_h"),
    "fuel_map_grid": ("engine_speed_rpm", "torque_nm", "fuel_g_per_h", "inside_hull"),
    "full_load": ("engine_speed_rpm", "max_torque_nm", "motoring_torque_nm"),
    "whtc_correction": ("subcycle", "measured_fuel_g", "interpolated_fuel_g", "correction_factor"),
    "whtc_by_mission": ("mission", "correction_factor", "engine_electric_power_kw"),
    "alternator_map": ("alternator_speed_rpm", "electrical_power_w", "mechanical_power_w", "efficiency"),
    "whr_map": ("exhaust_volume_flow_m3_per_s", "exhaust_temperature_c", "lambda", "electrical_power_kw",
                "exhaust_enthalpy_flow_kw", "whr_efficiency"),
    "loss_map": ("gear", "input_speed_rpm", "input_torque_nm", "torque_loss_nm", "extrapolated"),
}
SPEED_BAND_KMH = 5.0
#: Points per series of the drawn traces (see pipeline.report.modal.envelope_indices).
TRACE_POINTS = 2000
#: Lattice of the plotted engine operating points [rpm], [N·m] (deduplicated; see unique_operating_points).
OP_SPEED_STEP_RPM = 20.0
OP_TORQUE_STEP_NM = 20.0
#: Relative tolerance between the declaration's per-run values and the summary (declaration rounds to 10
#: significant digits, see pipeline.stages.declare.SIGNIFICANT_DIGITS).
DECLARATION_MATCH_RTOL = 1e-8


def _versions() -> list[tuple[str, str]]:
    out = [("hdv-co2-pipeline", __version__), ("python", platform.python_version())]
    for pkg in ("numpy", "pandas", "pyarrow", "matplotlib", "jinja2", "snakemake"):
        try:
            out.append((pkg, version(pkg)))
        except PackageNotFoundError:
            out.append((pkg, "not installed"))
    return out


_CODE_TOKEN_RE = re.compile(r"\b[a-z][a-z0-9]*(?:_[a-z0-9]+)+\b")


def _prose(text: str) -> str:
    """Metadata prose with code names (``engine_fuel_rate``) written as words."""
    return _CODE_TOKEN_RE.sub(lambda m: labels.label(m.group(0)), str(text))


def _meta_rows(record: Mapping) -> list[tuple[str, str]]:
    """(label, text) rows of a metadata record (fuel-map extrapolation policy, coverage): one per key,
    nested records as "label: value" lists, prose with code names as words."""
    rows = []
    for k in sorted(record):
        v = record[k]
        if isinstance(v, Mapping):
            text = "; ".join(f"{labels.label(kk)}: {_prose(labels.value_text(vv))}" for kk, vv in sorted(v.items()))
        else:
            text = _prose(labels.value_text(v))
        unit = labels.unit(k)
        rows.append((labels.label(k) + (f" [{unit}]" if unit else ""), text))
    return rows


def _safe_id(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9-]+", "-", text).strip("-")


def _warnings_from_meta(path: str, meta: Mapping) -> list[dict]:
    out = []
    for key in sorted(meta):
        if "warning" not in key:
            continue
        value = meta[key]
        items = value if isinstance(value, list) else [value]
        for item in items:
            text = item if isinstance(item, str) else labels.value_text(item)
            out.append({"source": norm_path(path), "text": f"{labels.label(key)}: {text}"})
    return out


def _component_rows(record: Mapping) -> list[tuple[str, str]]:
    """(heading, value) rows of a component record of the declaration (file hashes left out: they are in
    the provenance tables)."""
    return [(labels.heading(k), labels.value_text(v)) for k, v in sorted(record.items())
            if not k.endswith("sha256") and v is not None]


def weighting_statement(declaration: Mapping) -> dict[str, str | bool]:
    """Which weights gave the weighted result, in words, and whether it is the regulation's value.

    The result is the regulation's (Regulation (EU) 2019/1242 Annex I) only with its default weights, not
    renormalised (every mission × loading the table weighs was simulated).  Renormalised default weights
    or user weights give a weighted value of this run set that the report must not show as the
    regulation's.
    """
    w = declaration["weighting"]
    group = f", weighting group {w['weighting_group']}" if w.get("weighting_group") else ""
    regulation = w["source"] in ("default", "regulation") and not w["renormalised"]
    if w["source"] == "regulation":
        source = f"the regulation's weights (Regulation (EU) 2019/1242 Annex I){group}, declaration mode"
    elif w["source"] == "default":
        source = f"default weights of Regulation (EU) 2019/1242 Annex I{group}"
    else:
        source = f"weights given by the user{group} (config declaration_weights)"
    if w["renormalised"]:
        how = ("renormalised over the simulated missions × loadings (the given weights of this set sum to "
               f"{labels.value_text(w.get('weight_sum_before_renormalisation'), 4)}, scaled to 1)")
    else:
        how = "as given, not renormalised"
    if not declaration["declared_value"]:
        verdict = "no declared value (engineering run)"
    elif regulation:
        verdict = "the regulation's weighted value"
    else:
        verdict = "not the regulation's weighted value"
    short = ("regulation weights" if regulation else
             ("renormalised regulation weights" if w["source"] == "default" else "user weights")
             + (", renormalised" if w["renormalised"] and w["source"] != "default" else ""))
    return {"source": source, "how": how, "verdict": verdict, "regulation": regulation,
            "renormalised": bool(w["renormalised"]), "short": short,
            "sentence": f"Weights: {source}, {how}: {verdict}.",
            "legend": "weighted" if regulation else f"weighted ({short})"}


def _lookup(record, dotted: str):
    cur = record
    for part in dotted.split("."):
        if isinstance(cur, list) and part.isdigit() and int(part) < len(cur):
            cur = cur[int(part)]
        elif isinstance(cur, Mapping) and part in cur:
            cur = cur[part]
        else:
            return None
    return cur


def variant_info(vehicle_path: str, vehicle_id: str, description: str | None) -> dict | None:
    """Name, description, baseline and overrides of a technology variant (a vehicle YAML written by
    ``derive-variant``, whose first line holds its provenance), else ``None``.

    Each override lists the baseline's value next to the variant's (read from the baseline YAML named in
    the provenance, when it still exists).
    """
    from ..report.chain import text_provenance

    prov = text_provenance(vehicle_path)
    if not prov or prov.get("rule") != "derive-variant":
        return None
    params = prov.get("params") or {}
    base = next((e for e in prov.get("inputs", []) if e.get("role") == "base"), None)
    base_path = base.get("path") if base else None
    base_record = None
    if base_path and Path(base_path).is_file():
        try:
            base_record = load_vehicle(base_path)
        except InputError:
            base_record = None
    overrides = []
    for key, value in sorted((params.get("overrides") or {}).items()):
        overrides.append({"key": key, "label": labels.override_label(key), "value": labels.value_text(value),
                          "base_value": labels.value_text(_lookup(base_record, key)) if base_record else "–"})
    return {"name": params.get("name", vehicle_id), "description": description,
            "base_path": norm_path(base_path) if base_path else None,
            "base_id": Path(base_path).name.split(".")[0] if base_path else None, "overrides": overrides}


# ------------------------------------------------------------------------------------------------
# Audit report


def build_report_context(declaration_path: str, vehicle_path: str, summary_path: str, modal_paths: list[str],
                         artifact_paths: list[str], description: str | None = None) -> tuple[dict, dict[str, Figure]]:
    """Template context of the audit report and the figures (by id); raises :class:`InputError`."""
    declaration = read_declaration(declaration_path)
    vehicle = load_vehicle(vehicle_path)
    vehicle_id = Path(vehicle_path).name.split(".")[0]
    problems: list[Violation] = []
    if declaration["vehicle"]["id"] != vehicle_id:
        problems.append(Violation(file=declaration_path, column="vehicle.id", rule="declaration of the same vehicle",
                                  value=f"{declaration['vehicle']['id']} vs {vehicle_id} ({vehicle_path})"))
    if declaration.get("mode") == "declaration":
        # the method fixed the missions: take them from the record
        missions: dict[str, dict] = {}
        for res in declaration["results"]:
            m = missions.setdefault(res["mission"], {"name": res["mission"], "cycle": res["cycle"],
                                                     "mission_profile": res["mission_profile"], "loadings": []})
            m["loadings"].append(res["loading"])
        vehicle = dict(vehicle, missions=list(missions.values()))
    runs = vehicle_runs(vehicle)
    summary, summary_meta = read_artifact_checked(summary_path, SUMMARY_REQUIRED)
    rows = summary_rows(summary, runs, summary_path)

    # the declaration must follow from this summary
    for res in declaration["results"]:
        key = (res["mission"], res["loading"])
        if key not in rows:
            problems.append(Violation(file=declaration_path, column="results", rule="run present in the summary",
                                      value=f"{key[0]}/{key[1]}"))
            continue
        for col in ("co2_g_per_km", "fc_g_per_km"):
            a, b = float(res[col]), float(rows[key][col])
            if not math.isclose(a, b, rel_tol=DECLARATION_MATCH_RTOL, abs_tol=1e-9):
                problems.append(Violation(file=declaration_path, column=f"results.{col}",
                                          rule="declaration value equals the summary (declaration not stale)",
                                          value=f"{key[0]}/{key[1]}: {a} vs {b} in {summary_path}"))
    if problems:
        raise InputError(problems, context="report")

    artifacts: dict[str, tuple[str, pd.DataFrame, dict]] = {}
    errs: list[InputError] = []
    for p in artifact_paths:
        kind = artifact_kind(p)
        try:
            df, meta = read_artifact_checked(p, ARTIFACT_COLUMNS.get(kind, ()))
        except InputError as err:
            errs.append(err)
            continue
        if kind in artifacts:
            errs.append(InputError(Violation(file=p, rule="one artifact of each kind per vehicle",
                                             value=f"{kind} also given as {artifacts[kind][0]}")))
            continue
        artifacts[kind] = (p, df, meta)
    modal: dict[tuple[str, str], tuple[str, pd.DataFrame, dict]] = {}
    for p in modal_paths:
        try:
            key = modal_mod.run_key(p)
        except ValueError as err:
            errs.append(InputError(Violation(file=p, rule="modal file named <mission>.<loading>.modal.parquet",
                                             value=str(err))))
            continue
        if key not in rows:
            errs.append(InputError(Violation(file=p, rule="modal run is a (mission, loading) of the vehicle",
                                             value=f"{key[0]}/{key[1]}")))
            continue
        try:
            df, meta = read_artifact_checked(p, ())
        except InputError as err:
            errs.append(err)
            continue
        missing = modal_mod.missing_quantities(df)
        if missing:
            errs.append(InputError([Violation(file=p, column=c, rule="required column of the modal artifact")
                                    for c in missing]))
            continue
        modal[key] = (p, df, meta)
    if errs:
        raise InputError.merge(errs, context="report")

    figures: dict[str, Figure] = {}

    def add(fig: Figure) -> Figure:
        figures[fig.id] = fig
        return fig

    grid = artifacts.get("fuel_map_grid", (None, None, None))[1]
    full_load = artifacts.get("full_load", (None, None, None))[1]
    points = artifacts.get("fuel_map", (None, None, None))[1]
    contours = plots.FuelMapContours(grid)  # once: drawn by the fuel map and every operating-point figure

    # summary
    summary_rows_ctx = []
    share_columns = [c for c in labels.QUANTITIES if c.startswith("time_share_") and c in summary.columns]
    share_columns += sorted(c for c in summary.columns if "share" in c and c not in share_columns)
    fuel = declaration["fuel"]
    columns = SUMMARY_COLUMNS + fc_columns_for(fuel["consumption_unit"])
    for m, prof, l in runs:
        r = rows[(m, l)]
        summary_rows_ctx.append({"mission": m, "mission_profile": prof, "loading": l,
                                 "cols": {c: float(r[c]) for c, _ in columns},
                                 "shares": {c: float(r[c]) for c in share_columns}})
    weighted = declaration["weighted"]
    weighting_ctx = weighting_statement(declaration)
    co2_fig = add(Figure(
        id="fig-co2-summary", kind="co2-summary",
        caption="CO₂ per mission and loading [g/km] from the simulation summary; dashed: mission-profile-weighted "
                f"result of the declaration ({weighting_ctx['short']}).",
        svg=Markup(plots.co2_summary_svg("fig-co2-summary",
                                         [{"mission": m, "loading": l, "co2_g_per_km": rows[(m, l)]["co2_g_per_km"]}
                                          for m, _, l in runs], weighted["co2_g_per_km"],
                                         weighting_ctx["legend"]))))

    # missions
    energy_columns = [c for c in labels.QUANTITIES if c.startswith("e_") and c in summary.columns]
    energy_columns += sorted(c for c in summary.columns
                             if c.startswith("e_") and c.endswith("_kwh") and c not in energy_columns)
    missions_ctx = []
    speed_dev, extrap, energy_bal = [], [], []
    for mission in vehicle["missions"]:
        m = mission["name"]
        mruns = []
        series = []
        for l in mission["loadings"]:
            r = rows[(m, l)]
            series.append((l, plots.energy_groups({c: r[c] for c in energy_columns})))
            run = {"loading": l, "payload_kg": float(r["loading_kg"]), "energy": {c: float(r[c]) for c in energy_columns},
                   "figures": [], "modal_note": None}
            eb = energy_balance({c: r[c] for c in energy_columns})
            energy_bal.append({"mission": m, "loading": l, **eb, "passed": eb["relative_error"] <= ENERGY_BALANCE_LIMIT})
            if (m, l) in modal:
                mp, mdf, mmeta = modal[(m, l)]
                view = modal_mod.modal_view(mdf)
                cols = modal_mod.resolve(mdf)
                rid = f"{_safe_id(m)}-{_safe_id(l)}"
                data = {"mission": m, "loading": l}
                # traces drawn from the per-bucket extremes (<= TRACE_POINTS per series, peaks kept)
                ia = modal_mod.envelope_indices([view["speed_target_kmh"], view["speed_kmh"], view["altitude_m"]],
                                                TRACE_POINTS)
                ib = modal_mod.envelope_indices([view["gear"], view["engine_speed_rpm"]], TRACE_POINTS)
                pick = (lambda a, i: None if a is None else a[i])
                run["figures"].append(add(Figure(
                    id=f"fig-speed-{rid}", kind="speed-altitude", data=data,
                    caption=f"{m} · {l}: target and actual vehicle speed and altitude over distance.",
                    svg=Markup(plots.speed_altitude_svg(f"fig-speed-{rid}", pick(view["distance_m"], ia),
                                                        pick(view["speed_target_kmh"], ia),
                                                        pick(view["speed_kmh"], ia), pick(view["altitude_m"], ia))))))
                run["figures"].append(add(Figure(
                    id=f"fig-gear-{rid}", kind="gear-engine-speed", data=data,
                    caption=f"{m} · {l}: engaged gear and engine speed over time.",
                    svg=Markup(plots.gear_engine_speed_svg(f"fig-gear-{rid}", pick(view["time_s"], ib),
                                                           pick(view["gear"], ib),
                                                           pick(view["engine_speed_rpm"], ib))))))
                n_op = t_op = None
                if view["engine_speed_rpm"] is not None and view["engine_torque_nm"] is not None:
                    n_op, t_op = modal_mod.unique_operating_points(view["engine_speed_rpm"], view["engine_torque_nm"],
                                                                   OP_SPEED_STEP_RPM, OP_TORQUE_STEP_NM)
                run["figures"].append(add(Figure(
                    id=f"fig-opp-{rid}", kind="operating-points", data=data,
                    caption=f"{m} · {l}: engine operating points (rounded to {OP_SPEED_STEP_RPM:.0f} rpm × "
                            f"{OP_TORQUE_STEP_NM:.0f} N·m, deduplicated) on the "
                            "fuel map [g/h] with the full-load and motoring curves.",
                    svg=Markup(plots.operating_points_svg(f"fig-opp-{rid}", grid, full_load, n_op, t_op,
                                                                          contours)))))
                absent = [q for q in ("speed_target_kmh", "speed_kmh", "gear", "engine_speed_rpm", "engine_torque_nm")
                          if q not in cols]
                if absent:
                    run["modal_note"] = "Not recorded in the modal data: " + ", ".join(absent) + "."
                if "speed_target_kmh" in cols and "speed_kmh" in cols:
                    dur = modal_mod.step_durations(view["time_s"], view["dt_s"])
                    slowing = (mdf["driver_action"].astype(str).isin(modal_mod.DECELERATING_ACTIONS).to_numpy()
                               if "driver_action" in mdf.columns else None)
                    speed_dev.append({"mission": m, "loading": l, "driver_action": slowing is not None,
                                      **modal_mod.speed_tracking_stats(view["speed_target_kmh"], view["speed_kmh"],
                                                                       dur, SPEED_BAND_KMH, slowing)})
                for flag, count in modal_mod.flag_counts(mdf).items():
                    extrap.append({"scope": f"{m}/{l} steps", "scope_text": f"{m} · {l}: simulation steps",
                                   "flag": flag, "flag_text": labels.label(flag), "count": count, "total": len(mdf)})
            mruns.append(run)
        efig = add(Figure(
            id=f"fig-energy-{_safe_id(m)}", kind="energy-breakdown", data={"mission": m},
            caption=f"{m}: energy over the cycle by destination [kWh] (drivetrain losses = gearbox and axle + "
                    "retarder + clutch; vehicle inertia and gradient may be negative).",
            svg=Markup(plots.energy_breakdown_svg(f"fig-energy-{_safe_id(m)}", series))))
        missions_ctx.append({"mission": m, "mission_profile": mission["mission_profile"], "cycle": mission["cycle"],
                             "runs": mruns, "energy_figure": efig})

    # components
    fuel_map_fig = None
    fuel_map_info = []
    if grid is not None or points is not None:
        fuel_map_fig = add(Figure(
            id="fig-fuel-map", kind="fuel-map",
            caption="Engine fuel map [g/h] interpolated on the dense grid (inside the convex hull of the measured "
                    "points), measured points, full-load and motoring curves.",
            svg=Markup(plots.fuel_map_svg("fig-fuel-map", grid, full_load, points, contours))))
    fuel_map_policy = []
    fuel_map_coverage = []
    if "fuel_map" in artifacts:
        meta = artifacts["fuel_map"][2]
        fuel_map_info.append(("measured points", str(len(points))))
        ext = meta.get("extrapolation")
        if isinstance(ext, Mapping):
            policy = ext.get("policy")
            rules = ext.get("rules") if isinstance(ext.get("rules"), Mapping) else {}
            if policy is not None:
                fuel_map_info.append(("extrapolation policy", f"{policy}: {_prose(rules.get(policy, ''))}".rstrip(": ")))
            fuel_map_policy = _meta_rows({k: v for k, v in ext.items() if k not in ("policy", "rules")})
            fuel_map_policy += [(f"policy {k}{' (applied)' if k == policy else ''}", _prose(v))
                                for k, v in sorted(rules.items())]
        elif ext is not None:
            fuel_map_info.append(("extrapolation policy", _prose(labels.value_text(ext))))
        cov = meta.get("coverage")
        if isinstance(cov, Mapping):
            fuel_map_coverage = _meta_rows(cov)
        elif cov is not None:
            fuel_map_coverage = [("coverage", _prose(labels.value_text(cov)))]
    loss_fig, loss_rows = None, []
    if "loss_map" in artifacts:
        lm = artifacts["loss_map"][1]
        loss_fig = add(Figure(
            id="fig-loss-maps", kind="loss-maps",
            caption="Torque loss over input torque at a mid-range input speed: each gear of the gearbox (left) "
                    "and the axle (right, on its own scale: its input torque is the gearbox output torque); gears "
                    "with equal losses draw on top of each other (gear numbers at the line ends where they differ).",
            svg=Markup(plots.loss_maps_svg("fig-loss-maps", lm))))
        for g in sorted(int(x) for x in pd.unique(lm["gear"])):
            d = lm[lm["gear"] == g]
            loss_rows.append({"gear": g, "label": "axle" if g == 0 else f"gear {g}",
                              "n_speeds": int(d["input_speed_rpm"].nunique()),
                              "n_torques": int(d["input_torque_nm"].nunique()),
                              "speed_min": float(d["input_speed_rpm"].min()), "speed_max": float(d["input_speed_rpm"].max()),
                              "torque_min": float(d["input_torque_nm"].min()),
                              "torque_max": float(d["input_torque_nm"].max()),
                              "max_loss_nm": float(d["torque_loss_nm"].max()),
                              "extrapolated": int(np.asarray(d["extrapolated"], dtype=bool).sum())})
            extrap.append({"scope": f"loss map {'axle' if g == 0 else f'gear {g}'}",
                           "scope_text": f"loss map, {'axle' if g == 0 else f'gear {g}'}",
                           "flag": "extrapolated grid points", "flag_text": "grid points extrapolated beyond the tests",
                           "count": loss_rows[-1]["extrapolated"], "total": len(d)})
    if grid is not None and "inside_hull" in grid.columns:
        extrap.append({"scope": "fuel map grid", "scope_text": "fuel map, dense grid", "flag": "outside convex hull",
                       "flag_text": "grid points outside the convex hull of the measured points",
                       "count": int((~np.asarray(grid["inside_hull"], dtype=bool)).sum()), "total": len(grid)})
    alt_fig, alt_rows = None, []
    if "alternator_map" in artifacts:
        alt = artifacts["alternator_map"][1]
        alt_fig = add(Figure(id="fig-alternator-map", kind="alternator-map",
                             caption="Alternator efficiency over electrical power at the grid speeds; dots: measured "
                                     "(ISO 8854) points.",
                             svg=Markup(plots.alternator_map_svg("fig-alternator-map", alt))))
        for n, d in alt.groupby("alternator_speed_rpm", sort=True):
            alt_rows.append({"speed": float(n), "points": len(d), "eff_min": float(d["efficiency"].min()),
                             "eff_max": float(d["efficiency"].max())})
    whr_fig, whr_info = None, None
    if "whr_map" in artifacts:
        whr = artifacts["whr_map"][1]
        whr_fig = add(Figure(id="fig-whr-map", kind="whr-map",
                             caption="Waste-heat recovery electrical power over exhaust enthalpy flow (seed Eq. 1), "
                                     "coloured by exhaust temperature.",
                             svg=Markup(plots.whr_map_svg("fig-whr-map", whr))))
        whr_info = {"points": len(whr), "p_max": float(whr["electrical_power_kw"].max()),
                    "eff_mean": float(whr["whr_efficiency"].mean())}

    # provenance: everything this page read
    raw_inputs, derived = walk_provenance([vehicle_path, summary_path, *modal_paths, *artifact_paths])
    derived.append({"path": norm_path(declaration_path), "sha256": sha256_file(declaration_path),
                    "bytes": Path(declaration_path).stat().st_size, "rule": "declare",
                    "package_version": declaration["software"]["package_version"],
                    "code_hash": declaration["software"]["code_hash"],
                    "inputs": sorted(f["path"] for f in declaration["raw_inputs"])})
    derived.sort(key=lambda a: a["path"])
    for a in derived:
        a["snakemake_rule"] = labels.snakemake_rule(a["rule"], a["path"])
    raw_paths = {f["path"] for f in raw_inputs}
    for f in declaration["raw_inputs"]:
        if f["path"] not in raw_paths:
            raw_inputs.append(f)
    raw_inputs.sort(key=lambda f: f["path"])

    warnings = _warnings_from_meta(summary_path, summary_meta)
    for p, _, meta in list(artifacts.values()) + list(modal.values()):
        warnings += _warnings_from_meta(p, meta)
    checks = [{**c, "detail_text": labels.details_text(c["detail"]),
               "run_text": labels.check_text(c["name"])[0], "what": labels.check_text(c["name"])[1]}
              for c in declaration["checks"]]
    for c in checks:
        if not c["passed"]:
            warnings.append({"source": norm_path(declaration_path), "text": f"check failed: {c['name']}"})

    whtc = declaration["whtc"]
    by_mission = [{k: r.get(k) for k in ("mission_profile", "correction_factor", "engine_electric_power_kw",
                                         "weight_urban", "weight_rural", "weight_motorway")}
                  for r in whtc["by_mission"]]
    subcycles = whtc["subcycles"]
    sub_cols = [{"key": c, "heading": labels.heading(c)}
                for c in ("subcycle", "measured_fuel_g", "interpolated_fuel_g", "correction_factor",
                          "correction_factor_declared", "electrical_energy_kwh", "duration_s")
                if subcycles and all(c in r for r in subcycles)]
    components = declaration["components"]
    comp_ctx = {**components,
                "auxiliaries": [{"name": a.get("name"), "type": a["type"],
                                 "power_w": a.get("power_w", a.get("electrical_power_w"))}
                                for a in components["auxiliaries"]],
                "engine_rows": _component_rows(components["engine"]),
                "gearbox_rows": _component_rows(components["gearbox"])}

    context = {
        "software": {"package_version": __version__, "code_hash": module_source_hash(REPORT_MODULES)},
        "vehicle": {"id": vehicle_id, "name": vehicle.get("name"), "category": vehicle["category"],
                    "synthetic": bool(vehicle.get("synthetic", False))},
        "variant": variant_info(vehicle_path, vehicle_id, description),
        "declaration_path": norm_path(declaration_path),
        "declaration_sha256": sha256_file(declaration_path),
        "weighted": weighted,
        "weighting": declaration["weighting"],
        "weighting_text": weighting_ctx,
        "run_type": declaration["run_type"],
        "mode": declaration["mode"],
        "mode_statement": declaration["mode_statement"],
        "declaration_mode": declaration["declaration_mode"],
        "declared_value": declaration["declared_value"],
        "run_type_reasons": declaration["run_type_reasons"],
        "all_checks_passed": declaration["all_checks_passed"],
        "failed_checks": sum(1 for c in checks if not c["passed"]),
        "summary_columns": _columns(SUMMARY_COLUMNS),
        "fc_columns": _columns(fc_columns_for(fuel["consumption_unit"])),
        "share_headings": {c: labels.heading(c) for c in share_columns},
        "energy_headings": {c: labels.label(c) for c in energy_columns},
        "fuel": fuel,
        "summary_rows": summary_rows_ctx,
        "share_columns": share_columns,
        "co2_figure": co2_fig,
        "energy_columns": energy_columns,
        "missions": missions_ctx,
        "components": comp_ctx,
        "fuel_map_figure": fuel_map_fig,
        "fuel_map_info": fuel_map_info,
        "fuel_map_policy": fuel_map_policy,
        "fuel_map_coverage": fuel_map_coverage,
        "whtc": {"by_mission": by_mission, "subcycles": subcycles},
        "whtc_sub_columns": sub_cols,
        "loss_map_figure": loss_fig,
        "loss_map_rows": loss_rows,
        "alternator_figure": alt_fig,
        "alternator_rows": alt_rows,
        "whr_figure": whr_fig,
        "whr_info": whr_info,
        "raw_inputs": raw_inputs,
        "artifacts": derived,
        "versions": _versions(),
        "checks": checks,
        "energy_balance": energy_bal,
        "energy_balance_limit": ENERGY_BALANCE_LIMIT,
        "extrapolation": extrap,
        "speed_deviation": speed_dev,
        "speed_band": SPEED_BAND_KMH,
        "warnings": warnings,
    }
    return context, figures


def render_report(declaration_path: str, vehicle_path: str, summary_path: str, modal_paths: list[str],
                  artifact_paths: list[str], description: str | None = None) -> tuple[str, dict[str, Figure]]:
    """HTML text of the audit report and its figures (``description``: of a technology variant)."""
    context, figures = build_report_context(declaration_path, vehicle_path, summary_path, modal_paths,
                                            artifact_paths, description)
    return render("audit_report.html.j2", **context), figures


#: Figures written by ``--plots-dir`` for Snakemake's report (file name pattern -> figure id pattern).
STANDALONE_KINDS = ("co2-summary", "energy-breakdown", "operating-points", "fuel-map")


def write_standalone_svgs(figures: Mapping[str, Figure], folder: str | Path) -> list[Path]:
    """Write the key plots as standalone SVG files ``<figure id>.svg`` (ids are stable, see docs/reports.md)."""
    out = []
    for fid in sorted(figures):
        fig = figures[fid]
        if fig.kind not in STANDALONE_KINDS:
            continue
        path = Path(folder) / f"{fid}.svg"
        write_text_atomic('<?xml version="1.0" encoding="utf-8" standalone="no"?>\n' + str(fig.svg), path)
        out.append(path)
    return out


# ------------------------------------------------------------------------------------------------
# Comparison


def change_percent(value: float, baseline: float) -> float:
    """Relative change [%] = 100·(value − baseline)/baseline (negative = saving, seed Tables 6 and 7).

    >>> round(change_percent(288.2, 290.1), 2)  # seed Table 6: DCT against AMT
    -0.65
    """
    return 100.0 * (float(value) - float(baseline)) / float(baseline)


COMPARISON_COLUMNS = ("baseline", "vehicle", "role", "mission", "loading", "fc_g_per_km", "fc_l_per_100km",
                      "co2_g_per_km", "co2_g_per_tkm", "fc_change_percent", "fc_saving_percent",
                      "co2_change_percent", "co2_saving_percent")
COMPARISON_UNITS = {"fc_g_per_km": "g/km", "fc_l_per_100km": "l/100km", "co2_g_per_km": "g/km",
                    "co2_g_per_tkm": "g/tkm", "fc_change_percent": "%", "fc_saving_percent": "%",
                    "co2_change_percent": "%", "co2_saving_percent": "%"}


def compare_summaries(baselines: Mapping[str, tuple[str, pd.DataFrame]],
                      variants: Mapping[str, tuple[str, pd.DataFrame, str]]) -> pd.DataFrame:
    """Comparison table (columns :data:`COMPARISON_COLUMNS`).

    Parameters
    ----------
    baselines : mapping
        name -> (summary path, summary frame).
    variants : mapping
        name -> (summary path, summary frame, baseline name).

    Each variant must have exactly its baseline's (mission, loading) set.  Rows: per baseline (sorted),
    the baseline's runs (change 0) then each variant (sorted) in the baseline's run order.
    """
    problems: list[Violation] = []
    out = []
    for bname in sorted(baselines):
        bpath, bdf = baselines[bname]
        bkeys = list(zip(bdf["mission"].astype(str), bdf["loading"].astype(str)))
        brow = {k: r for k, r in zip(bkeys, bdf.to_dict("records"))}
        members = [(bname, "baseline", bpath, bdf)] + [
            (v, "variant", variants[v][0], variants[v][1]) for v in sorted(variants) if variants[v][2] == bname]
        for vname, role, vpath, vdf in members:
            vkeys = list(zip(vdf["mission"].astype(str), vdf["loading"].astype(str)))
            if set(vkeys) != set(bkeys) or len(vkeys) != len(set(vkeys)):
                problems.append(Violation(
                    file=vpath, column="mission, loading",
                    rule=f"variant simulates exactly the (mission, loading) set of its baseline {bname}",
                    value="missing: " + ", ".join(f"{m}/{l}" for m, l in sorted(set(bkeys) - set(vkeys))) +
                          "; extra: " + ", ".join(f"{m}/{l}" for m, l in sorted(set(vkeys) - set(bkeys)))))
                continue
            vrow = {k: r for k, r in zip(vkeys, vdf.to_dict("records"))}
            for key in bkeys:
                r, b = vrow[key], brow[key]
                fc_ch = change_percent(r["fc_g_per_km"], b["fc_g_per_km"])
                co2_ch = change_percent(r["co2_g_per_km"], b["co2_g_per_km"])
                out.append({"baseline": bname, "vehicle": vname, "role": role, "mission": key[0], "loading": key[1],
                            "fc_g_per_km": float(r["fc_g_per_km"]), "fc_l_per_100km": float(r["fc_l_per_100km"]),
                            "co2_g_per_km": float(r["co2_g_per_km"]), "co2_g_per_tkm": float(r["co2_g_per_tkm"]),
                            "fc_change_percent": fc_ch, "fc_saving_percent": -fc_ch + 0.0,  # + 0.0: no negative zero
                            "co2_change_percent": co2_ch, "co2_saving_percent": -co2_ch + 0.0})
    if problems:
        raise InputError(problems, context="compare")
    return pd.DataFrame(out, columns=list(COMPARISON_COLUMNS))


#: Headings of the comparison table's number columns.
COMPARISON_HEADINGS = {k: labels.heading(k) for k in COMPARISON_UNITS}


def _name_value(items: list[str], what: str) -> dict[str, str]:
    out, problems = {}, []
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not re.fullmatch(r"[A-Za-z0-9-]+", name) or not value:
            problems.append(Violation(file=f"--{what}", rule="NAME=VALUE with NAME matching ^[A-Za-z0-9-]+$",
                                      value=item))
        elif name in out:
            problems.append(Violation(file=f"--{what}", rule="each NAME once", value=name))
        else:
            out[name] = value
    if problems:
        raise InputError(problems)
    return out


def _weighted_rows(names: list[tuple[str, str]], declarations: Mapping[str, tuple[str, dict]],
                   baseline: str) -> list[dict]:
    """Declared (weighted) CO2 per vehicle with its change against the baseline's, for the comparison page.

    A change is given only when both values are declared values with the same kind of weights (both the
    regulation's, or both renormalised default weights with the same weights used); otherwise the two
    numbers are not comparable and the change is left empty with the reason.
    """
    out = []
    base = declarations.get(baseline)
    for name, role in names:
        if name not in declarations:
            continue
        path, rec = declarations[name]
        w = weighting_statement(rec)
        weighted = rec["weighted"] or {}
        row = {"vehicle": name, "role": role, "declared": bool(rec["declared_value"]),
               "co2_g_per_km": weighted.get("co2_g_per_km"), "co2_g_per_tkm": weighted.get("co2_g_per_tkm"),
               "weights": w["short"] if rec["declared_value"] else "engineering run: no declared value",
               "regulation": w["regulation"], "change": None, "note": ""}
        if base is not None and rec["declared_value"] and base[1]["declared_value"]:
            same = ([(x["mission"], x["loading"], x["weight"]) for x in rec["weighting"]["weights"]] ==
                    [(x["mission"], x["loading"], x["weight"]) for x in base[1]["weighting"]["weights"]])
            if same:
                row["change"] = change_percent(weighted["co2_g_per_km"], base[1]["weighted"]["co2_g_per_km"]) + 0.0
            else:
                row["note"] = "weights differ from the baseline's: no change given"
        out.append(row)
    return out


def run_compare(baseline_args: list[str], variant_args: list[str], variant_base_args: list[str],
                description_args: list[str], declaration_args: list[str] | None = None
                ) -> tuple[pd.DataFrame, str, dict, dict[str, Figure]]:
    """Comparison frame, HTML, provenance record and figures from the command-line pairs."""
    bmap = _name_value(baseline_args, "baseline")
    vmap = _name_value(variant_args, "variant")
    vbase = _name_value(variant_base_args, "variant-base")
    descr = _name_value(description_args, "description")
    dmap = _name_value(declaration_args or [], "declaration")
    problems = []
    if not bmap:
        problems.append(Violation(file="--baseline", rule="at least one baseline"))
    for name in sorted(set(bmap) & set(vmap)):
        problems.append(Violation(file="--variant", rule="a name is a baseline or a variant, not both", value=name))
    for v in sorted(vmap):
        if v in vbase:
            if vbase[v] not in bmap:
                problems.append(Violation(file="--variant-base", rule="baseline given with --baseline",
                                          value=f"{v}={vbase[v]}"))
        elif len(bmap) != 1:
            problems.append(Violation(file="--variant-base", rule="with several baselines each variant names its own",
                                      value=v))
    for v in sorted(set(vbase) - set(vmap)):
        problems.append(Violation(file="--variant-base", rule="names a --variant", value=v))
    for v in sorted(set(dmap) - set(vmap) - set(bmap)):
        problems.append(Violation(file="--declaration", rule="names a --baseline or --variant", value=v))
    if problems:
        raise InputError(problems, context="compare")
    needed = ("mission", "loading", "fc_g_per_km", "fc_l_per_100km", "co2_g_per_km", "co2_g_per_tkm")
    errs: list[InputError] = []
    baselines, variants = {}, {}
    for name, path in bmap.items():
        try:
            baselines[name] = (path, read_artifact_checked(path, needed)[0])
        except InputError as err:
            errs.append(err)
    only = next(iter(bmap)) if len(bmap) == 1 else None
    for name, path in vmap.items():
        try:
            variants[name] = (path, read_artifact_checked(path, needed)[0], vbase.get(name, only))
        except InputError as err:
            errs.append(err)
    declarations = {}
    for name, path in sorted(dmap.items()):
        try:
            declarations[name] = (path, read_declaration(path))
        except InputError as err:
            errs.append(err)
    if errs:
        raise InputError.merge(errs, context="compare")
    comp = compare_summaries(baselines, variants)

    figures = {}
    bctx = []
    for bname in sorted(baselines):
        sub = comp[comp["baseline"] == bname]
        fid = f"fig-comparison-{_safe_id(bname)}"
        fig = Figure(id=fid, kind="comparison", data={"baseline": bname},
                     caption=f"Fuel consumption change of each variant against {bname} per mission and loading "
                             "[%] (negative = saving).",
                     svg=Markup(plots.comparison_svg(fid, sub)))
        figures[fid] = fig
        members = [(bname, "baseline")] + [(v, "variant") for v in sorted(variants) if variants[v][2] == bname]
        bctx.append({"name": bname, "figure": fig, "rows": sub.to_dict("records"),
                     "weighted": _weighted_rows(members, declarations, bname),
                     "variants": [{"name": v, "description": descr.get(v)} for v in sorted(variants)
                                  if variants[v][2] == bname]})
    inputs_ctx = ([{"vehicle": n, "role": "baseline", "path": norm_path(p), "sha256": sha256_file(p)}
                   for n, (p, _) in sorted(baselines.items())] +
                  [{"vehicle": n, "role": "variant", "path": norm_path(v[0]), "sha256": sha256_file(v[0])}
                   for n, v in sorted(variants.items())] +
                  [{"vehicle": n, "role": "declaration", "path": norm_path(p), "sha256": sha256_file(p)}
                   for n, (p, _) in sorted(declarations.items())])
    html = render("comparison.html.j2", baselines=bctx, inputs=inputs_ctx, headings=COMPARISON_HEADINGS,
                  software={"package_version": __version__, "code_hash": module_source_hash(REPORT_MODULES)})
    inputs = {f"baseline:{n}": p for n, (p, _) in baselines.items()}
    inputs.update({f"variant:{n}": v[0] for n, v in variants.items()})
    inputs.update({f"declaration:{n}": p for n, (p, _) in declarations.items()})
    prov = provenance_record("compare", inputs,
                             params={"variant_base": {n: v[2] for n, v in sorted(variants.items())},
                                     "descriptions": descr},
                             code_modules=REPORT_MODULES)
    return comp, html, prov, figures


# ------------------------------------------------------------------------------------------------
# CLI


def main(argv: list[str]) -> int:
    name, rest = argv[0], argv[1:]
    if name == "compare":
        p = argparse.ArgumentParser(prog=f"python -m pipeline {name}", description=cli_description(name))
        p.add_argument("--baseline", action="append", default=[], metavar="NAME=SUMMARY", required=True,
                       help="baseline vehicle NAME and its simulation summary.parquet (repeatable; required)")
        p.add_argument("--variant", action="append", default=[], metavar="NAME=SUMMARY",
                       help="technology variant NAME and its summary.parquet; it must simulate exactly its "
                            "baseline's missions and loadings (repeatable; default: none)")
        p.add_argument("--variant-base", action="append", default=[], metavar="VARIANT=BASELINE",
                       help="baseline of a variant; required for every variant when there are several "
                            "baselines (repeatable; default: the only baseline)")
        p.add_argument("--description", action="append", default=[], metavar="NAME=TEXT",
                       help="one-line description of a variant shown on the page (repeatable; default: none)")
        p.add_argument("--declaration", action="append", default=[], metavar="NAME=DECLARATION",
                       help="declaration JSON of a baseline or variant: adds its declared (weighted) CO2 "
                            "[g/km, g/tkm] and the weights used (repeatable; default: none)")
        p.add_argument("--out-parquet", required=True, metavar="PATH",
                       help="comparison table to write (results/comparison.parquet; required)")
        p.add_argument("--out-html", required=True, metavar="PATH",
                       help="comparison page to write (results/reports/comparison.html; required)")
        p.add_argument("--plots-dir", metavar="DIR",
                       help="also write the plots as standalone SVG files here (for snakemake --report; "
                            "default: not written)")
        args = p.parse_args(rest)
        comp, html, prov, figures = run_compare(args.baseline, args.variant, args.variant_base, args.description,
                                                args.declaration)
        write_artifact(comp, args.out_parquet, prov, units=COMPARISON_UNITS)
        if args.plots_dir:
            for fid, fig in sorted(figures.items()):
                write_text_atomic('<?xml version="1.0" encoding="utf-8" standalone="no"?>\n' + str(fig.svg),
                                  Path(args.plots_dir) / f"{fid}.svg")
        write_text_atomic(html, args.out_html)
        return 0
    p = argparse.ArgumentParser(prog=f"python -m pipeline {name}", description=cli_description(name))
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--declaration", metavar="PATH",
                        help="declaration JSON of the vehicle to report (results/declarations/<vehicle>.json; this "
                             "or --declaration-out is required)")
    source.add_argument("--declaration-out", metavar="PATH",
                        help="write the vehicle's declaration here first, as `declare --out` does (with its "
                             "--whtc-by-mission, --whtc-correction, --weights, --weighting-group, --renormalise), "
                             "and report it: one process for both (the workflow's declare_and_report)")
    p.add_argument("--vehicle", required=True, metavar="PATH",
                   help="vehicle YAML (inputs/vehicles/<id>.yaml, or results/variants/<id>.yaml of a variant; "
                        "required)")
    p.add_argument("--summary", required=True, metavar="PATH",
                   help="simulation summary (results/simulation/<batch>/<vehicle>/summary.parquet; required)")
    p.add_argument("--modal", action="append", default=[], metavar="PATH",
                   help="modal result <mission>.<loading>.modal.parquet of a run, for its traces and "
                        "operating points (repeatable; default: none, traces not shown)")
    p.add_argument("--artifact", action="append", default=[], metavar="PATH",
                   help="component artifact (fuel_map, fuel_map_grid, full_load, loss_map, alternator_map, "
                        "whr_map ... .parquet, recognised by file name; repeatable; default: none)")
    p.add_argument("--description", metavar="TEXT",
                   help="description of a technology variant, shown in the title with its overrides "
                        "(default: none)")
    p.add_argument("--out", required=True, metavar="PATH",
                   help="HTML page to write (results/reports/<vehicle>.html; required)")
    p.add_argument("--plots-dir", metavar="DIR",
                   help="also write the key plots as standalone SVG files here (for snakemake --report; "
                        "default: not written)")
    declaration = p.add_argument_group("declaration (with --declaration-out)")
    from .declare import add_declaration_options, write_declaration

    add_declaration_options(declaration, required=False)
    args = p.parse_args(rest)
    if args.declaration_out:
        if not args.whtc_by_mission:
            p.error("--declaration-out needs --whtc-by-mission")
        write_declaration(args, args.declaration_out)
        args.declaration = args.declaration_out
    html, figures = render_report(args.declaration, args.vehicle, args.summary, list(args.modal), list(args.artifact),
                                  args.description)
    if args.plots_dir:
        write_standalone_svgs(figures, args.plots_dir)
    write_text_atomic(html, args.out)
    return 0
