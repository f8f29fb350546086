"""Grasp planning with Drake's InverseKinematics on a small plant of the PR2 and obstacle boxes.

The planner owns its own MultibodyPlant (the robot, nothing else) and adds the furniture it is
told about as boxes in its SceneGraph context for each query. The arm's links get collision
shapes copied from their visuals, because the simulation model gives collision geometry to the
base only; the robot's own pairs are filtered out (in the nominal pose many of them touch), so the
minimum-distance constraint only keeps the arm away from furniture.

A plan is a side grasp: the tool frame at the object's centre, its x axis (the approach) within a
cone around the horizontal line from the shoulder, its z axis vertical so the fingers close
horizontally. The pre-grasp is the same orientation 10 cm back along the approach.
"""
from __future__ import annotations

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
from executive.robot import FailureReason, GraspPlan
from knowledge.model import Pose, Size

LOG = logging.getLogger(__name__)

# The right arm's "arm forward" side-grasp posture (upper arm rolled so the elbow bends sideways),
# taken from a solution for a cup 0.7 m ahead of the base at table height; the left arm mirrors it.
NOMINAL_ARM = (-0.5, 0.45, -1.6, -1.45, 2.05, -0.4, -0.95)
_MIRRORED = (True, False, True, False, True, False, True)  # joints whose sign flips for the left arm
_BASE_JOINTS = ("z", "x", "y", "theta")


def nominal_arm(arm: str) -> tuple[float, ...]:
    """The initial guess of the first IK attempt for `arm`."""
    if arm == "r":
        return NOMINAL_ARM
    return tuple(-q if flip else q for q, flip in zip(NOMINAL_ARM, _MIRRORED))


@dataclass(frozen=True)
class GraspPlanResult:
    plan: GraspPlan | None
    failure: FailureReason | None
    message: str


