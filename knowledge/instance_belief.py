"""Beliefs about individual objects: where each known object probably is now, and the one belief that joins them
to the class's.

A known object (an instance the robot saw, or the map's) was last seen at a search site (knowledge/building_model.py's
sites: the place nearest it facing the furniture it stood on, else the nearest site on its level). Now it is

    still there       with P(still there | time since that sighting, the misses there since, its class's moving
                      rate): the persistence model (knowledge/persistence.py), the rate learned from every known
                      object of the class: re-sightings at the same site, sightings elsewhere, misses;
    moved             otherwise, distributed by where objects of its class are (the building model's belief), with
                      the rooms near its last site favoured as far as the moves seen of the class show it
                      (`destination`); its last site keeps the class's share (moved again, it may be back).

Where it went if it moved, away from its last site, is a two-level Dirichlet tree on top of the class's belief
without that site, conditioned on where it was: the move stays on the site's floor with probability
θ_F ~ Beta(w·μ_F, w·(1 − μ_F)), μ_F the class's belief on that floor, and, on the floor, in its room with
θ_R ~ Beta(w·μ_R, w·(1 − μ_R)) likewise; the moves seen from that floor (room) update them (posterior means), the
belief within each part stays the class's. w = 2 (`LOCALITY_PRIOR`) is the weight of Laplace's rule: a few moves that
all stayed on the floor show a locality, one does not. Without moves seen it is the class's belief itself.

The unified belief of a search for a class joins the known objects that fit the description (those whose logo or
owner does not contradict it) to the class's belief over the sites:

    b(s) ∝ Σ_j p_j·[s = a_j]  +  Π_j (1 − p_j) · mean_j destination_j(s)

(p_j: P(still there) of object j, a_j its last site). With one known object it is exactly "there with p_j, else
where it went"; with none it is the class's belief itself, so every figure is then today's. In the expected-utility
list a known object's site has P = p_j (the paper's P = 1 when nothing moves: p_j → 1 as the rate goes to 0) plus,
as every place, its class probability scaled by the class's share of b there.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np

from knowledge.building_model import SearchSites, SiteBeliefs
from knowledge.model import Furniture, Pose, Size
from knowledge.persistence import MovingRate, PersistencePrior, Stretch, learn
from knowledge.relations import containing_furniture, supporting_furniture
from knowledge.semantic_map import SemanticMap

UNIFIED = "belief"  # the strategy that searches known objects' sites and the class's in one belief (trees, eval)
TRY_IN_ORDER = "try-in-order"  # the paper's: known objects first (P = 1), then the class's places (trees, eval)
LOCALITY_PRIOR = 2.0  # w: the class's belief's weight, in moves, in where a moved object went (Laplace's rule)
SAME_TIME = 1e-3  # seconds: a map event and a stored sighting this close are one sighting (recorded in both)


@dataclass(frozen=True)
class InstanceSighting:
    """Object `instance` (of `object_class`) was seen at search site `site` at `time` (s, the recording clock's)."""

    instance: str
    object_class: str
    site: str
    time: float


@dataclass(frozen=True)
class TimedMiss:
    """A search from `site` at `time` saw no object of `object_class`; one there would have been seen with
    probability `reliability` (the detector's rate at the distance, knowledge/building_model.py's Miss)."""

    site: str
    object_class: str
    time: float
    reliability: float


@dataclass(frozen=True)
class InstanceBelief:
    """What is believed of one known object now: its last sighting and P(still there)."""

    instance: str
    object_class: str
    site: str
    room: str | None
    last_seen: float  # the time of its last sighting (s)
    misses_since: int  # searches of that site since that saw no object of its class
    still_there: float  # P(it is still at `site`)
    moving_rate: float  # its class's posterior mean rate (moves per second)
    destination: np.ndarray = field(repr=False, compare=False)  # (sites,) where it is if it moved; sums to 1 (the
    # searches since that did not see it there taken into account)

    def row(self) -> dict[str, object]:
        """For logs and the interactive list."""
        return {"instance": self.instance, "object_class": self.object_class, "site": self.site, "room": self.room,
                "last_seen": self.last_seen, "misses_since": self.misses_since,
                "still_there": round(self.still_there, 6)}


# --- from a pose to a site -----------------------------------------------------------------------------
def site_of_pose(semantic_map: SemanticMap, sites: SearchSites, pose: Pose, size: Size | None) -> int | None:
    """The index of the search site an object at `pose` is searched from: the site nearest it among the places
    facing the furniture it stands on (or in), else the nearest site on its level; None off every level."""
    holder: Furniture | None = None
    if size is not None:
        holder = supporting_furniture(pose, size, semantic_map.furniture)
    holder = holder or containing_furniture(pose, semantic_map.furniture)
    facing = [sites.index[p.name] for p in semantic_map.places if holder is not None and p.in_front_of == holder.name]
    if not facing:
        level = semantic_map.level_at(pose)
        if level is None:
            return None
        facing = [i for i, name in enumerate(sites.levels) if name == level.name]
        if not facing:
            return None
    candidates = np.array(facing)
    distances = np.hypot(sites.xy[candidates, 0] - pose.x, sites.xy[candidates, 1] - pose.y)
    return int(candidates[int(np.argmin(distances))])


def map_sightings(semantic_map: SemanticMap, sites: SearchSites) -> list[InstanceSighting]:
    """The map's perception events of its object instances, as sightings at sites."""
    sightings = []
    for instance in semantic_map.objects:
        for event in semantic_map.events_of(instance.name):
            site = site_of_pose(semantic_map, sites, event.pose, instance.size)
            if site is not None:
                sightings.append(InstanceSighting(instance.name, instance.types[0], sites.names[site], event.time))
    return sightings


def merged(first: Iterable[InstanceSighting], second: Iterable[InstanceSighting]) -> list[InstanceSighting]:
    """Both lists of sightings in time order, a sighting in both (the same object, within SAME_TIME) once."""
    result = sorted(first, key=lambda s: (s.time, s.instance))
    seen: dict[str, list[float]] = {}
    for sighting in result:
        seen.setdefault(sighting.instance, []).append(sighting.time)
    for sighting in second:
        if not any(abs(t - sighting.time) <= SAME_TIME for t in seen.get(sighting.instance, ())):
            result.append(sighting)
            seen.setdefault(sighting.instance, []).append(sighting.time)
    return sorted(result, key=lambda s: (s.time, s.instance))


# --- stretches and the moving rates --------------------------------------------------------------------
IsA = Callable[[str, str], bool]  # is_a(class, ancestor)
Reliability = Callable[[str, str], float]  # (site, class) -> P(a search from the site sees one of the class there)


def absences(name: str, object_class: str, histories: Mapping[str, Sequence[InstanceSighting]],
             misses: Sequence[TimedMiss], is_a: IsA, reliability: Reliability) -> list[TimedMiss]:
    """The searches that did not see object `name`, in time order: the misses of searches for its class or an
    ancestor, and the sightings of other objects of its class at a site it was not seen at then (the robot searched
    that site and saw them, not it), with the detector's reliability there."""
    own = {(s.site, s.time) for s in histories.get(name, ())}
    result = [m for m in misses if is_a(object_class, m.object_class)]
    searched = {(s.site, s.time) for other, history in histories.items() if other != name for s in history
                if s.object_class == object_class}
    result += [TimedMiss(site, object_class, time, reliability(site, object_class))
               for site, time in searched - own]
    return sorted(result, key=lambda m: (m.time, m.site))


def _misses_at(misses: Sequence[TimedMiss], site: str, after: float, until: float) -> tuple[tuple[float, float], ...]:
    """(seconds after `after`, reliability) of the misses at `site` in (after, until]."""
    return tuple((m.time - after, m.reliability) for m in misses if m.site == site and after < m.time <= until)


def stretches(history: Sequence[InstanceSighting], misses: Sequence[TimedMiss], now: float,
              belief_at: Callable[[str], float]) -> list[Stretch]:
    """One object's stretches from its sightings (time order, up to `now`) and the searches that did not see it
    (`absences`); `belief_at(site)` is its class's belief at a site (the chance a moved object is back there)."""
    result = []
    for here, after in zip(history, [*history[1:], None]):
        until = after.time if after is not None else now
        held = _misses_at(misses, here.site, here.time, until)
        if after is None:
            result.append(Stretch(max(now - here.time, 0.0), "open", held))
        elif after.site == here.site:
            result.append(Stretch(until - here.time, "stayed", held, belief_at(here.site)))
        else:
            result.append(Stretch(until - here.time, "moved", held))
    return result


# --- where a moved object went -------------------------------------------------------------------------
def destination(sites: SearchSites, belief: np.ndarray, origin: int, moves: Sequence[tuple[int, int]],
                weight: float = LOCALITY_PRIOR) -> np.ndarray:
    """Where an object last seen at site `origin` is if it moved since: back there with the class's belief there
    (moved again, it may have returned), elsewhere as the class's `belief` without the origin, its floor and its room
    re-weighted by the `moves` seen of the class ((from, to) site indices), see the module docstring."""
    full = np.asarray(belief, dtype=float)
    full = full / full.sum() if full.sum() > 0 else np.full(sites.size, 1.0 / sites.size)
    back = float(full[origin])
    q = full.copy()
    q[origin] = 0.0
    if q.sum() <= 0:  # the class is never expected elsewhere (or the map has one site)
        return full
    q /= q.sum()
    levels = np.array(sites.levels, dtype=object)
    floor = levels == levels[origin]
    room = sites.group == sites.group[origin]
    floor[origin] = room[origin] = False
    departures = [(a, b) for a, b in moves if levels[a] == levels[origin]]
    stayed_on_floor = [(a, b) for a, b in departures if levels[b] == levels[origin]]
    from_room = [(a, b) for a, b in stayed_on_floor if sites.group[a] == sites.group[origin]]
    mu_floor = float(q[floor].sum())
    theta_floor = (weight * mu_floor + len(stayed_on_floor)) / (weight + len(departures))
    mu_room = float(q[room].sum()) / mu_floor if mu_floor > 0 else 0.0
    theta_room = (weight * mu_room + sum(sites.group[b] == sites.group[origin] for _, b in from_room)) \
        / (weight + len(from_room))
    parts = [(room, theta_floor * theta_room), (floor & ~room, theta_floor * (1.0 - theta_room)),
             (~floor & ~room, 1.0 - theta_floor)]
    away = np.zeros(sites.size)
    total = 0.0
    for mask, share in parts:
        mass = float(q[mask].sum())
        if mass > 0 and share > 0:
            away[mask] = share * q[mask] / mass
            total += share
    result = (1.0 - back) * (away / total if total > 0 else q)
    result[origin] = back
    return result


def moves_of(history: Sequence[InstanceSighting], sites: SearchSites) -> list[tuple[int, int]]:
    """The moves one object's sightings show: consecutive sightings at different sites, as site indices."""
    return [(sites.index[a.site], sites.index[b.site]) for a, b in zip(history, history[1:])
            if a.site != b.site and a.site in sites.index and b.site in sites.index]


# --- the beliefs ---------------------------------------------------------------------------------------
def instance_beliefs(sites: SearchSites, sightings: Sequence[InstanceSighting], misses: Sequence[TimedMiss],
                     now: float, is_a: IsA, class_beliefs: Callable[[str], SiteBeliefs], reliability: Reliability,
                     prior: PersistencePrior = PersistencePrior(),
                     wanted: Callable[[InstanceSighting], bool] = lambda s: True) -> list[InstanceBelief]:
    """The belief about every object with a sighting (up to `now`) that `wanted` accepts (by its last sighting);
    each class's moving rate is learned from all its objects' stretches, and where an object went from every search
    since its last sighting that did not see it (`absences`)."""
    histories: dict[str, list[InstanceSighting]] = {}
    for sighting in sorted(sightings, key=lambda s: (s.time, s.instance)):
        if sighting.time <= now and sighting.site in sites.index:
            histories.setdefault(sighting.instance, []).append(sighting)
    misses = [m for m in misses if m.time <= now and m.site in sites.index]
    chosen = [name for name, history in histories.items() if wanted(history[-1])]
    by_class: dict[str, list[str]] = {}
    for name, history in histories.items():
        by_class.setdefault(history[-1].object_class, []).append(name)
    unseen = {name: absences(name, histories[name][-1].object_class, histories, misses, is_a, reliability)
              for name in histories}
    rates: dict[str, MovingRate] = {}
    beliefs = []
    for name in chosen:
        last = histories[name][-1]
        belief = class_beliefs(last.object_class).belief
        if last.object_class not in rates:
            belief_at = lambda site: float(belief[sites.index[site]])  # noqa: E731
            evidence = [stretch for other in by_class[last.object_class]
                        for stretch in stretches(histories[other], unseen[other], now, belief_at)]
            rates[last.object_class] = learn(evidence, prior)
        rate = rates[last.object_class]
        moves = [move for other in by_class[last.object_class] for move in moves_of(histories[other], sites)]
        origin = sites.index[last.site]
        since = [(m.time - last.time, sites.index[m.site], m.reliability) for m in unseen[name] if m.time > last.time]
        still, moved = rate.located(max(now - last.time, 0.0), since, origin, destination(sites, belief, origin, moves))
        beliefs.append(InstanceBelief(name, last.object_class, last.site, sites.rooms[origin], last.time,
                                      sum(site == origin for _, site, _ in since), still, rate.mean, moved))
    return beliefs


def unified_beliefs(sites: SearchSites, class_beliefs: SiteBeliefs, instances: Sequence[InstanceBelief]) -> SiteBeliefs:
    """The known objects that fit the search joined to the class's belief (the module docstring's b); with none,
    the class's beliefs themselves."""
    if not instances:
        return class_beliefs
    still = np.array([i.still_there for i in instances])
    elsewhere = float(np.prod(1.0 - still))
    moved_to = np.mean([i.destination for i in instances], axis=0)
    belief = elsewhere * moved_to
    for instance, p in zip(instances, still.tolist()):
        belief[sites.index[instance.site]] += p
    total = belief.sum()
    belief = belief / total
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(class_beliefs.belief > 0, elsewhere * moved_to / total / class_beliefs.belief, 0.0)
    site_probability = class_beliefs.site_probability * scale
    for instance, p in zip(instances, still.tolist()):
        site_probability[sites.index[instance.site]] += p
    for array in (belief, site_probability):
        array.setflags(write=False)
    return replace(class_beliefs, belief=belief, site_probability=site_probability)
