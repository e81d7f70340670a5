"""A mission on which no driver decision advances time ends with a clear error, never a hang.

Known case: the example city bus with VECTO's bus standstill acceleration limit of 0.2 m/s² on ``Urban.vdri``,
whose first stop lies on a -7 % gradient (the bundled bus declares 1.1 m/s² at 0 km/h for that reason,
``inputs/README.md``).  The run goes in a subprocess with a timeout, so a hang fails the test instead of
stalling the suite.
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]

SCRIPT = textwrap.dedent("""
    import sys
    from pathlib import Path
    sys.path.insert(0, {bench!r})
    from simulate import build_example_inputs
    from pipeline.sim.core import simulate_vehicle
    from pipeline.sim.mission import SimulationError
    inputs = build_example_inputs(Path({inputs!r}), "citybus-12m", Path({work!r}))
    try:
        list(simulate_vehicle(inputs))
    except SimulationError as err:
        print("SimulationError:", err)
        raise SystemExit(3)
    print("completed")
""")


def test_launch_that_cannot_advance_stops_with_a_message(tmp_path):
    inputs = tmp_path / "inputs"
    shutil.copytree(REPO / "inputs", inputs, ignore=shutil.ignore_patterns("fleets"))
    path = inputs / "vehicles" / "citybus-12m.yaml"
    vehicle = yaml.safe_load(path.read_text())
    limits = vehicle["driver"]["acceleration_limits"]
    assert limits[0][0] == 0.0
    limits[0][1] = 0.2                       # VECTO's bus table at standstill
    path.write_text(yaml.safe_dump(vehicle, sort_keys=False))
    script = SCRIPT.format(bench=str(REPO / "benchmarks"), inputs=str(inputs), work=str(tmp_path / "lab"))
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300, cwd=REPO)
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert "makes no progress at 0.0 m" in proc.stdout and "acceleration_limits" in proc.stdout, proc.stdout
    assert "Traceback" not in proc.stderr, proc.stderr
