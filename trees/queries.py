"""Query leaves: known instances, commonsense locations, and ranking candidates by expected utility.

Both strategies rank through the knowledge base's whole-map place ranking (path cost, U, P(ρ|x), EU from
the robot's pose): a commonsense candidate is a place with its room's P(ρ|x); a known-instance candidate
is the instance, seen from the best of its lookForAt places, with P = 1 (the paper assumes known instances
are where the map says with equal probability, so their EU is the utility alone).

The commonsense ranking can then be put in another planner's order (`order_candidates`: nearest,
most-probable, optimal, ... of knowledge/search_strategies.py, planned by knowledge/evaluation.py's
`plan_visits` with the evaluation's belief and costs).
"""
from __future__ import annotations

import math
from typing import Collection

from py_trees.common import Status

from executive.robot import LookTarget, PlanarPose, Surface
from knowledge.evaluation import EvaluationError, plan_visits
from knowledge.model import Furniture, ObjectInstance, Place
from knowledge.path_cost import RobotLocation
from knowledge.ranking import RankedPlace
from knowledge.search_strategies import ORACLE, ORDERS, STRATEGY_NAMES
from knowledge.semantic_map import SemanticMap, UnknownTermError
from trees import blackboard_keys as keys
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


def look_target(semantic_map: SemanticMap, place: Place) -> LookTarget:
    """What to look at from a place: the top of the furniture it faces, as a Surface (the robot plans its
    own looks over it, from its camera); a point ahead of the place if it faces nothing."""
    furniture = semantic_map.entity(place.in_front_of) if place.in_front_of is not None else None
    if not isinstance(furniture, Furniture):
        p = place.pose
        return (p.x + LOOK_AHEAD * math.cos(p.yaw), p.y + LOOK_AHEAD * math.sin(p.yaw), p.z + LOOK_HEIGHT)
    f = furniture
    return Surface(f.name, (f.pose.x, f.pose.y, f.pose.z + f.size.height / 2), (f.size.depth, f.size.width), f.pose.yaw)


def stand_pose(row: RankedPlace, target: LookTarget) -> PlanarPose:
    """Stand at the place, facing what is to be looked at."""
    x, y, _ = target.centre if isinstance(target, Surface) else target
    return PlanarPose(row.floor, row.pose.x, row.pose.y, math.atan2(y - row.pose.y, x - row.pose.x))


def rank_candidates(context: MissionContext, space: keys.SearchSpace, pose: PlanarPose,
                    exclude: Collection[str] = ()) -> list[keys.Candidate]:
    """The search space's candidates, best first, from `pose`.

    `exclude` names candidates already visited or places already searched from: neither is searched again.
    Places the robot cannot reach (U = 0) are dropped, and so are, for commonsense, places in rooms of no
    type the location model knows (P = 0): commonsense gives no reason to look there.
    """
    rows = context.kb.rank_places(space.object_class, robot_location(pose))
    if space.kind == "places":
        candidates = []
        for row in rows:
            if row.place in exclude or row.probability <= 0.0 or row.utility <= 0.0:
                continue
            target = look_target(context.semantic_map, context.semantic_map.entity(row.place))
            candidates.append(keys.Candidate(row.place, "place", row.place, row.room, stand_pose(row, target), target,
                                             row.probability, row.utility, row.expected_utility, row.path_cost,
                                             room_type=row.room_type))
        return candidates
    by_place = {row.place: row for row in rows}
    candidates = []
    for name in space.instances:
        if name in exclude:
            continue
        views = [by_place[p.name] for p in context.kb.look_for_at(name) if p.name in by_place and p.name not in exclude]
        pose_now = context.kb.located_at(name)
        best = max(views, key=lambda row: row.utility, default=None)
        if best is None or best.utility <= 0.0 or pose_now is None:
            continue  # no place to see it from, or none the robot can reach
        look_at = (pose_now.x, pose_now.y, pose_now.z)
        candidates.append(keys.Candidate(name, "instance", best.place, best.room, stand_pose(best, look_at), look_at,
                                         1.0, best.utility, best.utility, best.path_cost,
                                         instance=name, room_type=best.room_type))
    # Instances that fulfil the description go before those that merely do not contradict it.
    return sorted(candidates, key=lambda c: (c.name not in space.fulfilling, -c.expected_utility, c.name))


