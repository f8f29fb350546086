"""The web server under load: concurrent clients mixing list queries and live event streams while a real
mission runs; prints JSON. Loopback only, bounded, stops by itself.

    .venv/bin/python benchmarks/bench_web_load.py [--clients 50] [--seconds 60] [--scenario FILE]

The server is the real command (`python -m executive serve --host 127.0.0.1 --port 0`, the Drake robot), in a
process of its own. First a mission runs on the idle server (its simulated seconds per wall second: the
baseline). Then `--clients` clients run for `--seconds`: each, over and over, either asks a list query (the
missions, the world, an object's locations, a word, a floor plan) or follows the running mission's event stream
for a few seconds, while missions run back to back (the loaded rate: of those wholly under load). Figures:
requests/s, latency p50/p99 of the list queries (and of a stream's first record), errors (any status >= 400
or failed connection; the goal is 0), the server's resident memory before and after (/proc/PID/status, the
server process alone: missions run in child processes), and the missions' simulated-time rate under load
against the idle one. Timings on a shared machine are relative only.
"""
from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("DRAKE_ALLOW_NETWORK", "none")

from benchmarks.bench_web import start_server  # noqa: E402 - after the path is set

LIST_QUERIES = ("/api/missions", "/api/world", "/api/locations?object=mug", "/api/locations?object=mug&strategy=nearest",
                "/api/objects?q=cup", "/api/floors/2.svg")
STREAM_SHARE = 0.2  # of a client's turns: follow the live stream instead of a list query
STREAM_SECONDS = (2.0, 6.0)  # how long a client follows a stream
MISSION_OBJECT = "mug"
MISSION_TIMEOUT = 900.0
WHOLLY = 0.95  # share of a mission's time under load for its rate to count as the loaded one


@dataclass
class Tally:
    latencies: list[float] = field(default_factory=list)  # s, list queries
    first_events: list[float] = field(default_factory=list)  # s, from opening a stream to its first record
    requests: int = 0
    streams: int = 0
    stream_records: int = 0
    errors: dict[str, int] = field(default_factory=dict)

    def error(self, what: str) -> None:
        self.errors[what] = self.errors.get(what, 0) + 1


def resident_kib(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def percentile(values: list[float], fraction: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(fraction * len(ordered)))] if ordered else float("nan")


async def start_mission(client) -> str:
    response = await client.post("/api/missions", json={"object": MISSION_OBJECT})
    if response.status_code == 409:  # one runs already: the next starts when it ends
        return response.json()["running"]
    response.raise_for_status()
    return response.json()["id"]


async def finished(client, mission_id: str) -> dict:
    while True:
        mission = (await client.get(f"/api/missions/{mission_id}")).json()
        if mission["state"] in ("succeeded", "failed"):
            return mission
        await asyncio.sleep(0.5)


def rate_of(mission: dict) -> float:
    report = mission["report"] or {}
    return report["sim_time"] / report["wall_time"] if report.get("wall_time") else float("nan")


async def client_loop(http, current: dict, tally: Tally, until: float, rng: random.Random) -> None:
    while time.monotonic() < until:
        try:
            if rng.random() < STREAM_SHARE and current.get("id"):
                await follow_stream(http, current["id"], tally, rng, until)
            else:
                path = rng.choice(LIST_QUERIES)
                started = time.perf_counter()
                response = await http.get(path)
                tally.latencies.append(time.perf_counter() - started)
                tally.requests += 1
                if response.status_code >= 400:
                    tally.error(f"{path}: {response.status_code}")
        except Exception as error:  # noqa: BLE001 - a failed request is a figure, not the end of the benchmark
            tally.error(type(error).__name__)


async def follow_stream(http, mission_id: str, tally: Tally, rng: random.Random, until: float) -> None:
    stop = min(time.monotonic() + rng.uniform(*STREAM_SECONDS), until)
    started = time.perf_counter()
    first = True
    async with http.stream("GET", f"/api/missions/{mission_id}/events") as response:
        tally.streams += 1
        tally.requests += 1
        if response.status_code >= 400:
            tally.error(f"events: {response.status_code}")
            return
        lines = response.aiter_lines()
        while time.monotonic() < stop:
            try:
                line = await asyncio.wait_for(lines.__anext__(), max(stop - time.monotonic(), 0.01))
            except (asyncio.TimeoutError, StopAsyncIteration):
                return
            if line.startswith("data: "):
                if first:
                    tally.first_events.append(time.perf_counter() - started)
                    first = False
                tally.stream_records += 1


