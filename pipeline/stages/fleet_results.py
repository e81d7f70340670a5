"""Subcommands ``fleet-dataset`` and ``fleet-report``: a fleet's results as one Parquet dataset, and its report.

``python -m pipeline fleet-dataset --fleet inputs/fleets/<fleet>.yaml --inputs-root inputs --batch
results/simulation/fleet-<fleet>-001 [--batch ...] --out results/fleet/<fleet>/summary --vehicles-out
results/fleet/<fleet>/vehicles.parquet``

collects the summaries the simulation batches wrote for the fleet's vehicles into a hive-partitioned Parquet
dataset, one file ``vehicle=<id>/part-0.parquet`` per vehicle (one row per mission x loading, the summary's
columns plus ``base`` and one ``choice_<option>`` column per technology option), which pyarrow, pandas and
DuckDB read as one table::

    pyarrow.dataset.dataset("results/fleet/<fleet>/summary", partitioning="hive").to_table()
    pandas.read_parquet("results/fleet/<fleet>/summary")
    duckdb: SELECT * FROM read_parquet('results/fleet/<fleet>/summary/*/*.parquet', hive_partitioning = true)

and ``vehicles.parquet``, one row per vehicle: its choices and its mission-profile-weighted CO2 and fuel
(:func:`vehicle_weighted`; the declaration's default weights, Regulation (EU) 2019/1242 Annex I, renormalised
over the simulated missions x loadings).  Every file carries its provenance (the vehicle's summary and the
fleet file with their SHA-256).

``python -m pipeline fleet-report --fleet inputs/fleets/<fleet>.yaml --dataset results/fleet/<fleet>/summary
--vehicles results/fleet/<fleet>/vehicles.parquet --effects-out results/fleet/<fleet>/effects.parquet
--out results/reports/fleets/<fleet>.html [--plots-dir DIR]``

renders the fleet report: the distribution of the weighted CO2 over the fleet and per mission x loading, each
technology option's effect across the fleet (:func:`option_effects`) and the best combinations.
"""
from __future__ import annotations

import argparse
import sys
import shutil
import tempfile
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

from .. import __version__
from ..errors import InputError, OutputError, Violation
from ..provenance import module_source_hash, portable_path, provenance_record, read_artifact, write_artifact

CODE_MODULES = ("pipeline.stages.fleet_results", "pipeline.fleet", "pipeline.stages.declare")
#: Number of vehicles listed as the fleet's best combinations.
BEST_COUNT = 10
VEHICLE_UNITS = {"co2_g_per_km": "g/km", "co2_g_per_tkm": "g/tkm", "fc_g_per_km": "g/km", "payload_t": "t"}
EFFECT_UNITS = {"mean_change_percent": "%", "min_change_percent": "%", "max_change_percent": "%"}


def choice_column(option: str) -> str:
    """Column of an option's choice in the fleet tables: ``choice_<option>`` with ``-`` as ``_``.

    >>> choice_column("axle-ratio")
    'choice_axle_ratio'
    """
    return "choice_" + option.replace("-", "_")


def vehicle_weighted(summary: pd.DataFrame, vehicle: Mapping, source: str) -> dict:
    """Mission-profile-weighted CO2 [g/km, g/tkm] and FC [g/km] of one vehicle from its summary rows.

    The declaration's default weights for the vehicle's category (:func:`pipeline.stages.declare.resolve_weights`:
    Regulation (EU) 2019/1242 Annex I), renormalised over the simulated set; CO2 and payload weighted
    separately (:func:`pipeline.stages.declare.weighted_co2`).
    """
    from .declare import resolve_weights, weighted_co2

    profile = {m["name"]: m["mission_profile"] for m in vehicle.get("missions", [])}
    runs = [(str(m), profile.get(str(m), ""), str(l)) for m, l in zip(summary["mission"], summary["loading"])]
    weights, record = resolve_weights(runs, vehicle, source, renormalise=True)
    rows = [{"weight": weights[(m, l)], "co2_g_per_km": r["co2_g_per_km"], "fc_g_per_km": r["fc_g_per_km"],
             "payload_kg": r["loading_kg"]} for (m, _, l), r in zip(runs, summary.to_dict("records"))]
    w = weighted_co2(rows)
    return {"co2_g_per_km": w["co2_g_per_km"], "co2_g_per_tkm": w["co2_g_per_tkm"], "fc_g_per_km": w["fc_g_per_km"],
            "payload_t": w["payload_t"], "weighting_group": record.get("weighting_group"),
            "renormalised": bool(record.get("renormalised"))}


