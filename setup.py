"""Build step of the ahead-of-time compiled simulation loop (``pipeline.sim._kernel_aot``).

Everything else about the package is declared in ``pyproject.toml``.  ``build_ext`` compiles
:func:`pipeline.sim.kernel.run_kernel` with numba's ahead-of-time compiler (see ``pipeline/sim/aot.py``,
some 20-30 s once per install).  The extension is optional: when numba cannot compile it here the install
goes on without it and the loop is compiled just in time on first use instead.
"""
from __future__ import annotations

import importlib
import os
import shutil
import sys
import tempfile
import types
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
SIM = ROOT / "pipeline" / "sim"


def _load_sim_modules():
    """``pipeline.sim.aot`` and ``pipeline.sim.kernel`` from this source tree, without importing the package's
    ``__init__`` modules (the build environment has numpy and numba only)."""
    for name, path in (("pipeline", ROOT / "pipeline"), ("pipeline.sim", SIM)):
        mod = types.ModuleType(name)
        mod.__path__ = [str(path)]
        sys.modules[name] = mod
    return importlib.import_module("pipeline.sim.aot"), importlib.import_module("pipeline.sim.kernel")


class BuildKernel(build_ext):
    """``build_ext`` that makes ``pipeline.sim._kernel_aot`` with numba's ahead-of-time compiler."""

    def build_extension(self, ext):
        target = Path(self.get_ext_fullpath(ext.name))
        saved = dict(sys.modules)
        try:
            with tempfile.TemporaryDirectory() as tmp:
                os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(tmp) / "numba-cache"))
                aot, kernel = _load_sim_modules()
                out = Path(tmp) / "out"
                aot.build(out, kernel, SIM)
                built = next(out.glob(f"{aot.MODULE}*"))
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(built, target)
                import numba

                print(f"compiled the simulation loop ahead of time with numba {numba.__version__} -> {target}")
        except Exception as exc:  # optional extension: install without it, JIT at first use
            print(f"WARNING: the simulation loop was not compiled ahead of time ({type(exc).__name__}: {exc}); "
                  "it will be compiled just in time on first use", file=sys.stderr)
        finally:
            for name in [n for n in sys.modules if n == "pipeline" or n.startswith("pipeline.")]:
                del sys.modules[name]
            sys.modules.update({n: m for n, m in saved.items() if n == "pipeline" or n.startswith("pipeline.")})


setup(
    ext_modules=[Extension("pipeline.sim._kernel_aot", sources=[], optional=True)],
    cmdclass={"build_ext": BuildKernel},
)
