"""Grasp planning: IK for pre-grasp and grasp against a table, failures the tree can react to."""
from __future__ import annotations

import math
import time

import numpy as np
import pytest

from benchmarks.support import benchmark_table, reachable_cup_positions
from executive.drake.grasp_planner import GraspPlanner, HeldShape
from executive.drake.object_classes import TOP, object_class
from executive.contract.results import FailureReason
from knowledge.model import Pose, Size
from knowledge.robot_profile import PR2

TORSO = 0.2
AT_ORIGIN = (0.0, 0.0, 0.0, 0.0)
TABLE = benchmark_table()  # front edge 0.55 m ahead of the base, top at 0.75 m
CUP_ON_TABLE = (0.70, -0.20, 0.815)  # a cup's centre, 6.5 cm above the table top


@pytest.fixture(scope="module")
def planner() -> GraspPlanner:
    return GraspPlanner(seed=3)


def _assert_within_limits(planner: GraspPlanner, configuration, arm: str) -> None:
    lower, upper = planner.arm_limits(arm)
    assert np.all(np.asarray(configuration) >= lower - 1e-6) and np.all(np.asarray(configuration) <= upper + 1e-6)


def test_plans_a_grasp_for_a_cup_on_a_table(planner: GraspPlanner) -> None:
    result = planner.plan(AT_ORIGIN, TORSO, CUP_ON_TABLE, [TABLE])
    assert result.failure is None, result.message
    plan = result.plan
    assert plan.arm == "r" and plan.object_position == CUP_ON_TABLE
    assert len(plan.joint_trajectory) >= 2 and all(len(q) == 7 for q in plan.joint_trajectory)
    for q in plan.joint_trajectory:
        _assert_within_limits(planner, q, "r")
    grasp = planner.tool_position(AT_ORIGIN, TORSO, plan.joint_trajectory[-1])
    assert np.linalg.norm(grasp - CUP_ON_TABLE) < 0.01
    pre = planner.tool_position(AT_ORIGIN, TORSO, plan.joint_trajectory[0])
    assert np.linalg.norm(pre - grasp) == pytest.approx(0.10, abs=0.01)
    assert pre[2] == pytest.approx(grasp[2], abs=0.01)  # a horizontal approach...
    assert np.linalg.norm(pre[:2]) < np.linalg.norm(grasp[:2])  # ...coming from the robot's side


def test_a_cup_three_metres_away_is_unreachable(planner: GraspPlanner) -> None:
    result = planner.plan(AT_ORIGIN, TORSO, (3.0, -0.2, 0.815), [TABLE])
    assert result.plan is None and result.failure is FailureReason.UNREACHABLE
    assert "3.0" in result.message and "shoulder" in result.message


def test_the_table_keeps_the_gripper_out(planner: GraspPlanner) -> None:
    """The same point is reachable without the table and not with it: the clearance constraint works."""
    sunk = (0.70, -0.20, 0.74)  # just below the table top
    assert planner.plan(AT_ORIGIN, TORSO, sunk, []).plan is not None
    blocked = planner.plan(AT_ORIGIN, TORSO, sunk, [TABLE])
    assert blocked.failure is FailureReason.UNREACHABLE and "collision-free" in blocked.message


def test_plans_follow_the_base(planner: GraspPlanner) -> None:
    """A base moved and turned by 90 degrees grasps the cup at the same place relative to it."""
    base = (2.0, 1.0, 0.0, math.pi / 2)
    c, s = math.cos(base[3]), math.sin(base[3])
    x, y, z = CUP_ON_TABLE
    cup = (base[0] + c * x - s * y, base[1] + s * x + c * y, z)
    table_pose = TABLE[0]  # straight ahead of the base, like the cup
    table = (Pose(base[0] + c * table_pose.x, base[1] + s * table_pose.x, table_pose.z, base[3]), TABLE[1])
    result = planner.plan(base, TORSO, cup, [table])
    assert result.plan is not None, result.message
    assert np.linalg.norm(planner.tool_position(base, TORSO, result.plan.joint_trajectory[-1]) - cup) < 0.01


