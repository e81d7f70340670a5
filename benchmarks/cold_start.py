"""Cold-start benchmark: compiling the simulation loop, and the whole example workflow on a fresh copy.

The install compiles the simulation loop ahead of time (``setup.py``, :mod:`pipeline.sim.aot`); without that
extension the first run compiles it just in time.  This script copies the repository's files (tracked and
untracked-but-not-ignored, i.e. what a clone of the current work tree would hold: no ``__pycache__``, no
numba cache, no extension, no ``results/``) into a temporary folder and measures there, in that order:

``compile-kernel``     ``python -m pipeline compile-kernel`` forced to the just-in-time loop with an empty
                       cache (cold: compiles) and again (warm: loads the cache); the install's compile step
                       (``setup.py build_ext --inplace``); ``compile-kernel`` with its extension;
``workflow``           on a second fresh copy, the install's compile step, then ``snakemake --cores N`` of the
                       bundled example (cold: no numba cache, no results), then once more after deleting
                       ``results/`` and ``.snakemake/`` (warm); with the workflow's fork server
                       (``worker=true``, the default; :mod:`pipeline.worker`), without it, or both.  With
                       the worker the jobs run as the server's children: their CPU time is read from the
                       server's statistics (``HDV_CO2_WORKER_STATS``) after it is stopped, and the per-job
                       benchmark files time only each job's wall clock.

Wall and CPU time (user + system of all child processes) are printed for each, with the slowest jobs of the
cold workflow run from ``results/benchmarks/`` and the load average, since the machine may be shared:

    compile-kernel just-in-time cold_wall_s=<x> cold_cpu_s=<y> warm_wall_s=<x> warm_cpu_s=<y>
    install-build-ext wall_s=<x> cpu_s=<y>
    compile-kernel ahead-of-time wall_s=<x> cpu_s=<y>
    workflow cores=<n> worker=on|off jobs=<n> cold_wall_s=<x> cold_cpu_s=<y> warm_wall_s=<x> warm_cpu_s=<y> ...
    job <rule/wildcards> wall_s=<x> [cpu_s=<y>]
    served <subcommand> jobs=<n> cpu_s=<sum> max_cpu_s=<x>      (worker on: the cold run's jobs by subcommand)
    timeline first_job_s=<t> lab_s=<a>-<b> simulate_s=<a>-<b> report_s=<a>-<b> ... end_s=<t>   (worker on)

    python benchmarks/cold_start.py [--cores 2] [--repeat 1] [--only compile|workflow] [--worker on|off|both]
                                    [--keep]

The warm long-haul run time of the loop itself is measured by ``benchmarks/simulate.py``.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
WORKER_STATS_ENV = "HDV_CO2_WORKER_STATS"  # pipeline.worker.STATS_ENV (not imported: the copy is measured)


def fresh_copy(dest: Path) -> Path:
    """The files of a clone of the work tree (tracked + untracked-not-ignored, as they are now) in ``dest``."""
    out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=REPO,
                         check=True, capture_output=True).stdout
    for rel in filter(None, out.decode().split("\0")):
        src = REPO / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    return dest


def _env(copy: Path, **extra) -> dict:
    env = dict(os.environ, **extra)
    env.pop("NUMBA_CACHE_DIR", None)  # numba's default: __pycache__ next to the copy's sources
    env.pop("NUMBA_DISABLE_JIT", None)
    env["PYTHONPATH"] = str(copy) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def timed(cmd: list[str], cwd: Path, **env) -> tuple[float, float]:
    """Run ``cmd`` to completion; (wall, CPU = user + system of the child processes) in seconds."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, env=_env(cwd, **env), capture_output=True, text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def job_times(results: Path) -> list[tuple[str, float, float]]:
    """(job, wall, CPU) of every Snakemake benchmark file below ``results/benchmarks``."""
    rows = []
    for f in sorted((results / "benchmarks").rglob("*.tsv")):
        head, last = f.read_text().strip().splitlines()[0].split("\t"), f.read_text().strip().splitlines()[-1]
        rec = dict(zip(head, last.split("\t")))
        rows.append((str(f.relative_to(results / "benchmarks").with_suffix("")), float(rec["s"]),
                     float(rec.get("cpu_time", "nan"))))
    return rows


