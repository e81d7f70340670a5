# Helpers of the workflow: input discovery, wildcard constraints, module-source inputs.
#
# The Snakefile is parsed once per Snakemake process, and the DAG asks the same questions many times (the
# vehicle of every rule's input function, the imports of every package module): parse results are cached
# for the life of this parse (functools.cache), and a new parse starts with empty caches.
import copy
import functools
import importlib.util
import json
import os
import re
import shlex
from pathlib import Path

from pipeline import fleet as fleets
from pipeline import workflow as study
from pipeline.errors import InputError
from pipeline.io.yamlschema import read_whr_yaml
from pipeline.io.yamlio import load_yaml_data

from pipeline.inputs_folder import inputs_folder_problem

INPUTS = os.path.normpath(str(config["inputs"]))
RESULTS = os.path.normpath(str(config["results"]))
INPUTS_PROBLEM = inputs_folder_problem(INPUTS)
if INPUTS_PROBLEM:
    raise WorkflowError(INPUTS_PROBLEM)


def _workflow_error(err):
    """An InputError as Snakemake's WorkflowError: the message, no traceback."""
    return WorkflowError(err.format())


# ids, references, links and whr.yaml/alternator.yaml checked before any path is built from them
try:
    study.raise_study_problems(INPUTS, config)
except InputError as err:
    raise _workflow_error(err)


def lock_results():
    """Refuse a second run on a results folder in use (lock held until this Snakemake process ends)."""
    try:
        study.acquire_results_lock(RESULTS)
    except InputError as err:
        raise _workflow_error(err)


def unlock_results():
    study.release_results_lock(RESULTS)


wildcard_constraints:
    engine="[A-Za-z0-9-]+",
    alternator="[A-Za-z0-9-]+",
    whr="[A-Za-z0-9-]+",
    gearbox="[A-Za-z0-9-]+",
    cycle="[A-Za-z0-9-]+",
    vehicle="[A-Za-z0-9-]+",
    variant="[A-Za-z0-9-]+",
    mission="[A-Za-z0-9-]+",
    loading="[A-Za-z0-9-]+",


def _ids(kind, marker):
    """Component ids: folders below inputs/<kind>/ holding the marker file(s)."""
    root = Path(INPUTS) / kind
    if not root.is_dir():
        return []
    markers = [marker] if isinstance(marker, str) else marker
    return sorted(
        p.name
        for p in root.iterdir()
        if p.is_dir() and any((p / m).exists() for m in markers)
    )


def _one_of(folder, names, what):
    """The single existing file among `names` in `folder` (canonical CSV or VECTO format)."""
    found = [str(Path(folder) / n) for n in names if (Path(folder) / n).exists()]
    if len(found) != 1:
        raise WorkflowError(
            f"{folder}: expected exactly one {what} file among {', '.join(names)}, found {len(found)}"
        )
    return found[0]


def _package_dirs():
    """Source folders of the package in the project beside the Snakefile: ``pipeline``, plus the
    package-dir entries of pyproject.toml (``pipeline.schemas`` lives in ``schemas/``).
    """
    import tomllib

    dirs = {"pipeline": "pipeline"}
    pyproject = Path(workflow.basedir, "pyproject.toml")
    if pyproject.is_file():
        with open(pyproject, "rb") as fh:
            setuptools = tomllib.load(fh).get("tool", {}).get("setuptools", {})
        dirs.update(setuptools.get("package-dir", {}))
    return dirs


PACKAGE_DIRS = _package_dirs()


def _module_source(name):
    """Source file of a package module in the project's own tree (None when it has none there)."""
    prefixes = [p for p in PACKAGE_DIRS if name == p or name.startswith(f"{p}.")]
    if not prefixes:
        return None
    prefix = max(prefixes, key=len)
    parts = name[len(prefix) + 1 :].split(".") if name != prefix else []
    folder = Path(workflow.basedir, PACKAGE_DIRS[prefix], *parts)
    for candidate in (folder / "__init__.py", folder.parent / f"{folder.name}.py"):
        if candidate.is_file():
            return str(candidate)
    return None


