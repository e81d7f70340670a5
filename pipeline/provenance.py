"""Provenance-stamped, deterministic, atomic Parquet artifacts.

Every artifact carries one versioned JSON key ``hdv_co2.provenance`` in its Arrow schema metadata
(the GeoParquet/dvc.lock habit): producing rule, SHA-256 and size of each input file, parameters,
package version and a hash of the package modules the result depends on.  Units and descriptions
ride on the Arrow fields (``unit``, ``description``).  No wall-clock time is stored, rows are written
as given (callers sort deterministically), and the file is written to a temporary name in the
target folder and renamed only when complete, so a failed job never leaves a partial artifact.

Paths are recorded relative to the study's roots, never as absolute paths: a file below the configured
``inputs`` folder as ``inputs:<relative path>``, one below ``results`` as ``results:<relative path>``, a file
of the package itself as ``pipeline/<relative path>``.  The workflow names the roots once, in the environment
variables :data:`INPUTS_ROOT_ENV` and :data:`RESULTS_ROOT_ENV` (set by the ``Snakefile``), so the same study
run in two folders or on two machines writes byte-identical artifacts.  :func:`portable_path` makes the
recorded form, :func:`resolve_path` turns it back into a file (see ``python -m pipeline verify``).
"""
from __future__ import annotations

import hashlib
import importlib
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any, Iterable, Mapping

# numpy, pandas and pyarrow are imported by the functions that use them: commands that write only JSON
# or YAML (and the workflow, which reads this module's constants) start without loading them.

from . import __version__
from .errors import OutputError

PROVENANCE_KEY = b"hdv_co2.provenance"
PROVENANCE_VERSION = 1

#: Environment variable naming the study's inputs folder (the ``inputs`` config key); set by the Snakefile.
INPUTS_ROOT_ENV = "HDV_CO2_INPUTS"
#: Environment variable naming the study's results folder (the ``results`` config key); set by the Snakefile.
RESULTS_ROOT_ENV = "HDV_CO2_RESULTS"
#: Root names of recorded paths (``inputs:engines/e325/fuel_map.csv``) and their environment variables.
ROOT_ENVS = {"inputs": INPUTS_ROOT_ENV, "results": RESULTS_ROOT_ENV}
#: Folder holding the ``pipeline`` package: package files are recorded relative to it (``pipeline/...``).
PACKAGE_PARENT = Path(__file__).resolve().parent.parent


def study_roots(environ: Mapping[str, str] | None = None) -> dict[str, str]:
    """The roots named in the environment: ``{"inputs": folder, "results": folder}`` (unset ones left out)."""
    env = os.environ if environ is None else environ
    return {name: env[var] for name, var in ROOT_ENVS.items() if env.get(var)}


def _inside(path: str, folder: str) -> str | None:
    """``path`` relative to ``folder`` (POSIX) when it lies below it, else ``None`` (both made absolute)."""
    rel = os.path.relpath(os.path.abspath(path), os.path.abspath(folder))
    if rel == os.curdir or rel == os.pardir or rel.startswith(os.pardir + os.sep) or os.path.isabs(rel):
        return None
    return Path(rel).as_posix()


def portable_path(path: str | Path, roots: Mapping[str, str] | None = None) -> str:
    """The recorded form of a file path: relative to the study root or package folder that holds it.

    Parameters
    ----------
    path : str or Path
        A file as the command was given it (absolute or relative to the working directory).
    roots : mapping, optional
        ``{"inputs": folder, "results": folder}``; default :func:`study_roots` (the environment).

    Returns
    -------
    str
        ``inputs:<rel>`` or ``results:<rel>`` below a root (the innermost one when roots nest),
        ``pipeline/<rel>`` for a file of the package, else the path as given (POSIX separators,
        ``.``/``..`` folded), which is what a command run by hand without roots records.
    """
    text = str(path)
    found = []
    for name, folder in (study_roots() if roots is None else roots).items():
        rel = _inside(text, folder)
        if rel is not None:
            found.append((len(os.path.abspath(folder)), name, rel))
    if found:
        _, name, rel = max(found)
        return f"{name}:{rel}"
    rel = _inside(text, str(PACKAGE_PARENT / "pipeline"))
    if rel is not None:
        return f"pipeline/{rel}"
    return Path(os.path.normpath(text)).as_posix()


