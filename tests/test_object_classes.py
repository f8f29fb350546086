"""The object-class registry (executive/drake/object_classes.py): one entry per class; every class detected
on rendered images alone and told apart from the others; grasps of the class's kind planned by Drake's IK."""
from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from executive.drake.object_classes import CLASSES, SIDE, TOP, detected_classes, object_class, up_in_tool
from executive.drake.object_models import ObjectModelError
from executive.contract.world_spec import WorldObject
from knowledge.ontology import CLASS_PARENTS
from tests.drake_helpers import EVERY_CLASS_ON_A_TABLE as OBJECTS, TABLETOP_HEIGHT as TABLE_TOP



def test_every_registered_class_is_an_ontology_class_with_one_entry():
    assert set(CLASSES) == {"Cup", "Sandwich", "DrinkingMug", "Bowl-Eating", "Kettle", "Tray"}
    assert set(CLASSES) <= set(CLASS_PARENTS)
    assert {o.object_class for o in OBJECTS} == set(CLASSES)  # the scenes below show every class


def test_every_registered_class_has_its_measured_detection_rates_in_the_robot_profile():
    """The miss model (how much a look that saw nothing says) reads the class's own rates, not the mean of
    the others'."""
    from knowledge.robot_profile import PR2

    assert set(CLASSES) <= set(PR2.detection.rates)
    assert PR2.detection.rate("Bowl-Eating", 2.5) == 0.0 < PR2.detection.rate("Kettle", 3.5)


def test_a_class_with_no_entry_is_refused_in_one_line():
    with pytest.raises(ObjectModelError) as error:
        object_class("Knife")
    assert str(error.value) == ("no model of class 'Knife' (known: Cup, Sandwich, DrinkingMug, Bowl-Eating, "
                                "Kettle, Tray)")


def test_a_query_accepts_the_registered_subclasses_by_the_ontology():
    assert detected_classes("Cup") == ["Cup", "DrinkingMug"]  # DrinkingMug is a Cup
    assert detected_classes("DrinkingMug") == ["DrinkingMug"]  # a cup is no mug
    assert detected_classes("Bowl-Eating") == ["Bowl-Eating"]


def test_flat_and_knobbed_classes_are_grasped_from_above_upright():
    assert {name for name, entry in CLASSES.items() if entry.grasp.kind == TOP} == {"Bowl-Eating", "Kettle", "Tray"}
    for entry in CLASSES.values():
        rpy, offset = entry.grasp.object_in_tool()
        roll, pitch, _ = rpy
        # the object's z axis, expressed in the tool frame, is the tool's up axis
        z_in_tool = np.array([math.sin(pitch) * math.cos(roll), -math.sin(roll), math.cos(pitch) * math.cos(roll)])
        np.testing.assert_allclose(z_in_tool, up_in_tool(entry.grasp.kind), atol=1e-12)
        # the bottom is the grasp height below the tool frame, along that axis
        np.testing.assert_allclose(offset, -entry.grasp.height * np.asarray(up_in_tool(entry.grasp.kind)), atol=1e-12)
        assert 0.0 < entry.grasp.height <= entry.extent.height


# -- rendered scenes ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def scene():
    from benchmarks import support as bench_support

    assert bench_support.TABLE_TOP == TABLE_TOP
    return bench_support.build_tabletop_scene(OBJECTS)


@pytest.fixture(scope="module")
def perceiver():
    from executive.drake.perception import Perceiver

    return Perceiver()


def _centre(obj: WorldObject) -> np.ndarray:
    return np.array(obj.position) + [0.0, 0.0, object_class(obj.object_class).extent.height / 2]


@pytest.mark.drake
@pytest.mark.parametrize("distance,azimuth", [(0.9, 0.0), (1.3, 0.35), (1.6, -0.3), (2.1, 0.2)])
@pytest.mark.parametrize("query_class", list(CLASSES))
def test_each_class_is_found_where_it_stands_and_no_other_is_taken_for_it(scene, perceiver, query_class, distance,
                                                                           azimuth):
    """All six classes on one table, seen from 0.9 to 2.1 m (at 2.1 m the bowl measured too small before its size
    was judged with a pixel's slack): a query finds the objects of its class (and, for Cup, the mug, which is a
    Cup) within 2 cm of where they stand, and nothing else: the others are not mistaken for it."""
    from benchmarks.support import head_view
    from executive.contract.robot import SEARCH, ObjectQuery

    scene.point_camera(head_view((0.9, 0.0, TABLE_TOP + 0.06), distance, azimuth=azimuth))
    frame = scene.capture(SEARCH)
    detections = perceiver.detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC, ObjectQuery(query_class),
                                  read_logos=False)
    wanted = [o for o in OBJECTS if o.object_class in detected_classes(query_class)]
    assert sorted(d.object_class for d in detections) == sorted(o.object_class for o in wanted)
    for obj in wanted:
        (found,) = [d for d in detections if d.object_class == obj.object_class]
        assert math.dist(found.position[:2], obj.position[:2]) < 0.02, (obj.name, found.position)
        assert abs(found.position[2] - _centre(obj)[2]) < 0.02, (obj.name, found.position)
        if object_class(obj.object_class).grasp.aligned:  # its heading, which the hand turns to (a tray's length)
            assert _half_turn_apart(found.yaw, obj.yaw) < 0.05, (obj.name, found.yaw, obj.yaw)


