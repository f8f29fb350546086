"""Plain data of a semantic map: the Python-side view of the OWL individuals.

The OWL world (owlready2) is the store of record; these dataclasses are the fast, immutable
index the rest of the project reads. Every entity carries the name of its OWL individual.
Conventions (KnowRob's): x along an object's depth, y along its width, z along its height; a pose
is the object's centre; yaw is the rotation about z.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Literal

import numpy as np


@dataclass(frozen=True)
class Pose:
    """A planar-rotation pose in the building frame (metres, radians)."""

    x: float
    y: float
    z: float = 0.0
    yaw: float = 0.0

    @classmethod
    def from_matrix(cls, matrix: np.ndarray | Iterable[Iterable[float]]) -> "Pose":
        m = np.asarray(matrix, dtype=float).reshape(4, 4)
        return cls(float(m[0, 3]), float(m[1, 3]), float(m[2, 3]), float(math.atan2(m[1, 0], m[0, 0])))

    def matrix(self) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, -s, 0.0, self.x], [s, c, 0.0, self.y], [0.0, 0.0, 1.0, self.z], [0.0, 0.0, 0.0, 1.0]])

    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)

    def planar_distance(self, other: "Pose") -> float:
        return math.hypot(self.x - other.x, self.y - other.y)


@dataclass(frozen=True)
class Size:
    """Bounding-box extents: depth along x, width along y, height along z (KnowRob's naming)."""

    depth: float
    width: float
    height: float


def nearest_rotation(matrix: np.ndarray) -> np.ndarray:
    """The orthogonal 3x3 matrix nearest `matrix` (a map's hand-edited region matrix may not be one)."""
    u, _, vt = np.linalg.svd(np.asarray(matrix, dtype=float)[:3, :3])
    return u @ vt


def upright_box(matrix: np.ndarray, size: Size) -> tuple[Pose, Size]:
    """A box posed by a 4x4 transform, as the project holds boxes: upright, turned about z only.

    A rotation about z alone keeps the box as it is. Any other rotation (a handle turned a quarter about x,
    a drawer pitched on its side) makes the box axis nearest the vertical its height and the first of the
    other two its depth, and the box is the one that holds the turned box, in that axis's heading.
    """
    m = np.asarray(matrix, dtype=float).reshape(4, 4)
    if abs(m[2, 2] - 1.0) < 1e-9 and abs(m[2, 0]) < 1e-9 and abs(m[2, 1]) < 1e-9:
        return Pose.from_matrix(m), size
    rotation = nearest_rotation(m)
    vertical = int(np.argmax(np.abs(rotation[2, :])))
    first = next(axis for axis in range(3) if axis != vertical)
    yaw = math.atan2(rotation[1, first], rotation[0, first])
    c, s = math.cos(yaw), math.sin(yaw)
    heading = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    extents = np.abs(heading.T @ rotation) @ np.array([size.depth, size.width, size.height])
    return Pose(float(m[0, 3]), float(m[1, 3]), float(m[2, 3]), yaw), Size(*(float(e) for e in extents))


@dataclass(frozen=True)
class Level:
    name: str
    floor_number: int
    pose: Pose  # centre of the level's box; pose.z is the floor's elevation in the map's frame
    size: Size  # size.height is the storey height used by the elevator cost
    # Added to a position of the map on this level, its place in the building with the floors stacked: (0, 0, 0)
    # unless the map lays its floors side by side (knowledge.map_layout.side_by_side_offsets).
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Room:
    name: str
    types: tuple[str, ...]  # OWL class names asserted for the individual, e.g. ("LaboratoryRoom", "Kitchen")
    room_number: str | None
    level: str  # Level.name (computed from pose and boxes where the map does not assert it)
    pose: Pose
    size: Size


@dataclass(frozen=True)
class Elevator:
    """One elevator door on one level; doors of the same shaft share `shaft`."""

    name: str
    level: str
    shaft: str
    pose: Pose
    size: Size
    panel: Pose | None = None  # where the call panel is, for the robot's arm
    entrance: Pose | None = None  # the middle of the car's doorway on the shaft's side, yaw pointing out


JointKind = Literal["hinged", "prismatic"]


@dataclass(frozen=True)
class Joint:
    """How a door swings or a drawer slides (KnowRob's HingedJoint / PrismaticJoint, URDF's revolute / prismatic).

    `axis` is a unit vector in the map's frame, turned so that a positive joint value opens: a door's free edge
    swings out of its container's front (right-hand rule about the hinge line through `origin`, the middle of
    the hinge edge), a drawer slides out along it (`origin`: the drawer's centre, closed). `lower` / `upper`
    are the map's limits, from closed (rad for a hinge, m for a slide); None where the map gives none.
    """

    name: str  # the map's joint individual, or "<part>-joint" where the map has none of its own
    kind: JointKind
    axis: tuple[float, float, float]
    origin: tuple[float, float, float]
    lower: float | None = None
    upper: float | None = None


@dataclass(frozen=True)
class Fixture:
    """A small rigid part of a piece of furniture or of one of its doors and drawers: a handle, a control knob, a
    drawer's front panel. Never a searchable object."""

    name: str
    types: tuple[str, ...]
    pose: Pose
    size: Size


@dataclass(frozen=True)
class Part:
    """A door or a drawer of a container, as the map has it (closed): a box moving on its joint against the
    container's body, with the fixtures (handles, knobs) on it. A drawer carries what is in it when it slides
    out; a door uncovers the container's inside."""

    name: str
    types: tuple[str, ...]
    pose: Pose
    size: Size
    joint: Joint
    fixtures: tuple[Fixture, ...] = ()

    @property
    def kind(self) -> str:
        return "door" if self.joint.kind == "hinged" else "drawer"


@dataclass(frozen=True)
class Furniture:
    """A piece of furniture; a container also has its doors and drawers (`parts`). A drawer the map places in
    no container moves itself (`joint`: it slides out of whatever the map leaves it fitted in)."""

    name: str
    types: tuple[str, ...]
    room: str | None
    level: str
    pose: Pose
    size: Size
    parts: tuple[Part, ...] = ()
    fixtures: tuple[Fixture, ...] = ()
    joint: Joint | None = None


@dataclass(frozen=True)
class Place:
    """A place to stand (KnowRob's Place): the lookForAt pose for what lies at `in_front_of`."""

    name: str
    room: str | None
    level: str
    pose: Pose
    in_front_of: str | None = None  # Furniture.name


@dataclass(frozen=True)
class PerceptionEvent:
    """A timestamped observation of an object's pose (KnowRob's SemanticMapPerception)."""

    name: str
    object_name: str
    pose: Pose
    time: float  # seconds since the epoch


@dataclass(frozen=True)
class ObjectInstance:
    """A searchable, movable object (a cup, a sandwich); its pose comes from perception events."""

    name: str
    types: tuple[str, ...]
    size: Size
    logo: str | None = None
    owner: str | None = None


@dataclass(frozen=True)
class Person:
    name: str
    logo: str | None = None  # the perceptual attribute that replaces Owns(person, Cup)
    workplace: str | None = None  # Room.name


@dataclass
class MapContents:
    """Everything a building description or an imported map yields, before indexing."""

    name: str
    levels: list[Level] = field(default_factory=list)
    rooms: list[Room] = field(default_factory=list)
    elevators: list[Elevator] = field(default_factory=list)
    furniture: list[Furniture] = field(default_factory=list)
    places: list[Place] = field(default_factory=list)
    objects: list[ObjectInstance] = field(default_factory=list)
    events: list[PerceptionEvent] = field(default_factory=list)
    people: list[Person] = field(default_factory=list)
    doors: list[Furniture] = field(default_factory=list)
    # What an importer decided that the map does not say, by entity name (a level or room it made, a room type
    # it inferred, a place it generated): for the map summary; and its warnings, each once.
    inferred: dict[str, str] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
