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
    assert trial.joint.is_locked(context)  # held where it was left
