"""Commonsense knowledge about object locations: (object class, location) tuples and the Lidstone model.

Pcs(x|ρ) = (C(x, ρ) + λ) / (C(ρ) + λ·n) (Kunze et al. 2012, eq. 1), with C counting tuples, n the number
of object classes and λ = 0.5 (Jeffrey-Perks) by default. Tuples come from KnowRob's export of the OMICS
`locations` table (RDF, in either the 2011 ias.cs.tum.edu or the 2014 knowrob.org namespace; both are
read as the bare concept names, which the two releases share) or from a CSV with the header
`object_class,location[,count]` (or, as before, `object_class,room_type[,count]`), like the project's own
table in knowledge/data/commonsense_locations.csv.

A tuple's location is a room type or a kind of furniture or container (`split_levels`, by the ontology): a
known class below the furniture roots (a Cupboard, a Refrigerator, a Table-PieceOfFurniture) is furniture, any
other a room type, as every location was before. The two levels are two models: room tuples make P(x|ρ)
(the paper's, Table I), furniture tuples P(x|κ) (knowledge.location_model's furniture level); a tuple of one
level says nothing about the other (a cup in a Kitchen says nothing of which piece in it, a cup in a Cupboard
nothing of which room). KnowRob's OMICS exports (2011: 448 tuples, 2014: 460) name room types alone as
locations (Kitchen, OfficeRoom, Hallway, RestaurantSpace, Classroom, LockerRoom, ConferenceRoom,
AuditoriumRoom, Laboratory; 2014 also HospitalRoom): the furniture they name (Refrigerator, Sink,
CookingRange, FileCabinet-PieceOfFurniture, Table-PieceOfFurniture, Cupboard, Dishwasher) is there only as
something found in a room, so they are all room tuples. A file without furniture tuples (those exports, the
project's room table) takes the furniture level from the project's own furniture table,
knowledge/data/commonsense_furniture.csv (`load_levels`); one with furniture tuples of its own, those alone.
"""
from __future__ import annotations

import csv
import io
import logging
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Mapping
from xml.parsers import expat

import numpy as np

from knowledge.input_text import NotUtf8Error, read_utf8
from knowledge.ontology import FURNITURE_ROOTS, ROOM_ROOT
from knowledge.package_data import shipped_path
from knowledge.semantic_map import TypeHierarchy

log = logging.getLogger(__name__)

DEFAULT_TABLE = shipped_path("knowledge", "data", "commonsense_locations.csv")
DEFAULT_FURNITURE_TABLE = shipped_path("knowledge", "data", "commonsense_furniture.csv")
DEFAULT_LAMBDA = 0.5

_RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
_KNOWROB_NAMESPACES = ("http://ias.cs.tum.edu/kb/knowrob.owl#", "http://knowrob.org/kb/knowrob.owl#")
_RDF_SUFFIXES = {".rdf", ".owl", ".xml"}


class CommonsenseFormatError(ValueError):
    """A tuple file that cannot be read; the message names the file and, where known, the line."""

    def __init__(self, path: Path, reason: str, line: int | None = None):
        where = f"{path}:{line}" if line is not None else str(path)
        super().__init__(f"{where}: {reason}")
        self.path, self.line = path, line


@dataclass(frozen=True)
class LocationTuple:
    """One observation that objects of `object_class` are found in rooms of `room_type`, or in or on pieces of
    that kind of furniture (`split_levels`)."""

    object_class: str
    room_type: str


def is_furniture_kind(location: str, hierarchy: TypeHierarchy) -> bool:
    """Whether a tuple's location is a kind of furniture or container (the module docstring), not a room type."""
    return hierarchy.knows(location) and not hierarchy.is_a(location, ROOM_ROOT) and \
        any(hierarchy.is_a(location, root) for root in FURNITURE_ROOTS)


