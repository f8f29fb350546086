"""The cup mission with the cup inside a closed container (the maps read from ../shared/data/knowrob/maps): in the
TUM kitchen behind door10 of cupboard7, between a mug and a bowl (scenarios/tum_kitchen_cupboard_cup_mission.yaml), and
in the CCRL kitchen in the tray of the drawer Door118 (scenarios/ccrl2_kitchen_drawer_cup_mission.yaml). No cup is
known; commonsense searches the tops and then the containers' insides (search_insides), opening each as far as the
camera needs; the cup is found, taken out, the part closed again and the cup put down on another top. Every door and
drawer stands closed at the end. Real Drake backend (slow)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pydrake")
from executive.drake.opener import OPENING_STEPS  # noqa: E402
from tests.drake_helpers import run_keeping_robot  # noqa: E402
from executive.mission.scenario import load_scenario  # noqa: E402
from knowledge.relations import point_in_box  # noqa: E402
from tiny_world import clean_blackboard  # noqa: F401, E402

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"

pytestmark = [pytest.mark.drake, pytest.mark.shared_data]

# scenario -> (the inside the cup is in, the part that closes it, the top it goes to, what else stands in there)
MISSIONS = {"tum_kitchen_cupboard_cup_mission": ("door10-inside", "door10", "cupboard9", ("mug", "bowl")),
            "ccrl2_kitchen_drawer_cup_mission": ("Door118-inside", "Door118", "CounterTop208", ())}


@pytest.mark.parametrize("name", MISSIONS)
def test_the_cup_in_a_closed_container_is_found_after_opening_taken_out_delivered_and_the_part_closed(tmp_path, name):
    from conftest import shared_file

    inside, part, target, others = MISSIONS[name]
    scenario = load_scenario(SCENARIOS / f"{name}.yaml")
    shared_file("knowrob/maps/" + scenario.map_path.name)
    report, robot = run_keeping_robot(scenario, tmp_path)
    assert report.success, report.failure
    (found,) = [a for a in report.attempts if a.outcome == "found"]
    assert found.candidate == inside
    events = [json.loads(line) for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    opened = [e for e in events if e.get("decision") == "opened"]
    closed = [e for e in events if e.get("decision") == "closed"]
    assert [e["part"] for e in opened if e["candidate"] == inside] == [part]
    assert {e["part"] for e in opened} <= {e["part"] for e in closed}  # what it opened it closed again
    sim, containers = robot.sim, robot.containers
    for part, joint in sim.world.furniture_joints.items():  # every door and drawer stands closed again
        resolution = joint.position_upper_limits()[0] / 2 ** OPENING_STEPS
        assert abs(joint.GetOnePosition(sim.plant_context)) <= resolution, part
    assert containers.open_parts() == [] or all(abs(containers.opening(p)) <= 0.03 for p in containers.open_parts())
    cup = sim.world.objects["cup"]
    rest = cup.EvalPoseInWorld(sim.plant_context).translation()
    delivered = next(e for e in events if e.get("decision") == "delivered")
    np.testing.assert_allclose(rest, delivered["position"], atol=0.01)
    top = robot.semantic_map.entity(target)
    assert point_in_box(rest[0], rest[1], top.pose, top.size)
    for other in others:  # the others stay where they stood, in the cupboard
        spec = sim.world.object_specs[other]
        at = sim.world.objects[other].EvalPoseInWorld(sim.plant_context).translation()
        np.testing.assert_allclose(at, spec.position, atol=0.02)
