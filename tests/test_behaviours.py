"""Each leaf of the mission tree in isolation, on the tiny two-floor world and the fake robot."""
from __future__ import annotations

import math

import pytest
from py_trees.common import Status

from executive.contract.robot import Detection, ObjectQuery, PlanarPose, Surface
from executive.contract.results import FailureReason, LeafFailure
from knowledge.model import Size
from knowledge.predicates import KnowledgeBase
from fake_robot import FakeRobot
from tiny_world import (DELIVERY, START, clean_blackboard, on_top, read_board, set_up, tick_until_done,  # noqa: F401
                        tiny_kb, write_board)
from trees import blackboard_keys as keys
from trees.context import EventRecorder, MissingContextError, MissionContext
from trees.manipulation import (PUT_DOWN_CLEARANCE, PutDown, fetch_subtree, footprint_radius,
                                grasp_subtree, put_down_point, put_down_subtree)
from trees.motion import DriveTo, RideElevator, go_to
from trees.perception import CheckAttributes, Perceive, RecordObservations
from trees.queries import QueryCommonsenseLocations, QueryKnownInstances, RankCandidates, look_target
from trees.strategies import NoteRoomVisited
from trees.task import ResolveTaskDescription

ORBIT = keys.ObjectDescription("Cup", "orbit", "Michael")


@pytest.fixture
def world(tmp_path):
    kb = tiny_kb(experience_path=tmp_path / "experience.sqlite")
    robot = FakeRobot(START, image_dir=tmp_path / "camera")
    events = EventRecorder()
    yield kb, robot, events, MissionContext(robot, kb, events)
    kb.experience.close()


def failure() -> LeafFailure:
    return read_board(keys.FAILURE)


def candidate_at(kb, place_name: str, instance: str | None = None) -> keys.Candidate:
    """A commonsense candidate (the whole top the place faces), or a known instance's (its pose) if named."""
    place = kb.map.entity(place_name)
    floor = kb.map.level(place.level).floor_number
    if instance is None:
        target = look_target(kb.map, place)
    else:
        pose = kb.map.pose_of(instance)
        target = (pose.x, pose.y, pose.z)
    return keys.Candidate(instance or place_name, "instance" if instance else "place", place_name, place.room,
                          PlanarPose(floor, place.pose.x, place.pose.y, place.pose.yaw), target, 1.0, 1.0, 1.0, 1.0,
                          instance=instance, room_type=kb.map.entity(place.room).types[0])


# --- task description ----------------------------------------------------------------------------
def test_possessive_is_replaced_by_the_owners_logo(world):
    kb, robot, events, context = world
    write_board(task=keys.Task("Cup", owner="Michael"))
    leaf = set_up(ResolveTaskDescription(), context)
    assert tick_until_done(leaf)[0] == Status.SUCCESS
    assert read_board(keys.DESCRIPTION) == keys.ObjectDescription("Cup", "orbit", "Michael")
    assert "HasLogo(Cup, orbit)" in leaf.feedback_message
    assert events.of_kind("decision")[0]["task"] == "Owns(Michael, Cup)"


def test_unknown_owner_fails_naming_the_owner(world):
    *_, context = world
    write_board(task=keys.Task("Cup", owner="Zaphod"))
    leaf = set_up(ResolveTaskDescription(), context)
    assert tick_until_done(leaf)[0] == Status.FAILURE
    assert failure().reason is FailureReason.UNKNOWN_OWNER and "Zaphod" in failure().detail


# --- queries and ranking ---------------------------------------------------------------------------
def test_known_instances_skip_the_contradicting_logo(world):
    *_, events, context = world
    write_board(description=ORBIT)
    leaf = set_up(QueryKnownInstances(), context)
    assert tick_until_done(leaf)[0] == Status.SUCCESS
    space: keys.SearchSpace = read_board(keys.SEARCH_SPACE)
    assert sorted(space.instances) == ["cup-k1", "cup-o1"]
    assert space.skipped == ("cup-k2",)  # its map logo is chevron
    assert events.of_kind("decision")[0]["contradicting"] == ["cup-k2"]


def test_known_instances_fail_when_none_fits(tmp_path):
    kb = tiny_kb(with_cups=False)
    context = MissionContext(FakeRobot(START), kb, EventRecorder())
    write_board(description=ORBIT)
    leaf = set_up(QueryKnownInstances(), context)
    assert tick_until_done(leaf)[0] == Status.FAILURE
    assert failure().reason is FailureReason.NO_KNOWN_INSTANCES


