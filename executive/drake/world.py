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

from executive.contract.world_spec import WorldObject
from executive.drake.models import add_arm_collision, add_pr2, make_parser
from executive.drake.object_classes import object_class, object_model_sdf
from executive.drake.settings import DEFAULT_SETTINGS, PlantSettings
from knowledge.building_geometry import SLAB_THICKNESS, LevelGeometry, Rect, elevator_rect, level_geometry
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

CAR_FLOOR_THICKNESS = 0.05
ARMS = ("r", "l")
_WALL_RGBA = Rgba(0.85, 0.84, 0.80, 1.0)
_SLAB_RGBA = Rgba(0.55, 0.56, 0.58, 1.0)
_FURNITURE_RGBA = Rgba(0.55, 0.40, 0.25, 1.0)
_CAR_RGBA = Rgba(0.70, 0.72, 0.78, 1.0)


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


def _proximity(settings: PlantSettings, stiffness: float | None = None) -> ProximityProperties:
    """The contact material of the building's surfaces (point stiffness `stiffness`, else the settings')."""
    props = ProximityProperties()
    AddContactMaterial(friction=CoulombFriction(*settings.friction),
                       point_stiffness=settings.point_stiffness if stiffness is None else stiffness, properties=props)
    return props


def _add_box(plant: MultibodyPlant, body: RigidBody, name: str, size: Sequence[float], X: RigidTransform,
             rgba: Rgba, contact: ProximityProperties | None) -> GeometryId | None:
    """A box that is seen, and that collides where it has `contact`."""
    shape = Box(*size)
    plant.RegisterVisualGeometry(body, X, shape, name, rgba.rgba)
    if contact is not None:
        return plant.RegisterCollisionGeometry(body, X, shape, name, contact)
    return None


def _add_level(plant: MultibodyPlant, geometry: LevelGeometry, semantic_map: SemanticMap,
               settings: PlantSettings) -> list[GeometryId]:
    """The level's slabs, walls and furniture; returns the walls' geometry."""
    world = plant.world_body()
    walls = []
    z = geometry.floor_z
    for k, slab in enumerate(geometry.slabs):
        (cx, cy), (sx, sy) = slab.centre, slab.size
        _add_box(plant, world, f"{geometry.level}/slab{k}", (sx, sy, SLAB_THICKNESS),
                 RigidTransform([cx, cy, z - SLAB_THICKNESS / 2]), _SLAB_RGBA, _proximity(settings))
    for k, wall in enumerate(geometry.walls):
        fp = wall.footprint()
        (cx, cy), (sx, sy) = fp.centre, fp.size
        walls.append(_add_box(plant, world, f"{geometry.level}/wall{k}", (sx, sy, wall.height),
                              RigidTransform([cx, cy, wall.base_z + wall.height / 2]), _WALL_RGBA,
                              _proximity(settings, settings.wall_stiffness)))
    for item in semantic_map.furniture:
        if item.level != geometry.level:
            continue
        X = RigidTransform(RollPitchYaw(0, 0, item.pose.yaw), [item.pose.x, item.pose.y, item.pose.z])
        _add_box(plant, world, f"{geometry.level}/{item.name}", (item.size.depth, item.size.width, item.size.height),
                 X, _FURNITURE_RGBA, _proximity(settings))
    return walls


def _add_car(plant: MultibodyPlant, shaft: str, rect: Rect, floor_z: dict[int, float],
             gains: tuple[float, float]) -> tuple[PrismaticJoint, ModelInstanceIndex]:
    """A car on a vertical prismatic joint at the shaft's x, y; joint position = its floor's elevation."""
    instance = plant.AddModelInstance(f"elevator_{shaft}")
    (cx, cy), (sx, sy) = rect.centre, rect.size
    body = plant.AddRigidBody(f"car_{shaft}", instance,
                              SpatialInertia(400.0, np.zeros(3), UnitInertia.SolidBox(sx, sy, 0.3)))
    inner = (sx - 0.12, sy - 0.12)
    _add_box(plant, body, f"car_{shaft}/floor", (*inner, CAR_FLOOR_THICKNESS),
             RigidTransform([0, 0, -CAR_FLOOR_THICKNESS / 2]), _CAR_RGBA, None)
    _add_box(plant, body, f"car_{shaft}/ceiling", (*inner, CAR_FLOOR_THICKNESS),
             RigidTransform([0, 0, 2.6]), _CAR_RGBA, None)
    rail = plant.AddFrame(FixedOffsetFrame(f"shaft_{shaft}", plant.world_frame(), RigidTransform([cx, cy, 0.0])))
    lo, hi = min(floor_z.values()), max(floor_z.values())
    joint = plant.AddJoint(PrismaticJoint(f"car_{shaft}_joint", rail, body.body_frame(), [0, 0, 1],
                                          pos_lower_limit=lo - 0.05, pos_upper_limit=hi + 0.05))
    joint.set_default_translation(lo)
    actuator = plant.AddJointActuator(f"car_{shaft}_motor", joint)
    actuator.set_controller_gains(PdControllerGains(p=gains[0], d=gains[1]))
    plant.set_gravity_enabled(instance, False)
    return joint, instance


def _set_robot_gains(plant: MultibodyPlant, robot: ModelInstanceIndex, settings: PlantSettings) -> None:
    for k in range(plant.num_actuators()):  # GetJointActuatorIndices() is empty before Finalize()
        actuator = plant.get_mutable_joint_actuator(JointActuatorIndex(k))
        if actuator.model_instance() != robot:
            continue
        kp, kd = settings.gains_of(actuator.joint().name())
        actuator.set_controller_gains(PdControllerGains(p=kp, d=kd))


def build_world(plant: MultibodyPlant, semantic_map: SemanticMap, world_objects: Sequence[WorldObject],
                drake_models: Path | None = None, inspector: SceneGraphInspector | None = None,
                settings: PlantSettings = DEFAULT_SETTINGS.plant) -> World:
    """Add building, cars, robot and objects to `plant` (discrete, SAP) and finalize it.

    `inspector`: the plant's scene graph's, to give the arms collision geometry (the simulated world
    needs it; the camera's render copy does not).
    """
    levels = {level.name: level_geometry(semantic_map, level.name) for level in semantic_map.levels}
    walls = [wall for geometry in levels.values() for wall in _add_level(plant, geometry, semantic_map, settings)]

    robot = add_pr2(plant, drake_models)
    if inspector is not None:
        for arm in ARMS:
            add_arm_collision(plant, inspector, robot, arm, _proximity(settings))
    _set_robot_gains(plant, robot, settings)
    plant.set_gravity_enabled(robot, False)  # the base rides on PD-held joints, not on wheels

    floor_of = {level.name: level.floor_number for level in semantic_map.levels}
    shafts: dict[str, list] = {}
    for elevator in semantic_map.elevators:
        shafts.setdefault(elevator.shaft, []).append(elevator)
    cars: dict[str, ElevatorCar] = {}
    z_joint = plant.GetJointByName("z", robot)
    for shaft, doors in shafts.items():
        floor_z = {floor_of[e.level]: semantic_map.level(e.level).pose.z for e in doors}
        joint, instance = _add_car(plant, shaft, elevator_rect(doors[0]), floor_z, settings.car_gains)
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
