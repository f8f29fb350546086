"""Places to stand and look from (KnowRob's Place, the paper's lookForAt poses) in front of furniture.

One rule puts a place in front of a side of a piece of furniture, for the building YAML's
`places: {in_front_of, side, offset}` and for the places generated where a map has none:

- The place stands `PR2.place_standoff` off the side's face (half the base plus its gap), facing the
  piece, `along` the face from its middle (towards the face's left, seen from the place).
- It needs free floor in front of the face: `PR2.place_clear_floor` deep and `PR2.stand_clearance`
  wide (the base's outline plus its margin), inside the room's box and clear of every other piece
  that stands in the base's way. A piece stands in the way where its box starts below the base's
  top (`Footprint.height`): a shelf on the wall above does not, as in the occupancy grid.
- A piece's sides are its own (its yaw turned by quarter turns); a YAML side (north, ...) is the
  side whose outward normal is nearest that compass direction, which for furniture at a quarter-turn
  yaw is exactly that face.
- A piece is where its box is and where its closed doors, drawers and fixtures stand out of it (the map's
  boxes are not hollow: the IAI sink block's drawers stand 8 cm out of its box, their handles 15 cm;
  `with_protrusions`): they are obstacles on the floor as any piece is, and a side's face is as far out as
  what of the piece stands in the base's way there.

Generated places (`generated_places`), the same for every map: a room with no place gets one in
front of each piece of support furniture in it — tables and desks, counters, shelves, cupboards and
cabinets (by OWL class, through the hierarchy: SUPPORT_CLASSES), and any piece on or in which the map
perceives an object — and a piece holding one of the map's objects that no place faces gets one wherever it is,
so that every known object has a place to be looked at from. Per piece: in front of the longest of its
faces that has free floor (the most of the top in front of the robot, within its arm's reach), as near
the face's middle as the floor is free (sliding along it in half-cell steps, as long as the base's
outline still overlaps the face: a table ringed by chairs is seen from beside a chair); a piece with
no free side gets none. A generated place is named
"<piece>-<side>" (the compass direction its side faces), made unique against the map's names.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Iterable, Sequence

import numpy as np

from knowledge.model import Furniture, MapContents, Place, Pose, Room, Size
from knowledge.relations import box_corners, box_within, boxes_overlap, containing_furniture, supporting_furniture
from knowledge.robot_profile import PR2, RobotProfile
from knowledge.semantic_map import TypeHierarchy

# Furniture that objects are put on, by OWL class (Desk is a Table-PieceOfFurniture); not all of
# Object-SupportingFurniture, whose Person-SupportingFurniture are chairs and beds.
SUPPORT_CLASSES = ("Table-PieceOfFurniture", "CounterTop", "ShelfInABuilding", "Cupboard", "Cabinet-PieceOfFurniture")
COMPASS = ("east", "north-east", "north", "north-west", "west", "south-west", "south", "south-east")
SIDES = {"north": (0.0, 1.0), "south": (0.0, -1.0), "east": (1.0, 0.0), "west": (-1.0, 0.0)}


def compass(angle: float) -> str:
    """The compass direction (of eight) nearest `angle` (radians, 0 = east, counter-clockwise)."""
    return COMPASS[round((angle % math.tau) / (math.tau / len(COMPASS))) % len(COMPASS)]


@dataclass(frozen=True)
class Side:
    """One side of a piece's footprint: its outward normal (angle), the face's half length, and how far
    the face's middle is from the piece's centre."""

    normal: float
    half_length: float
    half_depth: float

    @property
    def name(self) -> str:
        return compass(self.normal)


@dataclass(frozen=True)
class PlaceSpot:
    """A lookForAt pose in front of a side and the free floor it needs (a box on the floor)."""

    pose: Pose
    clear_pose: Pose
    clear_size: Size
    side: Side


def sides(piece: Furniture) -> list[Side]:
    """The four sides of a piece's footprint, counter-clockwise from the one its yaw points to."""
    half = (piece.size.depth / 2, piece.size.width / 2)
    return [Side(piece.pose.yaw + k * math.pi / 2, half[(k + 1) % 2], half[k % 2]) for k in range(4)]


def side_facing(piece: Furniture, direction: float) -> Side:
    """The side whose outward normal is nearest `direction`."""
    return min(sides(piece), key=lambda s: abs(math.remainder(s.normal - direction, math.tau)))


