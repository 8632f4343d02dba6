"""Q-learning's configuration and unstated choices: plain data, no Numba.

Kept apart from ``qlearning`` (whose loops Numba compiles) so that listing the domain's
choices, registering the solver or validating a claim never pays for importing Numba.
``qlearning`` re-exports ``QLConfig``, ``DEFAULTS`` and ``choices``.
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

__all__ = ["DEFAULTS", "INITS", "OBSERVATIONS", "OBSERVATION_CHOICE", "SOLVER", "QLConfig",
           "choices", "epsilon_floor_binds"]

# Q-table initialisations and what the table is indexed by (``qlearning`` re-exports them).
INITS = ("zero", "heuristic")
OBSERVATIONS = ("state", "cell")


def _check_range(name: str, value: Any, lo: float, hi: float) -> None:
    """Raise unless ``value`` is a real number in [lo, hi]."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not lo <= value <= hi:
        raise ValueError(f"'{name}' must be in [{lo:g}, {hi:g}] (got {value!r})")


def _check_positive_int(name: str, value: Any) -> None:
    """Raise unless ``value`` is an integer >= 1."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise ValueError(f"'{name}' must be a positive integer (got {value!r})")


@dataclass(frozen=True)
class QLConfig:
    """Q-learning's unpublished hyperparameters, fixed once (reasons in docs/learning.md)."""

    # Published for the original study's policy iteration; the same return is optimised.
    gamma: float = 0.99
    # Unpublished: the textbook constant step size (Sutton & Barto's tabular examples); a
    # constant keeps tracking the stochastic-slip targets instead of freezing them.
    alpha: float = 0.1
    # The only exploration schedule the original study publishes (for its DQN): ε from 1.0,
    # ×0.995 after each episode, floor 0.01.
    epsilon_start: float = 1.0
    epsilon_decay: float = 0.995
    epsilon_min: float = 0.01
    # The only episode budget the original study publishes (its DQN's 1000 episodes).
    episodes: int = 1000
    # Episode step cap = factor × cells: a random walk must be able to reach the goal in
    # the early, fully exploring episodes, but wandering must stay bounded.
    step_cap_factor: int = 4
    # Greedy rollouts under the training slip that estimate the success rate (5 % steps).
    eval_rollouts: int = 20

    def __post_init__(self) -> None:
        for name in ("gamma", "epsilon_start", "epsilon_min"):
            _check_range(name, getattr(self, name), 0.0, 1.0)
        for name in ("alpha", "epsilon_decay"):
            value = getattr(self, name)
            if not (isinstance(value, numbers.Real) and 0.0 < value <= 1.0):
                raise ValueError(f"'{name}' must be in (0, 1] (got {value!r})")
        if self.epsilon_min > self.epsilon_start:
            raise ValueError(
                f"'epsilon_min' must be <= 'epsilon_start' (got {self.epsilon_min!r})"
            )
        for name in ("episodes", "step_cap_factor", "eval_rollouts"):
            _check_positive_int(name, getattr(self, name))


DEFAULTS = QLConfig()


def epsilon_floor_binds(params: Mapping[str, Any]) -> bool:
    """Return whether ε reaches its floor ``epsilon_min`` within the run's episodes.

    Training decays ε as ``eps = max(epsilon_min, eps * epsilon_decay)`` after each
    episode; while the product stays above the floor, ``max`` returns the product, so a
    run whose ε never falls to the floor is the same run whatever the floor. Computed
    with the same float operations as training, so the answer is exact.
    """
    p = {**asdict(DEFAULTS), **params}
    eps, decay = float(p["epsilon_start"]), float(p["epsilon_decay"])
    floor = float(p["epsilon_min"])
    # The episodes' ε are eps_0 .. eps_(n-1): the update after the last one is never used.
    for _ in range(int(p["episodes"]) - 1):
        nxt = eps * decay
        if not nxt > floor:
            return True  # from here the floor can decide ε (at equality both are the same)
        eps = nxt
    return False

_REASONS = {
    "gamma": "Published for the original study's policy iteration; Q-learning optimises the "
    "same discounted return.",
    "alpha": "Unpublished learning rate: the textbook constant 0.1; a constant step keeps "
    "tracking the slip-noisy targets.",
    "epsilon_start": "The original study's only published exploration schedule (its DQN).",
    "epsilon_decay": "The original study's only published exploration schedule (its DQN), "
    "applied once per episode.",
    "epsilon_min": "The original study's only published exploration schedule (its DQN).",
    "episodes": "Default training budget: the only episode count the original study "
    "publishes (its DQN's 1000 episodes).",
    "step_cap_factor": "Unpublished episode step cap, as a multiple of the number of cells: "
    "long enough for an exploring walk to reach the goal, bounded against wandering.",
    "eval_rollouts": "Unpublished evaluation protocol: greedy rollouts under the training "
    "slip; success is the fraction that reach the goal within the step cap.",
}
_ALTERNATIVES: dict[str, tuple[Any, ...]] = {
    # Published (the original's discount, 0.99): listed for the record, never varied.
    "gamma": (),
    "alpha": (0.05, 0.5),
    "epsilon_start": (0.5,),
    "epsilon_decay": (0.99, 0.999),
    "epsilon_min": (0.0, 0.05),
    "episodes": (500, 2000),
    "step_cap_factor": (1, 10),
    "eval_rollouts": (100,),
}


# Not a hyperparameter but a specification choice, so a keyword of its own (like ``init``).
OBSERVATION_CHOICE = (
    "observation",
    "state",
    "The issue's specification: the learner sees the same state as policy iteration "
    "(phase, cell, previous heading), so the direction-change penalty is Markov. The [Re] "
    "paper does not say what its learner observed; a cell-only table (heading hidden, the "
    "penalty still charged) is the reasonable alternative.",
    ("cell",),
)


# The solver whose choices these are. The DQN has an `episodes` parameter too, but its
# 1000 episodes are published ([Re] §4): only Q-learning's budget is an unstated choice.
SOLVER = "q_learning"


def choices() -> list[Any]:
    """Return Q-learning's unstated choices as registry ``Choice`` records."""
    from audit.plugins import Choice  # local: the domain does not depend on the plugin API

    return [
        Choice(f"{name}", value, _REASONS[name], _ALTERNATIVES[name], solvers=(SOLVER,))
        for name, value in asdict(DEFAULTS).items()
    ] + [Choice(*OBSERVATION_CHOICE, solvers=(SOLVER,))]
