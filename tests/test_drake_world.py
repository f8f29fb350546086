"""The PR2 models and the worlds generated from maps load offline."""
from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

pytest.importorskip("pydrake")
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402

from executive.drake.models import ModelError, add_pr2  # noqa: E402
from executive.drake.world import build_world  # noqa: E402
from executive.contract.world_spec import WorldObject  # noqa: E402
from tests.small_building import small_building  # noqa: E402

pytestmark = pytest.mark.drake

ARM = ("shoulder_pan", "shoulder_lift", "upper_arm_roll", "elbow_flex", "forearm_roll", "wrist_flex", "wrist_roll")
CHECKED = ["torso_lift_joint", "head_pan_joint", "head_tilt_joint", *(f"{s}_{j}_joint" for s in "rl" for j in ARM)]


def _plant(drake_models=None) -> tuple[MultibodyPlant, object]:
    plant = MultibodyPlant(0.01)
    instance = add_pr2(plant, drake_models)
    plant.Finalize()
    return plant, instance


def test_network_is_off_for_these_tests():
    assert os.environ.get("DRAKE_ALLOW_NETWORK") == "none"


def test_project_pr2_has_drakes_joint_names_axes_and_limits(drake_models_path):
    reference = ET.parse(drake_models_path / "pr2_description/urdf/pr2_simplified.urdf").getroot()
    plant, instance = _plant()
    for name in CHECKED:
        ref = reference.find(f"joint[@name='{name}']")
        joint = plant.GetJointByName(name, instance)
        axis = np.array([float(v) for v in ref.find("axis").get("xyz").split()])
        np.testing.assert_allclose(joint.revolute_axis() if hasattr(joint, "revolute_axis") else
                                   joint.translation_axis(), axis, err_msg=name)
        limit = ref.find("limit")
        if ref.get("type") != "continuous":
            assert math.isclose(joint.position_lower_limits()[0], float(limit.get("lower")), abs_tol=1e-6), name
            assert math.isclose(joint.position_upper_limits()[0], float(limit.get("upper")), abs_tol=1e-6), name


def test_project_pr2_has_a_real_pr2s_proportions():
    plant, instance = _plant()
    context = plant.CreateDefaultContext()
    pose = lambda frame: plant.GetFrameByName(frame, instance).CalcPoseInWorld(context)  # noqa: E731
    for side, y in (("r", -0.188), ("l", 0.188)):
        shoulder = pose(f"{side}_shoulder_pan_link").translation()
        tool = pose(f"{side}_gripper_tool_frame").translation()
        assert math.isclose(shoulder[1], y, abs_tol=1e-9)
        assert math.isclose(np.linalg.norm(tool - shoulder), 1.0, abs_tol=0.01)  # the arm straight out
    camera = pose("high_def_optical_frame").rotation().matrix()
    np.testing.assert_allclose(camera[:, 2], [1, 0, 0], atol=1e-9)  # optical z looks forward
    np.testing.assert_allclose(camera[:, 1], [0, 0, -1], atol=1e-9)  # optical y points down
    assert [plant.get_joint(j).name() for j in plant.GetJointIndices(instance)][:4] == ["z", "x", "y", "theta"]


def test_drakes_pr2_loads_from_a_local_folder_with_a_vertical_joint(drake_models_path):
    plant, instance = _plant(drake_models_path)
    for name in ("z", "x", "y", "theta", "r_gripper_tool_frame", "l_gripper_tool_frame", "high_def_optical_frame"):
        assert plant.HasJointNamed(name, instance) or plant.HasFrameNamed(name, instance), name
    assert plant.GetJointByName("z", instance).translation_axis().tolist() == [0.0, 0.0, 1.0]


def test_missing_drake_models_folder_is_a_clear_error(tmp_path):
    with pytest.raises(ModelError, match="no Drake PR2 here"):
        add_pr2(MultibodyPlant(0.01), tmp_path)


