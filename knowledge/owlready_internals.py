"""Every use of owlready2's internals, in one place: its quadstore's SQL tables and its private methods.

The map store writes hundreds of thousands of triples straight into the quadstore (one executemany per table,
where the attribute API takes seconds per thousand individuals), reads literals of any datatype (SOMA's
`array_double`, which the public API refuses) and files classes a map declares under the project's roots. None
of this is owlready2's public API, so pyproject.toml bounds owlready2 to the release series tested
(SUPPORTED_SERIES), and `missing_internals()` (tests/test_owlready_internals.py) names what a new release changed.
"""
from __future__ import annotations

import sqlite3
from typing import Iterable

import owlready2
from owlready2 import Ontology, World
from owlready2.base import owl_class, owl_imports, owl_named_individual, rdf_type, rdfs_subclassof, to_literal

__all__ = ["SUPPORTED_SERIES", "ObjectTriple", "DataTriple", "missing_internals", "storid", "known_storid", "iri_of", "context_of",
           "insert_triples", "object_pairs", "data_values", "has_object_triple", "has_data_triple",
           "drop_imports_of", "add_subclass", "forget_class", "literal", "owl_class", "owl_named_individual",
           "rdf_type", "rdfs_subclassof"]

SUPPORTED_SERIES = "0.51"  # the owlready2 release series whose internals this module was written against
ObjectTriple = tuple[int, int, int, int]  # (ontology context, subject, predicate, object storid)
DataTriple = tuple[int, int, int, object, object]  # (context, subject, predicate, value, datatype)
# The quadstore tables and columns written and read here (owlready2/triplelite.py).
TABLES = {"objs": ("c", "s", "p", "o"), "datas": ("c", "s", "p", "o", "d")}
PRIVATE_METHODS = {World: ("_abbreviate", "_unabbreviate", "_has_obj_triple_spo", "_has_data_triple_spod"),
                   Ontology: ("_abbreviate", "_add_obj_triple_spo")}


def missing_internals() -> list[str]:
    """What this module relies on and the installed owlready2 lacks (empty where all is as written against)."""
    missing = [f"{cls.__name__}.{name}" for cls, names in PRIVATE_METHODS.items() for name in names
               if not callable(getattr(cls, name, None))]
    world = World()
    try:
        db = world.graph.db
        for table, columns in TABLES.items():
            found = tuple(row[1] for row in db.execute(f"PRAGMA table_info({table})"))
            if found != columns:
                missing.append(f"quadstore table {table}{columns} (found {found or 'no such table'})")
        if not callable(getattr(getattr(world, "_entities", None), "pop", None)):
            missing.append("World._entities (the cache of loaded entities)")
        onto = world.get_ontology("http://example.org/owlready-internals-probe#")
        if not isinstance(getattr(onto.graph, "c", None), int):
            missing.append("Ontology.graph.c (the ontology's quadstore context)")
        if not isinstance(literal(1.5), tuple) or len(literal(1.5)) != 2:
            missing.append("owlready2.base.to_literal returning (value, datatype)")
    finally:
        world.close()
    return missing


def version() -> str:
    return getattr(owlready2, "VERSION", "unknown")


def storid(of: World | Ontology, iri: str) -> int:
    """The quadstore's number for an IRI, created if the quadstore has never seen it."""
    return int(of._abbreviate(iri))


def known_storid(world: World, iri: str) -> int | None:
    """The quadstore's number for an IRI it has seen, else None."""
    return world._abbreviate(iri, False)


def iri_of(world: World, number: int) -> str:
    return world._unabbreviate(number)


def context_of(onto: Ontology) -> int:
    """The quadstore context the ontology's triples are stored under."""
    return onto.graph.c


def literal(value: object) -> tuple[object, object]:
    """A Python value as the quadstore stores it: (value, datatype)."""
    return to_literal(value)


def insert_triples(world: World, objs: Iterable[ObjectTriple], datas: Iterable[DataTriple]) -> None:
    """Write triples straight into the quadstore, one executemany per table (duplicates ignored)."""
    db: sqlite3.Connection = world.graph.db
    db.executemany("INSERT OR IGNORE INTO objs VALUES (?, ?, ?, ?)", objs)
    db.executemany("INSERT OR IGNORE INTO datas VALUES (?, ?, ?, ?, ?)", datas)


def object_pairs(world: World, predicate: int) -> list[tuple[int, int]]:
    """(subject, object) of every triple of an object property, all ontologies of the world at once."""
    return list(world.graph.db.execute("SELECT s, o FROM objs WHERE p=?", (predicate,)))


def data_values(world: World, predicate: int) -> list[tuple[int, object]]:
    """(subject, value) of every triple of a data property, literals of any datatype included."""
    return list(world.graph.db.execute("SELECT s, o FROM datas WHERE p=?", (predicate,)))


def has_object_triple(world: World, s: int | None, p: int, o: int | None = None) -> bool:
    return bool(world._has_obj_triple_spo(s, p, o))


def has_data_triple(world: World, s: int, p: int) -> bool:
    return bool(world._has_data_triple_spod(s, p))


def drop_imports_of(world: World, imported: int) -> None:
    """Remove every owl:imports of the ontology `imported` (a stand-in the loader made)."""
    world.graph.db.execute("DELETE FROM objs WHERE p=? AND o=?", (owl_imports, imported))


def add_subclass(onto: Ontology, cls: int, parent: int) -> None:
    """Declare `cls` an owl:Class under `parent` in `onto`, below the attribute API (no entity is rebuilt)."""
    onto._add_obj_triple_spo(cls, rdf_type, owl_class)
    onto._add_obj_triple_spo(cls, rdfs_subclassof, parent)


def forget_class(world: World, cls: int) -> None:
    """Drop a class from owlready2's entity cache, so that it is rebuilt from the triples when next used."""
    world._entities.pop(cls, None)
