"""The Drake world generated from a semantic map: building, elevator cars, robot and free objects.

Furniture is built as knowledge.furniture_bodies derives it, all its boards on the world body (anchored: SceneGraph
neither re-poses them nor tests them against each other); a container's doors and drawers are bodies on revolute and
prismatic joints (the map's axis, origin and limits) hung on a mount welded where it stands, and a drawer that moves
itself slides against the room. Every such part is held where it stands by its detent (executive.drake.detents: the
joint's damping, set in the Context), so nothing moves until a robot's hand takes it; nothing is locked (Drake 1.51
cannot compute contact with the world body's geometry once a joint is locked). A part does not collide with its own
container (filter_fitted_fronts; the joint's limits are its stops), but with everything else. A world built for a
mission that opens no container (`articulated=False`) has every part fixed closed, boards like the container's.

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
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np
from pydrake.geometry import (AddContactMaterial, Box, CollisionFilterDeclaration, GeometryId, GeometrySet,
                             ProximityProperties, Rgba, SceneGraphInspector)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import (
    Frame,
    Joint,
    ModelInstanceIndex,
    FixedOffsetFrame,
    JointActuatorIndex,
    PdControllerGains,
    PrismaticJoint,
    RevoluteJoint,
    RigidBody,
    SpatialInertia,
    UnitInertia,
)

from executive.contract.world_spec import WorldObject
from executive.drake.models import add_arm_collision, add_pr2, make_parser
from executive.drake.object_classes import object_class, object_model_sdf
from executive.drake.settings import DEFAULT_SETTINGS, PlantSettings
from knowledge.building_geometry import SLAB_THICKNESS, LevelGeometry, Rect, elevator_rect, level_geometry
from executive.drake.detents import Detent
from executive.drake.handles import HOLD_DISTANCE, Hold, hold_of
from knowledge.furniture_bodies import Board, MovingBody, piece_bodies
from knowledge.map_layout import SHAFT_GRID
from knowledge.model import Furniture, Pose
from knowledge.opening import BoardKey, holding_boards
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

CAR_FLOOR_THICKNESS = 0.05
ARMS = ("r", "l")
_WALL_RGBA = Rgba(0.85, 0.84, 0.80, 1.0)
_SLAB_RGBA = Rgba(0.55, 0.56, 0.58, 1.0)
_FURNITURE_RGBA = Rgba(0.55, 0.40, 0.25, 1.0)
_FRONT_RGBA = Rgba(0.62, 0.47, 0.31, 1.0)  # doors and drawers: a shade lighter than their cabinet
_FIXTURE_RGBA = Rgba(0.35, 0.36, 0.38, 1.0)  # handles and knobs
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
    detents: dict[str, Detent] = field(default_factory=dict)  # door or drawer -> what holds it where it is left
    holds: dict[str, Hold] = field(default_factory=dict)  # door or drawer -> where the gripper holds it
    handle_welds: dict[tuple[str, str], object] = field(default_factory=dict)  # (part, arm) -> constraint id
    boards: dict[BoardKey, GeometryId] = field(default_factory=dict)  # the furniture's boards' proximity geometry
    slabs: frozenset[GeometryId] = frozenset()  # the floor slabs' proximity geometry

    @property
    def furniture_joints(self) -> dict[str, Joint]:
        """Door or drawer -> its joint."""
        return {part: detent.joint for part, detent in self.detents.items()}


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
               settings: PlantSettings, detents: dict[str, Detent], holds: dict[str, Hold],
               boards: dict[BoardKey, GeometryId], articulated: bool) -> tuple[list[GeometryId], list[GeometryId]]:
    """The level's slabs, walls and furniture on the world body; returns the walls' and the slabs' geometry and
    adds the doors' and drawers' detents to `detents`, the furniture's boards' geometry to `boards`."""
    building = plant.world_body()
    walls, slabs = [], []
    z = geometry.floor_z
    for k, slab in enumerate(geometry.slabs):
        (cx, cy), (sx, sy) = slab.centre, slab.size
        slabs.append(_add_box(plant, building, f"{geometry.level}/slab{k}", (sx, sy, SLAB_THICKNESS),
                              RigidTransform([cx, cy, z - SLAB_THICKNESS / 2]), _SLAB_RGBA, _proximity(settings)))
    for k, wall in enumerate(geometry.walls):
        fp = wall.footprint()
        (cx, cy), (sx, sy) = fp.centre, fp.size
        walls.append(_add_box(plant, building, f"{geometry.level}/wall{k}", (sx, sy, wall.height),
                              RigidTransform([cx, cy, wall.base_z + wall.height / 2]), _WALL_RGBA,
                              _proximity(settings, settings.wall_stiffness)))
    here = [item for item in semantic_map.furniture if item.level == geometry.level]
    for item in here:
        detents.update(_add_furniture(plant, building, f"{geometry.level}/{item.name}", item, here, settings, holds,
                                      boards, articulated))
    return walls, slabs


def _transform(pose: Pose) -> RigidTransform:
    return RigidTransform(RollPitchYaw(0, 0, pose.yaw), [pose.x, pose.y, pose.z])


def _add_furniture(plant: MultibodyPlant, building: RigidBody, name: str, item: Furniture,
                   others: Sequence[Furniture], settings: PlantSettings, holds: dict[str, Hold],
                   boards: dict[BoardKey, GeometryId], articulated: bool) -> dict[str, Detent]:
    """One piece as knowledge.furniture_bodies builds it (geometry named "<level>/<piece>..."): what is fixed on the
    `building` body (the world body: anchored), and a container's doors and drawers, each a body on its joint; returns
    their detents and adds the boards' geometry to `boards` (keyed as knowledge.opening keys them).

    The joints hang on a mount, a body without geometry welded where the piece stands, not on the world body, whose
    geometry (walls, floors, the other furniture) Drake would then let the parts pass (it filters the bodies a joint
    connects). A part does not collide with its own container's boards either (filter_fitted_fronts declares it; its
    joint's limits are its stops). Not `articulated`: the doors and drawers are boards fixed where they stand
    closed, as the container's own."""
    bodies = piece_bodies(item, others)
    X_WP = _transform(item.pose)
    if bodies.solid:
        (box,) = bodies.boards
        boards[(item.name, "", box.name)] = _add_box(plant, building, name, (item.size.depth, item.size.width,
                                                                           item.size.height), X_WP,
                                                     _FURNITURE_RGBA, _proximity(settings))
        return {}
    if not bodies.moving or not articulated:  # fittings on a plain box, or a container whose parts stay closed
        _add_boards(plant, building, name, bodies.boards, X_WP, _FURNITURE_RGBA, settings, boards, (item.name, ""))
        for part in bodies.moving:
            _add_boards(plant, building, f"{name}/{part.name}", part.boards, _transform(part.pose), _FRONT_RGBA,
                        settings, boards, (item.name, part.name))
        return {}
    instance = plant.AddModelInstance(name)
    # a container's joints in its own frame; a drawer that moves itself slides against the room, in the world's
    X_WParent = X_WP if item.joint is None else RigidTransform()
    _add_boards(plant, building, name, bodies.boards, X_WP, _FURNITURE_RGBA, settings, boards, (item.name, ""))
    parent = plant.AddRigidBody(f"{item.name} mount", instance, SpatialInertia.SolidBoxWithMass(
        1.0, item.size.depth, item.size.width, item.size.height))
    plant.WeldFrames(plant.world_frame(), parent.body_frame(), X_WParent)
    for part in bodies.moving:
        hold = hold_of(part, bodies)
        if hold is not None:
            holds[part.name] = hold
    return {part.name: _add_moving(plant, instance, name, item.name, part, parent.body_frame(), X_WParent, settings,
                                   boards) for part in bodies.moving}


