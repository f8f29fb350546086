"""Which search strategy finds objects fastest in a building: trials, truth distributions, metrics, learning.

Candidates are the map's places (KnowRob's lookForAt poses); a room without any place is searched
from its centre, one candidate named after the room. A trial draws where the object really is from
a ground-truth distribution over the candidates and
lets every strategy search from the same robot location until it reaches that place; the travel cost
is the project's path-cost model (the one ranking uses). Strategies are compared on the same draws.

The belief a strategy plans with: each map room's probability (its best model room type's P(ρ|x),
as the ranking gives it) is split equally among the room's places, then normalised over all
candidate places, so a room's share does not grow with how many places it has. Places in no room,
or in rooms the model knows nothing about, get zero belief; strategies still visit them, last.

The default truth (`default_truth`) is derived from the map and the object deterministically and
differs from the commonsense belief the way a real building does: each room type is re-weighted by
a log-normal factor (this building's kitchens hold fewer cups, its offices more), each room by an
exponential factor (some particular rooms hold many), and rooms the model cannot type get a floor
of a tenth of the mean room probability (objects do turn up in unmodelled rooms).
"""
from __future__ import annotations

import csv
import dataclasses
import functools
import logging
import math
import zlib
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Collection, Iterable, Iterator, Mapping, Sequence

import numpy as np
import yaml

from knowledge.building_model import SearchOutcome, Sighting, SiteBeliefs
from knowledge.input_text import NotUtf8Error, check_unique_keys_deep, read_utf8
from knowledge.instance_belief import TRY_IN_ORDER, UNIFIED, InstanceBelief
from knowledge.location_model import LocationModel
from knowledge.moving_world import MovingWorld, Observation
from knowledge.path_cost import PathCostModel, RobotLocation
from knowledge.predicates import KnowledgeBase
from knowledge.ranking import Ranker
from knowledge.search_strategies import ORACLE, STRATEGY_NAMES, Route, SearchProblem, plan, route_of
from knowledge.utility import utility

log = logging.getLogger(__name__)

TRUTH_BELIEF = "belief"  # --truth value: the truth is the belief itself (the model is right)
TYPE_SPREAD = 1.0  # σ of the log-normal room-type factor of the default truth
UNTYPED_FLOOR = 0.1  # untyped rooms' truth weight, as a fraction of the mean room probability
DEFAULT_BUDGET_FACTOR = 3.0  # default travel budget: this many times the oracle's mean cost
EXPERIENCE_HALF_WEIGHT = 20  # observations at which the experience model gets weight 1/2
LEARNING_STRATEGIES = ("optimal", "paper-eu", "nearest")  # --learn's default; the first one searches
MOVING_STRATEGIES = (UNIFIED, TRY_IN_ORDER, "optimal", "nearest")  # --learn --moving's default
# What --learn compares: the planners, and the two that also know objects: the unified belief (planned in the optimal
# order) and the paper's try-in-order (the known objects' sites first, nearest first, then the optimal order).
LEARNING_STRATEGY_NAMES: tuple[str, ...] = (UNIFIED, TRY_IN_ORDER, *(n for n in STRATEGY_NAMES if n != ORACLE))
# The evaluation's perception: a visit of the place the object is at sees it (the truth, the bound and every expected
# cost assume it), so a search there that did not see an object is certain that it was not there.
RELIABLE_VIEW = 1.0
REGRET_WINDOW = 10  # missions a moving world's regret is pooled over (`pooled_regret`): each one's truth differs
TRIALS_PER_CHUNK = 2000


class EvaluationError(ValueError):
    """An evaluation that cannot be set up: no reachable candidate place, an empty truth."""


class TruthFormatError(ValueError):
    """A truth file that cannot be read; the message names the file, the line and the term."""

    def __init__(self, path: Path, reason: str, line: int | None = None):
        where = f"{path}:{line}" if line is not None else str(path)
        super().__init__(f"{where}: {reason}")
        self.path, self.line = path, line


# --- the search problem on a map --------------------------------------------------------------------
@dataclass(frozen=True)
class MapCandidates:
    """The candidate places to search, with the travel costs among them (robot-independent).

    The cost matrix is computed on first use (one one-to-many path-cost call per candidate), so a
    subset taken before (`keep`) costs only its own, and a belief needs no costs at all."""

    names: tuple[str, ...]
    rooms: tuple[str | None, ...]
    room_index: np.ndarray  # (n,) index into semantic_map.rooms, -1 for a place in no room
    levels: np.ndarray  # (n,) level indices of the cost model
    xy: np.ndarray  # (n, 2)
    floors: np.ndarray  # (n,) floor numbers
    site_index: np.ndarray  # (n,) index into the map's search sites (knowledge.building_model.search_sites)
    inspection: np.ndarray  # (n,) metres of opening and closing a candidate (an inside's; 0 elsewhere)
    cost_model: PathCostModel = field(repr=False, compare=False)

    @functools.cached_property
    def cost(self) -> np.ndarray:
        """(n, n) place -> place path costs."""
        cost = np.empty((len(self.names), len(self.names)))
        for i in range(len(self.names)):
            cost[i] = self.cost_model.costs(RobotLocation(int(self.floors[i]), float(self.xy[i, 0]),
                                                          float(self.xy[i, 1])), self.levels, self.xy)
        return cost

    def subset(self, keep: np.ndarray) -> "MapCandidates":
        """The candidates where `keep` is true (with their part of the costs, if already computed)."""
        index = np.flatnonzero(keep)
        kept = MapCandidates(tuple(self.names[i] for i in index), tuple(self.rooms[i] for i in index),
                             self.room_index[index], self.levels[index], self.xy[index], self.floors[index],
                             self.site_index[index], self.inspection[index], self.cost_model)
        if "cost" in self.__dict__:
            kept.__dict__["cost"] = self.cost[np.ix_(index, index)]
        return kept


