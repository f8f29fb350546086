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
