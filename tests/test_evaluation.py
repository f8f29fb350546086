"""The evaluation harness on a small hand-made building: beliefs, truths, seeded trials, learning."""
from __future__ import annotations

import math

import numpy as np
import pytest

from knowledge import evaluation as ev
from knowledge.building_model import LearningParameters
from knowledge.commonsense import LidstoneModel
from knowledge.experience import ExperienceStore
from knowledge.location_model import LocationModel
from knowledge.model import Elevator, Level, MapContents, Place, Pose, Room, Size
from knowledge.moving_world import HOUR, MovingWorld
from knowledge.path_cost import RobotLocation
from knowledge.predicates import KnowledgeBase
from knowledge.semantic_map import SemanticMap, TypeHierarchy
from knowledge.terms import TermTable

STOREY = 3.0
# Commonsense says cups are in kitchens (6 tuples) more than offices (2); sandwiches fill the table.
COUNTS = {("Cup", "Kitchen"): 6, ("Cup", "OfficeRoom"): 2, ("Sandwich", "Kitchen"): 4,
          ("Sandwich", "OfficeRoom"): 1, ("Book", "OfficeRoom"): 5}


def office_building(rooms_without_places: tuple[Room, ...] = ()) -> SemanticMap:
    """Two floors; each: a kitchen with 2 places, two offices with 2 places each, a hallway with 1."""
    contents = MapContents(name="office-building", rooms=list(rooms_without_places))
    for floor in (1, 2):
        z, level = (floor - 1) * STOREY, f"L{floor}"
        contents.levels.append(Level(level, floor, Pose(15, 5, z), Size(30, 10, STOREY)))
        contents.elevators.append(Elevator(f"E{floor}", level, "S", Pose(0, 0, z), Size(2, 2, STOREY)))
        for name, kind, x in ((f"Kitchen{floor}", "Kitchen", 5.0), (f"OfficeA{floor}", "OfficeRoom", 15.0),
                              (f"OfficeB{floor}", "OfficeRoom", 25.0), (f"Hall{floor}", "Hallway", 10.0)):
            contents.rooms.append(Room(name, (kind,), None, level, Pose(x, 5, z), Size(5, 5, STOREY)))
            for k in range(1 if kind == "Hallway" else 2):
                contents.places.append(Place(f"{name}-p{k}", name, level, Pose(x + 2 * k, 5, z)))
    return SemanticMap(contents, TypeHierarchy({}))


def knowledge_base(tmp_path=None, prior: str = "uniform", rooms_without_places: tuple[Room, ...] = (),
                   learning: LearningParameters = LearningParameters()) -> KnowledgeBase:
    commonsense = LidstoneModel(COUNTS)
    sources = {"commonsense": commonsense}
    experience = None
    if tmp_path is not None:
        from knowledge.commonsense import LocationTuple

        tuples = [LocationTuple(x, rho) for (x, rho), c in COUNTS.items() for _ in range(c)]
        experience = ExperienceStore(tmp_path / "experience.sqlite", tuples)
        sources["experience"] = experience
    semantic_map = office_building(rooms_without_places)
    return KnowledgeBase(semantic_map, LocationModel(sources, None, prior, semantic_map.hierarchy),
                         terms=TermTable({"mug": "Cup"}), experience=experience, learning=learning)


@pytest.fixture
def evaluator() -> ev.Evaluator:
    return ev.Evaluator.build(knowledge_base(), "mug", RobotLocation(1, 0.0, 0.0))


def test_belief_splits_each_rooms_probability_over_its_places(evaluator: ev.Evaluator):
    problem = evaluator.problem
    names = list(problem.places)
    belief = dict(zip(names, problem.belief))
    assert sum(belief.values()) == pytest.approx(1.0)
    # the kitchen's two places share one room's probability; the hallway has no model type
    assert belief["Kitchen1-p0"] == pytest.approx(belief["Kitchen1-p1"])
    assert belief["Hall1-p0"] == 0.0
    kitchen = problem.room_probability[names.index("Kitchen1-p0")]
    office = problem.room_probability[names.index("OfficeA1-p0")]
    assert kitchen > office > 0
    assert belief["Kitchen1-p0"] / belief["OfficeA1-p0"] == pytest.approx(kitchen / office)
    # travel across floors goes through the elevator at the origin and rides one storey
    assert problem.cost[names.index("Kitchen1-p0"), names.index("Kitchen2-p0")] == pytest.approx(5 * math.sqrt(2) * 2 + 3)


