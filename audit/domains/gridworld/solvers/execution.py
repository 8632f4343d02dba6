"""A* executed: under slip (planned once or replanned), and optimistically on an unknown map."""

from __future__ import annotations

from typing import Any

from audit.domains.gridworld.execution import STRATEGIES, TRIGGERS
from audit.domains.gridworld.maps import GridMap
from audit.domains.gridworld.solvers.declarations import (
    CELL,
    CORNER,
    DISTANCE,
    EXPANDED,
    RATE,
    SLIP,
    SUCCESS,
    TURNS,
    capabilities,
    declare,
    effort,
    with_effort,
)
from audit.plugins import Metric, Param

__all__ = ["ASTAR_UNDER_SLIP", "OPTIMISTIC_REPLANNING", "REPLAN_METRICS", "REPLAN_PARAMS",
           "SLIP_METRICS", "SLIP_PARAMS", "SOLVERS", "run_astar_under_slip",
           "run_optimistic_replanning"]

SLIP_PARAMS: tuple[Param, ...] = (
    SLIP,
    Param("strategy", str, "replan", "Plan once and execute open-loop ('plan_once'), or replan "
          "before every step ('replan')", choices=STRATEGIES),
    Param("trials", int, 20, "Executions per run; success is the fraction that reach the goal",
          low=1),
    CORNER,
)
REPLAN_PARAMS: tuple[Param, ...] = (
    Param("sensor_range", int, 1, "Chebyshev radius the robot senses, in cells", low=0,
          unit=CELL),
    Param("trigger", str, "blocked", "Replan when the plan is believed blocked ('blocked') or "
          "before every step ('every_step')", choices=TRIGGERS),
    CORNER,
)
SLIP_METRICS = (RATE,
                Metric("expanded", "continuous", "nodes", "A* nodes expanded per trial (mean)"),
                Metric("steps", "continuous", "steps", "Executed steps per trial (mean)"),
                Metric("trials", "count", None, "Executions run"),
                effort("nodes", "continuous"))
REPLAN_METRICS = (SUCCESS, EXPANDED,
                  Metric("replans", "count", None, "A* calls"),
                  Metric("steps", "count", "steps", "Executed steps (a collision wastes one)"),
                  Metric("collisions", "count", None, "Collisions on the way"),
                  DISTANCE, TURNS, effort("nodes"))


def run_astar_under_slip(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Execute A*(8) under slip, planning once or replanning every step."""
    from audit.domains.gridworld.execution import astar_under_slip

    result = astar_under_slip(
        grid,
        slip=float(params.get("slip", 0.0)),
        strategy=params.get("strategy", "replan"),
        seed=int(seed or 0),
        trials=int(params.get("trials", 20)),
        corner=params.get("corner", "free"),
    )
    return with_effort(result.to_metrics(), "expanded")


def run_optimistic_replanning(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Drive an initially unknown map, assuming unseen cells free, replanning on discovery."""
    from audit.domains.gridworld.execution import optimistic_replanning

    result = optimistic_replanning(
        grid,
        sensor_range=int(params.get("sensor_range", 1)),
        trigger=params.get("trigger", "blocked"),
        corner=params.get("corner", "free"),
    )
    return with_effort(result.to_metrics(), "expanded")


ASTAR_UNDER_SLIP = declare(
    "astar_under_slip", run_astar_under_slip, SLIP_PARAMS, SLIP_METRICS, deterministic=False,
    capabilities=capabilities(8, "model-based"),
    description="A*(8) executed under slip: planned once, or replanned after every step")
OPTIMISTIC_REPLANNING = declare(
    "optimistic_replanning", run_optimistic_replanning, REPLAN_PARAMS, REPLAN_METRICS,
    deterministic=True, capabilities=capabilities(8, "model-based", "unknown-map"),
    description="A*(8) on an unknown map: unseen cells assumed free, replan on discovery")
SOLVERS = (ASTAR_UNDER_SLIP, OPTIMISTIC_REPLANNING)
