"""Reaching what was found, in the simulation: stances by IK reachability, the torso, putting down, carrying.

Each test builds the one-room world of tests/reach_world.py with a cup where a place in front of the
furniture cannot reach it (or can only with the torso moved), and runs the mission's own grasp or
put-down subtree against the Drake robot, or asks the robot directly where the mechanism is the robot's.
"""
from __future__ import annotations

import math
import time

import pytest

pytest.importorskip("pydrake")
from executive.contract.robot import ActionState, Detection, PlanarPose  # noqa: E402
from executive.contract.results import FailureReason  # noqa: E402
from executive.contract.world_spec import WorldObject  # noqa: E402
from knowledge.model import ObjectInstance, Pose, Size  # noqa: E402
from knowledge.robot_profile import PR2  # noqa: E402
from tests.drake_helpers import assert_carried_inside_the_footprint, run  # noqa: E402
from tests.reach_world import FURNITURE, facing, reach_kb, reach_world, top  # noqa: E402
from tests.tiny_world import clean_blackboard, set_up, tick_until_done, write_board  # noqa: E402, F401
from trees import blackboard_keys as keys  # noqa: E402
from trees.context import EventRecorder, MissionContext  # noqa: E402
from trees.manipulation import grasp_subtree, put_down_subtree  # noqa: E402

pytestmark = pytest.mark.drake

CUP_SIZE = Size(0.09, 0.09, 0.13)
CUP_MIDDLE = CUP_SIZE.height / 2  # where perception puts a cup's position: its middle


def robot_with_cup(tmp_path, start: PlanarPose, furniture: str, xy: tuple[float, float],
                   object_class: str = "Cup", size: Size = CUP_SIZE, yaw: float = 0.0):
    """The robot at `start` and a cup (or another object, turned by `yaw`) at `xy` on the furniture's top, seen
    there (at its middle, as perception reports it; with its heading where its class's detector measures one)."""
    from executive.drake.object_classes import object_class as registry_entry
    from executive.drake.robot import DrakeRobot

    semantic_map = reach_world()
    surface = top(furniture)
    name = object_class.lower()
    robot = DrakeRobot.create(semantic_map, [WorldObject(name, object_class, (*xy, surface.top), yaw)], start,
                              output_dir=tmp_path)
    seen = (xy[0], xy[1], surface.top + size.height / 2)
    semantic_map.add_object(ObjectInstance(f"{name}-1", (object_class,), size))
    semantic_map.record_observation(f"{name}-1", Pose(*seen), 0.0)
    heading = yaw % math.pi if registry_entry(object_class).grasp.aligned else None
    return robot, keys.SeenObject(f"{name}-1", Detection(object_class, 1.0, seen, yaw=heading))


def run_grasp_subtree(robot, target: keys.SeenObject) -> tuple[object, EventRecorder]:
    events = EventRecorder()
    context = MissionContext(robot, reach_kb(robot.semantic_map), events)
    write_board(target=target, arm_failure=None)
    status, _ = tick_until_done(set_up(grasp_subtree(max_base_moves=2), context), max_ticks=600)
    return status, events


@pytest.mark.parametrize("beyond_edge", [0.45, 0.6, 0.7])
def test_a_cup_deep_on_a_table_is_grasped_from_the_side_that_reaches_it(tmp_path, beyond_edge):
    """From the place in front, 0.6 and 0.7 m beyond the front edge are out of reach (0.2 and 0.1 m from
    the far edge): the robot goes round to the far side, which is free, and grasps from there."""
    (x, y), (_, width, _) = FURNITURE["table"]
    front = y - width / 2
    robot, target = robot_with_cup(tmp_path, facing("table"), "table", (x, front + beyond_edge))
    status, events = run_grasp_subtree(robot, target)
    assert status.name == "SUCCESS" and robot.holding() == "cup-1"
    stances = [e for e in events.of_kind("decision") if e["decision"] == "stance"]
    if beyond_edge > 0.5:
        assert len(stances) == 1 and stances[0]["goal"]["y"] > y + width / 2  # beyond the far edge
        assert stances[0]["goal"]["yaw"] == pytest.approx(-math.pi / 2)  # facing the table
    assert_carried_inside_the_footprint(robot)


def test_a_cup_at_a_far_corner_is_grasped(tmp_path):
    (x, y), (depth, width, _) = FURNITURE["table"]
    corner = (x + depth / 2 - 0.06, y + width / 2 - 0.06)
    robot, target = robot_with_cup(tmp_path, facing("table"), "table", corner)
    status, events = run_grasp_subtree(robot, target)
    assert status.name == "SUCCESS" and robot.holding() == "cup-1"
    assert [e["decision"] for e in events.of_kind("decision")] == ["stance", "grasped"]


