"""The options that load a knowledge base and place the robot, shared by `rank`, `eval` and `plot`."""
from __future__ import annotations

import argparse
import math

from executive.errors import InputError
from knowledge.commonsense import DEFAULT_LAMBDA, CommonsenseFormatError
from knowledge.experience import ExperienceStoreError
from knowledge.location_model import PRIORS, WeightsError
from knowledge.map_errors import MapError
from knowledge.model import Pose
from knowledge.occupancy_grid import PlanningError
from knowledge.path_cost import ElevatorCost, LevelDistanceElevator, RobotLocation, WaitingTimeElevator
from knowledge.predicates import PLANAR_KINDS, KnowledgeBase
from knowledge.relations import in_room
from knowledge.semantic_map import UnknownTermError
from knowledge.terms import TermsFormatError

ELEVATORS: dict[str, ElevatorCost] = {"levels": LevelDistanceElevator(), "waiting": WaitingTimeElevator()}

# The knowledge layer's errors about bad input; each message already names the file, line or term.
# PlanningError: with --path-cost grid, a robot position outside the building.
INPUT_ERRORS = (OSError, MapError, CommonsenseFormatError, TermsFormatError, WeightsError, UnknownTermError,
                ExperienceStoreError, PlanningError)


def add_knowledge_arguments(parser: argparse.ArgumentParser,
                            experience_help: str = "SQLite experience store to combine (created if absent)") -> None:
    """Map, knowledge sources, cost model, the object term and the robot's position."""
    add_map_arguments(parser)
    parser.add_argument("--commonsense", metavar="FILE", help="location tuples: OMICS RDF export or CSV; "
                                                              "default: the project's table")
    parser.add_argument("--experience", metavar="FILE", help=experience_help)
    parser.add_argument("--weights", metavar="CS,EXP", type=parse_floats,
                        help="weights of commonsense and experience (must sum to 1; default equal)")
    parser.add_argument("--prior", choices=PRIORS, default="uniform", help="room-type prior of Bayes' rule")
    parser.add_argument("--lambda", dest="lam", type=finite_float, default=DEFAULT_LAMBDA, help="Lidstone λ")
    parser.add_argument("--terms", metavar="FILE", help="word -> concept table (YAML); default: the project's")
    parser.add_argument("--path-cost", choices=PLANAR_KINDS, default="euclidean",
                        help="planar cost: straight line (the paper's) or A* on each level's occupancy grid")
    parser.add_argument("--elevator", choices=ELEVATORS, default="levels",
                        help="elevator cost: levels x storey height (the paper's) or expected waiting and ride time")
    parser.add_argument("--object", required=True, metavar="TERM", help="what to look for, e.g. Sandwich or mug")
    parser.add_argument("--robot-floor", required=True, type=int, metavar="N", help="the robot's floor number")
    parser.add_argument("--robot-xy", required=True, type=parse_floats, metavar="X,Y", help="the robot's position (m)")


def add_map_arguments(parser: argparse.ArgumentParser) -> None:
    """The map, and the type of the room made for a KnowRob map that has none."""
    parser.add_argument("--map", metavar="FILE", help="building (YAML) or KnowRob map (.owl/.owl.in); "
                                                      "default: the project's building")
    parser.add_argument("--room-type", metavar="TYPE",
                        help="type of the room made for a KnowRob map without rooms (a kitchen: one room's contents), "
                             "e.g. Kitchen; default: inferred from what it holds (an oven, a dishwasher, a "
                             "refrigerator make a kitchen)")


def input_error(error: Exception) -> InputError:
    """A load error as the one line the CLI prints; an unknown room type names its option."""
    if isinstance(error, UnknownTermError) and error.kind == "room type":
        return InputError(f"--room-type {error.term}: {error}")
    return InputError(str(error))


def load_knowledge(args: argparse.Namespace, read_only_experience: bool = False) -> tuple[KnowledgeBase, RobotLocation]:
    """The knowledge base and robot location the options name; bad input -> InputError.

    `read_only_experience`: the command only reads the experience store (rank), so a read-only file is
    fine and a missing one is not created (it would hold the commonsense seed alone)."""
    if len(args.robot_xy) != 2:
        raise InputError(f"--robot-xy needs two numbers X,Y, got {len(args.robot_xy)}")
    if not args.lam > 0:
        raise InputError(f"--lambda must be positive, got {args.lam:g}")
    try:
        kb = KnowledgeBase.load(args.map, args.commonsense, experience_path=args.experience,
                                weights=source_weights(args), prior=args.prior, lam=args.lam, terms_path=args.terms,
                                path_cost=args.path_cost, elevator=ELEVATORS[args.elevator],
                                read_only_experience=read_only_experience, room_type=args.room_type)
    except INPUT_ERRORS as error:
        raise input_error(error) from None
    return kb, robot_location(kb, args.robot_floor, args.robot_xy)


def robot_location(kb: KnowledgeBase, floor: int, xy: list[float]) -> RobotLocation:
    """The robot's location, which must lie inside a room of its floor. Only that: the robot may stand on
    a piece of furniture's footprint (the paper's Table I pose on eng2 is on a refrigerator's)."""
    try:
        level = kb.map.level_by_floor(floor)
    except UnknownTermError as error:
        raise InputError(f"--robot-floor {floor}: {error}") from None
    x, y = xy
    if in_room(Pose(x, y, level.pose.z), level.name, kb.map.rooms) is None:
        rooms = kb.map.rooms_on(level.name)
        x0 = min(r.pose.x - r.size.depth / 2 for r in rooms)
        x1 = max(r.pose.x + r.size.depth / 2 for r in rooms)
        y0 = min(r.pose.y - r.size.width / 2 for r in rooms)
        y1 = max(r.pose.y + r.size.width / 2 for r in rooms)
        raise InputError(f"--robot-xy {x:g},{y:g}: not inside any room of floor {floor} ({level.name}; its rooms "
                         f"span x {x0:.1f} to {x1:.1f}, y {y0:.1f} to {y1:.1f})")
    return RobotLocation(floor, x, y)


def finite_float(text: str) -> float:
    """An argparse type: a finite number (inf or nan would end up as invalid JSON)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"'{text}' is not a finite number")
    return value


def parse_floats(text: str) -> list[float]:
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a comma-separated list of numbers") from None
    if not all(math.isfinite(value) for value in values):
        raise argparse.ArgumentTypeError(f"'{text}' has a non-finite number")
    return values


def source_weights(args: argparse.Namespace) -> dict[str, float] | None:
    if args.weights is None:
        return None
    names = ["commonsense", "experience"] if args.experience else ["commonsense"]
    if len(args.weights) != len(names):
        raise WeightsError(f"--weights {','.join(f'{w:g}' for w in args.weights)}: expected {len(names)} "
                           f"value(s), one per source ({', '.join(names)})")
    return dict(zip(names, args.weights))
