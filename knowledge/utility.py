"""Utilities of search locations (Kunze et al. 2012, eqs. 2 and 5).

U(r) = 1 / (atan(path cost) + ε): bounded, so it weighs less than the probability of success (the
paper's stated intent), and ε = 0.01 keeps it finite at distance zero. A location with no path (infinite
cost) has utility 0 rather than atan's limit, so it can never be chosen. EU(r) = P(ρ|x)·U(r).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

EPSILON = 0.01


def utility(path_cost: ArrayLike, epsilon: float = EPSILON) -> np.ndarray | float:
    """U for one cost or an array of costs (metres); infinite cost -> 0."""
    if epsilon <= 0:
        raise ValueError(f"utility ε must be positive, got {epsilon}")
    costs = np.asarray(path_cost, dtype=float)
    if np.any(costs < 0):
        raise ValueError("path costs must be non-negative")
    with np.errstate(divide="ignore"):
        values = np.where(np.isinf(costs), 0.0, 1.0 / (np.arctan(costs) + epsilon))
    return float(values) if values.ndim == 0 else values


def expected_utility(probability: ArrayLike, utility_value: ArrayLike) -> np.ndarray | float:
    """EU = P(ρ|x)·U(r), elementwise."""
    values = np.asarray(probability, dtype=float) * np.asarray(utility_value, dtype=float)
    return float(values) if values.ndim == 0 else values
