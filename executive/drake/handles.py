"""Where the gripper holds a door or a drawer, and where that hold is at any opening: the geometry the world's
handle welds (world.py) and the opening and closing motions (opener.py) share, from the map alone.

A part is held by its handle (a fixture of type Handle), else by a knob on it (a ControlDevice), else by nothing:
such a part cannot be opened. Of several, a door's is the one farthest from its hinge line (the longest lever), a
drawer's the one nearest the middle of its front. The hold: the tool frame at the handle's middle, its x axis (the
approach) into the part's front, its y axis (along which the fingers close) across the handle's longest extent on
the front, so that the fingers close round the bar; for a knob (no longest extent) the fingers close horizontally.

A joint value q moves the part's frame, and the hold with it: about the hinge line through `Joint.origin` by q
rad, or along the slide by q m (knowledge.model.Joint: a positive value opens). `joint_value` is the inverse, for
a tool frame that holds the handle: what the robot's own kinematics say of the opening while it holds the part.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from knowledge.furniture_bodies import Board, MovingBody, PieceBodies
from knowledge.model import Pose

HANDLE_TYPES = ("Handle",)  # preferred over knobs
HOLD_DISTANCE = 0.02  # m: the tool frame this near the hold when the fingers close, or the handle is not between them


@dataclass(frozen=True)
class Hold:
    """How the gripper holds one door or drawer: the tool frame in the part's frame (X_PT), the part's frame in
    the world when closed (X_WP0), the part's joint (limits resolved) and the handle's board."""

    part: str
    kind: str  # "door" or "drawer"
    container: str  # the piece the part moves against (a drawer that moves itself: the drawer)
    X_PT: RigidTransform
    X_WP0: RigidTransform
    joint: object  # knowledge.model.Joint, with lower and upper resolved
    handle: Board

    def part_pose(self, q: float) -> RigidTransform:
        """The part's frame in the world at joint value q."""
        return moved(self.kind, self.joint, q) @ self.X_WP0

    def tool_pose(self, q: float) -> RigidTransform:
        """Where the tool frame is while it holds the handle at joint value q."""
        return self.part_pose(q) @ self.X_PT

    def joint_value(self, X_WT: RigidTransform) -> float:
        """The joint value at which a tool frame posed X_WT would hold the handle (its position's; for a door the
        angle its lever makes about the hinge line with the closed one's)."""
        p = X_WT.translation()
        closed = self.tool_pose(0.0).translation()
        axis = np.asarray(self.joint.axis, dtype=float)
        if self.kind == "drawer":
            return float(np.dot(p - closed, axis))
        origin = np.asarray(self.joint.origin, dtype=float)
        a, b = _across(closed - origin, axis), _across(p - origin, axis)
        return float(math.atan2(np.dot(np.cross(a, b), axis), np.dot(a, b)))

    def lever(self) -> float:
        """A door's handle distance from its hinge line (0 for a drawer)."""
        if self.kind == "drawer":
            return 0.0
        axis = np.asarray(self.joint.axis, dtype=float)
        return float(np.linalg.norm(_across(self.tool_pose(0.0).translation() - np.asarray(self.joint.origin), axis)))

    def path_length(self, q0: float, q1: float) -> float:
        """How far the handle travels from q0 to q1 (an arc for a door, a line for a drawer)."""
        return abs(q1 - q0) * (1.0 if self.kind == "drawer" else self.lever())


def moved(kind: str, joint, q: float) -> RigidTransform:
    """How joint value q moves a part from where it is closed (a transform of the world): a turn by q about the hinge
    line through the joint's origin, or a slide by q along its axis."""
    axis = np.asarray(joint.axis, dtype=float)
    if kind == "drawer":
        return RigidTransform(q * axis)
    origin = np.asarray(joint.origin, dtype=float)
    turn = _rotation_about(axis, q)
    return RigidTransform(turn, origin - turn.multiply(origin))


def part_frame(body: MovingBody, q: float) -> RigidTransform:
    """A moving body's frame in the world at joint value q."""
    return moved(body.kind, body.joint, q) @ _transform(body.pose)


