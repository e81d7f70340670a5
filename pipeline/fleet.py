"""Declared fleets: technology options of base vehicles expanded into the fleet's vehicles, and batches.

A fleet file ``inputs/fleets/<fleet>.yaml`` (``schemas/fleet.schema.yaml``) names base vehicles (``base``: ids
of ``inputs/vehicles/<id>.yaml``, and/or ``vehicles_folder``: a folder of vehicle files below the inputs) and
technology ``options``; the fleet holds, for every base vehicle, every combination of one choice per option
(cartesian product), each a vehicle derived from the base by overrides exactly as the config's ``variants``
are (:func:`pipeline.stages.variants.apply_overrides`): first the fleet-wide ``overrides``, then the choices'.
``sample`` keeps a deterministic subset.  Example::

    base: tractor-4x2
    options:
      tyres:
        choices:
          standard: {}
          low-rrc: {axles.0.rrc_iso: 0.0047, axles.1.rrc_iso: 0.0055}
      axle-ratio:
        choices: {standard: {}, long: {axle_ratio: 2.53}}

gives the four vehicles ``tractor-4x2-standard-standard``, ``tractor-4x2-standard-long``,
``tractor-4x2-low-rrc-standard`` and ``tractor-4x2-low-rrc-long`` (the base id, then one choice id per option
in the file's order).

The workflow expands the fleets while it builds its job graph (:func:`load_fleet`, pure dictionary work, no
validation of each member) and simulates the vehicles in batches (:func:`batches`), one ``simulate-batch`` job
per batch; each job expands the fleet again from the same file and validates its members against the
vehicle schema (every problem at once, naming the fleet file, the vehicle and the option choices).

Also here: the file names of the lab artifacts a vehicle's simulation reads (:func:`simulation_inputs`), shared
by the workflow's rules and the batch jobs, so both name the same files.
"""
from __future__ import annotations

import hashlib
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from .errors import InputError, Violation
from .workflow import is_id

#: Folder of the fleet files below the inputs folder.
FLEETS_DIR = "fleets"
#: Fleet vehicles simulated by one job unless the config's ``batch_size`` says otherwise. [vehicle]
DEFAULT_BATCH_SIZE = 25
#: Vehicle files and variants simulated by one job unless the config's ``vehicle_batch_size`` says otherwise:
#: a study's few vehicles in batches small enough to run side by side on a few cores (a job's start-up costs
#: about 0.1 s of CPU through the fork server, :mod:`pipeline.worker`). [vehicle]
DEFAULT_VEHICLE_BATCH_SIZE = 6
#: Largest fleet expanded (base vehicles x combinations of the options, before ``sample``): a file cannot make
#: the workflow build billions of vehicles. [vehicle]
MAX_FLEET_VEHICLES = 200_000


@dataclass
class Member:
    """One vehicle of a fleet: a base vehicle and one choice per option."""

    id: str
    base: str
    base_path: str
    choices: dict[str, str] = field(default_factory=dict)
    overrides: list[dict] = field(default_factory=list)  # applied in order: fleet-wide, then each choice's


@dataclass
class Fleet:
    """A fleet file, checked and expanded."""

    id: str
    path: str
    description: str
    options: dict[str, dict]
    option_base: dict[str, str]
    members: list[Member]
    modal: bool = False
    base_data: dict[str, dict] = field(default_factory=dict)  # base id -> parsed vehicle file (no defaults)

    def member(self, member_id: str) -> Member:
        for m in self.members:
            if m.id == member_id:
                return m
        raise InputError(Violation(file=self.path, rule="vehicle id of the expanded fleet", value=member_id))


def fleet_path(inputs: str | Path, fleet: str) -> Path:
    return Path(inputs) / FLEETS_DIR / f"{fleet}.yaml"


def fleet_ids(inputs: str | Path) -> list[str]:
    """Ids of the fleet files ``inputs/fleets/<id>.yaml`` (sorted)."""
    folder = Path(inputs) / FLEETS_DIR
    return sorted(p.stem for p in folder.glob("*.yaml") if p.is_file()) if folder.is_dir() else []


def _overlaps(a: str, b: str) -> bool:
    """Two override keys reach the same value (equal, or one a dotted prefix of the other)."""
    return a == b or a.startswith(b + ".") or b.startswith(a + ".")


def sample_key(seed: int, member_id: str) -> str:
    """Rank of a vehicle in a fleet's ``sample``: SHA-256 hex of ``"<seed>:<id>"`` (smallest kept).

    >>> sample_key(0, "a")[:12]  # sha256sum of the text "0:a"
    '9df3c5fab8ef'
    """
    return hashlib.sha256(f"{seed}:{member_id}".encode()).hexdigest()


