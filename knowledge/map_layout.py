"""Where a map's things are: its levels and rooms as the map says them, made where it says none.

The same rules for every map (knowledge.owl_store reads any KnowRob-style world through them):
- Levels are the map's (LevelOfAConstruction with a floorNumber). A map with none (a kitchen: one room's
  contents) is one level, floor MADE_FLOOR, made: its floor at the lowest bottom of its walls and furniture
  (what stands on the floor: the TUM kitchen's walls start 0.17 m above its origin), its storey up to the
  highest top or as high as the robot reaches (PR2.arm), whichever is higher, its footprint its rooms' box.
- Rooms are the map's; a room's level is the map's word (a level that hasRooms it, its inLevel), else where
  it stands (relations.levels_at). A map with no room at all gets one room per level that holds anything,
  made: its outline is the box of the level's walls (KnowRob's WallOfAConstruction, SOMA's Wall) where it has
  any, else the box of everything the map places there grown by the free floor a place needs in front of a face
  (PR2.place_clear_floor), so that the pieces along the outline can be looked at from inside it. Its type is
  given (`room_type`, the CLI's --room-type) or inferred from what it holds (ROOM_TYPE_EVIDENCE: an oven, a
  dishwasher or a refrigerator makes a kitchen; logged), else it is a room of no type, with a warning.
- Everything else is where the map asserts it (inLevel, inRoom), else where relations.locate puts it (the
  smallest room holding it, else the level holding it): a room's and a piece's level follow from rooms and
  footprints, not from elevation alone.
- Side-by-side floors: levels at one elevation with different floor numbers are laid out beside each other
  (eng2 of 2011 draws floors 2, 7, 8 and 3 60 m apart in x, all at z 0). Positions stay the map's (what a user
  of the map reads: the robot's pose for `rank`, a room's place, planar path costs are all in the map's
  coordinates); each such level gets an `offset` that stacks it for the building (the Drake world, elevator
  shafts): the group's lowest floor stays, each other level is shifted in x, y so that its elevator doors
  stand over that floor's (the shift that brings most of them within SHAFT_GRID of one; without elevators,
  the one between the levels' centres) and raised by its floor number's difference times that floor's storey
  height. Where the map's word on a room's level disagrees with its elevation, the map's word wins: one warning.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from knowledge.import_notes import ImportNotes
from knowledge.map_errors import MapError
from knowledge.model import Level, Pose, Room, Size
from knowledge.ontology import ROOM_ROOT
from knowledge.places import unique_name
from knowledge.relations import (
    LEVEL_FLOOR_TOLERANCE,
    assign_rooms,
    box_corners,
    levels_at,
    locate,
    points_in_boxes,
    storeys,
)
from knowledge.robot_profile import PR2, RobotProfile
from knowledge.semantic_map import TypeHierarchy, UnknownTermError

log = logging.getLogger(__name__)

MADE_FLOOR = 0  # the floor number of the one level made for a map without levels
SHAFT_GRID = 0.5  # elevator doors whose x, y (in the building's frame) agree to this grid belong to one shaft
# What makes a room of a type, by the classes of what it holds (through the ontology).
ROOM_TYPE_EVIDENCE: dict[str, tuple[str, ...]] = {"Kitchen": ("Oven", "Dishwasher", "Refrigerator")}
WALL_CLASS = "WallOfAConstruction"


@dataclass(frozen=True)
class Placed:
    """Something the map places, for working out where it is: what the map asserts of it and its box."""

    name: str
    kind: str  # furniture, door, place, elevator, panel, doorway, wall, object, or thing (placed, no box)
    types: tuple[str, ...]
    pose: Pose
    size: Size
    level: str | None = None  # asserted (inLevel)
    room: str | None = None  # asserted (inRoom)

    @property
    def bottom(self) -> float:
        return self.pose.z - self.size.height / 2

    @property
    def top(self) -> float:
        return self.pose.z + self.size.height / 2


@dataclass
class Layout:
    """The levels and rooms of a map, and where each placed thing is: name -> (level, room)."""

    levels: list[Level]
    rooms: list[Room]
    where: dict[str, tuple[str | None, str | None]]
    inferred: dict[str, str] = field(default_factory=dict)  # made levels and rooms, inferred room types


def lay_out(map_name: str, levels: Sequence[Level], rooms: Sequence[Room], placed: Sequence[Placed],
            hierarchy: TypeHierarchy, notes: ImportNotes, room_type: str | None = None,
            robot: RobotProfile = PR2) -> Layout:
    """The module docstring's rules. `rooms` carry the level the map gives them ("" where it gives none)."""
    check_room_type(room_type, hierarchy)
    taken = {e.name for e in (*levels, *rooms, *placed)}
    inferred: dict[str, str] = {}
    levels = list(levels)
    if not levels:
        footprint = _box_of(rooms) if rooms else _outline(placed, robot)
        if footprint is None:
            raise MapError(None, "the map places nothing: no individual has a pose")
        level = _made_level(_unique(f"{map_name}-level", taken), footprint, placed, robot)
        levels.append(level)
        inferred[level.name] = "made: the map has no level"
        log.info("%s: no level in the map; made %s (floor %d, its floor at z %.3f m)", map_name, level.name,
                 level.floor_number, level.pose.z)
    rooms = _rooms_on_levels(rooms, levels, notes)
    if not rooms:
        rooms = _made_rooms(map_name, levels, placed, hierarchy, room_type, taken, inferred, robot, notes)
    elif room_type is not None:
        raise MapError(None, unused_room_type(room_type, rooms))
    where = _where(levels, rooms, placed)
    doors = [(where[p.name][0], p.pose.x, p.pose.y) for p in placed if p.kind == "elevator"]
    levels = side_by_side(levels, rooms, doors, notes)
    return Layout(levels, rooms, where, inferred)


