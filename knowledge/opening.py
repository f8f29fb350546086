"""Opening a container's door or drawer: the floor its motion takes, where the robot stands to open it, and what
opening and closing cost in time. One rule for every map (the Drake robot's stance uses `open_from` too).

- The motion: the part's joint from closed (its lower limit) to `opening`, by default as far as leaves the opening
  clear: a door to a right angle (square to the front, its free edge out of the opening's way) or its upper limit
  if that is less, a drawer to its upper limit (its tray out); the limits are knowledge.furniture_bodies', the map's
  where it gives them. The Drake robot may open less, as far as its camera needs.
- What stops it (`free_travel`): the part moves no further than its boards and fixtures go before they meet a fixed
  body — a board or fixture of the level's pieces (the other parts closed, their handles: the TUM cupboard9's door21
  swings into drawer7's handle; not its own piece's carcass, which its joint connects it to: the simulation lets it
  pass that, its limits are its stops) — that it clears when closed; each body is an oriented
  box, tested exactly (separating axes) at the joint's values every FREE_STEP of its travel, the first contact found
  to 1/2^FREE_HALVINGS of that by bisection, and the part stops FREE_GAP short of it. The motion goes as far as that
  at most. A part whose handle comes out less than the palm's height (ArmProfile.palm_height) before it stops is
  blocked: not even the hand gets into the gap, so knowledge.insides gives its inside no place; one that comes out
  further is opened as far as it goes, and the Drake robot looks in if its camera sees anything through that. The part's boards and fixtures
  are moved along the motion; its
  sweep is the hull of their footprints over that motion (sampled every SWEEP_STEP of the joint's travel, a hinge's
  arc under-drawn by its sagitta, under 3 mm for a 0.6 m door), an obstacle to the whole robot: its arm and torso
  stand over its base, so a door swinging above the base's top (an oven's, a wall cupboard's) is in the way too.
- The handle: the part's first Handle fixture (its box's middle), else the middle of the door's free edge (the one
  farthest from the hinge line) or of the drawer's front; its path is where the hand holds it along the motion.
- A stance (`open_from`) is a base pose facing the part's front, on the floor of the piece's room, whose outline
  (grown by its margin) is clear of the sweep, of the walls and of every other piece in the base's way (their closed
  parts and fixtures included, knowledge.places.with_protrusions), tried on a grid of half the occupancy grid's
  cells: from the place standoff off the front out to past the sweep, and along the front to past either end of the
  sweep, so that a door swinging towards the robot is opened from beside it. A stance reaches the part where every
  point of the handle's path is within the arm's reach of its shoulder (the torso lifted as far as needed) and no
  nearer than the folded arm; of the two arms, the one with the larger margin. Stances that reach come first, the
  one whose base is nearest the handle first; those that do not follow, the least short first.
- Time (`inspection`): the robot profile's measured figures for the container's kind (RobotProfile.inspection),
  else `derived_inspection`: at the joints' speed limits (the model's), the arm unfolding to the handle (the elbow
  from its limit), the fingers closing, the hand along the handle's path at the slowest arm joint's speed at the
  arm's reach, the fingers opening and the arm folding back; opening first lifts the torso as far as the stance
  needs. Closing takes the same but the torso. A derived figure is an interim one, marked so, until the
  simulation's are measured. The search's cost of a container's inside is its opening and closing time as the
  metres the base would have driven meanwhile (`inspection_cost`), as the elevator's waiting time is.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from knowledge.furniture_bodies import MovingBody, piece_bodies
from knowledge.model import Furniture, Pose, Room
from knowledge.places import in_the_way, with_protrusions
from knowledge.relations import box_corners
from knowledge.robot_profile import PR2, RobotProfile
from knowledge.semantic_map import TypeHierarchy

CLEAR_ANGLE = math.pi / 2  # rad: a door this far open stands square to the front, out of the opening's way
SWEEP_STEP = 0.1  # of the joint's travel between the sampled positions of the motion
FREE_STEP = 0.02  # of the joint's travel between the values a part's boards are tested for contact at
FREE_HALVINGS = 6  # bisections of a step to the first contact
FREE_GAP = 0.005  # m the boards keep from what they would meet (their boxes grown by it), and from the closed contact
_EDGE = 1e-9


@dataclass(frozen=True)
class Motion:
    """A door's or drawer's motion from closed to `opening`: the sampled joint values, the handle's path (map
    frame, one point per value) and the sweep (its footprint's hull, a counter-clockwise polygon)."""

    part: str
    kind: str  # "door" or "drawer"
    values: np.ndarray  # (k,)
    handle_path: np.ndarray  # (k, 3)
    sweep: np.ndarray  # (m, 2)
    outward: np.ndarray  # (2,) the front's outward normal (map frame, unit)
    front: np.ndarray  # (2,) the middle of the part's front face, closed
    free: float  # the joint's value the part comes to before it meets a fixed body (`free_travel`; its limit if none)
    free_gap: float  # m the handle comes out by then

    def blocked(self, robot: RobotProfile = PR2) -> bool:
        """The module docstring's: the handle comes out less than the palm's height before the part stops."""
        return self.free_gap < robot.arm.palm_height


@dataclass(frozen=True)
class Stance:
    """Where the base stands to open a part: its pose (facing the part's front), the arm that holds the handle, and
    how far within the arm's reach the handle's whole path stays (m; negative: that much beyond it)."""

    pose: Pose
    arm: str  # "right" or "left"
    reach_margin: float
    torso_lift: float  # m the torso rises for the path's highest point

    @property
    def reaches(self) -> bool:
        return self.reach_margin >= 0.0


@dataclass(frozen=True)
class InspectionTime:
    """Seconds to open and to close one door or drawer, and where the figures come from."""

    open: float
    close: float
    source: str  # "measured" or "derived"

    @property
    def total(self) -> float:
        return self.open + self.close


def moving_body(piece: Furniture, part: str, others: Sequence[Furniture] = ()) -> MovingBody:
    """The door or drawer `part` of `piece` as built (knowledge.furniture_bodies), its limits resolved."""
    for body in piece_bodies(piece, others).moving:
        if body.name == part:
            return body
    raise KeyError(f"{piece.name} has no door or drawer '{part}'")


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation about the unit `axis`."""
    k = axis / max(float(np.linalg.norm(axis)), 1e-12)
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * cross + (1.0 - math.cos(angle)) * cross @ cross


def moved(points: np.ndarray, body: MovingBody, value: float) -> np.ndarray:
    """Map-frame points of the closed part, with its joint at `value`."""
    joint = body.joint
    if joint.kind == "prismatic":
        return points + value * np.asarray(joint.axis)
    origin = np.asarray(joint.origin)
    return (points - origin) @ _rotation(np.asarray(joint.axis), value).T + origin


def _body_points(body: MovingBody, handle_names: set[str]) -> tuple[np.ndarray, np.ndarray]:
    """(every board corner, the handle point) of the closed part in the map frame; `handle_names`: its fixtures
    that are handles."""
    c, s = math.cos(body.pose.yaw), math.sin(body.pose.yaw)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    origin = np.array([body.pose.x, body.pose.y, body.pose.z])
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    corners = np.concatenate([np.asarray(b.centre) + signs * np.asarray(b.size) / 2 for b in body.boards])
    handles = [b for b in body.boards if b.fixture and b.name in handle_names]
    if handles:
        handle = np.asarray(handles[0].centre)
    else:
        walls = np.concatenate([np.asarray(b.centre) + signs * np.asarray(b.size) / 2
                                for b in body.boards if not b.fixture])
        handle = (walls.min(axis=0) + walls.max(axis=0)) / 2
    handle = rotation @ handle + origin
    if not handles and body.joint.kind == "hinged":  # the free edge's middle: the farthest from the hinge line
        world = corners @ rotation.T + origin
        axis, hinge = np.asarray(body.joint.axis), np.asarray(body.joint.origin)
        lever = world - hinge - np.outer((world - hinge) @ axis, axis)
        free = world[np.linalg.norm(lever, axis=1) >= np.linalg.norm(lever, axis=1).max() - 1e-6]
        handle = free.mean(axis=0)
    return corners @ rotation.T + origin, handle


def convex_hull(points: np.ndarray) -> np.ndarray:
    """The convex hull (counter-clockwise) of planar points (Andrew's monotone chain)."""
    pts = sorted(set(map(tuple, np.round(points, 9))))
    if len(pts) <= 2:
        return np.array(pts)

    def half(sequence: list) -> list:
        chain: list = []
        for p in sequence:
            while len(chain) >= 2 and ((chain[-1][0] - chain[-2][0]) * (p[1] - chain[-2][1])
                                       - (chain[-1][1] - chain[-2][1]) * (p[0] - chain[-2][0])) <= _EDGE:
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def motion(piece: Furniture, part: str, hierarchy: TypeHierarchy, opening: float | None = None,
           others: Sequence[Furniture] = ()) -> Motion:
    """The part's motion from closed to `opening` (rad or m; default: as far as leaves the opening clear), per the
    module docstring."""
    body = moving_body(piece, part, others)
    free = free_travel(piece, body, others)
    if opening is None:
        opening = float(body.joint.upper) if body.kind == "drawer" else min(float(body.joint.upper), CLEAR_ANGLE)
        opening = min(opening, free)
    fixtures = part_fixtures(piece, part)
    handles = {f.name for f in fixtures if hierarchy.any_is_a(f.types, "Handle")}
    joint = body.joint
    lower, upper = float(joint.lower), float(opening)
    steps = max(2, int(math.ceil(abs(upper - lower) / max(abs(float(joint.upper) - lower), 1e-9) / SWEEP_STEP)) + 1)
    values = np.linspace(lower, upper, steps)
    corners, handle = _body_points(body, handles)
    footprints = np.concatenate([moved(corners, body, q)[:, :2] for q in values])
    path = np.array([moved(handle[None, :], body, q)[0] for q in values])
    outward = _outward(body)
    inner = corners @ np.append(outward, 0.0)
    front = corners[inner >= inner.max() - 1e-6][:, :2].mean(axis=0)
    free_gap = float(np.linalg.norm(moved(handle[None, :], body, free)[0] - handle))
    return Motion(part, body.kind, values, path, convex_hull(footprints), outward, front, free, free_gap)


@dataclass(frozen=True)
class _Boxes:
    """Oriented boxes in the map frame: centres (n, 3), rotations (n, 3, 3: columns the box's axes), half extents (n, 3)."""

    centres: np.ndarray
    rotations: np.ndarray
    halves: np.ndarray

    def __len__(self) -> int:
        return len(self.centres)

    def select(self, keep: np.ndarray) -> "_Boxes":
        return _Boxes(self.centres[keep], self.rotations[keep], self.halves[keep])


def _yaw_rotation(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _boxes(frame: Pose, boards: Sequence, grow: float = 0.0) -> _Boxes:
    """The boards (knowledge.furniture_bodies.Board, in `frame`) as map-frame boxes, each grown by `grow`."""
    rotation = _yaw_rotation(frame.yaw)
    origin = np.array([frame.x, frame.y, frame.z])
    centres = np.array([rotation @ np.asarray(b.centre) + origin for b in boards]).reshape(-1, 3)
    halves = np.array([np.asarray(b.size) / 2 + grow for b in boards]).reshape(-1, 3)
    return _Boxes(centres, np.repeat(rotation[None], len(boards), axis=0), halves)


BoardKey = tuple[str, str, str]  # a board of a level: (its piece, its door or drawer, "" for the piece's own, its name)


@functools.lru_cache(maxsize=8)
def _level_boxes(pieces: tuple[Furniture, ...]) -> tuple[_Boxes, tuple[BoardKey, ...]]:
    """Every board and fixture of the pieces (the parts closed) as boxes, with the key of each. A pure function of
    the level's furniture, memoised: each of its parts asks for it."""
    parts, keys = [], []
    for other in pieces:
        built = piece_bodies(other, pieces)
        if built.boards:
            parts.append(_boxes(other.pose, built.boards))
            keys += [(other.name, "", b.name) for b in built.boards]
        for body in built.moving:
            parts.append(_boxes(body.pose, body.boards))
            keys += [(other.name, body.name, b.name) for b in body.boards]
    if not parts:
        return _Boxes(np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 3))), ()
    return _Boxes(*(np.concatenate([getattr(b, f) for b in parts]) for f in ("centres", "rotations", "halves"))), \
        tuple(keys)


def _fixed_boxes(piece: Furniture, part: str, others: Sequence[Furniture]) -> tuple[_Boxes, tuple[BoardKey, ...]]:
    """Every board and fixture of the level's pieces (`others`, `piece` among them or not) that the part can meet,
    with their keys: not its own, nor its own piece's fixed ones (the body its joint connects it to: the simulation
    lets it pass them, the joint's limits being its stops); the other parts closed."""
    pieces = tuple(others) if any(o is piece for o in others) else (piece, *others)
    boxes, keys = _level_boxes(pieces)
    keep = np.array([owner != part and not (owner == "" and whole == piece.name) for whole, owner, _ in keys],
                    dtype=bool).reshape(-1)
    return boxes.select(keep), tuple(k for k, kept in zip(keys, keep) if kept)


def _holding(own: _Boxes, fixed: _Boxes) -> np.ndarray:
    """(len(fixed),) whether each fixed box touches the part's boxes (grown by FREE_GAP) closed."""
    if not len(fixed):
        return np.zeros(0, dtype=bool)
    return np.asarray(_overlap(own, fixed).any(axis=0), dtype=bool)


def holding_boards(piece: Furniture, body: MovingBody, others: Sequence[Furniture] = ()) -> tuple[BoardKey, ...]:
    """The boards of other bodies that the part touches closed (FREE_GAP): they hold it, so it passes them as it
    moves. A map draws neighbours edge to edge or a centimetre into each other (the TUM kitchen's drawer0 is 18 mm
    into the oven and the dishwasher beside it), where a real kitchen leaves a gap to open by. `free_travel` counts
    none of them in the way, and the Drake world lets each of the part's boards pass each of them: one rule."""
    own = _boxes(body.pose, body.boards, FREE_GAP)
    fixed, keys = _fixed_boxes(piece, body.name, others)
    return tuple(key for key, held in zip(keys, _holding(own, fixed)) if held)


def _overlap_pairs(a: _Boxes, b: _Boxes) -> np.ndarray:
    """(n,) whether box k of `a` overlaps box k of `b` (the separating-axis theorem: the 15 axes of two boxes)."""
    ra, rb = a.rotations, b.rotations  # (n, 3, 3): columns the boxes' axes
    crossed = np.cross(ra[:, :, :, None], rb[:, :, None, :], axis=1).reshape(len(a), 3, 9)
    axes = np.concatenate([ra, rb, crossed], axis=2)  # (n, 3, 15)
    radius_a = np.einsum("nja,nj->na", np.abs(np.einsum("nkj,nka->nja", ra, axes)), a.halves)
    radius_b = np.einsum("nja,nj->na", np.abs(np.einsum("nkj,nka->nja", rb, axes)), b.halves)
    distance = np.abs(np.einsum("nk,nka->na", b.centres - a.centres, axes))
    usable = np.linalg.norm(axes, axis=1) > 1e-9
    return ~np.any(usable & (distance >= radius_a + radius_b), axis=1)


def _overlap(a: _Boxes, b: _Boxes) -> np.ndarray:
    """(len(a), len(b)) whether each pair of oriented boxes overlaps."""
    i, j = (grid.ravel() for grid in np.meshgrid(np.arange(len(a)), np.arange(len(b)), indexing="ij"))
    return _overlap_pairs(a.select(i), b.select(j)).reshape(len(a), len(b))


def _moved_boxes(boxes: _Boxes, body: MovingBody, value: float) -> _Boxes:
    """The part's boxes with its joint at `value`."""
    joint = body.joint
    if joint.kind == "prismatic":
        return _Boxes(boxes.centres + value * np.asarray(joint.axis), boxes.rotations, boxes.halves)
    turn = _rotation(np.asarray(joint.axis), value)
    origin = np.asarray(joint.origin)
    return _Boxes((boxes.centres - origin) @ turn.T + origin, turn[None] @ boxes.rotations, boxes.halves)


def free_travel(piece: Furniture, body: MovingBody, others: Sequence[Furniture] = ()) -> float:
    """How far the part's joint goes from closed before its boards meet a fixed body (the module docstring): its
    upper limit where nothing is in the way, the closed value where it cannot move at all."""
    joint = body.joint
    lower, upper = float(joint.lower), float(joint.upper)
    own = _boxes(body.pose, body.boards, FREE_GAP)
    fixed, _ = _fixed_boxes(piece, body.name, others)
    if not len(fixed) or upper <= lower:
        return upper
    reach = float(np.linalg.norm(own.halves, axis=1).max())  # what may come near: within the part's sweep's ball
    pivot = np.asarray(joint.origin) if joint.kind != "prismatic" else own.centres.mean(axis=0)
    span = float(np.linalg.norm(own.centres - pivot, axis=1).max()) + reach
    if joint.kind == "prismatic":
        span += upper - lower
    near = np.linalg.norm(fixed.centres - pivot, axis=1) - np.linalg.norm(fixed.halves, axis=1) < span
    fixed = fixed.select(near)
    fixed = fixed.select(~_holding(own, fixed))  # what touches it closed holds it (holding_boards)
    if not len(fixed):
        return upper

    fixed_radius = np.linalg.norm(fixed.halves, axis=1)
    own_radius = np.linalg.norm(own.halves, axis=1)

    def hitting(values: np.ndarray) -> np.ndarray:
        """(len(values),) whether the part at each value overlaps a fixed body (bounding spheres first)."""
        at_values = [_moved_boxes(own, body, float(q)) for q in values]
        centres = np.stack([m.centres for m in at_values])  # (k, own, 3)
        distance = np.linalg.norm(centres[:, :, None, :] - fixed.centres[None, None, :, :], axis=-1)
        k, i, j = np.nonzero(distance < own_radius[None, :, None] + fixed_radius[None, None, :])
        result = np.zeros(len(values), dtype=bool)
        if len(k):
            rotations = np.stack([m.rotations for m in at_values])
            pairs = _overlap_pairs(_Boxes(centres[k, i], rotations[k, i], own.halves[i]), fixed.select(j))
            result[np.unique(k[pairs])] = True
        return result

    step = (upper - lower) * FREE_STEP
    values = np.append(np.arange(lower + step, upper, step), upper)
    hit = hitting(values)
    if not hit.any():
        return upper
    first = int(np.argmax(hit))
    low, high = (float(values[first - 1]) if first else lower), float(values[first])
    for _ in range(FREE_HALVINGS):
        middle = (low + high) / 2
        low, high = (low, middle) if hitting(np.array([middle]))[0] else (middle, high)
    return low


def part_fixtures(piece: Furniture, part: str) -> tuple:
    """The fixtures on a door or drawer (a drawer that moves itself: its piece's)."""
    return piece.fixtures if piece.joint is not None else next(p.fixtures for p in piece.parts if p.name == part)


def holdable(piece: Furniture, part: str) -> bool:
    """Whether the part has something a hand holds: a fixture that is no front panel (a Door), a handle or a knob (the
    Drake robot's rule, executive/drake/handles.py); a part with none is opened by no robot here."""
    return any("Door" not in fixture.types for fixture in part_fixtures(piece, part))


def _outward(body: MovingBody) -> np.ndarray:
    """The front's outward normal in the plane: a drawer's axis; a door's free edge's way out (the hinge axis crossed
    with the lever from the hinge to the door's middle), the way knowledge.furniture_bodies faces its front."""
    joint = body.joint
    if joint.kind == "prismatic":
        normal = np.asarray(joint.axis, dtype=float)
    else:
        lever = np.array([body.pose.x, body.pose.y, body.pose.z]) - np.asarray(joint.origin)
        normal = np.cross(np.asarray(joint.axis), lever)
    planar = normal[:2]
    length = float(np.linalg.norm(planar))
    if length < 1e-9:  # a lid opening upwards: the front is the side nearest the handle, seen from above
        return np.array([math.cos(body.pose.yaw), math.sin(body.pose.yaw)])
    return planar / length


def _polygon_hits_boxes(polygon: np.ndarray, poses: np.ndarray, half: tuple[float, float]) -> np.ndarray:
    """(n,) whether each of n rectangles (centre x, y, yaw; half extents `half`) overlaps the convex `polygon`
    (separating axes: the rectangle's two and the polygon's edge normals)."""
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    hit = np.ones(len(poses), dtype=bool)
    relative = polygon[None, :, :] - poses[:, None, :2]  # (n, m, 2)
    for ux, uy, extent in ((c, s, half[0]), (-s, c, half[1])):
        projection = relative[..., 0] * ux[:, None] + relative[..., 1] * uy[:, None]
        hit &= (projection.min(axis=1) < extent) & (projection.max(axis=1) > -extent)
    edges = np.roll(polygon, -1, axis=0) - polygon
    for ex, ey in edges:
        nx, ny = ey, -ex
        length = math.hypot(nx, ny)
        if length < 1e-12:
            continue
        nx, ny = nx / length, ny / length
        own = polygon @ np.array([nx, ny])
        centre = poses[:, 0] * nx + poses[:, 1] * ny
        radius = half[0] * np.abs(c * nx + s * ny) + half[1] * np.abs(-s * nx + c * ny)
        hit &= (centre - radius < own.max()) & (centre + radius > own.min())
    return hit


def _boxes_hit(poses: np.ndarray, half: tuple[float, float], box: Furniture) -> np.ndarray:
    return _polygon_hits_boxes(box_corners(box.pose, box.size), poses, half)


def open_from(move: Motion, room: Room, furniture: Sequence[Furniture], floor_z: float,
              robot: RobotProfile = PR2) -> list[Stance]:
    """Stances to make `move` from (the module docstring), best first; empty where none is clear. `furniture`: the
    pieces on the level (the part's piece among them), obstacles where they are in the base's way."""
    fp = robot.footprint
    half = (fp.length / 2 + fp.margin, fp.width / 2 + fp.margin)
    n = move.outward
    t = np.array([n[1], -n[0]])
    step = robot.grid_resolution / 2
    sweep_out = float(((move.sweep - move.front) @ n).max())
    sweep_along = (move.sweep - move.front) @ t
    depths = np.arange(robot.place_standoff, robot.place_standoff + max(sweep_out, 0.0) + 2 * half[0] + step, step)
    alongs = np.arange(sweep_along.min() - 2 * half[1] - step, sweep_along.max() + 2 * half[1] + 2 * step, step)
    d, a = (grid.ravel() for grid in np.meshgrid(depths, alongs, indexing="ij"))
    xy = move.front + d[:, None] * n + a[:, None] * t
    yaw = math.atan2(-n[1], -n[0])
    poses = np.column_stack([xy, np.full(len(xy), yaw)])
    free = ~_polygon_hits_boxes(move.sweep, poses, half) & _within(xy, yaw, half, room)
    for other in with_protrusions(furniture):
        if in_the_way(other, floor_z, fp.height):
            free &= ~_boxes_hit(poses, half, other)
    if not free.any():
        return []
    poses, xy = poses[free], xy[free]
    margins, arms, lifts = _reach(poses, move.handle_path, robot, floor_z)
    reaching = margins >= 0
    nearest = np.hypot(*(xy - move.handle_path[0, :2]).T)
    order = np.lexsort((np.where(reaching, nearest, -margins), ~reaching))
    return [Stance(Pose(float(poses[i, 0]), float(poses[i, 1]), floor_z, yaw), arms[i], float(margins[i]),
                   float(lifts[i])) for i in order]


def _within(xy: np.ndarray, yaw: float, half: tuple[float, float], room: Room) -> np.ndarray:
    """(n,) whether the rectangles (centres `xy`, heading `yaw`, half extents `half`) lie inside the room's box."""
    c, s = math.cos(yaw), math.sin(yaw)
    corners = np.array([[sx * half[0], sy * half[1]] for sx in (-1, 1) for sy in (-1, 1)]) @ np.array([[c, s], [-s, c]])
    points = xy[:, None, :] + corners[None, :, :] - np.array(room.pose.xy())
    rc, rs = math.cos(room.pose.yaw), math.sin(room.pose.yaw)
    u = points[..., 0] * rc + points[..., 1] * rs
    v = -points[..., 0] * rs + points[..., 1] * rc
    return np.all((np.abs(u) <= room.size.depth / 2 + 1e-6) & (np.abs(v) <= room.size.width / 2 + 1e-6), axis=1)


def _reach(poses: np.ndarray, path: np.ndarray, robot: RobotProfile,
           floor_z: float) -> tuple[np.ndarray, list[str], np.ndarray]:
    """Per base pose: the margin by which the handle's path stays within the better arm's reach (the torso as high
    as needed, within its travel), that arm, and the torso lift for the path's highest point."""
    arm = robot.arm
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    best = np.full(len(poses), -np.inf)
    lifts = np.zeros(len(poses))
    names = ["right"] * len(poses)
    for name, (sx, sy) in (("right", arm.shoulder_xy), ("left", (arm.shoulder_xy[0], -arm.shoulder_xy[1]))):
        shoulder = poses[:, :2] + np.column_stack([c * sx - s * sy, s * sx + c * sy])
        horizontal = np.hypot(path[None, :, 0] - shoulder[:, None, 0], path[None, :, 1] - shoulder[:, None, 1])
        height = path[None, :, 2] - floor_z
        # the torso lifts the shoulder by up to its travel: as high as the highest point needs, within it
        needed = height.max(axis=1) - arm.shoulder_height - np.sqrt(np.maximum(arm.reach ** 2 - horizontal.max(axis=1) ** 2,
                                                                               0.0))
        lift = np.clip(needed, arm.torso_travel[0], arm.torso_travel[1])
        distance = np.hypot(horizontal, height - (arm.shoulder_height + lift)[:, None])
        margin = np.minimum(arm.reach - distance.max(axis=1), distance.min(axis=1) - arm.folded_reach)
        better = margin > best
        best = np.where(better, margin, best)
        lifts = np.where(better, lift, lifts)
        names = [name if b else old for b, old in zip(better, names)]
    return best, names, lifts


def derived_inspection(move: Motion, stance: Stance | None, robot: RobotProfile = PR2) -> InspectionTime:
    """Open and close times at the joints' speed limits (the module docstring): an interim figure, marked derived."""
    arm = robot.arm
    unfold = arm.elbow_flex_limit / arm.elbow_flex_speed
    fingers = arm.finger_travel / arm.finger_speed
    path = float(np.linalg.norm(np.diff(move.handle_path, axis=0), axis=1).sum())
    along = path / (arm.slowest_joint_speed * arm.reach)
    torso = (stance.torso_lift if stance is not None else 0.0) / arm.torso_speed
    close = 2 * unfold + 2 * fingers + along
    return InspectionTime(close + torso, close, "derived")


def inspection(piece: Furniture, move: Motion, stance: Stance | None, hierarchy: TypeHierarchy,
               robot: RobotProfile = PR2) -> InspectionTime:
    """The measured times for the piece's kind and the part's (RobotProfile.inspection), else the derived ones."""
    measured = [(cls, kind) for cls, kind in robot.inspection.measured
                if kind == move.kind and hierarchy.any_is_a(piece.types, cls)]
    if not measured:
        return derived_inspection(move, stance, robot)
    cls, kind = max(measured, key=lambda key: (len(hierarchy.ancestors.get(key[0], ())), key[0]))
    opening, closing = robot.inspection.measured[(cls, kind)]
    return InspectionTime(opening, closing, "measured")


def inspection_cost(time: InspectionTime, robot: RobotProfile = PR2) -> float:
    """The search cost of opening and closing (metres): the seconds as the metres the base would have driven."""
    return time.total * robot.base_speed
