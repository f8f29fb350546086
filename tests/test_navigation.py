"""Driving the simulated base: around walls, and the ways it fails."""
from __future__ import annotations

import math
from typing import Callable

import pytest

pytest.importorskip("pydrake")
from pydrake.systems.framework import EventStatus  # noqa: E402

from executive.drake.actions import GeneratorAction, move_joints  # noqa: E402
from executive.drake.models import ARM_JOINTS  # noqa: E402
from executive.drake.navigation import drive_straight  # noqa: E402
from executive.drake.robot import DrakeRobot  # noqa: E402
from executive.contract.robot import ActionState, PlanarPose  # noqa: E402
from executive.contract.results import FailureReason  # noqa: E402
from knowledge.robot_profile import PR2  # noqa: E402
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


def test_a_goal_overlapping_furniture_is_reached_as_near_as_the_base_fits(tmp_path):
    """A place whose base would overlap the table by 0.23 m (eng2's map has such places by chairs): the robot
    stops in front of it, facing the table, rather than pushing into it until it is blocked."""
    robot = make_robot(tmp_path, PlanarPose(1, 3.0, 5.0, 0.0))
    update = run(robot.navigate_to(PlanarPose(1, 3.0, 6.3, math.pi / 2)))
    assert update.state is ActionState.SUCCEEDED, update.message
    pose = robot.pose()
    assert 5.9 < pose.y < 6.1 and abs(pose.x - 3.0) < 0.06 and abs(pose.yaw - math.pi / 2) < 0.05

def test_goal_on_another_floor_is_the_wrong_floor(tmp_path):
    robot = make_robot(tmp_path, PlanarPose(1, 3.0, 5.0, 0.0))
    update = run(robot.navigate_to(PlanarPose(2, 3.0, 5.0, 0.0)))
    assert update.failure is FailureReason.WRONG_FLOOR


def test_furniture_the_map_does_not_know_blocks_the_base(tmp_path):
    world = make_robot(tmp_path, PlanarPose(1, 3.0, 5.0, 0.0))
    truth = world.semantic_map.contents
    # the robot's map lacks the table the world has, so it plans straight through it
    belief = SemanticMap(MapContents(truth.name, truth.levels, truth.rooms, truth.elevators, [], truth.places,
                                     doors=truth.doors), world.semantic_map.hierarchy)
    robot = DrakeRobot(belief, world.sim, 1, tmp_path)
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


def _touching(robot, name_part: str) -> Callable[[], bool]:
    """Whether the base touches the geometry whose name contains `name_part`, now."""
    plant = robot.sim.plant
    base = plant.GetBodyByName("base_link", robot.sim.world.robot)

    def check() -> bool:
        query = plant.get_geometry_query_input_port().Eval(robot.sim.plant_context)
        for pair in query.ComputePointPairPenetration():
            names = {query.inspector().GetName(pair.id_A), query.inspector().GetName(pair.id_B)}
            bodies = {plant.GetBodyFromFrameId(query.inspector().GetFrameId(g)).index() for g in (pair.id_A, pair.id_B)}
            if base.index() in bodies and any(name_part in n for n in names):
                return True
        return False
    return check


def _every_step(robot, check: Callable[[], bool]) -> list[float]:
    """Run `check` after every simulation step; returns the times it held."""
    hits = []

    def monitor(context):
        if check():
            hits.append(context.get_time())
        return EventStatus.Succeeded()
    robot.sim.simulator.set_monitor(monitor)
    return hits


@pytest.mark.parametrize("width", [0.85, 0.9])
def test_a_room_behind_a_narrow_door_is_reached(tmp_path, width):
    robot = make_robot(tmp_path, PlanarPose(1, 1.0, 1.5, 0.0), semantic_map=small_building(1, door_width=width))
    update = run(robot.navigate_to(PlanarPose(1, 3.0, 5.7, math.pi / 2)))  # the kitchen's place, behind its door
    assert update.state is ActionState.SUCCEEDED, update.message
    pose = robot.pose()
    assert math.hypot(pose.x - 3.0, pose.y - 5.7) < 0.05 and abs(pose.yaw - math.pi / 2) < 0.05


def test_turning_at_a_spot_near_furniture_does_not_touch_it(tmp_path):
    # 0.45 m from the table, as a place stands; the goal faces east, 90 degrees from the table
    robot = make_robot(tmp_path, PlanarPose(1, 3.0, 5.95, math.pi / 2))
    hits = _every_step(robot, _touching(robot, "Table1"))
    update = run(robot.navigate_to(PlanarPose(1, 3.0, 5.95, 0.0)))
    assert update.state is ActionState.SUCCEEDED, update.message
    pose = robot.pose()
    assert math.hypot(pose.x - 3.0, pose.y - 5.95) < 0.05 and abs(pose.yaw) < 0.05
    assert not hits, f"the base touched the table at t = {hits[:3]}"


def test_a_straight_drive_into_a_wall_is_blocked(tmp_path):
    robot = make_robot(tmp_path, PlanarPose(1, 3.0, 5.0, 0.0))
    # straight east from the kitchen into the office: the wall between them stands at x = 6
    update = run(GeneratorAction("drive", drive_straight(robot.sim, (9.0, 5.0, 0.0), robot.base.count_distance)))
    assert update.state is ActionState.FAILED and update.failure is FailureReason.BLOCKED, update.message
    assert "wall" in update.message
    assert robot.pose().x < 6.0 - 0.05 - PR2.footprint.length / 2 + 0.02  # stopped at the wall's face


def test_an_arm_reaching_through_a_wall_is_stopped_and_reported(tmp_path):
    robot = make_robot(tmp_path, PlanarPose(1, 5.3, 5.0, 0.0))  # facing the kitchen's east wall, 0.32 m off
    stretched = {f"r_{name}": 0.0 for name in ARM_JOINTS} | {"r_elbow_flex_joint": -0.15}
    run(GeneratorAction("reach", move_joints(robot.sim, stretched, 2.0)))  # the hand would end 0.25 m into it
    tool = robot.arm.motion.tool_position("r")
    assert tool[0] < 5.95  # held at the wall's face
    assert any(link.startswith("r_") for link in robot.sim.robot_wall_contacts())
