"""Readers of KnowRob's conventions: how a map says where a thing is, how large it is, what it is part of and how
its parts move. Every reader runs on every map (no per-file switch); what a map does not use yields nothing.

Poses (the latest per individual wins; a pose without a time counts as the oldest):
- a SemanticMapPerception event (`objectActedOn`, `eventOccursAt`, `startTime` named `timepoint_<seconds>`)
  whose region is a RotationMatrix3D (`m00`..`m23`, KnowRob's maps up to 2014), or a Transformation with
  `translation` "x y z" and `quaternion` (the URDF-to-semantic-map convention: URDF2SEM writes the quaternion
  w x y z, KnowRob's Transformation order); a region `relativeTo` another is composed onto that one;
- SOMA's localization: a thing `hasLocalization` a Localization that `hasSpaceRegion` a 6DPose with
  `translation` and `quaternion` x y z w (SOMA's order: the IAI kitchen's walls, turned a quarter about z by
  "0 0 0.707 0.707", close the room only this way).
Box sizes: KnowRob's `depthOfObject` / `widthOfObject` / `heightOfObject` (along the pose's x, y, z), else
SOMA's `hasShape` Shape `hasRegion` BoxShape with `hasDepth` / `hasWidth` / `hasHeight`. A URDF link with only
a mesh (`pathToCadModel`) has no box: nothing here makes one up.
Parts: KnowRob's `properPhysicalParts` and SOMA's `hasPhysicalComponent` (whole -> part). Which two things a
joint moves against each other: `hingedTo`, `prismaticallyConnectedTo` and URDF2SEM's `doorHingedTo` (maps
write them either way round, so they are read as pairs).
Joints, each read once whatever conventions describe it:
- KnowRob's HingedJoint / PrismaticJoint individuals: their ends `connectedTo-Rigidly` (or the thing they are a
  proper physical part of, as a hinge of a door), `minJointValue` / `maxJointValue`, a `direction` Vector
  (`vectorX/Y/Z`), and their own pose where the map gives one;
- URDF's, in SOMA-era maps: a thing `hasJoint` a joint with `hasParentLink` / `hasChildLink`, of a class below
  urdf's RevoluteJoint or PrismaticJoint, its JointLimits (`hasLowerLimit` / `hasUpperLimit`) given on the joint
  or, as the IAI kitchen does, as the `hasValue` of a restriction on the joint's class;
- URDF2SEM's tree: a link's `succeedingJoint` and the joint's `succeedingLink` are the joint's two ends.
A joint's kind comes from its classes through the ontology (RevoluteJoint and the like are filed under
HingedJoint); fixed joints are not read.
"""
from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from owlready2 import World

from knowledge import owlready_internals as owl
from knowledge.model import Size, nearest_rotation
from knowledge.ontology import KNOWROB_IRI
from knowledge.semantic_map import TypeHierarchy

SOMA = "http://www.ease-crc.org/ont/SOMA.owl#"
DUL = "http://www.ontologydesignpatterns.org/ont/dul/DUL.owl#"
URDF = "http://knowrob.org/kb/urdf.owl#"
SRDL2_COMP = "http://knowrob.org/kb/srdl2-comp.owl#"
_RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
_SUBCLASS_OF = "http://www.w3.org/2000/01/rdf-schema#subClassOf"
_ON_PROPERTY = "http://www.w3.org/2002/07/owl#onProperty"
_HAS_VALUE = "http://www.w3.org/2002/07/owl#hasValue"
TIMEPOINT_PREFIX = "timepoint_"
NOT_A_ROTATION = 1e-3  # a region matrix whose R^T R differs from I by more than this is not a rotation

JointKind = Literal["hinged", "prismatic"]


def time_of(name: str) -> float:
    """KnowRob names time points `timepoint_<seconds since the epoch>`."""
    try:
        return float(name[len(TIMEPOINT_PREFIX):]) if name.startswith(TIMEPOINT_PREFIX) else 0.0
    except ValueError:
        return 0.0


