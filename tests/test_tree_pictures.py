"""A sweep's missions have the same trees: their pictures are drawn once and copied (runner.dump_trees)."""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from executive.mission import runner
from executive.mission.scenario import load_scenario, open_knowledge, resolve

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"

pytestmark = pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz's dot is not on PATH")


def _spec(name: str):
    scenario = load_scenario(SCENARIOS / name)
    return resolve(scenario, open_knowledge(scenario)).mission_spec()


def test_a_tree_drawn_before_is_copied_byte_for_byte_not_drawn_again(tmp_path, monkeypatch):
    drawings = []
    real_run = subprocess.run

    def counting_run(command, *args, **kwargs):
        drawings.append(command)
        return real_run(command, *args, **kwargs)

    monkeypatch.setattr(runner.subprocess, "run", counting_run)
    spec, drawn = _spec("cup_mission.yaml"), tmp_path / "drawn"
    first = runner.dump_trees(spec, tmp_path / "first", drawn)
    pictures = [p for p in first if p.suffix in (".png", ".svg")]
    assert pictures and len(drawings) == len(pictures)
    second = runner.dump_trees(spec, tmp_path / "second", drawn)
    assert len(drawings) == len(pictures)  # nothing drawn the second time
    assert [p.name for p in second] == [p.name for p in first]
    for picture in pictures:
        assert (tmp_path / "second" / picture.name).read_bytes() == picture.read_bytes()
    runner.dump_trees(spec, tmp_path / "uncached")  # and what the copies replace: the same drawings
    assert len(drawings) == 2 * len(pictures)
    for picture in pictures:
        assert (tmp_path / "uncached" / picture.name).read_bytes() == picture.read_bytes()


def test_another_tree_is_drawn_anew(tmp_path):
    drawn = tmp_path / "drawn"
    runner.dump_trees(_spec("cup_mission.yaml"), tmp_path / "cup", drawn)
    kept = set(drawn.iterdir())
    runner.dump_trees(_spec("sandwich_mission.yaml"), tmp_path / "sandwich", drawn)
    assert set(drawn.iterdir()) > kept  # the sandwich's mission tree differs, so it was drawn and kept too
    assert (tmp_path / "sandwich" / "mission.png").read_bytes() != (tmp_path / "cup" / "mission.png").read_bytes()
