"""The web server's JSON API, event stream and file serving, on the cup scenario with the fake robot in the
missions' child processes (the real mission through the server is in test_web_drake.py)."""
from __future__ import annotations

import json
import os
import shutil
import signal
import time
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import pytest
from starlette.testclient import TestClient

from executive.cli import main
from test_cli_startup import top_level_modules_after
from web_helpers import (CUP_MISSION, RELEASE, crashing_robot_factory, gated_robot_factory, wait_until_finished,
                         web_app)

LOCATION_FIELDS = {"id", "floor", "room", "room_number", "room_type", "path_cost", "probability", "expected_utility",
                   "image"}


@pytest.fixture
def runs(tmp_path) -> Path:
    return tmp_path / "runs"


@pytest.fixture
def client(runs):
    runs.mkdir()
    with TestClient(web_app(runs)) as test_client:
        yield test_client


@pytest.fixture
def gated(runs):
    """A server whose missions wait in 'running' until runs/release exists."""
    runs.mkdir()
    with TestClient(web_app(runs, gated_robot_factory)) as test_client:
        yield test_client
        (runs / RELEASE).touch()  # let a mission still waiting go, so that the server stops at once


def assert_bad(response, status: int, field: str | None) -> dict:
    body = response.json()
    assert response.status_code == status, body
    assert body["field"] == field and body["error"], body
    return body


def events_of(client, mission_id: str, **headers) -> list[dict]:
    with client.stream("GET", f"/api/missions/{mission_id}/events", headers=headers) as response:
        assert response.headers["content-type"].startswith("text/event-stream")
        lines = [line for line in response.iter_lines() if line.startswith("data: ")]
    return [json.loads(line.removeprefix("data: ")) for line in lines]


# --- asking -----------------------------------------------------------------------------------------------
def test_a_word_resolves_to_its_concept(client):
    assert client.get("/api/objects", params={"q": "mug"}).json() == {"query": "mug", "concept": "Cup"}
    assert client.get("/api/objects", params={"q": "Sandwich"}).json()["concept"] == "Sandwich"


def test_an_unknown_word_says_so_and_suggests_near_terms(client):
    body = assert_bad(client.get("/api/objects", params={"q": "mugg"}), 404, "q")
    assert "unknown object term 'mugg'" in body["error"] and "mug" in body["suggestions"]
    assert_bad(client.get("/api/objects"), 400, "q")
    assert_bad(client.get("/api/objects", params={"q": "  "}), 400, "q")


def test_the_locations_are_the_known_instances_then_the_places_with_the_papers_columns(client):
    rows = client.get("/api/locations", params={"object": "mug", "strategy": "paper-eu"}).json()
    assert rows and all(LOCATION_FIELDS <= set(row) for row in rows)
    kinds = [row["kind"] for row in rows]
    assert kinds[0] == "instance" and kinds == sorted(kinds)  # instances first, as try-in-order searches
    instances = [row for row in rows if row["kind"] == "instance"]
    assert {row["id"] for row in instances} == {"cup-f2-kitchen", "mug-f2-office", "cup-f2-lab", "cup-f3-office"}
    assert all(row["probability"] == 1.0 for row in instances)  # known instances: the utility alone (the paper)
    places = [row for row in rows if row["kind"] == "place"]
    eu = [row["expected_utility"] for row in places]
    assert eu == sorted(eu, reverse=True) and all(row["probability"] > 0 for row in places)
    kitchen = next(row for row in rows if row["id"] == "cup-f2-kitchen")
    assert (kitchen["floor"], kitchen["room"], kitchen["room_number"], kitchen["room_type"]) == \
        (2, "f2-kitchen", "201", "Kitchen")
    assert all(row["image"].startswith("/images/classes/Cup.png?v=") for row in rows)  # no camera image yet
    # what is believed of each known cup now: seen when the map says (2026-01-01), so surely not still there
    observed_at = 1767225600.0
    assert all(row["known"] == row["id"] and row["last_seen"] == observed_at and row["misses_since"] == 0
               and 0 < row["still_there"] < 1 for row in instances)
    assert len({row["still_there"] for row in instances}) == 1  # seen at the same time, nothing else known


def test_another_strategy_reorders_the_places(client):
    eu = client.get("/api/locations", params={"object": "Cup", "strategy": "paper-eu"}).json()
    nearest = client.get("/api/locations", params={"object": "Cup", "strategy": "nearest"}).json()
    assert {row["id"] for row in eu} == {row["id"] for row in nearest}
    assert [row["id"] for row in eu] != [row["id"] for row in nearest]
    costs = [row["path_cost"] for row in nearest if row["kind"] == "place"]
    assert costs[0] == min(costs)


