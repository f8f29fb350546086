"""Simulation speed on the default building: prints JSON.

    DRAKE_ALLOW_NETWORK=none .venv/bin/python benchmarks/bench_sim.py [--objects 4] [--ik-poses 50]

Measures:
- real-time factor (simulated / wall seconds) while the PR2 drives between the two places of the
  first floor that are farthest apart, with `--objects` cups standing on tables
  (10 ms steps, SAP); and while it rides the elevator from floor 1 to floor 2;
- A* on the 0.1 m occupancy grid: median plan time between places of one floor;
- the PR2's head camera in the default building: render time per 640x480 RGB-D frame, looking along the
  restaurant counter (floor 1) and the lab-kitchen table (floor 3), the head set straight to each aim
  (`head_camera`);
- D2's figures on the tabletop scene: render time per 640x480 RGB-D frame, SIFT detection time,
  IK solve time (median) and success rate over reachable cup poses.
"""
from __future__ import annotations

import argparse
import itertools
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("DRAKE_ALLOW_NETWORK", "none")

from executive.drake.bench_support import benchmark_ik, benchmark_render, benchmark_sift  # noqa: E402
from executive.drake.camera import capture  # noqa: E402
from executive.drake.robot import DrakeRobot  # noqa: E402
from executive.robot import ActionState, PlanarPose, RobotAction  # noqa: E402
from executive.world_spec import WorldObject  # noqa: E402
from knowledge.maps import load_map  # noqa: E402
from knowledge.semantic_map import SemanticMap  # noqa: E402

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


def bench_head_camera(n_frames: int) -> dict[str, float]:
    """Wall time per frame of the robot's own head camera in the building, at two places on two floors."""
    semantic_map = load_map(None)
    times = []
    for place_name in ("f1-restaurant-counter-north", "f3-lab-kitchen-table-north"):
        place = semantic_map.entity(place_name)
        furniture = semantic_map.entity(place.in_front_of)
        floor = semantic_map.level(place.level).floor_number
        robot = DrakeRobot.create(semantic_map, [], PlanarPose(floor, place.pose.x, place.pose.y, place.pose.yaw),
                                  output_dir=Path(tempfile.mkdtemp(prefix="bench-camera-")))
        plant, context = robot.sim.plant, robot.sim.plant_context
        top = furniture.pose.z + furniture.size.height / 2
        capture(robot.sim.camera, robot.sim.context)  # the first frame sets the renderer up
        for k in range(n_frames):
            along = (k / max(n_frames - 1, 1) - 0.5) * furniture.size.depth  # sweep the top along x
            pan, tilt = robot.head_angles((furniture.pose.x + along, furniture.pose.y, top))
            plant.GetJointByName("head_pan_joint", robot.sim.world.robot).set_angle(context, pan)
            plant.GetJointByName("head_tilt_joint", robot.sim.world.robot).set_angle(context, tilt)
            start = time.perf_counter()
            capture(robot.sim.camera, robot.sim.context)
            times.append(time.perf_counter() - start)
    return {"render_median_s": round(statistics.median(times), 4), "render_max_s": round(max(times), 4),
            "frames": len(times)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=4, help="cups on the first floor's tables")
    parser.add_argument("--ik-poses", type=int, default=50)
    parser.add_argument("--frames", type=int, default=20)
    args = parser.parse_args()
    result = {"driving": bench_driving(args.objects), "head_camera": bench_head_camera(args.frames),
              "render": benchmark_render(args.frames), "sift": benchmark_sift(), "ik": benchmark_ik(args.ik_poses)}
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
