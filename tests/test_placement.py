"""The sweep's sampling rule (knowledge/placement.py): which tops count, which points of them the arm reaches
from where the robot can stand, uniform and reproducible draws; and the rule checked against Drake's grasp IK."""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from knowledge.building_geometry import level_geometry, obstacles_near
from knowledge.places import clear_floor, is_support
from knowledge.maps import load_map
from knowledge.model import Furniture, Level, MapContents, Place, Pose, Room, Size
from knowledge.owl_store import project_hierarchy
from knowledge.placement import (EDGE_INSET, TOP_HEIGHTS, Outline, PlacementError, PlacementSampler, draw_sample,
                                 ShelfSurface, max_step_back, sample_generator, support_surfaces,
                                 torso_and_reach)
from knowledge.relations import box_within, boxes_overlap
from knowledge.robot_profile import PR2
from knowledge.semantic_map import SemanticMap

CUP_GRASP = 0.065  # a cup's middle above its bottom (the registry's Cup grasp, executive/drake/object_classes.py, checked below)
APPROACH = 0.10  # the grasp's straight approach (executive.drake.grasp_planner.GraspSettings().pregrasp_offset)


def one_room(*pieces: tuple[str, str, tuple[float, float], tuple[float, float, float], float]) -> SemanticMap:
    """A 10 x 6 m room centred at (5, 3) on floor 1, holding `pieces` (name, class, centre, size, yaw in degrees)."""
    room = Room("room", ("OfficeRoom",), None, "L1", Pose(5.0, 3.0, 1.5), Size(10.0, 6.0, 3.0))
    furniture = [Furniture(name, (cls,), "room", "L1", Pose(x, y, size[2] / 2, math.radians(yaw)), Size(*size))
                 for name, cls, (x, y), size, yaw in pieces]
    contents = MapContents("one room", levels=[Level("L1", 1, Pose(5.0, 3.0, 0.0), Size(10.0, 6.0, 3.0))],
                           rooms=[room], furniture=furniture,
                           places=[Place("middle", "room", "L1", Pose(5.0, 3.0, 0.0))])
    return SemanticMap(contents, project_hierarchy())


@pytest.fixture(scope="module")
def kestrel() -> SemanticMap:
    return load_map()


def test_support_furniture_is_chosen_by_class_and_top_height(kestrel):
    names = {s.furniture.name for s in support_surfaces(kestrel, CUP_GRASP, APPROACH)}
    assert {"f1-restaurant-counter", "f2-office-michael-desk", "f1-locker-room-bench", "f1-corridor-shelf"} <= names
    assert "f1-restaurant-fridge" not in names  # a Refrigerator holds things inside, not on top
    assert "f1-storage-shelf-1" not in names and "f1-lockers" not in names  # tops 1.8 and 1.9 m high
    for piece in kestrel.furniture:
        top = piece.pose.z + piece.size.height / 2 - kestrel.level(piece.level).pose.z
        if piece.name in names:
            assert is_support(piece, kestrel.hierarchy) and TOP_HEIGHTS[0] <= top <= TOP_HEIGHTS[1]


def test_torso_brings_the_shoulder_to_the_grasp_height_within_its_travel():
    torso, reach = torso_and_reach(0.74, CUP_GRASP, APPROACH)
    assert PR2.arm.shoulder_height + torso == pytest.approx(0.74 + CUP_GRASP)
    assert reach.high == pytest.approx(PR2.arm.reach)  # no height left to make up: the whole reach is horizontal
    assert reach.low == pytest.approx(PR2.arm.folded_reach + APPROACH)
    torso, reach = torso_and_reach(1.25, CUP_GRASP, APPROACH)  # above what the torso makes up
    assert torso == PR2.arm.torso_travel[1]
    dz = 1.25 + CUP_GRASP - PR2.arm.shoulder_height - torso
    assert reach.high == pytest.approx(math.sqrt(PR2.arm.reach ** 2 - dz ** 2))


