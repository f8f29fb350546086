"""The location model's furniture level, P(object | kind of furniture or container): commonsense tuples that name
containers, combined with the room model in the belief over a building's search sites, learnt from experience."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from knowledge.building_model import RoomEvidence, Sighting, SearchOutcome, learned_beliefs
from knowledge.commonsense import DEFAULT_FURNITURE_TABLE, is_furniture_kind, load_levels, load_tuples
from knowledge.maps import load_map
from knowledge.ontology import CLOSED_CONTAINERS
from knowledge.predicates import KnowledgeBase

BUILDING = Path(__file__).resolve().parent / "data" / "container_kitchen.yaml"


@pytest.fixture(scope="module")
def kb():
    return KnowledgeBase.load(BUILDING)


def test_the_project_tables_split_into_a_room_level_and_a_container_level(kb):
    hierarchy = kb.map.hierarchy
    rooms, furniture = load_levels(None, hierarchy)
    assert rooms == load_tuples()  # the room table is all room tuples: Table I is as before
    assert furniture == load_tuples(DEFAULT_FURNITURE_TABLE)
    assert furniture and all(is_furniture_kind(t.room_type, hierarchy) for t in furniture)
    assert all(any(hierarchy.is_a(t.room_type, root) for root in CLOSED_CONTAINERS) for t in furniture)


def test_omics_names_no_furniture_level_so_the_projects_furniture_table_stands_in(kb, omics_2011_path):
    rooms, furniture = load_levels(omics_2011_path, kb.map.hierarchy)
    assert len(rooms) == len(load_tuples(omics_2011_path)) == 448  # every OMICS location is a room type
    assert furniture == load_tuples(DEFAULT_FURNITURE_TABLE)


def test_a_file_with_furniture_tuples_of_its_own_uses_those(kb, tmp_path):
    path = tmp_path / "mine.csv"
    path.write_text("object_class,location,count\nCup,Kitchen,3\nCup,Refrigerator,2\nPen,OfficeRoom,1\n")
    rooms, furniture = load_levels(path, kb.map.hierarchy)
    assert [(t.object_class, t.room_type) for t in rooms] == [("Cup", "Kitchen")] * 3 + [("Pen", "OfficeRoom")]
    assert [(t.object_class, t.room_type) for t in furniture] == [("Cup", "Refrigerator")] * 2


def test_kind_probabilities_rank_the_container_the_tuples_name(kb):
    model = kb.location_model
    kinds = model.furniture_kinds
    for concept, best in (("Cup", "Cupboard"), ("Sandwich", "Refrigerator"), ("Pen", "Drawer"),
                          ("DrinkingMug", "Cupboard")):
        probabilities, unknown = model.kind_probabilities(concept)
        assert kinds[int(np.argmax(probabilities))] == best and probabilities.max() > unknown
    assert model.kind_probabilities("Computer") is None  # no tuples for it or an ancestor: the level says nothing


def test_the_belief_splits_each_room_by_what_its_sites_look_in(kb):
    sites = kb.ranker.sites
    cup, sandwich = kb.ranker.beliefs("Cup"), kb.ranker.beliefs("Sandwich")
    at = sites.index
    assert cup.belief[at["cupboard-door-1-inside"]] > cup.belief[at["fridge-door-1-inside"]]
    assert sandwich.belief[at["fridge-door-1-inside"]] > sandwich.belief[at["cupboard-door-1-inside"]]
    assert sandwich.belief[at["fridge-door-1-inside"]] > sandwich.belief[at["counter-north"]]
    # the room level is untouched: the kitchen's sites share the kitchen's probability, the ranking's P is the room's
    prior, _ = kb.ranker.type_probabilities("Sandwich")
    even = learned_beliefs(sites, prior, RoomEvidence(), kb.learning)
    kitchen = np.array([room == "kitchen" for room in sites.rooms])
    assert sandwich.belief[kitchen].sum() == pytest.approx(even.belief[kitchen].sum())
    assert np.array_equal(sandwich.site_probability, even.site_probability)
    # a room whose sites the level cannot tell apart is split evenly, to the bit
    assert np.array_equal(learned_beliefs(sites, prior, RoomEvidence(), kb.learning, np.full(sites.size, 0.3)).belief,
                          even.belief)


def test_a_closed_containers_top_is_not_its_inside(kb):
    # a place facing a closed container looks at its top, which the container's tuples say nothing of
    sites = kb.ranker.sites
    assert sites.kinds[sites.index["cupboard-east"]] == ()
    assert sites.kinds[sites.index["cupboard-door-1-inside"]] == ("Cupboard",)
    assert sites.kinds[sites.index["drawers-drawer-2-inside"]] == ("Drawer",)  # a drawer's, not its cabinet's
    assert sites.kinds[sites.index["counter-north"]] == ("CounterTop",)
    default = KnowledgeBase.load(None).ranker.sites  # the default building's: a cupboard's and a fridge's insides
    assert default.kinds[default.index["f1-lockers-door-1-inside"]] == ("Cupboard",)
    assert default.kinds[default.index["f2-kitchen-fridge-door-1-inside"]] == ("Refrigerator",)


def test_sightings_in_a_container_are_learnt_at_both_levels(tmp_path):
    kb = KnowledgeBase.load(BUILDING, experience_path=tmp_path / "exp.sqlite")
    sites = kb.ranker.sites
    fridge = sites.index["fridge-door-1-inside"]
    before = kb.ranker.beliefs("Cup").belief[fridge]
    counts = kb.experience.furniture_counts()
    kb.record_outcome(SearchOutcome("Cup", (Sighting("fridge-door-1-inside", "kitchen"),)))
    assert kb.experience.furniture_counts()[("Cup", "Refrigerator")] == counts.get(("Cup", "Refrigerator"), 0) + 1
    assert kb.ranker.beliefs("Cup").belief[fridge] > 2 * before
    kb.experience.close()


def test_an_older_store_gains_the_furniture_counts_when_opened_for_writing(tmp_path):
    from test_experience import SEED, old_store

    from knowledge.commonsense import LocationTuple
    from knowledge.experience import ExperienceStore

    path = old_store(tmp_path / "old.sqlite")
    with ExperienceStore(path, read_only=True) as store:  # read as it is: no furniture counts, no furniture source
        assert store.furniture_counts() == {} and store.furniture is None
    seed = [LocationTuple("Cup", "Cupboard")] * 2
    with ExperienceStore(path, SEED, initial_furniture=seed) as store:  # migrated: room counts kept, kinds seeded
        assert store.counts()[("Cup", "Kitchen")] == 4 and store.furniture_counts() == {("Cup", "Cupboard"): 2}
        assert store.furniture is not None and store.furniture.lidstone().likelihood("Cup", "Cupboard") > 0.5
    with ExperienceStore(path, SEED, initial_furniture=seed) as store:  # not seeded twice
        assert store.furniture_counts() == {("Cup", "Cupboard"): 2}


def test_the_default_building_has_its_containers():
    building = load_map(None)
    assert len(building.insides) == 16
    # the restaurant's refrigerator stands 0.35 m from its room's south edge: with its door's handle (a bar 3 cm off
    # the front, 5 cm in from the free edge) swung to a right angle, no stance has the whole path in reach
    assert {i.name for i in building.insides if not i.places} == {"f1-restaurant-fridge-door-1-inside"}


def test_two_sandwiches_found_in_eng2s_fridge_rank_it_before_the_subway_shop(eng2_map_path, omics_2011_path,
                                                                               tmp_path):
    """The eng2 refrigerator mission (scenarios/eng2_fridge_sandwich_mission.yaml) as its runs learn: with OMICS's
    tuples alone the fridge's inside (its opening and closing counted) comes after the subway shop's tables two
    floors down, so the robot rides down first; each run that finds the sandwich in the fridge adds a sighting at
    both levels, and after two the fridge's inside comes before the shop, so the third run finds it before riding
    down (docs/containers.md). Learnt, not tuned: the same two sightings the missions recorded."""
    from knowledge.path_cost import RobotLocation

    kb = KnowledgeBase.load(eng2_map_path, omics_2011_path, experience_path=tmp_path / "exp.sqlite")
    robot = RobotLocation(7, 5.15, 9.08)  # the mission's start, the x-leg desk's table-front place
    fridge = "room73b2-hitachi-fiesta-refrigerator-door-inside"

    def fridge_before_the_shop() -> bool:
        inside = next(r.expected_utility for r in kb.ranker.rank_insides("Sandwich", robot) if r.inside == fridge)
        shop = max(p.expected_utility for p in kb.ranker.rank_places("Sandwich", robot)
                   if p.room == "eng2-2f-subway-shop")
        return inside > shop

    assert not fridge_before_the_shop()
    for mission in ("first", "second"):
        kb.record_outcome(SearchOutcome("Sandwich", (Sighting(fridge, "eng2-7f-73b2"),)), mission)
    assert fridge_before_the_shop()
    kb.experience.close()
