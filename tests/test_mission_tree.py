"""Whole mission trees ticked against the fake robot: fetch and deliver, give up, interruption."""
from __future__ import annotations

import py_trees
from py_trees.common import Status

from executive.contract.results import FailureReason
from fake_robot import FakeRobot
from tiny_world import DELIVERY, START, clean_blackboard, on_top, read_board, tiny_kb  # noqa: F401
from trees import blackboard_keys as keys
from trees.context import EventRecorder, MissionContext
from trees.mission import MissionSpec, MissionTree, build_mission_tree

MICHAELS_CUP = keys.Task("Cup", owner="Michael")


def mission(robot: FakeRobot, kb, task: keys.Task = MICHAELS_CUP, tree_class: type = MissionTree,
            **options) -> tuple[py_trees.trees.BehaviourTree, EventRecorder]:
    events = EventRecorder()
    tree = tree_class(build_mission_tree(MissionSpec(task, DELIVERY, **options)))
    tree.setup(context=MissionContext(robot, kb, events))
    return tree, events


def tick_to_end(tree: py_trees.trees.BehaviourTree, max_ticks: int = 500) -> Status:
    for _ in range(max_ticks):
        tree.tick()
        if tree.root.status not in (Status.RUNNING, Status.INVALID):
            return tree.root.status
    raise AssertionError("mission did not finish")


def test_cup_mission_skips_the_wrong_logo_fetches_the_right_cup_and_delivers_it():
    kb = tiny_kb()
    robot = FakeRobot(START)
    robot.put("annas-cup", "Cup", 1, on_top(kb, "table-k1"), logo="stripes")
    robot.put("michaels-cup", "Cup", 1, on_top(kb, "desk-o1"), logo="orbit")
    tree, events = mission(robot, kb)
    assert tick_to_end(tree) == Status.SUCCESS
    attempts = read_board(keys.ATTEMPTS)
    assert [(a.candidate, a.outcome) for a in attempts] == [("cup-k1", "logo mismatch"), ("cup-o1", "found")]
    assert read_board(keys.ROOMS_VISITED) == ["kitchen1", "office1"]
    assert robot.objects["michaels-cup"].position == DELIVERY.put_down and robot.holding() is None
    assert (robot.pose().x, robot.pose().y) == (START.x, START.y)
    # the other person's cup was recorded where it was seen, under the map's name for it
    assert [e["instance"] for e in events.of_kind("observation")] == ["cup-k1", "cup-o1"]
    ranking = [e for e in events.of_kind("decision") if e["decision"] == "ranking"][0]
    assert all("expected_utility" in row for row in ranking["candidates"])


def test_the_mission_tree_ticks_as_py_trees_behaviour_tree_does():
    """MissionTree leaves out py_trees' walk of the whole tree after each tick: every behaviour's status after each
    tick, what a visitor saw during it and the handlers' calls stay the same, with and without a full visitor."""
    def trace(tree_class: type, full_visitor: bool) -> list:
        kb = tiny_kb()
        robot = FakeRobot(START)
        robot.put("michaels-cup", "Cup", 1, on_top(kb, "desk-o1"), logo="orbit")
        tree, _ = mission(robot, kb, tree_class=tree_class)
        snapshot = py_trees.visitors.SnapshotVisitor()
        tree.visitors.append(snapshot)
        if full_visitor:
            tree.visitors.append(py_trees.visitors.DebugVisitor())
        ticks: list = []
        names = {b.id: b.name for b in tree.root.iterate()}
        tree.add_pre_tick_handler(lambda t: ticks.append(("pre", t.count)))
        tree.add_post_tick_handler(lambda t: ticks.append(
            ("post", t.count, [(b.name, b.status) for b in t.root.iterate()],
             sorted((names[k], v.value) for k, v in snapshot.visited.items()))))
        assert tick_to_end(tree) == Status.SUCCESS
        return ticks

    for full in (False, True):
        py_trees_trace = trace(py_trees.trees.BehaviourTree, full)
        assert trace(MissionTree, full) == py_trees_trace and len(py_trees_trace) > 10