def _add_boards(plant: MultibodyPlant, body: RigidBody, name: str, boards: Sequence[Board], X_BF: RigidTransform,
                rgba: Rgba, settings: PlantSettings, geometry: dict[BoardKey, GeometryId],
                owner: tuple[str, str]) -> None:
    """Boards given in frame F (posed X_BF in `body`), fittings in their own colour; each one's geometry goes to
    `geometry` under (*owner, its name): owner is (the piece, its door or drawer or "")."""
    for board in boards:
        geometry[(*owner, board.name)] = _add_box(plant, body, f"{name}/{board.name}", board.size,
                                                  X_BF @ RigidTransform(list(board.centre)),
                                                  _FIXTURE_RGBA if board.fixture else rgba, _proximity(settings))


def _add_moving(plant: MultibodyPlant, instance: ModelInstanceIndex, name: str, piece: str, part: MovingBody,
                parent: Frame, X_WParent: RigidTransform, settings: PlantSettings,
                boards: dict[BoardKey, GeometryId]) -> Detent:
    """A door or drawer body on its joint (the joint's frame at the map's origin, axes as the parent's), held where it
    stands by its detent."""
    extents = np.max([np.abs(b.centre) + np.asarray(b.size) / 2 for b in part.boards], axis=0) * 2
    body = plant.AddRigidBody(part.name, instance, SpatialInertia.SolidBoxWithMass(part.mass, *extents))
    _add_boards(plant, body, f"{name}/{part.name}", part.boards, RigidTransform(), _FRONT_RGBA, settings, boards,
                (piece, part.name))
    X_ParentF = RigidTransform(X_WParent.inverse().multiply(np.asarray(part.joint.origin)))
    X_WF = X_WParent @ X_ParentF
    on_parent = plant.AddFrame(FixedOffsetFrame(f"{part.name}_hinge" if part.kind == "door" else f"{part.name}_slide",
                                                parent, X_ParentF))
    on_child = plant.AddFrame(FixedOffsetFrame(f"{part.name}_closed", body.body_frame(),
                                               _transform(part.pose).inverse() @ X_WF))
    axis = X_WParent.rotation().inverse().multiply(np.asarray(part.joint.axis))
    kind = RevoluteJoint if part.joint.kind == "hinged" else PrismaticJoint
    joint = plant.AddJoint(kind(part.joint.name, on_parent, on_child, axis, pos_lower_limit=part.joint.lower,
                                pos_upper_limit=part.joint.upper))
    return Detent.add(joint, extents / 2, settings.detent_horizon)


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


