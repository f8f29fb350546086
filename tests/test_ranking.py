"""Utilities, expected-utility rankings and the paper's predicates; Table I on eng2 + OMICS 2011."""
from __future__ import annotations

import math
from pathlib import Path

import pytest

from knowledge.building_model import SearchOutcome, Sighting
from knowledge.commonsense import LidstoneModel, LocationTuple
from knowledge.location_model import LocationModel
from knowledge.model import Elevator, Level, MapContents, ObjectInstance, Place, Pose, Room, Size
from knowledge.path_cost import PathCostModel, RobotLocation
from knowledge.predicates import KnowledgeBase, NotLocatedError
from knowledge.ranking import Ranker
from knowledge.semantic_map import SemanticMap, TypeHierarchy, UnknownTermError
from knowledge.utility import expected_utility, utility

# --- utility ------------------------------------------------------------------------------------------


def test_utility_formula() -> None:
    assert utility(0.0) == pytest.approx(100.0)  # 1 / (atan(0) + 0.01)
    assert utility(5.5639) == pytest.approx(0.7127, abs=1e-4)  # Table I, room 73b2
    assert utility(95.0167) == pytest.approx(0.6368, abs=1e-4)  # Table I, the subway shop
    assert utility(math.inf) == 0.0  # unreachable: never chosen
    assert utility(1.0, epsilon=0.5) == pytest.approx(1 / (math.pi / 4 + 0.5))
    assert list(utility([0.0, 1.0])) == pytest.approx([100.0, 1 / (math.pi / 4 + 0.01)])
    assert expected_utility(0.2165, 0.7127) == pytest.approx(0.1543, abs=1e-4)
    with pytest.raises(ValueError):
        utility(-1.0)


# --- ranking on a hand-made map ------------------------------------------------------------------------

HIERARCHY = TypeHierarchy({
    "RoomInAConstruction": frozenset({"RoomInAConstruction"}),
    "Kitchen": frozenset({"Kitchen", "RoomInAConstruction"}),
    "OfficeRoom": frozenset({"OfficeRoom", "RoomInAConstruction"}),
    "LaboratoryRoom": frozenset({"LaboratoryRoom", "RoomInAConstruction"}),
})
BOX = Size(4.0, 4.0, 3.0)


def hand_made() -> Ranker:
    """Floor 1: kitchen k1 (10 m east), offices o1 (3 m) and o2 (3 m, other side), lab x1 (1 m);
    floor 2: kitchen k2 straight above the robot. Elevator at the origin."""
    levels = [Level("L1", 1, Pose(0, 0, 0), Size(40, 40, 3)), Level("L2", 2, Pose(0, 0, 3), Size(40, 40, 3))]
    rooms = [Room("k1", ("Kitchen",), "101", "L1", Pose(10, 0), BOX),
             Room("o1", ("OfficeRoom",), "102", "L1", Pose(0, 3), BOX),
             Room("o2", ("OfficeRoom",), "103", "L1", Pose(0, -3), BOX),
             Room("x1", ("LaboratoryRoom",), "104", "L1", Pose(1, 0), BOX),
             Room("k2", ("Kitchen", "LaboratoryRoom"), "201", "L2", Pose(0, 0, 3), BOX)]
    places = [Place("k1-a", "k1", "L1", Pose(9, 0)), Place("k1-b", "k1", "L1", Pose(11, 0)),
              Place("stair", None, "L1", Pose(0.5, 0.5))]
    elevators = [Elevator("e1", "L1", "A", Pose(0, 0), BOX), Elevator("e2", "L2", "A", Pose(0, 0, 3), BOX)]
    semantic_map = SemanticMap(MapContents("hand", levels, rooms, elevators, [], places), HIERARCHY)
    tuples = [LocationTuple("Cup", "Kitchen")] * 4 + [LocationTuple("Cup", "OfficeRoom"),
                                                       LocationTuple("Pen", "OfficeRoom")]
    model = LocationModel({"cs": LidstoneModel.from_tuples(tuples)}, hierarchy=HIERARCHY)
    return Ranker(semantic_map, model, PathCostModel(semantic_map))


