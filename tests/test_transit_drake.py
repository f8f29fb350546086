"""Kinematic transit (executive/drake/transit.py): a drive set along its reference ends where the stepped one ends,
with the same travel and simulated time, carries what the gripper holds, and hands over to the solver before
anything is touched."""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pydrake")
from executive.contract.results import FailureReason  # noqa: E402
from executive.contract.robot import ActionState, PlanarPose  # noqa: E402
from executive.contract.world_spec import WorldObject  # noqa: E402
from executive.drake.actions import GeneratorAction  # noqa: E402
from executive.drake.navigation import GOAL_TOLERANCE, drive_straight  # noqa: E402
from executive.drake.robot import DrakeRobot  # noqa: E402
from executive.drake.settings import FAITHFUL, KINEMATIC, with_transit  # noqa: E402
from executive.drake.world import held_in_tool  # noqa: E402
from knowledge.robot_profile import PR2  # noqa: E402
from tests.drake_helpers import run  # noqa: E402
from tests.small_building import small_building  # noqa: E402

pytestmark = pytest.mark.drake

START = PlanarPose(1, 3.0, 5.0, 0.0)  # in the kitchen, west of the wall at x = 6 that parts it from the office
HELD = "cup"


def _robot(directory, transit: str) -> DrakeRobot:
    robot = DrakeRobot.create(small_building(), [WorldObject(HELD, "Cup", (1.0, 1.0, 0.0))], START,
                              output_dir=directory, settings=with_transit(transit))
    _hold(robot, "r")
    return robot


def _hold(robot: DrakeRobot, arm: str) -> None:
    """Put the cup where the gripper's weld holds it, at rest, and switch the weld on (what a grasp ends with)."""
    sim = robot.sim
    plant, context = sim.plant, sim.plant_context
    X_WT = plant.GetFrameByName(f"{arm}_gripper_tool_frame", sim.world.robot).CalcPoseInWorld(context)
    plant.SetFreeBodyPose(context, sim.world.objects[HELD], X_WT @ held_in_tool(sim.world.object_specs[HELD]))
    plant.SetConstraintActiveStatus(context, sim.world.welds[(HELD, arm)], True)


def _cup_in_tool(robot: DrakeRobot) -> np.ndarray:
    plant, context = robot.sim.plant, robot.sim.plant_context
    X_WT = plant.GetFrameByName("r_gripper_tool_frame", robot.sim.world.robot).CalcPoseInWorld(context)
    return (X_WT.inverse() @ robot.sim.world.objects[HELD].EvalPoseInWorld(context)).translation()


@pytest.fixture(scope="module")
def drives(tmp_path_factory):
    """The same drive round the wall, stepped and set along its reference, each holding a cup: (robot, offsets of
    the cup from the tool frame at every slice) per mode."""
    driven = {}
    for transit in (FAITHFUL, KINEMATIC):
        robot = _robot(tmp_path_factory.mktemp(transit), transit)
        held = _cup_in_tool(robot)
        offsets = []
        update = run(robot.navigate_to(PlanarPose(1, 9.0, 5.0, math.pi / 2)),
                     lambda u: offsets.append(np.linalg.norm(_cup_in_tool(robot) - held)))
        assert update.state is ActionState.SUCCEEDED, update.message
        assert robot.holding() is None and robot.sim.held_bodies()  # welded, as a grasp leaves it
        driven[transit] = robot, offsets
    return driven


def test_a_kinematic_drive_ends_where_the_stepped_one_does_and_carries_the_held_cup(drives):
    faithful, _ = drives[FAITHFUL]
    kinematic, offsets = drives[KINEMATIC]
    assert kinematic.sim.glided > 0.5 * kinematic.sim.time and faithful.sim.glided == 0.0  # most of it set, not stepped
    a, b = faithful.pose(), kinematic.pose()
    # both arrivals are the controller's own (the last stretch is stepped): within its goal tolerance of each other
    assert math.hypot(a.x - b.x, a.y - b.y) < GOAL_TOLERANCE[0] and abs(a.yaw - b.yaw) < GOAL_TOLERANCE[1]
    assert math.isclose(kinematic.stats().travel_distance, faithful.stats().travel_distance, rel_tol=0.01)
    assert math.isclose(kinematic.sim.time, faithful.sim.time, abs_tol=kinematic.sim.settings.simulator.slice)
    assert max(offsets) < 0.01  # the cup rigidly in the gripper all the way
    plant, context = kinematic.sim.plant, kinematic.sim.plant_context
    assert np.abs(plant.GetVelocities(context, kinematic.sim.world.robot)).max() < 0.05  # arrived at rest


def test_a_kinematic_drive_into_a_wall_is_stepped_before_it_and_blocked(tmp_path):
    robot = _robot(tmp_path, KINEMATIC)
    # straight east into the office: the wall between them stands at x = 6
    update = run(GeneratorAction("drive", drive_straight(robot.sim, (9.0, 5.0, 0.0), robot.base.count_distance)))
    assert update.state is ActionState.FAILED and update.failure is FailureReason.BLOCKED, update.message
    assert "wall" in update.message
    assert robot.sim.glided > 0.0  # set along the reference until the wall came within reach
    assert robot.pose().x < 6.0 - 0.05 - PR2.footprint.length / 2 + 0.02  # stopped at the wall's face, not in it


def test_a_drive_is_stepped_while_something_else_moves_and_set_once_it_is_still(tmp_path):
    """What the glide leaves where it is must be at rest: a cup tossed up on the floor nearby is stepped in its fall."""
    from pydrake.multibody.math import SpatialVelocity

    robot = DrakeRobot.create(small_building(), [WorldObject(HELD, "Cup", (1.0, 1.0, 0.0))], START,
                              output_dir=tmp_path, settings=with_transit(KINEMATIC))
    sim = robot.sim
    sim.advance(sim.settings.simulator.slice)  # standing on the floor
    sim.plant.SetFreeBodySpatialVelocity(sim.plant_context, sim.world.objects[HELD],
                                         SpatialVelocity(np.zeros(3), np.array([0.0, 0.0, 1.0])))
    action = robot.navigate_to(PlanarPose(1, 5.0, 5.0, 0.0))
    assert action.advance().state is ActionState.RUNNING and sim.glided == 0.0  # the cup was in the air
    assert run(action).state is ActionState.SUCCEEDED
    assert sim.glided > 0.0  # set along the reference once the cup lay still


@pytest.mark.parametrize("inertia, gains", [(200.0, (4.0e4, 6.0e3)), (600.0, (2.0e5, 4.0e4)), (200.0, (4.0e4, 1.0e3))])
def test_the_settling_time_is_when_a_pd_axis_has_settled(inertia, gains):
    """The stepped arrival must cover the controller's settling, overdamped (the car) or not: an axis let go 1 m off
    its target is within a few per cent of it at the settling time, and not yet at half of it."""
    from executive.drake.transit import settling_time

    settle = settling_time(inertia, gains)
    kp, kd = gains
    x, v, dt = 1.0, 0.0, 1e-4
    after_half, after = 0.0, 0.0  # the largest errors from half the settling time on, and from the settling time on
    for step in range(int(2 * settle / dt)):
        if step * dt >= settle / 2:
            after_half = max(after_half, abs(x))
        if step * dt >= settle:
            after = max(after, abs(x))
        v += dt * (-kp * x - kd * v) / inertia
        x += dt * v
    assert after < 0.05 < after_half
