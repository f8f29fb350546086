"""The door the import makes for a bare refrigerator (knowledge.articulation.bare_container_doors) opens in Drake as a
map's own door does: eng2's 7th-floor hitachi-fiesta refrigerator, built as the missions build eng2, opened by the
robot from the place to open it from as far as its camera needs, looked into (a sandwich on its bottom), closed.
Real Drake backend (slow): one robot, shared by the tests."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pydrake")

from conftest import shared_file  # noqa: E402
from tests.drake_helpers import run  # noqa: E402
from executive.contract.robot import ActionState, ContainerInside, ObjectQuery, PlanarPose  # noqa: E402
from executive.contract.world_spec import WorldObject  # noqa: E402
from executive.drake.opener import OPENING_STEPS  # noqa: E402
from knowledge.maps import load_map  # noqa: E402
from knowledge.opening import _polygon_hits_boxes, motion  # noqa: E402
from knowledge.robot_profile import PR2  # noqa: E402

pytestmark = [pytest.mark.drake, pytest.mark.shared_data]

FRIDGE_DOOR = "room73b2-hitachi-fiesta-refrigerator-door"
SLICES = 10_000  # an action's slices before the test gives up on it


class Trial:
    """The robot at the fridge's place to open it from, after opening its door, looking in and closing it."""

    def __init__(self, tmp: Path):
        from executive.drake.robot import DrakeRobot

        self.semantic_map = load_map(shared_file("knowrob/eng2.owl.in"))
        inside = next(i for i in self.semantic_map.insides if i.part == FRIDGE_DOOR)
        floor = inside.shelves[0].pose
        self.sandwich = WorldObject("sandwich", "Sandwich", (floor.x, floor.y, floor.z))
        place = inside.places[0].pose
        level = self.semantic_map.level(inside.level)
        self.robot = DrakeRobot.create(self.semantic_map, [self.sandwich],
                                       PlanarPose(level.floor_number, place.x, place.y, place.yaw), output_dir=tmp)
        sim = self.robot.sim
        self.joint = sim.world.furniture_joints[FRIDGE_DOOR]
        self.while_moving = []  # where the base stood while the door moved
        values = [0.0]

        def watch(update) -> None:
            values.append(self.joint.GetOnePosition(sim.plant_context))
            if abs(values[-1] - values[-2]) > 1e-6:
                self.while_moving.append(self.robot.pose())

        self.opened = run(self.robot.open(FRIDGE_DOOR), watch, max_slices=SLICES)
        self.stood = self.robot.pose()
        self.seen = run(self.robot.perceive(ContainerInside(FRIDGE_DOOR), ObjectQuery("Sandwich")), max_slices=SLICES)
        self.closed = run(self.robot.close(FRIDGE_DOOR), max_slices=SLICES)
        self.hold = self.robot.containers.hold(FRIDGE_DOOR)

    @property
    def resolution(self) -> float:
        return float(self.hold.joint.upper) / 2 ** OPENING_STEPS


@pytest.fixture(scope="module")
def trial(tmp_path_factory) -> Trial:
    return Trial(tmp_path_factory.mktemp("eng2-fridge"))


def test_the_made_door_opens_on_its_hinge_from_outside_its_sweep_as_far_as_the_camera_needs(trial):
    assert trial.opened.state is ActionState.SUCCEEDED, trial.opened.message
    opening = trial.opened.result
    made = next(p for piece in trial.semantic_map.furniture for p in piece.parts if p.name == FRIDGE_DOOR).joint
    assert trial.hold.joint.axis == made.axis and trial.hold.joint.origin == made.origin
    assert abs(opening.value - opening.needed) <= trial.resolution and opening.value > 10 * trial.resolution
    piece = trial.robot.containers.piece_of(FRIDGE_DOOR)
    move = motion(piece, FRIDGE_DOOR, trial.semantic_map.hierarchy, opening.value,
                  others=trial.robot.containers.level_furniture(piece.level))
    stood = np.array([[p.x, p.y, p.yaw] for p in [*trial.while_moving, trial.stood]])
    assert len(trial.while_moving) > 3
    assert not _polygon_hits_boxes(move.sweep, stood, (PR2.footprint.length / 2, PR2.footprint.width / 2)).any()


def test_the_sandwich_inside_is_seen_through_the_opening_and_the_door_is_closed_again(trial):
    assert trial.seen.state is ActionState.SUCCEEDED, trial.seen.message
    (sandwich,) = [d for d in trial.seen.result.detections if d.object_class == "Sandwich"]
    assert np.hypot(sandwich.position[0] - trial.sandwich.position[0],
                    sandwich.position[1] - trial.sandwich.position[1]) < 0.05
    assert trial.closed.state is ActionState.SUCCEEDED, trial.closed.message
    assert abs(trial.joint.GetOnePosition(trial.robot.sim.plant_context)) <= trial.resolution
