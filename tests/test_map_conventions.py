"""KnowRob's conventions, one at a time, each read by the one importer: namespaces, imports, individuals in any
namespace, a map with no level or room, floors laid side by side, SOMA's poses and shapes, URDF links, and parts
that are never searchable objects. Small maps written here (tests/knowrob_maps.py) isolate each rule; the public
maps (test_knowrob_maps.py) show them together."""
from __future__ import annotations

import logging
import math

import numpy as np
import pytest

from knowledge.map_errors import MapError
from knowledge.maps import load_map, load_map_with_store
from knowledge.model import Pose, Size, upright_box
from knowledge.path_cost import PathCostModel, RobotLocation
from knowledge.robot_profile import PR2
from knowledge.semantic_map import UnknownTermError
from knowrob_maps import KNOWROB_ORG, level, link, perceived, placed, soma_thing, thing, urdf_link, write

KITCHEN = (  # no level, no room: one room's contents, as KnowRob's kitchens are
    placed("wall-west", "&knowrob;WallOfAConstruction", (0.0, 4.0, 3.0), 0.0, 2.0, 1.6),
    placed("wall-east", "&knowrob;WallOfAConstruction", (0.0, 4.0, 3.0), 5.0, 2.0, 1.6, math.pi),
    placed("cupboard", "&knowrob;Cupboard", (0.6, 0.6, 0.9), 0.4, 1.0, 0.55, 0.0,
           link("knowrob:properPhysicalParts", "cupboard-door")),
    placed("cupboard-door", "&knowrob;Door", (0.0, 0.6, 0.9), 0.7, 1.0, 0.55, 0.0,
           link("knowrob:properPhysicalParts", "cupboard-handle"), link("knowrob:hingedTo", "cupboard")),
    placed("cupboard-handle", "&knowrob;Handle", (0.02, 0.02, 0.2), 0.73, 0.75, 0.7),  # near the door's -y edge
    placed("oven", "&knowrob;Oven", (0.6, 0.6, 0.6), 0.4, 2.0, 0.4),
)
FURNITURE = KITCHEN[2:]
ROOM = (level("floor", 1, 2.5, 2.0, 0.0, (5.0, 4.0, 3.0), "kitchen-1"),  # for the conventions that need no made room
        placed("kitchen-1", "&knowrob;Kitchen", (5.0, 4.0, 3.0), 2.5, 2.0, 1.5))


def test_the_later_knowrob_namespace_reads_as_the_earlier(tmp_path):
    """Maps since 2014 name KnowRob's vocabulary http://knowrob.org/kb/knowrob.owl#: the same terms."""
    old = load_map(write(tmp_path / "ias.owl", *ROOM, *FURNITURE))
    new = load_map(write(tmp_path / "org.owl", *ROOM, *FURNITURE, knowrob=KNOWROB_ORG))
    assert [f.name for f in new.furniture] == [f.name for f in old.furniture] == ["cupboard", "oven"]
    assert new.contents.furniture == old.contents.furniture and new.contents.levels == old.contents.levels
    assert new.entity("floor").floor_number == 1 and new.entity("cupboard").room == "kitchen-1"


def test_imports_resolve_to_the_ontology_held_and_others_are_one_warning_with_their_line(tmp_path, caplog):
    imports = ("package://knowrob_common/owl/knowrob.owl", "package://knowrob_srdl/owl/srdl2-comp.owl")
    path = write(tmp_path / "imports.owl", *ROOM, *FURNITURE, imports=imports)
    with caplog.at_level(logging.WARNING):
        semantic_map, store = load_map_with_store(path)
    line = next(n for n, text in enumerate(path.read_text().splitlines(), 1) if "imports rdf:resource=\"package://knowrob_srdl" in text)
    unresolved = [r.getMessage() for r in caplog.records if "srdl2-comp.owl" in r.getMessage()]
    assert len(unresolved) == 1 and unresolved[0].startswith(f"{path}:{line}: owl:imports package://knowrob_srdl/")
    assert not any("knowrob_common" in r.getMessage() for r in caplog.records)
    assert semantic_map.furniture and store.map_onto.imported_ontologies == [store.kb]
    export = tmp_path / "export.owl"
    store.save(export)
    assert "package://" not in export.read_text()  # the export imports what it holds, nothing it does not


