"""Audit findings no other tool makes, one small function each.

A check is `fn(result, ctx) -> [Finding, ...]`, registered with `@check(kind)`: `result` is
one frozen `audit.results.ClaimResult` (after its verdict), `ctx` a `CheckContext` holding
the runs table, the plan (resolved conditions, hence the registry's metadata) and, for the
family-wide checks such as multiple testing, every result of the verification. A check
returns findings and never changes a result (it cannot: results are frozen); the pipeline
attaches the findings (`run_checks` returns them per claim). A plugin's check may still
return `{"kind", "message", "severity"}` mappings: they are read as Findings.

Two findings need runs the claims themselves do not ask for; `audit.plan.plan_variants`
adds them to the plan (the matched baseline of a comparison whose method and baseline
differ in capability, and with `--sensitivity` each claim re-run under each alternative of
the domain's unstated choices), and the checks here read them. Plugins add checks through
the `audit_add_checks` hook (`audit.plugins.CheckInfo`); they run after the built-in ones.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from audit import plugins
from audit.claims import blocks
from audit.plan import (
    capabilities,
    capability_differences,
    contrast_of,
    matched_override,
    mismatched_capabilities,
)
from audit.results import ClaimResult, Finding, PAdjusted, Part
from audit.verdict import MAX_DROPPED_SHARE

__all__ = [
    "CHECKS",
    "FAMILY_CHECKS",
    "POWER_TARGET",
    "CheckContext",
    "Finding",
    "adjust_family",
    "all_checks",
    "capabilities",
    "capability_differences",
    "check",
    "claim_findings",
    "contrast_of",
    "matched_override",
    "mismatched_capabilities",
    "run_checks",
]

CheckFn = Callable[[ClaimResult, "CheckContext"], Iterable[Finding]]
CHECKS: dict[str, CheckFn] = {}
# Checks that read other claims' results (ctx.results): they run after every claim is
# evaluated, on every verification, so a claim result cached alone stays valid.
FAMILY_CHECKS: set[str] = set()
POWER_TARGET = 0.8


def check(kind: str, *, family: bool = False) -> Callable[[CheckFn], CheckFn]:
    """Register a check function under the finding kind it reports.

    `family=True` marks a check that reads the other results of the verification; every
    other check must depend on its claim's result, plan and runs alone.
    """

    def deco(fn: CheckFn) -> CheckFn:
        CHECKS[kind] = fn
        if family:
            FAMILY_CHECKS.add(kind)
        else:
            FAMILY_CHECKS.discard(kind)
        return fn

    return deco


@dataclass(frozen=True)
class CheckContext:
    """What checks may consult besides the claim result itself."""

    runs: Any  # audit.table.RunsTable: ctx.runs[column] is a column's values
    plan: Any  # audit.plan.Plan
    results: tuple[ClaimResult, ...] = ()  # every result of the verification (family checks)
    alpha: float = 0.05
    # metric -> (the runs table it was read from, run id -> value): built once per metric,
    # not once per condition (a --sensitivity runs table has tens of thousands of rows).
    _by_run: dict[str, tuple[Any, dict[str, Any]]] = field(default_factory=dict, init=False,
                                                           repr=False, compare=False)

    def values_by_run(self, metric: str) -> dict[str, Any]:
        """Return run id -> the runs table's value of `metric` (the table must have it)."""
        held = self._by_run.get(metric)
        if held is None or held[0] is not self.runs:
            df = self.runs
            held = (df, dict(zip(df["run_id"], df[metric], strict=True)))
            self._by_run[metric] = held
        return held[1]

    def claim_plan(self, claim_id: str) -> Any:
        """Return the ClaimPlan of a claim id, or None."""
        for cp in self.plan.claims:
            if cp.claim.id == claim_id:
                return cp
        return None


# A block's outcome: a part of an all-of claim, or the claim's result itself (its only block);
# both have the kind, verdict, observed and published values, band and evidence read here.
Outcome = Part | ClaimResult


