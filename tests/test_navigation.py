"""Driving the simulated base: around walls, and the ways it fails."""
from __future__ import annotations

import math

import pytest

pytest.importorskip("pydrake")
from executive.robot import ActionState, FailureReason, PlanarPose  # noqa: E402
from knowledge.model import MapContents  # noqa: E402
from knowledge.semantic_map import SemanticMap  # noqa: E402
from tests.drake_helpers import make_robot, run  # noqa: E402
from tests.small_building import small_building  # noqa: E402

pytestmark = pytest.mark.drake


def test_base_drives_around_the_wall_between_two_rooms(tmp_path):
    robot = make_robot(tmp_path, PlanarPose(1, 3.0, 5.0, 0.0))
    ys = []
    update = run(robot.navigate_to(PlanarPose(1, 9.0, 5.0, math.pi / 2)), lambda u: ys.append(robot.pose().y))
    assert update.state is ActionState.SUCCEEDED, update.message
    pose = robot.pose()
    assert math.hypot(pose.x - 9.0, pose.y - 5.0) < 0.05 and abs(pose.yaw - math.pi / 2) < 0.05
    assert min(ys) < 3.0  # through the corridor, not through the wall at x = 6
    assert robot.stats().travel_distance > 6.0 + 2 * 2.0


def test_goal_inside_furniture_has_no_path(tmp_path):
    robot = make_robot(tmp_path, PlanarPose(1, 3.0, 5.0, 0.0))
    update = run(robot.navigate_to(PlanarPose(1, 3.0, 7.0, 0.0)))  # the table's centre
    assert update.state is ActionState.FAILED and update.failure is FailureReason.NO_PATH
    assert "no path" in update.message


def test_goal_on_another_floor_is_the_wrong_floor(tmp_path):
    robot = make_robot(tmp_path, PlanarPose(1, 3.0, 5.0, 0.0))
    update = run(robot.navigate_to(PlanarPose(2, 3.0, 5.0, 0.0)))
    assert update.failure is FailureReason.WRONG_FLOOR


def test_furniture_the_map_does_not_know_blocks_the_base(tmp_path):
    robot = make_robot(tmp_path, PlanarPose(1, 3.0, 5.0, 0.0))
    truth = robot.semantic_map.contents
    # the robot's map lacks the table the world has, so it plans straight through it
    robot.semantic_map = SemanticMap(MapContents(truth.name, truth.levels, truth.rooms, truth.elevators, [],
                                                 truth.places, doors=truth.doors), robot.semantic_map.hierarchy)
    update = run(robot.navigate_to(PlanarPose(1, 3.0, 8.5, math.pi / 2)))
    assert update.state is ActionState.FAILED and update.failure is FailureReason.BLOCKED, update.message
    assert robot.pose().y < 6.12  # stopped at the table's edge (y = 6.4), base half-width 0.33


def test_cancel_leaves_the_base_standing(tmp_path):
    robot = make_robot(tmp_path, PlanarPose(1, 1.0, 1.5, 0.0))
    action = robot.navigate_to(PlanarPose(1, 10.0, 1.5, 0.0))
    for _ in range(4):
        action.advance()
    action.cancel()
    stopped = robot.pose()
    robot.sim.advance(3.0)
    assert 1.5 < stopped.x < 9.0 and abs(robot.pose().x - stopped.x) < 0.05
    assert action.advance().state is ActionState.CANCELLED


def test_replay_of_a_drive_is_a_self_contained_page(tmp_path, monkeypatch):
    from executive.drake.robot import DrakeRobot, ViewerUnavailable

    with pytest.raises(ViewerUnavailable, match="DRAKE_ALLOW_NETWORK=meshcat"):
        DrakeRobot.create(small_building(), [], PlanarPose(1, 3.0, 1.5, 0.0), output_dir=tmp_path, meshcat=True)
    monkeypatch.setenv("DRAKE_ALLOW_NETWORK", "meshcat")  # the local viewer only; model downloads stay off
    robot = DrakeRobot.create(small_building(), [], PlanarPose(1, 3.0, 1.5, 0.0), output_dir=tmp_path, meshcat=True)
    assert run(robot.navigate_to(PlanarPose(1, 6.0, 1.5, 0.0))).state is ActionState.SUCCEEDED
    page = robot.save_replay(tmp_path / "replay.html")
    robot.close()
    text = page.read_text()
    assert text.startswith("<!DOCTYPE html>") or "<html" in text[:500]
    assert "animation" in text and len(text) > 100_000  # the recorded frames are embedded
