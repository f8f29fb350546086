"""Commonsense tuples and the Lidstone model, term resolution and the weighted Bayes combination P(ρ|x)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from knowledge.commonsense import CommonsenseFormatError, LidstoneModel, LocationTuple, load_tuples
from knowledge.location_model import LocationModel, WeightsError, best_matching, posterior, type_match_matrix
from knowledge.semantic_map import TypeHierarchy, UnknownTermError
from knowledge.terms import TermsFormatError, TermTable

T = LocationTuple
# Cup: 3x Kitchen, 1x Office; Pen: 1x Office; Plate: 1x Kitchen -> C(Kitchen)=4, C(Office)=2, n=3
TUPLES = [T("Cup", "Kitchen")] * 3 + [T("Cup", "OfficeRoom"), T("Pen", "OfficeRoom"), T("Plate", "Kitchen")]

HIERARCHY = TypeHierarchy({
    "RoomInAConstruction": frozenset({"RoomInAConstruction"}),
    "Kitchen": frozenset({"Kitchen", "RoomInAConstruction"}),
    "OfficeRoom": frozenset({"OfficeRoom", "RoomInAConstruction"}),
    "ProfessorsOffice": frozenset({"ProfessorsOffice", "OfficeRoom", "RoomInAConstruction"}),
    "LaboratoryRoom": frozenset({"LaboratoryRoom", "RoomInAConstruction"}),
    "DrinkingVessel": frozenset({"DrinkingVessel"}),
    "Cup": frozenset({"Cup", "DrinkingVessel"}),
    "DrinkingMug": frozenset({"DrinkingMug", "Cup", "DrinkingVessel"}),
})


def test_lidstone_likelihood_matches_the_formula() -> None:
    model = LidstoneModel.from_tuples(TUPLES, lam=0.5)
    assert model.object_classes == ["Cup", "Pen", "Plate"] and model.room_types == ["Kitchen", "OfficeRoom"]
    assert model.likelihood("Cup", "Kitchen") == pytest.approx((3 + 0.5) / (4 + 0.5 * 3))
    assert model.likelihood("Cup", "OfficeRoom") == pytest.approx((1 + 0.5) / (2 + 0.5 * 3))
    assert model.likelihood("Pen", "Kitchen") == pytest.approx(0.5 / 5.5)  # unseen pair: smoothed, not zero
    assert model.likelihood("Cup", "Hallway") == 0.0
    # each room's distribution over the object classes sums to 1
    for rho in model.room_types:
        assert sum(model.likelihood(x, rho) for x in model.object_classes) == pytest.approx(1.0)


def test_lambda_is_configurable_and_must_be_positive() -> None:
    model = LidstoneModel.from_tuples(TUPLES, lam=1.0)
    assert model.likelihood("Cup", "Kitchen") == pytest.approx(4 / 7)
    with pytest.raises(ValueError, match="λ"):
        LidstoneModel.from_tuples(TUPLES, lam=0.0)


def test_posterior_with_uniform_and_count_priors() -> None:
    model = LidstoneModel.from_tuples(TUPLES)
    lk, lo = 3.5 / 5.5, 1.5 / 3.5
    np.testing.assert_allclose(posterior(model, "Cup", "uniform"), [lk / (lk + lo), lo / (lk + lo)])
    # counts prior: P(Kitchen) = 4/6, P(Office) = 2/6
    jk, jo = lk * 4 / 6, lo * 2 / 6
    np.testing.assert_allclose(posterior(model, "Cup", "counts"), [jk / (jk + jo), jo / (jk + jo)])
    with pytest.raises(ValueError, match="prior"):
        posterior(model, "Cup", "flat")  # type: ignore[arg-type]


def test_weighted_combination_of_two_sources() -> None:
    commonsense = LidstoneModel.from_tuples(TUPLES)
    experience = LidstoneModel.from_tuples(TUPLES + [T("Cup", "OfficeRoom")] * 12 + [T("Cup", "Hallway")])
    model = LocationModel({"cs": commonsense, "exp": experience}, {"cs": 0.2, "exp": 0.8})
    assert model.room_types == ["Hallway", "Kitchen", "OfficeRoom"]
    cs = dict(zip(commonsense.room_types, posterior(commonsense, "Cup", "uniform")))
    exp = dict(zip(experience.room_types, posterior(experience, "Cup", "uniform")))
    expected = {rho: 0.2 * cs.get(rho, 0.0) + 0.8 * exp[rho] for rho in model.room_types}
    assert model.distribution("Cup") == pytest.approx(expected)
    assert sum(model.distribution("Cup").values()) == pytest.approx(1.0)
    assert list(model.distribution("Cup"))[0] == "OfficeRoom"  # experience moved the cups to the office
    assert model.probability("Hallway", "Cup") == pytest.approx(0.8 * exp["Hallway"])
    assert model.probability("Garage", "Cup") == 0.0


def test_weights_must_sum_to_one_and_name_the_sources() -> None:
    source = LidstoneModel.from_tuples(TUPLES)
    LocationModel({"a": source, "b": source, "c": source}, {"a": 0.1, "b": 0.2, "c": 0.7})  # float sum 0.9999...
    with pytest.raises(WeightsError, match=r"a=0.5, b=0.6\) sum to 1.1"):
        LocationModel({"a": source, "b": source}, {"a": 0.5, "b": 0.6})
    with pytest.raises(WeightsError, match="exactly the sources"):
        LocationModel({"a": source}, {"b": 1.0})
    with pytest.raises(WeightsError, match="non-negative"):
        LocationModel({"a": source, "b": source}, {"a": 1.5, "b": -0.5})
    equal = LocationModel({"a": source, "b": source})
    assert equal.weights == {"a": 0.5, "b": 0.5}


def test_map_rooms_take_their_best_matching_room_type() -> None:
    model = LocationModel({"cs": LidstoneModel.from_tuples(TUPLES)})
    rooms = [("LaboratoryRoom", "Kitchen"), ("ProfessorsOffice",), ("LaboratoryRoom",), ("RoomInAConstruction",)]
    matches = type_match_matrix(HIERARCHY, rooms, model.room_types)
    probabilities, type_index = best_matching(matches, model.distribution_vector("Cup"))
    p = model.distribution("Cup")
    assert probabilities.tolist() == pytest.approx([p["Kitchen"], p["OfficeRoom"], 0.0, 0.0])
    assert type_index.tolist() == [0, 1, -1, -1]


def test_unknown_object_class_backs_off_to_its_most_specific_known_ancestor() -> None:
    model = LocationModel({"cs": LidstoneModel.from_tuples(TUPLES)}, hierarchy=HIERARCHY)
    assert model.concept_for("DrinkingMug") == "Cup"
    assert model.distribution("DrinkingMug") == model.distribution("Cup")
    with pytest.raises(UnknownTermError, match="object class 'Spaceship'"):
        model.distribution("Spaceship")


# --- loaders ----------------------------------------------------------------------------------------

def test_omics_2011_export_reproduces_the_papers_probabilities(omics_2011_path: Path) -> None:
    tuples = load_tuples(omics_2011_path)
    model = LidstoneModel.from_tuples(tuples)
    assert len(tuples) == 448 and len(model.object_classes) == 268
    assert model.room_types == ["AuditoriumRoom", "Classroom", "ConferenceRoom", "Hallway", "Kitchen",
                                "Laboratory", "LockerRoom", "OfficeRoom", "RestaurantSpace"]
    p = LocationModel({"omics": model}).distribution("Sandwich")
    # Table I of the paper, to its rounding
    assert p["Kitchen"] == pytest.approx(0.2165, abs=6e-4)
    assert p["RestaurantSpace"] == pytest.approx(0.2400, abs=6e-4)
    assert p["LockerRoom"] == pytest.approx(0.0833, abs=6e-4)
    assert p["Classroom"] == pytest.approx(0.0827, abs=6e-4)
    assert p["OfficeRoom"] == pytest.approx(0.0506, abs=6e-4)


def test_omics_2014_namespace_reads_as_the_same_concepts(omics_2011_path: Path) -> None:
    path_2014 = omics_2011_path.with_name("omics_locations_2014.rdf")
    if not path_2014.exists():
        pytest.skip(f"{path_2014} is absent")
    old, new = set(load_tuples(omics_2011_path)), load_tuples(path_2014)
    assert len(new) == 460
    assert old <= set(new)
    assert {t.room_type for t in new} - {t.room_type for t in old} == {"HospitalRoom"}


RDF_HEAD = ('<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF[<!ENTITY ns1 "http://knowrob.org/kb/knowrob.owl#">]>\n'
            '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
            'xmlns:ns1="http://knowrob.org/kb/knowrob.owl#">\n')
ROW = ('<rdf:Description rdf:about="&ns1;OmicsLocations-{i}">\n'
       '  {object}\n  <ns1:subject rdf:resource="&ns1;Cup"/>\n'
       '  <rdf:type rdf:resource="&ns1;OmicsLocations"/>\n</rdf:Description>\n')


def test_rdf_errors_name_file_and_line(tmp_path: Path) -> None:
    good = ROW.format(i=0, object='<ns1:object rdf:resource="&ns1;Kitchen"/>')
    path = tmp_path / "rows.rdf"
    path.write_text(RDF_HEAD + good + ROW.format(i=1, object="") + "</rdf:RDF>\n")
    with pytest.raises(CommonsenseFormatError, match=r"rows.rdf:9: OmicsLocations row without object"):
        load_tuples(path)
    path.write_text(RDF_HEAD + good + "<rdf:Description>\n</rdf:RDF>\n")
    with pytest.raises(CommonsenseFormatError, match=r"rows.rdf:10: malformed XML"):
        load_tuples(path)
    path.write_text(RDF_HEAD + good + "</rdf:RDF>\n")
    assert load_tuples(path) == [T("Cup", "Kitchen")]


def test_csv_table_with_counts_comments_and_errors(tmp_path: Path) -> None:
    path = tmp_path / "tuples.csv"
    path.write_text("# where things are\nobject_class,room_type,count\nCup,Kitchen,2\n\nPen, OfficeRoom ,1\n")
    assert load_tuples(path) == [T("Cup", "Kitchen"), T("Cup", "Kitchen"), T("Pen", "OfficeRoom")]
    path.write_text("object_class,room_type\nCup,Kitchen\nCup\n")
    with pytest.raises(CommonsenseFormatError, match=r"tuples.csv:3: expected 2 non-empty fields"):
        load_tuples(path)
    path.write_text("object,room\nCup,Kitchen\n")
    with pytest.raises(CommonsenseFormatError, match=r"tuples.csv:1: header must be"):
        load_tuples(path)
    path.write_text("object_class,room_type,count\nCup,Kitchen,two\n")
    with pytest.raises(CommonsenseFormatError, match=r"tuples.csv:2: count 'two'"):
        load_tuples(path)
    with pytest.raises(FileNotFoundError, match="missing.csv"):
        load_tuples(tmp_path / "missing.csv")


def test_project_table_puts_sandwiches_in_restaurants_and_cups_in_kitchens() -> None:
    model = LocationModel({"cs": LidstoneModel.from_tuples(load_tuples())})
    sandwich = model.distribution("Sandwich")
    assert list(sandwich)[:2] == ["RestaurantSpace", "Kitchen"]
    assert sandwich["RestaurantSpace"] > 1.1 * sandwich["Kitchen"]
    assert list(model.distribution("Cup"))[:2] == ["Kitchen", "OfficeRoom"]


# --- terms -----------------------------------------------------------------------------------------

def test_terms_map_words_to_concepts() -> None:
    terms = TermTable.load()
    known = {"Cup", "Sandwich", "DrinkingMug"}
    assert terms.resolve("mug", known) == "Cup"
    assert terms.resolve("Coffee  Mug", known) == "DrinkingMug"
    assert terms.resolve("Sandwich", known) == "Sandwich"  # a concept as it is
    assert terms.resolve("drinkingmug", known) == "DrinkingMug"  # a concept in any case
    with pytest.raises(UnknownTermError, match="unknown object term 'flux capacitor'"):
        terms.resolve("flux capacitor", known)


def test_bad_terms_file_names_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "terms.yaml"
    path.write_text("mug: Cup\ncup: [Cup\n")
    with pytest.raises(TermsFormatError, match=r"terms.yaml:\d+: not valid YAML"):
        TermTable.load(path)
    path.write_text("- mug\n")
    with pytest.raises(TermsFormatError, match="terms.yaml: expected a mapping"):
        TermTable.load(path)
