"""The simulation diagram: plant (10 ms steps, SAP), scene graph, joint references, head cameras, Meshcat.

The head cameras (the wide search camera and the narrow one, executive/drake/camera.py) render from a
second scene graph that holds a copy of the world's geometry and takes its poses from the simulated
plant. A render engine in the simulated scene graph would
have its poses updated at every step (a quarter of a driving step's cost); the copy is only
brought up to date when an image is asked for, and renders exactly what the simulation shows. Each
camera renders only when an image is asked of it (nothing else reads its output ports).
Of the building, the copy renders only the floor the robot is on (its slabs, walls and furniture, and
the slabs above as its ceiling): the floors between shut everything else from the camera's view, and
every piece of geometry costs the renderer time per image whether in view or not. `show_level`
swaps the perception roles in the copy's context when the robot changes floors.

Every actuated joint is PD-controlled by the plant itself (actuator gains, implicit in SAP, so stiff
gains stay stable at 10 ms). What the joints should do comes from a `JointReference` per model
instance: a piecewise-linear trajectory of knots that the actions append to, handed to a TrajectorySource
and evaluated by it at each step, so a slice of simulated time runs no Python at all.
"""
from __future__ import annotations

import bisect
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    CollisionFilterDeclaration,
    GeometryId,
    GeometrySet,
    Meshcat,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    FramePoseVector,
    Role,
    SceneGraph,
)
from pydrake.multibody.plant import AddMultibodyPlant, DiscreteContactApproximation, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.analysis import InitializeParams, Simulator
from pydrake.systems.framework import Context, Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import TrajectorySource
from pydrake.systems.sensors import RgbdSensor
from pydrake.trajectories import PiecewisePolynomial

from executive.contract.profile import DRIVING, WallProfile, physics
from executive.contract.world_spec import WorldObject
from executive.drake.camera import NARROW_CAMERA, SEARCH_CAMERA, add_head_camera, add_renderer
from executive.drake.settings import DEFAULT_SETTINGS, PlantSettings, SimulationSettings
from executive.drake.world import World, build_world, filter_fitted_fronts, initial_constraint_status, set_initial_state
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

SCENE_GRAPH = "scene_graph"  # the simulated scene graph's name in the diagram


