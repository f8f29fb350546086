"""Try-in-order strategies: candidate order, fall-through to commonsense, the greedy variant's re-ranking."""
from __future__ import annotations

import math
import threading
import time

import py_trees
import pytest
from py_trees.common import Status

from executive.contract.robot import PlanarPose
from executive.contract.results import FailureReason
from fake_robot import FakeRobot
from tiny_world import (START, clean_blackboard, corridor_kb, on_top, read_board, set_up, tick_until_done,  # noqa: F401
                        tiny_kb, write_board)
from knowledge.evaluation import plan_request
from knowledge.search_strategies import PlanningCancelled
from trees import blackboard_keys as keys
from trees import queries
from trees.context import EventRecorder, MissionContext
from trees.queries import RankCandidates
from trees.strategies import (COMMONSENSE, KNOWN_INSTANCES, REMAINING, UnknownStrategyNameError, search_subtree,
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


@pytest.mark.parametrize("learning", [False, True])
def test_try_in_order_ends_with_the_places_commonsense_never_ranks_nearest_first(tmp_path, learning):
    """A bedroom is a room type the commonsense tuples never name: P = 0, so commonsense never ranks its places,
    and a cup there used to end the search "not found" after the kitchens. Try-in-order then searches the
    remaining places, nearest first from wherever the robot stands (from the kitchen at x = 2: x = -3 is 5 m,
    x = 6 is 4 m, then x = -9). With an experience store the misses recorded on the way teach the model the
    bedroom type (P > 0 by the time commonsense is done): they are still left to search."""
    kb = corridor_kb([2.0], bedrooms=(-3.0, 6.0, -9.0), experience_path=tmp_path / "exp.sqlite" if learning else None)
    robot = FakeRobot(PlanarPose(1, 0.0, 0.0))
    robot.put("cup", "Cup", 1, on_top(kb, "nightstand-2"))
    status, events = run_search(kb, robot, "try-in-order", description=keys.ObjectDescription("Cup"))
    assert status == Status.SUCCESS and read_board(keys.FOUND_IN) == "bedroom-2"
    attempts = read_board(keys.ATTEMPTS)
    assert [(a.strategy, a.candidate) for a in attempts] == [
        (COMMONSENSE, "table-0-south"), (REMAINING, "nightstand-1-south"), (REMAINING, "nightstand-0-south"),
        (REMAINING, "nightstand-2-south")]
    commonsense = [e for e in events.of_kind("decision") if e["decision"] == "ranking" and e["space"] == "places"]
    assert [row["name"] for row in commonsense[0]["candidates"]] == ["table-0-south"]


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


def test_after_a_known_instance_look_at_a_desk_the_commonsense_phase_still_searches_that_desk():
    """The cup was moved along the office desk since the map saw it: the look at its stored pose shows only
    that spot, so the desk's place is not searched yet, and the commonsense phase looks at the whole desk."""
    kb = tiny_kb()
    robot = FakeRobot(START, view_radius=0.2)  # a look at a point shows 0.2 m around it
    robot.put("cup", "Cup", 1, on_top(kb, "desk-o1", dx=0.3), logo="orbit")
    status, _ = run_search(kb, robot, "try-in-order")
    assert status == Status.SUCCESS
    attempts = [(a.strategy, a.candidate, a.outcome) for a in read_board(keys.ATTEMPTS)]
    assert attempts[:2] == [(KNOWN_INSTANCES, "cup-k1", "not detected"), (KNOWN_INSTANCES, "cup-o1", "not detected")]
    assert attempts[-1] == (COMMONSENSE, "desk-o1-south", "found") and read_board(keys.FOUND_IN) == "office1"
    assert read_board(keys.SEARCHED)[-1] == "desk-o1-south"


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


# --- the commonsense strategy's visiting order: any belief-based planner of knowledge/search_strategies.py ---
def typed_corridor_kb(rooms: list[tuple[str, float]]):
    """One floor, one room (with a table and a place south of it) of the given type centred at each x."""
    from knowledge.model import Level, MapContents, Pose, Size
    from knowledge.semantic_map import SemanticMap
    from tiny_world import _hierarchy, _kb, _room_with
    level = Level("L1", 1, Pose(0.0, 0.0, 0.0), Size(80.0, 10.0, 3.0))
    parts = [_room_with(f"room-{i}", (kind,), "L1", 0.0, x, f"table-{i}", "Table") for i, (kind, x) in enumerate(rooms)]
    contents = MapContents("typed-corridor", levels=[level], rooms=[p[0] for p in parts],
                           furniture=[p[1] for p in parts], places=[p[2] for p in parts])
    return _kb(SemanticMap(contents, _hierarchy()), None)


# Offices (P(cup) low) at 2 m and 5 m, kitchens (high) at -6 m and 20 m: EU goes kitchen, kitchen, office,
# office (1, 3, 0, 2); nearest sweeps right then left (0, 2, 1, 3); the expected-cost optimum takes the
# near kitchen first, then the offices on the way to the far kitchen (1, 0, 2, 3).
TYPED = [("OfficeRoom", 2.0), ("Kitchen", -6.0), ("OfficeRoom", 5.0), ("Kitchen", 20.0)]


def run_ordered(order: str | None, greedy: bool = False) -> tuple[Status, EventRecorder]:
    kb = typed_corridor_kb(TYPED)
    robot = FakeRobot(PlanarPose(1, 0.0, 0.0))
    robot.put("cup", "Cup", 1, on_top(kb, "table-3"), logo="orbit")
    events = EventRecorder()
    write_board(description=ORBIT, attempts=[], rooms_visited=[], searched=[], failure=None)
    tree = strategy_subtree(COMMONSENSE, greedy, order)
    status, _ = tick_until_done(set_up(tree, MissionContext(robot, kb, events)), max_ticks=500)
    return status, events


@pytest.mark.parametrize("order, expected", [
    ("paper-eu", ["table-1-south", "table-3-south"]),
    (None, ["table-1-south", "table-3-south"]),
    ("nearest", ["table-0-south", "table-2-south", "table-1-south", "table-3-south"]),
    ("optimal", ["table-1-south", "table-0-south", "table-2-south", "table-3-south"]),
    ("most-probable", ["table-1-south", "table-3-south"]),
])
def test_commonsense_visits_places_in_the_planners_order(order, expected):
    from knowledge.evaluation import plan_visits
    from knowledge.path_cost import RobotLocation
    status, events = run_ordered(order)
    assert status == Status.SUCCESS and visited() == expected
    decisions = [e for e in events.of_kind("decision") if e["decision"] == "search order"]
    if order is None:
        assert not decisions  # no order asked for: the EU ranking as before, nothing new logged
        return
    assert len(decisions) == 1 and decisions[0]["order"] == order
    rows = decisions[0]["candidates"]
    assert [row["name"] for row in rows][:len(expected)] == expected
    assert all(0 < row["belief"] < 1 for row in rows) and math.isclose(sum(r["belief"] for r in rows), 1.0)
    assert all(("expected_utility" in row) == (order == "paper-eu") for row in rows)
    if order in ("nearest", "optimal"):  # the tree's order is the planner's own
        kb = typed_corridor_kb(TYPED)
        planned, _ = plan_visits(kb, "Cup", RobotLocation(1, 0.0, 0.0), order, [p.name for p in kb.map.places])
        assert [v.place for v in planned] == expected


def test_greedy_eu_order_is_the_greedy_flag():
    status, events = run_ordered("greedy-eu")
    assert status == Status.SUCCESS and visited() == ["table-1-south", "table-3-south"]
    assert [e for e in events.of_kind("decision") if e["decision"] == "re-ranked"]


def test_known_instances_ignore_the_order():
    kb = tiny_kb()
    robot = FakeRobot(PlanarPose(1, 0.0, 0.0))
    status_default, _ = run_search(kb, robot, KNOWN_INSTANCES)
    default = visited()
    py_trees.blackboard.Blackboard.clear()
    write_board(description=ORBIT, attempts=[], rooms_visited=[], searched=[], failure=None)
    tree = strategy_subtree(KNOWN_INSTANCES, False, "nearest")
    status, _ = tick_until_done(set_up(tree, MissionContext(FakeRobot(PlanarPose(1, 0.0, 0.0)), tiny_kb(),
                                                            EventRecorder())), max_ticks=500)
    assert status == status_default and visited() == default


def test_unknown_order_in_a_scenario_is_one_line_with_file_line_and_exit_2(tmp_path, capsys):
    from executive.cli import main
    path = tmp_path / "scenario.yaml"
    path.write_text("task: {object: Cup}\nstart: {place: f2-kitchen-counter-north}\nworld_objects: []\n"
                    "order: fastest\n", encoding="utf-8")
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith(f"error: {path}:4:") and "unknown order 'fastest'" in err and "optimal" in err


def test_order_option_reaches_the_tree_report_and_events(tmp_path, monkeypatch):
    import json
    from pathlib import Path
    from executive.mission.runner import run_mission
    from executive.mission.scenario import load_scenario
    from fake_robot import fake_robot_factory
    scenarios = Path(__file__).resolve().parents[1] / "scenarios"
    report = run_mission(load_scenario(scenarios / "sandwich_mission.yaml"), tmp_path, order="optimal",
                         robot_factory=fake_robot_factory, progress=False)
    assert report.success and report.order == "optimal"
    events = [json.loads(line) for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    orders = [e for e in events if e.get("decision") == "search order"]
    assert orders and orders[0]["order"] == "optimal" and orders[0]["expected_cost"] > 0
    assert report.attempts[0].candidate == orders[0]["candidates"][0]["name"]


def test_oracle_order_goes_to_the_true_place_first():
    kb = typed_corridor_kb(TYPED)
    robot = FakeRobot(PlanarPose(1, 0.0, 0.0))
    robot.put("cup", "Cup", 1, on_top(kb, "table-2"), logo="orbit")
    events = EventRecorder()
    write_board(description=ORBIT, attempts=[], rooms_visited=[], searched=[], failure=None)
    tree = strategy_subtree(COMMONSENSE, False, "oracle", truth=("table-2-south",))
    status, _ = tick_until_done(set_up(tree, MissionContext(robot, kb, events)), max_ticks=500)
    assert status == Status.SUCCESS and visited() == ["table-2-south"]
    decision = [e for e in events.of_kind("decision") if e["decision"] == "search order"][0]
    assert decision["order"] == "oracle" and decision["truth"] == ["table-2-south"]


# --- planning outside update(): a planner's order comes from a worker thread ----------------------------
class SlowPlanner:
    """knowledge.evaluation.plan_request in slow motion: `steps` waits of 20 ms, asking between them
    whether the plan was cancelled, before it plans."""

    def __init__(self, steps: int):
        self.steps, self.calls = steps, 0
        self.saw_cancel = threading.Event()

    def __call__(self, request, robot, order, cancelled):
        self.calls += 1
        for _ in range(self.steps):
            if cancelled():
                self.saw_cancel.set()
                raise PlanningCancelled("cancelled")
            time.sleep(0.02)
        return plan_request(request, robot, order, cancelled)


def rank_leaf(order: str) -> tuple[RankCandidates, EventRecorder]:
    events = EventRecorder()
    write_board(search_space=keys.SearchSpace("places", "Cup"), searched=[], candidates=[])
    context = MissionContext(FakeRobot(PlanarPose(1, 0.0, 0.0)), typed_corridor_kb(TYPED), events)
    return set_up(RankCandidates("Rank places", order), context), events


def test_a_slow_planner_leaves_the_ranking_running_for_ticks_and_its_order_arrives(monkeypatch):
    monkeypatch.setattr(queries, "plan_request", SlowPlanner(steps=40))  # 0.8 s, many tick budgets
    leaf, events = rank_leaf("optimal")
    statuses, longest = [], 0.0
    while leaf.status != Status.SUCCESS and len(statuses) < 200:
        started = time.monotonic()
        leaf.tick_once()
        longest = max(longest, time.monotonic() - started)
        statuses.append(leaf.status)
    assert statuses.count(Status.RUNNING) >= 3 and statuses[-1] == Status.SUCCESS
    assert longest < 0.4  # no tick waited for the whole plan
    assert [c.place for c in read_board(keys.CANDIDATES)] == ["table-1-south", "table-0-south", "table-2-south",
                                                              "table-3-south"]
    orders = [e for e in events.of_kind("decision") if e["decision"] == "search order"]
    assert len(orders) == 1 and orders[0]["expected_cost"] > 0


def test_interrupting_the_ranking_cancels_its_plan(monkeypatch):
    slow = SlowPlanner(steps=200)
    monkeypatch.setattr(queries, "plan_request", slow)
    leaf, events = rank_leaf("nearest")
    leaf.tick_once()
    assert leaf.status == Status.RUNNING
    leaf.stop(Status.INVALID)  # what a parent does when it is interrupted
    assert slow.saw_cancel.wait(2.0)
    assert [e["leaf"] for e in events.of_kind("cancelled")] == ["Rank places"]
    assert read_board(keys.CANDIDATES) == [] and not [e for e in events.of_kind("decision")
                                                      if e["decision"] == "search order"]


@pytest.mark.parametrize("order", ["paper-eu", "greedy-eu"])
def test_eu_orders_rank_without_planning(monkeypatch, order):
    monkeypatch.setattr(queries, "plan_request", lambda *args: pytest.fail("an EU order planned a route"))
    status, events = run_ordered(order)
    assert status == Status.SUCCESS and visited() == ["table-1-south", "table-3-south"]
    rows = [e for e in events.of_kind("decision") if e["decision"] == "search order"][0]["candidates"]
    assert math.isclose(sum(row["belief"] for row in rows), 1.0) and all(row["planned_cost"] is None for row in rows)


def test_the_greedy_variant_plans_again_in_the_background_after_each_miss(monkeypatch):
    slow = SlowPlanner(steps=5)  # 0.1 s a plan: longer than a tick's budget
    monkeypatch.setattr(queries, "plan_request", slow)
    status, events = run_ordered("nearest", greedy=True)
    assert status == Status.SUCCESS
    assert visited() == ["table-0-south", "table-2-south", "table-1-south", "table-3-south"]
    assert slow.calls == 4  # the first ranking, then once after each of the three misses
    assert len([e for e in events.of_kind("decision") if e["decision"] == "search order"]) == 4


def test_interrupting_the_greedy_visits_cancels_the_plan_in_the_making(monkeypatch):
    slow = SlowPlanner(steps=0)
    monkeypatch.setattr(queries, "plan_request", slow)
    kb = typed_corridor_kb(TYPED)
    robot = FakeRobot(PlanarPose(1, 0.0, 0.0))
    robot.put("cup", "Cup", 1, on_top(kb, "table-3"), logo="orbit")
    events = EventRecorder()
    write_board(description=ORBIT, attempts=[], rooms_visited=[], searched=[], failure=None)
    tree = set_up(strategy_subtree(COMMONSENSE, True, "nearest"), MissionContext(robot, kb, events))
    visit = next(node for node in tree.iterate() if "visit in order" in node.name)
    for _ in range(500):
        slow.steps = 200 if read_board(keys.ATTEMPTS) else 0  # plans after the first miss take 4 s
        tree.tick_once()
        if visit.feedback_message.startswith("planning the nearest order again"):
            break
    assert visit.status == Status.RUNNING and read_board(keys.ATTEMPTS)
    tree.stop(Status.INVALID)
    assert slow.saw_cancel.wait(2.0)
    assert visit.name in [e["leaf"] for e in events.of_kind("cancelled")]


def test_a_candidate_the_elevator_failed_to_reach_is_tried_again_after_the_others():
    kb = tiny_kb()
    robot = FakeRobot(START)
    robot.put("cup", "Cup", 2, on_top(kb, "counter-k2"))  # upstairs, where the first ride fails (twice: retried)
    robot.fail_next("use_elevator", FailureReason.ELEVATOR_FAILED, times=2)
    status, events = run_search(kb, robot, COMMONSENSE, description=keys.ObjectDescription("Cup"))
    assert status == Status.SUCCESS
    attempts = [(a.candidate, a.outcome) for a in read_board(keys.ATTEMPTS)]
    assert attempts == [("table-k1-south", "not detected"), ("counter-k2-south", "elevator failed"),
                        ("desk-o1-south", "not detected"), ("counter-r2-south", "not detected"),  # the others first
                        ("counter-k2-south", "found")]
    retry = [e for e in events.of_kind("decision") if e["decision"] == "retry later"]
    assert [e["candidate"] for e in retry] == ["counter-k2-south"]


def test_a_candidate_whose_logo_was_legible_from_no_stance_stays_pending_and_is_tried_again():
    """The first visit sees the cup but reads its logo from no stance ("not legible", not "logo mismatch"); the
    place is not searched, and the search comes back to it, this time from a stance that reads the logo."""
    kb = tiny_kb()
    robot = FakeRobot(START)
    robot.logo_range = 0.3  # nearer than the place in front of the table
    robot.put("cup", "Cup", 1, on_top(kb, "table-k1"), logo="orbit")
    robot.fail_next("find_reading_stance", FailureReason.NOT_LEGIBLE)
    status, events = run_search(kb, robot, COMMONSENSE)
    assert status == Status.SUCCESS
    attempts = [(a.candidate, a.outcome) for a in read_board(keys.ATTEMPTS)]
    assert attempts[0] == ("table-k1-south", "not legible") and attempts[-1] == ("table-k1-south", "found")
    assert [e["candidate"] for e in events.of_kind("decision") if e["decision"] == "retry later"] == ["table-k1-south"]


def test_a_candidate_the_elevator_fails_to_reach_twice_is_given_up():
    kb = tiny_kb()
    robot = FakeRobot(START)
    robot.put("cup", "Cup", 2, on_top(kb, "counter-k2"))
    robot.fail_next("use_elevator", FailureReason.ELEVATOR_FAILED, times=100)
    status, _ = run_search(kb, robot, COMMONSENSE, description=keys.ObjectDescription("Cup"))
    assert status == Status.FAILURE
    outcomes = [(a.candidate, a.outcome) for a in read_board(keys.ATTEMPTS)]
    assert outcomes.count(("counter-k2-south", "elevator failed")) == 2  # once more, not for ever
