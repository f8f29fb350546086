"""Opening and closing containers in Drake (Robot.open / Robot.close, executive/drake/opener.py) on the public KnowRob
kitchens (../shared/data/knowrob/maps, built as the missions build them): a TUM kitchen cupboard door on its hinge
and a CCRL kitchen drawer on its slide, each opened as far as the search camera needs from a stance clear of its
sweep, then closed again. Real Drake backend (slow): one robot per kitchen, shared by its tests."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pydrake")
from conftest import shared_file  # noqa: E402
from executive.contract.robot import ActionState, PlanarPose  # noqa: E402
from executive.drake.opener import OPENING_STEPS  # noqa: E402
from knowledge.maps import load_map  # noqa: E402
from knowledge.opening import _polygon_hits_boxes, motion  # noqa: E402
from knowledge.robot_profile import PR2  # noqa: E402

pytestmark = [pytest.mark.drake, pytest.mark.shared_data]

# kitchen -> (map file, a start on its free floor, the part opened: a door of the TUM kitchen's cupboard7, under the
# counter the cup missions use, and a drawer of the CCRL kitchen's)
KITCHENS = {"tum": ("ias_semantic_map.2014-06.iasIRI.owl", (3.0, 2.5), "door10"),
            "ccrl2": ("ccrl2_semantic_map.2014-06.iasIRI.owl", (-0.4, 1.1), "Door118")}


def _run(action):
    while True:
        update = action.advance()
        if update.state is not ActionState.RUNNING:
            return update


class Trial:
    """A kitchen's robot after opening its part (the update, where the robot stood, the part's pose in the
    simulation) and after closing it again."""

    def __init__(self, tmp: Path, kitchen: str):
        from executive.drake.robot import DrakeRobot

        map_file, start, self.part = KITCHENS[kitchen]
        self.semantic_map = load_map(shared_file("knowrob/maps/" + map_file))
        self.robot = DrakeRobot.create(self.semantic_map, [], PlanarPose(0, *start, 0.0), output_dir=tmp)
        sim = self.robot.sim
        self.joint = sim.world.furniture_joints[self.part]
        self.body = self.joint.child_body()
        self.opened = _run(self.robot.open(self.part))
        self.stood = self.robot.pose()
        self.opened_pose = self.body.EvalPoseInWorld(sim.plant_context)
        self.opened_value = self.joint.GetOnePosition(sim.plant_context)
        self.record_open = dict(self.robot.containers.openings)
        self.closed = _run(self.robot.close(self.part))

    @property
    def hold(self):
        return self.robot.containers.hold(self.part)

    @property
    def resolution(self) -> float:
        return float(self.hold.joint.upper) / 2 ** OPENING_STEPS


@pytest.fixture(scope="module", params=list(KITCHENS))
def trial(request, tmp_path_factory) -> Trial:
    return Trial(tmp_path_factory.mktemp(request.param), request.param)


def _mapped_joint(semantic_map, part):
    for piece in semantic_map.furniture:
        for p in piece.parts:
            if p.name == part:
                return p.joint
        if piece.name == part:
            return piece.joint
    raise KeyError(part)


def test_the_part_opens_on_the_maps_joint_within_its_limits(trial):
    assert trial.opened.state is ActionState.SUCCEEDED, trial.opened.message
    opening = trial.opened.result
    mapped = _mapped_joint(trial.semantic_map, trial.part)
    hold = trial.hold
    assert hold.joint.axis == mapped.axis and hold.joint.origin == mapped.origin
    assert float(hold.joint.lower) <= opening.value <= float(hold.joint.upper)
    assert opening.value > 10 * trial.resolution  # it moved
    # the simulated part stands where the map's joint puts it at the value the robot measured: turned about the
    # map's hinge line, or slid along the map's axis
    expected = hold.part_pose(opening.value)
    np.testing.assert_allclose(trial.opened_pose.translation(), expected.translation(), atol=0.01)
    np.testing.assert_allclose(trial.opened_pose.rotation().matrix(), expected.rotation().matrix(), atol=0.02)
    assert abs(trial.opened_value - opening.value) < trial.resolution  # the robot's measure is the part's
    assert trial.record_open == {trial.part: pytest.approx(opening.value)}


def test_the_opening_is_the_least_that_shows_the_camera_what_the_parts_limit_does(trial):
    opening = trial.opened.result
    assert abs(opening.value - opening.needed) <= trial.resolution
    opener, containers = trial.robot.opener, trial.robot.containers
    inside = containers.inside(trial.part)
    piece = containers.piece_of(trial.part)
    outward = motion(piece, trial.part, trial.semantic_map.hierarchy,
                     others=containers.level_furniture(piece.level)).outward
    stance = opener._opened_from[trial.part]
    full = opener.coverage(inside, outward, stance, float(trial.hold.joint.upper))
    assert full > 0.5
    assert opener.coverage(inside, outward, stance, opening.needed) >= full - 1e-9
    less = opening.needed - 2 * trial.resolution  # opened less, the camera sees less of the inside
    assert opener.coverage(inside, outward, stance, less) < full
    assert opening.needed < float(trial.hold.joint.upper) or trial.hold.kind == "drawer"


def test_the_robot_opens_from_outside_the_parts_sweep(trial):
    opening = trial.opened.result
    piece = trial.robot.containers.piece_of(trial.part)
    move = motion(piece, trial.part, trial.semantic_map.hierarchy, opening.value,
                  others=trial.robot.containers.level_furniture(piece.level))
    half = (PR2.footprint.length / 2, PR2.footprint.width / 2)
    stood = np.array([[trial.stood.x, trial.stood.y, trial.stood.yaw]])
    assert not _polygon_hits_boxes(move.sweep, stood, half)[0]
    assert math.dist((trial.stood.x, trial.stood.y), (opening.look_from.x, opening.look_from.y)) < 0.1


def test_what_the_robot_opened_it_closes_again(trial):
    assert trial.closed.state is ActionState.SUCCEEDED, trial.closed.message
    context = trial.robot.sim.plant_context
    assert abs(trial.joint.GetOnePosition(context)) <= trial.resolution
    assert abs(trial.closed.result.value) <= trial.resolution
    assert trial.joint.is_locked(context)  # held where it was left
    assert trial.robot.containers.open_parts() == [] or \
        abs(trial.robot.containers.opening(trial.part)) <= trial.resolution
