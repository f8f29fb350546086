"""Grasp planning with Drake's InverseKinematics on a small plant of the PR2 and obstacle boxes.

The planner owns its own MultibodyPlant (the robot, nothing else) and adds the furniture it is
told about as boxes in its SceneGraph context for each query. The arm's links get collision
shapes copied from their visuals, because the simulation model gives collision geometry to the
base only; the robot's own pairs are filtered out (in the nominal pose many of them touch), so the
minimum-distance constraint only keeps the arm away from furniture.

A plan is a side or a top grasp (the object's class says which, executive/drake/object_classes.py), the
tool frame at the class's grasp point. A side grasp's x axis (the approach) lies within a cone around the
horizontal line from the shoulder, its z axis vertical so the fingers close horizontally; the pre-grasp is
the same orientation 10 cm back along the approach. A top grasp's x axis points down (the fingers still
close horizontally, at any heading), the pre-grasp 10 cm above: what the arm must reach is then the wrist,
the hand's length above the tool frame. An aligned grasp (a tray) turns the hand to the object's measured
heading as well, so that the object sits in the hand as the weld holds it (object_classes.Grasp.aligned).

The torso height is part of the plan (`plan_with_torso`): heights that put the shoulder level with or
just above the target come first (the arm then reaches farthest, with the forearm level), then higher
ones, then lower ones. Heights the arm cannot reach from at all, by the model's own arm length, are
skipped without IK.

The carry posture (`carry_configuration`) holds an object upright over the base: the arm and the object
stay inside the footprint the navigation plans with (the footprint's sides are obstacles for that IK),
clear of the base's top and of the torso (copies of their model geometry), as far back as they can be
(out of the head camera's view, which looks ahead). An object too wide to pass beside or in front of the torso
inside the footprint is held out ahead instead, as little as it takes: the footprint's front side then moves ahead
by the object's diameter for that IK, and the navigation plans with the outline the held object makes. An object
held at a known heading (an aligned grasp) is a box of its outline, which the IK turns to fit (a 0.30 x 0.22 m tray
fits lengthwise across the 0.32 m in front of the torso, where its 0.37 m circle would not).
"""
from __future__ import annotations

