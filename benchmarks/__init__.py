"""Benchmarks: scripts that print JSON (run from the checkout: `.venv/bin/python benchmarks/bench_x.py`), and support.py,
the scenes and measurements they share with the Drake tests (the tabletop scene, the IK and render timings)."""