def test_bad_location_queries_name_the_parameter(client):
    assert_bad(client.get("/api/locations"), 400, "object")
    assert_bad(client.get("/api/locations", params={"object": "flurb"}), 404, "object")
    body = assert_bad(client.get("/api/locations", params={"object": "Cup", "strategy": "fastest"}), 400, "strategy")
    assert "paper-eu" in body["known"]
    assert_bad(client.get("/api/locations", params={"object": "Cup", "strategy": "oracle"}), 400, "strategy")


def test_the_world_names_the_start_floors_and_strategies(client):
    world = client.get("/api/world").json()
    assert world["start"]["floor"] == 2 and world["floors"] == [1, 2, 3]
    assert world["default_order"] == "paper-eu" and "optimal" in world["strategies"]
    assert "world_objects" not in json.dumps(world) and "cup-orbit" not in json.dumps(world)  # no truth


def test_a_floor_plan_is_svg_of_that_floors_rooms_and_places(client):
    response = client.get("/api/floors/2.svg")
    assert response.headers["content-type"].startswith("image/svg+xml")
    svg = ElementTree.fromstring(response.text)
    rooms = {e.get("data-room") for e in svg.iter("{http://www.w3.org/2000/svg}rect") if e.get("data-room")}
    assert "f2-kitchen" in rooms and not any(room.startswith("f3-") for room in rooms)
    assert any(e.get("data-place") == "f2-kitchen-table-north" for e in svg.iter("{http://www.w3.org/2000/svg}circle"))
    assert_bad(client.get("/api/floors/9.svg"), 404, "floor")
    assert_bad(client.get("/api/floors/two.svg"), 400, "floor")


def test_the_page_and_its_assets_are_served(client):
    page = client.get("/")
    assert page.status_code == 200 and 'id="term"' in page.text
    assert client.get("/static/app.js").status_code == 200


# --- missions -----------------------------------------------------------------------------------------------
def test_picking_a_location_runs_a_mission_that_searches_it_first(client):
    response = client.post("/api/missions", json={"object": "mug", "location": "cup-f2-lab"})
    assert response.status_code == 201, response.json()
    created = response.json()
    assert response.headers["location"] == f"/api/missions/{created['id']}"
    assert created["state"] in ("queued", "running") and created["object"] == "Cup"
    assert created["tree"]["name"] == "Fetch Cup"
    done = wait_until_finished(client, created["id"])
    assert done["state"] == "succeeded" and done["report"]["success"]
    assert done["report"]["attempts"][0]["candidate"] == "cup-f2-lab"
    assert done["report"]["attempts"][0]["strategy"] == "picked location"
    assert done["progress"]["action"] and done["error"] is None
    assert (client.get(f"/runs/{created['id']}/report.json").json()) == done["report"]


def test_search_in_order_runs_the_normal_search(client):
    created = client.post("/api/missions", json={"object": "Cup", "location": None, "strategy": "nearest"}).json()
    done = wait_until_finished(client, created["id"])
    assert done["report"]["first"] is None and done["report"]["order"] == "nearest"
    assert done["report"]["attempts"][0]["strategy"] == "known-instances"
    assert [m["id"] for m in client.get("/api/missions").json()] == [created["id"]]


def test_the_event_stream_replays_everything_numbered_and_ends_with_the_report(client):
    created = client.post("/api/missions", json={"object": "mug", "location": "mug-f2-office"}).json()
    events = events_of(client, created["id"])  # from the start, live, until the end
    kinds = [e["kind"] for e in events]
    assert kinds[-1] == "end" and events[-1]["report"]["success"]
    assert "status" in kinds and "perception" in kinds
    numbered = [e["seq"] for e in events if "seq" in e]
    assert numbered == list(range(1, len(numbered) + 1))
    perception = next(e for e in events if e["kind"] == "perception")
    assert perception["picture"].startswith(f"/runs/{created['id']}/camera/")
    assert client.get(perception["picture"]).headers["content-type"] == "image/png"
    again = events_of(client, created["id"], **{"Last-Event-ID": str(numbered[-3])})
    assert [e["seq"] for e in again if "seq" in e] == numbered[-2:]  # a reconnecting browser gets only the rest
    assert_bad(client.get(f"/api/missions/{created['id']}/events", headers={"Last-Event-ID": "x"}), 400,
               "Last-Event-ID")


def test_a_second_mission_while_one_runs_is_refused_with_409(gated, runs):
    first = gated.post("/api/missions", json={"object": "Cup", "location": None}).json()
    refused = gated.post("/api/missions", json={"object": "Cup", "location": "cup-f2-lab"})
    assert refused.status_code == 409 and refused.json()["running"] == first["id"]
    assert gated.get(f"/api/missions/{first['id']}").json()["state"] in ("queued", "running")
    (runs / RELEASE).touch()
    assert wait_until_finished(gated, first["id"])["state"] == "succeeded"
    assert gated.post("/api/missions", json={"object": "Cup", "location": None}).status_code == 201


