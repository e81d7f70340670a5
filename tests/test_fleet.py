"""Declared fleets (pipeline.fleet), their effects and best combinations (pipeline.stages.fleet_results) and the
synthetic fleet generator (make-fleet): unit tests, no workflow run."""
from __future__ import annotations

import copy
import hashlib
import itertools
import shutil
from pathlib import Path

import pandas as pd
import pytest
import yaml

from pipeline.errors import InputError
from pipeline.fleet import batch_names, batches, load_fleet, member_data, member_vehicle
from pipeline.io.yamlio import load_yaml_data
from pipeline.stages.fleet_results import best_combinations, choice_column, option_effects

REPO = Path(__file__).resolve().parents[1]
INPUTS = REPO / "inputs"
EXAMPLE_FLEET = INPUTS / "fleets" / "tractor-4x2-options.yaml"


def _study(tmp_path: Path, fleet: dict, name: str = "f") -> tuple[Path, Path]:
    inputs = tmp_path / "inputs"
    (inputs / "vehicles").mkdir(parents=True)
    shutil.copy(INPUTS / "vehicles" / "tractor-4x2.yaml", inputs / "vehicles")
    (inputs / "fleets").mkdir()
    path = inputs / "fleets" / f"{name}.yaml"
    path.write_text(yaml.safe_dump(fleet, sort_keys=False))
    return inputs, path


def test_example_fleet_is_the_cartesian_product_of_its_options():
    raw = load_yaml_data(EXAMPLE_FLEET)
    fleet = load_fleet(EXAMPLE_FLEET, INPUTS)
    choices = [list(o["choices"]) for o in raw["options"].values()]
    assert len(fleet.members) == 2 * 2 * 2 * 2
    expected = {"-".join(["tractor-4x2", *combo]) for combo in itertools.product(*choices)}
    assert {m.id for m in fleet.members} == expected
    base = load_yaml_data(INPUTS / "vehicles" / "tractor-4x2.yaml")
    # the member of the options' base choices: the base vehicle with only the ADAS base choice's overrides
    ref = member_data(fleet, fleet.member("tractor-4x2-standard-std-ratio-alt-std-none"))
    want = copy.deepcopy(base)
    want["driver"]["look_ahead_coasting"]["enabled"] = False
    want["driver"]["overspeed"]["mode"] = "off"
    assert ref == want
    # every choice at once: each override lands where its dotted key points, nothing else changes
    best = member_data(fleet, fleet.member("tractor-4x2-low-rrc-downspeed-alt-hi-eff-predictive"))
    want = copy.deepcopy(base)
    for i, rrc in enumerate([0.0047, 0.0055, 0.0047, 0.0047, 0.0047]):
        want["axles"][i]["rrc_iso"] = rrc
    want["axle_ratio"] = 2.53
    want["alternator"] = "alt-hi-eff"
    want["driver"]["look_ahead_coasting"]["enabled"] = True
    want["driver"]["overspeed"]["mode"] = "eco-roll"
    assert best == want
    assert fleet.option_base == {"tyres": "standard", "axle": "std-ratio", "alternator": "alt-std", "adas": "none"}
    # a member is a valid vehicle, defaults filled in
    v = member_vehicle(fleet, fleet.members[0])
    assert v["simulation"]["time_step_s"] == 0.5


def test_fleet_file_problems_are_listed_at_once(tmp_path):
    inputs, path = _study(tmp_path, {
        "base": ["tractor-4x2", "no-such-truck"],
        "options": {
            "tyres": {"base": "missing", "choices": {"a": {"axles.0.rrc_iso": 0.005}, "b": {}}},
            "more-tyres": {"choices": {"x": {"axles.0": {"rrc_iso": 0.004}}}},
        },
    })
    with pytest.raises(InputError) as err:
        load_fleet(path, inputs)
    text = err.value.format()
    assert str(path) in text
    assert "no-such-truck.yaml does not exist" in text
    assert "options.tyres.base" in text and "missing" in text
    assert "no two options override the same vehicle key" in text and "axles.0.rrc_iso" in text
    # schema violations: unknown key and a bad choice id, with the key path
    path.write_text(yaml.safe_dump({"base": "tractor-4x2", "colour": "red",
                                    "options": {"o": {"choices": {"bad id": {}}}}}))
    with pytest.raises(InputError) as err:
        load_fleet(path, inputs)
    text = err.value.format()
    assert "colour" in text and "bad id" in text


