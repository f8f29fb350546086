"""Grasping the found object (with move-the-base-and-retry) and putting it down at the delivery pose.

grasp_subtree:    Retry[ Sequence[ Approach (only after an UNREACHABLE plan), Plan grasp, Grasp ] ]
put_down_subtree: Retry[ Sequence[ Approach (only after an UNREACHABLE put-down), Put down ] ]
"""
from __future__ import annotations

import math
from typing import Any, Callable

import py_trees
from py_trees.common import Status

from executive.robot import ActionUpdate, FailureReason, GraspPlan, PlanarPose, RobotAction
from knowledge.model import Pose
from knowledge.robot_profile import PR2
from knowledge.semantic_map import SemanticMap
from trees import blackboard_keys as keys
from trees.base import RobotActionLeaf

DEFAULT_STANDOFF = PR2.grasp_standoff  # metres from the base centre to the object after an approach
MIN_USEFUL_MOVE = 0.05  # metres: closer than this to the standoff, moving the base will not change the answer
MIN_SIDEWAYS_MOVE = 0.25  # metres: an object ahead this far to the side of the base is first brought straight ahead
MIN_AHEAD = 0.3  # metres: ... and at least this far ahead, i.e. on the furniture the base faces from its place
MIN_PLACE_GAIN = 0.2  # metres: another place must be at least this much nearer the target to be worth going to


def nearer_place(semantic_map: SemanticMap, base: PlanarPose, target: tuple[float, float, float],
                 room: str | None) -> PlanarPose | None:
    """The map's place in `room` nearest the target, if clearly nearer than the base is.

    Places are kept free to stand on (the building checks the floor in front of each), whereas a pose
    merely closer to an object on a deep table may lie inside the table's footprint.
    """
    places = [p for p in semantic_map.places if room is not None and p.room == room]
    if not places:
        return None
    nearest = min(places, key=lambda p: math.hypot(p.pose.x - target[0], p.pose.y - target[1]))
    here = math.hypot(base.x - target[0], base.y - target[1])
    if math.hypot(nearest.pose.x - target[0], nearest.pose.y - target[1]) > here - MIN_PLACE_GAIN:
        return None
    return PlanarPose(base.floor, nearest.pose.x, nearest.pose.y, nearest.pose.yaw)


def approach_pose(base: PlanarPose, target: tuple[float, float, float], standoff: float) -> PlanarPose | None:
    """Where to move the base so that the arm can reach `target`; None when it is already close enough.

    An object ahead of the base but well off to the side (far along a counter the robot faces from its
    place) is first brought straight ahead by sliding sideways, keeping the heading and so the distance
    to the furniture in front; cutting the corner would drive the base into it. Otherwise: the pose on
    the line from the object to the base, `standoff` from the object, facing it.
    """
    dx, dy = target[0] - base.x, target[1] - base.y
    ahead = dx * math.cos(base.yaw) + dy * math.sin(base.yaw)
    lateral = -dx * math.sin(base.yaw) + dy * math.cos(base.yaw)  # to the base's left
    if ahead >= MIN_AHEAD and abs(lateral) >= MIN_SIDEWAYS_MOVE:
        return PlanarPose(base.floor, base.x - lateral * math.sin(base.yaw), base.y + lateral * math.cos(base.yaw),
                          base.yaw)
    distance = math.hypot(dx, dy)
    if distance - standoff < MIN_USEFUL_MOVE:
        return None
    scale = (distance - standoff) / distance
    return PlanarPose(base.floor, base.x + dx * scale, base.y + dy * scale, math.atan2(dy, dx))


