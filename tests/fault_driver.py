"""The CLI with the tests' fake robot, slowed down so that a fault test can signal or kill it at a chosen moment.

    python tests/fault_driver.py [--build-delay S] [--advance-delay S] [--hold-while PATH] -- SUBCOMMAND ARGS...

--build-delay stands for the simulator's world building (the robot factory takes that long, with signals
held, as the Drake robot's does); --advance-delay is the wall time each slice of a robot action takes;
--hold-while PATH makes each slice wait as long as PATH exists, so that a test decides when the run goes on
(a delay alone races another process's start-up on a loaded machine).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parent)]

import executive.mission.runner  # noqa: E402
import fake_robot  # noqa: E402
from executive.cli import main  # noqa: E402


def slow_fake(build_delay: float, advance_delay: float, hold_while: Path | None = None):
    advance = fake_robot.FakeAction.advance

    def slow_advance(self):
        time.sleep(advance_delay)
        while hold_while is not None and hold_while.exists():
            time.sleep(0.02)
        return advance(self)

    fake_robot.FakeAction.advance = slow_advance

    def factory(setup, out_dir, meshcat):
        time.sleep(build_delay)
        robot = fake_robot.fake_robot_factory(setup, out_dir, meshcat)
        robot.steps = 6
        return robot
    return factory


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--build-delay", type=float, default=0.0)
    parser.add_argument("--advance-delay", type=float, default=0.0)
    parser.add_argument("--hold-while", type=Path)
    split = sys.argv.index("--")
    options = parser.parse_args(sys.argv[1:split])
    executive.mission.runner.drake_robot = slow_fake(options.build_delay, options.advance_delay, options.hold_while)
    sys.argv = [sys.argv[0], *sys.argv[split + 1:]]
    raise SystemExit(main())
