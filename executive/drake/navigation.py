"""Base navigation in the simulation: plan on the floor's footprint grid, then follow holonomically.

The plan (knowledge.occupancy_grid.BasePath) is a list of base poses joined by translations at a fixed
heading and turns on the spot; it becomes a timed reference for the base joints x, y, theta, which
the plant's PD actuators track. The robot is BLOCKED when the base touches a wall, or what it holds
does (the contact results, checked every slice), or when it lags the reference by more than
BLOCK_DISTANCE for BLOCK_TIME (pushing against furniture the map does not know); there is NO_PATH
when the planner finds none. With kinematic transit (executive/drake/transit.py) the base is set along the
reference while nothing is within reach, and stepped from the first place where something is.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Callable, Sequence

from executive.contract.profile import PATH_PLANNING
from executive.drake.actions import ActionFailure, Steps, running, succeeded
from executive.drake.simulation import Simulation
from executive.drake.transit import advance, drive_motion
from executive.contract.results import FailureReason
from knowledge.occupancy_grid import BasePath, OccupancyGrid, PlanningError
from knowledge.robot_profile import PR2

LOG = logging.getLogger(__name__)

LINEAR_SPEED = PR2.base_speed  # m/s
ANGULAR_SPEED = PR2.base_turn_rate  # rad/s
BLOCK_DISTANCE = 0.25  # m of tracking error ...
BLOCK_TIME = 1.5  # ... for this long means blocked
GOAL_TOLERANCE = (0.05, 0.05)  # m, rad: done as soon as the base is this close ...
SETTLED_SPEED = (0.02, 0.02)  # m/s, rad/s: ... and this slow (what comes next, e.g. arm IK, takes its pose)
ACCEPT_TOLERANCE = (0.15, 0.25)  # m, rad: good enough once it has stopped (a corner against furniture)
SETTLE_TIMEOUT = 3.0  # s after the reference ends
LEG_SETTLE = (0.2, 0.1)  # s added to each translation and each turn, for the base to catch up


def wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


@dataclass(frozen=True)
class BaseState:
    x: float
    y: float
    theta: float  # unwrapped joint angle


def base_state(sim: Simulation) -> BaseState:
    return BaseState(sim.joint_position("x"), sim.joint_position("y"), sim.joint_position("theta"))


Pose = tuple[float, float, float]


def plan_path(sim: Simulation, grid: OccupancyGrid, start: Pose, goal: tuple[float, float, float | None]) -> BasePath:
    try:
        with sim.profile.timing(PATH_PLANNING):
            path = grid.plan(start[:2], goal[:2], start[2], goal[2])
    except PlanningError as error:
        raise ActionFailure(FailureReason.NO_PATH, str(error)) from None
    if path is None:
        yaw = "" if goal[2] is None else f" facing {math.degrees(goal[2]):.0f} deg"
        raise ActionFailure(FailureReason.NO_PATH, f"no path on level '{grid.level}' from "
                                                   f"({start[0]:.2f}, {start[1]:.2f}) to ({goal[0]:.2f}, {goal[1]:.2f}){yaw}")
    return path


def schedule_base(sim: Simulation, poses: Sequence[Pose]) -> float:
    """Append the base reference for poses joined by translations and turns on the spot; returns its end.

    The poses' yaws are continuous (a turn's sign is its direction); they are taken relative to the
    first pose, so the base turns by the planned amounts from whatever its joint angle is.
    """
    reference = sim.robot_reference
    reference.start_at(sim.time)
    state = base_state(sim)
    reference.hold(sim.time, {"x": state.x, "y": state.y, "theta": state.theta})
    end = sim.time
    theta = state.theta
    for (x0, y0, yaw0), (x1, y1, yaw1) in zip(poses, poses[1:]):
        distance = math.hypot(x1 - x0, y1 - y0)
        if distance > 1e-4:
            end = reference.append(distance / LINEAR_SPEED + LEG_SETTLE[0], {"x": x1, "y": y1})
        if abs(yaw1 - yaw0) > 1e-6:
            theta += yaw1 - yaw0
            end = reference.append(abs(yaw1 - yaw0) / ANGULAR_SPEED + LEG_SETTLE[1], {"theta": theta})
    return end


def straight(state: "BaseState", goal: tuple[float, float, float | None]) -> list[Pose]:
    """Translate to the goal at the present heading, then turn to its yaw (the shorter way)."""
    turn = 0.0 if goal[2] is None else wrap(goal[2] - state.theta)
    return [(state.x, state.y, state.theta), (goal[0], goal[1], state.theta), (goal[0], goal[1], state.theta + turn)]


def follow(sim: Simulation, end: float, goal: tuple[float, float, float | None],
           on_moved: Callable[[float], None], lo: float = 0.0, hi: float = 1.0) -> Steps:
    """Advance until the base has tracked its reference to `goal`; BLOCKED when it cannot."""
    start = sim.time
    lagging_since: float | None = None
    previous = base_state(sim)
    reference = sim.robot_reference
    index = reference.index
    motion = drive_motion(sim, end, LINEAR_SPEED, ANGULAR_SPEED)  # None: stepped (faithful transit)
    while True:
        motion = advance(sim, motion, sim.settings.simulator.slice)
        now = base_state(sim)
        on_moved(math.hypot(now.x - previous.x, now.y - previous.y))
        previous = now
        touching = sim.robot_wall_contacts()
        if touching:
            stop_base(sim)
            raise ActionFailure(FailureReason.BLOCKED, f"base blocked at ({now.x:.2f}, {now.y:.2f}): "
                                                       f"{', '.join(touching)} against a wall")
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
            speed = math.hypot(sim.joint_velocity("x"), sim.joint_velocity("y"))
            if position_error < GOAL_TOLERANCE[0] and yaw_error < GOAL_TOLERANCE[1] and \
                    speed < SETTLED_SPEED[0] and abs(sim.joint_velocity("theta")) < SETTLED_SPEED[1]:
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
    """Plan on `grid` and drive to goal (x, y, yaw or None), or as near as the base fits (the plan's end:
    OccupancyGrid.plan stops short of a goal that lies in furniture)."""
    state = base_state(sim)
    path = plan_path(sim, grid, (state.x, state.y, state.theta), goal)
    LOG.info("path on %s: %d poses, %.1f m", grid.level, len(path.poses), path.length)
    arrival = (path.poses[-1][0], path.poses[-1][1], goal[2])
    if math.dist(arrival[:2], goal[:2]) > 1e-6:
        LOG.info("goal (%.2f, %.2f) is where the base does not fit: stopping %.2f m from it, at (%.2f, %.2f)",
                 goal[0], goal[1], math.dist(arrival[:2], goal[:2]), arrival[0], arrival[1])
    end = schedule_base(sim, path.poses)
    return (yield from follow(sim, end, arrival, on_moved, lo, hi))


def drive_straight(sim: Simulation, goal: tuple[float, float, float | None], on_moved: Callable[[float], None],
                   lo: float = 0.0, hi: float = 1.0) -> Steps:
    """Drive straight to goal without planning: into and out of a lift car, where the path is known clear."""
    end = schedule_base(sim, straight(base_state(sim), goal))
    return (yield from follow(sim, end, goal, on_moved, lo, hi))
