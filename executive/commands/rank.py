"""`rank`: rooms (or places) ranked by the expected utility of looking there for an object (Table I)."""
from __future__ import annotations

import argparse
import json
import math
from typing import Sequence

from executive.errors import InputError
from knowledge.commonsense import DEFAULT_LAMBDA, CommonsenseFormatError
from knowledge.experience import ExperienceStoreError
from knowledge.location_model import PRIORS, WeightsError
from knowledge.map_errors import MapError
from knowledge.occupancy_grid import PlanningError
from knowledge.path_cost import ElevatorCost, LevelDistanceElevator, RobotLocation, WaitingTimeElevator
from knowledge.predicates import PLANAR_KINDS, KnowledgeBase
from knowledge.ranking import RankedPlace, RankedRoom
from knowledge.semantic_map import UnknownTermError
from knowledge.terms import TermsFormatError

ELEVATORS: dict[str, ElevatorCost] = {"levels": LevelDistanceElevator(), "waiting": WaitingTimeElevator()}

# The knowledge layer's errors about bad input; each message already names the file, line or term.
# PlanningError: with --path-cost grid, a robot position outside the building.
INPUT_ERRORS = (OSError, MapError, CommonsenseFormatError, TermsFormatError, WeightsError, UnknownTermError,
                 ExperienceStoreError, PlanningError)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("rank", help=__doc__, description=__doc__)
    parser.add_argument("--map", metavar="FILE", help="building (YAML) or KnowRob map (.owl/.owl.in); "
                                                      "default: the project's building")
    parser.add_argument("--commonsense", metavar="FILE", help="location tuples: OMICS RDF export or CSV; "
                                                              "default: the project's table")
    parser.add_argument("--experience", metavar="FILE", help="SQLite experience store to combine (created if absent)")
    parser.add_argument("--weights", metavar="CS,EXP", type=parse_floats,
                        help="weights of commonsense and experience (must sum to 1; default equal)")
    parser.add_argument("--prior", choices=PRIORS, default="uniform", help="room-type prior of Bayes' rule")
    parser.add_argument("--lambda", dest="lam", type=float, default=DEFAULT_LAMBDA, help="Lidstone λ")
    parser.add_argument("--terms", metavar="FILE", help="word -> concept table (YAML); default: the project's")
    parser.add_argument("--object", required=True, metavar="TERM", help="what to look for, e.g. Sandwich or mug")
    parser.add_argument("--robot-floor", required=True, type=int, metavar="N", help="the robot's floor number")
    parser.add_argument("--robot-xy", required=True, type=parse_floats, metavar="X,Y", help="the robot's position (m)")
    parser.add_argument("--path-cost", choices=PLANAR_KINDS, default="euclidean",
                        help="planar cost: straight line (the paper's) or A* on each level's occupancy grid")
    parser.add_argument("--elevator", choices=ELEVATORS, default="levels",
                        help="elevator cost: levels x storey height (the paper's) or expected waiting and ride time")
    parser.add_argument("--places", action="store_true", help="rank places to stand instead of rooms")
    parser.add_argument("--limit", type=int, metavar="N", help="show only the best N rows")
    parser.add_argument("--format", choices=("table", "json"), default="table")
    parser.set_defaults(func=run)


def parse_floats(text: str) -> list[float]:
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a comma-separated list of numbers") from None
    if not all(math.isfinite(value) for value in values):
        raise argparse.ArgumentTypeError(f"'{text}' has a non-finite number")
    return values


def run(args: argparse.Namespace) -> int:
    if len(args.robot_xy) != 2:
        raise InputError(f"--robot-xy needs two numbers X,Y, got {len(args.robot_xy)}")
    if not args.lam > 0:
        raise InputError(f"--lambda must be positive, got {args.lam:g}")
    if args.limit is not None and args.limit < 1:
        raise InputError(f"--limit must be at least 1, got {args.limit}")
    try:
        weights = source_weights(args)
        kb = KnowledgeBase.load(args.map, args.commonsense, experience_path=args.experience, weights=weights,
                                prior=args.prior, lam=args.lam, terms_path=args.terms,
                                path_cost=args.path_cost, elevator=ELEVATORS[args.elevator])
        robot = RobotLocation(args.robot_floor, *args.robot_xy)
        rank = kb.rank_places if args.places else kb.rank_rooms
        rows = rank(args.object, robot, args.limit)
    except INPUT_ERRORS as error:
        raise InputError(str(error)) from None
    print(json.dumps([_json_row(row) for row in rows], indent=2) if args.format == "json" else _table(rows))
    return 0


def source_weights(args: argparse.Namespace) -> dict[str, float] | None:
    if args.weights is None:
        return None
    names = ["commonsense", "experience"] if args.experience else ["commonsense"]
    if len(args.weights) != len(names):
        raise WeightsError(f"--weights {','.join(f'{w:g}' for w in args.weights)}: expected {len(names)} "
                           f"value(s), one per source ({', '.join(names)})")
    return dict(zip(names, args.weights))


def _json_row(row: RankedRoom | RankedPlace) -> dict[str, object]:
    data: dict[str, object] = {
        "room": row.room, "room_number": row.room_number, "room_type": row.room_type, "floor": row.floor,
        "path_cost": _finite(row.path_cost), "probability": row.probability, "utility": row.utility,
        "expected_utility": row.expected_utility,
    }
    if isinstance(row, RankedPlace):
        data = {"place": row.place, **data, "x": row.pose.x, "y": row.pose.y}
    return data


def _finite(value: float) -> float | None:
    """JSON has no infinity: an unreachable location's cost is null."""
    return value if math.isfinite(value) else None


def _table(rows: Sequence[RankedRoom | RankedPlace]) -> str:
    """The layout of the paper's Table I (plus the place column when ranking places)."""
    places = bool(rows) and isinstance(rows[0], RankedPlace)
    header = ["EU(r)", "P(ρ|x)", "U(r)", "path cost", "f", "r", "ρ"] + (["place"] if places else [])
    body = []
    for row in rows:
        cells = [f"{row.expected_utility:.4f}", f"{row.probability:.4f}", f"{row.utility:.4f}",
                 f"{row.path_cost:.4f}" if math.isfinite(row.path_cost) else "unreachable", f"{row.floor}f",
                 row.room_number or row.room or "-", row.room_type or "-"]
        body.append(cells + ([row.place] if isinstance(row, RankedPlace) else []))
    widths = [max(len(cells[i]) for cells in [header, *body]) for i in range(len(header))]
    lines = ["  ".join(cell.ljust(width) for cell, width in zip(cells, widths)).rstrip()
             for cells in [header, *body]]
    lines.insert(1, "  ".join("-" * width for width in widths))
    return "\n".join(lines)
