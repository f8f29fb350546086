"""The README's screenshots of the web page: the list, a live mission and its report (docs/figures/web_*.png).

    .venv/bin/python scripts/web_screenshots.py [--scenario scenarios/cup_mission.yaml] [--pick cup-f2-lab]

Starts `python -m executive serve` (the Drake robot) on a free port with a fresh runs directory, drives headless
Chromium (/usr/bin/chromium) through Playwright at a tablet's width and a phone's: asks for a mug, picks the
location, waits for the first camera image and then for the report.
"""
from __future__ import annotations

import argparse
import re
import signal
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ROOT / "docs" / "figures"
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]
TABLET, PHONE = {"width": 1280, "height": 860}, {"width": 390, "height": 844}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "cup_mission.yaml")
    parser.add_argument("--term", default="mug")
    parser.add_argument("--pick", default="cup-f2-lab", help="the location to fetch from")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as runs:
        server = subprocess.Popen([sys.executable, "-m", "executive", "serve", "--scenario", str(args.scenario),
                                   "--port", "0", "--runs", runs, "--no-meshcat"], cwd=ROOT, stdout=subprocess.PIPE,
                                  text=True)
        assert server.stdout is not None
        url = re.search(r"http://[^/]+/", server.stdout.readline())
        threading.Thread(target=server.stdout.read, daemon=True).start()
        try:
            assert url is not None, "serve did not start"
            shoot(url.group(0), args.term, args.pick)
        finally:
            server.send_signal(signal.SIGINT)
            server.wait(60)


def shoot(url: str, term: str, pick: str) -> None:
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path="/usr/bin/chromium", args=CHROMIUM_FLAGS)
        phone = browser.new_page(viewport=PHONE, device_scale_factor=2)
        phone.goto(url)
        phone.fill("#term", term)
        phone.click("#search button[type=submit]")
        phone.wait_for_selector("#locations li.location img")
        phone.wait_for_timeout(3000)  # the class picture renders on first use
        phone.screenshot(path=str(FIGURES / "web_list_phone.png"))
        page = browser.new_page(viewport=TABLET)
        page.goto(url)
        page.fill("#term", term)
        page.click("#search button[type=submit]")
        page.wait_for_selector("#locations li.location")
        page.wait_for_timeout(1000)
        page.screenshot(path=str(FIGURES / "web_list.png"))
        page.click(f"li.location[data-id='{pick}'] button.fetch")
        page.wait_for_selector("#camera:not([hidden])", timeout=300_000)
        page.wait_for_timeout(4000)
        page.screenshot(path=str(FIGURES / "web_mission.png"))
        page.wait_for_selector("#state.succeeded, #state.failed", timeout=600_000)
        page.wait_for_timeout(1000)
        page.locator("#report").scroll_into_view_if_needed()
        page.screenshot(path=str(FIGURES / "web_report.png"))
        browser.close()


if __name__ == "__main__":
    main()