import dataclasses
import logging
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
from pydrake.geometry import (
    Box,
    CollisionFilterDeclaration,
    Cylinder,
    GeometryInstance,
    GeometrySet,
    ProximityProperties,
    Role,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics, MinimumDistanceLowerBoundConstraint
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.solvers import SnoptSolver, Solve, SolverOptions
from pydrake.systems.framework import DiagramBuilder

from executive.drake.models import ARM_JOINTS, add_arm_collision, add_pr2
from executive.drake.object_classes import SIDE, TOP, ObjectClass, up_in_tool
from executive.contract.robot import GraspPlan
from executive.contract.results import FailureReason
from knowledge.model import Pose, Size
from knowledge.robot_profile import PR2

LOG = logging.getLogger(__name__)

# The right arm's "arm forward" side-grasp posture (upper arm rolled so the elbow bends sideways),
# taken from a solution for a cup 0.7 m ahead of the base at table height; the left arm mirrors it.
NOMINAL_ARM = (-0.5, 0.45, -1.6, -1.45, 2.05, -0.4, -0.95)
# The right arm's carry postures, solutions of the carry IK: upper arm down and forward, rolled over so
# that the elbow folds the forearm back along the base's side, the gripper upright near the rear corner;
# for objects too wide to pass beside the torso, the gripper upright in front of it on the arm's side; for a
# hand pointing down (a top grasp: the kettle, at a torso of 0.21 m), the forearm across the base's side.
CARRY_POSTURES = ((-0.18, 1.12, -3.44, -2.08, 3.1, -0.08, 3.06), (0.71, 0.92, -3.53, -2.32, -1.55, -2.09, 1.82),
                  (-0.27, 1.03, -1.8, -2.17, -2.43, -2.04, -0.95))
_MIRRORED = (True, False, True, False, True, False, True)  # joints whose sign flips for the left arm
_BASE_JOINTS = ("z", "x", "y", "theta")
# Arm links that sit against the torso by construction (at the shoulder): the carry posture does not
# keep them clear of it.
_SHOULDER_LINK_SUFFIXES = ("upper_arm_link", "elbow_flex_link")
_KEEP_OUT_WALL = 0.2  # m: thickness of the boxes that stand for the footprint's sides in the carry IK
_FOLD_SAMPLES = 11  # configurations checked along a straight joint move into the carry posture
_FOLD_HALVINGS = 3  # at most this many levels of via points on the way into the carry posture
_CARRY_TORSO_HEIGHTS = 4  # torso heights across its travel (the lowest first) a carry posture is looked for at
_PULL_BACK_WEIGHT = 1e3  # per m^2 of the tool ahead of the base's centre, against 1 per rad^2 of the posture cost
_BOX_TURNS = (0.0, math.pi / 2)  # wrist rolls tried for a held box (its outline is the same turned half a turn)
_WRIST_ROLL = ARM_JOINTS.index("wrist_roll_joint")


def for_arm(arm: str, right_arm_posture: Sequence[float]) -> tuple[float, ...]:
    """A right-arm posture, mirrored for the left arm."""
    if arm == "r":
        return tuple(right_arm_posture)
    return tuple(-q if flip else q for q, flip in zip(right_arm_posture, _MIRRORED))


def _turned(posture: np.ndarray, turns: Sequence[float]) -> list[np.ndarray]:
    """`posture` with the wrist rolled by each of `turns` (the hand turned about its own axis)."""
    out = []
    for turn in turns:
        turned = np.array(posture, dtype=float)
        turned[_WRIST_ROLL] = math.remainder(turned[_WRIST_ROLL] + turn, 2 * math.pi)
        out.append(turned)
    return out


def nominal_arm(arm: str) -> tuple[float, ...]:
    """The initial guess of the first IK attempt for `arm`."""
    return for_arm(arm, NOMINAL_ARM)


@dataclass(frozen=True)
class GraspPlanResult:
    plan: GraspPlan | None
    failure: FailureReason | None
    message: str


@dataclass(frozen=True)
class HeldShape:
    """What the gripper holds, as the carry IK sees it, upright about the grasp point: a box of `box` (length
    along the object's x axis, width along its y) when the object sits in the hand at a known heading (an
    aligned grasp), else a cylinder of `radius`."""

    radius: float  # m: the object's footprint radius about the grasp point
    height: float  # m: its height
    grasp_height: float | None = None  # m: the tool frame above its bottom (None: at its middle)
    kind: str = SIDE  # the grasp that holds it
    box: tuple[float, float] | None = None  # m: its outline's length and width, at a known heading in the hand

    def in_tool(self) -> RigidTransform:
        """The shape's middle in the tool frame, oriented as the weld holds the object (object_classes.Grasp.
        object_in_tool): its z axis along the tool's up axis, its middle `height / 2 - grasp_height` above the
        tool frame; a top grasp holds its x axis along the tool's z axis."""
        above = self.height / 2 - (self.height / 2 if self.grasp_height is None else self.grasp_height)
        if self.kind == SIDE:
            return RigidTransform([0.0, 0.0, above])
        return RigidTransform(RotationMatrix.MakeYRotation(-math.pi / 2), [-above, 0.0, 0.0])

    @classmethod
    def of(cls, entry: ObjectClass, aligned: bool = False) -> "HeldShape":
        """An object of the registry's class `entry` in the hand; `aligned`: the hand was turned to its heading,
        so its outline (the box round its corners, for a class with a polygon outline) is known there."""
        box = None
        if aligned and entry.extent.corners:
            xs, ys = zip(*entry.extent.corners)
            box = (max(xs) - min(xs), max(ys) - min(ys))
        return cls(entry.grasp.held_radius, entry.extent.height, entry.grasp.height, entry.grasp.kind, box)

    def ahead(self) -> float:
        """How far it reaches from the grasp point toward the base's front while it passes over the front edge:
        a box is held across the base there (`across`), the half of its width; a cylinder, its radius."""
        return self.radius if self.box is None else min(self.box) / 2

    def across(self, base_yaw: float) -> float | None:
        """The heading (for the hand) that holds a box's length across a base facing `base_yaw`; None for a
        cylinder, which looks the same at any."""
        if self.box is None:
            return None
        return base_yaw + (math.pi / 2 if self.box[0] >= self.box[1] else 0.0)

    def geometry(self) -> Box | Cylinder:
        return Cylinder(self.radius, self.height) if self.box is None else Box(*self.box, self.height)


@dataclass(frozen=True)
class CarryPosture:
    """Arm joints that carry an object, how far ahead of the footprint's front the object may then reach
    (0 when it is held inside the footprint), and the lowest torso height from which the posture holds it
    clear of the base (it does from any height above: the arm and the torso rise together)."""

    joints: tuple[float, ...]
    held_out: float = 0.0
    min_torso: float = 0.0


@dataclass(frozen=True)
class GraspSettings:
    pregrasp_offset: float = 0.10  # metres back along the approach
    position_tolerance: float = 0.003
    approach_cone: float = 0.45  # rad between the tool's x axis and the horizontal shoulder->object line
    vertical_tolerance: float = 0.15  # rad between the tool's z axis and the vertical
    clearance: float = 0.01  # minimum distance between the arm and any obstacle box
    restarts: int = 4  # random initial guesses tried after the nominal one
    major_iterations: int = 150  # SNOPT's limit per attempt
    approach_steps: int = 1  # IK points on the straight line between pre-grasp and grasp
    torso_samples: int = 5  # torso heights tried across its travel, besides the one level with the target


class GraspPlanner:
    """Plans pre-grasp and grasp configurations of one PR2 arm for an object at a point."""

    def __init__(self, drake_models: Path | None = None, settings: GraspSettings = GraspSettings(),
                 seed: int = 0) -> None:
        self.settings = settings
        self._rng = np.random.default_rng(seed)
        builder = DiagramBuilder()
        self.plant, self.scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        self._robot = add_pr2(self.plant, drake_models)
        self._arm_geometries = {arm: self._add_arm_collision(arm) for arm in ("r", "l")}
        self.plant.Finalize()
        self._filter_robot_pairs()
        self._diagram = builder.Build()
        self._context = self._diagram.CreateDefaultContext()
        self._sg_context = self.scene_graph.GetMyMutableContextFromRoot(self._context)
        self._plant_context = self.plant.GetMyMutableContextFromRoot(self._context)
        self._q_default = self.plant.GetPositions(self._plant_context).copy()
        torso = self.plant.GetJointByName("torso_lift_joint", self._robot)
        self.torso_range = (float(torso.position_lower_limits()[0]), float(torso.position_upper_limits()[0]))
        self._lift_offset, self._arm_length, self._hand, self._nominal_drop = {}, {}, {}, {}
        for arm in ("r", "l"):
            self._lift_offset[arm], self._arm_length[arm], self._hand[arm] = self._measure_arm(arm)
            origin = (0.0, 0.0, 0.0, 0.0)
            self._nominal_drop[arm] = float(self.shoulder_position(origin, 0.0, arm)[2]
                                            - self.tool_position(origin, 0.0, nominal_arm(arm), arm)[2])
        self._carry_cache: dict[tuple, tuple[float, ...] | None] = {}
        # A restart from elsewhere beats a long struggle from a bad start.
        self._options = SolverOptions()
        self._options.SetOption(SnoptSolver.id(), "Major iterations limit", settings.major_iterations)

    # -- model set-up -----------------------------------------------------------------------------

    def _add_arm_collision(self, arm: str) -> list:
        """Collision copies of the arm links' visuals, where a link has no collision geometry."""
        return add_arm_collision(self.plant, self.scene_graph.model_inspector(), self._robot, arm, ProximityProperties())

    def _measure_arm(self, arm: str) -> tuple[float, float, float]:
        """Shoulder pan axis -> lift axis offset, lift axis -> tool frame length and wrist flex axis -> tool
        frame length, the arm stretched (all its joints at zero): the reach the planner's quick rejection
        uses, from the model itself."""
        q = self._q_default.copy()
        q[self._arm_indices(arm)] = 0.0
        self.plant.SetPositions(self._plant_context, q)
        at = lambda name: self.plant.GetFrameByName(f"{arm}_{name}", self._robot).CalcPoseInWorld(  # noqa: E731
            self._plant_context).translation()
        pan, lift, tool = at("shoulder_pan_link"), at("shoulder_lift_link"), at("gripper_tool_frame")
        wrist = at("wrist_flex_link")
        return float(np.linalg.norm((lift - pan)[:2])), float(np.linalg.norm(tool - lift)), float(np.linalg.norm(tool - wrist))

    def _filter_robot_pairs(self) -> None:
        """Ignore robot-robot pairs, and drop the base's proximity role: it stands still while planning."""
        robot_geometries = []
        for index in self.plant.GetBodyIndices(self._robot):
            robot_geometries += self.plant.GetCollisionGeometriesForBody(self.plant.get_body(index))
        arm_geometries = {g for ids in self._arm_geometries.values() for g in ids}
        source = self.plant.get_source_id()
        for geometry in robot_geometries:
            if geometry not in arm_geometries:
                self.scene_graph.RemoveRole(source, geometry, Role.kProximity)
        self.scene_graph.collision_filter_manager().Apply(
            CollisionFilterDeclaration().ExcludeWithin(GeometrySet(list(arm_geometries))))

    # -- queries ----------------------------------------------------------------------------------

    def arm_joint_names(self, arm: str) -> list[str]:
        return [f"{arm}_{name}" for name in ARM_JOINTS]

    def _arm_indices(self, arm: str) -> list[int]:
        return [self.plant.GetJointByName(name, self._robot).position_start() for name in self.arm_joint_names(arm)]

    def _set_fixed_joints(self, base_pose: tuple[float, float, float, float], torso_height: float) -> np.ndarray:
        q = self._q_default.copy()
        for name, value in zip(_BASE_JOINTS, (base_pose[2], base_pose[0], base_pose[1], base_pose[3])):
            q[self.plant.GetJointByName(name, self._robot).position_start()] = value
        q[self.plant.GetJointByName("torso_lift_joint", self._robot).position_start()] = torso_height
        self.plant.SetPositions(self._plant_context, q)
        return q

    def _add_obstacles(self, obstacles: Sequence[tuple[Pose, Size]], arm: str) -> list:
        source = self.plant.get_source_id()
        world = self.scene_graph.world_frame_id()
        ids = []
        for k, (pose, size) in enumerate(obstacles):
            instance = GeometryInstance(RigidTransform(RotationMatrix.MakeZRotation(pose.yaw), [pose.x, pose.y, pose.z]),
                                        Box(size.depth, size.width, size.height), f"obstacle_{k}")
            instance.set_proximity_properties(ProximityProperties())
            ids.append(self.scene_graph.RegisterGeometry(self._sg_context, source, world, instance))
        other = "l" if arm == "r" else "r"
        if ids:  # the other arm stays where it is: its distance to furniture is not this plan's concern
            self.scene_graph.collision_filter_manager(self._sg_context).Apply(
                CollisionFilterDeclaration().ExcludeBetween(GeometrySet(self._arm_geometries[other]), GeometrySet(ids)))
        return ids

    def _remove_obstacles(self, ids: list) -> None:
        for geometry in ids:
            self.scene_graph.RemoveGeometry(self._sg_context, self.plant.get_source_id(), geometry)

    def shoulder_position(self, base_pose: tuple[float, float, float, float], torso_height: float,
                          arm: str = "r") -> np.ndarray:
        """The shoulder pan axis's origin (the point the arm turns about) in the world."""
        self._set_fixed_joints(base_pose, torso_height)
        frame = self.plant.GetFrameByName(f"{arm}_shoulder_pan_link", self._robot)
        return frame.CalcPoseInWorld(self._plant_context).translation()

    def reach_shortfall(self, base_pose: tuple[float, float, float, float], torso_height: float,
                        target: Sequence[float], arm: str = "r", kind: str = SIDE) -> float:
        """How far (m) `target` lies beyond the arm's reach; <= 0 when the stretched arm could get there.

        The lift axis sits `lift_offset` out from the pan axis, turned toward the target at best, and the
        tool frame is at most the stretched arm's length from it: a bound no configuration can beat. For a
        top grasp the wrist, the hand's length above the target, must be within the arm's length without it.
        """
        shoulder = self.shoulder_position(base_pose, torso_height, arm)
        d = np.asarray(target, dtype=float) - shoulder
        length = self._arm_length[arm]
        if kind == TOP:
            d[2] += self._hand[arm]
            length -= self._hand[arm]
        return float(math.hypot(math.hypot(d[0], d[1]) - self._lift_offset[arm], d[2]) - length)

    def torso_heights(self, base_pose: tuple[float, float, float, float], target: Sequence[float],
                      arm: str = "r", current: float | None = None, kind: str = SIDE) -> list[float]:
        """Torso heights to try for `target`, the most comfortable first: the shoulder level with the
        target, then heights with the shoulder above it (nearest first), then below it (nearest first).
        The `current` height goes first when it already puts the shoulder above the target by no more
        than the nominal posture drops the tool below the shoulder: the lift is slow, and not needed. For a
        top grasp, the wrist (the hand's length above the target) stands for the target."""
        lo, hi = self.torso_range
        reach_z = target[2] + (self._hand[arm] if kind == TOP else 0.0)
        exactly_level = lo + reach_z - self.shoulder_position(base_pose, lo, arm)[2]
        level = float(np.clip(exactly_level, lo, hi))
        samples = np.linspace(lo, hi, self.settings.torso_samples)
        heights = [level] + [float(h) for h in samples if abs(h - level) > 1e-3]
        above = sorted((h for h in heights if h >= level), key=lambda h: h - level)
        below = sorted((h for h in heights if h < level), key=lambda h: level - h)
        if current is not None and 0.0 <= current - exactly_level <= self._nominal_drop[arm]:
            return [current] + [h for h in above + below if abs(h - current) > 1e-3]
        return above + below

    def plan_with_torso(self, base_pose: tuple[float, float, float, float],
                        object_position: tuple[float, float, float], obstacles: Sequence[tuple[Pose, Size]] = (),
                        arm: str = "r", current: float | None = None, kind: str = SIDE,
                        heading: float | None = None) -> GraspPlanResult:
        """`plan` at the first torso height (in `torso_heights` order) that works."""
        start = time.perf_counter()
        failures = []
        for torso in self.torso_heights(base_pose, object_position, arm, current, kind):
            result = self.plan(base_pose, torso, object_position, obstacles, arm, kind, heading)
            if result.plan is not None:
                plan = dataclasses.replace(result.plan, solve_time=time.perf_counter() - start)
                return GraspPlanResult(plan, None, f"{result.message} (torso {torso:.2f} m)")
            failures.append((torso, result.message))
        tried = ", ".join(f"{torso:.2f}" for torso, _ in failures)
        return GraspPlanResult(None, FailureReason.UNREACHABLE,
                               f"{failures[0][1]}; no torso height works either (tried {tried} m)")

    def plan(self, base_pose: tuple[float, float, float, float], torso_height: float,
             object_position: tuple[float, float, float], obstacles: Sequence[tuple[Pose, Size]] = (),
             arm: str = "r", kind: str = SIDE, heading: float | None = None) -> GraspPlanResult:
        """Pre-grasp and grasp configurations of `arm` for a `kind` grasp with the tool at `object_position`
        (with a `heading`: the hand turned so that the object's x axis in the hand lies along it, either way).

        base_pose: (x, y, z, theta) of the base joints; torso_height: the torso lift joint.
        Fails with UNREACHABLE (and says why) so that the caller can move the base and retry.
        """
        if arm not in ("r", "l"):
            raise ValueError(f"arm must be 'r' or 'l', not {arm!r}")
        start = time.perf_counter()
        target = np.asarray(object_position, dtype=float)
        where = f"({target[0]:.2f}, {target[1]:.2f}, {target[2]:.2f})"
        shortfall = self.reach_shortfall(base_pose, torso_height, target, arm, kind)
        if shortfall > self.settings.position_tolerance:
            return GraspPlanResult(None, FailureReason.UNREACHABLE,
                                   f"object at {where} is {shortfall:.2f} m beyond the {arm} arm's reach "
                                   f"from the shoulder (arm {self._arm_length[arm]:.2f} m)")
        shoulder = self.shoulder_position(base_pose, torso_height, arm)
        if kind == TOP:
            approach = np.array([0.0, 0.0, -1.0])
        else:
            approach = target[:2] - shoulder[:2]
            if np.linalg.norm(approach) < 0.05:
                return GraspPlanResult(None, FailureReason.UNREACHABLE, "object directly above or below the shoulder")
            approach = np.append(approach / np.linalg.norm(approach), 0.0)
        q_fixed = self.plant.GetPositions(self._plant_context).copy()
        obstacle_ids = self._add_obstacles(obstacles, arm)
        try:
            path, failure = self._grasp_path(q_fixed, arm, target, approach, kind, heading)
        finally:
            self._remove_obstacles(obstacle_ids)
        elapsed = time.perf_counter() - start
        if path is None:
            return GraspPlanResult(None, FailureReason.UNREACHABLE, failure)
        idx = self._arm_indices(arm)
        trajectory = tuple(tuple(float(v) for v in q[idx]) for q in path)
        LOG.debug("grasp planned for %s in %.1f ms", target, elapsed * 1e3)
        plan = GraspPlan(arm, tuple(float(v) for v in target), trajectory, float(torso_height), elapsed, heading)
        return GraspPlanResult(plan, None, f"grasp planned in {elapsed * 1e3:.0f} ms")

    def _grasp_path(self, q_fixed: np.ndarray, arm: str, target: np.ndarray, approach: np.ndarray,
                    kind: str, heading: float | None = None) -> tuple[list[np.ndarray] | None, str]:
        """Full configurations pre-grasp ... grasp, or None and why not. A side grasp's approach keeps to a
        cone about its horizontal line; a top grasp's is the tool's up axis, which every pose keeps."""
        where = f"({target[0]:.2f}, {target[1]:.2f}, {target[2]:.2f})"
        cone, up = (approach if kind == SIDE else None), up_in_tool(kind)
        q_grasp, attempts = self._solve(q_fixed, arm, target, cone, seed_q=None, up=up, heading=heading)
        if q_grasp is None:
            return None, f"no collision-free grasp pose of the {arm} arm for an object at {where} ({attempts} IK attempts)"
        # Pre-grasp, then points along the straight approach, each seeded by its neighbour.
        steps = self.settings.approach_steps + 1
        path = [q_grasp]
        for k in range(1, steps + 1):
            point = target - self.settings.pregrasp_offset * k / steps * approach
            q, _ = self._solve(q_fixed, arm, point, cone, seed_q=path[0], up=up, heading=heading)
            if q is None:
                stage = "pre-grasp pose" if k == steps else "straight approach"
                return None, f"no collision-free {stage} of the {arm} arm for an object at {where}"
            path.insert(0, q)
        return path, ""

    # -- carrying ---------------------------------------------------------------------------------

    def carry_configuration(self, arm: str, held: HeldShape, near: Sequence[float]) -> CarryPosture | None:
        """Arm joints that hold `held` upright over the base, as near `near` (where the arm is) as the
        constraints allow, so that the move there sweeps little; None when no such posture exists. Upright:
        the tool's up axis for the grasp that holds it (`held.kind`) vertical. When no posture holds it inside
        the footprint, one that holds it out ahead by at most its diameter.

        Solved with the torso all the way down first, where the base's top is nearest: the same joints then
        keep the object clear of the base at any torso height. A hand pointing down (a top grasp) may find
        room beside the torso only with the shoulder higher: then at the lowest of a few heights up the travel
        where it does, which the torso must not go below while carrying (`min_torso`).
        """
        start = time.perf_counter()
        lowest, highest = self.torso_range
        attempts = [(0.0, float(h)) for h in np.linspace(lowest, highest, _CARRY_TORSO_HEIGHTS)]
        attempts.append((2 * held.radius + self.settings.clearance, lowest))
        posture = None
        for held_out, torso in attempts:
            q_fixed = self._set_fixed_joints((0.0, 0.0, 0.0, 0.0), torso)
            keep_out = self._register_keep_out(arm, held_out)
            held_id = self._register_held(arm, held)
            try:
                solution = self._solve_carry_ik(q_fixed, arm, np.asarray(near, dtype=float), up_in_tool(held.kind),
                                                pull_back=held_out > 0, turns=_BOX_TURNS if held.box else (0.0,))
            finally:
                self._remove_obstacles([*keep_out, held_id])
            if solution is not None:
                posture = CarryPosture(solution, held_out, torso)
                break
        LOG.info("carry posture of the %s arm: %s in %.0f ms", arm,
                 "none" if posture is None else "held out ahead" if posture.held_out else
                 f"found (torso at least {posture.min_torso:.2f} m)", (time.perf_counter() - start) * 1e3)
        return posture

    def fold(self, base_pose: tuple[float, float, float, float], torso_height: float, start: Sequence[float],
             end: Sequence[float], arm: str = "r", kind: str = SIDE,
             heading: float | None = None) -> list[tuple[float, ...]]:
        """Arm configurations from `start` (the tool over the base's front edge) to `end` (the carry posture)
        that never take the tool farther ahead than it starts, so that what it holds stays over the base:
        `[end]` when moving the joints straight there does, else with via points, each halfway between its
        neighbours' tool positions (the tool upright), as many halvings as it takes."""
        X_BW = RigidTransform(RotationMatrix.MakeZRotation(base_pose[3]),
                              [base_pose[0], base_pose[1], base_pose[2]]).inverse()
        ahead = lambda q: (X_BW @ self.tool_position(base_pose, torso_height, q, arm))[0]  # noqa: E731
        limit = ahead(start) + self.settings.position_tolerance

        def between(a: np.ndarray, b: np.ndarray, depth: int) -> list[np.ndarray]:
            if depth == _FOLD_HALVINGS or all(ahead((1 - t) * a + t * b) <= limit
                                              for t in np.linspace(0.0, 1.0, _FOLD_SAMPLES)):
                return [b]
            middle = (self.tool_position(base_pose, torso_height, a, arm)
                      + self.tool_position(base_pose, torso_height, b, arm)) / 2
            via = self.waypoint(base_pose, torso_height, middle, a, arm, kind, heading)
            if via is None:
                LOG.warning("no via point while folding the %s arm at %s", arm, np.round(middle, 2))
                return [b]
            return between(a, np.asarray(via), depth + 1) + between(np.asarray(via), b, depth + 1)

        return [tuple(float(v) for v in q) for q in between(np.asarray(start, float), np.asarray(end, float), 0)]

    def _world_copies(self, body_name: str) -> list[tuple[object, RigidTransform]]:
        """A robot body's geometry (collision shapes, else its visuals) as shapes posed in the world."""
        inspector = self.scene_graph.model_inspector()
        body = self.plant.GetBodyByName(body_name, self._robot)
        geometries = self.plant.GetCollisionGeometriesForBody(body) or self.plant.GetVisualGeometriesForBody(body)
        X_WB = body.EvalPoseInWorld(self._plant_context)
        return [(inspector.GetShape(g).Clone(), X_WB @ inspector.GetPoseInFrame(g)) for g in geometries]

    def _register_keep_out(self, arm: str, held_out: float = 0.0) -> list:
        """What a carrying arm must stay clear of: the footprint's sides (as walls; the front one `held_out`
        ahead of the footprint), the base, the torso."""
        length, width = PR2.footprint.length, PR2.footprint.width
        t, h = _KEEP_OUT_WALL, 3.0
        walls = [((-(length + t) / 2, 0.0), (t, width + 2 * t)), (((length + t) / 2 + held_out, 0.0), (t, width + 2 * t))]
        walls += [((held_out / 2, sy * (width + t) / 2), (length + held_out + 2 * t, t)) for sy in (-1, 1)]
        shapes = [(Box(dx, dy, h), RigidTransform([cx, cy, h / 2])) for (cx, cy), (dx, dy) in walls]
        torso = self._world_copies("torso_lift_link")
        shapes += self._world_copies("base_link") + torso
        source, world = self.plant.get_source_id(), self.scene_graph.world_frame_id()
        ids = []
        for k, (shape, X_WG) in enumerate(shapes):
            instance = GeometryInstance(X_WG, shape, f"keep_out_{k}")
            instance.set_proximity_properties(ProximityProperties())
            ids.append(self.scene_graph.RegisterGeometry(self._sg_context, source, world, instance))
        other = "l" if arm == "r" else "r"
        shoulder = [g for suffix in _SHOULDER_LINK_SUFFIXES
                    for g in self.plant.GetCollisionGeometriesForBody(self.plant.GetBodyByName(f"{arm}_{suffix}",
                                                                                               self._robot))]
        manager = self.scene_graph.collision_filter_manager(self._sg_context)
        manager.Apply(CollisionFilterDeclaration().ExcludeBetween(GeometrySet(self._arm_geometries[other]),
                                                                  GeometrySet(ids)))
        manager.Apply(CollisionFilterDeclaration().ExcludeBetween(GeometrySet(shoulder),
                                                                  GeometrySet(ids[-len(torso):] if torso else [])))
        return ids

    def _register_held(self, arm: str, held: HeldShape):
        """The held object's shape on the gripper, clear of nothing on the arm."""
        tool = self.plant.GetFrameByName(f"{arm}_gripper_tool_frame", self._robot)
        frame_id = self.plant.GetBodyFrameIdOrThrow(tool.body().index())
        instance = GeometryInstance(tool.GetFixedPoseInBodyFrame() @ held.in_tool(), held.geometry(), "held_object")
        instance.set_proximity_properties(ProximityProperties())
        held_id = self.scene_graph.RegisterGeometry(self._sg_context, self.plant.get_source_id(), frame_id, instance)
        arms = [g for ids in self._arm_geometries.values() for g in ids]
        self.scene_graph.collision_filter_manager(self._sg_context).Apply(
            CollisionFilterDeclaration().ExcludeBetween(GeometrySet([held_id]), GeometrySet(arms)))
        return held_id

    def _solve_carry_ik(self, q_fixed: np.ndarray, arm: str, near: np.ndarray, up: tuple[float, float, float],
                        pull_back: bool = False, turns: Sequence[float] = (0.0,)) -> tuple[float, ...] | None:
        """The posture nearest `near` that meets the carry constraints, solved toward `near` from `near` and
        from each of CARRY_POSTURES; failing that, toward each of CARRY_POSTURES from itself (the one
        nearest `near` wins); failing that, toward `near` from random postures. With `pull_back`, the tool
        as far back over the base as the constraints allow comes before nearness to `near`. Each posture is
        also tried with the hand turned by each of `turns` (for a box, which fits one way round and not the
        other, and which the local solver does not turn through the keep-out walls by itself)."""
        lower, upper = self.arm_limits(arm)
        postures = [turned for posture in CARRY_POSTURES for turned in _turned(np.asarray(for_arm(arm, posture)), turns)]
        toward_near = [(near, seed) for seed in (*_turned(near, turns), *postures)]
        toward_postures = [(posture, posture) for posture in postures]
        at_random = [(near, self._rng.uniform(lower, upper)) for _ in range(self.settings.restarts)]
        for attempts, first_will_do in ((toward_near, True), (toward_postures, False), (at_random, True)):
            found = []
            for nominal, seed in attempts:
                q = self._carry_attempt(q_fixed, arm, nominal, seed, up, pull_back)
                if q is not None:
                    found.append(q)
                    if first_will_do:
                        break
            if found:
                return tuple(float(v) for v in min(found, key=lambda q: float(np.linalg.norm(q - near))))
        return None

    def _carry_attempt(self, q_fixed: np.ndarray, arm: str, nominal: np.ndarray, seed: np.ndarray,
                       up: tuple[float, float, float], pull_back: bool) -> np.ndarray | None:
        arm_idx = self._arm_indices(arm)
        prog, q = self._carry_ik(q_fixed, arm, nominal, up, pull_back)
        guess = q_fixed.copy()
        guess[arm_idx] = seed
        result = Solve(prog, guess, self._options)
        solution = result.GetSolution(q)
        LOG.debug("carry IK: %s", result.get_solution_result())
        # SNOPT sometimes stops short of its optimality tolerance at a point that meets every constraint:
        # for a posture, meeting the constraints is what counts.
        if result.is_success() or prog.CheckSatisfied(prog.GetAllConstraints(), solution, 1e-5):
            return solution[arm_idx]
        return None

    def _arm_program(self, q_fixed: np.ndarray, arm: str):
        """An IK program in which only `arm` moves (base, torso, head and the other arm held at `q_fixed`),
        within its joint limits (continuous rolls: one turn is enough); with its tool frame and the world's."""
        ik = InverseKinematics(self.plant, self._plant_context, with_joint_limits=True)
        q = ik.q()
        prog = ik.get_mutable_prog()
        arm_idx = self._arm_indices(arm)
        fixed = np.ones(len(q_fixed), dtype=bool)
        fixed[arm_idx] = False
        prog.AddBoundingBoxConstraint(q_fixed[fixed], q_fixed[fixed], q[fixed])
        lower, upper = self.arm_limits(arm)
        prog.AddBoundingBoxConstraint(lower, upper, q[arm_idx])
        tool = self.plant.GetFrameByName(f"{arm}_gripper_tool_frame", self._robot)
        return ik, prog, q, arm_idx, tool, self.plant.world_frame()

    def _carry_ik(self, q_fixed: np.ndarray, arm: str, nominal: np.ndarray, up: tuple[float, float, float],
                  pull_back: bool):
        """The carry IK program: only the arm moves, the tool upright, everything clear of the keep-out
        geometry, the posture near `nominal` (with `pull_back`, the tool first of all near the base's centre
        line across its front, so that what it holds out ahead sticks out as little as it can)."""
        s = self.settings
        ik, prog, q, arm_idx, tool, world = self._arm_program(q_fixed, arm)
        ik.AddAngleBetweenVectorsConstraint(tool, up, world, [0.0, 0.0, 1.0], 0.0, s.vertical_tolerance)
        # on the arm's own side of the base, so that the arm never reaches across in front of the torso
        side = [-np.inf, 0.0] if arm == "r" else [0.0, np.inf]
        ik.AddPositionConstraint(tool, np.zeros(3), world, [-np.inf, side[0], -np.inf], [np.inf, side[1], np.inf])
        prog.AddConstraint(MinimumDistanceLowerBoundConstraint(self.plant, s.clearance, self._plant_context), q)
        prog.AddQuadraticErrorCost(np.eye(len(arm_idx)), nominal, q[arm_idx])
        if pull_back:  # the base stands at the origin facing +x in this program
            ik.AddPositionCost(world, np.zeros(3), tool, np.zeros(3), np.diag([_PULL_BACK_WEIGHT, 0.0, 0.0]))
        return prog, q

    def waypoint(self, base_pose: tuple[float, float, float, float], torso_height: float, point: Sequence[float],
                 seed: Sequence[float], arm: str = "r", kind: str = SIDE,
                 heading: float | None = None) -> tuple[float, ...] | None:
        """Arm joints with the tool at `point` (at any heading, or turned to `heading`), its up axis for a `kind`
        grasp vertical, solved from `seed` (where the arm is coming from): the via points between a plan's ends
        and the carry posture."""
        q_fixed = self._set_fixed_joints(base_pose, torso_height)
        arm_idx = self._arm_indices(arm)
        seed_q = q_fixed.copy()
        seed_q[arm_idx] = seed
        q, _ = self._solve(q_fixed, arm, np.asarray(point, dtype=float), None, seed_q, up_in_tool(kind), heading)
        return None if q is None else tuple(float(v) for v in q[arm_idx])

    def tool_position(self, base_pose: tuple[float, float, float, float], torso_height: float,
                      arm_configuration: Sequence[float], arm: str = "r") -> np.ndarray:
        """Forward kinematics: where the tool frame is for an arm configuration (for checks)."""
        q = self._set_fixed_joints(base_pose, torso_height)
        q[self._arm_indices(arm)] = arm_configuration
        self.plant.SetPositions(self._plant_context, q)
        return self.plant.GetFrameByName(f"{arm}_gripper_tool_frame", self._robot).CalcPoseInWorld(
            self._plant_context).translation()

    # -- IK ---------------------------------------------------------------------------------------

    def _ik(self, q_fixed: np.ndarray, arm: str, target: np.ndarray, approach: np.ndarray | None,
            nominal: np.ndarray, weight: float, with_clearance: bool, level_forearm: bool,
            up: tuple[float, float, float], heading: float | None = None):
        """The IK program: fixed base, torso, head and other arm; tool pose constraints (the approach
        cone only where given, the tool's `up` axis vertical, the hand turned to a `heading` where given);
        posture cost."""
        s = self.settings
        ik, prog, q, arm_idx, tool, world = self._arm_program(q_fixed, arm)
        tol = np.full(3, s.position_tolerance)
        ik.AddPositionConstraint(tool, np.zeros(3), world, target - tol, target + tol)
        if approach is not None:
            ik.AddAngleBetweenVectorsConstraint(tool, [1.0, 0.0, 0.0], world, approach, 0.0, s.approach_cone)
        ik.AddAngleBetweenVectorsConstraint(tool, up, world, [0.0, 0.0, 1.0], 0.0, s.vertical_tolerance)
        if heading is not None:
            # the object's x axis in the hand along the heading, either way (the outline looks the same turned
            # half a turn): its y axis in the hand, the tool's y axis for either grasp, across the heading
            across = [math.cos(heading), math.sin(heading), 0.0]
            ik.AddAngleBetweenVectorsConstraint(tool, [0.0, 1.0, 0.0], world, across, math.pi / 2 - s.vertical_tolerance,
                                                math.pi / 2 + s.vertical_tolerance)
        # Keep the elbow and wrist no lower than the tool: the forearm then runs level or slopes down
        # towards the object, the cheap kinematic way to stay clear of the surface the object is on.
        for link in ("elbow_flex_link", "wrist_flex_link") if level_forearm else ():
            frame = self.plant.GetFrameByName(f"{arm}_{link}", self._robot)
            ik.AddPositionConstraint(frame, np.zeros(3), world, [-np.inf, -np.inf, target[2] - tol[2]],
                                     [np.inf, np.inf, np.inf])
        if with_clearance:
            prog.AddConstraint(MinimumDistanceLowerBoundConstraint(self.plant, s.clearance, self._plant_context), q)
        prog.AddQuadraticErrorCost(weight * np.eye(len(arm_idx)), nominal[arm_idx], q[arm_idx])
        return prog, q

    def arm_limits(self, arm: str) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper joint limits of the arm, continuous joints bounded to one turn."""
        idx = self._arm_indices(arm)
        lower = self.plant.GetPositionLowerLimits()[idx]
        upper = self.plant.GetPositionUpperLimits()[idx]
        return np.where(np.isfinite(lower), lower, -math.pi), np.where(np.isfinite(upper), upper, math.pi)

    def _clear(self, q: np.ndarray, clearance: float) -> bool:
        """Is configuration `q` at least `clearance` away from every obstacle?"""
        self.plant.SetPositions(self._plant_context, q)
        query = self.scene_graph.get_query_output_port().Eval(self._sg_context)
        pairs = query.ComputeSignedDistancePairwiseClosestPoints(clearance)
        return all(pair.distance >= clearance for pair in pairs)

    def _solve(self, q_fixed: np.ndarray, arm: str, target: np.ndarray, approach: np.ndarray | None,
               seed_q: np.ndarray | None, up: tuple[float, float, float],
               heading: float | None = None) -> tuple[np.ndarray | None, int]:
        """Solve from the seed (or the nominal posture), then from random postures.

        Each attempt first solves without the (expensive) clearance constraint and adds it only
        when the kinematic solution comes too close to an obstacle. The level-forearm guide is
        dropped in a second round, for targets (or arm models) it makes infeasible.
        """
        arm_idx = self._arm_indices(arm)
        nominal = q_fixed.copy()
        nominal[arm_idx] = nominal_arm(arm) if seed_q is None else seed_q[arm_idx]
        weight = 1.0 if seed_q is not None else 0.05
        lower, upper = self.arm_limits(arm)
        attempt = 0
        for level_forearm in (True, False):
            prog, q = self._ik(q_fixed, arm, target, approach, nominal, weight, False, level_forearm, up, heading)
            guarded = None
            guess = nominal
            for _ in range(self.settings.restarts + 1):
                attempt += 1
                result = Solve(prog, guess, self._options)
                LOG.debug("IK attempt %d: %s", attempt, result.get_solution_result())
                if result.is_success():
                    solution = result.GetSolution(q)
                    if self._clear(solution, self.settings.clearance):
                        return solution, attempt
                    if guarded is None:
                        guarded = self._ik(q_fixed, arm, target, approach, nominal, weight, True, level_forearm, up,
                                           heading)
                    result = Solve(guarded[0], solution, self._options)
                    LOG.debug("IK attempt %d with clearance: %s", attempt, result.get_solution_result())
                    if result.is_success():
                        return result.GetSolution(guarded[1]), attempt
                guess = q_fixed.copy()
                guess[arm_idx] = self._rng.uniform(lower, upper)
        return None, attempt
