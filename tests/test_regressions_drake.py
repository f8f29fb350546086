"""Sweep samples that once failed (docs/sweeps/regressions), each run in Drake: every one is delivered."""
from __future__ import annotations

from pathlib import Path

import pytest

from executive.mission.runner import run_mission
from executive.mission.scenario import load_scenario
from tiny_world import clean_blackboard  # noqa: F401

REGRESSIONS = Path(__file__).resolve().parents[1] / "docs" / "sweeps" / "regressions"

pytestmark = pytest.mark.drake


@pytest.mark.parametrize("scenario", sorted(REGRESSIONS.glob("*.yaml")), ids=lambda path: path.stem)
def test_a_sample_that_once_failed_is_delivered(tmp_path, scenario):
    report = run_mission(load_scenario(scenario), tmp_path, progress=False)
    assert report.success, report.failure
