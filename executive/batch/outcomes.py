"""What became of a mission, in one word: the classes the placement sweep counts.

`classify(report)` reads a mission report (executive.mission.runner.MissionReport, or report.json as a dict)
and names the class of its outcome together with the failure that decided it:

    delivered      the object was put down at the delivery point
    not detected   the robot looked where the object was (or everywhere it could reach) and did not
                   recognise it: nothing seen, or only a different logo
    unreachable    the arm could not reach or hold the object, or could not put it down
    blocked        a drive stopped short (the base ran into something, or could not turn)
    no path        navigation found no way to a goal
    elevator       a ride failed (the call panel out of reach, the car not reached, the wrong floor)
    budget         the mission ran out of ticks or simulated time
    crash          the mission stopped on an error, or failed for a reason no other class names

A search that ends without the object fails for the reason of the visits that mattered: with the
places the object could be seen from (`object_places`: those facing its furniture, what the scenario
knows and the robot does not), the last visit to one of them; without them, or when none was visited,
"not detected" if the robot reached every place it tried, else the first place it could not get to.
"""
from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from typing import Any, Iterable, Mapping

from executive.contract.robot import FailureReason

DELIVERED = "delivered"
NOT_DETECTED = "not detected"
UNREACHABLE = "unreachable"
BLOCKED = "blocked"
NO_PATH = "no path"
ELEVATOR = "elevator"
BUDGET = "budget"
CRASH = "crash"
OUTCOMES = (DELIVERED, NOT_DETECTED, UNREACHABLE, BLOCKED, NO_PATH, ELEVATOR, BUDGET, CRASH)

LOGO_MISMATCH = "logo mismatch"  # the reason trees/perception.py::CheckAttributes fails with
# A leaf's failure reason (a FailureReason's value, or the trees' own words) -> the outcome class.
REASON_CLASSES: dict[str, str] = {
    FailureReason.NOT_DETECTED.value: NOT_DETECTED,
    LOGO_MISMATCH: NOT_DETECTED,
    FailureReason.UNREACHABLE.value: UNREACHABLE,
    FailureReason.GRASP_FAILED.value: UNREACHABLE,
    FailureReason.NOT_HOLDING.value: UNREACHABLE,
    FailureReason.BLOCKED.value: BLOCKED,
    FailureReason.NO_PATH.value: NO_PATH,
    FailureReason.INVALID_GOAL.value: NO_PATH,  # a goal off the grid or inside an obstacle
    FailureReason.ELEVATOR_FAILED.value: ELEVATOR,
    FailureReason.WRONG_FLOOR.value: ELEVATOR,
    "no candidates": NO_PATH,  # trees/queries.py::RankCandidates: no location to search that the robot can reach
}
_LOOKED_IN_VAIN = {reason for reason, outcome in REASON_CLASSES.items() if outcome == NOT_DETECTED}
# How the runner words a mission it stopped (executive/mission/runner.py::_tick_to_end).
_STOPPED = ((re.compile(r"^budget exhausted"), BUDGET), (re.compile(r"^(error at tick|interrupted)"), CRASH))
# "<phase>: <leaf>: <reason> (<detail>)", the runner's failure line for any phase but the search.
_LEAF_FAILURE = re.compile(r": (?P<reason>" + "|".join(map(re.escape, sorted(REASON_CLASSES, key=len, reverse=True)))
                           + r")(?: \((?P<detail>.*)\))?$")


@dataclass(frozen=True)
class Outcome:
    kind: str  # one of OUTCOMES
    cause: str  # the failure that decided it, in the mission's words ("" when delivered)


def classify(report: Mapping[str, Any] | Any, object_places: Iterable[str] = ()) -> Outcome:
    """The outcome class of a mission report (a MissionReport or its report.json as a dict)."""
    if dataclasses.is_dataclass(report):
        report = dataclasses.asdict(report)
    if report.get("success"):
        return Outcome(DELIVERED, "")
    failure = report.get("failure") or ""
    for pattern, kind in _STOPPED:
        if pattern.search(failure):
            return Outcome(kind, failure)
    attempts = report.get("attempts") or []
    if attempts and not any(a.get("outcome") == "found" for a in attempts):
        return _search_outcome(attempts, set(object_places))
    match = _LEAF_FAILURE.search(failure)
    if match:
        return Outcome(REASON_CLASSES[match["reason"]], failure)
    return Outcome(CRASH, failure or "failed without saying why")


def _search_outcome(attempts: list[Mapping[str, Any]], object_places: set[str]) -> Outcome:
    """Why a search that never found the object failed (see the module docstring)."""
    decisive = [a for a in attempts if a.get("candidate") in object_places]
    if not decisive:
        decisive = [a for a in attempts if a.get("outcome") not in _LOOKED_IN_VAIN][:1] or attempts[-1:]
    attempt = decisive[-1]
    reason = attempt.get("outcome", "")
    detail = attempt.get("detail") or ""
    cause = f"{attempt.get('candidate')}: {reason}" + (f" ({detail})" if detail else "")
    return Outcome(REASON_CLASSES.get(reason, CRASH), cause)
