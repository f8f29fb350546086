"""Simulation speed on the default building, and the detector's reliability by distance: prints JSON.

    DRAKE_ALLOW_NETWORK=none .venv/bin/python benchmarks/bench_sim.py [--objects 4] [--ik-poses 50]
    DRAKE_ALLOW_NETWORK=none .venv/bin/python benchmarks/bench_sim.py --detection [--samples 24] [--seed 0]
        [--classes Cup,Kettle] [--distances 0.6,0.9,1.2]

Measures:
- real-time factor (simulated / wall seconds) while the PR2 drives between the two places of the
  first floor that are farthest apart, with `--objects` cups standing on tables
  (10 ms steps, SAP); and while it rides the elevator from floor 1 to floor 2;
- footprint planning on the 0.1 m occupancy grid: the level's grid build, and the median and
  slowest plan between places of one floor (from one place's pose to another's, cold: no search
  or heuristic of an earlier plan reused);
- the PR2's two head cameras in the default building (the wide search camera and the narrow one): render
  time per 640x480 RGB-D frame of each, looking along the restaurant counter (floor 1) and the lab-kitchen
  table (floor 3), the head set straight to each aim (`head_camera`);
- D2's figures on the tabletop scene: render time per 640x480 RGB-D frame, SIFT detection time,
  IK solve time (median) and success rate over reachable cup poses, the torso height chosen by the plan;
- stance search (`find_stance`): wall time and verdicts for cups drawn uniformly over the tops of the
  first floor's furniture (5 cm in from the edges), the robot at the first place facing that furniture.

The cameras render with the engine executive/drake/camera.py picks (Drake's RenderEngineGl where an X display
or Xvfb is at hand, reported as `render_engine`); `OBJSEARCH_RENDER_ENGINE=vtk` measures RenderEngineVtk (EGL).

`--detection` measures instead, for each head camera, how often the PR2's own perception (head pointed by
its kinematics, the camera rendered, the detector on the image alone) reports an object of each registered
class (executive/drake/object_classes.py; `--classes` to choose) standing on a table at each horizontal
distance from the base, how far off it puts them and how often it calls them another class: `confusion`
[true][reported] counts the images in which a query for `reported` reports an object of that very class
where the `true` one stands (a Cup query reports a mug as DrinkingMug: no confusion) (`bench_detection`). The search camera's rates are the table that
knowledge/robot_profile.py keeps as DETECTION_MEASURED, from which the learning model takes how much a
miss says (a search looks with that camera).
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

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("DRAKE_ALLOW_NETWORK", "none")

from pydrake.math import RigidTransform, RollPitchYaw  # noqa: E402

from benchmarks.support import benchmark_ik, benchmark_render, benchmark_sift  # noqa: E402
from executive.drake.camera import CameraFrame, capture, render_engine  # noqa: E402
from executive.drake.object_classes import CLASSES  # noqa: E402
from executive.drake.robot import DrakeRobot  # noqa: E402
from executive.drake.navigation import stop_base  # noqa: E402
from executive.contract.robot import NARROW, SEARCH, ActionState, ObjectQuery, PlanarPose, RobotAction, Surface  # noqa: E402
from executive.contract.world_spec import WorldObject  # noqa: E402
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
    """Simulated seconds per wall second of stepping, and per CPU second of the whole action (which a
    machine shared with other work disturbs less)."""
    sim_start, wall_start, cpu_start = robot.sim.time, robot.sim.wall_time, time.process_time()
    while (update := action.advance()).state is ActionState.RUNNING:
        pass
    if update.state is not ActionState.SUCCEEDED:
        raise RuntimeError(f"{action.name} failed during the benchmark: {update.message}")
    simulated, wall, cpu = robot.sim.time - sim_start, robot.sim.wall_time - wall_start, time.process_time() - cpu_start
    return {"sim_s": round(simulated, 2), "wall_s": round(wall, 3), "real_time_factor": round(simulated / wall, 1),
            "sim_per_cpu_s": round(simulated / cpu, 1)}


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
    t = time.perf_counter()
    grid = robot.base.grid(level.name)
    grid.components()
    grid_build = time.perf_counter() - t
    plan_times = []
    for p, q in itertools.islice(itertools.combinations(places, 2), 30):
        grid._cache.clear()
        grid._heuristics.clear()
        t = time.perf_counter()
        grid.plan(p.pose.xy(), q.pose.xy(), p.pose.yaw, q.pose.yaw)
        plan_times.append(time.perf_counter() - t)
    drive = _timed(robot, robot.navigate_to(PlanarPose(1, b.pose.x, b.pose.y, b.pose.yaw)))
    ride = _timed(robot, robot.use_elevator(2))
    return {"build_world_s": round(build, 3), "objects": len(objects),
            "drive": {**drive, "distance_m": round(robot.stats().travel_distance, 1)},
            "elevator_ride": ride, "grid_build_s": round(grid_build, 3),
            "astar_median_s": round(statistics.median(plan_times), 4), "astar_max_s": round(max(plan_times), 4),
            "grid_cells": grid.occupied.size}


def _stand_at(robot: DrakeRobot, pose: PlanarPose) -> None:
    """Put the base at `pose` at once (the benchmark times the search, not the drive)."""
    plant, context = robot.sim.plant, robot.sim.plant_context
    q = plant.GetPositions(context)
    for name, value in (("x", pose.x), ("y", pose.y), ("theta", pose.yaw)):
        q[plant.GetJointByName(name, robot.sim.world.robot).position_start()] = value
    plant.SetPositions(context, q)
    stop_base(robot.sim)


def bench_stance(n_samples: int, seed: int = 0) -> dict[str, object]:
    semantic_map = load_map(None)
    level = semantic_map.level_by_floor(1)
    places = {p.in_front_of: p for p in semantic_map.places if p.level == level.name and p.in_front_of}
    tops = [f for f in semantic_map.furniture if f.name in places and 0.4 <= f.pose.z + f.size.height / 2 <= 1.25]
    first = places[tops[0].name]
    robot = DrakeRobot.create(semantic_map, [], PlanarPose(1, first.pose.x, first.pose.y, first.pose.yaw),
                              output_dir=Path(tempfile.mkdtemp(prefix="bench-stance-")))
    robot.arm.planner()  # built once, outside the timing
    rng = np.random.default_rng(seed)
    times, found, verdicts = [], 0, {}
    for k in range(n_samples):
        furniture = tops[k % len(tops)]
        surface = Surface.from_furniture(furniture)
        u, v = (float(rng.uniform(-(side / 2 - 0.05), side / 2 - 0.05)) for side in surface.size)
        target = (*surface.to_world((u, v)), surface.top + 0.065)
        place = places[furniture.name]
        _stand_at(robot, PlanarPose(1, place.pose.x, place.pose.y, place.pose.yaw))
        start = time.perf_counter()
        action = robot.find_stance(target, surface)
        while (update := action.advance()).state is ActionState.RUNNING:
            pass
        times.append(time.perf_counter() - start)
        found += update.state is ActionState.SUCCEEDED
        verdict = "found" if update.state is ActionState.SUCCEEDED else update.failure.value
        verdicts[verdict] = verdicts.get(verdict, 0) + 1
    return {"samples": n_samples, "furniture": len(tops), "found_rate": found / n_samples,
            "verdicts": verdicts, "stance_median_s": round(statistics.median(times), 4),
            "stance_p90_s": round(float(np.percentile(times, 90)), 4), "stance_max_s": round(max(times), 4)}


def bench_head_camera(n_frames: int) -> dict[str, dict[str, float]]:
    """Wall time per frame of each of the robot's own head cameras in the building, at two places on two floors."""
    semantic_map = load_map(None)
    times: dict[str, list[float]] = {SEARCH: [], NARROW: []}
    for place_name in ("f1-restaurant-counter-north", "f3-lab-kitchen-table-north"):
        place = semantic_map.entity(place_name)
        furniture = semantic_map.entity(place.in_front_of)
        floor = semantic_map.level(place.level).floor_number
        robot = DrakeRobot.create(semantic_map, [], PlanarPose(floor, place.pose.x, place.pose.y, place.pose.yaw),
                                  output_dir=Path(tempfile.mkdtemp(prefix="bench-camera-")))
        top = furniture.pose.z + furniture.size.height / 2
        for camera in times:
            _render(robot, camera)  # the first frame sets the renderer up
            for k in range(n_frames):
                along = (k / max(n_frames - 1, 1) - 0.5) * furniture.size.depth  # sweep the top along x
                _aim(robot, camera, (furniture.pose.x + along, furniture.pose.y, top))
                start = time.perf_counter()
                _render(robot, camera)
                times[camera].append(time.perf_counter() - start)
    return {camera: {"render_median_s": round(statistics.median(t), 4), "render_max_s": round(max(t), 4),
                     "frames": len(t)} for camera, t in times.items()}