def test_member_breaking_the_vehicle_schema_names_fleet_vehicle_and_key(tmp_path):
    inputs, path = _study(tmp_path, {"base": "tractor-4x2",
                                     "options": {"tyres": {"choices": {"ok": {}, "neg": {"axles.1.rrc_iso": -0.01}}}}})
    fleet = load_fleet(path, inputs)
    member_vehicle(fleet, fleet.member("tractor-4x2-ok"))
    with pytest.raises(InputError) as err:
        member_vehicle(fleet, fleet.member("tractor-4x2-neg"))
    text = err.value.format()
    assert str(path) in text and "tractor-4x2-neg" in text and "tyres=neg" in text and "axles[1].rrc_iso" in text


def test_sample_keeps_the_smallest_hashes(tmp_path):
    opts = {"a": {"choices": {f"a{i}": {} for i in range(4)}}, "b": {"choices": {f"b{i}": {} for i in range(3)}}}
    inputs, path = _study(tmp_path, {"base": "tractor-4x2", "options": opts, "sample": {"size": 5, "seed": 7}})
    fleet = load_fleet(path, inputs)
    ids = [f"tractor-4x2-a{i}-b{j}" for i in range(4) for j in range(3)]
    want = sorted(ids, key=lambda i: hashlib.sha256(f"7:{i}".encode()).hexdigest())[:5]
    assert sorted(m.id for m in fleet.members) == sorted(want)
    assert [m.id for m in fleet.members] == [i for i in ids if i in want]  # expansion order kept
    path.write_text(yaml.safe_dump({"base": "tractor-4x2", "options": opts, "sample": {"size": 13}}))
    with pytest.raises(InputError, match="sample size at most the 12 vehicles"):
        load_fleet(path, inputs)


def test_a_fleet_too_large_to_expand_is_refused(tmp_path):
    from pipeline.fleet import MAX_FLEET_VEHICLES

    opts = {f"o{i}": {"choices": {f"c{j}": {} for j in range(10)}} for i in range(7)}  # 10^7 combinations
    inputs, path = _study(tmp_path, {"base": "tractor-4x2", "options": opts, "sample": {"size": 10}})
    with pytest.raises(InputError, match=f"at most {MAX_FLEET_VEHICLES} vehicles"):
        load_fleet(path, inputs)


def test_vehicles_folder_members(tmp_path):
    inputs, path = _study(tmp_path, {"vehicles_folder": "fleets/range",
                                     "options": {"aero": {"choices": {"std": {}, "kit": {"cda_m2": 5.0}}}}})
    folder = inputs / "fleets" / "range"
    folder.mkdir()
    for name in ("r1", "r2"):
        shutil.copy(INPUTS / "vehicles" / "tractor-4x2.yaml", folder / f"{name}.yaml")
    fleet = load_fleet(path, inputs)
    assert [m.id for m in fleet.members] == ["r1-std", "r1-kit", "r2-std", "r2-kit"]
    assert member_data(fleet, fleet.member("r2-kit"))["cda_m2"] == 5.0


def test_batches_cover_every_vehicle_once():
    ids = [f"v{i}" for i in range(53)]
    groups = batches(ids, 25)
    assert [len(g) for g in groups] == [25, 25, 3]
    assert sum(groups, []) == ids
    assert batch_names("fleet-x", 3) == ["fleet-x-001", "fleet-x-002", "fleet-x-003"]


# ------------------------------------------------------------------------------------------------
# effects and best combinations


