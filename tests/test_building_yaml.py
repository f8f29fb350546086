"""The YAML building schema, the default building the missions run in, and errors that name file and line."""
from __future__ import annotations

import logging
import math
from pathlib import Path

import pytest

from knowledge.building_geometry import WALL_THICKNESS, shaft_entrance
from knowledge.generated import write_generated_building
from knowledge.map_errors import MapError
from knowledge.maps import default_building_path, load_map
from knowledge.relations import point_in_box
from knowledge.robot_profile import PR2

PLACE_STANDOFF = PR2.place_standoff


@pytest.fixture(scope="module")
def kestrel():
    return load_map()


def test_default_building_has_three_floors_joined_by_one_elevator_shaft(kestrel):
    assert [(l.floor_number, l.pose.z, l.size.height) for l in kestrel.levels] == [(1, 0.0, 3.0), (2, 3.0, 3.0),
                                                                                   (3, 6.0, 3.0)]
    assert {e.shaft for e in kestrel.elevators} == {"A"}
    assert {e.level for e in kestrel.elevators} == {"f1", "f2", "f3"}
    assert len({(e.pose.x, e.pose.y) for e in kestrel.elevators}) == 1
    for elevator in kestrel.elevators:
        assert elevator.size.depth >= 2.0 and elevator.size.width >= 2.0
        level = kestrel.level(elevator.level)
        assert elevator.panel is not None and elevator.panel.z == pytest.approx(level.pose.z + 1.1)
        corridor = kestrel.room_at(elevator.panel)
        assert corridor is not None and "Hallway" in corridor.types
        entrance = shaft_entrance(elevator)  # the YAML's `door: south`, onto the corridor
        assert entrance.outward == (0.0, -1.0)
        beyond = type(elevator.pose)(entrance.doorway.x, entrance.doorway.y - 0.3, level.pose.z)
        assert kestrel.room_at(beyond) == corridor


def test_every_room_has_a_wide_door_onto_the_corridor_furniture_and_a_place(kestrel):
    doors = {d.room: d for d in kestrel.doors}
    for room in kestrel.rooms:
        assert [f for f in kestrel.furniture if f.room == room.name], room.name
        assert kestrel.places_in(room.name), room.name
        if kestrel.has_type(room.name, "Hallway"):
            continue
        door = doors[room.name]
        assert door.size.depth >= 1.4 and door.types == ("Door",)
        step = 0.3 * (1 if door.pose.y > room.pose.y else -1)
        beyond = kestrel.room_at(type(door.pose)(door.pose.x, door.pose.y + step, kestrel.level(room.level).pose.z))
        assert beyond is not None and kestrel.has_type(beyond.name, "Hallway"), room.name


def test_the_sandwich_mission_layout(kestrel):
    start = kestrel.entity("f3-lab-kitchen")
    assert set(start.types) == {"LaboratoryRoom", "Kitchen"} and start.level == "f3"
    other_kitchens = [r for r in kestrel.rooms_on("f3") if r is not start and kestrel.has_type(r.name, "Kitchen")]
    assert any(r.pose.planar_distance(start.pose) > 10.0 for r in other_kitchens)
    restaurants = [r for r in kestrel.instances_of("RestaurantSpace")]
    assert [r.level for r in restaurants] == ["f1"]
    assert kestrel.has_type(restaurants[0].name, "FastFoodRestaurantSpace")
    assert not kestrel.instances_of("Sandwich")
    required = {"f1": {"LectureHall", "StorageRoom", "LockerRoom", "UtilityRoom"},
                "f2": {"OfficeRoom", "LaboratoryRoom", "ConferenceRoom", "Kitchen"},
                "f3": {"OfficeRoom", "ProfessorsOffice", "Classroom", "LockerRoom"}}
    for level, types in required.items():
        assert types <= {t for r in kestrel.rooms_on(level) for t in r.types}, level


def test_places_face_their_furniture_from_045_m(kestrel):
    furniture = {f.name: f for f in kestrel.furniture}
    for place in kestrel.places:
        target = furniture[place.in_front_of]
        assert place.room == target.room and place.pose.z == kestrel.level(place.level).pose.z
        heading = (math.cos(place.pose.yaw), math.sin(place.pose.yaw))
        ahead = (place.pose.x + heading[0] * PLACE_STANDOFF, place.pose.y + heading[1] * PLACE_STANDOFF)
        assert point_in_box(*ahead, target.pose, target.size, margin=1e-6), place.name
        before = (place.pose.x + heading[0] * (PLACE_STANDOFF - 0.05), place.pose.y + heading[1] * (PLACE_STANDOFF - 0.05))
        assert not point_in_box(*before, target.pose, target.size), place.name


