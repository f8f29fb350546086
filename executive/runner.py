"""The mission runner: ticks the mission tree against a robot and records everything a user needs.

Writes to the output directory: report.json (atomically, so a killed run never leaves half a report),
events.jsonl (every status change and decision, one JSON object a line, flushed as it happens),
trees/ (the mission trees as .dot, .png and .svg where graphviz is installed, and a Unicode snapshot of
the tree at each change in trees/snapshots.txt), camera/ (the images behind each perception decision),
semantic_map.owl (the robot's belief afterwards: the map's OWL individuals with every perception event of
the mission, saved atomically; opens in Protégé) and, with meshcat, replay.html. Progress goes to stderr.
"""
from __future__ import annotations

import json
import logging
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Protocol, TextIO, runtime_checkable

import py_trees
from py_trees.common import Status
from tqdm import tqdm
from tqdm.contrib.logging import logging_redirect_tqdm

from executive.robot import PlanarPose, Robot
from executive.scenario import MissionSetup, Scenario, open_knowledge, resolve
from knowledge.model import Pose
from knowledge.relations import in_room
from trees import blackboard_keys as keys
from trees.context import EventRecorder, MissionContext
from trees.mission import MissionSpec, build_mission_tree, named_subtrees

log = logging.getLogger(__name__)

RobotFactory = Callable[[MissionSetup, Path, bool], Robot]
PROGRESS_EVERY = 20  # ticks between progress-line refreshes (and on every status change)
POSE_STEP = 0.5  # metres the robot moves before the event log gets another "pose" event
TURN_STEP = 0.5  # radians it turns, likewise


@runtime_checkable
class Replayable(Protocol):
    """A robot that can write its Meshcat recording (the Drake robot with meshcat=True)."""

    def save_replay(self, path: Path) -> Path: ...


@dataclass
class MissionReport:
    scenario: str
    success: bool
    object: str | None  # the instance fetched, if any
    object_class: str
    description: str | None
    found_in: str | None
    rooms_visited: list[str]
    travel_distance: float
    elevator_rides: int
    sim_time: float
    wall_time: float
    ticks: int
    strategy: str
    greedy: bool
    attempts: list[dict[str, Any]]
    failure: str | None  # why the mission failed: the failed phase and its last leaf failure, or why it stopped
    outputs: dict[str, str] = field(default_factory=dict)
    order: str = "paper-eu"  # the commonsense strategy's visiting order

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=2)


def write_atomic(path: Path, text: str) -> None:
    """Write via a temporary file in the same directory and rename, so readers never see half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        os.fchmod(fd, 0o644)  # mkstemp's 0600 would hide reports from other users
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class EventLog(EventRecorder):
    """The mission's events in memory and in events.jsonl, each stamped with tick, sim time and robot pose."""

    def __init__(self, path: Path, robot: Robot):
        super().__init__()
        self.path = path
        self._handle: TextIO = path.open("w", encoding="utf-8")
        self._robot = robot
        self._last_pose: PlanarPose | None = None
        self.tick = 0

    def track_pose(self) -> None:
        """A "pose" event whenever the robot has moved on since the last event, so the log holds its path."""
        pose, last = self._robot.pose(), self._last_pose
        if last is None or pose.floor != last.floor or math.hypot(pose.x - last.x, pose.y - last.y) >= POSE_STEP \
                or abs(math.remainder(pose.yaw - last.yaw, math.tau)) >= TURN_STEP:
            self.emit("pose")

    def emit(self, kind: str, /, **fields: Any) -> None:
        pose = self._robot.pose()  # with every event, so that the log alone replays where the robot was
        self._last_pose = pose
        event = {"kind": kind, "tick": self.tick, "sim_time": round(self._robot.stats().sim_time, 4),
                 "robot": {"floor": pose.floor, "x": round(pose.x, 3), "y": round(pose.y, 3),
                           "yaw": round(pose.yaw, 3)}, **fields}
        self.events.append(event)
        self._handle.write(json.dumps(event, default=str) + "\n")
        self._handle.flush()

    def close(self) -> None:
        self._handle.close()


def dump_trees(spec: MissionSpec, directory: Path) -> list[Path]:
    """Each mission tree as .dot, plus .png and .svg where graphviz's `dot` is on PATH."""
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
            for fmt in ("png", "svg"):
                target = directory / f"{stem}.{fmt}"
                subprocess.run([dot, f"-T{fmt}", str(dot_path), "-o", str(target)], check=True,
                               capture_output=True, timeout=60)
                written.append(target)
    return written