def test_a_deep_table_is_reached_only_as_deep_as_the_arm():
    # 2.0 m deep along y, its north side against the room's wall and cupboards close against its east and
    # west sides: the robot stands only at the south face.
    semantic_map = one_room(("table", "Table-PieceOfFurniture", (5.0, 5.0), (1.0, 2.0, 0.74), 0.0),
                            ("west", "Cupboard", (4.2, 5.0), (0.6, 2.0, 1.9), 0.0),
                            ("east", "Cupboard", (5.8, 5.0), (0.6, 2.0, 1.9), 0.0))
    surfaces = support_surfaces(semantic_map, CUP_GRASP, APPROACH)
    assert [s.furniture.name for s in surfaces] == ["table"]  # cupboard tops (1.9 m) are out
    surface = surfaces[0]
    assert {track.normal for track in surface.tracks} == {(0.0, -1.0)}
    shoulder_to_face = PR2.place_standoff - PR2.arm.shoulder_xy[0]
    deepest = surface.reach.high - shoulder_to_face  # straight ahead of a shoulder
    south_face = 4.0 - 5.0  # from the table's centre
    assert surface.admits(0.0, south_face + deepest - 0.01)
    assert not surface.admits(0.0, south_face + deepest + 0.01)
    assert not surface.admits(0.0, 0.9)
    near = surface.stance_for(0.0, south_face + EDGE_INSET)  # nearer than the folded arm grasps: step back
    assert near is not None and 4.0 - near.y > PR2.place_standoff


def test_free_stances_match_a_brute_force_scan_of_the_loaders_check():
    """The exact intervals of free stances agree with testing the loader's free floor at 1 mm steps, with
    an obstacle turned by an odd angle and the room's walls limiting the face (the room's box, and the walls' half
    that stands inside it)."""
    semantic_map = one_room(("table", "Table-PieceOfFurniture", (2.0, 1.6), (0.8, 2.4, 0.74), 0.0),
                            ("bin", "TrashContainer", (1.2, 2.4), (0.5, 0.5, 0.8), 30.0),
                            ("stool", "Chair-PieceOfFurniture", (3.0, 2.2), (0.4, 0.4, 0.45), 0.0))
    surface = support_surfaces(semantic_map, CUP_GRASP, APPROACH)[0]
    room, table = semantic_map.rooms[0], semantic_map.entity("table")
    others = [f for f in semantic_map.furniture if f is not table]
    walls = [wall.footprint() for wall in level_geometry(semantic_map, table.level).walls]  # their half in the room
    for outward, middle, span in (((1.0, 0.0), (2.4, 1.6), 1.2), ((-1.0, 0.0), (1.6, 1.6), 1.2)):
        along = np.array((-outward[1], outward[0]))
        free = []
        for offset in np.arange(-span, span + 1e-9, 0.002):
            face = tuple(np.array(middle) + along * offset)
            box = clear_floor(face, outward)
            free.append(box_within(*box, room.pose, room.size)
                        and not any(boxes_overlap(*box, f.pose, f.size) for f in others)
                        and not any(boxes_overlap(*box, Pose(*w.centre, 0.0), Size(*w.size, 0.0)) for w in walls))
        tracks = [t for t in surface.tracks if t.normal == outward and t.arm == "r"]
        covered = []
        for offset in np.arange(-span, span + 1e-9, 0.002):
            base = np.array(middle) + np.array(outward) * PR2.place_standoff + along * offset
            covered.append(any(_on_segment(base, t.base_start, t.base_end) for t in tracks))
        mismatches = sum(a != b for a, b in zip(free, covered))
        assert mismatches <= 6, f"face {outward}: {mismatches} offsets disagree"  # the scan's 2 mm steps at the ends
        assert not all(free) and any(free)  # the scan tests something on both faces


def _on_segment(point: np.ndarray, start: tuple[float, float], end: tuple[float, float]) -> bool:
    a, b = np.array(start), np.array(end)
    span = b - a
    t = 0.0 if not span.any() else float(np.clip((point - a) @ span / (span @ span), 0.0, 1.0))
    return bool(np.linalg.norm(a + t * span - point) < 1e-6)