def check_room_type(room_type: str | None, hierarchy: TypeHierarchy) -> None:
    """A room type given must be a room class of the ontology."""
    if room_type is not None and not hierarchy.is_a(room_type, ROOM_ROOT):
        raise UnknownTermError("room type", room_type, hierarchy.subclasses_of(ROOM_ROOT))


def unused_room_type(room_type: str, rooms: Sequence[Room]) -> str:
    """Why a room type given for a map that has rooms is refused."""
    return (f"room type '{room_type}' given, but the map has {len(rooms)} room(s) of its own: a room type names the "
            "one room made for a map that has none")


def _rooms_on_levels(rooms: Sequence[Room], levels: Sequence[Level], notes: ImportNotes) -> list[Room]:
    """Each room on the level the map says, else on the one holding it."""
    known = {l.name for l in levels}
    points = np.array([[r.pose.x, r.pose.y, r.pose.z] for r in rooms]).reshape(-1, 3)
    placed = []
    for room, at in zip(rooms, levels_at(points, levels)):
        level = room.level if room.level in known else at
        if level is None:
            notes.warn("rooms on no level of the map, skipped", room.name)
            continue
        placed.append(replace(room, level=level))
    return placed


def _where(levels: Sequence[Level], rooms: Sequence[Room], placed: Sequence[Placed]) -> dict[str, tuple[str | None, str | None]]:
    """(level, room) of each placed thing: asserted, else located (relations.locate); a room found on the
    asserted level where only the level is asserted."""
    level_names = {l.name for l in levels}
    rooms_by_name = {r.name: r for r in rooms}
    points = np.array([[p.pose.x, p.pose.y, p.pose.z] for p in placed]).reshape(-1, 3)
    where = {}
    for thing, (level, room) in zip(placed, locate(points, levels, rooms)):
        if level is None and len(levels) == 1:
            level = levels[0].name  # a map of one level has everything on it (a link's origin below its floor)
        if thing.room in rooms_by_name:
            level, room = rooms_by_name[thing.room].level, thing.room
        elif thing.level in level_names and thing.level != level:
            level = thing.level
            room = assign_rooms(np.array([[thing.pose.x, thing.pose.y]]), [level], rooms)[0]
        where[thing.name] = (level, room)
    return where


