"""P(ρ|x): where objects of a class are likely, combining knowledge sources (Kunze et al. 2012, eqs. 3-4).

Each source i (the commonsense table, the robot's experience) gives Pi(x|ρ) in Lidstone form; Bayes'
rule turns it into Pi(ρ|x) with a room prior that is uniform by default (KnowRob's reference
implementation lets the prior cancel out) or proportional to the source's room counts; the sources are
combined linearly, P(ρ|x) = Σ wi Pi(ρ|x), with Σ wi = 1.

Map rooms meet the model's room types through the class hierarchy: a room takes the probability of each
model room type it is an instance of (e.g. a FastFoodRestaurantSpace is a RestaurantSpace) and, having
several, its best one (room 73b2, LaboratoryRoom and Kitchen, takes Kitchen's). A room that is an instance
of no model room type (a bare RoomInAConstruction, a LaboratoryRoom when the table only knows Laboratory)
gets probability 0: the model says nothing about it, so it never outranks a room it does know, but it
still appears in rankings (after every known room, nearest first), so an exhaustive search reaches it.
An object class no source has tuples for backs off to its most specific ancestor that one has
(DrinkingMug -> Cup) when a hierarchy is given; otherwise it is an unknown term.

The furniture level (the paper's future work: P(object | kind of furniture or container)): sources may also
give furniture tuples (knowledge.commonsense.split_levels), a Lidstone model Pi(x|κ) over kinds of furniture
κ; with the kinds equally likely a priori (a building's pieces are its own prior: how often people mention a
kind says nothing of how much one piece holds), Pi(κ|x) = Pi(x|κ) / Σκ' Pi(x|κ'), combined with the same
weights, P(κ|x) = Σ wi Pi(κ|x), over the sources that have furniture tuples (renormalised). A kind no source has
a tuple for takes what Lidstone's law gives one (λ / (0 + λ·n), each source's own n), a small positive figure.
An object class no furniture source has tuples for backs off like the room level; with none for any ancestor
either, the furniture level says nothing (`kind_probabilities` is None) and a room's share is split evenly
over its locations, as without it. What kind a search site is (the piece a place faces, unless a closed
container, whose top is not its inside; an inside's container or drawer) is knowledge.building_model.site_kinds,
the weight it takes knowledge.ranking.Ranker.site_weights.
"""
from __future__ import annotations

import math
from typing import Literal, Mapping, Protocol, Sequence

import numpy as np

from knowledge.commonsense import LidstoneModel
from knowledge.semantic_map import TypeHierarchy, UnknownTermError

Prior = Literal["uniform", "counts"]
PRIORS: tuple[Prior, ...] = ("uniform", "counts")
WEIGHT_TOLERANCE = 1e-9


class WeightsError(ValueError):
    """Source weights that are negative, name unknown sources or do not sum to 1."""


class CountSource(Protocol):
    """Anything that yields a Lidstone model and says when its counts changed."""

    @property
    def revision(self) -> int: ...

    def lidstone(self) -> LidstoneModel: ...


def check_weights(weights: Mapping[str, float], sources: Sequence[str]) -> None:
    """Reject weights that do not name exactly the sources, are negative, or do not sum to 1."""
    shown = ", ".join(f"{name}={weight:g}" for name, weight in weights.items())
    if set(weights) != set(sources):
        raise WeightsError(f"weights ({shown}) must name exactly the sources {', '.join(sources)}")
    if any(weight < 0 or not math.isfinite(weight) for weight in weights.values()):
        raise WeightsError(f"weights ({shown}) must be finite and non-negative")
    total = math.fsum(weights.values())
    if abs(total - 1.0) > WEIGHT_TOLERANCE:
        raise WeightsError(f"weights ({shown}) sum to {total:.12g}, not 1")


def check_prior(prior: str) -> None:
    if prior not in PRIORS:
        raise ValueError(f"unknown room prior '{prior}' (use {' or '.join(PRIORS)})")


def posterior(model: LidstoneModel, object_class: str, prior: Prior) -> np.ndarray:
    """Pi(ρ|x) over `model.room_types` by Bayes' rule (eq. 4)."""
    check_prior(prior)
    joint = model.likelihoods(object_class)
    if prior == "counts":
        totals = model.room_totals()
        joint = joint * totals / totals.sum()
    return joint / joint.sum()