def map_candidates(kb: KnowledgeBase) -> MapCandidates:
    """The map's search sites (its places, plus the centre of every room that has none), with the costs
    among them."""
    sites = kb.ranker.sites
    if not sites.size:
        raise EvaluationError(f"map '{kb.map.name}' has no places or rooms to search")
    model: PathCostModel = kb.cost_model
    levels = model.level_indices(list(sites.levels))
    floors = np.array([model.levels[i].floor_number for i in levels], dtype=int)
    return MapCandidates(sites.names, sites.rooms, sites.room_index, levels, sites.xy, floors,
                         np.arange(sites.size), kb.ranker.inspection.copy(), model)


def split_over_places(candidates: MapCandidates, room_weight: np.ndarray) -> np.ndarray:
    """A distribution over the candidates from weights per map room: each room's split evenly over its
    candidates, normalised (the default truth's and the truth files' rooms)."""
    inside = candidates.room_index >= 0
    per_place = np.where(inside, room_weight[np.maximum(candidates.room_index, 0)], 0.0)
    places_in_room = np.bincount(candidates.room_index[inside], minlength=len(room_weight))
    share = np.where(inside, per_place / np.maximum(places_in_room[np.maximum(candidates.room_index, 0)], 1), 0.0)
    total = share.sum()
    if total <= 0:
        log.warning("no candidate room has any weight: the distribution is uniform")
        return np.full(len(share), 1.0 / len(share))
    return share / total


def place_beliefs(candidates: MapCandidates, beliefs: SiteBeliefs) -> tuple[np.ndarray, np.ndarray]:
    """(belief over the candidates, each candidate's probability for the EU ranking): the map's site beliefs
    on the candidates, renormalised."""
    belief = beliefs.belief[candidates.site_index]
    total = belief.sum()
    if total <= 0:
        log.warning("the model gives no candidate any probability: the belief is uniform")
        belief, total = np.ones(len(belief)), float(len(belief))
    return belief / total, beliefs.site_probability[candidates.site_index]


def _search_problem(candidates: MapCandidates, start: np.ndarray, beliefs: SiteBeliefs,
                    inspection: bool = True) -> SearchProblem:
    """The problem over the candidates; with `inspection`, reaching a candidate costs its opening and closing too
    (added to every leg that ends there, so each strategy and the optimal planner count it, and the paper's
    utility U(path cost + inspection cost)); without, travel alone (what a planner ignoring it sees)."""
    belief, per_place = place_beliefs(candidates, beliefs)
    start_cost, cost = start, candidates.cost
    if inspection and candidates.inspection.any():
        start_cost, cost = start + candidates.inspection, cost + candidates.inspection[np.newaxis, :]
    return SearchProblem(candidates.names, start_cost, cost, belief, per_place, candidates.rooms, candidates.floors)


def _kept(kb: KnowledgeBase, candidates: MapCandidates | None, keep: Collection[str] | None) -> MapCandidates:
    candidates = candidates if candidates is not None else map_candidates(kb)
    if keep is None:
        return candidates
    wanted = set(keep)
    candidates = candidates.subset(np.array([name in wanted for name in candidates.names], dtype=bool))
    if not candidates.names:
        raise EvaluationError("none of the places to search is a candidate of the map")
    return candidates


def _reachable(candidates: MapCandidates, robot: RobotLocation, beliefs: SiteBeliefs,
               map_name: str) -> tuple[MapCandidates, SearchProblem]:
    start = candidates.cost_model.costs(robot, candidates.levels, candidates.xy)
    reachable = np.isfinite(start)
    if not reachable.any():
        raise EvaluationError(f"no place of map '{map_name}' is reachable from floor {robot.floor}")
    if not reachable.all():
        log.warning("%d places are unreachable from floor %d and left out", (~reachable).sum(), robot.floor)
        candidates = candidates.subset(reachable)
        start = start[reachable]
    return candidates, _search_problem(candidates, start, beliefs)


def reachable_problem(kb: KnowledgeBase, concept: str, robot: RobotLocation,
                      candidates: MapCandidates | None = None,
                      keep: Collection[str] | None = None) -> tuple[MapCandidates, SearchProblem]:
    """The search problem from `robot`: the map's candidates (or `candidates`) reachable from there,
    only those named in `keep` if given, with the ranking's belief and the path-cost model's costs.

    The evaluation plans with it, and so does the mission tree's commonsense strategy (from the
    robot's current pose, over the places it still has to search)."""
    return _reachable(_kept(kb, candidates, keep), robot, kb.ranker.beliefs(concept), kb.map.name)


