"""Search strategies on small hand-made problems where the right order is known, and the optimum
against brute force."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from knowledge import search_strategies as ss
from knowledge.search_strategies import ProblemError, SearchProblem


def planar_problem(points: list[tuple[float, float]], belief: list[float], start=(0.0, 0.0),
                   room_probability: list[float] | None = None, rooms: list[str] | None = None) -> SearchProblem:
    """Places at planar points, Euclidean travel, the belief also standing for room probabilities."""
    pts = np.array(points, dtype=float)
    cost = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    start_cost = np.linalg.norm(pts - np.array(start), axis=1)
    belief_array = np.array(belief, dtype=float) / sum(belief)
    room_prob = np.array(room_probability if room_probability is not None else belief, dtype=float)
    names = tuple(f"p{i}" for i in range(len(points)))
    return SearchProblem(names, start_cost, cost, belief_array, room_prob,
                         tuple(rooms) if rooms is not None else names)


def two_floor_problem() -> SearchProblem:
    """Two floors 40 m apart by elevator, two places each, probabilities interleaved across floors;
    every place is more than 10 m away, where the paper's utility is flat."""
    floor = [0, 1, 0, 1]
    x = np.array([20.0, 21.0, 22.0, 23.0])
    cost = np.abs(x[:, None] - x[None]) + 40.0 * (np.array(floor)[:, None] != np.array(floor)[None])
    start_cost = x.copy() + 40.0 * np.array(floor)
    belief = np.array([0.26, 0.25, 0.245, 0.245])
    return SearchProblem(("a1", "b1", "a2", "b2"), start_cost, cost, belief, belief, ("A", "B", "A2", "B2"))


def random_problem(n: int, seed: int, rooms_of: int = 3) -> SearchProblem:
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0.0, 30.0, (n, 2))
    belief = rng.dirichlet(np.full(n, 0.7))
    return planar_problem([tuple(p) for p in pts], belief.tolist(), start=tuple(rng.uniform(0, 30, 2)),
                          rooms=[f"room{i // rooms_of}" for i in range(n)])


def test_expected_cost_is_the_belief_weighted_cumulative_cost():
    problem = planar_problem([(1, 0), (3, 0), (3, 4)], [0.5, 0.3, 0.2])
    # 0 -> p0 (1) -> p1 (2) -> p2 (4): cumulative 1, 3, 7
    assert ss.expected_cost(problem, np.array([0, 1, 2])) == pytest.approx(0.5 * 1 + 0.3 * 3 + 0.2 * 7)
    with pytest.raises(ProblemError, match="exactly once"):
        ss.expected_cost(problem, np.array([0, 0, 1]))


def test_near_low_probability_places_before_a_far_likely_one():
    """Two 10 % places on the way and an 80 % place far off: searching the near ones first costs
    little (E = 8.3) against going far first (E ≥ 11.7), but the paper's EU goes far first."""
    problem = planar_problem([(1, 0), (2, 0), (10, 0)], [0.1, 0.1, 0.8])
    assert ss.optimal_order(problem).tolist() == [0, 1, 2]
    assert ss.expected_cost(problem, ss.optimal_order(problem)) == pytest.approx(8.3)
    assert ss.nearest_order(problem).tolist() == [0, 1, 2]
    assert ss.paper_eu_order(problem)[0] == 2
    assert ss.most_probable_order(problem)[0] == 2


def test_flat_utility_makes_the_paper_hop_between_floors():
    problem = two_floor_problem()
    paper = ss.paper_eu_order(problem).tolist()
    optimal = ss.optimal_order(problem).tolist()
    floors = {0: 0, 1: 1, 2: 0, 3: 1}
    hops = lambda order: sum(floors[a] != floors[b] for a, b in zip(order, order[1:]))  # noqa: E731
    assert paper == [0, 1, 2, 3] and hops(paper) == 3
    assert hops(optimal) == 1
    assert ss.expected_cost(problem, optimal) < ss.expected_cost(problem, paper) - 10.0


def test_greedy_eu_recomputes_from_the_new_pose_where_paper_eu_does_not():
    """From the start A, B, C rank in that order; standing at A, C is 0.5 m away and B 2.2 m."""
    problem = planar_problem([(1, 0), (-1.2, 0), (1.5, 0)], [0.4, 0.35, 0.25])
    assert ss.paper_eu_order(problem).tolist() == [0, 1, 2]
    assert ss.greedy_eu_order(problem).tolist() == [0, 2, 1]


def test_most_probable_takes_the_best_room_type_nearest_instance_first():
    problem = planar_problem([(5, 0), (2, 0), (1, 0)], [0.4, 0.4, 0.2], room_probability=[0.5, 0.5, 0.2])
    assert ss.most_probable_order(problem).tolist() == [1, 0, 2]


