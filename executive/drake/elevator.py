"""Riding an elevator: pick a shaft, press the call panel, enter the car, ride on its joint, step out.

The rider is one part of the robot's body, given the base (to drive, to know the floor and to tell it where
the ride ended) and the panel presser (the arms' one task here); the cars are the simulation's. With
several shafts serving both floors, the ride takes the cheapest reachable one: the planned path to its
press pose on this floor plus, when the caller says where it is going, the path from its exit to that goal
on the other floor. A shaft whose approach fails before the robot is in the car (no path, blocked, the
panel out of reach) gives way to the next.

While the robot stands on a floor its vertical joint `z` is held there by its PD actuator. For the
ride a coupler constraint ties it to the car's prismatic joint, so the car carries the robot (and
whatever the gripper holds) through the shaft; the robot's own z reference follows the same
schedule so its actuator never pulls against the constraint. (Joint locking would be the natural
alternative; drake 1.51 crashes stepping SAP with a locked joint while anything touches geometry on the world
body, which is why the building stands on a body of its own: executive/drake/world.py.) With kinematic transit
(executive/drake/transit.py) a trip is set along the car's and the robot's z references while nothing is near.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Sequence

from executive.contract.profile import PATH_PLANNING
from executive.contract.results import FailureReason
from executive.contract.robot import PlanarPose
from executive.drake.actions import ActionFailure, Steps, running, succeeded
from executive.drake.base import Base
from executive.drake.panel import PanelPresser
from executive.drake.simulation import Simulation
from executive.drake.transit import advance, ride_motion
from executive.drake.world import ElevatorCar
from knowledge.building_geometry import Rect, ShaftEntrance, elevator_rect, shaft_entrance
from knowledge.model import Elevator
from knowledge.robot_profile import PR2, Footprint
from knowledge.semantic_map import SemanticMap

LOG = logging.getLogger(__name__)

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


class ElevatorRider:
    def __init__(self, sim: Simulation, semantic_map: SemanticMap, base: Base, panel: PanelPresser):
        self.sim, self.semantic_map, self.base, self.panel = sim, semantic_map, base, panel
        self.rides = 0  # rides that reached their floor

    def approach(self, elevator: Elevator) -> Approach:
        geometry = self.sim.world.levels[elevator.level]
        entrance = shaft_entrance(elevator, geometry.bounds)
        panel = elevator.panel or entrance.call_panel(geometry.floor_z)
        return Approach(elevator, elevator_rect(elevator), entrance, (panel.x, panel.y, panel.z))

    def hold_cars(self) -> None:
        """Cancel: every car stops where it is (a robot cancelled mid-ride stays in its car)."""
        for reference in self.sim.car_references.values():
            reference.hold(self.sim.time)

    def move_car(self, car: ElevatorCar, to_z: float, lo: float, hi: float, carry_robot: bool) -> Steps:
        """Run the car to `to_z`; with carry_robot the robot's z is coupled to it for the trip."""
        sim = self.sim
        plant, context = sim.plant, sim.plant_context
        reference = sim.car_references[car.shaft]
        start_z = car.joint.get_translation(context)
        duration = abs(to_z - start_z) / sim.settings.simulator.car_speed + 0.5
        reference.start_at(sim.time)
        arrival = reference.append(duration, {car.joint.name(): to_z})
        end = arrival + 0.5
        if carry_robot:
            sim.robot_reference.start_at(sim.time)
            sim.robot_reference.append(duration, {"z": to_z})
            plant.SetConstraintActiveStatus(context, car.coupler, True)
        start = sim.time
        motion = ride_motion(sim, car, carry_robot, arrival, sim.settings.simulator.car_speed)  # None: stepped
        while sim.time < end:
            motion = advance(sim, motion, min(sim.settings.simulator.slice, end - sim.time))
            yield running(lo + (hi - lo) * (sim.time - start) / (end - start),
                          f"car at z={car.joint.get_translation(context):.2f}")
        if carry_robot:
            plant.SetConstraintActiveStatus(context, car.coupler, False)
        arrived = car.joint.get_translation(context)
        if abs(arrived - to_z) > 0.02:
            raise ActionFailure(FailureReason.ELEVATOR_FAILED,
                                f"car {car.shaft} stopped at z={arrived:.2f}, not {to_z:.2f}")
        return succeeded()

    def ride(self, to_floor: int, goal: PlanarPose | None = None) -> Steps:
        """The use_elevator action: the cheapest reachable shaft first, the next when one cannot be boarded."""
        semantic_map, floor = self.semantic_map, self.base.floor
        here = semantic_map.level_by_floor(floor)
        try:
            there = semantic_map.level_by_floor(to_floor)
        except KeyError as error:
            raise ActionFailure(FailureReason.INVALID_GOAL, str(error)) from None
        if to_floor == floor:
            return succeeded(f"already on floor {to_floor}")
        doors = {(e.shaft, e.level): e for e in semantic_map.elevators}
        cars = self.sim.world.cars
        served = [(e, doors[(e.shaft, there.name)]) for e in semantic_map.elevators_on(here.name)
                  if (e.shaft, there.name) in doors and {floor, to_floor} <= cars[e.shaft].floor_z.keys()]
        if not served:
            unrun = [e.shaft for e in semantic_map.elevators_on(here.name) if (e.shaft, there.name) in doors]
            raise ActionFailure(FailureReason.ELEVATOR_FAILED, f"no elevator on {here.name} serves floor {to_floor}"
                                + (f" (shaft {', '.join(unrun)}: its doors there do not stand over its car, the map "
                                   "lays the floors side by side)" if unrun else ""))
        arm = self.panel.free_arm()  # press with the free hand
        shafts, failures = self._by_cost(served, arm, goal)
        for here_door, there_door in shafts:
            try:
                boarded = yield from self._board(self.approach(here_door), arm)
            except ActionFailure as failure:  # not in the car yet: another shaft may do
                LOG.info("shaft %s: %s", here_door.shaft, failure)
                failures.append(f"shaft {here_door.shaft}: {failure}")
                continue
            return (yield from self._ride(boarded, self.approach(there_door), to_floor))
        raise ActionFailure(FailureReason.ELEVATOR_FAILED, "; ".join(failures))

    def _by_cost(self, served: Sequence[tuple[Elevator, Elevator]], arm: str,
                 goal: PlanarPose | None) -> tuple[list[tuple[Elevator, Elevator]], list[str]]:
        """The shafts the robot can reach, cheapest first (path to the press pose, plus the path from the
        exit to `goal` on the other floor), and why the others cannot be used."""
        with self.sim.profile.timing(PATH_PLANNING):
            return self._costed(served, arm, goal)

    def _costed(self, served: Sequence[tuple[Elevator, Elevator]], arm: str,
                goal: PlanarPose | None) -> tuple[list[tuple[Elevator, Elevator]], list[str]]:
        x, y, _, heading = self.base.planning_pose()
        costed, failures = [], []
        for here_door, there_door in served:
            press = self.approach(here_door).press_pose(arm, self.base.outline())
            path = self.base.grid(here_door.level).plan((x, y), press[:2], heading, press[2])
            if path is None:
                failures.append(f"shaft {here_door.shaft}: no path to the press pose ({press[0]:.2f}, {press[1]:.2f})")
                continue
            cost = path.length
            if goal is not None:
                onward = self.base.grid(there_door.level).path_length(self.approach(there_door).outside(),
                                                                      (goal.x, goal.y))
                if onward is None:
                    failures.append(f"shaft {here_door.shaft}: no path from its exit to the goal")
                    continue
                cost += onward
            costed.append((cost, here_door.shaft, here_door, there_door))
        costed.sort(key=lambda c: c[:2])
        LOG.info("elevator shafts by cost: %s", ", ".join(f"{shaft} {cost:.1f} m" for cost, shaft, _, _ in costed))
        return [(here_door, there_door) for _, _, here_door, there_door in costed], failures

    def _board(self, at: Approach, arm: str) -> Steps:
        """Drive to the press pose, call the car, and drive into it; returns the car."""
        car = self.sim.world.cars[at.elevator.shaft]
        grid = self.base.grid(at.elevator.level)
        yield from self.base.drive(grid, at.press_pose(arm, self.base.outline()), 0.0, 0.2)
        yield from self.panel.press(at.panel, 0.2, 0.35, arm)
        yield from self.move_car(car, car.floor_z[self.base.floor], 0.35, 0.45, carry_robot=False)
        yield from self.base.drive(grid, (*at.outside(), at.heading_out + math.pi), 0.45, 0.5)
        yield from self.base.drive_straight((*at.shaft.centre, at.heading_out + math.pi), 0.5, 0.55)
        return car

    def _ride(self, car: ElevatorCar, there: Approach, to_floor: int) -> Steps:
        """Ride to `to_floor` and step out at `there` (the base is holonomic: it backs out, turning in the car
        would sweep whatever an arm holds out round the car's walls)."""
        sim = self.sim
        yield from self.move_car(car, car.floor_z[to_floor], 0.55, 0.9, carry_robot=True)
        self.base.arrive_on(to_floor)
        self.rides += 1
        yield from self.base.drive_straight((*there.outside(), None), 0.9, 1.0)
        z, floor_z = sim.joint_position("z"), sim.world.levels[there.elevator.level].floor_z
        if abs(z - floor_z) > 0.02:
            raise ActionFailure(FailureReason.ELEVATOR_FAILED,
                                f"base at z={z:.2f} after the ride, floor is at {floor_z:.2f}")
        return succeeded(f"rode {car.shaft} to floor {to_floor}")