class LocationModel:
    """P(ρ|x) from weighted sources, cached per object class until a source's counts change."""

    def __init__(self, sources: Mapping[str, CountSource], weights: Mapping[str, float] | None = None,
                 prior: Prior = "uniform", hierarchy: TypeHierarchy | None = None,
                 furniture: Mapping[str, CountSource] | None = None):
        if not sources:
            raise ValueError("a location model needs at least one source")
        self.sources = dict(sources)
        self.furniture = dict(furniture or {})  # the furniture level's sources, named as (some of) `sources`
        unknown = set(self.furniture) - set(self.sources)
        if unknown:
            raise ValueError(f"furniture sources {', '.join(sorted(unknown))} are not sources of the model")
        self.weights = dict(weights) if weights is not None else {name: 1 / len(sources) for name in sources}
        check_weights(self.weights, list(self.sources))
        check_prior(prior)
        self.prior: Prior = prior
        self.hierarchy = hierarchy
        self._cache: dict[tuple[str, tuple[int, ...]], np.ndarray] = {}
        self._kinds: dict[tuple[str, str, tuple[int, ...]], tuple[np.ndarray, float] | None] = {}
        self._room_types: tuple[tuple[int, ...], list[str]] | None = None

    def reweighted(self, weights: Mapping[str, float] | None) -> "LocationModel":
        """The same sources (both levels), prior and hierarchy under other weights."""
        return LocationModel(self.sources, weights, self.prior, self.hierarchy, self.furniture)

    def with_sources(self, replaced: Mapping[str, CountSource]) -> "LocationModel":
        """The same model with the room-type sources named in `replaced` replaced (weights, prior, hierarchy and
        furniture level kept)."""
        unknown = set(replaced) - set(self.sources)
        if unknown:
            raise ValueError(f"sources {', '.join(sorted(unknown))} are not sources of the model")
        return LocationModel({**self.sources, **replaced}, self.weights, self.prior, self.hierarchy, self.furniture)

    def _revisions(self) -> tuple[int, ...]:
        return tuple(source.revision for source in (*self.sources.values(), *self.furniture.values()))

    @property
    def room_types(self) -> list[str]:
        """Every room type any source knows, sorted; the order of `distribution_vector`."""
        revisions = self._revisions()
        if self._room_types is None or self._room_types[0] != revisions:
            types = sorted({rho for source in self.sources.values() for rho in source.lidstone().room_types})
            self._room_types = (revisions, types)
        return self._room_types[1]

    def object_classes(self) -> set[str]:
        return {x for source in self.sources.values() for x in source.lidstone().object_classes}

    def concept_for(self, object_class: str) -> str:
        """The class whose tuples stand for `object_class`: itself, else its most specific known ancestor."""
        known = self.object_classes()
        concept = self._most_specific(object_class, known)
        if concept is None:
            raise UnknownTermError("object class", object_class, known)
        return concept

    def _most_specific(self, object_class: str, known: set[str]) -> str | None:
        """`object_class` if `known` holds it, else its most specific ancestor there; None if there is none."""
        if object_class in known:
            return object_class
        hierarchy = self.hierarchy
        if hierarchy is not None and hierarchy.knows(object_class):
            candidates = [a for a in hierarchy.ancestors[object_class] if a in known]
            if candidates:
                return max(candidates, key=lambda a: (len(hierarchy.ancestors.get(a, ())), a))
        return None

    def distribution_vector(self, object_class: str) -> np.ndarray:
        """P(ρ|x) aligned with `room_types` (read-only array)."""
        key = (object_class, self._revisions())
        cached = self._cache.get(key)
        if cached is not None:
            return cached
        concept = self.concept_for(object_class)
        types = self.room_types
        index = {rho: j for j, rho in enumerate(types)}
        combined = np.zeros(len(types))
        for name, source in self.sources.items():
            model = source.lidstone()
            columns = [index[rho] for rho in model.room_types]
            combined[columns] += self.weights[name] * posterior(model, concept, self.prior)
        combined.setflags(write=False)
        self._cache = {k: v for k, v in self._cache.items() if k[1] == key[1]}
        self._cache[key] = combined
        return combined

    def unknown_type_probability(self, object_class: str) -> float:
        """What P(ρ|x) would be for a room type no source has a tuple for, by each source's own Lidstone law
        (P(x|ρ) = λ/(0 + λ·n) = 1/n, then Bayes' rule with the sources' type prior, the known types'
        normaliser kept): a small positive figure under the uniform prior, 0 under the counts prior (such
        a type has no counts). The rankings give such rooms 0; the learning model (building_model) uses this."""
        if self.prior == "counts":
            return 0.0
        concept = self.concept_for(object_class)
        total = 0.0
        for name, source in self.sources.items():
            model = source.lidstone()
            total += self.weights[name] * (1.0 / len(model.object_classes)) / model.likelihoods(concept).sum()
        return total

    # --- the furniture level -------------------------------------------------------------------------
    @property
    def furniture_kinds(self) -> list[str]:
        """Every kind of furniture a furniture source knows, sorted; the order of `kind_probabilities`."""
        return sorted({kind for source in self.furniture.values() for kind in source.lidstone().room_types})

    def furniture_concept(self, object_class: str) -> str | None:
        """The class whose furniture tuples stand for `object_class`: itself, else its most specific ancestor a
        furniture source knows; None if there is none."""
        return self._most_specific(object_class,
                                   {x for source in self.furniture.values() for x in source.lidstone().object_classes})

    def kind_probabilities(self, object_class: str) -> tuple[np.ndarray, float] | None:
        """(P(κ|x) aligned with `furniture_kinds`, the figure of a kind no source knows), or None where the
        furniture level says nothing about the class (the module docstring)."""
        key = ("furniture", object_class, self._revisions())
        if key in self._kinds:
            return self._kinds[key]
        concept = self.furniture_concept(object_class)
        result = None
        if concept is not None:
            kinds = self.furniture_kinds
            index = {kind: j for j, kind in enumerate(kinds)}
            total_weight = math.fsum(self.weights[name] for name in self.furniture)
            combined, unknown = np.zeros(len(kinds)), 0.0
            for name, source in self.furniture.items():
                weight = self.weights[name] / total_weight if total_weight > 0 else 1.0 / len(self.furniture)
                model = source.lidstone()
                likelihoods = model.likelihoods(concept)
                normaliser = float(likelihoods.sum())
                combined[[index[kind] for kind in model.room_types]] += weight * likelihoods / normaliser
                unknown += weight * (1.0 / len(model.object_classes)) / normaliser
            combined.setflags(write=False)
            result = (combined, unknown)
        self._kinds = {k: v for k, v in self._kinds.items() if k[2] == key[2]}
        self._kinds[key] = result
        return result

    def distribution(self, object_class: str) -> dict[str, float]:
        """locationOf(ρ, x, P) for every room type ρ, most likely first."""
        pairs = zip(self.room_types, self.distribution_vector(object_class).tolist())
        return dict(sorted(pairs, key=lambda pair: (-pair[1], pair[0])))

    def probability(self, room_type: str, object_class: str) -> float:
        """P(ρ|x) for one room type; 0 for a type no source knows."""
        types = self.room_types
        if room_type not in types:
            return 0.0
        return float(self.distribution_vector(object_class)[types.index(room_type)])


