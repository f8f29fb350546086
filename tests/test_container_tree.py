"""The visit subtree's "open, look, take, close" (trees/containers.py) against the fake robot: a candidate inside a
container is opened before the looks and closed again when the robot leaves it, after a miss and after an open that
stopped short too; a candidate on a top opens nothing."""
from __future__ import annotations

import py_trees
from py_trees.common import Status

from executive.contract.results import FailureReason
from executive.contract.robot import ContainerInside, PlanarPose
from fake_robot import FakeRobot
from tiny_world import START, clean_blackboard, read_board, set_up, tick_until_done, tiny_kb, write_board  # noqa: F401
from trees import blackboard_keys as keys
from trees.context import EventRecorder, MissionContext
from knowledge.path_cost import RobotLocation
from trees.containers import CloseContainer, OpenContainer
from trees.strategies import visit_subtree


def _visit(robot: FakeRobot, target) -> tuple[Status, list[str]]:
    stand = PlanarPose(START.floor, START.x + 1.0, START.y, 0.0)
    candidate = keys.Candidate("door-inside", "inside", "door-inside", None, stand, target, 0.5, 0.9, 0.45, 1.0)
    write_board(**{keys.CANDIDATE: candidate, keys.GOAL: stand, keys.DESCRIPTION: keys.ObjectDescription("Cup"),
                   keys.SEARCHED: [], keys.ROOMS_VISITED: [], keys.FAILURE: None, keys.DETECTIONS: (),
                   keys.SEEN: []})
    visit = set_up(visit_subtree("Commonsense"), MissionContext(robot, tiny_kb(), EventRecorder()))
    status, _ = tick_until_done(visit)
    return status, [name for name, _ in robot.calls]


def test_an_inside_is_opened_before_the_looks_and_closed_after_a_miss():
    robot = FakeRobot(START)
    status, calls = _visit(robot, ContainerInside("door"))
    assert status == Status.FAILURE  # nothing there
    assert calls == ["navigate_to", "open", "perceive", "close"]
    assert robot.openings == {}
    assert read_board(keys.FAILURE).reason is FailureReason.NOT_DETECTED  # the miss, not the close, is the reason


def test_the_open_and_close_leaves_say_what_they_are_doing():
    robot = FakeRobot(START)
    stand = PlanarPose(START.floor, START.x + 1.0, START.y, 0.0)
    candidate = keys.Candidate("door-inside", "inside", "door-inside", None, stand, ContainerInside("door"), 0.5, 0.9,
                               0.45, 1.0)
    write_board(**{keys.CANDIDATE: candidate})
    said = []
    for leaf in (OpenContainer("open"), CloseContainer("close")):
        set_up(leaf, MissionContext(robot, tiny_kb(), EventRecorder()))
        leaf.tick_once()
        said.append(leaf.feedback_message.split(" (")[0])
    assert said == ["opening door", "closing door"]  # was "closeing door"


def test_a_part_that_stuck_half_way_is_closed_again_and_the_visit_fails_with_stuck():
    robot = FakeRobot(START)
    robot.fail_next("open", FailureReason.STUCK)
    status, calls = _visit(robot, ContainerInside("door"))
    assert status == Status.FAILURE and calls == ["navigate_to", "open", "close"]
    assert read_board(keys.FAILURE).reason is FailureReason.STUCK


def test_a_top_opens_nothing():
    robot = FakeRobot(START)
    status, calls = _visit(robot, (START.x + 1.5, START.y, 0.8))
    assert status == Status.FAILURE and calls == ["navigate_to", "perceive"]


def test_what_is_found_inside_is_looked_at_with_the_part_open_and_the_part_closed_after_taking_it():
    robot = FakeRobot(START)
    robot.put("cup", "Cup", START.floor, (START.x + 1.4, START.y, 0.5), inside="door")
    status, calls = _visit(robot, ContainerInside("door"))
    assert status == Status.SUCCESS  # seen, and it fits the description (no `then`: nothing to take here)
    assert calls == ["navigate_to", "open", "perceive", "close"]
    assert robot.openings == {}


