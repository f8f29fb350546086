"""Query leaves: known instances, commonsense locations, and ranking candidates by expected utility.

Both strategies rank through the knowledge base's whole-map place ranking (path cost, U, P(ρ|x), EU from
the robot's pose): a commonsense candidate is a place with its room's P(ρ|x); a known-instance candidate
is the instance, seen from the best of its lookForAt places, with P = 1 (the paper assumes known instances
are where the map says with equal probability, so their EU is the utility alone).

The commonsense ranking can then be put in another planner's order (`order_candidates`: nearest,
most-probable, optimal, ... of knowledge/search_strategies.py, planned by knowledge/evaluation.py's
`plan_request` with the evaluation's belief and costs, in a worker thread so that no update() blocks).

The unified strategy's space ("belief", `QueryBelief`) ranks the places the same way, by the unified belief
(knowledge/instance_belief.py): the known objects that fit the description, each at its last site with its
P(still there) at the mission's clock, joined to the class's belief; so a known object's place is one candidate
among the others, first only when that is worth it.
"""
from __future__ import annotations

import math
import time
from typing import Callable, Collection, Mapping

from py_trees.common import Status

from executive.contract.robot import ContainerInside, PlanarPose, Surface
from executive.contract.results import FailureReason
from knowledge.building_model import SiteBeliefs
from knowledge.evaluation import EvaluationError, PlannedVisit, plan_request, visit_beliefs, visit_request
from knowledge.insides import inside_holding
from knowledge.model import Furniture, Inside, ObjectInstance, Place
from knowledge.path_cost import RobotLocation
from knowledge.ranking import RankedInside, RankedPlace
from knowledge.search_strategies import ORACLE, ORDERS, STRATEGY_NAMES
from knowledge.semantic_map import SemanticMap, UnknownTermError
from trees import blackboard_keys as keys
from trees.background import BackgroundTask, budget_left
from trees.base import ContextLeaf
from trees.context import MissionContext

PAPER_EU, GREEDY_EU = "paper-eu", "greedy-eu"
EU_ORDERS = (PAPER_EU, GREEDY_EU)  # orders the EU ranking itself gives (greedy-eu: re-ranked after each miss)
# The planners of knowledge/search_strategies.py; the oracle goes straight to the places facing where the
# simulator put the object (the lower bound).
ORDER_NAMES: tuple[str, ...] = STRATEGY_NAMES
DEFAULT_ORDER = PAPER_EU


class UnknownOrderNameError(KeyError):
    def __init__(self, name: str):
        super().__init__(f"unknown order '{name}' (known: {', '.join(ORDER_NAMES)})")

    def __str__(self) -> str:
        return str(self.args[0])


LOOK_AHEAD = 0.8  # metres ahead of a place with no furniture in front: where the robot looks
LOOK_HEIGHT = 0.8  # metres above the floor for that look


def robot_location(pose: PlanarPose) -> RobotLocation:
    return RobotLocation(pose.floor, pose.x, pose.y)


def look_target(semantic_map: SemanticMap, place: Place) -> Surface | tuple[float, float, float]:
    """What to look at from a place: the top of the furniture it faces, as a Surface (the robot plans its
    own looks over it, from its camera); a point ahead of the place if it faces nothing."""
    furniture = semantic_map.entity(place.in_front_of) if place.in_front_of is not None else None
    if not isinstance(furniture, Furniture):
        p = place.pose
        return (p.x + LOOK_AHEAD * math.cos(p.yaw), p.y + LOOK_AHEAD * math.sin(p.yaw), p.z + LOOK_HEIGHT)
    f = furniture
    return Surface(f.name, (f.pose.x, f.pose.y, f.pose.z + f.size.height / 2), (f.size.depth, f.size.width), f.pose.yaw)


