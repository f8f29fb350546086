"""The robot's physical numbers in one place: footprint, arm reach, head camera, standoffs.

Everything that depends on the robot's body reads it from here — the building loader (where places
stand, which doors the robot can pass), the occupancy grid (the footprint it plans with), the trees
(how close to stand, when a logo is worth a closer look) and the simulation (the two head cameras it
renders, where it presses the elevator's call panel). Values are those of the project's PR2
(drake_models/pr2/pr2.urdf); tests/test_robot_profile.py checks them against the model's kinematics,
so a changed model cannot silently disagree with the numbers the planners use.

Derived figures (the widest turning circle, the narrowest passable door, the place standoff) are
properties, computed from the measured ones rather than stored beside them.
"""
from __future__ import annotations

import bisect
import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Iterable, Mapping


@dataclass(frozen=True)
class Footprint:
    """The robot's outline on the floor: a rectangle in the base frame (x forward), centred on the
    base for the bare base, shifted while an arm holds something out beyond it."""

    length: float  # along the base's x axis (m)
    width: float  # along its y axis (m)
    margin: float  # clearance the planners keep between the outline and any obstacle (m)
    height: float  # top of the base's collision box above the floor (m): what it can run into
    offset: tuple[float, float] = (0.0, 0.0)  # the rectangle's centre in the base frame (m)

    def corners(self) -> list[tuple[float, float]]:
        """The rectangle's corners in the base frame, counter-clockwise."""
        (cx, cy), hx, hy = self.offset, self.length / 2, self.width / 2
        return [(cx + hx, cy + hy), (cx - hx, cy + hy), (cx - hx, cy - hy), (cx + hx, cy - hy)]

    def enclosing(self, points: Iterable[tuple[float, float]], step: float) -> "Footprint":
        """The smallest outline holding this one and `points` (base frame), its sides moved out to
        multiples of `step` so that nearly equal outlines are one; this one where nothing sticks out by
        more than half the margin (an arm still settling into its tucked pose)."""
        (cx, cy), points, play = self.offset, list(points), self.margin / 2
        if all(abs(x - cx) <= self.length / 2 + play and abs(y - cy) <= self.width / 2 + play for x, y in points):
            return self
        xs, ys = zip(*self.corners(), *points)
        x_min, x_max = step * math.floor(min(xs) / step), step * math.ceil(max(xs) / step)
        y_min, y_max = step * math.floor(min(ys) / step), step * math.ceil(max(ys) / step)
        return replace(self, length=x_max - x_min, width=y_max - y_min, offset=((x_min + x_max) / 2, (y_min + y_max) / 2))

    @property
    def circumscribed_radius(self) -> float:
        """The farthest corner from the base's centre: the circle the outline sweeps turning on the spot."""
        return max(math.hypot(x, y) for x, y in self.corners())

    @property
    def symmetry(self) -> float:
        """The smallest rotation about the base's centre that maps the outline onto itself (a centred
        square: a quarter turn; a centred rectangle: half a turn; one shifted off the centre: a full turn)."""
        if self.offset != (0.0, 0.0):
            return 2 * math.pi
        return math.pi / 2 if math.isclose(self.length, self.width) else math.pi

    @property
    def heading_step(self) -> float:
        """The step between the headings the planner checks, dividing a quarter turn evenly (so the
        four axis headings, those of every wall and door of a building, are among them).

        Between two adjacent checked headings the outline's corners run along an arc of the
        circumscribed circle and bulge out of both end outlines by at most its sagitta,
        R (1 - cos(step / 2)). The step is the largest for which that bulge stays within half the
        margin, so a turn between two free headings keeps half the margin for tracking error.
        """
        half_angle = math.acos(1.0 - self.margin / 2 / self.circumscribed_radius)
        return (math.pi / 2) / math.ceil((math.pi / 2) / (2 * half_angle))

    def min_passage(self, resolution: float) -> float:
        """The narrowest opening the grid planner can take the base through, head on.

        The base needs its width plus the margin on both sides; on a grid of cell centres
        `resolution` apart, an opening is only certain to hold a free centre line if it leaves at
        least one cell of play beyond that.
        """
        return self.width + 2 * self.margin + resolution


