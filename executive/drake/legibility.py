"""Whether the narrow camera can read an object's logo from a view: a logo is judged only where it is legible.

A logo printed upright on an object's wall, `logo_height` tall, seen from a camera at range r whose line of
sight drops by the angle e below the horizontal, spans about f h cos(e) / r pixels in height (f: the focal
length in pixels; the wall is vertical, so the drop foreshortens it by cos e; the logo repeats around the wall,
so one copy always faces the camera within a quarter turn of the wall, which narrows it but does not shorten
it). SIFT matches it when that height is at least the camera's `logo_min_px` and the obliquity e at most its
`logo_max_obliquity` (beyond, the template's keypoints no longer match the foreshortened print): the reading
limits the robot profile keeps for its narrow camera, measured by `benchmarks/bench_sim.py --legibility`.
Farther than the range that gives `logo_min_px`, or closer than the obliquity allows (the head looks down
more steeply the nearer the object), a view cannot tell one logo from another, and what it shows says nothing
about the logo.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from knowledge.robot_profile import CameraProfile


@dataclass(frozen=True)
class LogoView:
    """How a logo appears from one camera position: its image height (px) and the line of sight's obliquity (rad)."""

    image_height: float
    obliquity: float

    def legible(self, camera: CameraProfile) -> bool:
        """Whether `camera` reads a logo seen so (False for a camera that reads none)."""
        if camera.logo_min_px is None:
            return False
        return self.image_height >= camera.logo_min_px and self.obliquity <= camera.logo_max_obliquity


def logo_view(camera_xyz: Sequence[float], logo_centre: Sequence[float], logo_height: float,
              focal_px: float) -> LogoView:
    """The view of an upright logo centred at `logo_centre` from a camera at `camera_xyz` (building frame)."""
    dx, dy, dz = (float(logo_centre[k]) - float(camera_xyz[k]) for k in range(3))
    horizontal = math.hypot(dx, dy)
    distance = math.sqrt(horizontal ** 2 + dz ** 2)
    if distance < 1e-9:
        return LogoView(0.0, math.pi / 2)
    return LogoView(focal_px * logo_height * horizontal / distance ** 2, math.atan2(abs(dz), horizontal))


def legible_ranges(camera: CameraProfile, logo_height: float, drop: float) -> tuple[float, float] | None:
    """The horizontal distances from the camera at which a logo `drop` metres below it is legible, (nearest,
    farthest), or None if none is: the obliquity sets the nearest (drop / tan(max)), the image height the
    farthest (the larger root of f h d = p (d^2 + drop^2))."""
    if camera.logo_min_px is None:
        return None
    nearest = abs(drop) / math.tan(camera.logo_max_obliquity)
    fh, p = camera.focal_px * logo_height, camera.logo_min_px
    discriminant = fh ** 2 - 4 * p ** 2 * drop ** 2
    if discriminant < 0:
        return None
    farthest = (fh + math.sqrt(discriminant)) / (2 * p)
    return (nearest, farthest) if nearest <= farthest else None
