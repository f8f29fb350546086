"""Object detection on a rendered RGB-D image alone (never the simulator's ground truth).

Each object class has a detector that segments the image by the class's appearance (the cups'
glaze, the sandwich's bread and lettuce) and checks the candidate's metric size, measured from the
depth pixels and the camera intrinsics. Cups are then told apart by their logo, as in the paper:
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
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import cv2
import numpy as np

from executive.drake.object_models import CUP, SANDWICH, TEXTURE_DIR
from executive.contract.robot import Detection, ObjectQuery

if TYPE_CHECKING:  # perception itself needs only OpenCV and numpy
    from pydrake.math import RigidTransform

LOG = logging.getLogger(__name__)

# HSV bands (OpenCV: H in [0, 180)) of the project's object appearances under the renderer's lighting.
# The bread band's V is the surface's own lightness, corrected for shading (see _Image.unshaded_hsv).
_GLAZE = ((100, 120, 35), (127, 255, 255))
_BREAD = ((10, 35, 100), (30, 115, 255))
_LETTUCE = ((45, 120, 40), (70, 255, 255))
# The renderer's one light is carried by the camera and shines along its optical axis, so a surface's
# brightness falls with the cosine between its normal and that axis; below this cosine (grazing) the
# shading is not undone, so that dark noise is not blown up into a pale surface. View planning keeps the
# camera's axis at least this steep against the tops it searches.
MIN_SHADING = 0.2
# A region with a pixel this near the image's edge may go on beyond it: it is cut, not judged.
BORDER_PX = 2


Detector = Callable[["Perceiver", "_Image"], "tuple[list[_Candidate], list[CutRegion]]"]
"""A class's detector (executive/drake/object_classes.py names one per class): whole objects of the class in
one image, and the regions of its colour the border cuts."""


class PerceptionError(ValueError):
    """The query asks for something perception cannot look for (unknown class or logo)."""


@dataclass(frozen=True)
class LogoMatch:
    logo: str
    inliers: int
    corners: np.ndarray | None = None  # the template's outline in the image, for debug pictures


@dataclass(frozen=True)
class _Template:
    name: str
    keypoints: tuple[cv2.KeyPoint, ...]
    descriptors: np.ndarray
    size: tuple[int, int]


@dataclass(frozen=True)
class _Image:
    """One RGB-D image prepared for the class detectors."""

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

    def unshaded_hsv(self, band: tuple[tuple[int, int, int], tuple[int, int, int]]) -> np.ndarray:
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
class ImageAnalysis:
    """What one image shows: whole objects of the class, best first, and regions the border cuts."""

    detections: list[Detection]
    cut: list[CutRegion]


@dataclass
class _Candidate:
    object_class: str
    mask: np.ndarray  # bool, image-sized
    score: float
    position: tuple[float, float, float]
    label_px: float | None = None  # the height its printed logo would span in the image, if it wears one
    logo: LogoMatch | None = None
    matches: list[LogoMatch] = field(default_factory=list)
    yaw: float | None = None  # heading about the vertical, where the shape shows one (a tray's length)


def _as_matrix(X_WC: "np.ndarray | RigidTransform") -> np.ndarray:
    """Accept a pydrake RigidTransform or a 4x4 array."""
    getter = getattr(X_WC, "GetAsMatrix4", None)
    return np.asarray(getter() if getter else X_WC, dtype=float).reshape(4, 4)


def _size_score(measured: float, nominal: float, tolerance: float) -> float:
    """1 at the nominal size, falling to 0 at `tolerance` relative error."""
    return max(0.0, 1.0 - abs(measured - nominal) / (tolerance * nominal))


class Perceiver:
    """Detects cups (with their logos) and sandwiches in RGB-D images."""

    def __init__(self, logo_dir: Path = TEXTURE_DIR, min_inliers: int = 10, ratio: float = 0.8,
                 reprojection_px: float = 4.0, min_pixels: int = 150) -> None:
        self.min_inliers = min_inliers
        self.ratio = ratio
        self.reprojection_px = reprojection_px
        self.min_pixels = min_pixels
        self._sift = cv2.SIFT_create()
        self._matcher = cv2.BFMatcher(cv2.NORM_L2)
        self._templates = [self._template(path) for path in sorted(Path(logo_dir).glob("logo_*.png"))]
        if not self._templates:
            raise PerceptionError(f"no logo templates (logo_<name>.png) in {logo_dir}")
        from executive.drake.object_classes import CLASSES  # the registry refers to this module's detectors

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
               query: ObjectQuery, debug_path: Path | None = None, read_logos: bool = True) -> list[Detection]:
        """Every whole object of `query.object_class` in one RGB-D image, best first (see `analyse`)."""
        return self.analyse(rgb, depth, K, X_WC, query, debug_path, read_logos).detections

    def analyse(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray, X_WC: "np.ndarray | RigidTransform",
                query: ObjectQuery, debug_path: Path | None = None, read_logos: bool = True) -> ImageAnalysis:
        """Every whole object of `query.object_class` in one RGB-D image, best first, and the regions of
        the class's colour that the image border cuts.

        With `read_logos`, each cup carries the logo it matched (None if no logo matched clearly), so the
        caller can tell the wanted cup from the others and record those too; cups wearing `query.logo`
        come first. Without, no logo is read (an image of the wide search camera, too coarse for SIFT).
        `debug_path`: where to write an annotated PNG, if the image shows anything of the class
        (whole or cut); every detection references it.
        """
        self.check(query)
        rgb = np.ascontiguousarray(rgb[:, :, :3])
        depth = np.asarray(depth, dtype=np.float32).reshape(rgb.shape[:2])
        image = _Image(rgb, cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV), depth, np.asarray(K, dtype=float), _as_matrix(X_WC))
        from executive.drake.object_classes import detected_classes

        candidates, cut = [], []
        for object_class in detected_classes(query.object_class):  # the class and its subclasses (a mug is a cup)
            found, found_cut = self._classes[object_class].detector(self, image)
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
                                yaw=c.yaw)
                      for c in candidates]
        return ImageAnalysis(detections, cut)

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

    # -- geometry ---------------------------------------------------------------------------------

    def _regions(self, hsv: np.ndarray, depth: np.ndarray,
                 band: tuple[tuple[int, int, int], tuple[int, int, int]]) -> list[np.ndarray]:
        """Connected regions of pixels within an HSV band, as boolean masks, small specks dropped.

        Depth discontinuities cut regions apart, so that a cup in front of another is its own region.
        """
        mask = cv2.inRange(hsv, np.array(band[0], np.uint8), np.array(band[1], np.uint8))
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
        mask[cv2.dilate(self._depth_edges(depth), np.ones((3, 3), np.uint8)) > 0] = 0
        count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
        return [labels == i for i in range(1, count) if stats[i, cv2.CC_STAT_AREA] >= self.min_pixels // 4]

    @staticmethod
    def _depth_edges(depth: np.ndarray, jump: float = 0.02) -> np.ndarray:
        """uint8 mask of pixels where depth jumps by more than `jump` metres to a neighbour."""
        d = np.where(np.isfinite(depth) & (depth > 0), depth, 1e3).astype(np.float32)
        edges = np.zeros(d.shape, np.uint8)
        edges[:, 1:] |= (np.abs(np.diff(d, axis=1)) > jump).astype(np.uint8)
        edges[1:, :] |= (np.abs(np.diff(d, axis=0)) > jump).astype(np.uint8)
        return edges

    @staticmethod
    def _merge_nearby(regions: list[np.ndarray], image: _Image, radius: float) -> list[np.ndarray]:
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

    @staticmethod
    def _split_cut(groups: list[np.ndarray], image: _Image, object_class: str) -> tuple[list[np.ndarray], list[CutRegion]]:
        """Regions wholly inside the image, and those the border cuts (as CutRegions)."""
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

    @staticmethod
    def _hull(mask: np.ndarray) -> np.ndarray:
        contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        filled = np.zeros(mask.shape, np.uint8)
        cv2.fillPoly(filled, [cv2.convexHull(np.vstack(contours))], 1)
        return filled.astype(bool)

    @staticmethod
    def _fit_circle_centre(xy: np.ndarray, radius: float, start: np.ndarray) -> np.ndarray:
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

    # -- class detectors --------------------------------------------------------------------------

    def _cups(self, image: _Image) -> tuple[list[_Candidate], list[CutRegion]]:
        """Glaze-coloured regions of a cup's size and round shape; the label hole is closed by the hull."""
        depth = image.depth
        out = []
        groups, cut = self._split_cut(self._merge_nearby(self._regions(image.hsv, depth, _GLAZE), image,
                                                         1.5 * CUP.radius), image, "Cup")
        for group in groups:
            if group.sum() < self.min_pixels:
                continue
            region = self._hull(group)
            glaze = image.points(group)
            if len(glaze) < self.min_pixels // 2:
                continue
            top = float(np.percentile(glaze[:, 2], 98))
            height = top - float(np.percentile(glaze[:, 2], 2))
            start = glaze[:, :2].mean(axis=0)
            view = start - image.camera[:2]
            view /= max(float(np.linalg.norm(view)), 1e-6)
            centre = self._fit_circle_centre(glaze[:, :2], CUP.radius, start + 0.5 * CUP.radius * view)
            # Silhouette width across the line of sight, and how well the surface fits the cup's circle.
            across = glaze[:, :2] @ np.array([-view[1], view[0]])
            width = float(np.percentile(across, 98) - np.percentile(across, 2))
            roundness = float(np.sqrt(np.mean((np.linalg.norm(glaze[:, :2] - centre, axis=1) - CUP.radius) ** 2)))
            score = (_size_score(width, 2 * CUP.radius, 0.4) * _size_score(height, CUP.height, 0.6)
                     * max(0.0, 1.0 - roundness / (0.1 * CUP.radius)))
            LOG.debug("cup candidate: %d px, width %.3f m, height %.3f m, roundness %.4f m, score %.2f",
                      group.sum(), width, height, roundness, score)
            if score <= 0.0:
                continue
            distance = float(np.median(depth[group & np.isfinite(depth)]))
            out.append(_Candidate("Cup", region, score, (float(centre[0]), float(centre[1]), top - CUP.height / 2),
                                  label_px=CUP.label_height * float(image.K[1, 1]) / distance))
        return out, cut

    def _read_logo(self, gray: np.ndarray, candidate: _Candidate) -> None:
        """Match the logos on the candidate's region; accept one that is matched well and clearly better
        than any other logo."""
        candidate.matches = self.match_logos(
            gray, cv2.dilate(candidate.mask.astype(np.uint8), np.ones((9, 9), np.uint8)) > 0, candidate.label_px)
        best, runner_up = candidate.matches[0], candidate.matches[1] if len(candidate.matches) > 1 else None
        if best.inliers >= self.min_inliers and (runner_up is None or best.inliers >= 2 * runner_up.inliers):
            candidate.logo = best

    def _sandwiches(self, image: _Image) -> tuple[list[_Candidate], list[CutRegion]]:
        """Pale bread-coloured regions whose top face has a sandwich's area, and that are flat.

        Paleness is judged on the unshaded image: from the head, a sandwich a metre along a counter is
        seen so obliquely that its top face is rendered darker than the bread band, and without the
        top face there is no area to measure. Lettuce along the edge raises the score; a view from
        straight above may not show it.
        """
        lettuce = cv2.inRange(image.hsv, np.array(_LETTUCE[0], np.uint8), np.array(_LETTUCE[1], np.uint8)) > 0
        out = []
        groups, cut = self._split_cut(self._merge_nearby(self._regions(image.unshaded_hsv(_BREAD), image.depth, _BREAD),
                                                         image, SANDWICH.leg), image, "Sandwich")
        for group in groups:
            if group.sum() < self.min_pixels:
                continue
            around = self._hull(cv2.dilate(group.astype(np.uint8), np.ones((15, 15), np.uint8)) > 0)
            region = self._hull(group | (lettuce & around))
            xyz = image.points(group)
            if len(xyz) < self.min_pixels // 2:
                continue
            top = float(np.percentile(xyz[:, 2], 98))
            thickness = top - float(np.percentile(xyz[:, 2], 2))
            upper = xyz[xyz[:, 2] > top - 0.01]  # the top slice of bread
            if thickness > 2 * SANDWICH.thickness or len(upper) < 3:
                continue
            hull = cv2.convexHull(np.float32(upper[:, :2] * 1000.0))  # millimetres
            moments = cv2.moments(hull)
            if moments["m00"] <= 0:
                continue
            area = moments["m00"] * 1e-6
            centre = (moments["m10"] / moments["m00"] / 1000.0, moments["m01"] / moments["m00"] / 1000.0)
            with_lettuce = bool((cv2.dilate(group.astype(np.uint8), np.ones((7, 7), np.uint8)) > 0)[lettuce].any())
            score = _size_score(area, SANDWICH.leg ** 2 / 2, 0.6) * (1.0 if with_lettuce else 0.8)
            LOG.debug("sandwich candidate: %d px, top area %.4f m2, thickness %.3f m, lettuce %s, score %.2f",
                      region.sum(), area, thickness, with_lettuce, score)
            if score > 0.0:
                out.append(_Candidate("Sandwich", region, score, (centre[0], centre[1], top - SANDWICH.thickness / 2)))
        return out, cut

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
    def _draw(rgb: np.ndarray, candidates: list[_Candidate], cut: list[CutRegion], path: Path) -> None:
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
