"""The compile-once mechanism of :mod:`pipeline.sim.jit`: one specialisation per compiled function.

numba compiles a function once per distinct argument-type tuple and types a constant argument as its literal
value, so ``f(x, 0)`` and ``f(x, 1)`` used to be two compilations of ``f`` (and of everything it calls).
These tests count specialisations (numba's ``Dispatcher.signatures``) after compiling in a fresh, empty cache
(a subprocess with its own ``NUMBA_CACHE_DIR``); nothing here is timed.
"""
from __future__ import annotations

import inspect
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from background import Background, background, started

from pipeline.sim import kernel as K
from pipeline.sim.jit import OneSignatureDispatcher, jit_enabled

REPO = Path(__file__).resolve().parents[2]

needs_jit = pytest.mark.skipif(not jit_enabled(), reason="numba JIT disabled (NUMBA_DISABLE_JIT=1)")


def _run(script: str, tmp_path: Path) -> dict:
    """Run ``script`` (from a file: numba caches only functions defined in files) with an own numba cache."""
    path = tmp_path / "script.py"
    path.write_text(textwrap.dedent(script))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"), HDV_CO2_KERNEL="jit")
    env.pop("NUMBA_DISABLE_JIT", None)
    proc = subprocess.run([sys.executable, str(path)], env=env, cwd=REPO, capture_output=True, text=True,
                          timeout=900)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


TOY = """
    import json, numba
    from pipeline.sim.jit import jit

    def scale(x, k, flag):
        return x * k if flag else -x

    def caller(x):
        return f(x, 2, True) + f(x, 3, True) + f(x, 4.5, False) + f(x, k=5, flag=True)

    out = {}
    for name, deco in (("pipeline", jit), ("njit", numba.njit)):
        f = deco(scale)
        g = deco(caller)
        out[name] = {"value": g(1.5), "specialisations": len(f.signatures)}
    print(json.dumps(out))
"""


@needs_jit
def test_constant_arguments_share_one_specialisation(tmp_path):
    out = _run(TOY, tmp_path)
    # hand calculation: 1.5*2 + 1.5*3 - 1.5 + 1.5*5 = 13.5
    assert out["pipeline"]["value"] == pytest.approx(13.5) == out["njit"]["value"]
    # int and float k are different types (two specialisations); the literal values 2, 3, 5 and the literal
    # booleans are not: plain numba.njit makes one per literal combination
    assert out["pipeline"]["specialisations"] == 2
    assert out["njit"]["specialisations"] > out["pipeline"]["specialisations"]


def test_every_kernel_function_uses_the_pipeline_jit():
    """All functions of the step loop go through :func:`pipeline.sim.jit.jit` (no bare ``numba.njit``)."""
    defined = [name for name, obj in vars(K).items()
               if (inspect.isfunction(obj) or hasattr(obj, "py_func"))
               and getattr(getattr(obj, "py_func", obj), "__module__", None) == K.__name__]
    assert len(defined) >= 20
    if jit_enabled():
        assert [n for n in defined if not isinstance(getattr(K, n), OneSignatureDispatcher)] == []


KERNEL = """
    import json
    from pipeline.stages.simulate import warm_up_kernel
    from pipeline.sim import aot, kernel as K
    from pipeline.sim.jit import compiled_functions
    import os
    import numpy as np, pandas as pd
    from pipeline.sim.core import RunSpec, simulate_run
    from pipeline.sim.synthetic import synthetic_inputs
    status = warm_up_kernel()
    counts = {name: len(d.signatures) for name, d in compiled_functions(K).items()}
    # the same short cycle with the just-in-time loop and (when built) the ahead-of-time one
    rows = [(0, 0, 2, 0.0), (1, 50, 0, 0.0), (400, 50, 0, 3.0), (900, 30, 0, -2.0), (1300, 0, 5, 0.0),
            (1301, 60, 0, 1.0), (2200, 40, 0, -4.0), (2600, 0, 3, 0.0)]
    inp = synthetic_inputs({"c": pd.DataFrame(rows, columns=["distance_m", "speed_kmh", "stop_time_s",
                                                             "gradient_percent"])})
    spec = RunSpec("m", "urban-delivery", "c", "reference")
    jit_steps = simulate_run(inp, spec).steps
    os.environ[aot.FORCE_ENV] = ""
    aot_used = aot.kernel_entry()[0] is not K.run_kernel
    aot_steps = simulate_run(inp, spec).steps
    print(json.dumps({"status": status, "counts": counts,
                      "aot_signature": str(aot.numba_signature().args), "aot_used": aot_used,
                      "n_steps": len(jit_steps), "aot_equal": bool(np.array_equal(jit_steps, aot_steps))}))
"""


def _start_cold_compile(tmp_path_factory):
    """The cold compile of :data:`KERNEL` in an empty cache, started when the tests are collected
    (:mod:`background`): it takes a minute of one core."""
    folder = tmp_path_factory.mktemp("jit-cold")
    path = folder / "script.py"
    path.write_text(textwrap.dedent(KERNEL))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(folder / "numba-cache"), HDV_CO2_KERNEL="jit")
    env.pop("NUMBA_DISABLE_JIT", None)
    bg = Background([sys.executable, path], REPO, folder / "log", env=env)
    bg.folder = folder
    return bg


if jit_enabled():
    background("cold_kernel_compile")(_start_cold_compile)


@pytest.fixture(scope="session")
def cold_kernel_compile(tmp_path_factory):
    """(the cold process's JSON line, the folder holding its script and numba cache)"""
    if not jit_enabled():
        pytest.skip("numba JIT disabled (NUMBA_DISABLE_JIT=1)")
    bg = started("cold_kernel_compile", tmp_path_factory)
    proc = bg.wait()
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1]), bg.folder


@needs_jit
def test_kernel_compiles_each_function_once_and_caches_it(cold_kernel_compile):
    cold, folder = cold_kernel_compile
    assert cold["status"]["compiled"] == 1 and cold["status"]["loaded"] == 0
    counts = cold["counts"]
    assert counts["run_kernel"] == 1
    # every function reached by the loop compiled exactly once, whatever constants its call sites pass
    assert {n: c for n, c in counts.items() if c > 1} == {}
    assert sum(1 for c in counts.values() if c == 1) >= 20
    # a second process finds the compiled loop in the cache and compiles nothing
    warm = _run(KERNEL, folder)
    assert warm["status"]["compiled"] == 0 and warm["status"]["loaded"] == 1
    assert warm["status"]["signatures"] == cold["status"]["signatures"]
    # the ahead-of-time build (setup.py) compiles the same signature the simulation jobs call, and its
    # machine code gives the just-in-time loop's steps bit for bit
    assert cold["status"]["signatures"] == [cold["aot_signature"]]
    assert cold["aot_used"] and cold["n_steps"] > 100
    assert cold["aot_equal"]
