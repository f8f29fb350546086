"""Base navigation in the simulation: A* on the floor's occupancy grid, then path following.

The path is turned into a timed reference for the base joints (turn on the spot towards the next
waypoint, drive straight to it, turn to the goal's heading); the plant's PD actuators track it.
The robot is BLOCKED when the base lags the reference by more than BLOCK_DISTANCE for BLOCK_TIME
(e.g. pushing against furniture), and there is NO_PATH when A* finds none.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Callable, Sequence

from executive.drake.actions import SLICE, ActionFailure, Steps, running, succeeded
from executive.drake.simulation import Simulation
from executive.robot import FailureReason
from knowledge.occupancy_grid import OccupancyGrid, PlanningError

LOG = logging.getLogger(__name__)

LINEAR_SPEED = 0.8  # m/s
ANGULAR_SPEED = 1.0  # rad/s
BLOCK_DISTANCE = 0.25  # m of tracking error ...
BLOCK_TIME = 1.5  # ... for this long means blocked
GOAL_TOLERANCE = (0.05, 0.05)  # m, rad: done as soon as the base is this close
ACCEPT_TOLERANCE = (0.15, 0.25)  # m, rad: good enough once it has stopped (a corner against furniture)
SETTLE_TIMEOUT = 3.0  # s after the reference ends


def wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


@dataclass(frozen=True)
class BaseState:
    x: float
    y: float
    theta: float  # unwrapped joint angle


def base_state(sim: Simulation) -> BaseState:
    return BaseState(sim.joint_position("x"), sim.joint_position("y"), sim.joint_position("theta"))


def plan_path(grid: OccupancyGrid, start: tuple[float, float], goal: tuple[float, float]) -> list[tuple[float, float]]:
    try:
        path = grid.plan(start, goal)
    except PlanningError as error:
        raise ActionFailure(FailureReason.NO_PATH, str(error)) from None
    if path is None:
        raise ActionFailure(FailureReason.NO_PATH, f"no path on level '{grid.level}' from "
                                                   f"({start[0]:.2f}, {start[1]:.2f}) to ({goal[0]:.2f}, {goal[1]:.2f})")
    return path


def schedule_base(sim: Simulation, waypoints: Sequence[tuple[float, float]], final_yaw: float | None,
                  reverse_last: bool = False) -> float:
    """Append the base reference for the path; returns the time it ends.

    reverse_last: drive the last leg backwards (leaving a lift car without turning inside it).
    """
    reference = sim.robot_reference
    reference.start_at(sim.time)
    state = base_state(sim)
    x, y, theta = state.x, state.y, state.theta
    reference.hold(sim.time, {"x": x, "y": y, "theta": theta})
    end = sim.time
    legs = list(zip(waypoints, waypoints[1:]))
    for k, ((x0, y0), (x1, y1)) in enumerate(legs):
        distance = math.hypot(x1 - x0, y1 - y0)
        if distance < 1e-3:
            continue
        heading = math.atan2(y1 - y0, x1 - x0)
        if reverse_last and k == len(legs) - 1:
            heading = wrap(heading + math.pi)
        turn = wrap(heading - theta)
        theta += turn
        end = reference.append(abs(turn) / ANGULAR_SPEED + 0.1, {"theta": theta})
        end = reference.append(distance / LINEAR_SPEED + 0.2, {"x": x1, "y": y1})
    if final_yaw is not None:
        turn = wrap(final_yaw - theta)
        end = reference.append(abs(turn) / ANGULAR_SPEED + 0.1, {"theta": theta + turn})
    return end


def follow(sim: Simulation, end: float, goal: tuple[float, float, float | None],
           on_moved: Callable[[float], None], lo: float = 0.0, hi: float = 1.0) -> Steps:
    """Advance until the base has tracked its reference to `goal`; BLOCKED when it cannot."""
    start = sim.time
    lagging_since: float | None = None
    previous = base_state(sim)
    reference = sim.robot_reference
    index = reference.index
    while True:
        sim.advance(SLICE)
        now = base_state(sim)
        on_moved(math.hypot(now.x - previous.x, now.y - previous.y))
        previous = now
        desired = reference.value(sim.time)
        error = math.hypot(desired[index["x"]] - now.x, desired[index["y"]] - now.y)
        if error > BLOCK_DISTANCE:
            lagging_since = sim.time if lagging_since is None else lagging_since
            if sim.time - lagging_since >= BLOCK_TIME:
                stop_base(sim)
                raise ActionFailure(FailureReason.BLOCKED, f"base blocked at ({now.x:.2f}, {now.y:.2f}): "
                                                           f"{error:.2f} m behind its path")
        else:
            lagging_since = None
        if sim.time >= end:
            gx, gy, gyaw = goal
            position_error = math.hypot(gx - now.x, gy - now.y)
            yaw_error = 0.0 if gyaw is None else abs(wrap(gyaw - now.theta))
            if position_error < GOAL_TOLERANCE[0] and yaw_error < GOAL_TOLERANCE[1]:
                return succeeded(f"reached ({now.x:.2f}, {now.y:.2f})")
            if sim.time > end + SETTLE_TIMEOUT:
                stop_base(sim)
                short = f"{position_error:.2f} m / {yaw_error:.2f} rad short of its goal"
                if position_error < ACCEPT_TOLERANCE[0] and yaw_error < ACCEPT_TOLERANCE[1]:
                    return succeeded(f"stopped {short} at ({now.x:.2f}, {now.y:.2f})")
                raise ActionFailure(FailureReason.BLOCKED, f"base stopped {short}")
        yield running(lo + (hi - lo) * (sim.time - start) / max(end - start, 1e-6), "driving")


def stop_base(sim: Simulation) -> None:
    """Hold the base where it is now."""
    state = base_state(sim)
    sim.robot_reference.hold(sim.time, {"x": state.x, "y": state.y, "theta": state.theta})


def drive(sim: Simulation, grid: OccupancyGrid, goal: tuple[float, float, float | None],
          on_moved: Callable[[float], None], lo: float = 0.0, hi: float = 1.0) -> Steps:
    """Plan on `grid` and drive to goal (x, y, yaw or None)."""
    state = base_state(sim)
    path = plan_path(grid, (state.x, state.y), goal[:2])
    LOG.info("path on %s: %d waypoints, %.1f m", grid.level, len(path),
             sum(math.dist(a, b) for a, b in zip(path, path[1:])))
    end = schedule_base(sim, path, goal[2])
    return (yield from follow(sim, end, goal, on_moved, lo, hi))


def drive_straight(sim: Simulation, goal: tuple[float, float, float | None], on_moved: Callable[[float], None],
                   lo: float = 0.0, hi: float = 1.0, backwards: bool = False) -> Steps:
    """Drive straight to goal without planning: into and out of a lift car, where the path is known clear."""
    state = base_state(sim)
    end = schedule_base(sim, [(state.x, state.y), goal[:2]], goal[2], reverse_last=backwards)
    return (yield from follow(sim, end, goal, on_moved, lo, hi))