class JointReference:
    """Desired [q; v] for a model instance's actuated joints, from piecewise-linear knots.

    The knots are kept here (the actions append to them and ask for values) and handed, whenever they change, to a
    TrajectorySource in the diagram as a first-order hold with its derivative: the plant's desired state is then
    evaluated in C++ at every step, with no Python on the step's path. Knots wholly in the past are dropped when
    the actions restart the reference at the present (start_at, hold), so the hold handed over stays short."""

    def __init__(self, joint_names: Sequence[str], initial: np.ndarray):
        self.joint_names = list(joint_names)
        self.index = {name: k for k, name in enumerate(self.joint_names)}
        self._times = [0.0]
        self._knots = [np.asarray(initial, dtype=float).copy()]
        self.source = TrajectorySource(self._hold(), output_derivative_order=1, zero_derivatives_beyond_limits=True)

    # --- the actions' side -------------------------------------------------------------
    def value(self, t: float) -> np.ndarray:
        k = self._segment(t)
        if k is None:
            return self._knots[-1].copy()
        t0, t1 = self._times[k - 1], self._times[k]
        a = (t - t0) / (t1 - t0) if t1 > t0 else 1.0
        return (1 - a) * self._knots[k - 1] + a * self._knots[k]

    def rate(self, t: float) -> np.ndarray:
        """The desired velocity at `t`: the slope of the segment running from `t` on (zero past the last knot), as
        the TrajectorySource's derivative gives it."""
        k = self._segment(t)
        if k is None or self._times[k] <= self._times[k - 1]:
            return np.zeros_like(self._knots[-1])
        return (self._knots[k] - self._knots[k - 1]) / (self._times[k] - self._times[k - 1])

    def _segment(self, t: float) -> int | None:
        """The index of the knot that ends the segment holding `t`; None past the last knot."""
        k = bisect.bisect_right(self._times, t)
        return k if k < len(self._times) else None

    def hold(self, t: float, overrides: Mapping[str, float] | None = None) -> None:
        """Drop every knot after `t` and keep the reference where it is at `t` (plus overrides)."""
        current = self.value(t)
        for name, q in (overrides or {}).items():
            current[self.index[name]] = q
        k = bisect.bisect_right(self._times, t)
        self._times, self._knots = self._times[:k], self._knots[:k]
        self._times.append(t)
        self._knots.append(current)
        self._forget_before(t)
        self._changed()

    def append(self, duration: float, targets: Mapping[str, float]) -> float:
        """Move the named joints linearly to `targets` over `duration` after the last knot; returns its time."""
        last = self._knots[-1].copy()
        for name, q in targets.items():
            last[self.index[name]] = q
        self._times.append(self._times[-1] + max(duration, 1e-3))
        self._knots.append(last)
        self._changed()
        return self._times[-1]

    def start_at(self, t: float) -> None:
        """Make the next appended segment start at `t` (hold until then)."""
        if t > self._times[-1]:
            self._times.append(t)
            self._knots.append(self._knots[-1].copy())
            self._forget_before(t)
            self._changed()
        elif t < self._times[-1]:
            self.hold(t)

    def target(self, name: str) -> float:
        return float(self._knots[-1][self.index[name]])

    # --- the diagram's side --------------------------------------------------------------
    def _forget_before(self, t: float) -> None:
        """Drop the knots of segments that ended before `t` (nothing evaluates the reference in the past)."""
        k = bisect.bisect_right(self._times, t) - 1
        if k > 0:
            self._times, self._knots = self._times[k:], self._knots[k:]

    def _hold(self) -> PiecewisePolynomial:
        """The knots as a first-order hold. Knots at one time (a hold at a knot's time) keep the last: the value
        from that time on, as `value` gives it. The last knot is held by a segment of its own, so that from its
        time on, that time included, the desired velocity is zero (a hold at the present stops at once; the
        trajectory's own last segment would still give its slope at its end)."""
        times, knots = [], []
        for t, q in zip(self._times, self._knots):
            if times and t <= times[-1]:
                knots[-1] = q
            else:
                times.append(t)
                knots.append(q)
        times.append(times[-1] + 1.0)
        knots.append(knots[-1])
        return PiecewisePolynomial.FirstOrderHold(times, np.column_stack(knots))

    def _changed(self) -> None:
        self.source.UpdateTrajectory(self._hold())


