"""The footprint planner on the walls the simulation builds: doors, turns, snapping, path lengths."""
from __future__ import annotations

import math

import pytest

from knowledge.building_geometry import Rect, level_geometry
from knowledge.model import Furniture, Level, MapContents, Pose, Room, Size
from knowledge.occupancy_grid import OccupancyGrid, PlanningError
from knowledge.robot_profile import PR2
from knowledge.semantic_map import SemanticMap, TypeHierarchy
from tests.small_building import small_building

KITCHEN, OFFICE = (3.0, 5.0), (9.0, 5.0)  # the small building's two rooms, behind their doors at y = 3
TABLE = Rect(2.6, 6.4, 3.4, 7.6)  # the kitchen table's footprint
PLACE = (3.0, 5.7, math.pi / 2)  # the kitchen's place, facing the table from 0.7 m


@pytest.fixture(scope="module")
def grid() -> OccupancyGrid:
    return OccupancyGrid.from_map(small_building(), "Level1")


def _turns(path) -> list[tuple[float, float]]:
    return [(b[0], b[1]) for a, b in zip(path.poses, path.poses[1:]) if a[2] != b[2]]


def _distance_to(rect: Rect, xy: tuple[float, float]) -> float:
    return math.hypot(max(rect.x_min - xy[0], 0.0, xy[0] - rect.x_max), max(rect.y_min - xy[1], 0.0, xy[1] - rect.y_max))


def test_path_between_rooms_goes_through_both_doors(grid):
    path = grid.plan(KITCHEN, OFFICE)
    points = path.points()
    assert points[0] == KITCHEN and points[-1] == OFFICE
    assert min(y for _, y in points) < 3.0  # it leaves through the corridor
    for a, b in zip(path.poses, path.poses[1:]):
        assert a[2] != b[2] or grid.segment_free(a[:2], b[:2], a[2])  # every translation is free at its heading
    assert 6.0 + 2 * 2.0 < path.length < 14.0  # longer than the straight line through the wall
    assert grid.path_length(KITCHEN, OFFICE) == pytest.approx(path.length)


def test_every_wall_cell_is_blocked_and_doorways_stay_passable(grid):
    for wall in level_geometry(small_building(), "Level1").walls:
        mid = ((wall.start[0] + wall.end[0]) / 2, (wall.start[1] + wall.end[1]) / 2)
        assert grid.occupied[grid.cell(mid)]
    assert grid.is_free((3.0, 3.0)) and grid.is_free((12.0, 1.0))
    assert not grid.is_free((3.0, 7.0))  # the table
    assert not grid.is_free((3.0, 6.4))  # its edge


@pytest.mark.parametrize("width", [0.85, 0.9])
@pytest.mark.parametrize("shift", [0.0, 0.025, 0.05, 0.075])  # wherever the door falls on the grid
def test_a_doorway_the_robot_fits_through_has_a_path(width, shift):
    grid = OccupancyGrid.from_map(small_building(door_width=width, door_shift=shift), "Level1")
    assert grid.reachable((1.0, 1.5), KITCHEN)
    path = grid.plan((1.0, 1.5), KITCHEN, 0.0, math.pi / 2)
    assert path is not None and path.points()[-1] == KITCHEN


def test_a_doorway_narrower_than_the_footprint_has_no_path():
    width = PR2.footprint.width + 2 * PR2.footprint.margin - 0.01  # 0.72 m: the base would scrape both jambs
    for shift in (0.0, 0.05):
        grid = OccupancyGrid.from_map(small_building(door_width=width, door_shift=shift), "Level1")
        assert not grid.reachable((1.0, 1.5), KITCHEN) and grid.plan((1.0, 1.5), KITCHEN) is None
    grid = OccupancyGrid.from_map(small_building(door_width=0.75), "Level1")
    assert grid.plan((1.0, 1.5), KITCHEN) is None  # the door the building loader warns about


def test_the_base_fits_at_a_place_facing_the_table_but_not_turned_half_way(grid):
    # 0.45 m between the base's centre and the table: the square fits squarely (0.33 m + margin), not at 45 deg
    assert grid.is_free((3.0, 5.95), math.pi / 2) and grid.is_free((3.0, 5.95), 0.0)
    assert not grid.is_free((3.0, 5.95), math.pi / 4)


