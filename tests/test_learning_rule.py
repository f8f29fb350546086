"""One learning call: a mission's sightings and misses and `eval --learn` update the experience store through
KnowledgeBase.record_outcome, with the same rows; the misses of a mission that then saw the object say nothing."""
from __future__ import annotations

import sqlite3

from py_trees.common import Status

from executive.cli import main
from executive.contract.robot import Detection, PlanarPose
from executive.contract.results import FailureReason
from fake_robot import FakeRobot
from knowledge.building_model import SearchOutcome, Sighting
from knowledge.predicates import KnowledgeBase
from tiny_world import clean_blackboard, on_top, read_board, set_up, tick_until_done, tiny_kb, write_board  # noqa: F401
from trees import blackboard_keys as keys
from trees.context import EventRecorder, MissionContext
from trees.perception import RecordObservations
from trees.queries import robot_location
from trees.strategies import COMMONSENSE, strategy_subtree

ROOM = "f3-lab-kitchen"  # a LaboratoryRoom and a Kitchen: two room types the commonsense table knows


def rows(kb: KnowledgeBase, table: str) -> list[tuple]:
    columns = "object_class, room, site" if table == "sightings" else "object_class, room_type"
    return sorted(kb.experience._connection.execute(f"SELECT {columns} FROM {table}").fetchall())


def test_the_tree_and_eval_learn_record_the_same_rows(tmp_path):
    tree_kb = KnowledgeBase.load(experience_path=tmp_path / "tree.sqlite")
    eval_kb = KnowledgeBase.load(experience_path=tmp_path / "eval.sqlite")
    before = tree_kb.experience.counts()
    assert before == eval_kb.experience.counts()

    place = next(p for p in tree_kb.map.places if p.room == ROOM and p.in_front_of)
    table = tree_kb.map.entity(place.in_front_of)
    top = (table.pose.x, table.pose.y, table.pose.z + table.size.height / 2 + 0.05)
    stand = PlanarPose(3, place.pose.x, place.pose.y, place.pose.yaw)
    # the candidate's one best-matching room type, which the tree once recorded alone
    candidate = keys.Candidate(place.name, "place", place.name, ROOM, stand, (top,), 0.5, 1.0, 0.5, 1.0,
                               room_type="Kitchen")
    write_board(candidate=candidate, detections=[Detection("Cup", 0.9, top, None, 0.0)])
    events = EventRecorder()
    set_up(RecordObservations(), MissionContext(FakeRobot(stand), tree_kb, events)).tick_once()
    recorded = eval_kb.record_outcome(SearchOutcome("Cup", (Sighting(place.name, ROOM),)))  # what `eval --learn` calls

    assert sorted(recorded[ROOM]) == ["Kitchen", "LaboratoryRoom"]
    assert tree_kb.experience.counts() == eval_kb.experience.counts() != before
    assert rows(tree_kb, "observations") == rows(eval_kb, "observations")
    assert rows(tree_kb, "sightings") == rows(eval_kb, "sightings") == [("Cup", ROOM, place.name)]
    assert events.of_kind("observation")[0]["room_types"] == recorded[ROOM]


def commonsense_search(kb, robot, searched: tuple[str, ...] = ()) -> tuple[Status, EventRecorder]:
    events = EventRecorder()
    write_board(description=keys.ObjectDescription("Cup"), attempts=[], rooms_visited=[], searched=list(searched),
                failure=None)
    tree = strategy_subtree(COMMONSENSE)
    status, _ = tick_until_done(set_up(tree, MissionContext(robot, kb, events)), max_ticks=500)
    return status, events


def test_a_search_records_its_misses_and_the_sighting_that_explains_them(tmp_path):
    """Commonsense sends the robot to the kitchens first; the cup is on the office desk."""
    kb = tiny_kb(with_cups=False, experience_path=tmp_path / "experience.sqlite")
    robot = FakeRobot(PlanarPose(1, 0.0, 0.0))
    robot.put("cup", "Cup", 1, on_top(kb, "desk-o1"))
    status, events = commonsense_search(kb, robot)
    assert status == Status.SUCCESS
    attempts = read_board(keys.ATTEMPTS)
    missed = [a.candidate for a in attempts if a.outcome == "not detected"]
    assert missed and attempts[-1].candidate == "desk-o1-south"
    misses = events.of_kind("miss")
    assert [m["candidate"] for m in misses] == missed
    assert all(m["reliability"] == 1.0 and 0 < m["distance"] < 1.5 for m in misses)  # a cup a table away: seen
    stored = kb.experience._connection.execute("SELECT site, reliability FROM misses").fetchall()
    assert [site for site, _ in stored] == missed
    evidence = kb.experience.room_evidence(kb.map.name, "Cup")
    assert evidence.sightings == {("office1", "desk-o1-south"): 1} and not evidence.unexplained
    assert kb.rank_rooms("Cup", robot_location(robot.pose()))[0].room == "office1"  # the next mission tries it first


def test_a_search_that_never_sees_the_object_lowers_where_it_looked(tmp_path):
    kb = tiny_kb(with_cups=False, experience_path=tmp_path / "experience.sqlite")
    beliefs_before = kb.ranker.beliefs("Cup").belief.copy()
    robot = FakeRobot(PlanarPose(1, 0.0, 0.0))
    robot.fail_next("perceive", FailureReason.NO_PATH)  # a look that fails for another reason is no miss
    status, events = commonsense_search(kb, robot, searched=("counter-r2-south",))  # not this search's to look at
    assert status == Status.FAILURE
    looked = {m["candidate"] for m in events.of_kind("miss")}
    assert looked == {"desk-o1-south", "counter-k2-south"}
    beliefs = kb.ranker.beliefs("Cup")
    names = kb.ranker.sites.names
    for i, name in enumerate(names):
        if name in looked:
            assert beliefs.belief[i] < beliefs_before[i], name
        else:
            assert beliefs.belief[i] > beliefs_before[i], name


def test_a_store_of_a_newer_program_is_bad_input_for_the_commands(tmp_path, capsys):
    store = tmp_path / "experience.sqlite"
    KnowledgeBase.load(experience_path=store).experience.close()
    raw = sqlite3.connect(store)
    raw.execute("UPDATE meta SET value = '99' WHERE key = 'schema'")
    raw.commit()
    raw.close()
    assert main(["rank", "--object", "Cup", "--robot-floor", "3", "--robot-xy", "3.75,3.5", "--experience",
                 str(store)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "experience store of schema 99, newer than this program's" in err
