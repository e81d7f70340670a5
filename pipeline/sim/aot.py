"""Ahead-of-time compilation of the step loop, at install time.

The loop (:mod:`pipeline.sim.kernel`) is written for numba.  Compiled just in time it costs some 20 s of CPU
on the first run of a fresh clone (numba's type inference and LLVM), far more than any simulation.  Like a C
extension, it is therefore compiled when the package is installed: ``pip install -e .`` (or building a
wheel) runs ``setup.py``, whose ``build_ext`` step calls :func:`build` to compile :data:`ENTRY` with numba's
ahead-of-time compiler (``numba.pycc``) into the extension module ``pipeline.sim._kernel_aot``.  A wheel
built once per platform thus ships the compiled loop and its users never compile it.

The extension carries the SHA-256 of the sources it was compiled from (:data:`KERNEL_SOURCES`).  At run
time :func:`load` uses it only when that digest equals the digest of the sources now on disk, so editing
``kernel.py`` in an editable install never runs stale machine code: the loop is then compiled just in time
(once, into numba's on-disk cache, by the workflow's ``compile_kernel`` job) until the package is
reinstalled.  ``NUMBA_DISABLE_JIT=1`` runs the loop as plain Python and bypasses the extension too.

Machine code compiled ahead of time targets the generic CPU of the platform (no host-specific
instructions), and the loop uses no fast-math, so its results equal the just-in-time ones bit for bit
(``tests/sim/test_aot.py``).

This module imports only the standard library at import time, so ``setup.py`` can load it (and
:mod:`pipeline.sim.kernel`, :mod:`pipeline.sim.jit`) without the rest of the package's dependencies.
"""
from __future__ import annotations

import hashlib
import importlib
import os
from pathlib import Path

#: Name of the extension module (inside ``pipeline.sim``) and of the compiled entry point.
MODULE = "_kernel_aot"
ENTRY = "run_kernel"

#: Files (in this folder) whose content determines the compiled code.
KERNEL_SOURCES = ("kernel.py", "components.py", "jit.py", "lookup.py", "whr_step.py")

#: Argument types of :data:`ENTRY`: the number of dimensions of each C-contiguous float64 array, a nested
#: tuple for a tuple of arrays.  Must list :func:`pipeline.sim.kernel.run_kernel`'s parameters in order:
#: ``pt`` (powertrain: its flat table, the components' cpar, ctab, cst and the WHR unit's tables as one flat
#: array), ``sh`` (shift polygons: pd, pdn, pu, pun), ``road`` (cycle and driver: cyc, stops, drops, acc, brk,
#: dfv, dfd) and ``out``; ``tests/sim/test_aot.py`` and ``tests/sim/test_jit.py`` check it against the
#: just-in-time signature.
ENTRY_ARGS = ((1, 2, 1, 2, 1), (3, 1, 3, 1), (2, 2, 2, 2, 2, 2, 2), 2)

#: Return type of :data:`ENTRY`: (rows written, status, distance of the status [m]).
ENTRY_RETURN = ("int64", "int64", "float64")

HERE = Path(__file__).resolve().parent


def source_digest(folder: Path | str = HERE) -> str:
    """SHA-256 (hex) over the names and bytes of :data:`KERNEL_SOURCES` in ``folder``."""
    h = hashlib.sha256()
    for name in KERNEL_SOURCES:
        h.update(name.encode() + b"\0" + (Path(folder) / name).read_bytes() + b"\0")
    return h.hexdigest()


def _digest_words(hex_digest: str) -> tuple[int, ...]:
    """The digest as four signed 64-bit integers (how the extension returns it)."""
    raw = bytes.fromhex(hex_digest)
    return tuple(int.from_bytes(raw[i:i + 8], "little", signed=True) for i in range(0, 32, 8))


def numba_signature(args=ENTRY_ARGS, ret=ENTRY_RETURN):
    """The numba signature of :data:`ENTRY` from :data:`ENTRY_ARGS` / :data:`ENTRY_RETURN`."""
    from numba import types as T

    def arg(spec):
        if isinstance(spec, tuple):
            return T.Tuple(tuple(arg(s) for s in spec))
        return T.Array(T.float64, int(spec), "C")

    return T.Tuple(tuple(getattr(T, r) for r in ret))(*(arg(a) for a in args))


def build(output_dir: str | Path, kernel_module, folder: Path | str = HERE) -> Path:
    """Compile ``kernel_module.ENTRY`` ahead of time into ``output_dir``/``_kernel_aot.<ext>``.

    ``kernel_module`` is :mod:`pipeline.sim.kernel` as imported by the caller (``setup.py`` loads it
    without the package's other dependencies).  The extension also exports ``source_digest_words()``, the
    four 64-bit words of :func:`source_digest` of ``folder`` at build time.  Returns the extension's path.
    """
    from numba import types as T
    from numba.pycc import CC

    words = _digest_words(source_digest(folder))
    namespace: dict = {}
    exec(f"def source_digest_words():\n    return {words!r}\n", namespace)  # constants frozen into the code
    cc = CC(MODULE)
    cc.output_dir = str(output_dir)
    cc.verbose = False
    entry = getattr(kernel_module, ENTRY)
    cc.export(ENTRY, numba_signature())(getattr(entry, "py_func", entry))
    cc.export("source_digest_words", T.UniTuple(T.int64, 4)())(namespace["source_digest_words"])
    os.makedirs(output_dir, exist_ok=True)
    cc.compile()
    return Path(cc._output_file) if hasattr(cc, "_output_file") else Path(output_dir)


def load():
    """``(entry, reason)``: the ahead-of-time compiled entry point when it can be used, else ``None`` and why.

    Not used when the JIT is disabled (``NUMBA_DISABLE_JIT=1``: plain Python), when the extension was not
    built (no compiler, or installed without it) or when it was compiled from other sources than those on
    disk (an edited editable install).
    """
    if os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        return None, "JIT disabled (NUMBA_DISABLE_JIT)"
    try:
        mod = importlib.import_module(f"{__package__}.{MODULE}")
    except ImportError as exc:
        return None, f"ahead-of-time extension not built ({exc})"
    built = tuple(mod.source_digest_words())
    if built != _digest_words(source_digest()):
        return None, "ahead-of-time extension compiled from other sources than those on disk (KERNEL_SOURCES)"
    return getattr(mod, ENTRY), "ahead-of-time extension"


#: Environment variable that forces the just-in-time compiled loop (``jit``) even when the extension is usable.
FORCE_ENV = "HDV_CO2_KERNEL"

_ENTRY_CACHE: dict = {}


def kernel_entry():
    """``(run_kernel, how)``: the loop this process runs - the ahead-of-time extension when :func:`load` accepts
    it and ``HDV_CO2_KERNEL`` is not ``jit``, else :func:`pipeline.sim.kernel.run_kernel` (compiled just in
    time, or plain Python with ``NUMBA_DISABLE_JIT=1``).  ``how`` says which and why, for the job logs."""
    key = (os.environ.get(FORCE_ENV, ""), os.environ.get("NUMBA_DISABLE_JIT", ""))
    if key not in _ENTRY_CACHE:
        from . import kernel as K

        fn, reason = (None, f"{FORCE_ENV}=jit") if key[0] == "jit" else load()
        _ENTRY_CACHE[key] = (fn, reason) if fn is not None else (K.run_kernel, f"just in time ({reason})")
    return _ENTRY_CACHE[key]
