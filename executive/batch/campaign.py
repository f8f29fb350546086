"""Campaigns: many missions, each recorded once it finishes, resumable, on local processes or on Ray.

`sweep` and `eval --sim` describe their missions as MissionTasks (a key such as `sample-0007`, the
inputs drawn for it, its scenario's text and the function that runs it) and hand them to a Campaign,
which owns the campaign directory DIR (a run directory, executive/run_directory.py):

    DIR/campaign.sqlite      the store: per finished mission one committed transaction (key, inputs,
                             outcome, figures, run directory, attempts), the options the campaign was
                             begun with, and its sessions (for the wall time of a resumed campaign)
    DIR/scenarios/KEY.yaml   each mission's scenario (`run` runs it again by itself)
    DIR/KEY/                 each mission's run directory (what `run --out` writes)
    DIR/logs/KEY.log         what the mission logged, and what Drake printed
    DIR/results/KEY.json     the mission's record, as the store holds it

Only the driver (this process) writes the store and DIR. With `resume` a campaign continues where it
stopped: missions in the store never run again, any other mission runs from scratch (its run directory
and log cleared first), and options that differ from those the campaign was begun with are refused
(InputError: one line, exit 2). Without it, DIR is replaced as the run-directory rules say.

Backends run one mission per worker and report its figures to the driver: LocalProcesses forks a
process per mission (`--workers N` at a time; it dies with the driver), RayCluster submits one Ray task
per mission (`--ray auto`: a local Ray instance; `--ray ADDRESS`: a running cluster). A Ray task runs
its mission in a scratch directory on its node and returns the run directory's files, packed, with its
figures: a worker's disk is not the driver's on a cluster, and this way no node needs a shared file
system, DIR is written by the driver alone, and a mission's run directory appears in DIR only whole.
A worker that dies (a crash in the physics, the OOM killer, a lost node) is retried once, then the
mission is recorded as a crash; a mission that raises is recorded as a crash at once (it would again).
"""
from __future__ import annotations

import ctypes
import io
import json
import logging
import math
import multiprocessing
import multiprocessing.connection
import os
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import tarfile
import tempfile
import time
import traceback
from collections import Counter, deque
from contextlib import closing, contextmanager
from dataclasses import asdict, dataclass
from hashlib import sha256
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Protocol, Sequence

from executive.errors import InputError
from executive.run_directory import RunDirectory, write_atomic
from executive.stop_signals import StopRequested, stop_signals
from executive.batch.threads import limit_threads, opencv_threads, threads_per_mission

log = logging.getLogger(__name__)

STORE = "campaign.sqlite"
STORE_FILES = (STORE, f"{STORE}-journal")  # SQLite's rollback journal is there while a commit is under way
SCENARIOS, RESULTS, LOGS = "scenarios", "results", "logs"
STORE_FORMAT = "objsearch-campaign"
STORE_VERSION = 1
STOP_GRACE = 60.0  # s a stopped local mission has to write its report before it is killed
RETRIES = 1  # a mission whose worker died runs once more before it is recorded as a crash
CONNECT_TIMEOUT = 10.0  # s until an unreachable `--ray ADDRESS` is bad input (the program's start on top)
RAY_DEFAULT_PORT = 6379  # a Ray head's GCS port where an address gives none
RELOCATED_SUFFIXES = (".json", ".jsonl", ".txt", ".log", ".yaml")  # text files that may name a Ray scratch path

Figures = dict[str, Any]  # what a mission measured, JSON; "outcome" names its class


@dataclass(frozen=True)
class MissionTask:
    """One mission of a campaign. `mission(scenario_file, run_dir)` runs it and returns its figures; it must
    be picklable for Ray (a module-level function, or a functools.partial of one)."""

    key: str  # the run directory's name, the log's, the store's key: "sample-0007"
    inputs: dict[str, Any]  # JSON: what was drawn for it (compared on resume, recorded with the figures)
    scenario: str  # the scenario's YAML text
    mission: Callable[[Path, Path], Figures]

    @property
    def digest(self) -> str:
        """What identifies the mission across sessions: its inputs and its scenario."""
        return sha256((_canonical(self.inputs) + "\n" + self.scenario).encode()).hexdigest()


