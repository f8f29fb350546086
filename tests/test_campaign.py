"""Campaigns (executive/batch/campaign.py): the store, resuming a killed sweep, refusing a mismatched resume or a
foreign store, a dying worker retried once, and the same results on Ray as on local processes."""
from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time
from contextlib import closing
from pathlib import Path

import cv2
import numpy as np
import pytest

import executive.mission.runner
from executive.batch.campaign import (STORE, Campaign, LocalProcesses, MissionTask, RayCluster, backend_for)
from executive.cli import main
from executive.batch.outcomes import CRASH, OUTCOMES
from fake_robot import fake_robot_factory
from tests.drake_helpers import run_executive

PROJECT_ROOT = Path(__file__).resolve().parents[1]
TIMES = ("wall_time", "missions_per_hour", "wall_profile")  # the only figures of sweep.json that depend on when it ran
SESSION = ("workers", "backends")  # how it ran, not what came out


def comparable(summary: dict) -> dict:
    """sweep.json without the wall times and where it ran (the run directories named by their sample)."""
    results = [{**{k: v for k, v in r.items() if k not in TIMES}, "run_dir": Path(r["run_dir"]).name}
               for r in summary["results"]]
    return {**{k: v for k, v in summary.items() if k not in (*TIMES, *SESSION)}, "results": results}


def store_rows(out: Path) -> list[tuple]:
    if not (out / STORE).is_file():
        return []
    with closing(sqlite3.connect(f"{(out / STORE).as_uri()}?mode=ro", uri=True)) as connection:
        try:
            return connection.execute("SELECT key, session, attempts FROM missions ORDER BY key").fetchall()
        except sqlite3.OperationalError:  # the store's tables are being created
            return []


SWEEP = ["sweep", "--object", "Cup", "--samples", "6", "--seed", "3", "--order", "oracle"]
SLOW_FAKE_SWEEP = f"""
import sys, time
sys.path.insert(0, {str(PROJECT_ROOT / 'tests')!r})
import executive.mission.runner
from fake_robot import fake_robot_factory

def slow_fake(setup, out_dir, meshcat):  # the tests' robot, a mission long enough to be killed in the middle
    time.sleep(1.0)
    return fake_robot_factory(setup, out_dir, meshcat)

executive.mission.runner.drake_robot = slow_fake
from executive.cli import main
raise SystemExit(main(sys.argv[1:]))
"""


