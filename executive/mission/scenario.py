"""Mission scenarios: a YAML file -> a Scenario, then resolved against the map into what the runner needs.

Keys (`?` = optional; paths are relative to the scenario file; yaw in degrees):
    name?               label in reports (default: the file's stem)
    map?                building YAML or KnowRob OWL (default: the project's building)
    commonsense?        OMICS RDF or CSV of (object, room) tuples (default: the project's table)
    experience_db?      SQLite experience store (default: experience.sqlite in the run's output directory,
                        seeded from the commonsense table and kept across runs into that directory)
    task:               {object: a term or concept ("Cup", "mug"), owner?: a Person (Owns(owner, object)),
                         logo?: a perceptual attribute given directly}
    start:              {place: a Place} or {floor, x, y, yaw?}
    deliver?:           {place?: a Place | floor, x, y, yaw?  (default: the start pose),
                         on?: furniture to put the object on (default: what the start place faces),
                         at?: [dx, dy] from that furniture's centre (default: wherever on its top is free
                              and nearest to where the robot stands, within the arm's reach)}
    world_objects:      list of {name, class, logo?, yaw?, on: furniture, at?: [dx, dy]},
                        {name, class, logo?, yaw?, in: a container's inside ("<door or drawer>-inside"),
                         shelf?: its shelf (0, the floor, by default), at?: [dx, dy] from the shelf's middle} or
                        {name, class, logo?, yaw?, position: [x, y, z]}  (the simulator's truth)
    remove_instances?:  names of known instances the map forgets, or `all` (every known instance of the
                        task's class)
    map_objects?        the map's known objects are in the world too, where the map last saw them (default
                        false: the world holds `world_objects` alone); a world object standing where the map
                        saw one is that one (moved or replaced), a removed instance is not there. The
                        interactive mode's world (`serve`), so that what its list offers is there to find
    strategy?           try-in-order (default), known-instances or commonsense
    greedy?             re-rank after each unsuccessful visit (default false)
    search_insides?     commonsense searches the containers' insides too, opening each door or drawer and
                        closing it again (default false: the tops alone, as before containers opened)
    order?              the commonsense strategy's visiting order, a belief-based planner of
                        knowledge/search_strategies.py: paper-eu (default: the paper's EU ranking),
                        greedy-eu (= paper-eu with greedy), nearest, most-probable or optimal (minimum
                        expected travel cost); planned over the places to search from the robot's pose
                        with the evaluation's belief and costs (knowledge/evaluation.py::plan_visits);
                        or oracle: first the places facing the furniture the sought world object is on
                        (reads the simulator's truth: the lower bound for `eval --sim`)
    max_base_moves?     base moves toward an unreachable object before giving up the grasp (default 2)
    time?               when the mission starts on its clock: seconds since the epoch, or an ISO 8601 date and
                        time (UTC unless it names a zone); its perception events, sightings, misses and beliefs
                        about known objects are stamped by that clock (start + simulated time). Default: the
                        wall clock when the run starts
    budgets?:           {max_ticks?: 20000, max_sim_time?: 3600 (s)}
Every error names the file and line: `scenarios/x.yaml:12: unknown furniture 'tabel' (known: ...)`.
Nothing impossible reaches the simulator: a key given twice, a number that is not finite, a start or
delivery pose outside every room of its floor or where the robot's footprint hits furniture or a wall, an
`at` offset off the furniture's top, and a `position` that rests on no furniture top are all refused. A map's
place where the robot's footprint hits furniture (eng2's table-spot-60 lies inside the x-leg desk) is used as
near as the base fits, in its room, with one warning (`FreeFloor.check`); refused only where nothing near fits.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from executive.errors import InputError
from executive.contract.robot import PlanarPose, Surface
from executive.contract.world_spec import WorldObject
from knowledge.building_geometry import level_geometry, room_rect
from knowledge.commonsense import CommonsenseFormatError
from knowledge.experience import ExperienceStoreError
from knowledge.insides import inside_holding
from knowledge.input_text import (LineList, LineMap, NotUtf8Error, YamlSyntaxError, finite_number, load_yaml,
                                   read_utf8)
from knowledge.map_errors import MapError
from knowledge.model import Furniture, ObjectInstance, Place, Pose, Room, Shelf, Size
from knowledge.occupancy_grid import OccupancyGrid
from knowledge.persistence import moment
from knowledge.places import with_protrusions
from knowledge.predicates import KnowledgeBase
from knowledge.relations import boxes_overlap, in_room, point_in_box, supporting_furniture
from knowledge.robot_profile import PR2
from knowledge.semantic_map import SemanticMap, UnknownTermError
from trees.blackboard_keys import Delivery, Task
from trees.mission import MissionSpec
from trees.queries import DEFAULT_ORDER, ORDER_NAMES
from trees.strategies import DEFAULT_STRATEGY, STRATEGIES


LOG = logging.getLogger(__name__)


class ScenarioError(ValueError):
    """A scenario that cannot be used; the message starts with `file:line:`."""

    def __init__(self, path: Path, line: int | None, message: str):
        super().__init__(f"{path}:{line}: {message}" if line is not None else f"{path}: {message}")
        self.path, self.line = path, line


_TOP_KEYS = {"name", "map", "commonsense", "experience_db", "task", "start", "deliver", "world_objects",
             "remove_instances", "strategy", "greedy", "order", "max_base_moves", "budgets", "search_insides",
             "time", "map_objects"}


@dataclass(frozen=True)
class Budgets:
    max_ticks: int = 20000
    max_sim_time: float = 3600.0


@dataclass(frozen=True)
class Scenario:
    """A parsed scenario file; references to the map are resolved by `resolve`."""

    path: Path
    name: str
    map_path: Path | None
    commonsense_path: Path | None
    experience_db: Path | None
    task: Task
    strategy: str
    greedy: bool
    max_base_moves: int
    budgets: Budgets
    raw: LineMap  # the parsed document, with line numbers, for resolution errors
    order: str = DEFAULT_ORDER
    search_insides: bool = False
    time: float | None = None  # the mission's start on its clock (s since the epoch); None: the wall clock's
    map_objects: bool = False  # the map's known objects are in the world too (`with_map_objects`)

    def error(self, message: str, node: Any = None, key: str | None = None) -> ScenarioError:
        """An error at `node[key]`'s line (or `node`'s, or the file's)."""
        line = None
        if isinstance(node, LineMap):
            line = node.lines.get(key, node.line) if key is not None else node.line
        elif isinstance(node, LineList):
            line = node.line
        return ScenarioError(self.path, line, message)


