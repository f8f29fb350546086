"""The location model that learns this building: where objects of a class are, room by room and place by place.

The room-type model (P(ρ|x), commonsense and experience combined, knowledge/location_model.py) says how
likely a room of each type is; it cannot say that in *this* building cups are in Anna's office and never
in the lab. This model takes it as the prior of a hierarchical Dirichlet-multinomial (a Dirichlet tree)
over the building's search sites — its places, the insides of its containers that have a place to open them
from (knowledge.insides), and the centre of every room that has no place — with three levels, the room types
of the building (each room counted under the type its probability is read from; rooms of no type the model
knows under their own most specific types), the rooms of a type, the sites of a room:

    type shares   ψ ~ Dirichlet(κ·M),   M_t = Σ_{r of type t} m_r, m_r = the room's type probability, normalised
                                        over the rooms (a type's prior share grows with its rooms)
    room shares   θ_t ~ Dirichlet(γ·|t|·m_r/M_t)   over the type's |t| rooms (an even split: m_r/M_t = 1/|t|)
    site shares   φ_r ~ Dirichlet(β·|r|·f_r)   over the room's |r| sites, f_r their furniture-level shares

and each sighting of an object of the class at site s of room r of type t is one draw (t, r, s). A site's furniture-level
share f_rs is its kind's P(κ|x) (the location model's furniture level: the kind of the piece a place faces, or
of the container or drawer an inside is in), normalised over the room's sites; where the furniture level says
nothing of the class it is 1/|r|, the even split. The belief the planners use is the posterior mean, in closed
form:

    P(s) = (κ·M_t + n_t) / (κ + N) · (γ·|t|·m_r/M_t + n_r) / (γ·|t| + n_t) · (β·|r|·f_rs + n_s) / (β·|r| + n_r)

κ (`room_prior`) is the room-type model's weight in missions: after κ sightings of the class the building's own
counts and the type model weigh the same. Optionally (`learn_room_prior`, off by default: on the must-show runs it
helps where objects move and hurts eng2's static Cup, docs/evaluation.md) κ is learned: a prior of median κ₀ =
`room_prior`, p(κ) ∝ κ₀/(κ₀ + κ)², and the posterior over κ given the sightings' type counts n (the
Dirichlet-multinomial's marginal likelihood, Γ(κ)/Γ(κ+N)·Π_t Γ(κM_t + n_t)/Γ(κM_t)) weighs the posterior means of
a grid of κ over six decades around κ₀: sightings that keep to the type model keep κ high, sightings in types it
thought unlikely lower it, and the building's own counts then weigh sooner. γ (`room_split_prior`) is the even
split of a type over its rooms' weight in sightings per room, β (`site_prior`) the furniture-level split's weight
in sightings per site (γ = β = 1: Laplace's rule at both levels). With no sightings the belief is exactly the two levels' (each
room's probability split over its sites by their furniture-level shares). The type level is what makes one
sighting weigh as it should: a sandwich seen in one of 32 rooms of a type raises that type by one draw in N,
shared by its 32 rooms (the room seen most), and every sighting elsewhere lowers it; without it (each room a type
of its own: the flat Dirichlet(κ·m) over rooms, the same arithmetic) a type could be learned only through its
prior m, as the room-type model learns Pexp tuples, which count neither its rooms nor the sightings elsewhere. So
the room-type model this model starts from must not hold this building's own tuples
(knowledge.experience.ExperienceStore.without_map): they are counted here.

A search that looked and missed: if the mission saw an object of the class somewhere, its location is
known and the misses say nothing more about the building's distribution (each mission's object is a
fresh draw); a mission that never saw one still had it somewhere, so it counts as one sighting of
uncertain site, shared over the sites in proportion to P(s)·Π(1 − reliability) of the views that
missed there (EM: its share and the posterior mean are iterated to their fixed point). A view's
reliability is the detector's measured rate by distance (PR2.detection) averaged over the surface the
robot searched from there (the top of the furniture a place faces, else the room's floor).

A room of no type the room-type model knows has prior 0 there (it never outranks a known room). Once
there is evidence on the class, such a room takes instead what Lidstone's law gives a type without
tuples (LocationModel.unknown_type_probability): otherwise it could never be learned, and the planners,
to whom a room of belief 0 is worth nothing, would leave it for last in any order.

The ranking's per-room probability is the type probability re-weighted by the learned room share
(θ_r / m_r), which is θ_r times the type probabilities' total; a site's, its room's re-weighted by its
learned share of the room against its prior share (φ_rs / f_rs). Both equal P(ρ|x) without experience (the
paper's Table I, and the EU ranking of places the paper's strategies use): the furniture level enters the
belief, which the `optimal` planner plans with.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from knowledge.model import Furniture, Inside, Room
from knowledge.ontology import CLOSED_CONTAINERS
from knowledge.robot_profile import PR2, RobotProfile
from knowledge.semantic_map import SemanticMap

EM_ROUNDS = 50  # at most this many rounds for missions that never saw the object (it converges in a few)
EM_TOLERANCE = 1e-12
KAPPA_GRID_POINTS = 49  # κ's posterior is taken on this many points, evenly spaced in log κ over six decades
SURFACE_SAMPLES = 9  # points per side of the grid a searched surface is averaged over


@dataclass(frozen=True)
class LearningParameters:
    """The model's two prior weights (docs/evaluation.md says how they were chosen)."""

    room_prior: float = 20.0  # κ₀: the median of κ's prior, missions' worth of evidence the type shares are
    site_prior: float = 1.0  # β: sightings per site the even split of a room over its sites is worth
    room_split_prior: float = 1.0  # γ: sightings per room the even split of a type over its rooms is worth
    learn_room_prior: bool = False  # True: κ from its posterior given the sightings (docs/evaluation.md: mixed)

    def __post_init__(self) -> None:
        for name in ("room_prior", "site_prior", "room_split_prior"):
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise ValueError(f"{name} must be positive and finite, got {value}")


