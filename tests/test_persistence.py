"""How long objects stay where they were seen (knowledge/persistence.py), what is believed of each known object
(knowledge/instance_belief.py) and the world in which objects move between missions (knowledge/moving_world.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from knowledge.building_model import LearningParameters, RoomEvidence, learned_beliefs, search_sites
from knowledge.instance_belief import (InstanceSighting, TimedMiss, destination, instance_beliefs, merged,
                                       unified_beliefs)
from knowledge.model import Level, MapContents, Place, Pose, Room, Size
from knowledge.moving_world import EVALUATION_EPOCH, MovingWorld, Observation, moving_rate
from knowledge.persistence import DAY, PersistencePrior, Stretch, learn
from knowledge.semantic_map import SemanticMap, TypeHierarchy

HOUR = 3600.0
PRIOR = PersistencePrior()


# --- the persistence model ------------------------------------------------------------------------------------------
def test_with_nothing_seen_yet_it_is_the_priors_one_over_one_plus_days():
    rate = learn([])
    for elapsed in (0.0, 6 * HOUR, DAY, 10 * DAY):
        assert rate.still_there(elapsed) == pytest.approx(1 / (1 + elapsed / DAY), rel=1e-3)
    assert rate.mean == pytest.approx(PRIOR.mean_rate, rel=1e-3)


def test_stays_alone_give_the_conjugate_gamma_posterior():
    """Watching objects stay put for 30 hours in all is the Gamma(α0, β0 + 30 h) of the conjugate update."""
    rate = learn([Stretch(10 * HOUR, "stayed"), Stretch(20 * HOUR, "stayed"), Stretch(2 * HOUR, "open")])
    beta = PRIOR.watched + 30 * HOUR
    assert rate.mean == pytest.approx(PRIOR.moves / beta, rel=1e-3)
    for elapsed in (2 * HOUR, 12 * HOUR):
        assert rate.still_there(elapsed) == pytest.approx((beta / (beta + elapsed)) ** PRIOR.moves, rel=1e-3)


def test_it_decays_with_the_time_since_the_sighting():
    rate = learn([Stretch(8 * HOUR, "moved"), Stretch(5 * HOUR, "stayed")])
    chances = [rate.still_there(hours * HOUR) for hours in (0, 1, 4, 12, 48)]
    assert chances[0] == pytest.approx(1.0)
    assert all(a > b for a, b in zip(chances, chances[1:]))


def test_moves_seen_make_objects_of_the_class_less_likely_to_stay():
    stays = learn([Stretch(6 * HOUR, "stayed")] * 6)
    moves = learn([Stretch(6 * HOUR, "moved")] * 6)
    assert moves.mean > PRIOR.mean_rate > stays.mean
    assert moves.still_there(4 * HOUR) < learn([]).still_there(4 * HOUR) < stays.still_there(4 * HOUR)


def test_it_drops_after_a_miss_there_by_how_reliable_the_miss_was():
    rate = learn([Stretch(5 * HOUR, "stayed")])
    elapsed = 3 * HOUR
    before = rate.still_there(elapsed)
    unsure = rate.still_there(elapsed, [(HOUR, 0.5)])
    sure = rate.still_there(elapsed, [(HOUR, 0.95)])
    twice = rate.still_there(elapsed, [(HOUR, 0.95), (2 * HOUR, 0.95)])
    assert before > unsure > sure > twice > 0
    assert rate.still_there(elapsed, [(HOUR, 0.0)]) == pytest.approx(before)  # a view that could not see it: nothing
    assert rate.still_there(elapsed, [(HOUR, 1.0)]) == 0.0  # a view that could not have missed it
    # Bayes with P(seen | there) = r: right after the miss the odds of having stayed are (1 - r) times what they
    # were before it (the posterior that has learned from the miss too, as instance_beliefs learns it)
    odds = lambda p: p / (1 - p)  # noqa: E731
    learned = learn([Stretch(5 * HOUR, "stayed"), Stretch(HOUR, "open", ((HOUR, 0.95),))])
    assert odds(learned.still_there(HOUR, [(HOUR, 0.95)])) == pytest.approx(0.05 * odds(rate.still_there(HOUR)),
                                                                            rel=1e-6)


def test_a_sighting_restores_it_after_misses():
    """An object missed twice at its desk, then seen there again: it had stayed, and is believed there again."""
    sites = search_sites(two_floors())
    belief = uniform_beliefs(sites)
    seen = [InstanceSighting("cup", "Cup", "A-1", 0.0)]
    misses = [TimedMiss("A-1", "Cup", HOUR, 0.9), TimedMiss("A-1", "Cup", 2 * HOUR, 0.9)]
    before = beliefs_of(sites, belief, seen, misses, 3 * HOUR)
    after = beliefs_of(sites, belief, [*seen, InstanceSighting("cup", "Cup", "A-1", 3 * HOUR)], misses, 3 * HOUR)
    assert before.misses_since == 2 and after.misses_since == 0
    assert before.still_there < 0.3 < after.still_there == pytest.approx(1.0)
    later = beliefs_of(sites, belief, [*seen, InstanceSighting("cup", "Cup", "A-1", 3 * HOUR)], misses, 5 * HOUR)
    fresh = beliefs_of(sites, belief, seen[:1], [], 2 * HOUR)
    assert later.still_there == pytest.approx(fresh.still_there, rel=0.05)  # as after any sighting two hours ago


def test_searches_elsewhere_since_take_those_sites_out_of_where_it_went():
    rate = learn([])
    dest = np.array([0.0, 0.5, 0.5])
    still, moved = rate.located(4 * HOUR, [(3 * HOUR, 2, 1.0)], 0, dest)
    assert 0 < still < 1
    assert moved[1] > 0.5 > moved[2] > 0  # it may have moved there after the look, not before
    assert still > rate.still_there(4 * HOUR)  # a move is less likely where it would have been seen


# --- the instance belief on a small map -----------------------------------------------------------------------------
def two_floors() -> SemanticMap:
    """Floor 1: room A with places A-1, A-2 and room B with B-1; floor 2: room C with C-1."""
    levels = [Level("L1", 1, Pose(10, 5, 0), Size(20, 10, 3)), Level("L2", 2, Pose(10, 5, 3), Size(20, 10, 3))]
    rooms = [Room("A", ("Kitchen",), None, "L1", Pose(3, 5, 1.5), Size(6, 6, 3)),
             Room("B", ("OfficeRoom",), None, "L1", Pose(10, 5, 1.5), Size(6, 6, 3)),
             Room("C", ("OfficeRoom",), None, "L2", Pose(10, 5, 4.5), Size(6, 6, 3))]
    places = [Place("A-1", "A", "L1", Pose(2, 5, 0)), Place("A-2", "A", "L1", Pose(4, 5, 0)),
              Place("B-1", "B", "L1", Pose(10, 5, 0)), Place("C-1", "C", "L2", Pose(10, 5, 3))]
    return SemanticMap(MapContents("two floors", levels=levels, rooms=rooms, places=places), TypeHierarchy({}))


def uniform_beliefs(sites):
    return learned_beliefs(sites, np.full(3, 1 / 3), RoomEvidence(), LearningParameters())


def beliefs_of(sites, belief, sightings, misses, now, name="cup"):
    found = instance_beliefs(sites, sightings, misses, now, lambda a, b: a == b, lambda c: belief,
                             lambda site, c: 0.9, wanted=lambda s: s.instance == name)
    assert len(found) == 1
    return found[0]


def test_without_moves_seen_a_moved_object_is_where_its_class_is():
    sites = search_sites(two_floors())
    belief = np.array([0.1, 0.2, 0.3, 0.4])
    np.testing.assert_allclose(destination(sites, belief, 0, []), belief)


def test_moves_that_stayed_on_the_floor_favour_its_rooms():
    sites = search_sites(two_floors())
    belief = np.array([0.25, 0.25, 0.25, 0.25])
    local = [(0, 2), (2, 1), (1, 2), (0, 2)]  # floor 1 to floor 1, four times
    moved = destination(sites, belief, 0, local)
    plain = destination(sites, belief, 0, [])
    assert moved[3] < plain[3] and moved[1] + moved[2] > plain[1] + plain[2]
    assert moved.sum() == pytest.approx(1.0) and moved[0] == pytest.approx(0.25)  # moved again, maybe back
    scattered = destination(sites, belief, 0, [(0, 3), (2, 3), (1, 3)])
    assert scattered[3] > plain[3]  # and moves between floors the other way


def test_one_known_object_is_there_with_its_chance_else_where_it_went():
    sites = search_sites(two_floors())
    beliefs = uniform_beliefs(sites)
    assert unified_beliefs(sites, beliefs, []) is beliefs  # nothing known: the class's beliefs themselves
    known = beliefs_of(sites, beliefs, [InstanceSighting("cup", "Cup", "B-1", 0.0)], [], 3 * HOUR)
    joined = unified_beliefs(sites, beliefs, [known])
    expected = (1 - known.still_there) * known.destination
    expected[sites.index["B-1"]] += known.still_there
    np.testing.assert_allclose(joined.belief, expected)
    assert joined.belief.sum() == pytest.approx(1.0)
    expected_p = beliefs.site_probability * (1 - known.still_there) * known.destination / beliefs.belief
    expected_p[sites.index["B-1"]] += known.still_there  # the paper's P = 1 of a known object, now P(still there)
    np.testing.assert_allclose(joined.site_probability, expected_p)


def test_others_seen_where_it_was_are_a_search_that_did_not_see_it():
    sites = search_sites(two_floors())
    belief = uniform_beliefs(sites)
    seen = [InstanceSighting("cup", "Cup", "A-1", 0.0)]
    alone = beliefs_of(sites, belief, seen, [], 3 * HOUR)
    crowded = beliefs_of(sites, belief, [*seen, InstanceSighting("mug", "Cup", "A-1", 2 * HOUR)], [], 3 * HOUR)
    assert crowded.misses_since == 1 and crowded.still_there < alone.still_there


def test_a_map_event_and_the_stored_sighting_it_came_with_are_one():
    stored = [InstanceSighting("cup", "Cup", "A-1", 100.0), InstanceSighting("cup", "Cup", "B-1", 200.0)]
    from_map = [InstanceSighting("cup", "Cup", "A-1", 100.0 + 1e-4), InstanceSighting("cup", "Cup", "A-1", 50.0)]
    assert [s.time for s in merged(from_map, stored)] == [50.0, 100.0 + 1e-4, 200.0]


# --- the moving world -----------------------------------------------------------------------------------------------
TRUTH = np.array([0.5, 0.3, 0.2])


def test_the_world_is_the_same_whoever_asks_and_starts_at_the_epoch():
    one, two = MovingWorld(TRUTH, 1 / (8 * HOUR), seed=3), MovingWorld(TRUTH, 1 / (8 * HOUR), seed=3)
    assert two.state(12) == one.state(12) and [one.target(k) for k in range(12)] == [two.target(k) for k in range(12)]
    assert one.state(0).time == EVALUATION_EPOCH and one.state(5).time > one.state(4).time
    assert MovingWorld(TRUTH, 1 / (8 * HOUR), seed=4).state(12) != one.state(12)


def test_objects_stay_as_often_as_their_rate_says():
    rate, interval = 1 / (4 * HOUR), 2 * HOUR
    world = MovingWorld(TRUTH, rate, objects=5, interval=interval, seed=0)
    stayed = expected = 0.0
    for k in range(1, 400):
        before, now = world.state(k - 1), world.state(k)
        stayed += sum(a == b for a, b in zip(before.sites, now.sites))
        expected += 5 * math.exp(-rate * now.gap)  # a move always goes elsewhere
    assert stayed == pytest.approx(expected, rel=0.05)


def test_kettles_move_rarely_and_cups_often():
    hierarchy = TypeHierarchy({"DrinkingMug": frozenset({"DrinkingMug", "Cup"}), "Cup": frozenset({"Cup"})})
    assert moving_rate("Kettle") < moving_rate("Tray") < moving_rate("Cup") < moving_rate("Sandwich")
    assert moving_rate("DrinkingMug", hierarchy) == moving_rate("Cup")


def test_the_truth_at_a_mission_follows_what_the_robot_saw():
    world = MovingWorld(TRUTH, 1 / (8 * HOUR), objects=2, seed=1)
    np.testing.assert_allclose(world.observed_truth(0, 0, []), TRUTH)
    seen_at_2 = [Observation(frozenset({2}), {0: 2})]
    truth = world.observed_truth(1, 0, seen_at_2)
    stay = math.exp(-world.rate * world.state(1).gap)
    assert truth[2] == pytest.approx(stay) and truth.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(truth[:2], (1 - stay) * TRUTH[:2] / TRUTH[:2].sum())
    not_at_0 = world.observed_truth(1, 1, [Observation(frozenset({0}), {})])  # searched site 0, object 1 not there
    assert not_at_0[0] < TRUTH[0] * 0.5