def split_levels(tuples: Iterable[LocationTuple],
                 hierarchy: TypeHierarchy) -> tuple[list[LocationTuple], list[LocationTuple]]:
    """(room tuples, furniture tuples): the two levels of a tuple file (the module docstring)."""
    rooms: list[LocationTuple] = []
    furniture: list[LocationTuple] = []
    for item in tuples:
        (furniture if is_furniture_kind(item.room_type, hierarchy) else rooms).append(item)
    return rooms, furniture


def load_levels(path: Path | str | None,
                hierarchy: TypeHierarchy) -> tuple[list[LocationTuple], list[LocationTuple]]:
    """(room tuples, furniture tuples) of a tuple file (None: the project's room table); a file with no furniture
    tuples takes the project's furniture table's (the module docstring)."""
    rooms, furniture = split_levels(load_tuples(path), hierarchy)
    if not rooms:
        raise CommonsenseFormatError(Path(path) if path is not None else DEFAULT_TABLE,
                                     "no (object, room type) tuples found: every location is a kind of furniture")
    if not furniture:
        own_rooms, furniture = split_levels(load_tuples(DEFAULT_FURNITURE_TABLE), hierarchy)
        if own_rooms:
            raise CommonsenseFormatError(DEFAULT_FURNITURE_TABLE, f"'{own_rooms[0].room_type}' is not a kind of "
                                                                  "furniture or container the ontology knows")
    return rooms, furniture


def load_tuples(path: Path | str | None = None) -> list[LocationTuple]:
    """Read tuples from an OMICS RDF export or a CSV (by suffix); None reads the project's own table."""
    path = Path(path) if path is not None else DEFAULT_TABLE
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such commonsense file")
    tuples = _read_rdf(path) if path.suffix.lower() in _RDF_SUFFIXES else _read_csv(path)
    if not tuples:
        raise CommonsenseFormatError(path, "no (object, room) tuples found")
    log.debug("read %d location tuples from %s", len(tuples), path)
    return tuples


def _concept(uri: str, path: Path, line: int) -> str:
    for namespace in _KNOWROB_NAMESPACES:
        if uri.startswith(namespace) and len(uri) > len(namespace):
            return uri[len(namespace):]
    raise CommonsenseFormatError(path, f"'{uri}' is not a KnowRob concept", line)


def _read_rdf(path: Path) -> list[LocationTuple]:
    """Stream the rdf:Description rows, keeping the line each starts on for error messages."""
    parser = expat.ParserCreate(namespace_separator="")
    tuples: list[LocationTuple] = []
    row: dict[str, str] = {}
    row_line = 0

    def start(tag: str, attrs: dict[str, str]) -> None:
        nonlocal row, row_line
        line = parser.CurrentLineNumber
        if tag == f"{_RDF}Description":
            row, row_line = {}, line
            return
        local = next((tag[len(ns):] for ns in _KNOWROB_NAMESPACES if tag.startswith(ns)), None)
        if local in ("subject", "object"):
            resource = attrs.get(f"{_RDF}resource")
            if resource is None:
                raise CommonsenseFormatError(path, f"<{local}> without rdf:resource", line)
            row[local] = _concept(resource, path, line)
        elif tag == f"{_RDF}type":
            row["type"] = attrs.get(f"{_RDF}resource", "")

    def end(tag: str) -> None:
        if tag != f"{_RDF}Description" or not row.get("type", "").endswith("#OmicsLocations"):
            return
        missing = [key for key in ("subject", "object") if key not in row]
        if missing:
            raise CommonsenseFormatError(path, f"OmicsLocations row without {' or '.join(missing)}", row_line)
        tuples.append(LocationTuple(row["subject"], row["object"]))

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        with path.open("rb") as stream:
            parser.ParseFile(stream)
    except expat.ExpatError as error:
        raise CommonsenseFormatError(path, f"malformed XML: {expat.errors.messages[error.code]}",
                                     error.lineno) from None
    return tuples


