"""Long subprocesses of session fixtures (a whole example run, a cold compile), started as soon as the tests
are collected, so they run on the second core while the single-threaded unit tests run on the first.

A fixture registers its starter with :func:`background`; ``pytest_collection_finish`` (imported into
``conftest.py``) starts each one a selected test needs; the fixture takes it with :func:`started` and waits.
"""
from __future__ import annotations

import subprocess
import threading
from pathlib import Path


class Background:
    """A long subprocess (a whole example run, a cold compile) started as soon as the tests are collected, so it
    runs on the second core while the single-threaded unit tests run on the first; the fixture that needs it
    waits for it (:meth:`wait`).  Output goes to files (a pipe would fill up and block the child)."""

    def __init__(self, args, cwd, folder: Path, env=None, interrupt: int | None = None):
        """``interrupt``: the signal that stops the process cleanly (SIGINT: Snakemake cancels its cluster
        jobs); SIGTERM when None."""
        folder.mkdir(parents=True, exist_ok=True)
        self.interrupt = interrupt
        self.args = [str(a) for a in args]
        self._out, self._err = open(folder / "stdout.txt", "w+"), open(folder / "stderr.txt", "w+")
        self.proc = subprocess.Popen(self.args, cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=self._out,
                                     stderr=self._err, text=True)
        self._done = None

    def wait(self, timeout: float | None = None) -> subprocess.CompletedProcess:
        """The ended process (stdout, stderr read back).  With ``timeout`` [s]: past it the process is stopped
        (:meth:`stop`) and AssertionError is raised."""
        if self._done is None:
            try:
                code = self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.stop()
                raise AssertionError(f"{' '.join(self.args)} did not finish in {timeout} s") from None
            texts = []
            for fh in (self._out, self._err):
                fh.seek(0)
                texts.append(fh.read())
                fh.close()
            self._done = subprocess.CompletedProcess(self.args, code, *texts)
        return self._done

    def stop(self) -> None:
        """Stop a running process: its ``interrupt`` signal (else SIGTERM), killed if it has not ended 120 s
        later."""
        if self._done is None and self.proc.poll() is None:
            if self.interrupt is not None:
                self.proc.send_signal(self.interrupt)
            else:
                self.proc.terminate()
            try:
                self.proc.wait(timeout=120)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


#: Session fixtures whose subprocess starts when collection ends, if a selected test uses the fixture:
#: fixture name -> ``starter(tmp_path_factory) -> Background``, in registration order.
BACKGROUND: dict = {}
_STARTED: dict = {}
_LOCK = threading.Lock()


def background(fixture: str):
    """Register ``starter(tmp_path_factory) -> Background`` to run early for the session fixture ``fixture``."""
    def register(starter):
        BACKGROUND[fixture] = starter
        return starter
    return register


def _start(name: str, tmp_path_factory) -> Background:
    with _LOCK:
        if name not in _STARTED:
            _STARTED[name] = BACKGROUND[name](tmp_path_factory)
        return _STARTED[name]


def _run_queue(names, tmp_path_factory) -> None:
    """Start the queued subprocesses one after the other (each when the previous one has ended), so at most
    one of them shares the machine with the tests at a time."""
    for name in names:
        _start(name, tmp_path_factory).proc.wait()


def pytest_collection_finish(session):
    wanted = {name for item in session.items for name in getattr(item, "fixturenames", ())}
    names = [name for name in BACKGROUND if name in wanted]
    if names:
        threading.Thread(target=_run_queue, args=(names, session.config._tmp_path_factory), daemon=True).start()


def pytest_sessionfinish(session):
    with _LOCK:
        for bg in _STARTED.values():
            bg.stop()


def started(fixture: str, tmp_path_factory) -> Background:
    """The early subprocess of ``fixture``: started now if it has not been yet (a test run by itself, or the
    queue not there yet), so a fixture never waits for the other queued subprocesses."""
    return _start(fixture, tmp_path_factory)
