"""The Drake world generated from a semantic map: building, elevator cars, robot and free objects.

What contact needs carries proximity geometry: floor slabs and furniture (objects rest on them),
walls (the robot, its arms and what it carries cannot pass them), the objects themselves, the
robot's base and, given the scene graph, its arms (the project's PR2 has collision geometry on the
base only, so the arms get copies of their visuals). Which pairs may touch is the simulation's
collision filter (executive.drake.simulation).

Constraints are declared here because a plant cannot grow after Finalize():
- a weld from each gripper to each free object, switched on at grasp time;
- a coupler from the robot's vertical joint `z` to each elevator car's joint, switched on while
  the robot rides that car, so the car carries the robot between floors.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np
from pydrake.geometry import AddContactMaterial, Box, GeometryId, ProximityProperties, Rgba, SceneGraphInspector
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import (
    ModelInstanceIndex,
    FixedOffsetFrame,
    JointActuatorIndex,
    PdControllerGains,
    PrismaticJoint,
    RigidBody,
    SpatialInertia,
    UnitInertia,
)

from executive.drake.models import add_arm_collision, add_pr2, make_parser
from executive.drake.object_classes import object_class, object_model_sdf
from executive.contract.world_spec import WorldObject
from knowledge.building_geometry import SLAB_THICKNESS, LevelGeometry, Rect, elevator_rect, level_geometry
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

CAR_FLOOR_THICKNESS = 0.05
ARMS = ("r", "l")
_WALL_RGBA = Rgba(0.85, 0.84, 0.80, 1.0)
_SLAB_RGBA = Rgba(0.55, 0.56, 0.58, 1.0)
_FURNITURE_RGBA = Rgba(0.55, 0.40, 0.25, 1.0)
_CAR_RGBA = Rgba(0.70, 0.72, 0.78, 1.0)
_FRICTION = CoulombFriction(0.9, 0.7)
# Point-contact stiffness of the building's surfaces. Left to Drake, it is estimated from the
# heaviest body (the PR2's 116 kg base), which is so stiff for a 0.25 kg cup that a cup falling on
# the floor gains energy and flies off; 1e5 N/m (a cup sinks 0.03 mm) keeps drops sane at 10 ms.
POINT_STIFFNESS = 1.0e5
# Walls must stop a base whose PD actuators pull it on (kp 4e4 N/m, below) for the slice of driving
# (0.4 m) before navigation sees the contact: 16 kN, which 1e7 N/m (in series with the base's own)
# resists within a few millimetres of the 0.1 m wall; a softer wall lets the base through.
WALL_STIFFNESS = 1.0e7

# PD gains (kp, kd) per joint name pattern; the robot's gravity is off, so these only track.
_GAINS = (
    (("x", "y"), (4.0e4, 6.0e3)),
    (("theta",), (8.0e3, 1.2e3)),
    (("z",), (2.0e5, 2.0e4)),
    (("torso_lift_joint",), (2.0e4, 3.0e3)),
    (("head_pan_joint", "head_tilt_joint"), (60.0, 4.0)),
    (("_finger",), (400.0, 15.0)),
    (("_wrist_", "_forearm_roll"), (150.0, 10.0)),
    (("_shoulder_", "_upper_arm_roll", "_elbow_"), (1500.0, 120.0)),
)
CAR_GAINS = (2.0e5, 4.0e4)


def joint_gains(name: str) -> tuple[float, float]:
    for patterns, gains in _GAINS:
        if name in patterns or any(p.startswith("_") and p in name for p in patterns):
            return gains
    raise KeyError(f"no PD gains for joint {name!r}")


@dataclass
class ElevatorCar:
    shaft: str
    joint: PrismaticJoint
    instance: ModelInstanceIndex
    floor_z: dict[int, float]  # floor number -> elevation where the car serves it
    coupler: object  # MultibodyConstraintId coupling the robot's z to this car


@dataclass
class World:
    """Handles into a finalized plant built from a semantic map."""

    plant: MultibodyPlant
    robot: ModelInstanceIndex
    levels: dict[str, LevelGeometry]
    cars: dict[str, ElevatorCar]
    objects: dict[str, RigidBody]
    object_specs: dict[str, WorldObject]
    welds: dict[tuple[str, str], object] = field(default_factory=dict)  # (object, arm) -> constraint id
    walls: frozenset[GeometryId] = frozenset()  # the walls' proximity geometry


def _proximity(stiffness: float = POINT_STIFFNESS) -> ProximityProperties:
    props = ProximityProperties()
    AddContactMaterial(friction=_FRICTION, point_stiffness=stiffness, properties=props)
    return props


def _add_box(plant: MultibodyPlant, body: RigidBody, name: str, size: Sequence[float], X: RigidTransform,
             rgba: Rgba, collide: bool, stiffness: float = POINT_STIFFNESS) -> GeometryId | None:
    shape = Box(*size)
    plant.RegisterVisualGeometry(body, X, shape, name, rgba.rgba)
    if collide:
        return plant.RegisterCollisionGeometry(body, X, shape, name, _proximity(stiffness))
    return None


def _add_level(plant: MultibodyPlant, geometry: LevelGeometry, semantic_map: SemanticMap) -> list[GeometryId]:
    """The level's slabs, walls and furniture; returns the walls' geometry."""
    world = plant.world_body()
    walls = []
    z = geometry.floor_z
    for k, slab in enumerate(geometry.slabs):
        (cx, cy), (sx, sy) = slab.centre, slab.size
        _add_box(plant, world, f"{geometry.level}/slab{k}", (sx, sy, SLAB_THICKNESS),
                 RigidTransform([cx, cy, z - SLAB_THICKNESS / 2]), _SLAB_RGBA, collide=True)
    for k, wall in enumerate(geometry.walls):
        fp = wall.footprint()
        (cx, cy), (sx, sy) = fp.centre, fp.size
        walls.append(_add_box(plant, world, f"{geometry.level}/wall{k}", (sx, sy, wall.height),
                              RigidTransform([cx, cy, wall.base_z + wall.height / 2]), _WALL_RGBA, collide=True,
                              stiffness=WALL_STIFFNESS))
    for item in semantic_map.furniture:
        if item.level != geometry.level:
            continue
        X = RigidTransform(RollPitchYaw(0, 0, item.pose.yaw), [item.pose.x, item.pose.y, item.pose.z])
        _add_box(plant, world, f"{geometry.level}/{item.name}", (item.size.depth, item.size.width, item.size.height),
                 X, _FURNITURE_RGBA, collide=True)
    return walls


def _add_car(plant: MultibodyPlant, shaft: str, rect: Rect, floor_z: dict[int, float]) -> tuple[PrismaticJoint, ModelInstanceIndex]:
    """A car on a vertical prismatic joint at the shaft's x, y; joint position = its floor's elevation."""
    instance = plant.AddModelInstance(f"elevator_{shaft}")
    (cx, cy), (sx, sy) = rect.centre, rect.size
    body = plant.AddRigidBody(f"car_{shaft}", instance,
                              SpatialInertia(400.0, np.zeros(3), UnitInertia.SolidBox(sx, sy, 0.3)))
    inner = (sx - 0.12, sy - 0.12)
    _add_box(plant, body, f"car_{shaft}/floor", (*inner, CAR_FLOOR_THICKNESS),
             RigidTransform([0, 0, -CAR_FLOOR_THICKNESS / 2]), _CAR_RGBA, collide=False)
    _add_box(plant, body, f"car_{shaft}/ceiling", (*inner, CAR_FLOOR_THICKNESS),
             RigidTransform([0, 0, 2.6]), _CAR_RGBA, collide=False)
    rail = plant.AddFrame(FixedOffsetFrame(f"shaft_{shaft}", plant.world_frame(), RigidTransform([cx, cy, 0.0])))
    lo, hi = min(floor_z.values()), max(floor_z.values())
    joint = plant.AddJoint(PrismaticJoint(f"car_{shaft}_joint", rail, body.body_frame(), [0, 0, 1],
                                          pos_lower_limit=lo - 0.05, pos_upper_limit=hi + 0.05))
    joint.set_default_translation(lo)
    actuator = plant.AddJointActuator(f"car_{shaft}_motor", joint)
    actuator.set_controller_gains(PdControllerGains(p=CAR_GAINS[0], d=CAR_GAINS[1]))
    plant.set_gravity_enabled(instance, False)
    return joint, instance


def _set_robot_gains(plant: MultibodyPlant, robot: ModelInstanceIndex) -> None:
    for k in range(plant.num_actuators()):  # GetJointActuatorIndices() is empty before Finalize()
        actuator = plant.get_mutable_joint_actuator(JointActuatorIndex(k))
        if actuator.model_instance() != robot:
            continue
        kp, kd = joint_gains(actuator.joint().name())
        actuator.set_controller_gains(PdControllerGains(p=kp, d=kd))


def build_world(plant: MultibodyPlant, semantic_map: SemanticMap, world_objects: Sequence[WorldObject],
                drake_models: Path | None = None, inspector: SceneGraphInspector | None = None) -> World:
    """Add building, cars, robot and objects to `plant` (discrete, SAP) and finalize it.

    `inspector`: the plant's scene graph's, to give the arms collision geometry (the simulated world
    needs it; the camera's render copy does not).
    """
    levels = {level.name: level_geometry(semantic_map, level.name) for level in semantic_map.levels}
    walls = [wall for geometry in levels.values() for wall in _add_level(plant, geometry, semantic_map)]

    robot = add_pr2(plant, drake_models)
    if inspector is not None:
        for arm in ARMS:
            add_arm_collision(plant, inspector, robot, arm, _proximity())
    _set_robot_gains(plant, robot)
    plant.set_gravity_enabled(robot, False)  # the base rides on PD-held joints, not on wheels

    floor_of = {level.name: level.floor_number for level in semantic_map.levels}
    shafts: dict[str, list] = {}
    for elevator in semantic_map.elevators:
        shafts.setdefault(elevator.shaft, []).append(elevator)
    cars: dict[str, ElevatorCar] = {}
    z_joint = plant.GetJointByName("z", robot)
    for shaft, doors in shafts.items():
        floor_z = {floor_of[e.level]: semantic_map.level(e.level).pose.z for e in doors}
        joint, instance = _add_car(plant, shaft, elevator_rect(doors[0]), floor_z)
        coupler = plant.AddCouplerConstraint(z_joint, joint, gear_ratio=1.0, offset=0.0)
        cars[shaft] = ElevatorCar(shaft, joint, instance, floor_z, coupler)

    parser = make_parser(plant, drake_models)
    objects: dict[str, RigidBody] = {}
    for obj in world_objects:
        (instance,) = parser.AddModelsFromString(object_model_sdf(obj), "sdf")
        objects[obj.name] = plant.GetBodyByName("body", instance)

    welds = {}
    for obj in world_objects:
        for arm in ARMS:
            tool = plant.GetFrameByName(f"{arm}_gripper_tool_frame", robot)
            # held where its class's grasp holds it, upright
            rpy, offset = object_class(obj.object_class).grasp.object_in_tool()
            X_AB = tool.GetFixedPoseInBodyFrame() @ RigidTransform(RollPitchYaw(*rpy), list(offset))
            constraint = plant.AddWeldConstraint(tool.body(), X_AB, objects[obj.name], RigidTransform())
            welds[(obj.name, arm)] = constraint
    plant.Finalize()
    world = World(plant, robot, levels, cars, objects, {o.name: o for o in world_objects}, welds, frozenset(walls))
    LOG.info("world: %d levels, %d cars, %d objects, %d positions", len(levels), len(cars), len(objects),
             plant.num_positions())
    return world


def initial_constraint_status(world: World, plant_context) -> None:
    """Grippers hold nothing and no robot rides a car: every weld and coupler starts off."""
    for constraint in [*world.welds.values(), *(car.coupler for car in world.cars.values())]:
        world.plant.SetConstraintActiveStatus(plant_context, constraint, False)


def set_initial_state(world: World, plant_context, floor_z: float, x: float, y: float, yaw: float) -> None:
    """Robot at (x, y, yaw) on the floor at `floor_z`, arms tucked; objects where the scenario puts them."""
    plant = world.plant
    q = plant.GetPositions(plant_context)
    values = {"z": floor_z, "x": x, "y": y, "theta": yaw, "torso_lift_joint": 0.1, **TUCK}
    for name, value in values.items():
        if plant.HasJointNamed(name, world.robot):
            q[plant.GetJointByName(name, world.robot).position_start()] = value
    plant.SetPositions(plant_context, q)
    for name, body in world.objects.items():
        spec = world.object_specs[name]
        plant.SetFreeBodyPose(plant_context, body, RigidTransform(RollPitchYaw(0, 0, spec.yaw), list(spec.position)))


# The PR2's classic tucked-arms posture (pr2_tuck_arms), both arms folded in front of the torso.
TUCK = {
    "r_shoulder_pan_joint": -0.023593, "r_shoulder_lift_joint": 1.10728, "r_upper_arm_roll_joint": -1.5566882,
    "r_elbow_flex_joint": -2.124408, "r_forearm_roll_joint": -1.4175, "r_wrist_flex_joint": -1.8417,
    "r_wrist_roll_joint": 0.21436,
    "l_shoulder_pan_joint": 0.06024, "l_shoulder_lift_joint": 1.248526, "l_upper_arm_roll_joint": 1.78907,
    "l_elbow_flex_joint": -1.683386, "l_forearm_roll_joint": -1.7343417, "l_wrist_flex_joint": -0.0962141,
    "l_wrist_roll_joint": -0.0864407,
}
