"""The interactive mode as a user meets it, in a real browser (Debian's Chromium driven by Playwright) on serve's
default world (the sandwich mission's, with the map's known cups in it), the fake robot in the missions' child
processes; one server for the module, restarted once on the same runs directory and port. Desktop and phone
sizes. Each test saves a screenshot, interactive_*.png, into $OBJSEARCH_SCREENSHOTS where that is set (the
pictures of docs/interactive.md: OBJSEARCH_SCREENSHOTS=docs/figures), else into the system's temporary folder,
so that a test run leaves the checkout as it was."""
from __future__ import annotations

import json
import os
import socket
import tempfile
import threading
import time
from pathlib import Path

import pytest

from test_web_browser import PHONE, browser  # noqa: F401 - the browser fixture, shared
from web_helpers import HOLD, SCENARIOS, held_robot_factory, web_app

pytestmark = pytest.mark.browser

DESKTOP = {"width": 1280, "height": 900}
SCREENSHOTS = Path(os.environ.get("OBJSEARCH_SCREENSHOTS") or Path(tempfile.gettempdir()) / "objsearch-screenshots")
MISSION_TIMEOUT = 90_000  # ms
EMPTY_PLACE = "f3-lab-kitchen-table-north"  # where the robot starts: no cup on that table


class Served:
    """uvicorn serving the app in a thread of this process, on one port for the module (stop, start again)."""

    def __init__(self, runs: Path, robot_factory=held_robot_factory):
        self.runs, self.robot_factory = runs, robot_factory
        probe = socket.socket()
        probe.bind(("127.0.0.1", 0))
        self.port = probe.getsockname()[1]
        probe.close()
        self.url = f"http://127.0.0.1:{self.port}/"
        self.server = self.thread = None

    def start(self) -> None:
        import uvicorn

        sock = socket.socket()
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(("127.0.0.1", self.port))
        app = web_app(self.runs, self.robot_factory, scenario=SCENARIOS / "sandwich_mission.yaml")
        self.server = uvicorn.Server(uvicorn.Config(app, log_level="warning", timeout_graceful_shutdown=1))
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [sock]}, daemon=True)
        self.thread.start()
        while not self.server.started:
            if not self.thread.is_alive():
                raise RuntimeError("the server did not start")
            self.thread.join(0.05)

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(30)

    def hold(self, held: bool) -> None:
        (self.runs / HOLD).touch() if held else (self.runs / HOLD).unlink(missing_ok=True)


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    runs = tmp_path_factory.mktemp("interactive") / "runs"
    runs.mkdir()
    served = Served(runs)
    served.start()
    yield served
    served.hold(False)
    served.stop()


@pytest.fixture
def page_at(browser, served):  # noqa: F811
    pages = []

    def open_page(viewport: dict):
        page = browser.new_page(viewport=viewport)
        page.errors = []
        page.on("pageerror", lambda error: page.errors.append(str(error)))
        page.goto(served.url)
        page.wait_for_selector("#strategy option", state="attached")
        pages.append(page)
        return page

    yield open_page
    for page in pages:
        assert not page.errors, page.errors
        page.close()
    served.hold(False)


def ask_for(page, term: str) -> None:
    page.fill("#term", term)
    page.click("#search button[type=submit]")
    page.wait_for_selector("#locations li.location")


def row(page, location: str):
    return page.locator(f"#locations li.location[data-id='{location}']")


def probability(page, location: str) -> float:
    facts = row(page, location).locator(".facts").inner_text()
    return float(facts.split("P ")[1].split()[0])


def shoot(page, name: str) -> None:
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SCREENSHOTS / f"interactive_{name}.png"), full_page=False)


def no_sideways_scroll(page) -> bool:
    return page.evaluate("document.documentElement.scrollWidth <= window.innerWidth")


def test_after_a_mission_that_missed_the_list_shows_what_it_saw_and_missed(page_at):
    page = page_at(DESKTOP)
    ask_for(page, "cup")
    assert row(page, "cup-f3-office").count() == 1  # a known cup of the map: in the world, where the map saw it
    before = probability(page, EMPTY_PLACE)
    assert "known: by cost alone" in row(page, "cup-f3-office").inner_text()
    assert "U = 1/(atan(0) + 0.01) = 100" in row(page, EMPTY_PLACE).inner_text()  # the start's EU explained
    page.select_option("#strategy", "optimal")  # each order explained in words on the page, no code names
    assert "dynamic programming over subsets up to" in page.inner_text("#strategy-help")
    assert "EXACT_LIMIT" not in page.inner_text("#strategy-help")
    page.select_option("#strategy", "paper-eu")
    page.wait_for_selector(f"#locations li.location[data-id='{EMPTY_PLACE}']")
    row(page, EMPTY_PLACE).locator("button.fetch").click()
    page.wait_for_selector("#state.succeeded", timeout=MISSION_TIMEOUT)
    log = page.inner_text("#log")
    assert f"looked at {EMPTY_PLACE}: nothing yet" in log and "missed at" in log  # the miss, with its reason
    assert "picking up the Cup" in log and "putting the Cup down" in log  # the whole mission, not up to "found"
    page.wait_for_function(f"!document.querySelector(\"li.location[data-id='{EMPTY_PLACE}'] .facts\")"
                           f".innerText.includes('P {before:.3f}')")  # the list, ranked again after the mission
    found = json.loads(page.evaluate("JSON.stringify(page.mission.report)"))["attempts"][-1]["candidate"]
    assert probability(page, EMPTY_PLACE) < before
    assert "still here: P 1.00" in row(page, found).inner_text()
    report = page.inner_text("#report")
    assert "Delivered" in report and f"nothing there: {EMPTY_PLACE}" in report
    shoot(page, "list_after_miss")