@pytest.mark.parametrize("seed", range(6))
def test_exact_optimum_matches_brute_force(seed: int):
    problem = random_problem(7, seed)
    brute = min(ss.expected_cost(problem, np.array(order)) for order in itertools.permutations(range(7)))
    assert ss.expected_cost(problem, ss.exact_optimal_order(problem)) == pytest.approx(brute, rel=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_local_search_reaches_a_local_optimum_no_worse_than_its_seed(seed: int):
    problem = random_problem(12, seed)
    for build in (ss.ratio_order, ss.paper_eu_order, ss.nearest_order):
        start = build(problem)
        improved = ss.improve_order(problem, start)
        assert sorted(improved.tolist()) == list(range(12))
        assert ss.expected_cost(problem, improved) <= ss.expected_cost(problem, start) + 1e-12
    exact = ss.expected_cost(problem, ss.exact_optimal_order(problem))
    approx = ss.expected_cost(problem, ss.improve_order(problem, ss.ratio_order(problem)))
    assert approx <= 1.10 * exact  # Or-opt from the ratio order lands close to the optimum


def test_large_problems_use_the_approximation_and_beat_every_other_order():
    problem = random_problem(ss.EXACT_LIMIT + 25, seed=4)
    optimal = ss.expected_cost(problem, ss.optimal_order(problem, time_limit=20))
    for name, build in ss.ORDERS.items():
        assert optimal <= ss.expected_cost(problem, build(problem)) + 1e-9, name
    assert optimal >= ss.oracle_expected_cost(problem)


def test_plan_gives_cost_and_visits_until_found_for_any_true_place():
    problem = planar_problem([(1, 0), (3, 0), (3, 4)], [0.5, 0.3, 0.2])
    route = ss.plan("nearest", problem)
    costs, visits = route.search(np.array([2, 0, 1]))
    assert costs.tolist() == pytest.approx([7.0, 1.0, 3.0])
    assert visits.tolist() == [3, 1, 2]
    oracle = ss.plan("oracle", problem)
    costs, visits = oracle.search(np.array([2, 0, 1]))
    assert costs.tolist() == pytest.approx([5.0, 1.0, 3.0]) and visits.tolist() == [1, 1, 1]
    assert oracle.expected_cost <= route.expected_cost
    with pytest.raises(ss.UnknownStrategyError, match="unknown strategy 'fastest'"):
        ss.plan("fastest", problem)


def test_malformed_problems_are_refused():
    with pytest.raises(ProblemError, match="belief must be a distribution"):
        SearchProblem(("a",), np.zeros(1), np.zeros((1, 1)), np.array([0.5]), np.ones(1), ("r",))
    with pytest.raises(ProblemError, match="cost has shape"):
        SearchProblem(("a", "b"), np.zeros(2), np.zeros((2, 3)), np.array([0.5, 0.5]), np.ones(2), ("r", "r"))
    with pytest.raises(ProblemError, match="floors has shape"):
        SearchProblem(("a", "b"), np.zeros(2), np.zeros((2, 2)), np.array([0.5, 0.5]), np.ones(2), ("r", "r"),
                      np.array([1, 2, 3]))


# --- the hierarchical planner and its parts ---------------------------------------------------------
def floors_problem(floors: int, rooms: int, places: int = 4, seed: int = 0) -> SearchProblem:
    """A building in the generated buildings' shape: per floor a row of rooms along a corridor, `places`
    places round a table in each, an elevator at the west end (3 m per storey); beliefs per room."""
    rng = np.random.default_rng(seed)
    offsets = np.array([(-0.8, 0.0), (0.8, 0.0), (0.0, -0.6), (0.0, 0.6)])[:places]
    xy = np.array([(6.0 * r + 3.0 + dx, 2.5 + dy) for _ in range(floors) for r in range(rooms) for dx, dy in offsets])
    floor = np.repeat(np.arange(floors), rooms * places)
    flat = np.linalg.norm(xy[:, None] - xy[None], axis=2)
    to_lift = np.linalg.norm(xy, axis=1)
    cost = np.where(floor[:, None] == floor[None], flat,
                    to_lift[:, None] + 3.0 * np.abs(floor[:, None] - floor[None]) + to_lift[None])
    start_cost = cost[0].copy()
    room_p = rng.choice([0.02, 0.05, 0.3], size=floors * rooms)
    room_probability = np.repeat(room_p, places)
    belief = room_probability / room_probability.sum()
    names = tuple(f"f{f}-r{r}-p{k}" for f in range(floors) for r in range(rooms) for k in range(places))
    return SearchProblem(names, start_cost, cost, belief, room_probability,
                         tuple(name.rsplit("-", 1)[0] for name in names), floor)


def random_sequence(m: int, seed: int) -> ss._Sequence:
    """A sub-problem as the hierarchical planner makes one: asymmetric costs, mass searched after it
    (tail) reached from its last node (exit)."""
    rng = np.random.default_rng(seed)
    return ss._Sequence(rng.uniform(1, 10, m), rng.uniform(0.5, 10, (m, m)), rng.dirichlet(np.ones(m)) * 0.4,
                        np.arange(m), 0.6, rng.uniform(1, 10, m), symmetric=False)


@pytest.mark.parametrize("seed", range(4))
def test_exact_plan_between_neighbours_matches_brute_force(seed: int):
    """The subset DP with what comes after a room (its tail mass, reached from the room's last place)."""
    seq = random_sequence(6, seed)
    brute = min(seq.objective(np.array(order)) for order in itertools.permutations(range(6)))
    assert seq.objective(ss._solve_exact([seq])[0]) == pytest.approx(brute, rel=1e-12)


def test_exact_optimum_at_seventeen_places_is_a_whole_order():
    problem = random_problem(17, seed=5)
    order = ss.exact_optimal_order(problem)
    assert sorted(order.tolist()) == list(range(17))
    assert ss.expected_cost(problem, order) <= ss.expected_cost(problem, ss.improve_order(problem, ss.ratio_order(problem)))


@pytest.mark.parametrize("seed", range(3))
def test_move_deltas_are_the_change_in_expected_cost(seed: int):
    """The local search's O(1) deltas, with tail and exit, against recomputing the objective."""
    seq = random_sequence(9, seed)
    order = np.random.default_rng(seed).permutation(9)
    legs, cum, remaining = ss._order_sums(seq, order)
    for a, b, c in itertools.combinations(range(9), 3):
        moved = order.copy()
        ss._apply(moved, (a, b, c))
        delta = float(ss._block_swap_deltas(seq, order, legs, cum, remaining, a, b, c))
        assert delta == pytest.approx(seq.objective(moved) - seq.objective(order), abs=1e-9)


def test_a_sequence_of_rooms_costs_what_its_places_do():
    """Ordering rooms as nodes (own route, then on to the next room) changes the expected cost exactly as
    ordering their places does."""
    problem = floors_problem(2, 3)
    seq = ss._Sequence.of(problem)
    groups = ss._groups(ss._labels(problem.rooms))
    rooms = ss._grouped(seq, groups, np.zeros(len(groups), dtype=int))
    orders = [np.random.default_rng(k).permutation(len(groups)) for k in range(5)]
    gaps = {round(seq.objective(np.concatenate([groups[g] for g in order])) - rooms.objective(order), 9)
            for order in orders}
    assert len(gaps) == 1


def test_large_multi_floor_problems_are_planned_by_the_hierarchy_better_than_flat_local_search():
    problem = floors_problem(3, 9)
    assert problem.size > ss.FULL_SEARCH_LIMIT
    optimal = ss.optimal_order(problem)
    cost = ss.expected_cost(problem, optimal)
    seeds = {name: build(problem) for name, build in ss.ORDERS.items() if name != "optimal"}
    assert all(cost <= ss.expected_cost(problem, order) + 1e-9 for order in seeds.values())
    flat = min(ss.expected_cost(problem, ss.improve_order(problem, order)) for order in seeds.values())
    assert cost < flat
    np.testing.assert_array_equal(optimal, ss.optimal_order(problem))  # the same input, the same order


def test_a_cancelled_plan_stops():
    problem = random_problem(ss.EXACT_LIMIT + 5, seed=1)
    with pytest.raises(ss.PlanningCancelled):
        ss.optimal_order(problem, cancelled=lambda: True)
    asked = iter([False] * 3 + [True] * 1000)
    with pytest.raises(ss.PlanningCancelled):
        ss.plan("optimal", problem, cancelled=lambda: next(asked))
    with pytest.raises(ss.PlanningCancelled):
        ss.plan("nearest", problem, cancelled=lambda: True)
    assert ss.plan("nearest", problem, cancelled=lambda: False).order is not None


@pytest.mark.shared_data
def test_the_optimal_order_on_eng2_is_no_worse_than_the_flat_search_it_replaced(eng2_map_path, omics_2011_path):
    """eng2 for a cup from the paper's start: 112 candidate places, between FULL_SEARCH_LIMIT and KICK_LIMIT.
    The flat planner before the hierarchical one improved the two best strategy orders there; the hierarchical
    plan alone ended at 128.9 where that search reaches 127.5, so the top level improves those two as well."""
    from knowledge.evaluation import Evaluator, map_candidates
    from knowledge.path_cost import RobotLocation
    from knowledge.predicates import KnowledgeBase

    kb = KnowledgeBase.load(eng2_map_path, omics_2011_path)
    problem = Evaluator.build(kb, "Cup", RobotLocation(7, 5.94, 7.34), map_candidates(kb)).problem
    assert ss.FULL_SEARCH_LIMIT < problem.size <= ss.KICK_LIMIT

    def cost(order: np.ndarray) -> float:
        return ss.expected_cost(problem, order)

    seeds = sorted((build(problem) for build in (ss.ratio_order, ss.paper_eu_order, ss.greedy_eu_order,
                                                  ss.most_probable_order, ss.nearest_order)), key=cost)
    flat = min(cost(ss.improve_order(problem, seed, max_passes=ss.LARGE_PASSES)) for seed in seeds[:2])
    assert cost(ss.optimal_order(problem)) <= flat + 1e-9