@functools.cache
def _module_origin(name):
    """Source file of a module: in the project's tree, else wherever it is installed (None if not found)."""
    source = _module_source(name)
    if source is not None:
        return source
    spec = importlib.util.find_spec(name)
    return spec.origin if spec is not None else None


@functools.cache
def _module_imports(name, origin):
    """pipeline.* modules imported at module level by a module (parsed, not imported)."""
    import ast

    nodes = study.top_level_imports(Path(origin).read_text(), origin)
    is_pkg = origin.endswith("__init__.py")
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    found = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("pipeline."))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parent = ".".join(base[: len(base) - node.level + 1])
                mod = f"{parent}.{node.module}" if node.module else parent
            else:
                mod = node.module or ""
            if mod.startswith("pipeline."):
                found.add(mod)
                origin_ = _module_origin(mod)
                if origin_ is not None and origin_.endswith("__init__.py"):
                    # "from package import module"
                    found.update(
                        f"{mod}.{a.name}"
                        for a in node.names
                        if _module_origin(f"{mod}.{a.name}") is not None
                    )
    return frozenset(found)


def _workdir_relative(path):
    """A file below the working directory as a path relative to it (how Snakemake resolves rule inputs)."""
    rel = os.path.relpath(path)
    if rel == os.pardir or rel.startswith(os.pardir + os.sep):
        return path
    return Path(rel).as_posix()


def module_files(*modules):
    """Source files of package modules and of the pipeline modules they import at module level.

    Listed as rule inputs, so editing a physics module reruns exactly the rules that use it (Snakemake
    reruns on a changed script, not on a changed imported module).  The files are those of the project's
    own source tree beside the Snakefile, listed relative to the working directory
    (``pipeline/models/fuel_map.py``, ``schemas/tables.py``), so a moved or copied project does not rerun.
    """
    return list(_module_files(modules))


@functools.cache
def _module_files(modules):
    """module_files of a tuple of module names (cached: rules share their module lists)."""
    todo, seen, out = list(modules), set(), set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        origin = _module_origin(name)
        if origin is None:
            raise WorkflowError(
                f"package module {name} not found: is the package installed?"
            )
        out.add(origin)
        todo.extend(_module_imports(name, origin) - seen)
    return tuple(sorted(_workdir_relative(p) for p in out))


# modules the simulation depends on (pipeline.sim.core.CODE_MODULES, read without importing numba)
SIM_CODE_MODULES = [
    "pipeline.sim.core",
    "pipeline.sim.kernel",
    "pipeline.sim.mission",
    "pipeline.sim.powertrain",
    "pipeline.sim.cycle",
    "pipeline.sim.inputs",
    "pipeline.sim.jit",
    "pipeline.sim.components",
    "pipeline.sim.component_setup",
    "pipeline.sim.whr_step",
    "pipeline.sim.lookup",
    "pipeline.models.whr_mission",
    "pipeline.models.whr",
    "pipeline.models.thermo",
    "pipeline.models.vehicle",
    "pipeline.models.driver",
    "pipeline.models.shift",
    "pipeline.models.engine",
    "pipeline.models.fuel",
    "pipeline.models.auxiliaries",
    "pipeline.models.fuel_map",
    "pipeline.models.full_load",
    "pipeline.models.gearbox_loss",
    "pipeline.models.alternator",
    "pipeline.declaration.expand",
    "pipeline.declaration.groups",
    "pipeline.declaration.loadings",
    "pipeline.declaration.auxiliaries",
    "pipeline.declaration.tables",
    "pipeline.sim.aot",
]

ENGINES = _ids("engines", "engine.yaml")
ALTERNATORS = _ids("alternators", "iso8854_points.csv")
WHRS = _ids("whr", "burner_bench.csv")
GEARBOXES = _ids("gearboxes", "gearbox.yaml")
CYCLES = sorted(p.stem for p in Path(INPUTS).glob("cycles/*.vdri"))


