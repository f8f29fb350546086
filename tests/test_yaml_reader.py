"""One line-aware YAML reader for buildings and scenarios (knowledge/input_text.py): the same boolean rules, the
same refusal of a key given twice, and errors that name the file and line, whichever of the two reads it."""
from __future__ import annotations

from pathlib import Path

import pytest

from executive.mission.scenario import ScenarioError, load_scenario
from knowledge.input_text import LineList, LineMap, YamlSyntaxError, load_yaml
from knowledge.map_errors import MapError
from knowledge.maps import load_map
from test_building_yaml import BASE


def test_only_true_and_false_are_booleans_and_every_node_knows_its_lines():
    doc = load_yaml("name: no\nflags: [yes, on, off, true, False]\nroom:\n  on: table\n")
    assert doc == {"name": "no", "flags": ["yes", "on", "off", True, False], "room": {"on": "table"}}
    assert isinstance(doc, LineMap) and isinstance(doc["flags"], LineList) and isinstance(doc["room"], LineMap)
    assert doc.lines == {"name": 1, "flags": 2, "room": 3} and doc["room"].line == 4 and doc["flags"].lines == [2] * 5


def test_a_key_given_twice_is_refused_at_the_repeat():
    with pytest.raises(YamlSyntaxError) as caught:
        load_yaml("a: 1\nb:\n  c: 2\n  c: 3\n")
    assert caught.value.line == 4 and str(caught.value) == "not valid YAML (duplicate key 'c' (first on line 3))"


def test_a_building_named_no_is_named_no(tmp_path):
    """YAML 1.1 would read `name: no` as False, and the building would be refused for a name that is no text."""
    path = tmp_path / "building.yaml"
    path.write_text(BASE.replace("name: Test", "name: no", 1))
    assert load_map(path).name == "no"


@pytest.mark.parametrize("reader, error", [(load_map, MapError), (load_scenario, ScenarioError)])
def test_buildings_and_scenarios_refuse_bad_yaml_in_the_same_words_at_the_same_line(tmp_path, reader, error):
    path = tmp_path / "document.yaml"
    path.write_text("name: x\nname: y\n")
    with pytest.raises(error) as caught:
        reader(path)
    assert str(caught.value) == f"{path}:2: not valid YAML (duplicate key 'name' (first on line 1))"
    path.write_text("name: [x\n")
    with pytest.raises(error) as caught:
        reader(Path(path))
    assert str(caught.value).startswith(f"{path}:2: not valid YAML (")