def split_recorded(recorded: str) -> tuple[str | None, str]:
    """``("inputs", "engines/e325/fuel_map.csv")`` of a recorded path; ``(None, path)`` without a root."""
    name, sep, rel = str(recorded).partition(":")
    if sep and name in ROOT_ENVS:
        return name, rel
    return None, str(recorded)


def resolve_path(recorded: str, roots: Mapping[str, str] | None = None) -> Path:
    """The file a recorded path names, below the given roots (default: the environment's).

    A path of a root that is not given stays relative to the working directory below a folder of the
    root's name (``inputs:x.csv`` -> ``inputs/x.csv``, the config file's defaults); ``pipeline/...`` is a
    file of the installed package; any other path is taken as it is.
    """
    roots = study_roots() if roots is None else roots
    name, rel = split_recorded(recorded)
    if name is not None:
        return Path(roots.get(name, name)) / rel
    if rel.startswith("pipeline/"):
        return PACKAGE_PARENT / rel
    return Path(rel)


def sha256_file(path: str | Path) -> str:
    """SHA-256 hex digest of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def module_source_hash(modules: Iterable[str]) -> str:
    """SHA-256 over the source files of the named package modules (sorted by name).

    Used as the ``code_hash`` of an artifact; the Snakemake rules also list the same module files as
    inputs, so editing a physics module reruns exactly the rules that import it.
    """
    import importlib.util

    h = hashlib.sha256()
    for name in sorted(set(modules)):
        spec = importlib.util.find_spec(name)  # the module's file, without running the module
        if spec is None or not spec.origin:
            raise ModuleNotFoundError(f"no source file for module {name}")
        src = Path(spec.origin)
        h.update(name.encode())
        h.update(src.read_bytes())
    return h.hexdigest()


def _umask_mode() -> int:
    """File mode of a newly created regular file under the current umask (``mkstemp`` uses 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _jsonable(obj: Any) -> Any:
    if obj is None or type(obj) in (str, int, float, bool):  # the common case, returned as is below too
        return obj
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    np = sys.modules.get("numpy")  # a numpy value exists only once numpy is imported
    if np is not None:
        if isinstance(obj, (np.integer,)):
            return int(obj)
        if isinstance(obj, (np.floating,)):
            return float(obj)
        if isinstance(obj, np.ndarray):
            return [_jsonable(v) for v in obj.tolist()]
    if isinstance(obj, Path):
        return portable_path(obj)
    return obj


def provenance_record(
    rule: str,
    inputs: Mapping[str, str | Path] | Iterable[str | Path],
    params: Mapping[str, Any] | None = None,
    code_modules: Iterable[str] = (),
    extra: Mapping[str, Any] | None = None,
) -> dict:
    """Build the provenance dictionary.

    ``inputs`` maps a role name to a path (or is a plain list of paths).  Paths are recorded by
    :func:`portable_path` (relative to the study's ``inputs``/``results`` roots), so results do not depend
    on where the study's folders are; a list of paths is keyed by those recorded paths.
    """
    if not isinstance(inputs, Mapping):
        inputs = {portable_path(p): p for p in inputs}
    files = []
    for role, path in sorted(inputs.items(), key=lambda kv: kv[0]):
        p = Path(path)
        files.append({"role": role, "path": portable_path(p), "sha256": sha256_file(p), "bytes": p.stat().st_size})
    rec = {
        "provenance_version": PROVENANCE_VERSION,
        "rule": rule,
        "package": "hdv-co2-pipeline",
        "package_version": __version__,
        "code_modules": sorted(set(code_modules)),
        "code_hash": module_source_hash(code_modules) if code_modules else None,
        "inputs": files,
        "params": _jsonable(params or {}),
    }
    if extra:
        rec["extra"] = _jsonable(extra)
    return rec


def table_from_frame(
    df: pd.DataFrame,
    units: Mapping[str, str] | None = None,
    descriptions: Mapping[str, str] | None = None,
) -> pa.Table:
    """Arrow table from a DataFrame without the pandas index, with unit/description field metadata."""
    import pyarrow as pa

    table = pa.Table.from_pandas(df, preserve_index=False)
    fields = []
    for f in table.schema:
        md = {}
        if units and f.name in units:
            md[b"unit"] = units[f.name].encode()
        if descriptions and f.name in descriptions:
            md[b"description"] = descriptions[f.name].encode()
        fields.append(f.with_metadata(md) if md else f.with_metadata(None))
    return pa.Table.from_arrays(table.columns, schema=pa.schema(fields))


def write_artifact(
    df: pd.DataFrame,
    path: str | Path,
    provenance: Mapping[str, Any],
    units: Mapping[str, str] | None = None,
    descriptions: Mapping[str, str] | None = None,
    extra_metadata: Mapping[str, Any] | None = None,
) -> Path:
    """Write ``df`` as a provenance-stamped Parquet file, atomically and deterministically.

    ``extra_metadata`` adds further namespaced JSON keys (e.g. ``hdv_co2.checks``,
    ``hdv_co2.extrapolation``); keys are prefixed with ``hdv_co2.`` when they are not already.
    """
    import pyarrow.parquet as pq

    path = Path(path)
    table = table_from_frame(df, units, descriptions)
    meta = {PROVENANCE_KEY: json.dumps(_jsonable(provenance), sort_keys=True).encode()}
    for key, value in (extra_metadata or {}).items():
        k = key if key.startswith("hdv_co2.") else f"hdv_co2.{key}"
        meta[k.encode()] = json.dumps(_jsonable(value), sort_keys=True).encode()
    table = table.replace_schema_metadata(meta)
    _atomic_write(path, lambda tmp: pq.write_table(table, tmp, compression="zstd", write_statistics=True))
    return path


def _atomic_write(path: Path, write) -> None:
    """Call ``write(tmp_path)`` on a temporary file beside ``path``, then rename it into place.

    A failure removes the temporary file and leaves any earlier ``path`` untouched; the file gets the
    permissions of a normally created file (``mkstemp`` itself would give 0600).  A folder that cannot be
    written (read-only, full disk) raises :class:`~pipeline.errors.OutputError`.
    """
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputError(path, exc.strerror or type(exc).__name__) from None
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, path)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError) and exc.errno is not None:
            raise OutputError(path, exc.strerror or type(exc).__name__) from None
        raise


