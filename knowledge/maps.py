"""One entry point for semantic maps: `load_map(path)` for YAML buildings and KnowRob OWL maps alike."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

from knowledge.building_yaml import load_building
from knowledge.knowrob_import import load_knowrob_map
from knowledge.map_errors import MapError
from knowledge.owl_store import OwlStore, project_hierarchy
from knowledge.semantic_map import SemanticMap

YAML_SUFFIXES = (".yaml", ".yml")
OWL_SUFFIXES = (".owl", ".owl.in", ".rdf", ".xml")

__all__ = ["MapError", "load_map", "load_map_with_store", "default_building_path"]


def default_building_path() -> Path:
    """The project's own building, Kestrel Hall."""
    return Path(str(resources.files("knowledge") / "data" / "default_building.yaml"))


def _kind(path: Path) -> str:
    name = path.name.lower()
    if name.endswith(YAML_SUFFIXES):
        return "yaml"
    if name.endswith(OWL_SUFFIXES):
        return "owl"
    raise MapError(path, f"unknown map format (expected one of {', '.join(YAML_SUFFIXES + OWL_SUFFIXES)})")


def load_map(path: Path | str | None = None) -> SemanticMap:
    """The semantic map in `path` (None: the default building). Raises MapError naming file and line."""
    path = Path(path) if path is not None else default_building_path()
    if _kind(path) == "yaml":
        return SemanticMap(load_building(path, project_hierarchy()), project_hierarchy())
    contents, store = load_knowrob_map(path)
    semantic_map = SemanticMap(contents, store.hierarchy())
    store.attach(semantic_map)
    return semantic_map


def load_map_with_store(path: Path | str | None = None) -> tuple[SemanticMap, OwlStore]:
    """The map and its OWL store of record, kept in step with every new observation."""
    path = Path(path) if path is not None else default_building_path()
    if _kind(path) == "yaml":
        contents = load_building(path, project_hierarchy())
        store = OwlStore.from_contents(contents)
        semantic_map = SemanticMap(contents, store.hierarchy())
    else:
        contents, store = load_knowrob_map(path)
        semantic_map = SemanticMap(contents, store.hierarchy())
    store.attach(semantic_map)
    return semantic_map, store
