"""The placement sweep: many fetch-and-deliver missions, each with the object somewhere else, in Drake.

Sample k is drawn from (seed, k) alone (knowledge/placement.py: the object's pose uniformly by area
over the admissible points of the building's support surfaces, a start place among all places, a
delivery point drawn the same way), written as a scenario (DIR/scenarios/sample-000k.yaml: the object
`on:` its furniture `at:` its offset, `remove_instances: all` so the robot must search, `deliver:`
the point and a place to stand), run through executive.mission.runner.run_mission and classified
(executive/batch/outcomes.py). The samples are a campaign (executive/batch/campaign.py): each finished mission is
one transaction in DIR/campaign.sqlite, the mission's run directory is DIR/sample-000k (what `run`
writes), its log DIR/logs/sample-000k.log, and a campaign stopped at any moment resumes where it
stopped (`resume`). The sweep aggregates the records into DIR/sweep.json and a picture per floor
(DIR/floor-<n>.png). Because each sample depends on nothing but (seed, k), results do not depend on
the backend, the number of workers or the order in which samples finish.
"""
from __future__ import annotations

import functools
import json
import logging
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

from executive.mission import runner
from executive.batch.campaign import Campaign, MissionTask, backend_for, missions_per_hour
from executive.batch.clutter import clutter_generator, clutter_kinds, draw_clutter
from executive.contract.profile import summed
from executive.drake.settings import DEFAULT_TRANSIT, FAITHFUL
from executive.batch.outcomes import CRASH, DELIVERED, OUTCOMES, Classified, classify
from executive.run_directory import write_atomic
from executive.mission.runner import RobotFactory
from executive.mission.scenario import load_scenario
from knowledge.placement import PlacementDraw, PlacementSampler, SurfacePoint, draw_sample
from knowledge.semantic_map import SemanticMap

log = logging.getLogger(__name__)

SOUGHT = "sought-object"  # the world object's name in every sample's scenario
SWEEP_KIND = "sweep"
SUMMARY = "sweep.json"
DRAWN_TREES = "drawn_trees"  # the mission trees' pictures, drawn by the first sample and copied by the others


@dataclass(frozen=True)
class SweepSettings:
    """What a sweep runs: the object class (a concept the simulation models), how many samples from which
    seed, the map and commonsense files (None: the project's), the options `run` takes, and where: `workers`
    local processes, or Ray (`ray`: "auto" for a local instance with `workers` CPUs, or a cluster's address)."""

    object_class: str
    samples: int
    seed: int
    out_dir: Path
    map_path: Path | None = None
    commonsense_path: Path | None = None
    workers: int | None = None  # None: 1 local process, or every CPU of a local Ray instance
    strategy: str | None = None
    order: str | None = None
    greedy: bool | None = None
    max_sim_time: float | None = None  # s of simulated time before a mission stops as "budget" (None: the scenario's)
    ray: str | None = None
    search_insides: bool = False  # objects drawn inside containers too, and the search opens them
    logo: str | None = None  # the task's logo, which the sought object wears
    clutter: int = 0  # other objects drawn on the sought one's top, not inside a container (executive/batch/clutter.py)
    transit: str = DEFAULT_TRANSIT  # how the simulation runs drives and rides (executive/drake/settings.py TRANSIT_MODES)

    def options(self) -> dict[str, Any]:
        """The options that decide what the samples are and how they run: a resumed sweep must have the same."""
        def path(value: Path | None) -> str | None:
            return str(Path(value).resolve()) if value is not None else None

        return {"--object": self.object_class, "--samples": self.samples, "--seed": self.seed,
                "--map": path(self.map_path), "--commonsense": path(self.commonsense_path),
                "--strategy": self.strategy, "--order": self.order, "--greedy": self.greedy,
                "--max-sim-time": self.max_sim_time, **({"--search-insides": True} if self.search_insides else {}),
                **({"--logo": self.logo} if self.logo else {}), **({"--clutter": self.clutter} if self.clutter else {}),
                # faithful unnamed: a campaign stored before kinematic became the default resumes as it began
                **({"--transit": self.transit} if self.transit != FAITHFUL else {})}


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
    wall_profile: dict[str, float] = field(default_factory=dict)  # the mission's wall s by component
    clutter: list[dict[str, Any]] = field(default_factory=list)  # the other objects on its top (world objects)


