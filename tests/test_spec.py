"""Tests of claim loading: the model, YAML safety, one-line errors and the JSON Schema."""

from __future__ import annotations

import json
import re
import textwrap
from pathlib import Path

import jsonschema
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import VALUE_CLAIM, yaml_values

from audit import claims as claim_model
from audit import documents, spec
from audit.errors import SpecError, SpecErrors

TOY = Path(__file__).parent / "data" / "toy_claims"
# A field is a dotted path whose odd keys are quoted in brackets (`conditions[' ']`): a
# key may hold a space, the path is still one token to a reader.
# A defect of no line (a path that does not exist) is `FILE: FIELD: ...`.
LINE = re.compile(r"^(?P<file>.+?)(?::(?P<line>\d+))?: (?P<field>(?:\['[^']*'\]|[^\s\[]|\[\d+\])+)"
                  r": expected .+, got .+$")



def _errors(path: Path) -> list[str]:
    with pytest.raises(SpecErrors) as info:
        spec.load_claims([path])
    lines = info.value.lines()
    for line in lines:
        assert LINE.match(line), line
        assert "\n" not in line
    return lines


@pytest.mark.parametrize("module", [spec, claim_model, documents])
def test_all_names_exported(module) -> None:
    for name in module.__all__:
        assert hasattr(module, name)


def test_toy_claims_load_with_every_kind() -> None:
    claims = spec.load_claims([TOY])
    assert {c.spec.kind for c in claims} == set(claim_model.KINDS)
    assert len({c.id for c in claims}) == len(claims)
    first = next(c for c in claims if c.id == "toy-value-stochastic")
    assert first.line > 1 and "toy-value-stochastic" in first.yaml
    assert "toy-value-deterministic" not in first.yaml  # only this claim's slice of the file


def test_json_schema_validates_every_toy_claim_file() -> None:
    schema = claim_model.claim_json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    files = sorted(TOY.glob("*.yaml"))
    assert files
    for path in files:
        data = yaml.safe_load(path.read_text())
        errors = list(validator.iter_errors(data))
        assert not errors, (path, [e.message for e in errors])


def test_json_schema_rejects_unknown_key() -> None:
    validator = jsonschema.Draft202012Validator(claim_model.claim_json_schema())
    data = yaml.safe_load(VALUE_CLAIM)
    data["metrc"] = "score"
    assert list(validator.iter_errors(data))


def test_parts_inherit_metric_and_aggregate() -> None:
    (claim,) = [c for c in spec.load_claims([TOY]) if c.id == "toy-all"]
    assert [p.metric for p in claim.spec.parts] == ["score", "score"]
    assert [p.aggregate for p in claim.spec.parts] == ["mean", "mean"]


