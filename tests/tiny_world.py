"""A tiny hand-built two-floor map and knowledge base for fast tests of the tree logic.

Floor 1 (z = 0): a kitchen (table, place in front) east of the elevator and an office (desk) west of it.
Floor 2 (z = 3): a kitchen (counter) and a restaurant (counter). Cups: cup-k1 on the floor-1 kitchen table,
cup-o1 on the office desk, cup-k2 on the floor-2 counter with a known "chevron" logo. Michael's logo is
"orbit". Commonsense: cups mostly in kitchens, sandwiches mostly in restaurants, pens in offices.
`corridor_kb` is a one-floor row of kitchens instead, for orderings that depend on distances only.
"""
from __future__ import annotations

from pathlib import Path

import py_trees
import pytest
from py_trees.common import Status

from executive.contract.robot import PlanarPose, Surface
from knowledge.commonsense import LidstoneModel, LocationTuple
from knowledge.experience import ExperienceStore
from knowledge.location_model import LocationModel
from knowledge.model import (Elevator, Furniture, Level, MapContents, ObjectInstance, PerceptionEvent, Person, Place,
                             Pose, Room, Size)
from knowledge.predicates import KnowledgeBase
from knowledge.semantic_map import SemanticMap, TypeHierarchy
from knowledge.terms import TermTable
from trees import blackboard_keys as keys
from trees.context import MissionContext

CUP = Size(0.09, 0.09, 0.11)
TABLE_HEIGHT = 0.74


def _hierarchy() -> TypeHierarchy:
    chains = {
        "Cup": ["Container"], "Sandwich": ["FoodOrDrink"], "Kitchen": ["RoomInAConstruction"],
        "OfficeRoom": ["RoomInAConstruction"], "RestaurantSpace": ["RoomInAConstruction"],
        "BedRoom": ["RoomInAConstruction"],
        "FastFoodRestaurantSpace": ["RestaurantSpace", "RoomInAConstruction"], "Table": ["Furniture"],
        "Desk": ["Furniture"], "CounterTop": ["Furniture"], "RoomInAConstruction": [], "Furniture": [],
        "Container": [], "FoodOrDrink": [], "Pen": [], "Place": [], "Person": [], "Elevator": [],
        "LevelOfAConstruction": [],
    }
    return TypeHierarchy({name: frozenset([name, *ups]) for name, ups in chains.items()})


def _room_with(name: str, types: tuple[str, ...], level: str, z: float, x: float, furniture: str,
               furniture_type: str) -> tuple[Room, Furniture, Place]:
    room = Room(name, types, None, level, Pose(x, 0.0, z + 1.5), Size(4.0, 4.0, 3.0))
    table = Furniture(furniture, (furniture_type,), name, level, Pose(x, 1.0, z + TABLE_HEIGHT / 2),
                      Size(0.8, 0.8, TABLE_HEIGHT))
    place = Place(f"{furniture}-south", name, level, Pose(x, 0.15, z, 1.5708), in_front_of=furniture)
    return room, table, place


def _cup_on(furniture: Furniture, name: str, logo: str | None = None) -> tuple[ObjectInstance, PerceptionEvent]:
    top = furniture.pose.z + furniture.size.height / 2
    pose = Pose(furniture.pose.x, furniture.pose.y, top + CUP.height / 2)
    return ObjectInstance(name, ("Cup",), CUP, logo=logo), PerceptionEvent(f"seen-{name}", name, pose, 1.0e9)


def tiny_map(with_cups: bool = True) -> SemanticMap:
    levels = [Level("L1", 1, Pose(0.0, 0.0, 0.0), Size(30.0, 10.0, 3.0)),
              Level("L2", 2, Pose(0.0, 0.0, 3.0), Size(30.0, 10.0, 3.0))]
    parts = [_room_with("kitchen1", ("Kitchen",), "L1", 0.0, 5.0, "table-k1", "Table"),
             _room_with("office1", ("OfficeRoom",), "L1", 0.0, -8.0, "desk-o1", "Desk"),
             _room_with("kitchen2", ("Kitchen",), "L2", 3.0, 5.0, "counter-k2", "CounterTop"),
             _room_with("restaurant2", ("FastFoodRestaurantSpace",), "L2", 3.0, -8.0, "counter-r2", "CounterTop")]
    elevators = [Elevator(f"E-{level.name}", level.name, "E", Pose(0.0, 3.0, level.pose.z), Size(2.0, 2.0, 2.4))
                 for level in levels]
    contents = MapContents("tiny", levels=levels, rooms=[p[0] for p in parts], elevators=elevators,
                           furniture=[p[1] for p in parts], places=[p[2] for p in parts],
                           people=[Person("Michael", logo="orbit", workplace="office1"),
                                   Person("Anna", logo="stripes")])
    if with_cups:
        by_name = {f.name: f for f in contents.furniture}
        for furniture, name, logo in (("table-k1", "cup-k1", None), ("desk-o1", "cup-o1", None),
                                      ("counter-k2", "cup-k2", "chevron")):
            instance, event = _cup_on(by_name[furniture], name, logo)
            contents.objects.append(instance)
            contents.events.append(event)
    return SemanticMap(contents, _hierarchy())


