"""Importing KnowRob-style OWL maps: eng2.owl.in as published, saved project maps, and bad files."""
from __future__ import annotations

import logging
import math
from pathlib import Path

import pytest

from knowledge.map_errors import MapError
from knowledge.maps import load_map, load_map_with_store
from knowledge.relations import point_in_box



@pytest.fixture(scope="module")
def eng2():
    """eng2.owl.in as published (loaded once; the tests only read it)."""
    from conftest import shared_file
    return load_map(shared_file("knowrob/eng2.owl.in"))


@pytest.mark.shared_data
def test_eng2_levels_floor_elevations_and_storey_height(eng2):
    levels = {l.floor_number: l for l in eng2.levels}
    assert sorted(levels) == [2, 3, 7, 8]
    # the file poses each 3 m level at its box centre (z 1.47, 11.5, 21.48, 31.48); floors are 1.5 m lower
    for floor, elevation in ((2, 0.0), (3, 10.0), (7, 20.0), (8, 30.0)):
        assert levels[floor].pose.z == pytest.approx(elevation, abs=0.05)
        assert levels[floor].size.height == 3.0


@pytest.mark.shared_data
def test_eng2_rooms_with_numbers_levels_and_types(eng2):
    assert len(eng2.rooms) == 77
    room = eng2.entity("eng2-7f-73b2")
    assert set(room.types) == {"LaboratoryRoom", "Kitchen"} and room.level == "eng2-7f"
    assert eng2.entity("eng2-7f-73c1").room_number == "73c1"
    assert eng2.has_type("eng2-2f-subway-shop", "RestaurantSpace")
    assert eng2.entity("eng2-2f-subway-shop").level == "eng2-2f"
    assert not eng2.has_type("eng2-7f-73b2", "Laboratory")  # OMICS's Laboratory is another class
    plain = [r for r in eng2.rooms if r.types == ("RoomInAConstruction",)]
    assert len(plain) == 32


@pytest.mark.shared_data
def test_eng2_elevators_form_one_shaft_across_all_levels(eng2):
    assert len(eng2.elevators) == 4
    assert len({e.shaft for e in eng2.elevators}) == 1
    assert {e.level for e in eng2.elevators} == {l.name for l in eng2.levels}


@pytest.mark.shared_data
def test_eng2_depth_is_along_x_so_room73b2_holds_its_furniture_and_places(eng2):
    room = eng2.entity("eng2-7f-73b2")
    pieces = [f for f in eng2.furniture if f.name.startswith("room73b2-")]
    assert len(pieces) > 40
    assert all(point_in_box(f.pose.x, f.pose.y, room.pose, room.size) for f in pieces)
    assert {f.room for f in pieces} == {"eng2-7f-73b2"}
    swapped = type(room.size)(room.size.width, room.size.depth, room.size.height)
    assert not all(point_in_box(f.pose.x, f.pose.y, room.pose, swapped) for f in pieces)
    places = [p for p in eng2.places if "73B2" in p.name]
    assert places and {p.room for p in places} == {"eng2-7f-73b2"}
    assert eng2.entity("eng2-7f-room73B2-table-front").in_front_of == "room73b2-x-leg-desk"


@pytest.mark.shared_data
def test_eng2_objects_furniture_and_their_latest_poses(eng2):
    assert eng2.has_type("room73b2-mug-cup", "Cup") and eng2.has_type("room73b2-cup", "Cup")
    assert {o.name for o in eng2.instances_of("Cup")} == {"room73b2-cup", "room73b2-mug-cup"}
    cup = eng2.pose_of("room73b2-cup")
    assert (cup.x, cup.y, cup.z) == pytest.approx((0.6, 10.2, 20.872))
    assert eng2.events_of("room73b2-cup")[0].time == 1327447158.0
    assert "73b1" not in {f.name for f in eng2.furniture}  # 1 mm floor plates are not furniture
    assert len(eng2.doors) == 5
    # computed relations on the published poses: the bowl stands on the desk, the bowl above the sink is in
    # the wall shelf; the mug and the cup stand on the sink unit, whose top is where the things in its box rest
    assert eng2.furniture_under("room73b2-sushi-cup2").name == "room73b2-x-leg-desk"
    assert eng2.furniture_around("room73b2-sushi-cup").name == "room73b2-kitchen-shelf"
    assert {eng2.furniture_under(name).name for name in ("room73b2-mug-cup", "room73b2-cup", "room73b2-kettle")} \
        == {"room73b2-kitchen"}
    sink = eng2.entity("room73b2-kitchen")
    assert sink.pose.z + sink.size.height / 2 == pytest.approx(20.832, abs=1e-3)  # the map's box reaches 20.979


