"""A door's or drawer's motion stops where its boards meet a fixed body (knowledge.opening.free_travel): the plan to
open it accounts for what stands in its sweep (another piece, another part's handle), so a part that cannot open is
known to be blocked before the robot tries, not found stuck."""
from __future__ import annotations

from pathlib import Path

import pytest

from knowledge.furniture_bodies import piece_bodies
from knowledge.opening import FREE_GAP, _boxes, _moved_boxes, _overlap, motion, moving_body
from knowledge.predicates import KnowledgeBase

BUILDING = Path(__file__).resolve().parent / "data" / "container_kitchen.yaml"
TUM = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "knowrob" / "maps" / \
    "ias_semantic_map.2014-06.iasIRI.owl"
CUPBOARD_FRONT_X = -2.2 + 0.25  # the test kitchen's cupboard: its front faces east (room frame)


def _kitchen_with_post(tmp_path: Path, out: float, along: float) -> KnowledgeBase:
    """The test kitchen with a post standing `out` m in front of the cupboard and `along` m from its middle (where
    both doors' free edges meet), and no place of its own before the cupboard (the post stands where the base would)."""
    text = BUILDING.read_text(encoding="utf-8")
    post = f"          - {{name: post, types: [Table-PieceOfFurniture], at: [{CUPBOARD_FRONT_X + out + 0.05:.3f}, {along:.3f}], size: [0.1, 0.1, 1.0]}}\n"
    marker = "          - name: cupboard\n"
    path = tmp_path / "kitchen_with_post.yaml"
    text = text.replace(marker, post + marker, 1).replace("          - {in_front_of: cupboard, side: east}\n", "", 1)
    path.write_text(text, encoding="utf-8")
    return KnowledgeBase.load(path)


def _level(kb: KnowledgeBase, piece):
    return [f for f in kb.map.furniture if f.level == piece.level]


def test_a_door_opens_only_until_it_meets_what_stands_in_its_swing(tmp_path):
    kb = _kitchen_with_post(tmp_path, 0.3, 0.3)  # within one door's arc (0.6 m wide), beyond the other's
    cupboard = kb.map.entity("cupboard")
    others = _level(kb, cupboard)
    free_kb = KnowledgeBase.load(BUILDING)
    swings = {part.name: motion(cupboard, part.name, kb.map.hierarchy, others=others) for part in cupboard.parts}
    for name in swings:
        unhindered = motion(free_kb.map.entity("cupboard"), name, free_kb.map.hierarchy,
                            others=_level(free_kb, free_kb.map.entity("cupboard")))
        assert unhindered.free == pytest.approx(float(moving_body(cupboard, name).joint.upper))
    hindered = [name for name, swing in swings.items() if swing.free < swing.values[0] + 1.3]
    assert len(hindered) == 1  # the post stops one door part way; the other swings free
    for name in hindered:
        part, swing = next(p for p in cupboard.parts if p.name == name), swings[name]
        assert 0.2 < swing.free < 1.3 and not swing.blocked()
        assert swing.values[-1] == pytest.approx(swing.free)  # the plan's motion, sweep and handle path end there
        body = moving_body(cupboard, part.name, others)
        post = next(f for f in others if f.name == "post")
        post_box = _boxes(post.pose, piece_bodies(post).boards)
        own = _boxes(body.pose, body.boards)
        assert not _overlap(_moved_boxes(own, body, swing.free), post_box).any()
        assert _overlap(_moved_boxes(own, body, swing.free + 0.05), post_box).any()
    inside = next(i for i in kb.map.insides if i.container == "cupboard")
    assert inside.places  # it opens far enough to get a hand in: it is still searched