def sample_directory(out_dir: Path, index: int) -> Path:
    return Path(out_dir) / f"sample-{index:04d}"


def _point_json(point: SurfacePoint) -> dict[str, Any]:
    inside = {"inside": point.inside, "shelf": point.shelf} if point.inside is not None else {}
    return {"furniture": point.furniture, "room": point.room, "floor": point.floor, **inside,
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


def sample_scenario(settings: SweepSettings, draw: PlacementDraw, stand: dict[str, Any],
                    clutter: list[dict[str, Any]] = ()) -> str:
    """The scenario of one draw and its clutter (DIR/scenarios/sample-000k.yaml); `run` runs it again by itself."""
    point, delivery = draw.object, draw.delivery
    document: dict[str, Any] = {"name": sample_directory(settings.out_dir, draw.index).name}
    if settings.map_path is not None:
        document["map"] = str(Path(settings.map_path).resolve())
    if settings.commonsense_path is not None:
        document["commonsense"] = str(Path(settings.commonsense_path).resolve())
    document.update({
        "task": {"object": settings.object_class, **({"logo": settings.logo} if settings.logo else {})},
        "start": {"place": draw.start.name},
        "deliver": {**stand, "on": delivery.furniture, "at": [round(v, 4) for v in delivery.at]},
        "world_objects": [{"name": SOUGHT, "class": settings.object_class,
                           **({"logo": settings.logo} if settings.logo else {}),
                           **({"on": point.furniture} if point.inside is None else {"in": point.inside, "shelf": point.shelf}),
                           "at": [round(v, 4) for v in point.at], "yaw": round(math.degrees(point.yaw), 2)},
                          *clutter],
        "remove_instances": "all",
    })
    if settings.search_insides:
        document["search_insides"] = True
    for key in ("strategy", "order", "greedy"):
        if getattr(settings, key) is not None:
            document[key] = getattr(settings, key)
    if settings.max_sim_time is not None:
        document["budgets"] = {"max_sim_time": settings.max_sim_time}
    return yaml.safe_dump(document, sort_keys=False)


def run_sample(scenario: Path, run_dir: Path, *, object_places: tuple[str, ...],
               robot_factory: RobotFactory | None = None, drawn_trees: Path | None = None,
               transit: str | None = None) -> dict[str, Any]:
    """Run one sample's mission (in a campaign's worker) and classify it: the sample's figures. `drawn_trees`:
    the sweep's pictures of the mission trees, drawn once for all samples (runner.dump_trees)."""
    started = time.monotonic()
    report = None
    try:
        report = runner.run_mission(load_scenario(scenario), run_dir, robot_factory=robot_factory, progress=False,
                                    drawn_trees=drawn_trees, transit=transit)
        outcome = classify(report, object_places)
    except Exception as error:  # the mission could not even be set up or reported: that sample crashed
        log.exception("%s crashed", run_dir.name)
        outcome = Classified(CRASH, f"{type(error).__name__}: {error}")
    return {"outcome": outcome.kind, "cause": outcome.cause, "failure": report.failure.summary if report and report.failure else None if report else outcome.cause,
            "travel_distance": report.travel_distance if report else None,
            "sim_time": report.sim_time if report else None,
            "wall_time": round(report.wall_time if report else time.monotonic() - started, 3),
            "wall_profile": report.wall_profile if report else {}}


def crash_figures(task: MissionTask, cause: str, wall_time: float) -> dict[str, Any]:
    """A sample whose mission's process died (every retry) or raised outside the mission."""
    return {"outcome": CRASH, "cause": cause, "failure": cause, "travel_distance": None, "sim_time": None,
            "wall_time": round(wall_time, 3)}


@dataclass
class SweepSummary:
    object_class: str
    map: str
    seed: int
    samples: int
    workers: int | None
    backends: list[str]  # where the campaign's sessions ran (one, unless it was resumed)
    delivered: int
    delivery_rate: float
    outcomes: dict[str, int]
    missions_per_hour: float
    wall_time: float  # s, over the campaign's sessions
    wall_profile: dict[str, float]  # the samples' wall s by component, summed (executive/contract/profile.py)
    results: list[SampleResult] = field(default_factory=list)
    transit: str = DEFAULT_TRANSIT  # how the simulation ran drives and rides (SweepSettings.transit)

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=2)


