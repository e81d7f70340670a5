"""The ahead-of-time compiled loop (:mod:`pipeline.sim.aot`): built by the install, used only when it was
compiled from the sources on disk.  Its equality with the just-in-time loop is checked in ``test_jit.py``
(which compiles the latter anyway)."""
from __future__ import annotations

import inspect

from pipeline.sim import aot
from pipeline.sim import kernel as K


def test_the_install_built_the_extension_from_these_sources():
    fn, how = aot.load()
    assert fn is not None, how
    assert how == "ahead-of-time extension"


def test_entry_arguments_list_every_parameter_of_the_loop():
    params = list(inspect.signature(getattr(K.run_kernel, "py_func", K.run_kernel)).parameters)
    assert len(aot.ENTRY_ARGS) == len(params)
    assert params[0] == "par" and params[-1] == "out"


def test_extension_of_other_sources_is_not_used(monkeypatch):
    monkeypatch.setattr(aot, "source_digest", lambda folder=aot.HERE: "0" * 64)
    fn, how = aot.load()
    assert fn is None and "other sources" in how


def test_plain_python_bypasses_the_extension(monkeypatch):
    monkeypatch.setenv("NUMBA_DISABLE_JIT", "1")
    assert aot.load() == (None, "JIT disabled (NUMBA_DISABLE_JIT)")


def test_digest_covers_every_kernel_source(tmp_path):
    for name in aot.KERNEL_SOURCES:
        (tmp_path / name).write_bytes((aot.HERE / name).read_bytes())
    base = aot.source_digest(tmp_path)
    assert base == aot.source_digest()
    for name in aot.KERNEL_SOURCES:
        orig = (tmp_path / name).read_bytes()
        (tmp_path / name).write_bytes(orig + b"\n")
        assert aot.source_digest(tmp_path) != base, name
        (tmp_path / name).write_bytes(orig)


def test_digest_words_round_trip():
    d = aot.source_digest()
    words = aot._digest_words(d)
    assert len(words) == 4
    assert b"".join(w.to_bytes(8, "little", signed=True) for w in words).hex() == d