def test_commonsense_query_gives_room_types_most_likely_first(world):
    *_, context = world
    write_board(description=ORBIT)
    assert tick_until_done(set_up(QueryCommonsenseLocations(), context))[0] == Status.SUCCESS
    room_types = read_board(keys.SEARCH_SPACE).room_types
    assert room_types[0][0] == "Kitchen"
    assert [p for _, p in room_types] == sorted((p for _, p in room_types), reverse=True)
    assert math.isclose(sum(p for _, p in room_types), 1.0)


def test_ranking_orders_places_by_expected_utility_and_logs_every_row(world):
    kb, robot, events, context = world
    write_board(description=ORBIT, searched=[])
    set_up(QueryCommonsenseLocations(), context).tick_once()
    assert tick_until_done(set_up(RankCandidates(), context))[0] == Status.SUCCESS
    candidates: list[keys.Candidate] = read_board(keys.CANDIDATES)
    eus = [c.expected_utility for c in candidates]
    assert eus == sorted(eus, reverse=True)
    for c in candidates:
        assert math.isclose(c.expected_utility, c.probability * c.utility)
    # Kitchens first (P dominates), the nearer kitchen (floor 1) before the one upstairs.
    assert [c.room for c in candidates[:2]] == ["kitchen1", "kitchen2"]
    logged = events.of_kind("decision")[-1]
    assert logged["decision"] == "ranking"
    assert [row["name"] for row in logged["candidates"]] == [c.name for c in candidates]


def test_ranking_known_instances_by_utility_from_the_current_pose(world):
    kb, robot, events, context = world
    write_board(description=ORBIT, searched=[])
    set_up(QueryKnownInstances(), context).tick_once()
    robot.teleport(PlanarPose(1, -7.0, 0.0))  # next to the office
    set_up(RankCandidates(), context).tick_once()
    assert [c.name for c in read_board(keys.CANDIDATES)] == ["cup-o1", "cup-k1"]
    robot.teleport(PlanarPose(1, 4.0, 0.0))  # next to the kitchen
    set_up(RankCandidates(), context).tick_once()
    assert [c.name for c in read_board(keys.CANDIDATES)] == ["cup-k1", "cup-o1"]


# --- navigation ---------------------------------------------------------------------------------------
def test_drive_runs_without_blocking_and_arrives(world):
    kb, robot, events, context = world
    goal = PlanarPose(1, 5.0, 0.15)
    write_board(goal=goal)
    leaf = set_up(DriveTo(), context)
    leaf.tick_once()
    assert leaf.status == Status.RUNNING and "driving to (5.00, 0.15)" in leaf.feedback_message
    assert tick_until_done(leaf)[0] == Status.SUCCESS
    assert robot.pose() == goal


def test_drive_failure_says_no_path(world):
    kb, robot, events, context = world
    write_board(goal=PlanarPose(1, 5.0, 0.15))
    robot.fail_next("navigate_to", FailureReason.NO_PATH)
    assert tick_until_done(set_up(DriveTo(), context))[0] == Status.FAILURE
    assert failure().reason is FailureReason.NO_PATH


def test_interrupting_a_drive_cancels_the_robot_action(world):
    kb, robot, events, context = world
    write_board(goal=PlanarPose(1, 5.0, 0.15))
    leaf = set_up(DriveTo(), context)
    leaf.tick_once()
    leaf.stop(Status.INVALID)
    assert robot.cancelled == ["navigate_to"]
    assert events.of_kind("cancelled")[0]["action"] == "navigate_to"
    assert START.x < robot.pose().x < 5.0  # stopped part-way


def test_elevator_failure_is_reported_as_such(world):
    kb, robot, events, context = world
    write_board(goal=PlanarPose(2, 5.0, 0.15))
    robot.fail_next("use_elevator", FailureReason.BLOCKED)
    assert tick_until_done(set_up(RideElevator(), context))[0] == Status.FAILURE
    assert failure().reason is FailureReason.ELEVATOR_FAILED


def test_go_to_on_the_same_floor_does_not_ride_the_elevator(world):
    kb, robot, events, context = world
    write_board(goal=PlanarPose(1, 5.0, 0.15))
    assert tick_until_done(set_up(go_to("Go"), context))[0] == Status.SUCCESS
    assert robot.action_names() == ["navigate_to"]


