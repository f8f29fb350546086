"""The experience store Pexp: seeded from commonsense, updated per observation, safe against a killed process."""
from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from knowledge.building_model import Miss, Sighting
from knowledge.commonsense import LidstoneModel, LocationTuple
from knowledge.experience import SCHEMA_VERSION, ExperienceStore, ExperienceStoreError
from knowledge.instance_belief import InstanceSighting, TimedMiss
from knowledge.location_model import LocationModel

PROJECT_ROOT = Path(__file__).resolve().parents[1]
SEED = [LocationTuple("Cup", "Kitchen")] * 3 + [LocationTuple("Cup", "OfficeRoom"), LocationTuple("Pen", "OfficeRoom")]
OFFICE_SIGHTING = (Sighting("desk-south", "office-1"), ["OfficeRoom"])


def see(store: ExperienceStore, object_class: str, mission: str = "m1", room_types=("OfficeRoom",)) -> None:
    """A sighting from the office desk, adding a Pexp tuple per room type."""
    store.record_outcome("building", mission, object_class, [(Sighting("desk-south", "office-1"), list(room_types))])


def test_store_starts_from_commonsense_and_counts_updates(tmp_path: Path) -> None:
    path = tmp_path / "exp.sqlite"
    with ExperienceStore(path, SEED) as store:
        assert store.counts() == {("Cup", "Kitchen"): 3, ("Cup", "OfficeRoom"): 1, ("Pen", "OfficeRoom"): 1}
        before = store.lidstone().likelihood("Cup", "OfficeRoom")
        see(store, "Cup")
        see(store, "Stapler")
        assert store.revision == 2 and store.observation_count() == 2 and store.mission_count("building") == 1
        after = store.lidstone()
        assert after.likelihood("Cup", "OfficeRoom") == pytest.approx((2 + 0.5) / (4 + 0.5 * 3))
        assert before == pytest.approx((1 + 0.5) / (2 + 0.5 * 2))  # the new class also raised n to 3
        assert "Stapler" in after.object_classes
    # reopening keeps the updates and does not seed again
    with ExperienceStore(path, SEED) as store:
        assert store.counts()[("Cup", "Kitchen")] == 3
        assert store.counts()[("Cup", "OfficeRoom")] == 2
        assert store.observation_count() == 2


def test_location_model_sees_new_experience(tmp_path: Path) -> None:
    with ExperienceStore(tmp_path / "exp.sqlite", SEED) as store:
        model = LocationModel({"cs": LidstoneModel.from_tuples(SEED), "exp": store}, {"cs": 0.5, "exp": 0.5})
        first = model.probability("OfficeRoom", "Cup")
        for _ in range(10):
            see(store, "Cup")
        assert model.probability("OfficeRoom", "Cup") > first


def test_not_a_store_is_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "notes.sqlite"
    path.write_text("this is not a database, just some notes that are long enough " * 20)
    with pytest.raises(ExperienceStoreError, match="notes.sqlite: not a usable experience store"):
        ExperienceStore(path, SEED)


WRITER = textwrap.dedent("""
    import sys
    from knowledge.commonsense import LocationTuple
    from knowledge.experience import ExperienceStore
    from knowledge.building_model import Miss, Sighting
    store = ExperienceStore(sys.argv[1], [LocationTuple("Cup", "Kitchen")] * 3)
    i = 0
    while True:  # each outcome: a mission of its own, a sighting with two room types and three misses
        misses = [Miss(f"shelf-{k}", "lab", 1.0, 0.9) for k in range(3)]
        store.record_outcome("building", f"mission-{i}", f"Object{i % 7}",
                             [(Sighting("desk-south", "office-1"), ["OfficeRoom", "LaboratoryRoom"])], misses)
        i += 1
        print(i, flush=True)
""")


