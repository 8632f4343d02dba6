"""The grid-world domain of the [Re] paper: maps, the MDP, planners and learners.

Names are loaded on first use (PEP 562), so that importing the package (the plugin entry
module ``plugin.py`` lives in it, and ``audit --help`` imports that) costs no NumPy, and
importing one solver does not pay for Gymnasium or Numba. ``astar`` the function shares its
name with its module: importing the submodule would rebind the package attribute to the
module, so the package refuses that one rebinding and ``astar`` stays the function. The DQN,
whose module is also called ``dqn``, is imported from its module:
``from audit.domains.gridworld.dqn import dqn``.
"""

from __future__ import annotations

import importlib
import sys
import types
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
    "astar": "astar",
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


class _Package(types.ModuleType):
    """The package module, keeping `astar` bound to the function, not its submodule."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name == "astar" and isinstance(value, types.ModuleType):
            return  # the import system binding the submodule; it stays in sys.modules
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
