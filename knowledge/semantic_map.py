"""The semantic map the rest of the project queries: an index over a map's plain data.

Reads are served from Python dictionaries built once (fast enough for ranking thousands of places);
writes (observations) go to the index and to every registered listener, which is how the OWL store
(knowledge.owl_store) keeps the store of record in step.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from typing import Callable, Iterable, Union

import numpy as np

from knowledge import relations
from knowledge.model import (
    Elevator,
    Furniture,
    Inside,
    Level,
    MapContents,
    ObjectInstance,
    PerceptionEvent,
    Person,
    Place,
    Pose,
    Room,
)

Entity = Union[Level, Room, Elevator, Furniture, Place, ObjectInstance, Person, Inside]


class UnknownTermError(KeyError):
    """A name (individual, class or term) the map or the ontology does not know."""

    def __init__(self, kind: str, term: str, known: Iterable[str] = ()):
        hint = sorted(known)[:8]
        suffix = f" (known: {', '.join(hint)}{', ...' if len(hint) == 8 else ''})" if hint else ""
        super().__init__(f"unknown {kind} '{term}'{suffix}")
        self.kind, self.term = kind, term

    def __str__(self) -> str:
        return str(self.args[0])


@dataclass(frozen=True)
class TypeHierarchy:
    """Class name -> the names of all its superclasses (itself included), from the ontology."""

    ancestors: dict[str, frozenset[str]]

    def is_a(self, class_name: str, ancestor: str) -> bool:
        return ancestor in self.ancestors.get(class_name, frozenset((class_name,)))

    def any_is_a(self, class_names: Iterable[str], ancestor: str) -> bool:
        return any(self.is_a(c, ancestor) for c in class_names)

    def knows(self, class_name: str) -> bool:
        return class_name in self.ancestors

    def subclasses_of(self, ancestor: str) -> set[str]:
        return {c for c, sup in self.ancestors.items() if ancestor in sup}


@dataclass
class SemanticMap:
    contents: MapContents
    hierarchy: TypeHierarchy
    _by_name: dict[str, Entity] = field(init=False, repr=False)
    _events: dict[str, list[PerceptionEvent]] = field(init=False, repr=False)
    _listeners: list[Callable[[PerceptionEvent], None]] = field(init=False, repr=False, default_factory=list)

    def __post_init__(self) -> None:
        c = self.contents
        self._by_name = {}
        for entity in (*c.levels, *c.rooms, *c.elevators, *c.furniture, *c.places, *c.objects, *c.people, *c.doors,
                       *c.insides, *(place for inside in c.insides for place in inside.places)):
            self._by_name[entity.name] = entity
        self._events = {}
        for event in sorted(c.events, key=lambda e: e.time):
            self._events.setdefault(event.object_name, []).append(event)

    # --- plain lookups -------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.contents.name

    @property
    def levels(self) -> list[Level]:
        return self.contents.levels

    @property
    def rooms(self) -> list[Room]:
        return self.contents.rooms

    @property
    def elevators(self) -> list[Elevator]:
        return self.contents.elevators

    @property
    def furniture(self) -> list[Furniture]:
        return self.contents.furniture

    @property
    def places(self) -> list[Place]:
        return self.contents.places

    @property
    def objects(self) -> list[ObjectInstance]:
        return self.contents.objects

    @property
    def people(self) -> list[Person]:
        return self.contents.people

    @property
    def insides(self) -> list[Inside]:
        """The containers' insides (knowledge.insides), each a location searched after opening its door or drawer."""
        return self.contents.insides

    @property
    def doors(self) -> list[Furniture]:
        """Doorways (Furniture typed Door): pose at the opening's centre, size.depth its width."""
        return self.contents.doors

    def entity(self, name: str) -> Entity:
        try:
            return self._by_name[name]
        except KeyError:
            raise UnknownTermError("individual", name, self._by_name) from None

    def level_by_floor(self, floor_number: int) -> Level:
        for level in self.levels:
            if level.floor_number == floor_number:
                return level
        raise UnknownTermError("floor", str(floor_number), (str(l.floor_number) for l in self.levels))

    def level(self, name: str) -> Level:
        entity = self.entity(name)
        if not isinstance(entity, Level):
            raise UnknownTermError("level", name, (l.name for l in self.levels))
        return entity

    def place(self, name: str) -> Place:
        entity = self.entity(name)
        if not isinstance(entity, Place):
            raise UnknownTermError("place", name, (p.name for p in self.places))
        return entity

    def types_of(self, name: str) -> tuple[str, ...]:
        entity = self.entity(name)
        if isinstance(entity, Level):
            return ("LevelOfAConstruction",)
        if isinstance(entity, Elevator):
            return ("Elevator",)
        if isinstance(entity, Place):
            return ("Place",)
        if isinstance(entity, Inside):
            return self.types_of(entity.container)
        if isinstance(entity, Person):
            return ("Person",)
        return entity.types

    def has_type(self, name: str, class_name: str) -> bool:
        """hasType(Obj, Type), following the class hierarchy."""
        return self.hierarchy.any_is_a(self.types_of(name), class_name)

    def instances_of(self, class_name: str) -> list[Entity]:
        """hasType(Obj, Type) with only the type given: every individual of that class or below."""
        return [e for e in self._by_name.values() if self.hierarchy.any_is_a(self.types_of(e.name), class_name)]

    def places_in(self, room_name: str) -> list[Place]:
        return [p for p in self.places if p.room == room_name]

    def rooms_on(self, level_name: str) -> list[Room]:
        return [r for r in self.rooms if r.level == level_name]

    def elevators_on(self, level_name: str) -> list[Elevator]:
        return [e for e in self.elevators if e.level == level_name]

    # --- perception events and poses over time ------------------------------------------
    def events_of(self, object_name: str) -> list[PerceptionEvent]:
        return list(self._events.get(object_name, ()))

    def pose_of(self, name: str, at_time: float | None = None) -> Pose | None:
        """locatedAt(Obj, Pose): the latest observed pose at or before `at_time` (default: now).

        Static entities (rooms, furniture, places, ...) answer with their map pose.
        """
        events = self._events.get(name)
        if not events:
            entity = self.entity(name)
            return getattr(entity, "pose", None)
        if at_time is None:
            return events[-1].pose
        index = bisect.bisect_right([e.time for e in events], at_time)
        return events[index - 1].pose if index else None

    def record_observation(self, object_name: str, pose: Pose, time: float) -> PerceptionEvent:
        """Add a timestamped perception event for an object and tell every listener (the OWL store)."""
        self.entity(object_name)
        events = self._events.setdefault(object_name, [])
        event = PerceptionEvent(f"SemanticMapPerception-{object_name}-{len(events)}-{int(time * 1000)}",
                                object_name, pose, time)
        bisect.insort(events, event, key=lambda e: e.time)
        self.contents.events.append(event)
        for listener in self._listeners:
            listener(event)
        return event

    def add_object(self, instance: ObjectInstance) -> None:
        """Make a newly perceived object known to the map."""
        self.contents.objects.append(instance)
        self._by_name[instance.name] = instance

    def remove_object(self, name: str) -> ObjectInstance:
        """Forget an object instance and its perception events (scenario variants the map knows less in)."""
        entity = self.entity(name)
        if not isinstance(entity, ObjectInstance):
            raise UnknownTermError("object instance", name, (o.name for o in self.objects))
        self.contents.objects.remove(entity)
        self.contents.events[:] = [e for e in self.contents.events if e.object_name != name]
        del self._by_name[name]
        self._events.pop(name, None)
        return entity

    def subscribe(self, listener: Callable[[PerceptionEvent], None]) -> None:
        self._listeners.append(listener)

    # --- computed relations (knowledge.relations) ------------------------------------------
    def level_at(self, pose: Pose) -> Level | None:
        """inLevel for a pose (knowledge.relations.locate: its room's level, else the level holding it)."""
        level, _ = relations.locate(np.array([[pose.x, pose.y, pose.z]]), self.levels, self.rooms)[0]
        return self._by_name[level] if level else None  # type: ignore[return-value]

    def room_at(self, pose: Pose) -> Room | None:
        """inRoom for a pose (None in no room, e.g. in an elevator car)."""
        _, room = relations.locate(np.array([[pose.x, pose.y, pose.z]]), self.levels, self.rooms)[0]
        return self._by_name[room] if room else None  # type: ignore[return-value]

    def furniture_under(self, object_name: str, at_time: float | None = None) -> Furniture | None:
        """on-Physical(Obj, F): the furniture the object stood on when last seen (by `at_time`)."""
        pose = self.pose_of(object_name, at_time)
        size = getattr(self.entity(object_name), "size", None)
        return relations.supporting_furniture(pose, size, self.furniture) if pose and size else None

    def furniture_around(self, object_name: str, at_time: float | None = None) -> Furniture | None:
        """in-ContGeneric(Obj, F): the smallest furniture whose box held the object (a shelf, a fridge)."""
        pose = self.pose_of(object_name, at_time)
        return relations.containing_furniture(pose, self.furniture) if pose else None

    def objects_on(self, furniture_name: str, at_time: float | None = None) -> list[ObjectInstance]:
        """Objects whose latest pose (by `at_time`) rests on the furniture's top."""
        piece = self.entity(furniture_name)
        return [o for o in self.objects
                if (pose := self.pose_of(o.name, at_time)) and relations.on_physical(pose, o.size, piece)]

    def objects_in(self, furniture_name: str, at_time: float | None = None) -> list[ObjectInstance]:
        """Objects whose latest pose (by `at_time`) lies inside the furniture's box."""
        piece = self.entity(furniture_name)
        return [o for o in self.objects
                if (pose := self.pose_of(o.name, at_time)) and relations.in_container(pose, piece)]
