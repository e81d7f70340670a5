"""Optional just-in-time compilation of the step loop.

The time-stepping loop carries state from step to step (speed, gear, shift timers, PT1 state) and cannot be
vectorised; in plain Python one ~100 km mission takes seconds, compiled it takes milliseconds.  The loop is
therefore written in the subset of Python/numpy that numba compiles (plain floats, 1-D/2-D/3-D float
arrays, no objects) and decorated with :func:`jit`.  With the environment variable ``NUMBA_DISABLE_JIT=1``
numba leaves the functions as ordinary Python (same code, same results, slow) - the test suite runs a
short cycle both ways and compares.  If numba is not importable at all the functions also stay Python.

Compile time
------------
Compiling the loop costs far more than running it (some 20 s of CPU against ~0.03 s for a 100 km
mission).  The install therefore compiles it ahead of time (:mod:`pipeline.sim.aot`, ``setup.py``) and the
simulation runs that extension; the just-in-time path below serves when the extension is missing or was
built from other sources (an edited editable install), and for ``HDV_CO2_KERNEL=jit``.  Two things keep it
to one compilation per machine and code version:

- **One specialisation per function.**  numba compiles a function once per distinct argument-type tuple,
  and a constant argument at a call site (``interp_tab(v, acc, 0, 1)``, ``solve_acceleration(0, ...)``,
  ``gear=0``) is typed as its *literal* value, so every distinct constant made another compilation of the
  function (and of everything it calls): 44 compilations of 26 functions.  :func:`jit` makes dispatchers
  that type calls from compiled code by the arguments' plain types (``int64``, ``float64``, ``bool``), so
  each function compiles exactly once; LLVM still sees the constants after inlining.  The ahead-of-time
  build profits in the same way.
- **An on-disk cache** (``cache=True``, numba's ``__pycache__`` next to the source, or ``NUMBA_CACHE_DIR``).
  The workflow compiles once, in the ``compile_kernel`` job, before the simulation jobs load it
  (``python -m pipeline compile-kernel``); with the extension that job only checks it.
"""
from __future__ import annotations

try:  # pragma: no cover - exercised implicitly
    from numba import config as _config
    from numba.core import types as _types
    from numba.core.registry import CPUDispatcher as _CPUDispatcher
except Exception:  # numba missing: run as plain Python
    _CPUDispatcher = None

#: numba target options of every compiled function: those of ``numba.njit(nogil=True, error_model="numpy")``.
#: numpy's error model lets a float division by zero give inf/NaN as numpy does, where numba's default
#: (``"python"``) tests every divisor and raises ``ZeroDivisionError``; the tests cost about 6 % of the loop
#: (a compare and a branch per division).  Valid inputs never divide by zero, and the loop's caller stops
#: on a non-finite value in the step rows (:func:`pipeline.sim.mission.run_loop`).
TARGET_OPTIONS = {"nopython": True, "nogil": True, "boundscheck": None, "error_model": "numpy"}

if _CPUDispatcher is not None:

    class OneSignatureDispatcher(_CPUDispatcher):
        """A numba CPU dispatcher that compiles calls from compiled code for the arguments' non-literal types.

        numba types a constant argument as ``Literal[int](0)`` (or ``Literal[bool](True)``) and compiles a
        separate specialisation per literal value; resolving the call with :func:`numba.core.types.unliteral`
        argument types gives one specialisation for all call sites.
        """

        def get_call_template(self, args, kws):
            args = tuple(_types.unliteral(a) for a in args)
            kws = {k: _types.unliteral(v) for k, v in kws.items()}
            return super().get_call_template(args, kws)

else:  # pragma: no cover
    OneSignatureDispatcher = None


def jit(fn):
    """Compile ``fn`` in nopython mode with an on-disk cache, one specialisation per function.

    Equivalent to ``numba.njit(cache=True, nogil=True, error_model="numpy")`` (:data:`TARGET_OPTIONS`) except
    that constant arguments do not make specialisations of their own (:class:`OneSignatureDispatcher`).  Plain Python when numba is absent or
    ``NUMBA_DISABLE_JIT=1``.
    """
    if OneSignatureDispatcher is None or _config.DISABLE_JIT:
        return fn
    disp = OneSignatureDispatcher(py_func=fn, locals={}, targetoptions=dict(TARGET_OPTIONS))
    disp.enable_caching()
    return disp


def jit_inline(fn):
    """:func:`jit` whose body numba inlines into every compiled caller (``inline='always'``): for small hot
    functions, whose call - the arguments' words and the reference counts of their arrays - costs as much as
    their body.  Plain Python like :func:`jit`."""
    if OneSignatureDispatcher is None or _config.DISABLE_JIT:
        return fn
    disp = OneSignatureDispatcher(py_func=fn, locals={}, targetoptions=dict(TARGET_OPTIONS, inline="always"))
    disp.enable_caching()
    return disp


def jit_enabled() -> bool:
    """True when the loop runs compiled."""
    if OneSignatureDispatcher is None:
        return False
    return not bool(_config.DISABLE_JIT)


def compiled_functions(module) -> dict:
    """The compiled functions (dispatchers) defined in ``module``, by name (empty when the JIT is off)."""
    if OneSignatureDispatcher is None:
        return {}
    return {name: obj for name, obj in vars(module).items() if isinstance(obj, OneSignatureDispatcher)}


def cache_status(dispatcher) -> dict:
    """How this process obtained the compiled code of ``dispatcher``: ``loaded`` from numba's on-disk cache or
    ``compiled`` (counts of specialisations), and the cache folder."""
    stats = dispatcher.stats
    return {"cache_dir": stats.cache_path, "loaded": int(sum(stats.cache_hits.values())),
            "compiled": int(sum(stats.cache_misses.values()))}
