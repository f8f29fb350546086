"""Import KnowRob-style semantic maps (OWL, RDF/XML) as they are: eng2.owl.in, KnowRob's kitchens, SOMA-era
and URDF-generated maps, one importer for all.

The file is parsed into an OwlStore that already holds the project ontology (`load_knowrob_store`: KnowRob's
vocabulary under either of its IRIs; an import of knowrob.owl, whether `package://`, `file://` or eng2's
`&local_path;` with its build-time `@OWL_PATH_PREFIX@`, is the ontology the store holds; any other import is a
warning naming its line; nothing is fetched). Classes the map uses that the project does not define are filed
under one of its classes. Then the individuals are read back as MapContents (owl_store: the conventions in
knowledge.knowrob_conventions, what moves in knowledge.articulation, levels and rooms, made where the map has
none, in knowledge.map_layout), and every warning is logged once.

What the data says about eng2 (and so about KnowRob's conventions): depthOfObject runs along x and
widthOfObject along y, both turned by the pose's yaw (room 73b2's 50-odd `room73b2-*` pieces and its
places fall inside its box only that way round); a level is posed at the centre of its 3 m box
(z 1.47, 11.5, 21.48, 31.48 for floors at about 0, 10, 20, 30), so Level.pose.z = z - height / 2;
1 mm ConstructionArtifacts named after rooms are floor plates and are not furniture.

What KnowRob maps leave implicit is inferred on import (`complete_map`), the same for every map, and the
places and elevator links are written into the store, so `map --owl` exports them:
- Tops from what lies inside: a piece's box bounds it with whatever stands above its working surface
  (eng2's sink unit is 0.98 m high with its tap; the cups and the kettle stand in it at 0.84 m). Where
  the map perceives objects inside a piece that is not a closed container (Box-Container, Drawer),
  resting above its bottom, the piece's top is taken to be where the highest of them rests.
- Call panels: a map's panel is a thin plate on a wall (thinner than THIN_ARTIFACT, at most
  PANEL_MAX_SIZE across), at a height the arm reaches, facing away from a shaft within one car's size of
  it on the same level (an elevator's inside panel faces into the car); the nearest such plate is that
  elevator's call panel. An elevator without one gets the default beside its doors
  (knowledge.building_geometry.ShaftEntrance.call_panel).
- Car entrances (`Elevator.entrance`): the side of the shaft a Door individual of the map lies on, else
  the side facing the call panel the map gives (as knowledge.building_geometry decides); the doors of a
  shaft open on the same side on every level unless the map says otherwise.
- Doors of the bare closed containers (a refrigerator, a cupboard, ... the map gives no door or drawer: eng2's):
  knowledge.articulation.bare_container_doors, before the places and the insides, which treat them as the map's own.
- Places where the map has none, and for pieces holding the map's objects: knowledge.places.
"""
from __future__ import annotations

import io
import logging
import math
import re
import sys
import xml.parsers.expat
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Iterator

from owlready2 import OwlReadyError

from knowledge import owlready_internals as owl
from knowledge.articulation import bare_container_doors
from knowledge.building_geometry import DOOR_SNAP, elevator_rect, shaft_entrance
from knowledge.map_errors import MapError
from knowledge.model import Elevator, Furniture, MapContents, Place, Pose, Size
from knowledge.import_notes import ImportNotes
from knowledge.ontology import CLOSED_CONTAINERS, KNOWROB_IRI, KNOWROB_LATER_IRI, file_unknown_classes
from knowledge.owl_store import THIN_ARTIFACT, OwlStore
from knowledge.insides import container_insides
from knowledge.places import generated_places
from knowledge.relations import SUPPORT_BELOW, containing_furniture
from knowledge.robot_profile import PR2
from knowledge.semantic_map import TypeHierarchy

log = logging.getLogger(__name__)

_LINE = re.compile(r"line (\d+)")
_OWL = "http://www.w3.org/2002/07/owl#"
_RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
# The ontologies the store holds, by file name: the project's, which carries KnowRob's knowrob.owl IRIs
HELD_ONTOLOGIES = frozenset({"knowrob.owl"})
PANEL_MAX_SIZE = 0.5  # m: a call panel's largest extent (eng2's is 0.10 x 0.24 m), not a notice board