@dataclass(frozen=True)
class MissionSetup:
    """A scenario resolved against its knowledge base: what the runner and the trees need."""

    scenario: Scenario
    kb: KnowledgeBase
    start: PlanarPose
    delivery: Delivery
    world_objects: tuple[WorldObject, ...]
    removed_instances: tuple[str, ...]
    truth_places: tuple[str, ...] = ()  # places facing the furniture a world object of the task's class is on
    transit: str | None = None  # how the robot's simulation runs its drives and rides (executive/drake/settings.py)

    def mission_spec(self, strategy: str | None = None, greedy: bool | None = None,
                     order: str | None = None, first: str | None = None) -> MissionSpec:
        """The mission; `first`: a place or known instance to search before the strategy's order (the
        interactive mode's picked location), which must be one of the map's (InputError otherwise)."""
        if first is not None:
            check_location(self.kb.map, first)
        return MissionSpec(self.scenario.task, self.delivery, strategy or self.scenario.strategy,
                           self.scenario.greedy if greedy is None else greedy, self.scenario.max_base_moves,
                           order=order or self.scenario.order, truth_places=self.truth_places, first=first,
                           insides=self.scenario.search_insides)

    def opens_containers(self) -> bool:
        """Whether the mission's robot may open a door or drawer: where an inside it can open (one with a place to
        open it from) is searched (`search_insides`), holds one of the world's objects (seen there, through a gap or
        an open top, the visit opens its part: trees.containers.CheckNotShutIn) or, as the knowledge base has it,
        a known instance of the task's class (trees.queries looks for one stored in a container in there). Else the
        world is built with every part fixed closed (executive.drake.world.build_world), which each simulated step
        would otherwise pay for."""
        insides = [inside for inside in self.kb.map.insides if inside.places]
        if not insides:
            return False
        if self.scenario.search_insides:
            return True
        poses = [Pose(*obj.position) for obj in self.world_objects]
        poses += [pose for entity in self.kb.instances_of(self.scenario.task.object_class)
                  if (pose := self.kb.located_at(entity.name)) is not None]
        return any(inside_holding(pose, insides) is not None for pose in poses)


