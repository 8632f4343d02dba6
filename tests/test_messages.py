"""Tests of the one-line wording helpers every error message uses."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from audit import messages
from audit.messages import described, did_you_mean, format_path, one_line, show

PACKAGE = Path(__file__).parents[1] / "audit"


def test_all_names_exported() -> None:
    for name in messages.__all__:
        assert hasattr(messages, name)


@pytest.mark.parametrize(("name", "known", "hint"), [
    ("metrc", ["metric", "label"], " (did you mean 'metric'?)"),
    ("actoins", ("actions", "tie_break"), " (did you mean 'actions'?)"),
    ("zzz", ["metric"], ""),
    ("x", [], ""),
    ("tracking", {"track": 1, "routes": 2}, " (did you mean 'track'?)"),  # a mapping's keys
])
def test_did_you_mean_names_the_closest_known_name(name: str, known, hint: str) -> None:
    assert did_you_mean(name, known) == hint


@pytest.mark.parametrize(("exc", "line"), [
    (ValueError("bad\n  value\tthere"), "bad value there"),
    (KeyError("solver"), "solver"),  # not "'solver'"
    (KeyError(), "KeyError"),
    (ValueError(""), "ValueError"),
    (RuntimeError("  "), "RuntimeError"),
])
def test_one_line_flattens_a_message(exc: BaseException, line: str) -> None:
    assert one_line(exc) == line


@pytest.mark.parametrize(("exc", "line"), [
    (ValueError("bad\nvalue"), "ValueError: bad value"),
    (ImportError("No module named 'x'"), "ImportError: No module named 'x'"),
    (SystemExit(), "SystemExit"),
    (ValueError(""), "ValueError"),
])
def test_described_names_the_type(exc: BaseException, line: str) -> None:
    assert described(exc) == line


def test_show_cuts_a_long_value_to_its_limit() -> None:
    assert show("abc") == "'abc'"
    long = show("x" * 100)
    assert len(long) == 60 and long.endswith("...") and long.startswith("'xxx")
    assert len(show(list(range(100)), limit=20)) == 20


@pytest.mark.parametrize(("path", "text"), [
    (["conditions", "pi", "maps", 0], "conditions.pi.maps[0]"),
    ([0, "id"], "[0].id"),
    (["params", "a b"], "params['a b']"),
    (["params", "x\ny"], "params['x\\ny']"),
    ([], ""),
])
def test_format_path(path: list, text: str) -> None:
    assert format_path(path) == text


def test_close_names_are_suggested_in_one_place() -> None:
    # "did you mean" was written again in eight places of spec.py, in the registry and in
    # the CLI, each with its own punctuation; now every message asks messages.did_you_mean.
    hits = [f"{p.relative_to(PACKAGE)}:{n}"
            for p in PACKAGE.rglob("*.py") if p.name != "messages.py"
            for n, line in enumerate(p.read_text("utf-8").splitlines(), 1)
            if re.search(r"get_close_matches|did you mean \{|def _(show|suggest)\b", line)]
    assert hits == []
