"""Small KnowRob-style OWL maps written for tests, one convention at a time (the public maps in ../shared/data are
the real thing; these isolate one rule each and run without them)."""
from __future__ import annotations

import math
from pathlib import Path

IAS = "http://ias.cs.tum.edu/kb/knowrob.owl#"
KNOWROB_ORG = "http://knowrob.org/kb/knowrob.owl#"

_HEADER = """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
    <!ENTITY knowrob "{knowrob}" >
    <!ENTITY map "http://example.org/test-map.owl#" >
    <!ENTITY SOMA "http://www.ease-crc.org/ont/SOMA.owl#" >
    <!ENTITY dul "http://www.ontologydesignpatterns.org/ont/dul/DUL.owl#" >
    <!ENTITY urdf "http://knowrob.org/kb/urdf.owl#" >
    <!ENTITY srdl2-comp "http://knowrob.org/kb/srdl2-comp.owl#" >
    <!ENTITY xsd "http://www.w3.org/2001/XMLSchema#" >
]>
<rdf:RDF xmlns="http://example.org/test-map.owl#" xml:base="http://example.org/test-map.owl"
     xmlns:owl="http://www.w3.org/2002/07/owl#" xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
     xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#" xmlns:knowrob="{knowrob}"
     xmlns:SOMA="http://www.ease-crc.org/ont/SOMA.owl#" xmlns:dul="http://www.ontologydesignpatterns.org/ont/dul/DUL.owl#"
     xmlns:urdf="http://knowrob.org/kb/urdf.owl#" xmlns:srdl2-comp="http://knowrob.org/kb/srdl2-comp.owl#">
  <owl:Ontology rdf:about="http://example.org/test-map.owl">{imports}</owl:Ontology>
"""


def owl_map(*individuals: str, knowrob: str = IAS, imports: tuple[str, ...] = ()) -> str:
    """A whole map file: the header (KnowRob's vocabulary under `knowrob`), then the individuals."""
    lines = "".join(f'\n    <owl:imports rdf:resource="{iri}"/>' for iri in imports)
    return _HEADER.format(knowrob=knowrob, imports=lines) + "".join(individuals) + "</rdf:RDF>\n"


def write(path: Path, *individuals: str, **options: object) -> Path:
    path.write_text(owl_map(*individuals, **options))  # type: ignore[arg-type]
    return path


def thing(name: str, cls: str, size: tuple[float, float, float] | None = None, *relations: str,
          about: str = "&map;") -> str:
    """A named individual of `cls` (`&knowrob;Cupboard`), with KnowRob's box size and relation lines."""
    box = "" if size is None else "".join(
        f'<knowrob:{prop} rdf:datatype="&xsd;float">{value}</knowrob:{prop}>'
        for prop, value in zip(("depthOfObject", "widthOfObject", "heightOfObject"), size))
    return (f'  <owl:NamedIndividual rdf:about="{about}{name}"><rdf:type rdf:resource="{cls}"/>{box}'
            f'{"".join(relations)}</owl:NamedIndividual>\n')


def link(prop: str, target: str, about: str = "&map;") -> str:
    return f'<{prop} rdf:resource="{about}{target}"/>'


def perceived(name: str, x: float, y: float, z: float, yaw: float = 0.0, about: str = "&map;",
              rotation: tuple[tuple[float, ...], ...] | None = None) -> str:
    """A SemanticMapPerception of `name` at a RotationMatrix3D (turned by `yaw` about z, or by `rotation`)."""
    c, s = math.cos(yaw), math.sin(yaw)
    r = rotation or ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))
    cells = "".join(f'<knowrob:m{i}{j} rdf:datatype="&xsd;float">{value}</knowrob:m{i}{j}>'
                    for i, row in enumerate((*(list(r[i]) + [(x, y, z)[i]] for i in range(3)), [0, 0, 0, 1]))
                    for j, value in enumerate(row))
    return (f'  <owl:NamedIndividual rdf:about="&map;matrix-{name}"><rdf:type rdf:resource="&knowrob;RotationMatrix3D"/>'
            f'{cells}</owl:NamedIndividual>\n'
            f'  <owl:NamedIndividual rdf:about="&map;event-{name}"><rdf:type rdf:resource="&knowrob;SemanticMapPerception"/>'
            f'<knowrob:objectActedOn rdf:resource="{about}{name}"/><knowrob:eventOccursAt rdf:resource="&map;matrix-{name}"/>'
            f'<knowrob:startTime rdf:resource="&map;timepoint_1300000000"/></owl:NamedIndividual>\n')


