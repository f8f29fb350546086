"""Wall time of whole missions in the Drake simulation: prints JSON per scenario.

    DRAKE_ALLOW_NETWORK=none .venv/bin/python benchmarks/bench_missions.py [SCENARIO.yaml ...]

Default: scenarios/cup_mission.yaml and scenarios/sandwich_mission.yaml. Each runs once through
executive.mission.runner.run_mission into a temporary directory (world building, tree dumps and the report
included); reported: success, wall time, simulated time, their ratio, ticks, travel and elevator rides.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from executive.mission.runner import run_mission  # noqa: E402
from executive.mission.scenario import load_scenario  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=Path,
                        default=[ROOT / "scenarios" / "cup_mission.yaml", ROOT / "scenarios" / "sandwich_mission.yaml"])
    args = parser.parse_args()
    results = {}
    for path in args.scenarios:
        with tempfile.TemporaryDirectory() as out:
            started = time.perf_counter()
            report = run_mission(load_scenario(path), Path(out), progress=False)
            wall = time.perf_counter() - started
        results[path.stem] = {"success": report.success, "wall_time_s": round(wall, 2),
                              "sim_time_s": report.sim_time, "sim_per_wall": round(report.sim_time / wall, 2),
                              "ticks": report.ticks, "travel_distance_m": report.travel_distance,
                              "elevator_rides": report.elevator_rides, "failure": str(report.failure) if report.failure else None}
    print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
