"""DrakeRobot: the Robot interface on a simulated PR2 in a world generated from the semantic map.

Each method returns a RobotAction whose advance() runs one slice (0.5 s) of simulated time.
What the robot knows comes from the map and its own sensors: perception renders the head camera
and detects on the image alone, grasp planning takes its obstacles from the map's furniture.
Ground truth is touched only by physics (which body the closing gripper holds).
"""
from __future__ import annotations

import dataclasses
import logging
import math
import os
from pathlib import Path
from typing import Sequence

import cv2
import numpy as np
from pydrake.geometry import Meshcat

from executive.drake.actions import ActionFailure, GeneratorAction, Steps, finished, move_joints, succeeded
from executive.drake.camera import capture
from executive.drake.elevator import ride
from executive.drake.models import ARM_JOINTS
from executive.drake.navigation import base_state, drive, stop_base, wrap
from executive.drake.simulation import Simulation, build_simulation
from executive.drake.world import TUCK, grasp_height
from executive.robot import (
    ActionState,
    ActionUpdate,
    Detection,
    FailureReason,
    GraspPlan,
    ObjectQuery,
    PlanarPose,
    Robot,
    RobotAction,
    RobotStats,
)
from executive.world_spec import WorldObject
from knowledge.model import Pose, Size
from knowledge.occupancy_grid import OccupancyGrid
from knowledge.robot_profile import PR2, Footprint
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

ARM_SEGMENT_TIME = 1.5  # s per configuration of a planned arm trajectory
GRIPPER_TIME = 0.6
HOLD_DISTANCE = 0.06  # m: the closing gripper holds a body whose grasp point is this near its tool frame
OBSTACLE_RADIUS = 1.5  # m: map furniture this near the target goes to the grasp planner
HEAD_TIME = 0.8
PLACE_CLEARANCE = 0.01  # m: an object is let go this high above its delivery pose
OUTLINE_STEP = 0.05  # m: the robot's outline grows in steps of this (outlines that differ less share a grid)


class ViewerUnavailable(RuntimeError):
    """Meshcat cannot start (DRAKE_ALLOW_NETWORK forbids it)."""


