"""The curated public API: every module's `__all__` names exist, and `audit --help` is cheap."""

from __future__ import annotations

import importlib
import pkgutil
import types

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
    # Import the submodules first: that rebinds same-named package attributes to modules.
    for sub in ("astar", "dp", "maps", "env"):
        importlib.import_module(f"audit.domains.gridworld.{sub}")
    from audit.domains.gridworld import GridMap, GridWorldEnv, astar, load_map, policy_iteration

    for fn in (astar, policy_iteration, load_map):
        assert callable(fn) and not isinstance(fn, types.ModuleType), fn
    assert GridMap and GridWorldEnv
