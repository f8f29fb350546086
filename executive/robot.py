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


class ActionState(enum.Enum):
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"


class FailureReason(enum.Enum):
    """Why an action failed, in terms the tree can react to."""

    NO_PATH = "no path"
    BLOCKED = "blocked"
    WRONG_FLOOR = "wrong floor"
    ELEVATOR_FAILED = "elevator failed"
    NOT_DETECTED = "not detected"
    UNREACHABLE = "unreachable"
    GRASP_FAILED = "grasp failed"
    NOT_HOLDING = "not holding"
    INVALID_GOAL = "invalid goal"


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


@dataclass(frozen=True)
class Surface:
    """A horizontal top to search (a table's, a counter's): the robot plans its own looks over it.

    Depth runs along `yaw`, width across it (the map's convention for furniture boxes).
    """

    name: str | None
    centre: tuple[float, float, float]  # x, y and the top's height z, building frame (m)
    size: tuple[float, float]  # (depth, width), m
    yaw: float = 0.0

    def local(self, x: float, y: float) -> tuple[float, float]:
        """A building-frame point in the surface's own frame (along its depth, along its width)."""
        dx, dy = x - self.centre[0], y - self.centre[1]
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return c * dx + s * dy, -s * dx + c * dy

    def contains(self, x: float, y: float, inflate: float = 0.0) -> bool:
        """Whether (x, y) lies over the top, grown by `inflate` on every side."""
        u, v = self.local(x, y)
        return abs(u) <= self.size[0] / 2 + inflate and abs(v) <= self.size[1] / 2 + inflate


LookTarget = Union[Surface, tuple[float, float, float]]  # what perceive looks at: a whole top, or one point


@dataclass(frozen=True)
class View:
    """One camera image of a perception: where the head was aimed, the image, what it showed."""

    look_at: tuple[float, float, float]
    image_path: Path | None
    detections: tuple[Detection, ...]


@dataclass(frozen=True)
class PerceptionResult:
    """What a perceive action saw: every object once (merged across views), and each view."""

    detections: tuple[Detection, ...]
    views: tuple[View, ...]


MERGE_RADIUS = 0.08  # m: detections in two images this close are one object (cups stand farther apart)


def merge_detections(detections: Iterable[Detection], radius: float = MERGE_RADIUS) -> tuple[Detection, ...]:
    """One detection per object: of detections within `radius` of each other, the one with the best
    logo evidence (then score) stands for the object, so a far view cannot overrule a close one."""
    merged: list[Detection] = []
    for detection in detections:
        for i, known in enumerate(merged):
            if known.object_class == detection.object_class and math.dist(known.position, detection.position) <= radius:
                if (detection.logo_score, detection.score) > (known.logo_score, known.score):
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
    solve_time: float = 0.0


@dataclass
class ActionUpdate:
    state: ActionState
    progress: float = 0.0  # 0..1
    message: str = ""
    failure: FailureReason | None = None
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

    @abc.abstractmethod
    def navigate_to(self, goal: PlanarPose) -> RobotAction:
        """Drive to a pose on the current floor; fails with NO_PATH, BLOCKED or WRONG_FLOOR."""

    @abc.abstractmethod
    def use_elevator(self, to_floor: int) -> RobotAction:
        """Drive to the elevator, call it, enter, ride to `to_floor` and step out."""

    @abc.abstractmethod
    def perceive(self, target: LookTarget, query: ObjectQuery) -> RobotAction:
        """Look for `query`'s class; result: PerceptionResult.

        A point: one look centred on it. A Surface: the robot plans its looks from its camera so that
        an object of the class anywhere on the top is wholly inside at least one image.
        """

    @abc.abstractmethod
    def plan_grasp(self, detection: Detection) -> RobotAction:
        """Inverse kinematics for pre-grasp and grasp; result: GraspPlan, or UNREACHABLE."""

    @abc.abstractmethod
    def grasp(self, plan: GraspPlan, object_name: str) -> RobotAction:
        """Run the plan, close the gripper; the object then moves with the gripper."""

    @abc.abstractmethod
    def place(self, position: tuple[float, float, float]) -> RobotAction:
        """Put what the gripper holds down at `position` and let go."""