def test_object_on_another_floor_is_fetched_by_elevator_both_ways():
    kb = tiny_kb(with_cups=False)
    robot = FakeRobot(START)
    robot.put("sandwich", "Sandwich", 2, on_top(kb, "counter-r2"))
    tree, _ = mission(robot, kb, keys.Task("Sandwich"))
    assert tick_to_end(tree) == Status.SUCCESS
    assert read_board(keys.FOUND_IN) == "restaurant2"
    assert robot.stats().elevator_rides == 2 and robot.pose().floor == START.floor
    assert robot.objects["sandwich"].floor == 1 and robot.objects["sandwich"].position == DELIVERY.put_down


def test_mission_gives_up_after_every_candidate_and_says_what_was_tried():
    kb = tiny_kb()
    robot = FakeRobot(START)
    robot.put("annas-cup", "Cup", 1, on_top(kb, "table-k1"), logo="stripes")
    tree, events = mission(robot, kb)
    assert tick_to_end(tree) == Status.FAILURE
    attempts = read_board(keys.ATTEMPTS)
    strategies = [a.strategy for a in attempts]
    assert strategies[:2] == ["known-instances"] * 2 and set(strategies[2:]) == {"commonsense"}
    searched = [a.candidate for a in attempts if a.strategy == "commonsense"]
    # the looks at the known cups' poses searched those views only: commonsense searches every place's top
    assert sorted(searched) == ["counter-k2-south", "counter-r2-south", "desk-o1-south", "table-k1-south"]
    assert all(a.outcome != "found" for a in attempts)
    assert robot.holding() is None and "grasp" not in robot.action_names()
    exhausted = [e for e in events.of_kind("decision") if e["decision"] == "exhausted"]
    assert [e["strategy"] for e in exhausted] == ["known-instances", "commonsense"]


def test_interrupting_the_mission_cancels_the_running_robot_action():
    kb = tiny_kb()
    robot = FakeRobot(START, steps=5)
    tree, events = mission(robot, kb)
    tree.tick()
    assert robot.action_names() == ["navigate_to"] and tree.root.status == Status.RUNNING
    tree.root.stop(Status.INVALID)
    assert robot.cancelled == ["navigate_to"]
    assert events.of_kind("cancelled")[0]["action"] == "navigate_to"
    assert all(b.status == Status.INVALID for b in tree.root.iterate())


def test_grasp_failure_in_the_mission_retries_before_delivering():
    kb = tiny_kb()
    robot = FakeRobot(START)
    robot.put("michaels-cup", "Cup", 1, on_top(kb, "table-k1"), logo="orbit")
    robot.fail_next("grasp", FailureReason.GRASP_FAILED)
    tree, _ = mission(robot, kb)
    assert tick_to_end(tree) == Status.SUCCESS
    names = robot.action_names()
    assert names.count("grasp") == 2 and names[-1] == "place"



def test_a_cup_out_of_any_reach_is_given_up_and_the_search_goes_on_to_the_next_candidate():
    kb = tiny_kb()
    robot = FakeRobot(START)
    robot.put("cup-on-the-deep-counter", "Cup", 1, on_top(kb, "table-k1"), logo="orbit")
    robot.put("michaels-cup", "Cup", 1, on_top(kb, "desk-o1"), logo="orbit")
    robot.out_of_reach(on_top(kb, "table-k1"))
    tree, events = mission(robot, kb)
    assert tick_to_end(tree) == Status.SUCCESS
    attempts = read_board(keys.ATTEMPTS)
    assert [(a.candidate, a.outcome) for a in attempts] == [("cup-k1", "unreachable"), ("cup-o1", "found")]
    assert "find_stance" in attempts[0].detail  # what the stance search said
    assert robot.objects["michaels-cup"].position == DELIVERY.put_down
    assert robot.objects["cup-on-the-deep-counter"].position == on_top(kb, "table-k1")  # never moved
    assert [e["instance"] for e in events.of_kind("decision") if e["decision"] == "given up"] == ["cup-k1"]
    assert read_board(keys.FOUND_IN) == "office1"
