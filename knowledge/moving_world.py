"""A building whose objects move between missions: the evaluation's world when objects are not where they were seen.

`eval --learn --moving` (and nothing else: without it every mission's object is a fresh draw from the truth, as
before) runs its missions in this world:

- `objects` objects of the class (default 3), each known as itself once seen (as its logo identifies a cup), start
  at sites drawn from the truth;
- missions come at times t_k = t_0 + Σ gaps, the gaps exponential with mean `interval` (default 2 h: requests as
  a Poisson process); t_0 is EVALUATION_EPOCH, and only differences matter;
- before each mission but the first, every object is moved, independently, with probability 1 − e^{-ρ·gap}: ρ is
  its class's rate (MOVING_RATES: people carry cups about a few times a working day, eat sandwiches, hardly ever
  move a kettle), and a move takes it to a site drawn from the truth without its present one;
- each mission asks for one of the objects, drawn uniformly.

Every draw comes from a generator seeded by (seed, mission, stream) alone, so the world at mission k is the same
whoever asks and however often; a second run over the same experience store replays the world up to where the
first stopped. These rates are the simulated world's, not the robot's: the robot learns them (knowledge/persistence.py,
from its prior).

The truth at a mission's moment, what regret is measured against, is where the sought object is given the world's
process (its true rate, moves drawn from the truth) and everything the robot saw of it (`observed_truth`): a filter
over the sites from the truth (where it was put), at each mission conditioned on what the robot saw (the object at
the site it was seen at, else at none of the sites searched: perception is reliable in the evaluation), between
missions carried forward by the process (there with e^{-ρ·gap}, else at a site drawn from the truth without it).
It is the distribution the world's draws follow given that record, so an order's exact expected cost under it is
what the order costs on average; the optimal order planned on it, the bound, is the best a robot that knew the
building's dynamics could do with what it had seen, and the regret is the price of having to learn them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from knowledge.semantic_map import TypeHierarchy

EVALUATION_EPOCH = 1767225600.0  # 2026-01-01T00:00:00Z, the first mission's time (s)
HOUR = 3600.0
MOVING_RATES: dict[str, float] = {  # moves per hour of one object of the class, in the simulated building
    "Cup": 1 / 8,  # to meetings, the kitchen, back to the desk
    "Sandwich": 1 / 4,  # taken out, carried to a table, eaten
    "Bowl-Eating": 1 / 12,
    "Bottle": 1 / 12,
    "Tray": 1 / 72,
    "Kettle": 1 / 720,  # once a month
}
DEFAULT_RATE = 1 / 24  # moves per hour of a class MOVING_RATES does not name (nor any ancestor of it)
DEFAULT_OBJECTS = 3
DEFAULT_INTERVAL = 2.0  # hours between missions, on average
_GAP, _TARGET, _MOVES, _START = range(4)  # the draws' streams


def moving_rate(object_class: str, hierarchy: TypeHierarchy | None = None) -> float:
    """The simulated world's rate for the class (moves per second): its own, else its nearest ancestor's."""
    if object_class in MOVING_RATES:
        return MOVING_RATES[object_class] / HOUR
    if hierarchy is not None:
        named = [a for a in hierarchy.ancestors.get(object_class, ()) if a in MOVING_RATES]
        if named:
            nearest = max(named, key=lambda a: (len(hierarchy.ancestors.get(a, ())), a))
            return MOVING_RATES[nearest] / HOUR
    return DEFAULT_RATE / HOUR


@dataclass(frozen=True)
class WorldState:
    """The world at a mission: its time (s), the gap since the mission before (s) and every object's site."""

    time: float
    gap: float
    sites: tuple[int, ...]


@dataclass(frozen=True)
class Observation:
    """What the robot saw at one mission: the sites it searched, and the site it saw each object at that it saw."""

    searched: frozenset[int]
    seen: Mapping[int, int] = field(default_factory=dict)  # object -> site


def _draw(distribution: np.ndarray, u: float) -> int:
    cdf = np.cumsum(distribution)
    return int(min(np.searchsorted(cdf, u * cdf[-1], side="right"), len(distribution) - 1))


