"""The paper's Prolog predicates as a Python facade (Kunze et al. 2012, Section IV-B/C).

    locatedAt(Obj, Pose)            -> KnowledgeBase.located_at(name)
    lookForAt(Obj, Pose)            -> KnowledgeBase.look_for_at(name)         (places to stand)
    hasType(Obj, Type)              -> KnowledgeBase.has_type(name, type) / instances_of(type)
    locationOf(LocType, ObjType, P) -> KnowledgeBase.location_of(term[, room_type])
    utilityOf(Loc, Pose, U)         -> KnowledgeBase.utility_of(name, robot)
    utilitiesOf(Locs, Pose, PUtils) -> KnowledgeBase.utilities_of(names, robot)
    expectedUtilities(RTProbs, PUtils, ExpUtils) -> KnowledgeBase.expected_utilities(probs, utils)

Object arguments accept natural-language terms ("mug") as well as concepts (Cup). The fast paths
`rank_rooms` / `rank_places` compute the same expected utilities over a whole map in one go.
"""
from __future__ import annotations

import logging
import uuid
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterable, Literal, Mapping, Sequence, overload

from knowledge.building_model import LearningParameters, Miss, SearchOutcome, SiteBeliefs, miss_at, site_kinds
from knowledge.commonsense import DEFAULT_LAMBDA, LidstoneModel, LocationTuple, load_levels
from knowledge.experience import ExperienceStore
from knowledge.instance_belief import (InstanceBelief, InstanceSighting, Reliability, instance_beliefs, map_sightings,
                                       merged, site_of_pose, unified_beliefs)
from knowledge.location_model import CountSource, LocationModel, Prior, check_weights, most_specific
from knowledge.model import Furniture, Level, ObjectInstance, Place, Pose, Room, Size
from knowledge.path_cost import ElevatorCost, EuclideanCost, GridCost, PathCostModel, RobotLocation
from knowledge.persistence import PersistencePrior
from knowledge.ranking import RankedInside, RankedPlace, RankedRoom, Ranker
from knowledge.relations import containing_furniture, in_room, supporting_furniture
from knowledge.semantic_map import Entity, SemanticMap, UnknownTermError
from knowledge.terms import TermTable
from knowledge.utility import EPSILON, utility

if TYPE_CHECKING:
    from knowledge.owl_store import OwlStore

log = logging.getLogger(__name__)

PlanarKind = Literal["euclidean", "grid"]
PLANAR_KINDS: tuple[PlanarKind, ...] = ("euclidean", "grid")


def _seed(model: LidstoneModel) -> list[LocationTuple]:
    """A Lidstone model's counts as the tuples they count (an experience store's seed)."""
    return [LocationTuple(x, location) for (x, location), count in model.counts.items() for _ in range(count)]


class NotLocatedError(LookupError):
    """A location predicate asked about an individual with no known pose or level."""


