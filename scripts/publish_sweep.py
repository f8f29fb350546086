"""Copy a placement sweep's summary into the repository (docs/sweeps/<name>/), without its run directories.

    python scripts/publish_sweep.py SWEEP_DIR docs/sweeps/<name> [--map FILE]

A finished sweep (SWEEP_DIR/sweep.json) is copied with each result's `run_dir` dropped (a path on the
machine that ran it), beside its floor pictures. A sweep stopped before its end has no sweep.json: its
summary is rebuilt from the samples that finished (SWEEP_DIR/results/*.json, the campaign's records), marked `"partial": true`
with the number of samples the sweep was started for, its missions per hour taken from the sweep's start
(its manifest) to the last result written, and the floor pictures drawn anew for those samples.
"""
from __future__ import annotations

import argparse
import datetime
import json
import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from executive.batch.outcomes import DELIVERED, OUTCOMES  # noqa: E402
from executive.batch.campaign import RESULTS  # noqa: E402
from executive.batch.sweep import SUMMARY, SampleResult, SweepSummary  # noqa: E402
from executive.contract.profile import summed  # noqa: E402


def _without_run_dirs(summary: dict) -> dict:
    return {**summary, "results": [{k: v for k, v in r.items() if k != "run_dir"} for r in summary["results"]]}


def _partial_summary(sweep_dir: Path) -> tuple[dict, list[SampleResult]]:
    manifest = json.loads((sweep_dir / "manifest.json").read_text(encoding="utf-8"))
    files = sorted((sweep_dir / RESULTS).glob("*.json"))
    if not files:
        raise SystemExit(f"{sweep_dir}: no sample has finished yet")
    records = [json.loads(f.read_text(encoding="utf-8")) for f in files]  # the campaign's records (executive/batch/campaign.py)
    results = [SampleResult(**r["inputs"], **r["figures"], run_dir=r["run_dir"]) for r in records]
    started = datetime.datetime.fromisoformat(manifest["started"]).timestamp()
    wall_time = max(f.stat().st_mtime for f in files) - started
    command = manifest["command"].split()
    option = lambda name, default=None: command[command.index(name) + 1] if name in command else default  # noqa: E731
    counts = {kind: sum(r.outcome == kind for r in results) for kind in OUTCOMES}
    workers = option("--workers")
    summary = SweepSummary(
        object_class=option("--object"), map=option("--map", "default building"), seed=int(option("--seed", "0")),
        samples=len(results), workers=int(workers) if workers else None,
        backends=[f"ray {option('--ray')}" if option("--ray") else f"{workers or 1} local processes"],
        delivered=counts[DELIVERED], delivery_rate=round(counts[DELIVERED] / len(results), 4), outcomes=counts,
        missions_per_hour=round(len(results) / wall_time * 3600, 1), wall_time=round(wall_time, 1),
        wall_profile=summed(r.wall_profile for r in results), results=results)
    record = json.loads(summary.to_json())
    record.update(partial=True, samples_planned=int(option("--samples")), command=manifest["command"])
    return record, results


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir", type=Path)
    parser.add_argument("out_dir", type=Path)
    parser.add_argument("--map", type=Path, default=None, help="the sweep's building (for a partial sweep's pictures)")
    args = parser.parse_args(argv)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    finished = args.sweep_dir / SUMMARY
    if finished.is_file():
        record = json.loads(finished.read_text(encoding="utf-8"))
        for picture in args.sweep_dir.glob("floor-*.png"):
            shutil.copy2(picture, args.out_dir / picture.name)
    else:
        from executive.batch.plots import sweep_floors
        from knowledge.maps import load_map

        record, results = _partial_summary(args.sweep_dir)
        semantic_map = load_map(args.map)
        sweep_floors(semantic_map, [(r.object, r.outcome) for r in results], args.out_dir,
                     f"{semantic_map.name}: {record['object_class']}, {len(results)} of "
                     f"{record['samples_planned']} samples from seed {record['seed']} (partial)")
    (args.out_dir / SUMMARY).write_text(json.dumps(_without_run_dirs(record), indent=2) + "\n", encoding="utf-8")
    print(json.dumps({k: v for k, v in record.items() if k != "results"}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
