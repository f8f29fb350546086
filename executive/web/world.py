"""The server's view of its world: the scenario resolved against its knowledge, the location lists, the trees.

Everything here runs in one worker thread of the server (`KNOWLEDGE_THREAD`): the knowledge base holds an
SQLite connection (the experience store it shares with the missions), which belongs to the thread that opened
it, and the rankings are not meant to run twice at once. After each mission the knowledge is loaded again, so
the next list reflects what the robot saw.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace
from typing import Any

import py_trees

from executive.contract.robot import PlanarPose
from executive.mission.scenario import MissionSetup, check_location, mission_start, open_experience, resolve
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
    clock: float  # the time the lists' beliefs are for: when the next mission would start on its clock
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
        return cls(source, kb, setup, mission_start(scenario, kb))

    def close(self) -> None:
        if self.kb.experience is not None:
            self.kb.experience.close()

    @property
    def start(self) -> PlanarPose:
        return self.setup.start

    def concept(self, term: str) -> str:
        return resolve_object(self.kb, term)

    def locations(self, concept: str, order: str, start: str | None = None) -> list[Location]:
        """The list from the scenario's start or place `start`, with the beliefs at the world's clock (cached: the
        knowledge changes only by a reload, after every mission)."""
        key = (concept, order, start or "")
        if key not in self.lists:
            self.lists[key] = possible_locations(self.kb, concept, self.start_at(start), order, self.clock,
                                                 self.setup.scenario.strategy)
        return self.lists[key]

    def start_at(self, place: str | None) -> PlanarPose:
        """Where the robot starts: the scenario's start, or standing at a place of the map."""
        if place is None:
            return self.start
        pose = self.kb.map.entity(place).pose
        return PlanarPose(self.kb.level_of(place).floor_number, pose.x, pose.y, pose.yaw)

    def place_names(self) -> frozenset[str]:
        return frozenset(place.name for place in self.kb.map.places)

    def places(self) -> list[dict[str, Any]]:
        """The map's places to start or deliver at: where they are and what they face, for the lists and the plan."""
        rooms = {room.name: room for room in self.kb.map.rooms}
        return [{"name": p.name, "floor": self.kb.map.level(p.level).floor_number, "room": p.room,
                 "room_number": rooms[p.room].room_number if p.room in rooms else None, "faces": p.in_front_of,
                 "x": round(p.pose.x, 3), "y": round(p.pose.y, 3)}
                for p in sorted(self.kb.map.places, key=lambda p: (p.level, p.room or "", p.name))]

    def mission_tree(self, concept: str, location: str | None, order: str) -> dict[str, Any]:
        """The tree the mission will tick, as the page draws it."""
        if location is not None:
            check_location(self.kb.map, location)
        spec = replace(self.setup.mission_spec(order=order, first=location), task=Task(concept))
        return tree_structure(build_mission_tree(spec))

    def _place_at(self, pose: PlanarPose) -> str | None:
        """The map's place the robot stands at (the scenario's start), if it stands at one."""
        return next((p.name for p in self.kb.map.places if self.kb.map.level(p.level).floor_number == pose.floor
                     and abs(p.pose.x - pose.x) < 1e-6 and abs(p.pose.y - pose.y) < 1e-6), None)

    def info(self) -> dict[str, Any]:
        scenario, start = self.setup.scenario, self.start
        return {"scenario": scenario.name, "building": self.kb.map.name,
                "floors": sorted(level.floor_number for level in self.kb.map.levels),
                "start": {"floor": start.floor, "x": start.x, "y": start.y, "yaw": start.yaw},
                "start_place": self._place_at(start), "places": self.places(),
                "strategy": scenario.strategy, "greedy": scenario.greedy, "default_order": scenario.order}
