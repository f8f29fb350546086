"""The location a user picked (the paper's interactive mode, section V-B): searched before the strategy's order.

With `MissionSpec.first` set, the search selector gets one more strategy in front of the others,

    Strategy (picked location) = Sequence[ Rank the picked location, VisitInOrder(visit one candidate) ]

whose only candidate is the picked place or known instance, ranked as the tree ranks it anywhere else
(trees/queries.py::rank_candidates, from the robot's pose). If the object is not there, the selector goes on
with the usual strategies; the picked place is searched by then, so they do not visit it again.
"""
from __future__ import annotations

import py_trees
from py_trees.common import Status

from executive.contract.results import FailureReason
from knowledge.model import ObjectInstance, Place
from knowledge.semantic_map import UnknownTermError
from trees import blackboard_keys as keys
from trees.base import ContextLeaf
from trees.queries import rank_candidates
from trees.strategies import ThenSubtree, VisitInOrder, visit_subtree

PICKED = "picked location"  # the strategy name its attempts carry in the report


class RankPickedLocation(ContextLeaf):
    """The picked location as the only candidate: a place (searched with its room's P(ρ|x)) or a known
    instance of the described class (its best lookForAt place). Fails, saying why, when it is neither or the
    robot cannot reach it; the search then goes on without it."""

    def __init__(self, location: str, name: str = "Rank the picked location"):
        super().__init__(name, reads=[keys.DESCRIPTION, keys.SEARCHED], writes=[keys.SEARCH_SPACE, keys.CANDIDATES])
        self.location = location

    def update(self) -> Status:
        description: keys.ObjectDescription = self.bb.get(keys.DESCRIPTION)
        wanted = description.object_class
        try:
            entity = self.context.semantic_map.entity(self.location)
        except UnknownTermError as error:
            return self.fail(FailureReason.NOT_A_CANDIDATE, str(error))
        if isinstance(entity, Place):
            space = keys.SearchSpace("places", wanted)
        elif isinstance(entity, ObjectInstance) and self.context.kb.has_type(entity.name, wanted):
            space = keys.SearchSpace("instances", wanted, (entity.name,))
        else:
            return self.fail(FailureReason.NOT_A_CANDIDATE, f"{self.location} is neither a place nor a known {wanted}")
        ranked = rank_candidates(self.context, space, self.context.robot.pose(), self.read(keys.SEARCHED, ()))
        candidates = [c for c in ranked if c.name == self.location]
        self.context.events.emit("decision", leaf=self.name, decision="picked location", location=self.location,
                                 candidates=[c.row() for c in candidates])
        if not candidates:
            return self.fail(FailureReason.NOT_A_CANDIDATE, f"{self.location}: out of reach, or in a room of no type where "
                                                f"{wanted} is expected")
        self.bb.set(keys.SEARCH_SPACE, space)
        self.bb.set(keys.CANDIDATES, candidates)
        self.feedback_message = f"{self.location} first (EU {candidates[0].expected_utility:.4f})"
        return Status.SUCCESS


def picked_subtree(location: str, then: ThenSubtree | None = None) -> py_trees.behaviour.Behaviour:
    """Search the picked location, and only it (`then`: what the visit does once the object is found)."""
    label = "Picked location"
    return py_trees.composites.Sequence(f"Strategy ({PICKED})", memory=True, children=[
        RankPickedLocation(location),
        VisitInOrder(f"{label} / visit", visit_subtree(label, then), PICKED),
    ])
