"""Tests of parameter and metric declarations: checking, parsing, describing."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from audit import params
from audit.params import Metric, Param, check_params, params_from_defaults

UNIT = Param("p", float, 0.5, "a probability", low=0.0, high=1.0)
OPEN = Param("rate", float, 0.1, "a step size", low=0.0, high=1.0, low_open=True)
ACTIONS = Param("actions", int, 8, "actions", choices=(4, 8))
COUNT = Param("trials", int, 20, "trials", low=1)
RULE = Param("corner", str, "free", "corner rule", choices=("strict", "loose", "free"))


def test_public_names() -> None:
    for name in params.__all__:
        assert hasattr(params, name)


@pytest.mark.parametrize(("param", "value", "ok"), [
    (UNIT, 0.0, True), (UNIT, 1.0, True), (UNIT, 1, True), (UNIT, -1e-12, False),
    (UNIT, 1.0000001, False), (UNIT, math.nan, False), (UNIT, math.inf, False),
    (UNIT, True, False), (UNIT, "0.5", False), (UNIT, None, False),
    (OPEN, 0.0, False), (OPEN, 1e-12, True), (OPEN, 1.0, True),
    (ACTIONS, 4, True), (ACTIONS, 6, False), (ACTIONS, 8.0, False), (ACTIONS, True, False),
    (COUNT, 1, True), (COUNT, 0, False), (COUNT, 10**9, True), (COUNT, 1.5, False),
    (RULE, "strict", True), (RULE, "strcit", False), (RULE, 1, False),
])
def test_check_accepts_exactly_the_declared_values(param: Param, value, ok: bool) -> None:
    assert (param.check(value) is None) is ok


def test_an_int_beyond_a_float_is_refused_not_raised() -> None:
    # math.isfinite(10**400) and math.isnan(10**400) raise OverflowError (found from outside).
    huge = 10**400
    assert UNIT.check(huge) == "a number in [0, 1]"
    assert Param("deadline", float, 1.0, low=0, low_open=True).check(huge) is not None
    assert params_from_defaults({"x": 1.0})[0].check(huge) is not None  # not even as inf
    assert Param("n", int, 5, low=1, high=10).check(huge) == "an integer in [1, 10]"
    assert COUNT.check(huge) is None  # an int has no float to fit in
    with pytest.raises(ValueError, match="'trials' must be an integer in"):
        Param("trials", int, 20, low=1, high=100).parse(str(huge))


def test_expected_says_what_a_valid_value_is() -> None:
    assert UNIT.expected() == "a number in [0, 1]"
    assert OPEN.expected() == "a number in (0, 1]"
    assert ACTIONS.expected() == "one of 4, 8"
    assert COUNT.expected() == "an integer in [1, inf)"
    assert Param("n", int, 5, low=1, high=10**6).expected() == "an integer in [1, 1000000]"
    assert Param("x", float, 0.0, low=-math.pi, high=math.pi).range_text() == (
        "[-3.14159, 3.14159]")


def test_a_default_outside_its_own_declaration_is_refused() -> None:
    with pytest.raises(ValueError, match="'gamma' default must be a number in"):
        Param("gamma", float, 1.5, low=0.0, high=1.0)
    with pytest.raises(TypeError):
        Param("x", dict, {})


@pytest.mark.parametrize(("param", "text", "value"), [
    (UNIT, "0.25", 0.25), (UNIT, "1", 1.0), (ACTIONS, "4", 4), (RULE, "loose", "loose"),
    (Param("flag", bool, False), "true", True), (Param("flag", bool, True), "no", False),
    (Param("name", str, None, nullable=True), "null", None),
    (Param("xs", float, [1.0], sequence=True), "[1, 2.5]", [1.0, 2.5]),
])
def test_parse_reads_a_command_line_value_by_the_declared_type(param, text, value) -> None:
    parsed = param.parse(text)
    assert parsed == value and type(parsed) is type(value)


@pytest.mark.parametrize(("param", "text"), [
    (UNIT, "nan"), (UNIT, "inf"), (UNIT, "1.5"), (UNIT, "half"), (ACTIONS, "6"),
    (ACTIONS, "8.0"), (RULE, "strcit"), (Param("flag", bool, False), "maybe"),
])
def test_parse_refuses_what_check_refuses(param: Param, text: str) -> None:
    with pytest.raises(ValueError, match=f"'{param.name}' must be "):
        param.parse(text)


@given(st.floats(allow_nan=True, allow_infinity=True))
def test_parse_and_check_agree_on_every_float(x: float) -> None:
    try:
        parsed = UNIT.parse(repr(x))
    except ValueError:
        assert UNIT.check(x) is not None
    else:
        assert UNIT.check(x) is None and parsed == x


def test_derived_declarations_check_the_type_only() -> None:
    derived = {p.name: p for p in params_from_defaults({"value": 10.0, "n": 3, "mode": "a",
                                                         "off": None, "xs": [1.0]})}
    assert derived["value"].check(math.nan) is None  # no declared range: as before
    assert derived["value"].check("high") is not None
    assert derived["n"].check(2.5) is not None
    assert derived["off"].check(None) is None
    assert derived["xs"].check([1.0, 2.0]) is None and derived["xs"].check(1.0) is not None


def test_check_params_names_each_bad_and_unknown_value() -> None:
    found = check_params((UNIT, ACTIONS), {"p": 2.0, "actions": 8, "nope": 1})
    assert [f[0] for f in found] == ["p", "nope"]
    assert found[0][1] == "a number in [0, 1]" and found[0][2] == "2.0"


def test_describe_is_plain_data() -> None:
    record = ACTIONS.describe()
    assert record["choices"] == [4, 8] and record["type"] == "int" and record["default"] == 8
    assert Metric("success", "binary").describe()["kind"] == "binary"
    with pytest.raises(ValueError, match="'kind' must be one of"):
        Metric("x", "ordinal")  # type: ignore[arg-type]


def test_normalize_gives_a_float_parameter_its_float_form() -> None:
    # Found from outside: `c: 2` and `c: 2.0` were two runs with different seeds and numbers.
    rate = Param("c", float, 8, "a float declared with an int default", low=0)
    assert rate.default == 8.0 and isinstance(rate.default, float)
    assert isinstance(rate.normalize(2), float) and rate.normalize(2.5) == 2.5
    assert rate.normalize(10 ** 400) == 10 ** 400  # refused by check, never raised here
    assert Param("k", int, 2).normalize(3) == 3 and Param("b", bool, True).normalize(True)
    listed = Param("w", float, [1.0], sequence=True)
    assert [type(v) for v in listed.normalize([1, 2.5])] == [float, float]


def test_an_sd_across_units_of_bounded_differences_is_unbounded_above() -> None:
    # Found from outside: the sd of per-map relative reductions was cut to 100 (each
    # reduction's bound), so a band [0, 100] held an interval [16.8, 179.6] cut to
    # [16.8, 100] (reproduced, where it is inconclusive), and a band [150, 1000] was refused.
    from audit.params import difference_space

    pos = [(0.0, math.inf), (0.0, math.inf)]
    assert difference_space(pos, "std", "relative_reduction") == (0.0, math.inf)
    assert difference_space([(0.0, 1.0)] * 2, "std", "absolute") == (0.0, math.inf)
    assert difference_space(pos, "mean", "relative_reduction") == (-math.inf, 100.0)
