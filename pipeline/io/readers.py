"""Readers of the raw inputs (``docs/architecture.md``, "Reader functions").

Table readers return ``(frame, meta)``: the frame has the canonical columns of ``docs/architecture.md`` in
schema order with a fresh ``RangeIndex`` and rows in file order; ``meta`` holds at least
``source_format`` (``"csv"``, ``"vmap"``, ``"vfld"``, ``"vtlm"``, ``"vacc"``, ``"vdri"``) and ``path``, plus how the
file was parsed (encoding, BOM, newline style, column mapping, ignored columns, warnings).  The VECTO
formats are read by :mod:`pipeline.io.vecto`; a canonical CSV and its VECTO equivalent give identical frames.

YAML readers return plain dicts validated against ``schemas/<name>.schema.yaml`` (JSON Schema 2020-12)
with the schema defaults filled in, plus the cross-checks JSON Schema cannot express.

Every reader raises :class:`~pipeline.errors.InputError` listing *all* violations it found, each naming
the file, the 1-based data row(s) (or the YAML key path as column, with its line), the column and the
rule broken.
"""
from __future__ import annotations

import copy
import json
import math
import re
from pathlib import Path
from typing import Any, Callable, Sequence

import jsonschema
import pandas as pd
import yaml

from ..errors import Collector, InputError, Violation
from ..schemas import schema_path, tables
from . import vecto
from .csvio import finish, normalise_header, parse_table, read_csv_table
from .yamlio import key_path as _key_path
from .yamlio import load_yaml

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


# ================================================================================================
# YAML


def _node_line(node, parts: Sequence) -> int | None:
    """1-based line of the YAML node at ``parts`` (the deepest existing ancestor if it is missing)."""
    if node is None:
        return None
    line = node.start_mark.line + 1
    for p in parts:
        nxt = None
        if isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                if getattr(k, "value", None) == str(p):
                    nxt = v
                    line = k.start_mark.line + 1
                    break
        elif isinstance(node, yaml.SequenceNode) and isinstance(p, int) and p < len(node.value):
            nxt = node.value[p]
            line = nxt.start_mark.line + 1
        if nxt is None:
            return line
        node = nxt
    return line


