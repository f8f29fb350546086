"""Wall time of whole missions in the Drake simulation, and where it goes: prints JSON per scenario.

    DRAKE_ALLOW_NETWORK=none .venv/bin/python benchmarks/bench_missions.py [--profile] [--transit MODE] [SCENARIO.yaml ...]
    DRAKE_ALLOW_NETWORK=none .venv/bin/python benchmarks/bench_missions.py --profile --object Cup --samples 4 \
        [--seed 0] [--map FILE] [--order NAME] [--transit MODE]

Default: scenarios/cup_mission.yaml and scenarios/sandwich_mission.yaml. Each runs once through
executive.mission.runner.run_mission into a temporary directory (world building, tree dumps and the report
included); reported: success, wall time, simulated time, their ratio, ticks, travel and elevator rides. With
`--object`, the first `--samples` samples of the sweep with those options (executive/batch/sweep.py: the same
draws, scenarios and mission function as `sweep`) run one after another in this process instead. `--transit`:
how the simulation runs drives and rides (`run --transit`; default kinematic).

`--profile` adds each mission's wall time by component (executive/contract/profile.py: mission set-up, world
building, physics per activity, rendering, detection, view planning, inverse kinematics, path planning,
occupancy grids, tree ticking, writing outputs, other), from the explicit timers of the runner and of the robot's
parts, and the components summed over all missions with each one's share.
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

from executive.commands.simulation_options import add_simulation_arguments  # noqa: E402
from executive.contract.profile import summed  # noqa: E402
from executive.mission.runner import run_mission  # noqa: E402
from executive.mission.scenario import load_scenario  # noqa: E402


def _scenario_missions(paths: list[Path], transit: str) -> dict[str, dict]:
    results = {}
    for path in paths:
        with tempfile.TemporaryDirectory() as out:
            started = time.perf_counter()
            report = run_mission(load_scenario(path), Path(out), progress=False, transit=transit)
            wall = time.perf_counter() - started
        results[path.stem] = {"success": report.success, "wall_time_s": round(wall, 2),
                              "sim_time_s": report.sim_time, "sim_per_wall": round(report.sim_time / wall, 2),
                              "ticks": report.ticks, "travel_distance_m": report.travel_distance,
                              "elevator_rides": report.elevator_rides,
                              "failure": str(report.failure) if report.failure else None,
                              "wall_profile": report.wall_profile}
    return results


def _sweep_missions(args: argparse.Namespace) -> dict[str, dict]:
    from executive.batch.sweep import sample_tasks
    from executive.commands.sweep import settings_from

    results = {}
    with tempfile.TemporaryDirectory() as out:
        options = argparse.Namespace(object=args.object, samples=args.samples, seed=args.seed, map=args.map,
                                     commonsense=None, workers=None, strategy=None, order=args.order, greedy=None,
                                     max_sim_time=None, ray=None, out=Path(out) / "sweep", search_insides=False,
                                     logo=None, clutter=0, transit=args.transit)
        settings, kb, sampler = settings_from(options)
        for task in sample_tasks(settings, kb.map, sampler):
            scenario = Path(out) / f"{task.key}.yaml"
            scenario.write_text(task.scenario, encoding="utf-8")
            started = time.perf_counter()
            figures = task.mission(scenario, Path(out) / task.key)
            results[task.key] = {"outcome": figures["outcome"], "wall_time_s": round(time.perf_counter() - started, 2),
                                 "sim_time_s": figures["sim_time"], "travel_distance_m": figures["travel_distance"],
                                 "wall_profile": figures["wall_profile"]}
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=Path,
                        default=[ROOT / "scenarios" / "cup_mission.yaml", ROOT / "scenarios" / "sandwich_mission.yaml"])
    parser.add_argument("--profile", action="store_true", help="each mission's wall time by component, and summed")
    parser.add_argument("--object", help="run the first --samples samples of a sweep of this class instead")
    parser.add_argument("--samples", type=int, default=4)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--map", type=Path, default=None, help="the sweep's building (default: the project's)")
    parser.add_argument("--order", default=None, help="the sweep's visiting order")
    add_simulation_arguments(parser)
    args = parser.parse_args()
    started = time.perf_counter()
    results = _sweep_missions(args) if args.object else _scenario_missions(args.scenarios, args.transit)
    wall = time.perf_counter() - started
    profiles = [mission.pop("wall_profile") for mission in results.values()]
    output: dict = {"transit": args.transit, "missions": results, "wall_time_s": round(wall, 2),
                    "missions_per_hour": round(len(results) / wall * 3600, 1)}
    if args.profile:
        for mission, profile in zip(results.values(), profiles):
            mission["wall_profile"] = profile
        total = summed(profiles)
        whole = sum(total.values())
        output["wall_profile_summed"] = {name: {"s": seconds, "share": round(seconds / whole, 4)}
                                         for name, seconds in total.items()}
    print(json.dumps(output, indent=2))


if __name__ == "__main__":
    main()