def _levels_of(placed: Sequence[Placed], levels: Sequence[Level]) -> list[str | None]:
    """The level each thing is on: the map's word, else where it stands; a map of one level has all on it."""
    if len(levels) == 1:
        return [levels[0].name] * len(placed)
    known = {l.name for l in levels}
    points = np.array([[p.pose.x, p.pose.y, p.pose.z] for p in placed]).reshape(-1, 3)
    return [p.level if p.level in known else at for p, at in zip(placed, levels_at(points, levels))]


def _box_of(things: Sequence[Room | Placed]) -> tuple[float, float, float, float] | None:
    """x_min, y_min, x_max, y_max of the things' footprints."""
    if not things:
        return None
    corners = np.vstack([box_corners(t.pose, t.size) for t in things])
    return (float(corners[:, 0].min()), float(corners[:, 1].min()), float(corners[:, 0].max()),
            float(corners[:, 1].max()))


def _outline(placed: Sequence[Placed], robot: RobotProfile) -> tuple[float, float, float, float] | None:
    """A made room's outline: its walls' box, else the box of all it holds with the free floor a place needs."""
    walls = [p for p in placed if p.kind == "wall"]
    if walls:
        return _box_of(walls)
    box = _box_of([p for p in placed if p.kind != "wall"])
    if box is None:
        return None
    grow = robot.place_clear_floor
    return box[0] - grow, box[1] - grow, box[2] + grow, box[3] + grow


def _made_level(name: str, footprint: tuple[float, float, float, float], placed: Sequence[Placed],
                robot: RobotProfile) -> Level:
    boxes = [p for p in placed if p.size.height > 0 and p.kind in ("wall", "furniture", "door")]
    standing = boxes or list(placed)
    floor = min(p.bottom for p in standing)
    arm = robot.arm
    reach = floor + arm.shoulder_height + arm.torso_travel[1] + arm.reach
    top = max([reach, *(p.top for p in standing)])
    x0, y0, x1, y1 = footprint
    return Level(name, MADE_FLOOR, Pose((x0 + x1) / 2, (y0 + y1) / 2, floor), Size(x1 - x0, y1 - y0, top - floor))


def _made_rooms(map_name: str, levels: Sequence[Level], placed: Sequence[Placed], hierarchy: TypeHierarchy,
                room_type: str | None, taken: set[str], inferred: dict[str, str], robot: RobotProfile,
                notes: ImportNotes) -> list[Room]:
    """One room per level for a map with no rooms (the module docstring)."""
    on = _levels_of(placed, levels)
    rooms = []
    for level in levels:
        things = [p for p, at in zip(placed, on) if at == level.name]
        outline = _outline(things, robot)
        if outline is None:
            continue
        name = _unique(f"{map_name}-room" if len(levels) == 1 else f"{level.name}-room", taken)
        x0, y0, x1, y1 = outline
        pose = Pose((x0 + x1) / 2, (y0 + y1) / 2, level.pose.z + level.size.height / 2)
        size = Size(x1 - x0, y1 - y0, level.size.height)
        how = "its walls" if any(p.kind == "wall" for p in things) else "what it holds, grown by the robot's clearance"
        if room_type is not None:
            types, typed = (room_type,), f"type {room_type} given"
        else:
            held = points_in_boxes(np.array([[p.pose.x, p.pose.y] for p in things]).reshape(-1, 2), [pose], [size])
            found = infer_room_type([p for p, inside in zip(things, held[:, 0]) if inside], hierarchy)
            if found is None:
                types, typed = (ROOM_ROOT,), "no type: nothing in it names one"
                notes.warn("rooms made for a map without rooms hold nothing that names their type (give one with "
                           "--room-type)", name)
            else:
                types, typed = (found[0],), f"type {found[0]} inferred from {', '.join(found[1])}"
                log.info("%s: room %s is a %s, inferred from what it holds: %s", map_name, name, found[0],
                         ", ".join(found[1]))
        inferred[name] = f"made: the map has no room; outline from {how}; {typed}"
        rooms.append(Room(name, types, None, level.name, pose, size))
    return rooms


