"""Riding an elevator: pick a shaft, press the call panel, enter the car, ride on its joint, step out.

With several shafts serving both floors, the ride takes the cheapest reachable one: the planned path
to its press pose on this floor plus, when the caller says where it is going, the path from its exit
to that goal on the other floor. A shaft whose approach fails before the robot is in the car (no
path, blocked, the panel out of reach) gives way to the next.

While the robot stands on a floor its vertical joint `z` is held there by its PD actuator. For the
ride a coupler constraint ties it to the car's prismatic joint, so the car carries the robot (and
whatever the gripper holds) through the shaft; the robot's own z reference follows the same
schedule so its actuator never pulls against the constraint. (Joint locking would be the natural
alternative, but drake 1.51 crashes stepping SAP with locked joints while contacts are present.)
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

from executive.drake.actions import SLICE, ActionFailure, Steps, move_joints, running, succeeded
from executive.drake.navigation import base_state, drive, drive_straight
from executive.drake.world import TUCK, ElevatorCar
from executive.contract.robot import PlanarPose
from executive.contract.results import FailureReason
from knowledge.building_geometry import Rect, ShaftEntrance, elevator_rect, shaft_entrance
from knowledge.model import Elevator
from knowledge.robot_profile import PR2, Footprint

if TYPE_CHECKING:
    from executive.drake.robot import DrakeRobot

LOG = logging.getLogger(__name__)

CAR_SPEED = 0.6  # m/s
PRESS_DEPTH = 0.08  # m the finger tips travel from in front of the panel onto it
WAIT_OUTSIDE = 1.1  # m in front of the entrance


@dataclass(frozen=True)
class Approach:
    """Where things are around one elevator door, in the building frame."""

    elevator: Elevator
    shaft: Rect
    entrance: ShaftEntrance
    panel: tuple[float, float, float]

    @property
    def heading_out(self) -> float:
        return self.entrance.heading_out

    def outside(self, distance: float = WAIT_OUTSIDE) -> tuple[float, float]:
        (nx, ny), doorway = self.entrance.outward, self.entrance.doorway
        return (doorway.x + distance * nx, doorway.y + distance * ny)

    def press_pose(self, arm: str, outline: Footprint = PR2.footprint) -> tuple[float, float, float]:
        """Base pose facing the panel with the pressing arm's shoulder in line with it, `PR2.panel_reach`
        from the wall, or farther where the robot's outline (an arm holding something out in front)
        would not leave its margin to the wall."""
        shoulder = abs(PR2.arm.shoulder_xy[1]) * (1 if arm == "r" else -1)
        reach = max(PR2.panel_reach, outline.offset[0] + outline.length / 2 + outline.margin)
        return self.entrance.press_pose(self.panel[:2], shoulder, reach)


def approach(robot: "DrakeRobot", elevator: Elevator) -> Approach:
    geometry = robot.sim.world.levels[elevator.level]
    entrance = shaft_entrance(elevator, geometry.bounds)
    panel = elevator.panel or entrance.call_panel(geometry.floor_z)
    return Approach(elevator, elevator_rect(elevator), entrance, (panel.x, panel.y, panel.z))


def press_configuration(robot: "DrakeRobot", point: Sequence[float], arm: str = "r",
                        short_by: float = 0.0) -> dict[str, float]:
    """Arm joints that put the tool frame on `point` (minus `short_by` along the reach), wrist straight.

    Planar two-link inverse kinematics in the vertical plane through the shoulder: the panel is
    in front of the robot, so pan aims the arm, lift and elbow reach distance and height.
    """
    plant, context = robot.sim.plant, robot.sim.plant_context
    instance = robot.sim.world.robot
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
                                                       f"{r:.2f} m from the shoulder, the arm reaches {upper + lower:.2f} m")
    bend = math.acos(np.clip((r * r - upper * upper - lower * lower) / (2 * upper * lower), -1.0, 1.0))
    elevation = math.atan2(h, d) - math.atan2(lower * math.sin(bend), upper + lower * math.cos(bend))
    joints = {"shoulder_pan_joint": pan, "shoulder_lift_joint": -elevation, "upper_arm_roll_joint": 0.0,
              "elbow_flex_joint": -bend, "forearm_roll_joint": 0.0, "wrist_flex_joint": 0.0, "wrist_roll_joint": 0.0}
    return {f"{arm}_{name}": q for name, q in joints.items()}


def press_panel(robot: "DrakeRobot", panel: Sequence[float], lo: float, hi: float, arm: str = "r") -> Steps:
    """Reach the call panel with the fingertips, press, and fold the arm again."""
    sim, span = robot.sim, hi - lo
    ready = press_configuration(robot, panel, arm, short_by=PRESS_DEPTH)
    pressed = press_configuration(robot, panel, arm)
    yield from move_joints(sim, ready, 1.5, lo, lo + 0.35 * span, message="reaching for the call panel")
    yield from move_joints(sim, pressed, 0.6, lo + 0.35 * span, lo + 0.55 * span, settle=0.4, message="pressing")
    yield from move_joints(sim, ready, 0.6, lo + 0.55 * span, lo + 0.7 * span, settle=0.0)
    tuck = {name: q for name, q in TUCK.items() if name.startswith(f"{arm}_")}
    return (yield from move_joints(sim, tuck, 1.5, lo + 0.7 * span, hi, message="folding the arm"))


def move_car(robot: "DrakeRobot", car: ElevatorCar, to_z: float, lo: float, hi: float, carry_robot: bool) -> Steps:
    """Run the car to `to_z`; with carry_robot the robot's z is coupled to it for the trip."""
    sim = robot.sim
    plant, context = sim.plant, sim.plant_context
    reference = sim.car_references[car.shaft]
    start_z = car.joint.get_translation(context)
    duration = abs(to_z - start_z) / CAR_SPEED + 0.5
    reference.start_at(sim.time)
    end = reference.append(duration, {car.joint.name(): to_z}) + 0.5
    if carry_robot:
        sim.robot_reference.start_at(sim.time)
        sim.robot_reference.append(duration, {"z": to_z})
        plant.SetConstraintActiveStatus(context, car.coupler, True)
    start = sim.time
    while sim.time < end:
        sim.advance(min(SLICE, end - sim.time))
        yield running(lo + (hi - lo) * (sim.time - start) / (end - start), f"car at z={car.joint.get_translation(context):.2f}")
    if carry_robot:
        plant.SetConstraintActiveStatus(context, car.coupler, False)
    arrived = car.joint.get_translation(context)
    if abs(arrived - to_z) > 0.02:
        raise ActionFailure(FailureReason.ELEVATOR_FAILED, f"car {car.shaft} stopped at z={arrived:.2f}, not {to_z:.2f}")
    return succeeded()


