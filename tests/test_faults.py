"""The fault matrix: kill -9, SIGTERM and SIGINT at several moments of a run, two runs into one directory, a
read-only directory and a read-only experience store; with the real simulator, signals during world building. The fake robot (tests/fault_driver.py) stands in for Drake where the simulation is
not the point."""
from __future__ import annotations

import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from contextlib import contextmanager
from typing import Callable, Iterator
from xml.parsers import expat

import pytest

from executive.run_directory import LOCK, MANIFEST
from executive.mission.runner import run_mission
from executive.mission.scenario import load_scenario
from fake_robot import fake_robot_factory
from tiny_world import clean_blackboard  # noqa: F401

PROJECT_ROOT = Path(__file__).resolve().parents[1]
DRIVER = PROJECT_ROOT / "tests" / "fault_driver.py"
SCENARIO = PROJECT_ROOT / "scenarios" / "cup_mission.yaml"
PNG = b"\x89PNG\r\n\x1a\n"


CHATTR = shutil.which("chattr")  # found before the fixture below narrows PATH


@pytest.fixture(autouse=True)
def without_graphviz(monkeypatch):
    """Runs here write their trees as .dot only: drawing pictures costs seconds and is not what is tested."""
    monkeypatch.setenv("PATH", str(Path(sys.executable).parent))


def start(out: Path, *, build: float = 0.5, advance: float = 0.01, driver: bool = True,
          hold_while: Path | None = None, **popen: object) -> subprocess.Popen[str]:
    """`run cup_mission.yaml --out OUT` in a subprocess: the fake robot through the driver, or the real one."""
    hold = ["--hold-while", str(hold_while)] if hold_while is not None else []
    command = [str(DRIVER), "--build-delay", str(build), "--advance-delay", str(advance), *hold, "--"] if driver \
        else ["-m", "executive"]
    return subprocess.Popen([sys.executable, *command, "run", str(SCENARIO), "--out", str(out)], cwd=PROJECT_ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **popen)


def events_text(out: Path) -> str:
    try:
        return (out / "events.jsonl").read_text(encoding="utf-8", errors="replace")
    except FileNotFoundError:
        return ""


# The moments a test can wait for, each a condition on the output directory.
MOMENTS: dict[str, Callable[[Path], bool]] = {
    "claimed": lambda out: (out / LOCK).exists(),  # the run holds the directory and is checking its input
    "begun": lambda out: '"kind": "scenario"' in events_text(out),  # the earlier outputs are replaced
    "world": lambda out: '"stage": "world"' in events_text(out),  # building the world
    "ticking": lambda out: events_text(out).count('"kind": "status"') >= 30,  # the mission is running
}


def wait_for(moment: str, out: Path, process: subprocess.Popen[str], timeout: float = 90.0) -> None:
    deadline = time.monotonic() + timeout
    while not MOMENTS[moment](out):
        assert process.poll() is None, f"the run ended before '{moment}': {process.communicate()}"
        assert time.monotonic() < deadline, f"no '{moment}' after {timeout} s"
        time.sleep(0.02)


def assert_all_files_valid(out: Path) -> list[str]:
    """Every file a run leaves is whole and readable; returns the temporary files of interrupted atomic writes
    (hidden, never read as outputs, and removed by the next run)."""
    temporaries = []
    for path in sorted(out.rglob("*")):
        if path.is_dir() or path.name.endswith(("-wal", "-shm", "-journal")):
            continue
        data = path.read_bytes()
        if path.name.startswith(".") and path.name != LOCK:
            temporaries.append(path.name)
        elif path.suffix == ".json":
            json.loads(data)
        elif path.name == "events.jsonl":
            assert not data or data.endswith(b"\n"), "a half-written event line"
            assert all(json.loads(line) for line in data.splitlines())
        elif path.suffix == ".sqlite":
            with sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro", uri=True) as db:
                assert db.execute("PRAGMA integrity_check").fetchone() == ("ok",)
        elif path.suffix == ".png":
            assert data.startswith(PNG) and len(data) > 60
        elif path.suffix in (".owl", ".svg"):
            expat.ParserCreate().Parse(data, True)
        else:
            data.decode("utf-8")
    return temporaries


