"""DrakeRobot: the Robot contract on a simulated PR2 in a world generated from the semantic map.

The body is made of parts, each owned here once and handed to whoever needs it: the base (driving, the
floor, the grids; base.py), the elevator rider (given the base and the panel presser; elevator.py,
panel.py), the head (cameras, view planning, perception; head.py), the arm (grasp, carry, put down; arm.py),
the stance search (given the base and the arm; stance_search.py) and the opener of doors and drawers (given the base,
the arm, the head and the robot's record of the containers; opener.py, containers.py). This class builds the world,
composes the parts and implements the contract by delegating to them. Each action's advance() runs one
slice (0.5 s) of simulated time.
"""
from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from pydrake.geometry import Meshcat

from executive.contract.robot import (Detection, GraspPlan, LookTarget, ObjectQuery, PlanarPose, Robot, RobotAction,
                                      RobotStats, Surface)
from executive.contract.world_spec import WorldObject
from executive.contract.profile import DRIVING, GRASPING, LOOKING, OPENING, PLACING, RIDING, WallProfile
from executive.drake.actions import Activity, GeneratorAction
from executive.drake.arm import Arm
from executive.drake.base import Base
from executive.drake.containers import Containers
from executive.drake.elevator import ElevatorRider
from executive.drake.head import Head
from executive.drake.opener import Opener
from executive.drake.panel import PanelPresser
from executive.drake.settings import DEFAULT_SETTINGS, SimulationSettings
from executive.drake.simulation import Simulation, build_simulation
from executive.drake.stance_search import StanceSearch
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)


class ViewerUnavailable(RuntimeError):
    """Meshcat cannot start (DRAKE_ALLOW_NETWORK forbids it)."""