def test_a_sweep_killed_half_way_resumes_to_the_same_results(tmp_path, monkeypatch):
    """kill -9 the sweep once 3 of its 6 missions are in the store: --resume runs the other 3 only (the one
    that was running from scratch) and sweep.json equals an uninterrupted sweep's but for the wall times."""
    killed = tmp_path / "killed"
    process = subprocess.Popen([sys.executable, "-c", SLOW_FAKE_SWEEP, *SWEEP, "--workers", "1", "--out",
                                str(killed)], cwd=PROJECT_ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 240
    while len(store_rows(killed)) < 3:
        assert process.poll() is None, process.stderr.read().decode()
        assert time.monotonic() < deadline, "the sweep did not get half way"
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait()
    done = store_rows(killed)
    assert 3 <= len(done) < 6 and not (killed / "sweep.json").exists()
    unfinished = [f"sample-{k:04d}" for k in range(6) if f"sample-{k:04d}" not in {row[0] for row in done}]
    (killed / unfinished[0]).mkdir(exist_ok=True)
    (killed / unfinished[0] / "left-by-the-killed-run").write_text("")  # what a mission killed mid-run left
    finished_report = killed / done[0][0] / "report.json"
    before = finished_report.stat().st_mtime_ns

    monkeypatch.setattr(executive.mission.runner, "drake_robot", fake_robot_factory)
    assert main([*SWEEP, "--workers", "2", "--out", str(killed), "--resume"]) == 0
    whole = tmp_path / "whole"
    assert main([*SWEEP, "--workers", "1", "--out", str(whole)]) == 0

    resumed = json.loads((killed / "sweep.json").read_text())
    assert comparable(resumed) == comparable(json.loads((whole / "sweep.json").read_text()))
    rows = store_rows(killed)
    assert [key for key, _, _ in rows] == [f"sample-{k:04d}" for k in range(6)]
    assert {session for key, session, _ in rows if key in unfinished} == {2}  # run by the resumed session
    assert {row for row in rows if row[0] not in unfinished} == set(done)  # the finished ones never ran again
    assert finished_report.stat().st_mtime_ns == before
    assert not (killed / unfinished[0] / "left-by-the-killed-run").exists()
    assert (killed / unfinished[0] / "report.json").is_file()
    assert len(resumed["backends"]) == 2 and resumed["samples"] == 6


def unfinished_rows(out: Path) -> list[tuple]:
    with closing(sqlite3.connect(f"{(out / STORE).as_uri()}?mode=ro", uri=True)) as connection:
        return connection.execute("SELECT key, session, reason FROM unfinished ORDER BY key").fetchall()


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["Ctrl-C", "SIGTERM"])
def test_a_stopped_sweep_records_its_running_missions_unfinished_and_resume_runs_them(tmp_path, monkeypatch, signum):
    """Ctrl-C or SIGTERM mid-sweep (2 workers): the project's clean stop (one 'stopped:' line, 130 / 143), the
    missions that were running end with their reports and are recorded unfinished; --resume runs them (and the
    rest) and the results equal an uninterrupted sweep's."""
    stopped = tmp_path / "stopped"
    process = subprocess.Popen([sys.executable, "-c", SLOW_FAKE_SWEEP, *SWEEP, "--workers", "2", "--out",
                                str(stopped)], cwd=PROJECT_ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               text=True)
    deadline = time.monotonic() + 240
    while len(store_rows(stopped)) < 2:
        assert process.poll() is None, process.stderr.read()
        assert time.monotonic() < deadline, "the sweep did not get going"
        time.sleep(0.05)
    process.send_signal(signum)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 128 + signum, stderr
    assert stderr.strip().splitlines()[-1].startswith(f"stopped: {'interrupted' if signum == signal.SIGINT else 'terminated'}")
    assert "Traceback" not in stderr
    done = {key for key, _, _ in store_rows(stopped)}
    unfinished = unfinished_rows(stopped)
    assert unfinished and all(reason in ("interrupted", "terminated") and session == 1
                              for _, session, reason in unfinished)
    for key, _, _ in unfinished:
        assert key not in done
        # each that had begun (made its run directory) ended with its report; one handed to a worker just before
        # the stop may not have begun (seen under a loaded parallel suite): it has nothing, and the resume runs it
        assert (stopped / key / "report.json").is_file() or not (stopped / key).exists()

    monkeypatch.setattr(executive.mission.runner, "drake_robot", fake_robot_factory)
    assert main([*SWEEP, "--workers", "2", "--out", str(stopped), "--resume"]) == 0
    whole = tmp_path / "whole"
    assert main([*SWEEP, "--workers", "1", "--out", str(whole)]) == 0
    assert comparable(json.loads((stopped / "sweep.json").read_text())) == \
        comparable(json.loads((whole / "sweep.json").read_text()))
    rows = store_rows(stopped)
    assert [key for key, _, _ in rows] == [f"sample-{k:04d}" for k in range(6)]
    assert {session for key, session, _ in rows if key in {k for k, _, _ in unfinished}} == {2}


def test_run_directories_are_stored_resolved_whichever_way_out_was_typed(tmp_path, monkeypatch):
    monkeypatch.setattr(executive.mission.runner, "drake_robot", fake_robot_factory)
    monkeypatch.chdir(tmp_path)
    sweep = ["sweep", "--object", "Cup", "--samples", "2", "--seed", "1", "--order", "oracle"]
    assert main([*sweep, "--out", "relative/sweep"]) == 0
    assert main([*sweep, "--out", str(tmp_path / "relative" / "sweep"), "--resume"]) == 0
    out = tmp_path / "relative" / "sweep"
    with closing(sqlite3.connect(f"{(out / STORE).as_uri()}?mode=ro", uri=True)) as connection:
        stored = [row[0] for row in connection.execute("SELECT run_dir FROM missions ORDER BY key")]
    assert stored == [str(out / "sample-0000"), str(out / "sample-0001")]
    assert [r["run_dir"] for r in json.loads((out / "sweep.json").read_text())["results"]] == stored


