"""The model that learns this building's rooms and places: its prior, sightings, misses, and the reliability table."""
from __future__ import annotations

import numpy as np
import pytest

from knowledge.building_model import (LearningParameters, Miss, RoomEvidence, kappa_posterior, learned_beliefs,
                                      miss_at, search_sites)
from knowledge.model import Furniture, Level, MapContents, Place, Pose, Room, Size
from knowledge.robot_profile import PR2, DetectionRates
from knowledge.semantic_map import SemanticMap, TypeHierarchy


def three_rooms() -> SemanticMap:
    """Room A with two places, room B with one, room C with none (searched from its centre)."""
    level = Level("L1", 1, Pose(10, 5, 0), Size(20, 10, 3))
    rooms = [Room(name, ("Kitchen",), None, "L1", Pose(x, 5, 1.5), Size(6, 6, 3)) for name, x in
             (("A", 3.0), ("B", 10.0), ("C", 17.0))]
    places = [Place("A-1", "A", "L1", Pose(2, 5, 0)), Place("A-2", "A", "L1", Pose(4, 5, 0)),
              Place("B-1", "B", "L1", Pose(10, 5, 0))]
    return SemanticMap(MapContents("three", levels=[level], rooms=rooms, places=places), TypeHierarchy({}))


SITES = search_sites(three_rooms())
PRIOR = np.array([0.5, 0.3, 0.2])  # the rooms' type probabilities
ONE = LearningParameters(room_prior=3.0, site_prior=1.0)  # the room-type model is worth three missions


def test_sites_are_the_places_and_the_centres_of_rooms_without_one():
    assert SITES.names == ("A-1", "A-2", "B-1", "C")
    assert SITES.rooms == ("A", "A", "B", "C")
    assert SITES.group_size.tolist() == [2, 1, 1]


def test_without_evidence_the_belief_is_the_room_type_models():
    beliefs = learned_beliefs(SITES, PRIOR, RoomEvidence(), ONE)
    np.testing.assert_allclose(beliefs.belief, [0.25, 0.25, 0.3, 0.2])  # each room's share split over its sites
    np.testing.assert_allclose(beliefs.site_probability, [0.5, 0.5, 0.3, 0.2])  # P(ρ|x) itself, as the paper ranks
    np.testing.assert_allclose(beliefs.room_probability, PRIOR)


def test_sightings_give_the_dirichlet_trees_posterior_mean():
    """The prior is worth 3 missions; two sightings at A-2 and one in B."""
    evidence = RoomEvidence({("A", "A-2"): 2, ("B", "B-1"): 1})
    beliefs = learned_beliefs(SITES, PRIOR, evidence, ONE)
    rooms = (3 * PRIOR + [2, 1, 0]) / (3 + 3)
    within_a = np.array([(1 + 0) / (2 + 2), (1 + 2) / (2 + 2)])
    np.testing.assert_allclose(beliefs.belief, [rooms[0] * within_a[0], rooms[0] * within_a[1], rooms[1], rooms[2]])
    np.testing.assert_allclose(beliefs.room_probability, rooms * PRIOR.sum())
    assert beliefs.site_probability[1] == pytest.approx(rooms[0] * 2 * within_a[1])  # A-2 is likelier than A's type
    assert beliefs.belief.sum() == pytest.approx(1.0) and beliefs.evidence == 3


def thirty_rooms_of_a_type_and_a_kitchen() -> SemanticMap:
    """Rooms g0 ... g29 of one type (as the generic rooms of a KnowRob map), each searched from its centre, and a
    kitchen k with two places."""
    level = Level("L1", 1, Pose(50, 5, 0), Size(200, 10, 3))
    rooms = [Room(f"g{i}", ("RoomInAConstruction",), None, "L1", Pose(5 + 6 * i, 5, 1.5), Size(6, 6, 3))
             for i in range(30)] + [Room("k", ("Kitchen",), None, "L1", Pose(190, 5, 1.5), Size(6, 6, 3))]
    places = [Place("k-1", "k", "L1", Pose(189, 5, 0)), Place("k-2", "k", "L1", Pose(191, 5, 0))]
    return SemanticMap(MapContents("thirty", levels=[level], rooms=rooms, places=places), TypeHierarchy({}))