def mission_start(scenario: Scenario, kb: KnowledgeBase) -> float:
    """When a mission of `scenario` starts on its clock: the scenario's `time`, else the wall clock, but never
    before the latest record of the knowledge (a simulated mission runs ahead of the wall clock; the next one
    must not start in its past, or its sightings would come before the misses that came before them)."""
    if scenario.time is not None:
        return scenario.time
    return max(time.time(), kb.latest_record() or 0.0)


def with_places(scenario: Scenario, start: str | None = None, deliver: str | None = None) -> Scenario:
    """The scenario with the robot starting at place `start` and delivering at place `deliver` (to the furniture
    that place faces) instead of its own, where given: the interactive mode's choice. Resolved (and refused, as
    the scenario's own would be) by `resolve`; an error points at the scenario's `start` or `deliver` line."""
    raw = LineMap(scenario.raw)
    raw.line, raw.lines = scenario.raw.line, dict(scenario.raw.lines)
    for key, place in (("start", start), ("deliver", deliver)):
        if place is not None:
            line = raw.lines.get(key, raw.line)
            node = LineMap({"place": place})
            node.line, node.lines = line, {"place": line}
            raw[key] = node
            raw.lines.setdefault(key, line)
    return replace(scenario, raw=raw)


def check_location(semantic_map: SemanticMap, name: str) -> None:
    """A location to search: one of the map's places or known object instances; InputError naming it if not."""
    if not any(e.name == name for e in (*semantic_map.places, *semantic_map.objects)):
        known = [e.name for e in (*semantic_map.places, *semantic_map.objects)]
        raise InputError(f"location to search first: {UnknownTermError('location', name, known)}")


def load_scenario(path: Path | str) -> Scenario:
    """Parse and check a scenario file (syntax, keys, types); raises ScenarioError naming file and line."""
    path = Path(path)
    try:
        text = read_utf8(path)
    except OSError as error:
        raise ScenarioError(path, None, f"cannot read the scenario ({error.strerror})") from None
    except NotUtf8Error as error:
        raise ScenarioError(path, error.line, str(error)) from None
    try:
        doc = load_yaml(text)
    except YamlSyntaxError as error:
        raise ScenarioError(path, error.line, str(error)) from None
    if not isinstance(doc, LineMap):
        raise ScenarioError(path, None, "a scenario is a mapping of keys (task, start, world_objects, ...)")
    for key in doc:
        if key not in _TOP_KEYS:
            raise ScenarioError(path, doc.lines[key], f"unknown key '{key}' (known: {', '.join(sorted(_TOP_KEYS))})")
    here = path.resolve().parent

    def file_key(key: str) -> Path | None:
        value = doc.get(key)
        if value is None:
            return None
        if not isinstance(value, str):
            raise ScenarioError(path, doc.lines[key], f"'{key}' must be a file path")
        return (here / value).resolve()

    task_node = _require_map(path, doc, "task")
    for key in task_node:
        if key not in ("object", "owner", "logo"):
            raise ScenarioError(path, task_node.lines[key], f"unknown task key '{key}' (known: logo, object, owner)")
    task = Task(_require_str(path, task_node, "object"), _optional_str(path, task_node, "owner"),
                _optional_str(path, task_node, "logo"))
    strategy = _optional_str(path, doc, "strategy") or DEFAULT_STRATEGY
    if strategy not in STRATEGIES:
        raise ScenarioError(path, doc.lines["strategy"],
                            f"unknown strategy '{strategy}' (known: {', '.join(STRATEGIES)})")
    greedy = doc.get("greedy", False)
    if not isinstance(greedy, bool):
        raise ScenarioError(path, doc.lines["greedy"], "'greedy' must be true or false")
    search_insides = doc.get("search_insides", False)
    if not isinstance(search_insides, bool):
        raise ScenarioError(path, doc.lines["search_insides"], "'search_insides' must be true or false")
    order = _optional_str(path, doc, "order") or DEFAULT_ORDER
    if order not in ORDER_NAMES:
        raise ScenarioError(path, doc.lines["order"], f"unknown order '{order}' (known: {', '.join(ORDER_NAMES)})")
    max_base_moves = _number(path, doc, "max_base_moves", 2, integer=True)
    map_objects = doc.get("map_objects", False)
    if not isinstance(map_objects, bool):
        raise ScenarioError(path, doc.lines["map_objects"], "'map_objects' must be true or false")
    budgets_node = doc.get("budgets", LineMap())
    if not isinstance(budgets_node, LineMap):
        raise ScenarioError(path, doc.lines["budgets"], "'budgets' must be a mapping (max_ticks, max_sim_time)")
    defaults = Budgets()
    budgets = Budgets(int(_number(path, budgets_node, "max_ticks", defaults.max_ticks, integer=True)),
                      float(_number(path, budgets_node, "max_sim_time", defaults.max_sim_time)))
    _require_map(path, doc, "start")
    if not isinstance(doc.get("world_objects"), LineList):
        raise ScenarioError(path, doc.lines.get("world_objects", doc.line), "'world_objects' must be a list")
    return Scenario(path, _optional_str(path, doc, "name") or path.stem, file_key("map"), file_key("commonsense"),
                    file_key("experience_db"), task, strategy, greedy, int(max_base_moves), budgets, doc, order,
                    search_insides, _start_time(path, doc), map_objects)


