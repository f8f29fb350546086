"""What each piece of furniture is built of, from its map entry: the one derivation of the bodies the Drake world
builds (executive/drake/world.py), for every map, and of what a robot opening a container will move.

Rules (a board is a box, PANEL_THICKNESS thick, the 18 mm board cabinets are made of, or a quarter of the box's
least extent where that is less; no two boards of a piece overlap, so that none shows through another):
- A piece with no doors or drawers is its box, solid, as the map gives it.
- A container (Furniture.parts) is built inside its box. On each face its parts open through lies its front: a layer
  one board thick at the box's face, or at the parts' outer face where the map sets them back in the box (the IAI
  island's drawers sit 0.2 m inside it, under its top). The parts close the front; front boards fill what they and
  the pieces the map places inside the container (a fixed component: the IAI sink block's dishwasher) leave open,
  but for gaps narrower than a board (the slits between a cabinet's fronts stay open). Behind the front is the
  carcass: a bottom and a top board over it, the back and the sides between them. The top is flat at the box's top
  (objects rest on it as on the box): over the carcass and the fronts where they reach the box's face, over the
  whole box where the front is set back. Nothing is built inside (no shelves: the maps give none).
- A door is its box; one the map makes thinner than a board (the TUM kitchen's doors are planes, 0 m thick) is a
  board thick, its outer face where the map puts it.
- A drawer is a tray in its box: front, back, two sides and a bottom, open at the top; a drawer no deeper along its
  axis than two boards is its front alone (the CCRL kitchen's drawers are their fronts). A drawer the map places in
  no container (Furniture.joint) is such a tray itself, sliding against the room.
- Fixtures (handles, knobs, a drawer's front panel) are boxes on what they are fixed to, at least FIXTURE_MIN on
  every side, grown away from it (a TUM handle is 0 mm deep in the map; a TUM drawer's front panel is a plane on its
  front).
- Joints are the map's axis and origin (knowledge.model.Joint); where the map gives no limit, a hinge opens from 0 to
  a right angle (the door then stands square to the front, clear of the opening) and a slide from 0 to the drawer's
  depth along its axis (its container's where the drawer is its front alone).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from knowledge.building_geometry import Rect, subtract_rects
from knowledge.model import Fixture, Furniture, Joint, Part, Pose, Size

PANEL_THICKNESS = 0.018  # m: a cabinet board
FIXTURE_MIN = 0.005  # m: the least extent of a handle or knob
DENSITY = 600.0  # kg/m³ of a board (chipboard), for the moving bodies' inertia
HINGE_OPEN = math.pi / 2  # rad: how far a door opens where the map gives no limit
_FLUSH = 0.005  # m: parts this near the box's face close it at the face


@dataclass(frozen=True)
class Board:
    """A box of a body, in the body's frame: its centre, its extents along the frame's x, y, z."""

    name: str
    centre: tuple[float, float, float]
    size: tuple[float, float, float]
    fixture: bool = False  # a handle, knob or front panel (drawn as fittings)


@dataclass(frozen=True)
class MovingBody:
    """A door or drawer: its boards in its own frame (`pose`, in the map's frame, closed) and its joint, with the
    limits resolved (never None)."""

    name: str
    kind: str  # "door" or "drawer"
    pose: Pose
    boards: tuple[Board, ...]
    joint: Joint

    @property
    def mass(self) -> float:
        return DENSITY * sum(float(np.prod(b.size)) for b in self.boards)


@dataclass(frozen=True)
class PieceBodies:
    """A piece as built: its boards fixed to the room, in the piece's frame (its pose), and what moves: doors and
    drawers on the piece, or, for a drawer that moves itself, the piece itself on the room (`boards` empty)."""

    piece: Furniture
    boards: tuple[Board, ...]
    moving: tuple[MovingBody, ...] = ()

    @property
    def solid(self) -> bool:
        """The piece is its box (no door, no drawer): built as before containers were."""
        return not self.moving and len(self.boards) == 1 and self.boards[0].name == "box"


def piece_bodies(piece: Furniture, others: Sequence[Furniture] = ()) -> PieceBodies:
    """The module docstring's rules for `piece`; `others`: the furniture around it (the pieces placed inside a
    container close their part of its front)."""
    if piece.joint is not None:
        return PieceBodies(piece, (), (_drawer(piece.name, piece.pose, piece.size, piece.joint, piece.fixtures,
                                               None),))
    box = _Frame(piece.pose)
    fittings = tuple(_fixture(f, box) for f in piece.fixtures)
    if not piece.parts:
        return PieceBodies(piece, (Board("box", (0.0, 0.0, 0.0), _extents(piece.size)), *fittings))
    moving = tuple(_door(part) if part.kind == "door" else
                   _drawer(part.name, part.pose, part.size, part.joint, part.fixtures, piece) for part in piece.parts)
    inside = [o for o in others if o is not piece and box.holds(o.pose, piece.size)]
    return PieceBodies(piece, (*_shell(piece, moving, inside), *fittings), moving)


class _Frame:
    """A box's frame: map points and boxes into it."""

    def __init__(self, pose: Pose):
        self.pose = pose
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        self.rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        self.origin = np.array([pose.x, pose.y, pose.z])

    def point(self, p: Sequence[float]) -> np.ndarray:
        return self.rotation.T @ (np.asarray(p, dtype=float) - self.origin)

    def vector(self, v: Sequence[float]) -> np.ndarray:
        return self.rotation.T @ np.asarray(v, dtype=float)

    def box(self, pose: Pose, size: Size) -> tuple[np.ndarray, np.ndarray]:
        """Centre and axis-aligned extents in this frame of a box posed in the map."""
        centre = self.point((pose.x, pose.y, pose.z))
        turn = pose.yaw - self.pose.yaw
        c, s = abs(math.cos(turn)), abs(math.sin(turn))
        extents = np.array([c * size.depth + s * size.width, s * size.depth + c * size.width, size.height])
        return centre, extents

    def holds(self, pose: Pose, size: Size) -> bool:
        """Whether a point posed in the map (a piece's centre) lies inside this frame's box of `size`."""
        p = self.point((pose.x, pose.y, pose.z))
        return bool(np.all(np.abs(p) <= _extents(size) / 2 + 1e-9))