def test_go_to_another_floor_rides_the_elevator_and_retries_it_once(world):
    kb, robot, events, context = world
    write_board(goal=PlanarPose(2, 5.0, 0.15))
    robot.fail_next("use_elevator", FailureReason.ELEVATOR_FAILED)
    assert tick_until_done(set_up(go_to("Go"), context))[0] == Status.SUCCESS
    assert robot.action_names() == ["use_elevator", "use_elevator", "navigate_to"]
    assert robot.pose().floor == 2 and robot.stats().elevator_rides == 1


def test_go_to_gives_up_after_the_elevator_fails_twice(world):
    kb, robot, events, context = world
    write_board(goal=PlanarPose(2, 5.0, 0.15))
    robot.fail_next("use_elevator", FailureReason.ELEVATOR_FAILED, times=2)
    assert tick_until_done(set_up(go_to("Go"), context))[0] == Status.FAILURE
    assert failure().reason is FailureReason.ELEVATOR_FAILED and "navigate_to" not in robot.action_names()


# --- perception ------------------------------------------------------------------------------------
def test_perceive_writes_detections_and_logs_the_camera_image(world):
    kb, robot, events, context = world
    robot.put("real-cup", "Cup", 1, on_top(kb, "table-k1"), logo="stripes")
    robot.teleport(PlanarPose(1, 5.0, 0.15))
    write_board(candidate=candidate_at(kb, "table-k1-south"), description=ORBIT, searched=[])
    assert tick_until_done(set_up(Perceive(), context))[0] == Status.SUCCESS
    detections = read_board(keys.DETECTIONS)
    assert [d.logo for d in detections] == ["stripes"]
    event = events.of_kind("perception")[0]
    assert event["images"] and event["images"][0].endswith(".png")
    assert read_board(keys.SEARCHED) == ["table-k1-south"]
    # the robot is asked to search the table's whole top for the class with the wanted logo, and reports
    # the cup with another logo too
    table = kb.map.entity("table-k1")
    top = Surface("table-k1", (table.pose.x, table.pose.y, table.pose.z + table.size.height / 2),
                  (table.size.depth, table.size.width), table.pose.yaw)
    assert robot.calls[-1] == ("perceive", (top, ObjectQuery("Cup", "orbit")))


def test_perceive_logs_every_image_and_counts_an_object_seen_in_two_once(world):
    kb, robot, events, context = world
    robot.view_span = 0.3  # the 0.8 m table takes three images, overlapping a little
    robot.put("left-cup", "Cup", 1, (4.7, 1.0, 0.795), logo="stripes")  # in the first image only
    robot.put("right-cup", "Cup", 1, (5.13, 1.0, 0.795), logo="chevron")  # where the second and third overlap
    write_board(candidate=candidate_at(kb, "table-k1-south"), description=ORBIT, searched=[])
    assert tick_until_done(set_up(Perceive(), context))[0] == Status.SUCCESS
    assert [name for name, _ in robot.calls] == ["perceive"]
    assert sorted(d.logo for d in read_board(keys.DETECTIONS)) == ["chevron", "stripes"]
    perceptions = events.of_kind("perception")
    assert [len(e["detections"]) for e in perceptions] == [1, 1, 1]
    assert len({e["images"][0] for e in perceptions}) == 3 and read_board(keys.SEARCHED) == ["table-k1-south"]


def test_a_search_that_stopped_at_the_wanted_cup_marks_its_place_unsearched(world):
    """The robot stops looking once it has found the wanted cup: what it saw is reported and recorded, but
    the rest of the top was not looked at, so the place is not searched."""
    kb, robot, events, context = world
    robot.view_span = 0.3  # the 0.8 m table takes three images
    robot.put("left-cup", "Cup", 1, (4.7, 1.0, 0.795), logo="orbit")  # in the first image
    robot.put("right-cup", "Cup", 1, (5.3, 1.0, 0.795), logo="stripes")  # in the third, never taken
    write_board(candidate=candidate_at(kb, "table-k1-south"), description=ORBIT, searched=[])
    assert tick_until_done(set_up(Perceive(), context))[0] == Status.SUCCESS
    assert [d.logo for d in read_board(keys.DETECTIONS)] == ["orbit"]
    assert len(events.of_kind("perception")) == 1 and read_board(keys.SEARCHED) == []


