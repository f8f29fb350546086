"""`python -m executive rank`: Table I layout, JSON rows, and one-line errors with exit code 2."""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

PROJECT_ROOT = Path(__file__).resolve().parents[1]
START = ["--robot-floor", "3", "--robot-xy", "3.75,3.5"]


def rank(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "executive", "rank", *args], cwd=PROJECT_ROOT,
                          capture_output=True, text=True, timeout=120)


def test_json_rows_best_first_on_the_default_building() -> None:
    result = rank("--object", "sandwich", *START, "--format", "json")
    assert result.returncode == 0, result.stderr
    rows = json.loads(result.stdout)
    assert set(rows[0]) == {"room", "room_number", "room_type", "floor", "path_cost", "probability", "utility",
                            "expected_utility"}
    assert [row["room"] for row in rows[:3]] == ["f3-lab-kitchen", "f1-restaurant", "f3-kitchen"]
    assert rows[1]["floor"] == 1 and rows[1]["room_type"] == "RestaurantSpace"
    eus = [row["expected_utility"] for row in rows]
    assert eus == sorted(eus, reverse=True)


def test_table_layout_and_places(tmp_path: Path) -> None:
    result = rank("--object", "mug", *START, "--limit", "3")
    assert result.returncode == 0, result.stderr
    ranking, known = result.stdout.split("\n\n")  # the ranking, then the known cups' beliefs
    lines = ranking.splitlines()
    assert lines[0].split() == ["EU(r)", "P(ρ|x)", "U(r)", "path", "cost", "f", "r", "ρ"]
    assert len(lines) == 2 + 3 and known.startswith("known objects at ")
    assert lines[2].split()[4:] == ["3f", "301", "Kitchen"]
    places = rank("--object", "mug", *START, "--places", "--limit", "2", "--format", "json")
    rows = json.loads(places.stdout)
    assert len(rows) == 2 and rows[0]["place"].startswith("f3-lab-kitchen") and "x" in rows[0]


@pytest.mark.shared_data
def test_table_one_from_the_command_line(eng2_map_path: Path, omics_2011_path: Path) -> None:
    result = rank("--map", str(eng2_map_path), "--commonsense", str(omics_2011_path), "--object", "Sandwich",
                  "--robot-floor", "7", "--robot-xy", "1.4307,10.5582", "--format", "json")
    assert result.returncode == 0, result.stderr
    numbers = [row["room_number"] for row in json.loads(result.stdout)]
    table = ["73b2", "shop", "kitchen", "21a", "22a", "73a3", "73a2", "71d1"]
    positions = [numbers.index(n) for n in table]  # "kitchen" is the first: 7a's, ahead of 8a's
    assert positions == sorted(positions) and positions[0] == 0


PAPER_START = ["--robot-floor", "7", "--robot-xy", "1.4307,10.5582"]  # Table I's robot pose, in 73b2


@pytest.mark.shared_data
def test_places_on_eng2_list_the_subway_shop_right_after_73b2(eng2_map_path: Path, omics_2011_path: Path) -> None:
    """The map has places in 73b2 only; the subway shop's are generated in front of its tables, and rank next."""
    result = rank("--map", str(eng2_map_path), "--commonsense", str(omics_2011_path), "--object", "Sandwich",
                  *PAPER_START, "--places", "--format", "json")
    assert result.returncode == 0, result.stderr
    rooms = [row["room_number"] for row in json.loads(result.stdout)]
    in_73b2, in_shop = rooms.count("73b2"), rooms.count("shop")
    assert in_73b2 >= 10 and in_shop >= 10
    assert rooms[:in_73b2 + in_shop] == ["73b2"] * in_73b2 + ["shop"] * in_shop


@pytest.mark.shared_data
def test_grid_path_costs_on_eng2_reach_every_room_from_the_papers_pose(eng2_map_path: Path,
                                                                     omics_2011_path: Path) -> None:
    """The pose lies in a refrigerator's box and many room centres in furniture: each is moved to the nearest
    free floor of its own room, so every room of the map (all have doors) gets a path cost, and Table I's
    order of its first rows holds on the grid too."""
    common = ("--map", str(eng2_map_path), "--commonsense", str(omics_2011_path), "--object", "Sandwich",
              *PAPER_START, "--format", "json")
    walked = json.loads(rank(*common, "--path-cost", "grid").stdout)
    straight = {row["room"]: row["path_cost"] for row in json.loads(rank(*common).stdout)}
    assert len(walked) == len(straight) == 77
    assert all(math.isfinite(row["path_cost"]) for row in walked)
    assert [row["room_number"] for row in walked[:4]] == ["73b2", "shop", "kitchen", "kitchen"]
    # other rooms are never nearer than in a straight line (to within the snapping of a centre in furniture)
    assert all(row["path_cost"] >= straight[row["room"]] - 1.5 for row in walked)


