"""Evaluation: each claim's verdict and evidence from its runs, in isolation, cached by content.

`evaluate_claim` turns a claim's blocks into samples of its runs' metrics and hands each
block to `audit.verdict`; `evaluate_all` evaluates every claim of a plan (an exception gives
that claim `error`, the others go on), runs its per-claim checks, and serves or stores the
result in the claim-result cache (`claim_result_key` names everything a result depends on).
"""

from __future__ import annotations

import contextlib
import math
import time
import warnings
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from audit import __version__
from audit.cache import Cache, code_fingerprint, digest, module_of, to_jsonable
from audit.claims import blocks
from audit.errors import AuditError, ClaimTimeout, EvaluationError, PluginError, RunFailed
from audit.messages import described
from audit.plan import ClaimPlan, Plan, ResolvedCondition, Variant, capabilities
from audit.progress import ClaimEvaluated, ProgressFn
from audit.results import (
    ClaimResult,
    ConditionRecord,
    Evidence,
    FigureRequest,
    Finding,
    MatchedBaseline,
    Part,
    RunRecord,
    Source,
    VariantPart,
    VariantResult,
    sanitize,
)

if TYPE_CHECKING:
    from audit.verdict import Outcome

__all__ = [
    "RESULT_CACHE_FORMAT",
    "STATS_STREAM",
    "EarlyEvaluation",
    "claim_result_key",
    "evaluate_all",
    "evaluate_claim",
    "quiet_libraries",
]


def _sample(rc: ResolvedCondition, metric: str, records: Mapping[str, RunRecord],
            missing: str = "error") -> Any:
    """Return a condition's metric values as a CellSample (runs must have succeeded).

    With ``missing="drop"`` a map whose runs all lack a finite value is left out (its runs
    counted as dropped) instead of making the claim an error.
    """
    import numpy as np

    from audit.verdict import CellSample

    declared = rc.info.metric(metric)
    kind = declared.kind if declared is not None else "continuous"
    values, ids, labels, dropped, seen_metric = [], [], [], 0, False
    bools = True  # every value a bool: an indicator whatever the declaration left unsaid
    for label, keys in zip(rc.labels, rc.keys, strict=True):
        vals, map_ids = [], []
        for k in keys:
            res = records[k]
            if res.error is not None or res.metrics is None:
                raise RunFailed(f"run {k[:16]} ({rc.solver} on {label}, seed "
                                f"{_seed_text(rc, keys, k)}) failed: {res.error}")
            metrics = _rescored(rc, res.metrics) if rc.rescore else res.metrics
            v = metrics.get(metric)
            seen_metric = seen_metric or metric in metrics
            bools = bools and (isinstance(v, bool) or v is None)
            if isinstance(v, bool):
                v = float(v)
            if isinstance(v, int | float) and math.isfinite(v):
                if (expected := _kind_violation(kind, float(v))) is not None:
                    raise EvaluationError(
                        f"'{metric}' must be {expected}, as {rc.solver} declares it {kind} "
                        f"(got {v!r} in run {k[:16]} on {label}, seed "
                        f"{_seed_text(rc, keys, k)})")
                vals.append(float(v))
                map_ids.append(k[:16])
            elif isinstance(v, str):  # a non-scalar is kept as its JSON text
                raise EvaluationError(f"'{metric}' must be a number (got {v!s:.40} in run "
                                      f"{k[:16]} of {rc.solver} on {label})")
            else:
                dropped += 1
        if not vals:
            if not seen_metric:
                raise EvaluationError(f"'metric' must be returned by {rc.solver} "
                                      f"(got no {metric!r} in its runs)")
            if missing == "drop":
                continue
            raise EvaluationError(f"'{metric}' must be finite in some run on {label} "
                                  f"(got none of {len(keys)})")
        values.append(np.asarray(vals))
        ids.append(map_ids)
        labels.append(label)
    if not values:
        raise EvaluationError(f"'{metric}' must be finite in some run of {rc.name} "
                              f"(got none on any map)")
    if kind == "continuous" and bools:  # undeclared, but True/False say what it is
        kind = "binary"
    return CellSample(rc.name, rc.info.deterministic, labels, values, ids,
                      [list(rc.seeds) for _ in labels], dropped, kind)