def test_individuals_named_in_another_namespace_are_the_maps(tmp_path):
    """The CCRL kitchen names its counter tops in knowrob.owl's namespace: they are the map's, and the places
    generated in front of them are written into the store against them."""
    top = thing("CounterTop205", "&knowrob;CounterTop", (2.0, 0.6, 0.04), about="&knowrob;") + \
        perceived("CounterTop205", 2.5, 1.0, 0.86, about="&knowrob;")
    semantic_map, store = load_map_with_store(write(tmp_path / "ns.owl", *ROOM, top, *FURNITURE))
    assert "CounterTop205" in {f.name for f in semantic_map.furniture}
    place = next(p for p in semantic_map.places if p.in_front_of == "CounterTop205")
    store.save(tmp_path / "export.owl")
    assert load_map(tmp_path / "export.owl").entity(place.name).in_front_of == "CounterTop205"


def test_a_map_without_level_or_room_is_one_room_on_one_level_walled_where_it_has_walls(tmp_path, caplog):
    with caplog.at_level(logging.INFO):
        kitchen = load_map(write(tmp_path / "kitchen.owl", *KITCHEN))
    (floor,), (room,) = kitchen.levels, kitchen.rooms
    assert floor.floor_number == 0 and floor.pose.z == pytest.approx(0.1)  # the walls' bottom
    assert (room.size.depth, room.size.width) == pytest.approx((5.0, 4.0)) and room.level == floor.name
    assert room.types == ("Kitchen",) and "Kitchen, inferred from what it holds: oven" in caplog.text
    assert {f.room for f in kitchen.furniture} == {room.name}
    assert kitchen.contents.inferred[room.name].startswith("made: the map has no room; outline from its walls")
    assert not any(f.name.startswith("wall") for f in kitchen.furniture)  # walls bound the room, they are no furniture


def test_without_walls_the_outline_is_what_the_room_holds_with_the_robots_clearance(tmp_path):
    kitchen = load_map(write(tmp_path / "open.owl", *KITCHEN[2:]))
    room = kitchen.rooms[0]
    # the cupboard and the oven span x 0.1..0.7 and y 0.7..2.3; the room holds them and the floor a place needs
    assert room.pose.x - room.size.depth / 2 == pytest.approx(0.1 - PR2.place_clear_floor)
    assert room.pose.y + room.size.width / 2 == pytest.approx(2.3 + PR2.place_clear_floor)
    assert kitchen.levels[0].pose.z == pytest.approx(0.1)  # the lowest bottom of its furniture


def test_a_room_type_can_be_given_but_only_for_the_room_made(tmp_path):
    path = write(tmp_path / "kitchen.owl", *KITCHEN)
    assert load_map(path, room_type="LaboratoryRoom").rooms[0].types == ("LaboratoryRoom",)
    with pytest.raises(UnknownTermError, match="unknown room type 'Sauna'"):
        load_map(path, room_type="Sauna")
    with pytest.raises(MapError, match="room type 'Kitchen' given, but the map has 25 room"):
        load_map(None, room_type="Kitchen")


def test_a_room_holding_nothing_that_names_its_type_is_untyped_with_a_warning(tmp_path, caplog):
    with caplog.at_level(logging.WARNING):
        bare = load_map(write(tmp_path / "bare.owl", *KITCHEN[2:5]))
    assert bare.rooms[0].types == ("RoomInAConstruction",) and "--room-type" in caplog.text


SIDE_BY_SIDE = (  # two floors drawn 50 m apart in x at one elevation, as eng2 of 2011 draws its floors
    level("ground", 1, 10.0, 10.0, 0.0, (20.0, 20.0, 3.0), "hall-1"),
    level("upper", 2, 60.0, 10.0, 0.0, (20.0, 20.0, 3.0), "lab-2"),
    placed("hall-1", "&knowrob;RoomInAConstruction", (20.0, 20.0, 3.0), 10.0, 10.0, 1.5),
    placed("lab-2", "&knowrob;LaboratoryRoom", (20.0, 20.0, 3.0), 60.0, 10.0, 1.5),
    placed("lift-1", "&knowrob;Elevator", (2.0, 2.0, 2.4), 2.0, 2.0, 1.2),
    placed("lift-2", "&knowrob;Elevator", (2.0, 2.0, 2.4), 52.0, 2.0, 1.2),
    placed("desk-2", "&knowrob;Desk", (1.0, 2.0, 0.75), 65.0, 15.0, 0.375),
)


