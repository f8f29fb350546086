"""The physical layout of a level derived from its map: walls with doorway gaps, floor slabs, shafts.

One derivation serves both the Drake world (which builds these boxes) and the occupancy grid
(which rasterises them), so the robot's planner sees exactly the walls the simulation has.

Rules:
- Every room is an axis-aligned box (its yaw is rounded to a quarter turn); each of its four edges
  is a wall. Collinear, overlapping edges of neighbouring rooms merge into one wall.
- A door (MapContents.doors, or an elevator's entrance) cuts a gap of its opening width (its
  extent along the wall, DEFAULT_DOOR_WIDTH where the map gives none) out of every wall that passes
  within DOOR_SNAP of its centre.
- Two Hallway rooms whose boxes share (part of) an edge are one corridor: no wall stands on the
  shared part, so an L- or T-shaped corridor can be written as boxes that meet.
- Imported maps often give few doors: a room (other than a Hallway/corridor) that no door touches
  gets a doorway in the edge that faces the nearest Hallway room. On a level without Hallway rooms
  (KnowRob's eng2 models offices, not corridors) every room gets one in the edge facing the level's
  centre unless a door is already there: its doors may only join it to a neighbour. The doorway is
  at the point of that edge nearest its middle where no furniture the base can run into stands
  within DOOR_CLEARANCE of the opening on either side (eng2's 73b2 has desks and shelves along the
  middle of that wall), in the middle where the whole edge is furnished.
- An elevator shaft is walled on three sides; its entrance is the side the map says
  (Elevator.entrance, from a building's `door:`), else (imported maps) the side nearest its call
  panel, else nearest the level's centre. The call panel, where the map gives none, is on the wall
  beside the entrance (ShaftEntrance.call_panel). Floor slabs have a hole where each shaft passes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Sequence

from knowledge.model import Elevator, Furniture, Level, Pose, Room, Size
from knowledge.places import in_the_way, with_protrusions
from knowledge.relations import boxes_overlap
from knowledge.robot_profile import PR2, RobotProfile
from knowledge.semantic_map import SemanticMap

WALL_THICKNESS = 0.1
SLAB_THICKNESS = 0.1
DOOR_SNAP = 0.3  # a door this close to a wall's line opens that wall
DEFAULT_DOOR_WIDTH = 1.4
DOOR_CLEARANCE = 1.0  # m of floor kept free of furniture on either side of a doorway
HALLWAY_TYPES = ("Hallway", "Corridor")
_MERGE_TOLERANCE = 0.05


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle in the building frame."""

    x_min: float
    y_min: float
    x_max: float
    y_max: float

    @property
    def centre(self) -> tuple[float, float]:
        return ((self.x_min + self.x_max) / 2, (self.y_min + self.y_max) / 2)

    @property
    def size(self) -> tuple[float, float]:
        return (self.x_max - self.x_min, self.y_max - self.y_min)

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        return (self.x_min - margin <= x <= self.x_max + margin) and (self.y_min - margin <= y <= self.y_max + margin)

    def distance_to(self, x: float, y: float) -> float:
        """Planar distance from (x, y) to the rectangle (0 inside it)."""
        return math.hypot(max(self.x_min - x, 0.0, x - self.x_max), max(self.y_min - y, 0.0, y - self.y_max))

    def edges(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        """The four edges, counter-clockwise from the bottom."""
        a, b = (self.x_min, self.y_min), (self.x_max, self.y_min)
        c, d = (self.x_max, self.y_max), (self.x_min, self.y_max)
        return [(a, b), (b, c), (d, c), (a, d)]


@dataclass(frozen=True)
class Doorway:
    """An opening in a wall: centre on the wall line and the opening's width."""

    x: float
    y: float
    width: float
    source: str  # the door's individual, or "generated:<room>" / "elevator:<name>" / "hallways:<a>+<b>"


@dataclass(frozen=True)
class ShaftEntrance:
    """Where the car of one elevator door is entered: the doorway in the shaft's side, and that side's
    unit normal pointing out of the shaft."""

    doorway: Doorway
    outward: tuple[float, float]

    @property
    def heading_out(self) -> float:
        return math.atan2(self.outward[1], self.outward[0])

    def call_panel(self, floor_z: float, robot: RobotProfile = PR2, side: int = 1) -> Pose:
        """The call panel on the outside face of the wall beside the doorway, to the left looking out
        (side 1) or to the right (-1), `robot.panel_beside_door` from the doorway's edge and
        `robot.panel_height` above the floor, facing out of the shaft."""
        nx, ny = self.outward
        along = (-ny * side, nx * side)
        beside = self.doorway.width / 2 + robot.panel_beside_door
        face = WALL_THICKNESS / 2
        return Pose(self.doorway.x + along[0] * beside + nx * face, self.doorway.y + along[1] * beside + ny * face,
                    floor_z + robot.panel_height, self.heading_out)

    def press_pose(self, panel: tuple[float, float], shoulder: float, reach: float) -> tuple[float, float, float]:
        """The base pose `reach` out from the panel's wall, facing it, with a shoulder `shoulder` to the
        base's right (negative: its left) in line with the panel."""
        nx, ny = self.outward
        left = (ny, -nx)  # the base faces -outward; its left is this
        return (panel[0] + reach * nx + shoulder * left[0], panel[1] + reach * ny + shoulder * left[1],
                math.atan2(-ny, -nx))


@dataclass(frozen=True)
class WallSegment:
    """A straight, axis-aligned wall piece standing on a level's floor."""

    start: tuple[float, float]
    end: tuple[float, float]
    thickness: float
    base_z: float
    height: float

    def footprint(self) -> Rect:
        h = self.thickness / 2
        return Rect(min(self.start[0], self.end[0]) - h, min(self.start[1], self.end[1]) - h,
                    max(self.start[0], self.end[0]) + h, max(self.start[1], self.end[1]) + h)


@dataclass(frozen=True)
class LevelGeometry:
    level: str
    floor_z: float
    storey_height: float
    walls: tuple[WallSegment, ...]
    doorways: tuple[Doorway, ...]
    slabs: tuple[Rect, ...]  # floor slab pieces (the level's box minus shaft holes)
    shafts: tuple[Rect, ...]
    bounds: Rect


def pose_rect(pose: Pose, depth: float, width: float) -> Rect:
    """The axis-aligned box of an object whose yaw is (close to) a quarter turn."""
    quarter = round(pose.yaw / (math.pi / 2)) % 2
    dx, dy = (width, depth) if quarter else (depth, width)
    return Rect(pose.x - dx / 2, pose.y - dy / 2, pose.x + dx / 2, pose.y + dy / 2)


def room_rect(room: Room) -> Rect:
    return pose_rect(room.pose, room.size.depth, room.size.width)


def elevator_rect(elevator: Elevator) -> Rect:
    return pose_rect(elevator.pose, elevator.size.depth, elevator.size.width)


def furniture_corners(item: Furniture) -> list[tuple[float, float]]:
    """Footprint corners of a (possibly rotated) furniture box."""
    c, s = math.cos(item.pose.yaw), math.sin(item.pose.yaw)
    hd, hw = item.size.depth / 2, item.size.width / 2
    return [(item.pose.x + c * u - s * v, item.pose.y + s * u + c * v)
            for u, v in ((hd, hw), (-hd, hw), (-hd, -hw), (hd, -hw))]


def footprint_distance(item: Furniture, x: float, y: float) -> float:
    """Planar distance from (x, y) to a (possibly rotated) furniture box's footprint (0 over it)."""
    c, s = math.cos(item.pose.yaw), math.sin(item.pose.yaw)
    u, v = c * (x - item.pose.x) + s * (y - item.pose.y), -s * (x - item.pose.x) + c * (y - item.pose.y)
    return math.hypot(max(abs(u) - item.size.depth / 2, 0.0), max(abs(v) - item.size.width / 2, 0.0))


def obstacles_near(semantic_map: SemanticMap, level_name: str, x: float, y: float, radius: float,
                   walls: Sequence[WallSegment]) -> list[tuple[Pose, Size]]:
    """The level's furniture boxes and `walls` (the level's, from `level_geometry`) whose footprint comes
    within `radius` of (x, y), as (centre pose, size) boxes: what an arm planned there must keep clear of.
    A long counter or wall counts by its nearest part."""
    boxes = [(f.pose, f.size) for f in semantic_map.furniture
             if f.level == level_name and footprint_distance(f, x, y) < radius]
    for wall in walls:
        box = wall.footprint()
        if box.distance_to(x, y) < radius:
            (cx, cy), (dx, dy) = box.centre, box.size
            boxes.append((Pose(cx, cy, wall.base_z + wall.height / 2), Size(dx, dy, wall.height)))
    return boxes


def level_geometry(semantic_map: SemanticMap, level_name: str) -> LevelGeometry:
    """Walls, doorways, slabs and shafts of one level."""
    level = semantic_map.level(level_name)
    rooms = semantic_map.rooms_on(level_name)
    elevators = semantic_map.elevators_on(level_name)
    doors = [d for d in semantic_map.contents.doors if d.level == level_name]
    storey = level.size.height if level.size.height > 0 else 3.0
    rects = [room_rect(r) for r in rooms]
    shafts = [elevator_rect(e) for e in elevators]
    bounds = _bounds(level, [*rects, *shafts])

    doorways = [Doorway(d.pose.x, d.pose.y, max(d.size.width, d.size.depth) or DEFAULT_DOOR_WIDTH, d.name)
                for d in doors]
    doorways += [shaft_entrance(e, bounds).doorway for e in elevators]
    in_the_way_here = [f for f in with_protrusions(semantic_map.furniture)
                       if f.level == level_name and in_the_way(f, level.pose.z)]
    doorways += _generated_doorways(rooms, rects, doorways, bounds, in_the_way_here)
    doorways += _hallway_junctions(rooms, rects)

    lines = [edge for r in (*rects, *shafts) for edge in r.edges()]
    walls = tuple(WallSegment(a, b, WALL_THICKNESS, level.pose.z, storey - SLAB_THICKNESS)
                  for a, b in _cut_doorways(_merge_collinear(lines), doorways))
    return LevelGeometry(level_name, level.pose.z, storey, walls, tuple(doorways),
                         tuple(subtract_rects(bounds, shafts)), tuple(shafts), bounds)


def _bounds(level: Level, rects: Sequence[Rect]) -> Rect:
    boxes = list(rects)
    if level.size.depth > 0 and level.size.width > 0:
        boxes.append(pose_rect(level.pose, level.size.depth, level.size.width))
    if not boxes:
        raise ValueError(f"level '{level.name}' has no rooms and no size: nothing to build")
    return Rect(min(b.x_min for b in boxes), min(b.y_min for b in boxes),
                max(b.x_max for b in boxes), max(b.y_max for b in boxes))


def _nearest_edge_midpoint(rect: Rect, toward: tuple[float, float]) -> tuple[tuple[float, float], float]:
    """Midpoint and length of the edge of `rect` facing the point `toward`."""
    best = None
    for a, b in rect.edges():
        mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
        d = math.hypot(mid[0] - toward[0], mid[1] - toward[1])
        if best is None or d < best[0]:
            best = (d, mid, math.hypot(b[0] - a[0], b[1] - a[1]))
    assert best is not None
    return best[1], best[2]


def shaft_entrance(elevator: Elevator, bounds: Rect | None = None) -> ShaftEntrance:
    """The entrance of an elevator door: on the side of its shaft the map names (`entrance`), else the
    side nearest its call panel, else nearest the middle of `bounds` (the level's)."""
    shaft = elevator_rect(elevator)
    if elevator.entrance is not None:
        toward = elevator.entrance.xy()
    elif elevator.panel is not None:
        toward = elevator.panel.xy()
    elif bounds is not None:
        toward = bounds.centre
    else:
        raise ValueError(f"elevator {elevator.name}: no entrance, no call panel and no level to face")
    (x, y), length = _nearest_edge_midpoint(shaft, toward)
    cx, cy = shaft.centre
    outward = (math.copysign(1.0, x - cx), 0.0) if abs(x - cx) > abs(y - cy) else (0.0, math.copysign(1.0, y - cy))
    return ShaftEntrance(Doorway(x, y, min(DEFAULT_DOOR_WIDTH, length - 0.2), f"elevator:{elevator.name}"), outward)


def _touches(rect: Rect, doorway: Doorway) -> bool:
    on_boundary = rect.contains(doorway.x, doorway.y, DOOR_SNAP) and not (
        rect.x_min + DOOR_SNAP < doorway.x < rect.x_max - DOOR_SNAP
        and rect.y_min + DOOR_SNAP < doorway.y < rect.y_max - DOOR_SNAP)
    return on_boundary


def _on_edge(rect: Rect, mid: tuple[float, float], length: float, doorway: Doorway) -> bool:
    """Whether `doorway` lies on the edge of `rect` whose midpoint is `mid`."""
    horizontal = math.isclose(mid[1], rect.y_min) or math.isclose(mid[1], rect.y_max)
    if horizontal:
        return abs(doorway.y - mid[1]) <= DOOR_SNAP and abs(doorway.x - mid[0]) <= length / 2
    return abs(doorway.x - mid[0]) <= DOOR_SNAP and abs(doorway.y - mid[1]) <= length / 2


def _generated_doorways(rooms: Sequence[Room], rects: Sequence[Rect], doorways: Sequence[Doorway],
                        bounds: Rect, furniture: Sequence[Furniture]) -> list[Doorway]:
    hallways = [rect for room, rect in zip(rooms, rects) if any(t in HALLWAY_TYPES for t in room.types)]
    generated = []
    for room, rect in zip(rooms, rects):
        if any(t in HALLWAY_TYPES for t in room.types) or (hallways and any(_touches(rect, d) for d in doorways)):
            continue
        cx, cy = rect.centre
        target = bounds.centre
        if hallways:  # the point of the nearest hallway's box closest to this room
            nearest = min(hallways, key=lambda h: math.hypot(h.centre[0] - cx, h.centre[1] - cy))
            target = (min(max(cx, nearest.x_min), nearest.x_max), min(max(cy, nearest.y_min), nearest.y_max))
        mid, length = _nearest_edge_midpoint(rect, target)
        if not hallways and any(_on_edge(rect, mid, length, d) for d in doorways):
            continue
        width = min(DEFAULT_DOOR_WIDTH, length - 0.2)
        x, y = _clear_of_furniture(rect, mid, length, width, furniture)
        generated.append(Doorway(x, y, width, f"generated:{room.name}"))
    return generated


def _clear_of_furniture(rect: Rect, mid: tuple[float, float], length: float, width: float,
                        furniture: Sequence[Furniture]) -> tuple[float, float]:
    """The point of the edge of `rect` at `mid` nearest `mid` where an opening `width` wide has no furniture
    within DOOR_CLEARANCE of it on either side (in half-cell steps, 0.1 m from the corners); `mid` if none."""
    horizontal = math.isclose(mid[1], rect.y_min) or math.isclose(mid[1], rect.y_max)
    step = PR2.grid_resolution / 2
    room_to_slide = max(0.0, (length - 0.2 - width) / 2)
    for k in range(int(room_to_slide / step) + 1):
        for along in ((k * step,) if k == 0 else (k * step, -k * step)):
            x, y = (mid[0] + along, mid[1]) if horizontal else (mid[0], mid[1] + along)
            zone = Pose(x, y, 0.0, 0.0 if horizontal else math.pi / 2)
            size = Size(width, 2 * DOOR_CLEARANCE, 1.0)
            if not any(boxes_overlap(zone, size, f.pose, f.size) for f in furniture):
                return (x, y)
    return mid


def _hallway_junctions(rooms: Sequence[Room], rects: Sequence[Rect]) -> list[Doorway]:
    """Openings over the shared part of the edges of two Hallway rooms that meet: one corridor."""
    halls = [(room.name, rect) for room, rect in zip(rooms, rects) if any(t in HALLWAY_TYPES for t in room.types)]
    junctions = []
    for k, (name_a, a) in enumerate(halls):
        for name_b, b in halls[k + 1:]:
            for across, lo_a, hi_a, lo_b, hi_b, along in (
                    (0, a.x_min, a.x_max, b.x_min, b.x_max, (max(a.y_min, b.y_min), min(a.y_max, b.y_max))),
                    (1, a.y_min, a.y_max, b.y_min, b.y_max, (max(a.x_min, b.x_min), min(a.x_max, b.x_max)))):
                for edge_a, edge_b in ((hi_a, lo_b), (lo_a, hi_b)):
                    if abs(edge_a - edge_b) > _MERGE_TOLERANCE or along[1] - along[0] < WALL_THICKNESS:
                        continue
                    middle, line = (along[0] + along[1]) / 2, (edge_a + edge_b) / 2
                    x, y = (line, middle) if across == 0 else (middle, line)
                    junctions.append(Doorway(x, y, along[1] - along[0], f"hallways:{name_a}+{name_b}"))
    return junctions


def _merge_collinear(edges: Iterable[tuple[tuple[float, float], tuple[float, float]]]
                     ) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Union overlapping collinear axis-aligned edges (shared walls of neighbouring rooms)."""
    lines: dict[tuple[str, float], list[list[float]]] = {}
    for a, b in edges:
        if abs(a[1] - b[1]) < 1e-9:  # horizontal: constant y
            key, lo, hi = ("h", round(a[1] / _MERGE_TOLERANCE) * _MERGE_TOLERANCE), min(a[0], b[0]), max(a[0], b[0])
        else:
            key, lo, hi = ("v", round(a[0] / _MERGE_TOLERANCE) * _MERGE_TOLERANCE), min(a[1], b[1]), max(a[1], b[1])
        lines.setdefault(key, []).append([lo, hi])
    merged = []
    for (orientation, c), intervals in sorted(lines.items()):
        intervals.sort()
        current = intervals[0][:]
        for lo, hi in intervals[1:]:
            if lo <= current[1] + 1e-6:
                current[1] = max(current[1], hi)
            else:
                merged.append(_segment(orientation, c, current))
                current = [lo, hi]
        merged.append(_segment(orientation, c, current))
    return merged


def _segment(orientation: str, c: float, interval: Sequence[float]):
    lo, hi = interval
    return ((lo, c), (hi, c)) if orientation == "h" else ((c, lo), (c, hi))


def _cut_doorways(segments, doorways: Sequence[Doorway]):
    """Split every segment around the doorways that lie on it."""
    out = []
    for a, b in segments:
        horizontal = abs(a[1] - b[1]) < 1e-9
        along, across = (0, 1) if horizontal else (1, 0)
        pieces = [(a[along], b[along])]
        for d in doorways:
            dp = (d.x, d.y)
            if abs(dp[across] - a[across]) > DOOR_SNAP:
                continue
            # a wall box reaches half its thickness past its segment's end: the opening is the door's width
            gap_lo, gap_hi = dp[along] - (d.width + WALL_THICKNESS) / 2, dp[along] + (d.width + WALL_THICKNESS) / 2
            pieces = [p for lo, hi in pieces for p in ((lo, min(hi, gap_lo)), (max(lo, gap_hi), hi))]
            pieces = [(lo, hi) for lo, hi in pieces if hi - lo > 1e-6]
        for lo, hi in pieces:
            if hi - lo < WALL_THICKNESS / 2:
                continue
            start, end = [0.0, 0.0], [0.0, 0.0]
            start[along], end[along] = lo, hi
            start[across] = end[across] = a[across]
            out.append((tuple(start), tuple(end)))
    return out


def subtract_rects(area: Rect, holes: Sequence[Rect]) -> list[Rect]:
    """Cover `area` minus `holes` with rectangles (grid decomposition, merged along x): a floor slab less its shafts,
    a container's front less its doors (knowledge.furniture_bodies)."""
    xs = sorted({area.x_min, area.x_max, *(min(max(v, area.x_min), area.x_max) for h in holes for v in (h.x_min, h.x_max))})
    ys = sorted({area.y_min, area.y_max, *(min(max(v, area.y_min), area.y_max) for h in holes for v in (h.y_min, h.y_max))})
    pieces = []
    for y0, y1 in zip(ys, ys[1:]):
        run: list[float] | None = None
        for x0, x1 in zip(xs, xs[1:]):
            cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
            if any(h.x_min < cx < h.x_max and h.y_min < cy < h.y_max for h in holes):
                if run:
                    pieces.append(Rect(run[0], y0, run[1], y1))
                run = None
            elif run is None:
                run = [x0, x1]
            else:
                run[1] = x1
        if run:
            pieces.append(Rect(run[0], y0, run[1], y1))
    return [p for p in pieces if p.size[0] > 1e-6 and p.size[1] > 1e-6]