def _extents(size: Size) -> np.ndarray:
    return np.array([size.depth, size.width, size.height], dtype=float)


def _tuple(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def _opening(part: Part) -> np.ndarray:
    """The outward normal of the front a part closes, in the map's frame: a drawer slides out along its axis; a
    door's free edge swings out, so the normal is the hinge axis crossed with the way from the hinge to the door's
    middle (knowledge.articulation turns the axis so)."""
    joint = part.joint
    if joint.kind == "prismatic":
        return np.asarray(joint.axis, dtype=float)
    lever = np.array([part.pose.x, part.pose.y, part.pose.z]) - np.asarray(joint.origin)
    normal = np.cross(np.asarray(joint.axis), lever)
    return normal / max(float(np.linalg.norm(normal)), 1e-12)


def _face(normal: np.ndarray) -> tuple[int, float]:
    """(axis, sign) of the box face whose outward normal is nearest `normal` (in the box's frame)."""
    axis = int(np.argmax(np.abs(normal)))
    return axis, math.copysign(1.0, float(normal[axis]))


def _thickness(extents: np.ndarray) -> float:
    return min(PANEL_THICKNESS, float(extents.min()) / 4)


def _shell(piece: Furniture, moving: Sequence[MovingBody], inside: Sequence[Furniture]) -> list[Board]:
    """A container's boards (the module docstring): its fronts' fill, the carcass behind them."""
    frame = _Frame(piece.pose)
    half = _extents(piece.size) / 2
    t = _thickness(2 * half)
    covers: dict[tuple[int, float], list[tuple[np.ndarray, np.ndarray]]] = {}
    for part, body in zip(piece.parts, moving):
        axis, sign = _face(frame.vector(_opening(part)))
        covers.setdefault((axis, sign), []).append(_box_of_boards(body, frame))
    planes = {face: min(half[face[0]], max(face[1] * c[face[0]] + e[face[0]] / 2 for c, e in boxes))
              for face, boxes in covers.items()}
    set_back = {face for face, plane in planes.items() if plane < half[face[0]] - _FLUSH}
    carcass_low, carcass_high = -half.copy(), half.copy()  # behind the front layers
    for (axis, sign), plane in planes.items():
        (carcass_high if sign > 0 else carcass_low)[axis] = sign * (plane - t)
    top_is_front = (2, 1.0) in planes
    boards = []
    if not top_is_front:  # over the carcass, and over the fronts where they are set back
        low = np.where([(a, -1.0) in set_back for a in range(3)], -half, carcass_low)
        high = np.where([(a, 1.0) in set_back for a in range(3)], half, carcass_high)
        low[2], high[2] = half[2] - t, half[2]
        boards.append(_board("top", low, high))
    under_top = carcass_high[2] - (0.0 if top_is_front else t)
    if (2, -1.0) not in planes:
        boards.append(_board("bottom", np.array([*carcass_low[:2], -half[2]]),
                             np.array([*carcass_high[:2], -half[2] + t])))
    bottom = carcass_low[2] + (0.0 if (2, -1.0) in planes else t)
    for axis in (0, 1):  # the back and sides between bottom and top; the y boards between the x boards
        for sign, name in ((-1.0, "low"), (1.0, "high")):
            if (axis, sign) in planes:
                continue
            low, high = carcass_low.copy(), carcass_high.copy()
            face = high[axis] if sign > 0 else low[axis]
            low[axis], high[axis] = sorted((face, face - sign * t))
            low[2], high[2] = bottom, under_top
            if axis == 1:
                low[0] += t * ((0, -1.0) not in planes)
                high[0] -= t * ((0, 1.0) not in planes)
            boards.append(_board(f"{'xy'[axis]}-{name}", low, high))
    for (axis, sign), plane in planes.items():
        low, high = -half.copy(), half.copy()
        low[axis], high[axis] = sorted((sign * plane, sign * (plane - t)))
        if (axis, sign) in set_back and axis != 2 and not top_is_front:
            high[2] = half[2] - t  # under the top that reaches over it
        face = sign * plane
        closing = [*covers[(axis, sign)], *(box for o in inside if _crosses(box := frame.box(o.pose, o.size), axis, face))]
        boards += _front_boards(f"{'xyz'[axis]}-{'high' if sign > 0 else 'low'}", low, high, axis, closing)
    return boards


def _board(name: str, low: np.ndarray, high: np.ndarray) -> Board:
    return Board(name, _tuple((low + high) / 2), _tuple(high - low))


def _crosses(box: tuple[np.ndarray, np.ndarray], axis: int, face: float) -> bool:
    centre, extents = box
    return centre[axis] - extents[axis] / 2 <= face <= centre[axis] + extents[axis] / 2


def _front_boards(label: str, low: np.ndarray, high: np.ndarray, axis: int,
                  covers: Sequence[tuple[np.ndarray, np.ndarray]]) -> list[Board]:
    """The boards of one front layer (from `low` to `high`): less what covers it (the boxes' outlines on the face's
    two other axes), and but for gaps narrower than a board."""
    u, v = (a for a in range(3) if a != axis)
    area = Rect(low[u], low[v], high[u], high[v])
    holes = [Rect(c[u] - e[u] / 2, c[v] - e[v] / 2, c[u] + e[u] / 2, c[v] + e[v] / 2) for c, e in covers]
    boards = []
    for rect in (r for r in subtract_rects(area, holes) if min(r.size) >= PANEL_THICKNESS):
        a, b = low.copy(), high.copy()
        a[u], a[v], b[u], b[v] = rect.x_min, rect.y_min, rect.x_max, rect.y_max
        boards.append(_board(f"{label}-front{len(boards)}", a, b))
    return boards


def _box_of_boards(body: MovingBody, frame: _Frame) -> tuple[np.ndarray, np.ndarray]:
    """Centre and extents, in `frame`, of the box that holds a moving body's boards but its fixtures (closed)."""
    own = _Frame(body.pose)
    corners = []
    for board in body.boards:
        if board.fixture:
            continue
        for corner in np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]):
            local = np.asarray(board.centre) + corner * np.asarray(board.size) / 2
            corners.append(frame.point(own.rotation @ local + own.origin))
    points = np.array(corners)
    return (points.min(axis=0) + points.max(axis=0)) / 2, points.max(axis=0) - points.min(axis=0)


