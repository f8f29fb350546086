"""The store of record: an owlready2 World holding the project ontology and a map's individuals.

MapContents go in as KnowRob-style individuals (every pose as a SemanticMapPerception event with a
RotationMatrix3D and a `timepoint_<seconds>` TimePoint, inRoom/inLevel asserted from the computed
relations), and come back out of any world in that shape, which is also how KnowRob maps such as
eng2 are read. Individuals are created in batches straight into the quadstore (no per-individual
reasoning), so a 1000-room building loads in seconds.
"""
from __future__ import annotations

import logging
import os
import tempfile
from dataclasses import astuple, dataclass
from functools import lru_cache
from pathlib import Path
from typing import Iterable

import numpy as np
from owlready2 import Ontology, Thing, ThingClass, World

from knowledge.articulation import Articulation, articulate
from knowledge.import_notes import ImportNotes
from knowledge.knowrob_conventions import TIMEPOINT_PREFIX, ConventionReading, read_conventions, time_of
from knowledge.map_errors import MapError
from knowledge.map_layout import SHAFT_GRID, WALL_CLASS, Layout, Placed, lay_out
from knowledge import owlready_internals as owl
from knowledge.model import (
    Elevator,
    Fixture,
    Part,
    Furniture,
    Level,
    MapContents,
    ObjectInstance,
    PerceptionEvent,
    Person,
    Place,
    Pose,
    Room,
    Size,
    upright_box,
)
from knowledge.ontology import FURNITURE_ROOTS, KNOWROB_IRI, PROJECT_IRI, ROOM_ROOT, build_ontology
from knowledge.semantic_map import SemanticMap, TypeHierarchy

log = logging.getLogger(__name__)

DEFAULT_MAP_IRI = "http://objsearch.example.org/maps/"
THIN_ARTIFACT = 0.02  # ConstructionArtifacts thinner than this are floor plates, not furniture


def hierarchy_from_world(world: World) -> TypeHierarchy:
    """Class name -> names of all its superclasses (itself included), from the world's class hierarchy."""
    ancestors = {}
    for cls in world.classes():
        ancestors[cls.name] = frozenset(a.name for a in cls.ancestors() if a is not Thing)
    return TypeHierarchy(ancestors)


@lru_cache(maxsize=1)
def project_hierarchy() -> TypeHierarchy:
    """The hierarchy of the bare project ontology (built once per process)."""
    return hierarchy_from_world(build_ontology().world)


def _time_name(time: float) -> str:
    return f"{TIMEPOINT_PREFIX}{int(time)}" if float(time).is_integer() else f"{TIMEPOINT_PREFIX}{time:.3f}"


class _Batch:
    """Triples for the map ontology, written with one executemany per table.

    Creating the ~250,000 triples of a 1000-room building through owlready2's attribute API takes
    ~15 s; inserting them into its quadstore in bulk takes a fraction of that.
    """

    def __init__(self, store: "OwlStore"):
        self.store = store
        self.onto = store.map_onto
        self.c = owl.context_of(self.onto)
        self.objs: list[owl.ObjectTriple] = []
        self.datas: list[owl.DataTriple] = []

    def individual(self, name: str, classes: Iterable[str]) -> int:
        s = owl.storid(self.onto, self.onto.base_iri + _iri_safe(name))
        self.objs.append((self.c, s, owl.rdf_type, owl.owl_named_individual))
        self.objs.extend((self.c, s, owl.rdf_type, self.store._term(t)) for t in classes)
        return s

    def link(self, s: int, prop: str, o: int) -> None:
        self.objs.append((self.c, s, self.store._term(prop), o))

    def value(self, s: int, prop: str, value: object) -> None:
        self.datas.append((self.c, s, self.store._term(prop), *owl.literal(value)))

    def flush(self) -> None:
        owl.insert_triples(self.onto.world, self.objs, self.datas)
        self.objs, self.datas = [], []


