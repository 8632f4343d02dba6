"""Tests of claim documents: safe YAML with line numbers, the libyaml fast path, locating fields."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from audit import documents
from audit.errors import SpecError


def test_locate_follows_keys_and_items_to_their_lines() -> None:
    raw = documents.parse_yaml("a: 1\nconditions:\n  m:\n    maps: [1,\n      2]\n")
    assert documents.locate(raw, ["conditions", "m", "maps", 1]) == (
        ["conditions", "m", "maps", 1], 5)
    # A location through a field the file names by an alias is named as the file wrote it.
    assert documents.locate(raw, ["conditions", "m", "instances", 0],
                            aliases=("instances", "maps")) == (["conditions", "m", "maps", 0], 4)
    # Parts not in the data (a model's union tags) are left out; a missing last part is kept.
    assert documents.locate(raw, ["ValueClaim", "conditions", "m", "seeds"], missing=True) == (
        ["conditions", "m", "seeds"], 3)
    assert documents.locate(raw, ["conditions", "m", "seeds"]) == (["conditions", "m"], 3)


# --------------------------------------------------------------------------- the C parser

def _same_tree(a: object, b: object, path: str = "$") -> None:
    """Assert two parsed documents hold the same data, types and line numbers."""
    assert type(a) is type(b), path
    if isinstance(a, dict):
        assert (a.line, a.key_lines, list(a)) == (b.line, b.key_lines, list(b)), path
        for k in a:
            _same_tree(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert (a.line, a.item_lines, len(a)) == (b.line, b.item_lines, len(b)), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _same_tree(x, y, f"{path}[{i}]")
    else:
        assert a == b or (a != a and b != b), (path, a, b)


CLAIM_FILES = sorted((Path(__file__).parents[1] / "claims").rglob("*.yaml"))


@pytest.mark.skipif(documents._CParser is None, reason="PyYAML built without libyaml")
@pytest.mark.parametrize("path", CLAIM_FILES, ids=lambda p: p.name)
def test_the_c_parser_reads_every_claim_file_as_the_python_one(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    _same_tree(documents.parse_yaml(text), documents._parse_slowly(text, str(path)))


@pytest.mark.skipif(documents._CParser is None, reason="PyYAML built without libyaml")
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8),
                    lambda kids: st.lists(kids, max_size=4)
                    | st.dictionaries(st.text(max_size=6), kids, max_size=4), max_leaves=20),
       st.booleans())
def test_the_c_parser_gives_the_same_data_and_lines(data: object, flow: bool) -> None:
    text = yaml.safe_dump({"root": data}, default_flow_style=flow, allow_unicode=True)
    try:
        slow = documents._parse_slowly(text, "x.yaml")
    except SpecError as exc:  # e.g. a lone surrogate: the fast path must refuse it alike
        with pytest.raises(SpecError) as fast:
            documents.parse_yaml(text, "x.yaml")
        assert str(fast.value) == str(exc)
        return
    _same_tree(documents.parse_yaml(text, "x.yaml"), slow)


@pytest.mark.parametrize("text", [
    "a: 1\na: 2\n",  # a duplicate key
    "a: !!python/object:os.system x\n",  # a tag
    "a: &x [1]\n" + "".join(f"b{i}: *x\n" for i in range(documents.MAX_ALIASES + 1)),
    "a: " + "[" * (documents.MAX_DEPTH + 2) + "]" * (documents.MAX_DEPTH + 2) + "\n",
    "a: [1, 2\n",  # unclosed
    "a: \x07\n",  # a control character
    'a: "\\ud800"\n',  # a lone surrogate
    "a: b: c\n",
    "{[1]: 2}\n",  # a mapping key that is a list
    "a: 1" + "0" * 5000 + "\n",  # an int beyond Python's digit limit (it crashed the load)
])
def test_the_c_parser_refuses_what_the_python_one_does_in_its_words(text: str) -> None:
    with pytest.raises(SpecError) as slow:
        documents._parse_slowly(text, "x.yaml")
    with pytest.raises(SpecError) as fast:
        documents.parse_yaml(text, "x.yaml")
    assert str(fast.value) == str(slow.value) and fast.value.line == slow.value.line


# --------------------------------------------------------------------------- scalars

@pytest.mark.parametrize(("text", "value"), [
    ("1e-9", 1e-9), ("1E9", 1e9), ("1e9", 1e9), ("-2e+3", -2e3), ("+2e3", 2e3),
    (".5e-3", 0.5e-3), ("1.5e-3", 1.5e-3), ("1.e5", 1e5), ("1.0e9", 1e9),
    ("0.001", 0.001), ("3", 3), ("'1e-9'", "1e-9"), ('"1E9"', "1E9"),
    ("e9", "e9"), ("1e", "1e"), ("1e-", "1e-"), ("1e9x", "1e9x"), ("1_0e3", "1_0e3"),
])
@pytest.mark.parametrize("fast", [True, False], ids=["c-parser", "python"])
def test_scientific_notation_reads_as_yaml_1_2_does(text: str, value: object,
                                                   fast: bool) -> None:
    # PyYAML (YAML 1.1) read `1e-9` as text, refusing `theta: 1e-9` that --param accepts.
    source = f"a: 1\nb: {text}\n"
    raw = documents.parse_yaml(source) if fast else documents._parse_slowly(source, "x.yaml")
    assert raw["b"] == value and type(raw["b"]) is type(value)
    assert raw.key_lines == {"a": 1, "b": 2}


def test_scientific_notation_is_not_added_to_yamls_own_loaders() -> None:
    assert yaml.safe_load("a: 1e-9") == {"a": "1e-9"}
    assert yaml.load("a: 1e-9", Loader=yaml.CSafeLoader) == {"a": "1e-9"}