def rerun_completes(out: Path) -> dict:
    """A run into the directory the fault left (in this process, to save a start-up): it claims the directory,
    replaces what was there and succeeds."""
    assert run_mission(load_scenario(SCENARIO), out, robot_factory=fake_robot_factory, progress=False).success
    assert assert_all_files_valid(out) == []
    kinds = [json.loads(line)["kind"] for line in events_text(out).splitlines()]
    assert kinds.count("scenario") == 1 and kinds[-1] == "report"
    assert json.loads((out / MANIFEST).read_text())["status"] == "finished"
    return json.loads((out / "report.json").read_text())


@pytest.mark.parametrize("moment", ["starting", *MOMENTS])
def test_kill_9_at_any_moment_leaves_valid_files_and_a_directory_the_next_run_takes_over(tmp_path, moment):
    out = tmp_path / "run"
    process = start(out)
    if moment == "starting":
        time.sleep(0.3)  # importing
    else:
        wait_for(moment, out, process)
    process.kill()
    process.communicate()
    if out.exists():
        assert_all_files_valid(out)
    assert rerun_completes(out)["success"]


@pytest.mark.parametrize("signum, moment", [(signal.SIGTERM, "claimed"), (signal.SIGTERM, "world"),
                                            (signal.SIGTERM, "ticking"), (signal.SIGINT, "begun"),
                                            (signal.SIGINT, "world"), (signal.SIGINT, "ticking")])
def test_a_signal_at_any_moment_ends_the_run_with_a_report_and_exit_128_plus_n(tmp_path, signum, moment):
    out = tmp_path / "run"
    process = start(out)
    wait_for(moment, out, process)
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=60)
    reason = "interrupted" if signum == signal.SIGINT else "terminated"
    assert process.returncode == 128 + signum, stderr
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines()[-1] == f"stopped: {reason} ({signal.Signals(signum).name}); report: {out}/report.json"
    report = json.loads((out / "report.json").read_text())
    assert report["success"] is False and report["failure"]["reason"] == reason == report["failure"]["summary"]
    events = [json.loads(line) for line in events_text(out).splitlines()]
    assert events[-1]["kind"] == "report" and events[-1]["failure"] == report["failure"]
    assert [e["kind"] for e in events].count("scenario") == 1
    assert json.loads((out / MANIFEST).read_text())["status"] == reason
    assert assert_all_files_valid(out) == []
    assert rerun_completes(out)["success"]


def test_sigterm_before_the_run_has_claimed_its_directory_leaves_it_as_it_was(tmp_path):
    out = tmp_path / "run"
    process = start(out)
    # at once: the interpreter is still starting or importing. A fixed wait (0.3 s) let a warm machine claim the
    # directory and write its report first (2026-12-24)
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode in (-signal.SIGTERM, 128 + signal.SIGTERM) and "Traceback" not in stderr
    assert not out.exists() or sorted(p.name for p in out.iterdir()) in ([], [LOCK])


def test_a_second_run_into_a_busy_directory_is_refused_naming_the_first(tmp_path):
    out, hold = tmp_path / "run", tmp_path / "hold"
    hold.touch()
    first = start(out, hold_while=hold)  # holds the directory, its mission waiting, until the second is refused
    wait_for("begun", out, first)
    second = subprocess.run([sys.executable, str(DRIVER), "--", "run", str(SCENARIO), "--out", str(out)],
                            cwd=PROJECT_ROOT, capture_output=True, text=True, timeout=120)
    hold.unlink()
    assert second.returncode == 2
    assert second.stderr.strip().splitlines() == [
        f"error: --out {out}: in use by another run (pid {first.pid}: fault_driver.py run {SCENARIO} --out {out})"]
    _, stderr = first.communicate(timeout=120)
    assert first.returncode == 0, stderr
    data = (out / "events.jsonl").read_bytes()
    assert b"\0" not in data and data.count(b'"kind": "scenario"') == 1
    assert json.loads((out / "report.json").read_text())["success"]
    assert "\r" not in stderr and "tick/s" not in stderr  # no progress bar when stderr is not a terminal


