"""Containers' insides as locations of their own (KnowRob's in-ContGeneric), the same for every map.

What a piece is built of is knowledge.furniture_bodies'; an inside is a space in it that objects stand in:
- Behind each door, the carcass's inside across the door's outline on the front (from the door's inner face to the
  back board, between the side boards), from the bottom board's top to the top board's underside: its floor and the
  shelf boards above it (Furniture.shelves: a board's top face that high above the piece's bottom; a KnowRob map
  places none, so a KnowRob cupboard's bottom board is its one surface) that lie within the door's height are its
  shelves, each up to the next board's underside or the inside's top. A door in front of nothing hollow (a front
  panel) has none.
- Each drawer's tray: above its bottom, between its walls, up to their top (a drawer a map gives as its front
  alone gets a tray behind it from knowledge.furniture_bodies); it moves with the drawer.
Each is an `Inside` named "<part>-inside". Its place to open it from is the best stance knowledge.opening finds clear
of the part's sweep with the handle's whole path within the arm's reach, named "<part>-open", facing the part's
front; an inside no stance reaches (a wall cupboard 1.9 m up, a door that only swings into a wall), whose part has
nothing to hold (no handle or knob: the TUM closet0's door0; knowledge.opening.holdable) or whose part is
blocked (knowledge.opening: it meets a fixed body before the hand gets into the gap, as the TUM cupboard9's door21
meets drawer7's handle) has no place, and no search visits it, though objects may be known to be in it.

An object is in an inside where its centre lies in the inside's box (`inside_holding`); it rests on the highest of
its shelves under its bottom (`shelf_under`); a drawer carries it as it opens (`carried`).
"""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Iterable, Iterator, Mapping, Sequence

import numpy as np

from knowledge.furniture_bodies import PANEL_THICKNESS, MovingBody, PieceBodies, piece_bodies
from knowledge.model import Furniture, Inside, MapContents, Place, Pose, Shelf, Size
from knowledge.opening import (InspectionTime, Motion, Stance, holdable, inspection, motion, moved, moving_body,
                               open_from)
from knowledge.relations import SUPPORT_ABOVE, SUPPORT_BELOW, point_in_box
from knowledge.robot_profile import PR2, RobotProfile
from knowledge.semantic_map import TypeHierarchy

INSIDE_SUFFIX = "-inside"
OPEN_SUFFIX = "-open"
_CARCASS = ("bottom", "top", "x-low", "x-high", "y-low", "y-high")  # knowledge.furniture_bodies' carcass boards


def _to_map(frame: Pose, local: Sequence[float]) -> tuple[float, float, float]:
    c, s = math.cos(frame.yaw), math.sin(frame.yaw)
    x, y, z = local
    return (frame.x + c * x - s * y, frame.y + s * x + c * y, frame.z + z)


def _frame_vector(frame: Pose, vector: Sequence[float] | np.ndarray) -> np.ndarray:
    c, s = math.cos(frame.yaw), math.sin(frame.yaw)
    return np.array([c * vector[0] + s * vector[1], -s * vector[0] + c * vector[1], vector[2]])


def _extent_in(frame: Pose, body: MovingBody) -> tuple[np.ndarray, np.ndarray]:
    """Low and high corners, in `frame`, of the box holding a closed part's boards but its fixtures."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    points = np.array([_to_map(body.pose, np.asarray(b.centre) + corner * np.asarray(b.size) / 2)
                       for b in body.boards if not b.fixture for corner in signs])
    local = np.array([[*_frame_vector(frame, (x - frame.x, y - frame.y, 0.0))[:2], z - frame.z] for x, y, z in points])
    return local.min(axis=0), local.max(axis=0)


def _door_box(piece: Furniture, body: MovingBody, bodies: PieceBodies) -> tuple[np.ndarray, np.ndarray] | None:
    """The inside behind a door in the piece's frame (the module docstring), None where it is not hollow."""
    half = np.array([piece.size.depth, piece.size.width, piece.size.height]) / 2
    low, high = -half.copy(), half.copy()
    door_low, door_high = _extent_in(piece.pose, body)
    joint = body.joint
    lever = np.array([body.pose.x, body.pose.y, body.pose.z]) - np.asarray(joint.origin)
    outward = _frame_vector(piece.pose, np.cross(np.asarray(joint.axis), lever))
    axis = int(np.argmax(np.abs(outward)))
    sign = math.copysign(1.0, float(outward[axis]))
    for board in (b for b in bodies.boards if b.name in _CARCASS):  # bounded by the carcass's boards
        centre, size = np.asarray(board.centre), np.asarray(board.size)
        thin = int(np.argmin(size))
        if centre[thin] < 0:
            low[thin] = max(low[thin], centre[thin] + size[thin] / 2)
        else:
            high[thin] = min(high[thin], centre[thin] - size[thin] / 2)
    (high if sign > 0 else low)[axis] = door_low[axis] if sign > 0 else door_high[axis]  # the door's inner face
    for a in (a for a in (0, 1) if a != axis):  # across the front: the door's outline
        low[a], high[a] = max(low[a], door_low[a]), min(high[a], door_high[a])
    if np.any(high - low <= PANEL_THICKNESS):
        return None
    return low, high


