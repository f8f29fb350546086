"""Joint-level motions of the PR2's arms, grippers and torso lift, at the joints' speed limits (the model's):
what the arm's grasp, carry and put-down (arm.py, carry.py) are made of."""
from __future__ import annotations

from typing import Sequence

import numpy as np

from executive.drake.actions import Steps, move_joints, succeeded
from executive.drake.models import ARM_JOINTS
from executive.drake.simulation import Simulation
from executive.drake.world import TUCK

ARM_SEGMENT_TIME = 1.5  # s per configuration of a planned arm trajectory, at least
VIA_SEGMENT_TIME = 0.6  # s per via point between a plan and the carry posture, at least
SETTLE_TIME = 0.3  # s a planned arm configuration is held before what follows
ARM_TOLERANCE = 0.01  # rad: an arm motion is over once every joint is this near its target
GRIPPER_TIME = 0.6
TORSO_JOINT = "torso_lift_joint"


class ArmMotion:
    def __init__(self, sim: Simulation):
        self.sim = sim

    def arm_targets(self, arm: str, configuration: Sequence[float]) -> dict[str, float]:
        return {f"{arm}_{name}": float(q) for name, q in zip(ARM_JOINTS, configuration)}

    def gripper(self, arm: str, fraction: float) -> dict[str, float]:
        """Finger targets for an opening between 0 (closed) and 1 (fully open)."""
        plant, robot = self.sim.plant, self.sim.world.robot
        targets = {}
        for name in self.sim.robot_reference.joint_names:
            if name.startswith(f"{arm}_gripper_") and "finger" in name:
                joint = plant.GetJointByName(name, robot)
                lo, hi = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
                targets[name] = lo + fraction * (hi - lo)
        return targets

    def run_arm(self, arm: str, configurations: Sequence[Sequence[float]], lo: float, hi: float,
                via: bool = False) -> Steps:
        """Through each configuration in turn, each segment taking ARM_SEGMENT_TIME (VIA_SEGMENT_TIME for
        via points) or as long as the joints' speed limits need, and until the arm has arrived there (what
        follows, a grasp or a drive, assumes it has); a plan's configurations are also given time to settle."""
        n = max(len(configurations), 1)
        for k, configuration in enumerate(configurations):
            targets = self.arm_targets(arm, configuration)
            duration = self.segment_time(targets, VIA_SEGMENT_TIME if via else ARM_SEGMENT_TIME)
            yield from move_joints(self.sim, targets, duration, lo + (hi - lo) * k / n, lo + (hi - lo) * (k + 1) / n,
                                   settle=0.0 if via else SETTLE_TIME, message="moving the arm",
                                   tolerance=ARM_TOLERANCE)
        return succeeded()

    def segment_time(self, targets: dict[str, float], at_least: float) -> float:
        """How long moving the joints to `targets` takes at their speed limits, or `at_least`."""
        return max([at_least] + [abs(q - self.sim.joint_position(name)) / self.speed_limit(name)
                                 for name, q in targets.items()])

    def speed_limit(self, joint_name: str) -> float:
        return float(self.sim.plant.GetJointByName(joint_name, self.sim.world.robot).velocity_upper_limits()[0])

    def tuck(self, arm: str, lo: float, hi: float) -> Steps:
        tuck = [TUCK[f"{arm}_{name}"] for name in ARM_JOINTS]
        return (yield from self.run_arm(arm, [tuck], lo, hi))

    def move_torso(self, height: float, lo: float, hi: float, also: dict[str, float], at_least: float = 0.0) -> Steps:
        """Drive the torso to `height` at the lift joint's speed limit (the model's) while the joints in
        `also` move to their targets; the lift is slow, so the arm's first move goes along with it."""
        targets = {TORSO_JOINT: height, **also}
        moving = [name for name in targets if "finger" not in name]  # fingers stop where the object is
        return (yield from move_joints(self.sim, targets, self.segment_time(targets, at_least), lo, hi,
                                       message=f"moving the torso to {height:.2f} m", tolerance=ARM_TOLERANCE,
                                       waited_for=moving))

    def tool_position(self, arm: str) -> np.ndarray:
        frame = self.sim.plant.GetFrameByName(f"{arm}_gripper_tool_frame", self.sim.world.robot)
        return frame.CalcPoseInWorld(self.sim.plant_context).translation()

    def configuration(self, arm: str) -> tuple[float, ...]:
        return tuple(self.sim.joint_position(f"{arm}_{name}") for name in ARM_JOINTS)
