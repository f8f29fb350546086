"""A one-room world for the reach tests: furniture of every awkward kind, each with room around it.

The room (Kitchen) spans x 0..8, y 0..6 on one floor. Furniture (x = depth, y = width):
- table:      1.6 x 0.8, top 0.74 m, centre (2.0, 2.0): free on every side; its front (south) edge y = 1.6
- bench:      1.2 x 0.4, top 0.45 m, centre (2.0, 4.4)
- shelf:      0.8 x 0.4, top 1.2 m,  centre (5.5, 1.0)
- deep-table: 1.4 x 1.4, top 0.74 m, centre (6.0, 3.0)
- counter:    1.6 x 1.0, top 0.9 m,  centre (6.0, 5.5), its back against the north wall
- console:    0.9 x 0.4, top 0.8 m,  centre (0.6, 3.0), its west end 0.15 m from the west wall
`facing(name)` is the pose a place in front of a piece's south side would have.
"""
from __future__ import annotations

import math

from executive.contract.robot import PlanarPose, Surface
from knowledge.model import Furniture, Level, MapContents, Pose, Room, Size
from knowledge.robot_profile import PR2
from knowledge.semantic_map import SemanticMap, TypeHierarchy

FURNITURE = {  # name: ((x, y), (depth, width, height))
    "table": ((2.0, 2.0), (1.6, 0.8, 0.74)),
    "bench": ((2.0, 4.4), (1.2, 0.4, 0.45)),
    "shelf": ((5.5, 1.0), (0.8, 0.4, 1.2)),
    "deep-table": ((6.0, 3.0), (1.4, 1.4, 0.74)),
    "counter": ((6.0, 5.5), (1.6, 1.0, 0.9)),
    "console": ((0.6, 3.0), (0.9, 0.4, 0.8)),
}


def reach_world() -> SemanticMap:
    contents = MapContents(name="reach-world")
    contents.levels.append(Level("L1", 1, Pose(4.0, 3.0, 0.0), Size(8.0, 6.0, 3.0)))
    contents.rooms.append(Room("kitchen", ("Kitchen",), "1", "L1", Pose(4.0, 3.0, 1.5), Size(8.0, 6.0, 3.0)))
    for name, ((x, y), (depth, width, height)) in FURNITURE.items():
        contents.furniture.append(Furniture(name, ("Table",), "kitchen", "L1", Pose(x, y, height / 2),
                                            Size(depth, width, height)))
    return SemanticMap(contents, TypeHierarchy({}))


def top(name: str) -> Surface:
    (x, y), (depth, width, height) = FURNITURE[name]
    return Surface(name, (x, y, height), (depth, width))


def facing(name: str, dx: float = 0.0) -> PlanarPose:
    """Standing in front of the piece's south side (`dx` along it), facing north, as at a map place."""
    (x, y), (_, width, _) = FURNITURE[name]
    return PlanarPose(1, x + dx, y - width / 2 - PR2.place_standoff, math.pi / 2)


def reach_kb(semantic_map: SemanticMap):
    """A knowledge base over the map, for running the mission's manipulation subtrees against it."""
    from knowledge.commonsense import LidstoneModel, LocationTuple
    from knowledge.location_model import LocationModel
    from knowledge.predicates import KnowledgeBase
    from knowledge.terms import TermTable

    model = LocationModel({"commonsense": LidstoneModel.from_tuples([LocationTuple("Cup", "Kitchen")])},
                          hierarchy=semantic_map.hierarchy)
    return KnowledgeBase(semantic_map, model, terms=TermTable({}))