def stand_pose(row: RankedPlace, target: Surface | tuple[float, float, float]) -> PlanarPose:
    """Stand at the place, facing what is to be looked at."""
    x, y, _ = target.centre if isinstance(target, Surface) else target
    return PlanarPose(row.floor, row.pose.x, row.pose.y, math.atan2(y - row.pose.y, x - row.pose.x))


def rank_candidates(context: MissionContext, space: keys.SearchSpace, pose: PlanarPose,
                    exclude: Collection[str] = ()) -> list[keys.Candidate]:
    """The search space's candidates, best first, from `pose`.

    `exclude` names candidates already visited or places already searched from: neither is searched again.
    Places the robot cannot reach (U = 0) are dropped, and so are, for commonsense, places in rooms of no
    type the location model knows (P = 0): commonsense gives no reason to look there. The "remaining"
    space is every place not searched yet, whatever its P (the model learns during the mission: a miss
    teaches it a room type it did not know), nearest by path first. A known instance whose last pose lies in a
    container's inside (knowledge.insides.inside_holding: stored "in" it) is looked for in there, from the place to
    open it from, its door or drawer opened first (ContainerInside), the inside's utility counting the opening and
    closing (one in an inside no search opens, without a place, is looked for from outside as before).
    """
    rows = context.kb.rank_places(space.object_class, robot_location(pose), beliefs=space_beliefs(context, space))
    if space.kind in ("places", "remaining", "belief"):
        expected = space.kind != "remaining"
        candidates = []
        for row in rows:
            if row.place in exclude or (expected and row.probability <= 0.0) or row.utility <= 0.0:
                continue
            target = look_target(context.semantic_map, context.semantic_map.place(row.place))
            candidates.append(keys.Candidate(row.place, "place", row.place, row.room, stand_pose(row, target), target,
                                             row.probability, row.utility, row.expected_utility, row.path_cost,
                                             room_type=row.room_type))
        if expected and space.insides:
            candidates = sorted(candidates + inside_candidates(context, space, pose, exclude),
                                key=lambda c: (-c.expected_utility, -c.utility, c.name))
        return candidates if expected else sorted(candidates, key=lambda c: (c.path_cost, c.name))
    by_place = {row.place: row for row in rows}
    candidates = []
    inside_rows: dict[str, RankedInside] | None = None
    for name in space.instances:
        if name in exclude:
            continue
        pose_now = context.kb.located_at(name)
        inside = inside_holding(pose_now, context.semantic_map.insides) if pose_now is not None else None
        if inside is not None and inside.places:  # stored in a container: looked for in there, its part opened
            if inside_rows is None:
                inside_rows = {ranked.inside: ranked for ranked in context.kb.rank_insides(space.object_class,
                                                                                          robot_location(pose))}
            inside_row = inside_rows.get(inside.name)
            if inside_row is not None and inside_row.utility > 0.0 and inside_row.inside not in exclude:
                candidates.append(_in_container(inside_row, inside, name, "instance", name))
                continue
        views = [by_place[p.name] for p in context.kb.look_for_at(name) if p.name in by_place and p.name not in exclude]
        best = max(views, key=lambda row: row.utility, default=None)
        if best is None or best.utility <= 0.0 or pose_now is None:
            continue  # no place to see it from, or none the robot can reach
        look_at = (pose_now.x, pose_now.y, pose_now.z)
        candidates.append(keys.Candidate(name, "instance", best.place, best.room, stand_pose(best, look_at), look_at,
                                         1.0, best.utility, best.utility, best.path_cost,
                                         instance=name, room_type=best.room_type))
    # Instances that fulfil the description go before those that merely do not contradict it.
    return sorted(candidates, key=lambda c: (c.name not in space.fulfilling, -c.expected_utility, c.name))


