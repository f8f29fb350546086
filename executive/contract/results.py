"""The vocabulary of what happened: why anything failed, what a mission came to, and the mission's report.

One enum of failure reasons serves every layer: the robot's actions fail with one (ActionUpdate.failure),
a leaf of the tree fails with one (LeafFailure), the runner stops a mission with one; each reason names
its outcome class once (`FailureReason.outcome`), the class the placement sweep counts. The report
(report.json, REPORT_VERSION) carries these as fields, so whoever reads it (the sweep's classification,
the simulated evaluation, the web page) reads fields, never the one-line summary a person reads.

A report.json without a version is one written before the reasons were typed (version 1: its failure
was one line of prose); `MissionReport.from_json` reads it, reading that line the way its runner wrote
it; a report of a newer version is refused in one line that names it.
"""
from __future__ import annotations

import enum
import json
import re
from dataclasses import dataclass, field, fields
from typing import Any, Mapping


class Outcome(enum.Enum):
    """What became of a mission, in one word (executive/batch/outcomes.py says how a report is classified)."""

    DELIVERED = "delivered"  # the object was put down at the delivery point
    NOT_DETECTED = "not detected"  # the robot looked where the object was, or everywhere it could, and did not see it
    NOT_LEGIBLE = "not legible"  # objects of the class seen, the wanted attribute (logo) legible from no stance
    UNREACHABLE = "unreachable"  # the arm could not reach or hold the object, open its container, or put it down
    BLOCKED = "blocked"  # a drive stopped short
    NO_PATH = "no path"  # navigation found no way to a goal, or no location to search was reachable
    ELEVATOR = "elevator"  # a ride failed
    BAD_TASK = "bad task"  # the task names what the knowledge lacks: a class, an owner, a location
    BUDGET = "budget"  # the mission ran out of ticks or simulated time
    CRASH = "crash"  # an error, a signal, or a failure that gave no reason


class FailureReason(enum.Enum):
    """Why something failed, in terms the tree can react to and the sweep can count."""

    # what a robot action fails with (executive/contract/robot.py)
    NO_PATH = "no path"
    BLOCKED = "blocked"
    WRONG_FLOOR = "wrong floor"
    ELEVATOR_FAILED = "elevator failed"
    NOT_DETECTED = "not detected"
    UNREACHABLE = "unreachable"
    GRASP_FAILED = "grasp failed"
    NOT_HOLDING = "not holding"
    INVALID_GOAL = "invalid goal"
    HANDLE_UNREACHABLE = "handle unreachable"  # a door or drawer with nothing to hold, or none the arm can follow
    STUCK = "stuck"  # a door or drawer that did not move as far as the robot pulled it
    # what the trees' own leaves fail with
    UNKNOWN_CLASS = "unknown class"  # the task's class is not in the ontology
    UNKNOWN_OWNER = "unknown owner"  # Owns(owner, ...) names no person the map knows
    NO_PERCEPTUAL_ATTRIBUTE = "no perceptual attribute"  # the map knows no logo of the owner
    NOT_A_CANDIDATE = "not a candidate"  # the picked location is no place or known instance the search could visit
    NO_COMMONSENSE = "no commonsense"  # no location model knows the class
    NO_KNOWN_INSTANCES = "no known instances"  # the map knows no instance that fits the description
    NO_CANDIDATES = "no candidates"  # no location to search that the robot can reach
    LOGO_MISMATCH = "logo mismatch"  # objects of the class seen, none with the wanted logo
    IN_CLOSED_CONTAINER = "in a closed container"  # found in the inside of a door or drawer the visit did not open
    NOT_LEGIBLE = "not legible"  # objects of the class seen whose logo no stance the robot reaches shows legibly
    NO_ROOM = "no room"  # no free spot on the delivery surface for the object
    CANCELLED = "cancelled"  # the robot cancelled an action the leaf had not
    UNEXPLAINED = "failed"  # an action that failed and gave no reason
    NOT_FOUND = "not found"  # the search phase ended without the object (its attempts say why)
    # why the runner stopped a mission
    BUDGET_EXHAUSTED = "budget exhausted"
    ERROR = "error"  # a leaf or the robot raised, or the set-up did
    INTERRUPTED = "interrupted"  # SIGINT
    TERMINATED = "terminated"  # SIGTERM
    NEVER_STARTED = "never started"

    @property
    def outcome(self) -> Outcome:
        """The outcome class a mission that failed for this reason comes to."""
        return OUTCOME_OF[self]

    @property
    def stops(self) -> bool:
        """Whether the runner stopped the mission for it (rather than a leaf failing): the outcome is this
        reason's whatever the search's attempts say."""
        return self in STOPS


