"""Render results.json: the results dict as given, as strict JSON with its format version."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

__all__ = ["FORMAT_VERSION", "render_json"]

FORMAT_VERSION = 1


def _strict(value: Any) -> Any:
    """Return value with NaN/inf replaced by None and numpy scalars unwrapped (strict JSON)."""
    if isinstance(value, Mapping):
        return {str(k): _strict(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_strict(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, str | bytes):  # numpy scalar
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def render_json(results: Mapping[str, Any]) -> str:
    """Serialise the results dict to JSON text, adding the format version if it is missing."""
    data = _strict(results)
    if "format" not in data:
        data = {"format": FORMAT_VERSION, **data}
    # ensure_ascii=False keeps claim text readable; the file is UTF-8. allow_nan=False makes
    # a stray NaN an error here rather than invalid JSON for every consumer.
    return json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False, default=str) + "\n"