def inside_candidates(context: MissionContext, space: keys.SearchSpace, pose: PlanarPose,
                      exclude: Collection[str] = ()) -> list[keys.Candidate]:
    """The containers' insides as commonsense candidates (knowledge.ranking.RankedInside: P shared with the room's
    other sites by the furniture level, U counting the opening and closing), searched from the place to open each
    from, looking in once its door or drawer is open (ContainerInside). The search site is the inside itself."""
    candidates = []
    for row in context.kb.rank_insides(space.object_class, robot_location(pose)):
        if row.inside in exclude or row.probability <= 0.0 or row.utility <= 0.0:
            continue
        stand = context.semantic_map.place(row.place).pose
        candidates.append(keys.Candidate(row.inside, "inside", row.inside, row.room,
                                         PlanarPose(row.floor, stand.x, stand.y, stand.yaw), ContainerInside(row.part),
                                         row.probability, row.utility, row.expected_utility, row.path_cost,
                                         room_type=row.room_type))
    return candidates


def _in_container(row: RankedInside, inside: Inside, name: str, kind: str, instance: str) -> keys.Candidate:
    """A candidate for an object known to be in `inside` (P = 1): searched from the place to open it from, looking in
    once its door or drawer is open (ContainerInside), its utility the inside's (counting the opening and closing)."""
    stand = inside.places[0].pose
    return keys.Candidate(name, kind, row.inside, row.room, PlanarPose(row.floor, stand.x, stand.y, stand.yaw),
                          ContainerInside(row.part), 1.0, row.utility, row.utility, row.path_cost, instance=instance,
                          room_type=row.room_type)


def holder_candidate(context: MissionContext, inside: Inside, object_class: str, pose: PlanarPose,
                     instance: str) -> keys.Candidate | None:
    """The visit that takes `instance`, seen in `inside`, out of it: the inside as a candidate of its own (named by
    it, so that the report's attempts and the sweep's classification name the inside), from `pose`; None where no
    search opens it (no place to open it from, or none the robot reaches)."""
    if not inside.places:
        return None
    row = next((r for r in context.kb.rank_insides(object_class, robot_location(pose)) if r.inside == inside.name),
               None)
    if row is None or row.utility <= 0.0:
        return None
    return _in_container(row, inside, inside.name, "inside", instance)


def space_beliefs(context: MissionContext, space: keys.SearchSpace) -> SiteBeliefs | None:
    """The unified belief of a "belief" space at the mission's clock (its known objects joined to the class's);
    None for the other spaces, which take the class's."""
    if space.kind != "belief":
        return None
    kb = context.kb
    known = kb.instance_beliefs(space.object_class, context.clock(), lambda name: name in space.instances)
    return kb.unified_beliefs(space.object_class, known)


Ordered = tuple[list[keys.Candidate], dict]  # the candidates in order, and the decision to log


class PendingOrder:
    """The EU-ranked commonsense candidates on their way into an order (`order_candidates`): there at once
    for orders that need no plan, from a BackgroundTask for a planner's order."""

    def __init__(self, outcome: Ordered | None = None,
                 task: BackgroundTask[tuple[list[PlannedVisit], float]] | None = None,
                 finish: Callable[[tuple[list[PlannedVisit], float] | None, str], Ordered] | None = None):
        self._outcome, self._task, self._finish = outcome, task, finish

    def result(self, timeout: float | None = 0.0) -> Ordered | None:
        """The candidates in order and the decision, waiting at most `timeout` s; None while planning."""
        if self._outcome is None and self._task is not None and self._finish is not None:
            try:
                plan = self._task.result(timeout)
            except EvaluationError as error:
                self._outcome = self._finish(None, str(error))
            else:
                if plan is not None:
                    self._outcome = self._finish(plan, "")
        return self._outcome

    def cancel(self) -> None:
        """Withdraw a plan still being made."""
        if self._task is not None and self._outcome is None:
            self._task.cancel()


