"""Verdicts: tolerance bands, interval logic and the evaluation of each claim kind.

Each `evaluate_*` function is pure: it takes a claim block and the per-map samples of the
conditions it names, and returns an `Outcome` (verdict, observed value, band, evidence).
The rules follow DESIGN.md: a deterministic value is compared with the band directly; a
stochastic one through the confidence interval of its aggregate (inside: reproduced,
disjoint: not reproduced, else inconclusive, with the seeds that would decide).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from audit import stats
from audit.cache import finite
from audit.claims import conditions_read
from audit.errors import EvaluationError
from audit.params import difference_space
from audit.results import Evidence, Item, Part, Published, Tolerance, sanitize

__all__ = [
    "CI_LEVEL",
    "ERROR",
    "INCONCLUSIVE",
    "MAX_DROPPED_SHARE",
    "MAX_PERMUTATIONS",
    "NOT_REPRODUCED",
    "POWER_TARGET",
    "P_LEVEL",
    "REPRODUCED",
    "TOST_ALPHA",
    "VERDICTS",
    "CellSample",
    "Outcome",
    "adjust_parts",
    "band_of",
    "calibration_summary",
    "combine",
    "decide_interval",
    "decide_point",
    "difference",
    "evaluate_block",
    "evaluate_comparison",
    "evaluate_consistency",
    "evaluate_sensitivity",
    "evaluate_significance",
    "evaluate_value",
    "evidence_rng",
    "expected_of",
    "p_outside",
    "rounding_interval",
    "stated",
]

REPRODUCED = "reproduced"
NOT_REPRODUCED = "not reproduced"
INCONCLUSIVE = "inconclusive"
ERROR = "error"
VERDICTS = (REPRODUCED, NOT_REPRODUCED, INCONCLUSIVE, ERROR)
CI_LEVEL = 0.95
P_LEVEL = 0.99  # level of the Monte-Carlo interval of a permutation p-value
MAX_PERMUTATIONS = 200_000  # ceiling when raising permutations to settle an unstable p
MAX_SEEDS_TO_DECIDE = 100_000
# Bootstrap resamples of an interval, raised (x4) up to MAX_RESAMPLES while a band edge lies
# in an endpoint's Monte-Carlo range, so resampling noise does not decide a verdict.
BOOTSTRAP_RESAMPLES = 9999
MAX_RESAMPLES = 159_984
# Below 10 runs per cell the studentised bootstrap's endpoints swing with the sample's own
# skew (five normal draws with mean 0.45 gave [0.10, 3.10]); the t-interval, exact for
# normal runs, is used there and its shortfall on skewed runs stated (docs/statistics.md).
BOOTSTRAP_T_MIN_RUNS = 10
# A band decision is an equivalence test: "the 95 % interval lies inside the band" is TOST
# with each one-sided test at (1 - CI_LEVEL) / 2 = 2.5 % (docs/statistics.md).
TOST_ALPHA = (1 - CI_LEVEL) / 2
# The level at which an interval disjoint from the band decides (5 %), as a decimal: the
# float 1 - 0.95 is 0.050000000000000044, which results.json printed (found from outside).
ALPHA_OUTSIDE = round(1 - CI_LEVEL, 12)
POWER_TARGET = 0.8  # the power at which seeds-needed is quoted
# A claim whose `missing: drop` left out more than this share of its runs is inconclusive:
# what remains is no longer the sample the claim describes.
MAX_DROPPED_SHARE = 0.25


@dataclass
class CellSample:
    """One metric of one condition: per map, the values of its runs (one per seed)."""

    condition: str
    deterministic: bool
    maps: list[str]
    values: list[np.ndarray]  # per map, shape (n_seeds,)
    run_ids: list[list[str]] = field(default_factory=list)
    seeds: list[list[int | None]] = field(default_factory=list)
    dropped: int = 0  # runs whose metric was missing or not finite
    kind: str = "continuous"  # the metric's kind: continuous | count | binary | fraction

    @property
    def binary(self) -> bool:
        """Return whether the metric is a 0/1 indicator (declared, or seen to be one).

        A fraction whose runs are all 0 or 1 is one (shares of trials all passed or failed);
        an undeclared (continuous) metric only where its runs hold both 0 and 1: one at 1.0
        in every run is as constant as one at 2.0, with no interval (found from outside).
        """
        if self.kind == "binary":
            return True
        if self.kind == "fraction":
            return stats.is_binary(*self.values)
        return self.kind == "continuous" and stats.is_binary(*self.values) and len(
            np.unique(self.pooled())) == 2

    @property
    def fraction(self) -> bool:
        """Return whether the runs are shares of trials in [0, 1], not all 0 or 1."""
        return self.kind == "fraction" and not self.binary and all(
            bool(np.all((v >= 0) & (v <= 1))) for v in self.values)

    @property
    def discrete(self) -> bool:
        """Return whether the metric takes discrete values (ties: use a mid-p test)."""
        return self.binary or self.kind == "count"

    def pooled(self) -> np.ndarray:
        """Return every run's value, maps concatenated; shape (sum n_seeds,)."""
        return np.concatenate(self.values)

    @property
    def n_per_map(self) -> int:
        """Return the smallest number of runs on any map."""
        return min(v.size for v in self.values)


@dataclass(frozen=True)
class Outcome:
    """The verdict of one claim block with everything needed to show why (typed, finite)."""

    verdict: str
    observed: float | None = None
    published: Published | None = None
    band: tuple[float | None, float | None] | None = None
    tolerance: Tolerance | None = None
    evidence: Evidence = field(default_factory=Evidence)
    items: tuple[Item, ...] = ()
    reason: str = ""


def _outcome(verdict: str, observed: Any, published: Any, band: Any,
             tolerance: dict[str, Any] | None, evidence: dict[str, Any],
             items: list[dict[str, Any]], reason: str) -> Outcome:
    """Return the Outcome of an evaluation's working values: plain, finite (NaN: None), typed."""
    plain = sanitize({"observed": observed, "published": published, "band": band})
    pub = plain["published"]
    return Outcome(
        verdict, plain["observed"], tuple(pub) if isinstance(pub, list) else pub,
        None if plain["band"] is None else tuple(plain["band"]),
        None if tolerance is None else Tolerance.from_json(sanitize(tolerance)),
        Evidence.from_json(sanitize(evidence)),
        tuple(Item.from_json(it) for it in sanitize(items)), reason)


# --------------------------------------------------------------------------- bands

def band_of(expect: Any) -> tuple[list[float], dict[str, Any], float | list[float]]:
    """Return (band [lo, hi], tolerance dict, published value) of a numeric expectation."""
    tol = expect.tolerance
    band = list(expect.band())  # the one rule, which validation reads too
    tdict: dict[str, Any] = {} if expect.value is not None else {
        "range": [float(x) for x in expect.range]}
    if tol is not None:
        tdict.update({"absolute": tol.absolute} if tol.absolute is not None
                     else {"relative": tol.relative})
    published = float(expect.value) if expect.value is not None else tdict["range"]
    return band, {**tdict, "reason": expect.reason}, published


def stated(claim: Any) -> Outcome | None:
    """Return an error Outcome carrying the published value, band and tolerance a claim states.

    For a result that was never evaluated (its runs failed): the report still shows what
    the claim file expects. None for a claim without a numeric expectation of its own.
    """
    expect = getattr(claim, "expect", None)
    if expect is None or isinstance(expect, str) or claim.kind == "all":
        return None
    band, tol, published = band_of(expect)
    return _outcome(ERROR, None, published, band, tol, {}, [], "")


def decide_point(value: float, band: Sequence[float]) -> str:
    """Return reproduced if an exact value lies in the closed band, else not reproduced."""
    if not math.isfinite(value):
        return INCONCLUSIVE
    return REPRODUCED if band[0] <= value <= band[1] else NOT_REPRODUCED


def decide_interval(ci: Sequence[float], band: Sequence[float]) -> str:
    """Return the verdict of an interval against a band: inside, disjoint or straddling."""
    lo, hi = ci
    if math.isnan(lo) or math.isnan(hi) or (math.isinf(lo) and lo == hi):
        return INCONCLUSIVE
    if lo == hi:
        return decide_point(lo, band)
    if band[0] <= lo and hi <= band[1]:
        return REPRODUCED
    if hi < band[0] or lo > band[1]:
        return NOT_REPRODUCED
    return INCONCLUSIVE


def calibration_summary() -> dict[str, Any] | None:
    """Return the calibration figures `python -m benchmarks.calibration --write` recorded."""
    import json
    from pathlib import Path

    path = Path(__file__).with_name("calibration.json")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def combine(verdicts: Sequence[str]) -> str:
    """Combine part verdicts of a conjunction: any not -> not, any error -> error, all -> all.

    A part that is decidedly not reproduced settles an all-of claim whatever the other
    parts give, so it outranks an error; an error outranks an undecided part.
    """
    if any(v == NOT_REPRODUCED for v in verdicts):
        return NOT_REPRODUCED
    if any(v == ERROR for v in verdicts):
        return ERROR
    if all(v == REPRODUCED for v in verdicts):
        return REPRODUCED
    return INCONCLUSIVE


def expected_of(claim: Any) -> tuple[str, str | None]:
    """Return the verdict a claim is expected to have and the reason given for it."""
    if claim.expected is None:
        return REPRODUCED, None
    return claim.expected.verdict, claim.expected.reason


# --------------------------------------------------------------------------- helpers



def _broadcast_concat(arrays: Sequence[np.ndarray]) -> np.ndarray:
    """Concatenate along the last axis, broadcasting leading (resample) dimensions."""
    lead = np.broadcast_shapes(*(a.shape[:-1] for a in arrays))
    return np.concatenate([np.broadcast_to(a, (*lead, a.shape[-1])) for a in arrays], axis=-1)


