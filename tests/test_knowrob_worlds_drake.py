"""The Drake world of every public KnowRob map that imports (../shared/data/knowrob/maps): each kitchen's containers
hollow behind their fronts, each door on a revolute and each drawer on a prismatic joint with the map's axis, origin
and limits (or the documented default), all closed and held so; its walls; its tops flat where the map has them.
Room 73B2 (meshes only) is walls and a floor; eng2 of 2011 (floors side by side) builds, and its cameras show the
floor the robot is on."""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest

pytest.importorskip("pydrake")
from pydrake.multibody.tree import RevoluteJoint  # noqa: E402

from conftest import shared_file  # noqa: E402
from executive.drake.handles import HOLD_DISTANCE  # noqa: E402
from executive.drake.simulation import Simulation, build_simulation  # noqa: E402
from knowledge.building_geometry import level_geometry  # noqa: E402
from knowledge.furniture_bodies import HINGE_OPEN, piece_bodies  # noqa: E402
from knowledge.maps import load_map  # noqa: E402
from knowledge.opening import free_travel  # noqa: E402
from knowledge.placement import support_surfaces  # noqa: E402

pytestmark = [pytest.mark.drake, pytest.mark.shared_data]

# map file -> a start on the free floor (the IAI kitchen's island cuts its room in two: between it and the sink block)
KITCHENS = {"ias_semantic_map.2014-06.iasIRI.owl": (3.0, 2.5), "ias_semantic_map.2014-09.knowrobIRI.owl": (3.0, 2.5),
            "ccrl2_semantic_map.2014-06.iasIRI.owl": (-0.4, 1.1), "iai_room_v1.2020.owl": (0.25, 0.66)}
HELD = 0.5  # s simulated with every door and drawer held closed


@functools.cache
def _map(name: str):
    return load_map(shared_file("knowrob/maps/" + name))


@functools.cache
def _kitchen(name: str) -> Simulation:
    """The kitchen's world with the robot on its free floor, simulated for HELD seconds (built once per map)."""
    semantic_map = _map(name)
    (level,) = semantic_map.levels
    sim = build_simulation(semantic_map, [], start_level=level.name, start_xy_yaw=(*KITCHENS[name], 0.0), camera=False)
    sim.advance(HELD)
    return sim


def _moving(semantic_map):
    """Each door and drawer of the map, as knowledge.furniture_bodies builds it, by name."""
    return {body.name: body for piece in semantic_map.furniture
            for body in piece_bodies(piece, semantic_map.furniture).moving}


@pytest.mark.parametrize("name", KITCHENS)
def test_a_kitchen_with_doors_keeps_its_building_anchored_on_the_world_body(name):
    """The slabs, walls and plain boxes on the world body, where SceneGraph neither re-poses nor tests them against
    each other at every step: the kitchen was simulated with its doors and drawers held by their detents (_kitchen).
    Before the detents, a joint lock held them, and Drake 1.51 could not compute contact with the world body's
    geometry once a joint was locked, so a building with doors stood on a body welded to the world."""
    plant = _kitchen(name).world.plant
    if not _moving(_map(name)):
        pytest.skip(f"{name} has no doors or drawers")
    assert plant.GetCollisionGeometriesForBody(plant.world_body())
    assert not plant.HasBodyNamed("building")


@pytest.mark.parametrize("name", KITCHENS)
def test_every_door_and_drawer_of_a_kitchen_is_on_its_joint_with_the_maps_axis_origin_and_limits(name):
    semantic_map, sim = _map(name), _kitchen(name)
    context = sim.plant_context
    parts = {part.name: part for piece in semantic_map.furniture for part in piece.parts}
    moving_pieces = {piece.name: piece for piece in semantic_map.furniture if piece.joint is not None}
    assert set(sim.world.furniture_joints) == set(parts) | set(moving_pieces)
    built = _moving(semantic_map)
    for part_name, joint in sim.world.furniture_joints.items():
        mapped = parts[part_name].joint if part_name in parts else moving_pieces[part_name].joint
        hinged = mapped.kind == "hinged"
        assert isinstance(joint, RevoluteJoint) == hinged, part_name
        frame = joint.frame_on_parent().CalcPoseInWorld(context)
        local = joint.revolute_axis() if hinged else joint.translation_axis()
        np.testing.assert_allclose(frame.rotation().multiply(local), mapped.axis, atol=1e-9, err_msg=part_name)
        np.testing.assert_allclose(frame.translation(), mapped.origin, atol=1e-9, err_msg=part_name)
        lower, upper = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
        assert lower == (mapped.lower if mapped.lower is not None else 0.0), part_name
        if mapped.upper is not None:
            assert upper == mapped.upper, part_name
        elif hinged:
            assert upper == HINGE_OPEN, part_name  # a right angle: square to the front, clear of the opening
        else:
            assert upper == pytest.approx(built[part_name].joint.upper) and upper > 0.1, part_name  # its depth


