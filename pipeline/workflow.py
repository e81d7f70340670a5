"""Checks the Snakemake workflow runs before it builds its job graph, and the results-folder lock.

``rules/common.smk`` builds file paths from ids found in the study: component folder names, vehicle file
names, the ``engine``/``gearbox``/``alternator``/``whr`` keys of a vehicle (or of a variant's overrides),
mission cycles, ``whr.yaml``'s ``engine``.  :func:`check_study` validates all of them *before* any path is
built, so a hostile or mistyped id (``../../x``, ``e 325``, a folder that does not exist) ends in one
message naming the file, the key and the folder instead of Snakemake's ``MissingInputException`` or a read
outside the study.  It also refuses inputs that resolve outside the inputs folder (symbolic links to
``/etc/passwd``) and files that are not regular files (a FIFO would block the reader forever).

:func:`acquire_results_lock` keeps a second workflow run off a results folder in use: an exclusive
``flock`` on ``<results>/.hdv_co2.lock`` held by the Snakemake process for the whole run.  The operating
system drops the lock when that process ends, however it ends (success, error, ``kill -9``), so a crashed
run never leaves a stale lock behind; the file itself stays and is reused.
"""
from __future__ import annotations

import errno
import fcntl
import os
import re
import socket
import stat
from pathlib import Path
from typing import Any, Mapping

from .errors import InputError, Violation, excerpt

#: Pattern every id must match before a path is built from it (STYLE.md wildcard rule).
ID_PATTERN = "^[A-Za-z0-9-]+$"
_ID_RE = re.compile(r"[A-Za-z0-9-]+")

#: Component kind (folder below inputs/) -> marker files, any of which makes a folder a component.
COMPONENT_MARKERS: dict[str, tuple[str, ...]] = {
    "engines": ("engine.yaml",),
    "gearboxes": ("gearbox.yaml",),
    "alternators": ("iso8854_points.csv",),
    "whr": ("burner_bench.csv",),
}
#: Vehicle key -> (component kind, required).
VEHICLE_COMPONENT_KEYS: dict[str, tuple[str, bool]] = {
    "engine": ("engines", True),
    "gearbox": ("gearboxes", True),
    "alternator": ("alternators", False),
    "whr": ("whr", False),
}
#: Largest study configuration accepted, counted with every YAML alias expanded. [values]
MAX_CONFIG_VALUES = 100_000

LOCK_NAME = ".hdv_co2.lock"
_HELD_LOCKS: dict[str, int] = {}


def is_id(value: Any) -> bool:
    """True for a string matching :data:`ID_PATTERN` (``$`` does not let a trailing newline through).

    >>> is_id("e325"), is_id("../x"), is_id("e325\\n"), is_id(325)
    (True, False, False, False)
    """
    return isinstance(value, str) and _ID_RE.fullmatch(value) is not None


def whr_unit_id(value: Any) -> Any:
    """Unit id of a vehicle's ``whr`` value: the id string itself or the mapping's ``unit`` (None if absent)."""
    if isinstance(value, Mapping):
        return value.get("unit")
    return value


def _shown(value: Any) -> str:
    return excerpt(repr(value), 60)


def _inside(path: str, root_real: str) -> bool:
    real = os.path.realpath(path)
    return real == root_real or real.startswith(root_real.rstrip(os.sep) + os.sep)


def check_inputs_tree(inputs: str | Path) -> list[Violation]:
    """Links leading outside ``inputs``, non-regular files, and folder/file names that are not ids.

    Nothing is opened: links are resolved by name, files are ``lstat``-ed.
    """
    root = str(inputs)
    if not os.path.isdir(root):
        return []
    root_real = os.path.realpath(root)
    out: list[Violation] = []
    for folder, dirs, files in os.walk(root, followlinks=False):
        for name in sorted(dirs + files):
            full = os.path.join(folder, name)
            try:
                st = os.lstat(full)
            except OSError:
                continue
            if stat.S_ISLNK(st.st_mode):
                if not _inside(full, root_real):
                    out.append(Violation(
                        file=full, rule=f"every input resolves inside the inputs folder {root} (no links to "
                                        "files elsewhere)",
                        value="symbolic link leading outside the inputs folder: refused, not read"))
            elif not (stat.S_ISREG(st.st_mode) or stat.S_ISDIR(st.st_mode)):
                out.append(Violation(file=full, rule="inputs are regular files or folders (no pipes, sockets "
                                                     "or devices)", value="not a regular file: refused, not read"))
        dirs.sort()
    for kind in COMPONENT_MARKERS:
        base = Path(root) / kind
        if base.is_dir():
            for p in sorted(base.iterdir()):
                if p.is_dir() and not is_id(p.name):
                    out.append(_name_violation(p, "component folder"))
    for sub, suffix in (("vehicles", ".yaml"), ("cycles", ".vdri")):
        base = Path(root) / sub
        if base.is_dir():
            for p in sorted(base.glob(f"*{suffix}")):
                if not is_id(p.stem):
                    out.append(_name_violation(p, f"{sub[:-1]} file"))
    return out