@dataclass(frozen=True)
class MissionRecord:
    """A finished mission as the store holds it."""

    key: str
    inputs: dict[str, Any]
    outcome: str
    figures: Figures
    run_dir: str
    attempts: int


@dataclass(frozen=True)
class Job:
    """Where one task's files go on the machine that runs it."""

    task: MissionTask
    root: Path  # DIR, or a Ray worker's scratch directory

    @property
    def scenario_path(self) -> Path:
        return self.root / SCENARIOS / f"{self.task.key}.yaml"

    @property
    def run_dir(self) -> Path:
        return self.root / self.task.key

    @property
    def log_path(self) -> Path:
        return self.root / LOGS / f"{self.task.key}.log"


@dataclass(frozen=True)
class WorkerResult:
    """What a worker sends back: the mission's figures, or the error that stopped it before it had any."""

    figures: Figures | None
    error: str | None = None


@dataclass(frozen=True)
class Started:
    """A mission handed to a worker (a local process started, a Ray task submitted)."""

    job: Job


@dataclass(frozen=True)
class Finished:
    """A mission's end as a backend reports it: a worker's result, or `died` (after every retry)."""

    job: Job
    attempts: int
    wall_time: float
    result: WorkerResult | None = None
    died: str | None = None  # how the worker's process ended


class CampaignStoreError(InputError):
    """A campaign store this program cannot use (another format or version, not SQLite)."""


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


# --- the store --------------------------------------------------------------------------------

_UNFINISHED = """CREATE TABLE IF NOT EXISTS unfinished (
            key TEXT NOT NULL,
            session INTEGER NOT NULL REFERENCES sessions (id),
            reason TEXT NOT NULL,
            stopped REAL NOT NULL,
            PRIMARY KEY (key, session))"""  # added to version 1 (an older store gets it when it is resumed)


