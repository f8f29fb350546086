"""Search strategies: the order in which the robot visits candidate places, and what that order costs.

A strategy sees the robot's start, the travel costs between candidate places and a belief
P(object at place). With perception assumed reliable at this level, the only thing a search
learns on the way is "not here", which every strategy can predict, so a strategy's route from a
given start is one fixed visiting order. That makes the expected travel cost of an order π exact:

    E[cost(π)] = Σ_k P(π_k) · cost(start → π_1 → ... → π_k)
               = Σ_k d(π_{k-1}, π_k) · (1 − Σ_{j<k} P(π_j))        (the form the optimiser uses)

Strategies (names as the CLI spells them):
  nearest        uninformed: the nearest unvisited place next
  most-probable  the most probable room type first, the nearest of its places next (KnowRob's demo)
  paper-eu       Kunze et al.'s expected-utility order, EU = P(ρ|x)·U(r), fixed at the start
  greedy-eu      the same EU recomputed from each new pose
  optimal        the order that minimises the expected travel cost: exact dynamic programming over
                 subsets up to EXACT_LIMIT places, beyond that local search (see `optimal_order`)
  oracle         straight to the object: the lower bound, not a searchable order
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from knowledge.utility import utility

log = logging.getLogger(__name__)

EXACT_LIMIT = 18  # places up to which `optimal` solves the subset DP exactly (n²·2ⁿ work)
FULL_SEARCH_LIMIT = 400  # places up to which the approximation improves every seed and kicks
LARGE_PASSES = 3  # sweeps of the local search beyond FULL_SEARCH_LIMIT (each O(n²) work)
_SEGMENT_LENGTHS = (1, 2, 3, 4)  # segment lengths the local search moves (the sweep adds room runs)


class ProblemError(ValueError):
    """A search problem whose arrays do not fit together (shapes, negative costs, empty belief)."""


@dataclass(frozen=True)
class SearchProblem:
    """Everything a strategy needs: candidate places, travel costs and what is believed about them.

    `belief` is P(object at place), normalised over the candidates; `room_probability` is the
    paper's per-room figure P(ρ|x) of each place's room (not spread over places), which the
    paper-style strategies rank by; `rooms` groups places so the optimiser can move whole rooms.
    """

    places: tuple[str, ...]
    start_cost: np.ndarray  # (n,) start -> place
    cost: np.ndarray  # (n, n) place -> place
    belief: np.ndarray  # (n,) sums to 1
    room_probability: np.ndarray  # (n,)
    rooms: tuple[str | None, ...]

    def __post_init__(self) -> None:
        n = len(self.places)
        if n == 0:
            raise ProblemError("a search problem needs at least one candidate place")
        shapes = {"start_cost": (n,), "cost": (n, n), "belief": (n,), "room_probability": (n,)}
        for name, shape in shapes.items():
            if np.shape(getattr(self, name)) != shape:
                raise ProblemError(f"{name} has shape {np.shape(getattr(self, name))}, expected {shape}")
        if len(self.rooms) != n:
            raise ProblemError(f"rooms lists {len(self.rooms)} entries for {n} places")
        if (self.start_cost < 0).any() or (self.cost < 0).any():
            raise ProblemError("travel costs must be non-negative")
        total = float(self.belief.sum())
        if (self.belief < 0).any() or not math.isclose(total, 1.0, rel_tol=1e-6):
            raise ProblemError(f"belief must be a distribution over places (sums to {total:.6g})")

    @property
    def size(self) -> int:
        return len(self.places)


def order_costs(problem: SearchProblem, order: np.ndarray) -> np.ndarray:
    """Cumulative travel cost from the start to each position of `order`."""
    order = np.asarray(order, dtype=int)
    legs = np.empty(len(order))
    legs[0] = problem.start_cost[order[0]]
    legs[1:] = problem.cost[order[:-1], order[1:]]
    return np.cumsum(legs)


def expected_cost(problem: SearchProblem, order: np.ndarray) -> float:
    """Exact expected travel cost until the object is found when visiting places in `order`."""
    order = np.asarray(order, dtype=int)
    if sorted(order.tolist()) != list(range(problem.size)):
        raise ProblemError("an order must visit every candidate place exactly once")
    return float(problem.belief[order] @ order_costs(problem, order))


def oracle_expected_cost(problem: SearchProblem) -> float:
    """The expected cost of going straight to the object: the lower bound of every strategy."""
    return float(problem.belief @ problem.start_cost)


# --- greedy strategies: one choice per step, from the current place ------------------------------
Chooser = Callable[[np.ndarray, np.ndarray], int]  # (costs from here, unvisited mask) -> next place


def _greedy_order(problem: SearchProblem, choose: Chooser) -> np.ndarray:
    n = problem.size
    unvisited = np.ones(n, dtype=bool)
    order = np.empty(n, dtype=int)
    here = problem.start_cost
    for k in range(n):
        nxt = choose(here, unvisited)
        order[k] = nxt
        unvisited[nxt] = False
        here = problem.cost[nxt]
    return order


def _masked_argmin(values: np.ndarray, mask: np.ndarray) -> int:
    return int(np.argmin(np.where(mask, values, np.inf)))


def nearest_order(problem: SearchProblem) -> np.ndarray:
    """Uninformed search: always the nearest unvisited place."""
    return _greedy_order(problem, _masked_argmin)


def most_probable_order(problem: SearchProblem) -> np.ndarray:
    """The most probable room type first, and within it the nearest unvisited place."""
    prob = problem.room_probability

    def choose(here: np.ndarray, unvisited: np.ndarray) -> int:
        best = prob[unvisited].max()
        return _masked_argmin(here, unvisited & np.isclose(prob, best, rtol=1e-9, atol=0.0))

    return _greedy_order(problem, choose)


def paper_eu_order(problem: SearchProblem) -> np.ndarray:
    """The paper's order: places by EU = P(ρ|x)·U(path cost from the start), computed once."""
    eu = problem.room_probability * np.asarray(utility(problem.start_cost))
    return np.lexsort((problem.start_cost, -eu))  # ties: the nearer place first


