"""Policy iteration and value iteration: their declarations and the functions the engine calls."""

from __future__ import annotations

from typing import Any

from audit.domains.gridworld.maps import GridMap
from audit.domains.gridworld.solvers.declarations import (
    DISTANCE,
    GAMMA,
    RULE_PARAMS,
    SUCCESS,
    TURN_DEF,
    TURNS,
    capabilities,
    declare,
    effort,
    rules_from,
    turns_rescorer,
    with_effort,
)
from audit.plugins import Metric, Param

__all__ = ["DEFAULT_THETA", "DP_METRICS", "PI_METRICS", "PI_PARAMS", "POLICY_ITERATION",
           "SOLVERS", "VALUE_ITERATION", "VI_PARAMS", "run_policy_iteration",
           "run_value_iteration"]

# Unpublished policy-evaluation threshold (dp.DEFAULT_THETA, repeated so that registering
# needs no Numba import; tests/test_solvers.py checks the two agree).
DEFAULT_THETA = 1e-6

THETA = Param("theta", float, DEFAULT_THETA, "Policy-evaluation stopping threshold on "
              "max |ΔV|", low=0.0, low_open=True)
VI_PARAMS: tuple[Param, ...] = (GAMMA, TURN_DEF, *RULE_PARAMS)
PI_PARAMS: tuple[Param, ...] = (*VI_PARAMS, THETA)
DP_METRICS = (DISTANCE, TURNS, SUCCESS,
              Metric("sweeps", "count", "sweeps", "Value sweeps over all states"),
              Metric("iterations", "count", None, "Policy-improvement iterations"))
PI_METRICS = (*DP_METRICS, effort("sweeps"))


def run_policy_iteration(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Run policy iteration over the full model and return its metrics."""
    from audit.domains.gridworld.dp import policy_iteration

    metrics = policy_iteration(
        grid,
        float(params.get("gamma", 0.99)),
        theta=float(params.get("theta", DEFAULT_THETA)),
        rules=rules_from(params),
        turn_definition=params.get("turn_definition", "change"),
    ).to_metrics()
    return with_effort(metrics, "sweeps")


def run_value_iteration(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Run value iteration over the full model and return its metrics."""
    from audit.domains.gridworld.dp import value_iteration

    return value_iteration(
        grid,
        float(params.get("gamma", 0.99)),
        rules=rules_from(params),
        turn_definition=params.get("turn_definition", "change"),
    ).to_metrics()


# Both count their route's turns at the end, so either definition is read off the route.
_RESCORE = {"turn_definition": turns_rescorer("success")}
POLICY_ITERATION = declare(
    "policy_iteration", run_policy_iteration, PI_PARAMS, PI_METRICS, deterministic=True,
    capabilities=capabilities(8, "model-based"), rescore=_RESCORE,
    description="Policy iteration over the full transition model (the original study's "
    "method)")
VALUE_ITERATION = declare(
    "value_iteration", run_value_iteration, VI_PARAMS, DP_METRICS, deterministic=True,
    capabilities=capabilities(8, "model-based"), rescore=_RESCORE,
    description="Value iteration over the full model (policy iteration's cross-check)")
SOLVERS = (POLICY_ITERATION, VALUE_ITERATION)
