"""`tree SCENARIO.yaml --out DIR`: write the scenario's mission trees (.dot, .png/.svg, .txt) without running."""
from __future__ import annotations

import argparse

from executive.commands.run import add_mission_arguments
from executive.errors import EXIT_OK, InputError
from executive.runner import dump_trees
from executive.scenario import ScenarioError, load_scenario, open_knowledge, resolve


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("tree", help="dump a scenario's mission trees without running them",
                                   description=__doc__)
    add_mission_arguments(parser)
    parser.set_defaults(func=tree)


def tree(args: argparse.Namespace) -> int:
    try:
        scenario = load_scenario(args.scenario)
        setup = resolve(scenario, open_knowledge(scenario))
    except ScenarioError as error:
        raise InputError(str(error)) from None
    for path in dump_trees(setup.mission_spec(args.strategy, args.greedy, args.order), args.out):
        print(path)
    return EXIT_OK