@pytest.fixture(scope="module")
def finished_fake_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("finished") / "sweep"
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(executive.mission.runner, "drake_robot", fake_robot_factory)
        assert main(["sweep", "--object", "Cup", "--samples", "2", "--seed", "1", "--order", "oracle",
                     "--out", str(out)]) == 0
    return out


@pytest.fixture
def fake_sweep(finished_fake_sweep, tmp_path, monkeypatch):
    """A finished two-sample sweep of the tests' robot, a copy of its own for each test."""
    monkeypatch.setattr(executive.mission.runner, "drake_robot", fake_robot_factory)
    return Path(shutil.copytree(finished_fake_sweep, tmp_path / "sweep", symlinks=True))


@pytest.mark.parametrize("change, message", [
    (["--seed", "2"], "was begun with --seed 1, not --seed 2"),
    (["--samples", "3"], "was begun with --samples 2, not --samples 3"),
    (["--object", "Sandwich"], "was begun with --object Cup, not --object Sandwich"),
    (["--order", "nearest"], "was begun with --order oracle, not --order nearest"),
    (["--max-sim-time", "60"], "was begun with no --max-sim-time, not --max-sim-time 60.0"),
])
def test_a_resume_with_other_options_is_refused_in_one_line(fake_sweep, capsys, change, message):
    options = {"--object": "Cup", "--samples": "2", "--seed": "1", "--order": "oracle"}
    options.update(zip(change[::2], change[1::2]))
    before = (fake_sweep / "manifest.json").read_text()
    capsys.readouterr()
    assert main(["sweep", *[part for item in options.items() for part in item], "--out", str(fake_sweep),
                 "--resume"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and "--resume" in err, err
    assert (fake_sweep / "manifest.json").read_text() == before  # nothing in the directory changed


def test_resuming_a_finished_sweep_runs_nothing_and_writes_the_same_summary(fake_sweep):
    first = json.loads((fake_sweep / "sweep.json").read_text())
    assert main(["sweep", "--object", "Cup", "--samples", "2", "--seed", "1", "--order", "oracle",
                 "--out", str(fake_sweep), "--resume"]) == 0
    assert comparable(json.loads((fake_sweep / "sweep.json").read_text())) == comparable(first)
    assert {session for _, session, _ in store_rows(fake_sweep)} == {1}


def test_a_store_of_another_version_or_none_at_all_is_refused(fake_sweep, tmp_path, capsys):
    with closing(sqlite3.connect(fake_sweep / STORE)) as connection, connection:
        connection.execute("UPDATE meta SET value = '99' WHERE key = 'version'")
    args = ["sweep", "--object", "Cup", "--samples", "2", "--seed", "1", "--order", "oracle", "--resume"]
    capsys.readouterr()
    assert main([*args, "--out", str(fake_sweep)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "a campaign store of version 99; this program resumes version 1" in err
    (fake_sweep / STORE).write_bytes(b"not a database at all, just bytes" * 100)
    assert main([*args, "--out", str(fake_sweep)]) == 2
    assert "not a campaign store" in capsys.readouterr().err
    assert main([*args, "--out", str(tmp_path / "new")]) == 2
    assert "holds no campaign to resume" in capsys.readouterr().err
    assert not (tmp_path / "new").exists()
    assert main(["eval", "--object", "Cup", "--robot-floor", "3", "--robot-xy", "3.75,3.5", "--resume"]) == 2
    assert "--resume is for the simulated missions; give --sim K2" in capsys.readouterr().err


def test_without_resume_an_earlier_campaign_is_replaced(fake_sweep):
    (fake_sweep / "sample-0001" / "stale").write_text("")
    assert main(["sweep", "--object", "Cup", "--samples", "1", "--seed", "5", "--order", "oracle",
                 "--out", str(fake_sweep)]) == 0
    assert [key for key, _, _ in store_rows(fake_sweep)] == ["sample-0000"]
    assert not (fake_sweep / "sample-0001").exists()


def test_eval_sim_is_a_campaign_too(tmp_path, monkeypatch, capsys):
    """`eval --sim` on the tests' robot: a resume runs nothing again and gives the same figures; another --seed
    is refused."""
    monkeypatch.setattr(executive.mission.runner, "drake_robot", fake_robot_factory)
    args = ["eval", "--object", "Cup", "--robot-floor", "3", "--robot-xy", "3.75,3.5", "--trials", "20", "--sim", "2",
            "--strategies", "paper-eu,oracle", "--format", "json", "--sim-out", str(tmp_path)]
    assert main(args) == 0
    first = [row for row in json.loads(capsys.readouterr().out) if row.get("source") == "simulation"]
    assert [key for key, _, _ in store_rows(tmp_path)] == [f"trial-000{t}-{s}" for t in (0, 1)
                                                            for s in ("oracle", "paper-eu")]
    assert main([*args, "--resume"]) == 0
    assert [row for row in json.loads(capsys.readouterr().out) if row.get("source") == "simulation"] == first
    assert {session for _, session, _ in store_rows(tmp_path)} == {1}
    assert main([*args, "--resume", "--seed", "4"]) == 2
    assert "was begun with --seed 0, not --seed 4" in capsys.readouterr().err


# --- backends: generic missions, no robot ---------------------------------------------------------

def _writes_its_run_directory(scenario: Path, run_dir: Path) -> dict:
    run_dir.mkdir(parents=True)
    (run_dir / "where.json").write_text(json.dumps({"run_dir": str(run_dir)}))
    print("a line for the log")
    return {"outcome": "done", "scenario": scenario.read_text()}


def _kills_its_process(scenario: Path, run_dir: Path) -> dict:
    os.kill(os.getpid(), signal.SIGKILL)
    return {}


def _raises(scenario: Path, run_dir: Path) -> dict:
    raise RuntimeError("the mission fell over")


def _crash(task: MissionTask, cause: str, wall_time: float) -> dict:
    return {"outcome": CRASH, "cause": cause}


def _run_generic(out: Path, backend) -> dict:
    tasks = [MissionTask("fine", {"k": 0}, "scenario: fine\n", _writes_its_run_directory),
             MissionTask("dies", {"k": 1}, "scenario: dies\n", _kills_its_process),
             MissionTask("raises", {"k": 2}, "scenario: raises\n", _raises)]
    with Campaign.open(out, "test", {"--seed": 0}, tasks) as campaign:
        return {record.key: record for record in campaign.run(backend, _crash)}


def _check_generic(out: Path, records: dict) -> None:
    assert records["fine"].outcome == "done" and records["fine"].figures["scenario"] == "scenario: fine\n"
    assert json.loads((out / "fine" / "where.json").read_text()) == {"run_dir": str(out / "fine")}
    assert "a line for the log" in (out / "logs" / "fine.log").read_text()
    assert records["dies"].outcome == CRASH and records["dies"].attempts == 2  # retried once
    assert records["raises"].outcome == CRASH and records["raises"].attempts == 1  # it would raise again
    assert "the mission fell over" in records["raises"].figures["cause"]
    assert json.loads((out / "results" / "dies.json").read_text())["outcome"] == CRASH


def test_local_processes_retry_a_dying_worker_once_then_record_a_crash(tmp_path):
    _check_generic(tmp_path / "c", _run_generic(tmp_path / "c", LocalProcesses(2)))


def _reports_its_threads(scenario: Path, run_dir: Path) -> dict:
    from threadpoolctl import threadpool_info

    cv2.GaussianBlur(np.zeros((2048, 2048), np.float32), (9, 9), 2.0)  # OpenCV's pool works in the worker
    blas = [pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"]
    return {"outcome": "done", "blas": blas, "opencv": cv2.getNumThreads(), "llvmpipe": os.environ.get("LP_NUM_THREADS")}


@pytest.mark.parametrize("workers", [1, 2])
def test_a_local_worker_s_libraries_start_the_cores_divided_by_the_workers_in_threads(tmp_path, workers):
    """Missions side by side on one machine: each worker's OpenBLAS, OpenCV and llvmpipe threads are its share of the
    cores (threads of their own only compete with the other workers'), the driver's as they were once the campaign
    ends; a driver whose OpenCV pool has threads forks workers that use OpenCV (resizing the pool in a worker hung)."""
    from threadpoolctl import threadpool_info

    cv2.GaussianBlur(np.zeros((2048, 2048), np.float32), (9, 9), 2.0)  # the driver's pool started
    driver_opencv = cv2.getNumThreads()
    driver_blas = [pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"]
    tasks = [MissionTask(f"m{k}", {"k": k}, "scenario: threads\n", _reports_its_threads) for k in range(workers)]
    with Campaign.open(tmp_path / "c", "test", {"--seed": 0}, tasks) as campaign:
        records = list(campaign.run(LocalProcesses(workers), _crash))
    share = max(1, len(os.sched_getaffinity(0)) // workers)
    assert len(records) == workers and driver_blas  # numpy's OpenBLAS is loaded in the driver, before the fork
    for record in records:
        assert record.figures["blas"] == [share] * len(driver_blas), record.figures
        assert record.figures["opencv"] == share and record.figures["llvmpipe"] == str(share)
    assert [pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"] == driver_blas
    assert cv2.getNumThreads() == driver_opencv


@pytest.mark.ray
def test_ray_tasks_return_their_run_directory_and_retry_a_dying_worker_once(tmp_path):
    """A Ray task runs in a scratch directory of its node; its files come back to DIR, paths in them too."""
    cloudpickle = pytest.importorskip("ray.cloudpickle")  # Ray's workers cannot import this module: by value

    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    try:
        _check_generic(tmp_path / "c", _run_generic(tmp_path / "c", RayCluster("auto", 2)))
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


@pytest.mark.parametrize("listening", [False, True], ids=["closed port", "a port that is not a Ray head's"])
@pytest.mark.parametrize("command", [["sweep", "--object", "Cup", "--samples", "2"],
                                     ["eval", "--object", "Cup", "--robot-floor", "3", "--robot-xy", "3.75,3.5",
                                      "--trials", "2", "--sim", "1"]], ids=["sweep", "eval"])
def test_an_unreachable_ray_address_is_one_line_within_15_s(tmp_path, capsys, listening, command):
    """Ray's own connect waits minutes, then ends the process with its log line; this is bad input at once."""
    pytest.importorskip("ray")
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        if listening:
            sock.listen(1)  # accepts connections, never answers: not Ray's GCS
        address = f"127.0.0.1:{sock.getsockname()[1]}"
        out = "--out" if command[0] == "sweep" else "--sim-out"
        started = time.monotonic()
        assert main([*command, "--ray", address, out, str(tmp_path / "c")]) == 2
        took = time.monotonic() - started
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: --ray {address}: "), lines
    assert ("no Ray cluster answers" if listening else "Connection refused") in lines[0]
    assert took < 15 and not (tmp_path / "c").exists()


def test_the_backend_follows_the_options():
    assert isinstance(backend_for(None, None), LocalProcesses) and backend_for(None, None).workers == 1
    assert backend_for(3, "auto").cpus == 3 and backend_for(None, "10.0.0.5:6379").address == "10.0.0.5:6379"


# --- the must-show: real missions on Ray --------------------------------------------------------

@pytest.mark.drake
@pytest.mark.ray
@pytest.mark.parametrize("signum, whom", [(signal.SIGTERM, "the driver"), (signal.SIGINT, "its process group")],
                         ids=["SIGTERM", "Ctrl-C"])
def test_a_stopped_ray_sweep_stops_cleanly_and_resume_reruns_its_missions(tmp_path, monkeypatch, request, signum,
                                                                         whom):
    """A `--ray auto` sweep stopped while its missions run on Ray: the project's clean stop (one 'stopped:' line,
    130 / 143, in seconds, not Ray's 'cannot connect to GCS' minute), the missions recorded unfinished; a resume
    (here on local processes, with the tests' robot: where missions run is not compared) reruns them."""
    pytest.importorskip("ray")
    out = tmp_path / "ray"
    scratch = Path(tempfile.mkdtemp(prefix="osr-", dir="/tmp"))  # Ray's sockets go under TMPDIR: 107 bytes at most
    request.addfinalizer(lambda: shutil.rmtree(scratch, ignore_errors=True))
    sweep = [*SWEEP[:4], "2", *SWEEP[5:], "--max-sim-time", "30"]
    process = subprocess.Popen([sys.executable, "-m", "executive", *sweep, "--ray", "auto", "--workers", "2",
                                "--out", str(out)], cwd=PROJECT_ROOT, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True, start_new_session=True,
                               env={**os.environ, "TMPDIR": str(scratch), "RAY_USAGE_STATS_ENABLED": "0"})
    deadline = time.monotonic() + 300
    while not list(scratch.glob("objsearch-campaign-*/sample-*/events.jsonl")):  # a mission under way on Ray
        assert process.poll() is None, process.stderr.read()
        assert time.monotonic() < deadline, "no mission started on Ray"
        time.sleep(0.2)
    signalled = time.monotonic()
    if whom == "the driver":
        process.send_signal(signum)
    else:
        os.killpg(process.pid, signum)  # what Ctrl-C in a terminal does: the whole foreground group
    _, stderr = process.communicate(timeout=120)
    stop_seconds = time.monotonic() - signalled
    assert process.returncode == 128 + signum, stderr[-2000:]
    last = stderr.strip().splitlines()[-1]
    assert last.startswith(f"stopped: {'interrupted' if signum == signal.SIGINT else 'terminated'}"), stderr[-2000:]
    assert "GCS" not in stderr and stop_seconds < 60, (stop_seconds, stderr[-2000:])
    unfinished = {key for key, _, _ in unfinished_rows(out)}
    assert unfinished and not unfinished & {key for key, _, _ in store_rows(out)}

    monkeypatch.setattr(executive.mission.runner, "drake_robot", fake_robot_factory)
    assert main([*sweep, "--workers", "2", "--out", str(out), "--resume"]) == 0
    rows = store_rows(out)
    assert [key for key, _, _ in rows] == ["sample-0000", "sample-0001"]
    assert {session for key, session, _ in rows if key in unfinished} == {2}


@pytest.mark.drake
@pytest.mark.ray
def test_a_small_sweep_on_ray_equals_the_local_processes_one(tmp_path):
    """Four real Drake missions, each cut at 30 s of simulated time, on a local Ray instance the test starts
    (2 CPUs) and on 2 local processes: the same results, sample by sample."""
    pytest.importorskip("ray")
    sweep = ["sweep", "--object", "Cup", "--samples", "4", "--seed", "0", "--order", "oracle", "--max-sim-time",
             "30", "--workers", "2"]
    local_sweep = run_executive(*sweep, "--out", str(tmp_path / "local"))  # forks: not from this process
    assert local_sweep.returncode == 0, local_sweep.stderr
    assert main([*sweep, "--ray", "auto", "--out", str(tmp_path / "ray")]) == 0
    local, ray = (json.loads((tmp_path / name / "sweep.json").read_text()) for name in ("local", "ray"))
    assert comparable(ray) == comparable(local)
    assert ray["backends"] == ["Ray, a local instance (2 CPUs)"] and local["backends"] == ["2 local processes"]
    for result in ray["results"]:
        assert result["outcome"] in OUTCOMES and result["outcome"] != CRASH, result["cause"]
        run_dir = Path(result["run_dir"])
        report = json.loads((run_dir / "report.json").read_text())
        assert report["sim_time"] == result["sim_time"]
        assert str(tmp_path / "ray") in (run_dir / "events.jsonl").read_text()  # the scratch path was replaced