def _fixture(fixture: Fixture, body: _Frame) -> Board:
    """A fixture in its body's frame, grown to FIXTURE_MIN where thinner, away from the body's middle."""
    centre, extents = body.box(fixture.pose, fixture.size)
    thin = extents < FIXTURE_MIN
    centre = centre + np.where(thin, np.copysign((FIXTURE_MIN - extents) / 2, centre), 0.0)
    return Board(fixture.name, _tuple(centre), _tuple(np.maximum(extents, FIXTURE_MIN)), fixture=True)


def _thickened(pose: Pose, size: Size, outward: np.ndarray) -> tuple[Pose, np.ndarray, int]:
    """A part's box made at least a board thick along the axis nearest `outward` (map frame), its outer face kept:
    (its pose, its extents in its own frame, that axis)."""
    frame = _Frame(pose)
    axis, sign = _face(frame.vector(outward))
    extents = _extents(size)
    if extents[axis] >= PANEL_THICKNESS:
        return pose, extents, axis
    shift = np.zeros(3)
    shift[axis] = -sign * (PANEL_THICKNESS - extents[axis]) / 2
    extents[axis] = PANEL_THICKNESS
    x, y, z = frame.rotation @ shift + frame.origin
    return replace(pose, x=float(x), y=float(y), z=float(z)), extents, axis