def _block_evidence(result: ClaimResult) -> Iterator[tuple[int, Outcome, str]]:
    """Yield (block index, block outcome, label) for a claim or each part of it."""
    if result.kind == "all":
        for i, part in enumerate(result.evidence.parts):
            yield i, part, part.label
    else:
        yield 0, result, result.id


def _prefix(result: ClaimResult, label: str) -> str:
    """Return 'part X: ' for a part of an `all` claim, else ''."""
    return f"{label}: " if result.kind == "all" else ""


# --------------------------------------------------------------------------- helpers

def _values(ctx: CheckContext, rc: Any, metric: str) -> list[list[float]]:
    """Return a resolved condition's metric values per map, from the runs table."""
    df = ctx.runs
    if df is None or metric not in getattr(df, "columns", ()):
        return []
    lookup = ctx.values_by_run(metric)
    out = []
    for keys in rc.keys:
        vals = []
        for k in keys:
            v = lookup.get(k[:16])
            if v is not None and isinstance(v, int | float | bool) and math.isfinite(float(v)):
                vals.append(float(v))
        out.append(vals)
    return out


def _within_sd(ctx: CheckContext, conds: list[Any], metric: str) -> float | None:
    """Return the run-to-run sd: root mean within-(condition, map) variance of stochastic runs."""
    import numpy as np

    variances = [float(np.var(v, ddof=1)) for rc in conds if not rc.info.deterministic
                 for v in _values(ctx, rc, metric) if len(v) > 1]
    return math.sqrt(sum(variances) / len(variances)) if variances else None


def _published_effect(block: Any, outcome: Outcome) -> float | None:
    """Return a comparison's published effect in metric units (method minus baseline)."""
    pub = outcome.published
    if pub is None:
        return None
    pub = (pub[0] + pub[1]) / 2 if isinstance(pub, tuple) else float(pub)
    b = outcome.evidence.mean_baseline
    how = block.difference
    if how == "absolute":
        return pub
    if b is None:
        return None
    if how == "relative_reduction":
        return -pub / 100.0 * b
    if how == "relative_increase":
        return pub / 100.0 * b
    return (pub - 1.0) * b  # ratio


def _block(ctx: CheckContext, result: ClaimResult, index: int) -> tuple[Any, Any]:
    """Return (block spec, ClaimPlan) of a result's block."""
    cp = ctx.claim_plan(result.id)
    if cp is None or not cp.samples:
        return None, cp
    return blocks(cp.claim.spec)[index][1], cp


# --------------------------------------------------------------------------- checks

def _expects_no_difference(block: Any, outcome: Outcome) -> bool:
    """Return whether a block's expected outcome is "no difference" (a small effect is it)."""
    if block.kind == "significance":
        return block.expect == "not significant"
    if block.kind == "comparison":
        # The published value (or range) is "no difference", not merely the band around it.
        pub = outcome.published
        null = 1.0 if block.difference == "ratio" else 0.0
        if isinstance(pub, tuple):
            return pub[0] <= null <= pub[1]
        return pub is not None and float(pub) == null
    return False


def _proportion_covered(block: Any, rc: Any, per_map: list[list[float]]) -> bool:
    """Return whether a 0/1 metric is decided by a proportion interval or a test, not spread.

    A success indicator that is 1 in every run still has its Wilson (or Agresti–Caffo)
    interval when it is averaged, and a permutation test needs no spread, so constant
    runs are evidence like any other there. Only a 0/1 metric's min, max, median or sd
    has no interval when every run agrees.
    """
    declared = rc.info.metric(block.metric)
    kind = declared.kind if declared is not None else "continuous"
    binary = kind == "binary" or (kind in ("continuous", "fraction") and all(
        x in (0.0, 1.0) for v in per_map for x in v))
    averaged = (block.aggregate or "mean") in ("mean", "sum")
    return binary and (block.kind == "significance" or averaged)


def _ignores_seed(ctx: CheckContext, rc: Any) -> bool:
    """Return whether every scalar metric of a condition's runs is the same for every seed."""
    metrics = [m for m in getattr(rc.info, "metrics", ()) if m in getattr(ctx.runs, "columns", ())]
    for m in metrics:
        for v in _values(ctx, rc, m):
            if len(v) > 1 and max(v) != min(v):
                return False
    return bool(metrics)


