"""Readers of the raw inputs (``docs/architecture.md``, "Reader functions").

Table readers return ``(frame, meta)``: the frame has the canonical columns of ``docs/architecture.md`` in
schema order with a fresh ``RangeIndex`` and rows in file order; ``meta`` holds at least
``source_format`` (``"csv"``, ``"vmap"``, ``"vfld"``, ``"vtlm"``, ``"vacc"``, ``"vdri"``) and ``path``, plus how the
file was parsed (encoding, BOM, newline style, column mapping, ignored columns, warnings).  The VECTO
formats are read by :mod:`pipeline.io.vecto`; a canonical CSV and its VECTO equivalent give identical frames.

YAML readers (:mod:`pipeline.io.yamlschema`, also importable from here) return plain dicts validated
against ``schemas/<name>.schema.yaml`` (JSON Schema 2020-12) with the schema defaults filled in, plus the
cross-checks JSON Schema cannot express.

Every reader raises :class:`~pipeline.errors.InputError` listing *all* violations it found, each naming
the file, the 1-based data row(s) (or the YAML key path as column, with its line), the column and the
rule broken.
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import Sequence

import pandas as pd

from ..errors import Collector, InputError, Violation
from ..schemas import tables
from . import vecto
from .csvio import finish, normalise_header, parse_table, read_csv_table

# The YAML readers live in pipeline.io.yamlschema (no pandas, no pandera: quick to import for the commands
# and the workflow that read only YAML); they are part of this module's interface too.
from .yamlschema import (  # noqa: F401
    LOAD_SHARE_TOLERANCE,
    _node_line,
    fill_defaults,
    json_schema,
    read_alternator_yaml,
    read_engine_yaml,
    read_gearbox_yaml,
    read_vehicle_yaml,
    read_whr_yaml,
    validate_yaml,
)

# ================================================================================================
# canonical CSV tables


def _identity_map(model) -> tuple[dict[str, str], list[str], list[str]]:
    cols = tables.columns_of(model)
    vmap = {c.lower(): c for c in cols}
    return vmap, [c for c, req in cols.items() if req], [c for c, req in cols.items() if not req]


def _read_canonical(path, model, integer_columns=(), text_columns=(), table=None, may_omit=(), vecto_format=None):
    """Canonical CSV: column names exactly as in docs/architecture.md (case and ``[unit]`` tolerated).

    ``vecto_format`` names the VECTO file type with the same content: a ``.csv`` carrying that format's
    headers gets one clear message instead of a missing/unexpected violation per column.
    """
    vmap, required, optional = _identity_map(model)
    optional = [*[c for c in required if c in may_omit], *optional]
    required = [c for c in required if c not in may_omit]
    if vecto_format is not None:
        table = table if table is not None else read_csv_table(path, min_columns=len(required), expected=required)
        _refuse_vecto_header(table, vecto_format, required)
    return parse_table(
        path, vmap, required, optional, source_format="csv", strict=True,
        integer_columns=integer_columns, text_columns=text_columns, table=table,
    )


def _refuse_vecto_header(table, fmt: str, required: Sequence[str]) -> None:
    names = {normalise_header(h)[0] for h in table.header}
    canonical = {c.lower() for c in required}
    if names & canonical:
        return
    vmap = vecto.VARIABLE_MAPS[fmt]
    if all(v in {vmap.get(n) for n in names} for v in vecto.FORMATS[fmt].required):
        raise InputError(Violation(
            file=table.path,
            rule=f"canonical column names {', '.join(required)} in a .csv file "
                 f"(VECTO headers are read from a .{fmt} file)",
            value=f"VECTO .{fmt} header: {', '.join(table.header)} - rename the file to .{fmt} or the columns",
        ))


def _suffix(path) -> str:
    return Path(path).suffix.lower().lstrip(".")


def read_fuel_map(path: str | Path) -> tuple[pd.DataFrame, dict]:
    """Fuel map ``fuel_map.csv`` or ``.vmap`` -> ``engine_speed_rpm, torque_nm, fuel_g_per_h``.

    Rules: >= 80 points, unique (speed, torque), 0 <= fuel <= 1e6 g/h, no NaN.  Whether the map covers
    the full-load curve is checked by ``fit-fuel-map`` (it needs both files).
    """
    if _suffix(path) == "vmap":
        return vecto.read_vmap(path)
    return finish(_read_canonical(path, tables.FuelMapTable, vecto_format="vmap"), tables.FuelMapTable)


def read_full_load(path: str | Path) -> tuple[pd.DataFrame, dict]:
    """Full-load curve ``full_load.csv`` or ``.vfld`` -> ``engine_speed_rpm, max_torque_nm,
    motoring_torque_nm[, pt1_s]``; ``meta["pt1_given"]`` says whether PT1 values were in the file.

    Rules: speeds strictly increasing, max torque >= 0 and above the motoring torque, motoring <= 0.
    """
    if _suffix(path) == "vfld":
        return vecto.read_vfld(path)
    parsed = _read_canonical(path, tables.FullLoadTable, vecto_format="vfld")
    parsed.meta["pt1_given"] = "pt1_s" in parsed.frame.columns
    return finish(parsed, tables.FullLoadTable)


def read_whtc_trace(path: str | Path) -> tuple[pd.DataFrame, dict]:
    """WHTC run ``whtc.csv`` -> ``time_s, engine_speed_rpm, torque_nm`` (1 Hz, 0..1800 or 1..1800 s)."""
    return finish(_read_canonical(path, tables.WhtcTraceTable), tables.WhtcTraceTable)


def read_whtc_measured(path: str | Path) -> tuple[pd.DataFrame, dict]:
    """Measured fuel per sub-cycle ``whtc_measured.csv`` -> ``subcycle, fuel_g[, electrical_energy_kwh]``.

    ``subcycle`` values are compared case-insensitively (``Urban`` is read as ``urban``); exactly the three
    sub-cycles urban, rural and motorway, once each.
    """
    parsed = _read_canonical(path, tables.WhtcMeasuredTable, text_columns=("subcycle",))
    if "subcycle" in parsed.frame:
        parsed.frame["subcycle"] = parsed.frame["subcycle"].str.strip().str.lower()
    return finish(parsed, tables.WhtcMeasuredTable)


def read_exhaust_map(path: str | Path) -> tuple[pd.DataFrame, dict]:
    """Exhaust map ``exhaust_map.csv`` -> ``engine_speed_rpm, torque_nm, exhaust_volume_flow_m3_per_s,
    exhaust_temperature_c, lambda`` (lambda >= 1)."""
    return finish(_read_canonical(path, tables.ExhaustMapTable), tables.ExhaustMapTable)


def read_iso8854_points(path: str | Path) -> tuple[pd.DataFrame, dict]:
    """Alternator points ``iso8854_points.csv`` -> ``alternator_speed_rpm, current_a, voltage_v,
    input_torque_nm`` (>= 9 points, ISO 8854:2012 §5.6; efficiency U·I/(T·ω) < 1 at each point)."""
    return finish(_read_canonical(path, tables.Iso8854PointsTable), tables.Iso8854PointsTable)


def read_burner_bench(path: str | Path) -> tuple[pd.DataFrame, dict]:
    """WHR bench ``burner_bench.csv`` -> ``exhaust_volume_flow_m3_per_s, exhaust_temperature_c, lambda,
    electrical_power_kw`` (lambda >= 1)."""
    return finish(_read_canonical(path, tables.BurnerBenchTable), tables.BurnerBenchTable)


# ------------------------------------------------------------------------------------- loss tests

_GEAR_FILE_RE = re.compile(r"^gear_(\d+)\.vtlm$", re.IGNORECASE)


def vtlm_gear(path: str | Path) -> int | None:
    """Gear number from a loss-map file name: ``gear_<n>.vtlm`` -> n, ``axle.vtlm`` -> 0, else None.

    >>> vtlm_gear("gear_12.vtlm"), vtlm_gear("Axle.vtlm"), vtlm_gear("Axle_4x2.vtlm")
    (12, 0, None)
    """
    name = Path(path).name
    m = _GEAR_FILE_RE.match(name)
    if m:
        return int(m.group(1))
    return 0 if name.lower() == "axle.vtlm" else None


def loss_test_files(paths: Sequence[str | Path]) -> list[Path]:
    """Expand folders into their ``loss_tests.csv``, ``gear_<n>.vtlm`` and ``axle.vtlm`` files (sorted)."""
    out: list[Path] = []
    problems = Collector()
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted(
                f for f in p.iterdir()
                if f.is_file() and (f.name.lower() == "loss_tests.csv" or f.suffix.lower() == ".vtlm")
            )
            if not found:
                problems.add(p, "folder holds loss_tests.csv or gear_<n>.vtlm / axle.vtlm files",
                             value="none found")
            out.extend(found)
        else:
            out.append(p)
    problems.raise_if_any()
    return out


def read_loss_tests(path_or_folder: str | Path | Sequence[str | Path]) -> tuple[pd.DataFrame, dict]:
    """Gearbox/axle loss measurements -> ``gear, input_speed_rpm, input_torque_nm, torque_loss_nm``.

    ``path_or_folder`` is ``loss_tests.csv`` (with a ``gear`` column, 0 = axle), one ``gear_<n>.vtlm`` /
    ``axle.vtlm`` file, a folder holding such files, or a list of any of these.  Rows are concatenated
    in file order (files sorted by name); ``meta["files"]`` holds each file's own reader metadata.
    Rules: gear a whole number 0..30, loss >= 0 (VECTO VTLM.md), unique (gear, speed, torque) across all
    files, >= 3 points per gear.
    """
    paths = [path_or_folder] if isinstance(path_or_folder, (str, Path)) else list(path_or_folder)
    files = loss_test_files(paths)
    frames, metas = [], []
    errors: list[InputError] = []
    for f in files:
        try:
            if f.suffix.lower() == ".vtlm":
                gear = vtlm_gear(f)
                if gear is None:
                    raise InputError(Violation(
                        file=str(f), rule="loss-map file named gear_<n>.vtlm (n = gear number) or axle.vtlm",
                        value=f.name,
                    ))
                df, meta = vecto.read_vtlm(f, gear)
            else:
                parsed = _read_canonical(f, tables.LossTestsTable, integer_columns=("gear",), vecto_format="vtlm")
                df, meta = finish(parsed, tables.LossTestsTable)
        except InputError as err:
            errors.append(err)
            continue
        df = df.assign(_file=str(f), _row=range(1, len(df) + 1))
        frames.append(df)
        metas.append(meta)
    if errors:
        raise InputError.merge(errors)
    frame = pd.concat(frames, ignore_index=True)
    # the same (gear, speed, torque) point from two files
    key = ["gear", "input_speed_rpm", "input_torque_nm"]
    dup = frame[frame.duplicated(key, keep=False)]
    if len(dup):
        by_file = dup.groupby("_file", sort=True)
        c = Collector()
        for file, grp in by_file:
            c.add(
                file, "unique (gear, input_speed_rpm, input_torque_nm) across all loss-test files",
                column="gear, input_speed_rpm, input_torque_nm", rows=grp["_row"].tolist(),
                value="gear " + ", ".join(sorted({str(g) for g in grp["gear"]})) + " also in "
                + ", ".join(sorted(set(dup["_file"]) - {file})),
            )
        c.raise_if_any()
    frame = frame.drop(columns=["_file", "_row"]).reset_index(drop=True)
    meta = {
        "source_format": "+".join(sorted({m["source_format"] for m in metas})),
        "path": str(path_or_folder) if isinstance(path_or_folder, (str, Path)) else [str(p) for p in paths],
        "files": metas,
        "gears": sorted(int(g) for g in frame["gear"].unique()),
    }
    return frame, meta


# ------------------------------------------------------------------------------------------ cycles

_CANONICAL_CYCLE_KINDS = (
    ("distance", tables.CycleDistanceTable, ("distance_m",)),
    ("engine", tables.CycleEngineTable, ("time_s", "engine_speed_rpm", "torque_nm")),
    ("engine_power", tables.CycleEnginePowerTable, ("time_s", "engine_speed_rpm", "power_kw")),
    ("time", tables.CycleTimeTable, ("time_s", "speed_kmh")),
)


def read_cycle(path: str | Path) -> tuple[pd.DataFrame, dict]:
    """Driving cycle ``.vdri`` (or canonical ``.csv``) -> canonical cycle frame; ``meta["kind"]`` in
    {``distance``, ``time``, ``engine``}.

    Frames: distance-based ``distance_m, speed_kmh, stop_time_s, gradient_percent``; time-based
    ``time_s, speed_kmh, gradient_percent``; engine-only ``time_s, engine_speed_rpm, torque_nm`` (or
    ``power_kw``).  Missing gradient = 0 %; exact consecutive repeats are dropped (both recorded in meta).
    """
    if _suffix(path) != "csv":
        return vecto.read_vdri(path)
    table = read_csv_table(path, min_columns=2)
    names = {h.strip().lower() for h in table.header}
    for kind, model, keys in _CANONICAL_CYCLE_KINDS:
        if all(k in names for k in keys):
            break
    else:
        raise InputError(Violation(
            file=str(path),
            rule="cycle columns distance_m, speed_kmh, stop_time_s[, gradient_percent] or time_s, speed_kmh"
                 "[, gradient_percent] or time_s, engine_speed_rpm, torque_nm|power_kw",
            value="header: " + ", ".join(table.header),
        ))
    # like <grad> in a .vdri, the gradient may be omitted (flat road)
    parsed = _read_canonical(path, model, table=table, may_omit=("gradient_percent",))
    cols = tables.columns_of(model)
    required = tuple(c for c in cols if c != "gradient_percent")
    optional = tuple(c for c in cols if c == "gradient_percent")
    return vecto.finish_cycle(parsed, kind, required, optional, model)


def read_vacc(path: str | Path) -> tuple[pd.DataFrame, dict]:
    """Acceleration limits ``.vacc`` (or canonical ``.csv``) -> ``speed_kmh, acceleration_m_per_s2,
    deceleration_m_per_s2`` (speed strictly increasing, acc > 0, dec < 0; VECTO VACC.md)."""
    if _suffix(path) == "csv":
        return finish(_read_canonical(path, tables.VaccTable), tables.VaccTable)
    return vecto.read_vacc(path)