@dataclass(frozen=True)
class Import:
    """One `owl:imports` of a map, with its line."""

    iri: str
    line: int

    @property
    def held(self) -> bool:
        """Whether the store already holds it: KnowRob's knowrob.owl wherever a map says it lies (a ROS
        `package://`, a `file://` path, its IRI in either release)."""
        return self.iri.rstrip("#/").rsplit("/", 1)[-1] in HELD_ONTOLOGIES


_POSITION = re.compile(r"line \d+, column \d+")


@contextmanager
def _parser_errors_kept(kept: list[BaseException]) -> Iterator[None]:
    """owlready2's RDF/XML parser prints its error's traceback through sys.excepthook before it raises its own
    error: for the stretch of a load, what it would print is kept (and logged at debug level) instead."""
    printing = sys.excepthook

    def keep(kind: type[BaseException], error: BaseException, trace: Any) -> None:
        kept.append(error)
        log.debug("the OWL parser met %s", error, exc_info=(kind, error, trace))

    sys.excepthook = keep
    try:
        yield
    finally:
        sys.excepthook = printing


def _scan(path: Path, data: bytes) -> list[Import]:
    """The map's imports; malformed XML is rejected with its line before owlready2's parser thread prints a
    traceback."""
    parser = xml.parsers.expat.ParserCreate(namespace_separator=" ")
    parser.UseForeignDTD(False)
    imports: list[Import] = []

    def start(tag: str, attributes: dict[str, str]) -> None:
        if tag == f"{_OWL} imports" and f"{_RDF} resource" in attributes:
            imports.append(Import(attributes[f"{_RDF} resource"], parser.CurrentLineNumber))

    parser.StartElementHandler = start
    try:
        parser.Parse(data, True)
    except xml.parsers.expat.ExpatError as error:
        raise MapError(path, f"malformed XML: {xml.parsers.expat.ErrorString(error.code)}", error.lineno) from None
    return imports


def load_knowrob_store(path: Path | str, notes: ImportNotes | None = None) -> OwlStore:
    """Parse a KnowRob map file into a fresh store (ontology + the map's individuals).

    KnowRob's vocabulary is read under either of its IRIs (ias.cs.tum.edu until 2014, knowrob.org since): the
    later is read as the earlier, the project's, before parsing (no line moves, so errors name the lines of the
    file). Nothing is fetched: an import of knowrob.owl is the ontology the store holds, any other import is a
    warning naming its line (the map's terms from it are read as the map uses them). Classes the map uses that
    the project does not define are filed under one of its classes (ontology.file_unknown_classes).
    """
    path = Path(path)
    notes = notes if notes is not None else ImportNotes()
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise MapError(path, "no such map file") from None
    except OSError as error:
        raise MapError(path, f"cannot read map file ({error})") from None
    imports = _scan(path, data)
    data = data.replace(KNOWROB_LATER_IRI.encode(), KNOWROB_IRI.encode())
    store = OwlStore.empty()
    stand_ins = {}
    for imported in imports:
        stand_in = store.world.get_ontology(imported.iri)  # loaded already: owlready2 fetches nothing for it
        stand_in.loaded = True
        stand_ins[imported.iri] = stand_in
        if not imported.held:
            notes.warn(f"owl:imports {imported.iri} is no ontology the store holds (only knowrob.owl is); nothing "
                       "is fetched, the map's terms from it are read as the map uses them", line=imported.line)
    parser_errors: list[BaseException] = []
    try:
        with _parser_errors_kept(parser_errors):
            store.map_onto = store.world.get_ontology(f"file://{path.resolve()}").load(
                fileobj=io.BytesIO(data), reload=True)
    except (OwlReadyError, SyntaxError, ValueError) as error:
        message = str(error).strip().splitlines()[-1] if str(error).strip() else type(error).__name__
        match = _LINE.search(message) or _LINE.search(str(error))
        if parser_errors:  # owlready2's parser reports its own error as a tuple; what it met is its cause
            cause = parser_errors[-1]
            while cause.__cause__ is not None:
                cause = cause.__cause__
            where = _POSITION.search(message)
            message = f"{cause}" + (f" (at {where.group(0)})" if where else "")
        raise MapError(path, f"malformed OWL/RDF: {message}", int(match.group(1)) if match else None) from None
    # the export imports the ontology it holds, and nothing it does not (owlready2 may not have seen an import:
    # eng2's ontology is `jsk_map.owl#` while its base is `jsk_map.owl`)
    for stand_in in stand_ins.values():
        owl.drop_imports_of(store.world, stand_in.storid)
        if stand_in in store.map_onto.imported_ontologies:
            store.map_onto.imported_ontologies.remove(stand_in)
        stand_in.destroy()
    if any(imported.held for imported in imports):
        store.map_onto.imported_ontologies.append(store.kb)
    for filed in file_unknown_classes(store.map_onto):
        if filed.how == "name":
            log.debug("%s: class %s read as the project's %s", path, filed.iri, filed.under)
        else:
            notes.warn(f"classes not in the project ontology, filed by {filed.how}", f"{filed.name} under {filed.under}")
    return store


