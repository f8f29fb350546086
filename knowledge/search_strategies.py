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
                 subsets up to EXACT_LIMIT places, beyond that a hierarchical plan (floors, rooms,
                 places) and local search on top (see `optimal_order`)
  oracle         straight to the object: the lower bound, not a searchable order
"""
from __future__ import annotations

import functools
import logging
import math
import time
from dataclasses import dataclass
from typing import Callable, Hashable, Sequence

import numpy as np

from knowledge.utility import utility

log = logging.getLogger(__name__)

EXACT_LIMIT = 18  # places up to which `optimal` solves the subset DP exactly (n²·2ⁿ work)
FULL_SEARCH_LIMIT = 100  # nodes up to which the local search takes the best of all moves (O(n²) each)
LARGE_PASSES = 3  # sweeps of the local search beyond FULL_SEARCH_LIMIT (each O(n·NEIGHBOURS) work)
LARGE_SEEDS = 1  # seeds beyond FULL_SEARCH_LIMIT that the local search improves (the best ones)
# Seeds the top-level search improves from FULL_SEARCH_LIMIT to KICK_LIMIT nodes: the two best strategy orders,
# which the flat planner before the hierarchical one improved there, cannot both be displaced by the plan
# (eng2's 112 places: 123.9 instead of 128.9 from the plan alone; Heron's 106: 215.3 instead of 233.1).
MID_SEEDS = 3
KICKS = 10  # double-bridge kicks of the best local optimum, up to KICK_LIMIT nodes
KICK_LIMIT = 1000  # nodes up to which the best local optimum is kicked (a kick costs a whole local search)
REFINE_ROUNDS = 2  # rounds of re-planning every room (floor) between its neighbours, once they are placed
_SEGMENT_LENGTHS = (1, 2, 3, 4)  # segment lengths the local search moves (the sweep adds whole runs)
NEIGHBOURS = 24  # spots the large local search tries per segment: next to its ends' nearest nodes
_SWEEP_BATCH = 64  # segment starts the large local search rates in one array pass
_NEIGHBOUR_CHUNK = 512  # rows of the cost matrix ranked at a time for the nearest nodes
_DP_STATES = 1 << 21  # (subset, last node) states of one batch of the subset DP: bounds its memory


class ProblemError(ValueError):
    """A search problem whose arrays do not fit together (shapes, negative costs, empty belief)."""


class PlanningCancelled(Exception):
    """The caller withdrew a plan before it was done (the tree leaf that asked for it was interrupted)."""


@dataclass(frozen=True)
class _Budget:
    """When a search stops: past its deadline (a safety net: it then returns the best so far, logged) or
    at once, raising PlanningCancelled, when `cancelled` says the caller no longer wants the plan."""

    deadline: float
    cancelled: Callable[[], bool] | None = None

    def exhausted(self) -> bool:
        if self.cancelled is not None and self.cancelled():
            raise PlanningCancelled("the plan was cancelled")
        return time.monotonic() > self.deadline


@dataclass(frozen=True)
class SearchProblem:
    """Everything a strategy needs: candidate places, travel costs and what is believed about them.

    `belief` is P(object at place), normalised over the candidates; `room_probability` is the
    paper's per-room figure P(ρ|x) of each place's room (not spread over places), which the
    paper-style strategies rank by; `rooms` groups places so the optimiser can move whole rooms,
    and `floors` (optional: floor numbers) groups rooms for its hierarchical plan.
    """

    places: tuple[str, ...]
    start_cost: np.ndarray  # (n,) start -> place
    cost: np.ndarray  # (n, n) place -> place
    belief: np.ndarray  # (n,) sums to 1
    room_probability: np.ndarray  # (n,)
    rooms: tuple[str | None, ...]
    floors: np.ndarray | None = None  # (n,) floor numbers; None: all on one floor

    def __post_init__(self) -> None:
        n = len(self.places)
        if n == 0:
            raise ProblemError("a search problem needs at least one candidate place")
        shapes = {"start_cost": (n,), "cost": (n, n), "belief": (n,), "room_probability": (n,)}
        if self.floors is not None:
            shapes["floors"] = (n,)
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


def _greedy_order(start_cost: np.ndarray, cost: np.ndarray, choose: Chooser) -> np.ndarray:
    n = len(start_cost)
    unvisited = np.ones(n, dtype=bool)
    order = np.empty(n, dtype=int)
    here = start_cost
    for k in range(n):
        nxt = choose(here, unvisited)
        order[k] = nxt
        unvisited[nxt] = False
        here = cost[nxt]
    return order


def _masked_argmin(values: np.ndarray, mask: np.ndarray) -> int:
    return int(np.argmin(np.where(mask, values, np.inf)))


def nearest_order(problem: SearchProblem) -> np.ndarray:
    """Uninformed search: always the nearest unvisited place."""
    return _greedy_order(problem.start_cost, problem.cost, _masked_argmin)


def most_probable_order(problem: SearchProblem) -> np.ndarray:
    """The most probable room type first, and within it the nearest unvisited place."""
    prob = problem.room_probability

    def choose(here: np.ndarray, unvisited: np.ndarray) -> int:
        best = prob[unvisited].max()
        in_best_type = np.abs(prob - best) <= 1e-9 * abs(best)  # np.isclose(rtol=1e-9, atol=0), but cheaper
        return _masked_argmin(here, unvisited & in_best_type)

    return _greedy_order(problem.start_cost, problem.cost, choose)


def paper_eu_order(problem: SearchProblem) -> np.ndarray:
    """The paper's order: places by EU = P(ρ|x)·U(path cost from the start), computed once."""
    eu = problem.room_probability * np.asarray(utility(problem.start_cost))
    return np.lexsort((problem.start_cost, -eu))  # ties: the nearer place first