def _across(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    return v - np.dot(v, axis) * axis


def _rotation_about(axis: np.ndarray, angle: float) -> RotationMatrix:
    return RotationMatrix(AngleAxis(angle, axis / np.linalg.norm(axis)))


def _transform(pose: Pose) -> RigidTransform:
    return RigidTransform(RollPitchYaw(0, 0, pose.yaw), [pose.x, pose.y, pose.z])


def _handle(body: MovingBody, fixtures_types: dict[str, tuple[str, ...]]) -> Board | None:
    """The fixture the part is held by (the module docstring), None if it has none."""
    fittings = [b for b in body.boards if b.fixture and b.name in fixtures_types]
    handles = [b for b in fittings if any(t in HANDLE_TYPES for t in fixtures_types[b.name])] or \
        [b for b in fittings if not any(t == "Door" for t in fixtures_types[b.name])]
    if not handles:
        return None
    if body.kind == "drawer":
        return min(handles, key=lambda b: math.hypot(b.centre[1], b.centre[2]) if _front_axis(body) == 0
                   else math.hypot(b.centre[0], b.centre[2]))
    X_WP = _transform(body.pose)
    origin, axis = np.asarray(body.joint.origin), np.asarray(body.joint.axis)
    return max(handles, key=lambda b: float(np.linalg.norm(_across(X_WP.multiply(np.asarray(b.centre)) - origin, axis))))


def _front_axis(body: MovingBody) -> int:
    """The part frame's axis nearest the outward normal of the front it closes."""
    return int(np.argmax(np.abs(_outward(body))))


def _outward(body: MovingBody) -> np.ndarray:
    """The outward normal of the part's front, in the part's frame: a drawer's slide axis; a door's thin axis,
    towards the side its handle stands out on (else out of its container: the hinge axis across the lever)."""
    R_PW = _transform(body.pose).rotation().inverse()
    if body.kind == "drawer":
        return R_PW.multiply(np.asarray(body.joint.axis, dtype=float))
    door = next(b for b in body.boards if not b.fixture)
    thin = int(np.argmin(door.size))
    lever = np.array([body.pose.x, body.pose.y, body.pose.z]) - np.asarray(body.joint.origin)
    normal = R_PW.multiply(np.cross(np.asarray(body.joint.axis), lever))
    out = np.zeros(3)
    out[thin] = math.copysign(1.0, normal[thin])
    return out


def hold_of(body: MovingBody, piece: PieceBodies) -> Hold | None:
    """The hold of one of `piece`'s moving bodies, None where it has nothing to be held by."""
    types = {f.name: f.types for f in piece.piece.fixtures}
    for part in piece.piece.parts:
        types.update({f.name: f.types for f in part.fixtures})
    handle = _handle(body, types)
    if handle is None:
        return None
    outward = _outward(body)
    approach = -outward / np.linalg.norm(outward)
    front = int(np.argmax(np.abs(outward)))
    extents = np.array(handle.size, dtype=float)
    extents[front] = 0.0
    R_WP = _transform(body.pose).rotation()
    if extents.max() > 1.5 * np.partition(extents, 1)[1]:  # a bar: the fingers close across it
        along = np.zeros(3)
        along[int(np.argmax(extents))] = 1.0
        close = np.cross(along, approach)
    else:  # a knob: the fingers close horizontally
        close = np.cross(R_WP.inverse().multiply(np.array([0.0, 0.0, 1.0])), approach)
    close /= np.linalg.norm(close)
    z = np.cross(approach, close)
    if R_WP.multiply(z)[2] < -1e-9 or (abs(R_WP.multiply(z)[2]) <= 1e-9 and R_WP.multiply(close)[2] < 0):
        close, z = -close, -z  # the hand upright, or its fingers' axis pointing up
    R_PT = RotationMatrix(np.column_stack([approach, close, z]))
    X_PT = RigidTransform(R_PT, np.asarray(handle.centre, dtype=float))
    container = piece.piece.name
    return Hold(body.name, body.kind, container, X_PT, _transform(body.pose), body.joint, handle)

