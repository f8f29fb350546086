"""Fetch and deliver in the simulation: see a cup, grasp it, carry it across floors, put it down."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pydrake")
from executive.contract.robot import ActionState, ObjectQuery, PlanarPose  # noqa: E402
from executive.contract.results import FailureReason  # noqa: E402
from executive.contract.world_spec import WorldObject  # noqa: E402
from tests.drake_helpers import assert_carried_inside_the_footprint, make_robot, run, run_in_child  # noqa: E402
from tests.small_building import STOREY, TABLE_TOP  # noqa: E402

pytestmark = pytest.mark.drake

CUP_SPOT = (3.0, 6.6, TABLE_TOP)
IN_FRONT = PlanarPose(1, 3.2, 5.75, math.pi / 2)


def _cup_pose(robot):
    return robot.sim.world.objects["cup-orbit"].EvalPoseInWorld(robot.sim.plant_context)


def test_carried_cup_moves_with_the_robot_across_floors_and_is_put_down(tmp_path):
    robot = make_robot(tmp_path, IN_FRONT, [WorldObject("cup-orbit", "Cup", CUP_SPOT, logo="orbit")])
    seen = run(robot.perceive((3.0, 6.6, 0.8), ObjectQuery("Cup", "orbit")))
    assert seen.state is ActionState.SUCCEEDED and seen.result.detections, seen.message
    detection = seen.result.detections[0]
    assert detection.image_path.is_file() and detection.image_path in robot.stats().camera_images
    planned = run(robot.plan_grasp(detection))
    assert planned.state is ActionState.SUCCEEDED, planned.message
    grasped = run(robot.grasp(planned.result, "the-orbit-cup"))
    assert grasped.state is ActionState.SUCCEEDED, grasped.message
    assert robot.holding() == "the-orbit-cup"

    def tool_to_cup():
        X_WT = robot.sim.plant.GetFrameByName(f"{robot.arm.holding_arm()}_gripper_tool_frame",
                                              robot.sim.world.robot).CalcPoseInWorld(robot.sim.plant_context)
        return (X_WT.inverse() @ _cup_pose(robot)).translation()

    held = tool_to_cup()
    assert_carried_inside_the_footprint(robot, "cup-orbit")
    offsets = []
    assert run(robot.navigate_to(PlanarPose(1, 9.0, 5.0, math.pi / 2)),
               lambda u: offsets.append(tool_to_cup())).state is ActionState.SUCCEEDED
    assert run(robot.use_elevator(2), lambda u: offsets.append(tool_to_cup())).state is ActionState.SUCCEEDED
    assert max(np.linalg.norm(o - held) for o in offsets) < 0.01  # rigidly in the gripper all the way
    cup = _cup_pose(robot).translation()
    assert STOREY + 0.36 < cup[2] < STOREY + 1.5  # up on the second floor, in the hand above the base

    assert run(robot.navigate_to(PlanarPose(2, 3.2, 5.75, math.pi / 2))).state is ActionState.SUCCEEDED
    delivery = (3.0, 6.6, STOREY + TABLE_TOP)
    placed = run(robot.place(delivery))
    assert placed.state is ActionState.SUCCEEDED, placed.message
    assert robot.holding() is None
    assert run(robot.navigate_to(PlanarPose(2, 3.0, 4.5, 0.0))).state is ActionState.SUCCEEDED
    cup = _cup_pose(robot)
    np.testing.assert_allclose(cup.translation(), delivery, atol=0.02)  # standing where it was put
    assert cup.rotation().matrix()[2, 2] > 0.99  # upright
    # the cameras render the floor the robot is on now: the search camera sees the cup where it was put,
    # the narrow one reads its logo
    assert run(robot.navigate_to(PlanarPose(2, 3.2, 5.75, math.pi / 2))).state is ActionState.SUCCEEDED
    seen = run(robot.perceive(tuple(delivery), ObjectQuery("Cup", "orbit"))).result.detections
    assert [d.logo for d in seen] == ["orbit"] and math.dist(seen[0].position[:2], delivery[:2]) < 0.02


def test_grasp_of_an_empty_spot_fails_and_place_needs_something_held(tmp_path):
    robot = make_robot(tmp_path, IN_FRONT, [WorldObject("cup-orbit", "Cup", (2.6, 7.3, TABLE_TOP), logo="orbit")])
    from executive.contract.robot import Detection

    ghost = Detection("Cup", 1.0, (3.0, 6.6, TABLE_TOP + 0.065))  # nothing is there
    planned = run(robot.plan_grasp(ghost))
    assert planned.state is ActionState.SUCCEEDED
    update = run(robot.grasp(planned.result, "ghost"))
    assert update.failure is FailureReason.GRASP_FAILED and robot.holding() is None
    assert run(robot.place((3.0, 6.6, TABLE_TOP))).failure is FailureReason.NOT_HOLDING
    unknown = run(robot.perceive((3.0, 6.6, 0.8), ObjectQuery("Cup", "no-such-logo")))
    assert unknown.failure is FailureReason.INVALID_GOAL and "no-such-logo" in unknown.message


def test_object_out_of_reach_is_unreachable(tmp_path):
    robot = make_robot(tmp_path, IN_FRONT)
    from executive.contract.robot import Detection

    far = Detection("Cup", 1.0, (3.0, 8.9, TABLE_TOP + 0.065))  # 3 m ahead
    update = run(robot.plan_grasp(far))
    assert update.state is ActionState.FAILED and update.failure is FailureReason.UNREACHABLE


def test_drakes_own_pr2_grasps_and_carries_too(tmp_path, drake_models_path):
    """In a process of its own: Drake's PR2 has glTF meshes RenderEngineGl refuses, so that process renders with
    VTK (executive/drake/camera.add_renderer), which cannot share a process with the Gl scenes of other tests."""
    from executive.drake.camera import GL, render_engine

    child = run_in_child(grasp_and_carry_with_drakes_pr2, tmp_path, drake_models_path)
    assert child.returncode == 0, child.stdout + child.stderr
    if render_engine() == GL:
        assert "RenderEngineGl refuses this world" in child.stderr


def grasp_and_carry_with_drakes_pr2(tmp_path: Path, drake_models_path: Path) -> None:
    from executive.drake.robot import DrakeRobot
    from tests.small_building import small_building

    robot = DrakeRobot.create(small_building(), [WorldObject("cup-orbit", "Cup", CUP_SPOT, logo="orbit")], IN_FRONT,
                              output_dir=tmp_path, drake_models=drake_models_path)
    seen = run(robot.perceive((3.0, 6.6, 0.8), ObjectQuery("Cup")))
    assert seen.state is ActionState.SUCCEEDED and seen.result.detections, seen.message
    planned = run(robot.plan_grasp(seen.result.detections[0]))
    assert planned.state is ActionState.SUCCEEDED, planned.message
    assert run(robot.grasp(planned.result, "cup")).state is ActionState.SUCCEEDED
    # Drake's PR2 has a base whose collision hull rises to 0.71 m over the whole footprint: no arm posture
    # folds inside the footprint above it, so the arm holds the cup back over the base's front edge.
    assert_carried_inside_the_footprint(robot, "cup-orbit", arm_too=False)
    assert run(robot.navigate_to(PlanarPose(1, 3.0, 1.5, 0.0))).state is ActionState.SUCCEEDED
    cup = _cup_pose(robot).translation()
    assert math.hypot(cup[0] - 3.0, cup[1] - 1.5) < 1.0 and cup[2] > 0.5  # came along, still in the hand


def test_head_centres_the_camera_on_what_it_is_told_to_look_at(tmp_path):
    from executive.drake.camera import capture

    robot = make_robot(tmp_path, IN_FRONT)
    for target in [(3.0, 6.6, 0.8), (2.5, 7.2, 0.75), (3.6, 6.5, 1.2)]:
        assert run(robot.perceive(target, ObjectQuery("Cup"))).state is ActionState.SUCCEEDED
        frame = capture(robot.sim.search_camera, robot.sim.context)
        p = frame.X_WC.inverse() @ np.array(target)
        u, v, _ = frame.intrinsics.K @ (p / p[2])
        assert abs(u - frame.intrinsics.cx) < 10 and abs(v - frame.intrinsics.cy) < 10, (target, u, v)
    assert len(robot.stats().camera_images) == 3 and all(p.is_file() for p in robot.stats().camera_images)
