"""The PR2's base as one part of the body: where it stands, the floor it is on, the grids it plans on for
its present outline, and driving (translations at a fixed heading, turns on the spot; navigation.py).

The base is the one part that knows the floor: the elevator rider (elevator.py) tells it where a ride
ended (`arrive_on`), the other parts ask it where they stand. It counts the distance it drives.
"""
from __future__ import annotations

import logging

from executive.contract.results import FailureReason
from executive.contract.robot import ActionState, ActionUpdate, PlanarPose, RobotAction
from executive.drake.actions import GeneratorAction, Steps, finished
from executive.drake.navigation import base_state, drive, drive_straight, stop_base, wrap
from executive.drake.simulation import Simulation
from knowledge.model import Level
from knowledge.occupancy_grid import OccupancyGrid
from knowledge.robot_profile import PR2, Footprint
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

OUTLINE_STEP = 0.05  # m: the robot's outline grows in steps of this (outlines that differ less share a grid)
BasePose = tuple[float, float, float, float]  # x, y, z (the floor's height), heading: what the arm plans from


class Base:
    def __init__(self, sim: Simulation, semantic_map: SemanticMap, floor: int):
        self.sim, self.semantic_map, self.floor = sim, semantic_map, floor
        self.travelled = 0.0  # metres driven
        self._grids: dict[tuple[str, Footprint], OccupancyGrid] = {}

    def pose(self) -> PlanarPose:
        state = base_state(self.sim)
        return PlanarPose(self.floor, state.x, state.y, wrap(state.theta))

    def planning_pose(self) -> BasePose:
        """The base's pose as the arm's planners take it: x, y, its joint z (the floor's height) and heading."""
        state = base_state(self.sim)
        return (state.x, state.y, self.sim.joint_position("z"), state.theta)

    def level(self) -> Level:
        return self.semantic_map.level_by_floor(self.floor)

    def arrive_on(self, floor: int) -> None:
        """A ride ended on `floor`."""
        self.floor = floor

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
        self.travelled += metres

    def navigate_to(self, goal: PlanarPose) -> RobotAction:
        if goal.floor != self.floor:
            return finished("navigate", ActionUpdate(ActionState.FAILED, failure=FailureReason.WRONG_FLOOR,
                                                     message=f"goal on floor {goal.floor}, robot on floor {self.floor}"))
        return GeneratorAction("navigate", self.drive(self.grid(self.level().name), (goal.x, goal.y, goal.yaw)),
                               self.stop)

    def drive(self, grid: OccupancyGrid, goal: tuple[float, float, float | None], lo: float = 0.0,
              hi: float = 1.0) -> Steps:
        """Plan on `grid` and drive to `goal` (x, y, heading or None for any)."""
        return drive(self.sim, grid, goal, self.count_distance, lo, hi)

    def drive_straight(self, goal: tuple[float, float, float | None], lo: float = 0.0, hi: float = 1.0) -> Steps:
        """Drive in a straight line to `goal`, with no plan (into and out of an elevator car)."""
        return drive_straight(self.sim, goal, self.count_distance, lo, hi)

    def stop(self) -> None:
        stop_base(self.sim)