def engine_has_whtc(engine):
    return (Path(INPUTS) / "engines" / engine / "whtc.csv").exists()


def fuel_map_source(wildcards):
    return _one_of(
        f"{INPUTS}/engines/{wildcards.engine}",
        ["fuel_map.csv", "fuel_map.vmap"],
        "fuel map",
    )


def full_load_source(wildcards):
    return _one_of(
        f"{INPUTS}/engines/{wildcards.engine}",
        ["full_load.csv", "full_load.vfld"],
        "full-load",
    )


def loss_test_sources(wildcards):
    folder = Path(INPUTS) / "gearboxes" / wildcards.gearbox
    csv = folder / "loss_tests.csv"
    if csv.exists():
        return [str(csv)]
    files = sorted(str(p) for p in folder.glob("*.vtlm"))
    if not files:
        raise WorkflowError(f"{folder}: no loss_tests.csv and no *.vtlm loss maps")
    return files


def _whr_spec(whr):
    """whr.yaml of a WHR unit, schema-validated (keys of the file only), or {} when there is none."""
    return copy.deepcopy(_whr_spec_cached(whr))


@functools.cache
def _whr_spec_cached(whr):
    spec = Path(INPUTS) / "whr" / whr / "whr.yaml"
    if not spec.exists():
        return {}
    try:
        return read_whr_yaml(spec, fill_defaults=False)
    except InputError as err:
        raise _workflow_error(err)


def _whr_exhaust_artifacts(whr):
    """Exhaust map of the engine named in whr.yaml (seed Fig. 14; id and file checked by the study check)."""
    engine = _whr_spec(whr).get("engine")
    if engine and study.is_id(engine):
        return [f"{RESULTS}/engines/{engine}/exhaust_map.parquet"]
    return []


def whr_exhaust_map(wildcards):
    return _whr_exhaust_artifacts(wildcards.whr)


def whr_yaml(wildcards):
    spec = Path(INPUTS) / "whr" / wildcards.whr / "whr.yaml"
    return [str(spec)] if spec.exists() else []


def whr_sink_temperature(wildcards):
    """Heat-sink temperature: whr.yaml's `sink_temperature_c`, else the config's default (seed §4.2.4: 90 °C)."""
    value = _whr_spec(wildcards.whr).get("sink_temperature_c")
    if value is not None:
        return value
    return config.get("whr_sink_temperature_c", 90)


# ----------------------------------------------------------------------------------------------
# Vehicles and variants


def _load_yaml(path):
    """A YAML file's data (a fresh copy: callers may change it; the file is parsed once per parse)."""
    return copy.deepcopy(_load_yaml_cached(path))


@functools.cache
def _load_yaml_cached(path):
    try:
        return load_yaml_data(path) or {}
    except InputError as err:
        raise _workflow_error(err)


BASE_VEHICLES = sorted(p.stem for p in Path(INPUTS).glob("vehicles/*.yaml"))
if config.get("vehicles"):
    missing = sorted(set(config["vehicles"]) - set(BASE_VEHICLES))
    if missing:
        raise WorkflowError(
            f"config vehicles not found below {INPUTS}/vehicles: {', '.join(missing)}"
        )
    BASE_VEHICLES = list(config["vehicles"])
VARIANTS = {
    name: spec
    for name, spec in sorted(config.get("variants", {}).items())
    if spec["base"] in BASE_VEHICLES
}
VEHICLES = BASE_VEHICLES + list(VARIANTS)
# vehicle wildcard limited to known vehicles (keeps reports/comparison.html out of declare_and_report)
VEHICLE_RE = "|".join(re.escape(v) for v in VEHICLES) or "(?!)"


def vehicle_yaml(vehicle):
    if vehicle in VARIANTS:
        return f"{RESULTS}/variants/{vehicle}.yaml"
    return f"{INPUTS}/vehicles/{vehicle}.yaml"