def place_in_front(piece: Furniture, side: Side, along: float, floor_z: float,
                   robot: RobotProfile = PR2) -> PlaceSpot:
    """The place facing `side` of `piece`, `along` the face from its middle (to the face's left seen
    from the place), on the floor at `floor_z`, and the free floor it needs in front of the face."""
    nx, ny = math.cos(side.normal), math.sin(side.normal)
    tx, ty = ny, -nx  # along the face, to the left of a base that faces the piece
    face_x = piece.pose.x + side.half_depth * nx + along * tx
    face_y = piece.pose.y + side.half_depth * ny + along * ty
    standoff = robot.place_standoff
    facing = math.remainder(side.normal + math.pi, math.tau)
    pose = Pose(face_x + standoff * nx, face_y + standoff * ny, floor_z, facing)
    return PlaceSpot(pose, *clear_floor((face_x, face_y), (nx, ny), floor_z, robot), side)


def clear_floor(face: tuple[float, float], outward: tuple[float, float], floor_z: float = 0.0,
                robot: RobotProfile = PR2) -> tuple[Pose, Size]:
    """The free floor the robot needs to stand before a face (midpoint `face`, unit normal `outward`): a box
    `place_clear_floor` out from the face and `stand_clearance` along it (knowledge.placement uses it too)."""
    nx, ny = outward
    clear = robot.place_clear_floor
    return (Pose(face[0] + nx * clear / 2, face[1] + ny * clear / 2, floor_z, math.atan2(ny, nx)),
            Size(clear, robot.stand_clearance, 1.0))


def in_the_way(piece: Furniture, floor_z: float, base_top: float = PR2.footprint.height) -> bool:
    """Whether a base whose top is `base_top` above the floor can run into the piece: its box starts below."""
    return piece.pose.z - piece.size.height / 2 - floor_z < base_top


def with_protrusions(pieces: Iterable[Furniture]) -> list[Furniture]:
    """The pieces and, each as a box of its own (a Furniture of its name on the piece's level and in its room),
    whatever of their closed doors, drawers and fixtures stands out of their box: where the floor is taken."""
    result = []
    for piece in pieces:
        result.append(piece)
        boxes = [*((f.name, f.types, f.pose, f.size) for f in piece.fixtures),
                 *((p.name, p.types, p.pose, p.size) for p in piece.parts),
                 *((f.name, f.types, f.pose, f.size) for p in piece.parts for f in p.fixtures)]
        result += [Furniture(name, types, piece.room, piece.level, pose, size) for name, types, pose, size in boxes
                   if not _inside(pose, size, piece)]
    return result


def _inside(pose: Pose, size: Size, piece: Furniture) -> bool:
    """Whether a box lies within the piece's box (its footprint and its height)."""
    return box_within(pose, size, piece.pose, piece.size) and \
        piece.pose.z - piece.size.height / 2 - 1e-6 <= pose.z - size.height / 2 and \
        pose.z + size.height / 2 <= piece.pose.z + piece.size.height / 2 + 1e-6


def reaching_out(piece: Furniture, side: Side, floor_z: float, around: Sequence[Furniture] = (),
                 base_top: float = PR2.footprint.height) -> Side:
    """The side with its face as far out as the closed parts and fixtures in the base's way stand there: the
    piece's, and those of the pieces `around` it that stand under or against it (their box overlaps its footprint:
    the CCRL counter tops' drawer stacks)."""
    nx, ny = math.cos(side.normal), math.sin(side.normal)
    reach = side.half_depth
    holders = [piece, *(other for other in around if other is not piece and other.name != piece.name
                        and boxes_overlap(piece.pose, piece.size, other.pose, other.size))]
    for box in (box for holder in holders for box in with_protrusions([holder])[1:]):
        if in_the_way(box, floor_z, base_top):
            corners = box_corners(box.pose, box.size) - np.array(piece.pose.xy())
            reach = max(reach, float((corners @ np.array([nx, ny])).max()))
    return replace(side, half_depth=reach)


def floor_problem(clear_pose: Pose, clear_size: Size, room: Room, obstacles: Iterable[Furniture],
                  target: Furniture | None = None) -> str | None:
    """Why the floor a place needs (a box) is not free: the room's walls, or the first piece in the way
    other than `target`; None when it is free."""
    if not box_within(clear_pose, clear_size, room.pose, room.size):
        return f"needs free floor {clear_size.depth:.3g} m deep and {clear_size.width:.3g} m wide but the walls of " \
               f"{room.name} are closer"
    hit = next((p for p in obstacles if p is not target and boxes_overlap(clear_pose, clear_size, p.pose, p.size)),
               None)
    return None if hit is None else f"the robot's footprint there hits furniture {hit.name}"