class CampaignStore:
    """The SQLite store in the campaign directory; every finished mission one committed transaction, and the
    missions a stopped session left running (`unfinished`: the next session runs them again)."""

    _SCHEMA = (
        "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)",
        """CREATE TABLE missions (
            key TEXT PRIMARY KEY,
            digest TEXT NOT NULL,
            inputs TEXT NOT NULL,
            outcome TEXT NOT NULL,
            figures TEXT NOT NULL,
            run_dir TEXT NOT NULL,
            attempts INTEGER NOT NULL,
            session INTEGER NOT NULL REFERENCES sessions (id),
            finished REAL NOT NULL)""",
        _UNFINISHED,
        """CREATE TABLE sessions (
            id INTEGER PRIMARY KEY AUTOINCREMENT,
            backend TEXT NOT NULL,
            started REAL NOT NULL,
            updated REAL NOT NULL)""",
    )

    def __init__(self, path: Path, connection: sqlite3.Connection, options: dict[str, Any]):
        self.path, self._connection = path, connection
        self.options = options  # what the campaign was begun with (option -> value)
        self.session: int | None = None

    @classmethod
    def create(cls, path: Path, kind: str, options: Mapping[str, Any]) -> "CampaignStore":
        """A new store (the file must not exist), its tables and meta in one transaction."""
        connection = cls._connect(path)
        with cls._transaction(connection):
            for statement in cls._SCHEMA:
                connection.execute(statement)
            connection.executemany("INSERT INTO meta VALUES (?, ?)", [
                ("format", STORE_FORMAT), ("version", str(STORE_VERSION)), ("kind", kind),
                ("options", _canonical(dict(options))), ("created", str(time.time()))])
        return cls(path, connection, dict(options))

    @classmethod
    def open(cls, path: Path, kind: str) -> "CampaignStore":
        """An existing store of this program's format and version and of `kind`; else CampaignStoreError."""
        if not path.is_file():
            raise CampaignStoreError(f"{path}: no campaign store to resume; leave out --resume to begin the campaign")
        try:
            connection = sqlite3.connect(f"{path.resolve().as_uri()}?mode=rw", uri=True, isolation_level=None)
            meta = dict(connection.execute("SELECT key, value FROM meta").fetchall())
        except sqlite3.DatabaseError as error:
            raise CampaignStoreError(f"{path}: not a campaign store ({error})") from None
        if meta.get("format") != STORE_FORMAT:
            connection.close()
            raise CampaignStoreError(f"{path}: not a campaign store (format {meta.get('format')!r})")
        if meta.get("version") != str(STORE_VERSION):
            connection.close()
            raise CampaignStoreError(f"{path}: a campaign store of version {meta.get('version')}; this program "
                                     f"resumes version {STORE_VERSION} only (leave out --resume to start over)")
        if meta.get("kind") != kind:
            connection.close()
            raise CampaignStoreError(f"{path}: a '{meta.get('kind')}' campaign, not '{kind}'")
        cls._configure(connection)
        connection.execute(_UNFINISHED)
        return cls(path, connection, json.loads(meta["options"]))

    @classmethod
    def _connect(cls, path: Path) -> sqlite3.Connection:
        connection = sqlite3.connect(path, isolation_level=None)  # explicit transactions
        cls._configure(connection)
        return connection

    @staticmethod
    def _configure(connection: sqlite3.Connection) -> None:
        # A rollback journal, not WAL: a process killed mid-commit leaves the last commit all the same, and a
        # reader watching the campaign (the sqlite3 shell) leaves no -wal/-shm files behind in DIR.
        connection.execute("PRAGMA journal_mode = DELETE")
        connection.execute("PRAGMA synchronous = FULL")

    @staticmethod
    @contextmanager
    def _transaction(connection: sqlite3.Connection) -> Iterator[None]:
        connection.execute("BEGIN IMMEDIATE")
        try:
            yield
        except BaseException:
            connection.execute("ROLLBACK")
            raise
        connection.execute("COMMIT")

    def digests(self) -> dict[str, str]:
        return dict(self._connection.execute("SELECT key, digest FROM missions").fetchall())

    def records(self) -> dict[str, MissionRecord]:
        rows = self._connection.execute("SELECT key, inputs, outcome, figures, run_dir, attempts FROM missions")
        return {key: MissionRecord(key, json.loads(inputs), outcome, json.loads(figures), run_dir, attempts)
                for key, inputs, outcome, figures, run_dir, attempts in rows}

    def begin_session(self, backend: str) -> None:
        now = time.time()
        with self._transaction(self._connection):
            cursor = self._connection.execute("INSERT INTO sessions (backend, started, updated) VALUES (?, ?, ?)",
                                              (backend, now, now))
        self.session = cursor.lastrowid

    def record(self, task: MissionTask, record: MissionRecord) -> None:
        """One finished mission, and the session's progress, in one committed transaction."""
        assert self.session is not None, "begin_session first"
        now = time.time()
        with self._transaction(self._connection):
            self._connection.execute(
                "INSERT INTO missions VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (record.key, task.digest, _canonical(record.inputs), record.outcome, json.dumps(record.figures),
                 record.run_dir, record.attempts, self.session, now))
            self._connection.execute("UPDATE sessions SET updated = ? WHERE id = ?", (now, self.session))

    def record_unfinished(self, keys: Sequence[str], reason: str) -> None:
        """The missions that were running when the session stopped, and why it stopped, in one transaction."""
        assert self.session is not None, "begin_session first"
        now = time.time()
        with self._transaction(self._connection):
            self._connection.executemany("INSERT INTO unfinished VALUES (?, ?, ?, ?)",
                                         [(key, self.session, reason, now) for key in keys])
            self._connection.execute("UPDATE sessions SET updated = ? WHERE id = ?", (now, self.session))

    def unfinished(self) -> dict[str, str]:
        """Each mission a stopped session left running and that no later session finished: key -> reason."""
        rows = self._connection.execute("SELECT key, reason FROM unfinished WHERE key NOT IN (SELECT key FROM "
                                        "missions) ORDER BY session, key")
        return dict(rows.fetchall())

    def end_session(self) -> None:
        if self.session is not None:
            with self._transaction(self._connection):
                self._connection.execute("UPDATE sessions SET updated = ? WHERE id = ?", (time.time(), self.session))

    def wall_time(self) -> float:
        """Seconds the campaign's sessions ran, each to its last recorded mission (or its end)."""
        return float(self._connection.execute("SELECT COALESCE(SUM(updated - started), 0) FROM sessions").fetchone()[0])

    def backends(self) -> list[str]:
        return [row[0] for row in self._connection.execute("SELECT backend FROM sessions ORDER BY id")]

    def close(self) -> None:
        self._connection.close()