def _without(truth: np.ndarray, site: int) -> np.ndarray:
    """The truth with `site` left out, renormalised (where a move from there goes)."""
    rest = truth.copy()
    rest[site] = 0.0
    total = rest.sum()
    return rest / total if total > 0 else truth


class MovingWorld:
    """The objects of one class in a building over a sequence of missions (see the module docstring)."""

    def __init__(self, truth: np.ndarray, rate: float, objects: int = DEFAULT_OBJECTS,
                 interval: float = DEFAULT_INTERVAL * HOUR, seed: int = 0):
        if objects < 1:
            raise ValueError(f"a moving world needs at least one object, got {objects}")
        if not (interval > 0 and math.isfinite(interval)):
            raise ValueError(f"the mean interval between missions must be positive, got {interval}")
        if not (rate >= 0 and math.isfinite(rate)):
            raise ValueError(f"a moving rate must be non-negative and finite, got {rate}")
        self.truth = np.asarray(truth, dtype=float)
        self.rate, self.objects, self.interval, self.seed = rate, objects, interval, seed
        self._states: list[WorldState] = []  # missions 0, 1, ... as far as asked for

    def _rng(self, mission: int, stream: int) -> np.random.Generator:
        return np.random.default_rng([self.seed, mission, stream])

    def state(self, mission: int) -> WorldState:
        """Where every object is at mission `mission` (0-based), and when it is."""
        if mission < 0:
            raise ValueError(f"missions are numbered from 0, got {mission}")
        while len(self._states) <= mission:
            self._states.append(self._next(len(self._states)))
        return self._states[mission]

    def _next(self, mission: int) -> WorldState:
        if mission == 0:
            u = self._rng(0, _START).random(self.objects)
            return WorldState(EVALUATION_EPOCH, 0.0, tuple(_draw(self.truth, float(x)) for x in u))
        before = self._states[mission - 1]
        gap = float(self._rng(mission, _GAP).exponential(self.interval))
        moves = self._rng(mission, _MOVES).random((self.objects, 2))
        moved = 1.0 - math.exp(-self.rate * gap)
        sites = tuple(_draw(_without(self.truth, site), float(where)) if u < moved else site
                      for site, (u, where) in zip(before.sites, moves))
        return WorldState(before.time + gap, gap, sites)

    def target(self, mission: int) -> int:
        """The object mission `mission` asks for."""
        return int(self._rng(mission, _TARGET).integers(self.objects))

    def carried(self, distribution: np.ndarray, gap: float) -> np.ndarray:
        """An object's site distribution `gap` seconds on: there with e^{-ρ·gap}, else moved to a site drawn from the
        truth without the one it was at (O(sites): the move's normaliser is summed once)."""
        stay = math.exp(-self.rate * gap)
        elsewhere = 1.0 - self.truth
        movable = elsewhere > 0
        leaving = np.where(movable, distribution / np.where(movable, elsewhere, 1.0), 0.0)
        moved = self.truth * (leaving.sum() - leaving)
        result = stay * distribution + (1.0 - stay) * (moved + np.where(movable, 0.0, distribution))
        return result / result.sum()

    def observed_truth(self, mission: int, target: int, observations: Sequence[Observation]) -> np.ndarray:
        """Where object `target` is at mission `mission`, given the process and `observations[m]`, what the robot saw
        at each mission m before (see the module docstring)."""
        if len(observations) < mission:
            raise ValueError(f"the truth at mission {mission} needs what was seen at the {mission} missions before")
        belief = self.truth.copy()
        for m in range(1, mission + 1):
            seen = observations[m - 1]
            if target in seen.seen:
                belief = np.zeros(len(belief))
                belief[seen.seen[target]] = 1.0
            else:
                belief[list(seen.searched)] = 0.0
                if belief.sum() <= 0:
                    raise ValueError(f"object {target} was nowhere the robot did not search at mission {m - 1}")
                belief /= belief.sum()
            belief = self.carried(belief, self.state(m).gap)
        return belief