def test_every_sample_lies_on_an_admissible_point(kestrel):
    sampler = PlacementSampler(kestrel, CUP_GRASP, APPROACH)
    for index in range(300):
        draw = draw_sample(sampler, kestrel.places, 3, index)
        for point in (draw.object, draw.delivery):
            piece = kestrel.entity(point.furniture)
            assert is_support(piece, kestrel.hierarchy)
            dx, dy = point.at
            assert abs(dx) <= piece.size.depth / 2 - EDGE_INSET and abs(dy) <= piece.size.width / 2 - EDGE_INSET
            assert point.position[2] == pytest.approx(piece.pose.z + piece.size.height / 2)
            stance = sampler.surface(point.furniture).stance_for(dx, dy)
            assert stance is not None
            shoulder = (stance.x + math.cos(stance.yaw) * PR2.arm.shoulder_xy[0]
                        - math.sin(stance.yaw) * PR2.arm.shoulder_xy[1] * (1 if stance.arm == "r" else -1),
                        stance.y + math.sin(stance.yaw) * PR2.arm.shoulder_xy[0]
                        + math.cos(stance.yaw) * PR2.arm.shoulder_xy[1] * (1 if stance.arm == "r" else -1))
            reach = sampler.surface(point.furniture).reach
            distance = math.hypot(point.position[0] - shoulder[0], point.position[1] - shoulder[1])
            assert reach.low - 1e-6 <= distance <= reach.high + 1e-6
            _assert_on_free_floor(kestrel, piece, stance)
        assert draw.start in kestrel.places


@pytest.mark.parametrize("building", ["wren_cottage", "heron_institute", None])
def test_an_object_s_outline_never_reaches_into_a_wall(kestrel, building):
    """A shelf at its room's edge reaches half a wall's thickness into the wall the building derives there:
    an object drawn on that strip stood in the wall, and the simulation tilted it (Wren Cottage, seed 0,
    sample 55: a sandwich 1 cm from the study's west wall, never detected). With the object's radius, every
    draw keeps its outline clear of every wall, and the study shelf's strip by the wall is never drawn."""
    from pathlib import Path

    semantic_map = kestrel if building is None else load_map(Path("scenarios/buildings") / f"{building}.yaml")
    radius = 0.07  # about a sandwich's
    sampler = PlacementSampler(semantic_map, CUP_GRASP, APPROACH, outline=Outline(radius))
    walls = {level.name: [w.footprint() for w in level_geometry(semantic_map, level.name).walls]
             for level in semantic_map.levels}
    for index in range(300):
        point = sampler.draw(sample_generator(0, index))
        level = semantic_map.entity(point.furniture).level
        assert min(w.distance_to(*point.position[:2]) for w in walls[level]) >= radius - 1e-6, point
    if building == "wren_cottage":
        shelf = sampler.surface("study-shelf")  # its back (x 0.0) in the west wall (x -0.05 .. 0.05)
        back = -shelf.furniture.size.depth / 2 + EDGE_INSET  # the inset top's back edge, 1 cm from the wall
        assert not shelf.admits(back, 0.0) and not shelf.admits(back + radius - 0.02, 0.0)


def test_an_outline_turned_by_its_yaw_is_on_the_top_or_not():
    tray = Outline(0.186, ((0.15, 0.11), (-0.15, 0.11), (-0.15, -0.11), (0.15, -0.11)))
    assert tray.on_top(0.0, 0.0, 0.0, 0.16, 0.12)  # 0.30 x 0.22 m on a 0.32 x 0.24 m top
    assert not tray.on_top(0.0, 0.0, math.pi / 2, 0.16, 0.12)  # turned, its length sticks out across
    assert tray.on_top(0.0, 0.0, math.pi, 0.16, 0.12)
    assert not tray.on_top(0.02, 0.0, 0.0, 0.16, 0.12)
    kettle = Outline(0.115)  # round: the circle of its radius (the spout swept about the body)
    assert kettle.on_top(0.045, 0.0, 1.0, 0.16, 0.12) and not kettle.on_top(0.05, 0.0, 1.0, 0.16, 0.12)


@pytest.mark.parametrize("outline", [Outline(0.115), Outline(0.186, ((0.15, 0.11), (-0.15, 0.11), (-0.15, -0.11),
                                                                        (0.15, -0.11)))], ids=["kettle", "tray"])
