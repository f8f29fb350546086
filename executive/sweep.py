"""The placement sweep: many fetch-and-deliver missions, each with the object somewhere else, in Drake.

Sample k is drawn from (seed, k) alone (knowledge/placement.py: the object's pose uniformly by area
over the admissible points of the building's support surfaces, a start place among all places, a
delivery point drawn the same way), written as a scenario (DIR/scenarios/sample-000k.yaml: the object
`on:` its furniture `at:` its offset, `remove_instances: all` so the robot must search, `deliver:`
the point and a place to stand), run through executive.runner.run_mission in its own process, and
classified (executive/outcomes.py). The mission's run directory is DIR/sample-000k (what `run` writes),
the sample's result DIR/results/sample-000k.json, and the sweep aggregates those into DIR/sweep.json and a picture per floor (DIR/floor-<n>.png). Because each
sample depends on nothing but (seed, k), results do not depend on the number of workers or on the
order in which samples finish.

DIR is a run directory of its own (executive/run_directory.py): locked while the sweep runs, its earlier
sweep's outputs removed when a new one begins (so no sample inherits an earlier one's experience store).
Each mission runs in a forked process that logs to DIR/logs/sample-000k.log, so a mission
that takes its process down (a crash in the physics or the renderer) costs that sample, classified
"crash", and not the sweep.
"""
from __future__ import annotations

import json
import logging
import math
import multiprocessing
import multiprocessing.connection
import os
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Sequence

import yaml

from executive import runner
from executive.outcomes import CRASH, DELIVERED, OUTCOMES, Outcome, classify
from executive.run_directory import RunDirectory
from executive.runner import RobotFactory, write_atomic
from executive.scenario import load_scenario
from knowledge.placement import PlacementDraw, PlacementSampler, SurfacePoint, draw_sample
from knowledge.semantic_map import SemanticMap

log = logging.getLogger(__name__)

SOUGHT = "sought-object"  # the world object's name in every sample's scenario
SWEEP_KIND = "sweep"
SCENARIOS, RESULTS, LOGS, SUMMARY = "scenarios", "results", "logs", "sweep.json"


@dataclass(frozen=True)
class SweepSettings:
    """What a sweep runs: the object class (a concept the simulation models), how many samples from which
    seed, the map and commonsense files (None: the project's), and the options `run` takes."""

    object_class: str
    samples: int
    seed: int
    out_dir: Path
    map_path: Path | None = None
    commonsense_path: Path | None = None
    workers: int = 1
    strategy: str | None = None
    order: str | None = None
    greedy: bool | None = None
    max_sim_time: float | None = None  # s of simulated time before a mission stops as "budget" (None: the scenario's)


@dataclass(frozen=True)
class SampleJob:
    """Everything a worker needs to run sample `index` (its scenario is already written)."""

    index: int
    scenario: Path
    object_places: tuple[str, ...]  # the places facing the object's furniture, else those in its room

    @property
    def out_dir(self) -> Path:
        return self.scenario.parent.parent

    @property
    def run_dir(self) -> Path:
        return sample_directory(self.out_dir, self.index)

    @property
    def result_path(self) -> Path:
        return self.out_dir / RESULTS / f"{self.run_dir.name}.json"

    @property
    def log_path(self) -> Path:
        return self.out_dir / LOGS / f"{self.run_dir.name}.log"


@dataclass
class SampleResult:
    sample: int
    object: dict[str, Any]  # furniture, room, floor, at, position, yaw (degrees)
    start: str
    delivery: dict[str, Any]  # furniture, room, floor, at, position, stand
    outcome: str
    cause: str  # the failure that decided the outcome
    failure: str | None  # the report's failure line
    travel_distance: float | None
    sim_time: float | None
    wall_time: float
    run_dir: str


def sample_directory(out_dir: Path, index: int) -> Path:
    return Path(out_dir) / f"sample-{index:04d}"


def _point_json(point: SurfacePoint) -> dict[str, Any]:
    return {"furniture": point.furniture, "room": point.room, "floor": point.floor,
            "at": [round(v, 4) for v in point.at], "position": [round(v, 4) for v in point.position],
            "yaw": round(math.degrees(point.yaw), 2)}