# ------------------------------------------------------------------------------------------------
# The dataset


def _summaries(fleet, batch_dirs: list[str]) -> dict[str, Path]:
    """Member id -> its summary.parquet in the batch folders; every missing or unknown vehicle listed."""
    found: dict[str, Path] = {}
    problems = []
    ids = {m.id for m in fleet.members}
    for d in batch_dirs:
        folder = Path(d)
        if not folder.is_dir():
            problems.append(Violation(file=d, rule="--batch is a folder written by simulate-batch"))
            continue
        for sub in sorted(p for p in folder.iterdir() if p.is_dir()):
            if sub.name not in ids:
                problems.append(Violation(file=str(sub), rule=f"vehicle of fleet {fleet.id}", value=sub.name))
            elif sub.name in found:
                problems.append(Violation(file=str(sub), rule="each vehicle in one batch only",
                                          value=f"also {found[sub.name]}"))
            else:
                found[sub.name] = sub / "summary.parquet"
    for m in fleet.members:
        if m.id not in found or not found[m.id].is_file():
            problems.append(Violation(file=", ".join(batch_dirs) or "--batch",
                                      rule="every vehicle of the fleet has its summary.parquet",
                                      value=f"{m.id} missing"))
    if problems:
        raise InputError(problems, context="fleet-dataset")
    return found


def _record(rule: str, inputs: Mapping[str, str], params: dict, code_hash: str) -> dict:
    rec = provenance_record(rule, inputs, params)
    rec.update(code_modules=sorted(CODE_MODULES), code_hash=code_hash)
    return rec


def build_dataset(fleet_file: str, inputs_root: str, batch_dirs: list[str], out: str, vehicles_out: str) -> int:
    """Write the partitioned dataset and ``vehicles.parquet``; returns the number of vehicles."""
    from ..fleet import load_fleet, member_data

    fleet = load_fleet(fleet_file, inputs_root)
    files = _summaries(fleet, batch_dirs)
    code_hash = module_source_hash(CODE_MODULES)
    out_path = Path(out)
    try:
        out_path.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out_path.name}.", suffix=".tmp", dir=out_path.parent))
    except OSError as exc:
        raise OutputError(out_path, exc.strerror or type(exc).__name__) from None
    rows = []
    problems = []
    try:
        for m in fleet.members:
            path = str(files[m.id])
            summary, meta = read_artifact(path)
            choices = {choice_column(o): c for o, c in m.choices.items()}
            part = summary.assign(base=m.base, **choices)
            part["base"] = part["base"].astype("string")
            for col in choices:
                part[col] = part[col].astype("string")
            units = _units(path)
            params = {"fleet": fleet.id, "vehicle": m.id, "base": m.base, "choices": m.choices}
            rec = _record("fleet-dataset", {"summary": path, "fleet": fleet_file}, params, code_hash)
            write_artifact(part, tmp / f"vehicle={m.id}" / "part-0.parquet", rec, units=units)
            checks = meta.get("checks") or {}
            passed = all(bool(c.get("passed", True)) for c in checks.values() if isinstance(c, dict))
            try:
                w = vehicle_weighted(summary, member_data(fleet, m), f"{fleet_file} (vehicle {m.id})")
            except InputError as err:
                problems += err.violations
                continue
            rows.append({"vehicle": m.id, "base": m.base, **choices, "runs": int(len(summary)),
                         "checks_passed": passed, **w})
        if problems:
            raise InputError(problems, context="fleet-dataset")
        vehicles = pd.DataFrame(rows)
        for col in ["vehicle", "base", "weighting_group", *[choice_column(o) for o in fleet.options]]:
            vehicles[col] = vehicles[col].astype("string")
        rec = _record("fleet-dataset", {"fleet": fleet_file, **{f"summary:{k}": str(v) for k, v in files.items()}},
                      {"fleet": fleet.id, "options": {o: list(opt["choices"]) for o, opt in fleet.options.items()},
                       "option_base": fleet.option_base, "description": fleet.description}, code_hash)
        write_artifact(vehicles, vehicles_out, rec, units=VEHICLE_UNITS,
                       extra_metadata={"fleet": {"id": fleet.id, "description": fleet.description,
                                                 "options": {o: {"description": opt.get("description", ""),
                                                                 "base": fleet.option_base[o],
                                                                 "choices": list(opt["choices"])}
                                                             for o, opt in fleet.options.items()}}})
        from ..provenance import replace_folder

        replace_folder(tmp, out_path)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return len(rows)


