"""`eval --sim K`: the first K trials again, as whole fetch missions in the simulation.

Each simulated trial puts the object on the furniture that the trial's drawn place faces, forgets every
known instance of its class (so the robot must search by commonsense) and runs the mission tree
(executive.mission.runner.run_mission). The tree's commonsense strategy visits places in the order of any
belief-based planner (scenario key `order`: paper-eu, greedy-eu, nearest, most-probable, optimal), so each
of those strategies is simulated with its own order. The tree plans from the start pose over the places it
searches (places with P > 0 the robot can reach), with the evaluation's belief and costs
(knowledge/evaluation.py::plan_visits); the model plans over all candidates, so the two orders can differ
where the model has zero-belief places or room centres. The oracle is simulated too (`order: oracle`: the
tree goes first to the places facing the furniture the object was put on).

The simulated travel cost until found is measured the way the model counts it: metres driven by the
base up to the perception that found the object, plus the cost model's elevator cost of every ride
taken before then. That makes the simulation's figures directly comparable with the model's.

The missions are a campaign (executive/batch/campaign.py) in the --sim-out directory, as the sweep's are:
one store transaction per finished mission, local processes or Ray, resumable. Trial t's place depends
on (seed, t) alone (knowledge/evaluation.py::draw_places), so the figures do not depend on the backend.
"""
from __future__ import annotations

import functools
import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import yaml

from executive.contract.robot import (Detection, GraspPlan, LookTarget, ObjectQuery, PlanarPose, Robot, RobotAction,
                             RobotStats, Surface)
from executive.mission import runner
from executive.batch.campaign import Campaign, MissionTask, backend_for
from executive.mission.runner import RobotFactory
from executive.mission.scenario import FreeFloor, MissionSetup, load_scenario
from knowledge.evaluation import Evaluation, EvaluationError, Evaluator, StrategyResult, draw_places
from knowledge.model import Inside
from knowledge.search_strategies import ORACLE
from trees.queries import ORDER_NAMES

log = logging.getLogger(__name__)

SIM_ORDERS: tuple[str, ...] = ORDER_NAMES  # strategies the mission tree executes (its commonsense `order`),
                                           # the oracle included
SOUGHT = "sought-object"
SIM_KIND = "eval-sim"  # the kind of run directory --sim-out is
FOUND, NOT_FOUND, CRASHED = "found", "not found", "crash"  # a simulated trial's outcome


class CostMeter(Robot):
    """A robot wrapper that notes the travel cost, as the model counts it, at every perception."""

    def __init__(self, robot: Robot, setup: MissionSetup):
        self._robot, self._setup = robot, setup
        self.ride_cost = 0.0
        self.costs_at_perception: list[float] = []

    def __getattr__(self, name: str) -> Any:  # release(), save_replay(), ...: the wrapped robot's
        return getattr(self._robot, name)

    def pose(self) -> PlanarPose:
        return self._robot.pose()

    def holding(self) -> str | None:
        return self._robot.holding()

    def stats(self) -> RobotStats:
        return self._robot.stats()

    def simulation(self) -> dict[str, Any]:
        return self._robot.simulation()

    def navigate_to(self, goal: PlanarPose) -> RobotAction:
        return self._robot.navigate_to(goal)

    def use_elevator(self, to_floor: int, goal: PlanarPose | None = None) -> RobotAction:
        semantic_map, cost_model = self._setup.kb.map, self._setup.kb.cost_model
        here = semantic_map.level_by_floor(self._robot.pose().floor)
        self.ride_cost += cost_model.elevator.cost(here, semantic_map.level_by_floor(to_floor))
        return self._robot.use_elevator(to_floor, goal)

    def perceive(self, target: LookTarget, query: ObjectQuery) -> RobotAction:
        self.costs_at_perception.append(self._robot.stats().travel_distance + self.ride_cost)
        return self._robot.perceive(target, query)

    def find_stance(self, target: tuple[float, float, float], surface: Surface | None,
                    object_class: str | None = None) -> RobotAction:
        return self._robot.find_stance(target, surface, object_class)

    def find_reading_stance(self, target: tuple[float, float, float], object_class: str) -> RobotAction:
        return self._robot.find_reading_stance(target, object_class)

    def plan_grasp(self, detection: Detection) -> RobotAction:
        return self._robot.plan_grasp(detection)

    def grasp(self, plan: GraspPlan, object_name: str) -> RobotAction:
        return self._robot.grasp(plan, object_name)

    def open(self, part: str) -> RobotAction:
        return self._robot.open(part)

    def close(self, part: str, from_opening_stance: bool = False) -> RobotAction:
        return self._robot.close(part, from_opening_stance)

    def place(self, position: tuple[float, float, float], surface: Surface | None = None) -> RobotAction:
        return self._robot.place(position, surface)