def _read_csv(path: Path) -> list[LocationTuple]:
    """Rows after the header `object_class,location[,count]` (`room_type` for `location` as before); blank lines and
    `#` comments are skipped."""
    tuples: list[LocationTuple] = []
    header: list[str] | None = None
    try:
        text = read_utf8(path)
    except NotUtf8Error as error:
        raise CommonsenseFormatError(path, str(error), error.line) from None
    for number, line in enumerate(io.StringIO(text, newline=""), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        fields = [value.strip() for value in next(csv.reader([line]))]
        if header is None:
            if fields[:2] not in (["object_class", "room_type"], ["object_class", "location"]) or \
                    fields[2:] not in ([], ["count"]):
                raise CommonsenseFormatError(path, f"header must be 'object_class,location[,count]', "
                                                   f"got '{line.strip()}'", number)
            header = fields
            continue
        if len(fields) != len(header) or not all(fields):
            raise CommonsenseFormatError(path, f"expected {len(header)} non-empty fields, got '{line.strip()}'",
                                         number)
        count = int(fields[2]) if len(fields) == 3 and fields[2].isdigit() else (1 if len(fields) == 2 else 0)
        if count < 1:
            raise CommonsenseFormatError(path, f"count '{fields[2]}' is not a positive integer", number)
        tuples.extend([LocationTuple(fields[0], fields[1])] * count)
    return tuples


@dataclass
class LidstoneModel:
    """P(x|ρ) from tuple counts with Lidstone smoothing; arrays indexed by object class and room type."""

    counts: Mapping[tuple[str, str], int]
    lam: float = DEFAULT_LAMBDA
    object_classes: list[str] = field(init=False)
    room_types: list[str] = field(init=False)
    _object_index: dict[str, int] = field(init=False, repr=False)
    _matrix: np.ndarray = field(init=False, repr=False)  # C(x, ρ), shape (objects, rooms)
    _room_totals: np.ndarray = field(init=False, repr=False)  # C(ρ)

    def __post_init__(self) -> None:
        if self.lam <= 0:
            raise ValueError(f"Lidstone λ must be positive, got {self.lam}")
        self.object_classes = sorted({x for x, _ in self.counts})
        self.room_types = sorted({rho for _, rho in self.counts})
        self._object_index = {x: i for i, x in enumerate(self.object_classes)}
        room_index = {rho: j for j, rho in enumerate(self.room_types)}
        self._matrix = np.zeros((len(self.object_classes), len(self.room_types)))
        for (x, rho), count in self.counts.items():
            self._matrix[self._object_index[x], room_index[rho]] += count
        self._room_totals = self._matrix.sum(axis=0)

    @classmethod
    def from_tuples(cls, tuples: Iterable[LocationTuple], lam: float = DEFAULT_LAMBDA) -> "LidstoneModel":
        return cls(Counter((t.object_class, t.room_type) for t in tuples), lam)

    @property
    def revision(self) -> int:
        """Never changes: a fixed table (the experience store bumps its own)."""
        return 0

    def lidstone(self) -> "LidstoneModel":
        return self

    def knows(self, object_class: str) -> bool:
        return object_class in self._object_index

    def room_totals(self) -> np.ndarray:
        """C(ρ) per room type, in `room_types` order."""
        return self._room_totals.copy()

    def likelihoods(self, object_class: str) -> np.ndarray:
        """P(x|ρ) for every room type; an object class without tuples gets the smoothed λ/(C(ρ)+λn)."""
        index = self._object_index.get(object_class)
        counts = self._matrix[index] if index is not None else np.zeros(len(self.room_types))
        n = len(self.object_classes)
        return (counts + self.lam) / (self._room_totals + self.lam * n)

    def likelihood(self, object_class: str, room_type: str) -> float:
        """Pcs(x|ρ) for one pair; 0 for a room type the tuples never mention."""
        if room_type not in self.room_types:
            return 0.0
        return float(self.likelihoods(object_class)[self.room_types.index(room_type)])
