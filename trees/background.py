"""Computations that may outlast a tick, run outside update(): a worker thread behind a non-blocking handle.

As with a robot action (executive/contract/robot.py::RobotAction), a leaf starts the work in initialise() or
update(), polls it in update() (RUNNING while it goes on, never waiting longer than TICK_BUDGET) and
cancels it in terminate(), so the tree keeps ticking meanwhile. The work gets a `cancelled()` callable
to ask now and then; a cancelled task's result is dropped.
"""
from __future__ import annotations

import logging
import threading
import time
from typing import Callable, Generic, TypeVar

log = logging.getLogger(__name__)

T = TypeVar("T")

TICK_BUDGET = 0.05
"""Seconds of wall time one leaf's update() may spend: a tree ticked at 20 Hz, as robot executives
commonly are, so that a finished robot action or a failure is acted on within a twentieth of a second.
A computation that may take longer (planning a visiting order over a large building) runs in a
`BackgroundTask`, whose result the leaf waits for at most what is left of this per tick (`budget_left`)."""


def budget_left(tick_started: float) -> float:
    """Seconds of TICK_BUDGET left in a tick that started at `tick_started` (time.monotonic())."""
    return max(0.0, TICK_BUDGET - (time.monotonic() - tick_started))


class BackgroundTask(Generic[T]):
    """`work(cancelled)` in a daemon thread: `result(timeout)` returns its result once it is there (or
    raises what it raised), None while it is still running; `cancel()` asks it to stop and drops it."""

    def __init__(self, name: str, work: Callable[[Callable[[], bool]], T]):
        self.name = name
        self._cancel, self._done = threading.Event(), threading.Event()
        self._value: T | None = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, args=(work,), name=name, daemon=True)
        self._thread.start()

    def _run(self, work: Callable[[Callable[[], bool]], T]) -> None:
        try:
            self._value = work(self._cancel.is_set)
        except BaseException as error:  # handed to the leaf, which decides what it means
            self._error = error
        finally:
            self._done.set()

    @property
    def done(self) -> bool:
        return self._done.is_set()

    def result(self, timeout: float | None = 0.0) -> T | None:
        """The work's result, waiting at most `timeout` seconds (None: until it is done); None if not yet."""
        if not self._done.wait(timeout):
            return None
        if self._error is not None:
            raise self._error
        return self._value

    def cancel(self) -> None:
        """Ask the work to stop; the thread ends on its own (the caller does not wait for it)."""
        if not self._done.is_set():
            log.info("%s: cancelled", self.name)
        self._cancel.set()