def greedy_eu_order(problem: SearchProblem) -> np.ndarray:
    """The paper's EU, recomputed from each place the robot reaches."""
    prob = problem.room_probability

    def choose(here: np.ndarray, unvisited: np.ndarray) -> int:
        return int(np.argmax(np.where(unvisited, prob * np.asarray(utility(here)), -np.inf)))

    return _greedy_order(problem.start_cost, problem.cost, choose)


def _ratio_order(start_cost: np.ndarray, cost: np.ndarray, mass: np.ndarray) -> np.ndarray:
    scale = max(float(cost.max()), 1.0) * 1e-9

    def choose(here: np.ndarray, unvisited: np.ndarray) -> int:
        return int(np.argmax(np.where(unvisited, mass / (here + scale), -np.inf)))

    return _greedy_order(start_cost, cost, choose)


def ratio_order(problem: SearchProblem) -> np.ndarray:
    """Next the place with the most belief per unit of travel: a seed for the optimiser."""
    return _ratio_order(problem.start_cost, problem.cost, problem.belief)


# --- the form the optimiser works on ---------------------------------------------------------------
@dataclass(frozen=True)
class _Sequence:
    """A visiting-order problem over nodes: places, or groups of places (rooms, floors) that are entered
    at one place and left from another.

    Entering node j costs entry[j] first and cost[i, j] after node i, weighted by the belief not yet
    searched: the mass of j and of every later node plus `tail`, the mass searched after this sequence,
    which is reached from the last node at exit[last]. A SearchProblem is the sequence without tail; the
    hierarchical planner makes one per room (floor) between its neighbours, and one whose nodes are the
    rooms (cost[a, b]: room a's own route, then from its last place to b's first). `runs` labels nodes
    the local search also moves as one block (a room's places, a floor's rooms).
    """

    entry: np.ndarray  # (m,)
    cost: np.ndarray  # (m, m)
    mass: np.ndarray  # (m,)
    runs: np.ndarray  # (m,) integer labels
    tail: float
    exit: np.ndarray  # (m,)
    symmetric: bool = True  # costs about the same both ways: where to try moves, nodes near either way

    @classmethod
    def of(cls, problem: SearchProblem) -> "_Sequence":
        return cls(problem.start_cost, problem.cost, problem.belief, _labels(problem.rooms), 0.0,
                   np.zeros(problem.size))

    @property
    def size(self) -> int:
        return len(self.mass)

    def objective(self, order: np.ndarray) -> float:
        """The expected cost of visiting the nodes in `order` (the tail's share included)."""
        legs, _, remaining = _order_sums(self, np.asarray(order, dtype=int))
        return float(legs @ remaining[:-1] + self.tail * self.exit[order[-1]])

    @functools.cached_property
    def neighbours(self) -> tuple[np.ndarray, np.ndarray]:
        """(successors, predecessors): for each node the NEIGHBOURS nodes cheapest to reach from it, and
        those it is cheapest to reach it from (the same where costs are symmetric)."""
        successors = _nearest_nodes(self.cost, NEIGHBOURS)
        return successors, successors if self.symmetric else _nearest_nodes(self.cost.T, NEIGHBOURS)

    def part(self, members: np.ndarray, entry: np.ndarray, tail: float, exit_cost: np.ndarray) -> "_Sequence":
        """The sequence of `members` alone, entered at `entry` and left to `exit_cost`, `tail` after it."""
        return _Sequence(entry, self.cost[np.ix_(members, members)], self.mass[members], self.runs[members],
                         tail, exit_cost, self.symmetric)


