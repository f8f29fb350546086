"""OWL reasoning with HermiT (through owlready2) where it pays: checking that a map is consistent.

A map that files one individual under two kinds the ontology keeps apart (a room that is also a
refrigerator, a place that is a person) is rejected with the culprits named, and the classes the
reasoner infers from property domains and ranges are reported. HermiT needs Java; without it
ReasonerUnavailable says so in one line. Plain type queries never come here: they run on the
precomputed TypeHierarchy (knowledge.semantic_map), which is fast.
"""
from __future__ import annotations

import logging
import shutil
from dataclasses import dataclass

import owlready2
from owlready2 import OwlReadyInconsistentOntologyError, ThingClass

from knowledge.ontology import DISJOINT_GROUPS
from knowledge.owl_store import OwlStore

log = logging.getLogger(__name__)


class ReasonerUnavailable(RuntimeError):
    """HermiT cannot run (no Java)."""


class InconsistentMap(ValueError):
    """The reasoner found the map contradicting the ontology."""


@dataclass(frozen=True)
class ReasoningReport:
    inferred_types: dict[str, tuple[str, ...]]  # individual -> classes the reasoner added


def java_executable() -> str:
    """The java HermiT will use, or ReasonerUnavailable."""
    java = shutil.which(owlready2.JAVA_EXE)
    if java is None:
        raise ReasonerUnavailable(f"the OWL reasoner HermiT needs Java, and '{owlready2.JAVA_EXE}' is not on PATH "
                                  "(install a JRE, e.g. apt-get install default-jre-headless)")
    return java


def check_consistency(store: OwlStore) -> ReasoningReport:
    """Run HermiT over the store's world; raise InconsistentMap naming the culprits if it fails.

    Inferred class memberships are written into the world (owlready2 does that) and reported.
    """
    java_executable()
    before = {ind.name: set(_classes(ind)) for ind in store.map_onto.individuals()}
    try:
        owlready2.sync_reasoner_hermit(store.world, infer_property_values=False, debug=0)
    except OwlReadyInconsistentOntologyError:
        raise InconsistentMap(f"map {store.map_onto.base_iri} is inconsistent with the ontology: "
                              f"{_culprits(store) or 'no single individual to blame'}") from None
    except FileNotFoundError as error:  # java vanished between the check and the call
        raise ReasonerUnavailable(f"cannot run HermiT: {error}") from None
    inferred = {}
    for ind in store.map_onto.individuals():
        added = set(_classes(ind)) - before.get(ind.name, set())
        if added:
            inferred[ind.name] = tuple(sorted(added))
    log.info("HermiT: %s consistent; %d individual(s) gained types", store.map_onto.base_iri, len(inferred))
    return ReasoningReport(inferred)


def _classes(ind) -> list[str]:
    return [c.name for c in ind.is_a if isinstance(c, ThingClass)]


def _culprits(store: OwlStore) -> str:
    """Individuals asserted under two classes the ontology declares disjoint."""
    hierarchy = store.hierarchy()
    found = []
    for ind in store.map_onto.individuals():
        classes = _classes(ind)
        for group in DISJOINT_GROUPS:
            kinds = sorted({k for k in group if hierarchy.any_is_a(classes, k)})
            if len(kinds) > 1:
                found.append(f"{ind.name} ({' and '.join(kinds)})")
                break
    return ", ".join(found[:5]) + (" ..." if len(found) > 5 else "")
