"""What holds a door or drawer where it stands while no hand holds it: a detent, one rigid distance constraint from a
point on the part to a point on the body it hangs on (its container's shell, or the room for a drawer that moves
itself), set where the part stands each time the robot lets go.

Why not a joint lock: Drake 1.51 crashes computing contact with the world body's geometry once any joint is locked
(its joint-locking contact filter takes the world's invalid tree index; Drake issue 24773), so a building with doors
had to be built on a body welded to the world, which SceneGraph re-poses and tests against itself every step: a third
more wall time on every mission (docs/containers.md). A distance constraint is a SAP constraint like the grippers'
welds: its points and length live in the plant's Context (`SetDistanceConstraintParams`), it is switched on and off
there, and nothing is locked, so the building stays anchored on the world body.

One scalar constraint on a one-degree-of-freedom joint fixes it. The points are placed so that the length changes at
a good rate with the joint, whatever its range: for a hinge, the part's point at `lever` from the axis and the
shell's point a quarter turn behind it about the axis (the length is lever·√2, and its rate lever·cos 45°); for a
slide, the part's point at the slide's origin and the shell's `lever` behind it along the axis (the length is the
lever, its rate 1). A rigid constraint's stiffness is SAP's near-rigid one, set by the time step and the part's
mass, not by these lengths; `lever` (the part's size) only keeps the points on the part.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import DistanceConstraintParams, MultibodyPlant
from pydrake.multibody.tree import Joint, RevoluteJoint


@dataclass(frozen=True)
class Detent:
    """The distance constraint that holds one door or drawer (`joint`) where it is left."""

    joint: Joint
    constraint: object  # MultibodyConstraintId
    lever: float  # m: how far the constraint's points lie from the joint's axis or origin

    @staticmethod
    def add(plant: MultibodyPlant, joint: Joint, lever: float) -> "Detent":
        """Add to the (unfinalized) plant the detent of `joint` holding it at its default position."""
        position = float(joint.default_positions()[0])
        p_AP, p_BQ, distance = _points(joint, lever, position)
        constraint = plant.AddDistanceConstraint(joint.frame_on_parent().body(), p_AP,
                                                 joint.frame_on_child().body(), p_BQ, distance)
        return Detent(joint, constraint, lever)

    def hold(self, plant: MultibodyPlant, context) -> None:
        """Hold the part where it stands now."""
        p_AP, p_BQ, distance = _points(self.joint, self.lever, self.joint.GetOnePosition(context))
        params = DistanceConstraintParams(self.joint.frame_on_parent().body().index(), p_AP,
                                          self.joint.frame_on_child().body().index(), p_BQ, distance, math.inf, 0.0)
        plant.SetDistanceConstraintParams(context, self.constraint, params)
        plant.SetConstraintActiveStatus(context, self.constraint, True)

    def release(self, plant: MultibodyPlant, context) -> None:
        """Let the part move (a hand holds it)."""
        plant.SetConstraintActiveStatus(context, self.constraint, False)

    def holding(self, plant: MultibodyPlant, context) -> bool:
        return plant.GetConstraintActiveStatus(context, self.constraint)


def _points(joint: Joint, lever: float, position: float) -> tuple[np.ndarray, np.ndarray, float]:
    """The constraint's point on the parent body (P), on the child body (Q), and the length between them that holds
    `joint` at `position`; each point in its body's frame."""
    frame_on_parent, frame_on_child = joint.frame_on_parent(), joint.frame_on_child()
    X_AF: RigidTransform = frame_on_parent.GetFixedPoseInBodyFrame()
    X_BM: RigidTransform = frame_on_child.GetFixedPoseInBodyFrame()
    if isinstance(joint, RevoluteJoint):
        axis = np.asarray(joint.revolute_axis(), dtype=float)
        across = np.cross(axis, [1.0, 0.0, 0.0])
        if np.linalg.norm(across) < 0.5:
            across = np.cross(axis, [0.0, 1.0, 0.0])
        across *= lever / np.linalg.norm(across)  # in M and F alike: the joint turns about `axis`
        behind = RotationMatrix.MakeFromOneVector(axis, 2)  # a frame with `axis` as its z
        turn = behind @ RotationMatrix.MakeZRotation(position - math.pi / 2) @ behind.inverse()
        p_FP, p_MQ, distance = turn.multiply(across), across, lever * math.sqrt(2.0)
    else:
        axis = np.asarray(joint.translation_axis(), dtype=float)
        p_FP, p_MQ, distance = (position - lever) * axis, np.zeros(3), lever
    return X_AF.multiply(p_FP), X_BM.multiply(p_MQ), distance
