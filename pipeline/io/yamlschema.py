"""Readers of the component YAML files: ``engine.yaml``, ``gearbox.yaml``, ``vehicles/<id>.yaml``,
``alternator.yaml`` and ``whr.yaml``.

Each returns a plain dict validated against ``schemas/<name>.schema.yaml`` (JSON Schema 2020-12) with the
schema defaults filled in, plus the cross-checks JSON Schema cannot express, and raises
:class:`~pipeline.errors.InputError` listing every violation (the YAML key path as column, with its line).
This module needs neither pandas nor pandera, so commands and the workflow that read only YAML start
quickly; :mod:`pipeline.io.readers` re-exports these readers beside the table readers.
"""
from __future__ import annotations

import copy
import json
import math
import re
from pathlib import Path
from typing import Any, Callable, Sequence

import jsonschema
import yaml

from ..errors import InputError, Violation
from ..schemas import schema_path
from .yamlio import key_path as _key_path
from .yamlio import load_yaml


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
    defaults: bool = True, loaded: tuple | None = None,
) -> dict:
    data, node = loaded if loaded is not None else load_yaml(path)
    return _checked_data(data, node, path, schema_name, cross_checks, defaults)


def _checked_data(data: Any, node, path: str | Path, schema_name: str,
                  cross_checks: Callable[[dict, str, Any], list[Violation]] | None, defaults: bool = True) -> dict:
    """``data`` (parsed from ``path``, YAML node tree ``node`` or None) validated against its schema."""
    if not isinstance(data, dict):
        raise InputError(Violation(
            file=str(path), rule="YAML document is a mapping of keys to values",
            value="empty document" if data is None else f"a {type(data).__name__}",
        ))
    schema = json_schema(schema_name)
    violations, refused = [], set()
    if schema_name == "vehicle-declaration":
        violations = declaration_fixed_key_violations(data, path, node)
        refused = {v.column for v in violations}
        data = {k: v for k, v in data.items() if k not in refused}
    violations += [v for v in validate_yaml(data, schema, path, node) if v.column not in refused]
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
    if isinstance(data.get("whr"), (dict, str)):
        from ..models.whr_mission import declaration_violations

        out += declaration_violations(data["whr"], path, lambda parts: _node_line(node, parts), vehicle=data)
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
    mission names unique; with ``max_total_mass_kg``, curb + body/trailer mass + each loading within it; the
    ``whr`` declaration's rules beyond the schema (:func:`pipeline.models.whr_mission.declaration_violations`).
    Whether the referenced component folders exist is checked by ``simulate``.

    A file with ``mode: declaration`` holds declared data only and is validated with
    ``schemas/vehicle-declaration.schema.yaml`` instead (:func:`declaration_vehicle_violations`); the
    method's decisions are taken from it by :func:`pipeline.declaration.expand.expand_declaration`.
    """
    loaded = load_yaml(path)
    if is_declaration_vehicle(loaded[0]):
        return _read_yaml(path, "vehicle-declaration", _declaration_checks, loaded=loaded)
    return _read_yaml(path, "vehicle", _vehicle_checks, loaded=loaded)


#: Keys of an engineering vehicle file that declaration mode refuses, with the rule of the method that fixes
#: what they would set (Regulation (EU) 2017/2400 Annex I and IX; VECTO manual ``declaration.md``).
DECLARATION_FIXED_KEYS: dict[str, str] = {
    "missions": "declaration mode simulates every mission of the vehicle group on its mission cycle "
                "(segment table); missions are not given",
    "loadings": "the payloads of each mission are the regulation's (segment table, Payloads.csv); "
                "loadings are not given",
    "body_trailer_mass_kg": "the standard body and trailers of each mission are the regulation's "
                            "(Body_Trailers_Weights.csv, segment table)",
    "max_total_mass_kg": "declaration mode takes the technically permissible maximum laden mass as tpmlm_kg",
    "cross_wind_correction": "declaration mode applies the declaration cross-wind correction of each mission "
                             "(segment table configuration)",
    "cross_wind_table": "declaration mode applies the declaration cross-wind correction of each mission",
    "vehicle_height_m": "declaration mode takes the standard vehicle height of the group",
    "driver": "declaration mode drives with the declaration driver (Truck.vacc acceleration limits, look-ahead "
              "coasting and overspeed defaults); declare eco-roll and stop/start under adas",
    "max_speed_kmh": "declaration mode caps the cycles at the N3 speed limiter's 90 km/h",
    "simulation": "declaration mode simulates with the method's 0.5 s time step",
    "alternator": "declaration mode uses the generic alternator efficiency of VAUX/ALT-Tech.csv; an alternator "
                  "map is engineering data",
    "whr": "waste-heat recovery is not part of the declaration method",
}


def is_declaration_vehicle(data: Any) -> bool:
    """True for a vehicle file (parsed YAML) with ``mode: declaration``."""
    return isinstance(data, dict) and data.get("mode") == "declaration"


#: Axles of an axle configuration ``<wheel positions>x<driven>``: two wheel positions per axle.
def axle_count(axle_configuration: str) -> int | None:
    """Number of axles of an axle configuration (``"6x2"`` -> 3); None when it is not ``<n>x<m>``.

    >>> axle_count("4x2"), axle_count("8x4")
    (2, 4)
    """
    m = re.match(r"^(\d+)x(\d+)$", str(axle_configuration))
    return int(m.group(1)) // 2 if m else None


def _declaration_checks(data: dict, path: str, node) -> list[Violation]:
    """Declaration mode: the axles listed match the axle configuration (the refused keys are reported by
    :func:`declaration_fixed_key_violations` before the schema)."""
    out = []
    n = axle_count(data.get("axle_configuration", ""))
    axles = data.get("axles")
    if n is not None and isinstance(axles, list) and len(axles) != n:
        out.append(Violation(
            file=path, column="axles", rule=f"one entry per axle of the axle configuration "
                                            f"{data.get('axle_configuration')} ({n} axles)",
            value=f"{len(axles)} axles{_line_note(node, ['axles'])}"))
    return out


def declaration_fixed_key_violations(data: dict, path: str, node=None) -> list[Violation]:
    """Keys of a declaration-mode vehicle file that the method fixes, each with the rule that fixes it."""
    out = []
    for key, rule in DECLARATION_FIXED_KEYS.items():
        if key in data:
            out.append(Violation(file=str(path), column=key, rule=f"not given in declaration mode: {rule}",
                                 value=f"{_short_json(data[key])}{_line_note(node, [key])}"))
    aux = data.get("auxiliaries")
    if isinstance(aux, list):
        out.append(Violation(
            file=str(path), column="auxiliaries",
            rule="declaration mode takes the declared auxiliary technologies (fan, steering_pump, electric_system, "
                 "pneumatic_system, hvac); their powers per mission are the VAUX tables'",
            value=f"a list of {len(aux)} auxiliary power(s){_line_note(node, ['auxiliaries'])}"))
    return out


def read_vehicle_data(data: Any, source: str) -> dict:
    """Vehicle data that is not a file of its own (a fleet member: a base vehicle with overrides), validated
    and completed exactly as :func:`read_vehicle_yaml` does a file; ``source`` names it in violations."""
    if is_declaration_vehicle(data):
        return _checked_data(copy.deepcopy(data), None, source, "vehicle-declaration", _declaration_checks)
    return _checked_data(copy.deepcopy(data), None, source, "vehicle", _vehicle_checks)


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
