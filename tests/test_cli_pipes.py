"""Pipes whose reader has gone. `objsearch ... | head` ends quietly, with 141 as if SIGPIPE had ended it; and running
the command line leaves SIGPIPE ignored in the process, so that a write to any other pipe or socket whose other end
has gone is an error the writer handles, not a silent death: the web server's (a browser that left), and those of
a test runner's worker that has called `main()` in-process and then runs the web tests' server."""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

import executive.commands.rank
from executive.cli import EXIT_OUTPUT_GONE, main
from web_helpers import CUP_MISSION

PROJECT_ROOT = Path(__file__).resolve().parents[1]
RANK = ["rank", "--object", "cup", "--robot-floor", "3", "--robot-xy", "3.75,3.5"]
WRITE_AFTER_MAIN = """
import os, sys
from executive.cli import main
code = main(sys.argv[1:])
reader, writer = os.pipe()
os.close(reader)
try:
    os.write(writer, b"x")
except BrokenPipeError:
    print(f"main returned {code}; the write to the broken pipe raised BrokenPipeError", flush=True)
"""


def test_output_whose_reader_has_gone_ends_quietly_as_sigpipe_would_end_it():
    reader, writer = os.pipe()
    os.close(reader)  # gone before the first line is written
    try:
        result = subprocess.run([sys.executable, "-m", "executive", *RANK], cwd=PROJECT_ROOT, stdout=writer,
                                stderr=subprocess.PIPE, text=True, timeout=120)
    finally:
        os.close(writer)
    assert result.returncode == EXIT_OUTPUT_GONE == 128 + signal.SIGPIPE, result.stderr
    assert result.stderr == ""  # no traceback, no "Exception ignored" from the flush at exit


def test_a_process_that_ran_the_command_line_survives_a_write_to_a_broken_pipe():
    """As a test of tests/test_web_api.py does in-process (a refused `serve`), before the browser tests' server."""
    result = subprocess.run([sys.executable, "-c", WRITE_AFTER_MAIN, "serve", "--port", "70000"], cwd=PROJECT_ROOT,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, (f"killed by {signal.Signals(-result.returncode).name}"
                                    if result.returncode < 0 else result.stderr)
    assert "the write to the broken pipe raised BrokenPipeError" in result.stdout


def test_a_broken_pipe_other_than_stdout_is_not_taken_for_a_reader_that_went_away(monkeypatch):
    def broken(args):
        raise BrokenPipeError("a mission process went away")

    monkeypatch.setattr(executive.commands.rank, "run", broken)
    with pytest.raises(BrokenPipeError, match="a mission process went away"):
        main(RANK)


def test_serve_keeps_serving_when_a_client_leaves_before_its_answer(tmp_path):
    """The real command. The client's second request, pipelined behind the first, keeps the server from reading
    the client's close before it answers (as a busy server may not read it in time): the answer's first write
    meets the closed socket, which resets the connection, and its second write the broken pipe."""
    env = {**os.environ, "DRAKE_ALLOW_NETWORK": "none", "PYTHONUNBUFFERED": "1"}
    process = subprocess.Popen([sys.executable, "-m", "executive", "serve", "--port", "0", "--scenario",
                                str(CUP_MISSION), "--runs", str(tmp_path / "runs"), "--no-meshcat"],
                               cwd=PROJECT_ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        line = ""
        while not line.startswith("objsearch: serving"):  # after the log lines of loading the world
            line = process.stdout.readline()
            assert line, "serve ended before it served"
        address = line.split(" on ", 1)[1].split()[0]
        host, port = address.removeprefix("http://").rstrip("/").rsplit(":", 1)
        for _ in range(3):
            with socket.create_connection((host, int(port)), timeout=30) as client:
                client.sendall(b"GET /api/world HTTP/1.1\r\nHost: objsearch\r\n\r\n"
                               b"GET / HTTP/1.1\r\nHost: objsearch\r\n\r\n")
            time.sleep(0.2)  # the server answers the client that has gone
        assert process.poll() is None, f"serve ended ({process.returncode}) when a client left"
        with urllib.request.urlopen(f"{address}api/world", timeout=30) as response:
            assert response.status == 200
    finally:
        process.send_signal(signal.SIGINT)
        process.communicate(timeout=60)
    assert process.returncode == 130