@pytest.mark.parametrize("body, field", [
    ("not json", "body"), ("[1, 2]", "body"), ('{"object": "Cup", "colour": "red"}', "colour"),
    ('{"location": null}', "object"), ('{"object": 7}', "object"), ('{"object": ""}', "object"),
    ('{"object": "flurb"}', "object"), ('{"object": "Cup", "location": 3}', "location"),
    ('{"object": "Cup", "location": "f9-nowhere"}', "location"),
    ('{"object": "Cup", "location": "f1-restaurant-fridge"}', "location"),  # furniture, not a location
    ('{"object": "Cup", "strategy": "oracle"}', "strategy"), ('{"object": "Cup", "strategy": 1}', "strategy"),
])
def test_bad_mission_requests_name_the_field_and_start_nothing(client, runs, body, field):
    assert_bad(client.post("/api/missions", content=body, headers={"Content-Type": "application/json"}), 400, field)
    assert client.get("/api/missions").json() == []


def test_unknown_missions_and_routes_are_json_404s(client):
    assert_bad(client.get("/api/missions/0099-cup"), 404, "id")
    assert_bad(client.get("/api/missions/0099-cup/events"), 404, "id")
    assert client.get("/api/nothing").status_code == 404
    assert client.get("/api/nothing").json()["error"]
    assert client.delete("/api/missions").status_code == 405


def test_no_file_outside_the_run_folders_and_static_assets_is_served(client, runs):
    created = client.post("/api/missions", json={"object": "Cup", "location": "cup-f2-lab"}).json()
    wait_until_finished(client, created["id"])
    folder = f"/runs/{created['id']}"
    (runs / "secret.txt").write_text("not for the web")
    (runs / created["id"] / "camera" / "outside.png").symlink_to(runs / "secret.txt")
    for path in (f"{folder}/..%2Fsecret.txt", f"{folder}/%2e%2e/secret.txt", f"{folder}/camera/%2e%2e/%2e%2e/secret.txt",
                 f"{folder}/..%2F..%2F..%2Fetc%2Fpasswd", f"{folder}/.lock", f"{folder}/camera/outside.png",
                 f"{folder}/%2Fetc%2Fpasswd", "/runs/..%2Fsecret.txt/x", "/static/..%2F..%2Fapp.py",
                 "/static/%2e%2e/app.py", f"{folder}/experience.sqlite"):
        response = client.get(path)
        assert response.status_code == 404, path
        assert "not for the web" not in response.text and "root:" not in response.text
    assert client.get(f"{folder}/events.jsonl").status_code == 200


def test_a_robot_that_crashes_fails_the_mission_and_the_server_stays_up(runs):
    runs.mkdir()
    with TestClient(web_app(runs, crashing_robot_factory)) as client:
        created = client.post("/api/missions", json={"object": "Cup", "location": None}).json()
        done = wait_until_finished(client, created["id"])
        assert done["state"] == "failed" and "could not be built" in done["report"]["failure"]["detail"]
        assert client.get("/api/objects", params={"q": "mug"}).status_code == 200


def test_a_mission_process_killed_outright_fails_the_mission_and_the_next_one_runs(gated, runs):
    created = gated.post("/api/missions", json={"object": "Cup", "location": None}).json()
    deadline = time.monotonic() + 30
    while gated.get(f"/api/missions/{created['id']}").json()["state"] != "running" and time.monotonic() < deadline:
        time.sleep(0.05)  # running: the child has sent its first event
    process = gated.app.state.server.missions._processes[created["id"]]
    os.kill(process.pid, signal.SIGKILL)
    done = wait_until_finished(gated, created["id"])
    assert done["state"] == "failed" and "SIGKILL" in done["error"]
    (runs / RELEASE).touch()
    again = gated.post("/api/missions", json={"object": "Cup", "location": None})
    assert again.status_code == 201 and again.json()["id"] != created["id"]
    assert wait_until_finished(gated, again.json()["id"])["state"] == "succeeded"


