"""The A* solver: its declarations and the function the engine calls."""

from __future__ import annotations

from typing import Any

from audit.domains.gridworld.astar import TIE_BREAKS
from audit.domains.gridworld.maps import GridMap
from audit.domains.gridworld.solvers.declarations import (
    ACTIONS,
    CORNER,
    DISTANCE,
    EXPANDED,
    SUCCESS,
    TURN_DEF,
    TURNS,
    capabilities,
    declare,
    effort,
    turns_rescorer,
    with_effort,
)
from audit.plugins import Param

__all__ = ["ASTAR", "ASTAR_METRICS", "ASTAR_PARAMS", "SOLVERS", "run_astar"]

ASTAR_PARAMS: tuple[Param, ...] = (
    ACTIONS,
    Param("tie_break", str, "low_h", "Among equal f: the node nearer the goal first ('low_h'), "
          "the farther ('high_h'), or insertion order ('fifo')", choices=TIE_BREAKS),
    CORNER,
    TURN_DEF,
)
ASTAR_METRICS = (DISTANCE, TURNS, EXPANDED, SUCCESS, effort("nodes"))


def run_astar(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Run A* (4 or 8 actions) and return its metrics."""
    from audit.domains.gridworld.astar import astar

    metrics = astar(
        grid,
        int(params.get("actions", 8)),
        tie_break=params.get("tie_break", "low_h"),
        corner=params.get("corner", "free"),
        turn_definition=params.get("turn_definition", "change"),
    ).to_metrics()
    return with_effort(metrics, "expanded")


ASTAR = declare("astar", run_astar, ASTAR_PARAMS, ASTAR_METRICS, deterministic=True,
                capabilities=capabilities("param", "model-based"),
                rescore={"turn_definition": turns_rescorer("success")},
                description="A* with 4 (Manhattan) or 8 (octile) actions, unit/√2 costs")
SOLVERS = (ASTAR,)
