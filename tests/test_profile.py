"""A mission's wall time by component (executive/contract/profile.py): exclusive timers that add up."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive.contract import profile as profile_module
from executive.contract.profile import (OTHER, RENDERING, SETUP, TREE_TICKING, WORLD, WRITING, WallProfile,
                                        physics, summed)
from executive.mission.runner import run_mission
from executive.mission.scenario import load_scenario
from fake_robot import fake_robot_factory
from tiny_world import clean_blackboard  # noqa: F401

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


class Clock:
    """perf_counter as the test sets it."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture
def clock(monkeypatch) -> Clock:
    clock = Clock()
    monkeypatch.setattr(profile_module.time, "perf_counter", clock)
    return clock


def test_an_inner_timer_pauses_the_outer_so_each_second_counts_once(clock):
    profile = WallProfile()
    with profile.timing(TREE_TICKING):
        clock.now += 1.0
        with profile.timing(physics("driving")):
            clock.now += 5.0
            with profile.timing(RENDERING):
                clock.now += 2.0
            clock.now += 0.5
        clock.now += 0.25
    assert profile.seconds == {TREE_TICKING: 1.25, physics("driving"): 5.5, RENDERING: 2.0}
    assert profile.total() == 8.75  # the 8.75 s that passed, not 1.25 + 7.75 + 2


def test_a_timer_counts_its_time_when_the_block_raises(clock):
    profile = WallProfile()
    with pytest.raises(RuntimeError), profile.timing(WORLD):
        clock.now += 3.0
        raise RuntimeError("the world could not be built")
    assert profile.seconds == {WORLD: 3.0}
    with profile.timing(SETUP):  # and the next timer is not paused by a dead one
        clock.now += 1.0
    assert profile.seconds[SETUP] == 1.0


def test_taking_over_adds_the_seconds_and_refuses_a_running_timer(clock):
    runner, robot = WallProfile({SETUP: 1.0, WORLD: 2.0}), WallProfile({WORLD: 0.5})
    assert robot.take_over(runner) is robot and robot.seconds == {SETUP: 1.0, WORLD: 2.5}
    with runner.timing(WRITING), pytest.raises(AssertionError):
        robot.take_over(runner)


def test_summed_adds_missions_in_the_profile_order():
    total = summed([{WORLD: 1.0, SETUP: 0.5}, {WORLD: 2.0, OTHER: 0.1, "custom": 1.0}])
    assert list(total) == [SETUP, WORLD, OTHER, "custom"] and total[WORLD] == 3.0


def test_a_missions_components_add_up_to_its_wall_time(tmp_path):
    """With the fake robot (no timers of its own): the runner's components and "other" make up the report's
    wall time, in the report and in report.json."""
    report = run_mission(load_scenario(SCENARIOS / "cup_mission.yaml"), tmp_path, robot_factory=fake_robot_factory,
                         progress=False)
    profile = report.wall_profile
    assert {SETUP, WORLD, TREE_TICKING, WRITING, OTHER} <= set(profile)
    assert all(seconds >= 0 for seconds in profile.values())
    assert sum(profile.values()) == pytest.approx(report.wall_time, abs=0.01)
    assert profile[OTHER] < 0.25 * report.wall_time  # the timers cover the mission, not a remainder
    assert json.loads((tmp_path / "report.json").read_text())["wall_profile"] == profile