def _half_turn_apart(a: float, b: float) -> float:
    """How far apart two headings of a shape that looks the same turned half a turn are (rad)."""
    return abs(math.remainder(a - b, math.pi))


@pytest.mark.drake
def test_a_class_coloured_box_of_the_wrong_shape_is_not_the_class(perceiver):
    """Shape, not colour alone: boxes in each new class's glaze, a hand's size, are no objects of the class."""
    from benchmarks import support as bench_support
    from executive.drake import kitchenware_detectors as kd, kitchenware_models as km
    from benchmarks.support import head_view
    from executive.contract.robot import SEARCH, ObjectQuery
    from knowledge.model import Pose, Size

    glazes = {"DrinkingMug": km.MUG.glaze_rgb, "Bowl-Eating": km.BOWL.glaze_rgb, "Kettle": km.KETTLE.glaze_rgb,
              "Tray": km.TRAY.glaze_rgb}
    decoys = [(Pose(0.85, -0.3 + 0.2 * k, TABLE_TOP + 0.03), Size(0.12, 0.12, 0.06), (*(c / 255 for c in rgb), 1.0))
              for k, rgb in enumerate(glazes.values())]
    boxes = bench_support.build_tabletop_scene([], decoys)
    boxes.point_camera(head_view((0.85, 0.0, TABLE_TOP + 0.03), 1.0))
    frame = boxes.capture(SEARCH)
    hsv = cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2HSV)
    for band in (kd.MUG_GLAZE, kd.BOWL_GLAZE, kd.KETTLE_GLAZE, kd.TRAY_GLAZE):  # each box is in view, in its band
        assert cv2.inRange(hsv, np.array(band[0], np.uint8), np.array(band[1], np.uint8)).sum() / 255 > 500, band
    for object_class_name in glazes:
        assert perceiver.detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC,
                                ObjectQuery(object_class_name)) == [], object_class_name


@pytest.mark.drake
@pytest.mark.parametrize("name", list(CLASSES))
def test_the_grasp_ik_holds_each_class_its_own_way(name):
    """Drake's IK plans the class's grasp at its grasp point on the benchmark table: a side grasp with the tool's
    z axis up and its x axis level, a top grasp with the tool's x axis pointing down, the pre-grasp above; an
    aligned grasp (the tray) with the hand turned so that the object, held as the weld holds it, lies along
    the heading its detector measured."""
    from pydrake.math import RollPitchYaw, RotationMatrix

    from benchmarks import support as bench_support
    from executive.drake.grasp_planner import GraspPlanner

    planner = GraspPlanner(seed=0)
    entry = object_class(name)
    centre = (0.7, -0.2, TABLE_TOP + entry.extent.height / 2)
    target = entry.grasp_point(centre)
    heading = 0.7 if entry.grasp.aligned else None  # as the detector measured it
    result = planner.plan_with_torso((0.0, 0.0, 0.0, 0.0), target, [bench_support.benchmark_table()], "r",
                                     kind=entry.grasp.kind, heading=heading)
    assert result.plan is not None, result.message
    plan = result.plan
    tool = planner.plant.GetFrameByName("r_gripper_tool_frame")
    poses = []
    for q in plan.joint_trajectory:
        planner.tool_position((0.0, 0.0, 0.0, 0.0), plan.torso, q, "r")  # sets the planner's context
        poses.append(tool.CalcPoseInWorld(planner._plant_context))
    grasp, pregrasp = poses[-1], poses[0]
    np.testing.assert_allclose(grasp.translation(), target, atol=0.005)
    up = grasp.rotation().matrix() @ np.asarray(up_in_tool(entry.grasp.kind))
    assert up[2] > math.cos(planner.settings.vertical_tolerance) - 1e-3
    if entry.grasp.kind == SIDE:
        assert abs(grasp.rotation().matrix()[2, 0]) < 0.2  # the approach is level
    else:
        assert pregrasp.translation()[2] - grasp.translation()[2] == pytest.approx(planner.settings.pregrasp_offset,
                                                                                   abs=0.01)
    if heading is not None:  # the hand turned to it: the object, held as the weld holds it, lies along it
        rpy, _ = entry.grasp.object_in_tool()
        x_in_tool = RotationMatrix(RollPitchYaw(*rpy)).matrix()[:, 0]
        along = grasp.rotation().matrix() @ x_in_tool
        # within the hand's allowed turn from the heading, plus what its allowed tilt adds to the projection
        assert _half_turn_apart(math.atan2(along[1], along[0]), heading) < 2 * planner.settings.vertical_tolerance
