"""Grasping the found object and putting it down on the delivery surface, moving the base where needed.

fetch_subtree:    Selector[ Sequence[ Not given up on?, grasp ], Give up on it (fails: the search goes on) ]
grasp_subtree:    Sequence[ Forget arm failures, Retry[ Sequence[ Approach, Plan grasp, Grasp ] ] ]
put_down_subtree: Sequence[ Choose the put-down point, Retry[ Sequence[ Approach, Put down ] ] ]
Approach:         Selector[ Reached? (no UNREACHABLE arm failure), Sequence[ Find a stance, Drive there ] ]

The stance comes from the robot (`Robot.find_stance`): a pose on a free side of the furniture from which
the arm's inverse kinematics reaches the target, nearest by path. Without an explicit point the object goes
on the delivery surface where it is free and nearest to where the robot stands (`put_down_point`).
"""
from __future__ import annotations

import math
import operator
from typing import Any, Callable, Sequence

import numpy as np
import py_trees
from py_trees.common import Status

from executive.contract.robot import ActionUpdate, GraspPlan, PlanarPose, RobotAction, Surface
from executive.contract.results import FailureReason, LeafFailure
from knowledge.model import Furniture, ObjectInstance
from knowledge.relations import SUPPORT_ABOVE, SUPPORT_BELOW
from trees import blackboard_keys as keys
from trees.base import ContextLeaf, RobotActionLeaf
from trees.context import MissionContext
from trees.motion import DriveTo

MIN_USEFUL_MOVE = 0.05  # metres: closer than this, moving the base will not change the answer
# metres kept between a put-down object and the top's edges or another object: the arm's placing error
# (IK tolerance, joint tracking, the release) with room to spare
PUT_DOWN_CLEARANCE = 0.02
PUT_DOWN_STEP = 0.01  # metres between the candidate put-down points on a top


def put_down_point(surface: Surface, near: tuple[float, float], radius: float,
                   occupied: Sequence[tuple[tuple[float, float], float]] = (),
                   clearance: float = PUT_DOWN_CLEARANCE) -> tuple[float, float, float] | None:
    """The point of `surface` nearest `near` where an object of footprint `radius` fits: inside the top
    by its radius plus `clearance`, and that far clear of each `occupied` (centre, radius); None if none."""
    inset = radius + clearance
    half_u, half_v = surface.size[0] / 2 - inset, surface.size[1] / 2 - inset
    if half_u < 0 or half_v < 0:
        return None
    us = np.linspace(-half_u, half_u, max(2, int(math.ceil(2 * half_u / PUT_DOWN_STEP)) + 1))
    vs = np.linspace(-half_v, half_v, max(2, int(math.ceil(2 * half_v / PUT_DOWN_STEP)) + 1))
    u, v = (grid.ravel() for grid in np.meshgrid(us, vs))
    c, s = math.cos(surface.yaw), math.sin(surface.yaw)
    x, y = surface.centre[0] + c * u - s * v, surface.centre[1] + s * u + c * v
    free = np.ones(len(x), dtype=bool)
    for (ox, oy), other in occupied:
        free &= np.hypot(x - ox, y - oy) >= other + radius + clearance
    if not free.any():
        return None
    best = int(np.argmin(np.where(free, np.hypot(x - near[0], y - near[1]), np.inf)))
    return (float(x[best]), float(y[best]), surface.top)


def footprint_radius(depth: float, width: float) -> float:
    """Half the diagonal of an object's footprint: the circle it fills whatever its yaw."""
    return math.hypot(depth, width) / 2


def supporting_surface(context: MissionContext, instance: str) -> Surface | None:
    """The top of the map's furniture that the instance was last seen standing on."""
    furniture = context.semantic_map.furniture_under(instance)
    return Surface.from_furniture(furniture) if isinstance(furniture, Furniture) else None


class WithinReach(py_trees.behaviours.CheckBlackboardVariableValue):
    """Condition: the last plan or put-down did not fail UNREACHABLE (else the base must move)."""

    def __init__(self, name: str):
        super().__init__(name, py_trees.common.ComparisonExpression(
            f"{keys.NAMESPACE}/{keys.ARM_FAILURE}", FailureReason.UNREACHABLE, operator.ne))


