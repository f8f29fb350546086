"""`python -m executive map`: what a map holds, its OWL export, and the HermiT check, as a user calls them."""
from __future__ import annotations

import shutil

import pytest

from executive.cli import main
from knowledge.maps import load_map
from knowledge.model import Furniture, Level, MapContents, Place, Pose, Room, Size
from knowledge.owl_store import OwlStore


def test_summary_lists_floors_rooms_and_known_objects(capsys):
    assert main(["map"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("Kestrel Hall: 3 levels, 25 rooms")
    assert "floor 1 (f1, z 0.00 m):" in out and "FastFoodRestaurantSpace" in out
    assert "cup-f2-lab (Cup, logo chevron) at (" in out


def test_owl_export_reloads_with_the_same_individuals(tmp_path, capsys):
    out = tmp_path / "kestrel.owl"
    assert main(["map", "--owl", str(out)]) == 0
    exported, original = load_map(out), load_map()
    assert {r.name for r in exported.rooms} == {r.name for r in original.rooms}
    assert {p.name for p in exported.places} == {p.name for p in original.places}
    assert exported.pose_of("cup-f2-kitchen") == pytest.approx(original.pose_of("cup-f2-kitchen"))
    assert not list(tmp_path.glob(".*.tmp")), "the export leaves no temporary file behind"


@pytest.mark.skipif(shutil.which("java") is None, reason="HermiT needs Java, which this machine lacks")
def test_check_rejects_a_room_that_is_also_a_refrigerator_in_one_line(tmp_path, capsys):
    level = Level("l1", 1, Pose(5, 5, 0), Size(10, 10, 3))
    room = Room("r1", ("Kitchen", "Refrigerator"), "1", "l1", Pose(5, 5, 1.5), Size(10, 10, 3))
    table = Furniture("t1", ("Table-PieceOfFurniture",), "r1", "l1", Pose(5, 5, 0.37), Size(1, 1, 0.74))
    contents = MapContents("Odd", [level], [room], furniture=[table],
                           places=[Place("p1", "r1", "l1", Pose(5, 4, 0), "t1")])
    path = tmp_path / "odd.owl"
    OwlStore.from_contents(contents).save(path)
    assert main(["map", "--map", str(path), "--check"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "inconsistent" in err and "r1" in err and "\n" not in err