# --- running one mission, wherever ---------------------------------------------------------------

@contextmanager
def mission_log(path: Path) -> Iterator[None]:
    """Everything the mission writes to stdout and stderr (log lines, Drake's C++ warnings) into its log file,
    for the stretch of the mission; the process's own streams and handlers are restored afterwards."""
    path.parent.mkdir(parents=True, exist_ok=True)
    saved = [os.dup(descriptor) for descriptor in (1, 2)]
    root = logging.getLogger()
    handlers, level, streams = list(root.handlers), root.level, (sys.stdout, sys.stderr)
    with path.open("w", encoding="utf-8", buffering=1) as log_file:
        for descriptor in (1, 2):
            os.dup2(log_file.fileno(), descriptor)
        sys.stdout = sys.stderr = log_file
        for handler in handlers:
            root.removeHandler(handler)
        handler = logging.StreamHandler(log_file)
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s", "%H:%M:%S"))
        root.addHandler(handler)
        root.setLevel(logging.INFO)
        try:
            yield
        finally:
            root.removeHandler(handler)
            for handler in handlers:
                root.addHandler(handler)
            root.setLevel(level)
            sys.stdout, sys.stderr = streams
            for descriptor, copy in zip((1, 2), saved):
                os.dup2(copy, descriptor)
                os.close(copy)


def execute(job: Job) -> WorkerResult:
    """Run the job's mission (its scenario file is in place) with its output in its log file."""
    with mission_log(job.log_path):
        try:
            return WorkerResult(job.task.mission(job.scenario_path, job.run_dir))
        except Exception as error:  # the owner's mission function classifies failures; this one it did not foresee
            traceback.print_exc()
            return WorkerResult(None, f"{type(error).__name__}: {error}")


def clear_mission(job: Job) -> None:
    """A mission about to run (again) starts from nothing: its run directory and log removed."""
    if job.run_dir.is_dir() and not job.run_dir.is_symlink():
        shutil.rmtree(job.run_dir)
    job.log_path.unlink(missing_ok=True)


def _death(exit_code: int | None) -> str:
    if exit_code is not None and exit_code < 0:
        return f"killed by signal {-exit_code}"
    return f"exit code {exit_code}"


# --- backends ------------------------------------------------------------------------------------

class Backend(Protocol):
    def describe(self) -> str: ...

    def connect(self) -> None:
        """Before the campaign directory changes: a cluster that cannot be reached is bad input."""

    def close(self) -> None: ...

    def run(self, jobs: Sequence[Job]) -> Iterator[Started | Finished]:
        """Run every job (its files laid out under the job's root, which is DIR), yield each as it is handed to
        a worker and as it finishes."""


def _die_with_parent(parent: int) -> None:
    """Linux: this process gets SIGKILL when its parent dies, so a killed campaign leaves no mission running
    into a directory the next session clears (prctl PR_SET_PDEATHSIG)."""
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def _local_child(job: Job, writer: multiprocessing.connection.Connection, parent: int, threads: int) -> None:
    _die_with_parent(parent)
    limit_threads(threads)
    try:
        writer.send(execute(job))
    except StopRequested as stop:  # the driver stopped the mission; its report is written, and nothing is sent
        sys.exit(stop.exit_code)  # quietly (multiprocessing would print a StopRequested's traceback)
    finally:
        writer.close()


