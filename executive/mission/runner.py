"""The mission runner: ticks the mission tree against a robot and records everything a user needs.

Writes to the output directory, a run directory (executive/run_directory.py: locked while the run lasts,
with a manifest of what it wrote, refused if it holds anything else): report.json (atomically, so a
killed run never leaves half a report), events.jsonl (every status change and decision, one JSON object
a line, flushed as it happens), trees/ (the mission trees as .dot, .png and .svg where graphviz is
installed, and a Unicode snapshot of the tree at each change in trees/snapshots.txt), camera/ (the
images behind each perception decision), semantic_map.owl (the robot's belief afterwards: the map's OWL
individuals with every perception event of the mission, saved atomically; opens in Protégé), with meshcat
replay.html, and experience.sqlite (kept and extended across runs into the same directory).

Order of work: claim the directory, resolve and check the scenario, open the experience store; only then
are the earlier run's outputs replaced. SIGINT and SIGTERM at any moment after the claim end the run
with report.json (failure reason "interrupted" or "terminated") and the event log closed; the StopRequested is
raised again afterwards, so the CLI exits 130 or 143. Robot, event log, experience store and lock are
released on every path. The progress line goes to stderr on a terminal only.
"""
from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from contextlib import ExitStack, nullcontext
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, Callable, Protocol, TextIO, runtime_checkable

import py_trees
from py_trees.common import Status
from tqdm import tqdm
from tqdm.contrib.logging import logging_redirect_tqdm

from executive.errors import InputError
from executive.contract.results import NOT_REACHED, SEARCHED, Attempt, Failure, FailureReason, MissionReport
from executive.contract.profile import OTHER, SETUP, TREE_TICKING, WORLD, WRITING, WallProfile
from executive.contract.robot import PlanarPose, Robot, RobotStats
from executive.run_directory import RunDirectory, write_atomic
from executive.mission.scenario import (MissionSetup, Scenario, ScenarioError, mission_start, open_experience,
                                        open_knowledge, resolve)
from executive.stop_signals import StopRequested, StopSignals, signal_name, stop_signals
from knowledge.model import Pose
from knowledge.relations import in_room
from trees import blackboard_keys as keys
from trees.blackboard_keys import Task
from trees.containers import LEFT_OPEN
from trees.context import EventRecorder, MissionContext
from trees.mission import MissionSpec, MissionTree, build_mission_tree, named_subtrees

log = logging.getLogger(__name__)

RobotFactory = Callable[[MissionSetup, Path, bool], Robot]
# Called with every event as events.jsonl gets it, and with "progress" records (below) that the file never sees.
EventListener = Callable[[dict[str, Any]], None]
PROGRESS_EVERY = 20  # ticks between progress-line refreshes (and on every status change)
PROGRESS_INTERVAL = 0.25  # seconds of wall time between "progress" records to a listener (and on every status change)
POSE_STEP = 0.5  # metres the robot moves before the event log gets another "pose" event
TURN_STEP = 0.5  # radians it turns, likewise

RUN_KIND = "run"  # the kind of run directory a mission writes (run_directory.RunDirectory.kind)
EXPERIENCE_FILE = "experience.sqlite"
RUN_OUTPUTS = ("report.json", "events.jsonl", "trees", "camera", "semantic_map.owl", "replay.html")
KEPT_OUTPUTS = tuple(EXPERIENCE_FILE + suffix for suffix in ("", "-wal", "-shm", "-journal"))
TREE_FORMATS = ("dot", "txt", "png", "svg")  # .png and .svg only where graphviz's dot is installed

NAMES_SHOWN = 3  # candidate names a failure summary lists per outcome


@runtime_checkable
class Replayable(Protocol):
    """A robot that can write its Meshcat recording (the Drake robot with meshcat=True)."""

    def save_replay(self, path: Path) -> Path: ...


