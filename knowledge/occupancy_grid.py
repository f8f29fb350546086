"""A 2-D occupancy grid per floor, rasterised from the same walls the simulation builds, and A* on it.

The grid marks walls (knowledge.building_geometry) and furniture footprints, then inflates them by
the robot's radius, so a planned path keeps the whole base clear. Where a level has Hallway rooms,
cells outside every room and shaft are blocked: the robot never plans around the building's
outside. Imported maps (KnowRob's eng2) often model the offices but not the corridors between
them; on a level without Hallway rooms the free space between rooms is taken to be corridor. A* runs on the
8-connected grid; the result is shortened by line-of-sight so that its length is close to what the
robot really drives (the grid path-cost option uses `path_length`).
"""
from __future__ import annotations

import heapq
import logging
import math
from dataclasses import dataclass, field

import numpy as np

from knowledge.building_geometry import HALLWAY_TYPES, Rect, furniture_corners, level_geometry, room_rect
from knowledge.robot_profile import PR2
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

ROOM_MARGIN = 0.3  # room boxes of imported maps leave small gaps between neighbours
SNAP_RADIUS = 0.6  # a start or goal inside the inflation zone snaps to a free cell this near

_SQRT2 = math.sqrt(2.0)
_STEPS = ((-1, 0, 1.0), (1, 0, 1.0), (0, -1, 1.0), (0, 1, 1.0),
          (-1, -1, _SQRT2), (-1, 1, _SQRT2), (1, -1, _SQRT2), (1, 1, _SQRT2))


class PlanningError(ValueError):
    """A start or goal the planner cannot use (outside the grid)."""