def _units(path: str) -> dict[str, str]:
    from ..provenance import field_units

    return field_units(path)


def read_dataset(folder: str | Path) -> pd.DataFrame:
    """The fleet dataset as one frame (``vehicle`` column from the partition names), sorted by vehicle, mission
    and loading."""
    import pyarrow.dataset as ds

    table = ds.dataset(str(folder), format="parquet", partitioning="hive").to_table()
    df = table.to_pandas()
    df["vehicle"] = df["vehicle"].astype("string")
    return df.sort_values(["vehicle", "mission", "loading"], kind="mergesort").reset_index(drop=True)


# ------------------------------------------------------------------------------------------------
# Effects of the options and the best combinations


def option_effects(vehicles: pd.DataFrame, options: Mapping[str, list[str]], option_base: Mapping[str, str],
                   metric: str = "co2_g_per_km") -> pd.DataFrame:
    """Effect of each technology choice across the fleet: the change of ``metric`` against the option's base
    choice, everything else equal.

    For each choice ``c`` of option ``o`` other than its base ``b``, every vehicle with ``o = c`` is paired with
    its *twin*, the vehicle of the fleet with the same base vehicle and the same choices of every other option
    but ``o = b``; the change of a pair is ``100 · (metric(vehicle) − metric(twin)) / metric(twin)`` [%]
    (negative = saving, the form of Tables 6 and 7 of the TU Graz study), and the choice's effect is the mean,
    minimum and maximum over its pairs (``method = "paired"``).  When no vehicle with the choice has a twin (a
    ``sample`` of the fleet), the effect is the change of the mean over the vehicles with ``c`` against the
    mean over those with ``b`` (``method = "means"``, other options not held equal).

    >>> v = pd.DataFrame({"base": ["x"] * 4, "choice_a": ["0", "1", "0", "1"], "choice_b": ["0", "0", "1", "1"],
    ...                   "co2_g_per_km": [100.0, 90.0, 200.0, 170.0]})
    >>> e = option_effects(v, {"a": ["0", "1"], "b": ["0", "1"]}, {"a": "0", "b": "0"})
    >>> e[["option", "choice", "pairs", "mean_change_percent", "min_change_percent", "max_change_percent"]].values.tolist()
    [['a', '1', 2, -12.5, -15.0, -10.0], ['b', '1', 2, 94.44444444444444, 88.88888888888889, 100.0]]
    """
    cols = {o: choice_column(o) for o in options}
    rows = []
    key_cols = ["base", *cols.values()]
    for o, choices in options.items():
        others = [c for c in key_cols if c != cols[o]]
        base_rows = vehicles[vehicles[cols[o]] == option_base[o]]
        twins = base_rows.set_index(others)[metric] if others else None
        for c in choices:
            if c == option_base[o]:
                continue
            with_c = vehicles[vehicles[cols[o]] == c]
            changes = []
            if twins is not None and not with_c.empty:
                for key, value in zip(with_c[others].itertuples(index=False, name=None), with_c[metric]):
                    key = key if len(others) > 1 else key[0]
                    if key in twins.index:
                        ref = float(twins.loc[key])
                        changes.append(100.0 * (float(value) - ref) / ref)
            if changes:
                ch = np.array(changes)
                rows.append({"option": o, "choice": c, "base_choice": option_base[o], "method": "paired",
                             "pairs": len(ch), "vehicles": len(with_c), "mean_change_percent": float(ch.mean()),
                             "min_change_percent": float(ch.min()), "max_change_percent": float(ch.max())})
            else:
                ref = float(base_rows[metric].mean()) if not base_rows.empty else float("nan")
                mean = float(with_c[metric].mean()) if not with_c.empty else float("nan")
                change = 100.0 * (mean - ref) / ref if np.isfinite(ref) and ref != 0 else float("nan")
                rows.append({"option": o, "choice": c, "base_choice": option_base[o], "method": "means",
                             "pairs": 0, "vehicles": len(with_c), "mean_change_percent": change,
                             "min_change_percent": float("nan"), "max_change_percent": float("nan")})
    out = pd.DataFrame(rows, columns=["option", "choice", "base_choice", "method", "pairs", "vehicles",
                                      "mean_change_percent", "min_change_percent", "max_change_percent"])
    for c in ("option", "choice", "base_choice", "method"):
        out[c] = out[c].astype("string")
    return out


