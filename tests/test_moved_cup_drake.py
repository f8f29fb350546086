"""A cup known from an earlier mission has been moved (Drake): three hours on the unified belief goes to where it
was seen, misses, and finds it elsewhere by its logo; and the next belief has it where it was found."""
from __future__ import annotations

from pathlib import Path

import pytest

from executive.contract.results import FailureReason
from executive.mission.runner import EXPERIENCE_FILE, run_mission
from executive.mission.scenario import load_scenario
from knowledge.predicates import KnowledgeBase
from knowledge.persistence import moment
from tiny_world import clean_blackboard  # noqa: F401

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"

pytestmark = pytest.mark.drake


def test_a_moved_cup_is_looked_for_where_it_was_seen_only_while_that_is_worth_it_then_found_elsewhere(tmp_path):
    earlier = run_mission(load_scenario(SCENARIOS / "moved_cup_before.yaml"), tmp_path, progress=False)
    assert earlier.success
    later = run_mission(load_scenario(SCENARIOS / "moved_cup_later_3h.yaml"), tmp_path, progress=False)
    assert later.success and later.found_in == "f2-office-anna"
    visits = [(a.candidate, a.reason) for a in later.attempts]
    assert ("f2-kitchen-table-north", FailureReason.NOT_DETECTED) in visits  # where it was seen three hours before
    first_downstairs = next(place for place, _ in visits if place.startswith("f2-"))
    assert first_downstairs == "f2-kitchen-table-north"  # worth the ride down first
    assert visits[-1] == ("f2-office-anna-desk-south", None)  # found

    kb = KnowledgeBase.load(experience_path=tmp_path / EXPERIENCE_FILE, read_only_experience=True)
    [anna] = kb.instance_beliefs("Cup", moment("2026-01-05T13:00:00Z"), lambda name: name == "cup-f2-kitchen")
    assert anna.site == "f2-office-anna-desk-south" and anna.still_there > 0.9  # the next mission's belief
    assert kb.logo_of("cup-f2-kitchen") == "stripes"