def _short_json(value: Any, limit: int = 60) -> str:
    try:
        text = json.dumps(value, ensure_ascii=False, sort_keys=True, default=str)
    except (TypeError, ValueError):
        text = str(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


_SCHEMAS: dict[str, dict] = {}


def json_schema(name: str) -> dict:
    """The JSON Schema ``schemas/<name>.schema.yaml`` (cached)."""
    if name not in _SCHEMAS:
        _SCHEMAS[name] = load_yaml(schema_path(f"{name}.schema.yaml"))[0]
    return _SCHEMAS[name]


def _schema_rule(err: jsonschema.ValidationError, key: str) -> tuple[str, str | None, str | None]:
    """(rule, column, value) of one JSON-Schema error."""
    v, vv = err.validator, err.validator_value
    shown = key or "(top level)"
    value = _short_json(err.instance)
    ops = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=", "exclusiveMaximum": "<"}
    if v in ops:
        return f"{shown} {ops[v]} {vv}", key, value
    if v == "type":
        types = vv if isinstance(vv, list) else [vv]
        return f"{shown} is of type {' or '.join(types)}", key, value
    if v == "enum":
        return f"{shown} is one of {', '.join(map(str, vv))}", key, value
    if v == "pattern":
        return f"{shown} matches the pattern {vv}", key, value
    if v in ("minItems", "maxItems"):
        return f"{shown} has {'>=' if v == 'minItems' else '<='} {vv} item(s)", key, f"{len(err.instance)} item(s)"
    if v in ("minProperties", "maxProperties"):
        return f"{shown} has {'>=' if v == 'minProperties' else '<='} {vv} entr(y/ies)", key, value
    if v == "const":
        return f"{shown} == {vv}", key, value
    return f"{shown}: {err.message}", key, value


def validate_yaml(data: Any, schema: dict, path: str | Path, node=None) -> list[Violation]:
    """Validate ``data`` against a JSON Schema; every error becomes a Violation with the key path as
    column and the file line in the value."""
    validator = jsonschema.Draft202012Validator(schema)
    out: list[Violation] = []
    errors = sorted(validator.iter_errors(data), key=lambda e: (list(map(str, e.absolute_path)), e.validator))
    for err in errors:
        parts = list(err.absolute_path)
        if err.validator == "required":
            for k in err.validator_value:
                if isinstance(err.instance, dict) and k not in err.instance:
                    line = _node_line(node, parts)
                    out.append(Violation(
                        file=str(path), rule="required key present", column=_key_path([*parts, k]),
                        value=f"missing in {_key_path(parts) or 'the top level'} (line {line})" if line else None,
                    ))
            continue
        if err.validator == "additionalProperties" and isinstance(err.instance, dict):
            sub = err.schema
            allowed = list((sub.get("properties") or {}).keys())
            for k in err.instance:
                if k not in allowed:
                    line = _node_line(node, [*parts, k])
                    out.append(Violation(
                        file=str(path), rule="known key" + (f" (allowed: {', '.join(allowed)})" if allowed else ""),
                        column=_key_path([*parts, k]), value=f"unknown key (line {line})" if line else "unknown key",
                    ))
            continue
        rule, column, value = _schema_rule(err, _key_path(parts))
        line = _node_line(node, parts)
        if line:
            value = f"{value} (line {line})"
        out.append(Violation(file=str(path), rule=rule, column=column or None, value=value))
    return out


def _resolve(schema: dict, root: dict) -> dict:
    ref = schema.get("$ref")
    if isinstance(ref, str) and ref.startswith("#/"):
        target: Any = root
        for part in ref[2:].split("/"):
            target = target[part]
        merged = {**_resolve(target, root), **{k: v for k, v in schema.items() if k != "$ref"}}
        return merged
    return schema


def fill_defaults(data: Any, schema: dict, root: dict | None = None) -> Any:
    """Fill JSON-Schema ``default`` values into a (valid) instance, recursively; returns a new object.

    An absent property with a ``default`` gets a copy of it.  An absent *optional object* (no default, no
    ``required`` keys) whose properties have defaults is created and filled, so e.g. ``shift`` and
    ``driver.look_ahead_coasting`` always carry their documented defaults.  Objects with required keys
    (e.g. ``retarder``) are never invented.
    """
    root = schema if root is None else root
    schema = _resolve(schema, root)
    if isinstance(data, dict):
        out = {k: copy.deepcopy(v) for k, v in data.items()}
        props = schema.get("properties") or {}
        for key, sub in props.items():
            sub_r = _resolve(sub, root)
            if key in out:
                out[key] = fill_defaults(out[key], sub_r, root)
            elif "default" in sub_r:
                out[key] = fill_defaults(copy.deepcopy(sub_r["default"]), sub_r, root)
            elif sub_r.get("type") == "object" and not sub_r.get("required") and _has_defaults(sub_r, root):
                out[key] = fill_defaults({}, sub_r, root)
        addl = schema.get("additionalProperties")
        if isinstance(addl, dict):
            for key in out:
                if key not in props:
                    out[key] = fill_defaults(out[key], addl, root)
        for sub in schema.get("allOf") or []:
            # conditional parts (``if``/``then``): the defaults of the part whose condition the instance meets
            if isinstance(sub, dict) and "if" in sub and "then" in sub:
                if jsonschema.Draft202012Validator(sub["if"]).is_valid(out):
                    out = fill_defaults(out, _resolve(sub["then"], root), root)
        return out
    if isinstance(data, list) and isinstance(schema.get("items"), dict):
        return [fill_defaults(v, schema["items"], root) for v in data]
    return copy.deepcopy(data)


def _has_defaults(schema: dict, root: dict) -> bool:
    for sub in (schema.get("properties") or {}).values():
        sub = _resolve(sub, root)
        if "default" in sub:
            return True
        if sub.get("type") == "object" and not sub.get("required") and _has_defaults(sub, root):
            return True
    return False


def _read_yaml(
    path: str | Path, schema_name: str, cross_checks: Callable[[dict, str, Any], list[Violation]] | None,
    defaults: bool = True,
) -> dict:
    data, node = load_yaml(path)
    if not isinstance(data, dict):
        raise InputError(Violation(
            file=str(path), rule="YAML document is a mapping of keys to values",
            value="empty document" if data is None else f"a {type(data).__name__}",
        ))
    schema = json_schema(schema_name)
    violations = validate_yaml(data, schema, path, node)
    if cross_checks is not None:
        violations += cross_checks(data, str(path), node)
    if violations:
        raise InputError(violations)
    return fill_defaults(data, schema) if defaults else data


def _num_list(value) -> list[float] | None:
    if isinstance(value, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return [float(v) for v in value]
    return None


def _line_note(node, parts) -> str:
    line = _node_line(node, parts)
    return f" (line {line})" if line else ""


def _engine_checks(data: dict, path: str, node) -> list[Violation]:
    out = []
    idle, rated = data.get("idle_speed_rpm"), data.get("rated_speed_rpm")
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (idle, rated)) and rated <= idle:
        out.append(Violation(
            file=path, rule="rated_speed_rpm > idle_speed_rpm", column="rated_speed_rpm",
            value=f"rated {rated} <= idle {idle}{_line_note(node, ['rated_speed_rpm'])}",
        ))
    return out


def _gearbox_checks(data: dict, path: str, node) -> list[Violation]:
    out = []
    ratios = _num_list(data.get("gear_ratios"))
    if ratios:
        for i in range(1, len(ratios)):
            if not ratios[i] < ratios[i - 1]:
                out.append(Violation(
                    file=path, rule="gear_ratios strictly decreasing (gear 1 has the highest ratio)",
                    column=f"gear_ratios[{i}]",
                    value=f"gear {i + 1}: {ratios[i]:g} after gear {i}: {ratios[i - 1]:g}"
                          f"{_line_note(node, ['gear_ratios', i])}",
                ))
        limits = data.get("max_input_torque_nm")
        if isinstance(limits, list) and len(limits) != len(ratios):
            out.append(Violation(
                file=path, rule="max_input_torque_nm has one entry per gear (null = no limit)",
                column="max_input_torque_nm",
                value=f"{len(limits)} entries for {len(ratios)} gears{_line_note(node, ['max_input_torque_nm'])}",
            ))
    return out


#: Tolerance on the sum of the axle load shares of a vehicle. [-]
LOAD_SHARE_TOLERANCE = 1e-3


def _vehicle_checks(data: dict, path: str, node) -> list[Violation]:
    out = []
    axles = data.get("axles")
    if isinstance(axles, list) and axles:
        shares = [a.get("load_share") for a in axles if isinstance(a, dict)]
        if len(shares) == len(axles) and all(isinstance(s, (int, float)) and not isinstance(s, bool) for s in shares):
            total = math.fsum(shares)
            if abs(total - 1.0) > LOAD_SHARE_TOLERANCE:
                out.append(Violation(
                    file=path, rule=f"axle load_share values sum to 1 (±{LOAD_SHARE_TOLERANCE:g})",
                    column="axles[*].load_share",
                    value=f"sum {total:.6g} = " + " + ".join(f"{s:g}" for s in shares) + _line_note(node, ["axles"]),
                ))
    loadings = data.get("loadings")
    limit = data.get("max_total_mass_kg")
    masses = [data.get("curb_mass_kg"), data.get("body_trailer_mass_kg", 0.0), limit]
    if isinstance(loadings, dict) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in masses):
        for name, payload in loadings.items():
            if isinstance(payload, (int, float)) and not isinstance(payload, bool):
                total = masses[0] + masses[1] + payload
                if total > limit:
                    out.append(Violation(
                        file=path, rule="curb_mass_kg + body_trailer_mass_kg + loading <= max_total_mass_kg "
                                        f"({limit:g} kg)", column=f"loadings.{name}",
                        value=f"{masses[0]:g} + {masses[1]:g} + {payload:g} = {total:g} kg"
                              f"{_line_note(node, ['loadings', name])}"))
    out += _component_checks(data, path, node)
    missions = data.get("missions")
    if isinstance(missions, list):
        names_seen: dict[str, int] = {}
        for i, m in enumerate(missions):
            if not isinstance(m, dict):
                continue
            name = m.get("name")
            if isinstance(name, str):
                if name in names_seen:
                    out.append(Violation(
                        file=path, rule="mission names unique", column=f"missions[{i}].name",
                        value=f"{name!r} also missions[{names_seen[name]}]{_line_note(node, ['missions', i, 'name'])}",
                    ))
                else:
                    names_seen[name] = i
            if isinstance(loadings, dict) and isinstance(m.get("loadings"), list):
                for j, ld in enumerate(m["loadings"]):
                    if isinstance(ld, str) and ld not in loadings:
                        out.append(Violation(
                            file=path, rule="mission loadings are defined in the vehicle's loadings",
                            column=f"missions[{i}].loadings[{j}]",
                            value=f"{ld!r} not in loadings ({', '.join(map(str, loadings))})"
                                  f"{_line_note(node, ['missions', i, 'loadings', j])}",
                        ))
    return out