def test_a_look_at_a_known_instance_marks_the_instance_searched_and_no_place(world):
    kb, robot, events, context = world
    robot.put("real-cup", "Cup", 1, on_top(kb, "desk-o1"), logo="orbit")
    candidate = candidate_at(kb, "desk-o1-south", instance="cup-o1")
    write_board(candidate=candidate, description=ORBIT, searched=[])
    assert tick_until_done(set_up(Perceive(), context))[0] == Status.SUCCESS
    assert robot.calls[-1][1][0] == candidate.target and read_board(keys.SEARCHED) == ["cup-o1"]


def test_perceive_steps_up_for_a_closer_look_at_a_cup_whose_logo_it_cannot_read_from_afar(world):
    kb, robot, events, context = world
    robot.logo_range = 0.9
    robot.put("far-cup", "Cup", 1, on_top(kb, "table-k1"), logo="stripes")
    robot.teleport(PlanarPose(1, 5.0, -0.5, math.pi / 2))  # 1.3 m from the cup: too far to read its logo
    write_board(candidate=candidate_at(kb, "table-k1-south"), description=ORBIT, searched=[])
    assert tick_until_done(set_up(Perceive(), context))[0] == Status.SUCCESS
    assert [name for name, _ in robot.calls] == ["perceive", "find_reading_stance", "navigate_to", "perceive"]
    cup = robot.objects["far-cup"].position  # the robot's reading stance: where the logo is legible
    assert math.hypot(robot.pose().x - cup[0], robot.pose().y - cup[1]) <= robot.logo_range + 1e-9
    assert [d.logo for d in read_board(keys.DETECTIONS)] == ["stripes"], "the closer view replaces the far one"
    assert [e["closer_look"] for e in events.of_kind("perception")] == [False, True]


def far_orbit_cup_seen_from_the_south(world, failing: str, reason: FailureReason):
    """A cup with the orbit logo beyond reading range of the robot at table-k1's south place, which is looking for
    an orbit cup there; the robot's next `failing` action fails with `reason`."""
    kb, robot, events, context = world
    robot.logo_range = 0.9
    robot.put("far-cup", "Cup", 1, on_top(kb, "table-k1"), logo="orbit")
    robot.teleport(PlanarPose(1, 5.0, -0.5, math.pi / 2))
    robot.fail_next(failing, reason)
    write_board(candidate=candidate_at(kb, "table-k1-south"), description=ORBIT, searched=[])
    return robot, events, context


def test_a_logo_legible_from_no_stance_is_judged_not_legible_and_the_place_stays_unsearched(world):
    """Seen but legible from no stance: not a logo mismatch (the cup may be the wanted one), and the place's top,
    though covered, is not searched, so that the search may come back to it."""
    robot, events, context = far_orbit_cup_seen_from_the_south(world, "find_reading_stance", FailureReason.NOT_LEGIBLE)
    assert tick_until_done(set_up(Perceive(), context))[0] == Status.SUCCESS
    assert [name for name, _ in robot.calls] == ["perceive", "find_reading_stance"]
    assert read_board(keys.SEARCHED) == []
    (detection,) = read_board(keys.DETECTIONS)
    write_board(seen=[keys.SeenObject("cup-k1", detection)])
    assert tick_until_done(set_up(CheckAttributes(), context))[0] == Status.FAILURE
    assert failure().reason is FailureReason.NOT_LEGIBLE


def test_perceive_keeps_the_far_view_when_it_cannot_get_closer(world):
    robot, events, context = far_orbit_cup_seen_from_the_south(world, "navigate_to", FailureReason.NO_PATH)
    assert tick_until_done(set_up(Perceive(), context))[0] == Status.SUCCESS
    assert [d.logo for d in read_board(keys.DETECTIONS)] == [None]
    assert any("no closer look" in e["detail"] for e in events.of_kind("failure"))


def test_perceive_takes_no_closer_look_without_a_wanted_logo(world):
    kb, robot, events, context = world
    robot.logo_range = 0.8
    robot.put("far-cup", "Cup", 1, on_top(kb, "table-k1"), logo="orbit")
    robot.teleport(PlanarPose(1, 5.0, -0.5, math.pi / 2))
    write_board(candidate=candidate_at(kb, "table-k1-south"), description=keys.ObjectDescription("Cup"), searched=[])
    assert tick_until_done(set_up(Perceive(), context))[0] == Status.SUCCESS
    assert [name for name, _ in robot.calls] == ["perceive"]


