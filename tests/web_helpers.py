"""Helpers for the web server's tests: an app on a runs directory with a fake robot, robots that wait or crash
(module-level functions: the mission's child process imports them), and waiting for a mission's end."""
from __future__ import annotations

import time
from pathlib import Path

from executive.contract.robot import ActionState, ActionUpdate
from executive.mission.scenario import MissionSetup
from executive.web.app import ServeConfig, create_app
from executive.web.auth import AccessPolicy
from executive.web.missions import WorldSource
from fake_robot import FakeRobot, fake_robot_factory

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
CUP_MISSION = SCENARIOS / "cup_mission.yaml"
RELEASE = "release"  # a file in the runs directory that lets a gated robot go on
HOLD = "hold"  # while this file is in the runs directory, a held robot's drives get nowhere
GATE_TIMEOUT = 60.0


def web_app(runs: Path, robot_factory=fake_robot_factory, scenario: Path = CUP_MISSION,
            access: AccessPolicy | None = None):
    source = WorldSource(scenario, experience=runs / "experience.sqlite")
    return create_app(ServeConfig(source, runs, robot_factory=robot_factory,
                                  access=access or AccessPolicy()))


def gated_robot_factory(setup: MissionSetup, out_dir: Path, meshcat: bool) -> FakeRobot:
    """The fake robot, once the test has created runs/release (the mission stays 'running' until then)."""
    gate = out_dir.parent / RELEASE
    deadline = time.monotonic() + GATE_TIMEOUT
    while not gate.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    return fake_robot_factory(setup, out_dir, meshcat)


def held_robot_factory(setup: MissionSetup, out_dir: Path, meshcat: bool) -> FakeRobot:
    """The fake robot, whose drives stand still (RUNNING, ticked as usual) while runs/hold exists: a mission the
    test can watch running, stop, or queue another behind."""
    robot = fake_robot_factory(setup, out_dir, meshcat)
    hold = out_dir.parent / HOLD
    drive = robot.navigate_to

    def navigate_to(goal):
        action = drive(goal)
        advance = action.advance

        def held() -> ActionUpdate:
            if hold.exists():
                time.sleep(0.05)  # a tick of a simulated drive takes wall time too
                return ActionUpdate(ActionState.RUNNING, 0.0, "held")
            return advance()

        action.advance = held
        return action

    robot.navigate_to = navigate_to
    return robot


def crashing_robot_factory(setup: MissionSetup, out_dir: Path, meshcat: bool) -> FakeRobot:
    raise RuntimeError("the simulator could not be built")


def wait_until_finished(client, mission_id: str, timeout: float = 60.0) -> dict:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        mission = client.get(f"/api/missions/{mission_id}").json()
        if mission["state"] in ("succeeded", "failed", "cancelled"):
            return mission
        time.sleep(0.1)
    raise AssertionError(f"mission {mission_id} still {mission['state']} after {timeout} s")
