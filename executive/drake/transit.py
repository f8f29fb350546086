"""Kinematic transit (SimulatorSettings.transit = "kinematic"): the base's drives and the elevator cars' trips set
along their references instead of stepped through the contact solver, wherever nothing is within reach.

A drive's reference (navigation.schedule_base) and a car's (ElevatorRider.move_car) say where the moving joints
should be at each instant; the plant's PD actuators track them closely, so that away from everything the faithful
step spends its work on a motion the reference already gives. Here the moving joints are set from the reference
(positions and the reference's velocities), whatever the grippers hold is carried rigidly with the base, the
robot's other joints are held where they stand at rest, and the context's time is advanced by the same duration.

Contact stays where it can happen: before a stretch is taken, the robot's collision geometry and what it holds are
checked against everything else with the scene graph's signed distances, at samples spaced so that no point of the
moving bodies travels more than `PR2.footprint.margin` between two of them (the fastest point: the translation's
speed, or the turn's rate times the outline's radius), and a sample counts as clear only if nothing is nearer than
half that spacing: between two clear samples nothing can then be touched. The check asks only for the distances
between the moving geometry and the rest (`Clearance`: what rests on furniture, or a door in its frame, costs it
nothing), and out to the whole stretch's travel: no point moves faster than the fastest, so a sample at a travel
from a checked one below its nearest distance less the clearance is clear as well, and is taken without a check
(in open space one check per slice; the samples, and where a stretch stops, are those of checking every sample).
At the first sample that is not clear the stretch stops at the last clear one, the state there is handed to the
solver (its velocities are the reference's, so the PD actuators carry on from a state on their trajectory) and the
phase goes on faithfully.
A stretch is only taken while the rest of the world is at rest (every velocity but the motion's below rest_speed):
what the glide leaves still would have kept still. A slice that is not taken is stepped and the next one tried
again, so that a drive through a doorway is stepped at the doorway only; gliding on from a stepped state puts the
base back on its reference (its tracking error, millimetres with the reference's velocity fed forward).
During a drive at constant height the floor slabs are left out of the check (the base rides on PD-held joints,
never on the floor); a ride checks them too. A drive while a gripper holds a door's handle is always stepped.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometryId, GeometrySet, Role, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.tree import BodyIndex, Joint, RigidBody
from pydrake.systems.framework import Context

from executive.contract.profile import TRANSIT
from executive.drake.settings import KINEMATIC
from executive.drake.simulation import SCENE_GRAPH, JointReference, Simulation
from executive.drake.world import ElevatorCar
from knowledge.robot_profile import PR2

LOG = logging.getLogger(__name__)

REVOLUTE, PRISMATIC = "revolute", "prismatic"  # the joint types a joint motion moves along (Joint.type_name)
SAMPLE_SPACING = PR2.footprint.margin  # m the fastest point of the moving bodies travels between two checks
CLEARANCE = SAMPLE_SPACING / 2  # m a check asks of everything: between two clear samples nothing is touched


def rest_speed(slice_: float) -> float:
    """The speed (m/s, or rad/s: a point 1 m out, beyond the PR2's links' reach from their joints) below which a body
    or joint outside the motion counts as at rest: over a slice it moves less than CLEARANCE."""
    return CLEARANCE / slice_


@dataclass(frozen=True)
class Motion:
    """What one kinematic phase moves, fixed when it starts (a drive or a trip grasps and releases nothing): robot
    joints and cars, each along its JointReference, and what the grippers hold, rigidly with the base."""

    joints: tuple[tuple[int, int, JointReference, int], ...]  # position index, velocity index, reference, its index
    at_rest: np.ndarray  # velocity indices of the robot's joints (zero but for the moving ones)
    base: RigidBody  # the base_link
    held: tuple[RigidBody, ...]  # carried with the base
    moving: frozenset[BodyIndex]  # what moves: nearness among these does not count
    moved_velocities: np.ndarray  # the plant's velocity indices that move with the motion (its joints, held bodies)
    speed: float  # m/s: the fastest any point of the moving bodies travels (the sample spacing's time)
    clearance: "Clearance"  # the check of what is near the moving geometry (the floor slabs ignored during a drive)
    stepped_from: float  # s: the time from which the phase is stepped (its references' end less the settling time)

    @classmethod
    def of(cls, sim: Simulation, robot_joints: tuple[str, ...], cars: tuple[ElevatorCar, ...], speed: float,
           ignored: frozenset[GeometryId], stepped_from: float) -> "Motion":
        """The motion of the robot's `robot_joints` ("x", "y", "theta" on a drive, "z" on a ride; none: a car's trip
        without the robot, which stays where it stands) and of `cars`."""
        plant, robot = sim.plant, sim.world.robot
        joints = [(plant.GetJointByName(name, robot), sim.robot_reference, name) for name in robot_joints]
        joints += [(car.joint, sim.car_references[car.shaft], car.joint.name()) for car in cars]
        carries = bool(robot_joints)
        held = tuple(plant.get_body(index) for index in sim.held_bodies()) if carries else ()
        at_rest = np.array([plant.get_joint(j).velocity_start() for j in plant.GetJointIndices(robot)
                            if carries and plant.get_joint(j).num_velocities() == 1], dtype=int)
        moving = frozenset([*(plant.GetBodyIndices(robot) if carries else []), *(body.index() for body in held),
                            *(index for car in cars for index in plant.GetBodyIndices(car.instance))])
        moved = [*(j.velocity_start() for j, _, _ in joints),
                 *(body.floating_velocities_start_in_v() + k for body in held for k in range(6))]
        return cls(tuple((j.position_start(), j.velocity_start(), reference, reference.index[name])
                         for j, reference, name in joints), at_rest, plant.GetBodyByName("base_link", robot), held,
                   moving, np.array(moved, dtype=int), speed, Clearance.of(sim, moving, ignored), stepped_from)


def settling_time(inertia: float, gains: tuple[float, float]) -> float:
    """How long a PD axis of `inertia` (kg or kg m^2) and gains (kp, kd) takes to bring its error to 2 %: four time
    constants of its slower pole (inertia s^2 + kd s + kp = 0; the base's and the cars' gains damp it critically or
    more, and an overdamped axis settles at the slower of its two real poles)."""
    kp, kd = gains
    discriminant = kd * kd - 4.0 * inertia * kp
    rate = (kd - math.sqrt(max(discriminant, 0.0))) / (2.0 * inertia)
    return 4.0 / rate


def drive_motion(sim: Simulation, end: float, linear_speed: float, angular_speed: float) -> Motion | None:
    """The kinematic motion of a drive of the base whose reference ends at `end`, or None where the drive must be
    stepped (faithful transit, or a gripper holding a handle, whose door the base would drag). The base's
    arrival (the reference's end less the slower axis's settling time) is stepped: the controller's own."""
    if not _kinematic(sim):
        return None
    plant, context, robot = sim.plant, sim.plant_context, sim.world.robot
    bodies = [*plant.GetBodyIndices(robot), *sim.held_bodies()]
    about_base = plant.CalcSpatialInertia(context, plant.GetFrameByName("base_link", robot), bodies)
    gains = sim.settings.plant.gains_of
    settle = max(settling_time(about_base.get_mass(), gains("x")),
                 settling_time(about_base.CalcRotationalInertia().get_moments()[2], gains("theta")))
    radius = max((math.hypot(x, y) for x, y in sim.outline_points()), default=PR2.footprint.circumscribed_radius)
    return Motion.of(sim, ("x", "y", "theta"), (), max(linear_speed, angular_speed * radius), sim.world.slabs,
                     end - settle)


