"""The paper's sandwich run on its own map (eng2, 7th floor to the subway shop and back): loads
eng2_sandwich_mission.yaml beside this file and runs it.

    python scenarios/eng2_sandwich_mission.py [--out DIR] [--meshcat]

Copy this file and its YAML to make a mission of your own; `python -m executive run` does the same.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # for a checkout where the project is not installed

from executive.runner import run_mission  # noqa: E402
from executive.scenario import load_scenario  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("runs/eng2_sandwich_mission"), help="output directory")
    parser.add_argument("--meshcat", action="store_true", help="also write a Meshcat replay.html")
    args = parser.parse_args()
    report = run_mission(load_scenario(Path(__file__).with_suffix(".yaml")), args.out, meshcat=args.meshcat)
    print(report.to_json())
    return 0 if report.success else 1


if __name__ == "__main__":
    raise SystemExit(main())
