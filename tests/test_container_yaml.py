"""The YAML schema's containers: a piece's doors (hinge side), drawers (depth) and shelves become parts on joints,
insides with shelves and places to open them from; bad container specs are one-line errors with file and line."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from executive.cli import main
from knowledge.map_errors import MapError
from knowledge.maps import load_map
from knowledge.opening import motion

BUILDING = Path(__file__).resolve().parent / "data" / "container_kitchen.yaml"


@pytest.fixture(scope="module")
def kitchen():
    return load_map(BUILDING)


def test_doors_turn_out_about_their_hinge_side_and_drawers_slide_out_of_the_front(kitchen):
    cupboard, fridge, drawers = (kitchen.entity(name) for name in ("cupboard", "fridge", "drawers"))
    left, right = cupboard.parts
    assert [p.kind for p in cupboard.parts] == ["door", "door"] and cupboard.shelves == (0.45,)
    # the cupboard's front faces east (yaw 0): seen from in front, its left edge is its south (-y) one
    assert left.joint.origin[1] == pytest.approx(cupboard.pose.y - 0.6) and left.size.width == pytest.approx(0.6)
    assert right.joint.origin[1] == pytest.approx(cupboard.pose.y + 0.6)
    front_x = cupboard.pose.x + cupboard.size.depth / 2
    for door in (left, right):
        swing = motion(cupboard, door.name, kitchen.hierarchy)
        assert swing.handle_path[-1][0] > front_x + 0.3  # the free edge swings out, away from the carcass
        assert door.joint.lower == 0.0 and door.joint.upper is None
    assert fridge.shelves == (0.6, 1.2)
    swing = motion(fridge, fridge.parts[0].name, kitchen.hierarchy)  # yaw 180: its front faces west
    assert swing.handle_path[-1][0] < fridge.pose.x - fridge.size.depth / 2 - 0.3
    for drawer in drawers.parts:
        assert drawer.kind == "drawer" and drawer.size.depth == pytest.approx(0.45)
        assert np.allclose(drawer.joint.axis, (-1.0, 0.0, 0.0), atol=1e-12)  # out of the west-facing front


def test_insides_have_their_shelves_and_places_to_open_from(kitchen):
    insides = {i.name: i for i in kitchen.insides}
    assert set(insides) == {"cupboard-door-1-inside", "cupboard-door-2-inside", "fridge-door-1-inside",
                            "drawers-drawer-1-inside", "drawers-drawer-2-inside"}
    fridge = insides["fridge-door-1-inside"]
    assert len(fridge.shelves) == 3 and fridge.places and fridge.places[0].name == "fridge-door-1-open"
    stance = fridge.places[0].pose
    assert abs(math.remainder(stance.yaw - 0.0, 2 * math.pi)) < 0.2  # facing the fridge's west front from the west
    assert len(insides["cupboard-door-1-inside"].shelves) == 2


CASES = {
    "unknown door key": ("doors:\n              - {hinge: left, width: 0.6}",
                         "doors:\n              - {hinge: left, width: 0.6, colour: red}",
                         "furniture cupboard door 1: unknown key(s) colour"),
    "bad hinge side": ("{hinge: left, width: 0.6}", "{hinge: top, width: 0.6}",
                       "furniture cupboard door 1: bad 'hinge' 'top' (expected one of left, right, bottom)"),
    "door wider than the front": ("{hinge: right, left: 0.6}", "{hinge: right, left: 0.6, width: 0.9}",
                                  "furniture cupboard door 2: 0.9 x 0.9 m at 0.6 m from the left"),
    "doors overlap": ("{hinge: right, left: 0.6}", "{hinge: right, left: 0.5}",
                      "furniture cupboard door 2: overlaps cupboard-door-1"),
    "drawer deeper than the piece": ("{bottom: 0.05, height: 0.3, depth: 0.45}",
                                     "{bottom: 0.05, height: 0.3, depth: 0.8}",
                                     "furniture drawers drawer 1: depth 0.8 m is more than the piece's 0.5 m"),
    "shelves not rising": ("shelves: [0.6, 1.2]", "shelves: [1.2, 0.6]",
                           "furniture fridge: bad 'shelves' [1.2, 0.6] (heights must rise from the bottom up)"),
    "shelf above the top": ("shelves: [0.6, 1.2]", "shelves: [0.6, 1.9]",
                            "furniture fridge: shelf at 1.9 m is not below the piece's top (1.8 m)"),
    "doors on a table": ("{name: desk, types: [Desk], at: [0.0, -2.3], size: [1.6, 0.8, 0.74]}",
                         "{name: desk, types: [Desk], at: [0.0, -2.3], size: [1.6, 0.8, 0.74], doors: [{hinge: left}]}",
                         "furniture desk: doors, drawers and shelves need a container class"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_bad_container_specs_are_one_line_errors_naming_file_and_line(name, tmp_path, capsys):
    old, new, message = CASES[name]
    text = BUILDING.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "building.yaml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    line = text[:text.index(old)].count("\n") + 1 + old.count("\n")
    with pytest.raises(MapError) as error:
        load_map(path)
    assert message in str(error.value) and str(error.value).startswith(f"{path}:")
    assert abs(int(str(error.value).split(":")[1]) - line) <= 1, str(error.value)  # the part's entry (or its piece's)
    assert main(["map", "--map", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def _separated(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two convex polygons (vertices in order) are disjoint: some edge normal separates them."""
    for polygon in (a, b):
        for p, q in zip(polygon, np.roll(polygon, -1, axis=0)):
            normal = np.array([q[1] - p[1], p[0] - q[0]])
            if (a @ normal).max() < (b @ normal).min() or (b @ normal).max() < (a @ normal).min():
                return True
    return False