def _over_maps(cells: Sequence[np.ndarray], how: str, axis: int = -1) -> Any:
    """Return the aggregate of one condition's cells (one per map) as one sample.

    A mean weighs each map equally, as it does when every map kept its seeds: where runs
    were dropped unevenly, the pooled mean weighed maps by the runs they kept, and the
    target moved with the drops (maps at -0.41 and 9.73, 9 of the second's 30 runs dropped:
    3.77 where the maps' mean is 4.66; found from outside). Cells of equal size keep the
    pooled mean itself, the same number.
    """
    if how == "mean" and len({c.shape[-1] for c in cells}) > 1:
        return np.mean(_stack_last([np.mean(c, axis=axis) for c in cells]), axis=-1)
    return stats.aggregate(_broadcast_concat(cells), how, axis=axis)


def _stack_last(values: Sequence[Any]) -> np.ndarray:
    """Stack scalars or (batch,) arrays into (..., k)."""
    return np.stack(np.broadcast_arrays(*[np.asarray(v, dtype=float) for v in values]), axis=-1)


def difference(m: Any, b: Any, how: str) -> Any:
    """Return the difference of a method value m from a baseline value b."""
    with np.errstate(divide="ignore", invalid="ignore"):
        if how == "relative_reduction":
            return (b - m) / b * 100.0
        if how == "relative_increase":
            return (m - b) / b * 100.0
        if how == "absolute":
            return m - b
        if how == "ratio":
            return m / b
    raise ValueError(f"'difference' must be a known difference (got {how!r})")


_STREAM_FIELDS = ("kind", "metric", "aggregate", "expect", "difference", "per", "require",
                  "alternative", "permutations", "alpha", "direction", "min_difference",
                  "parameter", "settings", "missing", "margin")


def evidence_rng(block: Any, samples: dict[str, CellSample]) -> np.random.Generator:
    """Return the statistics' generator, seeded from the evidence alone.

    The entropy is SHA-256 of the block's expectation and test settings (`_STREAM_FIELDS`,
    never its id, title or label) and of every sample's values by role (never the
    conditions' names), so two claims with the same runs and the same expectation get the
    same numbers and the same verdict, a part of an all-of claim as a claim of its own.
    """
    import hashlib
    import json

    h = hashlib.sha256()
    fields = {f: getattr(block, f) for f in _STREAM_FIELDS if hasattr(block, f)}
    dumped = {k: (v.model_dump(mode="json") if hasattr(v, "model_dump") else v)
              for k, v in fields.items()}
    h.update(json.dumps(dumped, sort_keys=True, default=str).encode("utf-8"))
    # By role (the block's first condition, its second, ...), never by the name a claim
    # gives its conditions: a part and a claim on the same runs and band drew different
    # resamples (found from outside: 1000 of 1000 intervals differed).
    roles = [n for n in conditions_read(block) if n in samples]
    for i, name in enumerate([*roles, *sorted(set(samples) - set(roles))]):
        h.update(str(i if name in roles else name).encode("utf-8") + b"\x1f")
        for label, v in zip(samples[name].maps, samples[name].values, strict=True):
            h.update(str(label).encode("utf-8") + b"\x1e")
            h.update(np.ascontiguousarray(v, dtype="<f8").tobytes())
    return np.random.default_rng(np.random.SeedSequence(int.from_bytes(h.digest(), "big")))


def _ci(
    cells: Sequence[np.ndarray], statistic: Callable[..., Any], rng: np.random.Generator, *,
    how: str, fixed: Sequence[bool], binary: bool = False, single: bool = False,
    band: Sequence[float] = (), fraction: bool = False,
    space: tuple[float, float] = (-math.inf, math.inf), samples: Sequence[CellSample] = (),
) -> tuple[float, stats.Interval, bool]:
    """Return (estimate, interval, exact) of a statistic over per-(condition, map) cells.

    Exactness comes from the solvers (`fixed`: deterministic cells), never from constant
    data. The interval fits the aggregate and the metric's kind (docs/statistics.md):
    Wilson for the success rate of one condition, Korn–Graubard for its mean success
    fraction (`fraction`: runs are shares of trials), the studentised bootstrap for the mean
    of one condition (BOOTSTRAP_T_MIN_RUNS or more runs per map), a delta-method Student-t
    interval for comparisons of means and small samples (Agresti–Caffo variances for 0/1
    metrics), interpolated order statistics for the median of one condition, else the
    bootstrap. A resampled interval whose endpoint's Monte-Carlo range holds an edge of
    `band` is redrawn with more resamples. `samples`, the conditions the cells are of, lets
    a condition whose runs all agree be told apart from one whose runs vary.
    """
    with np.errstate(all="ignore"):
        estimate = float(statistic(*cells, axis=-1))
    if all(fixed):
        return estimate, stats.Interval(estimate, estimate, "exact (deterministic solver)"), True
    if any(c.size < 2 for c, f in zip(cells, fixed, strict=True) if not f):
        return estimate, stats.Interval(
            math.nan, math.nan, "none: a single run of a stochastic solver has no spread"), False
    if how in ("min", "max"):
        # The bootstrap of an extreme is inconsistent (Bickel & Freedman 1981): its interval
        # ended at the sample's max in every replicate and covered E[max of 20] 28 % of the
        # time (found from outside). What the runs show is one-sided: the population's max
        # is at least the largest run, with no upper bound from the runs. Decided before the
        # spread is asked for, as the bound needs none (runs that all agreed were
        # inconclusive where runs that varied were not, found from outside).
        if not single:
            return estimate, stats.Interval(
                math.nan, math.nan, f"none: the runs bound a difference of {how}ima of a "
                "stochastic solver on neither side"), False
        floor, ceiling = space  # the values the metric can take (a count's min is >= 0)
        if how == "max":
            return estimate, stats.Interval(estimate, ceiling, "one-sided: the population's "
                                            "max is at least the largest run"), False
        return estimate, stats.Interval(floor, estimate, "one-sided: the population's min "
                                        "is at most the smallest run"), False
    stochastic = [c for c, f in zip(cells, fixed, strict=True) if not f]
    if all(np.ptp(c) == 0 for c in stochastic) and not (binary and how in ("mean", "sum")):
        # Every run of every stochastic cell agrees: that is no evidence that the next run
        # would (a zero-width interval would treat the sample as exact).
        return estimate, stats.Interval(
            math.nan, math.nan, "none: every run of the stochastic solver agrees, so its "
            "spread cannot be estimated"), False
    still = _constant_condition(cells, samples, how)
    if still is not None:
        # One condition's runs all agree and the other's vary: the interval would treat the
        # first as exact, with no variance (found from outside: a sensitivity claim was
        # reproduced on ten runs at -13 against ten that varied).
        return estimate, stats.Interval(
            math.nan, math.nan, f"none: every run of the stochastic condition {still} "
            "agrees, so its spread cannot be estimated"), False
    if single and binary and how == "mean":
        return estimate, stats.stratified_proportion_interval(cells, level=CI_LEVEL), False
    if single and fraction and how == "mean":
        return estimate, stats.fraction_interval(cells, level=CI_LEVEL), False
    if how in ("mean", "sum") and (binary or not single or min(c.size for c in stochastic)
                                   < BOOTSTRAP_T_MIN_RUNS):
        # Each 0/1 cell takes its Agresti–Caffo variance, also beside a condition that is not
        # 0/1 (a fraction at 1 in every run against one that varies).
        flags = [any(c is v for s in samples if s.binary for v in s.values) for c in cells]
        return estimate, stats.delta_t_interval(cells, statistic, level=CI_LEVEL,
                                                binary=flags if samples else binary,
                                                fixed=fixed), False
    if how == "median" and single:
        return estimate, stats.median_interval(np.concatenate(list(cells)), level=CI_LEVEL), False
    if how == "std" and single:
        sd, _ = stats.pooled_sd(cells)
        return sd, stats.pooled_sd_interval(cells, level=CI_LEVEL), False

    def draw(resamples: int) -> stats.Interval:
        if how in ("mean", "sum"):
            return stats.studentized_interval(cells, statistic, level=CI_LEVEL, rng=rng,
                                              fixed=fixed, n_resamples=resamples)
        return stats.bootstrap_ci(cells, statistic, level=CI_LEVEL, rng=rng,
                                  n_resamples=resamples)

    resamples = BOOTSTRAP_RESAMPLES
    ci = draw(resamples)
    while ci.unsettled(band) and resamples < MAX_RESAMPLES:
        resamples = min(resamples * 4, MAX_RESAMPLES)
        ci = draw(resamples)
    return estimate, ci, False


def _constant_condition(cells: Sequence[np.ndarray], samples: Sequence[CellSample],
                        how: str) -> str | None:
    """Return a stochastic condition whose every run the cells read agrees, or None.

    A 0/1 condition's mean or sum has its Agresti–Caffo spread, so it never counts.
    """
    for s in samples:
        if s.deterministic or (s.binary and how in ("mean", "sum")):
            continue
        used = [v for v in s.values if any(v is c for c in cells)]
        if used and all(np.ptp(v) == 0 for v in used):
            return s.condition
    return None


def _resampling(ci: stats.Interval) -> dict[str, Any]:
    """Return the evidence of a resampled interval: resamples and endpoint Monte-Carlo error."""
    if ci.resamples is None:
        return {}
    return {"ci_resamples": ci.resamples, "ci_mc_error": ci.mc_error()}


def _half_quantile(ci: stats.Interval) -> float:
    """Return the quantile that made a central interval (t on its df, else normal)."""
    from scipy import stats as sps

    q = 0.5 + CI_LEVEL / 2
    return float(sps.t.ppf(q, ci.df)) if ci.df else float(sps.norm.ppf(q))