def test_rooms_ranked_by_expected_utility() -> None:
    ranker = hand_made()
    p = ranker.location_model.distribution("Cup")
    rows = ranker.rank_rooms("Cup", RobotLocation(1, 0.0, 0.0))
    assert [r.room for r in rows] == ["k2", "k1", "o1", "o2", "x1"]
    by_name = {r.room: r for r in rows}
    assert by_name["k2"].path_cost == pytest.approx(3.0)  # 0 to the elevator, one 3 m storey, 0 from it
    assert by_name["k2"].room_type == "Kitchen" and by_name["k2"].probability == pytest.approx(p["Kitchen"])
    assert by_name["k1"].utility == pytest.approx(utility(10.0))
    assert by_name["k1"].expected_utility == pytest.approx(p["Kitchen"] * utility(10.0))
    # o1 and o2 tie on EU and utility: by name
    assert by_name["o1"].expected_utility == pytest.approx(by_name["o2"].expected_utility)
    # the lab matches no model room type: probability 0, listed last although nearest
    assert (by_name["x1"].probability, by_name["x1"].room_type, by_name["x1"].path_cost) == (0.0, "LaboratoryRoom", 1.0)
    assert len(ranker.rank_rooms("Cup", RobotLocation(1, 0.0, 0.0), limit=2)) == 2


def test_places_take_their_rooms_probability() -> None:
    ranker = hand_made()
    rows = ranker.rank_places("Cup", RobotLocation(1, 12.0, 0.0))
    assert [r.place for r in rows] == ["k1-b", "k1-a", "stair"]
    assert rows[0].room == "k1" and rows[0].room_number == "101" and rows[0].pose == Pose(11, 0)
    assert rows[0].probability == rows[1].probability > 0
    assert rows[2].probability == 0.0 and rows[2].room is None


# --- the paper's Table I ---------------------------------------------------------------------------------

# (EU, P, U, path cost, floor, roomNumber, room type) from Table I of Kunze et al. 2012
TABLE_I = [
    (0.1543, 0.2165, 0.7127, 5.5639, 7, "73b2", "Kitchen"),
    (0.1528, 0.2400, 0.6368, 95.0167, 2, "shop", "RestaurantSpace"),
    (0.1426, 0.2165, 0.6587, 15.8837, 7, "kitchen", "Kitchen"),
    (0.0532, 0.0833, 0.6383, 69.7814, 2, "21a", "LockerRoom"),
    (0.0528, 0.0827, 0.6378, 77.1014, 2, "22a", "Classroom"),
    (0.0343, 0.0506, 0.6783, 9.3487, 7, "73a3", "OfficeRoom"),
    (0.0338, 0.0506, 0.6691, 11.5633, 7, "73a2", "OfficeRoom"),
    (0.0323, 0.0506, 0.6387, 65.9891, 7, "71d1", "OfficeRoom"),
]
TABLE_I_ROOMS = ["eng2-7f-73b2", "eng2-2f-subway-shop", "eng2-7f-7a-mini-kitchen", "eng2-2f-21a", "eng2-2f-22a",
                 "eng2-7f-73a3", "eng2-7f-73a2", "eng2-7f-71d1"]


@pytest.mark.shared_data
def test_table_one_on_eng2_with_omics_2011(eng2_map_path: Path, omics_2011_path: Path) -> None:
    kb = KnowledgeBase.load(eng2_map_path, omics_2011_path)
    rows = kb.rank_rooms("Sandwich", RobotLocation(7, 1.4307, 10.5582))
    by_name = {row.room: row for row in rows}
    ours = [by_name[name] for name in TABLE_I_ROOMS]
    positions = [rows.index(row) for row in ours]
    assert positions == sorted(positions), "Table I's rooms are not in the paper's relative order"
    for row, (eu, p, u, cost, floor, number, room_type) in zip(ours, TABLE_I):
        assert (row.floor, row.room_number, row.room_type) == (floor, number, room_type)
        assert row.probability == pytest.approx(p, abs=6e-4), row.room
        assert row.expected_utility == pytest.approx(eu, abs=6e-4), row.room
        assert row.utility == pytest.approx(u, abs=1.2e-3), row.room
        assert row.path_cost == pytest.approx(cost, abs=0.06), row.room
    assert rows[0].room == "eng2-7f-73b2"


# --- the project's default building and the predicates ---------------------------------------------------

@pytest.fixture(scope="module")
def kb() -> KnowledgeBase:
    return KnowledgeBase.load()


START = RobotLocation(3, 3.75, 3.5)  # the centre of f3-lab-kitchen, where the robot starts


def test_default_building_sandwich_order(kb: KnowledgeBase) -> None:
    rows = kb.rank_rooms("sandwich", START, limit=3)
    assert [r.room for r in rows] == ["f3-lab-kitchen", "f1-restaurant", "f3-kitchen"]
    assert rows[1].probability > 1.1 * rows[0].probability
    # from every place of the start room as well
    for place in kb.map.places_in("f3-lab-kitchen"):
        start = RobotLocation.on_level(kb.map, place.level, place.pose.x, place.pose.y)
        assert [r.room for r in kb.rank_rooms("Sandwich", start, limit=3)] == \
            ["f3-lab-kitchen", "f1-restaurant", "f3-kitchen"], place.name