def best_place(piece: Furniture, room: Room, obstacles: Sequence[Furniture], floor_z: float,
               robot: RobotProfile = PR2, around: Sequence[Furniture] = ()) -> PlaceSpot | None:
    """The spot in front of the longest of the piece's faces that has free floor, nearest that face's middle:
    each face is tried sliding along it in half-cell steps, as far as the base's outline still overlaps the
    face (a face as far out as the closed parts in the base's way stand there, of the piece and of the pieces
    `around` it that stand under or against it: `reaching_out`). None when no side has free floor."""
    step = robot.grid_resolution / 2
    reach = robot.footprint.width / 2
    best: tuple[tuple[float, float], PlaceSpot] | None = None
    for side in (reaching_out(piece, side, floor_z, around, robot.footprint.height) for side in sides(piece)):
        slides = [0.0] + [sign * n * step for n in range(1, int((side.half_length + reach) / step))
                          for sign in (1, -1)]
        for along in slides:
            rank = (-round(side.half_length, 3), abs(along))
            if best is not None and rank >= best[0]:
                break
            spot = place_in_front(piece, side, along, floor_z, robot)
            if floor_problem(spot.clear_pose, spot.clear_size, room, obstacles, piece) is None:
                best = (rank, spot)
                break
    return None if best is None else best[1]


def is_support(piece: Furniture, hierarchy: TypeHierarchy) -> bool:
    """Furniture that objects are put on, by its OWL classes."""
    return any(hierarchy.any_is_a(piece.types, cls) for cls in SUPPORT_CLASSES)


def holders_of_objects(contents: MapContents) -> set[str]:
    """The pieces the map's objects were last perceived on or in."""
    latest: dict[str, Pose] = {}
    for event in sorted(contents.events, key=lambda e: e.time):
        latest[event.object_name] = event.pose
    holders = set()
    for instance in contents.objects:
        pose = latest.get(instance.name)
        if pose is None:
            continue
        holder = supporting_furniture(pose, instance.size, contents.furniture) or \
            containing_furniture(pose, contents.furniture)
        if holder is not None:
            holders.add(holder.name)
    return holders


def generated_places(contents: MapContents, hierarchy: TypeHierarchy, robot: RobotProfile = PR2) -> list[Place]:
    """Places for the rooms without any and for the pieces holding objects that no place faces (module
    docstring); the map's own places are left as they are."""
    rooms = {room.name: room for room in contents.rooms}
    floor_z = {level.name: level.pose.z for level in contents.levels}
    with_places = {place.room for place in contents.places}
    faced = {place.in_front_of for place in contents.places}
    holders = holders_of_objects(contents)
    taken = taken_names(contents)
    in_the_way_by_level: dict[str, list[Furniture]] = {}
    for piece in with_protrusions(contents.furniture):
        if in_the_way(piece, floor_z[piece.level], robot.footprint.height):
            in_the_way_by_level.setdefault(piece.level, []).append(piece)
    places = []
    for piece in contents.furniture:
        room = rooms.get(piece.room or "")
        if room is None or piece.name in faced:
            continue
        wanted = piece.name in holders or (room.name not in with_places and is_support(piece, hierarchy))
        if not wanted:
            continue
        spot = best_place(piece, room, in_the_way_by_level.get(piece.level, []), floor_z[piece.level], robot,
                          [other for other in contents.furniture if other.level == piece.level])
        if spot is None:
            continue
        name = unique_name(f"{piece.name}-{spot.side.name}", taken)
        taken.add(name)
        places.append(Place(name, room.name, piece.level, spot.pose, piece.name))
    return places


def taken_names(contents: MapContents) -> set[str]:
    """The names the map's entities hold, and their doors', drawers' and fixtures'."""
    taken = {entity.name for entity in (*contents.levels, *contents.rooms, *contents.elevators, *contents.furniture,
                                        *contents.places, *contents.objects, *contents.people, *contents.doors)}
    for piece in contents.furniture:
        taken.update(thing.name for thing in (*piece.fixtures, *piece.parts,
                                              *(fixture for part in piece.parts for fixture in part.fixtures)))
    return taken


def unique_name(name: str, taken: set[str]) -> str:
    """`name`, or `name-2`, `name-3`, ... if it is taken."""
    if name not in taken:
        return name
    return next(f"{name}-{k}" for k in range(2, len(taken) + 3) if f"{name}-{k}" not in taken)
