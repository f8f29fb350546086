"""Simulation speed on the default building, and the detector's reliability by distance: prints JSON.

    DRAKE_ALLOW_NETWORK=none .venv/bin/python benchmarks/bench_sim.py [--objects 4] [--ik-poses 50]
    DRAKE_ALLOW_NETWORK=none .venv/bin/python benchmarks/bench_sim.py --detection [--samples 24] [--seed 0]

Measures:
- real-time factor (simulated / wall seconds) while the PR2 drives between the two places of the
  first floor that are farthest apart, with `--objects` cups standing on tables
  (10 ms steps, SAP); and while it rides the elevator from floor 1 to floor 2;
- A* on the 0.1 m occupancy grid: median plan time between places of one floor;
- D2's figures on the tabletop scene: render time per 640x480 RGB-D frame, SIFT detection time,
  IK solve time (median) and success rate over reachable cup poses.

`--detection` measures instead how often the PR2's own perception (head pointed by its kinematics, the
head camera rendered, the detector on the image alone) reports a cup and a sandwich standing on a table
at each horizontal distance from the base (`bench_detection`): the table that knowledge/robot_profile.py
keeps as DETECTION_MEASURED, from which the learning model takes how much a miss says.
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("DRAKE_ALLOW_NETWORK", "none")

import numpy as np  # noqa: E402
from pydrake.math import RigidTransform, RollPitchYaw  # noqa: E402

from executive.drake.bench_support import benchmark_ik, benchmark_render, benchmark_sift  # noqa: E402
from executive.drake.robot import DrakeRobot  # noqa: E402
from executive.robot import ActionState, ObjectQuery, PlanarPose, RobotAction  # noqa: E402
from executive.world_spec import WorldObject  # noqa: E402
from knowledge.maps import load_map  # noqa: E402
from knowledge.model import Furniture, Level, MapContents, Place, Pose, Room, Size  # noqa: E402
from knowledge.robot_profile import PR2  # noqa: E402
from knowledge.semantic_map import SemanticMap, TypeHierarchy  # noqa: E402

LOGOS = ("orbit", "stripes", "chevron")


def _objects_on_tables(semantic_map: SemanticMap, level: str, count: int) -> list[WorldObject]:
    tables = [f for f in semantic_map.furniture if f.level == level and semantic_map.has_type(f.name, "Table-PieceOfFurniture")]
    objects = []
    for k, table in enumerate(itertools.islice(itertools.cycle(tables), count)):
        top = (table.pose.x + 0.1 * (k // len(tables)), table.pose.y, table.pose.z + table.size.height / 2)
        objects.append(WorldObject(f"cup-{k}", "Cup", top, logo=LOGOS[k % len(LOGOS)]))
    return objects


def _timed(robot: DrakeRobot, action: RobotAction) -> dict[str, float]:
    sim_start, wall_start = robot.sim.time, robot.sim.wall_time
    while (update := action.advance()).state is ActionState.RUNNING:
        pass
    if update.state is not ActionState.SUCCEEDED:
        raise RuntimeError(f"{action.name} failed during the benchmark: {update.message}")
    simulated, wall = robot.sim.time - sim_start, robot.sim.wall_time - wall_start
    return {"sim_s": round(simulated, 2), "wall_s": round(wall, 3), "real_time_factor": round(simulated / wall, 1)}


def bench_driving(n_objects: int) -> dict[str, object]:
    semantic_map = load_map(None)
    level = semantic_map.level_by_floor(1)
    places = [p for p in semantic_map.places if p.level == level.name]
    a, b = max(itertools.combinations(places, 2), key=lambda pair: pair[0].pose.planar_distance(pair[1].pose))
    objects = _objects_on_tables(semantic_map, level.name, n_objects)
    start = time.perf_counter()
    robot = DrakeRobot.create(semantic_map, objects, PlanarPose(1, a.pose.x, a.pose.y, a.pose.yaw),
                              output_dir=Path(tempfile.mkdtemp(prefix="bench-sim-")))
    build = time.perf_counter() - start
    grid = robot.grid(level.name)
    plan_times = []
    for p, q in itertools.islice(itertools.combinations(places, 2), 30):
        grid._cache.clear()
        t = time.perf_counter()
        grid.plan(p.pose.xy(), q.pose.xy())
        plan_times.append(time.perf_counter() - t)
    drive = _timed(robot, robot.navigate_to(PlanarPose(1, b.pose.x, b.pose.y, b.pose.yaw)))
    ride = _timed(robot, robot.use_elevator(2))
    return {"build_world_s": round(build, 3), "objects": len(objects),
            "drive": {**drive, "distance_m": round(robot.stats().travel_distance, 1)},
            "elevator_ride": ride, "astar_median_s": round(statistics.median(plan_times), 4),
            "grid_cells": grid.blocked.size}


DETECTION_DISTANCES = (0.6, 0.9, 1.2, 1.6, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0)  # m, base centre to object
DETECTION_TABLE_TOP = 0.75  # m: the height of the project's tables and desks
AIM_SPREAD = 0.5  # the head's aim is off the object by up to this fraction of the image's half-width
HIT_RADIUS = 0.10  # m: a detection this close to where the object stood (in the plane) reports it


def _detection_hall(depth: float, width: float) -> tuple[SemanticMap, PlanarPose]:
    """One room with one very large table, and the robot at a place in front of its near edge, facing it."""
    level = Level("L1", 1, Pose(depth / 2, width / 2, 0.0), Size(depth + 4.0, width + 2.0, 3.0))
    room = Room("hall", ("Kitchen",), None, "L1", Pose(depth / 2 + 1.0, width / 2, 0.0), Size(depth + 2.0, width, 3.0))
    table = Furniture("bench", ("Table",), "hall", "L1", Pose(2.0 + depth / 2 - 1.0, width / 2, DETECTION_TABLE_TOP / 2),
                      Size(depth - 2.0, width - 2.0, DETECTION_TABLE_TOP))
    stand_x = table.pose.x - table.size.depth / 2 - PR2.place_standoff
    place = Place("bench-front", "hall", "L1", Pose(stand_x, width / 2, 0.0, 0.0), in_front_of="bench")
    contents = MapContents("detection-hall", levels=[level], rooms=[room], furniture=[table], places=[place])
    return SemanticMap(contents, TypeHierarchy({})), PlanarPose(1, stand_x, width / 2, 0.0)


def bench_detection(samples: int, seed: int = 0, distances: tuple[float, ...] = DETECTION_DISTANCES) -> dict[str, object]:
    """Detection rate of a cup and of a sandwich per horizontal distance from the PR2's base.

    Per sample the object stands on the table at that distance, on a bearing within the middle of the
    camera's horizontal field of view and at a random yaw; the head is aimed near it (off by up to
    AIM_SPREAD of the image's half-width, as the looks over a table top leave it) and the robot's perceive
    action renders and detects. The other object waits on the table behind the robot's back."""
    rng = np.random.default_rng(seed)
    far = distances[-1]
    semantic_map, start = _detection_hall(depth=far + 3.0, width=2 * far + 2.0)
    classes = {"Cup": WorldObject("cup", "Cup", (0.0, 0.0, 0.0), logo="orbit"),
               "Sandwich": WorldObject("sandwich", "Sandwich", (0.0, 0.0, 0.0))}
    parked = {name: (start.x - 1.5, start.y + offset, 0.0) for name, offset in (("cup", -0.5), ("sandwich", 0.5))}
    objects = [WorldObject(o.name, o.object_class, parked[o.name], logo=o.logo) for o in classes.values()]
    robot = DrakeRobot.create(semantic_map, objects, start, output_dir=Path(tempfile.mkdtemp(prefix="bench-detect-")))
    plant, context, bodies = robot.sim.plant, robot.sim.plant_context, robot.sim.world.objects
    half_fov = PR2.camera.fov_x / 2
    rates: dict[str, list[float]] = {}
    for object_class, obj in classes.items():
        rates[object_class] = []
        for distance in distances:
            hits = 0
            for _ in range(samples):
                bearing = float(rng.uniform(-0.5, 0.5)) * half_fov
                x, y = start.x + distance * np.cos(bearing), start.y + distance * np.sin(bearing)
                plant.SetFreeBodyPose(context, bodies[obj.name], RigidTransform(
                    RollPitchYaw(0.0, 0.0, float(rng.uniform(0, 2 * np.pi))), [x, y, DETECTION_TABLE_TOP]))
                aside = float(rng.uniform(-AIM_SPREAD, AIM_SPREAD)) * distance * np.tan(half_fov)
                aim = (x - aside * np.sin(bearing), y + aside * np.cos(bearing), DETECTION_TABLE_TOP + 0.05)
                action = robot.perceive(aim, ObjectQuery(object_class))
                while (update := action.advance()).state is ActionState.RUNNING:
                    pass
                result = update.result if update.state is ActionState.SUCCEEDED else None
                seen = getattr(result, "detections", result) or []  # a list of detections, or a result holding them
                hits += any(d.object_class == object_class and math.hypot(d.position[0] - x, d.position[1] - y)
                            <= HIT_RADIUS for d in seen)
            rates[object_class].append(round(hits / samples, 3))
        plant.SetFreeBodyPose(context, bodies[obj.name], RigidTransform(list(parked[obj.name])))
    return {"distances_m": list(distances), "samples_per_distance": samples, "seed": seed,
            "detection_rate": rates, "date": time.strftime("%Y-%m-%d")}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=4, help="cups on the first floor's tables")
    parser.add_argument("--ik-poses", type=int, default=50)
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--detection", action="store_true", help="measure the detection rate by distance instead")
    parser.add_argument("--samples", type=int, default=24, help="--detection: images per class and distance")
    parser.add_argument("--seed", type=int, default=0, help="--detection: seed of the object and aim draws")
    args = parser.parse_args()
    if args.detection:
        result = {"detection": bench_detection(args.samples, args.seed)}
    else:
        result = {"driving": bench_driving(args.objects), "render": benchmark_render(args.frames),
                  "sift": benchmark_sift(), "ik": benchmark_ik(args.ik_poses)}
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
