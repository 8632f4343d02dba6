"""Tests of the statistics: scipy oracle for the permutation test, bootstrap, power, Holm/BH."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import p_value_lists

from audit import stats


def _scipy_p(x, y, alternative, permutations, seed):
    from scipy.stats import permutation_test

    res = permutation_test((np.asarray(x, float), np.asarray(y, float)), stats.mean_difference,
                           vectorized=True, n_resamples=permutations, alternative=alternative,
                           rng=np.random.default_rng(seed))
    return float(res.pvalue)


@pytest.mark.parametrize("alternative", ["two-sided", "greater", "less"])
@pytest.mark.parametrize("kind", ["normal", "binary", "unequal"])
def test_fast_permutation_equals_scipy(kind: str, alternative: str) -> None:
    g = np.random.default_rng(7)
    if kind == "normal":
        x, y = g.normal(0.3, 1, 60), g.normal(0, 1, 60)
    elif kind == "binary":
        x, y = g.random(60) < 0.7, g.random(60) < 0.5
    else:
        x, y = g.normal(0.5, 1, 15), g.normal(0, 2, 45)
    fast = stats.permutation_test(x, y, alternative=alternative, permutations=5000,
                                  rng=np.random.default_rng(11))
    assert fast.p_value == _scipy_p(x, y, alternative, 5000, 11)
    assert not fast.exact and fast.permutations == 5000
    side = fast.p_value / 2 if alternative == "two-sided" else fast.p_value
    scale = 2 if alternative == "two-sided" else 1  # twice a one-sided proportion's error
    assert fast.mc_se == pytest.approx(scale * math.sqrt(side * (1 - side) / 5000))


def test_fast_path_batches_give_the_same_p(monkeypatch: pytest.MonkeyPatch) -> None:
    g = np.random.default_rng(3)
    x, y = g.normal(0, 1, 30), g.normal(0.4, 1, 30)
    whole = stats.permutation_test(x, y, permutations=3000, rng=np.random.default_rng(1))
    monkeypatch.setattr(stats, "_BATCH_ELEMENTS", 60 * 7)  # 7 rows per batch
    batched = stats.permutation_test(x, y, permutations=3000, rng=np.random.default_rng(1))
    assert whole == batched


def test_fast_path_matches_scipy_at_20000() -> None:
    g = np.random.default_rng(0)
    x, y = g.normal(0, 1, 60), g.normal(0.3, 1, 60)
    stats.permutation_test(x, y, permutations=200, rng=np.random.default_rng(0))  # warm up
    # Its speed is measured in benchmarks/ (no test asserts a wall-clock time).
    res = stats.permutation_test(x, y, permutations=20_000, rng=np.random.default_rng(5))
    assert res.p_value == _scipy_p(x, y, "two-sided", 20_000, 5)


def test_small_samples_are_tested_exactly() -> None:
    res = stats.permutation_test([1.0, 2.0, 3.0], [4.0, 5.0, 6.0], permutations=20_000,
                                 rng=np.random.default_rng(0))
    assert res.exact and res.permutations == 20 and res.mc_se == 0.0
    assert res.p_value == pytest.approx(0.1)
    assert res.mc_interval() == (res.p_value, res.p_value)


def test_identical_constant_samples_give_p_one() -> None:
    res = stats.permutation_test(np.ones(60), np.ones(60), rng=np.random.default_rng(0))
    assert res.p_value == 1.0 and res.statistic == 0.0


@pytest.mark.parametrize(("kwargs", "needle"), [
    ({"x": [1.0], "y": [1.0, 2.0]}, "two or more"),
    ({"x": [[1.0, 2.0]], "y": [1.0, 2.0]}, "one-dimensional"),
    ({"x": [1.0, np.nan], "y": [1.0, 2.0]}, "finite"),
    ({"x": [1.0, 2.0], "y": [1.0, 2.0], "alternative": "bigger"}, "'alternative' must be"),
    ({"x": [1.0, 2.0], "y": [1.0, 2.0], "permutations": 0}, "'permutations' must be"),
])
def test_permutation_argument_errors(kwargs, needle) -> None:
    with pytest.raises(ValueError, match=needle):
        stats.permutation_test(rng=np.random.default_rng(0), **kwargs)


def test_permutation_needs_an_explicit_generator() -> None:
    with pytest.raises(TypeError, match="'rng' must be"):
        stats.permutation_test([1.0, 2.0], [3.0, 4.0], rng=np.random.RandomState(0))  # type: ignore[arg-type]


def test_mc_interval_contains_p_and_is_clipped() -> None:
    lo, hi = stats.mc_interval(0.05, 20_000)
    assert lo < 0.05 < hi
    assert stats.mc_interval(0.0, 100) == (0.0, 0.0)
    assert stats.mc_interval(1.0, 100)[1] == 1.0


def test_bootstrap_zero_variance_is_exact_not_nan() -> None:
    rng = np.random.default_rng(0)
    assert stats.bootstrap_ci([np.full(15, 3.0)], np.mean, rng=rng).as_list() == [3.0, 3.0]
    assert stats.bootstrap_ci([np.array([5.0])], np.mean, rng=rng).as_list() == [5.0, 5.0]


def test_bootstrap_is_seeded_and_covers_the_mean() -> None:
    x = np.random.default_rng(1).normal(10, 1, 40)
    a = stats.bootstrap_ci([x], np.mean, rng=np.random.default_rng(3))
    b = stats.bootstrap_ci([x], np.mean, rng=np.random.default_rng(3))
    assert a == b and a.low < x.mean() < a.high and a.high - a.low < 1.5
    assert a.method == "bootstrap BCa" and a.resamples == 9999
    (l0, l1), (h0, h1) = a.mc
    assert l0 <= a.low <= l1 and h0 <= a.high <= h1 and 0 < a.mc_error() < 0.05


def test_bootstrap_holds_constant_strata_fixed() -> None:
    x = np.random.default_rng(2).normal(0, 1, 30)

    def diff(a, b, axis=-1):
        return np.mean(a, axis=axis) - np.mean(b, axis=axis)

    lo, hi = stats.bootstrap_ci([x, np.array([1.0])], diff,
                                rng=np.random.default_rng(0)).as_list()
    assert lo < x.mean() - 1.0 < hi


def test_effect_sizes() -> None:
    import pingouin

    g = np.random.default_rng(0)
    x, y = g.normal(1, 1, 20), g.normal(0, 1, 25)
    assert stats.hedges_g(x, y) == pytest.approx(pingouin.compute_effsize(x, y, eftype="hedges"))
    assert stats.hedges_g([1.0, 1.0], [1.0, 1.0]) == 0.0
    assert stats.hedges_g([2.0, 2.0], [1.0, 1.0]) == math.inf
    h = 2 * math.asin(math.sqrt(0.7)) - 2 * math.asin(math.sqrt(0.4))
    assert stats.cohens_h(0.7, 0.4) == pytest.approx(h)
    assert stats.effect_size([1, 0, 1, 1], [0, 0, 1, 0])[0] == "cohens_h"
    assert stats.effect_size([1.5, 0.2], [0.1, 0.3])[0] == "hedges_g"


def test_power_and_seeds_for_power() -> None:
    assert stats.power(0.5, 10) < stats.power(0.5, 40) < stats.power(0.5, 200)
    need = stats.seeds_for_power(0.5)
    assert need is not None and stats.power(0.5, need) >= 0.8 > stats.power(0.5, need - 1)
    assert stats.seeds_for_power(0.0) is None
    assert stats.power(math.inf, 5) == 1.0
    h_need = stats.seeds_for_power(stats.cohens_h(0.68, 0.03), proportions=True)
    assert h_need is not None and h_need <= 15  # Table 7's 100-episode effect needs few seeds


@settings(max_examples=50, deadline=None)
@given(p_value_lists)
def test_adjusted_p_values_are_at_least_raw(ps) -> None:
    holm, bh = stats.adjust_pvalues(ps, "holm"), stats.adjust_pvalues(ps, "bh")
    for raw, h, b in zip(ps, holm, bh, strict=True):
        assert h >= raw - 1e-12 and b >= raw - 1e-12 and h >= b - 1e-12


@settings(max_examples=80, deadline=None)
@given(p_value_lists)
def test_adjusted_p_values_equal_statsmodels(ps) -> None:
    from statsmodels.stats.multitest import multipletests

    for method, name in (("holm", "holm"), ("bh", "fdr_bh")):
        expected = [float(v) for v in multipletests(ps, method=name)[1]]
        assert stats.adjust_pvalues(ps, method) == expected  # the same floats, not close ones


def test_adjusted_p_values_with_ties_equal_statsmodels() -> None:
    from statsmodels.stats.multitest import multipletests

    ps = [0.04, 0.01, 0.04, 0.2, 0.01, 1.0, 0.0, 0.04]
    for method, name in (("holm", "holm"), ("bh", "fdr_bh")):
        assert stats.adjust_pvalues(ps, method) == list(multipletests(ps, method=name)[1])


def test_adjust_rejects_bad_input() -> None:
    with pytest.raises(ValueError, match="'method' must be"):
        stats.adjust_pvalues([0.1], "bonferroni-ish")
    with pytest.raises(ValueError, match="'p_values' must be"):
        stats.adjust_pvalues([1.5], "holm")
    assert stats.adjust_pvalues([], "holm") == []


def test_aggregate_and_public_names() -> None:
    assert stats.aggregate([1, 2, 3, 10], "median") == 2.5
    with pytest.raises(ValueError, match="'aggregate' must be one of"):
        stats.aggregate([1], "mode")
    for name in stats.__all__:
        assert hasattr(stats, name)


def test_statistics_never_touch_global_numpy_state() -> None:
    np.random.seed(123)
    before = np.random.get_state()[1].copy()
    stats.permutation_test(np.arange(10.0), np.arange(10.0) + 1, permutations=500,
                           rng=np.random.default_rng(0))
    stats.bootstrap_ci([np.arange(10.0)], np.mean, rng=np.random.default_rng(0))
    assert (np.random.get_state()[1] == before).all()


# ------------------------------------------------------------------ growth exponents


def test_growth_exponent_recovers_a_power_law_exactly() -> None:
    n = np.array([10.0, 20.0, 50.0, 100.0])
    fit = stats.growth_exponent(n, 3.0 * n**2.5)
    assert fit.exponent == pytest.approx(2.5)
    assert math.exp(fit.intercept) == pytest.approx(3.0)
    assert fit.ci == pytest.approx((2.5, 2.5)) and fit.n == 4
    exponent, ci, _, _ = fit  # a plain tuple too
    assert exponent == fit.exponent and ci == fit.ci


def test_growth_exponent_interval_is_scipys_t_interval() -> None:
    from scipy.stats import linregress
    from scipy.stats import t as t_dist

    g = np.random.default_rng(3)
    n = np.repeat([10.0, 20.0, 50.0, 100.0], 3)  # three maps per size
    cost = 2.0 * n**1.8 * np.exp(g.normal(0, 0.2, n.size))
    fit = stats.growth_exponent(n, cost)
    ref = linregress(np.log(n), np.log(cost))
    half = t_dist.ppf(0.975, n.size - 2) * ref.stderr
    assert fit.exponent == pytest.approx(ref.slope)
    assert fit.ci == pytest.approx((ref.slope - half, ref.slope + half))
    assert fit.ci[0] < 1.8 < fit.ci[1]


def test_growth_exponent_from_two_points_has_no_interval() -> None:
    fit = stats.growth_exponent([10, 100], [5.0, 500.0])
    assert fit.exponent == pytest.approx(2.0)
    assert all(math.isnan(c) for c in fit.ci)


@pytest.mark.parametrize(("sizes", "costs", "match"), [
    ([10, 10], [1.0, 2.0], "'sizes' must hold at least two distinct sizes"),
    ([10, 20], [1.0, 0.0], "'sizes' and 'costs' must be positive"),
    ([10, 20, 30], [1.0, 2.0], "'costs' must have the shape of 'sizes'"),
    ([[10, 20]], [[1.0, 2.0]], "'sizes' must be one-dimensional"),
])
def test_growth_exponent_refuses_unfittable_input(sizes, costs, match) -> None:
    with pytest.raises(ValueError, match=match):
        stats.growth_exponent(sizes, costs)


# --------------------------------------------------------------------------- issue 14

def _brute_stratified_p(xs, ys):
    """Return the exact two-sided stratified p by enumerating every within-map partition."""
    import itertools

    w = np.array([len(x) * len(y) / (len(x) + len(y)) for x, y in zip(xs, ys, strict=True)])
    w = w / w.sum()
    per = []
    for x, y in zip(xs, ys, strict=True):
        d = np.concatenate([x, y])
        per.append([(d[list(c)].mean() - np.delete(d, list(c)).mean())
                    for c in itertools.combinations(range(d.size), len(x))])
    obs = sum(wi * (np.mean(x) - np.mean(y)) for wi, x, y in zip(w, xs, ys, strict=True))
    null = np.array([sum(wi * v for wi, v in zip(w, combo, strict=True))
                     for combo in itertools.product(*per)])
    tol = 1e-9
    p_less = np.mean(null <= obs + tol)
    p_greater = np.mean(null >= obs - tol)
    return min(1.0, 2 * min(p_less, p_greater))


def test_stratified_one_stratum_is_scipys_test() -> None:
    from scipy.stats import permutation_test

    rng = np.random.default_rng(3)
    x, y = rng.normal(size=12), rng.normal(0.5, size=11)
    ours = stats.stratified_permutation_test([x], [y], permutations=4000,
                                             rng=np.random.default_rng(9))
    res = permutation_test((x, y), stats.mean_difference, vectorized=True,
                           n_resamples=4000, rng=np.random.default_rng(9))
    assert ours.p_value == res.pvalue and ours.statistic == pytest.approx(res.statistic)


def test_stratified_exact_matches_enumeration() -> None:
    rng = np.random.default_rng(4)
    xs = [rng.normal(size=4), rng.normal(3, size=3) + 0.8]
    ys = [rng.normal(size=3), rng.normal(3, size=4)]
    res = stats.stratified_permutation_test(xs, ys, permutations=10_000,
                                            rng=np.random.default_rng(0))
    assert res.exact and res.strata == 2
    assert res.p_value == pytest.approx(_brute_stratified_p(xs, ys))
    mc = stats.stratified_permutation_test(xs, ys, permutations=500,
                                           rng=np.random.default_rng(0))
    assert not mc.exact and abs(mc.p_value - res.p_value) < 4 * mc.mc_se + 0.01


def test_stratified_test_is_calibrated_where_pooling_is_not() -> None:
    # Two maps with very different base rates, no effect: a pooled test is far too
    # conservative (it counts the map difference as noise); the stratified one is not.
    rng = np.random.default_rng(5)
    reps, hits = 300, 0
    for _ in range(reps):
        xs = [rng.normal(0, 1, 10), rng.normal(5, 1, 10)]
        ys = [rng.normal(0, 1, 10), rng.normal(5, 1, 10)]
        res = stats.stratified_permutation_test(xs, ys, permutations=999, rng=rng)
        hits += res.p_value < 0.05
    assert 0.02 <= hits / reps <= 0.09


def test_mid_p_removes_the_conservatism_of_ties() -> None:
    x, y = np.array([1, 1, 1, 0, 0.0]), np.array([0, 0, 0, 1, 0.0])
    plain = stats.stratified_permutation_test([x], [y], permutations=10_000,
                                              rng=np.random.default_rng(0))
    mid = stats.stratified_permutation_test([x], [y], permutations=10_000,
                                            rng=np.random.default_rng(0), mid_p=True)
    assert mid.mid_p and mid.exact and mid.p_value < plain.p_value


def test_t_interval_and_wilson_are_the_textbook_ones() -> None:
    from scipy import stats as sps
    from statsmodels.stats.proportion import proportion_confint

    x = np.array([3.1, 2.4, 5.0, 4.2, 3.3])
    ci = stats.delta_t_interval([x], lambda c, axis=-1: np.mean(c, axis=axis))
    lo, hi = sps.t.interval(0.95, 4, loc=x.mean(), scale=sps.sem(x))
    assert (ci.low, ci.high) == pytest.approx((lo, hi)) and ci.df == pytest.approx(4)
    w = stats.proportion_interval(20, 20)
    assert (w.low, w.high) == pytest.approx(proportion_confint(20, 20, method="wilson"))
    assert w.low < 0.9 and w.method == "Wilson"


def test_stratified_wilson_is_wilson_where_the_strata_agree() -> None:
    from statsmodels.stats.proportion import proportion_confint

    one = stats.stratified_proportion_interval([np.array([1, 1, 0, 1, 0.0])])
    assert (one.low, one.high) == pytest.approx(proportion_confint(3, 5, method="wilson"))
    # 20 of 20 over four maps: every stratum alike, the design effect is 1.
    full = stats.stratified_proportion_interval([np.ones(5)] * 4)
    assert (full.low, full.high) == pytest.approx(proportion_confint(20, 20, method="wilson"))
    assert full.low < 0.9


def test_stratified_wilson_is_narrower_when_the_maps_differ() -> None:
    cells = [np.array([1, 1, 1, 1, 0.0]), np.zeros(5), np.array([1, 0, 0, 0, 0.0]),
             np.ones(5)]
    strat = stats.stratified_proportion_interval(cells)
    plain = stats.proportion_interval(10, 20)
    assert strat.low > plain.low and strat.high < plain.high
    assert strat.low < 0.5 < strat.high and "stratified" in strat.method


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(1, 30), st.floats(0, 1)), min_size=1, max_size=6))
def test_stratified_wilson_holds_the_rate_inside_zero_one(strata) -> None:
    cells = [np.array([1.0] * round(n * f) + [0.0] * (n - round(n * f))) for n, f in strata]
    ci = stats.stratified_proportion_interval(cells)
    rate = _map_mean(cells)
    assert 0.0 <= ci.low <= rate + 1e-12 and rate - 1e-12 <= ci.high <= 1.0


def _map_mean(cells) -> float:
    """Return the pooled mean of maps of equal sizes, else the maps' mean (each the same)."""
    if len({c.size for c in cells}) == 1:
        return sum(c.sum() for c in cells) / sum(c.size for c in cells)
    return float(np.mean([c.mean() for c in cells]))


