"""Rooms and places ranked by expected utility EU(r) = P(ρ|x)·U(r) from a robot location (eq. 2).

The Ranker indexes a map once (room and place positions, levels, which model room types each room is
an instance of) so that a query is a handful of numpy operations over all rooms or places: the path
costs per level, the utilities, one gather of the cached per-room probabilities and a sort. Ties in EU
are broken by the higher utility (the nearer location), then by name, so rankings are deterministic.

P is the room-type model's P(ρ|x) (the best of the most specific types the room is an instance of), re-weighted by
what the robot has learned about this building's rooms and places (knowledge/building_model.py) when it has an
experience store; without experience it is P(ρ|x) itself. The learning model starts from the room-type model
without this building's own Pexp tuples (its sightings are counted by the model, at the levels of its room types,
rooms and sites) and groups the rooms by the type their probability is read from. The belief over the search sites the planners use also
splits each room by the furniture level, P(κ|x) of what each site looks in or on (`site_weights`). The beliefs are
cached per object class until the location model's or the store's revision changes.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Mapping, Protocol

import numpy as np

from knowledge.building_model import (LearningParameters, RoomEvidence, SearchSites, SiteBeliefs, learned_beliefs,
                                      search_sites)
from knowledge.location_model import (CountSource, LocationModel, best_matching, most_specific, specific_match_matrix,
                                      type_match_matrix)
from knowledge.semantic_map import UnknownTermError
from knowledge.insides import InsideTimes
from knowledge.model import Pose
from knowledge.opening import InspectionTime, inspection_cost
from knowledge.path_cost import PathCostModel, RobotLocation
from knowledge.robot_profile import PR2, RobotProfile
from knowledge.semantic_map import SemanticMap
from knowledge.utility import EPSILON, utility


@dataclass(slots=True)
class RankedRoom:
    """One row of the paper's Table I. `room_type` is the model room type that gave `probability`
    (the room's first asserted type when none matched). Not frozen: frozen dataclasses cost 3 µs
    each to build, which is 12 ms of a 4000-place query."""

    room: str
    room_number: str | None
    room_type: str | None
    floor: int
    level: str
    path_cost: float
    probability: float
    utility: float
    expected_utility: float


@dataclass(slots=True)
class RankedPlace:
    """A place to stand and look, with the probability of the room it is in."""

    place: str
    room: str | None
    room_number: str | None
    room_type: str | None
    floor: int
    level: str
    pose: Pose
    path_cost: float
    probability: float
    utility: float
    expected_utility: float


@dataclass(slots=True)
class RankedInside:
    """A container's inside, searched after opening its door or drawer from its place: `probability` is its room's
    P(ρ|x) times the inside's share of the room's belief (the furniture level's split, re-weighted by what was
    learned), `utility` U(path cost + inspection cost), the inspection cost being the opening and closing time as
    metres driven (knowledge.opening.inspection_cost; `timing`: "measured" or "derived")."""

    inside: str
    container: str
    part: str
    place: str
    room: str | None
    room_number: str | None
    room_type: str | None
    floor: int
    level: str
    pose: Pose
    path_cost: float
    inspection_cost: float
    timing: str
    probability: float
    utility: float
    expected_utility: float


class EvidenceSource(Protocol):
    """Where the room- and place-level evidence comes from (the experience store)."""

    @property
    def revision(self) -> int: ...

    def room_evidence(self, map_name: str, object_class: str) -> RoomEvidence: ...

    def without_map(self, map_name: str) -> CountSource:
        """The source's room-type counts less those the sightings in `map_name` added."""
        ...


def _name_ranks(names: list[str]) -> np.ndarray:
    """Each name's position in sorted order: the last tie-breaker, computed once per map."""
    return np.argsort(np.argsort(np.array(names, dtype=object)))


class Ranker:
    """Expected-utility rankings over one map, for any object class and robot location."""

    def __init__(self, semantic_map: SemanticMap, location_model: LocationModel, cost_model: PathCostModel,
                 epsilon: float = EPSILON, evidence: EvidenceSource | None = None,
                 learning: LearningParameters = LearningParameters(), robot: RobotProfile = PR2,
                 inspection_times: Mapping[str, InspectionTime] | None = None):
        """`inspection_times`: another ranker's over the same map and robot (they rest on a search for a stance per
        door or drawer, knowledge.opening.open_from, not worth repeating per ranker); None works them out the first
        time an inside is weighed (knowledge.insides.InsideTimes)."""
        self.map, self.location_model, self.cost_model, self.epsilon = semantic_map, location_model, cost_model, epsilon
        self.evidence, self.learning = evidence, learning
        self.sites: SearchSites = search_sites(semantic_map)
        self.inspection_times: Mapping[str, InspectionTime] = inspection_times if inspection_times is not None else \
            InsideTimes(semantic_map.contents, semantic_map.hierarchy, robot)  # worked out when an inside is weighed
        self._robot = robot
        self._beliefs: dict[str, tuple[tuple[int, ...], SiteBeliefs]] = {}
        levels = cost_model.levels
        rooms = semantic_map.rooms
        self._rooms = rooms
        room_index = {room.name: i for i, room in enumerate(rooms)}
        self._room_levels = cost_model.level_indices([room.level for room in rooms])
        self._room_xy = np.array([(semantic_map.pose_of(room.name) or room.pose).xy() for room in rooms]).reshape(-1, 2)
        self._room_ranks = _name_ranks([room.name for room in rooms])
        self._room_heads = [(room.name, room.room_number) for room in rooms]
        self._room_floors = [(levels[i].floor_number, levels[i].name) for i in self._room_levels.tolist()]
        self._room_asserted = [room.types[0] if room.types else None for room in rooms]
        places = semantic_map.places
        self._place_levels = cost_model.level_indices([place.level for place in places])
        self._place_xy = np.array([place.pose.xy() for place in places]).reshape(-1, 2)
        self._place_ranks = _name_ranks([place.name for place in places])
        self._place_room = np.array([room_index.get(place.room, -1) for place in places], dtype=int)
        self._place_site = np.array([self.sites.index[place.name] for place in places], dtype=int)
        self._place_heads = [(place.name, place.room if place.room in room_index else None,
                              rooms[room_index[place.room]].room_number if place.room in room_index else None)
                             for place in places]
        self._place_floors = [(levels[i].floor_number, levels[i].name) for i in self._place_levels.tolist()]
        self._place_poses = [place.pose for place in places]
        self._place_asserted = [self._room_asserted[r] if r >= 0 else None for r in self._place_room.tolist()]
        self._matches: dict[tuple[str, ...], np.ndarray] = {}
        hierarchy = semantic_map.hierarchy
        self._own_types = np.array(["|".join(sorted(most_specific(hierarchy, list(room.types)))) for room in rooms],
                                   dtype=object)  # the type level's node of a room of no model type
        self._kind_matches: tuple[tuple[str, ...], np.ndarray] | None = None

    @functools.cached_property
    def inspection(self) -> np.ndarray:
        """(sites,) metres of opening and closing what a search from the site looks in: 0 but at an inside."""
        inspection = np.zeros(self.sites.size)
        for name, time in self.inspection_times.items():
            inspection[self.sites.index[name]] = inspection_cost(time, self._robot)
        inspection.setflags(write=False)
        return inspection

    def _type_matches(self, types: list[str]) -> np.ndarray:
        """Which of the model room types `types` each room is most specifically an instance of (once per list)."""
        key = tuple(types)
        if key not in self._matches:
            self._matches[key] = specific_match_matrix(self.map.hierarchy, [room.types for room in self._rooms], types)
        return self._matches[key]

    def type_probabilities(self, object_class: str, model: LocationModel | None = None) -> tuple[np.ndarray, np.ndarray]:
        """P(ρ|x) per map room (the best of its most specific matching room types, 0 if none) and that type's index:
        the room-type model (`model`, default this ranker's) alone, nothing learned about the rooms themselves."""
        model = model or self.location_model
        return best_matching(self._type_matches(model.room_types), model.distribution_vector(object_class))

    def building_prior_model(self, object_class: str) -> LocationModel:
        """The room-type model the learning model starts from: this ranker's, its evidence source's own counts
        less those of this map's sightings (EvidenceSource.without_map), which the learning model counts itself.
        A class that only this building's tuples name keeps the whole model (it has no prior from elsewhere)."""
        evidence = self.evidence
        if evidence is None or not any(source is evidence for source in self.location_model.sources.values()):
            return self.location_model
        model = self.location_model.with_sources({name: evidence.without_map(self.map.name)
                                                  for name, source in self.location_model.sources.items()
                                                  if source is evidence})
        try:
            model.concept_for(object_class)
        except UnknownTermError:
            return self.location_model
        return model

    def site_weights(self, object_class: str) -> np.ndarray | None:
        """Each search site's furniture-level weight P(κ|x), its kind's (the best of the kinds its types are
        instances of; a site of no kind the level knows, the figure of a kind without tuples), or None where the
        furniture level says nothing about the class (knowledge.location_model)."""
        kinds = self.location_model.kind_probabilities(object_class)
        if kinds is None:
            return None
        probabilities, unknown = kinds
        names = tuple(self.location_model.furniture_kinds)
        if self._kind_matches is None or self._kind_matches[0] != names:
            self._kind_matches = (names, type_match_matrix(self.map.hierarchy, self.sites.kinds, names))
        best, index = best_matching(self._kind_matches[1], probabilities)
        return np.where(index < 0, unknown, best)

    def beliefs(self, object_class: str) -> SiteBeliefs:
        """The beliefs over the map's search sites: the room-type model, updated by this building's evidence."""
        revisions = (*(source.revision for source in self.location_model.sources.values()),
                     self.evidence.revision if self.evidence is not None else -1)
        cached = self._beliefs.get(object_class)
        if cached is not None and cached[0] == revisions:
            return cached[1]
        evidence = self.evidence.room_evidence(self.map.name, object_class) if self.evidence is not None \
            else RoomEvidence()
        model = self.building_prior_model(object_class)
        prior, type_index = self.type_probabilities(object_class, model)
        untyped = model.unknown_type_probability(object_class) if not evidence.empty else 0.0
        names = np.array(model.room_types + [""], dtype=object)
        room_types = np.where(type_index >= 0, names[type_index], self._own_types)
        beliefs = learned_beliefs(self.sites, prior, evidence, self.learning,
                                  np.where(type_index < 0, untyped, prior), self.site_weights(object_class),
                                  room_types)
        self._beliefs[object_class] = (revisions, beliefs)
        return beliefs

    def room_probabilities(self, object_class: str) -> tuple[np.ndarray, np.ndarray]:
        """P per map room (its best matching type's P(ρ|x), re-weighted by the room's learned share; 0 for a
        room of no known type the robot never saw the class in) and that type's index."""
        _, type_index = self.type_probabilities(object_class)
        return self.beliefs(object_class).room_probability, type_index

    def _ordered(self, robot: RobotLocation, level_index: np.ndarray, xy: np.ndarray, probability: np.ndarray,
                 type_index: np.ndarray, name_ranks: np.ndarray, asserted: list[str | None],
                 limit: int | None) -> tuple[list[int], list[str | None], list[float], list[float], list[float],
                                             list[float]]:
        """Best-first indices with their room type names, costs, probabilities, utilities and EUs."""
        costs = self.cost_model.costs(robot, level_index, xy)
        utilities = np.asarray(utility(costs, self.epsilon), dtype=float).reshape(-1)
        expected = probability * utilities
        order = np.lexsort((name_ranks, -utilities, -expected))[:limit]
        types = self.location_model.room_types
        indices = order.tolist()
        type_names = [types[t] if t >= 0 else asserted[i] for i, t in zip(indices, type_index[order].tolist())]
        return (indices, type_names, costs[order].tolist(), probability[order].tolist(), utilities[order].tolist(),
                expected[order].tolist())

    def rank_rooms(self, object_class: str, robot: RobotLocation, limit: int | None = None) -> list[RankedRoom]:
        """Every map room, best expected utility first (at most `limit`)."""
        probability, type_index = self.room_probabilities(object_class)
        columns = self._ordered(robot, self._room_levels, self._room_xy, probability, type_index, self._room_ranks,
                                self._room_asserted, limit)
        heads, floors = self._room_heads, self._room_floors
        return [RankedRoom(*heads[i], room_type, *floors[i], cost, p, u, eu)
                for i, room_type, cost, p, u, eu in zip(*columns)]

    def rank_places(self, object_class: str, robot: RobotLocation, limit: int | None = None,
                    beliefs: SiteBeliefs | None = None) -> list[RankedPlace]:
        """Every map place, best expected utility first; a place has the probability of its room, re-weighted
        by its learned share of the room (of `beliefs`, default the class's: the unified belief's for a search
        that knows objects, knowledge/instance_belief.py)."""
        _, room_type = self.type_probabilities(object_class)
        probability = (beliefs or self.beliefs(object_class)).site_probability[self._place_site]
        type_index = np.where(self._place_room >= 0, room_type[np.maximum(self._place_room, 0)], -1)
        columns = self._ordered(robot, self._place_levels, self._place_xy, probability, type_index,
                                self._place_ranks, self._place_asserted, limit)
        heads, floors, poses = self._place_heads, self._place_floors, self._place_poses
        return [RankedPlace(*heads[i], room_type, *floors[i], poses[i], cost, p, u, eu)
                for i, room_type, cost, p, u, eu in zip(*columns)]

    def rank_insides(self, object_class: str, robot: RobotLocation, limit: int | None = None) -> list[RankedInside]:
        """Every inside with a place to open it from, best expected utility first (RankedInside); ties as for
        places (the higher utility, then the name)."""
        insides = [inside for inside in self.map.insides if inside.places]
        if not insides:
            return []
        beliefs = self.beliefs(object_class)
        room_total = np.bincount(self.sites.group, beliefs.belief, minlength=len(self.sites.group_size))
        index = np.array([self.sites.index[inside.name] for inside in insides], dtype=int)
        group_total = room_total[self.sites.group[index]]
        share = np.divide(beliefs.belief[index], group_total, out=np.zeros(len(index)), where=group_total > 0)
        probability = beliefs.site_probability[index] * share
        levels = self.cost_model.level_indices([inside.level for inside in insides])
        xy = np.array([inside.places[0].pose.xy() for inside in insides]).reshape(-1, 2)
        costs = self.cost_model.costs(robot, levels, xy)
        extra = self.inspection[index]
        utilities = np.asarray(utility(costs + extra, self.epsilon), dtype=float).reshape(-1)
        expected = probability * utilities
        order = np.lexsort((_name_ranks([inside.name for inside in insides]), -utilities, -expected))[:limit]
        _, room_type = self.type_probabilities(object_class)
        rooms = {room.name: (i, room) for i, room in enumerate(self._rooms)}
        rows = []
        for k in order.tolist():
            inside = insides[k]
            position, room = rooms.get(inside.room, (-1, None))
            t = int(room_type[position]) if position >= 0 else -1
            level = self.cost_model.levels[int(levels[k])]
            rows.append(RankedInside(inside.name, inside.container, inside.part, inside.places[0].name,
                                     inside.room if room is not None else None,
                                     room.room_number if room is not None else None,
                                     self.location_model.room_types[t] if t >= 0 else
                                     (room.types[0] if room is not None and room.types else None),
                                     level.floor_number, level.name, inside.places[0].pose, float(costs[k]),
                                     float(extra[k]), self.inspection_times[inside.name].source,
                                     float(probability[k]), float(utilities[k]), float(expected[k])))
        return rows
