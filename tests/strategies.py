"""Hypothesis strategies shared by the test modules."""

from __future__ import annotations

import dataclasses
import re
import types
import typing
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from hypothesis import strategies as st

__all__ = ["MUTATIONS", "VALUE_CLAIM", "intervals", "json_values", "jsonable_values",
           "mutated_claim_file",
           "p_value_lists", "records", "table_columns", "yaml_scalars", "yaml_values"]

# A minimal valid claim (toy solvers), the base of the bad-spec cases in several modules.
VALUE_CLAIM = """\
id: v
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: toy_const, maps: [1]}
condition: m
metric: score
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
"""

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


@st.composite
def intervals(draw: st.DrawFn) -> tuple[float, float]:
    """Draw a closed interval [lo, hi] with lo <= hi."""
    a, b = draw(finite), draw(finite)
    return (min(a, b), max(a, b))


p_value_lists = st.lists(st.floats(min_value=0.0, max_value=1.0, allow_nan=False),
                         min_size=1, max_size=30)

yaml_scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), finite,
                         st.text(max_size=20))
yaml_values = st.recursive(
    yaml_scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.text(max_size=10), inner, max_size=4)),
    max_leaves=20,
)


# --------------------------------------------------------------------------- cache keys

# What `audit.cache.canonical_json` is given: JSON data with tuples, integer keys, NumPy
# scalars and arrays and paths among it (run parameters, claim specs, figure options).
_jsonable_leaves = (st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=5)
                    | st.sampled_from([np.float64(1.5), np.int64(3), np.bool_(True),
                                       Path("a/b"), np.array([1, 2])]))
jsonable_values = st.recursive(
    _jsonable_leaves,
    lambda inner: (st.lists(inner, max_size=4) | st.lists(inner, max_size=4).map(tuple)
                   | st.dictionaries(st.text(max_size=4) | st.integers(0, 20), inner,
                                     max_size=4)),
    max_leaves=25)


# --------------------------------------------------------------------------- runs-table columns

# Cells of a runs-table column, by kind: the JSON scalars a metric takes, gaps (None, NaN),
# integers at the edges of pandas's int64/uint64 and text that CSV has to quote.
_edge_ints = st.sampled_from([2**53 + 1, 2**63 - 1, 2**63, 2**64 - 1, 2**64, -(2**63),
                              -(2**63) - 1]) | st.integers()
_csv_text = st.text(st.sampled_from(list('ab ,"\n\r\t;[]{}:é\u202e')) | st.characters(
    exclude_categories=("Cs",)), max_size=12)
_CELLS = {
    "none": st.none(),
    "nan": st.just(float("nan")),
    "bool": st.booleans(),
    "int": st.integers(-(10**6), 10**6),
    "edge_int": _edge_ints,
    "float": st.floats(allow_nan=False) | st.sampled_from([float("inf"), -0.0, 1e16, 1e-5]),
    "text": _csv_text,
}


@st.composite
def table_columns(draw: st.DrawFn, rows: int) -> list[Any]:
    """Draw a column of `rows` cells mixing one to three kinds (so every dtype turns up)."""
    kinds = draw(st.lists(st.sampled_from(sorted(_CELLS)), min_size=1, max_size=3,
                          unique=True))
    return draw(st.lists(st.one_of(*(_CELLS[k] for k in kinds)), min_size=rows,
                         max_size=rows))


# --------------------------------------------------------------------------- claim-file mutations

_KEY_LINE = re.compile(r"^(?P<indent>\s*(?:- )?)(?P<key>[\w.-]+):(?P<rest>.*)$")
MUTATIONS = ("delete_key", "retype_value", "insert_text", "insert_bytes", "duplicate_line",
             "truncate", "swap_lines", "reindent")


def _flow(value: object) -> str:
    """Return a YAML value on one line (flow style), as a claim file would write it."""
    return yaml.safe_dump(value, default_flow_style=True, width=10_000).strip().removesuffix(
        "\n...").replace("\n", " ")