def test_proportion_intervals_weigh_maps_equally_when_their_runs_differ() -> None:
    # Found from outside: with 45 % of one map's runs dropped, the Korn-Graubard interval
    # was centred on the pooled mean (maps weighed by runs kept) while the claim's mean
    # weighs maps equally: 0.670 observed outside its own [0.530, 0.661].
    hi, lo = np.r_[np.ones(190), np.zeros(10)], np.r_[np.ones(1), np.zeros(9)]
    mean = (hi.mean() + lo.mean()) / 2  # 0.525, where the pooled mean is 0.91
    for interval in (stats.stratified_proportion_interval, stats.fraction_interval):
        ci = interval([hi, lo])
        assert ci.low < mean < ci.high, interval.__name__


def test_stratified_wilson_covers_success_rates_that_differ_by_map() -> None:
    # Pooled Wilson covered 97-98 % here (docs/statistics.md).
    rng = np.random.default_rng(11)
    reps, cover = 3000, 0
    for _ in range(reps):
        p = rng.uniform(0.05, 0.95, 4)
        cells = [(rng.random(5) < pi).astype(float) for pi in p]
        ci = stats.stratified_proportion_interval(cells)
        cover += ci.low <= p.mean() <= ci.high
    assert 0.93 <= cover / reps <= 0.97


