"""The interactive mode's hooks into the mission: a picked location searched first (MissionSpec.first), and the
runner's event listener (what the web server streams). Fake robot, the project's cup scenario."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive.errors import InputError
from executive.mission.runner import run_mission
from executive.mission.scenario import load_scenario
from fake_robot import fake_robot_factory
from tiny_world import clean_blackboard  # noqa: F401
from trees.picked import PICKED

CUP_MISSION = Path(__file__).resolve().parents[1] / "scenarios" / "cup_mission.yaml"


def attempts(report) -> list[tuple[str, str, str]]:
    return [(a.strategy, a.candidate, a.outcome) for a in report.attempts]


def test_a_picked_place_is_searched_before_the_known_instances_and_not_again_after(tmp_path):
    plain = run_mission(load_scenario(CUP_MISSION), tmp_path / "plain", robot_factory=fake_robot_factory,
                        progress=False)
    assert attempts(plain)[0][0] == "known-instances"
    picked = run_mission(load_scenario(CUP_MISSION), tmp_path / "picked", robot_factory=fake_robot_factory,
                         progress=False, first="f1-restaurant-counter-north")
    assert picked.success and picked.first == "f1-restaurant-counter-north"
    assert attempts(picked)[0] == (PICKED, "f1-restaurant-counter-north", "not detected")
    assert [a for a in attempts(picked)[1:] if a[1] == "f1-restaurant-counter-north"] == []
    assert attempts(picked)[-1][1:] == ("mug-f2-office", "found")  # then the usual search, which finds it


def test_a_picked_known_instance_is_visited_first_and_ends_the_search_when_it_is_the_one(tmp_path):
    report = run_mission(load_scenario(CUP_MISSION), tmp_path, robot_factory=fake_robot_factory, progress=False,
                         first="mug-f2-office")
    assert report.success and attempts(report) == [(PICKED, "mug-f2-office", "found")]


def test_a_picked_location_the_map_does_not_hold_is_bad_input_and_nothing_is_written(tmp_path):
    with pytest.raises(InputError, match="unknown location 'f9-nowhere'"):
        run_mission(load_scenario(CUP_MISSION), tmp_path / "out", robot_factory=fake_robot_factory, progress=False,
                    first="f9-nowhere")
    assert not (tmp_path / "out").exists()


def test_the_listener_hears_every_logged_event_in_order_and_progress_records_besides(tmp_path):
    heard: list[dict] = []
    run_mission(load_scenario(CUP_MISSION), tmp_path, robot_factory=fake_robot_factory, progress=False,
                listener=heard.append)
    logged = [json.loads(line) for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    assert [e for e in heard if e["kind"] != "progress"] == json.loads(json.dumps(logged))
    progress = [e for e in heard if e["kind"] == "progress"]
    assert progress and all(p["action"] and "feedback" in p and p["robot"] for p in progress)
    assert not any(e["kind"] == "progress" for e in logged)


def test_a_listener_that_fails_is_dropped_and_the_mission_goes_on(tmp_path):
    calls = []

    def broken(event: dict) -> None:
        calls.append(event)
        raise BrokenPipeError("the server went away")

    report = run_mission(load_scenario(CUP_MISSION), tmp_path, robot_factory=fake_robot_factory, progress=False,
                         listener=broken)
    assert report.success and len(calls) == 1
    assert json.loads((tmp_path / "events.jsonl").read_text().splitlines()[-1])["kind"] == "report"


def test_a_picked_known_instance_that_is_not_the_one_is_not_looked_at_again_by_the_known_instances(tmp_path):
    report = run_mission(load_scenario(CUP_MISSION), tmp_path, robot_factory=fake_robot_factory, progress=False,
                         first="cup-f2-kitchen")  # Anna's cup stands there, not Michael's
    assert report.success and attempts(report)[0][:2] == (PICKED, "cup-f2-kitchen")
    assert [a for a in attempts(report)[1:] if a[1] == "cup-f2-kitchen"] == []