def test_default_building_cups_kitchen_then_office(kb: KnowledgeBase) -> None:
    assert list(kb.location_of("mug"))[:2] == ["Kitchen", "OfficeRoom"]
    assert kb.location_of("cup", "Kitchen") == pytest.approx(kb.location_of("Cup")["Kitchen"])


def test_predicates_agree_with_the_ranking(kb: KnowledgeBase) -> None:
    rooms = [room.name for room in kb.map.rooms]
    utilities = kb.utilities_of(rooms, START)
    assert [u for _, u in utilities] == sorted((u for _, u in utilities), reverse=True)
    assert utilities[0] == ("f3-lab-kitchen", pytest.approx(100.0))
    expected = dict(kb.expected_utilities(kb.location_of("Sandwich"), utilities))
    for row in kb.rank_rooms("Sandwich", START):
        assert expected[row.room] == pytest.approx(row.expected_utility), row.room
        assert kb.utility_of(row.room, START) == pytest.approx(row.utility)


def test_located_at_look_for_at_and_has_type(kb: KnowledgeBase) -> None:
    cup = kb.located_at("cup-f2-kitchen")
    assert cup is not None and cup.z > 3.0  # on a table on floor 2
    assert kb.level_of("cup-f2-kitchen").floor_number == 2
    assert kb.room_of("cup-f2-kitchen").name == "f2-kitchen"
    look = kb.look_for_at("cup-f2-kitchen")
    assert look and all(place.in_front_of == "f2-kitchen-table" for place in look)
    assert kb.look_for_at("f3-lab-kitchen") == kb.map.places_in("f3-lab-kitchen")
    assert kb.look_for_at("f2-kitchen-table") == look
    assert kb.look_for_at(look[0].name) == [look[0]]
    assert kb.has_type("f3-lab-kitchen", "Kitchen") and kb.has_type("f3-lab-kitchen", "LaboratoryRoom")
    assert kb.has_type("f1-restaurant", "RestaurantSpace")
    assert {e.name for e in kb.instances_of("Cup")} >= {"cup-f2-kitchen", "mug-f2-office"}  # a mug is a Cup


def test_an_object_never_seen_has_no_location() -> None:
    ranker = hand_made()
    ranker.map.add_object(ObjectInstance("lost-cup", ("Cup",), Size(0.1, 0.1, 0.1)))
    kb = KnowledgeBase(ranker.map, ranker.location_model)
    assert kb.located_at("lost-cup") is None and kb.look_for_at("lost-cup") == []
    with pytest.raises(NotLocatedError, match="'lost-cup' has no known pose"):
        kb.utility_of("lost-cup", RobotLocation(1, 0.0, 0.0))


def test_unknown_object_term_is_named(kb: KnowledgeBase) -> None:
    with pytest.raises(UnknownTermError, match="unknown object term 'flux capacitor'"):
        kb.rank_rooms("flux capacitor", START)


def test_recorded_experience_moves_the_ranking(tmp_path: Path) -> None:
    kb = KnowledgeBase.load(experience_path=tmp_path / "exp.sqlite", weights={"commonsense": 0.5, "experience": 0.5})
    before = {r.room: r.probability for r in kb.rank_rooms("Sandwich", START)}
    place = next(p.name for p in kb.map.places if p.room == "f2-kitchen")
    for _ in range(20):
        assert kb.record_outcome(SearchOutcome("sandwich", (Sighting(place, "f2-kitchen"),))) == {"f2-kitchen": ["Kitchen"]}
    after = kb.rank_rooms("Sandwich", START)
    probability = {r.room: r.probability for r in after}
    assert after[1].room == "f2-kitchen"  # now second only to the lab-kitchen the robot stands in
    assert probability["f2-kitchen"] > before["f2-kitchen"]
    assert probability["f2-kitchen"] > probability["f3-kitchen"]  # this kitchen, not every kitchen
    places = {r.place: r.probability for r in kb.rank_places("Sandwich", START)}
    assert places[place] == max(p for name, p in places.items() if name.startswith("f2-kitchen"))
    assert kb.experience is not None and kb.experience.observation_count() == 20


