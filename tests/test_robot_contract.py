"""One contract, two robots: the same behaviour-level checks against the fake robot the tree tests use
(tests/fake_robot.py) and the Drake robot, so that the fake cannot drift from the real one. What the Robot
interface (executive/contract/robot.py) promises: where navigate_to leaves the base and how it fails; what
perceive reports of a furniture top; plan_grasp within and beyond reach; find_stance; place with nothing
held; cancel; and that an action's final update stays final.

Both robots stand in the small building's kitchen in front of its table, a cup on the table."""
from __future__ import annotations

import math
from pathlib import Path

import pytest

from executive.contract.results import FailureReason
from executive.contract.robot import (MERGE_RADIUS, ActionState, ActionUpdate, Detection, GraspPlan, ObjectQuery,
                                      PerceptionResult, PlanarPose, Robot, RobotAction, Surface)
from executive.contract.world_spec import WorldObject
from fake_robot import FakeRobot
from knowledge.robot_profile import PR2
from tests.small_building import TABLE_TOP, small_building

START = PlanarPose(1, 3.2, 5.75, math.pi / 2)  # the kitchen, facing the table
CUP = WorldObject("cup", "Cup", (3.0, 6.6, TABLE_TOP), logo="orbit")  # on the table, 20 cm in from its edge
TABLE = Surface.from_furniture(next(f for f in small_building().furniture if f.name == "Table1"))
FREE_GOAL = PlanarPose(1, 3.0, 4.5, 0.0)  # free floor in the kitchen
MAX_SLICES = 400


def fake_robot(tmp_path: Path) -> FakeRobot:
    robot = FakeRobot(START, image_dir=tmp_path / "camera")
    robot.put(CUP.name, CUP.object_class, START.floor, CUP.position, CUP.logo)
    return robot


def drake_robot(tmp_path: Path) -> Robot:
    pytest.importorskip("pydrake")
    from tests.drake_helpers import make_robot

    return make_robot(tmp_path, START, [CUP])


@pytest.fixture(params=[pytest.param(fake_robot, id="fake"), pytest.param(drake_robot, id="drake",
                                                                           marks=pytest.mark.drake)])
def robot(request, tmp_path) -> Robot:
    return request.param(tmp_path)


def run(action: RobotAction) -> ActionUpdate:
    for _ in range(MAX_SLICES):
        update = action.advance()
        if update.state is not ActionState.RUNNING:
            return update
    raise AssertionError(f"{action.name} still running after {MAX_SLICES} slices")


def test_navigate_to_free_floor_arrives_and_counts_the_distance(robot):
    before = robot.stats()
    update = run(robot.navigate_to(FREE_GOAL))
    assert update.state is ActionState.SUCCEEDED, update.message
    pose, after = robot.pose(), robot.stats()
    assert pose.floor == FREE_GOAL.floor and math.hypot(pose.x - FREE_GOAL.x, pose.y - FREE_GOAL.y) < 0.1
    assert abs(math.remainder(pose.yaw - FREE_GOAL.yaw, math.tau)) < 0.1
    assert after.travel_distance - before.travel_distance >= math.hypot(FREE_GOAL.x - START.x,
                                                                        FREE_GOAL.y - START.y) - 0.1
    assert after.sim_time > before.sim_time


def test_navigate_to_another_floor_fails_wrong_floor_and_stays(robot):
    update = run(robot.navigate_to(PlanarPose(2, FREE_GOAL.x, FREE_GOAL.y)))
    assert update.state is ActionState.FAILED and update.failure is FailureReason.WRONG_FLOOR
    assert robot.pose().floor == START.floor and math.hypot(robot.pose().x - START.x, robot.pose().y - START.y) < 0.05


def test_a_cancelled_action_stays_cancelled_and_the_base_stands_still(robot):
    action = robot.navigate_to(FREE_GOAL)
    assert action.advance().state is ActionState.RUNNING
    action.cancel()
    final = action.advance()
    assert final.state is ActionState.CANCELLED and action.advance() == final
    here = robot.pose()
    run(robot.navigate_to(PlanarPose(START.floor, here.x, here.y, here.yaw)))  # time passes where it stands
    there = robot.pose()
    assert math.hypot(there.x - here.x, there.y - here.y) < 0.05


def test_perceive_a_top_reports_the_object_on_it_once_with_its_view(robot):
    update = run(robot.perceive(TABLE, ObjectQuery("Cup")))
    assert update.state is ActionState.SUCCEEDED, update.message
    result: PerceptionResult = update.result
    cups = [d for d in result.detections if d.object_class == "Cup"]
    assert len(cups) == 1 and math.dist(cups[0].position[:2], CUP.position[:2]) < 0.05
    seen_in_views = [v.position for view in result.views for v in view.detections]
    assert all(any(math.dist(d.position, p) <= MERGE_RADIUS for p in seen_in_views) for d in result.detections)


def test_perceive_for_a_class_that_is_not_there_succeeds_with_nothing(robot):
    update = run(robot.perceive(TABLE, ObjectQuery("Sandwich")))
    assert update.state is ActionState.SUCCEEDED and update.result.detections == ()
    assert update.result.complete  # nothing found: every planned look was taken


def test_plan_grasp_within_reach_plans_and_beyond_reach_is_unreachable(robot):
    seen = run(robot.perceive(TABLE, ObjectQuery("Cup"))).result.detections[0]
    update = run(robot.plan_grasp(seen))
    assert update.state is ActionState.SUCCEEDED, update.message
    plan: GraspPlan = update.result
    assert plan.arm in ("r", "l") and len(plan.joint_trajectory) >= 2
    assert math.dist(plan.object_position[:2], seen.position[:2]) < 0.05
    far = Detection("Cup", 1.0, (seen.position[0] + 2.5, seen.position[1] + 2.0, seen.position[2]))
    beyond = run(robot.plan_grasp(far))
    assert beyond.state is ActionState.FAILED and beyond.failure is FailureReason.UNREACHABLE


def test_find_stance_answers_a_pose_on_this_floor_within_reach_of_the_target(robot):
    seen = run(robot.perceive(TABLE, ObjectQuery("Cup"))).result.detections[0]  # a detection's position, as promised
    update = run(robot.find_stance(seen.position, TABLE, "Cup"))
    assert update.state is ActionState.SUCCEEDED, update.message
    stance: PlanarPose = update.result
    assert stance.floor == START.floor
    assert math.hypot(stance.x - CUP.position[0], stance.y - CUP.position[1]) <= PR2.footprint.length / 2 + PR2.arm.reach


def test_place_with_nothing_held_fails_not_holding(robot):
    update = run(robot.place(CUP.position, TABLE))
    assert update.state is ActionState.FAILED and update.failure is FailureReason.NOT_HOLDING
    assert robot.holding() is None