class LocalProcesses:
    """A forked process per mission, `workers` at a time: the child inherits the loaded modules (no
    re-import), and a mission that takes its process down costs that mission, not the campaign."""

    def __init__(self, workers: int = 1):
        self.workers = workers

    def describe(self) -> str:
        return f"{self.workers} local process{'es' if self.workers != 1 else ''}"

    def connect(self) -> None:
        pass

    def close(self) -> None:
        pass

    def run(self, jobs: Sequence[Job]) -> Iterator[Started | Finished]:
        context = multiprocessing.get_context("fork")
        threads = threads_per_mission(self.workers)
        with opencv_threads(threads):  # before the forks: the workers inherit it
            pending = deque((job, 1) for job in jobs)
            running: dict[Any, tuple[multiprocessing.Process, Job, int, float]] = {}
            try:
                while pending or running:
                    while pending and len(running) < self.workers:
                        job, attempt = pending.popleft()
                        reader, writer = context.Pipe(duplex=False)
                        process = context.Process(target=_local_child, args=(job, writer, os.getpid(), threads),
                                                  name=job.task.key)
                        with stop_signals() as signals, signals.held():  # not in fork's own hooks; the child is known
                            process.start()
                            running[reader] = (process, job, attempt, time.monotonic())
                        writer.close()  # the child's end: EOF here once the child is gone
                        yield Started(job)
                    for reader in multiprocessing.connection.wait(list(running)):
                        process, job, attempt, started = running.pop(reader)
                        try:
                            result: WorkerResult | None = reader.recv()
                        except EOFError:
                            result = None
                        reader.close()
                        process.join()
                        wall_time = time.monotonic() - started
                        if result is not None:
                            yield Finished(job, attempt, wall_time, result)
                        elif attempt <= RETRIES:
                            log.warning("%s: the mission's process died (%s); running it again", job.task.key,
                                        _death(process.exitcode))
                            clear_mission(job)
                            pending.appendleft((job, attempt + 1))
                        else:
                            yield Finished(job, attempt, wall_time, died=_death(process.exitcode))
            finally:  # stopped (a signal, the consumer gone): the running missions end with their reports, unrecorded
                for process, *_ in running.values():
                    if process.is_alive():
                        os.kill(process.pid, signal.SIGTERM)
                for process, *_ in running.values():
                    process.join(STOP_GRACE)
                    if process.is_alive():  # forked before it could take the signal, or stuck: it ends now
                        process.kill()
                        process.join()


def _ray_mission(task: MissionTask) -> tuple[WorkerResult, bytes, str]:
    """A Ray task: the mission in a scratch directory of its node; its result, run directory and log packed."""
    limit_threads(1)  # the task's one CPU (num_cpus=1)
    scratch = Path(tempfile.mkdtemp(prefix="objsearch-campaign-"))
    try:
        job = Job(task, scratch)
        write_atomic(job.scenario_path, task.scenario)
        with opencv_threads(1):  # a Ray worker is a process of its own, not a fork of one using OpenCV's pool
            result = execute(job)
        packed = io.BytesIO()
        with tarfile.open(fileobj=packed, mode="w:gz") as archive:
            for path in (job.run_dir, job.log_path):
                if path.exists():
                    archive.add(path, arcname=str(path.relative_to(scratch)))
        return result, packed.getvalue(), str(scratch)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def unpack(job: Job, packed: bytes, scratch: str) -> None:
    """A Ray task's files into DIR, the scratch directory's name in their text replaced by DIR's."""
    clear_mission(job)
    with tarfile.open(fileobj=io.BytesIO(packed), mode="r:gz") as archive:
        archive.extractall(job.root, filter="data")
    for path in [job.log_path, *(job.run_dir.rglob("*") if job.run_dir.is_dir() else [])]:
        if path.is_file() and path.suffix in RELOCATED_SUFFIXES:
            text = path.read_text(encoding="utf-8", errors="surrogateescape")
            if scratch in text:
                path.write_text(text.replace(scratch, str(job.root)), encoding="utf-8", errors="surrogateescape")


def _host_and_port(address: str) -> tuple[str, int]:
    """A Ray address's host and port: "10.0.0.5:6379", "[::1]:6379", "ray://head:10001" or a bare host."""
    rest = address.removeprefix("ray://")
    host, colon, port = rest.rpartition(":")
    if not colon or "]" in port:
        host, port = rest, str(RAY_DEFAULT_PORT)
    host = host.strip("[]")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(f"--ray {address}: not an address (HOST:PORT, e.g. 10.0.0.5:6379, or auto)")
    return host, int(port)


GCS_PROBE = "import sys\nfrom ray._raylet import GcsClient\nGcsClient(address=sys.argv[1])\n"