def _aim(robot: DrakeRobot, camera: str, target: tuple[float, float, float]) -> None:
    """Set the head at once to the pan and tilt that put `target` on `camera`'s optical axis."""
    plant, context = robot.sim.plant, robot.sim.plant_context
    pan, tilt = robot.head.head_angles(target, camera)
    plant.GetJointByName("head_pan_joint", robot.sim.world.robot).set_angle(context, pan)
    plant.GetJointByName("head_tilt_joint", robot.sim.world.robot).set_angle(context, tilt)


def _render(robot: DrakeRobot, camera: str) -> CameraFrame:
    return capture(robot.sim.search_camera if camera == SEARCH else robot.sim.narrow_camera, robot.sim.context)


DETECTION_DISTANCES = (0.6, 0.9, 1.2, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0)  # m, base centre to object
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


def bench_detection(samples: int, seed: int = 0, distances: tuple[float, ...] = DETECTION_DISTANCES,
                    object_classes: tuple[str, ...] = tuple(CLASSES)) -> dict[str, object]:
    """Per head camera, how the detector does on an object of each class by horizontal distance from the
    PR2's base: the rate of images that report the object (within HIT_RADIUS of where it stood), the
    median and 90th-percentile error of the reported position, and in how many images each other class's
    query reports an object of its class there (the confusion).

    Per sample the object stands on the table at that distance, on a bearing within the middle of the
    camera's horizontal field of view and at a random yaw; the head is aimed near it (off by up to
    AIM_SPREAD of the image's half-width, as the looks over a table top leave it) by the robot's own
    kinematics, the camera renders and the detector works on the image alone, once for each class. The
    other objects wait on the table behind the robot's back. Both cameras get the same draws (the bearing
    and aim scaled to each one's field)."""
    far = distances[-1]
    semantic_map, start = _detection_hall(depth=far + 3.0, width=2 * far + 2.0)
    classes = {name: WorldObject(name.lower(), name, (start.x - 1.5, start.y - 1.2 + 0.45 * k, 0.0),
                                 logo="orbit" if CLASSES[name].wears_logo else None)
               for k, name in enumerate(object_classes)}
    robot = DrakeRobot.create(semantic_map, list(classes.values()), start,
                              output_dir=Path(tempfile.mkdtemp(prefix="bench-detect-")))
    plant, context, bodies = robot.sim.plant, robot.sim.plant_context, robot.sim.world.objects
    perceiver = robot.head.perceiver()
    result: dict[str, object] = {"distances_m": list(distances), "samples_per_distance": samples, "seed": seed,
                                 "date": time.strftime("%Y-%m-%d")}
    for camera, profile in ((SEARCH, PR2.search_camera), (NARROW, PR2.camera)):
        half_fov = profile.fov_x / 2
        rates: dict[str, list[float]] = {}
        errors: dict[str, list[list[float | None]]] = {}
        confusion = {true: {reported: 0 for reported in classes} for true in classes}
        for object_class, obj in classes.items():
            rates[object_class], errors[object_class] = [], []
            rng = np.random.default_rng(seed)
            for distance in distances:
                misses, hit_errors = 0, []
                for _ in range(samples):
                    bearing = float(rng.uniform(-0.5, 0.5)) * half_fov
                    x, y = start.x + distance * np.cos(bearing), start.y + distance * np.sin(bearing)
                    plant.SetFreeBodyPose(context, bodies[obj.name], RigidTransform(
                        RollPitchYaw(0.0, 0.0, float(rng.uniform(0, 2 * np.pi))), [x, y, DETECTION_TABLE_TOP]))
                    aside = float(rng.uniform(-AIM_SPREAD, AIM_SPREAD)) * distance * np.tan(half_fov)
                    _aim(robot, camera, (x - aside * np.sin(bearing), y + aside * np.cos(bearing),
                                         DETECTION_TABLE_TOP + 0.05))
                    frame = _render(robot, camera)

                    def reported(query_class: str) -> list[float]:
                        found = perceiver.detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC.GetAsMatrix4(),
                                                 ObjectQuery(query_class), read_logos=False,
                                                 max_range=profile.depth_max)
                        return [e for d in found if d.object_class == query_class
                                and (e := math.hypot(d.position[0] - x, d.position[1] - y)) <= HIT_RADIUS]

                    if hits := reported(object_class):
                        hit_errors.append(min(hits))
                    else:
                        misses += 1
                    for other in classes:
                        if other != object_class:
                            confusion[object_class][other] += bool(reported(other))
                rates[object_class].append(round(1 - misses / samples, 3))
                errors[object_class].append([round(float(np.percentile(hit_errors, q)), 4) for q in (50, 90)]
                                            if hit_errors else None)
            confusion[object_class][object_class] = round(sum(rates[object_class]) * samples)
            plant.SetFreeBodyPose(context, bodies[obj.name], RigidTransform(list(obj.position)))
        result[camera] = {"frame": profile.frame, "fov_deg": [round(math.degrees(profile.fov_x), 1),
                                                              round(math.degrees(profile.fov_y), 1)],
                          "detection_rate": rates, "position_error_m_p50_p90": errors, "confusion": confusion,
                          "mistaken": sum(n for true, row in confusion.items() for reported, n in row.items()
                                          if reported != true)}
    return result


