"""Opening and closing a container's door or drawer with the arm, as one part of the body (given the base, the arm's
planner and motions, the head's view planner and the robot's record of the containers).

Opening a part:
1. Where to look in from: of the stances knowledge.opening finds clear of the part's sweep (knowledge.opening
   .open_from, facing its front), the one from which the search camera sees the most of the inside with the part at
   its limit (view_planning.py: each of the inside's shelves covered through the window the part leaves at an
   opening, the front opening past the doors where they stand or a drawer's open top out from under its container),
   of equals the nearest. A shelf no stance shows at all with the part at its limit (its top above the camera's
   reach of sight, a locker's topmost board) is none the camera searches, whatever the opening: the coverage is
   that of the shelves some stance shows (`look_stance`), so such a shelf does not make the inside blocked.
2. How far: the least opening that shows from there as much as the part's limit does, found by bisection to
   OPENING_STEPS halvings of the joint's range: derived from the camera's frustum and the inside's geometry, not a
   constant; a door that opens down (`hand_opening`) to where it lies flat, out of the hand's way. The limit is as far as the part goes before it meets a fixed body (knowledge.opening.free_travel: the
   TUM cupboard9's door21 swings into drawer7's handle): a part that goes nowhere near far enough for the hand
   (knowledge.opening: blocked), or whose furthest opening shows the camera nothing of the inside, fails BLOCKED
   before the robot moves; one that shows some is opened that far and no further.
3. Where from to open: the first of those stances that has the handle's whole path within an arm's reach and from
   which the motion, planned whole before anything moves, follows it: Drake IK for the tool frame at the handle's
   hold (handles.py) backed off along its approach, at the hold, then along the joint's path (an arc for a door, a
   line for a drawer) every PATH_STEP of the handle's travel, each from the one before; where none follows as far as
   needed, it opens as far as the furthest of them follows if the camera sees into the inside through that (the arm's
   reach stops it: a wall cupboard's door), else the open fails HANDLE_UNREACHABLE before the arm moves. From where
   it stopped, the others of those stances (nearest the handle first) are tried for a hold that takes it on, up to
   SEGMENTS holds in all: the TUM wall cupboard's door7, which one stance's arm follows to 0.995 of the 1.301 rad
   the camera needs (from where the look stance shows 39 % of its shelf), goes on to 1.301 from a second stance.
4. The run: the fingers close on the handle and the gripper holds it (a weld from the tool frame to the part, the
   world's handle welds); the part's detent, which held it closed until now, lets it go; the arm follows the path;
   how far the part came is what the robot's own kinematics say of the tool frame (Hold.joint_value). The arm lags its reference under
   the part's load, so it aims past the end by what the part lacks of it, up to CORRECTIONS times; still short of the
   goal by more than the bisection's resolution: STUCK. The detent holds the part where it stands (a door stays
   where it is left; executive.drake.detents), the gripper lets go, backs off and the arm tucks; the robot's record
   of the part is what it measured.
   The base drives to the look stance (the grid round the open part).
Closing is each hold's own arm path run backwards, the last first, from the stance that made it (the configurations
that held the handle on the way out), where that arm holds nothing (it may hold what the robot took out); else, or
where the hand cannot take the handle where the part stands, a motion back to where that hold began (the first:
closed) planned from that stance if the arm follows the handle from there, else from the first of the others that
does (asked to close from the stance that opened it, the retry of a close that failed elsewhere, from that stance
alone).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from pydrake.math import RigidTransform

from executive.contract.results import FailureReason
from executive.contract.robot import Opening, PlanarPose
from executive.drake.actions import ActionFailure, Steps, move_joints, succeeded
from executive.drake.arm import Arm
from executive.drake.arm_motion import ARM_SEGMENT_TIME, GRIPPER_TIME
from executive.drake.base import Base
from executive.drake.containers import OPEN, Containers
from executive.drake.handles import HOLD_DISTANCE, Hold
from executive.drake.head import Head
from executive.drake.object_models import ObjectExtent
from executive.drake.simulation import Simulation
from knowledge.model import Joint
from knowledge.opening import CLEAR_ANGLE, Stance, motion, open_from
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

PATH_STEP = 0.03  # m of the handle's travel between IK points along the joint's path
OPENING_STEPS = 6  # halvings of the joint's range in the search for the needed opening
SEGMENTS = 3  # holds of the handle, each from another stance, an opening the arm stops short of is made in at most
GRIP = 0.3  # the gripper's opening (of its range) round a handle: the gripper's weld holds it, not the fingers
LOOK_CANDIDATES = 32  # of the stances clear of the sweep, spread over them, compared for the view they give
STANCES_TRIED = 12  # of the reaching stances, best first, tried for an arm path that follows the handle
CORRECTIONS = 3  # times the arm aims past the path's end by what the part lacks of it
ANGLE_TOLERANCE = 0.01  # rad the hand's orientation may stray from the hold's along the path
POINT = ObjectExtent(0.0, 0.0)  # the needed opening shows every point of the inside's floors


@dataclass(frozen=True)
class _Plan:
    """An opening or closing motion planned whole: the stance, the arm, the torso height, the joint value it goes
    to and the arm's configurations (backed off from the handle, at it, then along the path)."""

    stance: Stance
    arm: str
    torso: float
    last: float
    path: list[tuple[float, ...]]
    values: tuple[float, ...] = ()  # the joint's value at each configuration from the hold on (path[1:])