@dataclass
class OwlStore:
    """A World with the ontology (`kb`) and the map's individuals (in `map_onto`)."""

    world: World
    kb: Ontology
    map_onto: Ontology

    def __post_init__(self) -> None:
        self._storids: dict[str, int] = {}  # entity name -> storid of its individual
        self._semantic_map: SemanticMap | None = None
        self._map_storid: int | None = None
        self._terms: dict[str, int] = {}  # class/property name -> storid
        self._loaded: dict[str, int] | None = None  # name -> storid of the individuals of a loaded map

    @classmethod
    def empty(cls, map_iri: str = DEFAULT_MAP_IRI + "map.owl#") -> "OwlStore":
        kb = build_ontology(World())
        return cls(kb.world, kb, kb.world.get_ontology(map_iri))

    @classmethod
    def from_contents(cls, contents: MapContents) -> "OwlStore":
        store = cls.empty(DEFAULT_MAP_IRI + _iri_safe(contents.name) + ".owl#")
        store.add_contents(contents)
        return store

    # --- writing ---------------------------------------------------------------------------
    def _class(self, name: str) -> ThingClass:
        cls = self.world[KNOWROB_IRI + name] or self.world[PROJECT_IRI + name]
        if cls is None:
            raise MapError(None, f"unknown OWL class '{name}'")
        return cls

    def _prop(self, name: str):
        return self.world[KNOWROB_IRI + name] or self.world[PROJECT_IRI + name]

    def _term(self, name: str) -> int:
        """Storid of an ontology class or property, by name."""
        if name not in self._terms:
            entity = self.world[KNOWROB_IRI + name] or self.world[PROJECT_IRI + name]
            if entity is None:
                raise MapError(None, f"unknown OWL class or property '{name}'")
            self._terms[name] = entity.storid
        return self._terms[name]

    def add_contents(self, contents: MapContents) -> None:
        """Write every entity of `contents` as individuals, relations asserted, poses as events."""
        time = min((e.time for e in contents.events), default=0.0)
        b = _Batch(self)
        self._map_storid = b.individual(f"SemanticEnvironmentMap-{contents.name}", ("SemanticEnvironmentMap",))
        building = b.individual(contents.name, ("Building",))
        for level in contents.levels:
            b.link(building, "hasLevels", self._level(b, level, time))
        for room in contents.rooms:
            self._room(b, room, time)
        for piece in (*contents.furniture, *contents.doors):
            s = self._entity(b, piece.name, piece.types, piece.size)
            self._locate(b, s, piece.room, piece.level)
            self._perceive(b, s, piece.name, piece.pose, time)
            for thing in (*piece.fixtures, *piece.parts, *(f for part in piece.parts for f in part.fixtures)):
                part = self._entity(b, thing.name, thing.types, thing.size)
                self._perceive(b, part, thing.name, thing.pose, time)
        for piece in contents.furniture:
            self._articulation(b, piece, time)
            self._shelves(b, piece)
        for elevator in contents.elevators:
            s = self._entity(b, elevator.name, ("Elevator",), elevator.size)
            b.value(s, "elevatorShaft", elevator.shaft)
            self._locate(b, s, None, elevator.level)
            self._perceive(b, s, elevator.name, elevator.pose, time)
            if elevator.panel is not None:
                panel = self._entity(b, f"{elevator.name}-panel", ("ElevatorCallPanel",), None)
                b.link(panel, "callPanelOf", s)
                self._perceive(b, panel, f"{elevator.name}-panel", elevator.panel, time)
            self._doorway(b, elevator, time)
        for place in contents.places:
            self._place(b, place, time)
        for person in contents.people:
            s = b.individual(person.name, ("Person",))
            self._storids[person.name] = s
            if person.logo:
                b.value(s, "personalLogo", person.logo)
            if person.workplace:
                b.link(self._storids[person.workplace], "workplaceOf", s)
        for instance in contents.objects:
            self._object(b, instance)
        for event in contents.events:
            self._perceive(b, self._storids[event.object_name], event.object_name, event.pose, event.time,
                           event.name)
        b.flush()

    def add_inferred(self, places: Iterable[Place], elevators: Iterable[Elevator], panels: dict[str, str],
                     made: Iterable[Level | Room] = (), furniture: Iterable[Furniture] = ()) -> None:
        """Write what an importer inferred about a map's own individuals: generated places, the doorways of
        elevators (`Elevator.entrance`), the map's individuals found to be call panels (`panels`: elevator name
        -> the panel individual's name), which become ElevatorCallPanels of those elevators, the level and room
        made for a map without them, and how the doors and drawers of `furniture` move (`_articulation`)."""
        events = self.world.sparql(f"SELECT ?t WHERE {{ ?e <{KNOWROB_IRI}startTime> ?t . }}")
        time = min((time_of(_local_name(t)) for (t,) in events if t is not None), default=0.0)
        b = _Batch(self)
        maps = list(self._class("SemanticEnvironmentMap").instances())
        self._map_storid = maps[0].storid if maps else None
        for entity in sorted(made, key=lambda e: not isinstance(e, Level)):
            (self._level if isinstance(entity, Level) else self._room)(b, entity, time)
        for place in places:
            self._place(b, place, time)
        for elevator in elevators:
            self._doorway(b, elevator, time)
        for elevator_name, panel_name in panels.items():
            panel = self._storid(panel_name)
            b.objs.append((b.c, panel, owl.rdf_type, self._term("ElevatorCallPanel")))
            b.link(panel, "callPanelOf", self._storid(elevator_name))
        for piece in furniture:
            self._articulation(b, piece, time)
            self._shelves(b, piece)
        b.flush()

    def _level(self, b: _Batch, level: Level, time: float) -> int:
        s = self._entity(b, level.name, ("LevelOfAConstruction",), level.size)
        b.value(s, "floorNumber", str(level.floor_number))
        # KnowRob poses a level at its box centre; Level.pose.z is the floor
        self._perceive(b, s, level.name, Pose(level.pose.x, level.pose.y, level.pose.z + level.size.height / 2,
                                              level.pose.yaw), time)
        return s

    def _room(self, b: _Batch, room: Room, time: float) -> None:
        s = self._entity(b, room.name, room.types, room.size)
        if room.room_number is not None:
            b.value(s, "roomNumber", room.room_number)
        b.link(self._storid(room.level), "hasRooms", s)
        self._locate(b, s, None, room.level)
        self._perceive(b, s, room.name, room.pose, time)

    def _articulation(self, b: _Batch, piece: Furniture, time: float) -> None:
        """A piece's fixtures, doors and drawers as its properPhysicalParts, and their joints in KnowRob's terms:
        a HingedJoint or PrismaticJoint `connectedTo-Rigidly` to both ends (the piece alone for a piece that moves
        itself), `hingedTo` / `prismaticallyConnectedTo` from the piece to the part, the map's limits, and the axis as
        a `direction` Vector and the origin as the joint's pose where the map gives neither (so that the export
        reads back with the same joints). The individuals of a loaded map are its own, in whatever namespace."""
        body = self._storid(piece.name)
        for fixture in piece.fixtures:
            b.link(body, "properPhysicalParts", self._storid(fixture.name))
        moves = [(part.joint, self._made(b, part, time)) for part in piece.parts]
        moves += [(piece.joint, None)] if piece.joint is not None else []
        for part in piece.parts:
            for fixture in part.fixtures:
                b.link(self._storid(part.name), "properPhysicalParts", self._made(b, fixture, time))
        for joint, part in moves:
            kind = "HingedJoint" if joint.kind == "hinged" else "PrismaticJoint"
            s = self._find(joint.name)
            if s is None:
                s = self._entity(b, joint.name, (kind,), None)
            else:
                b.objs.append((b.c, s, owl.rdf_type, self._term(kind)))
            b.link(s, "connectedTo-Rigidly", body)
            if part is not None:
                b.link(s, "connectedTo-Rigidly", part)
                b.link(body, "properPhysicalParts", part)
                b.link(body, "hingedTo" if joint.kind == "hinged" else "prismaticallyConnectedTo", part)
            for prop, value in (("minJointValue", joint.lower), ("maxJointValue", joint.upper)):
                if value is not None and not self._has(s, prop):
                    b.value(s, prop, float(value))
            if not self._has(s, "direction"):
                vector = self._entity(b, f"{joint.name}-direction", ("Vector",), None)
                for axis, value in zip("XYZ", joint.axis):
                    b.value(vector, f"vector{axis}", float(value))
                b.link(s, "direction", vector)
            if not owl.has_object_triple(self.world, None, self._term("objectActedOn"), s):
                self._perceive(b, s, joint.name, Pose(*joint.origin), time)

    def _shelves(self, b: _Batch, piece: Furniture) -> None:
        """A piece's shelf boards (`shelfHeights`, exact), so that an export reads back with them: a building YAML's,
        and those the import made for a bare closed container (knowledge.articulation.made_shelves)."""
        s = self._storid(piece.name)
        if piece.shelves and not self._has(s, "shelfHeights"):
            b.value(s, "shelfHeights", " ".join(repr(float(h)) for h in piece.shelves))

    def _made(self, b: _Batch, thing: Part | Fixture, time: float) -> int:
        """The individual of a door, drawer or fixture: the map's own, else one made with its box (a door the import
        made for a bare closed container, knowledge.articulation.bare_container_doors, and its handle)."""
        s = self._find(thing.name)
        if s is None:
            s = self._entity(b, thing.name, thing.types, thing.size)
            self._perceive(b, s, thing.name, thing.pose, time)
        return s

    def _has(self, s: int, prop: str) -> bool:
        """Does individual `s` have a value of the property (an object or a literal)?"""
        p = self._term(prop)
        return owl.has_object_triple(self.world, s, p) or owl.has_data_triple(self.world, s, p)

    def _storid(self, name: str) -> int:
        """The storid of a named individual of the map (written by this store or loaded from a file), in
        whatever namespace the map names it (the CCRL kitchen's are in knowrob.owl's)."""
        storid = self._find(name)
        if storid is None:
            raise MapError(None, f"no individual '{name}' in the map")
        return storid

    def _find(self, name: str) -> int | None:
        if name not in self._storids:
            individual = self.map_onto[_iri_safe(name)]
            if individual is None:
                if self._loaded is None:  # the map's own individuals, in any namespace, indexed once
                    self._loaded = {}
                    for ind in self.world.individuals():
                        self._loaded.setdefault(ind.name, ind.storid)
                if name not in self._loaded:
                    return None
                self._storids[name] = self._loaded[name]
            else:
                self._storids[name] = individual.storid
        return self._storids[name]

    def _place(self, b: _Batch, place: Place, time: float) -> None:
        s = self._entity(b, place.name, ("Place",), None)
        self._locate(b, s, place.room, place.level)
        if place.in_front_of:
            b.link(s, "inFrontOf-Generally", self._storid(place.in_front_of))
        self._perceive(b, s, place.name, place.pose, time)

    def _doorway(self, b: _Batch, elevator: Elevator, time: float) -> None:
        """The ElevatorDoorway where the car of `elevator` is entered, if the map says where."""
        if elevator.entrance is not None:
            doorway = self._entity(b, f"{elevator.name}-doorway", ("ElevatorDoorway",), None)
            b.link(doorway, "doorwayOf", self._storid(elevator.name))
            self._perceive(b, doorway, f"{elevator.name}-doorway", elevator.entrance, time)

    def _entity(self, b: _Batch, name: str, types: Iterable[str], size: Size | None) -> int:
        s = b.individual(name, types)
        if size is not None:
            for prop, value in (("depthOfObject", size.depth), ("widthOfObject", size.width),
                                ("heightOfObject", size.height)):
                b.value(s, prop, float(value))
        if self._map_storid is not None:
            b.link(s, "describedInMap", self._map_storid)
        self._storids[name] = s
        return s

    def _locate(self, b: _Batch, s: int, room: str | None, level: str | None) -> None:
        if room:
            b.link(s, "inRoom", self._storid(room))
        if level:
            b.link(s, "inLevel", self._storid(level))

    def _perceive(self, b: _Batch, s: int, name: str, pose: Pose, time: float, event_name: str | None = None) -> None:
        stamp = _time_name(time)
        event_name = event_name or f"SemanticMapPerception-{name}-{stamp}"
        matrix = b.individual(f"RotationMatrix3D-{event_name}", ("RotationMatrix3D",))  # one per event
        for (i, j), value in np.ndenumerate(pose.matrix()):
            b.value(matrix, f"m{i}{j}", float(value))
        event = b.individual(event_name, ("SemanticMapPerception",))
        b.link(event, "objectActedOn", s)
        b.link(event, "eventOccursAt", matrix)
        b.link(event, "startTime", b.individual(stamp, ("TimePoint",)))

    def _object(self, b: _Batch, instance: ObjectInstance) -> None:
        s = self._entity(b, instance.name, instance.types, instance.size)
        if instance.logo:
            b.value(s, "hasLogo", instance.logo)
        if instance.owner:
            b.link(s, "ownedBy", self._storids[instance.owner])

    def add_object(self, instance: ObjectInstance) -> None:
        """A newly known object (its pose arrives as perception events)."""
        b = _Batch(self)
        self._object(b, instance)
        b.flush()

    def add_event(self, event: PerceptionEvent) -> None:
        """Write one perception event (the SemanticMap.subscribe listener).

        An object the map learnt of after the store was filled is written first.
        """
        if self._find(event.object_name) is None:
            if self._semantic_map is not None and isinstance(
                    instance := self._semantic_map.entity(event.object_name), ObjectInstance):
                self.add_object(instance)
            else:
                raise MapError(None, f"perception of unknown individual '{event.object_name}'")
        b = _Batch(self)
        self._perceive(b, self._storids[event.object_name], event.object_name, event.pose, event.time, event.name)
        b.flush()

    def attach(self, semantic_map: SemanticMap) -> None:
        """Keep this store in step with the map's observations from now on."""
        self._semantic_map = semantic_map
        semantic_map.subscribe(self.add_event)

    def save(self, path: Path | str) -> None:
        """Write ontology and individuals into one self-contained RDF/XML file (opens in Protégé).

        Written beside the target and renamed into place, so an earlier file is never left half-overwritten.
        """
        path = Path(path)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
        try:
            self.world.save(file=tmp, format="rdfxml")
            os.chmod(tmp, 0o644)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    # --- reading ---------------------------------------------------------------------------
    def hierarchy(self) -> TypeHierarchy:
        return hierarchy_from_world(self.world)

    def written_from_a_building(self) -> bool:
        """Whether the store's map is one this project wrote from a building YAML (its map individual in the
        project's namespace, `from_contents`), whose pieces have the doors and drawers the YAML gave them."""
        return any(m.iri.startswith(DEFAULT_MAP_IRI) for m in self._class("SemanticEnvironmentMap").instances())

    def contents(self, name: str | None = None, room_type: str | None = None,
                 notes: ImportNotes | None = None) -> MapContents:
        """Individuals -> MapContents (any KnowRob-style map in this world); `notes` gathers the warnings, and
        `room_type` is the type of the room made for a map with none (knowledge.map_layout)."""
        return _Extractor(self, notes if notes is not None else ImportNotes()).run(name, room_type)