LEGIBILITY_DISTANCES = (0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.3, 2.6, 3.0)  # m, base to cup


def bench_legibility(samples: int, seed: int = 0, distances: tuple[float, ...] = LEGIBILITY_DISTANCES,
                     torsos: tuple[float, ...] = (0.0, 0.31)) -> dict[str, object]:
    """How the narrow camera reads a cup's logo by the logo's image height and the obliquity of the line of sight
    (executive/drake/legibility.py: what the camera's reading limits in the robot profile are measured from).

    Per torso height and base-to-cup distance, `samples` images of a cup of each logo on the detection hall's
    table (random yaw and bearing), the narrow camera aimed at the logo's centre by the robot's kinematics,
    perception on the image alone with the wanted logo the cup's own: the image height and obliquity the
    camera pose predicts (legibility.logo_view), how many images read the right logo, how many another (false
    reads), how many none."""
    from executive.drake.legibility import logo_view

    far = max(distances)
    semantic_map, start = _detection_hall(depth=far + 3.0, width=2 * far + 2.0)
    cups = {logo: WorldObject(f"cup-{logo}", "Cup", (start.x - 1.5, start.y - 0.6 + 0.4 * k, 0.0), logo=logo)
            for k, logo in enumerate(LOGOS)}
    robot = DrakeRobot.create(semantic_map, list(cups.values()), start,
                              output_dir=Path(tempfile.mkdtemp(prefix="bench-legibility-")))
    plant, context, bodies = robot.sim.plant, robot.sim.plant_context, robot.sim.world.objects
    perceiver, cup = robot.head.perceiver(), CLASSES["Cup"]
    torso_joint = plant.GetJointByName("torso_lift_joint", robot.sim.world.robot)
    rng = np.random.default_rng(seed)
    rows = []
    for torso in torsos:
        torso_joint.set_translation(context, torso)
        for distance in distances:
            read = wrong = none = 0
            heights, obliquities = [], []
            for logo, obj in cups.items():
                for _ in range(samples):
                    bearing = float(rng.uniform(-0.3, 0.3))
                    x, y = start.x + distance * np.cos(bearing), start.y + distance * np.sin(bearing)
                    plant.SetFreeBodyPose(context, bodies[obj.name], RigidTransform(
                        RollPitchYaw(0.0, 0.0, float(rng.uniform(0, 2 * np.pi))), [x, y, DETECTION_TABLE_TOP]))
                    centre = (x, y, DETECTION_TABLE_TOP + cup.extent.height / 2)
                    _aim(robot, NARROW, centre)
                    frame = _render(robot, NARROW)
                    view = logo_view(frame.X_WC.translation(), centre, cup.logo_height, frame.intrinsics.K[1, 1])
                    heights.append(view.image_height)
                    obliquities.append(math.degrees(view.obliquity))
                    found = perceiver.detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC.GetAsMatrix4(),
                                             ObjectQuery("Cup", logo))
                    got = found[0].logo if found else None
                    read += got == logo
                    wrong += got is not None and got != logo
                    none += got is None
                plant.SetFreeBodyPose(context, bodies[obj.name], RigidTransform(list(obj.position)))
            rows.append({"torso_m": torso, "distance_m": distance, "logo_px": round(statistics.median(heights), 1),
                         "obliquity_deg": round(statistics.median(obliquities), 1), "images": 3 * samples,
                         "read": read, "wrong_logo": wrong, "unread": none})
    return {"samples_per_logo": samples, "seed": seed, "date": time.strftime("%Y-%m-%d"), "rows": rows}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=4, help="cups on the first floor's tables")
    parser.add_argument("--ik-poses", type=int, default=50)
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--stances", type=int, default=40, help="cups drawn on tops for the stance search")
    parser.add_argument("--only", choices=("driving", "head_camera", "render", "sift", "ik", "stance"), action="append",
                        help="run only these parts (repeatable)")
    parser.add_argument("--detection", action="store_true", help="measure the detection rate by distance instead")
    parser.add_argument("--legibility", action="store_true",
                        help="measure how the narrow camera reads logos by image height and obliquity instead")
    parser.add_argument("--samples", type=int, default=24, help="--detection: images per class and distance "
                        "(--legibility: per logo, torso height and distance)")
    parser.add_argument("--seed", type=int, default=0, help="--detection: seed of the object and aim draws")
    parser.add_argument("--classes", default=",".join(CLASSES), help="--detection: the classes, comma-separated")
    parser.add_argument("--distances", default=",".join(f"{d:g}" for d in DETECTION_DISTANCES),
                        help="--detection: base-to-object distances (m), comma-separated")
    args = parser.parse_args()
    if args.legibility:
        result = {"legibility": bench_legibility(args.samples, args.seed)}
    elif args.detection:
        classes = tuple(args.classes.split(","))
        unknown = [c for c in classes if c not in CLASSES]
        if unknown:
            parser.error(f"--classes: no model of {', '.join(unknown)} (known: {', '.join(CLASSES)})")
        distances = tuple(float(d) for d in args.distances.split(","))
        result = {"detection": bench_detection(args.samples, args.seed, distances, classes)}
    else:
        parts = {"driving": lambda: bench_driving(args.objects), "head_camera": lambda: bench_head_camera(args.frames),
                 "render": lambda: benchmark_render(args.frames), "sift": benchmark_sift,
                 "ik": lambda: benchmark_ik(args.ik_poses), "stance": lambda: bench_stance(args.stances)}
        result = {name: run() for name, run in parts.items() if not args.only or name in args.only}
    print(json.dumps({"render_engine": render_engine(), **result}, indent=2))


if __name__ == "__main__":
    main()