@pytest.mark.parametrize("cells", [[np.ones(20)], [np.ones(30), np.ones(30)],
                                   [np.zeros(20)], [np.zeros(10), np.zeros(12)]])
def test_a_rate_interval_holds_the_rate_inside_zero_one(cells) -> None:
    # statsmodels' Wilson gives 20/20 an upper end of 0.9999999999999999, below the rate.
    rate = float(np.concatenate(cells).mean())
    ci = stats.stratified_proportion_interval(cells)
    assert 0.0 <= ci.low <= rate <= ci.high <= 1.0
    one = stats.proportion_interval(int(cells[0].sum()), cells[0].size)
    assert 0.0 <= one.low <= cells[0].mean() <= one.high <= 1.0


def test_fraction_interval_is_clopper_pearson_at_the_df_adjusted_effective_n() -> None:
    from scipy import stats as sps
    from statsmodels.stats.proportion import proportion_confint

    x = np.array([0.97, 0.81, 0.93, 0.99, 0.62])
    ci = stats.fraction_interval([x])
    p, var = x.mean(), x.var(ddof=1) / x.size
    df = stats.variance_df(x)
    n_kg = p * (1 - p) / var * (sps.norm.ppf(0.975) / sps.t.ppf(0.975, df)) ** 2
    assert (ci.low, ci.high) == pytest.approx(proportion_confint(p * n_kg, n_kg, method="beta"))
    assert ci.df == pytest.approx(df) and ci.method.startswith("Korn-Graubard")
    # Skewed towards 1/2, as the fractions are: the lower side is the longer.
    assert p - ci.low > ci.high - p