def test_a_sandwich_is_grasped_by_its_upper_part_where_the_palm_clears_the_top(tmp_path):
    """A sandwich is lower (5 cm) than the palm: perception reports its middle, 2.5 cm above the top, and a
    side grasp there puts the palm into the table (the IK then finds a grasp only slowly, tilted, or not at
    all). The plan holds it higher, with the palm clear of the top, and the grasp takes it."""
    from executive.drake.grasp_planner import GraspSettings
    from executive.drake.object_models import SANDWICH

    (x, y), (_, width, _) = FURNITURE["bench"]
    size = Size(SANDWICH.leg, SANDWICH.leg, SANDWICH.thickness)
    robot, target = robot_with_cup(tmp_path, facing("bench"), "bench", (x, y - width / 2 + 0.2), "Sandwich", size)
    planned = run(robot.plan_grasp(target.detection))
    assert planned.state is ActionState.SUCCEEDED, planned.message
    palm_bottom = planned.result.object_position[2] - PR2.arm.palm_height / 2
    assert palm_bottom >= top("bench").top + GraspSettings().clearance - 1e-9
    assert palm_bottom < top("bench").top + SANDWICH.thickness  # the fingers still hold it
    assert run(robot.grasp(planned.result, "sandwich-1")).state is ActionState.SUCCEEDED
    assert robot.holding() == "sandwich-1"
    assert_carried_inside_the_footprint(robot, "sandwich")


def test_an_object_at_a_top_s_end_by_a_wall_is_grasped_with_the_arm_clear_of_the_wall(tmp_path):
    """A sandwich 0.23 m from the west wall at the console's end (Wren Cottage's hall, sweep sample 38): the
    arm planned without the walls bent its elbow out through the wall, the simulation stopped it there and
    the fingers closed 0.3 m from the sandwich. The planner now has the map's walls near the target."""
    from executive.drake.object_models import SANDWICH

    size = Size(SANDWICH.leg, SANDWICH.leg, SANDWICH.thickness)
    robot, target = robot_with_cup(tmp_path, facing("console"), "console", (0.23, 3.0), "Sandwich", size)
    planned = run(robot.plan_grasp(target.detection))
    assert planned.state is ActionState.SUCCEEDED, planned.message
    grasped = run(robot.grasp(planned.result, "sandwich-1"))
    assert grasped.state is ActionState.SUCCEEDED, grasped.message
    assert robot.holding() == "sandwich-1" and robot.sim.robot_wall_contacts() == []


def test_after_a_failed_grasp_the_arm_is_tucked_and_the_robot_fits_its_footprint(tmp_path):
    """Nothing where the detection said (the object is elsewhere): the fingers close on nothing, and the
    arm backs out and tucks, so that the robot can drive on with its bare footprint (an arm left out over
    the top made every later drive 'no path')."""
    (x, y), (_, width, _) = FURNITURE["table"]
    robot, _ = robot_with_cup(tmp_path, facing("table"), "table", (x + 0.5, y))
    ghost = Detection("Cup", 1.0, (x, y - width / 2 + 0.15, top("table").top + CUP_MIDDLE))
    planned = run(robot.plan_grasp(ghost))
    assert planned.state is ActionState.SUCCEEDED, planned.message
    grasped = run(robot.grasp(planned.result, "cup-1"))
    assert grasped.failure is FailureReason.GRASP_FAILED and "nothing between the fingers" in grasped.message
    assert robot.holding() is None
    assert robot.base.outline() == PR2.footprint


def test_a_cup_at_the_back_of_a_counter_against_the_wall_is_unreachable_at_once(tmp_path):
    (x, y), (_, width, _) = FURNITURE["counter"]
    robot, target = robot_with_cup(tmp_path, facing("counter"), "counter", (x, y + width / 2 - 0.06))
    planned = run(robot.plan_grasp(target.detection))
    assert planned.failure is FailureReason.UNREACHABLE
    started = time.perf_counter()
    stance = run(robot.find_stance(target.detection.position, top("counter")))
    assert time.perf_counter() - started < 1.0
    assert stance.failure is FailureReason.UNREACHABLE
    assert "no stance reaches" in stance.message and "counter" in stance.message
    assert "south: beyond the arm's reach" in stance.message  # each side says why
    assert robot.stats().travel_distance == 0.0


