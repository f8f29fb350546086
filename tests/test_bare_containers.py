"""A bare closed container gets one door (knowledge.articulation.bare_container_doors): on eng2's refrigerators and
cupboards, which the map gives as boxes, and on small maps written here that isolate each part of the rule (the face
with free floor, the edge whose sweep is clear, the handle's height, a box too small to hold anything)."""
from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np
import pytest

from conftest import shared_file
from knowledge.maps import load_map, load_map_with_store
from knowledge.model import Furniture
from knowledge.places import compass
from knowledge.robot_profile import PR2
from knowrob_maps import level, placed, write

ENG2_FRIDGE = "room73b2-hitachi-fiesta-refrigerator"


def _door(piece: Furniture):
    (door,) = piece.parts
    return door


def _face(piece: Furniture) -> str:
    """The compass direction the face with the door looks to (the door's own +x, as knowledge.fronts makes it)."""
    return compass(_door(piece).pose.yaw)


def _hinge(piece: Furniture) -> str:
    """"left" or "right" seen from in front of the door (its hinge line's side of its middle), or "bottom"."""
    door = _door(piece)
    origin = np.array(door.joint.origin) - np.array([door.pose.x, door.pose.y, door.pose.z])
    if abs(origin[2]) > 1e-6:
        return "bottom"
    right = np.array([-math.sin(door.pose.yaw), math.cos(door.pose.yaw)])  # the viewer's right, facing the face
    return "right" if origin[:2] @ right > 0 else "left"


@pytest.fixture(scope="module")
def eng2():
    return load_map_with_store(shared_file("knowrob/eng2.owl.in"))


def test_eng2s_refrigerators_and_cupboards_get_a_door_on_the_face_they_are_used_from(eng2):
    semantic_map, _ = eng2
    pieces = {p.name: p for p in semantic_map.furniture}
    made = {name: (_face(pieces[name]), _hinge(pieces[name])) for name in pieces
            if pieces[name].parts and pieces[name].parts[0].name in semantic_map.contents.inferred}
    assert made == {"room73b2-hitachi-fiesta-refrigerator": ("west", "right"),  # the map's places stand west of it
                    "room73b2-toshiba-clacio-refrigerator": ("west", "left"),
                    "room73b2-cupboard-left": ("south", "right"), "room73b2-cupboard-right": ("south", "right")}
    pockey = pieces["room73b2-pockey"]  # typed Refrigerator, 17 x 3 x 9 cm: nothing the hand could take out of it
    assert not pockey.parts and pockey.joint is None
    warnings = semantic_map.contents.warnings
    assert any("too small" in w and "room73b2-pockey" in w for w in warnings)
    assert any("one door made" in w and "room73b2-hitachi-fiesta-refrigerator (west face, hinged right)" in w
               for w in warnings)


def test_the_made_door_is_the_model_a_maps_door_is_with_a_handle_the_arm_reaches_and_no_limits(eng2):
    semantic_map, _ = eng2
    fridge = next(p for p in semantic_map.furniture if p.name == ENG2_FRIDGE)
    door = _door(fridge)
    assert door.joint.kind == "hinged" and door.joint.lower == 0.0 and door.joint.upper is None
    assert np.allclose(np.abs(door.joint.axis), (0, 0, 1))
    (handle,) = door.fixtures
    floor = semantic_map.level(fridge.level).pose.z
    low, high = floor + PR2.arm.shoulder_height + np.array(PR2.arm.torso_travel)
    assert low - 1e-6 <= handle.pose.z <= high + 1e-6  # the fridge's middle (0.73 m) moved up to the shoulder's range
    lever = np.array([handle.pose.x, handle.pose.y]) - np.array(door.joint.origin[:2])
    assert np.linalg.norm(lever) > 0.8 * fridge.size.width  # at the free edge
    inside = next(i for i in semantic_map.insides if i.part == door.name)
    assert inside.places and len(inside.shelves) == 2  # a place to open it from; its bottom and one board