class KnowledgeBase:
    """A map, a location model and a path-cost model behind the paper's predicates."""

    def __init__(self, semantic_map: SemanticMap, location_model: LocationModel,
                 cost_model: PathCostModel | None = None, terms: TermTable | None = None,
                 epsilon: float = EPSILON, experience: ExperienceStore | None = None,
                 owl_store: OwlStore | None = None, learning: LearningParameters = LearningParameters(),
                 persistence: PersistencePrior = PersistencePrior()):
        self.map = semantic_map
        self.owl_store = owl_store  # the OWL store of record, when the map was loaded with one
        self.location_model = location_model
        self.cost_model = cost_model if cost_model is not None else PathCostModel(semantic_map)
        self.terms = terms if terms is not None else TermTable.load()
        self.epsilon = epsilon
        self.experience = experience
        self.learning = learning
        self.persistence = persistence  # the prior of every class's moving rate (knowledge/persistence.py)
        self._view_reliability: dict[tuple[str, str], float] = {}
        self.mission = uuid.uuid4().hex  # the label this knowledge base's outcomes are recorded under
        self.ranker = Ranker(semantic_map, location_model, self.cost_model, epsilon, experience, learning)

    @classmethod
    def load(cls, map_path: Path | str | None = None, commonsense_path: Path | str | None = None, *,
             experience_path: Path | str | None = None, weights: Mapping[str, float] | None = None,
             prior: Prior = "uniform", lam: float = DEFAULT_LAMBDA, terms_path: Path | str | None = None,
             path_cost: PlanarKind = "euclidean", elevator: ElevatorCost | None = None,
             with_owl_store: bool = False, read_only_experience: bool = False,
             learning: LearningParameters = LearningParameters(), room_type: str | None = None) -> "KnowledgeBase":
        """Build from files; None means the project's default building, commonsense table and terms.

        Sources are named "commonsense" and, with an experience file, "experience" (seeded from the
        same tuples; see `open_experience`); without weights, the sources share equal weight. `path_cost`
        picks the planar part: the paper's straight line or A* on each level's occupancy grid.
        `with_owl_store` also keeps the map's owlready2 store, which then records every observation
        (`owl_store.save`). `room_type`: the type of the room made for a KnowRob map without rooms.
        """
        from knowledge.maps import load_map, load_map_with_store

        if path_cost not in PLANAR_KINDS:
            raise ValueError(f"unknown path cost '{path_cost}' (use {' or '.join(PLANAR_KINDS)})")
        owl_store = None
        if with_owl_store:
            semantic_map, owl_store = load_map_with_store(map_path, room_type)
        else:
            semantic_map = load_map(map_path, room_type)
        rooms, furniture = load_levels(commonsense_path, semantic_map.hierarchy)
        commonsense = LidstoneModel.from_tuples(rooms, lam)
        model = LocationModel({"commonsense": commonsense}, None if experience_path is not None else weights,
                              prior, semantic_map.hierarchy, {"commonsense": LidstoneModel.from_tuples(furniture, lam)})
        planar = GridCost.from_map(semantic_map) if path_cost == "grid" else EuclideanCost()
        kb = cls(semantic_map, model, PathCostModel(semantic_map, planar, elevator), TermTable.load(terms_path),
                 owl_store=owl_store, learning=learning)
        if experience_path is not None:
            kb.open_experience(experience_path, weights, read_only=read_only_experience)
        return kb

    def open_experience(self, path: Path | str, weights: Mapping[str, float] | None = None,
                        read_only: bool = False) -> ExperienceStore:
        """Add the robot's experience store at `path` as the source "experience" (a new store starts from
        the commonsense tuples, as in the paper). Separate from `load` so that a caller can check all its
        input before the store file is created (the mission runner opens it only once the run is valid)."""
        if "experience" in self.location_model.sources:
            raise RuntimeError("this knowledge base already has an experience store")
        sources: dict[str, CountSource] = {**self.location_model.sources}
        if weights is not None:
            check_weights(weights, [*sources, "experience"])
        commonsense = sources["commonsense"].lidstone()
        model = self.location_model
        furniture = model.furniture.get("commonsense")
        store = ExperienceStore(path, _seed(commonsense), commonsense.lam, read_only=read_only,
                                initial_furniture=_seed(furniture.lidstone()) if furniture is not None else ())
        furniture_sources = {**model.furniture, **({"experience": store.furniture} if store.furniture else {})}
        self.location_model = LocationModel({**sources, "experience": store}, weights, model.prior, model.hierarchy,
                                            furniture_sources)
        self.experience = store
        self.ranker = Ranker(self.map, self.location_model, self.cost_model, self.epsilon, store, self.learning,
                             inspection_times=self.ranker.inspection_times)
        return store

    # --- terms --------------------------------------------------------------------------
    def concept(self, term: str) -> str:
        """The object class a user's word names ("mug" -> Cup); UnknownTermError if none."""
        known = self.location_model.object_classes() | set(self.map.hierarchy.ancestors)
        concept = self.terms.resolve(term, known)
        try:
            self.location_model.concept_for(concept)  # can some source (or an ancestor's tuples) answer?
        except UnknownTermError:
            if concept == term:
                raise
            raise UnknownTermError(f"object class (for the term '{term}')", concept,
                                   self.location_model.object_classes()) from None
        return concept

    # --- assertional predicates ------------------------------------------------------------
    def located_at(self, name: str, at_time: float | None = None) -> Pose | None:
        """locatedAt: the latest perceived pose (at or before `at_time`), or the map pose."""
        return self.map.pose_of(name, at_time)

    def has_type(self, name: str, class_name: str) -> bool:
        """hasType(Obj, Type) for a given individual, through the class hierarchy."""
        return self.map.has_type(name, class_name)

    def instances_of(self, class_name: str) -> list[Entity]:
        """hasType(Obj, Type) with only the type given: every individual of the class or below."""
        return self.map.instances_of(class_name)

    def level_of(self, name: str) -> Level:
        """The level an individual is on (asserted, or from its perceived elevation)."""
        entity = self.map.entity(name)
        if isinstance(entity, Level):
            return entity
        level_name = getattr(entity, "level", None)
        if level_name is not None:
            return self.map.level(level_name)
        pose = self.map.pose_of(name)
        level = self.map.level_at(pose) if pose is not None else None
        if level is None:
            raise NotLocatedError(f"'{name}' has no known level")
        return level

    def room_of(self, name: str) -> Room | None:
        """inRoom: the room an individual is in (a room is in itself)."""
        entity = self.map.entity(name)
        if isinstance(entity, Room):
            return entity
        room_name = getattr(entity, "room", None)
        if room_name is None and isinstance(entity, ObjectInstance):
            pose = self.map.pose_of(name)
            room_name = in_room(pose, self.level_of(name).name, self.map.rooms) if pose is not None else None
        return self.map.entity(room_name) if room_name is not None else None  # type: ignore[return-value]

    def look_for_at(self, name: str) -> list[Place]:
        """lookForAt: the places from which an individual may be perceived.

        A place is its own; a room offers all its places; furniture the places in front of it; an object
        the places in front of the furniture it stands on or in, else the nearest place on its level.
        """
        entity = self.map.entity(name)
        if isinstance(entity, Place):
            return [entity]
        if isinstance(entity, Room):
            return self.map.places_in(name)
        pose = self.map.pose_of(name)
        if pose is None:
            return []
        holder = entity if isinstance(entity, Furniture) else None
        if isinstance(entity, ObjectInstance):
            holder = supporting_furniture(pose, entity.size, self.map.furniture) or \
                containing_furniture(pose, self.map.furniture)
        if holder is not None:
            facing = [place for place in self.map.places if place.in_front_of == holder.name]
            if facing:
                return facing
        level = self.level_of(name).name
        on_level = [place for place in self.map.places if place.level == level]
        return sorted(on_level, key=lambda place: place.pose.planar_distance(pose))[:1]

    # --- probabilistic and computable predicates ---------------------------------------------
    @overload
    def location_of(self, object_term: str, room_type: None = None) -> dict[str, float]: ...

    @overload
    def location_of(self, object_term: str, room_type: str) -> float: ...

    def location_of(self, object_term: str, room_type: str | None = None) -> float | dict[str, float]:
        """locationOf: P(ρ|x) for one room type, or {room type: P} for all, most likely first."""
        concept = self.concept(object_term)
        if room_type is None:
            return self.location_model.distribution(concept)
        return self.location_model.probability(room_type, concept)

    def path_cost_of(self, name: str, robot: RobotLocation) -> float:
        """The path cost from the robot to an individual's pose (inf if no elevator connects them)."""
        pose = self.map.pose_of(name)
        if pose is None:
            raise NotLocatedError(f"'{name}' has no known pose")
        return self.cost_model.cost(robot, self.level_of(name).name, pose.xy())

    def utility_of(self, name: str, robot: RobotLocation) -> float:
        """utilityOf: U = 1/(atan(path cost) + ε) of an individual's location."""
        return float(utility(self.path_cost_of(name, robot), self.epsilon))

    def utilities_of(self, names: Iterable[str], robot: RobotLocation) -> list[tuple[str, float]]:
        """utilitiesOf: (name, U) pairs, highest utility first."""
        pairs = [(name, self.utility_of(name, robot)) for name in names]
        return sorted(pairs, key=lambda pair: (-pair[1], pair[0]))

    def expected_utilities(self, probabilities: Mapping[str, float],
                           utilities: Sequence[tuple[str, float]]) -> list[tuple[str, float]]:
        """expectedUtilities: (name, P·U) pairs, best first; P is that of the best room type the
        location's room is an instance of (0 if it matches none, or is in no room)."""
        results = []
        for name, value in utilities:
            room = self.room_of(name)
            matching = [p for rho, p in probabilities.items()
                        if room is not None and self.map.hierarchy.any_is_a(room.types, rho)]
            results.append((name, max(matching, default=0.0) * value))
        return sorted(results, key=lambda pair: (-pair[1], pair[0]))

    # --- fast whole-map rankings ------------------------------------------------------------------
    def rank_rooms(self, object_term: str, robot: RobotLocation, limit: int | None = None) -> list[RankedRoom]:
        return self.ranker.rank_rooms(self.concept(object_term), robot, limit)

    def rank_places(self, object_term: str, robot: RobotLocation, limit: int | None = None,
                    beliefs: SiteBeliefs | None = None) -> list[RankedPlace]:
        return self.ranker.rank_places(self.concept(object_term), robot, limit, beliefs)

    def rank_insides(self, object_term: str, robot: RobotLocation, limit: int | None = None) -> list[RankedInside]:
        """The containers' insides, best expected utility first, their opening and closing counted."""
        return self.ranker.rank_insides(self.concept(object_term), robot, limit)

    # --- learning -------------------------------------------------------------------------------
    def room_types_of(self, room_name: str) -> list[str]:
        """The room types a sighting in the room adds Pexp tuples for: the most specific model room types the room
        is an instance of (those its probability is read from, location_model.specific_match_matrix), or, if it is
        none, every type asserted for it (so the robot learns this building's types)."""
        room = self.map.entity(room_name)
        if not isinstance(room, Room):
            raise UnknownTermError("room", room_name, (r.name for r in self.map.rooms))
        hierarchy = self.map.hierarchy
        return most_specific(hierarchy, [rho for rho in self.location_model.room_types
                                         if hierarchy.any_is_a(room.types, rho)]) or list(room.types)

    def furniture_kinds_of(self, site: str) -> list[str]:
        """The kinds of furniture a sighting from `site` adds furniture tuples for: every kind the furniture level
        knows that what the site looks in or on is an instance of (knowledge.building_model.site_kinds). Unlike a
        room's types, a kind the level does not know is not learnt: the level is about containers' insides, and a
        top the room level covers (a desk, a table) would only take a room's share from its other sites."""
        types = site_kinds(self.map, site) if site in self.ranker.sites.index else ()
        return [kind for kind in self.location_model.furniture_kinds if self.map.hierarchy.any_is_a(types, kind)]

    def miss_at(self, site: str, stand_xy: tuple[float, float], object_term: str) -> Miss:
        """What a search from `site` (a place, or a place-less room) that saw no object of the class says: the
        detector's measured reliability over the surface searched, from the base at `stand_xy`."""
        room = self.map.entity(site)
        room_name = room.name if isinstance(room, Room) else getattr(room, "room", None)
        return miss_at(self.map, site, room_name, stand_xy, self.concept(object_term))

    def record_outcome(self, outcome: SearchOutcome, mission: str | None = None) -> dict[str, list[str]]:
        """The one learning call: add a search's sightings and misses to the experience store, in one committed
        transaction, under `mission` (default: this knowledge base's own label; outcomes of one mission may
        come in several calls). Each sighting also adds Pexp tuples for its room's types (`room_types_of`), but
        one of a known object where it was last seen (it stayed: no new draw). Returns the room types recorded per
        room of a sighting."""
        if self.experience is None:
            raise RuntimeError("this knowledge base has no experience store to record into")
        concept = self.concept(outcome.object_class)
        types: dict[str | None, list[str]] = {s.room: self.room_types_of(s.room) for s in outcome.sightings
                                              if s.room is not None}
        drawn = self.experience.record_outcome(self.map.name, mission or self.mission, concept,
                                               [(s, types.get(s.room, []), self.furniture_kinds_of(s.site))
                                                for s in outcome.sightings], outcome.misses, outcome.time)
        recorded = {s.room: types[s.room] for s, new in zip(outcome.sightings, drawn) if new and s.room is not None}
        seen = "; ".join(f"seen from {s.site} in {s.room} "
                         f"({', '.join(recorded.get(s.room, []) if s.room is not None else [])})"
                         for s in outcome.sightings)
        log.info("experience: %s %s%s", concept, seen, f"{'; ' if seen else ''}{len(outcome.misses)} misses"
                 if outcome.misses or not seen else "")
        for miss in outcome.misses:
            log.debug("experience: no %s from %s (%.1f m, reliability %.2f)", concept, miss.site, miss.distance,
                      miss.reliability)
        return recorded

    # --- beliefs about individual objects ----------------------------------------------------------------
    def instance_sightings(self) -> list[InstanceSighting]:
        """Every sighting of a known object: the map's perception events and the experience store's sightings
        (from this and earlier missions), each once, in time order."""
        stored = self.experience.instance_sightings(self.map.name) if self.experience is not None else []
        return merged(map_sightings(self.map, self.ranker.sites), stored)

    def latest_record(self) -> float | None:
        """When the latest sighting or miss this knowledge holds was made (s, the recording clocks'), or None."""
        misses = self.experience.timed_misses(self.map.name) if self.experience is not None else []
        times = [s.time for s in self.instance_sightings()] + [m.time for m in misses]
        return max(times, default=None)

    def instance_beliefs(self, object_term: str, now: float, fits: Callable[[str], bool] = lambda name: True,
                         ranker: Ranker | None = None, reliability: Reliability | None = None) -> list[InstanceBelief]:
        """What is believed now (`now`: the mission's clock, s) of each known object of the class (or below) that
        `fits` accepts by name: its last site, P(still there), where it is if it moved (knowledge/instance_belief.py),
        with the class beliefs of `ranker` (default: this knowledge base's) and the reliability of a view that saw
        other objects and not it (default: the robot's detector's, `view_reliability`)."""
        concept = self.concept(object_term)
        ranker = ranker or self.ranker
        hierarchy = self.map.hierarchy
        misses = self.experience.timed_misses(self.map.name) if self.experience is not None else []
        return instance_beliefs(ranker.sites, self.instance_sightings(), misses, now, hierarchy.is_a, ranker.beliefs,
                                reliability or self.view_reliability, self.persistence,
                                lambda s: hierarchy.is_a(s.object_class, concept) and fits(s.instance))

    def site_of(self, pose: Pose, size: Size | None) -> str | None:
        """The search site an object at `pose` is searched from (`instance_belief.site_of_pose`)."""
        index = site_of_pose(self.map, self.ranker.sites, pose, size)
        return self.ranker.sites.names[index] if index is not None else None

    def logo_of(self, instance: str) -> str | None:
        """The logo of a known object: the map's, else the last one read on it (the experience store's)."""
        entity = next((o for o in self.map.objects if o.name == instance), None)
        logo = entity.logo if entity is not None else None
        if logo is None and self.experience is not None:
            logo = self.experience.instance_logos(self.map.name).get(instance)
        return logo

    def view_reliability(self, site: str, object_class: str) -> float:
        """P(a search from `site`, standing there, sees an object of the class on what it searches) (`miss_at`;
        computed once per site and class)."""
        key = (site, object_class)
        if key not in self._view_reliability:
            i = self.ranker.sites.index[site]
            self._view_reliability[key] = self.miss_at(site, tuple(self.ranker.sites.xy[i]), object_class).reliability
        return self._view_reliability[key]

    def unified_beliefs(self, object_term: str, instances: Sequence[InstanceBelief],
                        ranker: Ranker | None = None) -> SiteBeliefs:
        """The class's beliefs over the sites (`ranker`'s, default this knowledge base's) joined with those of the
        known objects `instances` (which fit the search): what the unified strategy plans with; with none, the
        class's own."""
        ranker = ranker or self.ranker
        return unified_beliefs(ranker.sites, ranker.beliefs(self.concept(object_term)), instances)
