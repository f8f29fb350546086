"""The simulation's options of the commands that run missions in it (`run`, `sweep`, `eval --sim`)."""
from __future__ import annotations

import argparse

from executive.drake.settings import FAITHFUL, KINEMATIC, TRANSIT_MODES  # plain settings: no Drake import


def add_simulation_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--transit", choices=TRANSIT_MODES, default=FAITHFUL,
                        help=f"how the base's drives and the elevator rides are simulated: {FAITHFUL} steps the "
                             f"contact solver throughout (default); {KINEMATIC} sets the base (and the car) along "
                             "its planned trajectory wherever nothing is within reach, and steps the solver from "
                             "where something is (executive/drake/transit.py)")
