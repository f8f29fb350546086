"""`run SCENARIO.yaml --out DIR`: tick the mission tree against the Drake simulation and record it all.

Exit 0 when the object was delivered, 1 when the mission failed (report.json says what was tried),
2 on bad input (nothing in DIR is changed), 130 / 143 when SIGINT / SIGTERM ended the run (report.json
says "interrupted" / "terminated"). DIR belongs to the run: new, empty, or an earlier run's, whose outputs
this run replaces (keeping experience.sqlite); anything else is refused, as is a DIR another run is using.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from executive.cli import SUBCOMMANDS
from executive.commands.simulation_options import add_simulation_arguments
from executive.errors import EXIT_MISSION_FAILED, EXIT_OK, InputError
from executive.mission.runner import run_mission
from executive.mission.scenario import ScenarioError, load_scenario
from knowledge.package_data import scenario_path, shipped_scenarios
from trees.queries import ORDER_NAMES
from trees.strategies import STRATEGIES


def add_mission_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments `run` and `tree` share: the scenario, the output directory and the strategy."""
    parser.add_argument("scenario", type=scenario_path,
                        help="mission scenario: a YAML file (e.g. scenarios/cup_mission.yaml) or the name of one "
                             "shipped with the project: " + ", ".join(shipped_scenarios()))
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    parser.add_argument("--strategy", choices=list(STRATEGIES),
                        help="search strategy (default: the scenario's, else try-in-order)")
    parser.add_argument("--greedy", action=argparse.BooleanOptionalAction, default=None,
                        help="re-rank the candidates from the new pose after each unsuccessful visit")
    parser.add_argument("--order", choices=list(ORDER_NAMES), metavar="NAME",
                        help="the commonsense strategy's visiting order: " + ", ".join(ORDER_NAMES)
                             + " (default: the scenario's, else paper-eu)")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("run", help=SUBCOMMANDS["run"], description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    add_mission_arguments(parser)
    parser.add_argument("--meshcat", action="store_true",
                        help="also record the mission in Meshcat and write DIR/replay.html")
    parser.add_argument("--no-progress", dest="progress", action="store_false", help="no progress line on stderr")
    add_simulation_arguments(parser)
    parser.set_defaults(func=run)


def meshcat_blocked() -> str | None:
    """Why Drake would refuse to start Meshcat here, if it would (DRAKE_ALLOW_NETWORK lists allowed services)."""
    allowed = os.environ.get("DRAKE_ALLOW_NETWORK")
    if allowed is not None and "meshcat" not in allowed.split(":"):
        return (f"--meshcat needs Meshcat's local web server, which DRAKE_ALLOW_NETWORK={allowed!r} forbids; "
                "run with DRAKE_ALLOW_NETWORK=meshcat")
    return None


def run(args: argparse.Namespace) -> int:
    if args.meshcat and (reason := meshcat_blocked()):
        raise InputError(reason)
    try:
        scenario = load_scenario(args.scenario)
        report = run_mission(scenario, args.out, meshcat=args.meshcat, strategy=args.strategy, greedy=args.greedy,
                             order=args.order, progress=args.progress, transit=args.transit)
    except ScenarioError as error:
        raise InputError(str(error)) from None
    outcome = (f"delivered {report.object} (found in {report.found_in})" if report.success
               else f"failed: {report.failure}")
    if report.left_open:
        outcome += f"; left open: {', '.join(report.left_open)}"
    print(f"{scenario.name}: {outcome}; rooms visited: {', '.join(report.rooms_visited) or 'none'}; "
          f"{report.travel_distance:.1f} m, {report.elevator_rides} elevator rides, {report.sim_time:.1f} s simulated, "
          f"{report.wall_time:.1f} s wall; report: {args.out / 'report.json'}", file=sys.stdout)
    return EXIT_OK if report.success else EXIT_MISSION_FAILED