def best_combinations(vehicles: pd.DataFrame, count: int = BEST_COUNT, metric: str = "co2_g_per_tkm") -> pd.DataFrame:
    """The ``count`` vehicles of lowest ``metric`` (ties by vehicle id), lowest first.

    >>> best_combinations(pd.DataFrame({"vehicle": ["a", "b", "c"], "co2_g_per_tkm": [3.0, 1.0, 2.0]}), 2)["vehicle"].tolist()
    ['b', 'c']
    """
    key = metric if vehicles[metric].notna().any() else "co2_g_per_km"
    return vehicles.sort_values([key, "vehicle"], kind="mergesort").head(count).reset_index(drop=True)


def run_statistics(dataset: pd.DataFrame) -> pd.DataFrame:
    """CO2 [g/km] statistics over the fleet per mission x loading: vehicles, min, median, mean, max."""
    g = dataset.groupby(["mission", "loading"], sort=True)["co2_g_per_km"]
    out = g.agg(vehicles="count", min="min", median="median", mean="mean", max="max").reset_index()
    return out


# ------------------------------------------------------------------------------------------------
# Report


def _distribution_svg(fig_id: str, values: np.ndarray, unit: str) -> str:
    from ..report.plots import COLOURS, _no_data, _render

    def build(fig, axes):
        ax = axes[0, 0]
        v = values[np.isfinite(values)]
        if v.size == 0:
            _no_data(ax, "no weighted CO2")
            return
        bins = min(40, max(5, int(np.sqrt(v.size)) * 2))
        ax.hist(v, bins=bins, color=COLOURS[0], edgecolor="#ffffff", linewidth=0.5)
        ax.axvline(float(np.median(v)), color=COLOURS[1], lw=1.0, label=f"median {np.median(v):.1f} {unit}")
        ax.set_xlabel(f"weighted CO₂ [{unit}]")
        ax.set_ylabel("vehicles")
        from matplotlib.ticker import MaxNLocator

        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.legend(loc="upper right")
    return _render(build, fig_id, 7.5, 3.0)