def test_turning_is_refused_where_the_swept_square_hits_furniture(grid):
    # arriving facing east at a spot 0.45 m from the table: the base turns where it has room, then slides in
    goal = (3.0, 5.95, 0.0)
    path = grid.plan((1.0, 1.5), goal[:2], math.pi / 2, goal[2])
    assert path is not None
    assert path.poses[-1][:2] == goal[:2] and math.isclose(math.remainder(path.poses[-1][2] - goal[2], 2 * math.pi),
                                                             0.0, abs_tol=1e-9)
    sweep = PR2.footprint.circumscribed_radius + PR2.footprint.margin
    assert _turns(path) and all(_distance_to(TABLE, xy) >= sweep for xy in _turns(path))
    # the same from the spot itself facing north: it backs off to turn, and comes back
    back = grid.plan(goal[:2], goal[:2], math.pi / 2, 0.0)
    assert back is not None and all(_distance_to(TABLE, xy) >= sweep for xy in _turns(back))
    assert max(math.dist(goal[:2], xy) for xy in back.points()) > 0.0


def test_a_turn_in_the_open_happens_on_the_spot(grid):
    path = grid.plan(KITCHEN, KITCHEN, 0.0, math.pi)
    assert path.points() == [KITCHEN] and path.length == 0.0
    assert path.poses[-1][2] == pytest.approx(math.pi) or path.poses[-1][2] == pytest.approx(-math.pi)


def test_a_goal_just_inside_the_grown_zone_snaps_to_a_free_state(grid):
    goal = (3.0, 6.0, math.pi / 2)  # 0.40 m from the table: 3 cm closer than the footprint's margin allows
    assert not grid.is_free(goal[:2], goal[2])
    path = grid.plan((1.0, 1.5), goal[:2], 0.0, goal[2])
    assert path is not None and path.points()[-1] == goal[:2]  # the last bit is the robot's, as before


def test_a_goal_deep_in_the_grown_zone_ends_the_path_where_the_base_fits(grid):
    """A place 0.25 m from the table (its base would overlap the table): the path stops at the nearest state
    where the base fits at the goal's yaw instead of driving the last bit into the table."""
    goal = (3.0, 6.15, math.pi / 2)
    path = grid.plan((1.0, 1.5), goal[:2], 0.0, goal[2])
    end = path.poses[-1]
    assert end[:2] != goal[:2] and grid.is_free(end[:2], end[2])
    assert math.remainder(end[2] - goal[2], math.tau) == pytest.approx(0.0)
    assert end[1] < goal[1] and math.dist(end[:2], goal[:2]) < 0.6  # backed off from the table, not far
    assert _distance_to(TABLE, end[:2]) >= PR2.footprint.length / 2 + PR2.footprint.margin - 1e-9

def test_unreachable_goal_gives_none_and_outside_raises(grid):
    blocked = small_building()  # a cupboard across the kitchen's doorway
    blocked.contents.furniture.append(Furniture("Cupboard", ("Cupboard",), "Kitchen1", "Level1",
                                                Pose(3.0, 3.5, 0.9), Size(2.0, 0.6, 1.8)))
    blocked_grid = OccupancyGrid.from_map(blocked, "Level1")
    assert blocked_grid.plan(KITCHEN, OFFICE) is None and not blocked_grid.reachable(KITCHEN, OFFICE)
    assert blocked_grid.path_length(KITCHEN, OFFICE) is None
    with pytest.raises(PlanningError, match="outside the grid"):
        grid.plan(KITCHEN, (100.0, 5.0))


def test_straight_line_when_nothing_is_in_the_way(grid):
    assert math.isclose(grid.path_length((1.0, 1.5), (10.0, 1.5)), 9.0)


def test_two_hallways_that_share_an_edge_are_one_corridor():
    # an L: a corridor along x and one north from its east end, meeting on y = 3 for x in [7, 10]
    level = Level("L1", 1, Pose(5.0, 5.0, 0.0), Size(10.0, 10.0, 3.0))
    rooms = [Room("along", ("Hallway",), None, "L1", Pose(5.0, 1.5, 1.5), Size(10.0, 3.0, 3.0)),
             Room("north", ("Hallway",), None, "L1", Pose(8.5, 6.5, 1.5), Size(3.0, 7.0, 3.0))]
    building = SemanticMap(MapContents("L", levels=[level], rooms=rooms), TypeHierarchy({}))
    walls = level_geometry(building, "L1").walls
    assert not any(w.footprint().contains(8.5, 3.0) for w in walls)  # no wall where they meet
    assert any(w.footprint().contains(3.0, 3.0) for w in walls)  # the corridor's north wall west of it stays
    grid = OccupancyGrid.from_map(building, "L1")
    assert math.dist((1.0, 1.5), (8.5, 9.0)) < grid.path_length((1.0, 1.5), (8.5, 9.0)) < 7.5 + 7.5