def test_the_left_arm_grasps_on_the_left(planner: GraspPlanner) -> None:
    cup = (0.70, 0.20, 0.815)
    result = planner.plan(AT_ORIGIN, TORSO, cup, [TABLE], arm="l")
    assert result.plan is not None and result.plan.arm == "l", result.message
    _assert_within_limits(planner, result.plan.joint_trajectory[-1], "l")
    assert np.linalg.norm(planner.tool_position(AT_ORIGIN, TORSO, result.plan.joint_trajectory[-1], "l") - cup) < 0.01


def test_most_reachable_cups_get_a_plan(planner: GraspPlanner) -> None:
    positions = reachable_cup_positions(12, seed=7)
    planned = sum(planner.plan(AT_ORIGIN, TORSO, p, [TABLE]).plan is not None for p in positions)
    assert planned >= 11


def test_a_wrong_arm_name_is_refused(planner: GraspPlanner) -> None:
    with pytest.raises(ValueError, match="'x'"):
        planner.plan(AT_ORIGIN, TORSO, CUP_ON_TABLE, [], arm="x")


def test_obstacle_boxes_do_not_leak_between_queries(planner: GraspPlanner) -> None:
    """After a query with a wall in the way, the same cup without the wall plans again."""
    wall = (Pose(0.45, -0.2, 1.0), Size(0.05, 2.0, 2.0))  # between the robot and the cup
    assert planner.plan(AT_ORIGIN, TORSO, CUP_ON_TABLE, [TABLE, wall]).plan is None
    assert planner.plan(AT_ORIGIN, TORSO, CUP_ON_TABLE, [TABLE]).plan is not None


@pytest.mark.shared_data
def test_plans_with_drakes_own_pr2_too(drake_models_path) -> None:
    drakes = GraspPlanner(drake_models=drake_models_path)
    result = drakes.plan(AT_ORIGIN, TORSO, CUP_ON_TABLE, [TABLE])
    assert result.plan is not None, result.message
    assert np.linalg.norm(drakes.tool_position(AT_ORIGIN, TORSO, result.plan.joint_trajectory[-1]) - CUP_ON_TABLE) < 0.01


SHELF_FRONT = 0.45  # a 1.2 m shelf top, its front edge where a place leaves it
SHELF = (Pose(SHELF_FRONT + 0.2, 0.0, 0.6), Size(0.4, 1.2, 1.2))


def test_torso_heights_put_the_shoulder_level_with_the_target_first(planner: GraspPlanner) -> None:
    lo, hi = planner.torso_range
    shoulder_low = planner.shoulder_position(AT_ORIGIN, lo)[2]
    heights = planner.torso_heights(AT_ORIGIN, (0.7, -0.2, shoulder_low + 0.1))
    assert heights[0] == pytest.approx(lo + 0.1)  # level
    first_below = next(k for k, h in enumerate(heights) if h < heights[0])
    assert heights[:first_below] == sorted(heights[:first_below])  # then higher and higher
    assert heights[first_below:] == sorted(heights[first_below:], reverse=True)  # then lower and lower
    assert planner.torso_heights(AT_ORIGIN, (0.7, -0.2, 1.3))[0] == pytest.approx(hi)  # as high as it goes
    assert planner.torso_heights(AT_ORIGIN, (0.7, -0.2, 0.5))[0] == pytest.approx(lo)  # as low as it goes


def test_a_cup_on_a_high_shelf_needs_the_torso_up(planner: GraspPlanner) -> None:
    cup = (SHELF_FRONT + 0.15, -0.19, 1.2 + 0.065)
    assert planner.plan(AT_ORIGIN, planner.torso_range[0], cup, [SHELF]).plan is None
    result = planner.plan_with_torso(AT_ORIGIN, cup, [SHELF])
    assert result.plan is not None, result.message
    assert result.plan.torso == pytest.approx(planner.torso_range[1])
    grasp = planner.tool_position(AT_ORIGIN, result.plan.torso, result.plan.joint_trajectory[-1])
    assert np.linalg.norm(grasp - cup) < 0.01


