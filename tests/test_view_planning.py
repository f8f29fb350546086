"""View planning from the head camera's frustum, re-centring on what the border cuts, and the camera
rendering only the robot's floor.

The coverage tests are geometric (the robot's kinematics and the camera's intrinsics, no rendering):
every object of the class centred anywhere on a top must lie whole, clear of the border band, in one
planned image. The others render in the default building: objects between where a fixed spacing of
looks would aim are seen, on a long counter and on a low bench, and an object the border cuts is
looked at again.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pydrake")
from executive.contract.robot import ActionState, ObjectQuery, PlanarPose, Surface  # noqa: E402
from executive.contract.world_spec import WorldObject  # noqa: E402
from knowledge.model import Furniture, Level, MapContents, Place, Pose, Room, Size  # noqa: E402
from knowledge.robot_profile import PR2  # noqa: E402
from knowledge.semantic_map import SemanticMap, TypeHierarchy  # noqa: E402
from executive.drake.object_classes import class_extent  # noqa: E402
from tests.drake_helpers import make_robot, run  # noqa: E402

pytestmark = pytest.mark.drake

# (name, centre x, depth along x, width along y, height): each faced from its south side
PIECES = [("long-counter", 2.0, 3.0, 0.7, 0.9), ("deep-table", 6.0, 1.2, 1.4, 0.74), ("high-shelf", 9.0, 1.2, 0.4, 1.2)]
FURNITURE_Y = 4.0


def furniture_room() -> SemanticMap:
    """One room holding the three pieces, each with a place 0.45 m off its south side, facing it."""
    contents = MapContents(name="furniture-room")
    contents.levels.append(Level("L1", 1, Pose(6.0, 3.0, 0.0), Size(12.0, 6.0, 3.0)))
    contents.rooms.append(Room("room", ("Kitchen",), "1", "L1", Pose(6.0, 3.0, 0.0), Size(12.0, 6.0, 3.0)))
    for name, x, depth, width, height in PIECES:
        contents.furniture.append(Furniture(name, ("Table",), "room", "L1", Pose(x, FURNITURE_Y, height / 2),
                                            Size(depth, width, height)))
        stand = FURNITURE_Y - width / 2 - PR2.place_standoff
        contents.places.append(Place(f"{name}-south", "room", "L1", Pose(x, stand, 0.0, math.pi / 2), in_front_of=name))
    return SemanticMap(contents, TypeHierarchy({}))


def top_of(furniture: Furniture) -> Surface:
    return Surface(furniture.name, (furniture.pose.x, furniture.pose.y, furniture.pose.z + furniture.size.height / 2),
                   (furniture.size.depth, furniture.size.width), furniture.pose.yaw)


@pytest.fixture(scope="module")
def room_robot(tmp_path_factory):
    semantic_map = furniture_room()
    place = semantic_map.places[0]
    robot = make_robot(tmp_path_factory.mktemp("room"), PlanarPose(1, place.pose.x, place.pose.y, place.pose.yaw),
                       semantic_map=semantic_map)
    return semantic_map, robot


def in_image(X_WC, intrinsics, points: np.ndarray, border_px: float, near: float) -> np.ndarray:
    """Per point (last axis xyz): in front of the camera beyond `near`, and projected (pinhole) at least
    `border_px` inside the image."""
    p = (points - X_WC.translation()) @ X_WC.rotation().matrix()  # camera frame: R^T (p - t), row-wise
    z = p[..., 2]
    ahead = z > near
    z = np.where(ahead, z, 1.0)
    u = intrinsics.fx * p[..., 0] / z + intrinsics.cx
    v = intrinsics.fy * p[..., 1] / z + intrinsics.cy
    return (ahead & (u >= border_px) & (u <= intrinsics.width - 1 - border_px)
            & (v >= border_px) & (v <= intrinsics.height - 1 - border_px))


def _outline(centres: np.ndarray, radius: float, height: float, sides: int = 32) -> np.ndarray:
    """Points on the bounding cylinder of objects standing at `centres`: rims of its bottom and top."""
    angles = np.arange(sides) * 2 * math.pi / sides
    rim = np.column_stack([radius * np.cos(angles), radius * np.sin(angles), np.zeros(sides)])
    ring = np.vstack([rim, rim + [0.0, 0.0, height]])
    return centres[:, None, :] + ring[None, :, :]


@pytest.mark.parametrize("piece, object_class", [("long-counter", "Sandwich"), ("deep-table", "Sandwich"),
                                                 ("high-shelf", "Sandwich"), ("high-shelf", "Cup")])
def test_every_object_on_a_top_is_whole_in_some_planned_image(room_robot, piece, object_class):
    """Object centres on a 1.5 cm grid and at random over the top (corners and edges included): each lies,
    its whole bounding cylinder clear of the detector's border band, in one of the planned images (the
    camera poses from the plant's kinematics at the planned torso height), each image steep enough."""
    from executive.drake.camera import SEARCH_CAMERA
    from executive.drake.vision import BORDER_PX, MIN_SHADING
    from executive.drake.view_planning import grid
    from executive.drake.world import set_initial_state

    semantic_map, robot = room_robot
    furniture, place = semantic_map.entity(piece), semantic_map.entity(f"{piece}-south")
    context = robot.sim.plant.CreateDefaultContext()
    set_initial_state(robot.sim.world, context, 0.0, place.pose.x, place.pose.y, place.pose.yaw)
    planner = robot.head.view_planner()
    planner.kinematics.sync(context)
    surface, extent = top_of(furniture), class_extent(object_class)
    plan = planner.plan(surface, extent)
    assert plan.coverage == 1.0 and plan.looks

    kinematics = planner.kinematics
    kinematics.set_torso(plan.torso)
    poses = [kinematics.camera_pose(*kinematics.aim(look)) for look in plan.looks]
    assert all(-X.rotation().matrix()[2, 2] >= MIN_SHADING for X in poses)
    rng = np.random.default_rng(0)
    half = np.array(surface.size) / 2
    random_centres = np.column_stack([surface.centre[0] + rng.uniform(-half[0], half[0], 300),
                                      surface.centre[1] + rng.uniform(-half[1], half[1], 300),
                                      np.full(300, surface.centre[2])])
    centres = np.vstack([grid(surface, 0.015), random_centres])
    outline = _outline(centres, extent.radius, extent.height)
    whole = np.zeros(len(centres), dtype=bool)
    for X in poses:
        todo = np.flatnonzero(~whole)
        # a pixel at index BORDER_PX + 1 or more is outside the band the detector treats as cut
        whole[todo] = in_image(X, SEARCH_CAMERA.intrinsics(), outline[todo], border_px=BORDER_PX + 0.5,
                               near=SEARCH_CAMERA.depth_min).all(axis=1) \
            & (X.translation()[2] > centres[todo, 2] + extent.height)
    assert whole.all(), f"{(~whole).sum()} of {len(centres)} objects are whole in no image, e.g. {centres[~whole][:3]}"


