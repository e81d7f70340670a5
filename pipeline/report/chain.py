"""Provenance chain: from the artifacts a declaration or report reads back to the raw input files.

Every Parquet artifact carries ``hdv_co2.provenance`` (see :mod:`pipeline.provenance`): the rule that made
it and each input file with its SHA-256 and size.  Inputs that are themselves derived files (Parquet
artifacts, or YAML files written by ``derive-variant`` whose first line is a
``# hdv_co2.provenance: {...}`` comment) are opened in turn; the leaves are the raw files.  The walk also
checks that the chain is intact: a derived input must exist and still have the SHA-256 recorded by the
artifact that read it, and a raw file that still exists must still have its recorded SHA-256, otherwise
the declaration would cite numbers that no longer follow from the files named.

Paths are recorded and reported in their portable form (``inputs:engines/e325/fuel_map.csv``,
``results:engines/e325/fuel_map.parquet``, :func:`pipeline.provenance.portable_path`) and resolved against
the study's roots (:func:`pipeline.provenance.resolve_path`) to be opened.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable

from ..errors import InputError, Violation
from ..provenance import PROVENANCE_KEY, portable_path, resolve_path, sha256_file

#: Marker of the provenance comment on the first line of a derived text file (``derive-variant``).
TEXT_PROVENANCE_PREFIX = "# hdv_co2.provenance: "


def norm_path(path: str | Path) -> str:
    """Path as recorded: relative to the study's roots (:func:`pipeline.provenance.portable_path`)."""
    return portable_path(path)


def text_provenance(path: str | Path) -> dict | None:
    """The provenance record in the first line of a derived text file, or ``None`` for a raw file."""
    try:
        with open(path, "r", encoding="utf-8") as fh:
            first = fh.readline()
    except (OSError, UnicodeDecodeError):
        return None
    if not first.startswith(TEXT_PROVENANCE_PREFIX):
        return None
    try:
        return json.loads(first[len(TEXT_PROVENANCE_PREFIX):])
    except json.JSONDecodeError:
        return None


def file_provenance(path: str | Path) -> dict | None:
    """Provenance record of a derived file (Parquet artifact or derived text file), else ``None``."""
    p = Path(path)
    if p.suffix == ".parquet":
        import pyarrow.parquet as pq

        try:
            md = pq.read_schema(p).metadata or {}
        except Exception:  # noqa: BLE001 - not a readable Parquet file: reported by the caller
            return None
        if PROVENANCE_KEY in md:
            try:
                return json.loads(md[PROVENANCE_KEY])
            except json.JSONDecodeError:
                return None
        return None
    return text_provenance(p)


def walk_provenance(paths: Iterable[str | Path]) -> tuple[list[dict], list[dict]]:
    """Raw input files and derived artifacts behind ``paths``.

    Parameters
    ----------
    paths : iterable of path
        Files read directly (artifacts, vehicle YAML, weights JSON ...).  Each must exist.

    Returns
    -------
    raw : list of dict
        ``{"path", "sha256", "bytes"}`` of every raw (leaf) file, deduplicated, sorted by path.
    derived : list of dict
        ``{"path", "sha256", "bytes", "rule", "package_version", "code_hash", "inputs"}`` of every derived
        file met on the way, sorted by path.

    Raises
    ------
    InputError
        Missing or unreadable files, a derived input whose current SHA-256 differs from the recorded one
        (stale chain), or one path recorded with two different SHA-256 values.
    """
    problems: list[Violation] = []
    raw: dict[str, dict] = {}
    derived: dict[str, dict] = {}

    def add_raw(entry: dict, cited_by: str) -> None:
        key = entry["path"]
        old = raw.get(key)
        if old is not None and old["sha256"] != entry["sha256"]:
            problems.append(Violation(
                file=key, rule="one raw input file, one SHA-256 across the provenance chain",
                value=f"{old['sha256'][:12]}... vs {entry['sha256'][:12]}... (cited by {cited_by})"))
            return
        raw[key] = entry

    # a file cited by several artifacts is hashed and its provenance read once per walk
    read: dict[str, tuple[str, dict | None]] = {}

    def hash_and_provenance(path: str) -> tuple[str, dict | None]:
        if path not in read:
            read[path] = (sha256_file(path), file_provenance(path))
        return read[path]

    def visit(path: str, recorded: dict | None, cited_by: str | None) -> None:
        key = norm_path(path) if recorded is None else str(recorded["path"])
        exists = Path(path).is_file()
        if recorded is None and not exists:
            problems.append(Violation(file=key, rule="input file exists"))
            return
        current_sha, prov = hash_and_provenance(str(path)) if exists else (None, None)
        if recorded is not None and exists and current_sha != recorded["sha256"]:
            problems.append(Violation(
                file=key, rule="file unchanged since the artifact citing it was made (provenance chain intact)",
                value=f"recorded {recorded['sha256'][:12]}... by {cited_by}, now {current_sha[:12]}..."))
            return
        if prov is None:
            if not exists and key.endswith(".parquet"):
                problems.append(Violation(
                    file=key, rule="derived artifact of the provenance chain exists", value=f"cited by {cited_by}"))
                return
            sha = current_sha if current_sha is not None else recorded["sha256"]
            size = Path(path).stat().st_size if exists else int(recorded.get("bytes", 0))
            add_raw({"path": key, "sha256": sha, "bytes": int(size)}, cited_by or "command line")
            return
        if key in derived:
            return
        inputs = sorted(prov.get("inputs", []), key=lambda e: str(e.get("path")))
        derived[key] = {
            "path": key,
            "sha256": current_sha,
            "bytes": int(Path(path).stat().st_size),
            "rule": str(prov.get("rule", "")),
            "package_version": prov.get("package_version"),
            "code_hash": prov.get("code_hash"),
            "inputs": [str(e["path"]) for e in inputs if "path" in e],
        }
        for entry in inputs:
            if "path" not in entry or "sha256" not in entry:
                problems.append(Violation(file=key, rule="provenance inputs carry path and sha256",
                                          column="hdv_co2.provenance", value=str(entry)[:80]))
                continue
            visit(str(resolve_path(str(entry["path"]))), entry, key)

    for p in sorted({str(p) for p in paths}):
        visit(p, None, None)
    if problems:
        raise InputError(problems, context="provenance chain")
    return [raw[k] for k in sorted(raw)], [derived[k] for k in sorted(derived)]


