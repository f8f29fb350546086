"""The vocabulary of what happened (executive/contract/results.py): every failure reason has an outcome class, a crash
only where it is one; every reason the trees and the Drake robot fail with is in it; report.json carries the
reasons as fields and reads back; today's report.json (version 1, written by 0da4e17) still loads and classifies."""
from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest

from executive.batch.outcomes import BAD_TASK, CRASH, NOT_DETECTED, UNREACHABLE, classify
from executive.contract.results import (OUTCOME_OF, REPORT_VERSION, Attempt, Failure, FailureReason, MissionReport,
                                        Outcome, ReportVersionError)

ROOT = Path(__file__).resolve().parents[1]
V1_REPORTS = ROOT / "tests" / "data" / "reports_0da4e17"  # report.json as 0da4e17 wrote it (`python -m executive run`)
# The reasons a mission may fail with that say it broke rather than failed: the outcome "crash".
CRASHES = {FailureReason.ERROR, FailureReason.INTERRUPTED, FailureReason.TERMINATED, FailureReason.NEVER_STARTED,
           FailureReason.CANCELLED, FailureReason.UNEXPLAINED}


@pytest.mark.parametrize("reason", list(FailureReason), ids=lambda r: r.value)
def test_every_reason_has_an_outcome_class_and_only_a_crash_is_a_crash(reason):
    assert isinstance(reason.outcome, Outcome)
    assert (reason.outcome is Outcome.CRASH) == (reason in CRASHES)


def test_the_mapping_names_every_reason_once():
    assert set(OUTCOME_OF) == set(FailureReason)


def _reasons_used_in(*folders: str) -> set[str]:
    """Every FailureReason member the code of `folders` names (FailureReason.X), read with ast."""
    used = set()
    for folder in folders:
        for path in (ROOT / folder).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                        and node.value.id == "FailureReason":
                    used.add(node.attr)
    return used


def test_every_reason_the_code_fails_with_is_in_the_vocabulary():
    used = _reasons_used_in("trees", "executive")
    assert used and used <= {r.name for r in FailureReason}, used - {r.name for r in FailureReason}
    assert {"NO_ROOM", "UNKNOWN_OWNER", "LOGO_MISMATCH", "NO_CANDIDATES", "CANCELLED"} <= used  # the trees' own


def _v1(stem: str) -> dict:
    return json.loads((V1_REPORTS / f"{stem}.json").read_text())


def test_todays_report_json_loads_with_its_reasons_as_fields():
    record = _v1("cup_mission_missing")
    assert "version" not in record and isinstance(record["failure"], str)  # version 1: the failure was a line
    report = MissionReport.from_json(record)
    assert report.failure.reason is FailureReason.NOT_FOUND and report.failure.phase == "Search (known-instances)"
    assert report.failure.summary == record["failure"] and report.failure.candidate == "cup-f3-office"
    assert [a.reason for a in report.attempts] == [FailureReason.LOGO_MISMATCH, FailureReason.LOGO_MISMATCH,
                                                   FailureReason.NOT_DETECTED]
    assert classify(record).kind == classify(report).kind == NOT_DETECTED
    delivered = MissionReport.from_json(_v1("sandwich_mission"))
    assert delivered.success and delivered.failure is None and delivered.attempts[-1].found
    assert (delivered.travel_distance, delivered.elevator_rides) == (78.205, 2)


def test_a_report_reads_back_what_it_wrote():
    report = MissionReport.from_json(_v1("cup_mission_missing"))
    record = json.loads(report.to_json())
    assert record["version"] == REPORT_VERSION
    assert record["failure"]["reason"] == "not found" and record["attempts"][0]["outcome"] == "logo mismatch"
    assert MissionReport.from_json(record) == report


def test_a_report_of_a_newer_version_is_refused_in_one_line():
    with pytest.raises(ReportVersionError) as refused:
        MissionReport.from_json({**_v1("sandwich_mission"), "version": REPORT_VERSION + 1})
    assert str(refused.value) == f"report.json of version {REPORT_VERSION + 1}: this objsearch reads versions 1 and 2"


def _v1_failing_in(failure_line: str) -> dict:
    """A version-1 report whose object was found and that then failed as `failure_line` says."""
    record = _v1("sandwich_mission")
    return {**record, "success": False, "object": None, "failure": failure_line}


@pytest.mark.parametrize("line, kind", [
    # the lines 0da4e17's classify filed as crash: a reason a leaf had that its regular expression did not know
    ("Put down: Choose the put-down point: no room (no free spot on f3-lab-kitchen-table for the object)", UNREACHABLE),
    ("Resolve task description: Resolve task description: unknown owner (unknown individual 'Zaphod')", BAD_TASK),
    ("error at tick 12: RuntimeError: the renderer lost its context", CRASH),
])
def test_a_leaf_reason_is_of_its_class_not_a_crash(line, kind):
    assert classify(_v1_failing_in(line)).kind == kind


def test_a_typed_failure_is_classified_by_its_reason_not_its_words():
    report = MissionReport.from_json(_v1("sandwich_mission"))
    report.success = False
    report.failure = Failure(FailureReason.NO_ROOM, "words nobody reads", "Put down", "Choose the put-down point")
    assert classify(report).kind == UNREACHABLE
    report.attempts = [Attempt("commonsense", "f1-restaurant-counter-north", "f1-restaurant", FailureReason.NO_PATH)]
    assert classify(report).kind == Outcome.NO_PATH.value  # a search that never found it: its visits decide