@dataclass(frozen=True)
class Sighting:
    """An object of the class was seen from `site` (a place, or a place-less room's centre); `instance` names it
    when the robot knows which object it was (then `site` is the one it stands at: knowledge/instance_belief.py),
    `logo` the logo read on it."""

    site: str
    room: str | None
    instance: str | None = None
    logo: str | None = None


@dataclass(frozen=True)
class Miss:
    """The robot searched from `site` and saw no object of the class; an object there would have been seen
    with probability `reliability` (from the detector's rate at `distance`, m, the mean from the base to the
    searched surface)."""

    site: str
    room: str | None
    distance: float
    reliability: float

    def __post_init__(self) -> None:
        if not 0.0 <= self.reliability <= 1.0:
            raise ValueError(f"a miss's reliability must be in [0, 1], got {self.reliability}")


@dataclass(frozen=True)
class SearchOutcome:
    """What one search (a mission, or a part of one) learned about where objects of a class are, at `time` (s, the
    mission's clock: the persistence model needs it; None where it is not known)."""

    object_class: str
    sightings: tuple[Sighting, ...] = ()
    misses: tuple[Miss, ...] = ()
    time: float | None = None


@dataclass(frozen=True)
class RoomEvidence:
    """The experience store's evidence on one class in one map.

    `sightings`: (room, site) -> number of sightings there; `unexplained`: per mission that never saw an
    object of the class, its misses as (room, site, reliability)."""

    sightings: Mapping[tuple[str | None, str], int] = field(default_factory=dict)
    unexplained: Sequence[Sequence[tuple[str | None, str, float]]] = ()

    @property
    def empty(self) -> bool:
        return not self.sightings and not self.unexplained


