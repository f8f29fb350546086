"""Searching inside a container: open its door or drawer, look in, take what was found, close it again.

A candidate whose target is a container's inside (ContainerInside: a closed cupboard behind one of its doors, a
drawer) is visited as any other, with the part opened before the looks and closed again when the robot leaves,
whether it found the object (after taking it out) or not: the world as the robot found it. A part that will not
close on leaving is tried again from the stance that opened it and, failing that, left open and reported so: the
object in the hand is delivered all the same. For a candidate on a top
the leaves do nothing, so both strategies visit every candidate with the same subtree (strategies.visit_subtree).
An object found, from any view, in the inside of a part the visit did not open is taken out the same way: the visit
to that inside comes next (CheckNotShutIn).
"""
from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import Status

from executive.contract.results import FailureReason
from executive.contract.robot import ContainerInside, RobotAction
from knowledge.insides import inside_holding
from knowledge.model import Pose
from trees import blackboard_keys as keys
from trees.base import ContextLeaf, RobotActionLeaf
from trees.queries import holder_candidate

LEFT_OPEN = "left open"  # the decision LeaveOpen logs (the mission report's left_open is read from it)


class _ContainerLeaf(RobotActionLeaf):
    """Open or close the part whose inside the candidate is (nothing to do for another candidate)."""

    verb = ""  # the Robot's action
    gerund = ""  # what the feedback says it is doing
    done = ""  # the decision logged once it succeeded
    leaves_open = False  # the part stands open after it: OPENED says how far

    def __init__(self, name: str):
        super().__init__(name, reads=[keys.CANDIDATE], writes=[keys.OPENED])

    def start(self) -> RobotAction | Status:
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        if not isinstance(candidate.target, ContainerInside):
            return Status.SUCCESS
        part = candidate.target.part
        self.doing = f"{self.gerund} {part}"
        self.context.events.emit("action", leaf=self.name, action=self.verb, part=part)
        return self.act(part)

    def act(self, part: str) -> RobotAction:
        return getattr(self.context.robot, self.verb)(part)

    def succeeded(self, result: Any) -> Status:
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        if result is not None:
            self.bb.set(keys.OPENED, result if self.leaves_open else None)
            self.context.events.emit("decision", leaf=self.name, decision=self.done, candidate=candidate.name,
                                     part=result.part, value=round(result.value, 4), needed=round(result.needed, 4))
        return Status.SUCCESS


class OpenContainer(_ContainerLeaf):
    verb, gerund, done, leaves_open = "open", "opening", "opened", True


class CloseContainer(_ContainerLeaf):
    """Close the part; `from_opening_stance`: only from the stance that opened it (Robot.close)."""

    verb, gerund, done = "close", "closing", "closed"

    def __init__(self, name: str, from_opening_stance: bool = False):
        super().__init__(name)
        self.from_opening_stance = from_opening_stance

    def act(self, part: str) -> RobotAction:
        return self.context.robot.close(part, self.from_opening_stance)


class LeaveOpen(ContextLeaf):
    """The part would not close, from where the robot chose nor from the stance that opened it: it is left open and
    the visit goes on (what was taken out is delivered; the mission report lists the part, from this event)."""

    def __init__(self, name: str):
        super().__init__(name, reads=[keys.CANDIDATE])

    def update(self) -> Status:
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        failure = self.read(keys.FAILURE)
        part = candidate.target.part if isinstance(candidate.target, ContainerInside) else None
        self.context.events.emit("decision", leaf=self.name, decision=LEFT_OPEN, candidate=candidate.name, part=part,
                                 why=failure.detail if failure is not None else "")
        self.feedback_message = f"{part} left open"
        return Status.SUCCESS


class CheckNotShutIn(ContextLeaf):
    """Can the hand get at the object found? Not where its position lies in the inside of a door or drawer that this
    visit did not open (knowledge.insides.inside_holding: it is "in" that inside, seen from a top through a drawer's
    open top or a gap): a grasp there would reach through the part's boards, or find none clear of them. The visit
    then fails IN_CLOSED_CONTAINER with the inside's visit in HOLDER (trees.queries.holder_candidate), which
    VisitInOrder makes next, as an inside searched on purpose is visited: the part opened (the robot's stance
    choice), looked into (what is in a drawer moves with it), the object taken out, the part closed. An inside no
    search opens (no place to open it from, none the robot reaches) holds nothing up: the grasp is tried from
    outside as before; nor does an object the robot already gave up on (the fetch fails it)."""

    def __init__(self, name: str):
        super().__init__(name, reads=[keys.TARGET, keys.CANDIDATE, keys.DESCRIPTION, keys.GIVEN_UP],
                         writes=[keys.HOLDER])

    def update(self) -> Status:
        self.bb.set(keys.HOLDER, None)
        target: keys.SeenObject = self.bb.get(keys.TARGET)
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        inside = inside_holding(Pose(*target.detection.position), self.context.semantic_map.insides)
        opened = candidate.target.part if isinstance(candidate.target, ContainerInside) else None
        if inside is None or inside.part == opened or target.name in self.read(keys.GIVEN_UP, []):
            return Status.SUCCESS
        description: keys.ObjectDescription = self.bb.get(keys.DESCRIPTION)
        holder = holder_candidate(self.context, inside, description.object_class, self.context.robot.pose(),
                                  target.name)
        self.context.events.emit("decision", leaf=self.name, decision="in a closed container", instance=target.name,
                                 inside=inside.name, part=inside.part, opened=holder is not None)
        if holder is None:
            self.feedback_message = f"{target.name} is in {inside.name}, which no search opens: taken from outside"
            return Status.SUCCESS
        self.bb.set(keys.HOLDER, holder)
        return self.fail(FailureReason.IN_CLOSED_CONTAINER, f"{target.name} seen in {inside.name}, {inside.part} "
                                                            f"closed: opened next")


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
        closing(label),
    ]


def closing(label: str) -> py_trees.behaviour.Behaviour:
    """Close the part on leaving; where that fails (the stance the robot chose, with the arm that holds nothing, out
    of the base's reach: the base stopped short of it with an arm out), again from the stance that opened it; where
    that fails too, the part is left open, reported so, and the visit goes on: the object taken out is delivered."""
    return py_trees.composites.Selector(f"{label} / close, else leave open", memory=True, children=[
        CloseContainer(f"{label} / close on leaving"),
        CloseContainer(f"{label} / close from where it was opened", from_opening_stance=True),
        LeaveOpen(f"{label} / leave open"),
    ])
