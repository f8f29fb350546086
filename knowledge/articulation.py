"""Containers, their doors and drawers, and how these move: KnowRob's articulation conventions
(knowledge.knowrob_conventions) read into the model (Furniture.parts, Part, Joint, Fixture), the same for every map.

What is what:
- Fixtures: handles and control knobs (below Handle, ControlDevice). Each goes with what it is a part of
  (properPhysicalParts, hasPhysicalComponent); one the map attaches to nothing goes with the door, drawer or piece
  whose box, grown by the fixture's own largest extent, holds its centre (the nearest such), else it is left out.
- Moving parts: an end of a joint is a door or a drawer of the container at its other end. A fixture at an end
  stands for what it is fixed to (the IAI kitchen joins each drawer to its own handle: the drawer moves, against
  the piece it is a component of). Of two ends, the one that is a part of the other moves, else the Door or
  Drawer, else the smaller box. A joint with one end moves it against its whole, or, for a drawer in nothing the
  map gives a box, against the room: a piece that moves itself (Furniture.joint).
  Without a joint individual: two things hingedTo / prismaticallyConnectedTo each other (as with two ends), and a
  Door or Drawer that is a part of a piece (a Door swings, a Drawer slides). A Door that is a part of a Drawer,
  with no joint between them, is the drawer's front panel (a fixture): the drawer moves itself, as KnowRob's
  semantic_map_utils has every Drawer slide, and so does a Drawer that is part of nothing and whose front the map
  shows (a front panel or a handle: without one there is no telling which way it would slide; it stays a box).
  A door whose container has no box (room 73B2's fridge is a mesh) is left out, with its fixtures.
- Everything else with a box is furniture; a fixed component (the IAI kitchen's dishwasher in its sink block)
  stays a piece of its own.
How a part moves (model.Joint):
- Its front is the face of its container (for a piece moving itself, of its own box) that its handle, else its
  front panel, else its centre lies farthest beyond, in the box's own proportions; a positive joint value moves
  out through that face.
- A slide runs along the map's direction (knowrob_conventions: a `direction` Vector or the joint pose's z axis),
  turned out through the front, else along the front's normal; its origin is the drawer's centre.
- A hinge runs along one edge of the door's face: of the two edges parallel to the map's direction, the one away
  from the handle, else the one nearer the joint's pose; without a direction, the edge opposite the edge the
  handle is nearest (a handle near a door's top: hinged at the bottom, like an oven's), else the edge nearest
  the joint's pose; else the face's left edge seen from the front, with a warning. Its origin is that edge's
  middle.
- Limits are the map's (minJointValue / maxJointValue, URDF JointLimits); where it gives none they stay None.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable, Mapping

import numpy as np

from knowledge.import_notes import ImportNotes
from knowledge.knowrob_conventions import ConventionReading, JointReading
from knowledge.model import Fixture, Joint, JointKind, Part, Size
from knowledge.relations import boxes_overlap, point_in_box
from knowledge.semantic_map import TypeHierarchy

FIXTURE_CLASSES = ("Handle", "ControlDevice")
SIDE_EVIDENCE = 0.1  # a handle or a joint pose this far (of the half extent) off a face's middle tells a side
TOUCHING = 0.05  # m: a door or drawer this near its container's box is on it


@dataclass
class Articulation:
    """What moves in a map: container -> its doors and drawers, piece -> the fixtures on its body, piece -> its
    own joint; `taken`: the parts and fixtures, which are neither furniture nor doorways."""

    parts: dict[str, list[Part]] = field(default_factory=dict)
    fixtures: dict[str, list[Fixture]] = field(default_factory=dict)
    joints: dict[str, Joint] = field(default_factory=dict)
    taken: set[str] = field(default_factory=set)


@dataclass(frozen=True)
class _Moving:
    container: str | None
    kind: JointKind
    reading: JointReading | None


class _Map:
    """The map's things with a box, their kinds through the ontology and the map's part-of relation."""

    def __init__(self, boxes: Mapping[str, Fixture], reading: ConventionReading, hierarchy: TypeHierarchy):
        self.boxes, self.hierarchy = boxes, hierarchy
        self.whole_of: dict[str, str] = {}
        for whole in sorted(reading.parts):
            for part in reading.parts[whole]:
                self.whole_of.setdefault(part, whole)

    def is_a(self, name: str, cls: str) -> bool:
        return name in self.boxes and self.hierarchy.any_is_a(self.boxes[name].types, cls)

    def is_fixture(self, name: str) -> bool:
        return any(self.is_a(name, cls) for cls in FIXTURE_CLASSES)

    def movable(self, name: str) -> bool:
        return self.is_a(name, "Door") or self.is_a(name, "Drawer")

    def mover(self, a: str, b: str) -> tuple[str, str]:
        """(the end that moves, the other) of two ends."""
        whole_of = self.whole_of
        if whole_of.get(a) == b or whole_of.get(b) == a:
            return (a, b) if whole_of.get(a) == b else (b, a)
        if self.movable(a) != self.movable(b):
            return (a, b) if self.movable(a) else (b, a)
        volume = [self.boxes[e].size.depth * self.boxes[e].size.width * self.boxes[e].size.height for e in (a, b)]
        return (a, b) if volume[0] <= volume[1] else (b, a)


def articulate(boxes: Mapping[str, Fixture], placed: set[str], reading: ConventionReading,
               hierarchy: TypeHierarchy, notes: ImportNotes) -> Articulation:
    """The module docstring's rules, over every named thing with a box (`boxes`, by name); `placed`: the names of
    everything the map gives a pose, box or none (a joint's end that is none of these is not in the map)."""
    things = _Map(boxes, reading, hierarchy)
    moving, fronts = _moving(things, placed, reading, notes)
    dropped = _unplaceable(moving, boxes, notes)
    holders = _holders(boxes, things.whole_of, things.is_fixture, fronts, notes)
    fixed: dict[str, list[Fixture]] = {}
    for fixture, holder in sorted(holders.items()):
        if holder not in dropped:
            fixed.setdefault(holder, []).append(boxes[fixture])
    result = Articulation(taken=set(holders) | dropped | {n for n, m in moving.items() if m.container is not None})
    own = {name: tuple(fixed.pop(name, ())) for name in moving}
    normals = _fronts(moving, own, fronts, boxes, hierarchy, notes)
    for name, move in sorted(moving.items()):
        joint = _joint(name, move, boxes[name], normals[name],
                       next((f for f in own[name] if hierarchy.any_is_a(f.types, "Handle")), None), notes)
        if move.container is None:
            result.joints[name] = joint
            result.fixtures[name] = list(own[name])
        else:
            box = boxes[name]
            result.parts.setdefault(move.container, []).append(Part(name, box.types, box.pose, box.size, joint,
                                                                    own[name]))
    result.fixtures.update(fixed)
    return result


def _moving(things: _Map, placed: set[str], reading: ConventionReading,
            notes: ImportNotes) -> tuple[dict[str, _Moving], set[str]]:
    """What moves against what (the module docstring), and the drawers' front panels."""
    boxes, whole_of = things.boxes, things.whole_of
    moving: dict[str, _Moving] = {}
    for joint in reading.joints:
        ends = list(dict.fromkeys(whole_of.get(e, e) if things.is_fixture(e) else e for e in joint.ends if e in placed))
        boxed = [e for e in ends if e in boxes]
        if not boxed:
            notes.warn("joints between things with no box, left out", joint.name or "an anonymous joint")
            continue
        if len(boxed) >= 2:
            part, container = things.mover(boxed[0], boxed[1])
        elif len(ends) >= 2:
            part, container = boxed[0], next(e for e in ends if e != boxed[0])  # a container with no box
        else:
            part = boxed[0]
            partner = next((other for pair in reading.connected if part in pair for other in pair if other != part),
                           None)
            container = whole_of.get(part, partner)
        earlier = moving.get(part)
        moving[part] = _Moving(container, joint.kind, joint) if earlier is None else \
            _Moving(earlier.container, earlier.kind, _merged(earlier.reading, joint))
    for pair, kind in reading.connected.items():
        a, b = sorted(pair)
        if a in boxes and b in boxes and a not in moving and b not in moving:
            part, container = things.mover(a, b)
            moving[part] = _Moving(container, kind, None)
    fronts: set[str] = set()
    for whole in sorted(reading.parts):
        for part in sorted(reading.parts[whole]):
            if part in moving or things.is_fixture(part) or not things.movable(part):
                continue
            if things.is_a(part, "Door") and things.is_a(whole, "Drawer"):
                fronts.add(part)
            elif whole in boxes:
                moving[part] = _Moving(whole, "prismatic" if things.is_a(part, "Drawer") else "hinged", None)
    containers = {m.container for m in moving.values()}
    shown = {whole_of.get(name) for name in fronts} | {whole_of.get(name) for name in boxes if things.is_fixture(name)}
    for name in sorted(boxes):
        if things.is_a(name, "Drawer") and name not in moving and name not in containers and name in shown and \
                whole_of.get(name) not in boxes:
            moving[name] = _Moving(None, "prismatic", None)
    return moving, fronts


def _unplaceable(moving: dict[str, _Moving], boxes: Mapping[str, Fixture], notes: ImportNotes) -> set[str]:
    """Take out of `moving` the doors and drawers that cannot be built: on a container with no box, a door on
    nothing, or one the map places away from its container. Returns their names."""
    dropped = {name for name, move in moving.items() if move.container is not None and move.container not in boxes
               or move.container is None and move.kind == "hinged"}
    for name in sorted(dropped):
        notes.warn("doors and drawers whose container has no box (a mesh only), left out with their fixtures", name)
    apart = {name for name, move in moving.items() if name not in dropped and move.container is not None
             and not _touching(boxes[name], boxes[move.container])}
    for name in sorted(apart):
        notes.warn("doors and drawers the map places away from their container (its pose for them is another "
                   "part's?), left out with their fixtures", f"{name} of {moving[name].container}")
    for name in dropped | apart:
        del moving[name]
    return dropped | apart


def _merged(first: JointReading | None, second: JointReading) -> JointReading:
    """One joint from two conventions' readings of it: what the first leaves open, the second says."""
    if first is None:
        return second
    return replace(first, name=first.name or second.name,
                   lower=first.lower if first.lower is not None else second.lower,
                   upper=first.upper if first.upper is not None else second.upper,
                   direction=first.direction or second.direction, position=first.position or second.position)


def _holders(boxes: Mapping[str, Fixture], whole_of: Mapping[str, str], is_fixture: Callable[[str], bool],
             fronts: set[str], notes: ImportNotes) -> dict[str, str]:
    """Fixture (or front panel) -> the door, drawer or piece it is on: up the map's parts, else by its box."""
    bodies = [b for b in boxes.values() if not is_fixture(b.name) and b.name not in fronts]
    holders: dict[str, str] = {}
    for name in sorted(boxes):
        if not (is_fixture(name) or name in fronts):
            continue
        holder, seen = whole_of.get(name), {name}
        while holder is not None and (is_fixture(holder) or holder in fronts) and holder not in seen:
            seen.add(holder)
            holder = whole_of.get(holder)
        if holder is None or holder not in boxes:
            fixture = boxes[name]
            reach = max(fixture.size.depth, fixture.size.width, fixture.size.height)
            near = [b for b in bodies if point_in_box(fixture.pose.x, fixture.pose.y, b.pose, b.size, reach)
                    and abs(fixture.pose.z - b.pose.z) <= b.size.height / 2 + reach]
            body = min(near, key=lambda b: math.dist((b.pose.x, b.pose.y, b.pose.z),
                                                     (fixture.pose.x, fixture.pose.y, fixture.pose.z)), default=None)
            holder = body.name if body is not None else None
        if holder is None:
            notes.warn("handles and knobs on nothing with a box, left out", name)
        else:
            holders[name] = holder
    return holders


def _fronts(moving: Mapping[str, _Moving], own: Mapping[str, tuple[Fixture, ...]], fronts: set[str],
            boxes: Mapping[str, Fixture], hierarchy: TypeHierarchy, notes: ImportNotes) -> dict[str, np.ndarray]:
    """Each moving part's front (the outward normal a positive joint value moves it through): the face of its own
    box its handle (else its front panel) lies beyond; for a part without either, the way the other parts of its
    container open where theirs agree (stacked drawers open alike), else the face of the container its centre
    lies farthest towards, in the container's proportions; else its box's +x face, with a warning."""
    normals: dict[str, np.ndarray | None] = {}
    for name in moving:
        probe = next((f for f in own[name] if hierarchy.any_is_a(f.types, "Handle") or f.name in fronts), None)
        normals[name] = _front(boxes[name], probe)
    siblings: dict[str | None, list[np.ndarray]] = {}
    for name, normal in normals.items():
        if normal is not None:
            siblings.setdefault(moving[name].container, []).append(normal)
    for name, normal in normals.items():
        if normal is not None:
            continue
        container = moving[name].container
        known = siblings.get(container, []) if container is not None else []
        if known and all(np.allclose(n, known[0], atol=1e-6) for n in known):
            normals[name] = known[0]
        elif container is not None and (normal := _front(boxes[container], boxes[name])) is not None:
            normals[name] = normal
        else:
            notes.warn("doors and drawers whose front the map does not show (no handle, no front panel): taken "
                       "as their box's +x face", name)
            yaw = boxes[name].pose.yaw
            normals[name] = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    return normals  # type: ignore[return-value]


def _touching(part: Fixture, container: Fixture) -> bool:
    """Does the part's box meet its container's (within TOUCHING)?"""
    grown = Size(container.size.depth + 2 * TOUCHING, container.size.width + 2 * TOUCHING, container.size.height)
    return boxes_overlap(part.pose, part.size, container.pose, grown) and \
        abs(part.pose.z - container.pose.z) <= (part.size.height + container.size.height) / 2 + TOUCHING


def _joint(name: str, move: _Moving, part: Fixture, normal: np.ndarray, handle: Fixture | None,
           notes: ImportNotes) -> Joint:
    reading = move.reading
    joint_name = reading.name if reading is not None and reading.name else f"{name}-joint"
    lower, upper = (reading.lower, reading.upper) if reading is not None else (None, None)
    centre = np.array([part.pose.x, part.pose.y, part.pose.z])
    direction = np.array(reading.direction) if reading is not None and reading.direction is not None else None
    if move.kind == "prismatic":
        axis = normal if direction is None or not np.linalg.norm(direction) else direction / np.linalg.norm(direction)
        axis = axis if axis @ normal >= 0 else -axis
        return Joint(joint_name, "prismatic", _tuple(axis), _tuple(centre), lower, upper)
    across = np.array([-normal[1], normal[0], 0.0])  # along the face, to the front's viewer's right
    up = np.array([0.0, 0.0, 1.0])
    corners = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]) * np.array([part.size.depth / 2, part.size.width / 2])
    c, s = math.cos(part.pose.yaw), math.sin(part.pose.yaw)
    half = {"across": float(np.abs(corners @ np.array([[c, -s], [s, c]]).T @ across[:2]).max()),
            "up": part.size.height / 2}
    basis = {"across": across, "up": up}

    def coordinates(point: np.ndarray | None) -> dict[str, float] | None:
        if point is None:
            return None
        return {k: float((point - centre) @ basis[k]) / max(half[k], 1e-9) for k in basis}

    handle = coordinates(np.array([handle.pose.x, handle.pose.y, handle.pose.z]) if handle is not None else None)
    position = coordinates(np.array(reading.position) if reading is not None and reading.position else None)
    if direction is not None and np.linalg.norm(direction):
        side_axis = "across" if abs(direction @ up) >= abs(direction @ across) else "up"
        if handle is not None and abs(handle[side_axis]) > SIDE_EVIDENCE:
            sign = -math.copysign(1.0, handle[side_axis])
        elif position is not None and abs(position[side_axis]) > SIDE_EVIDENCE:
            sign = math.copysign(1.0, position[side_axis])
        else:
            sign = None
    elif handle is not None or position is not None:
        evidence = handle if handle is not None else position
        side_axis = max(evidence, key=lambda k: abs(evidence[k]))
        sign = math.copysign(1.0, evidence[side_axis]) * (-1.0 if handle is not None else 1.0)
    else:
        side_axis, sign = "across", None
    if sign is None:
        notes.warn("doors whose hinge side the map does not show (no handle, no hinge pose): hinged on the left "
                   "edge seen from the front", name)
        side_axis, sign = side_axis, -1.0
    edge = centre + sign * half[side_axis] * basis[side_axis]
    line = up if side_axis == "across" else across
    axis = line if np.cross(line, centre - edge) @ normal > 0 else -line
    return Joint(joint_name, "hinged", _tuple(axis), _tuple(edge), lower, upper)


def _front(box: Fixture, probe: Fixture | None) -> np.ndarray | None:
    """The outward normal of the face of `box` that `probe`'s centre lies farthest beyond, in the box's own
    proportions; None where the probe is at the box's centre (or there is none)."""
    if probe is None:
        return None
    c, s = math.cos(box.pose.yaw), math.sin(box.pose.yaw)
    dx, dy = probe.pose.x - box.pose.x, probe.pose.y - box.pose.y
    u = (c * dx + s * dy) / max(box.size.depth / 2, 1e-9)
    v = (-s * dx + c * dy) / max(box.size.width / 2, 1e-9)
    if max(abs(u), abs(v)) < SIDE_EVIDENCE:
        return None
    local = np.array([math.copysign(1.0, u), 0.0]) if abs(u) >= abs(v) else np.array([0.0, math.copysign(1.0, v)])
    return np.array([c * local[0] - s * local[1], s * local[0] + c * local[1], 0.0])


def _tuple(vector: np.ndarray) -> tuple[float, float, float]:
    return (float(vector[0]), float(vector[1]), float(vector[2]))
