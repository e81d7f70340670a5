"""Technology variants of a vehicle (subcommand ``derive-variant``).

A variant is the baseline ``vehicles/<id>.yaml`` with a few overrides, declared in the study config::

    variants:
      tractor-4x2-low-rrc:
        base: tractor-4x2
        overrides: {axles.1.rrc_iso: 0.0055, alternator: alt-hi-eff}

``python -m pipeline derive-variant --base V.yaml --overrides JSON --name NAME --out results/variants/NAME.yaml``
deep-merges the overrides into the base (:func:`apply_overrides`), validates the result against
``schemas/vehicle.schema.yaml`` (every violation at once) and writes YAML deterministically.  The first
line of the written file is ``# hdv_co2.provenance: {...}`` (base file with its SHA-256, the overrides,
package version and code hash), which the declaration's provenance walk follows back to the raw base file
(:mod:`pipeline.report.chain`).

Override semantics
------------------
- ``a.b.c: value`` (dotted path): set one leaf; integer parts index lists (``axles.1.rrc_iso`` = second
  axle, 0-based as in the YAML list).  Missing mapping keys on the way are created; list indices must exist.
- ``key: {mapping}``: merged recursively into the mapping at ``key`` (``shift: {torque_reserve: 0.3}``
  keeps the other shift parameters).
- ``key: [list]`` or ``key: scalar``: replaces the value (``auxiliaries: [...]``, ``gearbox: amt12-dd``).
- ``key: null``: removes an optional key.
"""
from __future__ import annotations

import argparse
import copy
import json
from pathlib import Path
from typing import Any

import yaml

from ..errors import InputError, Violation
from ..provenance import module_source_hash, portable_path, sha256_file, write_text_atomic
from .. import __version__
from ..report.chain import TEXT_PROVENANCE_PREFIX

CODE_MODULES = ("pipeline.stages.variants", "pipeline.report.chain")


# ------------------------------------------------------------------------------------------------
# Reading and validating vehicle YAML


def vehicle_schema() -> dict:
    """The JSON Schema of ``vehicles/<id>.yaml`` (``schemas/vehicle.schema.yaml``)."""
    from ..io.yamlschema import json_schema

    return json_schema("vehicle")


def _key_path(parts) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "(document)"


def validate_vehicle(data: Any, source: str) -> None:
    """Validate vehicle data against the vehicle JSON Schema; raise :class:`InputError` with all errors.

    Also checks that every mission loading names one of the vehicle's ``loadings``.
    """
    import jsonschema

    from ..io.yamlschema import _declaration_checks, declaration_fixed_key_violations, is_declaration_vehicle, json_schema

    if is_declaration_vehicle(data):
        problems = declaration_fixed_key_violations(data, source)
        refused = {v.column for v in problems}
        rest = {k: v for k, v in data.items() if k not in refused}
        validator = jsonschema.Draft202012Validator(json_schema("vehicle-declaration"))
        for err in sorted(validator.iter_errors(rest), key=lambda e: (list(map(str, e.absolute_path)), e.message)):
            if err.validator == "required" and set(err.validator_value) & refused and not err.absolute_path:
                continue
            problems.append(Violation(file=source, column=_key_path(err.absolute_path),
                                      rule=f"vehicle-declaration.schema.yaml: {err.validator}",
                                      value=err.message[:160]))
        if not problems:
            problems = _declaration_checks(rest, source, None)
        if problems:
            raise InputError(problems)
        return
    validator = jsonschema.Draft202012Validator(vehicle_schema())
    problems = []
    for err in sorted(validator.iter_errors(data), key=lambda e: (list(map(str, e.absolute_path)), e.message)):
        problems.append(Violation(file=source, column=_key_path(err.absolute_path),
                                  rule=f"vehicle.schema.yaml: {err.validator}", value=err.message[:160]))
    if not problems and isinstance(data, dict):
        loadings = set(data.get("loadings", {}))
        for i, mission in enumerate(data.get("missions", [])):
            for j, name in enumerate(mission.get("loadings", [])):
                if name not in loadings:
                    problems.append(Violation(
                        file=source, column=f"missions[{i}].loadings[{j}]",
                        rule="mission loading is one of the vehicle's loadings", value=str(name)))
    if problems:
        raise InputError(problems)


def load_yaml_file(path: str | Path) -> Any:
    """Parse a YAML file with the package's one bounded loader (:func:`pipeline.io.yamlio.load_yaml`)."""
    from ..io.yamlio import load_yaml_data

    return load_yaml_data(path)


def load_vehicle(path: str | Path) -> dict:
    """Read and validate ``vehicles/<id>.yaml`` (or a derived variant) as a plain dict (no defaults filled)."""
    data = load_yaml_file(path)
    validate_vehicle(data, str(path))
    return data


# ------------------------------------------------------------------------------------------------
# Overrides


def _set_dotted(target: dict, dotted: str, value: Any, source: str) -> None:
    parts = dotted.split(".")
    node: Any = target
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        where = ".".join(parts[: depth + 1])
        if isinstance(node, list):
            if not part.lstrip("-").isdigit():
                raise InputError(Violation(file=source, column=dotted, rule="list index is an integer",
                                           value=f"'{part}' at {where}"))
            idx = int(part)
            if not -len(node) <= idx < len(node):
                raise InputError(Violation(file=source, column=dotted,
                                           rule=f"list index within the {len(node)} items of the base",
                                           value=f"{idx} at {where}"))
            if last:
                node[idx] = _merge(node[idx], value)
            else:
                node = node[idx]
        elif isinstance(node, dict):
            if last:
                if value is None:
                    node.pop(part, None)
                else:
                    node[part] = _merge(node.get(part), value)
            else:
                if node.get(part) is None:
                    node[part] = {}
                node = node[part]
        else:
            raise InputError(Violation(file=source, column=dotted,
                                       rule="path runs through mappings and lists only",
                                       value=f"{where} is a {type(node).__name__}"))


