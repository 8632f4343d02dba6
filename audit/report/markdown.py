"""Render the GitHub-flavoured Markdown report (report.md), e.g. for a pull-request comment."""

from __future__ import annotations

import re
from functools import cache
from typing import Any

from jinja2 import Environment

from audit.report import templating
from audit.report.controls import show_controls
from audit.report.viewmodels import ReportVM

__all__ = ["TEMPLATE", "MdSafe", "environment", "md_escape", "render_markdown"]

TEMPLATE = "report.md.j2"

# Backslash-escape the characters GFM gives meaning to inline (emphasis, code, links, table
# cells, strikethrough, math, headings); `<`, `>` and `&` become entities instead, because
# GitHub passes raw HTML through. `@` becomes an entity so claim text cannot @-mention people
# in a PR. Characters that only matter at the start of a line (`-`, `+`, `1.`) are left alone:
# the template never starts a line with a value.
_BACKSLASHED = re.compile(r"([\\`*_\[\]|~$#])")
_ENTITIES = str.maketrans({"&": "&amp;", "<": "&lt;", ">": "&gt;", "@": "&#64;"})


class MdSafe(str):
    """Text that is already Markdown and must not be escaped again."""

    __slots__ = ()


def md_escape(text: Any) -> str:
    """Escape text so GFM shows it literally on one line (safe inside a table cell)."""
    if isinstance(text, MdSafe):
        return text
    # Backslashes first: the entities inserted next contain `#`, which must stay bare.
    # Controls first, shown as escapes (`\x1b`) whose backslash is then escaped like any other.
    s = _BACKSLASHED.sub(r"\\\1", show_controls(str(text)))
    s = s.translate(_ENTITIES)
    # Collapse newlines: a line break would end a table row or a list item.
    return re.sub(r"\s+", " ", s).strip()


def _finalize(value: Any) -> str:
    """Escape every value a template prints unless it is MdSafe (autoescaping for Markdown)."""
    if value is None:
        return ""
    return md_escape(value)


@cache
def environment() -> Environment:
    """Return the Jinja2 environment for Markdown: every printed value Markdown-escaped."""
    # HTML autoescaping is the wrong escaping for Markdown; `finalize` does Markdown's instead,
    # so a template cannot print claim text unescaped by forgetting a filter.
    return templating.environment(__file__, autoescape=False, finalize=_finalize)


def render_markdown(vm: ReportVM) -> str:
    """Render the report view-model to GitHub-flavoured Markdown."""
    return environment().get_template(TEMPLATE).render(r=vm, safe=MdSafe)
