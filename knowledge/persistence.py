"""How long an object stays where it was seen: a moving rate per object class, learned from what the robot saw.

The model. An object stays where it was put until someone moves it; moves come as a Poisson process of rate λ
per object class (cups are carried about, kettles hardly ever), so the time an object stays is exponential and
memoryless: the chance that it is still where it was seen depends on the time since that sighting alone,
e^{-λ·Δ}. A move takes it to another site (knowledge/instance_belief.py says which).

The prior. λ ~ Gamma(shape α0, rate β0) with α0 = 1 and β0 = one day (`PersistencePrior`): "one move seen in a
day of watching". A day is the rhythm objects in offices and kitchens are rearranged by (a working day, a
cleaner's round); shape 1 makes the prior the exponential distribution, the least informative one of that
mean, and worth one observed move, so a few moves or a few days of the building's own evidence outweigh it.
Its prior predictive is P(still there after Δ) = (β0 / (β0 + Δ))^α0 = 1 / (1 + Δ / day).

The evidence, per known object, is a sequence of stretches (`Stretch`): from a sighting at a site to the next
sighting, or to now, with the misses at that site in between (searches from there that saw no object of its
class, each with the detector's reliability r at the distance it was made from, as the building model weighs
misses). With τ_1 < ... < τ_n the misses' times after the sighting and τ_0 = 0:

    P(misses, not moved by Δ)  = e^{-λΔ} · Π_l (1 − r_l)
    P(misses, moved by Δ)      = Σ_{m=0..n} (e^{-λτ_m} − e^{-λτ_{m+1}}) · Π_{l≤m} (1 − r_l),  τ_{n+1} = Δ

(a move between the m-th and the next miss explains the misses after it). A stretch that ended with a sighting
elsewhere has the second likelihood; one that ended with a re-sighting at the same site, the first plus the
second times the chance that a moved object is back there (the class's belief at the site: it may have left and
returned); an open one (not seen since) the sum of both, which depends on the misses only. Only stretches of
staying are conjugate to the Gamma prior (each adds its Δ to β); a move or a miss is not, so the posterior is
evaluated exactly on a grid of rates (`RATE_GRID`, 40 a decade, log-spaced from once in 100 000 years to once
a second; with stays alone it is the Gamma(α0, β0 + ΣΔ) of the conjugate update, which a test checks).

P(still there now) for an object with an open stretch follows by Bayes from the same two likelihoods, averaged
over the rate's posterior: decays with the time since the sighting, drops with every miss there (by how reliable
the miss was), and is back near 1 after the next sighting. Every time is the caller's clock (seconds; the
mission's or the evaluation's), so figures replay exactly.
"""
from __future__ import annotations

import datetime
import logging
import math
from dataclasses import dataclass
from typing import Literal, Sequence

import numpy as np

log = logging.getLogger(__name__)

DAY = 86400.0  # seconds
RATE_GRID = np.logspace(-12.5, 0.0, 501)  # moves per second: from once in ~10^5 years to once a second
_LOG_STEP = float(np.log(RATE_GRID[1] / RATE_GRID[0]))

Ending = Literal["stayed", "moved", "open"]


def moment(value: object) -> float:
    """A time as seconds since the epoch, from a number, a datetime or an ISO 8601 text (UTC unless it names a
    zone): how scenarios and commands give the clock beliefs are computed at. ValueError for anything else."""
    if isinstance(value, str):
        try:
            value = datetime.datetime.fromisoformat(value.strip())
        except ValueError:
            try:
                value = float(value)
            except ValueError:
                raise ValueError(f"{value!r} is no time: give seconds since the epoch or an ISO 8601 date and time "
                                 f"such as 2026-01-05T09:00:00Z") from None
    if isinstance(value, datetime.datetime):
        return (value if value.tzinfo else value.replace(tzinfo=datetime.timezone.utc)).timestamp()
    if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value):
        return float(value)
    raise ValueError(f"{value!r} is no time: give seconds since the epoch or an ISO 8601 date and time "
                     f"such as 2026-01-05T09:00:00Z")


