"""Where an object may be placed for a mission the robot can physically complete: the sweep's sampling rule.

A *support surface* is the top of a piece of furniture that holds objects — by OWL class, through
the map's type hierarchy, as for generated places (knowledge.places.SUPPORT_CLASSES: below
Table-PieceOfFurniture — tables, desks, eating and kitchen tables —, CounterTop, ShelfInABuilding,
Cupboard or Cabinet-PieceOfFurniture) — whose top is 0.4-1.25 m above its floor. An *admissible
point* of such a top is

- at least EDGE_INSET (5 cm) in from every edge of the top, with the object's outline, at the yaw drawn for
  it, on the top: an object overhanging an edge stands on part of its base only, and in the simulation a
  heavy one creeps off the edge over a long mission (a kettle, 8 cm in but its body 0.5 cm over the edge,
  fell after 740 s simulated),
- with the object's outline (its `radius` about the point) clear of every wall: a piece standing at its
  room's edge reaches into the wall the building derives there (knowledge/building_geometry.py: walls are
  centred on the room boxes' edges), and an object drawn on that part stands in the wall,
- with that outline clear of the pieces that stand on the top or reach through it (their box starts no
  higher than SUPPORT_ABOVE over the top, and ends above it): the TUM kitchen's drawer0 stands on cupboard8,
  the IAI island's counter top covers the island; a top they cover whole is no support surface, and
- within the arm's reach from a *stance*: a base pose in front of one face of the piece, facing it,
  where the robot can stand.

Stances are found from the map the way the building loader checks its places
(knowledge/places.py::clear_floor): the base centre `PR2.place_standoff` off the face, facing
it, anywhere along the face's span where the free floor in front of the face (`PR2.place_clear_floor`
deep, `PR2.stand_clearance` wide) lies inside the piece's room and off every other piece of furniture.
The free offsets along a face are computed exactly (separating axes), so a face yields intervals of
stances, and each arm's shoulder sweeps a straight segment parallel to the face.

Reach comes from the robot profile (`PR2.arm`), not from a tuned number: the shoulder-lift axis
sits at `shoulder_xy` in the base frame (the left arm mirrors the right in y) and
`shoulder_height + torso` above the floor, with the torso anywhere in `torso_travel`. An object is
grasped at its middle, `grasp_height` above the top, so the torso that brings the shoulder nearest
that height leaves a vertical offset dz (zero where the torso can make up the difference). The tool
frame reaches at most `reach` from the shoulder (the arm stretched) and at least `folded_reach` (the
elbow folded to its limit) plus the grasp's straight approach (the pre-grasp lies `approach` nearer
the shoulder), so the arm grasps at horizontal distances between sqrt(inner² - dz²) and
sqrt(reach² - dz²). A point is admissible when some stance puts a shoulder within that band: within
the outer distance of a shoulder segment, and, where it is nearer than the inner one, with the base
stepped back from the face (the loader's free floor leaves room for that). An object grasped from above
(`from_above`: flat objects, knobs) is reached by the wrist, the hand's length above the grasp point, its
pre-grasp `approach` higher still: the torso brings the shoulder nearest the middle of the two, the band is
that of the arm without its hand, with dz the larger of the two offsets; and the hand can point down only
where the forearm rises no steeper than the wrist bends beyond a right angle, so a wrist more than
`forearm * sin(wrist_flex_limit - pi/2)` above the shoulder reaches nothing (a 1.2 m shelf, from above).
(tests/test_placement.py checks the rule against Drake's grasp IK.)

Inside containers (a sweep with `--search-insides`), every shelf of an inside a search visits (knowledge.insides:
a cupboard's floor and shelf boards behind a door, a drawer's bottom) is a support surface too, whatever its height:
- its inside has a place to open it from (a stance whose arm reaches the handle's whole path; an inside without one
  is never searched, so nothing is placed there),
- the object fits under what is above the shelf (the next board, the carcass's top, a drawer's walls) and so does
  the hand holding it from the side: the shelf's clear height is at least the object's height and at least the
  grasp height plus half the palm's height (`ArmProfile.palm_height`),
- an admissible point is EDGE_INSET in from the shelf's edges with the object's outline on it, as on a top, and
- within the arm's reach from a stance clear of the part opened: the base facing the part's front, off its sweep
  opened fully, the walls and the other furniture (knowledge.opening.open_from's grid: a door that opens down
  towards the robot, an oven's, keeps the base that far out), the point where the open part holds it (a drawer's
  tray carries it out by its travel, and shows only what comes out of the carcass: a point no deeper in it than the
  travel less the object's outline), its horizontal distance from either shoulder within the stretched reach at
  the torso lift that brings the shoulder nearest the grasp height (`torso_and_reach`, as for a top; nearer than
  the folded reach, the base steps back as it does at a top), and, behind a door, the straight line from that
  shoulder to it passing through the inside's front opening the object's outline from its sides (the hand goes in
  and out through the opening, not through the carcass's side boards).
Deliveries are drawn on tops alone (the robot puts an object down on a top, never into a container).

Sampling is uniform by area over the admissible points of all support surfaces of the building:
a top is chosen with probability proportional to its inset area and a point uniformly on it, and
the draw is repeated until the point is admissible and the outline, at a uniform yaw, lies on the top
(rejection sampling, exact). Every draw takes
its own generator from (seed, index), so sample k is the same whoever draws it and in whatever order.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from knowledge.building_geometry import Rect, level_geometry
from knowledge.places import Side, clear_floor, is_support, reaching_out, with_protrusions
from knowledge.model import Furniture, Inside, Place, Pose, Room, Shelf, Size
from knowledge.opening import Motion, motion, open_from
from knowledge.relations import SUPPORT_ABOVE, box_corners, box_within, boxes_overlap, point_in_box
from knowledge.robot_profile import PR2
from knowledge.semantic_map import SemanticMap

TOP_HEIGHTS = (0.4, 1.25)  # m above the floor: the tops that count as support surfaces
EDGE_INSET = 0.05  # m: admissible points keep this far from every edge of a top
MAX_DRAWS = 100_000  # rejection draws before a sampler gives up (a building whose tops are all but unreachable)
ARMS = {"r": 1.0, "l": -1.0}  # the sign of the shoulder's y offset, relative to the profile's (right) arm
_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Outline:
    """An object's footprint about its position, in its own frame: a convex polygon's `corners` (a sandwich's
    wedge, a tray), or, with none, the circle of `radius`, the farthest any part reaches (a mug's handle swept
    about its body). `radius` is also what must stay clear of the walls."""

    radius: float = 0.0
    corners: tuple[tuple[float, float], ...] = ()

    def on_top(self, dx: float, dy: float, yaw: float, half_depth: float, half_width: float) -> bool:
        """Whether the outline about `(dx, dy)` from a top's centre, turned by `yaw` in the top's frame, lies on
        the top (half sizes `half_depth` along its x axis, `half_width` along y)."""
        if not self.corners:
            return (abs(dx) + self.radius <= half_depth + _TOLERANCE
                    and abs(dy) + self.radius <= half_width + _TOLERANCE)
        c, s = math.cos(yaw), math.sin(yaw)
        return all(abs(dx + c * x - s * y) <= half_depth + _TOLERANCE and abs(dy + s * x + c * y) <= half_width + _TOLERANCE
                   for x, y in self.corners)


class PlacementError(ValueError):
    """No admissible surface to sample from (the message names the building and what is missing)."""


@dataclass(frozen=True)
class Interval:
    """A closed interval of reals (offsets along a face, distances from a shoulder)."""

    low: float
    high: float


@dataclass(frozen=True)
class ShoulderTrack:
    """One arm's shoulder while the base stands anywhere along an interval of stances before one face."""

    arm: str
    normal: tuple[float, float]  # the face's outward normal in the building frame
    base_start: tuple[float, float]  # base centre at the interval's two ends (building frame)
    base_end: tuple[float, float]
    start: tuple[float, float]  # the shoulder at those ends
    end: tuple[float, float]

    @property
    def base_yaw(self) -> float:
        return math.atan2(-self.normal[1], -self.normal[0])

    def nearest(self, x: float, y: float) -> tuple[float, float]:
        """(fraction along the segment, distance) of the shoulder position nearest (x, y).

        Plain floats, not numpy: the sampler asks this for every draw and every track."""
        (ax, ay), (bx, by) = self.start, self.end
        sx, sy = bx - ax, by - ay
        length2 = sx * sx + sy * sy
        fraction = 0.0 if length2 < _TOLERANCE ** 2 else min(max(((x - ax) * sx + (y - ay) * sy) / length2, 0.0), 1.0)
        return fraction, math.hypot(ax + fraction * sx - x, ay + fraction * sy - y)


