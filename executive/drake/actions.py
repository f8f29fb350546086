"""Building blocks for the Drake robot's non-blocking actions.

An action is written as a generator that advances the simulation a slice at a time (the simulator
settings' `slice`) and yields an ActionUpdate after each slice; `GeneratorAction` turns it into a RobotAction whose advance() runs
exactly one slice. Sub-actions compose with `yield from run(...)`, and a failure anywhere raises
`ActionFailure`, which ends the action with that reason.
"""
from __future__ import annotations

import logging
from typing import Callable, Collection, Generator, Mapping, TypeVar

from executive.contract.profile import WallProfile
from executive.drake.simulation import Simulation
from executive.drake.transit import advance, joint_motion
from executive.contract.robot import ActionState, ActionUpdate, RobotAction
from executive.contract.results import FailureReason

LOG = logging.getLogger(__name__)

SETTLE_STEP = 0.1  # s: how often a motion checks whether the joints have arrived
SETTLE_LIMIT = 2.0  # s a motion waits at most for its joints to arrive after its reference has
Steps = Generator[ActionUpdate, None, ActionUpdate]
T = TypeVar("T")


class ActionFailure(Exception):
    """Ends an action with `reason`."""

    def __init__(self, reason: FailureReason, message: str):
        super().__init__(message)
        self.reason = reason


class GeneratorAction(RobotAction):
    def __init__(self, name: str, steps: Steps, on_cancel: Callable[[], None] = lambda: None):
        self.name = name
        self._steps = steps
        self._on_cancel = on_cancel
        self._final: ActionUpdate | None = None

    def advance(self) -> ActionUpdate:
        if self._final is not None:
            return self._final
        try:
            return next(self._steps)
        except StopIteration as stop:
            self._final = stop.value
        except ActionFailure as failure:
            LOG.info("%s failed: %s", self.name, failure)
            self._final = ActionUpdate(ActionState.FAILED, message=str(failure), failure=failure.reason)
        return self._final

    def cancel(self) -> None:
        if self._final is None:
            self._steps.close()
            self._on_cancel()
            self._final = ActionUpdate(ActionState.CANCELLED, message=f"{self.name} cancelled")


class Activity(RobotAction):
    """An action whose slices of physics the simulation's profile counts as `activity` (profile.physics)."""

    def __init__(self, sim: Simulation, activity: str, action: RobotAction):
        self.sim, self.activity, self.action = sim, activity, action
        self.name = action.name

    def advance(self) -> ActionUpdate:
        self.sim.activity = self.activity
        return self.action.advance()

    def cancel(self) -> None:
        self.sim.activity = self.activity
        self.action.cancel()


def finished(name: str, update: ActionUpdate) -> RobotAction:
    """An action that is over before it starts (e.g. a goal on another floor)."""
    return GeneratorAction(name, _immediately(update))


def _immediately(update: ActionUpdate) -> Steps:
    return update
    yield  # pragma: no cover  (makes this a generator)


def running(progress: float, message: str = "") -> ActionUpdate:
    return ActionUpdate(ActionState.RUNNING, progress=min(max(progress, 0.0), 0.999), message=message)


def succeeded(message: str = "", result: object = None) -> ActionUpdate:
    return ActionUpdate(ActionState.SUCCEEDED, progress=1.0, message=message, result=result)


def run(action: RobotAction, lo: float = 0.0, hi: float = 1.0) -> Steps:
    """Run a sub-action to its end, reporting its progress scaled into [lo, hi]; raise if it fails."""
    while True:
        update = action.advance()
        if update.state is ActionState.RUNNING:
            yield running(lo + (hi - lo) * update.progress, update.message)
            continue
        if update.state is ActionState.SUCCEEDED:
            return update
        raise ActionFailure(update.failure or FailureReason.INVALID_GOAL, update.message)


def in_slices(work: Generator[None, None, T], progress: float, message: str, profile: WallProfile,
              component: str) -> Generator[ActionUpdate, None, T]:
    """Run computation that yields between slices of itself, one slice per advance(), each slice counted as
    `component` in `profile`; return its result."""
    while True:
        try:
            with profile.timing(component):
                next(work)
        except StopIteration as done:
            return done.value
        yield running(progress, message)


def move_joints(sim: Simulation, targets: Mapping[str, float], duration: float, lo: float = 0.0, hi: float = 1.0,
                settle: float = 0.3, message: str = "moving", tolerance: float | None = None,
                waited_for: Collection[str] | None = None, transit: bool = False,
                glide_arrival: bool = False) -> Steps:
    """Drive the named robot joints linearly to `targets` and wait `settle`; with `tolerance`, then on
    until every one of them (of `waited_for`, if given) is that near its target (for at most SETTLE_LIMIT
    more). `transit`: a motion that touches nothing on purpose (not a grasp's), set along its reference with
    kinematic transit where nothing is near (executive/drake/transit.py joint_motion), and with `glide_arrival` its
    arrival too (joints that carry nothing: the head), the motion then lasting at least until the arrival's end."""
    reference = sim.robot_reference
    reference.start_at(sim.time)
    arrival = reference.append(duration, targets)
    end = arrival + settle
    start = sim.time
    motion = joint_motion(sim, list(targets), arrival, glide_arrival) if transit else None  # None: stepped
    if motion is not None and glide_arrival:
        end = max(end, motion.stepped_from)
    while sim.time < end - 1e-9:
        motion = advance(sim, motion, min(sim.settings.simulator.slice, end - sim.time))
        yield running(lo + (hi - lo) * (sim.time - start) / (end - start), message)
    watched = [(name, q) for name, q in targets.items() if waited_for is None or name in waited_for]
    while tolerance is not None and watched and sim.time < end + SETTLE_LIMIT and \
            max(abs(sim.joint_position(name) - q) for name, q in watched) > tolerance:
        sim.advance(SETTLE_STEP)
    return succeeded()

