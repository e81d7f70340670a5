"""The smart alternator in the setting of the study's own estimate, against its figure.

The study ("Options to consider future advanced fuel-saving technologies in the CO2 test procedure for HDV",
TU Graz, 2014, section 4.3.4.3) post-processed a city-bus VECTO run on the heavy urban cycle with a constant
electrical demand of 1.4 kW, investigated the effect of an alternator clutch in addition, and reports about
3 % fuel saving for the smart strategy.  Here the example bus (``inputs/vehicles/citybus-12m.yaml``, its
engine, gearbox and alternators) runs VECTO's ``HeavyUrban.vdri`` (``tests/data/vecto/cycles/``) with its
consumer list replaced by a constant power such that the whole demand (with the engine-mounted systems of its
WHTC test) is 1.4 kW, once with its conventional alternators and once with the example's smart-alternator
variant (``config/config.yaml``, ``citybus-12m-smart-alternator``: the buffer battery, the strategy, the
charge-balance iteration) plus the alternator clutch.  The CO2 change must be of the study's order (a factor
of three either way, as in ``tests/test_variant_effects.py``).  The example bus itself, with its 3.55 kW
demand on the urban bus cycle, stays below that order (``docs/validation.md``, technology variants).
"""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from pipeline.sim.core import simulate_vehicle
from pipeline.sim.lab_artifacts import build_lab_artifacts, load_lab_inputs
from pipeline.stages.variants import apply_overrides

REPO = Path(__file__).resolve().parents[1]
STUDY_DEMAND_W = 1400.0      # section 4.3.4.3: "a constant electrical power of 1.4 kW was assumed"
STUDY_SAVING_PERCENT = -3.0  # section 4.3.4.3: "approx. 3 % for city buses"


@pytest.fixture(scope="module")
def study_runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("bus-study")
    inputs = root / "inputs"
    shutil.copytree(REPO / "inputs", inputs, ignore=shutil.ignore_patterns("fleets"))
    shutil.copy(REPO / "tests" / "data" / "vecto" / "cycles" / "HeavyUrban.vdri",
                inputs / "cycles" / "heavy-urban.vdri")
    bus = yaml.safe_load((inputs / "vehicles" / "citybus-12m.yaml").read_text())
    bus["missions"] = [{"name": "heavy-urban", "cycle": "heavy-urban", "mission_profile": "citybus",
                        "loadings": ["low", "reference"]}]
    el = bus["components"][0]
    el["consumers"] = []
    el["constant_power_w"] = 0.0
    (inputs / "vehicles" / "bus-probe.yaml").write_text(yaml.safe_dump(bus, sort_keys=False))
    p = build_lab_artifacts(inputs, root / "lab", "bus-probe")
    # the engine-mounted systems' demand of this mission (WHTC test), so that the whole demand is 1.4 kW
    probe = load_lab_inputs(p)
    engine_w = _demand_w(simulate_vehicle(probe)[0])
    el["constant_power_w"] = STUDY_DEMAND_W - engine_w
    variant = yaml.safe_load((REPO / "config" / "config.yaml").read_text())["variants"]
    smart = apply_overrides(bus, variant["citybus-12m-smart-alternator"]["overrides"])
    smart["components"][0].setdefault("alternator", {})["clutch"] = True
    out = {}
    for name, spec in (("base", bus), ("smart", smart)):
        path = inputs / "vehicles" / f"bus-{name}.yaml"
        path.write_text(yaml.safe_dump(spec, sort_keys=False))
        out[name] = {r.summary["loading"]: r for r in simulate_vehicle(load_lab_inputs(p, path))}
    return out


def _demand_w(result) -> float:
    """Mean electrical demand of the run's electrical system [W] (its summary: energy over time)."""
    s = result.summary
    return s["e_electrical_demand_kwh"] * 3.6e6 / s["time_s"]


def test_the_runs_are_in_the_studys_setting(study_runs):
    for name, runs in study_runs.items():
        assert set(runs) == {"low", "reference"}
        for r in runs.values():
            assert r.summary["mission"] == "heavy-urban"
            assert _demand_w(r) == pytest.approx(STUDY_DEMAND_W, rel=1e-6), (name, _demand_w(r))


def test_smart_alternator_with_clutch_is_of_the_studys_order(study_runs):
    lo, hi = 3.0 * STUDY_SAVING_PERCENT, STUDY_SAVING_PERCENT / 3.0
    for loading in ("low", "reference"):
        base = study_runs["base"][loading].summary["co2_g_per_km"]
        smart = study_runs["smart"][loading].summary["co2_g_per_km"]
        change = 100.0 * (smart / base - 1.0)
        assert lo <= change <= hi, (loading, base, smart, change)


def test_smart_runs_balance_their_charge(study_runs):
    for r in study_runs["smart"].values():
        assert abs(r.summary["delta_soc_percent"]) <= 0.1
