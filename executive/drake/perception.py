"""Object detection on a rendered RGB-D image alone (never the simulator's ground truth).

Each object class has a detector (the registry's, executive/drake/object_classes.py, on the interface of
vision.py) that segments the image by the class's appearance and checks the candidate's metric size,
measured from the depth pixels and the camera intrinsics. Cups are then told apart by their logo, as in the paper:
SIFT keypoints matched to each logo template (Lowe's ratio test), a RANSAC homography, and the
inlier count as the score, with a threshold that accepts the wanted logo and rejects the others.
Positions are the object's centre in the building frame, back-projected from depth through K and
the camera pose X_WC.

A region of a class's colour that touches the image border may be an object partly out of view: it is
not judged (its size would be wrong) but reported as cut, with its 3-D centroid, so that the robot can
look again centred on it.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import cv2
import numpy as np

from executive.contract.robot import Detection, ObjectQuery
from executive.drake.object_classes import CLASSES, detected_classes
from executive.drake.object_models import TEXTURE_DIR, ObjectExtent
from executive.drake.vision import Candidate, CutRegion, LogoMatch, RGBDImage
from knowledge.robot_profile import PR2

if TYPE_CHECKING:  # perception itself needs only OpenCV and numpy
    from pydrake.math import RigidTransform

LOG = logging.getLogger(__name__)

# Of an object's smallest silhouette, the part an image must show for its detector to judge it: the rest may stand
# behind another object or fall outside its colour band (shaded, or a part of another colour; the silhouette is
# taken at the class's farthest reach, a kettle's spout, a tray's handles); and the fewest pixels whose depth points
# still give a size (the detectors' check).
VISIBLE_FRACTION = 0.25
MEASURABLE_PX = 20


def smallest_silhouette(extent: ObjectExtent) -> float:
    """The least area (m^2) an object of `extent` shows a camera level with it, over every heading: its narrowest
    width (a round body's diameter; a polygon's least width across) times its height."""
    if not extent.corners:
        return 2 * extent.radius * extent.height
    corners = np.asarray(extent.corners, dtype=float)
    widths = []
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        edge = b - a
        normal = np.array([-edge[1], edge[0]]) / max(float(np.linalg.norm(edge)), 1e-12)
        projected = corners @ normal
        widths.append(float(projected.max() - projected.min()))
    return min(widths) * extent.height


def min_pixels(extent: ObjectExtent, focal_px: float, max_range: float) -> int:
    """The fewest pixels a region needs to be judged as an object of `extent`: VISIBLE_FRACTION of its smallest
    silhouette at `max_range` (the farthest the camera measures depth, so the farthest the view planner's looks can
    size an object at), in an image of focal length `focal_px`; never fewer than MEASURABLE_PX."""
    return max(MEASURABLE_PX, int(VISIBLE_FRACTION * smallest_silhouette(extent) * (focal_px / max_range) ** 2))


SEARCH_DEPTH_MAX = PR2.search_camera.depth_max  # m: what an image's region sizes are judged for, unless told


class PerceptionError(ValueError):
    """The query asks for something perception cannot look for (unknown class or logo)."""


@dataclass(frozen=True)
class _Template:
    name: str
    keypoints: tuple[cv2.KeyPoint, ...]
    descriptors: np.ndarray
    size: tuple[int, int]


@dataclass(frozen=True)
class ImageAnalysis:
    """What one image shows: whole objects of the class, best first, and regions the border cuts."""

    detections: list[Detection]
    cut: list[CutRegion]


def _as_matrix(X_WC: "np.ndarray | RigidTransform") -> np.ndarray:
    """Accept a pydrake RigidTransform or a 4x4 array."""
    getter = getattr(X_WC, "GetAsMatrix4", None)
    return np.asarray(getter() if getter else X_WC, dtype=float).reshape(4, 4)


class Perceiver:
    """Detects cups (with their logos) and sandwiches in RGB-D images."""

    def __init__(self, logo_dir: Path = TEXTURE_DIR, min_inliers: int = 10, ratio: float = 0.8,
                 reprojection_px: float = 4.0) -> None:
        self.min_inliers = min_inliers
        self.ratio = ratio
        self.reprojection_px = reprojection_px
        self._sift = cv2.SIFT_create()
        self._matcher = cv2.BFMatcher(cv2.NORM_L2)
        self._templates = [self._template(path) for path in sorted(Path(logo_dir).glob("logo_*.png"))]
        if not self._templates:
            raise PerceptionError(f"no logo templates (logo_<name>.png) in {logo_dir}")
        self._classes = CLASSES

    @property
    def logos(self) -> list[str]:
        return [t.name for t in self._templates]

    def _template(self, path: Path) -> _Template:
        image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        if image is None:
            raise PerceptionError(f"{path} is not a readable image")
        image = cv2.resize(image, (256, 256), interpolation=cv2.INTER_AREA)
        keypoints, descriptors = self._sift.detectAndCompute(image, None)
        return _Template(path.stem.removeprefix("logo_"), tuple(keypoints), descriptors, image.shape[::-1])

    # -- public -----------------------------------------------------------------------------------

    def check(self, query: ObjectQuery) -> None:
        """Raise PerceptionError if the query names a class or logo perception cannot look for."""
        if query.object_class not in self._classes:
            raise PerceptionError(f"no detector for class {query.object_class!r} (known: {', '.join(self._classes)})")
        if query.logo is not None and query.logo not in self.logos:
            raise PerceptionError(f"unknown logo {query.logo!r} (known: {', '.join(self.logos)})")

    def reads_logos(self, object_class: str) -> bool:
        """Whether objects of the class wear a logo that `analyse` can read (a cup's)."""
        return self._classes[object_class].wears_logo

    def detect(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray, X_WC: "np.ndarray | RigidTransform",
               query: ObjectQuery, debug_path: Path | None = None, read_logos: bool = True,
               max_range: float = SEARCH_DEPTH_MAX) -> list[Detection]:
        """Every whole object of `query.object_class` in one RGB-D image, best first (see `analyse`)."""
        return self.analyse(rgb, depth, K, X_WC, query, debug_path, read_logos, max_range).detections

    def analyse(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray, X_WC: "np.ndarray | RigidTransform",
                query: ObjectQuery, debug_path: Path | None = None, read_logos: bool = True,
                max_range: float = SEARCH_DEPTH_MAX) -> ImageAnalysis:
        """Every whole object of `query.object_class` in one RGB-D image, best first, and the regions of
        the class's colour that the image border cuts.

        With `read_logos`, each cup carries the logo it matched (None if no logo matched clearly), so the
        caller can tell the wanted cup from the others and record those too; cups wearing `query.logo`
        come first. Without, no logo is read (an image of the wide search camera, too coarse for SIFT).
        `debug_path`: where to write an annotated PNG, if the image shows anything of the class
        (whole or cut); every detection references it. `max_range`: the camera's depth range, which sets the
        fewest pixels each class's region needs (`min_pixels`).
        """
        self.check(query)
        rgb = np.ascontiguousarray(rgb[:, :, :3])
        depth = np.asarray(depth, dtype=np.float32).reshape(rgb.shape[:2])
        image = RGBDImage(rgb, cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV), depth, np.asarray(K, dtype=float),
                          _as_matrix(X_WC))
        candidates, cut = [], []
        for object_class in detected_classes(query.object_class):  # the class and its subclasses (a mug is a cup)
            entry = self._classes[object_class]
            found, found_cut = entry.detector(image, min_pixels(entry.extent, float(image.K[1, 1]), max_range))
            candidates += found
            cut += found_cut
        if read_logos and any(c.label_px for c in candidates):
            gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
            for candidate in candidates:
                if candidate.label_px:
                    self._read_logo(gray, candidate)
        candidates.sort(key=lambda c: (query.logo is not None and c.logo is not None and c.logo.logo == query.logo,
                                       c.score), reverse=True)
        if debug_path is not None and (candidates or cut):
            self._draw(rgb, candidates, cut, debug_path)
        detections = [Detection(object_class=c.object_class, score=round(c.score, 4), position=c.position,
                                logo=c.logo.logo if c.logo else None,
                                logo_score=float(c.logo.inliers) if c.logo else 0.0, image_path=debug_path,
                                yaw=c.yaw, size=self._box_of(c.object_class))
                      for c in candidates]
        return ImageAnalysis(detections, cut)

    def _box_of(self, object_class: str) -> tuple[float, float, float]:
        """The box an object of the class fills whatever its heading: as wide as its outline's farthest reach."""
        extent = self._classes[object_class].extent
        return (2 * extent.radius, 2 * extent.radius, extent.height)

    def match_logos(self, gray: np.ndarray, mask: np.ndarray, label_px: float | None = None) -> list[LogoMatch]:
        """SIFT-match every logo template in `gray` within `mask`; sorted by inlier count.

        `label_px`: the printed logo's expected height in pixels (from depth); the region is
        magnified so the logo spans about 200 px, and fits whose size disagrees are rejected.
        """
        ys, xs = np.nonzero(mask)
        x0, y0, x1, y1 = xs.min(), ys.min(), xs.max() + 1, ys.max() + 1
        scale = float(np.clip(200.0 / label_px, 1.0, 3.0)) if label_px else 1.0
        crop = cv2.resize(gray[y0:y1, x0:x1], None, fx=scale, fy=scale, interpolation=cv2.INTER_CUBIC)
        crop_mask = cv2.resize(mask[y0:y1, x0:x1].astype(np.uint8) * 255, crop.shape[::-1],
                               interpolation=cv2.INTER_NEAREST)
        keypoints, descriptors = self._sift.detectAndCompute(crop, crop_mask)
        points = np.float32([k.pt for k in keypoints]).reshape(-1, 2) / scale + np.float32([x0, y0])
        results = [self._match(t, points, descriptors, label_px) for t in self._templates]
        return sorted(results, key=lambda m: m.inliers, reverse=True)

    # -- logos ------------------------------------------------------------------------------------

    def _read_logo(self, gray: np.ndarray, candidate: Candidate) -> None:
        """Match the logos on the candidate's region; accept one that is matched well and clearly better
        than any other logo."""
        candidate.matches = self.match_logos(
            gray, cv2.dilate(candidate.mask.astype(np.uint8), np.ones((9, 9), np.uint8)) > 0, candidate.label_px)
        best, runner_up = candidate.matches[0], candidate.matches[1] if len(candidate.matches) > 1 else None
        if best.inliers >= self.min_inliers and (runner_up is None or best.inliers >= 2 * runner_up.inliers):
            candidate.logo = best

    # -- SIFT -------------------------------------------------------------------------------------

    def _match(self, template: _Template, points: np.ndarray, descriptors: np.ndarray | None,
               label_px: float | None) -> LogoMatch:
        if descriptors is None or len(points) < 4:
            return LogoMatch(template.name, 0)
        # Image -> template: the cup repeats its logo, so one template feature may rightly match
        # two image features, which a template -> image ratio test would throw away.
        pairs = self._matcher.knnMatch(descriptors, template.descriptors, k=2)
        good = [p[0] for p in pairs if len(p) == 2 and p[0].distance < self.ratio * p[1].distance]
        if len(good) < 4:
            return LogoMatch(template.name, 0)
        src = np.float32([template.keypoints[m.trainIdx].pt for m in good]).reshape(-1, 1, 2)
        dst = points[[m.queryIdx for m in good]].reshape(-1, 1, 2)
        w, h = template.size
        outline = np.float32([[0, 0], [w, 0], [w, h], [0, h]]).reshape(-1, 1, 2)
        # Two copies of the logo may be in view, each half turned away: when the consensus mixes
        # them into an implausible outline, drop its inliers and fit the rest.
        for _ in range(3):
            if len(src) < 4:
                break
            H, inlier_mask = cv2.findHomography(src, dst, cv2.USAC_ACCURATE, self.reprojection_px)
            if H is None:
                break
            corners = cv2.perspectiveTransform(outline, H).reshape(-1, 2)
            inliers = inlier_mask.ravel().astype(bool)
            if self._plausible(corners, label_px):
                return LogoMatch(template.name, int(inliers.sum()), corners)
            src, dst = src[~inliers], dst[~inliers]
        return LogoMatch(template.name, 0)

    @staticmethod
    def _plausible(corners: np.ndarray, label_px: float | None) -> bool:
        """A logo seen on a cup: an unmirrored convex quad, about as tall as depth predicts."""
        if not cv2.isContourConvex(corners.astype(np.float32).reshape(-1, 1, 2)):
            return False
        edge = np.diff(np.vstack([corners, corners[:1]]), axis=0)
        if edge[0, 0] * edge[1, 1] - edge[0, 1] * edge[1, 0] <= 0:  # y points down: unmirrored turns clockwise
            return False
        if label_px is None:
            return True
        height = 0.5 * (np.linalg.norm(edge[1]) + np.linalg.norm(edge[3]))
        width = 0.5 * (np.linalg.norm(edge[0]) + np.linalg.norm(edge[2]))
        # Yaw foreshortens the width only, so it may shrink but not grow.
        return 0.65 * label_px < height < 1.5 * label_px and width < 1.5 * label_px

    # -- debug pictures ---------------------------------------------------------------------------

    @staticmethod
    def _draw(rgb: np.ndarray, candidates: list[Candidate], cut: list[CutRegion], path: Path) -> None:
        canvas = cv2.cvtColor(np.ascontiguousarray(rgb[:, :, :3]), cv2.COLOR_RGB2BGR)
        for region in cut:
            x0, y0, x1, y1 = region.box
            cv2.rectangle(canvas, (x0, y0), (x1, y1), (0, 140, 255), 2)
            cv2.putText(canvas, f"{region.object_class} cut", (x0, max(12, y0 - 6)), cv2.FONT_HERSHEY_SIMPLEX, 0.5,
                        (0, 140, 255), 1, cv2.LINE_AA)
        for c in candidates:
            ys, xs = np.nonzero(c.mask)
            x0, y0, x1, y1 = int(xs.min()), int(ys.min()), int(xs.max()), int(ys.max())
            cv2.rectangle(canvas, (x0, y0), (x1, y1), (0, 255, 0), 2)
            label = f"{c.object_class} {c.score:.2f}"
            if c.logo is not None:
                label += f" {c.logo.logo}:{c.logo.inliers}"
                if c.logo.corners is not None:
                    cv2.polylines(canvas, [c.logo.corners.astype(np.int32)], True, (0, 200, 255), 2)
            cv2.putText(canvas, label, (x0, max(12, y0 - 6)), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 255, 0), 1, cv2.LINE_AA)
        path.parent.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(path), canvas)
        LOG.info("wrote perception picture %s", path)