def _start_time(path: Path, doc: LineMap) -> float | None:
    """The `time` key: seconds since the epoch, or an ISO 8601 date and time (UTC unless it names a zone)."""
    if doc.get("time") is None:
        return None
    try:
        return moment(doc["time"])
    except ValueError as error:
        raise ScenarioError(path, doc.lines["time"], f"'time': {error}") from None


def open_knowledge(scenario: Scenario) -> KnowledgeBase:
    """The scenario's map and commonsense (with the map's OWL store), errors located at the key that names
    the file. The experience store is opened separately (`open_experience`), once the run is known to be valid."""
    try:
        return KnowledgeBase.load(scenario.map_path, scenario.commonsense_path, with_owl_store=True)
    except (ValueError, OSError, UnknownTermError) as error:
        key = "map" if isinstance(error, MapError) else \
            "commonsense" if isinstance(error, (CommonsenseFormatError, FileNotFoundError)) else None
        raise scenario.error(f"cannot load the knowledge ({error})", scenario.raw,
                             key if key in scenario.raw else None) from None


def open_experience(scenario: Scenario, kb: KnowledgeBase, default_path: Path) -> None:
    """Add the experience store to the knowledge base: the scenario's `experience_db`, else `default_path`.
    An unusable store is a ScenarioError at the `experience_db` line (or naming the default path)."""
    try:
        kb.open_experience(scenario.experience_db or default_path)
    except ExperienceStoreError as error:
        if scenario.experience_db is None:
            raise ScenarioError(default_path, None, f"cannot use the run's experience store ({error})") from None
        raise scenario.error(f"cannot use the experience store ({error})", scenario.raw, "experience_db") from None


def resolve(scenario: Scenario, kb: KnowledgeBase, fetch: Task | None = None) -> MissionSetup:
    """Resolve names against the map (the task's terms, places, furniture) and apply instance removals.

    `fetch`: another object to fetch in the scenario's world (the interactive mode's request); the world, the
    start, the delivery and the map's removed instances stay the scenario's (`remove_instances: all` is of the
    scenario's own class). A term that names no concept is InputError."""
    doc, semantic_map = scenario.raw, kb.map
    task_node = doc["task"]
    try:
        concept = kb.concept(scenario.task.object_class)
    except UnknownTermError as error:
        raise scenario.error(str(error), task_node, "object") from None
    task = Task(concept, scenario.task.owner, scenario.task.logo)
    if task.owner is not None and task.owner not in {p.name for p in semantic_map.people}:
        raise scenario.error(f"unknown owner '{task.owner}' (known: {', '.join(p.name for p in semantic_map.people)})",
                             task_node, "owner")
    scenario = replace(scenario, task=task)
    floors = FreeFloor(semantic_map)
    start, start_place = _pose_or_place(scenario, semantic_map, doc["start"], doc, "start")
    start = floors.check(scenario, start, doc["start"], "start", start_place)
    delivery = _delivery(scenario, semantic_map, start, start_place, floors)
    world = tuple(_world_object(scenario, semantic_map, node, line)
                  for node, line in zip(doc["world_objects"], doc["world_objects"].lines))
    names = [o.name for o in world]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise scenario.error(f"world object names must be unique: {', '.join(duplicates)}", doc, "world_objects")
    removed = _remove_instances(scenario, kb)
    if scenario.map_objects:
        world = with_map_objects(world, kb)
    if fetch is not None:
        try:
            scenario = replace(scenario, task=replace(fetch, object_class=kb.concept(fetch.object_class)))
        except UnknownTermError as error:
            raise InputError(f"object to fetch: {error}") from None
    return MissionSetup(scenario, kb, start, delivery, world, removed, _truth_places(scenario, semantic_map))


