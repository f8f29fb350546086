"""The outcome classes of a mission report (executive/batch/outcomes.py), on reports the runner really wrote: from
Drake missions of the placement sweep (tests/data/reports/, with what happened in each), and from the runner
with the fake robot for the ways a mission stops that Drake runs rarely show (budget, crash, scripted
navigation and elevator failures)."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from executive.batch.outcomes import (BLOCKED, BUDGET, CRASH, DELIVERED, ELEVATOR, NO_PATH, NOT_DETECTED, OUTCOMES,
                                UNREACHABLE, classify)
from executive.contract.results import FailureReason
from executive.mission.runner import run_mission
from executive.mission.scenario import load_scenario
from fake_robot import fake_robot_factory
from tiny_world import clean_blackboard  # noqa: F401

REPORTS = sorted((Path(__file__).parent / "data" / "reports").glob("*.json"))


@pytest.mark.parametrize("path", REPORTS, ids=[p.stem for p in REPORTS])
def test_drake_reports_are_classified(path):
    case = json.loads(path.read_text())
    outcome = classify(case["report"], case["object_places"])
    assert outcome.kind == case["expected"], case["what"]
    assert outcome.kind in OUTCOMES
    assert (outcome.cause == "") == (outcome.kind == DELIVERED)


def test_the_fixtures_cover_the_classes_drake_produced():
    assert {json.loads(p.read_text())["expected"] for p in REPORTS} >= {DELIVERED, NOT_DETECTED, UNREACHABLE, NO_PATH,
                                                                          BLOCKED}


def _case(stem: str) -> dict:
    return json.loads((Path(__file__).parent / "data" / "reports" / f"{stem}.json").read_text())


def test_a_search_fails_for_the_visit_to_where_the_object_was():
    """The same failed search: the object's place could not be reached while others were looked at in vain.
    With the object's places, that visit decides; without, the first place the robot could not get to."""
    report = copy.deepcopy(_case("search-exhausted-not-detected")["report"])
    attempts = report["attempts"] = [{**a, "outcome": "not detected"} for a in report["attempts"]]
    attempts[3] = {**attempts[3], "outcome": "no path", "detail": "no path on level 'f2'"}
    attempts[5] = {**attempts[5], "outcome": "blocked", "detail": "stopped 0.26 rad short"}
    assert classify(report, [attempts[3]["candidate"]]).kind == NO_PATH
    assert classify(report, [attempts[5]["candidate"]]).kind == BLOCKED
    assert classify(report, [attempts[0]["candidate"]]).kind == NOT_DETECTED
    assert classify(report).kind == NO_PATH  # the first visit that never looked
    assert classify(report, ["a place never visited"]).kind == NO_PATH
    assert attempts[3]["candidate"] in classify(report, [attempts[3]["candidate"]]).cause


CUP_ON_THE_KITCHEN_TABLE = "[{name: cup, class: Cup, on: f2-kitchen-table}]"
KITCHEN_TABLE_PLACES = ("f2-kitchen-table-west", "f2-kitchen-table-north")


def _run(tmp_path: Path, extra: str = "", robot_factory=fake_robot_factory, objects: str = CUP_ON_THE_KITCHEN_TABLE):
    """The runner on the default building with a (scripted) fake robot; the cup is on the f2 kitchen table."""
    path = tmp_path / "scenario.yaml"
    path.write_text(f"task: {{object: Cup}}\nstart: {{place: f3-lab-kitchen-table-north}}\n"
                    f"world_objects: {objects}\nremove_instances: all\n{extra}")
    return run_mission(load_scenario(path), tmp_path / "run", robot_factory=robot_factory, progress=False)


def test_a_mission_report_object_is_classified_like_its_json(tmp_path):
    report = _run(tmp_path)
    assert classify(report).kind == DELIVERED == classify(json.loads((tmp_path / "run" / "report.json").read_text())).kind


def _failing(action: str, reason: FailureReason, times: int = 100_000):  # "always", for any search length
    def factory(setup, out_dir, meshcat):
        robot = fake_robot_factory(setup, out_dir, meshcat)
        robot.fail_next(action, reason, times)
        return robot
    return factory


class _Broken(Exception):
    pass


def _crashing(setup, out_dir, meshcat):
    robot = fake_robot_factory(setup, out_dir, meshcat)

    def perceive(look_at, query):
        raise _Broken("the renderer lost its context")
    robot.perceive = perceive
    return robot


@pytest.mark.parametrize("extra, factory, objects, expected, cause", [
    ("budgets: {max_ticks: 5}\n", fake_robot_factory, CUP_ON_THE_KITCHEN_TABLE, BUDGET, "budget exhausted after 5 ticks"),
    ("", _crashing, CUP_ON_THE_KITCHEN_TABLE, CRASH, "_Broken: the renderer lost its context"),
    ("", _failing("navigate_to", FailureReason.BLOCKED), CUP_ON_THE_KITCHEN_TABLE, BLOCKED, "blocked"),
    ("", _failing("use_elevator", FailureReason.ELEVATOR_FAILED), CUP_ON_THE_KITCHEN_TABLE, ELEVATOR,
     "elevator failed"),
    ("", fake_robot_factory, "[]", NOT_DETECTED, "not detected"),
])
def test_runner_reports_are_classified(tmp_path, extra, factory, objects, expected, cause):
    report = _run(tmp_path, extra, factory, objects)
    outcome = classify(report, KITCHEN_TABLE_PLACES)
    assert outcome.kind == expected and cause in outcome.cause, (report.failure, outcome)
