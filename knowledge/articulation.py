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

Bare closed containers (`bare_container_doors`, run on import once rooms, levels and places are known:
knowledge.knowrob_import.complete_map). A map may give a refrigerator or a cupboard as a bare box (eng2's
refrigerators and cupboards: a pose and a size, no door, handle or joint), which would leave nothing inside it to
find. Which way a door it lacks would open is a design decision the map cannot make; the rule is:
- Which pieces: those of a kind a door closes (knowledge.ontology.DOOR_CLOSED_KINDS, one place: Refrigerator and
  Cupboard, side-hinged; Dishwasher and Oven, hinged at the bottom; not Cabinet-PieceOfFurniture, whose kinds include
  file cabinets, which drawers close) that the import built no door or drawer for (none in the map, or the map's
  left out as unplaceable: the IAI kitchen places its fridge's and oven's doors away from them), and in a room.
  Each gets one door over the whole of one face, one board thick inside the box, through the construction the
  YAML schema's doors use (knowledge.fronts.front_door): a Part with its Joint and a bar handle Fixture, exactly the
  model a map's own door has, so bodies, insides, opening, planning and inspection costs treat it as one. A piece
  whose inside behind that door would be less than the robot's palm (ArmProfile.palm_height) in any extent holds
  nothing the hand could take out and stays a box (eng2's `room73b2-pockey`, typed Refrigerator, is 3 cm wide).
  The object registry's sizes would be the better measure, but they are the body's (executive/drake), which the
  knowledge layer does not import; the hand is the robot profile's.
- Which face: the one the piece is used from, from the map's geometry (`used_face`): a face with free floor for the
  base before it, as a place needs it (knowledge.places: the base's outline and margin at the place gap, clear of the
  room's walls and of every piece in the base's way, anywhere along the face the base still overlaps it); of faces
  alike in that, one a place of the map stands before (eng2's init-spot-4 and door-spot-2 before the fiesta
  refrigerator's west face), then the one turned most towards the room's centre. Geometry, not the map's yaw: the
  IAI kitchen's links face -x, eng2's pieces +x, and both come out right.
- Which edge (side-hinged kinds): of the face's two upright edges, the one whose door swings furthest before it
  meets a fixed body (knowledge.opening.free_travel), then whose sweep has the most floor in the room and off the
  pieces in the base's way, then from beside which the robot opens it best (the reach margin of
  knowledge.opening.open_from's best stance: the hand pulls at the free edge, so the floor beside that edge
  decides); the left edge seen from the front where all of that is alike. Bottom-hinged kinds fall open about
  the bottom edge, the handle below the top edge.
- The handle: upright, at the free edge (knowledge.fronts), at the height of the piece's middle moved into the
  shoulder's range (ArmProfile.shoulder_height over the torso's travel, above the floor) where the door reaches that
  high: where the arm holds a handle with the least reach.
- Limits: none, as for a map's joint without them (None: knowledge.furniture_bodies opens a door to a right angle).
- Shelves: boards across the inside, evenly spaced, as many as leave each compartment at least as tall as the
  inside is deep (`made_shelves`; none where the inside is less tall than twice its depth). A bare box of a tall
  refrigerator or cupboard with its bottom board as its one surface is unlike any: eng2's 1.4 m fiesta would hold
  things only 8 cm above the floor, below what an arm takes from in front of it. Why the depth: a look or a hand
  goes in through the front, and a compartment lower than it is deep hides its back under the board above from a
  camera looking down into it, while one much taller leaves its upper part unused. A map's own containers keep the
  shelves the map gives (none in KnowRob's): this is for a box the import makes a door for.
- Reported: a warning lists each piece with its face and edge, `MapContents.inferred` says it of the door (the
  `map` summary prints it), and the store writes the door and handle as individuals, so an export reads back with
  them. Not for a map this project wrote from a building YAML (`OwlStore.written_from_a_building`): the YAML schema
  asks its author for a piece's doors, so one without any has none, and its YAML and its export read alike.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable, Mapping, Sequence

import numpy as np

from knowledge.fronts import front_door
from knowledge.furniture_bodies import PANEL_THICKNESS
from knowledge.import_notes import ImportNotes
from knowledge.insides import piece_insides
from knowledge.knowrob_conventions import ConventionReading, JointReading
from knowledge.model import Fixture, Furniture, Inside, Joint, JointKind, MapContents, Part, Place, Pose, Room, Size
from knowledge.ontology import DOOR_CLOSED_KINDS
from knowledge.opening import motion, open_from
from knowledge.places import Side, floor_problem, in_the_way, sides, taken_names, unique_name, with_protrusions
from knowledge.relations import boxes_overlap, point_in_box, points_in_boxes, points_in_convex_polygon
from knowledge.robot_profile import PR2, RobotProfile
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
               hierarchy: TypeHierarchy, notes: ImportNotes, hinge_poses: bool = False) -> Articulation:
    """The module docstring's rules, over every named thing with a box (`boxes`, by name); `placed`: the names of
    everything the map gives a pose, box or none (a joint's end that is none of these is not in the map).
    `hinge_poses`: a hinge's origin is its joint's pose where the map gives one (a map this project wrote, whose
    joints are posed exactly where its model had them: a building YAML's doors turn about their front face's edge,
    not the door board's middle), else the edge the rules find."""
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
        if hinge_poses and joint.kind == "hinged" and move.reading is not None and move.reading.position:
            joint = replace(joint, origin=_tuple(np.asarray(move.reading.position, dtype=float)))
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