def infer_room_type(things: Sequence[Placed], hierarchy: TypeHierarchy) -> tuple[str, list[str]] | None:
    """The room type most of the things name (ROOM_TYPE_EVIDENCE), with the names of those things."""
    votes = {room_type: [t.name for t in things if any(hierarchy.any_is_a(t.types, c) for c in classes)]
             for room_type, classes in ROOM_TYPE_EVIDENCE.items()}
    best = max(votes, key=lambda room_type: len(votes[room_type]), default=None)
    return (best, votes[best]) if best is not None and votes[best] else None


def side_by_side(levels: Sequence[Level], rooms: Sequence[Room], doors: Sequence[tuple[str | None, float, float]],
                 notes: ImportNotes) -> list[Level]:
    """The levels with the offsets that stack floors a map lays side by side (the module docstring)."""
    by_floor = sorted(levels, key=lambda l: (l.pose.z, l.floor_number))
    groups: list[list[Level]] = []
    for level in by_floor:
        if groups and abs(level.pose.z - groups[-1][0].pose.z) < 2 * LEVEL_FLOOR_TOLERANCE:
            groups[-1].append(level)
        else:
            groups.append([level])
    offsets: dict[str, tuple[float, float, float]] = {}
    for group in groups:
        if len({l.floor_number for l in group}) < 2:
            continue
        reference = min(group, key=lambda l: l.floor_number)
        below = [(x, y) for level, x, y in doors if level == reference.name]
        for level in group:
            if level is reference:
                continue
            own = [(x, y) for name, x, y in doors if name == level.name]
            dx, dy = _shaft_shift(below, own, (reference.pose.x - level.pose.x, reference.pose.y - level.pose.y))
            offsets[level.name] = (dx, dy, (level.floor_number - reference.floor_number) * reference.size.height)
        stacked = ", ".join(f"{name} by ({dx:+.1f}, {dy:+.1f}, {dz:+.1f}) m" for name, (dx, dy, dz) in offsets.items()
                            if name in {l.name for l in group})
        notes.warn(f"levels {', '.join(l.name for l in group)} (floors {', '.join(str(l.floor_number) for l in group)}) "
                   f"lie side by side at one elevation ({reference.pose.z:.2f} m): which floor a thing is on follows "
                   f"the map's rooms and the levels' footprints, not elevation; for the building they are stacked: "
                   f"{stacked}")
    disagree = _disagreeing(levels, rooms)
    explained = {l.name for group in groups if len(group) > 1 for l in group}
    for room in disagree:
        if room.level not in explained:
            notes.warn("rooms whose level in the map (hasRooms, inLevel) is not the one their elevation lies in: "
                       "the map's is kept", room.name)
    return [replace(l, offset=offsets.get(l.name, l.offset)) for l in levels]


def _disagreeing(levels: Sequence[Level], rooms: Sequence[Room]) -> list[Room]:
    """Rooms whose level is not the first whose storey holds their elevation."""
    ordered = sorted(levels, key=lambda l: l.floor_number)
    held = storeys(np.array([r.pose.z for r in rooms]), ordered)
    return [room for room, row in zip(rooms, held) if row.any() and ordered[int(row.argmax())].name != room.level]


def _shaft_shift(below: Sequence[tuple[float, float]], own: Sequence[tuple[float, float]],
                 centres: tuple[float, float]) -> tuple[float, float]:
    """The x, y shift that stands most of `own` doors over `below` doors (ties: nearest the centres' shift)."""
    best, best_key = centres, (0, 0.0)
    for bx, by in below:
        for ox, oy in own:
            shift = (bx - ox, by - oy)
            over = sum(any(math.hypot(x + shift[0] - u, y + shift[1] - v) <= SHAFT_GRID for u, v in below)
                       for x, y in own)
            key = (over, -math.hypot(shift[0] - centres[0], shift[1] - centres[1]))
            if key > best_key:
                best, best_key = shift, key
    return best


def _unique(name: str, taken: set[str]) -> str:
    unique = unique_name(name, taken)
    taken.add(unique)
    return unique