def _is_num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _component_checks(data: dict, path: str, node) -> list[Violation]:
    """Cross-checks of ``components``: one electrical system at most; its battery's SOC window ordered
    (soc_min < soc_max, soc_initial within it), SOC tables strictly increasing within 0..1 with positive
    values; the smart strategy needs a battery; the traction-share SOCs increasing."""
    out: list[Violation] = []
    comps = data.get("components")
    if not isinstance(comps, list):
        return out
    elec = [i for i, c in enumerate(comps) if isinstance(c, dict) and c.get("type") == "electrical-system"]
    if len(elec) > 1:
        out.append(Violation(file=path, rule="at most one component of type electrical-system",
                             column=f"components[{elec[1]}].type",
                             value=f"{len(elec)} electrical systems{_line_note(node, ['components', elec[1]])}"))
    for i in elec:
        c = comps[i]
        where = ["components", i]
        batt = c.get("battery")
        alt = c.get("alternator") if isinstance(c.get("alternator"), dict) else {}
        if alt.get("strategy") == "smart" and not isinstance(batt, dict):
            out.append(Violation(file=path, rule="a smart alternator strategy needs a battery (battery.capacity_ah)",
                                 column=f"components[{i}].battery",
                                 value=f"strategy smart without battery{_line_note(node, [*where, 'alternator'])}"))
        if not isinstance(batt, dict):
            continue
        lo, hi = batt.get("soc_min", 0.6), batt.get("soc_max", 0.9)
        ini = batt.get("soc_initial", 0.75)
        if _is_num(lo) and _is_num(hi) and _is_num(ini) and not (lo < hi and lo <= ini <= hi):
            out.append(Violation(file=path, rule="battery SOC window soc_min < soc_max with soc_min <= soc_initial <= "
                                                 "soc_max", column=f"components[{i}].battery.soc_initial",
                                 value=f"soc_min {lo:g}, soc_initial {ini:g}, soc_max {hi:g}"
                                       f"{_line_note(node, [*where, 'battery'])}"))
        for key in ("open_circuit_voltage_table", "internal_resistance_table"):
            tab = batt.get(key)
            if not isinstance(tab, list) or not all(isinstance(r, list) and len(r) == 2 and all(map(_is_num, r))
                                                    for r in tab):
                continue
            for j, r in enumerate(tab):
                bad = []
                if not 0.0 <= r[0] <= 1.0:
                    bad.append(f"soc {r[0]:g} outside 0..1")
                if j > 0 and not r[0] > tab[j - 1][0]:
                    bad.append(f"soc {r[0]:g} after {tab[j - 1][0]:g}")
                if (r[1] <= 0) if key.startswith("open") else (r[1] < 0):
                    bad.append(f"value {r[1]:g}")
                if bad:
                    rule = (f"{key}: soc strictly increasing within 0..1, "
                            + ("voltage > 0" if key.startswith("open") else "resistance >= 0"))
                    out.append(Violation(file=path, rule=rule, column=f"components[{i}].battery.{key}[{j}]",
                                         value="; ".join(bad) + _line_note(node, [*where, "battery", key, j])))
        strat = c.get("strategy") if isinstance(c.get("strategy"), dict) else {}
        share = strat.get("traction_battery_share_soc")
        if isinstance(share, list) and len(share) == 2 and all(map(_is_num, share)) and not share[0] < share[1]:
            out.append(Violation(file=path, rule="traction_battery_share_soc increasing ([soc at share 0, soc at "
                                                 "share 1])", column=f"components[{i}].strategy."
                                                                     "traction_battery_share_soc",
                                 value=f"{share}{_line_note(node, [*where, 'strategy'])}"))
    return out


