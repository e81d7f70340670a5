"""``python -m pipeline verify RESULTS``: re-hash every input the artifacts of a results folder record.

What an auditor runs on a delivered results folder.  Every artifact in the folder names the files it was
made from with their SHA-256 (:mod:`pipeline.provenance`): a Parquet artifact in its ``hdv_co2.provenance``
key, a derived YAML file (a technology variant) in its first-line provenance comment, a declaration JSON in
its ``raw_inputs``, ``artifacts`` and ``vehicle`` records.  The command resolves each recorded path
against the folders given (``results:...`` below ``RESULTS``, ``inputs:...`` below ``--inputs``,
``pipeline/...`` in the installed package, any other path as it is), hashes the file, and lists every file
that is missing or whose SHA-256 differs from the one recorded, with the artifacts that cite it.

It checks the files the artifacts cite, not the code: the package version and code hash an artifact
records are reported by the audit report and the declaration, and a verify run with another package
version still checks the data.

Exit code 0 when every recorded input matches, 2 with the list of mismatches otherwise (or when the
folder holds no artifact at all).
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

from .errors import InputError, Violation
from .provenance import portable_path, resolve_path, sha256_file

#: Folders of a results folder that hold no artifacts (Snakemake logs and benchmark tables).
SKIPPED_FOLDERS = ("logs", "benchmarks")

MISSING = "missing"


@dataclass
class Citation:
    """One recorded input: the path as recorded, its recorded SHA-256, and the artifact citing it."""

    recorded_path: str
    sha256: str
    cited_by: str


@dataclass
class Mismatch:
    """A recorded input that is missing or changed: one per (file, recorded SHA-256)."""

    file: str
    resolved: str
    recorded_sha256: str
    found_sha256: str
    cited_by: list[str] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {"file": self.file, "path": self.resolved, "recorded_sha256": self.recorded_sha256,
                "found_sha256": self.found_sha256, "cited_by": sorted(self.cited_by)}


def _text_provenance(path: Path) -> dict | None:
    from .report.chain import text_provenance

    return text_provenance(path)


def _parquet_provenance(path: Path) -> dict | None:
    from .report.chain import file_provenance

    return file_provenance(path)


def _declaration_citations(record: dict) -> Iterator[tuple[str, str]]:
    """(path, sha256) of every file a declaration JSON records."""
    vehicle = record.get("vehicle") or {}
    if vehicle.get("source") and vehicle.get("sha256"):
        yield str(vehicle["source"]), str(vehicle["sha256"])
    for key in ("raw_inputs", "artifacts"):
        for entry in record.get(key) or []:
            if isinstance(entry, dict) and entry.get("path") and entry.get("sha256"):
                yield str(entry["path"]), str(entry["sha256"])


def artifact_citations(path: Path) -> list[tuple[str, str]] | None:
    """(recorded path, recorded SHA-256) of every input an artifact records; ``None`` for a non-artifact."""
    if path.suffix == ".parquet":
        prov = _parquet_provenance(path)
    elif path.suffix in (".yaml", ".yml"):
        prov = _text_provenance(path)
    elif path.suffix == ".json":
        try:
            record = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError):
            return None
        if not isinstance(record, dict) or "declaration_version" not in record:
            return None
        return sorted(set(_declaration_citations(record)))
    else:
        return None
    if not isinstance(prov, dict):
        return None
    return sorted({(str(e["path"]), str(e["sha256"])) for e in prov.get("inputs", [])
                   if isinstance(e, dict) and e.get("path") and e.get("sha256")})


def artifacts_of(results: Path) -> list[Path]:
    """Candidate artifact files below ``results`` (sorted; hidden files and log/benchmark folders left out)."""
    out = []
    for p in sorted(results.rglob("*")):
        rel = p.relative_to(results).parts
        if not p.is_file() or any(part.startswith(".") for part in rel) or rel[0] in SKIPPED_FOLDERS:
            continue
        out.append(p)
    return out


def verify_results(results: str | Path, inputs: str | Path) -> tuple[int, int, list[Mismatch]]:
    """Re-hash the inputs recorded by every artifact below ``results``.

    Parameters
    ----------
    results : path
        The results folder (the ``results`` root of the recorded paths).
    inputs : path
        The inputs folder (the ``inputs`` root of the recorded paths).

    Returns
    -------
    n_artifacts : int
        Artifacts found (files with a provenance record).
    n_inputs : int
        Distinct (file, recorded SHA-256) pairs checked.
    mismatches : list of Mismatch
        Missing or changed files, sorted by recorded path.
    """
    results = Path(results)
    roots = {"inputs": str(inputs), "results": str(results)}
    citations: list[Citation] = []
    n_artifacts = 0
    for art in artifacts_of(results):
        cites = artifact_citations(art)
        if cites is None:
            continue
        n_artifacts += 1
        name = portable_path(art, roots)
        citations += [Citation(p, sha, name) for p, sha in cites]
    found: dict[str, str] = {}
    by_file: dict[tuple[str, str], Mismatch] = {}
    checked: set[tuple[str, str]] = set()
    for c in citations:
        target = resolve_path(c.recorded_path, roots)
        key = str(target)
        if key not in found:
            found[key] = sha256_file(target) if target.is_file() else MISSING
        checked.add((c.recorded_path, c.sha256))
        if found[key] == c.sha256:
            continue
        m = by_file.setdefault((c.recorded_path, c.sha256),
                               Mismatch(c.recorded_path, key, c.sha256, found[key]))
        m.cited_by.append(c.cited_by)
    return n_artifacts, len(checked), [by_file[k] for k in sorted(by_file)]


#: Artifacts named per changed or missing input (the rest are counted).
CITED_SHOWN = 10


def format_report(results: str, n_artifacts: int, n_inputs: int, mismatches: list[Mismatch]) -> str:
    """Human-readable outcome: one block per missing or changed file."""
    if not mismatches:
        return f"verify {results}: OK - {n_inputs} recorded inputs of {n_artifacts} artifacts match their SHA-256"
    lines = [f"verify {results}: {len(mismatches)} of {n_inputs} recorded inputs of {n_artifacts} artifacts "
             "do not match their recorded SHA-256"]
    for m in mismatches:
        state = "MISSING" if m.found_sha256 == MISSING else "CHANGED"
        lines.append(f"{state} {m.file} ({m.resolved})")
        lines.append(f"  recorded sha256 {m.recorded_sha256}")
        lines.append(f"  found    sha256 {m.found_sha256}")
        # the artifacts that read the file first (Parquet), then the records and reports citing it
        shown = sorted(m.cited_by, key=lambda c: (not c.endswith(".parquet"), c))
        more = f" and {len(shown) - CITED_SHOWN} more" if len(shown) > CITED_SHOWN else ""
        lines.append(f"  cited by {', '.join(shown[:CITED_SHOWN])}{more}")
    if any(m.file.startswith("inputs:") and m.found_sha256 == MISSING for m in mismatches):
        lines.append("(inputs:... paths are looked up below --inputs: is it the study's inputs folder?)")
    return "\n".join(lines)


def build_parser(prog: str = "python -m pipeline verify") -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=prog,
        description=(
            "Re-hash every input recorded by the artifacts of a results folder (raw input files and upstream "
            "artifacts) and list each one that is missing or whose SHA-256 no longer matches. Recorded paths "
            "are relative to the study's roots: results:<path> is looked up below RESULTS, inputs:<path> "
            "below --inputs, pipeline/<path> in the installed package."),
        epilog=(
            "Exit status: 0 when every recorded input matches; 2 when any is missing or changed (each listed "
            "with the recorded and the found SHA-256 and the artifacts citing it), or when RESULTS holds no "
            "artifact. Example: python -m pipeline verify delivered/results --inputs delivered/inputs"),
    )
    p.add_argument("results", metavar="RESULTS", help="results folder to check (the workflow's `results`)")
    p.add_argument("--inputs", metavar="DIR", default="inputs",
                   help="the study's inputs folder, root of the inputs:... paths (default: ./inputs, the "
                        "config file's default)")
    p.add_argument("--json", action="store_true",
                   help="print the outcome as JSON (artifacts, inputs checked, mismatches) instead of text")
    return p


def main(argv: list[str]) -> int:
    name, rest = argv[0], argv[1:]
    a = build_parser(f"python -m pipeline {name}").parse_args(rest)
    results = Path(a.results)
    if not results.is_dir():
        raise InputError(Violation(file=str(results), rule="RESULTS is an existing results folder"))
    n_artifacts, n_inputs, mismatches = verify_results(results, a.inputs)
    if n_artifacts == 0:
        raise InputError(Violation(file=str(results), rule="the results folder holds artifacts with provenance "
                                                           "records (Parquet, variant YAML, declaration JSON)"))
    if a.json:
        print(json.dumps({"results": str(results), "inputs": str(a.inputs), "artifacts": n_artifacts,
                          "inputs_checked": n_inputs, "mismatches": [m.as_dict() for m in mismatches]},
                         indent=1, sort_keys=True))
    else:
        print(format_report(str(results), n_artifacts, n_inputs, mismatches))
    return 2 if mismatches else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main(["verify", *sys.argv[1:]]))
