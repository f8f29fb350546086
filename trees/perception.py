"""Perceiving at a candidate, recording what was seen (semantic map + experience), checking attributes."""
from __future__ import annotations

import itertools
import math

from py_trees.common import Status

from executive.contract.robot import (MERGE_RADIUS, ActionUpdate, ContainerInside, Detection, LookTarget,
                                      ObjectQuery, Opening, PlanarPose, RobotAction, Surface, merge_detections)
from executive.contract.results import FailureReason
from knowledge.insides import carried
from knowledge.model import ObjectInstance, Pose, Size
from trees import blackboard_keys as keys
from trees.base import ContextLeaf, RobotActionLeaf
from trees.learning import record_sightings

SAME_OBJECT_RADIUS = 0.3  # metres: a detection this close to a known instance's last pose is that instance


def detection_row(detection: Detection) -> dict:
    return {"object_class": detection.object_class, "score": round(detection.score, 4),
            "position": [round(v, 4) for v in detection.position], "logo": detection.logo,
            "logo_score": detection.logo_score,
            "image": str(detection.image_path) if detection.image_path else None}


def target_row(target: LookTarget) -> dict:
    """A look target as an event-log field."""
    if isinstance(target, Surface):
        return {"surface": target.name, "centre": [round(v, 4) for v in target.centre],
                "size": [round(v, 4) for v in target.size], "yaw": round(target.yaw, 4)}
    if isinstance(target, ContainerInside):
        return {"inside_of": target.part}
    return {"point": [round(v, 4) for v in target]}


