"""A cup known from an earlier mission has been moved (Drake): three hours on, the unified belief rides down to
where it was seen first, misses, and finds it elsewhere by its logo, and the next belief has it where it was found;
ten days on, the same world, the old place is no longer worth going to first."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from executive.contract.results import FailureReason
from executive.mission.runner import EXPERIENCE_FILE, run_mission
from executive.mission.scenario import load_scenario
from knowledge.persistence import moment
from knowledge.predicates import KnowledgeBase
from tiny_world import clean_blackboard  # noqa: F401

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
OLD_PLACE = "f2-kitchen-table-north"  # where the earlier mission saw Anna's cup (the map's cup-f2-kitchen)

pytestmark = pytest.mark.drake


@pytest.fixture(scope="module")
def earlier(tmp_path_factory) -> Path:
    """The directory of the earlier mission, whose experience store the later ones start from (each its own copy)."""
    out = tmp_path_factory.mktemp("earlier")
    assert run_mission(load_scenario(SCENARIOS / "moved_cup_before.yaml"), out, progress=False).success
    return out


def later(earlier: Path, tmp_path: Path, scenario: str):
    """The belief in Anna's cup at the start of `scenario`, and its mission, run into a copy of the earlier run."""
    out = tmp_path / "run"
    shutil.copytree(earlier, out)
    before = KnowledgeBase.load(experience_path=out / EXPERIENCE_FILE, read_only_experience=True)
    time = moment(load_scenario(SCENARIOS / scenario).time)
    [anna] = before.instance_beliefs("Cup", time, lambda name: name == "cup-f2-kitchen")
    before.experience.close()
    report = run_mission(load_scenario(SCENARIOS / scenario), out, progress=False)
    return anna, report, [(a.candidate, a.reason) for a in report.attempts], out


def test_three_hours_on_the_old_place_is_worth_the_ride_down_first_then_the_cup_is_found_elsewhere(earlier, tmp_path):
    anna, report, visits, out = later(earlier, tmp_path, "moved_cup_later_3h.yaml")
    assert anna.site == OLD_PLACE and anna.still_there > 0.9
    assert report.success and report.found_in == "f2-office-anna"
    assert (OLD_PLACE, FailureReason.NOT_DETECTED) in visits  # where it was seen three hours before
    assert next(place for place, _ in visits if place.startswith("f2-")) == OLD_PLACE  # worth the ride down first
    assert visits[-1] == ("f2-office-anna-desk-south", None)  # found

    kb = KnowledgeBase.load(experience_path=out / EXPERIENCE_FILE, read_only_experience=True)
    [anna] = kb.instance_beliefs("Cup", moment("2026-01-05T13:00:00Z"), lambda name: name == "cup-f2-kitchen")
    assert anna.site == "f2-office-anna-desk-south" and anna.still_there > 0.9  # the next mission's belief
    assert kb.logo_of("cup-f2-kitchen") == "stripes"


def test_ten_days_on_the_old_place_is_no_longer_worth_going_to_first(earlier, tmp_path):
    anna, report, visits, _ = later(earlier, tmp_path, "moved_cup_later_10d.yaml")
    assert anna.site == OLD_PLACE and anna.still_there < 0.5
    assert report.success and report.found_in == "f2-office-anna"
    downstairs = [place for place, _ in visits if place.startswith("f2-")]
    assert downstairs[0] != OLD_PLACE  # other places on the way first
    assert visits[-1] == ("f2-office-anna-desk-south", None)
