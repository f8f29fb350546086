"""Every observation is a timestamped perception event; poses can be asked for any past time."""
from __future__ import annotations

import pytest

from knowledge.maps import load_map, load_map_with_store
from knowledge.model import ObjectInstance, Pose, Size

T0 = 1767225600.0  # when the default building's cups were seen


def test_where_was_the_cup_five_minutes_ago():
    kestrel = load_map()
    table = kestrel.pose_of("cup-f3-office")
    desk = Pose(10.0, 2.0, 3.8)
    kestrel.record_observation("cup-f3-office", desk, T0 + 600)
    now = T0 + 900
    assert kestrel.pose_of("cup-f3-office") == desk
    assert kestrel.pose_of("cup-f3-office", at_time=now - 300) == desk  # seen there at T0 + 600
    assert kestrel.pose_of("cup-f3-office", at_time=now - 600) == table  # still the first sighting
    assert kestrel.pose_of("cup-f3-office", at_time=T0 - 1) is None  # not seen yet
    assert [e.time for e in kestrel.events_of("cup-f3-office")] == [T0, T0 + 600]


def test_observations_out_of_order_are_kept_in_time_order():
    kestrel = load_map()
    late, early = Pose(1.0, 1.0, 0.8), Pose(2.0, 2.0, 0.8)
    kestrel.record_observation("cup-f2-lab", late, T0 + 200)
    kestrel.record_observation("cup-f2-lab", early, T0 + 100)
    assert kestrel.pose_of("cup-f2-lab") == late
    assert kestrel.pose_of("cup-f2-lab", at_time=T0 + 150) == early


def test_the_owl_store_records_each_event_and_keeps_the_history_when_saved(tmp_path):
    kestrel, store = load_map_with_store()
    kestrel.record_observation("cup-f2-lab", Pose(18.0, 2.0, 3.795), T0 + 60)
    kestrel.add_object(ObjectInstance("sandwich-1", ("Sandwich",), Size(0.12, 0.1, 0.05)))
    kestrel.record_observation("sandwich-1", Pose(3.5, 1.1, 0.925), T0 + 120)
    perceptions = list(store.world.search(type=store.world["http://ias.cs.tum.edu/kb/knowrob.owl#SemanticMapPerception"],
                                          objectActedOn=store.map_onto["cup-f2-lab"]))
    assert len(perceptions) == 2
    path = tmp_path / "after.owl"
    store.save(path)
    again = load_map(path)
    assert again.pose_of("cup-f2-lab", at_time=T0 + 30) == kestrel.pose_of("cup-f2-lab", at_time=T0 + 30)
    assert again.pose_of("cup-f2-lab") == Pose(18.0, 2.0, 3.795)
    assert again.has_type("sandwich-1", "Sandwich") and again.pose_of("sandwich-1", at_time=T0) is None
    assert again.pose_of("sandwich-1") == Pose(3.5, 1.1, 0.925)


def test_static_entities_answer_with_their_map_pose():
    kestrel = load_map()
    assert kestrel.pose_of("f2-lab-table", at_time=0.0) == kestrel.entity("f2-lab-table").pose


def test_observing_an_unknown_object_is_an_error():
    kestrel = load_map()
    with pytest.raises(KeyError, match="unknown individual 'cup-99'"):
        kestrel.record_observation("cup-99", Pose(0, 0, 0), T0)


def test_two_sightings_in_the_same_second_stay_two_events(tmp_path):
    kestrel, store = load_map_with_store()
    kestrel.record_observation("cup-f2-lab", Pose(18.0, 2.0, 3.795), T0 + 60)
    kestrel.record_observation("cup-f2-lab", Pose(18.2, 2.0, 3.795), T0 + 60)
    store.save(tmp_path / "same.owl")
    again = load_map(tmp_path / "same.owl")
    # the map's sighting (x 18.45 on the lab table) and both new ones, each with its own pose matrix
    assert sorted(e.pose.x for e in again.events_of("cup-f2-lab")) == pytest.approx([18.0, 18.2, 18.45])
