"""Opening and closing containers cost time: the utility, every strategy and the `optimal` planner count a
location's inspection cost, so a closed container is searched when its probability is worth its cost."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from executive.cli import main
from knowledge.evaluation import Evaluator, evaluate
from knowledge.insides import inspection_time
from knowledge.opening import inspection_cost
from knowledge.path_cost import RobotLocation
from knowledge.predicates import KnowledgeBase
from knowledge.search_strategies import SearchProblem, expected_cost, plan, route_of
from knowledge.utility import utility

BUILDING = Path(__file__).resolve().parent / "data" / "container_kitchen.yaml"
START = RobotLocation(1, 5.0, 7.0)  # in the hall between the kitchen and the office
CLI_START = ["--map", str(BUILDING), "--robot-floor", "1", "--robot-xy", "5,7"]


@pytest.fixture(scope="module")
def kb():
    return KnowledgeBase.load(BUILDING)


def test_each_inside_costs_its_opening_and_closing_and_nothing_else_does(kb):
    sites, inspection = kb.ranker.sites, kb.ranker.inspection
    insides = {inside.name: inside for inside in kb.map.insides if inside.places}
    assert insides and set(kb.ranker.inspection_times) == set(insides)
    for name, inside in insides.items():
        time = inspection_time(kb.map.entity(inside.container), inside, kb.map.contents, kb.map.hierarchy)
        assert time.open > 0 and time.close > 0 and time.source in ("measured", "derived")
        assert inspection[sites.index[name]] == pytest.approx(inspection_cost(time))
    assert all(inspection[sites.index[place.name]] == 0.0 for place in kb.map.places)


def test_the_search_problem_adds_the_inspection_to_every_leg_that_reaches_an_inside(kb):
    evaluator = Evaluator.build(kb, "Sandwich", START)
    travel = evaluator.ignoring_inspection()
    extra = evaluator.candidates.inspection
    assert extra.any()
    assert np.allclose(evaluator.problem.start_cost, travel.start_cost + extra)
    assert np.allclose(evaluator.problem.cost, travel.cost + extra[np.newaxis, :])
    rows = kb.rank_insides("Sandwich", START)
    assert rows[0].inside == "fridge-door-1-inside"  # the sandwich's container
    for row in rows:
        assert row.utility == pytest.approx(float(utility(row.path_cost + row.inspection_cost)))
        assert row.expected_utility == pytest.approx(row.probability * row.utility)


def test_a_container_is_opened_first_only_when_its_probability_is_worth_its_cost():
    # two places as near as each other, equally likely; opening the first costs 4 m: it is searched second
    problem = SearchProblem(("cupboard", "table"), np.array([2.0, 2.0]), np.array([[0.0, 1.0], [1.0, 0.0]]),
                            np.array([0.5, 0.5]), np.array([0.5, 0.5]), ("kitchen", "kitchen"))
    inspected = SearchProblem(problem.places, problem.start_cost + [4.0, 0.0],
                              problem.cost + np.array([[4.0, 0.0]]), problem.belief, problem.room_probability,
                              problem.rooms)
    assert plan("optimal", inspected).order.tolist() == [1, 0]
    blind = plan("optimal", problem).order  # a planner ignoring the cost may open it first: it pays for it
    assert route_of("optimal", blind, inspected).expected_cost >= plan("optimal", inspected).expected_cost
    # ... but a cupboard that holds the object nine times in ten is opened first all the same
    likely = SearchProblem(inspected.places, inspected.start_cost, inspected.cost, np.array([0.9, 0.1]),
                           np.array([0.9, 0.1]), inspected.rooms)
    assert plan("optimal", likely).order.tolist() == [0, 1]
    assert expected_cost(likely, np.array([0, 1])) < expected_cost(likely, np.array([1, 0]))


def test_planning_with_the_inspection_costs_is_never_worse_than_ignoring_them(kb):
    for concept in ("Sandwich", "Cup", "Pen"):
        evaluator = Evaluator.build(kb, concept, START)
        truth = evaluator.problem.belief
        counted = evaluate(evaluator, truth, ["optimal", "paper-eu"], 200)
        ignored = evaluate(evaluator, truth, ["optimal", "paper-eu"], 200, plan_inspection=False)
        assert ignored.inspection == "ignored"
        best = {r.strategy: r.expected_cost for r in counted.results}
        blind = {r.strategy: r.expected_cost for r in ignored.results}
        assert best["optimal"] <= blind["optimal"] + 1e-9
        assert best["optimal"] <= best["paper-eu"] + 1e-9


def test_eval_names_the_insides_and_the_choice(capsys):
    assert main(["eval", "--object", "Sandwich", *CLI_START, "--trials", "50", "--strategies", "optimal",
                 "--inspection", "ignored"]) == 0
    out = capsys.readouterr().out
    assert "5 of them containers' insides" in out and "ignored in planning" in out


def test_without_containers_the_choice_changes_nothing(capsys):
    annex = str(Path(__file__).resolve().parent / "data" / "heron_annex.yaml")  # a building without doors or drawers
    args = ["eval", "--map", annex, "--object", "Cup", "--robot-floor", "1", "--robot-xy", "2.5,9.0", "--trials",
            "100", "--strategies", "optimal,nearest", "--format", "json", "--workers", "1"]
    assert main(args) == 0
    counted = json.loads(capsys.readouterr().out)
    assert main([*args, "--inspection", "ignored"]) == 0
    assert json.loads(capsys.readouterr().out) == counted
    assert main(["rank", "--map", annex, "--object", "cup", "--robot-floor", "1", "--robot-xy", "2.5,9.0",
                 "--insides", "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out) == []


def test_a_simulated_trial_drawn_inside_a_container_is_refused_clearly(kb):
    from executive.batch.sim_eval import trial_scenario
    from knowledge.evaluation import EvaluationError

    evaluator = Evaluator.build(kb, "Sandwich", START)
    with pytest.raises(EvaluationError, match="'fridge-door-1-inside' is inside fridge: the simulated trials put"):
        trial_scenario(evaluator, "fridge-door-1-inside", "optimal", "t", None, None)
    assert "'on': counter" in trial_scenario(evaluator, "counter-north", "optimal", "t", None, None)


def test_inspection_times_are_worked_out_only_when_an_inside_is_weighed_and_then_once(monkeypatch):
    import knowledge.insides as insides_module
    from knowledge.ranking import Ranker

    calls = []
    eager = insides_module.searched_insides_times
    monkeypatch.setattr(insides_module, "searched_insides_times", lambda *args: calls.append(args) or eager(*args))
    kb = KnowledgeBase.load(BUILDING)
    places = kb.rank_places("Sandwich", START)
    assert places and not calls  # ranking the places needs no stance search per door or drawer
    rows = kb.rank_insides("Sandwich", START)
    assert len(calls) == 1
    kb.rank_insides("Cup", START)
    Ranker(kb.map, kb.location_model, kb.cost_model, inspection_times=kb.ranker.inspection_times).rank_insides("Cup", START)
    assert len(calls) == 1  # once per map and robot, shared with the rankers built over it
    # the same figures as worked out eagerly
    worked_out = eager(kb.map.contents, kb.map.hierarchy)
    assert rows == Ranker(kb.map, kb.location_model, kb.cost_model, inspection_times=worked_out).rank_insides("Sandwich", START)
    assert dict(kb.ranker.inspection_times) == worked_out


def test_the_simulations_measured_times_are_what_a_container_costs_and_derived_ones_stand_in_for_the_rest(tmp_path):
    """knowledge/data/inspection_times.json (benchmarks/bench_inspection.py) is the robot profile's measured table: a
    kind it has takes its figures (the most specific class: a refrigerator's door its own, any other door the
    container's), a kind it lacks the time derived from the joints' speed limits; a broken file is an error naming it."""
    from dataclasses import replace

    from knowledge.opening import inspection, motion
    from knowledge.robot_profile import INSPECTION_FILE, INSPECTION_MEASURED, PR2, load_inspection_times

    assert INSPECTION_FILE.exists() and INSPECTION_MEASURED == load_inspection_times(INSPECTION_FILE)
    shipped = json.loads(INSPECTION_FILE.read_text(encoding="utf-8"))
    assert {(row["class"], row["kind"]) for row in shipped["measured"]} >= {("ContainerArtifact", "door"),
                                                                            ("ContainerArtifact", "drawer")}
    table = tmp_path / "times.json"
    table.write_text(json.dumps({"provenance": "test", "measured": [
        {"class": "ContainerArtifact", "kind": "door", "open_s": 30.0, "close_s": 20.0},
        {"class": "Refrigerator", "kind": "door", "open_s": 50.0, "close_s": 40.0}]}), encoding="utf-8")
    robot = replace(PR2, inspection=load_inspection_times(table))
    kb = KnowledgeBase.load(BUILDING)
    for name, expected in (("cupboard", (30.0, 20.0)), ("fridge", (50.0, 40.0)), ("drawers", None)):
        piece = kb.map.entity(name)
        move = motion(piece, piece.parts[-1].name, kb.map.hierarchy)
        time = inspection(piece, move, None, kb.map.hierarchy, robot)
        if expected is None:
            assert time.source == "derived"  # no drawer in the table
        else:
            assert time.source == "measured" and (time.open, time.close) == expected
    # the knowledge base's costs are the shipped table's: the refrigerator's door, not measured on its own, takes the
    # container door's figure, the drawer unit's drawers the drawer's
    measured = {(row["class"], row["kind"]): (row["open_s"], row["close_s"]) for row in shipped["measured"]}
    times = kb.ranker.inspection_times
    for inside in (i for i in kb.map.insides if i.places):
        kind = measured.get(("Refrigerator", inside.kind)) if inside.container == "fridge" else None
        assert (times[inside.name].open, times[inside.name].close) == (kind or measured[("ContainerArtifact", inside.kind)])
        assert times[inside.name].source == "measured"
    table.write_text("{not json", encoding="utf-8")
    with pytest.raises(ValueError, match=str(table)):
        load_inspection_times(table)
