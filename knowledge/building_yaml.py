"""Human-editable YAML building descriptions -> MapContents.

The schema is documented key by key in the header of knowledge/data/default_building.yaml.
Everything inside a room is given relative to the room's centre; places can be computed from the
furniture they face, so authors never hand-compute lookForAt poses, and a room given none gets the
places knowledge.places generates for any map. Every error names the file and
the line of the offending entry (PyYAML's marks), and the building is checked for what the robot
needs: known OWL classes, finite numbers, no key given twice, rooms that do not overlap and lie inside
their level's footprint, elevator shafts that do not overlap, doors that open onto another room, free
floor in front of every place and no furniture in a doorway.
"""
from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from knowledge.insides import container_insides
from knowledge.input_text import LineMap, NotUtf8Error, YamlSyntaxError, finite_number, load_yaml, read_utf8
from knowledge.map_errors import MapError
from knowledge.model import (
    Elevator,
    Furniture,
    Level,
    MapContents,
    ObjectInstance,
    PerceptionEvent,
    Person,
    Place,
    Part,
    Pose,
    Room,
    Size,
)
from knowledge.building_geometry import DOOR_CLEARANCE, WALL_THICKNESS, ShaftEntrance, shaft_entrance
from knowledge.fronts import front_door, front_drawer
from knowledge.furniture_bodies import PANEL_THICKNESS
from knowledge.ontology import CLOSED_CONTAINERS, FURNITURE_ROOTS, ROOM_ROOT
from knowledge.places import SIDES, floor_problem, generated_places, in_the_way, place_in_front, side_facing
from knowledge.relations import assign_rooms, box_within, boxes_overlap, point_in_box
from knowledge.robot_profile import PR2
from knowledge.semantic_map import TypeHierarchy

log = logging.getLogger(__name__)

# The robot's numbers (where places stand, the free floor it needs, the elevator panel) come from its profile.
ROBOT = PR2
ROBOT_CLEARANCE = ROBOT.stand_clearance  # the free square (side) the base needs where it stands
DOOR_HEIGHT = 2.1


_REQUIRED = object()
_FIT = 1e-6  # m: a part's outline may touch the front's edge or its neighbour's
HINGES = ("left", "right", "bottom")  # the edge a door turns about, seen from the front
@dataclass
class _Reader:
    """Typed access to the YAML tree; every failure becomes a MapError with file and line."""

    path: Path
    hierarchy: TypeHierarchy

    def fail(self, node: Any, message: str) -> MapError:
        return MapError(self.path, message, getattr(node, "line", None))

    def fail_at(self, node: LineMap, key: str, message: str) -> MapError:
        """An error on the line of `node`'s `key` (the entry's, where the key has none of its own)."""
        return MapError(self.path, message, getattr(node, "lines", {}).get(key, getattr(node, "line", None)))

    def table(self, node: Any, what: str, allowed: Iterable[str]) -> LineMap:
        if not isinstance(node, dict):
            raise self.fail(node, f"{what} must be a mapping, not {type(node).__name__}")
        unknown = set(node) - set(allowed)
        if unknown:
            raise self.fail(node, f"{what}: unknown key(s) {', '.join(sorted(map(str, unknown)))} "
                                  f"(allowed: {', '.join(allowed)})")
        return node

    def get(self, node: LineMap, key: str, what: str, convert: Callable[[Any], Any], default: Any = _REQUIRED) -> Any:
        if key not in node or node[key] is None:
            if default is _REQUIRED:
                raise self.fail(node, f"{what}: missing '{key}'")
            return default
        value = node[key]
        try:
            return convert(value)
        except (TypeError, ValueError) as error:
            raise self.fail_at(node, key, f"{what}: bad '{key}' {value!r} ({error})") from None

    def items(self, node: LineMap, key: str, what: str) -> list[Any]:
        value = node.get(key) or []
        if not isinstance(value, list):
            raise self.fail(node, f"{what}: '{key}' must be a list")
        return value

    def classes(self, node: LineMap, what: str, roots: tuple[str, ...], kind: str,
                forbidden: tuple[str, ...] = ()) -> tuple[str, ...]:
        """The entry's OWL classes: known, each below one of `roots` and none below `forbidden`.

        The roots are those the importer sorts individuals by, so a saved map reads back the same.
        """
        names = self.get(node, "types", what, _names)
        for name in names:
            if not self.hierarchy.knows(name):
                raise self.fail(node, f"{what}: unknown OWL class '{name}'")
            if not any(self.hierarchy.is_a(name, root) for root in roots) or \
                    any(self.hierarchy.is_a(name, f) for f in forbidden):
                raise self.fail(node, f"{what}: class '{name}' is not {kind}")
        return names