def check_reachable(address: str) -> None:
    """InputError (one line) unless a Ray cluster answers at `address` within CONNECT_TIMEOUT: ray.init itself
    waits minutes for a head that does not answer and then ends the process with a log line of its own. A TCP
    connect first (a wrong host or port fails here at once), then Ray's handshake with the head's GCS in a child
    process that is killed when its time is up (a port that is not a Ray head's)."""
    host, port = _host_and_port(address)
    started = time.monotonic()
    try:
        socket.create_connection((host, port), timeout=CONNECT_TIMEOUT / 3).close()
    except OSError as error:
        reason = error.strerror or str(error) or type(error).__name__
        raise InputError(f"--ray {address}: cannot connect ({reason})") from None
    if address.startswith("ray://"):
        return  # the Ray Client server speaks its own protocol; ray.init reports what it says
    left = max(CONNECT_TIMEOUT - (time.monotonic() - started), 1.0)
    try:
        probe = subprocess.run([sys.executable, "-c", GCS_PROBE, f"{host}:{port}"], stdin=subprocess.DEVNULL,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=left)
    except subprocess.TimeoutExpired:
        raise InputError(f"--ray {address}: no Ray cluster answers there within {CONNECT_TIMEOUT:.0f} s "
                         f"(is it the head's GCS port, `ray start --head --port`?)") from None
    if probe.returncode != 0:
        raise InputError(f"--ray {address}: no Ray cluster answers there (the handshake failed)")


class RayCluster:
    """One Ray task per mission (one CPU each) on a local instance (`address` "auto", with `cpus` CPUs or all
    of them) or a running cluster (`ray start --head`'s address). Ray is imported only here."""

    def __init__(self, address: str, cpus: int | None = None):
        self.address, self.cpus = address, cpus
        self._started = False

    def describe(self) -> str:
        if self.address == "auto":
            cpus = self.cpus or os.cpu_count()
            return f"Ray, a local instance ({cpus} CPU{'s' if cpus != 1 else ''})"
        return f"Ray at {self.address}"

    def connect(self) -> None:
        try:
            import ray
        except ImportError:
            raise InputError("--ray: Ray is not installed; install the cluster extra (pip install '.[cluster]')"
                             ) from None
        handlers = {signum: signal.getsignal(signum) for signum in (signal.SIGINT, signal.SIGTERM)}
        try:
            if self.address == "auto":
                ray.init(address="local", num_cpus=self.cpus, include_dashboard=False, log_to_driver=False,
                         configure_logging=False)
            else:
                ray.init(address=self.address, log_to_driver=False, configure_logging=False)
        except (ConnectionError, ValueError, RuntimeError, OSError) as error:  # OSError: a TMPDIR too long for
            raise InputError(f"--ray {self.address}: cannot connect ({str(error).splitlines()[0]})") from None  # sockets
        finally:
            for signum, handler in handlers.items():  # ray.init takes SIGTERM over; the campaign stops cleanly
                signal.signal(signum, handler)  # type: ignore[arg-type]
        self._started = True

    def close(self) -> None:
        if self._started:
            import ray

            ray.shutdown()
            self._started = False

    def run(self, jobs: Sequence[Job]) -> Iterator[Started | Finished]:
        import ray
        from ray.exceptions import RayTaskError

        remote = ray.remote(num_cpus=1, max_retries=RETRIES)(_ray_mission)
        submitted = {remote.remote(job.task): (job, time.monotonic()) for job in jobs}
        try:
            for job, _ in submitted.values():
                yield Started(job)
            while submitted:
                done, _ = ray.wait(list(submitted), num_returns=1)
                for ref in done:
                    job, started = submitted.pop(ref)
                    try:
                        result, packed, scratch = ray.get(ref)
                    except RayTaskError as error:  # raised in the task outside the mission (unpicklable input...)
                        yield Finished(job, 1, time.monotonic() - started,
                                       WorkerResult(None, str(error).strip().splitlines()[-1]))
                        continue
                    except ray.exceptions.RayError as error:  # the worker or its node died, after every retry
                        yield Finished(job, RETRIES + 1, time.monotonic() - started,
                                       died=f"{type(error).__name__}: {str(error).splitlines()[0]}")
                        continue
                    unpack(job, packed, scratch)
                    yield Finished(job, 1, time.monotonic() - started, result)
        finally:
            for ref in submitted:
                ray.cancel(ref, force=True)


