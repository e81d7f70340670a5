"""Fixtures of the simulation tests: the bundled example vehicle (lab artifacts built with the package's own
subcommands into a temporary folder) and the synthetic powertrain of :mod:`pipeline.sim.synthetic`."""
from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.sim.lab_artifacts import build_lab_artifacts

REPO = Path(__file__).resolve().parents[2]
EXAMPLE_VEHICLE = REPO / "inputs" / "vehicles" / "tractor-4x2.yaml"


@pytest.fixture(scope="session")
def example_paths(tmp_path_factory):
    if not EXAMPLE_VEHICLE.is_file():
        pytest.skip("bundled example data (inputs/vehicles/tractor-4x2.yaml) not present")
    return build_lab_artifacts(REPO / "inputs", tmp_path_factory.mktemp("example-artifacts"))


@pytest.fixture(scope="session")
def example_inputs(example_paths):
    from pipeline.sim.lab_artifacts import load_lab_inputs

    return load_lab_inputs(example_paths)


@pytest.fixture(scope="session")
def example_results(example_inputs):
    from pipeline.sim.core import simulate_vehicle

    return simulate_vehicle(example_inputs)
