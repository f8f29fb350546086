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
import time
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import cv2
import numpy as np
from pydrake.geometry import Meshcat

from executive.drake.actions import (ActionFailure, GeneratorAction, Steps, finished, in_slices, move_joints,
                                     running, succeeded)
from executive.drake.camera import NARROW_CAMERA, SEARCH_CAMERA, HeadCameraSpec, capture
from executive.drake.elevator import ride
from executive.drake.grasp_planner import CarryPosture, HeldShape
from executive.drake.models import ARM_JOINTS
from executive.drake.navigation import base_state, drive, stop_base, wrap
from executive.drake.object_classes import SIDE, TOP, ObjectClass, detected_classes, object_class
from executive.drake.object_models import ObjectExtent
from executive.drake.simulation import Simulation, build_simulation
from executive.drake.view_planning import HeadKinematics, ViewPlan, ViewPlanner
from executive.drake.world import TUCK
from executive.contract.robot import (MERGE_RADIUS, NARROW, SEARCH, ActionState, ActionUpdate, Detection, GraspPlan,
                                      LookTarget, ObjectQuery, PerceptionResult, PlanarPose, Robot, RobotAction,
                                      RobotStats, Surface, View, merge_detections)
from executive.contract.results import FailureReason
from executive.drake.stance import SideStances, StanceCandidate, shoulder_xy, stance_candidates
from executive.contract.world_spec import WorldObject
from knowledge.building_geometry import WallSegment, level_geometry, obstacles_near
from knowledge.model import Pose, Size
from knowledge.occupancy_grid import OccupancyGrid
from knowledge.robot_profile import PR2, Footprint
from knowledge.semantic_map import SemanticMap

if TYPE_CHECKING:
    from executive.drake.perception import CutRegion

LOG = logging.getLogger(__name__)

ARM_SEGMENT_TIME = 1.5  # s per configuration of a planned arm trajectory, at least
VIA_SEGMENT_TIME = 0.6  # s per via point between a plan and the carry posture, at least
SETTLE_TIME = 0.3  # s a planned arm configuration is held before what follows
ARM_TOLERANCE = 0.01  # rad: an arm motion is over once every joint is this near its target
GRIPPER_TIME = 0.6
HOLD_DISTANCE = 0.06  # m: the closing gripper holds a body whose grasp point is this near its tool frame
OBSTACLE_RADIUS = 1.5  # m: map furniture this near the target goes to the grasp planner
SETTLE_STEP = 0.05  # s of simulated time between checks that the head (or torso) has come to rest
SETTLE_LIMIT = 1.0  # s: a joint still off its target after this long is left where it is
PLACE_CLEARANCE = 0.01  # m: an object is let go this high above its delivery pose
SUPPORT_TOLERANCE = 0.05  # m: a point this near a top's height is on it
STANCES_PER_SIDE = 3  # most comfortable free stances per side of the furniture that go to the IK check
TORSO_JOINT = "torso_lift_joint"
OUTLINE_STEP = 0.05  # m: the robot's outline grows in steps of this (outlines that differ less share a grid)
CAMERAS: dict[str, HeadCameraSpec] = {SEARCH: SEARCH_CAMERA, NARROW: NARROW_CAMERA}