def load_fleet(path: str | Path, inputs: str | Path) -> Fleet:
    """Read, check and expand a fleet file; every problem raises one :class:`InputError` (all at once).

    Checks beyond the schema: the base vehicle files exist (and parse), the vehicles folder exists and holds
    vehicle files named by ids, an option's ``base`` is one of its choices, no two options override the same
    key (or a key inside another's), vehicle ids are unique, and ``sample.size`` is at most the fleet's size.
    """
    from .io.readers import json_schema, validate_yaml
    from .io.yamlio import load_yaml

    path = Path(path)
    src = str(path)
    problems: list[Violation] = []
    if not is_id(path.stem):
        raise InputError(Violation(file=src, rule="fleet file name is an id (letters, digits and '-')",
                                   value=path.stem))
    data, node = load_yaml(path)
    if not isinstance(data, dict):
        raise InputError(Violation(file=src, rule="fleet file is a mapping of keys to values",
                                   value="empty document" if data is None else f"a {type(data).__name__}"))
    problems += validate_yaml(data, json_schema("fleet"), path, node)
    if problems:
        raise InputError(problems)

    from .io.yamlio import load_yaml_data

    bases: dict[str, str] = {}
    base_ids = data.get("base", [])
    for b in [base_ids] if isinstance(base_ids, str) else base_ids:
        file = Path(inputs) / "vehicles" / f"{b}.yaml"
        if not file.is_file():
            problems.append(Violation(file=src, column="base", rule="base names a vehicle file inputs/vehicles/<id>.yaml",
                                      value=f"{file} does not exist"))
        bases[b] = str(file)
    if "vehicles_folder" in data:
        folder = Path(inputs) / data["vehicles_folder"]
        files = sorted(folder.glob("*.yaml")) if folder.is_dir() else []
        if not files:
            problems.append(Violation(file=src, column="vehicles_folder",
                                      rule="vehicles_folder is a folder below the inputs holding vehicle files *.yaml",
                                      value=f"{folder}: {'no *.yaml files' if folder.is_dir() else 'no such folder'}"))
        for f in files:
            if not is_id(f.stem):
                problems.append(Violation(file=str(f), rule="vehicle file name is an id (letters, digits and '-')",
                                          value=f.stem))
            elif f.stem in bases:
                problems.append(Violation(file=str(f), column="vehicles_folder",
                                          rule="vehicle ids of the fleet are unique", value=f"{f.stem} also {bases[f.stem]}"))
            else:
                bases[f.stem] = str(f)
    options: dict[str, dict] = data.get("options") or {}
    option_base = {}
    for name, opt in options.items():
        choices = list(opt["choices"])
        option_base[name] = opt.get("base", choices[0])
        if option_base[name] not in choices:
            problems.append(Violation(file=src, column=f"options.{name}.base", rule="base is one of the option's choices",
                                      value=option_base[name]))
    keys_of = {name: {str(k) for c in opt["choices"].values() for k in c} for name, opt in options.items()}
    for (a, ka), (b, kb) in itertools.combinations(keys_of.items(), 2):
        clash = sorted({x for x in ka for y in kb if _overlaps(x, y)})
        if clash:
            problems.append(Violation(file=src, column=f"options.{a} / options.{b}",
                                      rule="no two options override the same vehicle key",
                                      value=", ".join(clash)))
    if problems:
        raise InputError(problems)

    size = len(bases) * math.prod(len(opt["choices"]) for opt in options.values())
    if size > MAX_FLEET_VEHICLES:
        raise InputError(Violation(file=src, column="options",
                                   rule=f"a fleet of at most {MAX_FLEET_VEHICLES} vehicles (base vehicles x "
                                        "combinations of the options, before sample)",
                                   value=f"{len(bases)} x " + " x ".join(str(len(o["choices"])) for o in options.values())
                                         + f" = {size}"))
    base_data = {}
    for b, file in bases.items():
        try:
            base_data[b] = load_yaml_data(file)
        except InputError as err:
            problems += err.violations
    fleet_overrides = dict(data.get("overrides") or {})
    members: list[Member] = []
    seen: dict[str, str] = {}
    combos = list(itertools.product(*[list(opt["choices"]) for opt in options.values()])) if options else [()]
    for b in bases:
        for combo in combos:
            mid = "-".join([b, *combo])
            choice = dict(zip(options, combo))
            if mid in seen:
                problems.append(Violation(file=src, rule="vehicle ids <base>-<choice>-... of the fleet are unique "
                                                         "(rename a choice)", value=f"{mid}: {seen[mid]} and {choice}"))
                continue
            seen[mid] = str(choice)
            members.append(Member(mid, b, bases[b], choice,
                                  [fleet_overrides] + [options[o]["choices"][c] for o, c in choice.items()]))
    sample = data.get("sample")
    if sample:
        if sample["size"] > len(members):
            problems.append(Violation(file=src, column="sample.size",
                                      rule=f"sample size at most the {len(members)} vehicles of the fleet",
                                      value=str(sample["size"])))
        else:
            seed = sample.get("seed", 0)
            keep = set(sorted((m.id for m in members), key=lambda i: sample_key(seed, i))[: sample["size"]])
            members = [m for m in members if m.id in keep]
    if problems:
        raise InputError(problems)
    return Fleet(path.stem, src, str(data.get("description", "")), options, option_base, members,
                 bool(data.get("modal", False)), base_data)


