"""What became of a mission, in one word: the classes the placement sweep counts (executive.contract.results.Outcome).

`classify(report)` reads a mission report (a MissionReport, or report.json's content) and names the class of
its outcome together with the failure that decided it. A mission the runner stopped (budget, error, signal)
is of its stop reason's class. A search that ends without the object fails for the reason of the visits
that mattered: with the places the object could be seen from (`object_places`: those facing its furniture,
what the scenario knows and the robot does not), the last visit to one of them; without them, or when none
was visited, "not detected" if the robot reached every place it tried, else the first place it could not get
to. Any other failure is of its reason's class (FailureReason.outcome).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Mapping

from executive.contract.results import Attempt, MissionReport, Outcome

OUTCOMES = tuple(outcome.value for outcome in Outcome)
DELIVERED, NOT_DETECTED, NOT_LEGIBLE, UNREACHABLE, BLOCKED, NO_PATH, ELEVATOR, BAD_TASK, BUDGET, CRASH = OUTCOMES


@dataclass(frozen=True)
class Classified:
    kind: str  # one of OUTCOMES
    cause: str  # the failure that decided it, in the mission's words ("" when delivered)


def classify(report: MissionReport | Mapping[str, Any], object_places: Iterable[str] = ()) -> Classified:
    """The outcome class of a mission report (a MissionReport or report.json's content)."""
    report = MissionReport.coerce(report)
    if report.success:
        return Classified(DELIVERED, "")
    failure = report.failure
    if failure is None:
        return Classified(CRASH, "failed without saying why")
    if failure.reason.stops:
        return Classified(failure.reason.outcome.value, failure.summary)
    if report.attempts and not any(a.found for a in report.attempts):
        return _search_outcome(report.attempts, set(object_places))
    return Classified(failure.reason.outcome.value, failure.summary)


def _search_outcome(attempts: list[Attempt], object_places: set[str]) -> Classified:
    """Why a search that never found the object failed (see the module docstring)."""
    decisive = [a for a in attempts if a.candidate in object_places]
    if not decisive:
        decisive = [a for a in attempts if a.reason.outcome is not Outcome.NOT_DETECTED][:1] or attempts[-1:]
    attempt = decisive[-1]
    cause = f"{attempt.candidate}: {attempt.outcome}" + (f" ({attempt.detail})" if attempt.detail else "")
    return Classified(attempt.reason.outcome.value, cause)
