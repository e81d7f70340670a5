# Helpers of the workflow: input discovery, wildcard constraints, module-source inputs.
import importlib.util
import json
import os
import re
import shlex
from pathlib import Path

from pipeline import workflow as study
from pipeline.errors import InputError
from pipeline.io.readers import read_whr_yaml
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


def _module_origin(name):
    """Source file of a module: in the project's tree, else wherever it is installed (None if not found)."""
    source = _module_source(name)
    if source is not None:
        return source
    spec = importlib.util.find_spec(name)
    return spec.origin if spec is not None else None


def _module_imports(name, origin):
    """pipeline.* modules imported at module level by a module (parsed, not imported)."""
    import ast

    tree = ast.parse(Path(origin).read_text(), filename=origin)
    is_pkg = origin.endswith("__init__.py")
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    found = set()
    for node in tree.body:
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
    return found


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
    return sorted(_workdir_relative(p) for p in out)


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
# vehicle wildcard limited to known vehicles (keeps reports/comparison.html out of render_report)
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
    """(mission, loading) pairs simulated for a vehicle."""
    spec = vehicle_spec(vehicle)
    return [
        (m["name"], l) for m in spec.get("missions", []) for l in m.get("loadings", [])
    ]


def simulate_inputs(vehicle):
    """Named inputs of the simulation job of one vehicle."""
    spec = vehicle_spec(vehicle)
    eng, gbx = spec.get("engine"), spec.get("gearbox")
    files = {
        "vehicle": vehicle_yaml(vehicle),
        "fuel_map": f"{RESULTS}/engines/{eng}/fuel_map.parquet",
        "full_load": f"{RESULTS}/engines/{eng}/full_load.parquet",
        "whtc_by_mission": f"{RESULTS}/engines/{eng}/whtc_by_mission.parquet",
        "loss_map": f"{RESULTS}/gearboxes/{gbx}/loss_map.parquet",
    }
    if spec.get("alternator"):
        files["alternator_map"] = (
            f"{RESULTS}/alternators/{spec['alternator']}/alternator_map.parquet"
        )
        drive = Path(INPUTS) / "alternators" / spec["alternator"] / "alternator.yaml"
        if drive.exists():
            files["alternator_yaml"] = str(drive)
    cycles = sorted({m["cycle"] for m in spec.get("missions", [])})
    for c in cycles:
        files[f"cycle_{c}"] = f"{RESULTS}/cycles/{c}.parquet"
    return files


def simulate_outputs_modal(vehicle):
    return [
        f"{RESULTS}/simulation/{vehicle}/{m}.{l}.modal.parquet"
        for m, l in vehicle_runs(vehicle)
    ]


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
    if spec.get("whr"):
        out.append(f"{RESULTS}/whr/{spec['whr']}/whr_map.parquet")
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
    for v in VEHICLES:
        out.append(f"{RESULTS}/simulation/{v}/summary.parquet")
        out.append(f"{RESULTS}/declarations/{v}.json")
        out.append(f"{RESULTS}/reports/{v}.html")
    if VARIANTS:
        out += [f"{RESULTS}/comparison.parquet", f"{RESULTS}/reports/comparison.html"]
    return out


def simulate_args(wildcards, input):
    """Command-line options naming each input of the simulate subcommand."""
    args = [
        f"--vehicle {input.vehicle}",
        f"--fuel-map {input.fuel_map}",
        f"--full-load {input.full_load}",
        f"--loss-map {input.loss_map}",
        f"--whtc-by-mission {input.whtc_by_mission}",
        f"--whtc-correction-factor {config['whtc_correction_factor']}",
    ]
    if "alternator_map" in input.keys():
        args.append(f"--alternator-map {input.alternator_map}")
    if "alternator_yaml" in input.keys():
        args.append(f"--alternator-yaml {input.alternator_yaml}")
    args += [
        f"--cycle {k[len('cycle_'):]}={v}"
        for k, v in input.items()
        if k.startswith("cycle_")
    ]
    return " ".join(args)


def declare_inputs(wildcards):
    spec = vehicle_spec(wildcards.vehicle)
    eng = spec.get("engine")
    files = {
        "vehicle": vehicle_yaml(wildcards.vehicle),
        "summary": f"{RESULTS}/simulation/{wildcards.vehicle}/summary.parquet",
        "whtc_by_mission": f"{RESULTS}/engines/{eng}/whtc_by_mission.parquet",
        "artifacts": component_artifacts(wildcards.vehicle),
        "weights": declaration_weights_file(wildcards),
    }
    if engine_has_whtc(eng):
        files["whtc_correction"] = f"{RESULTS}/engines/{eng}/whtc_correction.parquet"
    return files


def declaration_weights_file(wildcards):
    """Configured mission x loading weights of a vehicle, as a file ([] = documented defaults)."""
    if config.get("declaration_weights", {}).get(wildcards.vehicle):
        return [f"{RESULTS}/config/declaration_weights/{wildcards.vehicle}.json"]
    return []


def declare_args(wildcards, input):
    args = [f"--artifact {a}" for a in input.artifacts]
    args += [f"--weights {w}" for w in input.weights]
    if "whtc_correction" in input.keys():
        args.append(f"--whtc-correction {input.whtc_correction}")
    return " ".join(args)


def report_inputs(wildcards):
    files = declare_inputs(wildcards)
    files["declaration"] = f"{RESULTS}/declarations/{wildcards.vehicle}.json"
    files["modal"] = simulate_outputs_modal(wildcards.vehicle)
    return files


def report_args(wildcards, input):
    description = VARIANTS.get(wildcards.vehicle, {}).get("description")
    return " ".join(
        [f"--artifact {a}" for a in input.artifacts]
        + [f"--modal {m}" for m in input.modal]
        + ([f"--description {shlex.quote(description)}"] if description else [])
    )


def compare_args(wildcards):
    """--baseline/--variant options of the comparison: each variant with its baseline."""
    args = [
        f"--baseline {b}={RESULTS}/simulation/{b}/summary.parquet"
        for b in sorted({s["base"] for s in VARIANTS.values()})
    ]
    args += [
        f"--variant {n}={RESULTS}/simulation/{n}/summary.parquet" for n in VARIANTS
    ]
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