def test_floors_laid_side_by_side_are_the_maps_floors_and_are_stacked_over_their_shaft(tmp_path, caplog):
    with caplog.at_level(logging.WARNING):
        building = load_map(write(tmp_path / "beside.owl", *SIDE_BY_SIDE))
    assert building.entity("desk-2").level == "upper" and building.entity("desk-2").room == "lab-2"
    assert building.level("ground").offset == (0.0, 0.0, 0.0)
    assert building.level("upper").offset == pytest.approx((-50.0, 0.0, 3.0))  # over the shaft, a storey up
    assert len({e.shaft for e in building.elevators}) == 1
    assert sum("lie side by side at one elevation" in r.getMessage() for r in caplog.records) == 1
    cost = PathCostModel(building).cost(RobotLocation(1, 10.0, 10.0), "upper", (65.0, 15.0))
    assert cost == pytest.approx(math.hypot(8, 8) + 3.0 + math.hypot(13, 13))  # to the lift, one storey, on
    assert building.level_at(Pose(65.0, 15.0, 0.8)).name == "upper"


def test_soma_poses_and_box_shapes_are_individuals_of_their_own(tmp_path):
    """SOMA's quaternion is x y z w: "0 0 0.7071 0.7071" turns the counter top a quarter about z (read w first, it
    would stand on its side)."""
    top = soma_thing("top", "&SOMA;Countertop", "2.5 2.0 0.85", "0.0 0.0 0.7071067811865475 0.7071067811865476",
                     (0.8, 1.6, 0.05))
    kitchen = load_map(write(tmp_path / "soma.owl", *ROOM, top))
    counter = kitchen.entity("top")
    assert kitchen.has_type("top", "CounterTop") and counter.room == "kitchen-1"
    assert (counter.size.depth, counter.size.width, counter.size.height) == (0.8, 1.6, 0.05)
    assert counter.pose.yaw == pytest.approx(math.pi / 2) and counter.pose.z == pytest.approx(0.85)


def test_soma_walls_bound_the_room_made_for_a_map_without_one(tmp_path):
    wall = soma_thing("north", "&SOMA;Wall", "2.5 4.0 1.0", "0.0 0.0 0.7071067811865475 0.7071067811865476",
                      (0.01, 5.0, 2.0))
    room = load_map(write(tmp_path / "soma.owl", wall, *KITCHEN)).rooms[0]
    assert room.pose.y + room.size.width / 2 == pytest.approx(4.005)  # the turned wall's far face


def test_urdf_links_are_posed_by_their_transformations_and_a_mesh_alone_is_no_furniture(tmp_path, caplog):
    """URDF2SEM writes quaternions w x y z ("0.7071 0 0 0.7071": a quarter turn about z), a relativeTo
    transformation is composed onto its parent's, and a link with only a mesh has no box to make furniture of."""
    links = (urdf_link("fridge", "1.0 2.0 0.0", "0.7071 0.0 0.0 0.7071", "&knowrob;IAIFridge", size=(0.6, 0.7, 1.8)),
             urdf_link("shelf", "0.5 0.0 0.9", "1.0 0.0 0.0 0.0", "&knowrob;ShelfInABuilding", size=(0.3, 0.6, 0.02),
                       relative_to="fridge"),
             urdf_link("chair-mesh", "3.0 3.0 0.0", "1.0 0.0 0.0 0.0"))
    with caplog.at_level(logging.WARNING):
        room = load_map(write(tmp_path / "urdf.owl", *ROOM, *links))
    fridge, shelf = room.entity("fridge"), room.entity("shelf")
    assert room.has_type("fridge", "Refrigerator") and fridge.pose.yaw == pytest.approx(math.pi / 2)
    assert (shelf.pose.x, shelf.pose.y, shelf.pose.z) == pytest.approx((1.0, 2.5, 0.9))  # 0.5 along the fridge's x
    assert {f.name for f in room.furniture} == {"fridge", "shelf"} and fridge.room == "kitchen-1"
    assert sum("no box" in r.getMessage() and "chair-mesh" in r.getMessage() for r in caplog.records) == 1


def test_a_link_with_a_mesh_only_still_bounds_the_room_made_for_a_map_without_one(tmp_path):
    made = load_map(write(tmp_path / "links.owl", *FURNITURE, urdf_link("chair-mesh", "3.0 3.0 0.0", "1.0 0.0 0.0 0.0")))
    room = made.rooms[0]
    assert room.pose.y + room.size.width / 2 == pytest.approx(3.0 + PR2.place_clear_floor)