@pytest.mark.parametrize("args, culprit", [
    (["--object", "flux capacitor", *START], "unknown object term 'flux capacitor'"),
    (["--object", "cup", *START, "--commonsense", "no/such/table.csv"], "no/such/table.csv"),
    (["--object", "cup", *START, "--map", "no/such/building.yaml"], "no/such/building.yaml"),
    (["--object", "cup", "--robot-floor", "9", "--robot-xy", "1,1"], "unknown floor '9'"),
    (["--object", "cup", *START, "--weights", "0.7"], "weights (commonsense=0.7) sum to 0.7, not 1"),
    (["--object", "cup", *START, "--weights", "0.5,0.5"], "--weights 0.5,0.5: expected 1 value(s)"),
    (["--object", "cup", *START, "--lambda", "0"], "--lambda must be positive"),
    (["--object", "cup", "--robot-floor", "3", "--robot-xy", "300,3", "--path-cost", "grid"],
     "--robot-xy 300,3: not inside any room of floor 3"),
])
def test_bad_input_is_one_line_with_exit_code_2(args: list[str], culprit: str) -> None:
    result = rank(*args)
    assert result.returncode == 2, result.stdout
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and culprit in lines[0], result.stderr


def test_weights_that_do_not_sum_to_one(tmp_path: Path) -> None:
    result = rank("--object", "cup", *START, "--experience", str(tmp_path / "exp.sqlite"), "--weights", "0.7,0.4")
    assert result.returncode == 2
    assert "commonsense=0.7, experience=0.4) sum to 1.1, not 1" in result.stderr
    ok = rank("--object", "cup", *START, "--experience", str(tmp_path / "exp.sqlite"), "--weights", "0.3,0.7")
    assert ok.returncode == 0, ok.stderr


def test_malformed_files_name_file_and_line(tmp_path: Path) -> None:
    table = tmp_path / "table.csv"
    table.write_text("object_class,room_type\nCup,Kitchen\nCup;Kitchen\n")
    result = rank("--object", "cup", *START, "--commonsense", str(table))
    assert result.returncode == 2 and f"{table}:3:" in result.stderr
    building = tmp_path / "building.yaml"
    building.write_text("name: broken\nlevels: [\n")
    result = rank("--object", "cup", *START, "--map", str(building))
    assert result.returncode == 2 and str(building) in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_grid_path_cost_and_waiting_elevator_options() -> None:
    def costs(*options: str) -> dict[str, float]:
        result = rank("--object", "cup", *START, "--format", "json", *options)
        assert result.returncode == 0, result.stderr
        return {row["room"]: row["path_cost"] for row in json.loads(result.stdout)}

    straight, walked, waiting = costs(), costs("--path-cost", "grid"), costs("--elevator", "waiting")
    assert straight.keys() == walked.keys() == waiting.keys()
    # a path round walls is never shorter than the straight line, and longer to the room next door
    assert all(walked[room] >= straight[room] - 1e-9 for room in straight)
    assert walked["f3-office-1"] > straight["f3-office-1"] + 2.0
    # the waiting-time elevator only changes the cost of other floors
    assert waiting["f3-office-1"] == straight["f3-office-1"]
    assert waiting["f1-restaurant"] > straight["f1-restaurant"]