def test_an_object_s_outline_at_its_yaw_stands_on_the_top_and_only_overhanging_draws_change(kestrel, outline):
    """The pose 5 cm in from the edges let a kettle's body overhang a table's edge by 0.5 cm (the Kettle
    sweep's sample 10, 8 cm in): over 740 s simulated it crept off and the physics diverged. Every draw now
    has the outline, at the drawn yaw, on the top; a draw whose outline fitted anyway is the one drawn before
    (the yaw comes after the point), so a sweep changes only in the samples that overhung."""
    with_outline = PlacementSampler(kestrel, CUP_GRASP, APPROACH, outline=Outline(outline.radius, outline.corners))
    without = PlacementSampler(kestrel, CUP_GRASP, APPROACH, outline=Outline(outline.radius, ((0.0, 0.0),)))
    changed = 0
    for index in range(200):
        point, before = (s.draw(sample_generator(0, index)) for s in (with_outline, without))
        surface = with_outline.surface(point.furniture)
        assert surface.holds(*point.at, point.yaw), point
        if surface.holds(*before.at, before.yaw) if before.furniture == point.furniture else \
                with_outline.surface(before.furniture).holds(*before.at, before.yaw):
            assert point == before
        else:
            changed += 1
    assert 0 < changed < 200


def _assert_on_free_floor(semantic_map: SemanticMap, piece: Furniture, stance) -> None:
    """The base's outline (with its margin) stands inside the piece's room and off all furniture."""
    room = semantic_map.entity(piece.room)
    side = PR2.stand_clearance
    outline = (Pose(stance.x, stance.y, 0.0, stance.yaw), Size(side, side, 1.0))
    assert box_within(*outline, room.pose, room.size)
    assert not any(boxes_overlap(*outline, f.pose, f.size) for f in semantic_map.furniture if f.level == piece.level)


def test_samples_are_reproducible_per_index_whatever_the_order(kestrel):
    sampler = PlacementSampler(kestrel, CUP_GRASP, APPROACH)
    forward = [draw_sample(sampler, kestrel.places, 11, k) for k in range(12)]
    backward = [draw_sample(sampler, kestrel.places, 11, k) for k in reversed(range(12))][::-1]
    assert forward == backward
    assert draw_sample(sampler, kestrel.places, 11, 7) == forward[7]
    assert draw_sample(sampler, kestrel.places, 12, 7) != forward[7]
    assert len({d.object.position for d in forward}) == 12


def test_sampling_is_uniform_by_area_over_the_admissible_points():
    """Two free-standing tables of different sizes and a desk whose far part nobody reaches: the share of
    draws on each top follows its admissible area, and draws spread evenly over a top."""
    semantic_map = one_room(("small", "Table-PieceOfFurniture", (2.0, 3.0), (0.6, 0.6, 0.74), 0.0),
                            ("large", "Table-PieceOfFurniture", (5.0, 3.0), (1.2, 1.0, 0.74), 0.0),
                            ("deep", "Desk", (8.5, 4.5), (1.6, 3.0, 0.74), 0.0))  # its north and east sides at walls
    sampler = PlacementSampler(semantic_map, CUP_GRASP, APPROACH)
    areas = {}
    for surface in sampler.surfaces:  # admissible area by a fine grid, independently of the sampler
        hx, hy = surface.half_extents
        xs, ys = np.linspace(-hx, hx, 80), np.linspace(-hy, hy, 80)
        areas[surface.furniture.name] = surface.inset_area * np.mean([surface.admits(x, y) for x in xs for y in ys])
    assert areas["deep"] < 0.9 * sampler.surface("deep").inset_area  # the rule cuts it
    rng = sample_generator(5, 0)
    draws = [sampler.draw(rng) for _ in range(6000)]
    total = sum(areas.values())
    for name, area in areas.items():
        share = sum(d.furniture == name for d in draws) / len(draws)
        expected = area / total
        assert share == pytest.approx(expected, abs=4 * math.sqrt(expected * (1 - expected) / len(draws)))
    large = [d.at for d in draws if d.furniture == "large"]
    quadrants = np.histogram2d([a[0] for a in large], [a[1] for a in large], bins=2)[0].ravel() / len(large)
    assert quadrants == pytest.approx(np.full(4, 0.25), abs=4 * math.sqrt(0.25 * 0.75 / len(large)))
    assert all(sampler.surface("deep").admits(*d.at) for d in draws if d.furniture == "deep")


def test_a_building_without_a_reachable_top_is_refused():
    fridge_only = one_room(("fridge", "Refrigerator", (5.0, 3.0), (0.7, 0.7, 1.8), 0.0),
                           ("high shelf", "ShelfInABuilding", (2.0, 3.0), (0.4, 1.2, 1.8), 0.0))
    with pytest.raises(PlacementError, match="no support furniture"):
        PlacementSampler(fridge_only, CUP_GRASP, APPROACH)