def p_outside(estimate: float, ci: stats.Interval, band: Sequence[float]) -> float | None:
    """Return the two-sided p of "the true value is inside the band" (small: outside).

    Read off the interval as estimate - q·se on the side facing the band, so
    p < 1 - CI_LEVEL exactly where the interval is disjoint from the band. None without an
    interval.
    """
    if not (math.isfinite(ci.low) and math.isfinite(ci.high) and math.isfinite(estimate)):
        return None
    if band[0] <= estimate <= band[1]:
        return 1.0
    dist = estimate - band[1] if estimate > band[1] else band[0] - estimate
    # The half-width on the side facing the band: an asymmetric (bootstrap) interval is
    # disjoint from the band exactly when this p is below 1 - CI_LEVEL.
    facing = estimate - ci.low if estimate > band[1] else ci.high - estimate
    return min(1.0, 2 * _tail(dist, facing, ci))


def _tail(distance: float, half: float, ci: stats.Interval) -> float:
    """Return the one-sided p of an estimate `distance` from an edge, its se read off `half`.

    `half` is the interval's half-width on that side (q·se, q the interval's quantile); a
    side of no width is certain (0 beyond the edge, 1 short of it).
    """
    from scipy import stats as sps

    if half <= 0:
        return 0.0 if distance > 0 else 1.0
    z = distance / (half / _half_quantile(ci))
    return float(sps.t.sf(z, ci.df) if ci.df else sps.norm.sf(z))


def _runs_per_map(sample: CellSample) -> int:
    """Return the runs per map the band's power reads the interval's spread at: their mean.

    The interval rests on every run kept; read at the fewest on any map (2 where 22 were
    kept over 4 maps) the spread came out too small, and "about 5 runs per map are needed"
    stood beside a power of 0.48 at 5.5 (found from outside). Equal maps: their count.
    """
    if not sample.dropped:
        return sample.n_per_map
    return max(1, round(sum(v.size for v in sample.values) / max(len(sample.values), 1)))


def _band_power(ci: stats.Interval, band: Sequence[float], n_per_map: int, strata: int,
                how: str = "mean", *, estimate: float | None = None,
                space: tuple[float, float] = (-math.inf, math.inf),
                every: Sequence[tuple[stats.Interval, float, int]] = ()) -> dict[str, Any]:
    """Return power and seeds-needed of the band decision at the band's centre.

    The effect of interest is the band itself: if the truth is the published value (the
    band's centre), how likely is the interval to land inside the band (TOST at
    TOST_ALPHA per side), now and at how many seeds per map (POWER_TARGET)? The spread per
    run is read off the interval, so no observed effect enters. `every` holds each item's
    (interval, estimate, maps) where every item must be inside (`require: every`): the
    power is then the product of theirs, each on its own runs. An edge of the band at the
    end of `space` (the values the statistic can take: a difference of rates ends at 1)
    cannot be crossed, so only the other side is tested.
    """
    out: dict[str, Any] = {"power": None, "seeds_needed": None, "power_target": None,
                           "power_effect": None}
    lo, hi = band
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return out
    # A sum grows with the runs and an extreme has no interval that seeds narrow: no power.
    if how in ("sum", "min", "max") or not (math.isfinite(ci.low) and math.isfinite(ci.high)):
        return out
    centre = (lo + hi) / 2
    if how == "std":  # the chi-square interval's own power, not a mean's (found from outside)

        def power(n: int) -> float:
            return stats.sd_band_power(n, lo, hi, centre, alpha=TOST_ALPHA, strata=strata)

        effect = (f"truth at the band's centre {centre:.6g} (the chi-square interval of the "
                  "pooled sd, normal runs)")
    elif how == "rate":  # a 0/1 metric's Wilson decision: its exact binomial power

        def power(n: int) -> float:
            return stats.wilson_band_power(n * strata, lo, hi, centre, level=CI_LEVEL)

        effect = (f"truth at the band's centre {centre:.6g} (exact binomial power of the "
                  "Wilson interval)")
    else:
        upper_open, lower_open = hi >= space[1], lo <= space[0]
        if upper_open and lower_open:
            return out  # the band holds every value the statistic can take
        fns = [_power_of(c, e, band, n_per_map, k, upper_open, lower_open)
               for c, e, k in list(every) or [(ci, estimate, strata)]]
        if any(f is None for f in fns):
            return out

        def power(n: int) -> float:
            return math.prod(f(n) for f in fns)

        what = "every item's interval" if every else "the interval"
        effect = (f"truth at the band's centre {centre:.6g}, half-width {(hi - lo) / 2:.6g} "
                  f"({what} inside; " + (
                      f"one-sided at {TOST_ALPHA:g}: the band's other edge is the end of the "
                      "values it can take)" if upper_open or lower_open else
                      f"TOST at {TOST_ALPHA:g} per side)"))
    # The target is said only beside a power (no power, no target).
    out.update(power_effect=effect, power=power(n_per_map), power_target=POWER_TARGET,
               seeds_needed=stats.seeds_for(power, POWER_TARGET, MAX_SEEDS_TO_DECIDE))
    return out


def _power_of(ci: stats.Interval, estimate: float | None, band: Sequence[float],
              n_per_map: int, strata: int, upper_open: bool, lower_open: bool
              ) -> Callable[[int], float] | None:
    """Return the power at n seeds per map of one interval's band decision, or None.

    The spread is read off the interval's half-width on the side the band can fail: a side
    cut at the end of the statistic's values is narrower than the spread says.
    """
    if not (math.isfinite(ci.low) and math.isfinite(ci.high)):
        return None
    total = max(1, n_per_map * strata)
    if upper_open and estimate is not None:
        half = estimate - ci.low
    elif lower_open and estimate is not None:
        half = ci.high - estimate
    else:
        half = (ci.high - ci.low) / 2
    sd = half / _half_quantile(ci) * math.sqrt(total)
    margin, ratio = (band[1] - band[0]) / 2, _df_ratio(ci, total)
    sides = 1 if upper_open or lower_open else 2
    if not (math.isfinite(sd) and sd >= 0):
        return None
    return lambda n: stats.tost_power(n, margin, sd, alpha=TOST_ALPHA, strata=strata,
                                      sides=sides, df_ratio=ratio)


def _df_ratio(ci: stats.Interval, total: int) -> float:
    """Return the interval's degrees of freedom per run beyond the first (1 without a df).

    A difference of two arms of N runs each has about 2 (N - 1) (Welch), where the power
    took N - 1 (found from outside).
    """
    if not ci.df or total < 2 or not math.isfinite(ci.df):
        return 1.0
    return max(ci.df / (total - 1), 1.0 / (total - 1))


def _decide_advice(needed: int, n_per_map: int, dropped: int = 0) -> str:
    """Return the reason's advice on seeds, from the band decision's power at the band's centre.

    Where the seeds run already give that power, more seeds are not the advice: the truth
    may sit nearer an edge than the centre, or the runs show less spread than they have.
    `n_per_map` counts the runs kept on the map with fewest; with `dropped` runs it is not
    the seeds run ("the 7 seeds per map run" where 10 were run and 7 kept, found from
    outside).
    """
    unit = "runs with a value per map" if dropped else "seeds per map"
    if needed > n_per_map:
        return f"; about {needed} {unit} give {POWER_TARGET:.0%} power to decide"
    kept = (f"the {n_per_map} runs with a value on the map with fewest ({dropped} dropped) "
            "already give" if dropped else f"the {n_per_map} seeds per map run already give")
    return (f"; {kept} {POWER_TARGET:.0%} power to "
            f"decide if the truth is at the band's centre (about {needed} would), so it is "
            f"this sample, not the design, that leaves it undecided")


def _refute_power(ci: stats.Interval, m: float, n_per_map: int, strata: int,
                  directional: bool) -> dict[str, Any]:
    """Return power and seeds-needed of refuting a sensitivity claim when nothing changes.

    "The settings differ by at least m" is reproduced only by a true difference beyond m,
    and at a true difference of exactly m no number of seeds decides it; what seeds can buy
    is the other side: if the setting changes nothing, how likely is the interval to fall
    inside (-m, m) (below m for a direction), now and at how many seeds per map? The spread
    per run is read off the interval, so no observed effect enters.
    """
    out: dict[str, Any] = {"power": None, "seeds_needed": None, "power_target": None,
                           "power_effect": None}
    if not (m > 0 and math.isfinite(ci.low) and math.isfinite(ci.high)):
        return out
    sides = 1 if directional else 2
    total = max(1, n_per_map * strata)
    sd = (ci.high - ci.low) / (2 * _half_quantile(ci)) * math.sqrt(total)
    out["power_effect"] = (f"no difference, decided within the stated minimum {m:g} "
                           f"({'one-sided' if directional else 'TOST'} at {TOST_ALPHA:g})")
    ratio = _df_ratio(ci, total)
    out["power"] = stats.tost_power(n_per_map, m, sd, alpha=TOST_ALPHA, strata=strata,
                                    sides=sides, df_ratio=ratio)
    out["power_target"] = POWER_TARGET
    out["seeds_needed"] = stats.seeds_for_tost(m, sd, alpha=TOST_ALPHA, target=POWER_TARGET,
                                               strata=strata, limit=MAX_SEEDS_TO_DECIDE,
                                               sides=sides, df_ratio=ratio)
    return out


