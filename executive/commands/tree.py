"""`tree SCENARIO.yaml --out DIR`: write the scenario's mission trees (.dot, .png/.svg, .txt) without running.

DIR is a run directory of its own kind ("trees"): new, empty, or one an earlier `tree` wrote into.
"""
from __future__ import annotations

import argparse

from executive.cli import SUBCOMMANDS
from executive.commands.run import add_mission_arguments
from executive.errors import EXIT_OK, InputError
from executive.run_directory import RunDirectory
from executive.mission.runner import dump_trees, tree_files
from executive.mission.scenario import ScenarioError, load_scenario, open_knowledge, resolve

TREES_KIND = "trees"


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("tree", help=SUBCOMMANDS["tree"], description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    add_mission_arguments(parser)
    parser.set_defaults(func=tree)


def tree(args: argparse.Namespace) -> int:
    with RunDirectory.claim(args.out, TREES_KIND, []) as directory:
        try:
            scenario = load_scenario(args.scenario)
            setup = resolve(scenario, open_knowledge(scenario))
        except ScenarioError as error:
            raise InputError(str(error)) from None
        spec = setup.mission_spec(args.strategy, args.greedy, args.order)
        directory.add_outputs(tree_files(spec))
        directory.begin()
        for path in dump_trees(spec, args.out):
            print(path)
        directory.finish("finished")
    return EXIT_OK
