"""The map's containers as the robot knows them: what each door and drawer is built of (knowledge.furniture_bodies,
the rules the world is built by), where the gripper holds it (handles.py), how far it stands open, and what follows
from that: the floor an open part takes from the base, and an inside (knowledge.insides) as the head camera sees it
through the opening (view_planning.Window).

How far a part stands open is the robot's own record, never the simulator's: closed as the map has them, then what
the robot's kinematics measured when it last let go of the part (opener.py). A DrakeRobot owns one of these and hands
it to its base and opener.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from executive.contract.robot import Surface
from executive.drake.handles import Hold, hold_of, moved, part_frame
from executive.drake.view_planning import Window
from knowledge.furniture_bodies import MovingBody, PieceBodies, piece_bodies
from knowledge.model import Furniture, Inside, Pose, Size
from knowledge.opening import convex_hull as hull  # the sweep's hull rule, for a board's footprint
from knowledge.opening import motion
from knowledge.semantic_map import SemanticMap

OPEN = 1e-3  # a part this far from closed (rad or m) counts as open


@dataclass(frozen=True)
class InsideView:
    """An inside as the head camera sees it with its part at one opening: the surfaces objects stand on in it (its
    shelves, where they stand then) and the window they are seen through."""

    surfaces: tuple[Surface, ...]
    window: Window


def _corners(centre: np.ndarray, size: np.ndarray) -> np.ndarray:
    return centre + np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * size / 2


def _planar(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _piece_frame(piece: Furniture) -> RigidTransform:
    """The piece's frame in the world (its boards are given in it)."""
    return RigidTransform(RotationMatrix.MakeZRotation(piece.pose.yaw), [piece.pose.x, piece.pose.y, piece.pose.z])


def _box(X: RigidTransform, board, piece: Furniture) -> tuple[Pose, Size]:
    """A board posed by X as a box in the world (Containers.boxes)."""
    R = X.rotation().matrix()
    if abs(R[2, 2] - 1.0) < 1e-9:
        x, y, z = X.multiply(np.asarray(board.centre, dtype=float))
        return Pose(float(x), float(y), float(z), math.atan2(R[1, 0], R[0, 0])), Size(*board.size)
    corners = X.multiply(_corners(np.asarray(board.centre), np.asarray(board.size)).T).T
    local = (corners - [piece.pose.x, piece.pose.y, 0.0]) @ _planar(piece.pose.yaw)
    low, high = local.min(axis=0), local.max(axis=0)
    x, y, z = _planar(piece.pose.yaw) @ ((low + high) / 2) + [piece.pose.x, piece.pose.y, 0.0]
    return Pose(float(x), float(y), float(z), piece.pose.yaw), Size(*(high - low))


def clip(polygon: np.ndarray, normal: np.ndarray, offset: float) -> np.ndarray:
    """The part of a convex planar polygon (K x 3) where normal . p <= offset."""
    out = []
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0)):
        da, db = offset - float(a @ normal), offset - float(b @ normal)
        if da >= 0:
            out.append(a)
        if (da >= 0) != (db >= 0):
            out.append(a + (b - a) * da / (da - db))
    return np.array(out).reshape(-1, 3)


