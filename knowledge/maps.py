"""One entry point for semantic maps: `load_map(path)` for YAML buildings and KnowRob OWL maps alike."""
from __future__ import annotations

from pathlib import Path

from knowledge.building_yaml import load_building
from knowledge.knowrob_import import load_knowrob_map
from knowledge.map_errors import MapError
from knowledge.map_layout import check_room_type, unused_room_type
from knowledge.owl_store import OwlStore, project_hierarchy
from knowledge.package_data import shipped_path
from knowledge.semantic_map import SemanticMap

YAML_SUFFIXES = (".yaml", ".yml")
OWL_SUFFIXES = (".owl", ".owl.in", ".rdf", ".xml")

__all__ = ["MapError", "load_map", "load_map_with_store", "default_building_path"]


def default_building_path() -> Path:
    """The project's own building, Kestrel Hall."""
    return shipped_path("knowledge", "data", "default_building.yaml")


def _kind(path: Path) -> str:
    name = path.name.lower()
    if name.endswith(YAML_SUFFIXES):
        return "yaml"
    if name.endswith(OWL_SUFFIXES):
        return "owl"
    raise MapError(path, f"unknown map format (expected one of {', '.join(YAML_SUFFIXES + OWL_SUFFIXES)})")


def load_map(path: Path | str | None = None, room_type: str | None = None) -> SemanticMap:
    """The semantic map in `path` (None: the default building). Raises MapError naming file and line.

    `room_type` names the type of the room made for a KnowRob map without rooms (knowledge.map_layout)."""
    return _load(path, room_type, with_store=False)[0]


def load_map_with_store(path: Path | str | None = None, room_type: str | None = None) -> tuple[SemanticMap, OwlStore]:
    """The map and its OWL store of record, kept in step with every new observation."""
    semantic_map, store = _load(path, room_type, with_store=True)
    assert store is not None
    return semantic_map, store


def _load(path: Path | str | None, room_type: str | None, with_store: bool) -> tuple[SemanticMap, OwlStore | None]:
    """A building YAML is written into a store only when one is asked for; a KnowRob map is read from one."""
    path = Path(path) if path is not None else default_building_path()
    if _kind(path) == "yaml":
        contents = load_building(path, project_hierarchy())
        if room_type is not None:
            check_room_type(room_type, project_hierarchy())
            raise MapError(path, unused_room_type(room_type, contents.rooms))
        store = OwlStore.from_contents(contents) if with_store else None
        semantic_map = SemanticMap(contents, project_hierarchy() if store is None else store.hierarchy())
    else:
        contents, store = load_knowrob_map(path, room_type)
        semantic_map = SemanticMap(contents, store.hierarchy())
    if store is not None:
        store.attach(semantic_map)
    return semantic_map, store