def _lift_stops_beyond_travel(plant: MultibodyPlant, robot: ModelInstanceIndex) -> None:
    """Set the torso lift's stops HOLD_DISTANCE beyond the travel the robot drives it in (the model's limits: the
    profile's torso_travel, the planners' range), as a lift's hard stops lie beyond its controller's soft limits.

    Why: a handle below the shoulder has the stance's torso at the bottom of its travel (knowledge.opening clips the
    lift to it), and the handle weld closes a loop from the base through the torso and the arm to the part and back
    through its joint to the room; the arm's path, planned within the IK's tolerances, strays a little from the
    part's, so once the arm settles the loop stands under a static strain, which pressed the lift onto a stop there
    (it sinks up to 2.1 mm under it off the stop). SAP's limit constraint at the stop and the weld, both near-rigid,
    in one loaded loop are what its solver failed to converge on, everything at rest (the test kitchen's
    refrigerator door 24.9 s simulated into its open, its upper drawer at 14.0 s, its cupboard door's close at 93.2 s;
    docs/containers.md). Beyond the travel by the gap the weld pulls the hand across onto a handle, the stops are out
    of the loop's reach, and the travel the robot uses, hence its reach, is as before."""
    joint = plant.GetJointByName("torso_lift_joint", robot)
    low, high = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
    joint.set_position_limits([low - HOLD_DISTANCE], [high + HOLD_DISTANCE])


def held_in_tool(obj: WorldObject) -> RigidTransform:
    """Where a gripper's weld holds a world object, in the gripper's tool frame: where its class's grasp holds it,
    upright."""
    rpy, offset = object_class(obj.object_class).grasp.object_in_tool()
    return RigidTransform(RollPitchYaw(*rpy), list(offset))


def build_world(plant: MultibodyPlant, semantic_map: SemanticMap, world_objects: Sequence[WorldObject],
                drake_models: Path | None = None, inspector: SceneGraphInspector | None = None,
                settings: PlantSettings = DEFAULT_SETTINGS.plant, articulated: bool = True) -> World:
    """Add building, cars, robot and objects to `plant` (discrete, SAP) and finalize it.

    `inspector`: the plant's scene graph's, to give the arms collision geometry (the simulated world
    needs it; the camera's render copy does not). `articulated`: the containers' doors and drawers on their joints;
    else fixed closed, for a mission that opens none (executive.mission.scenario.MissionSetup.opens_containers): each
    part on a joint is a degree of freedom and dynamic geometry that every step of the simulation pays for, a fifth
    of a shipped mission's wall time in Kestrel Hall's twelve doors (docs/performance.md).
    """
    levels = {level.name: level_geometry(semantic_map, level.name) for level in semantic_map.levels}
    detents: dict[str, Detent] = {}
    holds: dict[str, Hold] = {}
    boards: dict[BoardKey, GeometryId] = {}
    walls: list[GeometryId] = []
    slabs: list[GeometryId] = []
    for geometry in levels.values():
        level_walls, level_slabs = _add_level(plant, geometry, semantic_map, settings, detents, holds, boards,
                                              articulated)
        walls += level_walls
        slabs += level_slabs

    robot = add_pr2(plant, drake_models)
    _lift_stops_beyond_travel(plant, robot)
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
        rect = elevator_rect(doors[0])
        over = [e for e in doors if math.dist(elevator_rect(e).centre, rect.centre) <= SHAFT_GRID]
        if len(over) < len(doors):
            LOG.warning("shaft %s: the doors on %s do not stand over the car at %s's (the map lays its floors side "
                        "by side): no car serves them", shaft, ", ".join(e.level for e in doors if e not in over),
                        doors[0].level)
        floor_z = {floor_of[e.level]: semantic_map.level(e.level).pose.z for e in over}
        joint, instance = _add_car(plant, shaft, rect, floor_z, settings.car_gains)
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
            X_AB = tool.GetFixedPoseInBodyFrame() @ held_in_tool(obj)
            constraint = plant.AddWeldConstraint(tool.body(), X_AB, objects[obj.name], RigidTransform())
            welds[(obj.name, arm)] = constraint
    handle_welds = {}
    for part, hold in holds.items():
        body = detents[part].joint.child_body()
        for arm in ARMS:
            tool = plant.GetFrameByName(f"{arm}_gripper_tool_frame", robot)
            handle_welds[(part, arm)] = plant.AddWeldConstraint(tool.body(), tool.GetFixedPoseInBodyFrame(), body,
                                                                hold.X_PT)
    plant.Finalize()
    world = World(plant, robot, levels, cars, objects, {o.name: o for o in world_objects}, welds, frozenset(walls),
                  detents, holds, handle_welds, boards, frozenset(slabs))
    LOG.info("world: %d levels, %d cars, %d doors and drawers, %d objects, %d positions", len(levels), len(cars),
             len(detents), len(objects), plant.num_positions())
    return world


