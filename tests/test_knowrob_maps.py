"""The public KnowRob semantic maps in ../shared/data/knowrob/maps, imported as they are by the one importer:
the TUM kitchen in both namespaces, the CCRL kitchen, the SOMA-era IAI kitchen, room 73B2 generated from a URDF,
and eng2 of 2011 with its floors side by side (the 2012 eng2 is tests/test_knowrob_import.py's)."""
from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np
import pytest

from conftest import shared_file
from knowledge.knowrob_conventions import read_conventions
from knowledge.maps import load_map, load_map_with_store
from knowledge.relations import point_in_box

pytestmark = pytest.mark.shared_data
MAPS = "knowrob/maps/"


TUM, CCRL2, IAI, ENG2_2011 = ("ias_semantic_map.2014-06.iasIRI.owl", "ccrl2_semantic_map.2014-06.iasIRI.owl",
                               "iai_room_v1.2020.owl", "eng2.2011-08-02.owl.in")


@functools.cache
def public(name: str):
    """A public map, loaded once for the module's tests (they only read it)."""
    return load_map(shared_file(MAPS + name))


def _without_names(semantic_map):
    """The map's contents with the level and room made for it unnamed (they are named after the file)."""
    made = set(semantic_map.contents.inferred)
    return [replace(f, room=None if f.room in made else f.room, level=None) for f in semantic_map.furniture]


def test_the_tum_kitchen_reads_the_same_in_both_namespaces():
    tum = public(TUM)
    later = load_map(shared_file(MAPS + "ias_semantic_map.2014-09.knowrobIRI.owl"))
    assert _without_names(later) == _without_names(tum) and len(tum.furniture) == 21


def test_the_tum_kitchen_is_one_kitchen_walled_by_its_walls_with_its_cupboards_doors_and_drawers():
    tum = public(TUM)
    (level,), (room,) = tum.levels, tum.rooms
    assert room.types == ("Kitchen",) and "inferred from oven0, dishwasher0" in tum.contents.inferred[room.name]
    assert level.pose.z == pytest.approx(0.168, abs=1e-3)  # its walls' bottom, not the map's origin
    assert (room.size.depth, room.size.width) == pytest.approx((7.322, 4.885), abs=1e-3)
    assert all(point_in_box(f.pose.x, f.pose.y, room.pose, room.size) for f in tum.furniture)
    doors = {part.name: part for f in tum.furniture for part in f.parts}
    assert len(doors) == 14 and {p.kind for p in doors.values()} == {"door"}
    sliding = [f for f in tum.furniture if f.joint is not None]
    assert sorted(f.name for f in sliding) == [f"drawer{k}" for k in range(8)]
    assert all(f.joint.kind == "prismatic" for f in sliding)
    assert tum.objects == [] and not tum.doors  # handles, knobs, hinges, doors of cupboards: no objects, no doorways


def test_the_tum_kitchens_hinges_are_where_the_map_poses_them():
    """Each derived hinge line passes through the map's own hinge individual (which lies on a corner of its door),
    and every door swings out of its container's front."""
    tum = public(TUM)
    _, store = load_map_with_store(shared_file(MAPS + TUM))
    hinges = {j.name: j.position for j in read_conventions(store.world, store.hierarchy()).joints}
    checked = 0
    for piece in tum.furniture:
        for door in piece.parts:
            axis, origin = np.array(door.joint.axis), np.array(door.joint.origin)
            offset = np.array(hinges[door.joint.name]) - origin
            assert np.linalg.norm(offset - (offset @ axis) * axis) < 0.01, door.name
            swing = np.cross(axis, np.array([door.pose.x, door.pose.y, door.pose.z]) - origin)
            outward = np.array([door.pose.x - piece.pose.x, door.pose.y - piece.pose.y, 0.0])
            assert swing @ outward > 0, door.name
            checked += 1
    assert checked == 14
    oven = tum.entity("oven0").parts[0]
    assert abs(oven.joint.axis[2]) < 1e-6 and oven.joint.origin[2] == pytest.approx(0.442, abs=1e-3)  # flaps down