@dataclass
class OccupancyGrid:
    """Cell (row i, column j) covers x in [x0 + j*res, x0 + (j+1)*res), y likewise with i."""

    level: str
    origin: tuple[float, float]
    resolution: float
    occupied: np.ndarray  # bool [rows, cols]: walls, furniture, outside the building
    blocked: np.ndarray  # bool [rows, cols]: occupied inflated by the robot's radius
    _cache: dict = field(default_factory=dict, repr=False)
    _components: np.ndarray | None = field(default=None, repr=False)

    @classmethod
    def from_map(cls, semantic_map: SemanticMap, level_name: str, resolution: float = PR2.grid_resolution,
                 inflation: float = 0.45) -> "OccupancyGrid":
        geometry = level_geometry(semantic_map, level_name)
        b = geometry.bounds
        x0, y0 = b.x_min - 1.0, b.y_min - 1.0
        cols = int(math.ceil((b.x_max + 1.0 - x0) / resolution))
        rows = int(math.ceil((b.y_max + 1.0 - y0) / resolution))
        painter = _Painter((x0, y0), resolution, (rows, cols))
        rooms = semantic_map.rooms_on(level_name)
        if any(t in HALLWAY_TYPES for room in rooms for t in room.types):
            inside = np.zeros((rows, cols), dtype=bool)
            for room in rooms:
                painter.rect(inside, room_rect(room), ROOM_MARGIN)
            for shaft in geometry.shafts:
                painter.rect(inside, shaft, 0.0)
            occupied = ~inside
        else:
            occupied = np.zeros((rows, cols), dtype=bool)
            for edge in Rect(b.x_min, b.y_min, b.x_max, b.y_max).edges():
                painter.rect(occupied, Rect(min(edge[0][0], edge[1][0]), min(edge[0][1], edge[1][1]),
                                            max(edge[0][0], edge[1][0]), max(edge[0][1], edge[1][1])), resolution)
        for wall in geometry.walls:
            painter.rect(occupied, wall.footprint(), resolution / 2)
        for item in semantic_map.furniture:
            if item.level == level_name:
                painter.polygon(occupied, furniture_corners(item))
        blocked = _dilate(occupied, inflation / resolution)
        LOG.debug("grid %s: %dx%d cells, %.0f%% blocked", level_name, rows, cols, 100 * blocked.mean())
        return cls(level_name, (x0, y0), resolution, occupied, blocked)

    # --- coordinates ----------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return self.blocked.shape

    def cell(self, xy: tuple[float, float]) -> tuple[int, int]:
        j = int(math.floor((xy[0] - self.origin[0]) / self.resolution))
        i = int(math.floor((xy[1] - self.origin[1]) / self.resolution))
        return i, j

    def point(self, cell: tuple[int, int]) -> tuple[float, float]:
        i, j = cell
        return (self.origin[0] + (j + 0.5) * self.resolution, self.origin[1] + (i + 0.5) * self.resolution)

    def in_bounds(self, cell: tuple[int, int]) -> bool:
        return 0 <= cell[0] < self.shape[0] and 0 <= cell[1] < self.shape[1]

    def is_free(self, xy: tuple[float, float]) -> bool:
        c = self.cell(xy)
        return self.in_bounds(c) and not self.blocked[c]

    # --- planning -------------------------------------------------------------------------
    def plan(self, start_xy: tuple[float, float], goal_xy: tuple[float, float]) -> list[tuple[float, float]] | None:
        """A collision-free path from start to goal (both included), or None when there is none."""
        start, goal = self._snap(start_xy, "start"), self._snap(goal_xy, "goal")
        if not self._connected(start, goal):
            return None  # different islands of free space: no need to search the whole grid
        key = (start, goal)
        if key not in self._cache:
            cells = self._astar(start, goal)
            self._cache[key] = None if cells is None else self._shortcut(cells)
        inner = self._cache[key]
        if inner is None:
            return None
        path = [tuple(start_xy), *inner[1:-1], tuple(goal_xy)]
        return [(float(x), float(y)) for x, y in path]

    def path_length(self, start_xy: tuple[float, float], goal_xy: tuple[float, float]) -> float | None:
        """Length in metres of the planned path, or None when the goal cannot be reached."""
        path = self.plan(start_xy, goal_xy)
        if path is None:
            return None
        return float(sum(math.dist(a, b) for a, b in zip(path, path[1:])))

    def reachable(self, start_xy: tuple[float, float], goal_xy: tuple[float, float]) -> bool:
        """Whether a path exists, without planning it (one labelling of the grid serves every query)."""
        return self._connected(self._snap(start_xy, "start"), self._snap(goal_xy, "goal"))

    def _connected(self, start: tuple[int, int] | None, goal: tuple[int, int] | None) -> bool:
        if start is None or goal is None:
            return False
        components = self.components()
        return bool(components[start] == components[goal])

    def segment_free(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """True when the straight segment a-b stays in free (inflated) space."""
        n = max(2, int(math.ceil(math.dist(a, b) / (self.resolution * 0.5))) + 1)
        xs = np.linspace(a[0], b[0], n)
        ys = np.linspace(a[1], b[1], n)
        j = np.floor((xs - self.origin[0]) / self.resolution).astype(int)
        i = np.floor((ys - self.origin[1]) / self.resolution).astype(int)
        rows, cols = self.shape
        if (i < 0).any() or (j < 0).any() or (i >= rows).any() or (j >= cols).any():
            return False
        return not self.blocked[i, j].any()

    def _snap(self, xy: tuple[float, float], what: str) -> tuple[int, int] | None:
        c = self.cell(xy)
        if not self.in_bounds(c):
            raise PlanningError(f"{what} ({xy[0]:.2f}, {xy[1]:.2f}) is outside the grid of level '{self.level}'")
        if not self.blocked[c]:
            return c
        r = int(math.ceil(SNAP_RADIUS / self.resolution))
        i0, j0 = c
        window = self.blocked[max(0, i0 - r):i0 + r + 1, max(0, j0 - r):j0 + r + 1]
        free = np.argwhere(~window)
        if len(free) == 0:
            return None
        free = free + [max(0, i0 - r), max(0, j0 - r)]
        best = free[np.argmin(((free - [i0, j0]) ** 2).sum(axis=1))]
        if math.hypot(*(best - [i0, j0])) * self.resolution > SNAP_RADIUS:
            return None
        return int(best[0]), int(best[1])

    def components(self) -> np.ndarray:
        """Label of each free cell's connected region; -1 where blocked.

        Without corner cutting, 8-connected free space connects exactly where 4-connected space
        does, so regions are found by joining overlapping runs of free cells in adjacent rows.
        """
        if self._components is None:
            free = ~self.blocked
            rows, cols = free.shape
            padded = np.zeros((rows, cols + 2), dtype=np.int8)
            padded[:, 1:-1] = free
            edges = np.diff(padded, axis=1)
            runs = []  # per row: list of (start, end, run id)
            parent: list[int] = []
            for i in range(rows):
                starts, ends = np.flatnonzero(edges[i] == 1), np.flatnonzero(edges[i] == -1)
                row = []
                for a, b in zip(starts.tolist(), ends.tolist()):
                    parent.append(len(parent))
                    row.append((a, b, len(parent) - 1))
                runs.append(row)

            def root(k: int) -> int:
                while parent[k] != k:
                    parent[k] = parent[parent[k]]
                    k = parent[k]
                return k

            for upper, lower in zip(runs, runs[1:]):
                u = 0
                for a, b, k in lower:
                    while u < len(upper) and upper[u][1] <= a:
                        u += 1
                    v = u
                    while v < len(upper) and upper[v][0] < b:
                        parent[root(k)] = root(upper[v][2])
                        v += 1
            labels = np.full((rows, cols), -1, dtype=np.int32)
            for i, row in enumerate(runs):
                for a, b, k in row:
                    labels[i, a:b] = root(k)
            self._components = labels
        return self._components

    def _astar(self, start: tuple[int, int], goal: tuple[int, int]) -> list[tuple[int, int]] | None:
        rows, cols = self.shape
        blocked = self.blocked.ravel().tolist()
        s, g = start[0] * cols + start[1], goal[0] * cols + goal[1]
        gi, gj = goal
        cost = {s: 0.0}
        parent = {s: -1}
        heap = [(0.0, 0.0, s)]
        closed = set()
        while heap:
            _, c_cost, node = heapq.heappop(heap)
            if node == g:
                break
            if node in closed:
                continue
            closed.add(node)
            i, j = divmod(node, cols)
            for di, dj, step in _STEPS:
                ni, nj = i + di, j + dj
                if not (0 <= ni < rows and 0 <= nj < cols):
                    continue
                n = ni * cols + nj
                if blocked[n] or n in closed:
                    continue
                if di and dj and (blocked[i * cols + nj] or blocked[ni * cols + j]):
                    continue  # no corner cutting
                new_cost = c_cost + step
                if new_cost < cost.get(n, math.inf):
                    cost[n] = new_cost
                    parent[n] = node
                    dx, dy = abs(nj - gj), abs(ni - gi)
                    h = max(dx, dy) + (_SQRT2 - 1.0) * min(dx, dy)
                    heapq.heappush(heap, (new_cost + h, new_cost, n))
        if g not in parent:
            return None
        cells = []
        node = g
        while node != -1:
            cells.append(divmod(node, cols))
            node = parent[node]
        return cells[::-1]

    def _shortcut(self, cells: list[tuple[int, int]]) -> list[tuple[float, float]]:
        """Drop waypoints that a straight, free segment can skip."""
        points = [self.point(c) for c in cells]
        out = [points[0]]
        k = 0
        while k < len(points) - 1:
            far = len(points) - 1
            while far > k + 1 and not self.segment_free(points[k], points[far]):
                far -= 1
            out.append(points[far])
            k = far
        return out


@dataclass(frozen=True)
class _Painter:
    """Sets the cells whose centres fall inside a shape, touching only the shape's window."""

    origin: tuple[float, float]
    resolution: float
    shape: tuple[int, int]

    def _window(self, x_min: float, y_min: float, x_max: float, y_max: float):
        r = self.resolution
        j0 = max(0, int(math.floor((x_min - self.origin[0]) / r)))
        j1 = min(self.shape[1], int(math.ceil((x_max - self.origin[0]) / r)) + 1)
        i0 = max(0, int(math.floor((y_min - self.origin[1]) / r)))
        i1 = min(self.shape[0], int(math.ceil((y_max - self.origin[1]) / r)) + 1)
        gx = self.origin[0] + (np.arange(j0, max(j0, j1)) + 0.5) * r
        gy = self.origin[1] + (np.arange(i0, max(i0, i1)) + 0.5) * r
        return (slice(i0, max(i0, i1)), slice(j0, max(j0, j1))), gx[None, :], gy[:, None]

    def rect(self, mask: np.ndarray, rect: Rect, margin: float) -> None:
        window, gx, gy = self._window(rect.x_min - margin, rect.y_min - margin, rect.x_max + margin, rect.y_max + margin)
        mask[window] |= ((gx >= rect.x_min - margin) & (gx <= rect.x_max + margin)
                         & (gy >= rect.y_min - margin) & (gy <= rect.y_max + margin))

    def polygon(self, mask: np.ndarray, corners: list[tuple[float, float]]) -> None:
        """A convex polygon given counter-clockwise."""
        xs, ys = [c[0] for c in corners], [c[1] for c in corners]
        window, gx, gy = self._window(min(xs), min(ys), max(xs), max(ys))
        inside = np.ones((gy.shape[0], gx.shape[1]), dtype=bool)
        for (ax, ay), (bx, by) in zip(corners, corners[1:] + corners[:1]):
            inside &= (bx - ax) * (gy - ay) - (by - ay) * (gx - ax) >= 0
        mask[window] |= inside


def _dilate(mask: np.ndarray, radius_cells: float) -> np.ndarray:
    """Binary dilation by a disc (the robot's footprint radius)."""
    r = int(math.ceil(radius_cells))
    rows, cols = mask.shape
    padded = np.zeros((rows + 2 * r, cols + 2 * r), dtype=bool)
    padded[r:r + rows, r:r + cols] = mask
    out = np.zeros_like(mask)
    for di in range(-r, r + 1):
        for dj in range(-r, r + 1):
            if di * di + dj * dj <= radius_cells * radius_cells:
                out |= padded[r + di:r + di + rows, r + dj:r + dj + cols]
    return out