def test_killed_writer_leaves_a_consistent_store_with_every_committed_update(tmp_path: Path) -> None:
    path = tmp_path / "exp.sqlite"
    env = {**os.environ, "PYTHONPATH": str(PROJECT_ROOT)}
    writer = subprocess.Popen([sys.executable, "-c", WRITER, str(path)], stdout=subprocess.PIPE, text=True, env=env)
    assert writer.stdout is not None
    confirmed = 0
    for line in writer.stdout:  # kill it mid-stream, after a good number of commits
        confirmed = int(line)
        if confirmed >= 200:
            break
    os.kill(writer.pid, signal.SIGKILL)
    writer.wait(timeout=30)
    assert writer.returncode == -signal.SIGKILL

    raw = sqlite3.connect(path)
    assert raw.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    raw.close()
    with ExperienceStore(path, []) as store:
        observations = store.observation_count()
        counts = store.counts()
        missions = store.mission_count("building")
        sightings = store._connection.execute("SELECT COUNT(*) FROM sightings").fetchone()[0]
        misses = store._connection.execute("SELECT COUNT(*) FROM misses").fetchone()[0]
    assert missions >= confirmed  # everything it had reported committed is there
    # every outcome was one transaction: its tuples, its sighting and its misses, never a part of them
    assert counts.pop(("Cup", "Kitchen")) == 3
    assert sum(counts.values()) == observations == 2 * missions
    assert sightings == missions and misses == 3 * missions


SCHEMA_1 = """
CREATE TABLE counts (object_class TEXT NOT NULL, room_type TEXT NOT NULL, count INTEGER NOT NULL CHECK (count > 0),
                     PRIMARY KEY (object_class, room_type));
CREATE TABLE observations (id INTEGER PRIMARY KEY AUTOINCREMENT, object_class TEXT NOT NULL,
                           room_type TEXT NOT NULL, time REAL NOT NULL);
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
INSERT INTO counts VALUES ('Cup', 'Kitchen', 4), ('Cup', 'OfficeRoom', 1);
INSERT INTO observations (object_class, room_type, time) VALUES ('Cup', 'Kitchen', 1.0);
INSERT INTO meta VALUES ('initialised', '0');
"""


def old_store(path: Path) -> Path:
    """A store as the project wrote it before it learned rooms and places (schema 1)."""
    connection = sqlite3.connect(path)
    connection.executescript(SCHEMA_1)
    connection.close()
    return path


def test_a_buildings_own_tuples_are_told_from_those_of_other_buildings(tmp_path: Path) -> None:
    """A building's learning model counts its own sightings itself, so the room-type model it starts from holds the
    tuples the store learned elsewhere and not those of its own sightings (nor does a store opened again forget it)."""
    path = tmp_path / "exp.sqlite"
    with ExperienceStore(path, SEED) as store:
        see(store, "Cup")  # in "building"
        store.record_outcome("other building", "m2", "Cup", [OFFICE_SIGHTING])
        assert store.counts()[("Cup", "OfficeRoom")] == 3
        assert store.counts_without_map("building") == {("Cup", "Kitchen"): 3, ("Cup", "OfficeRoom"): 2,
                                                        ("Pen", "OfficeRoom"): 1}
        elsewhere = store.without_map("building")
        revision = elsewhere.revision
        see(store, "Stapler", mission="m3")  # a class only this building has: no tuple of it elsewhere
        assert elsewhere.revision == revision + 1
        assert "Stapler" not in elsewhere.lidstone().object_classes and "Stapler" in store.lidstone().object_classes
    with ExperienceStore(path, read_only=True) as store:
        assert store.counts_without_map("other building")[("Cup", "OfficeRoom")] == 2


