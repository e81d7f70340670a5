"""The VECTO 3.0.1 12 t delivery truck in declaration mode against every run of VECTO 3.0.1's ``.v3.vsum``.

The declaration job (``tests/data/vecto/vecto-3.0.1-12t``) is imported with ``import-vecto`` (a declaration-mode
vehicle, tables ``vecto-3.0.1``), its lab artifacts are built with the package's subcommands and every run the
method fixes is simulated on VECTO 3.0.1's cycles. Reference values are read from the ``.v3.vsum`` (csv module),
never from this code. Tolerances are named; each remaining difference and its measured cause is in
``docs/validation.md`` ("Declaration mode: the VECTO 3.0.1 12 t truck").
"""
from __future__ import annotations

import numpy as np
import pytest
from decl_refs import JOB_12T, vsum_runs

CYCLE_MISSION = {"LongHaul.vdri": "long-haul", "RegionalDelivery.vdri": "regional-delivery",
                 "UrbanDelivery.vdri": "urban-delivery"}
AUX = {"Eaux_FAN [kWh]": "fan", "Eaux_STP [kWh]": "steering-pump", "Eaux_AC [kWh]": "hvac",
       "Eaux_ES [kWh]": "electric-system", "Eaux_PS [kWh]": "pneumatic-system"}
VSUM_KG = 0.005                 # masses printed with 4 decimals [kg]
TOL_AUX_POWER = 1e-3            # mean auxiliary power E/t per auxiliary, relative
TOL_TIME = 0.01                 # cycle time, relative (measured -0.28 ... +0.74 %, docs/validation.md)
TOL_FC_MAP = 0.01               # FC-Map, relative, long haul and regional delivery (-0.86 ... +0.57 %)
TOL_FC_MAP_URBAN = 0.02         # FC-Map, urban delivery: measured +1.48 ... +1.65 % (causes measured in
#                                 test_decl_vecto_301_urban_fc.py: gear choice, traction interruptions, ...)
TOL_EROLL = 0.02                # rolling-resistance energy, relative
TOL_EAIR = 0.03                 # air-drag energy, relative (measured -2.1 to -2.5 %)
#: VECTO 3.0.1 applied one WHTC factor to every mission: FC-WHTCc / FC-Map of each run.
VECTO_301_WHTC_RATIO = 0.9908


def _loading(run):
    return float(run["Loading [kg]"])


def summaries(decl_12t) -> dict:
    """Summary row of every simulated run with its energy per auxiliary [kWh]."""
    inputs, results = decl_12t
    assert inputs.declaration.version == "vecto-3.0.1" and inputs.declaration.group.group == "2"
    out = {}
    for key, r in results.items():
        s = dict(r.summary)
        dt = r.steps[:, 1]
        s["aux_kwh"] = {k: float(np.sum(v * dt)) / 3.6e6 for k, v in r.aux_powers_w.items()}
        out[key] = s
    return out


@pytest.fixture(scope="module")
def runs(decl_12t):
    return summaries(decl_12t)


def compare(runs) -> list[dict]:
    """One row per VECTO run: ours and VECTO's for every compared quantity."""
    rows = []
    for v in vsum_runs(JOB_12T / "12t Delivery Truck.v3.vsum"):
        mission = CYCLE_MISSION[v["Cycle [-]"]]
        ours = [s for (m, _), s in runs.items() if m == mission and abs(s["loading_kg"] - _loading(v)) <= VSUM_KG]
        assert len(ours) == 1, (mission, v["Loading [kg]"])
        s = ours[0]
        row = {"job": v["Job [-]"], "mission": mission, "loading": s["loading"], "status": v["Status"],
               "mass": (s["total_mass_kg"] - s["loading_kg"], float(v["Mass [kg]"])),
               "payload": (s["loading_kg"], _loading(v)),
               "time": (s["time_s"], float(v["time [s]"])),
               "fc_map": (s["fc_map_g_per_km"], float(v["FC-Map [g/km]"])),
               "fc_final": (s["fc_g_per_km"], float(v["FC-Final [g/km]"])),
               "co2": (s["co2_g_per_km"], float(v["CO2 [g/km]"])),
               "e_air": (s["e_air_kwh"], float(v["Eair [kWh]"])),
               "e_roll": (s["e_roll_kwh"], float(v["Eroll [kWh]"])),
               "e_brake": (s["e_brake_kwh"], float(v["Ebrake [kWh]"])),
               "e_transm": (s["e_gbx_axl_loss_kwh"], float(v["Etransm [kWh]"]))}
        for col, name in AUX.items():
            row[col] = (s["aux_kwh"][name], float(v[col]))
        rows.append(row)
    return rows


