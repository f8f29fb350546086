"""The public interface between perception and the class detectors: the image a detector is given, what it
reports, and the segmentation steps every detector builds on.

A detector (`Detector`, one per class in the registry, executive/drake/object_classes.py) finds whole objects
of its class in one RGB-D image from colour, shape and depth alone and reports their centres (`Candidate`),
with the regions of its colour that the image border cuts (`CutRegion`): an object perhaps partly out of
view, not judged (its size would be wrong) but reported with its 3-D centroid, so that the robot can look
again centred on it. Nothing here reads the simulator: only pixels, depth, K and the camera's pose.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from functools import cached_property
from typing import Protocol

import cv2
import numpy as np

LOG = logging.getLogger(__name__)

Band = tuple[tuple[int, int, int], tuple[int, int, int]]  # an HSV band (OpenCV: H in [0, 180)), low and high
# The renderer's one light is carried by the camera and shines along its optical axis, so a surface's
# brightness falls with the cosine between its normal and that axis; below this cosine (grazing) the
# shading is not undone, so that dark noise is not blown up into a pale surface. View planning keeps the
# camera's axis at least this steep against the tops it searches.
MIN_SHADING = 0.2
# A region with a pixel this near the image's edge may go on beyond it: it is cut, not judged.
BORDER_PX = 2


@dataclass(frozen=True)
class RGBDImage:
    """One RGB-D image prepared for the class detectors: colour, HSV, depth, intrinsics K and the camera pose."""

    rgb: np.ndarray
    hsv: np.ndarray
    depth: np.ndarray  # metres; inf or 0 where nothing was in range
    K: np.ndarray
    X_WC: np.ndarray  # 4x4 camera pose

    @property
    def camera(self) -> np.ndarray:
        """The camera's position in the building frame."""
        return self.X_WC[:3, 3]

    @cached_property
    def _valid_depth(self) -> tuple[np.ndarray, np.ndarray]:
        """Where depth holds a measurement, and the depth there (0 elsewhere), in float64."""
        d = self.depth.astype(np.float64)
        valid = np.isfinite(d) & (d > 0)
        return valid, np.where(valid, d, 0.0)

    def _xyz(self, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Camera-frame points of pixels (row v, column u); the origin where depth is missing."""
        d = self._valid_depth[1][v, u]
        K = self.K
        u, v = u.astype(np.float64), v.astype(np.float64)
        return np.stack([(u - K[0, 2]) * d / K[0, 0], (v - K[1, 2]) * d / K[1, 1], d], axis=-1)

    def shading(self, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        """At pixels (row v, column u): |cos| between the surface normal (from depth, by central
        differences, one-sided at the image's edge) and the optical axis, the light's direction; 1
        where depth is missing. A counter top seen obliquely from the head is lit at a cosine of about
        0.3, so its pale bread looks as dark as brown wood seen head-on."""
        h, w = self.depth.shape
        u0, u1 = np.maximum(u - 1, 0), np.minimum(u + 1, w - 1)
        v0, v1 = np.maximum(v - 1, 0), np.minimum(v + 1, h - 1)
        du = (self._xyz(v, u1) - self._xyz(v, u0)) / (u1 - u0).astype(np.float64)[:, None]
        dv = (self._xyz(v1, u) - self._xyz(v0, u)) / (v1 - v0).astype(np.float64)[:, None]
        normal = np.cross(du, dv)
        norm = np.linalg.norm(normal, axis=-1)
        cosine = np.abs(normal[:, 2]) / np.maximum(norm, 1e-12)
        return np.where(self._valid_depth[0][v, u] & (norm > 0), cosine, 1.0).astype(np.float32)

    def unshaded_hsv(self, band: Band) -> np.ndarray:
        """`hsv` with V divided by the shading where hue and saturation lie in `band` (they do not
        change with shading, so elsewhere no correction could bring a pixel into the band)."""
        out = self.hsv.copy()
        (h0, s0, _), (h1, s1, _) = band
        hue, saturation = self.hsv[:, :, 0], self.hsv[:, :, 1]
        v, u = np.nonzero((hue >= h0) & (hue <= h1) & (saturation >= s0) & (saturation <= s1))
        value = self.hsv[v, u, 2].astype(np.float32) / np.maximum(self.shading(v, u), MIN_SHADING)
        out[v, u, 2] = np.clip(np.rint(value), 0, 255).astype(np.uint8)
        return out

    def points(self, mask: np.ndarray) -> np.ndarray:
        """N x 3 building-frame points of the pixels in `mask` that hold a depth measurement."""
        v, u = np.nonzero(mask)
        d = self.depth[v, u].astype(np.float64)
        valid = np.isfinite(d) & (d > 0)
        u, v, d = u[valid], v[valid], d[valid]
        K = self.K
        camera = np.stack([(u - K[0, 2]) * d / K[0, 0], (v - K[1, 2]) * d / K[1, 1], d], axis=1)
        return camera @ self.X_WC[:3, :3].T + self.X_WC[:3, 3]


@dataclass(frozen=True)
class CutRegion:
    """Pixels of a class's colour cut by the image border: perhaps an object, partly in view."""

    object_class: str
    centroid: tuple[float, float, float]  # building frame, from depth (of the part in view)
    pixels: int
    box: tuple[int, int, int, int]  # its pixels' bounds in the image: x0, y0, x1, y1


@dataclass(frozen=True)
class LogoMatch:
    logo: str
    inliers: int
    corners: np.ndarray | None = None  # the template's outline in the image, for debug pictures


@dataclass
class Candidate:
    """A whole object of a class one detector found in an image, and how sure it is (`score` in (0, 1])."""

    object_class: str
    mask: np.ndarray  # bool, image-sized
    score: float
    position: tuple[float, float, float]
    label_px: float | None = None  # the height its printed logo would span in the image, if it wears one
    logo: LogoMatch | None = None
    matches: list[LogoMatch] = field(default_factory=list)
    yaw: float | None = None  # heading about the vertical, where the shape shows one (a tray's length)


Detected = tuple[list[Candidate], list[CutRegion]]


class Detector(Protocol):
    """A class's detector: the whole objects of the class in one image (each of at least `min_pixels`
    pixels), and the regions of its colour the border cuts."""

    def __call__(self, image: RGBDImage, min_pixels: int) -> Detected: ...


def size_score(measured: float, nominal: float, tolerance: float, slack: float = 0.0) -> float:
    """1 at the nominal size, 0 from `tolerance` (a fraction of it) plus `slack` (metres) away."""
    return max(0.0, 1.0 - abs(measured - nominal) / (tolerance * nominal + slack))


def colour_regions(hsv: np.ndarray, depth: np.ndarray, band: Band, min_pixels: int) -> list[np.ndarray]:
    """Connected regions of pixels within an HSV band, as boolean masks, specks under a quarter of
    `min_pixels` dropped. Depth discontinuities cut regions apart, so that a cup in front of another is its
    own region."""
    mask = cv2.inRange(hsv, np.array(band[0], np.uint8), np.array(band[1], np.uint8))
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    mask[cv2.dilate(depth_edges(depth), np.ones((3, 3), np.uint8)) > 0] = 0
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    return [labels == i for i in range(1, count) if stats[i, cv2.CC_STAT_AREA] >= min_pixels // 4]


def depth_edges(depth: np.ndarray, jump: float = 0.02) -> np.ndarray:
    """uint8 mask of pixels where depth jumps by more than `jump` metres to a neighbour."""
    d = np.where(np.isfinite(depth) & (depth > 0), depth, 1e3).astype(np.float32)
    edges = np.zeros(d.shape, np.uint8)
    edges[:, 1:] |= (np.abs(np.diff(d, axis=1)) > jump).astype(np.uint8)
    edges[1:, :] |= (np.abs(np.diff(d, axis=0)) > jump).astype(np.uint8)
    return edges


def merge_nearby(regions: list[np.ndarray], image: RGBDImage, radius: float) -> list[np.ndarray]:
    """Union regions whose 3-D centroids lie within `radius` horizontally (one object's parts).

    Largest regions first, each joining the group with the nearest centroid, so that small
    fragments cannot chain two neighbouring objects together.
    """
    groups: list[tuple[np.ndarray, np.ndarray, int]] = []  # mask, centroid, pixel count
    for region in sorted(regions, key=lambda r: int(r.sum()), reverse=True):
        xyz = image.points(region)
        if not len(xyz):
            continue
        centroid = np.median(xyz, axis=0)
        distances = [float(np.hypot(*(centroid[:2] - c[:2]))) for _, c, _ in groups]
        if distances and min(distances) < radius:
            i = int(np.argmin(distances))
            mask, c, n = groups[i]
            groups[i] = (mask | region, (c * n + centroid * len(xyz)) / (n + len(xyz)), n + len(xyz))
        else:
            groups.append((region.copy(), centroid, len(xyz)))
    return [mask for mask, _, _ in groups]


def split_cut(groups: list[np.ndarray], image: RGBDImage, object_class: str) -> Detected:
    """Regions wholly inside the image (as masks), and those the border cuts (as CutRegions)."""
    whole, cut = [], []
    for group in groups:
        band = np.zeros(group.shape, bool)
        band[:BORDER_PX + 1, :] = band[-BORDER_PX - 1:, :] = band[:, :BORDER_PX + 1] = band[:, -BORDER_PX - 1:] = True
        if not (group & band).any():
            whole.append(group)
            continue
        xyz = image.points(group)
        if len(xyz):
            centroid = tuple(float(c) for c in np.median(xyz, axis=0))
            ys, xs = np.nonzero(group)
            box = (int(xs.min()), int(ys.min()), int(xs.max()), int(ys.max()))
            cut.append(CutRegion(object_class, centroid, int(group.sum()), box))
            LOG.debug("%s region cut by the image border: %d px, centroid %s", object_class, group.sum(), centroid)
    return whole, cut


def hull(mask: np.ndarray) -> np.ndarray:
    """The mask's convex hull, filled."""
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    filled = np.zeros(mask.shape, np.uint8)
    cv2.fillPoly(filled, [cv2.convexHull(np.vstack(contours))], 1)
    return filled.astype(bool)


def fit_circle_centre(xy: np.ndarray, radius: float, start: np.ndarray) -> np.ndarray:
    """Centre of a circle of known radius through `xy` (Gauss-Newton on the radial residuals)."""
    centre = start.astype(float)
    for _ in range(15):
        diff = xy - centre
        dist = np.maximum(np.linalg.norm(diff, axis=1), 1e-6)
        residual = dist - radius
        jacobian = -diff / dist[:, None]
        step, *_ = np.linalg.lstsq(jacobian, -residual, rcond=None)
        centre += step
        if np.linalg.norm(step) < 1e-5:
            break
    return centre