def test_what_a_mission_saw_informs_the_next_list_and_a_new_server_lists_earlier_missions(client, runs):
    before = {row["id"]: row for row in client.get("/api/locations", params={"object": "Cup"}).json()}
    created = client.post("/api/missions", json={"object": "Cup", "location": "cup-f2-kitchen"}).json()
    assert wait_until_finished(client, created["id"])["state"] == "succeeded"
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:  # the knowledge is reloaded in the background
        after = {row["id"]: row for row in client.get("/api/locations", params={"object": "Cup"}).json()}
        if after["f2-kitchen-table-north"]["probability"] != before["f2-kitchen-table-north"]["probability"]:
            break
        time.sleep(0.1)
    assert after["f2-kitchen-table-north"]["probability"] > before["f2-kitchen-table-north"]["probability"]
    assert after["cup-f2-kitchen"]["image"].startswith("/images/instances/cup-f2-kitchen.png?v=")
    assert client.get(after["cup-f2-kitchen"]["image"]).headers["content-type"] == "image/png"
    assert_bad(client.get("/images/instances/cup-f3-office.png"), 404, "name")  # never seen
    with TestClient(web_app(runs)) as restarted:
        earlier = restarted.get(f"/api/missions/{created['id']}").json()
        assert earlier["state"] == "succeeded" and earlier["report"]["success"]
        assert events_of(restarted, created["id"])[-1]["kind"] == "end"
        again = {row["id"]: row for row in restarted.get("/api/locations", params={"object": "Cup"}).json()}
        assert again["cup-f2-kitchen"]["image"] == after["cup-f2-kitchen"]["image"]


def test_a_class_without_a_model_has_no_image_and_its_picture_url_is_a_404(client):
    rows = client.get("/api/locations", params={"object": "pen"}).json()
    assert rows and all(row["image"] is None for row in rows)
    assert_bad(client.get("/images/classes/Pen.png"), 404, "name")
    assert client.get("/images/classes/..%2Fsecret.png").status_code == 404


# --- the command ------------------------------------------------------------------------------------------
def test_serve_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["serve", "--scenario", str(tmp_path / "none.yaml")]) == 2
    assert "--scenario" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text(CUP_MISSION.read_text(encoding="utf-8").replace("place: f2-kitchen-counter-north",
                                                                   "place: f2-nowhere"), encoding="utf-8")
    assert main(["serve", "--scenario", str(bad), "--port", "0", "--runs", str(tmp_path / "runs")]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and f"{bad}:" in error and "f2-nowhere" in error
    assert main(["serve", "--port", "70000"]) == 2
    assert "--port 70000" in capsys.readouterr().err


def test_serve_on_a_busy_port_is_one_line_and_exit_2(tmp_path, capsys):
    import socket

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["serve", "--port", str(port), "--runs", str(tmp_path / "runs")]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and f"--port {port}" in error


def test_serve_help_imports_no_web_or_numeric_module():
    loaded = top_level_modules_after("from executive.cli import build_parser\nbuild_parser(['serve', '--help'])")
    assert not loaded & {"starlette", "uvicorn", "numpy", "py_trees", "pydrake", "cv2"}


def test_the_scenarios_forgotten_instances_stay_forgotten_whatever_is_asked_for(tmp_path):
    """`remove_instances: all` forgets the scenario's own class (sandwiches here): asked for a cup, the mission
    still knows the map's cups, as the list does, and fetches the picked one."""
    scenario = tmp_path / "sandwich_world.yaml"
    scenario.write_text("task: {object: Sandwich}\nstart: {place: f2-kitchen-counter-north}\n"
                        "world_objects:\n  - {name: a-cup, class: Cup, on: f2-kitchen-table}\n"
                        "remove_instances: all\n", encoding="utf-8")
    runs = tmp_path / "runs"
    runs.mkdir()
    with TestClient(web_app(runs, scenario=scenario)) as client:
        rows = client.get("/api/locations", params={"object": "Cup"}).json()
        assert "cup-f2-kitchen" in {row["id"] for row in rows}
        created = client.post("/api/missions", json={"object": "Cup", "location": "cup-f2-kitchen"}).json()
        done = wait_until_finished(client, created["id"])
        assert done["state"] == "succeeded", done["error"] or done["report"]["failure"]
        assert done["report"]["attempts"][0]["candidate"] == "cup-f2-kitchen"


def test_a_run_folder_of_todays_report_json_is_listed_with_its_failure_as_fields(runs):
    """A run of 0da4e17 (report.json version 1) in the runs folder: the page gets its failure's fields."""
    folder = runs / "0001-cup"
    folder.mkdir(parents=True)
    shutil.copy(Path(__file__).parent / "data" / "reports_0da4e17" / "cup_mission_missing.json", folder / "report.json")
    (runs / "0002-cup").mkdir()
    (runs / "0002-cup" / "report.json").write_text(json.dumps({"version": 99, "object_class": "Cup"}))
    with TestClient(web_app(runs)) as client:
        old = client.get("/api/missions/0001-cup").json()
        newer = client.get("/api/missions/0002-cup").json()
    assert old["state"] == "failed" and old["report"]["failure"]["reason"] == "not found"
    assert old["report"]["attempts"][0]["outcome"] == "logo mismatch"
    assert newer["report"] is None and newer["error"] == "report.json of version 99: this objsearch reads versions 1 and 2"