def _kind_violation(kind: str, value: float) -> str | None:
    """Return what a finite value of a metric of this kind must be, if it is not; else None."""
    if kind == "binary" and value not in (0.0, 1.0):
        return "0 or 1"
    if kind == "fraction" and not 0.0 <= value <= 1.0:
        return "a share in [0, 1]"
    if kind == "count" and (value < 0 or not value.is_integer()):
        return "a non-negative whole number"
    return None


def _rescored(rc: ResolvedCondition, metrics: Mapping[str, Any]) -> dict[str, Any]:
    """Return a run's metrics scored under the condition's parameters (`rc.rescore`)."""
    out = dict(metrics)
    for name in rc.rescore:
        out.update(rc.info.rescore[name](metrics, rc.params))
    return out


def _seed_text(rc: ResolvedCondition, keys: list[str], key: str) -> str:
    """Return the seed of a run key in a condition, as text."""
    return str(rc.seeds[keys.index(key)])


def _part(label: str, block: Any, outcome: Outcome) -> Part:
    """Return the evaluated part of a block from its Outcome."""
    return Part(label=label, kind=block.kind, verdict=outcome.verdict,
                observed=outcome.observed, published=outcome.published, band=outcome.band,
                tolerance=outcome.tolerance, evidence=outcome.evidence, items=outcome.items,
                reason=outcome.reason, metric=block.metric)


def _sample_key(samples: Mapping[str, Any]) -> tuple[Any, ...]:
    """Return everything of a block's samples its outcome can depend on, as a dict key."""
    return tuple((name, s.condition, s.deterministic, tuple(s.maps),
                  tuple(v.tobytes() for v in s.values), repr(s.run_ids), repr(s.seeds),
                  s.dropped, s.kind) for name, s in sorted(samples.items()))


def evaluate_claim(cp: ClaimPlan, records: Mapping[str, RunRecord],
                   replace: list[dict[str, ResolvedCondition]] | None = None,
                   only: list[int] | None = None,
                   outcomes: dict[tuple[Any, ...], Outcome] | None = None,
                   read: set[str] | None = None) -> list[Part]:
    """Evaluate a claim's blocks from its runs' records; return one Part per block.

    `outcomes` (block index and samples -> Outcome) is shared by a claim's evaluations:
    a variant whose samples of a block are the claim's own, or another variant's (a
    re-scored choice that counts the same), takes that Outcome instead of redoing the
    statistics, which are a function of the block and its samples only. `read` collects
    the ids of the runs whose values the blocks read (one run read by two parts is one).
    """
    from audit.verdict import evaluate_block

    claim = cp.claim.spec
    parts = blocks(claim)
    out = []
    for i, (label, block) in enumerate(parts):
        if only is not None and i not in only:
            continue
        conds = {**cp.samples[i], **(replace[i] if replace else {})}
        try:
            missing = getattr(block, "missing", "error")
            samples = {name: _sample(rc, block.metric, records, missing)
                       for name, rc in conds.items()}
            if read is not None:
                read.update(r for s in samples.values() for ids in s.run_ids for r in ids)
            key = (i, _sample_key(samples)) if outcomes is not None else None
            outcome = outcomes.get(key) if outcomes is not None else None
            if outcome is None:
                # The statistics' stream comes from the evidence (the samples and the
                # block's expectation), never from the claim's id: `verdict.evidence_rng`.
                outcome = evaluate_block(block, samples)
                if outcomes is not None:
                    outcomes[key] = outcome
        except EvaluationError as exc:
            if len(parts) == 1:
                raise
            # One part of an all-of claim that cannot be evaluated must not hide a part
            # that decides the claim; `combine` weighs the error against the others.
            out.append(Part(label=label, kind=block.kind, verdict="error", reason=str(exc),
                            metric=block.metric))
            continue
        out.append(_part(label, block, outcome))
    if len(parts) > 1 and only is None:
        from audit.verdict import adjust_parts

        out = adjust_parts(out)
    return out


