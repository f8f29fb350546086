"""Ranking speed on a generated building: prints JSON with load times and per-query medians.

    .venv/bin/python benchmarks/bench_rank.py [--floors 20 --rooms 50 --places 4 --queries 50]

Measures: writing and loading the building (knowledge.maps.load_map), building the knowledge base
(path-cost and ranking indices), and the median wall time of one full query — rank every room, and
every place, for an object term from a random robot pose (term resolution, P(ρ|x), path costs,
utilities, sort and result rows included). The first query per object class fills the probability
cache; it is reported separately.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from knowledge.commonsense import LidstoneModel, load_tuples  # noqa: E402
from knowledge.generated import write_generated_building  # noqa: E402
from knowledge.location_model import LocationModel  # noqa: E402
from knowledge.maps import load_map  # noqa: E402
from knowledge.path_cost import RobotLocation  # noqa: E402
from knowledge.predicates import KnowledgeBase  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--floors", type=int, default=20)
    parser.add_argument("--rooms", type=int, default=50, help="rooms per floor")
    parser.add_argument("--places", type=int, default=4, help="places per room")
    parser.add_argument("--queries", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory) / "generated.yaml"
        started = time.perf_counter()
        write_generated_building(path, floors=args.floors, rooms_per_floor=args.rooms,
                                 places_per_room=args.places, seed=args.seed)
        write_s = time.perf_counter() - started
        started = time.perf_counter()
        semantic_map = load_map(path)
        load_s = time.perf_counter() - started

    started = time.perf_counter()
    model = LocationModel({"commonsense": LidstoneModel.from_tuples(load_tuples())}, hierarchy=semantic_map.hierarchy)
    kb = KnowledgeBase(semantic_map, model)
    index_s = time.perf_counter() - started

    rng = np.random.default_rng(args.seed)
    xs = [p.pose.x for p in semantic_map.places]
    ys = [p.pose.y for p in semantic_map.places]
    floors = [level.floor_number for level in semantic_map.levels]
    poses = [RobotLocation(int(rng.choice(floors)), float(rng.uniform(min(xs), max(xs))),
                           float(rng.uniform(min(ys), max(ys)))) for _ in range(args.queries)]

    started = time.perf_counter()
    kb.rank_rooms("sandwich", poses[0])
    first_s = time.perf_counter() - started
    timings: dict[str, list[float]] = {"rank_rooms": [], "rank_places": []}
    for term, pose in zip(["sandwich", "mug", "cup"] * args.queries, poses):
        for name, query in (("rank_rooms", kb.rank_rooms), ("rank_places", kb.rank_places)):
            started = time.perf_counter()
            query(term, pose)
            timings[name].append(time.perf_counter() - started)

    print(json.dumps({
        "building": {"floors": args.floors, "rooms_per_floor": args.rooms, "places_per_room": args.places,
                     "rooms": len(semantic_map.rooms), "places": len(semantic_map.places),
                     "elevators": len(semantic_map.elevators)},
        "write_building_s": round(write_s, 3),
        "load_map_s": round(load_s, 3),
        "build_index_s": round(index_s, 3),
        "first_query_ms": round(first_s * 1000, 2),
        "queries": args.queries,
        "median_rank_rooms_ms": round(statistics.median(timings["rank_rooms"]) * 1000, 2),
        "median_rank_places_ms": round(statistics.median(timings["rank_places"]) * 1000, 2),
        "max_rank_places_ms": round(max(timings["rank_places"]) * 1000, 2),
    }, indent=2))


if __name__ == "__main__":
    main()
