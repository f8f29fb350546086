"""The project ontology: KnowRob IRIs, the class hierarchy the queries follow, saving, and HermiT."""
from __future__ import annotations

import owlready2
import pytest
from owlready2 import World

from knowledge.model import Furniture, Level, MapContents, Place, Pose, Room, Size
from knowledge.ontology import KNOWROB_IRI, build_ontology, save_ontology
from knowledge.owl_store import OwlStore, project_hierarchy
from knowledge.reasoning import InconsistentMap, ReasonerUnavailable, check_consistency


def test_classes_and_properties_carry_knowrob_iris():
    onto = build_ontology()
    for name in ("Building", "LevelOfAConstruction", "RoomInAConstruction", "FastFoodRestaurantSpace", "Elevator",
                 "Place", "DrinkingMug", "SemanticMapPerception", "RotationMatrix3D", "Chair-PieceOfFurniture",
                 "Bowl-Eating", "Laboratory", "AuditoriumRoom"):
        assert isinstance(onto.world[KNOWROB_IRI + name], owlready2.ThingClass), name
    for name in ("floorNumber", "roomNumber", "widthOfObject", "m03", "hasLogo"):
        assert isinstance(onto.world[KNOWROB_IRI + name], owlready2.DataPropertyClass), name
    for name in ("hasLevels", "hasRooms", "inLevel", "inRoom", "workplaceOf", "objectActedOn", "eventOccursAt",
                 "startTime", "inFrontOf-Generally", "in-ContGeneric", "on-Physical"):
        assert isinstance(onto.world[KNOWROB_IRI + name], owlready2.ObjectPropertyClass), name


@pytest.mark.parametrize("child, ancestor", [
    ("FastFoodRestaurantSpace", "RestaurantSpace"), ("LectureHall", "Classroom"), ("ProfessorsOffice", "OfficeRoom"),
    ("ConferenceRoom", "MeetingSpace"), ("DrinkingMug", "Cup"), ("Hallway", "RoomInAConstruction"),
    ("KitchenTable", "Table-PieceOfFurniture"), ("Refrigerator", "StorageConstruct"),
])
def test_type_queries_follow_the_hierarchy(child, ancestor):
    hierarchy = project_hierarchy()
    assert hierarchy.is_a(child, ancestor) and not hierarchy.is_a(ancestor, child)


def test_omics_laboratory_is_not_the_maps_laboratory_room():
    hierarchy = project_hierarchy()
    assert not hierarchy.is_a("Laboratory", "LaboratoryRoom") and not hierarchy.is_a("LaboratoryRoom", "Laboratory")
    assert "Laboratory" in hierarchy.subclasses_of("RoomInAConstruction")


def test_the_saved_ontology_parses_again_with_the_same_hierarchy(tmp_path):
    path = tmp_path / "objsearch.owl"
    save_ontology(path)
    text = path.read_text()
    assert text.startswith("<?xml") and "owl:Class" in text
    world = World()
    world.get_ontology(path.as_uri()).load()
    assert set(world[KNOWROB_IRI + "LectureHall"].is_a) == {world[KNOWROB_IRI + "Classroom"],
                                                             world[KNOWROB_IRI + "PersonAssemblyRoom"]}


def _tiny(room_types: tuple[str, ...]) -> MapContents:
    level = Level("l1", 1, Pose(5, 5, 0), Size(10, 10, 3))
    room = Room("r1", room_types, "1", "l1", Pose(5, 5, 1.5), Size(10, 10, 3))
    table = Furniture("t1", ("Table-PieceOfFurniture",), "r1", "l1", Pose(5, 5, 0.37), Size(1, 1, 0.74))
    return MapContents("Tiny", [level], [room], furniture=[table], places=[Place("p1", "r1", "l1", Pose(5, 4, 0), "t1")])


def test_hermit_accepts_a_sound_map_and_names_the_culprit_of_a_contradictory_one():
    assert check_consistency(OwlStore.from_contents(_tiny(("LaboratoryRoom", "Kitchen")))).inferred_types == {}
    with pytest.raises(InconsistentMap, match=r"r1 \(ContainerArtifact and SpaceInAHOC\)"):
        check_consistency(OwlStore.from_contents(_tiny(("Kitchen", "Refrigerator"))))


def test_without_java_the_reasoner_says_so_in_one_line(monkeypatch):
    monkeypatch.setattr(owlready2, "JAVA_EXE", "/nonexistent/java")
    with pytest.raises(ReasonerUnavailable) as caught:
        check_consistency(OwlStore.from_contents(_tiny(("Kitchen",))))
    assert "needs Java" in str(caught.value) and "\n" not in str(caught.value)