def _unit(claim: Any) -> str | None:
    """Return the claim's unit: its own, or "%" for a relative difference, which is one.

    Four of the original study's percentage claims read "17.7 vs 3.2-36" with no unit
    where the one that said `unit: "%"` read "45 %" (found from outside).
    """
    if claim.unit is None and getattr(claim, "difference", None) in (
            "relative_reduction", "relative_increase"):
        return "%"
    return claim.unit


def _skeleton(cp: ClaimPlan) -> ClaimResult:
    """Return a claim's result as its claim file gives it, before evaluation (an error)."""
    from audit.verdict import expected_of, stated

    lc, claim = cp.claim, cp.claim.spec
    expected, reason = expected_of(claim)
    shown = stated(claim)  # an error still shows what the claim expects
    return ClaimResult(
        published=shown and shown.published, band=shown and shown.band,
        tolerance=shown and shown.tolerance,
        id=claim.id, title=claim.title, kind=claim.kind, file=lc.file, line=lc.line,
        yaml=lc.yaml, source=Source(paper=claim.source.paper, location=claim.source.location),
        statement=claim.statement, tags=tuple(claim.tags), verdict="error",
        expected_verdict=expected, expected_reason=reason, metric=claim.metric,
        unit=_unit(claim), runs=tuple(k[:16] for k in cp.run_keys()),
        figures=tuple(FigureRequest.from_json(sanitize(f.model_dump())) for f in claim.figures),
        conditions={name: ConditionRecord.from_json(sanitize(
            {"solver": c.solver, "label": c.label, "params": c.params,
             "instances": [to_jsonable(m) for m in c.instances]}))
            for name, c in claim.conditions.items()})


def _filled(skeleton: ClaimResult, parts: list[Part], kind: str, runs: int) -> ClaimResult:
    """Return a claim's result from its parts (one for simple claims, many for `all`).

    `runs` is how many distinct runs the parts read, the `n` of an all-of claim.
    """
    from audit.verdict import combine

    if kind != "all":
        (p,) = parts
        return replace(skeleton, verdict=p.verdict, observed=p.observed, published=p.published,
                       band=p.band, tolerance=p.tolerance, evidence=p.evidence, items=p.items,
                       reason=p.reason, metric=p.metric or skeleton.metric)
    verdict = combine([p.verdict for p in parts])
    # The seeds are the stochastic parts' (a deterministic one runs once whatever the
    # seeds), as a part's own are its stochastic conditions' (verdict._base_evidence).
    seeded = [p for p in parts if p.evidence.seeds_run is not None]
    seeded = [p for p in seeded if p.evidence.deterministic is False] or seeded
    evidence = Evidence(
        parts=tuple(parts),
        deterministic=all(p.evidence.deterministic is not False for p in parts),
        seeds_run=min((p.evidence.seeds_run for p in seeded), default=None),
        n=runs)
    error = None
    if verdict == "error":
        error = "; ".join(f"{p.label}: {p.reason}" for p in parts if p.verdict == "error")
    return replace(skeleton, verdict=verdict, evidence=evidence,
                   items=tuple(replace(it, part=p.label) for p in parts for it in p.items),
                   reason="; ".join(f"{p.label}: {p.verdict}" for p in parts), error=error)


def _timeout_error(cp: ClaimPlan, records: Mapping[str, RunRecord],
                   timeout: float | None) -> str | None:
    """Return why a claim exceeded its time limit, or None."""
    if not timeout:
        return None
    total = sum(records[k].seconds for k in cp.run_keys(variants=False) if k in records)
    if total > timeout:
        return (f"ClaimTimeout: 'runs' must finish within {timeout:g} s per claim "
                f"(got {total:.3g} s)")
    return None


