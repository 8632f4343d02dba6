"""The amortisation cost model of the [Re] paper (§7.5, Figure 3): learn once or replan always.

A learned policy pays its training interactions once and then a (small) look-up cost per
traversal; a replanning planner pays its node expansions on every traversal. Costs are
in the hardware-independent units the [Re] paper uses (environment interactions, node
expansions), and are passed in as measured figures, never built in.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

__all__ = ["break_even", "cumulative_costs"]


def _check_cost(name: str, value: Any) -> float:
    """Return ``value`` as a float, or raise unless it is a finite number >= 0."""
    if (isinstance(value, bool) or not isinstance(value, numbers.Real)
            or not math.isfinite(value) or value < 0):
        raise ValueError(f"'{name}' must be a finite number >= 0 (got {value!r})")
    return float(value)


def _traversal_counts(traversals: Any) -> np.ndarray:
    """Return traversal counts (n,): 0..N for an int N, else the given 1-D counts."""
    if isinstance(traversals, numbers.Integral) and not isinstance(traversals, bool):
        if traversals < 0:
            raise ValueError(f"'traversals' must be >= 0 (got {traversals!r})")
        return np.arange(int(traversals) + 1, dtype=np.float64)
    counts = np.asarray(traversals, dtype=np.float64)
    if counts.ndim != 1 or not np.all(np.isfinite(counts)) or np.any(counts < 0):
        raise ValueError(
            f"'traversals' must be an int or a 1-D array of counts >= 0 (got {traversals!r})"
        )
    return counts


def cumulative_costs(
    train_cost: float,
    per_traversal_cost: float,
    traversals: int | Any,
    *,
    policy_cost: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Return (learned, replanning) cumulative costs after each traversal count, each (n,).

    ``learned[i] = train_cost + policy_cost * n[i]`` and ``replanning[i] =
    per_traversal_cost * n[i]``, where ``n`` is ``0..traversals`` for an int, else the
    given counts.
    """
    train = _check_cost("train_cost", train_cost)
    per = _check_cost("per_traversal_cost", per_traversal_cost)
    policy = _check_cost("policy_cost", policy_cost)
    n = _traversal_counts(traversals)
    return train + policy * n, per * n


def break_even(train_cost: float, per_traversal_cost: float, policy_cost: float = 0.0) -> float:
    """Return the traversals after which learning is cheaper (inf if it never is).

    ``train_cost / (per_traversal_cost - policy_cost)``: on the [Re] paper's figures
    (34 612 interactions, 434 nodes per traversal) it is 79.8, "approximately 80".
    """
    train = _check_cost("train_cost", train_cost)
    per = _check_cost("per_traversal_cost", per_traversal_cost)
    policy = _check_cost("policy_cost", policy_cost)
    saving = per - policy
    if saving <= 0:
        return math.inf
    return train / saving
