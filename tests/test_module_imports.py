"""The workflow's code inputs: the module-level imports of the package's modules, found without parsing
each whole module (``pipeline.workflow.top_level_imports``, used by ``rules/common.smk``)."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

from pipeline.workflow import top_level_imports

REPO = Path(__file__).resolve().parents[1]
SOURCES = sorted([*(REPO / "pipeline").rglob("*.py"), *(REPO / "schemas").rglob("*.py")])


def body_imports(source: str) -> list[str]:
    """The reference: the import statements of the body of the whole module's syntax tree."""
    return [ast.dump(n) for n in ast.parse(source).body if isinstance(n, (ast.Import, ast.ImportFrom))]


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: p.relative_to(REPO).as_posix())
def test_same_imports_as_the_whole_syntax_tree(path):
    source = path.read_text()
    assert [ast.dump(n) for n in top_level_imports(source)] == body_imports(source)


def test_continued_and_parenthesised_imports_and_lookalikes():
    source = '''"""Docstring.
import this is prose, not code
"""
import os, sys as system
from . import (kernel,
    lookup)  # two modules
from ..models.fuel_map import FuelMap, \\
    engine_fuel_rate
from pipeline.io import csvio


def f():
    from pipeline.sim import jit  # not at module level
    import numba


if True:
    import json
'''
    got = [ast.dump(n) for n in top_level_imports(source)]
    assert got == body_imports(source)
    names = [[a.name for a in n.names] for n in top_level_imports(source)]
    assert names == [["os", "sys"], ["kernel", "lookup"], ["FuelMap", "engine_fuel_rate"], ["csvio"]]


def test_a_string_line_that_looks_like_an_import_only_adds():
    """A docstring line at column 0 that reads as an import adds a module (one input too many, never one too
    few); the real imports are all there."""
    source = '"""Use it like this:\nfrom pipeline.sim import kernel\n"""\nimport os\n'
    got = [ast.dump(n) for n in top_level_imports(source)]
    assert set(body_imports(source)) <= set(got)
    assert len(got) == 2
