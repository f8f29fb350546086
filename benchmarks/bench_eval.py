"""Evaluation speed on a generated building: prints JSON with set-up times and trials per second per strategy.

    .venv/bin/python benchmarks/bench_eval.py [--floors 20 --rooms 50 --places 4 --trials 100000]

A strategy's route from a fixed start is one fixed order, so an evaluation plans each strategy once
and then walks that order in every trial. Reported per strategy: `plan_seconds` (choosing the order
over all places), `trials_per_second` (sampled trials once planned, through knowledge.evaluation's
trial runner, one worker) and `replanning_trials_per_second` (plan + one trial, the rate of the
experience loop, which replans after every observation), plus the exact expected cost.
"""
from __future__ import annotations

import argparse
import json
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--floors", type=int, default=20)
    parser.add_argument("--rooms", type=int, default=50, help="rooms per floor")
    parser.add_argument("--places", type=int, default=4, help="places per room")
    parser.add_argument("--trials", type=int, default=100_000)
    parser.add_argument("--object", default="Cup")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        building = write_generated_building(Path(tmp) / "generated.yaml", args.floors, args.rooms, args.places,
                                            args.seed)
        started = time.perf_counter()
        kb = KnowledgeBase.load(building)
        load_seconds = time.perf_counter() - started
    started = time.perf_counter()
    candidates = map_candidates(kb)
    matrix_seconds = time.perf_counter() - started
    robot = RobotLocation(args.floors // 2, 3.0, 2.5)
    evaluator = Evaluator.build(kb, args.object, robot, candidates)
    truth = default_truth(evaluator)
    strategies = {}
    for name in STRATEGY_NAMES:
        started = time.perf_counter()
        route = plan(name, evaluator.problem)
        plan_seconds = time.perf_counter() - started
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
        "building": kb.map.name, "places": evaluator.problem.size, "rooms": len(kb.map.rooms),
        "object": evaluator.concept, "robot": vars(robot), "trials": args.trials,
        "load_seconds": round(load_seconds, 3), "cost_matrix_seconds": round(matrix_seconds, 3),
        "strategies": strategies,
    }, indent=2))


if __name__ == "__main__":
    main()