def _evaluate_one(cp: ClaimPlan, records: Mapping[str, RunRecord],
                  timeout: float | None) -> tuple[ClaimResult, bool]:
    """Evaluate one claim in isolation; return (its ClaimResult, whether it may be cached).

    A result is not cached when an unexpected exception (not an AuditError) made it an
    error: that may not happen again.
    """
    skeleton = _skeleton(cp)
    cacheable = True
    try:
        if cp.error:
            raise RunFailed(cp.error)
        err = _timeout_error(cp, records, timeout)
        if err:
            raise ClaimTimeout(err)
        outcomes: dict[tuple[Any, ...], Outcome] = {}
        read: set[str] = set()
        res = _filled(skeleton, evaluate_claim(cp, records, outcomes=outcomes, read=read),
                      cp.claim.spec.kind, len(read))
        res = _with_variants(cp, records, res, outcomes)
    except Exception as exc:  # isolation: this claim errs, the others go on
        msg = str(exc) if isinstance(exc, AuditError) else described(exc)
        cacheable = isinstance(exc, AuditError)
        res = replace(skeleton, verdict="error", error=msg, reason=msg)
    return replace(res, as_expected=res.verdict == res.expected_verdict), cacheable


def _variant(cp: ClaimPlan, records: Mapping[str, RunRecord], v: Variant,
             outcomes: dict[tuple[Any, ...], Outcome] | None = None) -> VariantResult:
    """Return one variant of a claim evaluated (its verdict, or why it could not be)."""
    from audit.verdict import combine

    if v.kind == "matched_baseline":
        meta: dict[str, Any] = {"block": v.meta["block"], "baselines": {
            name: MatchedBaseline(solver=m["solver"], override=sanitize(m["override"]))
            for name, m in v.meta["baselines"].items()}}
    else:
        meta = {"choice": v.meta["choice"], "value": sanitize(v.meta["value"]),
                "alternative": sanitize(v.meta["alternative"]),
                "choice_reason": v.meta["reason"],
                "fresh_seeds": v.meta.get("fresh_seeds")}
    if v.meta.get("unrunnable"):  # refused at planning (not comparable, a plugin fault)
        return VariantResult(label=v.label, verdict="error", **meta,
                             error=v.meta["unrunnable"])
    try:
        parts = evaluate_claim(cp, records, v.replace, v.blocks, outcomes)
    except Exception as exc:
        return VariantResult(label=v.label, verdict="error", **meta, error=str(exc)
                             if isinstance(exc, AuditError) else described(exc))
    shown = tuple(VariantPart(label=p.label, verdict=p.verdict, observed=p.observed,
                              band=p.band, reason=p.reason, items=p.items, ci=p.evidence.ci)
                  for p in parts)
    # One part re-evaluated: its numbers are the variant's own.
    own = ({"observed": shown[0].observed, "band": shown[0].band, "reason": shown[0].reason,
            "items": shown[0].items, "ci": shown[0].ci} if len(shown) == 1 else {})
    return VariantResult(label=v.label, verdict=combine([p.verdict for p in parts]),
                         parts=shown, **own, **meta)


def _with_variants(cp: ClaimPlan, records: Mapping[str, RunRecord], res: ClaimResult,
                   outcomes: dict[tuple[Any, ...], Outcome] | None = None) -> ClaimResult:
    """Return a claim's result with its variants evaluated and kept in its evidence."""
    if not cp.variants:
        return res
    done = [(v.kind, _variant(cp, records, v, outcomes)) for v in cp.variants]
    return replace(res, evidence=replace(
        res.evidence,
        matched_baseline=tuple(r for kind, r in done if kind == "matched_baseline"),
        sensitivity=tuple(r for kind, r in done if kind != "matched_baseline")))