@dataclass(frozen=True)
class MadeDoor:
    """The door a bare closed container got (`bare_container_doors`): which face, which edge it turns about."""

    piece: str
    door: str
    face: str  # the compass direction the face looks to (knowledge.places.compass)
    hinge: str  # "left", "right" (seen from in front of it) or "bottom"


def bare_container_doors(contents: MapContents, hierarchy: TypeHierarchy, notes: ImportNotes,
                         robot: RobotProfile = PR2) -> list[MadeDoor]:
    """Give each bare closed container of the map its one door (the module docstring's last section), in place:
    `contents.furniture` gets the parts, `contents.inferred` a line per door, `notes` one warning listing them."""
    rooms = {room.name: room for room in contents.rooms}
    floor_z = {level.name: level.pose.z for level in contents.levels}
    taken = taken_names(contents)
    made: list[MadeDoor] = []
    for index, piece in enumerate(contents.furniture):
        hinge_kind = next((edge for kind, edge in DOOR_CLOSED_KINDS.items() if hierarchy.any_is_a(piece.types, kind)),
                          None)
        if hinge_kind is None or piece.parts or piece.joint is not None:
            continue
        room = rooms.get(piece.room or "")
        if room is None:
            notes.warn("closed containers with no door in the map and in no room: no door made (no floor to open it "
                       "from)", piece.name)
            continue
        level = [other for other in contents.furniture if other.level == piece.level and other is not piece]
        door_name = unique_name(f"{piece.name}-door", taken)
        places = [place for place in contents.places if place.level == piece.level]
        best = _made_door(piece, door_name, hinge_kind, room, level, places, floor_z[piece.level], hierarchy, robot)
        if best is None:
            notes.warn("closed containers with no door in the map too small for the robot's hand to take anything "
                       "out of: left a box", piece.name)
            continue
        door, face, hinge = best
        taken.add(door.name)
        inside = piece_insides(replace(piece, parts=(door,)), level)[0]
        contents.furniture[index] = replace(piece, parts=(door,), shelves=made_shelves(piece, inside))
        contents.inferred[door.name] = f"made: the map gives {piece.name} no door; over its {face} face (the one " \
                                       f"used from), hinged on its {hinge} edge"
        made.append(MadeDoor(piece.name, door.name, face, hinge))
    for made_door in made:
        notes.warn("closed containers the map gives no door or drawer: one door made over the face they are used "
                   "from (knowledge.articulation.bare_container_doors)",
                   f"{made_door.piece} ({made_door.face} face, hinged {made_door.hinge})")
    return made