@dataclass(frozen=True)
class SimTrial:
    """One simulated trial: where the object was, whether and at what cost the mission found it."""

    trial: int
    strategy: str
    place: str
    found: bool
    cost: float  # travel cost until found (nan if not found)
    visits: int  # candidates visited until found (all visited if not found)
    model_cost: float  # the model's cost for the same trial and strategy
    failure: str | None
    out_dir: str


def _nearest_place(evaluator: Evaluator) -> str:
    """The place on the robot's floor nearest its start that faces furniture: where it delivers."""
    robot = evaluator.robot
    level = evaluator.kb.map.level_by_floor(robot.floor).name
    places = [p for p in evaluator.kb.map.places if p.level == level and p.in_front_of]
    if not places:
        raise EvaluationError(f"floor {robot.floor} has no place facing furniture to deliver the object to")
    return min(places, key=lambda p: math.hypot(p.pose.x - robot.x, p.pose.y - robot.y)).name


def trial_scenario(evaluator: Evaluator, place: str, strategy: str, name: str, map_path: Path | None,
                   commonsense_path: Path | None) -> str:
    """The mission scenario of one trial: the object on the furniture the drawn place faces."""
    entity = evaluator.kb.map.entity(place)
    if isinstance(entity, Inside):
        raise EvaluationError(f"trial place '{place}' is inside {entity.container}: the simulated trials put the "
                              "object on furniture tops only, not yet inside containers")
    furniture = entity.in_front_of  # type: ignore[union-attr]
    if furniture is None:
        raise EvaluationError(f"place '{place}' faces no furniture: the simulation cannot put the object there")
    robot = evaluator.robot
    document: dict[str, Any] = {
        "name": name,
        "task": {"object": evaluator.concept},
        "start": {"floor": robot.floor, "x": robot.x, "y": robot.y},
        "deliver": {"place": _nearest_place(evaluator)},
        "world_objects": [{"name": SOUGHT, "class": evaluator.concept, "on": furniture}],
        "remove_instances": "all",
        "strategy": "commonsense",
        "order": strategy,
    }
    if map_path is not None:
        document["map"] = str(Path(map_path).resolve())
    if commonsense_path is not None:
        document["commonsense"] = str(Path(commonsense_path).resolve())
    return yaml.safe_dump(document, sort_keys=False)


def run_trial(scenario: Path, run_dir: Path, *, robot_factory: RobotFactory | None = None,
              transit: str | None = None) -> dict[str, Any]:
    """One trial's mission (in a campaign's worker): whether, after how many visits and at what cost it found
    the object."""
    meters: list[CostMeter] = []
    base = robot_factory or runner.drake_robot  # looked up per call, so tests can swap in a fake

    def metered(setup: MissionSetup, out_dir: Path, meshcat: bool) -> Robot:
        meters.append(CostMeter(base(setup, out_dir, meshcat), setup))
        return meters[-1]

    report = runner.run_mission(load_scenario(scenario), run_dir, robot_factory=metered, progress=False,
                                transit=transit)
    attempts = report.attempts
    found_at = next((i for i, attempt in enumerate(attempts) if attempt.found), None)
    found = found_at is not None and bool(meters and meters[0].costs_at_perception)
    return {"outcome": FOUND if found else NOT_FOUND, "found": found,
            "cost": meters[0].costs_at_perception[-1] if found else math.nan,
            "visits": found_at + 1 if found_at is not None else len(attempts),
            "failure": None if found else str(report.failure)}


