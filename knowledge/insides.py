"""Containers' insides as locations of their own (KnowRob's in-ContGeneric), the same for every map.

Each door of a container uncovers a compartment and each drawer holds a tray (knowledge.furniture_bodies, which
builds them): each is an `Inside`, named "<part>-inside", with its shelves (the compartment's floor and the shelf
boards above it, or the drawer's bottom) as the surfaces objects rest on. Its place to open it from is the best
stance knowledge.opening finds clear of the part's sweep with the handle's whole path within the arm's reach, named
"<part>-open", facing the part's front; an inside no stance reaches (a wall cupboard 1.9 m up, a door that only
swings into a wall) has no place, and no search visits it, though objects may be known to be in it.

An object is in an inside where its centre lies in the inside's box (`inside_holding`); it rests on the highest of
its shelves under its bottom (`shelf_under`).
"""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Iterable, Sequence

import numpy as np

from knowledge.furniture_bodies import Compartment, piece_bodies
from knowledge.model import Furniture, Inside, MapContents, Place, Pose, Shelf, Size
from knowledge.opening import InspectionTime, Motion, Stance, inspection, motion, open_from
from knowledge.relations import SUPPORT_ABOVE, SUPPORT_BELOW, point_in_box
from knowledge.robot_profile import PR2, RobotProfile
from knowledge.semantic_map import TypeHierarchy

INSIDE_SUFFIX = "-inside"
OPEN_SUFFIX = "-open"


def _to_map(frame: Pose, local: Sequence[float]) -> tuple[float, float, float]:
    c, s = math.cos(frame.yaw), math.sin(frame.yaw)
    x, y, z = local
    return (frame.x + c * x - s * y, frame.y + s * x + c * y, frame.z + z)


def _inside(piece: Furniture, compartment: Compartment, frame: Pose, kind: str) -> Inside:
    """The compartment (in `frame`, the piece's or the drawer's) as a map-frame Inside, without places yet."""
    low, high = np.asarray(compartment.low), np.asarray(compartment.high)
    middle = (low + high) / 2
    shelves = []
    for index, (floor, ceiling) in enumerate(compartment.levels):
        x, y, z = _to_map(frame, (middle[0], middle[1], floor))
        shelves.append(Shelf(index, Pose(x, y, z, frame.yaw), Size(float(high[0] - low[0]), float(high[1] - low[1]),
                                                                   float(ceiling - floor))))
    x, y, z = _to_map(frame, middle)
    extents = high - low
    return Inside(f"{compartment.part}{INSIDE_SUFFIX}", piece.name, compartment.part, kind, piece.room, piece.level,
                  Pose(x, y, z, frame.yaw), Size(*(float(e) for e in extents)), tuple(shelves))


def piece_insides(piece: Furniture, others: Sequence[Furniture] = ()) -> list[Inside]:
    """The insides of one piece (none for a piece without doors or drawers), without their places."""
    if not piece.parts and piece.joint is None:
        return []
    bodies = piece_bodies(piece, others)
    poses = {body.name: body.pose for body in bodies.moving}
    kinds = {body.name: body.kind for body in bodies.moving}
    return [_inside(piece, c, poses[c.part] if kinds[c.part] == "drawer" else piece.pose, kinds[c.part])
            for c in bodies.compartments]


def container_insides(contents: MapContents, hierarchy: TypeHierarchy, robot: RobotProfile = PR2) -> list[Inside]:
    """Every inside of the map's furniture, each with its place to open it from (the module docstring)."""
    result = []
    for piece in contents.furniture:
        for inside in piece_insides(piece, _level_furniture(contents, piece.level)):
            stance = access(piece, inside, contents, hierarchy, robot)[1]
            places = () if stance is None else (Place(f"{inside.part}{OPEN_SUFFIX}", inside.room, inside.level,
                                                      stance.pose, piece.name),)
            result.append(replace(inside, places=places))
    return result


def _level_furniture(contents: MapContents, level: str) -> list[Furniture]:
    return [f for f in contents.furniture if f.level == level]


def access(piece: Furniture, inside: Inside, contents: MapContents, hierarchy: TypeHierarchy,
           robot: RobotProfile = PR2) -> tuple[Motion, Stance | None]:
    """The motion that opens an inside and the stance it is opened from: the first of knowledge.opening.open_from's
    that reaches (None if none does, or the piece is in no room)."""
    others = _level_furniture(contents, piece.level)
    move = motion(piece, inside.part, hierarchy, others=others)
    room = next((r for r in contents.rooms if r.name == inside.room), None)
    floor_z = next(l.pose.z for l in contents.levels if l.name == inside.level)
    stances = [] if room is None else open_from(move, room, others, floor_z, robot)
    return move, next((s for s in stances if s.reaches), None)


def inspection_time(piece: Furniture, inside: Inside, contents: MapContents, hierarchy: TypeHierarchy,
                    robot: RobotProfile = PR2) -> InspectionTime:
    """Seconds to open and close the inside's part from its stance (knowledge.opening.inspection)."""
    move, stance = access(piece, inside, contents, hierarchy, robot)
    return inspection(piece, move, stance, hierarchy, robot)


def inside_holding(pose: Pose, insides: Iterable[Inside]) -> Inside | None:
    """in-ContGeneric: the inside whose box holds the point (the smallest, if boxes nest)."""
    holders = [i for i in insides if point_in_box(pose.x, pose.y, i.pose, i.size)
               and i.pose.z - i.size.height / 2 - SUPPORT_BELOW <= pose.z <= i.pose.z + i.size.height / 2]
    return min(holders, key=lambda i: i.size.depth * i.size.width * i.size.height, default=None)


def shelf_under(pose: Pose, size: Size, inside: Inside) -> Shelf | None:
    """The shelf an object of `size` at `pose` rests on: the highest under its bottom, within the support tolerance
    (knowledge.relations)."""
    bottom = pose.z - size.height / 2
    under = [s for s in inside.shelves if s.pose.z - SUPPORT_BELOW <= bottom <= s.pose.z + SUPPORT_ABOVE]
    return max(under, key=lambda s: s.pose.z, default=None)