def vehicle_spec(vehicle):
    """Vehicle data as needed to build the DAG (variants: base merged with the overrides' ids)."""
    if vehicle in VARIANTS:
        spec = dict(_load_yaml(vehicle_yaml(VARIANTS[vehicle]["base"])))
        for key, value in VARIANTS[vehicle]["overrides"].items():
            if "." not in key:
                spec[key] = value
        return spec
    return _load_yaml(vehicle_yaml(vehicle))


def vehicle_runs(vehicle):
    """(mission, loading) pairs simulated for a vehicle (declaration mode: those the method fixes)."""
    plan = declaration_plan(vehicle)
    if plan is not None:
        return plan.run_keys()
    spec = vehicle_spec(vehicle)
    return [
        (m["name"], l) for m in spec.get("missions", []) for l in m.get("loadings", [])
    ]


# ----------------------------------------------------------------------------------------------
# Fleets (inputs/fleets/<id>.yaml, pipeline.fleet) and simulation batches


def _load_fleets():
    """The fleets named in the config (none by default: a fleet is a study of its own), expanded; every
    problem of every fleet file at once."""
    found = fleets.fleet_ids(INPUTS)
    selected = list(config.get("fleets") or [])
    missing = sorted(set(selected) - set(found))
    if missing:
        raise WorkflowError(
            f"config fleets not found below {INPUTS}/{fleets.FLEETS_DIR}: {', '.join(missing)}"
        )
    problems, out, specs = [], {}, {}
    for fid in selected:
        path = str(fleets.fleet_path(INPUTS, fid))
        try:
            fleet = fleets.load_fleet(path, INPUTS)
        except InputError as err:
            problems += err.violations
            continue
        checked = set()
        for m in fleet.members:
            try:
                spec = specs.setdefault(fid, {})[m.id] = fleets.member_data(fleet, m)
            except InputError as err:
                problems += err.violations
                continue
            # component ids and cycles of a member, checked once per distinct combination
            key = json.dumps(
                {
                    k: spec.get(k)
                    for k in ("engine", "gearbox", "alternator", "whr", "missions")
                },
                sort_keys=True,
            )
            if key not in checked:
                checked.add(key)
                problems += study.check_vehicle_refs(
                    spec, f"{path} (vehicle {m.id})", INPUTS
                )
        out[fid] = fleet
    if problems:
        raise _workflow_error(InputError(problems, context="fleets"))
    return out, specs