# What the arm reaches for, from the mission context and a reader of the blackboard keys a leaf reads:
# the point, the surface it is on (None: whatever the map says is under it) and the class of the object
# to grasp there (None: putting down what the gripper holds).
TargetOf = Callable[[MissionContext, Callable[[str], Any]],
                    tuple[tuple[float, float, float], Surface | None, str | None]]


class FindStance(RobotActionLeaf):
    """Ask the robot where to stand so that the arm reaches the target that `target_of` finds in the
    keys `reads`; the answer goes to STANCE. Asked again for the same target from the same pose after
    the robot found none, it fails at once with the same answer (a retry would only repeat the search)."""

    doing = "looking for a stance that reaches the target"

    def __init__(self, name: str, reads: Sequence[str], target_of: TargetOf):
        super().__init__(name, reads=reads, writes=[keys.STANCE])
        self.target_of = target_of
        self._target: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self._none_from: tuple[tuple[float, float, float], PlanarPose, str] | None = None  # target, pose, why

    def start(self) -> RobotAction | Status:
        self._target, surface, object_class = self.target_of(self.context, self.bb.get)
        if self._none_from is not None and self._none_from[0] == self._target and \
                _same_stance(self._none_from[1], self.context.robot.pose()):
            return self.fail(FailureReason.UNREACHABLE, self._none_from[2])
        self.doing = "finding where to stand to reach ({:.2f}, {:.2f}, {:.2f})".format(*self._target) + \
            (f" on {surface.name}" if surface is not None and surface.name else "")
        return self.context.robot.find_stance(self._target, surface, object_class)

    def succeeded(self, result: PlanarPose) -> Status:
        self.bb.set(keys.STANCE, result)
        base = self.context.robot.pose()
        self.context.events.emit("decision", leaf=self.name, decision="stance", target=list(self._target),
                                 move=round(math.hypot(result.x - base.x, result.y - base.y), 4),
                                 goal={"floor": result.floor, "x": result.x, "y": result.y, "yaw": result.yaw})
        self.feedback_message = f"stand at ({result.x:.2f}, {result.y:.2f})"
        return Status.SUCCESS

    def failed(self, update: ActionUpdate) -> Status:
        if update.failure is FailureReason.UNREACHABLE:
            self._none_from = (self._target, self.context.robot.pose(), update.message)
        return super().failed(update)


def _same_stance(a: PlanarPose, b: PlanarPose) -> bool:
    """Too near each other for a stance search from one to answer differently from the other."""
    return a.floor == b.floor and math.hypot(a.x - b.x, a.y - b.y) < MIN_USEFUL_MOVE


def approach_subtree(label: str, reads: Sequence[str], target_of: TargetOf) -> py_trees.behaviour.Behaviour:
    """Nothing to do unless the arm last failed UNREACHABLE; then find a stance that reaches and drive there."""
    return py_trees.composites.Selector(f"{label} / approach if out of reach", memory=True, children=[
        WithinReach(f"{label} / within reach?"),
        py_trees.composites.Sequence(f"{label} / move the base", memory=True, children=[
            FindStance(f"{label} / find a stance", reads, target_of),
            DriveTo(f"{label} / drive to the stance", keys.STANCE),
        ]),
    ])


class PlanGrasp(RobotActionLeaf):
    """Inverse kinematics for pre-grasp and grasp of the target; remembers UNREACHABLE for the approach."""

    def __init__(self, name: str = "Plan grasp"):
        super().__init__(name, reads=[keys.TARGET], writes=[keys.GRASP_PLAN, keys.ARM_FAILURE])

    def start(self) -> RobotAction:
        target: keys.SeenObject = self.bb.get(keys.TARGET)
        self.doing = f"planning a grasp of {target.name}"
        return self.context.robot.plan_grasp(target.detection)

    def succeeded(self, result: GraspPlan) -> Status:
        self.bb.set(keys.GRASP_PLAN, result)
        self.bb.set(keys.ARM_FAILURE, None)
        self.feedback_message = f"grasp with the {result.arm} arm ({len(result.joint_trajectory)} waypoints, " \
                                f"torso {result.torso:.2f} m)"
        return Status.SUCCESS

    def failed(self, update: ActionUpdate) -> Status:
        self.bb.set(keys.ARM_FAILURE, update.failure)
        return super().failed(update)