def _tray_box(body: MovingBody) -> tuple[np.ndarray, np.ndarray] | None:
    """A drawer's tray in its own frame: inside its walls, above its bottom (None for a body without one)."""
    bottom = next((b for b in body.boards if b.name == "bottom"), None)
    if bottom is None:
        return None
    centre, size = np.asarray(bottom.centre), np.asarray(bottom.size)
    low, high = centre - size / 2, centre + size / 2
    low[2] = high[2]
    high[2] = max(b.centre[2] + b.size[2] / 2 for b in body.boards if not b.fixture)
    return low, high


def _levels(piece: Furniture, low: np.ndarray, high: np.ndarray, door: tuple[float, float] | None) -> list[tuple[float, float]]:
    """(surface, ceiling) heights in the piece's frame: the floor and the shelves within the door's height."""
    tops = sorted(-piece.size.height / 2 + h for h in piece.shelves)
    surfaces = [float(low[2])] + [t for t in tops if low[2] + PANEL_THICKNESS < t < high[2]]
    ceilings = [t - PANEL_THICKNESS for t in surfaces[1:]] + [float(high[2])]
    levels = list(zip(surfaces, ceilings))
    if door is not None:  # the shelves a door uncovers: those whose space lies (mostly) within its height
        levels = [(z, c) for z, c in levels if min(c, door[1]) - max(z, door[0]) > (c - z) / 2]
    return levels


def _inside(piece: Furniture, part: str, kind: str, frame: Pose, box: tuple[np.ndarray, np.ndarray],
            levels: Sequence[tuple[float, float]]) -> Inside:
    """An inside in the map's frame from its box and levels in `frame` (the piece's, or the drawer's)."""
    low, high = box
    middle = (low + high) / 2
    shelves = []
    for index, (floor, ceiling) in enumerate(levels):
        x, y, z = _to_map(frame, (middle[0], middle[1], floor))
        shelves.append(Shelf(index, Pose(x, y, z, frame.yaw), Size(float(high[0] - low[0]), float(high[1] - low[1]),
                                                                   float(ceiling - floor))))
    bottom, top = levels[0][0], levels[-1][1]
    x, y, z = _to_map(frame, (middle[0], middle[1], (bottom + top) / 2))
    return Inside(f"{part}{INSIDE_SUFFIX}", piece.name, part, kind, piece.room, piece.level, Pose(x, y, z, frame.yaw),
                  Size(float(high[0] - low[0]), float(high[1] - low[1]), float(top - bottom)), tuple(shelves))


def piece_insides(piece: Furniture, others: Sequence[Furniture] = ()) -> list[Inside]:
    """The insides of one piece (none for a piece without doors or drawers), without their places."""
    if not piece.parts and piece.joint is None:
        return []
    bodies = piece_bodies(piece, others)
    result = []
    for body in bodies.moving:
        if body.kind == "drawer":
            box = _tray_box(body)
            if box is not None:
                result.append(_inside(piece, body.name, "drawer", body.pose, box, [(float(box[0][2]), float(box[1][2]))]))
            continue
        box = _door_box(piece, body, bodies)
        if box is None:
            continue
        door_low, door_high = _extent_in(piece.pose, body)
        levels = _levels(piece, *box, (float(door_low[2]), float(door_high[2])))
        if levels:
            result.append(_inside(piece, body.name, "door", piece.pose, box, levels))
    return result


def container_insides(contents: MapContents, hierarchy: TypeHierarchy, robot: RobotProfile = PR2) -> list[Inside]:
    """Every inside of the map's furniture, each with its place to open it from (the module docstring)."""
    result = []
    for piece in contents.furniture:
        for inside in piece_insides(piece, _level_furniture(contents, piece.level)):
            stance = access(piece, inside, contents, hierarchy, robot)[1]
            places = () if stance is None else (Place(f"{inside.part}{OPEN_SUFFIX}", inside.room, inside.level,
                                                      stance.pose, piece.name),)
            result.append(replace(inside, places=places))
    return result