def read_engine_yaml(path: str | Path) -> dict:
    """``engines/<id>/engine.yaml`` validated with ``schemas/engine.schema.yaml``; defaults filled.

    Cross-check: rated speed above idle speed.
    """
    return _read_yaml(path, "engine", _engine_checks)


def read_gearbox_yaml(path: str | Path) -> dict:
    """``gearboxes/<id>/gearbox.yaml`` validated with ``schemas/gearbox.schema.yaml``; defaults filled.

    Cross-checks: gear ratios strictly decreasing; ``max_input_torque_nm`` (if given) one entry per gear.
    """
    return _read_yaml(path, "gearbox", _gearbox_checks)


def read_vehicle_yaml(path: str | Path) -> dict:
    """``vehicles/<id>.yaml`` validated with ``schemas/vehicle.schema.yaml``; defaults filled.

    Cross-checks: axle load shares sum to 1 (±1e-3); every mission loading exists in ``loadings``;
    mission names unique; with ``max_total_mass_kg``, curb + body/trailer mass + each loading within it.  Whether the referenced component folders exist is checked by ``simulate``.
    """
    return _read_yaml(path, "vehicle", _vehicle_checks)


def read_alternator_yaml(path: str | Path, fill_defaults: bool = True) -> dict:
    """``alternators/<id>/alternator.yaml`` validated with ``schemas/alternator.schema.yaml``; defaults filled
    unless ``fill_defaults`` is False (then only the keys of the file)."""
    return _read_yaml(path, "alternator", _alternator_checks, defaults=fill_defaults)