class Grasp(RobotActionLeaf):
    """Run the grasp plan and close the gripper on the target."""

    def __init__(self, name: str = "Grasp"):
        super().__init__(name, reads=[keys.TARGET, keys.GRASP_PLAN], writes=[keys.ARM_FAILURE])

    def start(self) -> RobotAction:
        target: keys.SeenObject = self.bb.get(keys.TARGET)
        self.doing = f"grasping {target.name}"
        return self.context.robot.grasp(self.bb.get(keys.GRASP_PLAN), target.name)

    def succeeded(self, result: object) -> Status:
        self.context.events.emit("decision", leaf=self.name, decision="grasped",
                                 instance=self.bb.get(keys.TARGET).name)
        return Status.SUCCESS

    def failed(self, update: ActionUpdate) -> Status:
        self.bb.set(keys.ARM_FAILURE, update.failure)
        return super().failed(update)


class NotGivenUp(ContextLeaf):
    """Condition: is the target one the robot has not already failed to grasp? (It may be seen again
    from another place; going for it again would end the same way.)"""

    def __init__(self, name: str = "Not given up on?"):
        super().__init__(name, reads=[keys.TARGET, keys.GIVEN_UP])

    def update(self) -> Status:
        target: keys.SeenObject = self.bb.get(keys.TARGET)
        if target.name in self.read(keys.GIVEN_UP, []):
            return self.fail(FailureReason.UNREACHABLE, f"{target.name} could not be grasped before")
        return Status.SUCCESS


class GiveUpOnTarget(ContextLeaf):
    """The grasp failed for good: remember the instance, forget it as the target (and where it was found),
    and fail, keeping the grasp's reason, so that the search goes on to the next candidate."""

    def __init__(self, name: str = "Give up on the target"):
        super().__init__(name, reads=[keys.TARGET, keys.GIVEN_UP], writes=[keys.GIVEN_UP, keys.TARGET, keys.FOUND_IN])

    def update(self) -> Status:
        target: keys.SeenObject = self.bb.get(keys.TARGET)
        given_up = self.read(keys.GIVEN_UP, [])
        self.bb.set(keys.GIVEN_UP, [*given_up, target.name] if target.name not in given_up else given_up)
        self.bb.set(keys.TARGET, None)
        self.bb.set(keys.FOUND_IN, None)
        failure: LeafFailure | None = self.read(keys.FAILURE)
        self.context.events.emit("decision", leaf=self.name, decision="given up", instance=target.name,
                                 reason=failure.reason.value if failure else None)
        self.feedback_message = f"gave up on {target.name}" + (f" ({failure.reason.value})" if failure else "")
        return Status.FAILURE


class ChoosePutDownPoint(ContextLeaf):
    """Where the object goes: the delivery's point if the user gave one, else the point of the delivery
    surface nearest to where the robot stands that is free of the objects the map knows are on it."""

    def __init__(self, name: str = "Choose the put-down point"):
        super().__init__(name, reads=[keys.DELIVERY, keys.TARGET], writes=[keys.PUT_DOWN])

    def update(self) -> Status:
        delivery: keys.Delivery = self.bb.get(keys.DELIVERY)
        point = delivery.at
        if point is None:
            held = self.read(keys.TARGET)
            semantic_map = self.context.semantic_map
            item = semantic_map.entity(held.name) if held is not None else None
            size = item.size if isinstance(item, ObjectInstance) else None
            radius = footprint_radius(size.depth, size.width) if size is not None else 0.0
            base = self.context.robot.pose()
            point = put_down_point(delivery.surface, (base.x, base.y), radius,
                                   self._occupied(delivery.surface, held.name if held else None))
            if point is None:
                return self.fail(FailureReason.NO_ROOM, f"no free spot on {delivery.surface.name or 'the surface'} for the object")
        self.bb.set(keys.PUT_DOWN, point)
        self.context.events.emit("decision", leaf=self.name, decision="put-down point", position=list(point),
                                 surface=delivery.surface.name, asked=delivery.at is not None)
        self.feedback_message = "put it down at ({:.2f}, {:.2f}, {:.2f})".format(*point)
        return Status.SUCCESS

    def _occupied(self, surface: Surface, held: str | None) -> list[tuple[tuple[float, float], float]]:
        """Known objects standing on the surface (as last seen), other than the one being put down."""
        semantic_map = self.context.semantic_map
        occupied = []
        for instance in semantic_map.objects:
            pose = semantic_map.pose_of(instance.name)
            if instance.name == held or pose is None or not surface.contains((pose.x, pose.y)):
                continue
            bottom = pose.z - instance.size.height / 2
            if surface.top - SUPPORT_BELOW <= bottom <= surface.top + SUPPORT_ABOVE:
                occupied.append(((pose.x, pose.y), footprint_radius(instance.size.depth, instance.size.width)))
        return occupied


