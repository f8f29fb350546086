"""Computed relations: inLevel, inRoom, in-ContGeneric and on-Physical from poses and boxes."""
from __future__ import annotations

import math

import numpy as np
import pytest

from knowledge.maps import load_map
from knowledge.model import Furniture, Level, Pose, Room, Size
from knowledge.relations import (
    assign_rooms,
    boxes_overlap,
    in_container,
    levels_at,
    locate,
    on_physical,
    point_in_box,
    supporting_furniture,
)


def test_point_in_box_follows_the_yaw():
    long_thin = Size(depth=4.0, width=1.0, height=1.0)
    assert point_in_box(1.8, 0.0, Pose(0, 0), long_thin)
    assert not point_in_box(0.0, 1.8, Pose(0, 0), long_thin)
    turned = Pose(0, 0, yaw=math.pi / 2)
    assert point_in_box(0.0, 1.8, turned, long_thin) and not point_in_box(1.8, 0.0, turned, long_thin)


def test_levels_span_their_storey_from_the_floor_up():
    levels = [Level("a", 1, Pose(0, 0, 0.0), Size(10, 10, 3.0)), Level("b", 2, Pose(0, 0, 3.0), Size(10, 10, 3.0))]
    points = [[0, 0, 0.0], [0, 0, 2.8], [0, 0, 3.0], [0, 0, -0.05], [0, 0, 7.0]]  # floors sit a little off
    assert levels_at(np.array(points), levels) == ["a", "a", "b", "a", None]


def test_footprints_tell_floors_laid_side_by_side_apart_and_rooms_come_first():
    """eng2 of 2011 draws its floors beside each other at one elevation: elevation alone puts everything on the
    first; the levels' footprints and, first of all, the rooms say which floor a point is on."""
    beside = [Level("left", 2, Pose(5, 5, 0.0), Size(10, 10, 3.0)), Level("right", 7, Pose(15, 5, 0.0), Size(10, 10, 3.0))]
    points = np.array([[2, 5, 1.0], [12, 5, 1.0], [40, 5, 1.0], [9.5, 5, 1.0]])
    assert levels_at(points, beside) == ["left", "right", "left", "left"]  # off every footprint: elevation alone
    rooms = [Room("wide", ("Kitchen",), None, "right", Pose(9, 5, 1.5), Size(2, 2, 3))]  # reaches across the seam
    assert locate(points, beside, rooms) == [("left", None), ("right", None), ("left", None), ("right", "wide")]


def test_rooms_are_assigned_per_level_and_the_smallest_box_wins():
    rooms = [Room("hall", ("Hallway",), None, "a", Pose(5, 5, 1.5), Size(10, 10, 3)),
             Room("nook", ("Kitchen",), None, "a", Pose(2, 2, 1.5), Size(2, 2, 3)),
             Room("upstairs", ("OfficeRoom",), None, "b", Pose(2, 2, 4.5), Size(2, 2, 3))]
    points = np.array([[2.0, 2.0], [8.0, 8.0], [2.0, 2.0], [20.0, 0.0]])
    assert assign_rooms(points, ["a", "a", "b", "a"], rooms) == ["nook", "hall", "upstairs", None]


def test_on_and_in_furniture():
    table = Furniture("table", ("Table-PieceOfFurniture",), None, "a", Pose(0, 0, 0.37), Size(1.0, 0.6, 0.74))
    shelf = Furniture("shelf", ("ShelfInABuilding",), None, "a", Pose(3, 0, 0.9), Size(0.4, 1.0, 1.8))
    cup = Size(0.09, 0.09, 0.11)
    on_top = Pose(0.3, 0.1, 0.74 + 0.055)
    assert on_physical(on_top, cup, table) and not in_container(on_top, table)
    assert not on_physical(Pose(0.3, 0.1, 1.2), cup, table)  # floating above
    assert not on_physical(Pose(0.8, 0.1, 0.795), cup, table)  # beside it
    inside = Pose(3.0, 0.2, 1.1)
    assert in_container(inside, shelf) and not on_physical(inside, cup, shelf)
    assert supporting_furniture(on_top, cup, [shelf, table]) is table


def test_boxes_overlap_with_rotation():
    unit = Size(1.0, 1.0, 1.0)
    assert boxes_overlap(Pose(0, 0), unit, Pose(0.9, 0), unit)
    assert not boxes_overlap(Pose(0, 0), unit, Pose(1.0, 0), unit)  # touching is not overlapping
    assert boxes_overlap(Pose(0, 0), unit, Pose(1.15, 0, yaw=math.pi / 4), unit)  # the corner reaches in


def test_semantic_map_relations_on_the_default_building():
    kestrel = load_map()
    assert kestrel.room_at(Pose(3.0, 3.0, 6.0)).name == "f3-lab-kitchen"
    assert kestrel.room_at(Pose(3.0, 3.0, 3.5)).name == "f2-kitchen"
    assert kestrel.room_at(Pose(15.0, 8.0, 0.0)).name == "f1-corridor"
    assert kestrel.room_at(Pose(15.0, 10.5, 0.0)) is None  # inside the elevator shaft
    assert kestrel.furniture_under("cup-f2-lab").name == "f2-lab-table"
    assert [o.name for o in kestrel.objects_on("f2-kitchen-table")] == ["cup-f2-kitchen"]
    fridge = kestrel.entity("f2-kitchen-fridge")
    kestrel.record_observation("cup-f2-kitchen", Pose(fridge.pose.x, fridge.pose.y, fridge.pose.z), 1767230000.0)
    assert kestrel.furniture_around("cup-f2-kitchen").name == "f2-kitchen-fridge"
    assert [o.name for o in kestrel.objects_in("f2-kitchen-fridge")] == ["cup-f2-kitchen"]
    assert kestrel.objects_on("f2-kitchen-table") == []
    assert kestrel.furniture_under("cup-f2-kitchen", at_time=1767225600.0).name == "f2-kitchen-table"


@pytest.mark.shared_data
def test_computed_rooms_agree_with_eng2s_own_hasrooms(eng2_map_path):
    eng2 = load_map(eng2_map_path)
    for room in eng2.rooms:
        level = eng2.level(room.level)
        assert eng2.level_at(Pose(room.pose.x, room.pose.y, room.pose.z)).name == level.name, room.name