def _frame_building(viewer: Meshcat, semantic_map: SemanticMap) -> None:
    """Open the viewer (and its replay) on the whole building, seen from above one corner."""
    levels = semantic_map.levels
    xs = [x for l in levels for x in (l.pose.x - l.size.depth / 2, l.pose.x + l.size.depth / 2)]
    ys = [y for l in levels for y in (l.pose.y - l.size.width / 2, l.pose.y + l.size.width / 2)]
    top = max(l.pose.z + l.size.height for l in levels)
    bottom = min(l.pose.z for l in levels)
    target = np.array([(min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2, (top + bottom) / 2])
    extent = max(max(xs) - min(xs), max(ys) - min(ys), top - bottom)
    viewer.SetCameraPose(target + extent * np.array([-0.45, -0.75, 0.6]), target)


def _start_meshcat() -> Meshcat:
    try:
        return Meshcat()
    except RuntimeError as error:
        if "DRAKE_ALLOW_NETWORK" not in str(error):
            raise
        raise ViewerUnavailable(
            f"Meshcat is disabled by DRAKE_ALLOW_NETWORK={os.environ.get('DRAKE_ALLOW_NETWORK', '')!r}; "
            "set DRAKE_ALLOW_NETWORK=meshcat to allow the local viewer (model downloads stay off)") from None


class DrakeRobot(Robot):
    def __init__(self, semantic_map: SemanticMap, sim: Simulation, floor: int, output_dir: Path,
                 drake_models: Path | None = None):
        self.semantic_map = semantic_map
        self.drake_models = drake_models
        self.sim = sim
        self.floor = floor
        self.output_dir = Path(output_dir)
        self._stats = RobotStats()
        self._grids: dict[tuple[str, Footprint], OccupancyGrid] = {}
        self._held: tuple[str, str, str] | None = None  # (name the caller gave, simulated body's object, arm)
        self._perceiver = None
        self._planner = None
        self._image_count = 0

    @classmethod
    def create(cls, semantic_map: SemanticMap, world_objects: Sequence[WorldObject], start: PlanarPose, *,
               output_dir: Path, meshcat: bool = False, drake_models: Path | None = None) -> "DrakeRobot":
        """Build the world from the map and put the robot at `start`."""
        level = semantic_map.level_by_floor(start.floor)
        viewer = _start_meshcat() if meshcat else None
        sim = build_simulation(semantic_map, world_objects, floor_z=level.pose.z,
                               start_xy_yaw=(start.x, start.y, start.yaw), drake_models=drake_models, meshcat=viewer)
        if viewer is not None:
            LOG.info("Meshcat: %s", viewer.web_url())
            _frame_building(viewer, semantic_map)
            sim.visualizer.StartRecording(True)
        Path(output_dir).mkdir(parents=True, exist_ok=True)
        return cls(semantic_map, sim, start.floor, output_dir, drake_models)

    # --- state ------------------------------------------------------------------------------
    def pose(self) -> PlanarPose:
        state = base_state(self.sim)
        return PlanarPose(self.floor, state.x, state.y, wrap(state.theta))

    def holding(self) -> str | None:
        return self._held[0] if self._held else None

    def holding_arm(self) -> str | None:
        return self._held[2] if self._held else None

    def stats(self) -> RobotStats:
        self._stats.sim_time = self.sim.time
        return dataclasses.replace(self._stats, camera_images=list(self._stats.camera_images))

    def outline(self) -> Footprint:
        """The robot's outline on the floor as it stands: its base's footprint, grown to what an arm
        and its load hold out beyond it."""
        return PR2.footprint.enclosing(self.sim.outline_points(), OUTLINE_STEP)

    def grid(self, level_name: str) -> OccupancyGrid:
        """The level's grid for the robot's present outline (kept per level and outline; the bare
        base's is the usual one)."""
        footprint = self.outline()
        key = (level_name, footprint)
        if key not in self._grids:
            if footprint != PR2.footprint:
                LOG.info("planning on %s for an outline of %.2f x %.2f m (an arm holds something out)", level_name,
                         footprint.length, footprint.width)
            self._grids[key] = OccupancyGrid.from_map(self.semantic_map, level_name, PR2, footprint)
        return self._grids[key]

    def count_distance(self, metres: float) -> None:
        self._stats.travel_distance += metres

    def arrive_on(self, floor: int) -> None:
        self.floor = floor
        self._stats.elevator_rides += 1

    # --- navigation ---------------------------------------------------------------------------
    def navigate_to(self, goal: PlanarPose) -> RobotAction:
        if goal.floor != self.floor:
            return finished("navigate", ActionUpdate(ActionState.FAILED, failure=FailureReason.WRONG_FLOOR,
                                                     message=f"goal on floor {goal.floor}, robot on floor {self.floor}"))
        level = self.semantic_map.level_by_floor(self.floor)
        steps = drive(self.sim, self.grid(level.name), (goal.x, goal.y, goal.yaw), self.count_distance)
        return GeneratorAction("navigate", steps, lambda: stop_base(self.sim))

    def use_elevator(self, to_floor: int, goal: PlanarPose | None = None) -> RobotAction:
        return GeneratorAction("use_elevator", ride(self, to_floor, goal), self._stop_everything)

    def _stop_everything(self) -> None:
        """Cancel: the base and every car stop where they are (a robot cancelled mid-ride stays in its car)."""
        stop_base(self.sim)
        for reference in self.sim.car_references.values():
            reference.hold(self.sim.time)

    # --- perception -----------------------------------------------------------------------------
    def perceive(self, look_at: tuple[float, float, float], query: ObjectQuery) -> RobotAction:
        return GeneratorAction("perceive", self._perceive(look_at, query))

    def head_angles(self, target: Sequence[float]) -> tuple[float, float]:
        """Pan and tilt that put `target` on the head camera's optical axis (from the robot's kinematics)."""
        plant, context = self.sim.plant, self.sim.plant_context
        robot = self.sim.world.robot
        pan_frame = plant.GetFrameByName("head_pan_link", robot)
        tilt_frame = plant.GetFrameByName("head_tilt_link", robot)
        torso = plant.GetFrameByName("torso_lift_link", robot)
        X_WT = torso.CalcPoseInWorld(context)
        p = X_WT.inverse() @ np.asarray(target, dtype=float)
        o = pan_frame.CalcPose(context, torso).translation()
        camera = plant.GetFrameByName("high_def_optical_frame", robot).CalcPose(context, tilt_frame).translation()
        tilt_offset = tilt_frame.CalcPose(context, pan_frame).translation()
        dx, dy, dz = p - o
        r = max(math.hypot(dx, dy), abs(camera[1]) + 1e-3)
        pan = math.atan2(dy, dx) + math.asin(-camera[1] / r)
        d = math.sqrt(max(r * r - camera[1] ** 2, 1e-6)) - tilt_offset[0] - camera[0]
        tilt = math.atan2(-(dz - tilt_offset[2] - camera[2]), d)
        return pan, tilt

    def _perceive(self, look_at: tuple[float, float, float], query: ObjectQuery) -> Steps:
        sim = self.sim
        if sim.camera is None:
            raise ActionFailure(FailureReason.NOT_DETECTED, "this simulation has no camera")
        pan, tilt = self.head_angles(look_at)
        plant = sim.plant
        limits = {n: (plant.GetJointByName(n, sim.world.robot).position_lower_limits()[0],
                      plant.GetJointByName(n, sim.world.robot).position_upper_limits()[0])
                  for n in ("head_pan_joint", "head_tilt_joint")}
        targets = {n: float(np.clip(v, *limits[n])) for n, v in (("head_pan_joint", pan), ("head_tilt_joint", tilt))}
        yield from move_joints(sim, targets, HEAD_TIME, 0.0, 0.8, message="pointing the head")
        frame = capture(sim.camera, sim.context)
        self._image_count += 1
        camera_dir = self.output_dir / "camera"
        camera_dir.mkdir(parents=True, exist_ok=True)
        stem = f"{self._image_count:03d}_{query.object_class.lower()}{'_' + query.logo if query.logo else ''}"
        image_path = camera_dir / f"{stem}.png"
        cv2.imwrite(str(image_path), cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR))
        self._stats.camera_images.append(image_path)
        try:
            detections = self.perceiver().detect(frame.rgb, frame.depth, frame.intrinsics.K,
                                                 frame.X_WC.GetAsMatrix4(), query,
                                                 debug_path=camera_dir / f"{stem}_detections.png")
        except ValueError as error:  # PerceptionError: a class or logo the detector does not know
            raise ActionFailure(FailureReason.INVALID_GOAL, str(error)) from None
        detections = [dataclasses.replace(d, image_path=image_path) for d in detections]
        LOG.info("perceive %s at %s: %d detections (%s)", query, look_at, len(detections), image_path.name)
        return succeeded(f"{len(detections)} {query.object_class} detections", detections)

    def perceiver(self):
        if self._perceiver is None:
            from executive.drake.perception import Perceiver
            self._perceiver = Perceiver()
        return self._perceiver

    # --- manipulation ---------------------------------------------------------------------------
    def planner(self):
        if self._planner is None:
            from executive.drake.grasp_planner import GraspPlanner
            self._planner = GraspPlanner(self.drake_models)
        return self._planner

    def _base_for_planner(self) -> tuple[tuple[float, float, float, float], float]:
        state = base_state(self.sim)
        return ((state.x, state.y, self.sim.joint_position("z"), state.theta), self.sim.joint_position("torso_lift_joint"))

    def obstacles_near(self, point: Sequence[float]) -> list[tuple[Pose, Size]]:
        """The map's furniture boxes around `point` (what the robot knows, not what the simulator holds)."""
        level = self.semantic_map.level_by_floor(self.floor).name
        return [(f.pose, f.size) for f in self.semantic_map.furniture
                if f.level == level and math.hypot(f.pose.x - point[0], f.pose.y - point[1]) < OBSTACLE_RADIUS]

    def _plan(self, target: Sequence[float], obstacles: list[tuple[Pose, Size]], arm: str = "r") -> GraspPlan:
        base, torso = self._base_for_planner()
        result = self.planner().plan(base, torso, tuple(float(v) for v in target), obstacles, arm=arm)
        plan = getattr(result, "plan", None)
        if plan is None:
            reason = getattr(result, "failure", None) or FailureReason.UNREACHABLE
            raise ActionFailure(reason, getattr(result, "message", "") or f"no arm configuration reaches {target}")
        return plan

    def plan_grasp(self, detection: Detection) -> RobotAction:
        return GeneratorAction("plan_grasp", self._plan_grasp(detection))

    def _plan_grasp(self, detection: Detection) -> Steps:
        plan = self._plan(detection.position, self.obstacles_near(detection.position))
        return succeeded(f"grasp planned in {plan.solve_time * 1000:.0f} ms", plan)
        yield  # pragma: no cover  (a generator, so planning runs on the first advance())

    def _arm_targets(self, arm: str, configuration: Sequence[float]) -> dict[str, float]:
        return {f"{arm}_{name}": float(q) for name, q in zip(ARM_JOINTS, configuration)}

    def _gripper(self, arm: str, fraction: float) -> dict[str, float]:
        """Finger targets for an opening between 0 (closed) and 1 (fully open)."""
        plant, robot = self.sim.plant, self.sim.world.robot
        targets = {}
        for name in self.sim.robot_reference.joint_names:
            if name.startswith(f"{arm}_gripper_") and "finger" in name:
                joint = plant.GetJointByName(name, robot)
                lo, hi = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
                targets[name] = lo + fraction * (hi - lo)
        return targets

    def _run_arm(self, arm: str, configurations: Sequence[Sequence[float]], lo: float, hi: float) -> Steps:
        n = max(len(configurations), 1)
        for k, configuration in enumerate(configurations):
            yield from move_joints(self.sim, self._arm_targets(arm, configuration), ARM_SEGMENT_TIME,
                                   lo + (hi - lo) * k / n, lo + (hi - lo) * (k + 1) / n, message="moving the arm")
        return succeeded()

    def _tuck(self, arm: str, lo: float, hi: float) -> Steps:
        tuck = [TUCK[f"{arm}_{name}"] for name in ARM_JOINTS]
        return (yield from self._run_arm(arm, [tuck], lo, hi))

    def _tool_position(self, arm: str) -> np.ndarray:
        frame = self.sim.plant.GetFrameByName(f"{arm}_gripper_tool_frame", self.sim.world.robot)
        return frame.CalcPoseInWorld(self.sim.plant_context).translation()

    def grasp(self, plan: GraspPlan, object_name: str) -> RobotAction:
        if self._held:
            return finished("grasp", ActionUpdate(ActionState.FAILED, failure=FailureReason.GRASP_FAILED,
                                                  message=f"already holding {self._held[0]}"))
        return GeneratorAction("grasp", self._grasp(plan, object_name))

    def _grasp(self, plan: GraspPlan, object_name: str) -> Steps:
        sim, arm = self.sim, plan.arm
        yield from move_joints(sim, self._gripper(arm, 1.0), GRIPPER_TIME, 0.0, 0.1, message="opening the gripper")
        yield from self._run_arm(arm, plan.joint_trajectory, 0.1, 0.6)
        yield from move_joints(sim, self._gripper(arm, 0.7), GRIPPER_TIME, 0.6, 0.7, message="closing the gripper")
        body_object, distance = self._nearest_object(arm)
        if body_object is None or distance > HOLD_DISTANCE:
            yield from move_joints(sim, self._gripper(arm, 1.0), GRIPPER_TIME, 0.7, 0.8)
            raise ActionFailure(FailureReason.GRASP_FAILED, f"nothing between the fingers "
                                                            f"(nearest object {distance:.2f} m from the tool frame)")
        sim.plant.SetConstraintActiveStatus(sim.plant_context, sim.world.welds[(body_object, arm)], True)
        self._held = (object_name, body_object, arm)
        lift = list(reversed(plan.joint_trajectory[:-1])) or [plan.joint_trajectory[-1]]
        yield from self._run_arm(arm, lift, 0.7, 1.0)  # the arm stays there while carrying
        return succeeded(f"holding {object_name}")

    def _nearest_object(self, arm: str) -> tuple[str | None, float]:
        tool = self._tool_position(arm)
        best, best_distance = None, math.inf
        for name, body in self.sim.world.objects.items():
            p = body.EvalPoseInWorld(self.sim.plant_context).translation()
            grasp_point = p + [0, 0, grasp_height(self.sim.world.object_specs[name].object_class)]
            distance = float(np.linalg.norm(grasp_point - tool))
            if distance < best_distance:
                best, best_distance = name, distance
        return best, best_distance

    def place(self, position: tuple[float, float, float]) -> RobotAction:
        if not self._held:
            return finished("place", ActionUpdate(ActionState.FAILED, failure=FailureReason.NOT_HOLDING,
                                                  message="the gripper holds nothing"))
        return GeneratorAction("place", self._place(position))

    def _place(self, position: tuple[float, float, float]) -> Steps:
        sim = self.sim
        name, body_object, arm = self._held
        offset = grasp_height(sim.world.object_specs[body_object].object_class) + PLACE_CLEARANCE
        target = (position[0], position[1], position[2] + offset)
        plan = self._plan(target, self.obstacles_near(target), arm)
        yield from self._run_arm(arm, plan.joint_trajectory, 0.0, 0.5)
        sim.plant.SetConstraintActiveStatus(sim.plant_context, sim.world.welds[(body_object, arm)], False)
        self._held = None
        yield from move_joints(sim, self._gripper(arm, 1.0), GRIPPER_TIME, 0.5, 0.6, message="releasing")
        yield from self._run_arm(arm, list(reversed(plan.joint_trajectory[:-1])), 0.6, 0.8)
        yield from self._tuck(arm, 0.8, 1.0)
        return succeeded(f"placed {name} at ({position[0]:.2f}, {position[1]:.2f}, {position[2]:.2f})")

    # --- replay -----------------------------------------------------------------------------
    def save_replay(self, path: Path) -> Path:
        """Write the Meshcat recording so far as a self-contained HTML page."""
        if self.sim.visualizer is None or self.sim.meshcat is None:
            raise RuntimeError("no Meshcat recording: create the robot with meshcat=True")
        self.sim.visualizer.StopRecording()
        self.sim.visualizer.PublishRecording()
        path = Path(path)
        path.write_text(self.sim.meshcat.StaticHtml())
        return path

    def close(self) -> None:
        """Release the simulator (and the Meshcat server)."""
        self.sim.meshcat = None
        self.sim.visualizer = None
