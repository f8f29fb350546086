"""What a piece of furniture is built of (knowledge/furniture_bodies.py): a container a shell behind fronts its doors
and drawers close, doors a board thick, drawers trays, joints with the map's axis and limits or a default from the
geometry; on small pieces that isolate each rule, and on the public KnowRob kitchens (no two boards overlap)."""
from __future__ import annotations

import functools
import itertools
import math

import numpy as np
import pytest

from conftest import shared_file
from knowledge.furniture_bodies import FIXTURE_MIN, HINGE_OPEN, PANEL_THICKNESS, PieceBodies, piece_bodies
from knowledge.maps import load_map
from knowledge.model import Fixture, Furniture, Joint, Part, Pose, Size

T = PANEL_THICKNESS
PUBLIC_KITCHENS = ("ias_semantic_map.2014-06.iasIRI.owl", "ias_semantic_map.2014-09.knowrobIRI.owl",
                   "ccrl2_semantic_map.2014-06.iasIRI.owl", "iai_room_v1.2020.owl")


def cupboard(parts: tuple[Part, ...], fixtures: tuple[Fixture, ...] = ()) -> Furniture:
    """A 0.6 x 0.8 x 0.9 m cupboard at the origin, its front facing +x (x = 0.3)."""
    return Furniture("cupboard", ("Cupboard",), None, "level", Pose(0.0, 0.0, 0.45), Size(0.6, 0.8, 0.9), parts,
                     fixtures)


def door(width: float = 0.8, height: float = 0.9, y: float = 0.0, z: float = 0.45, thickness: float = 0.0,
         handle: bool = True) -> Part:
    """A door in the cupboard's front plane (x = 0.3), hinged on its -y edge, opening out of +x."""
    handles = (Fixture("handle", ("Handle",), Pose(0.33, y + width / 2 - 0.05, z), Size(0.0, 0.02, 0.12)),) if handle else ()
    return Part("door", ("Door",), Pose(0.3 - thickness / 2, y, z), Size(thickness, width, height),
                Joint("hinge", "hinged", (0.0, 0.0, -1.0), (0.3, y - width / 2, z)), handles)


def drawer(depth: float, z: float, height: float = 0.2, name: str = "drawer", upper: float | None = None) -> Part:
    return Part(name, ("Drawer",), Pose(0.3 - depth / 2, 0.0, z), Size(depth, 0.8, height),
                Joint(f"{name}-slide", "prismatic", (1.0, 0.0, 0.0), (0.3 - depth / 2, 0.0, z), 0.0, upper))


def boards(bodies: PieceBodies) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The piece's fixed boards by name: (low corner, high corner) in its frame."""
    return {b.name: (np.array(b.centre) - np.array(b.size) / 2, np.array(b.centre) + np.array(b.size) / 2)
            for b in bodies.boards}


def test_a_cupboard_is_a_hollow_shell_its_door_closes_and_its_top_stays_flat_at_the_maps_top():
    bodies = piece_bodies(cupboard((door(),)))
    fixed = boards(bodies)
    assert set(fixed) == {"top", "bottom", "x-low", "y-low", "y-high"}  # no front board: the door closes it
    low, high = fixed["top"]
    assert high[2] == pytest.approx(0.45) and low[2] == pytest.approx(0.45 - T)  # the map's top, flat
    assert high[0] == pytest.approx(0.3 - T)  # behind the door, which makes the last board's width of the top
    inside = np.array([0.0, 0.0, 0.0])
    assert not any(np.all(lo < inside) and np.all(inside < hi) for lo, hi in fixed.values())  # hollow
    (moving,) = bodies.moving
    (panel, handle) = moving.boards
    assert panel.size == pytest.approx((T, 0.8, 0.9))  # the map's plane made a board thick ...
    assert moving.pose.x + T / 2 == pytest.approx(0.3)  # ... its outer face where the map puts it
    assert handle.fixture and min(handle.size) == pytest.approx(FIXTURE_MIN)
    assert handle.centre[0] - handle.size[0] / 2 == pytest.approx(0.33 - moving.pose.x)  # grown away from the door