def greedy_eu_order(problem: SearchProblem) -> np.ndarray:
    """The paper's EU, recomputed from each place the robot reaches."""
    prob = problem.room_probability

    def choose(here: np.ndarray, unvisited: np.ndarray) -> int:
        return int(np.argmax(np.where(unvisited, prob * np.asarray(utility(here)), -np.inf)))

    return _greedy_order(problem, choose)


def ratio_order(problem: SearchProblem) -> np.ndarray:
    """Next the place with the most belief per unit of travel: a seed for the optimiser."""
    belief = problem.belief
    scale = max(float(problem.cost.max()), 1.0) * 1e-9

    def choose(here: np.ndarray, unvisited: np.ndarray) -> int:
        return int(np.argmax(np.where(unvisited, belief / (here + scale), -np.inf)))

    return _greedy_order(problem, choose)


# --- the optimum ---------------------------------------------------------------------------------
def exact_optimal_order(problem: SearchProblem) -> np.ndarray:
    """The order of least expected cost by dynamic programming over (visited set, last place).

    Entering place j after the set S costs d(last, j)·(1 − P(S)), so the objective is additive over
    legs; subsets are processed a popcount layer at a time, vectorised over the layer.
    """
    n = problem.size
    if n > 22:
        raise ProblemError(f"exact optimisation over {n} places is intractable; use optimal_order")
    full = 1 << n
    bits = 1 << np.arange(n)
    subsets = np.arange(full)
    member = (subsets[:, None] & bits[None, :]) != 0
    remaining = 1.0 - member.astype(float) @ problem.belief  # mass not yet searched after S
    popcount = member.sum(axis=1)
    best = np.full((full, n), np.inf)
    parent = np.full((full, n), -1, dtype=np.int16)
    best[bits, np.arange(n)] = problem.start_cost
    for size in range(1, n):
        layer = subsets[popcount == size]
        values = best[layer]  # (m, n): cost of the layer's states by last place
        weight = remaining[layer][:, None]
        for j in range(n):
            open_ = ~member[layer, j]
            if not open_.any():
                continue
            rows = layer[open_]
            candidates = values[open_] + problem.cost[:, j][None, :] * weight[open_]
            arg = np.argmin(candidates, axis=1)
            best[rows | bits[j], j] = candidates[np.arange(len(rows)), arg]
            parent[rows | bits[j], j] = arg
    state, last = full - 1, int(np.argmin(best[full - 1]))
    order = []
    while last >= 0:
        order.append(last)
        previous = int(parent[state, last])
        state ^= 1 << last
        last = previous
    return np.array(order[::-1], dtype=int)


