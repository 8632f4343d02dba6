"""Statistics over per-run samples: permutation tests, bootstrap intervals, effect sizes, power.

Small pure functions over 1-D arrays. Randomness always comes from an explicit
`np.random.Generator`; the global NumPy state is never touched. scipy, pingouin and
statsmodels are imported inside the functions that use them, because importing them costs
seconds and most `audit` commands never need them.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

__all__ = [
    "AGGREGATES",
    "EquivalenceResult",
    "GrowthFit",
    "Interval",
    "PermutationResult",
    "WelchResult",
    "adjust_pvalues",
    "aggregate",
    "bootstrap_ci",
    "cohens_h",
    "delta_t_interval",
    "effect_size",
    "fraction_interval",
    "growth_exponent",
    "hedges_g",
    "is_binary",
    "is_zero_variance",
    "mc_interval",
    "mc_standard_error",
    "mean_difference",
    "median_interval",
    "permutation_test",
    "pooled_sd",
    "pooled_sd_interval",
    "power",
    "proportion_interval",
    "quantile_mc_range",
    "sd_band_power",
    "seeds_for",
    "seeds_for_power",
    "seeds_for_tost",
    "stratified_permutation_test",
    "stratified_proportion_interval",
    "stratified_tost",
    "stratified_welch_test",
    "stratum_weights",
    "studentized_interval",
    "tost_power",
    "variance_df",
    "wilson_band_power",
]

AGGREGATES: dict[str, Callable[..., Any]] = {
    "mean": np.mean,
    "median": np.median,
    "min": np.min,
    "max": np.max,
    "sum": np.sum,
    # The run-to-run standard deviation (sample sd): what "± sd" in a table reports.
    "std": lambda x, axis=-1: np.std(x, axis=axis, ddof=1),
}
_ALTERNATIVES = ("two-sided", "greater", "less")
# Rows of permuted indices held at once: bounds memory at ~20 MB whatever the sample size.
_BATCH_ELEMENTS = 2_500_000


def _check_test_args(alternative: str, permutations: Any, rng: Any) -> None:
    """Refuse a permutation test's alternative, permutation count or generator if invalid."""
    if alternative not in _ALTERNATIVES:
        raise ValueError(f"'alternative' must be one of {_ALTERNATIVES} (got {alternative!r})")
    if int(permutations) != permutations or permutations < 1:
        raise ValueError(f"'permutations' must be a positive integer (got {permutations!r})")
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"'rng' must be a numpy.random.Generator (got {rng!r})")


def _as_1d(x: Any, name: str) -> np.ndarray:
    """Return `x` as a finite float64 vector, or raise naming the argument."""
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 1:
        raise ValueError(f"'{name}' must be one-dimensional (got shape {arr.shape})")
    if arr.size == 0:
        raise ValueError(f"'{name}' must not be empty (got {arr.size} values)")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"'{name}' must be finite (got {arr[~np.isfinite(arr)][:3]!r})")
    return arr


def aggregate(x: Any, how: str = "mean", axis: int = -1) -> Any:
    """Aggregate values along `axis` with `how` (mean, median, min, max or sum)."""
    try:
        fn = AGGREGATES[how]
    except KeyError:
        raise ValueError(f"'aggregate' must be one of {sorted(AGGREGATES)} (got {how!r})") from None
    return fn(x, axis=axis)


def mean_difference(x: np.ndarray, y: np.ndarray, axis: int = -1) -> np.ndarray:
    """Return mean(x) - mean(y) along `axis`; x: (..., n1), y: (..., n2)."""
    return np.mean(x, axis=axis) - np.mean(y, axis=axis)


def is_zero_variance(*samples: Any) -> bool:
    """Return whether every sample is constant (a deterministic solver's runs)."""
    return all(np.ptp(np.asarray(s, dtype=float)) == 0 for s in samples)


def is_binary(*samples: Any) -> bool:
    """Return whether every value is 0 or 1 (a success indicator)."""
    return all(np.isin(np.asarray(s, dtype=float), (0.0, 1.0)).all() for s in samples)


@dataclass(frozen=True)
class PermutationResult:
    """Outcome of a two-sample permutation test of the difference of means."""

    statistic: float  # mean(x) - mean(y)
    p_value: float
    permutations: int  # resamples drawn, or the number of distinct partitions if exact
    exact: bool  # True when every partition was enumerated (no Monte-Carlo error)
    alternative: str
    mid_p: bool = False  # True when ties with the observed statistic counted one half
    strata: int = 1  # strata permuted within
    studentised: bool = False  # True when the permuted statistic was D over its standard error

    @property
    def mc_se(self) -> float:
        """Return the Monte-Carlo standard error of the p-value (0 for an exact test)."""
        if self.exact:
            return 0.0
        if self.alternative == "two-sided":
            # p = 2 min(p_less, p_greater): twice a one-sided proportion, so twice its error;
            # sqrt(p(1-p)/n) on p itself understated it (a 99 % interval held 61-94 %, found
            # from outside).
            return 2.0 * mc_standard_error(self.p_value / 2, self.permutations)
        return mc_standard_error(self.p_value, self.permutations)

    def mc_interval(self, level: float = 0.99) -> tuple[float, float]:
        """Return the Monte-Carlo interval of the p-value at `level`."""
        if self.exact:
            return (self.p_value, self.p_value)
        return mc_interval(self.p_value, self.permutations, level, se=self.mc_se)


def permutation_test(
    x: Any,
    y: Any,
    *,
    alternative: str = "two-sided",
    permutations: int = 20_000,
    rng: np.random.Generator,
    method: str = "fast",
) -> PermutationResult:
    """Test mean(x) - mean(y) by permutation; x: (n1,), y: (n2,), each n >= 2.

    `method="fast"` gives exactly scipy's p-value for the same generator state
    (`method="scipy"` calls `scipy.stats.permutation_test` itself): the same permutations
    are drawn with one `Generator.permuted` call per batch instead of one
    `Generator.permutation` call per resample, and the statistic is computed the same way.
    """
    xa, ya = _as_1d(x, "x"), _as_1d(y, "y")
    if xa.size < 2 or ya.size < 2:
        raise ValueError(f"'x' and 'y' must hold two or more values (got {xa.size} and {ya.size})")
    _check_test_args(alternative, permutations, rng)
    n_max = math.comb(xa.size + ya.size, xa.size)
    if method == "scipy" or permutations >= n_max:
        # Few enough partitions to enumerate: scipy's exact test is cheap and exact.
        return _permutation_scipy(xa, ya, alternative, int(permutations), rng)
    if method != "fast":
        raise ValueError(f"'method' must be 'fast' or 'scipy' (got {method!r})")
    return _permutation_fast(xa, ya, alternative, int(permutations), rng)


def _permutation_scipy(
    x: np.ndarray, y: np.ndarray, alternative: str, permutations: int, rng: np.random.Generator
) -> PermutationResult:
    """Run scipy.stats.permutation_test on the difference of means."""
    from scipy import stats

    res = stats.permutation_test(
        (x, y), mean_difference, permutation_type="independent", vectorized=True,
        n_resamples=permutations, alternative=alternative, rng=rng,
    )
    n_max = math.comb(x.size + y.size, x.size)
    exact = permutations >= n_max
    return PermutationResult(
        float(res.statistic), float(res.pvalue), n_max if exact else permutations, exact,
        alternative,
    )


