"""Computed spatial relations: inLevel, inRoom, in-ContGeneric and on-Physical from poses and boxes.

Pure geometry over knowledge.model data. Boxes follow KnowRob's convention (checked against eng2:
room 73b2's furniture lies inside its box only with depth along x and width along y, both rotated
by the yaw). Levels are the exception among poses: Level.pose.z is the floor elevation, and a level
spans [z, z + size.height). Point-in-room tests are vectorised per level, so thousands of places
are assigned in one numpy pass per floor.
"""
from __future__ import annotations

from typing import Iterable, Sequence

import numpy as np

from knowledge.model import Furniture, Level, Pose, Room, Size

# A point this far below a level's floor still counts as on it (eng2's floors sit ~2 cm off).
LEVEL_FLOOR_TOLERANCE = 0.1
# How far an object's bottom may sink into / float above a supporting surface.
SUPPORT_BELOW, SUPPORT_ABOVE = 0.03, 0.05


def _local(points: np.ndarray, pose: Pose) -> np.ndarray:
    """Points (N, 2) in the planar frame of `pose`."""
    c, s = np.cos(pose.yaw), np.sin(pose.yaw)
    d = points - np.array([pose.x, pose.y])
    return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)


def footprint_gaps(points: np.ndarray, pose: Pose, size: Size) -> np.ndarray:
    """(N,) each point's planar distance from a box's footprint (0 on or inside it)."""
    local = np.abs(_local(points, pose))
    return np.linalg.norm(np.maximum(local - (size.depth / 2, size.width / 2), 0.0), axis=1)


def point_in_box(x: float, y: float, pose: Pose, size: Size, margin: float = 0.0) -> bool:
    """Is (x, y) inside the footprint of a box (grown by `margin`, shrunk if negative)?"""
    local = _local(np.array([[x, y]]), pose)[0]
    return bool(abs(local[0]) <= size.depth / 2 + margin and abs(local[1]) <= size.width / 2 + margin)


def points_in_convex_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """(n,) whether each of n planar points lies in (or on) the convex, counter-clockwise `polygon` (m, 2)."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    cross = edges[None, :, 0] * (points[:, None, 1] - polygon[None, :, 1]) \
        - edges[None, :, 1] * (points[:, None, 0] - polygon[None, :, 0])
    return np.all(cross >= -1e-9, axis=1)


def points_in_boxes(points: np.ndarray, poses: Sequence[Pose], sizes: Sequence[Size]) -> np.ndarray:
    """(N, M) booleans: is point n inside the footprint of box m."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if not len(poses):
        return np.zeros((len(points), 0), dtype=bool)
    centres = np.array([[p.x, p.y] for p in poses])
    yaws = np.array([p.yaw for p in poses])
    half = np.array([[s.depth / 2, s.width / 2] for s in sizes])
    d = points[:, None, :] - centres[None, :, :]
    c, s = np.cos(yaws)[None, :], np.sin(yaws)[None, :]
    u = c * d[..., 0] + s * d[..., 1]
    v = -s * d[..., 0] + c * d[..., 1]
    return (np.abs(u) <= half[None, :, 0] + 1e-9) & (np.abs(v) <= half[None, :, 1] + 1e-9)


def storeys(zs: np.ndarray, levels: Sequence[Level]) -> np.ndarray:
    """(N, L) booleans: does level l's storey [floor, floor + height) hold elevation n."""
    floors = np.array([l.pose.z for l in levels]) - LEVEL_FLOOR_TOLERANCE
    tops = floors + np.array([l.size.height for l in levels])
    z = np.asarray(zs, dtype=float).reshape(-1, 1)
    return (z >= floors[None, :]) & (z < tops[None, :])


def levels_at(points: np.ndarray, levels: Sequence[Level]) -> list[str | None]:
    """inLevel for points (N, 3) in no room: the level whose box holds the point (its footprint, where it has one,
    and its storey), else the level whose storey holds the elevation. The footprint tells floors apart that a
    map lays side by side at one elevation; elevation alone decides for stacked floors."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if not levels:
        return [None] * len(points)
    storey = storeys(points[:, 2], levels)
    flat = [l for l in levels if l.size.depth > 0 and l.size.width > 0]
    footprint = np.ones_like(storey)
    if flat:
        inside = points_in_boxes(points[:, :2], [l.pose for l in flat], [l.size for l in flat])
        columns = {l.name: k for k, l in enumerate(flat)}
        for j, level in enumerate(levels):
            if level.name in columns:
                footprint[:, j] = inside[:, columns[level.name]]
    names = [l.name for l in levels]
    result: list[str | None] = []
    for held, stored in zip(storey & footprint, storey):
        row = held if held.any() else stored
        result.append(names[int(row.argmax())] if row.any() else None)
    return result


def locate(points: np.ndarray, levels: Sequence[Level], rooms: Sequence[Room]) -> list[tuple[str | None, str | None]]:
    """inLevel and inRoom for points (N, 3): the smallest room whose footprint holds the point, on a level whose
    storey holds its elevation, gives both (a room drawn inside a larger one, a kitchenette in a hall, wins);
    a point in no room is on `levels_at`'s level."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    result: list[tuple[str | None, str | None]] = [(None, None)] * len(points)
    index = {l.name: j for j, l in enumerate(levels)}
    placed = [r for r in rooms if r.level in index]
    if placed and len(points):
        inside = points_in_boxes(points[:, :2], [r.pose for r in placed], [r.size for r in placed])
        inside &= storeys(points[:, 2], levels)[:, [index[r.level] for r in placed]]
        areas = np.array([r.size.depth * r.size.width for r in placed])
        best = np.where(inside, areas[None, :], np.inf).argmin(axis=1)
        for n, k in enumerate(best):
            if inside[n, k]:
                result[n] = (placed[k].level, placed[k].name)
    unplaced = [n for n, (level, _) in enumerate(result) if level is None]
    for n, level in zip(unplaced, levels_at(points[unplaced], levels)):
        result[n] = (level, None)
    return result