def _block_swap_deltas(problem: SearchProblem, order: np.ndarray, legs: np.ndarray, cum: np.ndarray,
                       suffix: np.ndarray, a: np.ndarray | int, b: np.ndarray | int,
                       c: np.ndarray | int) -> np.ndarray:
    """Change in expected cost from swapping adjacent blocks X = order[a..b] and Y = order[b+1..c].

    O(1) per move from the legs (cost into each position), their prefix sums and the belief's
    suffix sums; vectorised over whichever of a, b, c is an array.
    """
    n = len(order)
    x1, xe, y1, ye = order[a], order[b], order[b + 1], order[c]
    prev = order[np.maximum(a - 1, 0)]
    d_prev_y1 = np.where(a > 0, problem.cost[prev, y1], problem.start_cost[y1])
    has_next = c < n - 1
    nxt = order[np.minimum(c + 1, n - 1)]
    d_xe_next = np.where(has_next, problem.cost[xe, nxt], 0.0)
    d_ye_next = np.where(has_next, legs[np.minimum(c + 1, n - 1)], 0.0)
    d_prev_x1, d_xe_y1 = legs[a], legs[b + 1]
    d_ye_x1 = problem.cost[ye, x1]
    len_x = cum[b] - cum[a]
    len_y = cum[c] - cum[b + 1]
    p_x = suffix[a] - suffix[b + 1]
    p_y = suffix[b + 1] - suffix[c + 1]
    return (p_x * (d_prev_y1 + len_y + d_ye_x1 - d_prev_x1)
            + p_y * (d_prev_y1 - d_prev_x1 - len_x - d_xe_y1)
            + suffix[c + 1] * (d_prev_y1 + d_ye_x1 + d_xe_next - d_prev_x1 - d_xe_y1 - d_ye_next))


def _room_run_length(rooms: np.ndarray, order: np.ndarray, start: int) -> int:
    room = rooms[order[start]]
    end = start
    while end + 1 < len(order) and rooms[order[end + 1]] == room:
        end += 1
    return end - start + 1