@dataclass(frozen=True)
class ArmProfile:
    """One arm's kinematic envelope (the right arm; the left mirrors it in y)."""

    shoulder_xy: tuple[float, float]  # shoulder-lift axis in the base frame (m)
    shoulder_height: float  # shoulder-lift axis above the floor with the torso down (m)
    reach: float  # shoulder-lift axis to the tool frame, arm stretched (m)
    torso_travel: tuple[float, float]  # torso lift joint range (m)
    upper_arm: float  # shoulder-lift axis to the elbow-flex axis (m)
    forearm: float  # elbow-flex axis to the wrist-flex axis (m)
    elbow_flex_limit: float  # how far the elbow folds from straight (rad; the joint's range is [-limit, 0])
    palm_height: float  # the gripper palm's height about the tool frame's level (m; r_gripper_palm_link's box):
    #                     what must clear the surface under an object grasped from the side
    wrist_flex_limit: float = 2.094  # how far the wrist bends from straight (rad; pr2.urdf's range [-limit, 0])
    fingertip_reach: float = 0.02  # m the fingertips reach beyond the tool frame along the approach
                                   # (drake_models/pr2/pr2.urdf: fingers out to 0.20 m, the tool frame at 0.18 m)
    # The model's speed limits (pr2.urdf): the slowest of the arm's joints (the shoulder lift), the elbow flex, a
    # finger's slide and the torso lift, with the finger's travel; what a motion at the limits takes follows from them.
    slowest_joint_speed: float = 2.082  # rad/s
    elbow_flex_speed: float = 3.3  # rad/s
    finger_speed: float = 0.2  # m/s
    finger_travel: float = 0.06  # m a finger slides from closed to open
    torso_speed: float = 0.013  # m/s

    @property
    def hand(self) -> float:
        """Wrist-flex axis to the tool frame: what the stretched arm reaches beyond the forearm."""
        return self.reach - self.upper_arm - self.forearm

    @property
    def folded_reach(self) -> float:
        """The nearest the tool frame comes to the shoulder with the elbow folded to its limit and the
        wrist straight: inside it, a grasp pointing away from the shoulder cannot be held."""
        inner_angle = math.pi - self.elbow_flex_limit  # between the upper arm and the forearm
        wrist = math.sqrt(self.upper_arm ** 2 + self.forearm ** 2
                          - 2 * self.upper_arm * self.forearm * math.cos(inner_angle))
        return wrist + self.hand


@dataclass(frozen=True)
class CameraProfile:
    """A head camera: the optical frame it is mounted on, image size, field of view, ranges, and what its
    images can resolve."""

    frame: str  # its optical frame in the robot model (z forward, x right, y down)
    width: int  # pixels
    height: int
    fov_y: float  # vertical field of view (rad)
    clip_near: float  # m: the renderer draws nothing nearer
    clip_far: float
    depth_min: float  # m: the depth image holds no measurement nearer than this, nor beyond depth_max
    depth_max: float
    # What its images let SIFT read of a printed logo (executive/drake/legibility.py): the least image height
    # (px; None: it reads no logo at any distance the head sees) and the steepest line of sight (rad).
    logo_min_px: float | None = None
    logo_max_obliquity: float = 0.0

    @property
    def fov_x(self) -> float:
        return 2 * math.atan(self.width / self.height * math.tan(self.fov_y / 2))

    @property
    def focal_px(self) -> float:
        """Focal length in pixels (square pixels): how many pixels one metre spans one metre away."""
        return self.height / 2 / math.tan(self.fov_y / 2)


PROSILICA = CameraProfile(
    frame="high_def_optical_frame", width=640, height=480, fov_y=math.radians(26.0), clip_near=0.05, clip_far=12.0,
    depth_min=0.15, depth_max=8.0, logo_min_px=40.0, logo_max_obliquity=math.radians(40.0))
"""The PR2's high-definition head camera (the Prosilica GC2450 beside the stereo pair), read at 640 x 480 with
a narrow field, for details. Its reading limits, measured on 2026-12-23 by `DRAKE_ALLOW_NETWORK=none .venv/bin/python
benchmarks/bench_sim.py --legibility --samples 4 --seed 0` (12 images per torso height and distance, a cup of each
logo at a random yaw): SIFT reads a logo in at least 11 of 12 images where it spans 40 px or more and the line of
sight drops at most 40 degrees (at 46 degrees 4-5 of 12, from 50 none; below 34 px fewer than 9 of 12), and never
reads the wrong logo. A cup's 6.6 cm logo spans 40 px up to about 1.7 m from the camera, and the steepest line of
sight keeps it about as far away as the camera is high above it (executive/drake/legibility.py). Too narrow to
search with: a tabletop takes 13-26 of its images."""