def test_stepping_back_stays_on_the_free_floor_the_loader_checked():
    assert max_step_back() > 0
    assert PR2.place_standoff + max_step_back() + PR2.footprint.length / 2 + PR2.footprint.margin == \
        pytest.approx(PR2.place_clear_floor)


@pytest.mark.drake
@pytest.mark.parametrize("object_class,from_above", [
    # a 5 cm sandwich held at its middle, 2.5 cm above the top, put the 5 cm palm into the top: the IK then found
    # a grasp only for some tilted approaches (about 2 points in 3); held at the lowest side grasp, always
    ("Cup", None), ("Sandwich", None),
    ("Sandwich", True), ("DrinkingMug", None), ("Bowl-Eating", None), ("Kettle", None), ("Tray", None)])
def test_the_rule_agrees_with_the_grasp_ik(kestrel, object_class, from_above):
    """From the stance the rule gives, Drake's grasp IK (with the map's furniture and walls as obstacles, as
    the robot plans, and either arm, the rule's first, as the robot tries them) finds a grasp of the class's
    kind at every sampled point (by a wall at a counter's end the rule's arm may bend its elbow into the wall). The IK restarts from random postures, so
    a point it misses is tried once more with a planner seeded differently before it counts against the rule."""
    from executive.drake.grasp_planner import GraspPlanner, GraspSettings
    from executive.drake.arm import OBSTACLE_RADIUS
    from executive.drake.object_classes import (FLAT_GRASP_HEIGHT, SIDE_GRASP_CLEARANCE, TOP, Grasp,
                                                object_class as registry_entry)

    assert GraspSettings().pregrasp_offset == APPROACH and registry_entry("Cup").grasp.height == CUP_GRASP
    assert GraspSettings().clearance == SIDE_GRASP_CLEARANCE
    grasp = registry_entry(object_class).grasp
    if from_above:  # a flat object held from above, as low as the fingertips allow
        grasp = Grasp(TOP, FLAT_GRASP_HEIGHT, grasp.held_radius)
    sampler = PlacementSampler(kestrel, grasp.height, APPROACH, from_above=grasp.kind == TOP)
    planners = [GraspPlanner(seed=0), GraspPlanner(seed=1)]
    for index in range(40):
        point = sampler.draw(sample_generator(1, index))
        stance = sampler.surface(point.furniture).stance_for(*point.at)
        level = kestrel.level(kestrel.entity(point.furniture).level)
        target = (point.position[0], point.position[1], point.position[2] + grasp.height)
        obstacles = obstacles_near(kestrel, level.name, target[0], target[1], OBSTACLE_RADIUS,
                                   level_geometry(kestrel, level.name).walls)  # as the robot plans
        arms = (stance.arm, "l" if stance.arm == "r" else "r")  # the robot tries both, the rule's first
        results = (planner.plan((stance.x, stance.y, level.pose.z, stance.yaw), stance.torso, target, obstacles,
                                arm=arm, kind=grasp.kind) for arm in arms for planner in planners)
        assert any(result.plan is not None for result in results), f"no grasp of {point} from {stance}"


def test_a_top_another_piece_stands_on_is_sampled_only_off_that_piece():
    """A box standing on a table takes its part of the top: no point under it is admissible (an object drawn there
    would stand inside the box)."""
    table = ("table", "Table-PieceOfFurniture", (5.0, 3.0), (0.8, 1.6, 0.74), 0.0)
    semantic_map = one_room(table)
    box = Furniture("box", ("Box-Container",), "room", "L1", Pose(5.0, 2.6, 0.74 + 0.15), Size(0.8, 0.8, 0.3))
    semantic_map = SemanticMap(replace(semantic_map.contents, furniture=[*semantic_map.contents.furniture, box]),
                               semantic_map.hierarchy)
    (surface,) = support_surfaces(semantic_map, CUP_GRASP, APPROACH, outline=Outline(0.05))
    under, beside = surface.stance_for(0.0, -0.3), surface.stance_for(0.0, 0.3)  # y 2.7 under the box, 3.3 free
    assert under is None and beside is not None
    covering = Furniture("lid", ("Box-Container",), "room", "L1", Pose(5.0, 3.0, 0.76), Size(0.8, 1.6, 0.04))
    covered = SemanticMap(replace(semantic_map.contents, furniture=[*one_room(table).contents.furniture, covering]),
                          semantic_map.hierarchy)
    assert support_surfaces(covered, CUP_GRASP, APPROACH) == []  # covered whole: no support surface


