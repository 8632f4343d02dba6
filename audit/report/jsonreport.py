"""Render results.json: the typed results through their codec, as strict JSON with its format."""

from __future__ import annotations

from audit.results import RESULTS_FORMAT, Results, results_text

__all__ = ["FORMAT_VERSION", "render_json"]

#: The format results.json is written in: the one constant `audit.results.RESULTS_FORMAT`.
FORMAT_VERSION = RESULTS_FORMAT


def render_json(results: Results) -> str:
    """Serialise the results to results.json's text (format first; no NaN; UTF-8 kept)."""
    return results_text(results)
