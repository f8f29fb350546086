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
from tests.small_building import TABLE_TOP, small_building  # noqa: E402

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


TABLE_OBJECTS = [WorldObject("cup-on-table", "Cup", (3.0, 6.8, TABLE_TOP)),
                 WorldObject("bowl-on-table", "Bowl-Eating", (3.2, 7.2, TABLE_TOP))]


@pytest.fixture(scope="module")
def by_the_table(tmp_path_factory):
    """A robot in the kitchen whose table has a cup and a bowl resting on it, settled (kinematic transit)."""
    robot = DrakeRobot.create(small_building(), TABLE_OBJECTS, START, output_dir=tmp_path_factory.mktemp("table"),
                              settings=with_transit(KINEMATIC))
    robot.sim.advance(1.0)  # the objects come to rest on the table
    return robot


def _every_pair_near(sim, moving, ignored, within: float) -> tuple[dict[str, float], list[str]]:
    """The check as it was, over every pair the scene graph finds within `within`: those between a moving body and
    another with their distances (the answer), and those between two others (what the answer had to drop)."""
    plant = sim.plant
    query = plant.get_geometry_query_input_port().Eval(sim.plant_context)
    inspector = query.inspector()
    counted, resting = {}, []
    for pair in query.ComputeSignedDistancePairwiseClosestPoints(within):
        if pair.id_A in ignored or pair.id_B in ignored:
            continue
        a, b = (plant.GetBodyFromFrameId(inspector.GetFrameId(g)).index() in moving for g in (pair.id_A, pair.id_B))
        names = f"{inspector.GetName(pair.id_A)} - {inspector.GetName(pair.id_B)}"
        if a != b:
            counted[names] = pair.distance
        elif not a:
            resting.append(names)
    return counted, resting


def test_the_clearance_check_finds_what_the_check_of_every_pair_does_with_objects_resting_on_the_table(by_the_table):
    """Near the table with objects on it and near a wall, a drive's check (slabs ignored) and a ride's alike."""
    from executive.drake.transit import CLEARANCE, Clearance

    sim = by_the_table.sim
    plant, context = sim.plant, sim.plant_context
    moving = frozenset(plant.GetBodyIndices(sim.world.robot))
    x, y, theta = (plant.GetJointByName(name, sim.world.robot) for name in ("x", "y", "theta"))
    q0 = plant.GetPositions(context)
    found, dropped = 0, 0
    for ignored in (sim.world.slabs, frozenset()):
        clearance = Clearance.of(sim, moving, ignored)
        for px, py, yaw in [(3.0, 5.0, 0.0), (3.0, 5.9, 0.0), (3.0, 5.95, math.pi / 2), (2.7, 5.97, 0.3),
                            (3.0, 3.2, math.pi / 2), (5.55, 5.0, 0.0), (5.7, 5.0, 0.0)]:
            x.set_translation(context, px)
            y.set_translation(context, py)
            theta.set_angle(context, yaw)
            near, nearest = clearance.check(sim, 1.0)
            counted, resting = _every_pair_near(sim, moving, ignored, CLEARANCE)
            assert sorted(n.rsplit(" ", 2)[0] for n in near) == sorted(counted), (px, py, yaw)
            within_a_metre, _ = _every_pair_near(sim, moving, ignored, 1.0)
            assert nearest == pytest.approx(min(within_a_metre.values(), default=1.0))
            found += bool(counted)
            dropped += bool(resting)
    plant.SetPositions(context, q0)
    assert found >= 4 and dropped == 14  # poses in reach of the table and the wall; the objects' pairs at every one


def test_a_glide_checks_only_where_something_may_be_near_and_stops_where_checking_every_sample_would(by_the_table,
                                                                                                    monkeypatch):
    """Driving east at the wall (x = 6): the stretch stops at the last sample before the first one in the wall's reach,
    found with the check of every pair at every sample; the glide checks a few of them."""
    from executive.drake import transit
    from executive.drake import navigation
    from executive.drake.navigation import ANGULAR_SPEED, LINEAR_SPEED, base_state, schedule_base, straight

    sim = by_the_table.sim
    plant, context = sim.plant, sim.plant_context
    t0, q0, v0 = sim.time, plant.GetPositions(context), plant.GetVelocities(context)
    end = schedule_base(sim, straight(base_state(sim), (9.0, 5.0, 0.0)))
    motion = transit.drive_motion(sim, end, LINEAR_SPEED, ANGULAR_SPEED)
    checks = []
    check = transit.Clearance.check
    monkeypatch.setattr(transit.Clearance, "check", lambda self, s, within: checks.append(within) or check(self, s, within))
    transit.glide(sim, motion, motion.stepped_from)
    stopped = sim.time

    setter = transit._Setter.of(sim, motion)
    samples = transit.sample_times(t0, motion.stepped_from, motion.speed, sim.settings.plant.time_step)
    sim.simulator.get_mutable_context().SetTime(t0)
    plant.SetPositions(context, q0)
    plant.SetVelocities(context, v0)
    last = t0
    for t in samples:
        setter.set_at(sim, t)
        if _every_pair_near(sim, motion.moving, sim.world.slabs, transit.CLEARANCE)[0]:
            break
        last = t
    assert stopped == last and t0 + 2.0 < stopped < samples[-1]  # stopped short of the wall, as every sample's check
    assert len(checks) < len([t for t in samples if t <= stopped]) / 3
    plant.SetPositions(context, q0)  # back where it stood, for the module's other tests
    plant.SetVelocities(context, v0)
    sim.simulator.get_mutable_context().SetTime(t0)
    navigation.stop_base(sim)