def when(time: float) -> str:
    """A clock time as ISO 8601 in UTC, to the second."""
    return datetime.datetime.fromtimestamp(time, datetime.timezone.utc).isoformat(timespec="seconds").replace(
        "+00:00", "Z")


@dataclass(frozen=True)
class PersistencePrior:
    """The Gamma prior of a class's moving rate λ (per second): `moves` observed in `watched` seconds."""

    moves: float = 1.0  # α0, the shape
    watched: float = DAY  # β0, the rate (s)

    def __post_init__(self) -> None:
        for name in ("moves", "watched"):
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise ValueError(f"{name} must be positive and finite, got {value}")

    @property
    def mean_rate(self) -> float:
        return self.moves / self.watched

    def log_density(self, rates: np.ndarray) -> np.ndarray:
        """log of the Gamma density at `rates`, up to a constant."""
        return (self.moves - 1.0) * np.log(rates) - self.watched * rates


@dataclass(frozen=True)
class Stretch:
    """An object's time at one site: from a sighting there, `duration` seconds to how it ended (`ending`:
    seen there again, seen elsewhere, or not seen since: then `duration` is up to now), with the misses at the
    site in between as (seconds after the sighting, reliability). `return_probability`: for a stretch that
    ended with a re-sighting, the chance that an object moved away is back there (the class's belief there)."""

    duration: float
    ending: Ending
    misses: tuple[tuple[float, float], ...] = ()
    return_probability: float = 0.0

    def __post_init__(self) -> None:
        if not self.duration >= 0:
            raise ValueError(f"a stretch's duration must be non-negative, got {self.duration}")
        if any(not 0 <= t <= self.duration or not 0 <= r <= 1 for t, r in self.misses):
            raise ValueError("a stretch's misses must lie within it, with reliabilities in [0, 1]")


def _log_not_moved(rates: np.ndarray, elapsed: float, misses: Sequence[tuple[float, float]]) -> np.ndarray:
    """log P(misses, not moved within `elapsed`) over `rates`."""
    survive = sum(math.log1p(-r) if r < 1 else -math.inf for _, r in misses)
    return -rates * elapsed + survive


def _log_moved(rates: np.ndarray, elapsed: float, misses: Sequence[tuple[float, float]]) -> np.ndarray:
    """log P(misses, moved within `elapsed`) over `rates`: a move between consecutive misses explains the later ones."""
    times = [0.0, *sorted(t for t, _ in misses), elapsed]
    reliabilities = [r for _, r in sorted(misses)]
    terms = []
    survive = 0.0  # log Π_{l≤m} (1 − r_l)
    for m in range(len(times) - 1):
        if m > 0:
            r = reliabilities[m - 1]
            survive += math.log1p(-r) if r < 1 else -math.inf
        gap = times[m + 1] - times[m]
        if gap <= 0 or survive == -math.inf:
            continue
        terms.append(-rates * times[m] + np.log(-np.expm1(-rates * gap)) + survive)
    return np.logaddexp.reduce(terms, axis=0) if terms else np.full(len(rates), -np.inf)


def stretch_log_likelihood(stretch: Stretch, rates: np.ndarray = RATE_GRID) -> np.ndarray:
    """log P(what was seen of the stretch | λ) over `rates` (up to a constant that does not depend on λ)."""
    stayed = _log_not_moved(rates, stretch.duration, stretch.misses)
    moved = _log_moved(rates, stretch.duration, stretch.misses)
    if stretch.ending == "moved":
        return moved
    if stretch.ending == "stayed":
        back = math.log(stretch.return_probability) if stretch.return_probability > 0 else -math.inf
        return np.logaddexp(stayed, moved + back)
    return np.logaddexp(stayed, moved)  # open: whatever happened after the last miss is unobserved