def test_a_place_is_searched_by_looking_at_the_whole_top_it_faces():
    kb = KnowledgeBase.load()  # the default building
    counter = kb.map.entity("f1-restaurant-counter")  # 3 m long: the robot plans its own looks over it
    assert look_target(kb.map, kb.map.entity("f1-restaurant-counter-north")) == Surface(
        "f1-restaurant-counter", (counter.pose.x, counter.pose.y, counter.pose.z + counter.size.height / 2),
        (counter.size.depth, counter.size.width), counter.pose.yaw)


def test_perceive_nothing_fails_not_detected(world):
    kb, robot, events, context = world
    write_board(candidate=candidate_at(kb, "desk-o1-south"), description=ORBIT, searched=[])
    assert tick_until_done(set_up(Perceive(), context))[0] == Status.FAILURE
    assert failure().reason is FailureReason.NOT_DETECTED
    assert events.of_kind("perception")[0]["images"], "the image behind an empty result is logged too"


def test_recording_updates_the_map_and_the_experience(world):
    kb, robot, events, context = world
    seen_at = on_top(kb, "table-k1", dx=0.1)
    before = kb.experience.counts().get(("Cup", "Kitchen"), 0)
    write_board(candidate=candidate_at(kb, "table-k1-south", "cup-k1"),
                detections=[Detection("Cup", 0.9, seen_at, "stripes", 30.0)])
    assert tick_until_done(set_up(RecordObservations(), context))[0] == Status.SUCCESS
    assert [s.name for s in read_board(keys.SEEN)] == ["cup-k1"]
    pose = kb.map.pose_of("cup-k1")
    assert (pose.x, pose.y, pose.z) == pytest.approx(seen_at)
    assert kb.experience.counts()[("Cup", "Kitchen")] == before + 1


def test_recording_an_unknown_object_adds_it_to_the_map(world):
    kb, robot, events, context = world
    far_from_known_cups = (5.0, -1.0, 0.8)
    write_board(candidate=candidate_at(kb, "table-k1-south"),
                detections=[Detection("Cup", 0.9, far_from_known_cups, "orbit", 30.0)])
    set_up(RecordObservations(), context).tick_once()
    name = read_board(keys.SEEN)[0].name
    assert name == "cup-seen-1"
    assert kb.map.entity(name).logo == "orbit" and kb.map.pose_of(name).x == 5.0


def test_an_object_of_a_class_the_map_knows_none_of_is_as_big_as_the_detector_took_it_to_be(world):
    """Without it, a put-down kept only its clearance from a top's edge: a cup on a KnowRob kitchen's counter (the maps
    know no cups) went down 2 cm from the edge, hung over it and fell to the floor."""
    kb, robot, events, context = world
    assert not kb.map.instances_of("Sandwich")
    write_board(candidate=candidate_at(kb, "table-k1-south"),
                detections=[Detection("Sandwich", 0.9, on_top(kb, "table-k1"), size=(0.14, 0.14, 0.05))])
    set_up(RecordObservations(), context).tick_once()
    (seen,) = read_board(keys.SEEN)
    assert kb.map.entity(seen.name).size == Size(0.14, 0.14, 0.05)  # what the put-down keeps on the top


def test_check_attributes_rejects_another_logo(world):
    kb, robot, events, context = world
    write_board(candidate=candidate_at(kb, "table-k1-south"), description=ORBIT,
                seen=[keys.SeenObject("cup-k1", Detection("Cup", 0.9, (5.0, 1.0, 0.8), "chevron", 30.0))])
    assert tick_until_done(set_up(CheckAttributes(), context))[0] == Status.FAILURE
    assert failure().reason is FailureReason.LOGO_MISMATCH and "chevron" in failure().detail


def test_check_attributes_accepts_the_wanted_logo(world):
    kb, robot, events, context = world
    wanted = keys.SeenObject("cup-k1", Detection("Cup", 0.9, (5.0, 1.0, 0.8), "orbit", 30.0))
    other = keys.SeenObject("cup-x", Detection("Cup", 0.9, (5.2, 1.0, 0.8), "chevron", 30.0))
    write_board(candidate=candidate_at(kb, "table-k1-south"), description=ORBIT, seen=[other, wanted])
    assert tick_until_done(set_up(CheckAttributes(), context))[0] == Status.SUCCESS
    assert read_board(keys.TARGET) == wanted and read_board(keys.FOUND_IN) == "kitchen1"


