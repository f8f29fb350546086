"""`python -m executive map`: what a map holds, its OWL export, and the HermiT check, as a user calls them."""
from __future__ import annotations

import logging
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


@pytest.mark.shared_data
def test_the_tum_kitchens_summary_shows_its_made_room_containers_and_joints_and_each_warning_once(capsys, caplog):
    from conftest import shared_file

    assert main(["map", "--map", str(shared_file("knowrob/maps/ias_semantic_map.2014-06.iasIRI.owl"))]) == 0
    out = capsys.readouterr().out
    assert "21 pieces of furniture (21 containers: 14 doors, 0 drawers, 8 drawers sliding themselves)" in out
    assert "; made: the map has no level): 1 Kitchen" in out
    assert "(Kitchen): made: the map has no room; outline from its walls; type Kitchen inferred from oven0, dishwasher0" in out
    assert "  furniture: 11 Cupboard, 8 Drawer, 1 Oven, 1 Dishwasher" in out
    assert "  Cupboard cupboard7: door door10 (hinged, joint hinge_104: axis (+0.00, +0.00, +1.00) through " \
           "(0.60, 3.89, 0.69), limits not in the map) with handle17011" in out
    assert "  Oven oven0: door door9 (hinged, joint hinge_99: axis (-0.00, +1.00, +0.00)" in out  # flaps down
    assert "  Drawer drawer0: slides itself (prismatic, joint drawer0-joint: axis (+1.00, +0.00, +0.00)" in out
    assert "places: 0 given, 7 generated (in front of closet0, cupboard4" in out
    logged = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(logged) == 1 and "region matrices that are no rotation" in logged[0] and "1 warning(s)" in out


@pytest.mark.shared_data
def test_the_2011_eng2_summary_stacks_the_floors_it_lays_side_by_side(capsys, caplog):
    from conftest import shared_file

    assert main(["map", "--map", str(shared_file("knowrob/maps/eng2.2011-08-02.owl.in"))]) == 0
    out = capsys.readouterr().out
    assert "floor 7 (eng2-7f, z -0.00 m; laid beside another floor: stacked by (-60.00, +0.00, +15.00) m): " in out
    assert "elevator shaft-1: " in out and out.count("elevator shaft-") == 1
    assert sum("lie side by side at one elevation" in r.getMessage() for r in caplog.records) == 1


def test_a_room_type_needs_a_map_without_rooms(capsys):
    assert main(["map", "--room-type", "Kitchen"]) == 2
    err = capsys.readouterr().err.strip()
    assert "room type 'Kitchen' given, but the map has 25 room(s) of its own" in err and "\n" not in err