def visit_beliefs(kb: KnowledgeBase, concept: str, places: Collection[str],
                  beliefs: SiteBeliefs | None = None) -> dict[str, float]:
    """The evaluation's belief over `places` (map candidate names; others are left out), without any
    travel cost: what a log of an EU-ordered search shows. Over places the robot can reach it is the
    belief `plan_visits` plans with (`beliefs`, default the class's)."""
    candidates = _kept(kb, None, places)
    belief, _ = place_beliefs(candidates, beliefs or kb.ranker.beliefs(concept))
    return dict(zip(candidates.names, belief.tolist()))


@dataclass(frozen=True)
class PlannedVisit:
    """One place of a planned search order: its belief, its P for the EU ranking (its room's P(ρ|x),
    re-weighted by what was learned), its cost from the start along the order and the paper's EU from the start."""

    place: str
    belief: float
    probability: float
    cumulative_cost: float
    expected_utility: float


@dataclass(frozen=True)
class VisitRequest:
    """What planning visits over some of the map's candidates takes from the knowledge base: the
    candidates and the map's site beliefs. Made where the knowledge base lives (its experience store is
    bound to that thread); `plan_request` then needs only the path-cost model, which is read-only
    (its grids and A* results are idempotent caches), so it can run in a worker thread."""

    candidates: MapCandidates
    beliefs: SiteBeliefs
    map_name: str
    epsilon: float


def visit_request(kb: KnowledgeBase, concept: str, places: Collection[str],
                  candidates: MapCandidates | None = None, beliefs: SiteBeliefs | None = None) -> VisitRequest:
    """The request to plan visits over `places` (map candidate names; others are left out) with `beliefs`
    (default the class's)."""
    return VisitRequest(_kept(kb, candidates, places), beliefs or kb.ranker.beliefs(concept), kb.map.name,
                        kb.epsilon)


def plan_request(request: VisitRequest, robot: RobotLocation, strategy: str,
                 cancelled: Callable[[], bool] | None = None) -> tuple[list[PlannedVisit], float]:
    """`strategy`'s visiting order over the request's places from `robot`, and its expected cost.

    Places the robot cannot reach are left out (the caller visits them after the planned ones, if at
    all). `cancelled` withdraws the plan (knowledge.search_strategies.plan)."""
    _, problem = _reachable(request.candidates, robot, request.beliefs, request.map_name)
    route = plan(strategy, problem, cancelled)
    order = route.order if route.order is not None else np.argsort(problem.start_cost, kind="stable")
    eu = problem.room_probability * np.asarray(utility(problem.start_cost, request.epsilon), dtype=float)
    visits = [PlannedVisit(problem.places[i], float(problem.belief[i]), float(problem.room_probability[i]),
                           float(route.cumulative[i]), float(eu[i])) for i in order.tolist()]
    return visits, route.expected_cost


def plan_visits(kb: KnowledgeBase, concept: str, robot: RobotLocation, strategy: str,
                places: Collection[str], candidates: MapCandidates | None = None) -> tuple[list[PlannedVisit], float]:
    """`strategy`'s visiting order over `places` (map candidate names) from `robot`, and its expected cost:
    `plan_request` of `visit_request`, in the caller's thread."""
    return plan_request(visit_request(kb, concept, places, candidates), robot, strategy)


