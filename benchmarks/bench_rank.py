"""Ranking speed on a generated building: prints JSON with load times and per-query medians.

    .venv/bin/python benchmarks/bench_rank.py [--floors 20 --rooms 50 --places 4 --queries 50]
        [--mission-floors 10 --mission-rooms 30 --orders paper-eu,nearest,optimal --repeats 5] [--missions 100]

Measures: writing and loading the building (knowledge.maps.load_map), building the knowledge base
(path-cost and ranking indices), and the median wall time of one full query — rank every room, and
every place, for an object term from a random robot pose (term resolution, P(ρ|x), path costs,
utilities, sort and result rows included; `_cpu_ms`: the process's CPU time, which a loaded machine
disturbs less). The first query per object class fills the probability cache; it is reported separately.

`learned` is the same query once the robot has learned the building: an experience store holding
--missions missions (a sighting of the object at a random place each; every tenth mission saw nothing and
left 20 misses): `cached_rank_places_ms`, the median query while nothing new is recorded, and
`after_update_rank_places_ms`, the median query right after a mission's outcome was recorded (the store's
evidence read again and the posterior, its EM for the missions that saw nothing included, recomputed).

`container_map` is a kitchen with containers (--container-map, default the TUM kitchen's KnowRob map where
../shared/data holds it; --container-only measures it alone): `knowledge_base_ms`, the median wall time of building
the knowledge base over the loaded map (the ranker's indices; the insides' inspection times where they are
worked out eagerly), `rank_places_ms`, one `rank` of the places for a Cup after that, and `rank_insides_ms`, the first
ranking of the insides (what works the inspection times out where they are lazy), each over --repeats fresh bases.

`mission_rank` is the ranking as a mission does it: the commonsense RankCandidates leaf of the tree
(py_trees, a Cup from a robot standing at the first place) on the project's building and on a generated
one (--mission-floors x --mission-rooms x --places), per search order: `first_update_ms`, the median wall
time of the leaf's first update() (what the tick that ranks waits for), `ranked_ms`, the median time until
the leaf has its candidates in order (a planner's order may arrive ticks later), and `ticks`.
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

import py_trees  # noqa: E402
from py_trees.common import Access, Status  # noqa: E402

from executive.contract.robot import PlanarPose  # noqa: E402
from knowledge.building_model import Miss, SearchOutcome, Sighting  # noqa: E402
from knowledge.commonsense import LidstoneModel, load_tuples  # noqa: E402
from knowledge.generated import write_generated_building  # noqa: E402
from knowledge.location_model import LocationModel  # noqa: E402
from knowledge.maps import load_map  # noqa: E402
from knowledge.path_cost import RobotLocation  # noqa: E402
from knowledge.predicates import KnowledgeBase  # noqa: E402
from trees import blackboard_keys as keys  # noqa: E402
from trees.context import EventRecorder, MissionContext  # noqa: E402
from trees.queries import RankCandidates  # noqa: E402


class StandingRobot:
    """A robot that only stands somewhere: all the ranking leaf asks of one is its pose."""

    def __init__(self, pose: PlanarPose):
        self._pose = pose

    def pose(self) -> PlanarPose:
        return self._pose


def time_rank_leaf(kb: KnowledgeBase, order: str, repeats: int) -> dict[str, float]:
    """Median first-update and until-ranked wall times of the commonsense RankCandidates leaf, and its ticks."""
    place = kb.map.places[0]
    robot = StandingRobot(PlanarPose(kb.map.level(place.level).floor_number, place.pose.x, place.pose.y))
    board = py_trees.blackboard.Client(name="bench")
    for key in (keys.SEARCH_SPACE, keys.SEARCHED):
        board.register_key(f"{keys.NAMESPACE}/{key}", access=Access.WRITE)
    board.set(f"{keys.NAMESPACE}/{keys.SEARCH_SPACE}", keys.SearchSpace("places", kb.concept("Cup")))
    board.set(f"{keys.NAMESPACE}/{keys.SEARCHED}", [])
    first, ranked, ticks = [], [], []
    for _ in range(repeats):
        leaf = RankCandidates("Rank places", order)
        leaf.setup(context=MissionContext(robot, kb, EventRecorder()))
        started = time.perf_counter()
        leaf.tick_once()
        first.append(time.perf_counter() - started)
        count = 1
        while leaf.status == Status.RUNNING:
            leaf.tick_once()
            count += 1
        ranked.append(time.perf_counter() - started)
        ticks.append(count)
        if leaf.status != Status.SUCCESS:
            raise RuntimeError(f"ranking in {order} order ended {leaf.status}: {leaf.feedback_message}")
    return {"first_update_ms": round(statistics.median(first) * 1000, 2),
            "ranked_ms": round(statistics.median(ranked) * 1000, 2), "ticks": int(statistics.median(ticks))}


def time_learned_queries(building: Path, missions: int, poses: list[RobotLocation], seed: int) -> dict[str, float]:
    """Median rank_places times with an experience store of `missions` missions: cached, and after an update."""
    rng = np.random.default_rng(seed)
    with tempfile.TemporaryDirectory() as directory:
        kb = KnowledgeBase.load(building, experience_path=Path(directory) / "experience.sqlite")
        places = kb.map.places

        def outcome(k: int) -> SearchOutcome:
            picks = [places[int(i)] for i in rng.integers(len(places), size=20)]
            if k % 10 == 9:
                return SearchOutcome("Cup", misses=tuple(Miss(p.name, p.room, 1.0, 0.9) for p in picks))
            return SearchOutcome("Cup", (Sighting(picks[0].name, picks[0].room),))

        for k in range(missions):
            kb.record_outcome(outcome(k), mission=f"mission-{k}")
        cached, updated, updated_cpu = [], [], []
        for k, pose in enumerate(poses):
            started = time.perf_counter()
            kb.rank_places("cup", pose)
            cached.append(time.perf_counter() - started)
            kb.record_outcome(outcome(k), mission=f"mission-{missions + k}")
            started, started_cpu = time.perf_counter(), time.process_time()
            kb.rank_places("cup", pose)
            updated.append(time.perf_counter() - started)
            updated_cpu.append(time.process_time() - started_cpu)
        kb.experience.close()
    return {"missions": missions, "cached_rank_places_ms": round(statistics.median(cached) * 1000, 2),
            "after_update_rank_places_ms": round(statistics.median(updated) * 1000, 2),
            "after_update_rank_places_cpu_ms": round(statistics.median(updated_cpu) * 1000, 2),
            "max_after_update_rank_places_ms": round(max(updated) * 1000, 2)}


CONTAINER_MAP = Path(__file__).resolve().parents[2] / "shared" / "data" / "knowrob" / "maps" / \
    "ias_semantic_map.2014-06.iasIRI.owl"


def time_container_map(path: Path, repeats: int) -> dict[str, float]:
    """The container_map figures of the module docstring (medians over `repeats` fresh knowledge bases)."""
    semantic_map = load_map(path)
    model = LocationModel({"commonsense": LidstoneModel.from_tuples(load_tuples())}, hierarchy=semantic_map.hierarchy)
    place = semantic_map.places[0]
    robot = RobotLocation(semantic_map.level(place.level).floor_number, place.pose.x, place.pose.y)
    timings: dict[str, list[float]] = {"knowledge_base_ms": [], "rank_places_ms": [], "rank_insides_ms": []}
    for _ in range(repeats):
        started = time.perf_counter()
        kb = KnowledgeBase(semantic_map, model)
        timings["knowledge_base_ms"].append(time.perf_counter() - started)
        started = time.perf_counter()
        kb.rank_places("cup", robot)
        timings["rank_places_ms"].append(time.perf_counter() - started)
        started = time.perf_counter()
        kb.rank_insides("cup", robot)
        timings["rank_insides_ms"].append(time.perf_counter() - started)
    return {"map": path.name, "insides": len(semantic_map.insides), "repeats": repeats,
            **{name: round(1000 * statistics.median(values), 1) for name, values in timings.items()}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--floors", type=int, default=20)
    parser.add_argument("--rooms", type=int, default=50, help="rooms per floor")
    parser.add_argument("--places", type=int, default=4, help="places per room")
    parser.add_argument("--queries", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--mission-floors", type=int, default=10, help="floors of the mission ranking's building")
    parser.add_argument("--mission-rooms", type=int, default=30, help="rooms per floor of that building")
    parser.add_argument("--orders", default="paper-eu,nearest,optimal", help="search orders of the mission ranking")
    parser.add_argument("--repeats", type=int, default=5, help="mission rankings per order (the median is reported)")
    parser.add_argument("--missions", type=int, default=100, help="missions in the experience store of `learned`")
    parser.add_argument("--container-map", type=Path, default=CONTAINER_MAP, help="a map with containers")
    parser.add_argument("--container-only", action="store_true", help="measure the container map alone")
    args = parser.parse_args()
    container = time_container_map(args.container_map, args.repeats) if args.container_map.exists() else None
    if args.container_only:
        print(json.dumps({"container_map": container}, indent=2))
        return

    directory = tempfile.TemporaryDirectory()
    path = Path(directory.name) / "generated.yaml"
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
    timings: dict[str, list[float]] = {"rank_rooms": [], "rank_places": [], "rank_places_cpu": []}
    for term, pose in zip(["sandwich", "mug", "cup"] * args.queries, poses):
        for name, query in (("rank_rooms", kb.rank_rooms), ("rank_places", kb.rank_places)):
            started, started_cpu = time.perf_counter(), time.process_time()
            query(term, pose)
            timings[name].append(time.perf_counter() - started)
            if name == "rank_places":
                timings["rank_places_cpu"].append(time.process_time() - started_cpu)

    learned = time_learned_queries(path, args.missions, poses, args.seed)
    directory.cleanup()

    mission_rank = {}
    with tempfile.TemporaryDirectory() as directory:
        mission_building = write_generated_building(Path(directory) / "mission.yaml", floors=args.mission_floors,
                                                    rooms_per_floor=args.mission_rooms,
                                                    places_per_room=args.places, seed=args.seed)
        for name, building in (("default", None), ("generated", mission_building)):
            mission_kb = KnowledgeBase.load(building)
            mission_rank[name] = {"places": len(mission_kb.map.places),
                                  **{order: time_rank_leaf(mission_kb, order, args.repeats)
                                     for order in args.orders.split(",")}}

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
        "median_rank_places_cpu_ms": round(statistics.median(timings["rank_places_cpu"]) * 1000, 2),
        "max_rank_places_ms": round(max(timings["rank_places"]) * 1000, 2),
        "learned": learned,
        "mission_rank": mission_rank,
        "container_map": container,
    }, indent=2))


if __name__ == "__main__":
    main()
