"""Subcommand ``make-fleet``: a synthetic fleet of N vehicles for benchmarks, from the bundled example.

``python -m pipeline make-fleet --vehicles N --out DIR [--seed S] [--id ID]`` writes an inputs folder:

* the example's components and cycles (``engines/``, ``gearboxes/``, ``alternators/``, ``whr/``, ``cycles/``,
  byte for byte those of ``python -m pipeline make-example``), no ``vehicles/`` (so the workflow runs the fleet
  only);
* ``fleets/<ID>/m01.yaml`` ...: K base vehicles, the example tractor with different curb and semitrailer
  masses (a model range; offsets from the SHA-256 of the base id, within -300..+700 kg and -500..+300 kg),
  each driving long-haul, regional-delivery and urban-delivery at the loadings ``low`` (2 600 kg) and
  ``reference`` (19 300 kg) of VECTO's segment table for the 4x2 tractor of group 5 (long haul), so every
  vehicle has 3 missions x 2 loadings;
* ``fleets/<ID>.yaml``: the fleet, the base vehicles of that folder crossed with :data:`OPTIONS` (tyres,
  axle ratio, alternator, auxiliaries, driver assistance, aerodynamics: 3 x 2 x 2 x 2 x 2 x 2 = 96
  combinations), K = ceil(N / 96), and ``sample: {size: N, seed: S}`` keeping exactly N of them.

The default ``ID`` is ``synthetic-<N>``.  Nothing random is drawn: the same arguments give the same bytes.
The data are made up (``synthetic: true``), like the example's.
"""
from __future__ import annotations

import argparse
import copy
import hashlib
import math
import sys
from pathlib import Path

from .errors import InputError, Violation

#: Loadings of every mission of the synthetic vehicles: VECTO's segment table (``SegmentTable.csv``), 4x2 tractor
#: of group 5, long haul, "2600/19300" (low / reference payload). [kg]
LOADINGS_KG = {"low": 2600.0, "reference": 19300.0}
MISSIONS = (("long-haul", "long-haul"), ("regional-delivery", "regional-delivery"),
            ("urban-delivery", "urban-delivery"))
#: Rolling-resistance factor of each tyre choice of the synthetic fleet, on every axle. [-]
RRC_FACTORS = {"std": 1.0, "lrr": 0.85, "ulrr": 0.75}


def options(base: dict) -> dict:
    """The fleet's technology options for base vehicle data ``base`` (the example tractor)."""
    axles = base["axles"]
    tyres = {name: ({} if f == 1.0 else {f"axles.{i}.rrc_iso": round(a["rrc_iso"] * f, 5) for i, a in enumerate(axles)})
             for name, f in RRC_FACTORS.items()}
    aux0 = base["auxiliaries"][0]["power_w"]
    return {
        "tyres": {"description": "rolling resistance: standard, -15 %, -25 % on every axle", "choices": tyres},
        "axle": {"description": "axle ratio 2.64 (gearbox) or 2.53 (down-speeding)",
                 "choices": {"r264": {}, "r253": {"axle_ratio": 2.53}}},
        "alternator": {"description": "standard or high-efficiency alternator",
                       "choices": {"std": {}, "hi": {"alternator": "alt-hi-eff"}}},
        "aux": {"description": f"mechanical auxiliaries {aux0:g} W or 22 % less (clutched compressor, "
                               "electric steering pump)",
                "choices": {"std": {}, "eff": {"auxiliaries.0.power_w": round(aux0 * 0.78, 0)}}},
        "adas": {"description": "look-ahead coasting and eco-roll off or on", "base": "off",
                 "choices": {"off": {"driver.look_ahead_coasting.enabled": False, "driver.overspeed.mode": "off"},
                             "pred": {"driver.look_ahead_coasting.enabled": True,
                                      "driver.overspeed.mode": "eco-roll"}}},
        "aero": {"description": f"CdA {base['cda_m2']} m2 or with an aerodynamic trailer kit, -6 %",
                 "choices": {"std": {}, "kit": {"cda_m2": round(base["cda_m2"] * 0.94, 3)}}},
    }


def combinations(opts: dict) -> int:
    return math.prod(len(o["choices"]) for o in opts.values())


def _offset(key: str, lo: int, hi: int, step: int = 10) -> float:
    """A deterministic offset in [lo, hi] (multiple of ``step``) from the SHA-256 of ``key``.

    >>> _offset("m01:curb", -300, 700) == _offset("m01:curb", -300, 700)
    True
    """
    n = (hi - lo) // step + 1
    return float(lo + step * (int(hashlib.sha256(key.encode()).hexdigest()[:8], 16) % n))