def order_candidates(context: MissionContext, space: keys.SearchSpace, pose: PlanarPose,
                     candidates: list[keys.Candidate], order: str, truth: Collection[str] = ()) -> PendingOrder:
    """The EU-ranked commonsense candidates in `order`'s visiting order from `pose`, and the decision to log.

    EU orders keep the EU ranking (the tree's own, as before), and the oracle (for the simulation check
    only) visits the places in `truth` first, the places facing where the simulator put the object, then
    the rest in EU order: neither plans; the log shows each candidate's belief (knowledge/evaluation.py's
    `visit_beliefs`). The other orders take knowledge/evaluation.py's plan (`plan_request`: the evaluation's
    candidates, belief and costs) over the places still to search, made in a worker thread; candidates the
    planner left out (unreachable in its cost model) follow in EU order."""
    if order not in ORDER_NAMES:
        raise UnknownOrderNameError(order)
    if not candidates:
        return PendingOrder((candidates, {"order": order, "candidates": []}))
    places, truth, unified = [c.place for c in candidates], set(truth), space_beliefs(context, space)
    try:
        if order in ORDERS and order not in EU_ORDERS:
            request = visit_request(context.kb, space.object_class, places, beliefs=unified)
        else:
            beliefs = visit_beliefs(context.kb, space.object_class, places, unified)
            return PendingOrder(_ordered(candidates, order, truth, beliefs))
    except EvaluationError as error:
        return PendingOrder(_ordered(candidates, order, truth, reason=str(error)))
    robot = robot_location(pose)
    task = BackgroundTask(f"plan the {order} order", lambda cancelled: plan_request(request, robot, order, cancelled))

    def finish(plan: tuple[list[PlannedVisit], float] | None, reason: str) -> Ordered:
        return _ordered(candidates, order, truth, plan=plan, reason=reason)

    return PendingOrder(task=task, finish=finish)


def _ordered(candidates: list[keys.Candidate], order: str, truth: set[str],
             beliefs: Mapping[str, float] | None = None, plan: tuple[list[PlannedVisit], float] | None = None,
             reason: str = "") -> Ordered:
    """The candidates in `order` and the decision to log: from a planner's `plan` (its visits and expected
    cost), or for the orders that do not plan from the `beliefs`; with neither, unplanned for `reason`."""
    if plan is None and beliefs is None:
        log_rows = [dict(c.row(), belief=None) for c in candidates]
        return candidates, {"order": order, "candidates": log_rows, "planned": False, "reason": reason}
    visits = {visit.place: visit for visit in plan[0]} if plan is not None else {}
    belief = {place: visit.belief for place, visit in visits.items()} if plan is not None else dict(beliefs or {})
    if order == ORACLE:
        candidates = sorted(candidates, key=lambda c: c.place not in truth)
    elif plan is not None:
        position = {place: i for i, place in enumerate(visits)}
        candidates = sorted(candidates, key=lambda c: position.get(c.place, len(position)))  # stable: EU after
    rows = []
    for c in candidates:
        row = {"name": c.name, "room": c.room, "room_type": c.room_type,
               "belief": round(belief[c.place], 6) if c.place in belief else None,
               "probability": round(c.probability, 6), "path_cost": round(c.path_cost, 3),
               "planned_cost": round(visits[c.place].cumulative_cost, 3) if c.place in visits else None}
        if order in EU_ORDERS:
            row["expected_utility"] = round(c.expected_utility, 6)
        rows.append(row)
    decision: dict[str, object] = {"order": order, "candidates": rows,
                "expected_cost": round(plan[1], 3) if plan is not None else None}
    if order == ORACLE:
        decision["truth"] = sorted(truth)
    return candidates, decision


