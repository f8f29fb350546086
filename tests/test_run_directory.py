"""executive/run_directory.py: a run directory belongs to its run (manifest, lock, nothing foreign touched)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from executive.run_directory import LOCK, MANIFEST, RunDirectory, RunDirectoryError, check_output_file
from executive.errors import InputError

PLANNED = ("report.json", "trees")
KEPT = ("store.sqlite",)


def run_once(path: Path, planned=PLANNED, kind: str = "run") -> RunDirectory:
    """A complete run that writes its planned outputs and the kept store."""
    with RunDirectory.claim(path, kind, planned, KEPT) as directory:
        directory.begin()
        for name in planned:
            if "." in name:
                (path / name).write_text("{}")
            else:
                (path / name).mkdir()
                (path / name / "a.txt").write_text("x")
        store = path / KEPT[0]
        store.write_text(store.read_text() + "+" if store.exists() else "+")
    return directory


def entries(path: Path) -> list[str]:
    return sorted(p.name for p in path.iterdir())


def test_a_new_directory_gets_a_manifest_of_what_the_run_wrote(tmp_path):
    out = tmp_path / "a" / "b"
    run_once(out)
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["kind"] == "run" and manifest["status"] == "finished" and manifest["pid"] == os.getpid()
    assert manifest["outputs"] == ["report.json", "trees"] and manifest["kept"] == ["store.sqlite"]
    assert entries(out) == [LOCK, MANIFEST, "report.json", "store.sqlite", "trees"]


def test_a_rerun_replaces_only_its_own_outputs_and_keeps_the_store_and_foreign_files(tmp_path):
    run_once(tmp_path)
    (tmp_path / "trees" / "stale.txt").write_text("old")
    (tmp_path / "notes.txt").write_text("mine")  # the user's, added to a run directory
    (tmp_path / ".report.json.abc123").write_text("half")  # a temporary file a killed write left behind
    run_once(tmp_path, planned=("trees",))
    assert not (tmp_path / "report.json").exists()  # the earlier run's, not written this time
    assert not (tmp_path / "trees" / "stale.txt").exists() and (tmp_path / "trees" / "a.txt").exists()
    assert (tmp_path / "notes.txt").read_text() == "mine" and (tmp_path / "store.sqlite").read_text() == "++"
    assert not (tmp_path / ".report.json.abc123").exists()


def test_a_directory_that_is_not_a_run_directory_is_refused_untouched(tmp_path):
    (tmp_path / "trees").mkdir()
    (tmp_path / "trees" / "__init__.py").write_text("code")
    with pytest.raises(RunDirectoryError, match=r"--out .*: not empty and not a run directory \(holds trees\)"):
        RunDirectory.claim(tmp_path, "run", PLANNED)
    assert entries(tmp_path) == ["trees"] and (tmp_path / "trees" / "__init__.py").read_text() == "code"


def test_another_kind_of_run_directory_is_refused(tmp_path):
    run_once(tmp_path, kind="trees")
    with pytest.raises(RunDirectoryError, match="holds the outputs of a 'trees' run, not of 'run'"):
        RunDirectory.claim(tmp_path, "run", PLANNED)


def test_a_planned_name_the_earlier_run_did_not_write_is_refused(tmp_path):
    run_once(tmp_path, planned=("trees",))
    (tmp_path / "report.json").write_text("someone else's")
    with pytest.raises(RunDirectoryError, match="report.json was not written by an earlier run"):
        RunDirectory.claim(tmp_path, "run", PLANNED)
    assert (tmp_path / "report.json").read_text() == "someone else's"


def test_a_manifest_that_names_paths_outside_the_directory_is_refused(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep")
    out = tmp_path / "out"
    run_once(out)
    manifest = json.loads((out / MANIFEST).read_text())
    manifest["outputs"].append("../victim.txt")
    (out / MANIFEST).write_text(json.dumps(manifest))
    with pytest.raises(RunDirectoryError, match="not a run manifest of this program"):
        RunDirectory.claim(out, "run", PLANNED)
    assert victim.read_text() == "keep"


def test_a_claim_that_never_begins_leaves_no_trace(tmp_path):
    out = tmp_path / "new" / "run"
    with RunDirectory.claim(out, "run", PLANNED):
        assert (out / LOCK).exists()
    assert entries(tmp_path) == []
    with RunDirectory.claim(tmp_path, "run", PLANNED):
        pass
    assert entries(tmp_path) == []


def test_a_second_claim_names_the_process_that_holds_the_directory(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys, time; from executive.run_directory import RunDirectory\n"
        f"d = RunDirectory.claim({str(tmp_path)!r}, 'run', ['report.json']); d.begin()\n"
        "print('claimed', flush=True); time.sleep(30)")], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "claimed"
        with pytest.raises(RunDirectoryError, match=rf"in use by another run \(pid {holder.pid}: "):
            RunDirectory.claim(tmp_path, "run", ["report.json"])
    finally:
        holder.kill()
        holder.wait()
    with RunDirectory.claim(tmp_path, "run", ["report.json"]) as directory:  # the kernel released the dead one's lock
        directory.begin()
    assert json.loads((tmp_path / MANIFEST).read_text())["status"] == "finished"


def test_outputs_named_during_the_run_are_claimed_before_they_are_written(tmp_path):
    with RunDirectory.claim(tmp_path, "sim", ["scenarios"]) as directory:
        directory.begin()
        directory.add_outputs(["trial-0", "trial-1"])
        assert json.loads((tmp_path / MANIFEST).read_text())["outputs"] == ["scenarios", "trial-0", "trial-1"]
        (tmp_path / "trial-0").mkdir()
    assert json.loads((tmp_path / MANIFEST).read_text())["outputs"] == ["trial-0"]


def test_a_path_that_cannot_be_a_directory_is_refused(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(RunDirectoryError, match="is a file, not a directory"):
        RunDirectory.claim(tmp_path / "file", "run", PLANNED)
    with pytest.raises(RunDirectoryError, match="a part of the path is a file"):
        RunDirectory.claim(tmp_path / "file" / "sub", "run", PLANNED)
    assert (tmp_path / "file").read_text() == "x"


@pytest.mark.parametrize("name, message", [("missing/figure.png", "does not exist"), (".", "is a directory")])
def test_an_output_file_needs_a_writable_directory(tmp_path, name, message):
    with pytest.raises(InputError, match=message):
        check_output_file("--out", tmp_path / name)