def filter_fitted_fronts(world: World, scene_graph, diagram, semantic_map: SemanticMap) -> None:
    """Let each door and drawer pass its own container's boards (its joint's limits are its stops) and the boards it
    touches closed (knowledge.opening.holding_boards, the rule its
    free travel is planned by) and the walls and slabs its closed boards overlap: a map draws neighbouring pieces edge
    to edge or a centimetre into each other (the TUM kitchen's cupboard and dishwasher doors; its drawer0 18 mm into
    the oven and the dishwasher beside it, whose side boards its back board, touching their ends, pushed back as it
    slid out) and into the walls, where a real kitchen leaves a gap to open by; the map's overlap would jam them
    shut. Declared on the scene graph's model, from a context of the built `diagram` (every part closed), before the
    simulator's context is made. A world without moving parts (none in the map, or built fixed) has nothing to
    declare, and skips the penetration query of the whole building."""
    if not world.furniture_joints:
        return
    plant = world.plant
    context = plant.GetMyContextFromRoot(diagram.CreateDefaultContext())
    query = plant.get_geometry_query_input_port().Eval(context)
    inspector = query.inspector()
    moving = {joint.child_body().index() for joint in world.furniture_joints.values()}
    robot_and_objects = {index for index in plant.GetBodyIndices(world.robot)} | \
        {body.index() for body in world.objects.values()}
    boards = set(world.boards.values())
    excluded = [(GeometrySet(pair.id_A), GeometrySet(pair.id_B)) for pair in query.ComputePointPairPenetration()
                if (pair.id_A in boards) != (pair.id_B in boards)  # the building's own geometry: walls and slabs
                and _bodies(plant, inspector, pair) & moving and not _bodies(plant, inspector, pair) & robot_and_objects]
    for piece in (p for p in semantic_map.furniture if p.parts or p.joint is not None):  # those with doors or drawers
        others = [f for f in semantic_map.furniture if f.level == piece.level]
        shell = [g for (p, part, _), g in world.boards.items() if p == piece.name and part == ""]
        for body in piece_bodies(piece, others).moving:
            own = [g for (p, part, _), g in world.boards.items() if p == piece.name and part == body.name]
            held = [world.boards[key] for key in holding_boards(piece, body, others) if key in world.boards]
            if own and (held or shell):
                excluded.append((GeometrySet(own), GeometrySet(held + shell)))
    manager = scene_graph.collision_filter_manager()  # taken after the context is made: it is the model's
    for first, second in excluded:
        manager.Apply(CollisionFilterDeclaration().ExcludeBetween(first, second))
    LOG.debug("%d sets of a part's boards and what they touch closed pass each other", len(excluded))


def _bodies(plant: MultibodyPlant, inspector: SceneGraphInspector, pair) -> set:
    """The indices of the bodies a penetration pair's geometries are on."""
    return {plant.GetBodyFromFrameId(inspector.GetFrameId(g)).index() for g in (pair.id_A, pair.id_B)}


def initial_constraint_status(world: World, plant_context) -> None:
    """Grippers hold nothing and no robot rides a car: every weld and coupler starts off."""
    for constraint in [*world.welds.values(), *world.handle_welds.values(),
                       *(car.coupler for car in world.cars.values())]:
        world.plant.SetConstraintActiveStatus(plant_context, constraint, False)


def set_initial_state(world: World, plant_context, floor_z: float, x: float, y: float, yaw: float) -> None:
    """Robot at (x, y, yaw) on the floor at `floor_z`, arms tucked; objects where the scenario puts them; every door
    and drawer closed (its default position, 0, as the map has it) and held there by its detent (on by default)."""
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
