"""Try-in-order search: a memory selector of strategy subtrees, each visiting its candidates in order.

Search = Selector(memory)[ known instances, commonsense, remaining ]; each strategy is
Sequence[ query, rank, VisitInOrder(visit one candidate) ]. VisitInOrder hands the child one candidate
at a time until the object is found; with `greedy` it re-ranks the rest from the robot's new pose after
every unsuccessful visit (the paper's greedy variant, section V-C). A visit may end with a subtree of the
caller's (`then`: the mission grasps there), so that a found object that cannot be fetched fails the visit
and the search goes on.

The commonsense strategy's `order` names a belief-based planner of knowledge/search_strategies.py
(paper-eu, greedy-eu, nearest, most-probable, optimal): its rank leaf puts the EU-ranked places in that
planner's visiting order (greedy-eu is paper-eu re-ranked after each miss; with `greedy`, the other orders
are planned again over what is left from each new pose); `oracle` goes first to the places facing where the
simulator put the object (the simulation check's lower bound). The known-instances strategy ignores it.

The unified strategy (`belief`, knowledge/instance_belief.py) is one subtree instead of the first two: the known
objects' places and the class's ranked by one belief, each object at its last site with P(still there), in the
same `order`; then the remaining places.

Try-in-order ends with the remaining places: every place not searched yet, above all those in rooms of
types no location model knew (P = 0, so commonsense never ranked them), visited nearest first from wherever
the robot stands. A building written from the schema may have rooms the commonsense table never heard of
(a bedroom, a bathroom); an object there is found last rather than never. Which places are left is decided
from what was searched, not from P: the misses the robot records teach the model those room types during
the mission.
"""
from __future__ import annotations

import logging
import time
from typing import Callable, Iterator, Sequence

import py_trees
from py_trees.common import Access, Status

from executive.contract.results import Attempt, FailureReason, LeafFailure
from trees import blackboard_keys as keys
from trees.background import budget_left
from trees.containers import CheckNotShutIn, inside_visit
from trees.base import ContextLeaf, UsesContext
from trees.learning import RecordMisses
from trees.motion import go_to
from trees.perception import CheckAttributes, Perceive, RecordObservations
from knowledge.instance_belief import TRY_IN_ORDER, UNIFIED
from trees.queries import (EU_ORDERS, GREEDY_EU, PendingOrder, QueryBelief, QueryCommonsenseLocations,
                           QueryKnownInstances, QueryRemainingPlaces, RankCandidates, order_candidates, rank_candidates)

log = logging.getLogger(__name__)

KNOWN_INSTANCES = "known-instances"
COMMONSENSE = "commonsense"
REMAINING = "remaining"  # try-in-order's last resort: every place not searched yet
STRATEGIES: dict[str, tuple[str, ...]] = {
    TRY_IN_ORDER: (KNOWN_INSTANCES, COMMONSENSE, REMAINING),
    UNIFIED: (UNIFIED, REMAINING),  # known objects' places and the class's in one belief, then the rest
    KNOWN_INSTANCES: (KNOWN_INSTANCES,),
    COMMONSENSE: (COMMONSENSE,),
}
DEFAULT_STRATEGY = TRY_IN_ORDER
# Visits that did not search their candidate, tried once more: the elevator failed on the way, or the object seen
# there could not be told apart (its logo legible from no stance the robot reached from where it came).
RETRIED_LATER = frozenset({FailureReason.ELEVATOR_FAILED, FailureReason.NOT_LEGIBLE})


class UnknownStrategyNameError(KeyError):
    def __init__(self, name: str):
        super().__init__(f"unknown strategy '{name}' (known: {', '.join(STRATEGIES)})")

    def __str__(self) -> str:
        return str(self.args[0])


class NoteRoomVisited(ContextLeaf):
    """Arrived at a candidate: note its room in the visiting order (consecutive repeats collapse)."""

    def __init__(self, name: str = "Note room visited"):
        super().__init__(name, reads=[keys.CANDIDATE], writes=[keys.ROOMS_VISITED])

    def update(self) -> Status:
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        rooms: list[str] = self.bb.get(keys.ROOMS_VISITED)
        if candidate.room is not None and (not rooms or rooms[-1] != candidate.room):
            rooms.append(candidate.room)
            self.bb.set(keys.ROOMS_VISITED, rooms)
        self.feedback_message = f"at {candidate.name} in {candidate.room}"
        self.context.events.emit("arrived", leaf=self.name, candidate=candidate.name, room=candidate.room)
        return Status.SUCCESS