class Perceive(RobotActionLeaf):
    """Look at the candidate's target and detect the described class: the whole top of the furniture a
    place faces (the robot plans its own images over it) or one point (a known instance's pose). Fails
    "not detected" when no image shows one; logs a "perception" event per image, of either camera.

    The query carries the wanted logo, so the robot reads the logos of the objects it finds (with its
    narrow camera, where the logo is legible from where it stands) and may stop looking at a top once it has
    found the wanted one; it still reports every object of the class it saw, whatever its logo, and all of
    them are recorded. A logo too far or too oblique to read is not a different logo: for each object of the
    class no view showed legibly, nearest first, the robot asks for a stance from which its logo is legible
    (Robot.find_reading_stance: the stance search aimed at reading), steps there and takes a closer look, the
    paper's "more specialised perception routines", until the wanted logo is read or none is left. An object
    legible from no stance the robot can reach keeps its unread logo (CheckAttributes judges it "not legible").

    A commonsense visit whose looks covered the top has searched its place, so it is marked SEARCHED; one
    that stopped at the object it found has not (the object is there, the rest of the top unseen), nor one that
    left an object of the class unread (it may be the one); a look at a known instance has searched that one
    view: it marks the instance (no strategy after it, the picked location's, looks at it again) and no place:
    the rest of the desk, where the object may stand now, is still the commonsense phase's to search.
    """

    LOOK, READING_STANCE, STEP_UP, CLOSER_LOOK = "look", "reading stance", "step up", "closer look"

    def __init__(self, name: str = "Perceive"):
        super().__init__(name, reads=[keys.CANDIDATE, keys.DESCRIPTION], writes=[keys.DETECTIONS, keys.SEARCHED])
        self._phase = self.LOOK
        self._detections: tuple[Detection, ...] = ()
        self._close_look = (0.0, 0.0, 0.0)  # the object stepped up to for a closer look
        self._step_up_pose: PlanarPose | None = None
        self._tried: list[tuple[float, float, float]] = []  # objects a reading stance was looked for
        self._covered = False  # the first look's planned images were all taken

    def initialise(self) -> None:
        self._phase, self._detections, self._covered, self._tried = self.LOOK, (), False, []
        super().initialise()

    def start(self) -> RobotAction:
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        description: keys.ObjectDescription = self.bb.get(keys.DESCRIPTION)
        if self._phase == self.READING_STANCE:
            self.doing = f"looking for a stance to read the {description.object_class} at {candidate.name} from"
            return self.context.robot.find_reading_stance(self._close_look, description.object_class)
        if self._phase == self.STEP_UP and self._step_up_pose is not None:
            self.doing = f"stepping up to the {description.object_class} at {candidate.name} for a closer look"
            return self.context.robot.navigate_to(self._step_up_pose)
        closer = self._phase == self.CLOSER_LOOK
        self.doing = f"looking for {description.object_class} at {candidate.name}" + (" (closer look)" if closer else "")
        # With the logo, so that the robot reads logos; it reports objects with another logo too
        # (they are recorded), and CheckAttributes judges which fits.
        return self.context.robot.perceive(self._close_look if closer else candidate.target,
                                           ObjectQuery(description.object_class, description.logo))

    def succeeded(self, result) -> Status:
        if self._phase == self.READING_STANCE:  # a stance found: go there
            self._step_up_pose, self._phase = result, self.STEP_UP
            return self.start_next()
        if self._phase == self.STEP_UP:  # arrived: look at the object from here
            self._phase = self.CLOSER_LOOK
            return self.start_next()
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        views = result.views if result is not None else ()
        for view in views:
            self.context.events.emit("perception", leaf=self.name, candidate=candidate.name, room=candidate.room,
                                     target=target_row(candidate.target), look_at=list(view.look_at),
                                     camera=view.camera, detections=[detection_row(d) for d in view.detections],
                                     images=[str(view.image_path)] if view.image_path else [],
                                     closer_look=self._phase == self.CLOSER_LOOK)
        if self._phase == self.LOOK:
            self._covered = result is None or result.complete
        self._detections = merge_detections([*self._detections, *(result.detections if result else ())])
        return self._next_closer_look()

    def failed(self, update: ActionUpdate) -> Status:
        if self._phase not in (self.READING_STANCE, self.STEP_UP):
            return super().failed(update)
        reason = (update.failure or FailureReason.UNEXPLAINED).value  # could not get closer:
        self.context.events.emit("failure", leaf=self.name, reason=reason,  # judge what the far view showed
                                 detail=f"no closer look: {update.message}")
        return self._next_closer_look()

    def _next_closer_look(self) -> Status:
        if self._plan_closer_look():
            self._phase = self.READING_STANCE
            return self.start_next()
        return self._finish()

    def _finish(self) -> Status:
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        self.bb.set(keys.DETECTIONS, list(self._detections))
        if candidate.kind == "place" and self._covered and not self._unread():
            self.bb.set(keys.SEARCHED, [*self.bb.get(keys.SEARCHED), candidate.place])
        elif candidate.kind == "instance":  # its one view is taken: no later strategy looks at it again
            self.bb.set(keys.SEARCHED, [*self.bb.get(keys.SEARCHED), candidate.name])
        if not self._detections:
            return self.fail(FailureReason.NOT_DETECTED, f"nothing seen at {candidate.name}")
        self.feedback_message = f"saw {len(self._detections)} at {candidate.name}"
        return Status.SUCCESS

    def _unread(self) -> list[Detection]:
        """Objects of the class whose logo the task wants and no view showed legibly, while the wanted one is unseen."""
        description: keys.ObjectDescription = self.bb.get(keys.DESCRIPTION)
        if description.logo is None or any(d.logo == description.logo for d in self._detections):
            return []
        hierarchy = self.context.kb.map.hierarchy
        return [d for d in self._detections if hierarchy.is_a(d.object_class, description.object_class)
                and d.logo is None and not d.legible]

    def _plan_closer_look(self) -> bool:
        """The nearest object whose logo no view showed legibly and no reading stance was looked for yet."""
        base = self.context.robot.pose()
        untried = [d for d in self._unread() if all(math.dist(d.position, p) > MERGE_RADIUS for p in self._tried)]
        if not untried:
            return False
        self._close_look = min(untried, key=lambda d: math.hypot(d.position[0] - base.x, d.position[1] - base.y)).position
        self._tried.append(self._close_look)
        return True


