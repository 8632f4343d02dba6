"""The deep Q-network's configuration: every value, published or fixed here, with its reason.

Kept apart from ``dqn.py`` so that listing the choices (which every report does) needs no
Numba import.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, fields
from typing import Any

__all__ = ["DTYPES", "ENCODINGS", "INITS", "LOSSES", "N_ACTIONS", "DQNConfig"]

N_ACTIONS = 8
ENCODINGS = ("onehot", "coords")
LOSSES = ("huber", "mse")
INITS = ("he", "glorot")
DTYPES = ("float32", "float64")


def _choice(default: Any, reason: str, *, published: bool = False) -> Any:
    """Declare a config field whose reason (and whether it is published) travels with it."""
    return field(default=default, metadata={"reason": reason, "published": published})


@dataclass(frozen=True)
class DQNConfig:
    """Fix every DQN hyperparameter in one place: the published ones and our choices."""

    # ---- published ([Re] paper §4, quoting the original study) ----------------------------
    learning_rate: float = _choice(1e-3, "Published: learning rate 10^-3.", published=True)
    epsilon_start: float = _choice(1.0, "Published: ε starts at 1.0.", published=True)
    epsilon_end: float = _choice(0.01, "Published: ε floor 0.01.", published=True)
    epsilon_decay: float = _choice(
        0.995, "Published: ε multiplied by 0.995 after every episode.", published=True
    )
    target_update: int = _choice(
        10,
        "Published: target network updated every 10 steps; read as a hard copy every 10 "
        "environment steps (one gradient step per environment step, so also every 10 updates).",
        published=True,
    )
    memory: int = _choice(
        10_000, "Published: replay memory of 10 000 transitions (FIFO ring).", published=True
    )
    hidden: int = _choice(
        64, "Published: two fully connected hidden layers of 64 units.", published=True
    )
    gamma: float = _choice(
        0.99, "Published for the study (policy iteration's discount, §4).", published=True
    )

    # ---- unpublished: our choices, fixed once ----------------------------------------------
    batch_size: int = _choice(
        64,
        "A common minibatch size for small DQNs; equal to the layer width, so every update "
        "is a few (64, n) x (n, 64) matrix products.",
    )
    loss: str = _choice(
        "huber",
        "Huber (δ = 1) as in Mnih et al. 2015 (their TD-error clipping): a -10 collision or "
        "an early bootstrap error of ~20 cannot produce an outsized step.",
    )
    huber_delta: float = _choice(1.0, "Mnih et al. 2015's clipping range [-1, 1].")
    adam_beta1: float = _choice(0.9, "Kingma & Ba's default, as in PyTorch and Keras.")
    adam_beta2: float = _choice(0.999, "Kingma & Ba's default, as in PyTorch and Keras.")
    adam_eps: float = _choice(1e-8, "Kingma & Ba's default (PyTorch's).")
    grad_clip: float = _choice(
        0.0,
        "No gradient-norm clipping (0 = off): Huber already bounds each sample's output "
        "gradient by δ and Adam normalises the step size, so a clip would be a further knob.",
    )
    train_every: int = _choice(
        1, "One gradient step per environment step, the simplest reading of 'every 10 steps'."
    )
    learning_starts: int = _choice(
        64, "Updates begin as soon as the memory holds one minibatch: the budget is small."
    )
    max_steps: int = _choice(
        0,
        "Episode step cap; 0 means 4 x rows x cols x period, the cap dp.greedy_path uses, so "
        "training episodes, evaluation rollouts and the other solvers share one horizon. A "
        "capped episode is truncated, not terminal: its last transition still bootstraps.",
    )
    init: str = _choice(
        "he",
        "He-normal weights for the ReLU layers (He et al. 2015, variance-preserving for "
        "ReLU), Glorot-uniform for the linear output layer, zero biases.",
    )
    encoding: str = _choice(
        "onehot",
        "One-hot cell + one-hot previous heading (9) + one-hot phase on a dynamic map: "
        "exactly the tabular state, no geometric prior; 'coords' is the alternative.",
    )
    eval_episodes: int = _choice(
        100,
        "Greedy rollouts under the training slip for .success (Monte-Carlo sd <= 0.05); "
        "with slip 0 the rollout is deterministic and one suffices.",
    )

    dtype: str = _choice(
        "float32",
        "Network weights, activations, gradients, Adam moments and replay rewards in float32, "
        "the default of PyTorch and Keras (the original does not say which it used); it "
        "halves the memory traffic of the 64-unit layers, and one run is 2.3-2.9x faster "
        "(benchmarks/README.md). Each update matches the float64 reference to 1e-6 "
        "relative (tests/test_dqn.py); 'float64' is the alternative. Returns, evaluation "
        "and the environment stay float64.",
    )

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(f.default, str):
                continue
            kind = int if isinstance(f.default, int) else numbers.Real
            if isinstance(value, bool) or not isinstance(value, kind):
                noun = "an integer" if kind is int else "a real number"
                raise ValueError(f"'{f.name}' must be {noun} (got {value!r})")
            if kind is not int and not math.isfinite(value):
                raise ValueError(f"'{f.name}' must be finite (got {value!r})")
        for name in ("learning_rate", "huber_delta", "adam_eps"):
            if getattr(self, name) <= 0:
                raise ValueError(f"'{name}' must be > 0 (got {getattr(self, name)!r})")
        for name in ("target_update", "memory", "hidden", "batch_size", "train_every",
                     "eval_episodes"):
            if getattr(self, name) < 1:
                raise ValueError(f"'{name}' must be >= 1 (got {getattr(self, name)!r})")
        for name in ("learning_starts", "max_steps"):
            if getattr(self, name) < 0:
                raise ValueError(f"'{name}' must be >= 0 (got {getattr(self, name)!r})")
        if self.grad_clip < 0:
            raise ValueError(f"'grad_clip' must be >= 0 (got {self.grad_clip!r})")
        for name in ("epsilon_start", "epsilon_end", "epsilon_decay", "gamma"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"'{name}' must be in [0, 1] (got {getattr(self, name)!r})")
        for name in ("adam_beta1", "adam_beta2"):
            if not 0.0 <= getattr(self, name) < 1.0:
                raise ValueError(f"'{name}' must be in [0, 1) (got {getattr(self, name)!r})")
        if self.batch_size > self.memory:
            raise ValueError(
                f"'batch_size' must be <= memory ({self.memory}) (got {self.batch_size!r})"
            )
        for name, allowed in (("loss", LOSSES), ("init", INITS), ("encoding", ENCODINGS),
                              ("dtype", DTYPES)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"'{name}' must be one of {allowed} (got {getattr(self, name)!r})")