def _decide_band(
    estimate: float, ci: stats.Interval, exact: bool, band: list[float]
) -> tuple[str, str]:
    """Return (verdict, reason) of an estimate with its interval against a band."""
    if not math.isfinite(estimate):
        raise EvaluationError(f"'statistic' must be finite (got {estimate!r}); a zero baseline?")
    # Enough digits that the numbers the reason compares print apart: 0.2 + 0.1 against a
    # band [0.3, 0.3] read "exact value 0.3 outside the band [0.3, 0.3]" (found from outside).
    d = _digits(estimate, *band, *([] if exact else [ci.low, ci.high]))
    shown = f"[{band[0]:.{d}g}, {band[1]:.{d}g}]"
    if exact:
        v = decide_point(estimate, band)
        where = "inside" if v == REPRODUCED else "outside"
        return v, f"exact value {estimate:.{d}g} (deterministic solver) {where} the band {shown}"
    one_sided = ci.method.startswith("one-sided") and not (math.isnan(ci.low)
                                                            or math.isnan(ci.high))
    if not (one_sided or (math.isfinite(ci.low) and math.isfinite(ci.high))):
        return INCONCLUSIVE, f"no interval ({ci.method}); estimate {estimate:.6g}"
    v = decide_interval(ci.as_list(), band)
    text = {REPRODUCED: "inside", NOT_REPRODUCED: "disjoint from", INCONCLUSIVE: "straddles"}[v]
    # A one-sided interval's open end reads as one: "(−∞, 17]", not "[-inf, 17]".
    left = "(−∞" if ci.low == -math.inf else f"[{ci.low:.{d}g}"
    right = "∞)" if ci.high == math.inf else f"{ci.high:.{d}g}]"
    reason = (f"{int(CI_LEVEL * 100)} % CI {left}, {right} ({ci.method}) {text} the band "
              f"{shown}")
    return v, reason


def _digits(*values: float, least: int = 6) -> int:
    """Return the fewest significant digits (at least `least`) that print distinct values apart."""
    distinct = {float(v) for v in values if math.isfinite(v)}
    d = least
    while d < 17 and len({f"{v:.{d}g}" for v in distinct}) < len(distinct):
        d += 1
    return d


def _holm_downgrade(entries: list[dict[str, Any]], what: str) -> None:
    """Downgrade 'not reproduced' entries that do not survive Holm across the entries.

    Each entry holds `verdict`, `p_outside` (None: not a test of being outside) and
    `alpha_outside`. A conjunction is reproduced only if every entry is (an
    intersection-union test, level-preserving unadjusted), but any one entry's false
    'not reproduced' sinks it, so those are adjusted (Holm, `stats.adjust_pvalues`).
    """
    tested = [e for e in entries if e.get("p_outside") is not None]
    if len(tested) < 2:
        return
    adjusted = stats.adjust_pvalues([e["p_outside"] for e in tested], "holm")
    for e, p in zip(tested, adjusted, strict=True):
        e["p_outside_holm"] = p
        if e["verdict"] == NOT_REPRODUCED and p >= e["alpha_outside"]:
            e["verdict"] = INCONCLUSIVE
            e["holm_note"] = (f"not reproduced unadjusted, but not after Holm across the "
                              f"{len(tested)} {what} (p = {p:.4g})")


def adjust_parts(parts: Sequence[Part]) -> list[Part]:
    """Return the parts of an `all` claim with 'not reproduced' decisions Holm-adjusted."""
    entries = []
    for part in parts:
        ev = part.evidence
        entries.append({"verdict": part.verdict, "p_outside": ev.p_outside,
                        "alpha_outside": ALPHA_OUTSIDE if ev.alpha_outside is None
                        else ev.alpha_outside})
    _holm_downgrade(entries, "parts")
    out = []
    for part, e in zip(parts, entries, strict=True):
        if "p_outside_holm" in e:
            part = replace(part, evidence=replace(part.evidence,
                                                  p_outside_holm=float(e["p_outside_holm"])))
        if e["verdict"] != part.verdict:
            part = replace(part, verdict=e["verdict"], reason=part.reason + "; " + e["holm_note"],
                           holm_note=e["holm_note"])
        out.append(part)
    return out


def _base_evidence(samples: Sequence[CellSample]) -> dict[str, Any]:
    """Return the evidence fields every run-based block shares."""
    n = int(sum(v.size for s in samples for v in s.values))
    dropped = int(sum(s.dropped for s in samples))
    share, worst = max(((s.dropped / (s.dropped + sum(v.size for v in s.values))
                         if s.dropped else 0.0, s.condition) for s in samples),
                       default=(0.0, None))
    return {
        "deterministic": all(s.deterministic for s in samples),
        # A deterministic condition runs once per map whatever the seeds: the seeds are the
        # stochastic conditions'.
        # The seeds run, before `missing: drop` (n counts what was kept): 4 seeds of which 7
        # of 8 runs were dropped read "1 seed" (found from outside).
        "seeds_run": min(_seeds_run(s) for s in ([s for s in samples if not s.deterministic]
                                                 or samples)),
        # Where stochastic conditions ran different seeds, each one's ("8 seeds" read for
        # 20 against 8, found from outside).
        "seeds_by_condition": _seeds_by_condition(samples),
        "n": n,
        "dropped_runs": dropped,
        "dropped_share": share,
        "dropped_condition": worst if dropped else None,
        "ci_level": CI_LEVEL,
        "metric_kind": _kind_text(samples),
    }


def _seeds_by_condition(samples: Sequence[CellSample]) -> dict[str, int] | None:
    """Return each stochastic condition's seeds per map where they differ, else None."""
    seeds = {s.condition: _seeds_run(s) for s in samples if not s.deterministic}
    return seeds if len(set(seeds.values())) > 1 else None


def _seeds_run(sample: CellSample) -> int:
    """Return the seeds a sample's condition ran per map, whatever `missing: drop` kept."""
    planned = [len(seeds) for seeds in sample.seeds if seeds]
    return min(planned) if planned else sample.n_per_map


def _seeds_to_reach(alpha: float, factor: float, strata: int, limit: int = 1000) -> int | None:
    """Return the fewest seeds per map and condition at which a permutation p can be < alpha.

    With n runs a side on each of `strata` maps the smallest p is factor / C(2n, n)^strata
    (`factor` 2 for a two-sided test, halved for the mid-p value): the seeds
    below which not finding a difference is no evidence, whatever the effect.
    """
    for n in range(1, limit + 1):
        if factor / math.comb(2 * n, n) ** max(strata, 1) < alpha:
            return n
    return None


def _kind_text(samples: Sequence[CellSample]) -> str:
    """Return the metric's kind as evaluated, saying where it was read as another.

    A fraction or continuous metric whose runs are all 0 or 1 is evaluated as binary
    (docs/statistics.md): 'fraction, every run 0 or 1: as binary', not a bare 'binary' that
    contradicts the solver's declaration.
    """
    declared = samples[0].kind
    if all(s.binary for s in samples):
        return "binary" if declared == "binary" else f"{declared}, every run 0 or 1: as binary"
    return "count" if all(s.discrete for s in samples) else declared


def _map_items(sample: CellSample, how: str) -> list[dict[str, Any]]:
    """Return one item per map: the aggregate of its runs."""
    return [
        {"label": m, "map": m, "condition": sample.condition,
         "value": float(stats.aggregate(v, how)) if v.size > 1 or how != "std" else 0.0,
         "n": int(v.size), "sd": float(np.std(v, ddof=1)) if v.size > 1 else None}
        for m, v in zip(sample.maps, sample.values, strict=True)
    ]


def _within_sd(samples: Sequence[CellSample]) -> float | None:
    """Return the pooled within-(condition, map) sd of the stochastic samples, or None."""
    cells = [v for s in samples if not s.deterministic for v in s.values if v.size > 1]
    if not cells:
        return None
    sd, _ = stats.pooled_sd(cells)
    return sd if math.isfinite(sd) else None


def _spread(samples: Sequence[CellSample]) -> float | None:
    """Return the evidence's run-to-run sd: 0 for deterministic runs, None if not estimable.

    A stochastic condition with one run per map left (after `missing: drop`) has no sd;
    it read 0, as if its runs agreed.
    """
    sd = _within_sd(samples)
    if sd is None and all(s.deterministic for s in samples):
        return 0.0
    return sd


def _shift_power(effect: float | None, what: str, samples: Sequence[CellSample],
                 n1: int, n2: int, alpha: float, n_maps: int, alternative: str = "two-sided"
                 ) -> dict[str, Any]:
    """Return power and seeds-needed to detect `effect` (metric units) between two arms.

    `effect` is the effect of interest (published, stated, or a margin), standardised by
    the pooled within-map sd; never the observed difference.
    """
    out: dict[str, Any] = {"power": None, "seeds_needed": None, "power_target": None,
                           "power_effect": None}
    sd = _within_sd(samples)
    if not sd and samples and all(s.binary for s in samples):
        # 0/1 runs that all agree (0 of 12 in both arms) still have a binomial spread: the
        # Agresti-Caffo rate's, p~(1 - p~) with one success and one failure added; the
        # power at min_difference was silently missing (found from outside).
        runs = np.concatenate([v for s in samples for v in s.values])
        tilde = (float(runs.sum()) + 1.0) / (runs.size + 2.0)
        sd = math.sqrt(tilde * (1.0 - tilde))
    # A deterministic side is known values, not a sample: the test is Welch's one-sample t
    # of the other side's runs, and so is its power (a two-sample model with that side's
    # one run per map read 0.27 where the test decided 99 % of the time, found from outside).
    fixed = [s.deterministic for s in samples[:2]]
    one_sample = fixed[0] != fixed[1]
    if one_sample:
        n1 = n2 if fixed[0] else n1
    if effect is not None and math.isfinite(effect) and not sd:
        # Said, not silently left out: no spread to standardise the effect by.
        out["power_effect"] = (f"{what} {abs(effect):.6g}: no power, every run agrees "
                               "(no spread to read it from)")
        return out
    if effect is None or not math.isfinite(effect) or not sd or n1 < 2 or (
            n2 < 2 and not one_sample):
        return out
    d = abs(effect) / sd
    out["effect_size"] = {"name": "effect of interest / pooled within-map sd", "value": d}
    out["power_effect"] = f"{what} {abs(effect):.6g} (standardised {d:.3g})"
    out["power"] = stats.power(d, n1, n2, alpha=alpha, alternative=alternative,
                               one_sample=one_sample)
    out["power_target"] = POWER_TARGET
    need = stats.seeds_for_power(d, alpha=alpha, target=POWER_TARGET, alternative=alternative,
                                 one_sample=one_sample)
    out["seeds_needed"] = None if need is None else math.ceil(need / max(n_maps, 1))
    return out