@pytest.mark.parametrize("name", KITCHENS)
def test_a_kitchens_doors_and_drawers_stay_closed_where_the_map_has_them(name):
    semantic_map, sim = _map(name), _kitchen(name)
    plant, context = sim.plant, sim.plant_context
    built = _moving(semantic_map)
    assert sim.time >= HELD
    # the detents' design creep: a handle HOLD_DISTANCE in the horizon under the part's weight (detents.py)
    creep = HOLD_DISTANCE * sim.time / sim.settings.plant.detent_horizon
    for part_name, joint in sim.world.furniture_joints.items():
        assert sim.world.detents[part_name].holding(context), part_name
        pose = built[part_name].pose
        X = plant.GetBodyByName(part_name, joint.child_body().model_instance()).EvalPoseInWorld(context)
        np.testing.assert_allclose(X.translation(), (pose.x, pose.y, pose.z), atol=creep, err_msg=part_name)


@pytest.mark.parametrize("name", KITCHENS)
def test_a_kitchens_containers_are_hollow_its_tops_flat_and_its_walls_built(name):
    semantic_map, sim = _map(name), _kitchen(name)
    query = sim.plant.get_geometry_query_input_port().Eval(sim.plant_context)
    inspector = query.inspector()
    containers = [piece for piece in semantic_map.furniture if piece.parts]
    assert containers
    for piece in containers:  # nothing at a container's middle: a shell, its inside free for what it holds
        middle = np.array([piece.pose.x, piece.pose.y, piece.pose.z])
        nearest = min(d.distance for d in query.ComputeSignedDistanceToPoint(middle, threshold=1.0))
        assert nearest > 0.0, piece.name
    for surface in support_surfaces(semantic_map, 0.065, 0.1):  # the top's board where the map's top is
        piece = surface.furniture
        below = np.array([piece.pose.x, piece.pose.y, surface.top - 0.005])
        inside = [d for d in query.ComputeSignedDistanceToPoint(below, threshold=0.0) if d.distance < 0]
        assert inside, piece.name
        above = np.array([piece.pose.x, piece.pose.y, surface.top + 0.005])
        assert all(d.distance > 0 for d in query.ComputeSignedDistanceToPoint(above, threshold=0.01)), piece.name
    (level,) = semantic_map.levels
    walls = level_geometry(semantic_map, level.name).walls
    assert len(walls) >= 4 and len(sim.world.walls) == len(walls)
    assert all(inspector.GetName(g).startswith(f"{level.name}/wall") for g in sim.world.walls)


FREE_SAMPLES = 8  # joint values tested from closed to the free travel (the first a seventh of it out)
# the kitchens it is tested on: the CCRL kitchen's free travels take 9 s to plan (its 21 parts), the other TUM map's
# kitchen is this one's
FREE_KITCHENS = ("ias_semantic_map.2014-06.iasIRI.owl", "iai_room_v1.2020.owl")


@pytest.mark.parametrize("name", FREE_KITCHENS)
def test_nothing_in_a_kitchens_world_stops_a_part_before_its_planned_free_travel(name):
    """What the opener plans with (knowledge.opening.free_travel: the part passes what it touches closed, the map
    drawing neighbours into each other) is what the world lets it do: from closed to its free travel no door or
    drawer meets anything in the world but the robot. The TUM kitchen's drawer0, its back board against the ends of
    the oven's and the dishwasher's side boards that it overlaps by 18 mm, stuck 1 mm out before the world let it
    pass them (its free travel is its whole depth)."""
    semantic_map, sim = _map(name), _kitchen(name)
    plant = sim.plant
    context = plant.GetMyMutableContextFromRoot(sim.diagram.CreateDefaultContext())  # every part closed
    robot = set(plant.GetBodyIndices(sim.world.robot))
    met = {}
    for piece in semantic_map.furniture:
        for body in piece_bodies(piece, semantic_map.furniture).moving:
            joint = sim.world.furniture_joints[body.name]
            free = free_travel(piece, body, semantic_map.furniture)
            for value in np.linspace(0.0, free, FREE_SAMPLES):
                (joint.set_angle if isinstance(joint, RevoluteJoint) else joint.set_translation)(context, value)
                query = plant.get_geometry_query_input_port().Eval(context)
                inspector = query.inspector()
                hits = [inspector.GetName(pair.id_B if body_a == joint.child_body().index() else pair.id_A)
                        for pair in query.ComputePointPairPenetration()
                        for body_a, body_b in [tuple(plant.GetBodyFromFrameId(inspector.GetFrameId(g)).index()
                                                     for g in (pair.id_A, pair.id_B))]
                        if joint.child_body().index() in (body_a, body_b) and not {body_a, body_b} & robot]
                if hits:
                    met[body.name] = (round(float(value), 4), round(free, 4), hits[0])
                    break
            (joint.set_angle if isinstance(joint, RevoluteJoint) else joint.set_translation)(context, 0.0)
    assert not met, met