def sample_tasks(settings: SweepSettings, semantic_map: SemanticMap, sampler: PlacementSampler,
                 robot_factory: RobotFactory | None = None) -> list[MissionTask]:
    """Draw every sample: its scenario, what its record keeps of the draw, and how to run it."""
    tasks = []
    kinds = clutter_kinds(settings.object_class, settings.logo) if settings.clutter else []
    for index in range(settings.samples):
        draw = draw_sample(sampler, semantic_map.places, settings.seed, index)
        stand = delivery_stand(semantic_map, sampler, draw.delivery)
        surface = sampler.surface(draw.object.furniture) if draw.object.inside is None else None
        clutter = draw_clutter(surface, draw.object, surface.outline.radius, settings.clutter, kinds,
                               clutter_generator(settings.seed, index)) if kinds and surface is not None else []
        places = (draw.object.inside,) if draw.object.inside is not None else \
            tuple(p.name for p in semantic_map.places if p.in_front_of == draw.object.furniture) or \
            tuple(p.name for p in semantic_map.places if p.room == draw.object.room)  # where it could be seen from
        inputs = {"sample": index, "object": _point_json(draw.object), "start": draw.start.name,
                  "delivery": {**_point_json(draw.delivery), "stand": stand}, "clutter": clutter}
        tasks.append(MissionTask(sample_directory(settings.out_dir, index).name, inputs,
                                 sample_scenario(settings, draw, stand, clutter),
                                 functools.partial(run_sample, object_places=places, robot_factory=robot_factory,
                                                   drawn_trees=settings.out_dir / DRAWN_TREES,
                                                   transit=settings.transit)))
    return tasks


def run_sweep(settings: SweepSettings, semantic_map: SemanticMap, sampler: PlacementSampler,
              robot_factory: RobotFactory | None = None, resume: bool = False) -> SweepSummary:
    """Draw, run and classify every sample (those a resumed sweep has not finished); write sweep.json and the
    floor pictures; return the summary."""
    out_dir = Path(settings.out_dir)
    floors = [f"floor-{level.floor_number}.png" for level in semantic_map.levels]
    tasks = sample_tasks(settings, semantic_map, sampler, robot_factory)
    outputs = [SUMMARY, DRAWN_TREES, *floors]
    with Campaign.open(out_dir, SWEEP_KIND, settings.options(), tasks, outputs, resume) as campaign:
        records = campaign.run(backend_for(settings.workers, settings.ray), crash_figures)
        results = [SampleResult(**record.inputs, **record.figures, run_dir=record.run_dir) for record in records]
        wall_time = campaign.wall_time()
        counts = {kind: sum(r.outcome == kind for r in results) for kind in OUTCOMES}
        summary = SweepSummary(settings.object_class, str(settings.map_path or "default building"), settings.seed,
                               len(results), settings.workers, campaign.backends(), counts[DELIVERED],
                               round(counts[DELIVERED] / len(results), 4) if results else 0.0, counts,
                               missions_per_hour(len(results), wall_time), round(wall_time, 1),
                               summed(r.wall_profile for r in results), results, settings.transit)
        write_atomic(out_dir / SUMMARY, summary.to_json() + "\n")
        from executive.batch.plots import sweep_floors  # matplotlib only once there is something to draw

        sweep_floors(semantic_map, [(r.object, r.outcome) for r in results], out_dir,
                     f"{semantic_map.name}: {settings.object_class}, {len(results)} samples from seed {settings.seed}")
    return summary