def delivery_stand(semantic_map: SemanticMap, sampler: PlacementSampler, point: SurfacePoint) -> dict[str, Any]:
    """Where the robot stands to deliver: the map's place facing the furniture nearest the point (what a
    user names), else the sampling rule's stance (floor, x, y, yaw in degrees)."""
    facing = [p for p in semantic_map.places if p.in_front_of == point.furniture]
    if facing:
        nearest = min(facing, key=lambda p: math.hypot(p.pose.x - point.position[0], p.pose.y - point.position[1]))
        return {"place": nearest.name}
    stance = sampler.surface(point.furniture).stance_for(*point.at)
    assert stance is not None, "a drawn point is admissible"
    return {"floor": stance.floor, "x": round(stance.x, 4), "y": round(stance.y, 4),
            "yaw": round(math.degrees(stance.yaw), 2)}


def write_sample_scenario(settings: SweepSettings, draw: PlacementDraw, stand: dict[str, Any]) -> Path:
    """DIR/scenarios/sample-000k.yaml for one draw; `run` runs it again by itself."""
    directory = sample_directory(settings.out_dir, draw.index)
    point, delivery = draw.object, draw.delivery
    document: dict[str, Any] = {"name": directory.name}
    if settings.map_path is not None:
        document["map"] = str(Path(settings.map_path).resolve())
    if settings.commonsense_path is not None:
        document["commonsense"] = str(Path(settings.commonsense_path).resolve())
    document.update({
        "task": {"object": settings.object_class},
        "start": {"place": draw.start.name},
        "deliver": {**stand, "on": delivery.furniture, "at": [round(v, 4) for v in delivery.at]},
        "world_objects": [{"name": SOUGHT, "class": settings.object_class, "on": point.furniture,
                           "at": [round(v, 4) for v in point.at], "yaw": round(math.degrees(point.yaw), 2)}],
        "remove_instances": "all",
    })
    for key in ("strategy", "order", "greedy"):
        if getattr(settings, key) is not None:
            document[key] = getattr(settings, key)
    if settings.max_sim_time is not None:
        document["budgets"] = {"max_sim_time": settings.max_sim_time}
    path = Path(settings.out_dir) / SCENARIOS / f"{directory.name}.yaml"
    write_atomic(path, yaml.safe_dump(document, sort_keys=False))
    return path


def run_sample(job: SampleJob, draw_record: dict[str, Any], robot_factory: RobotFactory | None = None) -> SampleResult:
    """Run one sample's mission and classify it; the result also goes to its run directory."""
    started = time.monotonic()
    report = None
    try:
        report = runner.run_mission(load_scenario(job.scenario), job.run_dir, robot_factory=robot_factory,
                                    progress=False)
        outcome = classify(report, job.object_places)
    except Exception as error:  # the mission could not even be set up or reported: that sample crashed
        log.exception("sample %d crashed", job.index)
        outcome = Outcome(CRASH, f"{type(error).__name__}: {error}")
    result = SampleResult(
        sample=job.index, **draw_record, outcome=outcome.kind, cause=outcome.cause,
        failure=report.failure if report else outcome.cause,
        travel_distance=report.travel_distance if report else None, sim_time=report.sim_time if report else None,
        wall_time=round(report.wall_time if report else time.monotonic() - started, 3), run_dir=str(job.run_dir))
    write_atomic(job.result_path, json.dumps(asdict(result), indent=2) + "\n")
    return result


def _child(job: SampleJob, draw_record: dict[str, Any], robot_factory: RobotFactory | None) -> None:
    """A worker process: everything it writes to stdout and stderr (its log lines, Drake's warnings) goes to
    the sample's log file, not through the parent's progress bar."""
    job.log_path.parent.mkdir(parents=True, exist_ok=True)
    log_file = job.log_path.open("w", encoding="utf-8", buffering=1)
    for descriptor in (1, 2):  # what Drake's C++ prints, too
        os.dup2(log_file.fileno(), descriptor)
    sys.stdout = sys.stderr = log_file
    root = logging.getLogger()
    for handler in list(root.handlers):
        root.removeHandler(handler)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s", "%H:%M:%S"))
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    run_sample(job, draw_record, robot_factory)


