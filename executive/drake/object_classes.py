"""The registry of object classes the robot can look for: one entry per class, so that adding a class
touches one place.

An entry holds what the simulation and the robot need to know about every object of the class (class
knowledge, which perception may use; where a particular object stands is ground truth, which it may not):

- its **appearance model**: the body's SDF parts (visual mesh, colours, inertia, collision) and its extent;
- its **detector** (vision.Detector, the public interface perception calls): a function of one RGB-D image
  that finds whole objects of the class from colour, shape and depth alone and reports their centres;
- its **grasp**: side (the tool's x axis horizontal, towards the object, fingers closing horizontally) or
  top (the tool's x axis pointing down, the fingers closing horizontally around what sticks up), the
  height above the bottom face where the tool frame holds it, and what the held object occupies about the
  tool (for the carry posture).

Cup and Sandwich keep their models in object_models.py and their detectors in detectors.py; the eng2
map's kitchenware (DrinkingMug, Bowl-Eating, Kettle, Tray) has its models in kitchenware_models.py and its
detectors in kitchenware_detectors.py. A class with no entry is refused with one line (ObjectModelError).

Queries and the class hierarchy: an object is of its entry's class and of every ancestor (DrinkingMug is
a Cup), so a query for a class accepts objects of its registered subclasses (`detected_classes`): a
search for Cup runs the cup's and the mug's detectors and reports each detection as its own class.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable


from executive.drake import detectors
from executive.drake import kitchenware_detectors as kd
from executive.drake import kitchenware_models as km
from executive.drake.object_models import (CUP, SANDWICH, BodyModel, ObjectExtent, ObjectModelError, cup_body,
                                           sandwich_body, wedge_corners)
from executive.drake.vision import Detector
from executive.contract.world_spec import WorldObject
from knowledge.ontology import CLASS_PARENTS
from knowledge.robot_profile import PR2

SIDE = "side"
TOP = "top"


def up_in_tool(kind: str) -> tuple[float, float, float]:
    """The tool-frame axis that points up while a grasp of `kind` holds an object upright: a side grasp's
    fingers close horizontally with the tool's z axis vertical; a top grasp's tool x axis points down."""
    return (0.0, 0.0, 1.0) if kind == SIDE else (-1.0, 0.0, 0.0)


@dataclass(frozen=True)
class Grasp:
    """How the gripper holds an object of the class."""

    kind: str  # SIDE or TOP
    height: float  # m: the tool frame above the object's bottom face
    held_radius: float  # m: the object's horizontal reach about the tool frame's vertical line
    # The hand turns to the object's measured heading (Detection.yaw), so that the object sits in the hand as
    # `object_in_tool` says, as it stood: the carry then knows its outline there (a tray's box), not only a
    # circle of `held_radius` round the grasp point.
    aligned: bool = False

    def object_in_tool(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """The held object's bottom-face frame in the tool frame: (roll, pitch, yaw), translation. Upright:
        its z axis along `up_in_tool(kind)`, its bottom `height` below the tool frame."""
        if self.kind == SIDE:
            return (0.0, 0.0, 0.0), (0.0, 0.0, -self.height)
        return (0.0, -math.pi / 2, 0.0), (self.height, 0.0, 0.0)


@dataclass(frozen=True)
class ObjectClass:
    name: str  # the ontology's class (knowledge/ontology.py)
    extent: ObjectExtent
    grasp: Grasp
    body: Callable[[WorldObject], BodyModel]
    detector: Detector
    logo_height: float | None = None  # m: the printed height of the logo objects of the class wear (None: no logo),
    #                                   which the narrow camera reads (SIFT) where it is legible (legibility.py)

    @property
    def wears_logo(self) -> bool:
        return self.logo_height is not None

    def grasp_point(self, centre: tuple[float, float, float]) -> tuple[float, float, float]:
        """Where the tool frame goes for an object whose detection reports `centre` (bottom + height / 2)."""
        return (centre[0], centre[1], centre[2] - self.extent.height / 2 + self.grasp.height)


# How far above the support a top grasp's fingertips stay: the grasp planner's clearance (1 cm) and position
# tolerance (3 mm), and the 0.15 rad the tool may tilt over the finger's 1.5 cm half-width (2 mm).
TOP_GRASP_CLEARANCE = 0.015
# A flat object held from above: the tool frame as low as the fingertips, which reach below it, allow.
FLAT_GRASP_HEIGHT = PR2.arm.fingertip_reach + TOP_GRASP_CLEARANCE


# The lowest a side grasp holds anything above the surface it stands on: the palm, centred on the tool frame's
# level, keeps the grasp planner's clearance (GraspSettings.clearance, 1 cm) above the top. An object lower than
# the palm (a sandwich) is held there, by its upper part: at its middle the palm would be in the top.
SIDE_GRASP_CLEARANCE = 0.01
LOWEST_SIDE_GRASP = PR2.arm.palm_height / 2 + SIDE_GRASP_CLEARANCE


def side_grasp(height: float, held_radius: float, at: float | None = None) -> Grasp:
    """A side grasp of an object `height` tall at `at` above its bottom (default: its middle), raised to the
    lowest side grasp for an object lower than the palm."""
    return Grasp(SIDE, max(height / 2 if at is None else at, LOWEST_SIDE_GRASP), held_radius)


def _wedge_radius() -> float:
    return max(math.hypot(x, y) for x, y in wedge_corners())


CLASSES: dict[str, ObjectClass] = {entry.name: entry for entry in (
    ObjectClass("Cup", ObjectExtent(CUP.radius, CUP.height), side_grasp(CUP.height, CUP.radius), cup_body,
                detectors.cups, logo_height=CUP.label_height),
    # Flat, held from the side at the lowest side grasp: held from above (FLAT_GRASP_HEIGHT, an experiment) the
    # eng2 sandwich mission could not put it down within reach.
    ObjectClass("Sandwich", ObjectExtent(_wedge_radius(), SANDWICH.thickness, tuple(wedge_corners())),
                side_grasp(SANDWICH.thickness, _wedge_radius()), sandwich_body, detectors.sandwiches),
    ObjectClass("DrinkingMug", ObjectExtent(km.MUG.radius + km.MUG.handle_reach, km.MUG.height),
                side_grasp(km.MUG.height, km.MUG.radius + km.MUG.handle_reach, at=km.MUG.grasp_height), km.mug_body, kd.mugs),
    ObjectClass("Bowl-Eating", ObjectExtent(km.BOWL.rim_radius, km.BOWL.height),
                Grasp(TOP, km.BOWL.height - km.BOWL.pinch_depth, km.BOWL.rim_radius), km.bowl_body, kd.bowls),
    ObjectClass("Kettle", ObjectExtent(km.KETTLE.radius + km.KETTLE.spout_reach, km.KETTLE.height),
                Grasp(TOP, km.KETTLE.height - km.KETTLE.knob_height / 2, km.KETTLE.radius + km.KETTLE.spout_reach),
                km.kettle_body, kd.kettles),
    ObjectClass("Tray", ObjectExtent(math.hypot(km.TRAY.length, km.TRAY.width) / 2, km.TRAY.height,
                                     tuple((sx * km.TRAY.length / 2, sy * km.TRAY.width / 2)
                                           for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)))),
                Grasp(TOP, km.TRAY.height - km.TRAY.knob_height / 2, math.hypot(km.TRAY.length, km.TRAY.width) / 2,
                      aligned=True),
                km.tray_body, kd.trays),
)}


def object_class(name: str) -> ObjectClass:
    """The registry's entry for `name`; ObjectModelError (one line) for a class with none."""
    entry = CLASSES.get(name)
    if entry is None:
        raise ObjectModelError(f"no model of class {name!r} (known: {', '.join(CLASSES)})")
    return entry