def test_a_sighting_in_a_generic_room_counts_once_for_its_type_not_again_through_the_room_type_model(
        tmp_path: Path) -> None:
    """A cup seen in one of ten rooms typed only RoomInAConstruction teaches the store that type; read back into the
    learning model's prior, all ten rooms would take the type's P(ρ|x) from Pexp tuples, which count neither its
    rooms nor the nine sightings in the kitchen, and the sighting would count twice. The learning model starts from
    the room-type model without this building's own tuples and counts the sighting once, at its type, room and site:
    the ten rooms together hold (κ·M + 1)/(κ + N), M their prior share, the room seen (γ + 1)/(10γ + 1) of it."""
    levels = [Level("L1", 1, Pose(0, 0, 0), Size(80, 40, 3))]
    rooms = [Room("k1", ("Kitchen",), "101", "L1", Pose(10, 0), BOX),
             Room("o1", ("OfficeRoom",), "102", "L1", Pose(0, 3), BOX)]
    rooms += [Room(f"g{i}", ("RoomInAConstruction",), f"2{i:02}", "L1", Pose(-5 - 5 * i, -3), BOX) for i in range(10)]
    semantic_map = SemanticMap(MapContents("generic", levels, rooms, [], [], []), HIERARCHY)
    tuples = [LocationTuple("Cup", "Kitchen")] * 4 + [LocationTuple("Cup", "OfficeRoom"),
                                                       LocationTuple("Pen", "OfficeRoom")]
    commonsense = LidstoneModel.from_tuples(tuples)
    kb = KnowledgeBase(semantic_map, LocationModel({"commonsense": commonsense}, hierarchy=HIERARCHY))
    kb.open_experience(tmp_path / "exp.sqlite")
    assert kb.record_outcome(SearchOutcome("Cup", (Sighting("g3", "g3"),))) == {"g3": ["RoomInAConstruction"]}
    for _ in range(9):
        kb.record_outcome(SearchOutcome("Cup", (Sighting("k1", "k1"),)))
    assert "RoomInAConstruction" in kb.location_model.room_types  # the store learned the type
    alone = LocationModel({"commonsense": commonsense}, hierarchy=HIERARCHY)  # the commonsense the store started from
    p = alone.distribution("Cup")
    untyped = alone.unknown_type_probability("Cup")
    generic_prior = 10 * untyped / (p["Kitchen"] + p["OfficeRoom"] + 10 * untyped)
    kappa = kb.learning.room_prior
    generic = (kappa * generic_prior + 1) / (kappa + 10)
    belief = kb.ranker.beliefs("Cup").belief
    index = kb.ranker.sites.index
    assert sum(belief[index[f"g{i}"]] for i in range(10)) == pytest.approx(generic)
    gamma = kb.learning.room_split_prior
    assert belief[index["g3"]] == pytest.approx(generic * (gamma + 1) / (10 * gamma + 1))
    assert belief[index["g0"]] == pytest.approx(generic * gamma / (10 * gamma + 1))


def test_a_room_is_read_by_its_most_specific_type_not_by_one_every_room_is() -> None:
    """Every room of a KnowRob map is a RoomInAConstruction, and some are typed only so; once a source has cups in
    that type (the experience store learns it from a cup seen in such a room), the best of all a room's types would
    give every room that type's probability, and the room-type prior would no longer tell a kitchen from an office.
    Each room keeps its most specific types' probability, and a sighting adds tuples for those alone."""
    levels = [Level("L1", 1, Pose(0, 0, 0), Size(40, 40, 3))]
    rooms = [Room("k1", ("Kitchen",), "101", "L1", Pose(10, 0), BOX),
             Room("o1", ("OfficeRoom",), "102", "L1", Pose(0, 3), BOX),
             Room("g1", ("RoomInAConstruction",), "103", "L1", Pose(0, -3), BOX)]
    semantic_map = SemanticMap(MapContents("generic", levels, rooms, [], [], []), HIERARCHY)
    tuples = [LocationTuple("Cup", "Kitchen")] * 4 + [LocationTuple("Cup", "OfficeRoom"),
                                                       LocationTuple("Pen", "OfficeRoom")] \
        + [LocationTuple("Cup", "RoomInAConstruction")] * 6
    model = LocationModel({"cs": LidstoneModel.from_tuples(tuples)}, hierarchy=HIERARCHY)
    p = model.distribution("Cup")
    assert p["RoomInAConstruction"] > p["Kitchen"] > p["OfficeRoom"]
    probability, _ = Ranker(semantic_map, model, PathCostModel(semantic_map)).type_probabilities("Cup")
    assert probability.tolist() == pytest.approx([p["Kitchen"], p["OfficeRoom"], p["RoomInAConstruction"]])
    kb = KnowledgeBase(semantic_map, model)
    assert kb.room_types_of("k1") == ["Kitchen"] and kb.room_types_of("g1") == ["RoomInAConstruction"]