def _equivalence_power(margin: float | None, samples: Sequence[CellSample], n: int,
                       alpha: float, n_maps: int) -> dict[str, Any]:
    """Return power and seeds-needed of "equivalent within ±margin" when nothing differs.

    Stratified TOST with Welch variances at `alpha` per side: two arms of `n` runs (over
    `n_maps` maps) and the pooled within-map sd, the difference's sd per run sqrt(2) of it,
    on about 2 (N - 1) degrees of freedom (`stats.tost_power`).
    """
    out: dict[str, Any] = {"power": None, "seeds_needed": None, "power_target": None,
                           "power_effect": None}
    sd = _within_sd(samples)
    per_map = n // max(n_maps, 1)
    if margin is None or not math.isfinite(margin) or not sd or per_map < 2:
        return out
    out["effect_size"] = {"name": "margin / pooled within-map sd", "value": margin / sd}
    out["power_effect"] = (f"no difference, decided within the margin ±{margin:g} "
                           f"(stratified TOST at {alpha:g} per side)")

    def power(k: int) -> float:
        return stats.tost_power(k, margin, sd * math.sqrt(2), alpha=alpha, strata=n_maps,
                                df_ratio=2.0)

    out.update(power=power(per_map), power_target=POWER_TARGET,
               seeds_needed=stats.seeds_for(power, POWER_TARGET, MAX_SEEDS_TO_DECIDE))
    return out


# --------------------------------------------------------------------------- kinds

def evaluate_value(block: Any, sample: CellSample, rng: np.random.Generator) -> Outcome:
    """Evaluate a value block: a condition's aggregate against the published band.

    `aggregate: std` is the pooled within-map sd (spread across seeds, not across maps).
    """
    how = block.aggregate or "mean"
    band, tol, published = band_of(block.expect)

    def statistic(*cells: np.ndarray, axis: int = -1) -> Any:
        return _over_maps(cells, how, axis=axis)

    fixed = [sample.deterministic] * len(sample.values)
    estimate, ci, exact = _ci(sample.values, statistic, rng, how=how, fixed=fixed, band=band,
                              binary=sample.binary, single=True, fraction=sample.fraction,
                              space=_value_space(sample))
    verdict, reason = _decide_band(estimate, ci, exact, band)
    ev = _base_evidence([sample])
    ev.update({"aggregate": estimate, "ci": ci.as_list(), "ci_method": ci.method,
               **_resampling(ci),
               "exact": exact, **_band_test(exact),
               "p_outside": None if exact else p_outside(estimate, ci, band),
               "sd": _spread([sample])})
    if not exact:
        # A success rate is decided by its Wilson interval: the binomial's power, exactly.
        rate = sample.binary and how == "mean" and ci.method.startswith("Wilson")
        ev.update(_band_power(ci, band, _runs_per_map(sample), len(sample.values),
                              "rate" if rate else how, estimate=estimate,
                              space=_value_space(sample)))
    else:
        ev["seeds_needed"] = None
    if verdict == INCONCLUSIVE and ev.get("seeds_needed") and not _drops_decide(ev):
        reason += _decide_advice(ev["seeds_needed"], sample.n_per_map, sample.dropped)
    return _outcome(verdict, estimate, published, band, tol, ev, _map_items(sample, how), reason)


def _pair_maps(method: CellSample, base: CellSample) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Return (map, method values, baseline values) for the maps both conditions ran."""
    b_by_map = dict(zip(base.maps, base.values, strict=True))
    pairs = [(m, v, b_by_map[m]) for m, v in zip(method.maps, method.values, strict=True)
             if m in b_by_map]
    if not pairs:
        raise EvaluationError(
            f"'baseline' must share maps with the method (got {method.maps} vs {base.maps})"
        )
    return pairs


def evaluate_comparison(
    block: Any, method: CellSample, baselines: Sequence[CellSample], rng: np.random.Generator
) -> Outcome:
    """Evaluate a comparison block: method versus baseline(s), per map or pooled."""
    how, diff = block.aggregate or "mean", block.difference
    band, tol, published = band_of(block.expect)
    samples = [method, *baselines]
    ev = _base_evidence(samples)
    binary = all(s.binary for s in samples)
    items: list[dict[str, Any]] = []
    # Each item is one (baseline, map) or one baseline pooled: its own strata and statistic.
    # cells: the (condition, map) arrays; the same array object is the same cell.
    units: list[tuple[str, str, list[np.ndarray], list[bool], int]] = []
    for base in baselines:
        if block.per in ("map", "instance"):
            for m, mv, bv in _pair_maps(method, base):
                units.append((f"{m} vs {base.condition}", base.condition, [mv, bv],
                              [method.deterministic, base.deterministic], 1))
        else:
            units.append((f"pooled vs {base.condition}", base.condition,
                          [*method.values, *base.values],
                          [method.deterministic] * len(method.values)
                          + [base.deterministic] * len(base.values), len(method.values)))

    def unit_stat(k: int) -> Callable[..., Any]:
        def statistic(*cells: np.ndarray, axis: int = -1) -> Any:
            m = _over_maps(cells[:k], how, axis=axis)
            b = _over_maps(cells[k:], how, axis=axis)
            return difference(m, b, diff)
        return statistic

    flat: list[np.ndarray] = []
    flat_fixed: list[bool] = []
    spans: list[tuple[int, int, int]] = []
    for label, cond, cells, fixed, k in units:
        start = len(flat)
        flat.extend(cells)
        flat_fixed.extend(fixed)
        spans.append((start, len(flat), k))
        with np.errstate(all="ignore"):
            value = float(unit_stat(k)(*cells))
        items.append({"label": label, "map": label.split(" vs ")[0], "condition": cond,
                      "value": finite(value)})

    def overall(*cells: np.ndarray, axis: int = -1) -> Any:
        vals = [unit_stat(k)(*cells[s:e], axis=axis) for s, e, k in spans]
        return stats.aggregate(_stack_last(vals), how, axis=-1)

    if any(it["value"] is None for it in items):
        bad = [it["label"] for it in items if it["value"] is None]
        by_name = {b.condition: b for b in baselines}
        if all(not by_name[it["condition"]].deterministic for it in items
               if it["value"] is None) and not method.deterministic:
            # Sampled runs whose baseline mean happened to be 0 (no success on a map in 10
            # seeds at p = 0.3): a sampling accident, not a defect of the claim, which was
            # an error 3 % of the time (found from outside).
            return _outcome(INCONCLUSIVE, None, published, band, tol, ev, items, (
                f"the {diff.replace('_', ' ')} is undefined for {', '.join(bad)}: the "
                "baseline's aggregate is 0 in these runs, so no interval can be taken; more "
                "seeds, or an absolute difference, would define it"))
        raise EvaluationError(f"'difference' must be finite (got undefined for {bad}; "
                              "a baseline of 0?)")
    estimate, ci, exact = _ci(flat, overall, rng, how=how, fixed=flat_fixed, binary=binary,
                              band=band, samples=samples)
    space = _difference_space(samples, how, diff)
    ci = _clipped(ci, space)
    n_maps = len(method.maps)
    # Each item's (interval, estimate, maps), where every item must be inside the band.
    every: list[tuple[stats.Interval, float, int]] = []
    if block.require == "aggregate":
        verdict, reason = _decide_band(estimate, ci, exact, band)
    else:
        for it, (_label, _cond, cells, fixed, k) in zip(items, units, strict=True):
            est, ici, iexact = _ci(cells, unit_stat(k), rng, how=how, fixed=fixed,
                                   binary=binary, band=band, samples=samples)
            ici = _clipped(ici, space)
            every.append((ici, est, 1 if block.per in ("map", "instance") else n_maps))
            v, _ = _decide_band(est, ici, iexact, band)
            it.update({"ci": ici.as_list(), "ci_method": ici.method, "verdict": v,
                       "p_outside": None if iexact else p_outside(est, ici, band),
                       "alpha_outside": ALPHA_OUTSIDE})
        _holm_downgrade(items, "items")
        verdict = combine([it["verdict"] for it in items])
        shown = f"[{band[0]:.6g}, {band[1]:.6g}]"
        by = {v: [it["label"] for it in items if it["verdict"] == v]
              for v in (NOT_REPRODUCED, INCONCLUSIVE, ERROR)}
        said = [f"{what} {shown}: {', '.join(by[v])}" for v, what in (
            (NOT_REPRODUCED, "outside the band"), (INCONCLUSIVE, "not decided against the band"),
            (ERROR, "not evaluated against the band")) if by[v]]
        reason = "every item inside the band" if verdict == REPRODUCED else "; ".join(said)
        notes = [f"{it['label']}: {it['holm_note']}" for it in items if "holm_note" in it]
        if notes:
            reason += "; " + "; ".join(notes)
    ev.update({"aggregate": estimate, "ci": ci.as_list(), "ci_method": ci.method,
               **_resampling(ci),
               "exact": exact, "difference": diff, "per": block.per, "require": block.require,
               **_band_test(exact),
               "p_outside": None if exact or block.require != "aggregate"
               else p_outside(estimate, ci, band), "seeds_needed": None})
    if block.require == "every" and not exact:
        # The items' Holm-adjusted p, where adjusted: the raw smallest item p of a part that
        # survived Holm within it is below alpha / k, so Holm across the parts could never
        # reach it (an all-of claim at its band's edge was not reproduced 9 % of the time
        # where Holm over every item gives 1.8 %; found from outside).
        tested = [it.get("p_outside_holm", it["p_outside"]) for it in items
                  if it.get("p_outside") is not None]
        ev["p_outside"] = min(tested) if tested else None
    if not exact:
        # A difference of sds is not one sd's chi-square interval: the means' model for it.
        ev.update(_band_power(ci, band, _runs_per_map(method), n_maps,
                              how if how in ("sum", "min", "max") else "mean",
                              estimate=estimate, space=space, every=every))
        ev["sd"] = _spread(samples)
    if verdict == INCONCLUSIVE and ev.get("seeds_needed") and not _drops_decide(ev):
        reason += _decide_advice(ev["seeds_needed"], method.n_per_map,
                                 sum(c.dropped for c in samples))
    # Weighed over maps as the statistic is (equal maps: the pooled mean, the same number).
    ev["mean_method"] = float(_over_maps(method.values, "mean"))
    # Each baseline counts once, as in the statistic (the aggregate over (instance, baseline)
    # units): pooling their runs weighted a baseline of 20 runs ten times one of 2.
    ev["mean_baseline"] = float(np.mean([_over_maps(b.values, "mean") for b in baselines]))
    return _outcome(verdict, estimate, published, band, tol, ev, items, reason)


def _band_test(exact: bool) -> dict[str, Any]:
    """Return the evidence naming the band's test: none for an exact value, which is compared.

    An exact value beside "band test: TOST at alpha = 0.025 per side" named a test that was
    not run (found from outside).
    """
    if exact:
        return {"band_test": None, "alpha_outside": None}
    return {"band_test": f"TOST at alpha = {TOST_ALPHA:g} per side",
            "alpha_outside": ALPHA_OUTSIDE}


def _value_space(sample: CellSample) -> tuple[float, float]:
    """Return the values a metric of the sample's kind can take: [0, 1] for rates, >= 0 counts."""
    if sample.binary or sample.fraction:
        return 0.0, 1.0
    return (0.0, math.inf) if sample.kind == "count" else (-math.inf, math.inf)


