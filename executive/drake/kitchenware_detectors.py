"""Detectors of the eng2 map's kitchenware on one rendered RGB-D image (no simulator truth).

As the cup's detector (detectors.py), on the segmentation steps of vision.py: segment the image by the class's glaze (its own hue band, apart from
every other class's and from the building's greys and browns), cut regions apart at depth jumps, merge a
class's fragments, set aside regions the border cuts, then judge each region's shape in metres from its
depth pixels: how tall it stands above its lowest point and how wide it is across the line of sight (round
bodies) or its top's rectangle (the tray). A region of the right colour but the wrong shape (the PR2's
violet-free, teal-free arm; a magenta box) scores 0 and is dropped.

Centres: a round body's centre is fitted to its wall points as a circle of the known radius (vision's
Gauss-Newton fit), started behind the nearest points; the tray's is the middle of the rectangle of its rim.
Positions are reported as every detector reports them: the object's centre, half its height above its
bottom (the registry turns that into the grasp point).
"""
from __future__ import annotations

import math
from typing import Iterator

import cv2
import numpy as np

from executive.drake.kitchenware_models import BOWL, KETTLE, MUG, TRAY
from executive.drake.vision import (Band, Candidate, Detected, RGBDImage, colour_regions, fit_circle_centre, hull,
                                    merge_nearby, size_score, split_cut)

# HSV bands (OpenCV: H in [0, 180)) of the glazes under the renderer's camera-borne light.
MUG_GLAZE: Band = ((130, 120, 30), (148, 255, 255))  # violet (the cups' blue ends at 127)
BOWL_GLAZE: Band = ((83, 120, 30), (98, 255, 255))  # teal
KETTLE_GLAZE: Band = ((150, 120, 30), (170, 255, 255))  # magenta
TRAY_GLAZE: Band = ((24, 170, 40), (36, 255, 255))  # yellow, more saturated than bread (S <= 115) or wood
_BAND_PIXELS = 3  # pixel footprints: the thinnest band of a wall a circle is fitted to
# Pixels at each silhouette edge of a glazed body that fall out of its hue band: the pixel grid (and, where the
# cameras render with VTK, its FXAA) blends them with what is behind, and the camera-borne
# light leaves the grazing surface there dark. A size measured from the region comes out up to two of them
# short at each end (a bowl 8.4 cm across measured 6.2 cm at 2 m, 3.6 mm per pixel there).
_EDGE_PIXELS = 2


def _groups(image: RGBDImage, min_pixels: int, band: Band, merge_radius: float, object_class: str) -> Detected:
    """Whole regions of the band's colour (a class's fragments merged) and the ones the border cuts."""
    regions = colour_regions(image.hsv, image.depth, band, min_pixels)
    return split_cut(merge_nearby(regions, image, merge_radius), image, object_class)


