"""Names of quantities on the pages: every column the simulation documents has a label and unit, the unit
agrees with the column's suffix, and the Snakemake rule names given for the subcommands exist."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from pipeline.report import labels
from pipeline.sim.mission import MODAL_UNITS
from pipeline.stages.report import COMPARISON_COLUMNS

REPO = Path(__file__).resolve().parents[2]


def documented_summary_columns() -> list[str]:
    """Columns of summary.parquet as docs/simulation.md lists them (its "summary.parquet" paragraph)."""
    text = (REPO / "docs" / "simulation.md").read_text(encoding="utf-8")
    para = text[text.index("`summary.parquet`: one row per"):]
    para = para[: para.index("\n\n")]
    names = []
    for token in re.findall(r"`([a-z0-9_{},]+)`", para):
        m = re.fullmatch(r"(\w*)\{([\w,]+)\}(\w*)", token)
        names += [m.group(1) + part + m.group(3) for part in m.group(2).split(",")] if m else [token]
    return [n for n in names if "_" in n]


def test_documented_summary_columns_are_found():
    cols = documented_summary_columns()
    # the paragraph names the time shares, the auxiliary energy with the engine off and the mass-based FC
    for c in ("time_share_stop_percent", "e_aux_ice_off_kwh", "fc_kg_per_100tkm", "n_gear_shifts"):
        assert c in cols


@pytest.mark.parametrize("column", sorted(set(documented_summary_columns()) | {
    "mission", "loading", "total_mass_kg", "loading_kg", "time_s", "distance_km", "speed_kmh", "fc_g_per_h",
    "fc_g_per_km", "fc_l_per_100km", "fc_l_per_100tkm", "co2_g_per_km", "co2_g_per_tkm", "e_air_kwh", "e_roll_kwh",
    "e_grad_kwh", "e_brake_kwh", "e_gbx_axl_loss_kwh", "e_ret_loss_kwh", "e_clutch_loss_kwh", "e_aux_kwh",
    "e_fcmap_pos_kwh"} | set(COMPARISON_COLUMNS) - {"baseline", "vehicle", "role"}
    | {c for c in MODAL_UNITS if c.startswith("flag_")}))
def test_every_column_has_a_label(column):
    assert column in labels.QUANTITIES
    label, unit = labels.QUANTITIES[column]
    assert label and not labels.is_code_name(label)


@pytest.mark.parametrize("column", sorted(labels.QUANTITIES))
def test_unit_agrees_with_the_column_suffix(column):
    # the unit a column name carries (docs/architecture.md conventions) is the unit the page shows
    _, suffix_unit = labels.humanise(column)
    unit = labels.QUANTITIES[column][1]
    if suffix_unit and not column.startswith(("flag_", "n_")) and column not in ("id", "note"):
        assert unit == suffix_unit, (column, unit, suffix_unit)


def test_headings_as_named_in_the_issue():
    assert labels.heading("e_air_kwh") == "air drag [kWh]"
    assert labels.heading("time_share_acceleration_percent") == "accelerating [%]"
    assert labels.heading("co2_g_per_tkm") == "CO₂ [g/tkm]"
    # an unknown column still reads as words with its unit
    assert labels.heading("p_aux_fan_kw") == "p aux fan [kW]"
    assert labels.heading("e_new_loss_kwh") == "new loss [kWh]"


def test_check_names_and_details_read_as_sentences():
    assert labels.check_text("long-haul.full/energy_balance") == (
        "long-haul · full", "energy balance closes (engine work = sum of the energy terms)")
    assert labels.check_text("energy_balance[regional-delivery/empty]")[0] == "regional-delivery · empty"
    assert labels.check_text("weights_sum_to_one") == ("all runs", "weights sum to 1")
    text = labels.details_text({"demand_kwh": 144.6372395, "limit": 0.005, "note": None, "renormalised": True})
    assert text == "demand 144.637 kWh; limit 0.005; renormalised yes"
    assert labels.override_label("axles.0.rrc_iso") == "axle 1: rolling-resistance coefficient (ISO)"


def _rules() -> dict[str, str]:
    """Rule name -> its shell command, from rules/*.smk."""
    out = {}
    for smk in sorted((REPO / "rules").glob("*.smk")):
        text = smk.read_text(encoding="utf-8")
        for m in re.finditer(r"^rule (\w+):\n(.*?)(?=^rule |^for |\Z)", text, re.S | re.M):
            out[m.group(1)] = m.group(2)
    return out


#: Subcommands the workflow runs inside another one: the declaration is written by ``report --declaration-out``.
RUN_INSIDE = {"declare": r"python -m pipeline report --declaration-out\b"}


@pytest.mark.parametrize("subcommand,rule", sorted(labels.SNAKEMAKE_RULES.items()))
def test_snakemake_rule_names_exist_and_run_their_subcommand(subcommand, rule):
    rules = _rules()
    assert rule in rules, f"rule {rule} not in rules/*.smk"
    pattern = RUN_INSIDE.get(subcommand, rf"python -m pipeline {re.escape(subcommand)}\b")
    assert re.search(pattern, rules[rule])


def test_simulate_rule_name_from_the_artifact_path():
    assert labels.snakemake_rule("simulate-batch", "results/simulation/batch-001/tractor-4x2/summary.parquet") \
        == "simulate_batch"
    assert labels.snakemake_rule("simulate", "results/simulation/x/summary.parquet") == "simulate"
    assert labels.snakemake_rule("ingest_fuel_map", "x") == "ingest_fuel_map"