@contextmanager
def read_only(*paths: Path) -> Iterator[None]:
    """Make files and directories read-only for this very user: by their mode for a normal user; as root (this
    machine's tests run as root, and the venv's interpreter lives under /root, out of reach of a user to drop
    to) with the immutable attribute, which binds root too."""
    if os.geteuid() != 0:
        modes = [path.stat().st_mode for path in paths]
        for path in paths:
            path.chmod(0o555 if path.is_dir() else 0o444)
        try:
            yield
        finally:
            for path, mode in zip(paths, modes):
                path.chmod(mode)
        return
    if CHATTR is None:
        pytest.skip("running as root without chattr: no way to make a directory read-only for this process")
    done = []
    try:
        for path in paths:
            if subprocess.run([CHATTR, "+i", str(path)], capture_output=True).returncode != 0:
                pytest.skip(f"running as root and chattr +i does not work on {path}'s file system")
            done.append(path)
        yield
    finally:
        for path in done:
            subprocess.run([CHATTR, "-i", str(path)], check=True)


def test_a_read_only_output_directory_is_refused_before_anything_runs(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    with read_only(out):
        result = subprocess.run([sys.executable, str(DRIVER), "--", "run", str(SCENARIO), "--out", str(out)],
                                cwd=PROJECT_ROOT, capture_output=True, text=True, timeout=120)
        assert result.returncode == 2, result.stderr
        (line,) = result.stderr.strip().splitlines()
        assert line.startswith(f"error: --out {out}: not writable (") and "Traceback" not in result.stderr
    assert list(out.iterdir()) == []


def test_rank_reads_a_read_only_experience_store(tmp_path):
    store = tmp_path / "experience.sqlite"
    learn = ["eval", "--object", "Cup", "--robot-floor", "3", "--robot-xy", "3.75,3.5", "--experience", str(store),
             "--learn", "3", "--format", "json"]
    assert subprocess.run([sys.executable, "-m", "executive", *learn], cwd=PROJECT_ROOT, capture_output=True,
                          timeout=120).returncode == 0
    rank = ["rank", "--object", "Cup", "--robot-floor", "3", "--robot-xy", "3.75,3.5", "--experience", str(store),
            "--format", "json", "--limit", "2"]
    with read_only(store, tmp_path):
        result = subprocess.run([sys.executable, "-m", "executive", *rank], cwd=PROJECT_ROOT, capture_output=True,
                                text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert len(json.loads(result.stdout)) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["experience.sqlite"]


@pytest.mark.drake
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_drake_builds_the_world_ends_the_run_with_a_report(tmp_path, signum):
    out = tmp_path / "run"
    process = start(out, driver=False)
    wait_for("world", out, process)
    process.send_signal(signum)
    _, stderr = process.communicate(timeout=120)
    reason = "interrupted" if signum == signal.SIGINT else "terminated"
    assert process.returncode == 128 + signum and "Traceback" not in stderr, stderr
    report = json.loads((out / "report.json").read_text())
    assert report["failure"]["reason"] == reason and report["ticks"] == 0
    failure = [json.loads(line) for line in events_text(out).splitlines()][-2]
    assert failure["kind"] == "failure" and failure["detail"].endswith("while building the world")
    assert assert_all_files_valid(out) == []


def test_a_signal_while_the_directory_is_being_claimed_still_ends_with_a_report(tmp_path, monkeypatch):
    """The lock file exists from the first moment of the claim: a signal then must not leave a claimed directory
    with no report (it was a race of test_a_signal_at_any_moment_...[claimed] on a loaded machine)."""
    from executive.mission import runner
    from executive.stop_signals import StopRequested

    claim = runner.RunDirectory.claim

    def claim_then_signal(*args, **kwargs):
        directory = claim(*args, **kwargs)
        os.kill(os.getpid(), signal.SIGTERM)  # arrives before the runner holds the claimed directory
        return directory

    monkeypatch.setattr(runner.RunDirectory, "claim", claim_then_signal)
    out = tmp_path / "run"
    with pytest.raises(StopRequested) as stop:
        run_mission(load_scenario(SCENARIO), out, robot_factory=fake_robot_factory, progress=False)
    assert str(out / "report.json") in stop.value.where
    report = json.loads((out / "report.json").read_text())
    assert report["success"] is False and "terminated" in json.dumps(report["failure"])
    assert json.loads((out / MANIFEST).read_text())["status"] != "running"