def test_start_and_delivery_are_picked_on_the_floor_plan(page_at, served):
    page = page_at(DESKTOP)
    page.click("#places-box summary")
    page.select_option("#picker-floor", "2")
    page.wait_for_selector("#picker svg[data-floor='2']")
    page.check("input[name=pick][value=start-place]")
    page.click("#picker .place[data-place='f2-kitchen-table-north']", force=True)
    page.check("input[name=pick][value=deliver-place]")
    page.click("#picker .place[data-place='f2-lab-table-north']", force=True)
    assert page.input_value("#start-place") == "f2-kitchen-table-north"
    assert page.input_value("#deliver-place") == "f2-lab-table-north"
    assert page.locator("#picker .place.start").count() == 1 and page.locator("#picker .place.deliver").count() == 1
    shoot(page, "start_and_delivery")
    ask_for(page, "cup")
    first = page.locator("#locations li.location").first
    assert first.get_attribute("data-id") == "cup-f2-kitchen" and "cost 0.0 m" in first.inner_text()
    first.locator("button.fetch").click()
    page.wait_for_selector("#state.succeeded", timeout=MISSION_TIMEOUT)
    mission_id = page.inner_text("#mission-id")
    report = json.loads((served.runs / mission_id / "report.json").read_text())
    assert report["success"] and report["rooms_visited"] == ["f2-kitchen"]
    assert page.evaluate("page.mission.start") == "f2-kitchen-table-north"
    assert page.evaluate("page.mission.deliver") == "f2-lab-table-north"
    assert "driving to" in page.inner_text("#log") or "carrying the Cup back" in page.inner_text("#log")


def test_a_running_mission_is_stopped_and_the_one_queued_behind_it_runs(page_at, served):
    page = page_at(DESKTOP)
    served.hold(True)
    ask_for(page, "cup")
    page.locator("#locations li.location").first.locator("button.fetch").click()
    page.wait_for_selector("#state.running")
    page.wait_for_function("document.querySelector('#action').innerText.startsWith('driving to')")
    running = page.inner_text("#mission-id")
    assert page.locator("#tree .node.RUNNING").count() > 0
    page.check("#queue")
    page.locator("#locations li.location").nth(1).locator("button.fetch").click()
    page.wait_for_selector("#message >> text=queued behind")
    queued = page.inner_text("#message").split()[1]  # "mission 0004-cup is queued behind 0003-cup."
    assert queued > running
    page.click("#history-box summary")
    page.wait_for_selector("#history li.queued")
    shoot(page, "queue")
    started = time.monotonic()
    page.click("#cancel")
    page.wait_for_selector("#state.cancelled", timeout=MISSION_TIMEOUT)
    assert time.monotonic() - started < 10
    assert "Cancelled" in page.inner_text("#report") and "stopped by the user" in page.inner_text("#report")
    shoot(page, "stopped")
    run_dir = served.runs / running
    assert {"report.json", "events.jsonl", "manifest.json", "semantic_map.owl"} <= {p.name for p in run_dir.iterdir()}
    assert json.loads((run_dir / "report.json").read_text())["failure"]["reason"] == "interrupted"
    served.hold(False)
    page.wait_for_selector(f"#history li.succeeded[data-id='{queued}']", timeout=MISSION_TIMEOUT)  # it ran next


def test_on_a_phone_the_page_follows_the_mission(page_at, served):
    page = page_at(PHONE)
    served.hold(True)
    ask_for(page, "cup")
    assert no_sideways_scroll(page)
    page.locator("#locations li.location").nth(2).locator("button.fetch").click()
    page.wait_for_function("document.querySelector('#action').innerText.startsWith('driving to')")
    top = page.evaluate("document.querySelector('#mission').getBoundingClientRect().top")
    assert -5 <= top <= 60  # the live view is where the page went
    assert not page.evaluate("document.querySelector('#results').open")  # the list folded away
    assert no_sideways_scroll(page)
    assert " m left" in page.inner_text("#action")
    shoot(page, "phone_mission")
    served.hold(False)
    page.wait_for_selector("#state.succeeded", timeout=MISSION_TIMEOUT)
    assert no_sideways_scroll(page)


def test_a_lost_server_is_shown_and_the_history_survives_its_restart(page_at, served):
    page = page_at(DESKTOP)
    page.click("#history-box summary")
    page.wait_for_selector("#history li.past")
    before = page.locator("#history li.past").count()
    served.stop()
    page.wait_for_selector("#connection:not([hidden])", timeout=15_000)
    assert "connection lost, retrying" in page.inner_text("#connection")
    shoot(page, "connection_lost")
    served.start()
    page.wait_for_selector("#connection[hidden]", state="attached", timeout=15_000)
    page.reload()
    page.click("#history-box summary")
    page.wait_for_selector("#history li.past")
    states = page.locator("#history li.past .state").all_inner_texts()
    assert len(states) == before and "cancelled" in states and "succeeded" in states
    shoot(page, "history")