class QueryKnownInstances(ContextLeaf):
    """hasType(Obj, Class) over the map, keeping instances that fulfil or do not contradict the
    description; fails when none fit, so the try-in-order selector moves on."""

    def __init__(self, name: str = "Query known instances"):
        super().__init__(name, reads=[keys.DESCRIPTION], writes=[keys.SEARCH_SPACE])

    def update(self) -> Status:
        description: keys.ObjectDescription = self.bb.get(keys.DESCRIPTION)
        kb = self.context.kb
        fitting, fulfilling, skipped = [], set(), []
        for instance in kb.instances_of(description.object_class):
            if not isinstance(instance, ObjectInstance) or kb.located_at(instance.name) is None:
                continue
            verdict = _judge(instance, description)
            if verdict == "contradicts":
                skipped.append(instance.name)
                continue
            fitting.append(instance.name)
            if verdict == "fulfils":
                fulfilling.add(instance.name)
        self.context.events.emit("decision", leaf=self.name, decision="known instances",
                                 description=str(description), fitting=fitting, fulfilling=sorted(fulfilling),
                                 contradicting=skipped)
        if not fitting:
            if not skipped:
                return self.fail(FailureReason.NO_KNOWN_INSTANCES, f"the map knows no {description.object_class}")
            return self.fail(FailureReason.NO_KNOWN_INSTANCES,
                             f"no known {description.object_class} fits {description} ({len(skipped)} contradict it)")
        self.bb.set(keys.SEARCH_SPACE, keys.SearchSpace("instances", description.object_class, tuple(fitting),
                                                        frozenset(fulfilling), tuple(skipped)))
        self.feedback_message = f"{len(fitting)} fit, {len(skipped)} contradict {description}"
        return Status.SUCCESS


def _judge(instance: ObjectInstance, description: keys.ObjectDescription, logo: str | None = None) -> str:
    """What the map says about an instance against the description (with `logo` if the map knows none: the one
    the robot read on it): fulfils, contradicts or unknown."""
    checks = [(instance.logo or logo, description.logo), (instance.owner, description.owner)]
    known = [(have, want) for have, want in checks if have is not None and want is not None]
    if any(have != want for have, want in known):
        return "contradicts"
    return "fulfils" if known else "unknown"


class QueryBelief(ContextLeaf):
    """The unified strategy's query: the known objects of the class that do not contradict the description (their
    logo as the map or an earlier mission read it), with what is believed of each now (P(still there), when it was
    last seen: logged), as one "belief" space with the class's places. Never fails: with no object known, it is the
    class's belief alone."""

    def __init__(self, name: str = "Query belief"):
        super().__init__(name, reads=[keys.DESCRIPTION], writes=[keys.SEARCH_SPACE])

    def update(self) -> Status:
        description: keys.ObjectDescription = self.bb.get(keys.DESCRIPTION)
        kb = self.context.kb
        fitting = tuple(instance.name for instance in kb.instances_of(description.object_class)
                        if isinstance(instance, ObjectInstance)
                        and _judge(instance, description, kb.logo_of(instance.name)) != "contradicts")
        known = kb.instance_beliefs(description.object_class, self.context.clock(), lambda name: name in fitting)
        self.context.events.emit("decision", leaf=self.name, decision="instance beliefs",
                                 description=str(description), instances=[belief.row() for belief in known])
        self.bb.set(keys.SEARCH_SPACE, keys.SearchSpace("belief", description.object_class, fitting))
        best = max(known, key=lambda belief: belief.still_there, default=None)
        self.feedback_message = (f"{best.instance} still at {best.site} with P {best.still_there:.2f}" if best
                                 else f"no {description.object_class} known: the class's belief")
        return Status.SUCCESS


class QueryCommonsenseLocations(ContextLeaf):
    """locationOf(RoomType, Class, P): P(ρ|x) over the model's room types."""

    def __init__(self, name: str = "Query commonsense locations", insides: bool = False):
        super().__init__(name, reads=[keys.DESCRIPTION], writes=[keys.SEARCH_SPACE])
        self.insides = insides  # the containers' insides are candidates too

    def update(self) -> Status:
        description: keys.ObjectDescription = self.bb.get(keys.DESCRIPTION)
        try:
            distribution = self.context.kb.location_of(description.object_class)
        except UnknownTermError as error:
            return self.fail(FailureReason.NO_COMMONSENSE, str(error))
        room_types = tuple(sorted(distribution.items(), key=lambda item: (-item[1], item[0])))
        self.bb.set(keys.SEARCH_SPACE, keys.SearchSpace("places", description.object_class, room_types=room_types,
                                                        insides=self.insides))
        self.context.events.emit("decision", leaf=self.name, decision="room types",
                                 object_class=description.object_class,
                                 room_types=[{"room_type": t, "probability": round(p, 6)} for t, p in room_types])
        best, p = room_types[0]
        self.feedback_message = f"P(ρ|{description.object_class}) highest for {best} ({p:.3f})"
        return Status.SUCCESS