def test_the_torso_is_raised_for_a_high_top_only(room_robot):
    """From the default torso height the search camera on top of the head sees the counter, the table and
    the 1.2 m shelf whole, and the plan keeps the torso there; the same shelf 1.4 m high, a cup on it barely
    below the camera, needs the torso lifted."""
    from executive.drake.world import set_initial_state

    semantic_map, robot = room_robot
    shelf = top_of(semantic_map.entity("high-shelf"))
    tops = {name: (top_of(semantic_map.entity(name)), name) for name, *_ in PIECES}
    tops["higher-shelf"] = (Surface(shelf.name, (*shelf.centre[:2], 1.4), shelf.size, shelf.yaw), "high-shelf")
    heights = {}
    for name, (top, piece) in tops.items():
        place = semantic_map.entity(f"{piece}-south")
        context = robot.sim.plant.CreateDefaultContext()
        set_initial_state(robot.sim.world, context, 0.0, place.pose.x, place.pose.y, place.pose.yaw)
        planner = robot.head.view_planner()
        planner.kinematics.sync(context)
        now = planner.kinematics.torso
        heights[name] = planner.plan(top, class_extent("Cup")).torso - now
    assert heights["long-counter"] == heights["deep-table"] == heights["high-shelf"] == 0.0
    assert heights["higher-shelf"] > 0.0


# --- rendered, in the default building -----------------------------------------------------------------

def _on_top(furniture, offset: tuple[float, float]) -> tuple[float, float, float]:
    """The point `offset` (m along and across the furniture from its middle) on its top."""
    top = top_of(furniture)
    along = furniture.pose.yaw if furniture.size.depth >= furniture.size.width else furniture.pose.yaw + math.pi / 2
    (c, s), (du, dv) = (math.cos(along), math.sin(along)), offset
    return (top.centre[0] + c * du - s * dv, top.centre[1] + s * du + c * dv, top.centre[2])


def _robot_at(tmp_path, furniture_name: str, objects: list[WorldObject]):
    """The robot at the furniture's place in the default building, with `objects` in the world."""
    from knowledge.maps import load_map

    semantic_map = load_map(None)
    furniture = semantic_map.entity(furniture_name)
    place = next(p for p in semantic_map.places if p.in_front_of == furniture_name)
    floor = semantic_map.level(place.level).floor_number
    robot = make_robot(tmp_path, PlanarPose(floor, place.pose.x, place.pose.y, place.pose.yaw), objects, semantic_map)
    return robot, furniture


