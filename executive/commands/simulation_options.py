"""The simulation's options of the commands that run missions in it (`run`, `sweep`, `eval --sim`)."""
from __future__ import annotations

import argparse

from executive.drake.settings import DEFAULT_TRANSIT, FAITHFUL, KINEMATIC, TRANSIT_MODES  # plain settings: no Drake import


def add_simulation_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--transit", choices=TRANSIT_MODES, default=DEFAULT_TRANSIT,
                        help=f"how the base's drives and the elevator rides are simulated: {KINEMATIC} sets the "
                             "base (and the car) along its planned trajectory wherever nothing is within reach, and "
                             f"steps the solver from where something is; {FAITHFUL} steps the contact solver "
                             f"throughout (default: {DEFAULT_TRANSIT}; executive/drake/transit.py)")
