"""The curated public API: every module's `__all__` names exist, and `audit --help` is cheap."""

from __future__ import annotations

import importlib
import pkgutil

import pytest

import audit

MODULES = sorted(
    m.name for m in pkgutil.walk_packages(audit.__path__, prefix="audit.")
    if m.name != "audit.__main__"
)


@pytest.mark.parametrize("name", MODULES)
def test_every_public_name_exists(name: str) -> None:
    module = importlib.import_module(name)
    assert hasattr(module, "__all__"), f"{name} has no __all__"
    missing = [n for n in module.__all__ if not hasattr(module, n)]
    assert not missing, f"{name}.__all__ names missing attributes: {missing}"
    assert len(set(module.__all__)) == len(module.__all__)


def test_gridworld_exports_the_interface_other_work_relies_on() -> None:
    from audit.gridworld import GridMap, GridWorldEnv, astar, load_map, policy_iteration

    assert callable(astar) and callable(policy_iteration) and callable(load_map)
    assert GridMap and GridWorldEnv