def _perceive(robot, furniture, query: ObjectQuery):
    update = run(robot.perceive(top_of(furniture), query), max_slices=2000)
    assert update.state is ActionState.SUCCEEDED, update.message
    return update.result


def _seen_at_each(tmp_path, furniture_name: str, offsets: list[tuple[float, float]], object_class: str) -> list[bool]:
    """One object of the class, moved to each offset in turn (the robot at the place): is it detected there?
    One at a time, since a search stops at the first object it finds."""
    from pydrake.math import RigidTransform, RotationMatrix

    robot, furniture = _robot_at(tmp_path, furniture_name, [
        WorldObject("object", object_class, (0.0, 0.0, 0.0), 0.0, "orbit" if object_class == "Cup" else None)])
    sim, body = robot.sim, robot.sim.world.objects["object"]
    seen = []
    for k, offset in enumerate(offsets):
        position = _on_top(furniture, offset)
        sim.plant.SetFreeBodyPose(sim.plant_context, body, RigidTransform(RotationMatrix.MakeZRotation(0.4 * k), position))
        result = _perceive(robot, furniture, ObjectQuery(object_class))
        seen.append(any(math.dist(d.position[:2], position[:2]) < 0.03 for d in result.detections))
        assert len(result.detections) <= 1  # one detection of the object, however many images showed it
        assert all(view.image_path.is_file() for view in result.views)
    return seen


def test_sandwiches_between_fixed_look_points_on_the_restaurant_counter_are_seen(tmp_path):
    """0.3 and 0.5 m along the 3 m counter from its middle: where looks a metre apart cut them."""
    offsets = [(0.5, 0.0), (0.3, 0.0), (-0.3, 0.0)]
    assert _seen_at_each(tmp_path, "f1-restaurant-counter", offsets, "Sandwich") == [True] * len(offsets)


@pytest.mark.parametrize("object_class, offsets", [
    ("Cup", [(-0.7, 0.0), (0.0, 0.12), (0.0, -0.12), (0.65, 0.1)]), ("Sandwich", [(-0.65, 0.0), (0.0, 0.05), (0.6, -0.05)])])
def test_objects_on_the_low_locker_room_bench_are_seen(tmp_path, object_class, offsets):
    """The 0.45 m bench, right below the head: objects in its middle, near its front and back edges, and
    near its ends."""
    assert _seen_at_each(tmp_path, "f1-locker-room-bench", offsets, object_class) == [True] * len(offsets)


def test_the_search_of_a_top_stops_at_the_object_it_finds(tmp_path):
    """Sandwiches at both ends of the 3 m counter: the sweep of the head starts at one end, finds the sandwich
    there and stops, saying so; the other end is never looked at."""
    from knowledge.maps import load_map

    counter = load_map(None).entity("f1-restaurant-counter")
    ends = [WorldObject(f"sandwich-{k}", "Sandwich", _on_top(counter, (u, 0.0)), 0.0) for k, u in enumerate((-1.3, 1.3))]
    robot, counter = _robot_at(tmp_path, "f1-restaurant-counter", ends)
    planned = robot.head.view_planner().plan(top_of(counter), class_extent("Sandwich"))
    result = _perceive(robot, counter, ObjectQuery("Sandwich"))
    assert len(result.detections) == 1 and not result.complete
    assert len(result.views) < len(planned.looks)


def test_a_cup_the_image_border_cuts_is_looked_at_again_and_seen(tmp_path):
    """Aimed beside a cup so that the image's left border cuts it: that image detects nothing, the robot
    looks again centred on the region the border cut, and detects the cup there."""
    from executive.drake.camera import SEARCH_CAMERA
    from tests.small_building import TABLE_TOP

    cup = WorldObject("cup", "Cup", (3.0, 6.6, TABLE_TOP), 0.0, "orbit")
    robot = make_robot(tmp_path, PlanarPose(1, 3.0, 5.75, math.pi / 2), [cup])
    centre = np.array(cup.position) + [0.0, 0.0, 0.06]
    kinematics, K = robot.head.kinematics(), SEARCH_CAMERA.intrinsics().K

    def column(aim) -> float:  # where the cup's centre lands in the image aimed at `aim`
        p = kinematics.camera_pose(*kinematics.aim(aim)).inverse() @ centre
        return float(K[0, 0] * p[0] / p[2] + K[0, 2])

    # Aim to the cup's right (the robot faces +y), just so far that its centre lands on the left border.
    aside = min((tuple(centre + [d, 0.0, 0.0]) for d in np.linspace(0.0, 0.8, 161)), key=lambda a: abs(column(a)))
    update = run(robot.perceive(aside, ObjectQuery("Cup")))
    assert update.state is ActionState.SUCCEEDED, update.message
    first, *again = update.result.views
    assert first.detections == () and len(again) == 1
    (seen,) = update.result.detections
    assert math.dist(seen.position[:2], cup.position[:2]) < 0.02 and seen.image_path == again[0].image_path


