"""Throughput of the placement sweep: missions per hour on local worker processes and on Ray, on the same samples.

    DRAKE_ALLOW_NETWORK=none .venv/bin/python benchmarks/bench_sweep.py [--object Cup] [--samples 20]
        [--seed 0] [--order oracle] [--max-sim-time 120] [--backends local:1,local:2,ray:2]

Runs `python -m executive sweep` once per backend into a temporary directory (the same seed, so the same
missions): `local:N` is `--workers N`, `ray:N` is `--ray auto --workers N` (a local Ray instance with N
CPUs, started by the sweep). Prints sweep.json's figures per backend as JSON: missions_per_hour and
wall_time (the campaign's: from its first mission on, so without Python's start-up, the draws and Ray's
start), seconds per mission and their ratio to the first backend's (Ray's per-mission overhead with
`--backends local:1,ray:1`), the command's whole elapsed time beside it, delivery rate and outcome counts, whether the
results equal the first backend's (wall times aside), and the machine's load average before and after each run (the
machine is shared: the figures are only comparable within one session). The oracle order and the budget
(simulated seconds per mission) by default keep each mission to going for the object, so that the
figure measures the simulation's throughput more than how long a failed search of the whole building takes.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TIMES = ("wall_time", "wall_profile")  # the figures of a result that depend on when it ran


def backend_options(backend: str) -> list[str]:
    kind, _, count = backend.partition(":")
    if kind == "local":
        return ["--workers", count or "1"]
    if kind == "ray":
        return ["--ray", "auto", *(["--workers", count] if count else [])]
    raise SystemExit(f"--backends: unknown backend {backend!r} (local:N or ray:N)")


def comparable(results: list[dict]) -> list[dict]:
    return [{**{k: v for k, v in r.items() if k not in TIMES}, "run_dir": Path(r["run_dir"]).name} for r in results]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", default="Cup")
    parser.add_argument("--samples", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--order", default="oracle")
    parser.add_argument("--max-sim-time", default="120")
    parser.add_argument("--backends", default="local:1,local:2,ray:2",
                        help="comma-separated backends: local:N (N worker processes), ray:N (a local Ray instance "
                             "with N CPUs); default local:1,local:2,ray:2")
    args = parser.parse_args()
    figures: dict[str, dict] = {}
    first: list[dict] | None = None
    first_per_mission = 0.0  # s of campaign wall time per mission on the first backend (the overhead's measure)
    for backend in args.backends.split(","):
        load_before, started = os.getloadavg(), time.monotonic()
        with tempfile.TemporaryDirectory() as out:
            subprocess.run([sys.executable, "-m", "executive", "sweep", "--object", args.object, "--samples",
                            str(args.samples), "--seed", str(args.seed), "--order", args.order,
                            "--max-sim-time", args.max_sim_time, *backend_options(backend), "--out", out],
                           cwd=ROOT, check=True, capture_output=True)
            elapsed = time.monotonic() - started
            summary = json.loads((Path(out) / "sweep.json").read_text())
        results = comparable(summary["results"])
        first = first if first is not None else results
        per_mission = summary["wall_time"] / summary["samples"]
        first_per_mission = first_per_mission if figures else per_mission
        figures[backend] = {**{key: summary[key] for key in ("missions_per_hour", "wall_time", "samples",
                                                            "delivery_rate", "outcomes", "backends")},
                            "seconds_per_mission": round(per_mission, 2),
                            "per_mission_vs_first": round(per_mission / first_per_mission, 3),
                            "command_elapsed": round(elapsed, 1), "same_results_as_first": results == first,
                            "load_average_before_after": [round(load_before[0], 2), round(os.getloadavg()[0], 2)]}
    print(json.dumps({"max_sim_time": float(args.max_sim_time), "cpus": os.cpu_count(), **figures}, indent=2))


if __name__ == "__main__":
    main()
