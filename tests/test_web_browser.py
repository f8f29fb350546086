"""The page in a real browser: headless Chromium (Debian's /usr/bin/chromium, driven by Playwright) against the
server on a local port, the fake robot in the missions' child processes. Type "mug", see the list with floor,
room and cost, pick a location, watch the mission finish and read the report; at tablet and phone widths."""
from __future__ import annotations

import socket
import threading
from pathlib import Path

import pytest

from web_helpers import web_app

pytestmark = pytest.mark.browser

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]
TABLET, PHONE = {"width": 1024, "height": 768}, {"width": 390, "height": 844}
MISSION_TIMEOUT = 90_000  # ms


@pytest.fixture(scope="module")
def browser():
    if not CHROMIUM.is_file():
        pytest.skip(f"{CHROMIUM} is absent (scripts/bootstrap.sh installs Debian's chromium where it runs as root)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="Playwright is not installed (pip install -e .[test])")
    with sync_api.sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_FLAGS)
        yield chromium
        chromium.close()


@pytest.fixture
def server_url(tmp_path):
    """The app served by uvicorn on a free local port, in a thread of this process."""
    import uvicorn

    runs = tmp_path / "runs"
    runs.mkdir()
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    server = uvicorn.Server(uvicorn.Config(web_app(runs), log_level="warning", timeout_graceful_shutdown=1))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    while not server.started:
        if not thread.is_alive():
            raise RuntimeError("the server did not start")
        thread.join(0.05)
    yield f"http://127.0.0.1:{sock.getsockname()[1]}/"
    server.should_exit = True
    thread.join(30)
    sock.close()


def ask_for(page, term: str) -> None:
    page.fill("#term", term)
    page.click("#search button[type=submit]")
    page.wait_for_selector("#locations li.location")


@pytest.mark.parametrize("viewport", [TABLET, PHONE], ids=["tablet", "phone"])
def test_ask_for_a_mug_pick_a_location_and_watch_the_mission_deliver_it(browser, server_url, viewport):
    page = browser.new_page(viewport=viewport)
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(server_url)
    ask_for(page, "mug")
    assert "is a Cup" in page.inner_text("#message")
    first = page.locator("#locations li.location").first
    facts = first.inner_text()
    assert "floor 2" in facts and "room type" in facts and "cost" in facts and " m" in facts
    kitchen = page.locator("li.location[data-id=cup-f2-kitchen]")
    assert "201 · f2-kitchen" in kitchen.inner_text()
    assert page.evaluate("document.documentElement.scrollWidth") <= viewport["width"]  # nothing off the side
    kitchen.locator("button.fetch").click()
    page.wait_for_selector("#state.succeeded", timeout=MISSION_TIMEOUT)
    report = page.inner_text("#report")
    assert "Delivered" in report and "found: cup-f2-kitchen" in report
    root = page.locator("#tree .node").first  # the tree's root, coloured by its status
    assert root.inner_text().startswith("Fetch Cup") and root.get_attribute("class") == "node SUCCESS"
    assert page.locator("#plan svg .place.found").count() == 1  # the floor plan marks where it was found
    assert page.locator("#camera").get_attribute("src").startswith("/runs/")
    assert not errors, errors
    page.close()


def test_an_unknown_word_offers_near_terms_that_search_when_tapped(browser, server_url):
    page = browser.new_page(viewport=TABLET)
    page.goto(server_url)
    page.fill("#term", "sandwhich")
    page.click("#search button[type=submit]")
    page.wait_for_selector("#message.error button.suggestion")
    assert "unknown object term 'sandwhich'" in page.inner_text("#message")
    page.click("#message button.suggestion >> text=sandwich")
    page.wait_for_selector("#locations li.location")
    assert "Sandwich" in page.inner_text("#message")
    page.close()