def test_cups_people_and_logos(kestrel):
    cups = kestrel.instances_of("Cup")
    floors = [kestrel.furniture_under(c.name).level for c in cups]
    assert floors.count("f2") >= 3 and floors.count("f3") >= 1
    assert [c.logo for c in cups if c.logo] == ["chevron"]
    for cup in cups:
        table = kestrel.furniture_under(cup.name)
        assert 0.72 <= table.size.height <= 0.75 and kestrel.has_type(table.name, "Table-PieceOfFurniture")
        assert 0.08 <= cup.size.width <= 0.1 and len(kestrel.events_of(cup.name)) == 1
    people = {p.name: p for p in kestrel.people}
    assert people["Michael"].logo == "orbit" and kestrel.entity(people["Michael"].workplace).level == "f2"
    assert people["Anna"].logo == "stripes"


BASE = """\
name: Test
levels:
  - name: l1
    floor_number: 1
    rooms:
      - name: hall
        types: [Hallway]
        at: [5.0, 1.5]
        size: [10.0, 3.0]
      - name: office
        types: [OfficeRoom]
        at: [2.5, 6.0]
        size: [5.0, 6.0]
        door: {side: south}
        furniture:
          - {name: desk, types: [Desk], at: [0.0, 2.0], size: [1.4, 0.7, 0.74]}
        places:
          - {in_front_of: desk, side: south}
"""


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "building.yaml"
    path.write_text(text)
    return path


def test_a_minimal_building_loads(tmp_path):
    semantic_map = load_map(_write(tmp_path, BASE))
    assert semantic_map.places[0].name == "desk-south"
    assert semantic_map.places[0].pose.y == pytest.approx(8.0 - 0.35 - PLACE_STANDOFF)


@pytest.mark.parametrize("old, new, line, words", [  # lines: where the offending entry starts (a bad value: its key's)
    ("types: [OfficeRoom]", "types: [Ofice]", 10, "room office: unknown OWL class 'Ofice'"),
    ("types: [OfficeRoom]", "types: [Desk]", 10, "class 'Desk' is not a RoomInAConstruction"),
    ("types: [Desk]", "types: [DrinkingMug]", 16, "furniture desk: class 'DrinkingMug' is not furniture"),
    ("{in_front_of: desk, side: south}", "{in_front_of: bed, side: south}", 18, "unknown furniture 'bed'"),
    ("at: [2.5, 6.0]", "at: [2.5, 5.0]", 10, "rooms hall and office overlap"),
    ("        places:", "          - {name: bin, types: [TrashContainer], at: [0.0, -2.6], size: [0.4, 0.4, 0.6]}\n"
                       "        places:", 17, "furniture bin blocks door office-door"),
    ("{in_front_of: desk, side: south}", "{in_front_of: desk, side: north}", 18, "walls of office are closer"),
    ("door: {side: south}", "door: {side: north}", 14, "door office-door opens onto no room"),
    ("size: [5.0, 6.0]", "size: [5.0, six]", 13, "room office: bad 'size'"),
    ("      - name: office\n", "      - name: hall\n", 10, "name 'hall' is already used (line 6)"),
    ("    floor_number: 1", "    floor_number: 1\n    colour: red", 3, "unknown key(s) colour"),
    ("        at: [2.5, 6.0]", "        at: [2.5, 6.0\n", 14, "not valid YAML"),  # where libyaml notices
])
def test_bad_buildings_give_one_line_naming_file_and_line(tmp_path, old, new, line, words):
    path = _write(tmp_path, BASE.replace(old, new, 1))
    with pytest.raises(MapError) as caught:
        load_map(path)
    message = str(caught.value)
    assert "\n" not in message and words in message
    assert message.startswith(f"{path}:{line}:"), message