@check("zero_variance")
def zero_variance(result: ClaimResult, ctx: CheckContext) -> list[Finding]:
    """Flag a stochastic solver whose metric never varies across seeds, saying why it matters.

    A 0/1 metric that is averaged is not flagged: its proportion interval (Wilson) already
    says how little n agreeing runs prove. Any other metric that never varies has no spread
    to build an interval from: either the solver ignores its seed (every metric it reports
    agrees across seeds) or the seeds are too few to show the spread. Where it never varies
    on some instances only, the finding names them: a comparison decided on every instance
    has no interval there, and any other block's interval counts no spread there.
    """
    out = []
    for i, _outcome, label in _block_evidence(result):
        block, cp = _block(ctx, result, i)
        if block is None or block.kind == "consistency":
            continue
        for rc in cp.samples[i].values():
            if rc.info.deterministic or len(rc.seeds) < 2:
                continue
            per_map = _values(ctx, rc, block.metric)
            flat = [j for j, v in enumerate(per_map) if len(v) > 1 and max(v) == min(v)]
            if not flat or _proportion_covered(block, rc, per_map):
                continue
            n = min(len(per_map[j]) for j in flat)
            # Each instance with its own value, in the instances' order: "one value (15.07,
            # 18.73) ... (map 1, map 3)" listed two values sorted apart from their maps and
            # read as one value that was two (found from outside).
            values = {f"{per_map[j][0]:.6g}" for j in flat}
            shown = (f"one value ({next(iter(values))})" if len(values) == 1 else
                     "one value per instance (" + ", ".join(
                         f"{rc.labels[j]}: {per_map[j][0]:.6g}" for j in flat) + ")")
            bound = 1.0 - 0.05 ** (1.0 / n)  # Clopper–Pearson upper bound at 0 of n
            if len(flat) < len(per_map):
                where = ", ".join(rc.labels[j] for j in flat)
                decided_each = (block.kind == "comparison"
                                and getattr(block, "require", "") == "every")
                then = ("so the comparison on each of them has no interval and is undecided"
                        if decided_each else "so the interval counts no spread there and "
                        "rests on the other instances' runs")
                out.append(Finding(kind="zero_variance", severity="low", message=(
                    f"{_prefix(result, label)}'{block.metric}' of {rc.name} takes {shown} "
                    f"in all {n} runs on {len(flat)} of its {len(per_map)} "
                    f"instances ({where}), though it varies on the others: {n} seeds bound "
                    f"the chance of another value there only to below {bound:.0%} (95 %); "
                    f"the spread on those instances cannot be estimated, {then}")))
                continue
            head = (f"{_prefix(result, label)}'{block.metric}' of {rc.name} takes {shown} "
                    f"in all {n} runs on each map")
            if _ignores_seed(ctx, rc):
                why = ("; every metric its runs report is the same whatever the seed, so the "
                       "solver appears to ignore its seed (declare it deterministic, or draw "
                       "its random numbers from the seed it is given)")
            else:
                why = (f" although its other metrics vary, so the seed is used: {n} seeds per "
                       f"map are too few to show this metric's spread (they bound the chance "
                       f"of another value only to below {bound:.0%}, 95 %)")
            out.append(Finding(kind="zero_variance", severity="low", message=(
                head + why + "; the spread of these runs cannot be estimated")))
    return out


def _fitted_source(rc: Any, metric: str) -> str | None:
    """Return where a condition's metric was fitted on every instance it runs, else None.

    A domain's `Fitted` declarations name the (solver, parameters, instances, metric) its
    instances were built to reproduce: a condition of that solver, with those parameters,
    on instances among those, reads numbers that hold by construction.
    """
    domain = plugins.get_domain(rc.info.domain)
    for fit in domain.fitted:
        if fit.solver != rc.solver or fit.metric != metric:
            continue
        if any(rc.params.get(k) != v for k, v in fit.params.items()):
            continue
        if set(rc.digests) <= _fitted_digests(domain, fit):
            return fit.source or f"declared by the {domain.name} domain"
    return None