def test_a_room_without_places_is_searched_from_its_centre():
    kb = knowledge_base(rooms_without_places=(Room("OfficeC1", ("OfficeRoom",), None, "L1", Pose(20, 12, 0),
                                                   Size(4, 4, STOREY)),))
    evaluator = ev.Evaluator.build(kb, "Cup", RobotLocation(1, 20.0, 5.0))
    names = list(evaluator.problem.places)
    assert names[-1] == "OfficeC1" and evaluator.candidates.rooms[-1] == "OfficeC1"
    assert evaluator.problem.start_cost[-1] == pytest.approx(7.0)
    belief = evaluator.problem.belief
    # a whole office's share, as much as both places of OfficeA1 together
    assert belief[-1] == pytest.approx(belief[names.index("OfficeA1-p0")] * 2)


def test_default_truth_is_deterministic_and_differs_from_the_belief(evaluator: ev.Evaluator):
    truth = ev.default_truth(evaluator)
    assert truth.sum() == pytest.approx(1.0)
    np.testing.assert_array_equal(truth, ev.default_truth(evaluator))
    assert np.abs(truth - evaluator.problem.belief).sum() > 0.1
    names = list(evaluator.problem.places)
    assert truth[names.index("Hall1-p0")] > 0  # objects turn up in rooms the model cannot type


def test_truth_files_weigh_places_and_rooms(evaluator: ev.Evaluator, tmp_path):
    yaml_file = tmp_path / "truth.yaml"
    yaml_file.write_text("OfficeB2: 3\nKitchen1-p0: 1\n")
    truth = ev.load_truth(yaml_file, evaluator)
    names = list(evaluator.problem.places)
    assert truth[names.index("OfficeB2-p0")] == pytest.approx(0.375)
    assert truth[names.index("OfficeB2-p1")] == pytest.approx(0.375)
    assert truth[names.index("Kitchen1-p0")] == pytest.approx(0.25)
    csv_file = tmp_path / "truth.csv"
    csv_file.write_text("name,weight\nHall2,1\n")
    assert ev.load_truth(csv_file, evaluator)[names.index("Hall2-p0")] == pytest.approx(1.0)
    np.testing.assert_array_equal(ev.resolve_truth("belief", evaluator), evaluator.problem.belief)


@pytest.mark.parametrize("text, suffix, message", [
    ("Kitchen1: 1\nAttic9: 2\n", ".yaml", r"truth.yaml:2: 'Attic9' is no reachable place or room"),
    ("Kitchen1: -1\n", ".yaml", r"truth.yaml:1: weight of 'Kitchen1' must be finite and non-negative"),
    ("name,weight\nKitchen1,lots\n", ".csv", r"truth.csv:2: weight of 'Kitchen1' is not a number"),
    ("Kitchen1: 0\n", ".yaml", r"truth.yaml: the weights of the candidate places sum to zero"),
    ("- Kitchen1\n", ".yaml", r"truth.yaml: expected a mapping"),
])
def test_bad_truth_files_name_the_file_line_and_term(evaluator: ev.Evaluator, tmp_path, text, suffix, message):
    path = tmp_path / f"truth{suffix}"
    path.write_text(text)
    with pytest.raises(ev.TruthFormatError, match=message):
        ev.load_truth(path, evaluator)


def test_draws_depend_only_on_seed_and_trial_index():
    truth = np.array([0.1, 0.2, 0.3, 0.4])
    whole = ev.draw_places(truth, 0, 100, seed=7)
    np.testing.assert_array_equal(whole[40:], ev.draw_places(truth, 40, 60, seed=7))
    assert not np.array_equal(whole, ev.draw_places(truth, 0, 100, seed=8))
    frequencies = np.bincount(ev.draw_places(truth, 0, 20000, seed=1), minlength=4) / 20000
    np.testing.assert_allclose(frequencies, truth, atol=0.015)