class EventLog(EventRecorder):
    """The mission's events in memory and in events.jsonl, each stamped with tick, sim time and robot pose.

    Until the robot exists (set-up) events carry the start pose; a robot that fails to answer (it crashed)
    is logged with its last known pose. A `listener` (the web server's pipe) is told every event once the
    file has it, and `tell` sends it records that are not logged; a listener that raises is logged once
    and dropped, so that a vanished listener never stops the mission."""

    def __init__(self, path: Path, start: PlanarPose | None, listener: EventListener | None = None):
        super().__init__()
        self.path = path
        self.listener = listener
        self._handle: TextIO = path.open("w", encoding="utf-8")
        self.robot: Robot | None = None
        self._last_pose = start
        self._last_time = 0.0
        self._last_logged: PlanarPose | None = None
        self.tick = 0

    def _robot_state(self) -> tuple[PlanarPose | None, float]:
        if self.robot is not None:
            try:
                self._last_pose, self._last_time = self.robot.pose(), self.robot.stats().sim_time
            except Exception:  # noqa: BLE001 - a crashed robot must not stop the log from recording the crash
                log.debug("the robot did not report its pose", exc_info=True)
        return self._last_pose, self._last_time

    def track_pose(self) -> None:
        """A "pose" event whenever the robot has moved on since the last event, so the log holds its path."""
        pose, last = self._robot_state()[0], self._last_logged
        if pose is None:
            return
        if last is None or pose.floor != last.floor or math.hypot(pose.x - last.x, pose.y - last.y) >= POSE_STEP \
                or abs(math.remainder(pose.yaw - last.yaw, math.tau)) >= TURN_STEP:
            self.emit("pose")

    def _stamped(self, kind: str, fields: dict[str, Any]) -> dict[str, Any]:
        pose, sim_time = self._robot_state()  # with every event, so that the log alone replays where the robot was
        robot = None if pose is None else {"floor": pose.floor, "x": round(pose.x, 3), "y": round(pose.y, 3),
                                           "yaw": round(pose.yaw, 3)}
        return {"kind": kind, "tick": self.tick, "sim_time": round(sim_time, 4), "robot": robot, **fields}

    def emit(self, kind: str, /, **fields: Any) -> None:
        event = self._stamped(kind, fields)
        self._last_logged = self._last_pose
        self.events.append(event)
        self._handle.write(json.dumps(event, default=str) + "\n")
        self._handle.flush()
        self._notify(event)

    def tell(self, kind: str, /, **fields: Any) -> None:
        """A stamped record for the listener only (the progress line's content), not for the log."""
        if self.listener is not None:
            self._notify(self._stamped(kind, fields))

    def _notify(self, record: dict[str, Any]) -> None:
        if self.listener is None:
            return
        try:
            self.listener(record)
        except Exception:  # noqa: BLE001 - the mission goes on without its listener
            log.warning("the event listener failed; the mission goes on without it", exc_info=True)
            self.listener = None

    def close(self) -> None:
        self._handle.close()


def tree_files(spec: MissionSpec) -> list[str]:
    """The names `dump_trees` may write for a spec (before anything is written, for the run directory)."""
    return [f"{stem}.{fmt}" for stem in named_subtrees(spec) for fmt in TREE_FORMATS]


def dump_trees(spec: MissionSpec, directory: Path, drawn: Path | None = None) -> list[Path]:
    """Each mission tree as .dot and .txt, plus .png and .svg where graphviz's `dot` is on PATH.

    `drawn`: a directory of pictures drawn before, by their dot source's digest (a sweep's: its missions have the
    same trees); a picture of a tree drawn there is copied, not drawn again, as drawing costs seconds a mission."""
    directory.mkdir(parents=True, exist_ok=True)
    dot = shutil.which("dot")
    if dot is None:
        log.warning("graphviz 'dot' is not on PATH: writing .dot files only (scripts/bootstrap.sh installs it)")
    written = []
    for stem, root in named_subtrees(spec).items():
        source = py_trees.display.dot_tree(root, collapse_decorators=False).to_string()
        dot_path = directory / f"{stem}.dot"
        write_atomic(dot_path, source)
        written.append(dot_path)
        write_atomic(directory / f"{stem}.txt", py_trees.display.unicode_tree(root) + "\n")
        written.append(directory / f"{stem}.txt")
        if dot is not None:
            digest = hashlib.sha256(source.encode("utf-8")).hexdigest()
            for fmt in ("png", "svg"):
                target = directory / f"{stem}.{fmt}"
                _draw(dot, dot_path, target, None if drawn is None else drawn / f"{digest}.{fmt}")
                written.append(target)
    return written