@dataclass
class Evaluator:
    """One map, object and start: the knowledge base, the reachable candidates and the search problem."""

    kb: KnowledgeBase
    concept: str
    robot: RobotLocation
    candidates: MapCandidates
    problem: SearchProblem

    @classmethod
    def build(cls, kb: KnowledgeBase, object_term: str, robot: RobotLocation,
              candidates: MapCandidates | None = None) -> "Evaluator":
        concept = kb.concept(object_term)
        candidates, problem = reachable_problem(kb, concept, robot, candidates)
        return cls(kb, concept, robot, candidates, problem)

    def ranker_with(self, location_model: LocationModel) -> Ranker:
        """The knowledge base's ranking under another room-type model (the learning loop's), with the knowledge
        base's evidence on this building's rooms and places."""
        return Ranker(self.kb.map, location_model, self.kb.cost_model, self.kb.epsilon, self.kb.experience,
                      self.kb.learning, inspection_times=self.kb.ranker.inspection_times)

    def problem_with(self, beliefs: SiteBeliefs) -> SearchProblem:
        """The same candidates and start under other beliefs over the map's sites."""
        return _search_problem(self.candidates, self.travel_from_start(), beliefs)

    def with_model(self, location_model: LocationModel) -> SearchProblem:
        """The same candidates and start under another room-type model (`ranker_with`)."""
        return self.problem_with(self.ranker_with(location_model).beliefs(self.concept))

    def travel_from_start(self) -> np.ndarray:
        """The path cost from the start to each candidate (no inspection)."""
        return self.candidates.cost_model.costs(self.robot, self.candidates.levels, self.candidates.xy)

    def ignoring_inspection(self) -> SearchProblem:
        """The same problem with travel alone: what a planner that does not count opening and closing sees."""
        return _search_problem(self.candidates, self.travel_from_start(), self.kb.ranker.beliefs(self.concept),
                               inspection=False)

    def truth_optimal_cost(self, truth: np.ndarray) -> float:
        """The expected cost of the optimal order planned on the truth itself: the bound a fixed order is
        measured against (for the evaluation only). The planner is seeded by the other strategies' orders,
        which rank by each place's probability; it is planned with the truth and with the room-type model's
        probabilities (nothing learned enters either), and the better plan is the bound."""
        truth = np.asarray(truth, dtype=float)
        place_probability = self.commonsense_rooms()[0][np.maximum(self.candidates.room_index, 0)]
        place_probability = np.where(self.candidates.room_index >= 0, place_probability, 0.0)
        return min(plan("optimal", dataclasses.replace(self.problem, belief=truth, room_probability=seeding))
                   .expected_cost for seeding in (truth, place_probability))

    def commonsense_rooms(self) -> tuple[np.ndarray, list[str | None]]:
        """Each map room's probability and best room type under the commonsense source alone
        (None where it knows none of the room's types): what the building is 'supposed' to be."""
        sources = self.kb.location_model.sources
        model = LocationModel({"commonsense": sources["commonsense"]}, None, self.kb.location_model.prior,
                              self.kb.map.hierarchy) if "commonsense" in sources else self.kb.location_model
        ranker = Ranker(self.kb.map, model, self.kb.cost_model, inspection_times=self.kb.ranker.inspection_times)
        probability, type_index = ranker.type_probabilities(self.concept)
        return probability, [model.room_types[i] if i >= 0 else None for i in type_index.tolist()]


# --- ground truth -----------------------------------------------------------------------------------
def _stable_seed(*parts: str) -> int:
    return zlib.crc32("/".join(parts).encode("utf-8"))


def default_truth(evaluator: Evaluator) -> np.ndarray:
    """The building's 'real' distribution, derived from the map and object (see the module docstring)."""
    rooms = evaluator.kb.map.rooms
    rng = np.random.default_rng(_stable_seed(evaluator.kb.map.name, evaluator.concept))
    room_probability, types = evaluator.commonsense_rooms()
    kinds = [t if t is not None else (room.types[0] if room.types else "") for t, room in zip(types, rooms)]
    names = sorted(set(kinds))
    type_factor = dict(zip(names, np.exp(TYPE_SPREAD * rng.standard_normal(len(names)))))
    room_factor = rng.exponential(1.0, len(rooms))
    floor = UNTYPED_FLOOR * float(room_probability.mean()) if len(rooms) else 0.0
    base = np.where([t is not None for t in types], room_probability, floor)
    weights = base * np.array([type_factor[kind] for kind in kinds]) * room_factor
    return split_over_places(evaluator.candidates, weights)


def _read_weights(path: Path) -> list[tuple[str, object, int | None]]:
    """(name, weight, line) rows from a YAML mapping or a CSV `name,weight`; a name given twice is refused."""
    try:
        text = read_utf8(path)
    except NotUtf8Error as error:
        raise TruthFormatError(path, str(error), error.line) from None
    except OSError as error:
        raise TruthFormatError(path, f"cannot read the truth file ({error.strerror})") from None
    if path.suffix.lower() == ".csv":
        rows = []
        for line, fields in enumerate(csv.reader(text.splitlines()), start=1):
            if not fields or fields[0].strip().startswith("#"):
                continue
            if line == 1 and fields[0].strip().lower() == "name":
                continue
            if len(fields) != 2:
                raise TruthFormatError(path, f"expected 'name,weight', got {len(fields)} fields", line)
            rows.append((fields[0].strip(), fields[1].strip(), line))
    else:
        try:
            data = yaml.compose(text)
            if data is not None:
                check_unique_keys_deep(data)
        except yaml.YAMLError as error:
            mark = getattr(error, "problem_mark", None)
            raise TruthFormatError(path, f"not valid YAML ({getattr(error, 'problem', None) or error})",
                                   mark.line + 1 if mark else None) from None
        if data is None or not isinstance(data, yaml.MappingNode):
            raise TruthFormatError(path, "expected a mapping of place or room names to weights")
        rows = [(key.value, value.value, key.start_mark.line + 1) for key, value in data.value]
    first_line: dict[str, int] = {}
    for name, _, line in rows:
        if name in first_line:
            raise TruthFormatError(path, f"'{name}' is given twice (first on line {first_line[name]})", line)
        first_line[name] = line
    return rows


