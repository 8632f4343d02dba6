"""The grid-world domain of the [Re] paper: maps, the MDP, planners and learners.

Names are loaded on first use (PEP 562) so that importing one solver does not pay for
Gymnasium or Numba. The one exception is ``astar``: the function shares its name with its
module, and importing the submodule rebinds the package attribute to the module, so the
function is bound here, once, eagerly (it needs only NumPy). The DQN, whose module is also
called ``dqn``, is imported from its module: ``from audit.domains.gridworld.dqn import dqn``.
"""

from __future__ import annotations

import importlib
from typing import Any

from audit.domains.gridworld.astar import astar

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
    "track_path": "tracking",
}


def __getattr__(name: str) -> Any:
    if name == "amortisation":
        return importlib.import_module("audit.domains.gridworld.amortisation")
    if name not in _WHERE:
        raise AttributeError(f"module 'audit.domains.gridworld' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"audit.domains.gridworld.{_WHERE[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