KINECT = CameraProfile(
    frame="head_mount_kinect_rgb_optical_frame", width=640, height=480, fov_y=math.radians(43.0), clip_near=0.05,
    clip_far=12.0, depth_min=0.5, depth_max=4.5)
"""The head-mounted Kinect that TUM's PR2 carried on top of its head in the paper's time (registered RGB-D,
640 x 480, 57 x 43 deg; depth from about 0.5 to 4.5 m): the camera the robot searches with. Its field
holds a tabletop in a few images, and a 9 x 13 cm cup still spans 37 x 53 px at 1.5 m, enough for colour
and shape; a logo spans under 70 px even at 0.6 m, too few for SIFT: logos are read with `PROSILICA`."""


@dataclass(frozen=True)
class DetectionRates:
    """How reliably the detector sees an object that is in an image of the search camera, by class and by horizontal
    distance from the base centre to the object: the rate of images in which an object of the class was
    reported within 10 cm of where it stood, measured on rendered images of the simulated PR2
    (`benchmarks/bench_sim.py --detection`; DETECTION_MEASURED says when and how).

    Between measured distances the rate is interpolated linearly; nearer than the first it is the
    first's, farther than the last the last's, and beyond the camera's depth range it is 0 (the
    detector checks an object's metric size from depth). A class that was not measured gets the mean
    of the measured ones."""

    distances: tuple[float, ...]  # m, increasing
    rates: Mapping[str, tuple[float, ...]]  # per object class, one rate per distance
    depth_max: float  # m: the depth camera's range

    def __post_init__(self) -> None:
        if list(self.distances) != sorted(self.distances) or not self.distances:
            raise ValueError("detection rates need increasing distances")
        if any(len(rates) != len(self.distances) for rates in self.rates.values()):
            raise ValueError("every class needs one detection rate per distance")

    def rate(self, object_class: str, distance: float) -> float:
        """P(detected | object of the class in the image, `distance` m from the base)."""
        if distance > self.depth_max:
            return 0.0
        table = self.rates.get(object_class)
        if table is None:
            return sum(self.rate(name, distance) for name in self.rates) / len(self.rates)
        k = bisect.bisect_right(self.distances, distance)
        if k == 0:
            return table[0]
        if k == len(self.distances):
            return table[-1]
        d0, d1 = self.distances[k - 1], self.distances[k]
        return table[k - 1] + (table[k] - table[k - 1]) * (distance - d0) / (d1 - d0)


@dataclass(frozen=True)
class InspectionTimes:
    """Seconds the robot takes to open a container's door or drawer and to close it again, by the container's kind
    (its OWL class) and the part's kind ("door" or "drawer"), as measured in the simulation; a piece of several
    measured classes takes the most specific one's (the one with most ancestors), a kind that was not measured the
    time derived from the part's geometry and the joints' speed limits (knowledge.opening.derived_inspection)."""

    measured: Mapping[tuple[str, str], tuple[float, float]]  # (container class, "door" | "drawer") -> (open s, close s)
    provenance: str  # how and when the figures were measured

    def __post_init__(self) -> None:
        for key, times in self.measured.items():
            if len(times) != 2 or any(not (math.isfinite(t) and t >= 0) for t in times):
                raise ValueError(f"inspection times of {key} must be two finite non-negative seconds, got {times}")


INSPECTION_FILE = Path(__file__).resolve().parent / "data" / "inspection_times.json"


def load_inspection_times(path: Path = INSPECTION_FILE) -> InspectionTimes:
    """The opening and closing times the simulation measured per kind (benchmarks/bench_inspection.py writes the file:
    {"provenance": ..., "measured": [{"class", "kind", "open_s", "close_s", ...}]}); none where there is no file, so
    every kind takes the derived time (knowledge.opening.derived_inspection). A file that does not read so is a
    ValueError naming it."""
    if not path.exists():
        return InspectionTimes(measured={}, provenance=f"not measured ({path.name} absent): every kind takes the derived time")
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
        measured = {(str(row["class"]), str(row["kind"])): (float(row["open_s"]), float(row["close_s"]))
                    for row in document["measured"]}
        return InspectionTimes(measured=measured, provenance=str(document["provenance"]))
    except (ValueError, KeyError, TypeError) as error:
        raise ValueError(f"{path}: not a table of measured inspection times ({error})") from None