def _iri_safe(name: str) -> str:
    return name.replace(" ", "_")


_PLACED_KINDS = ("furniture", "door", "place", "elevator", "panel", "doorway", "wall", "thing")


class _Extractor:
    """Reads KnowRob-style individuals back into plain map data (the conventions: knowledge.knowrob_conventions;
    what moves: knowledge.articulation; where things are: knowledge.map_layout)."""

    def __init__(self, store: OwlStore, notes: ImportNotes):
        self.store = store
        self.world = store.world
        self.hierarchy = store.hierarchy()
        self.notes = notes

    def run(self, name: str | None, room_type: str | None) -> MapContents:
        reading = read_conventions(self.world, self.hierarchy)
        building = next(iter(self.store._class("Building").instances()), None)
        contents = MapContents(name=name or (building.name if building else self.store.map_onto.name))
        individuals = list(self.world.individuals())
        kind_of = {ind: self._kind(ind, reading) for ind in individuals}
        for ind in individuals:
            if ind.storid in reading.not_rotations:
                self.notes.warn("region matrices that are no rotation (the nearest rotation is used)", ind.name)
        boxes: dict[Thing, tuple[Pose, Size]] = {}
        for ind, kind in kind_of.items():
            event = reading.latest(ind.storid)
            if event is not None and kind in (*_PLACED_KINDS, "level", "room", "fixture"):
                boxes[ind] = upright_box(event.matrix, reading.sizes.get(ind.storid, Size(0.0, 0.0, 0.0)))
            elif event is None and kind in ("room", "furniture", "door", "place", "elevator", "fixture"):
                self.notes.warn("individuals with no pose (no SemanticMapPerception, no localization), skipped",
                                ind.name)
        levels = [self._level(ind, boxes.get(ind)) for ind, kind in kind_of.items() if kind == "level"]
        level_names = {level.name for level in levels}
        level_of_room = {room.name: level_ind.name for level_ind, kind in kind_of.items() if kind == "level"
                         for room in self.store._prop("hasRooms")[level_ind]}
        rooms = [Room(ind.name, self._types(ind), _first(getattr(ind, "roomNumber", None)),
                      level_of_room.get(ind.name) or _asserted(ind, "inLevel", level_names) or "", *boxes[ind])
                 for ind, kind in kind_of.items() if kind == "room" and ind in boxes]
        room_names = {room.name for room in rooms}
        with_box = {ind: kind for ind, kind in kind_of.items() if ind in boxes and max(astuple(boxes[ind][1])) > 0}
        articulation = articulate({ind.name: Fixture(ind.name, self._types(ind), *boxes[ind])
                                   for ind, kind in with_box.items() if kind in ("furniture", "door", "fixture")},
                                  {ind.name for ind in boxes}, reading, self.hierarchy, self.notes,
                                  hinge_poses=self.store.written_from_a_building())
        placed_inds = []
        for ind, kind in kind_of.items():
            if ind not in boxes or ind.name in articulation.taken or kind not in _PLACED_KINDS:
                continue
            if kind == "furniture" and ind not in with_box:
                kind = "thing"
                self.notes.warn("pieces the map gives no box (a mesh only): not furniture", ind.name)
            elif kind == "thing":
                self.notes.warn("placed individuals of no kind the project knows and no box (URDF links with a mesh "
                                "only): not furniture, they only bound a room the map does not give", ind.name)
            placed_inds.append((ind, kind))
        placed = [Placed(ind.name, kind, self._types(ind), *boxes[ind], _asserted(ind, "inLevel", level_names),
                         _asserted(ind, "inRoom", room_names)) for ind, kind in placed_inds]
        objects = [(ind, reading.poses.get(ind.storid, [])) for ind, kind in kind_of.items() if kind == "object"]
        placed += [Placed(ind.name, "object", self._types(ind), Pose.from_matrix(events[-1].matrix), Size(0, 0, 0))
                   for ind, events in objects if events]
        layout = lay_out(contents.name, levels, rooms, placed, self.hierarchy, self.notes, room_type)
        contents.levels = sorted(layout.levels, key=lambda l: l.floor_number)
        contents.rooms = layout.rooms
        contents.inferred.update(layout.inferred)
        self._placed(contents, placed_inds, boxes, layout, articulation)
        for ind, events in objects:
            contents.objects.append(ObjectInstance(ind.name, self._types(ind), reading.sizes.get(ind.storid, Size(0, 0, 0)),
                                                   _first(getattr(ind, "hasLogo", None)),
                                                   _name(_first(getattr(ind, "ownedBy", None)))))
            contents.events.extend(PerceptionEvent(e.name, ind.name, Pose.from_matrix(e.matrix), e.time) for e in events)
        workplace = {}
        for room in (i for i, k in kind_of.items() if k == "room"):
            for person in getattr(room, "workplaceOf", []):
                workplace[person] = room.name
        for ind in (i for i, k in kind_of.items() if k == "person"):
            contents.people.append(Person(ind.name, _first(getattr(ind, "personalLogo", None)), workplace.get(ind)))
        return contents

    def _placed(self, contents: MapContents, placed: list[tuple[Thing, str]], boxes: dict[Thing, tuple[Pose, Size]],
                layout: Layout, articulation: Articulation) -> None:
        """Furniture (with its doors, drawers and fixtures), doors, places and elevators, where layout puts them."""
        panels, entrances = {}, {}
        elevators = []
        for ind, kind in placed:
            pose, size = boxes[ind]
            level, room = layout.where[ind.name]
            if kind in ("wall", "thing"):
                continue
            if level is None:
                self.notes.warn("individuals on no level of the map, skipped", ind.name)
                continue
            if kind == "panel":
                for elevator in getattr(ind, "callPanelOf", []):
                    panels[elevator] = pose
            elif kind == "doorway":
                for elevator in getattr(ind, "doorwayOf", []):
                    entrances[elevator] = pose
            elif kind == "place":
                front = _first(getattr(ind, "inFrontOf-Generally", None))
                contents.places.append(Place(ind.name, room, level, pose, _name(front)))
            elif kind == "door":
                contents.doors.append(Furniture(ind.name, self._types(ind), room, level, pose, size))
            elif kind == "furniture":
                contents.furniture.append(Furniture(
                    ind.name, self._types(ind), room, level, pose, size,
                    tuple(sorted(articulation.parts.get(ind.name, ()), key=lambda p: p.name)),
                    tuple(articulation.fixtures.get(ind.name, ())), articulation.joints.get(ind.name),
                    _shelf_heights(ind)))
            elif kind == "elevator":
                elevators.append((ind, level))
        offsets = {level.name: level.offset for level in contents.levels}
        shafts: dict[tuple[int, int], str] = {}
        for ind, level in elevators:
            pose, size = boxes[ind]
            dx, dy, _ = offsets[level]
            key = (round((pose.x + dx) / SHAFT_GRID), round((pose.y + dy) / SHAFT_GRID))  # in the building's frame
            shaft = _first(getattr(ind, "elevatorShaft", None)) or shafts.setdefault(key, f"shaft-{len(shafts) + 1}")
            contents.elevators.append(Elevator(ind.name, level, shaft, pose, size, panels.get(ind), entrances.get(ind)))
        known = {p.name for p in contents.furniture}
        for place in contents.places:
            if place.in_front_of and place.in_front_of not in known:
                self.notes.warn("places in front of something that is not furniture", f"{place.name} ({place.in_front_of})")

    def _kind(self, ind: Thing, reading: ConventionReading) -> str:
        types = self._types(ind)
        is_a = self.hierarchy.any_is_a
        for kind, root in (("level", "LevelOfAConstruction"), ("room", ROOM_ROOT), ("elevator", "Elevator"),
                           ("panel", "ElevatorCallPanel"), ("doorway", "ElevatorDoorway"), ("wall", WALL_CLASS),
                           ("door", "Door"), ("place", "Place"), ("fixture", "Handle"), ("fixture", "ControlDevice"),
                           ("person", "Person"), ("building", "Building"), ("other", "SemanticEnvironmentMap"),
                           ("other", "Event"), ("other", "MathematicalThing"), ("other", "TemporalThing"),
                           ("other", "Connection-Physical")):
            if is_a(types, root):
                return kind
        if any(is_a(types, root) for root in FURNITURE_ROOTS):
            size = reading.sizes.get(ind.storid)
            if is_a(types, "ConstructionArtifact") and size is not None and 0 < size.height < THIN_ARTIFACT:
                return "other"  # eng2's floor plates
            return "furniture"
        if is_a(types, "EnduringThing-Localized"):
            return "object"
        return "thing" if types else "other"

    def _types(self, ind: Thing) -> tuple[str, ...]:
        return tuple(c.name for c in ind.is_a if isinstance(c, ThingClass) and c is not Thing)

    def _level(self, ind: Thing, box: tuple[Pose, Size] | None) -> Level:
        raw = _first(getattr(ind, "floorNumber", None))
        try:
            floor = int(str(raw).strip())
        except ValueError:
            raise MapError(None, f"level {ind.name} has floorNumber {raw!r}, not an integer") from None
        centre, size = box if box is not None else (Pose(0.0, 0.0, 0.0), Size(0.0, 0.0, 0.0))
        # KnowRob poses a level at its box centre; the project's Level.pose.z is the floor elevation
        return Level(ind.name, floor, Pose(centre.x, centre.y, centre.z - size.height / 2, centre.yaw), size)


def _shelf_heights(ind: Thing) -> tuple[float, ...]:
    """The shelves this project wrote for a piece (OwlStore._shelves); none for a KnowRob map's own."""
    value = _first(getattr(ind, "shelfHeights", None))
    return tuple(sorted(float(h) for h in str(value).split())) if value else ()


def _first(values: object) -> object:
    """The first value of a non-functional property (owlready2 gives a list), or the functional value."""
    if isinstance(values, list):
        return values[0] if values else None
    return values


def _asserted(ind: Thing, prop: str, known: set[str]) -> str | None:
    """The asserted value of inRoom/inLevel, if it names a known room/level."""
    value = _name(_first(getattr(ind, prop, None)))
    return value if value in known else None


def _local_name(entity: Thing | str) -> str:
    return entity.name if hasattr(entity, "name") else str(entity).rsplit("#", 1)[-1].rsplit("/", 1)[-1]


def _name(ind: Thing | None) -> str | None:
    return ind.name if ind is not None else None


