"""Summary values of the bundled example and the synthetic runs, to compare two versions of the simulation.

    python benchmarks/result_digest.py --out before.json          # on the old version
    python benchmarks/result_digest.py --compare before.json      # on the new one: largest relative change

Every numeric summary value of every (mission, loading) of the example vehicle (lab artifacts built in a
temporary folder) and of the synthetic powertrain (:mod:`pipeline.sim.synthetic`), plus the sum of every
modal column, is written; ``--compare`` prints the largest relative deviation per key group and fails
(exit 1) beyond ``--rtol`` (default 1e-9).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from pathlib import Path


def _numeric(d: dict) -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, bool):
            out[k] = float(v)
        elif isinstance(v, (int, float)):
            out[k] = float(v)
    return out


def digest(inputs_dir: Path) -> dict:
    import numpy as np

    from pipeline.sim.core import simulate_vehicle
    from pipeline.sim.synthetic import synthetic_cycle, synthetic_inputs

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from simulate import build_example_inputs

    res = {}
    with tempfile.TemporaryDirectory() as tmp:
        files = sorted((inputs_dir / "vehicles").glob("*.yaml"))
        vid = "tractor-4x2" if (inputs_dir / "vehicles" / "tractor-4x2.yaml").is_file() else files[0].stem
        inp = build_example_inputs(inputs_dir, vid, Path(tmp))
        runs = [("example", r) for r in simulate_vehicle(inp)]
    syn = synthetic_inputs({c: synthetic_cycle(c) for c in ("long-haul", "regional-delivery")})
    runs += [("synthetic", r) for r in simulate_vehicle(syn)]
    for src, r in runs:
        key = f"{src}.{r.summary['mission']}.{r.summary['loading']}"
        vals = _numeric(r.summary)
        df = r.modal_frame()
        for c in df.columns:
            if df[c].dtype.kind in "fiub":
                vals[f"modal_sum.{c}"] = float(np.sum(df[c].to_numpy(float)))
        vals["n_steps"] = float(len(df))
        res[key] = vals
    return res


def compare(a: dict, b: dict, rtol: float) -> int:
    worst = []
    missing = []
    for run, va in a.items():
        vb = b.get(run)
        if vb is None:
            missing.append(run)
            continue
        for k, x in va.items():
            if k not in vb:
                missing.append(f"{run}:{k}")
                continue
            y = vb[k]
            if math.isnan(x) and math.isnan(y):
                continue
            d = abs(x - y) / max(abs(x), 1e-12) if abs(x) > 1e-9 else abs(x - y)
            worst.append((d, run, k, x, y))
    worst.sort(reverse=True)
    for d, run, k, x, y in worst[:10]:
        print(f"{d:.3e}  {run}  {k}  {x!r} -> {y!r}")
    if missing:
        print("missing in the new results:", missing[:20])
    bad = [w for w in worst if w[0] > rtol]
    print(f"{len(worst)} values compared, largest relative change {worst[0][0] if worst else 0:.3e}, "
          f"{len(bad)} above {rtol:g}")
    return 1 if bad or missing else 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--inputs", default="inputs")
    p.add_argument("--out")
    p.add_argument("--compare")
    p.add_argument("--rtol", type=float, default=1e-9)
    a = p.parse_args(argv)
    d = digest(Path(a.inputs))
    if a.out:
        Path(a.out).write_text(json.dumps(d, indent=1, sort_keys=True))
    if a.compare:
        return compare(json.loads(Path(a.compare).read_text()), d, a.rtol)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