def test_a_store_of_the_older_schema_opens_migrated_with_its_counts(tmp_path: Path) -> None:
    path = old_store(tmp_path / "old.sqlite")
    with ExperienceStore(path, read_only=True) as store:  # read as it is: counts, and no sightings yet
        assert store.counts()[("Cup", "Kitchen")] == 4 and store.room_evidence("building", "Cup").empty
    with ExperienceStore(path, SEED) as store:  # opened for writing: migrated, not seeded again
        assert store.counts() == {("Cup", "Kitchen"): 4, ("Cup", "OfficeRoom"): 1}
        assert store.observation_count() == 1
        see(store, "Cup")
        assert store.room_evidence("building", "Cup").sightings == {("office-1", "desk-south"): 1}
    raw = sqlite3.connect(path)
    assert raw.execute("SELECT value FROM meta WHERE key = 'schema'").fetchone()[0] == str(SCHEMA_VERSION)
    raw.close()


def test_a_store_of_a_newer_schema_is_refused_and_left_alone(tmp_path: Path) -> None:
    path = old_store(tmp_path / "new.sqlite")
    raw = sqlite3.connect(path)
    raw.execute("INSERT INTO meta VALUES ('schema', ?)", (str(SCHEMA_VERSION + 1),))
    raw.commit()
    raw.close()
    before = path.read_bytes()
    for read_only in (False, True):
        with pytest.raises(ExperienceStoreError, match=f"new.sqlite: experience store of schema {SCHEMA_VERSION + 1}, "
                                                       f"newer than this program's {SCHEMA_VERSION}"):
            ExperienceStore(path, SEED, read_only=read_only)
    assert path.read_bytes() == before


def test_another_programs_database_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "notes.sqlite"
    raw = sqlite3.connect(path)
    raw.execute("CREATE TABLE notes (text TEXT)")
    raw.close()
    with pytest.raises(ExperienceStoreError, match="notes.sqlite: an SQLite file, but not an experience store"):
        ExperienceStore(path, SEED)


def test_misses_count_only_for_missions_that_never_saw_the_class(tmp_path: Path) -> None:
    with ExperienceStore(tmp_path / "exp.sqlite", SEED) as store:
        shelf = Miss("shelf-south", "lab", 1.2, 1.0)
        store.record_outcome("building", "found", "Cup", [], [shelf])
        see(store, "Cup", mission="found")  # later in the same mission: the cup was seen, the miss is explained
        store.record_outcome("building", "failed", "Cup", [], [shelf, Miss("bench-west", "lab", 2.0, 0.5)])
        store.record_outcome("other building", "elsewhere", "Cup", [], [shelf])
        evidence = store.room_evidence("building", "Cup")
        assert evidence.sightings == {("office-1", "desk-south"): 1}
        assert [list(misses) for misses in evidence.unexplained] == [[("lab", "shelf-south", 1.0),
                                                                       ("lab", "bench-west", 0.5)]]
        assert store.room_evidence("building", "Sandwich").empty


SCHEMA_2 = SCHEMA_1 + """
CREATE TABLE missions (id INTEGER PRIMARY KEY AUTOINCREMENT, label TEXT NOT NULL UNIQUE, map TEXT NOT NULL,
                       time REAL NOT NULL);
CREATE TABLE sightings (id INTEGER PRIMARY KEY AUTOINCREMENT, mission INTEGER NOT NULL REFERENCES missions (id),
                        object_class TEXT NOT NULL, room TEXT, site TEXT NOT NULL);
CREATE TABLE misses (id INTEGER PRIMARY KEY AUTOINCREMENT, mission INTEGER NOT NULL REFERENCES missions (id),
                     object_class TEXT NOT NULL, room TEXT, site TEXT NOT NULL,
                     distance REAL NOT NULL CHECK (distance >= 0),
                     reliability REAL NOT NULL CHECK (reliability BETWEEN 0 AND 1));
INSERT INTO meta VALUES ('schema', '2');
INSERT INTO missions (label, map, time) VALUES ('m1', 'building', 1000.0), ('m2', 'building', 2000.0);
INSERT INTO sightings (mission, object_class, room, site) VALUES (1, 'Cup', 'office-1', 'desk-south');
INSERT INTO misses (mission, object_class, room, site, distance, reliability)
    VALUES (2, 'Cup', 'lab', 'shelf-south', 1.2, 1.0);
"""