def _name_violation(path: Path, what: str) -> Violation:
    return Violation(file=str(path), rule=f"{what} name is an id: letters, digits and '-' ({ID_PATTERN}); "
                                          "the workflow builds file names from it",
                     value=_shown(path.stem if path.is_file() else path.name))


def _line(node, parts) -> str:
    from .io.yamlschema import _node_line

    line = _node_line(node, parts) if node is not None else None
    return f" (line {line})" if line else ""


def _component_ref(value, key: str, kind: str, required: bool, inputs: str, source: str, column: str,
                   where: str) -> list[Violation]:
    if value is None:
        if required:
            return [Violation(file=source, rule=f"{key} names a component folder below {inputs}/{kind}",
                              column=column, value=f"missing{where}")]
        return []
    if not is_id(value):
        return [Violation(file=source, rule=f"{key} is a component id matching {ID_PATTERN} (a folder name below "
                                            f"{inputs}/{kind}, never a path)",
                          column=column, value=f"{_shown(value)}{where}")]
    folder = Path(inputs) / kind / value
    markers = COMPONENT_MARKERS[kind]
    if not folder.is_dir():
        return [Violation(file=source, rule=f"{key} names an existing component folder {inputs}/{kind}/<{key}>",
                          column=column, value=f"folder {folder} does not exist{where}")]
    if not any((folder / m).is_file() for m in markers):
        return [Violation(file=source, rule=f"the {key} folder holds {' or '.join(markers)}",
                          column=column, value=f"{folder} has no {' or '.join(markers)}{where}")]
    return []


def check_vehicle_refs(spec: Any, source: str, inputs: str | Path, node=None,
                       prefix: str = "") -> list[Violation]:
    """Component ids, mission names, cycles and loadings of one vehicle (or merged variant) spec."""
    inputs = str(inputs)
    if not isinstance(spec, Mapping):
        return [Violation(file=source, rule="vehicle YAML is a mapping of keys to values",
                          value="empty document" if spec is None else f"a {type(spec).__name__}")]
    out: list[Violation] = []
    for key, (kind, required) in VEHICLE_COMPONENT_KEYS.items():
        value, column, parts = spec.get(key), prefix + key, [key]
        if key == "whr" and isinstance(value, Mapping):  # {unit: <id>, kind: ...} (schemas/vehicle.schema.yaml)
            value, column, parts = value.get("unit"), prefix + "whr.unit", ["whr", "unit"]
            if value is None:
                continue  # the schema reports the missing key
        out += _component_ref(value, key, kind, required, inputs, source, column, _line(node, parts))
    engine = spec.get("engine")
    if spec.get("whr") is not None and is_id(engine) and (Path(inputs) / "engines" / engine).is_dir():
        exhaust = Path(inputs) / "engines" / engine / "exhaust_map.csv"
        if not exhaust.is_file():
            out.append(Violation(file=source, rule="a vehicle with a WHR unit has an engine with an exhaust map "
                                                   "(the unit's exhaust comes from it, seed §4.2.4)",
                                 column=prefix + "whr", value=f"{exhaust} does not exist{_line(node, ['whr'])}"))
    missions = spec.get("missions", [])
    if not isinstance(missions, list):
        return out + [Violation(file=source, rule="missions is a list", column=prefix + "missions",
                                value=_shown(missions))]
    for i, m in enumerate(missions):
        col = f"{prefix}missions[{i}]"
        if not isinstance(m, Mapping):
            out.append(Violation(file=source, rule="each mission is a mapping with name, cycle and loadings",
                                 column=col, value=_shown(m)))
            continue
        for key in ("name", "cycle"):
            if not is_id(m.get(key)):
                out.append(Violation(file=source, rule=f"mission {key} is an id matching {ID_PATTERN}",
                                     column=f"{col}.{key}",
                                     value=f"{_shown(m.get(key))}{_line(node, ['missions', i, key])}"))
        if is_id(m.get("cycle")):
            cycle = Path(inputs) / "cycles" / f"{m['cycle']}.vdri"
            if not cycle.is_file():
                out.append(Violation(file=source, rule=f"mission cycle names a file {inputs}/cycles/<cycle>.vdri",
                                     column=f"{col}.cycle",
                                     value=f"{cycle} does not exist{_line(node, ['missions', i, 'cycle'])}"))
        loadings = m.get("loadings", [])
        if not isinstance(loadings, list) or not all(is_id(x) for x in loadings):
            out.append(Violation(file=source, rule=f"mission loadings are a list of ids matching {ID_PATTERN}",
                                 column=f"{col}.loadings",
                                 value=f"{_shown(loadings)}{_line(node, ['missions', i, 'loadings'])}"))
    return out