def type_match_matrix(hierarchy: TypeHierarchy, entity_types: Sequence[Sequence[str]],
                      room_types: Sequence[str]) -> np.ndarray:
    """matrix[i, j] is True when entity i (by its asserted types) is an instance of room type j."""
    matrix = np.zeros((len(entity_types), len(room_types)), dtype=bool)
    for i, types in enumerate(entity_types):
        for j, rho in enumerate(room_types):
            matrix[i, j] = hierarchy.any_is_a(types, rho)
    return matrix


def most_specific(hierarchy: TypeHierarchy, types: Sequence[str]) -> list[str]:
    """Those of `types` that none of the others is a kind of: a kitchen's Kitchen, not also the RoomInAConstruction
    every room of a KnowRob map is (a source that knows both says more of kitchens by the first)."""
    return [t for t in types if not any(u != t and hierarchy.is_a(u, t) for u in types)]


def specific_match_matrix(hierarchy: TypeHierarchy, entity_types: Sequence[Sequence[str]],
                          room_types: Sequence[str]) -> np.ndarray:
    """matrix[i, j] is True when room type j is one of the most specific of the types entity i is an instance of
    (`most_specific`): a room is described by the most specific types the model knows for it. Taking the best of all
    its types instead would give every room the probability of a type all rooms are, as soon as a source learns it."""
    matrix = type_match_matrix(hierarchy, entity_types, room_types)
    for i in range(len(matrix)):
        matched = [room_types[int(j)] for j in np.flatnonzero(matrix[i])]
        if len(matched) > 1:
            keep = set(most_specific(hierarchy, matched))
            matrix[i] = [matrix[i, j] and room_types[j] in keep for j in range(len(room_types))]
    return matrix


def best_matching(matches: np.ndarray, distribution: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per entity: the best probability among its matching room types and that type's index (-1: none)."""
    masked = np.where(matches, distribution[np.newaxis, :], -1.0)
    best = masked.argmax(axis=1) if masked.shape[1] else np.zeros(len(masked), dtype=int)
    probabilities = masked[np.arange(len(masked)), best] if masked.shape[1] else np.zeros(len(masked))
    unmatched = probabilities < 0
    return np.where(unmatched, 0.0, probabilities), np.where(unmatched, -1, best)