def _effects_svg(fig_id: str, effects: pd.DataFrame) -> str:
    from ..report.plots import COLOURS, _no_data, _render

    n = max(1, len(effects))

    def build(fig, axes):
        ax = axes[0, 0]
        if effects.empty:
            _no_data(ax, "no technology options")
            return
        y = np.arange(len(effects))[::-1]
        mean = effects["mean_change_percent"].to_numpy(float)
        lo = effects["min_change_percent"].to_numpy(float)
        hi = effects["max_change_percent"].to_numpy(float)
        colours = [COLOURS[2] if m < 0 else COLOURS[1] for m in mean]
        ax.barh(y, mean, color=colours, height=0.6)
        ok = np.isfinite(lo) & np.isfinite(hi)
        ax.errorbar(mean[ok], y[ok], xerr=[mean[ok] - lo[ok], hi[ok] - mean[ok]], fmt="none", ecolor="#000000",
                    elinewidth=0.8, capsize=2.5)
        ax.set_yticks(y, [f"{o}: {c}" for o, c in zip(effects["option"], effects["choice"])])
        ax.axvline(0, color="#000000", lw=0.6)
        ax.set_xlabel("change of the weighted CO₂ against the option's base choice [%] (bars: mean, whiskers: range)")
    return _render(build, fig_id, 7.5, 0.9 + 0.3 * n, left_in=2.4, bottom_in=0.5)


def render_fleet_report(fleet_file: str, dataset_dir: str, vehicles_path: str, inputs_root: str
                        ) -> tuple[str, pd.DataFrame, dict, dict]:
    """HTML of the fleet report, the effects table, its provenance and the figures (id -> SVG text)."""
    from markupsafe import Markup

    from ..fleet import load_fleet
    from ..report.render import Figure, render

    fleet = load_fleet(fleet_file, inputs_root)
    vehicles, vmeta = read_artifact(vehicles_path)
    dataset = read_dataset(dataset_dir)
    options = {o: list(opt["choices"]) for o, opt in fleet.options.items()}
    missing = sorted({m.id for m in fleet.members} - set(vehicles["vehicle"]))
    if missing:
        raise InputError(Violation(file=vehicles_path, rule=f"a row per vehicle of fleet {fleet.id}",
                                   value=", ".join(missing[:5]) + (" ..." if len(missing) > 5 else "")),
                         context="fleet-report")
    effects = option_effects(vehicles, options, fleet.option_base)
    best = best_combinations(vehicles)
    stats = run_statistics(dataset)
    base_id = "-".join([fleet.members[0].base, *[fleet.option_base[o] for o in fleet.options]]) if fleet.options \
        else None
    base_row = vehicles[vehicles["vehicle"] == base_id]
    base_value = float(base_row["co2_g_per_tkm"].iloc[0]) if not base_row.empty else None
    unit = "g/tkm" if vehicles["co2_g_per_tkm"].notna().any() else "g/km"
    metric = "co2_g_per_tkm" if unit == "g/tkm" else "co2_g_per_km"
    figures = {
        "fig-fleet-distribution": Figure(
            id="fig-fleet-distribution", kind="fleet-distribution",
            caption=f"Weighted CO₂ of the fleet's {len(vehicles)} vehicles [{unit}] (mission-profile weights "
                    "of Regulation (EU) 2019/1242 Annex I, renormalised over the simulated runs).",
            svg=Markup(_distribution_svg("fig-fleet-distribution", vehicles[metric].to_numpy(float), unit))),
        "fig-fleet-effects": Figure(
            id="fig-fleet-effects", kind="fleet-effects",
            caption="Change of the weighted CO₂ by each technology choice against its option's base choice, "
                    "everything else equal [%] (negative = saving).",
            svg=Markup(_effects_svg("fig-fleet-effects", effects))),
    }
    best_rows = []
    for r in best.to_dict("records"):
        change = 100.0 * (r[metric] - base_value) / base_value if base_value and np.isfinite(r[metric]) else None
        best_rows.append({**r, "choices": [(o, r[choice_column(o)]) for o in fleet.options], "change": change,
                          "value": r[metric]})
    html = render("fleet.html.j2", fleet=fleet, n_vehicles=len(vehicles), n_runs=len(dataset),
                  options=[{"id": o, "description": opt.get("description", ""), "base": fleet.option_base[o],
                            "choices": list(opt["choices"])} for o, opt in fleet.options.items()],
                  effects=effects.to_dict("records"), best=best_rows, stats=stats.to_dict("records"),
                  unit=unit, base_id=base_id if base_value is not None else None, base_value=base_value,
                  failed=vehicles.loc[~vehicles["checks_passed"].astype(bool), "vehicle"].tolist(),
                  summary={"min": float(np.nanmin(vehicles[metric])), "median": float(np.nanmedian(vehicles[metric])),
                           "max": float(np.nanmax(vehicles[metric]))},
                  figures=figures,
                  inputs=[{"role": "vehicles", "path": portable_path(vehicles_path)},
                          {"role": "dataset", "path": portable_path(dataset_dir)},
                          {"role": "fleet", "path": portable_path(fleet_file)}],
                  software={"package_version": __version__, "code_hash": module_source_hash(CODE_MODULES)})
    parts = sorted(str(p) for p in Path(dataset_dir).glob("vehicle=*/part-0.parquet"))
    prov = provenance_record("fleet-report", {"vehicles": vehicles_path, "fleet": fleet_file,
                                              **{f"part:{Path(p).parent.name}": p for p in parts}},
                             {"fleet": fleet.id, "metric": "co2_g_per_km"}, CODE_MODULES)
    return html, effects, prov, figures