def _merged_variant(base: Mapping, overrides: Mapping) -> dict:
    spec = dict(base)
    for key, value in overrides.items():
        if "." not in str(key):
            spec[key] = value
    return spec


def check_study(inputs: str | Path, config: Mapping) -> list[Violation]:
    """Every problem that would stop the workflow while it builds its job graph, all at once.

    Checks :func:`check_inputs_tree`, each selected vehicle file (parsed with the bounded YAML loader) and
    each variant's merged overrides with :func:`check_vehicle_refs`, and every ``whr.yaml`` and
    ``alternator.yaml`` against its schema (``whr.yaml``'s ``engine`` must name an engine folder holding
    ``exhaust_map.csv``).
    """
    from .io import yamlschema
    from .io.yamlio import load_yaml

    inputs = str(inputs)
    out = check_inputs_tree(inputs)
    if not os.path.isdir(inputs) or any("resolves inside" in v.rule or "regular files" in v.rule for v in out):
        return out  # nothing is read from a study holding links out of it
    vehicles_dir = Path(inputs) / "vehicles"
    selected = list(config.get("vehicles") or [])
    names = selected or sorted(p.stem for p in vehicles_dir.glob("*.yaml"))
    specs: dict[str, Any] = {}
    for name in names:
        path = vehicles_dir / f"{name}.yaml"
        if not is_id(name) or not path.is_file():
            continue  # bad names are reported above; unknown config vehicles by common.smk
        try:
            data, node = load_yaml(path)
        except InputError as err:
            out += err.violations
            continue
        specs[name] = data
        out += check_vehicle_refs(data, str(path), inputs, node)
    for vname, variant in sorted((config.get("variants") or {}).items()):
        if not isinstance(variant, Mapping) or variant.get("base") not in specs:
            continue
        base = specs[variant["base"]]
        if not isinstance(base, Mapping):
            continue
        overrides = variant.get("overrides") or {}
        merged = _merged_variant(base, overrides)
        prefix = f"variants.{vname}.overrides."
        refs = check_vehicle_refs(merged, "config", inputs, prefix=prefix)
        # a problem of the base file is reported once, with the base file's name
        out += [v for v in refs if (v.column or "")[len(prefix):].split(".")[0].split("[")[0] in overrides]
    for kind, reader, name in (("whr", yamlschema.read_whr_yaml, "whr.yaml"),
                               ("alternators", yamlschema.read_alternator_yaml, "alternator.yaml")):
        base = Path(inputs) / kind
        if not base.is_dir():
            continue
        for folder in sorted(p for p in base.iterdir() if p.is_dir() and is_id(p.name)):
            path = folder / name
            if not path.is_file():
                continue
            try:
                spec = reader(path)
            except InputError as err:
                out += err.violations
                continue
            engine = spec.get("engine") if kind == "whr" else None
            if engine is not None:
                exhaust = Path(inputs) / "engines" / engine / "exhaust_map.csv"
                if not exhaust.is_file():
                    out.append(Violation(
                        file=str(path), rule=f"engine names an engine folder {inputs}/engines/<engine> holding "
                                             "exhaust_map.csv (seed Fig. 14 comparison)",
                        column="engine", value=f"{exhaust} does not exist"))
    return out


def raise_study_problems(inputs: str | Path, config: Mapping) -> None:
    """:func:`check_study`, raising :class:`InputError` when anything is wrong."""
    problems = check_study(inputs, config)
    if problems:
        raise InputError(problems, context="the study (checked before the job graph is built)")


# ---------------------------------------------------------------------------------------- config size