@dataclass(frozen=True)
class GraspSettings:
    reach: float = 1.1  # shoulder -> object distance beyond which no IK is tried
    pregrasp_offset: float = 0.10  # metres back along the approach
    position_tolerance: float = 0.003
    approach_cone: float = 0.45  # rad between the tool's x axis and the horizontal shoulder->object line
    vertical_tolerance: float = 0.15  # rad between the tool's z axis and the vertical
    clearance: float = 0.01  # minimum distance between the arm and any obstacle box
    restarts: int = 4  # random initial guesses tried after the nominal one
    major_iterations: int = 150  # SNOPT's limit per attempt
    approach_steps: int = 1  # IK points on the straight line between pre-grasp and grasp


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
        # A restart from elsewhere beats a long struggle from a bad start.
        self._options = SolverOptions()
        self._options.SetOption(SnoptSolver.id(), "Major iterations limit", settings.major_iterations)

    # -- model set-up -----------------------------------------------------------------------------

    def _add_arm_collision(self, arm: str) -> list:
        """Collision copies of the arm links' visuals, where a link has no collision geometry."""
        return add_arm_collision(self.plant, self.scene_graph.model_inspector(), self._robot, arm, ProximityProperties())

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
        self._set_fixed_joints(base_pose, torso_height)
        frame = self.plant.GetFrameByName(f"{arm}_shoulder_pan_link", self._robot)
        return frame.CalcPoseInWorld(self._plant_context).translation()

    def plan(self, base_pose: tuple[float, float, float, float], torso_height: float,
             object_position: tuple[float, float, float], obstacles: Sequence[tuple[Pose, Size]] = (),
             arm: str = "r") -> GraspPlanResult:
        """Pre-grasp and grasp configurations of `arm` for an object centred at `object_position`.

        base_pose: (x, y, z, theta) of the base joints; torso_height: the torso lift joint.
        Fails with UNREACHABLE (and says why) so that the caller can move the base and retry.
        """
        if arm not in ("r", "l"):
            raise ValueError(f"arm must be 'r' or 'l', not {arm!r}")
        start = time.perf_counter()
        target = np.asarray(object_position, dtype=float)
        shoulder = self.shoulder_position(base_pose, torso_height, arm)
        distance = float(np.linalg.norm(target - shoulder))
        if distance > self.settings.reach:
            return GraspPlanResult(None, FailureReason.UNREACHABLE,
                                   f"object {distance:.2f} m from the {arm} shoulder (reach {self.settings.reach:.2f} m)")
        approach = target[:2] - shoulder[:2]
        if np.linalg.norm(approach) < 0.05:
            return GraspPlanResult(None, FailureReason.UNREACHABLE, "object directly above or below the shoulder")
        approach = np.append(approach / np.linalg.norm(approach), 0.0)
        q_fixed = self.plant.GetPositions(self._plant_context).copy()
        obstacle_ids = self._add_obstacles(obstacles, arm)
        try:
            path, failure = self._grasp_path(q_fixed, arm, target, approach)
        finally:
            self._remove_obstacles(obstacle_ids)
        elapsed = time.perf_counter() - start
        if path is None:
            return GraspPlanResult(None, FailureReason.UNREACHABLE, failure)
        idx = self._arm_indices(arm)
        trajectory = tuple(tuple(float(v) for v in q[idx]) for q in path)
        LOG.debug("grasp planned for %s in %.1f ms", target, elapsed * 1e3)
        return GraspPlanResult(GraspPlan(arm, tuple(float(v) for v in target), trajectory, elapsed), None,
                               f"grasp planned in {elapsed * 1e3:.0f} ms")

    def _grasp_path(self, q_fixed: np.ndarray, arm: str, target: np.ndarray,
                    approach: np.ndarray) -> tuple[list[np.ndarray] | None, str]:
        """Full configurations pre-grasp ... grasp, or None and why not."""
        where = f"({target[0]:.2f}, {target[1]:.2f}, {target[2]:.2f})"
        q_grasp, attempts = self._solve(q_fixed, arm, target, approach, seed_q=None)
        if q_grasp is None:
            return None, f"no collision-free grasp pose of the {arm} arm for an object at {where} ({attempts} IK attempts)"
        # Pre-grasp, then points along the straight approach, each seeded by its neighbour.
        steps = self.settings.approach_steps + 1
        path = [q_grasp]
        for k in range(1, steps + 1):
            point = target - self.settings.pregrasp_offset * k / steps * approach
            q, _ = self._solve(q_fixed, arm, point, approach, seed_q=path[0])
            if q is None:
                stage = "pre-grasp pose" if k == steps else "straight approach"
                return None, f"no collision-free {stage} of the {arm} arm for an object at {where}"
            path.insert(0, q)
        return path, ""

    def tool_position(self, base_pose: tuple[float, float, float, float], torso_height: float,
                      arm_configuration: Sequence[float], arm: str = "r") -> np.ndarray:
        """Forward kinematics: where the tool frame is for an arm configuration (for checks)."""
        q = self._set_fixed_joints(base_pose, torso_height)
        q[self._arm_indices(arm)] = arm_configuration
        self.plant.SetPositions(self._plant_context, q)
        return self.plant.GetFrameByName(f"{arm}_gripper_tool_frame", self._robot).CalcPoseInWorld(
            self._plant_context).translation()

    # -- IK ---------------------------------------------------------------------------------------

    def _ik(self, q_fixed: np.ndarray, arm: str, target: np.ndarray, approach: np.ndarray,
            nominal: np.ndarray, weight: float, with_clearance: bool, level_forearm: bool):
        """The IK program: fixed base, torso, head and other arm; tool pose constraints; posture cost."""
        s = self.settings
        ik = InverseKinematics(self.plant, self._plant_context, with_joint_limits=True)
        q = ik.q()
        prog = ik.get_mutable_prog()
        arm_idx = self._arm_indices(arm)
        fixed = np.ones(len(q_fixed), dtype=bool)
        fixed[arm_idx] = False
        prog.AddBoundingBoxConstraint(q_fixed[fixed], q_fixed[fixed], q[fixed])
        lower, upper = self.arm_limits(arm)
        prog.AddBoundingBoxConstraint(lower, upper, q[arm_idx])  # continuous rolls: one turn is enough
        tool = self.plant.GetFrameByName(f"{arm}_gripper_tool_frame", self._robot)
        world = self.plant.world_frame()
        tol = np.full(3, s.position_tolerance)
        ik.AddPositionConstraint(tool, np.zeros(3), world, target - tol, target + tol)
        ik.AddAngleBetweenVectorsConstraint(tool, [1.0, 0.0, 0.0], world, approach, 0.0, s.approach_cone)
        ik.AddAngleBetweenVectorsConstraint(tool, [0.0, 0.0, 1.0], world, [0.0, 0.0, 1.0], 0.0, s.vertical_tolerance)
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

    def _solve(self, q_fixed: np.ndarray, arm: str, target: np.ndarray, approach: np.ndarray,
               seed_q: np.ndarray | None) -> tuple[np.ndarray | None, int]:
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
            prog, q = self._ik(q_fixed, arm, target, approach, nominal, weight, False, level_forearm)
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
                        guarded = self._ik(q_fixed, arm, target, approach, nominal, weight, True, level_forearm)
                    result = Solve(guarded[0], solution, self._options)
                    LOG.debug("IK attempt %d with clearance: %s", attempt, result.get_solution_result())
                    if result.is_success():
                        return result.GetSolution(guarded[1]), attempt
                guess = q_fixed.copy()
                guess[arm_idx] = self._rng.uniform(lower, upper)
        return None, attempt
