"""Import KnowRob-style semantic maps (OWL, RDF/XML) such as eng2.owl.in, as they are.

The file is parsed into an OwlStore that already holds the project ontology. KnowRob maps import
`knowrob.owl` through a DOCTYPE entity (`&local_path;`, a build-time `@OWL_PATH_PREFIX@` placeholder
in eng2.owl.in); the entity is pointed at KnowRob's own IRI, which the store already holds, so
nothing is fetched and line numbers stay as in the file. Classes the map uses that the project does
not define are filed under a sensible root with a warning. Then the individuals are read back as
MapContents (owl_store), with inRoom/inLevel computed where the map does not assert them.

What the data says about eng2 (and so about KnowRob's conventions): depthOfObject runs along x and
widthOfObject along y, both turned by the pose's yaw (room 73b2's 50-odd `room73b2-*` pieces and its
places fall inside its box only that way round); a level is posed at the centre of its 3 m box
(z 1.47, 11.5, 21.48, 31.48 for floors at about 0, 10, 20, 30), so Level.pose.z = z - height / 2;
1 mm ConstructionArtifacts named after rooms are floor plates and are not furniture.
"""
from __future__ import annotations

import io
import logging
import re
import xml.parsers.expat
from pathlib import Path

from owlready2 import OwlReadyError

from knowledge.map_errors import MapError
from knowledge.model import MapContents
from knowledge.ontology import KNOWROB_IRI, file_unknown_classes
from knowledge.owl_store import OwlStore

log = logging.getLogger(__name__)

_KNOWROB_BASE = KNOWROB_IRI.rsplit("/", 1)[0] + "/"  # http://ias.cs.tum.edu/kb/
_LOCAL_PATH = re.compile(rb'(<!ENTITY\s+local_path\s+")[^"]*(")')
_PLACEHOLDER = re.compile(rb"file://@[A-Z_]+@/owl/")
_LINE = re.compile(r"line (\d+)")


def _rewrite_imports(data: bytes) -> bytes:
    """Point the knowrob.owl import at the ontology the store already holds."""
    data = _LOCAL_PATH.sub(rb"\g<1>" + _KNOWROB_BASE.encode() + rb"\g<2>", data)
    return _PLACEHOLDER.sub(_KNOWROB_BASE.encode(), data)


def _check_well_formed(path: Path, data: bytes) -> None:
    """Reject malformed XML with its line before owlready2's parser thread prints a traceback."""
    parser = xml.parsers.expat.ParserCreate()
    parser.UseForeignDTD(False)
    try:
        parser.Parse(data, True)
    except xml.parsers.expat.ExpatError as error:
        raise MapError(path, f"malformed XML: {xml.parsers.expat.ErrorString(error.code)}", error.lineno) from None


def load_knowrob_store(path: Path | str) -> OwlStore:
    """Parse a KnowRob map file into a fresh store (ontology + the map's individuals)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise MapError(path, "no such map file") from None
    except OSError as error:
        raise MapError(path, f"cannot read map file ({error})") from None
    data = _rewrite_imports(data)
    _check_well_formed(path, data)
    store = OwlStore.empty()
    try:
        store.map_onto = store.world.get_ontology(f"file://{path.resolve()}").load(
            fileobj=io.BytesIO(data), reload=True)
    except (OwlReadyError, SyntaxError, ValueError) as error:
        message = str(error).strip().splitlines()[-1] if str(error).strip() else type(error).__name__
        match = _LINE.search(message) or _LINE.search(str(error))
        raise MapError(path, f"malformed OWL/RDF: {message}", int(match.group(1)) if match else None) from None
    filed = file_unknown_classes(store.map_onto)
    if filed:
        log.warning("%s: %d class(es) unknown to the project ontology: %s", path, len(filed), ", ".join(filed))
    return store


def load_knowrob_map(path: Path | str) -> tuple[MapContents, OwlStore]:
    """MapContents of a KnowRob map file, and the store holding its individuals."""
    store = load_knowrob_store(path)
    try:
        contents = store.contents()
    except MapError as error:
        if error.path is not None:
            raise
        raise MapError(path, str(error)) from None
    if not contents.levels:
        raise MapError(path, "the map has no LevelOfAConstruction individual with a floorNumber")
    return contents, store