class Opener:
    def __init__(self, sim: Simulation, semantic_map: SemanticMap, base: Base, arm: Arm, head: Head,
                 containers: Containers):
        self.sim, self.semantic_map, self.base, self.arm, self.head = sim, semantic_map, base, arm, head
        self.containers = containers
        self._opened_with: dict[str, list[_Plan]] = {}  # part -> the plans that opened it, in turn

    def closing_arms(self) -> frozenset[str]:
        """The arms whose holds opened a part still open: each closes it by running its own path back, where it
        holds nothing then."""
        return frozenset(plan.arm for plans in self._opened_with.values() for plan in plans)

    # --- what and from where ------------------------------------------------------------------
    def _part(self, part: str) -> tuple[Hold, list[Stance], float]:
        """The part's hold, the stances knowledge.opening finds clear of its sweep (those that reach the handle's
        path first, best first) and how far it goes (its limit, or short of the fixed body it would meet)."""
        containers = self.containers
        if not containers.knows(part):
            raise ActionFailure(FailureReason.INVALID_GOAL, f"{part!r} is no door or drawer of the map")
        inside, hold = containers.inside(part), containers.hold(part)
        if inside is None:
            raise ActionFailure(FailureReason.INVALID_GOAL, f"{part} closes nothing hollow")
        if hold is None:
            raise ActionFailure(FailureReason.HANDLE_UNREACHABLE, f"{part} has no handle or knob to hold")
        piece = containers.piece_of(part)
        if piece.level != self.base.level().name:
            raise ActionFailure(FailureReason.WRONG_FLOOR, f"{part} is on {piece.level}")
        others = containers.level_furniture(piece.level)
        move = motion(piece, part, self.semantic_map.hierarchy, others=others)
        if move.blocked():
            raise ActionFailure(FailureReason.BLOCKED, f"{part} meets a fixed body {move.free_gap:.3f} m out "
                                                       f"(at {move.free:.3f} of {float(hold.joint.upper):.3f})")
        room = next((r for r in self.semantic_map.rooms if r.name == inside.room), None)
        stances = [] if room is None else open_from(move, room, others, self.base.level().pose.z)
        if not any(s.reaches for s in stances):
            raise ActionFailure(FailureReason.HANDLE_UNREACHABLE,
                                f"no stance clear of {part}'s sweep has its handle's path within an arm's reach")
        return hold, stances, min(float(hold.joint.upper), move.free)

    def _base_pose(self, stance: Stance) -> tuple[float, float, float, float]:
        return (stance.pose.x, stance.pose.y, stance.pose.z, stance.pose.yaw)

    def look_stance(self, hold: Hold, stances: list[Stance], limit: float) -> tuple[Stance, float, np.ndarray]:
        """Where to look in from, how much of the inside it shows, and which shelves the camera sees at all: of
        LOOK_CANDIDATES of `stances` (all clear of the part's sweep, spread over them), the one that shows the most of
        the shelves some candidate shows, with the part at `limit`, of equals the nearest the inside (the detectors
        see better near)."""
        inside = self.containers.inside(hold.part)
        candidates = stances[::max(1, len(stances) // LOOK_CANDIDATES)]
        shelves = [self.shelf_coverage(hold.part, stance, limit) for stance in candidates]
        seen = np.asarray(shelves).max(axis=0) > 0.0
        scored = [(float(cover[seen].min()) if seen.any() else 0.0,
                   -math.hypot(stance.pose.x - inside.pose.x, stance.pose.y - inside.pose.y), k)
                  for k, (stance, cover) in enumerate(zip(candidates, shelves))]
        coverage, _, k = max(scored)
        return candidates[k], coverage, seen

    def needed(self, hold: Hold, stance: Stance, limit: float, seen: np.ndarray) -> tuple[float, float, float]:
        """(the least opening that shows as much of the inside from `stance` as the part at `limit` does, that much
        as a fraction of the worst-seen shelf, the search's resolution) per the module docstring."""
        upper = float(hold.joint.upper)
        best = self.coverage(hold.part, stance, limit, seen)
        low, high = 0.0, limit
        for _ in range(OPENING_STEPS):
            middle = (low + high) / 2
            if self.coverage(hold.part, stance, middle, seen) >= best - 1e-9:
                high = middle
            else:
                low = middle
        return high, best, upper / 2 ** OPENING_STEPS

    def coverage(self, part: str, at: Stance | PlanarPose, value: float, seen: np.ndarray | None = None) -> float:
        """The least coverage over the `seen` shelves (`look_stance`; by default all) of the inside `part` closes,
        the part at `value`, seen from a stance or a base pose `at`."""
        cover = self.shelf_coverage(part, at, value)
        seen = np.ones(len(cover), dtype=bool) if seen is None else seen
        return float(cover[seen].min()) if seen.any() else 0.0

    def shelf_coverage(self, part: str, at: Stance | PlanarPose, value: float) -> np.ndarray:
        """Each shelf's coverage (view_planning.py) of the inside `part` closes, the part at `value`, seen from a
        stance or a base pose `at`."""
        view = self.containers.view(part, value)
        planner = self.head.view_planner()
        pose = at.pose if isinstance(at, Stance) else at
        planner.kinematics.stand_at(pose.x, pose.y, pose.yaw)
        return np.array([planner.plan(surface, POINT, view.window).coverage for surface in view.surfaces])

    def _path(self, hold: Hold, stance: Stance, values: np.ndarray, arm: str, torso: float) -> list[tuple[float, ...]]:
        """IK configurations: backed off from the hold at values[0], at it, then along the path through `values`."""
        planner = self.arm.planner()
        grasp = hold.tool_pose(float(values[0]))
        backed = grasp @ RigidTransform([-planner.settings.pregrasp_offset, 0.0, 0.0])
        piece = self.containers.piece_of(hold.part)
        held = self.containers.part_boxes(hold.part)  # what the hand holds moves with it
        obstacles = [box for box in self.arm.obstacles_near(grasp.translation())
                     if box != (piece.pose, piece.size) and box not in held]
        poses = [backed, grasp] + [hold.tool_pose(float(q)) for q in values[1:]]
        return planner.follow([self._base_pose(stance)], torso, poses, None, obstacles, arm, ANGLE_TOLERANCE)

    def _values(self, hold: Hold, first: float, last: float) -> np.ndarray:
        steps = max(1, math.ceil(hold.path_length(first, last) / PATH_STEP))
        return np.linspace(first, last, steps + 1)

    def _plan(self, hold: Hold, stances: list[Stance], first: float, last: float,
              enough: Callable[[float], bool] | None = None) -> _Plan:
        """From the first of the reaching `stances` (of STANCES_TRIED; those whose better arm holds nothing first)
        from which an arm that holds nothing (the stance's better one first) follows the handle from `first` to
        `last`: the motion. Where none follows all the way, the one that follows furthest if `enough` says that far
        will do (an opening the camera sees into: the arm's reach, not the part, is what stops it)."""
        low, high = self.arm.planner().torso_range
        short = []
        furthest: _Plan | None = None
        held = self.arm.holding_arm()
        values = self._values(hold, first, last)
        reaching = sorted((s for s in stances if s.reaches), key=lambda s: _letter(s.arm) == held)  # a free arm's first
        for stance in reaching[:STANCES_TRIED]:
            better = _letter(stance.arm)
            torso = float(np.clip(stance.torso_lift, low, high))
            for arm in [a for a in (better, "l" if better == "r" else "r") if a != held]:
                path = self._path(hold, stance, values, arm, torso)
                if len(path) == len(values) + 1:
                    return _Plan(stance, arm, torso, last, path, tuple(map(float, values)))
                came = abs(values[len(path) - 2] - first) if len(path) >= 3 else 0.0
                if came > 0.0 and (furthest is None or came > abs(furthest.last - first)):
                    furthest = _Plan(stance, arm, torso, float(values[len(path) - 2]), path,
                                     tuple(map(float, values[:len(path) - 1])))
                short.append(f"({stance.pose.x:.2f}, {stance.pose.y:.2f}) {arm}: "
                             + (f"{values[len(path) - 2]:.3f}" if len(path) >= 2 else "not held"))
        if furthest is not None and enough is not None and enough(furthest.last):
            LOG.info("%s: the arm follows its handle to %.3f of %.3f; the camera sees into that", hold.part,
                     furthest.last, last)
            return furthest
        raise ActionFailure(FailureReason.HANDLE_UNREACHABLE, f"no arm path follows {hold.part}'s handle from "
                                                              f"{first:.3f} to {last:.3f}; it comes from "
                                                              f"{'; '.join(short)}")

    # --- the actions ----------------------------------------------------------------------------
    def open(self, part: str) -> Steps:
        if part not in self.sim.world.detents:
            raise ActionFailure(FailureReason.STUCK, f"{part} is fixed closed in this world: the mission was set up to "
                                                     "open no container (MissionSetup.opens_containers)")
        hold, stances, limit = self._part(part)
        look, coverage, seen = self.look_stance(hold, stances, limit)
        if coverage <= 0.0:
            raise ActionFailure(FailureReason.BLOCKED, f"{part} goes to {limit:.3f} of {float(hold.joint.upper):.3f} "
                                                       f"before it meets a fixed body; the camera sees nothing in")
        needed, coverage, resolution = self.needed(hold, look, limit, seen)
        needed = max(needed, hand_opening(hold.kind, hold.joint, limit))
        plan = self._plan(hold, stances, self.containers.opening(part), needed,
                          enough=lambda value: self.coverage(part, look, value, seen) > 0.0)
        LOG.info("open %s from (%.2f, %.2f): %.3f %s of %.3f shows %.0f%% of its inside from (%.2f, %.2f)", part,
                 plan.stance.pose.x, plan.stance.pose.y, needed, "rad" if hold.kind == "door" else "m",
                 hold.joint.upper, 100 * coverage, look.pose.x, look.pose.y)
        yield from self._drive(plan.stance, 0.0, 0.2)
        reached = yield from self._move(hold, plan, resolution, 0.2, 0.6)
        segments = [plan]
        while plan.last < needed - resolution and len(segments) < SEGMENTS:  # the arm stopped it short: on from another
            used = {(s.pose.x, s.pose.y) for s in (p.stance for p in segments)}
            handle = hold.tool_pose(reached).translation()[:2]  # the others, nearest the handle where it stands first
            others = sorted((s for s in stances if (s.pose.x, s.pose.y) not in used),
                            key=lambda s: math.hypot(s.pose.x - handle[0], s.pose.y - handle[1]))
            try:
                plan = self._plan(hold, others, reached, needed,
                                  enough=lambda value, start=reached: abs(value - start) > resolution)
            except ActionFailure as failure:
                LOG.info("%s: no other stance takes it on from %.3f (%s)", part, reached, failure)
                break
            LOG.info("%s: on from %.3f to %.3f from (%.2f, %.2f)", part, reached, plan.last, plan.stance.pose.x,
                     plan.stance.pose.y)
            yield from self._drive(plan.stance, 0.6, 0.7)
            reached = yield from self._move(hold, plan, resolution, 0.7, 0.9)
            segments.append(plan)
        self._opened_with[part] = segments
        yield from self._drive(look, 0.9, 1.0)
        look_from = PlanarPose(self.base.floor, look.pose.x, look.pose.y, look.pose.yaw)
        return succeeded(f"opened {part} to {reached:.3f} (needed {needed:.3f})",
                         Opening(part, reached, needed, look_from))

    def close(self, part: str, from_opening_stance: bool = False) -> Steps:
        start = self.containers.opening(part)
        if abs(start) <= OPEN:
            return succeeded(f"{part} is closed", Opening(part, start, 0.0))
        hold, stances, _ = self._part(part)
        resolution = float(hold.joint.upper) / 2 ** OPENING_STEPS
        # the opening's segments still open, last first (kept until the part is closed: a retry closes from them)
        segments = self._opened_with.get(part, [])
        remaining: list[_Plan | None] = [p for p in segments if abs(p.values[0]) < abs(start) - resolution] or [None]
        for k, opened in enumerate(reversed(remaining)):
            start = self.containers.opening(part)
            goal = opened.values[0] if opened is not None and opened is not remaining[0] else 0.0
            free = opened is not None and opened.arm != self.arm.holding_arm()  # it may hold what was taken out
            plan = self._back(hold, opened, start) if free else None
            if plan is None:
                first = [opened.stance] if opened is not None else []
                plan = self._plan(hold, first if from_opening_stance and first else first + stances, start, goal)
            lo, hi = k / len(remaining), (k + 1) / len(remaining)
            yield from self._drive(plan.stance, lo, lo + 0.3 * (hi - lo))
            reached = yield from self._move(hold, plan, resolution, lo + 0.3 * (hi - lo), hi)
        self._opened_with.pop(part, None)
        return succeeded(f"closed {part} ({reached:.3f} from closed)", Opening(part, reached, 0.0))

    def _back(self, hold: Hold, opened: _Plan, start: float) -> _Plan | None:
        """The opening's own arm path run backwards from where the part stands (`start`), from the stance that opened
        it: the hand takes the handle there (IK from the opening's configuration nearest it, from its approach where
        that is in reach, else straight) and then goes through
        the configurations that held it on the way out (a path planned afresh from the open end may take another
        branch of the IK that does not come all the way back). None where the hand cannot take it there."""
        first = opened.values[0]
        within = [k for k, value in enumerate(opened.values) if abs(value - first) < abs(start - first) - 1e-9]
        nearest = min(range(len(opened.values)), key=lambda k: abs(opened.values[k] - start))
        offset = RigidTransform([-self.arm.planner().settings.pregrasp_offset, 0.0, 0.0])
        grasp = hold.tool_pose(start)
        base, planner = [self._base_pose(opened.stance)], self.arm.planner()
        taken = planner.follow(base, opened.torso, [grasp @ offset, grasp], opened.path[1 + nearest], (), opened.arm,
                               ANGLE_TOLERANCE)
        if len(taken) < 2:  # the backed-off approach is out of reach at that opening: straight to the handle
            taken = planner.follow(base, opened.torso, [grasp], opened.path[1 + nearest], (), opened.arm,
                                   ANGLE_TOLERANCE) * 2
        if len(taken) < 2:
            return None
        values = (start, *(opened.values[k] for k in within[::-1]))
        return _Plan(opened.stance, opened.arm, opened.torso, values[-1],
                     [*taken, *(opened.path[1 + k] for k in within[::-1])], values)

    def _drive(self, stance: Stance, lo: float, hi: float) -> Steps:
        return (yield from self.base.drive(self.base.grid(self.base.level().name),
                                           (stance.pose.x, stance.pose.y, stance.pose.yaw), lo, hi))

    def _move(self, hold: Hold, plan: _Plan, resolution: float, lo: float, hi: float) -> Steps:
        """Grasp the handle, take the part along the plan's path, let go: the value it came to."""
        sim, motion, part = self.sim, self.arm.motion, hold.part
        arm, path, stance, torso = plan.arm, plan.path, plan.stance, plan.torso
        first = self.containers.opening(part)
        span = hi - lo
        yield from motion.move_torso(torso, lo, lo + 0.15 * span, {**motion.gripper(arm, 1.0),
                                                                   **motion.arm_targets(arm, path[0])}, ARM_SEGMENT_TIME)
        yield from motion.run_arm(arm, [path[1]], lo + 0.15 * span, lo + 0.25 * span)
        yield from move_joints(sim, motion.gripper(arm, GRIP), GRIPPER_TIME, lo + 0.25 * span, lo + 0.3 * span,
                               message=f"closing the gripper on {part}'s handle")
        off = float(np.linalg.norm(self._tool(arm).translation() - hold.tool_pose(first).translation()))
        if off > HOLD_DISTANCE:
            yield from self._let_go(arm, hold, first, stance, torso, lo + 0.3 * span, hi)
            raise ActionFailure(FailureReason.HANDLE_UNREACHABLE, f"{part}'s handle is {off:.3f} m from the fingers")
        detent = sim.world.detents[part]
        weld = sim.world.handle_welds[(part, arm)]
        sim.plant.SetConstraintActiveStatus(sim.plant_context, weld, True)
        detent.release(sim.plant_context)
        yield from motion.run_arm(arm, path[2:], lo + 0.3 * span, lo + 0.7 * span, via=True)
        reached = hold.joint_value(self._tool(arm))
        aim = plan.last
        for _ in range(CORRECTIONS):  # the arm lags under the part's load: aim past the goal by what it lacks
            if abs(reached - plan.last) <= resolution / 2:
                break
            aim += plan.last - reached
            further = self.arm.planner().follow([self._base_pose(stance)], torso, [hold.tool_pose(aim)],
                                                motion.configuration(arm), (), arm, ANGLE_TOLERANCE)
            if not further:
                break
            yield from motion.run_arm(arm, further, lo + 0.7 * span, lo + 0.8 * span, via=True)
            reached = hold.joint_value(self._tool(arm))
        detent.hold(sim.plant_context)
        sim.plant.SetConstraintActiveStatus(sim.plant_context, weld, False)
        self.containers.set_opening(part, reached)
        yield from self._let_go(arm, hold, reached, stance, torso, lo + 0.8 * span, hi)
        if abs(reached - plan.last) > resolution:
            raise ActionFailure(FailureReason.STUCK, f"{part} came to {reached:.3f} of {plan.last:.3f}")
        return reached

    def _let_go(self, arm: str, hold: Hold, value: float, stance: Stance, torso: float, lo: float, hi: float) -> Steps:
        """Open the fingers, back off along the approach and tuck the arm."""
        motion = self.arm.motion
        yield from move_joints(self.sim, motion.gripper(arm, 1.0), GRIPPER_TIME, lo, lo + (hi - lo) / 4,
                               message="letting go")
        backed = hold.tool_pose(value) @ RigidTransform([-self.arm.planner().settings.pregrasp_offset, 0.0, 0.0])
        back = self.arm.planner().follow([self._base_pose(stance)], torso, [backed], motion.configuration(arm), (), arm)
        if back:
            yield from motion.run_arm(arm, back, lo + (hi - lo) / 4, lo + (hi - lo) / 2)
        yield from motion.tuck(arm, lo + (hi - lo) / 2, hi)

    def _tool(self, arm: str) -> RigidTransform:
        """Where the tool frame is, from the robot's own joint positions."""
        frame = self.sim.plant.GetFrameByName(f"{arm}_gripper_tool_frame", self.sim.world.robot)
        return frame.CalcPoseInWorld(self.sim.plant_context)


def hand_opening(kind: str, joint: Joint, limit: float) -> float:
    """The least opening the hand needs into the inside (0: the camera's will do). A door turning about a level
    axis (an oven's, hinged at its bottom edge, opening down towards the robot) stands across the opening below the
    camera's line of sight, which looks in over it from above, and across the hand's way in, which goes in level at
    the grasp height, until it lies flat: knowledge.opening.CLEAR_ANGLE (the opening the placement rule's stances
    keep clear of), or as far as it goes. A door on an upright hinge swings aside: what the camera sees past it the
    hand gets past."""
    if kind != "door" or abs(float(joint.axis[2])) >= math.sqrt(0.5):
        return 0.0
    return min(limit, CLEAR_ANGLE)


def _letter(arm: str) -> str:
    """The Drake model's prefix of knowledge.opening's arm name ("right", "left")."""
    return arm[0]

