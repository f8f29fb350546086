"""The project's missions end to end against the real Drake backend (slow: marked `drake`, run in CI)."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive.mission.runner import run_mission
from executive.mission.scenario import load_scenario
from tiny_world import clean_blackboard  # noqa: F401

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"

pytestmark = pytest.mark.drake


def perception_images(out: Path) -> list[Path]:
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    return [Path(image) for e in events if e["kind"] == "perception" for image in e["images"]]


def test_cup_mission_finds_michaels_cup_by_its_logo_and_brings_it_back(tmp_path):
    report = run_mission(load_scenario(SCENARIOS / "cup_mission.yaml"), tmp_path, progress=False)
    assert report.success, report.failure
    assert [(a.candidate, a.outcome) for a in report.attempts] == [
        ("cup-f2-kitchen", "logo mismatch"), ("mug-f2-office", "found")]
    assert report.object == "mug-f2-office" and report.found_in == "f2-office-michael"
    assert report.rooms_visited == ["f2-kitchen", "f2-office-michael"]
    assert report.travel_distance > 10.0 and report.elevator_rides == 0
    # Anna's cup, at its known pose, is legible from the first place (the narrow camera's numbers, not a fixed
    # reading distance): one narrow image reads "stripes", the robot records it and goes on; Michael's cup takes
    # one narrow image that reads "orbit".
    images = perception_images(tmp_path)
    assert all(image.is_file() and image.parent == tmp_path / "camera" for image in images)
    events = [json.loads(line) for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    assert [(e["candidate"], e["camera"], e["closer_look"]) for e in events if e["kind"] == "perception"] == [
        ("cup-f2-kitchen", "narrow", False), ("mug-f2-office", "narrow", False)]
    assert [e["logo"] for e in events if e["kind"] == "observation" and e["instance"] == "cup-f2-kitchen"][-1] == \
        "stripes"
    assert json.loads((tmp_path / "report.json").read_text())["success"] is True


def test_sandwich_mission_rides_to_the_restaurant_and_back(tmp_path):
    report = run_mission(load_scenario(SCENARIOS / "sandwich_mission.yaml"), tmp_path, progress=False)
    assert report.success, report.failure
    assert report.rooms_visited[0] == "f3-lab-kitchen" and report.found_in == "f1-restaurant"
    assert report.attempts[-1].candidate == "f1-restaurant-counter-north"
    assert report.elevator_rides == 2
    # Where its wall time went: every stepped activity's physics (the looks' head motions are glided, with the
    # drives' and rides' open stretches), the cameras and the planners timed, adding up to it.
    profile = report.wall_profile
    for component in ("world building", "physics: driving", "physics: riding", "kinematic transit",
                      "physics: grasping", "physics: placing", "rendering", "detection", "view planning",
                      "inverse kinematics", "path planning", "occupancy grids", "tree ticking"):
        assert profile.get(component, 0) > 0, component
    assert sum(profile.values()) == pytest.approx(report.wall_time, abs=0.02)
    assert profile["other"] < 0.05 * report.wall_time


def test_a_sandwich_far_along_the_counter_is_seen_obliquely_and_reached_by_sliding(tmp_path):
    report = run_mission(load_scenario(SCENARIOS / "sandwich_mission_offcentre.yaml"), tmp_path, progress=False)
    assert report.success, report.failure
    assert report.found_in == "f1-restaurant" and report.attempts[-1].candidate == "f1-restaurant-counter-north"


def test_without_known_cups_the_search_falls_back_to_commonsense_and_still_delivers(tmp_path):
    report = run_mission(load_scenario(SCENARIOS / "cup_mission_no_instances.yaml"), tmp_path, progress=False)
    assert report.success, report.failure
    assert report.attempts[0].strategy == "commonsense" and report.found_in == "f2-kitchen"


def test_a_missing_cup_fails_cleanly_after_every_known_candidate(tmp_path):
    report = run_mission(load_scenario(SCENARIOS / "cup_mission_missing.yaml"), tmp_path, progress=False)
    assert not report.success and report.object is None
    assert [a.candidate for a in report.attempts] == ["cup-f2-kitchen", "mug-f2-office", "cup-f3-office"]
    assert json.loads((tmp_path / "report.json").read_text())["success"] is False
