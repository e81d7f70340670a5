"""Launch gear of VECTO 3.0.1 (``shift.start_gear_model: vecto-3.0.1``) and the fixed-deceleration coasting
curve, against VECTO 3.0.1's modal results of its 12 t truck and hand calculations.

The launch gears are read from VECTO's ``.vmod`` files (``tests/data/vecto/vecto-3.0.1-12t``, MANIFEST.md)
with pandas, never from this code: for every launch from standstill the gear of its first moving step and
the last drive gear (``Gear`` > 0 while moving) before the vehicle came to rest.
"""
from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

from pipeline.sim.kernel import fixed_deceleration_curve_acceleration, launch_gear

RESULTS = (Path(__file__).resolve().parents[2] / "tests/data/vecto/vecto-3.0.1-12t/Documentation/ReleaseNotes"
           / "Vecto_3.0.1.312/src/12t Delivery Truck/Results v3")
VMODS = ("12t Delivery Truck_UrbanDeliveryReferenceLoad.vmod", "12t Delivery Truck_RegionalDeliveryReferenceLoad.vmod")
#: start gear of the 12 t truck by the start-gear rule on the flat (gear 2: 676 rpm at 2 m/s, 372 N·m of
#: 650 N·m; gear 3 turns at 400 rpm, below idle) - VECTO 3.0.1's first launch of both cycles
RULE_GEAR_12T = 2


def vmod_launches(name: str) -> list[tuple[int, int]]:
    """(launch gear, last drive gear before the stop; 0 for the first launch) of every launch of a .vmod."""
    m = pd.read_csv(RESULTS / name)
    v = m["v_act [km/h]"].to_numpy()
    g = m["Gear [-]"].to_numpy().astype(int)
    out = []
    for i in range(1, len(m)):
        if v[i - 1] < 0.01 <= v[i]:
            j = i - 1
            while j >= 0 and v[j] < 0.01:
                j -= 1
            last = 0
            while j >= 0 and v[j] >= 0.01:
                if g[j] > 0:
                    last = g[j]
                    break
                j -= 1
            out.append((int(g[i]), int(last)))
    return out


@pytest.mark.parametrize("name", VMODS)
def test_launch_gear_reproduces_every_vecto_301_launch(name):
    launches = vmod_launches(name)
    assert len(launches) >= 5
    assert launches[0] == (RULE_GEAR_12T, 0)          # first launch of the cycle: the rule's gear
    for k, (gear, last) in enumerate(launches):
        assert launch_gear(RULE_GEAR_12T, last, k > 0) == gear, (k, gear, last)
    # both launch gears occur: the history matters, not the road (UrbanDelivery: gear 2 at +2.4 % and
    # -4.4 %, gear 1 at -5.4 % and +0.4 %)
    assert {g for g, _ in launches} == {1, 2}


def test_launch_gear_rules_by_hand():
    assert launch_gear(2, 5, False) == 2       # first launch: the rule
    assert launch_gear(2, 2, True) == 2        # came to rest in gear 2
    assert launch_gear(2, 1, True) == 1
    assert launch_gear(2, 3, True) == 1        # came to rest from gear 3 (clutch open): gear 1
    assert launch_gear(1, 2, True) == 1        # never above the rule's gear (a steep climb)
    assert launch_gear(3, 0, True) == 1        # no drive gear engaged since the last launch


def test_fixed_deceleration_curve_by_hand():
    # v_k = 0 at 6 m, LAC.Dec -0.5 m/s², 0.54 m/s, 0.5 s: the curve at 6 - 0.27 = 5.73 m is sqrt(5.73) m/s
    a = fixed_deceleration_curve_acceleration(0.54, 0.5, 6.0, 0.0, -0.5)
    assert a == pytest.approx((math.sqrt(5.73) - 0.54) / 0.5, rel=1e-12)
    # on the curve: the step ends on it (v² = v_k² + 2 |a| d decreases by 2 |a| v dt)
    v_k, d, v1, dt = 50 / 3.6, 300.0, math.sqrt((50 / 3.6) ** 2 + 2 * 0.5 * 300.0), 0.5
    a = fixed_deceleration_curve_acceleration(v1, dt, d, v_k, -0.5)
    assert (v1 + a * dt) ** 2 == pytest.approx(v_k ** 2 + 2 * 0.5 * (d - v1 * dt), rel=1e-12)
    assert -0.51 < a < -0.49
    # past the point: the lower target itself
    assert fixed_deceleration_curve_acceleration(2.0, 0.5, 0.5, 1.0, -0.5) == pytest.approx(-2.0)
