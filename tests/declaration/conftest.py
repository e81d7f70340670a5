"""Fixtures of the declaration tests: the VECTO 3.0.1 12 t truck run once in declaration mode."""
from __future__ import annotations

import pytest
from run_12t import simulate_12t


@pytest.fixture(scope="session")
def decl_12t(tmp_path_factory):
    """The VECTO 3.0.1 12 t declaration job imported, its lab artifacts built and every run simulated once:
    ``(inputs, {(mission, loading): MissionResult})`` (:func:`run_12t.simulate_12t`)."""
    return simulate_12t(tmp_path_factory.mktemp("decl-12t"))