OUTCOME_OF: dict[FailureReason, Outcome] = {
    FailureReason.NO_PATH: Outcome.NO_PATH,
    FailureReason.BLOCKED: Outcome.BLOCKED,
    FailureReason.WRONG_FLOOR: Outcome.ELEVATOR,
    FailureReason.ELEVATOR_FAILED: Outcome.ELEVATOR,
    FailureReason.NOT_DETECTED: Outcome.NOT_DETECTED,
    FailureReason.UNREACHABLE: Outcome.UNREACHABLE,
    FailureReason.GRASP_FAILED: Outcome.UNREACHABLE,
    FailureReason.NOT_HOLDING: Outcome.UNREACHABLE,
    FailureReason.INVALID_GOAL: Outcome.NO_PATH,  # a goal off the grid or inside an obstacle
    FailureReason.HANDLE_UNREACHABLE: Outcome.UNREACHABLE,  # the inside could not be opened: never searched
    FailureReason.STUCK: Outcome.UNREACHABLE,
    FailureReason.UNKNOWN_CLASS: Outcome.BAD_TASK,
    FailureReason.UNKNOWN_OWNER: Outcome.BAD_TASK,
    FailureReason.NO_PERCEPTUAL_ATTRIBUTE: Outcome.BAD_TASK,
    FailureReason.NOT_A_CANDIDATE: Outcome.BAD_TASK,
    FailureReason.NO_COMMONSENSE: Outcome.BAD_TASK,
    FailureReason.NO_KNOWN_INSTANCES: Outcome.NOT_DETECTED,  # nothing known to look at: it was nowhere to be seen
    FailureReason.NO_CANDIDATES: Outcome.NO_PATH,
    FailureReason.LOGO_MISMATCH: Outcome.NOT_DETECTED,
    FailureReason.IN_CLOSED_CONTAINER: Outcome.UNREACHABLE,  # seen, not taken: its container was not opened
    FailureReason.NOT_LEGIBLE: Outcome.NOT_LEGIBLE,
    FailureReason.NO_ROOM: Outcome.UNREACHABLE,  # the object could not be put down
    FailureReason.CANCELLED: Outcome.CRASH,
    FailureReason.UNEXPLAINED: Outcome.CRASH,
    FailureReason.NOT_FOUND: Outcome.NOT_DETECTED,
    FailureReason.BUDGET_EXHAUSTED: Outcome.BUDGET,
    FailureReason.ERROR: Outcome.CRASH,
    FailureReason.INTERRUPTED: Outcome.CRASH,
    FailureReason.TERMINATED: Outcome.CRASH,
    FailureReason.NEVER_STARTED: Outcome.CRASH,
}
STOPS = frozenset({FailureReason.BUDGET_EXHAUSTED, FailureReason.ERROR, FailureReason.INTERRUPTED,
                   FailureReason.TERMINATED, FailureReason.NEVER_STARTED})
# Attempt outcomes by what they say about the candidate: looked at, or never got there.
SEARCHED = frozenset({FailureReason.NOT_DETECTED, FailureReason.LOGO_MISMATCH})
NOT_REACHED = frozenset({FailureReason.NO_PATH, FailureReason.BLOCKED, FailureReason.WRONG_FLOOR,
                         FailureReason.ELEVATOR_FAILED, FailureReason.INVALID_GOAL, FailureReason.HANDLE_UNREACHABLE,
                         FailureReason.STUCK})
FOUND = "found"  # an Attempt's outcome when the visit found the object


@dataclass(frozen=True)
class LeafFailure:
    """Why a leaf failed: its name, the reason, and what a person needs to know besides."""

    leaf: str
    reason: FailureReason
    detail: str = ""


@dataclass(frozen=True)
class Attempt:
    """One candidate visit in the mission report: found (`reason` None), or why not."""

    strategy: str
    candidate: str
    room: str | None
    reason: FailureReason | None = None
    leaf: str = ""  # the leaf that failed
    detail: str = ""

    @property
    def found(self) -> bool:
        return self.reason is None

    @property
    def outcome(self) -> str:
        """FOUND or the reason's value, as report.json writes it."""
        return FOUND if self.reason is None else self.reason.value

    def to_json(self) -> dict[str, Any]:
        return {"strategy": self.strategy, "candidate": self.candidate, "room": self.room, "outcome": self.outcome,
                "leaf": self.leaf, "detail": self.detail}

    @classmethod
    def from_json(cls, record: Mapping[str, Any]) -> "Attempt":
        outcome = record["outcome"]
        return cls(record["strategy"], record["candidate"], record.get("room"),
                   None if outcome == FOUND else FailureReason(outcome), record.get("leaf", ""),
                   record.get("detail") or "")