def test_masses_equal_vecto(runs):
    for r in compare(runs):
        assert r["mass"][0] == pytest.approx(r["mass"][1], abs=VSUM_KG), r["job"]
        assert r["payload"][0] == pytest.approx(r["payload"][1], abs=VSUM_KG), r["job"]


def test_auxiliary_energy_per_run_equals_vecto(runs):
    for r in compare(runs):
        if r["status"] != "Success":
            continue   # the aborted 3.1 km run: no complete time base
        t_ours, t_vecto = r["time"]
        for col in AUX:
            ours, theirs = r[col]
            assert ours / t_ours == pytest.approx(theirs / t_vecto, rel=TOL_AUX_POWER), (r["job"], col)


def test_time_fuel_and_energies_against_vecto(runs):
    for r in compare(runs):
        if r["status"] != "Success":
            continue
        rel = {k: r[k][0] / r[k][1] - 1.0 for k in ("time", "fc_map", "e_air", "e_roll")}
        assert abs(rel["time"]) < TOL_TIME, r
        tol = TOL_FC_MAP_URBAN if r["mission"] == "urban-delivery" else TOL_FC_MAP
        assert abs(rel["fc_map"]) < tol, (r["job"], rel["fc_map"])
        assert abs(rel["e_air"]) < TOL_EAIR, (r["job"], rel["e_air"])
        assert abs(rel["e_roll"]) < TOL_EROLL, (r["job"], rel["e_roll"])
        # VECTO 3.0.1 corrected every mission with one factor; ours uses each mission's WHTC weighting
        assert r["fc_final"][1] / r["fc_map"][1] == pytest.approx(VECTO_301_WHTC_RATIO, abs=1e-4)


def markdown_table(runs) -> str:
    """The comparison table of docs/validation.md (``python tests/declaration/test_decl_vecto_301_12t.py``):
    one row per VECTO run, each cell ``ours / VECTO (difference)``."""
    cols = [("mass", "mass [kg]", 0), ("payload", "payload [kg]", 2), ("time", "time [s]", 1),
            ("fc_map", "FC-Map [g/km]", 2), ("fc_final", "FC-Final [g/km]", 2), ("co2", "CO₂ [g/km]", 1),
            *[(c, c.split(" ")[0] + " [kWh]", 4) for c in AUX], ("e_air", "Eair [kWh]", 2),
            ("e_roll", "Eroll [kWh]", 2), ("e_brake", "Ebrake [kWh]", 3), ("e_transm", "Etransm [kWh]", 2)]
    head = "| run | " + " | ".join(label for _, label, _ in cols) + " | aux. power E/t, largest difference |"
    lines = [head, "|" + "---|" * (len(cols) + 2)]
    for r in compare(runs):
        cells = []
        for key, _, d in cols:
            o, t = r[key]
            diff = f"{100 * (o / t - 1):+.2f} %" if t else "±0"
            cells.append(f"{o:.{d}f} / {t:.{d}f} ({diff})")
        worst = max((abs((r[c][0] / r["time"][0]) / (r[c][1] / r["time"][1]) - 1) for c in AUX))
        name = f"{r['job']} {r['mission']} {r['loading']}" + ("" if r["status"] == "Success" else f" ({r['status']})")
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {100 * worst:.3f} % |")
    return "\n".join(lines)


if __name__ == "__main__":
    import sys
    import tempfile
    from pathlib import Path

    from run_12t import simulate_12t

    sys.stdout.write(markdown_table(summaries(simulate_12t(Path(tempfile.mkdtemp())))) + "\n")
