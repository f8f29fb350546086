"""The server's view of its world: the scenario resolved against its knowledge, the location lists, the trees.

Everything here runs in one worker thread of the server (`KNOWLEDGE_THREAD`): the knowledge base holds an
SQLite connection (the experience store it shares with the missions), which belongs to the thread that opened
it, and the rankings are not meant to run twice at once. After each mission the knowledge is loaded again, so
the next list reflects what the robot saw.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace
from typing import Any

import py_trees

from executive.contract.robot import PlanarPose
from executive.mission.scenario import MissionSetup, check_location, open_experience, resolve
from executive.web.locations import Location, possible_locations, resolve_object
from executive.web.missions import WorldSource
from knowledge.predicates import KnowledgeBase
from trees.blackboard_keys import Task
from trees.mission import build_mission_tree

log = logging.getLogger(__name__)


def tree_structure(behaviour: py_trees.behaviour.Behaviour) -> dict[str, Any]:
    """A behaviour tree as nested {name, type, children}; the runner's status events name the behaviours."""
    return {"name": behaviour.name, "type": type(behaviour).__name__,
            "children": [tree_structure(child) for child in behaviour.children]}


@dataclass
class World:
    """The scenario (with the server's overrides) resolved against its knowledge base."""

    source: WorldSource
    kb: KnowledgeBase
    setup: MissionSetup
    clock: float  # when the knowledge was loaded (s since the epoch): the time the lists' beliefs are for
    lists: dict[tuple[str, str], list[Location]] = field(default_factory=dict, repr=False)

    @classmethod
    def load(cls, source: WorldSource) -> "World":
        """Load and check everything (ScenarioError naming the file and line for bad input)."""
        scenario = source.load()
        kb = KnowledgeBase.load(scenario.map_path, scenario.commonsense_path)
        setup = resolve(scenario, kb)
        assert source.experience is not None
        open_experience(scenario, kb, source.experience)
        kb.location_model.object_classes()  # read the store now: later queries need no SQLite
        return cls(source, kb, setup, time.time())

    def close(self) -> None:
        if self.kb.experience is not None:
            self.kb.experience.close()

    @property
    def start(self) -> PlanarPose:
        return self.setup.start

    def concept(self, term: str) -> str:
        return resolve_object(self.kb, term)

    def locations(self, concept: str, order: str) -> list[Location]:
        """The list from the start, with the beliefs at the load's time (cached: the start is fixed, and the
        knowledge changes only by a reload, after every mission)."""
        key = (concept, order)
        if key not in self.lists:
            self.lists[key] = possible_locations(self.kb, concept, self.start, order, self.clock,
                                                 self.setup.scenario.strategy)
        return self.lists[key]

    def mission_tree(self, concept: str, location: str | None, order: str) -> dict[str, Any]:
        """The tree the mission will tick, as the page draws it."""
        if location is not None:
            check_location(self.kb.map, location)
        spec = replace(self.setup.mission_spec(order=order, first=location), task=Task(concept))
        return tree_structure(build_mission_tree(spec))

    def info(self) -> dict[str, Any]:
        scenario, start = self.setup.scenario, self.start
        return {"scenario": scenario.name, "building": self.kb.map.name,
                "floors": sorted(level.floor_number for level in self.kb.map.levels),
                "start": {"floor": start.floor, "x": start.x, "y": start.y, "yaw": start.yaw},
                "strategy": scenario.strategy, "greedy": scenario.greedy, "default_order": scenario.order}