def test_a_sighting_in_one_room_of_a_type_is_one_draw_of_the_type_shared_by_its_rooms():
    """The type level of the tree: one sandwich seen in one of 30 rooms of a type, 19 in the kitchen. The type takes
    one draw in 20 against its prior share (κ·M + 1)/(κ + 20), split over its 30 rooms by Laplace's rule, the room
    seen (γ + 1)/(30γ + 1) of it; the kitchen's type the rest. Each room a type of its own is the flat Dirichlet."""
    sites = search_sites(thirty_rooms_of_a_type_and_a_kitchen())
    prior = np.array([0.01] * 30 + [0.2])  # each generic room's probability, the kitchen's
    types = np.array(["RoomInAConstruction"] * 30 + ["Kitchen"], dtype=object)
    evidence = RoomEvidence({("g7", "g7"): 1, ("k", "k-1"): 19})
    parameters = LearningParameters(room_prior=20.0, site_prior=1.0, room_split_prior=1.0)
    beliefs = learned_beliefs(sites, prior, evidence, parameters, room_types=types)
    share = prior / prior.sum()
    generic = (20 * share[:30].sum() + 1) / (20 + 20)
    room = {name: beliefs.belief[sites.index[name]] for name in sites.names}
    assert sum(room[f"g{i}"] for i in range(30)) == pytest.approx(generic)
    assert room["g7"] == pytest.approx(generic * 2 / 31) and room["g0"] == pytest.approx(generic / 31)
    assert room["k-1"] + room["k-2"] == pytest.approx(1 - generic)
    flat = learned_beliefs(sites, prior, evidence, parameters)  # each room its own type
    assert flat.belief[sites.index["g0"]] == pytest.approx(20 * share[0] / 40)  # the unseen rooms keep κ·m_r alone
    np.testing.assert_array_equal(flat.belief, learned_beliefs(sites, prior, evidence, parameters,
                                                               room_types=np.arange(31)).belief)
    # without evidence the type level changes nothing
    np.testing.assert_array_equal(learned_beliefs(sites, prior, RoomEvidence(), parameters, room_types=types).belief,
                                  learned_beliefs(sites, prior, RoomEvidence(), parameters).belief)



def kappa_median(grid: np.ndarray, weights: np.ndarray) -> float:
    return float(grid[np.searchsorted(np.cumsum(weights), 0.5)])


def test_how_much_the_type_model_weighs_is_learned_from_how_well_it_predicted_the_sightings():
    """κ's posterior: sightings where the type model put its mass keep κ at its prior median or above; sightings in
    a type it thought unlikely (a building whose objects are not where commonsense puts them) bring it down, and the
    building's own counts then weigh sooner than with κ fixed at the median."""
    shares, types = np.array([0.7, 0.2, 0.1]), np.arange(3)
    grid, prior = kappa_posterior(shares, types, np.zeros(3), 20.0)
    assert kappa_median(grid, prior) == pytest.approx(20.0)  # no sightings: the prior, median κ₀
    _, kept = kappa_posterior(shares, types, np.array([14.0, 4.0, 2.0]), 20.0)
    _, broken = kappa_posterior(shares, types, np.array([0.0, 0.0, 20.0]), 20.0)
    assert kappa_median(grid, kept) >= 20.0 > 2.0 > kappa_median(grid, broken)
    evidence = RoomEvidence({("C", "C"): 10})  # ten sightings in C, the room the prior gave 0.2
    learned = learned_beliefs(SITES, PRIOR, evidence, LearningParameters(room_prior=20.0, learn_room_prior=True))
    fixed = learned_beliefs(SITES, PRIOR, evidence, LearningParameters(room_prior=20.0))
    assert fixed.belief[3] == pytest.approx((20 * 0.2 + 10) / 30)
    assert learned.belief[3] > 0.75 > fixed.belief[3]
    assert learned.belief.sum() == pytest.approx(1.0)

def test_a_room_the_model_cannot_type_is_learned_from_sightings_alone():
    prior = np.array([0.5, 0.3, 0.0])
    assert learned_beliefs(SITES, prior, RoomEvidence(), ONE).belief[3] == 0.0
    beliefs = learned_beliefs(SITES, prior, RoomEvidence({("C", "C"): 1}), ONE)
    assert beliefs.belief[3] == pytest.approx(1 / 4)  # one sighting against a prior worth three


def test_a_mission_that_saw_nothing_counts_once_where_it_did_not_look():
    """It looked from A-1 with a perfect detector and from B-1 with a detector that sees half the time."""
    looked = [[("A", "A-1", 1.0), ("B", "B-1", 0.5)]]
    beliefs = learned_beliefs(SITES, PRIOR, RoomEvidence(unexplained=looked), ONE)
    prior = learned_beliefs(SITES, PRIOR, RoomEvidence(), ONE).belief
    assert beliefs.evidence == 1 and beliefs.belief.sum() == pytest.approx(1.0)
    assert beliefs.belief[0] < prior[0] and beliefs.belief[2] < prior[2]  # looked at: lowered
    assert beliefs.belief[1] > prior[1] and beliefs.belief[3] > prior[3]  # not looked at: raised
    # the fixed point: the mission's one count shared as P(s) x (1 - reliability) of its misses there
    share = beliefs.belief * np.array([0.0, 1.0, 0.5, 1.0])
    again = learned_beliefs(SITES, PRIOR, RoomEvidence({("A", "A-2"): share[1] / share.sum(),
                                                        ("B", "B-1"): share[2] / share.sum(),
                                                        ("C", "C"): share[3] / share.sum()}), ONE)
    np.testing.assert_allclose(again.belief, beliefs.belief, atol=1e-9)


