"""Shared test fixtures.

``vecto_ref`` points at the VECTO reference files bundled with the tests in ``tests/data/vecto/generic``
(generic VECTO vehicles and current declaration tables, EUPL-1.2; source and commit of every file in that
folder's ``MANIFEST.md``). ``VECTO_DATA`` is the parent folder, which also holds the VECTO 3.0.1 12 t job
(``vecto-3.0.1-12t``) and the current declaration mission cycles (``cycles``).
"""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from background import Background, background, started
from background import pytest_collection_finish, pytest_sessionfinish  # noqa: F401  (hooks)

REPO_ROOT = Path(__file__).resolve().parents[1]
VECTO_DATA = REPO_ROOT / "tests" / "data" / "vecto"
VECTO_REF = VECTO_DATA / "generic"


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


@pytest.fixture(scope="session")
def vecto_ref() -> Path:
    return VECTO_REF


@pytest.fixture(scope="session")
def vecto_data() -> Path:
    return VECTO_DATA


@background("example_run")
def _start_example_run(tmp_path_factory) -> Background:
    base = tmp_path_factory.mktemp("wf")
    inputs = base / "inputs"
    shutil.copytree(REPO_ROOT / "inputs", inputs)
    results = base / "results"
    cfg = [f"inputs={inputs}", f"results={results}", "fleets=[tractor-4x2-options]"]
    bg = Background([sys.executable, "-m", "snakemake", "--cores", "2", "--config", *cfg], REPO_ROOT,
                    base / "log")
    bg.example = (inputs, results, cfg)
    return bg


@pytest.fixture(scope="session")
def example_run(tmp_path_factory):
    """The bundled example, copied to a folder outside the repository, run once to completion with the
    repository's workflow (``--config inputs=<copy> results=<tmp>``, absolute paths); shared by the workflow
    and portability tests.  ``(inputs, results, cfg, proc)``; tests that change files restore them, and tests
    that must not see each other's changes work on a copy (``shutil.copytree``, modification times kept).
    Started in the background when the tests are collected (:class:`Background`)."""
    bg = started("example_run", tmp_path_factory)
    proc = bg.wait()
    if proc.returncode != 0:
        raise AssertionError(f"snakemake of the example failed:\n{proc.stdout}\n{proc.stderr}")
    inputs, results, cfg = bg.example
    return inputs, results, cfg, proc
