"""The mission's blackboard: key names and the plain data the leaves exchange through them.

Every leaf registers only the keys it reads or writes (py_trees blackboard clients with access rights),
so the tree's data flow shows in the dot dumps and a leaf cannot scribble over another's results.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from executive.contract.robot import Detection, LookTarget, PlanarPose, Surface

NAMESPACE = "/mission"

TASK = "task"  # Task: what the user asked for (input)
DESCRIPTION = "description"  # ObjectDescription: the task with possessives replaced by perceptual attributes
SEARCH_SPACE = "search_space"  # SearchSpace: what the current strategy's query found
CANDIDATES = "candidates"  # list[Candidate]: the current strategy's ranking
CANDIDATE = "candidate"  # Candidate: the one being visited
GOAL = "goal"  # PlanarPose: where the navigation subtree drives to
DETECTIONS = "detections"  # list[Detection]: what the last perception returned
SEEN = "seen"  # list[SeenObject]: what the last perception found, with map names
TARGET = "target"  # SeenObject: the object that fits the description
GRASP_PLAN = "grasp_plan"  # GraspPlan
ARM_FAILURE = "arm_failure"  # FailureReason | None: why the last grasp or put-down failed
STANCE = "stance"  # PlanarPose: where the base stands to reach the arm's target (Robot.find_stance)
OPENED = "opened"  # Opening | None: the door or drawer the visit opened and how far (a drawer carries what is in it)
HOLDER = "holder"  # Candidate | None: the visit to the inside the found object lies in, its part closed (opened next)
GIVEN_UP = "given_up"  # list[str]: instances the robot could not grasp; the search goes on past them
DELIVERY = "delivery"  # Delivery: where the object goes (input)
PUT_DOWN = "put_down"  # tuple[float, float, float] | None: the chosen put-down point (the object's bottom)
FAILURE = "failure"  # results.LeafFailure | None: why the last leaf failed
SEARCHED = "searched"  # list[str]: places whose furniture the robot has searched whole (commonsense visits
                       # whose looks covered the top, not those that stopped at the object found);
                       # a look at a known instance's pose searches that view only: it marks the
                       # instance's name, and no place
ATTEMPTS = "attempts"  # list[results.Attempt]: every candidate visited and how it ended
ROOMS_VISITED = "rooms_visited"  # list[str]: rooms searched, in order
FOUND_IN = "found_in"  # str | None: the room the object was found in


@dataclass(frozen=True)
class Task:
    """A fetch or deliver request: the object class and what the user said about it."""

    object_class: str
    owner: str | None = None  # Owns(owner, object_class)
    logo: str | None = None  # a perceptual attribute given directly


@dataclass(frozen=True)
class ObjectDescription:
    """A partial object description in perceptual terms (paper, section II)."""

    object_class: str
    logo: str | None = None
    owner: str | None = None

    def __str__(self) -> str:
        return f"HasLogo({self.object_class}, {self.logo})" if self.logo else self.object_class


@dataclass(frozen=True)
class Delivery:
    """Where to bring the object: a base pose to stand at and the surface to put it on, at `at` if the
    user said where (the robot then goes where it must to reach that point), else at the point of the
    surface nearest to where the robot stands that is free and within the arm's reach."""

    stand: PlanarPose
    surface: Surface
    at: tuple[float, float, float] | None = None

    @property
    def put_down(self) -> tuple[float, float, float]:
        """The point asked for, else the surface's centre: what the delivery names, before the robot
        chooses where on the surface it goes."""
        return self.at if self.at is not None else self.surface.centre


@dataclass(frozen=True)
class SearchSpace:
    """What a strategy's query yields before ranking.

    kind "instances": known instances that fit the description (`instances`), with the ones that contradict
    it in `skipped`; kind "places": P(room type | object class) in `room_types`; kind "remaining": every place
    not searched yet (searched last, nearest first: those of rooms no location model gave a probability);
    kind "belief": the places by the unified belief, with the known objects that fit in `instances`.
    """

    kind: str
    object_class: str
    instances: tuple[str, ...] = ()
    fulfilling: frozenset[str] = frozenset()
    skipped: tuple[str, ...] = ()
    room_types: tuple[tuple[str, float], ...] = ()
    insides: bool = False  # commonsense: the containers' insides are candidates too (opened to be searched)


@dataclass(frozen=True)
class Candidate:
    """One location to search: where to stand, what to look at, and why it ranks where it does."""

    name: str  # the instance (kind "instance") or the place (kind "place")
    kind: str
    place: str  # the lookForAt place the robot searches from
    room: str | None
    stand: PlanarPose
    target: LookTarget  # the top of the furniture the place faces (the robot plans its looks over it), or a
                        # point: a known instance's pose, or ahead of a place that faces nothing
    probability: float
    utility: float
    expected_utility: float
    path_cost: float
    instance: str | None = None
    room_type: str | None = None

    def row(self) -> dict[str, Any]:
        """The candidate as an event-log row."""
        return {"name": self.name, "kind": self.kind, "place": self.place, "room": self.room, "floor": self.stand.floor,
                "room_type": self.room_type, "probability": round(self.probability, 6),
                "utility": round(self.utility, 6), "expected_utility": round(self.expected_utility, 6),
                "path_cost": round(self.path_cost, 4)}


@dataclass(frozen=True)
class SeenObject:
    """A detection together with the map individual it was recorded as."""

    name: str
    detection: Detection