def _draw(dot: str, dot_path: Path, target: Path, drawn: Path | None) -> None:
    """Draw the tree of `dot_path` into `target`, or copy `drawn` if the same tree was drawn there before (else
    keep the drawing there too; by rename, so that another worker never copies half a picture)."""
    if drawn is not None and drawn.is_file():
        shutil.copyfile(drawn, target)
        return
    subprocess.run([dot, f"-T{target.suffix[1:]}", str(dot_path), "-o", str(target)], check=True,
                   capture_output=True, timeout=60)
    if drawn is not None:
        drawn.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{drawn.name}.", dir=drawn.parent)
        os.close(fd)
        shutil.copyfile(target, tmp)
        os.replace(tmp, drawn)


class StatusWatcher:
    """After each tick: log every behaviour whose status changed, and snapshot the tree if any did.

    The behaviours are listed once: a mission's tree keeps its shape while it runs (trees.mission builds it whole),
    and py_trees' iterate() resumes a generator per level for each behaviour: on a tree of a mission's size and
    depth (150 behaviours, 9 levels deep on average) ten times the walk of a list, at every tick."""

    def __init__(self, root: py_trees.behaviour.Behaviour, events: EventLog, snapshots: Path):
        self.root, self.events = root, events
        self._behaviours = tuple(root.iterate())
        self._last: dict[Any, Status] = {b.id: b.status for b in self._behaviours}
        self._snapshots = snapshots.open("w", encoding="utf-8")
        self.changes = 0

    def __call__(self, tree: py_trees.trees.BehaviourTree) -> None:
        changed = False
        for behaviour in self._behaviours:
            before = self._last.get(behaviour.id)
            if behaviour.status != before:
                self._last[behaviour.id] = behaviour.status
                changed = True
                self.events.emit("status", behaviour=behaviour.name, type=type(behaviour).__name__,
                                 previous=before.value if before else None, status=behaviour.status.value,
                                 feedback=behaviour.feedback_message)
        if changed:
            self.changes += 1
            self._snapshots.write(f"=== tick {self.events.tick}, sim time {self.events.events[-1]['sim_time']} s ===\n")
            self._snapshots.write(py_trees.display.unicode_tree(self.root, show_status=True) + "\n")
            self._snapshots.flush()

    def close(self) -> None:
        self._snapshots.close()


def drake_robot(setup: MissionSetup, out_dir: Path, meshcat: bool) -> Robot:
    """The default robot: the Drake simulation of the scenario's world."""
    from executive.drake.robot import DrakeRobot  # imported here: Drake is slow to import and not needed for dumps
    from executive.drake.settings import DEFAULT_SETTINGS, with_transit

    settings = DEFAULT_SETTINGS if setup.transit is None else with_transit(setup.transit)
    return DrakeRobot.create(setup.kb.map, setup.world_objects, setup.start, output_dir=out_dir, meshcat=meshcat,
                             settings=settings, articulated=setup.opens_containers())


def clear_mission_blackboard() -> None:
    """Forget every value under the mission's namespace: py_trees' blackboard is process-global, and a
    mission must not read what an earlier one in the same process (the evaluation, a sweep) left there."""
    prefix = keys.NAMESPACE.rstrip("/") + "/"
    for name in [name for name in py_trees.blackboard.Blackboard.storage if name.startswith(prefix)]:
        py_trees.blackboard.Blackboard.unset(name)


def _room_at(setup: MissionSetup, robot: Robot) -> str | None:
    pose = robot.pose()
    semantic_map = setup.kb.map
    level = semantic_map.level_by_floor(pose.floor)
    return in_room(Pose(pose.x, pose.y, level.pose.z), level.name, semantic_map.rooms)


