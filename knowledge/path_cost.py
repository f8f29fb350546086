"""Path costs from the robot to search locations (Kunze et al. 2012, Section IV-C).

Same level: the planar cost between the two poses (the paper's straight line by default, or the A*
path length on the level's occupancy grid). Different levels: planar cost to an elevator door on the
start level + the elevator's cost + planar cost from the same shaft's door on the goal level, taking the
cheapest shaft; levels no shaft connects are unreachable (infinite cost). Both parts are pluggable
(`PlanarCost`, `ElevatorCost`). Costs are in metres; the waiting-time elevator converts seconds to the
metres the robot would have driven meanwhile, so both parts stay commensurable.

`PathCostModel.costs` answers many goals from one start in a few numpy operations per level, which is
what makes ranking thousands of places per query cheap.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Callable, Protocol, Sequence

import numpy as np

from knowledge.building_geometry import Rect, room_rect
from knowledge.model import Level, Pose
from knowledge.relations import in_room
from knowledge.semantic_map import SemanticMap, UnknownTermError

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class RobotLocation:
    """Where the robot is: a floor number (LevelOfAConstruction.floorNumber) and a planar position."""

    floor: int
    x: float
    y: float

    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)

    @classmethod
    def on_level(cls, semantic_map: SemanticMap, level_name: str, x: float, y: float) -> "RobotLocation":
        """The location for a level given by name (how the robot interface reports it)."""
        return cls(semantic_map.level(level_name).floor_number, x, y)


class PlanarCost(Protocol):
    """Cost of moving within one level from a start to each of many goals."""

    def distances(self, level: str, start_xy: tuple[float, float], goals_xy: np.ndarray) -> np.ndarray:
        """Costs (M,) from `start_xy` to `goals_xy` (M, 2) on `level`; inf where unreachable."""
        ...


class ElevatorCost(Protocol):
    def cost(self, start: Level, goal: Level) -> float:
        """Cost of riding from `start` to `goal` (metres)."""
        ...


class EuclideanCost:
    """The paper's heuristic: the straight-line distance."""

    def distances(self, level: str, start_xy: tuple[float, float], goals_xy: np.ndarray) -> np.ndarray:
        goals = np.asarray(goals_xy, dtype=float).reshape(-1, 2)
        return np.hypot(goals[:, 0] - start_xy[0], goals[:, 1] - start_xy[1])


class PathLengthGrid(Protocol):
    """What GridCost needs of an occupancy grid (knowledge.occupancy_grid.OccupancyGrid)."""

    def path_length(self, start_xy: tuple[float, float], goal_xy: tuple[float, float]) -> float | None: ...

    def is_free(self, xy: tuple[float, float]) -> bool: ...

    def nearest_free(self, xy: tuple[float, float], region: Rect) -> tuple[float, float] | None: ...


class GridCost:
    """A* path length on each level's occupancy grid; goals without a path cost inf.

    A start or goal where the base cannot stand (inside a piece of furniture's box) is moved to the nearest
    free floor of its own room first (`OccupancyGrid.nearest_free`), so that a room is reachable whenever
    its door is, wherever its centre or the robot's pose falls; one in no room is left to the planner's
    own snapping. Grids are built on first use per level (`grid_for(level_name)`), since a building's floors
    are rarely all visited. One A* per goal: meant for the few candidates of a search, not for ranking a
    whole generated building.
    """

    def __init__(self, grid_for: Callable[[str], PathLengthGrid],
                 room_at: Callable[[str, tuple[float, float]], Rect | None] = lambda level, xy: None):
        self._grid_for = grid_for
        self._room_at = room_at
        self._grids: dict[str, PathLengthGrid] = {}

    @classmethod
    def from_map(cls, semantic_map: SemanticMap) -> "GridCost":
        from knowledge.occupancy_grid import OccupancyGrid  # the simulator engineer's module

        def room_at(level: str, xy: tuple[float, float]) -> Rect | None:
            name = in_room(Pose(*xy), level, semantic_map.rooms)
            return room_rect(semantic_map.entity(name)) if name is not None else None

        return cls(lambda level: OccupancyGrid.from_map(semantic_map, level), room_at)

    def grid(self, level: str) -> PathLengthGrid:
        if level not in self._grids:
            log.debug("building occupancy grid for level %s", level)
            self._grids[level] = self._grid_for(level)
        return self._grids[level]

    def standing_point(self, level: str, xy: tuple[float, float]) -> tuple[float, float] | None:
        """Where the base stands for a pose on `level`: the pose itself where it is free, else the nearest
        free floor of its room (None if the room has none); a pose in no room is left as it is."""
        grid = self.grid(level)
        if grid.is_free(xy):
            return xy
        region = self._room_at(level, xy)
        return xy if region is None else grid.nearest_free(xy, region)

    def distances(self, level: str, start_xy: tuple[float, float], goals_xy: np.ndarray) -> np.ndarray:
        grid = self.grid(level)
        goals = np.asarray(goals_xy, dtype=float).reshape(-1, 2)
        start = self.standing_point(level, (float(start_xy[0]), float(start_xy[1])))
        lengths = []
        for gx, gy in goals:
            goal = self.standing_point(level, (float(gx), float(gy)))
            lengths.append(None if start is None or goal is None else grid.path_length(start, goal))
        return np.array([math.inf if length is None else length for length in lengths], dtype=float)


