"""The grid world as an `audit` plugin: the hook implementations the entry point names.

Registered in pyproject.toml exactly as a third party's plugin would be
(`[project.entry-points."audit.plugins"] gridworld = "audit.domains.gridworld.plugin"`).
This module stays light: `audit --help` imports it to collect the `maps` command, so the
domain's NumPy-heavy modules are imported inside the hooks, on the first lookup.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import TYPE_CHECKING, Any

from audit.plugins import DomainInfo, SolverInfo, hookimpl

if TYPE_CHECKING:
    import typer

__all__ = ["audit_add_commands", "audit_add_domains", "audit_add_figures", "audit_add_solvers",
           "maps"]


@hookimpl
def audit_add_domains() -> Iterable[DomainInfo]:
    """Return the grid-world domain."""
    from audit.domains.gridworld.domain import DOMAIN_INFO

    return [DOMAIN_INFO]


@hookimpl
def audit_add_solvers() -> Iterable[SolverInfo]:
    """Return the grid world's solvers, in the order `audit new` and `audit solvers` show them."""
    # One module per solver family, each importing only the code its solvers run, so a
    # run's cache key names that code and no other solver's.
    from audit.domains.gridworld.solvers import astar, dp, dqn, execution, qlearning, tracking

    return [*astar.SOLVERS, *dp.SOLVERS, *tracking.SOLVERS, *qlearning.SOLVERS,
            *execution.SOLVERS, *dqn.SOLVERS]


@hookimpl
def audit_add_figures() -> Mapping[str, Callable[..., Any]]:
    """Return the grid world's figures: routes, tracking, scaling (a module each)."""
    from audit.domains.gridworld.figures.routes import routes_figure
    from audit.domains.gridworld.figures.scaling import scaling_figure
    from audit.domains.gridworld.figures.tracking import tracking_figure

    return {"routes": routes_figure, "tracking": tracking_figure, "scaling": scaling_figure}


def maps() -> int:
    """Draw the four built-in grid-world maps in the terminal."""
    from audit.domains.gridworld.maps import load_map, render_text

    for i in range(1, 5):
        print(f"map {i}")
        print(render_text(load_map(i)))
        print()
    return 0


@hookimpl
def audit_add_commands(app: typer.Typer) -> None:
    """Add `audit maps`."""
    app.command("maps")(maps)