def build_extension(copy: Path) -> str:
    """The install's compile step in ``copy``: ``setup.py build_ext --inplace`` (what ``pip install -e .`` runs,
    here without pip's isolated build environment)."""
    w, c = timed([sys.executable, "setup.py", "-q", "build_ext", "--inplace"], copy)
    if not list((copy / "pipeline" / "sim").glob("_kernel_aot*")):
        raise SystemExit("setup.py build_ext did not build pipeline.sim._kernel_aot")
    return f"install-build-ext wall_s={w:.1f} cpu_s={c:.1f}"


def bench_compile(tmp: Path) -> list[str]:
    copy = fresh_copy(tmp / "compile")
    cmd = [sys.executable, "-m", "pipeline", "compile-kernel", "--out", str(tmp / "kernel.json")]
    cw, cc = timed(cmd, copy, HDV_CO2_KERNEL="jit")
    ww, wc = timed(cmd, copy, HDV_CO2_KERNEL="jit")
    lines = [f"compile-kernel just-in-time cold_wall_s={cw:.1f} cold_cpu_s={cc:.1f} warm_wall_s={ww:.1f} "
             f"warm_cpu_s={wc:.1f}", build_extension(copy)]
    aw, ac = timed(cmd, copy)
    lines.append(f"compile-kernel ahead-of-time wall_s={aw:.1f} cpu_s={ac:.1f}")
    return lines


def stop_worker(copy: Path, stats: Path) -> tuple[int, float, list]:
    """Stop the copy's worker server and read its statistics: (jobs it ran, their CPU + its own) - the jobs'
    CPU time is the server's children's, not Snakemake's."""
    env = dict(_env(copy), **{WORKER_STATS_ENV: str(stats)})
    subprocess.run([sys.executable, "-m", "pipeline.worker", "stop"], cwd=copy, env=env, capture_output=True)
    for _ in range(300):
        if stats.exists():
            rec = json.loads(stats.read_text())
            stats.unlink()
            return int(rec["jobs"]), float(rec["jobs_cpu_s"]) + float(rec["server_cpu_s"]), rec["job_list"]
        time.sleep(0.1)
    return 0, 0.0, []


def run_workflow(copy: Path, cores: int, worker: bool, stats: Path) -> tuple[float, float, int, list]:
    """One ``snakemake --cores N`` of the example in ``copy``: (wall, CPU of every process, jobs the worker ran,
    the worker's list of jobs with their CPU time)."""
    cmd = [sys.executable, "-m", "snakemake", "--cores", str(cores), "--quiet", "all",
           "--config", f"worker={str(worker).lower()}"]
    t0 = time.time()
    wall, cpu = timed(cmd, copy, **({WORKER_STATS_ENV: str(stats)} if worker else {}))
    served, served_jobs = 0, []
    if worker:
        served, worker_cpu, served_jobs = stop_worker(copy, stats)
        cpu += worker_cpu
        for job in served_jobs:  # seconds since Snakemake started
            job["start"], job["end"] = job["start"] - t0, job["end"] - t0
    return wall, cpu, served, served_jobs


#: Stages of the timeline: subcommand -> stage (the rest: lab).
STAGES = {"simulate-batch": "simulate", "report": "report", "compare": "compare"}


