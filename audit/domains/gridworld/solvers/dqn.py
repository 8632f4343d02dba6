"""The original study's deep Q-network: its declarations and the function the engine calls."""

from __future__ import annotations

from typing import Any

from audit.domains.gridworld.maps import GridMap
from audit.domains.gridworld.solvers.declarations import (
    COLLISION,
    DISTANCE,
    EPISODES_RUN,
    MAX_EPISODES,
    RATE,
    REACHED,
    SLIP,
    TURN_DEF,
    TURNS,
    VISITS,
    capabilities,
    declare,
    effort,
    per_episode,
    turns_rescorer,
    with_effort,
)
from audit.plugins import Metric, Param

__all__ = ["DQN", "DQN_METRICS", "DQN_PARAMS", "DQN_SECONDS_PER_EPISODE", "SOLVERS", "run_dqn"]

DQN_PARAMS: tuple[Param, ...] = (
    Param("episodes", int, 1000, "Training episodes (published: 1000; at most "
          f"{MAX_EPISODES:,}, a resource limit)", low=1, high=MAX_EPISODES),
    SLIP,
    COLLISION,
    TURN_DEF,
)
DQN_METRICS = (RATE, DISTANCE, TURNS, REACHED, VISITS,
               Metric("updates", "count", None, "Gradient steps"),
               EPISODES_RUN,
               Metric("final_return", "continuous", None, "Undiscounted return of the last "
                      "training episode"),
               effort("steps"))

# Scheduling estimate (SolverInfo.cost), measured on the 2-core development machine in a
# cold `audit verify claims/` (benchmarks/README.md): a float32 run of 1000 episodes takes
# about 1.1 s. It orders the work only; no result depends on it.
DQN_SECONDS_PER_EPISODE = 1.1e-3


def run_dqn(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Train the original study's deep Q-network and return its evaluation metrics."""
    from audit.domains.gridworld.dqn import dqn

    result = dqn(
        grid,
        seed=int(seed or 0),
        episodes=int(params.get("episodes", 1000)),
        slip=float(params.get("slip", 0.0)),
        collision=params.get("collision", "recoverable"),
        turn_definition=params.get("turn_definition", "change"),
    )
    return with_effort(result.to_metrics(), "visits")


DQN = declare("dqn", run_dqn, DQN_PARAMS, DQN_METRICS, deterministic=False,
              capabilities=capabilities(8, "model-free"),
              rescore={"turn_definition": turns_rescorer("reached")},
              cost=per_episode(DQN_SECONDS_PER_EPISODE, 1000),
              description="The original study's deep Q-network (NumPy, two hidden layers of 64)")
SOLVERS = (DQN,)