class Triples:
    """Raw reads of an owlready2 quadstore by IRI: blank nodes and literals of any datatype included (owlready2's
    own API refuses SOMA's `array_double`), all ontologies of the world at once."""

    def __init__(self, world: World):
        self.world = world
        self._names: dict[int, str] = {}

    def term(self, iri: str) -> int | None:
        return owl.known_storid(self.world, iri)

    def pairs(self, iri: str) -> list[tuple[int, int]]:
        """(subject, object) of every triple of an object property."""
        p = self.term(iri)
        return [] if p is None else owl.object_pairs(self.world, p)

    def values(self, iri: str) -> dict[int, object]:
        """subject -> the (first) literal of a data property."""
        p = self.term(iri)
        values: dict[int, object] = {}
        if p is not None:
            for s, o in owl.data_values(self.world, p):
                values.setdefault(s, o)
        return values

    def name(self, storid: int) -> str:
        """The local name of a named resource ('' for a blank node)."""
        if storid < 0:
            return ""
        if storid not in self._names:
            self._names[storid] = owl.iri_of(self.world, storid).rsplit("#", 1)[-1].rsplit("/", 1)[-1]
        return self._names[storid]

    def types(self) -> dict[int, list[int]]:
        """Resource -> its rdf:types (named classes)."""
        types: dict[int, list[int]] = defaultdict(list)
        for s, o in self.pairs(_RDF_TYPE):
            if o > 0:
                types[s].append(o)
        return types


@dataclass(frozen=True, eq=False)
class PoseEvent:
    """One observation of where an individual was: a 4x4 transform in the map's frame."""

    name: str
    time: float
    matrix: np.ndarray


@dataclass(frozen=True)
class JointReading:
    """What a map says about one joint; the geometry fills in the rest (knowledge.articulation)."""

    name: str | None  # the joint individual's, None for an anonymous (blank-node) joint
    kind: JointKind
    ends: tuple[str, ...]  # the individuals it connects, parent first where the convention says which
    lower: float | None = None
    upper: float | None = None
    # its line: the map's `direction` Vector, else the z axis of the joint's own pose (KnowRob's kitchens pose
    # their hinges and slides with z along the axis: the TUM kitchen's hinges all lie on the door edge their z
    # runs along, the CCRL kitchen's slides point into their drawers)
    direction: tuple[float, float, float] | None = None
    position: tuple[float, float, float] | None = None  # the joint's own pose, where the map gives one


@dataclass
class ConventionReading:
    """Everything the conventions say about a world's individuals, by storid."""

    poses: dict[int, list[PoseEvent]] = field(default_factory=dict)  # by storid, oldest first
    sizes: dict[int, Size] = field(default_factory=dict)  # by storid, in the individual's own frame
    parts: dict[str, set[str]] = field(default_factory=dict)  # whole -> its parts, by name
    connected: dict[frozenset[str], JointKind] = field(default_factory=dict)  # pairs moving against each other
    joints: list[JointReading] = field(default_factory=list)
    not_rotations: set[int] = field(default_factory=set)  # individuals whose region matrix is not a rotation

    def latest(self, storid: int) -> PoseEvent | None:
        events = self.poses.get(storid)
        return events[-1] if events else None


def read_conventions(world: World, hierarchy: TypeHierarchy) -> ConventionReading:
    """Every convention of the module docstring, read from `world`."""
    triples = Triples(world)
    types = triples.types()
    classes = {s: tuple(triples.name(c) for c in cs) for s, cs in types.items()}
    reading = ConventionReading()
    _read_poses(triples, classes, reading)
    _read_sizes(triples, reading)
    part_pairs = [pair for prop in (KNOWROB_IRI + "properPhysicalParts", SOMA + "hasPhysicalComponent")
                  for pair in triples.pairs(prop)]
    for whole, part in part_pairs:
        reading.parts.setdefault(triples.name(whole), set()).add(triples.name(part))
    for prop, kind in (("hingedTo", "hinged"), ("prismaticallyConnectedTo", "prismatic"), ("doorHingedTo", "hinged")):
        for a, b in triples.pairs(KNOWROB_IRI + prop):
            if a != b:
                reading.connected[frozenset((triples.name(a), triples.name(b)))] = kind  # type: ignore[assignment]
    reading.joints = _read_joints(triples, types, classes, hierarchy, reading, part_pairs)
    return reading