@pytest.mark.shared_data
def test_the_public_kitchens_tops_that_others_cover_are_no_support_surfaces():
    """TUM's cupboard8 carries drawer0; the IAI island and sink block carry their counter tops."""
    from conftest import shared_file

    tum = load_map(shared_file("knowrob/maps/ias_semantic_map.2014-06.iasIRI.owl"))
    assert {s.furniture.name for s in support_surfaces(tum, CUP_GRASP, APPROACH)} == {"cupboard7", "cupboard9"}
    iai = load_map(shared_file("knowrob/maps/iai_room_v1.2020.owl"))
    assert {s.furniture.name for s in support_surfaces(iai, CUP_GRASP, APPROACH)} == \
        {"pancake_table", "kitchen_island_counter_top", "kitchen_sink_block_counter_top"}


CONTAINER_KITCHEN = Path(__file__).resolve().parent / "data" / "container_kitchen.yaml"
CUP_HEIGHT = 0.13  # the cup model's height (executive/drake/object_models.py CUP)


@pytest.fixture(scope="module")
def container_kitchen() -> SemanticMap:
    return load_map(CONTAINER_KITCHEN)


def test_objects_are_drawn_inside_containers_on_shelves_the_arm_reaches_from_where_each_is_opened(container_kitchen):
    sampler = PlacementSampler(container_kitchen, CUP_GRASP, APPROACH, insides=True, height=CUP_HEIGHT,
                               outline=Outline(0.05))
    shelves = [s for s in sampler.object_surfaces if isinstance(s, ShelfSurface)]
    assert shelves and all(s.inside.places for s in shelves)
    assert all(s.shelf.size.height >= max(CUP_HEIGHT, CUP_GRASP + PR2.arm.palm_height / 2) for s in shelves)
    draws = [draw_sample(sampler, container_kitchen.places, 0, k) for k in range(200)]
    inside = [d.object for d in draws if d.object.inside is not None]
    assert inside and len(inside) < len(draws)  # tops and shelves, uniformly by area
    assert all(d.delivery.inside is None for d in draws)  # deliveries go on tops
    insides = {i.name: i for i in container_kitchen.insides}
    for point in inside:
        held = insides[point.inside]
        shelf = held.shelves[point.shelf]
        assert abs(point.at[0]) + 0.05 <= shelf.size.depth / 2 + 1e-9 and abs(point.at[1]) + 0.05 <= shelf.size.width / 2 + 1e-9
        assert point.position[2] == pytest.approx(shelf.pose.z)
        level = container_kitchen.level(held.level)
        _, reach = torso_and_reach(shelf.pose.z - level.pose.z, CUP_GRASP, APPROACH)
        surface = next(s for s in shelves if s.inside.name == held.name and s.shelf.index == shelf.index)
        where = np.array(point.position[:2]) + surface.opening.carried  # where the open part holds it
        assert min(math.hypot(*(where - shoulder)) for shoulder in surface.shoulders) <= reach.high + 1e-9
    # a shelf too low for the object and the hand holding it is never drawn
    tall = PlacementSampler(container_kitchen, CUP_GRASP, APPROACH, insides=True, height=2.0)
    assert not any(isinstance(s, ShelfSurface) for s in tall.object_surfaces)


def test_without_insides_the_draws_are_those_of_the_tops_alone(container_kitchen, kestrel):
    for semantic_map in (container_kitchen, kestrel):
        tops = PlacementSampler(semantic_map, CUP_GRASP, APPROACH)
        assert tops.object_surfaces == tops.surfaces
        assert [draw_sample(tops, semantic_map.places, 5, k) for k in range(10)] == \
            [draw_sample(PlacementSampler(semantic_map, CUP_GRASP, APPROACH), semantic_map.places, 5, k)
             for k in range(10)]
    # a building without containers draws the same samples whether insides are asked for or not
    annex = load_map(Path(__file__).resolve().parent / "data" / "heron_annex.yaml")
    assert not annex.insides
    with_insides = PlacementSampler(annex, CUP_GRASP, APPROACH, insides=True, height=CUP_HEIGHT)
    assert [draw_sample(with_insides, annex.places, 5, k) for k in range(10)] == \
        [draw_sample(PlacementSampler(annex, CUP_GRASP, APPROACH), annex.places, 5, k) for k in range(10)]


