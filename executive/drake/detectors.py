"""Detectors of the project's own classes, Cup and Sandwich, on one rendered RGB-D image (no simulator truth).

Each segments the image by the class's appearance (the cups' glaze, the sandwich's bread and lettuce) and
checks the candidate's metric size, measured from the depth pixels and the camera intrinsics; a cup also
reports how tall its printed logo spans in the image, so that perception can read it (SIFT). Positions are
the object's centre, half its height above its bottom (the registry turns that into the grasp point).
"""
from __future__ import annotations

import logging

import cv2
import numpy as np

from executive.drake.object_models import CUP, SANDWICH
from executive.drake.vision import (Band, Candidate, Detected, RGBDImage, colour_regions, fit_circle_centre, hull,
                                    merge_nearby, size_score, split_cut)

LOG = logging.getLogger(__name__)

# HSV bands (OpenCV: H in [0, 180)) of the project's object appearances under the renderer's lighting.
# The bread band's V is the surface's own lightness, corrected for shading (see RGBDImage.unshaded_hsv).
GLAZE: Band = ((100, 120, 35), (127, 255, 255))
BREAD: Band = ((10, 35, 100), (30, 115, 255))
LETTUCE: Band = ((45, 120, 40), (70, 255, 255))


def cups(image: RGBDImage, min_pixels: int) -> Detected:
    """Glaze-coloured regions of a cup's size and round shape; the label hole is closed by the hull."""
    depth = image.depth
    out = []
    groups, cut = split_cut(merge_nearby(colour_regions(image.hsv, depth, GLAZE, min_pixels), image,
                                         1.5 * CUP.radius), image, "Cup")
    for group in groups:
        if group.sum() < min_pixels:
            continue
        region = hull(group)
        glaze = image.points(group)
        if len(glaze) < min_pixels // 2:
            continue
        top = float(np.percentile(glaze[:, 2], 98))
        height = top - float(np.percentile(glaze[:, 2], 2))
        start = glaze[:, :2].mean(axis=0)
        view = start - image.camera[:2]
        view /= max(float(np.linalg.norm(view)), 1e-6)
        centre = fit_circle_centre(glaze[:, :2], CUP.radius, start + 0.5 * CUP.radius * view)
        # Silhouette width across the line of sight, and how well the surface fits the cup's circle.
        across = glaze[:, :2] @ np.array([-view[1], view[0]])
        width = float(np.percentile(across, 98) - np.percentile(across, 2))
        roundness = float(np.sqrt(np.mean((np.linalg.norm(glaze[:, :2] - centre, axis=1) - CUP.radius) ** 2)))
        score = (size_score(width, 2 * CUP.radius, 0.4) * size_score(height, CUP.height, 0.6)
                 * max(0.0, 1.0 - roundness / (0.1 * CUP.radius)))
        LOG.debug("cup candidate: %d px, width %.3f m, height %.3f m, roundness %.4f m, score %.2f",
                  group.sum(), width, height, roundness, score)
        if score <= 0.0:
            continue
        distance = float(np.median(depth[group & np.isfinite(depth)]))
        out.append(Candidate("Cup", region, score, (float(centre[0]), float(centre[1]), top - CUP.height / 2),
                             label_px=CUP.label_height * float(image.K[1, 1]) / distance))
    return out, cut


def sandwiches(image: RGBDImage, min_pixels: int) -> Detected:
    """Pale bread-coloured regions whose top face has a sandwich's area, and that are flat.

    Paleness is judged on the unshaded image: from the head, a sandwich a metre along a counter is
    seen so obliquely that its top face is rendered darker than the bread band, and without the
    top face there is no area to measure. Lettuce along the edge raises the score; a view from
    straight above may not show it.
    """
    lettuce = cv2.inRange(image.hsv, np.array(LETTUCE[0], np.uint8), np.array(LETTUCE[1], np.uint8)) > 0
    out = []
    groups, cut = split_cut(merge_nearby(colour_regions(image.unshaded_hsv(BREAD), image.depth, BREAD, min_pixels),
                                         image, SANDWICH.leg), image, "Sandwich")
    for group in groups:
        if group.sum() < min_pixels:
            continue
        around = hull(cv2.dilate(group.astype(np.uint8), np.ones((15, 15), np.uint8)) > 0)
        region = hull(group | (lettuce & around))
        xyz = image.points(group)
        if len(xyz) < min_pixels // 2:
            continue
        top = float(np.percentile(xyz[:, 2], 98))
        thickness = top - float(np.percentile(xyz[:, 2], 2))
        upper = xyz[xyz[:, 2] > top - 0.01]  # the top slice of bread
        if thickness > 2 * SANDWICH.thickness or len(upper) < 3:
            continue
        outline = cv2.convexHull(np.float32(upper[:, :2] * 1000.0))  # millimetres
        moments = cv2.moments(outline)
        if moments["m00"] <= 0:
            continue
        area = moments["m00"] * 1e-6
        centre = (moments["m10"] / moments["m00"] / 1000.0, moments["m01"] / moments["m00"] / 1000.0)
        with_lettuce = bool((cv2.dilate(group.astype(np.uint8), np.ones((7, 7), np.uint8)) > 0)[lettuce].any())
        score = size_score(area, SANDWICH.leg ** 2 / 2, 0.6) * (1.0 if with_lettuce else 0.8)
        LOG.debug("sandwich candidate: %d px, top area %.4f m2, thickness %.3f m, lettuce %s, score %.2f",
                  region.sum(), area, thickness, with_lettuce, score)
        if score > 0.0:
            out.append(Candidate("Sandwich", region, score, (centre[0], centre[1], top - SANDWICH.thickness / 2)))
    return out, cut