TUPLES = ([LocationTuple("Cup", "Kitchen")] * 6 + [LocationTuple("Cup", "OfficeRoom")] * 2
          + [LocationTuple("Sandwich", "RestaurantSpace")] * 6 + [LocationTuple("Sandwich", "Kitchen")] * 2
          + [LocationTuple("Fork", "Kitchen"), LocationTuple("Fork", "RestaurantSpace")]
          + [LocationTuple("Pen", "OfficeRoom")] * 6)


def corridor_map(xs: list[float], bedrooms: tuple[float, ...] = ()) -> SemanticMap:
    """One floor with a kitchen (table, place) centred at each x: room-0, room-1, ...; and a bedroom (a room type
    the commonsense tuples never name; nightstand, place) at each of `bedrooms`: bedroom-0, ..."""
    level = Level("L1", 1, Pose(0.0, 0.0, 0.0), Size(60.0, 10.0, 3.0))
    parts = [_room_with(f"room-{i}", ("Kitchen",), "L1", 0.0, x, f"table-{i}", "Table") for i, x in enumerate(xs)]
    parts += [_room_with(f"bedroom-{i}", ("BedRoom",), "L1", 0.0, x, f"nightstand-{i}", "Table")
              for i, x in enumerate(bedrooms)]
    contents = MapContents("corridor", levels=[level], rooms=[p[0] for p in parts], furniture=[p[1] for p in parts],
                           places=[p[2] for p in parts])
    return SemanticMap(contents, _hierarchy())


def _kb(semantic_map: SemanticMap, experience_path: Path | None) -> KnowledgeBase:
    sources = {"commonsense": LidstoneModel.from_tuples(TUPLES)}
    experience = None
    if experience_path is not None:
        experience = ExperienceStore(experience_path, TUPLES)
        sources["experience"] = experience
    model = LocationModel(sources, hierarchy=semantic_map.hierarchy)
    return KnowledgeBase(semantic_map, model, terms=TermTable({}), experience=experience)


def tiny_kb(with_cups: bool = True, experience_path: Path | None = None) -> KnowledgeBase:
    return _kb(tiny_map(with_cups), experience_path)


def corridor_kb(xs: list[float], bedrooms: tuple[float, ...] = (), experience_path: Path | None = None) -> KnowledgeBase:
    return _kb(corridor_map(xs, bedrooms), experience_path)


def on_top(kb: KnowledgeBase, furniture: str, dx: float = 0.0) -> tuple[float, float, float]:
    """The centre of a cup standing on that furniture's top, `dx` off its middle (what perception reports)."""
    f = kb.map.entity(furniture)
    return (f.pose.x + dx, f.pose.y, f.pose.z + f.size.height / 2 + CUP.height / 2)


START = PlanarPose(1, 0.0, 0.0, 0.0)
# A side table in front of the start (not in the map: the delivery names a surface, the map need not know it)
SIDE_TABLE = Surface("side-table", (0.7, 0.0, 0.75), (0.4, 0.6))
DELIVERY = keys.Delivery(START, SIDE_TABLE, at=(0.5, 0.0, 0.75))


def write_board(**values: object) -> None:
    """Write blackboard keys of the mission namespace, as the leaves before a leaf under test would."""
    client = py_trees.blackboard.Client(name="test")
    for key, value in values.items():
        client.register_key(f"{keys.NAMESPACE}/{key}", access=py_trees.common.Access.WRITE)
        client.set(f"{keys.NAMESPACE}/{key}", value)


def read_board(key: str) -> object:
    client = py_trees.blackboard.Client(name="test-reader")
    client.register_key(f"{keys.NAMESPACE}/{key}", access=py_trees.common.Access.READ)
    return client.get(f"{keys.NAMESPACE}/{key}")


def tick_until_done(behaviour: py_trees.behaviour.Behaviour, max_ticks: int = 200) -> tuple[Status, int]:
    """Tick a behaviour (leaf or subtree) until it leaves RUNNING; returns the status and the ticks taken."""
    for ticks in range(1, max_ticks + 1):
        behaviour.tick_once()
        if behaviour.status not in (Status.RUNNING, Status.INVALID):
            return behaviour.status, ticks
    raise AssertionError(f"{behaviour.name} still {behaviour.status} after {max_ticks} ticks")


def set_up(behaviour: py_trees.behaviour.Behaviour, context: MissionContext) -> py_trees.behaviour.Behaviour:
    """setup(context=...) on every behaviour of a subtree, as BehaviourTree.setup would."""
    for node in behaviour.iterate():
        node.setup(context=context)
    return behaviour


@pytest.fixture(autouse=True)
def clean_blackboard():
    """py_trees' blackboard is process-global: every test starts and ends with an empty one."""
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()