def test_unknown_classes_are_filed_under_a_root_with_a_warning(tmp_path, caplog):
    path = tmp_path / "tiny.owl"
    path.write_text(TINY_MAP.replace("@ROOMTYPE@", "Sauna"))
    with caplog.at_level(logging.WARNING):
        semantic_map = load_map(path)
    assert "Sauna under RoomInAConstruction" in caplog.text
    assert [r.name for r in semantic_map.rooms] == ["sauna-1"]
    assert semantic_map.has_type("sauna-1", "RoomInAConstruction")
    assert semantic_map.rooms[0].level == "lvl-1"


def test_malformed_owl_names_file_and_line(tmp_path):
    path = tmp_path / "broken.owl"
    path.write_text(TINY_MAP.replace("@ROOMTYPE@", "Kitchen").replace("</knowrob:floorNumber>", "</floorNumber>"))
    with pytest.raises(MapError) as caught:
        load_map(path)
    message = str(caught.value)
    assert message.startswith(f"{path}:12:") and "malformed" in message and "\n" not in message


def test_a_level_without_an_integer_floor_number_is_named(tmp_path):
    path = tmp_path / "floors.owl"
    path.write_text(TINY_MAP.replace("@ROOMTYPE@", "Kitchen").replace(">1</knowrob:floorNumber>", ">one</knowrob:floorNumber>"))
    with pytest.raises(MapError, match=r"floors.owl: level lvl-1 has floorNumber 'one', not an integer"):
        load_map(path)


def test_missing_owl_file(tmp_path):
    with pytest.raises(MapError, match="no such map file"):
        load_map(tmp_path / "absent.owl")


CONTAINER_KITCHEN = Path(__file__).resolve().parent / "data" / "container_kitchen.yaml"


@pytest.mark.parametrize("building", [None, CONTAINER_KITCHEN], ids=["default", "container-kitchen"])
def test_a_saved_project_map_loads_back_unchanged(tmp_path, building):
    """Doors, drawers, their joints and the shelves inside too: before, the export dropped a YAML container's shelves
    and read its doors' hinges back on the door board's middle, 9 mm from where the building put them."""
    semantic_map, store = load_map_with_store(*([building] if building else []))
    path = tmp_path / "kestrel.owl"
    store.save(path)
    again = load_map(path)
    for kind in ("levels", "rooms", "elevators", "furniture", "places", "objects", "people", "doors"):
        assert sorted(getattr(again.contents, kind), key=lambda e: e.name) == \
            sorted(getattr(semantic_map.contents, kind), key=lambda e: e.name), kind