@st.composite
def mutated_claim_file(draw: st.DrawFn, text: str) -> tuple[str, bytes]:
    """Draw one mutation of a claim file's text; return (mutation name, new file bytes).

    Mutations: delete a key (with its indented block), give a key a value of another type,
    insert random text or bytes at a random line, duplicate a line, truncate the file, swap
    two lines, or re-indent a line.
    """
    lines = text.splitlines(keepends=True) or ["\n"]
    op = draw(st.sampled_from(MUTATIONS))
    keyed = [i for i, line in enumerate(lines) if _KEY_LINE.match(line)]
    i = draw(st.integers(0, len(lines) - 1))
    if op in ("delete_key", "retype_value") and keyed:
        i = draw(st.sampled_from(keyed))
        m = _KEY_LINE.match(lines[i])
        assert m is not None
        if op == "delete_key":
            depth = len(m["indent"])
            end = i + 1
            while end < len(lines) and (not lines[end].strip() or
                                        len(lines[end]) - len(lines[end].lstrip()) > depth):
                end += 1
            del lines[i:end]
        else:
            new = _flow(draw(yaml_values))
            lines[i] = f"{m['indent']}{m['key']}: {new}\n"
    elif op == "insert_text":
        lines.insert(i, draw(st.text(max_size=40)) + "\n")
    elif op == "insert_bytes":
        raw = "".join(lines).encode("utf-8")
        at = draw(st.integers(0, len(raw)))
        return op, raw[:at] + draw(st.binary(min_size=1, max_size=8)) + raw[at:]
    elif op == "duplicate_line":
        lines.insert(i, lines[i])
    elif op == "truncate":
        raw = "".join(lines).encode("utf-8")
        return op, raw[: draw(st.integers(0, max(len(raw) - 1, 0)))]
    elif op == "swap_lines":
        j = draw(st.integers(0, len(lines) - 1))
        lines[i], lines[j] = lines[j], lines[i]
    else:  # reindent
        lines[i] = " " * draw(st.integers(0, 6)) + lines[i].lstrip(" ")
    return op, "".join(lines).encode("utf-8")


# --------------------------------------------------------------------------- typed results

_text = st.text(st.characters(exclude_categories=("Cs",)), max_size=12)  # UTF-8 encodable
json_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12), finite, _text),
    lambda inner: st.one_of(st.lists(inner, max_size=3),
                            st.dictionaries(_text, inner, max_size=3)),
    max_leaves=8,
)


def records(cls: type, _path: frozenset[type] = frozenset()) -> st.SearchStrategy[Any]:
    """Draw any record of `audit.results` (every field, from its type), nested records too.

    A record met again below itself (an all-of claim's part holds evidence, which holds
    parts) is drawn at its defaults there, so the drawing ends.
    """
    hints = typing.get_type_hints(cls)
    inner = _path | {cls}
    return st.builds(cls, **{f.name: _of_type(hints[f.name], inner)
                             for f in dataclasses.fields(cls)})


def _of_type(tp: Any, path: frozenset[type]) -> st.SearchStrategy[Any]:
    """Draw a value of a results field type (JSON data where it is `Any`)."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if tp is Any:
        return json_values
    if origin in (typing.Union, types.UnionType):
        return st.one_of(*(_of_type(a, path) for a in args))
    if tp is type(None):
        return st.none()
    if origin is Literal:
        return st.sampled_from(args)
    if tp is bool:
        return st.booleans()
    if tp is int:
        return st.integers(-10**9, 10**9)
    if tp is float:
        return finite
    if tp is str:
        return _text
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            size = 0 if args[0] in path else 2
            return st.lists(_of_type(args[0], path), max_size=size).map(tuple)
        return st.tuples(*(_of_type(a, path) for a in args))
    if origin is not None and issubclass(origin, typing.Mapping):
        size = 0 if args[1] in path else 2
        return st.dictionaries(_text, _of_type(args[1], path), max_size=size)
    if dataclasses.is_dataclass(tp):
        if tp not in path:
            return records(tp, path)
        try:  # met again below itself: at its defaults, or none where it needs fields
            return st.just(tp())
        except TypeError:
            return st.nothing()
    raise TypeError(f"no strategy for {tp!r}")