def _collect_images(events: EventLog, camera_dir: Path) -> None:
    """Make sure every image a perception event names is in camera/ (the robot may keep them elsewhere)."""
    camera_dir.mkdir(parents=True, exist_ok=True)
    for event in events.of_kind("perception"):
        for image in event.get("images", []):
            source = Path(image)
            if source.is_file() and source.resolve().parent != camera_dir.resolve():
                shutil.copy2(source, camera_dir / source.name)


def run_mission(scenario: Scenario, out_dir: Path, *, meshcat: bool = False, strategy: str | None = None,
                greedy: bool | None = None, order: str | None = None, robot_factory: RobotFactory | None = None,
                progress: bool = True, first: str | None = None, fetch: Task | None = None,
                listener: EventListener | None = None, drawn_trees: Path | None = None,
                transit: str | None = None) -> MissionReport:
    """Run the scenario's mission to the end (success, failure or an exhausted budget) and report.

    `first`: a place or known instance of the map to search before the strategy's order (MissionSpec.first).
    `fetch`: another object to fetch in the scenario's world than its task's (scenario.resolve).
    `listener`: told every event as it is logged and, at most every PROGRESS_INTERVAL seconds and at each
    status change, a "progress" record that is not logged: `action` (the running leaf), `feedback` (its
    feedback message, e.g. "driving to ... (40%)"), `room`, with the usual tick, sim time and robot pose.
    `drawn_trees`: where pictures of trees drawn before are kept, to copy rather than draw again (dump_trees).
    `transit`: how the simulation runs the robot's drives and rides (executive/drake/settings.py TRANSIT_MODES;
    None: settings.DEFAULT_TRANSIT), handed to the robot factory with the mission's set-up.

    Bad input (ScenarioError, RunDirectoryError, InputError) is raised before anything in `out_dir` changes. A signal
    ends the run with a report and is then raised again as StopRequested. Signals are held throughout,
    except while setting up (where they interrupt at once) and checked between ticks, so that the
    clean-up itself is never cut short."""
    with stop_signals() as signals, signals.held():
        mission = _Mission(scenario, Path(out_dir), meshcat, robot_factory or drake_robot, progress, signals, listener,
                           drawn_trees, transit)
        try:
            with signals.interruptible():
                with mission.profile.timing(SETUP):
                    mission.prepare(strategy, greedy, order, first, fetch)
                mission.start()
            mission.tick_to_end()
        except StopRequested as stop:
            signals.acknowledge()
            mission.stop = stop
        except BaseException as error:
            if signals.pending is not None and not isinstance(error, (InputError, ScenarioError)):
                signals.acknowledge()  # what the signal broke on its way (an import turns it into an ImportError):
                mission.stop = StopRequested(signals.pending)  # the run was stopped, not broken
            elif not mission.begun or not isinstance(error, Exception):
                mission.cleanup.close()  # bad input, found before anything was written: the directory is as it was
                raise
            else:
                log.exception("mission set-up failed")
                what = f"{type(error).__name__}: {error}"
                mission.stopped = Failure(FailureReason.ERROR, f"error during set-up: {what}", "set-up", detail=what)
        report = mission.finish()
        if mission.stop is not None:
            where = f"report: {mission.out_dir / 'report.json'}" if report is not None else \
                f"the run had not started; {mission.out_dir} is unchanged"
            raise StopRequested(mission.stop.signum, where)
        assert report is not None  # finish reports whenever the run began, and it began unless it was stopped
        return report