@dataclass(frozen=True)
class LevelDistanceElevator:
    """The paper's elevator cost: levels travelled x storey height (the start level's, unless given)."""

    level_height: float | None = None

    def cost(self, start: Level, goal: Level) -> float:
        height = start.size.height if self.level_height is None else self.level_height
        return abs(start.floor_number - goal.floor_number) * height


@dataclass(frozen=True)
class WaitingTimeElevator:
    """Expected ride time (wait for the car, travel, intermediate stops) as metres at the robot's speed.

    Stops: each floor passed between start and goal stops the car with `stop_probability`, costing
    `seconds_per_stop`. Defaults are an office building's: half a minute's wait, 2 s per floor.
    """

    mean_wait_s: float = 30.0
    seconds_per_floor: float = 2.0
    stop_probability: float = 0.2
    seconds_per_stop: float = 8.0
    robot_speed: float = 0.5  # m/s: the metres one second of riding is worth

    def seconds(self, start: Level, goal: Level) -> float:
        floors = abs(start.floor_number - goal.floor_number)
        if floors == 0:
            return 0.0
        stops = (floors - 1) * self.stop_probability
        return self.mean_wait_s + floors * self.seconds_per_floor + stops * self.seconds_per_stop

    def cost(self, start: Level, goal: Level) -> float:
        return self.seconds(start, goal) * self.robot_speed


class PathCostModel:
    """Path costs over one map: indexed levels and elevator shafts, pluggable planar/elevator parts."""

    def __init__(self, semantic_map: SemanticMap, planar: PlanarCost | None = None,
                 elevator: ElevatorCost | None = None):
        self.map = semantic_map
        self.planar: PlanarCost = planar if planar is not None else EuclideanCost()
        self.elevator: ElevatorCost = elevator if elevator is not None else LevelDistanceElevator()
        self.levels: list[Level] = list(semantic_map.levels)
        self._level_index = {level.name: i for i, level in enumerate(self.levels)}
        self._floor_index = {level.floor_number: i for i, level in enumerate(self.levels)}
        # shaft -> {level index: door xy}
        self._shafts: dict[str, dict[int, tuple[float, float]]] = {}
        for door in semantic_map.elevators:
            if door.level in self._level_index:
                self._shafts.setdefault(door.shaft, {})[self._level_index[door.level]] = door.pose.xy()

    def level_index(self, level_name: str) -> int:
        try:
            return self._level_index[level_name]
        except KeyError:
            raise UnknownTermError("level", level_name, self._level_index) from None

    def level_indices(self, level_names: Sequence[str]) -> np.ndarray:
        return np.array([self.level_index(name) for name in level_names], dtype=int)

    def start_index(self, robot: RobotLocation) -> int:
        try:
            return self._floor_index[robot.floor]
        except KeyError:
            raise UnknownTermError("floor", str(robot.floor), (str(f) for f in self._floor_index)) from None

    def costs(self, robot: RobotLocation, level_index: np.ndarray, goals_xy: np.ndarray) -> np.ndarray:
        """Path costs (N,) from the robot to goals on levels `level_index` (N,) at `goals_xy` (N, 2)."""
        goals_xy = np.asarray(goals_xy, dtype=float).reshape(-1, 2)
        level_index = np.asarray(level_index, dtype=int)
        start = self.start_index(robot)
        result = np.full(len(goals_xy), math.inf)
        for goal in np.unique(level_index).tolist():
            mask = level_index == goal
            result[mask] = self._costs_to_level(robot.xy(), start, goal, goals_xy[mask])
        return result

    def cost(self, robot: RobotLocation, level_name: str, xy: tuple[float, float]) -> float:
        """Path cost to one goal."""
        return float(self.costs(robot, np.array([self.level_index(level_name)]), np.array([xy]))[0])

    def _costs_to_level(self, start_xy: tuple[float, float], start: int, goal: int, goals: np.ndarray) -> np.ndarray:
        start_name, goal_name = self.levels[start].name, self.levels[goal].name
        if start == goal:
            return self.planar.distances(start_name, start_xy, goals)
        ride = self.elevator.cost(self.levels[start], self.levels[goal])
        best = np.full(len(goals), math.inf)
        for doors in self._shafts.values():
            if start in doors and goal in doors:
                to_door = float(self.planar.distances(start_name, start_xy, np.array([doors[start]]))[0])
                from_door = self.planar.distances(goal_name, doors[goal], goals)
                np.minimum(best, to_door + ride + from_door, out=best)
        return best