def test_fraction_interval_stratifies_by_map() -> None:
    # Two maps at different rates: the spread between them is not sampling variance.
    cells = [np.array([0.9, 0.95, 0.85, 0.92]), np.array([0.3, 0.35, 0.25, 0.32])]
    strat = stats.fraction_interval(cells)
    pooled = stats.fraction_interval([np.concatenate(cells)])
    assert strat.high - strat.low < (pooled.high - pooled.low) / 3
    assert strat.low < np.concatenate(cells).mean() < strat.high


@pytest.mark.parametrize("cells", [[np.array([0.5])], [np.full(4, 0.7)],
                                   [np.array([0.2, 0.4]), np.array([0.9])]])
def test_fraction_interval_needs_spread_within_every_map(cells) -> None:
    ci = stats.fraction_interval(cells)
    assert math.isnan(ci.low) and math.isnan(ci.high)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.lists(st.integers(0, 100), min_size=2, max_size=12), min_size=1,
                max_size=4))
def test_fraction_interval_holds_the_mean_inside_zero_one(maps) -> None:
    cells = [np.array(m, dtype=float) / 100 for m in maps]
    ci = stats.fraction_interval(cells)
    mean = _map_mean(cells)
    if all(np.ptp(c) > 0 for c in cells):
        assert math.isfinite(ci.low) and math.isfinite(ci.high)
    if math.isfinite(ci.low):
        assert 0.0 <= ci.low <= mean + 1e-12 and mean - 1e-12 <= ci.high <= 1.0