BAD = [
    ("unknown-key", VALUE_CLAIM + "metrc: score\n", "metrc", "did you mean 'metric'", 11),
    # Found from outside: "did you mean 'baseline'?" for 'baseline' itself.
    ("other-kinds-field", VALUE_CLAIM + "baseline: m\n", "baseline",
     "'baseline' is another kind's; an 'all' claim takes it in each of its parts", 11),
    ("missing-field", VALUE_CLAIM.replace("title: A toy claim\n", ""), "title", "required", None),
    ("string-seeds", VALUE_CLAIM + "seeds: '15'\n", "seeds", "integer", 11),
    ("zero-seeds", VALUE_CLAIM + "seeds: 0\n", "seeds", "a number >= 1", 11),
    ("many-seeds", VALUE_CLAIM + "seeds: 1001\n", "seeds", "a number <= 1000", 11),
    ("negative-tolerance", VALUE_CLAIM.replace("absolute: 0.1", "absolute: -1"),
     "expect.tolerance.absolute", "a number >= 0", 10),
    ("two-tolerances", VALUE_CLAIM.replace("absolute: 0.1", "absolute: 0.1, relative: 0.1"),
     "expect.tolerance", "exactly one of", 10),
    ("range-and-value", VALUE_CLAIM.replace("value: 12.5,", "value: 12.5, range: [1, 2],"),
     "expect", "exactly one of 'value' or 'range'", 10),
    ("bad-kind", VALUE_CLAIM.replace("kind: value", "kind: vlaue"), "kind", "one of", 5),
    ("bad-aggregate", VALUE_CLAIM + "aggregate: average\n", "aggregate", "'mean'", 11),
    # Found from outside: pydantic's own words read "expected string should match pattern
    # '^[a-z0-9]...'", "expected list should have at least 1 item after validation, not 0".
    ("bad-id", VALUE_CLAIM.replace("id: v", "id: Not A Slug"), "id",
     "expected a lower-case slug (letters a-z, digits, '.', '_' or '-', starting with a "
     "letter or digit), got 'Not A Slug'", 1),
    ("bad-solver-name", VALUE_CLAIM.replace("toy_const", "./toy.py:run"), "conditions.m.solver",
     "expected a name of letters, digits, '_', '.', ':', '+', '@' or '-' (no spaces or '/'), "
     "starting with a letter, digit or '_', got './toy.py:run'", 7),
    ("no-maps", VALUE_CLAIM.replace("maps: [1]", "maps: []"), "conditions.m.maps",
     "expected at least 1 item, got an empty list", 7),
    ("too-many-maps", VALUE_CLAIM.replace("maps: [1]", f"maps: [{', '.join(['1'] * 101)}]"),
     "conditions.m.maps", "expected at most 100 items, got 101 items", 7),
    ("empty-title", VALUE_CLAIM.replace("title: A toy claim", "title: ''"), "title",
     "expected at least 1 character, got an empty string", 2),
    ("unknown-solver", VALUE_CLAIM.replace("toy_const", "toy_cnst"), "conditions.m.solver",
     "did you mean 'toy_const'", 7),
    ("unknown-metric", VALUE_CLAIM.replace("metric: score", "metric: scor"), "metric",
     "did you mean 'score'", 9),
    ("unknown-param", VALUE_CLAIM.replace("maps: [1]", "maps: [1], params: {actoins: 8}"),
     "conditions.m.params.actoins", "did you mean 'actions'", 7),
    ("param-type", VALUE_CLAIM.replace("maps: [1]", "maps: [1], params: {actions: eight}"),
     "conditions.m.params.actions", "an integer", 7),
    ("bad-map", VALUE_CLAIM.replace("maps: [1]", "maps: [9]"), "conditions.m.maps[0]",
     "toy instance", 7),
    # The core holds no size bound: the toy domain refuses the spec itself, in its words.
    ("map-size-bound", VALUE_CLAIM.replace("maps: [1]", "maps: [{size: 5000}]"),
     "conditions.m.maps[0]", "a toy instance", 7),
    ("bad-condition-ref", VALUE_CLAIM.replace("condition: m", "condition: n"), "condition",
     "a condition of this claim", 8),
    ("duplicate-key", VALUE_CLAIM + "metric: score\n", "metric", "each key once", 11),
    ("tab-indent", VALUE_CLAIM.replace("  m: {", "\tm: {"), "indentation", "spaces", 7),
    ("python-tag", VALUE_CLAIM + "notes: !!python/object/apply:os.system ['echo hi']\n",
     "yaml", "without tags", 11),
    ("custom-tag", VALUE_CLAIM + "notes: !secret x\n", "yaml", "without tags", 11),
    ("syntax", VALUE_CLAIM + "notes: [unclosed\n", "yaml", "valid YAML", None),
    ("scalar-document", "just a string\n", "(document)", "a claim mapping or a list", 1),
    ("empty", "", "(document)", "an empty file", 1),
    ("alpha", VALUE_CLAIM.replace("kind: value", "kind: significance").replace(
        "condition: m\n", "a: m\nb: m\nalpha: 1.5\n").replace(
        "expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}",
        "expect: significant"), "alpha", "a number < 1", 10),
    ("permutations", VALUE_CLAIM.replace("kind: value", "kind: significance").replace(
        "condition: m\n", "a: m\nb: m\npermutations: 100000000\n").replace(
        "expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}",
        "expect: significant"), "permutations", "a number <= 1000000", 10),
    ("list-file", "- " + VALUE_CLAIM.replace("\n", "\n  ").rstrip() + "\n- {id: w}\n",
     "[1].kind", "got nothing", 11),
    ("contrast-unknown-capability", VALUE_CLAIM + "contrast: [modle]\n", "contrast[0]",
     "a capability the claim's solvers declare: ['actions', 'information', 'model'] (did you "
     "mean 'model'?)", 11),
]


@pytest.mark.parametrize(("name", "text", "field", "needle", "line"), BAD,
                         ids=[b[0] for b in BAD])
def test_bad_specs_give_one_line_errors(write_claim, name, text, field, needle, line) -> None:
    path = write_claim(text)
    lines = _errors(path)
    hits = [m for m in map(LINE.match, lines) if m["field"] == field]
    assert hits, lines
    assert any(needle in h.group(0) for h in hits), lines
    assert all(h["file"] == str(path) for h in hits)
    if line is not None:
        assert int(hits[0]["line"]) == line, lines


