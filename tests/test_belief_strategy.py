"""The unified strategy in the tree (`belief`): a known object's place is searched first only when what is
believed of it now makes that worth it, and what the robot sees of known objects reaches the next belief."""
from __future__ import annotations

import pytest
from py_trees.common import Status

from executive.contract.robot import Detection, PlanarPose
from fake_robot import FakeRobot
from knowledge.instance_belief import UNIFIED
from tiny_world import (clean_blackboard, on_top, read_board, set_up, tick_until_done, tiny_kb,  # noqa: F401
                        write_board)
from trees import blackboard_keys as keys
from trees.context import EventRecorder, MissionContext
from trees.perception import RecordObservations
from trees.strategies import STRATEGIES, search_subtree

SEEN = 1.0e9  # when the tiny map's cups were seen
HOUR, DAY = 3600.0, 86400.0
MICHAELS = keys.ObjectDescription("Cup", "orbit", "Michael")


def office_cup_only(tmp_path):
    """The map knows one cup, on the office desk (where commonsense expects cups less than in kitchens)."""
    tmp_path.mkdir(exist_ok=True)
    kb = tiny_kb(experience_path=tmp_path / "experience.sqlite")
    for name in ("cup-k1", "cup-k2"):
        kb.map.remove_object(name)
    return kb


def search(kb, robot, now: float, order: str = "paper-eu") -> tuple[Status, EventRecorder]:
    events = EventRecorder()
    write_board(description=MICHAELS, attempts=[], rooms_visited=[], searched=[], failure=None)
    tree = search_subtree(UNIFIED, order=order)
    status, _ = tick_until_done(set_up(tree, MissionContext(robot, kb, events, clock=lambda: now)), max_ticks=500)
    return status, events


def first_visit() -> str:
    return read_board(keys.ATTEMPTS)[0].candidate


def test_the_strategy_is_defined_once_beside_try_in_order():
    assert STRATEGIES[UNIFIED][-1] == "remaining" and "try-in-order" in STRATEGIES


@pytest.mark.parametrize("order", ["paper-eu", "optimal"])
def test_a_cup_seen_an_hour_ago_is_worth_its_place_first_one_seen_a_year_ago_is_not(tmp_path, order):
    for now, first in ((SEEN + HOUR, "desk-o1-south"), (SEEN + 365 * DAY, "table-k1-south")):
        kb = office_cup_only(tmp_path / f"{now:.0f}")
        robot = FakeRobot(PlanarPose(1, 0.0, 0.0))
        robot.put("mug", "Cup", 1, on_top(kb, "desk-o1"), logo="orbit")
        status, events = search(kb, robot, now, order)
        assert status == Status.SUCCESS and first_visit() == first, (now, order)
        beliefs = [e for e in events.of_kind("decision") if e["decision"] == "instance beliefs"][0]["instances"]
        assert [b["instance"] for b in beliefs] == ["cup-o1"] and beliefs[0]["last_seen"] == SEEN
        assert (beliefs[0]["still_there"] > 0.9) == (now == SEEN + HOUR)
        kb.experience.close()


def test_a_miss_at_its_place_drops_the_belief_in_it(tmp_path):
    kb = office_cup_only(tmp_path)
    robot = FakeRobot(PlanarPose(1, 0.0, 0.0))
    robot.put("mug", "Cup", 1, on_top(kb, "table-k1"), logo="orbit")  # moved to the kitchen
    status, _ = search(kb, robot, SEEN + HOUR)
    assert status == Status.SUCCESS and first_visit() == "desk-o1-south"  # worth it an hour on: missed there
    after = kb.instance_beliefs("Cup", SEEN + 2 * HOUR, lambda name: name == "cup-o1")[0]
    assert after.misses_since == 1 and after.still_there < 0.05


def test_a_known_cup_seen_elsewhere_by_its_logo_is_itself_and_the_next_belief_has_it_there(tmp_path):
    kb = tiny_kb(experience_path=tmp_path / "experience.sqlite")
    now = SEEN + 5 * HOUR
    stand = PlanarPose(1, -8.0, 0.15, 1.5708)
    candidate = keys.Candidate("desk-o1-south", "place", "desk-o1-south", "office1", stand,
                               (-8.0, 1.0, 0.8), 0.2, 1.0, 0.2, 8.0)
    at_desk = on_top(kb, "desk-o1", dx=0.25)
    write_board(candidate=candidate, detections=[Detection("Cup", 0.9, at_desk, "chevron", 30.0)])
    context = MissionContext(FakeRobot(stand), kb, EventRecorder(), clock=lambda: now)
    assert tick_until_done(set_up(RecordObservations(), context))[0] == Status.SUCCESS
    assert [s.name for s in read_board(keys.SEEN)] == ["cup-k2"]  # the chevron cup, from the floor-2 counter
    belief = kb.instance_beliefs("Cup", now + 60.0, lambda name: name == "cup-k2")[0]
    assert belief.site == "desk-o1-south" and belief.last_seen == now and belief.still_there > 0.99
    stored = kb.experience.instance_sightings(kb.map.name)
    assert [(s.instance, s.site, s.time) for s in stored] == [("cup-k2", "desk-o1-south", now)]
    assert kb.logo_of("cup-o1") is None

    # a logo read on a cup the map knew without one identifies it later, wherever it is
    write_board(candidate=candidate, detections=[Detection("Cup", 0.9, on_top(kb, "desk-o1"), "orbit", 30.0)])
    set_up(RecordObservations(), context).tick_once()
    assert [s.name for s in read_board(keys.SEEN)] == ["cup-o1"] and kb.logo_of("cup-o1") == "orbit"