@pytest.fixture(scope="module")
def tum_shelves() -> dict[str, ShelfSurface]:
    """The TUM kitchen's shelves inside containers, for a cup (its outline: the mug's handle swept, 6 cm)."""
    from conftest import shared_file

    tum = load_map(shared_file("knowrob/maps/ias_semantic_map.2014-06.iasIRI.owl"))
    sampler = PlacementSampler(tum, CUP_GRASP, APPROACH, insides=True, height=CUP_HEIGHT, outline=Outline(0.06))
    return {s.inside.name: s for s in sampler.object_surfaces if isinstance(s, ShelfSurface)}


def _admitted(surface: ShelfSurface, inset: float = EDGE_INSET, count: int = 600) -> np.ndarray:
    hx, hy = surface.half_extents
    points = np.random.default_rng(3).uniform([-hx + inset, -hy + inset], [hx - inset, hy - inset], size=(count, 2))
    return np.array([surface.admits(*p) for p in points]), points


@pytest.mark.shared_data
def test_a_drawer_is_drawn_in_only_as_deep_as_its_travel_brings_it_out(tum_shelves):
    """drawer2 meets drawer1's handle 8.2 cm out: the camera sees, and the hand takes, only that strip of its tray,
    narrower than a cup with the edge inset, so nothing is drawn in it (on main 15 % of its tray was, and samples 09
    and 27 of the sweep were never seen); drawer3 and drawer0 come out whole, reached wherever the tray stands out."""
    admitted, _ = _admitted(tum_shelves["drawer2-inside"])
    assert not admitted.any()
    for name in ("drawer3-inside", "drawer0-inside"):
        assert _admitted(tum_shelves[name])[0].mean() > 0.9


@pytest.mark.shared_data
def test_behind_a_door_the_hand_goes_in_through_the_opening_from_a_stance_clear_of_the_open_door(tum_shelves):
    """The wall cupboard5's door7: a point 0.17 m to the side of its middle is within the stretched arm of the
    shoulder at the place to open it from (beside the cupboard, out of the door's arc), which main's rule took, with
    the door closed, for reached; the hand's straight way there passes the carcass's side board, and no stance clear
    of the open door has one through the opening. Every point drawn has one."""
    surface = tum_shelves["door7-inside"]
    assert not surface.admits(0.004, 0.166)
    place = surface.inside.places[0].pose
    (sx, sy), c, s = PR2.arm.shoulder_xy, math.cos(place.yaw), math.sin(place.yaw)
    x, y = surface.to_building(0.004, 0.166)
    assert min(math.hypot(x - place.x - c * sx + s * sign * sy, y - place.y - s * sx - c * sign * sy)
               for sign in (1.0, -1.0)) < surface.reach.high  # main's rule: reached
    admitted, points = _admitted(surface)
    assert admitted.any()
    for dx, dy in points[admitted]:
        target = np.array(surface.to_building(dx, dy))
        assert surface.opening.passes(surface.shoulders, target, 0.06).any()


def test_every_stance_to_a_top_is_one_the_robot_can_stand_at(kestrel):
    """The sweep's delivery stands where no place faces the top (executive.batch.sweep.delivery_stand) are these
    stances, and a scenario refuses a stand its footprint does not fit (executive.mission.scenario.FreeFloor).
    Kestrel Hall's kitchen cupboards stand against a wall: a stance beside one had the base's side in the wall
    (the room's box reaches to the wall's middle), and the sweep's sample was a crash."""
    from executive.contract.robot import PlanarPose
    from executive.mission.scenario import FreeFloor

    free, tried = FreeFloor(kestrel), 0
    for surface in PlacementSampler(kestrel, CUP_GRASP, APPROACH).surfaces:
        hx, hy = surface.half_extents
        for dx in np.linspace(-hx, hx, 5):
            for dy in np.linspace(-hy, hy, 5):
                stance = surface.stance_for(dx, dy)
                if stance is not None:
                    tried += 1
                    assert free.problem(PlanarPose(stance.floor, stance.x, stance.y, stance.yaw)) is None, \
                        (surface.furniture.name, dx, dy)
    assert tried > 100
