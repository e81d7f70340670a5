"""Results that move: the same study in two folders gives byte-identical artifacts, a copied project has
nothing to do, and ``python -m pipeline verify`` checks a delivered results folder.

Two real workflow runs of the bundled example, shared by every test of this module:

* ``project-a``: a copy of the project (Snakefile, rules, package, inputs ...) in a temporary folder (copied
  and started when the tests are collected, :mod:`background`), run there with the config file's defaults (``inputs``/``results`` relative to the project) except the worker:
  every job starts its own Python (``worker=false``);
* ``b``: the repository's workflow run on a copy of the inputs in another folder, into a results folder
  elsewhere, both given as absolute paths, its jobs run by the fork server (:mod:`pipeline.worker`; the
  session's shared ``example_run``, copied with its modification times to folders of this module, since some
  tests here change files).

Everything about the two runs differs except the study itself (folders, relative vs absolute roots, the
package copy the jobs import, a process per job or a fork server's children), so equal bytes can only come
from recording paths relative to the roots and from jobs that do not depend on how they were started.
"""
from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from background import Background, background, started

REPO = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.workflow

#: What a project folder holds to run the workflow (the rest of the repository is tests and docs).
PROJECT_ENTRIES = ("Snakefile", "rules", "pipeline", "schemas", "config", "envs", "inputs", "pyproject.toml")
#: Result files that are not artifacts: Snakemake's logs, benchmark tables, timestamps and the run lock.
NOT_ARTIFACTS = ("logs", "benchmarks")


def run(args, cwd, check=True):
    proc = subprocess.run([sys.executable, "-m", *args], cwd=cwd, capture_output=True, text=True)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(args)} failed:\n{proc.stdout}\n{proc.stderr}")
    return proc


def artifacts(results: Path) -> dict[str, bytes]:
    """Every artifact below a results folder (relative name -> bytes)."""
    out = {}
    for p in sorted(results.rglob("*")):
        rel = p.relative_to(results)
        if p.is_file() and rel.parts[0] not in NOT_ARTIFACTS and not p.name.startswith(".") \
                and p.suffix != ".snakemake_timestamp":
            out[rel.as_posix()] = p.read_bytes()
    return out


def copy_project(dst: Path) -> Path:
    dst.mkdir(parents=True)
    for name in PROJECT_ENTRIES:
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, dst / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(src, dst / name)
    return dst


@background("studies")
def _start_project_a(tmp_path_factory):
    """``project-a``, copied and started when the tests are collected (:mod:`background`)."""
    base = tmp_path_factory.mktemp("portable")
    project = copy_project(base / "project-a")
    # the example fleet too, as the shared example run does (its dataset and report must move as well)
    bg = Background([sys.executable, "-m", "snakemake", "--cores", "2", "--config", "fleets=[tractor-4x2-options]",
                     "worker=false"], project, base / "log")
    bg.base, bg.project = base, project
    return bg


@pytest.fixture(scope="module")
def studies(tmp_path_factory, example_run):
    bg = started("studies", tmp_path_factory)
    proc = bg.wait()
    if proc.returncode != 0:
        raise AssertionError(f"snakemake of project-a failed:\n{proc.stdout}\n{proc.stderr}")
    base, project = bg.base, bg.project
    b_inputs, b_results = base / "lab-b" / "raw", base / "elsewhere" / "out-b"
    shutil.copytree(example_run[0], b_inputs)
    shutil.copytree(example_run[1], b_results, symlinks=True)
    return {"base": base, "b_origin": example_run[1].parent, "project": project, "a_results": project / "results",
            "b_inputs": b_inputs, "b_results": b_results}


def test_two_folders_give_byte_identical_artifacts(studies):
    a, b = artifacts(studies["a_results"]), artifacts(studies["b_results"])
    kinds = {Path(k).suffix for k in a}
    assert {".parquet", ".json", ".yaml", ".html", ".svg"} <= kinds, kinds
    assert sorted(a) == sorted(b)
    differing = sorted(k for k in a if a[k] != b[k])
    assert differing == [], differing
    # no artifact names a folder of either run (Parquet footers and JSON/HTML are plain text)
    leaked = sorted(k for k, data in b.items()
                    if str(studies["base"]).encode() in data or str(studies["b_origin"]).encode() in data)
    assert leaked == [], leaked


