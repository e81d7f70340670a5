"""Benchmark of the workflow on synthetic fleets: end-to-end wall time per fleet size, no-op rerun, peak memory.

For each size N it writes a synthetic fleet of N vehicles (``python -m pipeline make-fleet``: the bundled
example's components and cycles, every vehicle with 3 missions x 2 loadings) into a temporary folder and runs
the whole workflow on it from a clean results folder (lab stage, kernel compilation or cache load, the
simulation batches, the fleet dataset and report) with ``snakemake --cores C``, then runs it again, which must
find nothing to do.  Prints one line per size:

    vehicles=<N> runs=<N*6> jobs=<n> simulate_jobs=<n> wall_s=<x> per_vehicle_s=<x> noop_s=<x> noop_cpu_s=<x>
    peak_rss_mb=<x> cpu_s=<x> load=<1-min load average before>/<after>

``peak_rss_mb`` is the largest resident set of any one process of the run (Snakemake or a job;
``getrusage(RUSAGE_CHILDREN)`` of a fresh wrapper process per run), ``cpu_s`` the CPU time of all of them.
The machine's load average is printed because a shared machine slows the figures down.  Then the increase of
the wall time per added vehicle between consecutive sizes (linear growth: about constant).

    python benchmarks/fleet.py --vehicles 10,100,1000 [--cores 2] [--batch-size 25] [--keep DIR]

Run from anywhere; the workflow runs from the repository (its numba cache is reused, as in a user's project).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RUNS_PER_VEHICLE = 6  # 3 missions x 2 loadings (pipeline.fleet_generator)

#: Runs a command and reports, on its last stderr line, the peak RSS [kB] and CPU time [s] of its process tree.
WRAPPER = (
    "import json, resource, subprocess, sys\n"
    "r = subprocess.run(sys.argv[1:])\n"
    "u = resource.getrusage(resource.RUSAGE_CHILDREN)\n"
    "print('RUSAGE ' + json.dumps({'maxrss_kb': u.ru_maxrss, 'cpu_s': u.ru_utime + u.ru_stime}), file=sys.stderr)\n"
    "sys.exit(r.returncode)\n"
)


def run_measured(cmd: list[str], log: Path) -> dict:
    """Run ``cmd`` (from the repository) through :data:`WRAPPER`; wall time, peak RSS, CPU time, exit code."""
    t0 = time.perf_counter()
    with open(log, "w") as fh:
        proc = subprocess.run([sys.executable, "-c", WRAPPER, *cmd], cwd=REPO, stdout=fh, stderr=subprocess.STDOUT)
    wall = time.perf_counter() - t0
    text = log.read_text()
    m = re.findall(r"^RUSAGE (.*)$", text, re.M)
    usage = json.loads(m[-1]) if m else {"maxrss_kb": 0, "cpu_s": float("nan")}
    return {"wall_s": wall, "rc": proc.returncode, "peak_rss_mb": usage["maxrss_kb"] / 1024.0,
            "cpu_s": usage["cpu_s"], "log": text}


def job_counts(log: str) -> dict[str, int]:
    """Jobs per rule from Snakemake's 'Job stats' table."""
    m = re.search(r"Job stats:\n(.*?)\n\n", log, re.S)
    out = {}
    for line in (m.group(1).splitlines()[2:] if m else []):
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit():
            out[parts[0]] = int(parts[1])
    return out


def bench_size(n: int, work: Path, cores: int, batch_size: int | None) -> dict:
    inputs, results = work / "inputs", work / "results"
    subprocess.run([sys.executable, "-m", "pipeline", "make-fleet", "--vehicles", str(n), "--out", str(inputs)],
                   cwd=REPO, check=True, capture_output=True)
    cfg = [f"inputs={inputs}", f"results={results}", f"fleets=[synthetic-{n}]"] + (
        [f"batch_size={batch_size}"] if batch_size else [])
    cmd = [sys.executable, "-m", "snakemake", "--cores", str(cores), "--config", *cfg]
    load0 = os.getloadavg()[0]
    full = run_measured(cmd, work / "run.log")
    load1 = os.getloadavg()[0]
    if full["rc"] != 0:
        raise SystemExit(f"workflow failed for {n} vehicles (log {work / 'run.log'}):\n{full['log'][-3000:]}")
    noop = run_measured(cmd, work / "noop.log")
    if noop["rc"] != 0 or "Nothing to be done" not in noop["log"]:
        raise SystemExit(f"the rerun for {n} vehicles was not a no-op (log {work / 'noop.log'})")
    jobs = job_counts(full["log"])
    return {"vehicles": n, "runs": n * RUNS_PER_VEHICLE, "jobs": jobs.get("total", 0),
            "simulate_jobs": jobs.get("simulate_batch", 0), "wall_s": full["wall_s"],
            "per_vehicle_s": full["wall_s"] / n, "noop_s": noop["wall_s"], "noop_cpu_s": noop["cpu_s"],
            "peak_rss_mb": max(full["peak_rss_mb"], noop["peak_rss_mb"]), "cpu_s": full["cpu_s"],
            "load": f"{load0:.1f}/{load1:.1f}"}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--vehicles", default="10,100,1000", help="fleet sizes, comma-separated (default: %(default)s)")
    p.add_argument("--cores", type=int, default=2, help="snakemake --cores (default: %(default)s)")
    p.add_argument("--batch-size", type=int, default=None, help="config batch_size (default: the config's)")
    p.add_argument("--keep", metavar="DIR", help="keep the fleets and results below DIR (default: a temporary "
                                                 "folder, removed)")
    a = p.parse_args(argv)
    sizes = [int(s) for s in a.vehicles.split(",") if s.strip()]
    base = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="hdv-fleet-bench-"))
    rows = []
    try:
        for n in sizes:
            work = base / f"fleet-{n}"
            if work.exists():
                shutil.rmtree(work)
            work.mkdir(parents=True)
            r = bench_size(n, work, a.cores, a.batch_size)
            rows.append(r)
            print(" ".join(f"{k}={v:.2f}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()), flush=True)
    finally:
        if not a.keep:
            shutil.rmtree(base, ignore_errors=True)
    for r0, r1 in zip(rows, rows[1:]):
        slope = (r1["wall_s"] - r0["wall_s"]) / (r1["vehicles"] - r0["vehicles"])
        cpu = (r1["cpu_s"] - r0["cpu_s"]) / (r1["vehicles"] - r0["vehicles"])
        print(f"growth {r0['vehicles']}->{r1['vehicles']} vehicles: {slope:.3f} s wall, {cpu:.3f} s CPU per added "
              "vehicle")
    return 0


if __name__ == "__main__":
    sys.exit(main())
