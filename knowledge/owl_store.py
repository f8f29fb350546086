"""The store of record: an owlready2 World holding the project ontology and a map's individuals.

MapContents go in as KnowRob-style individuals (every pose as a SemanticMapPerception event with a
RotationMatrix3D and a `timepoint_<seconds>` TimePoint, inRoom/inLevel asserted from the computed
relations), and come back out of any world in that shape, which is also how KnowRob maps such as
eng2 are read. Individuals are created in batches straight into the quadstore (no per-individual
reasoning), so a 1000-room building loads in seconds.
"""
from __future__ import annotations

import logging
from collections import defaultdict
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Iterable

import numpy as np
from owlready2 import Ontology, Thing, ThingClass, World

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


@dataclass
class OwlStore:
    """A World with the ontology (`kb`) and the map's individuals (in `map_onto`)."""

    world: World
    kb: Ontology
    map_onto: Ontology

    def __post_init__(self) -> None:
        self._individuals: dict[str, Thing] = {}  # entity name -> individual, while writing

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

    def add_contents(self, contents: MapContents) -> None:
        """Write every entity of `contents` as individuals, relations asserted, poses as events."""
        time = min((e.time for e in contents.events), default=0.0)
        with self.map_onto:
            semantic_map = self._class("SemanticEnvironmentMap")(f"SemanticEnvironmentMap-{_iri_safe(contents.name)}")
            building = self._class("Building")(_iri_safe(contents.name))
            for level in contents.levels:
                ind = self._entity(level.name, ("LevelOfAConstruction",), level.size, semantic_map)
                ind.floorNumber = str(level.floor_number)
                building.hasLevels.append(ind)
                # KnowRob poses a level at its box centre; Level.pose.z is the floor
                centre = Pose(level.pose.x, level.pose.y, level.pose.z + level.size.height / 2, level.pose.yaw)
                self._perceive(ind, centre, time)
            for room in contents.rooms:
                ind = self._entity(room.name, room.types, room.size, semantic_map)
                if room.room_number is not None:
                    ind.roomNumber = room.room_number
                self._individuals[room.level].hasRooms.append(ind)
                ind.inLevel = [self._individuals[room.level]]
                self._perceive(ind, room.pose, time)
            for piece in (*contents.furniture, *contents.doors):
                ind = self._entity(piece.name, piece.types, piece.size, semantic_map)
                self._locate(ind, piece.room, piece.level)
                self._perceive(ind, piece.pose, time)
            for elevator in contents.elevators:
                ind = self._entity(elevator.name, ("Elevator",), elevator.size, semantic_map)
                self._locate(ind, None, elevator.level)
                self._perceive(ind, elevator.pose, time)
                if elevator.panel is not None:
                    panel = self._entity(f"{elevator.name}-panel", ("ElevatorCallPanel",), None, semantic_map)
                    panel.callPanelOf = [ind]
                    self._perceive(panel, elevator.panel, time)
            for place in contents.places:
                ind = self._entity(place.name, ("Place",), None, semantic_map)
                self._locate(ind, place.room, place.level)
                if place.in_front_of:
                    getattr(ind, "inFrontOf-Generally").append(self._individuals[place.in_front_of])
                self._perceive(ind, place.pose, time)
            for person in contents.people:
                ind = self._class("Person")(_iri_safe(person.name))
                self._individuals[person.name] = ind
                if person.logo:
                    ind.personalLogo = person.logo
                if person.workplace:
                    self._individuals[person.workplace].workplaceOf.append(ind)
            for instance in contents.objects:
                self.add_object(instance)
            for event in contents.events:
                self.add_event(event)

    def _entity(self, name: str, types: Iterable[str], size: Size | None, semantic_map: Thing) -> Thing:
        classes = [self._class(t) for t in types]
        ind = classes[0](_iri_safe(name))
        ind.is_a.extend(classes[1:])
        if size is not None:
            ind.depthOfObject, ind.widthOfObject, ind.heightOfObject = size.depth, size.width, size.height
        ind.describedInMap = [semantic_map]
        self._individuals[name] = ind
        return ind

    def _locate(self, ind: Thing, room: str | None, level: str | None) -> None:
        if room:
            ind.inRoom = [self._individuals[room]]
        if level:
            ind.inLevel = [self._individuals[level]]

    def _perceive(self, ind: Thing, pose: Pose, time: float, event_name: str | None = None) -> Thing:
        with self.map_onto:
            matrix = self._class("RotationMatrix3D")(f"RotationMatrix3D-{ind.name}-{_time_name(time)}")
            for (i, j), value in np.ndenumerate(pose.matrix()):
                setattr(matrix, f"m{i}{j}", float(value))
            event = self._class("SemanticMapPerception")(event_name or f"SemanticMapPerception-{ind.name}-"
                                                                       f"{_time_name(time)}")
            event.objectActedOn = [ind]
            event.eventOccursAt = [matrix]
            event.startTime = [self._timepoint(time)]
        return event

    def _timepoint(self, time: float) -> Thing:
        name = _time_name(time)
        existing = self.map_onto[name]
        return existing if existing is not None else self._class("TimePoint")(name)

    def add_object(self, instance: ObjectInstance) -> None:
        """A newly known object (its pose arrives as perception events)."""
        semantic_map = next(iter(self._class("SemanticEnvironmentMap").instances()), None)
        with self.map_onto:
            ind = self._entity(instance.name, instance.types, instance.size, semantic_map)
            if instance.logo:
                ind.hasLogo = instance.logo
            if instance.owner:
                ind.ownedBy = [self.map_onto[_iri_safe(instance.owner)]]

    def add_event(self, event: PerceptionEvent) -> None:
        """Write one perception event (SemanticMap.subscribe listener)."""
        ind = self.map_onto[_iri_safe(event.object_name)]
        if ind is None:
            raise MapError(None, f"perception of unknown individual '{event.object_name}'")
        self._perceive(ind, event.pose, event.time, _iri_safe(event.name))

    def attach(self, semantic_map: SemanticMap) -> None:
        """Keep this store in step with the map's observations from now on."""
        semantic_map.subscribe(self.add_event)

    def save(self, path: Path | str) -> None:
        """Write ontology and individuals into one self-contained RDF/XML file (opens in Protégé)."""
        self.world.save(file=str(path), format="rdfxml")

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
        self.kr = lambda n: store._prop(n)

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
        has_rooms = self.kr("hasRooms")
        for level_ind in (i for i, k in kind_of.items() if k == "level"):
            for room in has_rooms[level_ind]:
                level_of_room[room] = level_ind.name
        rooms = [i for i, k in kind_of.items() if k == "room" and i in poses]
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
        inds = [i for i, k in kind_of.items() if k in ("furniture", "door", "place", "elevator", "panel")
                and i in poses]
        zs = [poses[i].z for i in inds]
        levels = assign_levels(zs, contents.levels)
        rooms = assign_rooms(np.array([[poses[i].x, poses[i].y] for i in inds]).reshape(-1, 2), levels,
                             contents.rooms)
        panels = {}
        for ind, level, room in zip(inds, levels, rooms):
            kind = kind_of[ind]
            if level is None:
                log.warning("%s %s is on no level; skipped", kind, ind.name)
                continue
            if kind == "panel":
                for elevator in getattr(ind, "callPanelOf", []):
                    panels[elevator] = poses[ind]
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
            shaft = shafts.setdefault(key, f"shaft-{len(shafts) + 1}")
            contents.elevators.append(Elevator(ind.name, level, shaft, pose, self._size(ind), panels.get(ind)))
        known = {p.name for p in contents.furniture}
        for place in contents.places:
            if place.in_front_of and place.in_front_of not in known:
                log.warning("place %s is in front of %s, which is not furniture", place.name, place.in_front_of)

    def _kind(self, ind: Thing) -> str:
        types = self._types(ind)
        is_a = self.hierarchy.any_is_a
        for kind, root in (("level", "LevelOfAConstruction"), ("room", ROOM_ROOT), ("elevator", "Elevator"),
                           ("panel", "ElevatorCallPanel"), ("door", "Door"), ("place", "Place"),
                           ("person", "Person"), ("building", "Building"), ("other", "SemanticEnvironmentMap"),
                           ("other", "SemanticMapPerception"), ("other", "RotationMatrix3D"),
                           ("other", "TimePoint")):
            if is_a(types, root):
                return kind
        if any(is_a(types, root) for root in FURNITURE_ROOTS):
            if is_a(types, "ConstructionArtifact") and (_first(getattr(ind, "heightOfObject", None)) or 1.0) < THIN_ARTIFACT:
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


def _first(values):
    if isinstance(values, list):
        return values[0] if values else None
    return values


def _local_name(entity: Thing | str) -> str:
    return entity.name if hasattr(entity, "name") else str(entity).rsplit("#", 1)[-1].rsplit("/", 1)[-1]


def _name(ind: Thing | None) -> str | None:
    return ind.name if ind is not None else None