class VisitInOrder(UsesContext, py_trees.decorators.Decorator):
    """Tick the visit subtree once per candidate, best first, until one visit succeeds.

    Each finished visit becomes an Attempt in the report; when the candidates run out, it fails and says
    how many it searched. With `greedy` a planner's order is made again in a worker thread after a miss:
    meanwhile the decorator stays RUNNING without ticking the visit, and terminate() withdraws the plan.
    A candidate the robot could not get to because the elevator failed is not
    searched: it is tried once more after the others (the car may come back, another shaft may do). Nor is
    one where an object of the class was seen whose logo no stance showed legibly: it stays pending, tried once
    more when the search comes back to its room (the next candidate is there) or after the others. A visit that
    found the object in a container it did not open (trees.containers.CheckNotShutIn) is followed at once by the
    visit to that container's inside, which opens it, takes the object out and closes it.
    """

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, strategy: str, greedy: bool = False,
                 order: str | None = None, truth: Sequence[str] = ()):
        super().__init__(name, child)
        self.strategy, self.greedy, self.order, self.truth = strategy, greedy, order, tuple(truth)
        self.bb = self.attach_blackboard_client(name=name, namespace=keys.NAMESPACE)
        self.bb.register_key(keys.SEARCH_SPACE, access=Access.READ)
        self.bb.register_key(keys.SEARCHED, access=Access.READ)
        self.bb.register_key(keys.HOLDER, access=Access.READ)
        for key in (keys.CANDIDATES, keys.CANDIDATE, keys.GOAL, keys.FAILURE, keys.ATTEMPTS):
            self.bb.register_key(key, access=Access.WRITE)
        self._remaining: list[keys.Candidate] = []
        self._deferred: list[keys.Candidate] = []  # elevator failed: tried again after the others
        self._holder: keys.Candidate | None = None  # the inside the object was found in, closed: visited next
        self._retried: set[str] = set()
        self._visited: list[str] = []
        self._current: keys.Candidate | None = None
        self._replanning: PendingOrder | None = None
        self._tick_started = 0.0

    def initialise(self) -> None:
        self._remaining = list(self.bb.get(keys.CANDIDATES))
        self._deferred, self._retried = [], set()
        self._holder = None
        self._visited = []
        self._replanning = None
        self._select_next()

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        # As Decorator.tick, except that the child is not ticked once the candidates have run out, nor
        # while the rest is being planned again.
        self._tick_started = time.monotonic()
        if self.status != Status.RUNNING:
            self.initialise()
        if self._replanning is not None:
            new_status = self._await_replanning()
        else:
            if self._current is not None:
                yield from self.decorated.tick()
            new_status = self.update()
        if new_status != Status.RUNNING:
            self.stop(new_status)
        self.status = new_status
        yield self

    def update(self) -> Status:
        current = self._current
        if current is None:
            self.feedback_message = f"no candidates left after {len(self._visited)}"
            return Status.FAILURE
        status = self.decorated.status
        if status == Status.SUCCESS:
            self._record(current, None)
            self.feedback_message = f"found at {current.name}"
            return Status.SUCCESS
        if status != Status.FAILURE:
            self.feedback_message = f"visiting {current.name} ({len(self._visited) + 1} of " \
                                    f"{len(self._visited) + 1 + len(self._remaining)})"
            return Status.RUNNING
        failure: LeafFailure | None = self.bb.get(keys.FAILURE)
        self._record(current, failure or LeafFailure(self.decorated.name, FailureReason.UNEXPLAINED))
        if failure is not None and failure.reason in RETRIED_LATER and current.name not in self._retried:
            self._retried.add(current.name)
            self._deferred.append(current)
            self.context.events.emit("decision", leaf=self.name, decision="retry later", strategy=self.strategy,
                                     candidate=current.name, reason=failure.reason.value)
        else:
            self._visited.append(current.name)
        if failure is not None and failure.reason is FailureReason.IN_CLOSED_CONTAINER \
                and self._take_out_next(current):
            return self._next()  # the next visit is decided: no re-ranking before it
        if self.greedy:
            self._rerank()
            if self._replanning is not None:
                return self._await_replanning()
        return self._next()

    def terminate(self, new_status: Status) -> None:
        if self._replanning is not None:
            self._replanning.cancel()
            self.context.events.emit("cancelled", leaf=self.name, action=f"plan the {self.order} order")
            self._replanning = None

    def _next(self) -> Status:
        self._select_next()
        if self._current is None:
            self.feedback_message = f"searched all {len(self._visited)} candidates"
            self.context.events.emit("decision", leaf=self.name, decision="exhausted", strategy=self.strategy,
                                     visited=list(self._visited))
            return Status.FAILURE
        return Status.RUNNING

    def _take_out_next(self, found_at: keys.Candidate) -> bool:
        """The object was found in a container the visit did not open: its inside's visit (HOLDER) comes next, in
        place of any later visit to that inside; not if it was visited already (the part would not open, or the
        object was not seen again with it open)."""
        holder: keys.Candidate | None = self.bb.get(keys.HOLDER)
        if holder is None or holder.name in self._visited:
            return False
        self._remaining = [c for c in self._remaining if c.name != holder.name]
        self._deferred = [c for c in self._deferred if c.name != holder.name]
        self._holder = holder
        self.context.events.emit("decision", leaf=self.name, decision="take out", strategy=self.strategy,
                                 found_at=found_at.name, candidate=holder.row())
        return True

    def _select_next(self) -> None:
        """The next candidate whose place has not been searched from yet (another visit may have);
        the deferred ones when no other is left; first of all the inside an object was found in (`_take_out_next`)."""
        if self._holder is not None:
            self._current, self._holder = self._holder, None
            self._visit(self._current)
            return
        searched = set(self.bb.get(keys.SEARCHED))
        self._remaining = [c for c in self._remaining if c.place not in searched]
        self._deferred = [c for c in self._deferred if c.place not in searched]
        if not self._remaining:
            self._remaining, self._deferred = self._deferred, []
        elif (back := next((c for c in self._deferred if c.room is not None and c.room == self._remaining[0].room),
                           None)) is not None:  # the search comes back to a pending candidate's room
            self._deferred.remove(back)
            self._remaining.insert(0, back)
        self._current = self._remaining.pop(0) if self._remaining else None
        if self._current is not None:
            self._visit(self._current)

    def _visit(self, candidate: keys.Candidate) -> None:
        self.bb.set(keys.CANDIDATE, candidate)
        self.bb.set(keys.GOAL, candidate.stand)
        self.bb.set(keys.FAILURE, None)
        self.feedback_message = f"next: {candidate.name}"
        self.context.events.emit("decision", leaf=self.name, decision="visit", strategy=self.strategy,
                                 candidate=candidate.row())

    def _rerank(self) -> None:
        """The greedy variant: rank what is left again from where the robot now stands (and, for a planner's
        order, start planning it again)."""
        space, pose = self.bb.get(keys.SEARCH_SPACE), self.context.robot.pose()
        exclude = {*self._visited, *(c.name for c in self._deferred), *self.bb.get(keys.SEARCHED)}
        reranked = rank_candidates(self.context, space, pose, exclude=exclude)
        if self.order is not None and space.kind in ("places", "belief"):
            self._replanning = order_candidates(self.context, space, pose, reranked, self.order, self.truth)
        else:
            self._use(reranked)

    def _await_replanning(self) -> Status:
        """RUNNING until the order planned again is there (waiting at most what is left of the tick's budget),
        then the next visit."""
        assert self._replanning is not None
        outcome = self._replanning.result(budget_left(self._tick_started))
        if outcome is None:
            self.feedback_message = f"planning the {self.order} order again"
            return Status.RUNNING
        self._replanning = None
        reranked, decision = outcome
        self.context.events.emit("decision", leaf=self.name, decision="search order", **decision)
        self._use(reranked)
        return self._next()

    def _use(self, reranked: list[keys.Candidate]) -> None:
        self._remaining = reranked
        self.bb.set(keys.CANDIDATES, reranked)
        self.context.events.emit("decision", leaf=self.name, decision="re-ranked", strategy=self.strategy,
                                 candidates=[c.row() for c in reranked])

    def _record(self, visited: keys.Candidate, failure: LeafFailure | None) -> None:
        """The visit's attempt: found (no failure), or the failure that ended it."""
        attempts: list[Attempt] = self.bb.get(keys.ATTEMPTS)
        attempts.append(Attempt(self.strategy, visited.name, visited.room,
                                *((failure.reason, failure.leaf, failure.detail) if failure else ())))
        self.bb.set(keys.ATTEMPTS, attempts)