class StatusWatcher:
    """After each tick: log every behaviour whose status changed, and snapshot the tree if any did."""

    def __init__(self, root: py_trees.behaviour.Behaviour, events: EventLog, snapshots: Path):
        self.root, self.events = root, events
        self._last: dict[Any, Status] = {b.id: b.status for b in root.iterate()}
        self._snapshots = snapshots.open("w", encoding="utf-8")
        self.changes = 0

    def __call__(self, tree: py_trees.trees.BehaviourTree) -> None:
        changed = False
        for behaviour in self.root.iterate():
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

    return DrakeRobot.create(setup.kb.map, setup.world_objects, setup.start, output_dir=out_dir, meshcat=meshcat)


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


def _clear_previous_run(out_dir: Path) -> None:
    """Remove what an earlier run into the same directory wrote, except the experience store, which is
    meant to accumulate over runs, so that no stale image or report passes for this run's. A directory
    without a run's event log is left alone: its trees/ or camera/ would be someone else's."""
    out_dir.mkdir(parents=True, exist_ok=True)
    if not (out_dir / "events.jsonl").exists():
        return
    for name in ("report.json", "events.jsonl", "replay.html", "semantic_map.owl"):
        (out_dir / name).unlink(missing_ok=True)
    for name in ("trees", "camera"):
        shutil.rmtree(out_dir / name, ignore_errors=True)


def run_mission(scenario: Scenario, out_dir: Path, *, meshcat: bool = False, strategy: str | None = None,
                greedy: bool | None = None, order: str | None = None, robot_factory: RobotFactory | None = None,
                progress: bool = True) -> MissionReport:
    """Run the scenario's mission to the end (success, failure or an exhausted budget) and report."""
    started = time.monotonic()
    _clear_previous_run(out_dir)
    kb = open_knowledge(scenario, scenario.experience_db or out_dir / "experience.sqlite")
    setup = resolve(scenario, kb)
    spec = setup.mission_spec(strategy, greedy, order)
    trees_dir, camera_dir = out_dir / "trees", out_dir / "camera"
    dump_trees(spec, trees_dir)
    camera_dir.mkdir(parents=True, exist_ok=True)
    robot = (robot_factory or drake_robot)(setup, out_dir, meshcat)
    events = EventLog(out_dir / "events.jsonl", robot)
    events.emit("scenario", name=scenario.name, path=str(scenario.path), start=asdict(setup.start),
                delivery={"stand": asdict(setup.delivery.stand), "put_down": list(setup.delivery.put_down)},
                removed_instances=list(setup.removed_instances), strategy=spec.strategy, greedy=spec.greedy,
                order=spec.order)
    root = build_mission_tree(spec)
    tree = py_trees.trees.BehaviourTree(root)
    watcher = StatusWatcher(root, events, trees_dir / "snapshots.txt")
    tree.add_post_tick_handler(watcher)
    tree.setup(context=MissionContext(robot, kb, events))
    try:
        stopped_because = _tick_to_end(tree, setup, robot, events, watcher, progress)
    finally:
        watcher.close()
        tree.shutdown()
    outputs = {"events": "events.jsonl", "trees": "trees", "camera": "camera"}
    if kb.owl_store is not None:  # the robot's belief after the mission, perception events included
        kb.owl_store.save(out_dir / "semantic_map.owl")
        outputs["semantic_map"] = "semantic_map.owl"
    if meshcat and isinstance(robot, Replayable):
        robot.save_replay(out_dir / "replay.html")
        outputs["replay"] = "replay.html"
    report = _report(scenario, spec, root, robot, events, stopped_because, time.monotonic() - started, outputs)
    _collect_images(events, camera_dir)
    events.emit("report", success=report.success, failure=report.failure)
    events.close()
    close = getattr(robot, "close", None)
    if callable(close):
        close()
    if kb.experience is not None:
        kb.experience.close()
    write_atomic(out_dir / "report.json", report.to_json() + "\n")
    log.info("mission %s: %s after %d ticks, %.1f s simulated, %.1f s wall", scenario.name,
             "succeeded" if report.success else "failed", report.ticks, report.sim_time, report.wall_time)
    return report