def main(argv: list[str]) -> int:
    name, rest = argv[0], argv[1:]
    from ..cli import description
    from ..provenance import write_text_atomic

    p = argparse.ArgumentParser(prog=f"python -m pipeline {name}", description=description(name))
    p.add_argument("--fleet", required=True, metavar="PATH", help="fleet file inputs/fleets/<fleet>.yaml (required)")
    p.add_argument("--inputs-root", required=True, metavar="DIR",
                   help="inputs folder holding the fleet's base vehicles (required)")
    if name == "fleet-dataset":
        p.add_argument("--batch", action="append", default=[], metavar="DIR",
                       help="folder written by simulate-batch for vehicles of the fleet (repeatable; required)")
        p.add_argument("--out", required=True, metavar="DIR",
                       help="dataset folder to write, results/fleet/<fleet>/summary (required; replaced when complete)")
        p.add_argument("--vehicles-out", required=True, metavar="PATH",
                       help="per-vehicle table to write, results/fleet/<fleet>/vehicles.parquet (required)")
        a = p.parse_args(rest)
        if not a.batch:
            raise InputError(Violation(file="--batch", rule="at least one batch folder"), context=name)
        n = build_dataset(a.fleet, a.inputs_root, a.batch, a.out, a.vehicles_out)
        print(f"{name}: {n} vehicles -> {a.out}", file=sys.stderr)
        return 0
    p.add_argument("--dataset", required=True, metavar="DIR",
                   help="fleet dataset written by fleet-dataset, results/fleet/<fleet>/summary (required)")
    p.add_argument("--vehicles", required=True, metavar="PATH",
                   help="per-vehicle table written by fleet-dataset, results/fleet/<fleet>/vehicles.parquet (required)")
    p.add_argument("--effects-out", required=True, metavar="PATH",
                   help="table of the options' effects to write, results/fleet/<fleet>/effects.parquet (required)")
    p.add_argument("--out", required=True, metavar="PATH",
                   help="HTML page to write, results/reports/fleets/<fleet>.html (required)")
    p.add_argument("--plots-dir", metavar="DIR",
                   help="also write the plots as standalone SVG files here (for snakemake --report; default: not written)")
    a = p.parse_args(rest)
    html, effects, prov, figures = render_fleet_report(a.fleet, a.dataset, a.vehicles, a.inputs_root)
    write_artifact(effects, a.effects_out, prov, units=EFFECT_UNITS)
    if a.plots_dir:
        for fid, fig in sorted(figures.items()):
            write_text_atomic('<?xml version="1.0" encoding="utf-8" standalone="no"?>\n' + str(fig.svg),
                              Path(a.plots_dir) / f"{fid}.svg")
    write_text_atomic(html, a.out)
    return 0