def load_knowrob_map(path: Path | str, room_type: str | None = None) -> tuple[MapContents, OwlStore]:
    """MapContents of a KnowRob map file, completed (`complete_map`), and the store holding its individuals
    with what was inferred. `room_type` names the type of the room made for a map that has none
    (knowledge.map_layout). Each distinct warning is logged once, and kept in `MapContents.warnings`."""
    notes = ImportNotes()
    store = load_knowrob_store(path, notes)
    try:
        contents = store.contents(room_type=room_type, notes=notes)
    except MapError as error:
        if error.path is not None:
            raise
        raise MapError(path, str(error)) from None
    inferred = complete_map(contents, store.hierarchy(), notes, made_doors=not store.written_from_a_building())
    store.add_inferred(inferred.places, inferred.entrances, inferred.panels,
                       [e for e in (*contents.levels, *contents.rooms) if e.name in contents.inferred],
                       contents.furniture)
    contents.inferred.update({place.name: f"generated in front of {place.in_front_of}" for place in inferred.places})
    log.info("%s: %d place(s) generated, %d call panel(s) linked, %d car entrance(s) placed", path,
             len(inferred.places), len(inferred.panels), len(inferred.entrances))
    contents.warnings = notes.lines(path)
    for line in contents.warnings:
        log.warning("%s", line)
    return contents, store


@dataclass(frozen=True)
class Inferred:
    """What `complete_map` added to a map: for the store of record."""

    places: list[Place]
    entrances: list[Elevator]  # elevators whose entrance was inferred
    panels: dict[str, str]  # elevator name -> the map's individual that is its call panel


def complete_map(contents: MapContents, hierarchy: TypeHierarchy, notes: ImportNotes | None = None,
                 made_doors: bool = True) -> Inferred:
    """Infer what the map leaves implicit (the module docstring), in place; `notes` gathers the warnings.
    `made_doors`: give the bare closed containers their doors (not for a map this project wrote from a building
    YAML, whose author gave each piece its doors or none)."""
    contents.furniture[:] = tops_from_contents(contents, hierarchy)
    if made_doors:
        bare_container_doors(contents, hierarchy, notes if notes is not None else ImportNotes())
    panels = link_call_panels(contents)
    before = {e.name for e in contents.elevators if e.entrance is not None}
    contents.elevators[:] = with_entrances(contents)
    places = generated_places(contents, hierarchy)
    contents.places.extend(places)
    contents.insides.extend(container_insides(contents, hierarchy))
    return Inferred(places, [e for e in contents.elevators if e.entrance is not None and e.name not in before], panels)


def tops_from_contents(contents: MapContents, hierarchy: TypeHierarchy) -> list[Furniture]:
    """The furniture with each open piece's top lowered to where the highest object inside it rests."""
    latest: dict[str, Pose] = {}
    for event in sorted(contents.events, key=lambda e: e.time):
        latest[event.object_name] = event.pose
    rests: dict[str, float] = {}  # piece -> the highest bottom of an object inside it
    for instance in contents.objects:
        pose = latest.get(instance.name)
        holder = containing_furniture(pose, contents.furniture) if pose is not None else None
        if holder is None or any(hierarchy.any_is_a(holder.types, c) for c in CLOSED_CONTAINERS):
            continue
        bottom = pose.z - instance.size.height / 2
        if bottom > holder.pose.z - holder.size.height / 2 + SUPPORT_BELOW:  # not standing on the floor under it
            rests[holder.name] = max(rests.get(holder.name, bottom), bottom)
    pieces = []
    for piece in contents.furniture:
        if piece.name in rests:
            low = piece.pose.z - piece.size.height / 2
            height = rests[piece.name] - low
            log.info("furniture %s: top at %.3f m, where the objects inside it rest (its box reaches %.3f m)",
                     piece.name, rests[piece.name], low + piece.size.height)
            piece = replace(piece, pose=replace(piece.pose, z=low + height / 2),
                            size=Size(piece.size.depth, piece.size.width, height))
        pieces.append(piece)
    return pieces