class QueryRemainingPlaces(ContextLeaf):
    """Every place not searched yet, above all those the location model gave no reason to look at (rooms of
    types it did not know: a bedroom, when the commonsense table knows none): searched last, so that an
    object where no model expects it is still found before the robot gives up."""

    def __init__(self, name: str = "Query remaining places"):
        super().__init__(name, reads=[keys.DESCRIPTION], writes=[keys.SEARCH_SPACE])

    def update(self) -> Status:
        description: keys.ObjectDescription = self.bb.get(keys.DESCRIPTION)
        self.bb.set(keys.SEARCH_SPACE, keys.SearchSpace("remaining", description.object_class))
        self.feedback_message = f"every place no model expects a {description.object_class} at"
        return Status.SUCCESS


class RankCandidates(ContextLeaf):
    """Rank the search space by expected utility from the robot's current pose; for commonsense places with
    `order` set, then put them in that planner's visiting order (logged as the "search order" decision).
    A planner's order is made in a worker thread: the leaf stays RUNNING until it is there (no update()
    takes longer than trees.background.TICK_BUDGET to wait for it), and terminate() withdraws it."""

    def __init__(self, name: str = "Rank by expected utility", order: str | None = None,
                 truth: Collection[str] = ()):
        super().__init__(name, reads=[keys.SEARCH_SPACE, keys.SEARCHED], writes=[keys.CANDIDATES])
        if order is not None and order not in ORDER_NAMES:
            raise UnknownOrderNameError(order)
        self.order, self.truth = order, tuple(truth)
        self._pending: PendingOrder | None = None

    def initialise(self) -> None:
        self._pending = None

    def update(self) -> Status:
        started = time.monotonic()
        if self._pending is None:
            space: keys.SearchSpace = self.bb.get(keys.SEARCH_SPACE)
            pose = self.context.robot.pose()
            candidates = rank_candidates(self.context, space, pose, self.read(keys.SEARCHED, ()))
            self.context.events.emit("decision", leaf=self.name, decision="ranking", space=space.kind,
                                     candidates=[c.row() for c in candidates])
            if not candidates:
                return self.fail(FailureReason.NO_CANDIDATES, f"no reachable location to search for {space.object_class}")
            if self.order is None or space.kind not in ("places", "belief"):
                return self._ranked(candidates, in_order=False)
            self._pending = order_candidates(self.context, space, pose, candidates, self.order, self.truth)
        outcome = self._pending.result(budget_left(started))
        if outcome is None:
            self.feedback_message = f"planning the {self.order} order"
            return Status.RUNNING
        self._pending = None
        candidates, decision = outcome
        self.context.events.emit("decision", leaf=self.name, decision="search order", **decision)
        return self._ranked(candidates, in_order=self.order not in EU_ORDERS)

    def _ranked(self, candidates: list[keys.Candidate], in_order: bool) -> Status:
        self.bb.set(keys.CANDIDATES, candidates)
        best = candidates[0]
        if in_order:
            self.feedback_message = f"{len(candidates)} in {self.order} order; first {best.name}"
        else:
            self.feedback_message = f"{len(candidates)} ranked; best {best.name} (EU {best.expected_utility:.4f})"
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        if self._pending is not None:
            self._pending.cancel()
            self.feedback_message = f"cancelled while planning the {self.order} order"
            self.context.events.emit("cancelled", leaf=self.name, action=f"plan the {self.order} order")
            self._pending = None