_FITTED: dict[tuple[str, str], frozenset[str]] = {}


def _fitted_digests(domain: Any, fit: Any) -> frozenset[str]:
    """Return the content digests of a `Fitted` declaration's instances (worked out once)."""
    key = (domain.name, repr(fit))  # by content: a domain registered anew may change them
    if key not in _FITTED:
        _FITTED[key] = frozenset(domain.map_digest(domain.load_map(spec))
                                 for spec in fit.instances)
    return _FITTED[key]


@check("fitted_target")
def fitted_target(result: ClaimResult, ctx: CheckContext) -> list[Finding]:
    """Flag a block that reads only numbers its instances were fitted to reproduce.

    Reconstructed instances (maps rebuilt from a paper's text) are fitted to some published
    numbers; a block all of whose conditions read such a number reproduces the fit, not
    the method. A block with any condition that was not fitted is evidence and not flagged.
    """
    out = []
    for i, outcome, label in _block_evidence(result):
        block, cp = _block(ctx, result, i)
        if block is None or block.kind == "consistency" or not cp.samples[i]:
            continue
        sources = [_fitted_source(rc, block.metric) for rc in cp.samples[i].values()]
        if all(sources):
            names = ", ".join(cp.samples[i])
            # A reproduction by construction questions the verdict (it was listed below
            # the findings that matter, found from outside); a fit that fails is a defect
            # of the rebuilt instance, shown, but the verdict stands.
            severity = "high" if outcome.verdict == "reproduced" else "low"
            out.append(Finding(kind="fitted_target", severity=severity, message=(
                f"{_prefix(result, label)}every {block.metric} it reads ({names}) is a number "
                f"the instances were built to give ({'; '.join(dict.fromkeys(sources))}): "
                "those values hold by construction, so they are no independent evidence for "
                f"the verdict ({outcome.verdict})")))
    return out


@check("underpowered")
def underpowered(result: ClaimResult, ctx: CheckContext) -> list[Finding]:
    """Flag single-run stochastic claims and claims under 80 % power at their effect of interest.

    The power is the one the verdict computed (`evidence.power`) from the effect the claim
    cares about: its band (value, comparison), its margin (significance) or its stated
    minimum (sensitivity); never the observed effect. A claim without one is not flagged,
    nor one that expects no significant difference (a small effect is its expected outcome),
    nor one its data decided: power is the chance of deciding, which matters to a verdict
    still open and to a test that found nothing, not to an interval inside or outside a band.
    """
    out = []
    for i, outcome, label in _block_evidence(result):
        block, cp = _block(ctx, result, i)
        ev = outcome.evidence
        if block is None or block.kind == "consistency" or ev.deterministic is not False:
            continue
        if block.kind == "significance" and block.expect == "not significant":
            continue
        if _decided(block, outcome.verdict, ev):
            continue
        if (ev.dropped_share or 0.0) > MAX_DROPPED_SHARE:
            # The share of runs dropped leaves it open, and its reason says so: "no feasible
            # number of seeds reaches 80%" beside it was false advice (found from outside).
            continue
        stochastic = [rc for rc in cp.samples[i].values() if not rc.info.deterministic]
        if any(len(rc.seeds) == 1 for rc in stochastic):
            out.append(Finding(kind="underpowered", severity="low", message=(
                f"{_prefix(result, label)}rests on a single run per map of a stochastic solver; "
                "its effect cannot be separated from seed variation")))
            continue
        pw, what, need = ev.power, ev.power_effect, ev.seeds_needed
        if pw is None or not math.isfinite(pw) or pw >= POWER_TARGET:
            continue
        counts = list(dict.fromkeys(len(rc.seeds) for rc in stochastic))
        seeds = counts[0]
        if len(counts) > 1:
            # Arms of different sizes: "power 0.29 at 30 seeds per map ... about 29 are
            # needed" named one arm's and read as a contradiction (found from outside).
            names = " and ".join(str(c) for c in counts)
            at = f"at {names} seeds per map in its conditions"
            unit = "seeds per map in each condition"
        elif ev.dropped_runs:
            # The power is that of the runs kept, not of the seeds run: "power 0.10 at 15
            # seeds per map; about 7 are needed" read as a contradiction (2 per map kept).
            at = (f"on the {ev.n} runs with a value ({ev.dropped_runs} dropped of "
                  f"{seeds} seeds per map run)")
            unit = "runs per map with a value"
        else:
            at, unit = f"at {seeds} seeds per map", "seeds per map"
        tail = (f"about {need} {unit} are needed for {POWER_TARGET:.0%}"
                if need else f"no feasible number of seeds reaches {POWER_TARGET:.0%}")
        out.append(Finding(kind="underpowered", severity="low", message=(
            f"{_prefix(result, label)}power {pw:.2f} {at} at the effect of interest ({what}); "
            f"{tail}")))
    return out


