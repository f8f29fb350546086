"""Riding the elevator: the car carries the robot to the target floor."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pydrake")
from executive.contract.robot import ActionState, PlanarPose  # noqa: E402
from executive.contract.results import FailureReason  # noqa: E402
from knowledge.building_geometry import Rect  # noqa: E402
from knowledge.maps import load_map  # noqa: E402
from tests.drake_helpers import make_robot, run  # noqa: E402
from tests.small_building import STOREY  # noqa: E402

DATA = Path(__file__).resolve().parent / "data"

pytestmark = pytest.mark.drake


def test_ride_ends_on_the_target_floor_at_its_height(tmp_path):
    robot = make_robot(tmp_path, PlanarPose(1, 8.0, 1.5, 0.0))
    sim = robot.sim
    car = sim.world.cars["Shaft1"]
    panel = np.array([11.95, 1.9, 1.1])
    samples = []

    def record(update):
        tool = robot.arm.motion.tool_position("r")
        samples.append((sim.joint_position("z"), car.joint.get_translation(sim.plant_context),
                        float(np.linalg.norm(tool - panel)), robot.pose()))

    update = run(robot.use_elevator(2), record)
    assert update.state is ActionState.SUCCEEDED, update.message
    assert robot.pose().floor == 2 and robot.stats().elevator_rides == 1
    assert math.isclose(sim.joint_position("z"), STOREY, abs_tol=0.01)
    pose = robot.pose()
    assert pose.x < 12.0  # stepped out of the shaft (x in [12, 14]) into the corridor
    assert min(distance for _, _, distance, _ in samples) < 0.03  # the fingertips touched the call panel
    riding = [(z, car_z) for z, car_z, _, p in samples if 0.2 < z < STOREY - 0.2]
    assert riding and all(abs(z - car_z) < 0.01 for z, car_z in riding)  # on the car, all the way
    assert all(12.0 < p.x < 14.0 and 0.0 < p.y < 2.0 for z, _, _, p in samples if 0.2 < z < STOREY - 0.2)


def test_a_floor_the_shaft_does_not_serve_fails(tmp_path):
    robot = make_robot(tmp_path, PlanarPose(1, 8.0, 1.5, 0.0))
    update = run(robot.use_elevator(5))
    assert update.state is ActionState.FAILED and update.failure is FailureReason.INVALID_GOAL
    assert "floor" in update.message


def test_ride_in_the_imported_eng2_building(tmp_path, eng2_map_path):
    maps = pytest.importorskip("knowledge.maps")
    building = maps.load_map(eng2_map_path)
    seventh = next(l for l in building.levels if l.name.endswith("7f"))
    eighth = next(l for l in building.levels if l.name.endswith("8f"))
    (door,) = building.elevators_on(seventh.name)  # eng2 gives no call panel: one is put beside the door
    robot = make_robot(tmp_path, PlanarPose(seventh.floor_number, door.pose.x + 2.5, door.pose.y, 0.0),
                       semantic_map=building)
    update = run(robot.use_elevator(eighth.floor_number), max_slices=2000)
    assert update.state is ActionState.SUCCEEDED, update.message
    assert robot.pose().floor == eighth.floor_number
    assert math.isclose(robot.sim.joint_position("z"), eighth.pose.z, abs_tol=0.02)


def _ride_watching(robot, to_floor: int, goal: PlanarPose | None = None):
    """Ride, noting every base pose at a slice's end."""
    poses = []
    update = run(robot.use_elevator(to_floor, goal), lambda u: poses.append(robot.pose()), max_slices=600)
    return update, poses


def test_the_car_is_entered_from_the_side_the_map_names(tmp_path):
    # the lift's doors open south onto the hall; east of the shaft (its side nearest the call panel) is nothing
    building = load_map(DATA / "side_door_lift.yaml")
    robot = make_robot(tmp_path, PlanarPose(1, 2.0, 1.5, 0.0), semantic_map=building)
    update, poses = _ride_watching(robot, 2)
    assert update.state is ActionState.SUCCEEDED, update.message
    assert robot.pose().floor == 2 and math.isclose(robot.sim.joint_position("z"), STOREY, abs_tol=0.02)
    shaft = Rect(7.0, 3.0, 9.0, 5.0)
    first_inside = next(k for k, p in enumerate(poses) if shaft.contains(p.x, p.y))
    before = poses[first_inside - 1]
    assert before.y < shaft.y_min and shaft.x_min < before.x < shaft.x_max  # came in through the south side
    assert robot.pose().y < shaft.y_min  # and left through it upstairs


def test_with_two_shafts_the_ride_takes_the_one_it_can_reach(tmp_path):
    # shaft A is the nearer in a straight line, but opens into a closet behind a door too narrow for the base
    building = load_map(DATA / "two_shafts.yaml")
    robot = make_robot(tmp_path, PlanarPose(1, 5.0, 1.5, 0.0), semantic_map=building)
    update, poses = _ride_watching(robot, 2, PlanarPose(2, 14.0, 5.5, math.pi / 2))
    assert update.state is ActionState.SUCCEEDED, update.message
    assert "rode B" in update.message and robot.pose().floor == 2
    assert any(Rect(18.0, 3.0, 20.0, 5.0).contains(p.x, p.y) for p in poses)  # in B's car