def load_truth(path: Path | str, evaluator: Evaluator) -> np.ndarray:
    """A truth distribution from a file of place or room weights; a room's weight is split over its places."""
    path = Path(path)
    if not path.is_file():
        raise TruthFormatError(path, "no such truth file")
    names = {name: i for i, name in enumerate(evaluator.candidates.names)}
    rooms = {room.name: i for i, room in enumerate(evaluator.kb.map.rooms)}
    place_weight = np.zeros(len(names))
    room_weight = np.zeros(len(rooms))
    for name, raw, line in _read_weights(path):
        try:
            weight = float(raw)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise TruthFormatError(path, f"weight of '{name}' is not a number: {raw!r}", line) from None
        if weight < 0 or not math.isfinite(weight):
            raise TruthFormatError(path, f"weight of '{name}' must be finite and non-negative", line)
        if name in names:
            place_weight[names[name]] += weight
        elif name in rooms:
            room_weight[rooms[name]] += weight
        else:
            raise TruthFormatError(path, f"'{name}' is no reachable place or room of map '{evaluator.kb.map.name}'",
                                   line)
    has_places = np.bincount(evaluator.candidates.room_index[evaluator.candidates.room_index >= 0],
                             minlength=len(rooms)) > 0
    for name, i in rooms.items():
        if room_weight[i] > 0 and not has_places[i]:
            raise TruthFormatError(path, f"room '{name}' has weight but no reachable place to search")
    weights = place_weight
    if room_weight.any():
        weights = weights + room_weight.sum() * split_over_places(evaluator.candidates, room_weight)
    if weights.sum() <= 0:
        raise TruthFormatError(path, "the weights of the candidate places sum to zero")
    return weights / weights.sum()


def resolve_truth(spec: str | Path | None, evaluator: Evaluator) -> np.ndarray:
    """The truth for a --truth value: None for the default, 'belief' for the belief, else a file."""
    if spec is None:
        return default_truth(evaluator)
    if str(spec) == TRUTH_BELIEF:
        return evaluator.problem.belief.copy()
    return load_truth(spec, evaluator)


# --- trials -----------------------------------------------------------------------------------------
def _uniforms(seed: int, trials: np.ndarray) -> np.ndarray:
    """A uniform in [0, 1) per trial from SplitMix64 of (seed, trial): counter-based, so vectorised
    and the same whichever chunk or worker computes it."""
    with np.errstate(over="ignore"):
        z = np.uint64(seed & 0xFFFFFFFFFFFFFFFF) * np.uint64(0x9E3779B97F4A7C15) + trials.astype(np.uint64) + np.uint64(1)
        z = z * np.uint64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        z = z ^ (z >> np.uint64(31))
    return (z >> np.uint64(11)).astype(np.float64) / float(1 << 53)


def draw_places(truth: np.ndarray, first: int, count: int, seed: int) -> np.ndarray:
    """Where the object is in trials first..first+count-1: each trial's draw depends only on (seed, trial)."""
    cdf = np.cumsum(truth)
    cdf /= cdf[-1]
    draws = _uniforms(seed, np.arange(first, first + count))
    return np.minimum(np.searchsorted(cdf, draws, side="right"), len(truth) - 1)


@dataclass(frozen=True)
class _Chunk:
    first: int
    count: int


_WORKER_STATE: dict[str, object] = {}


def _init_worker(routes: dict[str, Route], truth: np.ndarray, seed: int) -> None:
    _WORKER_STATE.update(routes=routes, truth=truth, seed=seed)


def _run_chunk(chunk: _Chunk) -> tuple[int, np.ndarray, dict[str, tuple[np.ndarray, np.ndarray]]]:
    routes: dict[str, Route] = _WORKER_STATE["routes"]  # type: ignore[assignment]
    truth_places = draw_places(_WORKER_STATE["truth"], chunk.first, chunk.count, _WORKER_STATE["seed"])  # type: ignore[arg-type]
    return chunk.first, truth_places, {name: route.search(truth_places) for name, route in routes.items()}


@dataclass
class TrialOutcomes:
    """Per trial: where the object was, and each strategy's travel cost and places visited."""

    truth_places: np.ndarray
    costs: dict[str, np.ndarray]
    visits: dict[str, np.ndarray]


def run_trials(routes: Mapping[str, Route], truth: np.ndarray, trials: int, seed: int, workers: int = 1,
               progress: Callable[[Iterable], Iterable] | None = None) -> TrialOutcomes:
    """Every strategy on the same `trials` draws; chunks run in worker processes when workers > 1.

    The figures do not depend on `workers`: each trial's draw is seeded by (seed, trial index).
    """
    if trials <= 0:
        raise EvaluationError(f"the number of trials must be positive, got {trials}")
    chunks = [_Chunk(first, min(TRIALS_PER_CHUNK, trials - first)) for first in range(0, trials, TRIALS_PER_CHUNK)]
    routes = dict(routes)
    if workers > 1 and len(chunks) > 1:
        pool = ProcessPoolExecutor(min(workers, len(chunks)), initializer=_init_worker,
                                   initargs=(routes, truth, seed))
        with pool:
            results: Iterable = pool.map(_run_chunk, chunks)
            results = list(progress(results) if progress else results)
    else:
        _init_worker(routes, truth, seed)
        results = [_run_chunk(chunk) for chunk in (progress(chunks) if progress else chunks)]
    results.sort(key=lambda result: result[0])
    truth_places = np.concatenate([r[1] for r in results])
    costs = {name: np.concatenate([r[2][name][0] for r in results]) for name in routes}
    visits = {name: np.concatenate([r[2][name][1] for r in results]) for name in routes}
    return TrialOutcomes(truth_places, costs, visits)


