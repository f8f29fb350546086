"""The robot's own experience Pexp(x|ρ): tuple counts in an embedded SQLite file.

Same Lidstone form as the commonsense model; the store starts from the commonsense tuples (as in the
paper) and every observed (object class, room type) adds one. Each update is a single committed
transaction in WAL mode, so a process killed at any instant leaves a consistent file holding every
update that had returned.
"""
from __future__ import annotations

import logging
import sqlite3
import time
from collections import Counter
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
from typing import Iterable, Iterator

from knowledge.commonsense import DEFAULT_LAMBDA, LidstoneModel, LocationTuple

log = logging.getLogger(__name__)

_SCHEMA = """
CREATE TABLE IF NOT EXISTS counts (
    object_class TEXT NOT NULL,
    room_type TEXT NOT NULL,
    count INTEGER NOT NULL CHECK (count > 0),
    PRIMARY KEY (object_class, room_type)
);
CREATE TABLE IF NOT EXISTS observations (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    object_class TEXT NOT NULL,
    room_type TEXT NOT NULL,
    time REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
"""


class ExperienceStoreError(RuntimeError):
    """The experience file cannot be opened or is not an experience store."""


class ExperienceStore:
    """Counts of observed (object class, room type) tuples, persisted transactionally."""

    def __init__(self, path: Path | str, initial_tuples: Iterable[LocationTuple] = (),
                 lam: float = DEFAULT_LAMBDA, read_only: bool = False):
        """Open (or create and seed) the store; `read_only` opens an existing file without writing to it,
        and a file that does not exist yet as the seed alone, in memory (what a new store would hold)."""
        self.path = Path(path)
        self.lam = lam
        self._revision = 0
        self._model: LidstoneModel | None = None
        try:
            if read_only and self.path.exists():
                self._connection = self._open_read_only()
            else:
                target = ":memory:" if read_only else self.path
                self._connection = sqlite3.connect(target, isolation_level=None)  # explicit transactions
                self._connection.execute("PRAGMA journal_mode=WAL")
                self._connection.executescript(_SCHEMA)
                self._initialise(initial_tuples)
        except sqlite3.DatabaseError as error:
            raise ExperienceStoreError(f"{self.path}: not a usable experience store ({error})") from None

    def _open_read_only(self) -> sqlite3.Connection:
        """The file opened for reading only. A WAL-mode file needs its shared-memory index beside it; where that
        cannot be created (a read-only directory) nobody can be writing the file, so it is read as immutable."""
        uri = self.path.resolve().as_uri()
        try:
            return _connect_store(f"{uri}?mode=ro")
        except sqlite3.OperationalError as error:
            if "unable to open" not in str(error):
                raise
        return _connect_store(f"{uri}?mode=ro&immutable=1")

    def _initialise(self, tuples: Iterable[LocationTuple]) -> None:
        """Seed a fresh file with the commonsense counts, once, in one transaction."""
        if self._connection.execute("SELECT 1 FROM meta WHERE key = 'initialised'").fetchone():
            return
        counts = Counter((t.object_class, t.room_type) for t in tuples)
        with self._transaction():
            self._connection.executemany("INSERT INTO counts VALUES (?, ?, ?)",
                                         [(x, rho, c) for (x, rho), c in counts.items()])
            self._connection.execute("INSERT INTO meta VALUES ('initialised', ?)", (str(time.time()),))
        log.info("initialised experience store %s with %d tuples", self.path, sum(counts.values()))

    @contextmanager
    def _transaction(self) -> Iterator[None]:
        """One BEGIN IMMEDIATE ... COMMIT; rolled back if anything inside raises."""
        self._connection.execute("BEGIN IMMEDIATE")
        try:
            yield
        except BaseException:
            self._connection.execute("ROLLBACK")
            raise
        self._connection.execute("COMMIT")

    def record(self, object_class: str, room_type: str, at_time: float | None = None) -> None:
        """Add one observed tuple; returns only once the update is committed."""
        with self._transaction():
            self._connection.execute(
                "INSERT INTO counts VALUES (?, ?, 1) "
                "ON CONFLICT (object_class, room_type) DO UPDATE SET count = count + 1",
                (object_class, room_type))
            self._connection.execute("INSERT INTO observations (object_class, room_type, time) VALUES (?, ?, ?)",
                                     (object_class, room_type, time.time() if at_time is None else at_time))
        self._revision += 1
        self._model = None

    def counts(self) -> dict[tuple[str, str], int]:
        rows = self._connection.execute("SELECT object_class, room_type, count FROM counts")
        return {(x, rho): c for x, rho, c in rows}

    def observation_count(self) -> int:
        return int(self._connection.execute("SELECT COUNT(*) FROM observations").fetchone()[0])

    @property
    def revision(self) -> int:
        """Bumped by every `record` in this process, so cached probabilities know to refresh."""
        return self._revision

    def lidstone(self) -> LidstoneModel:
        """The current counts as a Lidstone model (rebuilt only after an update)."""
        if self._model is None:
            self._model = LidstoneModel(self.counts(), self.lam)
        return self._model

    def close(self) -> None:
        self._connection.close()

    def __enter__(self) -> "ExperienceStore":
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.close()


def _connect_store(uri: str) -> sqlite3.Connection:
    """A connection to an existing store's URI, checked to hold the store's tables."""
    connection = sqlite3.connect(uri, uri=True, isolation_level=None)
    try:
        connection.execute("SELECT count(*) FROM counts JOIN meta ON 1 = 0").fetchone()
    except sqlite3.DatabaseError:
        connection.close()
        raise
    return connection