@dataclass(frozen=True)
class Stance:
    """Where the robot stands to reach a point: base pose, torso lift and the arm to use."""

    floor: int
    x: float
    y: float
    yaw: float
    torso: float
    arm: str


class _Rectangle:
    """What a top and a shelf share: a rectangle objects stand on (`frame`: its middle and heading, `extent`: its
    depth and width along them), with the object's `outline`."""

    outline: Outline

    @property
    def frame(self) -> Pose:
        raise NotImplementedError

    @property
    def extent(self) -> Size:
        raise NotImplementedError

    @property
    def half_extents(self) -> tuple[float, float]:
        """Half depth and half width of the inset rectangle (where admissible points may lie)."""
        size = self.extent
        return max(size.depth / 2 - EDGE_INSET, 0.0), max(size.width / 2 - EDGE_INSET, 0.0)

    @property
    def inset_area(self) -> float:
        hx, hy = self.half_extents
        return 4 * hx * hy

    def to_building(self, dx: float, dy: float) -> tuple[float, float]:
        """A point `(dx, dy)` from the rectangle's middle in its frame, in the building frame."""
        pose = self.frame
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        return pose.x + c * dx - s * dy, pose.y + s * dx + c * dy

    def holds(self, dx: float, dy: float, yaw: float) -> bool:
        """Whether the object's outline, at `yaw` about `(dx, dy)`, lies on the rectangle."""
        size = self.extent
        return self.outline.on_top(dx, dy, yaw, size.depth / 2, size.width / 2)