def quaternion_matrix(w: float, x: float, y: float, z: float) -> np.ndarray:
    """The rotation of a unit quaternion (normalised first)."""
    norm = math.sqrt(w * w + x * x + y * y + z * z) or 1.0
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _numbers(value: object, count: int) -> list[float] | None:
    try:
        numbers = [float(part) for part in str(value).split()]
    except ValueError:
        return None
    return numbers if len(numbers) == count and all(math.isfinite(n) for n in numbers) else None


def _read_poses(triples: Triples, classes: dict[int, tuple[str, ...]], reading: ConventionReading) -> None:
    cells = {(i, j): triples.values(f"{KNOWROB_IRI}m{i}{j}") for i in range(3) for j in range(4)}
    translation = triples.values(KNOWROB_IRI + "translation")
    quaternion = triples.values(KNOWROB_IRI + "quaternion")
    relative_to = dict(triples.pairs(KNOWROB_IRI + "relativeTo"))
    regions: dict[int, np.ndarray | None] = {}

    def region(storid: int, seen: frozenset[int] = frozenset()) -> np.ndarray | None:
        """The transform a pose region (a matrix, a Transformation, a 6DPose) stands for, composed onto what it
        is relative to."""
        if storid in regions:
            return regions[storid]
        matrix = None
        values = [cells[key].get(storid) for key in sorted(cells)]
        if all(v is not None for v in values):
            matrix = np.eye(4)
            matrix[:3, :] = np.array([float(v) for v in values]).reshape(3, 4)
        elif storid in translation and storid in quaternion:
            t, q = _numbers(translation[storid], 3), _numbers(quaternion[storid], 4)
            if t is not None and q is not None:
                w_first = "Transformation" in classes.get(storid, ())  # URDF2SEM: w x y z; SOMA: x y z w
                matrix = np.eye(4)
                matrix[:3, :3] = quaternion_matrix(*(q if w_first else (q[3], q[0], q[1], q[2])))
                matrix[:3, 3] = t
        parent = relative_to.get(storid)
        if matrix is not None and parent is not None and parent not in seen:
            base = region(parent, seen | {storid})
            if base is None and (base_event := reading.latest(parent)) is not None:
                base = base_event.matrix  # relative to a thing: to where that thing is
            if base is not None:
                matrix = base @ matrix
        regions[storid] = matrix
        return matrix

    acted_on = dict(triples.pairs(KNOWROB_IRI + "objectActedOn"))
    occurs_at = dict(triples.pairs(KNOWROB_IRI + "eventOccursAt"))
    start = dict(triples.pairs(KNOWROB_IRI + "startTime"))
    spaces = dict(triples.pairs(SOMA + "hasSpaceRegion"))
    found: dict[int, list[PoseEvent]] = defaultdict(list)
    for thing, localization in triples.pairs(SOMA + "hasLocalization"):  # SOMA's, without a time
        space = spaces.get(localization)
        matrix = region(space) if space is not None else None
        if matrix is not None:
            found[thing].append(PoseEvent(triples.name(space) or f"{triples.name(thing)}-localization", 0.0,
                                          matrix))
    for event, thing in acted_on.items():
        where = occurs_at.get(event)
        matrix = region(where) if where is not None else None
        if matrix is not None:
            time = time_of(triples.name(start[event])) if event in start else 0.0
            found[thing].append(PoseEvent(triples.name(event), time, matrix))
    for thing, events in found.items():
        events.sort(key=lambda e: e.time)
        reading.poses[thing] = events
        rotation = events[-1].matrix[:3, :3]
        if np.abs(rotation.T @ rotation - np.eye(3)).max() > NOT_A_ROTATION:
            reading.not_rotations.add(thing)


def _read_sizes(triples: Triples, reading: ConventionReading) -> None:
    knowrob = [triples.values(KNOWROB_IRI + p) for p in ("depthOfObject", "widthOfObject", "heightOfObject")]
    for storid in set().union(*knowrob):
        reading.sizes[storid] = Size(*(float(values.get(storid) or 0.0) for values in knowrob))
    soma = [triples.values(SOMA + p) for p in ("hasDepth", "hasWidth", "hasHeight")]
    regions = dict(triples.pairs(DUL + "hasRegion"))
    for thing, shape in triples.pairs(SOMA + "hasShape"):
        box = regions.get(shape)
        if thing not in reading.sizes and box is not None and any(box in values for values in soma):
            reading.sizes[thing] = Size(*(float(values.get(box) or 0.0) for values in soma))


