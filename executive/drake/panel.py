"""Pressing an elevator's call panel with the free arm: what the elevator rider is given of the arms.

The arm's motions touch nothing but the panel: with kinematic transit they are set along their references where
nothing is near (executive/drake/transit.py joint_motion), and the press itself, in the wall's reach, is stepped.

Planar two-link inverse kinematics in the vertical plane through the shoulder: the panel is in front of
the robot, so the shoulder's pan aims the arm, its lift and the elbow reach distance and height.
"""
from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from executive.contract.results import FailureReason
from executive.drake.actions import ActionFailure, Steps, move_joints
from executive.drake.simulation import Simulation
from executive.drake.world import TUCK

PRESS_DEPTH = 0.08  # m the finger tips travel from in front of the panel onto it


class PanelPresser:
    """Reaches a call panel with whichever arm holds nothing (`holding_arm` says which holds something)."""

    def __init__(self, sim: Simulation, holding_arm: Callable[[], str | None]):
        self.sim, self._holding_arm = sim, holding_arm

    def free_arm(self) -> str:
        """The arm that presses: the right one unless it holds something."""
        return "l" if self._holding_arm() == "r" else "r"

    def configuration(self, point: Sequence[float], arm: str = "r", short_by: float = 0.0) -> dict[str, float]:
        """Arm joints that put the tool frame on `point` (minus `short_by` along the reach), wrist straight."""
        plant, context = self.sim.plant, self.sim.plant_context
        instance = self.sim.world.robot
        frame = lambda name: plant.GetFrameByName(f"{arm}_{name}", instance)  # noqa: E731
        base = plant.GetFrameByName("base_link", instance).CalcPoseInWorld(context)
        pan_origin = frame("shoulder_pan_link").CalcPoseInWorld(context).translation()
        lift_offset = frame("shoulder_lift_link").CalcPose(context, frame("shoulder_pan_link")).translation()[0]
        upper = frame("elbow_flex_link").CalcPose(context, frame("shoulder_lift_link")).translation()[0]
        lower = (frame("wrist_flex_link").CalcPose(context, frame("elbow_flex_link")).translation()[0]
                 + frame("gripper_tool_frame").CalcPose(context, frame("wrist_flex_link")).translation()[0])
        v = base.rotation().inverse() @ (np.asarray(point, dtype=float) - pan_origin)
        pan = math.atan2(v[1], v[0])
        d, h = math.hypot(v[0], v[1]) - lift_offset, v[2]
        r = math.hypot(d, h) - short_by
        if r > upper + lower - 1e-3:
            raise ActionFailure(FailureReason.UNREACHABLE, f"panel at {tuple(round(c, 2) for c in point)} is "
                                                           f"{r:.2f} m from the shoulder, the arm reaches "
                                                           f"{upper + lower:.2f} m")
        bend = math.acos(np.clip((r * r - upper * upper - lower * lower) / (2 * upper * lower), -1.0, 1.0))
        elevation = math.atan2(h, d) - math.atan2(lower * math.sin(bend), upper + lower * math.cos(bend))
        joints = {"shoulder_pan_joint": pan, "shoulder_lift_joint": -elevation, "upper_arm_roll_joint": 0.0,
                  "elbow_flex_joint": -bend, "forearm_roll_joint": 0.0, "wrist_flex_joint": 0.0,
                  "wrist_roll_joint": 0.0}
        return {f"{arm}_{name}": q for name, q in joints.items()}

    def press(self, panel: Sequence[float], lo: float, hi: float, arm: str = "r") -> Steps:
        """Reach the call panel with the fingertips, press, and fold the arm again."""
        sim, span = self.sim, hi - lo
        ready = self.configuration(panel, arm, short_by=PRESS_DEPTH)
        pressed = self.configuration(panel, arm)
        yield from move_joints(sim, ready, 1.5, lo, lo + 0.35 * span, message="reaching for the call panel",
                               transit=True)
        yield from move_joints(sim, pressed, 0.6, lo + 0.35 * span, lo + 0.55 * span, settle=0.4, message="pressing",
                               transit=True)
        yield from move_joints(sim, ready, 0.6, lo + 0.55 * span, lo + 0.7 * span, settle=0.0, transit=True)
        tuck = {name: q for name, q in TUCK.items() if name.startswith(f"{arm}_")}
        return (yield from move_joints(sim, tuck, 1.5, lo + 0.7 * span, hi, message="folding the arm", transit=True))