@dataclass(frozen=True)
class SupportSurface(_Rectangle):
    """A support surface and what of it the robot reaches."""

    furniture: Furniture
    floor: int
    torso: float  # the torso lift that brings the shoulder nearest the grasp height
    reach: Interval  # horizontal shoulder-to-object distances the arm can grasp at, at that torso lift (m)
    tracks: tuple[ShoulderTrack, ...]
    walls: tuple[Rect, ...] = ()  # footprints of the walls near the piece
    outline: Outline = Outline()  # the object's, about its point: on the top, its radius clear of the walls
    covered: tuple[tuple[Pose, Size], ...] = ()  # footprints of the pieces standing on the top or through it

    @property
    def top(self) -> float:
        """z of the top in the building frame."""
        return self.furniture.pose.z + self.furniture.size.height / 2

    @property
    def frame(self) -> Pose:
        return self.furniture.pose

    @property
    def extent(self) -> Size:
        return self.furniture.size

    def stance_for(self, dx: float, dy: float) -> Stance | None:
        """A stance that reaches the point, if any (None: the point is not admissible).

        Of each track, the shoulder position nearest the point; where that is nearer than the arm can
        grasp, the base steps back from the face (within the free floor) until the point is far enough.
        Of the stances that reach, the one with the nearest shoulder.
        """
        hx, hy = self.half_extents
        if abs(dx) > hx + _TOLERANCE or abs(dy) > hy + _TOLERANCE:
            return None
        x, y = self.to_building(dx, dy)
        if any(wall.distance_to(x, y) < self.outline.radius + _TOLERANCE for wall in self.walls):
            return None
        if any(point_in_box(x, y, pose, size, self.outline.radius) for pose, size in self.covered):
            return None
        best: tuple[float, Stance] | None = None
        for track in self.tracks:
            fraction, distance = track.nearest(x, y)
            if distance > self.reach.high or (best is not None and distance >= best[0]):
                continue
            (ax, ay), (bx, by) = track.start, track.end
            nx, ny = track.normal
            ahead = -((x - ax - fraction * (bx - ax)) * nx + (y - ay - fraction * (by - ay)) * ny)  # base's x axis
            aside = math.sqrt(max(distance ** 2 - ahead ** 2, 0.0))
            back = max(math.sqrt(max(self.reach.low ** 2 - aside ** 2, 0.0)) - ahead, 0.0)
            if back > max_step_back() or math.hypot(ahead + back, aside) > self.reach.high:
                continue
            (x0, y0), (x1, y1) = track.base_start, track.base_end
            best = (distance, Stance(self.floor, x0 + fraction * (x1 - x0) + back * nx,
                                     y0 + fraction * (y1 - y0) + back * ny, track.base_yaw, self.torso, track.arm))
        return best[1] if best else None

    def admits(self, dx: float, dy: float) -> bool:
        return self.stance_for(dx, dy) is not None

    def point(self, dx: float, dy: float, yaw: float) -> "SurfacePoint":
        x, y = self.to_building(dx, dy)
        piece = self.furniture
        return SurfacePoint(piece.name, piece.room, self.floor, (dx, dy), (x, y, self.top), yaw)