def test_an_unreliable_view_says_less_than_a_reliable_one():
    blind = learned_beliefs(SITES, PRIOR, RoomEvidence(unexplained=[[("B", "B-1", 0.1)]]), ONE)
    sharp = learned_beliefs(SITES, PRIOR, RoomEvidence(unexplained=[[("B", "B-1", 0.9)]]), ONE)
    assert sharp.belief[2] < blind.belief[2] < learned_beliefs(SITES, PRIOR, RoomEvidence(), ONE).belief[2]


def test_detection_rates_interpolate_by_distance_and_stop_at_the_depth_range():
    rates = DetectionRates((1.0, 3.0), {"Cup": (1.0, 0.5), "Sandwich": (0.8, 0.0)}, depth_max=4.0)
    assert rates.rate("Cup", 0.5) == 1.0 and rates.rate("Cup", 2.0) == pytest.approx(0.75)
    assert rates.rate("Cup", 3.5) == 0.5 and rates.rate("Cup", 4.5) == 0.0
    assert rates.rate("Pen", 1.0) == pytest.approx(0.9)  # a class not measured: the mean of those that were
    with pytest.raises(ValueError):
        DetectionRates((2.0, 1.0), {"Cup": (1.0, 1.0)}, depth_max=4.0)


def test_a_miss_takes_the_measured_rate_over_the_searched_top():
    """A 9 m counter: from its middle its far ends are beyond what the search camera's detector sees (a
    sandwich to 2.5 m, a cup to 3 m); a short counter is seen whole."""
    level = Level("L1", 1, Pose(5, 5, 0), Size(10, 10, 3))
    room = Room("R", ("Kitchen",), None, "L1", Pose(5, 5, 1.5), Size(10, 10, 3))
    counters = [Furniture("short", ("CounterTop",), "R", "L1", Pose(5, 2, 0.45), Size(1.0, 0.6, 0.9)),
                Furniture("long", ("CounterTop",), "R", "L1", Pose(5, 8, 0.45), Size(9.0, 0.6, 0.9))]
    places = [Place("at-short", "R", "L1", Pose(5, 1.2, 0, 1.57), in_front_of="short"),
              Place("at-long", "R", "L1", Pose(5, 7.2, 0, 1.57), in_front_of="long")]
    semantic_map = SemanticMap(MapContents("counters", levels=[level], rooms=[room], furniture=counters,
                                           places=places), TypeHierarchy({}))
    near = miss_at(semantic_map, "at-short", "R", (5.0, 1.2), "Sandwich")
    far = miss_at(semantic_map, "at-long", "R", (5.0, 7.2), "Sandwich")
    assert near == Miss("at-short", "R", pytest.approx(near.distance), 1.0) and near.distance < 1.0
    assert 0.4 < far.reliability < 0.9 and far.distance > near.distance
    assert far.reliability < miss_at(semantic_map, "at-long", "R", (5.0, 7.2), "Cup").reliability < 1.0
    assert PR2.detection.rate("Sandwich", 2.0) == 1.0 > PR2.detection.rate("Sandwich", 3.0)


def test_rooms_of_unknown_type_are_learnable_once_there_is_evidence():
    """The room-type model gives a room of a type it has no tuples for 0; with evidence, Lidstone's 1/n."""
    from knowledge.commonsense import LidstoneModel
    from knowledge.location_model import LocationModel

    table = LidstoneModel({("Cup", "Kitchen"): 6, ("Cup", "OfficeRoom"): 2, ("Pen", "OfficeRoom"): 4})
    uniform = LocationModel({"commonsense": table})
    unknown = uniform.unknown_type_probability("Cup")
    assert unknown == pytest.approx((1 / 2) / table.likelihoods("Cup").sum())  # P(x|ρ) = λ/(λ·n) = 1/n, n = 2
    assert LocationModel({"commonsense": table}, prior="counts").unknown_type_probability("Cup") == 0.0
    prior = np.array([0.5, 0.3, 0.0])  # room C is of a type the model does not know
    learning = np.array([0.5, 0.3, unknown])
    assert learned_beliefs(SITES, prior, RoomEvidence(), ONE, learning).belief[3] == 0.0
    seen_in_a = learned_beliefs(SITES, prior, RoomEvidence({("A", "A-1"): 1}), ONE, learning)
    assert seen_in_a.belief[3] == pytest.approx(ONE.room_prior * unknown / learning.sum() / (ONE.room_prior + 1))