class _Mission:
    """One mission's run, step by step; every resource it takes is released by `cleanup`."""

    def __init__(self, scenario: Scenario, out_dir: Path, meshcat: bool, robot_factory: RobotFactory,
                 progress: bool, signals: StopSignals, listener: EventListener | None = None,
                 drawn_trees: Path | None = None, transit: str | None = None):
        self.scenario, self.out_dir, self.meshcat, self.drawn_trees = scenario, out_dir, meshcat, drawn_trees
        self.transit = transit
        self.robot_factory, self.progress, self.signals, self.listener = robot_factory, progress, signals, listener
        self.started = time.monotonic()
        self.profile = WallProfile()  # the mission's; the robot's once it is built (start)
        self.cleanup = ExitStack()
        self.run_dir: RunDirectory | None = None
        self.setup: MissionSetup | None = None
        self.spec: MissionSpec | None = None
        self.events: EventLog | None = None
        self.robot: Robot | None = None
        self.root: py_trees.behaviour.Behaviour | None = None
        self.watcher: StatusWatcher | None = None
        self.tree: py_trees.trees.BehaviourTree | None = None
        self.stage = "claiming the output directory"
        self.stopped: Failure | None = None  # why the runner stopped the mission, if it did
        self.stop: StopRequested | None = None
        self.status = "incomplete"  # the manifest's status, set once the report is written

    @property
    def begun(self) -> bool:
        return self.run_dir is not None and self.run_dir.begun

    # --- before anything is written ---------------------------------------------------------
    def prepare(self, strategy: str | None, greedy: bool | None, order: str | None, first: str | None,
                fetch: Task | None) -> None:
        """Claim the directory and check everything; then replace the earlier run's outputs."""
        with self.signals.held():  # a signal while claiming stops the run once the claim is whole: with a report
            self.run_dir = RunDirectory.claim(self.out_dir, RUN_KIND, RUN_OUTPUTS, KEPT_OUTPUTS)
            self.cleanup.callback(self._release_directory)
        self.stage = "checking the scenario"
        kb = open_knowledge(self.scenario)
        self.setup = replace(resolve(self.scenario, kb, fetch), transit=self.transit)
        self.spec = self.setup.mission_spec(strategy, greedy, order, first)
        self.stage = "opening the experience store"
        open_experience(self.scenario, kb, self.out_dir / EXPERIENCE_FILE)
        self.cleanup.callback(kb.experience.close)
        self.begin()

    def begin(self) -> None:
        """Replace the earlier run's outputs with this run's event log, which starts with the scenario."""
        assert self.run_dir is not None
        with self.signals.held():
            self.run_dir.begin()
            setup, spec = self.setup, self.spec
            self.events = EventLog(self.out_dir / "events.jsonl", setup.start if setup else None, self.listener)
            self.cleanup.callback(self.events.close)
            details: dict[str, Any] = {}
            if setup is not None and spec is not None:
                details = dict(start=asdict(setup.start), delivery={"stand": asdict(setup.delivery.stand),
                                                                    "put_down": list(setup.delivery.put_down)},
                               removed_instances=list(setup.removed_instances), strategy=spec.strategy,
                               greedy=spec.greedy, order=spec.order, first=spec.first)
            self.events.emit("scenario", name=self.scenario.name, path=str(self.scenario.path), **details)

    # --- set-up and ticking ----------------------------------------------------------------
    def start(self) -> None:
        assert self.setup is not None and self.spec is not None and self.events is not None
        clear_mission_blackboard()
        self.stage = "writing the mission trees"
        self.events.emit("setup", stage="trees")
        with self.profile.timing(WRITING):
            dump_trees(self.spec, self.out_dir / "trees", self.drawn_trees)
        (self.out_dir / "camera").mkdir(exist_ok=True)
        self.stage = "building the world"
        self.events.emit("setup", stage="world")
        with self.signals.held():  # Drake's import and world building: C++ must not have an exception thrown into it
            with self.profile.timing(WORLD):
                self.robot = self.robot_factory(self.setup, self.out_dir, self.meshcat)
            robot_profile = self.robot.wall_profile()
            if robot_profile is not None:  # one profile from here on, so that the robot's work counts once
                self.profile = robot_profile.take_over(self.profile)
            self.cleanup.callback(self._close_robot, self.robot)
            self.events.robot = self.robot
        self.stage = "setting up the tree"
        self.root = build_mission_tree(self.spec)
        tree = MissionTree(self.root)
        self.watcher = StatusWatcher(self.root, self.events, self.out_dir / "trees" / "snapshots.txt")
        self.cleanup.callback(self.watcher.close)
        tree.add_post_tick_handler(self.watcher)
        self.cleanup.callback(tree.shutdown)
        start, robot = mission_start(self.scenario, self.setup.kb), self.robot
        # the mission's clock: its start, and the simulated time since (a replay stamps every event alike)
        tree.setup(context=MissionContext(robot, self.setup.kb, self.events, lambda: start + robot.stats().sim_time))
        self.tree = tree
        self.events.emit("setup", stage="ready")
        self.stage = "running the mission"

    def tick_to_end(self) -> None:
        """Tick until the tree finishes, the budget runs out or a leaf or the robot raises. Signals are held
        (run_mission), so one that arrives during a tick stops the mission before the next (StopRequested)."""
        assert self.setup is not None and self.robot is not None and self.events is not None
        root, robot, events, watcher, tree = self.root, self.robot, self.events, self.watcher, self.tree
        assert root is not None and watcher is not None and tree is not None
        budgets = self.setup.scenario.budgets
        show_bar = self.progress and sys.stderr.isatty()  # a progress line belongs on a terminal, not in a log file
        bar = tqdm(total=None, unit="tick", file=sys.stderr, disable=not show_bar, mininterval=0.5, dynamic_ncols=True)
        told = 0.0  # when the listener last had a progress record (wall time)
        with logging_redirect_tqdm() if show_bar else nullcontext():  # log lines above the progress line
            try:
                while root.status in (Status.INVALID, Status.RUNNING):
                    if self.signals.pending is not None:
                        raise StopRequested(self.signals.pending)
                    if events.tick >= budgets.max_ticks or robot.stats().sim_time > budgets.max_sim_time:
                        spent = f"after {events.tick} ticks and {robot.stats().sim_time:.1f} s of simulated time"
                        self.stopped = Failure(FailureReason.BUDGET_EXHAUSTED, f"budget exhausted {spent}",
                                               _phase_name(root), detail=spent)
                        break
                    events.tick += 1
                    changes_before = watcher.changes
                    with self.profile.timing(TREE_TICKING):  # less the robot's timed work inside the tick
                        tree.tick()
                    events.track_pose()
                    bar.update(1)
                    changed = watcher.changes != changes_before
                    refresh_bar = show_bar and (events.tick % PROGRESS_EVERY == 0 or changed)
                    tell = events.listener is not None and (changed or time.monotonic() - told >= PROGRESS_INTERVAL)
                    if refresh_bar or tell:
                        tip = tree.tip()
                        action, feedback = (tip.name, tip.feedback_message) if tip is not None else \
                            (root.name, root.status.value)
                        room = _room_at(self.setup, robot)
                        if tell:
                            told = time.monotonic()
                            events.tell("progress", action=action, feedback=feedback, room=room)
                        if refresh_bar:
                            bar.set_postfix_str(f"{f'{action}: {feedback}'[:70]} | {room or 'between rooms'}"
                                                f" | sim {robot.stats().sim_time:.1f} s", refresh=False)
            except Exception as error:  # a crash in the robot or a leaf: keep its traceback, still report the run
                log.exception("tick %d raised", events.tick)
                what = f"{type(error).__name__}: {error}"
                tip = tree.tip()
                self.stopped = Failure(FailureReason.ERROR, f"error at tick {events.tick}: {what}", _phase_name(root),
                                       tip.name if tip is not None else "", detail=what)
            finally:
                bar.close()

    # --- the end, on every path --------------------------------------------------------------
    def finish(self) -> MissionReport | None:
        """Write the report (beginning the run first if a signal came before it began) and release everything.
        None when the run never claimed its directory."""
        with self.cleanup:
            if self.run_dir is None:
                return None
            if self.stop is not None:
                self.stopped = Failure(FailureReason(self.stop.reason), self.stop.reason,
                                       _phase_name(self.root) if self.root else self.stage, detail=self.stage)
                log.warning("mission %s stopped by %s while %s, after %d ticks", self.scenario.name,
                            signal_name(self.stop.signum), self.stage, self.events.tick if self.events else 0)
            if not self.begun:
                self.begin()
            assert self.events is not None
            if self.stopped is not None:
                if self.root is not None:
                    self.root.stop(Status.INVALID)  # stops every running leaf, which cancels its robot action
                self.events.emit("failure", leaf=self.root.name if self.root else "set-up",
                                 reason=self.stopped.reason.value,
                                 detail=self.stopped.summary if self.stop is None else f"{self.stop} while {self.stage}")
            with self.profile.timing(WRITING):
                outputs = self._save_belief_and_replay()
            report = self._report(outputs)
            _collect_images(self.events, self.out_dir / "camera")
            self.events.emit("report", success=report.success,
                             failure=report.failure.to_json() if report.failure else None)
            write_atomic(self.out_dir / "report.json", report.to_json() + "\n")
            self.status = self.stop.reason if self.stop is not None else "finished"
            log.info("mission %s: %s after %d ticks, %.1f s simulated, %.1f s wall", self.scenario.name,
                     "succeeded" if report.success else "failed", report.ticks, report.sim_time, report.wall_time)
            return report

    def _save_belief_and_replay(self) -> dict[str, str]:
        outputs = {"events": "events.jsonl", "trees": "trees", "camera": "camera"}
        kb = self.setup.kb if self.setup is not None else None
        if kb is not None and kb.owl_store is not None:  # the robot's belief after the mission, perception events included
            kb.owl_store.save(self.out_dir / "semantic_map.owl")
            outputs["semantic_map"] = "semantic_map.owl"
        if self.meshcat and isinstance(self.robot, Replayable):
            self.robot.save_replay(self.out_dir / "replay.html")
            outputs["replay"] = "replay.html"
        return outputs

    def _release_directory(self) -> None:
        assert self.run_dir is not None
        try:
            self.run_dir.finish(self.status)
        finally:
            self.run_dir.release()

    @staticmethod
    def _close_robot(robot: Robot) -> None:
        release = getattr(robot, "release", None)
        if callable(release):
            release()

    def _robot_stats(self) -> RobotStats:
        if self.robot is not None:
            try:
                return self.robot.stats()
            except Exception:  # noqa: BLE001 - a crashed robot still gets a report
                log.debug("the robot did not report its statistics", exc_info=True)
        return RobotStats()

    def _robot_simulation(self) -> dict[str, Any]:
        return self.robot.simulation() if self.robot is not None else {}

    def _report(self, outputs: dict[str, str]) -> MissionReport:
        scenario, spec, root = self.scenario, self.spec, self.root
        board = py_trees.blackboard.Client(name="Report")
        for key in (keys.DESCRIPTION, keys.TARGET, keys.FOUND_IN, keys.ROOMS_VISITED, keys.ATTEMPTS):
            board.register_key(f"{keys.NAMESPACE}/{key}", access=py_trees.common.Access.READ)

        def value(key: str, default: Any = None) -> Any:
            if root is None:  # the tree never ran: whatever the blackboard holds is an earlier mission's
                return default
            name = f"{keys.NAMESPACE}/{key}"
            return board.get(name) if board.exists(name) else default

        success = root is not None and root.status == Status.SUCCESS and self.stopped is None
        target: keys.SeenObject | None = value(keys.TARGET)
        description = value(keys.DESCRIPTION)
        attempts: list[Attempt] = value(keys.ATTEMPTS, [])
        failure = None
        if not success:
            failure = self.stopped or _failure(root, self.events, attempts, description)
        stats = self._robot_stats()
        wall_time = round(time.monotonic() - self.started, 3)
        return MissionReport(
            scenario=scenario.name, success=success, object=target.name if target and success else None,
            object_class=spec.task.object_class if spec else scenario.task.object_class,
            description=str(description) if description else None,
            found_in=value(keys.FOUND_IN), rooms_visited=list(value(keys.ROOMS_VISITED, [])),
            travel_distance=round(stats.travel_distance, 3), elevator_rides=stats.elevator_rides,
            sim_time=round(stats.sim_time, 3), wall_time=wall_time,
            ticks=self.events.tick if self.events else 0, strategy=spec.strategy if spec else scenario.strategy,
            greedy=spec.greedy if spec else scenario.greedy, attempts=list(attempts),
            failure=failure, outputs=outputs, order=spec.order if spec else scenario.order,
            first=spec.first if spec else None, wall_profile=self._wall_profile(wall_time),
            simulation=self._robot_simulation(), left_open=self._left_open())

    def _left_open(self) -> list[str]:
        """The parts the tree reported left open (trees.containers.LeaveOpen), in the order it left them."""
        decisions = self.events.of_kind("decision") if self.events is not None else []
        return [e["part"] for e in decisions if e.get("decision") == LEFT_OPEN]

    def _wall_profile(self, wall_time: float) -> dict[str, float]:
        """The mission's wall time by component, with what no timer covered as "other"."""
        profile = WallProfile(dict(self.profile.seconds))
        profile.add(OTHER, max(wall_time - profile.total(), 0.0))
        return profile.rounded()