def _tick_to_end(tree: py_trees.trees.BehaviourTree, setup: MissionSetup, robot: Robot, events: EventLog,
                 watcher: StatusWatcher, progress: bool) -> str | None:
    """Tick until the tree finishes; returns why it was stopped early (budget, Ctrl-C, an error), or None."""
    root, budgets = tree.root, setup.scenario.budgets
    stopped_because = None
    bar = tqdm(total=None, unit="tick", file=sys.stderr, disable=not progress, mininterval=0.5, dynamic_ncols=True)
    with logging_redirect_tqdm():  # log lines go above the progress line, not through it
        try:
            while root.status in (Status.INVALID, Status.RUNNING):
                if events.tick >= budgets.max_ticks or robot.stats().sim_time > budgets.max_sim_time:
                    stopped_because = (f"budget exhausted after {events.tick} ticks and "
                                       f"{robot.stats().sim_time:.1f} s of simulated time")
                    break
                events.tick += 1
                changes_before = watcher.changes
                tree.tick()
                events.track_pose()
                bar.update(1)
                if events.tick % PROGRESS_EVERY == 0 or watcher.changes != changes_before:
                    tip = tree.tip()
                    feedback = f"{tip.name}: {tip.feedback_message}" if tip is not None else root.status.value
                    bar.set_postfix_str(f"{feedback[:70]} | {_room_at(setup, robot) or 'between rooms'} | "
                                        f"sim {robot.stats().sim_time:.1f} s", refresh=False)
        except KeyboardInterrupt:
            stopped_because = f"interrupted by the user after {events.tick} ticks"
        except Exception as error:  # a crash in the robot or a leaf: keep its traceback, still report the run
            log.exception("tick %d raised", events.tick)
            stopped_because = f"error at tick {events.tick}: {type(error).__name__}: {error}"
        finally:
            bar.close()
    if stopped_because is not None:
        root.stop(Status.INVALID)  # stops every running leaf, which cancels its robot action
        events.emit("failure", leaf=root.name, reason="stopped", detail=stopped_because)
    return stopped_because


def _report(scenario: Scenario, spec: MissionSpec, root: py_trees.behaviour.Behaviour, robot: Robot,
            events: EventLog, stopped_because: str | None, wall_time: float, outputs: dict[str, str]) -> MissionReport:
    board = py_trees.blackboard.Client(name="Report")
    for key in (keys.DESCRIPTION, keys.TARGET, keys.FOUND_IN, keys.ROOMS_VISITED, keys.ATTEMPTS):
        board.register_key(f"{keys.NAMESPACE}/{key}", access=py_trees.common.Access.READ)

    def value(key: str, default: Any = None) -> Any:
        name = f"{keys.NAMESPACE}/{key}"
        return board.get(name) if board.exists(name) else default

    success = root.status == Status.SUCCESS
    target: keys.SeenObject | None = value(keys.TARGET)
    description = value(keys.DESCRIPTION)
    attempts: list[keys.Attempt] = value(keys.ATTEMPTS, [])
    failure = None
    if not success:
        failure = stopped_because or _failure_text(root, events, attempts, description)
    stats = robot.stats()
    return MissionReport(
        scenario=scenario.name, success=success, object=target.name if target and success else None,
        object_class=spec.task.object_class, description=str(description) if description else None,
        found_in=value(keys.FOUND_IN), rooms_visited=list(value(keys.ROOMS_VISITED, [])),
        travel_distance=round(stats.travel_distance, 3), elevator_rides=stats.elevator_rides,
        sim_time=round(stats.sim_time, 3), wall_time=round(wall_time, 3), ticks=events.tick,
        strategy=spec.strategy, greedy=spec.greedy, attempts=[asdict(a) for a in attempts],
        failure=failure, outputs=outputs, order=spec.order)


def _failure_text(root: py_trees.behaviour.Behaviour, events: EventLog, attempts: list[keys.Attempt],
                  description: keys.ObjectDescription | None) -> str:
    """Which phase of the mission failed and why, in one line."""
    phase = getattr(root, "current_child", None)
    failures = events.of_kind("failure")
    if phase is not None and phase.name.startswith("Search") and attempts:
        places = ", ".join(a.candidate for a in attempts)
        return f"{phase.name}: {description} not found after searching {len(attempts)} candidates ({places})"
    if not failures:
        return f"{phase.name if phase else root.name} failed"
    last = failures[-1]
    detail = f" ({last['detail']})" if last["detail"] else ""
    return f"{phase.name if phase else root.name}: {last['leaf']}: {last['reason']}{detail}"
