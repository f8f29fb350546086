"""A YAML building's container opened and closed in Drake (Robot.open / Robot.close): the test building's drawer unit's
upper drawer, whose handle (0.52 m up) is below the shoulder, so the stance's torso stood on its stop while the hand
held the drawer, and SAP's solver diverged 14 s simulated into the open (executive/drake/world.py
_lift_stops_beyond_travel; the
refrigerator door, the same way at 24.9 s, takes twice as long to open: benchmarks/bench_inspection.py measures it).
Real Drake backend: one robot, shared by the module's tests."""
from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("pydrake")

from tests.drake_helpers import run  # noqa: E402
from executive.contract.robot import ActionState, PlanarPose  # noqa: E402
from executive.drake.opener import OPENING_STEPS  # noqa: E402
from knowledge.maps import load_map  # noqa: E402

pytestmark = pytest.mark.drake

BUILDING = Path(__file__).resolve().parent / "data" / "container_kitchen.yaml"
PART = "drawers-drawer-2"  # the upper drawer


class Trial:
    """The robot at the place to open the drawer from, after opening it and after closing it again."""

    def __init__(self, tmp: Path):
        from executive.drake.robot import DrakeRobot

        semantic_map = load_map(BUILDING)
        inside = next(i for i in semantic_map.insides if i.part == PART)
        stand = inside.places[0].pose
        floor = semantic_map.level(inside.level).floor_number
        self.robot = DrakeRobot.create(semantic_map, [], PlanarPose(floor, stand.x, stand.y, stand.yaw),
                                       output_dir=tmp)
        self.joint = self.robot.sim.world.furniture_joints[PART]
        self.opened = run(self.robot.open(PART))
        self.opened_value = self.joint.GetOnePosition(self.robot.sim.plant_context)
        self.closed = run(self.robot.close(PART))

    @property
    def resolution(self) -> float:
        return float(self.robot.containers.hold(PART).joint.upper) / 2 ** OPENING_STEPS


@pytest.fixture(scope="module")
def trial(tmp_path_factory):
    trial = Trial(tmp_path_factory.mktemp("drawer"))
    yield trial
    trial.robot.release()


def test_the_upper_drawer_opens_as_far_as_the_camera_needs(trial):
    assert trial.opened.state is ActionState.SUCCEEDED, trial.opened.message
    opening = trial.opened.result
    assert abs(opening.value - opening.needed) <= trial.resolution
    assert abs(trial.opened_value - opening.value) < trial.resolution  # the robot's measure is the drawer's
    assert opening.needed > 10 * trial.resolution  # it moved


def test_the_upper_drawer_closes_again(trial):
    assert trial.opened.state is ActionState.SUCCEEDED, trial.opened.message
    assert trial.closed.state is ActionState.SUCCEEDED, trial.closed.message
    assert abs(trial.closed.result.value) <= trial.resolution
    context = trial.robot.sim.plant_context
    assert abs(trial.joint.GetOnePosition(context)) <= trial.resolution
    assert trial.robot.sim.world.detents[PART].holding(context)  # held where it was left


def test_a_shelf_above_the_cameras_sight_does_not_block_its_container(tmp_path):
    """A refrigerator with a board near its top, which no stance's camera looks down onto (its top above the
    camera's reach of sight, as a locker's topmost board): the door still opens as far as the camera needs for the
    shelves it sees, and the look stance shows them. Before, the least coverage over every shelf, 0 at that board,
    made the refrigerator blocked."""
    from executive.drake.robot import DrakeRobot

    text = BUILDING.read_text(encoding="utf-8")
    assert text.count("shelves: [0.6, 1.2]") == 1
    building = tmp_path / "high_shelf_kitchen.yaml"
    building.write_text(text.replace("shelves: [0.6, 1.2]", "shelves: [0.6, 1.2, 1.65]"), encoding="utf-8")
    semantic_map = load_map(building)
    inside = next(i for i in semantic_map.insides if i.part == "fridge-door-1")
    assert len(inside.shelves) == 4
    stand = inside.places[0].pose
    robot = DrakeRobot.create(semantic_map, [], PlanarPose(semantic_map.level(inside.level).floor_number, stand.x,
                                                           stand.y, stand.yaw), output_dir=tmp_path)
    try:
        hold, stances, limit = robot.opener._part("fridge-door-1")
        look, coverage, seen = robot.opener.look_stance(hold, stances, limit)
        assert list(seen) == [True, True, True, False]  # the top board is seen from no stance
        assert coverage > 0.0
        opened = run(robot.open("fridge-door-1"))
        assert opened.state is ActionState.SUCCEEDED, opened.message
        assert opened.result.value >= opened.result.needed - float(hold.joint.upper) / 2 ** OPENING_STEPS
        assert run(robot.close("fridge-door-1")).state is ActionState.SUCCEEDED
    finally:
        robot.release()