def test_a_front_its_parts_leave_open_is_closed_by_boards_but_for_the_slits_between_them():
    upper, lower = drawer(0.5, 0.7, 0.3, "upper"), drawer(0.5, 0.396, 0.3, "lower")  # a 4 mm slit between them
    fixed = boards(piece_bodies(cupboard((upper, lower))))
    fronts = [corners for name, corners in fixed.items() if "front" in name]
    spans = sorted((round(float(lo[2]), 3), round(float(hi[2]), 3)) for lo, hi in fronts)
    assert spans == [(-0.45, -0.204), (0.4, 0.45)]  # below the lower drawer and above the upper one, not the slit


def test_parts_set_back_in_the_box_close_it_there_under_a_top_over_the_whole_box():
    """The IAI island: its drawers 0.2 m inside the box's face, under the top that reaches over them."""
    set_back = Part("drawer", ("Drawer",), Pose(0.0, 0.0, 0.3), Size(0.2, 0.8, 0.4),
                    Joint("slide", "prismatic", (1.0, 0.0, 0.0), (0.0, 0.0, 0.3), 0.0, 0.3))
    fixed = boards(piece_bodies(cupboard((set_back,))))
    top_low, top_high = fixed["top"]
    assert (top_low[0], top_high[0]) == pytest.approx((-0.3, 0.3))  # over the whole box
    front = [corners for name, corners in fixed.items() if "front" in name]
    assert front and all(hi[0] == pytest.approx(0.1) for _, hi in front)  # at the drawer's face, x = 0.1
    assert all(hi[2] <= 0.45 - T + 1e-9 for _, hi in front)  # under the top
    assert fixed["y-low"][1][0] == pytest.approx(0.1 - T)  # the carcass ends behind the front


def test_a_piece_the_map_places_inside_a_container_closes_its_own_part_of_the_front():
    """The IAI sink block's dishwasher: no front board of the block where the dishwasher stands."""
    machine = Furniture("dishwasher", ("Dishwasher",), None, "level", Pose(0.05, 0.2, 0.4), Size(0.6, 0.4, 0.7))
    fronts = [corners for name, corners in boards(piece_bodies(cupboard((drawer(0.5, 0.8, 0.2),)), [machine])).items()
              if "front" in name]
    assert fronts
    for low, high in fronts:  # none overlaps the dishwasher's outline on the front: y 0..0.4, z -0.4..0.3
        assert not (low[1] < 0.4 - 1e-9 and high[1] > 1e-9 and low[2] < 0.3 - 1e-9 and high[2] > -0.4 + 1e-9)
    assert any(low[1] < 0.4 and high[1] > 0.0 for low, high in fronts)  # but beside it, where the drawer is not


def test_drawers_are_trays_open_at_the_top_or_their_front_alone():
    (tray,) = piece_bodies(cupboard((drawer(0.5, 0.7),))).moving
    names = [b.name for b in tray.boards]
    assert names == ["front", "back", "side-a", "side-b", "bottom"]  # no lid
    bottom = next(b for b in tray.boards if b.name == "bottom")
    assert bottom.centre[2] - bottom.size[2] / 2 == pytest.approx(-0.1)
    (front_only,) = piece_bodies(cupboard((drawer(0.01, 0.7),))).moving  # the CCRL kitchen's drawers
    assert [b.name for b in front_only.boards] == ["front"] and front_only.boards[0].size[0] == pytest.approx(T)


def test_limits_are_the_maps_and_where_it_gives_none_a_right_angle_or_the_drawers_depth():
    (hinged,) = piece_bodies(cupboard((door(),))).moving
    assert (hinged.joint.lower, hinged.joint.upper) == (0.0, HINGE_OPEN)
    (given,) = piece_bodies(cupboard((drawer(0.5, 0.7, upper=0.42),))).moving
    assert given.joint.upper == 0.42
    (deep,) = piece_bodies(cupboard((drawer(0.5, 0.7),))).moving
    assert deep.joint.upper == pytest.approx(0.5)  # its own depth along the axis
    (front_only,) = piece_bodies(cupboard((drawer(0.01, 0.7),))).moving
    assert front_only.joint.upper == pytest.approx(0.6)  # its container's: the drawer is only its front
    assert hinged.joint.axis == (0.0, 0.0, -1.0) and hinged.joint.origin == (0.3, -0.4, 0.45)  # the map's


