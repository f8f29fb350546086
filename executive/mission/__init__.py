"""The mission runtime: scenarios loaded and resolved against the knowledge layer (scenario.py), one mission
run against a robot with everything it records (runner.py), and the thin scenario scripts' entry
(scenario_script.py)."""