def test_fraction_interval_covers_skewed_success_fractions_at_five_seeds() -> None:
    # Each seed's policy succeeds with a Beta(9, 1) probability, 100 rollouts each: the
    # t-interval covered 89 % (docs/statistics.md); Korn-Graubard is skewed as they are.
    rng = np.random.default_rng(21)
    reps, kg, t = 2000, 0, 0
    for _ in range(reps):
        x = rng.binomial(100, rng.beta(9, 1, 5)) / 100
        ci = stats.fraction_interval([x])
        tci = stats.delta_t_interval([x], lambda c, axis=-1: np.mean(c, axis=axis))
        kg += ci.low <= 0.9 <= ci.high
        t += tci.low <= 0.9 <= tci.high
    assert 0.93 <= kg / reps <= 0.97 and t / reps < 0.91


def test_variance_df_is_n_minus_1_for_normal_runs_and_few_where_few_runs_differ() -> None:
    rng = np.random.default_rng(5)
    assert stats.variance_df(rng.normal(size=4000)) == pytest.approx(3999, rel=0.1)
    # 29 runs at 1 and one at 0.9: m4 / m2^2 = (n^2 - 3n + 3) / (n - 1), so an excess
    # kurtosis of 25.0 and 2 / (2/29 + 25.0/30) = 2.2 degrees of freedom.
    kappa = (30 ** 2 - 3 * 30 + 3) / 29 - 3
    assert stats.variance_df(np.r_[np.ones(29), 0.9]) == pytest.approx(2 / (2 / 29 + kappa / 30))
    assert stats.variance_df(np.full(6, 0.5)) == 5


@settings(max_examples=80, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6), min_size=2, max_size=40))
def test_variance_df_lies_between_one_and_n_minus_one(values) -> None:
    assert 1.0 <= stats.variance_df(np.array(values)) <= len(values) - 1


def test_fraction_interval_covers_where_most_seeds_always_succeed() -> None:
    # 90 % of seeds' policies always succeed, the rest with a Beta(9, 1) probability (the
    # claims' own most skewed samples: 13-14 of 15 seeds at 1). With n - 1 degrees of
    # freedom for the variance of so few deficits, 30 seeds covered 89-91 %.
    rng = np.random.default_rng(8)
    covered = spread = 0
    while spread < 800:
        q = np.where(rng.random(30) < 0.9, 1.0, rng.beta(9, 1, 30))
        x = rng.binomial(100, q) / 100
        if stats.is_binary(x):
            continue  # every run 0 or 1: the 0/1 interval's case
        ci = stats.fraction_interval([x])
        spread += 1
        covered += ci.low <= 0.99 <= ci.high
    assert covered / spread >= 0.94


