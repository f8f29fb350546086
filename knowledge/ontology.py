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

import re
import types
from dataclasses import dataclass
from pathlib import Path

from owlready2 import AllDisjoint, DataProperty, FunctionalProperty, ObjectProperty, Ontology, Thing, ThingClass, World

from knowledge import owlready_internals as owl

KNOWROB_IRI = "http://ias.cs.tum.edu/kb/knowrob.owl#"
# The same vocabulary under the IRI KnowRob has used since 2014 (maps and OMICS exports name the same terms).
KNOWROB_LATER_IRI = "http://knowrob.org/kb/knowrob.owl#"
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
    "Transformation": ("MathematicalThing",),  # a translation and a rotation (URDF-to-semantic-map poses)
    "Vector": ("MathematicalThing",),  # a joint's direction
    "Place": ("SpatialThing-Localized",),
    "Person": ("EnduringThing-Localized",),
    # how parts of furniture are connected: a door's hinge, a drawer's slide
    "Connection-Physical": ("EnduringThing-Localized",),
    "Joint-Physical": ("Connection-Physical",),
    "HingedJoint": ("Joint-Physical",),
    "PrismaticJoint": ("Joint-Physical",),
    # constructions
    "ConstructionArtifact": ("Artifact", "HumanScaleObject"),
    "Building": ("ConstructionArtifact",),
    "WallOfAConstruction": ("ConstructionArtifact",),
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
    "Oven": ("Box-Container", "FurniturePiece"),
    "Dishwasher": ("Box-Container",),
    "Drawer": ("StorageConstruct",),
    "TrashContainer": ("StorageConstruct",),
    "FileCabinet-PieceOfFurniture": ("Cabinet-PieceOfFurniture",),
    "Sink": ("FurniturePiece",),
    "CookingRange": ("FurniturePiece",),
    # movable objects
    "PhysicalDevice": ("Artifact",),
    "Handle": ("PhysicalDevice",),  # on a door or a drawer: what a hand pulls
    "ControlDevice": ("PhysicalDevice",),
    "ControlKnob": ("ControlDevice",),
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
# What is in one of these is behind a door or in a drawer: it is in the container's inside, not on its top.
CLOSED_CONTAINERS = ("Box-Container", "Drawer")
# The closed containers a door closes, and the edge it turns about: what a bare one of these kinds gets where a map
# gives it no door or drawer (knowledge.articulation.bare_container_doors). Most specific first. A refrigerator's and
# a cupboard's door swings about a side edge; a dishwasher's and an oven's falls open about its bottom edge (as the
# YAML schema's `hinge: bottom`). Cabinet-PieceOfFurniture is not among them: its kinds include the file cabinet,
# which drawers close, and how many the map does not say.
DOOR_CLOSED_KINDS: dict[str, str] = {"Refrigerator": "side", "Cupboard": "side", "Dishwasher": "bottom",
                                     "Oven": "bottom"}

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
    "minJointValue": ("Joint-Physical", None),  # rad for a hinge, m for a slide, from closed
    "maxJointValue": ("Joint-Physical", None),
    **{f"vector{axis}": ("Vector", None) for axis in "XYZ"},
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
    "properPhysicalParts": (None, None),  # a cupboard's doors, a door's handle and hinge
    "hingedTo": (None, None),  # between a door and what it is hinged to (maps write it either way round)
    "prismaticallyConnectedTo": (None, None),  # between a drawer and what it slides in
    "connectedTo-Rigidly": ("Joint-Physical", None),  # a joint's two ends
    "direction": ("Joint-Physical", "Vector"),
}
PROJECT_DATA_PROPERTIES: dict[str, tuple[str | None, type | None]] = {
    "personalLogo": ("Person", str),  # the logo on a person's things: Owns(P, Cup) -> HasLogo(Cup, logo)
    "elevatorShaft": ("Elevator", str),  # elevator doors of one shaft share it
    # a container's shelf boards (Furniture.shelves): their top faces' heights above its bottom, space-separated
    "shelfHeights": (None, str),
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


# Other vocabularies' names for the project's classes (SOMA, URDF, srdl2 and KnowRob's own later ones): a class
# of that local name in any namespace is read as the project's class. A class named like one of the project's
# needs no entry (SOMA's Drawer is KnowRob's Drawer); the descriptions SOMA gives a thing (its shape, its
# localization, colour or joint limits) are mathematical things, never things in the map.
CLASS_ALIASES: dict[str, str] = {
    "Countertop": "CounterTop", "DesignedHandle": "Handle", "Wall": "WallOfAConstruction", "Stove": "Oven",
    "Fridge": "Refrigerator", "Room": ROOM_ROOT,
    "RevoluteJoint": "HingedJoint", "ContinuousJoint": "HingedJoint", "RevoluteUrdfJoint": "HingedJoint",
    "ContinuousUrdfJoint": "HingedJoint", "PrismaticUrdfJoint": "PrismaticJoint", "Joint": "Joint-Physical",
    "FixedJoint": "Joint-Physical", "FixedUrdfJoint": "Joint-Physical",
    "6DPose": "Transformation", "Pose": "Transformation",
    **{name: "MathematicalThing" for name in ("Localization", "Shape", "BoxShape", "Color", "ColorRegion",
                                              "JointLimits")},
    "UrdfLink": "SpatialThing-Localized",  # a link of a URDF model: placed, but of no kind of its own
}
_CAMEL_WORDS = re.compile(r"[A-Z]+(?=[A-Z][a-z])|[A-Z]?[a-z]+|[A-Z]+|\d+")


def guess_root(class_name: str) -> str:
    """Where an unknown class from an imported map goes: a room, furniture or a movable object."""
    lowered = class_name.lower()
    if any(word in lowered for word in ("room", "office", "space", "hall", "kitchen", "lab", "corridor")):
        return ROOM_ROOT
    if any(word in lowered for word in ("furniture", "table", "desk", "shelf", "cabinet", "counter", "sofa")):
        return "FurniturePiece"
    return "HumanScaleObject"


def project_class_named(name: str) -> str | None:
    """The project class a class of another vocabulary called `name` is (CLASS_ALIASES), if any."""
    return name if name in CLASS_PARENTS else CLASS_ALIASES.get(name)


def head_word_class(name: str) -> str | None:
    """The project class a compound class name ends in: its head word (IAIFridgeDoorHandle is a Handle,
    IAIFridge a Fridge, that is a Refrigerator); the longest such ending wins."""
    words = _CAMEL_WORDS.findall(name)
    for start in range(1, len(words)):
        found = project_class_named("".join(words[start:]))
        if found is not None:
            return found
    return None


def known_iris() -> frozenset[str]:
    """IRIs of every class the project ontology defines."""
    return frozenset(_class_iri(name) for name in CLASS_PARENTS)


def _class_iri(name: str) -> str:
    return (PROJECT_IRI if name in PROJECT_CLASSES else KNOWROB_IRI) + name


@dataclass(frozen=True)
class FiledClass:
    """A class an imported map uses that the project ontology does not define, and where it was put."""

    name: str
    iri: str
    under: str  # the project class it was made a subclass of
    how: str  # "name": another vocabulary's name for that class (read as it, silently); else "room use",
    #           "head word" or "guess", each worth a warning


def file_unknown_classes(onto: Ontology) -> list[FiledClass]:
    """Put classes an imported map (`onto`) uses but nobody defines under a project class.

    A class named like a project class (or by CLASS_ALIASES) in another namespace is read as that class.
    Else the root is RoomInAConstruction when the map uses an instance as a room (a level hasRooms it, or
    it has a roomNumber), else the class its head word names (head_word_class), else guess_root() from the
    name. owlready2 makes an undeclared rdf:type object a bare class under owl:Thing; it is declared here,
    in the map's ontology, below that class. Classes a map defines under another class are left alone.
    """
    world = onto.world
    known = known_iris()
    used = {row[0] for row in world.sparql("SELECT DISTINCT ?t WHERE { ?s a ?t . }")}
    rooms = {row[0] for row in world.sparql(f"SELECT DISTINCT ?r WHERE {{ ?l <{KNOWROB_IRI}hasRooms> ?r . }}")}
    rooms |= {row[0] for row in world.sparql(f"SELECT DISTINCT ?r WHERE {{ ?r <{KNOWROB_IRI}roomNumber> ?n . }}")}
    candidates = used | set(world.classes())
    candidates |= {parent for cls in list(candidates) if isinstance(cls, ThingClass)
                   for parent in cls.is_a if isinstance(parent, ThingClass)}  # undeclared superclasses too
    filed = []
    for cls in candidates:
        if (not isinstance(cls, ThingClass) or cls.iri in known or cls.is_a != [Thing]
                or cls.iri.startswith(_W3C_PREFIXES)):
            continue
        named = project_class_named(cls.name)
        if named is not None:
            under, how = named, "name"
        elif any(cls in getattr(ind, "is_a", ()) for ind in rooms):
            under, how = ROOM_ROOT, "room use"
        elif (head := head_word_class(cls.name)) is not None:
            under, how = head, "head word"
        else:
            under, how = guess_root(cls.name), "guess"
        owl.add_subclass(onto, cls.storid, world[_class_iri(under)].storid)
        filed.append(FiledClass(cls.name, cls.iri, under, how))
    changed = {f.iri for f in filed}
    for cls in candidates:  # owlready2 rebuilds these classes, and those below them, from the new triples
        if isinstance(cls, ThingClass) and (cls.iri in changed or any(getattr(p, "iri", None) in changed
                                                                      for p in cls.is_a)):
            owl.forget_class(world, cls.storid)
    return sorted(filed, key=lambda f: (f.name, f.iri))


def save_ontology(path: Path | str, world: World | None = None) -> None:
    """Write the bare ontology to RDF/XML (opens in Protégé)."""
    build_ontology(world).save(file=str(path), format="rdfxml")