def test_each_place_to_open_from_stands_outside_the_sweep_with_the_handle_in_reach(kitchen):
    from knowledge.insides import access
    from knowledge.robot_profile import PR2

    footprint = PR2.footprint
    half = np.array([footprint.length / 2 + footprint.margin, footprint.width / 2 + footprint.margin])
    opened = [inside for inside in kitchen.insides if inside.places]
    assert len(opened) == 5  # the lowest drawer's handle too, 0.2 m up: its bar stands out of the front, within reach
    for inside in opened:
        piece = kitchen.entity(inside.container)
        move, stance = access(piece, inside, kitchen.contents, kitchen.hierarchy)
        assert stance is not None and stance.reaches and stance.pose == inside.places[0].pose
        c, s = math.cos(stance.pose.yaw), math.sin(stance.pose.yaw)
        corners = np.array([[sx * half[0], sy * half[1]] for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
        base = corners @ np.array([[c, s], [-s, c]]) + [stance.pose.x, stance.pose.y]
        assert _separated(base, move.sweep), inside.name


@pytest.mark.drake
def test_the_drake_world_builds_a_yaml_containers_parts_on_their_joints(kitchen):
    from pydrake.all import AddMultibodyPlant, DiagramBuilder, MultibodyPlantConfig

    from executive.drake.world import build_world

    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.01, discrete_contact_approximation="sap"),
                                 DiagramBuilder())
    build_world(plant, kitchen, [])
    for piece in (kitchen.entity(name) for name in ("cupboard", "fridge", "drawers")):
        for part in piece.parts:
            joint = plant.GetJointByName(part.joint.name)
            assert joint.type_name() == ("revolute" if part.kind == "door" else "prismatic")
            assert joint.position_lower_limits()[0] == pytest.approx(0.0)
            assert joint.position_upper_limits()[0] == pytest.approx(math.pi / 2 if part.kind == "door" else 0.45)


def test_every_door_and_drawer_has_a_handle_the_robot_can_hold(kitchen):
    """A YAML building's parts get a bar handle each (knowledge.building_yaml: a KnowRob map gives its own): off the
    front, a side-hinged door's upright near its free edge, a drawer's across its front; Drake's hold finds it."""
    from knowledge.fronts import HANDLE_BAR, HANDLE_GAP, HANDLE_INSET

    for piece in (kitchen.entity(name) for name in ("cupboard", "fridge", "drawers")):
        for part in piece.parts:
            (handle,) = part.fixtures
            assert handle.types == ("Handle",)
            outward = np.array([math.cos(piece.pose.yaw), math.sin(piece.pose.yaw)])
            front = np.array(piece.pose.xy()) + outward * piece.size.depth / 2
            out = float((np.array(handle.pose.xy()) - front) @ outward)
            assert out == pytest.approx(HANDLE_GAP + HANDLE_BAR / 2)
            if part.kind == "door":
                hinge = np.array(part.joint.origin[:2])
                lever = float(np.hypot(*(np.array(handle.pose.xy()) - hinge)))
                assert lever == pytest.approx(np.hypot(part.size.width - HANDLE_INSET, out), abs=1e-6)
                assert handle.size.height > handle.size.width  # upright
            else:
                assert handle.pose.xy() == pytest.approx((front + outward * out).tolist())
                assert handle.size.width > handle.size.height  # across
    handles = pytest.importorskip("executive.drake.handles")
    from knowledge.furniture_bodies import piece_bodies

    for name in ("cupboard", "fridge", "drawers"):
        built = piece_bodies(kitchen.entity(name), kitchen.furniture)
        for body in built.moving:
            hold = handles.hold_of(body, built)
            assert hold is not None and hold.handle.name == f"{body.name}-handle"