def _door(part: Part) -> MovingBody:
    pose, extents, _ = _thickened(part.pose, part.size, _opening(part))
    frame = _Frame(pose)
    boards = (Board("door", (0.0, 0.0, 0.0), _tuple(extents)), *(_fixture(f, frame) for f in part.fixtures))
    return MovingBody(part.name, "door", pose, boards, _limited(part.joint, None))


def _drawer(name: str, pose: Pose, size: Size, joint: Joint, fixtures: Sequence[Fixture],
            container: Furniture | None) -> MovingBody:
    """A drawer part (in `container`) or a drawer that moves itself (`container` None): a tray, or its front alone."""
    outward = np.asarray(joint.axis, dtype=float)
    pose, extents, axis = _thickened(pose, size, outward)
    frame = _Frame(pose)
    sign = _face(frame.vector(outward))[1]
    t = _thickness(extents)
    fittings = tuple(_fixture(f, frame) for f in fixtures)
    depth = extents[axis]
    if depth <= 2 * PANEL_THICKNESS or axis == 2:
        travel = depth if container is None else _extents(container.size)[_face(_Frame(container.pose).vector(outward))[0]]
        return MovingBody(name, "drawer", pose, (Board("front", (0.0, 0.0, 0.0), _tuple(extents)), *fittings),
                          _limited(joint, travel))
    side = 1 - axis  # the other horizontal axis
    half = extents / 2
    boards = []
    for label, along, offset in (("front", axis, sign), ("back", axis, -sign), ("side-a", side, 1.0),
                                 ("side-b", side, -1.0), ("bottom", 2, -1.0)):
        low, high = -half.copy(), half.copy()  # front and back whole, the sides between them, the bottom between all
        if along != axis:
            low[axis], high[axis] = -half[axis] + t, half[axis] - t
        if along == 2:
            low[side], high[side] = -half[side] + t, half[side] - t
        face = offset * half[along]
        low[along], high[along] = sorted((face, face - offset * t))
        boards.append(_board(label, low, high))
    return MovingBody(name, "drawer", pose, (*boards, *fittings), _limited(joint, depth))


def _limited(joint: Joint, travel: float | None) -> Joint:
    """The joint with the module docstring's limits where the map gives none."""
    default = HINGE_OPEN if joint.kind == "hinged" else float(travel or 0.0)
    return replace(joint, lower=0.0 if joint.lower is None else joint.lower,
                   upper=default if joint.upper is None else joint.upper)