def _decided(block: Any, verdict: str, ev: Any) -> bool:
    """Return whether the data settled `block`: an interval inside or outside its band, or a
    significant difference found (in the direction expected or not).

    "Not reproduced" of a test that expects a significant difference is no such decision:
    not finding one is what too few runs give (a 0.3 sd effect at 4 seeds is missed 80 %
    of the time), so the power that test had is the caveat its reader needs. An interval
    disjoint from its band is a refutation at 2.5 % (the mirror TOST) at any power: "power
    0.12 ... about 160 seeds per map are needed" beside [0.16, 0.27] against [0, 0.05] read
    as a weak refutation of a clear one.
    """
    if verdict == "reproduced":
        return True
    return verdict == "not reproduced" and (block.kind != "significance"
                                            or bool(ev.significant))


@check("effect_within_seed_variation")
def effect_within_seed_variation(result: ClaimResult, ctx: CheckContext) -> list[Finding]:
    """Flag a published (or observed) effect smaller than the run-to-run standard deviation.

    Not for a block that expects no difference ('not significant', or a comparison whose
    published value is no difference): there a small effect is the expected outcome, not a defect.
    """
    out = []
    for i, outcome, label in _block_evidence(result):
        block, cp = _block(ctx, result, i)
        if block is None or block.kind not in ("comparison", "significance", "sensitivity"):
            continue
        if _expects_no_difference(block, outcome):
            continue
        sd = _within_sd(ctx, list(cp.samples[i].values()), block.metric)
        if not sd:
            continue
        ev = outcome.evidence
        if block.kind == "comparison":
            effect, what = _published_effect(block, outcome), "published"
        elif block.kind == "significance":
            effect, what = ev.statistic, "observed"
        else:
            effect, what = ev.aggregate, "observed"
        if effect is None or not math.isfinite(effect):
            continue
        if abs(effect) < sd:
            out.append(Finding(kind="effect_within_seed_variation", severity="low", message=(
                f"{_prefix(result, label)}the {what} effect {abs(effect):.3g} on "
                f"'{block.metric}' is smaller than its run-to-run sd {sd:.3g}")))
    return out


@check("unstable_p")
def unstable_p(result: ClaimResult, ctx: CheckContext) -> list[Finding]:
    """Flag a permutation p-value whose Monte-Carlo interval straddled alpha."""
    out = []
    for _i, outcome, label in _block_evidence(result):
        ev = outcome.evidence
        tried = ev.permutations_tried or ()
        if outcome.kind != "significance" or (not ev.unstable_p and len(tried) < 2):
            continue
        lo, hi = ev.p_interval or (None, None)
        settled = "still straddles" if ev.unstable_p else "was settled by raising"
        # Still straddling, the test cannot say which side of alpha p is: that questions the
        # verdict; settled by more permutations, it only records how.
        out.append(Finding(kind="unstable_p", severity="high" if ev.unstable_p else "low",
                           message=(
            f"{_prefix(result, label)}p = {ev.p_value:.4g} with Monte-Carlo interval "
            f"[{lo:.4g}, {hi:.4g}] around alpha = {ev.alpha}; {settled} the permutations "
            f"({' -> '.join(str(t) for t in tried)})")))
    return out


