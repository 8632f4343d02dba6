"""Render the self-contained HTML report (index.html)."""

from __future__ import annotations

from functools import cache
from typing import Any

from jinja2 import Environment, PackageLoader, StrictUndefined
from markupsafe import Markup

from audit.report.controls import show_controls
from audit.report.viewmodels import ReportVM

__all__ = ["TEMPLATE", "environment", "render_html"]

TEMPLATE = "index.html.j2"


def _finalize(value: Any) -> Any:
    """Show control characters and bidi overrides in printed text as visible escapes."""
    if isinstance(value, str) and not isinstance(value, Markup):
        return show_controls(value)
    return value  # markup the view-models built (escaped already), numbers, None


@cache
def environment() -> Environment:
    """Return the Jinja2 environment for HTML: package templates, autoescaping always on."""
    return Environment(
        loader=PackageLoader("audit.report", "templates"),
        # Every template here produces HTML, whatever its .j2 name says: escape everything.
        autoescape=True,
        finalize=_finalize,
        undefined=StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )


def render_html(vm: ReportVM) -> str:
    """Render the report view-model to one HTML page."""
    return environment().get_template(TEMPLATE).render(r=vm)