class RecordObservations(ContextLeaf):
    """Record every detection as a perception event of a map instance, and in the experience store as a
    sighting (`trees.learning.record_sightings`: KnowledgeBase.record_outcome, the one learning call, which
    `eval --learn` makes too): of the known object it is, or from the candidate's place for one the map did
    not know, so that later rankings and beliefs learn from what the robot saw, at the mission's clock."""

    def __init__(self, name: str = "Record observations"):
        super().__init__(name, reads=[keys.DETECTIONS, keys.CANDIDATE, keys.OPENED], writes=[keys.SEEN])

    def update(self) -> Status:
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        identified = [(self._instance_for(d), d) for d in self.bb.get(keys.DETECTIONS)]
        seen = [keys.SeenObject(name, d) for (name, _), d in identified]
        context, now = self.context, self.context.clock()
        room_types = record_sightings(context, candidate, seen, {name for (name, known), _ in identified if known}, now)
        for item in seen:
            x, y, z = item.detection.position
            context.semantic_map.record_observation(item.name, Pose(x, y, z), now)
            context.events.emit("observation", leaf=self.name, instance=item.name, room=candidate.room,
                                room_types=room_types, logo=item.detection.logo, position=[x, y, z])
        self.bb.set(keys.SEEN, seen)
        self.feedback_message = f"recorded {', '.join(s.name for s in seen)}"
        return Status.SUCCESS

    def _instance_for(self, detection: Detection) -> tuple[str, bool]:
        """The known instance the detection is, and True: the one of the class with its logo (as the map or an
        earlier mission read it), else the one at its position (where a drawer the visit opened carried it); or a new
        instance the map learns about, and False."""
        semantic_map, kb = self.context.semantic_map, self.context.kb
        same_class = [o for o in semantic_map.objects if semantic_map.has_type(o.name, detection.object_class)]
        if detection.logo is not None:
            with_logo = [o.name for o in same_class if kb.logo_of(o.name) == detection.logo]
            if len(with_logo) == 1:
                return with_logo[0], True
        nearest, best = None, SAME_OBJECT_RADIUS
        for instance in same_class:
            pose = self._where_now(instance.name)
            if pose is not None and (d := math.dist((pose.x, pose.y, pose.z), detection.position)) <= best:
                nearest, best = instance.name, d
        if nearest is not None:
            return nearest, True
        # Size of the class as the map knows it; of a class the map knows no object of, as the detector took it to be
        # (unknown, zero, where it says nothing).
        size = same_class[0].size if same_class else Size(*(detection.size or (0.0, 0.0, 0.0)))
        known = {o.name for o in semantic_map.objects}
        name = next(n for k in itertools.count(1) if (n := f"{detection.object_class.lower()}-seen-{k}") not in known)
        semantic_map.add_object(ObjectInstance(name, (detection.object_class,), size, logo=detection.logo))
        return name, False

    def _where_now(self, name: str) -> Pose | None:
        """Where a known instance stands now as far as the map knows: its last pose, carried by the drawer the visit
        opened where it lies in that drawer's inside (knowledge.insides.carried: seen in it from above before, it
        is the same object when the drawer has brought it out)."""
        pose = self.context.semantic_map.pose_of(name)
        opened: Opening | None = self.read(keys.OPENED)
        if pose is None or opened is None:
            return pose
        return carried(pose, opened.part, opened.value, self.context.semantic_map.contents)


class CheckAttributes(ContextLeaf):
    """Does one of the seen objects fit the description (class and, if wanted, logo)?"""

    def __init__(self, name: str = "Check attributes"):
        super().__init__(name, reads=[keys.SEEN, keys.DESCRIPTION, keys.CANDIDATE],
                         writes=[keys.TARGET, keys.FOUND_IN])

    def update(self) -> Status:
        description: keys.ObjectDescription = self.bb.get(keys.DESCRIPTION)
        candidate: keys.Candidate = self.bb.get(keys.CANDIDATE)
        seen: list[keys.SeenObject] = self.bb.get(keys.SEEN)
        hierarchy = self.context.kb.map.hierarchy  # a mug is a Cup: a query for a class accepts its subclasses
        of_class = [s for s in seen if hierarchy.is_a(s.detection.object_class, description.object_class)]
        fitting = [s for s in of_class if description.logo is None or s.detection.logo == description.logo]
        if not fitting:
            unread = [s for s in of_class if s.detection.logo is None and not s.detection.legible]
            if unread:
                return self.fail(FailureReason.NOT_LEGIBLE, f"saw {len(unread)} {description.object_class} at "
                                 f"{candidate.name} whose logo is legible from no stance the robot reached, wanted "
                                 f"{description.logo}")
            if of_class:
                logos = ", ".join(sorted({s.detection.logo or "no recognised logo" for s in of_class}))
                return self.fail(FailureReason.LOGO_MISMATCH, f"saw {description.object_class} with {logos} at "
                                                  f"{candidate.name}, wanted {description.logo}")
            return self.fail(FailureReason.NOT_DETECTED, f"no {description.object_class} at {candidate.name}")
        target = max(fitting, key=lambda s: (s.detection.logo_score, s.detection.score))
        self.bb.set(keys.TARGET, target)
        self.bb.set(keys.FOUND_IN, candidate.room)
        self.feedback_message = f"{target.name} fits {description}"
        self.context.events.emit("decision", leaf=self.name, decision="found", instance=target.name,
                                 room=candidate.room, candidate=candidate.name,
                                 detection=detection_row(target.detection))
        return Status.SUCCESS
