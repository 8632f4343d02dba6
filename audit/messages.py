"""How audit words a problem: one line each, naming the field, with a "did you mean".

Every error the user can cause is one line (`FILE:LINE: FIELD: expected ..., got ...`, or
`'{field}' must be ... (got {value!r})`): these helpers are the only place that shortens a
user's value, flattens an exception's message, writes a field's path and suggests the
closest known name, so that every message reads the same. A leaf: it imports nothing of
audit.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable, Sequence
from typing import Any

__all__ = ["described", "did_you_mean", "format_path", "must_be", "one_line", "show",
           "suggestion"]

_PLAIN_KEY = re.compile(r"[\w.:+@-]+")
# `'field' must be X (got Y)`, then perhaps a " (did you mean 'z'?)": non-greedy `got` so
# that the hint is not taken for part of the value, yet a value holding ')' is kept whole.
_MUST_BE = re.compile(r"^'(?P<field>[^']+)' must be (?P<expected>.+?) \(got (?P<got>.*?)\)"
                      r"(?P<hint> \(did you mean .*\?\))?$")


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """Return `" (did you mean 'x'?)"` for the known name closest to `name`, or ''."""
    close = difflib.get_close_matches(name, list(known), n=1)
    return suggestion(close[0]) if close else ""


def suggestion(name: str) -> str:
    """Return the hint `" (did you mean 'name'?)"` that follows an expected phrase."""
    return f" (did you mean {name!r}?)"


def one_line(exc: BaseException) -> str:
    """Return an exception's message on one line (its type's name if it has none).

    A KeyError's message is its key, not the key's repr (`str(KeyError('x'))` is `"'x'"`).
    """
    text = str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)
    return " ".join(text.split()) or type(exc).__name__


def must_be(text: str) -> tuple[str, str, str] | None:
    """Split `'field' must be X (got Y) (did you mean 'z'?)` into (field, expected, got).

    The hint follows the expected phrase, as everywhere else. None: not of that form.
    Without this, an error quoted inside a located line read "expected a registered
    solver, got 'solver' must be one of [...] (got 'qlearning')" (found from outside).
    """
    m = _MUST_BE.match(text)
    if m is None:
        return None
    return m["field"], m["expected"] + (m["hint"] or ""), m["got"]


def described(exc: BaseException) -> str:
    """Return `Type: message` of an exception on one line (its type alone without a message)."""
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def show(value: Any, limit: int = 60) -> str:
    """Return a short repr of a user's value for an error message, cut to `limit` characters."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def format_path(path: Sequence[Any]) -> str:
    """Return a dotted field path, `conditions.pi.maps[0]`."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        elif _PLAIN_KEY.fullmatch(str(part)):
            out += ("." if out else "") + str(part)
        else:  # a key with spaces or control characters would break the one-line format
            out += f"[{str(part)!r}]"
    return out