@dataclass(frozen=True)
class MovingRate:
    """The posterior over one class's moving rate, on RATE_GRID (weights sum to 1)."""

    weights: np.ndarray
    stretches: int  # how many stretches it was learned from

    @property
    def mean(self) -> float:
        """The posterior mean rate (moves per second)."""
        return float(self.weights @ RATE_GRID)

    def still_there(self, elapsed: float, misses: Sequence[tuple[float, float]] = ()) -> float:
        """P(not moved since the sighting `elapsed` seconds ago | the misses at its site since, as (seconds after the
        sighting, reliability)): `located` with nothing known of anywhere else."""
        return self.located(elapsed, [(t, 0, r) for t, r in misses], 0, np.array([0.0, 1.0]))[0]

    def located(self, elapsed: float, misses: Sequence[tuple[float, int, float]], origin: int,
                destination: np.ndarray) -> tuple[float, np.ndarray]:
        """(P(not moved since the sighting at site `origin`, `elapsed` seconds ago), where it is if it moved) given the
        searches since that did not see it, as (seconds after the sighting, site index, reliability r), and
        `destination`, where a move takes it (over the same sites); this posterior over the rate must include the
        object's open stretch (its misses at its own site: `learn`).

        A filter over the sites for every rate of the grid: from the sighting, moves at the rate carry the object to
        `destination` (again and again: a site searched hours ago may hold it by now), each search that missed it
        keeps 1 − r of what was believed there. The rates are then weighed by their posterior given everything but
        this object's open stretch, times the filter's own likelihood of that stretch."""
        destination = np.asarray(destination, dtype=float)
        destination = destination / destination.sum()
        by_time: dict[float, list[tuple[int, float]]] = {}
        for t, site, r in misses:
            by_time.setdefault(min(t, elapsed), []).append((site, r))
        belief = np.zeros((len(RATE_GRID), len(destination)))
        belief[:, origin] = 1.0  # unnormalised: its total is the likelihood of the searches so far
        unmoved = np.ones(len(RATE_GRID))
        before = 0.0
        for t in [*sorted(by_time), elapsed]:
            stay = np.exp(-RATE_GRID * (t - before))
            belief = stay[:, None] * belief + ((1.0 - stay) * belief.sum(axis=1))[:, None] * destination[None, :]
            unmoved *= stay
            kept = np.ones(len(destination))
            for site, r in by_time.get(t, ()):
                kept[site] *= 1.0 - r
            belief *= kept[None, :]
            unmoved *= kept[origin]
            by_time.pop(t, None)
            before = t
        own = stretch_log_likelihood(Stretch(elapsed, "open", tuple((t, r) for t, site, r in misses if site == origin)))
        with np.errstate(divide="ignore", invalid="ignore"):
            weight = np.where(self.weights > 0, self.weights / np.exp(own), 0.0)  # the posterior without the stretch
        total = float(weight @ belief.sum(axis=1))
        if not total > 0:
            return 0.0, destination
        still = float(np.clip(weight @ unmoved / total, 0.0, 1.0))
        moved = weight @ belief / total
        moved[origin] -= still
        moved = np.maximum(moved, 0.0)
        return still, (moved / moved.sum() if moved.sum() > 0 else destination)


def learn(stretches: Sequence[Stretch], prior: PersistencePrior = PersistencePrior()) -> MovingRate:
    """The posterior over a class's moving rate given its objects' stretches."""
    log_weights = prior.log_density(RATE_GRID) + np.log(RATE_GRID) + _LOG_STEP  # a log-spaced grid's Jacobian
    used = 0
    for stretch in stretches:
        likelihood = stretch_log_likelihood(stretch)
        if not np.isfinite(likelihood).any():
            # seen back at a site after a miss there that could not have missed it, where the class is never
            # expected: evidence the model cannot explain, left out rather than let it rule out every rate
            log.warning("a stretch no moving rate explains is left out: %s", stretch)
            continue
        log_weights = log_weights + likelihood
        used += 1
    weights = np.exp(log_weights - log_weights.max())
    weights /= weights.sum()
    weights.setflags(write=False)
    return MovingRate(weights, used)
