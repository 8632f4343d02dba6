"""Tests of bands, interval logic and each kind's evaluation."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import intervals

from audit import stats, verdict
from audit.claims import validate_claim
from audit.errors import EvaluationError
from audit.results import Evidence, Part
from audit.verdict import INCONCLUSIVE, NOT_REPRODUCED, REPRODUCED, CellSample


def _sample(name, values, deterministic=False):
    return CellSample(name, deterministic, [f"map {i + 1}" for i in range(len(values))],
                      [np.asarray(v, float) for v in values])


def _block(kind, **fields):
    return validate_claim({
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
    assert out.verdict == REPRODUCED and out.evidence.ci == (10.4, 10.4)
    noisy = np.random.default_rng(1).normal(11.0, 2.0, 8)
    out = verdict.evaluate_value(b, _sample("m", [noisy]), np.random.default_rng(0))
    assert out.verdict == INCONCLUSIVE
    assert out.evidence.seeds_needed is None or out.evidence.seeds_needed > 8
    assert "power to decide" in out.reason


def test_seeds_advice_never_asks_for_fewer_seeds_than_were_run() -> None:
    # Found from outside: 5 seeds, inconclusive, "about 4 seeds per map give 80 % power to
    # decide" (the power is at the band's centre; this sample sits at its edge).
    b = _block("value", condition="m", metric="x",
               expect={"range": [0.0, 1.0], "reason": "r"})
    runs = np.random.default_rng(2).normal(0.97, 0.05, 10)
    out = verdict.evaluate_value(b, _sample("m", [runs]), np.random.default_rng(0))
    assert out.verdict == INCONCLUSIVE and out.evidence.seeds_needed <= 10
    assert "the 10 seeds per map run already give 80% power" in out.reason
    assert f"about {out.evidence.seeds_needed} seeds per map give" not in out.reason


def test_comparison_relative_reduction_per_map_every() -> None:
    b = _block("comparison", method="m", baseline="b", metric="x", require="every",
               expect={"range": [10, 30], "reason": "r"})
    m = _sample("m", [[8.0], [9.0]], True)
    base = _sample("b", [[10.0], [10.0]], True)
    out = verdict.evaluate_comparison(b, m, [base], np.random.default_rng(0))
    assert [it.value for it in out.items] == pytest.approx([20.0, 10.0])
    assert out.verdict == REPRODUCED and out.observed == pytest.approx(15.0)
    base2 = _sample("b", [[10.0], [9.0]], True)
    out = verdict.evaluate_comparison(b, m, [base2], np.random.default_rng(0))
    assert out.verdict == NOT_REPRODUCED  # map 2's 0 % is outside
    # Found from outside: "items not inside the band [10, 30]: ['map 2 vs b']", a Python
    # list, whatever the items' verdicts: each is now named with what it is.
    assert out.reason == "outside the band [10, 30]: map 2 vs b"
    noisy = _sample("m", [[8.0, 8.1], [9.0, 6.0]])
    out = verdict.evaluate_comparison(b, noisy, [base], np.random.default_rng(0))
    assert out.verdict == INCONCLUSIVE
    assert out.reason.startswith("not decided against the band [10, 30]: map 2 vs b")


def test_a_list_of_baselines_counts_each_baseline_once() -> None:
    # Found from outside: observed 9.625 (the mean of the differences against a 20-run and
    # a 2-run baseline) beside mean_baseline 19.05 (their runs pooled), which did not add up.
    b = _block("comparison", method="m", baseline=["u", "o"], metric="x", per="pooled",
               difference="absolute", expect={"range": [0, 20], "reason": "r"})
    m = _sample("m", [[10.0, 10.5, 9.5, 10.0]])
    u, o = _sample("u", [[11.0, 10.0] * 10]), _sample("o", [[0.0, 0.0]], True)
    out = verdict.evaluate_comparison(b, m, [u, o], np.random.default_rng(0))
    assert out.evidence.mean_baseline == pytest.approx((10.5 + 0.0) / 2)
    assert out.observed == pytest.approx(out.evidence.mean_method - out.evidence.mean_baseline)


def test_comparison_zero_baseline_is_an_evaluation_error() -> None:
    b = _block("comparison", method="m", baseline="b", metric="x",
               expect={"range": [10, 30], "reason": "r"})
    with pytest.raises(EvaluationError, match="a baseline of 0"):
        verdict.evaluate_comparison(b, _sample("m", [[1.0]], True), [_sample("b", [[0.0]], True)],
                                    np.random.default_rng(0))


def test_an_exact_value_names_no_band_test() -> None:
    # Found from outside: "exact value (deterministic solver)" beside "band test: TOST at
    # alpha = 0.025 per side; alpha of that test 0.05", a test that was not run.
    b = _block("value", condition="m", metric="x", expect=EXPECT)
    exact = verdict.evaluate_value(b, _sample("m", [[10.4]], True), np.random.default_rng(0))
    assert exact.evidence.band_test is None and exact.evidence.alpha_outside is None
    noisy = verdict.evaluate_value(b, _sample("m", [np.linspace(9.8, 10.2, 10)]),
                                   np.random.default_rng(0))
    assert noisy.evidence.band_test.startswith("TOST") and noisy.evidence.alpha_outside
    c = _block("comparison", method="m", baseline="b", metric="x", difference="absolute",
               expect={"value": 1.0, "tolerance": {"absolute": 0.5}, "reason": "r"})
    out = verdict.evaluate_comparison(c, _sample("m", [[2.0]], True),
                                      [_sample("b", [[1.0]], True)], np.random.default_rng(0))
    assert out.evidence.band_test is None and out.evidence.alpha_outside is None


def test_a_difference_of_rates_has_its_interval_inside_minus_one_one() -> None:
    # Found from outside: 10/10 against 0/10 had the interval [0.74, 1.26], so a band
    # [0.5, 1] could never hold it (inconclusive, "28 seeds give 80 % power").
    b = _block("comparison", method="m", baseline="b", metric="x", difference="absolute",
               expect={"range": [0.5, 1.0], "reason": "r"})
    m = CellSample("m", False, ["map 1"], [np.ones(10)], kind="binary")
    base = CellSample("b", False, ["map 1"], [np.zeros(10)], kind="binary")
    out = verdict.evaluate_comparison(b, m, [base], np.random.default_rng(0))
    lo, hi = out.evidence.ci
    assert 0.5 < lo < hi == 1.0 and out.verdict == REPRODUCED
    assert "cut to [-1, 1]" in out.evidence.ci_method


def test_a_sensitivity_difference_of_rates_is_cut_to_minus_one_one() -> None:
    # Found from outside: success 1.0 against 0.0 under two slips read [0.77, 1.20].
    b = _block("sensitivity", condition="c", parameter="slip", settings=[0.0, 0.3],
               metric="x", min_difference=0.3, direction="greater")
    x = CellSample("x", False, ["map 1", "map 2"], [np.ones(6), np.r_[np.ones(5), 0.0]],
                   kind="binary")
    y = CellSample("y", False, ["map 1", "map 2"], [np.zeros(6), np.r_[np.zeros(5), 1.0]],
                   kind="binary")
    out = verdict.evaluate_sensitivity(b, x, y, np.random.default_rng(0))
    lo, hi = out.evidence.ci
    assert 0.3 < lo < hi <= 1.0 and out.verdict == REPRODUCED
    assert "cut to [-1, 1]" in out.evidence.ci_method


def test_the_max_of_stochastic_runs_is_bounded_on_one_side_only() -> None:
    # Found from outside: the bootstrap interval of a max ended at the sample's max, covered
    # E[max of 20 N(0, 1)] = 1.87 28 % of the time and was "not reproduced" 23 % inside the band.
    rng = np.random.default_rng(2)
    blk = _block("value", condition="m", metric="x", aggregate="max",
                 expect={"range": [1.4, 2.4], "reason": "r"})
    x = rng.normal(0, 1, 20)
    out = verdict.evaluate_block(blk, {"m": _sample("m", [x])})
    assert out.evidence.ci == (pytest.approx(x.max()), None)  # JSON's None: no bound
    assert out.verdict == INCONCLUSIVE and out.evidence.seeds_needed is None
    above = _block("value", condition="m", metric="x", aggregate="max",
                   expect={"range": [0.0, 1.0], "reason": "r"})
    assert verdict.evaluate_block(above, {"m": _sample("m", [np.r_[x, 1.5]])}).verdict == (
        NOT_REPRODUCED)  # a run above the band refutes "the max is at most 1"
    low = _block("value", condition="m", metric="x", aggregate="min",
                 expect={"range": [-10.0, 10.0], "reason": "r"})
    assert verdict.evaluate_block(low, {"m": _sample("m", [x])}).evidence.ci == (
        None, pytest.approx(x.min()))


def test_the_power_of_a_spread_claim_is_its_chi_square_intervals() -> None:
    # Found from outside: 2 seeds, band [0.5, 1.5] for the sd: "235 seeds needed" where the
    # exact chi-square power reaches 80 % at about 29.
    from scipy import stats as sps

    blk = _block("value", condition="m", metric="x", aggregate="std",
                 expect={"range": [0.5, 1.5], "reason": "r"})
    out = verdict.evaluate_block(blk, {"m": _sample("m", [np.array([0.3, 1.6])])})

    def exact(n: int) -> float:
        df = n - 1
        x_hi, x_lo = sps.chi2.ppf(0.025, df) * 1.5 ** 2, sps.chi2.ppf(0.975, df) * 0.5 ** 2
        return max(0.0, sps.chi2.cdf(x_hi, df) - sps.chi2.cdf(x_lo, df))

    needed = next(n for n in range(2, 500) if exact(n) >= 0.8)
    assert out.evidence.seeds_needed == needed and 25 <= needed <= 35
    assert out.evidence.power == pytest.approx(exact(2))


def test_a_sum_gets_no_seeds_needed() -> None:
    # Found from outside: a sum over 66 runs was told "about 2796 seeds per map" for a band
    # [4, 8] it would leave far behind: a sum grows with the seeds.
    blk = _block("value", condition="m", metric="x", aggregate="sum",
                 expect={"range": [4, 8], "reason": "r"})
    x = np.random.default_rng(1).normal(0.1, 1, 66)
    ev = verdict.evaluate_block(blk, {"m": _sample("m", [x])}).evidence
    assert ev.seeds_needed is None and ev.power is None


def test_a_reason_prints_the_numbers_it_compares_apart() -> None:
    # Found from outside: 0.2 + 0.1 against [0.3, 0.3] read "exact value 0.3 ... outside
    # the band [0.3, 0.3]".
    verdict_, reason = verdict._decide_band(0.2 + 0.1, stats.Interval(0.3, 0.3, "exact"),
                                            True, [0.3, 0.3])
    assert verdict_ == NOT_REPRODUCED and "0.30000000000000004" in reason
    _, plain = verdict._decide_band(18.7279, stats.Interval(18.7, 18.76, "t"), False,
                                    [18.0, 19.0])
    assert "CI [18.7, 18.76]" in plain and "band [18, 19]" in plain  # six digits suffice


def test_an_undeclared_metric_at_one_in_every_run_is_constant_not_a_rate() -> None:
    # Found from outside: a continuous metric at 1.0 in all runs got Wilson [0.72, 1] and
    # was reproduced, one at 2.0 got no interval.
    blk = _block("value", condition="m", metric="x", expect={"range": [0.1, 1.0], "reason": "r"})
    for value in (1.0, 2.0):
        out = verdict.evaluate_block(blk, {"m": _sample("m", [np.full(10, value)])})
        assert out.verdict == INCONCLUSIVE and out.evidence.ci == (None, None)
    rate = CellSample("m", False, ["map 1"], [np.ones(10)], kind="binary")
    assert verdict.evaluate_block(blk, {"m": rate}).evidence.ci[1] == 1.0
    mixed = _sample("m", [np.r_[np.ones(9), 0.0]])
    assert mixed.binary  # 0s and 1s alone: an indicator


def test_the_power_of_require_every_is_every_maps_own() -> None:
    # Found from outside: 4 maps x 10 seeds, sd 1.2, band ±1 with every map inside: power
    # 0.89 and "the 10 seeds already give 80 %", where each map's interval alone is wider
    # than the band (simulated: decided 0.1 % of the time at 10 seeds, 70 % at 39).
    rng = np.random.default_rng(4)
    b = _block("comparison", method="m", baseline="b", metric="x", difference="absolute",
               require="every", expect={"range": [-1.0, 1.0], "reason": "r"})
    m = _sample("m", [rng.normal(0, 1.2, 10) for _ in range(4)])
    base = _sample("b", [rng.normal(0, 1.2, 10) for _ in range(4)])
    ev = verdict.evaluate_comparison(b, m, [base], rng).evidence
    assert ev.power < 0.05 and 30 <= ev.seeds_needed <= 60
    assert "every item's interval" in ev.power_effect


def test_a_band_at_the_end_of_a_rates_range_is_tested_on_one_side() -> None:
    # Found from outside: 0.95 vs 0.15 at 20 seeds, band [0.6, 1] for the difference (which
    # cannot pass 1): power 0.05 and "about 57 seeds", where the decision was taken 40 % of
    # the time at 20 seeds and 82 % at 45.
    b = _block("comparison", method="m", baseline="b", metric="x", difference="absolute",
               expect={"range": [0.6, 1.0], "reason": "r"})
    m = CellSample("m", False, ["map 1"], [np.r_[np.ones(19), 0.0]], kind="binary")
    base = CellSample("b", False, ["map 1"], [np.r_[np.ones(3), np.zeros(17)]], kind="binary")
    ev = verdict.evaluate_comparison(b, m, [base], np.random.default_rng(0)).evidence
    assert 0.2 < ev.power < 0.7 and 25 <= ev.seeds_needed <= 60
    assert "one-sided" in ev.power_effect


def test_undeclared_0_1_arms_are_read_together() -> None:
    # Found from outside: an arm at 1.0 in every run (undeclared) was a constant beside an
    # arm of 0s and 1s, so the comparison lost its variance (87.8 % coverage).
    b = _block("comparison", method="m", baseline="b", metric="x", difference="absolute",
               expect={"range": [0.0, 0.5], "reason": "r"})
    out = verdict.evaluate_block(b, {"m": _sample("m", [np.ones(20)]),
                                     "b": _sample("b", [np.r_[np.ones(18), 0.0, 0.0]])})
    assert out.evidence.metric_kind == "binary"
    assert "Agresti-Caffo" in out.evidence.ci_method


def test_the_min_of_a_count_is_bounded_below_by_zero() -> None:
    # Found from outside: counts whose smallest is 0 gave (−∞, 0], never inside [0, 2].
    b = _block("value", condition="m", metric="x", aggregate="min",
               expect={"range": [0, 2], "reason": "r"})
    counts = CellSample("m", False, ["map 1"], [np.array([0.0, 3.0, 5.0, 2.0])], kind="count")
    out = verdict.evaluate_block(b, {"m": counts})
    assert out.verdict == REPRODUCED and out.evidence.ci == (0.0, 0.0)


def test_a_sensitivity_of_extremes_says_it_has_no_interval() -> None:
    # Found from outside: "95 % CI [nan, nan]".
    b = _block("sensitivity", condition="m", parameter="p", settings=[1, 2],
               min_difference=0.5, metric="x", aggregate="max")
    rng = np.random.default_rng(3)
    out = verdict.evaluate_sensitivity(b, _sample("x", [rng.normal(0, 1, 10)]),
                                       _sample("y", [rng.normal(3, 1, 10)]), rng)
    assert "nan" not in out.reason and "no interval" in out.reason


def test_a_success_rates_power_is_the_binomials_exactly() -> None:
    # Found from outside: p = 0.95, band [0.9, 1], 80 runs: power 0.029 from a normal model
    # with the run sd read off the interval, where the Wilson decision is taken 23 % of the
    # time (the binomial sum over every count).
    from scipy import stats as sps
    from statsmodels.stats.proportion import proportion_confint

    b = _block("value", condition="m", metric="x", expect={"range": [0.9, 1.0], "reason": "r"})
    m = CellSample("m", False, ["map 1"], [np.r_[np.ones(76), np.zeros(4)]], kind="binary")
    ev = verdict.evaluate_block(b, {"m": m}).evidence
    x = np.arange(81)
    lo, hi = proportion_confint(x, 80, alpha=0.05, method="wilson")
    exact = sps.binom.pmf(x, 80, 0.95)[(lo >= 0.9) & (hi <= 1.0 + 1e-12)].sum()
    assert ev.power == pytest.approx(exact, abs=1e-9) and 0.2 < ev.power < 0.26
    assert "exact binomial" in ev.power_effect


def test_a_two_sided_test_of_unequal_arms_that_cannot_reach_alpha_is_inconclusive() -> None:
    # Found from outside: 3 against 4 runs, two-sided: p = 2/35 = 0.057 is the smallest any
    # data give, yet the floor was taken as 1/35 and the claim was "not reproduced".
    b = _block("significance", a="a", b="b", metric="x", expect="significant")
    out = verdict.evaluate_block(b, {"a": _sample("a", [[50.0, 51.0, 52.0]]),
                                     "b": _sample("b", [[0.0, 1.0, 2.0, 3.0]])})
    assert out.evidence.p_value == pytest.approx(2 / 35)
    assert out.verdict == INCONCLUSIVE and "cannot reach alpha" in out.reason


def test_a_require_every_part_passes_its_holm_adjusted_p_to_the_parts() -> None:
    # Found from outside: the part passed its raw smallest item p, which after Holm within
    # it is below alpha / k, so Holm across the parts never reached it (an all-of claim at
    # its band's edge: not reproduced 9 % of the time, Holm over every item 1.8 %).
    rng = np.random.default_rng(1)
    b = _block("comparison", method="m", baseline="b", metric="x", difference="absolute",
               require="every", expect={"range": [-1.0, 1.0], "reason": "r"})
    m = _sample("m", [rng.normal(mu, 1, 10) for mu in (0.0, 0.2, 2.6, 0.1)])
    base = _sample("b", [rng.normal(0, 1, 10) for _ in range(4)])
    out = verdict.evaluate_comparison(b, m, [base], rng)
    items = [i.to_json() for i in out.items]
    raw = min(i["p_outside"] for i in items)
    held = min(i.get("p_outside_holm", i["p_outside"]) for i in items)
    assert out.evidence.p_outside == pytest.approx(held) and held > raw


def test_not_significant_reports_its_equivalence_tests_power() -> None:
    # Found from outside: the power shown was the difference test's at the margin (0.62 at
    # 41 seeds) where the equivalence test that decides is passed 44 % of the time.
    rng = np.random.default_rng(2)

    def unit(n: int) -> np.ndarray:  # runs of sd exactly 1, mean exactly 0
        x = rng.normal(0, 1, n)
        return (x - x.mean()) / x.std(ddof=1)

    b = _block("significance", a="a", b="b", metric="x", expect="not significant",
               margin=0.5)
    ev = verdict.evaluate_block(b, {"a": _sample("a", [unit(41)]),
                                    "b": _sample("b", [unit(41)])}).evidence
    assert ev.power == pytest.approx(0.45, abs=0.02)  # simulated: 0.44-0.46
    assert "TOST" in ev.power_effect and 60 <= ev.seeds_needed <= 75


@pytest.mark.parametrize("direction", [None, "greater", "less"])
def test_a_sensitivity_blocks_p_outside_is_small_exactly_where_it_is_refuted(direction):
    # Found from outside: a sensitivity part had no p_outside, so Holm across an all-of
    # claim's parts skipped it (4 parts at min_difference: the claim refuted 7.2 %).
    fields = {"direction": direction} if direction else {}
    b = _block("sensitivity", condition="m", parameter="p", settings=[1, 2],
               min_difference=0.5, metric="x", **fields)
    rng = np.random.default_rng(7)
    seen = set()
    for shift in np.linspace(-1.2, 1.2, 25):
        x = _sample("x", [rng.normal(shift, 1.0, 60)])
        y = _sample("y", [rng.normal(0.0, 1.0, 60)])
        out = verdict.evaluate_sensitivity(b, x, y, rng)
        refuted = out.evidence.p_outside < out.evidence.alpha_outside
        assert refuted == (out.verdict == NOT_REPRODUCED), (shift, out.reason)
        seen.add(refuted)
    assert seen == {True, False}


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
    assert len(out.evidence.permutations_tried) > 1
    if out.evidence.unstable_p:
        assert out.verdict == INCONCLUSIVE and "straddles" in out.reason


def test_significance_direction() -> None:
    b = _block("significance", a="a", b="b", metric="x", expect="significant",
               direction="less")
    hi, lo = np.linspace(10, 11, 20), np.linspace(0, 1, 20)
    out = verdict.evaluate_significance(b, _sample("a", [hi]), _sample("b", [lo]),
                                        np.random.default_rng(0))
    assert out.verdict == NOT_REPRODUCED and "not less" in out.reason
    # The report shows why beside the p-value from this field, not from the reason's text.
    assert out.evidence.caveat == "but the difference 10 is not less"


def test_a_test_on_runs_that_all_agree_says_so() -> None:
    # Found from outside: 32 Q-learning runs all at success 0 read "p = 1 >= alpha", as if
    # the test had looked and found nothing.
    b = _block("significance", a="a", b="b", metric="x", expect="significant")
    zeros = CellSample("a", False, ["map 1", "map 2"], [np.zeros(8), np.zeros(8)],
                       kind="binary")
    other = CellSample("b", False, ["map 1", "map 2"], [np.zeros(8), np.zeros(8)],
                       kind="binary")
    out = verdict.evaluate_significance(b, zeros, other,
                                        np.random.default_rng(0))
    assert out.verdict == NOT_REPRODUCED
    assert out.reason.endswith("every run of both conditions is 0, no difference to find")


def test_sensitivity_directions() -> None:
    b = _block("sensitivity", condition="m", parameter="p", settings=[1, 2], min_difference=0.5,
               metric="x")
    x, y = _sample("x", [[3.0, 3.1]]), _sample("y", [[2.0, 2.1]])
    assert verdict.evaluate_sensitivity(b, x, y, np.random.default_rng(0)).verdict == REPRODUCED
    y2 = _sample("y", [[2.9, 3.0]])
    assert verdict.evaluate_sensitivity(b, x, y2, np.random.default_rng(0)).verdict == \
        NOT_REPRODUCED


def test_a_directed_sensitivity_claim_reads_one_sided() -> None:
    # Found from outside: 'direction: greater' showed "required |difference| >= 150" and a
    # tolerance "± 150" (a band around 150), though it was decided one-sided.
    b = _block("sensitivity", condition="m", parameter="p", settings=[1, 2], min_difference=0.5,
               metric="x", direction="greater")
    out = verdict.evaluate_sensitivity(b, _sample("x", [[3.0, 3.1]]), _sample("y", [[2.0, 2.1]]),
                                       np.random.default_rng(0))
    assert "required difference >= 0.5" in out.reason and "|difference|" not in out.reason
    assert out.tolerance.absolute is None and out.band == (0.5, None)
    two = _block("sensitivity", condition="m", parameter="p", settings=[1, 2],
                 min_difference=0.5, metric="x")
    out = verdict.evaluate_sensitivity(two, _sample("x", [[3.0, 3.1]]),
                                       _sample("y", [[2.0, 2.1]]), np.random.default_rng(0))
    # Nor "± 0.5" beside the band [-0.5, 0.5], which read as the region to be inside.
    assert "required |difference| >= 0.5" in out.reason and out.tolerance.absolute is None
    assert "|difference| >= 0.5" in out.tolerance.reason


def test_sensitivity_advice_is_the_power_to_refute_a_setting_that_changes_nothing() -> None:
    # Found from outside: 10 seeds, inconclusive, "about 3 seeds per map give 80 % power at
    # the stated minimum" (the power of a test of no difference, not of this decision: at
    # a true difference of exactly the minimum no number of seeds reaches "at least").
    b = _block("sensitivity", condition="m", parameter="p", settings=[1, 2],
               min_difference=0.5, metric="x", direction="greater")
    rng = np.random.default_rng(3)
    x, y = _sample("x", [rng.normal(0.45, 1.0, 10)]), _sample("y", [rng.normal(0.0, 1.0, 10)])
    out = verdict.evaluate_sensitivity(b, x, y, rng)
    assert out.verdict == INCONCLUSIVE
    assert "no difference" in out.evidence.power_effect
    # A unit-sd difference within 0.5 of none needs far more than 10 seeds (about 56).
    need = out.evidence.seeds_needed
    assert need is not None and need > 10 and f"about {need} seeds per map" in out.reason
    sd = float(np.sqrt((np.var(x.values[0], ddof=1) + np.var(y.values[0], ddof=1)) / 2))
    assert stats.tost_power(need, 0.5, sd * np.sqrt(2), sides=1) >= 0.79


def test_sensitivity_advice_never_asks_for_fewer_seeds_than_were_run() -> None:
    b = _block("sensitivity", condition="m", parameter="p", settings=[1, 2],
               min_difference=0.5, metric="x", direction="greater")
    rng = np.random.default_rng(5)
    x, y = _sample("x", [rng.normal(0.5, 0.05, 10)]), _sample("y", [rng.normal(0.0, 0.05, 10)])
    out = verdict.evaluate_sensitivity(b, x, y, rng)
    assert out.verdict == INCONCLUSIVE and out.evidence.seeds_needed <= 10
    assert "the 10 seeds per map run already show" in out.reason
    assert f"about {out.evidence.seeds_needed} seeds per map" not in out.reason


def test_expected_of() -> None:
    b = _block("value", condition="m", metric="x", expect=EXPECT,
               expected={"verdict": "not reproduced", "reason": "known"})
    assert verdict.expected_of(b) == ("not reproduced", "known")
    assert verdict.expected_of(b.model_copy(update={"expected": None})) == (REPRODUCED, None)


# --------------------------------------------------------------------------- issue 14

def _two_strata(rng, shift, n, base=(0.2, 0.8), sd=0.03):
    a = [rng.normal(b + shift, sd, n) for b in base]
    b = [rng.normal(b, sd, n) for b in base]
    return (CellSample("a", False, ["t1", "t2"], a), CellSample("b", False, ["t1", "t2"], b))


def test_zero_effect_over_two_strata_is_calibrated() -> None:
    # Before: pooling the two tasks gave 0 of 200 significant.
    blk = _block("significance", a="a", b="b", metric="x", expect="significant",
                 permutations=2000)
    rng = np.random.default_rng(11)
    hits = 0
    for _ in range(200):
        a, b = _two_strata(rng, 0.0, 10)
        hits += verdict.evaluate_block(blk, {"a": a, "b": b}).evidence.significant
    assert 4 <= hits <= 18


def test_small_effect_over_two_strata_is_found() -> None:
    # +0.05 is z = 4 to 5 on each task alone; pooled it was p = 0.033.
    blk = _block("significance", a="a", b="b", metric="x", expect="significant")
    a, b = _two_strata(np.random.default_rng(12), 0.05, 15)
    out = verdict.evaluate_block(blk, {"a": a, "b": b})
    assert out.evidence.p_value < 0.001 and out.evidence.strata == 2


def test_significance_out_of_reach_is_inconclusive_not_a_failure() -> None:
    # Found from outside: 3 against 3 runs have 20 arrangements, so the exact test's
    # smallest two-sided p is 0.1, and "not reproduced" was certain whatever the effect.
    blk = _block("significance", a="a", b="b", metric="x", expect="significant")
    a = CellSample("a", False, ["m"], [np.array([10.1, 10.4, 10.2])])
    b = CellSample("b", False, ["m"], [np.array([0.3, 0.1, 0.2])])
    out = verdict.evaluate_block(blk, {"a": a, "b": b})
    assert out.evidence.p_value >= 0.05 and out.verdict == INCONCLUSIVE
    assert "cannot reach alpha: its smallest possible p is 0.1 (20 arrangements" in out.reason
    assert out.evidence.p_value == pytest.approx(0.1)
    # Found from outside: it did not say how many seeds would do, and the evidence listed
    # a power target beside no power.
    assert out.reason.endswith("; with 4 seeds per map in each condition it could")
    assert out.evidence.caveat.startswith("but with 3 and 3 runs the test cannot reach")
    assert out.reason == f"p = 0.1 >= alpha = 0.05, {out.evidence.caveat}"
    assert out.evidence.power is None and out.evidence.power_target is None
    # One more run each (70 arrangements) and the same effect is found.
    a4 = CellSample("a", False, ["m"], [np.array([10.1, 10.4, 10.2, 10.3])])
    b4 = CellSample("b", False, ["m"], [np.array([0.3, 0.1, 0.2, 0.4])])
    assert verdict.evaluate_block(blk, {"a": a4, "b": b4}).verdict == REPRODUCED
    # Where alpha is within reach, a p above it is still a failure to reproduce.
    same = CellSample("b", False, ["m"], [np.array([10.2, 10.1, 10.3, 10.4])])
    assert verdict.evaluate_block(blk, {"a": a4, "b": same}).verdict == NOT_REPRODUCED


def _equivalence(a_values, b_values, kind="continuous", margin=0.05):
    blk = _block("significance", a="a", b="b", metric="x", expect="not significant",
                 margin=margin)
    a = CellSample("a", False, [f"m{i}" for i in range(len(a_values))],
                   [np.asarray(v, float) for v in a_values], kind=kind)
    b = CellSample("b", False, [f"m{i}" for i in range(len(b_values))],
                   [np.asarray(v, float) for v in b_values], kind=kind)
    return verdict.evaluate_block(blk, {"a": a, "b": b})


def test_equivalence_never_rests_on_runs_that_all_agree() -> None:
    # Found from outside: two seeds per map that all succeed "proved" |difference| < 0.05
    # (TOST p = 0). A 0/1 metric has its Agresti-Caffo spread: 4 of 4 is not certainty.
    out = _equivalence([[1.0, 1.0]] * 2, [[1.0, 1.0]] * 2, kind="binary")
    assert out.verdict == INCONCLUSIVE and out.evidence.equivalence.p_value > 0.05
    # Continuous runs that all agree have no spread to estimate at all.
    out = _equivalence([[3.0, 3.0]] * 2, [[3.0, 3.0]] * 2)
    assert out.verdict == INCONCLUSIVE and "every run of the stochastic" in out.reason
    # Enough agreeing successes do establish it: 400 of 400 against 400 of 400.
    assert _equivalence([[1.0] * 200] * 2, [[1.0] * 200] * 2, kind="binary").verdict == \
        REPRODUCED


def test_equivalence_with_one_run_per_map_is_inconclusive_not_an_error() -> None:
    # Found from outside: `--seeds 1` gave "'xs' and 'ys' must hold two or more values".
    out = _equivalence([[0.5], [0.6]], [[0.5], [0.7]], margin=1.0)
    assert out.verdict == INCONCLUSIVE and "two or more runs per map" in out.reason


def test_not_significant_needs_an_equivalence_margin() -> None:
    rng = np.random.default_rng(13)
    a = CellSample("a", False, ["m"], [rng.normal(0, 1, 60)])
    b = CellSample("b", False, ["m"], [rng.normal(0.113, 1, 60)])
    bare = _block("significance", a="a", b="b", metric="x", expect="not significant")
    out = verdict.evaluate_block(bare, {"a": a, "b": b})
    if not out.evidence.significant:
        assert out.verdict == INCONCLUSIVE and "margin" in out.reason
    wide = _block("significance", a="a", b="b", metric="x", expect="not significant",
                  margin=1.0)
    out = verdict.evaluate_block(wide, {"a": a, "b": b})
    assert out.verdict == REPRODUCED and out.evidence.equivalence.p_value < 0.05
    # The margin is the band the report draws (found from outside: "— —").
    assert out.band == (-1.0, 1.0) and out.tolerance.absolute == 1.0


def test_single_stochastic_run_is_inconclusive() -> None:
    b = _block("value", condition="m", metric="x", expect=EXPECT)
    out = verdict.evaluate_value(b, _sample("m", [[10.2]]), np.random.default_rng(0))
    assert out.verdict == INCONCLUSIVE and not out.evidence.exact
    assert out.items[0].sd is None  # one run has no spread, not a spread of 0


def test_constant_stochastic_successes_are_not_exact() -> None:
    b = _block("value", condition="m", metric="success",
               expect={"range": [0.9, 1.0], "reason": "r"})
    ones = CellSample("m", False, [f"map {i}" for i in range(4)], [np.ones(5)] * 4,
                      kind="binary")  # declared: an undeclared metric at 1 is a constant
    out = verdict.evaluate_value(b, ones, np.random.default_rng(0))
    assert out.verdict == INCONCLUSIVE and out.evidence.ci_method.startswith("Wilson")
    assert out.evidence.ci[0] == pytest.approx(0.8389, abs=1e-3)


def test_success_rate_over_maps_that_differ_is_stratified() -> None:
    # The pooled count's Wilson interval, [0.30, 0.70], over-covers here: two maps always
    # succeed and two never do, so the rate over these maps barely varies.
    b = _block("value", condition="m", metric="success",
               expect={"range": [0.25, 0.75], "reason": "r"})
    cells = [[1.0] * 5, [0.0] * 5, [1.0] * 4 + [0.0], [0.0] * 4 + [1.0]]
    out = verdict.evaluate_value(b, _sample("m", cells), np.random.default_rng(0))
    lo, hi = out.evidence.ci
    assert "stratified" in out.evidence.ci_method
    assert 0.30 < lo < 0.5 < hi < 0.70 and out.verdict == REPRODUCED


def test_mean_success_fraction_has_the_korn_graubard_interval() -> None:
    # Five seeds' shares of 100 rollouts, skewed below 1: the t-interval, [0.76, 1.02],
    # runs past 1; a fraction's interval stays inside [0, 1] and reaches further down.
    b = _block("value", condition="m", metric="success",
               expect={"range": [0.8, 1.0], "reason": "r"})
    runs = [[0.99, 0.97, 1.0, 0.98, 0.71]]
    fraction = CellSample("m", False, ["map 1"], [np.array(r) for r in runs], kind="fraction")
    plain = CellSample("m", False, ["map 1"], [np.array(r) for r in runs])
    out = verdict.evaluate_value(b, fraction, np.random.default_rng(0))
    t = verdict.evaluate_value(b, plain, np.random.default_rng(0))
    assert out.evidence.ci_method.startswith("Korn-Graubard") and t.evidence.ci_method == "t"
    assert out.evidence.ci[1] <= 1.0 < t.evidence.ci[1]
    assert out.evidence.ci[0] < t.evidence.ci[0] and out.evidence.metric_kind == "fraction"
    # Every share 0 or 1 is a success indicator per run: Wilson, as for a binary metric.
    ones = CellSample("m", False, ["map 1"], [np.array([1.0, 1, 1, 0, 1])], kind="fraction")
    ev = verdict.evaluate_value(b, ones, np.random.default_rng(0)).evidence
    assert ev.ci_method == "Wilson"
    # Found from outside: the evidence said a bare 'binary' for a declared fraction.
    assert ev.metric_kind == "fraction, every run 0 or 1: as binary"


def test_the_seeds_of_a_comparison_are_its_stochastic_conditions() -> None:
    # Found from outside: 20 seeds of a learner against a planner read "1 seed".
    b = _block("comparison", method="m", baseline="p", metric="x", difference="absolute",
               expect={"range": [-100, 100], "reason": "r"})
    learner = _sample("m", [np.linspace(0, 1, 20)])
    planner = _sample("p", [[0.5]], deterministic=True)
    out = verdict.evaluate_block(b, {"m": learner, "p": planner})
    assert out.evidence.seeds_run == 20


def test_std_is_the_pooled_within_map_sd() -> None:
    b = _block("value", condition="m", metric="x", aggregate="std",
               expect={"range": [0.5, 2.0], "reason": "r"})
    cells = [[1.0, 2.0, 3.0] * 4, [101.0, 102.0, 103.0] * 4]
    out = verdict.evaluate_value(b, _sample("m", cells), np.random.default_rng(0))
    assert out.observed == pytest.approx(np.std([1.0, 2.0, 3.0] * 4, ddof=1))


def test_evidence_rng_ignores_the_id() -> None:
    one = _block("value", condition="m", metric="x", aggregate="median", expect=EXPECT)
    two = one.model_copy(update={"id": "another", "title": "other"})
    s = {"m": _sample("m", [[9.1, 10.3, 11.0, 9.7, 10.2]])}
    assert verdict.evidence_rng(one, s).random() == verdict.evidence_rng(two, s).random()
    moved = {"m": _sample("m", [[9.1, 10.3, 11.0, 9.7, 10.25]])}
    assert verdict.evidence_rng(one, s).random() != verdict.evidence_rng(one, moved).random()


def test_value_at_the_band_edge_is_rarely_reproduced() -> None:
    # Before: 7.1 % reproduced at 5 seeds; a 95 % interval inside the band is TOST at 2.5 %.
    b = _block("value", condition="m", metric="x", expect=EXPECT)
    rng = np.random.default_rng(14)
    hits = sum(verdict.evaluate_value(b, _sample("m", [rng.normal(11.0, 0.5, 5)]),
                                      rng).verdict == REPRODUCED for _ in range(1000))
    assert hits / 1000 <= 0.05


def test_holm_across_parts_downgrades_a_weak_not_reproduced() -> None:
    def part(v: str, p: float) -> Part:
        return Part(label="x", kind="value", verdict=v, reason="r",
                    evidence=Evidence(p_outside=p))

    parts = [part(NOT_REPRODUCED, 0.03), part(REPRODUCED, 1.0), part(REPRODUCED, 1.0)]
    adjusted = verdict.adjust_parts(parts)
    assert adjusted[0].verdict == INCONCLUSIVE and "Holm" in adjusted[0].reason
    assert adjusted[0].holm_note == ("not reproduced unadjusted, but not after Holm across "
                                     "the 3 parts (p = 0.09)")
    assert adjusted[1].holm_note is None
    assert adjusted[0].evidence.p_outside_holm == pytest.approx(0.09)
    assert parts[0].verdict == NOT_REPRODUCED  # new parts: the ones given are left as they are
    strong = verdict.adjust_parts([part(NOT_REPRODUCED, 0.001), part(REPRODUCED, 1.0)])
    assert strong[0].verdict == NOT_REPRODUCED


def test_power_does_not_use_the_observed_effect() -> None:
    # A null significance claim with no stated effect of interest reports no seeds-needed
    # (it reported 3979 seeds per map from an observed difference of 0.004).
    blk = _block("significance", a="a", b="b", metric="x", expect="significant")
    rng = np.random.default_rng(15)
    a = CellSample("a", False, ["m"], [rng.normal(0, 1, 20)])
    b = CellSample("b", False, ["m"], [rng.normal(0.004, 1, 20)])
    ev = verdict.evaluate_block(blk, {"a": a, "b": b}).evidence
    assert ev.power is None and ev.seeds_needed is None
    # A comparison's power is at its band, whatever the observed difference.
    comp = _block("comparison", method="a", baseline="b", metric="x", difference="absolute",
                  expect={"value": 1.0, "tolerance": {"absolute": 0.5}, "reason": "r"})
    noise = rng.normal(0, 1, 20)
    base = CellSample("b", False, ["m"], [noise])
    p1 = verdict.evaluate_comparison(comp, CellSample("a", False, ["m"], [noise[::-1] + 1.0]),
                                     [base], rng).evidence.power
    p2 = verdict.evaluate_comparison(comp, CellSample("a", False, ["m"], [noise[::-1] + 3.0]),
                                     [base], rng).evidence.power
    assert p1 == pytest.approx(p2)


def test_constant_stochastic_counts_are_not_exact() -> None:
    # The DQN's turns agreed on every seed of every map: that was "CI [45, 45], inside".
    b = _block("comparison", method="m", baseline="b", metric="turns",
               expect={"range": [40, 60], "reason": "r"})
    m = _sample("m", [[4.0] * 5, [2.0] * 5])
    base = _sample("b", [[8.0], [3.0]], deterministic=True)
    out = verdict.evaluate_comparison(b, m, [base], np.random.default_rng(0))
    assert out.verdict == INCONCLUSIVE and "agrees" in out.reason


# --------------------------------------------------------------------------- issue 18

def test_a_significance_claim_reports_its_effect_with_welchs_interval() -> None:
    from scipy import stats as sps

    g = np.random.default_rng(18)
    x, y = g.normal(0.85, 0.1, 15), g.normal(0.8, 0.12, 12)
    b = _block("significance", a="a", b="b", metric="x", expect="significant")
    ev = verdict.evaluate_significance(b, _sample("a", [x]), _sample("b", [y]),
                                       np.random.default_rng(0)).evidence
    welch = sps.ttest_ind(x, y, equal_var=False).confidence_interval(0.95)
    assert ev.ci == pytest.approx([welch.low, welch.high], rel=1e-6)
    assert ev.ci[0] < ev.statistic < ev.ci[1]
    assert ev.observed_effect.value == pytest.approx(ev.statistic / ev.sd)


def test_a_stratified_effect_interval_contains_the_statistic() -> None:
    g = np.random.default_rng(3)
    a = _sample("a", [g.normal(0.2, 0.05, 10), g.normal(0.8, 0.05, 20)])
    b = _sample("b", [g.normal(0.1, 0.05, 10), g.normal(0.75, 0.05, 20)])
    blk = _block("significance", a="a", b="b", metric="x", expect="significant")
    ev = verdict.evaluate_significance(blk, a, b, np.random.default_rng(0)).evidence
    assert ev.ci[0] < ev.statistic < ev.ci[1]
    assert "delta-method" in ev.ci_method


def test_a_band_edge_inside_the_bootstrap_noise_raises_the_resamples() -> None:
    # Place the band's lower edge exactly on the 9999-resample interval's lower endpoint:
    # resampling noise alone would decide, so the interval is redrawn with more resamples.
    x = _sample("m", [np.random.default_rng(3).lognormal(2.0, 0.5, 10)])
    probe = _block("value", condition="m", metric="x",
                   expect={"range": [-1e9, 1e9], "tolerance": {"absolute": 0}, "reason": "r"})
    first = verdict.evaluate_block(probe, {"m": x}).evidence
    assert first.ci_resamples == verdict.BOOTSTRAP_RESAMPLES
    edge = first.ci[0]
    block = _block("value", condition="m", metric="x",
                   expect={"range": [edge, 1e9], "tolerance": {"absolute": 0}, "reason": "r"})
    ev = verdict.evaluate_block(block, {"m": x}).evidence
    assert ev.ci_resamples > verdict.BOOTSTRAP_RESAMPLES
    assert ev.ci_mc_error < first.ci_mc_error


def test_a_condition_that_lost_a_third_of_its_runs_is_inconclusive_whatever_the_other_kept(
) -> None:
    # Found from outside: 10 of arm a's 30 runs were +inf, 10 of 60 pooled, under 25 %: the
    # claim was reproduced "equivalent within 1" on a's 20 finite runs.
    rng = np.random.default_rng(3)
    a = CellSample("a", False, ["map 1"], [rng.normal(0, 1, 20)], seeds=[list(range(30))],
                   dropped=10)
    b = CellSample("b", False, ["map 1"], [rng.normal(0, 1, 30)], seeds=[list(range(30))])
    blk = _block("significance", a="a", b="b", metric="x", margin=1.0,
                 expect="not significant")
    out = verdict.evaluate_block(blk, {"a": a, "b": b})
    assert out.verdict == INCONCLUSIVE and "33% of a's runs" in out.reason
    assert (out.evidence.dropped_share, out.evidence.dropped_condition) == (
        pytest.approx(1 / 3), "a")


def test_the_mean_of_skewed_runs_gets_the_studentised_bootstrap() -> None:
    x = _sample("m", [np.random.default_rng(4).lognormal(0, 1, 10)])
    out = verdict.evaluate_block(_block("value", condition="m", metric="x", expect=EXPECT),
                                 {"m": x})
    assert out.evidence.ci_method == "studentised bootstrap (bootstrap-t)"
    lo, hi = out.evidence.ci
    assert hi - out.evidence.aggregate > out.evidence.aggregate - lo


def test_a_sample_that_dropped_runs_still_says_the_seeds_it_ran() -> None:
    # Found from outside: 4 seeds x 2 maps with 7 of 8 runs dropped read "1 seed, n = 1,
    # sd 0": the seeds run are 4, the one kept run has no sd.
    blk = _block("value", condition="m", metric="x", missing="drop",
                 expect={"range": [0, 10], "reason": "r"})
    kept = CellSample("m", False, ["map 1"], [np.array([3.0])], seeds=[[0, 1, 2, 3]],
                      dropped=7)
    out = verdict.evaluate_block(blk, {"m": kept})
    assert out.verdict == INCONCLUSIVE and "7 of 8 runs" in out.reason
    ev = out.evidence
    assert (ev.seeds_run, ev.n, ev.dropped_runs, ev.sd) == (4, 1, 7, None)


def test_a_condition_whose_runs_all_agree_is_not_treated_as_exact() -> None:
    # Found from outside: ten runs at -13 against ten that varied were compared with a
    # variance of 0 for the first, and the sensitivity claim was reproduced.
    b = _block("sensitivity", condition="m", parameter="p", settings=[1, 2], min_difference=5,
               metric="x")
    still = _sample("x", [np.full(10, -13.0)])
    varied = _sample("y", [np.linspace(-45.0, -35.0, 10)])
    out = verdict.evaluate_sensitivity(b, still, varied, np.random.default_rng(0))
    assert out.verdict == INCONCLUSIVE
    assert "every run of the stochastic condition x agrees" in out.evidence.ci_method
    # Both varying: decided as before.
    moved = _sample("x", [np.linspace(-14.0, -12.0, 10)])
    assert verdict.evaluate_sensitivity(b, moved, varied, np.random.default_rng(0)).verdict \
        == REPRODUCED
    comparison = _block("comparison", method="m", baseline="b", metric="x",
                        difference="absolute", expect=EXPECT)
    outs = verdict.evaluate_block(comparison, {"m": _sample("m", [np.full(10, 10.0)]),
                                               "b": _sample("b", [np.linspace(-1, 1, 10)])})
    assert outs.verdict == INCONCLUSIVE


def test_a_zero_one_condition_beside_a_fraction_keeps_its_agresti_caffo_spread() -> None:
    # A fraction at 1 in every run is read as 0/1; beside a condition whose fractions vary it
    # had a variance of 0 (as exact), where alone or against another 0/1 condition it has
    # its Agresti–Caffo variance.
    always = CellSample("m", False, ["map 1"], [np.ones(5)], kind="fraction")
    varied = CellSample("b", False, ["map 1"], [np.array([0.8, 0.85, 0.9, 0.95, 0.9])],
                        kind="fraction")
    comparison = _block("comparison", method="m", baseline="b", metric="x",
                        difference="absolute",
                        expect={"value": 0.1, "tolerance": {"absolute": 0.5}, "reason": "r"})
    out = verdict.evaluate_block(comparison, {"m": always, "b": varied})
    _, hi = out.evidence.ci
    half_b = hi - out.evidence.aggregate
    assert "Agresti-Caffo" in out.evidence.ci_method
    # p~ = 6/7 over 5 runs alone gives a standard error of about 0.16.
    assert half_b > 0.3


@pytest.mark.parametrize(("how", "band", "values", "kind"), [
    ("min", [0, 14], np.full(8, 13.0), "count"), ("max", [0.5, 1], np.ones(8), "binary"),
])
def test_an_extreme_of_runs_that_all_agree_has_its_one_sided_bound(how, band, values,
                                                                     kind) -> None:
    # Found from outside: the min of runs that varied was reproduced, of runs that all
    # agreed inconclusive ("spread cannot be estimated"), though the bound needs no spread.
    b = _block("value", condition="m", metric="x", aggregate=how,
               expect={"range": band, "reason": "r"})
    sample = CellSample("m", False, ["map 1"], [values], kind=kind)
    out = verdict.evaluate_block(b, {"m": sample})
    assert out.verdict == REPRODUCED and out.evidence.ci_method.startswith("one-sided")


def test_a_block_the_drop_rule_decides_gives_no_seeds_advice() -> None:
    # Found from outside: 4 seeds per map with 3 of each map's 4 runs dropped read "about
    # 3 seeds per map give 80% power to decide": the share dropped, not the seeds, decides.
    blk = _block("value", condition="m", metric="x", missing="drop",
                 expect={"range": [0, 10], "reason": "r"})
    kept = CellSample("m", False, ["map 1", "map 2"], [np.array([3.0, 9.5]),
                                                        np.array([4.0, 9.9])],
                      seeds=[[0, 1, 2, 3]] * 2, dropped=4)
    out = verdict.evaluate_block(blk, {"m": kept})
    assert out.verdict == INCONCLUSIVE and "50% of m's runs" in out.reason
    assert "seeds per map give" not in out.reason and out.evidence.seeds_needed is None


def test_the_same_runs_under_other_condition_names_get_the_same_numbers() -> None:
    # Found from outside: a part (conditions c0..c3) and a claim (condition c) on the same
    # runs and band drew different resamples: 1000 of 1000 bootstrap intervals differed.
    runs = np.random.default_rng(5).normal(1.0, 1.0, 10)
    outs = [verdict.evaluate_block(
        _block("value", condition=name, metric="x", expect={"range": [-9, 1], "reason": "r"}),
        {name: _sample(name, [runs])}) for name in ("c", "c0")]
    assert outs[0].evidence.ci_method.startswith("studentised bootstrap")
    assert outs[0].evidence.ci == outs[1].evidence.ci


def test_a_bootstrap_t_interval_reads_its_spread_on_its_own_degrees_of_freedom() -> None:
    # Found from outside: read with the normal quantile, the bootstrap-t's spread at 10 runs
    # was 15 % too wide, so its power was 0.33 where 50 % of such claims were reproduced
    # (the t-interval's power on the same runs is right), and a far tail's p too small.
    from audit import stats

    runs = np.random.default_rng(8).normal(0.0, 1.0, 10)
    boot = stats.studentized_interval([runs], lambda *c, axis=-1: np.mean(c[0], axis=axis),
                                      rng=np.random.default_rng(0))
    t = stats.delta_t_interval([runs], lambda *c, axis=-1: np.mean(c[0], axis=axis))
    assert boot.df == pytest.approx(t.df) == 9
    band = (-1.0, 1.0)
    est = float(runs.mean())
    power_boot = verdict._band_power(boot, band, 10, 1, estimate=est)["power"]
    power_t = verdict._band_power(t, band, 10, 1, estimate=est)["power"]
    assert power_boot == pytest.approx(power_t, abs=0.1)


def _significant_share(draw, *, seed: int, reps: int = 150) -> tuple[float, Any]:
    """Return the share of `reps` null designs `draw(rng)` -> (a, b) called significant.

    With the last replicate's evidence. 999 permutations each: a level check, not a p.
    """
    b = _block("significance", a="a", b="b", metric="x", expect="significant",
               permutations=999)
    rng = np.random.default_rng(seed)
    hits = 0
    for _ in range(reps):
        a, c = draw(rng)
        out = verdict.evaluate_significance(b, a, c, rng, max_permutations=999)
        hits += out.evidence.significant
    return hits / reps, out.evidence


def test_unequal_arms_with_unequal_spreads_hold_the_level() -> None:
    # Found from outside: 4 seeds at sd 3 against 30 at sd 1, equal means, 2 maps, was
    # called significant 31.5 % of the time at alpha 0.05 (the tool's own Welch interval
    # excluded 0 3.3 % of the time).
    def draw(rng):
        return (CellSample("a", False, ["m1", "m2"], [rng.normal(0, 3, 4), rng.normal(2, 3, 4)]),
                CellSample("b", False, ["m1", "m2"], [rng.normal(0, 1, 30),
                                                      rng.normal(2, 1, 30)]))

    share, ev = _significant_share(draw, seed=7)
    assert share < 0.12  # about 31 % before; 3.8 +- 0.6 % measured on 1000 (stats)
    assert ev.p_value == max(ev.p_permutation, ev.p_welch) and ev.welch_df is not None
    assert ev.p_kind.startswith("the larger of a studentised permutation test")


def test_equal_arms_keep_the_plain_permutation_test() -> None:
    b = _block("significance", a="a", b="b", metric="x", expect="significant")
    rng = np.random.default_rng(8)
    a = _sample("a", [rng.normal(1, 1, 10), rng.normal(3, 1, 10)])
    c = _sample("b", [rng.normal(0, 1, 10), rng.normal(2, 1, 10)])
    ev = verdict.evaluate_significance(b, a, c, np.random.default_rng(0)).evidence
    assert ev.p_kind == "permutation" and ev.p_welch is None and ev.p_permutation == ev.p_value


def test_a_deterministic_side_is_tested_by_welchs_one_sample_t() -> None:
    # Found from outside: a stochastic condition truly 1 sd above a deterministic one (10
    # seeds, 2 maps) was significant 11.5 % of the time: the permutation test shuffled the
    # known values in as if they were one random run each.
    b = _block("significance", a="a", b="b", metric="x", expect="significant")
    rng = np.random.default_rng(9)
    hits = 0
    for _ in range(40):
        a = _sample("a", [rng.normal(1, 1, 10), rng.normal(4, 1, 10)])
        fixed = _sample("b", [[0.0], [3.0]], True)
        out = verdict.evaluate_significance(b, a, fixed, rng)
        hits += out.verdict == REPRODUCED
    assert hits >= 36  # power about 0.99
    assert out.evidence.p_kind.startswith("Welch's t-test against the deterministic")
    assert out.evidence.permutations is None and "Welch's t against" in out.reason


def test_seeds_advice_counts_the_runs_kept_when_runs_were_dropped() -> None:
    # Found from outside: "the 7 seeds per map run already give 80% power" where 10 seeds
    # were run per map and 7 kept on one of them.
    kept = verdict._decide_advice(5, 7, dropped=3)
    assert "the 7 runs with a value on the map with fewest (3 dropped) already give" in kept
    assert "about 9 runs with a value per map give" in verdict._decide_advice(9, 7, dropped=3)
    assert "the 7 seeds per map run already give" in verdict._decide_advice(5, 7)


def test_a_sampled_baseline_of_zero_is_inconclusive_not_an_error() -> None:
    # Found from outside: a relative increase of rates over a baseline at p = 0.3, 10 seeds,
    # was an error 3 % of the time: by chance a map's baseline had no success.
    b = _block("comparison", method="m", baseline="b", metric="x",
               difference="relative_increase", expect={"range": [10, 30], "reason": "r"})
    m = CellSample("m", False, ["map 1", "map 2"], [np.r_[np.ones(4), np.zeros(6)],
                                                    np.r_[np.ones(3), np.zeros(7)]],
                   kind="binary")
    base = CellSample("b", False, ["map 1", "map 2"], [np.zeros(10),
                                                       np.r_[np.ones(3), np.zeros(7)]],
                      kind="binary")
    out = verdict.evaluate_comparison(b, m, [base], np.random.default_rng(0))
    assert out.verdict == INCONCLUSIVE and "undefined for map 1 vs b" in out.reason


def test_a_mean_over_maps_weighs_each_map_equally_whatever_it_lost() -> None:
    # Found from outside: maps at -0.41 and 9.73 with 9 of the second's 30 runs dropped read
    # 3.77 (maps weighed by the runs they kept); without the drops it read 4.66.
    rng = np.random.default_rng(12)
    a, bmap = rng.normal(-0.41, 1, 30), rng.normal(9.73, 1, 30)
    b = _block("value", condition="m", metric="x", missing="drop",
               expect={"range": [4.0, 5.4], "reason": "r"})
    full = verdict.evaluate_value(b, _sample("m", [a, bmap]), np.random.default_rng(0))
    kept = CellSample("m", False, ["map 1", "map 2"], [a, bmap[:21]], dropped=9)
    out = verdict.evaluate_value(b, kept, np.random.default_rng(0))
    assert out.observed == pytest.approx((a.mean() + bmap[:21].mean()) / 2)
    assert full.observed == pytest.approx((a.mean() + bmap.mean()) / 2)
    lo, hi = out.evidence.ci
    assert lo < out.observed < hi
    # A comparison's pooled side and a sensitivity's setting weigh maps the same way.
    c = _block("comparison", method="m", baseline="b", metric="x", difference="absolute",
               per="pooled", expect={"range": [0.0, 10.0], "reason": "r"})
    base = CellSample("b", False, ["map 1", "map 2"], [np.zeros(30), np.zeros(30)])
    comp = verdict.evaluate_comparison(c, kept, [base], np.random.default_rng(0))
    assert comp.observed == pytest.approx(out.observed)
    # The evidence's means beside it are weighed the same way (found from outside).
    assert comp.evidence.mean_method == pytest.approx(out.observed)


def test_one_run_per_map_against_several_is_the_permutation_test_alone() -> None:
    # Found from outside: seeds 1 on 3 maps against 5 errored, "'xs' and 'ys' must hold two
    # or more values per stratum", from Welch's test, which has no variance there.
    b = _block("significance", a="a", b="b", metric="x", expect="significant")
    rng = np.random.default_rng(13)
    one = _sample("a", [[1.0], [2.0], [3.0]])
    five = _sample("b", [rng.normal(0, 1, 5), rng.normal(1, 1, 5), rng.normal(2, 1, 5)])
    out = verdict.evaluate_significance(b, one, five, np.random.default_rng(0))
    assert out.verdict in (REPRODUCED, NOT_REPRODUCED, INCONCLUSIVE)
    assert out.evidence.p_kind == "permutation" and out.evidence.p_welch is None


def test_a_test_of_deterministic_sides_is_not_advised_more_seeds() -> None:
    # Found from outside: astar against astar read "with 3 seeds per map in each condition
    # it could"; seeds cannot add runs to a deterministic solver.
    b = _block("significance", a="a", b="b", metric="x", expect="significant")
    a = _sample("a", [[1.0], [2.0]], True)
    c = _sample("b", [[0.0], [1.5]], True)
    out = verdict.evaluate_significance(b, a, c, np.random.default_rng(0))
    assert out.verdict == INCONCLUSIVE and out.reason.endswith("with more maps it could")
    assert "seeds per map" not in out.reason


def test_the_power_against_a_deterministic_side_is_the_one_sample_tests() -> None:
    # Found from outside: a two-sample model with the deterministic side's one run per map
    # read 0.27 where the test decided 98.7 % of the time (10 seeds, 2 maps, 1 sd).
    from statsmodels.stats.power import TTestPower

    b = _block("significance", a="a", b="b", metric="x", expect="significant",
               min_difference=1.0)
    rng = np.random.default_rng(14)
    a = _sample("a", [rng.normal(0, 1, 10), rng.normal(3, 1, 10)])
    fixed = _sample("b", [[0.0], [3.0]], True)
    ev = verdict.evaluate_significance(b, a, fixed, rng).evidence
    d = 1.0 / ev.sd
    assert ev.power == pytest.approx(TTestPower().power(effect_size=d, nobs=20, alpha=0.05))
    assert ev.power > 0.75  # 0.27 from the two-sample model


def test_the_p_kind_names_the_test_that_gave_p() -> None:
    # Found from outside: counts with unequal arms read "p = 0.0868 (mid-p)" where the p was
    # Welch's; a Welch test against a deterministic side read "exact test: yes".
    b = _block("significance", a="a", b="b", metric="x", expect="significant")
    rng = np.random.default_rng(15)
    a = CellSample("a", False, ["m1"], [rng.poisson(3, 5).astype(float)], kind="count")
    c = CellSample("b", False, ["m1"], [rng.poisson(3, 15).astype(float)], kind="count")
    out = verdict.evaluate_significance(b, a, c, np.random.default_rng(0))
    assert out.evidence.p_kind.startswith("the larger of") and "(mid-p)" not in out.reason
    two = CellSample("a", False, ["m1", "m2"], [rng.poisson(3, 5).astype(float),
                                                rng.poisson(3, 5).astype(float)], kind="count")
    fixed = CellSample("b", True, ["m1", "m2"], [np.array([3.0]), np.array([3.0])],
                       kind="count")
    ev = verdict.evaluate_significance(b, two, fixed, np.random.default_rng(0)).evidence
    assert ev.p_kind.startswith("Welch's t-test") and ev.exact_test is None


def test_seeds_needed_agrees_with_the_power_when_runs_were_dropped() -> None:
    # Found from outside: "power 0.48 on the 22 runs with a value ... about 5 runs per map
    # with a value are needed for 80%" at 5.5 per map: the spread was read at the fewest.
    rng = np.random.default_rng(16)
    values = [rng.normal(10, 2, 10), rng.normal(10, 2, 10), rng.normal(10, 2, 9),
              rng.normal(10, 2, 3)]
    s = CellSample("m", False, [f"map {i}" for i in range(1, 5)], values, dropped=8)
    b = _block("value", condition="m", metric="x", missing="drop",
               expect={"value": 10.0, "tolerance": {"absolute": 1.2}, "reason": "r"})
    ev = verdict.evaluate_value(b, s, np.random.default_rng(0)).evidence
    assert ev.power is not None and ev.seeds_needed is not None
    kept = sum(v.size for v in values) / len(values)  # 8 (the fewest: 3)
    assert (ev.power < 0.8) == (ev.seeds_needed > kept), (ev.power, ev.seeds_needed)


def test_a_stated_minimum_gets_its_power_on_zero_one_runs_that_all_agree() -> None:
    # Found from outside: 0 successes in both arms (6 seeds x 2 maps) with min_difference 0.2
    # gave no power, no seeds needed and no finding; the binomial spread is not zero.
    b = _block("significance", a="a", b="b", metric="x", expect="significant",
               min_difference=0.2)
    zeros = [np.zeros(6), np.zeros(6)]
    a = CellSample("a", False, ["m1", "m2"], zeros, kind="binary")
    c = CellSample("b", False, ["m1", "m2"], [np.zeros(6), np.zeros(6)], kind="binary")
    ev = verdict.evaluate_significance(b, a, c, np.random.default_rng(0)).evidence
    assert ev.power is not None and ev.power < 0.8 and ev.seeds_needed > 6
    d = _block("significance", a="a", b="b", metric="x", expect="significant",
               min_difference=0.2)
    same = verdict.evaluate_significance(d, _sample("a", [[1.0, 1.0], [1.0, 1.0]]),
                                         _sample("b", [[1.0, 1.0], [1.0, 1.0]]),
                                         np.random.default_rng(0)).evidence
    assert same.power is None and "every run agrees" in same.power_effect


def test_one_map_with_a_single_run_keeps_welchs_guard_on_the_others() -> None:
    # Found from outside: 5 seeds at sd 3 (one map keeping 1 run) against 30 at sd 1, equal
    # means on 4 maps, was significant 32 % of the time: the single run switched Welch off.
    def draw(rng):
        return (_sample("a", [rng.normal(0, 3, 5), rng.normal(1, 3, 5), rng.normal(2, 3, 5),
                              rng.normal(3, 3, 1)]),
                _sample("b", [rng.normal(m, 1, 30) for m in range(4)]))

    share, ev = _significant_share(draw, seed=17)
    assert share < 0.12  # 32 % before
    assert ev.p_welch is not None
