"""How the learning model's two prior weights change its regret: prints JSON.

    .venv/bin/python benchmarks/bench_learning.py [--room-priors 10,20,40] [--site-priors 0.5,1,2,4]
        [--room-split-priors 1] [--room-prior-modes learned,fixed] [--checkpoints 20,60] [--seed 0]
        [--cases held-out|must-show|quick]

For every case (building, start, object: by default the held-out ones, objects other than the Cup and
the Sandwich of the must-show runs; `quick`: Kestrel Hall's Cup alone) and every triple (κ = room prior,
β = site prior, γ = room split prior, knowledge/building_model.py's LearningParameters; κ the median of κ's
prior where κ is learned, `--room-prior-modes learned`, else κ itself, the default), missions are drawn
from the case's default truth and recorded in a fresh experience store, as `eval --learn` records them;
at each checkpoint the optimal order is planned on the learned belief and its regret is its exact
expected cost under the truth over that of the optimal order planned on the truth. The missions record
sightings only: every evaluation mission finds its object, and the model takes no evidence from the
misses of a mission that saw it (knowledge/building_model.py), so planning a route per mission would
change nothing but the run time. `mean_regret` averages over the cases per pair and checkpoint.
"""
from __future__ import annotations

import argparse
import itertools
import json
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from knowledge import evaluation as ev  # noqa: E402
from knowledge.building_model import LearningParameters, SearchOutcome, Sighting  # noqa: E402
from knowledge.location_model import LocationModel  # noqa: E402
from knowledge.path_cost import RobotLocation  # noqa: E402
from knowledge.predicates import KnowledgeBase  # noqa: E402
from knowledge.search_strategies import plan  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ENG2 = ROOT.parent / "shared" / "data" / "knowrob"


@dataclass(frozen=True)
class Case:
    name: str
    map: str | None
    commonsense: str | None
    floor: int
    xy: tuple[float, float]
    object: str


def _cases(which: str) -> list[Case]:
    kestrel = lambda obj: Case(f"kestrel/{obj}", None, None, 3, (3.75, 3.5), obj)  # noqa: E731
    eng2 = lambda obj: Case(f"eng2/{obj}", str(ENG2 / "eng2.owl.in"), str(ENG2 / "omics_locations_2011.rdf"),  # noqa: E731
                            7, (5.94, 7.34), obj)
    heron = lambda obj: Case(f"heron/{obj}", str(ROOT / "tests" / "data" / "heron_annex.yaml"), None,  # noqa: E731
                             1, (6.0, 2.0), obj)
    if which == "must-show":
        return [make(obj) for make in (kestrel, eng2, heron) for obj in ("Cup", "Sandwich")]
    held_out = [kestrel(obj) for obj in ("Paper", "Towel", "Bottle", "Telephone")]
    held_out += [heron(obj) for obj in ("Paper", "Towel", "Bottle", "Telephone")]
    if ENG2.is_dir():
        held_out += [eng2(obj) for obj in ("Telephone", "LaptopComputer", "DrinkingGlass", "Bottle")]
    return held_out if which == "held-out" else [kestrel("Cup")]  # quick


def regrets(case: Case, parameters: LearningParameters, checkpoints: list[int], seed: int) -> dict[int, float]:
    """The optimal order's regret after each checkpoint's number of missions."""
    with tempfile.TemporaryDirectory() as directory:
        kb = KnowledgeBase.load(case.map, case.commonsense, experience_path=Path(directory) / "experience.sqlite",
                                learning=parameters)
        evaluator = ev.Evaluator.build(kb, case.object, RobotLocation(case.floor, *case.xy))
        truth = ev.default_truth(evaluator)
        bound = evaluator.truth_optimal_cost(truth)
        sources = dict(kb.location_model.sources)
        result = {}
        for mission in range(max(checkpoints) + 1):
            if mission in checkpoints:
                weight = ev.experience_weight(kb.experience.observation_count())
                model = LocationModel(sources, {"commonsense": 1.0 - weight, "experience": weight},
                                      kb.location_model.prior, kb.map.hierarchy)
                route = plan("optimal", evaluator.with_model(model))
                result[mission] = float(truth @ route.cumulative) / bound
            place = int(ev.draw_places(truth, mission, 1, seed)[0])
            kb.record_outcome(SearchOutcome(evaluator.concept, (Sighting(evaluator.candidates.names[place],
                                                                         evaluator.candidates.rooms[place]),)),
                              mission=f"mission-{mission}")
        kb.experience.close()
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    floats = lambda text: [float(v) for v in text.split(",")]  # noqa: E731
    parser.add_argument("--room-priors", type=floats, default=[10.0, 20.0, 40.0])
    parser.add_argument("--site-priors", type=floats, default=[0.5, 1.0, 2.0, 4.0])
    parser.add_argument("--room-split-priors", type=floats, default=[1.0])
    parser.add_argument("--room-prior-modes", type=lambda text: text.split(","), default=["fixed"],
                        help="learned (κ from its posterior, prior median κ) and/or fixed (κ itself)")
    parser.add_argument("--checkpoints", type=lambda text: [int(v) for v in text.split(",")], default=[20, 60])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cases", choices=("held-out", "must-show", "quick"), default="held-out")
    args = parser.parse_args()
    cases = _cases(args.cases)
    started = time.perf_counter()
    rows = []
    for alpha, beta, gamma, mode in itertools.product(args.room_priors, args.site_priors, args.room_split_priors,
                                                      args.room_prior_modes):
        if mode not in ("learned", "fixed"):
            parser.error(f"--room-prior-modes: {mode!r} is neither learned nor fixed")
        parameters = LearningParameters(alpha, beta, gamma, learn_room_prior=mode == "learned")
        per_case = {case.name: regrets(case, parameters, args.checkpoints, args.seed) for case in cases}
        rows.append({"room_prior": alpha, "site_prior": beta, "room_split_prior": gamma, "room_prior_mode": mode,
                     "mean_regret": {str(k): round(float(np.mean([r[k] for r in per_case.values()])), 4)
                                     for k in args.checkpoints},
                     "regret": {name: {str(k): round(v, 4) for k, v in r.items()} for name, r in per_case.items()}})
        print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    best = {str(k): min(rows, key=lambda row: row["mean_regret"][str(k)]) for k in args.checkpoints}
    print(json.dumps({"cases": [case.name for case in cases], "seed": args.seed, "rows": rows,
                      "best": {k: {"room_prior": row["room_prior"], "room_prior_mode": row["room_prior_mode"],
                                   "site_prior": row["site_prior"],
                                   "room_split_prior": row["room_split_prior"], "mean_regret": row["mean_regret"][k]}
                               for k, row in best.items()},
                      "seconds": round(time.perf_counter() - started, 1)}, indent=2))


if __name__ == "__main__":
    main()
