"""What the leaves are given at setup(): the robot, the knowledge layer and the event sink.

Data that changes during a mission flows through the blackboard; the services a leaf talks to do not
change, so they arrive once through py_trees' setup(**kwargs) as `context=MissionContext(...)`.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Protocol

from executive.contract.robot import Robot
from knowledge.semantic_map import SemanticMap

if TYPE_CHECKING:
    from knowledge.predicates import KnowledgeBase


class EventSink(Protocol):
    def emit(self, kind: str, /, **fields: Any) -> None:
        """Record one event (a status change, a decision, an observation)."""


@dataclass
class EventRecorder:
    """An in-memory event sink; the runner's log extends it with a file."""

    events: list[dict[str, Any]] = field(default_factory=list)

    def emit(self, kind: str, /, **fields: Any) -> None:
        self.events.append({"kind": kind, **fields})

    def of_kind(self, kind: str) -> list[dict[str, Any]]:
        return [e for e in self.events if e["kind"] == kind]


@dataclass
class MissionContext:
    robot: Robot
    kb: "KnowledgeBase"
    events: EventSink
    clock: Callable[[], float] = time.time  # timestamps of perception events (seconds since the epoch)

    @property
    def semantic_map(self) -> SemanticMap:
        """The map the knowledge base reasons over (observations go into it)."""
        return self.kb.map


class MissingContextError(RuntimeError):
    """A leaf was ticked without setup(context=...)."""