def _phase_name(root: py_trees.behaviour.Behaviour) -> str:
    """The mission's phase now running (or that ended it): the root's current child."""
    phase = getattr(root, "current_child", None)
    return phase.name if phase is not None else root.name


def _failure(root: py_trees.behaviour.Behaviour | None, events: EventLog | None, attempts: list[Attempt],
             description: keys.ObjectDescription | None) -> Failure:
    """Which phase of the mission failed, why, and the line that says so."""
    if root is None:
        return Failure(FailureReason.NEVER_STARTED, "the mission never started")
    phase = _phase_name(root)
    failures = events.of_kind("failure") if events is not None else []
    if phase.startswith("Search") and (attempts or not failures):
        return Failure(FailureReason.NOT_FOUND, f"{phase}: {description or 'the object'} not found; "
                                                f"{search_summary(attempts)}", phase,
                       candidate=attempts[-1].candidate if attempts else None, detail=search_summary(attempts))
    if phase.startswith("Search"):  # nothing to visit: the leaf that found nothing to search says why
        last = failures[-1]
        return Failure(FailureReason(last["reason"]), f"{phase}: {description or 'the object'} not found; "
                                                      f"{search_summary(attempts)}", phase, last["leaf"],
                       detail=last["detail"])
    if not failures:
        return Failure(FailureReason.UNEXPLAINED, f"{phase} failed", phase)
    last = failures[-1]
    detail = f" ({last['detail']})" if last["detail"] else ""
    return Failure(FailureReason(last["reason"]), f"{phase}: {last['leaf']}: {last['reason']}{detail}", phase,
                   last["leaf"], detail=last["detail"])