def test_recorded_paths_are_relative_to_the_roots(studies):
    from pipeline.provenance import read_provenance

    prov = read_provenance(studies["b_results"] / "engines" / "e325" / "fuel_map_points.parquet")
    assert [e["path"] for e in prov["inputs"]] == ["inputs:engines/e325/fuel_map.csv"]
    prov = read_provenance(studies["b_results"] / "engines" / "e325" / "fuel_map.parquet")
    assert {e["path"] for e in prov["inputs"]} == {"results:engines/e325/fuel_map_points.parquet",
                                                  "results:engines/e325/full_load.parquet"}
    declaration = json.loads((studies["b_results"] / "declarations" / "tractor-4x2.json").read_text())
    assert declaration["vehicle"]["source"] == "inputs:vehicles/tractor-4x2.yaml"
    # raw files: the lab data below inputs, and the configured weights the workflow writes to results/config
    assert {f["path"].split("/")[0] for f in declaration["raw_inputs"]} == {
        "inputs:alternators", "inputs:cycles", "inputs:engines", "inputs:gearboxes", "inputs:vehicles",
        "results:config"}


def test_copied_project_with_its_results_has_nothing_to_do(studies):
    moved = studies["base"] / "moved" / "deeper" / "project-a"
    shutil.copytree(studies["project"], moved, symlinks=True)  # copy2: modification times kept
    proc = run(["snakemake", "-n", "--cores", "2", "--config", "fleets=[tractor-4x2-options]"], cwd=moved)
    out = proc.stdout + proc.stderr
    assert "Nothing to be done" in out, out


def test_verify_passes_on_fresh_results(studies):
    proc = run(["pipeline", "verify", "results"], cwd=studies["project"])  # default --inputs ./inputs
    assert "OK" in proc.stdout and "do not match" not in proc.stdout
    proc = run(["pipeline", "verify", str(studies["b_results"]), "--inputs", str(studies["b_inputs"])], cwd=REPO)
    assert "OK" in proc.stdout
    # the delivered folder checks against any copy of the same inputs
    run(["pipeline", "verify", str(studies["a_results"]), "--inputs", str(studies["b_inputs"])], cwd=REPO)


def test_verify_names_a_raw_input_changed_by_one_byte(studies):
    raw = studies["b_inputs"] / "engines" / "e325" / "fuel_map.csv"
    original = raw.read_bytes()
    pos = max(original.rfind(d) for d in b"0123456789")  # last digit of the last data row
    data = bytearray(original)
    data[pos] = ord("1") if data[pos] != ord("1") else ord("2")
    data = bytes(data)
    assert len(data) == len(original) and sum(x != y for x, y in zip(data, original)) == 1
    try:
        raw.write_bytes(data)
        proc = run(["pipeline", "verify", str(studies["b_results"]), "--inputs", str(studies["b_inputs"])],
                   cwd=REPO, check=False)
        as_json = run(["pipeline", "verify", str(studies["b_results"]), "--inputs", str(studies["b_inputs"]),
                       "--json"], cwd=REPO, check=False)
    finally:
        raw.write_bytes(original)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    out = proc.stdout
    assert f"CHANGED inputs:engines/e325/fuel_map.csv ({raw})" in out, out
    assert f"recorded sha256 {hashlib.sha256(original).hexdigest()}" in out
    assert f"found    sha256 {hashlib.sha256(data).hexdigest()}" in out
    cited_by = next(line for line in out.splitlines() if line.strip().startswith("cited by"))
    assert "results:declarations/" in cited_by, out  # a raw input of the declarations
    # the text lists the first five citing artifacts; the JSON report lists them all
    cited_all = json.loads(as_json.stdout)["mismatches"][0]["cited_by"]
    assert "results:declarations/tractor-4x2.json" in cited_all, cited_all
    assert "results:engines/e325/fuel_map_points.parquet" in cited_all, cited_all  # the ingest artifact
    assert out.count("CHANGED ") == 1 and "MISSING" not in out, out


def test_verify_names_a_deleted_artifact(studies):
    target = studies["b_results"] / "engines" / "e325" / "fuel_map_points.parquet"
    recorded = hashlib.sha256(target.read_bytes()).hexdigest()
    target.unlink()
    proc = run(["pipeline", "verify", str(studies["b_results"]), "--inputs", str(studies["b_inputs"]), "--json"],
               cwd=REPO, check=False)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    report = json.loads(proc.stdout)
    missing = {m["file"]: m for m in report["mismatches"]}
    assert sorted(missing) == ["results:engines/e325/fuel_map_points.parquet"], missing
    entry = missing["results:engines/e325/fuel_map_points.parquet"]
    assert entry["recorded_sha256"] == recorded and entry["found_sha256"] == "missing"
    assert "results:engines/e325/fuel_map.parquet" in entry["cited_by"]
