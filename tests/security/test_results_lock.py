"""One workflow run at a time per results folder; a crashed run leaves no lock that blocks.

The workflow takes an exclusive ``flock`` on ``<results>/.hdv_co2.lock`` in ``onstart`` and holds it in the
Snakemake process until it ends; the operating system releases it when that process dies, however it dies.
Two clones of the repository each have their own ``.snakemake`` folder, so Snakemake's own lock does not
see the other clone's run: the runs below pass ``--nolock`` to stand for such separate clones.
"""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pipeline.errors import InputError
from pipeline.workflow import LOCK_NAME, acquire_results_lock, release_results_lock

REPO = Path(__file__).resolve().parents[2]
#: How long to wait for a state (a lock taken, a process gone); never a measured quantity.
WAIT_S = 300

pytestmark = [pytest.mark.workflow,
              pytest.mark.skipif(not Path("/proc/locks").exists(), reason="needs Linux /proc/locks")]

_HOLD = """
import os, signal, sys
from pipeline.workflow import acquire_results_lock
acquire_results_lock(sys.argv[1])
print("locked", flush=True)
if sys.argv[2] == "crash":
    os.kill(os.getpid(), signal.SIGKILL)
sys.stdin.read()
"""


def _is_locked(path: Path) -> bool:
    """True when some process holds a flock on ``path``, read from /proc/locks (probing with flock itself
    would take the lock for an instant and could make the run under test fail to take it)."""
    if not path.exists():
        return False
    st = os.stat(path)
    dev = f"{os.major(st.st_dev):02x}:{os.minor(st.st_dev):02x}:{st.st_ino}"
    for line in Path("/proc/locks").read_text().splitlines():
        fields = line.split()
        if "FLOCK" in fields and dev in fields:
            return True
    return False


def test_lock_refuses_a_second_holder_and_names_the_first(tmp_path):
    results = tmp_path / "results"
    holder = subprocess.Popen([sys.executable, "-c", _HOLD, str(results), "hold"], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(InputError) as info:
            acquire_results_lock(results)
        text = info.value.format()
        assert "one workflow run at a time per results folder" in text
        assert f"in use by run pid {holder.pid}" in text
    finally:
        holder.stdin.close()
        holder.wait(WAIT_S)
    acquire_results_lock(results)  # free again once the holder has ended
    release_results_lock(results)


def test_a_killed_holder_leaves_no_blocking_lock(tmp_path):
    results = tmp_path / "results"
    proc = subprocess.run([sys.executable, "-c", _HOLD, str(results), "crash"], capture_output=True, text=True,
                          timeout=WAIT_S)
    assert proc.returncode == -signal.SIGKILL and proc.stdout.strip() == "locked"
    assert (results / LOCK_NAME).exists()  # the file stays behind ...
    assert not _is_locked(results / LOCK_NAME)  # ... but nobody holds it
    acquire_results_lock(results)
    release_results_lock(results)


def _snakemake(inputs, results, *targets, background=False, config=()):
    cmd = [sys.executable, "-m", "snakemake", "--cores", "1", "--nolock", "--config", f"inputs={inputs}",
           f"results={results}", *config, *(["--", *map(str, targets)] if targets else [])]
    if background:
        return subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)
    return subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=WAIT_S)


def test_second_run_on_a_results_folder_in_use_is_refused_and_a_killed_run_frees_it(tmp_path):
    inputs, results = tmp_path / "inputs", tmp_path / "results"
    shutil.copytree(REPO / "inputs", inputs)
    # the first run builds the lab artifacts of the first simulation batch and simulates it, a process per
    # job (about half a minute on one core); the down-speeding gearbox's loss map is no part of it (the
    # variant that uses it is in the second batch)
    first = _snakemake(inputs, results, results / "simulation" / "batch-001", background=True,
                       config=["worker=false"])
    small = results / "gearboxes" / "amt12-dd" / "loss_map.parquet"
    try:
        deadline = time.monotonic() + WAIT_S
        while not _is_locked(results / LOCK_NAME):
            assert first.poll() is None, "the first run ended before taking its lock"
            assert time.monotonic() < deadline, "the first run never took the results-folder lock"
            time.sleep(0.2)
        second = _snakemake(inputs, results, small)
        out = second.stdout + second.stderr
        assert second.returncode != 0, out
        assert "one workflow run at a time per results folder" in out, out
        assert f"in use by run pid {first.pid}" in out, out
        assert "Traceback" not in out, out
        assert not small.exists()  # the refused run ran no job
    finally:
        os.killpg(first.pid, signal.SIGKILL)  # a crash: no onsuccess/onerror hook runs
        first.wait(WAIT_S)
    assert (results / LOCK_NAME).exists()
    third = _snakemake(inputs, results, small)
    assert third.returncode == 0, third.stdout + third.stderr
    assert small.is_file()
    assert not _is_locked(results / LOCK_NAME)  # released by the run that ended normally
