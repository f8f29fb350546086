"""The project's own OWL ontology, defined in Python with owlready2.

Classes and properties carry KnowRob's IRIs (`http://ias.cs.tum.edu/kb/knowrob.owl#`) so that
KnowRob-era semantic maps (e.g. eng2.owl) load against it unchanged. The hierarchy follows
KnowRob's where the project needs it, cut short at a few intermediate classes. Two deliberate
differences: RestaurantSpace and Hallway are also RoomInAConstruction (KnowRob files them under
MultiRoomUnit / SpaceInAHOC only), because the project searches them like any room; and OMICS's
`Laboratory` is kept apart from the maps' `LaboratoryRoom`, as in the data.
Properties the project adds beyond KnowRob's vocabulary (a person's logo, an object's owner,
an elevator's call panel and doorway) live in the project namespace PROJECT_IRI.
"""
from __future__ import annotations

import logging
import types
from pathlib import Path

from owlready2 import AllDisjoint, DataProperty, FunctionalProperty, ObjectProperty, Ontology, Thing, ThingClass, World
from owlready2.base import owl_class, rdf_type, rdfs_subclassof

log = logging.getLogger(__name__)

KNOWROB_IRI = "http://ias.cs.tum.edu/kb/knowrob.owl#"
PROJECT_IRI = "http://objsearch.example.org/kb/objsearch.owl#"

# Class name -> parent class names, parents before children ("Thing" = owl:Thing).
CLASS_PARENTS: dict[str, tuple[str, ...]] = {
    # upper levels
    "SpatialThing": ("Thing",),
    "SpatialThing-Localized": ("SpatialThing",),
    "EnduringThing-Localized": ("SpatialThing-Localized",),
    "HumanScaleObject": ("EnduringThing-Localized",),
    "InanimateObject": ("EnduringThing-Localized",),
    "Artifact": ("InanimateObject",),
    "TemporalThing": ("Thing",),
    "TemporallyExtendedThing": ("TemporalThing",),
    "TimePoint": ("TemporallyExtendedThing",),
    "Event": ("TemporallyExtendedThing",),
    "VisualPerception": ("Event",),
    "SemanticMapPerception": ("VisualPerception",),
    "MathematicalThing": ("Thing",),
    "Matrix": ("MathematicalThing",),
    "RotationMatrix3D": ("Matrix",),
    "InformationBearingThing": ("Thing",),
    "Map": ("InformationBearingThing",),
    "SemanticEnvironmentMap": ("Map",),
    "Place": ("SpatialThing-Localized",),
    "Person": ("EnduringThing-Localized",),
    # constructions
    "ConstructionArtifact": ("Artifact", "HumanScaleObject"),
    "Building": ("ConstructionArtifact",),
    "SpaceInAHOC": ("ConstructionArtifact",),
    "LevelOfAConstruction": ("SpaceInAHOC",),
    "MultiRoomUnit": ("SpaceInAHOC",),
    "RoomInAConstruction": ("SpaceInAHOC",),
    "PersonAssemblyRoom": ("RoomInAConstruction",),
    "Kitchen": ("RoomInAConstruction",),
    "OfficeRoom": ("RoomInAConstruction",),
    "ProfessorsOffice": ("OfficeRoom",),
    "LaboratoryRoom": ("RoomInAConstruction",),
    "Laboratory": ("RoomInAConstruction",),
    "Classroom": ("RoomInAConstruction",),
    "LectureHall": ("Classroom", "PersonAssemblyRoom"),
    "AuditoriumRoom": ("PersonAssemblyRoom",),
    "MeetingSpace": ("PersonAssemblyRoom",),
    "ConferenceRoom": ("MeetingSpace",),
    "LockerRoom": ("RoomInAConstruction",),
    "RestaurantSpace": ("MultiRoomUnit", "RoomInAConstruction"),
    "FastFoodRestaurantSpace": ("RestaurantSpace",),
    "Hallway": ("RoomInAConstruction",),
    "UtilityRoom": ("RoomInAConstruction",),
    "StorageRoom": ("RoomInAConstruction",),
    "Workshop": ("RoomInAConstruction",),
    "ServerRoom": ("RoomInAConstruction",),
    "ControlRoom": ("RoomInAConstruction",),
    "BedRoom": ("RoomInAConstruction",),
    "LivingRoom": ("RoomInAConstruction",),
    "Bathroom": ("RoomInAConstruction",),
    "HospitalRoom": ("RoomInAConstruction",),
    "PortalCovering": ("EnduringThing-Localized",),
    "Door": ("PortalCovering",),
    "MechanicalDevice": ("HumanScaleObject",),
    "Elevator": ("MechanicalDevice", "ConstructionArtifact"),
    "CashRegister": ("MechanicalDevice",),
    "ElevatorCallPanel": ("MechanicalDevice",),  # project class (PROJECT_IRI)
    "Doorway": ("SpaceInAHOC",),
    "ElevatorDoorway": ("Doorway",),  # where an elevator's car is entered on one level
    # furniture
    "FurniturePiece": ("Artifact", "HumanScaleObject"),
    "Object-SupportingFurniture": ("FurniturePiece",),
    "Table-PieceOfFurniture": ("Object-SupportingFurniture",),
    "EatingTable": ("Table-PieceOfFurniture",),
    "KitchenTable": ("EatingTable",),
    "Desk": ("Table-PieceOfFurniture",),
    "CounterTop": ("Object-SupportingFurniture",),
    "Person-SupportingFurniture": ("Object-SupportingFurniture",),
    "Chair-PieceOfFurniture": ("Person-SupportingFurniture",),
    "Bed-PieceOfFurniture": ("Person-SupportingFurniture",),
    "ContainerArtifact": ("Artifact",),
    "StorageConstruct": ("ContainerArtifact",),
    "StorageConstructInABuilding": ("StorageConstruct",),
    "ShelfInABuilding": ("StorageConstructInABuilding",),
    "Box-Container": ("StorageConstruct",),
    "Cupboard": ("Box-Container",),
    "Cabinet-PieceOfFurniture": ("Box-Container",),
    "Refrigerator": ("Box-Container",),
    "Drawer": ("StorageConstruct",),
    "TrashContainer": ("StorageConstruct",),
    # movable objects
    "PhysicalDevice": ("Artifact",),
    "FoodVessel": ("ContainerArtifact",),
    "DrinkingVessel": ("FoodVessel",),
    "Cup": ("DrinkingVessel",),
    "DrinkingMug": ("Cup",),
    "EatingVessel": ("FoodVessel",),
    "Bowl-Eating": ("EatingVessel",),
    "Tray": ("ContainerArtifact", "PhysicalDevice"),
    "CookingVessel": ("PhysicalDevice",),
    "Kettle": ("CookingVessel",),
    "HandTool": ("PhysicalDevice",),
    "Knife": ("HandTool",),
    "CleaningImplement": ("PhysicalDevice",),
    "Sponge-CleaningImplement": ("CleaningImplement",),
    "EdibleStuff": ("EnduringThing-Localized",),
    "FoodOrDrink": ("EdibleStuff",),
    "Food-ReadyToEat": ("FoodOrDrink",),
    "Sandwich": ("Food-ReadyToEat",),
}