def _in_processes(jobs: Sequence[tuple[SampleJob, dict[str, Any]]], workers: int,
                  robot_factory: RobotFactory | None) -> Iterator[SampleResult]:
    """Run each job in a forked process, `workers` at a time; yield results as they finish."""
    context = multiprocessing.get_context("fork")  # the child inherits the loaded modules: no re-import
    pending = list(jobs)
    running: dict[Any, tuple[multiprocessing.Process, SampleJob, dict[str, Any], float]] = {}
    while pending or running:
        while pending and len(running) < workers:
            job, record = pending.pop(0)
            process = context.Process(target=_child, args=(job, record, robot_factory), name=f"sample-{job.index}")
            process.start()
            running[process.sentinel] = (process, job, record, time.monotonic())
        for sentinel in multiprocessing.connection.wait(list(running)):
            process, job, record, started = running.pop(sentinel)
            process.join()
            yield _collect(job, record, process.exitcode, time.monotonic() - started)


def _collect(job: SampleJob, record: dict[str, Any], exit_code: int | None, wall_time: float) -> SampleResult:
    """The result a worker wrote, or a crash when it died before writing one."""
    path = job.result_path
    if path.is_file():
        return SampleResult(**json.loads(path.read_text(encoding="utf-8")))
    how = f"killed by signal {-exit_code}" if exit_code is not None and exit_code < 0 else f"exit code {exit_code}"
    cause = f"the mission's process died ({how}); see {job.log_path}"
    log.error("sample %d: %s", job.index, cause)
    return SampleResult(job.index, **record, outcome=CRASH, cause=cause, failure=cause, travel_distance=None,
                        sim_time=None, wall_time=round(wall_time, 3), run_dir=str(job.run_dir))


@dataclass
class SweepSummary:
    object_class: str
    map: str
    seed: int
    samples: int
    workers: int
    delivered: int
    delivery_rate: float
    outcomes: dict[str, int]
    missions_per_hour: float
    wall_time: float
    results: list[SampleResult] = field(default_factory=list)

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=2)


def prepare(settings: SweepSettings, semantic_map: SemanticMap,
            sampler: PlacementSampler) -> list[tuple[SampleJob, dict[str, Any]]]:
    """Draw every sample and write its scenario: the jobs, with what each result records of its draw."""
    jobs = []
    for index in range(settings.samples):
        draw = draw_sample(sampler, semantic_map.places, settings.seed, index)
        stand = delivery_stand(semantic_map, sampler, draw.delivery)
        scenario = write_sample_scenario(settings, draw, stand)
        places = tuple(p.name for p in semantic_map.places if p.in_front_of == draw.object.furniture) or \
            tuple(p.name for p in semantic_map.places if p.room == draw.object.room)  # where it could be seen from
        record = {"object": _point_json(draw.object), "start": draw.start.name,
                  "delivery": {**_point_json(draw.delivery), "stand": stand}}
        jobs.append((SampleJob(index, scenario, places), record))
    return jobs


def run_sweep(settings: SweepSettings, semantic_map: SemanticMap, sampler: PlacementSampler,
              progress: Callable[[Iterable[SampleResult], int], Iterable[SampleResult]] = lambda items, total: items,
              robot_factory: RobotFactory | None = None) -> SweepSummary:
    """Draw, run and classify every sample; write sweep.json and the floor pictures; return the summary."""
    started = time.monotonic()
    out_dir = Path(settings.out_dir)
    floors = [f"floor-{level.floor_number}.png" for level in semantic_map.levels]
    samples = [sample_directory(out_dir, index).name for index in range(settings.samples)]
    with RunDirectory.claim(out_dir, SWEEP_KIND, [SCENARIOS, RESULTS, LOGS, SUMMARY, *floors, *samples]) as directory:
        directory.begin()
        jobs = prepare(settings, semantic_map, sampler)
        results = sorted(progress(_in_processes(jobs, settings.workers, robot_factory), len(jobs)),
                         key=lambda r: r.sample)
        wall_time = time.monotonic() - started
        counts = {kind: sum(r.outcome == kind for r in results) for kind in OUTCOMES}
        summary = SweepSummary(settings.object_class, str(settings.map_path or "default building"), settings.seed,
                               len(results), settings.workers, counts[DELIVERED],
                               round(counts[DELIVERED] / len(results), 4) if results else 0.0, counts,
                               round(len(results) / wall_time * 3600, 1), round(wall_time, 1), results)
        write_atomic(out_dir / SUMMARY, summary.to_json() + "\n")
        from executive.plots import sweep_floors  # matplotlib only once there is something to draw

        sweep_floors(semantic_map, [(r.object, r.outcome) for r in results], out_dir,
                     f"{semantic_map.name}: {settings.object_class}, {len(results)} samples from seed {settings.seed}")
    return summary
