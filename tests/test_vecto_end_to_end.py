"""Imported VECTO engineering jobs run to completion through the workflow.

The generic Class 5 tractor and Class 2 rigid truck jobs of ``tests/data/vecto/generic`` are assembled with
the stand-ins their MANIFEST describes (``tests/vecto_jobs.py``), converted with ``import-vecto`` and simulated
with ``snakemake --config inputs=DIR results=OUT``.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from pipeline.provenance import read_artifact
from vecto_jobs import assemble_reference_job

REPO = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.workflow


@pytest.mark.parametrize("job_name", ["Class5_Tractor_4x2", "Class2_RigidTruck_4x2"])
def test_imported_job_runs_to_completion(vecto_ref, tmp_path, job_name):
    job = assemble_reference_job(vecto_ref, job_name, tmp_path / "job")
    inputs = tmp_path / "inputs"
    proc = subprocess.run([sys.executable, "-m", "pipeline", "import-vecto", str(job), "--to", str(inputs)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    results = tmp_path / "results"
    vehicles = sorted(p.stem for p in (inputs / "vehicles").glob("*.yaml"))
    # every vehicle of the job in the first simulation batch (config vehicle_batch_size 6)
    targets = [str(results / "simulation" / "batch-001")]
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "--cores", "2", "--config", f"inputs={inputs}", f"results={results}",
         "--", *targets],
        cwd=REPO, capture_output=True, text=True,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    for v in vehicles:
        summary, meta = read_artifact(results / "simulation" / "batch-001" / v / "summary.parquet")
        assert len(summary) >= 1
        assert (summary["fc_g_per_km"] > 0).all()
        # distance driven equals the cycle length; cycles read independently here
        for _, row in summary.iterrows():
            cyc = pd.read_csv(inputs / "cycles" / f"{row['mission']}.vdri", comment="#", skipinitialspace=True)
            cyc.columns = [c.strip() for c in cyc.columns]
            assert row["distance_km"] == pytest.approx(cyc["<s>"].iloc[-1] / 1000.0, rel=1e-3, abs=0.01)
        checks = meta["checks"]
        assert checks, "summary carries its checks"
