"""Evaluation speed: prints JSON with set-up times, and per strategy the planning time, trial rate and cost.

    .venv/bin/python benchmarks/bench_eval.py [--floors 20 --rooms 50 --places 4 --trials 100000]
    .venv/bin/python benchmarks/bench_eval.py --map default --robot-floor 3 --robot-xy 3.75,3.5
    .venv/bin/python benchmarks/bench_eval.py --map ../shared/data/knowrob/eng2.owl.in \
        --commonsense ../shared/data/knowrob/omics_locations_2011.rdf --robot-floor 7 --robot-xy 5.94,7.34

Without --map it generates a building (--floors x --rooms x --places, robot on the middle floor at
(3.0, 2.5)); `--map default` is the project's building, any other value a building YAML or KnowRob map.
A strategy's route from a fixed start is one fixed order, so an evaluation plans each strategy once
and then walks that order in every trial. Reported per strategy: `plan_seconds` (choosing the order
over all places; the median of --repeats plans), `trials_per_second` (sampled trials once planned,
through knowledge.evaluation's trial runner, one worker) and `replanning_trials_per_second` (plan + one
trial, the rate of the experience loop, which replans after every observation), plus the exact expected cost.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from knowledge.evaluation import Evaluator, default_truth, map_candidates, run_trials  # noqa: E402
from knowledge.generated import write_generated_building  # noqa: E402
from knowledge.path_cost import RobotLocation  # noqa: E402
from knowledge.predicates import KnowledgeBase  # noqa: E402
from knowledge.search_strategies import STRATEGY_NAMES, plan  # noqa: E402


def floats(text: str) -> tuple[float, float]:
    x, y = (float(part) for part in text.split(","))
    return x, y


def load(args: argparse.Namespace) -> tuple[KnowledgeBase, RobotLocation, float]:
    """The knowledge base the options name, the robot's start and the load time."""
    if args.map is None:
        with tempfile.TemporaryDirectory() as tmp:
            building = write_generated_building(Path(tmp) / "generated.yaml", args.floors, args.rooms, args.places,
                                                args.seed)
            started = time.perf_counter()
            kb = KnowledgeBase.load(building)
            load_seconds = time.perf_counter() - started
        floor = args.floors // 2 if args.robot_floor is None else args.robot_floor
        return kb, RobotLocation(floor, *(args.robot_xy or (3.0, 2.5))), load_seconds
    if args.robot_floor is None or args.robot_xy is None:
        sys.exit("error: --map needs --robot-floor and --robot-xy")
    started = time.perf_counter()
    kb = KnowledgeBase.load(None if args.map == "default" else args.map, args.commonsense)
    return kb, RobotLocation(args.robot_floor, *args.robot_xy), time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", help="'default' or a map file; without it a generated building")
    parser.add_argument("--commonsense", help="commonsense table for --map (default: the project's)")
    parser.add_argument("--robot-floor", type=int)
    parser.add_argument("--robot-xy", type=floats, metavar="X,Y")
    parser.add_argument("--floors", type=int, default=20)
    parser.add_argument("--rooms", type=int, default=50, help="rooms per floor")
    parser.add_argument("--places", type=int, default=4, help="places per room")
    parser.add_argument("--trials", type=int, default=100_000)
    parser.add_argument("--object", default="Cup")
    parser.add_argument("--strategies", default=",".join(STRATEGY_NAMES), help="comma-separated (default: all)")
    parser.add_argument("--repeats", type=int, default=1, help="plans per strategy (the median is reported)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    kb, robot, load_seconds = load(args)
    started = time.perf_counter()
    candidates = map_candidates(kb)
    places = len(candidates.cost)  # the place-to-place matrix (computed on first use)
    matrix_seconds = time.perf_counter() - started
    evaluator = Evaluator.build(kb, args.object, robot, candidates)
    truth = default_truth(evaluator)
    strategies = {}
    for name in args.strategies.split(","):
        timings = []
        for _ in range(args.repeats):
            started = time.perf_counter()
            route = plan(name, evaluator.problem)
            timings.append(time.perf_counter() - started)
        plan_seconds = statistics.median(timings)
        started = time.perf_counter()
        run_trials({name: route}, truth, args.trials, args.seed)
        walk_seconds = time.perf_counter() - started
        strategies[name] = {
            "plan_seconds": round(plan_seconds, 4),
            "trials_per_second": round(args.trials / walk_seconds),
            "replanning_trials_per_second": round(1.0 / (plan_seconds + walk_seconds / args.trials), 3),
            "expected_cost": round(route.expected_cost, 2),
        }
    print(json.dumps({
        "building": kb.map.name, "candidates": places, "places": evaluator.problem.size, "rooms": len(kb.map.rooms),
        "object": evaluator.concept, "robot": vars(robot), "trials": args.trials,
        "load_seconds": round(load_seconds, 3), "cost_matrix_seconds": round(matrix_seconds, 3),
        "strategies": strategies,
    }, indent=2))


if __name__ == "__main__":
    main()
