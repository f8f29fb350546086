"""The fetch-and-deliver mission tree (paper, section II):

    Sequence[ Start mission, Resolve task description,
              Search (try in order; each visit that finds the object fetches it: grasp, moving the base
                      to a stance that reaches, and if nothing reaches, give up on it and search on),
              Bring it back (go to, elevator where needed),
              Put down (on the delivery surface; move the base and retry) ]
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import py_trees
from py_trees.common import Status

from trees import blackboard_keys as keys
from trees.base import ContextLeaf
from trees.manipulation import fetch_subtree, grasp_subtree, put_down_subtree
from trees.motion import go_to
from trees.picked import picked_subtree
from trees.queries import DEFAULT_ORDER
from trees.strategies import DEFAULT_STRATEGY, search_subtree
from trees.task import ResolveTaskDescription


@dataclass(frozen=True)
class MissionSpec:
    """Everything the tree's shape and inputs depend on."""

    task: keys.Task
    delivery: keys.Delivery
    strategy: str = DEFAULT_STRATEGY
    greedy: bool = False
    max_base_moves: int = 2
    order: str = DEFAULT_ORDER  # the commonsense strategy's visiting order (trees.queries.ORDER_NAMES)
    truth_places: tuple[str, ...] = ()  # where the oracle order looks first: places facing the object
    first: str | None = None  # a place or known instance to search before the strategy's order (trees/picked.py)
    insides: bool = False  # commonsense searches the containers' insides too, opening and closing them


class StartMission(ContextLeaf):
    """Write the mission's inputs and empty records to the blackboard, so that every run starts clean."""

    def __init__(self, spec: MissionSpec, name: str = "Start mission"):
        super().__init__(name, writes=[keys.TASK, keys.DELIVERY, keys.ATTEMPTS, keys.ROOMS_VISITED, keys.SEARCHED,
                                       keys.FOUND_IN, keys.ARM_FAILURE, keys.TARGET, keys.GIVEN_UP, keys.PUT_DOWN,
                                       keys.STANCE, keys.OPENED, keys.HOLDER])
        self.spec = spec

    def update(self) -> Status:
        for key, value in ((keys.TASK, self.spec.task), (keys.DELIVERY, self.spec.delivery), (keys.ATTEMPTS, []),
                           (keys.ROOMS_VISITED, []), (keys.SEARCHED, []), (keys.FOUND_IN, None),
                           (keys.ARM_FAILURE, None), (keys.TARGET, None), (keys.FAILURE, None), (keys.GIVEN_UP, []),
                           (keys.PUT_DOWN, None), (keys.STANCE, None), (keys.OPENED, None), (keys.HOLDER, None)):
            self.bb.set(key, value)
        task = self.spec.task
        self.context.events.emit("mission", leaf=self.name, object_class=task.object_class, owner=task.owner,
                                 logo=task.logo, strategy=self.spec.strategy, greedy=self.spec.greedy,
                                 order=self.spec.order, first=self.spec.first)
        self.feedback_message = f"fetch {task.object_class}" + (f" of {task.owner}" if task.owner else "")
        return Status.SUCCESS


def return_subtree(delivery: keys.Delivery) -> py_trees.behaviour.Behaviour:
    """Go back to the delivery pose, by elevator where it is on another floor."""
    return py_trees.composites.Sequence("Bring it back", memory=True, children=[
        py_trees.behaviours.SetBlackboardVariable("Set goal to the delivery pose", f"{keys.NAMESPACE}/{keys.GOAL}",
                                                  delivery.stand, overwrite=True),
        go_to("Return"),
    ])


def mission_search(spec: MissionSpec) -> py_trees.behaviour.Behaviour:
    """The strategy's search selector, with the picked location's strategy in front where `first` names one."""
    search = search_subtree(spec.strategy, spec.greedy, spec.order, spec.truth_places, fetch(spec), spec.insides)
    if spec.first is not None:
        assert isinstance(search, py_trees.composites.Composite)
        search.insert_child(picked_subtree(spec.first, fetch(spec)), 0)
    return search


class MissionTree(py_trees.trees.BehaviourTree):
    """py_trees' tree, less the walk of every behaviour its tick makes after ticking them for visitors that want the
    whole tree (`full`): with none, as a mission's (it watches statuses by a post-tick handler), a tree of a mission's
    150 behaviours ticked thousands of times spends more in that walk than in its own composites."""

    def tick(self, pre_tick_handler: Callable[[py_trees.trees.BehaviourTree], None] | None = None,
             post_tick_handler: Callable[[py_trees.trees.BehaviourTree], None] | None = None) -> None:
        if any(visitor.full for visitor in self.visitors):
            super().tick(pre_tick_handler, post_tick_handler)
            return
        for handler in (pre_tick_handler, *self.pre_tick_handlers):
            if handler is not None:
                handler(self)
        for visitor in self.visitors:
            visitor.initialise()
        for node in self.root.tick():
            for visitor in self.visitors:
                node.visit(visitor)
        for visitor in self.visitors:
            visitor.finalise()
        for handler in (*self.post_tick_handlers, post_tick_handler):
            if handler is not None:
                handler(self)
        self.count += 1


def build_mission_tree(spec: MissionSpec) -> py_trees.behaviour.Behaviour:
    task = spec.task
    title = f"Fetch {task.object_class}" + (f" of {task.owner}" if task.owner else "")
    return py_trees.composites.Sequence(title, memory=True, children=[
        StartMission(spec),
        ResolveTaskDescription(),
        mission_search(spec),
        return_subtree(spec.delivery),
        put_down_subtree(spec.max_base_moves),
    ])


def fetch(spec: MissionSpec):
    """What a visit does once it has found the object: fetch it (a fresh subtree for each strategy)."""
    return lambda: fetch_subtree(spec.max_base_moves)


def named_subtrees(spec: MissionSpec) -> dict[str, py_trees.behaviour.Behaviour]:
    """The mission and its reusable subtrees, by file stem, for the tree dumps."""
    return {
        "mission": build_mission_tree(spec),
        "search": mission_search(spec),
        "go_to_with_elevator": go_to("Go to"),
        "grasp_with_retry": grasp_subtree(spec.max_base_moves),
        "put_down_with_retry": put_down_subtree(spec.max_base_moves),
    }