def _order_sums(problem: SearchProblem, order: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(legs, cumulative cost, belief suffix sums) of an order: what the O(1) move deltas read."""
    cum = order_costs(problem, order)
    suffix = np.concatenate((np.cumsum(problem.belief[order][::-1])[::-1], [0.0]))
    return np.diff(cum, prepend=0.0), cum, suffix


def _apply(order: np.ndarray, move: tuple[int, int, int]) -> None:
    lo, mid, hi = move
    order[lo:hi + 1] = np.concatenate((order[mid + 1:hi + 1], order[lo:mid + 1]))


def _best_move(problem: SearchProblem, order: np.ndarray) -> tuple[float, tuple[int, int, int] | None]:
    """The best of all moves of a short segment behind or in front of any block, in one array pass."""
    n = len(order)
    legs, cum, suffix = _order_sums(problem, order)
    best: tuple[float, tuple[int, int, int] | None] = (0.0, None)
    for length in _SEGMENT_LENGTHS:
        if length >= n:
            break
        a = np.arange(0, n - length)[:, None]  # X = [a..a+len-1] goes behind [a+len..c]
        c = np.arange(n)[None, :]
        b = a + length - 1
        deltas = np.where(c > b, _block_swap_deltas(problem, order, legs, cum, suffix, a, b, np.maximum(c, b + 1)),
                          np.inf)
        i, j = np.unravel_index(int(np.argmin(deltas)), deltas.shape)
        if deltas[i, j] < best[0]:
            best = (float(deltas[i, j]), (int(a[i, 0]), int(b[i, 0]), int(c[0, j])))
        a = np.arange(1, n - length + 1)[:, None]  # X goes in front of [h..a-1]
        h = np.arange(n)[None, :]
        deltas = np.where(h < a, _block_swap_deltas(problem, order, legs, cum, suffix, np.minimum(h, a - 1), a - 1,
                                                    a + length - 1), np.inf)
        i, j = np.unravel_index(int(np.argmin(deltas)), deltas.shape)
        if deltas[i, j] < best[0]:
            best = (float(deltas[i, j]), (int(h[0, j]), int(a[i, 0]) - 1, int(a[i, 0]) + length - 1))
    return best


def improve_order(problem: SearchProblem, order: np.ndarray, max_passes: int = 50,
                  time_limit: float = 30.0) -> np.ndarray:
    """Or-opt local search on the exact objective until no move of a short segment lowers the cost.

    Up to FULL_SEARCH_LIMIT places each step takes the best move of all (one array pass); beyond,
    a sweep moves each position's segment (1-4 places, or its room's whole run) to its best spot.
    """
    order = np.array(order, dtype=int)
    deadline = time.monotonic() + time_limit
    tolerance = 1e-12 * max(1.0, float(problem.start_cost.max()))
    if len(order) <= FULL_SEARCH_LIMIT:
        while time.monotonic() < deadline:
            delta, move = _best_move(problem, order)
            if move is None or delta > -tolerance:
                return order
            _apply(order, move)
        log.warning("local search stopped at its time limit (%.0f s)", time_limit)
        return order
    return _sweep(problem, order, max_passes, deadline, tolerance)


def _sweep(problem: SearchProblem, order: np.ndarray, max_passes: int, deadline: float,
           tolerance: float) -> np.ndarray:
    n = len(order)
    room_ids = np.unique(np.array([r or "" for r in problem.rooms]), return_inverse=True)[1]
    for _ in range(max_passes):
        improved, stale = False, True
        for a in range(n):
            if stale:
                legs, cum, suffix = _order_sums(problem, order)
                stale = False
            best_delta, best_move = -tolerance, None
            for length in sorted(set(_SEGMENT_LENGTHS) | {_room_run_length(room_ids, order, a)}):
                b = a + length - 1
                if b >= n:
                    break
                if b + 1 < n:  # move X = [a..b] behind [b+1..c]
                    later = np.arange(b + 1, n)
                    deltas = _block_swap_deltas(problem, order, legs, cum, suffix, a, b, later)
                    k = int(np.argmin(deltas))
                    if deltas[k] < best_delta:
                        best_delta, best_move = float(deltas[k]), (a, b, int(later[k]))
                if a > 0:  # move X in front of [h..a-1]
                    earlier = np.arange(0, a)
                    deltas = _block_swap_deltas(problem, order, legs, cum, suffix, earlier, a - 1, b)
                    k = int(np.argmin(deltas))
                    if deltas[k] < best_delta:
                        best_delta, best_move = float(deltas[k]), (int(earlier[k]), a - 1, b)
            if best_move is not None:
                _apply(order, best_move)
                improved = stale = True
            if time.monotonic() > deadline:
                log.warning("local search stopped at its time limit")
                return order
        if not improved:
            break
    return order


def _double_bridge(order: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A kick out of a local optimum: cut into A B C D and reorder as A C B D."""
    i, j, k = np.sort(rng.choice(np.arange(1, len(order)), size=3, replace=False))
    return np.concatenate((order[:i], order[j:k], order[i:j], order[k:]))