def test_the_known_objects_beliefs_follow_the_clock_and_the_misses_there(tmp_path) -> None:
    """The default building's cups were seen on 2026-01-01 (its `observed_at`); a miss at the kitchen table
    six hours later all but rules out the kitchen cup."""
    from knowledge.building_model import SearchOutcome
    from knowledge.predicates import KnowledgeBase

    store = tmp_path / "experience.sqlite"
    kb = KnowledgeBase.load(experience_path=store)
    [kitchen_cup] = kb.instance_beliefs("Cup", 1767225600.0 + 60, lambda name: name == "cup-f2-kitchen")
    place = kb.map.entity(kitchen_cup.site)
    kb.record_outcome(SearchOutcome("Cup", misses=(kb.miss_at(place.name, place.pose.xy(), "Cup"),),
                                    time=1767225600.0 + 6 * 3600))
    kb.experience.close()

    def known(*options: str) -> dict[str, list[str]]:
        result = rank("--object", "Cup", *START, "--limit", "1", *options)
        assert result.returncode == 0, result.stderr
        lines = result.stdout.split("known objects at ")[1].splitlines()
        return {cells[1]: cells for cells in (line.split() for line in lines[3:])}

    early = known("--at", "2026-01-01T06:00:00Z")
    assert set(early) == {"cup-f2-kitchen", "cup-f2-lab", "cup-f3-office", "mug-f2-office"}
    assert {cells[0] for cells in early.values()} == {"0.800"}  # 1 / (1 + 6 h / 1 day), the prior's
    later = known("--at", "2026-01-02T00:00:00Z")
    assert float(later["cup-f2-lab"][0]) == pytest.approx(0.5, abs=1e-3) and later["cup-f2-lab"][5] == "24.0"
    missed = known("--at", "2026-01-01T07:00:00Z", "--experience", str(store))
    assert missed["cup-f2-kitchen"][-1] == "1" and float(missed["cup-f2-kitchen"][0]) < 0.05
    # the others were not missed; that one cup moved makes cups likelier to move (one rate per class)
    assert missed["cup-f2-lab"][-1] == "0" and 0.5 < float(missed["cup-f2-lab"][0]) < 1 / (1 + 7 / 24)
    assert "known objects" not in rank("--object", "Sandwich", *START, "--limit", "1").stdout  # none known
    bad = rank("--object", "Cup", *START, "--at", "yesterday")
    assert bad.returncode == 2 and "'yesterday' is no time" in bad.stderr


KITCHENS = ["ias_semantic_map.2014-06.iasIRI.owl", "ias_semantic_map.2014-09.knowrobIRI.owl",
            "ccrl2_semantic_map.2014-06.iasIRI.owl", "iai_room_v1.2020.owl", "room73b2.2017-09.owl"]


@pytest.mark.shared_data
@pytest.mark.parametrize("name", KITCHENS)
def test_every_public_kitchen_map_ranks_its_one_room_and_its_places(name: str) -> None:
    """A map of one room's contents is one room on floor 0; from its middle, the cup is looked for there, at
    the places generated in front of its cupboards and counters (room 73B2's links give none)."""
    from conftest import shared_file
    from knowledge.maps import load_map

    path = shared_file(f"knowrob/maps/{name}")
    room = load_map(path).rooms[0]
    start = ["--map", str(path), "--object", "Cup", "--robot-floor", "0", "--robot-xy", f"{room.pose.x},{room.pose.y}"]
    result = rank(*start, "--format", "json")
    assert result.returncode == 0, result.stderr
    (row,) = json.loads(result.stdout)
    assert row["room"] == room.name and row["room_type"] == "Kitchen" and row["path_cost"] < 0.01
    places = json.loads(rank(*start, "--places", "--format", "json").stdout)
    assert all(p["room"] == room.name and math.isfinite(p["path_cost"]) for p in places)
    assert (len(places) > 0) == (name != "room73b2.2017-09.owl")
    typed = rank(*start, "--room-type", "LaboratoryRoom", "--format", "json")
    assert json.loads(typed.stdout)[0]["room_type"] == "LaboratoryRoom"


@pytest.mark.shared_data
def test_eng2_of_2011_ranks_the_subway_shop_two_floors_down_as_the_2012_map_does(omics_2011_path: Path) -> None:
    """Its floors lie side by side, 60 m apart in x: Table I's pose in 73b2 is 60 m further in x there, and the
    shop is reached over the one shaft, at the 2012 map's cost."""
    from conftest import shared_file

    def rows(path: Path, x: float) -> list[dict]:
        result = rank("--map", str(path), "--commonsense", str(omics_2011_path), "--object", "Sandwich",
                      "--robot-floor", "7", "--robot-xy", f"{x},10.5582", "--format", "json")
        assert result.returncode == 0, result.stderr
        return json.loads(result.stdout)

    old = rows(shared_file("knowrob/maps/eng2.2011-08-02.owl.in"), 61.4307)
    new = {row["room"]: row for row in rows(shared_file("knowrob/eng2.owl.in"), 1.4307)}
    assert [row["room_number"] for row in old[:3]] == ["73b2", "shop", "kitchen"]
    shop = old[1]
    assert shop["floor"] == 2 and math.isfinite(shop["path_cost"])
    assert shop["path_cost"] == pytest.approx(new["eng2-2f-subway-shop"]["path_cost"], rel=0.1)


def test_a_room_type_for_a_building_with_rooms_or_unknown_is_one_line_with_exit_code_2() -> None:
    result = rank("--object", "cup", *START, "--room-type", "Kitchen")
    assert result.returncode == 2 and "room type 'Kitchen' given, but the map has 25 room(s)" in result.stderr
    result = rank("--object", "cup", *START, "--room-type", "Sauna")
    assert result.returncode == 2 and result.stderr.startswith("error: --room-type Sauna: unknown room type")