@dataclass(frozen=True)
class ShelfSurface(_Rectangle):
    """A shelf inside a container as a support surface (the module docstring): what of it the robot reaches from
    the place the inside is opened from."""

    inside: Inside
    shelf: Shelf
    floor: int
    reach: Interval  # horizontal shoulder-to-object distances the arm grasps at (torso_and_reach)
    shoulders: np.ndarray  # (n, 2) both arms' shoulders at the stances clear of the open part (building frame)
    opening: Opening
    outline: Outline = Outline()

    @property
    def top(self) -> float:
        return self.shelf.pose.z

    @property
    def frame(self) -> Pose:
        return self.shelf.pose

    @property
    def extent(self) -> Size:
        return self.shelf.size

    def admits(self, dx: float, dy: float) -> bool:
        hx, hy = self.half_extents
        if abs(dx) > hx + _TOLERANCE or abs(dy) > hy + _TOLERANCE:
            return False
        point = np.array(self.to_building(dx, dy)) + self.opening.carried
        within = np.hypot(*(self.shoulders - point).T) <= self.reach.high
        return bool(np.any(within & self.opening.passes(self.shoulders, point, self.outline.radius)))

    def point(self, dx: float, dy: float, yaw: float) -> "SurfacePoint":
        x, y = self.to_building(dx, dy)
        return SurfacePoint(self.inside.container, self.inside.room, self.floor, (dx, dy), (x, y, self.top), yaw,
                            self.inside.name, self.shelf.index)


@dataclass(frozen=True)
class Opening:
    """How the hand gets at what stands in an inside with its part open (the module docstring): a drawer's tray
    `carried` out by its travel; behind a door, through the front face's opening (`front`, its outward normal
    `outward` and its half width `half_width` across), which the straight line from the shoulder must pass."""

    kind: str  # "door" or "drawer"
    carried: np.ndarray  # (2,) how far a point in the inside moves as the part opens as far as it goes (a door's: none)
    front: np.ndarray  # (2,) the middle of the inside's front face
    outward: np.ndarray  # (2,) unit, out of the inside
    half_width: float

    def passes(self, shoulders: np.ndarray, point: np.ndarray, clearance: float) -> np.ndarray:
        """(n,) whether the hand goes from each shoulder to `point` (the part open) through the opening, `clearance`
        from its sides. A drawer's tray stands out of its carcass, so from anywhere, where the point came out with
        it: no deeper in the tray than its travel less `clearance` (a drawer a neighbour's handle stops 8 cm out
        shows the camera, and the hand, only that front strip)."""
        if self.kind == "drawer":
            inward = float((self.front + self.carried - point) @ self.outward)
            return np.full(len(shoulders), inward + clearance <= float(np.linalg.norm(self.carried)) + _TOLERANCE)
        across = np.array([-self.outward[1], self.outward[0]])
        out = (shoulders - self.front) @ self.outward
        depth = float((point - self.front) @ self.outward)
        ahead = out > max(depth, 0.0) + _TOLERANCE
        fraction = np.where(ahead, out / np.where(ahead, out - depth, 1.0), 0.0)  # where the line meets the front
        crossing = shoulders + fraction[:, None] * (point - shoulders)
        return ahead & (np.abs((crossing - self.front) @ across) <= self.half_width - clearance)


def _opening(inside: Inside, move: Motion) -> Opening:
    """The inside's Opening for its part's motion (knowledge.opening.motion, opened fully)."""
    carried = move.values[-1] * move.outward if inside.kind == "drawer" else np.zeros(2)
    corners = box_corners(inside.pose, inside.size)
    centre = np.array(inside.pose.xy())
    across = np.array([-move.outward[1], move.outward[0]])
    out = float(((corners - centre) @ move.outward).max())
    half_width = float(np.abs((corners - centre) @ across).max())
    return Opening(inside.kind, carried, centre + out * move.outward, move.outward, half_width)