def placed(name: str, cls: str, size: tuple[float, float, float] | None, x: float, y: float, z: float,
           yaw: float = 0.0, *relations: str) -> str:
    return thing(name, cls, size, *relations) + perceived(name, x, y, z, yaw)


def level(name: str, floor: int, x: float, y: float, z: float, size: tuple[float, float, float], *rooms: str) -> str:
    """A LevelOfAConstruction posed at its box's centre, as KnowRob does (z: its floor)."""
    return thing(name, "&knowrob;LevelOfAConstruction", size,
                 f'<knowrob:floorNumber rdf:datatype="&xsd;string">{floor}</knowrob:floorNumber>',
                 *(link("knowrob:hasRooms", room) for room in rooms)) + perceived(name, x, y, z + size[2] / 2)


def soma_thing(name: str, cls: str, translation: str, quaternion: str, size: tuple[float, float, float],
               *relations: str) -> str:
    """A SOMA-era individual: its pose a Localization of a 6DPose, its box a Shape of a BoxShape."""
    d, w, h = size
    return (f'  <owl:NamedIndividual rdf:about="&map;{name}"><rdf:type rdf:resource="{cls}"/>'
            '<SOMA:hasShape><owl:NamedIndividual><rdf:type rdf:resource="&SOMA;Shape"/><dul:hasRegion>'
            '<owl:NamedIndividual><rdf:type rdf:resource="&SOMA;BoxShape"/>'
            f'<SOMA:hasHeight rdf:datatype="&xsd;double">{h}</SOMA:hasHeight>'
            f'<SOMA:hasDepth rdf:datatype="&xsd;double">{d}</SOMA:hasDepth>'
            f'<SOMA:hasWidth rdf:datatype="&xsd;double">{w}</SOMA:hasWidth>'
            '</owl:NamedIndividual></dul:hasRegion></owl:NamedIndividual></SOMA:hasShape>'
            '<SOMA:hasLocalization><owl:NamedIndividual><rdf:type rdf:resource="&SOMA;Localization"/><SOMA:hasSpaceRegion>'
            '<owl:NamedIndividual><rdf:type rdf:resource="&SOMA;6DPose"/>'
            f'<knowrob:quaternion rdf:datatype="&SOMA;array_double">{quaternion}</knowrob:quaternion>'
            f'<knowrob:translation rdf:datatype="&SOMA;array_double">{translation}</knowrob:translation>'
            '</owl:NamedIndividual></SOMA:hasSpaceRegion></owl:NamedIndividual></SOMA:hasLocalization>'
            f'{"".join(relations)}</owl:NamedIndividual>\n')


def urdf_link(name: str, translation: str, quaternion: str, *classes: str, size: tuple[float, float, float] | None = None,
              relative_to: str | None = None) -> str:
    """A URDF-to-semantic-map link: a srdl2 UrdfLink (and `classes`) posed by a Transformation (w x y z)."""
    relative = f'<knowrob:relativeTo rdf:resource="&map;transform-{relative_to}"/>' if relative_to else ""
    extra = "".join(f'<rdf:type rdf:resource="{c}"/>' for c in classes)
    return (thing(name, "&srdl2-comp;UrdfLink", size, extra,
                  '<knowrob:pathToCadModel rdf:datatype="&xsd;string">package://models/mesh.dae</knowrob:pathToCadModel>')
            + f'  <owl:NamedIndividual rdf:about="&map;transform-{name}"><rdf:type rdf:resource="&knowrob;Transformation"/>'
            f'<knowrob:translation rdf:datatype="&xsd;string">{translation}</knowrob:translation>'
            f'<knowrob:quaternion rdf:datatype="&xsd;string">{quaternion}</knowrob:quaternion>{relative}</owl:NamedIndividual>\n'
            f'  <owl:NamedIndividual rdf:about="&map;event-{name}"><rdf:type rdf:resource="&knowrob;SemanticMapPerception"/>'
            f'<knowrob:objectActedOn rdf:resource="&map;{name}"/><knowrob:eventOccursAt rdf:resource="&map;transform-{name}"/>'
            '</owl:NamedIndividual>\n')
