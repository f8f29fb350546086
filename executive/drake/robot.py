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
from typing import TYPE_CHECKING, Sequence

import cv2
import numpy as np
from pydrake.geometry import Meshcat

from executive.drake.actions import (ActionFailure, GeneratorAction, Steps, finished, in_slices, move_joints,
                                     running, succeeded)
from executive.drake.camera import HEAD_CAMERA, capture
from executive.drake.elevator import ride
from executive.drake.models import ARM_JOINTS
from executive.drake.navigation import base_state, drive, follow, schedule_base, stop_base, wrap
from executive.drake.object_models import ObjectExtent, class_extent
from executive.drake.simulation import Simulation, build_simulation
from executive.drake.view_planning import HeadKinematics, ViewPlan, ViewPlanner
from executive.drake.world import TUCK, grasp_height
from executive.robot import (
    MERGE_RADIUS,
    ActionState,
    ActionUpdate,
    Detection,
    FailureReason,
    GraspPlan,
    LookTarget,
    ObjectQuery,
    PerceptionResult,
    PlanarPose,
    Robot,
    RobotAction,
    RobotStats,
    Surface,
    View,
    merge_detections,
)
from executive.world_spec import WorldObject
from knowledge.model import Pose, Size
from knowledge.occupancy_grid import OccupancyGrid
from knowledge.semantic_map import SemanticMap

if TYPE_CHECKING:
    from executive.drake.perception import CutRegion

LOG = logging.getLogger(__name__)