def ride(robot: "DrakeRobot", to_floor: int, goal: PlanarPose | None = None) -> Steps:
    """The use_elevator action: the cheapest reachable shaft first, the next when one cannot be boarded."""
    semantic_map = robot.semantic_map
    here = semantic_map.level_by_floor(robot.floor)
    try:
        there = semantic_map.level_by_floor(to_floor)
    except KeyError as error:
        raise ActionFailure(FailureReason.INVALID_GOAL, str(error)) from None
    if to_floor == robot.floor:
        return succeeded(f"already on floor {to_floor}")
    doors = {(e.shaft, e.level): e for e in semantic_map.elevators}
    served = [(e, doors[(e.shaft, there.name)]) for e in semantic_map.elevators_on(here.name)
              if (e.shaft, there.name) in doors]
    if not served:
        raise ActionFailure(FailureReason.ELEVATOR_FAILED, f"no elevator on {here.name} serves floor {to_floor}")
    arm = "l" if robot.holding_arm() == "r" else "r"  # press with the free hand
    shafts, failures = _by_cost(robot, served, arm, goal)
    for here_door, there_door in shafts:
        try:
            boarded = yield from _board(robot, approach(robot, here_door), arm)
        except ActionFailure as failure:  # not in the car yet: another shaft may do
            LOG.info("shaft %s: %s", here_door.shaft, failure)
            failures.append(f"shaft {here_door.shaft}: {failure}")
            continue
        return (yield from _ride(robot, boarded, approach(robot, there_door), to_floor))
    raise ActionFailure(FailureReason.ELEVATOR_FAILED, "; ".join(failures))


