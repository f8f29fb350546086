"""Occupancy grid and A* on the walls the simulation builds."""
from __future__ import annotations

import math

import pytest

from knowledge.building_geometry import level_geometry
from knowledge.occupancy_grid import OccupancyGrid, PlanningError
from tests.small_building import small_building


@pytest.fixture(scope="module")
def grid() -> OccupancyGrid:
    return OccupancyGrid.from_map(small_building(), "Level1")


def test_path_between_rooms_goes_through_both_doors(grid):
    path = grid.plan((3.0, 5.0), (9.0, 5.0))
    assert path is not None and path[0] == (3.0, 5.0) and path[-1] == (9.0, 5.0)
    assert min(y for _, y in path) < 3.0  # it leaves through the corridor
    for a, b in zip(path, path[1:]):
        assert grid.segment_free(a, b) or a == path[0] or b == path[-1]
    length = grid.path_length((3.0, 5.0), (9.0, 5.0))
    assert 6.0 + 2 * 2.0 < length < 14.0  # longer than the straight line through the wall


def test_every_wall_cell_is_blocked_and_doorways_stay_passable(grid):
    for wall in level_geometry(small_building(), "Level1").walls:
        mid = ((wall.start[0] + wall.end[0]) / 2, (wall.start[1] + wall.end[1]) / 2)
        assert grid.occupied[grid.cell(mid)]
    assert grid.is_free((3.0, 3.0)) and grid.is_free((12.0, 1.0))
    assert not grid.is_free((3.0, 7.0))  # the table
    assert not grid.is_free((3.0, 6.4))  # within the robot's radius of the table


def test_unreachable_goal_gives_none_and_outside_raises(grid):
    sealed = small_building()
    sealed.contents.doors[:] = [d for d in sealed.contents.doors if d.name != "Door101"]
    sealed.contents.rooms[:] = [r if r.name != "Kitchen1" else r.__class__(
        r.name, ("Hallway",), r.room_number, r.level, r.pose, r.size) for r in sealed.contents.rooms]
    sealed_grid = OccupancyGrid.from_map(sealed, "Level1")  # a "hallway" gets no generated door
    assert sealed_grid.plan((3.0, 5.0), (9.0, 5.0)) is None and not sealed_grid.reachable((3.0, 5.0), (9.0, 5.0))
    assert sealed_grid.path_length((3.0, 5.0), (9.0, 5.0)) is None
    with pytest.raises(PlanningError, match="outside the grid"):
        grid.plan((3.0, 5.0), (100.0, 5.0))


def test_straight_line_when_nothing_is_in_the_way(grid):
    assert math.isclose(grid.path_length((1.0, 1.5), (10.0, 1.5)), 9.0)


def test_every_place_of_the_default_building_is_reachable_from_its_elevator():
    maps = pytest.importorskip("knowledge.maps")
    building = maps.load_map(None)
    for level in building.levels:
        grid = OccupancyGrid.from_map(building, level.name)
        geometry = level_geometry(building, level.name)
        (elevator,) = building.elevators_on(level.name)
        entrance = next(d for d in geometry.doorways if d.source == f"elevator:{elevator.name}")
        outside = (2 * entrance.x - elevator.pose.x, 2 * entrance.y - elevator.pose.y)  # a car's depth out
        assert grid.is_free(outside)
        places = [p for p in building.places if p.level == level.name]
        assert places and all(grid.reachable(outside, p.pose.xy()) for p in places), level.name
    far = max(places, key=lambda p: math.dist(outside, p.pose.xy()))
    assert grid.path_length(outside, far.pose.xy()) >= math.dist(outside, far.pose.xy())


def test_imported_eng2_floor_has_corridors_between_its_rooms(eng2_map_path):
    maps = pytest.importorskip("knowledge.maps")
    building = maps.load_map(eng2_map_path)
    level = next(l for l in building.levels if l.name.endswith("7f"))
    grid = OccupancyGrid.from_map(building, level.name)
    (elevator,) = building.elevators_on(level.name)
    reachable = [p for p in building.places if p.level == level.name and grid.reachable(elevator.pose.xy(), p.pose.xy())]
    # eng2 models no corridor rooms: the space between rooms is corridor and generated doorways
    # lead into the rooms; places jammed between the furniture of room 73b2 stay out of reach
    assert len(reachable) >= 2
    assert any(d.source.startswith("generated:") for d in level_geometry(building, level.name).doorways)