def _factorial(factors: dict[str, dict[str, float]], bases=("x",)) -> pd.DataFrame:
    """Vehicles of a full factorial whose CO2 is 1000 g/km times one factor per chosen option."""
    rows = []
    for b in bases:
        for combo in itertools.product(*[list(c.items()) for c in factors.values()]):
            co2 = 1000.0 * (1.0 if b == "x" else 1.2)
            for _, f in combo:
                co2 *= f
            rows.append({"vehicle": "-".join([b, *(c for c, _ in combo)]), "base": b,
                         **{choice_column(o): c for o, (c, _) in zip(factors, combo)},
                         "co2_g_per_km": co2, "co2_g_per_tkm": co2 / 19.3})
    return pd.DataFrame(rows)


def test_option_effects_of_a_multiplicative_factorial_are_its_factors():
    factors = {"tyres": {"std": 1.0, "lrr": 0.95, "ulrr": 0.92}, "axle-ratio": {"std": 1.0, "long": 0.99}}
    v = _factorial(factors, bases=("x", "y"))
    e = option_effects(v, {o: list(c) for o, c in factors.items()}, {"tyres": "std", "axle-ratio": "std"})
    got = {(r.option, r.choice): r for r in e.itertuples()}
    for (o, c), want in [(("tyres", "lrr"), -5.0), (("tyres", "ulrr"), -8.0), (("axle-ratio", "long"), -1.0)]:
        r = got[(o, c)]
        assert r.method == "paired" and r.pairs == 2 * (2 if o == "tyres" else 3)
        assert r.mean_change_percent == pytest.approx(want) and r.min_change_percent == pytest.approx(want)
        assert r.max_change_percent == pytest.approx(want)


def test_option_effect_without_twins_compares_means():
    v = pd.DataFrame({"vehicle": ["a", "b", "c"], "base": ["x"] * 3, "choice_t": ["s", "l", "l"],
                      "choice_u": ["0", "1", "2"], "co2_g_per_km": [1000.0, 900.0, 950.0]})
    e = option_effects(v, {"t": ["s", "l"], "u": ["0", "1", "2"]}, {"t": "s", "u": "0"})
    t = e[e["option"] == "t"].iloc[0]
    assert t["method"] == "means" and t["pairs"] == 0
    assert t["mean_change_percent"] == pytest.approx(100 * ((900 + 950) / 2 - 1000) / 1000)


def test_best_combinations_are_the_lowest():
    v = _factorial({"a": {"0": 1.0, "1": 0.9}, "b": {"0": 1.0, "1": 0.8}})
    best = best_combinations(v, 2)
    assert best["vehicle"].tolist() == ["x-1-1", "x-0-1"]


# ------------------------------------------------------------------------------------------------
# make-fleet


def test_make_fleet_is_deterministic_and_exact(tmp_path):
    from pipeline.fleet_generator import build_fleet, main

    files = build_fleet(100, seed=3)
    assert main(["make-fleet", "--vehicles", "100", "--seed", "3", "--out", str(tmp_path / "in")]) == 0
    written = {p.relative_to(tmp_path / "in").as_posix(): p.read_bytes()
               for p in (tmp_path / "in").rglob("*") if p.is_file()}
    assert written == files
    # the components and cycles are the bundled example's (make-example), no vehicle files of its own
    for rel, data in files.items():
        if rel.split("/")[0] in ("engines", "gearboxes", "alternators", "whr", "cycles"):
            assert (INPUTS / rel).read_bytes() == data, rel
    assert not any(rel.startswith("vehicles/") for rel in files)
    fleet = load_fleet(tmp_path / "in" / "fleets" / "synthetic-100.yaml", tmp_path / "in")
    assert len(fleet.members) == 100
    assert len({m.id for m in fleet.members}) == 100
    for m in fleet.members[:20]:
        v = member_vehicle(fleet, m)
        runs = [(x["name"], ld) for x in v["missions"] for ld in x["loadings"]]
        assert len(runs) == 6 and len({r[0] for r in runs}) == 3
        mass = v["curb_mass_kg"] + v["body_trailer_mass_kg"]
        assert all(mass + p <= v["max_total_mass_kg"] for p in v["loadings"].values())
