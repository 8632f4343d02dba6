"""Tests of bands, interval logic and each kind's evaluation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import intervals

from audit import spec, verdict
from audit.errors import EvaluationError
from audit.verdict import INCONCLUSIVE, NOT_REPRODUCED, REPRODUCED, CellSample


def _sample(name, values, deterministic=False):
    return CellSample(name, deterministic, [f"map {i + 1}" for i in range(len(values))],
                      [np.asarray(v, float) for v in values])


def _block(kind, **fields):
    return spec._CLAIM.validate_python({
        "id": "b", "title": "t", "source": {"paper": "p", "location": "l"}, "statement": "s",
        "kind": kind, **fields})


EXPECT = {"value": 10.0, "tolerance": {"absolute": 1.0}, "reason": "r"}


def test_band_of_value_relative_and_range() -> None:
    b = _block("value", condition="m", metric="x", expect=EXPECT)
    assert verdict.band_of(b.expect)[0] == [9.0, 11.0]
    rel = _block("value", condition="m", metric="x",
                 expect={"value": -10.0, "tolerance": {"relative": 0.1}, "reason": "r"})
    assert verdict.band_of(rel.expect)[0] == pytest.approx([-11.0, -9.0])
    rng = _block("value", condition="m", metric="x",
                 expect={"range": [3.2, 36], "tolerance": {"absolute": 0.05}, "reason": "r"})
    band, tol, published = verdict.band_of(rng.expect)
    assert band == pytest.approx([3.15, 36.05]) and published == [3.2, 36.0]
    assert tol["range"] == [3.2, 36.0] and tol["reason"] == "r"


def test_decide_point_and_interval() -> None:
    assert verdict.decide_point(10.0, [9, 11]) == REPRODUCED
    assert verdict.decide_point(11.0, [9, 11]) == REPRODUCED  # closed band
    assert verdict.decide_point(12.0, [9, 11]) == NOT_REPRODUCED
    assert verdict.decide_interval([9.5, 10.5], [9, 11]) == REPRODUCED
    assert verdict.decide_interval([11.5, 12.5], [9, 11]) == NOT_REPRODUCED
    assert verdict.decide_interval([10.5, 11.5], [9, 11]) == INCONCLUSIVE
    assert verdict.decide_interval([math.nan, 1], [9, 11]) == INCONCLUSIVE


@settings(max_examples=200, deadline=None)
@given(intervals(), intervals(), st.floats(0, 1))
def test_band_logic_properties(ci, band, t) -> None:
    v = verdict.decide_interval(ci, band)
    inside = band[0] <= ci[0] and ci[1] <= band[1]
    disjoint = ci[1] < band[0] or ci[0] > band[1]
    assert (v == REPRODUCED) == inside or ci[0] == ci[1]
    if ci[0] != ci[1]:
        assert (v == NOT_REPRODUCED) == disjoint
    # Shrinking an interval inside the band keeps it inside.
    if v == REPRODUCED:
        # clamp: ci[0] + t * (ci[1] - ci[0]) can round past ci[1] for wide intervals
        mid = min(max(ci[0] + t * (ci[1] - ci[0]), ci[0]), ci[1])
        assert verdict.decide_interval([mid, mid], band) == REPRODUCED


def test_combine() -> None:
    assert verdict.combine([REPRODUCED, REPRODUCED]) == REPRODUCED
    assert verdict.combine([REPRODUCED, INCONCLUSIVE]) == INCONCLUSIVE
    assert verdict.combine([INCONCLUSIVE, NOT_REPRODUCED]) == NOT_REPRODUCED
    assert verdict.combine(["error", REPRODUCED]) == "error"
    assert verdict.combine(["error", INCONCLUSIVE]) == "error"
    # a decided failure settles a conjunction even when another part could not be evaluated
    assert verdict.combine(["error", NOT_REPRODUCED]) == NOT_REPRODUCED


def test_value_deterministic_exact_and_stochastic_inconclusive() -> None:
    b = _block("value", condition="m", metric="x", expect=EXPECT)
    out = verdict.evaluate_value(b, _sample("m", [[10.4]], True), np.random.default_rng(0))
    assert out.verdict == REPRODUCED and out.evidence["ci"] == [10.4, 10.4]
    noisy = np.random.default_rng(1).normal(11.0, 2.0, 8)
    out = verdict.evaluate_value(b, _sample("m", [noisy]), np.random.default_rng(0))
    assert out.verdict == INCONCLUSIVE
    assert out.evidence["seeds_needed"] is None or out.evidence["seeds_needed"] > 8
    assert "power to decide" in out.reason


def test_comparison_relative_reduction_per_map_every() -> None:
    b = _block("comparison", method="m", baseline="b", metric="x", require="every",
               expect={"range": [10, 30], "reason": "r"})
    m = _sample("m", [[8.0], [9.0]], True)
    base = _sample("b", [[10.0], [10.0]], True)
    out = verdict.evaluate_comparison(b, m, [base], np.random.default_rng(0))
    assert [it["value"] for it in out.items] == pytest.approx([20.0, 10.0])
    assert out.verdict == REPRODUCED and out.observed == pytest.approx(15.0)
    base2 = _sample("b", [[10.0], [9.0]], True)
    out = verdict.evaluate_comparison(b, m, [base2], np.random.default_rng(0))
    assert out.verdict == NOT_REPRODUCED  # map 2's 0 % is outside


def test_comparison_zero_baseline_is_an_evaluation_error() -> None:
    b = _block("comparison", method="m", baseline="b", metric="x",
               expect={"range": [10, 30], "reason": "r"})
    with pytest.raises(EvaluationError, match="a baseline of 0"):
        verdict.evaluate_comparison(b, _sample("m", [[1.0]], True), [_sample("b", [[0.0]], True)],
                                    np.random.default_rng(0))


def test_consistency_rounding_interval_arithmetic() -> None:
    # [Re] Table 3, distance vs A*(8): rows 0.0, 4.2, 3.2, 0.0 give 1.85; published 1.8.
    b = _block("consistency", items=[{"label": f"map {i}", "value": v} for i, v in
                                     enumerate([0.0, 4.2, 3.2, 0.0], 1)],
               published=1.8, decimals=1)
    out = verdict.evaluate_consistency(b)
    assert out.verdict == REPRODUCED and out.observed == pytest.approx(1.85)
    b2 = b.model_copy(update={"published": 2.0})
    assert verdict.evaluate_consistency(b2).verdict == NOT_REPRODUCED


def test_significance_unstable_p_raises_permutations_then_is_inconclusive() -> None:
    g = np.random.default_rng(4)
    x, y = g.normal(0.5, 1, 20), g.normal(0, 1, 20)
    from audit import stats

    p = stats.permutation_test(x, y, permutations=100, rng=np.random.default_rng(9)).p_value
    b = _block("significance", a="a", b="b", metric="x", expect="significant",
               permutations=100, alpha=min(max(p, 0.01), 0.99))
    out = verdict.evaluate_significance(b, _sample("a", [x]), _sample("b", [y]),
                                        np.random.default_rng(9), max_permutations=2500)
    assert len(out.evidence["permutations_tried"]) > 1
    if out.evidence["unstable_p"]:
        assert out.verdict == INCONCLUSIVE and "straddles" in out.reason


def test_significance_direction() -> None:
    b = _block("significance", a="a", b="b", metric="x", expect="significant",
               direction="less")
    hi, lo = np.linspace(10, 11, 20), np.linspace(0, 1, 20)
    out = verdict.evaluate_significance(b, _sample("a", [hi]), _sample("b", [lo]),
                                        np.random.default_rng(0))
    assert out.verdict == NOT_REPRODUCED and "not less" in out.reason


def test_sensitivity_directions() -> None:
    b = _block("sensitivity", condition="m", parameter="p", settings=[1, 2], min_difference=0.5,
               metric="x")
    x, y = _sample("x", [[3.0, 3.0]]), _sample("y", [[2.0, 2.0]])
    assert verdict.evaluate_sensitivity(b, x, y, np.random.default_rng(0)).verdict == REPRODUCED
    y2 = _sample("y", [[2.9, 2.9]])
    assert verdict.evaluate_sensitivity(b, x, y2, np.random.default_rng(0)).verdict == \
        NOT_REPRODUCED


def test_expected_of() -> None:
    b = _block("value", condition="m", metric="x", expect=EXPECT,
               expected={"verdict": "not reproduced", "reason": "known"})
    assert verdict.expected_of(b) == ("not reproduced", "known")
    assert verdict.expected_of(b.model_copy(update={"expected": None})) == (REPRODUCED, None)
