"""`eval`: which search strategy finds an object fastest in a building, over sampled trials.

Every strategy searches the same trials; figures per strategy: success rate within a travel budget,
mean and median travel cost until found, mean places visited, mean cost over the oracle's, and the
exact expected cost of its order under the belief. With --learn N it instead runs N missions of the
experience loop (plan, find, record) and prints, after 0..N missions, each strategy's exact expected cost
under the truth, that of the optimal order planned on the truth itself, and their ratio, the regret; with
--moving the building's objects move between those missions (knowledge/moving_world.py) and each mission asks
for one of them, so what the robot knows of them goes stale: the unified belief (`belief`) and the paper's
try-in-order then differ.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import sys
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
from tqdm import tqdm

from executive.cli import SUBCOMMANDS
from executive.commands.campaign_options import add_campaign_arguments, check_ray_address, compared_options
from executive.commands.knowledge_options import INPUT_ERRORS, add_knowledge_arguments, finite_float, load_knowledge
from executive.commands.simulation_options import add_simulation_arguments
from executive.errors import InputError
from knowledge.evaluation import (EXPERIENCE_HALF_WEIGHT, LEARNING_STRATEGIES, LEARNING_STRATEGY_NAMES,
                                  MOVING_STRATEGIES, REGRET_WINDOW, TRUTH_BELIEF, Evaluation, EvaluationError,
                                  Evaluator, LearningPoint, StrategyResult, TruthFormatError, evaluate,
                                  learning_curve, pooled_regret, resolve_truth)
from knowledge.moving_world import DEFAULT_INTERVAL, DEFAULT_OBJECTS, HOUR, MovingWorld, moving_rate
from knowledge.search_strategies import ORACLE, STRATEGY_NAMES, ProblemError

EVAL_ERRORS = (*INPUT_ERRORS, TruthFormatError, EvaluationError, ProblemError)
LEARNING_BLOCK = 10  # missions per row of the learning table


def add_problem_arguments(parser: argparse.ArgumentParser) -> None:
    """The options that define a search problem: map, knowledge sources, object, robot, truth."""
    add_knowledge_arguments(parser)
    parser.add_argument("--truth", metavar="FILE", help=f"where objects really are: YAML or CSV of place or room "
                                                        f"weights, or '{TRUTH_BELIEF}' for the belief itself; "
                                                        f"default: derived from the map, unlike commonsense")
    parser.add_argument("--seed", type=int, default=0, help="seed of the trials' draws (default 0)")


def add_strategies_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--strategies", type=_names, default=list(STRATEGY_NAMES), metavar="A,B,...",
                        help=f"strategies to compare (default all: {','.join(STRATEGY_NAMES)}; "
                             f"--learn: {','.join(LEARNING_STRATEGIES)}, the first searches the missions; "
                             f"--learn --moving: {','.join(MOVING_STRATEGIES)}; only --learn knows "
                             f"{','.join(n for n in LEARNING_STRATEGY_NAMES if n not in STRATEGY_NAMES)})")


def add_trial_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--trials", type=int, default=1000, metavar="K", help="number of trials (default 1000)")
    add_strategies_argument(parser)
    parser.add_argument("--budget", type=finite_float, metavar="COST",
                        help="travel budget of the success rate (default 3 x the oracle's mean cost)")
    parser.add_argument("--inspection", choices=("counted", "ignored"), default="counted",
                        help="whether the strategies plan with the cost of opening and closing containers "
                             "(default counted); the trials always count it")
    parser.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1), metavar="N",
                        help="worker processes for planning, trials and simulated missions (figures do not depend on it)")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("eval", help=SUBCOMMANDS["eval"],
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_problem_arguments(parser)
    add_trial_arguments(parser)
    parser.add_argument("--learn", type=int, metavar="N", help="run N missions of the experience loop instead (needs --experience FILE)")
    parser.add_argument("--half-weight", type=int, default=EXPERIENCE_HALF_WEIGHT, metavar="N",
                        help="observations at which experience gets weight 1/2 in --learn (default %(default)s)")
    add_moving_arguments(parser)
    parser.add_argument("--sim", type=int, metavar="K2",
                        help="also run the first K2 trials as missions in the Drake simulation, each evaluated "
                             "strategy the mission tree executes (all but oracle) with its own visiting order")
    parser.add_argument("--sim-out", type=Path, default=Path("eval-sim"), metavar="DIR",
                        help="where the simulated missions write their scenarios and reports (default %(default)s)")
    add_campaign_arguments(parser, "--sim-out")
    add_simulation_arguments(parser)
    parser.add_argument("--format", choices=("table", "json"), default="table")
    parser.set_defaults(func=run)


def add_moving_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of a learning loop whose objects move (`eval --learn`, `plot learning`)."""
    parser.add_argument("--moving", action="store_true",
                        help="--learn in a building whose objects move between missions, each mission asking for "
                             "one of them (knowledge/moving_world.py: per-class rates, seeded by --seed)")
    parser.add_argument("--objects", type=int, metavar="N",
                        help=f"--moving: objects of the class in the building (default {DEFAULT_OBJECTS})")
    parser.add_argument("--mission-interval", type=finite_float, metavar="HOURS",
                        help=f"--moving: mean time between missions (default {DEFAULT_INTERVAL:g} h)")