def test_a_target_beyond_the_stretched_arm_is_refused_without_inverse_kinematics(planner: GraspPlanner) -> None:
    """The bound comes from the model (lift axis to tool frame, the arm stretched): 0.90 m for the PR2."""
    shoulder = planner.shoulder_position(AT_ORIGIN, 0.2)
    just_beyond = (shoulder[0] + 0.1 + 0.91, shoulder[1], shoulder[2])
    started = time.perf_counter()
    result = planner.plan_with_torso(AT_ORIGIN, just_beyond, [])
    assert result.plan is None and "beyond the r arm's reach" in result.message
    assert time.perf_counter() - started < 0.05
    assert planner.reach_shortfall(AT_ORIGIN, 0.2, (shoulder[0] + 0.1 + 0.85, shoulder[1], shoulder[2])) < 0


@pytest.mark.parametrize("arm", ["r", "l"])
@pytest.mark.parametrize("held", [HeldShape(0.045, 0.13), HeldShape(0.09, 0.05)], ids=["cup", "sandwich"])
def test_the_carry_posture_is_over_the_footprint_and_upright(planner: GraspPlanner, arm: str, held: HeldShape) -> None:
    """Found from an arm stretched ahead over a table; the tool (and so the object's axis) ends inside the
    footprint by the object's radius, upright, at any torso height above the base's top."""
    ahead = planner.plan_with_torso(AT_ORIGIN, (0.7, 0.2 if arm == "l" else -0.2, 0.815), [TABLE], arm=arm)
    carry = planner.carry_configuration(arm, held, ahead.plan.joint_trajectory[0])
    assert carry is not None and carry.held_out == 0.0
    for torso in planner.torso_range:
        tool = planner.tool_position(AT_ORIGIN, torso, carry.joints, arm)
        assert abs(tool[0]) <= PR2.footprint.length / 2 - held.radius
        assert abs(tool[1]) <= PR2.footprint.width / 2 - held.radius
        assert tool[2] - held.height / 2 > 0.36  # the base's top (drake_models/pr2/pr2.urdf)


def test_the_torso_stays_put_when_the_shoulder_is_already_a_little_above_the_target(planner: GraspPlanner) -> None:
    lo, _ = planner.torso_range
    shoulder_low = planner.shoulder_position(AT_ORIGIN, lo)[2]
    target = (0.7, -0.2, shoulder_low + 0.05)
    assert planner.torso_heights(AT_ORIGIN, target, current=0.1)[0] == pytest.approx(0.1)  # shoulder 5 cm above
    assert planner.torso_heights(AT_ORIGIN, target, current=0.0)[0] == pytest.approx(0.05)  # below: level it
    assert planner.torso_heights(AT_ORIGIN, (0.7, -0.2, 0.5), current=0.1)[0] == pytest.approx(lo)  # far above


def test_an_object_too_wide_for_the_footprint_is_carried_out_ahead_as_little_as_it_takes(planner: GraspPlanner) -> None:
    """The tray (held from above by its knob) has no posture beside or in front of the torso inside the
    footprint: it is held out ahead, upright, clear of the base's top, reaching past the footprint's front by
    no more than its diameter, on the arm's own side of the base."""
    entry = object_class("Tray")
    held = HeldShape.of(entry)
    ahead = planner.plan_with_torso(AT_ORIGIN, (0.7, -0.2, 0.75 + entry.grasp.height), [TABLE], arm="r", kind=TOP)
    assert ahead.plan is not None, ahead.message
    carry = planner.carry_configuration("r", held, ahead.plan.joint_trajectory[0])
    assert carry is not None and 0.0 < carry.held_out <= 2 * held.radius + planner.settings.clearance
    tool = planner.tool_position(AT_ORIGIN, planner.torso_range[0], carry.joints, "r")
    front = PR2.footprint.length / 2
    assert tool[0] + held.radius <= front + carry.held_out
    assert tool[0] + held.radius > front  # it does stick out: inside there is no room
    assert tool[1] <= 1e-4  # on its own side, to the solver's feasibility tolerance
    assert tool[2] - entry.grasp.height > 0.36  # the tray's bottom over the base's top
    assert tool[0] < front - held.radius / 2  # pulled back against the torso: it sticks out by less than half of it