def test_t_interval_covers_at_five_seeds() -> None:
    # BCa covered 84 % here; the t-interval is exact under normality.
    rng = np.random.default_rng(6)
    reps = 2000
    data = rng.normal(10, 2, (reps, 5))
    cover = 0
    for row in data:
        ci = stats.delta_t_interval([row], lambda c, axis=-1: np.mean(c, axis=axis))
        cover += ci.low <= 10 <= ci.high
    assert 0.93 <= cover / reps <= 0.97


def test_stratified_tost_is_statsmodels_ttost_ind() -> None:
    from statsmodels.stats.weightstats import ttost_ind

    rng = np.random.default_rng(7)
    x, y = rng.normal(0, 1, 15), rng.normal(0.1, 1.5, 12)
    ours = stats.stratified_tost([x], [y], 0.8)
    theirs = ttost_ind(x, y, -0.8, 0.8, usevar="unequal")
    assert ours.p_value == pytest.approx(theirs[0])


def test_seeds_for_tost_gives_the_stated_power() -> None:
    # At the returned n a t-interval of normal runs at the band's centre lands inside the
    # band about 80 % of the time (the old square-law estimate decided 59-83 %).
    from scipy import stats as sps

    margin, sd = 1.0, 2.0
    n = stats.seeds_for_tost(margin, sd, alpha=0.025, target=0.8)
    rng = np.random.default_rng(8)
    data = rng.normal(0, sd, (4000, n))
    m, se = data.mean(axis=1), data.std(axis=1, ddof=1) / math.sqrt(n)
    half = sps.t.ppf(0.975, n - 1) * se
    inside = np.mean((m - half >= -margin) & (m + half <= margin))
    assert 0.77 <= inside <= 0.86


def test_tost_power_is_the_decisions_rate_at_low_power_and_for_two_arms() -> None:
    # Found from outside: with the interval's half-width taken as fixed, 10 vs 10 seeds had
    # power 0.064 where the decision is taken 0.23 of the time; the arms' Welch df is about
    # 2 (N - 1), not N - 1.
    from scipy import stats as sps

    rng = np.random.default_rng(12)
    n, reps = 10, 20000
    x = rng.normal(0, 1, (reps, n))
    m, se = x.mean(1), x.std(1, ddof=1) / math.sqrt(n)
    half = sps.t.ppf(0.975, n - 1) * se
    one = np.mean((m - half >= -0.8) & (m + half <= 0.8))
    assert stats.tost_power(n, 0.8, 1.0) == pytest.approx(one, abs=0.015)
    a, b = rng.normal(0, 1, (reps, n)), rng.normal(0, 1, (reps, n))
    va, vb = a.var(1, ddof=1) / n, b.var(1, ddof=1) / n
    df = (va + vb) ** 2 / ((va ** 2 + vb ** 2) / (n - 1))
    half = sps.t.ppf(0.975, df) * np.sqrt(va + vb)
    d = a.mean(1) - b.mean(1)
    two = np.mean((d - half >= -1.1) & (d + half <= 1.1))
    assert stats.tost_power(n, 1.1, math.sqrt(2), df_ratio=2.0) == pytest.approx(two, abs=0.015)


def test_a_two_sided_p_values_monte_carlo_error_is_its_spread_over_reruns() -> None:
    # Found from outside: sqrt(p(1-p)/n) on the two-sided p understated its error (a 99 %
    # interval held 61-94 % of re-runs): p is twice a one-sided proportion.
    rng = np.random.default_rng(6)
    x, y = rng.normal(0.45, 1, 12), rng.normal(0, 1, 12)
    runs = [stats.permutation_test(x, y, permutations=2000, rng=np.random.default_rng(k))
            for k in range(300)]
    spread = float(np.std([r.p_value for r in runs], ddof=1))
    assert runs[0].mc_se == pytest.approx(spread, rel=0.2)


def test_pooled_sd_is_within_maps() -> None:
    cells = [np.array([1.0, 2.0, 3.0]), np.array([101.0, 102.0, 103.0])]
    sd, df = stats.pooled_sd(cells)
    assert sd == pytest.approx(1.0) and df == 4
    ci = stats.pooled_sd_interval(cells)
    assert ci.low < 1.0 < ci.high


# ------------------------------------------------------------------ studentised bootstrap

def _textbook_bootstrap_t(x: np.ndarray, resamples: int, seed: int) -> tuple[float, float]:
    """Return the bootstrap-t interval of a mean computed the textbook way, resample by resample."""
    rng = np.random.default_rng(seed)
    m, se = x.mean(), x.std(ddof=1) / np.sqrt(x.size)
    ts = []
    for _ in range(resamples):
        d = x[rng.integers(0, x.size, size=(1, x.size))][0]
        s = d.std(ddof=1) / np.sqrt(x.size)
        ts.append((d.mean() - m) / s if s > 0 else np.sign(d.mean() - m) * np.inf)
    q_lo, q_hi = np.quantile(np.nan_to_num(ts, nan=0.0), [0.025, 0.975])
    return m - q_hi * se, m - q_lo * se