def _names(text: str) -> list[str]:
    names = [part.strip() for part in text.split(",") if part.strip()]
    known = list(dict.fromkeys((*STRATEGY_NAMES, *LEARNING_STRATEGY_NAMES)))
    unknown = [name for name in names if name not in known]
    if unknown or not names:
        raise argparse.ArgumentTypeError(f"unknown strategy '{unknown[0] if unknown else text}' "
                                         f"(known: {', '.join(known)})")
    return names


def progress_bar(total_trials: int, description: str):
    """A tqdm wrapper for long runs (shown on a terminal only)."""
    def wrap(items: Iterable) -> Iterable:
        return tqdm(items, desc=description, unit="chunk" if total_trials > 1 else "trial", disable=None,
                    file=sys.stderr, leave=False)
    return wrap


def build_evaluator(args: argparse.Namespace, learning: bool = False) -> Evaluator:
    """Knowledge base and search problem from the options; bad input -> InputError."""
    if learning and args.experience is None:
        raise InputError("--learn needs --experience FILE to record into (and to continue from)")
    if learning and args.weights is not None:
        raise InputError("--learn grows the experience weight itself; leave out --weights")
    kb, robot = load_knowledge(args)
    try:
        return Evaluator.build(kb, args.object, robot)
    except EVAL_ERRORS as error:
        raise InputError(str(error)) from None


def run_evaluation(args: argparse.Namespace, evaluator: Evaluator) -> Evaluation:
    if args.trials < 1:
        raise InputError(f"--trials must be at least 1, got {args.trials}")
    if args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    if args.budget is not None and not args.budget > 0:
        raise InputError(f"--budget must be positive, got {args.budget:g}")
    try:
        truth = resolve_truth(args.truth, evaluator)
        return evaluate(evaluator, truth, args.strategies, args.trials, args.seed, args.budget, args.workers,
                        progress_bar(args.trials, "trials"), args.inspection == "counted")
    except EVAL_ERRORS as error:
        raise InputError(str(error)) from None


def run_learning(args: argparse.Namespace, evaluator: Evaluator) -> list[LearningPoint]:
    if args.learn < 1:
        raise InputError(f"--learn must be at least 1, got {args.learn}")
    if args.half_weight < 1:
        raise InputError(f"--half-weight must be at least 1, got {args.half_weight}")
    strategies = [name for name in args.strategies if name != ORACLE]
    if args.strategies == list(STRATEGY_NAMES):
        strategies = list(MOVING_STRATEGIES if args.moving else LEARNING_STRATEGIES)
    if not strategies:
        raise InputError("--learn needs a strategy that searches (the oracle does not)")
    try:
        truth = resolve_truth(args.truth, evaluator)
        return list(learning_curve(evaluator, truth, args.learn, args.seed, strategies, args.half_weight,
                                   progress_bar(1, "learning"), moving_world(args, evaluator, truth)))
    except EVAL_ERRORS as error:
        raise InputError(str(error)) from None


def moving_world(args: argparse.Namespace, evaluator: Evaluator, truth: np.ndarray | None) -> MovingWorld | None:
    """The world of --moving (None without it; `truth` None: only to describe it); its options are checked by
    `check_learning_options`."""
    if not args.moving:
        return None
    objects = DEFAULT_OBJECTS if args.objects is None else args.objects
    interval = (DEFAULT_INTERVAL if args.mission_interval is None else args.mission_interval) * HOUR
    truth = np.zeros(1) if truth is None else truth
    return MovingWorld(truth, moving_rate(evaluator.concept, evaluator.kb.map.hierarchy), objects, interval, args.seed)


