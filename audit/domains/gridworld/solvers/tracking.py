"""The tracking solver: a planner's path followed by the Lyapunov controller."""

from __future__ import annotations

import math
from typing import Any

from audit.domains.gridworld.maps import GridMap
from audit.domains.gridworld.solvers.astar import run_astar
from audit.domains.gridworld.solvers.declarations import (
    ACTIONS,
    RULE_DEFAULTS,
    RULE_PARAMS,
    capabilities,
    declare,
)
from audit.domains.gridworld.solvers.dp import run_policy_iteration
from audit.domains.gridworld.trackingconfig import TrackingConfig
from audit.plugins import Metric, Param

__all__ = ["SOLVERS", "TRACKING", "TRACKING_METRICS", "TRACKING_PARAMS", "run_tracking"]

_TRACK = TrackingConfig()
TRACKING_PARAMS: tuple[Param, ...] = (
    Param("planner", str, "policy_iteration", "The planner whose path is tracked",
          choices=("policy_iteration", "astar")),
    ACTIONS,
    *RULE_PARAMS,
    Param("v_max", float, _TRACK.v_max, "Speed limit", low=0.0, low_open=True, unit="m/s"),
    Param("omega_max", float, _TRACK.omega_max, "Turn-rate limit", low=0.0, low_open=True,
          unit="rad/s"),
    Param("a_max", float, _TRACK.a_max, "Acceleration limit", low=0.0, low_open=True,
          unit="m/s^2"),
    Param("alpha_max", float, _TRACK.alpha_max, "Angular-acceleration limit", low=0.0,
          low_open=True, unit="rad/s^2"),
    # The start offset keeps the robot inside its first cell (side 1 m) and its heading
    # within a half turn: beyond either it would start in another cell or another heading.
    Param("start_dx", float, 0.0, "Start offset from the first cell's centre along x",
          low=-0.5, high=0.5, unit="m"),
    Param("start_dy", float, 0.0, "Start offset from the first cell's centre along y",
          low=-0.5, high=0.5, unit="m"),
    Param("start_dtheta", float, 0.0, "Start heading offset", low=-math.pi, high=math.pi,
          unit="rad"),
)
TRACKING_METRICS = (
    Metric("time_to_goal", "continuous", "s", "Time until the robot stops at the goal (or the "
           "cap; inf when the planner found no route)"),
    Metric("peak_error", "continuous", "m", "Largest distance from the reference"),
    Metric("mean_error", "continuous", "m", "Mean distance from the reference"),
    Metric("heading_change", "continuous", "rad", "Total rotation commanded"),
    Metric("effort", "continuous", "rad^2/s^3", "Control effort: the integral of the squared "
           "turn-rate change"),
    Metric("reached", "binary", None, "The robot stopped at the goal before the cap"),
    Metric("path_distance", "continuous", "m", "Length of the planned path (cell side 1 m)"),
    Metric("path_turns", "continuous", None, "Turns of the planned path"),
)

_PLANNERS = {"policy_iteration": run_policy_iteration, "astar": run_astar}
_PLANNER_KEYS = ("actions", "gamma", "theta", "tie_break", "turn_definition")


#: The metrics of a run whose planner found no route: never at the goal, nothing tracked.
UNTRACKED: dict[str, float] = {
    "time_to_goal": math.inf, "peak_error": math.nan, "mean_error": math.nan,
    "heading_change": math.nan, "effort": math.nan, "reached": 0.0, "length": math.nan,
    "turns": math.nan, "reference_time": math.nan}


def run_tracking(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Plan with ``planner`` and track its path with the Lyapunov controller."""
    from audit.domains.gridworld.tracking import track_with_params

    planner = params.get("planner", "policy_iteration")
    if planner not in _PLANNERS:
        raise ValueError(f"'planner' must be one of {sorted(_PLANNERS)} (got {planner!r})")
    plan_params = {k: v for k, v in params.items() if k in RULE_DEFAULTS or k in _PLANNER_KEYS}
    planned = _PLANNERS[planner](grid, seed=seed, **plan_params)
    out = {f"path_{k}": planned[k] for k in ("distance", "turns")}
    if not planned["success"]:
        # No route to track (the planner's policy crashes, say): a result, not a failure.
        # The robot never reaches the goal; what it would measure along a route is undefined.
        return {**UNTRACKED, **out, "path": planned["path"]}
    tracked = track_with_params(planned["path"], params)
    return {**tracked.to_metrics(), **out, "path": planned["path"]}


TRACKING = declare(
    "tracking", run_tracking, TRACKING_PARAMS, TRACKING_METRICS, deterministic=True,
    capabilities=capabilities("param", "model-based"),
    description="A planner's path tracked by a Lyapunov (Kanayama) controller on a unicycle")
SOLVERS = (TRACKING,)
