"""The buildings under scenarios/buildings: they load, have what they were written to have, rank, and give the
sweep surfaces to sample from; the robot's grid planner reaches every place (where the doors let it)."""
from __future__ import annotations

from pathlib import Path

import pytest

from knowledge.maps import load_map
from knowledge.occupancy_grid import OccupancyGrid
from knowledge.path_cost import RobotLocation
from knowledge.placement import PlacementSampler
from knowledge.predicates import KnowledgeBase

BUILDINGS = Path(__file__).resolve().parents[1] / "scenarios" / "buildings"
HERON, WREN = BUILDINGS / "heron_institute.yaml", BUILDINGS / "wren_cottage.yaml"


def test_heron_has_four_floors_two_shafts_at_opposite_ends_and_an_l_shaped_corridor():
    semantic_map = load_map(HERON)
    assert len(semantic_map.levels) >= 4
    shafts = {}
    for elevator in semantic_map.elevators:
        shafts[elevator.shaft] = elevator.pose
    assert len(shafts) == 2
    (a, b) = shafts.values()
    assert abs(a.x - b.x) > 20 and abs(a.y - b.y) > 20  # the corridor's two far ends
    for level in semantic_map.levels:
        halls = [r for r in semantic_map.rooms_on(level.name) if "Hallway" in r.types]
        assert len(halls) == 2
        along_x, along_y = sorted(halls, key=lambda r: r.size.width / r.size.depth)
        assert along_x.size.depth > 5 * along_x.size.width and along_y.size.width > 5 * along_y.size.depth
        door = next(d for d in semantic_map.doors if d.room in {along_x.name, along_y.name})
        assert door.size.depth == pytest.approx(along_y.size.depth)  # as wide as the corridor
        types = {t for r in semantic_map.rooms_on(level.name) for t in r.types}
        assert "Kitchen" in types and "OfficeRoom" in types
    every = {t for r in semantic_map.rooms for t in r.types}
    assert {"LaboratoryRoom", "RestaurantSpace", "Kitchen", "OfficeRoom"} <= every


def test_wren_is_a_two_storey_house_with_a_lift_and_narrow_doors():
    semantic_map = load_map(WREN)
    assert len(semantic_map.levels) == 2 and {e.shaft for e in semantic_map.elevators} == {"lift"}
    assert {"Kitchen", "LivingRoom", "BedRoom", "Bathroom"} <= {t for r in semantic_map.rooms for t in r.types}
    assert max(d.size.depth for d in semantic_map.doors) <= 1.0  # a house's doors, not an office's 1.5 m


@pytest.mark.parametrize("path, term, expected", [(HERON, "Sandwich", "RestaurantSpace"), (HERON, "Cup", "Kitchen"),
                                                  (WREN, "Cup", "Kitchen")])
def test_the_likely_rooms_rank_first(path, term, expected):
    kb = KnowledgeBase.load(path)
    level = kb.map.levels[0]
    rows = kb.rank_rooms(term, RobotLocation.on_level(kb.map, level.name, 5.0, 5.0))
    assert expected in kb.map.entity(rows[0].room).types


@pytest.mark.parametrize("path", [HERON, WREN])
def test_the_sweep_finds_surfaces_on_every_floor(path):
    semantic_map = load_map(path)
    sampler = PlacementSampler(semantic_map, 0.065, 0.10)
    assert {s.floor for s in sampler.surfaces} == {level.floor_number for level in semantic_map.levels}


def test_every_heron_place_and_car_is_reachable_on_its_floor():
    semantic_map = load_map(HERON)
    for level in semantic_map.levels:
        grid = OccupancyGrid.from_map(semantic_map, level.name)
        places = [p for p in semantic_map.places if p.level == level.name]
        goals = [p.pose.xy() for p in places] + [e.pose.xy() for e in semantic_map.elevators_on(level.name)]
        assert all(grid.reachable(places[0].pose.xy(), goal) for goal in goals), level.name
