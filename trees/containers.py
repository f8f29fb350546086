"""Searching inside a container: open its door or drawer, look in, take what was found, close it again.

A candidate whose target is a container's inside (ContainerInside: a closed cupboard behind one of its doors, a
drawer) is visited as any other, with the part opened before the looks and closed again when the robot leaves,
whether it found the object (after taking it out) or not: the world as the robot found it. For a candidate on a top
the leaves do nothing, so both strategies visit every candidate with the same subtree (strategies.visit_subtree).
"""
from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import Status

from executive.contract.robot import ContainerInside, RobotAction
from trees import blackboard_keys as keys
from trees.base import RobotActionLeaf


class _ContainerLeaf(RobotActionLeaf):
    """Open or close the part whose inside the candidate is (nothing to do for another candidate)."""

    verb = ""
    done = ""  # the decision logged once it succeeded

    def __init__(self, name: str):
        super().__init__(name, reads=[keys.CANDIDATE])

    def start(self) -> RobotAction | Status:
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        if not isinstance(candidate.target, ContainerInside):
            return Status.SUCCESS
        part = candidate.target.part
        self.doing = f"{self.verb}ing {part}"
        self.context.events.emit("action", leaf=self.name, action=self.verb, part=part)
        return getattr(self.context.robot, self.verb)(part)

    def succeeded(self, result: Any) -> Status:
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        if result is not None:
            self.context.events.emit("decision", leaf=self.name, decision=self.done, candidate=candidate.name,
                                     part=result.part, value=round(result.value, 4), needed=round(result.needed, 4))
        return Status.SUCCESS


class OpenContainer(_ContainerLeaf):
    verb, done = "open", "opened"


class CloseContainer(_ContainerLeaf):
    verb, done = "close", "closed"


def inside_visit(label: str, looking: list[py_trees.behaviour.Behaviour]) -> list[py_trees.behaviour.Behaviour]:
    """What a visit does where it stands: open (if the candidate is an inside), then `looking` (look, record,
    check, take); the part closed again after it, whether it succeeded or not (after an open that stopped short
    too: a part stuck half way is left as closed as the robot can get it)."""
    missed = py_trees.composites.Sequence(f"{label} / after a miss", memory=True, children=[
        CloseContainer(f"{label} / close after a miss"),
        py_trees.behaviours.Failure(f"{label} / the visit missed"),
    ])
    return [
        py_trees.composites.Selector(f"{label} / open, look, take", memory=True, children=[
            py_trees.composites.Sequence(f"{label} / open and look", memory=True, children=[
                OpenContainer(f"{label} / open"), *looking]),
            missed,
        ]),
        CloseContainer(f"{label} / close on leaving"),
    ]