def adjust_family(results: Sequence[ClaimResult]) -> list[ClaimResult]:
    """Return the results with every significance p-value adjusted across them (Holm, BH)."""
    from audit import stats

    family = [(i, j if res.kind == "all" else None, outcome.evidence.p_value)
              for i, res in enumerate(results) if res.verdict != "error"
              for j, outcome, _l in _block_evidence(res)
              if outcome.kind == "significance" and outcome.evidence.p_value is not None]
    out = list(results)
    if not family:
        return out
    ps = [p for _, _, p in family]
    holm, bh = stats.adjust_pvalues(ps, "holm"), stats.adjust_pvalues(ps, "bh")
    for (i, part, _), h, b in zip(family, holm, bh, strict=True):
        out[i] = _with_p_adjusted(out[i], part, PAdjusted(holm=float(h), bh=float(b),
                                                          family_size=len(ps)))
    return out


def _with_p_adjusted(res: ClaimResult, part: int | None, adjusted: PAdjusted) -> ClaimResult:
    """Return a result with `adjusted` in its evidence, or in that of its part `part`."""
    if part is None:
        return replace(res, evidence=replace(res.evidence, p_adjusted=adjusted))
    parts = list(res.evidence.parts)
    parts[part] = replace(parts[part], evidence=replace(parts[part].evidence,
                                                        p_adjusted=adjusted))
    return replace(res, evidence=replace(res.evidence, parts=tuple(parts)))


@check("multiple_testing", family=True)
def multiple_testing(result: ClaimResult, ctx: CheckContext) -> list[Finding]:
    """Flag a significance verdict that changes under Holm or BH adjustment."""
    out = []
    for _i, outcome, label in _block_evidence(result):
        ev = outcome.evidence
        adj = ev.p_adjusted
        if outcome.kind != "significance" or adj is None:
            continue
        alpha, p = ev.alpha, ev.p_value
        changed = [f"{name} (p = {q:.4g})" for q, name in ((adj.holm, "Holm"),
                   (adj.bh, "Benjamini–Hochberg")) if q is not None and (q < alpha) != (p < alpha)]
        if changed:
            out.append(Finding(kind="multiple_testing", severity="high", message=(
                f"{_prefix(result, label)}{'significant' if p < alpha else 'not significant'} "
                f"at alpha = {alpha} unadjusted (p = {p:.4g}) but not after "
                f"{' or '.join(changed)} across the {adj.family_size} significance tests "
                "of this verification")))
    return out


@check("baseline_mismatch")
def baseline_mismatch(result: ClaimResult, ctx: CheckContext) -> list[Finding]:
    """Flag a comparison whose method and baseline differ in a capability it is not about.

    A capability in the claim's `contrast` is the claim's subject, and one solver against
    itself under other parameters is an ablation of them (`mismatched_capabilities`). The
    finding questions the verdict (severity high) when the matched baseline flips it.
    """
    out = []
    matched = {m.block: m for m in result.evidence.matched_baseline}
    for i, outcome, label in _block_evidence(result):
        block, cp = _block(ctx, result, i)
        if block is None or block.kind != "comparison":
            continue
        block_label = blocks(cp.claim.spec)[i][0]
        contrast = contrast_of(cp.claim.spec)
        names = [block.baseline] if isinstance(block.baseline, str) else list(block.baseline)
        method = cp.samples[i][block.method]
        for name in names:
            diffs = mismatched_capabilities(method, cp.samples[i][name], contrast)
            if not diffs:
                continue
            what = ", ".join(f"{k} {m!r} vs {b!r}" for k, (m, b) in diffs.items())
            msg = (f"{_prefix(result, label)}method {block.method} and baseline {name} differ in "
                   f"capability: {what}")
            if contrast:
                msg += f" (beyond the claim's contrast: {', '.join(contrast)})"
            entry = matched.get(block_label)
            severity = "low"
            if entry and name in (entry.baselines or {}):
                override = entry.baselines[name].override
                obs = entry.observed
                shown = f"{obs:.4g}" if isinstance(obs, int | float) else "n/a"
                how = ", ".join(f"{k}={v!r}" for k, v in override.items())
                verdict = outcome.verdict
                if entry.verdict == "error":  # unknown, not evidence against the verdict
                    why = entry.error or entry.reason or "its runs failed"
                    msg += (f"; the matched baseline ({how}) could not be evaluated, so "
                            f"whether the verdict holds against it is unknown: {why}")
                elif entry.verdict != verdict:
                    severity = "high"
                    msg += (f"; against the matched baseline ({how}) the verdict would be "
                            f"{entry.verdict} (observed {shown}) instead of {verdict}")
                else:
                    msg += (f"; against the matched baseline ({how}) the verdict is the same, "
                            f"{entry.verdict} (observed {shown})")
            else:
                msg += "; no parameter of the baseline matches it, so it is not re-run matched"
            out.append(Finding(kind="baseline_mismatch", message=msg, severity=severity))
    return out