def base_vehicle(template: dict, base_id: str) -> dict:
    """Base vehicle ``base_id`` of the model range: the template with its masses, loadings and missions set."""
    v = copy.deepcopy(template)
    v["name"] = f"Synthetic 4x2 tractor {base_id} (benchmark fleet)"
    v["synthetic"] = True
    v["curb_mass_kg"] = round(template["curb_mass_kg"] + _offset(f"{base_id}:curb", -300, 700), 1)
    v["body_trailer_mass_kg"] = round(template["body_trailer_mass_kg"] + _offset(f"{base_id}:trailer", -500, 300), 1)
    v["loadings"] = dict(LOADINGS_KG)
    v["missions"] = [{"name": n, "cycle": c, "mission_profile": n, "loadings": list(LOADINGS_KG)} for n, c in MISSIONS]
    return v


def build_fleet(n: int, seed: int = 0, fleet_id: str | None = None) -> dict[str, bytes]:
    """Every file of the synthetic fleet's inputs folder (relative path -> bytes)."""
    from .example_data import _Writer, build_example, vehicle_data

    fleet_id = fleet_id or f"synthetic-{n}"
    files = {rel: data for rel, data in build_example().items()
             if rel.split("/")[0] in ("engines", "gearboxes", "alternators", "whr", "cycles")}
    wr = _Writer()
    wr.files = files
    template = vehicle_data()
    opts = options(template)
    k = max(1, math.ceil(n / combinations(opts)))
    width = max(2, len(str(k)))
    for i in range(1, k + 1):
        bid = f"m{i:0{width}d}"
        wr.yaml(f"fleets/{fleet_id}/{bid}.yaml", base_vehicle(template, bid),
                "base vehicle of the synthetic benchmark fleet (schemas/vehicle.schema.yaml)")
    fleet = {"description": f"synthetic benchmark fleet: {n} of the {k * combinations(opts)} combinations of "
                            f"{k} base vehicles and {len(opts)} technology options",
             "synthetic": True, "vehicles_folder": f"fleets/{fleet_id}", "options": opts,
             "sample": {"size": n, "seed": seed}}
    wr.yaml(f"fleets/{fleet_id}.yaml", fleet, "synthetic fleet for benchmarks (python -m pipeline make-fleet)")
    wr.text("README.md", f"# Synthetic benchmark fleet {fleet_id}\n\nSYNTHETIC — not measured data. Written by "
                         f"`python -m pipeline make-fleet --vehicles {n} --seed {seed} --id {fleet_id}` "
                         "(pipeline/fleet_generator.py): the example's components and cycles, "
                         f"{k} base vehicles in `fleets/{fleet_id}/` and the fleet `fleets/{fleet_id}.yaml` "
                         f"({n} vehicles, 3 missions x 2 loadings each).\n")
    return wr.files


def main(argv: list[str]) -> int:
    from .cli import description
    from .example_data import _Writer
    from .workflow import is_id

    name, rest = argv[0], argv[1:]
    p = argparse.ArgumentParser(prog=f"python -m pipeline {name}", description=description(name))
    p.add_argument("--vehicles", required=True, type=int, metavar="N", help="number of vehicles of the fleet (required)")
    p.add_argument("--out", required=True, metavar="DIR", help="inputs folder to write (required)")
    p.add_argument("--seed", type=int, default=0, metavar="S",
                   help="seed of the fleet's sample of the combinations (default: %(default)s)")
    p.add_argument("--id", default=None, metavar="ID", help="fleet id (default: synthetic-<N>)")
    a = p.parse_args(rest)
    problems = []
    if a.vehicles < 1:
        problems.append(Violation(file="--vehicles", rule="at least 1 vehicle", value=str(a.vehicles)))
    if a.seed < 0:
        problems.append(Violation(file="--seed", rule="seed >= 0", value=str(a.seed)))
    if a.id is not None and not is_id(a.id):
        problems.append(Violation(file="--id", rule="fleet id of letters, digits and '-'", value=a.id))
    out = Path(a.out)
    if out.exists() and not out.is_dir():
        problems.append(Violation(file=str(out), rule="--out is a folder (or does not exist yet)", value="a file"))
    if problems:
        raise InputError(problems, context=name)
    wr = _Writer()
    wr.files = build_fleet(a.vehicles, a.seed, a.id)
    written = wr.write(out)
    print(f"{name}: wrote {len(written)} files of a {a.vehicles}-vehicle fleet to {out}", file=sys.stderr)
    return 0