def search_summary(attempts: list[Attempt]) -> str:
    """What the search's attempts came to: how many candidates were searched (looked at) and with what
    outcome, and how many were never reached and why (the first such attempt's detail per reason)."""
    if not attempts:
        return "no candidate to search"
    by_reason: dict[FailureReason | None, list[Attempt]] = {}
    for attempt in attempts:
        by_reason.setdefault(attempt.reason, []).append(attempt)

    def names(group: list[Attempt]) -> str:
        shown = ", ".join(a.candidate for a in group[:NAMES_SHOWN])
        return shown + (f" and {len(group) - NAMES_SHOWN} more" if len(group) > NAMES_SHOWN else "")

    def why(group: list[Attempt]) -> str:
        first = next((a for a in group if a.detail), group[0])
        return f"{len(group)}, e.g. {first.candidate}" + (f": {first.detail}" if first.detail else "")

    searched = [(g[0].outcome, g) for r, g in by_reason.items() if r in SEARCHED]
    not_reached = [(g[0].outcome, g) for r, g in by_reason.items() if r in NOT_REACHED]
    other = [(g[0].outcome, g) for r, g in by_reason.items() if r not in SEARCHED | NOT_REACHED]
    count = sum(len(g) for _, g in searched)
    parts = [f"searched {count} of {len(attempts)} candidates"
             + (f" ({'; '.join(f'{o}: {names(g)}' for o, g in searched)})" if searched else "")]
    if not_reached:
        parts.append(f"not reached {sum(len(g) for _, g in not_reached)} "
                     f"({'; '.join(f'{o} {why(g)}' for o, g in not_reached)})")
    parts.extend(f"{o} {why(g)}" for o, g in other)
    return "; ".join(parts)