def write_text_atomic(text: str | bytes, path: str | Path) -> Path:
    """Write a text/bytes file atomically (temporary file + rename)."""
    path = Path(path)
    data = text.encode() if isinstance(text, str) else text
    _atomic_write(path, lambda tmp: Path(tmp).write_bytes(data))
    return path


def replace_folder(tmp: str | Path, out: str | Path) -> None:
    """Put the completed folder ``tmp`` in place of ``out`` (removed first if present) by a rename, so a reader
    sees the old folder or the whole new one; an OS error becomes :class:`OutputError` naming ``out``."""
    out = Path(out)
    try:
        if out.is_dir():
            shutil.rmtree(out)
        os.replace(tmp, out)
    except OSError as exc:
        raise OutputError(out, exc.strerror or type(exc).__name__) from None


def read_artifact(path: str | Path) -> tuple[pd.DataFrame, dict]:
    """Read an artifact: ``(frame, metadata)`` where metadata maps key (without ``hdv_co2.``) to JSON."""
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    md = table.schema.metadata or {}
    meta = {}
    for k, v in md.items():
        key = k.decode()
        if key.startswith("hdv_co2."):
            meta[key[len("hdv_co2."):]] = json.loads(v)
    return table.to_pandas(), meta


def read_provenance(path: str | Path) -> dict:
    """The ``hdv_co2.provenance`` record of an artifact."""
    import pyarrow.parquet as pq

    md = pq.read_schema(path).metadata or {}
    return json.loads(md[PROVENANCE_KEY])


def field_units(path: str | Path) -> dict[str, str]:
    """Units recorded on the Arrow fields of an artifact."""
    import pyarrow.parquet as pq

    schema = pq.read_schema(path)
    return {f.name: f.metadata[b"unit"].decode() for f in schema if f.metadata and b"unit" in f.metadata}