@dataclass(frozen=True)
class SearchSites:
    """The sites a map is searched from: its places, the insides of its containers that have a place to open them
    from (named after the inside, at that place), and the centre of every room without a place (named after the
    room: the paper ranks rooms, and eng2 has places in 2 of its 77 rooms). `kinds`: the types the furniture level
    knows a site by (`site_kinds`)."""

    names: tuple[str, ...]
    rooms: tuple[str | None, ...]
    room_index: np.ndarray  # (n,) index into semantic_map.rooms, -1 for a place in no room
    levels: tuple[str, ...]
    xy: np.ndarray  # (n, 2)
    group: np.ndarray  # (n,) the site's room index; a site in no room is a group of its own (index >= rooms)
    group_size: np.ndarray  # (groups,) sites per group
    room_count: int
    kinds: tuple[tuple[str, ...], ...]  # (n,) per site; () where it has no kind
    index: Mapping[str, int] = field(repr=False)

    @property
    def size(self) -> int:
        return len(self.names)


def site_kinds(semantic_map: SemanticMap, site: str) -> tuple[str, ...]:
    """The types of what a search from `site` looks in or on, as the furniture level knows it: for an inside, its
    drawer's (a drawer of a cupboard is a Drawer) or its container's; for a place, the piece it faces, unless that
    is a closed container (knowledge.ontology.CLOSED_CONTAINERS: its tuples are about its inside, and the place
    looks at its top); nothing for a place facing nothing or a room's centre."""
    entity = semantic_map.entity(site)
    hierarchy = semantic_map.hierarchy
    if isinstance(entity, Inside):
        container = semantic_map.entity(entity.container)
        part = next((p for p in getattr(container, "parts", ()) if p.name == entity.part), None)
        return part.types if part is not None and entity.kind == "drawer" else container.types
    holder = getattr(entity, "in_front_of", None)
    if holder is None or not isinstance(piece := semantic_map.entity(holder), Furniture):
        return ()
    return () if any(hierarchy.any_is_a(piece.types, root) for root in CLOSED_CONTAINERS) else piece.types


def search_sites(semantic_map: SemanticMap) -> SearchSites:
    rooms = semantic_map.rooms
    room_position = {room.name: i for i, room in enumerate(rooms)}
    with_places = {place.room for place in semantic_map.places}
    stands = [(p.name, p.room, p.level, p.pose.xy()) for p in semantic_map.places]
    stands += [(i.name, i.room, i.level, i.places[0].pose.xy()) for i in semantic_map.insides if i.places]
    stands += [(r.name, r.name, r.level, r.pose.xy()) for r in rooms if r.name not in with_places]
    room_index = np.array([room_position.get(room, -1) if room else -1 for _, room, _, _ in stands], dtype=int)
    group = room_index.copy()
    outside = np.flatnonzero(room_index < 0)
    group[outside] = len(rooms) + np.arange(len(outside))
    return SearchSites(tuple(name for name, _, _, _ in stands), tuple(room for _, room, _, _ in stands), room_index,
                       tuple(level for _, _, level, _ in stands),
                       np.array([xy for _, _, _, xy in stands], dtype=float).reshape(-1, 2), group,
                       np.bincount(group, minlength=len(rooms) + len(outside)), len(rooms),
                       tuple(site_kinds(semantic_map, name) for name, _, _, _ in stands),
                       {name: i for i, (name, _, _, _) in enumerate(stands)})


@dataclass(frozen=True)
class SiteBeliefs:
    """One class's beliefs over a map's search sites (read-only arrays)."""

    belief: np.ndarray  # (sites,) P(the object is at the site), sums to 1
    site_probability: np.ndarray  # (sites,) the ranking's P: its room's, re-weighted by the site's learned share
    room_probability: np.ndarray  # (rooms,) the ranking's P: the type probability re-weighted by the room's share
    evidence: float  # missions' worth of evidence behind it (sightings plus missions that saw nothing)