PROJECT_CLASSES = frozenset({"ElevatorCallPanel"})
_W3C_PREFIXES = ("http://www.w3.org/",)  # owl:NamedIndividual & co. are never "unknown classes"

# Kinds no individual can belong to together (the reasoner's consistency check rests on these).
DISJOINT_GROUPS: tuple[tuple[str, ...], ...] = (
    ("SpaceInAHOC", "FurniturePiece", "Place", "Person", "Event", "Matrix", "TimePoint", "Map"),
    ("SpaceInAHOC", "ContainerArtifact", "EdibleStuff", "Person"),
)

# Roots that decide what an individual is in a map (see owl_store.contents_from_world).
ROOM_ROOT = "RoomInAConstruction"
FURNITURE_ROOTS = ("FurniturePiece", "StorageConstruct", "ConstructionArtifact", "MechanicalDevice")

# name -> (domain, range); range is a Python type for data properties, a class name for object ones.
# Data properties are functional (one value each); object properties may take several. Numeric
# properties get no range: KnowRob's maps type them xsd:float while owlready2 writes Python floats as
# xsd:decimal, and HermiT rightly holds the two disjoint, so any range would make one side inconsistent.
DATA_PROPERTIES: dict[str, tuple[str | None, type | None]] = {
    "floorNumber": ("LevelOfAConstruction", str),
    "roomNumber": ("RoomInAConstruction", str),
    "widthOfObject": (None, None),
    "depthOfObject": (None, None),
    "heightOfObject": (None, None),
    "hasLogo": (None, str),
    **{f"m{i}{j}": ("RotationMatrix3D", None) for i in range(4) for j in range(4)},
}
OBJECT_PROPERTIES: dict[str, tuple[str | None, str | None]] = {
    "hasLevels": ("ConstructionArtifact", "LevelOfAConstruction"),
    "hasRooms": ("ConstructionArtifact", "RoomInAConstruction"),
    "inLevel": (None, "LevelOfAConstruction"),
    "inRoom": (None, "RoomInAConstruction"),
    "workplaceOf": ("RoomInAConstruction", "Person"),
    "objectActedOn": ("Event", None),
    "eventOccursAt": ("Event", None),  # KnowRob's maps point it at a RotationMatrix3D
    "startTime": ("TemporallyExtendedThing", "TimePoint"),
    "describedInMap": (None, "Map"),
    "inFrontOf-Generally": (None, None),
    "in-ContGeneric": (None, None),
    "on-Physical": (None, None),
}
PROJECT_DATA_PROPERTIES: dict[str, tuple[str | None, type | None]] = {
    "personalLogo": ("Person", str),  # the logo on a person's things: Owns(P, Cup) -> HasLogo(Cup, logo)
    "elevatorShaft": ("Elevator", str),  # elevator doors of one shaft share it
}
PROJECT_OBJECT_PROPERTIES: dict[str, tuple[str | None, str | None]] = {
    "ownedBy": (None, "Person"),
    "callPanelOf": ("ElevatorCallPanel", "Elevator"),
    "doorwayOf": ("ElevatorDoorway", "Elevator"),
}


