"""Where the base can stand so that the arm reaches a target: the stances of stance.py on every free side of
the supporting furniture, kept where the floor is free and a path leads there from the robot, then checked
by the arm's inverse kinematics, the nearest by path first. A part of the body given the base and the arm."""
from __future__ import annotations

import logging
import time
from typing import Sequence

from executive.contract.results import FailureReason
from executive.contract.robot import PlanarPose, Surface
from executive.drake.actions import ActionFailure, Steps, running, succeeded
from executive.drake.arm import SUPPORT_TOLERANCE, Arm
from executive.drake.base import Base
from executive.drake.navigation import wrap
from executive.drake.object_classes import SIDE, TOP, object_class
from executive.drake.stance import SideStances, StanceCandidate, stance_candidates
from knowledge.occupancy_grid import OccupancyGrid
from knowledge.robot_profile import PR2
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

STANCES_PER_SIDE = 3  # most comfortable free stances per side of the furniture that go to the IK check


class StanceSearch:
    def __init__(self, semantic_map: SemanticMap, base: Base, arm: Arm):
        self.semantic_map, self.base, self.arm = semantic_map, base, arm

    def find(self, target: tuple[float, float, float], surface: Surface | None, grasped_class: str | None) -> Steps:
        """When holding something, `target` is where its bottom goes (as for place); else the detected
        position of a `grasped_class` object to grasp (None: the tool's point, for a side grasp)."""
        started = time.perf_counter()
        level, held = self.base.level(), self.arm.held
        surface = surface or self.surface_under(target)
        grasped = None if held or grasped_class is None else object_class(grasped_class)
        reach_for = self.arm.reach_point(target, grasped)
        kind = held.entry.grasp.kind if held else grasped.grasp.kind if grasped else SIDE
        arms = self.arm.arms_for(reach_for)
        floor_z = self.base.planning_pose()[2]
        lo, hi = self.arm.planner().torso_range
        shoulders = (floor_z + PR2.arm.shoulder_height + lo, floor_z + PR2.arm.shoulder_height + hi)
        grid, here = self.base.grid(level.name), self.base.pose()
        verdicts: dict[str, str] = {}
        options: list[tuple[float, StanceCandidate]] = []
        for side in stance_candidates(surface, reach_for, arms, shoulders, PR2, from_above=kind == TOP):
            verdicts[side.side] = self._side_options(grid, here, side, options)
        options.sort(key=lambda option: option[0])
        obstacles = self.arm.obstacles_near(reach_for)
        for k, (length, candidate) in enumerate(options):
            yield running(k / len(options), f"checking the arm's reach from stance {k + 1} of {len(options)}")
            try:
                plan = self.arm.plan(reach_for, obstacles, (candidate.x, candidate.y, floor_z, candidate.yaw),
                                     (candidate.arm,), kind)
            except ActionFailure:
                verdicts[candidate.side] = "the arm's inverse kinematics finds no grasp from any free stance"
                continue
            LOG.info("stance for %s: %s side, %.2f m away by path, %s arm, torso %.2f m (%d checked, %.0f ms)",
                     target, candidate.side, length, candidate.arm, plan.torso, k + 1,
                     (time.perf_counter() - started) * 1e3)
            pose = PlanarPose(self.base.floor, candidate.x, candidate.y, wrap(candidate.yaw))
            return succeeded(f"stand on the {candidate.side} side of {surface.name or 'the target'}, "
                             f"{length:.1f} m away, {candidate.arm} arm", pose)
        what = f"({target[0]:.2f}, {target[1]:.2f}, {target[2]:.2f})" + (f" on {surface.name}" if surface.name else "")
        raise ActionFailure(FailureReason.UNREACHABLE, f"no stance reaches {what}: " +
                            "; ".join(f"{side}: {why}" for side, why in verdicts.items()))

    @staticmethod
    def _side_options(grid: OccupancyGrid, here: PlanarPose, side: SideStances,
                      options: list[tuple[float, StanceCandidate]]) -> str:
        """Add a side's best stances (free floor, a path from here) to `options`; say what is wrong if none.
        Free and reachable at the stance's own heading: an outline grown ahead by what an arm holds may fit
        a cell facing along the furniture but not facing it (the drive would stop short, out of reach)."""
        if not side.candidates:
            return "beyond the arm's reach"
        free = [c for c in side.candidates if grid.is_free((c.x, c.y), c.yaw)]
        if not free:
            return "no free floor within reach"
        kept = 0
        for candidate in free:
            if not grid.reachable((here.x, here.y), (candidate.x, candidate.y), here.yaw, candidate.yaw):
                continue
            length = grid.path_length((here.x, here.y), (candidate.x, candidate.y))
            if length is None:
                continue
            options.append((length, candidate))
            kept += 1
            if kept == STANCES_PER_SIDE:
                break
        return "checked by inverse kinematics" if kept else "no path from here"

    def surface_under(self, point: Sequence[float]) -> Surface:
        """The top of the map's furniture under `point` (the highest at or below it), else a top of no size
        at the point itself, so that the robot stands around it."""
        level = self.base.level().name
        tops = [Surface.from_furniture(f) for f in self.semantic_map.furniture if f.level == level]
        below = [t for t in tops if t.contains(point[:2]) and t.top <= point[2] + SUPPORT_TOLERANCE]
        return max(below, key=lambda t: t.top, default=Surface(None, tuple(float(v) for v in point), (0.0, 0.0)))
