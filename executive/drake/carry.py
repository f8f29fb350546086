"""Carrying what the gripper holds: from the grasp up and back over the base into the carry posture, and from
the carry posture out to a put-down, inside the footprint the navigation plans with (an object that fits
nowhere over the base is held out ahead as little as it takes).

`Held` is what the arm holds and how; `Carry` plans and runs the motions between a grasp or put-down plan and
the carry posture, on the grasp planner's inverse kinematics, for one held object.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from executive.contract.robot import GraspPlan
from executive.drake.actions import Steps
from executive.drake.arm_motion import ArmMotion
from executive.drake.base import Base
from executive.drake.grasp_planner import CarryPosture, GraspPlanner, HeldShape
from executive.drake.object_classes import TOP, ObjectClass
from executive.drake.stance import shoulder_xy
from knowledge.model import Pose, Size
from knowledge.relations import box_corners, footprint_gaps
from knowledge.robot_profile import PR2

LOG = logging.getLogger(__name__)


@dataclass
class Held:
    """What the gripper holds: the name the caller gave it, the simulated body, the arm, the object's class,
    whether the hand was turned to its heading (its outline there is known), and the carry posture."""

    name: str
    body: str
    arm: str
    entry: ObjectClass
    aligned: bool = False
    posture: CarryPosture | None = None

    def shape(self) -> HeldShape:
        """What the arm holds: a box of its outline where the hand was turned to it, else a cylinder."""
        return HeldShape.of(self.entry, self.aligned)


@dataclass(frozen=True)
class WayOut:
    """The front a held object leaves a container through: the box of the inside it stood in (a door's: shelves
    between boards, open only at the front) and the front's outward normal in the plane."""

    pose: Pose
    size: Size
    outward: tuple[float, float]


