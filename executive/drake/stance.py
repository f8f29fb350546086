"""Where the base may stand to reach a point on a furniture top: candidate stances side by side.

For each side of the supporting top (a point with no furniture under it counts as a top of no size),
the base faces the side, and stands slid along it so that the reaching arm's shoulder is in line with
the target (PR2.arm.shoulder_xy), as close to the side as the footprint allows or farther, and slid off
that line where the floor in line is taken. Every candidate is within the arm's reach by geometry alone
(the stretched arm from the shoulder, at the torso height that brings the shoulder nearest the target's
height); whether the floor is free, the stance can be driven to, and the arm's inverse kinematics really
reaches, is for the robot to check. Candidates come most comfortable first: those far enough from the
side for the base to turn on the spot without its corners touching it (the footprint's circumscribed
radius plus its margin), then the rest; among each, the shoulder's horizontal distance to the target
nearest to the one a straight approach leaves (PR2.grasp_standoff ahead).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from executive.contract.robot import Surface
from knowledge.places import compass
from knowledge.robot_profile import RobotProfile


@dataclass(frozen=True)
class StanceCandidate:
    x: float
    y: float
    yaw: float  # facing the side
    arm: str  # the arm that reaches from here ("r" or "l")
    side: str  # which side of the top, by the compass direction it faces
    reach: float  # horizontal distance (m) from that arm's shoulder to the target
    depth: float  # base centre to the side's face (m)


@dataclass(frozen=True)
class SideStances:
    side: str
    candidates: tuple[StanceCandidate, ...]  # within reach by geometry, most comfortable first


def shoulder_xy(profile: RobotProfile, arm: str) -> tuple[float, float]:
    """The arm's shoulder in the base frame (the profile gives the right arm's; the left mirrors it)."""
    x, y = profile.arm.shoulder_xy
    return (x, y if arm == "r" else -y)


def horizontal_reach(profile: RobotProfile, target_z: float, shoulder_z_range: tuple[float, float],
                     from_above: bool = False) -> float:
    """How far from the shoulder, horizontally, the stretched arm gets at the target's height, with the
    torso at the height that brings the shoulder nearest to it; 0 when the height is out of reach. From
    above (a top grasp), the wrist, the hand's length over the target, is what the arm without its hand reaches."""
    low, high = shoulder_z_range
    hand = profile.arm.hand if from_above else 0.0
    dz = max(0.0, target_z + hand - high, low - target_z - hand)
    return math.sqrt(max((profile.arm.reach - hand) ** 2 - dz ** 2, 0.0))


def stance_candidates(surface: Surface, target: tuple[float, float, float], arms: tuple[str, ...],
                      shoulder_z_range: tuple[float, float], profile: RobotProfile,
                      from_above: bool = False) -> list[SideStances]:
    """Candidate stances on each side of `surface` for reaching `target` with one of `arms` (`from_above`: by
    a top grasp)."""
    reach = horizontal_reach(profile, target[2], shoulder_z_range, from_above)
    preferred = {arm: math.hypot(profile.grasp_standoff - shoulder_xy(profile, arm)[0], shoulder_xy(profile, arm)[1])
                 for arm in arms}
    step = profile.grid_resolution / 2
    closest = profile.footprint.length / 2 + profile.footprint.margin  # base centre to the side's face
    turning = profile.footprint.circumscribed_radius + profile.footprint.margin
    u, v = surface.to_local(target[:2])
    sides = []
    for k in range(4):
        normal = surface.yaw + k * math.pi / 2  # outward, in the world
        half_depth = (surface.size[0] if k % 2 == 0 else surface.size[1]) / 2
        # the target in the side's frame: how far in from the face, and where along it (toward the side's
        # tangent, the outward normal turned left)
        inward = half_depth - (u, v, -u, -v)[k]
        along = (v, -u, -v, u)[k]
        yaw = normal + math.pi
        candidates = []
        for arm in arms:
            sx, sy = shoulder_xy(profile, arm)
            depth = closest
            while depth - sx + inward <= reach:
                out = depth - sx + inward  # shoulder to target, across the face
                slide_room = math.sqrt(max(reach ** 2 - out ** 2, 0.0))
                slides = [0.0] + [sign * n * step for n in range(1, int(slide_room / step) + 1) for sign in (1, -1)]
                for slide in slides:
                    # Facing the side, the base's left is minus the tangent, so a shoulder `sy` to the base's
                    # left is in line with the target when the base centre is at `along + sy`.
                    x, y = _side_point(surface, k, half_depth + depth, along + sy + slide)
                    candidates.append(StanceCandidate(x, y, yaw, arm, compass(normal), math.hypot(out, slide),
                                                      depth))
                depth += step
        candidates.sort(key=lambda c: (c.depth < turning - 1e-9, abs(c.reach - preferred[c.arm]), c.arm))
        sides.append(SideStances(compass(normal), tuple(candidates)))
    return sides


def _side_point(surface: Surface, k: int, out: float, along: float) -> tuple[float, float]:
    """The world point `out` from the top's centre along side k's outward normal and `along` its tangent."""
    normal = surface.yaw + k * math.pi / 2
    nx, ny = math.cos(normal), math.sin(normal)
    return (surface.centre[0] + out * nx - along * ny, surface.centre[1] + out * ny + along * nx)


def reading_candidates(surface: Surface, target: tuple[float, float, float], farthest: float,
                       profile: RobotProfile) -> list[SideStances]:
    """Candidate stances on each side of `surface` from which the head might read a logo at `target`: facing the
    side, from as close as the footprint allows out to `farthest` from the target (horizontally, base centre to
    target), slid along the side within that distance; nearest the target first (whether the logo is legible from
    one, the floor free and a path there, is for the robot to check)."""
    step = profile.grid_resolution
    closest = profile.footprint.length / 2 + profile.footprint.margin
    u, v = surface.to_local(target[:2])
    sides = []
    for k in range(4):
        normal = surface.yaw + k * math.pi / 2
        half_depth = (surface.size[0] if k % 2 == 0 else surface.size[1]) / 2
        inward, along = half_depth - (u, v, -u, -v)[k], (v, -u, -v, u)[k]
        candidates, depth = [], closest
        while depth + inward <= farthest:
            out = depth + inward
            slide_room = math.sqrt(max(farthest ** 2 - out ** 2, 0.0))
            for slide in [0.0] + [sign * n * step for n in range(1, int(slide_room / step) + 1) for sign in (1, -1)]:
                x, y = _side_point(surface, k, half_depth + depth, along + slide)
                candidates.append(StanceCandidate(x, y, normal + math.pi, "", compass(normal), math.hypot(out, slide),
                                                  depth))
            depth += step
        candidates.sort(key=lambda c: c.reach)
        sides.append(SideStances(compass(normal), tuple(candidates)))
    return sides