@pytest.mark.parametrize("arm", ["r", "l"])
@pytest.mark.parametrize("name", ["Bowl-Eating", "Kettle"])
def test_an_object_held_from_above_is_carried_inside_the_footprint_with_the_torso_high_enough(planner: GraspPlanner,
                                                                                             name: str, arm: str):
    """With the hand pointing down, the bowl and the kettle find room beside the torso only with the shoulder
    above its lowest: the posture says from which torso height it holds them clear of the base, and there the
    object stays inside the footprint, upright, above the base's top (it was held out ahead before, and the
    grown outline left no stance to put it down from)."""
    entry = object_class(name)
    held = HeldShape.of(entry)
    ahead = planner.plan_with_torso(AT_ORIGIN, (0.7, 0.2 if arm == "l" else -0.2, 0.75 + entry.grasp.height),
                                    [TABLE], arm=arm, kind=TOP)
    carry = planner.carry_configuration(arm, held, ahead.plan.joint_trajectory[0])
    assert carry is not None and carry.held_out == 0.0
    assert planner.torso_range[0] < carry.min_torso <= planner.torso_range[1]
    tool = planner.tool_position(AT_ORIGIN, carry.min_torso, carry.joints, arm)
    assert abs(tool[0]) <= PR2.footprint.length / 2 - held.radius + 0.01
    assert abs(tool[1]) <= PR2.footprint.width / 2 - held.radius + 0.01
    assert tool[2] - entry.grasp.height > 0.36  # the object's bottom over the base's top


@pytest.mark.parametrize("heading", [0.0, 0.7, math.pi / 2])
def test_a_tray_held_at_its_heading_is_carried_inside_the_footprint(planner: GraspPlanner, heading: float) -> None:
    """Grasped with the hand turned to the heading its detector measured, the tray sits in the hand as the weld
    holds it, so the carry IK sees its 0.30 x 0.22 m box (not the 0.37 m circle round its knob, which fits
    nowhere and was held out ahead below the table's top, leaving no stance to put it down from): the box,
    turned by the wrist, fits in front of the torso, inside the footprint."""
    entry = object_class("Tray")
    held = HeldShape.of(entry, aligned=True)
    assert held.box == pytest.approx((0.30, 0.22))
    ahead = planner.plan_with_torso(AT_ORIGIN, (0.7, -0.2, 0.75 + entry.grasp.height), [TABLE], arm="r", kind=TOP,
                                    heading=heading)
    assert ahead.plan is not None and ahead.plan.heading == heading, ahead.message
    carry = planner.carry_configuration("r", held, ahead.plan.joint_trajectory[0])
    assert carry is not None and carry.held_out == 0.0
    planner.tool_position(AT_ORIGIN, carry.min_torso, carry.joints, "r")  # sets the planner's context
    X_WT = planner.plant.GetFrameByName("r_gripper_tool_frame").CalcPoseInWorld(planner._plant_context)
    length, width = held.box
    corners = np.array([[sx * length / 2, sy * width / 2, sz * held.height / 2]
                        for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]).T
    in_world = (X_WT @ held.in_tool()).multiply(corners)
    assert np.abs(in_world[0]).max() <= PR2.footprint.length / 2 + 1e-3
    assert np.abs(in_world[1]).max() <= PR2.footprint.width / 2 + 1e-3
    assert in_world[2].min() > 0.36  # over the base's top
