"""Where the robot's base fits on a floor, and A* over its positions and headings.

The grid is rasterised from the same walls the simulation builds (knowledge.building_geometry) and
from the furniture boxes. The PR2 base is holonomic (its joints are x, y and theta) and square, so
the planner's configuration space is the oriented footprint (`PR2.footprint`, margin included; or
a larger outline while an arm holds something out beyond the base):

- Headings come in classes `Footprint.heading_step` apart. The footprint looks the same after a turn
  by its symmetry (a quarter turn for the square base), so heading h and h + symmetry share one C-space.
  For each class, every convex obstacle (a wall's footprint, a furniture box, the level's outline)
  is grown by the footprint at that heading plus the margin — their Minkowski sum, an exact convex
  polygon written as half-planes (the margin's disc as its circumscribed polygon) — and painted at
  cell centres. Nothing is rounded to cells before the sum, so no rasterisation eats the clearance of
  a narrow door: a door leaving a free band of at least one cell holds a row of free cell centres
  (`Footprint.min_passage`).
- Where the circumscribed circle plus the margin is free ("turnable" cells) the base turns freely.
  Elsewhere it turns one class at a time where both classes are free: between them the footprint
  stays within both outlines plus the arc its corners bulge by, which the heading step keeps inside
  the margin. It translates at a fixed heading.
- Furniture counts where the base can run into it: a box that starts above the base's top (a call
  panel on the wall, an overhanging board) is no obstacle to it, as in the simulation; so do the closed
  doors, drawers and handles that stand out of a piece's box (knowledge.places.with_protrusions).
- Where a level has Hallway rooms, cells outside every room and shaft are blocked: the robot never
  plans around the building's outside. Imported maps (KnowRob's eng2) often model the offices but
  not the corridors between them; on a level without Hallway rooms the free space between rooms is
  taken to be corridor, inside the level's outline.

A* over cells x headings in Python would be slow, so a turnable cell is one state whatever the
heading (no turn there costs or forbids anything) and only cells near obstacles carry one state per
heading: the search space is barely larger than the plain grid's. Arriving in a tight spot at a
heading costs the turn the robot still has to make to the goal's heading, so the search prefers to
turn in the open and pass doors already facing the way it will arrive. Its heuristic is a distance
on a coarse grid that knows the walls (see `_heuristic`). The path is then shortened
by line of sight within each stretch at one heading, so that its length is close to what the robot
really drives (the grid path-cost option uses `path_length`). Everything a level's plans share (the
C-space, the search tables, the connected regions, finished searches) is computed once per grid.
"""
from __future__ import annotations

import heapq
import logging
import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from knowledge.building_geometry import HALLWAY_TYPES, Rect, furniture_corners, level_geometry, room_rect
from knowledge.places import in_the_way, with_protrusions
from knowledge.robot_profile import PR2, Footprint, RobotProfile
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

ROOM_MARGIN = 0.3  # room boxes of imported maps leave small gaps between neighbours
SNAP_RADIUS = 0.6  # a start or goal just inside an obstacle's grown zone snaps to a free state this near
OUTSIDE_MARGIN = 1.0  # m of grid beyond the level's bounds
DISC_FACETS = 16  # the margin's and the turning circle's discs as circumscribed 16-gons (2 % wider)
COARSE_CELLS = 5  # cells across a cell of the heuristic's coarse grid
HEURISTICS_KEPT = 8  # the heuristics of this many goals stay cached
UNREACHABLE = 1.0e9  # heuristic (cells) where the coarse grid finds no way
HEURISTIC_WEIGHT = 1.2  # measured on the default building: 10x fewer states, paths at most 5 % (mean 0.01 %) longer

_SQRT2 = math.sqrt(2.0)
_STRAIGHT, _DIAGONAL = 1000, 1414  # search costs of a step to a side and a diagonal neighbour
_TWO_PI = 2.0 * math.pi
_EPSILON = 1e-6
XY = tuple[float, float]


class PlanningError(ValueError):
    """A start or goal the planner cannot use (outside the grid)."""


@dataclass(frozen=True)
class BasePath:
    """Base poses (x, y, yaw) from start to goal.

    Between two consecutive poses the base either translates at a fixed yaw or turns on the spot.
    Yaws are continuous from the start's (never wrapped), so a turn's sign is its direction.
    """

    poses: tuple[tuple[float, float, float], ...]

    def points(self) -> list[XY]:
        """The positions the base passes, without the repeats of turns on the spot."""
        points = [self.poses[0][:2]]
        for x, y, _ in self.poses[1:]:
            if (x, y) != points[-1]:
                points.append((x, y))
        return points

    @property
    def length(self) -> float:
        """Metres driven (turns on the spot add nothing)."""
        points = self.points()
        return float(sum(math.dist(a, b) for a, b in zip(points, points[1:])))