def _read_joints(triples: Triples, types: dict[int, list[int]], classes: dict[int, tuple[str, ...]],
                 hierarchy: TypeHierarchy, reading: ConventionReading,
                 part_pairs: list[tuple[int, int]]) -> list[JointReading]:
    def kind_of(storid: int) -> JointKind | None:
        names = classes.get(storid, ())
        if hierarchy.any_is_a(names, "HingedJoint"):
            return "hinged"
        return "prismatic" if hierarchy.any_is_a(names, "PrismaticJoint") else None

    ends: dict[int, list[int]] = defaultdict(list)

    def add_end(joint: int, end: int) -> None:
        if end not in ends[joint]:
            ends[joint].append(end)

    for joint, end in triples.pairs(KNOWROB_IRI + "connectedTo-Rigidly"):
        add_end(joint, end)
    for whole, part in part_pairs:
        if kind_of(part) is not None:
            add_end(part, whole)
    for door, joint in triples.pairs(KNOWROB_IRI + "doorHingedWith"):
        add_end(joint, door)
    for _body, joint in triples.pairs(URDF + "hasJoint"):
        ends.setdefault(joint, [])
    for prop in (URDF + "hasParentLink", URDF + "hasChildLink"):
        for joint, link in triples.pairs(prop):
            add_end(joint, link)
    for link, joint in triples.pairs(SRDL2_COMP + "succeedingJoint"):
        if kind_of(joint) is not None:
            add_end(joint, link)
    for joint, link in triples.pairs(SRDL2_COMP + "succeedingLink"):
        add_end(joint, link)

    lower, upper = (triples.values(KNOWROB_IRI + p) for p in ("minJointValue", "maxJointValue"))
    urdf_lower, urdf_upper = (triples.values(URDF + p) for p in ("hasLowerLimit", "hasUpperLimit"))
    limits_of = dict(triples.pairs(URDF + "hasJointLimits"))
    restricted = _restricted_values(triples, URDF + "hasJointLimits")  # class -> JointLimits
    directions = dict(triples.pairs(KNOWROB_IRI + "direction"))
    vector = [triples.values(KNOWROB_IRI + f"vector{axis}") for axis in "XYZ"]
    joints = []
    for joint in sorted(set(ends) | {j for j in classes if kind_of(j) is not None}):
        kind = kind_of(joint)
        if kind is None:
            continue  # a fixed joint, or one of no known kind
        limits = limits_of.get(joint)
        if limits is None:
            limits = next((restricted[c] for c in types.get(joint, ()) if c in restricted), None)
        low = _float(lower.get(joint), urdf_lower.get(limits) if limits is not None else None)
        high = _float(upper.get(joint), urdf_upper.get(limits) if limits is not None else None)
        direction = position = None
        if joint in directions and all(directions[joint] in v for v in vector):
            direction = tuple(float(v[directions[joint]]) for v in vector)
        event = reading.latest(joint)
        if event is not None:
            position = tuple(float(c) for c in event.matrix[:3, 3])
            direction = direction or tuple(float(c) for c in nearest_rotation(event.matrix)[:, 2])
        names = tuple(triples.name(end) for end in ends.get(joint, ()) if end > 0)
        joints.append(JointReading(triples.name(joint) or None, kind, names, low, high, direction,
                                   position))  # type: ignore[arg-type]
    return joints


def _restricted_values(triples: Triples, prop_iri: str) -> dict[int, int]:
    """Class -> the individual a `hasValue` restriction on `prop_iri` among its superclasses names."""
    prop = triples.term(prop_iri)
    on = {r for r, p in triples.pairs(_ON_PROPERTY) if p == prop}
    values = {r: v for r, v in triples.pairs(_HAS_VALUE) if r in on}
    return {cls: values[r] for cls, r in triples.pairs(_SUBCLASS_OF) if r in values}


def _float(*values: object) -> float | None:
    """The first of `values` that is a finite number."""
    for value in values:
        try:
            number = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            continue
        if math.isfinite(number):
            return number
    return None
