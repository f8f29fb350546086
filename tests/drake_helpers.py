"""Helpers for the Drake integration tests: build a robot in the small building, run actions."""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Sequence

from executive.robot import ActionState, ActionUpdate, PlanarPose, RobotAction
from executive.world_spec import WorldObject
from tests.small_building import small_building


def make_robot(tmp_path: Path, start: PlanarPose, objects: Sequence[WorldObject] = (), semantic_map=None):
    from executive.drake.robot import DrakeRobot

    return DrakeRobot.create(semantic_map or small_building(), list(objects), start, output_dir=tmp_path)


def run(action: RobotAction, every_slice: Callable[[ActionUpdate], None] = lambda update: None,
        max_slices: int = 400) -> ActionUpdate:
    """Advance an action to its end (failing the test if it never ends)."""
    for _ in range(max_slices):
        update = action.advance()
        every_slice(update)
        if update.state is not ActionState.RUNNING:
            return update
    raise AssertionError(f"{action.name} still running after {max_slices} slices")