def ride_motion(sim: Simulation, car: ElevatorCar, carry_robot: bool, end: float, car_speed: float) -> Motion | None:
    """The kinematic motion of a car's trip whose reference ends at `end`, with the robot's z on it when it carries
    the robot; None when stepped. The car's arrival is stepped, as a drive's."""
    if not _kinematic(sim):
        return None
    plant, context = sim.plant, sim.plant_context
    carried = [*plant.GetBodyIndices(sim.world.robot), *sim.held_bodies()] if carry_robot else []
    mass = plant.CalcTotalMass(context, [car.instance]) + sum(plant.get_body(b).get_mass(context) for b in carried)
    settle = settling_time(mass, sim.settings.plant.car_gains)
    return Motion.of(sim, ("z",) if carry_robot else (), (car,), car_speed, frozenset(), end - settle)


def joint_motion(sim: Simulation, names: Sequence[str], end: float, glide_arrival: bool = False) -> Motion | None:
    """The kinematic motion of the robot's joints `names` (an arm's, the head's; not the base's) along their reference,
    which moves them linearly until `end`; None where it is stepped (faithful transit, a handle held, something held
    by a gripper they move, a joint neither revolute nor prismatic). Its arrival, the slowest joint's settling time
    (its inertia the mass matrix's diagonal, the robot's other joints held by their stiffer PDs), is stepped; with
    `glide_arrival` it is glided too, the joints set at rest on their targets at its end: the state their PDs come to
    rest in, but for the sag gravity's load on them leaves, which the caller bounds by waiting for the joints to be
    within its tolerance (the head's: a pixel), stepping if they are not."""
    if not _kinematic(sim):
        return None
    plant, context, robot = sim.plant, sim.plant_context, sim.world.robot
    joints = [plant.GetJointByName(name, robot) for name in names]
    if any(joint.type_name() not in (REVOLUTE, PRISMATIC) for joint in joints):
        return None
    outboard = set(plant.GetBodiesKinematicallyAffectedBy([joint.index() for joint in joints]))
    holding = {arm for (_, arm), weld in sim.world.welds.items() if plant.GetConstraintActiveStatus(context, weld)}
    if any(plant.GetFrameByName(f"{arm}_gripper_tool_frame", robot).body().index() in outboard for arm in holding):
        return None
    rates = sim.robot_reference.rate(sim.time)
    speed = sum(abs(rates[sim.robot_reference.index[joint.name()]])
                * (reach(sim, joint) if joint.type_name() == REVOLUTE else 1.0) for joint in joints)
    mass = plant.CalcMassMatrix(context)
    gains = sim.settings.plant.gains_of
    settle = max(settling_time(mass[j.velocity_start(), j.velocity_start()], gains(j.name())) for j in joints)
    return Motion.of(sim, tuple(names), (), speed, sim.world.slabs, end + settle if glide_arrival else end - settle)