@dataclass(frozen=True)
class StrategyResult:
    """The figures of one strategy over a set of trials (the JSON keys of `eval --format json`)."""

    strategy: str
    success_rate: float  # share of trials found within the travel budget
    mean_cost: float
    median_cost: float
    mean_visits: float
    ratio_to_oracle: float  # mean cost / the oracle's mean cost
    expected_cost: float  # exact, under the belief (not sampled)

    def as_dict(self) -> dict[str, float | str]:
        return asdict(self)


def summarise(routes: Mapping[str, Route], outcomes: TrialOutcomes, budget: float | None = None
              ) -> tuple[list[StrategyResult], float]:
    """The figures per strategy and the budget used (default: DEFAULT_BUDGET_FACTOR × the oracle's mean)."""
    oracle_mean = float(np.mean(outcomes.costs[ORACLE])) if ORACLE in outcomes.costs else math.nan
    if budget is None:
        if not math.isfinite(oracle_mean):
            raise EvaluationError("without the oracle a travel budget must be given")
        budget = DEFAULT_BUDGET_FACTOR * oracle_mean
    results = []
    for name, route in routes.items():
        costs = outcomes.costs[name]
        mean = float(np.mean(costs))
        results.append(StrategyResult(name, float(np.mean(costs <= budget)), mean, float(np.median(costs)),
                                      float(np.mean(outcomes.visits[name])),
                                      mean / oracle_mean if oracle_mean > 0 else math.nan, route.expected_cost))
    return results, budget


@dataclass
class Evaluation:
    results: list[StrategyResult]
    outcomes: TrialOutcomes
    budget: float
    routes: dict[str, Route]
    inspection: str = "counted"  # whether the strategies planned with the inspection costs ("counted", "ignored")


def _plan_in_worker(strategy: str) -> Route:
    return plan(strategy, _WORKER_STATE["problem"])  # type: ignore[arg-type]


def plan_routes(problem: SearchProblem, strategies: Sequence[str], workers: int = 1) -> dict[str, Route]:
    """Each strategy's route; with workers > 1 the strategies are planned in parallel processes (on a
    big building planning, not the trials, is the work: optimal takes tens of seconds there)."""
    if workers > 1 and len(strategies) > 1:
        with ProcessPoolExecutor(min(workers, len(strategies)), initializer=_WORKER_STATE.update,
                                 initargs=({"problem": problem},)) as pool:
            return dict(zip(strategies, pool.map(_plan_in_worker, strategies)))
    return {name: plan(name, problem) for name in strategies}


def evaluate(evaluator: Evaluator, truth: np.ndarray, strategies: Sequence[str], trials: int, seed: int = 0,
             budget: float | None = None, workers: int = 1,
             progress: Callable[[Iterable], Iterable] | None = None, plan_inspection: bool = True) -> Evaluation:
    """Plan every strategy once (a route from a fixed start is a fixed order) and run the trials;
    both in `workers` processes.

    The oracle is always run, as the reference of `ratio_to_oracle`, but reported only if asked for. Trials
    always count the containers' inspection costs; with `plan_inspection` false the strategies plan as if
    opening and closing were free (their orders then cost what they cost, inspection included).
    """
    wanted = list(dict.fromkeys(strategies))
    planned = wanted if ORACLE in wanted else [*wanted, ORACLE]
    if plan_inspection:
        routes = plan_routes(evaluator.problem, planned, workers)
    else:
        routes = {name: route_of(name, route.order, evaluator.problem)
                  for name, route in plan_routes(evaluator.ignoring_inspection(), planned, workers).items()}
    outcomes = run_trials(routes, truth, trials, seed, workers, progress)
    results, budget = summarise(routes, outcomes, budget)
    return Evaluation([r for r in results if r.strategy in wanted], outcomes, budget,
                      {name: routes[name] for name in wanted}, "counted" if plan_inspection else "ignored")


# --- learning from experience ---------------------------------------------------------------------
def experience_weight(observations: int, half_weight: int = EXPERIENCE_HALF_WEIGHT) -> float:
    """The experience model's weight after `observations` tuples: n/(n + n½), growing towards 1."""
    return observations / (observations + half_weight)


@dataclass(frozen=True)
class LearningPoint:
    """The plans after `trial` missions were learned from, and how each does under the truth."""

    trial: int  # missions learned from so far (the store's whole history, so a second run continues), and the
    # index of this point's draw
    experience_weight: float
    truth_place: str
    costs: dict[str, float]  # sampled: the travel cost to this trial's drawn place
    true_expected_costs: dict[str, float]  # exact: the order's expected cost under the truth
    truth_optimal_cost: float  # exact: the optimal order planned on the truth itself (a bound for fixed orders)
    regret: dict[str, float]  # true_expected_costs / truth_optimal_cost
    target: str | None = None  # in a moving world: the object this mission asks for
    time: float | None = None  # in a moving world: the mission's time (s)
    still_there: float | None = None  # in a moving world: the robot's P(the target is still where it saw it last)