def test_note_room_visited_collapses_repeats(world):
    kb, robot, events, context = world
    write_board(rooms_visited=[])
    leaf = set_up(NoteRoomVisited(), context)
    for place in ("table-k1-south", "table-k1-south", "desk-o1-south"):
        write_board(candidate=candidate_at(kb, place))
        tick_until_done(leaf)
    assert read_board(keys.ROOMS_VISITED) == ["kitchen1", "office1"]


# --- manipulation ------------------------------------------------------------------------------------
def test_unreachable_grasp_moves_the_base_to_the_stance_the_robot_finds_and_retries(world):
    kb, robot, events, context = world
    position = on_top(kb, "table-k1")
    robot.put("real-cup", "Cup", 1, position, logo="orbit")
    robot.teleport(PlanarPose(1, 5.0, -1.0))  # 2 m from the cup: out of the fake's 1 m reach
    write_board(target=keys.SeenObject("cup-k1", Detection("Cup", 0.9, position, "orbit", 30.0)), arm_failure=None)
    assert tick_until_done(set_up(grasp_subtree(max_base_moves=2), context))[0] == Status.SUCCESS
    assert robot.action_names() == ["plan_grasp", "find_stance", "navigate_to", "plan_grasp", "grasp"]
    assert robot.holding() == "real-cup"
    target, surface = robot.calls[1][1]
    assert target == position and surface.name == "table-k1"  # the furniture the map says the cup is on
    stance = [e for e in events.of_kind("decision") if e["decision"] == "stance"][0]["goal"]
    assert (robot.pose().x, robot.pose().y) == pytest.approx((stance["x"], stance["y"]))


def test_a_stale_unreachable_from_an_earlier_grasp_does_not_move_the_base_first(world):
    kb, robot, events, context = world
    position = on_top(kb, "table-k1")
    robot.put("real-cup", "Cup", 1, position, logo="orbit")
    robot.teleport(PlanarPose(1, position[0], position[1] - 0.6, math.pi / 2))
    write_board(target=keys.SeenObject("cup-k1", Detection("Cup", 0.9, position, "orbit", 30.0)),
                arm_failure=FailureReason.UNREACHABLE)
    assert tick_until_done(set_up(grasp_subtree(), context))[0] == Status.SUCCESS
    assert robot.action_names() == ["plan_grasp", "grasp"]


def test_grasp_fails_unreachable_at_once_when_no_stance_reaches(world):
    kb, robot, events, context = world
    position = on_top(kb, "table-k1")
    robot.put("real-cup", "Cup", 1, position, logo="orbit")
    robot.out_of_reach(position)
    write_board(target=keys.SeenObject("cup-k1", Detection("Cup", 0.9, position, "orbit", 30.0)), arm_failure=None)
    assert tick_until_done(set_up(grasp_subtree(max_base_moves=2), context))[0] == Status.FAILURE
    assert failure().reason is FailureReason.UNREACHABLE
    # from where it stands; then the robot finds no stance: the base does not move, nothing is asked again
    assert robot.action_names() == ["plan_grasp", "find_stance"]


def test_an_object_that_cannot_be_fetched_is_given_up_and_not_tried_again(world):
    kb, robot, events, context = world
    position = on_top(kb, "table-k1")
    robot.out_of_reach(position)
    write_board(target=keys.SeenObject("cup-k1", Detection("Cup", 0.9, position, "orbit", 30.0)), arm_failure=None,
                given_up=[], found_in="kitchen1")
    fetch = set_up(fetch_subtree(max_base_moves=0), context)
    assert tick_until_done(fetch)[0] == Status.FAILURE
    assert failure().reason is FailureReason.UNREACHABLE and read_board(keys.GIVEN_UP) == ["cup-k1"]
    assert read_board(keys.TARGET) is None and read_board(keys.FOUND_IN) is None
    calls = len(robot.calls)
    write_board(target=keys.SeenObject("cup-k1", Detection("Cup", 0.9, position, "orbit", 30.0)))
    assert tick_until_done(fetch)[0] == Status.FAILURE  # seen again from another place: not tried again
    assert len(robot.calls) == calls and failure().reason is FailureReason.UNREACHABLE