@dataclass(frozen=True)
class Failure:
    """Why a mission failed: the reason, the phase of the mission and the leaf that failed, the candidate
    (the last one visited, for a failed search), what else a person needs to know, and the one line
    that says it all (`summary`, for people: nothing reads it back)."""

    reason: FailureReason
    summary: str
    phase: str = ""
    leaf: str = ""
    candidate: str | None = None
    detail: str = ""

    def __str__(self) -> str:
        return self.summary

    def to_json(self) -> dict[str, Any]:
        return {"reason": self.reason.value, "phase": self.phase, "leaf": self.leaf, "candidate": self.candidate,
                "detail": self.detail, "summary": self.summary}

    @classmethod
    def from_json(cls, record: Mapping[str, Any]) -> "Failure":
        return cls(FailureReason(record["reason"]), record["summary"], record.get("phase", ""), record.get("leaf", ""),
                   record.get("candidate"), record.get("detail", ""))


REPORT_VERSION = 2


class ReportVersionError(ValueError):
    """A report.json this code cannot read (a newer version's)."""


@dataclass
class MissionReport:
    scenario: str
    success: bool
    object: str | None  # the instance fetched, if any
    object_class: str
    description: str | None
    found_in: str | None
    rooms_visited: list[str]
    travel_distance: float
    elevator_rides: int
    sim_time: float
    wall_time: float
    ticks: int
    strategy: str
    greedy: bool
    attempts: list[Attempt]
    failure: Failure | None  # why the mission failed
    outputs: dict[str, str] = field(default_factory=dict)
    order: str = "paper-eu"  # the commonsense strategy's visiting order
    first: str | None = None  # the location searched before the strategy's order (the interactive mode's pick)
    wall_profile: dict[str, float] = field(default_factory=dict)  # wall s by component (executive/contract/profile.py)
    simulation: dict[str, Any] = field(default_factory=dict)  # how the robot was simulated (Robot.simulation)
    left_open: list[str] = field(default_factory=list)  # doors and drawers that would not close (trees.containers)

    def to_dict(self) -> dict[str, Any]:
        """report.json's content: the version, then every field (attempts and failure as their records)."""
        record = {f.name: getattr(self, f.name) for f in fields(self)}
        record["attempts"] = [a.to_json() for a in self.attempts]
        record["failure"] = self.failure.to_json() if self.failure else None
        return {"version": REPORT_VERSION, **record}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    @classmethod
    def from_json(cls, record: Mapping[str, Any]) -> "MissionReport":
        """A report from report.json's content, of this version or version 1 (no version key)."""
        version = record.get("version", 1)
        if version not in (1, REPORT_VERSION):
            raise ReportVersionError(f"report.json of version {version}: this objsearch reads versions 1 and "
                                     f"{REPORT_VERSION}")
        values = {f.name: record[f.name] for f in fields(cls) if f.name in record}
        values["attempts"] = [Attempt.from_json(a) for a in record.get("attempts") or []]
        failure = record.get("failure")
        values["failure"] = (Failure.from_json(failure) if version == REPORT_VERSION else
                             _legacy_failure(failure, values["attempts"])) if failure else None
        return cls(**values)

    @classmethod
    def coerce(cls, report: "MissionReport | Mapping[str, Any]") -> "MissionReport":
        return report if isinstance(report, MissionReport) else cls.from_json(report)


def _legacy_failure(summary: str, attempts: list[Attempt]) -> Failure:
    """A version-1 report's failure line, read the way the runner wrote it before the reasons were typed: a stop
    ("budget exhausted after ...", "error at tick ...", "error during set-up: ...", "interrupted", "terminated",
    "the mission never started"), a failed search ("<phase>: <description> not found; ..."), or
    "<phase>: <leaf>: <reason> (<detail>)"; anything else is a failure that gave no reason."""
    for prefix, reason in (("budget exhausted", FailureReason.BUDGET_EXHAUSTED), ("error", FailureReason.ERROR),
                           ("interrupted", FailureReason.INTERRUPTED), ("terminated", FailureReason.TERMINATED),
                           ("the mission never started", FailureReason.NEVER_STARTED)):
        if summary.startswith(prefix):
            return Failure(reason, summary, detail=summary)
    phase, _, rest = summary.partition(": ")
    if attempts and not any(a.found for a in attempts):
        return Failure(FailureReason.NOT_FOUND, summary, phase, candidate=attempts[-1].candidate,
                       detail=rest.partition("; ")[2])
    match = _LEGACY_LEAF_FAILURE.search(rest)
    if match is None:
        return Failure(FailureReason.UNEXPLAINED, summary, phase, detail=rest)
    return Failure(FailureReason(match["reason"]), summary, phase, match["leaf"], detail=match["detail"] or "")


# "<leaf>: <reason> (<detail>)", the version-1 runner's words for a failed leaf.
_LEGACY_LEAF_FAILURE = re.compile(r"^(?P<leaf>.*?): (?P<reason>" + "|".join(
    re.escape(r.value) for r in sorted(FailureReason, key=lambda r: len(r.value), reverse=True))
    + r")(?: \((?P<detail>.*)\))?$")
