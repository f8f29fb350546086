"""Base classes of the mission's leaves: context from setup(), registered blackboard keys, robot actions.

A robot action is started in initialise(), advanced one slice per update() (never blocking: the tick
returns RUNNING while the simulation runs), and cancelled in terminate() when the leaf is interrupted.
"""
from __future__ import annotations

import logging
from typing import Any, Iterable

import py_trees
from py_trees.common import Access, Status

from executive.contract.results import FailureReason, LeafFailure
from executive.contract.robot import ActionState, ActionUpdate, RobotAction
from trees import blackboard_keys as keys
from trees.context import MissingContextError, MissionContext

log = logging.getLogger(__name__)


class UsesContext:
    """Takes the MissionContext from py_trees' setup(context=...); for leaves and decorators alike."""

    name: str
    _context: MissionContext | None = None

    def setup(self, **kwargs: Any) -> None:
        context = kwargs.get("context")
        if not isinstance(context, MissionContext):
            raise MissingContextError(f"{self.name}: setup() needs context=MissionContext(...)")
        self._context = context

    @property
    def context(self) -> MissionContext:
        if self._context is None:
            raise MissingContextError(f"{self.name}: ticked before setup(context=...)")
        return self._context


class ContextLeaf(UsesContext, py_trees.behaviour.Behaviour):
    """A leaf that reads `reads`, writes `writes` (plus FAILURE) and gets the MissionContext at setup()."""

    def __init__(self, name: str, reads: Iterable[str] = (), writes: Iterable[str] = ()):
        super().__init__(name)
        self.bb = self.attach_blackboard_client(name=name, namespace=keys.NAMESPACE)
        for key in reads:
            self.bb.register_key(key, access=Access.READ)
        for key in (*writes, keys.FAILURE):
            self.bb.register_key(key, access=Access.WRITE)

    def read(self, key: str, default: Any = None) -> Any:
        """A blackboard value, or `default` where no leaf has written it yet."""
        return self.bb.get(key) if self.bb.exists(key) else default

    def fail(self, reason: FailureReason, detail: str = "") -> Status:
        """Fail saying why: the feedback message, the FAILURE key and an event all carry the reason."""
        self.feedback_message = f"{reason.value}: {detail}" if detail else reason.value
        self.bb.set(keys.FAILURE, LeafFailure(self.name, reason, detail))
        self.context.events.emit("failure", leaf=self.name, reason=reason.value, detail=detail)
        log.info("%s failed: %s", self.name, self.feedback_message)
        return Status.FAILURE


class RobotActionLeaf(ContextLeaf):
    """A leaf around one non-blocking robot action.

    Subclasses implement `start()` (return the action, or a Status to finish without one),
    `succeeded(result)` and optionally `failed(update)`; `doing` names the action in feedback messages.
    """

    doing = "acting"

    def __init__(self, name: str, reads: Iterable[str] = (), writes: Iterable[str] = ()):
        super().__init__(name, reads, writes)
        self._action: RobotAction | None = None
        self._finished = True
        self._immediate = Status.FAILURE

    def start(self) -> RobotAction | Status:
        raise NotImplementedError

    def succeeded(self, result: Any) -> Status:
        return Status.SUCCESS

    def failed(self, update: ActionUpdate) -> Status:
        return self.fail(update.failure or FailureReason.UNEXPLAINED, update.message)

    def initialise(self) -> None:
        self._action = None
        self._finished = True
        self.start_next()

    def start_next(self) -> Status:
        """Start what `start()` returns; RUNNING while it runs. A leaf whose work takes several actions
        (one look after another) calls it again from `succeeded`."""
        outcome = self.start()
        if isinstance(outcome, Status):
            self._action, self._immediate = None, outcome
            return outcome
        self._action, self._finished = outcome, False
        self.feedback_message = self.doing
        return Status.RUNNING

    def update(self) -> Status:
        if self._action is None:
            return self._immediate
        update = self._action.advance()
        if update.state is ActionState.RUNNING:
            self.feedback_message = f"{self.doing} ({update.progress:.0%})"
            return Status.RUNNING
        self._finished = True
        if update.state is ActionState.SUCCEEDED:
            return self.succeeded(update.result)
        if update.state is ActionState.CANCELLED:
            return self.fail(FailureReason.CANCELLED, update.message)
        return self.failed(update)

    def terminate(self, new_status: Status) -> None:
        if self._action is not None and not self._finished:
            self._action.cancel()
            self._finished = True
            self.feedback_message = f"cancelled while {self.doing}"
            if self._context is not None:
                self._context.events.emit("cancelled", leaf=self.name, action=self._action.name)
            log.info("%s: cancelled %s", self.name, self._action.name)
        self._action = None
