"""A map's place where the robot cannot stand (knowledge/issue 21, item 5): as a mission's start or delivery it is
used as near as the base fits, in its room, with one warning (executive/mission/scenario.py, FreeFloor.check);
refused only where nothing near it fits. eng2's table-spot-60 lies inside the x-leg desk of room 73b2."""
from __future__ import annotations

import logging
import math
from pathlib import Path

import pytest

from executive.mission.scenario import FreeFloor, ScenarioError, load_scenario, open_knowledge, resolve
from knowledge.relations import point_in_box
from knowledge.robot_profile import PR2
from knowrob_maps import level, placed, write

SPOT = "table-spot-60"


def _scenario(tmp_path: Path, eng2: Path, omics: Path, start: str, deliver: str = "") -> Path:
    path = tmp_path / "scenario.yaml"
    path.write_text(f"map: {eng2}\ncommonsense: {omics}\ntask: {{object: Cup}}\nstart: {start}\n{deliver}"
                    "world_objects:\n  - {name: cup, class: Cup, position: [0.5, 8.6673, 20.832]}\n")
    return path


def _resolved(path: Path):
    scenario = load_scenario(path)
    return resolve(scenario, open_knowledge(scenario))


@pytest.mark.shared_data
def test_table_spot_60_as_a_start_is_the_nearest_pose_where_the_base_fits_with_one_warning(
        tmp_path, eng2_map_path, omics_2011_path, caplog):
    path = _scenario(tmp_path, eng2_map_path, omics_2011_path, f"{{place: {SPOT}}}",
                     "deliver: {on: room73b2-x-leg-desk}\n")
    with caplog.at_level(logging.WARNING, logger="executive.mission.scenario"):
        setup = _resolved(path)
    semantic_map = setup.kb.map
    spot, desk = semantic_map.entity(SPOT), semantic_map.entity("room73b2-x-leg-desk")
    assert point_in_box(spot.pose.x, spot.pose.y, desk.pose, desk.size)  # the map's place is in the desk
    start = setup.start
    assert FreeFloor(semantic_map).problem(start) is None  # the robot stands there
    assert start.yaw == pytest.approx(spot.pose.yaw)  # facing as the place does
    moved = math.hypot(start.x - spot.pose.x, start.y - spot.pose.y)
    assert moved < 1.0  # beside the desk, in the place's room
    assert semantic_map.room_at(type(spot.pose)(start.x, start.y, spot.pose.z)).name == spot.room
    (warning,) = [r for r in caplog.records if r.levelno == logging.WARNING and r.name == "executive.mission.scenario"]
    assert f"{path}:4: start (5, 8.15) on floor 7 stands inside furniture room73b2-x-leg-desk (place {SPOT})" \
        in warning.getMessage() and f"{moved:.2f} m away" in warning.getMessage()


@pytest.mark.shared_data
def test_table_spot_60_as_a_delivery_is_stood_at_as_near_as_the_base_fits(tmp_path, eng2_map_path, omics_2011_path,
                                                                          caplog):
    path = _scenario(tmp_path, eng2_map_path, omics_2011_path, "{place: eng2-7f-room73B2-table-front}",
                     f"deliver: {{place: {SPOT}, on: room73b2-x-leg-desk}}\n")
    with caplog.at_level(logging.WARNING, logger="executive.mission.scenario"):
        setup = _resolved(path)
    stand = setup.delivery.stand
    assert FreeFloor(setup.kb.map).problem(stand) is None
    assert stand.floor == 7 and setup.delivery.surface.name == "room73b2-x-leg-desk"
    assert [r.getMessage().split(": ")[1] for r in caplog.records
            if r.levelno == logging.WARNING and r.name == "executive.mission.scenario"] == \
        [f"delivery pose (5, 8.15) on floor 7 stands inside furniture room73b2-x-leg-desk (place {SPOT})"]


@pytest.mark.shared_data
def test_a_pose_the_scenario_gives_itself_inside_furniture_is_still_refused(tmp_path, eng2_map_path, omics_2011_path):
    path = _scenario(tmp_path, eng2_map_path, omics_2011_path, "{floor: 7, x: 5.0, y: 8.15, yaw: 90}",
                     "deliver: {on: room73b2-x-leg-desk}\n")
    with pytest.raises(ScenarioError, match=f"{path}:4: start \\(5, 8.15\\) on floor 7 stands inside furniture "
                                            "room73b2-x-leg-desk$"):
        _resolved(path)


def test_a_place_where_nothing_near_lets_the_base_stand_is_refused(tmp_path):
    """A 2 x 2 m store room filled by its shelf: the map's place in it has no free floor anywhere in the room."""
    side = 2.0
    world = write(tmp_path / "store.owl",
                  level("floor", 1, 1.0, 1.0, 0.0, (side, side, 3.0), "store"),
                  placed("store", "&knowrob;StorageRoom", (side, side, 3.0), 1.0, 1.0, 1.5),
                  placed("shelf", "&knowrob;ShelfInABuilding", (side - 0.2, side - 0.2, 1.8), 1.0, 1.0, 0.9),
                  placed("spot", "&knowrob;Place", None, 1.0, 1.0, 0.0))
    path = tmp_path / "scenario.yaml"
    path.write_text(f"map: {world}\ntask: {{object: Cup}}\nstart: {{place: spot}}\ndeliver: {{on: shelf}}\n"
                    "world_objects: []\n")
    assert side - 0.2 + 2 * PR2.footprint.length > side  # no room beside the shelf for the base
    with pytest.raises(ScenarioError, match=f"{path}:3: start \\(1, 1\\) on floor 1 stands inside furniture shelf, "
                                            "and no pose in store lets the robot stand near it"):
        _resolved(path)