def crash_figures(task: MissionTask, cause: str, wall_time: float) -> dict[str, Any]:
    """A trial whose mission's process died (every retry) or that raised: not found, for that reason."""
    return {"outcome": CRASHED, "found": False, "cost": math.nan, "visits": 0, "failure": cause}


def simulate(evaluator: Evaluator, evaluation: Evaluation, truth: np.ndarray, trials: int, seed: int,
             out_dir: Path, map_path: Path | None = None, commonsense_path: Path | None = None,
             workers: int | None = 1, robot_factory: RobotFactory | None = None, ray: str | None = None,
             resume: bool = False, options: Mapping[str, Any] | None = None,
             transit: str | None = None) -> list[SimTrial]:
    """Run the first `trials` of the evaluation's draws as missions, for each strategy the tree can run.

    `out_dir` is a campaign directory of kind "eval-sim" (the option --sim-out): scenarios/ holds each
    trial's scenario, trial-NNNN-STRATEGY/ each mission's run directory, campaign.sqlite the finished ones.
    A rerun replaces them, `resume` continues them (`options`, the command's, must be those it was begun
    with); a directory holding anything else, or busy with another evaluation, is refused."""
    strategies = [name for name in evaluation.routes if name in SIM_ORDERS]
    if not strategies:
        raise EvaluationError(f"--sim runs the mission tree's strategies ({', '.join(SIM_ORDERS)}); "
                              f"none of them is among the evaluated ones")
    robot = evaluator.robot
    problem = FreeFloor(evaluator.kb.map).problem(PlanarPose(robot.floor, robot.x, robot.y))
    if problem is not None:  # every trial's mission starts there: refuse it before writing anything
        raise EvaluationError(f"--robot-xy {robot.x:g},{robot.y:g} on floor {robot.floor} cannot start a simulated "
                              f"mission: it {problem}")
    places = draw_places(truth, 0, trials, seed)
    mission = functools.partial(run_trial, robot_factory=robot_factory, transit=transit)
    tasks = []
    for trial, index in enumerate(places.tolist()):
        place = evaluator.candidates.names[index]
        for name in strategies:
            key = f"trial-{trial:04d}-{name}"
            inputs = {"trial": trial, "strategy": name, "place": place,
                      "model_cost": float(evaluation.routes[name].cumulative[index])}
            tasks.append(MissionTask(key, inputs, trial_scenario(evaluator, place, name, key, map_path,
                                                                 commonsense_path), mission))
    with Campaign.open(Path(out_dir), SIM_KIND, options or {}, tasks, resume=resume, option="--sim-out") as campaign:
        records = campaign.run(backend_for(workers, ray), crash_figures)
    return [SimTrial(**record.inputs, **{k: v for k, v in record.figures.items() if k != "outcome"},
                     out_dir=record.run_dir) for record in records]


def summarise_simulation(sim: Sequence[SimTrial], evaluation: Evaluation) -> list[StrategyResult]:
    """The model's figures, computed from the simulated trials (expected cost: the model's exact one)."""
    trials = sorted({t.trial for t in sim})
    oracle_mean = float(np.mean(evaluation.outcomes.costs[ORACLE][trials])) if ORACLE in evaluation.outcomes.costs \
        else math.nan
    results = []
    for name in dict.fromkeys(t.strategy for t in sim):
        rows = [t for t in sim if t.strategy == name]
        costs = np.array([t.cost if t.found else math.inf for t in rows])
        found = costs[np.isfinite(costs)]
        mean = float(found.mean()) if len(found) else math.nan
        results.append(StrategyResult(name, float(np.mean(costs <= evaluation.budget)), mean,
                                      float(np.median(found)) if len(found) else math.nan,
                                      float(np.mean([t.visits for t in rows])),
                                      mean / oracle_mean if oracle_mean > 0 else math.nan,
                                      evaluation.routes[name].expected_cost))
    return results
