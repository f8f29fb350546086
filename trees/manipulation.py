"""Grasping the found object (with move-the-base-and-retry) and putting it down at the delivery pose.

grasp_subtree: Retry[ Sequence[ Approach (only after an UNREACHABLE plan), Plan grasp, Grasp ] ].
"""
from __future__ import annotations

import math

import py_trees
from py_trees.common import Status

from executive.robot import ActionUpdate, FailureReason, GraspPlan, PlanarPose, RobotAction
from trees import blackboard_keys as keys
from trees.base import RobotActionLeaf

DEFAULT_STANDOFF = 0.55  # metres from the base centre to the object after an approach: inside the PR2's reach
MIN_USEFUL_MOVE = 0.05  # metres: closer than this to the standoff, moving the base will not change the answer


def approach_pose(base: PlanarPose, target: tuple[float, float, float], standoff: float) -> PlanarPose | None:
    """The base pose on the line from the object to the base, `standoff` from the object, facing it;
    None when the base is already that close."""
    dx, dy = target[0] - base.x, target[1] - base.y
    distance = math.hypot(dx, dy)
    if distance - standoff < MIN_USEFUL_MOVE:
        return None
    scale = (distance - standoff) / distance
    return PlanarPose(base.floor, base.x + dx * scale, base.y + dy * scale, math.atan2(dy, dx))


class ApproachObject(RobotActionLeaf):
    """After an UNREACHABLE grasp plan, move the base toward the object by the computed offset."""

    doing = "moving the base toward the object"

    def __init__(self, name: str = "Approach if unreachable", standoff: float = DEFAULT_STANDOFF):
        super().__init__(name, reads=[keys.TARGET, keys.GRASP_FAILURE], writes=[keys.GRASP_FAILURE])
        self.standoff = standoff

    def start(self) -> RobotAction | Status:
        if self.read(keys.GRASP_FAILURE) is not FailureReason.UNREACHABLE:
            self.feedback_message = "no approach needed"
            return Status.SUCCESS
        target: keys.SeenObject = self.bb.get(keys.TARGET)
        base = self.context.robot.pose()
        goal = approach_pose(base, target.detection.position, self.standoff)
        if goal is None:
            return self.fail(FailureReason.UNREACHABLE.value,
                             f"{target.name} is out of reach with the base already {self.standoff:.2f} m away")
        self.context.events.emit("decision", leaf=self.name, decision="approach", instance=target.name,
                                 move=round(math.hypot(goal.x - base.x, goal.y - base.y), 4),
                                 goal={"floor": goal.floor, "x": goal.x, "y": goal.y, "yaw": goal.yaw})
        return self.context.robot.navigate_to(goal)

    def succeeded(self, result: object) -> Status:
        self.bb.set(keys.GRASP_FAILURE, None)
        return Status.SUCCESS


class PlanGrasp(RobotActionLeaf):
    """Inverse kinematics for pre-grasp and grasp of the target; remembers UNREACHABLE for the approach."""

    def __init__(self, name: str = "Plan grasp"):
        super().__init__(name, reads=[keys.TARGET], writes=[keys.GRASP_PLAN, keys.GRASP_FAILURE])

    def start(self) -> RobotAction:
        target: keys.SeenObject = self.bb.get(keys.TARGET)
        self.doing = f"planning a grasp of {target.name}"
        return self.context.robot.plan_grasp(target.detection)

    def succeeded(self, result: GraspPlan) -> Status:
        self.bb.set(keys.GRASP_PLAN, result)
        self.bb.set(keys.GRASP_FAILURE, None)
        self.feedback_message = f"grasp with the {result.arm} arm ({len(result.joint_trajectory)} waypoints)"
        return Status.SUCCESS

    def failed(self, update: ActionUpdate) -> Status:
        self.bb.set(keys.GRASP_FAILURE, update.failure)
        return super().failed(update)


class Grasp(RobotActionLeaf):
    """Run the grasp plan and close the gripper on the target."""

    def __init__(self, name: str = "Grasp"):
        super().__init__(name, reads=[keys.TARGET, keys.GRASP_PLAN], writes=[keys.GRASP_FAILURE])

    def start(self) -> RobotAction:
        target: keys.SeenObject = self.bb.get(keys.TARGET)
        self.doing = f"grasping {target.name}"
        return self.context.robot.grasp(self.bb.get(keys.GRASP_PLAN), target.name)

    def succeeded(self, result: object) -> Status:
        self.context.events.emit("decision", leaf=self.name, decision="grasped",
                                 instance=self.bb.get(keys.TARGET).name)
        return Status.SUCCESS

    def failed(self, update: ActionUpdate) -> Status:
        self.bb.set(keys.GRASP_FAILURE, update.failure)
        return super().failed(update)


class PutDown(RobotActionLeaf):
    """Put the held object down at the delivery position."""

    def __init__(self, name: str = "Put down"):
        super().__init__(name, reads=[keys.DELIVERY, keys.TARGET])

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


def grasp_subtree(max_base_moves: int = 2, standoff: float = DEFAULT_STANDOFF) -> py_trees.behaviour.Behaviour:
    """Plan and grasp; when the plan is UNREACHABLE, move the base closer and retry (bounded)."""
    attempt = py_trees.composites.Sequence("Grasp attempt", memory=True, children=[
        ApproachObject(standoff=standoff), PlanGrasp(), Grasp()])
    return py_trees.decorators.Retry(f"Grasp (move the base and retry, up to {max_base_moves + 1} tries)",
                                     attempt, max_base_moves + 1)
