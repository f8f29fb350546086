"""Helpers for the Drake integration tests: build a robot in the small building, run actions, and check
where the arm and what it holds are (from the model's own geometry)."""
from __future__ import annotations

import inspect
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from executive.contract.robot import ActionState, ActionUpdate, PlanarPose, RobotAction
from executive.contract.world_spec import WorldObject
from knowledge.robot_profile import PR2
from tests.small_building import small_building


def make_robot(tmp_path: Path, start: PlanarPose, objects: Sequence[WorldObject] = (), semantic_map=None):
    from executive.drake.robot import DrakeRobot

    return DrakeRobot.create(semantic_map or small_building(), list(objects), start, output_dir=tmp_path)


PROJECT_ROOT = Path(__file__).resolve().parents[1]
TABLETOP_HEIGHT = 0.75  # executive/drake/bench_support.TABLE_TOP, the tabletop scene's table
# One object of every registered class on the tabletop scene's table, apart enough to be seen one by one.
EVERY_CLASS_ON_A_TABLE = [WorldObject("cup", "Cup", (0.80, -0.30, TABLETOP_HEIGHT), 0.4, "orbit"),
                          WorldObject("mug", "DrinkingMug", (0.80, -0.12, TABLETOP_HEIGHT), 1.0),
                          WorldObject("bowl", "Bowl-Eating", (0.80, 0.05, TABLETOP_HEIGHT), 0.0),
                          WorldObject("kettle", "Kettle", (0.95, 0.25, TABLETOP_HEIGHT), 2.0),
                          WorldObject("tray", "Tray", (1.10, -0.20, TABLETOP_HEIGHT), 0.3),
                          WorldObject("sandwich", "Sandwich", (0.70, 0.30, TABLETOP_HEIGHT), 0.7)]


def run_in_child(function: Callable[..., None], *args: Path, timeout_s: float = 600.0,
                 **env: str | None) -> subprocess.CompletedProcess:
    """Call the test module's `function(*args)` (paths) in a fresh interpreter with `env` changed (None:
    unset): for what must not share a process with the other tests (a render engine of its own)."""
    environment = {**os.environ, "PYTHONPATH": str(PROJECT_ROOT)}
    for name, value in env.items():
        environment.pop(name, None) if value is None else environment.__setitem__(name, value)
    module = ".".join(Path(inspect.getfile(function)).resolve().relative_to(PROJECT_ROOT).with_suffix("").parts)
    call = (f"import sys; from pathlib import Path; from {module} import {function.__name__} as f; "
            f"f(*(Path(a) for a in sys.argv[1:]))")
    return subprocess.run([sys.executable, "-c", call, *map(str, args)], env=environment, capture_output=True,
                          text=True, timeout=timeout_s)


def run_executive(*args: str, timeout_s: float = 900.0) -> subprocess.CompletedProcess:
    """`python -m executive ARGS` in a process of its own, as a user runs it: a command that forks Drake
    missions cannot fork them from this test process once it has rendered with OpenGL (executive/drake/display.py)."""
    return subprocess.run([sys.executable, "-m", "executive", *args], cwd=PROJECT_ROOT, capture_output=True,
                          text=True, timeout=timeout_s)


def run(action: RobotAction, every_slice: Callable[[ActionUpdate], None] = lambda update: None,
        max_slices: int = 400) -> ActionUpdate:
    """Advance an action to its end (failing the test if it never ends)."""
    for _ in range(max_slices):
        update = action.advance()
        every_slice(update)
        if update.state is not ActionState.RUNNING:
            return update
    raise AssertionError(f"{action.name} still running after {max_slices} slices")


def shape_points(shape, X_WG) -> np.ndarray:
    """Points on the outside of a geometry (its box corners, its rims, its hull's vertices), in the world."""
    from pydrake.geometry import Box, Convex, Cylinder, Mesh, Sphere

    if isinstance(shape, Box):
        half = np.array([shape.width(), shape.depth(), shape.height()]) / 2
        local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    elif isinstance(shape, Cylinder):
        a = np.linspace(0, 2 * math.pi, 24, endpoint=False)
        ring = np.stack([shape.radius() * np.cos(a), shape.radius() * np.sin(a)], axis=1)
        local = np.concatenate([np.column_stack([ring, np.full(len(a), z)]) for z in (-shape.length() / 2,
                                                                                        shape.length() / 2)])
    elif isinstance(shape, Sphere):
        local = np.vstack([np.eye(3), -np.eye(3)]) * shape.radius()
    elif isinstance(shape, (Mesh, Convex)):
        local = np.asarray([shape.GetConvexHull().vertex(i) for i in range(shape.GetConvexHull().num_vertices())])
    else:
        raise TypeError(f"no outline for {type(shape).__name__}")
    return np.array([X_WG @ p for p in local])


def carried_outline(robot, held: str, arm_too: bool = True) -> np.ndarray:
    """Every point of the held world object (and of the holding arm's links), in the base frame (x, y, z)."""
    sim = robot.sim
    plant, context = sim.plant, sim.plant_context
    inspector = plant.get_geometry_query_input_port().Eval(context).inspector()
    arm = robot.arm.holding_arm()
    bodies = [plant.get_body(index) for index in plant.GetBodyIndices(sim.world.robot)
              if arm_too and plant.get_body(index).name().startswith(f"{arm}_")]
    bodies.append(sim.world.objects[held])
    X_BW = plant.GetFrameByName("base_link", sim.world.robot).CalcPoseInWorld(context).inverse()
    points = []
    for body in bodies:
        X_WB = body.EvalPoseInWorld(context)
        for geometry in plant.GetCollisionGeometriesForBody(body) or plant.GetVisualGeometriesForBody(body):
            points.append(shape_points(inspector.GetShape(geometry), X_BW @ X_WB @ inspector.GetPoseInFrame(geometry)))
    return np.concatenate(points)


def assert_carried_inside_the_footprint(robot, held: str = "cup", arm_too: bool = True) -> None:
    """The held object (and the holding arm) lie over the footprint the navigation plans with, the object upright."""
    outline = carried_outline(robot, held, arm_too)
    assert np.abs(outline[:, 0]).max() <= PR2.footprint.length / 2 + 1e-3
    assert np.abs(outline[:, 1]).max() <= PR2.footprint.width / 2 + 1e-3
    pose = robot.sim.world.objects[held].EvalPoseInWorld(robot.sim.plant_context)
    assert pose.rotation().matrix()[2, 2] > 0.98  # upright
