"""One learning rule: a mission's sighting and `eval --learn` update the experience store with the same rows."""
from __future__ import annotations

from executive.robot import Detection, PlanarPose
from fake_robot import FakeRobot
from knowledge.predicates import KnowledgeBase
from tiny_world import clean_blackboard, set_up, write_board  # noqa: F401
from trees import blackboard_keys as keys
from trees.context import EventRecorder, MissionContext
from trees.perception import RecordObservations

ROOM = "f3-lab-kitchen"  # a LaboratoryRoom and a Kitchen: two room types the commonsense table knows


def test_the_tree_and_eval_learn_record_the_same_rows(tmp_path):
    tree_kb = KnowledgeBase.load(experience_path=tmp_path / "tree.sqlite")
    eval_kb = KnowledgeBase.load(experience_path=tmp_path / "eval.sqlite")
    before = tree_kb.experience.counts()
    assert before == eval_kb.experience.counts()

    place = next(p for p in tree_kb.map.places if p.room == ROOM and p.in_front_of)
    table = tree_kb.map.entity(place.in_front_of)
    top = (table.pose.x, table.pose.y, table.pose.z + table.size.height / 2 + 0.05)
    stand = PlanarPose(3, place.pose.x, place.pose.y, place.pose.yaw)
    # the candidate's one best-matching room type, which the tree used to record alone
    candidate = keys.Candidate(place.name, "place", place.name, ROOM, stand, (top,), 0.5, 1.0, 0.5, 1.0,
                               room_type="Kitchen")
    write_board(candidate=candidate, detections=[Detection("Cup", 0.9, top, None, 0.0)])
    events = EventRecorder()
    set_up(RecordObservations(), MissionContext(FakeRobot(stand), tree_kb, events)).tick_once()
    recorded = eval_kb.record_observation("Cup", ROOM)  # what `eval --learn` calls

    assert sorted(recorded) == ["Kitchen", "LaboratoryRoom"]
    assert tree_kb.experience.counts() == eval_kb.experience.counts() != before
    assert tree_kb.experience.observation_count() == eval_kb.experience.observation_count() == 2
    assert events.of_kind("observation")[0]["room_types"] == recorded