def with_map_objects(world: tuple[WorldObject, ...], kb: KnowledgeBase) -> tuple[WorldObject, ...]:
    """`world` and the map's known objects where the map last saw them (`located_at`), of the classes the
    simulation models. A world object whose bottom lies within a known object's box stands where the map saw
    that one (two objects cannot share the spot): the world object is the truth there, the known one is not
    added (it was moved or replaced). Names the world already uses are the world's."""
    from executive.drake.object_classes import CLASSES  # the simulation's classes (no Drake needed to list them)

    added = []
    names = {o.name for o in world}
    for instance in kb.map.objects:
        pose = kb.located_at(instance.name)
        modelled = next((t for t in instance.types if t in CLASSES), None)
        if pose is None or modelled is None or instance.name in names:
            continue
        bottom = pose.z - instance.size.height / 2
        if any(point_in_box(o.position[0], o.position[1], pose, instance.size)
               and abs(o.position[2] - bottom) < instance.size.height for o in world):
            continue
        added.append(WorldObject(instance.name, modelled, (pose.x, pose.y, bottom), pose.yaw, instance.logo))
    return world + tuple(added)


def _truth_places(scenario: Scenario, semantic_map: SemanticMap) -> tuple[str, ...]:
    """The places facing furniture that a world object of the task's class stands `on`, and the insides it is `in`:
    where the oracle
    order (the simulation check's lower bound) looks first. Only that order reads the simulator's truth."""
    hierarchy, wanted = semantic_map.hierarchy, scenario.task.object_class
    sought = [node for node in scenario.raw["world_objects"]
              if isinstance(node, LineMap) and isinstance(node.get("class"), str)
              and (node["class"] == wanted or hierarchy.is_a(node["class"], wanted))]
    furniture = {node["on"] for node in sought if isinstance(node.get("on"), str)}
    insides = tuple(node["in"] for node in sought if isinstance(node.get("in"), str))  # an inside is its own site
    return tuple(p.name for p in semantic_map.places if p.in_front_of in furniture) + insides


def _require_map(path: Path, node: LineMap, key: str) -> LineMap:
    value = node.get(key)
    if not isinstance(value, LineMap):
        raise ScenarioError(path, node.lines.get(key, node.line), f"'{key}' must be a mapping")
    return value


def _require_str(path: Path, node: LineMap, key: str) -> str:
    value = node.get(key)
    if not isinstance(value, str) or not value:
        raise ScenarioError(path, node.lines.get(key, node.line), f"'{key}' must be a non-empty string")
    return value


def _optional_str(path: Path, node: LineMap, key: str) -> str | None:
    return _require_str(path, node, key) if node.get(key) is not None else None


def _number(path: Path, node: LineMap, key: str, default: float, integer: bool = False) -> float:
    value = node.get(key, default)
    kinds = (int,) if integer else (int, float)
    if not isinstance(value, kinds) or finite_number(value) is None or value < 0:
        what = "a non-negative integer" if integer else "a non-negative number"
        raise ScenarioError(path, node.lines.get(key, node.line), f"'{key}' must be {what}")
    return value


def _floats(scenario: Scenario, node: LineMap, key: str, count: int) -> tuple[float, ...]:
    value = node.get(key)
    if not isinstance(value, list) or len(value) != count or \
            not all(finite_number(v) is not None for v in value):
        raise scenario.error(f"'{key}' must be a list of {count} finite numbers", node, key)
    return tuple(float(v) for v in value)


def _entity(scenario: Scenario, semantic_map: SemanticMap, node: LineMap, key: str, kind: type, label: str) -> Any:
    name = _require_str(scenario.path, node, key)
    candidates = semantic_map.places if kind is Place else semantic_map.furniture
    entity = next((e for e in candidates if e.name == name), None)  # a door is no furniture to put things on
    if entity is None:
        raise scenario.error(str(UnknownTermError(label, name, [e.name for e in candidates])), node, key)
    return entity


