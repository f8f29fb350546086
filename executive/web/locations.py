"""What the user may ask for and where it may be: terms -> concepts, and the list of possible locations.

The list is the mission's own ranking from the robot's start (trees/queries.py): known instances of the class
by utility (P = 1), then the places to search by expected utility, put in the selected order by the planners
of knowledge/search_strategies.py (`order_candidates`, planned by knowledge/evaluation.py::plan_visits), as
the try-in-order search would visit them; with the unified strategy (`belief`), the places by the one belief
that joins the known objects to the class's. Places of rooms where the class is never expected (P = 0) and
places the robot cannot reach are not listed, as the tree does not visit them either. Each known object's row
(and with `belief`, the row of the place it was last seen at) says what is believed of it at the list's time:
P(still there), when it was last seen, the misses there since (knowledge/instance_belief.py).
"""
from __future__ import annotations

import difflib
from dataclasses import asdict, dataclass
from typing import Any, cast

from executive.contract.robot import PlanarPose, Robot
from knowledge.instance_belief import UNIFIED
from knowledge.model import ObjectInstance
from knowledge.predicates import KnowledgeBase
from knowledge.search_strategies import ORACLE
from knowledge.semantic_map import UnknownTermError
from trees import blackboard_keys as keys
from trees.context import EventRecorder, MissionContext
from trees.queries import EU_ORDERS, ORDER_NAMES, order_candidates, rank_candidates
from trees.strategies import COMMONSENSE, KNOWN_INSTANCES, STRATEGIES

# The oracle order reads the simulator's truth (the evaluation's lower bound): nothing to offer a user.
USER_ORDERS: tuple[str, ...] = tuple(name for name in ORDER_NAMES if name != ORACLE)
SUGGESTIONS = 5  # near terms offered for a word that names no concept


class UnknownObjectTermError(LookupError):
    """A word that names no object class; carries the nearest terms and concepts."""

    def __init__(self, term: str, suggestions: list[str]):
        hint = f"; did you mean {', '.join(suggestions)}?" if suggestions else ""
        super().__init__(f"unknown object term '{term}'{hint}")
        self.term, self.suggestions = term, suggestions

    def __str__(self) -> str:
        return str(self.args[0])


@dataclass(frozen=True)
class Location:
    """One row of the paper's list: where to search, and why it ranks where it does."""

    id: str  # the known instance or the place (the mission's `first`)
    kind: str  # "instance" or "place"
    rank: int  # 1-based position in the visiting order
    floor: int
    room: str | None
    room_number: str | None
    room_type: str | None
    path_cost: float
    probability: float
    expected_utility: float
    place: str  # the lookForAt place the robot searches from
    x: float  # where the robot stands (building frame, metres), for the floor plan
    y: float
    image: str | None = None  # URL of the object's appearance, filled in by the server
    known: str | None = None  # the known object of the row (an instance's own, a place's last seen there)
    still_there: float | None = None  # P(it is still there) at the list's time
    last_seen: float | None = None  # when it was last seen (s since the epoch)
    misses_since: int | None = None  # searches there since that did not see it

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def resolve_object(kb: KnowledgeBase, term: str) -> str:
    """The concept a user's word names ("mug" -> Cup); UnknownObjectTermError with near terms if none."""
    try:
        return kb.concept(term)
    except UnknownTermError:
        raise UnknownObjectTermError(term, near_terms(kb, term)) from None


def near_terms(kb: KnowledgeBase, term: str) -> list[str]:
    """Words of the term table and object classes of the location model that look like `term`."""
    words = {word: word for word in kb.terms.terms}
    words.update({concept.lower(): concept for concept in kb.location_model.object_classes()})
    close = difflib.get_close_matches(" ".join(term.split()).lower(), list(words), n=SUGGESTIONS, cutoff=0.6)
    return [words[word] for word in close]


def _ranking_context(kb: KnowledgeBase, now: float) -> MissionContext:
    """The trees' ranking functions read the knowledge base (at the clock `now`) only; no robot is asked anything."""
    return MissionContext(cast(Robot, None), kb, EventRecorder(), clock=lambda: now)


def possible_locations(kb: KnowledgeBase, concept: str, start: PlanarPose, order: str, now: float,
                       strategy: str = "try-in-order") -> list[Location]:
    """The locations the mission's `strategy` would search for `concept` from `start`, in its visiting order, with
    what is believed at `now` (s since the epoch) of the known objects among them."""
    if order not in USER_ORDERS:
        raise ValueError(f"unknown strategy '{order}' (known: {', '.join(USER_ORDERS)})")
    context = _ranking_context(kb, now)
    candidates: list[keys.Candidate] = []
    if UNIFIED in STRATEGIES[strategy]:
        known = tuple(o.name for o in kb.instances_of(concept) if isinstance(o, ObjectInstance))
        space = keys.SearchSpace("belief", concept, known)
        candidates += _in_order(context, space, start, order)
    if KNOWN_INSTANCES in STRATEGIES[strategy]:
        known = tuple(o.name for o in kb.instances_of(concept)
                      if isinstance(o, ObjectInstance) and kb.located_at(o.name) is not None)
        candidates += rank_candidates(context, keys.SearchSpace("instances", concept, known), start)
    if COMMONSENSE in STRATEGIES[strategy]:
        candidates += _in_order(context, keys.SearchSpace("places", concept), start, order)
    room_numbers = {room.name: room.room_number for room in kb.map.rooms}
    beliefs = kb.instance_beliefs(concept, now)
    by_name = {b.instance: b for b in beliefs}
    by_site = {b.site: b for b in sorted(beliefs, key=lambda b: b.still_there)}  # a place: its likeliest object
    rows = []
    for rank, c in enumerate(candidates, start=1):
        belief = by_name.get(c.instance) if c.kind == "instance" else by_site.get(c.place)
        rows.append(Location(c.name, c.kind, rank, c.stand.floor, c.room, room_numbers.get(c.room or ""), c.room_type,
                             round(c.path_cost, 3), round(c.probability, 6), round(c.expected_utility, 6), c.place,
                             round(c.stand.x, 3), round(c.stand.y, 3), None,
                             *((belief.instance, round(belief.still_there, 6), belief.last_seen, belief.misses_since)
                               if belief is not None else (None, None, None, None))))
    return rows


def _in_order(context: MissionContext, space: keys.SearchSpace, start: PlanarPose, order: str) -> list[keys.Candidate]:
    """The space's places ranked from `start`, in `order` (EU orders keep the EU ranking: no plan needed)."""
    places = rank_candidates(context, space, start)
    if order in EU_ORDERS:
        return places
    ordered = order_candidates(context, space, start, places, order).result(timeout=None)
    assert ordered is not None  # waited for without a timeout
    return ordered[0]