def backend_for(workers: int | None, ray_address: str | None) -> Backend:
    """`--workers N` local processes, or Ray (`--ray auto|ADDRESS`; with auto, --workers gives its CPUs)."""
    if ray_address is not None:
        return RayCluster(ray_address, workers)
    return LocalProcesses(workers or 1)


# --- the campaign -----------------------------------------------------------------------------------

CrashFigures = Callable[[MissionTask, str, float], Figures]  # (task, cause, wall time) -> a crash's figures


class Campaign:
    """A claimed campaign directory and its store (use `open`, as a context manager)."""

    def __init__(self, directory: RunDirectory, kind: str, options: dict[str, Any], tasks: Sequence[MissionTask],
                 store: CampaignStore | None):
        self.directory, self.kind, self.options, self.tasks = directory, kind, options, list(tasks)
        self.path = directory.path
        self.store = store  # the earlier session's, when resuming; created by run otherwise
        self.resumed = store is not None

    @classmethod
    def open(cls, path: Path, kind: str, options: Mapping[str, Any], tasks: Sequence[MissionTask],
             outputs: Sequence[str] = (), resume: bool = False, option: str = "--out") -> "Campaign":
        """Claim DIR for a campaign of `kind` with these options and tasks (plus the owner's `outputs`, e.g. its
        summary). Everything that could refuse it is checked here, before DIR changes."""
        options = json.loads(_canonical(dict(options)))
        planned = [*STORE_FILES, SCENARIOS, RESULTS, LOGS, *outputs, *[task.key for task in tasks]]
        directory = RunDirectory.claim(path, kind, planned, option=option)
        try:
            store = cls._check_resume(directory, kind, options, tasks) if resume else None
        except BaseException:
            directory.release()
            raise
        return cls(directory, kind, options, tasks, store)

    @staticmethod
    def _check_resume(directory: RunDirectory, kind: str, options: dict[str, Any],
                      tasks: Sequence[MissionTask]) -> CampaignStore:
        where = f"--resume: {directory.path}"
        if directory.earlier_run is None:
            raise InputError(f"{where} holds no campaign to resume; leave out --resume to begin one")
        store = CampaignStore.open(directory.path / STORE, kind)
        try:
            for name in dict.fromkeys([*store.options, *options]):
                before, now = store.options.get(name), options.get(name)
                if before != now:
                    raise InputError(f"{where} was begun with {_shown(name, before)}, not {_shown(name, now)}; "
                                     f"give the same options, or leave out --resume to start it again")
            digests, ours = store.digests(), {task.key: task.digest for task in tasks}
            changed = next((key for key, digest in digests.items() if ours.get(key) != digest), None)
            if changed is not None:
                raise InputError(f"{where}: {changed} was drawn differently then (the map or the program changed?); "
                                 f"leave out --resume to start it again")
        except BaseException:
            store.close()
            raise
        return store

    def __enter__(self) -> "Campaign":
        return self

    def __exit__(self, *exc_info: Any) -> None:
        try:
            if self.store is not None:
                self.store.close()
        finally:
            self.directory.__exit__(*exc_info)

    def run(self, backend: Backend, crash: CrashFigures) -> list[MissionRecord]:
        """Run the tasks not in the store yet on `backend`, recording each as it finishes; every task's record,
        in the tasks' order."""
        backend.connect()
        try:
            if self.store is None:
                self.directory.begin()
                self.store = CampaignStore.create(self.path / STORE, self.kind, self.options)
            else:
                self.directory.resume()
            done = self.store.records()
            for record in done.values():  # a session killed between its commit and the record's file
                self._write_record(record, only_if_missing=True)
            jobs = []
            for task in self.tasks:
                job = Job(task, self.path.resolve())  # stored resolved: a resume by another path names the same
                write_atomic(job.scenario_path, task.scenario)
                if task.key not in done:
                    clear_mission(job)  # the mission that was running when the campaign stopped starts again
                    jobs.append(job)
            if done:
                log.info("%s: %d of %d missions are done; running the other %d on %s", self.path, len(done),
                         len(self.tasks), len(jobs), backend.describe())
            self.store.begin_session(backend.describe())
            running: dict[str, Job] = {}
            try:
                with closing(backend.run(jobs)) as events, ProgressBar(len(self.tasks), len(done)) as bar:
                    for event in events:
                        if isinstance(event, Started):
                            running[event.job.task.key] = event.job
                            continue
                        record = self._record_of(event, crash)
                        with stop_signals() as signals, signals.held():  # recorded and no longer running, at once
                            self.store.record(event.job.task, record)
                            running.pop(record.key, None)
                            done[record.key] = record
                        self._write_record(record)
                        bar.add(record.outcome)
            except BaseException as error:  # the backend has stopped its workers (each mission wrote its report)
                stop = _stop_of(error)
                if stop is not None:
                    self.store.record_unfinished(sorted(running), stop.reason)
                    log.warning("%s: stopped (%s); %d mission(s) left unfinished, run again by --resume: %s",
                                self.path, stop.reason, len(running), ", ".join(sorted(running)) or "none")
                raise
            self.store.end_session()
        finally:
            backend.close()
        return [done[task.key] for task in self.tasks]

    def _write_record(self, record: MissionRecord, only_if_missing: bool = False) -> None:
        path = self.path / RESULTS / f"{record.key}.json"
        if not (only_if_missing and path.is_file()):
            write_atomic(path, json.dumps(asdict(record), indent=2) + "\n")

    def _record_of(self, finished: Finished, crash: CrashFigures) -> MissionRecord:
        task = finished.job.task
        if finished.result is not None and finished.result.figures is not None:
            figures = finished.result.figures
        else:
            cause = (f"the mission's process died ({finished.died}) {finished.attempts} times; "
                     f"see {finished.job.log_path}") if finished.died else \
                f"the mission raised {finished.result.error if finished.result else '?'}; see {finished.job.log_path}"
            log.error("%s: %s", task.key, cause)
            figures = crash(task, cause, finished.wall_time)
        figures = json.loads(json.dumps(figures))  # as the store gives them back to a resumed campaign
        return MissionRecord(task.key, json.loads(_canonical(task.inputs)), str(figures["outcome"]), figures,
                             str(finished.job.run_dir), finished.attempts)

    def wall_time(self) -> float:
        assert self.store is not None
        return self.store.wall_time()

    def backends(self) -> list[str]:
        assert self.store is not None
        return self.store.backends()


