"""Missions of the web server: one at a time (others queued behind it on request), each in a child process, its
events fanned out to the browsers; a user's cancel stops it as Ctrl-C stops `run`.

A mission runs `executive.mission.runner.run_mission` in a process of its own (forked from a forkserver that has the
runner imported, so it starts in a fraction of a second with a main thread of its own): a crash, a signal or a
hung simulation there never takes the server down. The child sends every event of the runner's listener hook
(and the progress records) through a pipe; a reader thread in the server hands them to the event loop, which
keeps them (for browsers that connect later) and passes them on to every subscriber (server-sent events).
All mission state changes in the event loop's thread only.

Run folders live under the server's runs directory, one per mission (`0007-cup`), each a run directory the
runner claims (executive/run_directory.py). Missions of earlier servers on the same directory are listed too.
"""
from __future__ import annotations

import asyncio
import collections
import contextlib
import json
import logging
import multiprocessing
import os
import re
import signal
import threading
import time
from dataclasses import dataclass, field, replace
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any, Callable, Literal

from executive.contract.results import MissionReport, ReportVersionError
from executive.contract.robot import Robot
from executive.errors import InputError
from executive.mission.runner import RobotFactory, drake_robot, run_mission
from executive.mission.scenario import MissionSetup, Scenario, ScenarioError, load_scenario, with_places
from executive.stop_signals import StopRequested
from trees.blackboard_keys import Task

log = logging.getLogger(__name__)

State = Literal["queued", "running", "succeeded", "failed", "cancelled"]
FINISHED: tuple[State, ...] = ("succeeded", "failed", "cancelled")
CANCEL_SIGNAL = signal.SIGINT  # what a user's cancel sends the mission: its report says "interrupted" (SIGINT)
RUN_NAME = re.compile(r"^(\d{4,})-[a-z0-9-]+$")  # a mission's run folder: sequence number and object
STOP_GRACE = 20.0  # seconds a stopped mission has to write its report before it is killed
FORKSERVER_PRELOAD = ["executive.mission.runner", "executive.web.missions"]


@dataclass(frozen=True)
class WorldSource:
    """The server's world: the scenario file, the files that override its own, the experience store its
    missions share (so that what one mission saw informs the next one's ranking). The map's known objects are
    in the world where the map last saw them (the scenario's `map_objects`), so that every known object the
    list offers is there to be found, unless the scenario moved or removed it."""

    scenario: Path
    map_path: Path | None = None
    commonsense_path: Path | None = None
    experience: Path | None = None

    def load(self) -> Scenario:
        """The scenario with the overrides (ScenarioError for bad input)."""
        scenario = load_scenario(self.scenario)
        return replace(scenario, map_path=self.map_path or scenario.map_path,
                       commonsense_path=self.commonsense_path or scenario.commonsense_path,
                       experience_db=scenario.experience_db or self.experience, map_objects=True)


@dataclass(frozen=True)
class ChildRequest:
    """What the child process needs (pickled to it)."""

    source: WorldSource
    concept: str
    out_dir: Path
    order: str
    first: str | None
    meshcat: bool
    robot_factory: RobotFactory | None  # None: the Drake robot; tests pass tests/fake_robot.py's (importable)
    start: str | None = None  # the place the robot starts at instead of the scenario's
    deliver: str | None = None  # the place it delivers at instead of the scenario's


def meshcat_url(robot: Robot) -> str | None:
    """The Meshcat viewer's address of a Drake robot created with meshcat=True."""
    viewer = getattr(getattr(robot, "sim", None), "meshcat", None)
    return viewer.web_url() if viewer is not None else None


def run_child(request: ChildRequest, connection: Connection) -> None:
    """The child process: run the mission, sending every event, and finally its report or its error."""
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s",
                        datefmt="%H:%M:%S")

    def send(record: dict[str, Any]) -> None:
        connection.send_bytes(json.dumps(record, default=str).encode("utf-8"))

    factory = request.robot_factory or drake_robot

    def robot_factory(setup: MissionSetup, out_dir: Path, meshcat: bool) -> Robot:
        robot = factory(setup, out_dir, meshcat)
        if (url := meshcat_url(robot)) is not None:
            send({"kind": "meshcat", "url": url})
        return robot

    end: dict[str, Any] = {"kind": "end"}
    try:
        scenario = with_places(request.source.load(), request.start, request.deliver)
        report = run_mission(scenario, request.out_dir, meshcat=request.meshcat, order=request.order,
                             first=request.first, fetch=Task(request.concept), robot_factory=robot_factory,
                             progress=False, listener=send)
        end["report"] = report.to_dict()
    except StopRequested as stop:
        end["error"] = f"stopped: {stop.reason} ({signal.Signals(stop.signum).name})"
        with contextlib.suppress(OSError, ValueError, ReportVersionError):  # the report the stop wrote
            report_json = json.loads((request.out_dir / "report.json").read_text(encoding="utf-8"))
            end["report"] = MissionReport.from_json(report_json).to_dict()
    except (InputError, ScenarioError) as error:
        end["error"] = str(error)
    except Exception as error:  # noqa: BLE001 - reported to the server, which stays up
        log.exception("the mission failed")
        end["error"] = f"{type(error).__name__}: {error}"
    try:
        send(end)
    except OSError:
        log.warning("the server is gone; the mission's outputs are in %s", request.out_dir)
    finally:
        connection.close()


