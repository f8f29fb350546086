"""SIGINT and SIGTERM as an exception the program can clean up after, at any moment.

While a `stop_signals()` block is active, either signal raises StopRequested in the main thread; it is a
BaseException (as KeyboardInterrupt is), so no `except Exception` in a leaf or the robot swallows it.
Inside `held()` (a tick, writing a report) the signal is only noted, and raised when the outermost
held block ends, so that no file is left half-written and the tree is never stopped mid-tick;
`interruptible()` lifts the hold for a stretch of work that may be abandoned at any point (set-up);
after `acknowledge()` a signal is no longer raised, so a second one cannot cut the clean-up short.

A process forked from the one that installed the handlers (a worker of a process pool) inherits them but
ignores both signals, so an idle worker never dies with a traceback: its parent decides how the work
ends, and a mission run in the worker installs handlers of its own.
"""
from __future__ import annotations

import os
import signal
import threading
from contextlib import contextmanager
from typing import Iterator

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
EXIT_SIGNAL_BASE = 128  # a process ended by signal N exits 128 + N, as a shell reports it


def signal_name(signum: int) -> str:
    return signal.Signals(signum).name


class StopRequested(BaseException):
    """A signal asked the process to stop; `reason` is "interrupted" (SIGINT) or "terminated" (SIGTERM)."""

    def __init__(self, signum: int, where: str = ""):
        super().__init__(signum, where)
        self.signum = signum
        self.where = where  # what the run left behind, for the one line the CLI prints

    @property
    def reason(self) -> str:
        return "interrupted" if self.signum == signal.SIGINT else "terminated"

    @property
    def exit_code(self) -> int:
        return EXIT_SIGNAL_BASE + self.signum

    def __str__(self) -> str:
        text = f"{self.reason} ({signal_name(self.signum)})"
        return f"{text}; {self.where}" if self.where else text


class StopSignals:
    """The handler state of one process: which signal arrived, whether raising it is held back."""

    def __init__(self) -> None:
        self.pending: int | None = None
        self._held = 0
        self._acknowledged = False
        self._previous: dict[int, object] = {}
        self._pid = os.getpid()

    @property
    def owned(self) -> bool:
        """False in a forked child, which inherited the handlers but not the right to act on them."""
        return self._pid == os.getpid()

    def _handle(self, signum: int, frame: object) -> None:
        if not self.owned:
            return
        if self.pending is None:
            self.pending = signum
        if not self._held and not self._acknowledged:
            raise StopRequested(signum)

    @contextmanager
    def held(self) -> Iterator[None]:
        """Note a signal instead of raising it until the outermost held block ends."""
        self._held += 1
        try:
            yield
        finally:
            self._held -= 1
        self.raise_pending()

    @contextmanager
    def interruptible(self) -> Iterator[None]:
        """Inside a held block: let signals raise at once again (a signal noted before is raised on entry)."""
        held, self._held = self._held, 0
        try:
            self.raise_pending()
            yield
        finally:
            self._held = held

    def raise_pending(self) -> None:
        """Raise the signal that arrived while held, unless it was acknowledged or a block still holds."""
        if self.pending is not None and not self._held and not self._acknowledged:
            raise StopRequested(self.pending)

    def acknowledge(self) -> None:
        """The program is stopping: from now on signals are only noted."""
        self._acknowledged = True

    def install(self) -> None:
        self._pid = os.getpid()
        for signum in STOP_SIGNALS:
            self._previous[signum] = signal.signal(signum, self._handle)

    def restore(self) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)  # type: ignore[arg-type]
        self._previous.clear()


_active: StopSignals | None = None


@contextmanager
def stop_signals() -> Iterator[StopSignals]:
    """The process's StopSignals, installed for the block (reused when an outer block installed it).

    Outside the main thread signals cannot be handled; the block then yields a StopSignals that never fires.
    """
    global _active
    if _active is not None and _active.owned:
        yield _active
        return
    active, outer = StopSignals(), _active
    if threading.current_thread() is not threading.main_thread():
        yield active
        return
    active.install()
    _active = active
    try:
        yield active
    finally:
        _active = outer
        active.restore()