def _clear_stance_shoulders(semantic_map: SemanticMap, inside: Inside, move: Motion) -> np.ndarray:
    """(n, 2) both shoulders at each stance facing the part's front clear of its open sweep, of the walls and of
    the other furniture (knowledge.opening.open_from's grid, whether or not the arm reaches the handle there)."""
    level = semantic_map.level(inside.level)
    room = next((r for r in semantic_map.rooms if r.name == inside.room), None)
    if room is None:
        return np.zeros((0, 2))
    others = [f for f in semantic_map.furniture if f.level == inside.level]
    stances = open_from(move, room, others, level.pose.z)
    sx, sy = PR2.arm.shoulder_xy
    return np.array([(st.pose.x + math.cos(st.pose.yaw) * sx - math.sin(st.pose.yaw) * sign * sy,
                      st.pose.y + math.sin(st.pose.yaw) * sx + math.cos(st.pose.yaw) * sign * sy)
                     for st in stances for sign in ARMS.values()]).reshape(-1, 2)


def shelf_surfaces(semantic_map: SemanticMap, grasp_height: float, approach: float, height: float,
                   from_above: bool = False, outline: Outline = Outline()) -> list[ShelfSurface]:
    """Every shelf of the insides a search visits that holds an object `height` tall and is within the arm's reach
    from a stance clear of the part opened (the module docstring; map order)."""
    arm = PR2.arm
    pieces = {f.name: f for f in semantic_map.furniture}
    surfaces = []
    for inside in semantic_map.insides:
        if not inside.places:
            continue
        level = semantic_map.level(inside.level)
        others = [f for f in semantic_map.furniture if f.level == inside.level]
        move = motion(pieces[inside.container], inside.part, semantic_map.hierarchy, others=others)
        shoulders = _clear_stance_shoulders(semantic_map, inside, move)
        opening = _opening(inside, move)
        for shelf in inside.shelves:
            if shelf.size.height < max(height, grasp_height + arm.palm_height / 2):
                continue
            _, reach = torso_and_reach(shelf.pose.z - level.pose.z, grasp_height, approach, from_above)
            if reach.high > reach.low:
                surfaces.append(ShelfSurface(inside, shelf, level.floor_number, reach, shoulders, opening, outline))
    return surfaces


@dataclass(frozen=True)
class SurfacePoint:
    """A point drawn on a support surface: what a scenario needs (`on:` furniture, `at:` offset) and more."""

    furniture: str
    room: str | None
    floor: int
    at: tuple[float, float]  # from the top's centre, in the furniture's frame (from the shelf's middle, in its frame)
    position: tuple[float, float, float]  # building frame, on the top
    yaw: float  # the object's yaw relative to the furniture (radians)
    inside: str | None = None  # the container's inside the point is in (None: on the furniture's top)
    shelf: int = 0  # which of the inside's shelves


def torso_and_reach(top_above_floor: float, grasp_height: float, approach: float,
                    from_above: bool = False) -> tuple[float, Interval]:
    """The torso lift that brings the shoulder nearest the grasp point, and the horizontal distances from
    the shoulder at which the arm grasps there: out to its stretched reach, in to its folded reach plus
    the straight approach (the pre-grasp lies `approach` nearer the shoulder than the grasp). From above,
    the wrist's point between grasp and pre-grasp stands for the grasp point, and the hand is not reach."""
    arm = PR2.arm
    low, high = arm.torso_travel
    raised = arm.hand + approach / 2 if from_above else 0.0
    wanted = top_above_floor + grasp_height + raised - arm.shoulder_height
    torso = min(max(wanted, low), high)
    dz = abs(wanted - torso) + (approach / 2 if from_above else 0.0)

    def horizontal(distance: float) -> float:
        return math.sqrt(max(distance ** 2 - dz ** 2, 0.0))

    if from_above:
        if wanted - torso - approach / 2 > arm.forearm * math.sin(arm.wrist_flex_limit - math.pi / 2):
            return torso, Interval(0.0, 0.0)  # the hand cannot point down at that height
        return torso, Interval(horizontal(arm.folded_reach - arm.hand), horizontal(arm.reach - arm.hand))
    return torso, Interval(horizontal(arm.folded_reach + approach), horizontal(arm.reach))


