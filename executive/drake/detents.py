"""What holds a door or drawer where it stands while no hand holds it: a detent, the joint's own damping, set in the
plant's Context so high that the part does not creep off where it was left, and zero while a hand moves it.

Why not a joint lock: Drake 1.51 crashes computing contact with the world body's geometry once any joint is locked
(its joint-locking contact filter takes the world's invalid tree index; Drake issue 24773), so a building with doors
had to be built on a body welded to the world, which SceneGraph re-poses and tests against itself every step: a third
more wall time on every mission (docs/containers.md). Why not a constraint (a rigid distance constraint from the part
to its container, its points and length in the Context, was tried): SAP evaluates every active constraint at every
step, which cost the idle default building 0.5 s of wall time per minute simulated against 0.7 s for all the rest.
SAP treats joint damping implicitly, in the dynamics' matrix, so a damping of any size is stable and costs nothing
per step; the part keeps its degree of freedom, and its joint's limits stay its stops.

How high: a viscous detent lets a steady load move the part at load / damping. The design load is the part's own
weight at its centre of mass's lever about a hinge's axis (along a slide, the weight itself), whichever way the axis
lies: for a flap door left open, what gravity does; for a door on an upright hinge or a drawer, a push as strong as
its weight. The damping is the one under which that load for `horizon` seconds moves no point of the part, its handle
included, by more than HOLD_DISTANCE, the gap the gripper takes a handle across: wherever the robot's record says it
left the part, its hand finds the handle again.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.tree import Joint, RevoluteJoint

from executive.drake.handles import HOLD_DISTANCE

@dataclass(frozen=True)
class Detent:
    """The damping that holds one door or drawer (`joint`) where it is left."""

    joint: Joint
    damping: float  # N·m·s/rad for a hinge, N·s/m for a slide

    @staticmethod
    def add(joint: Joint, half_extents: np.ndarray, horizon: float) -> "Detent":
        """The detent of `joint` (of an unfinalized plant), holding it from the start; `half_extents`: of the box
        round the part's boards, about its body's origin."""
        detent = Detent(joint, _damping(joint, half_extents, horizon))
        joint.set_default_damping_vector([detent.damping])
        return detent

    def hold(self, context) -> None:
        """Hold the part where it stands now."""
        self.joint.SetDampingVector(context, [self.damping])

    def release(self, context) -> None:
        """Let the part move freely (a hand holds it)."""
        self.joint.SetDampingVector(context, [0.0])

    def holding(self, context) -> bool:
        return bool(self.joint.GetDampingVector(context)[0] > 0.0)


def _damping(joint: Joint, half_extents: np.ndarray, horizon: float) -> float:
    """The damping under which the part's weight at its lever moves none of it HOLD_DISTANCE in `horizon` s."""
    body = joint.frame_on_child().body()
    weight = body.default_mass() * float(np.linalg.norm(joint.GetParentPlant().gravity_field().gravity_vector()))
    if not isinstance(joint, RevoluteJoint):
        return weight * horizon / HOLD_DISTANCE
    axis = np.asarray(joint.revolute_axis(), dtype=float)
    X_MB = joint.frame_on_child().GetFixedPoseInBodyFrame().inverse()  # the body's frame in the joint's

    def off_axis(points_B: np.ndarray) -> np.ndarray:
        p_M = X_MB.multiply(points_B)
        return np.linalg.norm(p_M - np.outer(axis, axis @ p_M), axis=0)

    lever = float(off_axis(body.default_com().reshape(3, 1))[0])
    corners = np.array(np.meshgrid(*[(-h, h) for h in half_extents])).reshape(3, -1)
    farthest = float(off_axis(corners).max())
    # the weight's torque, weight·lever, turns the part by weight·lever·horizon / damping in `horizon` s, which moves
    # its farthest point `farthest` times as far
    return weight * lever * farthest * horizon / HOLD_DISTANCE