def timeline(jobs: list, wall: float) -> str:
    """When the served jobs of each stage ran (seconds since Snakemake started) and the cores' idle share: the
    run's critical path at a glance."""
    if not jobs or "start" not in jobs[0]:
        return "timeline (no job times)"
    spans: dict[str, list[float]] = {}
    for job in jobs:
        stage = STAGES.get(job["argv"][0] if job["argv"] else "", "lab")
        lo, hi = spans.get(stage, [job["start"], job["end"]])
        spans[stage] = [min(lo, job["start"]), max(hi, job["end"])]
    first = min(j["start"] for j in jobs)
    parts = [f"first_job_s={first:.1f}"]
    parts += [f"{stage}_s={lo:.1f}-{hi:.1f}" for stage, (lo, hi) in sorted(spans.items(), key=lambda kv: kv[1][0])]
    busy = sum(j["end"] - j["start"] for j in jobs)
    parts.append(f"end_s={wall:.1f} served_busy_s={busy:.1f}")
    return "timeline " + " ".join(parts)


def bench_workflow(tmp: Path, cores: int, worker: bool) -> list[str]:
    copy = fresh_copy(tmp / f"workflow-{'worker' if worker else 'processes'}")
    build_line = build_extension(copy)
    stats = tmp / "worker-stats.json"
    cw, cc, cs, cold_jobs = run_workflow(copy, cores, worker, stats)
    jobs = job_times(copy / "results")
    n_jobs = sum(1 for _ in (copy / "results" / "logs").rglob("*.log"))
    shutil.rmtree(copy / "results")
    shutil.rmtree(copy / ".snakemake", ignore_errors=True)
    ww, wc, ws, _ = run_workflow(copy, cores, worker, stats)
    lines = [build_line, f"workflow cores={cores} worker={'on' if worker else 'off'} jobs={n_jobs} "
             f"cold_wall_s={cw:.1f} cold_cpu_s={cc:.1f} warm_wall_s={ww:.1f} warm_cpu_s={wc:.1f}"
             + (f" served_cold={cs} served_warm={ws}" if worker else "")]
    for name, wall, cpu in sorted(jobs, key=lambda r: -r[1])[:6]:
        lines.append(f"job {name} wall_s={wall:.1f}" + ("" if worker else f" cpu_s={cpu:.1f}"))
    by_command: dict[str, list[float]] = {}
    for job in cold_jobs:
        by_command.setdefault(job["argv"][0] if job["argv"] else "?", []).append(float(job["cpu_s"]))
    for name, cpus in sorted(by_command.items(), key=lambda kv: -sum(kv[1])):
        lines.append(f"served {name} jobs={len(cpus)} cpu_s={sum(cpus):.1f} max_cpu_s={max(cpus):.1f}")
    if worker:
        lines.append(timeline(cold_jobs, cw))
    return lines


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cores", type=int, default=2)
    p.add_argument("--repeat", type=int, default=1, help="repeat each measurement (fresh copies each time)")
    p.add_argument("--only", choices=("compile", "workflow"))
    p.add_argument("--worker", choices=("on", "off", "both"), default="on",
                   help="the workflow's fork server (config worker): on (the default config), off, or both")
    p.add_argument("--keep", action="store_true", help="keep the temporary copies (path printed)")
    a = p.parse_args(argv)
    for _ in range(a.repeat):
        tmp = Path(tempfile.mkdtemp(prefix="hdv-cold-"))
        try:
            print(f"# load average before: {' '.join(f'{x:.1f}' for x in os.getloadavg())}; "
                  f"{os.cpu_count()} CPUs; copy in {tmp}", file=sys.stderr)
            lines = []
            if a.only in (None, "compile"):
                lines += bench_compile(tmp)
            if a.only in (None, "workflow"):
                for worker in {"on": (True,), "off": (False,), "both": (True, False)}[a.worker]:
                    lines += bench_workflow(tmp, a.cores, worker)
            for line in lines:
                print(line, flush=True)
            print(f"# load average after: {' '.join(f'{x:.1f}' for x in os.getloadavg())}", file=sys.stderr)
        finally:
            if not a.keep:
                shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