def _found(views: Sequence[View], query: ObjectQuery) -> bool:
    """Whether some view shows an object the query describes (its class or a subclass, and its logo if it names
    one)."""
    accepted = detected_classes(query.object_class)
    return any(d.object_class in accepted and (query.logo is None or d.logo == query.logo)
               for view in views for d in view.detections)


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
        self._walls: dict[str, tuple[WallSegment, ...]] = {}  # per level, from the map
        self._held: tuple[str, str, str] | None = None  # (name the caller gave, simulated body's object, arm)
        self._carry: CarryPosture | None = None  # how the arm holds what it holds
        self._held_aligned = False  # the hand was turned to the held object's heading: its outline there is known
        self._perceiver = None
        self._planner = None
        self._kinematics: dict[str, HeadKinematics] = {}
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
    def perceive(self, target: LookTarget, query: ObjectQuery) -> RobotAction:
        return GeneratorAction("perceive", self._perceive(target, query),
                               lambda: self.sim.robot_reference.hold(self.sim.time))

    def kinematics(self, camera: str = SEARCH) -> HeadKinematics:
        """The head's kinematics for one of its cameras (SEARCH or NARROW), synced to the robot's current state."""
        kinematics = self._kinematics.get(camera)
        if kinematics is None:
            kinematics = self._kinematics[camera] = HeadKinematics(self.sim.plant, self.sim.world.robot,
                                                                   CAMERAS[camera].frame)
        kinematics.sync(self.sim.plant_context)
        return kinematics

    def head_angles(self, target: Sequence[float], camera: str = SEARCH) -> tuple[float, float]:
        """Pan and tilt that put `target` on a head camera's optical axis (from the robot's kinematics)."""
        return self.kinematics(camera).aim(target)

    def view_planner(self) -> ViewPlanner:
        """The view planner for this robot's search camera and its detector, synced to the current state."""
        from executive.drake.perception import BORDER_PX, MIN_SHADING

        return ViewPlanner(self.kinematics(SEARCH), SEARCH_CAMERA.intrinsics(), near=SEARCH_CAMERA.depth_min,
                           border_px=BORDER_PX + 1, min_shading=MIN_SHADING, look_seconds=self.look_seconds())

    def look_seconds(self) -> float:
        """Simulated time a look of the search camera costs, about: the head pans by a view's width at the
        joint's speed limit, then settles."""
        speed = self._joint("head_pan_joint").velocity_upper_limits()[0]
        return SEARCH_CAMERA.fov_x / speed + 2 * SETTLE_STEP

    def _joint(self, name: str):
        return self.sim.plant.GetJointByName(name, self.sim.world.robot)

    def _perceive(self, target: LookTarget, query: ObjectQuery) -> Steps:
        """Search with the wide camera (the planned looks at a Surface, or one look at a point, and a look
        again at what an image's border cut), reading the wanted logo of each object found with the
        narrow camera as it goes; a Surface's looks stop once the wanted object is found. A point whose
        logo the narrow camera can read from here is looked at with the narrow camera alone, the wide one
        only if that image shows nothing of the class (the object stands elsewhere than the point)."""
        sim = self.sim
        if sim.search_camera is None:
            raise ActionFailure(FailureReason.NOT_DETECTED, "this simulation has no camera")
        try:
            self.perceiver().check(query)
            extent = object_class(query.object_class).extent
        except ValueError as error:  # PerceptionError, ObjectModelError: a class or logo perception does not know
            raise ActionFailure(FailureReason.INVALID_GOAL, str(error)) from None
        sim.show_level(self.semantic_map.level_by_floor(self.floor).name)
        if isinstance(target, Surface):
            plan = yield from in_slices(self.view_planner().planning(target, extent), 0.01, "planning the looks")
            LOG.info("perceive %s on %s: %d looks at torso %.3f m (%.0f%% of the top seen whole)", query,
                     target.name, len(plan.looks), plan.torso, 100 * plan.coverage)
            yield running(0.02, f"planned {len(plan.looks)} looks")
            yield from self._lift_torso(plan)
            looks, cameras = list(plan.looks), (SEARCH,)
        else:
            looks = [tuple(float(v) for v in target)]
            cameras = (NARROW, SEARCH) if self._reads_logo_at(looks[0], query) else (SEARCH,)
        views: list[View] = []
        for camera in cameras:
            complete = yield from self._sweep(camera, looks, target, extent, query, views)
            if any(d.object_class in detected_classes(query.object_class) for view in views for d in view.detections):
                break
        return self._perceived(query, views, complete)

    def _sweep(self, camera: str, looks: Sequence[tuple[float, float, float]], target: LookTarget,
               extent: ObjectExtent, query: ObjectQuery, views: list[View]) -> Steps:
        """Take `looks` with `camera`, reading logos after each, then look again at what the borders cut;
        appends the views, stops early at the object the query describes, returns whether every look was taken."""
        cut = []
        for k, look in enumerate(looks):
            progress = 0.1 + 0.8 * k / len(looks)
            view, view_cut = yield from self._look(camera, look, query, progress)
            views.append(view)
            cut += view_cut
            views += yield from self._read_attributes(views, query, progress)
            if k + 1 < len(looks) and _found(views, query):
                LOG.info("perceive %s: found after %d of %d looks, the rest not taken", query, k + 1, len(looks))
                return False
        if not _found(views, query):
            for centroid in self._to_recentre(cut, views, target, extent):
                LOG.info("perceive %s: looking again centred on a region the border cut at %s", query, centroid)
                view, _ = yield from self._look(camera, centroid, query, 0.9)
                views.append(view)
                views += yield from self._read_attributes(views, query, 0.9)
        return True

    @staticmethod
    def _perceived(query: ObjectQuery, views: list[View], complete: bool) -> ActionUpdate:
        detections = merge_detections(d for view in views for d in view.detections)
        LOG.info("perceive %s: %d detections in %d images", query, len(detections), len(views))
        return succeeded(f"{len(detections)} {query.object_class} detections in {len(views)} images",
                         PerceptionResult(detections, tuple(views), complete))

    def _reads_logo_at(self, point: Sequence[float], query: ObjectQuery) -> bool:
        """Whether the query wants a logo read and the narrow camera can read one at `point` from here."""
        base = self.pose()
        return query.logo is not None and self.perceiver().reads_logos(query.object_class) \
            and math.hypot(point[0] - base.x, point[1] - base.y) <= PR2.camera.logo_reading_distance

    def _read_attributes(self, views: list[View], query: ObjectQuery, progress: float) -> Steps:
        """Narrow looks at the objects found so far whose logo the query wants read and no narrow image has
        shown yet, nearest first, until the wanted one is found; returns their views. An object farther from
        the base than the narrow camera reads logos is left unread: the tree steps up to it."""
        narrow = [p for view in views if view.camera == NARROW
                  for p in (view.look_at, *(d.position for d in view.detections))]
        base = self.pose()
        unread = [d for d in merge_detections(d for view in views for d in view.detections)
                  if d.object_class == query.object_class and d.logo is None and self._reads_logo_at(d.position, query)
                  and all(math.dist(d.position, p) > MERGE_RADIUS for p in narrow)]
        read: list[View] = []
        for detection in sorted(unread, key=lambda d: math.hypot(d.position[0] - base.x, d.position[1] - base.y)):
            view, _ = yield from self._look(NARROW, detection.position, query, progress)
            read.append(view)
            if _found(read, query):
                break
        return read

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

    def _look(self, camera: str, look_at: tuple[float, float, float], query: ObjectQuery, progress: float) -> Steps:
        """Point `camera` (SEARCH or NARROW) at `look_at`, render, detect (reading logos where the camera
        can): the View and the regions the border cut."""
        sim, spec = self.sim, CAMERAS[camera]
        pan, tilt = self.head_angles(look_at, camera)
        targets = {"head_pan_joint": pan, "head_tilt_joint": tilt}
        duration = max(abs(q - sim.joint_position(n)) / self._joint(n).velocity_upper_limits()[0]
                       for n, q in targets.items())
        yield from move_joints(sim, targets, duration, progress, progress, settle=SETTLE_STEP,
                               message="pointing the head")
        # Rest to within a pixel's angle, so that the image is the one the plan counted on.
        yield from self._settle(targets, 1.0 / spec.intrinsics().fy, progress)
        frame = capture(sim.search_camera if camera == SEARCH else sim.narrow_camera, sim.context)
        self._image_count += 1
        camera_dir = self.output_dir / "camera"
        camera_dir.mkdir(parents=True, exist_ok=True)
        stem = f"{self._image_count:03d}_{camera}_{query.object_class.lower()}{'_' + query.logo if query.logo else ''}"
        image_path = camera_dir / f"{stem}.png"
        cv2.imwrite(str(image_path), cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR))
        self._stats.camera_images.append(image_path)
        analysis = self.perceiver().analyse(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC.GetAsMatrix4(),
                                            query, debug_path=camera_dir / f"{stem}_detections.png",
                                            read_logos=spec.logo_reading_distance is not None)
        detections = tuple(dataclasses.replace(d, image_path=image_path) for d in analysis.detections)
        LOG.debug("%s look at %s: %d detections, %d cut by the border (%s)", camera,
                  tuple(round(v, 3) for v in look_at), len(detections), len(analysis.cut), image_path.name)
        yield running(progress, f"looked at ({look_at[0]:.2f}, {look_at[1]:.2f}, {look_at[2]:.2f})")
        return View(look_at, image_path, detections, camera), analysis.cut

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
                if not (target.contains((x, y), inset=-extent.radius) and top - extent.height <= z <= top + 2 * extent.height):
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

    def _base_pose(self) -> tuple[float, float, float, float]:
        state = base_state(self.sim)
        return (state.x, state.y, self.sim.joint_position("z"), state.theta)

    def obstacles_near(self, point: Sequence[float]) -> list[tuple[Pose, Size]]:
        """The map's furniture boxes and the walls its rooms make that come within OBSTACLE_RADIUS of `point`
        (what the robot knows, not what the simulator holds). An arm planned without the walls reaches through
        one beside a top's end and is stopped there."""
        level = self.semantic_map.level_by_floor(self.floor).name
        if level not in self._walls:
            self._walls[level] = level_geometry(self.semantic_map, level).walls
        return obstacles_near(self.semantic_map, level, point[0], point[1], OBSTACLE_RADIUS, self._walls[level])

    def _arms_for(self, target: Sequence[float]) -> tuple[str, ...]:
        """The arm holding something, else both, the one whose shoulder is nearer the target first."""
        if self._held:
            return (self._held[2],)
        base = self._base_pose()
        c, s = math.cos(base[3]), math.sin(base[3])

        def distance(arm: str) -> float:
            sx, sy = shoulder_xy(PR2, arm)
            return math.hypot(base[0] + c * sx - s * sy - target[0], base[1] + s * sx + c * sy - target[1])
        return tuple(sorted(("r", "l"), key=distance))

    def _plan(self, target: Sequence[float], obstacles: list[tuple[Pose, Size]],
              base: tuple[float, float, float, float] | None = None, arms: Sequence[str] | None = None,
              kind: str = SIDE, heading: float | None = None) -> GraspPlan:
        """A plan (torso height included) of a `kind` grasp for the first of `arms` that reaches `target`
        (the tool frame's point) from `base`, the hand turned to `heading` where given."""
        base = base or self._base_pose()
        messages = []
        current = self.sim.joint_position(TORSO_JOINT)
        for arm in arms or self._arms_for(target):
            result = self.planner().plan_with_torso(base, tuple(float(v) for v in target), obstacles, arm, current,
                                                    kind, heading)
            if result.plan is not None:
                return result.plan
            messages.append(f"{arm} arm: {result.message}")
        raise ActionFailure(FailureReason.UNREACHABLE, "; ".join(messages) or f"no arm configuration reaches {target}")

    def plan_grasp(self, detection: Detection) -> RobotAction:
        return GeneratorAction("plan_grasp", self._plan_grasp(detection))

    def _plan_grasp(self, detection: Detection) -> Steps:
        grasped = object_class(detection.object_class)
        plan = self._plan(grasped.grasp_point(detection.position), self.obstacles_near(detection.position),
                          kind=grasped.grasp.kind, heading=detection.yaw if grasped.grasp.aligned else None)
        return succeeded(f"grasp planned in {plan.solve_time * 1000:.0f} ms (torso {plan.torso:.2f} m)", plan)
        yield  # pragma: no cover  (a generator, so planning runs on the first advance())

    # --- where to stand ---------------------------------------------------------------------------
    def find_stance(self, target: tuple[float, float, float], surface: Surface | None = None,
                    object_class: str | None = None) -> RobotAction:
        """When holding something, `target` is where its bottom goes (as for place); else the detected
        position of an `object_class` to grasp (None: the tool's point, for a side grasp)."""
        return GeneratorAction("find_stance", self._find_stance(target, surface, object_class))

    def _find_stance(self, target: tuple[float, float, float], surface: Surface | None,
                     grasped_class: str | None) -> Steps:
        started = time.perf_counter()
        level = self.semantic_map.level_by_floor(self.floor)
        surface = surface or self.surface_under(target)
        grasped = None if self._held or grasped_class is None else object_class(grasped_class)
        reach_for = self._reach_point(target, grasped)
        kind = self._held_class().grasp.kind if self._held else grasped.grasp.kind if grasped else SIDE
        arms = self._arms_for(reach_for)
        floor_z = self.sim.joint_position("z")
        lo, hi = self.planner().torso_range
        shoulders = (floor_z + PR2.arm.shoulder_height + lo, floor_z + PR2.arm.shoulder_height + hi)
        grid, here = self.grid(level.name), self.pose()
        verdicts: dict[str, str] = {}
        options: list[tuple[float, StanceCandidate]] = []
        for side in stance_candidates(surface, reach_for, arms, shoulders, PR2, from_above=kind == TOP):
            verdicts[side.side] = self._side_options(grid, here, side, options)
        options.sort(key=lambda option: option[0])
        obstacles = self.obstacles_near(reach_for)
        for k, (length, candidate) in enumerate(options):
            yield running(k / len(options), f"checking the arm's reach from stance {k + 1} of {len(options)}")
            try:
                plan = self._plan(reach_for, obstacles, (candidate.x, candidate.y, floor_z, candidate.yaw),
                                  (candidate.arm,), kind)
            except ActionFailure:
                verdicts[candidate.side] = "the arm's inverse kinematics finds no grasp from any free stance"
                continue
            LOG.info("stance for %s: %s side, %.2f m away by path, %s arm, torso %.2f m (%d checked, %.0f ms)",
                     target, candidate.side, length, candidate.arm, plan.torso, k + 1,
                     (time.perf_counter() - started) * 1e3)
            pose = PlanarPose(self.floor, candidate.x, candidate.y, wrap(candidate.yaw))
            return succeeded(f"stand on the {candidate.side} side of {surface.name or 'the target'}, "
                             f"{length:.1f} m away, {candidate.arm} arm", pose)
        what = f"({target[0]:.2f}, {target[1]:.2f}, {target[2]:.2f})" + (f" on {surface.name}" if surface.name else "")
        raise ActionFailure(FailureReason.UNREACHABLE, f"no stance reaches {what}: " +
                            "; ".join(f"{side}: {why}" for side, why in verdicts.items()))

    @staticmethod
    def _side_options(grid: OccupancyGrid, here: PlanarPose, side: SideStances,
                      options: list[tuple[float, StanceCandidate]]) -> str:
        """Add a side's best stances (free floor, a path from here) to `options`; say what is wrong if none.
        Free and reachable at the stance's own heading: an outline grown ahead by what an arm holds may fit
        a cell facing along the furniture but not facing it (the drive would stop short, out of reach)."""
        if not side.candidates:
            return "beyond the arm's reach"
        free = [c for c in side.candidates if grid.is_free((c.x, c.y), c.yaw)]
        if not free:
            return "no free floor within reach"
        kept = 0
        for candidate in free:
            if not grid.reachable((here.x, here.y), (candidate.x, candidate.y), here.yaw, candidate.yaw):
                continue
            length = grid.path_length((here.x, here.y), (candidate.x, candidate.y))
            if length is None:
                continue
            options.append((length, candidate))
            kept += 1
            if kept == STANCES_PER_SIDE:
                break
        return "checked by inverse kinematics" if kept else "no path from here"

    def surface_under(self, point: Sequence[float]) -> Surface:
        """The top of the map's furniture under `point` (the highest at or below it), else a top of no size
        at the point itself, so that the robot stands around it."""
        level = self.semantic_map.level_by_floor(self.floor).name
        tops = [Surface.from_furniture(f) for f in self.semantic_map.furniture if f.level == level]
        below = [t for t in tops if t.contains(point[:2]) and t.top <= point[2] + SUPPORT_TOLERANCE]
        return max(below, key=lambda t: t.top, default=Surface(None, tuple(float(v) for v in point), (0.0, 0.0)))

    def _reach_point(self, target: Sequence[float], grasped: ObjectClass | None) -> tuple[float, float, float]:
        """Where the tool frame goes for `target`: holding something, above the point its bottom goes to by
        the height it is held at; else the grasp point of the `grasped` class's object detected at `target`
        (None: the target itself)."""
        if self._held:
            return (float(target[0]), float(target[1]), float(target[2]) + self._held_class().grasp.height
                    + PLACE_CLEARANCE)
        if grasped is not None:
            return grasped.grasp_point(tuple(float(v) for v in target))
        return tuple(float(v) for v in target)

    def _held_class(self) -> ObjectClass:
        return object_class(self.sim.world.object_specs[self._held[1]].object_class)

    # --- arm motions ---------------------------------------------------------------------------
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

    def _run_arm(self, arm: str, configurations: Sequence[Sequence[float]], lo: float, hi: float,
                 via: bool = False) -> Steps:
        """Through each configuration in turn, each segment taking ARM_SEGMENT_TIME (VIA_SEGMENT_TIME for
        via points) or as long as the joints' speed limits need, and until the arm has arrived there (what
        follows, a grasp or a drive, assumes it has); a plan's configurations are also given time to settle."""
        n = max(len(configurations), 1)
        for k, configuration in enumerate(configurations):
            targets = self._arm_targets(arm, configuration)
            duration = self._segment_time(targets, VIA_SEGMENT_TIME if via else ARM_SEGMENT_TIME)
            yield from move_joints(self.sim, targets, duration, lo + (hi - lo) * k / n, lo + (hi - lo) * (k + 1) / n,
                                   settle=0.0 if via else SETTLE_TIME, message="moving the arm",
                                   tolerance=ARM_TOLERANCE)
        return succeeded()

    def _segment_time(self, targets: dict[str, float], at_least: float) -> float:
        """How long moving the joints to `targets` takes at their speed limits, or `at_least`."""
        return max([at_least] + [abs(q - self.sim.joint_position(name)) / self._speed_limit(name)
                                 for name, q in targets.items()])

    def _speed_limit(self, joint_name: str) -> float:
        return float(self.sim.plant.GetJointByName(joint_name, self.sim.world.robot).velocity_upper_limits()[0])

    def _tuck(self, arm: str, lo: float, hi: float) -> Steps:
        tuck = [TUCK[f"{arm}_{name}"] for name in ARM_JOINTS]
        return (yield from self._run_arm(arm, [tuck], lo, hi))

    def _move_torso(self, height: float, lo: float, hi: float, also: dict[str, float],
                    at_least: float = 0.0) -> Steps:
        """Drive the torso to `height` at the lift joint's speed limit (the model's) while the joints in
        `also` move to their targets; the lift is slow, so the arm's first move goes along with it."""
        targets = {TORSO_JOINT: height, **also}
        moving = [name for name in targets if "finger" not in name]  # fingers stop where the object is
        return (yield from move_joints(self.sim, targets, self._segment_time(targets, at_least), lo, hi,
                                       message=f"moving the torso to {height:.2f} m", tolerance=ARM_TOLERANCE,
                                       waited_for=moving))

    def _tool_position(self, arm: str) -> np.ndarray:
        frame = self.sim.plant.GetFrameByName(f"{arm}_gripper_tool_frame", self.sim.world.robot)
        return frame.CalcPoseInWorld(self.sim.plant_context).translation()

    def _arm_configuration(self, arm: str) -> tuple[float, ...]:
        return tuple(self.sim.joint_position(f"{arm}_{name}") for name in ARM_JOINTS)

    def _over_front_edge(self, arm: str, z: float, held_out: float = 0.0) -> tuple[float, float, float]:
        """A tool point over the base's front edge (or `held_out` ahead of it, for an object carried out
        ahead), in line with `arm`'s shoulder, at height `z`: where the held object passes between the
        furniture and the carry posture without sweeping the furniture."""
        held = self._held_shape()
        settings, base = self.planner().settings, self._base_pose()
        # in from the front edge by how far the object reaches ahead of the grasp point, the gripper's allowed
        # tilt over its half-height and the planner's clearance
        ahead = PR2.footprint.length / 2 + held_out - held.ahead() - held.height / 2 * math.sin(settings.vertical_tolerance) - \
            settings.clearance
        _, sy = shoulder_xy(PR2, arm)
        c, s = math.cos(base[3]), math.sin(base[3])
        return (base[0] + c * ahead - s * sy, base[1] + s * ahead + c * sy, z)

    def _held_shape(self) -> HeldShape:
        """What the arm holds: a box of its outline where the hand was turned to it, else a cylinder."""
        entry = self._held_class()
        return HeldShape.of(entry, self._held_aligned)

    def _to_carry(self, arm: str, plan: GraspPlan, lo: float, hi: float) -> Steps:
        """From the grasp, lift the object off its support, draw it back over the base's front edge and fold
        the arm into the carry posture, inside the footprint the navigation plans with (the torso raised
        first where the posture needs it higher)."""
        planner, base = self.planner(), self._base_pose()
        lift = planner.settings.pregrasp_offset / 2
        raised = (plan.object_position[0], plan.object_position[1], plan.object_position[2] + lift)
        lifted = self._via(arm, plan.torso, [raised], plan.joint_trajectory[-1])
        seed = lifted[-1] if lifted else plan.joint_trajectory[-1]
        path = lifted + self._front_edge(arm, plan.torso, raised[2], seed)
        held = self._held_shape()
        carry = planner.carry_configuration(arm, held, path[-1] if path else plan.joint_trajectory[-1])
        if carry is None:
            LOG.warning("no carry posture for the %s arm holding %s: the arm stays where it is", arm, self._held[0])
        elif carry.held_out:
            path = lifted + self._front_edge(arm, plan.torso, raised[2], seed, carry.held_out)
        self._carry = carry
        if carry is None or not path:
            return (yield from self._run_arm(arm, path, lo, hi, via=True))
        torso = max(plan.torso, carry.min_torso)
        folding = planner.fold(base, torso, path[-1], carry.joints, arm, held.kind, held.across(base[3]))
        middle = (lo + hi) / 2
        yield from self._run_arm(arm, path, lo, middle, via=True)
        if torso > plan.torso:
            yield from self._move_torso(torso, middle, middle, {})
        return (yield from self._run_arm(arm, folding, middle, hi, via=True))

    def _from_carry(self, arm: str, plan: GraspPlan) -> list[tuple[float, ...]]:
        """Configurations from the carry posture to the put-down plan's start: out over the base's front edge
        at the put-down height (lifted), the way `_to_carry` folds in, reversed."""
        planner, base = self.planner(), self._base_pose()
        lifted = plan.object_position[2] + planner.settings.pregrasp_offset / 2
        held_out = self._carry.held_out if self._carry else 0.0
        over_edge = self._front_edge(arm, plan.torso, lifted, plan.joint_trajectory[0], held_out)
        if not over_edge:
            return []
        held = self._held_shape()
        folding = planner.fold(base, plan.torso, over_edge[0], self._arm_configuration(arm), arm, held.kind,
                               held.across(base[3]))
        return [*reversed(folding[:-1]), over_edge[0]]

    def _front_edge(self, arm: str, torso: float, z: float, seed: Sequence[float],
                    held_out: float = 0.0) -> list[tuple[float, ...]]:
        """Arm joints with the held object over the base's front edge (`_over_front_edge`) at height `z`, or as
        little higher as the arm's kinematics need, in steps of the lift (a hand pointing down reaches in near
        the body only about as high as its shoulder), up to the highest the tool can be: the stretched arm
        above the shoulder (for a hand pointing down, the tool a hand's length below the wrist so stretched);
        [] when none is reachable."""
        planner, base = self.planner(), self._base_pose()
        held = self._held_shape()
        heading = held.across(base[3])
        shoulder = planner.shoulder_position(base, torso, arm)[2]
        highest = shoulder + PR2.arm.reach - (2 * PR2.arm.hand if held.kind == TOP else 0.0)
        step = planner.settings.pregrasp_offset / 2
        for height in np.arange(z, max(highest, z) + 1e-9, step):
            point = self._over_front_edge(arm, float(height), held_out)
            q = planner.waypoint(base, torso, point, seed, arm, held.kind, heading)
            if q is not None:
                if height > z:
                    LOG.info("over the front edge at %.2f m, %.2f m above the lift (the arm reaches no lower there)",
                             height, height - z)
                return [q]
        LOG.warning("no arm configuration holds %s over the front edge from %.2f m up to %.2f m", self._held[0], z,
                    highest)
        return []

    def _via(self, arm: str, torso: float, points: Sequence[Sequence[float]],
             seed: Sequence[float]) -> list[tuple[float, ...]]:
        """Arm configurations with the tool upright (for the held object's grasp) at each point in turn, each
        solved from the one before."""
        base = self._base_pose()
        held = self._held_shape() if self._held else None
        kind, heading = (held.kind, held.across(base[3])) if held else (SIDE, None)
        path = []
        for point in points:
            q = self.planner().waypoint(base, torso, point, seed, arm, kind, heading)
            if q is None:
                LOG.warning("no arm configuration with the tool at %s", tuple(round(v, 2) for v in point))
                continue
            path.append(q)
            seed = q
        return path

    # --- grasp and put down ----------------------------------------------------------------------
    def grasp(self, plan: GraspPlan, object_name: str) -> RobotAction:
        if self._held:
            return finished("grasp", ActionUpdate(ActionState.FAILED, failure=FailureReason.GRASP_FAILED,
                                                  message=f"already holding {self._held[0]}"))
        return GeneratorAction("grasp", self._grasp(plan, object_name))

    def _grasp(self, plan: GraspPlan, object_name: str) -> Steps:
        sim, arm = self.sim, plan.arm
        first, *approach = plan.joint_trajectory
        try:
            yield from self._move_torso(plan.torso, 0.0, 0.25,
                                        {**self._gripper(arm, 1.0), **self._arm_targets(arm, first)}, ARM_SEGMENT_TIME)
            yield from self._run_arm(arm, approach, 0.25, 0.55)
            yield from move_joints(sim, self._gripper(arm, 0.7), GRIPPER_TIME, 0.55, 0.65, message="closing the gripper")
            body_object, distance = self._nearest_object(arm)
            if body_object is None or distance > HOLD_DISTANCE:
                raise ActionFailure(FailureReason.GRASP_FAILED, f"nothing between the fingers "
                                                                f"(nearest object {distance:.2f} m from the tool frame)")
        except ActionFailure:
            yield from self._withdraw(arm, plan)
            raise
        sim.plant.SetConstraintActiveStatus(sim.plant_context, sim.world.welds[(body_object, arm)], True)
        self._held = (object_name, body_object, arm)
        self._carry, self._held_aligned = None, plan.heading is not None
        yield from self._to_carry(arm, plan, 0.65, 1.0)
        return succeeded(f"holding {object_name}")

    def _withdraw(self, arm: str, plan: GraspPlan) -> Steps:
        """After a grasp that failed: open the gripper, back out along the approach and tuck the arm, so that
        the robot fits its footprint again and can drive on (an arm left out over the furniture grows the
        outline until no path leads anywhere)."""
        try:
            yield from self._open_and_back_out(arm, plan, 0.65, 1.0, "opening")
        except ActionFailure as failure:
            LOG.warning("the %s arm could not withdraw after the failed grasp: %s", arm, failure)

    def _open_and_back_out(self, arm: str, plan: GraspPlan, lo: float, hi: float, message: str) -> Steps:
        """Open the gripper, back out along the plan's approach to its pre-grasp and tuck the arm."""
        opened, backed = lo + (hi - lo) / 4, lo + (hi - lo) * 5 / 8
        yield from move_joints(self.sim, self._gripper(arm, 1.0), GRIPPER_TIME, lo, opened, message=message)
        yield from self._run_arm(arm, list(reversed(plan.joint_trajectory[:-1])), opened, backed)
        yield from self._tuck(arm, backed, hi)

    def _nearest_object(self, arm: str) -> tuple[str | None, float]:
        tool = self._tool_position(arm)
        best, best_distance = None, math.inf
        for name, body in self.sim.world.objects.items():
            p = body.EvalPoseInWorld(self.sim.plant_context).translation()
            grasp_point = p + [0, 0, object_class(self.sim.world.object_specs[name].object_class).grasp.height]
            distance = float(np.linalg.norm(grasp_point - tool))
            if distance < best_distance:
                best, best_distance = name, distance
        return best, best_distance

    def place(self, position: tuple[float, float, float], surface: Surface | None = None) -> RobotAction:
        if not self._held:
            return finished("place", ActionUpdate(ActionState.FAILED, failure=FailureReason.NOT_HOLDING,
                                                  message="the gripper holds nothing"))
        if surface is not None and not (surface.contains(position[:2])
                                        and abs(position[2] - surface.top) <= SUPPORT_TOLERANCE):
            return finished("place", ActionUpdate(ActionState.FAILED, failure=FailureReason.INVALID_GOAL,
                                                  message=f"({position[0]:.2f}, {position[1]:.2f}, {position[2]:.2f}) "
                                                          f"is not on the top of {surface.name or 'the surface'}"))
        return GeneratorAction("place", self._place(position))

    def _place(self, position: tuple[float, float, float]) -> Steps:
        sim = self.sim
        name, body_object, arm = self._held
        target = self._reach_point(position, None)
        plan = self._plan(target, self.obstacles_near(target), kind=self._held_class().grasp.kind)
        vias = self._from_carry(arm, plan) or [plan.joint_trajectory[0]]
        if self._carry is not None and plan.torso < self._carry.min_torso:
            # below the height the posture holds it clear of the base from: out over the front edge first
            yield from self._run_arm(arm, vias, 0.0, 0.25, via=True)
            yield from self._move_torso(plan.torso, 0.25, 0.35, {})
        else:
            yield from self._move_torso(plan.torso, 0.0, 0.25, self._arm_targets(arm, vias[0]), VIA_SEGMENT_TIME)
            yield from self._run_arm(arm, vias[1:], 0.25, 0.35, via=True)
        yield from self._run_arm(arm, plan.joint_trajectory, 0.35, 0.6)
        sim.plant.SetConstraintActiveStatus(sim.plant_context, sim.world.welds[(body_object, arm)], False)
        self._held, self._carry, self._held_aligned = None, None, False
        yield from self._open_and_back_out(arm, plan, 0.6, 1.0, "releasing")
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