def test_figures_are_reproducible_and_independent_of_worker_count(evaluator: ev.Evaluator, monkeypatch):
    monkeypatch.setattr(ev, "TRIALS_PER_CHUNK", 150)
    truth = ev.default_truth(evaluator)
    strategies = ["nearest", "paper-eu", "optimal", "oracle"]
    serial = ev.evaluate(evaluator, truth, strategies, 600, seed=3, workers=1)
    parallel = ev.evaluate(evaluator, truth, strategies, 600, seed=3, workers=2)
    assert serial.results == parallel.results
    np.testing.assert_array_equal(serial.outcomes.truth_places, parallel.outcomes.truth_places)
    other = ev.evaluate(evaluator, truth, strategies, 600, seed=4, workers=1)
    assert other.results != serial.results


def test_sampled_costs_agree_with_the_exact_expectation_when_truth_is_belief(evaluator: ev.Evaluator):
    result = ev.evaluate(evaluator, evaluator.problem.belief, ["nearest", "paper-eu", "greedy-eu", "optimal"],
                         4000, seed=0)
    by_name = {r.strategy: r for r in result.results}
    for name, r in by_name.items():
        costs = result.outcomes.costs[name]
        standard_error = costs.std() / math.sqrt(len(costs))
        assert abs(r.mean_cost - r.expected_cost) < 4 * standard_error, name
    assert all(by_name["optimal"].expected_cost <= r.expected_cost + 1e-9 for r in by_name.values())
    assert "oracle" not in by_name  # run as the reference, reported only when asked for
    assert all(r.ratio_to_oracle >= 1.0 for r in by_name.values())
    assert all(0.0 <= r.success_rate <= 1.0 for r in by_name.values())


def test_oracle_visits_one_place_and_succeeds_within_any_budget_above_its_cost(evaluator: ev.Evaluator):
    result = ev.evaluate(evaluator, ev.default_truth(evaluator), ["oracle", "nearest"], 500, seed=2,
                         budget=1e9)
    oracle = result.results[0]
    assert oracle.mean_visits == 1.0 and oracle.ratio_to_oracle == 1.0 and oracle.success_rate == 1.0


def test_learning_finds_the_one_room_commonsense_ranks_low_and_a_second_run_continues(tmp_path):
    """The truth: the cup is always in OfficeB2, upstairs at the far end; commonsense says kitchens first,
    and no room-type model can single out one office among four. Learning this building's rooms can."""
    kb = knowledge_base(tmp_path)
    evaluator = ev.Evaluator.build(kb, "Cup", RobotLocation(1, 0.0, 0.0))
    truth_file = tmp_path / "truth.yaml"
    truth_file.write_text("OfficeB2: 1\n")
    truth = ev.load_truth(truth_file, evaluator)
    points = list(ev.learning_curve(evaluator, truth, 20, seed=0))
    assert [p.trial for p in points] == list(range(21))
    assert points[0].regret["optimal"] > 1.5
    assert points[-1].regret["optimal"] < 1.2
    assert points[-1].regret["optimal"] < points[-1].regret["nearest"]
    kb.experience.close()

    resumed = ev.Evaluator.build(knowledge_base(tmp_path), "Cup", RobotLocation(1, 0.0, 0.0))
    second = list(ev.learning_curve(resumed, truth, 2, seed=0))
    assert [p.trial for p in second] == [20, 21, 22]
    assert second[0].true_expected_costs == points[-1].true_expected_costs


def test_room_types_alone_cannot_learn_which_office(tmp_path):
    """The same missions with the room level switched off (its prior weight so large that sightings never
    move it): the room-type model learns offices over kitchens, but all four offices alike."""
    kb = knowledge_base(tmp_path, learning=LearningParameters(room_prior=1e12))
    evaluator = ev.Evaluator.build(kb, "Cup", RobotLocation(1, 0.0, 0.0))
    truth_file = tmp_path / "truth.yaml"
    truth_file.write_text("OfficeB2: 1\n")
    points = list(ev.learning_curve(evaluator, ev.load_truth(truth_file, evaluator), 20, seed=0))
    assert points[-1].regret["optimal"] > 1.5