@pytest.mark.parametrize(("text", "field"), [
    (VALUE_CLAIM.replace("toy_const", "toy_normal") + f"seeds: {10**400}\n", "seeds"),
    (VALUE_CLAIM.replace("metric: score", "metric: " + "s" * 150), "metric"),
    (VALUE_CLAIM.replace("condition: m", "condition: " + "c" * 150), "condition"),
])
def test_a_long_value_is_shortened_and_reported_once(write_claim, text, field) -> None:
    # Found from outside: seeds 10**400 printed its 401 digits, and again as a count of
    # runs on 'conditions'.
    (line,) = _errors(write_claim(text))
    assert LINE.match(line)["field"] == field and line.endswith("...") and len(line) < 300


def test_every_error_of_a_file_is_reported_at_once(write_claim) -> None:
    text = VALUE_CLAIM.replace("title: A toy claim\n", "").replace("metric: score",
                                                                   "metric: score\nmetrc: x")
    text += "seeds: -3\n"
    lines = _errors(write_claim(text))
    fields = {LINE.match(line)["field"] for line in lines}
    assert {"title", "metrc", "seeds"} <= fields


def test_a_misspelt_field_does_not_hide_the_registry_defects(write_claim) -> None:
    # pydantic refuses `tolerence`; the wrong metric and the bad parameter value of the
    # same claim are reported with it, each once, instead of after it is fixed.
    text = (VALUE_CLAIM.replace("tolerance:", "tolerence:").replace("metric: score",
                                                                   "metric: scor")
            .replace("maps: [1]", "maps: [1], params: {actions: 8.5}"))
    lines = _errors(write_claim(text))
    fields = [LINE.match(line)["field"] for line in lines]
    assert sorted(fields) == ["conditions.m.params.actions", "expect.tolerence", "metric"], lines
    assert any("did you mean 'score'" in line for line in lines)


def test_salvaged_checks_never_repeat_a_field_pydantic_refused(write_claim) -> None:
    # `metric: 5` is pydantic's to refuse; the registry checks must not add a second line.
    text = VALUE_CLAIM.replace("metric: score", "metric: 5").replace("tolerance:", "tolerence:")
    fields = [LINE.match(line)["field"] for line in _errors(write_claim(text))]
    assert sorted(fields) == ["expect.tolerence", "metric"]


CONSISTENCY = VALUE_CLAIM.split("kind: value")[0] + """\
kind: consistency
items: ITEMS
published: 12.5
decimals: 1
"""


@pytest.mark.parametrize(("text", "expected"), [
    # Found from outside: a mapping for a scalar parameter read "expected a valid boolean or
    # a valid integer or a valid number or a valid string or a valid list", where a list
    # gave the declared values.
    (VALUE_CLAIM.replace("maps: [1]", "maps: [1], params: {actions: {a: 1}}"),
     ["conditions.m.params.actions: expected an integer, got {'a': 1}"]),
    (VALUE_CLAIM.replace("maps: [1]", "maps: [1], params: {actions: [{a: 1}]}"),
     ["conditions.m.params.actions: expected an integer, got [{'a': 1}]"]),
    # ... and it hid the misspelt solver of the same condition.
    (VALUE_CLAIM.replace("toy_const, maps: [1]", "toy_cnst, maps: [1], params: {a: {b: 1}}"),
     ["conditions.m.params.a: expected a valid boolean or a valid integer or a valid number "
      "or a valid string or a valid list, got {'b': 1}", "conditions.m.solver: expected one "
      "of ["]),
    # Items as a mapping were also "items: expected a valid list", items as a list "a valid
    # dictionary": the branch of the other type.
    (CONSISTENCY.replace("ITEMS", "{a: x}"), ["items.a: expected a valid number, got 'x'"]),
    (CONSISTENCY.replace("ITEMS", "[{label: a, value: x}]"),
     ["items[0].value: expected a valid number, got 'x'"]),
    (CONSISTENCY.replace("ITEMS", "7"),
     ["items: expected a valid list or a mapping (key: value), got 7"]),
    # Found from outside: "expected list should have at least 1 item after validation, not 0
    # or a valid dictionary": the list branch says what is wrong with a list.
    (CONSISTENCY.replace("ITEMS", "[]"), ["items: expected at least 1 item, got an empty list"]),
    # ... and `aggregate: std` was "FILE:1: (claim): ...", at the claim's first line.
    (CONSISTENCY.replace("ITEMS", "{a: 1}") + "aggregate: std\n",
     [":9: aggregate: expected mean, median, min, max or sum for a consistency check, "
      "got 'std'"]),
    # ... as were a missing `item` and a missing `reason`: each names its field now.
    (CONSISTENCY.replace("ITEMS", "{a: 1}") + "check: item\n",
     [": item: expected an 'item' label with check: item, got nothing"]),
    (CONSISTENCY.replace("ITEMS", "{a: 1}") + "tolerance: {absolute: 0.1}\n",
     [": reason: expected a 'reason' with 'tolerance', got nothing"]),
])
def test_a_value_of_the_wrong_shape_gets_the_useful_line_only(write_claim, text,
                                                              expected) -> None:
    lines = _errors(write_claim(text))
    assert len(lines) == len(expected), lines
    for line, want in zip(lines, expected, strict=True):
        assert want in line, lines


