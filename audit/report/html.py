"""Render the self-contained HTML report (index.html)."""

from __future__ import annotations

from collections.abc import Iterable
from functools import cache, lru_cache
from typing import Any

from jinja2 import Environment
from markupsafe import Markup, escape

from audit.report import templating
from audit.report.controls import show_controls
from audit.report.viewmodels import ReportVM

__all__ = ["TEMPLATE", "environment", "render_html", "table_rows"]

TEMPLATE = "index.html.j2"


def _finalize(value: Any) -> Any:
    """Show control characters and bidi overrides in printed text as visible escapes."""
    if isinstance(value, str) and not isinstance(value, Markup):
        return show_controls(value)
    return value  # markup the view-models built (escaped already), numbers, None


def table_rows(rows: Iterable[Iterable[Any]]) -> Markup:
    """Return a table's rows as `<tr><td>…</td>…</tr>` lines, each cell printed as `{{ cell }}`.

    The runs tables have tens of thousands of cells, mostly repeats (seeds, solver names,
    "—", the runs claims share): each distinct cell is made visible and escaped once, as the
    template would print it, and the rows are joined once.
    """
    return Markup("".join(["<tr>" + "".join([_td(c) for c in row]) + "</tr>\n"
                           for row in rows]))


@lru_cache(maxsize=1 << 16, typed=True)
def _td(cell: Any) -> str:
    """Return a table cell as the template printed `<td>{{ cell }}</td>` (finalized, escaped)."""
    return f"<td>{escape(_finalize(cell))}</td>"


@cache
def environment() -> Environment:
    """Return the Jinja2 environment for HTML: package templates, autoescaping always on."""
    # Every template here produces HTML, whatever its .j2 name says: escape everything.
    env = templating.environment(__file__, autoescape=True, finalize=_finalize)
    env.filters["table_rows"] = table_rows
    return env


def render_html(vm: ReportVM) -> str:
    """Render the report view-model to one HTML page."""
    return environment().get_template(TEMPLATE).render(r=vm)
