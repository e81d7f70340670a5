"""The workflow through a real SLURM scheduler: Snakemake's SLURM executor with ``profiles/slurm``.

The SLURM test needs a running cluster whose nodes share this file system, e.g. the single-node one of
``scripts/slurm-single-node.sh start`` (``.ci/run`` starts it where it can), and the executor plugin
(``pip install -e '.[slurm]'``); without them it is skipped with the reason, including the start
script's record of why the cluster could not start.

To keep the suite short it builds one vehicle's declaration (every lab artifact behind it, its
simulation, the declaration), not the whole example, and checks that every artifact is byte-identical
to a local run of the same target into the same results folder.  The SLURM run starts when the tests are
collected and runs beside the other tests (:mod:`background`).
"""
from __future__ import annotations

import filecmp
import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from background import Background, background, started

REPO = Path(__file__).resolve().parents[1]
PROFILE = REPO / "profiles" / "slurm"
START_FAILURE = Path(os.environ.get("HDV_SLURM_DIR", "/tmp/hdv-slurm")) / "start-failure.txt"
VEHICLE = "tractor-4x2"
# settings for the single-node test cluster, on top of the profile: it has no accounting database
# (job states from squeue, no account to guess) and runs short jobs, so the first status check is early
SINGLE_NODE_ARGS = [
    "--slurm-status-command", "squeue",
    "--slurm-no-account",
    "--slurm-init-seconds-before-status-checks", "2",
]
TIMEOUT_S = 1200


def _one_line(text: str) -> str:
    return " | ".join(line.strip() for line in text.splitlines() if line.strip())


def _slurm_unavailable() -> str | None:
    """Why the SLURM test cannot run here (None: it can)."""
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        return "snakemake-executor-plugin-slurm is not installed (pip install -e '.[slurm]')"
    missing = [c for c in ("sbatch", "squeue", "sinfo") if shutil.which(c) is None]
    if missing:
        reason = f"no SLURM client commands ({', '.join(missing)})"
    else:
        try:
            proc = subprocess.run(["sinfo", "--noheader", "--format=%T"], capture_output=True,
                                  text=True, timeout=30)
        except subprocess.TimeoutExpired:
            proc = None
        if proc is None:
            reason = "sinfo did not answer within 30 s"
        elif proc.returncode != 0:
            reason = f"SLURM does not answer: {_one_line(proc.stderr)}"
        elif not {"idle", "mixed", "allocated"} & {s.rstrip("*~#!%$@^-") for s in proc.stdout.split()}:
            reason = f"no SLURM node accepts jobs (node states: {proc.stdout.split()})"
        else:
            return None
    if START_FAILURE.is_file():
        reason += f"; scripts/slurm-single-node.sh start failed: {_one_line(START_FAILURE.read_text())}"
    else:
        reason += "; start a single-node cluster with scripts/slurm-single-node.sh start"
    return reason


def snakemake(*args, timeout=TIMEOUT_S):
    """Run the snakemake CLI from the repository; on a timeout, interrupt it so it cancels its jobs."""
    proc = subprocess.Popen([sys.executable, "-m", "snakemake", *args], cwd=REPO, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGINT)  # snakemake cancels its SLURM jobs on an interrupt
        try:
            out, _ = proc.communicate(timeout=120)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
        raise AssertionError(f"snakemake {' '.join(args)} did not finish in {timeout} s:\n{out[-5000:]}")
    if proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{out[-10000:]}")
    return out


def artifacts(results: Path) -> list[str]:
    """Artifacts below a results folder (logs and benchmark timings excluded), relative paths."""
    return sorted(str(p.relative_to(results)) for p in results.rglob("*")
                  if p.is_file() and p.relative_to(results).parts[0] not in {"logs", "benchmarks"})


def test_profile_names_only_existing_rules():
    """Per-rule resources and groups name rules of the workflow (Snakemake ignores unknown names)."""
    profile = yaml.safe_load((PROFILE / "config.yaml").read_text())
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--list-rules"], cwd=REPO,
                          capture_output=True, text=True, check=True)
    rules = set(proc.stdout.split())
    named = set(profile["set-resources"]) | set(profile["groups"])
    assert named <= rules, sorted(named - rules)
    # the simulation batches, the heaviest jobs, have resources of their own
    assert "simulate_batch" in profile["set-resources"] and "simulate_batch" in rules
    assert profile["executor"] == "slurm"
    assert set(profile["groups"].values()) <= set(profile["group-components"])


def _start_slurm_run(tmp_path_factory):
    """The SLURM run of the test below, started when the tests are collected (:mod:`background`): it mostly
    waits for the scheduler, so it runs beside the other tests.  None where SLURM cannot run."""
    if _slurm_unavailable():
        return None
    base = tmp_path_factory.mktemp("slurm")
    results = base / "run" / "results"
    target = results / "declarations" / f"{VEHICLE}.json"
    bg = Background([sys.executable, "-m", "snakemake", "--profile", PROFILE, *SINGLE_NODE_ARGS,
                     "--slurm-logdir", base / "slurm-logs", "--config", f"results={results}", "--", target],
                    REPO, base / "log", interrupt=signal.SIGINT)
    bg.base, bg.results, bg.target = base, results, target
    return bg


background("slurm_run")(_start_slurm_run)


@pytest.fixture(scope="session")
def slurm_run(tmp_path_factory):
    reason = _slurm_unavailable()
    if reason:
        pytest.skip(f"SLURM cannot run here: {reason}")
    bg = started("slurm_run", tmp_path_factory)
    if bg is None:  # the cluster answered only now
        pytest.skip("SLURM could not run when the tests were collected")
    proc = bg.wait(timeout=TIMEOUT_S)
    out = proc.stdout + proc.stderr
    if proc.returncode != 0:
        raise AssertionError(f"snakemake through SLURM failed:\n{out[-10000:]}")
    return bg, out


@pytest.mark.slurm
def test_declaration_through_slurm_equals_local_run(slurm_run):
    bg, out = slurm_run
    results, target = bg.results, bg.target
    common = ["--config", f"results={results}", "--", str(target)]
    # every job went through sbatch
    assert "has been submitted with SLURM jobid" in out, out[-5000:]
    assert target.is_file()
    slurm_results = bg.base / "slurm-results"
    results.rename(slurm_results)
    # the same target locally, into the same results folder (provenance records its paths)
    snakemake("--cores", "2", *common)
    assert artifacts(slurm_results) == artifacts(results)
    assert (slurm_results / target.relative_to(results)).read_bytes() == target.read_bytes()
    _, mismatch, errors = filecmp.cmpfiles(slurm_results, results, artifacts(results), shallow=False)
    assert not mismatch and not errors, (mismatch, errors)
    declaration = json.loads(target.read_text())
    assert declaration["all_checks_passed"] is True
    # the simulation and the lab artifacts behind it were built through SLURM too
    recorded = {Path(a["path"]).name for a in declaration["artifacts"]}
    assert {"fuel_map.parquet", "whtc_correction.parquet", "loss_map.parquet"} <= recorded
