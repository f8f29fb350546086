"""The interactive mode's world is the one its list describes: the map's known objects are in it where the map last
saw them (with the scenario's), and what a mission saw and missed changes the list's probabilities."""
from __future__ import annotations

from pathlib import Path

import pytest
from starlette.testclient import TestClient

from executive.mission.scenario import resolve
from executive.web.missions import WorldSource
from knowledge.predicates import KnowledgeBase
from web_helpers import CUP_MISSION, RELEASE, SCENARIOS, gated_robot_factory, wait_until_finished, web_app

SANDWICH_MISSION = SCENARIOS / "sandwich_mission.yaml"


def world_of(scenario: Path) -> dict[str, tuple]:
    loaded = WorldSource(scenario).load()
    setup = resolve(loaded, KnowledgeBase.load(loaded.map_path, loaded.commonsense_path))
    return {o.name: (o.object_class, o.logo, tuple(round(v, 3) for v in o.position)) for o in setup.world_objects}


def test_the_served_world_holds_the_maps_known_objects_where_the_map_last_saw_them():
    world = world_of(SANDWICH_MISSION)
    assert set(world) == {"sandwich", "cup-f2-kitchen", "cup-f2-lab", "mug-f2-office", "cup-f3-office"}
    assert world["cup-f2-lab"] == ("Cup", "chevron", (18.45, 2.15, 3.74))  # on the lab table, bottom on its top
    assert world["mug-f2-office"][0] == "DrinkingMug"


def test_a_scenario_object_where_the_map_saw_one_is_that_one_moved_or_replaced():
    world = world_of(CUP_MISSION)  # its three cups stand where the map saw three of its four
    assert set(world) == {"cup-stripes", "cup-orbit", "cup-chevron", "cup-f3-office"}


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    runs = tmp_path_factory.mktemp("web-world") / "runs"
    runs.mkdir()
    with TestClient(web_app(runs, scenario=SANDWICH_MISSION)) as client:
        yield client


def rows_of(client) -> dict[str, dict]:
    return {row["id"]: row for row in client.get("/api/locations", params={"object": "cup"}).json()}


def test_after_a_mission_that_missed_the_list_shows_the_misses_and_the_sighting(served):
    before = rows_of(served)
    empty = "f3-lab-kitchen-table-north"  # the robot's own table: no cup on it
    created = served.post("/api/missions", json={"object": "cup", "location": empty}).json()
    done = wait_until_finished(served, created["id"])
    attempts = done["report"]["attempts"]
    assert done["state"] == "succeeded" and attempts[0]["candidate"] == empty
    found = attempts[-1]["candidate"]
    searched = [a["candidate"] for a in attempts]
    assert len(searched) == len(set(searched))  # nothing searched twice, the picked location included
    after = rows_of(served)
    assert after[empty]["probability"] < before[empty]["probability"]  # a cup seen in an office: less in kitchens
    assert after[found]["still_there"] > 0.9 > before[found]["still_there"]  # just seen there


def test_a_mission_queues_behind_the_running_one_and_a_cancel_stops_it_with_its_report(tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    with TestClient(web_app(runs, gated_robot_factory, scenario=SANDWICH_MISSION)) as client:
        first = client.post("/api/missions", json={"object": "cup", "start": "f2-kitchen-table-north",
                                                   "deliver": "f2-lab-table-north"}).json()
        assert client.post("/api/missions", json={"object": "sandwich"}).status_code == 409
        queued = client.post("/api/missions", json={"object": "sandwich", "queue": True}).json()
        assert queued["state"] == "queued" and queued["id"] > first["id"]
        assert client.post(f"/api/missions/{first['id']}/cancel").status_code == 202
        (runs / RELEASE).touch()
        cancelled = wait_until_finished(client, first["id"])
        assert cancelled["state"] == "cancelled" and cancelled["report"]["failure"]["reason"] == "interrupted"
        assert {"report.json", "events.jsonl", "manifest.json"} <= {p.name for p in (runs / first["id"]).iterdir()}
        assert wait_until_finished(client, queued["id"])["state"] == "succeeded"  # then the queued one ran
        assert client.post(f"/api/missions/{first['id']}/cancel").status_code == 409
    with TestClient(web_app(runs, scenario=SANDWICH_MISSION)) as client:  # a new server on the same runs
        history = {m["id"]: m["state"] for m in client.get("/api/missions").json()}
        assert history == {first["id"]: "cancelled", queued["id"]: "succeeded"}


def test_the_list_is_ranked_from_the_start_place_the_user_chose(served):
    rows = served.get("/api/locations", params={"object": "cup", "start": "f2-kitchen-table-north"}).json()
    assert rows[0]["id"] == "cup-f2-kitchen" and rows[0]["path_cost"] == 0.0
    bad = served.get("/api/locations", params={"object": "cup", "start": "f9-nowhere"})
    assert bad.status_code == 400 and bad.json()["field"] == "start"