def test_strategies_on_the_hand_made_building_take_the_orders_one_expects(evaluator: ev.Evaluator):
    """Start at the elevator of floor 1; every place is on the line y = 5, kitchens nearest."""
    from knowledge.search_strategies import plan

    names = evaluator.problem.places
    route = lambda name: [names[i] for i in plan(name, evaluator.problem).order]  # noqa: E731
    assert route("nearest")[:7] == ["Kitchen1-p0", "Kitchen1-p1", "Hall1-p0", "OfficeA1-p0", "OfficeA1-p1",
                                    "OfficeB1-p0", "OfficeB1-p1"]
    # commonsense: cups are in kitchens; both kitchens first, the one upstairs (one storey, 3 m) included
    assert set(route("most-probable")[:4]) == {"Kitchen1-p0", "Kitchen1-p1", "Kitchen2-p0", "Kitchen2-p1"}
    assert set(route("paper-eu")[:4]) == {"Kitchen1-p0", "Kitchen1-p1", "Kitchen2-p0", "Kitchen2-p1"}
    costs = {name: plan(name, evaluator.problem).expected_cost for name in ("nearest", "most-probable", "paper-eu",
                                                                            "greedy-eu", "optimal")}
    assert costs["optimal"] == min(costs.values())


def test_the_problem_knows_each_places_floor_for_the_hierarchical_planner(evaluator: ev.Evaluator):
    floors = dict(zip(evaluator.problem.places, evaluator.problem.floors.tolist()))
    assert floors["Kitchen1-p0"] == 1 and floors["OfficeB2-p1"] == 2


def test_costs_are_computed_only_for_the_places_kept():
    kb = knowledge_base()
    everything = ev.map_candidates(kb)
    keep = np.array(["2" in name for name in everything.names])
    kept = everything.subset(keep)
    assert "cost" not in kept.__dict__  # nothing computed yet: a belief needs no costs
    np.testing.assert_array_equal(kept.cost, everything.cost[np.ix_(keep, keep)])


def test_the_log_of_an_eu_search_shows_the_beliefs_a_plan_would_use():
    kb = knowledge_base()
    places = ["Kitchen1-p0", "Kitchen1-p1", "OfficeA2-p0", "Hall1-p0"]
    visits, _ = ev.plan_visits(kb, "Cup", RobotLocation(1, 0.0, 0.0), "nearest", places)
    beliefs = ev.visit_beliefs(kb, "Cup", places)
    assert beliefs == pytest.approx({visit.place: visit.belief for visit in visits})
    assert sum(beliefs.values()) == pytest.approx(1.0) and beliefs["Hall1-p0"] == 0.0


def test_the_unified_belief_and_try_in_order_are_todays_optimal_order_when_no_object_is_known(tmp_path):
    """Fresh objects every mission (nothing moves, none is known): both give the optimal order's figures exactly,
    whichever of them searches the missions."""
    truth_file = tmp_path / "truth.yaml"
    truth_file.write_text("OfficeB2: 1\nKitchen1: 1\n")
    runs = {}
    for first in ("optimal", ev.UNIFIED):
        directory = tmp_path / first
        directory.mkdir()
        evaluator = ev.Evaluator.build(knowledge_base(directory), "Cup", RobotLocation(1, 0.0, 0.0))
        strategies = ("optimal", "paper-eu", "nearest") if first == "optimal" else (ev.UNIFIED, ev.TRY_IN_ORDER,
                                                                                     "optimal", "nearest")
        runs[first] = list(ev.learning_curve(evaluator, ev.load_truth(truth_file, evaluator), 12, seed=0,
                                             strategies=strategies))
    for today, unified in zip(runs["optimal"], runs[ev.UNIFIED]):
        assert today.truth_place == unified.truth_place and today.truth_optimal_cost == unified.truth_optimal_cost
        for name in (ev.UNIFIED, ev.TRY_IN_ORDER, "optimal"):
            assert unified.true_expected_costs[name] == today.true_expected_costs["optimal"]
            assert unified.costs[name] == today.costs["optimal"]
        assert unified.regret["nearest"] == today.regret["nearest"] and unified.target is None