def check_learning_options(args: argparse.Namespace) -> None:
    """The strategies that know objects and --moving are for --learn, --objects and --mission-interval for --moving,
    each within its range (checked before anything is opened)."""
    only_learning = [name for name in args.strategies if name not in STRATEGY_NAMES]
    if only_learning and getattr(args, "learn", None) is None:
        raise InputError(f"--strategies {only_learning[0]} is for --learn (the trials know no objects)")
    if not hasattr(args, "moving"):  # plot strategies: trials only
        return
    if args.moving and args.learn is None:
        raise InputError("--moving is for --learn N (the trials of one plan do not move anything)")
    for dest, option in (("objects", "--objects"), ("mission_interval", "--mission-interval")):
        if getattr(args, dest) is not None and not args.moving:
            raise InputError(f"{option} is for --learn --moving")
    if args.objects is not None and args.objects < 1:
        raise InputError(f"--objects must be at least 1, got {args.objects}")
    if args.mission_interval is not None and not args.mission_interval > 0:
        raise InputError(f"--mission-interval must be positive, got {args.mission_interval:g}")


def run(args: argparse.Namespace) -> int:
    check_learning_options(args)
    if args.sim is not None:
        check_ray_address(args.ray)  # before the knowledge loads
    evaluator = build_evaluator(args, learning=args.learn is not None)
    if args.learn is not None:
        points = run_learning(args, evaluator)
        if args.format == "json":
            print(json.dumps([_point_json(p) for p in points], indent=2))
        else:
            world = moving_world(args, evaluator, None)
            print(moving_learning_table(points, world) if world is not None else learning_table(points))
        return 0
    if args.sim is None and (args.ray is not None or args.resume):
        raise InputError(f"{'--ray' if args.ray is not None else '--resume'} is for the simulated missions; give --sim K2")
    if args.sim is not None and not 1 <= args.sim <= args.trials:
        raise InputError(f"--sim must be between 1 and --trials ({args.trials}), got {args.sim}")
    evaluation = run_evaluation(args, evaluator)
    rows = [result.as_dict() for result in evaluation.results]
    text = comparison_table(evaluation, evaluator)
    if args.sim is not None:
        simulated = run_simulation(args, evaluator, evaluation)
        rows += [{**result.as_dict(), "source": "simulation", "trials": args.sim} for result in simulated]
        text += f"\n\nsimulation: the first {args.sim} trials as missions (outputs in {args.sim_out})\n"
        text += _layout(_HEADER, [_cells(result) for result in simulated])
    print(json.dumps(rows, indent=2) if args.format == "json" else text)
    return 0


def run_simulation(args: argparse.Namespace, evaluator: Evaluator, evaluation: Evaluation) -> list[StrategyResult]:
    from executive.batch import sim_eval  # the runner pulls in py_trees and, per mission, Drake

    try:
        truth = resolve_truth(args.truth, evaluator)
        options = compared_options(args, {"lam": "--lambda"}, ("format", "sim_out", "learn", "half_weight", "budget",
                                                               "moving", "objects", "mission_interval"))
        trials = sim_eval.simulate(evaluator, evaluation, truth, args.sim, args.seed, args.sim_out, args.map,
                                   args.commonsense, args.workers, ray=args.ray, resume=args.resume, options=options,
                                   transit=args.transit)
    except EVAL_ERRORS as error:
        raise InputError(str(error)) from None
    for trial in trials:
        logging.getLogger(__name__).info("sim trial %d %s at %s: %s, cost %.2f (model %.2f), %d visits",
                                         trial.trial, trial.strategy, trial.place,
                                         "found" if trial.found else f"not found ({trial.failure})", trial.cost,
                                         trial.model_cost, trial.visits)
    return sim_eval.summarise_simulation(trials, evaluation)


def _point_json(point: LearningPoint) -> dict[str, object]:
    row = {"trial": point.trial, "experience_weight": point.experience_weight, "truth_place": point.truth_place,
           "costs": point.costs, "true_expected_costs": point.true_expected_costs,
           "truth_optimal_cost": point.truth_optimal_cost, "regret": point.regret}
    if point.target is not None:  # a moving world's
        row.update(target=point.target, time=point.time, still_there=point.still_there)
    return row


def _layout(header: Sequence[str], body: Sequence[Sequence[str]]) -> str:
    widths = [max(len(row[i]) for row in [header, *body]) for i in range(len(header))]
    lines = ["  ".join(cell.rjust(width) if i else cell.ljust(width) for i, (cell, width) in
                       enumerate(zip(row, widths))).rstrip() for row in [header, *body]]
    lines.insert(1, "  ".join("-" * width for width in widths))
    return "\n".join(lines)


