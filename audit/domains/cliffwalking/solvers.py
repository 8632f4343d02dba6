"""The cliff walking's three learners as the plugin API sees them: declarations and run functions.

A run's cache key names the code of the module that defines its function and of the
package modules that module imports (`audit.cache.code_fingerprint`): this one imports the
settings, the model and the learners, never the figures, so an edit to a figure leaves
every cached run valid. Light at import: NumPy and Numba are imported inside the functions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from audit.domains.cliffwalking.config import DECAY_SCHEDULES, DEFAULTS, TIE_BREAKS
from audit.plugins import Metric, Param, SolverInfo

if TYPE_CHECKING:
    from audit.domains.cliffwalking.model import CliffMap

__all__ = ["DOMAIN", "METRICS", "PARAMS", "SOLVERS", "batch_expected_sarsa", "batch_q_learning",
           "batch_sarsa", "run_expected_sarsa", "run_q_learning", "run_sarsa"]

DOMAIN = "cliffwalking"

def _decays(params: Mapping[str, Any]) -> bool:
    """Return whether epsilon decays over a run (only then is its schedule read)."""
    return bool(params.get("epsilon_decay", DEFAULTS["epsilon_decay"]))


PARAMS: tuple[Param, ...] = (
    Param("episodes", int, DEFAULTS["episodes"], "training episodes", low=1, high=1_000_000),
    Param("alpha", float, DEFAULTS["alpha"], "constant step size", low=0.0, high=1.0,
          low_open=True),
    Param("epsilon", float, DEFAULTS["epsilon"], "epsilon-greedy exploration rate",
          low=0.0, high=1.0),
    Param("gamma", float, DEFAULTS["gamma"], "discount factor", low=0.0, high=1.0),
    Param("q_init", float, DEFAULTS["q_init"], "initial action value (terminal stays 0)",
          low=-1000.0, high=1000.0),
    Param("tie_break", str, DEFAULTS["tie_break"], "how greedy ties are broken",
          choices=TIE_BREAKS),
    Param("epsilon_decay", bool, DEFAULTS["epsilon_decay"],
          "decay epsilon to 0 over the episodes (by decay_schedule)"),
    # Read only when epsilon decays; and the window only averages the finished returns.
    Param("decay_schedule", str, DEFAULTS["decay_schedule"],
          "how epsilon decays when epsilon_decay is set", choices=DECAY_SCHEDULES,
          used_when=_decays),
    Param("window", int, DEFAULTS["window"], "last episodes late_return averages",
          low=1, high=1_000_000, affects=("late_return",)),
    Param("max_steps", int, DEFAULTS["max_steps"], "safety cap on an episode's steps",
          low=1, high=1_000_000),
)

METRICS: tuple[Metric, ...] = (
    Metric("greedy_return", "continuous", "reward",
           "return of the greedy policy's walk from the start after training"),
    Metric("greedy_steps", "count", "steps",
           "steps of that walk (48, the number of cells, when it loops)"),
    Metric("reached", "binary", None, "the greedy walk reaches the goal"),
    Metric("edge_cells", "count", "cells", "cells of the greedy walk directly above the cliff"),
    Metric("safe_route", "binary", None,
           "the greedy walk reaches the goal without a cell on the cliff's edge"),
    Metric("mean_return", "continuous", "reward", "sum of rewards per episode, all episodes"),
    Metric("late_return", "continuous", "reward",
           "sum of rewards per episode over the last `window` episodes"),
    Metric("steps", "count", "steps", "environment steps during training"),
    Metric("truncated", "count", "episodes", "episodes cut by max_steps"),
)

_LABELS = {"sarsa": "Sarsa", "q_learning": "Q-learning", "expected_sarsa": "Expected Sarsa"}


def _run(method: str, grid: CliffMap, seed: int | None, params: dict[str, Any]) -> dict:
    """Train one learner from its seed and return its metrics."""
    from audit.domains.cliffwalking.td import td_control

    return td_control(grid, method=method, seed=int(seed or 0), **params).to_metrics()


def _batch(method: str, grids: Sequence[CliffMap], seeds: Sequence[int | None],
           params: dict[str, Any]) -> list[dict]:
    """Train one learner per (grid, seed), the seeds of one grid together; equal to _run."""
    from audit.domains.cliffwalking.td import td_control_batch

    out: list[dict | None] = [None] * len(grids)
    by_grid: dict[CliffMap, list[int]] = {}
    for i, grid in enumerate(grids):
        by_grid.setdefault(grid, []).append(i)
    for grid, idx in by_grid.items():
        runs = td_control_batch(grid, [int(seeds[i] or 0) for i in idx], method=method,
                                **params)
        for i, run in zip(idx, runs, strict=True):
            out[i] = run.to_metrics()
    return out  # type: ignore[return-value]


# Module-level functions (not closures), so worker processes can unpickle them by name.
def run_sarsa(grid: CliffMap, *, seed: int | None = None, **params: Any) -> dict:
    """Train tabular Sarsa on the cliff and return its metrics."""
    return _run("sarsa", grid, seed, params)


def run_q_learning(grid: CliffMap, *, seed: int | None = None, **params: Any) -> dict:
    """Train tabular Q-learning on the cliff and return its metrics."""
    return _run("q_learning", grid, seed, params)


def run_expected_sarsa(grid: CliffMap, *, seed: int | None = None, **params: Any) -> dict:
    """Train tabular Expected Sarsa on the cliff and return its metrics."""
    return _run("expected_sarsa", grid, seed, params)


def batch_sarsa(grids: list[CliffMap], seeds: list[int], **params: Any) -> list[dict]:
    """Train Sarsa once per (grid, seed)."""
    return _batch("sarsa", grids, seeds, params)


def batch_q_learning(grids: list[CliffMap], seeds: list[int], **params: Any) -> list[dict]:
    """Train Q-learning once per (grid, seed)."""
    return _batch("q_learning", grids, seeds, params)


def batch_expected_sarsa(grids: list[CliffMap], seeds: list[int], **params: Any) -> list[dict]:
    """Train Expected Sarsa once per (grid, seed)."""
    return _batch("expected_sarsa", grids, seeds, params)


def _solver(name: str, method: str, fn: Any, batch: Any) -> SolverInfo:
    """Return the SolverInfo of one learner."""
    return SolverInfo(
        name=name, fn=fn, batch=batch, domain=DOMAIN, deterministic=False,
        capabilities=lambda params: {"actions": 4, "model": "model-free",
                                     "information": "full-map"},
        params=PARAMS, metric_info=METRICS, version="1",
        # Scheduling only: about 9 us (Sarsa) and 1 us per episode measured (benchmarks/).
        cost=lambda p: ((9e-6 if method == "sarsa" else 1e-6)
                        * float(p.get("episodes", DEFAULTS["episodes"]))),
        description=f"Tabular {_LABELS[method]}, epsilon-greedy, on Gymnasium's "
                    "CliffWalking-v1 (Sutton & Barto, Example 6.6)",
    )


SOLVERS: tuple[SolverInfo, ...] = (
    _solver("cliff_sarsa", "sarsa", run_sarsa, batch_sarsa),
    _solver("cliff_q_learning", "q_learning", run_q_learning, batch_q_learning),
    _solver("cliff_expected_sarsa", "expected_sarsa", run_expected_sarsa,
            batch_expected_sarsa),
)