@pytest.mark.parametrize(("old", "new", "want"), [
    # Found from outside: the lookup's own sentence was pasted in as the value, "expected a
    # registered solver, got 'solver' must be one of [...] (got 'qlearning')".
    ("toy_const", "toy_cnst", ":7: conditions.m.solver: expected one of ['astar', "),
    ("toy_const", "toy_cnst", " (did you mean 'toy_const'?), got 'toy_cnst'"),
    # ... and "expected a toy instance, got 'map' must be between 1 and 4 (got 0)".
    ("maps: [1]", "maps: [0]", ":7: conditions.m.maps[0]: expected a toy instance with 'map' "
     "between 1 and 4, got 0"),
])
def test_a_lookup_error_is_split_into_expected_and_got(write_claim, old, new, want) -> None:
    (line,) = _errors(write_claim(VALUE_CLAIM.replace(old, new)))
    assert want in line and line.count("got ") == 1, line


def test_salvage_survives_a_part_missing_its_parameter(write_claim) -> None:
    # Found by the fuzzer: a sensitivity part without `parameter` in an otherwise invalid
    # claim crashed the salvaged registry checks (TypeError) instead of one line each.
    text = """\
    id: s
    title: t
    source: {paper: p, location: l}
    statement: s
    kind: all
    seeds: 5
    conditions:
      m: {solver: toy_bernoulli, maps: [1]}
    metric: success
    parts:
      - {kind: sensitivity, condition: m, parameter: p, settings: [0.1, 0.9],
         min_difference: 0.1}
      - {kind: sensitivity, condition: m, settings: [0.1, 0.9], min_difference: 0.1}
    """
    fields = [LINE.match(line)["field"] for line in _errors(write_claim(text))]
    assert fields == ["parts[1].parameter"]


@pytest.mark.parametrize("module", [spec, claim_model, documents])
def test_the_core_holds_no_domain_parameter_bounds(module) -> None:
    # Bounds live in each solver's declaration; loading keeps only its own limits.
    assert not hasattr(module, "PARAM_BOUNDS")
    source = Path(module.__file__).read_text("utf-8")
    for name in ("episodes", "batch_size", "memory", "width", "height", "gridworld"):
        assert f'"{name}"' not in source, name


@pytest.fixture
def plugin_with_large_bounds():
    """Register a solver declaring size up to 10^6 and a domain with its own instance check."""
    from audit import registry
    from audit.params import Metric, Param

    built: list[object] = []

    def load(spec_: object) -> object:
        built.append(spec_)
        return spec_

    def check(spec_: object) -> list[tuple[str, str]]:
        if isinstance(spec_, dict) and spec_.get("rows", 0) > 10:
            return [("at most 10 rows", repr(spec_["rows"]))]
        return []

    registry.register_domain(registry.DomainInfo("bigdom", load, lambda m: repr(m), str,
                                                 check_instance=check))
    registry.register_solver(registry.SolverInfo(
        "big_solver", lambda m, *, seed=None, **p: {"score": 1.0}, "bigdom", True,
        params=(Param("size", int, 10, "items", low=1, high=10**6),
                Param("batch_size", int, 32, "batch", low=1, high=10**6),
                Param("rate", float, 0.5, "a rate", low=0.0, high=1.0, low_open=True)),
        metric_info=(Metric("score", "continuous"),)), replace=True)
    yield built
    registry.unregister("big_solver")


BIG = VALUE_CLAIM.replace("toy_const", "big_solver")


def test_a_plugin_declares_its_own_bounds(write_claim, plugin_with_large_bounds) -> None:
    # The grid world's old core bounds (size <= 200, batch_size <= 100 000) no longer apply.
    path = write_claim(BIG.replace("maps: [1]",
                                   "maps: [1], params: {size: 50000, batch_size: 200000}"))
    (claim,) = spec.load_claims([path])
    assert claim.spec.conditions["m"].params["size"] == 50000


@pytest.mark.parametrize(("params", "field", "needle"), [
    ("{size: 2000000}", "size", "an integer in [1, 1000000]"),
    ("{rate: 0.0}", "rate", "a number in (0, 1]"),
    ("{rate: .nan}", "rate", "a number in (0, 1]"),
    ("{rate: high}", "rate", "a number in (0, 1]"),
    ("{sise: 3}", "sise", "did you mean 'size'"),
    # Found from outside: 10**400 crashed the float check with an OverflowError.
    (f"{{rate: {10**400}}}", "rate", "a number in (0, 1], got 1000"),
    (f"{{size: {10**400}}}", "size", "an integer in [1, 1000000], got 1000"),
])
def test_a_plugin_parameter_is_checked_by_its_declaration(write_claim, plugin_with_large_bounds,
                                                          params, field, needle) -> None:
    (line,) = _errors(write_claim(BIG.replace("maps: [1]", f"maps: [1], params: {params}")))
    assert LINE.match(line)["field"] == f"conditions.m.params.{field}" and needle in line