def test_a_door_the_robot_cannot_pass_loads_with_a_warning_naming_file_line_and_both_widths(tmp_path, caplog):
    path = _write(tmp_path, BASE.replace("door: {side: south}", "door: {side: south, width: 0.75}"))
    with caplog.at_level(logging.WARNING, logger="knowledge.building_yaml"):
        semantic_map = load_map(path)
    (record,) = [r for r in caplog.records if r.levelno == logging.WARNING]
    message = record.getMessage()
    assert message.startswith(f"{path}:14:") and "room office door" in message
    assert "0.75 m" in message and f"{PR2.min_door_width:.3g} m" in message
    assert semantic_map.doors[0].size.depth == 0.75  # loaded as written


@pytest.mark.parametrize("width", [0.85, 0.9])
def test_doors_the_robot_can_pass_load_silently(tmp_path, caplog, width):
    with caplog.at_level(logging.WARNING):
        load_map(_write(tmp_path, BASE.replace("door: {side: south}", f"door: {{side: south, width: {width}}}")))
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING]


def test_the_elevator_is_entered_from_the_side_its_door_names_with_the_panel_beside_it(tmp_path):
    # a shaft north of the hall's east end, its door south onto the hall; the old rule (the side nearest
    # the panel) would cut the entrance into the east side, where there is no room
    semantic_map = load_map(_write(tmp_path, BASE + "elevators:\n  - {shaft: E, at: [9.0, 4.0], door: south}\n"))
    (elevator,) = semantic_map.elevators
    assert (elevator.entrance.x, elevator.entrance.y) == pytest.approx((9.0, 3.0))
    assert elevator.entrance.yaw == pytest.approx(-math.pi / 2)
    entrance = shaft_entrance(elevator)
    assert entrance.outward == (0.0, -1.0) and (entrance.doorway.x, entrance.doorway.y) == pytest.approx((9.0, 3.0))
    panel = elevator.panel
    assert panel.y == pytest.approx(3.0 - WALL_THICKNESS / 2)  # on the hall's side of the wall ...
    assert abs(panel.x - 9.0) == pytest.approx(entrance.doorway.width / 2 + PR2.panel_beside_door)  # ... beside the doors
    assert semantic_map.room_at(panel).name == "hall"


def test_objects_must_be_movable_things_on_known_furniture(tmp_path):
    cup = "objects:\n  - {name: c1, types: [Cup], size: [0.09, 0.09, 0.11], on_top_of: desk}\n"
    assert load_map(_write(tmp_path, BASE + cup)).furniture_under("c1").name == "desk"
    for old, new, words in (("[Cup]", "[Kitchen]", "class 'Kitchen' is not a movable object"),
                            ("on_top_of: desk", "on_top_of: sofa", "unknown furniture 'sofa'"),
                            ("on_top_of: desk}", "on_top_of: desk, at: [1.0, 0.0]}", "'at' puts it off desk")):
        with pytest.raises(MapError, match=words) as caught:
            load_map(_write(tmp_path, BASE + cup.replace(old, new)))
        assert str(caught.value).startswith(f"{tmp_path / 'building.yaml'}:20:")


def test_missing_and_unknown_format_files(tmp_path):
    with pytest.raises(MapError, match="no such map file") as caught:
        load_map(tmp_path / "nowhere.yaml")
    assert str(tmp_path / "nowhere.yaml") in str(caught.value)
    with pytest.raises(MapError, match="unknown map format"):
        load_map(_write(tmp_path, BASE).rename(tmp_path / "building.txt"))


def test_generated_building_has_the_requested_size_and_passes_the_checks(tmp_path):
    path = write_generated_building(tmp_path / "gen.yaml", floors=3, rooms_per_floor=7, places_per_room=3, seed=4)
    semantic_map = load_map(path)
    assert len(semantic_map.levels) == 3
    assert len(semantic_map.rooms) == 3 * (7 + 1)  # + a corridor per floor
    assert len(semantic_map.places) == 3 * (7 * 3 + 1)
    assert {e.shaft for e in semantic_map.elevators} == {"G"} and len(semantic_map.elevators) == 3
    assert all(semantic_map.furniture_under(c.name) for c in semantic_map.instances_of("Cup"))
    again = write_generated_building(tmp_path / "again.yaml", floors=3, rooms_per_floor=7, places_per_room=3, seed=4)
    assert again.read_text() == path.read_text()


def test_default_building_path_is_packaged():
    assert default_building_path().is_file()