REACH_OUT = {"l_shoulder_pan_joint": 0.6, "l_shoulder_lift_joint": -0.2, "l_elbow_flex_joint": -0.6}


def test_an_arm_motion_set_along_its_reference_ends_as_the_stepped_one_and_no_point_outruns_its_speed(drives):
    """The free (left) arm reaching out, as the panel's press does: where it ends and when, stepped and set; the
    held cup's (right) arm is never set; the motion's speed bounds every box corner of the arm all the way."""
    from executive.drake.actions import move_joints
    from executive.drake.transit import joint_motion

    ended = {}
    for transit_mode in (FAITHFUL, KINEMATIC):
        robot, _ = drives[transit_mode]
        sim = robot.sim
        glided = sim.glided
        assert run(GeneratorAction("reach", move_joints(sim, REACH_OUT, 1.5, transit=True))).state \
            is ActionState.SUCCEEDED
        ended[transit_mode] = np.array([sim.joint_position(name) for name in REACH_OUT]), sim.time - glided
        if transit_mode == KINEMATIC:
            assert sim.glided - glided > 0.5  # most of the reach set, not stepped
    (stepped, _), (set_, _) = ended[FAITHFUL], ended[KINEMATIC]
    assert np.abs(stepped - set_).max() < 1e-4 and np.abs(set_ - list(REACH_OUT.values())).max() < 0.01

    robot, _ = drives[KINEMATIC]
    sim = robot.sim
    plant, context = sim.plant, sim.plant_context
    reference = sim.robot_reference
    reference.start_at(sim.time)
    end = reference.append(1.0, {"r_elbow_flex_joint": -1.0})
    assert joint_motion(sim, ["r_elbow_flex_joint"], end) is None  # the right gripper holds the cup
    reference.start_at(sim.time)
    back = {name: -q for name, q in REACH_OUT.items()}
    end = reference.append(1.0, back)
    motion = joint_motion(sim, list(back), end)
    q0 = plant.GetPositions(context)
    arm = [plant.GetBodyByName(f"l_{link}", sim.world.robot) for link in ("upper_arm_link", "forearm_link",
                                                                             "gripper_palm_link")]

    def corners() -> np.ndarray:
        query = plant.get_geometry_query_input_port().Eval(context)
        boxes = [query.ComputeObbInWorld(g) for body in arm for g in plant.GetCollisionGeometriesForBody(body)]
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return np.vstack([(box.pose().multiply((signs * box.half_width()).T)).T for box in boxes if box is not None])

    dt, fastest, previous = 0.01, 0.0, None
    for t in np.arange(sim.time, end, dt):
        for name in back:
            plant.GetJointByName(name, sim.world.robot).set_angle(context, reference.value(t)[reference.index[name]])
        now = corners()
        if previous is not None:
            fastest = max(fastest, float(np.linalg.norm(now - previous, axis=1).max()) / dt)
        previous = now
    plant.SetPositions(context, q0)
    assert fastest <= motion.speed < 5 * fastest  # a bound, and not so loose that it checks every sample


LOOK = {"head_pan_joint": 0.5, "head_tilt_joint": 0.4}  # a look to the left and down, as at a table beside


def test_the_head_pointed_with_its_arrival_set_rests_on_its_target_within_a_pixel_as_the_stepped_one_settles(drives):
    """A look's head motion (executive/drake/head.py): stepped, the PD settles on the targets to within the pixel the
    look waits for; set along its reference with its arrival, the head is at rest on them when the motion ends, no
    slice of it stepped, and stays there (gravity's sag on the tilt below the pixel) while the world steps on."""
    from executive.drake.actions import move_joints
    from executive.drake.camera import NARROW_CAMERA

    pixel = 1.0 / NARROW_CAMERA.intrinsics().fy  # the narrower camera's: the finer tolerance
    ended = {}
    for transit_mode in (FAITHFUL, KINEMATIC):
        robot, _ = drives[transit_mode]
        sim = robot.sim
        start, glided = sim.time, sim.glided
        assert run(GeneratorAction("look", move_joints(sim, LOOK, 0.3, settle=0.05, tolerance=pixel, transit=True,
                                                       glide_arrival=True))).state is ActionState.SUCCEEDED
        ended[transit_mode] = np.array([sim.joint_position(name) for name in LOOK])
        assert np.abs(ended[transit_mode] - list(LOOK.values())).max() < pixel
        if transit_mode == KINEMATIC:
            assert sim.glided - glided == pytest.approx(sim.time - start)  # nothing of it stepped
            assert max(abs(sim.joint_velocity(name)) for name in LOOK) == 0.0
            sim.advance(0.5)
            assert max(abs(sim.joint_position(name) - q) for name, q in LOOK.items()) < pixel
    assert np.abs(ended[FAITHFUL] - ended[KINEMATIC]).max() < pixel