TINY_MAP = """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
    <!ENTITY local_path "file://@OWL_PATH_PREFIX@/owl/">
    <!ENTITY knowrob "http://ias.cs.tum.edu/kb/knowrob.owl#" >
    <!ENTITY xsd "http://www.w3.org/2001/XMLSchema#" >
]>
<rdf:RDF xmlns="http://example.org/tiny.owl#" xml:base="http://example.org/tiny.owl"
     xmlns:owl="http://www.w3.org/2002/07/owl#" xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
     xmlns:knowrob="http://ias.cs.tum.edu/kb/knowrob.owl#">
  <owl:Ontology rdf:about="http://example.org/tiny.owl#"><owl:imports rdf:resource="&local_path;knowrob.owl"/></owl:Ontology>
  <owl:NamedIndividual rdf:about="#lvl-1"><rdf:type rdf:resource="&knowrob;LevelOfAConstruction"/>
    <knowrob:floorNumber rdf:datatype="&xsd;string">1</knowrob:floorNumber>
    <knowrob:heightOfObject rdf:datatype="&xsd;float">3.0</knowrob:heightOfObject>
    <knowrob:widthOfObject rdf:datatype="&xsd;float">20.0</knowrob:widthOfObject>
    <knowrob:depthOfObject rdf:datatype="&xsd;float">20.0</knowrob:depthOfObject>
    <knowrob:hasRooms rdf:resource="#sauna-1"/></owl:NamedIndividual>
  <owl:NamedIndividual rdf:about="#sauna-1"><rdf:type rdf:resource="&knowrob;@ROOMTYPE@"/>
    <knowrob:heightOfObject rdf:datatype="&xsd;float">3.0</knowrob:heightOfObject>
    <knowrob:widthOfObject rdf:datatype="&xsd;float">4.0</knowrob:widthOfObject>
    <knowrob:depthOfObject rdf:datatype="&xsd;float">5.0</knowrob:depthOfObject></owl:NamedIndividual>
  <owl:NamedIndividual rdf:about="#m1"><rdf:type rdf:resource="&knowrob;RotationMatrix3D"/>
    <knowrob:m00 rdf:datatype="&xsd;float">1.0</knowrob:m00><knowrob:m01 rdf:datatype="&xsd;float">0.0</knowrob:m01>
    <knowrob:m02 rdf:datatype="&xsd;float">0.0</knowrob:m02><knowrob:m03 rdf:datatype="&xsd;float">0.0</knowrob:m03>
    <knowrob:m10 rdf:datatype="&xsd;float">0.0</knowrob:m10><knowrob:m11 rdf:datatype="&xsd;float">1.0</knowrob:m11>
    <knowrob:m12 rdf:datatype="&xsd;float">0.0</knowrob:m12><knowrob:m13 rdf:datatype="&xsd;float">0.0</knowrob:m13>
    <knowrob:m20 rdf:datatype="&xsd;float">0.0</knowrob:m20><knowrob:m21 rdf:datatype="&xsd;float">0.0</knowrob:m21>
    <knowrob:m22 rdf:datatype="&xsd;float">1.0</knowrob:m22><knowrob:m23 rdf:datatype="&xsd;float">1.5</knowrob:m23>
  </owl:NamedIndividual>
  <owl:NamedIndividual rdf:about="#e1"><rdf:type rdf:resource="&knowrob;SemanticMapPerception"/>
    <knowrob:objectActedOn rdf:resource="#lvl-1"/><knowrob:eventOccursAt rdf:resource="#m1"/>
    <knowrob:startTime rdf:resource="#timepoint_100"/></owl:NamedIndividual>
  <owl:NamedIndividual rdf:about="#e2"><rdf:type rdf:resource="&knowrob;SemanticMapPerception"/>
    <knowrob:objectActedOn rdf:resource="#sauna-1"/><knowrob:eventOccursAt rdf:resource="#m1"/>
    <knowrob:startTime rdf:resource="#timepoint_100"/></owl:NamedIndividual>
</rdf:RDF>
"""


@pytest.mark.shared_data
def test_eng2_call_panel_is_the_maps_plate_and_every_car_opens_towards_it(eng2):
    """The 7th floor's plate beside the shaft is its call panel (no longer furniture); the shaft's car
    entrance is the side facing it, on every level (the map has no door individual at the shaft)."""
    elevators = {e.level: e for e in eng2.elevators}
    panel = elevators["eng2-7f"].panel
    assert panel is not None and (panel.x, panel.y) == pytest.approx((3.2, -31.95))
    assert not any((f.pose.x, f.pose.y) == pytest.approx((panel.x, panel.y)) for f in eng2.furniture)
    for elevator in elevators.values():
        shaft_north = elevator.pose.y + elevator.size.width / 2
        assert elevator.entrance is not None and elevator.entrance.y == pytest.approx(shaft_north)
        assert elevator.entrance.z == pytest.approx(elevator.pose.z)