def _by_cost(robot: "DrakeRobot", served: Sequence[tuple[Elevator, Elevator]], arm: str,
             goal: PlanarPose | None) -> tuple[list[tuple[Elevator, Elevator]], list[str]]:
    """The shafts the robot can reach, cheapest first (path to the press pose, plus the path from the
    exit to `goal` on the other floor), and why the others cannot be used."""
    state = base_state(robot.sim)
    costed, failures = [], []
    for here_door, there_door in served:
        press = approach(robot, here_door).press_pose(arm, robot.outline())
        path = robot.grid(here_door.level).plan((state.x, state.y), press[:2], state.theta, press[2])
        if path is None:
            failures.append(f"shaft {here_door.shaft}: no path to the press pose ({press[0]:.2f}, {press[1]:.2f})")
            continue
        cost = path.length
        if goal is not None:
            onward = robot.grid(there_door.level).path_length(approach(robot, there_door).outside(), (goal.x, goal.y))
            if onward is None:
                failures.append(f"shaft {here_door.shaft}: no path from its exit to the goal")
                continue
            cost += onward
        costed.append((cost, here_door.shaft, here_door, there_door))
    costed.sort(key=lambda c: c[:2])
    LOG.info("elevator shafts by cost: %s", ", ".join(f"{shaft} {cost:.1f} m" for cost, shaft, _, _ in costed))
    return [(here_door, there_door) for _, _, here_door, there_door in costed], failures


def _board(robot: "DrakeRobot", at: Approach, arm: str) -> Steps:
    """Drive to the press pose, call the car, and drive into it; returns the car."""
    sim = robot.sim
    car = sim.world.cars[at.elevator.shaft]
    grid = robot.grid(at.elevator.level)
    yield from drive(sim, grid, at.press_pose(arm, robot.outline()), robot.count_distance, 0.0, 0.2)
    yield from press_panel(robot, at.panel, 0.2, 0.35, arm)
    yield from move_car(robot, car, car.floor_z[robot.floor], 0.35, 0.45, carry_robot=False)
    yield from drive(sim, grid, (*at.outside(), at.heading_out + math.pi), robot.count_distance, 0.45, 0.5)
    yield from drive_straight(sim, (*at.shaft.centre, at.heading_out + math.pi), robot.count_distance, 0.5, 0.55)
    return car


def _ride(robot: "DrakeRobot", car: ElevatorCar, there: Approach, to_floor: int) -> Steps:
    """Ride to `to_floor` and step out at `there` (the base is holonomic: it backs out, turning in the car
    would sweep whatever an arm holds out round the car's walls)."""
    sim = robot.sim
    yield from move_car(robot, car, car.floor_z[to_floor], 0.55, 0.9, carry_robot=True)
    robot.arrive_on(to_floor)
    yield from drive_straight(sim, (*there.outside(), None), robot.count_distance, 0.9, 1.0)
    z, floor_z = sim.joint_position("z"), sim.world.levels[there.elevator.level].floor_z
    if abs(z - floor_z) > 0.02:
        raise ActionFailure(FailureReason.ELEVATOR_FAILED, f"base at z={z:.2f} after the ride, floor is at {floor_z:.2f}")
    return succeeded(f"rode {car.shaft} to floor {to_floor}")