def test_a_logo_within_reading_distance_takes_one_narrow_image_and_the_wide_one_only_where_that_shows_no_cup(tmp_path):
    """Asked for a cup's logo at a point 0.85 m ahead, within the narrow camera's reading distance, the robot
    takes one image, with the narrow camera, which finds the cup and reads its logo. Asked at a point 0.36 m
    beside the cup, which puts it wholly outside the narrow image and whole inside the wide one, the narrow
    image shows nothing, the search camera finds the cup and a narrow look at it reads the logo."""
    from executive.drake.camera import NARROW_CAMERA, SEARCH_CAMERA
    from executive.contract.robot import NARROW, SEARCH
    from tests.small_building import TABLE_TOP

    cup = WorldObject("cup", "Cup", (3.0, 6.6, TABLE_TOP), 0.0, "orbit")
    robot = make_robot(tmp_path, PlanarPose(1, 3.0, 5.75, math.pi / 2), [cup])
    query = ObjectQuery("Cup", "orbit")
    at_cup = run(robot.perceive((3.0, 6.6, TABLE_TOP + 0.06), query)).result
    assert [view.camera for view in at_cup.views] == [NARROW] and [d.logo for d in at_cup.detections] == ["orbit"]

    aside = (3.0 - 0.36, 6.45, TABLE_TOP + 0.06)
    centre = np.array(cup.position) + [0.0, 0.0, 0.06]
    for camera, spec, inside in ((NARROW, NARROW_CAMERA, False), (SEARCH, SEARCH_CAMERA, True)):
        kinematics, K = robot.head.kinematics(camera), spec.intrinsics().K
        p = kinematics.camera_pose(*kinematics.aim(aside)).inverse() @ centre
        column, radius = K[0, 0] * p[0] / p[2] + K[0, 2], K[0, 0] * class_extent("Cup").radius / p[2]
        assert (column + radius < spec.width) if inside else (column - radius > spec.width)
    beside = run(robot.perceive(aside, query)).result
    assert [(view.camera, len(view.detections)) for view in beside.views] == [(NARROW, 0), (SEARCH, 1), (NARROW, 1)]
    (seen,) = beside.detections
    assert seen.logo == "orbit" and math.dist(seen.position[:2], cup.position[:2]) < 0.02


def test_the_camera_renders_the_robots_floor_only_and_sees_what_it_saw_with_every_floor(tmp_path):
    """On floor 1 the render copy holds floor 1's slabs, walls and furniture and the slabs above, nothing else
    of the building; with floor 2's geometry added the image is the same, pixel for pixel."""
    from pydrake.geometry import Role

    from executive.drake.camera import capture

    robot = make_robot(tmp_path, PlanarPose(1, 3.0, 5.75, math.pi / 2))
    sim, levels = robot.sim, robot.sim.render_levels
    assert run(robot.perceive((3.0, 6.6, 0.8), ObjectQuery("Cup"))).state is ActionState.SUCCEEDED
    scene_graph = levels.scene_graph
    context = scene_graph.GetMyMutableContextFromRoot(sim.simulator.get_mutable_context())
    inspector = scene_graph.get_query_output_port().Eval(context).inspector()
    rendered = {inspector.GetName(g) for g in inspector.GetAllGeometryIds(Role.kPerception)}
    assert {n for n in rendered if n.startswith("Level1/")} == {inspector.GetName(g) for g in levels.geometry["Level1"]}
    assert {n for n in rendered if n.startswith("Level2/")} == {inspector.GetName(g) for g in levels.ceiling["Level1"]}
    assert levels.ceiling["Level1"] and all("/slab" in n for n in rendered if n.startswith("Level2/"))

    floor_only = capture(sim.search_camera, sim.context)
    hidden = [g for g in levels.geometry["Level2"] if g not in levels.shown]
    for g in hidden:
        scene_graph.AssignRole(context, levels.source_id, g, scene_graph.model_inspector().GetPerceptionProperties(g))
    every_floor = capture(sim.search_camera, sim.context)
    assert np.array_equal(floor_only.rgb, every_floor.rgb) and np.array_equal(floor_only.depth, every_floor.depth)
