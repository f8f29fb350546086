"""Where to aim the search camera, and how high to lift the torso, so that the images show a whole surface.

Even the PR2's wide head camera (the Kinect the robot searches with) sees less than a long counter from a
place in front of it, so a look at a Surface may take several images. They are planned from the robot's own kinematics
(head pan and tilt, torso lift, the camera's mounting, all read from the plant) and the camera's
intrinsics, never from a fixed spacing:

- the top is tiled with small cells; an image shows a cell when every object of the queried class
  centred anywhere in it (its bounding cylinder, from the class's model) lies inside the image, clear of
  the band along the border where the detector treats a region as cut; this is decided exactly (see
  ViewPlanner), so the cells together vouch for every point of the top;
- a candidate look aims the head at a point of a coarser grid over the top (the kinematics give pan and
  tilt, and the camera pose that results, joint limits included); it shows nothing where its optical
  axis meets the top so obliquely that the detector's shading correction no longer holds;
- a greedy set cover, improved by a pass of local search (`cover`), picks few looks that together show
  every cell some look shows, and they are taken in one sweep of the head;
- the torso stays where it is if the top can be seen whole from there: it is slow (the joint's velocity
  limit). Otherwise the plan takes the height across its travel that shows the most of the top, and of
  equals the quickest, the lift included.

Inside a container (a cupboard's bottom behind its open door, a drawer's bottom once it is pulled out) a surface is
seen through a `Window`: every line of sight must pass through its aperture (the front opening between the
carcass's boards, the part of a tray's open top clear of what covers it), and none through an occluder (the open
door). Both are exact conditions on the same convex body as the frustum's: through the aperture means inside the
pyramid from the camera's centre over the aperture's edges (more half-spaces, one per edge); clear of an occluder
means outside the shadow it casts (the cone from the camera over its edges, beyond its plane), which a convex body
is when it lies beyond at least one of the shadow's planes (sufficient, so a cell counted seen is seen).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Generator, Sequence

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Context

from executive.drake.camera import CameraIntrinsics
from executive.drake.object_models import ObjectExtent
from executive.contract.robot import Surface
from knowledge.robot_profile import PR2

TORSO_HEIGHTS = 5  # heights tried across the torso's travel (its ends included) when the current one falls short


@dataclass(frozen=True)
class Window:
    """What a surface inside a container is seen through: the aperture every line of sight passes (a convex planar
    polygon, K x 3 corners in order) and what may hide it (convex planar polygons: an open door)."""

    aperture: np.ndarray
    occluders: tuple[np.ndarray, ...] = ()


def _edge_planes(camera: np.ndarray, polygon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For camera positions (P x 3) and a convex polygon (K x 3): the K planes through each camera and each edge,
    normals towards the polygon's middle (P x K x 3), and their offsets (P x K), as n . p >= d."""
    a, b = polygon, np.roll(polygon, -1, axis=0)
    middle = polygon.mean(axis=0)
    normals = np.cross(a[None] - camera[:, None], b[None] - camera[:, None])
    flip = np.einsum("pki,pi->pk", normals, middle[None] - camera) < 0
    normals[flip] *= -1
    return normals, np.einsum("pki,pi->pk", normals, camera)


