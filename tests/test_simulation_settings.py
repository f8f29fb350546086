"""The plant's and the simulator's settings as one typed configuration (executive/drake/settings.py): a world built
with other settings is built and run by them, not by module constants."""
from __future__ import annotations

import math
from dataclasses import replace

import pytest

from executive.drake.settings import DEFAULT_SETTINGS, PlantSettings, SimulationSettings, SimulatorSettings


def test_every_joint_of_the_robot_has_gains_and_an_unknown_one_is_named():
    settings = PlantSettings()
    assert settings.gains_of("r_shoulder_pan_joint") == (1500.0, 120.0) and settings.gains_of("x") == (4.0e4, 6.0e3)
    with pytest.raises(KeyError, match="'tail_joint'"):
        settings.gains_of("tail_joint")


@pytest.mark.drake
def test_a_world_is_built_and_run_by_its_settings(tmp_path):
    pytest.importorskip("pydrake")
    from executive.contract.robot import PlanarPose
    from tests.drake_helpers import make_robot
    from executive.drake.robot import DrakeRobot
    from tests.small_building import small_building

    start = PlanarPose(1, 1.0, 1.5, 0.0)
    settings = SimulationSettings(replace(DEFAULT_SETTINGS.plant, time_step=0.005),
                                  SimulatorSettings(slice=0.25, car_speed=0.3))
    robot = DrakeRobot.create(small_building(), [], start, output_dir=tmp_path, settings=settings)
    default = make_robot(tmp_path / "default", start)
    assert robot.sim.plant.time_step() == 0.005 and default.sim.plant.time_step() == 0.01
    for built, slice_ in ((robot, 0.25), (default, 0.5)):
        action = built.navigate_to(PlanarPose(1, 4.0, 1.5, 0.0))
        before = built.sim.time
        action.advance()
        assert math.isclose(built.sim.time - before, slice_)
        action.cancel()


def test_the_transit_mode_is_kinematic_unless_asked_and_an_unknown_one_is_refused():
    from executive.drake.settings import FAITHFUL, KINEMATIC, with_transit

    assert DEFAULT_SETTINGS.simulator.transit == KINEMATIC
    faithful = with_transit(FAITHFUL)
    assert faithful.simulator.transit == FAITHFUL and faithful.plant == DEFAULT_SETTINGS.plant
    assert faithful.simulator.slice == DEFAULT_SETTINGS.simulator.slice
    with pytest.raises(ValueError, match="faithful, kinematic.*'teleport'"):
        with_transit("teleport")