def test_a_domain_checks_its_instance_before_it_is_built(write_claim,
                                                         plugin_with_large_bounds) -> None:
    path = write_claim(BIG.replace("maps: [1]", "maps: [{rows: 5000}, {rows: 3}]"))
    (line,) = _errors(path)
    assert "conditions.m.maps[0]: expected at most 10 rows, got 5000" in line
    assert plugin_with_large_bounds == [{"rows": 3}]  # the refused spec was never loaded


def test_an_instance_many_claims_name_is_built_once_per_load(write_claim,
                                                            plugin_with_large_bounds) -> None:
    # Validation builds each instance to check it (issue 19: once per distinct spec per
    # load, not once per mention); a refused one is reported wherever it is named.
    twice = BIG.replace("maps: [1]", "maps: [{rows: 3}, 2]")
    first = write_claim(twice)
    write_claim(twice.replace("id: v", "id: w"))
    assert len(spec.load_claims([first.parent])) == 2
    assert plugin_with_large_bounds == [{"rows": 3}, 2]
    spec.load_claims([first])  # the next load builds them again (an instance may be a file)
    assert plugin_with_large_bounds == [{"rows": 3}, 2, {"rows": 3}, 2]
    bad = write_claim(BIG.replace("maps: [1]", "maps: [{rows: 50}, {rows: 50}]"), "bad.yaml")
    assert [re.search(r"maps\[\d\]", line)[0] for line in _errors(bad)] == ["maps[0]", "maps[1]"]


def _checked_by(write_claim, domain: str, check: object) -> str:
    """Return the one error of a claim on a domain whose instances `check` checks."""
    from audit import registry

    registry.register_domain(registry.DomainInfo(domain, lambda s: s, lambda m: "d", str,
                                                 check_instance=check))
    registry.register_solver(registry.SolverInfo(
        f"{domain}_solver", lambda m, *, seed=None: {"score": 1.0}, domain, True,
        metrics=("score",)), replace=True)
    try:
        (line,) = _errors(write_claim(VALUE_CLAIM.replace("toy_const", f"{domain}_solver")))
    finally:
        registry.unregister(f"{domain}_solver")
    return line


def test_a_failing_instance_check_is_reported_not_raised(write_claim) -> None:
    def broken(spec_: object) -> list[tuple[str, str]]:
        raise RuntimeError("plugin bug")

    line = _checked_by(write_claim, "brokendom", broken)
    assert "conditions.m.maps[0]" in line and "plugin bug" in line
    # Found from outside: the line blamed the claim file; it says whose code raised.
    assert "raised by the domain's check_instance" in line and "defect of the plugin" in line


@pytest.mark.parametrize("answer", ["oops", [("only one",)], [(1, 2)], None])
def test_an_instance_check_of_the_wrong_shape_is_reported_not_raised(write_claim,
                                                                     answer) -> None:
    # Found from outside: a check_instance returning "oops" was exit 3, "not enough values
    # to unpack (expected 2, got 1)", naming neither the hook nor the plugin.
    line = _checked_by(write_claim, "oddcheck", lambda spec_: answer)
    assert "conditions.m.maps[0]" in line and "check_instance" in line
    assert "(expected, got) text pairs" in line and "defect of the plugin" in line


def test_a_load_map_that_breaks_its_contract_is_named(write_claim) -> None:
    from audit import registry

    def load(spec_: object) -> object:
        return {"rows": 3}["cols"]  # a KeyError of the plugin's own making

    registry.register_domain(registry.DomainInfo("keydom", load, lambda m: "d", str))
    registry.register_solver(registry.SolverInfo(
        "key_solver", lambda m, *, seed=None: {"score": 1.0}, "keydom", True,
        metrics=("score",)), replace=True)
    try:
        (line,) = _errors(write_claim(VALUE_CLAIM.replace("toy_const", "key_solver")))
    finally:
        registry.unregister("key_solver")
    assert "expected a keydom instance" in line and "'cols'" in line
    assert "raised by the domain's load_map, which should raise ValueError" in line


def test_duplicate_ids_across_files(write_claim) -> None:
    a = write_claim(VALUE_CLAIM, "a.yaml")
    write_claim(VALUE_CLAIM, "b.yaml")
    lines = _errors(a.parent)
    assert any(": id: expected an id unique across claim files" in x and "a.yaml:1" in x
               for x in lines), lines