def order_candidates(context: MissionContext, space: keys.SearchSpace, pose: PlanarPose,
                     candidates: list[keys.Candidate], order: str,
                     truth: Collection[str] = ()) -> tuple[list[keys.Candidate], dict]:
    """The EU-ranked commonsense candidates in `order`'s visiting order from `pose`, and the decision to log.

    The plan is knowledge/evaluation.py's (`plan_visits`: the evaluation's candidates, belief and costs),
    over the places still to search. EU orders keep the EU ranking (the tree's own, as before); the others
    take the planner's order, and candidates the planner left out (unreachable in its cost model) follow
    in EU order. The oracle (for the simulation check only) visits the places in `truth` first, the places
    facing where the simulator put the object, then the rest in EU order."""
    if order not in ORDER_NAMES:
        raise UnknownOrderNameError(order)
    if not candidates:
        return candidates, {"order": order, "candidates": []}
    try:
        planned, expected = plan_visits(context.kb, space.object_class, robot_location(pose),
                                        PAPER_EU if order == ORACLE else order, [c.place for c in candidates])
    except EvaluationError as error:
        log_rows = [dict(c.row(), belief=None) for c in candidates]
        return candidates, {"order": order, "candidates": log_rows, "planned": False, "reason": str(error)}
    by_place = {visit.place: visit for visit in planned}
    planner_order = order in ORDERS and order not in EU_ORDERS  # the planner's own order, with its costs
    if order == ORACLE:
        candidates = sorted(candidates, key=lambda c: c.place not in set(truth))
    elif planner_order:
        position = {visit.place: i for i, visit in enumerate(planned)}
        candidates = sorted(candidates, key=lambda c: position.get(c.place, len(position)))  # stable: EU after
    rows = []
    for c in candidates:
        visit = by_place.get(c.place)
        row = {"name": c.name, "room": c.room, "room_type": c.room_type,
               "belief": round(visit.belief, 6) if visit else None,
               "probability": round(c.probability, 6), "path_cost": round(c.path_cost, 3),
               "planned_cost": round(visit.cumulative_cost, 3) if visit and planner_order else None}
        if order in EU_ORDERS:
            row["expected_utility"] = round(c.expected_utility, 6)
        rows.append(row)
    decision = {"order": order, "candidates": rows,
                "expected_cost": round(expected, 3) if planner_order else None}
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
                return self.fail("no known instances", f"the map knows no {description.object_class}")
            return self.fail("no known instances",
                             f"no known {description.object_class} fits {description} ({len(skipped)} contradict it)")
        self.bb.set(keys.SEARCH_SPACE, keys.SearchSpace("instances", description.object_class, tuple(fitting),
                                                        frozenset(fulfilling), tuple(skipped)))
        self.feedback_message = f"{len(fitting)} fit, {len(skipped)} contradict {description}"
        return Status.SUCCESS


def _judge(instance: ObjectInstance, description: keys.ObjectDescription) -> str:
    """What the map says about an instance against the description: fulfils, contradicts or unknown."""
    checks = [(instance.logo, description.logo), (instance.owner, description.owner)]
    known = [(have, want) for have, want in checks if have is not None and want is not None]
    if any(have != want for have, want in known):
        return "contradicts"
    return "fulfils" if known else "unknown"


class QueryCommonsenseLocations(ContextLeaf):
    """locationOf(RoomType, Class, P): P(ρ|x) over the model's room types."""

    def __init__(self, name: str = "Query commonsense locations"):
        super().__init__(name, reads=[keys.DESCRIPTION], writes=[keys.SEARCH_SPACE])

    def update(self) -> Status:
        description: keys.ObjectDescription = self.bb.get(keys.DESCRIPTION)
        try:
            distribution = self.context.kb.location_of(description.object_class)
        except UnknownTermError as error:
            return self.fail("no commonsense", str(error))
        room_types = tuple(sorted(distribution.items(), key=lambda item: (-item[1], item[0])))
        self.bb.set(keys.SEARCH_SPACE, keys.SearchSpace("places", description.object_class, room_types=room_types))
        self.context.events.emit("decision", leaf=self.name, decision="room types",
                                 object_class=description.object_class,
                                 room_types=[{"room_type": t, "probability": round(p, 6)} for t, p in room_types])
        best, p = room_types[0]
        self.feedback_message = f"P(ρ|{description.object_class}) highest for {best} ({p:.3f})"
        return Status.SUCCESS


class RankCandidates(ContextLeaf):
    """Rank the search space by expected utility from the robot's current pose; for commonsense places with
    `order` set, then put them in that planner's visiting order (logged as the "search order" decision)."""

    def __init__(self, name: str = "Rank by expected utility", order: str | None = None,
                 truth: Collection[str] = ()):
        super().__init__(name, reads=[keys.SEARCH_SPACE, keys.SEARCHED], writes=[keys.CANDIDATES])
        if order is not None and order not in ORDER_NAMES:
            raise UnknownOrderNameError(order)
        self.order, self.truth = order, tuple(truth)

    def update(self) -> Status:
        space: keys.SearchSpace = self.bb.get(keys.SEARCH_SPACE)
        pose = self.context.robot.pose()
        candidates = rank_candidates(self.context, space, pose, self.read(keys.SEARCHED, ()))
        self.context.events.emit("decision", leaf=self.name, decision="ranking", space=space.kind,
                                 candidates=[c.row() for c in candidates])
        if not candidates:
            return self.fail("no candidates", f"no reachable location to search for {space.object_class}")
        if self.order is not None and space.kind == "places":
            candidates, decision = order_candidates(self.context, space, pose, candidates, self.order,
                                                   self.truth)
            self.context.events.emit("decision", leaf=self.name, decision="search order", **decision)
        self.bb.set(keys.CANDIDATES, candidates)
        best = candidates[0]
        if self.order is not None and self.order not in EU_ORDERS and space.kind == "places":
            self.feedback_message = f"{len(candidates)} in {self.order} order; first {best.name}"
        else:
            self.feedback_message = f"{len(candidates)} ranked; best {best.name} (EU {best.expected_utility:.4f})"
        return Status.SUCCESS
