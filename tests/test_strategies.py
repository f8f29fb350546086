"""Try-in-order strategies: candidate order, fall-through to commonsense, the greedy variant's re-ranking."""
from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from executive.robot import FailureReason, PlanarPose
from fake_robot import FakeRobot
from tiny_world import (START, clean_blackboard, corridor_kb, on_top, read_board, set_up, tick_until_done,  # noqa: F401
                        tiny_kb, write_board)
from trees import blackboard_keys as keys
from trees.context import EventRecorder, MissionContext
from trees.strategies import (COMMONSENSE, KNOWN_INSTANCES, UnknownStrategyNameError, search_subtree,
                              strategy_subtree)

ORBIT = keys.ObjectDescription("Cup", "orbit", "Michael")


def run_search(kb, robot, strategy: str, greedy: bool = False, description=ORBIT) -> tuple[Status, EventRecorder]:
    events = EventRecorder()
    write_board(description=description, attempts=[], rooms_visited=[], searched=[], failure=None)
    tree = search_subtree(strategy, greedy) if strategy in ("try-in-order",) else strategy_subtree(strategy, greedy)
    status, _ = tick_until_done(set_up(tree, MissionContext(robot, kb, events)), max_ticks=500)
    return status, events


def visited() -> list[str]:
    return [a.candidate for a in read_board(keys.ATTEMPTS)]


def test_candidates_are_visited_best_first_until_the_object_is_found():
    kb = corridor_kb([2.0, -3.0, 6.0, -9.0])
    robot = FakeRobot(PlanarPose(1, 0.0, 0.0))
    robot.put("cup", "Cup", 1, on_top(kb, "table-2"), logo="orbit")
    status, events = run_search(kb, robot, COMMONSENSE)
    assert status == Status.SUCCESS
    ranking = [e for e in events.of_kind("decision") if e["decision"] == "ranking"][0]["candidates"]
    assert [row["expected_utility"] for row in ranking] == sorted((row["expected_utility"] for row in ranking),
                                                                  reverse=True)
    assert visited() == ["table-0-south", "table-1-south", "table-2-south"]  # nearest first, all equally likely
    assert [a.outcome for a in read_board(keys.ATTEMPTS)] == ["not detected", "not detected", "found"]
    assert read_board(keys.FOUND_IN) == "room-2"


def test_greedy_variant_reranks_from_the_new_pose():
    xs = [2.0, -3.0, 6.0]  # from x=0: 2, 3, 6 m away; from room-0 (x=2) room-2 is 4 m, room-1 5 m
    kb = corridor_kb(xs)
    status, _ = run_search(kb, FakeRobot(PlanarPose(1, 0.0, 0.0)), COMMONSENSE, greedy=False)
    assert status == Status.FAILURE and visited() == ["table-0-south", "table-1-south", "table-2-south"]

    py_trees.blackboard.Blackboard.clear()
    status, events = run_search(corridor_kb(xs), FakeRobot(PlanarPose(1, 0.0, 0.0)), COMMONSENSE, greedy=True)
    assert status == Status.FAILURE and visited() == ["table-0-south", "table-2-south", "table-1-south"]
    reranked = [e for e in events.of_kind("decision") if e["decision"] == "re-ranked"]
    assert [row["name"] for row in reranked[0]["candidates"]] == ["table-2-south", "table-1-south"]


def test_known_instances_come_before_commonsense():
    kb = tiny_kb()
    robot = FakeRobot(START)
    robot.put("cup", "Cup", 1, on_top(kb, "desk-o1"), logo="orbit")
    status, _ = run_search(kb, robot, "try-in-order")
    assert status == Status.SUCCESS
    assert [a.strategy for a in read_board(keys.ATTEMPTS)] == [KNOWN_INSTANCES, KNOWN_INSTANCES]
    assert visited() == ["cup-k1", "cup-o1"]  # cup-k2's map logo contradicts the description: skipped


def test_selector_falls_through_to_commonsense_when_no_instance_fits():
    kb = tiny_kb()
    robot = FakeRobot(START)
    robot.put("cup", "Cup", 2, on_top(kb, "counter-k2"), logo="stripes")
    anna = keys.ObjectDescription("Cup", "stripes", "Anna")  # every known cup is unknown-logo or chevron
    for name in ("cup-k1", "cup-o1"):
        kb.map.remove_object(name)
    status, events = run_search(kb, robot, "try-in-order", description=anna)
    assert status == Status.SUCCESS
    assert {a.strategy for a in read_board(keys.ATTEMPTS)} == {COMMONSENSE}
    assert events.of_kind("failure")[0]["reason"] == "no known instances"
    assert robot.stats().elevator_rides == 1 and read_board(keys.FOUND_IN) == "kitchen2"


def test_commonsense_does_not_search_again_where_the_instances_were_looked_for():
    kb = tiny_kb()
    robot = FakeRobot(START)
    robot.put("cup", "Cup", 2, on_top(kb, "counter-r2"), logo="orbit")
    status, _ = run_search(kb, robot, "try-in-order")
    assert status == Status.SUCCESS
    places = [a.candidate for a in read_board(keys.ATTEMPTS) if a.strategy == COMMONSENSE]
    assert "table-k1-south" not in places and "desk-o1-south" not in places
    assert places[-1] == "counter-r2-south"


def test_a_candidate_without_path_is_skipped_for_the_next():
    kb = corridor_kb([2.0, -3.0])
    robot = FakeRobot(PlanarPose(1, 0.0, 0.0))
    robot.put("cup", "Cup", 1, on_top(kb, "table-1"), logo="orbit")
    robot.fail_next("navigate_to", FailureReason.NO_PATH)
    status, _ = run_search(kb, robot, COMMONSENSE)
    assert status == Status.SUCCESS
    assert [(a.candidate, a.outcome) for a in read_board(keys.ATTEMPTS)] == [
        ("table-0-south", "no path"), ("table-1-south", "found")]


def test_unknown_strategy_names_the_known_ones():
    with pytest.raises(UnknownStrategyNameError, match="try-in-order"):
        search_subtree("random-walk")
