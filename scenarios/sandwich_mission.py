"""Deliver a sandwich from the restaurant: loads sandwich_mission.yaml beside this file and runs it.

    python scenarios/sandwich_mission.py [--out DIR] [--meshcat]

Copy this file and its YAML to make a mission of your own; `python -m executive run` does the same.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # for a checkout where the project is not installed

from executive.mission.scenario_script import run_scenario_script  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(run_scenario_script(__file__, __doc__))