ARM_SEGMENT_TIME = 1.5  # s per configuration of a planned arm trajectory
GRIPPER_TIME = 0.6
HOLD_DISTANCE = 0.06  # m: the closing gripper holds a body whose grasp point is this near its tool frame
OBSTACLE_RADIUS = 1.5  # m: map furniture this near the target goes to the grasp planner
SETTLE_STEP = 0.05  # s of simulated time between checks that the head (or torso) has come to rest
SETTLE_LIMIT = 1.0  # s: a joint still off its target after this long is left where it is
PLACE_CLEARANCE = 0.01  # m: an object is let go this high above its delivery pose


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
        self._grids: dict[str, OccupancyGrid] = {}
        self._held: tuple[str, str, str] | None = None  # (name the caller gave, simulated body's object, arm)
        self._perceiver = None
        self._planner = None
        self._kinematics: HeadKinematics | None = None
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

    def grid(self, level_name: str) -> OccupancyGrid:
        if level_name not in self._grids:
            self._grids[level_name] = OccupancyGrid.from_map(self.semantic_map, level_name)
        return self._grids[level_name]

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

    def use_elevator(self, to_floor: int) -> RobotAction:
        return GeneratorAction("use_elevator", ride(self, to_floor), self._stop_everything)

    def _stop_everything(self) -> None:
        """Cancel: the base and every car stop where they are (a robot cancelled mid-ride stays in its car)."""
        stop_base(self.sim)
        for reference in self.sim.car_references.values():
            reference.hold(self.sim.time)

    def turn_to(self, yaw: float, lo: float, hi: float) -> Steps:
        state = base_state(self.sim)
        end = schedule_base(self.sim, [(state.x, state.y)], yaw)
        return (yield from follow(self.sim, end, (state.x, state.y, yaw), self.count_distance, lo, hi))

    # --- perception -----------------------------------------------------------------------------
    def perceive(self, target: LookTarget, query: ObjectQuery) -> RobotAction:
        return GeneratorAction("perceive", self._perceive(target, query),
                               lambda: self.sim.robot_reference.hold(self.sim.time))

    def kinematics(self) -> HeadKinematics:
        """The head's kinematics, synced to the robot's current state."""
        if self._kinematics is None:
            self._kinematics = HeadKinematics(self.sim.plant, self.sim.world.robot)
        self._kinematics.sync(self.sim.plant_context)
        return self._kinematics

    def head_angles(self, target: Sequence[float]) -> tuple[float, float]:
        """Pan and tilt that put `target` on the head camera's optical axis (from the robot's kinematics)."""
        return self.kinematics().aim(target)

    def view_planner(self) -> ViewPlanner:
        """The view planner for this robot's head camera and its detector, synced to the current state."""
        from executive.drake.perception import BORDER_PX, MIN_SHADING

        return ViewPlanner(self.kinematics(), HEAD_CAMERA.intrinsics(), near=HEAD_CAMERA.depth_min,
                           border_px=BORDER_PX + 1, min_shading=MIN_SHADING, look_seconds=self.look_seconds())

    def look_seconds(self) -> float:
        """Simulated time a look costs, about: the head pans by a view's width at the joint's speed
        limit, then settles."""
        speed = self._joint("head_pan_joint").velocity_upper_limits()[0]
        return HEAD_CAMERA.fov_x / speed + 2 * SETTLE_STEP

    def _joint(self, name: str):
        return self.sim.plant.GetJointByName(name, self.sim.world.robot)

    def _perceive(self, target: LookTarget, query: ObjectQuery) -> Steps:
        sim = self.sim
        if sim.camera is None:
            raise ActionFailure(FailureReason.NOT_DETECTED, "this simulation has no camera")
        try:
            self.perceiver().check(query)
            extent = class_extent(query.object_class)
        except ValueError as error:  # PerceptionError, ObjectModelError: a class or logo perception does not know
            raise ActionFailure(FailureReason.INVALID_GOAL, str(error)) from None
        sim.show_level(self.semantic_map.level_by_floor(self.floor).name)
        if isinstance(target, Surface):
            plan = yield from in_slices(self.view_planner().planning(target, extent), 0.01, "planning the looks")
            LOG.info("perceive %s on %s: %d looks at torso %.3f m (%.0f%% of the top seen whole)", query,
                     target.name, len(plan.looks), plan.torso, 100 * plan.coverage)
            yield running(0.02, f"planned {len(plan.looks)} looks")
            yield from self._lift_torso(plan)
            looks = list(plan.looks)
        else:
            looks = [tuple(float(v) for v in target)]
        views, cut = [], []
        for k, look in enumerate(looks):
            view, view_cut = yield from self._look(look, query, 0.1 + 0.8 * k / len(looks))
            views.append(view)
            cut += view_cut
        for centroid in self._to_recentre(cut, views, target, extent):
            LOG.info("perceive %s: looking again centred on a region the border cut at %s", query, centroid)
            view, _ = yield from self._look(centroid, query, 0.9)
            views.append(view)
        detections = merge_detections(d for view in views for d in view.detections)
        LOG.info("perceive %s: %d detections in %d images", query, len(detections), len(views))
        return succeeded(f"{len(detections)} {query.object_class} detections in {len(views)} images",
                         PerceptionResult(detections, tuple(views)))

    def _lift_torso(self, plan: ViewPlan) -> Steps:
        """Move the torso to the plan's height (at the joint's speed), if the plan needs another one."""
        joint = self._joint("torso_lift_joint")
        now = joint.get_translation(self.sim.plant_context)
        if abs(plan.torso - now) < 1e-3:
            return
        duration = abs(plan.torso - now) / joint.velocity_upper_limits()[0]
        yield from move_joints(self.sim, {"torso_lift_joint": plan.torso}, duration, 0.02, 0.1, settle=0.0,
                               message="lifting the torso" if plan.torso > now else "lowering the torso")
        yield from self._settle({"torso_lift_joint": plan.torso}, 1e-3, 0.1)

    def _settle(self, targets: dict[str, float], tolerance: float, progress: float) -> Steps:
        """Wait until the joints are within `tolerance` of their targets (or SETTLE_LIMIT has passed)."""
        waited = 0.0
        while waited < SETTLE_LIMIT and any(abs(self.sim.joint_position(n) - q) > tolerance for n, q in targets.items()):
            self.sim.advance(SETTLE_STEP)
            waited += SETTLE_STEP
            yield running(progress, "settling")

    def _look(self, look_at: tuple[float, float, float], query: ObjectQuery, progress: float) -> Steps:
        """Point the head at `look_at`, render, detect: the View and the regions the border cut."""
        sim = self.sim
        pan, tilt = self.head_angles(look_at)
        targets = {"head_pan_joint": pan, "head_tilt_joint": tilt}
        duration = max(abs(q - sim.joint_position(n)) / self._joint(n).velocity_upper_limits()[0]
                       for n, q in targets.items())
        yield from move_joints(sim, targets, duration, progress, progress, settle=SETTLE_STEP,
                               message="pointing the head")
        # Rest to within a pixel's angle, so that the image is the one the plan counted on.
        yield from self._settle(targets, 1.0 / HEAD_CAMERA.intrinsics().fy, progress)
        frame = capture(sim.camera, sim.context)
        self._image_count += 1
        camera_dir = self.output_dir / "camera"
        camera_dir.mkdir(parents=True, exist_ok=True)
        stem = f"{self._image_count:03d}_{query.object_class.lower()}{'_' + query.logo if query.logo else ''}"
        image_path = camera_dir / f"{stem}.png"
        cv2.imwrite(str(image_path), cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR))
        self._stats.camera_images.append(image_path)
        analysis = self.perceiver().analyse(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC.GetAsMatrix4(),
                                            query, debug_path=camera_dir / f"{stem}_detections.png")
        detections = tuple(dataclasses.replace(d, image_path=image_path) for d in analysis.detections)
        LOG.debug("look at %s: %d detections, %d cut by the border (%s)", tuple(round(v, 3) for v in look_at),
                  len(detections), len(analysis.cut), image_path.name)
        yield running(progress, f"looked at ({look_at[0]:.2f}, {look_at[1]:.2f}, {look_at[2]:.2f})")
        return View(look_at, image_path, detections), analysis.cut

    @staticmethod
    def _to_recentre(cut: Sequence["CutRegion"], views: list[View], target: LookTarget,
                     extent: ObjectExtent) -> list[tuple[float, float, float]]:
        """Centroids of cut regions worth a look of their own: where an object of the class could stand
        (over the surface, or about as high as the point looked at), not already seen whole in some
        view, one look per object."""
        whole = [d.position for view in views for d in view.detections]
        chosen: list[tuple[float, float, float]] = []
        for region in cut:
            x, y, z = region.centroid
            if isinstance(target, Surface):
                top = target.centre[2]
                if not (target.contains(x, y, inflate=extent.radius) and top - extent.height <= z <= top + 2 * extent.height):
                    continue
            elif abs(z - target[2]) > extent.height:
                continue
            if any(math.hypot(x - p[0], y - p[1]) <= extent.radius + MERGE_RADIUS for p in [*whole, *chosen]):
                continue
            chosen.append(region.centroid)
        return chosen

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