def pooled_regret(points: Sequence[LearningPoint], strategy: str) -> float:
    """The regret of a stretch of missions whose truths differ (a moving world's): the sum of the strategy's exact
    expected costs over the sum of the bounds."""
    return sum(p.true_expected_costs[strategy] for p in points) / sum(p.truth_optimal_cost for p in points)


def world_objects(evaluator: Evaluator, world: MovingWorld) -> list[str]:
    """The names the moving world's objects are known by. They are the building's only objects of the class: the
    map's known ones of it (and below) are forgotten, as a scenario's `remove_instances: all` forgets them, so that
    no object the world does not hold is believed in, nor its stays and misses learned from."""
    semantic_map = evaluator.kb.map
    for instance in [o for o in semantic_map.objects if semantic_map.has_type(o.name, evaluator.concept)]:
        semantic_map.remove_object(instance.name)
    names = [f"moving-{evaluator.concept.lower()}-{j + 1}" for j in range(world.objects)]
    taken = {o.name for o in semantic_map.objects}
    if taken.intersection(names):
        clash = ", ".join(sorted(taken.intersection(names)))
        raise EvaluationError(f"the map has an object named like the moving world's ({clash})")
    return names


def try_in_order(problem: SearchProblem, known: Sequence[int], order: str = "optimal") -> Route:
    """The paper's try-in-order on `problem`: the places `known` objects were last seen at, by utility from the
    start (nearest first, as the tree ranks known instances), then the others in `order`, planned from the last of
    those (as the tree's commonsense phase ranks from where the robot then stands)."""
    first = sorted(dict.fromkeys(known), key=lambda i: (problem.start_cost[i], i))
    if not first:
        return dataclasses.replace(plan(order, problem), strategy=TRY_IN_ORDER)
    rest = np.array([i for i in range(problem.size) if i not in set(first)], dtype=int)
    if not len(rest):
        return route_of(TRY_IN_ORDER, np.array(first, dtype=int), problem)
    belief = problem.belief[rest]
    belief = belief / belief.sum() if belief.sum() > 0 else np.full(len(rest), 1.0 / len(rest))
    remaining = SearchProblem(tuple(problem.places[i] for i in rest), problem.cost[first[-1], rest],
                              problem.cost[np.ix_(rest, rest)], belief, problem.room_probability[rest],
                              tuple(problem.rooms[i] for i in rest),
                              problem.floors[rest] if problem.floors is not None else None)
    return route_of(TRY_IN_ORDER, np.array([*first, *rest[plan(order, remaining).order]], dtype=int), problem)


def stored_observations(evaluator: Evaluator, world: MovingWorld, objects: Sequence[str], missions: int
                        ) -> list[Observation]:
    """What the robot saw at the moving world's first `missions` missions, read back from the experience store (a
    second run continues the first): per mission time, the candidates it searched (its sightings' and its misses'
    sites) and where it saw which object."""
    kb = evaluator.kb
    mission_at = {world.state(m).time: m for m in range(missions)}
    candidate = {evaluator.candidates.names[i]: i for i in range(len(evaluator.candidates.names))}
    index = {name: j for j, name in enumerate(objects)}
    searched: list[set[int]] = [set() for _ in range(missions)]
    seen: list[dict[int, int]] = [{} for _ in range(missions)]
    for miss in kb.experience.timed_misses(kb.map.name):
        if miss.time in mission_at and miss.site in candidate:
            searched[mission_at[miss.time]].add(candidate[miss.site])
    for sighting in kb.experience.instance_sightings(kb.map.name):
        if sighting.time in mission_at and sighting.site in candidate and sighting.instance in index:
            m = mission_at[sighting.time]
            searched[m].add(candidate[sighting.site])
            seen[m][index[sighting.instance]] = candidate[sighting.site]
    return [Observation(frozenset(s), v) for s, v in zip(searched, seen)]


def learning_routes(strategies: Sequence[str], problem: SearchProblem, unified: SearchProblem,
                    known: Sequence[int]) -> dict[str, Route]:
    """Each strategy's route: the planners on the class's `problem`, UNIFIED in the optimal order on the `unified`
    problem (the known objects joined to the class's belief), TRY_IN_ORDER (`try_in_order`) from the candidates
    `known` objects were last seen at."""
    routes = {}
    for name in strategies:
        if name == UNIFIED:
            routes[name] = dataclasses.replace(plan("optimal", unified), strategy=UNIFIED)
        elif name == TRY_IN_ORDER:
            routes[name] = try_in_order(problem, known)
        else:
            routes[name] = plan(name, problem)
    return routes