class Containers:
    def __init__(self, semantic_map: SemanticMap):
        self.semantic_map = semantic_map
        self.openings: dict[str, float] = {}  # part -> joint value, where the robot left it not closed
        self._pieces: dict[str, PieceBodies] = {}
        self._parts: dict[str, tuple[str, MovingBody]] | None = None

    # --- what is built ---------------------------------------------------------------------
    def bodies(self, piece: str) -> PieceBodies:
        if piece not in self._pieces:
            item = self.semantic_map.entity(piece)
            self._pieces[piece] = piece_bodies(item, self.level_furniture(item.level))
        return self._pieces[piece]

    def level_furniture(self, level: str) -> list[Furniture]:
        return [f for f in self.semantic_map.furniture if f.level == level]

    def _index(self) -> dict[str, tuple[str, MovingBody]]:
        if self._parts is None:
            self._parts = {body.name: (item.name, body) for item in self.semantic_map.furniture
                           if item.parts or item.joint is not None for body in self.bodies(item.name).moving}
        return self._parts

    def piece_of(self, part: str) -> Furniture:
        return self.semantic_map.entity(self._index()[part][0])

    def moving(self, part: str) -> MovingBody:
        return self._index()[part][1]

    def knows(self, part: str) -> bool:
        return part in self._index()

    def hold(self, part: str) -> Hold | None:
        piece, body = self._index()[part]
        return hold_of(body, self.bodies(piece))

    def inside(self, part: str) -> Inside | None:
        return next((i for i in self.semantic_map.insides if i.part == part), None)

    # --- how far open ------------------------------------------------------------------------
    def opening(self, part: str) -> float:
        return self.openings.get(part, 0.0)

    def set_opening(self, part: str, value: float) -> None:
        if abs(value) <= OPEN:
            self.openings.pop(part, None)
        else:
            self.openings[part] = float(value)

    def open_parts(self, level: str | None = None) -> list[str]:
        return [p for p in self.openings if level is None or self.piece_of(p).level == level]

    # --- geometry ----------------------------------------------------------------------------
    def _boards_at(self, part: str, value: float, fixtures: bool = True) -> list[np.ndarray]:
        """Each of the part's boards at joint value `value` as its 8 corners in the world."""
        body = self.moving(part)
        X = part_frame(body, value)
        return [X.multiply(_corners(np.asarray(b.centre), np.asarray(b.size)).T).T
                for b in body.boards if fixtures or not b.fixture]

    def floor_polygons(self, level: str, floor_z: float, base_top: float) -> list[np.ndarray]:
        """Footprints (N x 2, the hull of each board's corners) of the open parts on `level`, where they stand, that
        come lower than the base's top: what the base must drive round."""
        polygons = []
        for part in self.open_parts(level):
            for corners in self._boards_at(part, self.opening(part)):
                if corners[:, 2].min() - floor_z < base_top:
                    polygons.append(hull(corners[:, :2]))
        return polygons

    def boxes(self, piece: Furniture) -> list[tuple[Pose, Size]]:
        """The piece as what it is built of, its doors and drawers where they stand, as boxes in the world: what an
        arm reaching into it keeps clear of (the shelf above, the sides), where the closed box would bar the way. A
        board a part's joint tilts out of the horizontal is the box round it, turned as the piece."""
        bodies = self.bodies(piece.name)
        fixed = [_box(_piece_frame(piece), b, piece) for b in bodies.boards]
        return fixed + [box for body in bodies.moving for box in self.part_boxes(body.name)]

    def part_boxes(self, part: str) -> list[tuple[Pose, Size]]:
        """A door's or drawer's boards where it stands, as Containers.boxes gives them."""
        body, piece = self.moving(part), self.piece_of(part)
        X = part_frame(body, self.opening(part))
        return [_box(X, b, piece) for b in body.boards]

    def outward(self, part: str) -> np.ndarray:
        """The outward normal (in the plane) of the front the part closes (knowledge.opening's)."""
        piece = self.piece_of(part)
        return motion(piece, part, self.semantic_map.hierarchy, others=self.level_furniture(piece.level)).outward

    def view(self, part: str, value: float | None = None) -> InsideView:
        """The inside the part closes, the part at `value` (where it stands, by default): its shelves as surfaces and
        the window they are seen through (the view_planning module docstring). Behind a door the window is the
        inside's front face, past the piece's doors where they stand (this one at `value`); a drawer's tray is seen
        through its open top where it is out from under its container (or, for a drawer that moves itself, under
        nothing)."""
        inside = self.inside(part)
        if inside is None:
            raise KeyError(f"{part} closes nothing hollow")
        value = self.opening(part) if value is None else value
        body = self.moving(part)
        shift = moved(body.kind, body.joint, value) if body.kind == "drawer" else RigidTransform()
        surfaces = []
        for shelf in inside.shelves:
            centre = shift.multiply(np.array([shelf.pose.x, shelf.pose.y, shelf.pose.z]))
            surfaces.append(Surface(f"{inside.name}/{shelf.index}", tuple(float(v) for v in centre),
                                    (shelf.size.depth, shelf.size.width), shelf.pose.yaw))
        R = _planar(inside.pose.yaw)
        centre = np.array([inside.pose.x, inside.pose.y, inside.pose.z])
        half = np.array([inside.size.depth, inside.size.width, inside.size.height]) / 2
        if body.kind == "door":
            outward = self.outward(part)
            local = R.T @ np.array([outward[0], outward[1], 0.0])
            axis = int(np.argmax(np.abs(local[:2])))
            other = 1 - axis
            face = []
            for su, sz in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                corner = np.zeros(3)
                corner[axis], corner[other], corner[2] = math.copysign(half[axis], local[axis]), su * half[other], \
                    sz * half[2]
                face.append(centre + R @ corner)
            piece = self.piece_of(part)
            occluders = tuple(self._panel(b.name, value if b.name == part else self.opening(b.name))
                              for b in self.bodies(piece.name).moving if b.kind == "door")
            return InsideView(tuple(surfaces), Window(np.array(face), occluders))
        top = np.array([centre + R @ np.array([su * half[0], sv * half[1], half[2]])
                        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
        aperture = shift.multiply(top.T).T
        cover = self._cover(part)
        if cover is not None:
            axis = np.asarray(body.joint.axis, dtype=float)
            aperture = clip(aperture, -axis, -cover)
        return InsideView(tuple(surfaces), Window(aperture))

    def _panel(self, part: str, value: float) -> np.ndarray:
        """A door's panel at `value` as a polygon: its board's mid-plane across its two long extents."""
        body = self.moving(part)
        board = next(b for b in body.boards if not b.fixture)
        thin = int(np.argmin(board.size))
        u, v = (a for a in range(3) if a != thin)
        half = np.asarray(board.size) / 2
        corners = []
        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            corner = np.asarray(board.centre, dtype=float).copy()
            corner[u] += su * half[u]
            corner[v] += sv * half[v]
            corners.append(corner)
        return part_frame(body, value).multiply(np.array(corners).T).T

    def _cover(self, part: str) -> float | None:
        """How far out along a drawer's axis its container's box reaches (None for a drawer that moves itself: the
        map says nothing of what is over it)."""
        piece, body = self._index()[part]
        item = self.semantic_map.entity(piece)
        if item.joint is not None:
            return None
        axis = np.asarray(body.joint.axis, dtype=float)
        corners = _corners(np.zeros(3), np.array([item.size.depth, item.size.width, item.size.height]))
        corners = corners @ _planar(item.pose.yaw).T + np.array([item.pose.x, item.pose.y, item.pose.z])
        return float((corners @ axis).max())

