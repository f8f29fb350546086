"""One real mission through the web server: the Drake robot in the mission's child process, picked from the list."""
from __future__ import annotations

import cv2
import numpy as np
import pytest
from starlette.testclient import TestClient

from web_helpers import wait_until_finished, web_app

pytestmark = pytest.mark.drake


def test_a_picked_known_cup_is_fetched_by_the_simulated_robot_and_its_crop_joins_the_list(tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    with TestClient(web_app(runs, robot_factory=None)) as client:  # None: the Drake simulation
        rows = client.get("/api/locations", params={"object": "mug"}).json()
        kitchen = next(row for row in rows if row["id"] == "cup-f2-kitchen")
        created = client.post("/api/missions", json={"object": "mug", "location": kitchen["id"]}).json()
        done = wait_until_finished(client, created["id"], timeout=300)
        report = done["report"]
        assert done["state"] == "succeeded", report and report["failure"] or done["error"]
        assert report["attempts"] == [{"strategy": "picked location", "candidate": "cup-f2-kitchen",
                                       "room": "f2-kitchen", "outcome": "found", "leaf": "", "detail": ""}]
        assert report["elevator_rides"] == 0 and report["travel_distance"] > 0
        after = next(row for row in client.get("/api/locations", params={"object": "mug"}).json()
                     if row["id"] == "cup-f2-kitchen")
        crop = cv2.imdecode(np.frombuffer(client.get(after["image"]).content, np.uint8), cv2.IMREAD_COLOR)
        blue = (crop[:, :, 0] > 120) & (crop[:, :, 2] < 80)  # the cup's glaze (BGR): the crop shows the cup
        assert after["image"].startswith("/images/instances/") and blue.mean() > 0.1
        assert crop.shape[:2] != (120, 160)  # a cut-out, not the whole 640 x 480 camera image scaled down
        model = cv2.imdecode(np.frombuffer(client.get("/images/classes/Cup.png").content, np.uint8), cv2.IMREAD_COLOR)
        assert model.shape[:2] == (240, 240) and ((model[:, :, 0] > 120) & (model[:, :, 2] < 80)).mean() > 0.1


def test_the_cup_is_fetched_from_the_page_on_the_default_world(tmp_path):
    """serve's default world (the sandwich mission's, with the map's known cups in it): "cup" on the page, the
    first row fetched by the simulated PR2, delivered."""
    from test_web_browser import CHROMIUM, CHROMIUM_FLAGS, TABLET

    if not CHROMIUM.is_file():
        pytest.skip(f"{CHROMIUM} is absent")
    sync_api = pytest.importorskip("playwright.sync_api", reason="Playwright is not installed")
    from test_web_interactive import Served, shoot

    runs = tmp_path / "runs"
    runs.mkdir()
    served = Served(runs, robot_factory=None)  # None: the Drake simulation
    served.start()
    try:
        with sync_api.sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_FLAGS)
            page = browser.new_page(viewport=TABLET)
            page.goto(served.url)
            page.fill("#term", "cup")
            page.click("#search button[type=submit]")
            first = page.locator("#locations li.location").first
            first.wait_for()
            picked = first.get_attribute("data-id")
            first.locator("button.fetch").click()
            page.wait_for_selector("#state.succeeded, #state.failed", timeout=600_000)
            report = page.inner_text("#report")
            shoot(page, "drake_cup")
            browser.close()
    finally:
        served.stop()
    assert "Delivered" in report and f"found: {picked}" in report, report


def test_a_served_mission_stops_with_the_server_without_a_traceback(tmp_path):
    """SIGTERM to `serve` while the Drake mission runs: the mission stops at once with its report, the server exits
    within its grace period, and nothing on stderr is a traceback."""
    import json
    import re
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    import httpx2 as httpx

    root = Path(__file__).resolve().parents[1]
    process = subprocess.Popen([sys.executable, "-m", "executive", "serve", "--port", "0", "--runs", str(tmp_path),
                                "--no-meshcat"], cwd=root, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        url = re.search(r"http://[^/]+/", process.stdout.readline()).group(0)
        with httpx.Client(base_url=url, timeout=60) as client:
            mission = client.post("/api/missions", json={"object": "cup"}).json()
            deadline = time.monotonic() + 300
            while time.monotonic() < deadline:
                progress = client.get(f"/api/missions/{mission['id']}").json()["progress"]
                if progress and progress.get("tick", 0) > 3:
                    break
                time.sleep(0.3)
        signalled = time.monotonic()
        process.send_signal(signal.SIGTERM)
        _, stderr = process.communicate(timeout=60)
        took = time.monotonic() - signalled
    finally:
        if process.poll() is None:
            process.kill()
    from executive.commands.serve import SHUTDOWN_GRACE

    assert "Traceback" not in stderr, stderr
    assert took < SHUTDOWN_GRACE + 2, took
    report = json.loads((tmp_path / mission["id"] / "report.json").read_text())
    assert report["failure"]["reason"] == "terminated"