@dataclass
class Simulation:
    diagram: Diagram
    simulator: Simulator
    world: World
    robot_reference: JointReference
    car_references: dict[str, JointReference]
    search_camera: RgbdSensor | None  # the wide camera the robot searches with
    narrow_camera: RgbdSensor | None  # the narrow one it reads details (logos) with
    meshcat: Meshcat | None
    visualizer: MeshcatVisualizer | None
    render_world: World | None = None  # the camera's copy of the world (never simulated)
    render_levels: "RenderLevels | None" = None  # which of its geometry the camera renders
    settings: SimulationSettings = DEFAULT_SETTINGS  # what the world was built with and is run by
    wall_time: float = 0.0  # seconds spent in AdvanceTo
    profile: WallProfile = field(default_factory=WallProfile)  # wall time per component, the robot's parts' too
    activity: str = DRIVING  # what the physics is stepped for now (the running action's; profile.physics)
    glided: float = 0.0  # s of simulated time the state was set along references, not stepped (executive/drake/transit.py)
    # executive/drake/transit.py's scene-graph contexts for its clearance checks, by moving and ignored geometry
    transit_contexts: dict[tuple[frozenset[GeometryId], frozenset[GeometryId]], Context] = field(
        default_factory=dict, repr=False)
    _plant_context: Context | None = field(default=None, repr=False)

    @property
    def plant(self):
        return self.world.plant

    @property
    def context(self) -> Context:
        return self.simulator.get_context()

    @property
    def plant_context(self) -> Context:
        if self._plant_context is None:
            self._plant_context = self.plant.GetMyMutableContextFromRoot(self.simulator.get_mutable_context())
        return self._plant_context

    @property
    def time(self) -> float:
        return self.context.get_time()

    def advance(self, duration: float) -> None:
        start = time.perf_counter()
        with self.profile.timing(physics(self.activity)):
            self.simulator.AdvanceTo(self.time + duration)
        self.wall_time += time.perf_counter() - start

    def jump_to(self, t: float) -> None:
        """Set the simulated time to `t` without stepping (executive/drake/transit.py sets the state it moved along):
        Drake's simulator must then be initialised again, here without the initialisation events (they ran once)."""
        self.glided += t - self.time
        self.simulator.get_mutable_context().SetTime(t)
        self.simulator.Initialize(InitializeParams(suppress_initialization_events=True))

    def robot_wall_contacts(self) -> list[str]:
        """Names of the robot's links, and of what its grippers hold, that touch a wall now."""
        plant, context, world = self.plant, self.plant_context, self.world
        held = self.held_bodies()
        query = plant.get_geometry_query_input_port().Eval(context)
        touching = set()
        for pair in query.ComputePointPairPenetration():
            for wall, other in ((pair.id_A, pair.id_B), (pair.id_B, pair.id_A)):
                if wall not in world.walls:
                    continue
                body = plant.GetBodyFromFrameId(query.inspector().GetFrameId(other))
                if body.index() in held:
                    touching.add(held[body.index()])
                elif body.model_instance() == world.robot:
                    touching.add(body.name())
        return sorted(touching)

    def held_bodies(self) -> dict[BodyIndex, str]:
        """The bodies the grippers hold now (their welds are on), by body index, with their names."""
        plant, context, world = self.plant, self.plant_context, self.world
        return {world.objects[name].index(): name for (name, _), weld in world.welds.items()
                if plant.GetConstraintActiveStatus(context, weld)}

    def outline_points(self) -> list[tuple[float, float]]:
        """Corners of the bounding boxes of the robot's collision geometry and of what it holds, in the
        base frame's x, y: what the floor outline of the robot as it stands must cover."""
        plant, context, world = self.plant, self.plant_context, self.world
        query = plant.get_geometry_query_input_port().Eval(context)
        X_BW = plant.GetFrameByName("base_link", world.robot).CalcPoseInWorld(context).inverse()
        bodies = [plant.get_body(index) for index in plant.GetBodyIndices(world.robot)]
        bodies += [plant.get_body(index) for index in self.held_bodies()]
        points = []
        for body in bodies:
            for geometry in plant.GetCollisionGeometriesForBody(body):
                box = query.ComputeObbInWorld(geometry)
                if box is None:
                    continue
                corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * box.half_width()
                in_base = (X_BW @ box.pose()).multiply(corners.T)
                points += [(float(x), float(y)) for x, y in in_base[:2].T]
        return points

    def show_level(self, level: str) -> None:
        """Let the camera render the building's geometry of `level` only (the robot's floor)."""
        if self.render_levels is not None:
            self.render_levels.show(self.simulator.get_mutable_context(), level)

    def joint_position(self, name: str, instance=None) -> float:
        instance = self.world.robot if instance is None else instance
        return float(self.plant.GetJointByName(name, instance).GetOnePosition(self.plant_context))

    def joint_velocity(self, name: str, instance=None) -> float:
        instance = self.world.robot if instance is None else instance
        return float(self.plant.GetJointByName(name, instance).GetOneVelocity(self.plant_context))


def _actuated_joint_names(plant, instance) -> list[str]:
    return [plant.get_joint_actuator(a).joint().name() for a in plant.GetJointActuatorIndices(instance)]