def test_a_known_instance_stored_in_a_container_is_looked_for_in_there_first():
    """A cup the map last saw on the refrigerator's shelf (knowledge.insides.inside_holding) is an instance candidate
    whose visit opens the refrigerator's door and looks in, stood at the place to open it from; one on the counter
    is looked for on the counter as before."""
    from pathlib import Path

    from knowledge.model import ObjectInstance, Pose, Size
    from knowledge.predicates import KnowledgeBase
    from trees.queries import rank_candidates

    kb = KnowledgeBase.load(Path(__file__).resolve().parent / "data" / "container_kitchen.yaml")
    fridge = next(i for i in kb.map.insides if i.container == "fridge")
    shelf = fridge.shelves[1]
    cup = Size(0.09, 0.09, 0.13)
    counter = kb.map.entity("counter")
    for name, pose in (("cup-in-fridge", Pose(shelf.pose.x, shelf.pose.y, shelf.pose.z + cup.height / 2)),
                       ("cup-on-counter", Pose(counter.pose.x, counter.pose.y,
                                               counter.pose.z + counter.size.height / 2 + cup.height / 2))):
        kb.map.add_object(ObjectInstance(name, ("Cup",), cup))
        kb.map.record_observation(name, pose, 1.0e9)
    robot = FakeRobot(START)
    context = MissionContext(robot, kb, EventRecorder())
    start = PlanarPose(1, 5.0, 7.0, 0.0)
    space = keys.SearchSpace("instances", "Cup", ("cup-in-fridge", "cup-on-counter"))
    candidates = {c.name: c for c in rank_candidates(context, space, start)}
    inside = candidates["cup-in-fridge"]
    assert inside.target == ContainerInside(fridge.part) and inside.place == fridge.name
    assert (inside.stand.x, inside.stand.y) == (fridge.places[0].pose.x, fridge.places[0].pose.y)
    row = next(r for r in kb.rank_insides("Cup", RobotLocation(1, 5.0, 7.0)) if r.inside == fridge.name)
    assert inside.utility == row.utility and row.inspection_cost > 0  # its utility counts the opening and closing
    on_top = candidates["cup-on-counter"]
    assert not isinstance(on_top.target, ContainerInside) and on_top.place.startswith("counter")


def test_a_cup_seen_from_a_top_in_a_closed_part_is_taken_out_with_the_part_opened_and_closed_after():
    """A cup that a look at a top shows in a closed part's inside (through a drawer's open top, say) is "in" that
    inside: the visit to it comes next, which opens the part before the grasp is planned and closes it after the
    cup is taken out; on main the grasp was planned through the closed part."""
    from pathlib import Path

    from knowledge.predicates import KnowledgeBase
    from trees.mission import MissionSpec, build_mission_tree
    from tiny_world import CUP, DELIVERY

    kb = KnowledgeBase.load(Path(__file__).resolve().parent / "data" / "container_kitchen.yaml")
    inside = next(i for i in kb.map.insides if i.part == "cupboard-door-1")
    shelf = inside.shelves[-1]
    robot = FakeRobot(PlanarPose(1, 2.5, 4.0, 0.0))
    cup = (shelf.pose.x, shelf.pose.y, shelf.pose.z + CUP.height / 2)
    robot.put("cup", "Cup", 1, cup, inside=inside.part)  # the fake shows it from the cupboard's top as well
    events = EventRecorder()
    tree = py_trees.trees.BehaviourTree(build_mission_tree(MissionSpec(keys.Task("Cup"), DELIVERY,
                                                                       strategy="commonsense")))
    tree.setup(context=MissionContext(robot, kb, events))
    assert tick_until_done(tree.root, max_ticks=500)[0] == Status.SUCCESS
    attempts = [(a.candidate, a.outcome) for a in read_board(keys.ATTEMPTS)]
    assert ("cupboard-east", "in a closed container") in attempts and attempts[-1] == (inside.name, "found")
    names, opened = robot.action_names(), robot.calls.index(("open", inside.part))
    assert opened < names.index("plan_grasp")  # the part opened before the grasp was planned
    assert names[opened + 1] == "perceive"  # and looked in again: what a drawer holds moves with it
    assert names.index("grasp") < robot.calls.index(("close", (inside.part, False)))  # closed after taking the cup out
    assert robot.openings == {} and robot.objects["cup"].position == DELIVERY.put_down
    taken = [e for e in events.of_kind("decision") if e["decision"] == "take out"]
    assert [e["candidate"]["name"] for e in taken] == [inside.name]