# --------------------------------------------------------------------------- claim-result cache

# A claim's result is a pure function of its spec, its runs' outcomes (named by their run
# keys: the run cache rests on the same premise), the random streams of the statistics and
# the code that evaluates it; the key below names all of them, so a warm verification with
# unchanged claims and runs skips the statistics (and their imports) entirely. The one
# cross-claim step, multiple-testing adjustment, is not cached: `checks.run_checks` redoes
# it from the cached per-claim parts on every verification.
RESULT_CACHE_FORMAT = 2  # 2: entries are `results` records, written and read by its codec
# How the statistics draw random numbers (`verdict.evidence_rng`): SHA-256 of the block's
# expectation and test settings and of its samples' values seeds a SeedSequence for NumPy's
# default generator. Change it with `evidence_rng`.
STATS_STREAM = "sha256(block expectation, sample values by role) -> SeedSequence -> PCG64"
# The modules whose code decides a claim's result (a result cached by other code is stale);
# `code_fingerprint` adds the core modules they import. The solvers' code is named by the
# run keys, the per-claim checks' by their modules.
_EVALUATOR_MODULES = ("audit.evaluation", "audit.verdict", "audit.stats", "audit.checks",
                      "audit.results")
_STATS_PACKAGES = ("numpy", "scipy", "statsmodels", "pingouin")


def _evaluator_fingerprint() -> dict[str, Any]:
    """Return the fingerprint of the evaluating code and the statistics stack's versions."""
    from importlib.metadata import PackageNotFoundError, version

    from audit import checks

    global _PACKAGES
    if _PACKAGES is None:
        _PACKAGES = {}
        for name in _STATS_PACKAGES:
            try:
                _PACKAGES[name] = version(name)
            except PackageNotFoundError:
                _PACKAGES[name] = None
    # A plugin may register checks after the first verification: name their modules anew.
    fns, family = checks.all_checks()  # the plugins' checks too
    modules = {*_EVALUATOR_MODULES, *(module_of(fn) for kind, fn in fns.items()
                                      if kind not in family)}
    return {"code": code_fingerprint(*sorted(modules)), "packages": _PACKAGES}


_PACKAGES: dict[str, str | None] | None = None


def _read_entry(skeleton: ClaimResult, payload: Any
                ) -> tuple[ClaimResult, dict[str, tuple[Finding, ...]]]:
    """Return (the claim's result, its per-claim findings by kind) of a cached entry.

    Raise ValueError unless the entry is exactly what `_entry` writes: the evaluated fields
    of a ClaimResult and the findings of each per-claim check, each read by the results codec.
    """
    if not isinstance(payload, Mapping) or set(payload) != {"result", "findings"}:
        got = sorted(payload) if isinstance(payload, Mapping) else type(payload).__name__
        raise ValueError(f"a claim-result entry must hold 'result' and 'findings' (got {got})")
    res = skeleton.with_evaluated(payload["result"])
    found = payload["findings"]
    if not isinstance(found, Mapping) or not all(isinstance(v, list) for v in found.values()):
        raise ValueError(f"'findings' must map each check to a list (got {found!r:.40})")
    return res, {str(kind): tuple(Finding.from_json(f) for f in fs) for kind, fs in found.items()}


def _entry(res: ClaimResult, findings: Mapping[str, Sequence[Finding]]) -> dict[str, Any]:
    """Return the cache entry of a claim's evaluated result and its per-claim findings."""
    return {"result": res.evaluated_json(),
            "findings": {kind: [f.to_json() for f in fs] for kind, fs in findings.items()}}


