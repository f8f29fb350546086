"""The robot profile's numbers agree with the robot model they describe (drake_models/pr2/pr2.urdf)."""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from knowledge.robot_profile import PR2

URDF = Path(__file__).resolve().parents[1] / "drake_models" / "pr2" / "pr2.urdf"


def test_footprint_is_the_base_collision_box():
    root = ET.parse(URDF).getroot()
    base = next(link for link in root.iter("link") if link.get("name") == "base_link")
    length, width, height = (float(v) for v in base.find("collision/geometry/box").get("size").split())
    assert (PR2.footprint.length, PR2.footprint.width) == pytest.approx((length, width))
    above_footprint = float(next(j for j in root.iter("joint") if j.get("name") == "base_footprint_joint")
                            .find("origin").get("xyz").split()[2])
    box_centre = float(base.find("collision/origin").get("xyz").split()[2])
    assert PR2.footprint.height == pytest.approx(above_footprint + box_centre + height / 2, abs=0.005)


def test_derived_figures():
    assert PR2.footprint.circumscribed_radius == pytest.approx(math.hypot(0.668, 0.668) / 2)
    assert PR2.footprint.symmetry == pytest.approx(math.pi / 2)
    assert PR2.place_standoff == pytest.approx(0.45)
    assert PR2.min_door_width < 0.85  # the doors the issue asks the robot to pass


@pytest.mark.drake
def test_arm_and_camera_numbers_match_the_kinematics():
    import numpy as np
    from pydrake.multibody.plant import MultibodyPlant

    from executive.drake.models import add_pr2

    plant = MultibodyPlant(0.0)
    add_pr2(plant)
    plant.Finalize()
    context = plant.CreateDefaultContext()
    plant.GetJointByName("torso_lift_joint").set_translation(context, 0.0)

    def at(frame: str) -> np.ndarray:
        return plant.GetFrameByName(frame).CalcPoseInWorld(context).translation()

    shoulder, tool = at("r_shoulder_lift_link"), at("r_gripper_tool_frame")  # the arm stretched out ahead
    assert tuple(shoulder[:2]) == pytest.approx(PR2.arm.shoulder_xy, abs=1e-3)
    assert shoulder[2] == pytest.approx(PR2.arm.shoulder_height, abs=1e-3)
    assert float(np.linalg.norm(tool - shoulder)) == pytest.approx(PR2.arm.reach, abs=2e-3)
    elbow, wrist = at("r_elbow_flex_link"), at("r_wrist_flex_link")
    assert float(np.linalg.norm(elbow - shoulder)) == pytest.approx(PR2.arm.upper_arm, abs=1e-3)
    assert float(np.linalg.norm(wrist - elbow)) == pytest.approx(PR2.arm.forearm, abs=1e-3)
    elbow_flex = plant.GetJointByName("r_elbow_flex_joint")
    assert (elbow_flex.position_lower_limits()[0], elbow_flex.position_upper_limits()[0]) == \
        pytest.approx((-PR2.arm.elbow_flex_limit, 0.0), abs=1e-4)
    torso = plant.GetJointByName("torso_lift_joint")
    assert (torso.position_lower_limits()[0], torso.position_upper_limits()[0]) == pytest.approx(PR2.arm.torso_travel)


def test_palm_height_is_the_models():
    """The side grasp's lowest hold (executive.drake.object_classes.LOWEST_SIDE_GRASP) depends on the palm's height."""
    urdf = ET.parse(URDF)
    for arm in ("r", "l"):
        box = urdf.find(f"./link[@name='{arm}_gripper_palm_link']/visual/geometry/box")
        assert float(box.get("size").split()[2]) == pytest.approx(PR2.arm.palm_height)