def _names(value: Any) -> tuple[str, ...]:
    items = [value] if isinstance(value, str) else list(value)
    if not items or not all(isinstance(v, str) and v for v in items):
        raise ValueError("expected a class name or a list of class names")
    return tuple(items)


def _finite(value: Any) -> float:
    """A finite number (NaN or infinity in a pose would reach the physics engine)."""
    if isinstance(value, bool):
        raise ValueError("expected a number")
    number = finite_number(float(value) if isinstance(value, str) else value)
    if number is None:
        raise ValueError("must be a finite number")
    return number


def _vector(length: int) -> Callable[[Any], tuple[float, ...]]:
    def convert(value: Any) -> tuple[float, ...]:
        if not isinstance(value, list) or len(value) != length:
            raise ValueError(f"expected a list of {length} numbers")
        return tuple(_finite(v) for v in value)
    return convert


def _positive(value: Any) -> float:
    number = _finite(value)
    if number <= 0:
        raise ValueError("must be positive")
    return number


def _one_of(options: Iterable[str]) -> Callable[[Any], str]:
    """A reader of a value that must be one of `options`."""
    def read(value: Any) -> str:
        if value not in options:
            raise ValueError(f"expected one of {', '.join(options)}")
        return str(value)
    return read


_side = _one_of(SIDES)


def _non_negative(value: Any) -> float:
    number = _finite(value)
    if number < 0:
        raise ValueError("must not be negative")
    return number


_hinge = _one_of(HINGES)


def _opening_angle(value: Any) -> float:
    """`opens`: degrees a door opens to, in (0, 180]; radians in the model."""
    degrees = _finite(value)
    if not 0 < degrees <= 180:
        raise ValueError("must be more than 0 and at most 180 degrees")
    return math.radians(degrees)


def _heights(value: Any) -> tuple[float, ...]:
    """`shelves`: heights above the piece's bottom, positive and rising."""
    if not isinstance(value, list) or not value:
        raise ValueError("expected a list of heights in m")
    heights = tuple(_positive(v) for v in value)
    if any(b <= a for a, b in zip(heights, heights[1:])):
        raise ValueError("heights must rise from the bottom up")
    return heights


def _text(value: Any) -> str:
    if isinstance(value, (dict, list)):
        raise ValueError("expected a plain value")
    return str(value)


def _positive_vector(length: int) -> Callable[[Any], tuple[float, ...]]:
    def convert(value: Any) -> tuple[float, ...]:
        numbers = _vector(length)(value)
        if any(n <= 0 for n in numbers):
            raise ValueError("sizes must be positive")
        return numbers
    return convert


def load_building(path: Path | str, hierarchy: TypeHierarchy) -> MapContents:
    """Read a YAML building; `hierarchy` (the ontology's) validates every class name."""
    path = Path(path)
    try:
        text = read_utf8(path)
    except FileNotFoundError:
        raise MapError(path, "no such map file") from None
    except NotUtf8Error as error:
        raise MapError(path, str(error), error.line) from None
    except OSError as error:
        raise MapError(path, f"cannot read map file ({error.strerror})") from None
    try:
        tree = load_yaml(text)
    except YamlSyntaxError as error:
        raise MapError(path, str(error), error.line) from None
    return _Builder(_Reader(path, hierarchy)).build(tree)