def test_a_drawer_that_moves_itself_is_a_tray_on_the_room():
    piece = Furniture("drawer0", ("Drawer",), None, "level", Pose(0.0, 0.0, 0.5), Size(0.56, 0.52, 0.17),
                      fixtures=(Fixture("front-panel", ("Door",), Pose(0.28, 0.0, 0.5), Size(0.0, 0.52, 0.17)),),
                      joint=Joint("drawer0-joint", "prismatic", (1.0, 0.0, 0.0), (0.0, 0.0, 0.5)))
    bodies = piece_bodies(piece)
    assert bodies.boards == () and not bodies.solid
    (itself,) = bodies.moving
    assert itself.joint.upper == pytest.approx(0.56)
    panel = next(b for b in itself.boards if b.name == "front-panel")
    assert panel.centre[0] - panel.size[0] / 2 == pytest.approx(0.28)  # grown outward, off the tray's front


def test_a_piece_without_doors_or_drawers_is_its_box():
    table = Furniture("table", ("Table-PieceOfFurniture",), None, "level", Pose(1.0, 2.0, 0.37), Size(0.8, 1.2, 0.74))
    assert piece_bodies(table).solid


@functools.cache
def _public(name: str):
    return load_map(shared_file("knowrob/maps/" + name))


def _world_boxes(piece: Furniture, bodies: PieceBodies) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Every board but the fittings, closed, as (owner/name, low, high) in the piece's frame."""
    c, s = math.cos(piece.pose.yaw), math.sin(piece.pose.yaw)
    to_piece = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    origin = np.array([piece.pose.x, piece.pose.y, piece.pose.z])
    result = [(f"{piece.name}/{b.name}", np.array(b.centre) - np.array(b.size) / 2,
               np.array(b.centre) + np.array(b.size) / 2) for b in bodies.boards if not b.fixture]
    for body in bodies.moving:
        cb, sb = math.cos(body.pose.yaw), math.sin(body.pose.yaw)
        rotation = np.array([[cb, -sb, 0.0], [sb, cb, 0.0], [0.0, 0.0, 1.0]])
        for board in (b for b in body.boards if not b.fixture):
            corners = np.array([np.array(board.centre) + np.array(k) * np.array(board.size) / 2
                                for k in itertools.product((-1, 1), repeat=3)])
            mapped = (rotation @ corners.T).T + [body.pose.x, body.pose.y, body.pose.z]
            local = (to_piece @ (mapped - origin).T).T
            result.append((f"{body.name}/{board.name}", local.min(axis=0), local.max(axis=0)))
    return result


@pytest.mark.shared_data
@pytest.mark.parametrize("name", PUBLIC_KITCHENS)
def test_no_two_boards_of_a_piece_overlap_on_the_public_kitchens(name):
    """Overlapping boards would show through each other in the cameras' images (and fight in contact)."""
    semantic_map = _public(name)
    built = 0
    for piece in semantic_map.furniture:
        bodies = piece_bodies(piece, semantic_map.furniture)
        if bodies.solid:
            continue
        built += 1
        boxes = _world_boxes(piece, bodies)
        for (a, low_a, high_a), (b, low_b, high_b) in itertools.combinations(boxes, 2):
            if a.split("/")[0] == b.split("/")[0] != piece.name:
                continue  # within one door or drawer (its boards are checked by the drawer test)
            overlap = np.minimum(high_a, high_b) - np.maximum(low_a, low_b)
            assert not np.all(overlap > 1e-4), f"{piece.name}: {a} and {b} overlap by {overlap}"
    assert built >= 8