# What the simulation measured (knowledge/data/inspection_times.json); a kind it did not measure takes the derived time.
INSPECTION_MEASURED = load_inspection_times()


@dataclass(frozen=True)
class RobotProfile:
    footprint: Footprint
    arm: ArmProfile
    camera: CameraProfile = PROSILICA  # reads details (a cup's logo) where a search found an object
    search_camera: CameraProfile = KINECT  # searches: finds objects of a class anywhere on a top
    place_gap: float = 0.116  # m between the base's front edge and the furniture at a place
    place_clear_floor: float = 1.2  # m of free floor a place needs in front of the furniture
    grasp_standoff: float = 0.55  # m from the base centre to an object after a straight approach
    panel_beside_door: float = 0.3  # m from the elevator door's edge to its call panel (along the wall)
    panel_height: float = 1.1  # m above the floor, where a map gives no call panel
    panel_reach: float = 0.85  # m from the panel's wall to the base centre while pressing
    grid_resolution: float = 0.1  # m per occupancy-grid cell
    base_speed: float = 0.8  # m/s the base drives at (the PR2's omnidirectional base tops out at 1.0 m/s)
    base_turn_rate: float = 1.0  # rad/s it turns on the spot at
    detection: DetectionRates = field(default_factory=lambda: DETECTION_MEASURED)  # the search camera's
    inspection: InspectionTimes = field(default_factory=lambda: INSPECTION_MEASURED)  # opening and closing containers

    @property
    def place_standoff(self) -> float:
        """Base centre to the furniture's face at a place: half the base plus the gap."""
        return self.footprint.length / 2 + self.place_gap

    @property
    def stand_clearance(self) -> float:
        """Side of the free square a base needs where it stands (its outline plus the margin all round)."""
        return max(self.footprint.length, self.footprint.width) + 2 * self.footprint.margin

    @property
    def min_door_width(self) -> float:
        """The narrowest door the robot can be planned through."""
        return self.footprint.min_passage(self.grid_resolution)


# The search camera's (the robot searches a top with it, so a miss is its miss; benchmarks/bench_sim.py
# --detection measures the narrow camera's beside it). Measured on 2026-12-16 by `DRAKE_ALLOW_NETWORK=none
# .venv/bin/python benchmarks/bench_sim.py --detection --samples 40 --seed 0`: the project's PR2 and detector,
# 40 images per class and distance, the object on a 0.75 m table at a random yaw and bearing, the head aimed by
# the robot's kinematics up to half the image's half-width beside it, the detector on the image alone. A cup is
# found in every image out to 2.5 m, 88 % at 3 m and none from 3.5 m, a sandwich in every image out to 2 m,
# 90 % at 2.5 m and none from 3 m: farther, the object covers fewer pixels than the detector's size check needs
# (the narrow camera, 1.7 times the focal length, sees a cup to 5 m and a sandwich to 3 m). Never a wrong class.
# The eng2 map's classes (issue 10), the same way with 20 images per class and distance (`--classes
# DrinkingMug,Bowl-Eating,Kettle,Tray --samples 20`, same day, after the round bodies' sizes were judged with a
# pixel's slack): a mug in every image to 2.5 m, a bowl to 1.5 m and 80 % at 2 m (none from 2.5 m: fewer pixels than
# the size check needs), a kettle to 4 m, a tray to 2.5 m; none of a wrong class.
DETECTION_MEASURED: DetectionRates = DetectionRates(
    distances=(0.6, 0.9, 1.2, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0),
    rates={"Cup": (1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.875, 0.0, 0.0, 0.0, 0.0),
           "Sandwich": (1.0, 1.0, 1.0, 1.0, 1.0, 0.9, 0.0, 0.0, 0.0, 0.0, 0.0),
           "DrinkingMug": (1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.95, 0.7, 0.0, 0.0, 0.0),
           "Bowl-Eating": (1.0, 1.0, 1.0, 1.0, 0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
           "Kettle": (1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0),
           "Tray": (1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.4, 0.0, 0.0, 0.0, 0.0)},
    depth_max=KINECT.depth_max,
)

PR2 = RobotProfile(
    footprint=Footprint(length=0.668, width=0.668, margin=0.03, height=0.36),
    arm=ArmProfile(shoulder_xy=(0.05, -0.188), shoulder_height=0.791, reach=0.90, torso_travel=(0.0, 0.31),
                   upper_arm=0.4, forearm=0.321, elbow_flex_limit=2.3213, palm_height=0.05),
)