def _alternator_checks(data: dict, path: str, node) -> list[Violation]:
    """``max_current``: alternator speeds strictly increasing, currents > 0."""
    out: list[Violation] = []
    tab = data.get("max_current")
    if not isinstance(tab, list):
        return out
    for j, r in enumerate(tab):
        if not (isinstance(r, list) and len(r) == 2 and all(map(_is_num, r))):
            continue
        bad = []
        if j > 0 and isinstance(tab[j - 1], list) and len(tab[j - 1]) == 2 and _is_num(tab[j - 1][0]) \
                and not r[0] > tab[j - 1][0]:
            bad.append(f"speed {r[0]:g} rpm after {tab[j - 1][0]:g} rpm")
        if not r[1] > 0:
            bad.append(f"current {r[1]:g} A")
        if bad:
            out.append(Violation(file=str(path), rule="max_current: alternator speeds strictly increasing, "
                                                      "max_current_a > 0", column=f"max_current[{j}]",
                                 value="; ".join(bad) + _line_note(node, ["max_current", j])))
    return out


def read_whr_yaml(path: str | Path, fill_defaults: bool = True) -> dict:
    """``whr/<id>/whr.yaml`` validated with ``schemas/whr.schema.yaml``; defaults filled unless
    ``fill_defaults`` is False (then only the keys of the file)."""
    return _read_yaml(path, "whr", None, defaults=fill_defaults)