def optimal_order(problem: SearchProblem, time_limit: float = 600.0, kicks: int = 10) -> np.ndarray:
    """The order of least expected travel cost.

    Exact (subset DP) up to EXACT_LIMIT places. Beyond, an approximation: every other strategy's
    order and the belief-per-cost ratio order seed an Or-opt local search on the exact objective
    (above FULL_SEARCH_LIMIT places only the two best seeds); the best local optimum is then kicked
    (double bridge, fixed seed) and re-optimised `kicks` times. Every seed is itself a candidate, so
    the result is never worse in expectation than paper-eu, greedy-eu, most-probable or nearest.
    The work is bounded by counts (LARGE_PASSES sweeps on big problems), not by the clock, so the
    order is reproducible; `time_limit` is only a safety net (logged when it cuts the search short).
    """
    if problem.size <= EXACT_LIMIT:
        return exact_optimal_order(problem)
    deadline = time.monotonic() + time_limit
    cost = lambda order: expected_cost(problem, order)  # noqa: E731
    seeds = sorted((build(problem) for build in (ratio_order, paper_eu_order, greedy_eu_order,
                                                 most_probable_order, nearest_order)), key=cost)
    small = problem.size <= FULL_SEARCH_LIMIT
    share = time_limit / (len(seeds) if small else 2)
    best = min([improve_order(problem, order, max_passes=LARGE_PASSES, time_limit=share)
                for order in (seeds if small else seeds[:2])] + seeds, key=cost)
    rng = np.random.default_rng(0)
    for _ in range(kicks if small else 0):
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            break
        candidate = improve_order(problem, _double_bridge(best, rng), time_limit=remaining)
        if cost(candidate) < cost(best):
            best = candidate
    return best


ORDERS: dict[str, Callable[[SearchProblem], np.ndarray]] = {
    "nearest": nearest_order,
    "most-probable": most_probable_order,
    "paper-eu": paper_eu_order,
    "greedy-eu": greedy_eu_order,
    "optimal": optimal_order,
}
ORACLE = "oracle"
STRATEGY_NAMES: tuple[str, ...] = (*ORDERS, ORACLE)


class UnknownStrategyError(KeyError):
    """A strategy name the evaluation does not know."""

    def __init__(self, name: str):
        super().__init__(f"unknown strategy '{name}' (known: {', '.join(STRATEGY_NAMES)})")

    def __str__(self) -> str:
        return str(self.args[0])


@dataclass(frozen=True)
class Route:
    """A strategy's plan on one problem: its visiting order (None for the oracle) and its costs."""

    strategy: str
    order: np.ndarray | None
    cumulative: np.ndarray  # cost to reach each place, indexed by place (not by position)
    visits: np.ndarray  # places visited up to and including each place, indexed by place
    expected_cost: float

    def search(self, truth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Travel cost and places visited until found, for each true place index in `truth`."""
        return self.cumulative[truth], self.visits[truth]


def plan(strategy: str, problem: SearchProblem) -> Route:
    """Plan a strategy's route on a problem (the oracle's is the start cost of every place)."""
    if strategy == ORACLE:
        return Route(strategy, None, problem.start_cost.copy(), np.ones(problem.size, dtype=int),
                     oracle_expected_cost(problem))
    try:
        build = ORDERS[strategy]
    except KeyError:
        raise UnknownStrategyError(strategy) from None
    order = build(problem)
    cumulative = np.empty(problem.size)
    cumulative[order] = order_costs(problem, order)
    visits = np.empty(problem.size, dtype=int)
    visits[order] = np.arange(1, problem.size + 1)
    return Route(strategy, order, cumulative, visits, expected_cost(problem, order))
