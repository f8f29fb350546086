"""Query leaves: known instances, commonsense locations, and ranking candidates by expected utility.

Both strategies rank through the knowledge base's whole-map place ranking (path cost, U, P(ρ|x), EU from
the robot's pose): a commonsense candidate is a place with its room's P(ρ|x); a known-instance candidate
is the instance, seen from the best of its lookForAt places, with P = 1 (the paper assumes known instances
are where the map says with equal probability, so their EU is the utility alone).
"""
from __future__ import annotations

import math
from typing import Collection

from py_trees.common import Status

from executive.robot import PlanarPose
from knowledge.model import Furniture, ObjectInstance, Place
from knowledge.path_cost import RobotLocation
from knowledge.ranking import RankedPlace
from knowledge.semantic_map import UnknownTermError
from trees import blackboard_keys as keys
from trees.base import ContextLeaf
from trees.context import MissionContext

LOOK_AHEAD = 0.8  # metres ahead of a place with no furniture in front: where the robot looks
LOOK_HEIGHT = 0.8  # metres above the floor for that look
LOOK_SPAN = 1.0  # metres of furniture top one camera image covers well from a place in front of it


def robot_location(pose: PlanarPose) -> RobotLocation:
    return RobotLocation(pose.floor, pose.x, pose.y)


def look_points(context: MissionContext, place: Place) -> tuple[tuple[float, float, float], ...]:
    """Where to look from a place: along the top of the furniture it faces, one point per LOOK_SPAN of its
    longer side (the paper's robot looks "at different angles"); ahead of the place if it faces nothing."""
    furniture = context.semantic_map.entity(place.in_front_of) if place.in_front_of is not None else None
    if not isinstance(furniture, Furniture):
        p = place.pose
        return ((p.x + LOOK_AHEAD * math.cos(p.yaw), p.y + LOOK_AHEAD * math.sin(p.yaw), p.z + LOOK_HEIGHT),)
    f = furniture
    if f.size.depth >= f.size.width:
        length, axis = f.size.depth, f.pose.yaw
    else:
        length, axis = f.size.width, f.pose.yaw + math.pi / 2
    count = max(1, math.ceil(length / LOOK_SPAN - 1e-9))
    top = f.pose.z + f.size.height / 2
    offsets = [((i + 0.5) / count - 0.5) * length for i in range(count)]
    offsets.sort(key=abs)  # the middle first
    return tuple((f.pose.x + d * math.cos(axis), f.pose.y + d * math.sin(axis), top) for d in offsets)


def stand_pose(row: RankedPlace, look_at: tuple[float, float, float]) -> PlanarPose:
    """Stand at the place, facing what is to be looked at."""
    yaw = math.atan2(look_at[1] - row.pose.y, look_at[0] - row.pose.x)
    return PlanarPose(row.floor, row.pose.x, row.pose.y, yaw)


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
            looks = look_points(context, context.semantic_map.entity(row.place))
            candidates.append(keys.Candidate(row.place, "place", row.place, row.room, stand_pose(row, looks[0]), looks,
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
        candidates.append(keys.Candidate(name, "instance", best.place, best.room, stand_pose(best, look_at), (look_at,),
                                         1.0, best.utility, best.utility, best.path_cost,
                                         instance=name, room_type=best.room_type))
    # Instances that fulfil the description go before those that merely do not contradict it.
    return sorted(candidates, key=lambda c: (c.name not in space.fulfilling, -c.expected_utility, c.name))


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
    """Rank the search space by expected utility from the robot's current pose."""

    def __init__(self, name: str = "Rank by expected utility"):
        super().__init__(name, reads=[keys.SEARCH_SPACE, keys.SEARCHED], writes=[keys.CANDIDATES])

    def update(self) -> Status:
        space: keys.SearchSpace = self.bb.get(keys.SEARCH_SPACE)
        candidates = rank_candidates(self.context, space, self.context.robot.pose(), self.read(keys.SEARCHED, ()))
        self.context.events.emit("decision", leaf=self.name, decision="ranking", space=space.kind,
                                 candidates=[c.row() for c in candidates])
        if not candidates:
            return self.fail("no candidates", f"no reachable location to search for {space.object_class}")
        self.bb.set(keys.CANDIDATES, candidates)
        best = candidates[0]
        self.feedback_message = f"{len(candidates)} ranked; best {best.name} (EU {best.expected_utility:.4f})"
        return Status.SUCCESS
