"""Walls, doorways and slabs derived from a map's room boxes."""
from __future__ import annotations

import math

import pytest

from knowledge.building_geometry import WallSegment, level_geometry
from tests.small_building import small_building


def _covers(walls: list[WallSegment], x: float, y: float) -> bool:
    return any(w.footprint().contains(x, y) for w in walls)


def test_shared_walls_merge_and_doors_cut_gaps():
    geometry = level_geometry(small_building(), "Level1")
    walls = list(geometry.walls)
    # the corridor's north wall is shared by both rooms: one line at y = 3 with two door gaps
    north = sorted((w for w in walls if w.start[1] == w.end[1] == 3.0), key=lambda w: w.start[0])
    assert [v for w in north for v in (w.start[0], w.end[0])] == pytest.approx([0.0, 2.25, 3.75, 8.25, 9.75, 12.0])
    assert not _covers(walls, 3.0, 3.0) and not _covers(walls, 9.0, 3.0)
    assert not _covers(walls, 3.0 - 0.699, 3.0) and _covers(walls, 3.0 - 0.701, 3.0)  # the opening is the door's 1.4 m
    assert _covers(walls, 6.0, 3.0) and _covers(walls, 6.0, 6.0)  # wall between the two rooms
    assert all(math.isclose(w.base_z, 0.0) and w.height > 2.5 for w in walls)


def test_elevator_shaft_opens_towards_its_panel_and_leaves_a_hole_in_the_slab():
    geometry = level_geometry(small_building(), "Level2")
    entrance = [d for d in geometry.doorways if d.source.startswith("elevator:")]
    assert [(d.x, d.y) for d in entrance] == [(12.0, 1.0)]  # the west side, where the panel is
    assert not _covers(list(geometry.walls), 12.0, 1.0)
    assert _covers(list(geometry.walls), 14.0, 1.0)  # the far side stays closed
    assert all(not s.contains(13.0, 1.0) for s in geometry.slabs)
    assert any(s.contains(5.0, 5.0) for s in geometry.slabs)
    assert math.isclose(geometry.floor_z, 3.0)


def test_room_without_a_door_gets_one_facing_the_hallway():
    building = small_building()
    building.contents.doors[:] = [d for d in building.contents.doors if d.name != "Door102"]
    geometry = level_geometry(building, "Level1")
    generated = [d for d in geometry.doorways if d.source == "generated:Office1"]
    assert len(generated) == 1
    assert math.isclose(generated[0].y, 3.0)  # the edge facing the corridor
    assert not _covers(list(geometry.walls), generated[0].x, 3.0)


def test_a_generated_doorway_moves_along_the_wall_to_where_no_furniture_stands_in_it():
    """A desk against the middle of the wall that faces the corridor: the opening is cut beside it, where
    DOOR_CLEARANCE of floor on either side is free, not behind the desk; a shelf above the base is no bar."""
    from knowledge.building_geometry import DOOR_CLEARANCE
    from knowledge.model import Furniture, Pose, Size

    building = small_building()
    building.contents.doors[:] = [d for d in building.contents.doors if d.name != "Door102"]
    desk = Furniture("Desk1", ("Desk",), "Office1", "Level1", Pose(9.0, 3.4, 0.375), Size(1.6, 0.8, 0.75))
    shelf = Furniture("Shelf1", ("ShelfInABuilding",), "Office1", "Level1", Pose(10.4, 3.2, 1.8), Size(1.0, 0.3, 0.4))
    building.contents.furniture.extend([desk, shelf])
    generated = next(d for d in level_geometry(building, "Level1").doorways if d.source == "generated:Office1")
    assert math.isclose(generated.y, 3.0)
    # beside the desk, as near the middle as that, under the shelf (the other side would be as near)
    assert generated.x == pytest.approx(9.0 + desk.size.depth / 2 + generated.width / 2)
    assert DOOR_CLEARANCE > desk.pose.y + desk.size.width / 2 - 3.0  # the desk stood within the clearance
