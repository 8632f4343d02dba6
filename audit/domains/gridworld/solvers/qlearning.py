"""The tabular Q-learning solver: its declarations and the functions the engine calls."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, replace
from typing import Any

from audit.domains.gridworld.maps import GridMap
from audit.domains.gridworld.qlconfig import (
    DEFAULTS,
    INITS,
    OBSERVATIONS,
    epsilon_floor_binds,
)
from audit.domains.gridworld.solvers.declarations import (
    DISTANCE,
    EPISODES_RUN,
    GAMMA,
    MAX_EPISODES,
    RATE,
    REACHED,
    RULE_PARAMS,
    TURN_DEF,
    TURNS,
    VISITS,
    capabilities,
    declare,
    effort,
    per_episode,
    rules_from,
    turns_rescorer,
    with_effort,
)
from audit.plugins import Metric, Param

__all__ = ["QL_DEFAULTS", "QL_HYPER", "QL_METRICS", "QL_PARAMS", "QL_SECONDS_PER_EPISODE",
           "Q_LEARNING", "SOLVERS", "batch_q_learning", "run_q_learning"]

# Q-learning's defaults, from its Numba-free configuration module (registering costs no
# Numba import); tests/test_solvers.py checks they are qlearning.QLConfig's.
QL_DEFAULTS: dict[str, Any] = asdict(DEFAULTS)
QL_HYPER = tuple(k for k in QL_DEFAULTS if k != "episodes")

def _slips(params: Mapping[str, Any]) -> bool:
    """Return whether a run's moves slip (its evaluation rollouts then differ)."""
    return float(params.get("slip", 0.0)) > 0.0


QL_PARAMS: tuple[Param, ...] = (
    replace(GAMMA, default=QL_DEFAULTS["gamma"]),
    Param("alpha", float, QL_DEFAULTS["alpha"], "Learning rate (constant step size)",
          low=0.0, high=1.0, low_open=True),
    Param("epsilon_start", float, QL_DEFAULTS["epsilon_start"], "Initial exploration rate ε",
          low=0.0, high=1.0),
    Param("epsilon_decay", float, QL_DEFAULTS["epsilon_decay"], "Factor applied to ε after "
          "each episode", low=0.0, high=1.0, low_open=True),
    # A run whose ε never decays to the floor never reads it (epsilon_floor_binds).
    Param("epsilon_min", float, QL_DEFAULTS["epsilon_min"], "Floor of ε (at most "
          "epsilon_start)", low=0.0, high=1.0, used_when=epsilon_floor_binds),
    Param("episodes", int, QL_DEFAULTS["episodes"], "Training episodes (at most "
          f"{MAX_EPISODES:,}, a resource limit)", low=1, high=MAX_EPISODES),
    Param("step_cap_factor", int, QL_DEFAULTS["step_cap_factor"], "Episode step cap as a "
          "multiple of the number of cells", low=1),
    # Scores the trained policy: success only, and without slip every rollout is the
    # same walk, so the rate is 0 or 1 however many there are.
    Param("eval_rollouts", int, QL_DEFAULTS["eval_rollouts"], "Greedy rollouts under the "
          "training slip that estimate success", low=1, affects=("success",),
          used_when=_slips),
    Param("init", str, "zero", "Q-table initialisation: zeros, or minus the A*(8) cost-to-go "
          "('heuristic')", choices=INITS),
    Param("observation", str, "state", "What the table is indexed by: policy iteration's "
          "state, or the cell only", choices=OBSERVATIONS),
    TURN_DEF,
    *RULE_PARAMS,
)
def _rules(params: Mapping[str, Any]) -> list[tuple[str, str, str]]:
    """Return the rule across Q-learning's parameters a run breaks: ε's floor above its start.

    QLConfig refuses it when the run starts; declared here, a claim file is refused at
    validation, at the line of `epsilon_min`, before anything runs (found from outside).
    """
    floor, start = params["epsilon_min"], params["epsilon_start"]
    if floor > start:
        return [("epsilon_min", f"a number <= epsilon_start ({start:g})", repr(floor))]
    return []


QL_METRICS = (RATE, DISTANCE, TURNS, REACHED, VISITS, EPISODES_RUN,
              Metric("train_success", "fraction", "fraction",
                     "Fraction of training episodes that reached the goal"),
              effort("steps"))

# Scheduling estimate (SolverInfo.cost), measured on the 2-core development machine in a
# cold `audit verify claims/` (benchmarks/README.md): a 1000-episode run on a 10x10 map
# takes about 15 ms. It orders the work only; no result depends on it.
QL_SECONDS_PER_EPISODE = 1.5e-5


def _ql_kwargs(params: Mapping[str, Any]) -> dict[str, Any]:
    """Split q_learning's parameters into its keywords, Rules and QLConfig overrides."""
    # slip and collision are q_learning's own keywords; the rest of Rules goes in `rules`.
    hyper = {k: params[k] for k in QL_HYPER if k in params}
    return {
        "episodes": int(params.get("episodes", QL_DEFAULTS["episodes"])),
        "init": params.get("init", "zero"),
        "slip": float(params.get("slip", 0.0)),
        "collision": params.get("collision", "recoverable"),
        "rules": rules_from(params, leave=("slip", "collision")),
        "turn_definition": params.get("turn_definition", "change"),
        "observation": params.get("observation", "state"),
        **hyper,
    }


def run_q_learning(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Train tabular Q-learning and return its evaluation metrics."""
    from audit.domains.gridworld.qlearning import q_learning

    result = q_learning(grid, seed=int(seed or 0), **_ql_kwargs(params))
    return with_effort(result.to_metrics(), "visits")


def batch_q_learning(grids: list[GridMap], seeds: list[int], **params: Any) -> list[dict]:
    """Train many (map, seed) pairs at once; equal to run_q_learning on each."""
    from audit.domains.gridworld.qlearning import q_learning_batch

    results = q_learning_batch(grids, [int(s or 0) for s in seeds], **_ql_kwargs(params))
    return [with_effort(r.to_metrics(), "visits") for r in results]


Q_LEARNING = declare(
    "q_learning", run_q_learning, QL_PARAMS, QL_METRICS, deterministic=False,
    capabilities=capabilities(8, "model-free"), batch=batch_q_learning,
    rescore={"turn_definition": turns_rescorer("reached")}, check_params=_rules,
    cost=per_episode(QL_SECONDS_PER_EPISODE, QL_DEFAULTS["episodes"]),
    description="Tabular Q-learning on the policy-iteration state and reward (the [Re] §7.2)")
SOLVERS = (Q_LEARNING,)
