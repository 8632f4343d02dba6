"""The grid-world domain of the [Re] paper: maps, the MDP, planners and learners.

Names are loaded on first use (PEP 562) so that importing one solver does not pay for
Gymnasium or Numba.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = [
    "GridMap",
    "GridWorldEnv",
    "Model",
    "Rules",
    "amortisation",
    "astar",
    "astar_under_slip",
    "break_even",
    "build_model",
    "cumulative_costs",
    "dqn",
    "load_map",
    "optimistic_replanning",
    "path_distance",
    "path_turns",
    "policy_iteration",
    "q_learning",
    "q_learning_batch",
    "resolve_map",
    "track_path",
    "value_iteration",
]

_WHERE = {
    "GridMap": "maps",
    "load_map": "maps",
    "resolve_map": "maps",
    "GridWorldEnv": "env",
    "Model": "model",
    "Rules": "model",
    "build_model": "model",
    "astar": "astar",
    "policy_iteration": "dp",
    "value_iteration": "dp",
    "path_distance": "metrics",
    "path_turns": "metrics",
    "q_learning": "qlearning",
    "q_learning_batch": "qlearning",
    "astar_under_slip": "execution",
    "optimistic_replanning": "execution",
    "break_even": "amortisation",
    "cumulative_costs": "amortisation",
    "dqn": "dqn",
    "track_path": "tracking",
}


def __getattr__(name: str) -> Any:
    if name == "amortisation":
        return importlib.import_module("audit.gridworld.amortisation")
    if name not in _WHERE:
        raise AttributeError(f"module 'audit.gridworld' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"audit.gridworld.{_WHERE[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