def _difference_space(samples: Sequence[CellSample], how: str, diff: str
                      ) -> tuple[float, float]:
    """Return the values a difference of aggregates can take, given the samples' metrics.

    `audit.params.difference_space` of each sample's values (validation reads the same rule
    from the declared kinds).
    """
    return difference_space([_value_space(s) for s in samples], how, diff)


def _clipped(ci: stats.Interval, space: tuple[float, float]) -> stats.Interval:
    """Return an interval cut to the values its statistic can take (coverage is kept).

    A symmetric interval of 10/10 against 0/10 ran to [0.74, 1.26]: past 1, it could never
    lie inside a band that ends at 1 (found from outside).
    """
    if not math.isfinite(ci.low) or (ci.low >= space[0] and ci.high <= space[1]):
        return ci
    lo, hi = max(ci.low, space[0]), min(ci.high, space[1])
    return replace(ci, low=lo, high=hi, method=f"{ci.method}, cut to [{space[0]:g}, "
                   f"{space[1]:g}]")


def _strata_of(a: CellSample, b: CellSample) -> tuple[list[str], list[np.ndarray],
                                                       list[np.ndarray]]:
    """Return (maps, a's values, b's values) on the maps both conditions ran: the strata."""
    b_by_map = dict(zip(b.maps, b.values, strict=True))
    maps = [m for m in a.maps if m in b_by_map]
    if not maps:
        raise EvaluationError(f"'b' must share maps with 'a' (got {a.maps} vs {b.maps})")
    a_by_map = dict(zip(a.maps, a.values, strict=True))
    return maps, [a_by_map[m] for m in maps], [b_by_map[m] for m in maps]


# Which test decides a significance block (`_difference_test`), as the evidence names it.
_P_KINDS = {"permutation": "permutation",
            "both": "the larger of a studentised permutation test's and Welch's t-test's",
            "welch": "Welch's t-test against the deterministic condition's values"}
_P_NOTES = {"permutation": "", "both": " (the larger of the studentised permutation test's "
            "and Welch's)", "welch": " (Welch's t against the deterministic condition)"}


def _difference_test(a: CellSample, b: CellSample, xs: Sequence[np.ndarray],
                     ys: Sequence[np.ndarray]) -> str:
    """Return the test of a difference that holds its level on these samples.

    "permutation": the stratified permutation test of the weighted difference, exact where
    the runs of a map are exchangeable, valid where only the means are equal when each map's
    arms have equal sizes (and a 0/1 metric with equal rates is exchangeable). "both": a map's
    arms differ in size and the metric is not 0/1, where that test held no level (4 seeds at
    sd 3 against 30 at sd 1, equal means: 31 % at alpha 0.05, found from outside): p is the
    larger of the studentised permutation test's (valid in large samples, 10 % there) and
    Welch's (4 %, but 7 % on 5 lognormal runs against 15), so it holds where either does
    (4.0 % and 3.0 % in the calibration table; power 0.29 against 0.31 at a 0.4 sd shift, 5
    against 15 seeds on 4 maps). Arms of different shapes on skewed runs still lose it
    (docs/statistics.md). "welch": one side is deterministic, a known value per map, not a
    draw to permute (the permutation test found a 1 sd shift 11 % of the time at 10 seeds on
    2 maps; Welch's one-sample t 99 %). A stochastic side with one run on some map has no
    variance there: the permutation test alone.
    """
    if not _welch_strata(a, b, xs, ys):
        # No map where each stochastic side has two runs: no variance to read Welch's t
        # from (it errored, found from outside): the permutation test alone.
        return "permutation"
    if a.deterministic != b.deterministic:
        return "welch"
    if a.deterministic or (a.binary and b.binary):
        return "permutation"
    if any(x.size != y.size for x, y in zip(xs, ys, strict=True)):
        return "both"
    return "permutation"


def _welch_strata(a: CellSample, b: CellSample, xs: Sequence[np.ndarray],
                  ys: Sequence[np.ndarray]) -> list[int]:
    """Return the maps where each stochastic side has two or more runs: Welch's strata.

    A map where a side kept one run has no variance there. Welch's test on the other maps
    still tests the same null (equal means on every map), so as the guard beside the
    permutation test over all maps it keeps the level: left out of it entirely, one map
    with a single run let the permutation test alone decide, 32 % false positives at 5
    seeds (sd 3) against 30 (sd 1) (found from outside).
    """
    return [h for h, (x, y) in enumerate(zip(xs, ys, strict=True))
            if (a.deterministic or x.size >= 2) and (b.deterministic or y.size >= 2)]


def _settle_p(
    xs: list[np.ndarray], ys: list[np.ndarray], block: Any, rng: np.random.Generator,
    max_permutations: int, mid_p: bool, studentise: bool = False,
) -> tuple[stats.PermutationResult, list[int]]:
    """Run the stratified test, raising the permutations while p's interval straddles alpha."""
    n = block.permutations
    tried = [n]
    res = stats.stratified_permutation_test(xs, ys, alternative=block.alternative,
                                            permutations=n, rng=rng, mid_p=mid_p,
                                            studentise=studentise)
    while not res.exact:
        lo, hi = res.mc_interval(P_LEVEL)
        if not (lo < block.alpha <= hi) or n >= max_permutations:
            break
        n = min(n * 5, max_permutations)
        tried.append(n)
        res = stats.stratified_permutation_test(xs, ys, alternative=block.alternative,
                                                permutations=n, rng=rng, mid_p=mid_p,
                                                studentise=studentise)
    return res, tried