# ------------------------------------------------------------------------------------------------
# messages that point back to the raw input

#: Metadata key of an ingest artifact mapping its rows to the raw file rows (:mod:`pipeline.stages.ingest`).
RAW_ROWS_METADATA_KEY = b"hdv_co2.raw_rows"


def _artifact_metadata(path: str) -> dict | None:
    """``{"raw_rows": ..., "ingest": ...}`` of an ingest artifact, ``{"prov": ...}`` of another one."""
    if not path.endswith(".parquet") or not Path(path).is_file():
        return None
    import pyarrow.parquet as pq

    try:
        md = pq.read_schema(path).metadata or {}
    except Exception:  # noqa: BLE001 - not a readable Parquet file: the message stays as it is
        return None
    out: dict = {}
    for name, key in (("raw_rows", RAW_ROWS_METADATA_KEY), ("ingest", b"hdv_co2.ingest")):
        if key in md:
            try:
                out[name] = json.loads(md[key])
            except json.JSONDecodeError:
                pass
    return out


def _raw_column(column: str | None, ingest: dict | None) -> str | None:
    """The raw file's header of a canonical column (``torque [Nm] (torque_nm)``), when it differs."""
    if not column or not ingest:
        return column
    mapping = ingest.get("column_mapping") or {}
    raw = [label for label, canonical in mapping.items() if canonical == column and label != column]
    return f"{raw[0]} ({column})" if len(raw) == 1 else column


def _rows_text(rows) -> str:
    shown = ", ".join(str(r) for r in rows[:5])
    return f"row{'s' if len(rows) > 1 else ''} {shown}{' ...' if len(rows) > 5 else ''}"


def point_to_raw(violations: Iterable[Violation]) -> list[Violation]:
    """Violations naming an ingest artifact (``results/.../fuel_map_points.parquet row 17``) re-pointed at the
    raw file and data row the user edits, with the artifact kept in the note for the audit trail.

    Rows are mapped through the artifact's ``hdv_co2.raw_rows`` record (ingest sorts rows, and the loss tests
    of several files are concatenated).  Violations of other files are returned unchanged.
    """
    cache: dict[str, dict | None] = {}
    out: list[Violation] = []
    for v in violations:
        if v.file not in cache:
            cache[v.file] = _artifact_metadata(v.file)
        md = cache[v.file] or {}
        record = md.get("raw_rows")
        if not record or not record.get("files"):
            out.append(v)
            continue
        files = [str(resolve_path(str(f))) for f in record["files"]]  # the files the user edits
        rows = record.get("row") or []
        index = record.get("file") or [0] * len(rows)
        column = _raw_column(v.column, md.get("ingest"))
        note = f"checked in {v.file}" + (f" {_rows_text(v.rows)}" if v.rows else "")
        if v.note:
            note = f"{v.note}; {note}"
        if not v.rows:
            out.append(Violation(file=", ".join(files), rule=v.rule, column=column, value=v.value, note=note))
            continue
        by_file: dict[int, list[int]] = {}
        for r in v.rows:
            if 1 <= r <= len(rows):
                by_file.setdefault(int(index[r - 1]), []).append(int(rows[r - 1]))
        if not by_file:
            out.append(v)
            continue
        for fi in sorted(by_file):
            out.append(Violation(file=files[fi], rule=v.rule, column=column, rows=tuple(sorted(by_file[fi])),
                                 value=v.value, note=note))
    return out