def test_non_utf8_binary_and_large_files(tmp_path: Path) -> None:
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes(VALUE_CLAIM.encode() + "notes: caf\xe9\n".encode("latin-1"))
    assert "not UTF-8" in _errors(bad)[0] and ":11:" in _errors(bad)[0]
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\x00\x01\x02")
    assert "NUL byte" in _errors(binary)[0]
    large = tmp_path / "large.yaml"
    large.write_text(VALUE_CLAIM + "notes: '" + "x" * (documents.MAX_FILE_BYTES + 10) + "'\n")
    assert "at most 1000000 bytes" in _errors(large)[0]


def test_alias_bomb_and_deep_nesting(tmp_path: Path) -> None:
    bomb = tmp_path / "bomb.yaml"
    levels = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for i in range(1, 9):
        levels.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    bomb.write_text("\n".join(levels) + "\n")
    assert "alias" in _errors(bomb)[0]
    deep = tmp_path / "deep.yaml"
    deep.write_text("x: " + "[" * 100 + "]" * 100 + "\n")
    assert "nesting at most" in _errors(deep)[0]
    cycle = tmp_path / "cycle.yaml"
    cycle.write_text("a: &a [*a]\n")
    assert "recursive" in _errors(cycle)[0] or "yaml" in _errors(cycle)[0]


def test_anchors_and_merge_keys_are_allowed(write_claim) -> None:
    text = VALUE_CLAIM.replace("  m: {solver: toy_const, maps: [1]}",
                               "  base: &base {solver: toy_const, maps: [1]}\n"
                               "  m: {<<: *base, params: {actions: 8}}")
    (claim,) = spec.load_claims([write_claim(text)])
    assert claim.spec.conditions["m"].params == {"actions": 8}
    assert claim.spec.conditions["m"].solver == "toy_const"


def test_missing_path_is_a_spec_error(tmp_path: Path) -> None:
    # Found from outside: it was `nope:?: path: ...`, a line "?" that is no line.
    assert _errors(tmp_path / "nope") == [
        f"{tmp_path / 'nope'}: path: expected an existing file or folder, got nothing there"]


def test_select_claims_by_id_or_tag() -> None:
    claims = spec.load_claims([TOY])
    assert {c.id for c in spec.select_claims(claims, ["toy-value-*"])} == {
        "toy-value-deterministic", "toy-value-stochastic"}
    assert {c.id for c in spec.select_claims(claims, ["consistency"])} == {
        "toy-consistency-mean", "toy-consistency-endpoint"}
    assert spec.select_claims(claims, []) == claims
    everything = {c.id for c in claims}
    without = {c.id for c in spec.select_claims(claims, ["!consistency"])}
    assert without == everything - {"toy-consistency-mean", "toy-consistency-endpoint"}
    assert {c.id for c in spec.select_claims(claims, ["toy-value-*", "!*-stochastic"])} == {
        "toy-value-deterministic"}


@pytest.mark.parametrize(
    ("pattern", "ids"),
    [
        # A bare word is a substring of an id or a tag, like pytest -k.
        ("stoch", {"toy-value-stochastic"}),
        ("determ", {"toy-value-deterministic"}),
        ("consist", {"toy-consistency-mean", "toy-consistency-endpoint"}),
        # A glob still matches whole names only.
        ("value*", set()),
        ("*stochastic", {"toy-value-stochastic"}),
        # Case-insensitive, as pytest -k is (it was not: 'STOCH' matched nothing).
        ("STOCH", {"toy-value-stochastic"}),
        ("Toy-Value-Determ*", {"toy-value-deterministic"}),
    ],
)
def test_select_bare_word_matches_substrings(pattern: str, ids: set[str]) -> None:
    claims = spec.load_claims([TOY])
    assert {c.id for c in spec.select_claims(claims, [pattern])} == ids
    everything = {c.id for c in claims}
    assert {c.id for c in spec.select_claims(claims, ["!" + pattern])} == everything - ids


def test_spec_error_is_a_value_error() -> None:
    err = SpecError("f.yaml", 3, "seeds", "an integer", "'x'")
    assert isinstance(err, ValueError)
    assert str(err) == "f.yaml:3: seeds: expected an integer, got 'x'"


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(st.one_of(yaml_values, st.text(max_size=200)))
def test_loader_raises_only_spec_errors(tmp_path_factory, value) -> None:
    path = tmp_path_factory.mktemp("fuzz") / "c.yaml"
    text = value if isinstance(value, str) else yaml.safe_dump(value)
    path.write_bytes(text.encode("utf-8", errors="replace"))
    try:
        spec.load_claims([path])
    except SpecErrors as exc:
        assert all(LINE.match(line) for line in exc.lines())