@dataclass(frozen=True)
class _Endpoint:
    """A start or goal resolved to search states: (cell, slot) where slot is a heading or ANY."""

    states: tuple[tuple[int, int], ...]
    snapped: bool  # the pose itself is in an obstacle's grown zone; the states are at a nearby cell


@dataclass
class OccupancyGrid:
    """Cell (row i, column j) covers x in [x0 + j*res, x0 + (j+1)*res), y likewise with i.

    `free[k]` says where the base's centre may stand at heading class k (heading k * heading_step,
    modulo the footprint's symmetry); `turnable` where it may turn freely.
    """

    level: str
    origin: XY
    resolution: float
    occupied: np.ndarray  # bool [rows, cols]: cell centres inside walls, furniture, outside the building
    free: np.ndarray  # bool [classes, rows, cols]
    turnable: np.ndarray  # bool [rows, cols]
    heading_step: float
    turn_cost: float  # metres of driving that turning by one heading step is worth (their durations)
    margin: float = 0.0  # the footprint's margin (Footprint.margin): how far into it a goal may lie (see plan)
    _cache: dict = field(default_factory=dict, repr=False)
    _components: np.ndarray | None = field(default=None, repr=False)
    _tables: tuple | None = field(default=None, repr=False)
    _coarse: tuple | None = field(default=None, repr=False)
    _heuristics: dict = field(default_factory=dict, repr=False)

    @classmethod
    def from_map(cls, semantic_map: SemanticMap, level_name: str, robot: RobotProfile = PR2,
                 footprint: Footprint | None = None) -> "OccupancyGrid":
        """The grid of one level for `footprint` (the robot's bare base by default)."""
        footprint = robot.footprint if footprint is None else footprint
        geometry = level_geometry(semantic_map, level_name)
        resolution = robot.grid_resolution
        b = geometry.bounds
        x0, y0 = b.x_min - OUTSIDE_MARGIN, b.y_min - OUTSIDE_MARGIN
        cols = int(math.ceil((b.x_max + OUTSIDE_MARGIN - x0) / resolution))
        rows = int(math.ceil((b.y_max + OUTSIDE_MARGIN - y0) / resolution))
        painter = _Painter((x0, y0), resolution, (rows, cols))
        rooms = semantic_map.rooms_on(level_name)
        obstacles = [_rect_polygon(wall.footprint()) for wall in geometry.walls]
        floor_z = semantic_map.level(level_name).pose.z
        obstacles += [np.array(furniture_corners(item)) for item in with_protrusions(semantic_map.furniture)
                      if item.level == level_name and in_the_way(item, floor_z, footprint.height)]
        inside = np.zeros((rows, cols), dtype=bool)
        if any(t in HALLWAY_TYPES for room in rooms for t in room.types):
            for rect in [room_rect(room) for room in rooms]:
                painter.grown(inside, _rect_polygon(rect), ROOM_MARGIN)
            for shaft in geometry.shafts:
                painter.grown(inside, _rect_polygon(shaft), 0.0)
        else:
            inside[:] = True
            for (ax, ay), (bx, by) in Rect(b.x_min, b.y_min, b.x_max, b.y_max).edges():
                edge = Rect(min(ax, bx), min(ay, by), max(ax, bx), max(ay, by))
                obstacles.append(_rect_polygon(edge, resolution))
        inside[[0, -1], :] = inside[:, [0, -1]] = False  # a free cell's neighbours are always on the grid
        occupied = ~inside
        for polygon in obstacles:  # grown by half a cell so that every thin wall marks a row of cells
            painter.grown(occupied, polygon, resolution / 2)
        step = footprint.heading_step
        classes = int(round(footprint.symmetry / step))
        free = np.empty((classes, rows, cols), dtype=bool)
        for k in range(classes):
            c, s = math.cos(k * step), math.sin(k * step)
            # the outline at p hits obstacle O where p is in O + (-outline): reflected through the base's centre
            reflected = -np.array(footprint.corners()) @ np.array([[c, s], [-s, c]])
            blocked = np.zeros((rows, cols), dtype=bool)
            for polygon in obstacles:
                painter.grown(blocked, polygon, footprint.margin, reflected)
            free[k] = inside & ~blocked
        swept = np.zeros((rows, cols), dtype=bool)
        for polygon in obstacles:
            painter.grown(swept, polygon, footprint.circumscribed_radius + footprint.margin)
        turnable = free.all(axis=0) & ~swept
        turn_cost = robot.base_speed / robot.base_turn_rate * step
        LOG.debug("grid %s: %dx%d cells x %d headings, %.0f%% free, %.0f%% turnable", level_name, rows, cols,
                  classes, 100 * free.any(axis=0).mean(), 100 * turnable.mean())
        return cls(level_name, (x0, y0), resolution, occupied, free, turnable, step, turn_cost, footprint.margin)

    # --- coordinates ----------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return self.turnable.shape

    @property
    def classes(self) -> int:
        return self.free.shape[0]

    @property
    def headings(self) -> int:
        """Headings in a full turn (the classes repeat every symmetry)."""
        return int(round(_TWO_PI / self.heading_step))

    def cell(self, xy: XY) -> tuple[int, int]:
        j = int(math.floor((xy[0] - self.origin[0]) / self.resolution))
        i = int(math.floor((xy[1] - self.origin[1]) / self.resolution))
        return i, j

    def point(self, cell: tuple[int, int]) -> XY:
        i, j = cell
        return (self.origin[0] + (j + 0.5) * self.resolution, self.origin[1] + (i + 0.5) * self.resolution)

    def in_bounds(self, cell: tuple[int, int]) -> bool:
        return 0 <= cell[0] < self.shape[0] and 0 <= cell[1] < self.shape[1]

    def is_free(self, xy: XY, yaw: float | None = None) -> bool:
        """Whether the base can stand at xy: at some heading, or at `yaw` (between two checked
        headings: at both, which then holds every heading between them)."""
        c = self.cell(xy)
        if not self.in_bounds(c):
            return False
        if yaw is None:
            return bool(self.free[:, c[0], c[1]].any())
        return all(self.free[h % self.classes][c] for h in self._headings_around(yaw))

    def nearest_free(self, xy: XY, region: Rect, yaw: float | None = None) -> XY | None:
        """Where the base can stand nearest `xy` within `region` (a room's box): the centre of the nearest cell
        free at some heading (at `yaw`, if given) in the largest connected free area inside the region (a pocket
        walled in by furniture does not count); None where the region holds no such cell.

        Path costs start and end here when a pose itself is taken (a robot pose inside a fridge's box, the
        centre of a room full of desks): the nearest free floor of the same room, however far, not of the
        room next door; so does a mission's start or delivery at a map's place that overlaps furniture."""
        (i0, j0), (i1, j1) = self.cell((region.x_min, region.y_min)), self.cell((region.x_max, region.y_max))
        i0, j0 = max(i0, 0), max(j0, 0)
        i1, j1 = min(i1 + 1, self.shape[0]), min(j1 + 1, self.shape[1])
        labels = self.components()[:, i0:i1, j0:j1]
        found = labels[labels >= 0]
        if found.size == 0:
            return None
        values, counts = np.unique(found, return_counts=True)
        largest = labels == values[int(np.argmax(counts))]
        if yaw is None:
            cells = np.argwhere(largest.any(axis=0)) + [i0, j0]
        else:
            cells = np.argwhere(largest[[h % self.classes for h in self._headings_around(yaw)]].all(axis=0)) + [i0, j0]
        centres = np.stack([self.origin[0] + (cells[:, 1] + 0.5) * self.resolution,
                            self.origin[1] + (cells[:, 0] + 0.5) * self.resolution], axis=1)
        inside = ((centres[:, 0] >= region.x_min) & (centres[:, 0] <= region.x_max)
                  & (centres[:, 1] >= region.y_min) & (centres[:, 1] <= region.y_max))
        if not inside.any():
            return None
        centres = centres[inside]
        best = int(np.argmin(np.hypot(centres[:, 0] - xy[0], centres[:, 1] - xy[1])))
        return (float(centres[best, 0]), float(centres[best, 1]))

    def _headings_around(self, yaw: float) -> list[int]:
        """The checked heading at `yaw`, or the two either side of it, nearest first."""
        f = (yaw % _TWO_PI) / self.heading_step
        below = int(math.floor(f))
        frac = f - below
        if frac < _EPSILON or frac > 1 - _EPSILON:
            return [int(round(f)) % self.headings]
        near, far = (below, below + 1) if frac < 0.5 else (below + 1, below)
        return [near % self.headings, far % self.headings]

    # --- planning -------------------------------------------------------------------------
    def plan(self, start_xy: XY, goal_xy: XY, start_yaw: float | None = None,
             goal_yaw: float | None = None) -> BasePath | None:
        """A collision-free path of the base, or None when there is none.

        Without `start_yaw` the base may leave at any heading (path costs); without `goal_yaw` it may
        arrive at any. A goal whose yaw there is no room to turn to at the goal is reached by turning
        where there is room and translating in. A goal where the base does not fit is snapped to the
        nearest state within SNAP_RADIUS where it does; the path drives the last bit to the goal itself
        only where that is within the footprint's margin (plus a cell, the grid's rounding), and else ends
        at that state: a map's place that overlaps a chair is looked from beside the chair instead of
        pushing the base into it.
        """
        start = self._endpoint(start_xy, start_yaw, "start")
        goal = self._endpoint(goal_xy, goal_yaw, "goal")
        if not self._connected(start, goal):
            return None  # different islands of free space: no need to search the whole grid
        preferred = None if goal_yaw is None and start_yaw is None else \
            self._headings_around(goal_yaw if goal_yaw is not None else start_yaw)[0]
        key = (start.states, goal.states, preferred)
        if key not in self._cache:
            self._cache[key] = self._astar(start.states, set(goal.states), preferred)
        states = self._cache[key]
        if states is None:
            return None
        return self._compile(states, start_xy, start_yaw, start.snapped, goal_xy, goal_yaw, goal.snapped)

    def path_length(self, start_xy: XY, goal_xy: XY) -> float | None:
        """Length in metres of the planned path, or None when the goal cannot be reached."""
        path = self.plan(start_xy, goal_xy)
        return None if path is None else path.length

    def reachable(self, start_xy: XY, goal_xy: XY, start_yaw: float | None = None,
                  goal_yaw: float | None = None) -> bool:
        """Whether a path exists, without planning it (one labelling of the grid serves every query)."""
        return self._connected(self._endpoint(start_xy, start_yaw, "start"),
                               self._endpoint(goal_xy, goal_yaw, "goal"))

    def segment_free(self, a: XY, b: XY, yaw: float) -> bool:
        """True when the base translates from a to b at heading `yaw` without touching anything."""
        n = max(2, int(math.ceil(math.dist(a, b) / (self.resolution * 0.5))) + 1)
        j = np.floor((np.linspace(a[0], b[0], n) - self.origin[0]) / self.resolution).astype(int)
        i = np.floor((np.linspace(a[1], b[1], n) - self.origin[1]) / self.resolution).astype(int)
        rows, cols = self.shape
        if (i < 0).any() or (j < 0).any() or (i >= rows).any() or (j >= cols).any():
            return False
        free = np.ones(n, dtype=bool)
        for h in self._headings_around(yaw):
            free &= self.free[h % self.classes][i, j]
        return bool(free.all())

    def _endpoint(self, xy: XY, yaw: float | None, what: str) -> _Endpoint:
        """The states a pose stands for: its cell (ANY where turnable), or the nearest cell within
        SNAP_RADIUS where the base fits at that yaw (at any yaw when None)."""
        c = self.cell(xy)
        if not self.in_bounds(c):
            raise PlanningError(f"{what} ({xy[0]:.2f}, {xy[1]:.2f}) is outside the grid of level '{self.level}'")
        headings = list(range(self.headings)) if yaw is None else self._headings_around(yaw)
        states = self._states_at(c, headings)
        if states:
            return _Endpoint(states, False)
        r = int(math.ceil(SNAP_RADIUS / self.resolution))
        i0, j0 = max(0, c[0] - r), max(0, c[1] - r)
        window = (slice(i0, c[0] + r + 1), slice(j0, c[1] + r + 1))
        classes = sorted({h % self.classes for h in headings})
        fits = self.turnable[window] | self.free[:, window[0], window[1]][classes].any(axis=0)
        cells = np.argwhere(fits) + [i0, j0]
        if len(cells) == 0:
            return _Endpoint((), True)
        distance = np.hypot(cells[:, 0] - c[0], cells[:, 1] - c[1])
        best = int(np.argmin(distance))
        if distance[best] * self.resolution > SNAP_RADIUS:
            return _Endpoint((), True)
        return _Endpoint(self._states_at((int(cells[best][0]), int(cells[best][1])), headings), True)

    def _states_at(self, cell: tuple[int, int], headings: Sequence[int]) -> tuple[tuple[int, int], ...]:
        flat = cell[0] * self.shape[1] + cell[1]
        if self.turnable[cell]:
            return ((flat, self.headings),)  # slot `headings` is ANY: every heading, turning freely
        return tuple((flat, h) for h in headings if self.free[h % self.classes][cell])

    def _connected(self, start: _Endpoint, goal: _Endpoint) -> bool:
        if not start.states or not goal.states:
            return False
        labels = self.components().reshape(self.classes, -1)
        return bool({labels[self._class_of(slot), cell] for cell, slot in start.states}
                    & {labels[self._class_of(slot), cell] for cell, slot in goal.states})

    def _class_of(self, slot: int) -> int:
        """The C-space class of a search slot (a turnable cell's ANY slot is free in all: class 0)."""
        return 0 if slot == self.headings else slot % self.classes

    def components(self) -> np.ndarray:
        """Label of each free (class, cell)'s connected region; -1 where blocked.

        Regions join across cells of one class (without corner cutting, 8-connected free space
        connects exactly where 4-connected space does, so runs of free cells in adjacent rows are
        joined) and across adjacent classes at a cell where both are free (a turn), cyclically.
        """
        if self._components is None:
            self._components = _label(self.free)
        return self._components

    # --- search ---------------------------------------------------------------------------
    def _search_tables(self) -> tuple[list[bool], list[int], dict[int, list[int]], list[tuple[int, int, int, int]]]:
        """Flat per-cell lists for A*: turnable, the bit mask of free classes, the headings of each mask,
        and the moves to the 8 neighbours (offset, offsets of the two cells a diagonal passes, cost)."""
        if self._tables is None:
            bits = np.zeros(self.shape, dtype=np.int64)
            for k in range(self.classes):
                bits |= self.free[k].astype(np.int64) << k
            headings_of = _HeadingsOf(self.headings, self.classes)
            cols = self.shape[1]
            moves = [(di * cols + dj, di * cols if dj else 0, dj if di else 0, step)
                     for di, dj, step in ((-1, 0, _STRAIGHT), (1, 0, _STRAIGHT), (0, -1, _STRAIGHT), (0, 1, _STRAIGHT),
                                          (-1, -1, _DIAGONAL), (-1, 1, _DIAGONAL), (1, -1, _DIAGONAL),
                                          (1, 1, _DIAGONAL))]
            self._tables = (self.turnable.ravel().tolist(), bits.ravel().tolist(), headings_of, moves)
        return self._tables

    def _astar(self, starts: Sequence[tuple[int, int]], goals: set[tuple[int, int]],
               preferred: int | None) -> list[tuple[int, int]] | None:
        """States (cell, slot) from one of `starts` to one of `goals`.

        A state is cell * slots + slot; slot `headings` (ANY) stands for every heading of a turnable
        cell. Costs are integers (_STRAIGHT per cell), so that equal costs are equal: of the many
        equally short paths on a grid, ties go to the deepest state and A* follows one of them.
        Stale heap entries are skipped rather than deleted.
        """
        turnable, bits, headings_of, moves = self._search_tables()
        n_headings, classes = self.headings, self.classes
        slots = n_headings + 1
        any_slot = n_headings
        turn = int(round(self.turn_cost / self.resolution * _STRAIGHT))
        arrival = [0] * n_headings  # the turn still to come after arriving in a tight spot at heading h
        if preferred is not None:
            arrival = [turn * min((h - preferred) % n_headings, (preferred - h) % n_headings)
                       for h in range(n_headings)]
        h = self._heuristic(next(iter(goals))[0])
        goal_ids = {cell * slots + slot for cell, slot in goals}
        cost: dict[int, int] = {}
        parent: dict[int, int] = {}
        heap = []
        for cell, slot in starts:
            state = cell * slots + slot
            cost[state], parent[state] = 0, -1
            heap.append((h[cell], 0, state))
        heapq.heapify(heap)
        push, pop, inf = heapq.heappush, heapq.heappop, math.inf
        found = -1
        while heap:
            _, back, state = pop(heap)
            g = -back
            if g > cost[state]:
                continue
            if state in goal_ids:
                found = state
                break
            c, slot = divmod(state, slots)
            if slot == any_slot:
                for offset, corner_a, corner_b, step in moves:
                    n = c + offset
                    if turnable[n]:
                        if corner_a and not (turnable[c + corner_a] and turnable[c + corner_b]):
                            continue
                        nxt, new = n * slots + any_slot, g + step
                        if new < cost.get(nxt, inf):
                            cost[nxt], parent[nxt] = new, state
                            push(heap, (new + h[n], -new, nxt))
                        continue
                    mask = bits[n]
                    if corner_a:
                        mask &= bits[c + corner_a] & bits[c + corner_b]
                    for heading in headings_of[mask]:
                        nxt, new = n * slots + heading, g + step + arrival[heading]
                        if new < cost.get(nxt, inf):
                            cost[nxt], parent[nxt] = new, state
                            push(heap, (new + h[n], -new, nxt))
                continue
            bit = 1 << (slot % classes)
            for offset, corner_a, corner_b, step in moves:
                n = c + offset
                if corner_a and not (bits[c + corner_a] & bits[c + corner_b] & bit):
                    continue
                if turnable[n]:
                    nxt = n * slots + any_slot
                elif bits[n] & bit:
                    nxt = n * slots + slot
                else:
                    continue
                new = g + step
                if new < cost.get(nxt, inf):
                    cost[nxt], parent[nxt] = new, state
                    push(heap, (new + h[n], -new, nxt))
            for heading in ((slot + 1) % n_headings, (slot - 1) % n_headings):
                if bits[c] >> (heading % classes) & 1:
                    nxt, new = c * slots + heading, g + turn
                    if new < cost.get(nxt, inf):
                        cost[nxt], parent[nxt] = new, state
                        push(heap, (new + h[c], -new, nxt))
        if found < 0:
            return None
        states = []
        while found != -1:
            states.append(divmod(found, slots))
            found = parent[found]
        return states[::-1]

    def _heuristic(self, goal: int) -> list[int]:
        """An estimate (in the search's integer costs) of the distance from each cell to `goal`: the
        larger of the octile distance and the distance on a coarse grid that knows the walls,
        interpolated between coarse cell centres.

        The coarse grid's cells are COARSE_CELLS fine cells across, narrower than any obstacle's grown
        band (the footprint's width plus the margins), so its free cells cannot join the two sides of a
        wall: its distances go round walls through the doors, which leads A* straight there instead of
        flooding every room the straight line points into. Being interpolated, the estimate may exceed
        the true distance by a fraction of a coarse cell, and HEURISTIC_WEIGHT trades a little more
        optimality for far fewer states among the many equally short paths of a grid (both measured:
        benchmarks/bench_navigation.py). The heuristics of the last few goals are kept.
        """
        if goal not in self._heuristics:
            f = COARSE_CELLS
            rows, cols = self.shape
            gi, gj = divmod(goal, cols)
            coarse = self._coarse_distances(gi // f, gj // f)
            coarse = _fill_unreachable(coarse) * f
            u = np.clip((np.arange(rows) + 0.5) / f - 0.5, 0, coarse.shape[0] - 1)
            v = np.clip((np.arange(cols) + 0.5) / f - 0.5, 0, coarse.shape[1] - 1)
            i0, j0 = np.minimum(u.astype(int), coarse.shape[0] - 2), np.minimum(v.astype(int), coarse.shape[1] - 2)
            a, b = (u - i0)[:, None], (v - j0)[None, :]
            i0, j0 = i0[:, None], j0[None, :]
            bound = ((1 - a) * ((1 - b) * coarse[i0, j0] + b * coarse[i0, j0 + 1])
                     + a * ((1 - b) * coarse[i0 + 1, j0] + b * coarse[i0 + 1, j0 + 1]))
            dy, dx = np.abs(np.arange(rows) - gi)[:, None], np.abs(np.arange(cols) - gj)[None, :]
            octile = np.maximum(dx, dy) + (_DIAGONAL / _STRAIGHT - 1.0) * np.minimum(dx, dy)
            estimate = np.maximum(octile, bound) * (HEURISTIC_WEIGHT * _STRAIGHT)
            if len(self._heuristics) >= HEURISTICS_KEPT:
                self._heuristics.pop(next(iter(self._heuristics)))
            self._heuristics[goal] = estimate.astype(np.int64).ravel().tolist()
        return self._heuristics[goal]

    def _coarse_distances(self, i: int, j: int) -> np.ndarray:
        """Distances (in coarse cells) on the coarse grid from its cell (i, j); inf where unreachable.

        Relaxed along every joined pair of neighbours at once until nothing changes: the grid is small
        (a floor of 30 x 17 m has 2,400 coarse cells), so each sweep is a few numpy operations.
        """
        joins = self._coarse_graph()
        distance = np.full(joins[0].shape[:1] + joins[1].shape[1:], math.inf)
        distance[i, j] = 0.0
        while True:
            before = distance.copy()
            for (near, far), cost in zip(_NEIGHBOUR_SLICES, joins):
                np.minimum(distance[far], distance[near] + cost, out=distance[far])
                np.minimum(distance[near], distance[far] + cost, out=distance[near])
            if np.array_equal(before, distance):
                return distance

    def _coarse_graph(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The costs of steps between neighbouring coarse cells (inf where they are not joined): to
        the east, north, north-east and north-west (the order of _NEIGHBOUR_SLICES).

        A coarse cell is free where any of its cells is free at some heading; two neighbours join
        where a free cell of one touches a free cell of the other, diagonals where either way round is.
        """
        if self._coarse is None:
            f = COARSE_CELLS
            rows, cols = self.shape
            n_rows, n_cols = -(-rows // f), -(-cols // f)
            fine = np.zeros((n_rows * f, n_cols * f), dtype=bool)
            fine[:rows, :cols] = self.free.any(axis=0)
            east = (fine[:, f - 1:-1:f] & fine[:, f::f]).reshape(n_rows, f, n_cols - 1).any(axis=1)
            north = (fine[f - 1:-1:f, :] & fine[f::f, :]).reshape(n_rows - 1, n_cols, f).any(axis=2)
            north_east = (east[:-1] & north[:, 1:]) | (north[:, :-1] & east[1:])
            north_west = (east[:-1] & north[:, :-1]) | (north[:, 1:] & east[1:])
            self._coarse = tuple(np.where(joined, step, math.inf) for joined, step in
                                 ((east, 1.0), (north, 1.0), (north_east, _SQRT2), (north_west, _SQRT2)))
        return self._coarse

    def _compile(self, states: list[tuple[int, int]], start_xy: XY, start_yaw: float | None, start_snapped: bool,
                 goal_xy: XY, goal_yaw: float | None, goal_snapped: bool) -> BasePath:
        """Poses from search states: turn as soon as the base is in the open, to the heading it needs next."""
        any_slot, step, cols = self.headings, self.heading_step, self.shape[1]
        headings = [None if slot == any_slot else slot for _, slot in states]
        upcoming = None if goal_yaw is None else self._headings_around(goal_yaw)[0]
        for k in range(len(headings) - 1, -1, -1):  # in the open: the heading of the next tight spot
            if headings[k] is None:
                headings[k] = upcoming
            else:
                upcoming = headings[k]
        current = None if start_yaw is None else self._headings_around(start_yaw)[0]
        for k, h in enumerate(headings):  # ... or, with none to come, keep the heading
            headings[k] = current = (current if current is not None else 0) if h is None else h
        cells = [cell for cell, _ in states]
        if goal_snapped and math.dist(goal_xy, self.point(divmod(cells[-1], cols))) > self.margin + self.resolution:
            goal_xy = self.point(divmod(cells[-1], cols))  # the goal itself is in furniture: stop where the base fits
        arriving = len(cells) - 1  # from here on the base is in the goal's cell
        while arriving > 0 and cells[arriving - 1] == cells[-1]:
            arriving -= 1
        yaw = headings[0] * step if start_yaw is None else start_yaw
        poses = [(start_xy[0], start_xy[1], yaw)]
        for k, (cell, h) in enumerate(zip(cells, headings)):
            x, y = poses[-1][:2]
            if k > 0 and cell != cells[k - 1] or k == 0 and start_snapped:
                x, y = goal_xy if k >= arriving and not goal_snapped else self.point(divmod(cell, cols))
                poses.append((x, y, yaw))
            if k > 0 and cell == cells[k - 1] and states[k][1] != any_slot and states[k - 1][1] != any_slot:
                turn = step if (h - headings[k - 1]) % self.headings == 1 else -step  # a turn in a tight spot
            else:
                turn = _wrap(h * step - yaw)
            if abs(turn) > _EPSILON:
                yaw += turn
                poses.append((x, y, yaw))
        if math.dist(poses[-1][:2], goal_xy) > _EPSILON:
            poses.append((goal_xy[0], goal_xy[1], yaw))
        if goal_yaw is not None and abs(_wrap(goal_yaw - yaw)) > _EPSILON:
            poses.append((goal_xy[0], goal_xy[1], yaw + _wrap(goal_yaw - yaw)))
        return BasePath(tuple(self._shortcut(poses)))

    def _shortcut(self, poses: list[tuple[float, float, float]]) -> list[tuple[float, float, float]]:
        """Drop waypoints that a straight, free translation at the same heading can skip."""
        poses = _without_collinear(poses)
        out = [poses[0]]
        k = 0
        while k < len(poses) - 1:
            if poses[k + 1][2] != poses[k][2]:  # a turn on the spot: keep it
                out.append(poses[k + 1])
                k += 1
                continue
            far = k + 1
            while far + 1 < len(poses) and poses[far + 1][2] == poses[k][2]:
                far += 1  # the end of this stretch at one heading
            while far > k + 1 and not self.segment_free(poses[k][:2], poses[far][:2], poses[k][2]):
                far -= 1
            out.append(poses[far])
            k = far
        return out


def _without_collinear(poses: list[tuple[float, float, float]]) -> list[tuple[float, float, float]]:
    """Drop the middle of three poses one straight translation passes through at one heading."""
    out = poses[:2]
    for pose in poses[2:]:
        (ax, ay, a_yaw), (bx, by, b_yaw) = out[-2], out[-1]
        if a_yaw == b_yaw == pose[2] and abs((bx - ax) * (pose[1] - by) - (by - ay) * (pose[0] - bx)) < _EPSILON \
                and (bx - ax) * (pose[0] - bx) + (by - ay) * (pose[1] - by) > 0:
            out[-1] = pose
        else:
            out.append(pose)
    return out


def _fill_unreachable(distance: np.ndarray) -> np.ndarray:
    """Give cells without a distance (walls, furniture) their nearest neighbour's plus a step, so that
    interpolating towards them stays smooth (the search never stands there)."""
    distance = distance.copy()
    padded = np.full((distance.shape[0] + 2, distance.shape[1] + 2), math.inf)
    while not np.isfinite(distance).all():
        padded[1:-1, 1:-1] = distance
        nearest = np.min([padded[1 + di:padded.shape[0] - 1 + di, 1 + dj:padded.shape[1] - 1 + dj]
                          for di in (-1, 0, 1) for dj in (-1, 0, 1)], axis=0) + _SQRT2
        unknown = ~np.isfinite(distance)
        if not np.isfinite(nearest[unknown]).any():
            distance[unknown] = 0.0  # nothing reachable at all
            break
        distance[unknown] = nearest[unknown]
    return distance


class _HeadingsOf(dict):
    """The headings whose class is set in a bit mask of classes, worked out once per mask met."""

    def __init__(self, headings: int, classes: int):
        super().__init__()
        self.headings, self.classes = headings, classes

    def __missing__(self, mask: int) -> list[int]:
        self[mask] = [h for h in range(self.headings) if mask >> (h % self.classes) & 1]
        return self[mask]


def _wrap(angle: float) -> float:
    return (angle + math.pi) % _TWO_PI - math.pi


def _rect_polygon(rect: Rect, grow: float = 0.0) -> np.ndarray:
    """A rectangle's corners, counter-clockwise, grown by `grow`."""
    return np.array([(rect.x_max + grow, rect.y_max + grow), (rect.x_min - grow, rect.y_max + grow),
                     (rect.x_min - grow, rect.y_min - grow), (rect.x_max + grow, rect.y_min - grow)])


def _edge_normals(polygon: np.ndarray) -> np.ndarray:
    """Outward unit normals of a counter-clockwise convex polygon's edges."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1)
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


# (from, to) slices of a coarse grid pairing each cell with its neighbour east, north, north-east, north-west
_NEIGHBOUR_SLICES = (((slice(None), slice(None, -1)), (slice(None), slice(1, None))),
                     ((slice(None, -1), slice(None)), (slice(1, None), slice(None))),
                     ((slice(None, -1), slice(None, -1)), (slice(1, None), slice(1, None))),
                     ((slice(None, -1), slice(1, None)), (slice(1, None), slice(None, -1))))
_DISC_NORMALS = np.array([(math.cos(a), math.sin(a)) for a in np.arange(DISC_FACETS) * _TWO_PI / DISC_FACETS])


@dataclass(frozen=True)
class _Painter:
    """Sets the cells whose centres fall inside a shape, touching only the shape's window."""

    origin: XY
    resolution: float
    shape: tuple[int, int]

    def grown(self, mask: np.ndarray, polygon: np.ndarray, radius: float, outline: np.ndarray | None = None) -> None:
        """Paint the convex `polygon` grown by the convex `outline` (centred on the origin) and a disc
        of `radius`: their Minkowski sum, whose half-planes are those of the parts' edge normals with
        offsets the sum of the parts' support values (the disc's, `radius`, at every normal)."""
        parts = [polygon] if outline is None else [polygon, outline]
        normals = [_edge_normals(p) for p in parts]
        if radius > 0:
            normals.append(_DISC_NORMALS)
        normals = np.array(sorted({(round(x, 12), round(y, 12)) for x, y in np.concatenate(normals).tolist()}))
        offsets = sum((p @ normals.T).max(axis=0) for p in parts) + radius
        reach = radius / math.cos(math.pi / DISC_FACETS) + (0.0 if outline is None else np.abs(outline).max() * _SQRT2)
        x_min, y_min = polygon.min(axis=0) - reach
        x_max, y_max = polygon.max(axis=0) + reach
        r = self.resolution
        j0 = max(0, int(math.floor((x_min - self.origin[0]) / r)))
        j1 = min(self.shape[1], int(math.ceil((x_max - self.origin[0]) / r)) + 1)
        i0 = max(0, int(math.floor((y_min - self.origin[1]) / r)))
        i1 = min(self.shape[0], int(math.ceil((y_max - self.origin[1]) / r)) + 1)
        if j1 <= j0 or i1 <= i0:
            return
        gx = self.origin[0] + (np.arange(j0, j1) + 0.5) * r
        gy = self.origin[1] + (np.arange(i0, i1) + 0.5) * r
        inside = (normals[:, 0, None, None] * gx[None, None, :] + normals[:, 1, None, None] * gy[None, :, None]
                  <= offsets[:, None, None]).all(axis=0)
        mask[i0:i1, j0:j1] |= inside


def _label(free: np.ndarray) -> np.ndarray:
    """Connected regions of free (class, cell)s: runs of free cells in a row, joined to the runs they
    overlap in the next row of the same class and to the runs they share a cell with in the next
    class (the last class's next is the first: a turn by the symmetry)."""
    classes, rows, cols = free.shape
    parent: list[int] = []

    def root(k: int) -> int:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    def join(a: int, b: int) -> None:
        ra, rb = root(a), root(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)

    runs = np.full(free.shape, -1, dtype=np.int64)
    padded = np.zeros((classes, rows, cols + 2), dtype=np.int8)
    padded[:, :, 1:-1] = free
    edges = np.diff(padded, axis=2)
    for k in range(classes):
        above: list[tuple[int, int, int]] = []
        for i in range(rows):
            starts, ends = np.flatnonzero(edges[k, i] == 1).tolist(), np.flatnonzero(edges[k, i] == -1).tolist()
            row = []
            for a, b in zip(starts, ends):
                parent.append(len(parent))
                run = len(parent) - 1
                runs[k, i, a:b] = run
                row.append((a, b, run))
            u = 0
            for a, b, run in row:
                while u < len(above) and above[u][1] <= a:
                    u += 1
                v = u
                while v < len(above) and above[v][0] < b:
                    join(run, above[v][2])
                    v += 1
            above = row
    for k in range(classes):
        nxt = (k + 1) % classes
        both = free[k] & free[nxt]
        pairs = np.unique(runs[k][both] * len(parent) + runs[nxt][both])
        for a, b in zip(*divmod(pairs, len(parent))):
            join(int(a), int(b))
    roots = np.array([root(k) for k in range(len(parent))] or [0], dtype=np.int64)
    return np.where(runs >= 0, roots[np.maximum(runs, 0)], -1).astype(np.int32)

