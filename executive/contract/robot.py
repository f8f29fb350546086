"""The robot interface the behaviour tree's leaves call.

Every long operation returns a `RobotAction`: a handle whose `advance()` runs a slice of the
operation (for the Drake robot: a slice of simulated time) and reports where it stands, so that a
behaviour's update() never blocks. `cancel()` stops the operation and leaves the robot safe.
Implementations: executive.drake.robot.DrakeRobot (the simulation); tests use a fake (tests/fake_robot.py).
"""
from __future__ import annotations

import abc
import enum
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Union

from executive.contract.profile import WallProfile
from executive.contract.results import FailureReason
from knowledge.model import Furniture


class ActionState(enum.Enum):
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"


SEARCH, NARROW = "search", "narrow"  # a robot's head cameras: the wide one it searches with, the narrow one it reads with


@dataclass(frozen=True)
class PlanarPose:
    """Where the robot's base stands: floor number and a pose on that floor (metres, radians)."""

    floor: int
    x: float
    y: float
    yaw: float = 0.0


@dataclass(frozen=True)
class ObjectQuery:
    """What perception is asked to find: an ontology class and, optionally, the wanted logo."""

    object_class: str  # e.g. "Cup", "Sandwich"
    logo: str | None = None


@dataclass(frozen=True)
class Detection:
    """One object found in a camera image, with its pose estimated from depth."""

    object_class: str
    score: float
    position: tuple[float, float, float]  # building frame, metres
    logo: str | None = None  # the best-matching logo template, if any matched
    logo_score: float = 0.0  # e.g. the number of SIFT inlier matches for `logo`
    image_path: Path | None = None
    yaw: float | None = None  # its heading about the vertical (rad), for a class whose detector measures it
    # Its box (depth, width, height) as the detector takes an object of its class to be (the class's model, the
    # detector's own template): what a put-down must keep on a top where the map knows no object of the class.
    size: tuple[float, float, float] | None = None
    # Whether an image showed its logo where the narrow camera can read it (executive/drake/legibility.py): then
    # `logo` None means it wears none the robot knows; from any other view, `logo` None says nothing about it.
    legible: bool = False


