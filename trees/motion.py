"""Navigation leaves and the go-to subtree, with the elevator subtree when the goal is on another floor.

go_to: Sequence[ Selector[ On the goal's floor?, Retry(Ride the elevator) ], Drive to the goal ].
"""
from __future__ import annotations

import py_trees
from py_trees.common import Status

from executive.contract.robot import PlanarPose, RobotAction
from executive.contract.results import FailureReason
from trees import blackboard_keys as keys
from trees.base import ContextLeaf, RobotActionLeaf

ELEVATOR_ATTEMPTS = 2  # a stuck elevator is worth one more call before giving up on the goal


class OnGoalFloor(ContextLeaf):
    """Condition: is the robot on the floor of the pose under `goal_key`?"""

    def __init__(self, name: str = "On the goal's floor?", goal_key: str = keys.GOAL):
        super().__init__(name, reads=[goal_key])
        self.goal_key = goal_key

    def update(self) -> Status:
        goal: PlanarPose = self.bb.get(self.goal_key)
        floor = self.context.robot.pose().floor
        self.feedback_message = f"on floor {floor}, goal on floor {goal.floor}"
        return Status.SUCCESS if floor == goal.floor else Status.FAILURE


class RideElevator(RobotActionLeaf):
    """Drive to the elevator, ride it to the goal's floor and step out."""

    def __init__(self, name: str = "Ride the elevator", goal_key: str = keys.GOAL):
        super().__init__(name, reads=[goal_key])
        self.goal_key = goal_key

    def start(self) -> RobotAction:
        goal: PlanarPose = self.bb.get(self.goal_key)
        self.doing = f"riding the elevator from floor {self.context.robot.pose().floor} to floor {goal.floor}"
        self.context.events.emit("action", leaf=self.name, action="use_elevator", to_floor=goal.floor)
        return self.context.robot.use_elevator(goal.floor, goal)

    def failed(self, update) -> Status:
        return self.fail(FailureReason.ELEVATOR_FAILED, update.message)


class DriveTo(RobotActionLeaf):
    """Drive the base to the goal pose on the current floor."""

    def __init__(self, name: str = "Drive to the goal", goal_key: str = keys.GOAL):
        super().__init__(name, reads=[goal_key])
        self.goal_key = goal_key

    def start(self) -> RobotAction:
        goal: PlanarPose = self.bb.get(self.goal_key)
        self.doing = f"driving to ({goal.x:.2f}, {goal.y:.2f}) on floor {goal.floor}"
        self.context.events.emit("action", leaf=self.name, action="navigate_to",
                                 goal={"floor": goal.floor, "x": goal.x, "y": goal.y, "yaw": goal.yaw})
        return self.context.robot.navigate_to(goal)


def go_to(name: str, goal_key: str = keys.GOAL) -> py_trees.behaviour.Behaviour:
    """The navigation subtree: change floors by elevator where needed, then drive to the goal."""
    # memory: once riding, the ride finishes even though the robot reaches the goal floor before stepping out
    elevator = py_trees.composites.Selector(f"{name} / floor", memory=True, children=[
        OnGoalFloor(f"{name} / on the goal's floor?", goal_key),
        py_trees.decorators.Retry(f"{name} / elevator (up to {ELEVATOR_ATTEMPTS} tries)",
                                  RideElevator(f"{name} / ride the elevator", goal_key), ELEVATOR_ATTEMPTS),
    ])
    return py_trees.composites.Sequence(name, memory=True, children=[
        elevator, DriveTo(f"{name} / drive", goal_key)])