def build_simulation(semantic_map: SemanticMap, world_objects: Sequence[WorldObject], *, start_level: str,
                     start_xy_yaw: tuple[float, float, float], drake_models: Path | None = None,
                     camera: bool = True, meshcat: Meshcat | None = None,
                     settings: SimulationSettings = DEFAULT_SETTINGS, articulated: bool = True) -> Simulation:
    """Build the diagram with the robot standing at `start_xy_yaw` on the level named `start_level` (by name: a
    map may lay its floors side by side at one elevation, eng2 of 2011); `articulated`: as build_world's."""
    floor_z = semantic_map.level(start_level).pose.z
    builder = DiagramBuilder()
    plant_settings = settings.plant
    config = MultibodyPlantConfig(time_step=plant_settings.time_step,
                                  discrete_contact_approximation=plant_settings.contact_approximation,
                                  contact_model=plant_settings.contact_model, use_sampled_output_ports=False)
    plant, scene_graph = AddMultibodyPlant(config, builder)
    scene_graph.set_name(SCENE_GRAPH)
    world = build_world(plant, semantic_map, world_objects, drake_models, scene_graph.model_inspector(),
                        plant_settings, articulated)
    _filter_robot_contact(plant, scene_graph, world)

    names = _actuated_joint_names(plant, world.robot)
    initial = _initial_robot_positions(world, names, floor_z, start_xy_yaw)
    robot_reference = JointReference(names, initial)
    builder.AddNamedSystem("robot_reference", robot_reference.source)
    builder.Connect(robot_reference.source.get_output_port(), plant.get_desired_state_input_port(world.robot))
    car_references = {}
    for shaft, car in world.cars.items():
        reference = JointReference([car.joint.name()], np.array([min(car.floor_z.values())]))
        builder.AddNamedSystem(f"car_reference_{shaft}", reference.source)
        builder.Connect(reference.source.get_output_port(), plant.get_desired_state_input_port(car.instance))
        car_references[shaft] = reference

    search_camera = narrow_camera = render_world = render_levels = None
    if camera:
        (search_camera, narrow_camera), render_world, render_levels = _add_render_copy(
            builder, plant, semantic_map, world_objects, drake_models, plant_settings, articulated)
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                                    MeshcatVisualizerParams(role=Role.kIllustration, publish_period=0.1))
    diagram = builder.Build()
    filter_fitted_fronts(world, scene_graph, diagram, semantic_map)
    simulator = Simulator(diagram)
    simulation = Simulation(diagram, simulator, world, robot_reference, car_references, search_camera, narrow_camera,
                            meshcat, visualizer, render_world, render_levels, settings)
    plant_context = simulation.plant_context
    set_initial_state(world, plant_context, floor_z, *start_xy_yaw)
    initial_constraint_status(world, plant_context)
    simulator.Initialize()
    simulation.show_level(start_level)
    return simulation


@dataclass
class RenderLevels:
    """The render copy's building geometry by level, and which level's is shown in the copy's context."""

    scene_graph: SceneGraph
    source_id: object  # the render plant's SourceId
    geometry: dict[str, list[GeometryId]]  # level -> its perception geometry
    ceiling: dict[str, list[GeometryId]]  # level -> the slabs above it
    shown: set[GeometryId] = field(default_factory=set)
    level: str | None = None

    @classmethod
    def of(cls, scene_graph: SceneGraph, source_id, semantic_map: SemanticMap) -> "RenderLevels":
        """Sort the copy's perception geometry by the level whose name prefixes it (world.py names a
        level's slabs, walls and furniture "<level>/..."); the robot, cars and objects belong to none."""
        inspector = scene_graph.model_inspector()
        names = sorted((level.name for level in semantic_map.levels), key=len, reverse=True)
        geometry: dict[str, list[GeometryId]] = {name: [] for name in names}
        slabs: dict[str, list[GeometryId]] = {name: [] for name in names}
        for gid in inspector.GetGeometryIds(GeometrySet(inspector.GetAllGeometryIds()), Role.kPerception):
            name = inspector.GetName(gid)
            level = next((n for n in names if name.startswith(f"{n}/")), None)
            if level is not None:
                geometry[level].append(gid)
                if name[len(level) + 1:].startswith("slab"):
                    slabs[level].append(gid)
        ordered = sorted(semantic_map.levels, key=lambda level: level.pose.z + level.offset[2])  # stacked
        ceiling = {below.name: slabs[above.name] for below, above in zip(ordered, ordered[1:])}
        return cls(scene_graph, source_id, geometry, ceiling, shown=set(gid for g in geometry.values() for gid in g))

    def show(self, root_context: Context, level: str) -> None:
        if level == self.level:
            return
        context = self.scene_graph.GetMyMutableContextFromRoot(root_context)
        inspector = self.scene_graph.model_inspector()
        wanted = {*self.geometry.get(level, []), *self.ceiling.get(level, [])}
        for gid in self.shown - wanted:
            self.scene_graph.RemoveRole(context, self.source_id, gid, Role.kPerception)
        for gid in wanted - self.shown:
            self.scene_graph.AssignRole(context, self.source_id, gid, inspector.GetPerceptionProperties(gid))
        LOG.debug("camera renders level %s: %d of the building's pieces", level, len(wanted))
        self.shown, self.level = wanted, level


