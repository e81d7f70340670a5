"""Weights tables and declared WHTC factors (subcommands ``whtc-weights`` and ``whtc-declared``).

``whtc-weights`` writes the WHTC sub-cycle weights actually used by the workflow: the documented defaults
(:data:`pipeline.models.whtc.DEFAULT_WHTC_WEIGHTS`) with the config's overrides applied, so a change of the
config reruns exactly the WHTC rules that depend on it.

``whtc-declared`` gives the mission correction factors of an engine that has no WHTC measurement in its
folder (an imported VECTO engineering job): the declared sub-cycle factors of ``engine.yaml``
(``whtc_correction_factors``) weighted per mission profile exactly as for measured factors
(seed §4.1.1: CF_mission = Σ CF_subcycle · weight), or one engineering factor for all missions.
"""
from __future__ import annotations

import argparse
import json

from ..errors import InputError, Violation
from ..provenance import provenance_record, read_artifact, resolve_path, write_artifact, write_text_atomic

SUBCYCLES = ("urban", "rural", "motorway")


def merged_weights(overrides: dict) -> dict:
    """Default WHTC weights with ``overrides`` (mission -> {urban, rural, motorway}) applied and checked."""
    from ..models.whtc import DEFAULT_WHTC_WEIGHTS

    table = {m: dict(w) for m, w in DEFAULT_WHTC_WEIGHTS.items()}
    problems = []
    for mission, w in sorted(overrides.items()):
        total = sum(float(w[s]) for s in SUBCYCLES)
        if abs(total - 1.0) > 1e-6:
            problems.append(
                Violation(file="config/config.yaml", column=f"whtc_weights.{mission}",
                          rule="urban + rural + motorway = 1", value=f"{total:.6g}")
            )
        table[mission] = {s: float(w[s]) for s in SUBCYCLES}
    if problems:
        raise InputError(problems)
    return table


def declared_mission_factors(engine: dict, weights: dict, source: str) -> pd.DataFrame:
    """Mission WHTC factors from declared engine data (no WHTC measurement available).

    Parameters
    ----------
    engine : dict
        Validated engine.yaml content.
    weights : dict
        mission -> {urban, rural, motorway} weights [-].
    source : str
        File named in error messages.
    """
    factors = engine.get("whtc_correction_factors")
    if factors is None:
        if "whtc_engineering_factor" not in engine:
            raise InputError(Violation(
                file=source, column="whtc_correction_factors",
                rule="an engine without whtc.csv/whtc_measured.csv must declare whtc_correction_factors "
                     "or whtc_engineering_factor in engine.yaml"))
        cf = float(engine["whtc_engineering_factor"])
        factors = {s: cf for s in SUBCYCLES}
    rows = []
    for mission in sorted(weights):
        w = weights[mission]
        rows.append({
            "mission": mission,
            "correction_factor": sum(float(factors[s]) * float(w[s]) for s in SUBCYCLES),
            "engine_electric_power_kw": 0.0,
            "weight_urban": float(w["urban"]), "weight_rural": float(w["rural"]),
            "weight_motorway": float(w["motorway"]),
            "cold_hot_balancing_factor": float(engine.get("cold_hot_balancing_factor", 1.0)),
        })
    import pandas as pd

    return pd.DataFrame(rows)


def main(argv: list[str]) -> int:
    name, rest = argv[0], argv[1:]
    from ..cli import description

    p = argparse.ArgumentParser(prog=f"python -m pipeline {name}", description=description(name))
    if name == "whtc-weights":
        p.add_argument("--overrides", default="{}", metavar="JSON",
                       help="JSON text: mission profile -> {urban, rural, motorway} fractions summing to 1 "
                            "(default: %(default)s, the documented defaults only)")
        p.add_argument("--out", required=True, metavar="PATH",
                       help="weights JSON to write (results/config/whtc_weights.json; required)")
        a = p.parse_args(rest)
        table = merged_weights(json.loads(a.overrides))
        write_text_atomic(json.dumps(table, sort_keys=True, indent=2) + "\n", a.out)
        return 0
    if name == "declaration-weights":
        p.add_argument("--weights", required=True, metavar="JSON",
                       help="JSON text: list of {mission, loading, weight} (weights [-]); [] = the default "
                            "weights (required)")
        p.add_argument("--out", required=True, metavar="PATH",
                       help="weights JSON to write (results/config/declaration_weights/<vehicle>.json; required)")
        a = p.parse_args(rest)
        rows = sorted(json.loads(a.weights), key=lambda r: (r["mission"], r["loading"]))
        write_text_atomic(json.dumps(rows, sort_keys=True, indent=2) + "\n", a.out)
        return 0
    p.add_argument("--full-load", required=True, metavar="PATH",
                   help="full_load.parquet written by ingest, engine.yaml with the declared factors in its "
                        "metadata (required)")
    p.add_argument("--weights", required=True, metavar="PATH",
                   help="sub-cycle weights JSON written by whtc-weights (required)")
    p.add_argument("--by-mission-out", required=True, metavar="PATH",
                   help="mission factors to write, whtc_by_mission.parquet (required)")
    a = p.parse_args(rest)
    _, meta = read_artifact(a.full_load)
    engine = meta.get("engine", {})
    source = next((str(resolve_path(i["path"])) for i in meta["provenance"]["inputs"]
                   if i["path"].endswith("engine.yaml")), a.full_load)
    with open(a.weights) as fh:
        weights = json.load(fh)
    df = declared_mission_factors(engine, weights, source)
    prov = provenance_record("declared_whtc_correction", {"full_load": a.full_load, "weights": a.weights},
                             params={"method": "declared engine.yaml factors"},
                             code_modules=["pipeline.stages.weights"])
    write_artifact(df, a.by_mission_out, prov, units={"correction_factor": "-", "engine_electric_power_kw": "kW"})
    return 0
