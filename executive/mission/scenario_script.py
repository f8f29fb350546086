"""The `main()` of a thin mission script beside its YAML (scenarios/cup_mission.py and the others): one copy of
what each script does, so a script is only its docstring and a call."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from executive.errors import EXIT_BAD_INPUT, InputError


def run_scenario_script(script: str, description: str | None) -> int:
    """Run the scenario `<script>.yaml` beside `script` (a script's `__file__`), options --out and --meshcat;
    print the report, return 0 on success, 1 for a failed mission, 2 for bad input (one line)."""
    from executive.mission.runner import run_mission
    from executive.mission.scenario import ScenarioError, load_scenario

    path = Path(script).with_suffix(".yaml")
    parser = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("runs") / path.stem, help="output directory")
    parser.add_argument("--meshcat", action="store_true", help="also write a Meshcat replay.html")
    args = parser.parse_args()
    try:
        report = run_mission(load_scenario(path), args.out, meshcat=args.meshcat)
    except (InputError, ScenarioError) as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(report.to_json())
    return 0 if report.success else 1
