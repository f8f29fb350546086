"""Places generated in front of support furniture (knowledge/places.py): the rule every imported map and
every building YAML room without places shares."""
from __future__ import annotations

import math
from dataclasses import replace

import pytest

from knowledge.model import (Fixture, Furniture, Joint, Level, MapContents, ObjectInstance, Part, PerceptionEvent,
                             Place, Pose, Room, Size)
from knowledge.owl_store import project_hierarchy
from knowledge.places import generated_places, with_protrusions
from knowledge.relations import box_within, boxes_overlap
from knowledge.robot_profile import PR2

LEVEL = Level("L1", 1, Pose(5.0, 5.0, 0.0), Size(10.0, 10.0, 3.0))


def room(name: str, x: float) -> Room:
    return Room(name, ("Kitchen",), name, "L1", Pose(x, 2.0, 0.0), Size(4.0, 4.0, 3.0))


def piece(name: str, types: tuple[str, ...], room_name: str, x: float, y: float, size: Size) -> Furniture:
    return Furniture(name, types, room_name, "L1", Pose(x, y, size.height / 2), size)


def test_a_room_without_places_gets_one_in_front_of_each_support_piece_on_its_free_side():
    kitchen = room("kitchen", 2.0)  # x 0..4, y 0..4
    table = piece("table", ("KitchenTable",), "kitchen", 2.0, 0.4, Size(1.2, 0.8, 0.75))  # long south side at the wall
    cabinet = piece("cabinet", ("Cabinet-PieceOfFurniture",), "kitchen", 0.3, 3.0, Size(0.6, 0.8, 0.9))
    chair = piece("chair", ("Chair-PieceOfFurniture",), "kitchen", 3.0, 3.0, Size(0.5, 0.5, 0.9))
    contents = MapContents("m", levels=[LEVEL], rooms=[kitchen], furniture=[table, cabinet, chair])
    places = {p.in_front_of: p for p in generated_places(contents, project_hierarchy())}
    assert set(places) == {"table", "cabinet"}  # a chair is no support, though a Person-SupportingFurniture
    assert places["table"].name == "table-north" and places["cabinet"].name == "cabinet-east"
    for name, place in places.items():
        target = next(f for f in contents.furniture if f.name == name)
        assert place.room == "kitchen" and place.level == "L1"
        to_target = math.atan2(target.pose.y - place.pose.y, target.pose.x - place.pose.x)
        assert abs(math.remainder(to_target - place.pose.yaw, math.tau)) < 1e-9  # facing it
        base = Size(PR2.stand_clearance, PR2.stand_clearance, 1.0)  # the base's outline and its margin
        assert box_within(place.pose, base, kitchen.pose, kitchen.size)
        assert not any(boxes_overlap(place.pose, base, f.pose, f.size) for f in contents.furniture)


def test_a_room_with_places_keeps_them_but_a_piece_holding_a_known_object_gets_one():
    kitchen, office = room("kitchen", 2.0), room("office", 7.0)
    table = piece("table", ("Table-PieceOfFurniture",), "kitchen", 2.0, 2.0, Size(0.8, 1.2, 0.75))
    shelf = piece("shelf", ("ShelfInABuilding",), "kitchen", 0.3, 3.0, Size(0.6, 0.8, 0.9))
    desk = piece("desk", ("Desk",), "office", 7.0, 2.0, Size(0.8, 1.2, 0.75))
    own = Place("at-the-table", "kitchen", "L1", Pose(2.0, 0.95, 0.0, math.pi / 2), "table")
    cup = ObjectInstance("cup", ("Cup",), Size(0.08, 0.08, 0.1))
    seen = PerceptionEvent("seen-cup", "cup", Pose(0.3, 3.0, 0.95), 1.0)
    contents = MapContents("m", levels=[LEVEL], rooms=[kitchen, office], furniture=[table, shelf, desk],
                           places=[own], objects=[cup], events=[seen])
    generated = generated_places(contents, project_hierarchy())
    assert sorted(p.in_front_of for p in generated) == ["desk", "shelf"]  # not the table: the map's place faces it
    assert contents.places == [own]


def _cabinet_with_a_low_handle(name: str, types: tuple[str, ...] = ("Cabinet-PieceOfFurniture",),
                               stands_out: float = 0.15) -> Furniture:
    """A 0.6 m deep cabinet against the west wall of the kitchen (x 0..0.6), its drawer's handle `stands_out` in
    front of its east face and 0.3 m above the floor, below the base's top (as the IAI sink block's)."""
    handle = Fixture(f"{name}-handle", ("Handle",), Pose(0.6 + stands_out - 0.01, 2.0, 0.3), Size(0.02, 0.5, 0.01))
    drawer = Part(f"{name}-drawer", ("Drawer",), Pose(0.35, 2.0, 0.3), Size(0.5, 0.8, 0.2),
                  Joint(f"{name}-slide", "prismatic", (1.0, 0.0, 0.0), (0.35, 2.0, 0.3)), (handle,))
    return Furniture(name, types, "kitchen", "L1", Pose(0.3, 2.0, 0.45), Size(0.6, 1.2, 0.9), (drawer,))


def test_a_place_stands_off_as_far_as_a_pieces_closed_drawers_and_handles_stand_out_in_the_bases_way():
    """The IAI sink block's handles stand 15 cm out of its box, below the base's top: its place stood on them."""
    cabinet = _cabinet_with_a_low_handle("cabinet")
    contents = MapContents("m", levels=[LEVEL], rooms=[room("kitchen", 2.0)], furniture=[cabinet])
    (place,) = generated_places(contents, project_hierarchy())
    assert place.name == "cabinet-east"
    assert place.pose.x == pytest.approx(0.6 + 0.15 + PR2.place_standoff)  # off the handle's face, not the box's
    assert (place.pose.x, place.pose.y) == pytest.approx((0.6 + 0.15 + PR2.place_standoff, 2.0))


def test_a_top_is_stood_at_off_the_drawers_and_handles_of_what_stands_under_it():
    """The CCRL counter tops lie on stacks of drawers whose fronts and handles stand out of the counter."""
    stack = replace(_cabinet_with_a_low_handle("stack", ("Drawer",)), size=Size(0.6, 1.2, 0.8),
                    pose=Pose(0.3, 2.0, 0.4))
    counter = piece("counter", ("CounterTop",), "kitchen", 0.3, 2.0, Size(0.6, 1.2, 0.02))
    counter = replace(counter, pose=Pose(0.3, 2.0, 0.81))
    contents = MapContents("m", levels=[LEVEL], rooms=[room("kitchen", 2.0)], furniture=[stack, counter])
    places = {p.in_front_of: p for p in generated_places(contents, project_hierarchy())}
    assert places["counter"].pose.x == pytest.approx(0.6 + 0.15 + PR2.place_standoff)


def test_protrusions_are_pieces_of_their_own_only_where_they_stand_out_of_the_box():
    cabinet = _cabinet_with_a_low_handle("cabinet")
    inside = replace(cabinet, parts=(replace(cabinet.parts[0], fixtures=()),))  # the drawer alone lies in the box
    assert [p.name for p in with_protrusions([cabinet])] == ["cabinet", "cabinet-handle"]
    assert [p.name for p in with_protrusions([inside])] == ["cabinet"]