def reach(sim: Simulation, joint: Joint) -> float:
    """How far any point of the geometry the revolute `joint` moves can be from its axis, in any configuration: along
    the tree from the joint's origin (on its axis), the distances from each joint's origin to the next one's, both
    fixed in the body between them, and from the last to the farthest corner of its body's geometry's boxes."""
    plant, context = sim.plant, sim.plant_context
    query = plant.get_geometry_query_input_port().Eval(context)
    inboard = {j.child_body().index(): j for j in (plant.get_joint(k) for k in plant.GetJointIndices())}

    def origin(j: Joint) -> np.ndarray:
        return j.frame_on_child().CalcPoseInWorld(context).translation()

    farthest = 0.0
    for index in plant.GetBodiesKinematicallyAffectedBy([joint.index()]):
        body = plant.get_body(index)
        corners = [box.pose().multiply(box.half_width() * np.array([sx, sy, sz]))
                   for box in (query.ComputeObbInWorld(g) for g in plant.GetCollisionGeometriesForBody(body))
                   if box is not None for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
        if not corners:
            continue
        last = inboard[index]
        path, j = 0.0, last
        while j.index() != joint.index():
            parent = inboard[j.parent_body().index()]
            path += float(np.linalg.norm(j.frame_on_parent().CalcPoseInWorld(context).translation() - origin(parent)))
            j = parent
        farthest = max(farthest, path + max(float(np.linalg.norm(c - origin(last))) for c in corners))
    return farthest


def advance(sim: Simulation, motion: Motion | None, duration: float) -> Motion | None:
    """Advance the simulation by `duration`: along `motion` while it is clear and before its arrival, stepped from
    where it is not (all of it, as Simulation.advance, without a motion); returns the motion to try again with at the
    next slice (None once its arrival is stepped)."""
    if motion is None:
        sim.advance(duration)
        return None
    until = sim.time + duration
    if sim.time < motion.stepped_from:
        glide(sim, motion, min(until, motion.stepped_from))
    if sim.time < until:
        sim.advance(until - sim.time)
    return motion if sim.time < motion.stepped_from else None


def _kinematic(sim: Simulation) -> bool:
    plant, context = sim.plant, sim.plant_context
    return sim.settings.simulator.transit == KINEMATIC and not any(
        plant.GetConstraintActiveStatus(context, weld) for weld in sim.world.handle_welds.values())


def glide(sim: Simulation, motion: Motion, until: float) -> None:
    """Set `motion`'s joints along their references up to time `until`, or as far as it is clear: the state and time
    are left at the last clear sample, from which the caller steps (where the rest of the world moves, at once)."""
    with sim.profile.timing(TRANSIT):
        _glide(sim, motion, until)


def sample_times(start: float, until: float, speed: float, step: float) -> list[float]:
    """The samples of a stretch from `start` to `until` whose fastest point moves at `speed`: whole time steps apart
    and at most SAMPLE_SPACING of travel, the last at `until`."""
    spacing = max(step, step * math.floor(SAMPLE_SPACING / speed / step)) if speed > 0 else until - start
    return [start + k * spacing for k in range(1, math.ceil((until - start) / spacing - 1e-9))] + [until]


def _glide(sim: Simulation, motion: Motion, until: float) -> None:
    t0 = sim.time
    samples = sample_times(t0, until, motion.speed, sim.settings.plant.time_step)
    setter = _Setter.of(sim, motion)
    plant, context = sim.plant, sim.plant_context
    q0, v0 = plant.GetPositions(context), plant.GetVelocities(context)
    still = np.delete(np.abs(v0), motion.moved_velocities)
    if still.size and still.max() > rest_speed(sim.settings.simulator.slice):
        LOG.debug("kinematic transit waits at t=%.2f s: something else moves at %.3f", t0, still.max())
        return
    horizon = CLEARANCE + motion.speed * (until - t0)  # one check that finds nothing within it clears the stretch
    last, checked, clear_before = t0, t0, -math.inf  # a sample before `clear_before` is clear without a check
    for t in samples:
        if t < clear_before:
            last = t
            continue
        setter.set_at(sim, t)
        checked = t
        near, nearest = motion.clearance.check(sim, horizon)
        if near:
            LOG.debug("kinematic transit stops at t=%.2f s: %s within %.3f m", last, near, CLEARANCE)
            if last > t0:
                setter.set_at(sim, last)
                sim.jump_to(last)
            else:  # not a sample taken: the state stays as it was (a stepped one is not put back on the reference)
                plant.SetPositions(context, q0)
                plant.SetVelocities(context, v0)
            return
        if motion.speed > 0:  # no point moves faster than motion.speed: the distance shrinks no faster either
            clear_before = t + (nearest - CLEARANCE) / motion.speed
        last = t
    if checked < until:
        setter.set_at(sim, until)
    sim.jump_to(until)


@dataclass(frozen=True)
class _Setter:
    """Sets one glide's state: the motion's joints, the robot's other joints at rest, and the held bodies rigidly
    with the base (by their pose in its frame as the glide starts)."""

    motion: Motion
    held: tuple[tuple[RigidBody, RigidTransform], ...]  # body, X_BO

    @classmethod
    def of(cls, sim: Simulation, motion: Motion) -> "_Setter":
        context = sim.plant_context
        X_WB = motion.base.EvalPoseInWorld(context)
        return cls(motion, tuple((body, X_WB.InvertAndCompose(body.EvalPoseInWorld(context))) for body in motion.held))

    def set_at(self, sim: Simulation, t: float) -> None:
        """The state at `t`: the joints at their references' values and velocities, the held bodies with the base."""
        plant, context = sim.plant, sim.plant_context
        q, v = plant.GetPositions(context), plant.GetVelocities(context)
        v[self.motion.at_rest] = 0.0
        for position, velocity, reference, k in self.motion.joints:
            q[position] = reference.value(t)[k]
            v[velocity] = reference.rate(t)[k]
        plant.SetPositions(context, q)
        plant.SetVelocities(context, v)
        if self.held:
            X_WB = self.motion.base.EvalPoseInWorld(context)
            V_WB = self.motion.base.EvalSpatialVelocityInWorld(context)
            for body, X_BO in self.held:
                X_WO = X_WB @ X_BO
                plant.SetFreeBodyPose(context, body, X_WO)
                plant.SetFreeBodySpatialVelocity(context, body, V_WB.Shift(X_WO.translation() - X_WB.translation()))


@dataclass(frozen=True)
class Clearance:
    """Signed distances from the moving geometry to the rest, from a scene-graph context of its own whose collision
    filter is the simulation's plus every pair that does not count (both moving, both not, or the rest's `ignored`):
    the query computes no distance between resting things (an object on its table, a door in its frame) at all. The
    contexts are kept per moving and ignored set in `Simulation.transit_contexts` (a mission has a few: the base
    alone, holding an object, on a car); the plant's poses are handed to one before each check."""

    scene_graph: SceneGraph
    context: Context

    @classmethod
    def of(cls, sim: Simulation, moving: frozenset[BodyIndex], ignored: frozenset[GeometryId]) -> "Clearance":
        plant = sim.plant
        moving_geometry = frozenset(g for index in moving for g in plant.GetCollisionGeometriesForBody(
            plant.get_body(index)))
        scene_graph = sim.diagram.GetSubsystemByName(SCENE_GRAPH)
        key = (moving_geometry, ignored)
        context = sim.transit_contexts.get(key)
        if context is None:
            context = scene_graph.CreateDefaultContext()  # the model's filter: the simulation's own
            inspector = scene_graph.model_inspector()
            rest = [g for g in inspector.GetAllGeometryIds(Role.kProximity) if g not in moving_geometry]
            manager = scene_graph.collision_filter_manager(context)
            manager.Apply(CollisionFilterDeclaration().ExcludeWithin(GeometrySet(list(moving_geometry)))
                          .ExcludeWithin(GeometrySet(rest))
                          .ExcludeBetween(GeometrySet(list(moving_geometry)), GeometrySet(list(ignored))))
            sim.transit_contexts[key] = context
        return cls(scene_graph, context)

    def check(self, sim: Simulation, within: float) -> tuple[list[str], float]:
        """What lies within CLEARANCE of the moving geometry now, and the nearest distance (`within` where nothing
        is within that)."""
        plant = sim.plant
        self.scene_graph.get_source_pose_port(plant.get_source_id()).FixValue(
            self.context, plant.get_geometry_pose_output_port().Eval(sim.plant_context))
        query = self.scene_graph.get_query_output_port().Eval(self.context)
        pairs = query.ComputeSignedDistancePairwiseClosestPoints(within)
        inspector = query.inspector()
        near = [f"{inspector.GetName(p.id_A)} - {inspector.GetName(p.id_B)} {p.distance:.3f} m"
                for p in pairs if p.distance <= CLEARANCE]
        return near, min((p.distance for p in pairs), default=within)