def test_a_condition_named_by_a_space_is_reported_in_one_line(tmp_path) -> None:
    # Hypothesis found this: the field `conditions[' ']` holds a space.
    base = yaml.safe_load(VALUE_CLAIM)
    base["conditions"] = {" ": 0}
    path = tmp_path / "c.yaml"
    path.write_text(json.dumps(base), encoding="utf-8")
    with pytest.raises(SpecErrors) as err:
        spec.load_claims([path])
    lines = err.value.lines()
    assert any("conditions[' ']" in line for line in lines), lines
    assert all(LINE.match(line) for line in lines), lines


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_mutated_valid_claims_raise_only_spec_errors(tmp_path_factory, data) -> None:
    base = yaml.safe_load(VALUE_CLAIM)
    key = data.draw(st.sampled_from(sorted(base)))
    base[key] = data.draw(yaml_values)
    path = tmp_path_factory.mktemp("mutant") / "c.yaml"
    path.write_text(json.dumps(base, default=str), encoding="utf-8")
    try:
        spec.load_claims([path])
    except SpecErrors as exc:
        assert all(LINE.match(line) for line in exc.lines())


def _table_fields(text: str, heading: str) -> list[str]:
    """Return the field names of the first table after `heading` in a Markdown text."""
    rows = text.split(heading, 1)[1].split("\n\n| field |", 1)[1].split("\n\n", 1)[0]
    return re.findall(r"^\| `([a-z_]+)` \|", rows, re.M)


def test_docs_list_every_condition_field_and_the_seed_default() -> None:
    # docs/claims.md is what a claim author (and a plugin author) writes from: every field
    # the model accepts, the alias, and the fallback seeds the core really uses.
    from audit import plugins

    text = (Path(__file__).resolve().parents[1] / "docs" / "claims.md").read_text()
    fields = set(_table_fields(text, "### Conditions"))
    assert {*claim_model.Condition.model_fields, *claim_model.INSTANCES_ALIASES} <= fields
    common = set(_table_fields(text, "## Common fields"))
    assert {"condition", "seeds", "conditions"} <= common
    assert f"`audit.plugins.FALLBACK_SEEDS` ({plugins.FALLBACK_SEEDS})" in text
    assert "> claim > 15" not in text and "(default 15)" not in text


def test_docs_examples_validate(tmp_path: Path) -> None:
    from audit import plugins
    from audit.errors import AuditError

    try:
        plugins.get_solver("q_learning")
    except AuditError:
        pytest.skip("the grid-world domain is not available")
    text = (Path(__file__).resolve().parents[1] / "docs" / "claims.md").read_text()
    blocks = [textwrap.dedent(b) for b in re.findall(r"```yaml\n(.*?)```", text, re.S)]
    examples = [b for b in blocks if b.startswith("id:")]
    assert len(examples) == 7  # one per kind, and the inline-map walkthrough
    for i, body in enumerate(examples):
        path = tmp_path / f"example{i}.yaml"
        path.write_text(body)
        spec.load_file(path)


def test_a_file_named_twice_is_loaded_once(tmp_path) -> None:
    # Found from outside: `audit validate claims claims/my-all.yaml` said the file's claim
    # was a duplicate of itself ("already used at claims/my-all.yaml:1"), exit 2.
    folder = tmp_path / "c"
    folder.mkdir()
    (folder / "v.yaml").write_text(VALUE_CLAIM)
    claims = spec.load_claims([folder, folder / "v.yaml", folder / "." / "v.yaml"],
                              check_registry=False)
    assert len(claims) == 1


def test_a_selection_names_each_pattern_that_matches_no_claim() -> None:
    # Found from outside: `-k astar4 -k nomatch` and `-k '!nomatch'` ran without a word.
    # Each pattern is judged against every claim, not against what the others leave.
    selection = spec.load_selection([TOY], ["toy-value-*", "nomatch", "!nothing", "!*-mean"])
    assert selection.unmatched == ["nomatch", "!nothing"]
    assert selection.total == len(spec.load_claims([TOY]))
    assert {c.id for c in selection.claims} == {"toy-value-deterministic",
                                                "toy-value-stochastic"}
    # An exclusion that leaves out none of the included claims is still no typo.
    assert spec.load_selection([TOY], ["toy-value-*", "!consistency"]).unmatched == []
    assert spec.load_selection([TOY]).unmatched == []


