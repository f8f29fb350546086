"""Inspect a semantic map: what it holds, its export as one OWL file (for Protégé), a HermiT check."""
from __future__ import annotations

import argparse
import logging
from collections import Counter
from pathlib import Path

from executive.cli import SUBCOMMANDS
from executive.commands.knowledge_options import INPUT_ERRORS
from executive.errors import InputError
from executive.run_directory import check_output_file
from knowledge.maps import load_map_with_store
from knowledge.reasoning import InconsistentMap, ReasonerUnavailable, check_consistency
from knowledge.semantic_map import SemanticMap

log = logging.getLogger(__name__)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("map", help=SUBCOMMANDS["map"], description=__doc__)
    parser.add_argument("--map", metavar="FILE", help="building (YAML) or KnowRob map (.owl/.owl.in); "
                                                      "default: the project's building")
    parser.add_argument("--owl", metavar="OUT", type=Path,
                        help="write ontology and individuals to one RDF/XML file that Protégé opens")
    parser.add_argument("--check", action="store_true",
                        help="run the HermiT reasoner (needs Java): reject a map that contradicts the ontology")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.owl is not None:
        check_output_file("--owl", args.owl)
    try:
        semantic_map, store = load_map_with_store(args.map)
        if args.check:
            report = check_consistency(store)
            print(f"consistent (HermiT); {len(report.inferred_types)} individual(s) gained inferred types")
    except (*INPUT_ERRORS, InconsistentMap, ReasonerUnavailable) as error:
        raise InputError(str(error)) from None
    if args.owl is not None:
        try:
            store.save(args.owl)
        except OSError as error:  # the message would name the store's temporary file, not the option
            raise InputError(f"--owl {args.owl}: cannot write it ({error.strerror})") from None
        log.info("wrote %s", args.owl)
    print(summary(semantic_map))
    return 0


def summary(semantic_map: SemanticMap) -> str:
    """A few lines a person reads to see what a map holds, floor by floor."""
    lines = [f"{semantic_map.name}: {len(semantic_map.levels)} levels, {len(semantic_map.rooms)} rooms, "
             f"{len(semantic_map.elevators)} elevator doors, {len(semantic_map.furniture)} pieces of furniture, "
             f"{len(semantic_map.places)} places, {len(semantic_map.objects)} objects, "
             f"{len(semantic_map.people)} people"]
    for level in sorted(semantic_map.levels, key=lambda l: l.floor_number):
        types = Counter(t for room in semantic_map.rooms_on(level.name) for t in room.types)
        described = ", ".join(f"{count} {name}" for name, count in sorted(types.items()))
        lines.append(f"  floor {level.floor_number} ({level.name}, z {level.pose.z:.2f} m): {described or 'no rooms'}")
    for obj in semantic_map.objects:
        pose = semantic_map.pose_of(obj.name)
        where = f"at ({pose.x:.2f}, {pose.y:.2f}, {pose.z:.2f})" if pose is not None else "never perceived"
        logo = f", logo {obj.logo}" if obj.logo else ""
        lines.append(f"  {obj.name} ({'/'.join(obj.types)}{logo}) {where}")
    return "\n".join(lines)
