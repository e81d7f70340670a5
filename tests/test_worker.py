"""The workflow's fork server (:mod:`pipeline.worker`): a job run by the server's child gives the bytes,
messages and exit status of the same job run in its own process; the server's identity follows the code and
the environment read at import time."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pipeline import worker

REPO = Path(__file__).resolve().parents[1]
CYCLE = REPO / "inputs" / "cycles" / "urban-delivery.vdri"


def test_key_follows_import_time_environment_not_the_rest():
    base = {"PATH": "/usr/bin", "HOME": "/root"}
    k = worker.server_key(base)
    assert worker.server_key(dict(base, HOME="/elsewhere", SNAKEMAKE_X="1")) == k
    assert worker.server_key(dict(base, **{worker.ENV: "1"})) == k
    # the study's roots are read when a job runs: one server serves every study of the installation
    assert worker.server_key(dict(base, HDV_CO2_INPUTS="/a", HDV_CO2_RESULTS="/b")) == k
    from pipeline.provenance import INPUTS_ROOT_ENV, RESULTS_ROOT_ENV

    assert {INPUTS_ROOT_ENV, RESULTS_ROOT_ENV} <= set(worker.KEY_EXCLUDED)
    assert worker.server_key(dict(base, NUMBA_DISABLE_JIT="1")) != k
    assert worker.server_key(dict(base, HDV_CO2_KERNEL="jit")) != k
    assert worker.server_key(dict(base, OMP_NUM_THREADS="4")) != k


def test_key_follows_the_package_files(tmp_path, monkeypatch):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    f = pkg / "sub" / "m.py"
    f.write_text("x = 1\n")
    monkeypatch.setattr(worker, "_package_dirs", lambda: [pkg])
    k = worker.server_key({})
    os.utime(f, ns=(f.stat().st_atime_ns, f.stat().st_mtime_ns + 1_000_000))
    assert worker.server_key({}) != k


def test_off_under_slurm_and_unless_asked():
    assert worker.enabled({worker.ENV: "1"}) == (hasattr(os, "fork") and hasattr(__import__("socket"), "send_fds"))
    assert not worker.enabled({worker.ENV: "1", "SLURM_JOB_ID": "42"})
    assert not worker.enabled({})
    assert not worker.enabled({worker.ENV: "0"})


def _env(runtime: Path, **extra) -> dict:
    env = dict(os.environ, XDG_RUNTIME_DIR=str(runtime), **extra)
    env.pop("SLURM_JOB_ID", None)
    return env


def _pipeline(args, cwd, env):
    return subprocess.run([sys.executable, "-m", "pipeline", *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=300)


@pytest.mark.skipif(not worker.enabled({worker.ENV: "1"}), reason="no fork()/send_fds on this platform")
def test_a_job_through_the_server_equals_its_own_process(tmp_path):
    runtime = tmp_path / "run"
    runtime.mkdir(mode=0o700)
    work = tmp_path / "work"
    work.mkdir()
    shutil.copy(CYCLE, work / "cycle.vdri")
    (work / "bad.vdri").write_text("<s>,<v>,<grad>,<stop>\n0,10,0,0\n50,-5,0,0\n100,abc,0,0\n")
    stats = tmp_path / "stats.json"
    served = _env(runtime, **{worker.ENV: "1", worker.STATS_ENV: str(stats)})
    plain = _env(runtime)
    key = worker.server_key(served)
    sock = worker.socket_path(key, served)
    server = subprocess.Popen([sys.executable, "-m", "pipeline.worker", "serve", str(sock), key], env=served,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        for _ in range(600):
            if sock.exists():
                break
            assert server.poll() is None, server.stderr.read()
            time.sleep(0.1)
        assert sock.exists(), "the server did not come up"
        ingest = ["ingest", "--rule", "ingest_cycle", "--kind", "cycle"]
        # relative paths: the child works in the client's directory
        a = _pipeline([*ingest, "--input", "cycle.vdri", "--output", "served.parquet"], work, served)
        b = _pipeline([*ingest, "--input", "cycle.vdri", "--output", "plain.parquet"], work, plain)
        assert (a.returncode, b.returncode) == (0, 0), (a.stderr, b.stderr)
        assert (work / "served.parquet").read_bytes() == (work / "plain.parquet").read_bytes()
        # bad input: the same message on the client's stderr and the same exit status, no artifact
        bad_a = _pipeline([*ingest, "--input", "bad.vdri", "--output", "bad-a.parquet"], work, served)
        bad_b = _pipeline([*ingest, "--input", "bad.vdri", "--output", "bad-b.parquet"], work, plain)
        assert bad_a.returncode == bad_b.returncode == 2
        assert "bad.vdri" in bad_a.stderr and "abc" in bad_a.stderr
        assert bad_a.stderr.replace("bad-a", "bad-b") == bad_b.stderr
        assert not (work / "bad-a.parquet").exists()
        # an unknown subcommand: argparse's usage and status 2, as in-process
        u = _pipeline(["no-such-subcommand"], work, served)
        assert u.returncode == 2 and u.stderr == _pipeline(["no-such-subcommand"], work, plain).stderr
        stop = subprocess.run([sys.executable, "-m", "pipeline.worker", "stop"], env=served, cwd=work,
                              capture_output=True, text=True, timeout=60)
        assert "running" in stop.stdout
        server.wait(timeout=60)
    finally:
        if server.poll() is None:
            server.kill()
    # the three jobs with the worker enabled ran in the server's children, none in the client processes
    assert json.loads(stats.read_text())["jobs"] == 3
    assert not sock.exists()