def _permutation_fast(
    x: np.ndarray, y: np.ndarray, alternative: str, permutations: int, rng: np.random.Generator
) -> PermutationResult:
    """Count permuted statistics as scipy does, drawing the same permutations in batches."""
    data = np.concatenate([x, y])
    n, n1 = data.size, x.size
    observed = float(mean_difference(x, y))
    # scipy's tolerance for numerically distinct but theoretically equal statistics.
    gamma = abs(np.finfo(float).eps * 100 * observed)
    n_less = n_greater = 0
    rows = max(1, _BATCH_ELEMENTS // n)
    done = 0
    while done < permutations:
        b = min(rows, permutations - done)
        idx = np.tile(np.arange(n), (b, 1))
        # Row by row this consumes the stream exactly as b calls of rng.permutation(n).
        rng.permuted(idx, axis=1, out=idx)
        d = data[idx]
        null = np.mean(d[:, :n1], axis=-1) - np.mean(d[:, n1:], axis=-1)
        n_less += int(np.count_nonzero(null <= observed + gamma))
        n_greater += int(np.count_nonzero(null >= observed - gamma))
        done += b
    p_less = (n_less + 1) / (permutations + 1)
    p_greater = (n_greater + 1) / (permutations + 1)
    p = {"less": p_less, "greater": p_greater, "two-sided": 2 * min(p_less, p_greater)}[alternative]
    return PermutationResult(observed, float(min(max(p, 0.0), 1.0)), permutations, False,
                             alternative)


def mc_standard_error(p: float, n: int) -> float:
    """Return the Monte-Carlo standard error sqrt(p(1-p)/n) of a p-value from n resamples."""
    if n <= 0:
        raise ValueError(f"'n' must be positive (got {n!r})")
    p = min(max(float(p), 0.0), 1.0)
    return math.sqrt(p * (1.0 - p) / n)


def mc_interval(p: float, n: int, level: float = 0.99, *,
                se: float | None = None) -> tuple[float, float]:
    """Return the normal-approximation interval p ± z·se of a Monte-Carlo p-value, clipped.

    `se` defaults to `mc_standard_error(p, n)`, a proportion's.
    """
    if not 0 < level < 1:
        raise ValueError(f"'level' must be in (0, 1) (got {level!r})")
    from statistics import NormalDist

    z = NormalDist().inv_cdf(0.5 + level / 2)
    se = mc_standard_error(p, n) if se is None else se
    return (max(0.0, p - z * se), min(1.0, p + z * se))


def quantile_mc_range(sorted_draws: np.ndarray, q: float, *, level: float = 0.99
                      ) -> tuple[float, float]:
    """Return the Monte-Carlo interval of the q-quantile of B sorted resampled draws.

    Distribution-free: the count of draws below the true quantile is Binomial(B, q), so
    the order statistics at B·q ± z·sqrt(B q (1 - q)) bracket it at `level`.
    """
    from statistics import NormalDist

    b = sorted_draws.size
    z = NormalDist().inv_cdf(0.5 + level / 2)
    spread = z * math.sqrt(b * q * (1 - q))
    lo = int(min(b - 1, max(0, math.floor(b * q - spread))))
    hi = int(min(b - 1, max(0, math.ceil(b * q + spread))))
    return float(sorted_draws[lo]), float(sorted_draws[hi])


def _mc_of(draws: np.ndarray, endpoints: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    """Return the Monte-Carlo range of each endpoint, located as a quantile of the draws."""
    d = np.sort(draws[np.isfinite(draws)])
    if d.size < 2:
        return ((math.nan, math.nan), (math.nan, math.nan))
    out = []
    for e in endpoints:
        q = min(max(float(np.searchsorted(d, e)) / d.size, 1.0 / d.size), 1 - 1.0 / d.size)
        out.append(quantile_mc_range(d, q))
    return tuple(out)


def bootstrap_ci(
    samples: Sequence[Any],
    statistic: Callable[..., Any],
    *,
    level: float = 0.95,
    n_resamples: int = 9999,
    rng: np.random.Generator,
) -> Interval:
    """Return a bootstrap CI of `statistic(*samples, axis=-1)`; each sample (n_i,).

    BCa for one varying sample, the percentile interval for several; samples are
    resampled independently (strata). A statistic of constant samples is returned exactly
    as (value, value), never as a NaN interval; constant samples among varying ones are
    held fixed, which is what resampling them would do anyway. A sample given twice (the
    same array object: a method shared by two baselines) is one sample, resampled once:
    drawn apart, its copies averaged each other's noise away and a median comparison with
    two baselines covered 90 % (found from outside). The interval carries the Monte-Carlo
    range of each endpoint (`Interval.mc`).
    """
    arrays = [_as_1d(s, f"samples[{i}]") for i, s in enumerate(samples)]
    if not arrays:
        raise ValueError("'samples' must hold at least one sample (got [])")
    if not 0 < level < 1:
        raise ValueError(f"'level' must be in (0, 1) (got {level!r})")
    value = float(statistic(*arrays, axis=-1))
    first: dict[int, int] = {}
    owner = [first.setdefault(id(s), i) for i, s in enumerate(samples)]
    varying = [i for i, a in enumerate(arrays)
               if owner[i] == i and a.size > 1 and np.ptp(a) > 0]
    if not varying:
        return Interval(value, value, "constant sample (zero spread)")
    from scipy import stats

    def stat(*resampled: np.ndarray, axis: int = -1) -> np.ndarray:
        full: list[np.ndarray] = list(arrays)
        for i, r in zip(varying, resampled, strict=True):
            full[i] = r
        for j, o in enumerate(owner):
            if o != j:
                full[j] = full[o]
        return statistic(*full, axis=axis)

    methods = ["BCa", "percentile"] if len(varying) == 1 else ["percentile"]
    for method in methods:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            res = stats.bootstrap(
                tuple(arrays[i] for i in varying), stat, vectorized=True, paired=False,
                confidence_level=level, n_resamples=n_resamples, method=method, rng=rng,
                batch=max(1, _BATCH_ELEMENTS // sum(arrays[i].size for i in varying)),
            )
        lo, hi = float(res.confidence_interval.low), float(res.confidence_interval.high)
        if math.isfinite(lo) and math.isfinite(hi):
            # BCa can land an endpoint a hair beyond the estimate on near-degenerate data.
            lo, hi = min(lo, value), max(hi, value)
            name = "bootstrap BCa" if method == "BCa" else "bootstrap percentile"
            if len(arrays) > 1:
                name += ", stratified"
            return Interval(lo, hi, name, resamples=n_resamples,
                            mc=_mc_of(np.asarray(res.bootstrap_distribution), (lo, hi)))
    return Interval(math.nan, math.nan, "bootstrap (undefined on these data)")


def studentized_interval(
    cells: Sequence[np.ndarray],
    statistic: Callable[..., Any],
    *,
    level: float = 0.95,
    n_resamples: int = 9999,
    rng: np.random.Generator,
    fixed: Sequence[bool] | None = None,
) -> Interval:
    """Return the stratified studentised-bootstrap (bootstrap-t) interval of a mean.

    `statistic` must be linear in the cell means (the mean or sum of concatenated cells).
    Each stochastic cell is resampled on its own; t* = (θ* - θ) / se*, with se the
    delta-method standard error of `delta_t_interval`, and the interval is
    [θ - t*₉₇.₅ se, θ - t*₂.₅ se]. Unlike the t-interval it does not assume normal runs,
    so it follows skewed data (second-order accurate; docs/statistics.md has its coverage).
    """
    cells = [_as_1d(c, f"cells[{i}]") for i, c in enumerate(cells)]
    estimate = float(statistic(*cells, axis=-1))
    terms = _gradient_terms(cells, statistic, fixed, binary=False)
    if terms is None:
        return Interval(math.nan, math.nan, "bootstrap-t (a single stochastic run has no "
                        "variance)")
    var = sum(g * g * v / c.size for c, g, v in terms)
    if not math.isfinite(estimate):
        return Interval(math.nan, math.nan, "bootstrap-t")
    if var == 0:
        return Interval(estimate, estimate, "constant sample (zero spread)")
    se = math.sqrt(var)
    t = np.empty(n_resamples)
    rows = max(1, _BATCH_ELEMENTS // sum(c.size for c, _, _ in terms))
    for start in range(0, n_resamples, rows):
        b = min(rows, n_resamples - start)
        shift = np.zeros(b)
        var_b = np.zeros(b)
        for c, g, _ in terms:
            draw = c[rng.integers(0, c.size, size=(b, c.size))]
            shift += g * (draw.mean(axis=1) - c.mean())
            var_b += g * g * draw.var(axis=1, ddof=1) / c.size
        se_b = np.sqrt(var_b)
        with np.errstate(divide="ignore", invalid="ignore"):
            # A resample of one repeated value has no spread: its t is ±inf (or 0).
            t[start:start + b] = np.where(se_b > 0, shift / np.where(se_b > 0, se_b, 1.0),
                                          np.sign(shift) * np.inf)
    t = np.nan_to_num(t, nan=0.0)
    alpha = (1 - level) / 2
    t_sorted = np.sort(t)
    q_lo, q_hi = np.quantile(t_sorted, [alpha, 1 - alpha])
    lo, hi = estimate - q_hi * se, estimate - q_lo * se
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return Interval(math.nan, math.nan, "bootstrap-t (too few distinct resamples)")
    # The low endpoint comes from t*'s upper quantile and the high one from its lower.
    mc = tuple((estimate - b * se, estimate - a * se)
               for a, b in (quantile_mc_range(t_sorted, 1 - alpha),
                            quantile_mc_range(t_sorted, alpha)))
    name = "studentised bootstrap (bootstrap-t)"
    if len(terms) > 1:
        name += ", stratified"
    # The degrees of freedom of its standard error (Welch–Satterthwaite, as the t-interval's):
    # the p of an edge and the power read the spread off the interval with the t quantile of
    # these, where the normal's overstated the spread at 10 runs (power 0.33 where 50 % of
    # such claims were reproduced) and understated a far tail's p (found from outside).
    df = var ** 2 / sum((g * g * v / c.size) ** 2 / (c.size - 1) for c, g, v in terms)
    return Interval(lo, hi, name, df, resamples=n_resamples, mc=mc)


def hedges_g(x: Any, y: Any) -> float:
    """Return Hedges' g of x versus y (pingouin); ±inf when both samples are constant."""
    xa, ya = _as_1d(x, "x"), _as_1d(y, "y")
    diff = float(np.mean(xa) - np.mean(ya))
    if is_zero_variance(xa, ya) or xa.size < 2 or ya.size < 2:
        return 0.0 if diff == 0 else math.copysign(math.inf, diff)
    import pingouin

    return float(pingouin.compute_effsize(xa, ya, paired=False, eftype="hedges"))


def cohens_h(p1: float, p2: float) -> float:
    """Return Cohen's h between two proportions (statsmodels' proportion_effectsize)."""
    for name, p in (("p1", p1), ("p2", p2)):
        if not 0 <= p <= 1:
            raise ValueError(f"'{name}' must be a proportion in [0, 1] (got {p!r})")
    from statsmodels.stats.proportion import proportion_effectsize

    return float(proportion_effectsize(p1, p2))


def effect_size(x: Any, y: Any) -> tuple[str, float]:
    """Return (name, value): Cohen's h for success indicators, else Hedges' g."""
    if is_binary(x, y):
        return ("cohens_h", cohens_h(float(np.mean(x)), float(np.mean(y))))
    return ("hedges_g", hedges_g(x, y))


def _power_engine(proportions: bool, one_sample: bool = False) -> Any:
    """Return the statsmodels power class suited to the effect size and the design."""
    # statsmodels imports its warning classes on the first failed solve, and that import sets
    # "always" filters ahead of every other: imported here, before a caller's "ignore".
    import statsmodels.tools.sm_exceptions  # noqa: F401

    if one_sample:
        from statsmodels.stats.power import TTestPower

        return TTestPower()
    if proportions:
        from statsmodels.stats.power import NormalIndPower

        return NormalIndPower()
    from statsmodels.stats.power import TTestIndPower

    return TTestIndPower()


def power(
    effect: float,
    n1: int,
    n2: int | None = None,
    *,
    alpha: float = 0.05,
    proportions: bool = False,
    alternative: str = "two-sided",
    one_sample: bool = False,
) -> float:
    """Return the power of a two-sample test to detect `effect` with n1 and n2 runs.

    `one_sample`: the test of n1 runs against known values (a deterministic side), the
    one-sample t-test's power; n2 is not read.
    """
    if n1 < 2:
        raise ValueError(f"'n1' must be at least 2 (got {n1!r})")
    n2 = n1 if n2 is None else n2
    effect = abs(float(effect))
    if math.isinf(effect):
        return 1.0
    if effect == 0:
        return float(alpha)
    alt = {"two-sided": "two-sided", "greater": "larger", "less": "larger"}[alternative]
    # Imported before the filter: statsmodels' first import puts "always" filters for its
    # warnings ahead of any already set, which would beat the "ignore" below.
    engine = _power_engine(proportions, one_sample)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if one_sample:
            value = engine.power(effect_size=effect, nobs=n1, alpha=alpha, alternative=alt)
        else:
            value = engine.power(
                effect_size=effect, nobs1=n1, alpha=alpha, ratio=n2 / n1, alternative=alt
            )
    return float(min(max(value, 0.0), 1.0))


def seeds_for_power(
    effect: float,
    *,
    alpha: float = 0.05,
    target: float = 0.8,
    proportions: bool = False,
    alternative: str = "two-sided",
    limit: int = 1_000_000,
    one_sample: bool = False,
) -> int | None:
    """Return the runs per condition for `target` power, or None if no count reaches it.

    `one_sample`: the runs of the one sampled side against known values.
    """
    effect = abs(float(effect))
    if math.isinf(effect):
        return 2
    if effect == 0 or not math.isfinite(effect):
        return None
    alt = {"two-sided": "two-sided", "greater": "larger", "less": "larger"}[alternative]
    # Imported before the filter, as in `power`.
    engine = _power_engine(proportions, one_sample)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if one_sample:
                n = engine.solve_power(effect_size=effect, power=target, alpha=alpha,
                                       alternative=alt)
            else:
                n = engine.solve_power(
                    effect_size=effect, power=target, alpha=alpha, ratio=1.0,
                    alternative=alt
                )
    except Exception:  # statsmodels' root finder gives up on extreme inputs
        return None
    n = float(np.atleast_1d(n)[0])
    if not math.isfinite(n) and power(effect, 2, alpha=alpha, proportions=proportions,
                                      alternative=alternative,
                                      one_sample=one_sample) >= target:
        return 2  # the root finder gives up on huge effects that two runs already detect
    if not math.isfinite(n) or n > limit:
        return None
    return max(2, math.ceil(n - 1e-9))


class GrowthFit(NamedTuple):
    """A power law cost ≈ exp(intercept) · size**exponent fitted on log-log axes."""

    exponent: float
    ci: tuple[float, float]  # t-interval of the exponent; (nan, nan) from two points
    intercept: float  # of log(cost) on log(size)
    n: int  # points fitted


def growth_exponent(sizes: Any, costs: Any, *, level: float = 0.95) -> GrowthFit:
    """Fit log(costs) on log(sizes) by least squares; sizes, costs (n,), both positive.

    The exponent is the slope; its interval is the t-interval of the slope on n - 2
    degrees of freedom (scipy.stats.linregress), so it measures how far the points depart
    from one straight line, and is (nan, nan) from two points. Several points may share a
    size (maps, seeds); nothing is averaged here: pass per-size means to fit those.
    """
    x, y = _as_1d(sizes, "sizes"), _as_1d(costs, "costs")
    if x.shape != y.shape:
        raise ValueError(f"'costs' must have the shape of 'sizes' {x.shape} (got {y.shape})")
    if np.any(x <= 0) or np.any(y <= 0):
        raise ValueError(f"'sizes' and 'costs' must be positive (got {x.min()!r}, {y.min()!r})")
    if np.unique(x).size < 2:
        raise ValueError(f"'sizes' must hold at least two distinct sizes (got {np.unique(x)!r})")
    if not 0 < level < 1:
        raise ValueError(f"'level' must be in (0, 1) (got {level!r})")
    from scipy import stats as sps

    lx, ly = np.log(x), np.log(y)
    fit = sps.linregress(lx, ly)
    slope, intercept = float(fit.slope), float(fit.intercept)
    dof = x.size - 2
    if dof < 1:
        ci = (math.nan, math.nan)
    else:
        half = float(sps.t.ppf(0.5 + level / 2, dof)) * float(fit.stderr)
        ci = (slope - half, slope + half)
    return GrowthFit(slope, ci, intercept, int(x.size))


def adjust_pvalues(p_values: Sequence[float], method: str = "holm") -> list[float]:
    """Return p-values adjusted across tests by Holm or Benjamini–Hochberg; p: (k,)."""
    names = {"holm": "holm", "bh": "fdr_bh", "fdr_bh": "fdr_bh"}
    if method not in names:
        raise ValueError(f"'method' must be one of {sorted(names)} (got {method!r})")
    p = np.asarray(p_values, dtype=float)
    if p.size == 0:
        return []
    if p.ndim != 1 or np.any((p < 0) | (p > 1)) or not np.all(np.isfinite(p)):
        raise ValueError(f"'p_values' must be a vector of values in [0, 1] (got {p_values!r})")
    # statsmodels' multipletests step for step (the same sort, products and running
    # extrema, so the same floats; tested): importing it costs over a second, and this
    # cross-claim step runs on every verification, even when every claim comes from cache.
    order = np.argsort(p)
    ranked = np.take(p, order)
    n = len(ranked)
    if names[method] == "holm":
        adjusted = np.maximum.accumulate(ranked * np.arange(n, 0, -1))
    else:
        adjusted = np.minimum.accumulate((ranked / (np.arange(1, n + 1) / float(n)))[::-1])[::-1]
    adjusted[adjusted > 1] = 1
    out = np.empty_like(adjusted)
    out[order] = adjusted
    return [float(v) for v in out]


# --------------------------------------------------------------------------- stratified tests

def _strata(samples: Sequence[Any], name: str) -> list[np.ndarray]:
    """Return per-stratum samples as finite float vectors, or raise naming the argument."""
    out = [_as_1d(s, f"{name}[{i}]") for i, s in enumerate(samples)]
    if not out:
        raise ValueError(f"'{name}' must hold at least one stratum (got [])")
    return out


def stratum_weights(xs: Sequence[np.ndarray], ys: Sequence[np.ndarray]) -> np.ndarray:
    """Return the weights n1*n2/(n1+n2) of per-stratum differences, normalised; (k,).

    These are the inverse-variance weights of a common shift under equal variances (the
    weights of the van Elteren and Cochran–Mantel–Haenszel statistics).
    """
    w = np.array([x.size * y.size / (x.size + y.size) for x, y in zip(xs, ys, strict=True)])
    return w / w.sum()


def stratified_permutation_test(
    xs: Sequence[Any],
    ys: Sequence[Any],
    *,
    alternative: str = "two-sided",
    permutations: int = 20_000,
    rng: np.random.Generator,
    mid_p: bool = False,
    studentise: bool = False,
) -> PermutationResult:
    """Test a common shift of x over y, permuting within each stratum; xs[s]: (n1_s,).

    The statistic is the weighted sum D of per-stratum mean differences (`stratum_weights`);
    `studentise=True` permutes D over its Welch standard error instead, T = D / sqrt(sum_s
    w_s^2 (s2_x/n_x + s2_y/n_y)), recomputed on every resample (the studentised permutation
    test, Janssen 1997; Chung & Romano 2013): exact where the runs are exchangeable, as D's
    test is, and valid in large samples where only the means are equal, which D's test is
    not when a stratum's arms differ in size (4 seeds at sd 3 against 30 at sd 1, equal
    means: D's test rejected 31 % at alpha 0.05; T's 11 %). `statistic` is D either way.
    Each resample permutes every stratum's pooled values independently (one
    `Generator.permuted` over a (batch, n_s) array per stratum). With one stratum this is
    `permutation_test` (the same statistic up to its weight 1, the same p). With
    `mid_p=True` a resample equal to the observed statistic counts one half, which removes
    the conservatism of a test on discrete data (ties); the result says so in `mid_p`.
    Every partition is enumerated when there are no more of them than `permutations`.
    """
    xa, ya = _strata(xs, "xs"), _strata(ys, "ys")
    if len(xa) != len(ya):
        raise ValueError(f"'ys' must have one stratum per stratum of 'xs' (got {len(ya)} "
                         f"for {len(xa)})")
    _check_test_args(alternative, permutations, rng)
    if sum(x.size for x in xa) < 2 or sum(y.size for y in ya) < 2:
        raise ValueError("'xs' and 'ys' must hold two or more values each")
    if studentise and all(x.size >= 2 and y.size >= 2 for x, y in zip(xa, ya, strict=True)):
        # (A stratum's arm with one run has no variance to studentise by: D is permuted.)
        return _studentised_test(xa, ya, alternative, int(permutations), rng, mid_p)
    if len(xa) == 1 and not mid_p:
        res = permutation_test(xa[0], ya[0], alternative=alternative,
                               permutations=permutations, rng=rng)
        return res
    w = stratum_weights(xa, ya)
    observed = float(sum(wi * (x.mean() - y.mean()) for wi, x, y in zip(w, xa, ya, strict=True)))
    n_max = math.prod(math.comb(x.size + y.size, x.size) for x, y in zip(xa, ya, strict=True))
    gamma = abs(np.finfo(float).eps * 100 * observed) + 1e-12 * max(
        1.0, max(float(np.max(np.abs(np.concatenate([x, y])))) for x, y in zip(xa, ya,
                                                                             strict=True)))
    if n_max <= permutations:
        null = _enumerate_null(xa, ya, w)
        total, exact, plus = null.size, True, 0
    else:
        null_parts = []
        for batch in _permuted(xa, ya, permutations, rng):
            stat = np.zeros(batch[0].shape[0])
            for wi, x, d in zip(w, xa, batch, strict=True):
                stat += wi * (d[:, :x.size].mean(axis=1) - d[:, x.size:].mean(axis=1))
            null_parts.append(stat)
        null = np.concatenate(null_parts)
        total, exact, plus = permutations, False, 1  # the observed arrangement counts once
    p = _tail_p(null, observed, gamma, total, plus, mid_p, alternative)
    return PermutationResult(observed, p, n_max if exact else total, exact, alternative,
                             mid_p=mid_p, strata=len(xa))


def _permuted(xa: list[np.ndarray], ya: list[np.ndarray], permutations: int,
              rng: np.random.Generator) -> Iterator[list[np.ndarray]]:
    """Yield batches of within-stratum permutations: per stratum a (batch, n_s) array.

    One `Generator.permuted` call per stratum and batch, strata in order, so a statistic
    computed from the batches sees the same draws whatever it computes.
    """
    rows = max(1, _BATCH_ELEMENTS // sum(x.size + y.size for x, y in zip(xa, ya, strict=True)))
    done = 0
    while done < permutations:
        b = min(rows, permutations - done)
        batch = []
        for x, y in zip(xa, ya, strict=True):
            d = np.tile(np.concatenate([x, y]), (b, 1))
            rng.permuted(d, axis=1, out=d)
            batch.append(d)
        yield batch
        done += b


def _tail_p(null: np.ndarray, observed: float, gamma: float, total: int, plus: int,
            mid_p: bool, alternative: str) -> float:
    """Return the permutation p of `observed` among `null`, ties within `gamma` as ties.

    `plus` is 1 where the null was sampled (the observed arrangement counts once), 0 where
    it was enumerated; with `mid_p` a tie counts one half.
    """
    with np.errstate(invalid="ignore"):  # +-inf of a studentised statistic compares fine
        less = np.count_nonzero(null < observed - gamma)
        greater = np.count_nonzero(null > observed + gamma)
    equal = null.size - less - greater
    tie = 0.5 if mid_p else 1.0
    p_less = (less + tie * (equal + plus)) / (total + plus)
    p_greater = (greater + tie * (equal + plus)) / (total + plus)
    p = {"less": p_less, "greater": p_greater, "two-sided": 2 * min(p_less, p_greater)}[alternative]
    return float(min(max(p, 0.0), 1.0))


def _enumerate_null(xs: list[np.ndarray], ys: list[np.ndarray], w: np.ndarray) -> np.ndarray:
    """Return the statistic of every within-stratum partition (their product); (prod C,)."""
    from itertools import combinations

    per_stratum = []
    for wi, x, y in zip(w, xs, ys, strict=True):
        data = np.concatenate([x, y])
        n, n1 = data.size, x.size
        total = data.sum()
        sums = np.array([data[list(c)].sum() for c in combinations(range(n), n1)])
        per_stratum.append(wi * (sums / n1 - (total - sums) / (n - n1)))
    null = per_stratum[0]
    for part in per_stratum[1:]:
        null = (null[:, None] + part[None, :]).ravel()
    return null


def _studentised_test(
    xa: list[np.ndarray], ya: list[np.ndarray], alternative: str, permutations: int,
    rng: np.random.Generator, mid_p: bool,
) -> PermutationResult:
    """Run `stratified_permutation_test(..., studentise=True)`: strata of 2+ runs per arm."""
    w = stratum_weights(xa, ya)
    effect = float(sum(wi * (x.mean() - y.mean()) for wi, x, y in zip(w, xa, ya, strict=True)))
    pieces = [_arm_moments(np.concatenate([x, y])[None, :], x.size) for x, y in zip(xa, ya,
                                                                                   strict=True)]
    observed = float(_statistic(pieces, w)[0])
    n_max = math.prod(math.comb(x.size + y.size, x.size) for x, y in zip(xa, ya, strict=True))
    if n_max <= permutations:
        null = _enumerate_studentised(xa, ya, w)
        total, exact, plus = null.size, True, 0
    else:
        null = np.concatenate([
            _statistic([_arm_moments(d, x.size) for x, d in zip(xa, batch, strict=True)], w)
            for batch in _permuted(xa, ya, permutations, rng)])
        total, exact, plus = permutations, False, 1  # the observed arrangement counts once
    # A tolerance for numerically distinct but theoretically equal statistics (scipy's).
    gamma = (abs(np.finfo(float).eps * 100 * observed) if math.isfinite(observed) else 0.0) \
        + 1e-12
    p = _tail_p(null, observed, gamma, total, plus, mid_p, alternative)
    return PermutationResult(effect, p, n_max if exact else total, exact, alternative,
                             mid_p=mid_p, strata=len(xa), studentised=True)


def _arm_moments(d: np.ndarray, n1: int) -> tuple[np.ndarray, ...]:
    """Return (mean_x, mean_y, var_x / n_x, var_y / n_y) of each row's split at n1; d: (b, n)."""
    n2 = d.shape[1] - n1
    x, y = d[:, :n1], d[:, n1:]
    mx, my = x.mean(axis=1), y.mean(axis=1)
    vx = ((x - mx[:, None]) ** 2).sum(axis=1) / (n1 - 1) / n1
    vy = ((y - my[:, None]) ** 2).sum(axis=1) / (n2 - 1) / n2
    return mx, my, vx, vy


def _statistic(parts: Sequence[tuple[np.ndarray, ...]], w: np.ndarray) -> np.ndarray:
    """Return D over its Welch standard error from each stratum's arm moments; (b,).

    A resample whose arms are constant in every stratum has no spread: its T is +-inf by
    the sign of D (0 where D is 0), so a perfectly separated arrangement is the most extreme.
    """
    diff = sum(wi * (mx - my) for wi, (mx, my, _, _) in zip(w, parts, strict=True))
    var = sum(wi * wi * (vx + vy) for wi, (_, _, vx, vy) in zip(w, parts, strict=True))
    with np.errstate(divide="ignore", invalid="ignore"):
        t = diff / np.sqrt(var)
    return np.where(var > 0, t, np.where(diff != 0, np.copysign(np.inf, diff), 0.0))


def _enumerate_studentised(xs: list[np.ndarray], ys: list[np.ndarray], w: np.ndarray
                           ) -> np.ndarray:
    """Return the statistic of every within-stratum partition (their product); (prod C,)."""
    from itertools import combinations

    per_stratum = []
    for x, y in zip(xs, ys, strict=True):
        data = np.concatenate([x, y])
        n, n1 = data.size, x.size
        chosen = np.array(list(combinations(range(n), n1)), dtype=np.intp)  # (C, n1)
        rest = np.ones((chosen.shape[0], n), dtype=bool)
        rest[np.arange(chosen.shape[0])[:, None], chosen] = False
        order = np.concatenate([chosen, np.nonzero(rest)[1].reshape(-1, n - n1)], axis=1)
        per_stratum.append(_arm_moments(data[order], n1))
    # Every combination of the strata's partitions: broadcast each stratum's moments along
    # its own axis, then flatten.
    k = len(per_stratum)
    grids = []
    for h, moments in enumerate(per_stratum):
        shape = [1] * k
        shape[h] = -1
        grids.append(tuple(m.reshape(shape) for m in moments))
    full = [tuple(np.broadcast_to(m, [p[0].size for p in per_stratum]).ravel() for m in g)
            for g in grids]
    return _statistic(full, w)


# --------------------------------------------------------------------------- intervals

@dataclass(frozen=True)
class Interval:
    """A confidence interval with the method that made it (shown in the evidence)."""

    low: float
    high: float
    method: str
    df: float | None = None  # degrees of freedom of a t-based interval
    resamples: int | None = None  # bootstrap resamples behind a resampled interval
    # Monte-Carlo range (99 %) of each endpoint of a resampled interval: ((lo, hi), (lo, hi)).
    mc: tuple[tuple[float, float], ...] | None = None

    def as_list(self) -> list[float]:
        """Return [low, high]."""
        return [self.low, self.high]

    def mc_error(self) -> float | None:
        """Return the largest Monte-Carlo half-range of an endpoint (None: not resampled)."""
        if self.mc is None:
            return None
        return max((b - a) / 2 for a, b in self.mc)

    def unsettled(self, edges: Sequence[float]) -> bool:
        """Return whether a band edge lies in an endpoint's Monte-Carlo range.

        There, another resampling could move the endpoint across the edge and flip the
        decision: the caller raises the resamples.
        """
        if self.mc is None:
            return False
        return any(a <= e <= b for a, b in self.mc for e in edges if math.isfinite(e))


def proportion_interval(successes: int, n: int, *, level: float = 0.95,
                        method: str = "wilson") -> Interval:
    """Return the Wilson (or Clopper–Pearson: method="beta") interval of successes/n."""
    if n < 1 or not 0 <= successes <= n:
        raise ValueError(f"'successes' must be in [0, n] with n >= 1 (got {successes}/{n})")
    from statsmodels.stats.proportion import proportion_confint

    lo, hi = proportion_confint(int(successes), int(n), alpha=1 - level, method=method)
    name = {"wilson": "Wilson", "beta": "Clopper-Pearson"}.get(method, method)
    return Interval(*_holding(lo, hi, successes / n), name)


def _holding(lo: Any, hi: Any, p: Any) -> tuple[Any, Any]:
    """Return a rate's interval (or arrays of them) inside [0, 1] and holding the rate itself.

    statsmodels' Wilson gives 20/20 an upper end of 0.9999999999999999, below the rate.
    """
    low, high = np.clip(np.minimum(lo, p), 0.0, 1.0), np.clip(np.maximum(hi, p), 0.0, 1.0)
    return (float(low), float(high)) if np.ndim(low) == 0 else (low, high)


def stratified_proportion_interval(cells: Sequence[np.ndarray], *, level: float = 0.95
                                   ) -> Interval:
    """Return the Wilson interval of a success rate pooled over strata, at its effective n.

    The pooled count's binomial variance overstates the rate's when the strata (maps)
    differ, so plain Wilson over-covers (97-98 % over maps whose rates are uniform on
    [0.05, 0.95]). The design effect, the stratified variance sum w_h^2 p_h(1-p_h)/n_h
    (w_h = n_h/N) over the binomial p(1-p)/N, both with Agresti–Caffo proportions (one
    success and one failure added per stratum, so an all-success stratum is not a zero
    variance), gives the effective sample size N/deff at which Wilson is taken (the
    design-effect Wilson interval of survey sampling: Korn & Graubard 1998, Dean & Pagano
    2015). Strata with equal counts give deff = 1: plain Wilson; one stratum is plain Wilson.
    """
    counts = np.array([float(np.sum(c)) for c in cells])
    sizes = np.array([float(np.size(c)) for c in cells])
    n, x = float(sizes.sum()), float(counts.sum())
    if len(cells) == 1:
        return proportion_interval(round(x), round(n), level=level)
    tilde = (counts + 1.0) / (sizes + 2.0)
    w, rate, overall = _map_weights(sizes), x / n, (x + len(cells)) / (n + 2.0 * len(cells))
    if w is not None:  # maps of unequal sizes (runs dropped): each map weighs the same
        rate, overall = float(np.mean(counts / sizes)), float(np.mean(tilde))
    stratified = float(np.sum((sizes / n if w is None else w) ** 2 * tilde * (1 - tilde)
                              / sizes))
    n_eff = overall * (1 - overall) / stratified  # N / deff, the design effect's
    from statsmodels.stats.proportion import proportion_confint

    lo, hi = proportion_confint(rate * n_eff, n_eff, alpha=1 - level, method="wilson")
    return Interval(*_holding(lo, hi, rate), f"Wilson, stratified by map (effective sample "
                    f"size {n_eff:.3g} from {n:.0f} runs)")


def _map_weights(sizes: np.ndarray) -> np.ndarray | None:
    """Return equal weights 1/H where the maps' run counts differ, else None (n_h / N).

    Runs dropped unevenly made the pooled rate weigh each map by what it kept, while the
    claim's mean weighs maps equally (`verdict._over_maps`): the interval was centred off
    its own estimate (found from outside). Equal counts keep the pooled form, the same
    number.
    """
    if np.all(sizes == sizes[0]):
        return None
    return np.full(sizes.size, 1.0 / sizes.size)


def variance_df(x: np.ndarray) -> float:
    """Return the degrees of freedom of x's sample variance, allowing for its kurtosis.

    Var(s^2) = sigma^4 (2/(n-1) + kappa/n) for excess kurtosis kappa, so a variance is worth
    2 / (2/(n-1) + kappa/n) degrees of freedom: n - 1 for normal data, far fewer for runs
    that mostly agree with a few far off (29 seeds at 1 and one at 0.9: about 2). The sample
    kurtosis (moment estimator) stands in for kappa; the result lies in [1, n - 1], n - 1
    where the sample has no spread or lighter tails than the normal.
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    centred = x - x.mean()
    m2 = float(np.mean(centred ** 2))
    if n < 2 or m2 == 0:
        return float(max(n - 1, 1))
    # Standardised first: m2 ** 2 underflows to 0 for runs of size 1e-71.
    kappa = float(np.mean((centred / math.sqrt(m2)) ** 4)) - 3.0
    v = 2.0 / (n - 1) + kappa / n
    return float(min(max(2.0 / v, 1.0), n - 1)) if v > 0 else float(n - 1)


def fraction_interval(cells: Sequence[np.ndarray], *, level: float = 0.95) -> Interval:
    """Return the Korn–Graubard interval of a mean of per-run success fractions.

    Each run's value is a fraction in [0, 1] of trials it passed (evaluation rollouts that
    reach the goal), so the runs are clusters of Bernoulli trials. The pooled mean's
    stratified variance sum w_h^2 s_h^2 / n_h (w_h = n_h/N, one stratum per map) gives the
    effective sample size n_eff = p(1-p)/var; scaled by (z / t_df)^2 for the variance's own
    uncertainty (Welch–Satterthwaite df over the maps), it is the n at which the
    Clopper–Pearson interval is taken (Korn & Graubard 1998, the NCHS standard for survey
    proportions). Unlike the t-interval it is skewed towards 1/2 near 0 and 1, where a few
    seeds' fractions are skewed: at 5 seeds whose policies succeed with Beta(9, 1)
    probabilities it covers 94 % where t covers 89 % (docs/statistics.md). Each map's df is
    that of its variance under the seeds' own kurtosis (`variance_df`), not n - 1: where
    most seeds succeed always and a few fall short, s^2 rests on those few.
    """
    from scipy import stats as sps

    cells = [np.asarray(c, dtype=float) for c in cells]
    sizes = np.array([c.size for c in cells], dtype=float)
    if sizes.min() < 2:
        return Interval(math.nan, math.nan, "Korn-Graubard (a map with one run has no spread)")
    n = float(sizes.sum())
    w = _map_weights(sizes)
    if w is None:
        p = float(sum(c.sum() for c in cells) / n)
        w = sizes / n
    else:  # maps of unequal sizes (runs dropped): each map weighs the same
        p = float(np.mean([c.mean() for c in cells]))
    terms = np.array([wi ** 2 * np.var(c, ddof=1) / c.size for wi, c in zip(w, cells,
                                                                             strict=True)])
    var = float(terms.sum())
    if var == 0 or not 0 < p < 1:
        return Interval(math.nan, math.nan, "Korn-Graubard (no spread within a map)")
    dfs = np.array([variance_df(c) for c in cells])
    df = var ** 2 / float(np.sum(terms ** 2 / dfs))
    tail = (1 - level) / 2
    ratio = float(sps.norm.ppf(1 - tail) / sps.t.ppf(1 - tail, df))
    n_kg = p * (1 - p) / var * ratio ** 2
    k = p * n_kg
    lo = float(sps.beta.ppf(tail, k, n_kg - k + 1))
    hi = float(sps.beta.ppf(1 - tail, k + 1, n_kg - k))
    return Interval(*_holding(lo, hi, p), f"Korn-Graubard (Clopper-Pearson at effective "
                    f"sample size {n_kg:.3g}, df {df:.3g})", df)


def _cell_variance(cell: np.ndarray, binary: bool) -> float:
    """Return a cell's variance estimate: sample variance, or p~(1-p~) with p~ = (x+1)/(n+2)."""
    if binary:
        # Agresti–Caffo: add one success and one failure, so 20/20 is not a zero variance.
        pt = (cell.sum() + 1.0) / (cell.size + 2.0)
        return float(pt * (1 - pt))
    return float(np.var(cell, ddof=1))


def delta_t_interval(
    cells: Sequence[np.ndarray],
    statistic: Callable[..., Any],
    *,
    level: float = 0.95,
    binary: bool | Sequence[bool] = False,
    fixed: Sequence[bool] | None = None,
) -> Interval:
    """Return a delta-method Student-t interval of a smooth function of cell means.

    `statistic(*cells, axis=-1)` must depend on each cell only through its mean (an
    aggregate "mean" or "sum" of concatenated cells, and differences or ratios of those).
    Its gradient with respect to each distinct cell's mean is taken numerically; the
    variance is sum g_c^2 var_c / n_c and the degrees of freedom Welch–Satterthwaite's.
    `fixed[c]` marks a deterministic cell (no sampling variance); `binary` (one flag, or one
    per cell) a 0/1 cell, which takes its Agresti–Caffo variance. Cells that are the same
    array object are one cell (a method shared by several baselines). With one cell this is
    the textbook t-interval of a mean, exact under normality at any n.
    """
    from scipy import stats as sps

    cells = list(cells)
    estimate = float(statistic(*cells, axis=-1))
    found = _gradient_terms(cells, statistic, fixed, binary=binary)
    if found is None:
        return Interval(math.nan, math.nan, "t (a single stochastic run has no variance)")
    terms = [g * g * v / c.size for c, g, v in found]
    dfs = [c.size - 1 for c, _, _ in found]
    var = float(sum(terms))
    if not math.isfinite(estimate):
        return Interval(math.nan, math.nan, "delta-method t")
    if var == 0:
        return Interval(estimate, estimate, "constant sample (zero spread)")
    df = var ** 2 / sum(t * t / d for t, d in zip(terms, dfs, strict=True))
    half = float(sps.t.ppf(0.5 + level / 2, df)) * math.sqrt(var)
    name = "t" if len(cells) == 1 else "delta-method t (Welch-Satterthwaite df)"
    flags = [bool(binary)] * len(cells) if np.ndim(binary) == 0 else [bool(b) for b in binary]
    held = [False] * len(cells) if fixed is None else [bool(f) for f in fixed]
    # Named only where a sampled 0/1 cell took it: a deterministic baseline whose known
    # values were 0 and 1 was labelled so, with no such variance used (found from outside).
    if any(b and not f for b, f in zip(flags, held, strict=True)):
        name += ", Agresti-Caffo variances"
    return Interval(estimate - half, estimate + half, name, float(df))


def _gradient_terms(
    cells: Sequence[np.ndarray], statistic: Callable[..., Any], fixed: Sequence[bool] | None,
    *, binary: bool | Sequence[bool],
) -> list[tuple[np.ndarray, float, float]] | None:
    """Return (cell, gradient, variance) per distinct stochastic cell the statistic moves with.

    The gradient of `statistic` in the cell's mean is taken numerically; cells that are the
    same array object are one cell (a method shared by several baselines); deterministic
    cells (`fixed`) have no sampling variance. None when a cell that matters has one run.
    """
    cells = list(cells)
    fixed = [False] * len(cells) if fixed is None else list(fixed)
    flags = [bool(binary)] * len(cells) if isinstance(binary, bool) else list(binary)
    groups: dict[int, list[int]] = {}
    for i, c in enumerate(cells):
        groups.setdefault(id(c), []).append(i)
    terms = []
    for idx in groups.values():
        c = cells[idx[0]]
        if fixed[idx[0]]:
            continue
        h = 1e-6 * max(1.0, abs(float(c.mean())))
        up, down = list(cells), list(cells)
        for i in idx:
            up[i], down[i] = c + h, c - h
        g = (float(statistic(*up, axis=-1)) - float(statistic(*down, axis=-1))) / (2 * h)
        if g == 0:
            continue
        if c.size < 2:
            return None
        terms.append((c, g, _cell_variance(c, flags[idx[0]])))
    return terms


def median_interval(x: Any, *, level: float = 0.95) -> Interval:
    """Return the distribution-free order-statistic interval of a median (binomial, exact)."""
    xa = np.sort(_as_1d(x, "x"))
    from scipy import stats as sps

    if xa.size < 2:
        return Interval(math.nan, math.nan, "order statistics (one value)")
    if np.ptp(xa) == 0:
        return Interval(float(xa[0]), float(xa[0]), "constant sample (zero spread)")
    # [x(k), x(n+1-k)] (1-based) covers the median with 1 - 2 P(Bin(n, 1/2) <= k - 1): take
    # the largest k that reaches `level`, or k = 1 (the range) when none does (n <= 5).
    n = xa.size
    # [x(k), x(n+1-k)] (1-based) covers the median with γ_k = 1 - 2 P(Bin(n, 1/2) <= k - 1).
    # No k need give `level` exactly (at n = 10, γ_2 = 97.9 %, γ_3 = 89.1 %), so interpolate
    # between the two neighbouring order statistics as Hettmansperger & Sheather (1986) do;
    # at n <= 5 even the range (k = 1) falls short and is returned with its coverage.
    def gamma(k: int) -> float:
        return 1 - 2 * float(sps.binom.cdf(k - 1, n, 0.5))

    k = next((c for c in range(n // 2, 0, -1) if gamma(c) >= level), 1)
    if gamma(k) < level or k >= (n + 1) // 2 or gamma(k) == level:
        return Interval(float(xa[k - 1]), float(xa[n - k]),
                        f"order statistics (distribution-free, coverage {gamma(k):.3g})")
    share = (gamma(k) - level) / (gamma(k) - gamma(k + 1))
    lam = (n - k) * share / (k + (n - 2 * k) * share)
    low = lam * xa[k] + (1 - lam) * xa[k - 1]
    high = lam * xa[n - k - 1] + (1 - lam) * xa[n - k]
    return Interval(float(low), float(high),
                    "order statistics, interpolated (Hettmansperger-Sheather)")


def pooled_sd(cells: Sequence[Any]) -> tuple[float, int]:
    """Return the pooled within-stratum sd and its degrees of freedom sum(n_s - 1)."""
    arrays = [_as_1d(c, f"cells[{i}]") for i, c in enumerate(cells)]
    ss = sum(float(np.sum((a - a.mean()) ** 2)) for a in arrays)
    df = sum(a.size - 1 for a in arrays)
    return (math.sqrt(ss / df) if df > 0 else math.nan), df


def pooled_sd_interval(cells: Sequence[Any], *, level: float = 0.95) -> Interval:
    """Return the chi-square interval of the pooled within-stratum sd (normal runs)."""
    from scipy import stats as sps

    sd, df = pooled_sd(cells)
    if df < 1:
        return Interval(math.nan, math.nan, "chi-square (no within-map replicates)")
    a = 1 - level
    lo = sd * math.sqrt(df / sps.chi2.ppf(1 - a / 2, df))
    hi = sd * math.sqrt(df / sps.chi2.ppf(a / 2, df))
    return Interval(lo, hi, "chi-square of the pooled within-map variance", float(df))


# --------------------------------------------------------------------------- equivalence

@dataclass(frozen=True)
class EquivalenceResult:
    """A two one-sided tests (TOST) result of |shift| < margin across strata."""

    statistic: float
    p_value: float  # max of the two one-sided p-values
    margin: float
    df: float
    equivalent: bool
    alpha: float


def stratified_tost(xs: Sequence[Any], ys: Sequence[Any], margin: float, *,
                    alpha: float = 0.05, binary: bool = False) -> EquivalenceResult:
    """Test |weighted shift| < margin by TOST with Welch variances per stratum.

    With one stratum this is statsmodels' `ttost_ind(x, y, -margin, margin,
    usevar="unequal")` (tested). `binary`: 0/1 values take Agresti–Caffo variances
    p~(1-p~), so runs that all succeed still have a spread (20 of 20 is not certainty).
    """
    from scipy import stats as sps

    xa, ya = _strata(xs, "xs"), _strata(ys, "ys")
    if not margin > 0:
        raise ValueError(f"'margin' must be positive (got {margin!r})")
    est, var, df = _stratified_shift(xa, ya, binary=binary)
    if var == 0:
        p = 0.0 if abs(est) < margin else 1.0
        return EquivalenceResult(float(est), p, margin, math.inf, p < alpha, alpha)
    se = math.sqrt(var)
    p_low = float(sps.t.sf((est + margin) / se, df))
    p_upp = float(sps.t.cdf((est - margin) / se, df))
    p = max(p_low, p_upp)
    return EquivalenceResult(float(est), p, float(margin), float(df), p < alpha, alpha)


def _stratified_shift(xa: list[np.ndarray], ya: list[np.ndarray], *, binary: bool = False,
                      fixed: tuple[bool, bool] = (False, False)) -> tuple[float, float, float]:
    """Return (weighted shift, its Welch variance, Welch–Satterthwaite df) over strata.

    The shift is `stratum_weights`' sum of per-stratum mean differences, its variance the
    sum of w^2 s^2 / n over the cells (Agresti–Caffo for `binary`); a `fixed` side is known
    values, with no variance. The df is inf where the variance is 0.
    """
    est, terms, dfs = 0.0, [], []
    for wi, x, y in zip(stratum_weights(xa, ya), xa, ya, strict=True):
        est += wi * (x.mean() - y.mean())
        for c, held in zip((x, y), fixed, strict=True):
            if held:
                continue
            if c.size < 2:
                raise ValueError("'xs' and 'ys' must hold two or more values per stratum"
                                 + (" on a side that is not fixed" if any(fixed) else ""))
            terms.append(wi * wi * _cell_variance(c, binary) / c.size)
            dfs.append(c.size - 1)
    var = float(sum(terms))
    if var == 0:
        return float(est), var, math.inf
    return float(est), var, var ** 2 / sum(t * t / d for t, d in zip(terms, dfs, strict=True))


@dataclass(frozen=True)
class WelchResult:
    """Outcome of a stratified Welch t-test of a common shift."""

    statistic: float  # the weighted shift, as the permutation test's
    p_value: float
    df: float  # Welch-Satterthwaite degrees of freedom (inf: no sampling variance)
    alternative: str


def stratified_welch_test(xs: Sequence[Any], ys: Sequence[Any], *,
                          alternative: str = "two-sided", fixed_x: bool = False,
                          fixed_y: bool = False) -> WelchResult:
    """Test a common shift of x over y by Welch's t over strata; xs[s]: (n1_s,).

    The shift is `stratified_permutation_test`'s weighted sum of per-stratum mean
    differences; its variance sums w^2 s^2/n over the cells, its degrees of freedom are
    Welch-Satterthwaite's. With one stratum this is `scipy.stats.ttest_ind(x, y,
    equal_var=False)` (tested). `fixed_x` / `fixed_y`: that side is deterministic, its values
    known without sampling error (variance 0), so the test is the other side's one-sample t
    against them. Without any variance, a shift of 0 has p 1 and any other p 0.
    """
    from scipy import stats as sps

    if alternative not in ("two-sided", "greater", "less"):
        raise ValueError(f"'alternative' must be 'two-sided', 'greater' or 'less' (got "
                         f"{alternative!r})")
    xa, ya = _strata(xs, "xs"), _strata(ys, "ys")
    if len(xa) != len(ya):
        raise ValueError(f"'ys' must have one stratum per stratum of 'xs' (got {len(ya)} "
                         f"for {len(xa)})")
    est, var, df = _stratified_shift(xa, ya, fixed=(fixed_x, fixed_y))
    if var == 0:
        p = {"two-sided": float(est == 0), "greater": float(est <= 0),
             "less": float(est >= 0)}[alternative]
        return WelchResult(float(est), p, math.inf, alternative)
    t = est / math.sqrt(var)
    p = {"two-sided": 2 * float(sps.t.sf(abs(t), df)), "greater": float(sps.t.sf(t, df)),
         "less": float(sps.t.cdf(t, df))}[alternative]
    return WelchResult(float(est), min(p, 1.0), float(df), alternative)


def tost_power(n: int, margin: float, sd: float, *, alpha: float = 0.025, shift: float = 0.0,
               strata: int = 1, sides: int = 2, df_ratio: float = 1.0) -> float:
    """Return the power of an interval-inside-band decision (TOST) with n runs per stratum.

    A mean of N = `strata * n` runs with sd `sd`, true distance `shift` from the band's
    centre and half-width `margin`; each one-sided test at `alpha` (a 95 % interval: 0.025)
    with df = `df_ratio` (N - 1) degrees of freedom (1 for one condition's mean, about 2 for
    a difference of two like arms, Welch). The interval's half-width t·s/sqrt(N) is random
    with s: the power is averaged over s's chi distribution (Owen's Q by quadrature), so it
    is exact for normal runs; a fixed s said 0.06 where the decision's rate is 0.23 (found
    from outside). `sides=1`: a band open below, (-inf, margin).
    """
    from scipy import stats as sps

    big_n = n * strata
    if big_n < 2 or sd <= 0:
        return 0.0 if big_n < 2 else 1.0
    df = max(1.0, df_ratio * (big_n - 1))
    se = sd / math.sqrt(big_n)
    t = float(sps.t.ppf(1 - alpha, df))
    u = np.sqrt(sps.chi2.ppf((np.arange(_POWER_NODES) + 0.5) / _POWER_NODES, df) / df)
    upper = sps.norm.cdf((margin - shift) / se - t * u)
    if sides == 1:
        return float(np.mean(upper))
    lower = sps.norm.cdf((margin + shift) / se - t * u)
    return float(np.mean(np.maximum(0.0, upper + lower - 1.0)))


# Equiprobable nodes of s/sigma's distribution: the power's quadrature error is below 1e-3.
_POWER_NODES = 256


def wilson_band_power(n: int, low: float, high: float, p: float, *,
                      level: float = 0.95) -> float:
    """Return the exact power of "the Wilson interval of x/n lies in [low, high]", x ~ Bin(n, p).

    The sum over every count x of its binomial probability where the decision is taken: a
    rate's run sd read off an observed 60 of 60 (Wilson [0.94, 1]) said 0.24 where a rate of
    0.995 has 0.07, and its normal model had no edge at 1.
    """
    from scipy import stats as sps
    from statsmodels.stats.proportion import proportion_confint

    if n < 1:
        return 0.0
    x = np.arange(n + 1)
    lo, hi = proportion_confint(x, n, alpha=1 - level, method="wilson")
    lo, hi = _holding(lo, hi, x / n)  # as `proportion_interval` gives them
    inside = (lo >= low) & (hi <= high)
    return float(np.sum(sps.binom.pmf(x[inside], n, p)))


def sd_band_power(n: int, low: float, high: float, sd: float, *, alpha: float = 0.025,
                  strata: int = 1) -> float:
    """Return the power of "the chi-square interval of the pooled sd lies in [low, high]".

    With n runs in each of `strata` strata the pooled variance has df = strata (n - 1) and
    s^2 = sd^2 X / df, X ~ chi-square(df): the interval [s sqrt(df/q_hi), s sqrt(df/q_lo)]
    is inside the band exactly when q_hi (low/sd)^2 <= X <= q_lo (high/sd)^2 (normal runs).
    """
    from scipy import stats as sps

    df = strata * (n - 1)
    if df < 1 or sd <= 0:
        return 0.0
    q_lo, q_hi = sps.chi2.ppf(alpha, df), sps.chi2.ppf(1 - alpha, df)
    inside = (sps.chi2.cdf(q_lo * (high / sd) ** 2, df)
              - sps.chi2.cdf(q_hi * (max(low, 0.0) / sd) ** 2, df))
    return float(max(0.0, inside))


def seeds_for_tost(margin: float, sd: float, *, alpha: float = 0.025, target: float = 0.8,
                   shift: float = 0.0, strata: int = 1, limit: int = 100_000,
                   sides: int = 2, df_ratio: float = 1.0) -> int | None:
    """Return the seeds per stratum at which `tost_power` reaches `target`, or None."""
    if not (math.isfinite(margin) and math.isfinite(sd)) or margin <= abs(shift):
        return None
    if sd == 0:
        return 2
    return seeds_for(lambda n: tost_power(n, margin, sd, alpha=alpha, shift=shift,
                                          strata=strata, sides=sides, df_ratio=df_ratio),
                     target, limit)


def seeds_for(power: Callable[[int], float], target: float = 0.8,
              limit: int = 100_000) -> int | None:
    """Return the smallest n >= 2 with power(n) >= target (power rising in n), or None."""
    lo, hi = 2, 2
    while power(hi) < target:
        hi *= 2
        if hi > limit:
            return None
    while lo < hi:
        mid = (lo + hi) // 2
        if power(mid) >= target:
            hi = mid
        else:
            lo = mid + 1
    return lo