def _layout(rc: ResolvedCondition) -> list[Any]:
    """Return what evaluation reads of a resolved condition besides its runs' outcomes.

    The solver's metric declarations count: a metric's kind picks its interval and test
    (a `fraction` declared `continuous` is another evaluation of the same runs); so do its
    domain's `Fitted` declarations, which the `fitted_target` check reads.
    """
    from audit import plugins

    fitted = [[f.metric, f.instances, f.params, f.source]
              for f in plugins.get_domain(rc.info.domain).fitted if f.solver == rc.solver]
    try:
        caps: Any = capabilities(rc)
    except PluginError as exc:  # a claim that reads capabilities failed at planning already
        caps = str(exc)
    return [rc.name, rc.solver, rc.info.deterministic, rc.labels, rc.seeds, rc.keys,
            caps, [m.describe() for m in rc.info.metric_info],
            *([fitted] if fitted else []), *([rc.rescore] if rc.rescore else [])]


def claim_result_key(cp: ClaimPlan, records: Mapping[str, RunRecord], *,
                     sensitivity: bool, timeout: float | None) -> str:
    """Return the content address of a claim's evaluated result (see RESULT_CACHE_FORMAT)."""
    from audit import checks

    fns, family = checks.all_checks()
    keys = cp.run_keys()
    return digest({
        "kind": "claim-result", "format": RESULT_CACHE_FORMAT, "audit_version": __version__,
        "claim": cp.claim.spec.model_dump(mode="json"),
        "runs": sorted(keys),
        "blocks": [{n: _layout(rc) for n, rc in per.items()} for per in cp.samples],
        "variants": [[v.kind, v.label, v.meta, v.blocks,
                      [{n: _layout(rc) for n, rc in per.items()} for per in v.replace]]
                     for v in cp.variants],
        "stream": STATS_STREAM, "evaluator": _evaluator_fingerprint(),
        "checks": [k for k in fns if k not in family],
        "sensitivity": sensitivity, "timeout": timeout,
        # A time limit compares the runs' recorded seconds, so they count too.
        "seconds": sum(records[k].seconds for k in keys) if timeout else None,
    })


def _from_cache(memo: Cache, key: str, skeleton: ClaimResult
                ) -> tuple[ClaimResult, dict[str, tuple[Finding, ...]]] | None:
    """Return (result, findings) cached under `key`, or None: a miss (a damaged entry is one)."""
    read = []

    def check(payload: Any) -> None:  # the cache's shape check: read once, kept if it passes
        read.append(_read_entry(skeleton, payload))

    return read[-1] if memo.get(key, check) is not None else None


@dataclass(frozen=True)
class _Worked:
    """A claim's result worked out before its findings: served by the cache or evaluated."""

    key: str | None  # its claim-result key (None: not cacheable, a run failed or no cache)
    hit: tuple[ClaimResult, dict[str, tuple[Finding, ...]]] | None  # served from the cache
    result: ClaimResult | None  # evaluated (None when served)
    cacheable: bool
    seconds: float  # the time it took


def _work_out(cp: ClaimPlan, records: Mapping[str, RunRecord], timeout: float | None,
              memo: Cache, *, sensitivity: bool) -> _Worked:
    """Return a claim's result from `memo`, else evaluated from its runs' records."""
    started = time.perf_counter()
    key = None
    if memo.enabled and cp.error is None and all(
            k in records and records[k].error is None for k in cp.run_keys()):
        key = claim_result_key(cp, records, sensitivity=sensitivity, timeout=timeout)
    hit = _from_cache(memo, key, _skeleton(cp)) if key else None
    res, cacheable = (None, False) if hit is not None else _evaluate_one(cp, records, timeout)
    return _Worked(key, hit, res, cacheable, time.perf_counter() - started)