def _frame_building(viewer: Meshcat, semantic_map: SemanticMap) -> None:
    """Open the viewer (and its replay) on the whole building, seen from above one corner."""
    levels = semantic_map.levels
    xs = [x for l in levels for x in (l.pose.x - l.size.depth / 2, l.pose.x + l.size.depth / 2)]
    ys = [y for l in levels for y in (l.pose.y - l.size.width / 2, l.pose.y + l.size.width / 2)]
    top = max(l.pose.z + l.size.height for l in levels)
    bottom = min(l.pose.z for l in levels)
    target = np.array([(min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2, (top + bottom) / 2])
    extent = max(max(xs) - min(xs), max(ys) - min(ys), top - bottom)
    viewer.SetCameraPose(target + extent * np.array([-0.45, -0.75, 0.6]), target)


def _start_meshcat() -> Meshcat:
    try:
        return Meshcat()
    except RuntimeError as error:
        if "DRAKE_ALLOW_NETWORK" not in str(error):
            raise
        raise ViewerUnavailable(
            f"Meshcat is disabled by DRAKE_ALLOW_NETWORK={os.environ.get('DRAKE_ALLOW_NETWORK', '')!r}; "
            "set DRAKE_ALLOW_NETWORK=meshcat to allow the local viewer (model downloads stay off)") from None


class DrakeRobot(Robot):
    def __init__(self, semantic_map: SemanticMap, sim: Simulation, floor: int, output_dir: Path,
                 drake_models: Path | None = None):
        self.semantic_map, self.sim = semantic_map, sim
        Path(output_dir).mkdir(parents=True, exist_ok=True)
        self.containers = Containers(semantic_map)
        self.base = Base(sim, semantic_map, floor, self.containers)
        self.arm = Arm(sim, semantic_map, self.base, self.containers, drake_models)
        self.rider = ElevatorRider(sim, semantic_map, self.base, PanelPresser(sim, self.arm.holding_arm))
        self.head = Head(sim, self.base, output_dir, self.containers)
        self.opener = Opener(sim, semantic_map, self.base, self.arm, self.head, self.containers)
        self.arm.closing_arms = self.opener.closing_arms
        self.stances = StanceSearch(semantic_map, self.base, self.arm, self.head)

    @classmethod
    def create(cls, semantic_map: SemanticMap, world_objects: Sequence[WorldObject], start: PlanarPose, *,
               output_dir: Path, meshcat: bool = False, drake_models: Path | None = None,
               settings: SimulationSettings = DEFAULT_SETTINGS, articulated: bool = True) -> "DrakeRobot":
        """Build the world from the map (with the plant's and simulator's `settings`) and put the robot at `start`;
        `articulated`: the containers' doors and drawers move (else a mission's robot opens none)."""
        level = semantic_map.level_by_floor(start.floor)
        viewer = _start_meshcat() if meshcat else None
        sim = build_simulation(semantic_map, world_objects, start_level=level.name,
                               start_xy_yaw=(start.x, start.y, start.yaw), drake_models=drake_models, meshcat=viewer,
                               settings=settings, articulated=articulated)
        if viewer is not None:
            LOG.info("Meshcat: %s", viewer.web_url())
            _frame_building(viewer, semantic_map)
            sim.visualizer.StartRecording(True)
        return cls(semantic_map, sim, start.floor, output_dir, drake_models)

    @property
    def floor(self) -> int:
        return self.base.floor

    # --- the contract ---------------------------------------------------------------------------
    def pose(self) -> PlanarPose:
        return self.base.pose()

    def holding(self) -> str | None:
        return self.arm.holding()

    def stats(self) -> RobotStats:
        return RobotStats(self.base.travelled, self.rider.rides, self.sim.time, list(self.head.images))

    def simulation(self) -> dict[str, Any]:
        return {"transit": self.sim.settings.simulator.transit, "glided_s": round(self.sim.glided, 3)}

    def wall_profile(self) -> WallProfile:
        return self.sim.profile

    def navigate_to(self, goal: PlanarPose) -> RobotAction:
        return Activity(self.sim, DRIVING, self.base.navigate_to(goal))

    def use_elevator(self, to_floor: int, goal: PlanarPose | None = None) -> RobotAction:
        return Activity(self.sim, RIDING, GeneratorAction("use_elevator", self.rider.ride(to_floor, goal),
                                                          self._stop_everything))

    def _stop_everything(self) -> None:
        """Cancel: the base and every car stop where they are (a robot cancelled mid-ride stays in its car)."""
        self.base.stop()
        self.rider.hold_cars()

    def perceive(self, target: LookTarget, query: ObjectQuery) -> RobotAction:
        return Activity(self.sim, LOOKING, GeneratorAction("perceive", self.head.perceive(target, query), self.head.hold))

    def find_stance(self, target: tuple[float, float, float], surface: Surface | None = None,
                    object_class: str | None = None) -> RobotAction:
        """When holding something, `target` is where its bottom goes (as for place); else the detected
        position of an `object_class` to grasp (None: the tool's point, for a side grasp)."""
        return GeneratorAction("find_stance", self.stances.find(target, surface, object_class))

    def find_reading_stance(self, target: tuple[float, float, float], object_class: str) -> RobotAction:
        return GeneratorAction("find_reading_stance", self.stances.find_reading(target, object_class))

    def plan_grasp(self, detection: Detection) -> RobotAction:
        return self.arm.plan_grasp(detection)

    def grasp(self, plan: GraspPlan, object_name: str) -> RobotAction:
        return Activity(self.sim, GRASPING, self.arm.grasp(plan, object_name))

    def open(self, part: str) -> RobotAction:
        return Activity(self.sim, OPENING, GeneratorAction("open", self.opener.open(part), self.base.stop))

    def close(self, part: str, from_opening_stance: bool = False) -> RobotAction:
        return Activity(self.sim, OPENING, GeneratorAction("close", self.opener.close(part, from_opening_stance),
                                                           self.base.stop))

    def place(self, position: tuple[float, float, float], surface: Surface | None = None) -> RobotAction:
        return Activity(self.sim, PLACING, self.arm.place(position, surface))

    # --- replay -----------------------------------------------------------------------------
    def save_replay(self, path: Path) -> Path:
        """Write the Meshcat recording so far as a self-contained HTML page."""
        if self.sim.visualizer is None or self.sim.meshcat is None:
            raise RuntimeError("no Meshcat recording: create the robot with meshcat=True")
        self.sim.visualizer.StopRecording()
        self.sim.visualizer.PublishRecording()
        path = Path(path)
        path.write_text(self.sim.meshcat.StaticHtml())
        return path

    def release(self) -> None:
        """Release the simulator (and the Meshcat server)."""
        self.sim.meshcat = None
        self.sim.visualizer = None