# fleet id -> expanded fleet; fleet id -> member id -> the member's vehicle data (not validated)
FLEETS, MEMBER_SPECS = _load_fleets()
BATCH_SIZE = int(config.get("batch_size", fleets.DEFAULT_BATCH_SIZE))
VEHICLE_BATCH_SIZE = int(
    config.get("vehicle_batch_size", fleets.DEFAULT_VEHICLE_BATCH_SIZE)
)
# batch name -> vehicle ids (the vehicle files and variants of the study)
VEHICLE_BATCHES = dict(
    zip(
        fleets.batch_names("batch", -(-len(VEHICLES) // VEHICLE_BATCH_SIZE)),
        fleets.batches(VEHICLES, VEHICLE_BATCH_SIZE),
    )
)
BATCH_OF = {v: b for b, vs in VEHICLE_BATCHES.items() for v in vs}
# batch name -> (fleet id, member ids)
FLEET_BATCHES = {}
for _fid, _fleet in FLEETS.items():
    _groups = fleets.batches([m.id for m in _fleet.members], BATCH_SIZE)
    for _name, _ids in zip(fleets.batch_names(f"fleet-{_fid}", len(_groups)), _groups):
        FLEET_BATCHES[_name] = (_fid, _ids)
BATCH_RE = "|".join(re.escape(b) for b in [*VEHICLE_BATCHES, *FLEET_BATCHES]) or "(?!)"
FLEET_RE = "|".join(re.escape(f) for f in FLEETS) or "(?!)"


def simulation_dir(vehicle):
    """Folder written by the simulation batch of a vehicle file or variant."""
    return f"{RESULTS}/simulation/{BATCH_OF[vehicle]}"


def summary_file(vehicle):
    """summary.parquet of a vehicle, inside its batch's folder."""
    return f"{simulation_dir(vehicle)}/{vehicle}/summary.parquet"


def modal_files(vehicle):
    return [
        f"{simulation_dir(vehicle)}/{vehicle}/{m}.{l}.modal.parquet"
        for m, l in vehicle_runs(vehicle)
    ]


def fleet_batch_dirs(fleet):
    return [
        f"{RESULTS}/simulation/{b}" for b, (f, _) in FLEET_BATCHES.items() if f == fleet
    ]


def batch_inputs(wildcards):
    """Named inputs of a simulation batch: vehicle files (or fleet file and base vehicles), lab artifacts."""
    b = wildcards.batch
    if b in VEHICLE_BATCHES:
        ids = VEHICLE_BATCHES[b]
        specs = [vehicle_spec(v) for v in ids]
        files = {"vehicles": [vehicle_yaml(v) for v in ids]}
        # declaration-mode vehicles: their mission cycles and the regulation tables the expansion read
        decl = set()
        for v in ids:
            for val in declaration_simulate_inputs(v).values():
                decl.update([val] if isinstance(val, str) else val)
        if decl:
            files["declaration"] = sorted(decl)
    else:
        fid, ids = FLEET_BATCHES[b]
        specs = [MEMBER_SPECS[fid][i] for i in ids]
        members = {m.id: m for m in FLEETS[fid].members}
        files = {
            "fleet": str(fleets.fleet_path(INPUTS, fid)),
            "vehicles": sorted({members[i].base_path for i in ids}),
        }
    lab = set()
    for spec in specs:
        lab.update(fleets.simulation_inputs(spec, RESULTS, INPUTS).values())
    files["lab"] = sorted(lab)
    return files


def batch_args(wildcards):
    """Options of the simulate-batch subcommand naming the batch's vehicles."""
    b = wildcards.batch
    args = [
        f"--results-root {shlex.quote(RESULTS)} --inputs-root {shlex.quote(INPUTS)}",
        f"--whtc-correction-factor {config['whtc_correction_factor']}",
    ]
    if b in VEHICLE_BATCHES:
        args += [
            f"--vehicle {shlex.quote(vehicle_yaml(v))}" for v in VEHICLE_BATCHES[b]
        ]
    else:
        fid, ids = FLEET_BATCHES[b]
        args.append(f"--fleet {shlex.quote(str(fleets.fleet_path(INPUTS, fid)))}")
        args += [f"--member {i}" for i in ids]
        if FLEETS[fid].modal:
            args.append("--modal")
    return " ".join(args)


def component_artifacts(vehicle):
    """Lab artifacts behind a vehicle (for the declaration and the audit report)."""
    spec = vehicle_spec(vehicle)
    eng, gbx = spec.get("engine"), spec.get("gearbox")
    out = [
        f"{RESULTS}/engines/{eng}/fuel_map.parquet",
        f"{RESULTS}/engines/{eng}/fuel_map_grid.parquet",
        f"{RESULTS}/engines/{eng}/full_load.parquet",
        f"{RESULTS}/engines/{eng}/whtc_by_mission.parquet",
        f"{RESULTS}/gearboxes/{gbx}/loss_map.parquet",
    ]
    if engine_has_whtc(eng):
        out.append(f"{RESULTS}/engines/{eng}/whtc_correction.parquet")
    if spec.get("alternator"):
        out.append(f"{RESULTS}/alternators/{spec['alternator']}/alternator_map.parquet")
    whr = study.whr_unit_id(spec.get("whr"))
    if whr:
        out.append(f"{RESULTS}/whr/{whr}/whr_map.parquet")
    return out


def lab_targets():
    out = []
    for e in ENGINES:
        out += [
            f"{RESULTS}/engines/{e}/fuel_map.parquet",
            f"{RESULTS}/engines/{e}/whtc_by_mission.parquet",
        ]
        if engine_has_whtc(e):
            out.append(f"{RESULTS}/engines/{e}/whtc_correction.parquet")
    out += [f"{RESULTS}/alternators/{a}/alternator_map.parquet" for a in ALTERNATORS]
    out += [f"{RESULTS}/whr/{w}/whr_map.parquet" for w in WHRS]
    out += [f"{RESULTS}/gearboxes/{g}/loss_map.parquet" for g in GEARBOXES]
    out += [f"{RESULTS}/cycles/{c}.parquet" for c in CYCLES]
    return out


def chain_targets():
    """Intermediate artifacts of the provenance chain: targets too, so a deleted one is rebuilt by a rerun."""
    out = [f"{RESULTS}/config/whtc_weights.json"]
    for e in ENGINES:
        out += [
            f"{RESULTS}/engines/{e}/fuel_map_points.parquet",
            f"{RESULTS}/engines/{e}/fuel_map_grid.parquet",
            f"{RESULTS}/engines/{e}/full_load.parquet",
        ]
        if engine_has_whtc(e):
            out += [
                f"{RESULTS}/engines/{e}/whtc_trace.parquet",
                f"{RESULTS}/engines/{e}/whtc_measured.parquet",
            ]
    out += [f"{RESULTS}/alternators/{a}/iso8854_points.parquet" for a in ALTERNATORS]
    for w in WHRS:
        out += [f"{RESULTS}/whr/{w}/burner_bench.parquet", *_whr_exhaust_artifacts(w)]
    out += [f"{RESULTS}/gearboxes/{g}/loss_tests.parquet" for g in GEARBOXES]
    out += [vehicle_yaml(v) for v in VARIANTS]
    out += [
        f"{RESULTS}/config/declaration_weights/{v}.json"
        for v in VEHICLES
        if config.get("declaration_weights", {}).get(v)
    ]
    return sorted(set(out))


def all_targets():
    out = lab_targets() + chain_targets()
    out += [f"{RESULTS}/simulation/{b}" for b in VEHICLE_BATCHES]
    for v in VEHICLES:
        out.append(f"{RESULTS}/declarations/{v}.json")
        out.append(f"{RESULTS}/reports/{v}.html")
    if VARIANTS:
        out += [f"{RESULTS}/comparison.parquet", f"{RESULTS}/reports/comparison.html"]
    for f in FLEETS:
        out += [
            f"{RESULTS}/fleet/{f}/summary",
            f"{RESULTS}/fleet/{f}/vehicles.parquet",
            f"{RESULTS}/reports/fleets/{f}.html",
        ]
    return out


def declare_inputs(wildcards):
    spec = vehicle_spec(wildcards.vehicle)
    eng = spec.get("engine")
    files = {
        "vehicle": vehicle_yaml(wildcards.vehicle),
        "simulation": simulation_dir(wildcards.vehicle),
        "whtc_by_mission": f"{RESULTS}/engines/{eng}/whtc_by_mission.parquet",
        "artifacts": component_artifacts(wildcards.vehicle),
        "weights": declaration_weights_file(wildcards),
    }
    if engine_has_whtc(eng):
        files["whtc_correction"] = f"{RESULTS}/engines/{eng}/whtc_correction.parquet"
    return files


def weights_owner(vehicle):
    """The vehicle whose configured declaration weights apply: its own, else its variant base's (None: the
    documented defaults)."""
    weights = config.get("declaration_weights", {})
    while vehicle is not None and not weights.get(vehicle):
        vehicle = VARIANTS.get(vehicle, {}).get("base")
    return vehicle


def declaration_weights_file(wildcards):
    """Configured mission x loading weights of a vehicle (or of its variant base), as a file ([] = documented
    defaults)."""
    owner = weights_owner(wildcards.vehicle)
    if owner is not None:
        return [f"{RESULTS}/config/declaration_weights/{owner}.json"]
    return []


def declare_args(wildcards, input):
    args = [f"--summary {shlex.quote(summary_file(wildcards.vehicle))}"]
    args += [f"--artifact {a}" for a in input.artifacts]
    args += [f"--weights {w}" for w in input.weights]
    if "whtc_correction" in input.keys():
        args.append(f"--whtc-correction {input.whtc_correction}")
    return " ".join(args)


def report_args(wildcards, input):
    """Options of the declaration and its report (declare_and_report) beside the vehicle and WHTC factors."""
    description = VARIANTS.get(wildcards.vehicle, {}).get("description")
    return " ".join(
        [declare_args(wildcards, input)]
        + [f"--modal {shlex.quote(m)}" for m in modal_files(wildcards.vehicle)]
        + ([f"--description {shlex.quote(description)}"] if description else [])
    )


def compare_args(wildcards):
    """--baseline/--variant options of the comparison: each variant with its baseline."""
    args = [
        f"--baseline {b}={summary_file(b)}"
        for b in sorted({s["base"] for s in VARIANTS.values()})
    ]
    args += [f"--variant {n}={summary_file(n)}" for n in VARIANTS]
    args += [f"--variant-base {n}={spec['base']}" for n, spec in VARIANTS.items()]
    args += [
        f"--description {n}={shlex.quote(spec['description'])}"
        for n, spec in VARIANTS.items()
        if spec.get("description")
    ]
    args += [f"--declaration {v}={d}" for v, d in compare_declarations().items()]
    return " ".join(args)


def compare_declarations():
    """Declaration of every vehicle of the comparison (baselines and variants), by name."""
    names = sorted({s["base"] for s in VARIANTS.values()} | set(VARIANTS))
    return {n: f"{RESULTS}/declarations/{n}.json" for n in names}


# ----------------------------------------------------------------------------------------------
# Declaration-mode vehicles (mode: declaration): the method fixes missions, cycles, loadings and auxiliary
# powers (pipeline.declaration.expand); the job graph takes them from the expansion, the mission cycles
# from the package data (rules/declaration.smk ingests them).

_DECLARATION_PLANS = {}


def declaration_plan(vehicle):
    """The declaration plan of a declaration-mode vehicle (None for an engineering vehicle).

    Bad declared data (no group, technology not in its table, payload above the permissible masses ...)
    stops the workflow before any job, with the message naming the vehicle file, field and rule.
    """
    if vehicle in _DECLARATION_PLANS:
        return _DECLARATION_PLANS[vehicle]
    from pipeline.io.yamlschema import is_declaration_vehicle, read_vehicle_yaml
    from pipeline.declaration.expand import expand_declaration

    spec = vehicle_spec(vehicle)
    plan = None
    if is_declaration_vehicle(spec):
        path = vehicle_yaml(vehicle)
        try:
            data = spec if vehicle in VARIANTS else read_vehicle_yaml(path)
            plan = expand_declaration(data, path)
        except InputError as err:
            raise _workflow_error(err)
    _DECLARATION_PLANS[vehicle] = plan
    return plan


def _package_file(path):
    """A package data file as an input of a job, the same file in the project's own tree beside the Snakefile,
    relative to the working directory (as module_files lists the code)."""
    import pipeline

    rel = Path(path).resolve().relative_to(Path(pipeline.__file__).resolve().parent)
    return _workdir_relative(str(Path(workflow.basedir, PACKAGE_DIRS["pipeline"], rel)))


def declaration_cycles():
    """Mission cycles of every declaration-mode vehicle: {cycle id: package file}."""
    out = {}
    for v in VEHICLES:
        plan = declaration_plan(v)
        if plan is not None:
            out.update({c: _package_file(p) for c, p in plan.cycle_files.items()})
    return out


def declaration_simulate_inputs(vehicle):
    """Simulation inputs of a declaration-mode vehicle: its mission cycles and the tables the expansion read."""
    plan = declaration_plan(vehicle)
    if plan is None:
        return {}
    files = {
        f"cycle_{c}": f"{RESULTS}/declaration/cycles/{c}.parquet"
        for c in sorted(plan.cycle_files)
    }
    files["declaration_tables"] = sorted(
        _package_file(p) for p in plan.table_paths().values()
    )
    return files