@pytest.mark.parametrize("furniture, torso", [("shelf", PR2.arm.torso_travel[1]), ("bench", PR2.arm.torso_travel[0])])
def test_the_torso_goes_up_for_a_high_shelf_and_down_for_a_low_bench(tmp_path, furniture, torso):
    """Shelf top 1.2 m: the shoulder cannot come level, so the torso goes all the way up; bench top
    0.45 m: all the way down (the shoulder as near the cup's height as it gets)."""
    (x, y), _ = FURNITURE[furniture]
    robot, target = robot_with_cup(tmp_path, facing(furniture), furniture, (x, y))
    planned = run(robot.plan_grasp(target.detection))
    assert planned.state is ActionState.SUCCEEDED, planned.message
    assert planned.result.torso == pytest.approx(torso, abs=1e-3)
    started = robot.sim.time
    assert run(robot.grasp(planned.result, "cup-1")).state is ActionState.SUCCEEDED
    assert robot.sim.joint_position("torso_lift_joint") == pytest.approx(torso, abs=0.01)
    assert robot.sim.time - started >= abs(torso - 0.1) / 0.013  # no faster than the lift's speed limit
    assert_carried_inside_the_footprint(robot)


def test_the_default_put_down_on_a_deep_table_lands_on_the_table_within_reach(tmp_path):
    """Delivered to a 1.4 m deep table without a point: not its centre (0.7 m in, out of reach), but the
    free point nearest the robot, near the front edge."""
    (x, y), (depth, width, height) = FURNITURE["table"]
    robot, target = robot_with_cup(tmp_path, facing("table"), "table", (x, y - width / 2 + 0.15))
    assert run_grasp_subtree(robot, target)[0].name == "SUCCESS"
    deep = top("deep-table")
    stand = facing("deep-table")
    assert run(robot.navigate_to(stand)).state is ActionState.SUCCEEDED
    events = EventRecorder()
    context = MissionContext(robot, reach_kb(robot.semantic_map), events)
    write_board(delivery=keys.Delivery(stand, deep), target=target, arm_failure=None)
    status, _ = tick_until_done(set_up(put_down_subtree(), context), max_ticks=600)
    assert status.name == "SUCCESS" and robot.holding() is None
    robot.sim.advance(1.0)  # let go and tucked: the cup stands by itself
    cup = robot.sim.world.objects["cup"].EvalPoseInWorld(robot.sim.plant_context)
    assert deep.contains(cup.translation()[:2], inset=CUP_SIZE.depth / 2)  # on the top, not over its edge
    assert cup.translation()[2] == pytest.approx(deep.top, abs=0.01) and cup.rotation().matrix()[2, 2] > 0.99
    assert deep.to_local(cup.translation()[:2])[1] < -deep.size[1] / 2 + 0.2  # near the front edge
    assert [e["decision"] for e in events.of_kind("decision")] == ["put-down point", "delivered"]


def test_a_tray_is_grasped_at_its_heading_carried_inside_the_footprint_and_put_down(tmp_path):
    """Issue 10's per-class sweep, Tray: 6 of 20 "put down: no stance reaches ...: no free floor within reach".
    Held by its knob at an unknown heading, the tray was carried as a 0.37 m circle, which fits nowhere over the
    base, so 0.38 m out ahead below a table's top, and no stance facing a table left room for that outline.
    Grasped with the hand turned to its measured heading, it is a 0.30 x 0.22 m box in the hand, carried inside
    the footprint (the robot drives with its bare outline) and put down on the deep table, upright."""
    from executive.drake.kitchenware_models import TRAY

    (x, y), (_, width, _) = FURNITURE["table"]
    size = Size(TRAY.length, TRAY.width, TRAY.height)
    robot, target = robot_with_cup(tmp_path, facing("table"), "table", (x, y - width / 2 + 0.2), "Tray", size,
                                   yaw=0.7)
    assert run_grasp_subtree(robot, target)[0].name == "SUCCESS"
    assert robot.holding() == "tray-1"
    assert_carried_inside_the_footprint(robot, "tray", arm_too=False)
    assert robot.base.outline() == PR2.footprint
    deep = top("deep-table")
    stand = facing("deep-table")
    assert run(robot.navigate_to(stand)).state is ActionState.SUCCEEDED
    context = MissionContext(robot, reach_kb(robot.semantic_map), EventRecorder())
    write_board(delivery=keys.Delivery(stand, deep), target=target, arm_failure=None)
    status, _ = tick_until_done(set_up(put_down_subtree(), context), max_ticks=600)
    assert status.name == "SUCCESS" and robot.holding() is None
    robot.sim.advance(1.0)
    tray = robot.sim.world.objects["tray"].EvalPoseInWorld(robot.sim.plant_context)
    assert deep.contains(tray.translation()[:2])
    assert tray.translation()[2] == pytest.approx(deep.top, abs=0.01) and tray.rotation().matrix()[2, 2] > 0.99