def max_step_back() -> float:
    """How far the base may stand back from a place's pose and stay on the free floor the loader checked
    (its rear edge, with the margin, inside PR2.place_clear_floor)."""
    footprint = PR2.footprint
    return PR2.place_clear_floor - footprint.length / 2 - footprint.margin - PR2.place_standoff


def support_surfaces(semantic_map: SemanticMap, grasp_height: float, approach: float,
                     from_above: bool = False, outline: Outline = Outline()) -> list[SupportSurface]:
    """Every support surface of the building with at least one stance (map order); `grasp_height`: where the
    gripper holds the object above its bottom, `approach`: the length of the grasp's straight approach,
    `from_above`: whether the grasp comes from above, `outline`: the object's about its point."""
    surfaces = []
    walls: dict[str, list[Rect]] = {}
    for piece in semantic_map.furniture:
        if not is_support(piece, semantic_map.hierarchy):
            continue
        own = {box.name for box in with_protrusions([piece])}
        level = semantic_map.level(piece.level)
        top_above_floor = piece.pose.z + piece.size.height / 2 - level.pose.z
        if not TOP_HEIGHTS[0] <= top_above_floor <= TOP_HEIGHTS[1]:
            continue
        room = _room_of(semantic_map, piece)
        if room is None:
            continue
        others = [f for f in with_protrusions(semantic_map.furniture) if f.level == piece.level and f is not piece
                  and f.name not in own]
        around = [f for f in semantic_map.furniture if f.level == piece.level]
        if piece.level not in walls:
            walls[piece.level] = [wall.footprint() for wall in level_geometry(semantic_map, piece.level).walls]
        tracks = tuple(track for face in _faces(piece, level.pose.z, around)
                       for interval in _free_stances(face, room, others, walls[piece.level])
                       for track in _shoulder_tracks(face, interval))
        torso, reach = torso_and_reach(top_above_floor, grasp_height, approach, from_above)
        if tracks and reach.high > reach.low:
            reach_out = math.hypot(piece.size.depth, piece.size.width) / 2 + outline.radius
            near = tuple(w for w in walls[piece.level] if w.distance_to(piece.pose.x, piece.pose.y) < reach_out)
            covered = _covering(piece, others)
            surface = SupportSurface(piece, level.floor_number, torso, reach, tracks, near, outline, covered)
            inset = Size(2 * surface.half_extents[0], 2 * surface.half_extents[1], 0.0)
            if not any(box_within(piece.pose, inset, pose, size) for pose, size in covered):
                surfaces.append(surface)
    return surfaces


def _covering(piece: Furniture, others: Sequence[Furniture]) -> tuple[tuple[Pose, Size], ...]:
    """The footprints of the pieces that stand on `piece`'s top or reach through it (the module docstring)."""
    top = piece.pose.z + piece.size.height / 2
    return tuple((other.pose, other.size) for other in others
                 if other.pose.z - other.size.height / 2 <= top + SUPPORT_ABOVE and other.pose.z + other.size.height / 2 > top
                 and boxes_overlap(piece.pose, piece.size, other.pose, other.size))


def _room_of(semantic_map: SemanticMap, piece: Furniture) -> Room | None:
    if piece.room is not None:
        room = semantic_map.entity(piece.room)
        return room if isinstance(room, Room) else None
    return semantic_map.room_at(Pose(piece.pose.x, piece.pose.y, piece.pose.z))


@dataclass(frozen=True)
class _Face:
    """One side of a piece, in the building frame: its midpoint, outward normal, direction along it, half length."""

    middle: np.ndarray
    outward: np.ndarray
    along: np.ndarray
    half_span: float


def _faces(piece: Furniture, floor_z: float, around: Sequence[Furniture]) -> list[_Face]:
    """The piece's four faces, each as far out as the closed drawers and handles in the base's way stand there, of
    the piece and of what stands under or against it (knowledge.places.reaching_out)."""
    pose, size = piece.pose, piece.size
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    faces = []
    for axis, half_depth, half_span in ((np.array((c, s)), size.depth / 2, size.width / 2),  # the piece's x axis
                                        (np.array((-s, c)), size.width / 2, size.depth / 2)):  # and its y axis
        for outward in (axis, -axis):
            side = reaching_out(piece, Side(math.atan2(outward[1], outward[0]), half_span, half_depth), floor_z, around)
            faces.append(_Face(np.array(pose.xy()) + outward * side.half_depth, outward,
                               np.array((-outward[1], outward[0])), half_span))
    return faces


