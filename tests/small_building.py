"""A two-storey building built by hand from knowledge.model, for the Drake and planning tests.

Each floor: a corridor (Hallway) along y in [0, 3], two rooms north of it with a door each
(`door_width` wide, centred `door_shift` east of the rooms' middles), an elevator shaft east of the
corridor, and a table in the west room.
"""
from __future__ import annotations

import math

from knowledge.model import Elevator, Furniture, Level, MapContents, Place, Pose, Room, Size
from knowledge.semantic_map import SemanticMap, TypeHierarchy

STOREY = 3.0
TABLE_TOP = 0.75


def small_building(floors: int = 2, door_width: float = 1.4, door_shift: float = 0.0) -> SemanticMap:
    contents = MapContents(name="small-building")
    for floor in range(1, floors + 1):
        z = (floor - 1) * STOREY
        level = f"Level{floor}"
        contents.levels.append(Level(level, floor, Pose(7.0, 4.5, z), Size(14.0, 9.0, STOREY)))
        contents.rooms += [
            Room(f"Corridor{floor}", ("Hallway",), f"{floor}00", level, Pose(6.0, 1.5, z), Size(12.0, 3.0, STOREY)),
            Room(f"Kitchen{floor}", ("Kitchen",), f"{floor}01", level, Pose(3.0, 6.0, z), Size(6.0, 6.0, STOREY)),
            Room(f"Office{floor}", ("OfficeRoom",), f"{floor}02", level, Pose(9.0, 6.0, z), Size(6.0, 6.0, STOREY)),
        ]
        contents.doors += [
            Furniture(f"Door{floor}01", ("Door",), f"Kitchen{floor}", level, Pose(3.0 + door_shift, 3.0, z),
                      Size(0.1, door_width, 2.1)),
            Furniture(f"Door{floor}02", ("Door",), f"Office{floor}", level, Pose(9.0 + door_shift, 3.0, z),
                      Size(0.1, door_width, 2.1)),
        ]
        contents.elevators.append(Elevator(f"Elevator{floor}", level, "Shaft1", Pose(13.0, 1.0, z), Size(2.0, 2.0, STOREY),
                                           panel=Pose(11.95, 1.9, z + 1.1, math.pi)))
        contents.furniture.append(Furniture(f"Table{floor}", ("Table",), f"Kitchen{floor}", level,
                                            Pose(3.0, 7.0, z + TABLE_TOP / 2), Size(0.8, 1.2, TABLE_TOP)))
        contents.places.append(Place(f"PlaceTable{floor}", f"Kitchen{floor}", level, Pose(3.0, 5.7, z, math.pi / 2),
                                     in_front_of=f"Table{floor}"))
    return SemanticMap(contents, TypeHierarchy({}))