@dataclass(frozen=True)
class Surface:
    """A furniture top that objects stand on: where something is grasped from or put down.

    `centre` is the top's centre, its z the top's height; `size` is (depth along `yaw`, width across),
    KnowRob's convention for the furniture's box.
    """

    name: str | None
    centre: tuple[float, float, float]
    size: tuple[float, float]
    yaw: float = 0.0

    @classmethod
    def from_furniture(cls, furniture: Furniture) -> "Surface":
        pose, size = furniture.pose, furniture.size
        return cls(furniture.name, (pose.x, pose.y, pose.z + size.height / 2), (size.depth, size.width), pose.yaw)

    @property
    def top(self) -> float:
        return self.centre[2]

    def to_local(self, xy: tuple[float, float]) -> tuple[float, float]:
        """A point in the top's own frame: (along the depth, across the width) from its centre."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = xy[0] - self.centre[0], xy[1] - self.centre[1]
        return (c * dx + s * dy, -s * dx + c * dy)

    def to_world(self, uv: tuple[float, float]) -> tuple[float, float]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return (self.centre[0] + c * uv[0] - s * uv[1], self.centre[1] + s * uv[0] + c * uv[1])

    def contains(self, xy: tuple[float, float], inset: float = 0.0) -> bool:
        """Is the point over the top, at least `inset` in from every edge?"""
        u, v = self.to_local(xy)
        return abs(u) <= self.size[0] / 2 - inset + 1e-9 and abs(v) <= self.size[1] / 2 - inset + 1e-9


@dataclass(frozen=True)
class Opening:
    """What an open or a close came to: how far the part stands (joint value from closed: rad for a door, m for a
    drawer, as the robot's own kinematics measured it when the hand let go), how far the search camera needs it
    open to see the inside from `look_from` (0 for a close), and where the robot stands to look in."""

    part: str
    value: float
    needed: float
    look_from: PlanarPose | None = None


@dataclass(frozen=True)
class ContainerInside:
    """What a door or drawer of the map (`part`) closes, as perceive looks at it once the robot opened the part: each
    of its shelves (a drawer's bottom), through the opening."""

    part: str


LookTarget = Union[Surface, ContainerInside, tuple[float, float, float]]  # a whole top, an inside, or one point


@dataclass(frozen=True)
class View:
    """One camera image of a perception: the camera, where it was aimed, the image, what it showed."""

    look_at: tuple[float, float, float]
    image_path: Path | None
    detections: tuple[Detection, ...]
    camera: str = SEARCH  # SEARCH: the wide camera that finds objects; NARROW: the one that reads their logos


@dataclass(frozen=True)
class PerceptionResult:
    """What a perceive action saw: every object once (merged across views), and each view.

    `complete`: every look the robot planned was taken. A perceive of a Surface stops once the object
    the query describes is found, and then says False: the rest of the top was not looked at."""

    detections: tuple[Detection, ...]
    views: tuple[View, ...]
    complete: bool = True


MERGE_RADIUS = 0.08  # m: detections in two images this close are one object (cups stand farther apart)


def merge_detections(detections: Iterable[Detection], radius: float = MERGE_RADIUS) -> tuple[Detection, ...]:
    """One detection per object: of detections within `radius` of each other, the one with the best
    logo evidence (a logo matched, then a legible view, then the score) stands for the object, so a far view
    cannot overrule a close one."""
    merged: list[Detection] = []
    for detection in detections:
        for i, known in enumerate(merged):
            if known.object_class == detection.object_class and math.dist(known.position, detection.position) <= radius:
                if (detection.logo_score, detection.legible, detection.score) > \
                        (known.logo_score, known.legible, known.score):
                    merged[i] = detection
                break
        else:
            merged.append(detection)
    return tuple(merged)


@dataclass(frozen=True)
class GraspPlan:
    arm: str  # "r" or "l"
    object_position: tuple[float, float, float]
    joint_trajectory: tuple[tuple[float, ...], ...]  # arm joint positions, pre-grasp ... grasp
    torso: float  # torso lift joint position (m) the trajectory was planned for; the robot moves there first
    solve_time: float = 0.0
    heading: float | None = None  # the object's heading the hand was turned to (an aligned grasp), if any


@dataclass
class ActionUpdate:
    state: ActionState
    progress: float = 0.0  # 0..1
    message: str = ""
    failure: FailureReason | None = None  # why it FAILED (executive/contract/results.py)
    result: Any = None  # e.g. PerceptionResult for perceive, GraspPlan for plan_grasp


class RobotAction(abc.ABC):
    """A non-blocking handle on a running robot operation."""

    name: str = "action"

    @abc.abstractmethod
    def advance(self) -> ActionUpdate:
        """Run one slice of the operation and report; after a final state, keep returning it."""

    @abc.abstractmethod
    def cancel(self) -> None:
        """Stop the operation; the robot is left standing still."""


@dataclass
class RobotStats:
    travel_distance: float = 0.0  # metres driven by the base
    elevator_rides: int = 0
    sim_time: float = 0.0  # seconds of simulated time
    camera_images: list[Path] = field(default_factory=list)


class Robot(abc.ABC):
    """What a mobile manipulator offers the executive (paper, section V-A)."""

    @abc.abstractmethod
    def pose(self) -> PlanarPose: ...

    @abc.abstractmethod
    def holding(self) -> str | None:
        """Name of what the gripper holds, or None."""

    @abc.abstractmethod
    def stats(self) -> RobotStats: ...

    def simulation(self) -> dict[str, Any]:
        """How the robot is simulated, as the report records it (the settings a result depends on); empty for
        a robot that is not a simulation."""
        return {}

    def wall_profile(self) -> WallProfile | None:
        """Where the robot times its own work (physics, rendering, planning; executive/contract/profile.py), or
        None if it times none. The runner times its own components into the same profile, so that the robot's
        work inside a tick counts as the robot's, not twice."""
        return None

    @abc.abstractmethod
    def navigate_to(self, goal: PlanarPose) -> RobotAction:
        """Drive to a pose on the current floor; fails with NO_PATH, BLOCKED or WRONG_FLOOR."""

    @abc.abstractmethod
    def use_elevator(self, to_floor: int, goal: PlanarPose | None = None) -> RobotAction:
        """Drive to an elevator, call it, enter, ride to `to_floor` and step out.

        Of several shafts it takes the cheapest it can reach: the drive to it plus, given `goal` (a
        pose on `to_floor`), the drive from its exit to the goal; it falls back to the next when one
        cannot be boarded. Fails with ELEVATOR_FAILED (INVALID_GOAL for a floor the map lacks).
        """

    @abc.abstractmethod
    def perceive(self, target: LookTarget, query: ObjectQuery) -> RobotAction:
        """Look for `query`'s class; result: PerceptionResult, every object of the class seen.

        A point: one look centred on it. A Surface: the robot plans its looks from its search camera so
        that an object of the class anywhere on the top is wholly inside at least one image, and stops
        once an object the query describes is found (`complete` False). A ContainerInside: as a Surface, each of its
        shelves in turn, every line of sight through the opening its part leaves where it stands (an inside whose part
        is closed shows nothing). With `query.logo`, the robot
        reads the logo of each object of the class it finds whose logo is legible from where it stands (one more
        image each, of the narrow camera), until it finds the wanted one; the others keep no logo and are not
        `legible`. A point whose logo is legible from here is looked at with the narrow camera (which reads the
        logo in the same image), and with the search camera only if that image shows nothing of the class.
        """

    @abc.abstractmethod
    def find_reading_stance(self, target: tuple[float, float, float], object_class: str) -> RobotAction:
        """Where the base can stand so that the narrow camera reads the logo of the `object_class` object detected
        at `target`: on a free side of the furniture under it, a path away, the logo legible from the head
        (range and obliquity from the camera's intrinsics and the class's printed logo size); result: the
        PlanarPose nearest by path, or NOT_LEGIBLE with a message saying why no side works."""

    @abc.abstractmethod
    def find_stance(self, target: tuple[float, float, float], surface: Surface | None,
                    object_class: str | None = None) -> RobotAction:
        """Where the base can stand so that the arm reaches `target` (on `surface`, if given, else on
        whatever the map says is under it): a detection's position of an `object_class` to grasp there, or,
        holding something (`object_class` None), where its bottom goes; result: the PlanarPose nearest by
        path, or UNREACHABLE with a message saying why no side of the furniture works."""

    @abc.abstractmethod
    def plan_grasp(self, detection: Detection) -> RobotAction:
        """Inverse kinematics for pre-grasp and grasp, the torso height included; result: GraspPlan,
        or UNREACHABLE."""

    @abc.abstractmethod
    def grasp(self, plan: GraspPlan, object_name: str) -> RobotAction:
        """Run the plan, close the gripper; the object then moves with the gripper."""

    @abc.abstractmethod
    def open(self, part: str) -> RobotAction:
        """Open a door or drawer of the map (`part`) as far as the search camera needs to see the inside it closes:
        the robot stands outside the part's sweep, where it will look in from, derives the opening that view needs
        (from the camera's frustum and the inside's geometry), grasps the handle (inverse kinematics at the handle's
        pose), follows the joint's path (an arc, a line) with the arm and lets go. Result: Opening. Fails with
        HANDLE_UNREACHABLE (nothing to hold, or no stance from which the arm reaches the handle and follows it far
        enough), STUCK (the part does not move as far as needed)."""

    @abc.abstractmethod
    def close(self, part: str, from_opening_stance: bool = False) -> RobotAction:
        """Close a door or drawer the robot opened (grasp the handle, follow the path back, let go), from where the
        robot finds an arm that holds nothing follows the handle back; with `from_opening_stance`, only from the
        stance that opened it (the retry of a close that failed from elsewhere). Result: Opening with how far from
        closed it came. Fails as open does."""

    @abc.abstractmethod
    def place(self, position: tuple[float, float, float], surface: Surface | None = None) -> RobotAction:
        """Put what the gripper holds down with its bottom at `position` (on `surface`, if given) and let go;
        UNREACHABLE from where the base stands, INVALID_GOAL for a position off the surface."""