_HEADER = ["strategy", "success", "mean cost", "median cost", "mean visits", "/ oracle", "expected cost"]


def _cells(r: StrategyResult) -> list[str]:
    return [r.strategy, f"{r.success_rate:.3f}", f"{r.mean_cost:.2f}", f"{r.median_cost:.2f}", f"{r.mean_visits:.2f}",
            f"{r.ratio_to_oracle:.3f}", f"{r.expected_cost:.2f}"]


def comparison_table(evaluation: Evaluation, evaluator: Evaluator) -> str:
    trials = len(evaluation.outcomes.truth_places)
    note = (f"{evaluator.kb.map.name}: {evaluator.concept} from floor {evaluator.robot.floor} "
            f"({evaluator.robot.x:g}, {evaluator.robot.y:g}), {evaluator.problem.size} places, {trials} trials, "
            f"success within a budget of {evaluation.budget:.2f}")
    inspected = evaluator.candidates.inspection > 0
    if inspected.any():
        timing = sorted({evaluator.kb.ranker.inspection_times[evaluator.candidates.names[i]].source
                         for i in np.flatnonzero(inspected)})
        note += (f"; {int(inspected.sum())} of them containers' insides, opening and closing "
                 f"{evaluator.candidates.inspection[inspected].min():.2f}-{evaluator.candidates.inspection[inspected].max():.2f} "
                 f"m ({', '.join(timing)}), {evaluation.inspection} in planning")
    return note + "\n" + _layout(_HEADER, [_cells(r) for r in evaluation.results])


def learning_table(points: Sequence[LearningPoint]) -> str:
    """A row every LEARNING_BLOCK missions and one for the last point: the experience weight, the mean
    sampled cost of the block's draws, and at the row's point each strategy's exact expected cost under the
    truth and its regret (over the optimal order planned on the truth, whose cost the header gives)."""
    if not points:
        return "(no missions)"
    names = list(points[0].costs)
    header = ["missions", "exp. weight", *[f"{n} mean" for n in names], *[f"{n} E[truth]" for n in names],
              *[f"{n} regret" for n in names]]
    rows = list(range(0, len(points), LEARNING_BLOCK))
    if rows[-1] != len(points) - 1:
        rows.append(len(points) - 1)
    body = []
    for first in rows:
        block, point = points[first:first + LEARNING_BLOCK], points[first]
        body.append([str(point.trial), f"{point.experience_weight:.2f}",
                     *[f"{sum(p.costs[n] for p in block) / len(block):.2f}" for n in names],
                     *[f"{point.true_expected_costs[n]:.2f}" for n in names], *[f"{point.regret[n]:.3f}" for n in names]])
    return f"optimal order on the truth: expected cost {points[0].truth_optimal_cost:.2f}\n" + _layout(header, body)


def moving_learning_table(points: Sequence[LearningPoint], world: MovingWorld) -> str:
    """In a moving world the truth, and the bound, change from mission to mission: a row for the first point and
    one per REGRET_WINDOW missions after it, with the bound's mean and each strategy's mean sampled cost over the
    block's draws, its mean exact expected cost under each moment's truth and its regret pooled over the block."""
    if not points:
        return "(no missions)"
    names = list(points[0].costs)
    header = ["missions", "bound", *[f"{n} mean" for n in names], *[f"{n} E[truth]" for n in names],
              *[f"{n} regret" for n in names]]
    blocks = [points[:1]] + [points[i:i + REGRET_WINDOW] for i in range(1, len(points), REGRET_WINDOW)]
    body = []
    for block in blocks:
        label = str(block[0].trial) if len(block) == 1 else f"{block[0].trial}-{block[-1].trial}"
        body.append([label, f"{sum(p.truth_optimal_cost for p in block) / len(block):.2f}",
                     *[f"{sum(p.costs[n] for p in block) / len(block):.2f}" for n in names],
                     *[f"{sum(p.true_expected_costs[n] for p in block) / len(block):.2f}" for n in names],
                     *[f"{pooled_regret(block, n):.3f}" for n in names]])
    return (f"{world.objects} objects that move {world.rate * HOUR:.3g} times an hour each, a mission every "
            f"{world.interval / HOUR:g} h on average (seed {world.seed}); bound: the optimal order planned on each "
            f"mission's truth; regret: pooled over each block\n" + _layout(header, body))