@pytest.mark.shared_data
def test_eng2_places_are_generated_in_front_of_support_furniture_where_the_map_has_none(eng2):
    from knowledge.places import is_support
    from knowledge.robot_profile import PR2

    shop = [p for p in eng2.places if p.room == "eng2-2f-subway-shop"]
    tables = {f.name for f in eng2.furniture if f.room == "eng2-2f-subway-shop" and is_support(f, eng2.hierarchy)}
    assert len(tables) == 10 and {p.in_front_of for p in shop} == tables
    for place in shop:
        table = eng2.entity(place.in_front_of)
        room = eng2.entity(place.room)
        assert point_in_box(place.pose.x, place.pose.y, room.pose, room.size)
        # facing a side of the table (a quarter turn of its yaw) from the standoff (half the base and its gap)
        assert abs(math.remainder(place.pose.yaw - table.pose.yaw, math.pi / 2)) < 1e-6
        # on the line of that face, the base's outline overlapping the face (slid along it, past chairs)
        normal = (-math.cos(place.pose.yaw), -math.sin(place.pose.yaw))
        dx, dy = place.pose.x - table.pose.x, place.pose.y - table.pose.y
        assert dx * normal[0] + dy * normal[1] == pytest.approx(table.size.depth / 2 + PR2.place_standoff)
        assert abs(dx * normal[1] - dy * normal[0]) < table.size.width / 2 + PR2.footprint.width / 2
    # 73b2 keeps the map's own places, and the sink unit, holding the map's cups, gets one facing it
    assert eng2.entity("room73b2-kitchen-east").in_front_of == "room73b2-kitchen"
    assert len([p for p in eng2.places if p.room == "eng2-7f-73b2"]) == 14 + 1


@pytest.mark.shared_data
def test_eng2_generated_places_and_panel_links_are_in_the_owl_export(tmp_path):
    from conftest import shared_file
    semantic_map, store = load_map_with_store(shared_file("knowrob/eng2.owl.in"))
    path = tmp_path / "eng2.owl"
    store.save(path)
    text = path.read_text()
    assert "subway-table-54-north" in text and "callPanelOf" in text and "eng2-7f-elevator-doorway" in text
    again = load_map(path)  # the export loads back with the same places and no new ones
    assert sorted(p.name for p in again.places) == sorted(p.name for p in semantic_map.places)
    assert again.entity("subway-table-54-north").in_front_of == "subway-table-54"


def test_a_maps_call_panel_is_the_nearest_thin_plate_facing_away_from_the_shaft_at_arm_height():
    """Only a plate thin and small enough, within reach of the arm and facing the lobby, is a call panel; the
    car's own panel (facing into the shaft), a notice board and a plate out of reach stay furniture. The car
    then opens on the panel's side, on every level of the shaft."""
    from knowledge.knowrob_import import link_call_panels, with_entrances
    from knowledge.model import Elevator, Furniture, Level, MapContents, Pose, Size

    levels = [Level(f"L{k}", k, Pose(0.0, 0.0, 3.0 * k), Size(20.0, 20.0, 3.0)) for k in (1, 2)]
    elevators = [Elevator(f"lift-{k}", f"L{k}", "shaft", Pose(0.0, 0.0, 3.0 * k + 1.2), Size(2.0, 2.0, 2.4))
                 for k in (1, 2)]

    def plate(name: str, x: float, y: float, z: float, yaw: float, size: Size) -> Furniture:
        return Furniture(name, ("ConstructionArtifact",), None, "L1", Pose(x, y, 3.0 + z, yaw), size)

    plates = [
        plate("panel", 1.1, 0.7, 1.1, 0.0, Size(0.01, 0.1, 0.24)),  # east of the shaft, facing east
        plate("car-panel", 0.95, 0.5, 1.1, math.pi, Size(0.01, 0.1, 0.24)),  # inside the car, facing in
        plate("notice", 1.02, -0.2, 1.4, 0.0, Size(0.01, 0.8, 0.6)),  # nearer, but too large for a panel
        plate("vent", 1.02, 0.2, 2.6, 0.0, Size(0.01, 0.2, 0.2)),  # nearer, but out of the arm's reach
    ]
    contents = MapContents("lifts", levels=levels, elevators=elevators, furniture=list(plates))
    assert link_call_panels(contents) == {"lift-1": "panel"}
    assert {f.name for f in contents.furniture} == {"car-panel", "notice", "vent"}
    assert (contents.elevators[0].panel.x, contents.elevators[0].panel.yaw) == pytest.approx((1.1, 0.0))
    assert contents.elevators[1].panel is None
    entrances = [e.entrance for e in with_entrances(contents)]
    assert all(e is not None and e.x == pytest.approx(1.0) and e.y == pytest.approx(0.0) for e in entrances)
    assert [e.z for e in entrances] == pytest.approx([4.2, 7.2])