def test_in_a_moving_world_the_unified_belief_beats_trusting_the_last_sighting(tmp_path):
    """Cups moved every 3 hours on average, a mission every 2: try-in-order walks to where it last saw the cup it
    is asked for, the unified belief only when that is worth it; a second run continues the world."""
    kb = knowledge_base(tmp_path)
    evaluator = ev.Evaluator.build(kb, "Cup", RobotLocation(1, 0.0, 0.0))
    truth = ev.default_truth(evaluator)
    world = MovingWorld(truth, 1 / (3 * HOUR), objects=2, seed=0)
    points = list(ev.learning_curve(evaluator, truth, 30, 0, ev.MOVING_STRATEGIES, world=world))
    assert {p.target for p in points} == {"moving-cup-1", "moving-cup-2"}
    assert points[0].still_there is None and any(p.still_there is not None and p.still_there < 0.5 for p in points)
    assert len({round(p.truth_optimal_cost, 6) for p in points}) > 10  # the truth is each moment's
    later = points[11:]
    regret = {name: sum(p.true_expected_costs[name] for p in later) / sum(p.truth_optimal_cost for p in later)
              for name in ev.MOVING_STRATEGIES}
    assert regret[ev.UNIFIED] < regret[ev.TRY_IN_ORDER] and regret[ev.UNIFIED] < regret["nearest"]
    kb.experience.close()

    resumed = ev.Evaluator.build(knowledge_base(tmp_path), "Cup", RobotLocation(1, 0.0, 0.0))
    second = list(ev.learning_curve(resumed, truth, 2, 0, ev.MOVING_STRATEGIES, world=MovingWorld(
        truth, 1 / (3 * HOUR), objects=2, seed=0)))
    assert second[0].trial == 30 and second[0].true_expected_costs == points[-1].true_expected_costs
    assert second[0].truth_optimal_cost == points[-1].truth_optimal_cost


def test_a_moving_world_holds_the_buildings_only_objects_of_the_class(tmp_path):
    """The map's own known cup is no object of the moving world: it is forgotten, not believed in."""
    from knowledge.model import ObjectInstance

    kb = knowledge_base(tmp_path)
    kb.map.add_object(ObjectInstance("old-cup", ("Cup",), Size(0.09, 0.09, 0.11)))
    kb.map.record_observation("old-cup", Pose(5.0, 5.0, 0.0), 0.0)
    kb.map.add_object(ObjectInstance("book", ("Book",), Size(0.2, 0.1, 0.03)))
    evaluator = ev.Evaluator.build(kb, "Cup", RobotLocation(1, 0.0, 0.0))
    assert [s.instance for s in kb.instance_sightings()] == ["old-cup"]
    names = ev.world_objects(evaluator, MovingWorld(ev.default_truth(evaluator), 1 / HOUR, objects=2))
    assert names == ["moving-cup-1", "moving-cup-2"]
    assert [o.name for o in kb.map.objects] == ["book"] and kb.instance_sightings() == []


def test_in_a_moving_world_a_place_searched_in_vain_is_believed_empty_as_this_worlds_perception_has_it(tmp_path):
    """The evaluation's perception never misses (the truth, the bound and the expected costs assume it), so the
    robot's model of its views is told so: its misses are certain, though the detector's rate from these places over
    a whole room's floor is not, and a sought cup whose place was searched in vain since it was seen there is
    believed gone (with the detector's rates it kept a part of the belief there and went back)."""
    kb = knowledge_base(tmp_path)
    evaluator = ev.Evaluator.build(kb, "Cup", RobotLocation(1, 0.0, 0.0))
    truth = ev.default_truth(evaluator)
    points = list(ev.learning_curve(evaluator, truth, 20, 0, ev.MOVING_STRATEGIES,
                                    world=MovingWorld(truth, 1 / (3 * HOUR), objects=2, seed=0)))
    place = kb.map.entity("Kitchen1-p0")
    assert kb.miss_at(place.name, place.pose.xy(), "Cup").reliability < 1.0
    misses = kb.experience.timed_misses(kb.map.name)
    sightings = kb.experience.instance_sightings(kb.map.name)
    checked = 0
    for point in points[1:]:
        before = [s for s in sightings if s.instance == point.target and s.time < point.time]
        if not before:
            continue
        last = before[-1]
        if any(m.site == last.site and last.time < m.time < point.time for m in misses):
            assert point.still_there == 0.0
            checked += 1
    assert checked > 0 and {m.reliability for m in misses} == {ev.RELIABLE_VIEW}