def evaluate_significance(
    block: Any, a: CellSample, b: CellSample, rng: np.random.Generator,
    max_permutations: int = MAX_PERMUTATIONS,
) -> Outcome:
    """Evaluate a significance block: a permutation test of a versus b within maps.

    The test permutes within each map both conditions ran (strata); the statistic is the
    weighted sum of per-map mean differences. Discrete metrics get the mid-p value.
    `expect: not significant` is reproduced only by an equivalence test (stratified TOST
    at alpha) against the block's `margin`; without a margin it is inconclusive.
    """
    maps, xs, ys = _strata_of(a, b)
    nx, ny = sum(v.size for v in xs), sum(v.size for v in ys)
    if nx < 2 or ny < 2:
        raise EvaluationError(
            f"'a' and 'b' must each have two or more runs (got {nx} and {ny})"
        )
    mid_p = a.discrete or b.discrete
    test = _difference_test(a, b, xs, ys)
    welch = None
    if test != "permutation":
        keep = _welch_strata(a, b, xs, ys)
        welch = stats.stratified_welch_test([xs[h] for h in keep], [ys[h] for h in keep],
                                            alternative=block.alternative,
                                            fixed_x=a.deterministic, fixed_y=b.deterministic)
    if test == "welch":
        res = stats.PermutationResult(welch.statistic, welch.p_value, 0, True,
                                      block.alternative, strata=len(xs))
        tried: list[int] = []
        p_value, mid_p = welch.p_value, False
    else:
        res, tried = _settle_p(xs, ys, block, rng, max(max_permutations, block.permutations),
                               mid_p, studentise=test == "both")
        p_value = res.p_value if welch is None else max(res.p_value, welch.p_value)
    lo, hi = res.mc_interval(P_LEVEL)
    significant = p_value < block.alpha
    # The permutations' Monte-Carlo error matters only where Welch's p does not settle it.
    unstable = (not res.exact and lo < block.alpha <= hi
                and (welch is None or welch.p_value < block.alpha))
    direction_ok = (block.direction is None
                    or (block.direction == "greater" and res.statistic > 0)
                    or (block.direction == "less" and res.statistic < 0))
    margin = getattr(block, "margin", None)
    equivalence = None
    note = " (mid-p)" if mid_p and test == "permutation" else _P_NOTES[test]
    p_text = f"p = {p_value:.4g}{note}"
    not_below = f"{p_text} >= alpha = {block.alpha}"
    caveat = ""  # why the p-value did not decide the claim, shown beside it in the report
    # The smallest p any data could give: the observed arrangement of the runs alone (half
    # of it for the mid-p value), doubled for a two-sided test, whose p is twice the
    # smaller one-sided p whatever the arms' sizes (3 against 4 runs: 2/35 = 0.057, where
    # 1/35 let a p that could not be smaller read "not reproduced", found from outside).
    # (Capped: thousands of runs have more arrangements than a float holds.)
    partitions = min(math.prod(math.comb(x.size + y.size, x.size)
                               for x, y in zip(xs, ys, strict=True)), 10 ** 12)
    factor = (2.0 if block.alternative == "two-sided" else 1.0) * (0.5 if mid_p else 1.0)
    floor = factor / partitions if test != "welch" else 0.0  # a t-test has no smallest p
    if unstable:
        verdict = INCONCLUSIVE
        caveat = (f"its {int(P_LEVEL * 100)} % Monte-Carlo interval [{lo:.4g}, {hi:.4g}] "
                  f"straddles alpha = {block.alpha} even at {res.permutations} permutations")
        reason = f"{p_text}, {caveat}"
    elif block.expect == "significant" and not significant and floor >= block.alpha:
        # No arrangement of these runs could give p < alpha: not finding it is no evidence.
        verdict = INCONCLUSIVE
        reachable = _seeds_to_reach(block.alpha, factor, len(xs))
        caveat = (f"but with {nx} and {ny} runs the test cannot reach alpha: its smallest "
                  f"possible p is {floor:.4g} ({partitions:g} arrangements of the runs)"
                  + (f"; with {reachable} seeds per map in each condition it could"
                     if reachable is not None and not (a.deterministic or b.deterministic)
                     else "; with more maps it could" if a.deterministic and b.deterministic
                     else ""))
        reason = f"{not_below}, {caveat}"
    elif block.expect == "significant":
        verdict = REPRODUCED if significant and direction_ok else NOT_REPRODUCED
        reason = f"{p_text} {'<' if significant else '>='} alpha = {block.alpha}"
        pooled = np.concatenate([*xs, *ys])
        if not significant and np.ptp(pooled) == 0:
            # The p of 1 says nothing the runs do not: say what they are (found from outside:
            # 32 runs at 0 read as a test that looked and found nothing).
            reason += (f": every run of both conditions is {float(pooled[0]):.6g}, no "
                       "difference to find")
        if significant and not direction_ok:
            caveat = f"but the difference {res.statistic:.4g} is not {block.direction}"
            reason += f", {caveat}"
    elif significant:
        verdict = NOT_REPRODUCED
        reason = f"{p_text} < alpha = {block.alpha}: a difference was found"
    elif margin is None:
        verdict = INCONCLUSIVE
        caveat = ("but no equivalence 'margin' is stated: a test that finds nothing is not "
                  "evidence of no difference")
        reason = f"{not_below}, {caveat}"
    elif (few := min(c.size for c in (*xs, *ys))) < 2:
        verdict = INCONCLUSIVE
        caveat = (f"but an equivalence test needs two or more runs per map in each condition "
                  f"(got {few})")
        reason = f"{not_below}, {caveat}"
    elif not (a.binary and b.binary) and not (a.deterministic and b.deterministic) and all(
            np.ptp(c) == 0 for s_, cells in ((a, xs), (b, ys)) if not s_.deterministic
            for c in cells):
        # Runs of a stochastic solver that all agree are no evidence that the next ones
        # would: equivalence cannot rest on a spread of zero (a 0/1 metric has its
        # Agresti–Caffo spread, below).
        verdict = INCONCLUSIVE
        caveat = ("but every run of the stochastic condition agrees, so the spread behind an "
                  "equivalence test cannot be estimated")
        reason = f"{not_below}, {caveat}"
    else:
        try:
            equivalence = stats.stratified_tost(xs, ys, float(margin), alpha=block.alpha,
                                                binary=a.binary and b.binary)
        except ValueError as exc:
            raise EvaluationError(str(exc)) from None
        verdict = REPRODUCED if equivalence.equivalent else INCONCLUSIVE
        reason = (f"{not_below}; equivalence within ±{margin:g} "
                  f"(stratified TOST) p = {equivalence.p_value:.4g} "
                  f"{'<' if equivalence.equivalent else '>='} {block.alpha}")
    ev = _base_evidence([a, b])
    ev.update({
        "statistic": res.statistic,
        "statistic_name": "weighted sum over maps of mean(a) - mean(b)" if res.strata > 1
        else "mean(a) - mean(b)", "strata": res.strata,
        # (A count's permutation p is a mid-p; beside Welch's, the larger is named, not it.)
        "p_value": p_value, "p_kind": ("mid-p" if mid_p and test == "permutation"
                                       else _P_KINDS[test]),
        "p_permutation": None if test == "welch" else res.p_value,
        "p_welch": None if welch is None else welch.p_value,
        "welch_df": None if welch is None or not math.isfinite(welch.df) else welch.df,
        # Welch's p is analytic: no Monte-Carlo error to show ("± 0", found from outside).
        "p_mc_se": None if test == "welch" else res.mc_se,
        "p_interval": None if test == "welch" else [lo, hi],
        "p_level": P_LEVEL, "permutations": None if test == "welch" else res.permutations,
        "permutations_tried": tried or None,
        "exact_test": None if test == "welch" else res.exact, "alpha": block.alpha,
        "alternative": block.alternative,
        "unstable_p": unstable, "significant": significant, "caveat": caveat or None,
        "aggregate": res.statistic, "mean_a": float(_over_maps(xs, "mean")),
        "mean_b": float(_over_maps(ys, "mean")), "p_adjusted": None,
        "sd": _spread([a, b]),
        # Only a 'not significant' claim is sunk by a (false) significant result.
        "p_outside": p_value if block.expect == "not significant" else None,
        "alpha_outside": block.alpha,
    })
    ci = _difference_interval(xs, ys, a, b)
    ev.update({"ci": None if ci is None else ci.as_list(),
               "ci_method": None if ci is None else ci.method})
    if (ev["sd"] or 0.0) > 0:  # the difference in units of the seed-to-seed spread
        ev["observed_effect"] = {"name": "difference / pooled within-map sd",
                                 "value": res.statistic / ev["sd"]}
    if equivalence is not None:
        ev["equivalence"] = {"test": "stratified TOST (Welch)", "margin": equivalence.margin,
                             "p_value": equivalence.p_value, "df": equivalence.df}
    if block.expect == "not significant":
        # Decided by the equivalence test, so its power: the difference test's at the margin
        # read 0.34 at 20 seeds where TOST is passed 3 % of the time (found from outside).
        ev.update(_equivalence_power(None if margin is None else float(margin), [a, b],
                                     min(nx, ny), block.alpha, len(maps)))
    else:
        minimum = block.min_difference
        ev.update(_shift_power(None if minimum is None else float(minimum),
                               "the stated minimum difference", [a, b], nx, ny, block.alpha,
                               len(maps), block.alternative))
    items = _map_items(a, "mean") + _map_items(b, "mean")
    # "No difference" with a margin is an equivalence band around 0: shown as the band.
    band, tolerance = None, None
    if block.expect == "not significant" and margin is not None:
        band = [-float(margin), float(margin)]
        tolerance = {"absolute": float(margin), "reason": "the claim's equivalence margin"}
    return _outcome(verdict, res.statistic, None, band, tolerance, ev, items, reason)


def _difference_interval(xs: Sequence[np.ndarray], ys: Sequence[np.ndarray], a: CellSample,
                         b: CellSample) -> stats.Interval | None:
    """Return the CI of the permutation test's statistic (the effect), or None if undefined.

    The statistic is a fixed-weight sum of per-map mean differences, so the delta-method
    interval of cell means is exact in form; it is shown, never used for the verdict.
    """
    k = len(xs)
    w = stats.stratum_weights(xs, ys)

    def effect(*cells: np.ndarray, axis: int = -1) -> Any:
        return sum(w[m] * (np.mean(cells[m], axis=axis) - np.mean(cells[k + m], axis=axis))
                   for m in range(k))

    ci = stats.delta_t_interval([*xs, *ys], effect, level=CI_LEVEL,
                                binary=a.binary and b.binary,
                                fixed=[a.deterministic] * k + [b.deterministic] * k)
    return None if not (math.isfinite(ci.low) and math.isfinite(ci.high)) else ci


def rounding_interval(value: float, decimals: int) -> tuple[float, float]:
    """Return the values that round to `value` at `decimals` places: value ± half a unit."""
    half = 0.5 * 10.0 ** (-decimals)
    return (value - half, value + half)


def evaluate_consistency(block: Any) -> Outcome:
    """Evaluate a consistency block by interval arithmetic over the published roundings."""
    items = block.item_list()
    how = block.aggregate or "mean"
    values = np.array([it.value for it in items], dtype=float)
    los = values - 0.5 * 10.0 ** (-block.decimals)
    his = values + 0.5 * 10.0 ** (-block.decimals)
    if block.check == "item":
        idx = [it.label for it in items].index(block.item)
        point, interval = float(values[idx]), [float(los[idx]), float(his[idx])]
    else:
        # Every aggregate offered is monotone in each item, so the bounds map to bounds.
        point = float(stats.aggregate(values, how))
        interval = [float(stats.aggregate(los, how)), float(stats.aggregate(his, how))]
    pd = block.decimals if block.published_decimals is None else block.published_decimals
    plo, phi = rounding_interval(float(block.published), pd)
    tdict: dict[str, Any] = {"rounding": {"decimals": block.decimals, "published_decimals": pd}}
    if block.tolerance is not None:
        t = block.tolerance
        widen = t.absolute if t.absolute is not None else t.relative * abs(block.published)
        plo, phi = plo - widen, phi + widen
        tdict.update({"absolute": t.absolute} if t.absolute is not None
                     else {"relative": t.relative})
    tdict["reason"] = block.reason or "the published figures are rounded"
    # A tiny slack absorbs binary floating point at the exact rounding boundaries.
    slack = 1e-9 * max(1.0, abs(plo), abs(phi))
    consistent = interval[0] <= phi + slack and plo - slack <= interval[1]
    verdict = REPRODUCED if consistent else NOT_REPRODUCED
    subject = f"item {block.item!r}" if block.check == "item" else f"the {how} of the items"
    reason = (f"{subject} is {point:.6g}, within rounding [{interval[0]:.6g}, {interval[1]:.6g}]; "
              f"the published {block.published:g} covers [{plo:.6g}, {phi:.6g}]: "
              f"{'consistent' if consistent else 'inconsistent'}")
    ev = {"aggregate": point, "ci": interval, "ci_level": None, "deterministic": True,
          "n": len(items), "seeds_run": None, "seeds_needed": None, "interval": "rounding",
          "check": block.check}
    out_items = [{"label": it.label, "value": it.value} for it in items]
    return _outcome(verdict, point, float(block.published), [plo, phi], tdict, ev, out_items,
                   reason)