class _PoseCopy(LeafSystem):
    """The simulated plant's frame poses, re-keyed to the render copy's frame ids (evaluated per image)."""

    def __init__(self, frame_map: Mapping):
        super().__init__()
        self._frame_map = dict(frame_map)
        self._input = self.DeclareAbstractInputPort("poses", AbstractValue.Make(FramePoseVector()))
        self.DeclareAbstractOutputPort("copied_poses", lambda: AbstractValue.Make(FramePoseVector()), self._copy)

    def _copy(self, context: Context, output) -> None:
        source = self._input.Eval(context)
        poses = output.get_mutable_value()
        poses.clear()
        for frame_id in source.ids():
            poses.set_value(self._frame_map[frame_id], source.value(frame_id))


def _add_render_copy(builder: DiagramBuilder, plant, semantic_map: SemanticMap, world_objects: Sequence[WorldObject],
                     drake_models: Path | None, settings: PlantSettings,
                     articulated: bool) -> tuple[tuple[RgbdSensor, RgbdSensor], World, RenderLevels]:
    """A scene graph with its own copy of the world for the head cameras (search, narrow), posed from `plant`."""
    render_scene_graph = builder.AddSystem(SceneGraph())
    render_scene_graph.set_name("render_scene_graph")
    render_plant = MultibodyPlant(settings.time_step)  # only registers the geometry; never part of the diagram
    render_plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    render_plant.RegisterAsSourceForSceneGraph(render_scene_graph)
    render_world = build_world(render_plant, semantic_map, world_objects, drake_models, settings=settings,
                               articulated=articulated)
    frame_map = {}
    for k in range(plant.num_bodies()):
        index = plant.get_body(BodyIndex(k)).index()
        frame_id = plant.GetBodyFrameIdIfExists(index)
        if frame_id is not None:
            frame_map[frame_id] = render_plant.GetBodyFrameIdOrThrow(index)
    copy = builder.AddSystem(_PoseCopy(frame_map))
    copy.set_name("render_pose_copy")
    builder.Connect(plant.get_geometry_pose_output_port(), copy.get_input_port())
    builder.Connect(copy.get_output_port(), render_scene_graph.get_source_pose_port(render_plant.get_source_id()))
    renderer = add_renderer(render_scene_graph)
    sensors = tuple(add_head_camera(builder, render_plant, render_scene_graph, renderer, spec)
                    for spec in (SEARCH_CAMERA, NARROW_CAMERA))
    return sensors, render_world, RenderLevels.of(render_scene_graph, render_plant.get_source_id(), semantic_map)


def _filter_robot_contact(plant, scene_graph: SceneGraph, world: World) -> None:
    """The robot's links other than the base (arms, head, wheels: Drake's PR2 has collision meshes on
    every link) touch walls only: against furniture, objects and each other the planners keep them
    clear (the grasp planner's minimum distance), and contact there would only cost solver time.
    Held objects keep all their contacts."""
    base = plant.GetBodyByName("base_link", world.robot)
    others = [gid for index in plant.GetBodyIndices(world.robot) if index != base.index()
              for gid in plant.GetCollisionGeometriesForBody(plant.get_body(index))]
    if others:
        all_but_walls = [g for g in scene_graph.model_inspector().GetAllGeometryIds(Role.kProximity)
                         if g not in world.walls]
        scene_graph.collision_filter_manager().Apply(
            CollisionFilterDeclaration().ExcludeBetween(GeometrySet(others), GeometrySet(all_but_walls)))


def _initial_robot_positions(world: World, names: Sequence[str], floor_z: float,
                             start_xy_yaw: tuple[float, float, float]) -> np.ndarray:
    """The reference's first knot: where set_initial_state puts each actuated joint."""
    plant = world.plant
    context = plant.CreateDefaultContext()
    set_initial_state(world, context, floor_z, *start_xy_yaw)
    return np.array([plant.GetJointByName(n, world.robot).GetOnePosition(context) for n in names])