class _Builder:
    """Builds MapContents from a parsed tree, checking references and geometry on the way."""

    def __init__(self, reader: _Reader):
        self.r = reader
        self.names: dict[str, int] = {}  # entity name -> line of its entry
        self.storey = 3.0  # storey_height
        self.observed_at = 0.0

    def claim(self, node: Any, name: str) -> str:
        if name in self.names:
            raise self.r.fail(node, f"name '{name}' is already used (line {self.names[name]})")
        self.names[name] = getattr(node, "line", 0)
        return name

    def build(self, tree: Any) -> MapContents:
        r = self.r
        top = r.table(tree, "building", ("name", "storey_height", "observed_at", "levels", "elevators",
                                         "objects", "people"))
        self.storey = r.get(top, "storey_height", "building", _positive, 3.0)
        self.observed_at = r.get(top, "observed_at", "building", _finite, 0.0)
        contents = MapContents(name=r.get(top, "name", "building", _text))
        level_nodes = r.items(top, "levels", "building")
        if not level_nodes:
            raise r.fail(top, "building: no levels")
        for node in level_nodes:
            self.level(node, contents)
        self.check_rooms(contents)
        self.check_doors(contents)
        self.people(r.items(top, "people", "building"), contents)
        for node in r.items(top, "elevators", "building"):
            self.elevator(node, contents)
        for node in r.items(top, "objects", "building"):
            self.object(node, contents)
        contents.places.extend(generated_places(contents, r.hierarchy, ROBOT))  # rooms given none (knowledge.places)
        contents.insides.extend(container_insides(contents, r.hierarchy, ROBOT))
        log.debug("building %s: %d levels, %d rooms, %d places", contents.name, len(contents.levels),
                  len(contents.rooms), len(contents.places))
        return contents

    # --- levels, rooms and what is in them ----------------------------------------------
    def level(self, node: Any, contents: MapContents) -> None:
        r = self.r
        node = r.table(node, "level", ("name", "floor_number", "elevation", "footprint", "rooms"))
        name = self.claim(node, r.get(node, "name", "level", _text))
        what = f"level {name}"
        floor = r.get(node, "floor_number", what, int)
        if any(l.floor_number == floor for l in contents.levels):
            raise r.fail(node, f"{what}: floor_number {floor} is used twice")
        elevation = r.get(node, "elevation", what, _finite, (floor - 1) * self.storey)
        rooms = [self.room(room_node, name, elevation, contents) for room_node in r.items(node, "rooms", what)]
        if not rooms:
            raise r.fail(node, f"{what}: no rooms")
        if "footprint" in node:
            fp = r.table(node["footprint"], f"{what} footprint", ("at", "size"))
            x, y = r.get(fp, "at", f"{what} footprint", _vector(2))
            depth, width = r.get(fp, "size", f"{what} footprint", _positive_vector(2))
            for room in rooms:  # the simulator walls the footprint in: a room outside it would be cut off
                if not box_within(room.pose, room.size, Pose(x, y, elevation), Size(depth, width, self.storey)):
                    raise MapError(r.path, f"room {room.name} lies (partly) outside the footprint of {what}",
                                   self.names.get(room.name))
        else:
            corners = np.array([[ro.pose.x + sx * ro.size.depth / 2, ro.pose.y + sy * ro.size.width / 2]
                                for ro in rooms for sx in (-1, 1) for sy in (-1, 1)])
            (x0, y0), (x1, y1) = corners.min(axis=0), corners.max(axis=0)
            x, y, depth, width = (x0 + x1) / 2, (y0 + y1) / 2, x1 - x0, y1 - y0
        contents.levels.append(Level(name, floor, Pose(x, y, elevation), Size(depth, width, self.storey)))

    def room(self, node: Any, level: str, elevation: float, contents: MapContents) -> Room:
        r = self.r
        node = r.table(node, "room", ("name", "types", "number", "at", "size", "height", "door", "furniture",
                                      "places"))
        name = self.claim(node, r.get(node, "name", "room", _text))
        what = f"room {name}"
        types = r.classes(node, what, (ROOM_ROOT,), f"a {ROOM_ROOT}")
        x, y = r.get(node, "at", what, _vector(2))
        depth, width = r.get(node, "size", what, _positive_vector(2))
        height = r.get(node, "height", what, _positive, self.storey)
        room = Room(name, types, r.get(node, "number", what, _text, None), level,
                    Pose(x, y, elevation + height / 2), Size(depth, width, height))
        contents.rooms.append(room)
        if "door" in node:
            contents.doors.append(self.door(node["door"], room, elevation))
        elif not r.hierarchy.any_is_a(types, "Hallway"):
            raise r.fail(node, f"{what}: every room but a Hallway needs a 'door'")
        furniture = [self.furniture(f, room, elevation) for f in r.items(node, "furniture", what)]
        contents.furniture.extend(furniture)
        for place_node in r.items(node, "places", what):
            contents.places.append(self.place(place_node, room, elevation, furniture))
        return room

    def door(self, node: Any, room: Room, elevation: float) -> Furniture:
        """A doorway in the room's wall: pose at the opening's centre, depth = opening width along the wall."""
        r = self.r
        what = f"room {room.name} door"
        node = r.table(node, what, ("side", "offset", "width"))
        side = r.get(node, "side", what, _side)
        offset = r.get(node, "offset", what, _finite, 0.0)
        width = r.get(node, "width", what, _positive, 1.5)
        if width < ROBOT.min_door_width:  # allowed (people pass), but the robot will not get through
            log.warning("%s:%s: %s is %.3g m wide, narrower than the robot can pass (%.3g m)", self.r.path,
                        getattr(node, "line", "?"), what, width, ROBOT.min_door_width)
        nx, ny = SIDES[side]
        along = room.size.width if nx else room.size.depth
        if abs(offset) + width / 2 > along / 2:
            raise r.fail(node, f"{what}: the opening does not fit in the {side} wall ({along} m long)")
        x = room.pose.x + nx * room.size.depth / 2 + (0.0 if nx else offset)
        y = room.pose.y + ny * room.size.width / 2 + (offset if nx else 0.0)
        pose = Pose(x, y, elevation + DOOR_HEIGHT / 2, math.pi / 2 if nx else 0.0)
        return Furniture(self.claim(node, f"{room.name}-door"), ("Door",), room.name, room.level, pose,
                         Size(width, WALL_THICKNESS, DOOR_HEIGHT))

    def furniture(self, node: Any, room: Room, elevation: float) -> Furniture:
        r = self.r
        node = r.table(node, f"furniture in {room.name}", ("name", "types", "at", "size", "yaw", "doors", "drawers",
                                                           "shelves"))
        name = self.claim(node, r.get(node, "name", f"furniture in {room.name}", _text))
        what = f"furniture {name}"
        types = r.classes(node, what, FURNITURE_ROOTS, "furniture", (ROOM_ROOT, "Elevator"))
        dx, dy = r.get(node, "at", what, _vector(2), (0.0, 0.0))
        depth, width, height = r.get(node, "size", what, _positive_vector(3))
        yaw = math.radians(r.get(node, "yaw", what, _finite, 0.0))
        piece = Furniture(name, types, room.name, room.level,
                          Pose(room.pose.x + dx, room.pose.y + dy, elevation + height / 2, yaw),
                          Size(depth, width, height))
        if not box_within(piece.pose, piece.size, room.pose, room.size):
            raise r.fail(node, f"{what}: does not fit inside room {room.name}")
        return self.container(node, piece)

    def container(self, node: LineMap, piece: Furniture) -> Furniture:
        """The piece with the doors, drawers and shelves its entry gives (CONTAINER_KEYS in the schema header)."""
        r = self.r
        what = f"furniture {piece.name}"
        doors, drawers = r.items(node, "doors", what), r.items(node, "drawers", what)
        try:
            shelves = _heights(node["shelves"]) if node.get("shelves") is not None else ()
        except (TypeError, ValueError) as error:
            raise r.fail_at(node, "shelves", f"{what}: bad 'shelves' {node['shelves']!r} ({error})") from None
        if not (doors or drawers or shelves):
            return piece
        if not any(r.hierarchy.any_is_a(piece.types, root) for root in CLOSED_CONTAINERS):
            raise r.fail(node, f"{what}: doors, drawers and shelves need a container class (one below "
                               f"{' or '.join(CLOSED_CONTAINERS)}), not {', '.join(piece.types)}")
        if shelves and shelves[-1] >= piece.size.height:
            raise r.fail_at(node, "shelves", f"{what}: shelf at {shelves[-1]:g} m is not below the piece's top "
                               f"({piece.size.height:g} m)")
        parts: list[Part] = []
        taken: list[tuple[str, tuple[float, float, float, float], int | None]] = []
        for kind, items in (("door", doors), ("drawer", drawers)):
            for number, item in enumerate(items, start=1):
                keys = ("name", "left", "width", "bottom", "height") + (("hinge", "opens") if kind == "door" else
                                                                        ("depth", "slides"))
                item = r.table(item, f"{what} {kind} {number}", keys)
                part_what = f"{what} {kind} {number}"
                left = r.get(item, "left", part_what, _non_negative, 0.0)
                bottom = r.get(item, "bottom", part_what, _non_negative, 0.0)
                width = r.get(item, "width", part_what, _positive, piece.size.width - left)
                height = r.get(item, "height", part_what, _positive, piece.size.height - bottom)
                outline = (left, left + width, bottom, bottom + height)
                if width <= 0 or height <= 0 or outline[1] > piece.size.width + _FIT or \
                        outline[3] > piece.size.height + _FIT:
                    raise r.fail(item, f"{part_what}: {width:g} x {height:g} m at {left:g} m from the left and "
                                       f"{bottom:g} m up does not fit the front ({piece.size.width:g} x "
                                       f"{piece.size.height:g} m)")
                for other, other_outline, line in taken:
                    if min(outline[1], other_outline[1]) - max(outline[0], other_outline[0]) > _FIT and \
                            min(outline[3], other_outline[3]) - max(outline[2], other_outline[2]) > _FIT:
                        raise r.fail(item, f"{part_what}: overlaps {other} (line {line}) on the front")
                part_name = self.claim(item, r.get(item, "name", part_what, _text, f"{piece.name}-{kind}-{number}"))
                taken.append((part_name, outline, getattr(item, "line", None)))
                if kind == "door":
                    hinge = r.get(item, "hinge", part_what, _hinge)
                    opens = r.get(item, "opens", part_what, _opening_angle, None)
                    parts.append(front_door(piece, part_name, outline, hinge, opens))
                else:
                    depth = r.get(item, "depth", part_what, _positive, piece.size.depth - PANEL_THICKNESS)
                    if depth > piece.size.depth + _FIT:
                        raise r.fail(item, f"{part_what}: depth {depth:g} m is more than the piece's "
                                           f"{piece.size.depth:g} m")
                    slides = r.get(item, "slides", part_what, _positive, None)
                    if slides is not None and slides > depth + _FIT:
                        raise r.fail(item, f"{part_what}: slides {slides:g} m, more than its depth {depth:g} m")
                    parts.append(front_drawer(piece, part_name, outline, depth, slides))
        return dataclasses.replace(piece, parts=tuple(parts), shelves=shelves)

    def place(self, node: Any, room: Room, elevation: float, furniture: list[Furniture]) -> Place:
        r = self.r
        what = f"place in {room.name}"
        node = r.table(node, what, ("name", "in_front_of", "side", "offset", "at", "yaw"))
        by_name = {f.name: f for f in furniture}
        if "in_front_of" in node:
            target_name = r.get(node, "in_front_of", what, _text)
            if target_name not in by_name:
                raise r.fail(node, f"{what}: unknown furniture '{target_name}' (in this room: "
                                   f"{', '.join(sorted(by_name)) or 'none'})")
            target = by_name[target_name]
            side_name = r.get(node, "side", what, _side)
            offset = r.get(node, "offset", what, _finite, 0.0)
            name = self.claim(node, r.get(node, "name", what, _text, f"{target_name}-{side_name}"))
            nx, ny = SIDES[side_name]
            side = side_facing(target, math.atan2(ny, nx))
            # `offset` runs along +x on a north or south side and along +y on an east or west one
            tangent = (math.sin(side.normal), -math.cos(side.normal))
            spot = place_in_front(target, side, offset * (tangent[0] if ny else tangent[1]), elevation, ROBOT)
            pose, clear = spot.pose, (spot.clear_pose, spot.clear_size)
        else:
            if "side" in node or "offset" in node:
                raise r.fail(node, f"{what}: 'side' and 'offset' go with 'in_front_of'")
            target = None
            name = self.claim(node, r.get(node, "name", what, _text))
            dx, dy = r.get(node, "at", f"place {name}", _vector(2))
            yaw = math.radians(r.get(node, "yaw", f"place {name}", _finite, 0.0))
            pose = Pose(room.pose.x + dx, room.pose.y + dy, elevation, yaw)
            clear = (pose, Size(ROBOT_CLEARANCE, ROBOT_CLEARANCE, 1.0))
        in_the_base_way = [p for p in furniture if in_the_way(p, elevation, ROBOT.footprint.height)]
        problem = floor_problem(*clear, room, in_the_base_way, target)
        if problem is not None:
            raise r.fail(node, f"place {name}: {problem}")
        return Place(name, room.name, room.level, pose, target.name if target else None)

    def check_rooms(self, contents: MapContents) -> None:
        """Rooms of one level must not overlap (the simulator builds walls on their boundaries)."""
        by_level: dict[str, list[Room]] = {}
        for room in contents.rooms:
            by_level.setdefault(room.level, []).append(room)
        for rooms in by_level.values():
            lo = np.array([[ro.pose.x - ro.size.depth / 2, ro.pose.y - ro.size.width / 2] for ro in rooms])
            hi = np.array([[ro.pose.x + ro.size.depth / 2, ro.pose.y + ro.size.width / 2] for ro in rooms])
            overlap = np.all((np.minimum(hi[:, None], hi[None]) - np.maximum(lo[:, None], lo[None])) > 1e-6, axis=2)
            np.fill_diagonal(overlap, False)
            if overlap.any():
                i, j = (int(k) for k in np.argwhere(overlap)[0])
                raise MapError(self.r.path, f"rooms {rooms[i].name} and {rooms[j].name} overlap",
                               self.names.get(rooms[j].name))

    def check_doors(self, contents: MapContents) -> None:
        """Each door must open onto another room, with no furniture in its way on either side."""
        furniture_by_room: dict[str, list[Furniture]] = {}
        for piece in contents.furniture:
            furniture_by_room.setdefault(piece.room or "", []).append(piece)
        room_by_name = {ro.name: ro for ro in contents.rooms}
        steps = []  # per door: which axis its wall's normal is on, and the outward sign
        for door in contents.doors:
            own = room_by_name[door.room]
            axis = 0 if abs(math.cos(door.pose.yaw)) < 0.5 else 1  # x for E/W walls
            outward = float(np.sign((door.pose.x - own.pose.x, door.pose.y - own.pose.y)[axis]))
            steps.append((axis, outward))
        outside = np.array([[d.pose.x + (0.3 * o if a == 0 else 0.0), d.pose.y + (0.3 * o if a == 1 else 0.0)]
                            for d, (a, o) in zip(contents.doors, steps)]).reshape(-1, 2)
        beyond = assign_rooms(outside, [d.level for d in contents.doors], contents.rooms)
        for door, (axis, outward), other in zip(contents.doors, steps, beyond):
            if other is None or other == door.room:
                raise MapError(self.r.path, f"door {door.name} opens onto no room", self.names.get(door.name))
            for room, direction in ((room_by_name[door.room], -outward), (room_by_name[other], outward)):
                shift = np.zeros(2)
                shift[axis] = direction * DOOR_CLEARANCE / 2
                zone = Pose(door.pose.x + shift[0], door.pose.y + shift[1], 0.0, door.pose.yaw)
                zone_size = Size(door.size.depth, DOOR_CLEARANCE, 1.0)
                for piece in furniture_by_room.get(room.name, ()):
                    if boxes_overlap(zone, zone_size, piece.pose, piece.size):
                        raise MapError(self.r.path, f"furniture {piece.name} blocks door {door.name}",
                                       self.names.get(piece.name))

    # --- elevators, objects, people ------------------------------------------------------
    def elevator(self, node: Any, contents: MapContents) -> None:
        r = self.r
        node = r.table(node, "elevator", ("shaft", "at", "size", "height", "door", "floors"))
        shaft = self.claim(node, r.get(node, "shaft", "elevator", _text))
        what = f"elevator {shaft}"
        x, y = r.get(node, "at", what, _vector(2))
        depth, width = r.get(node, "size", what, _positive_vector(2), (2.0, 2.0))
        height = r.get(node, "height", what, _positive, 2.4)
        side = r.get(node, "door", what, _side)
        floors = r.get(node, "floors", what, lambda v: [int(f) for f in v], [l.floor_number for l in contents.levels])
        nx, ny = SIDES[side]
        size = Size(depth, width, height)
        for floor in floors:
            level = next((l for l in contents.levels if l.floor_number == floor), None)
            if level is None:
                raise r.fail(node, f"{what}: no level with floor_number {floor}")
            pose = Pose(x, y, level.pose.z + height / 2)
            for other in contents.elevators:
                if other.level == level.name and boxes_overlap(pose, size, other.pose, other.size):
                    raise r.fail(node, f"{what}: the shaft overlaps shaft {other.shaft} (line "
                                       f"{self.names.get(other.shaft)}) on floor {floor}")
            rooms = [ro for ro in contents.rooms if ro.level == level.name]
            for room in rooms:
                if boxes_overlap(pose, size, room.pose, room.size):
                    raise r.fail(node, f"{what}: the shaft overlaps room {room.name}")
            door_x, door_y = x + nx * depth / 2, y + ny * width / 2
            if not any(point_in_box(door_x + nx * 0.3, door_y + ny * 0.3, ro.pose, ro.size) for ro in rooms):
                raise r.fail(node, f"{what}: its {side} door opens onto no room on floor {floor}")
            elevator = Elevator(f"{shaft}-{level.name}", level.name, shaft, pose, size,
                                entrance=Pose(door_x, door_y, level.pose.z + DOOR_HEIGHT / 2, math.atan2(ny, nx)))
            panel = _call_panel(shaft_entrance(elevator), level.pose.z, rooms)
            contents.elevators.append(dataclasses.replace(elevator, panel=panel))

    def object(self, node: Any, contents: MapContents) -> None:
        r = self.r
        node = r.table(node, "object", ("name", "types", "size", "on_top_of", "at", "logo", "owner", "seen_at"))
        name = self.claim(node, r.get(node, "name", "object", _text))
        what = f"object {name}"
        types = r.classes(node, what, ("EnduringThing-Localized",), "a movable object",
                          (*FURNITURE_ROOTS, "Place", "Person", "Door", "SpaceInAHOC"))
        depth, width, height = r.get(node, "size", what, _positive_vector(3))
        support_name = r.get(node, "on_top_of", what, _text)
        support = next((f for f in contents.furniture if f.name == support_name), None)
        if support is None:
            raise r.fail(node, f"{what}: unknown furniture '{support_name}'")
        dx, dy = r.get(node, "at", what, _vector(2), (0.0, 0.0))
        pose = Pose(support.pose.x + dx, support.pose.y + dy,
                    support.pose.z + support.size.height / 2 + height / 2)
        if not point_in_box(pose.x, pose.y, support.pose, support.size):
            raise r.fail(node, f"{what}: 'at' puts it off {support_name}")
        owner = r.get(node, "owner", what, _text, None)
        if owner is not None and owner not in {p.name for p in contents.people}:
            raise r.fail(node, f"{what}: unknown owner '{owner}'")
        contents.objects.append(ObjectInstance(name, types, Size(depth, width, height),
                                               r.get(node, "logo", what, _text, None), owner))
        time = r.get(node, "seen_at", what, _finite, self.observed_at)
        contents.events.append(PerceptionEvent(f"SemanticMapPerception-{name}-0", name, pose, time))

    def people(self, nodes: list[Any], contents: MapContents) -> None:
        rooms = {ro.name for ro in contents.rooms}
        for node in nodes:
            node = self.r.table(node, "person", ("name", "logo", "workplace"))
            name = self.claim(node, self.r.get(node, "name", "person", _text))
            workplace = self.r.get(node, "workplace", f"person {name}", _text, None)
            if workplace is not None and workplace not in rooms:
                raise self.r.fail(node, f"person {name}: unknown workplace room '{workplace}'")
            contents.people.append(Person(name, self.r.get(node, "logo", f"person {name}", _text, None), workplace))


def _call_panel(entrance: ShaftEntrance, floor_z: float, rooms: list[Room]) -> Pose:
    """The call panel beside the doors, on the side (left looking out, else right) where the robot has
    room to stand pressing it with either hand."""
    shoulder, room_for_base = abs(ROBOT.arm.shoulder_xy[1]), ROBOT_CLEARANCE + WALL_THICKNESS  # inside the walls
    for side in (1, -1):
        panel = entrance.call_panel(floor_z, ROBOT, side)
        stances = [entrance.press_pose(panel.xy(), s, ROBOT.panel_reach) for s in (shoulder, -shoulder)]
        if all(any(box_within(Pose(x, y), Size(room_for_base, room_for_base, 1.0), ro.pose, ro.size) for ro in rooms)
               for x, y, _ in stances):
            return panel
    return entrance.call_panel(floor_z, ROBOT)