def ended_state(report: dict[str, Any] | None) -> State:
    """How a mission with `report` ended: succeeded, failed, or cancelled (stopped by SIGINT, `CANCEL_SIGNAL`;
    the server's own stop sends SIGTERM, a failure "terminated")."""
    if report and report.get("success"):
        return "succeeded"
    failure = (report or {}).get("failure") or {}
    return "cancelled" if failure.get("reason") == "interrupted" else "failed"


def exit_text(code: int | None) -> str:
    if code is not None and code < 0:
        return f"the mission's process was killed by {signal.Signals(-code).name}"
    return f"the mission's process ended with exit code {code} before reporting"


@dataclass
class Mission:
    """One mission of the server (live, or found in the runs directory)."""

    id: str
    object: str
    location: str | None
    strategy: str
    run_dir: Path
    start: str | None = None  # the place the robot starts at (None: the scenario's)
    deliver: str | None = None  # the place it delivers at (None: the scenario's)
    state: State = "queued"
    created: float = field(default_factory=time.time)
    report: dict[str, Any] | None = None
    error: str | None = None
    meshcat: str | None = None
    tree: dict[str, Any] | None = None  # the mission tree's structure (name, type, children)
    progress: dict[str, Any] | None = None  # the latest progress record
    records: list[dict[str, Any]] | None = field(default_factory=list)  # None: in the run folder's events.jsonl
    subscribers: set[asyncio.Queue] = field(default_factory=set)
    cancel_requested: bool = False  # the user cancelled it: it ends "cancelled", whatever its report says

    @property
    def finished(self) -> bool:
        return self.state in FINISHED

    def to_json(self) -> dict[str, Any]:
        return {"id": self.id, "object": self.object, "location": self.location, "strategy": self.strategy,
                "start": self.start, "deliver": self.deliver, "state": self.state, "created": self.created,
                "progress": self.progress, "report": self.report, "error": self.error, "meshcat": self.meshcat,
                "tree": self.tree, "events": f"/api/missions/{self.id}/events", "files": f"/runs/{self.id}/"}

    def with_picture(self, record: dict[str, Any]) -> dict[str, Any]:
        """A perception record with `picture`: the URL of its camera image with the detections drawn in (the
        Drake robot's `<image>_detections.png`), else of the raw image."""
        images = record.get("images") if record.get("kind") == "perception" else None
        if not images:
            return record
        raw = Path(images[-1]).name
        annotated = f"{Path(raw).stem}_detections.png"
        chosen = annotated if (self.run_dir / "camera" / annotated).is_file() else raw
        return {**record, "picture": f"/runs/{self.id}/camera/{chosen}"}

    def backlog(self) -> list[dict[str, Any]]:
        """Every record so far, numbered (`seq`), from memory or from the run folder."""
        if self.records is not None:
            return list(self.records)
        records = []
        try:
            lines = (self.run_dir / "events.jsonl").read_text(encoding="utf-8").splitlines()
        except OSError:
            lines = []
        for line in lines:
            try:
                records.append({**self.with_picture(json.loads(line)), "seq": len(records) + 1})
            except json.JSONDecodeError:
                continue  # a killed run's partial last line
        return records + [self.end_record(len(records) + 1)]

    def end_record(self, seq: int) -> dict[str, Any]:
        return {"kind": "end", "seq": seq, "state": self.state, "report": self.report, "error": self.error}


class MissionBusyError(RuntimeError):
    def __init__(self, running: Mission):
        super().__init__(f"mission {running.id} is {running.state}; one mission at a time (or ask to queue it)")
        self.running = running


class MissionOverError(RuntimeError):
    """A cancel for a mission that has already ended."""