def _merge(base: Any, value: Any) -> Any:
    """Deep merge: mappings merge key by key, anything else replaces."""
    if isinstance(base, dict) and isinstance(value, dict):
        out = copy.deepcopy(base)
        for k, v in value.items():
            if v is None:
                out.pop(k, None)
            else:
                out[k] = _merge(out.get(k), v)
        return out
    return copy.deepcopy(value)


def apply_overrides(base: dict, overrides: dict, source: str = "overrides") -> dict:
    """Vehicle data of a variant: ``base`` deep-merged with ``overrides`` (see the module docstring).

    The base is not modified.  Overrides are applied in sorted key order, so the result does not depend
    on the order in which they were written.

    >>> apply_overrides({"axles": [{"rrc_iso": 0.006}, {"rrc_iso": 0.007}], "engine": "e1"},
    ...                 {"axles.1.rrc_iso": 0.005, "engine": "e2"})
    {'axles': [{'rrc_iso': 0.006}, {'rrc_iso': 0.005}], 'engine': 'e2'}
    """
    if not isinstance(overrides, dict):
        raise InputError(Violation(file=source, rule="overrides are a mapping of key (or dotted path) to value",
                                   value=type(overrides).__name__))
    out = copy.deepcopy(base)
    problems: list[Violation] = []
    for key in sorted(overrides, key=str):
        try:
            _set_dotted(out, str(key), overrides[key], source)
        except InputError as err:
            problems.extend(err.violations)
    if problems:
        raise InputError(problems)
    return out


def read_overrides(arg: str) -> tuple[dict, str | None]:
    """Overrides from a JSON file path or an inline JSON object; returns ``(overrides, file or None)``."""
    p = Path(arg)
    is_file = False
    try:
        is_file = p.is_file()
    except OSError:
        is_file = False
    if is_file:
        text, source = p.read_text(encoding="utf-8"), str(p)
    else:
        text, source = arg, None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise InputError(Violation(file=source or "--overrides", rule="valid JSON object",
                                   rows=(err.lineno,) if source else (), value=err.msg))
    if not isinstance(data, dict):
        raise InputError(Violation(file=source or "--overrides", rule="JSON object (mapping)",
                                   value=type(data).__name__))
    return data, source


def variant_yaml_text(data: dict, provenance: dict) -> str:
    """Deterministic YAML text: provenance comment line, then the data in the base file's key order."""
    header = TEXT_PROVENANCE_PREFIX + json.dumps(provenance, sort_keys=True, separators=(",", ":")) + "\n"
    body = yaml.safe_dump(data, sort_keys=False, default_flow_style=False, allow_unicode=True, width=100)
    return header + body


def derive_variant(base_path: str | Path, overrides: dict, name: str, overrides_file: str | None = None) -> str:
    """YAML text of variant ``name`` of the vehicle in ``base_path`` (validated)."""
    base = load_vehicle(base_path)
    source = overrides_file or f"overrides of variant '{name}'"
    merged = apply_overrides(base, overrides, source)
    validate_vehicle(merged, f"variant '{name}' ({base_path} + overrides)")
    inputs = [{"role": "base", "path": portable_path(base_path), "sha256": sha256_file(base_path),
               "bytes": Path(base_path).stat().st_size}]
    if overrides_file:
        inputs.append({"role": "overrides", "path": portable_path(overrides_file),
                       "sha256": sha256_file(overrides_file), "bytes": Path(overrides_file).stat().st_size})
    prov = {
        "provenance_version": 1,
        "rule": "derive-variant",
        "package": "hdv-co2-pipeline",
        "package_version": __version__,
        "code_modules": sorted(CODE_MODULES),
        "code_hash": module_source_hash(CODE_MODULES),
        "inputs": inputs,
        "params": {"name": name, "overrides": overrides},
    }
    return variant_yaml_text(merged, prov)


def main(argv: list[str]) -> int:
    name, rest = argv[0], argv[1:]
    from ..cli import description

    p = argparse.ArgumentParser(prog=f"python -m pipeline {name}", description=description(name))
    p.add_argument("--base", required=True, metavar="PATH",
                   help="baseline vehicle YAML, inputs/vehicles/<id>.yaml (required)")
    p.add_argument("--overrides", required=True, metavar="JSON",
                   help="JSON object of vehicle-YAML keys (dotted, e.g. axles.0.rrc_iso) and their values, inline "
                        "or the path of a .json file (required)")
    p.add_argument("--name", required=True, help="variant id, letters, digits and '-' (required)")
    p.add_argument("--out", required=True, metavar="PATH",
                   help="variant YAML to write, results/variants/<name>.yaml (required)")
    args = p.parse_args(rest)
    import re

    if not re.fullmatch(r"[A-Za-z0-9-]+", args.name):
        raise InputError(Violation(file="--name", rule="variant id matches ^[A-Za-z0-9-]+$", value=args.name))
    overrides, ofile = read_overrides(args.overrides)
    text = derive_variant(args.base, overrides, args.name, ofile)
    write_text_atomic(text, args.out)
    return 0