def _pose_or_place(scenario: Scenario, semantic_map: SemanticMap, node: Any, parent: LineMap,
                   key: str) -> tuple[PlanarPose, Place | None]:
    if not isinstance(node, LineMap):
        raise scenario.error(f"'{key}' must be a mapping ({{place: ...}} or {{floor, x, y, yaw}})", parent, key)
    if "place" in node:
        place: Place = _entity(scenario, semantic_map, node, "place", Place, "place")
        floor = semantic_map.level(place.level).floor_number
        return PlanarPose(floor, place.pose.x, place.pose.y, place.pose.yaw), place
    for required in ("floor", "x", "y"):
        if required not in node:
            raise scenario.error(f"'{key}' needs 'place', or 'floor', 'x' and 'y'", parent, key)
    floor = int(_number(scenario.path, node, "floor", 0, integer=True))
    try:
        semantic_map.level_by_floor(floor)
    except UnknownTermError as error:
        raise scenario.error(str(error), node, "floor") from None
    x, y = (_signed(scenario, node, k) for k in ("x", "y"))
    yaw = math.radians(_signed(scenario, node, "yaw")) if "yaw" in node else 0.0
    return PlanarPose(floor, x, y, yaw), None


def _signed(scenario: Scenario, node: LineMap, key: str) -> float:
    value = node.get(key)
    number = finite_number(value)
    if number is None:
        raise scenario.error(f"'{key}' must be a finite number", node, key)
    return number


class FreeFloor:
    """Where the robot can stand on each floor: inside a room, its footprint (knowledge/robot_profile.py) clear
    of furniture and walls, and connected to the free space of the level's occupancy grid (the navigation
    starts from a blocked cell within its snap radius of free space, as at the places the building loader
    makes, which stand in the grid's inflation zone). Built once per floor."""

    def __init__(self, semantic_map: SemanticMap):
        self.map = semantic_map
        self._levels: dict[str, tuple[OccupancyGrid, list[tuple[Pose, Size]]]] = {}

    def _level(self, name: str) -> tuple[OccupancyGrid, list[tuple[Pose, Size]]]:
        if name not in self._levels:
            walls = [wall.footprint() for wall in level_geometry(self.map, name).walls]
            self._levels[name] = (OccupancyGrid.from_map(self.map, name),
                                  [(Pose(*rect.centre, 0.0), Size(*rect.size, 0.0)) for rect in walls])
        return self._levels[name]

    def problem(self, pose: PlanarPose) -> str | None:
        """Why the robot cannot stand at `pose`, or None if it can."""
        level = self.map.level_by_floor(pose.floor)
        if in_room(Pose(pose.x, pose.y, level.pose.z), level.name, self.map.rooms) is None:
            return f"is in no room of {level.name}"
        furniture = [f for f in with_protrusions(self.map.furniture) if f.level == level.name]
        inside = next((f for f in furniture if point_in_box(pose.x, pose.y, f.pose, f.size)), None)
        if inside is not None:
            return f"stands inside furniture {inside.name}"
        body = (Pose(pose.x, pose.y, level.pose.z, pose.yaw), Size(PR2.footprint.length, PR2.footprint.width, 0.0))
        hit = next((f for f in furniture if boxes_overlap(*body, f.pose, f.size)), None)
        if hit is not None:
            return f"puts the robot's footprint on furniture {hit.name}"
        grid, walls = self._level(level.name)
        if any(boxes_overlap(*body, *wall) for wall in walls):
            return "puts the robot's footprint across a wall"
        if not grid.reachable((pose.x, pose.y), (pose.x, pose.y)):
            return "has no free floor around it for the robot to move"
        return None

    def check(self, scenario: Scenario, pose: PlanarPose, node: LineMap, what: str,
              place: Place | None = None) -> PlanarPose:
        """The pose the robot stands at for `pose`: `pose` itself, or, for a map's `place` where the robot cannot
        stand (eng2's table-spot-60 lies inside the x-leg desk), the nearest pose in the place's room where its base
        fits, at the place's heading if it fits so (the occupancy grid's `nearest_free`: where the search's path
        costs stand for such a place), with one warning. A ScenarioError at the pose's line where there is none,
        or where a pose the scenario gives itself is one the robot cannot stand at."""
        problem = self.problem(pose)
        if problem is None:
            return pose
        where = f"{what} ({pose.x:g}, {pose.y:g}) on floor {pose.floor} {problem}"
        key = "place" if "place" in node else "x"
        if place is None:
            raise scenario.error(where, node, key)
        stand = self._nearest_standing(pose, place)
        if stand is None:
            raise scenario.error(f"{where}, and no pose in {place.room or 'its room'} lets the robot stand near it",
                                 node, key)
        LOG.warning("%s:%s: %s (place %s): the robot stands at (%.2f, %.2f, %.0f°) instead, %.2f m away, the "
                    "nearest in %s where its base fits", scenario.path, node.lines.get(key, node.line), where,
                    place.name, stand.x, stand.y, math.degrees(stand.yaw),
                    math.hypot(stand.x - pose.x, stand.y - pose.y), place.room)
        return stand

    def _nearest_standing(self, pose: PlanarPose, place: Place) -> PlanarPose | None:
        """The nearest pose in the place's room where the robot stands: at the place's heading where it fits so,
        else at the free heading nearest it."""
        room = self.map.entity(place.room) if place.room is not None else None
        if not isinstance(room, Room):
            return None
        grid, _ = self._level(place.level)
        region = room_rect(room)
        for yaw in (pose.yaw, None):
            xy = grid.nearest_free((pose.x, pose.y), region, yaw)
            if xy is None:
                continue
            heading = pose.yaw if yaw is not None else min(
                (k * grid.heading_step for k in range(grid.headings) if grid.is_free(xy, k * grid.heading_step)),
                key=lambda h: abs(math.remainder(h - pose.yaw, math.tau)))
            stand = PlanarPose(pose.floor, xy[0], xy[1], heading)
            if self.problem(stand) is None:
                return stand
        return None


