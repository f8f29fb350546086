"""The robot's own experience in an embedded SQLite file: what it saw where, and where it looked in vain.

Three levels, written together:
- Pexp(x|ρ), tuple counts of the same Lidstone form as the commonsense model (the paper's second model):
  the store starts from the commonsense tuples, and every sighting adds one per room type of its room, noted with
  its map (`without_map`: the counts a building's own learning model starts from, which must not count that
  building's sightings a second time: knowledge/building_model.py counts them, type by type and room by room);
- Pexp(x|κ), the furniture level's counts (knowledge.location_model), the same way: the store starts from the
  commonsense furniture tuples, and every sighting adds one per kind the level knows of what it was seen in
  (KnowledgeBase.furniture_kinds_of; none for a top, a room's centre or a kind the level does not know);
- this building's record: per mission (a label, the map) the sites where an object of a class was seen
  (and which object, when the robot knew it) and the sites searched without seeing one, with the distance and
  the detector's reliability there, each at the mission clock's time (knowledge/building_model.py learns room
  and place shares from them, knowledge/persistence.py how long objects stay).

Every outcome is one committed transaction in WAL mode, so a process killed at any instant leaves a
consistent file holding every outcome that had returned. A store written by an older version of the
project (schema 1: `counts` and `observations` only; schema 2: no furniture counts, and sightings and misses
without objects and times, which then take their mission's time; schema 3: tuples without their map, which then
count as another building's) is migrated when opened for writing, in one
transaction, the furniture counts seeded from the commonsense furniture tuples; opened read-only it is read as it
is (schema 1 holds no sightings, schema 2 no objects, neither holds furniture counts: the furniture level then has
the commonsense source alone). A store of a newer schema than this program's is refused.
"""
from __future__ import annotations

import logging
import sqlite3
import time
from collections import Counter
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
from typing import Iterable, Iterator, Sequence

from knowledge.building_model import Miss, RoomEvidence, Sighting
from knowledge.commonsense import DEFAULT_LAMBDA, LidstoneModel, LocationTuple
from knowledge.instance_belief import InstanceSighting, TimedMiss

log = logging.getLogger(__name__)

SCHEMA_VERSION = 4
_TABLES = (
    """CREATE TABLE IF NOT EXISTS counts (
        object_class TEXT NOT NULL,
        room_type TEXT NOT NULL,
        count INTEGER NOT NULL CHECK (count > 0),
        PRIMARY KEY (object_class, room_type))""",
    """CREATE TABLE IF NOT EXISTS observations (
        id INTEGER PRIMARY KEY AUTOINCREMENT,
        object_class TEXT NOT NULL,
        room_type TEXT NOT NULL,
        time REAL NOT NULL,
        map TEXT)""",
    "CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)",
)
_BUILDING_TABLES = (  # schema 2, with schema 3's columns (instance, time) for a new store
    """CREATE TABLE IF NOT EXISTS missions (
        id INTEGER PRIMARY KEY AUTOINCREMENT,
        label TEXT NOT NULL UNIQUE,
        map TEXT NOT NULL,
        time REAL NOT NULL)""",
    """CREATE TABLE IF NOT EXISTS sightings (
        id INTEGER PRIMARY KEY AUTOINCREMENT,
        mission INTEGER NOT NULL REFERENCES missions (id),
        object_class TEXT NOT NULL,
        room TEXT,
        site TEXT NOT NULL,
        instance TEXT,
        logo TEXT,
        time REAL)""",
    """CREATE TABLE IF NOT EXISTS misses (
        id INTEGER PRIMARY KEY AUTOINCREMENT,
        mission INTEGER NOT NULL REFERENCES missions (id),
        object_class TEXT NOT NULL,
        room TEXT,
        site TEXT NOT NULL,
        distance REAL NOT NULL CHECK (distance >= 0),
        reliability REAL NOT NULL CHECK (reliability BETWEEN 0 AND 1),
        time REAL)""",
    "CREATE INDEX IF NOT EXISTS sightings_by_class ON sightings (object_class, mission)",
    "CREATE INDEX IF NOT EXISTS misses_by_class ON misses (object_class, mission)",
)
_FURNITURE_TABLES = (  # schema 3
    """CREATE TABLE IF NOT EXISTS furniture_counts (
        object_class TEXT NOT NULL,
        furniture_type TEXT NOT NULL,
        count INTEGER NOT NULL CHECK (count > 0),
        PRIMARY KEY (object_class, furniture_type))""",
)
_INSTANCE_COLUMNS = (  # from schema 2: which object a sighting was of and its logo, and when each sighting and miss was
    "ALTER TABLE sightings ADD COLUMN instance TEXT",
    "ALTER TABLE sightings ADD COLUMN logo TEXT",
    "ALTER TABLE sightings ADD COLUMN time REAL",
    "ALTER TABLE misses ADD COLUMN time REAL",
    "UPDATE sightings SET time = (SELECT time FROM missions WHERE missions.id = sightings.mission)",
    "UPDATE misses SET time = (SELECT time FROM missions WHERE missions.id = misses.mission)",
)
_TUPLE_MAP_COLUMN = (  # from schema 3: the map of the sighting each Pexp tuple came from (NULL: not known)
    "ALTER TABLE observations ADD COLUMN map TEXT",
)