def _free_stances(face: _Face, room: Room, others: Sequence[Furniture], walls: Sequence[Rect]) -> list[Interval]:
    """Offsets along the face (from its middle) where the base can stand: its free floor inside the room, off
    every other piece and off the walls (the room's box reaches to the middle of the walls on its edges, so a face
    beside a wall would otherwise put the base's side into it). Exact: each bound and each obstacle is one interval
    of offsets."""
    corners = box_corners(*clear_floor(tuple(face.middle), tuple(face.outward)))
    allowed = [Interval(-face.half_span, face.half_span)]
    c, s = math.cos(room.pose.yaw), math.sin(room.pose.yaw)
    centre = np.array(room.pose.xy())
    for axis, half in ((np.array((c, s)), room.size.depth / 2), (np.array((-s, c)), room.size.width / 2)):
        projected, step, middle = corners @ axis, float(face.along @ axis), float(centre @ axis)
        allowed = _intersect(allowed, _within(projected.min(), projected.max(), step, middle - half, middle + half))
    obstacles = [box_corners(other.pose, other.size) for other in others]
    obstacles += [box_corners(Pose(*w.centre, 0.0), Size(*w.size, 0.0)) for w in walls]
    for other_corners in obstacles:
        blocked = _blocking(corners, face.along, other_corners)
        if blocked is not None:
            allowed = _subtract(allowed, blocked)
    return allowed


def _within(low: float, high: float, step: float, bound_low: float, bound_high: float) -> list[Interval]:
    """Offsets u with [low, high] + u * step inside [bound_low, bound_high]."""
    if abs(step) < _TOLERANCE:
        inside = low >= bound_low - _TOLERANCE and high <= bound_high + _TOLERANCE
        return [Interval(-math.inf, math.inf)] if inside else []
    ends = sorted(((bound_low - _TOLERANCE - low) / step, (bound_high + _TOLERANCE - high) / step))
    return [Interval(ends[0], ends[1])] if ends[0] <= ends[1] else []


def _blocking(corners: np.ndarray, along: np.ndarray, other_corners: np.ndarray) -> Interval | None:
    """The open interval of offsets at which the moving free floor overlaps the box with `other_corners` (in
    order round it; separating axes, as knowledge.relations.boxes_overlap: touching is not overlapping)."""
    low, high = -math.inf, math.inf
    for edge in (corners[1] - corners[0], corners[3] - corners[0],
                 other_corners[1] - other_corners[0], other_corners[3] - other_corners[0]):
        axis = edge / np.linalg.norm(edge)
        mine, theirs, step = corners @ axis, other_corners @ axis, float(along @ axis)
        gap_low, gap_high = theirs.min() - mine.max() + _TOLERANCE, theirs.max() - mine.min() - _TOLERANCE
        if abs(step) < _TOLERANCE:
            if not gap_low < 0.0 < gap_high:
                return None  # separated on this axis at every offset
            continue
        ends = sorted((gap_low / step, gap_high / step))
        low, high = max(low, ends[0]), min(high, ends[1])
    return Interval(low, high) if low < high else None


def _intersect(intervals: list[Interval], others: list[Interval]) -> list[Interval]:
    result = []
    for a in intervals:
        for b in others:
            low, high = max(a.low, b.low), min(a.high, b.high)
            if low <= high:
                result.append(Interval(low, high))
    return result


def _subtract(intervals: list[Interval], blocked: Interval) -> list[Interval]:
    """`intervals` without the open interval `blocked` (its ends stay allowed)."""
    result = []
    for a in intervals:
        if blocked.high <= a.low or blocked.low >= a.high:
            result.append(a)
            continue
        if blocked.low > a.low:
            result.append(Interval(a.low, blocked.low))
        if blocked.high < a.high:
            result.append(Interval(blocked.high, a.high))
    return result


