"""A small tabletop scene (table, wall, objects, free-standing head cameras) and benchmarks on it.

benchmark_render, benchmark_sift and benchmark_ik return dicts for benchmarks/bench_sim.py.

Tests and benchmarks/bench_sim.py use it to exercise rendering, detection and grasp planning
without building the whole building: the cameras (the robot's search and narrow cameras, on one free
body) look at the table the way the PR2's head does from a place in front of it.
"""
from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, RigidBody, SpatialInertia, default_model_instance
from pydrake.systems.framework import Context, Diagram, DiagramBuilder
from pydrake.systems.sensors import RgbdSensor

from executive.drake.camera import (NARROW_CAMERA, SEARCH_CAMERA, CameraFrame, add_head_camera, add_renderer, capture,
                                    look_at)
from executive.drake.grasp_planner import GraspPlanner
from executive.drake.models import make_parser
from executive.drake.object_classes import object_model_sdf
from executive.drake.object_models import CUP
from executive.drake.perception import Perceiver
from executive.contract.robot import NARROW, SEARCH, ObjectQuery
from executive.contract.world_spec import WorldObject
from knowledge.model import Pose, Size

TABLE_TOP = 0.75
TABLE_CENTRE = (1.0, 0.0)
TABLE_SIZE = (0.8, 1.2)
TABLE_RGBA = (0.55, 0.40, 0.25, 1.0)


def head_view(target: Sequence[float], distance: float, elevation: float = math.radians(40.0),
              azimuth: float = 0.0) -> RigidTransform:
    """A head-camera pose `distance` from `target`, looking down at `elevation`, from direction `azimuth`."""
    t = np.asarray(target, float)
    offset = distance * np.array([-math.cos(elevation) * math.cos(azimuth), -math.cos(elevation) * math.sin(azimuth),
                                  math.sin(elevation)])
    return look_at(t + offset, t)


@dataclass
class TabletopScene:
    diagram: Diagram
    context: Context
    plant: MultibodyPlant
    sensors: dict[str, RgbdSensor]  # SEARCH and NARROW, both at the camera body's optical frame
    bodies: dict[str, RigidBody]
    camera_body: RigidBody

    def place(self, name: str, position: Sequence[float], yaw: float = 0.0) -> None:
        """Move object `name` (its bottom-face centre) to `position` with `yaw`."""
        plant_context = self.plant.GetMyMutableContextFromRoot(self.context)
        self.plant.SetFreeBodyPose(plant_context, self.bodies[name],
                                   RigidTransform(RotationMatrix.MakeZRotation(yaw), list(position)))

    def point_camera(self, X_WC: RigidTransform) -> None:
        plant_context = self.plant.GetMyMutableContextFromRoot(self.context)
        self.plant.SetFreeBodyPose(plant_context, self.camera_body, X_WC)

    def capture(self, camera: str = NARROW) -> CameraFrame:
        return capture(self.sensors[camera], self.context)


def build_tabletop_scene(objects: Sequence[WorldObject],
                         decoys: Sequence[tuple[Pose, Size, tuple[float, float, float, float]]] = (),
                         engine: str | None = None) -> TabletopScene:
    """A table with `objects` on it and a movable camera; objects start at their `position`/`yaw`.

    engine: the render engine (executive/drake/camera.render_engine's choice by default).

    decoys: visual-only boxes (centre pose, size, RGBA), e.g. things coloured like an object class.
    """
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    renderer = add_renderer(scene_graph, engine=engine)
    world = plant.world_body()
    (tx, ty), (depth, width) = TABLE_CENTRE, TABLE_SIZE
    plant.RegisterVisualGeometry(world, RigidTransform([tx, ty, TABLE_TOP - 0.02]), Box(depth, width, 0.04),
                                 "table", np.array(TABLE_RGBA))
    plant.RegisterVisualGeometry(world, RigidTransform([tx + depth / 2 + 0.6, 0.0, 1.5]), Box(0.1, 5.0, 3.0),
                                 "wall", np.array([0.85, 0.85, 0.80, 1.0]))
    plant.RegisterVisualGeometry(world, RigidTransform([0.0, 0.0, -0.01]), Box(10.0, 10.0, 0.02),
                                 "floor", np.array([0.5, 0.5, 0.5, 1.0]))
    for k, (pose, size, rgba) in enumerate(decoys):
        plant.RegisterVisualGeometry(world, RigidTransform(RotationMatrix.MakeZRotation(pose.yaw), [pose.x, pose.y, pose.z]),
                                     Box(size.depth, size.width, size.height), f"decoy_{k}", np.array(rgba))
    parser = make_parser(plant)
    bodies = {}
    for obj in objects:
        (instance,) = parser.AddModelsFromString(object_model_sdf(obj), "sdf")
        bodies[obj.name] = plant.GetBodyByName("body", instance)
    camera_body = plant.AddRigidBody("camera", default_model_instance(),  # stand-in for the head
                                    SpatialInertia.SolidSphereWithMass(0.1, 0.05))
    plant.AddFrame(FixedOffsetFrame("camera_optical_frame", camera_body.body_frame(), RigidTransform()))
    plant.Finalize()
    sensors = {camera: add_head_camera(builder, plant, scene_graph, renderer, spec, "camera_optical_frame")
               for camera, spec in ((SEARCH, SEARCH_CAMERA), (NARROW, NARROW_CAMERA))}
    diagram = builder.Build()
    scene = TabletopScene(diagram, diagram.CreateDefaultContext(), plant, sensors, bodies, camera_body)
    for obj in objects:
        scene.place(obj.name, obj.position, obj.yaw)
    scene.point_camera(head_view((tx - 0.2, ty, TABLE_TOP + 0.06), 0.8))
    return scene


