"""Footprint planning on the default building: prints JSON.

    DRAKE_ALLOW_NETWORK=none .venv/bin/python benchmarks/bench_navigation.py [--map FILE]

Per level: the grid's build time (C-space of every heading class, turnable cells, connected
regions), and the time of a plan from every place to every other (the place poses' yaws at both
ends, cold: no search or heuristic of an earlier plan reused): median, 90th percentile and the
slowest, with its path length. Every plan must succeed (places are reachable by construction).
"""
from __future__ import annotations

import argparse
import itertools
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from knowledge.maps import load_map  # noqa: E402
from knowledge.occupancy_grid import OccupancyGrid  # noqa: E402


def bench_level(semantic_map, level: str) -> dict[str, object]:
    start = time.perf_counter()
    grid = OccupancyGrid.from_map(semantic_map, level)
    grid.components()
    build = time.perf_counter() - start
    places = [p for p in semantic_map.places if p.level == level]
    times, lengths, failed = [], [], []
    for p, q in itertools.permutations(places, 2):
        grid._cache.clear()
        grid._heuristics.clear()
        t = time.perf_counter()
        path = grid.plan(p.pose.xy(), q.pose.xy(), p.pose.yaw, q.pose.yaw)
        times.append(time.perf_counter() - t)
        lengths.append(path.length if path else None)
        if path is None:
            failed.append(f"{p.name} -> {q.name}")
    slowest = max(range(len(times)), key=times.__getitem__)
    return {"cells": grid.occupied.size, "headings": grid.headings, "grid_build_s": round(build, 3),
            "plans": len(times), "failed": failed, "plan_median_s": round(statistics.median(times), 4),
            "plan_p90_s": round(sorted(times)[int(0.9 * len(times))], 4), "plan_max_s": round(times[slowest], 4),
            "slowest_path_m": round(lengths[slowest] or 0.0, 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", type=Path, default=None, help="a building YAML or KnowRob map (default: Kestrel Hall)")
    args = parser.parse_args()
    semantic_map = load_map(args.map)
    print(json.dumps({level.name: bench_level(semantic_map, level.name) for level in semantic_map.levels}, indent=2))


if __name__ == "__main__":
    main()