def _shoulder_tracks(face: _Face, interval: Interval) -> list[ShoulderTrack]:
    """Each arm's shoulder segment while the base stands along `interval` of the face, facing it."""
    forward = -face.outward
    left = np.array((-forward[1], forward[0]))  # the base's y axis
    standing = face.middle + face.outward * PR2.place_standoff
    ends = [standing + face.along * offset for offset in (interval.low, interval.high)]
    tracks = []
    for arm, sign in ARMS.items():
        shoulder = forward * PR2.arm.shoulder_xy[0] + left * PR2.arm.shoulder_xy[1] * sign
        tracks.append(ShoulderTrack(arm, _pair(face.outward), _pair(ends[0]), _pair(ends[1]),
                                    _pair(ends[0] + shoulder), _pair(ends[1] + shoulder)))
    return tracks


def _pair(vector: np.ndarray) -> tuple[float, float]:
    return float(vector[0]), float(vector[1])


def sample_generator(seed: int, index: int) -> np.random.Generator:
    """The generator of sample `index` of a sweep seeded `seed`: independent of every other sample's."""
    return np.random.default_rng(np.random.SeedSequence((seed, index)))


class PlacementSampler:
    """Draws admissible points uniformly by area over a building's support surfaces (objects: with `insides`, the
    shelves inside its containers too; deliveries: the tops)."""

    def __init__(self, semantic_map: SemanticMap, grasp_height: float, approach: float, from_above: bool = False,
                 outline: Outline = Outline(), insides: bool = False, height: float = 0.0):
        self.surfaces = [s for s in support_surfaces(semantic_map, grasp_height, approach, from_above, outline)
                         if s.inset_area > 0]
        if not self.surfaces:
            raise PlacementError(f"{semantic_map.name}: no support furniture (tables, desks, counters, shelves, "
                                 f"cupboards with tops {TOP_HEIGHTS[0]}-{TOP_HEIGHTS[1]} m high) has a face "
                                 f"the robot can stand at")
        shelves = [s for s in shelf_surfaces(semantic_map, grasp_height, approach, height, from_above, outline)
                   if s.inset_area > 0] if insides else []
        self.object_surfaces: list[SupportSurface | ShelfSurface] = [*self.surfaces, *shelves]
        self._weights = _area_weights(self.surfaces)
        self._object_weights = _area_weights(self.object_surfaces)

    def draw(self, rng: np.random.Generator, objects: bool = False) -> SurfacePoint:
        """One admissible point and a uniform yaw for what stands there, its outline on the top (the yaw
        drawn after the point, so that a rule on the outline changes only the draws it rejects); `objects`:
        among the object surfaces (the shelves inside containers too, where the sampler has them)."""
        surfaces, weights = (self.object_surfaces, self._object_weights) if objects else (self.surfaces, self._weights)
        for _ in range(MAX_DRAWS):
            surface = surfaces[int(rng.choice(len(surfaces), p=weights))]
            hx, hy = surface.half_extents
            dx, dy = float(rng.uniform(-hx, hx)), float(rng.uniform(-hy, hy))
            if not surface.admits(dx, dy):
                continue
            yaw = float(rng.uniform(0.0, 2 * math.pi))
            if surface.holds(dx, dy, yaw):
                return surface.point(dx, dy, yaw)
        raise PlacementError(f"no admissible point in {MAX_DRAWS} draws: the robot reaches almost nothing of "
                             f"{', '.join(s.point(0.0, 0.0, 0.0).furniture for s in surfaces)}")

    def surface(self, furniture: str) -> SupportSurface:
        return next(s for s in self.surfaces if s.furniture.name == furniture)


def _area_weights(surfaces: Sequence[SupportSurface | ShelfSurface]) -> np.ndarray:
    areas = np.array([s.inset_area for s in surfaces])
    return areas / areas.sum()


@dataclass(frozen=True)
class PlacementDraw:
    """Sample `index` of a sweep: where the object stands, where the robot starts, where it delivers."""

    index: int
    object: SurfacePoint
    start: Place
    delivery: SurfacePoint


def draw_sample(sampler: PlacementSampler, places: Sequence[Place], seed: int, index: int) -> PlacementDraw:
    """Sample `index`: the object's point, a start place (uniform over `places`), the delivery point."""
    if not places:
        raise PlacementError("the building has no places to start from")
    rng = sample_generator(seed, index)
    point = sampler.draw(rng, objects=True)
    start = places[int(rng.integers(len(places)))]
    return PlacementDraw(index, point, start, sampler.draw(rng))
