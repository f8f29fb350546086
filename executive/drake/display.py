"""An X display for Drake's OpenGL render engine, which needs one even to render offscreen.

RenderEngineGl opens the X display it is given by $DISPLAY (GLX). On a headless machine the process starts
its own Xvfb the first time a camera is set up, points $DISPLAY at it (processes it forks or spawns later
share it) and keeps a connection to it open for as long as the process lives. The server runs with
`-terminate`: it exits when its last client disconnects, so it never outlives the processes that render on
it, however they end (a crash or a kill included), and it runs in a session of its own, so that the
terminal's Ctrl-C reaches the robot's stop handling and not the display under it.

Mesa's OpenGL state (Drake's engines share one context, served by llvmpipe's threads) does not survive a
fork: a process forked from one that has made a Gl engine would hang in its first Gl call, so it gets
`GlAfterFork` instead. A process that forks renderers (a sweep forks its missions) must not render itself
first: the CLI's commands never do, and the tests run such commands in a process of their own.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import logging
import os
import select
import shutil
import subprocess
import time
from dataclasses import dataclass

log = logging.getLogger(__name__)

XVFB = "Xvfb"
XVFB_START_TIMEOUT_S = 10.0
# The root window is never drawn to (the engine renders into framebuffer objects); GLX needs 24-bit colour.
XVFB_SCREEN = "640x480x24"


@dataclass(frozen=True)
class XDisplay:
    """An X display a process can render on: its name (":0") and whether this process started it."""

    name: str
    private: bool


_open: XDisplay | None = None  # the display this process holds a connection to (one per process)
_connection: int | None = None  # that connection (an Xlib Display*), never closed: the server lives on it
_xvfb: subprocess.Popen | None = None
_gl_made = False  # this process has made a Gl engine (its GL state cannot be forked)
_gl_inherited = False  # this process was forked from one that had


class GlAfterFork(RuntimeError):
    """A Gl engine asked of a process forked after its parent made one."""


def note_gl_engine() -> None:
    """Record that this process makes a Gl engine; raises GlAfterFork in a child forked after one was made."""
    global _gl_made
    if _gl_inherited:
        raise GlAfterFork("this process was forked from one that renders with RenderEngineGl, whose OpenGL "
                          "state does not survive a fork: start renderers with multiprocessing's forkserver "
                          "or spawn")
    _gl_made = True


def _after_fork_in_child() -> None:
    global _gl_inherited
    _gl_inherited = _gl_inherited or _gl_made


os.register_at_fork(after_in_child=_after_fork_in_child)


def _xlib() -> ctypes.CDLL | None:
    path = ctypes.util.find_library("X11")
    if path is None:
        return None
    lib = ctypes.CDLL(path)
    lib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    lib.XOpenDisplay.restype = ctypes.c_void_p
    return lib


def _connect(name: str) -> int | None:
    """Open (and keep) a connection to display `name`; None if it does not answer."""
    xlib = _xlib()
    if xlib is None:
        return None
    return xlib.XOpenDisplay(name.encode()) or None


def _start_xvfb() -> tuple[subprocess.Popen, str] | None:
    """Start a private Xvfb on a free display number (it reports the number it took); None if it cannot."""
    executable = shutil.which(XVFB)
    if executable is None:
        return None
    read_end, write_end = os.pipe()
    try:
        process = subprocess.Popen([executable, "-displayfd", str(write_end), "-screen", "0", XVFB_SCREEN,
                                    "-nolisten", "tcp", "-terminate"],
                                   pass_fds=(write_end,), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL, start_new_session=True)
    finally:
        os.close(write_end)
    try:
        number = _read_line(read_end, XVFB_START_TIMEOUT_S)
    finally:
        os.close(read_end)
    if not number.isdigit():
        process.kill()
        process.wait()
        log.warning("%s did not report a display within %.0f s", executable, XVFB_START_TIMEOUT_S)
        return None
    return process, f":{number}"


def _read_line(fd: int, timeout_s: float) -> str:
    deadline = time.monotonic() + timeout_s
    data = b""
    while not data.endswith(b"\n"):
        remaining = deadline - time.monotonic()
        if remaining <= 0 or not select.select([fd], [], [], remaining)[0]:
            break
        chunk = os.read(fd, 64)
        if not chunk:
            break
        data += chunk
    return data.decode(errors="replace").strip()


def x_display() -> XDisplay | None:
    """The display this process renders on: $DISPLAY where it answers, else a private Xvfb started now;
    None where there is neither (no X server can be reached and Xvfb is not installed)."""
    global _open, _connection, _xvfb
    if _open is not None:
        return _open
    name = os.environ.get("DISPLAY")
    if name:
        connection = _connect(name)
        if connection is not None:
            _open, _connection = XDisplay(name, private=False), connection
            return _open
        log.warning("DISPLAY=%s does not answer; starting a private Xvfb", name)
    started = _start_xvfb()
    if started is None:
        return None
    process, name = started
    connection = _connect(name)
    if connection is None:
        process.kill()
        process.wait()
        log.warning("the private Xvfb on %s does not accept connections", name)
        return None
    os.environ["DISPLAY"] = name
    _open, _connection, _xvfb = XDisplay(name, private=True), connection, process
    log.info("started a private Xvfb on display %s for the cameras", name)
    return _open
