"""Opening and closing containers in Drake (Robot.open / Robot.close, executive/drake/opener.py) on the public KnowRob
kitchens (../shared/data/knowrob/maps, built as the missions build them): a TUM kitchen cupboard door on its hinge
and a CCRL kitchen drawer on its slide, each opened as far as the search camera needs from a stance clear of its
sweep, looked into (perceive on the inside, a cup standing in it, among a mug and a bowl behind the door), then
closed again. Real Drake backend (slow): one robot per kitchen, shared by its tests."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pydrake")
from pydrake.math import RigidTransform  # noqa: E402

from conftest import shared_file  # noqa: E402
from executive.contract.robot import ActionState, ContainerInside, ObjectQuery, PlanarPose  # noqa: E402
from executive.contract.world_spec import WorldObject  # noqa: E402
from executive.drake.opener import OPENING_STEPS  # noqa: E402
from knowledge.maps import load_map  # noqa: E402
from knowledge.opening import _polygon_hits_boxes, motion  # noqa: E402
from knowledge.robot_profile import PR2  # noqa: E402

pytestmark = [pytest.mark.drake, pytest.mark.shared_data]

# kitchen -> (map file, a start on its free floor, the part opened: a door of the TUM kitchen's cupboard7, under the
# counter the cup missions use, and a drawer of the CCRL kitchen's; what stands inside: (name, class, offset across
# the inside's floor from its middle), the cup among a mug and a bowl behind the door)
KITCHENS = {"tum": ("ias_semantic_map.2014-06.iasIRI.owl", (3.0, 2.5), "door10",
                    (("cup", "Cup", 0.0), ("mug", "DrinkingMug", 0.15), ("bowl", "Bowl-Eating", -0.17))),
            "ccrl2": ("ccrl2_semantic_map.2014-06.iasIRI.owl", (-0.4, 1.1), "Door118", (("cup", "Cup", 0.0),))}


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

        map_file, start, self.part, inside = KITCHENS[kitchen]
        self.semantic_map = load_map(shared_file("knowrob/maps/" + map_file))
        floor = next(i for i in self.semantic_map.insides if i.part == self.part).shelves[0].pose
        across = (-math.sin(floor.yaw), math.cos(floor.yaw))
        self.objects = [WorldObject(name, cls, (floor.x + v * across[0], floor.y + v * across[1], floor.z))
                        for name, cls, v in inside]
        self.robot = DrakeRobot.create(self.semantic_map, self.objects, PlanarPose(0, *start, 0.0), output_dir=tmp)
        sim = self.robot.sim
        self.joint = sim.world.furniture_joints[self.part]
        self.body = self.joint.child_body()
        self.while_moving = []  # where the base stood while the part moved
        action, value = self.robot.open(self.part), 0.0
        while (update := action.advance()).state is ActionState.RUNNING:
            now = self.joint.GetOnePosition(sim.plant_context)
            if abs(now - value) > 1e-6:
                self.while_moving.append(self.robot.pose())
            value = now
        self.opened = update
        self.stood = self.robot.pose()
        self.opened_pose = self.body.EvalPoseInWorld(sim.plant_context)
        self.opened_value = self.joint.GetOnePosition(sim.plant_context)
        self.record_open = dict(self.robot.containers.openings)
        self.seen = _run(self.robot.perceive(ContainerInside(self.part), ObjectQuery("Cup")))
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
    opener = trial.robot.opener
    stance = opening.look_from
    full = opener.coverage(trial.part, stance, float(trial.hold.joint.upper))
    assert full > 0.5
    assert opener.coverage(trial.part, stance, opening.needed) >= full - 1e-9
    less = opening.needed - 2 * trial.resolution  # opened less, the camera sees less of the inside
    assert opener.coverage(trial.part, stance, less) < full
    assert opening.needed < float(trial.hold.joint.upper) or trial.hold.kind == "drawer"


def test_the_robot_opens_from_outside_the_parts_sweep_and_looks_in_from_where_it_said(trial):
    opening = trial.opened.result
    piece = trial.robot.containers.piece_of(trial.part)
    move = motion(piece, trial.part, trial.semantic_map.hierarchy, opening.value,
                  others=trial.robot.containers.level_furniture(piece.level))
    half = (PR2.footprint.length / 2, PR2.footprint.width / 2)
    assert len(trial.while_moving) > 3
    stood = np.array([[p.x, p.y, p.yaw] for p in [*trial.while_moving, trial.stood]])
    assert not _polygon_hits_boxes(move.sweep, stood, half).any()
    assert math.dist((trial.stood.x, trial.stood.y), (opening.look_from.x, opening.look_from.y)) < 0.1


def test_what_the_robot_opened_it_closes_again(trial):
    assert trial.closed.state is ActionState.SUCCEEDED, trial.closed.message
    context = trial.robot.sim.plant_context
    assert abs(trial.joint.GetOnePosition(context)) <= trial.resolution
    assert abs(trial.closed.result.value) <= trial.resolution
    assert trial.robot.sim.world.detents[trial.part].holding(context)  # held where it was left
    assert trial.robot.containers.open_parts() == [] or \
        abs(trial.robot.containers.opening(trial.part)) <= trial.resolution


def test_looking_into_the_opened_part_finds_the_cup_among_what_stands_beside_it(trial):
    assert trial.seen.state is ActionState.SUCCEEDED, trial.seen.message
    detections = trial.seen.result.detections
    cups = [d for d in detections if d.object_class == "Cup"]
    assert len(cups) == 1  # the mug is told from the cup (its own class), the bowl is none
    # where the cup stood, moved as the part moved it (a drawer's tray carries what stands in it)
    moved = trial.hold.part_pose(trial.opened.result.value) @ trial.hold.part_pose(0.0).inverse() \
        if trial.hold.kind == "drawer" else RigidTransform()
    truth = moved.multiply(np.asarray(trial.objects[0].position, dtype=float))
    assert math.dist(cups[0].position[:2], truth[:2]) < 0.03
    assert all(d.object_class in ("Cup", "DrinkingMug") for d in detections)


def test_a_door_one_arm_follows_only_part_way_is_taken_on_from_another_stance_and_closed_in_turn(tmp_path):
    """The TUM kitchen's wall cupboard5 (its inside 1.35 m up): no stance's arm follows door7's handle as far as the
    camera needs (1.3 rad), the furthest one follows to about 1 rad; another stance's arm takes the handle on from there
    to what the camera needs, and closing runs the two holds back in turn (on main the door stayed at 0.995 rad, where
    the look stance showed 39 % of its shelf: sweep sample 13's cup was never seen)."""
    from executive.drake.robot import DrakeRobot

    semantic_map = load_map(shared_file("knowrob/maps/ias_semantic_map.2014-06.iasIRI.owl"))
    inside = next(i for i in semantic_map.insides if i.part == "door7")
    stand = inside.places[0].pose
    robot = DrakeRobot.create(semantic_map, [], PlanarPose(0, stand.x, stand.y, stand.yaw), output_dir=tmp_path)
    try:
        opened = _run(robot.open("door7"))
        assert opened.state is ActionState.SUCCEEDED, opened.message
        opening = opened.result
        resolution = float(robot.containers.hold("door7").joint.upper) / 2 ** OPENING_STEPS
        assert opening.value >= opening.needed - resolution
        holds = robot.opener._opened_with["door7"]
        assert len(holds) >= 2 and len({(h.stance.pose.x, h.stance.pose.y) for h in holds}) == len(holds)
        limit = float(robot.containers.hold("door7").joint.upper)  # it meets nothing (knowledge.opening.free_travel)
        shown = robot.opener.coverage("door7", opening.look_from, opening.value)
        assert shown > 0.0 and shown >= robot.opener.coverage("door7", opening.look_from, limit) - 1e-9
        closed = _run(robot.close("door7"))
        assert closed.state is ActionState.SUCCEEDED, closed.message
        assert abs(robot.containers.opening("door7")) <= resolution
    finally:
        robot.release()


def test_a_cup_taken_out_of_an_open_drawers_tray_is_lifted_over_its_side_and_the_drawer_closes_after(tmp_path):
    """The TUM kitchen's drawer0, an open-topped tray 0.17 m deep: the cup (where sweep sample 23 put it) is taken out
    with the robot beside the drawer, drawn back over the tray's side board towards the base. Lifted only the usual
    5 cm, the cup met the side board, the arm stalled short of its carry posture and the robot drove off with the cup
    held out beside it, into the fronts beside the drawer, where the closing drawer's side met it: drawer0 stuck
    0.18 m out (samples 23 and 27 left it open). Now the lift passes over the board (Carry.lift): the cup is carried
    over the base and the drawer closes with it in the hand."""
    from executive.drake.robot import DrakeRobot

    semantic_map = load_map(shared_file("knowrob/maps/ias_semantic_map.2014-06.iasIRI.owl"))
    inside = next(i for i in semantic_map.insides if i.part == "drawer0")
    floor, stand = inside.shelves[0].pose, inside.places[0].pose
    c, s = math.cos(floor.yaw), math.sin(floor.yaw)
    at = (0.0075, -0.0354)  # sweep sample 23's draw across the tray's floor
    cup = WorldObject("cup", "Cup", (floor.x + c * at[0] - s * at[1], floor.y + s * at[0] + c * at[1], floor.z))
    robot = DrakeRobot.create(semantic_map, [cup], PlanarPose(0, stand.x, stand.y, stand.yaw), output_dir=tmp_path)
    try:
        opened = _run(robot.open("drawer0"))
        assert opened.state is ActionState.SUCCEEDED, opened.message
        seen = _run(robot.perceive(ContainerInside("drawer0"), ObjectQuery("Cup")))
        assert seen.state is ActionState.SUCCEEDED, seen.message
        (detection,) = [d for d in seen.result.detections if d.object_class == "Cup"]
        plan = _run(robot.plan_grasp(detection))
        assert plan.state is ActionState.SUCCEEDED, plan.message
        grasped = _run(robot.grasp(plan.result, "cup"))
        assert grasped.state is ActionState.SUCCEEDED, grasped.message
        sim = robot.sim
        held = sim.world.objects["cup"].EvalPoseInWorld(sim.plant_context).translation()
        pose = robot.pose()
        dx, dy = held[0] - pose.x, held[1] - pose.y
        ahead, aside = dx * math.cos(pose.yaw) + dy * math.sin(pose.yaw), -dx * math.sin(pose.yaw) + dy * math.cos(pose.yaw)
        footprint = PR2.footprint
        assert abs(aside) <= footprint.width / 2 and abs(ahead) <= footprint.length / 2, (ahead, aside)  # over the base
        closed = _run(robot.close("drawer0"))
        assert closed.state is ActionState.SUCCEEDED, closed.message
        resolution = float(robot.containers.hold("drawer0").joint.upper) / 2 ** OPENING_STEPS
        assert abs(robot.containers.opening("drawer0")) <= resolution
        assert robot.holding() == "cup"
    finally:
        robot.release()


@pytest.mark.parametrize("trial", ["tum"], indirect=True)  # the cup among others stands behind the TUM door10
def test_a_cup_taken_out_from_behind_a_door_keeps_clear_of_its_neighbours_and_of_the_base(trial):
    """The TUM cupboard's cup, between a mug 0.15 m to one side and a bowl 0.17 m to the other, taken out with the
    door where the robot opened it to, from the stance the stance search gives (the look stance does not reach).
    Drawn from the grasp to the base's front edge in one joint-space step, it swept along its shelf 3.1 cm from the
    bowl and dipped to 7 mm over the shelf (the bowl, which a cup search does not detect, was knocked 6-8 cm in some
    runs), and at the grasp height, 14.5 cm below the base's top, it was pressed against the base's front, the arm
    short of its carry posture. Now it leaves straight out through the front (Carry.out_through_front), rises over
    the base's top and comes straight to the front edge: its footprint never comes nearer a neighbour than where they
    stood (but for the weld's pull onto the hand), nothing else in the cupboard moves, and the arm folds it over the
    base (without: 5.2 cm nearer the bowl)."""
    from pydrake.systems.framework import EventStatus

    robot, sim = trial.robot, trial.robot.sim
    plant, world = sim.plant, sim.world
    trial.joint.set_angle(sim.plant_context, trial.opened.result.value)  # the door as the robot opened it
    robot.containers.set_opening(trial.part, trial.opened.result.value)
    (cup,) = [d for d in trial.seen.result.detections if d.object_class == "Cup"]
    stance = _run(robot.find_stance(cup.position, object_class="Cup"))
    assert stance.state is ActionState.SUCCEEDED, stance.message
    assert _run(robot.navigate_to(stance.result)).state is ActionState.SUCCEEDED
    plan = _run(robot.plan_grasp(cup))
    assert plan.state is ActionState.SUCCEEDED, plan.message
    ground = {name: world.objects[name].EvalPoseInWorld(sim.plant_context).translation() for name, _, _ in
              KITCHENS["tum"][3]}
    cup_body = world.objects["cup"]
    nearest = {name: math.inf for name in ground if name != "cup"}

    def footprint_gaps(root):  # between the cup's and each neighbour's centre, less where they stood at rest
        at = cup_body.EvalPoseInWorld(plant.GetMyContextFromRoot(root)).translation()
        for name in nearest:
            nearest[name] = min(nearest[name], math.dist(at[:2], ground[name][:2]) - math.dist(ground["cup"][:2],
                                                                                               ground[name][:2]))
        return EventStatus.DidNothing()

    sim.simulator.set_monitor(footprint_gaps)
    try:
        grasped = _run(robot.grasp(plan.result, "cup"))
    finally:
        sim.simulator.clear_monitor()
    assert grasped.state is ActionState.SUCCEEDED, grasped.message
    # never nearer a neighbour than at rest, but for the weld pulling the cup onto the closed hand (about 1 cm)
    assert all(gap > -0.02 for gap in nearest.values()), nearest
    for name in nearest:  # the others stand where they stood
        at = world.objects[name].EvalPoseInWorld(sim.plant_context).translation()
        assert math.dist(at, ground[name]) < 0.005, name
    held = cup_body.EvalPoseInWorld(sim.plant_context).translation()
    pose = robot.pose()
    dx, dy = held[0] - pose.x, held[1] - pose.y
    ahead, aside = dx * math.cos(pose.yaw) + dy * math.sin(pose.yaw), -dx * math.sin(pose.yaw) + dy * math.cos(pose.yaw)
    assert abs(aside) <= PR2.footprint.width / 2 and abs(ahead) <= PR2.footprint.length / 2, (ahead, aside)
    assert held[2] > sim.joint_position("z") + PR2.footprint.height  # folded over the base's top
