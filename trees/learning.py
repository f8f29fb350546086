"""What a visit teaches the experience store: sightings (RecordObservations) and misses (RecordMisses).

Both go through KnowledgeBase.record_outcome, the one learning call (`eval --learn` makes it too), under
the knowledge base's mission label, so the store knows which misses a later sighting in the same mission
explains (knowledge/building_model.py).
"""
from __future__ import annotations

import logging
from typing import Collection, Sequence

import py_trees
from py_trees.common import Access, Status

from executive.contract.results import FailureReason, LeafFailure
from knowledge.building_model import SearchOutcome, Sighting
from knowledge.model import Pose
from trees import blackboard_keys as keys
from trees.base import UsesContext
from trees.context import MissionContext

log = logging.getLogger(__name__)


def record_sightings(context: MissionContext, candidate: keys.Candidate, seen: Sequence[keys.SeenObject],
                     known: Collection[str], now: float) -> list[str]:
    """Record each object seen as a sighting at `now` (the mission's clock): of the object itself, at the site it
    stands at, for the `known` ones (the map's, or identified by their logo); from the candidate's place for
    the others. Returns the room types Pexp learned (none without an experience store or a room)."""
    kb = context.kb
    if kb.experience is None or candidate.room is None or not seen:
        return []
    recorded: list[str] = []
    for object_class in dict.fromkeys(item.detection.object_class for item in seen):
        sightings = tuple(_sighting(context, candidate, item, item.name in known) for item in seen
                          if item.detection.object_class == object_class)
        recorded = kb.record_outcome(SearchOutcome(object_class, sightings, time=now)).get(candidate.room, [])
    return recorded


def _sighting(context: MissionContext, candidate: keys.Candidate, item: keys.SeenObject, known: bool) -> Sighting:
    kb = context.kb
    if known:
        x, y, z = item.detection.position
        site = kb.site_of(Pose(x, y, z), getattr(kb.map.entity(item.name), "size", None))
        if site is not None:
            sites = kb.ranker.sites
            return Sighting(site, sites.rooms[sites.index[site]], item.name, item.detection.logo)
    return Sighting(candidate.place, candidate.room)


class RecordMisses(UsesContext, py_trees.decorators.Decorator):
    """Passes its child's status on; when the child (Perceive) fails "not detected" on a commonsense place,
    records the miss: the described class was not seen from there, with the detector's reliability at the
    distances from where the robot stands to the surface it searched (KnowledgeBase.miss_at). A look at a
    known instance's pose searches that one view only and teaches nothing about the place."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour):
        super().__init__(name, child)
        self.bb = self.attach_blackboard_client(name=name, namespace=keys.NAMESPACE)
        for key in (keys.CANDIDATE, keys.DESCRIPTION, keys.FAILURE):
            self.bb.register_key(key, access=Access.READ)

    def update(self) -> Status:
        status = self.decorated.status
        if status == Status.FAILURE:
            self._record_miss()
        self.feedback_message = self.decorated.feedback_message
        return status

    def _record_miss(self) -> None:
        failure: LeafFailure | None = self.bb.get(keys.FAILURE)
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        kb = self.context.kb
        if failure is None or failure.reason is not FailureReason.NOT_DETECTED or candidate.kind != "place" \
                or kb.experience is None:
            return
        description: keys.ObjectDescription = self.bb.get(keys.DESCRIPTION)
        pose = self.context.robot.pose()
        miss = kb.miss_at(candidate.place, (pose.x, pose.y), description.object_class)
        kb.record_outcome(SearchOutcome(description.object_class, misses=(miss,), time=self.context.clock()))
        self.context.events.emit("miss", leaf=self.name, candidate=candidate.name, room=candidate.room,
                                 object_class=description.object_class, distance=round(miss.distance, 3),
                                 reliability=round(miss.reliability, 4))
