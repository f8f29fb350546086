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

from knowledge.commonsense import LidstoneModel, LocationTuple
from knowledge.experience import ExperienceStore, ExperienceStoreError
from knowledge.location_model import LocationModel

PROJECT_ROOT = Path(__file__).resolve().parents[1]
SEED = [LocationTuple("Cup", "Kitchen")] * 3 + [LocationTuple("Cup", "OfficeRoom"), LocationTuple("Pen", "OfficeRoom")]


def test_store_starts_from_commonsense_and_counts_updates(tmp_path: Path) -> None:
    path = tmp_path / "exp.sqlite"
    with ExperienceStore(path, SEED) as store:
        assert store.counts() == {("Cup", "Kitchen"): 3, ("Cup", "OfficeRoom"): 1, ("Pen", "OfficeRoom"): 1}
        before = store.lidstone().likelihood("Cup", "OfficeRoom")
        store.record("Cup", "OfficeRoom")
        store.record("Stapler", "OfficeRoom")
        assert store.revision == 2 and store.observation_count() == 2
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
            store.record("Cup", "OfficeRoom")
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
    store = ExperienceStore(sys.argv[1], [LocationTuple("Cup", "Kitchen")] * 3)
    i = 0
    while True:
        store.record(f"Object{i % 7}", "OfficeRoom")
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
    assert observations >= confirmed  # everything it had reported committed is there
    # counts and the observation log were written in the same transactions: never one without the other
    assert counts.pop(("Cup", "Kitchen")) == 3
    assert sum(counts.values()) == observations