def test_a_cup_seen_in_a_closed_drawer_is_the_same_cup_once_the_drawer_has_carried_it_out():
    """A drawer carries what stands in it (knowledge.insides.carried: behind a door nothing moves): the cup the map
    recorded in the closed drawer is the one the look into the opened drawer shows, its pose moved by the drawer's
    travel, not a new cup (0.3 m out is beyond trees.perception.SAME_OBJECT_RADIUS of where it was seen)."""
    import math
    from pathlib import Path

    from executive.contract.robot import Detection, Opening
    from knowledge.insides import carried
    from knowledge.model import ObjectInstance, Pose
    from knowledge.predicates import KnowledgeBase
    from tiny_world import CUP
    from trees.perception import SAME_OBJECT_RADIUS, RecordObservations

    kb = KnowledgeBase.load(Path(__file__).resolve().parent / "data" / "container_kitchen.yaml")
    drawer = next(i for i in kb.map.insides if i.part == "drawers-drawer-1")
    shelf = drawer.shelves[0]
    seen = Pose(shelf.pose.x, shelf.pose.y, shelf.pose.z + CUP.height / 2)
    travel = 1.5 * SAME_OBJECT_RADIUS
    out = carried(seen, drawer.part, travel, kb.map.contents)
    assert math.isclose(math.dist((out.x, out.y, out.z), (seen.x, seen.y, seen.z)), travel, abs_tol=1e-9)
    assert math.isclose(out.z, seen.z, abs_tol=1e-9)  # the slide is level
    door = next(i for i in kb.map.insides if i.kind == "door")
    behind = Pose(door.shelves[0].pose.x, door.shelves[0].pose.y, door.shelves[0].pose.z + CUP.height / 2)
    assert carried(behind, door.part, 1.0, kb.map.contents) == behind  # a door carries nothing
    assert carried(seen, door.part, 1.0, kb.map.contents) == seen  # nor does another part

    kb.map.add_object(ObjectInstance("cup-seen-1", ("Cup",), CUP))
    kb.map.record_observation("cup-seen-1", seen, 1.0)
    stand = PlanarPose(1, 9.0, 4.0, 0.0)
    candidate = keys.Candidate(drawer.name, "inside", drawer.name, drawer.room, stand, ContainerInside(drawer.part),
                               1.0, 0.9, 0.9, 1.0)
    write_board(**{keys.CANDIDATE: candidate, keys.DETECTIONS: [Detection("Cup", 0.9, (out.x, out.y, out.z))],
                   keys.OPENED: Opening(drawer.part, travel, travel)})
    leaf = set_up(RecordObservations(), MissionContext(FakeRobot(START), kb, EventRecorder()))
    assert tick_until_done(leaf)[0] == Status.SUCCESS
    assert [s.name for s in read_board(keys.SEEN)] == ["cup-seen-1"]


def _take_out_of_the_cupboard(robot_failures: int) -> tuple[FakeRobot, EventRecorder, Status]:
    """The mission of the test above, with the robot's next `robot_failures` closes failing."""
    from pathlib import Path

    from knowledge.predicates import KnowledgeBase
    from trees.mission import MissionSpec, build_mission_tree
    from tiny_world import CUP, DELIVERY

    kb = KnowledgeBase.load(Path(__file__).resolve().parent / "data" / "container_kitchen.yaml")
    inside = next(i for i in kb.map.insides if i.part == "cupboard-door-1")
    shelf = inside.shelves[-1]
    robot = FakeRobot(PlanarPose(1, 2.5, 4.0, 0.0))
    robot.put("cup", "Cup", 1, (shelf.pose.x, shelf.pose.y, shelf.pose.z + CUP.height / 2), inside=inside.part)
    robot.fail_next("close", FailureReason.HANDLE_UNREACHABLE, robot_failures)
    events = EventRecorder()
    tree = py_trees.trees.BehaviourTree(build_mission_tree(MissionSpec(keys.Task("Cup"), DELIVERY,
                                                                       strategy="commonsense")))
    tree.setup(context=MissionContext(robot, kb, events))
    return robot, events, tick_until_done(tree.root, max_ticks=500)[0]


def test_a_part_that_will_not_close_after_the_take_out_is_closed_from_the_stance_that_opened_it():
    """The close on leaving failed from the stance the robot chose (sample 39 of the TUM sweep: the base, an arm
    holding the cup out, stopped short of it): tried again from the stance that opened the part, it closes."""
    robot, events, status = _take_out_of_the_cupboard(1)
    assert status == Status.SUCCESS
    closes = [args for name, args in robot.calls if name == "close"]
    assert closes == [("cupboard-door-1", False), ("cupboard-door-1", True)]
    assert robot.openings == {} and not [e for e in events.of_kind("decision") if e["decision"] == "left open"]


def test_a_part_that_will_not_close_at_all_is_reported_left_open_and_the_object_delivered():
    """On main the failed close failed the visit with the cup in the hand, and the search went on until nothing was
    left; now the part is left open, the event says so, and the cup is delivered."""
    from tiny_world import DELIVERY

    robot, events, status = _take_out_of_the_cupboard(2)
    assert status == Status.SUCCESS and robot.objects["cup"].position == DELIVERY.put_down
    assert robot.openings == {"cupboard-door-1": 1.0}
    left = [e for e in events.of_kind("decision") if e["decision"] == "left open"]
    assert [e["part"] for e in left] == ["cupboard-door-1"]
