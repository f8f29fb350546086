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
from collections import defaultdict
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Iterable

import numpy as np
from owlready2 import Ontology, Thing, ThingClass, World
from owlready2.base import owl_named_individual, rdf_type, to_literal

from knowledge.map_errors import MapError
from knowledge.model import (
    Elevator,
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
)
from knowledge.ontology import FURNITURE_ROOTS, KNOWROB_IRI, PROJECT_IRI, ROOM_ROOT, build_ontology
from knowledge.relations import assign_levels, assign_rooms
from knowledge.semantic_map import SemanticMap, TypeHierarchy

log = logging.getLogger(__name__)

DEFAULT_MAP_IRI = "http://objsearch.example.org/maps/"
TIMEPOINT_PREFIX = "timepoint_"
THIN_ARTIFACT = 0.02  # ConstructionArtifacts thinner than this are floor plates, not furniture
SHAFT_GRID = 0.5  # elevator doors whose x, y agree to this grid belong to one shaft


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


def _time_of(name: str) -> float:
    """KnowRob names time points `timepoint_<seconds since the epoch>`."""
    try:
        return float(name[len(TIMEPOINT_PREFIX):]) if name.startswith(TIMEPOINT_PREFIX) else 0.0
    except ValueError:
        return 0.0


class _Batch:
    """Triples for the map ontology, written with one executemany per table.

    Creating the ~250,000 triples of a 1000-room building through owlready2's attribute API takes
    ~15 s; inserting them into its quadstore in bulk takes a fraction of that.
    """

    def __init__(self, store: "OwlStore"):
        self.store = store
        self.onto = store.map_onto
        self.c = self.onto.graph.c
        self.objs: list[tuple[int, int, int, int]] = []
        self.datas: list[tuple[int, int, int, object, object]] = []

    def individual(self, name: str, classes: Iterable[str]) -> int:
        s = self.onto._abbreviate(self.onto.base_iri + _iri_safe(name))
        self.objs.append((self.c, s, rdf_type, owl_named_individual))
        self.objs.extend((self.c, s, rdf_type, self.store._term(t)) for t in classes)
        return s

    def link(self, s: int, prop: str, o: int) -> None:
        self.objs.append((self.c, s, self.store._term(prop), o))

    def value(self, s: int, prop: str, value: object) -> None:
        self.datas.append((self.c, s, self.store._term(prop), *to_literal(value)))

    def flush(self) -> None:
        db = self.onto.world.graph.db
        db.executemany("INSERT OR IGNORE INTO objs VALUES (?, ?, ?, ?)", self.objs)
        db.executemany("INSERT OR IGNORE INTO datas VALUES (?, ?, ?, ?, ?)", self.datas)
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
            s = self._entity(b, level.name, ("LevelOfAConstruction",), level.size)
            b.value(s, "floorNumber", str(level.floor_number))
            b.link(building, "hasLevels", s)
            # KnowRob poses a level at its box centre; Level.pose.z is the floor
            self._perceive(b, s, level.name, Pose(level.pose.x, level.pose.y,
                                                  level.pose.z + level.size.height / 2, level.pose.yaw), time)
        for room in contents.rooms:
            s = self._entity(b, room.name, room.types, room.size)
            if room.room_number is not None:
                b.value(s, "roomNumber", room.room_number)
            b.link(self._storids[room.level], "hasRooms", s)
            self._locate(b, s, None, room.level)
            self._perceive(b, s, room.name, room.pose, time)
        for piece in (*contents.furniture, *contents.doors):
            s = self._entity(b, piece.name, piece.types, piece.size)
            self._locate(b, s, piece.room, piece.level)
            self._perceive(b, s, piece.name, piece.pose, time)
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

    def add_inferred(self, places: Iterable[Place], elevators: Iterable[Elevator],
                     panels: dict[str, str]) -> None:
        """Write what an importer inferred about a map's own individuals: generated places, the doorways of
        elevators (`Elevator.entrance`), and the map's individuals found to be call panels (`panels`:
        elevator name -> the panel individual's name), which become ElevatorCallPanels of those elevators."""
        events = self.world.sparql(f"SELECT ?t WHERE {{ ?e <{KNOWROB_IRI}startTime> ?t . }}")
        time = min((_time_of(_local_name(t)) for (t,) in events if t is not None), default=0.0)
        b = _Batch(self)
        maps = list(self._class("SemanticEnvironmentMap").instances())
        self._map_storid = maps[0].storid if maps else None
        for place in places:
            self._place(b, place, time)
        for elevator in elevators:
            self._doorway(b, elevator, time)
        for elevator_name, panel_name in panels.items():
            panel = self._storid(panel_name)
            b.objs.append((b.c, panel, rdf_type, self._term("ElevatorCallPanel")))
            b.link(panel, "callPanelOf", self._storid(elevator_name))
        b.flush()

    def _storid(self, name: str) -> int:
        """The storid of a named individual of the map (written by this store or loaded from a file)."""
        if name not in self._storids:
            individual = self.map_onto[_iri_safe(name)]
            if individual is None:
                raise MapError(None, f"no individual '{name}' in the map")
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
        if event.object_name not in self._storids:
            ind = self.map_onto[_iri_safe(event.object_name)]
            if ind is not None:
                self._storids[event.object_name] = ind.storid
            elif self._semantic_map is not None and isinstance(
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

    def contents(self, name: str | None = None) -> MapContents:
        """Individuals -> MapContents (any KnowRob-style map in this world)."""
        return _Extractor(self).run(name)


def _iri_safe(name: str) -> str:
    return name.replace(" ", "_")


class _Extractor:
    """Reads KnowRob-style individuals back into plain map data."""

    def __init__(self, store: OwlStore):
        self.store = store
        self.world = store.world
        self.hierarchy = store.hierarchy()

    def run(self, name: str | None) -> MapContents:
        poses, events = self._poses()
        building = next(iter(self.store._class("Building").instances()), None)
        contents = MapContents(name=name or (building.name if building else self.store.map_onto.name))
        kind_of: dict[Thing, str] = {}
        for ind in self.world.individuals():
            kind_of[ind] = self._kind(ind)
        # levels first: everything else is placed on them
        for ind in (i for i, k in kind_of.items() if k == "level"):
            contents.levels.append(self._level(ind, poses))
        contents.levels.sort(key=lambda l: l.floor_number)
        level_of_room: dict[Thing, str] = {}
        has_rooms = self.store._prop("hasRooms")
        for level_ind in (i for i, k in kind_of.items() if k == "level"):
            for room in has_rooms[level_ind]:
                level_of_room[room] = level_ind.name
        rooms = [i for i, k in kind_of.items() if k == "room"]
        for ind in (r for r in rooms if r not in poses):
            log.warning("room %s has no pose (no SemanticMapPerception); skipped", ind.name)
        rooms = [r for r in rooms if r in poses]
        room_levels = assign_levels([poses[r].z for r in rooms], contents.levels)
        for ind, computed in zip(rooms, room_levels):
            level = level_of_room.get(ind) or computed
            if level is None:
                log.warning("room %s is on no level; skipped", ind.name)
                continue
            contents.rooms.append(Room(ind.name, self._types(ind), _first(getattr(ind, "roomNumber", None)), level,
                                       poses[ind], self._size(ind)))
        self._placed(contents, kind_of, poses)
        for ind in (i for i, k in kind_of.items() if k == "object"):
            contents.objects.append(ObjectInstance(ind.name, self._types(ind), self._size(ind),
                                                   _first(getattr(ind, "hasLogo", None)),
                                                   _name(_first(getattr(ind, "ownedBy", None)))))
            contents.events.extend(events.get(ind, ()))
        workplace = {}
        for room in (i for i, k in kind_of.items() if k == "room"):
            for person in getattr(room, "workplaceOf", []):
                workplace[person] = room.name
        for ind in (i for i, k in kind_of.items() if k == "person"):
            contents.people.append(Person(ind.name, _first(getattr(ind, "personalLogo", None)), workplace.get(ind)))
        return contents

    def _placed(self, contents: MapContents, kind_of: dict[Thing, str], poses: dict[Thing, Pose]) -> None:
        """Furniture, doors, places and elevators, with inRoom/inLevel computed from their poses."""
        inds = [i for i, k in kind_of.items() if k in ("furniture", "door", "place", "elevator", "panel", "doorway")
                and i in poses]
        known_levels = {l.name for l in contents.levels}
        known_rooms = {r.name for r in contents.rooms}
        computed_levels = assign_levels([poses[i].z for i in inds], contents.levels)
        levels = [_asserted(i, "inLevel", known_levels) or computed for i, computed in zip(inds, computed_levels)]
        computed_rooms = assign_rooms(np.array([[poses[i].x, poses[i].y] for i in inds]).reshape(-1, 2), levels,
                                      contents.rooms)
        rooms = [_asserted(i, "inRoom", known_rooms) or computed for i, computed in zip(inds, computed_rooms)]
        panels, entrances = {}, {}
        for ind, level, room in zip(inds, levels, rooms):
            kind = kind_of[ind]
            if level is None:
                log.warning("%s %s is on no level; skipped", kind, ind.name)
                continue
            if kind == "panel":
                for elevator in getattr(ind, "callPanelOf", []):
                    panels[elevator] = poses[ind]
            elif kind == "doorway":
                for elevator in getattr(ind, "doorwayOf", []):
                    entrances[elevator] = poses[ind]
            elif kind == "place":
                front = _first(getattr(ind, "inFrontOf-Generally", None))
                contents.places.append(Place(ind.name, room, level, poses[ind], _name(front)))
            elif kind in ("furniture", "door"):
                piece = Furniture(ind.name, self._types(ind), room, level, poses[ind], self._size(ind))
                (contents.doors if kind == "door" else contents.furniture).append(piece)
        shafts: dict[tuple[float, float], str] = {}
        for ind, level in zip(inds, levels):
            if kind_of[ind] != "elevator" or level is None:
                continue
            pose = poses[ind]
            key = (round(pose.x / SHAFT_GRID), round(pose.y / SHAFT_GRID))
            shaft = _first(getattr(ind, "elevatorShaft", None)) or shafts.setdefault(key, f"shaft-{len(shafts) + 1}")
            contents.elevators.append(Elevator(ind.name, level, shaft, pose, self._size(ind), panels.get(ind),
                                               entrances.get(ind)))
        known = {p.name for p in contents.furniture}
        for place in contents.places:
            if place.in_front_of and place.in_front_of not in known:
                log.warning("place %s is in front of %s, which is not furniture", place.name, place.in_front_of)

    def _kind(self, ind: Thing) -> str:
        types = self._types(ind)
        is_a = self.hierarchy.any_is_a
        for kind, root in (("level", "LevelOfAConstruction"), ("room", ROOM_ROOT), ("elevator", "Elevator"),
                           ("panel", "ElevatorCallPanel"), ("doorway", "ElevatorDoorway"), ("door", "Door"),
                           ("place", "Place"),
                           ("person", "Person"), ("building", "Building"), ("other", "SemanticEnvironmentMap"),
                           ("other", "SemanticMapPerception"), ("other", "RotationMatrix3D"),
                           ("other", "TimePoint")):
            if is_a(types, root):
                return kind
        if any(is_a(types, root) for root in FURNITURE_ROOTS):
            height = _first(getattr(ind, "heightOfObject", None))
            if is_a(types, "ConstructionArtifact") and height is not None and height < THIN_ARTIFACT:
                return "other"  # eng2's floor plates
            return "furniture"
        return "object" if types else "other"

    def _types(self, ind: Thing) -> tuple[str, ...]:
        return tuple(c.name for c in ind.is_a if isinstance(c, ThingClass) and c is not Thing)

    def _size(self, ind: Thing) -> Size:
        return Size(*(float(_first(getattr(ind, p, None)) or 0.0)
                      for p in ("depthOfObject", "widthOfObject", "heightOfObject")))

    def _level(self, ind: Thing, poses: dict[Thing, Pose]) -> Level:
        raw = _first(getattr(ind, "floorNumber", None))
        try:
            floor = int(str(raw).strip())
        except ValueError:
            raise MapError(None, f"level {ind.name} has floorNumber {raw!r}, not an integer") from None
        size = self._size(ind)
        centre = poses.get(ind, Pose(0.0, 0.0, 0.0))
        # KnowRob poses a level at its box centre; the project's Level.pose.z is the floor elevation
        return Level(ind.name, floor, Pose(centre.x, centre.y, centre.z - size.height / 2, centre.yaw), size)

    def _poses(self) -> tuple[dict[Thing, Pose], dict[Thing, list[PerceptionEvent]]]:
        """Latest pose of every perceived individual, and all events (SPARQL over the quadstore)."""
        kr = KNOWROB_IRI
        cells = " ".join(f"?m <{kr}m{i}{j}> ?m{i}{j} ." for i in range(3) for j in range(4))
        query = (f"SELECT ?e ?o ?t {' '.join(f'?m{i}{j}' for i in range(3) for j in range(4))} WHERE {{ "
                 f"?e <{kr}objectActedOn> ?o . ?e <{kr}eventOccursAt> ?m . {cells} "
                 f"OPTIONAL {{ ?e <{kr}startTime> ?t . }} }}")
        latest: dict[Thing, tuple[float, Pose]] = {}
        events: dict[Thing, list[PerceptionEvent]] = defaultdict(list)
        for row in self.world.sparql(query):
            event, obj, timepoint, *cells_ = row
            # KnowRob maps leave their time points undeclared: the query then yields the bare IRI
            time = _time_of(_local_name(timepoint)) if timepoint is not None else 0.0
            matrix = np.vstack([np.array(cells_, dtype=float).reshape(3, 4), [0.0, 0.0, 0.0, 1.0]])
            pose = Pose.from_matrix(matrix)
            events[obj].append(PerceptionEvent(event.name, obj.name, pose, time))
            if obj not in latest or time >= latest[obj][0]:
                latest[obj] = (time, pose)
        return {obj: pose for obj, (_, pose) in latest.items()}, events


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