def benchmark_render(n_frames: int = 20) -> dict[str, dict[str, float]]:
    """Wall time per 640x480 RGB-D frame of the tabletop scene, per head camera (first frame reported separately)."""
    cups = [WorldObject(f"cup_{i}", "Cup", (0.8, -0.15 + 0.15 * i, TABLE_TOP), 0.5 * i, logo)
            for i, logo in enumerate(("orbit", "stripes", "chevron"))]
    scene = build_tabletop_scene(cups + [WorldObject("sandwich", "Sandwich", (0.7, 0.25, TABLE_TOP))])
    result = {}
    for camera in scene.sensors:
        start = time.perf_counter()
        scene.capture(camera)
        first = time.perf_counter() - start
        times = []
        for i in range(n_frames):
            scene.place("cup_0", (0.8, -0.15, TABLE_TOP), 0.05 * i)  # invalidate the cached image
            start = time.perf_counter()
            scene.capture(camera)
            times.append(time.perf_counter() - start)
        result[camera] = {"render_first_s": first, "render_median_s": statistics.median(times),
                          "render_max_s": max(times), "frames": n_frames, "width": 640, "height": 480}
    return result


def benchmark_sift(n_views: int = 12, seed: int = 0) -> dict[str, float]:
    """Detection time and logo accuracy for random cup yaws and head distances 0.6-0.9 m.

    wrong_logo_detections counts cups reported with the queried logo that do not wear it.
    """
    rng = np.random.default_rng(seed)
    logos = ("orbit", "stripes")
    cups = [WorldObject(f"cup_{logo}", "Cup", (0.8, y, TABLE_TOP), 0.0, logo) for logo, y in zip(logos, (-0.08, 0.08))]
    scene = build_tabletop_scene(cups)
    perceiver = Perceiver()
    times, found, wrong = [], 0, 0
    for _ in range(n_views):
        for cup in cups:
            scene.place(cup.name, cup.position, float(rng.uniform(0, 2 * math.pi)))
        scene.point_camera(head_view((0.8, 0.0, TABLE_TOP + 0.06), float(rng.uniform(0.6, 0.9)),
                                     azimuth=float(rng.uniform(-0.3, 0.3))))
        frame = scene.capture()
        for logo in logos:
            start = time.perf_counter()
            detections = perceiver.detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC,
                                          ObjectQuery("Cup", logo))
            times.append(time.perf_counter() - start)
            truth = next(c for c in cups if c.logo == logo).position
            claimed = [d for d in detections if d.logo == logo]
            hits = [d for d in claimed if math.dist(d.position[:2], truth[:2]) < 0.05]
            found += bool(hits)
            wrong += len(claimed) - len(hits)
    return {"sift_detect_median_s": statistics.median(times), "queries": len(times),
            "logo_found_rate": found / len(times), "wrong_logo_detections": wrong}


def reachable_cup_positions(n: int, seed: int = 0) -> list[tuple[float, float, float]]:
    """Cup centres on a table in front of a PR2 at the origin, within its right arm's workspace."""
    rng = np.random.default_rng(seed)
    z = TABLE_TOP + CUP.height / 2
    return [(float(rng.uniform(0.62, 0.80)), float(rng.uniform(-0.45, 0.0)), z) for _ in range(n)]


def benchmark_table() -> tuple[Pose, Size]:
    """The table of the IK benchmark: front edge 0.55 m ahead of the base centre."""
    depth, width = TABLE_SIZE
    return (Pose(0.55 + depth / 2, 0.0, TABLE_TOP / 2), Size(depth, width, TABLE_TOP))


def benchmark_ik(n_poses: int = 50, seed: int = 0, torso_height: float | None = None) -> dict[str, float]:
    """IK solve time (pre-grasp and grasp) and success rate over reachable cup poses on a table, with the
    torso height the plan chooses (`torso_height` None) or at a fixed height."""
    planner = GraspPlanner(seed=seed)
    table = benchmark_table()
    times, torsos, successes = [], [], 0
    for position in reachable_cup_positions(n_poses, seed):
        if torso_height is None:
            result = planner.plan_with_torso((0.0, 0.0, 0.0, 0.0), position, [table])
        else:
            result = planner.plan((0.0, 0.0, 0.0, 0.0), torso_height, position, [table])
        if result.plan is not None:
            successes += 1
            times.append(result.plan.solve_time)
            torsos.append(result.plan.torso)
    return {"ik_median_s": statistics.median(times) if times else math.nan,
            "ik_max_s": max(times) if times else math.nan,
            "ik_success_rate": successes / n_poses, "ik_poses": n_poses,
            "torso": "chosen" if torso_height is None else torso_height,
            "torso_median_m": statistics.median(torsos) if torsos else math.nan}
