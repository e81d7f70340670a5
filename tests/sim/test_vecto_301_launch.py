"""Launches, cycle time and fuel of the VECTO 3.0.1 12 t delivery truck against VECTO's own modal results.

The VECTO 3.0.1 declaration job (``tests/data/vecto/vecto-3.0.1-12t``, MANIFEST.md) is made an engineering
job in a temporary folder: declaration flag off, generic axle shares 0.4/0.6, the vehicle mass and loading of
the ``.v3.vsum`` reference-load runs (mass 7750 kg = curb 5850 kg + 1900 kg, loading 2983.89 kg), its
declaration auxiliaries as one constant load of 3.9304 kW (the constant ``Paux`` of its ``.vmod``), VECTO 3.0.1's
UrbanDelivery and RegionalDelivery cycles. It is converted with ``import-vecto``, its lab artifacts are built
with the package's subcommands, and both missions are simulated. Reference values are read from VECTO's
``.vmod``/``.v3.vsum`` files, never from this code. The full declaration-mode comparison is separate.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[2]
V301 = REPO / "tests" / "data" / "vecto" / "vecto-3.0.1-12t"
JOB = V301 / "Documentation" / "ReleaseNotes" / "Vecto_3.0.1.312" / "src" / "12t Delivery Truck"
CYCLES = V301 / "VectoCore" / "Resources" / "Declaration" / "MissionCycles"
RUNS = {  # mission: (.vmod file, .v3.vsum job id of the reference-load run)
    "UrbanDelivery": ("12t Delivery Truck_UrbanDeliveryReferenceLoad.vmod", "0-4"),
    "RegionalDelivery": ("12t Delivery Truck_RegionalDeliveryReferenceLoad.vmod", "0-2"),
}
LAUNCH_TO_KMH = 30.0

# named tolerances (measured differences to VECTO 3.0.1 and their reasons in docs/validation.md)
TOL_LAUNCH_MEDIAN = 0.03   # median 0-30 km/h launch time, relative (measured +1.5 % / -0.2 %)
TOL_CYCLE_TIME = 0.01      # total cycle time, relative (measured +0.73 % / +0.01 %)
TOL_FC_MAP = 0.02          # FC-Map [g/km] (fuel map, before WHTC correction), relative (+1.61 % / +0.11 %)
#: launches reaching 30 km/h whose first gear differs from VECTO 3.0.1's (measured 2 of 16 / 1 of 4: stops
#: VECTO 3.0.1 reached in gear 2 after re-engaging it while braking from gear 4, which the simulation reaches
#: with the clutch open)
MAX_LAUNCH_GEAR_DIFFERENCES = {"UrbanDelivery": 2, "RegionalDelivery": 1}
#: UrbanDelivery's stop at 17.16 km after the 6.1 % climb: time from 17.10 km to the stop, ours minus VECTO's
#: (measured +5.5 s; VECTO 3.0.1's last step skips the last 4.8 m; before the fixed-deceleration curve the
#: simulation crept the last 6 m at 1.5-2 km/h, +25 s)
TOL_CLIMB_STOP_S = 7.0


def launch_times(t_start, dt, v1_kmh, v2_kmh, gear, v_to=LAUNCH_TO_KMH, v_rest=0.05):
    """Time from rest to ``v_to`` of every launch that reaches it (linear speed within a step) and its gears."""
    out = []
    i, n = 0, len(t_start)
    while i < n:
        if v1_kmh[i] <= v_rest < v2_kmh[i]:
            j = i
            while j < n and v2_kmh[j] < v_to and not (j > i and v2_kmh[j] <= v_rest):
                j += 1
            if j < n and v2_kmh[j] >= v_to:
                frac = (v_to - v1_kmh[j]) / (v2_kmh[j] - v1_kmh[j]) if v1_kmh[j] < v_to else 0.0
                t_hit = t_start[j] + dt[j] * frac
                gears = [int(g) for g in gear[i:j + 1] if g > 0]
                seq = [g for k, g in enumerate(gears) if k == 0 or g != gears[k - 1]]
                out.append((t_hit - t_start[i], tuple(seq)))
            i = j
        i += 1
    return out


def vecto_launches(vmod: pd.DataFrame):
    # .vmod rows: time at the middle of the step, v_act the step's mean speed, acc constant within the step
    dt = vmod["dt [s]"].to_numpy()
    v = vmod["v_act [km/h]"].to_numpy()
    half = vmod["acc [m/s^2]"].to_numpy() * dt / 2 * 3.6
    return launch_times(vmod["time [s]"].to_numpy() - dt / 2, dt, np.clip(v - half, 0, None),
                        np.clip(v + half, 0, None), vmod["Gear [-]"].to_numpy())


def engineering_job(tmp: Path) -> Path:
    src = tmp / "src"
    shutil.copytree(JOB, src, ignore=shutil.ignore_patterns("Results*", "*.vsum"))
    for name in RUNS:
        shutil.copyfile(CYCLES / f"{name}.vdri", src / f"{name}.vdri")
    vveh = src / "12t Delivery Truck.vveh"
    v = json.loads(vveh.read_text(encoding="utf-8-sig"))
    for axle, share in zip(v["Body"]["AxleConfig"]["Axles"], (0.4, 0.6)):
        axle["AxleWeightShare"] = share
    v["Body"].update(CurbWeightExtra=1900.0, Loading=2983.89)          # .v3.vsum: Mass 7750 kg, Loading
    vveh.write_text(json.dumps(v, indent=2))
    job = src / "12t Delivery Truck.vecto"
    j = json.loads(job.read_text(encoding="utf-8-sig"))
    j["Body"].update(SavedInDeclMode=False, Aux=[], Padd=3930.4, Cycles=[f"{m}.vdri" for m in RUNS])
    job.write_text(json.dumps(j, indent=2))
    return job


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    from pipeline.sim.core import run_specs, simulate_run
    from pipeline.sim.lab_artifacts import build_lab_artifacts, load_lab_inputs
    from pipeline.vecto_import import import_vecto_job

    tmp = tmp_path_factory.mktemp("vecto301")
    import_vecto_job(engineering_job(tmp), tmp / "inputs")
    p = build_lab_artifacts(tmp / "inputs", tmp / "artifacts", vehicle_id="12t-Delivery-Truck")
    inputs = load_lab_inputs(p)
    assert inputs.vehicle["curb_mass_kg"] + inputs.vehicle["body_trailer_mass_kg"] == 7750.0
    return {spec.mission: simulate_run(inputs, spec) for spec in run_specs(inputs.vehicle)}


@pytest.fixture(scope="module")
def vsum():
    df = pd.read_csv(JOB / "12t Delivery Truck.v3.vsum", encoding="utf-8-sig")
    return df.set_index("Job [-]")


@pytest.mark.parametrize("mission", list(RUNS))
def test_launch_time_median_against_vecto_301(results, mission):
    vmod = pd.read_csv(JOB / "Results v3" / RUNS[mission][0])
    theirs = vecto_launches(vmod)
    st = results[mission].steps
    ours = launch_times(st[:, 0], st[:, 1], st[:, 4] * 3.6, st[:, 5] * 3.6, st[:, 9])
    assert len(ours) == len(theirs) >= 4          # same cycle: the same launches reach 30 km/h
    med_v = np.median([d for d, _ in theirs])
    med_o = np.median([d for d, _ in ours])
    assert abs(med_o / med_v - 1.0) < TOL_LAUNCH_MEDIAN, (med_o, med_v)
    # every launch starts in gear 1 or 2 and shifts up through the next gears, as VECTO's
    assert {g[0] for _, g in ours} <= {1, 2} and {g[0] for _, g in theirs} <= {1, 2}
    # VECTO 3.0.1's launch gears (shift.start_gear_model vecto-3.0.1): the first launch by the start-gear
    # rule, the others from the gear the vehicle came to rest in
    assert ours[0][1][0] == theirs[0][1][0] == 2
    differ = sum(o[1][0] != t[1][0] for o, t in zip(ours, theirs))
    assert differ <= MAX_LAUNCH_GEAR_DIFFERENCES[mission], ([g[0] for _, g in ours], [g[0] for _, g in theirs])


def test_stop_after_the_climb_against_vecto_301(results):
    # VECTO 3.0.1 reaches the stop at 17.16 km on the 6.1 % climb at its fixed deceleration; the simulation
    # must not creep towards it (fixed-deceleration curve, pipeline.sim.kernel)
    vmod = pd.read_csv(JOB / "Results v3" / RUNS["UrbanDelivery"][0])
    d = vmod["dist [m]"].to_numpy()
    t_end = (vmod["time [s]"] + vmod["dt [s]"] / 2).to_numpy()
    i_stop = int(np.argmax((d >= 17160.0 - 1e-6) & (vmod["v_act [km/h]"].to_numpy() == 0.0)))
    t_vecto = t_end[i_stop - 1] - np.interp(17100.0, d, t_end)
    st = results["UrbanDelivery"].steps
    te = st[:, 0] + st[:, 1]
    j = int(np.argmax((st[:, 3] >= 17160.0 - 0.5) & (st[:, 5] <= 1e-6)))
    t_ours = te[j] - np.interp(17100.0, st[:, 3], te)
    assert 0.0 < t_ours - t_vecto < TOL_CLIMB_STOP_S, (t_ours, t_vecto)


@pytest.mark.parametrize("mission", list(RUNS))
def test_cycle_time_and_fuel_against_vecto_301(results, vsum, mission):
    row = vsum.loc[RUNS[mission][1]]
    assert row["Loading [kg]"] == pytest.approx(2983.89) and row["Mass [kg]"] == pytest.approx(7750.0)
    s = results[mission].summary
    assert s["distance_km"] == pytest.approx(row["distance [km]"], abs=1e-3)
    assert abs(s["time_s"] / row["time [s]"] - 1.0) < TOL_CYCLE_TIME, (s["time_s"], row["time [s]"])
    assert abs(s["fc_map_g_per_km"] / row["FC-Map [g/km]"] - 1.0) < TOL_FC_MAP, (s["fc_map_g_per_km"],
                                                                                  row["FC-Map [g/km]"])