@pytest.mark.parametrize("theta", ["1e-9", "1E-9", "1.0e-9", ".1e-8"])
def test_a_threshold_in_scientific_notation_validates(write_claim, theta: str) -> None:
    # Found from outside: `theta: 1e-9`, as the report's choices table prints it and as
    # `--param theta=1e-9` takes it, was refused as the text '1e-9' (YAML 1.1).
    path = write_claim(f"""
        id: k-theta
        title: t
        source: {{paper: p, location: l}}
        statement: s
        kind: value
        conditions:
          pi: {{solver: policy_iteration, maps: [1], params: {{theta: {theta}}}}}
        condition: pi
        metric: sweeps
        expect: {{range: [0, 10000], reason: r}}
        """)
    (claim,) = spec.load_claims([path])
    assert claim.spec.conditions["pi"].params["theta"] == pytest.approx(1e-9)


def test_a_quoted_threshold_in_scientific_notation_stays_text(write_claim) -> None:
    path = write_claim("""
        id: k-theta
        title: t
        source: {paper: p, location: l}
        statement: s
        kind: value
        conditions:
          pi: {solver: policy_iteration, maps: [1], params: {theta: '1e-9'}}
        condition: pi
        metric: sweeps
        expect: {range: [0, 10000], reason: r}
        """)
    (line,) = _errors(path)
    assert line.endswith(":7: conditions.pi.params.theta: expected a number in (0, inf), "
                         "got '1e-9'")


PAIRED = """\
id: p
title: t
source: {paper: p, location: l}
statement: s
seeds: 5
conditions:
  a: {solver: toy_normal, maps: A}
  b: {solver: SOLVER, maps: B}
"""


@pytest.mark.parametrize(("solver", "maps_a", "maps_b", "block"), [
    # Pooled, a comparison pairs no instance: disjoint instances are what it compares.
    ("toy_normal", "[1]", "[2]", "kind: comparison\nmethod: a\nbaseline: b\nmetric: score\n"
     "difference: absolute\nper: pooled\nexpect: {range: [0, 1], reason: r}\n"),
    # A deterministic solver on two shared maps is two runs: the test can permute them.
    ("toy_const", "[1, 2]", "[2, 1, 3]", "kind: significance\na: a\nb: b\nmetric: score\n"
     "expect: significant\n"),
])
def test_pairing_refuses_only_what_the_evaluation_would(write_claim, solver, maps_a, maps_b,
                                                         block) -> None:
    text = (PAIRED.replace("SOLVER", solver).replace("maps: A", f"maps: {maps_a}")
            .replace("maps: B", f"maps: {maps_b}") + block)
    assert len(spec.load_claims([write_claim(text)])) == 1


@pytest.mark.parametrize("expect", [
    # A band past an end still meets the rates a run can give: not refused.
    "expect: {range: [0.9, 1.1], reason: r}",
    "expect: {value: 1.0, tolerance: {absolute: 0.5}, reason: r}",
    "expect: {range: [1, 5], reason: r}",  # touches 1, a rate every run can reach
])
def test_a_band_that_meets_the_rates_is_accepted(write_claim, expect) -> None:
    # astar_under_slip declares success a fraction of its trials, in [0, 1].
    text = (PAIRED.replace("toy_normal", "astar_under_slip").replace("SOLVER", "astar")
            .replace("maps: A", "maps: [1]").replace("maps: B", "maps: [1]")
            + f"kind: value\ncondition: a\nmetric: success\n{expect}\n")
    assert len(spec.load_claims([write_claim(text)])) == 1


SWEEP = """\
id: w
title: t
source: {paper: p, location: l}
statement: s
kind: sensitivity
seeds: 3
conditions:
  ql: {solver: q_learning, maps: [1], params: {episodes: 50}}
condition: ql
metric: success
parameter: epsilon_start
settings: [0.0, 1.0]
min_difference: 0.1
"""


def test_a_setting_that_breaks_a_rule_across_parameters_is_refused(write_claim) -> None:
    # epsilon_start: 0.0 is in its declared [0, 1], but under the default epsilon_min 0.01
    # the run would raise when it starts.
    (line,) = _errors(write_claim(SWEEP))
    assert ":12: settings[0]: expected a setting under which epsilon_min is a number <= " \
           "epsilon_start (0) (it is 0.01), got 0.0" in line, line
    assert len(spec.load_claims([write_claim(SWEEP.replace("0.0, 1.0", "0.5, 1.0"))])) == 1


def test_a_plugin_rule_that_raises_is_reported_not_raised(write_claim, monkeypatch) -> None:
    from dataclasses import replace as copy

    from audit import plugins

    info = plugins.get_solver("q_learning")

    def broken(params):
        raise RuntimeError("boom")

    monkeypatch.setattr(plugins, "get_solver",
                        lambda name: copy(info, check_params=broken) if name == "q_learning"
                        else info)
    (line,) = _errors(write_claim(SWEEP.replace("0.0, 1.0", "0.5, 1.0")))
    assert "conditions.ql.solver: expected parameters q_learning's check_params can check, " \
           "got RuntimeError: boom" in line, line