def _view_axes(points: np.ndarray, camera: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors in the floor plane: along the line of sight to the points, and across it."""
    view = points[:, :2].mean(axis=0) - camera[:2]
    view /= max(float(np.linalg.norm(view)), 1e-6)
    return view, np.array([-view[1], view[0]])


def _measurable(image: RGBDImage, min_pixels: int,
                groups: list[np.ndarray]) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """The groups large enough to measure, each with its points in the world (where it has depth)."""
    for group in groups:
        if group.sum() < min_pixels:
            continue
        points = image.points(group)
        if len(points) >= min_pixels // 2:
            yield group, points


def _round_bodies(image: RGBDImage, min_pixels: int, object_class: str, band: Band, radius: float,
                  height: float, width: float, wall: tuple[float, float], wall_thickness: float = 0.0) -> Detected:
    """Regions of a round body of `radius` standing `height` tall, `width` across at its widest (handle or
    spout included, seen side on); its circle is fitted to the points `wall` (fractions of the height above
    the region's lowest point) up its wall.

    What one pixel covers at the object's distance (its footprint, range / focal length) sets how fine the
    points are: the width seen is from the outermost points, a footprint added for the half pixel at each
    edge (percentiles would trim a far object's few edge pixels, and more the farther it is), and sizes are
    judged with `_EDGE_PIXELS` footprints of slack at each end; a band of the wall thinner than `_BAND_PIXELS` footprints is widened to that (downwards from
    the highest point seen, when it would reach above it: a far bowl's rim band would hold no point), and a
    circle fits when its residuals are within a tenth of the radius or, farther away, a pixel's footprint
    plus the wall's thickness (a pixel on the rim sees its inside or its outside)."""
    groups, cut = _groups(image, min_pixels, band, 1.5 * radius + (width / 2 - radius), object_class)
    out = []
    for group, points in _measurable(image, min_pixels, groups):
        top, bottom = float(np.percentile(points[:, 2], 99)), float(np.percentile(points[:, 2], 1))
        view, across = _view_axes(points, image.camera)
        pixel = float(np.median(np.linalg.norm(points - image.camera, axis=1))) / float(image.K[1, 1])
        extent = points[:, :2] @ across
        seen_width = float(extent.max() - extent.min()) + pixel  # the edge pixels' centres lie half one in
        lost = 2 * _EDGE_PIXELS * pixel  # what the glaze's region loses of a size seen across it
        lo, hi = bottom + wall[0] * height, bottom + wall[1] * height
        if hi - lo < _BAND_PIXELS * pixel:
            hi = min(hi, top)
            lo = min(lo, hi - _BAND_PIXELS * pixel)
        body = points[(points[:, 2] >= lo) & (points[:, 2] <= hi)]
        if len(body) < 10:
            continue
        nearest = float(np.percentile(body[:, :2] @ view, 2))
        middle = float(np.median(body[:, :2] @ across))
        start = view * (nearest + radius) + across * middle
        centre = fit_circle_centre(body[:, :2], radius, start)
        # a handle or spout stands out of the circle: judge the fit by the nearer half of the residuals
        residuals = np.abs(np.linalg.norm(body[:, :2] - centre, axis=1) - radius)
        roundness = float(np.sqrt(np.mean(np.sort(residuals)[:max(1, len(residuals) // 2)] ** 2)))
        tolerance = max(0.1 * radius, pixel + wall_thickness)
        score = (size_score(top - bottom, height, 0.35, lost)
                 * max(size_score(seen_width, 2 * radius, 0.3, lost), size_score(seen_width, width, 0.3, lost))
                 * max(0.0, 1.0 - roundness / tolerance))
        if score <= 0.0:
            continue
        out.append(Candidate(object_class, hull(group), score,
                             (float(centre[0]), float(centre[1]), bottom + height / 2)))
    return out, cut


def mugs(image: RGBDImage, min_pixels: int) -> Detected:
    """Violet mugs: a round body as tall as a mug, its circle fitted below the handle's top bar."""
    return _round_bodies(image, min_pixels, "DrinkingMug", MUG_GLAZE, MUG.radius, MUG.height,
                         2 * MUG.radius + MUG.handle_reach, (0.05, 0.95))


def bowls(image: RGBDImage, min_pixels: int) -> Detected:
    """Teal bowls: low and open, their circle fitted to the rim (the top tenth of the height)."""
    return _round_bodies(image, min_pixels, "Bowl-Eating", BOWL_GLAZE, BOWL.rim_radius, BOWL.height,
                         2 * BOWL.rim_radius, (0.85, 1.0), BOWL.wall)


def kettles(image: RGBDImage, min_pixels: int) -> Detected:
    """Magenta kettles: a round body with a knob on top, its circle fitted to the wall below the spout."""
    return _round_bodies(image, min_pixels, "Kettle", KETTLE_GLAZE, KETTLE.radius, KETTLE.height,
                         2 * KETTLE.radius + KETTLE.spout_reach, (0.1, 0.3))


def _long_side_heading(rectangle) -> float:
    """The heading (rad, in [0, pi): a rectangle looks the same turned half a turn) of a rotated rectangle's
    longer side, from its corners (not OpenCV's angle convention, which has changed between versions)."""
    corners = cv2.boxPoints(rectangle)
    sides = [corners[1] - corners[0], corners[2] - corners[1]]
    longer = max(sides, key=lambda side: float(np.hypot(*side)))
    return float(math.atan2(longer[1], longer[0]) % math.pi)


def trays(image: RGBDImage, min_pixels: int) -> Detected:
    """Yellow trays: a flat rectangle of the tray's length and width, rim-high, with its knob above it."""
    groups, cut = _groups(image, min_pixels, TRAY_GLAZE, np.hypot(TRAY.length, TRAY.width) / 2, "Tray")
    out = []
    for group, points in _measurable(image, min_pixels, groups):
        bottom = float(np.percentile(points[:, 2], 1))
        top = float(np.percentile(points[:, 2], 99.5))
        flat = points[points[:, 2] <= bottom + TRAY.rim + 0.005]
        if len(flat) < 10:
            continue
        rectangle = cv2.minAreaRect(np.float32(flat[:, :2] * 1000.0))  # millimetres
        (cx, cy), (a, b), _ = rectangle
        length, width = max(a, b) / 1000.0, min(a, b) / 1000.0
        score = (size_score(length, TRAY.length, 0.25) * size_score(width, TRAY.width, 0.25)
                 * size_score(top - bottom, TRAY.height, 0.4))
        if score <= 0.0:
            continue
        out.append(Candidate("Tray", hull(group), score,
                             (cx / 1000.0, cy / 1000.0, bottom + TRAY.height / 2), yaw=_long_side_heading(rectangle)))
    return out, cut