def test_parts_knobs_joints_and_vectors_are_never_searchable_objects(tmp_path):
    joint = thing("slide", "&knowrob;PrismaticJoint", None, link("knowrob:connectedTo-Rigidly", "drawer"),
                  link("knowrob:connectedTo-Rigidly", "front"), link("knowrob:direction", "slide-vector"),
                  '<knowrob:minJointValue rdf:datatype="&xsd;float">0.0</knowrob:minJointValue>'
                  '<knowrob:maxJointValue rdf:datatype="&xsd;float">0.4</knowrob:maxJointValue>')
    vector = thing("slide-vector", "&knowrob;Vector", None, *(
        f'<knowrob:vector{axis} rdf:datatype="&xsd;float">{value}</knowrob:vector{axis}>'
        for axis, value in zip("XYZ", (1.0, 0.0, 0.0))))
    drawer = (placed("drawer", "&knowrob;Drawer", (0.5, 0.5, 0.2), 3.0, 1.0, 0.6, 0.0,
                     link("knowrob:properPhysicalParts", "front")),
              placed("front", "&knowrob;Door", (0.01, 0.5, 0.2), 2.745, 1.0, 0.6, 0.0,
                     link("knowrob:properPhysicalParts", "knob")),
              placed("knob", "&knowrob;ControlKnob", (0.03, 0.03, 0.03), 2.72, 1.0, 0.6), joint, vector)
    kitchen = load_map(write(tmp_path / "parts.owl", *ROOM, *FURNITURE, *drawer))
    assert kitchen.objects == [] and not kitchen.doors
    assert {f.name for f in kitchen.furniture} == {"cupboard", "oven", "drawer"}
    (front,) = kitchen.entity("drawer").parts
    assert front.kind == "drawer" and [f.name for f in front.fixtures] == ["knob"]
    assert front.joint.axis == pytest.approx((-1.0, 0.0, 0.0))  # the map's direction, turned out through the front
    assert (front.joint.lower, front.joint.upper) == (0.0, 0.4)


def test_a_door_is_hinged_on_the_edge_away_from_its_handle_and_opens_out(tmp_path):
    (door,) = load_map(write(tmp_path / "door.owl", *ROOM, *FURNITURE)).entity("cupboard").parts
    assert door.kind == "door" and [f.name for f in door.fixtures] == ["cupboard-handle"]
    assert door.joint.origin == pytest.approx((0.7, 1.3, 0.55))  # the +y edge: the handle is near the -y one
    # turning by a positive angle swings the free edge (at -y of the hinge) out of the cupboard's front (+x)
    assert door.joint.axis == pytest.approx((0.0, 0.0, 1.0))
    assert door.joint.lower is None and door.joint.upper is None  # the map gives no limits


def test_a_box_turned_out_of_the_horizontal_is_held_upright():
    turned = np.eye(4)
    turned[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]  # a quarter about x: a handle bar's height lies along y
    pose, size = upright_box(turned, Size(0.02, 0.03, 0.4))
    assert pose.yaw == pytest.approx(0.0) and (size.depth, size.width, size.height) == pytest.approx((0.02, 0.4, 0.03))
    planar = Pose(1.0, 2.0, 0.5, 0.3)
    assert upright_box(planar.matrix(), Size(1, 2, 3)) == (Pose.from_matrix(planar.matrix()), Size(1, 2, 3))


def test_containers_written_by_the_project_read_back_the_same(tmp_path):
    """A store made from plain map data writes doors, drawers, joints and fixtures in KnowRob's own terms."""
    from knowledge.model import Fixture, Furniture, Joint, Level, MapContents, Part, Room
    from knowledge.owl_store import OwlStore

    floor = Level("l1", 1, Pose(2, 2, 0), Size(4, 4, 3))
    room = Room("r1", ("Kitchen",), None, "l1", Pose(2, 2, 1.5), Size(4, 4, 3))
    handle = Fixture("handle", ("Handle",), Pose(0.73, 0.75, 0.7), Size(0.02, 0.02, 0.2))
    door = Part("door", ("Door",), Pose(0.7, 1.0, 0.55), Size(0.0, 0.6, 0.9),
                Joint("hinge", "hinged", (0.0, 0.0, 1.0), (0.7, 1.3, 0.55), 0.0, 1.6), (handle,))
    front = Fixture("front", ("Door",), Pose(0.7, 2.0, 0.8), Size(0.0, 0.6, 0.2))
    cupboard = Furniture("cupboard", ("Cupboard",), "r1", "l1", Pose(0.4, 1.0, 0.55), Size(0.6, 0.6, 0.9), (door,))
    drawer = Furniture("drawer", ("Drawer",), "r1", "l1", Pose(0.4, 2.0, 0.8), Size(0.6, 0.6, 0.2), (), (front,),
                       Joint("drawer-joint", "prismatic", (1.0, 0.0, 0.0), (0.4, 2.0, 0.8), None, None))
    path = tmp_path / "written.owl"
    OwlStore.from_contents(MapContents("Written", [floor], [room], furniture=[cupboard, drawer])).save(path)
    again = load_map(path)
    assert again.entity("cupboard") == cupboard and again.entity("drawer") == drawer