def test_studentized_interval_matches_the_textbook_loop() -> None:
    x = np.random.default_rng(4).lognormal(0, 1, 12)
    ci = stats.studentized_interval([x], lambda c, axis=-1: np.mean(c, axis=axis),
                                    n_resamples=2000, rng=np.random.default_rng(9))
    assert (ci.low, ci.high) == pytest.approx(_textbook_bootstrap_t(x, 2000, 9), rel=1e-8)
    assert ci.method == "studentised bootstrap (bootstrap-t)" and ci.resamples == 2000


def test_studentized_interval_is_skewed_like_the_data() -> None:
    # Right-skewed runs: the interval reaches further above the mean than below it,
    # where the t-interval is symmetric and undercovers (docs/statistics.md).
    x = np.random.default_rng(5).lognormal(0, 1, 10)
    ci = stats.studentized_interval([x], lambda c, axis=-1: np.mean(c, axis=axis),
                                    rng=np.random.default_rng(0))
    assert ci.high - x.mean() > 1.3 * (x.mean() - ci.low)


def test_studentized_interval_stratifies_and_holds_deterministic_cells_fixed() -> None:
    rng = np.random.default_rng(6)
    a, b = rng.normal(0, 1, 8), rng.normal(5, 1, 8)

    def mean(*cells, axis=-1):
        return np.mean(np.concatenate(cells, axis=-1), axis=axis)

    ci = stats.studentized_interval([a, b], mean, rng=np.random.default_rng(1))
    assert ci.method.endswith("stratified") and ci.low < 2.5 < ci.high
    # A stratified resample never mixes maps: far narrower than pooling a and b would be.
    pooled = np.concatenate([a, b])
    assert ci.high - ci.low < 0.6 * 2 * 1.96 * pooled.std(ddof=1) / np.sqrt(pooled.size)
    fixed = stats.studentized_interval([a, b], mean, rng=np.random.default_rng(1),
                                       fixed=[False, True])
    # With b deterministic only a is resampled: the interval of mean(a)/2 + mean(b)/2.
    alone = stats.studentized_interval([a], mean, rng=np.random.default_rng(1))
    assert [fixed.low, fixed.high] == pytest.approx(
        [alone.low / 2 + b.mean() / 2, alone.high / 2 + b.mean() / 2], rel=1e-6)


def test_quantile_mc_range_brackets_the_quantile() -> None:
    draws = np.sort(np.random.default_rng(7).normal(size=10_000))
    lo, hi = stats.quantile_mc_range(draws, 0.975)
    assert lo < 1.96 < hi and hi - lo < 0.15


# ------------------------------------------------------------------ median interval

