"""The cliff-walking domain as an `audit` plugin: the hook implementations the entry point names.

The domain's only contact with the toolkit: loaded through the `audit.plugins` entry point
(pyproject.toml, `cliffwalking = "audit.domains.cliffwalking.plugin"`), exactly as a third
party's package would be. This module only collects (`audit --help` imports it): the
learners are declared in ``solvers``, and NumPy, Numba and matplotlib are imported only
when a run trains or a figure is drawn.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import TYPE_CHECKING, Any

from audit.plugins import DomainInfo, SolverInfo, hookimpl

if TYPE_CHECKING:
    from audit.domains.cliffwalking.model import CliffMap

__all__ = ["audit_add_domains", "audit_add_figures", "audit_add_solvers"]


def _digest(grid: CliffMap) -> str:
    """Return a grid's content hash."""
    return grid.digest()


@hookimpl
def audit_add_domains() -> Iterable[DomainInfo]:
    """Return the cliff-walking domain (its instances are grids: `maps: [cliff]`)."""
    from audit.domains.cliffwalking.config import RUNS, choices
    from audit.domains.cliffwalking.model import load_map, map_label
    from audit.domains.cliffwalking.solvers import DOMAIN

    return [DomainInfo(name=DOMAIN, load_map=load_map, map_digest=_digest,
                       map_label=map_label, choices=choices, default_seeds=RUNS,
                       packages=("numba", "gymnasium"),
                       example_instance="cliff")]


@hookimpl
def audit_add_solvers() -> Iterable[SolverInfo]:
    """Return the three learners."""
    from audit.domains.cliffwalking.solvers import SOLVERS

    return list(SOLVERS)


@hookimpl
def audit_add_figures() -> Mapping[str, Callable[..., Any]]:
    """Return the domain's figures (learning curves, greedy paths)."""
    from audit.domains.cliffwalking.figures import FIGURES

    return FIGURES
