"""The paper's two demonstrations on its own map (KnowRob's eng2 with the OMICS table of 2011) end to end
against the real Drake backend: slow (marked `drake`), and they read ../shared/data (skipped where absent)."""
from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from executive.mission.runner import run_mission
from executive.mission.scenario import load_scenario
from tiny_world import clean_blackboard  # noqa: F401

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"

pytestmark = [pytest.mark.drake, pytest.mark.shared_data]


def events(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]


def test_eng2_sandwich_mission_searches_73b2_rides_to_the_subway_shop_and_back(tmp_path, eng2_map_path,
                                                                              omics_2011_path):
    report = run_mission(load_scenario(SCENARIOS / "eng2_sandwich_mission.yaml"), tmp_path, progress=False)
    assert report.success, report.failure
    assert report.rooms_visited == ["eng2-7f-73b2", "eng2-2f-subway-shop"]  # Table I's first two rows
    assert report.found_in == "eng2-2f-subway-shop" and report.elevator_rides == 2
    assert report.attempts[-1].candidate == "subway-table-54-north"  # a place generated for the shop
    delivered = next(e for e in events(tmp_path) if e.get("decision") == "delivered")
    assert delivered["position"][2] > 20.0  # back on the 7th floor, on the desk it started at


def test_eng2_cup_mission_reads_the_logo_on_the_maps_own_mug(tmp_path, eng2_map_path, omics_2011_path):
    """The first known cup's logo is legible from where the base fits in front of the sink unit (the narrow camera's
    numbers, not a fixed reading distance) and is chevron; the second's is read: orbit."""
    report = run_mission(load_scenario(SCENARIOS / "eng2_cup_mission.yaml"), tmp_path, progress=False)
    assert report.success, report.failure
    assert [(a.strategy, a.candidate, a.outcome) for a in report.attempts] == [
        ("known-instances", "room73b2-cup", "logo mismatch"), ("known-instances", "room73b2-mug-cup", "found")]
    assert report.found_in == "eng2-7f-73b2" and report.elevator_rides == 0
    found = next(e for e in events(tmp_path) if e.get("decision") == "found")
    assert found["detection"]["logo"] == "orbit"


def test_eng2_fridge_sandwich_is_found_before_the_ride_down_once_two_missions_found_it_there(tmp_path, eng2_map_path,
                                                                                             omics_2011_path):
    """The sandwich on the board of 73b2's refrigerator (the door and the board the import makes: the map gives a bare
    box). With OMICS's tuples alone the robot rides down to the subway shop first and finds it after the ride back
    (two runs, docs/containers.md); the run directory's experience store then holds those two runs' sightings, and
    the third run opens the fridge before the ride: the sandwich taken out and delivered, no ride, the door closed."""
    from knowledge.building_model import SearchOutcome, Sighting
    from knowledge.predicates import KnowledgeBase

    fridge = "room73b2-hitachi-fiesta-refrigerator-door-inside"
    store = tmp_path / "experience.sqlite"
    kb = KnowledgeBase.load(eng2_map_path, omics_2011_path, experience_path=store)
    for mission in ("first", "second"):  # what the two earlier runs recorded
        kb.record_outcome(SearchOutcome("Sandwich", (Sighting(fridge, "eng2-7f-73b2"),)), mission)
    kb.experience.close()
    scenario = replace(load_scenario(SCENARIOS / "eng2_fridge_sandwich_mission.yaml"), experience_db=store)
    report = run_mission(scenario, tmp_path / "run", progress=False)
    assert report.success, report.failure
    assert report.elevator_rides == 0 and report.rooms_visited == ["eng2-7f-73b2"]
    assert report.attempts[-1].candidate == fridge and report.attempts[-1].outcome == "found"
    assert not report.left_open