def _shadow_planes(camera: np.ndarray, polygon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The planes bounding what a convex polygon hides from cameras at `camera` (P x 3), normals into the shadow:
    its edge planes and its own plane (the far side from the camera): (P x (K+1) x 3, P x (K+1))."""
    normals, offsets = _edge_planes(camera, polygon)
    own = np.cross(polygon[1] - polygon[0], polygon[2] - polygon[0])
    own = np.broadcast_to(own, camera.shape).copy()
    flip = np.einsum("pi,pi->p", own, polygon[0][None] - camera) < 0
    own[flip] *= -1
    own_offsets = own @ polygon[0]
    return (np.concatenate([normals, own[:, None]], axis=1), np.concatenate([offsets, own_offsets[:, None]], axis=1))


@dataclass(frozen=True)
class ViewPlan:
    """The looks that together show a surface: the torso height to take them at, and where to aim."""

    torso: float
    looks: tuple[tuple[float, float, float], ...]  # aim points, in the order to take them
    coverage: float  # fraction of the surface's cells that some look shows (1.0: all of it)
    seconds: float  # what the plan costs the robot: lifting the torso and taking the looks


def _greedy(shown: np.ndarray, needed: np.ndarray) -> list[int]:
    """Looks (rows of `shown`) that show every `needed` cell: each time the one showing most still unseen.
    Each look's count of unseen cells is kept up to date as cells get seen, so every cell costs one update."""
    columns = np.flatnonzero(needed)
    if not len(columns):
        return []
    sub = shown[:, columns]
    rows = np.flatnonzero(sub.any(axis=1))
    sub = sub[rows]
    gains = sub.sum(axis=1)
    unseen, chosen = np.ones(len(columns), dtype=bool), []
    while unseen.any():
        best = int(np.argmax(gains))
        chosen.append(int(rows[best]))
        newly = sub[best] & unseen
        gains -= sub[:, newly].sum(axis=1)
        unseen &= ~newly
    return chosen


def _prune(shown: np.ndarray, chosen: list[int]) -> list[int]:
    """Drop looks whose every cell another chosen look shows too, narrowest first."""
    counts = shown[chosen].sum(axis=0)
    for k in sorted(chosen, key=lambda k: int(shown[k].sum())):
        if not (shown[k] & (counts == 1)).any():
            chosen = [j for j in chosen if j != k]
            counts -= shown[k]
    return chosen


def cover(shown: np.ndarray, coverable: np.ndarray) -> Generator[None, None, list[int]]:
    """Few looks (rows of `shown`, looks x cells) that together show every coverable cell.

    Greedy set cover, then one pass of local search: for each chosen look, take it and every chosen
    look sharing a cell with it out, cover what they showed greedily again, and keep the result if it
    needs fewer looks (the greedy's early, wide picks often force narrow ones to fill the gaps). Yields
    between repairs, so that a robot action can spread the work.
    """
    best = _prune(shown, _greedy(shown, coverable))
    for centre in list(best):
        yield
        if centre not in best:
            continue
        kept = [j for j in best if not (shown[j] & shown[centre]).any()]
        seen = shown[kept].any(axis=0) if kept else np.zeros(shown.shape[1], dtype=bool)
        candidate = _prune(shown, kept + _greedy(shown, coverable & ~seen))
        if len(candidate) < len(best):
            best = candidate
    return best


class HeadKinematics:
    """A head camera's pose for any torso height, pan and tilt, from the plant's own kinematics.

    Works on a scratch context that `sync` copies the simulated robot's state into, so that planning
    never moves the robot. The camera (its optical frame) may sit anywhere on the tilting head, looking
    along the head: its optical axis parallel to the tilt link's x axis, as both PR2 head cameras do.
    """

    def __init__(self, plant: MultibodyPlant, robot: ModelInstanceIndex, camera_frame: str):
        self._plant = plant
        self._context = plant.CreateDefaultContext()
        self._torso_joint = plant.GetJointByName("torso_lift_joint", robot)
        self._pan_joint = plant.GetJointByName("head_pan_joint", robot)
        self._tilt_joint = plant.GetJointByName("head_tilt_joint", robot)
        self._torso_frame = plant.GetFrameByName("torso_lift_link", robot)
        self._pan_frame = plant.GetFrameByName("head_pan_link", robot)
        self._tilt_frame = plant.GetFrameByName("head_tilt_link", robot)
        self._camera_frame = plant.GetFrameByName(camera_frame, robot)
        axis = self._camera_frame.CalcPose(self._context, self._tilt_frame).rotation().matrix()[:, 2]
        if not np.allclose(axis, [1.0, 0.0, 0.0], atol=1e-6):
            raise ValueError(f"{camera_frame} does not look along the head (optical axis {axis} in head_tilt_link)")

    @staticmethod
    def _limits(joint) -> tuple[float, float]:
        return float(joint.position_lower_limits()[0]), float(joint.position_upper_limits()[0])

    @property
    def torso_travel(self) -> tuple[float, float]:
        """The heights the robot drives its torso lift in (the robot profile's; the simulated lift's stops lie beyond
        them, executive.drake.world)."""
        return PR2.arm.torso_travel

    @property
    def torso_speed(self) -> float:
        """The torso lift's velocity limit (m/s)."""
        return float(self._torso_joint.velocity_upper_limits()[0])

    @property
    def torso(self) -> float:
        return float(self._torso_joint.get_translation(self._context))

    @property
    def pan(self) -> float:
        return float(self._pan_joint.get_angle(self._context))

    def sync(self, context: Context) -> None:
        """Take the simulated robot's current state (base pose, torso, head) as the starting point."""
        self._plant.SetPositions(self._context, self._plant.GetPositions(context))

    def stand_at(self, x: float, y: float, theta: float) -> None:
        """Put the base at (x, y) facing `theta` (the robot's floor kept): to plan looks from where it is not yet."""
        q = self._plant.GetPositions(self._context)
        for name, value in (("x", x), ("y", y), ("theta", theta)):
            q[self._plant.GetJointByName(name, self._torso_joint.model_instance()).position_start()] = value
        self._plant.SetPositions(self._context, q)

    def set_torso(self, height: float) -> None:
        self._torso_joint.set_translation(self._context, float(np.clip(height, *self.torso_travel)))

    def aim(self, target: Sequence[float]) -> tuple[float, float]:
        """Pan and tilt that put `target` on the camera's optical axis, within the joints' limits (`aim_all`)."""
        pans, tilts = self.aim_all(np.asarray(target, dtype=float)[None])
        return float(pans[0]), float(tilts[0])

    def aim_all(self, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pans and tilts that put each of `targets` (N x 3) on the camera's optical axis, within the joints' limits:
        at once, since a view plan aims at hundreds of candidate points from one torso height.

        The camera sits off the pan axis (to the side, and ahead of or behind and above the tilt axis).
        The side offset is the same at any tilt, so the pan is turned past the bearing by the angle it
        subtends. Then, in the plane of the tilt, the target q (from the tilt axis) lies on the optical
        axis when its height over the axis in the tilted frame, q_x sin(tilt) + q_z cos(tilt), is the
        camera's own height c_z over the axis: tilt = asin(c_z / |q|) - atan2(q_z, q_x).
        """
        context = self._context
        X_WT = self._torso_frame.CalcPoseInWorld(context)
        p = X_WT.inverse().multiply(np.asarray(targets, dtype=float).T).T
        o = self._pan_frame.CalcPose(context, self._torso_frame).translation()
        camera = self._camera_frame.CalcPose(context, self._tilt_frame).translation()
        tilt_axis = self._tilt_frame.CalcPose(context, self._pan_frame).translation()
        dx, dy, dz = (p - o).T
        side = camera[1] + tilt_axis[1]
        r = np.maximum(np.hypot(dx, dy), abs(side) + 1e-3)
        pan = np.arctan2(dy, dx) + np.arcsin(-side / r)
        q_x = np.sqrt(np.maximum(r * r - side ** 2, 1e-6)) - tilt_axis[0]
        q_z = dz - tilt_axis[2]
        reach = np.maximum(np.hypot(q_x, q_z), abs(camera[2]) + 1e-3)
        tilt = np.arcsin(camera[2] / reach) - np.arctan2(q_z, q_x)
        return np.clip(pan, *self._limits(self._pan_joint)), np.clip(tilt, *self._limits(self._tilt_joint))

    def camera_pose(self, pan: float, tilt: float) -> RigidTransform:
        """X_WC of the optical frame (z forward, x right, y down) with the head at `pan`, `tilt`."""
        self._pan_joint.set_angle(self._context, pan)
        self._tilt_joint.set_angle(self._context, tilt)
        return self._camera_frame.CalcPoseInWorld(self._context)


def cells(surface: Surface, spacing: float) -> tuple[np.ndarray, tuple[float, float]]:
    """Tile the top with equal cells at most `spacing` on a side: their centres (N x 3, at the top's
    height) and the cells' half-sizes along the surface's depth and width."""
    half_cells = []
    axes = []
    for length in surface.size:
        n = max(1, math.ceil(length / spacing - 1e-9))
        axes.append((np.arange(n) + 0.5) * length / n - length / 2)
        half_cells.append(length / n / 2)
    u, v = (a.ravel() for a in np.meshgrid(*axes, indexing="ij"))
    return _to_building(surface, u, v, surface.centre[2]), (half_cells[0], half_cells[1])


def grid(surface: Surface, spacing: float, grow: float = 0.0, z: float | None = None) -> np.ndarray:
    """N x 3 points on the top (grown by `grow` on every side), edges and corners included, at most
    `spacing` apart along either axis; at the top's height unless `z` is given."""
    half = np.array(surface.size) / 2 + grow
    us, vs = (np.linspace(-h, h, max(2, math.ceil(2 * h / spacing - 1e-9) + 1)) for h in half)
    u, v = (a.ravel() for a in np.meshgrid(us, vs, indexing="ij"))
    return _to_building(surface, u, v, surface.centre[2] if z is None else z)


def _to_building(surface: Surface, u: np.ndarray, v: np.ndarray, z: float) -> np.ndarray:
    c, s = math.cos(surface.yaw), math.sin(surface.yaw)
    x, y, _ = surface.centre
    return np.column_stack([x + c * u - s * v, y + s * u + c * v, np.full(u.shape, z)])


def frustum(rotations: np.ndarray, positions: np.ndarray, intrinsics: CameraIntrinsics, border_px: float,
            near: float) -> tuple[np.ndarray, np.ndarray]:
    """For camera poses (rotations R_WC, P x 3 x 3, and positions, P x 3): the space each images at
    least `border_px` inside its border, beyond `near`, as half-spaces n . p >= d: inward normals
    (P x 5 x 3, building frame) and offsets (P x 5)."""
    k = intrinsics
    left, right = (border_px - k.cx) / k.fx, (k.width - 1 - border_px - k.cx) / k.fx
    top, bottom = (border_px - k.cy) / k.fy, (k.height - 1 - border_px - k.cy) / k.fy
    normals_C = np.array([[1.0, 0.0, -left], [-1.0, 0.0, right], [0.0, 1.0, -top], [0.0, -1.0, bottom],
                          [0.0, 0.0, 1.0]])
    normals = np.einsum("fj,pij->pfi", normals_C, rotations)
    offsets = np.einsum("pfi,pi->pf", normals, positions) + np.array([0.0, 0.0, 0.0, 0.0, near])
    return normals, offsets


class ViewPlanner:
    """Plans the looks at a surface for one robot (its kinematics and camera) and one detector (the
    border band it treats as cut, the most oblique view whose shading it can undo).

    Whether a look shows every object centred in a cell of the top is decided exactly, with no sampling
    inside the cell: the set of all such objects is the cell (a rectangle) swept by the object's
    bounding cylinder, a convex body, and it lies inside the camera's frustum (an intersection of
    half-spaces) exactly when, for each bounding plane, its point deepest outside does not cross it;
    that point follows from the body's support function, a sum of the cell's and the cylinder's.
    """

    def __init__(self, kinematics: HeadKinematics, intrinsics: CameraIntrinsics, *, near: float,
                 border_px: float, min_shading: float, look_seconds: float, cell: float = 0.025,
                 aim_spacing: float = 0.05):
        self.kinematics = kinematics
        self.intrinsics = intrinsics
        self.near = near
        self.border_px = border_px
        self.min_shading = min_shading
        self.look_seconds = look_seconds
        self.cell = cell
        self.aim_spacing = aim_spacing

    @staticmethod
    def _axes(surface: Surface, half_u: float, half_v: float) -> np.ndarray:
        c, s = math.cos(surface.yaw), math.sin(surface.yaw)
        return np.array([[c * half_u, s * half_u, 0.0], [-s * half_v, c * half_v, 0.0]])

    def shows(self, poses: Sequence[RigidTransform], centres: np.ndarray, cell_axes: np.ndarray,
               extent: ObjectExtent, chunk: int = 64, window: Window | None = None) -> np.ndarray:
        """P x N: which of the N cells of a top (`cells`: centres at the top's height, `cell_axes` their
        half-sides as vectors) each of the P camera poses shows whole, and steeply enough for the
        detector, every object of `extent` in; through `window`'s aperture and clear of its occluders, if given."""
        rotations = np.array([X.rotation().matrix() for X in poses])
        positions = np.array([X.translation() for X in poses])
        normals, offsets = frustum(rotations, positions, self.intrinsics, self.border_px, self.near)
        if window is not None:
            through, through_offsets = _edge_planes(positions, np.asarray(window.aperture, dtype=float))
            normals = np.concatenate([normals, through], axis=1)
            offsets = np.concatenate([offsets, through_offsets], axis=1)
        steep = -rotations[:, 2, 2] >= self.min_shading  # the optical axis against the top's normal
        top = float(centres[0, 2]) if len(centres) else 0.0
        above = positions[:, 2] > top + extent.height  # the objects' tops face the camera
        shown = self._within(normals, offsets, centres, cell_axes, extent, chunk, all_of=True)
        shown &= (above & steep)[:, None]
        for occluder in window.occluders if window is not None else ():
            shadow, shadow_offsets = _shadow_planes(positions, np.asarray(occluder, dtype=float))
            shown &= self._within(-shadow, -shadow_offsets, centres, cell_axes, extent, chunk, all_of=False)
        return shown

    @staticmethod
    def _within(normals: np.ndarray, offsets: np.ndarray, centres: np.ndarray, cell_axes: np.ndarray,
                extent: ObjectExtent, chunk: int, all_of: bool) -> np.ndarray:
        """P x N: whether every object centred in each cell lies in all (`all_of`) or in one of each pose's
        half-spaces n . p >= d (normals P x F x 3, offsets P x F)."""
        # The lowest n . o over the body's offsets o from a cell centre: the cell's corners, the
        # cylinder's rim (radius |n_xy|), its bottom or its top face.
        deepest = (-np.abs(normals @ cell_axes.T).sum(axis=2) - extent.radius * np.hypot(normals[..., 0], normals[..., 1])
                   + np.minimum(0.0, normals[..., 2] * extent.height))
        # The cells lie in the top's plane: n . c = n_xy . c_xy + n_z z, a 2-D test per cell, in float32
        # (the bounds hold by metres; float32 resolves micrometres here).
        top = float(centres[0, 2]) if len(centres) else 0.0
        bounds = (offsets - deepest - normals[..., 2] * top).astype(np.float32)
        normals_xy = normals[..., :2].astype(np.float32)
        centres_xy = np.ascontiguousarray(centres[:, :2].T, dtype=np.float32)
        result = np.zeros((len(normals), len(centres)), dtype=bool)
        for k in range(0, len(normals), chunk):  # chunks small enough for a plane's products to stay in cache
            n, d = normals_xy[k:k + chunk], bounds[k:k + chunk]
            inside = (n[:, 0, :] @ centres_xy) >= d[:, 0, None]
            for plane in range(1, n.shape[1]):
                test = (n[:, plane, :] @ centres_xy) >= d[:, plane, None]
                inside = inside & test if all_of else inside | test
            result[k:k + chunk] = inside
        return result

    def plan(self, surface: Surface, extent: ObjectExtent, window: Window | None = None,
             torso_heights: bool = True) -> ViewPlan:
        """The plan `planning` arrives at, in one call."""
        steps = self.planning(surface, extent, window, torso_heights)
        while True:
            try:
                next(steps)
            except StopIteration as done:
                return done.value

    def planning(self, surface: Surface, extent: ObjectExtent, window: Window | None = None,
                 torso_heights: bool = True) -> Generator[None, None, ViewPlan]:
        """Looks that show the whole top (through `window`, inside a container), at the current torso height if it
        can; otherwise (with `torso_heights`) at the height that shows the most of it, the quickest such plan (lift
        included). Sync the kinematics first.

        A generator that yields after each slice of the work, so that a robot action can spread the
        planning over several of its steps; its return value is the plan.
        """
        centres, (half_u, half_v) = cells(surface, self.cell)
        cell_axes = self._axes(surface, half_u, half_v)
        aims = grid(surface, self.aim_spacing, grow=extent.radius, z=surface.centre[2] + extent.height / 2)
        now, pan = self.kinematics.torso, self.kinematics.pan

        def at(height: float) -> Generator[None, None, ViewPlan]:
            lift = abs(height - now) / self.kinematics.torso_speed
            return (yield from self._plan_at(height, lift, aims, pan, centres, cell_axes, extent, window))

        best = yield from at(now)
        if best.coverage < 1.0 and torso_heights:
            for height in np.linspace(*self.kinematics.torso_travel, TORSO_HEIGHTS):
                plan = yield from at(height)
                best = max(best, plan, key=lambda p: (p.coverage, -p.seconds))
        self.kinematics.set_torso(now)
        if not best.looks:  # nothing of the top can be seen whole (e.g. above the camera): look at it once
            return ViewPlan(now, (tuple(surface.centre),), 0.0, self.look_seconds)
        return best

    def _plan_at(self, torso: float, lift_seconds: float, aims: np.ndarray, pan_now: float, centres: np.ndarray,
                 cell_axes: np.ndarray, extent: ObjectExtent, window: Window | None = None,
                 chunk: int = 256) -> Generator[None, None, ViewPlan]:
        """The fewest looks `cover` finds among the candidate looks at one torso height."""
        kinematics = self.kinematics
        kinematics.set_torso(torso)
        angles = list(zip(*(a.tolist() for a in kinematics.aim_all(aims))))
        shown = np.zeros((len(aims), len(centres)), dtype=bool)
        for k in range(0, len(aims), chunk):
            poses = [kinematics.camera_pose(*pan_tilt) for pan_tilt in angles[k:k + chunk]]
            shown[k:k + chunk] = self.shows(poses, centres, cell_axes, extent, window=window)
            yield
        coverable = shown.any(axis=0)
        chosen = yield from cover(shown, coverable)
        # One sweep of the head: by pan, starting from the side nearer where the head points now.
        chosen.sort(key=lambda k: angles[k][0])
        if chosen and abs(angles[chosen[-1]][0] - pan_now) < abs(angles[chosen[0]][0] - pan_now):
            chosen.reverse()
        looks = tuple(tuple(float(c) for c in aims[k]) for k in chosen)
        return ViewPlan(torso, looks, float(coverable.mean()), lift_seconds + len(looks) * self.look_seconds)