def evaluate_sensitivity(
    block: Any, x: CellSample, y: CellSample, rng: np.random.Generator
) -> Outcome:
    """Evaluate a sensitivity block: agg(setting x) - agg(setting y) against min_difference."""
    how, m = block.aggregate or "mean", float(block.min_difference)
    k = len(x.values)

    def statistic(*cells: np.ndarray, axis: int = -1) -> Any:
        return (_over_maps(cells[:k], how, axis=axis)
                - _over_maps(cells[k:], how, axis=axis))

    fixed = [x.deterministic] * k + [y.deterministic] * len(y.values)
    estimate, interval, exact = _ci([*x.values, *y.values], statistic, rng, how=how,
                                    fixed=fixed, binary=x.binary and y.binary, band=(-m, m),
                                    samples=(x, y))
    # Cut to the values a difference of the two aggregates can take, as a comparison's is:
    # [0.77, 1.20] for two success rates (found from outside).
    interval = _clipped(interval, _difference_space([x, y], how, "absolute"))
    lo, hi = interval.low, interval.high
    if not (math.isfinite(lo) and math.isfinite(hi)):
        band = [-m, m]
        verdict = INCONCLUSIVE
    elif block.direction == "greater":
        band = [m, math.inf]
        verdict = REPRODUCED if lo >= m else NOT_REPRODUCED if hi < m else INCONCLUSIVE
    elif block.direction == "less":
        band = [-math.inf, -m]
        verdict = REPRODUCED if hi <= -m else NOT_REPRODUCED if lo > -m else INCONCLUSIVE
    else:
        band = [-m, m]  # the band the difference must leave
        if lo >= m or hi <= -m:
            verdict = REPRODUCED
        elif -m < lo and hi < m:
            verdict = NOT_REPRODUCED
        else:
            verdict = INCONCLUSIVE
    shown = (f"{int(CI_LEVEL * 100)} % CI [{lo:.6g}, {hi:.6g}] ({interval.method})"
             if math.isfinite(lo) and math.isfinite(hi) else f"no interval ({interval.method})")
    reason = (f"{block.parameter}={block.settings[0]!r} minus {block.parameter}="
              f"{block.settings[1]!r}: {estimate:.6g}, {shown}, required {_required(block, m)}")
    ev = _base_evidence([x, y])
    ev.update({"aggregate": estimate, "ci": interval.as_list(), "ci_method": interval.method,
               **_resampling(interval),
               "exact": exact, "parameter": block.parameter, "settings": list(block.settings),
               "min_difference": m, "seeds_needed": None,
               "aggregate_x": float(_over_maps(x.values, how)),
               "aggregate_y": float(_over_maps(y.values, how))})
    if not exact:
        ev.update(_refute_power(interval, m, min(x.n_per_map, y.n_per_map), len(x.maps),
                                block.direction is not None))
        ev["sd"] = _spread([x, y])
        ev.update(p_outside=_p_refuted(estimate, interval, m, block.direction),
                  alpha_outside=ALPHA_OUTSIDE)
    n_run = min(x.n_per_map, y.n_per_map)
    if verdict == INCONCLUSIVE and ev.get("seeds_needed") and ev["seeds_needed"] > n_run:
        reason += (f"; about {ev['seeds_needed']} seeds per map would show a setting that "
                   f"changes nothing to differ by less than {m:g}, {POWER_TARGET:.0%} of "
                   "the time")
    elif verdict == INCONCLUSIVE and ev.get("seeds_needed"):
        reason += (f"; the {n_run} seeds per map run already show a setting that changes "
                   f"nothing to differ by less than {m:g}, {POWER_TARGET:.0%} of the time, "
                   "so it is this sample, not the design, that leaves it undecided")
    items = _map_items(x, how) + _map_items(y, how)
    for it, setting in zip(items, [block.settings[0]] * len(x.maps) + [block.settings[1]]
                           * len(y.maps), strict=True):
        it["setting"] = setting
    shown_band = [b if math.isfinite(b) else None for b in band]
    # The band is a least difference, in either sign or one: no ± tolerance around m (an
    # undirected "± 1" beside the band [-1, 1] read as the region to be inside).
    tol = {"reason": f"the claim states the least difference: {_required(block, m)}"}
    return _outcome(verdict, estimate, m, shown_band, tol, ev, items, reason)


def _p_refuted(estimate: float, ci: stats.Interval, m: float, direction: str | None
               ) -> float | None:
    """Return the two-sided p of "the settings differ by at least m" (small: refuted).

    Read off the interval as `p_outside` is, so p < 1 - CI_LEVEL exactly where the verdict
    is "not reproduced" (the interval inside (-m, m), or below m for a direction): Holm
    across an all-of claim's parts can then adjust it, which it skipped for want of a p
    (found from outside).
    """
    if not (math.isfinite(ci.low) and math.isfinite(ci.high) and math.isfinite(estimate)):
        return None
    below = _tail(m - estimate, ci.high - estimate, ci)  # evidence the difference is below m
    above = _tail(estimate + m, estimate - ci.low, ci)  # evidence it is above -m
    one = {"greater": below, "less": above}.get(direction or "", max(below, above))
    return min(1.0, 2.0 * one)


def _required(block: Any, m: float) -> str:
    """Return what a sensitivity block requires of the difference, in its direction."""
    if block.direction == "greater":
        return f"difference >= {m:g}"
    if block.direction == "less":
        return f"difference <= {-m:g}"
    return f"|difference| >= {m:g}"


def _drops_decide(ev: dict[str, Any]) -> bool:
    """Return whether a condition lost so many runs that the drop rule decides the block.

    More seeds then are no advice: the share dropped, not the number kept, leaves it
    undecided (found from outside: "about 3 seeds per map" for a claim that ran 4 and
    kept one).
    """
    return (ev.get("dropped_share") or 0.0) > MAX_DROPPED_SHARE


def _too_many_dropped(outcome: Outcome) -> Outcome:
    """Make an outcome inconclusive where a condition lost over MAX_DROPPED_SHARE of its runs."""
    ev = outcome.evidence
    share = ev.dropped_share or 0.0
    if share > MAX_DROPPED_SHARE and outcome.verdict != ERROR:
        return replace(outcome, verdict=INCONCLUSIVE, evidence=replace(
            ev, seeds_needed=None), reason=(
            f"inconclusive: {share:.0%} of {ev.dropped_condition}'s runs had no finite value "
            f"and were dropped ({ev.dropped_runs} of {ev.n + ev.dropped_runs} runs in all; "
            f"more than the {MAX_DROPPED_SHARE:.0%} a condition may lose); on the rest, "
            f"{outcome.verdict}: {outcome.reason}"))
    return outcome


def _jointly_binary(samples: dict[str, CellSample]) -> dict[str, CellSample]:
    """Return the samples with undeclared 0/1 metrics read as 0/1 when their runs together are.

    Each sample alone judged an arm at 1.0 in every run a constant continuous sample, so a
    comparison against an arm of 0s and 1s lost its variance (Agresti–Caffo dropped for a
    zero): 87.8 % coverage at 20 seeds, 99.6 % declared (found from outside). The claim's
    runs hold both 0 and 1 and nothing else: every sample is then 0/1.
    """
    values = [v for s in samples.values() for v in s.values]
    undeclared = [s for s in samples.values() if s.kind == "continuous" and not s.binary]
    if not undeclared or not all(s.kind in ("continuous", "binary") for s in samples.values()):
        return samples
    if not stats.is_binary(*values) or len(np.unique(np.concatenate(values))) != 2:
        return samples
    return {name: replace(s, kind="binary") if s.kind == "continuous" else s
            for name, s in samples.items()}


def evaluate_block(
    block: Any, samples: dict[str, CellSample], rng: np.random.Generator | None = None
) -> Outcome:
    """Evaluate any block given its samples: keys are condition names (sensitivity: x, y).

    Without `rng` the statistics draw from `evidence_rng(block, samples)`.
    """
    if rng is None:
        rng = evidence_rng(block, samples)
    samples = _jointly_binary(samples)
    if block.kind == "value":
        return _too_many_dropped(evaluate_value(block, samples[block.condition], rng))
    if block.kind == "comparison":
        names = [block.baseline] if isinstance(block.baseline, str) else list(block.baseline)
        return _too_many_dropped(
            evaluate_comparison(block, samples[block.method], [samples[n] for n in names], rng))
    if block.kind == "significance":
        return _too_many_dropped(
            evaluate_significance(block, samples[block.a], samples[block.b], rng))
    if block.kind == "consistency":
        return evaluate_consistency(block)
    if block.kind == "sensitivity":
        return _too_many_dropped(evaluate_sensitivity(block, samples["x"], samples["y"], rng))
    raise ValueError(f"'kind' must be a block kind (got {block.kind!r})")