@dataclass(frozen=True)
class SiteSplit:
    """How a room's share is split over its sites: site s gets 1/divisor_s of it a priori (|r| for an even split,
    1/f_s for a furniture-level share f_s), and β·fraction_s of the β·|r| pseudo-sightings (1, or |r|·f_s). A group
    whose sites the furniture level weighs alike keeps the even split's own arithmetic, so that beliefs without
    furniture knowledge are the very numbers they were before it."""

    divisor: np.ndarray  # (sites,)
    fraction: np.ndarray  # (sites,)


def site_split(sites: SearchSites, site_weight: np.ndarray | None) -> SiteSplit:
    """The split by each site's furniture-level weight (None: every room evenly)."""
    size = sites.group_size[sites.group].astype(float)
    if site_weight is None:
        return SiteSplit(size, np.ones(sites.size))
    weight = np.asarray(site_weight, dtype=float)
    groups = len(sites.group_size)
    high, low = np.full(groups, -np.inf), np.full(groups, np.inf)
    np.maximum.at(high, sites.group, weight)
    np.minimum.at(low, sites.group, weight)
    even = (high == low)[sites.group]
    totals = np.bincount(sites.group, weight, minlength=groups)[sites.group]
    share = np.divide(weight, totals, out=np.zeros(sites.size), where=totals > 0)
    even |= totals <= 0
    return SiteSplit(np.where(even, size, 1.0 / np.where(even, 1.0, share)), np.where(even, 1.0, size * share))


def _split(sites: SearchSites, room_weight: np.ndarray, split: SiteSplit) -> np.ndarray:
    """Each room's weight split over its sites (`split`), normalised; uniform if no room has any."""
    per_site = np.where(sites.room_index >= 0, room_weight[np.maximum(sites.room_index, 0)], 0.0)
    share = per_site / split.divisor
    total = share.sum()
    return share / total if total > 0 else np.full(sites.size, 1.0 / sites.size)


def _counts(sites: SearchSites, evidence: RoomEvidence) -> tuple[np.ndarray, np.ndarray]:
    """(sightings per site, sightings per group at sites this map does not have: they tell the room only)."""
    at_site = np.zeros(sites.size)
    room_only = np.zeros(len(sites.group_size))
    room_position = {sites.rooms[i]: int(sites.room_index[i]) for i in range(sites.size) if sites.room_index[i] >= 0}
    for (room, site), count in evidence.sightings.items():
        i = sites.index.get(site)
        if i is not None and sites.rooms[i] == room:
            at_site[i] += count
        elif room in room_position:
            room_only[room_position[room]] += count
    return at_site, room_only


def _miss_factors(sites: SearchSites, evidence: RoomEvidence) -> np.ndarray:
    """(missions, sites): per mission that saw nothing, Π(1 − reliability) of its misses at each site."""
    factors = np.ones((len(evidence.unexplained), sites.size))
    for k, misses in enumerate(evidence.unexplained):
        for _, site, reliability in misses:
            i = sites.index.get(site)
            if i is not None:
                factors[k, i] *= 1.0 - reliability
    return factors


def kappa_posterior(prior_share: np.ndarray, types: np.ndarray, group_counts: np.ndarray,
                    median: float) -> tuple[np.ndarray, np.ndarray]:
    """(grid of κ, posterior weights) given the sightings per group (`group_counts`, those of missions that saw the
    object: the misses' imputed sightings would make κ follow its own estimate) under the prior of median `median`
    (the module docstring). Types of prior share 0 say nothing about κ (every κ gives their sightings the same
    share) and are left out of the likelihood."""
    kappas = median * np.logspace(-3.0, 3.0, KAPPA_GRID_POINTS)
    shares = np.bincount(types, prior_share)
    counts = np.bincount(types, group_counts, minlength=len(shares))
    seen = (counts > 0) & (shares > 0)
    total = counts[seen].sum()
    lgamma = np.vectorize(math.lgamma, otypes=[float])
    log_weight = np.log(kappas * median / (median + kappas) ** 2)  # the prior, on the log grid (its Jacobian κ)
    if total > 0:
        alpha = kappas[:, np.newaxis] * shares[seen]
        log_weight += lgamma(kappas) - lgamma(kappas + total) + (lgamma(alpha + counts[seen]) - lgamma(alpha)).sum(1)
    weights = np.exp(log_weight - log_weight.max())
    return kappas, weights / weights.sum()