def learning_curve(evaluator: Evaluator, truth: np.ndarray, missions: int, seed: int = 0,
                   strategies: Sequence[str] = LEARNING_STRATEGIES,
                   half_weight: int = EXPERIENCE_HALF_WEIGHT,
                   progress: Callable[[Iterable], Iterable] | None = None,
                   world: MovingWorld | None = None) -> Iterator[LearningPoint]:
    """Plan, search, record, repeat: `missions` + 1 points, the plans after 0, 1, ..., `missions` missions.

    Each point plans every strategy on the knowledge base's belief (the room-type model with commonsense and
    experience weighted by `experience_weight`, updated by the store's evidence on this building's rooms
    and places), and, for UNIFIED, on that belief joined to what is believed of the sought object if it is known
    (knowledge/instance_belief.py); it draws where the object is and, but for the last point, records the
    mission's outcome through `KnowledgeBase.record_outcome`, the call the mission tree makes: what the first
    strategy saw at the places it visited until it reached the object. Perception is taken as reliable here,
    as in the rest of the evaluation, so every mission finds the object, and the robot's model of its views is
    told so: its misses, and the searches that saw other objects and not the one believed in, are certain
    (RELIABLE_VIEW). With the detector's measured rates instead (as low as 0.1 from a place-less room's centre on
    eng2) the robot would keep believing in places this world had shown empty and explain every re-sighting after
    a miss as a miss, not as a move and a return, learning too low a moving rate.

    Without a `world`, each mission's object is a fresh draw from the truth (seeded by trial), seen at the drawn
    place after misses at the places visited before it; no object is known. In a moving `world`
    (knowledge/moving_world.py) each mission asks for one of its objects, each object seen on the way is recorded
    as itself at the mission's time and every place visited without one as a miss, and the truth each point is
    measured against is that of the mission's moment; the map's own known objects of the class are forgotten
    (`world_objects`).

    The mission numbering (and so the draws) continues from the store's missions in this map, so a second
    run over the same file picks up where the first stopped.
    """
    kb = evaluator.kb
    if kb.experience is None:
        raise EvaluationError("learning needs a knowledge base with an experience store")
    sources = dict(kb.location_model.sources)
    if set(sources) != {"commonsense", "experience"}:
        raise EvaluationError(f"learning needs the sources commonsense and experience, not {', '.join(sources)}")
    names, rooms = evaluator.candidates.names, evaluator.candidates.rooms
    objects = world_objects(evaluator, world) if world is not None else []
    candidate_of = {int(site): i for i, site in enumerate(evaluator.candidates.site_index)}
    misses = [dataclasses.replace(kb.miss_at(name, tuple(evaluator.candidates.xy[i]), evaluator.concept),
                                  reliability=RELIABLE_VIEW) for i, name in enumerate(names)]
    truth_optimal = evaluator.truth_optimal_cost(truth) if world is None else math.nan
    first = kb.experience.mission_count(kb.map.name)
    observed = stored_observations(evaluator, world, objects, first) if world is not None else []
    steps: Iterable[int] = range(first, first + missions + 1)
    for trial in progress(steps) if progress else steps:
        weight = experience_weight(kb.experience.observation_count(), half_weight)
        ranker = evaluator.ranker_with(kb.location_model.reweighted({"commonsense": 1.0 - weight,
                                                                      "experience": weight}))
        known: list[InstanceBelief] = []
        target: str | None = None
        now: float | None = None
        if world is None:
            place, point_truth, bound = int(draw_places(truth, trial, 1, seed)[0]), truth, truth_optimal
        else:
            state, sought = world.state(trial), world.target(trial)
            place, target, now = state.sites[sought], objects[sought], state.time
            point_truth = world.observed_truth(trial, sought, observed)
            bound = evaluator.truth_optimal_cost(point_truth)
            known = kb.instance_beliefs(evaluator.concept, now, lambda name: name == target, ranker,
                                        lambda site, object_class: RELIABLE_VIEW)
        unified = kb.unified_beliefs(evaluator.concept, known, ranker)
        routes = learning_routes(strategies, evaluator.problem_with(ranker.beliefs(evaluator.concept)),
                                 evaluator.problem_with(unified),
                                 [candidate_of[ranker.sites.index[k.site]] for k in known
                                  if ranker.sites.index[k.site] in candidate_of])
        expected = {name: float(point_truth @ route.cumulative) for name, route in routes.items()}
        yield LearningPoint(trial, weight, names[place],
                            {name: float(route.search(np.array([place]))[0][0]) for name, route in routes.items()},
                            expected, bound, {name: cost / bound for name, cost in expected.items()}, target, now,
                            known[0].still_there if known else None)
        if trial < first + missions:
            searcher = routes[strategies[0]]
            visited = [int(i) for i in searcher.order[:searcher.visits[place]]]
            if world is None:
                outcome = SearchOutcome(evaluator.concept, (Sighting(names[place], rooms[place]),),
                                        tuple(misses[i] for i in visited[:-1]))
            else:
                here = {i: [j for j, site in enumerate(state.sites) if site == i] for i in visited}
                seen = tuple(Sighting(names[i], rooms[i], objects[j]) for i in visited for j in here[i])
                outcome = SearchOutcome(evaluator.concept, seen, tuple(misses[i] for i in visited if not here[i]),
                                        time=now)
                observed.append(Observation(frozenset(visited), {j: i for i in visited for j in here[i]}))
            kb.record_outcome(outcome, mission=f"{kb.mission}-{trial}")