def _level_furniture(contents: MapContents, level: str) -> list[Furniture]:
    return [f for f in contents.furniture if f.level == level]


def access(piece: Furniture, inside: Inside, contents: MapContents, hierarchy: TypeHierarchy,
           robot: RobotProfile = PR2) -> tuple[Motion, Stance | None]:
    """The motion that opens an inside and the stance it is opened from: the first of knowledge.opening.open_from's
    that reaches (None if none does, the part has nothing to hold or is blocked, or the piece is in no room)."""
    others = _level_furniture(contents, piece.level)
    move = motion(piece, inside.part, hierarchy, others=others)
    room = next((r for r in contents.rooms if r.name == inside.room), None)
    floor_z = next(l.pose.z for l in contents.levels if l.name == inside.level)
    if room is None or not holdable(piece, inside.part) or move.blocked(robot):
        return move, None
    stances = open_from(move, room, others, floor_z, robot)
    return move, next((s for s in stances if s.reaches), None)


def inspection_time(piece: Furniture, inside: Inside, contents: MapContents, hierarchy: TypeHierarchy,
                    robot: RobotProfile = PR2) -> InspectionTime:
    """Seconds to open and close the inside's part from its stance (knowledge.opening.inspection)."""
    move, stance = access(piece, inside, contents, hierarchy, robot)
    return inspection(piece, move, stance, hierarchy, robot)


def searched_insides_times(contents: MapContents, hierarchy: TypeHierarchy,
                           robot: RobotProfile = PR2) -> dict[str, InspectionTime]:
    """Per inside that has a place to open it from (a search site, knowledge.building_model.search_sites), the
    seconds to open and close it (`inspection_time`)."""
    pieces = {piece.name: piece for piece in contents.furniture}
    return {inside.name: inspection_time(pieces[inside.container], inside, contents, hierarchy, robot)
            for inside in contents.insides if inside.places}


class InsideTimes(Mapping[str, InspectionTime]):
    """`searched_insides_times`, worked out on first use: each rests on a search for a stance per door or drawer
    (knowledge.opening.open_from), which a ranking that never weighs an inside need not wait for."""

    def __init__(self, contents: MapContents, hierarchy: TypeHierarchy, robot: RobotProfile = PR2):
        self._source = (contents, hierarchy, robot)
        self._times: dict[str, InspectionTime] | None = None

    def _all(self) -> dict[str, InspectionTime]:
        if self._times is None:
            self._times = searched_insides_times(*self._source)
        return self._times

    def __getitem__(self, name: str) -> InspectionTime:
        return self._all()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())


def inside_holding(pose: Pose, insides: Iterable[Inside]) -> Inside | None:
    """in-ContGeneric: the inside whose box holds the point (the smallest, if boxes nest)."""
    holders = [i for i in insides if point_in_box(pose.x, pose.y, i.pose, i.size)
               and i.pose.z - i.size.height / 2 - SUPPORT_BELOW <= pose.z <= i.pose.z + i.size.height / 2]
    return min(holders, key=lambda i: i.size.depth * i.size.width * i.size.height, default=None)


def carried(pose: Pose, part: str, value: float, contents: MapContents) -> Pose:
    """Where something that stood at `pose` with every part closed stands with `part` at joint value `value`: moved
    with it where it lies in the inside of a drawer (a drawer's tray carries what stands in it), as it was anywhere
    else (behind a door, outside the part)."""
    inside = inside_holding(pose, contents.insides)
    if inside is None or inside.part != part or inside.kind != "drawer":
        return pose
    piece = next(f for f in contents.furniture if f.name == inside.container)
    body = moving_body(piece, part, _level_furniture(contents, piece.level))
    x, y, z = moved(np.array([[pose.x, pose.y, pose.z]]), body, value)[0]
    return Pose(float(x), float(y), float(z), pose.yaw)


def shelf_under(pose: Pose, size: Size, inside: Inside) -> Shelf | None:
    """The shelf an object of `size` at `pose` rests on: the highest under its bottom, within the support tolerance
    (knowledge.relations)."""
    bottom = pose.z - size.height / 2
    under = [s for s in inside.shelves if s.pose.z - SUPPORT_BELOW <= bottom <= s.pose.z + SUPPORT_ABOVE]
    return max(under, key=lambda s: s.pose.z, default=None)