# The two-sided 5 % normal quantile: both estimates' intervals are 95 % intervals.
_Z95 = 1.959963984540054


def _shown(value: float | None) -> str:
    """Return a value as a finding prints it (4 significant digits)."""
    return "none" if value is None else f"{value:.4g}"


def _beyond_noise(own: float | None, own_ci: Any, alt: float | None, alt_ci: Any
                  ) -> bool | None:
    """Return whether two independent estimates differ by more than their seed noise.

    Each standard error is read off its 95 % interval (half its width over z = 1.96), and
    the two are independent (an alternative's runs have seeds of their own), so the
    difference is judged against the root of the summed variances at 5 %. None where an
    estimate has no finite interval.
    """
    values = [own, alt, *(own_ci or (None, None)), *(alt_ci or (None, None))]
    if any(v is None or not math.isfinite(v) for v in values):
        return None
    spread = math.hypot((own_ci[1] - own_ci[0]) / (2 * _Z95),
                        (alt_ci[1] - alt_ci[0]) / (2 * _Z95))
    return abs(alt - own) > _Z95 * spread if spread > 0 else alt != own


def _flip_beyond_noise(result: ClaimResult, v: Any) -> tuple[bool | None, str]:
    """Return (whether the parts the alternative flips moved beyond noise, what moved)."""
    if len(v.parts) <= 1:
        moved = f"{_shown(result.observed)} to {_shown(v.observed)}"
        return _beyond_noise(result.observed, result.evidence.ci, v.observed, v.ci), moved
    own = {p.label: p for p in result.evidence.parts}
    judged, moved = [], []
    for vp in v.parts:
        mine = own.get(vp.label)
        if mine is None or mine.verdict == vp.verdict:
            continue
        judged.append(_beyond_noise(mine.observed, mine.evidence.ci, vp.observed, vp.ci))
        moved.append(f"{vp.label}: {_shown(mine.observed)} to {_shown(vp.observed)}")
    shown = "; ".join(moved)
    if any(j is True for j in judged):
        return True, shown
    if not judged or None in judged:  # a part without an interval, or no part flipped
        return None, shown
    return False, shown


@check("fragile_spec")
def fragile_spec(result: ClaimResult, ctx: CheckContext) -> list[Finding]:
    """Flag a claim whose verdict changes under an alternative of an unstated choice.

    An alternative re-runs the claim's stochastic conditions on seeds of their own, so its
    verdict differs from the claim's by the choice and by a fresh draw of the runs. A flip
    whose value moved by more than the two estimates' seed noise questions the verdict
    (high); one within it may be the fresh seeds' rather than the choice's (low). A flip
    with no fresh seeds (re-scored or deterministic runs), or whose estimates have no
    interval, stays high.
    """
    out = []
    for v in result.evidence.sensitivity:
        if v.verdict == "error" or v.verdict == result.verdict:
            continue
        msg = (f"the verdict changes from {result.verdict} to {v.verdict} when the unstated "
               f"choice {v.choice} is {v.alternative!r} instead of {v.value!r}")
        # Re-scored or deterministic runs: the choice alone moved it.
        beyond, moved = _flip_beyond_noise(result, v) if v.fresh_seeds else (None, "")
        if beyond is False:
            msg += (f"; but the value moves only from {moved}, within the seed noise of the "
                    f"two samples (less than 1.96 standard errors of the difference): the "
                    f"alternative's fresh seeds may flip it as well as the choice")
        out.append(Finding(kind="fragile_spec", severity="low" if beyond is False else "high",
                           message=msg))
    return out