def test_room_73b2_whose_links_are_meshes_is_a_world_of_walls_and_a_floor():
    semantic_map = load_map(shared_file("knowrob/maps/room73b2.2017-09.owl"))
    assert semantic_map.furniture == []
    (level,) = semantic_map.levels
    (room,) = semantic_map.rooms
    sim = build_simulation(semantic_map, [], start_level=level.name, start_xy_yaw=(room.pose.x, room.pose.y, 0.0),
                           camera=False)
    sim.advance(0.1)
    walls = level_geometry(semantic_map, level.name).walls  # round the room, a doorway cut in one
    assert sim.world.furniture_joints == {} and len(walls) >= 4 and len(sim.world.walls) == len(walls)


def test_eng2_of_2011_builds_and_its_cameras_show_the_floor_the_robot_is_on():
    """Its floors lie side by side at one elevation: the floor the robot is on is told by name, not by height; the one
    car serves the floor whose door it stands at (the others' doors are 60 m away in the map)."""
    semantic_map = load_map(shared_file("knowrob/maps/eng2.2011-08-02.owl.in"))
    seventh = semantic_map.level_by_floor(7)
    assert {round(level.pose.z) for level in semantic_map.levels} == {0}
    sim = build_simulation(semantic_map, [], start_level=seventh.name, start_xy_yaw=(61.4307, 10.5582, 0.0))
    assert sim.render_levels.level == seventh.name
    (car,) = sim.world.cars.values()
    assert len(car.floor_z) == 1
    assert math.isclose(sim.joint_position("z"), seventh.pose.z)


def test_a_flap_door_left_open_stays_where_it_was_left_and_falls_once_released():
    """The TUM kitchen's doors hinged at their bottom edge (its oven's, its dishwasher's), left open half way, where
    their weight pulls hardest: held by their detents (executive/drake/detents.py), none creeps more than the design
    allows (its handle HOLD_DISTANCE in the horizon); released, they fall open (what the detent holds is real)."""
    name = "ias_semantic_map.2014-06.iasIRI.owl"
    semantic_map = _map(name)
    (level,) = semantic_map.levels
    sim = build_simulation(semantic_map, [], start_level=level.name, start_xy_yaw=(*KITCHENS[name], 0.0), camera=False)
    context = sim.plant_context
    flaps = {part: d for part, d in sim.world.detents.items()
             if isinstance(d.joint, RevoluteJoint) and abs(float(d.joint.frame_on_parent().CalcPoseInWorld(context)
                                                                 .rotation().multiply(d.joint.revolute_axis())[2])) < 0.1}
    assert flaps
    halfway = {part: (d.joint.position_upper_limits()[0] + d.joint.position_lower_limits()[0]) / 2
               for part, d in flaps.items()}
    for part, d in flaps.items():
        d.joint.set_angle(context, halfway[part])
    held = 2.0
    sim.advance(held)
    creep = HOLD_DISTANCE * held / sim.settings.plant.detent_horizon
    for part, d in flaps.items():
        hold = sim.world.holds[part]  # where the gripper takes the handle, at a joint value
        moved = hold.tool_pose(d.joint.get_angle(context)).translation() - hold.tool_pose(halfway[part]).translation()
        assert d.holding(context) and 0.0 < np.linalg.norm(moved) < creep, part  # it does pull, within the design
    for d in flaps.values():
        d.release(context)
    sim.advance(0.3)
    assert all(abs(d.joint.get_angle(context) - halfway[part]) > 100 * creep for part, d in flaps.items())