class Carry:
    def __init__(self, base: Base, motion: ArmMotion, planner: Callable[[], GraspPlanner], held: Held):
        self.base, self.motion, self.planner, self.held = base, motion, planner, held

    def over_front_edge(self, arm: str, z: float, held_out: float = 0.0) -> tuple[float, float, float]:
        """A tool point over the base's front edge (or `held_out` ahead of it, for an object carried out
        ahead), in line with `arm`'s shoulder, at height `z`: where the held object passes between the
        furniture and the carry posture without sweeping the furniture."""
        held = self.held.shape()
        settings, base = self.planner().settings, self.base.planning_pose()
        # in from the front edge by how far the object reaches ahead of the grasp point, the gripper's allowed
        # tilt over its half-height and the planner's clearance
        ahead = PR2.footprint.length / 2 + held_out - held.ahead() - held.height / 2 * math.sin(settings.vertical_tolerance) - \
            settings.clearance
        _, sy = shoulder_xy(PR2, arm)
        c, s = math.cos(base[3]), math.sin(base[3])
        return (base[0] + c * ahead - s * sy, base[1] + s * ahead + c * sy, z)

    def to_carry(self, arm: str, plan: GraspPlan, lo: float, hi: float,
                 obstacles: Sequence[tuple[Pose, Size]] = (), way_out: WayOut | None = None) -> Steps:
        """From the grasp, lift the object off its support (`lift`: over what stands between it and the base),
        draw it out through the front of the inside it stood in (`way_out`, `out_through_front`), then back over the
        base's front edge, and fold the arm into the carry posture, inside the footprint the navigation plans with
        (the torso raised first where the posture needs it higher)."""
        planner, base = self.planner(), self.base.planning_pose()
        grasp = np.asarray(plan.object_position, dtype=float)
        out = self.out_through_front(grasp, way_out)
        lift = self.lift(arm, plan, obstacles, out)
        raised = grasp + (0.0, 0.0, lift)
        way = [raised, *(point + (0.0, 0.0, lift) for point in out)]
        over_base = max(float(raised[2]), self.over_base(base))
        if over_base > raised[2]:  # up to where it passes over the base's top, before it comes over the footprint
            way += self.straight(way[-1], np.append(way[-1][:2], over_base))
        lifted = self.via(arm, plan.torso, way, plan.joint_trajectory[-1])
        seed = lifted[-1] if lifted else plan.joint_trajectory[-1]

        def to_front_edge(held_out: float = 0.0) -> list[tuple[float, ...]]:
            edge = self.front_edge(arm, plan.torso, over_base, seed, held_out)
            if not edge or way_out is None or not lifted:
                return edge
            turn = planner.tool_position(base, plan.torso, seed, arm)  # from out of the front, straight there too
            ahead = planner.tool_position(base, plan.torso, edge[0], arm)
            return self.via(arm, plan.torso, self.straight(turn, ahead)[:-1], seed) + edge
        path = lifted + to_front_edge()
        held = self.held.shape()
        carry = planner.carry_configuration(arm, held, path[-1] if path else plan.joint_trajectory[-1])
        if carry is None:
            LOG.warning("no carry posture for the %s arm holding %s: the arm stays where it is", arm, self.held.name)
        elif carry.held_out:
            path = lifted + to_front_edge(carry.held_out)
        self.held.posture = carry
        if carry is None or not path:
            return (yield from self.motion.run_arm(arm, path, lo, hi, via=True))
        torso = max(plan.torso, carry.min_torso)
        folding = planner.fold(base, torso, path[-1], carry.joints, arm, held.kind, held.across(base[3]))
        middle = (lo + hi) / 2
        yield from self.motion.run_arm(arm, path, lo, middle, via=True)
        if torso > plan.torso:
            yield from self.motion.move_torso(torso, middle, middle, {})
        return (yield from self.motion.run_arm(arm, folding, middle, hi, via=True))

    def over_base(self, base: Sequence[float]) -> float:
        """The lowest grasp point from which the held object passes over the base's top (the profile's footprint
        height above the floor the base stands on, `base`'s z) by the planner's clearance: drawn towards the base's
        front edge lower, it meets the base's front, and the arm stalls short of its carry posture with the object
        held out beside the footprint (docs/containers.md: the TUM kitchen's door10 cup)."""
        held = self.held.shape()
        below = held.height / 2 if held.grasp_height is None else held.grasp_height
        return float(base[2]) + PR2.footprint.height + self.planner().settings.clearance + below

    def out_through_front(self, grasp: np.ndarray, way_out: WayOut | None) -> list[np.ndarray]:
        """Grasp points straight out along the front's outward normal from `grasp`, the held object's radius apart,
        to where its footprint is clear of the inside's box by the planner's clearance ([] without a
        `way_out`). Drawn from the grasp straight to the base's front edge, an object behind a door is swept
        sideways along its shelf past whatever stands beside it, which a search for one class need not have detected
        (docs/containers.md); straight out, it keeps its distance from everything on the shelf beside it, as the
        arm's joints move between points this near (a joint-space step between far points strays from the line)."""
        if way_out is None:
            return []
        held, settings = self.held.shape(), self.planner().settings
        outward = np.asarray(way_out.outward, dtype=float)
        depth = float(np.max((box_corners(way_out.pose, way_out.size) - grasp[:2]) @ outward))
        distance = depth + held.radius + settings.clearance  # the footprint's centre this far out: clear of the front
        if distance <= 0.0:
            return []
        return self.straight(grasp, grasp + np.append(outward * distance, 0.0))

    def straight(self, start: np.ndarray, end: np.ndarray) -> list[np.ndarray]:
        """Points from `start` (left out) to `end` on the straight line, the held object's radius apart: the arm's
        joints, run from one to the next, keep the object on the line (run between far points, their interpolation
        sweeps it sideways and dips it towards its shelf)."""
        steps = max(1, math.ceil(float(np.linalg.norm(end - start)) / self.held.shape().radius))
        return [start + (end - start) * k / steps for k in range(1, steps + 1)]

    def lift(self, arm: str, plan: GraspPlan, obstacles: Sequence[tuple[Pose, Size]],
             out: Sequence[np.ndarray] = ()) -> float:
        """How far the object is raised off its support before it is drawn back over the base's front edge: half
        the approach's back-off, or as much higher as it takes to pass over the tops of the `obstacles` (the boxes
        the grasp was planned among) that the object's footprint crosses on its way there, by the
        planner's clearance: a cup in an open drawer's tray is drawn over the tray's side board, not into it (the
        arm stalled there and the robot drove off with the cup held out beside it, into the furniture beside the
        drawer, which then could not close). What the footprint already overlaps where it stands (a board it
        stands against, the top it stands on) is not crossed, and a box whose top the object could pass over
        only through what is above its way (a cupboard's side board, under the cupboard's top) is left as before:
        there the way out is the open front. The way runs through the points `out` (out_through_front), if any."""
        settings, held = self.planner().settings, self.held.shape()
        grasp = np.asarray(plan.object_position, dtype=float)
        bottom = grasp[2] - (held.height / 2 if held.grasp_height is None else held.grasp_height)
        edge = np.asarray(self.over_front_edge(arm, float(grasp[2])), dtype=float)
        turn = np.asarray(out[-1], dtype=float)[:2] if out else grasp[:2]

        def along(start: np.ndarray, end: np.ndarray) -> np.ndarray:  # the footprint's centre, a half radius apart
            return np.linspace(start, end, max(2, math.ceil(float(np.linalg.norm(end - start)) / (held.radius / 2)) + 1))
        way = np.vstack([along(grasp[:2], turn), along(turn, edge[:2])[1:]])
        reach = held.radius + settings.clearance
        crossed, ceiling = [], math.inf
        for pose, size in obstacles:
            gap = footprint_gaps(way, pose, size)
            low, top = pose.z - size.height / 2, pose.z + size.height / 2
            if low >= bottom + held.height and np.any(gap <= reach):  # above the object, over its way
                ceiling = min(ceiling, low)
            elif top > bottom + settings.clearance and gap[0] > reach and np.any(gap <= reach):
                crossed.append(top)
        lift = settings.pregrasp_offset / 2
        for top in crossed:
            needed = top - bottom + settings.clearance
            if bottom + needed + held.height + settings.clearance <= ceiling:
                lift = max(lift, needed)
        return lift

    def from_carry(self, arm: str, plan: GraspPlan) -> list[tuple[float, ...]]:
        """Configurations from the carry posture to the put-down plan's start: out over the base's front edge
        at the put-down height (lifted), the way `to_carry` folds in, reversed."""
        planner, base = self.planner(), self.base.planning_pose()
        lifted = plan.object_position[2] + planner.settings.pregrasp_offset / 2
        held_out = self.held.posture.held_out if self.held.posture else 0.0
        over_edge = self.front_edge(arm, plan.torso, lifted, plan.joint_trajectory[0], held_out)
        if not over_edge:
            return []
        held = self.held.shape()
        folding = planner.fold(base, plan.torso, over_edge[0], self.motion.configuration(arm), arm, held.kind,
                               held.across(base[3]))
        return [*reversed(folding[:-1]), over_edge[0]]

    def front_edge(self, arm: str, torso: float, z: float, seed: Sequence[float],
                    held_out: float = 0.0) -> list[tuple[float, ...]]:
        """Arm joints with the held object over the base's front edge (`over_front_edge`) at height `z`, or as
        little higher as the arm's kinematics need, in steps of the lift (a hand pointing down reaches in near
        the body only about as high as its shoulder), up to the highest the tool can be: the stretched arm
        above the shoulder (for a hand pointing down, the tool a hand's length below the wrist so stretched);
        [] when none is reachable."""
        planner, base = self.planner(), self.base.planning_pose()
        held = self.held.shape()
        heading = held.across(base[3])
        shoulder = planner.shoulder_position(base, torso, arm)[2]
        highest = shoulder + PR2.arm.reach - (2 * PR2.arm.hand if held.kind == TOP else 0.0)
        step = planner.settings.pregrasp_offset / 2
        for height in np.arange(z, max(highest, z) + 1e-9, step):
            point = self.over_front_edge(arm, float(height), held_out)
            q = planner.waypoint(base, torso, point, seed, arm, held.kind, heading)
            if q is not None:
                if height > z:
                    LOG.info("over the front edge at %.2f m, %.2f m above the lift (the arm reaches no lower there)",
                             height, height - z)
                return [q]
        LOG.warning("no arm configuration holds %s over the front edge from %.2f m up to %.2f m", self.held.name, z,
                    highest)
        return []

    def via(self, arm: str, torso: float, points: Sequence[Sequence[float]],
             seed: Sequence[float]) -> list[tuple[float, ...]]:
        """Arm configurations with the tool upright (for the held object's grasp) at each point in turn, each
        solved from the one before."""
        base = self.base.planning_pose()
        held = self.held.shape()
        kind, heading = held.kind, held.across(base[3])
        path = []
        for point in points:
            q = self.planner().waypoint(base, torso, point, seed, arm, kind, heading)
            if q is None:
                LOG.warning("no arm configuration with the tool at %s", tuple(round(v, 2) for v in point))
                continue
            path.append(q)
            seed = q
        return path