def type_groups(sites: SearchSites, room_types: np.ndarray | None) -> np.ndarray:
    """(groups,) the type level's node of each site group: `room_types` (rooms,) for the rooms (None: each room a
    type of its own), a node of its own for each site in no room."""
    groups = len(sites.group_size)
    if room_types is None:
        return np.arange(groups)
    _, rooms = np.unique(np.asarray(room_types), return_inverse=True)
    return np.concatenate([rooms, rooms.max(initial=-1) + 1 + np.arange(groups - sites.room_count)])


def _posterior(sites: SearchSites, prior_share: np.ndarray, types: np.ndarray, split: SiteSplit, at_site: np.ndarray,
               room_only: np.ndarray, parameters: LearningParameters,
               kappa: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(belief per site, room share per group, site share within its group) of the Dirichlet tree's mean, averaged
    over κ's posterior `kappa` (grid, weights: `kappa_posterior`); `types`: each group's type node (`type_groups`)."""
    kappas, kappa_weights = kappa
    beta, gamma = parameters.site_prior, parameters.room_split_prior
    group_counts = np.bincount(sites.group, at_site, minlength=len(prior_share)) + room_only
    placed = np.bincount(sites.group, at_site, minlength=len(prior_share))
    type_prior = np.bincount(types, prior_share)[types]
    type_counts = np.bincount(types, group_counts)[types]
    rooms_of_type = np.bincount(types)[types].astype(float)
    within = np.divide(prior_share, type_prior, out=1.0 / rooms_of_type, where=type_prior > 0)
    type_share = kappa_weights @ ((kappas[:, np.newaxis] * type_prior + type_counts)
                                  / (kappas[:, np.newaxis] + group_counts.sum()))
    room_share = type_share * (gamma * rooms_of_type * within + group_counts) / (gamma * rooms_of_type + type_counts)
    site_share = (beta * split.fraction + at_site) / (beta * sites.group_size[sites.group] + placed[sites.group])
    return room_share[sites.group] * site_share, room_share, site_share


def learned_beliefs(sites: SearchSites, room_prior: np.ndarray, evidence: RoomEvidence,
                    parameters: LearningParameters, learning_prior: np.ndarray | None = None,
                    site_weight: np.ndarray | None = None, room_types: np.ndarray | None = None) -> SiteBeliefs:
    """The posterior beliefs over `sites` given each room's type probability `room_prior` and the evidence.

    `learning_prior` (default `room_prior`) is the room prior once there is evidence: the room-type model's
    probabilities with rooms of no type it knows given the Lidstone probability of a type without tuples
    (LocationModel.unknown_type_probability) instead of 0, so that such rooms can be learned. `site_weight`:
    each site's furniture-level weight, P(κ|x) of its kind (None: the furniture level says nothing, even split).
    `room_types`: (rooms,) each room's node of the type level, rooms of one type sharing a type share (any labels;
    None: each room a type of its own, the flat Dirichlet over rooms)."""
    room_prior = np.asarray(room_prior, dtype=float)
    groups = len(sites.group_size)
    site_prior = np.where(sites.room_index >= 0, room_prior[np.maximum(sites.room_index, 0)], 0.0)
    split = site_split(sites, site_weight)
    if evidence.empty:
        return _frozen(SiteBeliefs(_split(sites, room_prior, split), site_prior, room_prior.copy(), 0.0))
    group_prior = np.zeros(groups)
    group_prior[:sites.room_count] = room_prior if learning_prior is None else learning_prior
    total = group_prior.sum()
    prior_share = group_prior / total if total > 0 else sites.group_size / sites.size
    scale = total if total > 0 else 1.0
    types = type_groups(sites, room_types)
    at_site, room_only = _counts(sites, evidence)
    kappa = kappa_posterior(prior_share, types, np.bincount(sites.group, at_site, minlength=groups) + room_only,
                            parameters.room_prior) if parameters.learn_room_prior \
        else (np.array([parameters.room_prior]), np.ones(1))
    factors = _miss_factors(sites, evidence)
    imputed = np.zeros(sites.size)  # the sightings the missions that saw nothing stand for, shared by EM
    for _ in range(EM_ROUNDS if len(factors) else 0):
        belief, _, _ = _posterior(sites, prior_share, types, split, at_site + imputed, room_only, parameters, kappa)
        weights = factors * belief[np.newaxis, :]
        totals = weights.sum(axis=1, keepdims=True)
        updated = (weights / np.where(totals > 0, totals, 1.0)).sum(axis=0)
        converged = np.abs(updated - imputed).max() <= EM_TOLERANCE
        imputed = updated
        if converged:
            break
    belief, room_share, site_share = _posterior(sites, prior_share, types, split, at_site + imputed, room_only,
                                                parameters, kappa)
    room_probability = room_share[:sites.room_count] * scale
    site_probability = room_share[sites.group] * scale * split.divisor * site_share
    evidence_total = float(at_site.sum() + room_only.sum() + len(factors))
    return _frozen(SiteBeliefs(belief, site_probability, room_probability, evidence_total))


def _frozen(beliefs: SiteBeliefs) -> SiteBeliefs:
    for array in (beliefs.belief, beliefs.site_probability, beliefs.room_probability):
        array.setflags(write=False)
    return beliefs


# --- how reliable a view was ------------------------------------------------------------------------------
def searched_surface(semantic_map: SemanticMap, site: str) -> tuple[float, float, float, float, float]:
    """(x, y, depth, width, yaw) of what a search from `site` covers: the top of the furniture the place
    faces; for an inside, its box; for a place facing nothing, or a room's centre, the room's floor (a point if in
    no room)."""
    entity = semantic_map.entity(site)
    holder = getattr(entity, "in_front_of", None)
    if isinstance(entity, Inside):
        box: Furniture | Room | Inside = entity
    elif holder is not None and isinstance(furniture := semantic_map.entity(holder), Furniture):
        box = furniture
    elif isinstance(entity, Room):
        box = entity
    elif getattr(entity, "room", None) is not None:
        box = semantic_map.entity(entity.room)
    else:
        return entity.pose.x, entity.pose.y, 0.0, 0.0, 0.0
    return box.pose.x, box.pose.y, box.size.depth, box.size.width, box.pose.yaw


def miss_at(semantic_map: SemanticMap, site: str, room: str | None, stand_xy: tuple[float, float],
            object_class: str, profile: RobotProfile = PR2) -> Miss:
    """The miss of a search from `site` with the base at `stand_xy`: the detector's measured rate by distance,
    averaged over a grid on the searched surface (an object there is equally likely anywhere on it)."""
    x, y, depth, width, yaw = searched_surface(semantic_map, site)
    steps = (np.arange(SURFACE_SAMPLES) + 0.5) / SURFACE_SAMPLES - 0.5
    u, v = np.meshgrid(steps * depth, steps * width)
    px = x + u * math.cos(yaw) - v * math.sin(yaw)
    py = y + u * math.sin(yaw) + v * math.cos(yaw)
    distances = np.hypot(px - stand_xy[0], py - stand_xy[1]).ravel()
    rates = [profile.detection.rate(object_class, float(d)) for d in distances]
    return Miss(site, room, float(distances.mean()), float(np.mean(rates)))