def test_the_ccrl_kitchens_drawers_slide_on_their_joints_within_the_maps_limits():
    ccrl2 = public(CCRL2)
    drawers = [p for f in ccrl2.furniture for p in f.parts if p.kind == "drawer"]
    doors = {p.name: p for f in ccrl2.furniture for p in f.parts if p.kind == "door"}
    assert len(drawers) == 18 and all((p.joint.lower, p.joint.upper) == (0.0, 0.48) for p in drawers)
    assert sorted(doors) == ["Door22", "Door40", "Door70"]  # the oven's, the dishwasher's, the refrigerator's
    assert all((d.joint.lower, d.joint.upper) == (0.0, 2.2) for d in doors.values())
    for piece in ccrl2.furniture:  # a drawer slides out through its front, where its handle is
        for part in (p for p in piece.parts if p.kind == "drawer"):
            handle = next(f for f in part.fixtures if f.name.startswith("Handle"))
            out = np.array([handle.pose.x - piece.pose.x, handle.pose.y - piece.pose.y, 0.0])
            assert np.array(part.joint.axis) @ out > 0, part.name
    assert "CounterTop205" in {f.name for f in ccrl2.furniture}  # named in knowrob.owl's namespace
    assert ccrl2.objects == [] and ccrl2.rooms[0].types == ("Kitchen",)


def test_the_soma_kitchens_poses_shapes_joints_and_handles():
    iai = public(IAI)
    sink = iai.entity("kitchen_sink_block")
    assert (sink.pose.x, sink.size.width) == pytest.approx((1.51594, 2.06))
    assert sorted(p.name for p in sink.parts) == ["drawer_sinkblock_lower", "drawer_sinkblock_middle",
                                                  "drawer_sinkblock_trash", "drawer_sinkblock_upper"]
    assert all(p.joint.axis == pytest.approx((-1.0, 0.0, 0.0)) and p.joint.upper == 0.48 for p in sink.parts)
    door = iai.entity("drawer_sinkblock_dishwasher").parts[0]
    assert door.kind == "door" and (door.joint.lower, door.joint.upper) == (0.0, 1.57)  # on the joint's class
    assert door.joint.origin[2] == pytest.approx(0.1)  # hinged at the bottom: its handle is at the top
    island = iai.entity("kitchen_island")  # one of its drawers has no handle: it opens as the others do
    assert {p.joint.axis for p in island.parts} == {(1.0, 0.0, 0.0)} and len(island.parts) == 6
    room = iai.rooms[0]
    assert room.types == ("Kitchen",) and "outline from its walls" in iai.contents.inferred[room.name]
    assert any("places away from their container" in w and "drawer_fridge_upper_door" in w
               for w in iai.contents.warnings)  # its pose is the dishwasher door's


def test_room_73b2_from_a_urdf_imports_with_its_links_bounding_one_room():
    with_links = load_map(shared_file(MAPS + "room73b2.2017-09.owl"))
    assert with_links.furniture == [] and with_links.objects == [] and len(with_links.rooms) == 1
    (room,) = with_links.rooms
    assert room.types == ("Kitchen",)  # its fridge (IAIFridge, filed by its head word)
    assert room.pose.x - room.size.depth / 2 < -0.15 < 11.72 < room.pose.x + room.size.depth / 2  # its links
    warnings = with_links.contents.warnings
    assert sum("owl:imports" in w for w in warnings) == 2 and any("mesh only" in w for w in warnings)


def test_eng2_of_2011_lays_its_floors_side_by_side_and_the_map_says_which_floor_things_are_on():
    eng2_2011 = public(ENG2_2011)
    offsets = {"eng2-2f": (0, 0, 0), "eng2-3f": (-180, 0, 3), "eng2-7f": (-60, 0, 15), "eng2-8f": (-120, 0, 18)}
    assert all(eng2_2011.level(name).offset == pytest.approx(offset) for name, offset in offsets.items())
    assert len(eng2_2011.furniture) == 161 and len(eng2_2011.rooms) == 84
    assert {f.level for f in eng2_2011.furniture if f.name.startswith("room73b2")} == {"eng2-7f"}
    assert {f.level for f in eng2_2011.furniture if f.name.startswith("subway")} == {"eng2-2f"}
    assert eng2_2011.entity("eng2-7f-room73B2-table-front").room == "eng2-7f-73b2"
    assert len({e.shaft for e in eng2_2011.elevators}) == 1 and len(eng2_2011.elevators) == 4
    side_by_side = [w for w in eng2_2011.contents.warnings if "side by side" in w]
    assert len(side_by_side) == 1


def test_a_kitchens_export_reads_back_with_the_same_containers_and_joints(tmp_path):
    for name in (TUM, IAI, CCRL2):
        semantic_map, store = load_map_with_store(shared_file(MAPS + name))
        store.save(tmp_path / name)
        again = load_map(tmp_path / name)
        assert sorted(again.furniture, key=lambda f: f.name) == sorted(semantic_map.furniture, key=lambda f: f.name), name
        assert sorted(p.name for p in again.places) == sorted(p.name for p in semantic_map.places), name
        (level,), (before,) = again.levels, semantic_map.levels
        assert level.name == before.name and level.pose.z == pytest.approx(before.pose.z)
