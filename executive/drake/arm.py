"""The PR2's arms as one part of the body: grasp planning by Drake's inverse kinematics (the torso height
included), grasping, carrying (carry.py) and putting down; which arm holds what.

The arm asks the base where it stands (it plans from the base's pose) and the map what furniture and walls
are near (what the robot knows, never what the simulator holds). Ground truth is touched only by physics:
which body the closing gripper holds. Opening and closing containers will be this part's too.
"""
from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from executive.contract.results import FailureReason
from executive.contract.robot import MERGE_RADIUS, ActionState, ActionUpdate, Detection, GraspPlan, RobotAction, Surface
from executive.drake.actions import ActionFailure, GeneratorAction, Steps, finished, move_joints, succeeded
from executive.drake.arm_motion import ARM_SEGMENT_TIME, GRIPPER_TIME, TORSO_JOINT, VIA_SEGMENT_TIME, ArmMotion
from executive.drake.base import Base, BasePose
from executive.drake.carry import Carry, Held, WayOut
from executive.drake.containers import Containers
from executive.drake.grasp_planner import GraspPlanner
from executive.drake.object_classes import SIDE, ObjectClass, object_class
from executive.drake.simulation import Simulation
from executive.drake.stance import shoulder_xy
from knowledge.building_geometry import WallSegment, level_geometry, obstacles_near
from knowledge.insides import inside_holding
from knowledge.model import Pose, Size
from knowledge.robot_profile import PR2
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

HOLD_DISTANCE = 0.06  # m: the closing gripper holds a body whose grasp point is this near its tool frame
OBSTACLE_RADIUS = 1.5  # m: map furniture this near the target goes to the grasp planner
PLACE_CLEARANCE = 0.01  # m: an object is let go this high above its delivery pose
SUPPORT_TOLERANCE = 0.05  # m: a point this near a top's height is on it