def _stop_of(error: BaseException) -> StopRequested | None:
    """The stop an error is, or stands for: Ray turns the StopRequested a signal raised inside its calls into
    an error of its own, so a pending signal counts as the stop whatever arrived."""
    if isinstance(error, StopRequested):
        return error
    with stop_signals() as signals:
        return StopRequested(signals.pending) if signals.pending is not None else None


def _shown(name: str, value: Any) -> str:
    if value is None:
        return f"no {name}"
    if isinstance(value, bool):
        return name if value else f"--no-{name.removeprefix('--')}"
    return f"{name} {','.join(map(str, value)) if isinstance(value, list) else value}"


class ProgressBar:
    """Missions done of all, with the outcomes so far, on the driver's terminal only (tqdm's disable=None:
    nothing in a log file)."""

    def __init__(self, total: int, initial: int):
        from tqdm import tqdm

        self._bar = tqdm(total=total, initial=initial, desc="missions", unit="mission", disable=None,
                         file=sys.stderr, dynamic_ncols=True)
        self._counts: Counter[str] = Counter()

    def add(self, outcome: str) -> None:
        self._counts[outcome] += 1
        self._bar.set_postfix_str(", ".join(f"{kind} {count}" for kind, count in self._counts.most_common()),
                                  refresh=False)
        self._bar.update(1)

    def __enter__(self) -> "ProgressBar":
        return self

    def __exit__(self, *exc_info: Any) -> None:
        self._bar.close()


def missions_per_hour(count: int, wall_time: float) -> float:
    return round(count / wall_time * 3600, 1) if wall_time > 0 else math.nan