def test_a_part_its_neighbour_blocks_has_no_place_to_open_it_from(tmp_path):
    kb = _kitchen_with_post(tmp_path, 0.045, 0.0)  # just beyond the doors' handles, between them
    cupboard = kb.map.entity("cupboard")
    for part in cupboard.parts:
        swing = motion(cupboard, part.name, kb.map.hierarchy, others=_level(kb, cupboard))
        assert swing.blocked() and swing.free_gap < kb_palm()
    assert all(not i.places for i in kb.map.insides if i.container == "cupboard")
    assert any(i.places for i in kb.map.insides if i.container != "cupboard")  # the others are searched as before


def kb_palm() -> float:
    from knowledge.robot_profile import PR2
    return PR2.arm.palm_height


@pytest.mark.skipif(not TUM.exists(), reason=f"the TUM kitchen's map is not at {TUM}")
def test_tum_cupboard9_door_is_blocked_by_drawer7s_handle():
    kb = KnowledgeBase.load(TUM)
    cupboard9 = kb.map.entity("cupboard9")
    others = _level(kb, cupboard9)
    swing = motion(cupboard9, "door21", kb.map.hierarchy, others=others)
    body = moving_body(cupboard9, "door21", others)
    # the Drake world's door stuck at 0.074 rad against the handle: the plan stops FREE_GAP short of it
    assert 0.03 < swing.free < 0.08 and swing.blocked()
    handle = next(f for f in others if f.name == "drawer7")
    drawer7 = piece_bodies(handle, others).moving[0]
    handle_box = _boxes(drawer7.pose, [b for b in drawer7.boards if b.fixture])
    grown = _boxes(body.pose, body.boards, FREE_GAP)
    assert _overlap(_moved_boxes(grown, body, swing.free + 0.02), handle_box).any()
    inside = next(i for i in kb.map.insides if i.part == "door21")
    assert not inside.places  # not searched: nothing to discover as "stuck"
    assert next(i for i in kb.map.insides if i.part == "door10").places  # cupboard7's door swings free


@pytest.mark.skipif(not TUM.exists(), reason=f"the TUM kitchen's map is not at {TUM}")
def test_a_part_with_nothing_to_hold_has_no_place_to_open_it_from():
    """The TUM closet0's door0 has no handle or knob in the map: the Drake robot holds nothing there ("no handle or
    knob to hold", every sweep sample paid a visit for it), so no search plans to open it; its twin door1 has a knob."""
    from knowledge.opening import holdable

    kb = KnowledgeBase.load(TUM)
    closet = kb.map.entity("closet0")
    assert not holdable(closet, "door0") and holdable(closet, "door1")
    places = {i.part: i.places for i in kb.map.insides if i.container == "closet0"}
    assert not places["door0"] and places["door1"]


@pytest.mark.shared_data
def test_a_door_that_opens_down_is_opened_flat_for_the_hand_one_on_an_upright_hinge_as_far_as_the_camera_needs():
    """The TUM oven's door9, hinged at its bottom edge, stands across the hand's way into the oven until it lies flat
    (sweep samples 06 and 26: opened to the camera's 0.589 rad it stood 0.96 m up in front of the opening); the
    cupboards' doors swing aside and the drawers slide out, so the camera's opening is the hand's."""
    pytest.importorskip("pydrake")
    from conftest import shared_file
    from executive.drake.opener import hand_opening
    from knowledge.maps import load_map
    from knowledge.opening import CLEAR_ANGLE

    tum = load_map(shared_file("knowrob/maps/ias_semantic_map.2014-06.iasIRI.owl"))
    joints = {p.name: p.joint for f in tum.furniture for p in f.parts} | \
        {f.name: f.joint for f in tum.furniture if f.joint is not None}  # a drawer that moves itself
    assert hand_opening("door", joints["door9"], 2.0) == CLEAR_ANGLE
    assert hand_opening("door", joints["door9"], 1.0) == 1.0  # no further than it goes
    assert hand_opening("door", joints["door7"], 2.0) == hand_opening("door", joints["door12"], 2.0) == 0.0
    assert hand_opening("drawer", joints["drawer3"], 1.0) == 0.0
