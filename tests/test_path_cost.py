"""Path costs: straight line on a level, via the cheapest elevator across levels, grid A* and waiting-time options."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from knowledge.model import Elevator, Furniture, Level, MapContents, Pose, Size
from knowledge.occupancy_grid import OccupancyGrid
from knowledge.path_cost import (
    GridCost,
    LevelDistanceElevator,
    PathCostModel,
    RobotLocation,
    WaitingTimeElevator,
)
from knowledge.robot_profile import PR2
from knowledge.semantic_map import SemanticMap, TypeHierarchy, UnknownTermError
from tests.small_building import small_building

STOREY = Size(40.0, 40.0, 3.0)


def three_levels(shafts: dict[str, dict[int, tuple[float, float]]]) -> SemanticMap:
    """Floors 1, 2 and 5 (3 m storeys); elevator doors per shaft and floor at the given xy."""
    levels = [Level(f"F{f}", f, Pose(0.0, 0.0, 3.0 * (f - 1)), STOREY) for f in (1, 2, 5)]
    doors = [Elevator(f"{shaft}-{floor}", f"F{floor}", shaft, Pose(*xy), Size(2, 2, 3))
             for shaft, per_floor in shafts.items() for floor, xy in per_floor.items()]
    return SemanticMap(MapContents("levels", levels=levels, elevators=doors), TypeHierarchy({}))


def test_same_level_cost_is_the_straight_line() -> None:
    model = PathCostModel(three_levels({}))
    assert model.cost(RobotLocation(1, 0.0, 0.0), "F1", (3.0, 4.0)) == pytest.approx(5.0)


def test_other_level_goes_through_the_elevator() -> None:
    model = PathCostModel(three_levels({"A": {1: (10.0, 0.0), 5: (10.0, 0.0)}}))
    # 10 m to the door + 4 floors x 3 m + 5 m from the door on floor 5
    assert model.cost(RobotLocation(1, 0.0, 0.0), "F5", (10.0, 5.0)) == pytest.approx(10.0 + 12.0 + 5.0)
    assert model.cost(RobotLocation(1, 0.0, 0.0), "F2", (10.0, 5.0)) == math.inf  # shaft A skips floor 2


def test_cheapest_of_several_shafts() -> None:
    shafts = {"west": {1: (1.0, 0.0), 2: (1.0, 0.0)}, "east": {1: (20.0, 0.0), 2: (20.0, 0.0)}}
    model = PathCostModel(three_levels(shafts))
    start = RobotLocation(1, 10.0, 10.0)  # about as far from either shaft
    west, east = math.hypot(9.0, 10.0), math.hypot(10.0, 10.0)
    assert model.cost(start, "F2", (0.0, 0.0)) == pytest.approx(west + 3.0 + 1.0)  # east would be 37.1
    assert model.cost(start, "F2", (22.0, 0.0)) == pytest.approx(east + 3.0 + 2.0)  # west would be 37.5


def test_vectorised_costs_equal_one_by_one() -> None:
    model = PathCostModel(three_levels({"A": {1: (10.0, 0.0), 2: (12.0, 1.0), 5: (10.0, 0.0)}}))
    rng = np.random.default_rng(3)
    goals = rng.uniform(-15, 15, size=(60, 2))
    levels = rng.integers(0, 3, size=60)
    start = RobotLocation(2, 4.0, -2.0)
    batch = model.costs(start, levels, goals)
    singles = [model.cost(start, model.levels[level].name, tuple(goal)) for level, goal in zip(levels, goals)]
    np.testing.assert_allclose(batch, singles)


def test_unknown_floor_or_level_is_named() -> None:
    model = PathCostModel(three_levels({}))
    with pytest.raises(UnknownTermError, match="unknown floor '3'"):
        model.cost(RobotLocation(3, 0.0, 0.0), "F1", (0.0, 0.0))
    with pytest.raises(UnknownTermError, match="unknown level 'F9'"):
        model.cost(RobotLocation(1, 0.0, 0.0), "F9", (0.0, 0.0))


def test_elevator_models() -> None:
    f1, f5 = (Level(f"F{f}", f, Pose(0, 0, 0), STOREY) for f in (1, 5))
    assert LevelDistanceElevator().cost(f1, f5) == pytest.approx(12.0)
    assert LevelDistanceElevator(level_height=4.0).cost(f5, f1) == pytest.approx(16.0)
    waiting = WaitingTimeElevator(mean_wait_s=20.0, seconds_per_floor=2.0, stop_probability=0.5,
                                  seconds_per_stop=6.0, robot_speed=0.5)
    # 20 s wait + 4 floors x 2 s + 3 floors passed x 0.5 stops x 6 s = 37 s, at 0.5 m/s
    assert waiting.seconds(f1, f5) == pytest.approx(37.0)
    assert waiting.cost(f1, f5) == pytest.approx(18.5)
    assert waiting.cost(f1, f1) == 0.0
    model = PathCostModel(three_levels({"A": {1: (0.0, 0.0), 5: (0.0, 0.0)}}), elevator=waiting)
    assert model.cost(RobotLocation(1, 0.0, 0.0), "F5", (0.0, 0.0)) == pytest.approx(18.5)


def test_grid_cost_walks_around_walls() -> None:
    building = small_building()
    grid_cost = GridCost.from_map(building)
    model = PathCostModel(building, planar=grid_cost)
    start = RobotLocation(1, 3.0, 6.0)  # in the kitchen; the office is next door, through the corridor
    straight = PathCostModel(building).cost(start, "Level1", (9.0, 6.0))
    walked = model.cost(start, "Level1", (9.0, 6.0))
    assert straight == pytest.approx(6.0)
    assert walked > straight + 3.0  # out of the kitchen door, along the corridor, in at the office door
    assert walked < 20.0


def test_grid_cost_unreachable_goal_is_infinite() -> None:
    blocked = np.zeros((10, 30), dtype=bool)
    blocked[:, 15] = True  # a wall across the whole level
    blocked[[0, -1], :] = blocked[:, [0, -1]] = True  # and round it
    step = PR2.footprint.heading_step
    grid = OccupancyGrid("F1", (0.0, 0.0), 0.1, blocked, np.stack([~blocked] * round(PR2.footprint.symmetry / step)),
                         ~blocked, step, 0.3)
    model = PathCostModel(three_levels({}), planar=GridCost(lambda level: grid))
    start = RobotLocation(1, 0.5, 0.5)
    assert model.cost(start, "F1", (1.2, 0.5)) == pytest.approx(0.7, abs=0.1)
    assert model.cost(start, "F1", (2.5, 0.5)) == math.inf


def test_grid_cost_from_inside_furniture_starts_at_the_nearest_free_floor_of_the_same_room() -> None:
    """A pose in a cabinet's box against the wall to the office is nearer the office's floor than the kitchen's;
    the cost starts from the kitchen's, and a goal in the middle of the table counts from beside it."""
    building = small_building()
    cabinet = Furniture("Cabinet1", ("Cupboard",), "Kitchen1", "Level1", Pose(5.45, 6.0, 0.5), Size(1.1, 2.0, 1.0))
    building = SemanticMap(replace(building.contents, furniture=[*building.contents.furniture, cabinet]),
                           TypeHierarchy({}))
    grid_cost = GridCost.from_map(building)
    inside = (5.9, 6.0)
    standing = grid_cost.standing_point("Level1", inside)
    assert standing is not None and standing[0] < 4.9  # the kitchen's floor west of the cabinet, not the office's
    model = PathCostModel(building, planar=grid_cost)
    to_office, to_table = model.cost(RobotLocation(1, *inside), "Level1", (9.0, 6.0)), \
        model.cost(RobotLocation(1, *inside), "Level1", (3.0, 7.0))
    assert math.isfinite(to_office) and to_office > 6.0  # out by the kitchen's door, in at the office's
    assert to_table < 4.0