def build_ontology(world: World | None = None) -> Ontology:
    """Create the project ontology (classes and properties) in `world` (a fresh World by default)."""
    world = world if world is not None else World()
    onto = world.get_ontology(KNOWROB_IRI)
    project = onto.get_namespace(PROJECT_IRI)
    with onto:
        classes: dict[str, ThingClass] = {"Thing": Thing}
        for name, parents in CLASS_PARENTS.items():
            namespace = project if name in PROJECT_CLASSES else onto
            with namespace:
                classes[name] = types.new_class(name, tuple(classes[p] for p in parents))
        for table, namespace, kind in ((DATA_PROPERTIES, onto, DataProperty),
                                       (PROJECT_DATA_PROPERTIES, project, DataProperty)):
            for name, (domain, range_) in table.items():
                with namespace:
                    prop = types.new_class(name, (kind, FunctionalProperty))
                if domain:
                    prop.domain = [classes[domain]]
                if range_:
                    prop.range = [range_]
        for table, namespace in ((OBJECT_PROPERTIES, onto), (PROJECT_OBJECT_PROPERTIES, project)):
            for name, (domain, range_) in table.items():
                with namespace:
                    prop = types.new_class(name, (ObjectProperty,))
                if domain:
                    prop.domain = [classes[domain]]
                if range_:
                    prop.range = [classes[range_]]
        for group in DISJOINT_GROUPS:
            AllDisjoint([classes[name] for name in group])
    return onto


def guess_root(class_name: str) -> str:
    """Where an unknown class from an imported map goes: a room, furniture or a movable object."""
    lowered = class_name.lower()
    if any(word in lowered for word in ("room", "office", "space", "hall", "kitchen", "lab", "corridor")):
        return ROOM_ROOT
    if any(word in lowered for word in ("furniture", "table", "desk", "shelf", "cabinet", "counter", "sofa")):
        return "FurniturePiece"
    return "HumanScaleObject"


def known_iris() -> frozenset[str]:
    """IRIs of every class the project ontology defines."""
    return frozenset((PROJECT_IRI if name in PROJECT_CLASSES else KNOWROB_IRI) + name for name in CLASS_PARENTS)


def file_unknown_classes(onto: Ontology) -> list[str]:
    """Put classes an imported map (`onto`) uses but nobody defines under a root, warning for each.

    The root is RoomInAConstruction when the map uses an instance as a room (a level hasRooms it, or it
    has a roomNumber), else guess_root() from the name. owlready2 makes an undeclared rdf:type object a
    bare class under owl:Thing; it is declared here, in the map's ontology, below that root. Classes a
    map defines under one of ours are left alone.
    """
    world = onto.world
    known = known_iris()
    used = {row[0] for row in world.sparql("SELECT DISTINCT ?t WHERE { ?s a ?t . }")}
    rooms = {row[0] for row in world.sparql(f"SELECT DISTINCT ?r WHERE {{ ?l <{KNOWROB_IRI}hasRooms> ?r . }}")}
    rooms |= {row[0] for row in world.sparql(f"SELECT DISTINCT ?r WHERE {{ ?r <{KNOWROB_IRI}roomNumber> ?n . }}")}
    filed = []
    for cls in used | set(world.classes()):
        if (not isinstance(cls, ThingClass) or cls.iri in known or cls.is_a != [Thing]
                or cls.iri.startswith(_W3C_PREFIXES)):
            continue
        used_as_room = any(cls in getattr(ind, "is_a", ()) for ind in rooms)
        root = ROOM_ROOT if used_as_room else guess_root(cls.name)
        log.warning("class %s is not in the project ontology; filing it under %s", cls.iri, root)
        onto._add_obj_triple_spo(cls.storid, rdf_type, owl_class)
        onto._add_obj_triple_spo(cls.storid, rdfs_subclassof, world[KNOWROB_IRI + root].storid)
        world._entities.pop(cls.storid, None)  # owlready2 rebuilds the class from the new triples
        filed.append(cls.name)
    return sorted(filed)


def save_ontology(path: Path | str, world: World | None = None) -> None:
    """Write the bare ontology to RDF/XML (opens in Protégé)."""
    build_ontology(world).save(file=str(path), format="rdfxml")