@check("sensitivity_error")
def sensitivity_error(result: ClaimResult, ctx: CheckContext) -> list[Finding]:
    """Flag an alternative of an unstated choice that could not be evaluated.

    Its verdict is error (a run under it failed, its statistic could not be computed), so
    whether the claim's verdict holds under it is unknown: said with the error, in every
    report, rather than in results.json alone. It qualifies the check, not the verdict (low).
    """
    out = []
    for v in result.evidence.sensitivity:
        if v.verdict != "error":
            continue
        why = v.error or "; ".join(f"{p.label}: {p.reason}" for p in v.parts
                                   if p.verdict == "error") or v.reason
        out.append(Finding(kind="sensitivity_error", severity="low", message=(
            f"the alternative {v.alternative!r} of the unstated choice {v.choice} (instead of "
            f"{v.value!r}) could not be evaluated, so whether the verdict holds under it is "
            f"unknown: {why}")))
    return out


def all_checks() -> tuple[dict[str, CheckFn], set[str]]:
    """Return every check (built-in, then the plugins'), and the kinds that are family-wide."""
    fns, family = dict(CHECKS), set(FAMILY_CHECKS)
    for kind, info in plugins.checks().items():
        if kind not in CHECKS:  # a plugin adds findings; it never replaces a built-in one
            fns[kind] = info.fn
            if info.family:
                family.add(kind)
    return fns, family


def _run_one(kind: str, fn: CheckFn, res: ClaimResult, ctx: CheckContext
             ) -> tuple[Finding, ...]:
    """Return one check's findings; a broken check gives a check_error finding instead."""
    try:
        return tuple(_as_finding(f) for f in fn(res, ctx))
    except Exception as exc:  # a broken check must not cost the claim its verdict
        # Low: what the check would have said is unknown, which questions no verdict (as an
        # alternative that could not be evaluated is a low sensitivity_error).
        return (Finding(kind="check_error", message=f"{kind} failed: {type(exc).__name__}: {exc}",
                        severity="low"),)


def _as_finding(found: Any) -> Finding:
    """Return a check's finding as a Finding (a plugin's may be a mapping of the same fields)."""
    if isinstance(found, Finding):
        return found
    if isinstance(found, Mapping):
        return Finding.from_json({k: found[k] for k in ("kind", "message", "severity")
                                  if k in found})
    raise TypeError(f"'finding' must be a Finding (got {found!r:.60})")


def claim_findings(res: ClaimResult, ctx: CheckContext) -> dict[str, tuple[Finding, ...]]:
    """Return the findings of every per-claim check of one result, keyed by check kind.

    These depend on the claim alone, so they can be cached with the claim's result; family
    checks are left to `run_checks`.
    """
    if res.verdict == "error":
        return {}
    fns, family = all_checks()
    return {kind: _run_one(kind, fn, res, ctx) for kind, fn in fns.items()
            if kind not in family}


def run_checks(results: Sequence[ClaimResult], ctx: CheckContext,
               own: Sequence[Mapping[str, Sequence[Finding]] | None] | None = None
               ) -> list[tuple[Finding, ...]]:
    """Return every check's findings for each result (its family's p-values already adjusted).

    `own[i]`, if given and not None, holds the per-claim findings of `results[i]` already
    made by `claim_findings` (a cached claim result); the family checks always run here,
    with `ctx.results` set to `results`. Findings are listed in the order the checks were
    registered. A result is never changed: the caller attaches the findings.
    """
    ctx = replace(ctx, results=tuple(results))
    fns, family = all_checks()
    out: list[tuple[Finding, ...]] = []
    for i, res in enumerate(results):
        if res.verdict == "error":
            out.append(())
            continue
        mine = own[i] if own is not None and own[i] is not None else None
        if mine is None:
            mine = claim_findings(res, ctx)
        found: list[Finding] = []
        for kind, fn in fns.items():
            found.extend(_run_one(kind, fn, res, ctx) if kind in family else mine.get(kind, ()))
        out.append(tuple(found))
    return out