def test_a_store_of_schema_2_opens_migrated_its_rows_at_their_missions_time(tmp_path: Path) -> None:
    path = tmp_path / "two.sqlite"
    connection = sqlite3.connect(path)
    connection.executescript(SCHEMA_2)
    connection.close()
    with ExperienceStore(path, read_only=True) as store:  # read as it is: no objects, no times
        assert store.room_evidence("building", "Cup").sightings == {("office-1", "desk-south"): 1}
        assert store.instance_sightings("building") == [] and store.timed_misses("building") == []
    with ExperienceStore(path, SEED) as store:
        assert store.room_evidence("building", "Cup").sightings == {("office-1", "desk-south"): 1}
        assert store.timed_misses("building") == [TimedMiss("shelf-south", "Cup", 2000.0, 1.0)]
        store.record_outcome("building", "m3", "Cup", [(Sighting("desk-south", "office-1", "cup-1"), [])], (), 3000.0)
        assert store.instance_sightings("building") == [InstanceSighting("cup-1", "Cup", "desk-south", 3000.0)]
    raw = sqlite3.connect(path)
    assert raw.execute("SELECT value FROM meta WHERE key = 'schema'").fetchone()[0] == str(SCHEMA_VERSION) == "4"
    raw.close()


def test_a_store_of_schema_3_opens_migrated_its_tuples_another_buildings(tmp_path: Path) -> None:
    """Schema 3 did not note which map a tuple came from: migrated, its tuples count as learned elsewhere."""
    path = tmp_path / "three.sqlite"
    with ExperienceStore(path, SEED, initial_furniture=[LocationTuple("Cup", "Cupboard")]) as store:
        see(store, "Cup")
    raw = sqlite3.connect(path)
    raw.executescript("ALTER TABLE observations DROP COLUMN map; UPDATE meta SET value = '3' WHERE key = 'schema';")
    raw.close()
    with ExperienceStore(path, read_only=True) as store:
        assert store.counts_without_map("building") == store.counts()
    with ExperienceStore(path, SEED, initial_furniture=[LocationTuple("Cup", "Cupboard")]) as store:
        assert store.counts_without_map("building") == store.counts() and store.counts()[("Cup", "OfficeRoom")] == 2
        assert store.furniture_counts() == {("Cup", "Cupboard"): 1}  # not seeded again
        see(store, "Cup", mission="m2")
        assert store.counts_without_map("building")[("Cup", "OfficeRoom")] == 2
    raw = sqlite3.connect(path)
    assert raw.execute("SELECT value FROM meta WHERE key = 'schema'").fetchone()[0] == str(SCHEMA_VERSION)
    raw.close()


def test_a_known_object_seen_again_where_it_was_is_no_new_draw_of_where_cups_are(tmp_path: Path) -> None:
    with ExperienceStore(tmp_path / "exp.sqlite", SEED) as store:
        def sight(mission: str, site: str, instance: str | None, time: float) -> None:
            store.record_outcome("building", mission, "Cup", [(Sighting(site, "office-1", instance), [])], (), time)

        sight("m1", "desk-south", "cup-1", 10.0)  # first seen: a draw
        sight("m2", "desk-south", "cup-1", 20.0)  # still there: it stayed, no new draw
        sight("m3", "desk-north", "cup-1", 30.0)  # moved: a new draw
        sight("m4", "desk-south", None, 40.0)  # an object the robot cannot tell apart: a draw, as before
        assert store.room_evidence("building", "Cup").sightings == {("office-1", "desk-south"): 2,
                                                                     ("office-1", "desk-north"): 1}
        assert [s.time for s in store.instance_sightings("building")] == [10.0, 20.0, 30.0]