def made_shelves(piece: Furniture, inside: Inside) -> tuple[float, ...]:
    """The shelf boards of a made door's piece (the module docstring's last section): heights of their top faces above
    the piece's bottom, splitting the inside into the most compartments that are each at least as tall as it is
    deep, clear of the boards (PANEL_THICKNESS each)."""
    height, depth = inside.size.height, inside.size.depth
    compartments = max(1, int((height + PANEL_THICKNESS) // (depth + PANEL_THICKNESS)))
    clear = (height - (compartments - 1) * PANEL_THICKNESS) / compartments
    floor = inside.pose.z - height / 2 - (piece.pose.z - piece.size.height / 2)
    return tuple(round(floor + k * (clear + PANEL_THICKNESS), 4) for k in range(1, compartments))


def used_face(piece: Furniture, room: Room, level: Sequence[Furniture], places: Sequence[Place], floor_z: float,
              robot: RobotProfile = PR2) -> Side:
    """The face a bare container is used from (the module docstring's last section): one with free floor before it
    for the base (`_base_floor`, anywhere along it the base still overlaps it); of faces alike in that, the one a
    place of the map stands before, then the one turned most towards the room's centre."""
    obstacles = [p for p in with_protrusions(level) if in_the_way(p, floor_z, robot.footprint.height)]
    towards = math.atan2(room.pose.y - piece.pose.y, room.pose.x - piece.pose.x)
    step = robot.grid_resolution / 2

    def free(side: Side) -> bool:
        slides = [0.0] + [sign * n * step for n in range(1, int((side.half_length + robot.footprint.width / 2) / step))
                          for sign in (1, -1)]
        return any(floor_problem(*_base_floor(piece, side, along, floor_z, robot), room, obstacles) is None
                   for along in slides)

    def placed_before(side: Side) -> bool:
        normal = np.array([math.cos(side.normal), math.sin(side.normal)])
        across = np.array([-normal[1], normal[0]])
        for place in places:
            offset = np.array([place.pose.x - piece.pose.x, place.pose.y - piece.pose.y])
            out = float(offset @ normal) - side.half_depth
            if 0.0 < out <= robot.place_clear_floor and abs(float(offset @ across)) <= side.half_length:
                return True
        return False

    return max(sides(piece), key=lambda side: (free(side), placed_before(side), math.cos(side.normal - towards)))


def _base_floor(piece: Furniture, side: Side, along: float, floor_z: float, robot: RobotProfile) -> tuple[Pose, Size]:
    """The floor a base standing before a face of `piece` takes, `along` the face from its middle, as at a place
    (knowledge.places): the base's outline and margin, its near edge the place gap off the face."""
    nx, ny = math.cos(side.normal), math.sin(side.normal)
    depth = robot.stand_clearance
    out = side.half_depth + robot.place_standoff
    return (Pose(piece.pose.x + out * nx + along * ny, piece.pose.y + out * ny - along * nx, floor_z, side.normal),
            Size(depth, robot.stand_clearance, 1.0))


def _made_door(piece: Furniture, name: str, hinge_kind: str, room: Room, level: Sequence[Furniture],
               places: Sequence[Place], floor_z: float, hierarchy: TypeHierarchy,
               robot: RobotProfile) -> tuple[Part, str, str] | None:
    """The door over the used face (`used_face`), on the edge whose sweep is clearest, and the face's compass name
    and the edge; None where the inside behind it would not take the robot's hand."""
    face = used_face(piece, room, level, places, floor_z, robot)
    front = replace(piece, pose=replace(piece.pose, yaw=math.remainder(face.normal, math.tau)),
                    size=Size(2 * face.half_depth, 2 * face.half_length, piece.size.height))
    outline = (0.0, front.size.width, 0.0, front.size.height)
    bottom = piece.pose.z - piece.size.height / 2
    shoulder = floor_z + robot.arm.shoulder_height + np.array(robot.arm.torso_travel)
    handle_up = float(np.clip(piece.pose.z, *shoulder)) - bottom
    # the hinge on the door's middle plane, where a map's door has it (`_joint`): the export reads back the same
    middle = PANEL_THICKNESS / 2 * np.array([math.cos(face.normal), math.sin(face.normal), 0.0])
    candidates = []
    for hinge in ("left", "right") if hinge_kind == "side" else ("bottom",):
        door = front_door(front, name, outline, hinge, None, handle_up)
        door = replace(door, joint=replace(door.joint, origin=_tuple(np.asarray(door.joint.origin) - middle)))
        built = replace(piece, parts=(door,))
        insides = piece_insides(built, level)
        if not insides or min(insides[0].size.depth, insides[0].size.width, insides[0].size.height) < \
                robot.arm.palm_height:
            return None
        candidates.append((_sweep_clearance(built, door.name, room, level, floor_z, hierarchy, robot), door, hinge))
    _, door, hinge = max(candidates, key=lambda c: c[0])  # the first (left) where they are alike
    return door, face.name, hinge


def _sweep_clearance(piece: Furniture, door: str, room: Room, level: Sequence[Furniture], floor_z: float,
                     hierarchy: TypeHierarchy, robot: RobotProfile) -> tuple[float, float, float]:
    """How clear a door's sweep is: how far it swings before it meets a fixed body (knowledge.opening.free_travel);
    then the share of the floor under its sweep that is inside the room and off every piece in the base's way
    (sampled every half cell of the occupancy grid); then how well the robot opens it, beside the sweep: the reach
    margin of the best stance knowledge.opening.open_from finds (the robot pulls at the free edge, so the floor beside
    that edge decides)."""
    around = [piece, *level]
    move = motion(piece, door, hierarchy, others=around)
    stances = open_from(move, room, around, floor_z, robot)
    margin = round(max((s.reach_margin for s in stances), default=-math.inf), 3)
    sweep = move.sweep
    step = robot.grid_resolution / 2
    low, high = sweep.min(axis=0), sweep.max(axis=0)
    grid = np.stack(np.meshgrid(np.arange(low[0], high[0] + step, step), np.arange(low[1], high[1] + step, step)),
                    axis=-1).reshape(-1, 2)
    points = grid[points_in_convex_polygon(grid, sweep)]
    if not len(points):
        return (round(move.free, 3), 1.0, margin)
    obstacles = [p for p in with_protrusions(level) if in_the_way(p, floor_z, robot.footprint.height)]
    blocked = points_in_boxes(points, [p.pose for p in obstacles], [p.size for p in obstacles]).any(axis=1) | \
        ~points_in_boxes(points, [room.pose], [room.size])[:, 0]
    return (round(move.free, 3), round(1.0 - float(blocked.mean()), 3), margin)