def expanded_size(obj: Any, limit: int = MAX_CONFIG_VALUES) -> int:
    """Number of values in a parsed YAML/JSON object with shared sub-objects counted at every use.

    Memoised on object identity, so a "billion laughs" document (nine lists of nine references each) is
    measured in microseconds instead of being walked.  Counting stops just above ``limit``.
    """
    memo: dict[int, int] = {}

    def size(x: Any, depth: int) -> int:
        key = id(x)
        if key in memo:
            return memo[key]
        n = 1
        if depth > 200:
            return limit + 1
        if isinstance(x, Mapping):
            for v in x.values():
                n += size(v, depth + 1)
                if n > limit:
                    break
        elif isinstance(x, (list, tuple)):
            for v in x:
                n += size(v, depth + 1)
                if n > limit:
                    break
        memo[key] = min(n, limit + 1)
        return memo[key]

    return size(obj, 0)


def config_size_error(config: Any, limit: int = MAX_CONFIG_VALUES) -> str | None:
    """Message refusing a study configuration of more than ``limit`` values (YAML alias bomb), else None."""
    if expanded_size(config, limit) <= limit:
        return None
    return InputError(Violation(
        file="config", rule=f"study configuration of at most {limit} values with YAML aliases expanded",
        value=f"more than {limit} values (YAML alias expansion bomb?)")).format()


# ---------------------------------------------------------------------------------------- results lock


def _lock_holder(fd: int) -> str:
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        text = os.read(fd, 200).decode("utf-8", "replace").strip()
    except OSError:
        text = ""
    return excerpt(text, 100) if text else "another process"


def acquire_results_lock(results: str | Path) -> str:
    """Hold an exclusive lock on ``<results>/.hdv_co2.lock`` until :func:`release_results_lock` or exit.

    Raises
    ------
    InputError
        The folder is locked by another live run, or the lock file cannot be created.
    """
    results = str(results)
    path = os.path.join(results, LOCK_NAME)
    key = os.path.realpath(path)
    if key in _HELD_LOCKS:
        return path
    try:
        os.makedirs(results, exist_ok=True)
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    except OSError as exc:
        raise InputError(Violation(file=path, rule="the results folder is writable (it holds the run lock)",
                                   value=exc.strerror or type(exc).__name__)) from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            os.close(fd)
            raise
        holder = _lock_holder(fd)
        os.close(fd)
        raise InputError(Violation(
            file=results, rule="one workflow run at a time per results folder",
            value=f"in use by {holder} (lock {path}); wait for that run to end - its lock is released when "
                  "it ends or dies - or use another results folder")) from None
    os.ftruncate(fd, 0)
    os.write(fd, f"run pid {os.getpid()} on {socket.gethostname()}\n".encode())
    _HELD_LOCKS[key] = fd
    return path


def release_results_lock(results: str | Path) -> None:
    """Release the lock taken by :func:`acquire_results_lock` in this process (no-op otherwise)."""
    key = os.path.realpath(os.path.join(str(results), LOCK_NAME))
    fd = _HELD_LOCKS.pop(key, None)
    if fd is not None:
        try:
            os.ftruncate(fd, 0)
        except OSError:
            pass
        os.close(fd)


#: A statement at column 0 that starts an import: ``import x`` or ``from x import ...``, with its
#: parenthesised or backslash-continued name list.
_TOP_IMPORT_RE = re.compile(
    r"^(?:import[ \t]+[^\n]*|from[ \t]+[.\w]+[ \t]+import[ \t]*(?:\([^)]*\)|(?:[^\n]*\\\n)*[^\n]*))",
    re.MULTILINE,
)


def top_level_imports(source: str, filename: str = "<module>") -> list:
    """The import statements in the body of a module (``ast.Import``/``ast.ImportFrom`` nodes, in order).

    The workflow lists the package modules a rule's code imports at module level as the rule's inputs
    (``rules/common.smk``, ``module_files``). Parsing only the statements that start an import at column 0
    gives the same nodes as walking the body of the whole module's syntax tree, at a fraction of the cost
    (Snakemake evaluates this for ~60 modules whenever it reads the workflow). A line inside a string that
    looks like an import may add a module (one more input, never one less); if the extract does not parse,
    the whole source is parsed.
    """
    import ast

    snippet = "\n".join(m.group(0) for m in _TOP_IMPORT_RE.finditer(source))
    try:
        tree = ast.parse(snippet, filename=filename)
    except SyntaxError:
        tree = ast.parse(source, filename=filename)
    return [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
