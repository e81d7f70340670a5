"""The loop setup's table cache (``build_setup(cache=...)``): the same setup as without it, one entry per table
whatever the loading, and never a stale table when an argument changes."""
from __future__ import annotations

import dataclasses

import numpy as np

from pipeline.models.auxiliaries import build_auxiliaries
from pipeline.sim.powertrain import build_setup
from pipeline.sim.synthetic import (synthetic_engine, synthetic_full_load, synthetic_gearbox, synthetic_loss_maps,
                                    synthetic_vehicle)



def setup_for(vehicle, loading="reference", cache=None, gearbox=None):
    return build_setup(vehicle, synthetic_engine(), gearbox or synthetic_gearbox(), synthetic_full_load(),
                       synthetic_loss_maps(), build_auxiliaries(vehicle, 0.0), loading, cache=cache)


def assert_same_setup(a, b):
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=f.name)
    assert [p.upshift_speed_rpm.tolist() for p in a.polygons] == [p.upshift_speed_rpm.tolist() for p in b.polygons]


def test_cached_setup_equals_the_computed_one_for_every_loading():
    v = synthetic_vehicle(auxiliaries=[{"type": "alternator", "name": "alt", "electrical_power_w": 1500.0}])
    cache: dict = {}
    for loading in ("empty", "reference", "full"):
        assert_same_setup(setup_for(v, loading, cache), setup_for(v, loading))
    # the tables do not depend on the loading: one entry each (CdA table, n95h, shift polygons, auxiliaries)
    assert len(cache) == 4
    # a second vehicle sharing the cache with another alternator demand, CdA and gearbox gets its own tables
    v2 = synthetic_vehicle(auxiliaries=[{"type": "alternator", "name": "alt", "electrical_power_w": 3000.0}],
                           cda_m2=6.0)
    gb = synthetic_gearbox()
    gb["gear_ratios"] = [r * 1.1 for r in gb["gear_ratios"]]
    s2 = setup_for(v2, "reference", cache, gb)
    assert_same_setup(s2, setup_for(v2, "reference", gearbox=gb))
    assert len(cache) == 7   # n95h (same full load) shared
    ref = setup_for(v, "reference")
    assert not np.array_equal(s2.aux, ref.aux)
    assert s2.cda[0, 1] == 6.0 and ref.cda[0, 1] == 5.5
    assert s2.pd.tolist() != ref.pd.tolist()


def test_content_key_is_by_value_and_stable_for_nan():
    from pipeline.sim.powertrain import _content_key

    refs: list = []
    a = _content_key((np.array([1.0, 2.0]), [None, 3.5], float("nan"), {"k": 1}), refs)
    b = _content_key((np.array([1.0, 2.0]), [None, 3.5], float("nan"), {"k": 1}), refs)
    assert a == b and hash(a) == hash(b)
    assert a != _content_key((np.array([1.0, 2.5]), [None, 3.5], float("nan"), {"k": 1}), refs)
    # other objects count by identity and are kept alive by the entry
    obj = object()
    assert _content_key(obj, refs) == ("object", id(obj)) and refs[-1] is obj
