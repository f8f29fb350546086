"""Rooms and places ranked by expected utility EU(r) = P(ρ|x)·U(r) from a robot location (eq. 2).

The Ranker indexes a map once (room and place positions, levels, which model room types each room is
an instance of) so that a query is a handful of numpy operations over all rooms or places: the path
costs per level, the utilities, one gather of the cached per-room probabilities and a sort. Ties in EU
are broken by the higher utility (the nearer location), then by name, so rankings are deterministic.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from knowledge.location_model import LocationModel, best_matching, type_match_matrix
from knowledge.model import Pose
from knowledge.path_cost import PathCostModel, RobotLocation
from knowledge.semantic_map import SemanticMap
from knowledge.utility import EPSILON, utility


@dataclass(frozen=True)
class RankedRoom:
    """One row of the paper's Table I. `room_type` is the model room type that gave `probability`
    (the room's first asserted type when none matched)."""

    room: str
    room_number: str | None
    room_type: str | None
    floor: int
    level: str
    path_cost: float
    probability: float
    utility: float
    expected_utility: float

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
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


@dataclass(frozen=True)
class _Scores:
    path_cost: np.ndarray
    utility: np.ndarray
    expected_utility: np.ndarray
    order: np.ndarray  # indices, best first


def _name_ranks(names: list[str]) -> np.ndarray:
    """Each name's position in sorted order: the last tie-breaker, computed once per map."""
    return np.argsort(np.argsort(np.array(names, dtype=object)))


class Ranker:
    """Expected-utility rankings over one map, for any object class and robot location."""

    def __init__(self, semantic_map: SemanticMap, location_model: LocationModel, cost_model: PathCostModel,
                 epsilon: float = EPSILON):
        self.map, self.location_model, self.cost_model, self.epsilon = semantic_map, location_model, cost_model, epsilon
        rooms = semantic_map.rooms
        self._rooms = rooms
        self._room_index = {room.name: i for i, room in enumerate(rooms)}
        self._room_levels = cost_model.level_indices([room.level for room in rooms])
        self._room_xy = np.array([(semantic_map.pose_of(room.name) or room.pose).xy() for room in rooms]).reshape(-1, 2)
        self._room_ranks = _name_ranks([room.name for room in rooms])
        places = semantic_map.places
        self._places = places
        self._place_levels = cost_model.level_indices([place.level for place in places])
        self._place_xy = np.array([place.pose.xy() for place in places]).reshape(-1, 2)
        self._place_ranks = _name_ranks([place.name for place in places])
        self._place_room = np.array([self._room_index.get(place.room, -1) if place.room else -1 for place in places],
                                    dtype=int)
        self._matches: tuple[tuple[str, ...], np.ndarray] | None = None

    def _type_matches(self) -> tuple[list[str], np.ndarray]:
        """Which model room types each room is an instance of (recomputed only if the types change)."""
        types = self.location_model.room_types
        if self._matches is None or self._matches[0] != tuple(types):
            matrix = type_match_matrix(self.map.hierarchy, [room.types for room in self._rooms], types)
            self._matches = (tuple(types), matrix)
        return types, self._matches[1]

    def room_probabilities(self, object_class: str) -> tuple[np.ndarray, np.ndarray]:
        """P per map room (its best matching room type's P(ρ|x), 0 if none) and that type's index."""
        _, matches = self._type_matches()
        return best_matching(matches, self.location_model.distribution_vector(object_class))

    def _score(self, robot: RobotLocation, level_index: np.ndarray, xy: np.ndarray, probability: np.ndarray,
               name_ranks: np.ndarray) -> _Scores:
        costs = self.cost_model.costs(robot, level_index, xy)
        utilities = np.asarray(utility(costs, self.epsilon), dtype=float).reshape(-1)
        expected = probability * utilities
        return _Scores(costs, utilities, expected, np.lexsort((name_ranks, -utilities, -expected)))

    def _type_name(self, type_index: int, asserted: tuple[str, ...]) -> str | None:
        if type_index >= 0:
            return self.location_model.room_types[type_index]
        return asserted[0] if asserted else None

    def rank_rooms(self, object_class: str, robot: RobotLocation, limit: int | None = None) -> list[RankedRoom]:
        """Every map room, best expected utility first (at most `limit`)."""
        probability, type_index = self.room_probabilities(object_class)
        scores = self._score(robot, self._room_levels, self._room_xy, probability, self._room_ranks)
        levels = self.cost_model.levels
        rows = []
        for i in scores.order[:limit].tolist():
            room = self._rooms[i]
            level = levels[self._room_levels[i]]
            rows.append(RankedRoom(room.name, room.room_number, self._type_name(int(type_index[i]), room.types),
                                   level.floor_number, level.name, float(scores.path_cost[i]),
                                   float(probability[i]), float(scores.utility[i]), float(scores.expected_utility[i])))
        return rows

    def rank_places(self, object_class: str, robot: RobotLocation, limit: int | None = None) -> list[RankedPlace]:
        """Every map place, best expected utility first; a place has the probability of its room."""
        room_probability, room_type = self.room_probabilities(object_class)
        inside = self._place_room >= 0
        probability = np.where(inside, room_probability[self._place_room], 0.0)
        type_index = np.where(inside, room_type[self._place_room], -1)
        scores = self._score(robot, self._place_levels, self._place_xy, probability, self._place_ranks)
        levels = self.cost_model.levels
        rows = []
        for i in scores.order[:limit].tolist():
            place = self._places[i]
            room = self._rooms[self._place_room[i]] if inside[i] else None
            level = levels[self._place_levels[i]]
            rows.append(RankedPlace(place.name, room.name if room else None, room.room_number if room else None,
                                    self._type_name(int(type_index[i]), room.types if room else ()),
                                    level.floor_number, level.name, place.pose, float(scores.path_cost[i]),
                                    float(probability[i]), float(scores.utility[i]),
                                    float(scores.expected_utility[i])))
        return rows