class ExperienceStoreError(RuntimeError):
    """The experience file cannot be opened or is not an experience store this program can use."""


class ExperienceStore:
    """Room-type tuple counts and this building's sightings and misses, persisted transactionally."""

    def __init__(self, path: Path | str, initial_tuples: Iterable[LocationTuple] = (),
                 lam: float = DEFAULT_LAMBDA, read_only: bool = False,
                 initial_furniture: Iterable[LocationTuple] = ()):
        """Open (or create and seed) the store; `read_only` opens an existing file without writing to it,
        and a file that does not exist yet as the seed alone, in memory (what a new store would hold).
        `initial_furniture`: the furniture tuples a new store's (or a migrated one's) furniture counts start from."""
        self.path = Path(path)
        self.lam = lam
        self._revision = 0
        self._model: LidstoneModel | None = None
        self._furniture_model: LidstoneModel | None = None
        self._elsewhere: dict[str, LidstoneModel] = {}
        furniture = list(initial_furniture)
        try:
            if read_only and self.path.exists():
                self._connection = self._open_read_only()
                self._check_version(self._schema_version())
            else:
                target = ":memory:" if read_only else self.path
                self._connection = sqlite3.connect(target, isolation_level=None)  # explicit transactions
                self._create_or_migrate(initial_tuples, furniture)
            self._has_building = self._table_exists("missions")
            self._has_furniture = self._table_exists("furniture_counts")
            self._has_instances = self._has_building and "instance" in self._columns("sightings")
            self._has_tuple_maps = "map" in self._columns("observations")
        except sqlite3.DatabaseError as error:
            self._close_quietly()
            raise ExperienceStoreError(f"{self.path}: not a usable experience store ({error})") from None
        except ExperienceStoreError:
            self._close_quietly()
            raise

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

    def _close_quietly(self) -> None:
        connection = getattr(self, "_connection", None)
        if connection is not None:
            connection.close()

    def _table_exists(self, name: str) -> bool:
        return self._connection.execute("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?",
                                        (name,)).fetchone() is not None

    def _columns(self, table: str) -> set[str]:
        return {row[1] for row in self._connection.execute(f"PRAGMA table_info({table})")}

    def _schema_version(self) -> int:
        """1 for a store of before the building record (no 'schema' entry), else the recorded version."""
        row = self._connection.execute("SELECT value FROM meta WHERE key = 'schema'").fetchone()
        return int(row[0]) if row is not None else 1

    def _check_version(self, version: int) -> None:
        if version > SCHEMA_VERSION:
            raise ExperienceStoreError(f"{self.path}: experience store of schema {version}, newer than this "
                                       f"program's {SCHEMA_VERSION}; open it with a newer objsearch or use another file")

    def _create_or_migrate(self, tuples: Iterable[LocationTuple], furniture: Iterable[LocationTuple]) -> None:
        """A new file gets every table and the commonsense seed, an older store the new tables (and the furniture
        seed); each in one transaction, so a process killed meanwhile leaves the file as it was. A file this program
        cannot use is refused before anything is written to it."""
        tables = {row[0] for row in self._connection.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if tables and "meta" not in tables:
            raise ExperienceStoreError(f"{self.path}: an SQLite file, but not an experience store "
                                       f"(it has {', '.join(sorted(tables))})")
        version = self._schema_version() if "meta" in tables else 0
        self._check_version(version)
        self._connection.execute("PRAGMA journal_mode=WAL")
        if version == SCHEMA_VERSION:
            return
        counts = Counter((t.object_class, t.room_type) for t in tuples) if version == 0 else Counter()
        kinds = Counter((t.object_class, t.room_type) for t in furniture) if version < 3 else Counter()
        with self._transaction():
            for statement in (*_TABLES, *_BUILDING_TABLES, *(_INSTANCE_COLUMNS if version == 2 else ()),
                              *_FURNITURE_TABLES, *(_TUPLE_MAP_COLUMN if 0 < version < SCHEMA_VERSION else ())):
                self._connection.execute(statement)
            self._connection.executemany("INSERT INTO counts VALUES (?, ?, ?)",
                                         [(x, rho, c) for (x, rho), c in counts.items()])
            self._connection.executemany("INSERT INTO furniture_counts VALUES (?, ?, ?)",
                                         [(x, kind, c) for (x, kind), c in kinds.items()])
            self._connection.execute("INSERT OR IGNORE INTO meta VALUES ('initialised', ?)", (str(time.time()),))
            self._connection.execute("INSERT OR REPLACE INTO meta VALUES ('schema', ?)", (str(SCHEMA_VERSION),))
        if version == 0:
            log.info("initialised experience store %s with %d tuples", self.path, sum(counts.values()))
        else:
            log.info("migrated experience store %s from schema %d to %d", self.path, version, SCHEMA_VERSION)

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

    def record_outcome(self, map_name: str, mission: str, object_class: str,
                       sightings: Sequence[tuple[Sighting, Sequence[str]] | tuple[Sighting, Sequence[str], Sequence[str]]],
                       misses: Sequence[Miss] = (), at_time: float | None = None) -> list[bool]:
        """Add one search outcome: each sighting with the room types it adds a Pexp tuple for (and, as a third item,
        the kinds of furniture it adds a furniture tuple for), and the misses, under `mission` (a label; created on
        its first outcome) in map `map_name`, at `at_time` (the mission's clock; None: unknown, and the mission's
        record takes the time of writing). A sighting of a known object at the site it was last seen at adds no
        tuples: it is no new draw of where objects of the class are (as `room_evidence` counts it). Returns, once the
        whole outcome is committed, which sightings were draws."""
        now = time.time() if at_time is None else at_time
        drawn = []
        with self._transaction():
            execute = self._connection.execute
            execute("INSERT OR IGNORE INTO missions (label, map, time) VALUES (?, ?, ?)", (mission, map_name, now))
            (mission_id,) = execute("SELECT id FROM missions WHERE label = ?", (mission,)).fetchone()
            for sighting, room_types, *furniture in sightings:
                last = execute("SELECT s.site FROM sightings s JOIN missions m ON m.id = s.mission WHERE m.map = ? "
                               "AND s.instance = ? ORDER BY s.time DESC, s.id DESC LIMIT 1",
                               (map_name, sighting.instance)).fetchone() if sighting.instance is not None else None
                drawn.append(last is None or last[0] != sighting.site)
                for kind in (furniture[0] if furniture and drawn[-1] else ()):
                    execute("INSERT INTO furniture_counts VALUES (?, ?, 1) ON CONFLICT (object_class, furniture_type) "
                            "DO UPDATE SET count = count + 1", (object_class, kind))
                for rho in room_types if drawn[-1] else ():
                    execute("INSERT INTO counts VALUES (?, ?, 1) "
                            "ON CONFLICT (object_class, room_type) DO UPDATE SET count = count + 1", (object_class, rho))
                    execute("INSERT INTO observations (object_class, room_type, time, map) VALUES (?, ?, ?, ?)",
                            (object_class, rho, now, map_name))
                execute("INSERT INTO sightings (mission, object_class, room, site, instance, logo, time) "
                        "VALUES (?, ?, ?, ?, ?, ?, ?)", (mission_id, object_class, sighting.room, sighting.site,
                                                          sighting.instance, sighting.logo, at_time))
            self._connection.executemany(
                "INSERT INTO misses (mission, object_class, room, site, distance, reliability, time) "
                "VALUES (?, ?, ?, ?, ?, ?, ?)",
                [(mission_id, object_class, miss.room, miss.site, miss.distance, miss.reliability, at_time)
                 for miss in misses])
        self._revision += 1
        self._model = None
        self._furniture_model = None
        self._elsewhere = {}
        return drawn

    def room_evidence(self, map_name: str, object_class: str) -> RoomEvidence:
        """The sightings of `object_class` in map `map_name`, and the misses of its missions that never saw one.

        A sighting of a known object at the site it was last seen at is no new draw of where objects of the class
        are (it only stayed: knowledge/persistence.py learns from that); its first sighting and one elsewhere are."""
        if not self._has_building:
            return RoomEvidence()
        previous = ("LAG(s.site) OVER (PARTITION BY s.instance ORDER BY s.time, s.id)" if self._has_instances
                    else "NULL")
        instance = "s.instance" if self._has_instances else "NULL"
        rows = self._connection.execute(
            f"SELECT room, site, COUNT(*) FROM (SELECT s.room, s.site, s.object_class, {instance} AS instance, "
            f"{previous} AS previous FROM sightings s JOIN missions m ON m.id = s.mission WHERE m.map = ?) "
            "WHERE object_class = ? AND (instance IS NULL OR previous IS NULL OR previous != site) "
            "GROUP BY room, site", (map_name, object_class))
        sightings = {(room, site): count for room, site, count in rows}
        unexplained: dict[int, list[tuple[str | None, str, float]]] = {}
        for mission, room, site, reliability in self._connection.execute(
                "SELECT x.mission, x.room, x.site, x.reliability FROM misses x JOIN missions m ON m.id = x.mission "
                "WHERE m.map = ? AND x.object_class = ? AND NOT EXISTS (SELECT 1 FROM sightings s "
                "WHERE s.mission = x.mission AND s.object_class = x.object_class) ORDER BY x.id",
                (map_name, object_class)):
            unexplained.setdefault(mission, []).append((room, site, reliability))
        return RoomEvidence(sightings, list(unexplained.values()))

    def instance_sightings(self, map_name: str) -> list[InstanceSighting]:
        """Every sighting of a known object in map `map_name` whose time is known, in time order."""
        if not self._has_instances:
            return []
        rows = self._connection.execute(
            "SELECT s.instance, s.object_class, s.site, s.time FROM sightings s JOIN missions m ON m.id = s.mission "
            "WHERE m.map = ? AND s.instance IS NOT NULL AND s.time IS NOT NULL ORDER BY s.time, s.id", (map_name,))
        return [InstanceSighting(*row) for row in rows]

    def instance_logos(self, map_name: str) -> dict[str, str]:
        """The last logo read on each known object in map `map_name`."""
        if not self._has_instances:
            return {}
        rows = self._connection.execute(
            "SELECT s.instance, s.logo FROM sightings s JOIN missions m ON m.id = s.mission WHERE m.map = ? "
            "AND s.instance IS NOT NULL AND s.logo IS NOT NULL ORDER BY s.time, s.id", (map_name,))
        return dict(rows.fetchall())

    def timed_misses(self, map_name: str) -> list[TimedMiss]:
        """Every miss in map `map_name` whose time is known, in time order."""
        if not self._has_instances:
            return []
        rows = self._connection.execute(
            "SELECT x.site, x.object_class, x.time, x.reliability FROM misses x JOIN missions m ON m.id = x.mission "
            "WHERE m.map = ? AND x.time IS NOT NULL ORDER BY x.time, x.id", (map_name,))
        return [TimedMiss(*row) for row in rows]

    def mission_count(self, map_name: str) -> int:
        """Missions recorded in map `map_name`."""
        if not self._has_building:
            return 0
        return int(self._connection.execute("SELECT COUNT(*) FROM missions WHERE map = ?", (map_name,)).fetchone()[0])

    def counts(self) -> dict[tuple[str, str], int]:
        rows = self._connection.execute("SELECT object_class, room_type, count FROM counts")
        return {(x, rho): c for x, rho, c in rows}

    def counts_without_map(self, map_name: str) -> dict[tuple[str, str], int]:
        """`counts` less the tuples the sightings in map `map_name` added (those of a store older than schema 4 read as
        it is, whose tuples name no map, are all kept)."""
        counts = self.counts()
        if self._has_tuple_maps:
            for x, rho, count in self._connection.execute(
                    "SELECT object_class, room_type, COUNT(*) FROM observations WHERE map = ? "
                    "GROUP BY object_class, room_type", (map_name,)):
                counts[(x, rho)] -= count
        return {pair: count for pair, count in counts.items() if count > 0}

    def without_map(self, map_name: str) -> "CountsElsewhere":
        """The store as a room-type source that has not seen map `map_name`: what a building's learning model starts
        from (knowledge.ranking.Ranker.beliefs), its own sightings being counted by the model itself."""
        return CountsElsewhere(self, map_name)

    def lidstone_without_map(self, map_name: str) -> LidstoneModel:
        """`counts_without_map` as a Lidstone model (rebuilt only after an update)."""
        model = self._elsewhere.get(map_name)
        if model is None:
            model = self._elsewhere[map_name] = LidstoneModel(self.counts_without_map(map_name), self.lam)
        return model

    def observation_count(self) -> int:
        """Pexp tuples recorded since the seed."""
        return int(self._connection.execute("SELECT COUNT(*) FROM observations").fetchone()[0])

    @property
    def revision(self) -> int:
        """Bumped by every `record_outcome` in this process, so cached probabilities know to refresh."""
        return self._revision

    def lidstone(self) -> LidstoneModel:
        """The current counts as a Lidstone model (rebuilt only after an update)."""
        if self._model is None:
            self._model = LidstoneModel(self.counts(), self.lam)
        return self._model

    def furniture_counts(self) -> dict[tuple[str, str], int]:
        """(object class, kind of furniture) -> tuples counted; empty for a store older than schema 3 read as it is."""
        if not self._has_furniture:
            return {}
        rows = self._connection.execute("SELECT object_class, furniture_type, count FROM furniture_counts")
        return {(x, kind): c for x, kind, c in rows}

    def furniture_lidstone(self) -> LidstoneModel:
        """The furniture counts as a Lidstone model Pexp(x|κ) (rebuilt only after an update)."""
        if self._furniture_model is None:
            self._furniture_model = LidstoneModel(self.furniture_counts(), self.lam)
        return self._furniture_model

    @property
    def furniture(self) -> "FurnitureCounts | None":
        """The furniture level's source (knowledge.location_model), None for a store that holds no furniture counts
        (an older one opened read-only, or one whose seed had none)."""
        return FurnitureCounts(self) if self.furniture_counts() else None

    def close(self) -> None:
        self._connection.close()

    def __enter__(self) -> "ExperienceStore":
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.close()


class CountsElsewhere:
    """The store's room-type counts less those of one map's sightings, as a source of the location model."""

    def __init__(self, store: ExperienceStore, map_name: str):
        self._store, self.map_name = store, map_name

    @property
    def revision(self) -> int:
        return self._store.revision

    def lidstone(self) -> LidstoneModel:
        return self._store.lidstone_without_map(self.map_name)


class FurnitureCounts:
    """The store's furniture counts as a source of the location model's furniture level."""

    def __init__(self, store: ExperienceStore):
        self._store = store

    @property
    def revision(self) -> int:
        return self._store.revision

    def lidstone(self) -> LidstoneModel:
        return self._store.furniture_lidstone()


def _connect_store(uri: str) -> sqlite3.Connection:
    """A connection to an existing store's URI, checked to hold the store's tables."""
    connection = sqlite3.connect(uri, uri=True, isolation_level=None)
    try:
        connection.execute("SELECT count(*) FROM counts JOIN meta ON 1 = 0").fetchone()
    except sqlite3.DatabaseError:
        connection.close()
        raise
    return connection
