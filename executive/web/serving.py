"""uvicorn's server for `serve`, told of SIGINT and SIGTERM at once.

uvicorn stops on either signal by closing the listening socket, giving open connections a grace period and only
then running the application's shutdown, which stopped the mission: the robot went on for the grace period, and
the open event streams were cancelled mid-response (a CancelledError traceback). Here the signal itself stops
the running mission (it stops between two ticks and writes its report, "terminated"); its event stream ends with
its last record, so the grace period finds nothing left to cut off.
"""
from __future__ import annotations

from types import FrameType
from typing import Callable

import uvicorn


class StoppingServer(uvicorn.Server):
    def __init__(self, config: uvicorn.Config, on_signal: Callable[[], None]):
        super().__init__(config)
        self.on_signal = on_signal  # must not block: it runs in the signal handler

    def handle_exit(self, sig: int, frame: FrameType | None) -> None:
        self.on_signal()
        super().handle_exit(sig, frame)
