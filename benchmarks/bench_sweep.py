"""Throughput of the placement sweep: missions per hour with 1 and with 2 workers, on the same samples.

    DRAKE_ALLOW_NETWORK=none .venv/bin/python benchmarks/bench_sweep.py [--object Cup] [--samples 4]
        [--seed 0] [--order oracle] [--max-sim-time 600] [--workers 1,2]

Runs `python -m executive sweep` once per worker count into a temporary directory (the same seed, so
the same missions) and prints sweep.json's figures as JSON: missions_per_hour, wall time, delivery rate
and outcome counts. The oracle order and the budget (simulated seconds per mission) by default keep
each mission to going for the object and delivering it, so that the figure measures the simulation's
throughput more than how long a failed search of the whole building takes.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", default="Cup")
    parser.add_argument("--samples", type=int, default=4)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--order", default="oracle")
    parser.add_argument("--max-sim-time", default="600")
    parser.add_argument("--workers", default="1,2", help="comma-separated worker counts (default 1,2)")
    args = parser.parse_args()
    results = {}
    for workers in (int(w) for w in args.workers.split(",")):
        with tempfile.TemporaryDirectory() as out:
            subprocess.run([sys.executable, "-m", "executive", "sweep", "--object", args.object, "--samples",
                            str(args.samples), "--seed", str(args.seed), "--order", args.order,
                            "--max-sim-time", args.max_sim_time, "--workers",
                            str(workers), "--out", out], cwd=ROOT, check=True, capture_output=True)
            summary = json.loads((Path(out) / "sweep.json").read_text())
        results[f"workers_{workers}"] = {key: summary[key] for key in
                                         ("missions_per_hour", "wall_time", "samples", "delivery_rate", "outcomes")}
    print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
