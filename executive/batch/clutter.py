"""Clutter for the placement sweep: other objects on the top the sought one stands on, drawn from the seed.

A sample's clutter comes from its own generator (seed, sample, CLUTTER_STREAM), apart from the draw of the
object, the start and the delivery (knowledge/placement.py), so that a sweep with `--clutter` puts the sought
object, the robot and the delivery where the same sweep without it does. What may stand beside the sought
object (`clutter_kinds`): objects of every modelled class that a query for the sought class neither accepts nor
is accepted by (a mug beside a sought cup would be a cup too), and, when the task wants a logo, objects of the
sought class wearing each other logo. The first clutter object stands between the sought one and the stance
that reaches it, a little to one side, so that it partly hides it from there (`partly_hiding`), where the top
has room for it there; the others anywhere on the top. Each stands on the top whole, its circle (its class's reach) `GAP` clear of every other
object's and of what stands on or through the top; one that finds no such spot in MAX_TRIES draws is left out.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from knowledge.placement import Outline, SupportSurface, SurfacePoint
from knowledge.relations import point_in_box

CLUTTER_STREAM = 29  # the third entry of the clutter generator's seed sequence
GAP = 0.02  # m between two objects' outlines
MAX_TRIES = 500
HIDING_BEARING = (math.radians(15.0), math.radians(60.0))  # the first clutter object's bearing off the line of sight
HIDING_TRIES = 50  # draws of that bearing before the first object may stand anywhere (the sought one at the edge)


@dataclass(frozen=True)
class ClutterKind:
    """One kind of object clutter may be: its class, its logo (None: none), its circle's radius."""

    object_class: str
    logo: str | None
    radius: float


def clutter_kinds(sought_class: str, logo: str | None) -> list[ClutterKind]:
    """What may stand beside an object of `sought_class` sought (with `logo`, if given): see the module docstring."""
    from executive.drake.object_classes import CLASSES, detected_classes  # Drake's registry of modelled classes
    from executive.drake.object_models import logo_names

    accepted = set(detected_classes(sought_class))
    kinds = [ClutterKind(name, None, entry.extent.radius) for name, entry in CLASSES.items()
             if name not in accepted and sought_class not in detected_classes(name)]
    if logo is not None:
        kinds += [ClutterKind(sought_class, other, CLASSES[sought_class].extent.radius)
                  for other in logo_names() if other != logo]
    return kinds


def clutter_generator(seed: int, index: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence((seed, index, CLUTTER_STREAM)))


def draw_clutter(surface: SupportSurface, sought: SurfacePoint, sought_radius: float, count: int,
                 kinds: Sequence[ClutterKind], rng: np.random.Generator) -> list[dict[str, Any]]:
    """`count` clutter objects (fewer where the top has no room) as scenario world objects on the sought one's top."""
    size = surface.furniture.size
    half = (size.depth / 2, size.width / 2)
    placed: list[tuple[float, float, float]] = [(*sought.at, sought_radius)]  # (dx, dy, radius) in the top's frame
    objects: list[dict[str, Any]] = []
    for k in range(count):
        kind = kinds[int(rng.integers(len(kinds)))]
        spot = None
        for attempt in range(MAX_TRIES):
            dx, dy = partly_hiding(surface, sought, sought_radius, kind.radius, rng) if k == 0 and attempt < HIDING_TRIES else \
                (float(rng.uniform(-half[0], half[0])), float(rng.uniform(-half[1], half[1])))
            if _free(surface, half, placed, dx, dy, kind.radius):
                spot = (dx, dy)
                break
        if spot is None:
            continue
        placed.append((*spot, kind.radius))
        objects.append({"name": f"clutter-{k + 1}", "class": kind.object_class,
                        **({"logo": kind.logo} if kind.logo else {}), "on": surface.furniture.name,
                        "at": [round(v, 4) for v in spot], "yaw": round(float(rng.uniform(0.0, 360.0)), 2)})
    return objects


def partly_hiding(surface: SupportSurface, sought: SurfacePoint, sought_radius: float, radius: float,
                  rng: np.random.Generator) -> tuple[float, float]:
    """A spot beside the sought object on the side of the stance that reaches it, off the line of sight by a
    bearing drawn from HIDING_BEARING (either side), its outline GAP from the sought one's."""
    stance = surface.stance_for(*sought.at)
    x, y = surface.to_building(*sought.at)
    towards = math.atan2(stance.y - y, stance.x - x) if stance is not None else float(rng.uniform(0, 2 * math.pi))
    bearing = towards - surface.furniture.pose.yaw + float(rng.choice((-1.0, 1.0))) * float(rng.uniform(*HIDING_BEARING))
    distance = sought_radius + radius + GAP
    return (sought.at[0] + distance * math.cos(bearing), sought.at[1] + distance * math.sin(bearing))


def _free(surface: SupportSurface, half: tuple[float, float], placed: Sequence[tuple[float, float, float]],
          dx: float, dy: float, radius: float) -> bool:
    if not Outline(radius).on_top(dx, dy, 0.0, *half):
        return False
    if any(math.hypot(dx - px, dy - py) < radius + pr + GAP for px, py, pr in placed):
        return False
    x, y = surface.to_building(dx, dy)
    return not any(point_in_box(x, y, pose, size, radius) for pose, size in surface.covered)
