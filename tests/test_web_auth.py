"""Access control of the web server (executive/web/auth.py): loopback open, a token beyond it (401 without,
200 with; header, first URL then cookie), and no state change from a page of another origin (403)."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest
from starlette.testclient import TestClient

from executive.commands.serve import access_policy
from executive.web.auth import TOKEN_COOKIE, AccessPolicy, is_loopback
from web_helpers import CUP_MISSION, wait_until_finished, web_app

TOKEN = "s3cret-token"
ROOT = Path(__file__).resolve().parents[1]
PROTECTED = ["/", "/api/world", "/api/missions", "/api/missions/0001-Cup", "/api/missions/0001-Cup/events",
             "/runs/0001-Cup/report.json", "/api/locations?object=mug", "/static/app.js"]


@pytest.fixture(scope="module")
def guarded(tmp_path_factory):
    """A token server (as beyond loopback) with one finished mission, shared by the module's tests."""
    runs = tmp_path_factory.mktemp("runs")
    with TestClient(web_app(runs, access=AccessPolicy(TOKEN))) as client:
        created = client.post("/api/missions", json={"object": "mug"}, headers={"X-Objsearch-Token": TOKEN})
        assert created.status_code == 201, created.text
        client.headers["X-Objsearch-Token"] = TOKEN
        wait_until_finished(client, created.json()["id"])
        del client.headers["X-Objsearch-Token"]
        yield client, created.json()["id"]


def fresh(client: TestClient) -> TestClient:
    client.cookies.clear()
    return client


@pytest.mark.parametrize("path", PROTECTED)
def test_without_the_token_every_route_is_401(guarded, path):
    client, mission = guarded
    response = fresh(client).get(path.replace("0001-Cup", mission))
    assert response.status_code == 401 and "token" in response.json()["error"]
    assert fresh(client).get(path.replace("0001-Cup", mission), headers={"Authorization": "Bearer nope"}).status_code == 401


def test_with_the_token_as_a_header_missions_run_files_and_streams_answer(guarded):
    client, mission = guarded
    for headers in ({"Authorization": f"Bearer {TOKEN}"}, {"X-Objsearch-Token": TOKEN}):
        assert fresh(client).get("/api/missions", headers=headers).json()[0]["id"] == mission
        assert fresh(client).get(f"/runs/{mission}/report.json", headers=headers).json()["success"]
        with fresh(client).stream("GET", f"/api/missions/{mission}/events", headers=headers) as stream:
            assert stream.status_code == 200
            kinds = [json.loads(line[6:])["kind"] for line in stream.iter_lines() if line.startswith("data: ")]
        assert kinds[-1] == "end"


def test_the_token_in_the_first_url_becomes_a_cookie_and_leaves_the_address(guarded):
    client, mission = guarded
    first = fresh(client).get(f"/?token={TOKEN}&lang=en", follow_redirects=False)
    assert first.status_code == 303 and first.headers["location"] == "/?lang=en"
    cookie = first.headers["set-cookie"]
    assert f"{TOKEN_COOKIE}={TOKEN}" in cookie and "HttpOnly" in cookie and "samesite=lax" in cookie.lower()
    assert client.get("/").status_code == 200  # the client now sends the cookie
    assert client.get(f"/api/missions/{mission}").json()["state"] == "succeeded"
    assert fresh(client).get("/?token=wrong", follow_redirects=False).status_code == 401


def test_a_post_needs_the_token_too_and_a_foreign_origin_is_refused_even_with_it(guarded):
    client, _ = guarded
    assert fresh(client).post("/api/missions", json={"object": "nothing"}).status_code == 401
    headers = {"X-Objsearch-Token": TOKEN}
    foreign = fresh(client).post("/api/missions", json={"object": "nothing"},
                                 headers={**headers, "Origin": "http://evil.example"})
    assert foreign.status_code == 403 and "evil.example" in foreign.json()["error"]
    same = fresh(client).post("/api/missions", json={"object": "nothing"},
                              headers={**headers, "Origin": "http://testserver"})
    assert same.status_code == 400 and same.json()["field"] == "object"  # through to the API, which names the field


def test_loopback_is_open_but_a_foreign_page_still_cannot_start_a_mission(tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    with TestClient(web_app(runs)) as client:
        assert client.get("/api/missions").status_code == 200 and client.get("/").status_code == 200
        refused = client.post("/api/missions", json={"object": "mug"}, headers={"Origin": "http://evil.example"})
        assert refused.status_code == 403 and client.get("/api/missions").json() == []


def test_the_token_is_required_exactly_beyond_loopback():
    assert is_loopback("127.0.0.1") and is_loopback("::1") and is_loopback("127.8.0.3")
    assert not is_loopback("0.0.0.0") and not is_loopback("::") and not is_loopback("192.168.1.20")
    assert access_policy(None, "127.0.0.1").token is None
    made = access_policy(None, "0.0.0.0").token
    assert made and len(made) >= 32 and made != access_policy(None, "0.0.0.0").token
    assert access_policy("mine", "0.0.0.0").token == "mine" and access_policy("mine", "127.0.0.1").token == "mine"


def _get(url: str, **headers: str) -> int:
    """The status of GET url, following redirects with a browser's cookie jar."""
    opener = urllib.request.build_opener(urllib.request.HTTPCookieProcessor())
    try:
        with opener.open(urllib.request.Request(url, headers=headers), timeout=30) as response:
            return response.status
    except urllib.error.HTTPError as error:
        return error.code


def test_serve_on_all_addresses_prints_a_new_token_once_and_refuses_without_it(tmp_path):
    """The real command: `serve --host 0.0.0.0` answers 401 without the printed token, 200 with it."""
    env = {**os.environ, "DRAKE_ALLOW_NETWORK": "none", "PYTHONUNBUFFERED": "1"}
    process = subprocess.Popen([sys.executable, "-m", "executive", "serve", "--host", "0.0.0.0", "--port", "0",
                                "--scenario", str(CUP_MISSION), "--runs", str(tmp_path / "runs"), "--no-meshcat"],
                               cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 120
        line = ""
        while "serving" not in line and time.monotonic() < deadline:
            line = process.stdout.readline()
            assert line or process.poll() is None, "serve ended before it served"
        address = line.split(" on ", 1)[1].split()[0]
        assert "?token=" in address
        token = address.split("?token=")[1]
        local = address.replace("0.0.0.0", "127.0.0.1").split("?")[0]
        assert _get(local + "api/missions") == 401
        assert _get(local + "api/missions", Authorization=f"Bearer {token}") == 200
        assert _get(local + f"?token={token}") == 200  # the redirect, then the page with the cookie
    finally:
        process.send_signal(signal.SIGINT)
        output, _ = process.communicate(timeout=60)
    assert process.returncode == 130  # the project's Ctrl-C exit (executive/cli.py)
    assert token not in output  # printed once: not again in the access log
