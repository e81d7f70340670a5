"""A non-finite value in the loop's step rows stops the run with a message, never reaches the results.

The loop is compiled with numpy's error model (``pipeline.sim.jit.TARGET_OPTIONS``): a division by zero gives
inf/NaN instead of raising.  :func:`pipeline.sim.mission.run_loop` checks the rows it returns; here the loop's
output is spoiled after a real run, in one cell, and the error must name that step and column.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pipeline.sim import kernel as K
from pipeline.sim import mission as M
from pipeline.sim.core import RunSpec, simulate_run
from pipeline.sim.synthetic import synthetic_inputs

ROWS = [(0, 0, 2, 0.0), (1, 50, 0, 0.0), (600, 50, 0, 2.0), (1200, 0, 5, 0.0)]
SPEC = RunSpec("m", "urban-delivery", "c", "reference")


def _inputs():
    return synthetic_inputs({"c": pd.DataFrame(ROWS, columns=["distance_m", "speed_kmh", "stop_time_s",
                                                              "gradient_percent"])})


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_step_value_is_reported_with_step_and_column(monkeypatch, bad):
    run, how = M.kernel_entry()

    def spoiled(pt, sh, road, out):
        n, status, s_at = run(pt, sh, road, out)
        out[7, K.C_PAUX] = bad
        return n, status, s_at

    monkeypatch.setattr(M, "kernel_entry", lambda: (spoiled, how))
    with pytest.raises(M.SimulationError) as err:
        simulate_run(_inputs(), SPEC)
    msg = str(err.value)
    assert "non-finite" in msg and "step 7 " in msg and "C_PAUX" in msg and "cycle 'c'" in msg


def test_finite_run_passes_the_guard():
    res = simulate_run(_inputs(), SPEC)
    assert np.isfinite(res.steps).all() and len(res.steps) > 7