class Arm:
    def __init__(self, sim: Simulation, semantic_map: SemanticMap, base: Base, containers: Containers,
                 drake_models: Path | None = None):
        self.sim, self.semantic_map, self.base, self.drake_models = sim, semantic_map, base, drake_models
        self.containers = containers
        self.motion = ArmMotion(sim)
        self.held: Held | None = None
        self._planner: GraspPlanner | None = None
        self._walls: dict[str, tuple[WallSegment, ...]] = {}  # per level, from the map
        # the arms that opened a part still open (the opener's record, set by the robot that has both): a grasp
        # takes the other arm where it reaches, so that the opening arm is free to run its path back and close it
        self.closing_arms: Callable[[], frozenset[str]] = frozenset

    def holding(self) -> str | None:
        return self.held.name if self.held else None

    def holding_arm(self) -> str | None:
        return self.held.arm if self.held else None

    def planner(self) -> GraspPlanner:
        if self._planner is None:
            self._planner = GraspPlanner(self.drake_models, profile=self.sim.profile)
        return self._planner

    def obstacles_near(self, point: Sequence[float]) -> list[tuple[Pose, Size]]:
        """The map's furniture boxes and the walls its rooms make that come within OBSTACLE_RADIUS of `point`
        (what the robot knows, not what the simulator holds), and the objects the map knows standing there (as the
        robot last saw them: on a cluttered top, the others beside the one it reaches for, which stands at `point`
        itself; not what it holds). An arm planned without the walls reaches through
        one beside a top's end and is stopped there. A piece with a door or drawer the robot left open is its boards
        and parts where they stand (Containers.boxes), so that the arm may reach in through the opening."""
        level = self.base.level().name
        if level not in self._walls:
            self._walls[level] = level_geometry(self.semantic_map, level).walls
        boxes = obstacles_near(self.semantic_map, level, point[0], point[1], OBSTACLE_RADIUS, self._walls[level])
        boxes += self._objects_near(point, level)
        opened = {self.containers.piece_of(part).name: self.containers.piece_of(part)
                  for part in self.containers.open_parts(level)}
        for piece in opened.values():  # reaching in through the opening: the piece as it is built, not its box
            if (piece.pose, piece.size) in boxes:
                boxes.remove((piece.pose, piece.size))
                boxes += self.containers.boxes(piece)
        return boxes

    def _objects_near(self, point: Sequence[float], level: str) -> list[tuple[Pose, Size]]:
        """Boxes of the map's objects on `level` within OBSTACLE_RADIUS of `point` but not at it (MERGE_RADIUS),
        except the one held: centred where the robot saw them (a detection's position is the object's centre)."""
        boxes = []
        for instance in self.semantic_map.objects:
            pose = self.semantic_map.pose_of(instance.name)
            if pose is None or instance.name == self.holding() or min(instance.size.depth, instance.size.height) <= 0:
                continue
            if MERGE_RADIUS < math.hypot(pose.x - point[0], pose.y - point[1]) < OBSTACLE_RADIUS \
                    and (where := self.semantic_map.level_at(pose)) is not None and where.name == level:
                boxes.append((pose, instance.size))
        return boxes

    def arms_for(self, target: Sequence[float]) -> tuple[str, ...]:
        """The arm holding something, else both: one that no open part needs to close it (`closing_arms`) first,
        of those the one whose shoulder is nearer the target (the TUM kitchen's door6, door7 and drawer3 were
        left open: the arm that opened them held the cup, and the other held their handles from no stance)."""
        if self.held:
            return (self.held.arm,)
        base = self.base.planning_pose()
        c, s = math.cos(base[3]), math.sin(base[3])

        def distance(arm: str) -> float:
            sx, sy = shoulder_xy(PR2, arm)
            return math.hypot(base[0] + c * sx - s * sy - target[0], base[1] + s * sx + c * sy - target[1])
        needed = self.closing_arms()
        return tuple(sorted(("r", "l"), key=lambda arm: (arm in needed, distance(arm))))

    def plan(self, target: Sequence[float], obstacles: list[tuple[Pose, Size]], base: BasePose | None = None,
             arms: Sequence[str] | None = None, kind: str = SIDE, heading: float | None = None) -> GraspPlan:
        """A plan (torso height included) of a `kind` grasp for the first of `arms` that reaches `target`
        (the tool frame's point) from `base`, the hand turned to `heading` where given."""
        base = base or self.base.planning_pose()
        messages = []
        current = self.sim.joint_position(TORSO_JOINT)
        for arm in arms or self.arms_for(target):
            result = self.planner().plan_with_torso(base, tuple(float(v) for v in target), obstacles, arm, current,
                                                    kind, heading)
            if result.plan is not None:
                return result.plan
            messages.append(f"{arm} arm: {result.message}")
        raise ActionFailure(FailureReason.UNREACHABLE, "; ".join(messages) or f"no arm configuration reaches {target}")

    def reach_point(self, target: Sequence[float], grasped: ObjectClass | None) -> tuple[float, float, float]:
        """Where the tool frame goes for `target`: holding something, above the point its bottom goes to by
        the height it is held at; else the grasp point of the `grasped` class's object detected at `target`
        (None: the target itself)."""
        if self.held:
            return (float(target[0]), float(target[1]), float(target[2]) + self.held.entry.grasp.height
                    + PLACE_CLEARANCE)
        if grasped is not None:
            return grasped.grasp_point(tuple(float(v) for v in target))
        return tuple(float(v) for v in target)

    # --- grasp --------------------------------------------------------------------------------
    def plan_grasp(self, detection: Detection) -> RobotAction:
        return GeneratorAction("plan_grasp", self._plan_grasp(detection))

    def _plan_grasp(self, detection: Detection) -> Steps:
        grasped = object_class(detection.object_class)
        plan = self.plan(grasped.grasp_point(detection.position), self.obstacles_near(detection.position),
                         kind=grasped.grasp.kind, heading=detection.yaw if grasped.grasp.aligned else None)
        return succeeded(f"grasp planned in {plan.solve_time * 1000:.0f} ms (torso {plan.torso:.2f} m)", plan)
        yield  # pragma: no cover  (a generator, so planning runs on the first advance())

    def grasp(self, plan: GraspPlan, object_name: str) -> RobotAction:
        if self.held:
            return finished("grasp", ActionUpdate(ActionState.FAILED, failure=FailureReason.GRASP_FAILED,
                                                  message=f"already holding {self.held.name}"))
        return GeneratorAction("grasp", self._grasp(plan, object_name))

    def _grasp(self, plan: GraspPlan, object_name: str) -> Steps:
        sim, arm, motion = self.sim, plan.arm, self.motion
        first, *approach = plan.joint_trajectory
        try:
            yield from motion.move_torso(plan.torso, 0.0, 0.25, {**motion.gripper(arm, 1.0),
                                                                 **motion.arm_targets(arm, first)}, ARM_SEGMENT_TIME)
            yield from motion.run_arm(arm, approach, 0.25, 0.55)
            yield from move_joints(sim, motion.gripper(arm, 0.7), GRIPPER_TIME, 0.55, 0.65,
                                   message="closing the gripper")
            body_object, distance = self._nearest_object(arm)
            if body_object is None or distance > HOLD_DISTANCE:
                raise ActionFailure(FailureReason.GRASP_FAILED, f"nothing between the fingers "
                                                                f"(nearest object {distance:.2f} m from the tool frame)")
        except ActionFailure:
            yield from self._withdraw(arm, plan)
            raise
        sim.plant.SetConstraintActiveStatus(sim.plant_context, sim.world.welds[(body_object, arm)], True)
        entry = object_class(sim.world.object_specs[body_object].object_class)
        self.held = Held(object_name, body_object, arm, entry, aligned=plan.heading is not None)
        yield from Carry(self.base, motion, self.planner, self.held).to_carry(
            arm, plan, 0.65, 1.0, self.obstacles_near(plan.object_position), self.way_out(plan.object_position))
        return succeeded(f"holding {object_name}")

    def way_out(self, point: Sequence[float]) -> WayOut | None:
        """The front an object grasped at `point` leaves its container through: of the map's inside behind a door
        that holds the point (a drawer's tray is left upwards, Carry.lift), else None."""
        inside = inside_holding(Pose(float(point[0]), float(point[1]), float(point[2])), self.semantic_map.insides)
        if inside is None or inside.kind != "door":
            return None
        outward = self.containers.outward(inside.part)
        return WayOut(inside.pose, inside.size, (float(outward[0]), float(outward[1])))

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
        yield from move_joints(self.sim, self.motion.gripper(arm, 1.0), GRIPPER_TIME, lo, opened, message=message)
        yield from self.motion.run_arm(arm, list(reversed(plan.joint_trajectory[:-1])), opened, backed)
        yield from self.motion.tuck(arm, backed, hi)

    def _nearest_object(self, arm: str) -> tuple[str | None, float]:
        tool = self.motion.tool_position(arm)
        best, best_distance = None, math.inf
        for name, body in self.sim.world.objects.items():
            p = body.EvalPoseInWorld(self.sim.plant_context).translation()
            grasp_point = p + [0, 0, object_class(self.sim.world.object_specs[name].object_class).grasp.height]
            distance = float(np.linalg.norm(grasp_point - tool))
            if distance < best_distance:
                best, best_distance = name, distance
        return best, best_distance

    # --- put down -----------------------------------------------------------------------------
    def place(self, position: tuple[float, float, float], surface: Surface | None = None) -> RobotAction:
        if not self.held:
            return finished("place", ActionUpdate(ActionState.FAILED, failure=FailureReason.NOT_HOLDING,
                                                  message="the gripper holds nothing"))
        if surface is not None and not (surface.contains(position[:2])
                                        and abs(position[2] - surface.top) <= SUPPORT_TOLERANCE):
            return finished("place", ActionUpdate(ActionState.FAILED, failure=FailureReason.INVALID_GOAL,
                                                  message=f"({position[0]:.2f}, {position[1]:.2f}, {position[2]:.2f}) "
                                                          f"is not on the top of {surface.name or 'the surface'}"))
        return GeneratorAction("place", self._place(position))

    def _place(self, position: tuple[float, float, float]) -> Steps:
        sim, held, motion = self.sim, self.held, self.motion
        target = self.reach_point(position, None)
        plan = self.plan(target, self.obstacles_near(target), kind=held.entry.grasp.kind)
        vias = Carry(self.base, motion, self.planner, held).from_carry(held.arm, plan) or [plan.joint_trajectory[0]]
        if held.posture is not None and plan.torso < held.posture.min_torso:
            # below the height the posture holds it clear of the base from: out over the front edge first
            yield from motion.run_arm(held.arm, vias, 0.0, 0.25, via=True)
            yield from motion.move_torso(plan.torso, 0.25, 0.35, {})
        else:
            yield from motion.move_torso(plan.torso, 0.0, 0.25, motion.arm_targets(held.arm, vias[0]),
                                         VIA_SEGMENT_TIME)
            yield from motion.run_arm(held.arm, vias[1:], 0.25, 0.35, via=True)
        yield from motion.run_arm(held.arm, plan.joint_trajectory, 0.35, 0.6)
        sim.plant.SetConstraintActiveStatus(sim.plant_context, sim.world.welds[(held.body, held.arm)], False)
        self.held = None
        yield from self._open_and_back_out(held.arm, plan, 0.6, 1.0, "releasing")
        return succeeded(f"placed {held.name} at ({position[0]:.2f}, {position[1]:.2f}, {position[2]:.2f})")
