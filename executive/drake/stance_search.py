"""Where the base can stand so that the arm reaches a target: the stances of stance.py on every free side of
the supporting furniture, kept where the floor is free and a path leads there from the robot, then checked
by the arm's inverse kinematics, the nearest by path first; and, aimed at reading rather than grasping, where
the head's narrow camera sees an object's logo legibly (executive/drake/legibility.py). A part of the body given
the base, the arm and the head."""
from __future__ import annotations

import logging
import time
from typing import Sequence

from executive.contract.profile import PATH_PLANNING
from executive.contract.results import FailureReason
from executive.contract.robot import PlanarPose, Surface
from executive.drake.actions import ActionFailure, Steps, running, succeeded
from executive.drake.arm import SUPPORT_TOLERANCE, Arm
from executive.drake.base import Base
from executive.drake.camera import NARROW_CAMERA
from executive.drake.head import Head
from executive.drake.legibility import legible_ranges
from executive.drake.navigation import wrap
from executive.drake.object_classes import SIDE, TOP, object_class
from executive.drake.stance import SideStances, StanceCandidate, reading_candidates, stance_candidates
from knowledge.occupancy_grid import OccupancyGrid
from knowledge.robot_profile import PR2
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

STANCES_PER_SIDE = 3  # most comfortable free stances per side of the furniture that go to the IK check


class StanceSearch:
    def __init__(self, semantic_map: SemanticMap, base: Base, arm: Arm, head: Head):
        self.semantic_map, self.base, self.arm, self.head = semantic_map, base, arm, head

    def find_reading(self, target: tuple[float, float, float], read_class: str) -> Steps:
        """The stance nearest by path from which the narrow camera reads the logo of the `read_class` object
        detected at `target`: per side of the furniture under it, the nearest free stance (reading_candidates)
        from which the logo is legible at some torso height and a path leads there."""
        started = time.perf_counter()
        logo_height = object_class(read_class).logo_height
        if logo_height is None:
            raise ActionFailure(FailureReason.INVALID_GOAL, f"{read_class} wears no logo to read")
        surface = self.surface_under(target)
        ranges = legible_ranges(NARROW_CAMERA, logo_height, 0.0)  # the farthest at any height of the camera
        if ranges is None:
            raise ActionFailure(FailureReason.NOT_LEGIBLE, f"the narrow camera reads no {read_class}'s logo")
        farthest = ranges[1] + PR2.footprint.length / 2  # base centre to target: the camera stands within the outline
        grid, here = self.base.grid(self.base.level().name), self.base.pose()
        verdicts: dict[str, str] = {}
        options: list[tuple[float, StanceCandidate]] = []
        yield running(0.1, "looking for a stance to read from")
        with self.base.sim.profile.timing(PATH_PLANNING):
            for side in reading_candidates(surface, target, farthest, PR2):
                verdicts[side.side] = self._reading_option(grid, here, side, target, read_class, options)
        if not options:
            what = f"({target[0]:.2f}, {target[1]:.2f}, {target[2]:.2f})" + (f" on {surface.name}" if surface.name else "")
            raise ActionFailure(FailureReason.NOT_LEGIBLE, f"no stance shows the logo at {what} legibly: " +
                                "; ".join(f"{side}: {why}" for side, why in verdicts.items()))
        length, candidate = min(options, key=lambda option: option[0])
        LOG.info("reading stance for %s: %s side, %.2f m from it, %.2f m away by path (%.0f ms)", target,
                 candidate.side, candidate.reach, length, (time.perf_counter() - started) * 1e3)
        return succeeded(f"read from the {candidate.side} side of {surface.name or 'the target'}, {length:.1f} m away",
                         PlanarPose(self.base.floor, candidate.x, candidate.y, wrap(candidate.yaw)))

    def _reading_option(self, grid: OccupancyGrid, here: PlanarPose, side: SideStances,
                        target: tuple[float, float, float], read_class: str,
                        options: list[tuple[float, StanceCandidate]]) -> str:
        """Add the side's nearest stance with free floor, the logo legible and a path from here to `options`;
        say what is wrong if none."""
        if not side.candidates:
            return "farther than the logo is legible from"
        free = [c for c in side.candidates if grid.is_free((c.x, c.y), c.yaw)]
        if not free:
            return "no free floor"
        legible = False
        for candidate in free:
            if self.head.reading_torso(target, read_class, (candidate.x, candidate.y, candidate.yaw)) is None:
                continue
            legible = True
            if not grid.reachable((here.x, here.y), (candidate.x, candidate.y), here.yaw, candidate.yaw):
                continue
            length = grid.path_length((here.x, here.y), (candidate.x, candidate.y))
            if length is not None:
                options.append((length, candidate))
                return "legible"
        return "no path to a stance it is legible from" if legible else "legible from no free stance"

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
        with self.base.sim.profile.timing(PATH_PLANNING):
            for side in stance_candidates(surface, reach_for, arms, shoulders, PR2, from_above=kind == TOP):
                verdicts[side.side] = self._side_options(grid, here, side, options)
        needed = self.arm.closing_arms()  # an arm an open part needs to close it last (Arm.arms_for), else nearest
        options.sort(key=lambda option: (option[1].arm in needed, option[0]))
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
