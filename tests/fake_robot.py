"""A fast, deterministic in-memory Robot for unit tests of the tree logic (never used by scenarios or the CLI).

Every action takes `steps` calls of advance() before it finishes, so tests can tick a tree while an action is
RUNNING and interrupt it. Tests put objects where the robot can "see" them (`put`), and script failures
(`fail_next`). Perceiving a point sees objects within `view_radius` of it; perceiving a Surface sees the
objects on it, in one image per `view_span` of its length (images overlap a little, as planned views do). Grasp
planning and putting down are UNREACHABLE while the base stands farther than `reach` from the target, which is
what the tree's move-the-base-and-retry reacts to; `find_stance` answers a pose `stance_distance` from the
target, on the line toward the base, unless that is beyond `reach` or the target was put out of any reach
(`out_of_reach`).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import cv2
import numpy as np

from executive.contract.robot import (ActionState, ActionUpdate, ContainerInside, Detection, GraspPlan, LookTarget,
                                      ObjectQuery, Opening, PerceptionResult, PlanarPose, Robot, RobotAction,
                                      RobotStats, Surface, View, merge_detections)
from executive.contract.results import FailureReason
from knowledge.model import Pose

if TYPE_CHECKING:
    from executive.mission.scenario import MissionSetup


@dataclass
class FakeObject:
    name: str
    object_class: str
    floor: int
    position: tuple[float, float, float]
    logo: str | None = None
    inside: str | None = None  # the door or drawer it stands behind: seen only while that stands open


class FakeAction(RobotAction):
    """Finishes after `steps` advances: then runs `finish` (which may return a result or raise _Fail)."""

    def __init__(self, robot: "FakeRobot", name: str, steps: int, finish: Callable[[], Any],
                 failure: FailureReason | None, during: Callable[[], None] | None = None):
        self.name = name
        self._robot = robot
        self._left = steps
        self._finish = finish
        self._failure = failure
        self._during = during
        self._final: ActionUpdate | None = None
        self.cancelled = False

    def advance(self) -> ActionUpdate:
        if self._final is not None:
            return self._final
        self._robot._stats.sim_time += self._robot.dt
        self._robot.advances += 1
        self._left -= 1
        if self._left > 0:
            if self._during is not None and self._failure is None:  # a failing action gets nowhere
                self._during()
            return ActionUpdate(ActionState.RUNNING, progress=0.5, message=f"{self.name} running")
        if self._failure is not None:
            self._final = ActionUpdate(ActionState.FAILED, 1.0, f"{self.name}: {self._failure.value}", self._failure)
            return self._final
        try:
            result = self._finish()
        except _Fail as failure:
            self._final = ActionUpdate(ActionState.FAILED, 1.0, f"{self.name}: {failure.reason.value}", failure.reason)
        else:
            self._final = ActionUpdate(ActionState.SUCCEEDED, 1.0, f"{self.name} done", result=result)
        return self._final

    def cancel(self) -> None:
        if self._final is None:
            self.cancelled = True
            self._robot.cancelled.append(self.name)
            self._final = ActionUpdate(ActionState.CANCELLED, 0.0, f"{self.name} cancelled")


class _Fail(Exception):
    def __init__(self, reason: FailureReason):
        super().__init__(reason.value)
        self.reason = reason


@dataclass
class FakeRobot(Robot):
    start: PlanarPose
    steps: int = 2
    dt: float = 0.5
    reach: float = 1.0  # grasp planning and putting down succeed within this planar distance of the base
    stance_distance: float = 0.5  # how far from the target find_stance puts the base
    view_radius: float = 1.0  # perception sees objects this close to the look-at point
    view_span: float = 1.0  # metres of a surface's length one image of it covers
    logo_range: float | None = None  # logos farther than this from the base are unreadable, as SIFT's are
    image_dir: Path | None = None  # where perceive writes a (tiny) camera image, if set
    objects: dict[str, FakeObject] = field(default_factory=dict)
    openings: dict[str, float] = field(default_factory=dict)  # door or drawer -> how far open (1.0: as needed)
    calls: list[tuple[str, Any]] = field(default_factory=list)
    cancelled: list[str] = field(default_factory=list)
    advances: int = 0

    def __post_init__(self) -> None:
        self._pose = self.start
        self._holding: str | None = None
        self._stats = RobotStats()
        self._failures: dict[str, list[FailureReason]] = {}
        self._images = 0
        self._out_of_reach: list[tuple[float, float, float]] = []

    # --- test controls --------------------------------------------------------------------
    def put(self, name: str, object_class: str, floor: int, position: tuple[float, float, float],
            logo: str | None = None, inside: str | None = None) -> None:
        self.objects[name] = FakeObject(name, object_class, floor, position, logo, inside)

    def fail_next(self, action: str, reason: FailureReason, times: int = 1) -> None:
        """Make the next `times` calls of `action` (e.g. "navigate_to") fail with `reason`."""
        self._failures.setdefault(action, []).extend([reason] * times)

    def hand(self, name: str) -> None:
        """Put a known object straight into the gripper."""
        self._holding = self.objects[name].name

    def teleport(self, pose: PlanarPose) -> None:
        self._pose = pose

    def out_of_reach(self, position: tuple[float, float, float]) -> None:
        """No stance reaches `position` (an object at the back of a counter against a wall)."""
        self._out_of_reach.append(position)

    def _reachable(self, target: tuple[float, float, float], within: float) -> bool:
        blocked = any(math.dist(target, p) < 0.05 for p in self._out_of_reach)
        return not blocked and math.hypot(target[0] - self._pose.x, target[1] - self._pose.y) <= within

    def action_names(self) -> list[str]:
        return [name for name, _ in self.calls]

    # --- Robot ------------------------------------------------------------------------------
    def pose(self) -> PlanarPose:
        return self._pose

    def holding(self) -> str | None:
        return self._holding

    def stats(self) -> RobotStats:
        """A snapshot, as the Drake robot's (tests/test_robot_contract.py): later actions do not change it."""
        return dataclasses.replace(self._stats, camera_images=list(self._stats.camera_images))

    def _action(self, name: str, args: Any, finish: Callable[[], Any],
                during: Callable[[], None] | None = None) -> FakeAction:
        self.calls.append((name, args))
        scripted = self._failures.get(name)
        failure = scripted.pop(0) if scripted else None
        return FakeAction(self, name, self.steps, finish, failure, during)

    def navigate_to(self, goal: PlanarPose) -> RobotAction:
        start, done = self._pose, [0]

        def during() -> None:  # drive a straight line, a step per advance
            if goal.floor == start.floor:
                done[0] += 1
                f = done[0] / self.steps
                self._move_to(PlanarPose(goal.floor, start.x + f * (goal.x - start.x),
                                         start.y + f * (goal.y - start.y), goal.yaw))

        def finish() -> None:
            if goal.floor != self._pose.floor:
                raise _Fail(FailureReason.WRONG_FLOOR)
            self._move_to(goal)
        return self._action("navigate_to", goal, finish, during=during)

    def use_elevator(self, to_floor: int, goal: PlanarPose | None = None) -> RobotAction:
        def arrive() -> None:  # like the simulation: the car reaches the floor before the robot steps out
            self._pose = PlanarPose(to_floor, self._pose.x, self._pose.y, self._pose.yaw)

        def finish() -> None:
            arrive()
            self._stats.elevator_rides += 1
            self._carry()
        return self._action("use_elevator", (to_floor, goal), finish, during=arrive)

    def perceive(self, target: LookTarget, query: ObjectQuery) -> RobotAction:
        def finish() -> PerceptionResult:
            candidates = [o for o in self.objects.values()
                          if o.floor == self._pose.floor and o.object_class == query.object_class
                          and o.name != self._holding]
            views, planned = [], self._views(target)
            for k, (look_at, shows) in enumerate(planned):
                image = self._write_image()
                if image is not None:
                    self._stats.camera_images.append(image)
                views.append(View(look_at, image, tuple(self._detection(o, image) for o in candidates if shows(o))))
                found = any(query.logo is None or d.logo == query.logo for d in views[-1].detections)
                if found and k + 1 < len(planned):  # as the interface allows: stop at the object found
                    break
            return PerceptionResult(merge_detections(d for v in views for d in v.detections), tuple(views),
                                    complete=len(views) == len(planned))
        return self._action("perceive", (target, query), finish)

    def _views(self, target: LookTarget) -> list[tuple[tuple[float, float, float], Callable[[FakeObject], bool]]]:
        """(look-at point, which objects the image shows) per image."""
        if isinstance(target, ContainerInside):  # one look in, if the part stands open
            return [((self._pose.x, self._pose.y, 0.0),
                     lambda o: o.inside == target.part and target.part in self.openings)]
        if not isinstance(target, Surface):
            return [(tuple(target), lambda o: math.dist(o.position[:2], target[:2]) <= self.view_radius)]
        along = 0 if target.size[0] >= target.size[1] else 1
        length, overlap = target.size[along], 0.05
        count = max(1, math.ceil(length / self.view_span - 1e-9))
        views = []
        for k in range(count):
            lo, hi = -length / 2 + k * length / count, -length / 2 + (k + 1) * length / count
            middle = [0.0, 0.0]
            middle[along] = (lo + hi) / 2
            c, s = math.cos(target.yaw), math.sin(target.yaw)
            look_at = (target.centre[0] + c * middle[0] - s * middle[1], target.centre[1] + s * middle[0] + c * middle[1],
                       target.centre[2])

            def shows(o: FakeObject, lo: float = lo, hi: float = hi) -> bool:
                local = target.to_local((o.position[0], o.position[1]))
                return target.contains((o.position[0], o.position[1]), inset=-overlap) and lo - overlap <= local[along] <= hi + overlap
            views.append((look_at, shows))
        return views

    def _detection(self, o: FakeObject, image: Path | None) -> Detection:
        readable = self.logo_range is None or \
            math.hypot(o.position[0] - self._pose.x, o.position[1] - self._pose.y) <= self.logo_range + 1e-9
        return Detection(o.object_class, 0.9, o.position, o.logo if readable else None,
                         25.0 if o.logo and readable else 0.0, image, legible=readable)

    def find_reading_stance(self, target: tuple[float, float, float], object_class: str) -> RobotAction:
        """A stance `logo_range` short of the target on the line from here (NOT_LEGIBLE where it is unreachable)."""
        def finish() -> PlanarPose:
            standoff = min(self.stance_distance, self.logo_range if self.logo_range is not None else math.inf)
            if not self._reachable(target, math.inf):
                raise _Fail(FailureReason.NOT_LEGIBLE)
            dx, dy = self._pose.x - target[0], self._pose.y - target[1]
            distance = math.hypot(dx, dy) or 1.0
            x, y = target[0] + dx / distance * standoff, target[1] + dy / distance * standoff
            return PlanarPose(self._pose.floor, x, y, math.atan2(-dy, -dx))
        return self._action("find_reading_stance", (target, object_class), finish)

    def find_stance(self, target: tuple[float, float, float], surface: Surface | None,
                    object_class: str | None = None) -> RobotAction:
        def finish() -> PlanarPose:
            if self.stance_distance > self.reach or not self._reachable(target, math.inf):
                raise _Fail(FailureReason.UNREACHABLE)
            dx, dy = self._pose.x - target[0], self._pose.y - target[1]
            distance = math.hypot(dx, dy) or 1.0
            x, y = target[0] + dx / distance * self.stance_distance, target[1] + dy / distance * self.stance_distance
            return PlanarPose(self._pose.floor, x, y, math.atan2(-dy, -dx))
        return self._action("find_stance", (target, surface), finish)

    def plan_grasp(self, detection: Detection) -> RobotAction:
        def finish() -> GraspPlan:
            if not self._reachable(detection.position, self.reach):
                raise _Fail(FailureReason.UNREACHABLE)
            return GraspPlan("r", detection.position, ((0.0,) * 7, (0.1,) * 7), 0.0)
        return self._action("plan_grasp", detection, finish)

    def grasp(self, plan: GraspPlan, object_name: str) -> RobotAction:
        def finish() -> None:
            target = self._object_at(plan.object_position)
            if target is None:
                raise _Fail(FailureReason.GRASP_FAILED)
            self._holding = target.name
        return self._action("grasp", (plan, object_name), finish)

    def open(self, part: str) -> RobotAction:
        def finish() -> Opening:
            self.openings[part] = 1.0
            return Opening(part, 1.0, 1.0, self._pose)
        return self._action("open", part, finish)

    def close(self, part: str, from_opening_stance: bool = False) -> RobotAction:
        def finish() -> Opening:
            self.openings.pop(part, None)
            return Opening(part, 0.0, 0.0)
        return self._action("close", (part, from_opening_stance), finish)

    def place(self, position: tuple[float, float, float], surface: Surface | None = None) -> RobotAction:
        def finish() -> None:
            if self._holding is None:
                raise _Fail(FailureReason.NOT_HOLDING)
            if not self._reachable(position, self.reach):
                raise _Fail(FailureReason.UNREACHABLE)
            held = self.objects[self._holding]
            held.position, held.floor = position, self._pose.floor
            self._holding = None
        return self._action("place", position, finish)

    # --- internals ---------------------------------------------------------------------------
    def _object_at(self, position: tuple[float, float, float]) -> FakeObject | None:
        near = [o for o in self.objects.values()
                if o.floor == self._pose.floor and math.dist(o.position, position) < 0.05]
        return near[0] if near else None

    def _move_to(self, pose: PlanarPose) -> None:
        self._stats.travel_distance += math.hypot(pose.x - self._pose.x, pose.y - self._pose.y)
        self._pose = pose
        self._carry()

    def _carry(self) -> None:
        if self._holding is not None:
            held = self.objects[self._holding]
            held.floor = self._pose.floor
            held.position = (self._pose.x, self._pose.y, held.position[2])

    def _write_image(self) -> Path | None:
        if self.image_dir is None:
            return None
        self.image_dir.mkdir(parents=True, exist_ok=True)
        self._images += 1
        path = self.image_dir / f"fake_{self._images:03d}.png"
        cv2.imwrite(str(path), np.full((8, 8, 3), 128, dtype=np.uint8))
        return path


def fake_robot_factory(setup: "MissionSetup", out_dir: Path, meshcat: bool) -> FakeRobot:
    """A runner robot_factory: the fake robot at the scenario's start, seeing the scenario's world objects."""
    robot = FakeRobot(setup.start, image_dir=out_dir / "camera")
    for obj in setup.world_objects:
        level = setup.kb.map.level_at(Pose(*obj.position))
        robot.put(obj.name, obj.object_class, level.floor_number, obj.position, obj.logo)
    return robot
