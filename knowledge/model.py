"""Plain data of a semantic map: the Python-side view of the OWL individuals.

The OWL world (owlready2) is the store of record; these dataclasses are the fast, immutable
index the rest of the project reads. Every entity carries the name of its OWL individual.
Conventions (KnowRob's): x along an object's depth, y along its width, z along its height; a pose
is the object's centre; yaw is the rotation about z.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable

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


@dataclass(frozen=True)
class Level:
    name: str
    floor_number: int
    pose: Pose  # centre of the level's box; pose.z is the floor's elevation in the map's frame
    size: Size  # size.height is the storey height used by the elevator cost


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


@dataclass(frozen=True)
class Furniture:
    name: str
    types: tuple[str, ...]
    room: str | None
    level: str
    pose: Pose
    size: Size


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