@pytest.mark.parametrize("n", [6, 10, 17, 30])
def test_median_interval_is_interpolated_to_the_level(n: int) -> None:
    from scipy import stats as sps

    x = np.random.default_rng(n).normal(size=n)
    ci = stats.median_interval(x)
    xs = np.sort(x)
    k = max(c for c in range(1, n // 2 + 1) if 1 - 2 * sps.binom.cdf(c - 1, n, 0.5) >= 0.95)
    # Between the exact interval at k (over-covers) and the one at k + 1 (under-covers).
    assert xs[k - 1] <= ci.low <= xs[k] and xs[n - k - 1] <= ci.high <= xs[n - k]
    assert "Hettmansperger" in ci.method


def test_median_interval_at_five_is_the_range_with_its_coverage() -> None:
    ci = stats.median_interval(np.array([3.0, 1.0, 2.0, 5.0, 4.0]))
    assert ci.as_list() == [1.0, 5.0] and "0.938" in ci.method


# ------------------------------------------------- unequal arms, unequal spreads (helper-41)

def _welch_t(x, y, axis=-1):
    from scipy.stats import ttest_ind

    return ttest_ind(x, y, equal_var=False, axis=axis).statistic


@pytest.mark.parametrize("alternative", ["two-sided", "greater", "less"])
def test_the_stratified_welch_test_of_one_stratum_is_scipys(alternative) -> None:
    from scipy.stats import ttest_1samp, ttest_ind

    rng = np.random.default_rng(21)
    x, y = rng.normal(0.3, 2.0, 7), rng.normal(0.0, 1.0, 19)
    ours = stats.stratified_welch_test([x], [y], alternative=alternative)
    ref = ttest_ind(x, y, equal_var=False, alternative=alternative)
    assert ours.p_value == pytest.approx(ref.pvalue, rel=1e-12)
    assert ours.statistic == pytest.approx(x.mean() - y.mean())
    # A deterministic side is a known value: the other side's one-sample t against it.
    fixed = stats.stratified_welch_test([x], [np.array([0.1])], alternative=alternative,
                                        fixed_y=True)
    assert fixed.p_value == pytest.approx(ttest_1samp(x, 0.1, alternative=alternative).pvalue,
                                          rel=1e-12)


def test_the_stratified_welch_test_without_variance_decides_by_the_shift() -> None:
    same = stats.stratified_welch_test([np.ones(3)], [np.ones(4)])
    apart = stats.stratified_welch_test([np.ones(3)], [np.zeros(4)])
    assert same.p_value == 1.0 and apart.p_value == 0.0 and math.isinf(apart.df)


def test_the_studentised_permutation_test_of_one_stratum_is_scipys() -> None:
    # The oracle: scipy's permutation test of Welch's t, exactly where both enumerate
    # every partition, within Monte-Carlo error where both sample them.
    from scipy.stats import permutation_test

    rng = np.random.default_rng(3)
    x, y = rng.normal(size=6), rng.normal(0.8, 2.0, size=5)
    ours = stats.stratified_permutation_test([x], [y], permutations=4000, studentise=True,
                                             rng=np.random.default_rng(9))
    res = permutation_test((x, y), _welch_t, vectorized=True, n_resamples=4000,
                           rng=np.random.default_rng(9))
    assert ours.exact and ours.studentised and ours.p_value == pytest.approx(res.pvalue)
    assert ours.statistic == pytest.approx(x.mean() - y.mean())
    x, y = rng.normal(size=12), rng.normal(0.5, size=11)
    ours = stats.stratified_permutation_test([x], [y], permutations=20_000, studentise=True,
                                             rng=np.random.default_rng(9))
    res = permutation_test((x, y), _welch_t, vectorized=True, n_resamples=20_000,
                           rng=np.random.default_rng(10))
    assert not ours.exact and abs(ours.p_value - res.pvalue) < 4 * ours.mc_se + 1e-3


def test_the_studentised_test_over_strata_matches_a_brute_enumeration() -> None:
    import itertools

    rng = np.random.default_rng(4)
    xs = [rng.normal(size=4), rng.normal(3, size=3) + 0.8]
    ys = [rng.normal(0, 2, size=3), rng.normal(3, size=4)]
    w = stats.stratum_weights(xs, ys)

    def t(pairs):
        d = sum(wi * (a.mean() - b.mean()) for wi, (a, b) in zip(w, pairs, strict=True))
        v = sum(wi ** 2 * (a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
                for wi, (a, b) in zip(w, pairs, strict=True))
        return d / math.sqrt(v)

    per = []
    for x, y in zip(xs, ys, strict=True):
        d = np.concatenate([x, y])
        per.append([(d[list(c)], np.delete(d, list(c)))
                    for c in itertools.combinations(range(d.size), x.size)])
    obs = t(list(zip(xs, ys, strict=True)))
    null = np.array([t(combo) for combo in itertools.product(*per)])
    brute = min(1.0, 2 * min(np.mean(null <= obs + 1e-9), np.mean(null >= obs - 1e-9)))
    res = stats.stratified_permutation_test(xs, ys, permutations=10_000, studentise=True,
                                            rng=np.random.default_rng(0))
    assert res.exact and res.p_value == pytest.approx(brute)


def test_a_stratum_arm_of_one_run_permutes_the_difference_itself() -> None:
    xs, ys = [np.array([1.0]), np.array([2.0, 2.5])], [np.array([0.0, 0.4]), np.array([1.0])]
    a = stats.stratified_permutation_test(xs, ys, studentise=True, rng=np.random.default_rng(0))
    b = stats.stratified_permutation_test(xs, ys, rng=np.random.default_rng(0))
    assert not a.studentised and a.p_value == b.p_value


def test_agresti_caffo_is_named_only_where_a_sampled_binary_cell_took_it() -> None:
    # Found from outside: a continuous method against a deterministic baseline whose known
    # values were 0 and 1 read "Agresti-Caffo variances"; none was used.
    def diff(*cells, axis=-1):
        return np.mean(cells[0], axis=axis) - np.mean(cells[1], axis=axis)

    method, base = np.linspace(0.2, 0.9, 10), np.array([1.0])
    plain = stats.delta_t_interval([method, base], diff, binary=[False, True],
                                   fixed=[False, True])
    assert "Agresti" not in plain.method
    rates = stats.delta_t_interval([np.r_[np.ones(7), np.zeros(3)], base], diff,
                                   binary=[True, True], fixed=[False, True])
    assert rates.method.endswith("Agresti-Caffo variances")


def test_a_sample_given_twice_is_resampled_once() -> None:
    # Found from outside: a median comparison's method cell, shared by two baselines, was
    # resampled apart for each, and the interval narrowed (coverage 90 % against 96.5 %).
    rng = np.random.default_rng(18)
    m, b1, b2 = rng.normal(0, 3, 15), rng.normal(0, 0.3, 15), rng.normal(0, 0.3, 15)

    def two(x, y, x2, z, axis=-1):
        return ((np.median(x, axis=axis) - np.median(y, axis=axis))
                + (np.median(x2, axis=axis) - np.median(z, axis=axis))) / 2

    shared = stats.bootstrap_ci([m, b1, m, b2], two, rng=np.random.default_rng(1))
    copied = stats.bootstrap_ci([m, b1, m.copy(), b2], two, rng=np.random.default_rng(1))
    assert shared.high - shared.low > 1.1 * (copied.high - copied.low)  # 1.0 before