def assign_rooms(points: np.ndarray, point_levels: Sequence[str | None], rooms: Sequence[Room]) -> list[str | None]:
    """inRoom for many points: per level, the smallest room whose footprint holds the point.

    The smallest wins so that a room drawn inside a larger one (a kitchenette in a hall) is the answer.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    result: list[str | None] = [None] * len(points)
    by_level: dict[str, list[Room]] = {}
    for room in rooms:
        by_level.setdefault(room.level, []).append(room)
    levels = np.array([l if l is not None else "" for l in point_levels], dtype=object)
    for level_name, level_rooms in by_level.items():
        index = np.nonzero(levels == level_name)[0]
        if not len(index):
            continue
        inside = points_in_boxes(points[index], [r.pose for r in level_rooms], [r.size for r in level_rooms])
        areas = np.array([r.size.depth * r.size.width for r in level_rooms])
        masked = np.where(inside, areas[None, :], np.inf)
        best = masked.argmin(axis=1)
        for row, i in enumerate(index):
            if inside[row, best[row]]:
                result[i] = level_rooms[best[row]].name
    return result


def in_room(pose: Pose, level: str | None, rooms: Sequence[Room]) -> str | None:
    """inRoom for one pose on a known level."""
    return assign_rooms(np.array([[pose.x, pose.y]]), [level], rooms)[0]


def in_container(pose: Pose, furniture: Furniture) -> bool:
    """in-ContGeneric: the object's centre lies inside the furniture's 3-D box (a shelf, a fridge)."""
    f = furniture
    return (point_in_box(pose.x, pose.y, f.pose, f.size)
            and f.pose.z - f.size.height / 2 <= pose.z <= f.pose.z + f.size.height / 2)


def on_physical(pose: Pose, size: Size, furniture: Furniture) -> bool:
    """on-Physical: the object's centre is over the furniture's footprint and its bottom rests on the top."""
    f = furniture
    bottom = pose.z - size.height / 2
    top = f.pose.z + f.size.height / 2
    return point_in_box(pose.x, pose.y, f.pose, f.size) and top - SUPPORT_BELOW <= bottom <= top + SUPPORT_ABOVE


def supporting_furniture(pose: Pose, size: Size, furniture: Iterable[Furniture]) -> Furniture | None:
    """The piece an object stands on (the highest top if several qualify)."""
    supports = [f for f in furniture if on_physical(pose, size, f)]
    return max(supports, key=lambda f: f.pose.z + f.size.height / 2, default=None)


def containing_furniture(pose: Pose, furniture: Iterable[Furniture]) -> Furniture | None:
    """The smallest piece whose box holds the object's centre."""
    holders = [f for f in furniture if in_container(pose, f)]
    return min(holders, key=lambda f: f.size.depth * f.size.width * f.size.height, default=None)


def box_corners(pose: Pose, size: Size) -> np.ndarray:
    """The four footprint corners (4, 2) of a box."""
    c, s = np.cos(pose.yaw), np.sin(pose.yaw)
    half = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]) * np.array([size.depth / 2, size.width / 2])
    rot = np.array([[c, -s], [s, c]])
    return half @ rot.T + np.array([pose.x, pose.y])


def boxes_overlap(pose_a: Pose, size_a: Size, pose_b: Pose, size_b: Size, tolerance: float = 1e-6) -> bool:
    """Do two footprints share more than a boundary? (separating-axis test for oriented rectangles)"""
    corners_a, corners_b = box_corners(pose_a, size_a), box_corners(pose_b, size_b)
    for yaw in (pose_a.yaw, pose_b.yaw):
        for axis in (np.array([np.cos(yaw), np.sin(yaw)]), np.array([-np.sin(yaw), np.cos(yaw)])):
            pa, pb = corners_a @ axis, corners_b @ axis
            if pa.max() <= pb.min() + tolerance or pb.max() <= pa.min() + tolerance:
                return False
    return True


def box_within(inner_pose: Pose, inner_size: Size, outer_pose: Pose, outer_size: Size) -> bool:
    """Is one footprint entirely inside another?"""
    local = _local(box_corners(inner_pose, inner_size), outer_pose)
    return bool(np.all(np.abs(local[:, 0]) <= outer_size.depth / 2 + 1e-6)
                and np.all(np.abs(local[:, 1]) <= outer_size.width / 2 + 1e-6))