def _labels(values: Sequence[Hashable | None]) -> np.ndarray:
    """An integer per value, equal for equal values; every None gets one of its own."""
    ids: dict[Hashable, int] = {}
    return np.array([ids.setdefault(object() if value is None else value, len(ids)) for value in values],
                    dtype=int)


def _order_sums(seq: _Sequence, order: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(the leg into each position, the legs' cumulative sums, the mass not yet searched before each
    position and after the last, tail included): what the objective and the O(1) move deltas read."""
    legs = np.empty(len(order))
    legs[0] = seq.entry[order[0]]
    legs[1:] = seq.cost[order[:-1], order[1:]]
    remaining = np.concatenate((np.cumsum(seq.mass[order][::-1])[::-1], [0.0])) + seq.tail
    return legs, np.cumsum(legs), remaining


# --- the optimum of a small sequence ---------------------------------------------------------------
def _exact_orders(entry: np.ndarray, cost: np.ndarray, mass: np.ndarray, tail: np.ndarray,
                  exit_cost: np.ndarray) -> np.ndarray:
    """The least-cost orders of a batch of same-size sequences (entry, mass, exit_cost (B, m); cost
    (B, m, m); tail (B,)) by dynamic programming over (visited set, last node).

    Entering node j after the set S costs cost[last, j]·(tail + mass not in S), so the objective is
    additive over legs; subsets are processed a popcount layer at a time, vectorised over the layer
    and the batch.
    """
    batch, m = entry.shape
    full = 1 << m
    bits = 1 << np.arange(m)
    subsets = np.arange(full)
    member = (subsets[:, None] & bits[None, :]) != 0
    remaining = (tail + mass.sum(axis=1))[:, None] - mass @ member.T.astype(float)  # (B, 2^m): after S
    popcount = member.sum(axis=1)
    best = np.full((batch, full, m), np.inf)
    parent = np.full((batch, full, m), -1, dtype=np.int16)
    best[:, bits, np.arange(m)] = entry
    for size in range(1, m):
        layer = subsets[popcount == size]
        values = best[:, layer]  # (B, L, m): cost of the layer's states by last node
        weight = remaining[:, layer]
        for j in range(m):
            open_ = ~member[layer, j]
            if not open_.any():
                continue
            rows = layer[open_] | bits[j]
            candidates = values[:, open_] + cost[:, None, :, j] * weight[:, open_, None]
            arg = np.argmin(candidates, axis=2)
            best[:, rows, j] = np.take_along_axis(candidates, arg[..., None], axis=2)[..., 0]
            parent[:, rows, j] = arg
    last = np.argmin(best[:, full - 1] + exit_cost * tail[:, None], axis=1)
    state = np.full(batch, full - 1)
    orders = np.empty((batch, m), dtype=int)
    for position in range(m - 1, -1, -1):
        orders[:, position] = last
        previous = parent[np.arange(batch), state, last].astype(int)
        state = state ^ (1 << last)
        last = previous
    return orders


def _solve_exact(parts: Sequence[_Sequence]) -> list[np.ndarray]:
    """The exact optimum of each sequence, batched by size within _DP_STATES states per batch."""
    orders: list[np.ndarray] = [np.zeros(0, dtype=int)] * len(parts)
    for m in sorted({part.size for part in parts}):
        if m > 22:
            raise ProblemError(f"exact optimisation over {m} places is intractable; use optimal_order")
        same = [i for i, part in enumerate(parts) if part.size == m]
        step = max(1, _DP_STATES // ((1 << m) * m))
        for first in range(0, len(same), step):
            chunk = [parts[i] for i in same[first:first + step]]
            solved = _exact_orders(np.stack([p.entry for p in chunk]), np.stack([p.cost for p in chunk]),
                                   np.stack([p.mass for p in chunk]), np.array([p.tail for p in chunk]),
                                   np.stack([p.exit for p in chunk]))
            for i, order in zip(same[first:first + step], solved):
                orders[i] = order
    return orders


def exact_optimal_order(problem: SearchProblem) -> np.ndarray:
    """The order of least expected cost by dynamic programming over (visited set, last place)."""
    return _solve_exact([_Sequence.of(problem)])[0]


# --- local search ------------------------------------------------------------------------------------
def _block_swap_deltas(seq: _Sequence, order: np.ndarray, legs: np.ndarray, cum: np.ndarray,
                       remaining: np.ndarray, a: np.ndarray | int, b: np.ndarray | int,
                       c: np.ndarray | int) -> np.ndarray:
    """Change in expected cost from swapping adjacent blocks X = order[a..b] and Y = order[b+1..c].

    O(1) per move from the legs (cost into each position), their prefix sums and the mass not yet
    searched; vectorised over whichever of a, b, c is an array.
    """
    n = len(order)
    x1, xe, y1, ye = order[a], order[b], order[b + 1], order[c]
    prev = order[np.maximum(a - 1, 0)]
    d_prev_y1 = np.where(a > 0, seq.cost[prev, y1], seq.entry[y1])
    has_next = c < n - 1
    nxt = order[np.minimum(c + 1, n - 1)]
    d_xe_next = np.where(has_next, seq.cost[xe, nxt], seq.exit[xe])
    d_ye_next = np.where(has_next, legs[np.minimum(c + 1, n - 1)], seq.exit[ye])
    d_prev_x1, d_xe_y1 = legs[a], legs[b + 1]
    d_ye_x1 = seq.cost[ye, x1]
    len_x = cum[b] - cum[a]
    len_y = cum[c] - cum[b + 1]
    p_x = remaining[a] - remaining[b + 1]
    p_y = remaining[b + 1] - remaining[c + 1]
    return (p_x * (d_prev_y1 + len_y + d_ye_x1 - d_prev_x1)
            + p_y * (d_prev_y1 - d_prev_x1 - len_x - d_xe_y1)
            + remaining[c + 1] * (d_prev_y1 + d_ye_x1 + d_xe_next - d_prev_x1 - d_xe_y1 - d_ye_next))


def _apply(order: np.ndarray, move: tuple[int, int, int]) -> None:
    lo, mid, hi = move
    order[lo:hi + 1] = np.concatenate((order[mid + 1:hi + 1], order[lo:mid + 1]))


def _best_move(seq: _Sequence, order: np.ndarray) -> tuple[float, tuple[int, int, int] | None]:
    """The best of all moves of a short segment behind or in front of any block, in one array pass."""
    n = len(order)
    legs, cum, remaining = _order_sums(seq, order)
    best: tuple[float, tuple[int, int, int] | None] = (0.0, None)
    for length in _SEGMENT_LENGTHS:
        if length >= n:
            break
        a = np.arange(0, n - length)[:, None]  # X = [a..a+len-1] goes behind [a+len..c]
        c = np.arange(n)[None, :]
        b = a + length - 1
        deltas = np.where(c > b, _block_swap_deltas(seq, order, legs, cum, remaining, a, b, np.maximum(c, b + 1)),
                          np.inf)
        i, j = np.unravel_index(int(np.argmin(deltas)), deltas.shape)
        if deltas[i, j] < best[0]:
            best = (float(deltas[i, j]), (int(a[i, 0]), int(b[i, 0]), int(c[0, j])))
        a = np.arange(1, n - length + 1)[:, None]  # X goes in front of [h..a-1]
        h = np.arange(n)[None, :]
        deltas = np.where(h < a, _block_swap_deltas(seq, order, legs, cum, remaining, np.minimum(h, a - 1), a - 1,
                                                    a + length - 1), np.inf)
        i, j = np.unravel_index(int(np.argmin(deltas)), deltas.shape)
        if deltas[i, j] < best[0]:
            best = (float(deltas[i, j]), (int(h[0, j]), int(a[i, 0]) - 1, int(a[i, 0]) + length - 1))
    return best


def _improve(seq: _Sequence, order: np.ndarray, max_passes: int, budget: _Budget) -> np.ndarray:
    """Or-opt on the exact objective until no move of a short segment (or a whole run) lowers the cost.

    Up to FULL_SEARCH_LIMIT nodes each step takes the best move of all (one array pass); beyond, up to
    `max_passes` sweeps move each position's segment (1-4 nodes, or its whole run) to the best of its
    nearby spots (`_sweep`).
    """
    order = np.array(order, dtype=int)
    finite = seq.entry[np.isfinite(seq.entry)]
    tolerance = 1e-12 * max(1.0, float(finite.max(initial=0.0)))
    if len(order) > FULL_SEARCH_LIMIT:
        return _sweep(seq, order, max_passes, budget, tolerance)
    while not budget.exhausted():
        delta, move = _best_move(seq, order)
        if move is None or delta > -tolerance:
            return order
        _apply(order, move)
    log.warning("local search stopped at its time limit")
    return order


def improve_order(problem: SearchProblem, order: np.ndarray, max_passes: int = 50,
                  time_limit: float = 30.0) -> np.ndarray:
    """Or-opt local search on the exact objective until no move of a short segment lowers the cost
    (beyond FULL_SEARCH_LIMIT places: at most `max_passes` sweeps, which also move whole rooms)."""
    return _improve(_Sequence.of(problem), order, max_passes, _Budget(time.monotonic() + time_limit))


def _nearest_nodes(cost: np.ndarray, count: int) -> np.ndarray:
    """(m, count): for each node the `count` other nodes cheapest to reach from it (ranked a chunk of
    rows at a time, so no second m x m array is made)."""
    m = len(cost)
    count = min(count, m - 1)
    nearest = np.empty((m, count), dtype=int)
    for first in range(0, m, _NEIGHBOUR_CHUNK):
        rows = np.arange(first, min(first + _NEIGHBOUR_CHUNK, m))
        block = np.array(cost[rows])
        block[np.arange(len(rows)), rows] = np.inf
        nearest[rows] = np.argpartition(block, count - 1, axis=1)[:, :count]
    return nearest


def _run_ends(runs: np.ndarray, order: np.ndarray) -> np.ndarray:
    """For each position of `order`, the last position of the run (equal labels in a row) it is in."""
    labels = runs[order]
    last = np.flatnonzero(np.append(labels[1:] != labels[:-1], True))
    return last[np.searchsorted(last, np.arange(len(order)))]


def _sweep(seq: _Sequence, order: np.ndarray, max_passes: int, budget: _Budget, tolerance: float) -> np.ndarray:
    """Or-opt sweeps for large sequences. The segment starting at each position (1-4 nodes, or the rest
    of its run) may move right after one of the NEIGHBOURS nodes it is cheapest to reach its first node
    from, or right before one of those cheapest to reach from its last node, wherever they are in the
    order: O(n·NEIGHBOURS) moves a pass instead of O(n²). The moves of _SWEEP_BATCH positions at a time
    are rated in one array pass and the best taken, until none of them lowers the cost."""
    n = len(order)
    successors, predecessors = seq.neighbours
    lengths = np.array(_SEGMENT_LENGTHS)
    for _ in range(max_passes):
        improved, stale, first = False, True, 0
        while first < n:
            if budget.exhausted():
                log.warning("local search stopped at its time limit")
                return order
            if stale:
                legs, cum, remaining = _order_sums(seq, order)
                position = np.empty(n, dtype=int)
                position[order] = np.arange(n)
                run_ends = _run_ends(seq.runs, order)
                stale = False
            a = np.arange(first, min(first + _SWEEP_BATCH, n))[:, None, None]  # (B, 1, 1)
            ends = np.minimum(np.concatenate((a[:, :, 0] + lengths - 1, run_ends[a[:, :, 0]]), axis=1),
                              n - 1)[:, :, None]  # (B, L, 1): the segment's last position
            after = np.broadcast_to(position[predecessors[order[a[:, :, 0]]]], ends.shape[:2] + (predecessors.shape[1],))
            before = position[successors[order[ends[:, :, 0]]]]  # (B, L, K)
            # X = [a..b] behind [b+1..c], c: a node X goes after, or the one before a node X goes before
            c = np.concatenate((after, before - 1), axis=2)
            valid = (c > ends) & (ends < n - 1)
            b = np.minimum(ends, n - 2)
            forward = np.where(valid, _block_swap_deltas(seq, order, legs, cum, remaining, np.minimum(a, b), b,
                                                         np.where(valid, c, b + 1)), np.inf)
            # X in front of [h..a-1], h: the position after a node X goes after, or a node X goes before
            h = np.concatenate((after + 1, before), axis=2)
            valid = h < a
            backward = np.where(valid, _block_swap_deltas(seq, order, legs, cum, remaining, np.where(valid, h, 0),
                                                          np.maximum(a - 1, 0), ends), np.inf)
            i = int(np.argmin(forward)), int(np.argmin(backward))
            if min(forward.flat[i[0]], backward.flat[i[1]]) >= -tolerance:
                first += _SWEEP_BATCH
                continue
            if forward.flat[i[0]] <= backward.flat[i[1]]:
                row, length, column = np.unravel_index(i[0], forward.shape)
                move = (int(a[row, 0, 0]), int(ends[row, length, 0]), int(c[row, length, column]))
            else:
                row, length, column = np.unravel_index(i[1], backward.shape)
                move = (int(h[row, length, column]), int(a[row, 0, 0]) - 1, int(ends[row, length, 0]))
            _apply(order, move)
            improved = stale = True
        if not improved:
            break
    return order


def _double_bridge(order: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A kick out of a local optimum: cut into A B C D and reorder as A C B D."""
    i, j, k = np.sort(rng.choice(np.arange(1, len(order)), size=3, replace=False))
    return np.concatenate((order[:i], order[j:k], order[i:j], order[k:]))


def _local_optimum(seq: _Sequence, seeds: Sequence[np.ndarray], budget: _Budget, thorough: bool = True
                   ) -> np.ndarray:
    """The best of the seeds and of Or-opt from each (if `thorough`, beyond FULL_SEARCH_LIMIT nodes from the
    MID_SEEDS best and beyond KICK_LIMIT from the LARGE_SEEDS best; not `thorough`, from the LARGE_SEEDS best
    beyond FULL_SEARCH_LIMIT); if `thorough`, up to KICK_LIMIT nodes, the best local optimum is then kicked
    (double bridge, fixed seed) and re-optimised KICKS times."""
    seeds = sorted(seeds, key=seq.objective)
    if seq.size <= FULL_SEARCH_LIMIT and thorough:
        starts = seeds
    elif seq.size <= KICK_LIMIT and thorough:
        starts = seeds[:MID_SEEDS]
    else:
        starts = seeds[:LARGE_SEEDS]
    improved = [_improve(seq, seed, LARGE_PASSES, budget) for seed in starts]
    best = min(improved + seeds, key=seq.objective)
    rng = np.random.default_rng(0)
    for _ in range(KICKS if thorough and 4 <= seq.size <= KICK_LIMIT else 0):
        if budget.exhausted():
            break
        candidate = _improve(seq, _double_bridge(best, rng), LARGE_PASSES, budget)
        if seq.objective(candidate) < seq.objective(best):
            best = candidate
    return best


def _greedy_seeds(seq: _Sequence) -> list[np.ndarray]:
    """The ratio and nearest orders of a sequence: the optimiser's own seeds."""
    return [_ratio_order(seq.entry, seq.cost, seq.mass), _greedy_order(seq.entry, seq.cost, _masked_argmin)]


def _solve(seq: _Sequence, budget: _Budget, seeds: Sequence[np.ndarray] = (), thorough: bool = True) -> np.ndarray:
    """A good order of one sequence: exact up to EXACT_LIMIT nodes; beyond, local search from `seeds`
    and its own ratio and nearest orders."""
    if seq.size <= EXACT_LIMIT:
        return _solve_exact([seq])[0]
    return _local_optimum(seq, [*_greedy_seeds(seq), *seeds], budget, thorough)


def _solve_parts(parts: Sequence[_Sequence], budget: _Budget,
                 current: Sequence[np.ndarray] | None = None) -> list[np.ndarray]:
    """Orders of a level's groups: the small ones exact, in batches; the others improved from `current`
    by local search or, without it, the better greedy seed (such a group is planned again in its context)."""
    small = [i for i, part in enumerate(parts) if part.size <= EXACT_LIMIT]
    orders = dict(zip(small, _solve_exact([parts[i] for i in small])))
    for i, part in enumerate(parts):
        if i not in orders:
            orders[i] = (_improve(part, current[i], LARGE_PASSES, budget) if current is not None
                         else min(_greedy_seeds(part), key=part.objective))
    return [orders[i] for i in range(len(parts))]


# --- the hierarchical plan: floors, then rooms, then places --------------------------------------------
def _groups(labels: np.ndarray) -> list[np.ndarray]:
    """The nodes of each label, in index order; the groups ordered by their first node."""
    _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
    rank = np.empty(len(first), dtype=int)
    rank[np.argsort(first)] = np.arange(len(first))
    keys = rank[inverse.reshape(-1)]
    return np.split(np.argsort(keys, kind="stable"), np.cumsum(np.bincount(keys))[:-1])


def _first_visits(labels: np.ndarray) -> np.ndarray:
    """The labels in the order a sequence of them first reaches each: a place order's room order."""
    _, first = np.unique(labels, return_index=True)
    return labels[np.sort(first)]


def _grouped(seq: _Sequence, blocks: Sequence[np.ndarray], runs: np.ndarray) -> _Sequence:
    """The sequence whose nodes are `blocks`, each a route over seq's nodes: entered at its first node,
    left from its last, and its own route's length paid on the way to the next block."""
    flat = np.concatenate(blocks)
    starts = np.cumsum([0] + [len(block) for block in blocks[:-1]])
    ends = np.append(starts[1:], len(flat)) - 1
    inner = np.append(seq.cost[flat[:-1], flat[1:]], 0.0)
    inner[ends] = 0.0  # the leg out of a block's last node is not the block's own
    lengths = np.add.reduceat(inner, starts)
    first, last = flat[starts], flat[ends]
    cost = lengths[:, None] + seq.cost[np.ix_(last, first)]
    np.fill_diagonal(cost, 0.0)
    return _Sequence(seq.entry[first], cost, np.add.reduceat(seq.mass[flat], starts), runs, seq.tail,
                     lengths + seq.exit[last], symmetric=False)


def _refine(seq: _Sequence, blocks: list[np.ndarray], budget: _Budget) -> list[np.ndarray]:
    """Plan each block's route again between its neighbours: entered from the last node before it, left to
    the first node after it, with the mass searched after it as tail. Every other block at a time, so each
    plan is optimal (exact up to EXACT_LIMIT nodes) given fixed neighbours and the whole never gets worse."""
    blocks = list(blocks)
    masses = np.array([seq.mass[block].sum() for block in blocks])
    after = seq.tail + np.maximum(masses.sum() - np.cumsum(masses), 0.0)  # searched after block k
    for _ in range(REFINE_ROUNDS):
        if budget.exhausted():
            break
        for parity in (0, 1):
            chosen = [k for k in range(parity, len(blocks), 2) if len(blocks[k]) > 1]
            parts = [seq.part(blocks[k], seq.cost[blocks[k - 1][-1], blocks[k]] if k > 0 else seq.entry[blocks[k]],
                              float(after[k]),
                              seq.cost[blocks[k], blocks[k + 1][0]] if k + 1 < len(blocks) else seq.exit[blocks[k]])
                     for k in chosen]
            orders = _solve_parts(parts, budget, [np.arange(len(blocks[k])) for k in chosen])
            for k, order in zip(chosen, orders):
                blocks[k] = blocks[k][order]
    return blocks


def _hierarchical(seq: _Sequence, levels: Sequence[np.ndarray], budget: _Budget,
                  seeds: Sequence[np.ndarray] = (), thorough: bool = True) -> np.ndarray:
    """An order of `seq` planned top-down: `levels[0]` groups its nodes (places into rooms), `levels[1]`
    labels the same nodes' next grouping (floors), and so on.

    Each group is first ordered on its own, as if searched first; the groups then become the nodes of a
    sequence one level up (a group's cost: its own route, then on to the next group's first node), which
    is planned the same way, seeded with the groups in the order each of `seeds` first visits them. Each
    group is then planned again between the groups before and after it, and the result and `seeds` seed
    the local search at this level (which also moves whole groups).
    """
    if not levels:
        return _solve(seq, budget, seeds, thorough)
    groups = _groups(levels[0])
    if len(groups) in (1, seq.size):
        return _hierarchical(seq, levels[1:], budget, seeds, thorough)
    outside = seq.tail + float(seq.mass.sum())
    parts = [seq.part(group, seq.entry[group], outside - float(seq.mass[group].sum()), np.zeros(len(group)))
             for group in groups]
    groups = [group[order] for group, order in zip(groups, _solve_parts(parts, budget))]
    group_of = np.empty(seq.size, dtype=int)
    for k, group in enumerate(groups):
        group_of[group] = k
    upper = [level[[group[0] for group in groups]] for level in levels[1:]]
    nodes = _grouped(seq, groups, upper[0] if upper else np.arange(len(groups)))
    group_order = _hierarchical(nodes, upper, budget, [_first_visits(group_of[seed]) for seed in seeds],
                                thorough=False)
    blocks = _refine(seq, [groups[k] for k in group_order], budget)
    return _local_optimum(seq, [np.concatenate(blocks), *seeds], budget, thorough)


def _levels(problem: SearchProblem) -> list[np.ndarray]:
    """The groupings of the hierarchical plan: places into rooms, and into floors."""
    floors = problem.floors if problem.floors is not None else np.zeros(problem.size, dtype=int)
    return [_labels(problem.rooms), _labels(floors.tolist())]


def optimal_order(problem: SearchProblem, time_limit: float = 600.0,
                  cancelled: Callable[[], bool] | None = None) -> np.ndarray:
    """The order of least expected travel cost.

    Exact (subset DP) up to EXACT_LIMIT places. Beyond, a hierarchical plan (`_hierarchical`): each room's
    places in their best order (exact), then the rooms of each floor, then the floors, each level a sequence
    whose nodes are the groups below; then back down, every room (floor) planned again between its
    neighbours. At every level the plan, and every other strategy's order (with the belief-per-cost ratio
    order) as that level sees it, seed an Or-opt local search on the exact objective: up to
    FULL_SEARCH_LIMIT nodes from every seed by best moves, beyond from the best seed by sweeps over nearby
    spots (at the top, up to KICK_LIMIT places, from the MID_SEEDS best), where the best local optimum is
    then kicked (double bridge, fixed seed) and re-optimised KICKS times. Every seed is itself a candidate,
    so the result is never worse in expectation than paper-eu, greedy-eu, most-probable or nearest. The work is bounded by counts, not by
    the clock, so the order is reproducible; `time_limit` is only a safety net (logged when it cuts the
    search short). `cancelled` is asked now and then; once it says yes, PlanningCancelled is raised.
    """
    if problem.size <= EXACT_LIMIT:
        return exact_optimal_order(problem)
    budget = _Budget(time.monotonic() + time_limit, cancelled)
    seeds = []
    for build in (ratio_order, paper_eu_order, greedy_eu_order, most_probable_order, nearest_order):
        budget.exhausted()  # raises if cancelled
        seeds.append(build(problem))
    best = _hierarchical(_Sequence.of(problem), _levels(problem), budget, seeds)
    if budget.exhausted():
        log.warning("the optimal planner stopped at its time limit (%.0f s)", time_limit)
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


def plan(strategy: str, problem: SearchProblem, cancelled: Callable[[], bool] | None = None) -> Route:
    """Plan a strategy's route on a problem (the oracle's is the start cost of every place).

    `cancelled` lets a caller that planned in the background withdraw the plan: the optimal planner asks
    it as it goes, and every planner once it is done; PlanningCancelled says it said yes."""
    if strategy == ORACLE:
        return Route(strategy, None, problem.start_cost.copy(), np.ones(problem.size, dtype=int),
                     oracle_expected_cost(problem))
    try:
        build = ORDERS[strategy]
    except KeyError:
        raise UnknownStrategyError(strategy) from None
    order = optimal_order(problem, cancelled=cancelled) if build is optimal_order else build(problem)
    if cancelled is not None and cancelled():
        raise PlanningCancelled(f"the {strategy} plan was cancelled")
    return route_of(strategy, problem, order)


def route_of(strategy: str, problem: SearchProblem, order: np.ndarray) -> Route:
    """The route that visits the problem's places in `order` (every place once), named `strategy`."""
    cumulative = np.empty(problem.size)
    cumulative[order] = order_costs(problem, order)
    visits = np.empty(problem.size, dtype=int)
    visits[order] = np.arange(1, problem.size + 1)
    return Route(strategy, order, cumulative, visits, expected_cost(problem, order))