def test_every_place_of_the_default_building_is_reachable_from_its_elevator_facing_its_furniture():
    maps = pytest.importorskip("knowledge.maps")
    building = maps.load_map(None)
    for level in building.levels:
        grid = OccupancyGrid.from_map(building, level.name)
        geometry = level_geometry(building, level.name)
        (elevator,) = building.elevators_on(level.name)
        entrance = next(d for d in geometry.doorways if d.source == f"elevator:{elevator.name}")
        outside = (2 * entrance.x - elevator.pose.x, 2 * entrance.y - elevator.pose.y)  # a car's depth out
        assert grid.is_free(outside)
        places = [p for p in building.places if p.level == level.name]
        assert places and all(grid.is_free(p.pose.xy(), p.pose.yaw) for p in places), level.name
        assert all(grid.plan(outside, p.pose.xy(), math.pi / 2, p.pose.yaw) is not None for p in places), level.name
    far = max(places, key=lambda p: math.dist(outside, p.pose.xy()))
    assert grid.path_length(outside, far.pose.xy()) >= math.dist(outside, far.pose.xy())


def test_imported_eng2_floor_has_corridors_between_its_rooms(eng2_map_path):
    maps = pytest.importorskip("knowledge.maps")
    building = maps.load_map(eng2_map_path)
    level = next(l for l in building.levels if l.name.endswith("7f"))
    grid = OccupancyGrid.from_map(building, level.name)
    (elevator,) = building.elevators_on(level.name)
    reachable = [p for p in building.places if p.level == level.name and grid.reachable(elevator.pose.xy(), p.pose.xy())]
    # eng2 models no corridor rooms: the space between rooms is corridor and generated doorways
    # lead into the rooms; places jammed between the furniture of room 73b2 stay out of reach
    assert len(reachable) >= 2
    assert any(d.source.startswith("generated:") for d in level_geometry(building, level.name).doorways)


def test_an_outline_held_out_in_front_counts_only_where_it_points():
    # an arm holding a cup 0.35 m beyond the base's front edge: the robot cannot face the table from
    # 0.45 m, but it can stand there with its back to the table
    carrying = PR2.footprint.enclosing([(PR2.footprint.length / 2 + 0.35, 0.0)], 0.05)
    assert carrying.offset[0] > 0 and carrying.symmetry == pytest.approx(2 * math.pi)
    assert PR2.footprint.enclosing([(0.3, -0.3)], 0.05) is PR2.footprint  # nothing sticks out
    grid = OccupancyGrid.from_map(small_building(), "Level1", footprint=carrying)
    spot = (3.0, 5.95)  # 0.45 m south of the table
    assert not grid.is_free(spot, math.pi / 2) and grid.is_free(spot, -math.pi / 2)
    assert grid.plan((1.0, 1.5), spot, 0.0, -math.pi / 2) is not None


def test_closed_drawers_and_handles_that_stand_out_of_a_piece_block_the_base_and_its_free_floor():
    """The IAI sink block's handles stand 15 cm out of its box, 0.35 m above the floor: the base ran into them."""
    from executive.mission.scenario import FreeFloor
    from executive.contract.robot import PlanarPose
    from knowledge.model import Fixture, Joint, Part
    from knowledge.owl_store import project_hierarchy

    handle = Fixture("handle", ("Handle",), Pose(0.74, 2.0, 0.3), Size(0.02, 0.5, 0.01))  # its face at x 0.75
    drawer = Part("drawer", ("Drawer",), Pose(0.35, 2.0, 0.3), Size(0.5, 0.8, 0.2),
                  Joint("slide", "prismatic", (1.0, 0.0, 0.0), (0.35, 2.0, 0.3)), (handle,))
    cabinet = Furniture("cabinet", ("Cabinet-PieceOfFurniture",), "kitchen", "L1", Pose(0.3, 2.0, 0.45),
                        Size(0.6, 1.2, 0.9), (drawer,))
    contents = MapContents("m", levels=[Level("L1", 1, Pose(2.0, 2.0, 0.0), Size(4.0, 4.0, 3.0))],
                           rooms=[Room("kitchen", ("Kitchen",), None, "L1", Pose(2.0, 2.0, 0.0), Size(4.0, 4.0, 3.0))],
                           furniture=[cabinet])
    semantic_map = SemanticMap(contents, project_hierarchy())
    grid = OccupancyGrid.from_map(semantic_map, "L1")
    front_at_the_box = 0.6 + PR2.footprint.length / 2 + PR2.footprint.margin  # clear of the box, not of the handle
    assert not grid.is_free((front_at_the_box + 0.05, 2.0), math.pi)
    assert grid.is_free((0.75 + PR2.footprint.length / 2 + PR2.footprint.margin + 0.1, 2.0), math.pi)
    problem = FreeFloor(semantic_map).problem(PlanarPose(1, 0.6 + PR2.footprint.length / 2 + 0.02, 2.0, math.pi))
    assert problem == "puts the robot's footprint on furniture handle"