class PutDown(RobotActionLeaf):
    """Put the held object down at the chosen point on the delivery surface."""

    def __init__(self, name: str = "Put down"):
        super().__init__(name, reads=[keys.DELIVERY, keys.PUT_DOWN, keys.TARGET], writes=[keys.ARM_FAILURE])

    def start(self) -> RobotAction:
        point = self.bb.get(keys.PUT_DOWN)
        self.doing = "putting {} down at ({:.2f}, {:.2f}, {:.2f})".format(self.bb.get(keys.TARGET).name, *point)
        return self.context.robot.place(point, self.bb.get(keys.DELIVERY).surface)

    def succeeded(self, result: object) -> Status:
        self.bb.set(keys.ARM_FAILURE, None)
        self.context.events.emit("decision", leaf=self.name, decision="delivered",
                                 instance=self.bb.get(keys.TARGET).name, position=list(self.bb.get(keys.PUT_DOWN)))
        return Status.SUCCESS

    def failed(self, update: ActionUpdate) -> Status:
        self.bb.set(keys.ARM_FAILURE, update.failure)
        return super().failed(update)


def _grasp_target(context: MissionContext, read: Callable[[str], Any]) -> tuple[tuple[float, float, float],
                                                                               Surface | None, str | None]:
    target: keys.SeenObject = read(keys.TARGET)
    return target.detection.position, supporting_surface(context, target.name), target.detection.object_class


def _put_down_target(context: MissionContext, read: Callable[[str], Any]) -> tuple[tuple[float, float, float],
                                                                                  Surface | None, str | None]:
    return read(keys.PUT_DOWN), read(keys.DELIVERY).surface, None


def _with_base_moves(name: str, attempt: Sequence[py_trees.behaviour.Behaviour],
                     max_base_moves: int) -> py_trees.behaviour.Behaviour:
    sequence = py_trees.composites.Sequence(f"{name} attempt", memory=True, children=list(attempt))
    return py_trees.decorators.Retry(f"{name} (move the base and retry, up to {max_base_moves + 1} tries)",
                                     sequence, max_base_moves + 1)


def grasp_subtree(max_base_moves: int = 2) -> py_trees.behaviour.Behaviour:
    """Plan and grasp; when the plan is UNREACHABLE, move the base to a stance that reaches and retry (bounded)."""
    return py_trees.composites.Sequence("Grasp", memory=True, children=[
        py_trees.behaviours.SetBlackboardVariable("Grasp / forget arm failures", f"{keys.NAMESPACE}/{keys.ARM_FAILURE}",
                                                  None, overwrite=True),
        _with_base_moves("Grasp", [approach_subtree("Grasp", [keys.TARGET], _grasp_target), PlanGrasp(), Grasp()],
                         max_base_moves),
    ])


def fetch_subtree(max_base_moves: int = 2) -> py_trees.behaviour.Behaviour:
    """Grasp the object that fits the description; if it cannot be grasped, give up on it and fail, so
    that the search goes on to the next candidate."""
    return py_trees.composites.Selector("Fetch", memory=True, children=[
        py_trees.composites.Sequence("Fetch / grasp it", memory=True, children=[NotGivenUp(),
                                                                                grasp_subtree(max_base_moves)]),
        GiveUpOnTarget(),
    ])


def put_down_subtree(max_base_moves: int = 2) -> py_trees.behaviour.Behaviour:
    """Choose where the object goes, put it down; when that is UNREACHABLE, move the base and retry."""
    return py_trees.composites.Sequence("Put down", memory=True, children=[
        ChoosePutDownPoint(),
        py_trees.behaviours.SetBlackboardVariable("Put down / forget arm failures",
                                                  f"{keys.NAMESPACE}/{keys.ARM_FAILURE}", None, overwrite=True),
        _with_base_moves("Put down", [approach_subtree("Put down", [keys.PUT_DOWN, keys.DELIVERY], _put_down_target),
                                      PutDown()], max_base_moves),
    ])