async def missions_back_to_back(http, current: dict, until: float, done: list[tuple[dict, float]]) -> None:
    """Missions one after another for the load's stretch (the one still running at its end is waited for), each
    with the share of its time that was under load."""
    while time.monotonic() < until:
        started = time.monotonic()
        current["id"] = await start_mission(http)
        mission = await finished(http, current["id"])
        ended = time.monotonic()
        done.append((mission, (min(ended, until) - started) / (ended - started)))


async def run(base: str, pid: int, clients: int, seconds: float) -> dict:
    import httpx2 as httpx

    limits = httpx.Limits(max_connections=clients + 8, max_keepalive_connections=clients + 8)
    async with httpx.AsyncClient(base_url=base, timeout=60.0, limits=limits) as http:
        started = time.monotonic()
        idle_mission = await finished(http, await start_mission(http))
        idle_seconds = time.monotonic() - started
        memory_before = resident_kib(pid)
        tally, current, loaded_missions = Tally(), {}, []
        until = time.monotonic() + seconds
        rng = random.Random(0)
        load_started = time.monotonic()
        missions = asyncio.create_task(missions_back_to_back(http, current, until, loaded_missions))
        await asyncio.sleep(0.5)  # the first mission is registered before the clients ask for its stream
        await asyncio.gather(*(client_loop(http, current, tally, until, random.Random(rng.random()))
                               for _ in range(clients)))
        load_seconds = time.monotonic() - load_started
        await asyncio.wait_for(missions, MISSION_TIMEOUT)
        memory_after = resident_kib(pid)
    loaded_rates = [rate_of(mission) for mission, share in loaded_missions if mission["report"] and share >= WHOLLY]
    idle_rate = rate_of(idle_mission)
    return {
        "clients": clients, "seconds": round(load_seconds, 1),
        "requests": tally.requests, "requests_per_s": round(tally.requests / load_seconds, 1),
        "list_p50_ms": round(percentile(tally.latencies, 0.5) * 1000, 1),
        "list_p99_ms": round(percentile(tally.latencies, 0.99) * 1000, 1),
        "streams": tally.streams, "stream_records": tally.stream_records,
        "stream_first_record_p50_ms": round(percentile(tally.first_events, 0.5) * 1000, 1),
        "stream_first_record_p99_ms": round(percentile(tally.first_events, 0.99) * 1000, 1),
        "errors": sum(tally.errors.values()), "error_kinds": tally.errors,
        "server_rss_mib_before": round(memory_before / 1024, 1), "server_rss_mib_after": round(memory_after / 1024, 1),
        "idle_mission": {"state": idle_mission["state"], "sim_time": idle_mission["report"]["sim_time"],
                         "wall_time": idle_mission["report"]["wall_time"], "sim_per_wall": round(idle_rate, 2),
                         "seconds_to_end": round(idle_seconds, 1)},
        "loaded_missions": [{"state": m["state"], "sim_time": m["report"]["sim_time"], "wall_time": m["report"]["wall_time"],
                             "share_under_load": round(share, 2)} for m, share in loaded_missions if m["report"]],
        "loaded_sim_per_wall": round(statistics.mean(loaded_rates), 2) if loaded_rates else None,
        "loaded_vs_idle": round(statistics.mean(loaded_rates) / idle_rate, 2) if loaded_rates else None,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "cup_mission.yaml")
    parser.add_argument("--server-log", type=Path, metavar="FILE", help="the server's log (default: none kept)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="objsearch-load-") as runs:
        process, base, startup = start_server(Path(runs), "--scenario", str(args.scenario), log=args.server_log)
        try:
            figures = asyncio.run(run(base, process.pid, args.clients, args.seconds))
        finally:
            if process.poll() is not None:
                print(f"the server ended on its own, exit code {process.returncode}", file=sys.stderr)
            process.send_signal(signal.SIGINT)
            try:
                process.wait(60)
            except subprocess.TimeoutExpired:
                process.kill()
    print(json.dumps({"benchmark": "web_load", "scenario": args.scenario.name, "server_start_s": round(startup, 1),
                      **figures, "note": "a shared, loaded machine: timings are relative only"}, indent=2))


if __name__ == "__main__":
    main()