def _top_of(scenario: Scenario, furniture: Furniture, node: LineMap) -> tuple[float, float, float]:
    """The point on the furniture's top that `node`'s `at: [dx, dy]` names (offset from its centre in the
    furniture's own frame; default the centre); an offset off the top is a ScenarioError at its line."""
    dx, dy = _floats(scenario, node, "at", 2) if "at" in node else (0.0, 0.0)
    if abs(dx) > furniture.size.depth / 2 or abs(dy) > furniture.size.width / 2:
        raise scenario.error(f"'at' [{dx:g}, {dy:g}] is off the top of {furniture.name} "
                             f"({furniture.size.depth:g} x {furniture.size.width:g} m, offsets within "
                             f"±{furniture.size.depth / 2:g}, ±{furniture.size.width / 2:g})", node, "at")
    c, s = math.cos(furniture.pose.yaw), math.sin(furniture.pose.yaw)
    return (furniture.pose.x + c * dx - s * dy, furniture.pose.y + s * dx + c * dy,
            furniture.pose.z + furniture.size.height / 2)


def _shelf(scenario: Scenario, semantic_map: SemanticMap, node: LineMap) -> Shelf:
    """The shelf `node`'s `in: <inside>` and `shelf?: k` name; a ScenarioError at its line if there is none."""
    name = _require_str(scenario.path, node, "in")
    inside = next((i for i in semantic_map.insides if i.name == name), None)
    if inside is None:
        raise scenario.error(str(UnknownTermError("inside", name, [i.name for i in semantic_map.insides])), node, "in")
    index = int(_number(scenario.path, node, "shelf", 0, integer=True))
    if not 0 <= index < len(inside.shelves):
        raise scenario.error(f"{name} has shelves 0 to {len(inside.shelves) - 1}, not {index}", node, "shelf")
    return inside.shelves[index]


def _on_shelf(scenario: Scenario, shelf: Shelf, node: LineMap) -> tuple[float, float, float]:
    """The point on the shelf that `at: [dx, dy]` names (from its middle, in its frame; default the middle)."""
    dx, dy = _floats(scenario, node, "at", 2) if "at" in node else (0.0, 0.0)
    if abs(dx) > shelf.size.depth / 2 or abs(dy) > shelf.size.width / 2:
        raise scenario.error(f"'at' [{dx:g}, {dy:g}] is off the shelf ({shelf.size.depth:g} x {shelf.size.width:g} m, "
                             f"offsets within ±{shelf.size.depth / 2:g}, ±{shelf.size.width / 2:g})", node, "at")
    c, s = math.cos(shelf.pose.yaw), math.sin(shelf.pose.yaw)
    return (shelf.pose.x + c * dx - s * dy, shelf.pose.y + s * dx + c * dy, shelf.pose.z)