class MissionManager:
    """Starts missions (one at a time; queued ones in order as the running one ends), cancels them, keeps their
    records, and streams them to subscribers.

    `on_finished(mission)` runs in the event loop's thread when a mission has ended (the server reloads the
    knowledge it shares with the mission and takes in its camera images)."""

    def __init__(self, source: WorldSource, runs_dir: Path, *, meshcat: bool = False,
                 robot_factory: RobotFactory | None = None,
                 on_finished: Callable[[Mission], None] = lambda mission: None):
        self.source, self.runs_dir, self.meshcat = source, runs_dir, meshcat
        self.robot_factory, self.on_finished = robot_factory, on_finished
        self._missions: dict[str, Mission] = {}
        self._queue: collections.deque[Mission] = collections.deque()
        self._stopping = False  # the server is stopping: nothing queued starts
        self._processes: dict[str, multiprocessing.process.BaseProcess] = {}
        self._loop: asyncio.AbstractEventLoop | None = None
        self._context = multiprocessing.get_context("forkserver")
        self._context.set_forkserver_preload(FORKSERVER_PRELOAD)
        self._load_earlier()

    # --- the runs directory ---------------------------------------------------------------------
    def _load_earlier(self) -> None:
        """The missions an earlier server left in the runs directory."""
        for run_dir in sorted(p for p in self.runs_dir.iterdir() if p.is_dir() and RUN_NAME.match(p.name)):
            report, error = None, "the run did not finish (no report.json)"
            try:  # the page reads the report's fields: one of an earlier version is read into this one's
                record = json.loads((run_dir / "report.json").read_text(encoding="utf-8"))
                report = MissionReport.from_json(record).to_dict()
            except (OSError, json.JSONDecodeError):
                pass
            except ReportVersionError as refused:
                error = str(refused)
            mission = Mission(run_dir.name, report["object_class"] if report else run_dir.name.split("-", 1)[1],
                              report.get("first") if report else None,
                              report.get("order", "") if report else "", run_dir, records=None)
            mission.created = run_dir.stat().st_mtime
            mission.report = report
            mission.state = ended_state(report)
            mission.error = None if report else error
            self._missions[mission.id] = mission

    def _new_id(self, concept: str) -> str:
        names = {p.name for p in self.runs_dir.iterdir()} | set(self._missions)
        numbers = [int(m.group(1)) for name in names if (m := RUN_NAME.match(name))]
        return f"{max(numbers, default=0) + 1:04d}-{re.sub(r'[^a-z0-9]+', '-', concept.lower()).strip('-')}"

    # --- missions -------------------------------------------------------------------------------
    def attach(self, loop: asyncio.AbstractEventLoop) -> None:
        """The event loop the records are handed to (the server's)."""
        self._loop = loop

    def get(self, mission_id: str) -> Mission | None:
        return self._missions.get(mission_id)

    def missions(self) -> list[Mission]:
        return sorted(self._missions.values(), key=lambda m: m.id)

    def active(self) -> Mission | None:
        """The mission running (its process started, not yet finished), else the first one queued."""
        return next((self._missions[i] for i in self._processes), None) or next(iter(self._queue), None)

    def start(self, concept: str, location: str | None, order: str, tree: dict[str, Any] | None = None, *,
              start: str | None = None, deliver: str | None = None, queue: bool = False) -> Mission:
        """A mission for `concept` (searching `location` first, if given; from place `start`, delivering at place
        `deliver`, if given), started now; while one runs, queued behind it with `queue`, else MissionBusyError."""
        if self._loop is None:
            raise RuntimeError("the mission manager has no event loop (attach it first)")
        running = self.active()
        if running is not None and not queue:
            raise MissionBusyError(running)
        mission_id = self._new_id(concept)
        mission = Mission(mission_id, concept, location, order, self.runs_dir / mission_id, start, deliver, tree=tree)
        self._missions[mission_id] = mission
        if running is not None:
            self._queue.append(mission)
            log.info("mission %s: %s queued behind %s", mission_id, concept, running.id)
            return mission
        self._launch(mission)
        return mission

    def cancel(self, mission_id: str) -> Mission:
        """Stop a running mission (it writes its report, "interrupted", and ends "cancelled") or take a queued
        one off the queue; MissionOverError for one that has ended."""
        mission = self._missions[mission_id]
        if mission.finished:
            raise MissionOverError(f"mission {mission_id} has already ended ({mission.state})")
        mission.cancel_requested = True
        if mission in self._queue:
            self._queue.remove(mission)
            self._finish(mission, {"kind": "end", "error": "cancelled before it started"})
            return mission
        if mission.state == "running":  # else its first record sends the signal: the run's handlers are in place
            self._send_cancel(mission)
        return mission

    def _send_cancel(self, mission: Mission) -> None:
        process = self._processes.get(mission.id)
        if process is not None and process.is_alive():
            log.info("cancelling mission %s", mission.id)
            os.kill(process.pid, CANCEL_SIGNAL)

    def _launch(self, mission: Mission) -> None:
        """The mission's child process and the thread that reads its records."""
        mission_id, concept, location, order = mission.id, mission.object, mission.location, mission.strategy
        request = ChildRequest(self.source, concept, mission.run_dir, order, location, self.meshcat,
                               self.robot_factory, mission.start, mission.deliver)
        receiver, sender = self._context.Pipe(duplex=False)
        process = self._context.Process(target=run_child, args=(request, sender), name=f"mission {mission_id}")
        process.start()
        sender.close()
        self._processes[mission_id] = process
        threading.Thread(target=self._read, args=(mission, process, receiver), name=f"reader {mission_id}",
                         daemon=True).start()
        log.info("mission %s: %s%s, %s order (pid %s)", mission_id, concept,
                 f" at {location} first" if location else "", order, process.pid)

    def _read(self, mission: Mission, process: multiprocessing.process.BaseProcess, receiver: Connection) -> None:
        """The reader thread: the child's records to the event loop; the end only once the child has exited."""
        assert self._loop is not None
        end: dict[str, Any] | None = None
        while True:
            try:
                record = json.loads(receiver.recv_bytes())
            except (EOFError, OSError):
                break
            if record.get("kind") == "end":
                end = record
            else:
                self._hand_over(self._publish, mission, record)
        receiver.close()
        process.join(STOP_GRACE)
        if process.is_alive():
            process.kill()
            process.join()
        if end is None:
            end = {"kind": "end", "error": exit_text(process.exitcode)}
        self._hand_over(self._finish, mission, end)

    def _hand_over(self, callback: Callable[..., None], *args: Any) -> None:
        """Run `callback(*args)` in the event loop's thread; dropped if the loop has closed (the server is gone)."""
        assert self._loop is not None
        try:
            self._loop.call_soon_threadsafe(callback, *args)
        except RuntimeError:
            log.debug("the event loop has closed; dropping a record of mission %s", args[0].id)

    def _publish(self, mission: Mission, record: dict[str, Any]) -> None:
        if mission.state == "queued":
            mission.state = "running"
            self._publish(mission, {"kind": "state", "state": "running"})
            if mission.cancel_requested:
                self._send_cancel(mission)
        if record["kind"] == "progress":
            mission.progress = record
        elif record["kind"] == "meshcat":
            mission.meshcat = record["url"]
        assert mission.records is not None
        if record["kind"] != "progress":  # the latest progress is kept apart: a late browser needs only that
            record = {**mission.with_picture(record), "seq": len(mission.records) + 1}
            mission.records.append(record)
        for queue in mission.subscribers:
            queue.put_nowait(record)

    def _finish(self, mission: Mission, end: dict[str, Any]) -> None:
        mission.report, mission.error = end.get("report"), end.get("error")
        mission.state = "cancelled" if mission.cancel_requested else ended_state(mission.report)
        self._processes.pop(mission.id, None)
        log.info("mission %s %s%s", mission.id, mission.state, f": {mission.error}" if mission.error else "")
        try:
            self.on_finished(mission)
        except Exception:  # noqa: BLE001 - the mission's record stands whatever the server makes of it
            log.exception("after mission %s", mission.id)
        assert mission.records is not None
        record = mission.end_record(len(mission.records) + 1)
        mission.records.append(record)
        for queue in mission.subscribers:
            queue.put_nowait(record)
        if self._queue and self.active() is self._queue[0] and not self._stopping:
            self._launch(self._queue.popleft())

    def signal_stop(self) -> None:
        """The server is stopping: SIGTERM to a running mission, at once (it stops between two ticks and writes
        its report, "terminated"); nothing queued starts. Does not wait; once is enough."""
        if self._stopping:
            return
        self._stopping = True
        for mission_id, process in list(self._processes.items()):
            if process.is_alive():
                log.info("stopping mission %s", mission_id)
                process.terminate()

    def stop_all(self) -> None:
        """SIGTERM to a running mission (it writes its report, "terminated"), then wait for it; nothing queued
        starts."""
        self.signal_stop()
        for process in list(self._processes.values()):
            process.join(STOP_GRACE)
            if process.is_alive():
                process.kill()