class EarlyEvaluation:
    """Evaluate each claim as soon as its runs are done, while the other runs still run.

    `execution.execute` calls `ready(records, finished)` after the cache look-up and after
    each chunk it collects; a claim whose runs are all done is served from the claim-result
    cache or evaluated then, in the parent process, and `evaluate_all` takes that instead
    of working the claim out after the last run. A claim is evaluated from its own runs'
    records only, so its result is the same whenever it is worked out; what moves is the
    time: the evaluation no longer waits, one core idle, for the last run of every claim.
    """

    def __init__(self, plan_obj: Plan, timeout: float | None, memo: Cache, *,
                 sensitivity: bool) -> None:
        self._claims = list(plan_obj.claims)
        self._timeout, self._memo, self._sensitivity = timeout, memo, sensitivity
        self._left = [set(cp.run_keys()) for cp in self._claims]
        self._waiting: dict[str, list[int]] = {}  # run key -> the claims still waiting on it
        for i, keys in enumerate(self._left):
            for k in keys:
                self._waiting.setdefault(k, []).append(i)
        self._unstarted = [i for i, keys in enumerate(self._left) if not keys]
        self.worked: dict[int, _Worked] = {}  # claim index -> its result, worked out early

    def ready(self, records: Mapping[str, RunRecord], finished: Iterable[str]) -> None:
        """Work out every claim whose last run is among `finished` (records: all so far)."""
        now, self._unstarted = self._unstarted, []
        for k in finished:
            for i in self._waiting.pop(k, ()):
                left = self._left[i]
                left.discard(k)
                if not left:
                    now.append(i)
        if not now:
            return
        with quiet_libraries():
            for i in sorted(now):
                self.worked[i] = _work_out(self._claims[i], records, self._timeout,
                                           self._memo, sensitivity=self._sensitivity)


def evaluate_all(plan_obj: Plan, records: Mapping[str, RunRecord], timeout: float | None,
                 ctx: Any, memo: Cache, *, sensitivity: bool,
                 on_progress: ProgressFn | None = None,
                 early: EarlyEvaluation | None = None,
                 ) -> tuple[list[ClaimResult], list[dict[str, tuple[Finding, ...]]]]:
    """Return every ClaimResult and its per-claim findings by check, from `memo` where it has them.

    The results carry no findings yet: `checks.run_checks` adds the family-wide step.
    A claim `early` worked out during the execution is taken as it was worked out.
    """
    from audit import checks

    out, own = [], []
    for index, cp in enumerate(plan_obj.claims, 1):
        started = time.perf_counter()
        worked = early.worked.pop(index - 1, None) if early is not None else None
        if worked is None:
            worked = _work_out(cp, records, timeout, memo, sensitivity=sensitivity)
            started = time.perf_counter()
        if worked.hit is not None:
            res, findings = worked.hit
        else:
            assert worked.result is not None
            res = worked.result
            findings = checks.claim_findings(res, ctx)
            if worked.key and worked.cacheable:
                memo.put(worked.key, _entry(res, findings))
        out.append(res)
        own.append(findings)
        if on_progress:
            computed = sum(records[k].seconds for k in cp.run_keys()
                           if k in records and not records[k].cache_hit)
            on_progress(ClaimEvaluated(
                cp.claim.id, res.verdict, res.expected_verdict, res.as_expected,
                worked.seconds + time.perf_counter() - started + computed, index,
                len(plan_obj.claims), cached=worked.hit is not None))
    return out, own


@contextlib.contextmanager
def quiet_libraries() -> Iterator[None]:
    """Silence the numerical libraries' warnings while claims are evaluated.

    NumPy's empty-slice and degrees-of-freedom RuntimeWarnings and statsmodels' power-solver
    warnings describe inputs the statistics already handle (a constant sample, a root the
    solver cannot bracket) and say so in the evidence; printed, they only alarm the user.
    Scoped to the evaluation, so a library user's own filters are left as they were.
    """
    with warnings.catch_warnings(), _np_errstate():
        warnings.simplefilter("ignore", RuntimeWarning)
        warnings.filterwarnings("ignore", module=r"(numpy|scipy|statsmodels|pingouin)(\.|$)")
        yield


def _np_errstate() -> Any:
    """Return NumPy's errstate ignoring floating-point notes (a nan is handled downstream)."""
    import numpy as np

    return np.errstate(all="ignore")

