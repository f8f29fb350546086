"""`rank`: rooms (or places, or containers' insides) ranked by the expected utility of looking there for an object
(Table I), and what is believed of each known object of the class: where it was last seen, when, the misses there
since and P(still there) at `--at` (knowledge/instance_belief.py). An inside's utility counts the opening and
closing of its door or drawer as metres driven."""
from __future__ import annotations

import argparse
import json
import math
import time
from typing import Sequence

from executive.cli import SUBCOMMANDS
from executive.commands.knowledge_options import INPUT_ERRORS, add_knowledge_arguments, load_knowledge
from executive.errors import InputError
from knowledge.instance_belief import InstanceBelief
from knowledge.persistence import moment, when
from knowledge.ranking import RankedInside, RankedPlace, RankedRoom


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("rank", help=SUBCOMMANDS["rank"], description=__doc__)
    add_knowledge_arguments(parser, experience_help="SQLite experience store to combine (only read; "
                                                    "a missing one counts as the commonsense seed)")
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--places", action="store_true", help="rank places to stand instead of rooms")
    which.add_argument("--insides", action="store_true",
                       help="rank containers' insides (opened from their places; inspection cost counted)")
    parser.add_argument("--limit", type=int, metavar="N", help="show only the best N rows")
    parser.add_argument("--format", choices=("table", "json"), default="table")
    parser.add_argument("--at", type=_moment, metavar="TIME",
                        help="the time the known objects' beliefs are for: seconds since the epoch or ISO 8601, "
                             "e.g. 2026-01-05T09:00:00Z (default: now)")
    parser.set_defaults(func=run)


def _moment(text: str) -> float:
    try:
        return moment(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def run(args: argparse.Namespace) -> int:
    if args.limit is not None and args.limit < 1:
        raise InputError(f"--limit must be at least 1, got {args.limit}")
    kb, robot = load_knowledge(args, read_only_experience=True)
    now = args.at if args.at is not None else time.time()  # the command's clock: the moment it is asked
    try:
        rank = kb.rank_places if args.places else kb.rank_insides if args.insides else kb.rank_rooms
        rows = rank(args.object, robot, args.limit)
        known = kb.instance_beliefs(args.object, now)
    except INPUT_ERRORS as error:
        raise InputError(str(error)) from None
    if args.format == "json":
        print(json.dumps([_json_row(row) for row in rows], indent=2))
    else:
        print(_table(rows) + (f"\n\n{_known_table(known, now)}" if known else ""))
    return 0


def _known_table(known: Sequence[InstanceBelief], now: float) -> str:
    """What is believed of each known object at `now`, likeliest to be where it was seen first."""
    header = ["P(still there)", "object", "last seen at", "room", "when", "hours ago", "misses there since"]
    body = [[f"{b.still_there:.3f}", b.instance, b.site, b.room or "-", when(b.last_seen),
             f"{(now - b.last_seen) / 3600:.1f}", str(b.misses_since)]
            for b in sorted(known, key=lambda b: (-b.still_there, b.instance))]
    return f"known objects at {when(now)}:\n" + _layout(header, body)


def _json_row(row: RankedRoom | RankedPlace | RankedInside) -> dict[str, object]:
    data: dict[str, object] = {
        "room": row.room, "room_number": row.room_number, "room_type": row.room_type, "floor": row.floor,
        "path_cost": _finite(row.path_cost), "probability": row.probability, "utility": row.utility,
        "expected_utility": row.expected_utility,
    }
    if isinstance(row, RankedPlace):
        data = {"place": row.place, **data, "x": row.pose.x, "y": row.pose.y}
    if isinstance(row, RankedInside):
        data = {"inside": row.inside, "container": row.container, "part": row.part, "place": row.place, **data,
                "inspection_cost": row.inspection_cost, "inspection_timing": row.timing, "x": row.pose.x,
                "y": row.pose.y}
    return data


def _finite(value: float) -> float | None:
    """JSON has no infinity: an unreachable location's cost is null."""
    return value if math.isfinite(value) else None


def _table(rows: Sequence[RankedRoom | RankedPlace | RankedInside]) -> str:
    """The layout of the paper's Table I (plus the place column when ranking places, the inside and its inspection
    cost when ranking insides)."""
    places = bool(rows) and isinstance(rows[0], RankedPlace)
    insides = bool(rows) and isinstance(rows[0], RankedInside)
    header = ["EU(r)", "P(ρ|x)", "U(r)", "path cost", "f", "r", "ρ"] + (["place"] if places else []) + \
        (["inspection", "inside"] if insides else [])
    body = []
    for row in rows:
        cells = [f"{row.expected_utility:.4f}", f"{row.probability:.4f}", f"{row.utility:.4f}",
                 f"{row.path_cost:.4f}" if math.isfinite(row.path_cost) else "unreachable", f"{row.floor}f",
                 row.room_number or row.room or "-", row.room_type or "-"]
        body.append(cells + ([row.place] if isinstance(row, RankedPlace) else []) +
                    ([f"{row.inspection_cost:.4f} ({row.timing})", row.inside] if isinstance(row, RankedInside)
                     else []))
    return _layout(header, body)


def _layout(header: Sequence[str], body: Sequence[Sequence[str]]) -> str:
    widths = [max(len(cells[i]) for cells in [header, *body]) for i in range(len(header))]
    lines = ["  ".join(cell.ljust(width) for cell, width in zip(cells, widths)).rstrip()
             for cells in [header, *body]]
    lines.insert(1, "  ".join("-" * width for width in widths))
    return "\n".join(lines)
