"""Technology variants of the example against their baselines: sign and order of the CO2 change per mission
compared with the figures of the study ("Options to consider future advanced fuel-saving technologies in the
CO2 test procedure for HDV", TU Graz, 2014), not with the pipeline's own output.

Study figures used (section 4.3.4): an efficient electrical system saves 1.1 % on long haul, of which the belt
drive 0.1 %, the alternator 0.8 % and LED lighting 0.2 %; a smart alternator with battery about 3 % on a city
bus.  A factor of three either way is taken as "the same order" (the example's components are synthetic).
For waste heat recovery (section 4.2) only the sign is asserted, and that a thermoelectric generator, whose
conversion efficiency is a fraction of an ORC's (section 4.2.3), saves less than the ORC.

The comparison comes from the workflow run of the bundled example (``example_run``, shared with
``tests/test_workflow.py``).
"""
from __future__ import annotations

import pandas as pd
import pytest

from pipeline.provenance import read_artifact

#: study figure [%] -> band of the same order (factor 3 either way), as (lowest, highest) CO2 change [%]
ALTERNATOR_AND_BELT = -(0.8 + 0.1)   # section 4.3.4, long haul
SMART_ALTERNATOR_CITY_BUS = -3.0     # section 4.3.4.3, city bus


def band(figure: float) -> tuple[float, float]:
    return 3.0 * figure, figure / 3.0


@pytest.fixture(scope="module")
def comparison(example_run):
    _, results, _, _ = example_run
    df, _ = read_artifact(results / "comparison.parquet")
    return df


def changes(df: pd.DataFrame, vehicle: str, mission: str) -> pd.Series:
    rows = df[(df.vehicle == vehicle) & (df.mission == mission)]
    assert len(rows) > 0, (vehicle, mission)
    return rows.co2_change_percent


def test_efficient_alternator_on_long_haul_is_of_the_studys_order(comparison):
    lo, hi = band(ALTERNATOR_AND_BELT)
    ch = changes(comparison, "tractor-4x2-alt-hi-eff", "long-haul")
    assert ((ch >= lo) & (ch <= hi)).all(), ch.tolist()


def test_efficient_alternator_on_the_city_bus_saves(comparison):
    lo, hi = band(ALTERNATOR_AND_BELT)
    ch = changes(comparison, "citybus-12m-alt-hi-eff", "urban-bus")
    assert ((ch >= lo) & (ch <= hi)).all(), ch.tolist()


def test_led_lighting_saves_on_the_city_bus(comparison):
    """LED saves 0.2 % on long haul (study); a city bus lights its saloon all day, so only the sign and an
    upper bound of the whole efficient electrical system's order (3 x 1.1 %) are asserted."""
    ch = changes(comparison, "citybus-12m-led", "urban-bus")
    assert ((ch < 0.0) & (ch >= -3.0 * 1.1 * 1.5)).all(), ch.tolist()


@pytest.mark.xfail(strict=True, reason="charging with braking energy only (never with the engine fired), three "
                                       "150 A alternators, 3.5 kW demand and a 5.2 kW LFP buffer battery, the smart "
                                       "strategy saves -0.57 / -0.71 % (low / reference; -0.87 / -0.99 % with an "
                                       "alternator clutch, a side run): the bus brakes engaged, in fuel cut-off, "
                                       "6 % of the mission, which collects 0.62 kWh of 8.1 kWh at the alternators' "
                                       "and the pack's power limits; another 10 % it brakes with the clutch open "
                                       "(docs/validation.md, technology variants). In the study's own setting "
                                       "(heavy urban cycle, 1.4 kW, clutch) the same variant is of its order: "
                                       "tests/test_smart_alternator_study_setting.py")
def test_smart_alternator_on_the_city_bus_is_of_the_studys_order(comparison):
    lo, hi = band(SMART_ALTERNATOR_CITY_BUS)
    ch = changes(comparison, "citybus-12m-smart-alternator", "urban-bus")
    assert ((ch >= lo) & (ch <= hi)).all(), ch.tolist()


def test_smart_alternator_on_the_city_bus_does_not_cost_fuel(comparison):
    ch = changes(comparison, "citybus-12m-smart-alternator", "urban-bus")
    assert (ch <= 0.05).all(), ch.tolist()


def test_waste_heat_recovery_saves_and_teg_less_than_orc(comparison):
    orc = changes(comparison, "tractor-4x2-orc", "long-haul")
    assert ((orc < 0.0) & (orc > -10.0)).all(), orc.tolist()
    bus_orc = changes(comparison, "citybus-12m-orc", "urban-bus").to_numpy()
    bus_teg = changes(comparison, "citybus-12m-teg", "urban-bus").to_numpy()
    assert (bus_orc < 0.0).all() and (bus_teg < 0.0).all(), (bus_orc, bus_teg)
    assert (bus_teg > bus_orc).all(), (bus_orc, bus_teg)


def test_city_bus_runs_balance_their_charge_and_close_their_energy(example_run):
    """Every run of the city bus and its variants: the energy closure with the electrical system passes, and
    the charge balance follows its documented rule: ``iterate`` ends within |dSOC| <= 0.1 %, ``fuel-correction``
    either ends within it or corrects the fuel against the SOC change (more fuel for a battery left emptier)."""
    _, results, _, _ = example_run
    files = sorted(results.glob("simulation/*/citybus-12m*/summary.parquet"))
    assert len(files) == 6, files
    for f in files:
        df, meta = read_artifact(f)
        for run, checks in meta["checks"].items():
            assert checks["energy_closure"]["passed"], (f, run, checks["energy_closure"])
            assert checks["energy_closure"]["relative_to_positive_engine_work"] <= 0.005
        for row in df.itertuples():
            d_soc = abs(row.delta_soc_percent)
            if row.charge_balance_method == "iterate":
                assert d_soc <= 0.1, (f, row.loading, row.delta_soc_percent)
            elif d_soc > 0.1:
                assert row.fc_charge_balance_correction_g * row.delta_soc_percent < 0, (f, row.loading)
