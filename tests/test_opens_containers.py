"""Which missions may open a door or drawer (MissionSetup.opens_containers): those build their world with the
containers' parts on joints; every other one with them fixed closed, which its simulation does not pay for."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from executive.contract.world_spec import WorldObject
from executive.mission.scenario import load_scenario, open_knowledge, resolve
from knowledge.model import Pose

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


@pytest.fixture()
def cup_mission():
    """The shipped cup mission on Kestrel Hall, whose lockers and refrigerators have doors, searching no inside."""
    scenario = load_scenario(SCENARIOS / "cup_mission.yaml")
    return resolve(scenario, open_knowledge(scenario))


def _locker(setup):
    return next(i for i in setup.kb.map.insides if i.places and i.container == "f1-lockers")


def test_a_mission_that_searches_no_inside_and_meets_nothing_in_one_opens_none(cup_mission):
    assert [i for i in cup_mission.kb.map.insides if i.places]  # the building has insides to open
    assert not cup_mission.opens_containers()


def test_searching_the_insides_opens_them(cup_mission):
    scenario = dataclasses.replace(cup_mission.scenario, search_insides=True)
    assert dataclasses.replace(cup_mission, scenario=scenario).opens_containers()


def test_a_world_object_inside_a_container_may_be_seen_there_and_opened_for(cup_mission):
    inside = _locker(cup_mission)
    inside_cup = WorldObject("cup-in-locker", "Cup", (inside.pose.x, inside.pose.y,
                                                      inside.shelves[0].pose.z))
    assert dataclasses.replace(cup_mission, world_objects=(*cup_mission.world_objects, inside_cup)).opens_containers()


def test_a_known_instance_stored_in_a_container_is_looked_for_in_there(cup_mission):
    inside = _locker(cup_mission)
    cup = next(e for e in cup_mission.kb.instances_of("Cup"))
    seen = max(e.time for e in cup_mission.kb.map.events_of(cup.name)) + 60.0  # after the map's sighting
    cup_mission.kb.map.record_observation(cup.name, Pose(inside.pose.x, inside.pose.y, inside.shelves[0].pose.z), seen)
    assert cup_mission.opens_containers()
