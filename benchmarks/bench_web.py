"""Latency of the web server's location list, GET /api/locations, over HTTP on the default building: prints JSON.

    .venv/bin/python benchmarks/bench_web.py [--repeats 50] [--objects Cup,Sandwich,...]

The server is the real command, `python -m executive serve --port 0` (the default scenario: the sandwich mission's
world in Kestrel Hall), in a process of its own; an HTTP client here asks for the list of each object in each
strategy.
The first request of an (object, strategy) pair ranks from the robot's start (cold); the list is then kept until
a mission changes the knowledge, so repeated requests (warm) pay for the HTTP round trip, the term lookup and the
JSON. `median_ms` is the median over every warm request of the default strategy (paper-eu), the figure a user
waits for; the cold and warm medians of each strategy are reported too.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("DRAKE_ALLOW_NETWORK", "none")

STRATEGIES = ("paper-eu", "nearest", "most-probable", "optimal")
DEFAULT_OBJECTS = "Cup,Sandwich,Bowl-Eating,Kettle,LaptopComputer,Pen,BookCopy,Stapler"


def start_server(runs: Path, *options: str, log: Path | None = None) -> tuple[subprocess.Popen, str, float]:
    """`serve` on a free port (with more `options`, its log into `log`); its address from the line it prints, and
    how long it took."""
    started = time.perf_counter()
    process = subprocess.Popen([sys.executable, "-m", "executive", "serve", "--port", "0", "--runs", str(runs),
                                "--no-meshcat", *options], cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=log.open("w") if log else subprocess.DEVNULL, text=True)
    assert process.stdout is not None
    line = process.stdout.readline()
    match = re.search(r"http://[^/]+/", line)
    if match is None:
        process.kill()
        raise SystemExit(f"serve did not start: {line!r}")
    threading.Thread(target=process.stdout.read, daemon=True).start()  # uvicorn's access log: never let it block
    return process, match.group(0), time.perf_counter() - started


def main() -> None:
    import httpx2 as httpx  # what starlette.testclient uses too (the test extra installs it)

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=50, help="warm requests per (object, strategy)")
    parser.add_argument("--objects", default=DEFAULT_OBJECTS, help="comma-separated object terms")
    args = parser.parse_args()
    objects = args.objects.split(",")

    cold: dict[str, list[float]] = {s: [] for s in STRATEGIES}
    warm: dict[str, list[float]] = {s: [] for s in STRATEGIES}
    rows = {}
    with tempfile.TemporaryDirectory() as directory:
        process, url, startup_s = start_server(Path(directory))
        try:
            with httpx.Client(base_url=url, timeout=60) as client:
                for strategy in STRATEGIES:
                    for term in objects:
                        for repeat in range(args.repeats + 1):
                            started = time.perf_counter()
                            response = client.get("/api/locations", params={"object": term, "strategy": strategy})
                            elapsed = (time.perf_counter() - started) * 1000
                            response.raise_for_status()
                            (cold if repeat == 0 else warm)[strategy].append(elapsed)
                            rows[term] = len(response.json())
        finally:
            process.send_signal(signal.SIGINT)
            process.wait(30)

    def median(values: list[float]) -> float:
        return round(statistics.median(values), 2)

    print(json.dumps({
        "building": "Kestrel Hall (knowledge/data/default_building.yaml)", "objects": objects,
        "locations_per_object": rows, "startup_s": round(startup_s, 2),
        "median_ms": median(warm["paper-eu"]),
        "cold_median_ms": {s: median(v) for s, v in cold.items()},
        "warm_median_ms": {s: median(v) for s, v in warm.items()},
        "warm_p95_ms": {s: round(sorted(v)[int(0.95 * (len(v) - 1))], 2) for s, v in warm.items()},
        "requests": sum(len(v) for v in (*cold.values(), *warm.values())),
    }, indent=2))


if __name__ == "__main__":
    main()