def _delivery(scenario: Scenario, semantic_map: SemanticMap, start: PlanarPose, start_place: Place | None,
              floors: FreeFloor) -> Delivery:
    doc = scenario.raw
    node = doc.get("deliver", LineMap())
    if not isinstance(node, LineMap):
        raise scenario.error("'deliver' must be a mapping", doc, "deliver")
    stand, place = start, start_place
    if "place" in node or "floor" in node:
        stand, place = _pose_or_place(scenario, semantic_map, node, doc, "deliver")
        stand = floors.check(scenario, stand, node, "delivery pose", place)
    if "on" in node:
        furniture = _entity(scenario, semantic_map, node, "on", Furniture, "furniture")
    elif place is not None and place.in_front_of is not None:
        furniture = semantic_map.entity(place.in_front_of)
    else:
        raise scenario.error("say where to put the object down ('deliver: {on: <furniture>}'): the delivery "
                             "pose faces no furniture", doc, "deliver" if "deliver" in doc else "start")
    at = _top_of(scenario, furniture, node) if "at" in node else None
    return Delivery(stand, Surface.from_furniture(furniture), at)


def _world_object(scenario: Scenario, semantic_map: SemanticMap, node: Any, line: int) -> WorldObject:
    if not isinstance(node, LineMap):
        raise ScenarioError(scenario.path, line, "a world object is a mapping {name, class, on | position, ...}")
    for key in node:
        if key not in ("name", "class", "logo", "yaw", "on", "in", "shelf", "at", "position"):
            raise scenario.error(f"unknown world object key '{key}' (known: at, class, in, logo, name, on, position, "
                                 f"shelf, yaw)", node, key)
    name, object_class = (_require_str(scenario.path, node, k) for k in ("name", "class"))
    if not semantic_map.hierarchy.knows(object_class):
        raise scenario.error(f"unknown class '{object_class}'", node, "class")
    from executive.drake.object_classes import CLASSES  # the simulation's classes (no Drake needed to list them)

    if object_class not in CLASSES:
        raise scenario.error(f"class '{object_class}' has no model in the simulation (modelled: {', '.join(CLASSES)})",
                             node, "class")
    yaw = math.radians(_signed(scenario, node, "yaw")) if "yaw" in node else 0.0
    if "on" in node:
        furniture = _entity(scenario, semantic_map, node, "on", Furniture, "furniture")
        position = _top_of(scenario, furniture, node)
        yaw += furniture.pose.yaw
    elif "in" in node:
        shelf = _shelf(scenario, semantic_map, node)
        position = _on_shelf(scenario, shelf, node)
        yaw += shelf.pose.yaw
    elif "position" in node:
        if "at" in node:
            raise scenario.error("'at' goes with 'on: <furniture>', not with 'position'", node, "at")
        position = _floats(scenario, node, "position", 3)
        x, y, z = position
        if supporting_furniture(Pose(x, y, z), Size(0.0, 0.0, 0.0), semantic_map.furniture) is None:
            below = [f for f in semantic_map.furniture if point_in_box(x, y, f.pose, f.size)]
            hint = ", ".join(f"{f.name} (top at z {f.pose.z + f.size.height / 2:.3f})" for f in below[:3])
            raise scenario.error(f"world object '{name}' at ({x:g}, {y:g}, {z:g}) rests on no furniture top "
                                 f"(objects stand on a support surface; " +
                                 (f"under it: {hint})" if hint else "no furniture under it)"), node, "position")
    else:
        raise scenario.error(f"world object '{name}' needs 'on: <furniture>', 'in: <inside>' or 'position: [x, y, z]'",
                             node)
    return WorldObject(name, object_class, position, yaw, _optional_str(scenario.path, node, "logo"))


def _remove_instances(scenario: Scenario, kb: KnowledgeBase) -> tuple[str, ...]:
    doc = scenario.raw
    value = doc.get("remove_instances")
    if value is None:
        return ()
    semantic_map = kb.map
    if value == "all":
        names = [e.name for e in semantic_map.instances_of(scenario.task.object_class) if isinstance(e, ObjectInstance)]
    elif isinstance(value, LineList) and all(isinstance(v, str) for v in value):
        names = list(value)
    else:
        raise scenario.error("'remove_instances' must be a list of instance names or 'all'", doc, "remove_instances")
    for i, name in enumerate(names):
        try:
            semantic_map.remove_object(name)
        except UnknownTermError as error:
            line = value.lines[i] if isinstance(value, LineList) else doc.lines["remove_instances"]
            raise ScenarioError(scenario.path, line, str(error)) from None
    return tuple(names)
