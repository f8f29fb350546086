"""The cup mission on each public KnowRob kitchen (scenarios/*_kitchen_*cup_mission.yaml, maps read from
../shared/data/knowrob/maps): no cup is known; the robot searches the places generated in front of the counters by
commonsense, finds the cup on one counter top on its camera's images, grasps it and puts it down on another, where it
stays; every cupboard a shell, every door and drawer on its joint, held closed. Real Drake backend (slow)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.drake_helpers import run_keeping_robot
from executive.mission.scenario import load_scenario
from knowledge.relations import point_in_box
from tiny_world import clean_blackboard  # noqa: F401

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
# scenario -> (the counter top the cup stands on, the one it goes to)
KITCHENS = {"tum_kitchen_cup_mission": ("cupboard7", "cupboard9"),
            "tum_kitchen_2014_09_cup_mission": ("cupboard7", "cupboard9"),
            "ccrl2_kitchen_cup_mission": ("CounterTop205", "CounterTop208"),
            "iai_kitchen_cup_mission": ("kitchen_sink_block_counter_top", "kitchen_island_counter_top")}

pytestmark = [pytest.mark.drake, pytest.mark.shared_data]


@pytest.mark.parametrize("name", KITCHENS)
def test_the_cup_is_found_on_one_counter_of_a_kitchen_grasped_and_delivered_on_another(tmp_path, name):
    from conftest import shared_file

    scenario = load_scenario(SCENARIOS / f"{name}.yaml")
    shared_file("knowrob/maps/" + scenario.map_path.name)
    report, robot = run_keeping_robot(scenario, tmp_path)
    assert report.success, report.failure
    source, target = KITCHENS[name]
    found = [a for a in report.attempts if a.outcome == "found"]
    assert found and report.elevator_rides == 0
    events = [json.loads(line) for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    delivered = next(e for e in events if e.get("decision") == "delivered")
    semantic_map = robot.semantic_map
    top = semantic_map.entity(target)
    assert delivered["position"][2] == pytest.approx(top.pose.z + top.size.height / 2)
    sim = robot.sim
    (cup,) = sim.world.objects.values()
    rest = cup.EvalPoseInWorld(sim.plant_context).translation()  # where it stands once the robot has let go
    np.testing.assert_allclose(rest, delivered["position"], atol=0.01)
    assert sim.world.furniture_joints == {}  # it searches no inside: its world has every door and drawer fixed closed
    x, y, _ = sim.world.object_specs["cup"].position
    counter = semantic_map.entity(source)
    assert point_in_box(x, y, counter.pose, counter.size)  # it stood on the other counter
    assert point_in_box(rest[0], rest[1], top.pose, top.size)