class ApproachIfUnreachable(RobotActionLeaf):
    """After an UNREACHABLE arm plan, move the base toward the arm's target: to the room's place nearest
    it when that is clearly nearer, else by the computed offset (`approach_pose`).

    `target_key` names what the arm reaches for; `position_of` gives its position (the grasp target's
    detection, or the delivery's put-down point).
    """

    doing = "moving the base toward the arm's target"

    def __init__(self, name: str, target_key: str, position_of: Callable[[Any], tuple[float, float, float]],
                 standoff: float = DEFAULT_STANDOFF):
        super().__init__(name, reads=[target_key, keys.ARM_FAILURE], writes=[keys.ARM_FAILURE])
        self.target_key, self.position_of, self.standoff = target_key, position_of, standoff

    def start(self) -> RobotAction | Status:
        if self.read(keys.ARM_FAILURE) is not FailureReason.UNREACHABLE:
            self.feedback_message = "no approach needed"
            return Status.SUCCESS
        target = self.position_of(self.bb.get(self.target_key))
        base = self.context.robot.pose()
        room = self.context.kb.map.room_at(Pose(*target))
        goal = nearer_place(self.context.kb.map, base, target, room.name if room else None) \
            or approach_pose(base, target, self.standoff)
        if goal is None:
            return self.fail(FailureReason.UNREACHABLE.value,
                             f"out of reach with the base already {self.standoff:.2f} m from "
                             f"({target[0]:.2f}, {target[1]:.2f})")
        self.context.events.emit("decision", leaf=self.name, decision="approach", target=list(target),
                                 move=round(math.hypot(goal.x - base.x, goal.y - base.y), 4),
                                 goal={"floor": goal.floor, "x": goal.x, "y": goal.y, "yaw": goal.yaw})
        return self.context.robot.navigate_to(goal)

    def succeeded(self, result: object) -> Status:
        self.bb.set(keys.ARM_FAILURE, None)
        return Status.SUCCESS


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
        self.feedback_message = f"grasp with the {result.arm} arm ({len(result.joint_trajectory)} waypoints)"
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


class PutDown(RobotActionLeaf):
    """Put the held object down at the delivery position."""

    def __init__(self, name: str = "Put down"):
        super().__init__(name, reads=[keys.DELIVERY, keys.TARGET], writes=[keys.ARM_FAILURE])

    def start(self) -> RobotAction:
        delivery: keys.Delivery = self.bb.get(keys.DELIVERY)
        self.doing = "putting {} down at ({:.2f}, {:.2f}, {:.2f})".format(self.bb.get(keys.TARGET).name,
                                                                          *delivery.put_down)
        return self.context.robot.place(delivery.put_down)

    def succeeded(self, result: object) -> Status:
        delivery: keys.Delivery = self.bb.get(keys.DELIVERY)
        self.context.events.emit("decision", leaf=self.name, decision="delivered",
                                 instance=self.bb.get(keys.TARGET).name, position=list(delivery.put_down))
        return Status.SUCCESS

    def failed(self, update: ActionUpdate) -> Status:
        self.bb.set(keys.ARM_FAILURE, update.failure)
        return super().failed(update)


def _with_base_moves(name: str, approach: ApproachIfUnreachable, *leaves: py_trees.behaviour.Behaviour,
                     max_base_moves: int) -> py_trees.behaviour.Behaviour:
    attempt = py_trees.composites.Sequence(f"{name} attempt", memory=True, children=[approach, *leaves])
    return py_trees.decorators.Retry(f"{name} (move the base and retry, up to {max_base_moves + 1} tries)",
                                     attempt, max_base_moves + 1)


def grasp_subtree(max_base_moves: int = 2, standoff: float = DEFAULT_STANDOFF) -> py_trees.behaviour.Behaviour:
    """Plan and grasp; when the plan is UNREACHABLE, move the base closer and retry (bounded)."""
    approach = ApproachIfUnreachable("Approach the object if unreachable", keys.TARGET,
                                     lambda target: target.detection.position, standoff)
    return _with_base_moves("Grasp", approach, PlanGrasp(), Grasp(), max_base_moves=max_base_moves)


def put_down_subtree(max_base_moves: int = 2, standoff: float = DEFAULT_STANDOFF) -> py_trees.behaviour.Behaviour:
    """Put the object down; when that is UNREACHABLE from the delivery pose, move the base closer and retry."""
    approach = ApproachIfUnreachable("Approach the put-down point if unreachable", keys.DELIVERY,
                                     lambda delivery: delivery.put_down, standoff)
    return _with_base_moves("Put down", approach, PutDown(), max_base_moves=max_base_moves)
