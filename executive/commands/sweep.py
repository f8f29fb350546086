"""`sweep --object CLASS --samples N --seed S --out DIR`: the placement sweep, the measure of mission robustness.

Each sample puts the object at a point drawn uniformly by area over the tops the robot can reach
(knowledge/placement.py documents the rule), with --logo wearing that logo (the task asks for it), with
--clutter N other objects beside it on the same top (executive/batch/clutter.py), starts the robot at a drawn
place, asks it to deliver to another drawn point, runs the mission in Drake and classifies the outcome
(delivered, not detected, not legible, unreachable, blocked, no path, elevator, budget, crash). Writes DIR/sweep.json, a run
directory per sample (DIR/sample-0007/), a picture per floor (DIR/floor-<n>.png) and the campaign
store DIR/campaign.sqlite, one transaction per finished mission, from which --resume continues a
stopped sweep. Sample k depends only on the seed and k: the same options always draw the same
samples, with any --workers, locally or on Ray (--ray).
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from executive.cli import SUBCOMMANDS
from executive.commands.campaign_options import add_campaign_arguments, check_ray_address
from executive.commands.knowledge_options import INPUT_ERRORS
from executive.commands.simulation_options import add_simulation_arguments
from executive.errors import InputError
from executive.batch.sweep import SweepSettings, run_sweep
from knowledge.placement import Outline, PlacementError, PlacementSampler
from knowledge.predicates import KnowledgeBase
from knowledge.semantic_map import UnknownTermError
from trees.queries import ORDER_NAMES
from trees.strategies import STRATEGIES


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("sweep", help=SUBCOMMANDS["sweep"],
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--object", required=True, metavar="CLASS", help="what to fetch: a class the simulation models (executive/drake/object_classes.py) or a term")
    parser.add_argument("--logo", metavar="NAME", help="the logo the sought object wears and the task asks for "
                        "(a class that wears logos: executive/drake/object_models.py's textures)")
    parser.add_argument("--clutter", type=int, default=0, metavar="N",
                        help="N other objects drawn on the sought one's top from the seed: other classes, and with "
                             "--logo the same class with other logos; the first partly hides it (default 0)")
    parser.add_argument("--samples", required=True, type=int, metavar="N", help="number of missions")
    parser.add_argument("--seed", type=int, default=0, help="seed of the draws (default 0)")
    parser.add_argument("--map", type=Path, metavar="FILE", help="building (YAML); default: the project's building")
    parser.add_argument("--commonsense", type=Path, metavar="FILE",
                        help="location tuples: OMICS RDF export or CSV; default: the project's table")
    parser.add_argument("--workers", type=int, metavar="W",
                        help="missions run at once (default 1; with --ray auto, the local Ray instance's CPUs)")
    parser.add_argument("--strategy", choices=list(STRATEGIES), help="search strategy (default try-in-order)")
    parser.add_argument("--order", choices=list(ORDER_NAMES), metavar="NAME",
                        help="the commonsense strategy's visiting order: " + ", ".join(ORDER_NAMES)
                             + " (default paper-eu)")
    parser.add_argument("--greedy", action=argparse.BooleanOptionalAction, default=None,
                        help="re-rank the candidates from the new pose after each unsuccessful visit")
    parser.add_argument("--max-sim-time", type=float, metavar="S",
                        help="simulated seconds after which a mission stops, classified 'budget' (default 3600)")
    parser.add_argument("--search-insides", action="store_true",
                        help="draw objects on the shelves inside containers too (knowledge/placement.py) and search "
                             "the insides, opening each door or drawer (the scenarios' search_insides)")
    parser.add_argument("--out", required=True, type=Path, metavar="DIR", help="output directory")
    add_campaign_arguments(parser, "DIR")
    add_simulation_arguments(parser)
    parser.set_defaults(func=run)


def settings_from(args: argparse.Namespace) -> tuple[SweepSettings, KnowledgeBase, PlacementSampler]:
    """Check the options and load what the sweep samples from; bad input -> InputError naming it."""
    if args.samples < 1:
        raise InputError(f"--samples must be at least 1, got {args.samples}")
    if args.seed < 0:
        raise InputError(f"--seed must be a non-negative integer, got {args.seed}")
    if args.clutter < 0:
        raise InputError(f"--clutter must be a non-negative number of objects, got {args.clutter}")
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    if args.max_sim_time is not None and not (math.isfinite(args.max_sim_time) and args.max_sim_time > 0):
        raise InputError(f"--max-sim-time must be a positive number of seconds, got {args.max_sim_time:g}")
    if args.out.exists() and not args.out.is_dir():
        raise InputError(f"--out {args.out}: exists and is not a directory")
    check_ray_address(args.ray)
    try:
        kb = KnowledgeBase.load(args.map, args.commonsense)
        concept = kb.concept(args.object)
    except (*INPUT_ERRORS, UnknownTermError) as error:
        raise InputError(str(error)) from None
    from executive.drake.grasp_planner import GraspSettings  # Drake: only once the options are known good
    from executive.drake.object_classes import CLASSES, TOP
    from executive.drake.object_models import logo_names

    entry = CLASSES.get(concept)
    if entry is None:
        raise InputError(f"--object {args.object}: the simulation has no model of {concept} (it models "
                         f"{', '.join(CLASSES)})")
    if args.logo is not None and not entry.wears_logo:
        raise InputError(f"--logo {args.logo}: objects of {concept} wear no logo "
                         f"(those of {', '.join(n for n, e in CLASSES.items() if e.wears_logo)} do)")
    if args.logo is not None and args.logo not in logo_names():
        raise InputError(f"--logo {args.logo}: no such logo (known: {', '.join(logo_names())})")
    try:
        sampler = PlacementSampler(kb.map, entry.grasp.height, GraspSettings().pregrasp_offset,
                                   from_above=entry.grasp.kind == TOP,
                                   outline=Outline(entry.extent.radius, entry.extent.corners),
                                   insides=args.search_insides, height=entry.extent.height)
    except PlacementError as error:
        raise InputError(f"--map {args.map or 'default'}: {error}") from None
    settings = SweepSettings(concept, args.samples, args.seed, args.out, args.map, args.commonsense, args.workers,
                             args.strategy, args.order, args.greedy, args.max_sim_time, args.ray,
                             args.search_insides, args.logo, args.clutter, args.transit)
    return settings, kb, sampler


def run(args: argparse.Namespace) -> int:
    settings, kb, sampler = settings_from(args)
    summary = run_sweep(settings, kb.map, sampler, resume=args.resume)
    outcomes = ", ".join(f"{kind} {count}" for kind, count in summary.outcomes.items() if count)
    print(f"{summary.object_class} on {kb.map.name}: {summary.delivered} of {summary.samples} delivered "
          f"({summary.delivery_rate:.0%}); {outcomes}; {summary.missions_per_hour:.0f} missions/h on "
          f"{' then '.join(summary.backends)}; {args.out / 'sweep.json'}")
    return 0