def member_data(fleet: Fleet, member: Member) -> dict:
    """The member's vehicle data (base file with the overrides applied in order; not validated).

    The fleet-wide overrides come first, then the choices' (which never touch the same key, see
    :func:`load_fleet`, so their order does not matter).

    >>> f = Fleet("f", "f.yaml", "", {}, {}, [], base_data={"b": {"engine": "e1", "axles": [{"rrc_iso": 0.006}]}})
    >>> member_data(f, Member("b-x", "b", "b.yaml", {"tyres": "x"}, [{}, {"axles.0.rrc_iso": 0.005}]))
    {'engine': 'e1', 'axles': [{'rrc_iso': 0.005}]}
    """
    from .stages.variants import apply_overrides

    where = f"{fleet.path} (vehicle {member.id})"
    data = fleet.base_data[member.base]
    fleet_wide, *choices = member.overrides
    if fleet_wide:
        data = apply_overrides(data, fleet_wide, f"{where}: overrides")
    merged = {k: v for c in choices for k, v in c.items()}
    return apply_overrides(data, merged, f"{where}: " + ", ".join(f"options.{o}.choices.{c}"
                                                              for o, c in member.choices.items()))


def member_vehicle(fleet: Fleet, member: Member) -> dict:
    """The member's vehicle, validated against the vehicle schema and completed with its defaults."""
    from .io.yamlschema import read_vehicle_data

    source = f"{fleet.path} (vehicle {member.id}: {member.base}" + "".join(
        f", {o}={c}" for o, c in member.choices.items()) + ")"
    return read_vehicle_data(member_data(fleet, member), source)


def batches(ids: list[str], batch_size: int) -> list[list[str]]:
    """Consecutive groups of at most ``batch_size`` ids (the last one may be shorter).

    >>> batches(["a", "b", "c", "d", "e"], 2)
    [['a', 'b'], ['c', 'd'], ['e']]
    """
    if batch_size < 1:
        raise ValueError("batch_size >= 1")
    return [ids[i: i + batch_size] for i in range(0, len(ids), batch_size)]


def batch_names(prefix: str, n: int) -> list[str]:
    """Names of ``n`` batches: ``<prefix>-001`` ... (at least three digits, zero-padded to sort).

    >>> batch_names("batch", 2), batch_names("fleet-x", 1000)[-1]
    (['batch-001', 'batch-002'], 'fleet-x-1000')
    """
    width = max(3, len(str(n)))
    return [f"{prefix}-{i:0{width}d}" for i in range(1, n + 1)]


def simulation_inputs(spec: Mapping[str, Any], results: str, inputs: str) -> dict[str, str]:
    """Lab artifacts (and component files) the simulation of a vehicle reads, role -> file.

    ``fuel_map``, ``full_load``, ``whtc_by_mission`` of its engine, ``loss_map`` of its gearbox, with an
    alternator its ``alternator_map`` (and ``alternator_yaml`` when the alternator folder has one), with a WHR
    unit its ``whr_map`` and the engine's ``exhaust_map``, and ``cycle_<id>`` for each mission cycle: the files
    the lab rules write below ``results``.
    """
    eng, gbx = spec.get("engine"), spec.get("gearbox")
    files = {
        "fuel_map": f"{results}/engines/{eng}/fuel_map.parquet",
        "full_load": f"{results}/engines/{eng}/full_load.parquet",
        "whtc_by_mission": f"{results}/engines/{eng}/whtc_by_mission.parquet",
        "loss_map": f"{results}/gearboxes/{gbx}/loss_map.parquet",
    }
    alt = spec.get("alternator")
    if alt:
        files["alternator_map"] = f"{results}/alternators/{alt}/alternator_map.parquet"
        drive = Path(inputs) / "alternators" / alt / "alternator.yaml"
        if drive.exists():
            files["alternator_yaml"] = str(drive)
    whr = spec.get("whr")
    whr = whr.get("unit") if isinstance(whr, Mapping) else whr
    if whr:
        files["whr_map"] = f"{results}/whr/{whr}/whr_map.parquet"
        files["exhaust_map"] = f"{results}/engines/{eng}/exhaust_map.parquet"
    if spec.get("mode") == "declaration":  # the method fixes the cycles (rules/declaration.smk ingests them)
        from .declaration.expand import expand_declaration

        for c in sorted(expand_declaration(dict(spec), "vehicle").cycle_files):
            files[f"cycle_{c}"] = f"{results}/declaration/cycles/{c}.parquet"
        return files
    for c in sorted({m.get("cycle") for m in spec.get("missions", []) if isinstance(m, Mapping)}):
        files[f"cycle_{c}"] = f"{results}/cycles/{c}.parquet"
    return files
