"""Inspect a semantic map: what it holds, its export as one OWL file (for Protégé), a HermiT check."""
from __future__ import annotations

import argparse
import logging
from collections import Counter
from pathlib import Path

from executive.cli import SUBCOMMANDS
from executive.commands.knowledge_options import INPUT_ERRORS, add_map_arguments, input_error
from executive.errors import InputError
from executive.run_directory import check_output_file
from knowledge.maps import load_map_with_store
from knowledge.model import Fixture, Joint
from knowledge.reasoning import InconsistentMap, ReasonerUnavailable, check_consistency
from knowledge.semantic_map import SemanticMap

log = logging.getLogger(__name__)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("map", help=SUBCOMMANDS["map"], description=__doc__)
    add_map_arguments(parser)
    parser.add_argument("--owl", metavar="OUT", type=Path,
                        help="write ontology and individuals to one RDF/XML file that Protégé opens")
    parser.add_argument("--check", action="store_true",
                        help="run the HermiT reasoner: reject a map that contradicts the ontology (needs Java: "
                             "`bash scripts/bootstrap.sh --test` installs it as root, else apt-get install "
                             "default-jre-headless)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.owl is not None:
        check_output_file("--owl", args.owl)
    try:
        semantic_map, store = load_map_with_store(args.map, args.room_type)
        if args.check:
            report = check_consistency(store)
            print(f"consistent (HermiT); {len(report.inferred_types)} individual(s) gained inferred types")
    except (*INPUT_ERRORS, InconsistentMap, ReasonerUnavailable) as error:
        raise input_error(error) from None
    if args.owl is not None:
        try:
            store.save(args.owl)
        except OSError as error:  # the message would name the store's temporary file, not the option
            raise InputError(f"--owl {args.owl}: cannot write it ({error.strerror})") from None
        log.info("wrote %s", args.owl)
    print(summary(semantic_map))
    return 0


def summary(semantic_map: SemanticMap) -> str:
    """A few lines a person reads to see what a map holds: floor by floor (with how a floor laid beside another is
    stacked), the rooms the importer made or typed, furniture by type, containers with their doors and drawers
    and how each moves (and which door the importer made, where the map gave a closed container none), places given
    and generated, elevator shafts, objects; the warnings were logged, once each."""
    contents = semantic_map.contents
    inferred = contents.inferred
    generated = sum(1 for place in semantic_map.places if place.name in inferred)
    containers = [piece for piece in semantic_map.furniture if piece.parts or piece.joint is not None]
    parts = Counter(part.kind for piece in containers for part in piece.parts)
    moving_themselves = sum(1 for piece in containers if piece.joint is not None)
    articulated = (f" ({len(containers)} containers: {parts['door']} doors, {parts['drawer']} drawers, "
                   f"{moving_themselves} drawers sliding themselves)") if containers else ""
    lines = [f"{semantic_map.name}: {len(semantic_map.levels)} levels, {len(semantic_map.rooms)} rooms, "
             f"{len(semantic_map.elevators)} elevator doors, {len(semantic_map.furniture)} pieces of furniture"
             f"{articulated}, {len(semantic_map.places)} places ({len(semantic_map.places) - generated} given, "
             f"{generated} generated), {len(semantic_map.objects)} objects, {len(semantic_map.people)} people"]
    for level in sorted(semantic_map.levels, key=lambda l: l.floor_number):
        types = Counter(t for room in semantic_map.rooms_on(level.name) for t in room.types)
        described = ", ".join(f"{count} {name}" for name, count in sorted(types.items()))
        notes = [inferred[level.name]] if level.name in inferred else []
        if level.offset != (0.0, 0.0, 0.0):
            notes.append("laid beside another floor: stacked by ({:+.2f}, {:+.2f}, {:+.2f}) m".format(*level.offset))
        note = f"; {'; '.join(notes)}" if notes else ""
        lines.append(f"  floor {level.floor_number} ({level.name}, z {level.pose.z:.2f} m{note}): "
                     f"{described or 'no rooms'}")
    for room in semantic_map.rooms:
        if room.name in inferred:
            lines.append(f"  room {room.name} ({'/'.join(room.types)}): {inferred[room.name]}")
    by_type = Counter(piece.types[0] if piece.types else "untyped" for piece in semantic_map.furniture)
    if by_type:
        lines.append("  furniture: " + ", ".join(f"{count} {name}" for name, count in by_type.most_common()))
    for piece in containers:
        moves = [f"{part.kind} {part.name} {_motion(part.joint)}{_fixtures(part.fixtures)}"
                 + (f"; {inferred[part.name]}" if part.name in inferred else "") for part in piece.parts]
        if piece.joint is not None:
            moves.append(f"slides itself {_motion(piece.joint)}{_fixtures(piece.fixtures)}")
        lines.append(f"  {'/'.join(piece.types)} {piece.name}: {'; '.join(moves)}")
    if semantic_map.places:
        faced = sorted({p.in_front_of for p in semantic_map.places if p.name in inferred and p.in_front_of})
        lines.append(f"  places: {len(semantic_map.places) - generated} given, {generated} generated"
                     + (f" (in front of {', '.join(faced)})" if faced else ""))
    shafts: dict[str, list[str]] = {}
    for elevator in semantic_map.elevators:
        shafts.setdefault(elevator.shaft, []).append(
            f"{elevator.name} (floor {semantic_map.level(elevator.level).floor_number})")
    for shaft, doors in shafts.items():
        lines.append(f"  elevator {shaft}: {', '.join(doors)}")
    for obj in semantic_map.objects:
        pose = semantic_map.pose_of(obj.name)
        where = f"at ({pose.x:.2f}, {pose.y:.2f}, {pose.z:.2f})" if pose is not None else "never perceived"
        logo = f", logo {obj.logo}" if obj.logo else ""
        lines.append(f"  {obj.name} ({'/'.join(obj.types)}{logo}) {where}")
    if contents.warnings:
        lines.append(f"  {len(contents.warnings)} warning(s), logged above, once each")
    return "\n".join(lines)


def _motion(joint: Joint) -> str:
    """How a door swings or a drawer slides, in a few words."""
    limits = ("limits not in the map" if joint.lower is None or joint.upper is None else
              f"{joint.lower:g} to {joint.upper:g} {'rad' if joint.kind == 'hinged' else 'm'}")
    return ("({}, joint {}: axis ({:+.2f}, {:+.2f}, {:+.2f}) through ({:.2f}, {:.2f}, {:.2f}), {})"
            .format(joint.kind, joint.name, *joint.axis, *joint.origin, limits))


def _fixtures(fixtures: tuple[Fixture, ...]) -> str:
    return f" with {', '.join(f.name for f in fixtures)}" if fixtures else ""
