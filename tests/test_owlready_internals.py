"""The owlready2 internals the map store relies on (knowledge/owlready_internals.py) are all there, and behave."""
from __future__ import annotations

from owlready2 import World

from knowledge import owlready_internals as owl


def test_the_installed_owlready2_has_every_internal_the_map_store_uses():
    missing = owl.missing_internals()
    assert not missing, (f"owlready2 {owl.version()} changed internals knowledge/owlready_internals.py relies on "
                         f"(written against the {owl.SUPPORTED_SERIES} series): {'; '.join(missing)}")


def test_triples_written_into_the_quadstore_are_what_the_public_api_reads():
    world = World()
    onto = world.get_ontology("http://example.org/probe#")
    with onto:
        from owlready2 import DataProperty, ObjectProperty, Thing

        class Box(Thing):
            pass

        class holds(ObjectProperty):
            pass

        class width(DataProperty):
            pass

    c = owl.context_of(onto)
    a, b = (owl.storid(onto, f"http://example.org/probe#{name}") for name in ("a", "b"))
    owl.insert_triples(world, [(c, s, owl.rdf_type, Box.storid) for s in (a, b)]
                       + [(c, s, owl.rdf_type, owl.owl_named_individual) for s in (a, b)]
                       + [(c, a, holds.storid, b)], [(c, a, width.storid, *owl.literal(0.25))])
    first = onto.search_one(iri="http://example.org/probe#a")
    assert first.holds == [onto.search_one(iri="http://example.org/probe#b")]
    assert first.width == [0.25]
    assert owl.object_pairs(world, holds.storid) == [(a, b)]
    assert owl.data_values(world, width.storid) == [(a, 0.25)]
    assert owl.has_object_triple(world, a, holds.storid) and owl.has_data_triple(world, a, width.storid)
    assert owl.known_storid(world, "http://example.org/probe#never") is None
    assert owl.iri_of(world, a) == "http://example.org/probe#a"
    world.close()