def test_put_down_point_is_the_free_point_of_the_top_nearest_the_robot():
    top = Surface("deep-table", (2.0, 0.0, 0.74), (1.2, 2.0))  # front edge at x = 1.4
    point = put_down_point(top, (0.9, 0.3), radius=0.05)
    assert point == pytest.approx((1.4 + 0.05 + PUT_DOWN_CLEARANCE, 0.3, 0.74), abs=0.006)
    beside_a_cup = put_down_point(top, (0.9, 0.3), radius=0.05, occupied=[((1.5, 0.3), 0.05)])
    assert math.dist(beside_a_cup[:2], (1.5, 0.3)) >= 0.1 + PUT_DOWN_CLEARANCE - 1e-9
    assert math.dist(beside_a_cup[:2], (0.9, 0.3)) < 0.75
    corner = put_down_point(top, (0.0, -3.0), radius=0.05)
    assert corner == pytest.approx((1.4 + 0.07, -1.0 + 0.07, 0.74), abs=0.006)
    assert put_down_point(Surface("stool", (0.0, 0.0, 0.5), (0.1, 0.1)), (0.0, 0.0), radius=0.05) is None


def test_put_down_without_a_point_goes_where_the_top_is_free_near_the_robot(world):
    kb, robot, events, context = world
    robot.put("real-cup", "Cup", 1, (0.2, 0.0, 0.8))
    robot.hand("real-cup")
    table = kb.map.entity("table-k1")  # 0.8 x 0.8, its south edge at y = 0.6; the place is at y = 0.15
    robot.teleport(PlanarPose(1, table.pose.x, 0.15, math.pi / 2))
    delivery = keys.Delivery(robot.pose(), Surface.from_furniture(table))
    write_board(target=keys.SeenObject("cup-o1", Detection("Cup", 0.9, (0.2, 0.0, 0.8))), delivery=delivery)
    assert tick_until_done(set_up(put_down_subtree(), context))[0] == Status.SUCCESS
    x, y, z = robot.objects["real-cup"].position
    # cup-k1, which the map knows on this table's middle, is kept clear of; the south edge is nearest
    assert z == pytest.approx(table.pose.z + table.size.height / 2)
    assert y == pytest.approx(0.6 + footprint_radius(0.09, 0.09) + PUT_DOWN_CLEARANCE, abs=0.006)
    assert x == pytest.approx(table.pose.x, abs=0.006)
    assert robot.action_names() == ["place"]


def test_put_down_places_the_held_object_at_the_delivery_position(world):
    kb, robot, events, context = world
    robot.put("real-cup", "Cup", 1, (0.2, 0.0, 0.8))
    write_board(target=keys.SeenObject("cup-k1", Detection("Cup", 0.9, (0.2, 0.0, 0.8))), delivery=DELIVERY,
                put_down=DELIVERY.put_down)
    robot.fail_next("place", FailureReason.NOT_HOLDING)
    assert tick_until_done(set_up(PutDown(), context))[0] == Status.FAILURE
    assert failure().reason is FailureReason.NOT_HOLDING
    robot.hand("real-cup")
    assert tick_until_done(set_up(PutDown(), context))[0] == Status.SUCCESS
    assert robot.objects["real-cup"].position == DELIVERY.put_down and robot.holding() is None
    assert robot.calls[-1][1] == DELIVERY.put_down  # with the surface, which the robot checks it against


def test_put_down_out_of_reach_moves_the_base_to_a_stance_and_retries(world):
    kb, robot, events, context = world
    robot.put("real-cup", "Cup", 1, (0.2, 0.0, 0.8))
    robot.hand("real-cup")
    robot.teleport(PlanarPose(1, -2.0, 0.0))  # 2.5 m from the put-down point
    write_board(target=keys.SeenObject("cup-k1", Detection("Cup", 0.9, (0.2, 0.0, 0.8))), delivery=DELIVERY,
                arm_failure=None)
    assert tick_until_done(set_up(put_down_subtree(), context))[0] == Status.SUCCESS
    assert robot.action_names() == ["place", "find_stance", "navigate_to", "place"]
    assert robot.calls[1][1] == (DELIVERY.put_down, DELIVERY.surface)
    assert robot.objects["real-cup"].position == DELIVERY.put_down
    assert [e["decision"] for e in events.of_kind("decision")] == ["put-down point", "stance", "delivered"]


def test_a_leaf_ticked_without_setup_names_itself():
    write_board(task=keys.Task("Cup"))
    with pytest.raises(MissingContextError, match="Resolve task description"):
        ResolveTaskDescription().tick_once()