def link_call_panels(contents: MapContents) -> dict[str, str]:
    """Give each elevator without a call panel the map's plate that is one (the module docstring); the
    plates become panels, no longer furniture. Returns elevator name -> panel individual."""
    floor_z = {level.name: level.pose.z for level in contents.levels}
    arm = PR2.arm
    lowest, highest = arm.shoulder_height - arm.reach, arm.shoulder_height + arm.torso_travel[1] + arm.reach
    panels: dict[str, str] = {}
    elevators = []
    for elevator in contents.elevators:
        if elevator.panel is None:
            shaft = elevator_rect(elevator)
            cx, cy = shaft.centre
            lobby = max(shaft.size)
            best: tuple[float, Furniture] | None = None
            for piece in contents.furniture:
                normal = _plate_normal(piece)
                facing = math.cos(normal) * (piece.pose.x - cx) + math.sin(normal) * (piece.pose.y - cy)
                if piece.level != elevator.level or piece.name in panels.values() or \
                        min(piece.size.depth, piece.size.width) >= THIN_ARTIFACT or \
                        max(piece.size.depth, piece.size.width, piece.size.height) > PANEL_MAX_SIZE or \
                        not lowest <= piece.pose.z - floor_z[piece.level] <= highest:
                    continue
                distance = math.hypot(max(shaft.x_min - piece.pose.x, 0.0, piece.pose.x - shaft.x_max),
                                      max(shaft.y_min - piece.pose.y, 0.0, piece.pose.y - shaft.y_max))
                if facing > 0 and distance <= lobby and (best is None or distance < best[0]):
                    best = (distance, piece)
            if best is not None:
                piece = best[1]
                panels[elevator.name] = piece.name
                elevator = replace(elevator, panel=replace(piece.pose, yaw=_plate_normal(piece)))
        elevators.append(elevator)
    contents.elevators[:] = elevators
    contents.furniture[:] = [p for p in contents.furniture if p.name not in panels.values()]
    return panels


def _plate_normal(piece: Furniture) -> float:
    """The direction a thin plate faces: along its thin axis, the pose's x axis when that is its depth."""
    return math.remainder(piece.pose.yaw + (0.0 if piece.size.depth <= piece.size.width else math.pi / 2), math.tau)


def with_entrances(contents: MapContents) -> list[Elevator]:
    """The elevators with the car's entrance where the map shows it (the module docstring)."""
    sides: dict[str, tuple[float, float]] = {}  # elevator name -> the outward normal of its entrance's side
    for elevator in contents.elevators:
        shaft = elevator_rect(elevator)
        door = next((d for d in contents.doors if d.level == elevator.level
                     and shaft.contains(d.pose.x, d.pose.y, DOOR_SNAP)
                     and not shaft.contains(d.pose.x, d.pose.y, -DOOR_SNAP)), None)
        if elevator.entrance is not None or door is not None or elevator.panel is not None:
            hint = elevator if door is None else replace(elevator, entrance=door.pose)
            sides[elevator.name] = shaft_entrance(hint).outward
    by_shaft = {e.shaft: sides[e.name] for e in contents.elevators if e.name in sides}
    elevators = []
    for elevator in contents.elevators:
        outward = sides.get(elevator.name, by_shaft.get(elevator.shaft))
        if elevator.entrance is None and outward is not None:
            shaft = elevator_rect(elevator)
            beyond = max(shaft.size)  # this far out from the centre, the point lies beyond that side's middle
            toward = Pose(shaft.centre[0] + outward[0] * beyond, shaft.centre[1] + outward[1] * beyond)
            entrance = shaft_entrance(replace(elevator, entrance=toward))
            elevator = replace(elevator, entrance=Pose(entrance.doorway.x, entrance.doorway.y, elevator.pose.z,
                                                       entrance.heading_out))
        elevators.append(elevator)
    return elevators
