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
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from audit import stats
from audit.errors import EvaluationError

__all__ = [
    "CI_LEVEL",
    "ERROR",
    "INCONCLUSIVE",
    "MAX_PERMUTATIONS",
    "NOT_REPRODUCED",
    "P_LEVEL",
    "REPRODUCED",
    "VERDICTS",
    "CellSample",
    "Outcome",
    "band_of",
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
    "expected_of",
    "rounding_interval",
    "seeds_to_decide",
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

    def pooled(self) -> np.ndarray:
        """Return every run's value, maps concatenated; shape (sum n_seeds,)."""
        return np.concatenate(self.values)

    @property
    def n_per_map(self) -> int:
        """Return the smallest number of runs on any map."""
        return min(v.size for v in self.values)


@dataclass
class Outcome:
    """The verdict of one claim block with everything needed to show why."""

    verdict: str
    observed: float | None = None
    published: float | list[float] | None = None
    band: list[float] | None = None
    tolerance: dict[str, Any] | None = None
    evidence: dict[str, Any] = field(default_factory=dict)
    items: list[dict[str, Any]] = field(default_factory=list)
    reason: str = ""


# --------------------------------------------------------------------------- bands

def band_of(expect: Any) -> tuple[list[float], dict[str, Any], float | list[float]]:
    """Return (band [lo, hi], tolerance dict, published value) of a numeric expectation."""
    tol = expect.tolerance
    if expect.value is not None:
        v = float(expect.value)
        if tol.absolute is not None:
            half, tdict = tol.absolute, {"absolute": tol.absolute}
        else:
            half, tdict = tol.relative * abs(v), {"relative": tol.relative}
        return [v - half, v + half], {**tdict, "reason": expect.reason}, v
    lo, hi = (float(x) for x in expect.range)
    tdict: dict[str, Any] = {"range": [lo, hi]}
    if tol is not None:
        if tol.absolute is not None:
            lo, hi = lo - tol.absolute, hi + tol.absolute
            tdict["absolute"] = tol.absolute
        else:
            lo, hi = lo - tol.relative * abs(lo), hi + tol.relative * abs(hi)
            tdict["relative"] = tol.relative
    return [lo, hi], {**tdict, "reason": expect.reason}, [float(x) for x in expect.range]


def decide_point(value: float, band: Sequence[float]) -> str:
    """Return reproduced if an exact value lies in the closed band, else not reproduced."""
    if not math.isfinite(value):
        return INCONCLUSIVE
    return REPRODUCED if band[0] <= value <= band[1] else NOT_REPRODUCED


def decide_interval(ci: Sequence[float], band: Sequence[float]) -> str:
    """Return the verdict of an interval against a band: inside, disjoint or straddling."""
    lo, hi = ci
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return INCONCLUSIVE
    if lo == hi:
        return decide_point(lo, band)
    if band[0] <= lo and hi <= band[1]:
        return REPRODUCED
    if hi < band[0] or lo > band[1]:
        return NOT_REPRODUCED
    return INCONCLUSIVE


def seeds_to_decide(
    estimate: float, ci: Sequence[float], edges: Sequence[float], n: int
) -> int | None:
    """Return the seeds per map at which the CI (shrinking as 1/sqrt(n)) clears every edge."""
    finite = [e for e in edges if math.isfinite(e)]
    if not finite or not all(math.isfinite(v) for v in (estimate, *ci)):
        return None
    margin = min(abs(estimate - e) for e in finite)
    half = max(estimate - ci[0], ci[1] - estimate)
    if margin == 0:
        return None  # the estimate sits on an edge: no number of seeds decides
    need = math.ceil(n * (half / margin) ** 2)
    return need if need <= MAX_SEEDS_TO_DECIDE else None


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

def _finite(x: float | None) -> float | None:
    """Return x as a float, or None when it is missing or not finite."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _broadcast_concat(arrays: Sequence[np.ndarray]) -> np.ndarray:
    """Concatenate along the last axis, broadcasting leading (resample) dimensions."""
    lead = np.broadcast_shapes(*(a.shape[:-1] for a in arrays))
    return np.concatenate([np.broadcast_to(a, (*lead, a.shape[-1])) for a in arrays], axis=-1)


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


def _ci(
    samples: Sequence[np.ndarray], statistic: Callable[..., Any], rng: np.random.Generator
) -> tuple[float, list[float], bool]:
    """Return (estimate, [lo, hi], exact) of a statistic over stratified samples."""
    with np.errstate(all="ignore"):
        estimate = float(statistic(*samples, axis=-1))
    exact = stats.is_zero_variance(*samples)
    if exact:
        return estimate, [estimate, estimate], True
    lo, hi = stats.bootstrap_ci(samples, statistic, level=CI_LEVEL, rng=rng)
    return estimate, [lo, hi], False


def _decide_band(
    estimate: float, ci: list[float], exact: bool, band: list[float], n: int
) -> tuple[str, int | None, str]:
    """Return (verdict, seeds needed, reason) of an estimate with its CI against a band."""
    if not math.isfinite(estimate):
        raise EvaluationError(f"'statistic' must be finite (got {estimate!r}); a zero baseline?")
    if exact:
        v = decide_point(estimate, band)
        where = "inside" if v == REPRODUCED else "outside"
        shown = f"[{band[0]:.6g}, {band[1]:.6g}]"
        return v, None, f"exact value {estimate:.6g} {where} the band {shown}"
    v = decide_interval(ci, band)
    text = {REPRODUCED: "inside", NOT_REPRODUCED: "disjoint from", INCONCLUSIVE: "straddles"}[v]
    need = seeds_to_decide(estimate, ci, band, n) if v == INCONCLUSIVE else None
    reason = f"{int(CI_LEVEL * 100)} % CI [{ci[0]:.6g}, {ci[1]:.6g}] {text} the band " \
             f"[{band[0]:.6g}, {band[1]:.6g}]"
    if v == INCONCLUSIVE:
        reason += f"; about {need} seeds per map would decide" if need else \
                  "; the estimate sits at the band's edge"
    return v, need, reason


def _base_evidence(samples: Sequence[CellSample]) -> dict[str, Any]:
    """Return the evidence fields every run-based block shares."""
    return {
        "deterministic": all(s.deterministic for s in samples),
        "seeds_run": min(s.n_per_map for s in samples),
        "n": int(sum(v.size for s in samples for v in s.values)),
        "dropped_runs": int(sum(s.dropped for s in samples)),
        "ci_level": CI_LEVEL,
    }


def _map_items(sample: CellSample, how: str) -> list[dict[str, Any]]:
    """Return one item per map: the aggregate of its runs."""
    return [
        {"label": m, "map": m, "condition": sample.condition,
         "value": float(stats.aggregate(v, how)), "n": int(v.size),
         "sd": float(np.std(v, ddof=1)) if v.size > 1 else 0.0}
        for m, v in zip(sample.maps, sample.values, strict=True)
    ]


def _two_sample_power(
    x: np.ndarray, y: np.ndarray, alpha: float, n_maps: int, alternative: str = "two-sided",
    effect: float | None = None,
) -> dict[str, Any]:
    """Return effect size, power at the runs used and seeds per map needed for 80 % power."""
    name, value = stats.effect_size(x, y)
    if effect is not None:
        value = effect
    out: dict[str, Any] = {"effect_size": {"name": name, "value": _finite(value)}}
    if x.size >= 2 and y.size >= 2:
        proportions = name == "cohens_h"
        out["power"] = stats.power(value, x.size, y.size, alpha=alpha, proportions=proportions,
                                   alternative=alternative)
        need = stats.seeds_for_power(value, alpha=alpha, proportions=proportions,
                                     alternative=alternative)
        out["seeds_needed_power"] = None if need is None else math.ceil(need / max(n_maps, 1))
    return out


# --------------------------------------------------------------------------- kinds

def evaluate_value(block: Any, sample: CellSample, rng: np.random.Generator) -> Outcome:
    """Evaluate a value block: a condition's aggregate against the published band."""
    how = block.aggregate or "mean"
    band, tol, published = band_of(block.expect)

    def statistic(*cells: np.ndarray, axis: int = -1) -> Any:
        return stats.aggregate(_broadcast_concat(cells), how, axis=axis)

    estimate, ci, exact = _ci(sample.values, statistic, rng)
    verdict, need, reason = _decide_band(estimate, ci, exact, band, sample.n_per_map)
    ev = _base_evidence([sample])
    ev.update({"aggregate": estimate, "ci": ci, "seeds_needed": need, "exact": exact,
               "sd": float(np.std(sample.pooled(), ddof=1)) if sample.pooled().size > 1 else 0.0})
    return Outcome(verdict, estimate, published, band, tol, ev, _map_items(sample, how), reason)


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
    items: list[dict[str, Any]] = []
    # Each item is one (baseline, map) or one baseline pooled: its own strata and statistic.
    units: list[tuple[str, str, list[np.ndarray], int]] = []  # label, condition, cells, n_method
    for base in baselines:
        if block.per == "map":
            for m, mv, bv in _pair_maps(method, base):
                units.append((f"{m} vs {base.condition}", base.condition, [mv, bv], 1))
        else:
            units.append((f"pooled vs {base.condition}", base.condition,
                          [*method.values, *base.values], len(method.values)))

    def unit_stat(k: int) -> Callable[..., Any]:
        def statistic(*cells: np.ndarray, axis: int = -1) -> Any:
            m = stats.aggregate(_broadcast_concat(cells[:k]), how, axis=axis)
            b = stats.aggregate(_broadcast_concat(cells[k:]), how, axis=axis)
            return difference(m, b, diff)
        return statistic

    flat: list[np.ndarray] = []
    spans: list[tuple[int, int, int]] = []
    for label, cond, cells, k in units:
        start = len(flat)
        flat.extend(cells)
        spans.append((start, len(flat), k))
        with np.errstate(all="ignore"):
            value = float(unit_stat(k)(*cells))
        items.append({"label": label, "map": label.split(" vs ")[0], "condition": cond,
                      "value": _finite(value)})

    def overall(*cells: np.ndarray, axis: int = -1) -> Any:
        vals = [unit_stat(k)(*cells[s:e], axis=axis) for s, e, k in spans]
        return stats.aggregate(_stack_last(vals), how, axis=-1)

    if any(it["value"] is None for it in items):
        bad = [it["label"] for it in items if it["value"] is None]
        raise EvaluationError(f"'difference' must be finite (got undefined for {bad}; "
                              "a baseline of 0?)")
    estimate, ci, exact = _ci(flat, overall, rng)
    if block.require == "aggregate":
        verdict, need, reason = _decide_band(estimate, ci, exact, band, method.n_per_map)
    else:
        verdicts, needs = [], []
        for it, (_label, _cond, cells, k) in zip(items, units, strict=True):
            est, ici, iexact = _ci(cells, unit_stat(k), rng)
            v, n_need, _ = _decide_band(est, ici, iexact, band, method.n_per_map)
            it.update({"ci": ici, "verdict": v})
            verdicts.append(v)
            needs.append(n_need)
        verdict = combine(verdicts)
        need = max((n for n in needs if n), default=None) if verdict == INCONCLUSIVE else None
        outside = [it["label"] for it in items if it["verdict"] != REPRODUCED]
        reason = ("every item inside the band" if verdict == REPRODUCED else
                  f"items not inside the band [{band[0]:.6g}, {band[1]:.6g}]: {outside}")
    ev.update({"aggregate": estimate, "ci": ci, "seeds_needed": need, "exact": exact,
               "difference": diff, "per": block.per, "require": block.require})
    if not ev["deterministic"]:
        b_pooled = np.concatenate([b.pooled() for b in baselines])
        ev.update(_two_sample_power(method.pooled(), b_pooled, 0.05, len(method.maps)))
        ev["sd"] = float(np.std(np.concatenate([method.pooled(), b_pooled]), ddof=1))
    ev["mean_method"] = float(np.mean(method.pooled()))
    ev["mean_baseline"] = float(np.mean(np.concatenate([b.pooled() for b in baselines])))
    return Outcome(verdict, estimate, published, band, tol, ev, items, reason)


def _settle_p(
    x: np.ndarray, y: np.ndarray, block: Any, rng: np.random.Generator, max_permutations: int
) -> tuple[stats.PermutationResult, list[int]]:
    """Run the permutation test, raising the permutations while p's interval straddles alpha."""
    n = block.permutations
    tried = [n]
    res = stats.permutation_test(x, y, alternative=block.alternative, permutations=n, rng=rng)
    while not res.exact:
        lo, hi = res.mc_interval(P_LEVEL)
        if not (lo < block.alpha <= hi) or n >= max_permutations:
            break
        n = min(n * 5, max_permutations)
        tried.append(n)
        res = stats.permutation_test(x, y, alternative=block.alternative, permutations=n, rng=rng)
    return res, tried


def evaluate_significance(
    block: Any, a: CellSample, b: CellSample, rng: np.random.Generator,
    max_permutations: int = MAX_PERMUTATIONS,
) -> Outcome:
    """Evaluate a significance block: a permutation test of a versus b at alpha."""
    x, y = a.pooled(), b.pooled()
    if x.size < 2 or y.size < 2:
        raise EvaluationError(
            f"'a' and 'b' must each have two or more runs (got {x.size} and {y.size})"
        )
    res, tried = _settle_p(x, y, block, rng, max(max_permutations, block.permutations))
    lo, hi = res.mc_interval(P_LEVEL)
    significant = res.p_value < block.alpha
    unstable = not res.exact and lo < block.alpha <= hi
    direction_ok = (block.direction is None
                    or (block.direction == "greater" and res.statistic > 0)
                    or (block.direction == "less" and res.statistic < 0))
    if unstable:
        verdict = INCONCLUSIVE
        reason = (f"p = {res.p_value:.4g}, its {int(P_LEVEL * 100)} % Monte-Carlo interval "
                  f"[{lo:.4g}, {hi:.4g}] straddles alpha = {block.alpha} even at "
                  f"{res.permutations} permutations")
    elif block.expect == "significant":
        verdict = REPRODUCED if significant and direction_ok else NOT_REPRODUCED
        reason = f"p = {res.p_value:.4g} {'<' if significant else '>='} alpha = {block.alpha}"
        if significant and not direction_ok:
            reason += f", but the difference {res.statistic:.4g} is not {block.direction}"
    else:
        verdict = NOT_REPRODUCED if significant else REPRODUCED
        reason = f"p = {res.p_value:.4g} {'<' if significant else '>='} alpha = {block.alpha}"
    ev = _base_evidence([a, b])
    ev.update({
        "statistic": res.statistic, "statistic_name": "mean(a) - mean(b)",
        "p_value": res.p_value, "p_mc_se": res.mc_se, "p_interval": [lo, hi],
        "p_level": P_LEVEL, "permutations": res.permutations, "permutations_tried": tried,
        "exact_test": res.exact, "alpha": block.alpha, "alternative": block.alternative,
        "unstable_p": unstable, "significant": significant,
        "aggregate": res.statistic, "ci": None, "mean_a": float(np.mean(x)),
        "mean_b": float(np.mean(y)), "p_adjusted": {},
        "sd": float(np.std(np.concatenate([x, y]), ddof=1)),
    })
    ev.update(_two_sample_power(x, y, block.alpha, len(a.maps), block.alternative))
    ev["seeds_needed"] = ev.get("seeds_needed_power")
    items = _map_items(a, "mean") + _map_items(b, "mean")
    return Outcome(verdict, res.statistic, None, None, None, ev, items, reason)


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
    return Outcome(verdict, point, float(block.published), [plo, phi], tdict, ev, out_items,
                   reason)


def evaluate_sensitivity(
    block: Any, x: CellSample, y: CellSample, rng: np.random.Generator
) -> Outcome:
    """Evaluate a sensitivity block: agg(setting x) - agg(setting y) against min_difference."""
    how, m = block.aggregate or "mean", float(block.min_difference)
    k = len(x.values)

    def statistic(*cells: np.ndarray, axis: int = -1) -> Any:
        return (stats.aggregate(_broadcast_concat(cells[:k]), how, axis=axis)
                - stats.aggregate(_broadcast_concat(cells[k:]), how, axis=axis))

    estimate, ci, exact = _ci([*x.values, *y.values], statistic, rng)
    lo, hi = ci
    if block.direction == "greater":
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
    need = (seeds_to_decide(estimate, ci, [-m, m], x.n_per_map)
            if verdict == INCONCLUSIVE and not exact else None)
    reason = (f"{block.parameter}={block.settings[0]!r} minus {block.parameter}="
              f"{block.settings[1]!r}: {estimate:.6g}, {int(CI_LEVEL * 100)} % CI "
              f"[{lo:.6g}, {hi:.6g}], required |difference| >= {m:g}")
    if need:
        reason += f"; about {need} seeds per map would decide"
    ev = _base_evidence([x, y])
    ev.update({"aggregate": estimate, "ci": ci, "seeds_needed": need, "exact": exact,
               "parameter": block.parameter, "settings": list(block.settings),
               "min_difference": m,
               "aggregate_x": float(stats.aggregate(x.pooled(), how)),
               "aggregate_y": float(stats.aggregate(y.pooled(), how))})
    if not exact:
        ev.update(_two_sample_power(x.pooled(), y.pooled(), 0.05, len(x.maps)))
        ev["sd"] = float(np.std(np.concatenate([x.pooled(), y.pooled()]), ddof=1))
    items = _map_items(x, how) + _map_items(y, how)
    for it, setting in zip(items, [block.settings[0]] * len(x.maps) + [block.settings[1]]
                           * len(y.maps), strict=True):
        it["setting"] = setting
    shown_band = [b if math.isfinite(b) else None for b in band]
    return Outcome(verdict, estimate, m, shown_band, {"absolute": m, "reason":
                   "the claim states the least difference"}, ev, items, reason)


def evaluate_block(
    block: Any, samples: dict[str, CellSample], rng: np.random.Generator
) -> Outcome:
    """Evaluate any block given its samples: keys are condition names (sensitivity: x, y)."""
    if block.kind == "value":
        return evaluate_value(block, samples[block.condition], rng)
    if block.kind == "comparison":
        names = [block.baseline] if isinstance(block.baseline, str) else list(block.baseline)
        return evaluate_comparison(block, samples[block.method], [samples[n] for n in names], rng)
    if block.kind == "significance":
        return evaluate_significance(block, samples[block.a], samples[block.b], rng)
    if block.kind == "consistency":
        return evaluate_consistency(block)
    if block.kind == "sensitivity":
        return evaluate_sensitivity(block, samples["x"], samples["y"], rng)
    raise ValueError(f"'kind' must be a block kind (got {block.kind!r})")