def _is_a(name: str, ancestor: str) -> bool:
    """Whether `name` is `ancestor` or below it in the project ontology's hierarchy."""
    seen, frontier = set(), [name]
    while frontier:
        current = frontier.pop()
        if current == ancestor:
            return True
        if current not in seen:
            seen.add(current)
            frontier.extend(CLASS_PARENTS.get(current, ()))
    return False


def detected_classes(query_class: str) -> list[str]:
    """The registered classes whose objects a query for `query_class` accepts: itself and its subclasses."""
    object_class(query_class)
    return [name for name in CLASSES if _is_a(name, query_class)]


def object_model_sdf(obj: WorldObject) -> str:
    """SDF of `obj` as a free body (model `obj.name`, link "body", frame at the bottom-face centre).

    Place it by setting the body pose to (obj.position, yaw about z).
    """
    try:
        entry = object_class(obj.object_class)
    except ObjectModelError as error:
        raise ObjectModelError(f"object {obj.name!r}: {error}") from None
    body = entry.body(obj)
    return f"""<?xml version="1.0"?>
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
  <model name="{obj.name}">
    <link name="body">
      {body.inertial}
      {body.visual}
      {body.collision}
    </link>
  </model>
</sdf>
"""


def class_extent(name: str) -> ObjectExtent:
    """The extent of the class's model: every object of the class in this project has this shape."""
    return object_class(name).extent