def _build(semantic_map, objects=()):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.01, discrete_contact_approximation="sap"), builder)
    return build_world(plant, semantic_map, list(objects))


def test_small_world_has_a_car_per_shaft_spanning_its_floors_and_free_objects():
    cup = WorldObject("cup-a", "Cup", (3.0, 6.8, 0.75), logo="orbit")
    world = _build(small_building(), [cup])
    (car,) = world.cars.values()
    assert car.floor_z == {1: 0.0, 2: 3.0}
    assert car.joint.position_upper_limits()[0] >= 3.0 and car.joint.position_lower_limits()[0] <= 0.0
    assert world.plant.GetBodyByName("body", world.plant.GetModelInstanceByName("cup-a")).is_floating_base_body()
    assert set(world.welds) == {("cup-a", "r"), ("cup-a", "l")}


def test_default_building_world_loads_offline():
    maps = pytest.importorskip("knowledge.maps")
    semantic_map = maps.load_map(None)
    world = _build(semantic_map, [WorldObject("sandwich", "Sandwich", (5.0, 5.0, 0.75))])
    assert sorted(g.floor_z for g in world.levels.values()) == [0.0, 3.0, 6.0]
    assert len(world.cars) == len({e.shaft for e in semantic_map.elevators})
    for car in world.cars.values():
        assert sorted(car.floor_z.values()) == [0.0, 3.0, 6.0]
    assert all(g.walls and g.slabs for g in world.levels.values())


def test_the_default_building_is_anchored_to_the_world():
    """Its slabs, walls and furniture on the world body, where SceneGraph neither re-poses them at each step nor
    tests them against each other (the cost of a driving step in the default building); the KnowRob kitchens'
    likewise, doors and drawers and all (tests/test_knowrob_worlds_drake.py)."""
    maps = pytest.importorskip("knowledge.maps")
    world = _build(maps.load_map(None))
    plant = world.plant
    assert not plant.HasBodyNamed("building")
    anchored = plant.GetCollisionGeometriesForBody(plant.world_body())
    assert set(world.walls) <= set(anchored) and len(anchored) > len(world.walls)  # the furniture's too


def test_the_default_buildings_containers_move_only_in_a_world_that_opens_them():
    """Kestrel Hall's refrigerators, lockers and kitchen cupboards: built `articulated`, each door on its joint with
    its detent holding it and its container's boards anchored; built for a mission that opens none, the same boards
    (the doors' too, where they stand closed) on the world body and no joint at all: nothing the simulation steps."""
    from knowledge.maps import load_map

    semantic_map = load_map(None)
    parts = {part.name for piece in semantic_map.furniture for part in piece.parts}
    assert len(parts) == 16
    moving = _build(semantic_map)
    assert set(moving.furniture_joints) == set(moving.detents) == parts
    anchored = set(moving.plant.GetCollisionGeometriesForBody(moving.plant.world_body()))
    shells = {g for (piece, part, _), g in moving.boards.items() if part == "" and piece.endswith(("fridge", "lockers", "cupboard"))}
    assert shells and shells <= anchored
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.01, discrete_contact_approximation="sap"), builder)
    fixed = build_world(plant, semantic_map, [], articulated=False)
    assert fixed.furniture_joints == {} and fixed.detents == {} and fixed.holds == {}
    assert set(fixed.boards) == set(moving.boards)  # every board, each part's where it stands closed
    assert set(fixed.boards.values()) <= set(plant.GetCollisionGeometriesForBody(plant.world_body()))
    assert plant.num_positions() == moving.plant.num_positions() - len(parts)


def test_imported_knowrob_map_world_loads(eng2_map_path):
    maps = pytest.importorskip("knowledge.maps")
    semantic_map = maps.load_map(eng2_map_path)
    world = _build(semantic_map)
    assert len(world.levels) == len(semantic_map.levels) and world.cars
    seventh = next(g for name, g in world.levels.items() if name.endswith("7f"))
    assert any(d.source.startswith("generated:") for d in seventh.doorways)  # eng2 gives few doors
