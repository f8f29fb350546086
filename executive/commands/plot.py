"""`plot`: PNG figures of path costs and of the strategy evaluation.

  plot heatmap --from-room ROOM --out FILE              path costs from a room on every floor (paper fig. 4)
  plot strategies --object ... --out FILE               cost distributions of the strategies over trials
  plot learning --object ... --experience DB --learn N --out FILE   regret falling with experience
"""
from __future__ import annotations

import argparse
from pathlib import Path

from executive.cli import SUBCOMMANDS
from executive.commands.eval import (add_moving_arguments, add_problem_arguments, add_strategies_argument,
                                     add_trial_arguments, build_evaluator, check_learning_options, run_evaluation,
                                     run_learning)
from executive.commands.knowledge_options import INPUT_ERRORS
from executive.errors import InputError
from executive.run_directory import check_output_file
from knowledge.evaluation import EXPERIENCE_HALF_WEIGHT
from knowledge.predicates import KnowledgeBase


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("plot", help=SUBCOMMANDS["plot"],
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    kinds = parser.add_subparsers(dest="figure", required=True)

    heatmap = kinds.add_parser("heatmap", help="path costs from a room, one panel per floor")
    heatmap.add_argument("--map", metavar="FILE", help="building or KnowRob map; default: the project's building")
    heatmap.add_argument("--from-room", required=True, metavar="ROOM", help="the room the costs are measured from")
    heatmap.add_argument("--out", required=True, type=Path, metavar="FILE", help="PNG to write")
    heatmap.set_defaults(func=run_heatmap)

    strategies = kinds.add_parser("strategies", help="travel-cost distributions of the strategies")
    add_problem_arguments(strategies)
    add_trial_arguments(strategies)
    strategies.add_argument("--out", required=True, type=Path, metavar="FILE", help="PNG to write")
    strategies.set_defaults(func=run_strategies)

    learning = kinds.add_parser("learning", help="each strategy's regret as the robot learns the building")
    add_problem_arguments(learning)
    add_strategies_argument(learning)
    learning.add_argument("--learn", type=int, default=60, metavar="N", help="missions of the loop (default 60)")
    learning.add_argument("--half-weight", type=int, default=EXPERIENCE_HALF_WEIGHT, metavar="N",
                          help="observations at which experience gets weight 1/2 (default %(default)s)")
    add_moving_arguments(learning)
    learning.add_argument("--out", required=True, type=Path, metavar="FILE", help="PNG to write")
    learning.set_defaults(func=run_learning_plot)


def _check_out(path: Path) -> None:
    """Before any work: a *.png whose directory exists and is writable."""
    if path.suffix.lower() != ".png":
        raise InputError(f"--out {path}: the figure is written as PNG, name it *.png")
    check_output_file("--out", path)


def _plots():
    """The plotting module, imported only to draw (matplotlib takes a third of a second to import)."""
    from executive.batch import plots

    return plots


def run_heatmap(args: argparse.Namespace) -> int:
    _check_out(args.out)
    try:
        kb = KnowledgeBase.load(args.map)
        _plots().path_cost_heatmap(kb, args.from_room, args.out)
    except INPUT_ERRORS as error:
        raise InputError(str(error)) from None
    print(args.out)
    return 0


def run_strategies(args: argparse.Namespace) -> int:
    _check_out(args.out)
    check_learning_options(args)
    evaluator = build_evaluator(args)
    evaluation = run_evaluation(args, evaluator)
    truth = args.truth or "default truth"
    title = (f"{evaluator.kb.map.name}: {evaluator.concept} from floor {evaluator.robot.floor}, "
             f"{args.trials} trials, truth: {Path(truth).name}")
    _plots().strategy_comparison(evaluation, title, args.out)
    print(args.out)
    return 0


def run_learning_plot(args: argparse.Namespace) -> int:
    _check_out(args.out)
    check_learning_options(args)
    evaluator = build_evaluator(args, learning=True)
    points = run_learning(args, evaluator)
    title = (f"{evaluator.kb.map.name}: learning where to find {evaluator.concept}, from floor {evaluator.robot.floor} "
             f"(truth: {Path(args.truth).name if args.truth else 'default'}, seed {args.seed})")
    _plots().learning_plot(points, title, args.out)
    print(args.out)
    return 0
