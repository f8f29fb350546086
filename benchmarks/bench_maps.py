"""Semantic-map speed: prints JSON with the times to write, load, store, save and re-import maps.

    .venv/bin/python benchmarks/bench_maps.py [--floors 20 --rooms 50 --places 4] [--eng2 PATH] [--reasoner]

Measures on a generated building: writing the YAML (knowledge.generated), load_map (YAML parse,
checks, index), load_map_with_store (plus every individual in the owlready2 World), saving the store
as RDF/XML, re-importing that file through the KnowRob importer, and 100 recorded observations
reaching the store. With --eng2 also the import of a KnowRob map; with --reasoner a HermiT
consistency check of the default building.
"""
from __future__ import annotations

import argparse
import json
import logging
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from knowledge.generated import write_generated_building  # noqa: E402
from knowledge.maps import load_map, load_map_with_store  # noqa: E402
from knowledge.model import Pose  # noqa: E402


def timed(function, *args):
    started = time.perf_counter()
    result = function(*args)
    return result, round(time.perf_counter() - started, 3)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--floors", type=int, default=20)
    parser.add_argument("--rooms", type=int, default=50, help="rooms per floor")
    parser.add_argument("--places", type=int, default=4, help="places per room")
    parser.add_argument("--eng2", type=Path, help="a KnowRob map to time the import of, e.g. ../shared/data/knowrob/eng2.owl.in")
    parser.add_argument("--reasoner", action="store_true", help="also time HermiT on the default building")
    args = parser.parse_args()
    logging.basicConfig(level=logging.ERROR)
    result: dict[str, object] = {"floors": args.floors, "rooms_per_floor": args.rooms, "places_per_room": args.places}
    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory) / "generated.yaml"
        _, result["write_yaml_s"] = timed(write_generated_building, path, args.floors, args.rooms, args.places)
        semantic_map, result["load_map_s"] = timed(load_map, path)
        result["rooms"], result["places"] = len(semantic_map.rooms), len(semantic_map.places)
        (semantic_map, store), result["load_map_with_store_s"] = timed(load_map_with_store, path)
        cup = semantic_map.objects[0].name
        started = time.perf_counter()
        for i in range(100):
            semantic_map.record_observation(cup, Pose(1.0 + 0.01 * i, 2.0, 0.8), 1767230000.0 + i)
        result["observation_to_store_ms"] = round((time.perf_counter() - started) * 10, 3)
        owl = Path(directory) / "generated.owl"
        _, result["save_owl_s"] = timed(store.save, owl)
        result["owl_mb"] = round(owl.stat().st_size / 1e6, 1)
        _, result["reimport_owl_s"] = timed(load_map, owl)
    if args.eng2:
        eng2, result["eng2_import_s"] = timed(load_map, args.eng2)
        result["eng2_rooms"] = len(eng2.rooms)
    if args.reasoner:
        from knowledge.reasoning import check_consistency

        _, store = load_map_with_store()
        _, result["hermit_default_building_s"] = timed(check_consistency, store)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