# Builds what a visit does once the object is found (a fresh subtree per strategy).
ThenSubtree = Callable[[], py_trees.behaviour.Behaviour]


def visit_subtree(label: str, then: ThenSubtree | None = None) -> py_trees.behaviour.Behaviour:
    """Go to one candidate, look (opening the container first where it is an inside, trees/containers.py), record
    what was seen, check it against the description and that it is in no container the visit did not open (and
    `then`), and close what was opened."""
    return py_trees.composites.Sequence(f"{label} / visit candidate", memory=True, children=[
        go_to(f"{label} / go to candidate"),
        NoteRoomVisited(f"{label} / note room visited"),
        *inside_visit(label, [
            RecordMisses(f"{label} / record misses", Perceive(f"{label} / perceive")),
            RecordObservations(f"{label} / record observations"),
            CheckAttributes(f"{label} / check attributes"),
            CheckNotShutIn(f"{label} / not in a closed container?"),
            *([then()] if then is not None else []),
        ]),
    ])


def strategy_subtree(strategy: str, greedy: bool = False, order: str | None = None,
                     truth: Sequence[str] = (), then: ThenSubtree | None = None,
                     insides: bool = False) -> py_trees.behaviour.Behaviour:
    query: ContextLeaf
    if strategy == KNOWN_INSTANCES:
        label, query, rank = "Known instances", QueryKnownInstances(), RankCandidates("Rank instances by utility")
        visit_order = None
    elif strategy == COMMONSENSE:
        label, query = "Commonsense", QueryCommonsenseLocations(insides=insides)
        greedy = greedy or order == GREEDY_EU
        name = "Rank places by expected utility" if order is None or order in EU_ORDERS \
            else f"Rank places, {order} order"
        rank, visit_order = RankCandidates(name, order, truth), order
    elif strategy == UNIFIED:
        label, query = "Belief", QueryBelief()
        greedy = greedy or order == GREEDY_EU
        name = "Rank places by belief" if order is None or order in EU_ORDERS else f"Rank places by belief, {order} order"
        rank, visit_order = RankCandidates(name, order, truth), order
    elif strategy == REMAINING:
        # nearest first, and again from each new pose: a tour of what is left, not an order of belief
        label, query, rank = "Remaining", QueryRemainingPlaces(), RankCandidates("Rank remaining places by path cost")
        greedy, visit_order = True, None
    else:
        raise UnknownStrategyNameError(strategy)
    visit = VisitInOrder(f"{label} / visit in order{' (greedy)' if greedy else ''}", visit_subtree(label, then),
                         strategy, greedy, visit_order, truth)
    return py_trees.composites.Sequence(f"Strategy ({label.lower()})", memory=True, children=[query, rank, visit])


def search_subtree(strategy: str = DEFAULT_STRATEGY, greedy: bool = False, order: str | None = None,
                   truth: Sequence[str] = (), then: ThenSubtree | None = None,
                   insides: bool = False) -> py_trees.behaviour.Behaviour:
    """The try-in-order selector over the named strategy's subtrees (`order`: the commonsense visiting order;
    `truth`: the places the oracle order goes to first; `then`: what a visit does once the object is found;
    `insides`: commonsense searches the containers' insides too)."""
    try:
        parts: Sequence[str] = STRATEGIES[strategy]
    except KeyError:
        raise UnknownStrategyNameError(strategy) from None
    return py_trees.composites.Selector(f"Search ({strategy})", memory=True,
                                        children=[strategy_subtree(part, greedy, order, truth, then, insides)
                                                  for part in parts])