def test_a_made_doors_piece_gets_boards_leaving_compartments_as_tall_as_the_inside_is_deep(eng2):
    """eng2's 1.4 m fiesta refrigerator held things only on its bottom board, 8 cm above the floor, below what the
    arm takes from in front of it; its cupboards are 0.32 m deep and 1.78 m tall."""
    semantic_map, _ = eng2
    compartments = {}
    for inside in semantic_map.insides:
        if inside.part.startswith("room73b2-") and inside.part.endswith("-door"):
            heights = [shelf.size.height for shelf in inside.shelves]
            assert min(heights) >= inside.size.depth - 1e-6  # none lower than the inside is deep
            assert len(heights) == int((inside.size.height + 0.018) // (inside.size.depth + 0.018))  # the most such
            compartments[inside.container] = len(heights)
    assert compartments == {ENG2_FRIDGE: 2, "room73b2-toshiba-clacio-refrigerator": 2, "room73b2-cupboard-left": 5,
                            "room73b2-cupboard-right": 5}


def test_the_export_holds_the_made_doors_and_reads_back_with_them(eng2, tmp_path):
    semantic_map, store = eng2
    store.save(tmp_path / "eng2.owl")
    again = {p.name: p for p in load_map(tmp_path / "eng2.owl").furniture}
    fridge = next(p for p in semantic_map.furniture if p.name == ENG2_FRIDGE)
    read = _door(again[ENG2_FRIDGE])
    assert read.name == _door(fridge).name and read.fixtures == _door(fridge).fixtures
    assert np.allclose(read.joint.origin, _door(fridge).joint.origin) and read.joint.axis == _door(fridge).joint.axis
    assert again[ENG2_FRIDGE].shelves == fridge.shelves != ()  # the board made for it too


ROOM = (level("floor", 1, 2.0, 1.5, 0.0, (4.0, 3.0, 3.0), "kitchen"),
        placed("kitchen", "&knowrob;Kitchen", (4.0, 3.0, 3.0), 2.0, 1.5, 1.5))
# A refrigerator in the west wall's middle between two counters that close its north and south faces: only its east
# face has floor before it.
CORNER = (placed("fridge", "&knowrob;Refrigerator", (0.6, 0.6, 1.7), 0.3, 1.5, 0.85),
          placed("counter-north", "&knowrob;CounterTop", (0.6, 1.2, 0.9), 0.3, 2.4, 0.45),
          placed("counter-south", "&knowrob;CounterTop", (0.6, 1.2, 0.9), 0.3, 0.6, 0.45))


def test_the_door_goes_on_the_face_with_free_floor_and_hinges_away_from_what_its_sweep_meets(tmp_path):
    free = load_map(write(tmp_path / "free.owl", *ROOM, *CORNER)).entity("fridge")
    assert _face(free) == "east" and _hinge(free) == "left"  # on the south edge, where nothing tells the edges apart
    # a post in that door's arc (0.41 m from the south edge, 0.64 m from the north one): hinged on the north edge
    post = placed("post", "&knowrob;CounterTop", (0.05, 0.05, 1.0), 1.0, 1.3, 0.5)
    posted = load_map(write(tmp_path / "post.owl", *ROOM, *CORNER, post)).entity("fridge")
    assert _face(posted) == "east"
    assert _hinge(posted) == "right" and _door(posted).joint.origin[1] == pytest.approx(1.8)


def test_an_oven_falls_open_about_its_bottom_and_a_tiny_box_stays_a_box(tmp_path, caplog):
    oven = placed("oven", "&knowrob;Oven", (0.6, 0.6, 0.6), 2.0, 0.3, 0.3)  # against the south wall
    tiny = placed("tiny", "&knowrob;Refrigerator", (0.17, 0.03, 0.09), 2.0, 2.8, 0.5)
    with caplog.at_level(logging.WARNING):
        kitchen = load_map(write(tmp_path / "oven.owl", *ROOM, oven, tiny))
    made = kitchen.entity("oven")
    assert _face(made) == "north" and _hinge(made) == "bottom"
    (handle,) = _door(made).fixtures
    assert handle.size.width > handle.size.height  # across the top edge
    assert not kitchen.entity("tiny").parts
    assert any("too small" in r.getMessage() and "tiny" in r.getMessage() for r in caplog.records)


def test_a_building_yaml_and_its_export_keep_their_pieces_as_the_yaml_gives_them(tmp_path):
    semantic_map, store = load_map_with_store(Path(__file__).resolve().parent / "data" / "heron_annex.yaml")
    fridges = [p for p in semantic_map.furniture if semantic_map.hierarchy.any_is_a(p.types, "Refrigerator")]
    assert fridges and not any(p.parts for p in fridges)  # the Heron Annex's refrigerator: the YAML gives no door
    store.save(tmp_path / "annex.owl")
    again = load_map(tmp_path / "annex.owl")
    assert not any(p.parts for p in again.furniture if p.name in {f.name for f in fridges})
